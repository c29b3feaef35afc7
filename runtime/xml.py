"""The XML engine: parse, write and structural checks for every XML grammar in `schemas/`
(Ogre .mesh.xml / .skeleton.xml, for example; COLLADA's arrays and references are in its
vocabulary too).

An XML grammar names the root element, the XSD that validates it (a file beside the format
module in `schemas/`), and the bulk data bound to numpy arrays:

* `Records(parent, record, fields)` turns every run of `record` children of a `parent` element
  (Ogre's `<vertex>`s of a `<vertexbuffer>`) into one structured array, an `AttrField` per
  attribute group of the record or of a child of it (`position@x,y,z`). Records that are all
  alike are read from the source bytes with one regex a run (`_Scan`); otherwise attribute
  strings are gathered per field with one XPath. Either way numpy converts them; Python
  touches single records only for irregular input.
* `TextArray(tag, kind, count_attr)` reads an element's text of whitespace-separated values
  (COLLADA's `<float_array count="6">1 2 3 4 5 6</float_array>`, `<p>`, `<vcount>`) as one
  array, in one numpy call.

The document's data is the element tree as plain values: an element is a dict of its
attributes (`"@name": "text"`), its non-blank text (`"#text"`; a text array's is its array) and
its children by tag (always a list of element dicts), except that bound records are one array
under their tag. Missing attributes in a bound record read as NaN (floats), ABSENT_INT (ints)
or "" (strings) and are left out when written.

Lossless: the document keeps the parsed lxml tree and the source bytes. An untouched document
writes the source bytes back; edits that only change attribute values or text arrays are
spliced into the source (every other byte stays); other edits are applied to a copy of the tree
(records and elements appended or dropped at the end of their run, whitespace copied from their
siblings) and serialised with the source's prolog. Counts (`ChildCount`, a text array's
`count_attr`) are derived when written.

Parsing is secure: no DTD loading, no entity expansion, no network; libxml2's amplification
limits stay on. Every well-formedness error is a ParseError with line:column.
"""

from __future__ import annotations

import copy
import gc
import itertools
import os
import re
import secrets
from dataclasses import dataclass, replace
from functools import lru_cache, partial
from importlib import resources
from typing import Callable

import numpy as np
from lxml import etree

from modelgram.runtime.catalogue import code
from modelgram.runtime.document import FROZEN, Document, same_value
from modelgram.runtime.errors import BuildError, ParseError
from modelgram.runtime.textual import fromstring, read_decimals, read_numbers, span_indices, \
    spell, token_bounds

FLOAT, INT, STRING = "float", "int", "string"
ORDER = "#order"                          # an element's children's tags, where they interleave
NS = "#ns"                                # an element's namespace, where not the document's
BOOL, NAME = "bool", "name"              # text array values: true/false/1/0, whitespace-free words
ABSENT_INT = np.iinfo(np.int64).min       # an int attribute the record does not have
BYTE_SCAN = True        # regular records from the source bytes (_Scan); False: the tree only
_RUN_MIN = 4096         # changed values from which a run is rendered from its bytes at once


# ---------------------------------------------------------------------------------------------
# grammar vocabulary

@dataclass(frozen=True)
class AttrField:
    """One field of a record array: the attributes `attrs` of the record element (`child` "")
    or of its child element `child` ("rotate/axis" for a grandchild). One attribute gives a
    scalar field, several a vector (trimmed to the attributes the file uses: texcoords u,v).
    `split` > 0: one attribute holding up to that many numbers ("r g b a").
    `repeat`: the child repeats (texcoord); fields `name_0`, `name_1`, ... one per occurrence."""

    name: str
    attrs: tuple[str, ...]
    child: str = ""
    kind: str = FLOAT
    split: int = 0
    repeat: bool = False

    @property
    def vector(self) -> bool:
        return self.split > 0 or len(self.attrs) > 1


@dataclass(frozen=True)
class Records:
    """The `record` children of every `parent` element, as one structured array under the
    parent's `record` key."""

    parent: str
    record: str
    fields: tuple[AttrField, ...]

    def field(self, name: str) -> tuple[AttrField, int | None]:
        """The AttrField behind an array field name, and the repeat index (texcoord_1 -> 1)."""
        for f in self.fields:
            if f.name == name:
                return f, None
            if f.repeat and name.startswith(f.name + "_") and name[len(f.name) + 1:].isdigit():
                return f, int(name[len(f.name) + 1:])
        raise KeyError(name)


@dataclass(frozen=True)
class ChildCount:
    """Attribute `attr` of every `element` counts the records at `of` below it ("face", or
    "vertexbuffer/vertex": the first vertexbuffer's vertices). Derived when written; the
    declared value is kept for validation (DeclaredCounts) while the records are untouched."""

    element: str
    attr: str
    of: str


@dataclass(frozen=True)
class TextArray:
    """The text of every `tag` element as one array of whitespace-separated values of `kind`:
    FLOAT (float64), INT (int64), BOOL (true/false/1/0) or NAME (str), under the element's
    "#text". Attribute `count_attr` (None: the element has none) holds the number of values:
    derived when written, and an XML_ARRAY_COUNT finding where the text disagrees. A token
    that is no value of the kind is an XML_ARRAY_VALUE finding at its line:column; it reads
    as NaN, ABSENT_INT or false."""

    tag: str
    kind: str = FLOAT
    count_attr: str | None = None

    @property
    def dtype(self) -> np.dtype:
        return np.dtype({FLOAT: np.float64, INT: np.int64, BOOL: np.bool_, NAME: "U1"}[self.kind])


@dataclass(frozen=True)
class Version:
    """A version of a format told by the root element's namespace: `values` are what the
    root's attribute `attr` says in it. A document is read in the namespace its root is in,
    kept in it when written back, and a document built from data goes in the namespace of
    the version its root's `attr` names (else the grammar's `namespace`). `unread`: a version
    modelgram does not read; a file in it is one ParseError with `code` and this message."""

    namespace: str
    values: tuple[str, ...] = ()
    attr: str = "version"
    unread: str = ""
    code: str = "STRUCT_UNREADABLE"


@dataclass(frozen=True)
class XmlGrammar:
    name: str
    root: str
    schema: str                       # XSD file name in schemas/ ("": found at run time)
    records: tuple[Records, ...] = ()
    counts: tuple[ChildCount, ...] = ()
    text_arrays: tuple[TextArray, ...] = ()
    namespace: str | None = None      # the root's (the default one, when `versions` has more)
    versions: tuple[Version, ...] = ()   # namespaces of the format's versions, read alike
    encoding: str = "latin-1"         # how the JSON dump carries the source bytes (all 256)
    indent: str = "  "                # a document built from nothing is indented so
    declaration: str = '<?xml version="1.0" encoding="UTF-8"?>'
    space_before_slash: bool = False  # True: empty elements end in " />", not "/>"
    # record runs that alternate in the file ((a, b)* below one parent): a document built
    # from data writes their i-th records together
    interleaved: tuple[tuple[str, tuple[str, ...]], ...] = ()
    # deeper nesting is XML_TOO_DEEP before any walk; past libxml2's own limit (256) the
    # parser runs with huge_tree (deep node hierarchies are real in some formats)
    max_depth: int = 256
    # True: an element whose children of different tags interleave (<a/><b/><a/>) keeps
    # their tags in document order under ORDER ("#order"); a document built from data
    # makes its children in that order, an edit that changes it reorders them
    keep_order: bool = False
    # True: an element's text may pass libxml2's 10 MB limit (long arrays of numbers)
    huge_text: bool = False

    def binding(self, parent: str, record: str) -> Records | None:
        return self.bindings().get((parent, record))

    def bindings(self) -> dict:
        found = self.__dict__.get("_bindings")      # kept on the instance: hashing a grammar
        if found is None:                           # per element would cost more than parsing
            found = {(r.parent, r.record): r for r in self.records}
            object.__setattr__(self, "_bindings", found)
        return found

    def bound_under(self, parent: str) -> tuple[Records, ...]:
        found = self.__dict__.get("_bound_under")     # asked once an element: kept as bindings
        if found is None:
            found = {}
            for r in self.records:
                found.setdefault(r.parent, []).append(r)
            found = {k: tuple(v) for k, v in found.items()}
            object.__setattr__(self, "_bound_under", found)
        return found.get(parent, ())

    def read_namespaces(self) -> tuple:
        """The namespaces a root may be in: the grammar's and every read version's."""
        return tuple(dict.fromkeys([self.namespace, *(v.namespace for v in self.versions
                                                      if not v.unread)]))

    def text_array(self, tag: str) -> TextArray | None:
        found = self.__dict__.get("_text_arrays")
        if found is None:
            found = {a.tag: a for a in self.text_arrays}
            object.__setattr__(self, "_text_arrays", found)
        return found.get(tag)


# ---------------------------------------------------------------------------------------------
# reading

_LIBXML_DEPTH = 256          # libxml2's nesting limit without XML_PARSE_HUGE


def _parser(max_depth: int = _LIBXML_DEPTH, huge_text: bool = False) -> etree.XMLParser:
    # never a DTD, an entity's expansion or the network: what a file names is not fetched
    return etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                           huge_tree=max_depth > _LIBXML_DEPTH or huge_text,
                           remove_blank_text=False,
                           remove_comments=False, remove_pis=False, strip_cdata=False)


def parse_tree(data: bytes, max_depth: int = _LIBXML_DEPTH,
               huge_text: bool = False) -> etree._ElementTree:
    """The element tree; ParseError (XML_TOO_DEEP when the elements nest deeper than
    `max_depth`) with line:column when the bytes are not a well-formed document.
    `huge_text`: texts past libxml2's 10 MB limit are read (huge_tree; the depth is then
    checked here, not by libxml2)."""
    try:
        root = etree.fromstring(bytes(data), _parser(max_depth, huge_text))
    except etree.XMLSyntaxError as e:
        line, column = e.position if e.position else (None, None)
        if e.code == etree.ErrorTypes.ERR_RESOURCE_LIMIT and "depth" in e.msg:
            raise _too_deep(max_depth, line, column) from None
        raise ParseError(f"not well-formed XML: {e.msg.split(', line ')[0]}", line=line,
                         column=column, path="/") from None
    except (ValueError, TypeError) as e:          # lxml's own complaints about the input
        raise ParseError(f"not XML: {e}", path="/") from None
    deeper = None if max_depth == _LIBXML_DEPTH and not huge_text and _libxml_limits_depth() \
        else _below_depth(max_depth)(root)
    if deeper:
        raise _too_deep(max_depth, deeper[0].sourceline, None)
    return root.getroottree()


@lru_cache(maxsize=None)
def _libxml_limits_depth() -> bool:
    """Whether this libxml2 refuses elements nested deeper than _LIBXML_DEPTH itself (then
    the XPath below, a tenth of a large file's parse, is not needed for that depth)."""
    def nested(n):
        return b"<a>" * n + b"</a>" * n
    try:
        etree.fromstring(nested(_LIBXML_DEPTH), _parser())
    except etree.XMLSyntaxError:
        return False
    try:
        etree.fromstring(nested(_LIBXML_DEPTH + 1), _parser())
    except etree.XMLSyntaxError as e:
        return e.code == etree.ErrorTypes.ERR_RESOURCE_LIMIT and "depth" in e.msg
    return False


@lru_cache(maxsize=None)
def _below_depth(depth: int) -> etree.XPath:
    """The first element below `depth` levels: one XPath step a level, all in libxml2."""
    return etree.XPath("(/*" + "/*" * depth + ")[1]")


def _too_deep(max_depth: int, line: int | None, column: int | None) -> ParseError:
    return ParseError(f"the elements nest deeper than {max_depth} levels", code="XML_TOO_DEEP",
                      line=line, column=column, path="/")


def doctype_findings(tree: etree._ElementTree, data: bytes) -> list:
    """XML_DOCTYPE_ENTITY for each entity the DOCTYPE declares and for an external DTD it
    names: kept as written, never expanded or fetched."""
    info = tree.docinfo
    dtd = info.internalDTD
    named = [f"an external DTD {info.system_url!r}"] if info.system_url else []
    named += [f"entity {e.name!r} ({f'SYSTEM {e.system_url!r}' if e.system_url else repr(e.orig)})"
              for e in (dtd.iterentities() if dtd is not None else ())]
    if not named:
        return []
    at = data.find(b"<!DOCTYPE")
    line = data.count(b"\n", 0, at) + 1 if at >= 0 else None
    return [code("XML_DOCTYPE_ENTITY")(declaration=d, line=line, path="/") for d in named]


def children(d: dict | None, key: str) -> list:
    """The element dicts of an element's `key` children in the document's data (none when
    it has none or `d` is no element)."""
    value = d.get(key) if isinstance(d, dict) else None
    return [x for x in value if isinstance(x, dict)] if isinstance(value, list) else []


def child(d: dict | None, key: str) -> dict | None:
    """The first of an element's `key` children, or None."""
    found = children(d, key)
    return found[0] if found else None


def in_order(d: dict | None) -> list[tuple[str, dict]]:
    """An element's element children as (tag, element) in document order (its ORDER where
    tags interleave, else run after run)."""
    if not isinstance(d, dict):
        return []
    seen: dict[str, int] = {}
    out = []
    for tag in _child_order(d):
        i = seen.get(tag, 0)
        seen[tag] = i + 1
        value = d.get(tag)
        if isinstance(value, list) and i < len(value) and isinstance(value[i], dict):
            out.append((tag, value[i]))
    return out


def local(tag: str) -> str:
    return tag.rpartition("}")[2] if tag[:1] == "{" else tag


class _AttributeKeys(dict):
    """attribute name -> its key in an element's data ("@name"), made once a name."""

    def __missing__(self, name: str) -> str:
        key = self[name] = f"@{name}"
        return key


