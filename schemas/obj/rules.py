"""OBJ's and MTL's own rules: corner indices into the v/vt/vn streams (1-based, negative
counting back), the corner forms v, v/vt, v//vn and v/vt/vn, vertex colours on some vertices,
and the files and materials a statement names (mtllib's libraries, usemtl's materials, a
material's maps). The generic statement rules (corner and number counts, argument syntax,
sections) are runtime/rules/statements.py's; the grammars in obj.py and mtl.py list both."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modelgram.runtime import companions
from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.lines import row_counts
from modelgram.runtime.rules import capped, code_table, refusal, statements_of
from modelgram.schemas.obj.forms import FORM_SLOTS, present_slots
from modelgram.schemas.obj.libraries import library_materials, referenced_files

E, W = Severity.ERROR, Severity.WARNING


def _corner_findings(code, locate, i, item, corners, budget, **fields):
    """Findings for the corners `corners` (flat indices) of a References item."""
    out = []
    for c in corners[:budget].tolist():
        out.append(code(path=f"/statements/{i}/index/{c}",
                        offset=locate(f"/statements/{i}", "index", c),
                        **{k: (v(c) if callable(v) else v) for k, v in fields.items()}))
    return out


@dataclass(frozen=True)
class StreamIndex:
    """Each corner index of `keyword` names a record of its stream: 1..n counts from the
    file's first record, -1..-k back from the last record defined before the element
    (relative), 0 is no record (tinyobjloader and Blender reject it, ufbx reads it as absent)."""

    keyword: str
    code: str
    zero_code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{keyword} corner {value} is out of range: {what}", "INDEX_RANGE",
                     self.doc or f"{self.keyword} indices must name defined records."),
                Code(self.zero_code, E, "{keyword} corner has index 0 in its {stream} slot "
                     "(indices count from 1)", "INDEX_RANGE",
                     "OBJ indices are 1-based; 0 names nothing.")]

    def findings(self, context):
        codes = code_table(self)
        doc, locate, budget = context.doc, context.locate, context.budget
        stmt = context.spec.grammar.by_keyword[self.keyword]
        counted = {s: row_counts(doc, s) for s in stmt.streams}   # before each; the total last
        out, total = [], 0
        for i, item in self._suspects(doc, stmt, counted):
            index = np.asarray(item["index"], np.int64).reshape(-1, 3)
            present = present_slots(item)
            for slot, stream in enumerate(stmt.streams):
                vals = index[:, slot]
                here, n = int(counted[stream][i]), int(counted[stream][-1])
                zero = np.flatnonzero(present[:, slot] & (vals == 0))
                high = present[:, slot] & (vals > n)
                low = present[:, slot] & (vals < 0) & (-vals > here)
                bad = np.flatnonzero(high | low)
                total += len(zero) + len(bad)
                room = max(0, budget - len(out))
                out += _corner_findings(codes[self.zero_code], locate, i, item, zero, room,
                                        keyword=self.keyword, stream=stream)
                room = max(0, budget - len(out))
                out += _corner_findings(
                    codes[self.code], locate, i, item, bad, room, keyword=self.keyword,
                    value=lambda c, vals=vals: int(vals[c]),
                    what=lambda c, vals=vals, here=here, stream=stream, n=n:
                        f"{stream} {int(vals[c])} relative to the {here} {stream} records defined "
                        "so far" if vals[c] < 0 else f"the file has {n} {stream} records")
        return out, total

    def _suspects(self, doc, stmt, counted) -> list:
        """The (index, item) of the statements with a corner out of range, found over every
        corner of every statement at once: the loop above then looks at those alone."""
        items = list(statements_of(doc, self.keyword))
        if not items:
            return []
        index = [np.asarray(item["index"], np.int64).reshape(-1, 3) for _, item in items]
        sizes = np.array([len(a) for a in index], np.int64)
        index = np.concatenate(index)
        present = np.concatenate([np.asarray(present_slots(item), bool).reshape(-1, 3)
                                  for _, item in items])
        at = np.repeat(np.array([i for i, _ in items], np.int64), sizes)
        wrong = np.zeros(len(index), bool)
        for slot, stream in enumerate(stmt.streams):
            vals, here = index[:, slot], counted[stream][at]
            wrong |= present[:, slot] & ((vals == 0) | (vals > counted[stream][-1])
                                         | ((vals < 0) & (-vals > here)))
        owner = np.repeat(np.arange(len(items)), sizes)
        return [items[k] for k in np.unique(owner[wrong]).tolist()]


@dataclass(frozen=True)
class CornerForms:
    """All corners of an element share one index form (the spec forbids mixing), and the form
    uses only the element's streams (a point has no vt, a line no vn)."""

    keyword: str
    mixed_code: str
    form_code: str
    doc: str = ""

    def codes(self):
        return [Code(self.mixed_code, E, "{keyword} mixes index forms {forms}", "STRUCTURE",
                     self.doc or "One element's corners must all use one index form."),
                Code(self.form_code, E, "{keyword} corners of the form {form} use a stream "
                     "{keyword} does not have ({streams})", "STRUCTURE",
                     f"{self.keyword} corners may only reference its own streams.")]

    def findings(self, context):
        codes = code_table(self)
        locate = context.locate
        streams = context.spec.grammar.by_keyword[self.keyword].streams
        found = []
        for i, item in statements_of(context.doc, self.keyword):
            forms = item["forms"] if item.get("form") == "mixed" else (item.get("form"),)
            if item.get("form") == "mixed":
                found.append(codes[self.mixed_code](keyword=self.keyword,
                                                    forms=", ".join(sorted(set(forms))),
                                                    path=f"/statements/{i}",
                                                    offset=locate("", "statements", i)))
            for f in sorted(set(forms)):
                if f in FORM_SLOTS and max(FORM_SLOTS[f]) >= len(streams):
                    found.append(codes[self.form_code](keyword=self.keyword, form=f,
                                                       streams="/".join(streams),
                                                       path=f"/statements/{i}",
                                                    offset=locate("", "statements", i)))
        return capped(found, context.budget)


