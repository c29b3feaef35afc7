"""Hypothesis strategies derived from a text grammar (runtime/text.py) and its rules.

`documents("md5mesh")` draws documents that every rule of the format accepts; nothing here
names a field of any format. The element tree is walked once per scope (the file, and each
Repeat's records: a rule's `within`):

    Field        its kind: strings without quotes or newlines, ints, finite floats that the
                 canonical writer renders exactly (at most six decimals); `expect` its value
    Count        derived: the length of what it counts
    Optional     present or not
    Table        a structured array of a few rows, the dtype parse gives
    Values       a float array
    Repeat       a list of element dicts, each a scope of its own

Sizes (rows, records, values) are drawn first, lazily, so that a size another one depends on
is known before it; then the cells. The rules narrow what is drawn:

    Positive(n)                    n >= 1 (a Count: its table or list is not empty)
    AtMost(f, bound, factor)       f <= factor x bound
    RowCount(block, count)         block has `count` rows
    Length(values, bound)          the array holds `bound` values
    IndexRange(block, f, bound)    block[f] in 0 .. bound-1 (no rows when bound is 0)
    Parent / SingleRoot            -1 or an earlier record / only record 0 is a root
    Ordinal / ListOrdinal          record i says i
    Span(block, start, n, bound)   the run lies in 0 .. bound-1 (a `bits` mask: n's set bits)
    SpanSum(block, ..., items, f)  runs are groups of consecutive items whose f sum to 1
    UnitLength(block, f)           |v| <= 1
    Between(block, f, low, high)   low .. high-1; with Ascending, strictly increasing

A `Statements` tree (Ogre scripts) is drawn from its rules in the same way: `Vocabulary` gives
the keys each section may hold (and which sections nest where), `Form` the exact values of
its statements, `UniqueName` distinct names per namespace, `Inherits` parents among the
names drawn before. `texts(fmt)` renders a drawn document in a random but valid layout
(indentation, blank lines, comments, braces on the header's line or the next, CRLF), to
check that a file written by hand reads as that document and writes back byte for byte.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from hypothesis import strategies as st

from modelgram.runtime import registry
from modelgram.runtime.document import Document
from modelgram.runtime.rules import (
    AtMost, Ascending, Between, Form, IndexRange, Inherits, Length, ListOrdinal, Ordinal,
    Parent, Positive, RowCount, SingleRoot, Span, SpanSum, UniqueName, UnitLength, Vocabulary,
)
from modelgram.runtime.text import (
    FLOAT, INT, STRING, Count, Field, IfPresent, Repeat, Several, Statements,
    Table, TextGrammar, Values, Vec, _dtype,
)

INT_RANGE = (-1000, 1000)
FLOAT_DIGITS = 6            # the writer's %.10f renders these exactly
FLOAT_MAX = 10_000


def is_text(fmt) -> bool:
    spec = registry.get(fmt) if isinstance(fmt, str) else fmt
    return spec.engine == "text"


# ---------------------------------------------------------------------------------------------
# the model: elements and rules per scope

@dataclass
class ScopeModel:
    path: str                                   # "" the file, "meshes" each mesh
    elements: list = field(default_factory=list)        # flattened (IfPresent kept as is)
    counts: dict = field(default_factory=dict)  # Count name -> what it counts
    sized: dict = field(default_factory=dict)   # Table / Repeat / Values name -> element
    fields: dict = field(default_factory=dict)  # Field name -> Field
    rules: list = field(default_factory=list)
    children: dict = field(default_factory=dict)  # Repeat name -> ScopeModel

    def of(self, cls, **match):
        return [r for r in self.rules if isinstance(r, cls)
                and all(getattr(r, k) == v for k, v in match.items())]


class TextModel:
    def __init__(self, fmt):
        spec = registry.get(fmt) if isinstance(fmt, str) else fmt
        if not isinstance(spec.grammar, TextGrammar):
            raise TypeError(f"{spec.id} is not a text format")
        self.spec, self.grammar = spec, spec.grammar
        self.scopes: dict[str, ScopeModel] = {}
        self.root = self._scope(self.grammar.elements, "")
        for rule in (*spec.limits, *spec.rules):
            self.scopes[getattr(rule, "within", "")].rules.append(rule)

    def _scope(self, elements, path) -> ScopeModel:
        sm = ScopeModel(path)
        self.scopes[path] = sm

        def walk(es):
            for e in es:
                if isinstance(e, IfPresent):
                    walk(e.elements)
                elif isinstance(e, Count):
                    sm.counts[e.name] = e.of
                elif isinstance(e, Field):
                    sm.fields[e.name] = e
                elif isinstance(e, (Table, Values)):
                    sm.sized[e.name] = e
                elif isinstance(e, Statements):
                    sm.fields[e.name] = e
                elif isinstance(e, Repeat):
                    sm.sized[e.name] = e
                    sm.children[e.name] = self._scope(e.elements, f"{path}/{e.name}".lstrip("/"))
        walk(elements)
        sm.elements = list(elements)
        return sm


_MODELS: dict[str, TextModel] = {}


def model(fmt) -> TextModel:
    spec = registry.get(fmt) if isinstance(fmt, str) else fmt
    if spec.id not in _MODELS:
        _MODELS[spec.id] = TextModel(spec)
    return _MODELS[spec.id]


# ---------------------------------------------------------------------------------------------
# values

def strings(max_size: int = 12) -> st.SearchStrategy[str]:
    """What a quoted string may hold: latin-1 text without quotes, newlines or controls."""
    return st.text(st.characters(codec="latin-1", exclude_categories=("Cc", "Cs"),
                                 exclude_characters='"'), max_size=max_size)


def words(max_size: int = 12) -> st.SearchStrategy[str]:
    return st.text(st.sampled_from("abcdefghijklmnopqrstuvwxyzABCDEFGHIJ_0123456789."),
                   min_size=1, max_size=max_size).filter(lambda w: not w[0].isdigit())


def decimals(low: float = -FLOAT_MAX, high: float = FLOAT_MAX) -> st.SearchStrategy[float]:
    """Finite floats of at most six decimals, -0.0 included: they write and read back exact."""
    scale = 10 ** FLOAT_DIGITS
    return st.one_of(
        st.integers(int(low * scale), int(high * scale)).map(lambda m: m / scale),
        st.integers(int(np.ceil(low)), int(np.floor(high))).map(float),
        st.just(-0.0) if low <= 0 <= high else st.nothing())


def values_of(kind: str):
    if kind == INT:
        return st.integers(*INT_RANGE)
    if kind == FLOAT:
        return decimals()
    if kind == STRING:
        return strings()
    return words()


def _unit(v: list[float]) -> list[float]:
    """Shrunk to at most unit length, still six decimals: the rounding stays within 1e-6."""
    a = np.array(v, np.float64)
    n = float(np.linalg.norm(a))
    if n > 1:
        a = np.round(a / (n * (1 + 2e-6)), FLOAT_DIGITS)
    return [float(x) for x in a]


# ---------------------------------------------------------------------------------------------
# drawing one scope

class _Scope:
    """Lazily resolved sizes and header values of one scope while it is drawn."""

    def __init__(self, draw, tm: TextModel, sm: ScopeModel, parent: "_Scope | None", cap: int):
        self.draw, self.tm, self.sm, self.cap = draw, tm, sm, cap
        self.root = parent.root if parent else self
        self.sizes: dict[str, int] = {}
        self.values: dict = {}
        self.busy: set = set()

    # a rule's operand: a number, "/name" the file's, a Count, a table or list, a Field
    def resolve(self, name) -> int:
        if isinstance(name, (int, np.integer)):
            return int(name)
        if name.startswith("/"):
            return self.root.resolve(name[1:])
        if name in self.sm.counts:
            return self.size(self.sm.counts[name])
        if name in self.sm.sized:
            return self.size(name)
        return int(self.value(name))

    def _count_name(self, target: str) -> str | None:
        return next((c for c, of in self.sm.counts.items() if of == target), None)

    def size(self, name: str) -> int:
        if name in self.sizes:
            return self.sizes[name]
        if name in self.busy:
            raise RuntimeError(f"{self.tm.spec.id}: sizes of {name!r} depend on each other")
        self.busy.add(name)
        sm, element = self.sm, self.sm.sized[name]
        fixed = None
        lo, hi = 0, self.cap
        count = self._count_name(name)
        if count and sm.of(Positive, field=count):
            lo = 1
        for r in sm.of(RowCount, block=name):
            fixed = self.resolve(r.count)
        if isinstance(element, Values):
            for r in sm.of(Length, field=name):
                fixed = self.resolve(r.bound)
        for r in sm.of(IndexRange, block=name):
            if self.resolve(r.bound) <= 0:
                hi = 0
        for r in sm.of(Span, block=name):
            if r.empty_code and self.resolve(r.bound) <= 0:     # every record reads one
                hi = 0
        for r in sm.of(Between, block=name):
            span = self.resolve(r.high) - self.resolve(r.low)
            if sm.of(Ascending, block=name, field=r.field):
                hi = min(hi, max(span, 0))
            elif span <= 0:
                hi = 0
        n = fixed if fixed is not None else self.draw(st.integers(min(lo, hi), hi))
        self.busy.discard(name)
        self.sizes[name] = n
        return n

    def value(self, name: str):
        if name in self.values:
            return self.values[name]
        f: Field = self.sm.fields[name]
        if f.expect is not None:
            v = f.expect
        elif f.kind == INT:
            lo, hi = INT_RANGE
            if self.sm.of(Positive, field=name):
                lo = 1
            for r in self.sm.of(AtMost, field=name):
                lo, hi = max(0, lo), min(hi, r.factor * self.resolve(r.bound))
            v = self.draw(st.integers(min(lo, hi), hi))
        else:
            v = self.draw(values_of(f.kind))
        self.values[name] = v
        return v


@st.composite
def _scope(draw, tm: TextModel, sm: ScopeModel, parent, cap: int, index: int = 0):
    s = _Scope(draw, tm, sm, parent, cap)
    data: dict = {}
    # ListOrdinal of the parent's list fixes this record's field
    if parent is not None:
        chain = sm.path.rsplit("/", 1)[-1]
        for r in parent.sm.of(ListOrdinal, chain=chain):
            s.values[r.field] = index
    present = {}

    def walk(es):
        for e in es:
            if isinstance(e, IfPresent):
                if draw(st.booleans()):
                    walk(e.elements)
            elif isinstance(e, Statements):
                data[e.name] = draw(_statements(tm, sm, e, cap))
            elif isinstance(e, Field):
                data[e.name] = s.value(e.name)
            elif isinstance(e, Count):
                present[e.name] = e.of
            elif isinstance(e, (Table, Values, Repeat)):
                s.size(e.name)

    walk(sm.elements)
    # contents, once every size is known; tables that others index or read runs from first
    for name, element in sm.sized.items():
        n = s.sizes[name]
        if isinstance(element, Values):
            data[name] = np.array([draw(values_of(element.kind)) for _ in range(n)],
                                  _dtype(element.kind))
        elif isinstance(element, Repeat):
            child = sm.children[name]
            data[name] = [draw(_scope(tm, child, s, cap, i)) for i in range(n)]
    items = {r.items for r in sm.of(SpanSum)}
    tables = sorted((e for e in sm.sized.values() if isinstance(e, Table)),
                    key=lambda e: e.name not in items)
    for element in tables:
        data[element.name] = _table(draw, s, element, s.sizes[element.name], data)
    for count, of in present.items():
        data[count] = len(data[of])
    return data


def _table(draw, s: _Scope, table: Table, n: int, data: dict) -> np.ndarray:
    sm, name = s.sm, table.name
    columns = {}
    for c in table.columns:
        shape = (c.n,) if isinstance(c, (Vec, Several)) else ()
        columns[c.name] = [_cell(draw, s, table, c, shape, i) for i in range(n)]
    for r in sm.of(Span, block=name):
        _spans(draw, s, r, n, columns, data)
    for r in sm.of(Between, block=name):
        low, high = s.resolve(r.low), s.resolve(r.high)
        if sm.of(Ascending, block=name, field=r.field):
            picked = sorted(draw(st.lists(st.integers(low, high - 1), min_size=n, max_size=n,
                                          unique=True))) if n else []
        else:
            picked = [draw(st.integers(low, high - 1)) for _ in range(n)]
        columns[r.field] = picked
    for r in sm.of(Ascending, block=name):
        if not sm.of(Between, block=name, field=r.field):
            steps = [draw(st.integers(1, 10)) for _ in range(n)]
            columns[r.field] = list(np.cumsum(steps) - 1)
    specs = []
    for c in table.columns:
        shape = (c.n,) if isinstance(c, (Vec, Several)) else ()
        values = columns[c.name]
        if c.kind == STRING:
            flat = list(np.ravel(np.array(values, dtype=object))) if n else []
            dt = _dtype(STRING, flat)
        else:
            dt = _dtype(c.kind)
        specs.append((c.name, dt, shape))
    out = np.zeros(n, np.dtype(specs))
    for c in table.columns:
        if n:
            out[c.name] = columns[c.name]
    return out


def _cell(draw, s: _Scope, table: Table, c, shape, i: int):
    sm, name = s.sm, table.name
    n = shape[0] if shape else 1
    if sm.of(Ordinal, block=name, field=c.name):
        return i
    if sm.of(Parent, block=name, field=c.name):
        root_only = bool(sm.of(SingleRoot, block=name, field=c.name))
        if i == 0:
            return -1
        return draw(st.integers(0 if root_only else -1, i - 1))
    for r in sm.of(IndexRange, block=name, field=c.name):
        bound = s.resolve(r.bound)
        v = [draw(st.integers(0, bound - 1)) for _ in range(n)]
        return v if shape else v[0]
    if c.kind == FLOAT and sm.of(UnitLength, block=name, field=c.name):
        return _unit([draw(decimals(-1, 1)) for _ in range(n)])
    v = [draw(values_of(c.kind)) for _ in range(n)]
    return v if shape else v[0]


def _spans(draw, s: _Scope, r: Span, n: int, columns: dict, data: dict) -> None:
    """Runs that lie in 0 .. bound-1; with a SpanSum, runs are groups of consecutive items
    (drawn as a partition of them) whose blended field is normalised to sum 1."""
    bound = s.resolve(r.bound)
    sums = s.sm.of(SpanSum, block=r.block, start=r.start, count=r.length)
    if sums:                # the items are normalised even when no record reads them
        rule = sums[0]
        m = len(data[rule.items])         # items are drawn before the records reading them
        cuts = sorted(draw(st.lists(st.integers(1, m - 1), unique=True, max_size=m - 1))) \
            if m > 1 else []
        groups = list(zip([0, *cuts], [*cuts, m])) if m else []
        items = data[rule.items]
        for a, b in groups:
            parts = np.array([draw(st.integers(1, 1000)) for _ in range(b - a)], np.float64)
            items[rule.field][a:b] = np.round(parts / parts.sum(), FLOAT_DIGITS)
        picks = [groups[draw(st.integers(0, len(groups) - 1))] for _ in range(n)]
        columns[r.start] = [a for a, _ in picks]
        columns[r.length] = [b - a for a, b in picks]
        return
    starts, lengths = [], []
    for _ in range(n):
        least = 1 if r.empty_code else 0
        k = draw(st.integers(min(least, max(bound, 0)), max(bound, 0)))
        first = draw(st.integers(0, max(bound - k, 0))) if bound > 0 else 0
        if bound > 0 and first >= bound:
            first = bound - 1
        if r.bits:
            bits = [b for b in range(64) if r.bits >> b & 1]
            k = min(k, len(bits))
            chosen = draw(st.lists(st.sampled_from(bits), min_size=k, max_size=k, unique=True))
            length = sum(1 << b for b in chosen)
        else:
            length = k
        starts.append(first)
        lengths.append(length)
    columns[r.start], columns[r.length] = starts, lengths


# ---------------------------------------------------------------------------------------------

def documents(fmt, *, max_records: int = 5) -> st.SearchStrategy[Document]:
    """Valid documents of a text format (an id or a FormatSpec): every Table, Repeat and
    Values at most `max_records` long (a Values whose length a rule ties to a field may be
    longer: factor x that many), each Count set to the length it counts."""
    tm = model(fmt)
    return _scope(tm, tm.root, None, max_records).map(lambda data: Document(tm.spec.id, data))


# ---------------------------------------------------------------------------------------------
# statement trees

def tokens_of(lexer) -> st.SearchStrategy[str]:
    """Values as a script writes them: words and numbers, $variables, quoted strings (with
    spaces, braces, colons, line breaks and escaped quotes where the lexer allows them)."""
    inner = "abc XYZ{}:;*-._/" + ("\n" if lexer.quote_escape else "")
    quoted = st.lists(st.one_of(st.sampled_from(inner),
                                st.just(lexer.quote_escape + lexer.quote) if lexer.quote_escape
                                else st.nothing()), max_size=8)
    return st.one_of(
        words(),
        decimals(-10, 10).map(lambda v: f"{v:g}"),
        words(6).map(lambda w: "$" + w),
        quoted.map(lambda parts: lexer.quote + "".join(parts) + lexer.quote))


@st.composite
def _statements(draw, tm: TextModel, sm: ScopeModel, element: Statements, cap: int):
    rules = [r for r in sm.rules if getattr(r, "tree", None) == element.name]
    vocab = next((r for r in rules if isinstance(r, Vocabulary)), None)
    forms = {r.key: r for r in rules if isinstance(r, Form)}
    spaces = {k: i for r in rules if isinstance(r, UniqueName)
              for i, keys in enumerate(r.namespaces) for k in keys}
    inherits = any(isinstance(r, Inherits) for r in rules)
    lexer = tm.grammar.lexer
    value = tokens_of(lexer)
    defined: list[str] = []        # top-level names drawn so far: parents to choose from
    taken: set = set()

    def key_word():
        return draw(words(10).filter(lambda w: w not in element.modifiers and w not in forms))

    def values_for(key):
        if key in forms:
            return [("$" + draw(words(6))) if want == "$" else draw(value) if want is None
                    else want for want in forms[key].form]
        return draw(st.lists(value, max_size=4))

    def body(section_key, depth):
        section = vocab.sections.get(section_key) if vocab else None
        checked = section is not None and not section.open
        attributes = sorted(section.attributes | vocab.anywhere) if checked else []
        nested = sorted(k for k in section.sections if k in vocab.sections) if checked else []
        out = []
        for _ in range(draw(st.integers(0, 3 if depth else cap))):
            nest = depth < 3 and draw(st.booleans()) and (nested or not checked)
            if not nest and not attributes and checked:
                continue
            if nest:
                key = draw(st.sampled_from(nested)) if checked else key_word()
                node = {}
                if depth == 0 and element.modifiers and draw(st.integers(0, 4)) == 0:
                    node["modifiers"] = [draw(st.sampled_from(element.modifiers))]
                if depth == 0 and key in spaces:
                    ident = (spaces[key], tuple(node.get("modifiers", ())))
                    name = draw(words(12).filter(lambda w: (*ident, w) not in taken))
                    taken.add((*ident, name))
                    values = [name]
                else:
                    values = draw(st.lists(value, max_size=2))
                node.update(key=key, values=values)
                if depth == 0 and inherits and element.inherit and defined and draw(st.booleans()):
                    node["parents"] = [draw(st.sampled_from(defined))]
                node["body"] = body(key, depth + 1)
                if depth == 0 and values:
                    defined.append(values[0])         # as written: a parent is a token too
            else:
                key = draw(st.sampled_from(attributes)) if checked else key_word()
                if key in forms and depth:       # `import` and the like: the file's level
                    continue
                node = {"key": key, "values": values_for(key)}
            out.append(node)
        return out

    return body("", 0)


def _statement_element(tm: TextModel) -> Statements:
    found = [e for e in tm.grammar.elements if isinstance(e, Statements)]
    if not found:
        raise TypeError(f"{tm.spec.id} has no statement tree")
    return found[0]


@st.composite
def layouts(draw, lexer, element: Statements, items: list) -> str:
    """`items` (statements) written in a random layout that reads back as the same tree."""
    nl = draw(st.sampled_from(["\n", "\r\n"]))
    lc = lexer.line_comment
    bc = lexer.block_comment

    def space():
        return draw(st.sampled_from([" ", "  ", "\t", " \t "]))

    def comment_line():
        if lc and draw(st.integers(0, 5)) == 0:
            return f"{lc} {draw(st.sampled_from(['note', '{ } :', 'x // y', '']))}{nl}"
        return ""

    def inline():
        if bc and draw(st.integers(0, 6)) == 0:
            text = draw(st.sampled_from(["", "c", f"two{nl}lines", "{ }"]))
            return f"{space()}{bc[0]}{text}{bc[1]}{space()}"
        return space()

    out: list[str] = []
    commented = [False]             # the line ends in a comment: what follows needs a new line

    def line_start(depth):
        commented[0] = False
        out.append(draw(st.sampled_from([nl, nl + nl, nl + "   " + nl])))
        out.append(comment_line())
        out.append(draw(st.sampled_from(["\t", "    ", "  ", ""])) * depth)

    def statement(node, depth):
        out.append(inline().join([*node.get("modifiers", []), node["key"], *node["values"]]))
        if "parents" in node:
            out.append(draw(st.sampled_from([" ", ""])) + element.inherit)
            out.append(draw(st.sampled_from([" ", "", nl + "\t"])))     # a parent may start a line
            out.append(space().join(node["parents"]))
        if "body" in node:
            if draw(st.booleans()):
                line_start(depth)
            else:
                out.append(space())
            out.append("{")
            for k, child in enumerate(node["body"]):
                # on the line of `{` or of a `}`; after a property, a new line
                same_line = k == 0 or "body" in node["body"][k - 1]
                if draw(st.integers(0, 3)) or not same_line or commented[0]:
                    line_start(depth + 1)
                else:
                    out.append(space())
                statement(child, depth + 1)
            if node["body"] and "body" not in node["body"][-1] and not commented[0] \
                    and draw(st.integers(0, 3)) == 0:
                out.append(space())          # `lighting off }`: a brace ends a property too
            else:
                line_start(depth)
            out.append("}")
        elif lc and draw(st.integers(0, 4)) == 0:
            out.append(f"{space()}{lc} after")
            commented[0] = True

    out.append(comment_line())
    for i, node in enumerate(items):
        if i and ("body" not in items[i - 1] or commented[0] or draw(st.integers(0, 3))):
            line_start(0)
        elif i:
            out.append(space())
        statement(node, 0)
    out.append(draw(st.sampled_from(["", nl, nl + nl])))
    return "".join(out)


def texts(fmt, *, max_records: int = 4) -> st.SearchStrategy[tuple[Document, bytes]]:
    """(document, bytes): a drawn document of a statement-tree format and a hand-written
    looking file of it (see `layouts`)."""
    tm = model(fmt)
    element = _statement_element(tm)

    @st.composite
    def draw_both(draw):
        doc = draw(documents(fmt, max_records=max_records))
        text = draw(layouts(tm.grammar.lexer, element, doc.data[element.name]))
        return doc, text.encode(tm.grammar.encoding)

    return draw_both()