class _Reader:
    def __init__(self, grammar: XmlGrammar, source: "Source"):
        self.g = grammar
        self.source = source
        self.findings: list = []
        self.ns = {"m": grammar.namespace} if grammar.namespace else None
        self.xpaths: dict[str, etree.XPath] = {}
        self._plans: dict[str, tuple] = {}         # tag -> _plan's
        self._names = _AttributeKeys()
        self._record_tags: dict[str, dict] = {}    # tag -> {qualified record tag: record}
        self._later: list = []                     # few records read together (_read_later)
        self.prefetched: dict = {}                 # element -> text_numbers of its text

    def step(self, tag: str) -> str:
        return "/".join(f"m:{t}" if self.ns else t for t in tag.split("/"))

    def xpath(self, el, expr: str):
        fn = self.xpaths.get(expr)
        if fn is None:
            fn = self.xpaths[expr] = etree.XPath(expr, namespaces=self.ns, smart_strings=False)
        return fn(el)

    def element(self, root, ptr: str) -> dict:
        """The element's data. Each element is a task on an explicit stack, not a recursive
        call: the nesting is the file's. Tasks run in document order (findings keep it): an
        element's own (its attributes, text, the slots of its children), then its children's,
        then its records (`_bound`). What depends on the tag alone is worked out once a tag
        (`_plan`); an element of no bound records is read here, in the loop."""
        top = [None]
        pending: list = [(root, root.tag, ptr, top, 0)]
        plans, names, keep_order = self._plans, self._names, self.g.keep_order
        while pending:
            task = pending.pop()
            if type(task) is not tuple:
                task()                                  # a parent's records
                continue
            el, full, ptr, holder, at = task
            plan = plans.get(full) or self._plan(full)
            out = {names[k]: v for k, v in el.items()}
            if plan[1] is not None:                     # (MathML inside, say)
                out[NS] = plan[1]
            if plan[2] is not None:
                out["#text"] = self.array(el, plan[2], ptr)
            else:
                text = el.text
                if text and text.strip():
                    out["#text"] = text
            holder[at] = out
            if plan[3]:
                self._bound(el, plan[0], plan[3], out, ptr, holder, at, pending)
            elif len(el):
                tasks = []
                order, mixed = [], False        # the children's tags in order; a tag seen again
                for child in el.iterchildren(etree.Element):
                    tag = child.tag
                    key = (plans.get(tag) or self._plan(tag))[0]
                    if keep_order:
                        mixed |= bool(order) and key != order[-1] and key in out
                        order.append(key)
                    items = out.get(key)
                    if items is None:
                        items = out[key] = []
                    tasks.append((child, tag, f"{ptr}/{key}/{len(items)}", items, len(items)))
                    items.append(None)
                if mixed:
                    out[ORDER] = order
                tasks.reverse()
                pending += tasks
        self._read_later()
        return top[0]

    def _read_later(self) -> None:
        """The few records of many parents whose fields are each one number attribute (a
        keyframe's poserefs), read all of one binding at once, each parent's rows a view of
        them; where one value is missing or no number, each parent as records() reads it,
        its findings where they would have come."""
        groups: dict = {}
        for item in self._later:
            groups.setdefault(id(item[0]), []).append(item)
        self._later = []
        late = []                                     # (findings index, findings)
        for items in groups.values():
            b = items[0][0]
            table = _few_records(b, [e for item in items for e in item[1]])
            if table is not None:
                at = 0
                for _, few, data, _, _, _ in items:
                    data[b.record] = table[at:at + len(few)]
                    at += len(few)
                continue
            for _, few, data, el, ptr, where in items:
                found, self.findings = self.findings, []
                try:
                    data[b.record] = self.records(el, b, f"{ptr}/{b.record}", few)
                finally:
                    found, self.findings = self.findings, found
                if found:
                    late.append((where, found))
        if late:
            late.sort(key=lambda p: p[0])             # stable: the order they were read in
            merged, at = [], 0
            for where, found in late:
                merged += self.findings[at:where] + found
                at = where
            self.findings = merged + self.findings[at:]

    def _plan(self, full: str) -> tuple:
        """(local name, namespace to keep or None, text array, bound records) of a tag."""
        tag = local(full)
        namespace = full[1:full.index("}")] if full[:1] == "{" else None
        plan = self._plans[full] = (tag, None if namespace == self.g.namespace else
                                    namespace or "", self.g.text_array(tag),
                                    self.g.bound_under(tag))
        return plan

    def _bound(self, el, tag: str, bound: tuple, out: dict, ptr: str, holder: list, at: int,
               pending: list) -> None:
        """An element with bound records: its other children are tasks on `pending`, then its
        records one more, which puts its data in file order of its children's first ones."""
        members = None          # a few children: their records, listed here
        if len(el) <= _FEW:     # Python over a few children costs less than XPaths
            records = self._record_tags.get(tag)
            if records is None:
                records = self._record_tags[tag] = {_qualified(self.g, b.record): b.record
                                                    for b in bound}
            members = {r: [] for r in records.values()}
            first = dict.fromkeys(members, 1 << 62)
            children, where = [], []
            i = 0
            for c in el.iterchildren(etree.Element):
                r = records.get(c.tag)
                if r is None:
                    children.append(c)
                    where.append(i)
                else:
                    if not members[r]:
                        first[r] = i
                    members[r].append(c)
                i += 1
        else:                   # the records are read by records(), never one by one here
            skip = " or ".join(f"self::{self.step(b.record)}" for b in bound)
            children = self.xpath(el, f"*[not({skip})]")
            where = None
            first = {}          # a run's key goes where its first record is
            for b in bound:
                if b.record not in first:
                    first[b.record] = int(self.xpath(el, f"count({self.step(b.record)}[1]"
                                                         "/preceding-sibling::*)")) \
                        if self.xpath(el, f"boolean({self.step(b.record)}[1])") else 1 << 62
        keys_at = {}
        tasks = []
        order, mixed = [], False        # the children's tags in order; a tag seen again later
        plans = self._plans
        for j, child in enumerate(children):
            full = child.tag
            key = (plans.get(full) or self._plan(full))[0]
            if self.g.keep_order:
                mixed |= bool(order) and key != order[-1] and key in out
                order.append(key)
            items = out.setdefault(key, [])
            if len(items) == 0:
                keys_at[key] = where[j] if where is not None else \
                    int(self.xpath(child, "count(preceding-sibling::*)"))
            tasks.append((child, full, f"{ptr}/{key}/{len(items)}", items, len(items)))
            items.append(None)
        if mixed:
            out[ORDER] = order

        if not tasks:           # no child to read first: the records now
            self._with_records(el, bound, members, first, keys_at, out, ptr, holder, at)
            return
        pending.append(partial(self._with_records, el, bound, members, first, keys_at, out,
                               ptr, holder, at))
        tasks.reverse()
        pending += tasks

    def _with_records(self, el, bound: tuple, members: dict | None, first: dict,
                      keys_at: dict, out: dict, ptr: str, holder: list, at: int) -> None:
        """The element's records, its data's keys then put in file order of the first child
        of each (its other children's, `keys_at`, and its records', `first`)."""
        arrays, later, cuts = {}, [], self.source.cuts
        for b in bound:
            record = b.record
            if record in out:
                continue
            few = members[record] if members else None
            if few is not None and not few:              # none (a cut run leaves one)
                arrays[record] = np.zeros(0, _empty_dtype(b))
            elif few and len(few) < _SCAN_MIN and _plain_dtype(b) is not None and \
                    not (cuts and (el, record) in cuts):
                arrays[record] = None                        # read with all such (_later)
                later.append((b, few))
            else:
                arrays[record] = self.records(el, b, f"{ptr}/{record}", few)
        if keys_at:
            order = sorted([*((i, k) for k, i in keys_at.items()),
                            *((first[k], k) for k in arrays)], key=lambda p: p[0])
            attrs = {k: v for k, v in out.items() if k.startswith(("@", "#"))}
            data = holder[at] = {**attrs, **{k: out[k] if k in out else arrays[k]
                                             for _, k in order}}
        else:                   # out holds attributes and text alone: the records after them
            data = out
            for k in sorted(arrays, key=first.__getitem__):
                data[k] = arrays[k]
        for b, few in later:
            self._later.append((b, few, data, el, ptr, len(self.findings)))

    # -- bound records ------------------------------------------------------------------------

    def records(self, parent, b: Records, ptr: str, members: list | None = None) -> np.ndarray:
        """The parent's `b.record` children as one array; `members`: those children, when
        the caller has listed them (a parent of a few children: read without XPath)."""
        if self.source.cuts:
            cut = self.source.cuts.get((parent, b.record))
            if cut is not None:                          # read with every run alike
                return cut
        if members is not None:
            n = len(members)
            if not n:
                return np.zeros(0, _empty_dtype(b))
            if n < _SCAN_MIN:
                few = _few_records(b, members)
                if few is not None:
                    return few
        rec = self.step(b.record)
        elements = members                               # fetched only for irregular records
        n = len(members) if members is not None else int(self.xpath(parent, f"count({rec})"))
        columns = []
        if not n:
            return np.zeros(0, _empty_dtype(b))
        scan = _Scan(self, parent, b.record, n) if n >= _SCAN_MIN else None
        for f in b.fields:
            if f.repeat:
                k = scan.repeats(f.child) if scan else None
                if k is None and members is not None:
                    q = _qualified(self.g, f.child)
                    k = max((sum(1 for _ in e.iterchildren(q)) for e in members), default=0)
                k = self._repeats(parent, rec, f, n) if k is None else k
                occurrences = [(f"{f.name}_{i}", f"{f.child}[{i + 1}]") for i in range(k)]
            else:
                occurrences = [(f.name, f.child)]
            for name, child in occurrences:
                fast = scan.column(f, child) if scan else None
                if fast is not None:                     # read from the bytes, no XPath
                    if len(fast):
                        columns.append((name, fast))
                    continue
                # the first such child of each record: at most one value per record, so n
                # values mean every record has it (a second such child is the XSD's business)
                steps = [p if "[" in p else f"{p}[1]" for p in child.split("/")] if child else []
                where = "/".join([rec, *(self.step(p) for p in steps)])
                cells, present = [], []
                for j, attr in enumerate(f.attrs):
                    if members is not None:              # as the XPath below finds them
                        raw = [_attr_of(self, e, child, attr) for e in members]
                        raw = raw if raw.count(None) < n else []
                    else:
                        raw = self.xpath(parent, f"{where}/@{attr}")
                    if j == 0 and not raw and child and not (
                            any(_child_at(self, e, child) is not None for e in members)
                            if members is not None else self.xpath(parent, f"boolean({where})")):
                        break                            # no record has the child: no column
                    if len(raw) == n:
                        present.append(n > 0)
                    elif not raw:                        # no record has this attribute
                        raw = [None] * n
                        present.append(False)
                    else:                                # some record lacks it: one by one
                        if elements is None:
                            elements = list(parent.iterchildren(_qualified(self.g, b.record)))
                        raw = [_attr_of(self, e, child, attr) for e in elements]
                        present.append(True)
                    cells.append(raw)
                if not cells or (child and not any(present)):
                    continue
                columns.append((name, self._convert(parent, b, f, cells, present, n, ptr, name)))
        return _structured(columns, n)

    def _repeats(self, parent, rec: str, f: AttrField, n: int) -> int:
        """How many times the child repeats in the record that has it most: two counts when
        every record has the same number, else a binary search on 'some record has an i-th
        one' (log steps, not one per child)."""
        base = self.step(f.child)
        total = int(self.xpath(parent, f"count({rec}/{base})"))
        if n and total % n == 0 and total and \
                int(self.xpath(parent, f"count({rec}/{base}[{total // n}])")) == n:
            return total // n
        lo, hi = 0, total
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if self.xpath(parent, f"boolean({rec}/{base}[{mid}])"):
                lo = mid
            else:
                hi = mid - 1
        return lo

    def _convert(self, parent, b: Records, f: AttrField, cells, present, n, ptr, name):
        if f.split:
            return self._split(parent, b, f, cells[0], n, ptr, name)
        width = len(cells)
        if f.vector and f.child:                        # trailing attributes no record uses
            while width > 1 and not present[width - 1]:
                width -= 1
        cols = [self._numbers(parent, b, f, c, ptr, name, f.attrs[i]) for i, c in
                enumerate(cells[:width])]
        if not f.vector:
            return cols[0]
        return np.stack(cols, axis=1) if cols else np.zeros((n, 0))

    def _numbers(self, parent, b, f, raw: list, ptr, name, attr) -> np.ndarray:
        if f.kind == STRING:
            values = ["" if v is None else v for v in raw]
            width = max((len(v) for v in values), default=1)
            return np.array(values, dtype=f"U{max(width, 1)}")
        dtype = np.float64 if f.kind == FLOAT else np.int64
        if raw.count(None) == len(raw):                  # no record has it
            return np.full(len(raw), np.nan if f.kind == FLOAT else ABSENT_INT, dtype)
        if None not in raw:
            try:
                return np.array(raw, dtype=dtype)
            except (ValueError, OverflowError):
                pass
        out = np.empty(len(raw), dtype)
        for i, v in enumerate(raw):                      # irregular input only
            out[i] = self._number(v, f.kind, parent, b, ptr, i, name, attr)
        return out

    def _number(self, v, kind, parent, b, ptr, i, name, attr):
        absent = np.nan if kind == FLOAT else ABSENT_INT
        if v is None:
            return absent
        x = _number_of(v, kind)
        if x is None:
            el = _nth_child(parent, _qualified(self.g, b.record), i)
            line, column = self.source.where(el) if el is not None else (None, None)
            what = "an integer" if kind == INT else "a number"
            self.findings.append(code("XML_NUMBER")(
                element=b.record, attribute=attr, value=v[:40], expected=what,
                path=f"{ptr}/{i}/{name}", line=line, column=column))
            return absent
        return x

    def _split(self, parent, b, f, raw: list, n, ptr, name) -> np.ndarray:
        if None not in raw:
            tokens = " ".join(raw).split()
            if len(tokens) == n * f.split:
                try:
                    return np.array(tokens, np.float64).reshape(n, f.split)
                except ValueError:
                    pass
        out = np.full((n, f.split), np.nan)
        for i, v in enumerate(raw):                      # mixed widths or bad numbers only
            for j, token in enumerate((v or "").split()[:f.split]):
                out[i, j] = self._number(token, FLOAT, parent, b, ptr, i, name, f.attrs[0])
        used = int(np.max(np.sum(~np.isnan(out), axis=1), initial=0)) if n else f.split
        return out[:, :max(used, 1)] if n else out

    # -- text arrays ----------------------------------------------------------------------

    def prefetch(self, root) -> None:
        """Long number texts (1M characters or more, two of them at least) converted ahead
        by `text_numbers`, in two lanes of about equal work: one in a second thread, one in
        this (numpy's bulk steps release the GIL), for `array` to take. Only the texts go to
        the thread (lxml stays in this one); findings are still made by `array`, in document
        order. Only where a core is spare (`_spare_core`): else `array` reads each in turn."""
        arrays = {a.tag: a.kind for a in self.g.text_arrays if a.kind in (FLOAT, INT)}
        if _WORKERS < 2 or not arrays or len(self.source.data) < 2 * _THREADED_TEXT or \
                not _spare_core():
            return
        big = [(el, text, arrays[local(el.tag)])
               for el in root.iter(*(f"{{*}}{tag}" for tag in arrays))
               if len(text := el.text or "") >= _THREADED_TEXT]
        if len(big) < 2:
            return
        lanes, work = ([], []), [0, 0]       # the longest first, each to the lighter lane
        for item in sorted(big, key=lambda b: -len(b[1]) * _TEXT_COST[b[2]]):
            k = int(work[1] < work[0])
            lanes[k].append(item)
            work[k] += len(item[1]) * _TEXT_COST[item[2]]

        def convert(lane):
            return [(el, text_numbers(text, kind)) for el, text, kind in lane]
        from concurrent.futures import ThreadPoolExecutor
        with ThreadPoolExecutor(1) as pool:
            other = pool.submit(convert, lanes[1])
            self.prefetched = dict(convert(lanes[0]) + other.result())

    def array(self, el, a: TextArray, ptr: str) -> np.ndarray:
        """The element's text as an array: numbers by `text_numbers` (or as `prefetch`
        read them), true/false and names by one split. Malformed tokens are found token by
        token, only when there are some."""
        text = el.text or ""
        if a.kind in (FLOAT, INT) and len(text) <= _SHORT_TEXT and \
                _SHORT_FORM[a.kind].fullmatch(text):  # a few plain numbers: one call each
            values = np.array(list(map(float if a.kind == FLOAT else int, text.split())),
                              a.dtype) if text.strip() else np.zeros(0, a.dtype)
            self._array_count(el, a, len(values), ptr)
            return values
        if a.kind in (FLOAT, INT):
            values, form = self.prefetched.pop(el) if el in self.prefetched else \
                text_numbers(text, a.kind)
            if values is None:
                values = self._array_tokens(el, a, text, ptr)
            elif form is not None and len(text) >= _FORM_KEPT:
                self.source.forms[el] = form
        else:
            values = tokens = np.array(_XML_TOKEN.findall(text), dtype=str)
            if a.kind == BOOL:
                values = (tokens == "true") | (tokens == "1")
                if (~values & (tokens != "false") & (tokens != "0")).any():
                    values = self._array_tokens(el, a, text, ptr)
        self._array_count(el, a, len(values), ptr)
        return values

    def _array_tokens(self, el, a: TextArray, text: str, ptr: str) -> np.ndarray:
        tokens = list(_XML_TOKEN.finditer(text))
        out = np.zeros(len(tokens), a.dtype)
        absent = {FLOAT: np.nan, INT: ABSENT_INT, BOOL: False}[a.kind]
        for i, m in enumerate(tokens):               # malformed input only
            x = _number_of(m.group(), a.kind) if a.kind != BOOL else \
                {"true": True, "1": True, "false": False, "0": False}.get(m.group())
            if x is None:
                line, column = self.source.text_position(el, m.start())
                self.findings.append(code("XML_ARRAY_VALUE")(
                    element=local(el.tag), token=m.group()[:40], index=i,
                    expected=_EXPECTED[a.kind], path=f"{ptr}/#text/{i}", line=line,
                    column=column))
                x = absent
            out[i] = x
        return out

    def _array_count(self, el, a: TextArray, n: int, ptr: str) -> None:
        declared = el.get(a.count_attr) if a.count_attr else None
        if declared is None or _number_of(declared, INT) == n:
            return
        line, column = self.source.where(el)
        self.findings.append(code("XML_ARRAY_COUNT")(
            element=local(el.tag), attribute=a.count_attr, value=declared[:40], actual=n,
            path=f"{ptr}/@{a.count_attr}", line=line, column=column))


