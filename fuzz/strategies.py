"""Hypothesis strategies derived from a format's grammar and its declarative rules.

`documents("md2")` draws documents that every rule of the format accepts, for any registered
binary format; nothing here names an md2 field. The header's construct types give the value
ranges, each block's record gives its numpy dtype (`dtype_of`), and the rules narrow them:

    Positive(count)                 count >= 1
    Limit(field, limit)             field <= limit (< limit if inclusive), for the profile's tiers
    IndexRange(block, f, bound)     block[f] in 0 .. bound-1
    Finite(block, f)                finite floats
    Terminated(block, f)            a NUL within the width
    RunListWalk(runlist, i, bound)  a well-formed run list whose item field i is < bound
    Const / Expect                  their one value

Derived fields (counts, offsets, record sizes, the end offset) are never drawn. They are
computed here for the canonical layout (the header, then the blocks in grammar order), without
the engine, so `parse(build(d)) == d` checks the engine against that layout, not against
itself.

`minimal_document` builds the smallest valid document with chosen counts (so the limit tests
reach 4096 triangles without drawing them), `invalid_variants` breaks a valid document once
per rule so that exactly that rule's code fires, and `scenes` draws triangle-mesh Scenes for
scene-level fuzzing.
"""

from __future__ import annotations

import math
import string
from dataclasses import dataclass, field
from typing import Iterator

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from modelgram.runtime import registry
from modelgram.runtime.binary import BinaryGrammar, dims_of, dtype_of, field_offset
from modelgram.runtime.document import Document
from modelgram.runtime.rules import Finite, IndexRange, Positive, RunListWalk, Terminated

# A limit of at most this many records is cheap enough for edge mode to draw exactly
# (md2's 32 skins); bigger ones (4096 triangles) are left to deterministic tests.
EDGE_LIMIT_RECORDS = 64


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
    base, shape = dtype.subdtype if dtype.subdtype else (dtype, ())
    shape = outer + tuple(shape)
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


class Model:
    """A binary format's grammar and rules, indexed for drawing: which header fields are
    free, fixed or derived, the count range of every block and header-sized dimension, and
    what the rules ask of each record field."""

    def __init__(self, fmt, profile: str | None = None):
        spec = registry.get(fmt) if isinstance(fmt, str) else fmt
        grammar = spec.grammar
        if not isinstance(grammar, BinaryGrammar):
            raise TypeError(f"{spec.id} is not a binary format; no strategy derives from it")
        self.spec, self.grammar = spec, grammar
        self.profile = profile or spec.default_profile
        self.tiers = spec.profiles[self.profile]
        self.consts = grammar.const_fields()
        self.derived = grammar.derived_fields()
        self.header_cons = {sc.name: sc for sc in grammar.header.subcons}
        self.free_header = [n for n in self.header_cons
                            if n not in self.derived and n not in self.consts]
        self.runlists = {rl.block: rl for rl in grammar.runlists}
        self.record_counts = [b.count for b in grammar.blocks if b.name not in self.runlists]
        self.dims = sorted(set(dims_of(grammar).values()))

        self.active_limits = [r for r in spec.limits if set(r.tiers) & self.tiers]
        self.upper: dict[str, int] = {}
        for r in self.active_limits:
            top = r.limit - 1 if r.inclusive else r.limit
            self.upper[r.field] = min(top, self.upper.get(r.field, top))
        self.positive = {r.field for r in spec.rules if isinstance(r, Positive)}

        self.fields: dict[str | None, FieldRules] = {}
        self.items: dict[str, FieldRules] = {}       # run list items, by run list block
        for r in spec.rules:
            if isinstance(r, IndexRange):
                self._rules(r.block).bounds[r.field] = r.bound
            elif isinstance(r, Finite):
                self._rules(r.block).finite.add(r.field)
            elif isinstance(r, Terminated):
                self._rules(r.block).terminated.add(r.field)
            elif isinstance(r, RunListWalk):
                self.items.setdefault(r.runlist.block, FieldRules()).bounds[r.index] = r.bound
            elif not isinstance(r, Positive):
                # Drawing past a rule would make "valid" documents that are not.
                raise TypeError(f"no strategy knows how to satisfy {r!r}")
        # A bound of 0 leaves no valid index, so a field that bounds indices is kept >= 1.
        self.bound_fields = {b for rules in (*self.fields.values(), *self.items.values())
                             for b in rules.bounds.values() if isinstance(b, str)}

    def _rules(self, block) -> FieldRules:
        return self.fields.setdefault(block, FieldRules())

    def rules_of(self, block) -> FieldRules:
        return self.fields.get(block, FieldRules())

    @property
    def size_fields(self) -> list[str]:
        return self.record_counts + self.dims

    def lowest(self, name: str) -> int:
        return 1 if name in self.positive or name in self.bound_fields else 0

    def count_range(self, name: str, cap: int) -> tuple[int, int]:
        lo = self.lowest(name)
        return lo, max(lo, min(cap, self.upper.get(name, cap)))

    def header_dtype(self, name: str) -> np.dtype:
        return dtype_of(self.header_cons[name])

    def header_range(self, name: str) -> tuple[int, int]:
        info = np.iinfo(self.header_dtype(name))
        lo = max(int(info.min), 1 if name in self.positive else int(info.min))
        return lo, min(int(info.max), self.upper.get(name, int(info.max)))

    def record_dtype(self, block, sizes: dict) -> np.dtype:
        return dtype_of(block.record, sizes)


