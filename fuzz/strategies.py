"""Hypothesis strategies derived from a format's grammar and its declarative rules.

`documents("md3")` draws documents that every rule of the format accepts, for any registered
binary format; nothing here names a field of md2, md3 or any other format.

How a grammar becomes a strategy
--------------------------------
A binary grammar is a tree of sections: the file's own header and blocks, and for each chain
a section of its own (md3's surfaces). `Model` looks at every kind of section once
(`SectionModel`): each header field is *constant* (magic, version), *derived* (counts, offsets,
record sizes, the end offset: build computes them) or *free*, and each rule is filed under the
section its `within` names ("" the file's header, "surfaces" every surface). A document is then
drawn top-down, one section at a time (`_section`):

1. free header fields, over their construct type's range;
2. sizes: every count (a block may have several: md3's tags are num_frames x num_tags), every
   record dimension a header field gives (md2's num_xyz) and every chain's length, at most
   `max_records`; bounds are drawn before the counts of the records that index into them, and
   a bound of 0 leaves those records out;
3. fields an Equals rule ties to another one copy its value, so a count that shapes blocks in
   several sections agrees everywhere (md3's num_frames: frames, tags and each surface's
   xyznormals);
4. blocks: records of the block's numpy dtype (`dtype_of`) in the shape of its counts, each
   scalar record field drawn as one column; one of two blocks sharing an offset field
   (a negative-offset alternative, MDR's compressed frames) is drawn, the other left empty;
   records that own a varying number of items (md4's vertices and their weights) get a count
   of items each, and the items of all of them in one array; run lists are drawn as
   well-formed runs; chain elements are drawn as sections of their own.

The rules narrow what is drawn:

    Positive(count)                 count >= 1
    Limit(field, limit)             field <= limit (< limit if inclusive), for the profile's tiers
    Equals(field, other)            field takes other's value ("/name": the file header's)
    IndexRange(block, f, bound)     block[f] in 0 .. bound-1
    Finite(block, f)                finite floats
    Terminated(block, f)            a NUL within the width
    RunListWalk(runlist, i, bound)  a well-formed run list whose item field i is < bound
    WeightSum(block, n, items, f)   each record owns at least one item; their f sum to 1
    Const / Expect                  their one value

Derived fields are never drawn: `canonical_layout` computes them for the canonical layout
(each section's header, then its blocks and chains in grammar order, chain elements back to
back), without the engine, so `parse(build(d)) == d` checks the engine against that layout,
not against itself.

`minimal_document` builds the smallest valid document with chosen sizes (so the limit tests
reach 8192 triangles in a surface without drawing them), `with_value` changes one field of one
section and keeps the rest valid, `invalid_variants` breaks a valid document once per rule so
that exactly that rule's code fires, and `scenes` draws triangle-mesh Scenes for scene-level
fuzzing. Sections are addressed as findings address them: "" the file's header, "/surfaces/0"
the first surface.
"""

from __future__ import annotations

import math
import string
from dataclasses import dataclass, field
from typing import Callable, Iterable, Iterator

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from modelgram.runtime import registry
from modelgram.runtime.binary import (
    BinaryGrammar, Block, Chain, RunList, Section, dims_of, dtype_of, field_offset,
)
from modelgram.runtime.document import Document
from modelgram.runtime.rules import (
    Equals, Finite, IndexRange, Limit, Positive, RunListWalk, Terminated, WeightSum,
)

# A limit of at most this many records is cheap enough for edge mode to draw exactly
# (md2's 32 skins, md3's 16 tags); bigger ones (4096 triangles) and chains (32 surfaces, each
# a section of its own) are left to deterministic tests.
EDGE_LIMIT_RECORDS = 64

Resolve = Callable[[str | int], int]     # a rule's operand -> its value in one section


# ---------------------------------------------------------------------------------------------
# record dtypes as flat columns

@dataclass(frozen=True)
class Leaf:
    """One scalar field of a record: its path ('' for a plain record, 'verts/v'), its scalar
    dtype and its shape within one record (nested subarrays flattened)."""

    path: str
    dtype: np.dtype
    shape: tuple[int, ...]


def leaves(dtype: np.dtype, prefix: str = "", outer: tuple[int, ...] = ()) -> list[Leaf]:
    base, shape = dtype, outer
    while base.subdtype is not None:        # md3's bounds: float32[2][3] nests two subarrays
        base, inner = base.subdtype
        shape += tuple(inner)
    if base.names is None:
        return [Leaf(prefix, base, shape)]
    out: list[Leaf] = []
    for name in base.names:
        out += leaves(base.fields[name][0], f"{prefix}/{name}" if prefix else name, shape)
    return out


def column(arr: np.ndarray, path: str) -> np.ndarray:
    """A writable view of a (nested) record field; the array itself for path ''."""
    for part in path.split("/") if path else ():
        arr = arr[part]
    return arr


# ---------------------------------------------------------------------------------------------
# a format's grammar and rules, indexed for drawing

@dataclass
class FieldRules:
    """What the rules require of one block's record fields (or the header's), by field path."""

    bounds: dict[str, str | int] = field(default_factory=dict)
    finite: set[str] = field(default_factory=set)
    terminated: set[str] = field(default_factory=set)