def _number_of(v: str, kind: str):
    """The number a token or attribute spells, or None where it is malformed."""
    try:
        x = float(v) if kind == FLOAT else int(v.strip())
    except (ValueError, OverflowError):
        return None
    if kind == INT and not -2 ** 63 < x < 2 ** 63:
        return None
    if kind == FLOAT and "_" in v:              # Python's float() takes 1_0
        return None
    return x


_XML_TOKEN = re.compile(r"[^ \t\r\n]+")          # XML's whitespace separates list items
# a short list text read token by token: decimals (Python's float rounds them as strtod
# does), integers of at most 18 digits (in int64)
_SHORT_TEXT = 256
_SHORT_FORM = {
    FLOAT: re.compile(r"[ \t\r\n]*(?:[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
                      r"(?:[ \t\r\n]+|\Z))*"),
    INT: re.compile(r"[ \t\r\n]*(?:[+-]?[0-9]{1,18}(?:[ \t\r\n]+|\Z))*"),
}
_INT_MIN, _INT_MAX = np.iinfo(np.int64).min, np.iinfo(np.int64).max
_DIGITS_BLANKS = b"0123456789 \t\n\r"
_SIGNED_BYTES = _DIGITS_BLANKS + b"+-"


def _clamped(values: np.ndarray) -> bool:
    """Whether an integer read may have been clamped by numpy (a value past int64)."""
    return bool(len(values)) and (values.min() == _INT_MIN or values.max() == _INT_MAX)


# threads reading long number texts, this one too; numpy 1.26 only warns at a malformed
# token in np.fromstring (an error in the main thread alone: textual.fromstring), so there
# the texts are read in this thread
_WORKERS = min(2, os.cpu_count() or 1) if np.lib.NumpyVersion(np.__version__) >= "2.0.0" \
    else 1
_THREADED_TEXT = 1 << 20                     # characters: a text from which it is read aside
_TEXT_COST = {FLOAT: 2, INT: 1}              # time a character, about
_FORM_KEPT = 1 << 12                         # characters: a text whose form Source.forms keeps


def _spare_core() -> bool:
    """Whether a second thread would find a core to itself: the system's load average
    (where it has one) leaves one free. On a machine busy with other work the two threads'
    hand-offs of the GIL wait on each other's preemption, and the read ahead measured a fifth
    slower than one thread alone (55 MB of number texts, load average 4 on 2 cores)."""
    try:
        return os.getloadavg()[0] < (os.cpu_count() or 1) - 0.5
    except (AttributeError, OSError):           # no load average (Windows): assume a core
        return True


def text_numbers(text: str, kind: str) -> tuple[np.ndarray | None, str | None]:
    """A text's whitespace-separated numbers, float64 (FLOAT) or int64 (INT), exactly as
    strtod and strtoll read them, and the form every token is known to have: "digits"
    (unsigned integers within int64), "integers" (signed) or "decimals" ([+-]digits, a point
    anywhere, no exponent), else None. (None, None) where a token is malformed (or an integer
    past int64): the caller finds which. Digits and blanks alone: one np.fromstring
    (`_digits_only`); integers: one np.fromstring once every token is [+-]digits; decimals:
    read_decimals (numpy's integer parsing, exact, faster than strtod), which refuses any
    other form (each token is then proved [+-]digits[.digits]); other numbers: read_numbers.
    Touches no lxml object (a second thread may run it)."""
    values = _digits_only(text) if kind == INT else None
    if values is not None:
        return values, "digits"
    # token_bounds wants a blank first; one last spares it appending the last token's end
    raw = b"".join((b" ", text.encode("utf-8"), b" "))
    buf = np.frombuffer(raw, np.uint8)
    starts, ends = token_bounds(buf)            # blanks: bytes to space, as XML's are
    if not len(starts):
        return np.zeros(0, np.float64 if kind == FLOAT else np.int64), "digits"
    if kind == INT:
        values = _signed(raw, buf, starts, ends)
        return (values, "integers") if values is not None else (None, None)
    values = read_decimals(raw, buf, starts, ends)   # every token [+-]digits[.digits]
    if values is not None:
        return values, "decimals"
    # exponents, inf, nan, long spellings; read_numbers leaves odd tokens to float(), which
    # takes 1_0 (strtod does not)
    values = read_numbers(raw, buf, starts, ends) if b"_" not in raw else None
    return values, None


def _signed(raw: bytes, buf: np.ndarray, starts: np.ndarray, ends: np.ndarray
            ) -> np.ndarray | None:
    """The integers of a text whose every token is [+-]digits (one np.fromstring, each token
    then read whole), None for any other (or a value past int64)."""
    if raw.translate(None, _SIGNED_BYTES):
        return None
    first = buf[starts]
    signed = (first == 45) | (first == 43)
    if int(np.count_nonzero(signed)) != raw.count(b"-") + raw.count(b"+") or \
            ((ends - starts)[signed] < 2).any():
        return None                             # a sign inside a token, or a lone sign
    values = fromstring(raw, np.int64)
    if values is None or len(values) != len(starts) or _clamped(values):
        return None                             # (numpy clamps integers past int64)
    return values


def _digits_only(text: str) -> np.ndarray | None:
    """The integers of a text of digits and XML blanks alone, by one np.fromstring: each
    token is then one unsigned integer, so the values are the tokens one for one (no token
    bounds needed to count them); None for any other text (signs included) or a clamped
    value, which the general read then takes."""
    raw = text.encode("utf-8")
    if raw.translate(None, _DIGITS_BLANKS):
        return None
    values = fromstring(raw, np.int64) if raw.strip() else np.zeros(0, np.int64)
    return None if values is None or _clamped(values) else values


_EXPECTED = {FLOAT: "a number", INT: "an integer", BOOL: "true, false, 1 or 0"}


_SCAN_MIN = 16          # records: a shorter run is read from the tree at once
_FEW = 32               # children: a parent with no more is read by Python, not XPath
_ALIKE_MIN = 1024       # records: a shorter run is read by its template's regex (numpy's
                        # fixed costs would outweigh the quotes' positions)
_TAG_END = re.compile(rb'(?:[^>"]|"[^"]*")*>')


def _record_end(data: bytes, start: int, rec: bytes, hi: int) -> int | None:
    """The end of the record whose start tag opens at `start`: its `/>`, or the first close
    tag of its name (a record holds no element of its own name)."""
    tag_end = _TAG_END.match(data, start + 1 + len(rec), hi)
    if tag_end is None:
        return None
    end = tag_end.end()
    if tag_end.group().endswith(b"/>"):
        return end
    close = data.find(b"</" + rec + b">", end, hi)
    return None if close < 0 else close + len(rec) + 3
_VALUES = re.compile(rb'"[^"]*"')
_BLANKS = re.compile(rb"\s+")


class _Scan:
    """Columns of regular records read from the source bytes instead of the tree: an XPath
    gathering 200 000 attribute strings costs ~0.2 s, one regex over the bytes for whole
    records ~0.1 s for all their attributes.

    Only where the bytes cannot mislead: an ASCII-compatible encoding, no namespace, and the
    parent's lines (a superset of the element: from its start line through the line of the
    next element after it) hold no `&`, `'`, `<!` or `<?`, so every `<` there starts a tag and
    every attribute value is the literal text between double quotes. The first record's text
    becomes a pattern (its tags, attribute names and order; any whitespace); every record in
    those lines must match it and they must be exactly the parent's n: then each group is one
    (child path, attribute) of every record. Otherwise (or when a value is not a number) the
    column is read from the tree as before."""

    _TOKEN = re.compile(rb'"[^"]*"|\s+|=|</?[^\s=/>"]+|/>|>|[^\s="<>/]+')

    def __init__(self, reader: "_Reader", parent, record: str, n: int):
        self.r, self.parent, self.record, self.n = reader, parent, record, n
        self._done = False
        self.groups: dict | None = None          # (path, attribute) -> values (or column)
        self.numbers = None                      # (values, pointed) of records alike
        self.paths: set = set()

    def _span(self) -> tuple[int, int] | None:
        """(start, end) in the source: offsets, not a slice (no copy of a large buffer)."""
        src, el = self.r.source, self.parent
        if src.encoding not in _SPLICEABLE or self.r.ns or not el.sourceline or \
                not re.fullmatch(r"[A-Za-z_][\w.-]*", self.record):
            return None
        nxt = el
        while nxt is not None and nxt.getnext() is None:
            nxt = nxt.getparent()
        nxt = None if nxt is None else nxt.getnext()
        line = (nxt.sourceline or 0) if nxt is not None else 0
        end = src.line_start(line + 1) if line and line + 1 <= src.line_count() else len(src.data)
        start = src.line_start(el.sourceline)
        # references, single quotes, comments, CDATA, PIs (bytes.find: 10x a regex's speed)
        if any(src.data.find(g, start, end) >= 0 for g in (b"&", b"'", b"<!", b"<?")):
            return None
        return start, end

    @staticmethod
    def _template(text: bytes):
        """The record's text as a pattern, and the (path, attribute) of each group: a path is
        ((tag, occurrence among its siblings of that tag), ...) below the record. None when
        the record has text other than whitespace (a quote there is no attribute). Records
        alike but for their values and blanks share one (cached)."""
        return _Scan._shape_template(_BLANKS.sub(b" ", _VALUES.sub(b'""', text)))

    @staticmethod
    @lru_cache(maxsize=256)
    def _shape_template(text: bytes):
        pattern, keys, stack, counts, name, in_tag = [], [], [], [{}], None, False
        for tok in _Scan._TOKEN.findall(text):
            if tok.isspace():
                pattern.append(rb"\s*")
            elif tok[:2] == b"</":
                pattern.append(re.escape(tok))
                stack.pop()
                counts.pop()
                in_tag = True                      # until its ">"
            elif tok[:1] == b"<":
                tag = tok[1:].decode("ascii", "replace")
                k = counts[-1][tag] = counts[-1].get(tag, 0) + 1
                stack.append((tag, k))
                counts.append({})
                pattern.append(re.escape(tok) + rb"(?=[\s/>])")
                in_tag = True
            elif not in_tag:
                return None
            elif tok[:1] == b'"':
                pattern.append(rb'"([^"]*)"')
                keys.append((tuple(stack[1:]), name))
            elif tok == b"=":
                pattern.append(rb"\s*=\s*")
            elif tok == b"/>":
                pattern.append(tok)
                stack.pop()
                counts.pop()
                in_tag = False
            elif tok == b">":
                pattern.append(tok)
                in_tag = False
            else:
                name = tok.decode("ascii", "replace")     # an attribute name
                pattern.append(re.escape(tok))
            if not stack and not in_tag:
                break
        return b"".join(pattern), keys

    def scan(self) -> None:
        self._done = True
        bounds = self._span() if BYTE_SCAN else None
        if bounds is None:
            return
        data, (lo, hi) = self.r.source.data, bounds
        rec = self.record.encode()
        start = re.compile(rb"<" + re.escape(rec) + rb"(?=[\s/>])")
        starts = len(start.findall(data, lo, hi))
        first = start.search(data, lo, hi)
        if starts != self.n or first is None:
            return
        end = _record_end(data, first.start(), rec, hi)
        if end is None:
            return
        try:
            template = self._template(data[first.start():end])
        except IndexError:                      # a close without its open: not a record's text
            return
        if template is None or not template[1]:
            return
        pattern, keys = template
        self.numbers = _alike(data, first.start(), end, hi, len(keys), self.n) \
            if self.n >= _ALIKE_MIN else None
        if self.numbers is not None:
            columns = range(len(keys))          # each key's column of the numbers
        else:
            enabled = gc.isenabled()
            gc.disable()        # a tuple a record: the collector would walk them again and again
            try:
                found = re.compile(pattern).findall(data, lo, hi)
                if len(found) != self.n:
                    return
                columns = list(zip(*found)) if len(keys) > 1 else [found]
                del found
            finally:
                if enabled:
                    gc.enable()
        self.adopt(keys, columns, self.numbers)
        self.r.source.runs[(self.parent, self.record)] = pattern, keys   # for the writer

    def adopt(self, keys: list, columns, numbers) -> None:
        """Takes the run's values: `columns` (one per key), or `numbers` (values, pointed)
        whose columns are the keys in order."""
        self._done = True
        self.numbers = numbers
        self.groups = {key: column for key, column in zip(keys, columns)}
        self.paths = {path for path, _ in keys}
        self.paths |= {path[:i] for path in self.paths for i in range(len(path))}

    def column(self, f: AttrField, child: str) -> np.ndarray | None:
        """The field's column; an empty array when no record has the child; None: not here."""
        if not self._done:
            self.scan()
        if self.groups is None:
            return None
        sources = self.sources(f, child)
        if sources is None:
            return None
        if not sources:
            return np.zeros(0)                           # no record has the child
        dtype = np.float64 if f.kind == FLOAT else np.int64
        chosen = [j for j in sources if j is not None]
        if self.numbers is not None:
            numbers, pointed = self.numbers
            if f.kind == INT and pointed[:, chosen].any():
                return None                              # "1.5" is no integer: the tree says so
            values = [numbers[:, j] if f.kind == FLOAT else numbers[:, j].astype(np.int64)
                      for j in chosen]
        else:
            values = _numbers_of(chosen, f.kind)
        if values is None:                               # not a number: the tree reports it
            return None
        cols, k = [], 0
        for j in sources:
            if j is not None:
                cols.append(values[k])
                k += 1
            else:
                cols.append(np.full(self.n, np.nan if f.kind == FLOAT else ABSENT_INT, dtype))
        return np.stack(cols, axis=1) if f.vector else cols[0]

    def sources(self, f: AttrField, child: str) -> list | None:
        """The group of each of the field's attributes at `child` (None: no record has it;
        trailing ones no record uses left out); [] when no record has the child; None when
        only the tree reads the field (strings, several numbers in one attribute)."""
        path = _key_path(child)
        if path not in self.paths and path != ():
            return []
        present = [(path, a) in self.groups for a in f.attrs]
        if child and not any(present):
            return []
        if f.kind == STRING or f.split:
            return None
        width = len(f.attrs)
        if f.vector and f.child:                         # trailing attributes no record uses
            while width > 1 and not present[width - 1]:
                width -= 1
        return [self.groups[(path, a)] if ok else None
                for a, ok in zip(f.attrs[:width], present[:width])]

    def repeats(self, child: str) -> int | None:
        """How many `child`s every record has (the records are alike), or None."""
        if not self._done:
            self.scan()
        if self.groups is None or "/" in child:
            return None
        return sum(1 for path in self.paths if len(path) == 1 and path[0][0] == child)