def _model(fmt, profile) -> Model:
    return fmt if isinstance(fmt, Model) else Model(fmt, profile)


def _resolve(bound, values: dict) -> int:
    return bound if isinstance(bound, int) else int(values[bound])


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


def _elements(rules: FieldRules, path: str, dtype: np.dtype, values: dict, edge: bool):
    if dtype.kind in "iu":
        info = np.iinfo(dtype)
        lo, hi = int(info.min), int(info.max)
        if path in rules.bounds:
            return st.integers(max(lo, 0), min(hi, _resolve(rules.bounds[path], values) - 1))
        if edge:    # nothing bounds the field, so its type's extremes are valid values
            return _sometimes(st.integers(lo, hi), st.sampled_from(sorted({lo, hi, max(lo, -1)})))
        return st.integers(lo, hi)
    if dtype.kind == "f":
        finite = path in rules.finite
        return st.floats(width=8 * dtype.itemsize, allow_nan=not finite, allow_infinity=not finite)
    if dtype.kind == "S":
        return c_strings(dtype.itemsize, terminated=path in rules.terminated, edge=edge)
    raise TypeError(f"no strategy for a {dtype} record field")


def _leaf_arrays(rules: FieldRules, leaf: Leaf, n: int, values: dict, edge: bool):
    shape = (n,) + leaf.shape
    elements = _elements(rules, leaf.path, leaf.dtype, values, edge)
    if leaf.dtype.kind == "S":
        # hnp.arrays rejects b"ab\0" for S dtypes (numpy reads it back as b"ab"); a list keeps
        # the bytes exactly, which is all the file sees.
        size = math.prod(shape)
        return st.lists(elements, min_size=size, max_size=size).map(
            lambda xs: np.array(xs, leaf.dtype).reshape(shape))
    return hnp.arrays(leaf.dtype, shape, elements=elements)


def records(rules: FieldRules, dtype: np.dtype, n: int, values: dict, edge: bool):
    """`n` records of `dtype`, each scalar field drawn as one column under `rules`."""
    fields = leaves(dtype)

    def assemble(columns):
        out = np.zeros(n, dtype)
        for leaf, col in zip(fields, columns):
            column(out, leaf.path)[...] = col
        return out

    return st.tuples(*(_leaf_arrays(rules, f, n, values, edge) for f in fields)).map(assemble)


@st.composite
def _run_list(draw, model: Model, block, values: dict, cap: int, edge: bool):
    """Words of a well-formed run list: runs of 1..cap items, a 0 at the end."""
    rl = model.runlists[block.name]
    item = dtype_of(rl.item)
    per = item.itemsize // 4
    runs = draw(st.lists(st.tuples(st.booleans(), st.integers(1, cap)), max_size=cap))
    max_words = model.upper.get(block.count)
    while max_words is not None and runs and 1 + sum(1 + k * per for _, k in runs) > max_words:
        runs.pop()
    items = draw(records(model.items.get(block.name, FieldRules()), item,
                         sum(k for _, k in runs), values, edge))
    words, pos = [], 0
    for positive, k in runs:
        words.append(np.array([k if positive else -k], "<i4"))
        words.append(np.frombuffer(items[pos:pos + k].tobytes(), "<i4"))
        pos += k
    words.append(np.zeros(1, "<i4"))
    return np.concatenate(words).astype(dtype_of(block.record))


# ---------------------------------------------------------------------------------------------
# documents

def canonical_layout(grammar: BinaryGrammar, blocks: dict[str, np.ndarray]) -> dict[str, int]:
    """The derived header fields of `blocks` written in the canonical layout: the header, then
    every block in grammar order (the order qdata writes md2, FORMATS.md 1.2)."""
    out: dict[str, int] = {}
    for (bname, path), dim in dims_of(grammar).items():
        shape = field_offset(blocks[bname].dtype, path)[1].shape
        out[dim] = int(shape[0]) if shape else 0
    pos = grammar.header_size
    for b in grammar.blocks:
        arr = blocks[b.name]
        out[b.count] = len(arr)
        out[b.offset] = pos
        if b.record_size:
            out[b.record_size] = arr.dtype.itemsize
        pos += arr.nbytes
    if grammar.end:
        out[grammar.end] = pos
    return out