@dataclass(frozen=True)
class SomeColored:
    """Vertex colours (`v x y z r g b`) on some vertices but not all: readers then invent the
    missing ones (assimp black, ufbx white)."""

    keyword: str
    colored: int             # numbers of a coloured record (6 or more)
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{colored} of {total} {keyword} records have colours; the "
                     "first without is record {first}", "CONSISTENCY",
                     self.doc or "Vertex colours should be on every vertex or none.")]

    def findings(self, context):
        items = list(statements_of(context.doc, self.keyword))
        widths = [(i, np.shape(it["values"])[1] if np.ndim(it["values"]) == 2 else 1,
                   len(it["values"])) for i, it in items]
        colored = sum(n for _, w, n in widths if w >= self.colored)
        total = sum(n for _, _, n in widths)
        if colored in (0, total):
            return [], 0
        first_item = next(i for i, w, n in widths if w < self.colored and n)
        before = sum(n for i, _, n in widths if i < first_item)
        return [self.codes()[0](keyword=self.keyword, colored=colored, total=total,
                                first=before + 1, path=f"/statements/{first_item}",
                                offset=context.locate("", "statements", first_item))], 1


@dataclass(frozen=True)
class FileReferences:
    """Files a statement names (mtllib's libraries, a material's maps) exist beside the file
    and can be read; checked only when the document was read from a file."""

    keywords: tuple[str, ...]
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{keyword} names {file!r}, which {problem}", "LINKS",
                     self.doc or "Referenced files must exist beside the file.")]

    def findings(self, context):
        codes = code_table(self)
        found = []
        for i, keyword, name, spelled in referenced_files(context.doc, context.spec.grammar,
                                                          self.keywords):
            try:
                companions.check(context.doc, spelled)
            except companions.Refused as refused:
                where = dict(path=f"/statements/{i}/args",
                             offset=context.locate("", "statements", i))
                found.append(refusal(refused, keyword, **where)
                             or codes[self.code](keyword=keyword, file=name,
                                                 problem=refused.message, **where))
        return capped(found, context.budget)


@dataclass(frozen=True)
class MaterialReferences:
    """`usemtl` names a material of the libraries `mtllib` loads (checked when they can be
    read); a name no library defines gives the default material in every reader."""

    keyword: str
    library: str
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{keyword} {name!r} names no material of {libraries}",
                     "LINKS", self.doc or "usemtl must name a material of the mtllib files.")]

    def findings(self, context):
        names, libraries = library_materials(context.doc, context.spec.grammar, self.library)
        if libraries is None:
            return [], 0
        code = self.codes()[0]
        found = []
        for i, item in statements_of(context.doc, self.keyword):
            name = item.get("args", "").strip()
            if name not in names:
                found.append(code(keyword=self.keyword, name=name,
                                  libraries=", ".join(libraries) or "no library",
                                  path=f"/statements/{i}/args",
                                  offset=context.locate("", "statements", i)))
        return capped(found, context.budget)