class SectionModel:
    """One kind of section (the file's root, or a chain's element) and the rules filed under
    it: which header fields are free, fixed, derived or tied to another, the range of every
    size, and what the rules ask of each record field."""

    def __init__(self, section: Section, path: str):
        self.section, self.path = section, path
        self.header_cons = {sc.name: sc for sc in section.header.subcons}
        self.consts = section.const_fields()
        derived = section.derived_fields()
        self.free = [n for n in self.header_cons if n not in derived and n not in self.consts]
        self.chains = {c.count: c for c in section.chains()}
        self.runlists: dict[str, RunList] = {}
        # offset field -> the blocks sharing it when one is a negative-offset alternative
        plain = section.plain_blocks()
        self.alternatives = {b.offset: [o for o in plain if o.offset == b.offset]
                             for b in plain if b.negative_offset}
        # items array (the document key of a variable record's items) -> the owning block
        self.owners = {b.variable.items: b for b in plain if b.variable}
        self.weights: dict[str, WeightSum] = {}   # owning block -> the rule weighing its items
        self.limits: list[Limit] = []             # active in the profile
        self.upper: dict[str, int] = {}           # field -> largest value the limits allow
        self.positive: set[str] = set()
        self.ties: dict[str, str] = {}            # field -> the field it Equals
        self.fields: dict[str | None, FieldRules] = {}    # block (None: header) -> its rules
        self.items: dict[str, FieldRules] = {}    # run list items, by run list block

    def add(self, rule) -> None:
        if isinstance(rule, Limit):
            self.limits.append(rule)
            top = rule.limit - 1 if rule.inclusive else rule.limit
            self.upper[rule.field] = min(top, self.upper.get(rule.field, top))
        elif isinstance(rule, Positive):
            self.positive.add(rule.field)
        elif isinstance(rule, Equals):
            self.ties[rule.field] = rule.other
        elif isinstance(rule, IndexRange):
            self._rules(rule.block).bounds[rule.field] = rule.bound
        elif isinstance(rule, Finite):
            self._rules(rule.block).finite.add(rule.field)
        elif isinstance(rule, Terminated):
            self._rules(rule.block).terminated.add(rule.field)
        elif isinstance(rule, RunListWalk):
            self.runlists[rule.runlist.block] = rule.runlist
            self.items.setdefault(rule.runlist.block, FieldRules()).bounds[rule.index] = rule.bound
        elif isinstance(rule, WeightSum):
            self.weights[rule.block] = rule
        else:
            # Drawing past a rule would make "valid" documents that are not.
            raise TypeError(f"no strategy knows how to satisfy {rule!r}")

    def finish(self) -> None:
        """Index what the rules say, once they are all added."""
        blocks = [b for b in self.section.plain_blocks() if b.name not in self.runlists]
        self.counts = list(dict.fromkeys(c for b in blocks for c in b.counts))
        self.dims = sorted(set(dims_of(self.section).values()))
        # count -> the bounds its records' indices must stay below
        self.bounds_on: dict[str, list] = {}
        for name, rules in self.fields.items():
            if name is not None and rules.bounds:
                for c in self.block_of(name).counts:
                    self.bounds_on.setdefault(c, []).extend(rules.bounds.values())
        bounds = {b for bs in self.bounds_on.values() for b in bs if isinstance(b, str)}
        # A bound of records that must exist (a Positive count) must leave them a valid index.
        self.needs_one = self.positive | {b for c, bs in self.bounds_on.items()
                                          if c in self.positive for b in bs if isinstance(b, str)}
        sizes = list(dict.fromkeys(self.counts + self.dims + list(self.chains)))
        self.sizes = sorted(sizes, key=lambda n: n not in bounds)        # bounds first
        # the order fields get their values in: a tie after what it copies
        self.order = ([n for n in self.free + self.sizes if n not in self.ties]
                      + [n for n in self.free + self.sizes if n in self.ties])
        drawn = set(self.free + self.sizes) | {b.count for b in self.section.plain_blocks()
                                               if b.name in self.runlists}
        for name in [*self.ties, *self.upper, *self.positive]:
            if name not in drawn:
                raise TypeError(f"no strategy draws {self.path or 'the header'}'s {name}, "
                                "which a rule constrains (derived, but not a size)")

    def _rules(self, block) -> FieldRules:
        return self.fields.setdefault(block, FieldRules())

    def rules_of(self, block) -> FieldRules:
        return self.fields.get(block, FieldRules())

    def block_of(self, name: str) -> Block:
        """The block of a rule's `block`: a block's name, or a variable record's items."""
        return self.owners.get(name) or self.section.block(name)

    def child(self, chain: Chain) -> str:
        return f"{self.path}/{chain.name}" if self.path else chain.name

    def lowest(self, name: str) -> int:
        return 1 if name in self.needs_one else 0

    def header_dtype(self, name: str) -> np.dtype:
        return dtype_of(self.header_cons[name])

    def header_range(self, name: str) -> tuple[int, int]:
        info = np.iinfo(self.header_dtype(name))
        lo = 1 if name in self.needs_one else int(info.min)
        return lo, min(int(info.max), self.upper.get(name, int(info.max)))

    def neutral(self, name: str):
        """A free header field's plainest valid value: 0, 0.0 or NUL bytes."""
        dt = self.header_dtype(name)
        if dt.kind in "iu":
            lo, hi = self.header_range(name)
            return min(max(0, lo), hi)
        return 0.0 if dt.kind == "f" else b"\0" * dt.itemsize

    def record_dtype(self, block: Block, sizes: dict) -> np.dtype:
        """The block's records (their fixed part, for records owning items)."""
        return self.section.record_dtype(block, sizes)

    def shape(self, block: Block, sizes: dict, present: dict) -> tuple[int, ...]:
        """The block's shape from its counts; a left-out alternative has no records."""
        shape = tuple(int(sizes[c]) for c in block.counts)
        return shape if present.get(block.offset, block) is block else (0,) + shape[1:]