def _document(model: Model, header: dict, blocks: dict) -> Document:
    values = {**model.consts, **header, **canonical_layout(model.grammar, blocks)}
    data = {name: values[name] for name in model.header_cons}
    data.update(blocks)
    return Document(model.spec.id, data)


def documents(fmt, *, max_records: int = 6, edge: bool = True,
              profile: str | None = None) -> st.SearchStrategy[Document]:
    """Valid documents of a binary format (an id or a FormatSpec), with every derived field
    set as build writes it. Every count stays within `max_records`, and so does every record
    dimension a header field gives (md2's num_xyz). `edge` also draws type extremes, names one
    byte short of their width, and counts exactly at cheap limits. `profile` selects the limit
    tiers (default: the format's default profile)."""
    model = _model(fmt, profile)
    return _documents(model, max_records, edge)


@st.composite
def _documents(draw, model: Model, cap: int, edge: bool):
    sizes = {}
    for name in model.size_fields:
        lo, hi = model.count_range(name, cap)
        choice = st.integers(lo, hi)
        top = model.upper.get(name)
        if edge and top is not None and lo <= top <= EDGE_LIMIT_RECORDS:
            choice = _sometimes(choice, st.just(top))
        sizes[name] = draw(choice)
    header = {name: draw(_header_value(model, name, edge)) for name in model.free_header}
    values = {**header, **sizes}
    blocks = {}
    for b in model.grammar.blocks:
        if b.name in model.runlists:
            blocks[b.name] = draw(_run_list(model, b, values, cap, edge))
        else:
            blocks[b.name] = draw(records(model.rules_of(b.name), model.record_dtype(b, sizes),
                                          sizes[b.count], values, edge))
    return _document(model, header, blocks)


def _header_value(model: Model, name: str, edge: bool):
    dt = model.header_dtype(name)
    if dt.kind in "iu":
        lo, hi = model.header_range(name)
        if edge:
            return _sometimes(st.integers(lo, hi), st.sampled_from(sorted({lo, hi})))
        return st.integers(lo, hi)
    if dt.kind == "f":
        # Document equality compares scalars with ==, and NaN never equals itself.
        return st.floats(width=8 * dt.itemsize, allow_nan=False)
    if dt.kind == "S":
        width = dt.itemsize
        return c_strings(width, terminated=name in model.rules_of(None).terminated,
                         edge=edge).map(lambda b: b.ljust(width, b"\0"))
    raise TypeError(f"no strategy for header field {name} ({dt})")


def _neutral_header(model: Model, name: str):
    dt = model.header_dtype(name)
    if dt.kind in "iu":
        lo, hi = model.header_range(name)
        return min(max(0, lo), hi)
    return 0.0 if dt.kind == "f" else b"\0" * dt.itemsize


def minimal_document(fmt, *, profile: str | None = None, **values) -> Document:
    """The smallest valid document, with the counts, array dimensions or header fields given
    by name (`num_tris=4097`) set to those values. Every record is zero, which every rule
    accepts: index 0 is below any bound of at least 1, 0.0 is finite, b"" is terminated."""
    model = _model(fmt, profile)
    unknown = set(values) - set(model.size_fields) - set(model.free_header)
    if unknown:
        raise TypeError(f"{model.spec.id}: cannot set {', '.join(sorted(unknown))} "
                        f"(settable: {', '.join(model.size_fields + model.free_header)})")
    sizes = {n: values.get(n, model.lowest(n)) for n in model.size_fields}
    header = {n: values.get(n, _neutral_header(model, n)) for n in model.free_header}
    blocks = {}
    for b in model.grammar.blocks:
        if b.name in model.runlists:
            blocks[b.name] = np.zeros(1, dtype_of(b.record))      # just the terminating 0
        else:
            blocks[b.name] = np.zeros(sizes[b.count], model.record_dtype(b, sizes))
    return _document(model, header, blocks)


# ---------------------------------------------------------------------------------------------
# breaking one rule