@lru_cache(maxsize=256)
def _key_path(child: str) -> tuple:
    """A field's child path ("rotate/axis", "texcoord[2]") as a template's keys name it:
    ((tag, occurrence), ...); () for the record itself."""
    return tuple((step.partition("[")[0], int(step.partition("[")[2].rstrip("]") or 1))
                 for step in child.split("/")) if child else ()


def _alike(data: bytes, first: int, end: int, hi: int, k: int, n: int):
    """(n, k) float64 values and (n, k) which are no [+-]digits integer, of n records
    that follow one another, each spelled as the first [first, end) is but for its values,
    with the same blanks alone between them (what the template's regex would find), when
    every value is one number (read_numbers); None otherwise (the regex then decides). No
    Python object per value."""
    whole = np.frombuffer(data, np.uint8)
    own = whole[first:end]
    q = np.flatnonzero(own == 34)
    if len(q) != 2 * k:
        return None
    region = whole[first:hi]
    quotes = np.flatnonzero(region == 34)[:2 * n * k]
    if len(quotes) != 2 * n * k:
        return None
    template = _VALUES.sub(b'""', data[first:end])                # the record, values empty
    if n > 1:
        second = int(quotes[2 * k]) - int(q[0])          # where the second record starts
        sep = data[end:first + second]
        if second < end - first or sep.strip():
            return None
    else:
        sep = b""
    stop = int(quotes[-1]) + 1 + (len(own) - 1 - int(q[-1]))   # the last record's end
    if stop > len(region):
        return None
    region = region[:stop]
    inside = _inside(quotes, stop)
    if region[~inside].tobytes() != sep.join([template] * n):
        return None
    del inside
    # the values alone, each after one blank (its opening quote blanked): every pass below
    # runs over them, not over the records' tags and names as well
    buf = region[_between(quotes[0::2] - 1, quotes[1::2], stop)]
    buf[buf == 34] = 32
    raw = buf.tobytes()
    starts, ends = token_bounds(buf)
    if len(starts) != n * k:
        return None
    values = read_numbers(raw, buf, starts, ends)
    if values is None:
        return None
    return values.reshape(n, k), _pointed(buf, starts).reshape(n, k)