class Model:
    """A binary format's grammar and rules, indexed for drawing: one SectionModel per kind of
    section, by its path ("" the root, "surfaces", "lods/surfaces"); limits only of the
    profile's tiers."""

    def __init__(self, fmt, profile: str | None = None):
        spec = registry.get(fmt) if isinstance(fmt, str) else fmt
        grammar = spec.grammar
        if not isinstance(grammar, BinaryGrammar):
            raise TypeError(f"{spec.id} is not a binary format; no strategy derives from it")
        self.spec, self.grammar = spec, grammar
        self.profile = profile or spec.default_profile
        self.tiers = spec.profiles[self.profile]
        self.sections = {path: SectionModel(s, path) for path, s in _section_kinds(grammar)}
        self.root = self.sections[""]
        self.root.runlists.update({rl.block: rl for rl in grammar.runlists})
        for rule in spec.limits:
            if set(rule.tiers) & self.tiers:
                self.section(rule.within).add(rule)
        for rule in spec.rules:
            self.section(rule.within).add(rule)
        for sm in self.sections.values():
            sm.finish()

    def section(self, within: str) -> SectionModel:
        try:
            return self.sections[within]
        except KeyError:
            raise TypeError(f"{self.spec.id} has no section {within!r} "
                            f"(it has {', '.join(map(repr, self.sections))})") from None


def _section_kinds(section: Section, path: str = "") -> Iterator[tuple[str, Section]]:
    yield path, section
    for chain in section.chains():
        yield from _section_kinds(chain.section, f"{path}/{chain.name}" if path else chain.name)


def _model(fmt, profile) -> Model:
    return fmt if isinstance(fmt, Model) else Model(fmt, profile)


def _lookup(name: str | int, values: dict, root: dict) -> int:
    """A rule's operand in one section: a number, a field of the section, or (a leading "/")
    a field of the file's header."""
    if isinstance(name, int):
        return name
    return int(root[name[1:]] if name.startswith("/") else values[name])


def elements_of(data: dict, within: str) -> list[tuple[str, dict]]:
    """(pointer, data) of every section `within` names in document data: [("", data)] for "",
    [("/surfaces/0", ...), ("/surfaces/1", ...)] for "surfaces"."""
    current = [("", data)]
    for name in within.split("/") if within else ():
        current = [(f"{ptr}/{name}/{i}", element)
                   for ptr, d in current for i, element in enumerate(d[name])]
    return current


def _element_at(data: dict, at: str) -> dict:
    parts = at.strip("/").split("/") if at else []
    for name, index in zip(parts[::2], parts[1::2]):
        data = data[name][int(index)]
    return data


def _kind(at: str) -> str:
    """The section kind of a pointer: "/surfaces/0" -> "surfaces"."""
    parts = at.strip("/").split("/") if at else []
    return "/".join(parts[::2])


# ---------------------------------------------------------------------------------------------
# element strategies

def _sometimes(usual: st.SearchStrategy, rare: st.SearchStrategy) -> st.SearchStrategy:
    """`rare` about one draw in four (one_of picks its branches evenly)."""
    return st.one_of(usual, usual, usual, rare)


def c_strings(width: int, *, terminated: bool = True, edge: bool = True) -> st.SearchStrategy[bytes]:
    """Fixed-width C strings: text, a NUL, then anything (writers leave old buffer contents
    after the NUL). Edge mode also draws the longest name that still fits its NUL."""
    if not terminated:
        return st.binary(max_size=width)
    no_nul = st.binary(max_size=width - 1).map(lambda b: b.replace(b"\0", b"_"))
    strings = st.tuples(no_nul, st.binary(max_size=width)).map(
        lambda p: (p[0] + b"\0" + p[1])[:width])
    if edge:
        longest = st.binary(min_size=width - 1, max_size=width - 1).map(
            lambda b: b.replace(b"\0", b"_") + b"\0")
        strings = _sometimes(strings, longest)
    return strings


def _elements(rules: FieldRules, path: str, dtype: np.dtype, resolve: Resolve, edge: bool):
    if dtype.kind in "iu":
        info = np.iinfo(dtype)
        lo, hi = int(info.min), int(info.max)
        if path in rules.bounds:
            # (a bound of 0 comes with no records, so the empty range is never drawn from)
            top = max(0, min(hi, resolve(rules.bounds[path]) - 1))
            return st.integers(max(lo, 0), top)
        if edge:    # nothing bounds the field, so its type's extremes are valid values
            return _sometimes(st.integers(lo, hi), st.sampled_from(sorted({lo, hi, max(lo, -1)})))
        return st.integers(lo, hi)
    if dtype.kind == "f":
        finite = path in rules.finite
        return st.floats(width=8 * dtype.itemsize, allow_nan=not finite, allow_infinity=not finite)
    if dtype.kind == "S":
        return c_strings(dtype.itemsize, terminated=path in rules.terminated, edge=edge)
    raise TypeError(f"no strategy for a {dtype} record field")


def _leaf_arrays(rules: FieldRules, leaf: Leaf, shape: tuple[int, ...], resolve: Resolve,
                 edge: bool):
    shape = shape + leaf.shape
    elements = _elements(rules, leaf.path, leaf.dtype, resolve, edge)
    if leaf.dtype.kind == "S":
        # hnp.arrays rejects b"ab\0" for S dtypes (numpy reads it back as b"ab"); a list keeps
        # the bytes exactly, which is all the file sees.
        size = math.prod(shape)
        return st.lists(elements, min_size=size, max_size=size).map(
            lambda xs: np.array(xs, leaf.dtype).reshape(shape))
    return hnp.arrays(leaf.dtype, shape, elements=elements)


