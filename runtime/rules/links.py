"""Rules across files: the files a statement tree names beside the document, and sections
inherited from the file or from the files it imports. Other files are only looked at for a
document read from disk (`doc.meta["source"]`), through runtime/companions.py."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from modelgram.runtime import companions
from modelgram.runtime.catalogue import Code, Severity, code
from modelgram.runtime.companions import Refused
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.rules.base import capped, code_table
from modelgram.runtime.rules.trees import is_variable, located, section_name, statement_tree

E, W = Severity.ERROR, Severity.WARNING


def refusal(refused: Refused, keyword: str, **where):
    """The finding of a companion file not read for a LINK_* reason (outside the model's
    tree, not a regular file, too large, an impossible name); None for a missing or
    unreadable file, which the rule reports with its own code."""
    if not refused.code:
        return None
    return code(refused.code)(keyword=keyword, file=refused.file, reason=refused.message,
                              **where)


@dataclass(frozen=True)
class FileReference:
    """The file that value `value` of each `key` attribute of a `section` names lies beside
    the document's file (checked only for a document read from disk; variables, values
    starting with `variable`, are not resolved). Engines look resources up in their own
    search paths, hence a warning."""

    tree: str
    section: str
    key: str
    code: str
    value: int = 0
    variable: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{key} {file!r} is not beside {document}", "LINKS",
                     self.doc or f"A file that `{self.key}` names is missing.")]

    def findings(self, context):
        source = context.doc.meta.get("source")
        if not source:
            return [], 0
        missing = self.codes()[0]
        found = []
        for path, node, parent in statement_tree(context.doc.data.get(self.tree, []),
                                                 f"/{self.tree}"):
            values = node.get("values") or ()
            if parent != self.section or node.get("key") != self.key or "body" in node \
                    or len(values) <= self.value:
                continue
            file = context.spec.grammar.lexer.unquote(values[self.value])
            if is_variable(file, self.variable):
                continue
            try:
                companions.check(context.doc, file)
            except Refused as refused:
                where = dict(path=f"{path}/values/{self.value}",
                             offset=located(context.locate, path, "values", self.value))
                found.append(refusal(refused, self.key, **where)
                             or missing(key=self.key, file=file, document=Path(source).name,
                                        **where))
        return capped(found, context.budget)


@dataclass(frozen=True)
class Inherits:
    """Each parent a section names (`key name : parent`) is a top-level section of the file
    or of what it imports (`import <name | *> from <file>`, files beside this one, followed
    recursively). Sections are matched by name whatever their key, as Ogre's
    ScriptCompiler::locateTarget does. Imports are only read when the file was read from
    disk; a parent that may be in an import that could not be read is a warning."""

    tree: str
    import_key: str
    code: str
    unresolved_code: str
    import_code: str
    wildcard: str = "*"
    max_files: int = 64           # imported files read in all (cycles are followed once)
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{key} {name!r} inherits from {parent!r}, defined neither in "
                     "this file nor in what it imports", "LINKS",
                     self.doc or "A parent section that exists nowhere."),
                Code(self.unresolved_code, W, "{key} {name!r} inherits from {parent!r}: not in this "
                     "file; {why}", "LINKS",
                     "A parent section that is not in the file, where an import that may define "
                     "it could not be read."),
                Code(self.import_code, W, "import of {file!r}: {reason}", "LINKS",
                     "An imported file that is not beside the importing one, or cannot be read.")]

    def _imports(self, spec, items):
        """(index, target, file) of each well-formed import statement at the top level."""
        unquote = spec.grammar.lexer.unquote
        for i, node in enumerate(items):
            values = node.get("values") or ()
            if node.get("key") == self.import_key and "body" not in node and len(values) >= 3:
                yield i, unquote(values[0]), unquote(values[-1])

    def _names(self, spec, items, base, access, seen: set):
        """Top-level section names of `items` and of what they import (read from `base`);
        and whether some import could not be read."""
        names = {section_name(spec, n) for n in items if "body" in n and n.get("values")}
        blind = False
        for _, target, file in self._imports(spec, items):
            if base is None or len(seen) >= self.max_files:
                blind = True
                continue
            try:
                path = companions.locate(base, file, access)
                if path in seen:
                    continue
                seen.add(path)
                data = companions.read(base, file, access)
                other = spec.parse(data, max_depth=access.max_depth).data.get(self.tree, [])
            except ModelgramError:
                blind = True
                continue
            theirs, unread = self._names(spec, other, path.parent, access, seen)
            blind |= unread
            names |= theirs if target == self.wildcard else theirs & {target}
        return names, blind

    def findings(self, context):
        spec, locate = context.spec, context.locate
        codes = code_table(self)
        items = context.doc.data.get(self.tree, [])
        source = context.doc.meta.get("source")
        base = Path(source).parent if source else None
        access = companions.access_of(context.doc)
        found = []
        if base is not None:            # each import's own file, named where it is imported
            for i, target, file in self._imports(spec, items):
                path = f"/{self.tree}/{i}"
                last = len(items[i]["values"]) - 1
                where = dict(path=f"{path}/values/{last}",
                             offset=located(locate, path, "values", last))
                try:
                    spec.parse(companions.read(base, file, access), max_depth=access.max_depth)
                except Refused as refused:
                    reason = f"no such file beside {Path(source).name}" \
                        if refused.message == companions.ABSENT else refused.message
                    found.append(refusal(refused, self.import_key, **where)
                                 or codes[self.import_code](file=file, reason=reason, **where))
                except ModelgramError as e:
                    found.append(codes[self.import_code](
                        file=file, reason=f"cannot be read ({e.message})", **where))
        seen = {Path(os.path.realpath(source))} if source else set()
        names, blind = self._names(spec, items, base, access, seen)
        if base is None and any(True for _ in self._imports(spec, items)):
            why = "this file imports others, which are only read when it is read from disk"
        else:
            why = "an import that may define it could not be read"
        unquote = spec.grammar.lexer.unquote
        for path, node, _ in statement_tree(items, f"/{self.tree}"):
            for k, parent in enumerate(node.get("parents") or ()):
                name = unquote(parent)
                if name in names:
                    continue
                args = dict(key=node.get("key"), name=section_name(spec, node), parent=name,
                            path=f"{path}/parents/{k}",
                            offset=located(locate, path, "parents", k))
                if blind:
                    found.append(codes[self.unresolved_code](why=why, **args))
                else:
                    found.append(codes[self.code](**args))
        return capped(found, context.budget)