def invalid_variants(doc: Document, fmt=None, *, profile: str | None = None
                     ) -> Iterator[tuple[str, Document]]:
    """(code, variant) for each rule that `doc` can break alone: the variant is `doc` changed
    so that validating it under `profile` gives exactly one finding, of that code. `doc` must
    be valid and complete (from `documents`, `minimal_document`, or a parse). Rules that cannot
    break alone are skipped: emptying a block that another block indexes breaks its indices
    too; an index rule over an empty block has nothing to break."""
    model = _model(fmt or doc.format, profile)
    data = doc.data
    for rule in model.active_limits:
        over = (rule.limit if rule.inclusive else rule.limit + 1)
        if model.upper[rule.field] == over - 1:          # no stricter limit on the same field
            variant = with_value(model, doc, rule.field, over)
            if variant is not None:
                yield rule.code, variant
    for rule in model.spec.rules:
        if isinstance(rule, Positive):
            if not _indexes_into(model, data, rule.field):
                variant = with_value(model, doc, rule.field, 0)
                if variant is not None:
                    yield rule.code, variant
        elif isinstance(rule, IndexRange):
            bound = _resolve(rule.bound, data)
            variant = _with_first(model, doc, rule.block, rule.field,
                                  lambda col: bound <= np.iinfo(col.dtype).max, bound)
            if variant is not None:
                yield rule.code, variant
        elif isinstance(rule, Finite):
            variant = _with_first(model, doc, rule.block, rule.field, lambda col: True, np.nan)
            if variant is not None:
                yield rule.code, variant
        elif isinstance(rule, Terminated):
            if rule.block is None:
                width = len(data[rule.field])
                yield rule.code, _replaced(model, doc, {rule.field: b"x" * width})
            else:
                variant = _with_first(model, doc, rule.block, rule.field, lambda col: True,
                                      lambda col: b"x" * col.dtype.itemsize)
                if variant is not None:
                    yield rule.code, variant
        elif isinstance(rule, RunListWalk):
            yield from _broken_runs(model, doc, rule)


def _indexes_into(model: Model, data: dict, name: str) -> bool:
    """Whether some index in `data` is bounded by header field `name`."""
    for block, rules in model.fields.items():
        if name in rules.bounds.values() and block is not None and len(data[block]):
            return True
    walk_blocks = [b for b, rules in model.items.items() if name in rules.bounds.values()]
    return any(len(data[b]) > 1 for b in walk_blocks)     # more than the terminating 0


def with_value(fmt, doc: Document, name: str, value: int) -> Document | None:
    """`doc` with count, array dimension or header field `name` set to `value`: blocks grow
    with zero records (valid, see minimal_document) or lose their last ones; None when the
    field cannot be set (a run list's length, a value outside the field's type)."""
    model = _model(fmt, None)
    g = model.grammar
    blocks = {b.name: doc.data[b.name] for b in g.blocks}
    if name in model.record_counts:
        b = next(b for b in g.blocks if b.count == name)
        blocks[b.name] = _regrown(blocks[b.name], blocks[b.name].dtype, value)
    elif name in model.dims:
        sizes = {**canonical_layout(g, blocks), name: value}
        for b in g.blocks:
            dt = model.record_dtype(b, sizes)
            if dt != blocks[b.name].dtype:
                blocks[b.name] = _regrown(blocks[b.name], dt, len(blocks[b.name]))
    elif name in model.free_header:
        info = np.iinfo(model.header_dtype(name))
        if not info.min <= value <= info.max:
            return None
        return _replaced(model, doc, {name: value})
    else:
        return None
    return _replaced(model, doc, blocks)


def _regrown(arr: np.ndarray, dtype: np.dtype, n: int) -> np.ndarray:
    """`arr` as `n` records of `dtype`, keeping what fits and zero-filling the rest."""
    out = np.zeros(n, dtype)
    m = min(n, len(arr))
    for leaf in leaves(dtype):
        src, dst = column(arr, leaf.path), column(out, leaf.path)
        common = tuple(slice(0, min(a, b)) for a, b in zip(src.shape[1:], dst.shape[1:]))
        dst[(slice(0, m),) + common] = src[(slice(0, m),) + common]
    return out


def _replaced(model: Model, doc: Document, changes: dict) -> Document:
    data = {**doc.data, **changes}
    blocks = {b.name: data[b.name] for b in model.grammar.blocks}
    header = {n: data[n] for n in model.free_header}
    return _document(model, header, blocks)


def _with_first(model, doc, block, path, applicable, value) -> Document | None:
    arr = doc.data[block].copy()
    col = column(arr, path)
    if not col.size or not applicable(col):
        return None
    col.flat[0] = value(col) if callable(value) else value
    return _replaced(model, doc, {block: arr})


def _broken_runs(model: Model, doc: Document, rule: RunListWalk) -> Iterator[tuple[str, Document]]:
    block = rule.runlist.block
    words = doc.data[block]
    # Without its terminating 0 the walk runs off the end: one walk finding.
    yield rule.code_walk, _replaced(model, doc, {block: words[:-1].copy()})
    if len(words) > 1:
        item = dtype_of(rule.runlist.item)
        first_index = 1 + item.fields[rule.index][1] // 4      # the first run's first item
        broken = words.copy()
        broken[first_index] = _resolve(rule.bound, doc.data)
        yield rule.code_index, _replaced(model, doc, {block: broken})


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