def records(rules: FieldRules, dtype: np.dtype, shape: int | tuple[int, ...], resolve: Resolve,
            edge: bool):
    """Records of `dtype` in `shape` (a count, or one per count of a block: frames x
    vertices), each scalar field drawn as one column under `rules`; `resolve` gives the value
    of an IndexRange bound."""
    shape = (shape,) if isinstance(shape, int) else tuple(shape)
    fields = leaves(dtype)

    def assemble(columns):
        out = np.zeros(shape, dtype)
        for leaf, col in zip(fields, columns):
            column(out, leaf.path)[...] = col
        return out

    return st.tuples(*(_leaf_arrays(rules, f, shape, resolve, edge) for f in fields)).map(assemble)


@st.composite
def _run_list(draw, sm: SectionModel, block: Block, resolve: Resolve, cap: int, edge: bool):
    """Words of a well-formed run list: runs of 1..cap items, a 0 at the end (no runs when a
    bound of 0 leaves the items no valid index)."""
    rl = sm.runlists[block.name]
    rules = sm.items.get(block.name, FieldRules())
    item = dtype_of(rl.item)
    per = item.itemsize // 4
    runs = draw(st.lists(st.tuples(st.booleans(), st.integers(1, cap)), max_size=cap))
    if any(resolve(b) <= 0 for b in rules.bounds.values()):
        runs = []
    max_words = sm.upper.get(block.count)
    while max_words is not None and runs and 1 + sum(1 + k * per for _, k in runs) > max_words:
        runs.pop()
    items = draw(records(rules, item, sum(k for _, k in runs), resolve, edge))
    words, pos = [], 0
    for positive, k in runs:
        words.append(np.array([k if positive else -k], "<i4"))
        words.append(np.frombuffer(items[pos:pos + k].tobytes(), "<i4"))
        pos += k
    words.append(np.zeros(1, "<i4"))
    return np.concatenate(words).astype(dtype_of(block.record))


@st.composite
def _variable_records(draw, sm: SectionModel, block: Block, n: int, sizes: dict,
                      resolve: Resolve, cap: int, edge: bool):
    """Records owning a varying number of items (md4's vertices and their weights): the fixed
    parts, each with its count of items (at least one where a WeightSum rule weighs them),
    and the items of all of them, in order; weighed items get weights that sum to 1."""
    var = block.variable
    rule = sm.weights.get(block.name)
    fixed = draw(records(sm.rules_of(block.name), sm.record_dtype(block, sizes), n, resolve, edge))
    counts = np.array(draw(st.lists(st.integers(1 if rule else 0, cap), min_size=n, max_size=n)),
                      np.int64)
    fixed[var.count] = counts
    total = int(counts.sum())
    items = draw(records(sm.rules_of(var.items), dtype_of(var.item), total, resolve, edge))
    if rule:
        raw = np.array(draw(st.lists(st.floats(0, 1, width=32), min_size=total, max_size=total)),
                       np.float64)
        owner = np.repeat(np.arange(n), counts)
        firsts = np.cumsum(counts) - counts
        raw[firsts[np.bincount(owner, raw, minlength=n) == 0]] = 1.0
        column(items, rule.field)[...] = raw / np.bincount(owner, raw, minlength=n)[owner]
    return fixed, items


def _with_minimal_items(sm: SectionModel, block: Block, fixed: np.ndarray, items: np.ndarray,
                        kept: int) -> tuple[np.ndarray, np.ndarray]:
    """`fixed` records of which the first `kept` own `items`; the others get the fewest items
    that are valid: one of weight 1 where a WeightSum rule weighs them, none otherwise."""
    var, rule = block.variable, sm.weights.get(block.name)
    fixed = fixed.copy()
    fixed[var.count][kept:] = 1 if rule else 0
    new = np.zeros(len(fixed) - kept if rule else 0, dtype_of(var.item))
    if rule:
        column(new, rule.field)[...] = 1
    return fixed, np.concatenate([items, new])


# ---------------------------------------------------------------------------------------------
# documents

def documents(fmt, *, max_records: int = 6, edge: bool = True,
              profile: str | None = None) -> st.SearchStrategy[Document]:
    """Valid documents of a binary format (an id or a FormatSpec), with every derived field
    set as build writes it. Every size stays within `max_records`: each count of a block, each
    record dimension a header field gives (md2's num_xyz), each chain's length (md3's
    surfaces). `edge` also draws type extremes, names one byte short of their width, and counts
    exactly at cheap limits. `profile` selects the limit tiers (default: the format's default
    profile). A text format's documents come from fuzz/text_strategies.py."""
    from modelgram.fuzz import nested_strategies, text_strategies
    if not isinstance(fmt, Model) and text_strategies.is_text(fmt):
        return text_strategies.documents(fmt, max_records=max_records)
    if not isinstance(fmt, Model) and nested_strategies.is_nested(fmt):
        return nested_strategies.documents(fmt, max_records=max_records)
    model = _model(fmt, profile)
    return _section(model, model.root, None, max_records, edge).map(
        lambda content: _document(model, content))