def _pointed(buf: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Which tokens (starting at `starts` in a buffer of them and blanks) hold a point, an
    e or an inf: no [+-]digits integer."""
    if not len(starts):
        return np.zeros(0, bool)
    odd = buf == 46
    odd |= buf > 57
    return np.logical_or.reduceat(odd, starts)      # each token up to the next one's start


def _inside(quotes: np.ndarray, length: int) -> np.ndarray:
    """(length,) bool: the bytes between each pair of quotes (the quotes themselves out)."""
    return _between(quotes[0::2], quotes[1::2], length)


def _numbers_of(columns: list, kind: str) -> list[np.ndarray] | None:
    """Columns of attribute values (bytes) as numbers, all at once: decimals by read_decimals
    (exact: strtod's double), integers by one np.fromstring where every value is [+-]digits;
    any other spelling value by value, as np.array reads them. None where one is no number."""
    if not columns:
        return []
    n = len(columns[0])
    out = None
    if n * len(columns) >= _BULK:
        joined = b" " + b" ".join(itertools.chain.from_iterable(columns))
        buf = np.frombuffer(joined, np.uint8)
        starts, ends = token_bounds(buf)
        each = len(starts) == n * len(columns)              # a token a value
        if each and kind == FLOAT:
            out = read_numbers(joined, buf, starts, ends)
        elif each and (ends - starts).max() <= 18 and _INT_BYTES.take(buf).all():
            sign = (buf[starts] == 43) | (buf[starts] == 45)
            signs = (buf == 43) | (buf == 45)
            if int(signs.sum()) == int(sign.sum()) and not (sign & (ends - starts == 1)).any():
                out = fromstring(joined, np.int64)
                out = out if out is not None and len(out) == len(starts) else None
    if out is not None:
        return list(out.reshape(len(columns), n))
    dtype = np.float64 if kind == FLOAT else np.int64
    try:
        return [np.array(column, dtype=dtype) for column in columns]
    except (ValueError, OverflowError):
        return None


_BULK = 256                                         # values: fewer are quicker one by one
_INT_BYTES = np.zeros(256, bool)                    # digits, signs and blanks
_INT_BYTES[[*b"0123456789+- \t\r\n"]] = True


def _base(f: AttrField) -> np.dtype:
    return np.dtype({FLOAT: np.float64, INT: np.int64, STRING: "U1"}[f.kind])


def _few_records(b: Records, members: list) -> np.ndarray | None:
    """The records of a few members listed by the caller, when every field is one number
    attribute of the record itself and every record has each (a keyframe's poserefs): what
    records() makes of them, without its general walk; None for anything else."""
    dtype = _plain_dtype(b)
    if dtype is None:
        return None
    out = np.zeros(len(members), dtype)
    for f in b.fields:
        raw = [e.get(f.attrs[0]) for e in members]
        if None in raw:
            return None
        try:
            out[f.name] = np.array(raw, dtype=dtype[f.name])
        except (ValueError, OverflowError):
            return None                          # records() reports it where it stands
    return out


def _structured(columns: list, n: int) -> np.ndarray:
    """One record array of (name, column) pairs, in their order."""
    out = np.zeros(n, [(name, arr.dtype, arr.shape[1:]) for name, arr in columns])
    for name, arr in columns:
        out[name] = arr
    return out


def _cut_records(b: Records, keys: list, numbers: tuple) -> np.ndarray:
    """The records of runs cut out of the bytes (`numbers`: their (values, pointed), a row a
    record, a column a key), as records() reads a run alike; _NeedsTree where a field needs
    the tree (strings, several numbers in one attribute, "1.5" for an integer)."""
    plan = _cut_plan(b, tuple(keys))
    if plan is None:
        raise _NeedsTree
    dtype, fields = plan
    values, pointed = numbers
    out = np.zeros(len(values), dtype)
    for name, kind, vector, sources in fields:
        chosen = [j for j in sources if j >= 0]
        if kind == INT and chosen and pointed[:, chosen].any():
            raise _NeedsTree                         # "1.5" is no integer: the tree says so
        column = out[name]
        if len(chosen) == len(sources):              # every attribute there: one gather
            taken = values[:, sources] if vector else values[:, sources[0]]
            column[...] = taken if kind == FLOAT else taken.astype(np.int64)
            continue
        absent = np.nan if kind == FLOAT else ABSENT_INT
        for i, j in enumerate(sources):
            taken = absent if j < 0 else values[:, j] if kind == FLOAT else \
                values[:, j].astype(np.int64)
            if vector:
                column[:, i] = taken
            else:
                column[...] = taken
    return out


@lru_cache(maxsize=256)
def _cut_plan(b: Records, keys: tuple):
    """(dtype, [(field, kind, vector, key index of each attribute or -1)]) of records alike
    with these keys, as _Scan.column reads them; None where a field needs the tree."""
    scan = _Scan(None, None, b.record, 0)
    scan.adopt(list(keys), range(len(keys)), None)
    fields = []
    for f in b.fields:
        if f.repeat:
            k = scan.repeats(f.child)
            if k is None:
                return None
            occurrences = [(f"{f.name}_{i}", f"{f.child}[{i + 1}]") for i in range(k)]
        else:
            occurrences = [(f.name, f.child)]
        for name, child in occurrences:
            sources = scan.sources(f, child)
            if sources is None:
                return None
            if sources:                                  # ([]: no record has the child)
                fields.append((name, f.kind, f.vector, [-1 if j is None else j for j in sources]))
    dtype = np.dtype([(name, np.float64 if kind == FLOAT else np.int64,
                       (len(sources),) if vector else ()) for name, kind, vector, sources in fields])
    return dtype, fields


def _kept(b: Records, name: str, make: Callable):
    """What `make(b)` gives, kept on the binding (hashing a binding per parent would cost
    more than reading its records)."""
    found = b.__dict__.get(name, _kept)
    if found is _kept:
        found = make(b)
        object.__setattr__(b, name, found)
    return found


def _plain_dtype(b: Records) -> np.dtype | None:
    """The dtype of records whose fields are each one number attribute of the record."""
    def make(b):
        if not b.fields or any(f.child or f.repeat or f.split or len(f.attrs) != 1 or
                               f.kind not in (FLOAT, INT) for f in b.fields):
            return None
        return np.dtype([(f.name, _base(f)) for f in b.fields])
    return _kept(b, "_plain_dtype", make)


def _empty_dtype(b: Records) -> np.dtype:
    """The dtype of a parent's records when it has none: its own attributes' fields."""
    return _kept(b, "_empty_dtype", lambda b: np.dtype(
        [(f.name, _base(f), (len(f.attrs),) if f.vector else ())
         for f in b.fields if not f.child and not f.repeat]))


def _qualified(grammar: XmlGrammar, tag: str) -> str:
    return f"{{{grammar.namespace}}}{tag}" if grammar.namespace else tag


def in_namespace(grammar: XmlGrammar, namespace: str | None) -> XmlGrammar:
    """The grammar reading and writing elements in `namespace` (one of its versions')."""
    if namespace == grammar.namespace or not grammar.versions:
        return grammar
    return _in_namespace(grammar, namespace)


@lru_cache(maxsize=64)
def _in_namespace(grammar: XmlGrammar, namespace: str | None) -> XmlGrammar:
    return replace(grammar, namespace=namespace)


def as_read(grammar: XmlGrammar, doc: Document) -> XmlGrammar:
    """The grammar in the namespace of the document: the one it was read in, else the one of
    the version its root attribute names, else the grammar's own."""
    if not grammar.versions:
        return grammar
    namespace = doc.meta.get("namespace")
    if namespace is None and isinstance(doc.data, dict):
        namespace = next((v.namespace for v in grammar.versions if not v.unread and
                          doc.data.get(f"@{v.attr}") in v.values), grammar.namespace)
    return in_namespace(grammar, namespace)


def _root_namespace(grammar: XmlGrammar, root) -> XmlGrammar:
    """The grammar in the root's namespace; ParseError where the root is not the grammar's
    or is in a namespace no read version has (a version not read: its own code and words)."""
    namespace = etree.QName(root).namespace
    if local(root.tag) != grammar.root:
        raise ParseError(f"the root element is <{local(root.tag)}>, a {grammar.name} file has "
                         f"<{grammar.root}>", line=root.sourceline, column=1, path="/")
    if not grammar.namespace and not grammar.versions:
        return grammar
    for v in grammar.versions:
        if v.unread and namespace == v.namespace:
            raise ParseError(v.unread.format(namespace=namespace,
                                             value=root.get(v.attr, "")),
                             code=v.code, line=root.sourceline, column=1, path="/")
    known = grammar.read_namespaces()
    if namespace not in known:
        raise ParseError(f"the root <{grammar.root}> is in " + (
            f"namespace {namespace!r}" if namespace else "no namespace") + f"; a "
            f"{grammar.name} file's is in {' or '.join(repr(k) for k in known)}",
            line=root.sourceline, column=1, path="/")
    return in_namespace(grammar, namespace)


def _attr_of(reader: _Reader, el, child: str, attr: str):
    el = _child_at(reader, el, child)
    return None if el is None else el.get(attr)


def _child_at(reader: _Reader, el, child: str):
    """The record's element at path `child` ("rotate/axis", "texcoord[2]"; "" the record):
    the first (or the given) such child at each step, or None."""
    if child:
        for part in child.split("/"):
            index = 0
            if "[" in part:
                part, index = part.split("[")[0], int(part.split("[")[1].rstrip("]")) - 1
            el = _nth_child(el, _qualified(reader.g, part), index)
            if el is None:
                return None
    return el


def _nth_child(el, tag: str, i: int):
    for j, child in enumerate(el.iterchildren(tag)):
        if j == i:
            return child
    return None


# ---------------------------------------------------------------------------------------------
# the source: bytes, lines and the start tags (for columns and for splicing edits)

_MARKUP = re.compile(rb"<!--.*?-->|<\?.*?\?>|<!\[CDATA\[.*?\]\]>|<!DOCTYPE(?:[^\[>]|\[.*?\])*>"
                     rb"|</[^>]*>|<([^\s/>!?]+)((?:[^>\"']|\"[^\"]*\"|'[^']*')*)>", re.S)
_ATTR = re.compile(rb"([^\s=/>]+)\s*=\s*(\"[^\"]*\"|'[^']*')")
_SPLICEABLE = {"utf-8", "utf8", "ascii", "us-ascii", "iso-8859-1", "latin-1", "latin1",
               "windows-1252", "cp1252"}
_QUOTED_TAG_END = re.compile(rb"(?:[^>\"']|\"[^\"]*\"|'[^']*')*>")
_NAME_START = np.zeros(256, bool)                 # bytes an element name may start with
_NAME_START[[*range(65, 91), *range(97, 123), ord("_"), ord(":"), *range(128, 256)]] = True


def _encoding_of(data: bytes, declared: str | None) -> str:
    """The document's encoding, lower case: a UTF-16 byte order mark or the first `<` in
    two bytes say UTF-16 whatever the declaration says (libxml2 reads such bytes so and
    reports the declared or default name, whose offsets would not be the bytes')."""
    head = bytes(data[:2])
    if head in (b"\xff\xfe", b"\xfe\xff", b"<\x00", b"\x00<"):
        return "utf-16"
    return (declared or "UTF-8").lower()


class Source:
    def __init__(self, data: bytes, tree: etree._ElementTree):
        self.data = data
        self.tree = tree
        self.encoding = _encoding_of(data, tree.docinfo.encoding)
        self._lines = None
        self._tags = None
        self.runs: dict = {}       # (parent, record tag) -> (pattern, keys): runs _Scan read
        self.cuts: dict = {}       # (parent, record tag) -> records of runs cut out before the parse
        self.forms: dict = {}      # element -> the form of its long number text (text_numbers)

    def line_start(self, line: int) -> int:
        if self._lines is None:
            buf = np.frombuffer(self.data, np.uint8)
            self._lines = np.concatenate([[0], np.flatnonzero(buf == 10) + 1])
        return int(self._lines[min(max(line, 1), len(self._lines)) - 1])

    def line_count(self) -> int:
        self.line_start(1)
        return len(self._lines)

    def where(self, el) -> tuple[int | None, int | None]:
        """Line and column (1-based, in bytes of the line) of an element's start tag."""
        line = el.sourceline
        if not line:
            return None, None
        if self.encoding not in _SPLICEABLE:
            return line, 1
        start = self.line_start(line)
        end = self.data.find(b"\n", start)
        text = self.data[start:end if end >= 0 else len(self.data)]
        starts = [m.start() for m in re.finditer(rb"<(?![/!?])", text)]
        if len(starts) <= 1:
            return line, (starts[0] + 1) if starts else 1
        k, p = 0, el                 # how many start tags precede it on its line
        for _ in range(10000):
            p = _previous(p)
            if p is None or p.sourceline != line:
                break
            k += 1
        return line, starts[min(k, len(starts) - 1)] + 1

    def tags(self) -> np.ndarray | None:
        """Where every element's start tag starts, in document order, or None when the bytes
        cannot be scanned reliably (then edits go through the serialiser). A `<` before a
        name character starts a tag, except inside comments, CDATA, PIs or a DOCTYPE: those
        only add, so a count equal to the tree's proves the list exact (else a full scan)."""
        if self._tags is None:
            self._tags = np.zeros(0, np.int64)
            if self.encoding in _SPLICEABLE:
                buf = np.frombuffer(self.data, np.uint8)
                lt = np.flatnonzero(buf == 60)
                after = buf[np.minimum(lt + 1, len(buf) - 1)]
                starts = lt[_NAME_START[after] & (lt + 1 < len(buf))]
                elements = int(self.tree.getroot().xpath("count(//*)"))
                if len(starts) != elements:
                    starts = np.array([m.start() for m in _MARKUP.finditer(self.data)
                                       if m.group(1) is not None], np.int64)
                if len(starts) == elements:
                    self._tags = starts
        return self._tags if len(self._tags) else None

    def forms_at(self) -> dict:
        """The forms of the long number texts read (text_numbers: "digits", "integers",
        "decimals"), by where their element's start tag starts; empty where the bytes
        cannot be scanned."""
        tags = self.tags() if self.forms else None
        if tags is None:
            return {}
        return {int(tags[int(el.xpath("count(preceding::*) + count(ancestor::*)"))]): form
                for el, form in self.forms.items()}

    def tag(self, start: int) -> tuple[int, int]:
        """(start, end) of the start tag at `start`."""
        return start, _QUOTED_TAG_END.match(self.data, start + 1).end()

    def text_span(self, el, start: int | None = None) -> tuple[int, int] | None:
        """(start, end) in the source of the text of an element that holds only text (and
        whose start tag is at `start`, when known), or None: it holds elements, comments,
        CDATA or processing instructions, or it is empty (`<p/>`), or the bytes cannot be
        scanned."""
        if len(el) or self.encoding not in _SPLICEABLE:
            return None
        if start is None:
            tags = self.tags()
            if tags is None:
                return None
            start = int(tags[int(el.xpath("count(preceding::*) + count(ancestor::*)"))])
        _, begin = self.tag(start)
        end = self.data.find(b"<", begin)
        if self.data[begin - 2:begin] == b"/>" or self.data[end:end + 2] != b"</":
            return None
        return begin, end

    def text_position(self, el, at: int) -> tuple[int | None, int | None]:
        """Line and column of character `at` of an element's text; the element's own where
        the text is not its source bytes one for one (references, CDATA, non-ASCII)."""
        text = el.text or ""
        span = self.text_span(el) if text.isascii() else None
        if span is None or self.data[span[0]:span[1]] != text.encode("ascii"):
            return self.where(el)
        offset = span[0] + at
        self.line_start(1)
        line = int(np.searchsorted(self._lines, offset, side="right"))
        return line, offset - int(self._lines[line - 1]) + 1


def _previous(el):
    """The element before `el` in document order."""
    prev = el.getprevious()
    while prev is not None and not isinstance(prev.tag, str):
        prev = prev.getprevious()
    if prev is None:
        return el.getparent()
    while True:
        last = None
        for last in prev.iterchildren(etree.Element, reversed=True):
            break
        if last is None:
            return prev
        prev = last


# ---------------------------------------------------------------------------------------------
# the engine's entry points (the registry calls these)

def parse(grammar: XmlGrammar, data: bytes, fmt_id: str) -> Document:
    return _parse(grammar, data, fmt_id, lossless=True)


def _parse(grammar: XmlGrammar, data: bytes, fmt_id: str, lossless: bool) -> Document:
    """The document; `lossless`: with the tree, source and snapshot it is written back by."""
    data = bytes(data)
    tree = parse_tree(data, grammar.max_depth, grammar.huge_text)
    root = tree.getroot()
    grammar = _root_namespace(grammar, root)
    source = Source(data, tree)
    reader = _Reader(grammar, source)
    reader.prefetch(root)
    values = reader.element(root, "")
    doc = Document(fmt_id, values)
    doc.meta.update(source=None, findings=doctype_findings(tree, data) + reader.findings,
                    size=len(data))
    if grammar.versions:
        doc.meta["namespace"] = grammar.namespace
    if lossless:
        doc.meta.update(tree=tree, xml=source, snapshot=_snapshot(values),
                        text=data.decode("latin-1"))
    return doc


def parse_for_scene(grammar: XmlGrammar, data: bytes, fmt_id: str) -> Document:
    """The document's data as `parse` gives it, for a scene mapping only: no tree, source or
    snapshot is kept, so it cannot be written back as it was. Long runs of records alike are
    cut out of the bytes before lxml parses the rest (`_cut_runs`): neither lxml nor Python
    makes an object per record. Anything the cut read cannot vouch for (a parse error, a
    finding, a field the tree must read) is read by `parse` instead, whose errors and
    positions are the file's own."""
    data = bytes(data)
    doc = _read_cut(grammar, data, fmt_id)
    if doc is None:
        doc = _parse(grammar, data, fmt_id, lossless=False)
    doc.meta["scene_only"] = True
    return doc


class _NeedsTree(Exception):
    """A cut run holds what only the tree can read (strings, a malformed integer)."""


@dataclass(frozen=True)
class _Cut:
    record: str
    n: int                  # records, the one left in the tree included
    keys: list              # (path, attribute) of each value of a record
    numbers: tuple          # (values, pointed): (n, len(keys)) arrays


_CUT_MIN = 16               # records: a shorter run is left to the parse
_CHUNK = 1 << 22            # bytes of values read at once
_DECIMAL = re.compile(rb"[-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?")
_AFTER_NAME = np.zeros(256, bool)
_AFTER_NAME[[*b" \t\r\n/>"]] = True


def _read_cut(grammar: XmlGrammar, data: bytes, fmt_id: str) -> Document | None:
    cut = _cut_runs(grammar, data)
    if cut is None:
        return None
    rest, marker, cuts = cut
    try:
        tree = parse_tree(rest, grammar.max_depth, grammar.huge_text)
    except ParseError:
        return None
    root, info = tree.getroot(), tree.docinfo
    if local(root.tag) != grammar.root or (info.encoding or "UTF-8").lower() not in _SPLICEABLE \
            or info.internalDTD is not None or info.system_url:
        return None
    source = Source(rest, tree)
    found = [pi for pi in tree.xpath("//processing-instruction()") if pi.target == marker]
    if len(found) != len(cuts) or {pi.text for pi in found} != set(cuts):
        return None                 # a marker inside a comment or CDATA: cut where no run is
    alike: dict = {}                # (binding, keys) -> [(parent, cut)]: read as one
    for pi in found:
        c, parent, kept = cuts[pi.text], pi.getparent(), pi.getnext()
        b = None if parent is None else grammar.binding(local(parent.tag), c.record)
        if b is None or kept is None or not isinstance(kept.tag, str) or \
                local(kept.tag) != c.record or (pi.tail or "").strip() or \
                (parent, c.record) in source.cuts or \
                len(parent.findall(_qualified(grammar, c.record))) != 1:
            return None
        source.cuts[(parent, c.record)] = None
        alike.setdefault((id(b), tuple(c.keys)), (b, []))[1].append((parent, c))
    reader = _Reader(grammar, source)
    try:
        source.cuts = _cut_arrays(alike.values())
        values = reader.element(root, "")
    except (_NeedsTree, ParseError):
        return None
    if reader.findings:
        return None                 # reported at the file's own lines by parse
    doc = Document(fmt_id, values)
    doc.meta.update(source=None, findings=[], size=len(data))
    return doc


def _cut_arrays(alike) -> dict:
    """(parent, record tag) -> its records, for each (binding, [(parent, cut)]) of runs
    alike: all of one binding and keys read as one array, each parent's rows a view of it."""
    out = {}
    for b, members in alike:
        numbers = members[0][1].numbers if len(members) == 1 else tuple(
            np.concatenate([c.numbers[i] for _, c in members]) for i in (0, 1))
        table, at = _cut_records(b, list(members[0][1].keys), numbers), 0
        for parent, c in members:
            out[(parent, c.record)] = table[at:at + c.n]
            at += c.n
    return out


def _cut_runs(grammar: XmlGrammar, data: bytes):
    """(rest, marker, cuts): the bytes with every long run of records alike cut out but
    its last record, a processing instruction `<?marker i?>` (then the run's newlines) in its
    place, and cuts[i] its values. A run is cut only where the bytes prove it: records that
    follow one another in one parent, spelled as the first is but for their values (numbers
    between double quotes) and the same blanks between them, the first holding no reference,
    comment, CDATA, PI or single quote and its tags balanced. lxml still parses the run's last
    record, in its place, and the reader checks each marker sits where such a run may
    (`_read_cut`). Every run's values are read at once, in one pass over the file: no numpy
    call per run. None when nothing is cut."""
    if grammar.namespace or not grammar.records:
        return None
    f = _Quoted(data)
    root = next((at for at in f.lt[:64].tolist() if at + 1 < len(data) and
                 _NAME_START[data[at + 1]]), None)      # the first start tag: in the prolog's few
    if root is None:
        named = f.lt[_NAME_START[f.buf[np.minimum(f.lt + 1, len(f.buf) - 1)]]]
        root = int(named[0]) if len(named) else None
    if root is None or data.find(b"<!DOCTYPE", 0, root) >= 0:
        return None                                  # a DTD: entities are parse's to report
    runs = []
    for record in sorted({b.record for b in grammar.records}):
        if re.fullmatch(r"[A-Za-z_][\w.-]*", record):
            runs += _record_runs(f, record.encode())
    runs.sort(key=lambda r: r.first)
    kept, at = [], 0
    for run in runs:
        if run.first >= at:                             # not inside a run already taken
            kept.append(run)
            at = run.stop
    f.lt = f._outside = None                         # what the values' read needs not
    numbers = _run_numbers(f, kept)
    if numbers is None:                              # one malformed value: find its run
        each = [_run_numbers(f, [run]) for run in kept]
        kept = [run for run, got in zip(kept, each) if got is not None]
        numbers = [got[0] for got in each if got is not None]
    if not kept:
        return None
    marker = f"modelgram-cut-{secrets.token_hex(8)}"
    pieces, cuts, at = [], {}, 0
    for run, (values, pointed) in zip(kept, numbers):
        key = str(len(cuts))
        pieces += [data[at:run.first], f"<?{marker} {key}?>".encode(),
                   b"\n" * data.count(b"\n", run.first, run.last)]
        cuts[key] = _Cut(run.record, run.n, run.keys, (values, pointed))
        at = run.last
    pieces.append(data[at:])
    return b"".join(pieces), marker, cuts


class _Quoted:
    """A file's bytes, its `<`s (`head`: the two bytes after each, as one number) and its
    double quotes, paired in order: pair j is quotes 2j and 2j + 1; `inside[m]` counts the
    bytes within the first m pairs. Split once: the bytes
    of each pair's opening quote and value (`values`: pair j's at inside[j] + j) and all the
    others (`outside`), each in file order."""

    def __init__(self, data: bytes):
        self.data = data
        self.buf = np.frombuffer(data, np.uint8)
        self.lt = np.flatnonzero(self.buf == 60)
        after = self.buf[np.minimum(self.lt + 1, len(self.buf) - 1)].astype(np.uint16)
        self.head = after << 8 | self.buf[np.minimum(self.lt + 2, len(self.buf) - 1)]
        self.quotes = np.flatnonzero(self.buf == 34)
        q = self.quotes
        pairs = q[1::2] - q[0:len(q) - 1:2] - 1
        self.inside = np.concatenate([[0], np.cumsum(pairs)])
        self._mask = self._outside = self._values = None

    def _split(self) -> np.ndarray:
        if self._mask is None:                   # an opening quote and its value: True
            q = self.quotes[:len(self.quotes) & ~1]
            self._mask = _between(q[0::2] - 1, q[1::2], len(self.buf))
        return self._mask

    def outside(self, start: int, stop: int, pairs_before: tuple[int, int]) -> bytes:
        """The bytes of [start, stop) outside the pairs' opening quotes and values (their
        closing quotes kept), given the pairs that end before each."""
        if self._outside is None:
            self._outside = self.buf[~self._split()].tobytes()
        a, b = (x - int(self.inside[m]) - m for x, m in zip((start, stop), pairs_before))
        return self._outside[a:b]

    def values(self) -> np.ndarray:
        """The opening quote and value of every pair, one after another."""
        if self._values is None:
            self._values = self.buf[self._split()]
            self._mask = None                    # outside() is done by then
        return self._values


@dataclass(frozen=True)
class _Run:
    record: str
    first: int              # where its first record starts
    last: int               # where its last record starts
    stop: int               # where it ends
    n: int
    keys: list
    pair: int               # the pair of its first value


def _record_runs(f: _Quoted, rec: bytes) -> list:
    """Each run of `rec` records alike (see _cut_runs)."""
    buf, quotes = f.buf, f.quotes
    at = f.lt[f.head == rec[0] << 8 | (rec[1] if len(rec) > 1 else 0)] if len(rec) > 1 else \
        f.lt[f.head >> 8 == rec[0]]
    at = at[at + len(rec) + 1 < len(buf)]
    for j in range(2, len(rec)):
        at = at[buf[at + 1 + j] == rec[j]]
    starts = at[_AFTER_NAME[buf[at + 1 + len(rec)]]]
    if len(starts) < _CUT_MIN:
        return []
    # a record and what follows it up to the next: its quotes and the bytes outside values
    first_quote = np.searchsorted(quotes, starts)
    held = np.diff(first_quote)
    even = first_quote % 2 == 0
    outside = np.diff(starts) - (f.inside[first_quote[1:] // 2] - f.inside[first_quote[:-1] // 2])
    shape = np.where(even[:-1] & even[1:], held * (1 << 32) + outside,
                     -1 - np.arange(len(held)))
    bounds = np.concatenate([[0], np.flatnonzero(shape[1:] != shape[:-1]) + 1, [len(shape)]])
    long = np.flatnonzero(np.diff(bounds) >= _CUT_MIN - 1)        # (a shorter one is no run)
    runs, used = [], -1
    for a, b in zip(bounds[long].tolist(), bounds[long + 1].tolist()):
        a = max(a, used + 1)                   # the last record of a run starts no other
        if b - a + 1 < _CUT_MIN or shape[a] < 0:
            continue
        hi = int(starts[b + 1]) if b + 1 < len(starts) else len(f.data)
        run = _alike_run(f, rec, int(starts[a]), int(starts[b]), hi, b - a + 1,
                         int(first_quote[a]), int(held[a]))
        if run is not None:
            runs.append(run)
            used = b
    return runs


def _alike_run(f: _Quoted, rec: bytes, first: int, last: int, hi: int, n: int, quote: int,
               held: int) -> _Run | None:
    """The run of n records from `first` to the one at `last`, when every one is spelled as
    the first is but for its values, with the first's blanks between them."""
    last_quote = quote + n * held - 1
    if not held or held % 2 or last_quote >= len(f.quotes):
        return None                              # (an odd count: no template's)
    data = f.data
    end = _record_end(data, first, rec, hi)
    if end is None:
        return None
    own = data[first:end]
    second = int(f.quotes[quote + held]) - own.find(b'"')     # where the second record starts
    sep = data[end:second]
    if second < end or sep.strip() or \
            not all(_DECIMAL.fullmatch(v) for v in own.split(b'"')[1::2]):
        return None                              # strings are the tree's to read
    blank = _VALUES.sub(b'"', own)               # the record, values and their opening quotes out
    keys = _run_keys(rec, blank)
    if keys is None or held != 2 * len(keys):
        return None
    stop = int(f.quotes[last_quote]) + len(own) - own.rfind(b'"')
    if stop > hi:
        return None
    pairs = quote // 2
    if f.outside(first, stop, (pairs, pairs + n * len(keys))) != (blank + sep) * (n - 1) + blank:
        return None
    return _Run(rec.decode(), first, last, stop, n, keys, pairs)


@lru_cache(maxsize=256)
def _run_keys(rec: bytes, blank: bytes) -> list | None:
    """The template keys of a record spelled `blank` (its values and their opening quotes
    taken out; the values are decimals), or None where it is no run's: a reference, single
    quote, comment, CDATA or PI in it, or not one element with every tag closed inside."""
    if any(g in blank for g in (b"&", b"'", b"<!", b"<?")) or \
            blank.count(b"<") - 2 * blank.count(b"</") != blank.count(b"/>"):
        return None
    try:
        template = _Scan._template(blank.replace(b'"', b'""'))
    except IndexError:
        return None
    return template[1] if template is not None and template[1] else None


def _run_numbers(f: _Quoted, runs: list) -> list | None:
    """Each run's (values, pointed) as _alike gives them, read all at once: the runs' values
    alone, one blank before each (the bytes from each opening quote to its close, taken
    out of the file, the quotes blanked), one read_numbers a _CHUNK of them (its temporaries
    stay that size). None where a value is no one number."""
    if not runs:
        return None
    q = f.quotes
    sizes = np.array([r.n * len(r.keys) for r in runs])
    firsts = np.array([r.pair for r in runs])
    pairs = span_indices(firsts, sizes)
    starts, ends = q[2 * pairs] + 1, q[2 * pairs + 1]
    del pairs
    lengths = ends - starts
    if (lengths <= 0).any():
        return None                              # a value of no token
    every, at = f.values(), f.inside[firsts] + firsts        # '"' and the value, each
    stop = f.inside[firsts + sizes] + firsts + sizes
    if len(runs) == 1:                           # blanked in place below: not kept for another
        buf, f._values = every[int(at[0]):int(stop[0])], None
    else:
        buf = np.concatenate([every[a:b] for a, b in zip(at.tolist(), stop.tolist())])
    del every
    starts = np.cumsum(lengths + 1) - lengths                  # where each value is in buf
    ends = starts + lengths
    buf[starts - 1] = 32                         # each opening quote (no value holds one)
    if np.count_nonzero(buf > 32) != int(lengths.sum()):
        return None                              # a value of several tokens
    values, pointed = np.empty(len(starts)), np.zeros(len(starts), bool)
    cuts = np.searchsorted(starts, np.arange(_CHUNK, int(ends[-1]), _CHUNK))
    for a, b in zip([0, *cuts.tolist()], [*cuts.tolist(), len(starts)]):
        if a == b:
            continue
        lo, hi = int(starts[a]) - 1, int(ends[b - 1])           # a blank before the first
        part = buf[lo:hi]
        got = read_numbers(part.tobytes(), part, starts[a:b] - lo, ends[a:b] - lo)
        if got is None:
            return None
        values[a:b] = got
        pointed[a:b] = _pointed(part, starts[a:b] - lo)
    out, at = [], 0
    for r, size in zip(runs, sizes.tolist()):
        out.append((values[at:at + size].reshape(r.n, -1), pointed[at:at + size].reshape(r.n, -1)))
        at += size
    return out


def _between(opens: np.ndarray, closes: np.ndarray, length: int) -> np.ndarray:
    """(length,) bool: the bytes strictly between each open quote and its close (sorted
    pairs), by one repeat of alternating runs (an accumulate costs five times as much)."""
    edges = np.empty(2 * len(opens) + 2, np.int64)
    edges[0], edges[-1] = 0, length
    edges[1:-1:2], edges[2:-1:2] = opens + 1, closes
    pattern = np.zeros(len(edges) - 1, bool)
    pattern[1::2] = True
    return np.repeat(pattern, np.diff(edges))


def _snapshot(value):
    """A copy of the data: new dicts and lists, arrays copied. An explicit stack, not
    recursion: the nesting is the file's."""
    def copy_of(v):
        if isinstance(v, np.ndarray):
            return v.copy()
        if isinstance(v, (dict, list)):
            new = {} if isinstance(v, dict) else [None] * len(v)
            pending.append((v, new))
            return new
        return v

    pending: list = []
    top = copy_of(value)
    while pending:
        old, new = pending.pop()
        for k, v in old.items() if isinstance(old, dict) else enumerate(old):
            new[k] = copy_of(v)
    return top


def pristine(doc: Document) -> bool:
    """The document is what its tree says: nothing edited since parse (or, while the
    validator's rules run on it, FROZEN: it was, and nothing edits it meanwhile)."""
    if "tree" not in doc.meta:
        return False
    return bool(doc.meta.get(FROZEN)) or same_value(doc.data, doc.meta["snapshot"])


def build(grammar: XmlGrammar, doc: Document) -> bytes:
    if not isinstance(doc.data, dict):
        raise BuildError(f"a {grammar.name} document's data is an element dict", path="/")
    grammar = as_read(grammar, doc)
    if "tree" not in doc.meta:
        return _from_scratch(grammar, doc.data)
    if pristine(doc):
        return doc.meta["xml"].data
    source: Source = doc.meta["xml"]
    # attribute values only: found on the source tree itself, left unchanged, and spliced
    # into the source bytes (a copy of a large tree costs seconds)
    w = _Writer(grammar, source, dry=True)
    try:
        w.update(source.tree.getroot(), grammar.root, doc.data, doc.meta["snapshot"], "")
        spliced = w.splice(source.tree.getroot())
        if spliced is not None:
            return spliced
    except _Structural:
        pass
    root = copy.deepcopy(source.tree.getroot())
    w = _Writer(grammar, source)
    w.update(root, grammar.root, doc.data, doc.meta["snapshot"], "")
    return w.serialise(root)


class _Structural(Exception):
    """An edit the dry pass cannot splice: elements or text added, dropped or changed."""


class _Writer:
    def __init__(self, grammar: XmlGrammar, source: Source | None, dry: bool = False):
        self.g = grammar
        self.source = source
        self.dry = dry                # only note attribute edits; anything else: _Structural
        self._structural = False
        self.touched: dict = {}       # element -> {attribute: new value or None}
        self.regions: list = []       # (start, end, bytes): record runs rendered whole (dry)
        self.texts: dict = {}         # element -> its new text: text arrays changed (dry)
        self.rendered: dict | None = None   # from scratch: placeholder -> a run's records' text
        self.mark = f"modelgram-text-{secrets.token_hex(8)}-"   # a long number text's stand-in

    @property
    def structural(self) -> bool:
        return self._structural

    @structural.setter
    def structural(self, value: bool):
        if value and self.dry:
            raise _Structural()
        self._structural = value

    # -- comparing the data with the snapshot, editing the copy of the tree -------------------

    def set(self, el, attr: str, value: str | None):
        edits = self.touched.get(el, {})
        now = edits[attr] if attr in edits else el.get(attr)    # (dry: the tree is as read)
        if now == value:
            return
        if not self.dry:
            if value is None:
                del el.attrib[attr]
            else:
                el.set(attr, value)
        self.touched.setdefault(el, {})[attr] = value

    def update(self, el, tag: str, new: dict, old: dict, ptr: str):
        """Edits el (and below) from old data to new. Each element is a step on an explicit
        stack, not a recursive call: the nesting is the file's."""
        pending = [partial(self._update, el, tag, new, old, ptr)]
        while pending:
            pending.extend(reversed(pending.pop()()))

    def _update(self, el, tag: str, new: dict, old: dict, ptr: str) -> list:
        """Edits el itself; the steps that edit its children."""
        if not isinstance(new, dict):
            raise BuildError(f"{ptr or '/'} must be an element dict, not {type(new).__name__}",
                             path=ptr or "/")
        steps: list = []
        for key in list(old) + [k for k in new if k not in old]:
            if key.startswith("@"):
                value = new.get(key)
                if key in new and not isinstance(value, str):
                    value = _text(value, f"{ptr}/{key}")
                if value != old.get(key):
                    self.set(el, key[1:], value)
            elif key == "#text" and (a := self.g.text_array(tag)) is not None:
                self.update_array(el, a, new.get(key), old.get(key), f"{ptr}/#text")
            elif key == "#text":
                if new.get(key) != old.get(key):
                    self.structural = True
                    el.text = new.get(key)
            elif (b := self.g.binding(tag, key)) is not None:
                self.update_records(el, b, new.get(key), old.get(key), f"{ptr}/{key}", list(new))
            elif key in (ORDER, NS):
                if key == NS and new.get(key) != old.get(key):
                    self.structural = True
                    el.tag = f"{{{new[key]}}}{local(el.tag)}" if new.get(key) else \
                        _qualified(self.g, local(el.tag))
                continue
            else:
                steps += self.update_children(el, key, new.get(key, []), old.get(key, []),
                                              f"{ptr}/{key}", list(new))
        if (ORDER in new or ORDER in old) and _child_order(new) != _child_order(old):
            def reordered() -> list:
                self.structural = True
                _reorder(el, _child_order(new), f"{ptr}/{ORDER}")
                return []
            steps.append(reordered)
        for c in self.g.counts:
            if c.element == tag:
                self.derive_count(el, c.attr, _count_of(new, c.of), _count_of(old, c.of), new,
                                  old)
        a = self.g.text_array(tag)
        if a is not None and a.count_attr:
            self.derive_count(el, a.count_attr, len(_array_values(a, new.get("#text"), ptr)),
                              len(_array_values(a, old.get("#text"), ptr)), new, old)
        return steps

    def derive_count(self, el, attr: str, actual: int, before: int, new: dict, old: dict):
        declared = new.get(f"@{attr}")
        if declared is not None and declared != old.get(f"@{attr}"):
            return                                # set by the user: written as given
        if actual == before and (declared is not None or f"@{attr}" not in old):
            return                                # what it counts untouched: as it was
        self.set(el, attr, str(actual))

    def update_array(self, el, a: TextArray, new, old, ptr: str):
        values = _array_values(a, new, ptr)
        if _same_array(values, _array_values(a, old, ptr)):
            return
        text = _array_text(a, values, ptr)
        if self.dry:
            self.texts[el] = text
        else:
            el.text = text or None

    def update_children(self, el, key: str, new: list, old: list, ptr: str, order=()) -> list:
        """The steps that edit the run of `key` children: each child, then the run's length."""
        if not isinstance(new, list):
            raise BuildError(f"{ptr} must be a list of elements", path=ptr)
        existing = list(el.iterchildren(_qualified(self.g, key)))
        if any(isinstance(o, dict) and NS in o for o in old):     # read by local name
            existing = [c for c in el.iterchildren(etree.Element) if local(c.tag) == key]
        steps = [partial(self._update, e, key, n, o, f"{ptr}/{i}")
                 for i, (n, o, e) in enumerate(zip(new, old, existing))]

        def resized() -> list:
            self.structural = True
            made = [self.make(key, new[i], f"{ptr}/{i}") for i in range(len(existing), len(new))]
            self.resize(el, key, existing, len(new), made, order)
            return []

        return steps + [resized] if len(new) != len(existing) else steps

    def update_records(self, el, b: Records, new, old, ptr: str, order=()):
        if new is None:
            new = np.zeros(0, [])
        if not isinstance(new, np.ndarray) or new.dtype.names is None:
            raise BuildError(f"{ptr} must be a structured array", path=ptr)
        old = old if isinstance(old, np.ndarray) and old.dtype.names is not None \
            else np.zeros(0, [])
        if same_value(new, old):
            return
        existing = list(el.iterchildren(_qualified(self.g, b.record)))
        m = min(len(new), len(old), len(existing))
        if self.dry and m == len(new) == len(old) == len(existing) \
                and self.render_run(el, b, new, old, ptr):
            return
        for name in new.dtype.names:
            f, rep = _field(b, name, ptr)
            now = new[name][:m]
            before = old[name][:m] if name in (old.dtype.names or ()) else None
            cells = _changed_cells(now, before)         # which attributes to write
            rows = np.flatnonzero(cells.reshape(m, -1).any(axis=1)) if m else []
            if not len(rows):
                continue
            values, masks = now[rows].tolist(), cells[rows].tolist()
            for i, value, mask in zip(rows.tolist(), values, masks):
                self.write_field(existing[i], f, rep, value, mask)
        for name in old.dtype.names or ():
            if name not in new.dtype.names:        # a field dropped: its attributes go
                f, rep = _field(b, name, ptr)
                for i in range(m):
                    self.write_field(existing[i], f, rep, None)
        if len(new) != len(existing):
            self.structural = True
            made = [self.make_record(b, new[i], f"{ptr}/{i}")
                    for i in range(len(existing), len(new))]
            self.resize(el, b.record, existing, len(new), made, order)

    def render_run(self, el, b: Records, new: np.ndarray, old: np.ndarray, ptr: str) -> bool:
        """A run of records the reader took from the bytes (_Scan: every record matched one
        pattern) whose values changed, and nothing else: the changed values' texts replaced in
        the run's bytes at once, located by the run's double quotes (one pair a value, in the
        pattern's order), not record by record in the tree. False where that does not hold
        or an edit is more than a value (an attribute added or dropped)."""
        known = self.source.runs.get((el, b.record))
        if known is None or set(old.dtype.names) != set(new.dtype.names):
            return False
        changed = {name: _changed_cells(new[name], old[name]).reshape(len(new), -1)
                   for name in new.dtype.names}
        if sum(int(c.sum()) for c in changed.values()) < _RUN_MIN:
            return False                          # a few values: one by one costs less
        pattern, keys = known
        scan = _Scan(_Reader(self.g, self.source), el, b.record, len(new))
        bounds = scan._span()
        if bounds is None:
            return False
        data, (lo, hi), n, width = self.source.data, bounds, len(new), len(keys)
        rec = re.compile(rb"<" + re.escape(b.record.encode()) + rb"(?=[\s/>])")
        starts = [m.start() for m in rec.finditer(data, lo, hi)]
        record = re.compile(pattern)
        ends = [record.match(data, a) for a in (starts[0], starts[-1])] if starts else ()
        if len(starts) != n or not all(ends):
            return False
        first, stop = starts[0], ends[1].end()
        run = np.frombuffer(data, np.uint8)[first:stop]
        quotes = np.flatnonzero(run == 34)
        # nothing between the records: as many tags and quotes as n records of the first's
        if len(quotes) != 2 * n * width or np.count_nonzero(run == 60) != \
                n * data.count(b"<", first, ends[0].end()):
            return False
        value_start = (quotes[0::2] + 1 + first).reshape(n, width)
        value_end = (quotes[1::2] + first).reshape(n, width)
        group = {key: g for g, key in enumerate(keys)}
        where, texts = [], []                 # (record, group) of each changed value; its text
        for name in new.dtype.names:
            f, rep = _field(b, name, ptr)
            if f.split or f.kind == STRING:
                return False
            cells = changed[name]
            if not cells.any():
                continue
            path = () if not f.child else tuple(
                (part, (rep if depth == 0 and rep is not None else 0) + 1)
                for depth, part in enumerate(f.child.split("/")))
            values = new[name].reshape(n, -1)
            for j, attr in enumerate(f.attrs[:values.shape[1]]):
                rows = np.flatnonzero(cells[:, j])
                if not len(rows):
                    continue
                if (path, attr) not in group:
                    return False                  # an attribute the records do not have
                column = values[rows, j]
                if (column != column).any() if f.kind == FLOAT else (column == ABSENT_INT).any():
                    return False                  # an attribute dropped
                where.append(np.stack([rows, np.full(len(rows), group[(path, attr)])], 1))
                texts.extend(_format(v, f.kind) for v in column.tolist())
        if not where:
            return True
        at = np.concatenate(where)
        order = np.lexsort((at[:, 1], at[:, 0]))  # in the bytes' order
        cut_start = value_start[at[order, 0], at[order, 1]].tolist()
        cut_end = value_end[at[order, 0], at[order, 1]].tolist()
        enc = self.source.encoding
        pieces, prev = [], first
        for a, z, k in zip(cut_start, cut_end, order.tolist()):
            pieces += [data[prev:a], texts[k].encode(enc)]
            prev = z
        pieces.append(data[prev:stop])
        self.regions.append((first, stop, b"".join(pieces)))
        return True

    def resize(self, el, key, existing, n, made, order):
        """Drop the elements past n, or add `made` after the last one; a run that did not
        exist goes after the run of the key before it in the data (the schema's order)."""
        for e in existing[n:]:
            _remove(e)
        after = existing[n - 1] if 0 < n <= len(existing) else (existing[-1] if existing else None)
        if after is None:
            keys = [k for k in order if not k.startswith(("@", "#"))]
            for k in reversed(keys[:keys.index(key)] if key in keys else keys):
                runs = list(el.iterchildren(_qualified(self.g, k)))
                if runs:
                    after = runs[-1]
                    break
            else:
                after = False                      # first child
        for e in made:
            after = _insert(el, e, after)

    def write_field(self, rec, f: AttrField, rep, value, mask=None):
        """Set the attributes of one field of one record from Python values (None: remove
        them); of a vector, only the components `mask` says changed."""
        if isinstance(value, np.ndarray) or isinstance(value, np.generic):
            value = value.tolist()
        target = rec
        if f.child:
            create = value is not None and not _all_absent(value, f.kind)
            target, made = _child_path(self.g, rec, f.child, rep, create and not self.dry)
            if target is None:
                if create:              # (dry: the child that would have been made)
                    self.structural = True
                return
            self.structural |= made and rec.getparent() is not None
        if f.split:
            if value is None or _all_absent(value, FLOAT):
                self.set(target, f.attrs[0], None)
            else:
                self.set(target, f.attrs[0], " ".join(_format(x, FLOAT) for x in value
                                                      if x == x))
            return
        if not f.vector:
            self.set(target, f.attrs[0], None if value is None or _absent(value, f.kind)
                     else _format(value, f.kind))
            return
        values = value if value is not None else [None] * len(f.attrs)
        for j, (attr, v) in enumerate(zip(f.attrs, values)):    # past the width: kept
            if mask is not None and not mask[j]:
                continue
            self.set(target, attr, None if v is None or _absent(v, f.kind) else
                     _format(v, f.kind))

    # -- new elements -----------------------------------------------------------------------

    def make(self, key: str, d: dict, ptr: str):
        """A new element from its data. Each element below is a step on an explicit stack
        that fills an element made in its place, not a recursive call."""
        el = etree.Element(_qualified(self.g, key),
                           nsmap={None: self.g.namespace} if self.g.namespace and not ptr else None)
        pending = [(el, key, d, ptr)]
        while pending:
            pending.extend(reversed(self._fill(*pending.pop())))
        return el

    def _fill(self, el, key: str, d: dict, ptr: str) -> list:
        """Writes d's attributes, text and records into el, which the grammar names `key`;
        its child elements are made empty, and the steps that fill them returned."""
        if not isinstance(d, dict):
            raise BuildError(f"{ptr} must be an element dict", path=ptr)
        steps = []
        together = next((runs for parent, runs in self.g.interleaved if parent == key), ())
        if isinstance(d.get(NS), str):
            el.tag = f"{{{d[NS]}}}{key}" if d[NS] else key
        for k, v in d.items():
            if k in (ORDER, NS):
                continue                          # the children made, they are put in order
            if k.startswith("@"):
                el.set(k[1:], v if isinstance(v, str) else _text(v, f"{ptr}/{k}"))
            elif k == "#text" and (a := self.g.text_array(key)) is not None:
                values = _array_values(a, v, f"{ptr}/#text")
                if self.rendered is not None and a.kind in (FLOAT, INT) and \
                        len(values) >= _ASIDE_MIN:    # spelled once, never copied by lxml
                    el.text = f"{self.mark}{len(self.rendered)}"
                    self.rendered[str(len(self.rendered))] = _array_bytes(a, values,
                                                                          f"{ptr}/#text")
                else:
                    el.text = _array_text(a, values, f"{ptr}/#text") or None
            elif k == "#text":
                el.text = v
            elif (b := self.g.binding(key, k)) is not None:
                if not isinstance(v, np.ndarray) or v.dtype.names is None:
                    raise BuildError(f"{ptr}/{k} must be a structured array", path=f"{ptr}/{k}")
                if k in together[1:] and together[0] in d:
                    continue                      # written with the first run's records
                if together and k == together[0]:
                    runs = [(r, self.g.binding(key, r), d[r]) for r in together if r in d]
                    for name, _, rv in runs:
                        if not isinstance(rv, np.ndarray) or rv.dtype.names is None:
                            raise BuildError(f"{ptr}/{name} must be a structured array",
                                             path=f"{ptr}/{name}")
                else:
                    runs = [(k, b, v)]
                    if self.rendered is not None and self._render_run(el, b, v, f"{ptr}/{k}"):
                        continue
                for i in range(max(len(r[2]) for r in runs)):
                    for name, rb, rv in runs:
                        if i < len(rv):
                            el.append(self.make_record(rb, rv[i], f"{ptr}/{name}/{i}"))
            else:
                if not isinstance(v, list):
                    raise BuildError(f"{ptr}/{k} must be a list of elements", path=f"{ptr}/{k}")
                steps += [(etree.SubElement(el, _qualified(self.g, k)), k, item,
                           f"{ptr}/{k}/{i}") for i, item in enumerate(v)]
        if ORDER in d:
            _reorder(el, d[ORDER], f"{ptr}/{ORDER}")
        for c in self.g.counts:
            if c.element == key:
                el.set(c.attr, str(_count_of(d, c.of)))
        a = self.g.text_array(key)
        if a is not None and a.count_attr:
            el.set(a.count_attr, str(len(_array_values(a, d.get("#text"), ptr))))
        return steps

    def _render_run(self, parent, b: Records, rows: np.ndarray, ptr: str) -> bool:
        """From scratch, a run of records alike (every field present in all of them or in
        none, numbers only) is rendered as text at once, in the very bytes the records made
        one by one would serialise to: the first record is made the usual way and its text
        must equal the template's. A placeholder element stands for the run until then."""
        n = len(rows)
        if n < _RENDER_MIN:
            return False
        slots = []                            # (child path, attribute, field, component)
        for name in sorted(rows.dtype.names, key=lambda k: bool(_field(b, k, ptr)[0].child)):
            f, rep = _field(b, name, ptr)
            if f.kind == STRING or f.split:
                return False
            column = rows[name].reshape(n, -1)
            for j, attr in enumerate(f.attrs[:column.shape[1]]):
                absent = np.isnan(column[:, j]) if f.kind == FLOAT else column[:, j] == ABSENT_INT
                if absent.all():
                    continue
                if absent.any():
                    return False
                path = () if not f.child else tuple(
                    (part, rep if (depth == 0 and rep is not None) else 0)
                    for depth, part in enumerate(f.child.split("/")))
                slots.append((path, attr, name, j, f.kind))
        template = _record_template(b.record, slots)
        if template is None:
            return False
        depth = sum(1 for _ in parent.iterancestors()) + 1
        unit = self.g.indent
        text, order = template
        lead = "\n" + unit * depth
        fmt = text.replace("\n", lead).replace("\0", unit)
        first = self._first_record_text(b, rows[0], ptr, depth)
        columns = [_spelled(rows[name].reshape(n, -1)[:, j], kind)
                   for _, _, name, j, kind in (slots[k] for k in order)]
        if fmt % tuple(c[0] for c in columns) != first:
            return False
        body = lead.join((fmt % row for row in zip(*columns)) if columns else [fmt] * n)
        if self.g.space_before_slash:
            body = body.replace("/>", " />")
        key = f"{len(self.rendered)}"
        etree.SubElement(parent, _qualified(self.g, b.record), {_PLACEHOLDER: key})
        self.rendered[key] = body.encode("utf-8")
        return True

    def _first_record_text(self, b: Records, row, ptr: str, depth: int) -> str:
        """The text a record made as an element serialises to at `depth` (no space before
        "/>": the caller adds it for the whole run)."""
        rec = self.make_record(b, row, f"{ptr}/0")
        etree.indent(rec, space=self.g.indent, level=depth)
        rec.tail = None
        return etree.tostring(rec, encoding="unicode")

    def make_record(self, b: Records, row, ptr: str):
        rec = etree.Element(_qualified(self.g, b.record))
        for name in row.dtype.names:
            f, rep = _field(b, name, ptr)
            if not f.child:
                self.write_field(rec, f, rep, row[name])
        for name in row.dtype.names:            # children in the grammar's order
            f, rep = _field(b, name, ptr)
            if f.child:
                self.write_field(rec, f, rep, row[name])
        return rec

    # -- output ---------------------------------------------------------------------------

    def splice(self, root) -> bytes | None:
        """The source bytes with the changed attribute values and text arrays replaced in
        place."""
        tags = self.source.tags()
        if tags is None:
            return None
        wanted, texts = self.touched, self.texts
        enc = self.source.encoding
        edits = [(start, end, text) for start, end, text in self.regions]
        expected = len(wanted) + len(texts) + len(self.regions)
        for i, el in enumerate(root.iter(etree.Element) if wanted or texts else ()):
            if el in wanted:
                start, end = self.source.tag(int(tags[i]))
                edits.append((start, end, wanted[el]))
            if el in texts:
                span = self.source.text_span(el, int(tags[i]))
                if span is None:
                    return None
                edits.append((*span, _escape_text(texts[el], enc)))
            if len(edits) == expected:
                break
        if len(edits) != expected:
            return None
        data = self.source.data
        out, at = [], 0
        for start, end, attrs in sorted(edits, key=lambda e: e[0]):
            if isinstance(attrs, bytes):          # a run rendered whole, or a text
                out += [data[at:start], attrs]
                at = end
                continue
            tag = bytearray(data[start:end])
            for attr, value in attrs.items():
                tag = _splice_attr(tag, attr, value, enc)
                if tag is None:
                    return None
            out += [data[at:start], bytes(tag)]
            at = end
        out.append(data[at:])
        return b"".join(out)

    def serialise(self, root) -> bytes:
        enc = "UTF-16" if self.source.encoding == "utf-16" else \
            self.source.tree.docinfo.encoding or "UTF-8"
        tags = self.source.tags()
        body = etree.tostring(root, encoding=enc, xml_declaration=False, with_tail=False)
        if self.g.space_before_slash and b" />" in self.source.data:
            body = _space_before_slash(body)
        if tags is None:
            tree = etree.ElementTree(root)
            return etree.tostring(tree, encoding=enc, xml_declaration=True)
        data = self.source.data
        prolog = data[:int(tags[0])]
        end = _root_end(data)
        return prolog + body + (data[end:] if end is not None else b"\n")


def _field(b: Records, name: str, ptr: str):
    try:
        return b.field(name)
    except KeyError:
        raise BuildError(f"{ptr}: {b.record} has no field {name!r} (it has "
                         f"{', '.join(f.name for f in b.fields)})", path=f"{ptr}/{name}") from None


def _changed_cells(new: np.ndarray, old: np.ndarray | None) -> np.ndarray:
    """Per cell (a vector's components apart): differs from the parsed value."""
    if old is None or old.shape != new.shape or old.dtype != new.dtype:
        return np.ones(new.shape, bool)
    if new.dtype.kind == "f":
        same = ((new == old) & (np.signbit(new) == np.signbit(old))) | \
            (np.isnan(new) & np.isnan(old))
        return ~same
    return new != old


def _absent(v, kind) -> bool:
    if kind == FLOAT:
        return v != v
    if kind == INT:
        return v == ABSENT_INT
    return False


def _all_absent(value, kind) -> bool:
    if kind == STRING:
        return False
    values = value if isinstance(value, (list, tuple)) else [value]
    return all(_absent(v, kind) for v in values)


def _format(v, kind) -> str:
    if kind == INT:
        return str(int(v))
    if kind == STRING:
        return str(v)
    text = repr(float(v))           # shortest text that reads back the same float64
    return text[:-2] if text.endswith(".0") else text


def _text(value, ptr: str) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return _format(value, FLOAT)
    raise BuildError(f"{ptr} is an attribute: a string, not {type(value).__name__}", path=ptr)


def _array_values(a: TextArray, value, ptr: str) -> np.ndarray:
    """A text array's values in its kind's dtype (None: no values)."""
    if isinstance(value, np.ndarray) and value.ndim == 1 and (
            value.dtype == a.dtype or (a.kind == NAME and value.dtype.kind == "U")):
        return value
    arr = np.asarray([] if value is None else value)
    if arr.size == 0:
        return np.zeros(0, a.dtype)
    allowed = {FLOAT: "fiu", INT: "iuf", BOOL: "b", NAME: "U"}[a.kind]
    if arr.ndim != 1 or arr.dtype.kind not in allowed or (
            a.kind == INT and arr.dtype.kind == "f" and (arr != np.round(arr)).any()):
        raise BuildError(f"{ptr} must be a one-dimensional array of {a.kind} values", path=ptr)
    return arr if a.kind == NAME else arr.astype(a.dtype)


def _same_array(a: np.ndarray, b: np.ndarray) -> bool:
    if a.dtype.kind == "U":
        return a.shape == b.shape and bool((a == b).all())
    return same_value(a, b)


def _array_text(a: TextArray, values: np.ndarray, ptr: str) -> str:
    """A text array's canonical text: its values separated by single spaces, numbers spelled
    shortest-round-trip (runtime/textual.spell)."""
    if not len(values):
        return ""
    if a.kind == BOOL:
        return " ".join(np.where(values, "true", "false").tolist())
    if a.kind == NAME:
        text = " ".join(values.tolist())
        if len(_XML_TOKEN.findall(text)) != len(values):
            raise BuildError(f"{ptr}: a name is empty or holds whitespace", path=ptr)
        return text
    return _array_bytes(a, values, ptr).decode("ascii")


def _array_bytes(a: TextArray, values: np.ndarray, ptr: str) -> bytes:
    """A number text array's canonical text (ASCII) as bytes."""
    if a.kind == INT and (values == ABSENT_INT).any():
        i = int(np.flatnonzero(values == ABSENT_INT)[0])
        raise BuildError(f"{ptr}/{i} is absent (a malformed integer): give it a value",
                         path=f"{ptr}/{i}")
    prefix = np.ones(len(values), np.int8)
    prefix[0] = 0
    return spell(values, [b"", b" "], prefix)


def _count_of(d: dict, of: str) -> int:
    parts = of.split("/")
    for part in parts[:-1]:
        items = d.get(part) or [{}]
        d = items[0] if isinstance(items, list) else {}
    value = d.get(parts[-1]) if isinstance(d, dict) else None
    return len(value) if value is not None else 0


def _child_path(grammar, rec, child: str, rep, create: bool):
    """The child element a field lives on, and whether it had to be made."""
    el, made = rec, False
    for depth, part in enumerate(child.split("/")):
        index = rep if (depth == 0 and rep is not None) else 0
        tag = _qualified(grammar, part)
        found = _nth_child(el, tag, index)
        if found is None:
            if not create:
                return None, False
            while found is None:              # the third child needs the first two
                etree.SubElement(el, tag)
                found = _nth_child(el, tag, index)
            made = True
        el = found
    return el, made


def _child_order(d: dict) -> list:
    """The tags of an element's children in order: its ORDER, else run after run as its keys
    come."""
    if ORDER in d:
        return d[ORDER]
    return [k for k, v in d.items() if isinstance(v, list) and not k.startswith(("@", "#"))
            for _ in v]


def _reorder(el, order, ptr: str) -> None:
    """Puts el's element children in the order of their tags in `order` (a tag's i-th
    occurrence there is its i-th child of that tag; children it does not name follow, as
    they were). The whitespace and comments between children keep their places."""
    if not isinstance(order, list) or not all(isinstance(t, str) for t in order):
        raise BuildError(f"{ptr} must be a list of child tags", path=ptr)
    nodes = list(el)
    slots = [i for i, c in enumerate(nodes) if isinstance(c.tag, str)]
    runs: dict = {}
    for i in slots:
        runs.setdefault(local(nodes[i].tag), []).append(nodes[i])
    at = {tag: 0 for tag in runs}
    placed = []
    for tag in order:
        k = at.get(tag, 0)
        if tag in runs and k < len(runs[tag]):
            placed.append(runs[tag][k])
            at[tag] = k + 1
    chosen = {id(c) for c in placed}
    placed += [nodes[i] for i in slots if id(nodes[i]) not in chosen]
    if [id(c) for c in placed] == [id(nodes[i]) for i in slots]:
        return
    tails = [nodes[i].tail for i in slots]
    for i, c, tail in zip(slots, placed, tails):
        nodes[i] = c
        c.tail = tail
    el[:] = nodes


def _remove(el):
    parent = el.getparent()
    prev = el.getprevious()
    if el.tail is not None and el.getnext() is None:
        if prev is not None:
            prev.tail = el.tail               # the closing indentation moves up
        else:
            parent.text = el.tail
    parent.remove(el)


def _insert(parent, made, after):
    """Put `made` after `after` (None: last; False: first), indented like its siblings."""
    if after is False:
        first = next(parent.iterchildren(), None)
        if first is not None:
            first.addprevious(made)
            made.tail = parent.text
        else:
            parent.append(made)
            made.tail = parent.text
    else:
        sibling = after if after is not None else (parent[-1] if len(parent) else None)
        if sibling is not None:
            sibling.addnext(made)
            made.tail = sibling.tail
            prev = sibling.getprevious()
            sibling.tail = prev.tail if prev is not None else parent.text
        else:
            parent.append(made)
    unit, level = _indent_unit(parent)
    if unit is not None and len(made):
        etree.indent(made, space=unit, level=level)
    return made


def _indent_unit(el) -> tuple[str | None, int]:
    level = sum(1 for _ in el.iterancestors()) + 1
    text = el.text if el.text and not el.text.strip() else None
    if text is None:
        return None, level
    indent = text.rpartition("\n")[2]
    if not indent or len(indent) % level:
        return None, level
    return indent[:len(indent) // level], level


def _splice_attr(tag: bytearray, attr: str, value: str | None, enc: str):
    name = attr.encode(enc)
    matches = [m for m in _ATTR.finditer(tag) if m.group(1) == name]
    if len(matches) > 1:
        return None
    if matches:
        m = matches[0]
        if value is None:                         # drop it with the blank before it
            start = m.start()
            while start > 0 and tag[start - 1:start].isspace():
                start -= 1
            return tag[:start] + tag[m.end():]
        quote = m.group(2)[:1]
        return tag[:m.start(2)] + quote + _escape(value, quote, enc) + quote + tag[m.end(2):]
    if value is None:
        return tag
    last = list(_ATTR.finditer(tag))
    at = last[-1].end() if last else len(re.match(rb"<[^\s/>]+", bytes(tag)).group(0))
    return tag[:at] + b" " + name + b'="' + _escape(value, b'"', enc) + b'"' + tag[at:]


def _escape(value: str, quote: bytes, enc: str) -> bytes:
    text = value.replace("&", "&amp;").replace("<", "&lt;").replace("\t", "&#9;") \
        .replace("\n", "&#10;").replace("\r", "&#13;")
    text = text.replace('"', "&quot;") if quote == b'"' else text.replace("'", "&apos;")
    return text.encode(enc, "xmlcharrefreplace")


def _escape_text(text: str, enc: str) -> bytes:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;") \
        .replace("\r", "&#13;").encode(enc, "xmlcharrefreplace")


def _space_before_slash(body: bytes) -> bytes:
    # '/>' only ends empty elements: lxml escapes '>' in text and quotes in attributes
    return re.sub(rb"(?<! )/>", b" />", body)


def _root_end(data: bytes) -> int | None:
    """Where the root element ends: after the last end tag or empty tag, before any trailing
    comments or processing instructions."""
    last = None
    for m in _MARKUP.finditer(data):
        text = m.group(0)
        if text.startswith(b"</") or (m.group(1) is not None and text.endswith(b"/>")):
            last = m.end()
    return last


def _from_scratch(grammar: XmlGrammar, data: dict) -> bytes:
    w = _Writer(grammar, None)
    w.rendered = {} if RENDER_RUNS else None
    root = w.make(grammar.root, data, "")
    etree.indent(root, space=grammar.indent)
    body = etree.tostring(root, encoding="UTF-8", xml_declaration=False)
    if grammar.space_before_slash:
        body = _space_before_slash(body)
    head = (grammar.declaration + "\n").encode() if grammar.declaration else b""
    if not w.rendered:
        return head + body + b"\n"
    # each placeholder element becomes its run's text, each text's stand-in its numbers
    marks = re.compile(rb'<[^<>]*? ' + _PLACEHOLDER.encode() + rb'="(\d+)" ?/>|'
                       + re.escape(w.mark.encode()) + rb'(\d+)')
    pieces, at = [head], 0
    for m in marks.finditer(body):
        pieces += [body[at:m.start()], w.rendered[(m.group(1) or m.group(2)).decode()]]
        at = m.end()
    pieces += [body[at:], b"\n"]
    return b"".join(pieces)


RENDER_RUNS = True          # False: every record made as an element (tests compare both)
_ASIDE_MIN = 4096           # values: a longer number text is spelled beside the tree
_RENDER_MIN = 32            # records: shorter runs are made one by one
_PLACEHOLDER = "modelgram-run"


def _record_template(record: str, slots: list) -> tuple[str, list[int]] | None:
    """A record's text as a %-format with one %s per slot, and the slots in the order their
    %s come; children on lines of their own ("\n" and one "\0" per level below the record,
    for the caller to make indentation of), as make_record builds the element and
    etree.indent lays it out: the record's own attributes first, then each child where a
    field first names it (an n-th child after n - 1 siblings of its tag)."""
    tree = {"attrs": [], "children": []}       # children: [(tag, node)]
    names = [record]
    for k, (path, attr, *_) in enumerate(slots):
        node = tree
        for tag, index in path:
            names.append(tag)
            alike = [c for t, c in node["children"] if t == tag]
            while len(alike) <= index:
                made = {"attrs": [], "children": []}
                node["children"].append((tag, made))
                alike.append(made)
            node = alike[index]
        node["attrs"].append((attr, k))
        names.append(attr)
    if any(c in name for name in names for c in '<>&"%\0\n \t'):
        return None
    lines, order = [], []

    def render(tag, node, level):
        order.extend(k for _, k in node["attrs"])
        attrs = "".join(f' {a}="%s"' for a, _ in node["attrs"])
        pad = "\n" + "\0" * level if level else ""
        if not node["children"]:
            lines.append(f"{pad}<{tag}{attrs}/>")
            return
        lines.append(f"{pad}<{tag}{attrs}>")
        for child_tag, child in node["children"]:
            render(child_tag, child, level + 1)
        lines.append(f"\n{chr(0) * level}</{tag}>")

    render(record, tree, 0)
    return "".join(lines), order


def _spelled(values: np.ndarray, kind: str) -> list[str]:
    """Each value as write_field spells it (_format), in bulk."""
    if kind == INT:
        return list(map(str, values.astype(np.int64).tolist()))
    return [t[:-2] if t.endswith(".0") else t for t in map(repr, values.astype(np.float64).tolist())]


# ---------------------------------------------------------------------------------------------
# JSON, equality, locations

def coerce(grammar: XmlGrammar, data: dict) -> dict:
    """Plain data (from JSON) -> document data: record columns back into structured arrays of
    the dtypes a parse gives. An explicit stack of elements, not recursion."""
    top = [None]
    pending = [(grammar, grammar.root, data, "", top, 0)]
    while pending:
        pending.extend(reversed(_coerce(*pending.pop())))
    return top[0]


def _coerce(grammar, tag, d, ptr, holder: list, at: int) -> list:
    """Puts the element's document data at holder[at]; its children are returned as the
    same calls' arguments, to fill the lists they go in."""
    if not isinstance(d, dict):
        raise BuildError(f"{ptr or '/'} must be an element (an object)", path=ptr or "/")
    out = holder[at] = {}
    children = []
    for k, v in d.items():
        b = grammar.binding(tag, k)
        if k == "#text" and (a := grammar.text_array(tag)) is not None:
            out[k] = _array_values(a, v, f"{ptr}/#text")
        elif b is not None and isinstance(v, dict):
            out[k] = _records_from_columns(b, v, f"{ptr}/{k}")
        elif b is not None and isinstance(v, list) and all(x in ([], ()) for x in v):
            out[k] = np.zeros(len(v), [])           # records without fields (empty elements)
        elif isinstance(v, list) and not k.startswith(("@", "#")):
            items = out[k] = [None] * len(v)
            children += [(grammar, k, item, f"{ptr}/{k}/{i}", items, i)
                         for i, item in enumerate(v)]
        else:
            out[k] = v
    return children


def _records_from_columns(b: Records, columns: dict, ptr: str) -> np.ndarray:
    arrays = {}
    for name, values in columns.items():
        f, _ = _field(b, name, ptr)
        if f.kind == STRING:
            flat = [str(v) for v in np.ravel(np.asarray(values, dtype=object))]
            arrays[name] = np.array(flat, f"U{max((len(v) for v in flat), default=1) or 1}")
        else:
            try:
                arrays[name] = np.asarray(values, np.float64 if f.kind == FLOAT else np.int64)
                if f.vector and arrays[name].shape == (0,):      # JSON's [] has lost the width
                    arrays[name] = arrays[name].reshape(0, f.split or len(f.attrs))
            except (ValueError, TypeError, OverflowError):
                raise BuildError(f"{ptr}/{name}: not an array of {f.kind}s",
                                 path=f"{ptr}/{name}") from None
    lengths = {len(a) for a in arrays.values()}
    if len(lengths) > 1:
        raise BuildError(f"{ptr}: columns of different lengths {sorted(lengths)}", path=ptr)
    n = lengths.pop() if lengths else 0
    out = np.zeros(n, [(name, a.dtype, a.shape[1:]) for name, a in arrays.items()])
    for name, a in arrays.items():
        out[name] = a
    return out


def content(grammar: XmlGrammar, data: dict) -> dict:
    """The data without the derived count attributes."""
    derived = {}
    for c in grammar.counts:
        derived.setdefault(c.element, set()).add(f"@{c.attr}")
    for a in grammar.text_arrays:
        if a.count_attr:
            derived.setdefault(a.tag, set()).add(f"@{a.count_attr}")

    def stripped(tag, d):
        if not isinstance(d, dict):
            return d
        drop = derived.get(tag, ())
        new = {k: v for k, v in d.items() if k not in drop}
        pending.extend((k, v, new) for k, v in new.items()
                       if isinstance(v, list) and not k.startswith("@"))
        return new

    pending: list = []          # an explicit stack: the nesting is the file's
    top = stripped(grammar.root, data)
    while pending:
        tag, items, holder = pending.pop()
        holder[tag] = [stripped(tag, x) for x in items]
    return top


def element_at(grammar: XmlGrammar, root, ptr: str):
    """The element a data pointer names (/submeshes/0/submesh/2), or the nearest one."""
    el = root
    parts = [p for p in ptr.split("/") if p]
    i = 0
    while i < len(parts):
        key = parts[i]
        if key.startswith("@") or key == "#text":
            break
        index = int(parts[i + 1]) if i + 1 < len(parts) and parts[i + 1].isdigit() else 0
        found = _nth_child(el, _qualified(grammar, key), index)
        if found is None:
            break
        el = found
        i += 2
    return el


def pointer_of(el) -> str:
    """The data pointer of an element: its tags from the root with their index among the
    parent's children of that tag."""
    parts = []
    while el.getparent() is not None:
        tag = el.tag
        index = sum(1 for _ in el.itersiblings(tag, preceding=True))
        parts.append(f"{local(tag)}/{index}")
        el = el.getparent()
    return "/" + "/".join(reversed(parts)) if parts else ""


def locator(grammar: XmlGrammar, doc: Document) -> Callable:
    """locate(scope, block, record, inner) -> (line, column) of a record (and of the child
    holding the field at byte `inner` of the record's dtype) or of an element."""
    doc = complete(grammar, doc)
    grammar = as_read(grammar, doc)
    root, source = doc.meta["tree"].getroot(), doc.meta["xml"]

    def locate(scope, block, record, inner=None):
        el = element_at(grammar, root, scope)
        if block is None:
            target = element_at(grammar, el, str(record)) if isinstance(record, str) else el
            return source.where(target)
        rec = _nth_child(el, _qualified(grammar, block), int(record))
        if rec is None:
            return source.where(el)
        b = grammar.binding(local(el.tag), block)
        if b is not None and inner:
            arrays = _array_at(doc.data, scope, block)
            name = _field_at(arrays.dtype, inner) if arrays is not None else None
            if name:
                try:
                    f, rep = b.field(name)
                except KeyError:
                    f = None
                if f is not None and f.child:
                    child, _ = _child_path(grammar, rec, f.child, rep, create=False)
                    if child is not None:
                        return source.where(child)
        return source.where(rec)

    locate.dtype = lambda scope, block: None
    locate.element = lambda ptr: source.where(element_at(grammar, root, ptr))
    return locate


def _array_at(data, scope: str, block: str):
    d = data
    parts = [p for p in scope.split("/") if p]
    try:
        for p in parts:
            d = d[int(p)] if p.isdigit() else d[p]
        return d[block]
    except (KeyError, IndexError, TypeError):
        return None


def _field_at(dtype: np.dtype, offset: int) -> str | None:
    best = None
    for name, (sub, start) in (dtype.fields or {}).items():
        if start <= offset < start + sub.itemsize:
            best = name
    return best


def complete(grammar: XmlGrammar, doc: Document) -> Document:
    """A document whose tree matches its data (parsed again from its bytes when edited)."""
    if pristine(doc):
        return doc
    again = parse(grammar, build(grammar, doc), doc.format)
    again.meta["source"] = doc.meta.get("source")
    return again


# ---------------------------------------------------------------------------------------------
# checks: the schema, tolerated deviations, declared counts

@lru_cache(maxsize=None)
def load_schema(name: str, package: str = "modelgram.schemas") -> etree.XMLSchema:
    """An XSD by its path below `package` ("ogre/ogre_mesh.xsd")."""
    with resources.as_file(resources.files(package).joinpath(*name.split("/"))) as path:
        return etree.XMLSchema(etree.parse(str(path), _parser()))


def sniff_root(name: str, namespace: str | None = None) -> Callable[[bytes], bool]:
    """A sniffing rule: the first element of the head is <name> (after the prolog), in the
    head's UTF-8 or, after a UTF-16 byte order mark, UTF-16 text."""
    pattern = re.compile(rb"^(?:\xef\xbb\xbf)?\s*(?:<\?.*?\?>\s*|<!--.*?-->\s*|<!DOCTYPE[^>]*>\s*)*<"
                         + re.escape(name.encode()) + rb"[\s/>]", re.S)

    def sniff(head: bytes) -> bool:
        if _encoding_of(head, None) == "utf-16":
            text = bytes(head[:len(head) & ~1]).decode("utf-16" if head[:2] in (
                b"\xff\xfe", b"\xfe\xff") else ("utf-16-le" if head[:1] == b"<" else
                                                  "utf-16-be"), "replace")
            head = text.lstrip("\ufeff").encode("utf-8", "replace")
        return bool(pattern.match(head))
    return sniff
