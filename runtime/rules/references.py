"""References inside one XML document, checked as its grammar declares them: ids, URI
fragments (`#id`) and scoped-identifier paths (COLLADA 1.4.1, chapter 3, "Address Syntax":
`nodeid/sid1/sid2.member`, `id/sid(2)(3)`, `./sid`).

A path's first part is an element's id, or "." for the parent of the element holding the
path; each further part is a sid, found among the elements below the one before it (that one
included) breadth-first: the nearest, the first in document order among equally near ones,
as COLLADA DOM's daeSidRef searches top-down. A trailing member selection (`.X`, `.ANGLE`, `(3)`,
`(1)(2)`) names a part of the value and is not looked up. A URI that is not a bare fragment
(`file.dae#id`, `image.png`) points outside the document and is not checked.

All ids come from one XPath, the referencing nodes from another; a sid is looked up in a
table built once (each sid-bearing element entered at its ancestors), so the rule's cost is
linear in the document, never the product of references and elements.
"""

from __future__ import annotations

import dataclasses
import re
from collections import Counter
from dataclasses import dataclass
from urllib.parse import unquote

from lxml import etree

from modelgram.runtime.catalogue import GENERIC, Severity
from modelgram.runtime.rules.base import Context, Found
from modelgram.runtime.xml import complete, local, pointer_of

# a member selection ending a path: ".X", ".ANGLE", "(3)", "(1)(2)"
_MEMBER = re.compile(r"(?:\.[A-Za-z_][\w-]*|(?:\(\d+\))+)$")


@dataclass(frozen=True)
class References:
    """The grammar's references, as data. `ids`: the attributes that declare an element's id
    (unique in the document). `uris` and `sids`: where URI fragments and scoped-identifier
    paths are held, each "element@attribute" ("*@url": the attribute of any element) or
    "element" (its text). `sid_attr`: the attribute declaring a scoped identifier.
    `sid_severity`: how bad an unresolved sid path is (a warning unless the grammar says)."""

    ids: tuple[str, ...] = ("id",)
    uris: tuple[str, ...] = ()
    sids: tuple[str, ...] = ()
    sid_attr: str = "sid"
    sid_severity: Severity = Severity.WARNING

    def codes(self):
        generic = {c.code: c for c in GENERIC}
        sid = generic["XML_SID_UNRESOLVED"]
        return [generic["XML_ID_DUPLICATE"], generic["XML_URI_UNRESOLVED"],
                dataclasses.replace(sid, severity=self.sid_severity)]

    def findings(self, context: Context) -> Found:
        """Duplicate ids, then unresolved URIs, then unresolved sid paths, each in document
        order: the first `context.budget` of them, and how many there are."""
        doc = complete(context.spec.grammar, context.doc)
        problems = self._problems(doc.meta["tree"])
        return self._located(doc.meta["xml"], problems[:context.budget]), len(problems)

    def _problems(self, tree) -> list:
        """(code, element, attribute or "" for its text, the message's fields) of each."""
        ids, repeats = {}, []
        declared = tree.xpath(" | ".join(f"//@{a}" for a in self.ids)) if self.ids else []
        for value in declared:
            el = value.getparent()
            if ids.setdefault(str(value), el) is not el:
                repeats.append((el, value.attrname, str(value)))
        times = Counter(value for _, _, value in repeats)
        out = [("XML_ID_DUPLICATE", el, attr, dict(value=value, count=times[value] + 1,
                                                   first=ids[value].sourceline))
               for el, attr, value in repeats]
        for el, attr, value in _held(tree, self.uris):
            if value.startswith("#") and unquote(value[1:]) not in ids:
                out.append(("XML_URI_UNRESOLVED", el, attr, dict(value=value)))
        paths = _held(tree, self.sids)
        sids = _SidTable(tree, self.sid_attr) if paths else None
        for el, attr, value in paths:
            reason = sids.unresolved(value, el, ids)
            if reason:
                out.append(("XML_SID_UNRESOLVED", el, attr, dict(value=value, reason=reason)))
        return out

    def _located(self, source, problems: list) -> list:
        codes = {c.code: c for c in self.codes()}
        out = []
        for name, el, attr, fields in problems:
            line, column = source.where(el)
            holder = f"{local(el.tag)}/@{attr}" if attr else local(el.tag)
            out.append(codes[name](holder=holder, path=pointer_of(el) + (
                f"/@{attr}" if attr else "/#text"), line=line, column=column, **fields))
        return out


def _held(tree, holders: tuple[str, ...]) -> list[tuple]:
    """(element, attribute or "" for its text, value) of every holder, in document order:
    one XPath step an attribute name (the elements holding it filtered after; a step per
    holder would test every element once a holder), one for the texts."""
    if not holders:
        return []
    named: dict[str, set] = {}
    texts = []
    for holder in holders:
        element, _, attr = holder.partition("@")
        if attr:
            named.setdefault(attr, set()).add(element)
        else:
            texts.append(element)
    steps = [f"//@{attr}" for attr in named]
    if texts:
        steps.append("//*[" + " or ".join(f"local-name()='{e}'" for e in texts)
                     + "][normalize-space()]")
    out = []
    for node in tree.xpath(" | ".join(steps)):
        if isinstance(node, etree._Element):
            out.append((node, "", (node.text or "").strip()))
            continue
        el = node.getparent()
        wanted = named.get(node.attrname, ())
        if "*" in wanted or local(el.tag) in wanted:
            out.append((el, node.attrname, str(node)))
    return out


class _SidTable:
    """(element, sid) -> the nearest element at or below it declaring that sid, and how far
    below. Each sid-bearing element, in document order, is entered at itself and at its
    ancestors up to the first one that knows a nearer (or as near, earlier) element of that
    sid: every ancestor above that one knows it too."""

    def __init__(self, tree, sid_attr: str):
        self.nearest: dict = {}
        for el in tree.xpath(f"//*[@{sid_attr}]"):
            sid = el.get(sid_attr)
            self.nearest.setdefault((el, sid), (0, el))
            for depth, at in enumerate(el.iterancestors(), 1):
                known = self.nearest.get((at, sid))
                if known is not None and known[0] <= depth:
                    break
                self.nearest[(at, sid)] = (depth, el)

    def unresolved(self, value: str, holder, ids: dict) -> str | None:
        """Why a path does not resolve, or None when it does."""
        member = _MEMBER.search(value)
        path = value[:member.start()] if member and value not in ids else value
        first, *sids = path.split("/")
        if first == ".":
            el = holder.getparent()
        else:
            el = ids.get(first)
            if el is None:
                return f"no element has id {first!r}"
        for i, sid in enumerate(sids):
            found = self.nearest.get((el, sid))
            if found is None:
                return f"no sid {sid!r} below {'/'.join([first, *sids[:i]])!r}"
            el = found[1]
        return None