@st.composite
def _section(draw, model: Model, sm: SectionModel, root: dict | None, cap: int, edge: bool):
    """The content of one section (`root`: the values of the file's header, None when this is
    it): its constant and free header fields, blocks and chain elements. Sizes are only
    drawn; the arrays and lists carry them, and canonical_layout derives them back."""
    values = dict(sm.consts)
    root = values if root is None else root

    def resolve(name):
        return _lookup(name, values, root)

    for name in sm.order:
        if name in sm.ties:
            values[name] = resolve(sm.ties[name])
        elif name in sm.sizes:
            values[name] = draw(_size(sm, name, resolve, cap, edge))
        else:
            values[name] = draw(_header_value(sm, name, edge))
    present = {ofs: draw(st.sampled_from(blocks)) for ofs, blocks in sm.alternatives.items()}
    content = {name: values[name] for name in (*sm.consts, *sm.free)}
    for item in sm.section.blocks:
        if isinstance(item, Chain):
            child = model.sections[sm.child(item)]
            content[item.name] = [draw(_section(model, child, root, cap, edge))
                                  for _ in range(values[item.count])]
        elif item.name in sm.runlists:
            content[item.name] = draw(_run_list(sm, item, resolve, cap, edge))
        elif item.variable:
            content[item.name], content[item.variable.items] = draw(_variable_records(
                sm, item, values[item.count], values, resolve, cap, edge))
        else:
            content[item.name] = draw(records(sm.rules_of(item.name),
                                              sm.record_dtype(item, values),
                                              sm.shape(item, values, present), resolve, edge))
    return content


def _size(sm: SectionModel, name: str, resolve: Resolve, cap: int, edge: bool):
    lo = sm.lowest(name)
    top = sm.upper.get(name)
    hi = cap if top is None else min(cap, top)
    if any(resolve(b) <= 0 for b in sm.bounds_on.get(name, ())):
        return st.just(lo)      # records indexing below a bound of 0 cannot be valid: none
    choice = st.integers(lo, max(lo, hi))
    if edge and top is not None and lo <= top <= EDGE_LIMIT_RECORDS and name not in sm.chains:
        choice = _sometimes(choice, st.just(top))
    return choice


def _header_value(sm: SectionModel, name: str, edge: bool):
    dt = sm.header_dtype(name)
    if dt.kind in "iu":
        lo, hi = sm.header_range(name)
        if edge:
            return _sometimes(st.integers(lo, hi), st.sampled_from(sorted({lo, hi})))
        return st.integers(lo, hi)
    if dt.kind == "f":
        # Document equality compares scalars with ==, and NaN never equals itself.
        return st.floats(width=8 * dt.itemsize, allow_nan=False)
    if dt.kind == "S":
        width = dt.itemsize
        return c_strings(width, terminated=name in sm.rules_of(None).terminated,
                         edge=edge).map(lambda b: b.ljust(width, b"\0"))
    raise TypeError(f"no strategy for header field {name} ({dt})")


# ---------------------------------------------------------------------------------------------
# the canonical layout (the oracle: written from the grammar, not taken from the engine)

def canonical_layout(section: Section, data: dict, base: int = 0) -> dict:
    """`data` (one section's header fields, blocks and chain elements; for a grammar, the
    file's) with every derived field set as the canonical layout puts it: the header, then
    every block and chain in grammar order (the order q3data and qdata write, FORMATS.md 1.2
    and 2.4), chain elements back to back, each laid out the same way with offsets relative
    to its start. `base` is where the section starts in the file (for a `back` field).

    Counts are the blocks' shapes and chains' lengths, record dimensions and sizes their
    dtypes'. Of two blocks sharing an offset field, an empty one beside a non-empty
    alternative is absent from the file: it sets no field and takes no bytes; a present
    negative-offset block stores minus its offset."""
    derived = section.derived_fields()
    out = {k: v for k, v in data.items() if k not in derived}
    for (bname, path), dim in dims_of(section).items():
        shape = field_offset(data[bname].dtype, path)[1].shape
        out[dim] = int(shape[0]) if shape else 0
    pos = section.header_size
    for item in section.blocks:
        if isinstance(item, Chain):
            out[item.count], out[item.offset] = len(data[item.name]), pos
            elements = []
            for element in data[item.name]:
                elements.append(canonical_layout(item.section, element, base + pos))
                pos += elements[-1][item.section.end]
            out[item.name] = elements
            continue
        arr = data[item.name]
        if _absent(section, item, data):
            continue
        for count, n in zip(item.counts, arr.shape):
            out[count] = int(n)
        if item.record_size:
            out[item.record_size] = arr.dtype.itemsize
        if not item.negative_offset:
            out[item.offset] = pos
        elif arr.size:
            out[item.offset] = -pos
        else:
            out.setdefault(item.offset, 0)      # its plain alternative, if any, says where
        pos += arr.nbytes + (data[item.variable.items].nbytes if item.variable else 0)
    if section.end:
        out[section.end] = pos
    if section.back:
        out[section.back] = -base
    return out


def _absent(section: Section, block: Block, data: dict) -> bool:
    """An empty block whose offset field a non-empty alternative uses."""
    return data[block.name].size == 0 and any(
        other is not block and other.offset == block.offset and data[other.name].size
        for other in section.plain_blocks())


def _document(model: Model, content: dict) -> Document:
    return Document(model.spec.id, canonical_layout(model.grammar, content))


