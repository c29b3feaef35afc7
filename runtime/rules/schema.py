"""Rules of an XML document against its grammar: the grammar's XSD, the deviations from it
that a reader tolerates, and the count attributes the grammar declares. Each finding is at its
element's line:column and data pointer."""

from __future__ import annotations

import copy
from dataclasses import dataclass

from lxml import etree

from modelgram.runtime.catalogue import GENERIC, Code, Severity
from modelgram.runtime.xml import XmlGrammar, _count_of, complete, load_schema, local, pointer_of


@dataclass(frozen=True)
class SchemaValid:
    """The document against the grammar's XSD: every entry of lxml's error log is a finding,
    at the element's line:column and data pointer."""

    code: str = "XML_SCHEMA"

    def codes(self):
        return [c for c in GENERIC if c.code == self.code]

    def findings(self, context):
        grammar = context.spec.grammar
        doc = complete(grammar, context.doc)
        schema = load_schema(grammar.schema)
        source = doc.meta["xml"]
        tree = _without_entities(doc.meta["tree"], source.data)
        try:
            if schema.validate(tree):
                return [], 0
        except etree.XMLSchemaValidateError as e:     # libxml2 gave up: one finding, not a crash
            return [self.codes()[0](reason=f"the XSD validation stopped: {e}", path="/")], 1
        log = schema.error_log
        out = []
        for entry in log:
            if len(out) >= context.budget:
                break
            el = _entry_element(tree, entry)
            line, column = source.where(el) if el is not None else (entry.line, None)
            if el is not None and entry.line and line != entry.line:
                line, column = entry.line, None
            out.append(self.codes()[0](reason=_schema_message(entry.message), line=line,
                                       column=column, path=pointer_of(el) if el is not None else "/"))
        return out, len(log)


def _without_entities(tree, data: bytes):
    """The tree, or a copy without its entity references (libxml2's XSD validator stops at
    one; XML_DOCTYPE_ENTITY reports their declarations). The text after one stays. Source
    bytes without an "&" have none (a walk over a large tree is not free)."""
    if b"&" not in data or next(tree.getroot().iter(etree.Entity), None) is None:
        return tree
    tree = copy.deepcopy(tree)
    for entity in list(tree.getroot().iter(etree.Entity)):
        parent, before = entity.getparent(), entity.getprevious()
        if entity.tail:
            if before is not None:
                before.tail = (before.tail or "") + entity.tail
            else:
                parent.text = (parent.text or "") + entity.tail
        parent.remove(entity)
    return tree


def _entry_element(tree, entry):
    try:
        found = tree.xpath(entry.path) if entry.path else []
    except etree.XPathError:
        found = []
    return found[0] if found and isinstance(found[0], etree._Element) else None


def _schema_message(message: str) -> str:
    return message.replace("{http://www.w3.org/2001/XMLSchema}", "xs:")


@dataclass(frozen=True)
class Tolerated:
    """A deviation from the format's own schema that its reader accepts: every node `xpath`
    selects (an element or an attribute) is a warning, an error under a profile with the
    tier `strict`. The XSD allows what is tolerated; this names it."""

    code: str
    xpath: str
    message: str
    doc: str
    strict_tier: str = "strict"

    def codes(self):
        return [Code(self.code, Severity.WARNING, self.message, "SCHEMA", self.doc)]

    def findings(self, context):
        doc = complete(context.spec.grammar, context.doc)
        tree, source = doc.meta["tree"], doc.meta["xml"]
        nodes = tree.xpath(self.xpath)
        c = self.codes()[0]
        out = []
        for node in nodes[:context.budget]:
            if isinstance(node, etree._Element):
                el, attr, value = node, "", ""
            else:
                el, attr, value = node.getparent(), node.attrname, str(node)
            line, column = source.where(el)
            ptr = pointer_of(el) + (f"/@{attr}" if attr else "")
            f = c(element=local(el.tag), attribute=attr, value=value, path=ptr, line=line,
                  column=column)
            if self.strict_tier in context.tiers:
                f.severity = Severity.ERROR
            out.append(f)
        return out, len(nodes)


@dataclass(frozen=True)
class DeclaredCounts:
    """Each declared count (the grammar's ChildCount) equals the records it counts."""

    code: str
    severity: Severity = Severity.WARNING
    doc: str = ""

    def codes(self):
        return [Code(self.code, self.severity, "{field} is {value}, but there are {expected}",
                     "COUNTS", self.doc or "A count attribute disagrees with the elements it "
                     "counts.")]

    def findings(self, context):
        c0 = self.codes()[0]
        out, total = [], 0
        for ptr, d, count in _walk_counts(context.spec.grammar, context.doc.data):
            declared = d.get(f"@{count.attr}")
            if declared is None:
                continue
            actual = _count_of(d, count.of)
            try:
                ok = int(declared.strip()) == actual
            except (ValueError, AttributeError):
                ok = False
            if ok:
                continue
            total += 1
            if len(out) < context.budget:
                line, column = context.locate.element(ptr)
                out.append(c0(field=f"{ptr}/@{count.attr}"[1:].replace("/", "."), value=declared,
                              expected=actual, path=f"{ptr}/@{count.attr}", line=line,
                              column=column))
        return out, total


def _walk_counts(grammar: XmlGrammar, data: dict):
    counts = {}
    for c in grammar.counts:
        counts.setdefault(c.element, []).append(c)

    pending = [(grammar.root, data, "")]     # an explicit stack: the nesting is the file's
    while pending:
        tag, d, ptr = pending.pop()
        for c in counts.get(tag, ()):
            yield ptr, d, c
        pending.extend((k, item, f"{ptr}/{k}/{i}") for k, v in reversed(d.items())
                       if isinstance(v, list) and not k.startswith("@")
                       for i, item in reversed(list(enumerate(v))) if isinstance(item, dict))
