"""Rules of an XML document against its grammar: the grammar's XSD (shipped beside it, or an
official one installed on the machine and found at run time), the deviations from it that a
reader tolerates, and the count attributes the grammar declares. Each finding is at its
element's line:column and data pointer."""

from __future__ import annotations

import copy
import importlib.util
import os
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from lxml import etree

from modelgram.runtime.catalogue import GENERIC, Code, Severity
from modelgram.runtime.xml import (
    XmlGrammar, _count_of, _parser, as_read, complete, load_schema, local, pointer_of,
)


@dataclass(frozen=True)
class Installed:
    """An XSD the format does not ship (another party's, installed on the machine) for the
    documents in `namespace`, looked for at run time: first the paths the user gives (an
    option, then environment variable `env`: paths joined by os.pathsep, each an XSD or a
    folder holding one of `files`' names), then each of `files`. A path is absolute, or
    "package:inner/path": a file inside an installed Python package, found without importing
    it. `imports` maps each schemaLocation the XSD imports (a URL) to local candidates of the
    same kinds, the first present used: the network is never asked. `title` names it in
    messages, `hint` says how to get one."""

    namespace: str
    files: tuple[str, ...]
    env: str = ""
    imports: tuple[tuple[str, tuple[str, ...]], ...] = ()
    title: str = "the XSD"
    hint: str = ""


class SchemaUnavailable(Exception):
    """No installed XSD fits, or the one found does not compile: the message says where it
    looked."""


def resolve_path(candidate: str) -> Path | None:
    """The file a candidate names ("package:inner/path" inside an installed package), or
    None when it is not there."""
    package, sep, inner = candidate.partition(":")
    if sep and "/" not in package and "\\" not in package and len(package) > 1:
        try:
            found = importlib.util.find_spec(package)
        except (ImportError, ValueError):
            found = None
        places = list(found.submodule_search_locations or []) if found else []
        path = next((Path(p) / inner for p in places if (Path(p) / inner).is_file()), None)
        return path
    path = Path(candidate)
    return path if path.is_file() else None


def _target_namespace(path: Path) -> str | None:
    """An XSD's targetNamespace, from its root element alone."""
    try:
        for _, el in etree.iterparse(str(path), events=("start",), resolve_entities=False,
                                     no_network=True, load_dtd=False):
            return el.get("targetNamespace")
    except (etree.XMLSyntaxError, OSError):
        return None
    return None


def find_schema(installed: tuple[Installed, ...], namespace: str | None,
                given: tuple[str, ...] = ()) -> tuple[etree.XMLSchema, Path]:
    """The compiled XSD for documents in `namespace` and where it was found; SchemaUnavailable
    saying every place looked at (and why each did not fit) when there is none."""
    wanted = next((i for i in installed if i.namespace == namespace), None)
    if wanted is None:
        raise SchemaUnavailable(f"no schema is known for namespace {namespace!r}")
    looked = []
    env = os.environ.get(wanted.env, "") if wanted.env else ""
    user = [("the option", p) for p in given] + [
        (f"${wanted.env}", p) for p in env.split(os.pathsep) if p]
    names = [Path(f.partition(":")[2] if ":" in f and not Path(f).is_absolute() else f).name
             for f in wanted.files]
    for origin, raw in user:
        path = Path(raw).expanduser()
        inside = [path / n for n in names] if path.is_dir() else [path]
        for p in inside:
            if not p.is_file():
                looked.append(f"{p} ({origin}: {'no such file' if not p.exists() else 'not a file'})")
                continue
            target = _target_namespace(p)
            if target != namespace:
                looked.append(f"{p} ({origin}: its targetNamespace is {target!r})")
                continue
            return _compiled(str(p), wanted), p
    if wanted.env and not env:
        looked.append(f"${wanted.env} (not set)")
    for candidate in wanted.files:
        p = resolve_path(candidate)
        if p is None:
            looked.append(f"{candidate} (not there)")
            continue
        return _compiled(str(p), wanted), p
    raise SchemaUnavailable(f"{wanted.title} was not found; looked at " + "; ".join(looked)
                            + (f". {wanted.hint}" if wanted.hint else ""))


def _compiled(path: str, wanted: Installed) -> etree.XMLSchema:
    try:
        return _compile(path, wanted.imports, os.path.getmtime(path))
    except (etree.XMLSchemaParseError, etree.XMLSyntaxError, OSError) as e:
        raise SchemaUnavailable(f"{wanted.title} at {path} does not compile: {e}") from None


