"""Rules over a line grammar's statement stream (`doc.data["statements"]`, one item per line,
each with its `keyword`): corner counts, number counts, finite numbers, argument syntax and
statements that belong to a section. What each keyword takes comes from its grammar
statement; each finding is located by the part its path names (runtime/engine.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.rules.base import capped, code_table

E, W = Severity.ERROR, Severity.WARNING


def statements_of(doc, keyword=None):
    """(index, item) of every statement, or of those of one keyword."""
    for i, item in enumerate(doc.data.get("statements", [])):
        if keyword is None or item.get("keyword") == keyword:
            yield i, item


@dataclass(frozen=True)
class Corners:
    """An element needs at least its statement's `min_corners` corners (a face 3, a line 2)."""

    keyword: str
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{keyword} has {value} corner(s); it needs at least {least}",
                     "STRUCTURE", self.doc or f"{self.keyword} needs enough corners.")]

    def findings(self, context):
        least = context.spec.grammar.by_keyword[self.keyword].min_corners
        code = self.codes()[0]
        found = []
        for i, item in statements_of(context.doc, self.keyword):
            sizes = np.asarray(item["sizes"])
            for row in np.flatnonzero(sizes < least)[:context.budget].tolist():
                found.append(code(keyword=self.keyword, value=int(sizes[row]), least=least,
                                  path=f"/statements/{i}/sizes/{row}",
                                  offset=context.locate(f"/statements/{i}", "sizes", row)))
        return capped(found, context.budget)


@dataclass(frozen=True)
class Arity:
    """A numbers statement has one of its allowed counts of numbers (v: 3, 4, 6 or 7)."""

    keyword: str
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{keyword} has {value} numbers; it takes {allowed}",
                     "STRUCTURE", self.doc or f"{self.keyword} takes a fixed count of numbers.")]

    def findings(self, context):
        allowed = context.spec.grammar.by_keyword[self.keyword].arity
        code = self.codes()[0]
        found = []
        for i, item in statements_of(context.doc, self.keyword):
            n = np.asarray(item["values"]).shape[1] if np.ndim(item["values"]) == 2 else 1
            if n not in allowed:
                found.append(code(keyword=self.keyword, value=n,
                                  allowed=", ".join(map(str, allowed)),
                                  path=f"/statements/{i}/values",
                                  offset=context.locate("", "statements", i)))
        return capped(found, context.budget)


@dataclass(frozen=True)
class FiniteNumbers:
    """Numbers of the `keywords` statements are finite (nan/inf parse, but mean nothing)."""

    keywords: tuple[str, ...]
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{keyword} holds {value}", "FLOAT_FINITE",
                     self.doc or "Vertex data must be finite.")]

    def findings(self, context):
        code = self.codes()[0]
        found, total = [], 0
        for i, item in statements_of(context.doc):
            if item.get("keyword") not in self.keywords or "values" not in item:
                continue
            values = np.asarray(item["values"], np.float64)
            rows, cols = np.nonzero(~np.isfinite(values.reshape(len(values), -1)))
            total += len(rows)
            for r, c in zip(rows[:context.room(len(found))].tolist(), cols.tolist()):
                found.append(code(keyword=item["keyword"], value=float(values[r, c]),
                                  path=f"/statements/{i}/values/{r}/{c}",
                                  offset=context.locate(f"/statements/{i}", "values", r)))
        return found, total


@dataclass(frozen=True)
class Arguments:
    """Each statement's arguments follow its declared syntax (an integer for illum, r g b for
    Kd, options then a file for map_Kd ...)."""

    code: str
    option_code: str = ""
    doc: str = ""

    def codes(self):
        out = [Code(self.code, E, "{problem}", "SYNTAX",
                    self.doc or "A statement's arguments do not follow its syntax.")]
        if self.option_code:
            out.append(Code(self.option_code, W, "{problem}", "SYNTAX",
                            "A texture map option that the format does not define."))
        return out

    def findings(self, context):
        from modelgram.runtime.lines import Statement, read_args
        codes = code_table(self)
        grammar = context.spec.grammar
        found = []
        for i, item in statements_of(context.doc):
            stmt = grammar.by_keyword.get(item.get("keyword"))
            if not isinstance(stmt, Statement):
                continue
            _, problems = read_args(grammar, stmt, item.get("args", ""))
            for problem in problems:
                name = self.option_code if self.option_code and problem.unknown_option \
                    else self.code
                found.append(codes[name](problem=problem.message, path=f"/statements/{i}/args",
                                         offset=context.locate(f"/statements/{i}", None, "args",
                                                               problem.column)))
        return capped(found, context.budget)


@dataclass(frozen=True)
class InSection:
    """Statements that describe a section (a material's Kd) come after the statement that
    opens one (`opener`, e.g. newmtl); each section's name is unique."""

    opener: str
    code: str
    duplicate_code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{keyword} before any {opener}: it belongs to no section",
                     "STRUCTURE", self.doc or f"statements must follow a {self.opener}."),
                Code(self.duplicate_code, W, "{opener} {name!r} again (first at statement {first});"
                     " readers keep one of them", "LINKS", f"{self.opener} names must be unique.")]

    def findings(self, context):
        codes = code_table(self)
        locate = context.locate
        found, seen, opened = [], {}, False
        for i, item in statements_of(context.doc):
            keyword = item.get("keyword")
            if keyword == self.opener:
                opened = True
                name = item.get("args", "").strip()
                if name in seen:
                    found.append(codes[self.duplicate_code](
                        opener=self.opener, name=name, first=seen[name],
                        path=f"/statements/{i}", offset=locate("", "statements", i)))
                seen.setdefault(name, i)
            elif not opened and keyword != context.spec.grammar.comment:
                found.append(codes[self.code](keyword=keyword, opener=self.opener,
                                              path=f"/statements/{i}",
                                              offset=locate("", "statements", i)))
        return capped(found, context.budget)