def minimal_document(fmt, *, profile: str | None = None, within: str = "", **values) -> Document:
    """The smallest valid document, with sizes or free header fields set by name: fields of
    the sections `within` names (every one of them; each chain on the way there gets one
    element), or, with a leading "/", of the file's header:

        minimal_document("md2", num_tris=4097)
        minimal_document("md3", within="surfaces", num_verts=1000, **{"/num_surfaces": 2})

    Every record is zero, which every rule accepts: index 0 is below any bound of at least 1
    (a bound of records that exist is at least 1), 0.0 is finite, b"" is terminated; records
    whose items a WeightSum rule weighs own one item of weight 1."""
    model = _model(fmt, profile)
    target = model.section(within)
    at_root = {k.lstrip("/"): v for k, v in values.items() if k.startswith("/") or not within}
    at_target = {k: v for k, v in values.items() if not k.startswith("/")} if within else {}
    for sm, given in ((model.root, at_root), (target, at_target)):
        unknown = set(given) - set(sm.sizes) - set(sm.free)
        if unknown:
            where = f" in {sm.path}" if sm.path else ""
            raise TypeError(f"{model.spec.id}: cannot set {', '.join(sorted(unknown))}{where} "
                            f"(settable: {', '.join(sm.sizes + sm.free)})")
    # Records in a chain element may index into the file header's counts (md4's weights,
    # below /num_bones): raise those to 1 too, and lay the document out again.
    while True:
        data = canonical_layout(model.grammar,
                                _minimal(model, model.root, None, at_root, within, at_target))
        short = {name: 1 for name in _bounds_at_zero(model, data)
                 if name not in at_root and name in model.root.order}
        if not short:
            return Document(model.spec.id, data)
        at_root = {**at_root, **short}


def _minimal(model: Model, sm: SectionModel, root: dict | None, given: dict, within: str,
             target_given: dict) -> dict:
    values = dict(sm.consts)
    root = values if root is None else root

    def resolve(name):
        return _lookup(name, values, root)

    toward = {c.count for c in sm.section.chains()
              if within == sm.child(c) or within.startswith(sm.child(c) + "/")}
    for name in sm.order:
        if name in given:
            values[name] = given[name]
        elif name in sm.ties:
            values[name] = resolve(sm.ties[name])
        elif name in sm.sizes:
            values[name] = max(sm.lowest(name), 1 if name in toward else 0)
        else:
            values[name] = sm.neutral(name)
    # Zero records index 0: a bound of records that exist must be at least 1.
    fixed = set(given) | set(sm.ties)
    raised = True
    while raised:
        raised = False
        for block, rules in sm.fields.items():
            if block is None or not all(values[c] for c in sm.block_of(block).counts):
                continue
            for bound in rules.bounds.values():
                if isinstance(bound, str) and bound in values and bound not in fixed \
                        and values[bound] <= 0:
                    values[bound], raised = 1, True
    present = {ofs: next((b for b in blocks if not b.negative_offset), blocks[0])
               for ofs, blocks in sm.alternatives.items()}
    content = {name: values[name] for name in (*sm.consts, *sm.free)}
    for item in sm.section.blocks:
        if isinstance(item, Chain):
            child = model.sections[sm.child(item)]
            child_given = target_given if child.path == within else {}
            content[item.name] = [_minimal(model, child, root, child_given, within, target_given)
                                  for _ in range(values[item.count])]
        elif item.name in sm.runlists:
            content[item.name] = np.zeros(1, dtype_of(item.record))   # the terminating 0
        elif item.variable:
            content[item.name], content[item.variable.items] = _with_minimal_items(
                sm, item, np.zeros(values[item.count], sm.record_dtype(item, values)),
                np.zeros(0, dtype_of(item.variable.item)), 0)
        else:
            content[item.name] = np.zeros(sm.shape(item, values, present),
                                          sm.record_dtype(item, values))
    return content


# ---------------------------------------------------------------------------------------------
# changing one field

def with_value(fmt, doc: Document, name: str, value: int, *, at: str = "") -> Document | None:
    """`doc` with size or free header field `name` of the section at `at` ("" the file's
    header, "/surfaces/0" a chain element) set to `value`. Blocks grow with zero records
    (valid, see minimal_document) or lose their last ones on the count's axis; chains grow
    with minimal elements or lose their last ones; fields an Equals rule ties to the changed
    one follow it (each md3 surface's num_frames the model's). None when the field cannot be
    set that way: a derived offset or size, a run list's length, a value outside the field's
    type, or zero records that would index below a bound of 0."""
    model = _model(fmt or doc.format, None)
    data = _tree_copy(doc.data)
    if not _set(model, model.section(_kind(at)), _element_at(data, at), name, value, data):
        return None
    data = canonical_layout(model.grammar, data)
    for sm in model.sections.values():
        for tied, other in sm.ties.items():
            for ptr, element in elements_of(data, sm.path):
                want = _lookup(other, element, data)
                if (ptr, tied) != (at, name) and element[tied] != want:
                    if not _set(model, sm, element, tied, want, data):
                        return None
    data = canonical_layout(model.grammar, data)
    if _indexes_below_zero(model, data):
        return None
    return Document(model.spec.id, data)


def _set(model: Model, sm: SectionModel, element: dict, name: str, value: int, root: dict) -> bool:
    con = sm.header_cons.get(name)
    if con is None or name in sm.consts or dtype_of(con).kind not in "iu":
        return False
    info = np.iinfo(dtype_of(con))
    if not info.min <= value <= info.max:
        return False
    if name in sm.free:
        element[name] = value
        return True
    if value < 0 or name not in sm.sizes:
        return False
    if name in sm.chains:
        chain = sm.chains[name]
        child = model.sections[sm.child(chain)]
        elements = element[chain.name][:value]
        element[chain.name] = elements + [_minimal(model, child, root, {}, "", {})
                                          for _ in range(value - len(elements))]
        return True
    sizes = {**element, name: value}
    for b in sm.section.plain_blocks():
        arr = element[b.name]
        dtype = sm.record_dtype(b, sizes) if b.name not in sm.runlists else arr.dtype
        if name not in b.counts and dtype == arr.dtype:
            continue
        if b.name in sm.runlists:
            return False            # a run list's length is its words'
        shape = tuple(value if c == name else n for c, n in zip(b.counts, arr.shape))
        if _absent(sm.section, b, element):
            shape = (0,) + shape[1:]
        if b.variable:          # kept records keep their items, new ones get minimal ones
            kept = min(len(arr), shape[0])
            items = element[b.variable.items][:int(arr[b.variable.count][:kept].sum())]
            element[b.name], element[b.variable.items] = _with_minimal_items(
                sm, b, _resized(arr, shape, dtype), items, kept)
        else:
            element[b.name] = _resized(arr, shape, dtype)
    return True