@lru_cache(maxsize=8)
def _compile(path: str, imports: tuple, mtime: float) -> etree.XMLSchema:
    """The XSD at `path` compiled, its imports read from local files (`imports`), every other
    URL refused: no network, no entity, no DTD."""
    local_files = {}
    for url, candidates in imports:
        found = next((p for p in map(resolve_path, candidates) if p is not None), None)
        if found is not None:
            local_files[url] = found

    class Local(etree.Resolver):
        def resolve(self, url, pubid, context):
            if url in local_files:
                return self.resolve_filename(str(local_files[url]), context)
            if url == path or url == Path(path).as_uri():
                return None
            return self.resolve_string(_NOTHING, context)   # never fetched

    parser = _parser()
    parser.resolvers.add(Local())
    tree = etree.parse(path, parser)
    wanted = tree.xpath("//xs:import/@schemaLocation | //xs:include/@schemaLocation",
                        namespaces={"xs": "http://www.w3.org/2001/XMLSchema"})
    missing = [str(url) for url in wanted if str(url) not in local_files]
    if missing:
        raise SchemaUnavailable(f"{path} imports {', '.join(missing)}, found nowhere on this "
                                f"machine (looked at: " + "; ".join(
                                    c for url, cs in imports if url in missing for c in cs)
                                + "); the network is never asked")
    return etree.XMLSchema(tree)


_NOTHING = '<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema"/>'


# -- list texts checked by numpy instead of the XSD validator -------------------------------

_CLASS = np.full(256, 5, np.uint8)          # 0 digit, 1 ".", 2 e/E, 3 sign, 4 blank, 5 other
_CLASS[np.frombuffer(b"0123456789", np.uint8)] = 0
_CLASS[[ord(".")]] = 1
_CLASS[[ord("e"), ord("E")]] = 2
_CLASS[[ord("+"), ord("-")]] = 3
_CLASS[[32, 9, 10, 13]] = 4


def _shapes(*forms: str) -> np.ndarray:
    """Codes of token shapes: a token's classes with each run of digits as one digit."""
    return np.array(sorted({sum((int(c) + 1) * 6 ** i for i, c in enumerate(f)) for f in forms}))


_MANTISSAS = ("0", "01", "010", "10")           # 1  1.  1.5  .5
# forms libxml2 surely accepts (it takes more: "1e", INF, NaN, "-0" as an unsignedLong; a
# text holding any of those is left to the validator)
_LEXICAL = {
    "xs:double": (_shapes(*(s + m + e for s in ("", "3") for m in _MANTISSAS
                            for e in ("", "20", "230"))), None),
    "xs:long": (_shapes("0", "30"), 18),           # at most 18 digits: in range
    "xs:unsignedLong": (_shapes("0"), 19),
}


def lexically_valid(text: bytes, item: str) -> bool:
    """Whether every whitespace-separated token of `text` is surely a valid lexical form of
    XSD type `item` (xs:double, xs:long, xs:unsignedLong), by numpy over the whole text: a
    token's shape (sign, digits, point, exponent) is one of the type's and, for integers, it
    has few enough digits to be in range. False means "not surely": the validator decides."""
    shapes, max_digits = _LEXICAL[item]
    if not text:
        return True
    if max_digits is not None and not text.translate(None, _DIGITS_BLANKS):
        # digits and blanks only (most index lists): no run of more digits than the type's
        return b"0" * (max_digits + 1) not in text.translate(_ZEROS_SPACES)
    if max_digits is None and not text.translate(None, _DECIMAL_BYTES):
        return _plain_decimals(text)
    c = _CLASS.take(np.frombuffer(text, np.uint8))
    if max_digits is not None:
        return _integers(c, max_digits, signed=len(shapes) > 1)
    if (c == 5).any():
        return False
    digit = c == 0
    starts_run = digit
    starts_run[1:] &= ~digit[:-1]                   # (digit is not needed past here)
    c = c[(c != 0) | starts_run]                   # each run of digits as one
    solid = c != 4
    edges = np.flatnonzero(np.diff(solid.view(np.int8), prepend=0, append=0))
    first, last = edges[0::2], edges[1::2]
    if not len(first):
        return True
    lengths = last - first
    if int(lengths.max()) > 8:
        return False
    at = np.flatnonzero(solid)
    position = at - np.repeat(first, lengths)
    weights = (c[at].astype(np.int64) + 1) * 6 ** position
    codes = np.add.reduceat(weights, np.concatenate([[0], np.cumsum(lengths)[:-1]]))
    return bool(np.isin(codes, shapes).all())


_DIGITS_BLANKS = b"0123456789 \t\n\r"
_DECIMAL_BYTES = b"0123456789.- \t\n\r"


_ZEROS_SPACES = bytes.maketrans(b"0123456789\t\n\r", b"0000000000   ")


def _plain_decimals(text: bytes) -> bool:
    """Tokens of digits, points and minus signs only (no exponent): each is [-]digits,
    [-]digits., [-].digits or [-]digits.digits when every minus starts a token before a digit
    or a point, no token holds two points and every point has a digit beside it. Only the
    signs' and points' neighbours are looked at; two points in one token are two points
    side by side once the digits and signs are deleted."""
    b = np.frombuffer(text, np.uint8)
    n = len(b)
    minus = np.flatnonzero(b == 45)
    if len(minus):
        if minus[-1] == n - 1:
            return False
        before = b[np.maximum(minus - 1, 0)]
        if ((minus > 0) & (before > 32)).any():
            return False
        after = b[minus + 1]
        if not (((after - np.uint8(48)) < 10) | (after == 46)).all():
            return False
    dots = np.flatnonzero(b == 46)
    if len(dots):
        before = b[np.maximum(dots - 1, 0)]
        after = b[np.minimum(dots + 1, n - 1)]
        digit_before = (dots > 0) & ((before - np.uint8(48)) < 10)
        digit_after = (dots < n - 1) & ((after - np.uint8(48)) < 10)
        if not (digit_before | digit_after).all():
            return False
        if b".." in text.translate(None, b"0123456789-"):
            return False                           # two points in one token
    return True


def _integers(c: np.ndarray, max_digits: int, signed: bool) -> bool:
    """Tokens of digits (after a sign, `signed`) of at most `max_digits` digits, from the
    classes of a text's bytes: the gaps between blanks bound every token's length."""
    sign = c == 3
    if signed and sign.any():
        at = np.flatnonzero(sign)
        before = np.where(at > 0, c[np.maximum(at - 1, 0)], 4)
        after = c[np.minimum(at + 1, len(c) - 1)]
        if (before != 4).any() or (after != 0).any() or at[-1] == len(c) - 1:
            return False
        limit = max_digits + 1
    elif sign.any():
        return False
    else:
        limit = max_digits
    if ((c != 0) & (c != 4) & ~sign).any():
        return False
    blanks = np.flatnonzero(c == 4)
    gaps = np.diff(blanks, prepend=-1, append=len(c)) - 1
    return int(gaps.max()) <= limit


@dataclass(frozen=True)
class SchemaValid:
    """The document against the grammar's XSD: every entry of lxml's error log is a finding,
    at the element's line:column and data pointer. `code`: the finding's code (XML_SCHEMA,
    or a format's own), `installed`: the official XSDs found at run time (Installed) instead
    of one shipped beside the grammar; `unavailable`: the code saying none was found (a
    warning, an error under a profile with the tier `strict_tier`)."""

    code: str = "XML_SCHEMA"
    installed: tuple[Installed, ...] = ()
    unavailable: str = ""
    doc: str = ""
    strict_tier: str = "strict"
    # (element, XSD item type) of elements the XSD types as a list of xs:double, xs:long or
    # xs:unsignedLong wherever they stand: a long text of one is checked by numpy
    # (lexically_valid) and, when surely valid, set aside while the validator runs; the
    # verdict and every message stay the validator's
    lists: tuple[tuple[str, str], ...] = ()
    aside_min: int = 1 << 14                    # characters: shorter texts stay

    def codes(self):
        generic = [c for c in GENERIC if c.code == self.code]
        own = generic or [Code(self.code, Severity.ERROR, "{reason}", "SCHEMA", self.doc or
                               "The document breaks its official XSD.")]
        if self.unavailable:
            own.append(Code(self.unavailable, Severity.WARNING, "{reason}", "SCHEMA",
                            "No official XSD of the document's version was found (the "
                            "message says where modelgram looked, and how to get one), or "
                            "the one found does not compile: the document is not checked "
                            "against it. A warning; an error under the strict profile."))
        return own

    def findings(self, context):
        grammar = context.spec.grammar
        doc = complete(grammar, context.doc)
        if self.installed:
            try:
                schema, _ = find_schema(self.installed, as_read(grammar, doc).namespace,
                                        tuple(getattr(context, "schemas", ())))
            except SchemaUnavailable as e:
                f = self.codes()[-1](reason=str(e), path="/")
                if self.strict_tier in context.tiers:
                    f.severity = Severity.ERROR
                return [f], 1
        else:
            schema = load_schema(grammar.schema)
        source = doc.meta["xml"]
        tree = self._aside(_without_entities(doc.meta["tree"], source.data), source)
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
            out.append(self.codes()[0](reason=_schema_message(entry.message, source.tree),
                                       line=line, column=column,
                                       path=pointer_of(el) if el is not None else "/"))
        return out, len(log)


    def _aside(self, tree, source):
        """The tree to validate: `tree`, or a copy of it whose long list texts that are
        surely valid are emptied (an empty list is valid for these types: no length facet).
        The document's own tree is left as it was (its texts are what a structural edit
        writes): `_copy_without_texts`. The texts are found and checked in the source bytes
        where those are the texts one for one, else read from a copy."""
        if not self.lists:
            return tree
        namespace = etree.QName(tree.getroot()).namespace
        item = {name: kind for name, kind in self.lists}
        picks = _long_texts(source, {n.encode(): k for n, k in item.items()}, self.aside_min)
        if picks is not None and not picks:
            return tree
        if picks is not None:                  # element numbers in document order
            found = tree.xpath("(//*)[" + " or ".join(f"position()={k + 1}"
                                                      for k in picks) + "]")
            return _copy_without_texts(tree, [
                el for el in found if etree.QName(el).namespace == namespace and
                local(el.tag) in item and len(el) == 0])
        checked = copy.deepcopy(tree)
        names = " or ".join(f"local-name()='{name}'" for name in item)
        for el in checked.xpath(f"//*[({names}) and namespace-uri()='{namespace or ''}' and "
                                f"string-length(text()) >= {int(self.aside_min)}]"):
            text = el.text
            if len(el) == 0 and text.isascii() and \
                    lexically_valid(text.encode("ascii"), item[local(el.tag)]):
                el.text = None
        return checked