def _resized(arr: np.ndarray, shape: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    """`arr` as records of `dtype` in `shape`, keeping what fits and zero-filling the rest."""
    out = np.zeros(shape, dtype)
    for leaf in leaves(dtype):
        src, dst = column(arr, leaf.path), column(out, leaf.path)
        common = tuple(slice(0, min(a, b)) for a, b in zip(src.shape, dst.shape))
        dst[common] = src[common]
    return out


def _tree_copy(data):
    """Document data with its dicts and lists copied (arrays are replaced, never changed)."""
    if isinstance(data, dict):
        return {k: _tree_copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_tree_copy(v) for v in data]
    return data


def _bounds_at_zero(model: Model, data: dict) -> set[str]:
    """File header fields ("/name" bounds) of 0 that records in some section index below."""
    return {b[1:] for b in _indexing_below_zero(model, data)
            if isinstance(b, str) and b.startswith("/")}


def _indexes_below_zero(model: Model, data: dict) -> bool:
    """Whether records exist that index below a bound of 0 (so no value of theirs is valid)."""
    return bool(_indexing_below_zero(model, data))


def _indexing_below_zero(model: Model, data: dict) -> list:
    out = []
    for sm in model.sections.values():
        for _, element in elements_of(data, sm.path):
            for block, rules in sm.fields.items():
                if block is not None and element[block].size:
                    out += [b for b in rules.bounds.values() if _lookup(b, element, data) <= 0]
            for block, rules in sm.items.items():
                if len(element[block]) > 1:       # more than the terminating 0
                    out += [b for b in rules.bounds.values() if _lookup(b, element, data) <= 0]
    return out


# ---------------------------------------------------------------------------------------------
# breaking one rule

def invalid_variants(doc: Document, fmt=None, *, profile: str | None = None
                     ) -> Iterator[tuple[str, Document]]:
    """(code, variant) for each rule that `doc` can break alone: the variant is `doc` changed
    in one place (the first section the rule applies in where it can be) so that validating
    it under `profile` gives exactly one finding, of that code. `doc` must be valid and
    complete (from `documents`, `minimal_document`, or a parse). Rules that cannot break alone
    are skipped: emptying a block that another block indexes breaks its indices too; an index
    rule over empty blocks has nothing to break; a per-surface rule needs a surface."""
    from modelgram.fuzz import nested_strategies
    if not isinstance(fmt, Model) and nested_strategies.is_nested(fmt or doc.format):
        yield from nested_strategies.invalid_variants(doc, fmt or doc.format)
        return
    model = _model(fmt or doc.format, profile)
    for sm in model.sections.values():
        for rule in sm.limits:
            over = rule.limit if rule.inclusive else rule.limit + 1
            if sm.upper[rule.field] == over - 1:          # no stricter limit on the same field
                yield from _first(rule.code, (with_value(model, doc, rule.field, over, at=ptr)
                                              for ptr, _ in elements_of(doc.data, sm.path)))
    for rule in model.spec.rules:
        sm = model.section(rule.within)
        scopes = elements_of(doc.data, rule.within)
        if isinstance(rule, Positive):
            candidates = (with_value(model, doc, rule.field, 0, at=ptr) for ptr, _ in scopes)
        elif isinstance(rule, Equals):
            candidates = (with_value(model, doc, rule.field, v, at=ptr) for ptr, element in scopes
                          for v in _unequal(sm, rule, element, doc.data))
        elif isinstance(rule, IndexRange):
            candidates = (_with_first(model, doc, ptr, rule.block, rule.field,
                                      lambda col, b=_lookup(rule.bound, element, doc.data):
                                      b if b <= np.iinfo(col.dtype).max else None)
                          for ptr, element in scopes)
        elif isinstance(rule, Finite):
            candidates = (_with_first(model, doc, ptr, rule.block, rule.field, lambda col: np.nan)
                          for ptr, _ in scopes)
        elif isinstance(rule, Terminated) and rule.block is None:
            candidates = (_replaced(model, doc, ptr, {rule.field: b"x" * len(element[rule.field])})
                          for ptr, element in scopes)
        elif isinstance(rule, Terminated):
            candidates = (_with_first(model, doc, ptr, rule.block, rule.field,
                                      lambda col: b"x" * col.dtype.itemsize)
                          for ptr, _ in scopes)
        elif isinstance(rule, RunListWalk):
            for ptr, element in scopes[:1]:
                yield from _broken_runs(model, doc, ptr, element, rule)
            continue
        elif isinstance(rule, WeightSum):
            yield from _first(rule.code + "_NEGATIVE", (_reweighed(model, doc, ptr, rule, True)
                                                        for ptr, _ in scopes))
            candidates = (_reweighed(model, doc, ptr, rule, False) for ptr, _ in scopes)
        else:
            continue
        yield from _first(rule.code, candidates)


def _first(code: str, candidates: Iterable[Document | None]) -> Iterator[tuple[str, Document]]:
    variant = next((v for v in candidates if v is not None), None)
    if variant is not None:
        yield code, variant


def _unequal(sm: SectionModel, rule: Equals, element: dict, root: dict) -> list[int]:
    """Values just off the one an Equals rule wants, within the field's limits."""
    want = _lookup(rule.other, element, root)
    top = sm.upper.get(rule.field)
    return [v for v in (want + 1, want - 1) if top is None or v <= top]


def _replaced(model: Model, doc: Document, at: str, changes: dict) -> Document:
    data = _tree_copy(doc.data)
    _element_at(data, at).update(changes)
    return _document(model, data)


def _with_first(model, doc, at, block, path, value: Callable) -> Document | None:
    """`doc` with the first element of record field `block[path]` in section `at` set to
    value(column); None when there is none, or value gives None."""
    arr = _element_at(doc.data, at)[block].copy()
    col = column(arr, path)
    if not col.size:
        return None
    new = value(col)
    if new is None:
        return None
    col.flat[0] = new
    return _replaced(model, doc, at, {block: arr})


def _reweighed(model: Model, doc: Document, at: str, rule: WeightSum, negative: bool
               ) -> Document | None:
    """The first record's weights summing to about 2; or (`negative`) the first record with
    two weights given one below 0 and the other more, so that they still sum to 1."""
    element = _element_at(doc.data, at)
    counts = element[rule.block][rule.count].astype(np.int64)
    candidates = np.flatnonzero(counts >= (2 if negative else 1))
    if not candidates.size:
        return None
    first = int(counts[:candidates[0]].sum())
    items = element[rule.items].copy()
    weights = column(items, rule.field)
    if negative:
        weights[first + 1] += weights[first] + 0.5
        weights[first] = -0.5
    else:
        weights[first] += 1
    return _replaced(model, doc, at, {rule.items: items})


def _broken_runs(model: Model, doc: Document, at: str, element: dict, rule: RunListWalk
                 ) -> Iterator[tuple[str, Document]]:
    block = rule.runlist.block
    words = element[block]
    # Without its terminating 0 the walk runs off the end: one walk finding.
    yield rule.code_walk, _replaced(model, doc, at, {block: words[:-1].copy()})
    if len(words) > 1:
        item = dtype_of(rule.runlist.item)
        first_index = 1 + item.fields[rule.index][1] // 4      # the first run's first item
        broken = words.copy()
        broken[first_index] = _lookup(rule.bound, element, doc.data)
        yield rule.code_index, _replaced(model, doc, at, {block: broken})


# ---------------------------------------------------------------------------------------------
# scenes

NAME_CHARS = string.ascii_letters + string.digits + "_"


def names(max_size: int = 15) -> st.SearchStrategy[str]:
    """Identifiers short enough for the narrowest name field with its NUL (md2 frames: 16)."""
    return st.text(NAME_CHARS, min_size=1, max_size=max_size)


def _unit_vectors(n: int):
    def normalise(v):
        length = np.linalg.norm(v, axis=1, keepdims=True)
        v = np.where(length > 1e-3, v / np.maximum(length, 1e-3), np.float32([0, 0, 1]))
        return v.astype(np.float32)
    return hnp.arrays(np.float32, (n, 3), elements=st.floats(-1, 1, width=32)).map(normalise)


@st.composite
def meshes(draw, *, max_vertices: int = 12, max_faces: int = 12, max_targets: int = 3,
           uvs: bool = True, normals: bool = True, extent: float = 1e4):
    """A triangle mesh with finite positions within +-extent, faces indexing its vertices,
    optional UVs in [0, 1] and unit normals, and up to `max_targets` morph targets."""
    from modelgram.runtime.scene import Mesh, MorphTarget

    n = draw(st.integers(3, max_vertices))
    positions = hnp.arrays(np.float32, (n, 3), elements=st.floats(-extent, extent, width=32))
    faces = draw(hnp.arrays(np.int32, (draw(st.integers(1, max_faces)), 3),
                            elements=st.integers(0, n - 1)))
    targets = [MorphTarget(draw(names()), draw(positions),
                           draw(_unit_vectors(n)) if normals else None)
               for _ in range(draw(st.integers(0, max_targets)))]
    texcoords = [draw(hnp.arrays(np.float32, (n, 2), elements=st.floats(0, 1, width=32)))] if uvs else []
    return Mesh(draw(names()), draw(positions), faces,
                normals=draw(_unit_vectors(n)) if normals else None,
                texcoords=texcoords, morph_targets=targets)


@st.composite
def scenes(draw, *, max_meshes: int = 1, textures: bool = True, **mesh_options):
    """Scenes of 1..max_meshes triangle meshes (see `meshes`), one node each, a material with a
    diffuse texture path per mesh when `textures`, and a morph animation through each mesh's
    targets in order."""
    from modelgram.runtime.scene import (
        Animation, Material, MorphChannel, Node, Scene, Texture,
    )

    scene = Scene()
    for i in range(draw(st.integers(1, max_meshes))):
        mesh = draw(meshes(**mesh_options))
        if textures:
            path = draw(st.text(NAME_CHARS + "/.", min_size=1, max_size=48))
            scene.materials.append(Material(mesh.name, textures=[Texture(path)]))
            mesh.material = len(scene.materials) - 1
        scene.meshes.append(mesh)
        scene.nodes.append(Node(mesh.name, meshes=[i]))
        k = len(mesh.morph_targets)
        if k:
            rate = draw(st.sampled_from([10.0, 24.0, 30.0]))
            scene.animations.append(Animation(
                mesh.name, duration=k / rate, frame_rate=rate,
                channels=[MorphChannel(i, np.arange(k) / rate, targets=np.arange(k))]))
    return scene