def _copy_without_texts(tree, elements: list):
    """A copy of the tree whose `elements` (that hold text alone) are empty: each is swapped
    for an empty stand-in (its tag, attributes, tail and line) while the tree is copied, then
    put back. Neither its long text is copied nor the tree's own nodes edited: each element
    goes back as it was (the same node, text and tail, only moved out and in)."""
    swapped = []
    try:
        for el in elements:
            if el.getparent() is None:          # the root: its text stays, for the validator
                continue
            stand_in = el.makeelement(el.tag, el.attrib, el.nsmap)
            stand_in.tail, stand_in.sourceline = el.tail, el.sourceline
            el.getparent().replace(el, stand_in)
            swapped.append((el, stand_in))
        return copy.deepcopy(tree)
    finally:
        for el, stand_in in reversed(swapped):
            stand_in.getparent().replace(stand_in, el)


def _long_texts(source, names: dict, least: int) -> list | None:
    """The document-order numbers of the elements named in `names` whose text, at least
    `least` bytes running from their start tag to their end tag, is surely valid for their
    item type (the form the read found in it, else lexically_valid over the source bytes);
    None where the source bytes cannot be scanned (an encoding not ASCII-compatible): the
    caller reads the texts instead."""
    tags = source.tags()
    if tags is None:
        return None
    data = source.data
    forms = source.forms_at()       # texts the read proved of a form: not checked again
    lt = np.flatnonzero(np.frombuffer(data, np.uint8) == 60)
    picks = []
    for i in np.flatnonzero(np.diff(lt) > least).tolist():
        start, stop = int(lt[i]), int(lt[i + 1])
        k = int(np.searchsorted(tags, start))
        if k >= len(tags) or int(tags[k]) != start or data[stop:stop + 2] != b"</":
            continue                           # no start tag, or not text to its end tag
        _, end = source.tag(start)
        if end > stop or data[end - 2:end] == b"/>":
            continue
        name = _TAG_NAME.match(data, start).group(1).rpartition(b":")[2]
        kind = names.get(name)
        if kind is not None and (kind in _PROVEN.get(forms.get(start), ()) or
                                 lexically_valid(data[end:stop], kind)):
            picks.append(k)
    return picks


# the item types a number text of each form the read found (Source.forms) surely is:
# digits within int64, [+-]digits within int64, [+-]digits with a point somewhere
_PROVEN = {"digits": ("xs:double", "xs:long", "xs:unsignedLong"),
           "integers": ("xs:double", "xs:long"), "decimals": ("xs:double",)}


_TAG_NAME = re.compile(rb"<([^\s/>]+)")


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


def _schema_message(message: str, tree=None) -> str:
    """libxml2's message, XML Schema's namespace as xs: and the document's own left out."""
    message = message.replace("{http://www.w3.org/2001/XMLSchema}", "xs:")
    namespace = etree.QName(tree.getroot()).namespace if tree is not None else None
    return message.replace(f"{{{namespace}}}", "") if namespace else message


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
