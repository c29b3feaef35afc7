"""The binary engine: one implementation of parse, build and structural checks for every
construct grammar in `schemas/`.

A binary grammar is a *section*: a fixed-size header (a construct `Struct`) followed by

* blocks: arrays of fixed-size records at an offset named by a header field, their shape in
  one or more count fields (md3's xyznormals are num_frames x num_verts);
* chains: sections of their own (md3 surfaces, md4 LODs), the first at an offset, each next
  one where the previous one's `end` field says; offsets inside them are relative to them.

Records are construct structs too, but blocks are read with `numpy.frombuffer` through a
structured dtype derived from the record, so a million vertices cost one call, and built
back with `tobytes`. Counts, offsets, record sizes and end offsets are *derived*: build
computes them from the arrays, so a user never types them.

Round trips are byte-exact also for files laid out unlike the canonical writer: parse records
the layout it found (offsets that differ from the canonical ones, derived fields that lie,
bytes no block covers) in `Document.meta`, and build reproduces it as long as every block and
chain still has the size it had. Edit one and the canonical layout is written.
"""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import construct as cs
import numpy as np

from modelgram.runtime.catalogue import Finding, code
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, ParseError


# ---------------------------------------------------------------------------------------------
# Grammar vocabulary (used by the schema modules)

@dataclass(frozen=True)
class Block:
    """Records of `record` at the offset in header field `offset` (relative to the section;
    absolute in the file's root section), shaped by the header field(s) `count`.

    `negative_offset`: the block is present only when the offset field is negative, and lies
    at minus that offset (MDR's compressed frames share `ofs_frames` with the plain ones)."""

    name: str
    offset: str
    count: str | tuple[str, ...]
    record: cs.Construct
    record_size: str | None = None     # header field that repeats the record size (md2 framesize)
    negative_offset: bool = False
    doc: str = ""

    @property
    def counts(self) -> tuple[str, ...]:
        return (self.count,) if isinstance(self.count, str) else tuple(self.count)

    @property
    def variable(self) -> "Variable | None":
        return variable_part(self.record)

    @property
    def fixed_record(self) -> cs.Construct:
        v = self.variable
        return v.fixed if v else self.record


@dataclass(frozen=True)
class Variable:
    """A record that ends in an array counted by one of its own fields (md4/MDR vertices and
    their weights). The document keeps the fixed part in the block and the items of every
    record, in order, in one array named after the field."""

    fixed: cs.Struct
    items: str            # the array field's name: the document key of the items
    count: str            # the fixed field that counts each record's items
    item: cs.Construct


def variable_part(record: cs.Construct) -> Variable | None:
    while isinstance(record, cs.Renamed):
        record = record.subcon
    if not isinstance(record, cs.Struct) or not record.subcons:
        return None
    last = record.subcons[-1]
    array = last.subcon
    if not isinstance(array, cs.Array) or isinstance(array.count, int):
        return None
    m = _THIS_FIELD.match(repr(array.count))
    own = [sc.name for sc in record.subcons[:-1]]
    if not m or m.group(1) not in own:
        return None
    return Variable(cs.Struct(*record.subcons[:-1]), last.name, m.group(1), array.subcon)


@dataclass(frozen=True)
class Chain:
    """`count` sections of `section`, the first at header field `offset`, each next one at the
    previous one's start plus its `section.end` field."""

    name: str
    offset: str
    count: str
    section: "Section"
    doc: str = ""


@dataclass(frozen=True)
class RunList:
    """A block of 32-bit words holding runs: a signed count, then |count| items; 0 ends the list.

    md2's GL commands are one: count > 0 a triangle strip, count < 0 a fan. Raw words stay in
    the document; `decode_runs` walks them into runs of structured items."""

    block: str
    item: cs.Construct
    positive: str
    negative: str


@dataclass(frozen=True)
class Section:
    header: cs.Struct
    blocks: tuple = ()                    # Block and Chain, in the order the data is written
    end: str | None = None               # header field: where the section ends (its size)
    back: str | None = None              # header field: file start minus section start (md4)

    @property
    def header_size(self) -> int:
        return self.header.sizeof()

    def block(self, name: str):
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(name)

    def plain_blocks(self) -> list[Block]:
        return [b for b in self.blocks if isinstance(b, Block)]

    def chains(self) -> list[Chain]:
        return [b for b in self.blocks if isinstance(b, Chain)]

    def magic(self) -> bytes | None:
        first = self.header.subcons[0].subcon
        return first.value if isinstance(first, cs.Const) else None

    def derived_fields(self) -> set[str]:
        """Header fields that build computes (of this section, not of its chains)."""
        names: set[str] = set()
        for b in self.blocks:
            names.add(b.offset)
            names.update(b.counts if isinstance(b, Block) else (b.count,))
            if isinstance(b, Block) and b.record_size:
                names.add(b.record_size)
        names |= set(dims_of(self).values())
        names |= {n for n in (self.end, self.back) if n}
        return names

    def magic_fields(self) -> dict[str, Any]:
        return {sc.name: sc.subcon.value for sc in self.header.subcons
                if isinstance(sc.subcon, cs.Const)}

    def expected_fields(self) -> dict[str, Any]:
        return {sc.name: sc.subcon.value for sc in self.header.subcons
                if isinstance(sc.subcon, Expect)}

    def const_fields(self) -> dict[str, Any]:
        """Header fields with one allowed value: magic (Const) and versions (Expect)."""
        return {**self.magic_fields(), **self.expected_fields()}

    def record_dtype(self, block: Block, context: dict) -> np.dtype:
        return dtype_of(block.fixed_record, context)

    def field_offset(self, name: str) -> int:
        off = 0
        for sc in self.header.subcons:
            if sc.name == name:
                return off
            off += sc.sizeof()
        raise KeyError(name)


@dataclass(frozen=True)
class BinaryGrammar(Section):
    """A file: its root section (offsets absolute, `end` the file size) and its name."""

    name: str = "binary"
    runlists: tuple[RunList, ...] = ()


class Expect(cs.Subconstruct):
    """A field with one correct value (a version number): any value parses, so the validator
    can report it; an absent value builds as the expected one."""

    def __init__(self, subcon, value):
        super().__init__(subcon)
        self.value = value

    def _parse(self, stream, context, path):
        return self.subcon._parsereport(stream, context, path)

    def _build(self, obj, stream, context, path):
        return self.subcon._build(self.value if obj is None else obj, stream, context, path)


# ---------------------------------------------------------------------------------------------
# construct record -> numpy dtype

_THIS_FIELD = re.compile(r"^this\[['\"](\w+)['\"]\]$")


def _count_name(count) -> str | None:
    """'num_xyz' for a count written `this.num_xyz`; None for a literal."""
    if isinstance(count, int):
        return None
    m = _THIS_FIELD.match(repr(count))
    if not m:
        raise TypeError(f"record counts must be literals or this.<header field>, not {count!r}")
    return m.group(1)


def dtype_of(con: cs.Construct, context: dict | None = None) -> np.dtype:
    """The numpy dtype laid out exactly as construct would parse `con` (packed, no padding).

    Array counts written `this.field` are taken from `context` (the parsed header); a
    record without them is worked out once (the rules ask again for every check)."""
    if context is None:
        kept = _DTYPES.get(id(con))
        if kept is None or kept[0] is not con:
            kept = _DTYPES[id(con)] = (con, _dtype_of(con, None))
        return kept[1]
    return _dtype_of(con, context)


_DTYPES: dict[int, tuple[cs.Construct, np.dtype]] = {}


def _dtype_of(con: cs.Construct, context: dict | None) -> np.dtype:
    while isinstance(con, cs.Renamed):
        con = con.subcon
    if isinstance(con, cs.FormatField):
        fmt = con.fmtstr
        size = struct.calcsize(fmt)
        kind = fmt[-1]
        order = "<" if fmt[0] == "<" else ">" if fmt[0] == ">" else "="
        if kind in "efd":
            return np.dtype(f"{order}f{size}")
        if kind in "bhilq":
            return np.dtype(f"{order}i{size}")
        if kind in "BHILQ":
            return np.dtype(f"{order}u{size}")
        raise TypeError(f"no numpy type for struct code {fmt!r}")
    if isinstance(con, cs.Bytes) and isinstance(con.length, int):
        return np.dtype(f"S{con.length}")
    if isinstance(con, cs.Array):
        name = _count_name(con.count)
        n = con.count if name is None else int((context or {})[name])
        return np.dtype((dtype_of(con.subcon, context), (n,)))
    if isinstance(con, cs.Struct):
        return np.dtype([(sc.name, dtype_of(sc, context)) for sc in con.subcons])
    raise TypeError(f"{type(con).__name__} cannot be a bulk record field")


def _exact_itemsize(dt: np.dtype) -> int:
    """A dtype's size in Python ints, so it cannot wrap like numpy's own past 2 GiB."""
    if dt.subdtype is not None:
        base, shape = dt.subdtype
        return _exact_itemsize(base) * int(np.prod(shape, dtype=object))
    if dt.names:
        return sum(_exact_itemsize(dt.fields[n][0]) for n in dt.names)
    return dt.itemsize


def dims_of(grammar: "Section") -> dict[tuple[str, str], str]:
    """{(block, record field path): header field} for record arrays sized by the header (of
    this section's own blocks)."""
    out: dict[tuple[str, str], str] = {}

    def walk(con, block, prefix):
        while isinstance(con, cs.Renamed):
            con = con.subcon
        if isinstance(con, cs.Struct):
            for sc in con.subcons:
                walk(sc, block, f"{prefix}/{sc.name}" if prefix else sc.name)
        elif isinstance(con, cs.Array):
            name = _count_name(con.count)
            if name:
                out[(block, prefix)] = name
            walk(con.subcon, block, prefix)

    for b in grammar.plain_blocks():
        walk(b.fixed_record, b.name, "")
    return out


def field_offset(dtype: np.dtype, path: str) -> tuple[int, np.dtype]:
    """Byte offset of a record field from the record's start, and the field's dtype."""
    off = 0
    for part in path.split("/"):
        while dtype.subdtype is not None:
            dtype = dtype.subdtype[0]
        sub, o = dtype.fields[part][:2]
        off += o
        dtype = sub
    return off, dtype


# ---------------------------------------------------------------------------------------------
# parse

def _ptr(scope: str, name: str) -> str:
    return f"{scope}/{name}"


def _alternatives(section: Section) -> set[str]:
    """Offset fields shared by a block and its negative-offset alternative."""
    return {b.offset for b in section.plain_blocks() if b.negative_offset}


def _record_dtype(section: Section, b: Block, values: dict, base: int, scope: str) -> np.dtype:
    try:
        dt = section.record_dtype(b, values)
        # numpy wraps a record size past 2 GiB around (even to a negative itemsize)
        if dt.itemsize != _exact_itemsize(dt):
            raise ValueError(dt.itemsize)
        return dt
    except ValueError:
        bad = [n for (blk, _), n in dims_of(section).items() if blk == b.name]
        why = "negative" if any(values[n] < 0 for n in bad) else "over numpy's 2 GiB per record"
        raise ParseError(f"record size of {b.name} is {why} "
                         f"({', '.join(f'{n}={values[n]}' for n in bad)})",
                         offset=base + section.field_offset(bad[0]), path=_ptr(scope, bad[0])) from None


class _Reader:
    """One parse: the buffer, and what it learns about the layout on the way."""

    def __init__(self, grammar: BinaryGrammar, buf: np.ndarray):
        self.grammar, self.buf, self.size = grammar, buf, len(buf)
        self.findings: list[Finding] = []
        self.spans: list[tuple[int, int, str]] = []
        self.pins: dict[str, int] = {}
        self.bases: dict[str, int] = {}

    def fail(self, message, base, section, field_name, scope):
        offset = base + section.field_offset(field_name) if field_name else base
        raise ParseError(message, offset=max(0, min(offset, self.size)),
                         path=_ptr(scope, field_name) if field_name else scope or "/")

    def section(self, section: Section, base: int, scope: str) -> dict:
        hsize = section.header_size
        label = scope or "/"
        if base < 0 or base + hsize > self.size:
            what = f"{self.grammar.name} header" if not scope else f"{scope}: header"
            raise ParseError(f"{what} needs bytes {base}..{base + hsize}, the file has {self.size}",
                             offset=max(0, min(base + hsize, self.size)), path=label)
        try:
            header = section.header.parse(bytes(self.buf[base:base + hsize]))
        except cs.ConstError:
            first = section.header.subcons[0]
            got = bytes(self.buf[base:base + len(first.subcon.value)])
            raise ParseError(f"not a {self.grammar.name} file: {first.name} is {got!r}, "
                             f"expected {section.magic()!r}", offset=base,
                             path=_ptr(scope, first.name)) from None
        except cs.ConstructError as e:  # pragma: no cover - fixed-size headers of plain fields
            raise ParseError(f"{label} header: {e}", offset=base, path=label) from None
        values = {k: v for k, v in header.items() if not k.startswith("_")}
        self.bases[scope] = base
        first_span = len(self.spans)
        self.spans.append((base, base + hsize, scope + "/header" if scope else "header"))
        for sc in section.header.subcons:
            if isinstance(sc.subcon, Expect) and values[sc.name] != sc.subcon.value:
                self.findings.append(code("STRUCT_CONST_MISMATCH")(
                    field=_ptr(scope, sc.name)[1:], value=values[sc.name], expected=sc.subcon.value,
                    path=_ptr(scope, sc.name), offset=base + section.field_offset(sc.name)))

        data = dict(values)
        for item in section.blocks:
            if isinstance(item, Chain):
                data[item.name] = self.chain(section, item, values, base, scope)
            elif item.variable:
                data[item.name], data[item.variable.items] = self.variable_block(
                    section, item, values, base, scope)
            else:
                data[item.name] = self.block(section, item, values, base, scope)

        derived, _ = derive(section, data, base)
        for k, v in derived.items():
            if values.get(k) != v:
                self.pins[_ptr(scope, k)] = values[k]
        if section.end:
            end = base + values[section.end]
            for start, stop, name in self.spans[first_span + 1:]:
                if stop > end:
                    self.findings.append(code("STRUCT_BLOCK_PAST_END")(
                        block=name, stop=stop, end=end, path=name, offset=start))
        return data

    def block(self, section: Section, b: Block, values: dict, base: int, scope: str) -> np.ndarray:
        shape = tuple(values[c] for c in b.counts)
        for c, n in zip(b.counts, shape):
            if n < 0:
                self.fail(f"{_ptr(scope, c)[1:]} is {n}, a count cannot be negative",
                          base, section, c, scope)
        dt = _record_dtype(section, b, values, base, scope)
        ofs = values[b.offset]
        shared = b.offset in _alternatives(section)
        if b.record_size and values[b.record_size] != dt.itemsize:
            self.findings.append(code("STRUCT_DERIVED_MISMATCH")(
                field=_ptr(scope, b.record_size)[1:], value=values[b.record_size],
                expected=dt.itemsize, path=_ptr(scope, b.record_size),
                offset=base + section.field_offset(b.record_size)))
        if shared and (ofs < 0) != b.negative_offset:
            return np.zeros((0,) + shape[1:], dt)     # the other alternative is present
        start = base + (-ofs if b.negative_offset else ofs)
        n = math.prod(shape)
        nbytes = n * dt.itemsize
        where = _ptr(scope, b.name)
        if nbytes and (start < 0 or start + nbytes > self.size):
            raise ParseError(
                f"{where[1:]}: {' x '.join(map(str, shape))} records of {dt.itemsize} bytes at "
                f"offset {start} need bytes {start}..{start + nbytes}, the file has {self.size}",
                offset=max(0, min(start, self.size)), path=where)
        if not n:
            return np.zeros(shape, dt)
        self.spans.append((start, start + nbytes, where))
        self.inside(section, b, start, base, scope)
        return np.frombuffer(self.buf, dt, n, start).reshape(shape)

    def inside(self, section: Section, b: Block, start: int, base: int, scope: str) -> None:
        """A relative offset must point past its own section's header: one pointing into it
        or before the section is the writer's bug (the engines read whatever lies there)."""
        header_end = base + section.header_size
        if scope and start < header_end:
            self.findings.append(code("STRUCT_BLOCK_BEFORE_SECTION")(
                block=_ptr(scope, b.name)[1:], start=start, header_end=header_end,
                path=_ptr(scope, b.offset), offset=base + section.field_offset(b.offset)))

    def variable_block(self, section: Section, b: Block, values: dict, base: int, scope: str):
        """Records of varying size, walked one by one (each says how many items follow it);
        the bytes are then gathered into two arrays with one fancy index each."""
        var = b.variable
        n = values[b.count]
        where = _ptr(scope, b.name)
        if n < 0:
            self.fail(f"{_ptr(scope, b.count)[1:]} is {n}, a count cannot be negative",
                      base, section, b.count, scope)
        fixed_dt, item_dt = dtype_of(var.fixed), dtype_of(var.item)
        start = base + values[b.offset]
        if n and (start < 0 or start + n * fixed_dt.itemsize > self.size):
            raise ParseError(f"{where[1:]}: {n} records of at least {fixed_dt.itemsize} bytes at "
                             f"offset {start} do not fit in the file ({self.size} bytes)",
                             offset=max(0, min(start, self.size)), path=where)
        count_at, count_dt = field_offset(fixed_dt, var.count)
        starts = np.empty(n, np.int64)
        counts = np.empty(n, np.int64)
        pos = start
        for i in range(n):
            if pos + fixed_dt.itemsize > self.size:
                raise ParseError(f"{where[1:]}/{i}: record at offset {pos} runs past the end of "
                                 f"the file", offset=min(pos, self.size), path=f"{where}/{i}")
            k = int(np.frombuffer(self.buf, count_dt, 1, pos + count_at)[0])
            end = pos + fixed_dt.itemsize + k * item_dt.itemsize
            if k < 0 or end > self.size:
                raise ParseError(f"{where[1:]}/{i}: {var.count} is {k}, "
                                 + ("a count cannot be negative" if k < 0 else
                                    f"its {var.items} would end at {end}, past the file's end"),
                                 offset=pos + count_at, path=f"{where}/{i}/{var.count}")
            starts[i], counts[i] = pos, k
            pos = end
        if pos > start:
            self.spans.append((start, pos, where))
            self.inside(section, b, start, base, scope)
        raw = np.frombuffer(self.buf, np.uint8)
        fixed = raw[starts[:, None] + np.arange(fixed_dt.itemsize)].view(fixed_dt).reshape(n)
        item_starts = _item_offsets(starts + fixed_dt.itemsize, counts, item_dt.itemsize)
        items = raw[item_starts[:, None] + np.arange(item_dt.itemsize)].view(item_dt) \
            .reshape(len(item_starts))
        return fixed, items

    def chain(self, section: Section, ch: Chain, values: dict, base: int, scope: str) -> list:
        n = values[ch.count]
        if n < 0:
            self.fail(f"{_ptr(scope, ch.count)[1:]} is {n}, a count cannot be negative",
                      base, section, ch.count, scope)
        if n * ch.section.header_size > self.size:     # a lying count fails before any work
            self.fail(f"{_ptr(scope, ch.count)[1:]} is {n}: {n} headers of "
                      f"{ch.section.header_size} bytes cannot fit in {self.size} bytes",
                      base, section, ch.count, scope)
        pos = base + values[ch.offset]
        out = []
        for i in range(n):
            where = f"{scope}/{ch.name}/{i}"
            element = self.section(ch.section, pos, where)
            out.append(element)
            step = element[ch.section.end]
            if step <= 0 and i + 1 < n:
                self.fail(f"{where[1:]}: {ch.section.end} is {step}, so element {i + 1} "
                          "cannot be found", pos, ch.section, ch.section.end, where)
            pos += step
        return out


def _item_offsets(first: np.ndarray, counts: np.ndarray, size: int) -> np.ndarray:
    """Byte offsets of every item when record r's `counts[r]` items start at `first[r]`."""
    total = int(counts.sum())
    record = np.repeat(np.arange(len(counts)), counts)
    within = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    return first[record] + within * size


def parse(grammar: BinaryGrammar, data: bytes | bytearray | memoryview, fmt_id: str) -> Document:
    """Bytes -> Document. Raises ParseError (with offset and path) when the bytes cannot be
    read; inconsistencies that still leave the file readable become findings in
    `doc.meta['findings']`, reported by `validate`."""
    # one copy, so the arrays are writable and independent of `data` (a numpy copy: about
    # twice as fast as bytearray() on a large file, which first-touches fresh pages slowly)
    buf = np.frombuffer(data, np.uint8).copy()
    reader = _Reader(grammar, buf)
    values = reader.section(grammar, 0, "")
    size = reader.size
    findings = reader.findings
    if grammar.end:
        end = values[grammar.end]
        if end != size:
            name = "STRUCT_END_PAST_FILE" if end > size else "STRUCT_END_MISMATCH"
            findings.append(code(name)(end=end, size=size, path=_ptr("", grammar.end),
                                       offset=grammar.field_offset(grammar.end)))
    ordered = sorted(reader.spans)
    for (s1, e1, n1), (s2, e2, n2) in zip(ordered, ordered[1:]):
        if s2 < e1:
            findings.append(code("STRUCT_BLOCK_OVERLAP")(block=n2, other=n1, path=n2, offset=s2))
    gaps = _gaps(buf, reader.spans, size)
    for start, raw in gaps:
        findings.append(code("STRUCT_UNREFERENCED_BYTES")(size=len(raw), start=start, offset=start))
    doc = Document(fmt_id, values)
    doc.meta.update(size=size, pins=reader.pins, gaps=gaps, bases=reader.bases,
                    layout=layout_key(grammar, values), findings=findings)
    return doc


def _gaps(buf: np.ndarray, spans, size) -> list[tuple[int, bytes]]:
    gaps, pos = [], 0
    for start, stop, _ in sorted(spans):
        if start > pos:
            gaps.append((pos, bytes(buf[pos:start])))
        pos = max(pos, stop)
    if pos < size:
        gaps.append((pos, bytes(buf[pos:size])))
    return gaps


# ---------------------------------------------------------------------------------------------
# derived fields and layout

def derive(section: Section, data: dict, base: int = 0) -> tuple[dict[str, int], int]:
    """The derived header fields of a section whose blocks and chains are `data` (arrays and
    lists of element dicts), in the canonical layout (header, then blocks and chains in
    grammar order), and the section's size. `base` is where the section starts in the file."""
    out: dict[str, int] = {}
    given: dict[str, str] = {}          # dim -> the non-empty block that set it
    for (bname, fpath), dim in dims_of(section).items():
        sub = field_offset(data[bname].dtype, fpath)[1]
        n = sub.shape[0] if sub.shape else 0
        if not data[bname].size:        # empty (an absent MDR alternative): no evidence
            out.setdefault(dim, n)
            continue
        if dim in given and out[dim] != n:
            raise BuildError(f"{bname} records hold {n} for {dim}, {given[dim]} records {out[dim]}",
                             path="/" + bname)
        out[dim], given[dim] = n, bname
    _derive_counts(section, data, out, given)
    pos = section.header_size
    alternatives = _alternatives(section)
    for item in section.blocks:
        if isinstance(item, Chain):
            out[item.count] = len(data[item.name])
            out[item.offset] = pos
            for element in data[item.name]:
                pos += derive(item.section, element, base + pos)[1]
            continue
        arr = data[item.name]
        if item.negative_offset:
            if arr.size:
                out[item.offset] = -pos
        elif item.offset not in out or item.offset not in alternatives:
            out[item.offset] = pos
        if item.record_size:
            out[item.record_size] = arr.dtype.itemsize
        pos += arr.nbytes + (data[item.variable.items].nbytes if item.variable else 0)
    if section.end:
        out[section.end] = pos
    if section.back:
        out[section.back] = -base
    return out, pos


def _derive_counts(section: Section, data: dict, out: dict, dims: dict[str, str]) -> None:
    """Count fields from block shapes; blocks sharing a count must agree, with each other and
    with record dims of the same name (md4's num_bones: bone names and frame bones); an absent
    negative-offset alternative does not count."""
    seen: dict[str, tuple[int, str]] = {c: (out[c], b) for c, b in dims.items()}
    alternatives = _alternatives(section)
    for b in section.plain_blocks():
        arr = data[b.name]
        if b.offset in alternatives and arr.size == 0 and any(
                o.offset == b.offset and o is not b and data[o.name].size
                for o in section.plain_blocks()):
            continue
        if arr.ndim != len(b.counts):
            raise BuildError(f"{b.name} must have {len(b.counts)} dimensions "
                             f"({' x '.join(b.counts)}), it has shape {arr.shape}", path="/" + b.name)
        for c, n in zip(b.counts, arr.shape):
            if c in seen and seen[c][0] != n:
                raise BuildError(f"{b.name} and {seen[c][1]} disagree on {c}: {n} and {seen[c][0]}",
                                 path="/" + b.name)
            seen.setdefault(c, (n, b.name))
            out[c] = seen[c][0]


def layout_key(section: Section, data: dict, scope: str = "") -> tuple:
    """What must stay the same for a parsed layout to still apply: every block's shape and
    record size, every chain's length."""
    key = []
    for item in section.blocks:
        value = data[item.name]
        if isinstance(item, Chain):
            key.append((_ptr(scope, item.name), len(value)))
            for i, element in enumerate(value):
                key += layout_key(item.section, element, f"{scope}/{item.name}/{i}")
        else:
            key.append((_ptr(scope, item.name), value.dtype.itemsize, tuple(value.shape)))
            if item.variable:
                key.append((_ptr(scope, item.variable.items), len(data[item.variable.items])))
    return tuple(key)


# ---------------------------------------------------------------------------------------------
# plain data -> arrays

def coerce(grammar: Section, data: dict, scope: str = "") -> dict:
    """Plain data (from JSON or a user) -> document data: blocks as structured arrays of their
    record dtype, chains as lists of element dicts. Header-sized record dims (md2's num_xyz)
    come from the data's shapes, not from a count the user typed."""
    out = dict(data)
    dims = dims_of(grammar)
    for item in grammar.blocks:
        where = _ptr(scope, item.name)
        value = data.get(item.name)
        if isinstance(item, Chain):
            if value is None:
                value = []
            if not isinstance(value, (list, tuple)):
                raise BuildError(f"{where[1:]} must be a list of {item.name}", path=where)
            out[item.name] = [coerce(item.section, element, f"{where}/{i}")
                              for i, element in enumerate(value)]
            continue
        ndim = len(item.counts)
        if value is None:
            value = np.zeros((0,) * ndim, grammar.record_dtype(item, {
                dim: data.get(dim) or 0 for (b, _), dim in dims.items() if b == item.name}))
        context = {dim: _infer_dim(value, fpath, data.get(dim), ndim)
                   for (bname, fpath), dim in dims.items() if bname == item.name}
        out[item.name] = to_records(value, grammar.record_dtype(item, context), where, ndim)
        if item.variable:
            var = item.variable
            items = data.get(var.items)
            out[var.items] = to_records([] if items is None else items, dtype_of(var.item),
                                        _ptr(scope, var.items))
            declared = int(out[item.name][var.count].sum()) if len(out[item.name]) else 0
            if declared != len(out[var.items]):
                raise BuildError(f"{item.name} declare {declared} {var.items} in {var.count}, "
                                 f"{var.items} has {len(out[var.items])}",
                                 path=_ptr(scope, var.items))
    return out


def _infer_dim(value, fpath, fallback, ndim=1) -> int:
    if isinstance(value, np.ndarray) and value.dtype.names:
        sub = field_offset(value.dtype, fpath)[1]
        return sub.shape[0] if sub.shape else 0
    if isinstance(value, dict):
        col = value
        for part in fpath.split("/"):
            col = col[part] if isinstance(col, dict) else col
        leaf = col
        while isinstance(leaf, dict):
            leaf = next(iter(leaf.values()))
        arr = np.asarray(leaf, dtype=object if not len(leaf) else None)
        if arr.ndim > ndim:
            return arr.shape[ndim]
    return int(fallback or 0)


def to_records(value, dt: np.dtype, path: str = "", ndim: int = 1) -> np.ndarray:
    """An array of dtype `dt` with `ndim` record axes from an array, a list, or columns."""
    try:
        if isinstance(value, np.ndarray):
            if value.dtype == dt:
                return value
            if dt.names:
                out = np.zeros(value.shape[:ndim], dt)
                _assign(out, value)
                return out
            return value.astype(dt, casting="same_kind" if dt.kind == value.dtype.kind else "unsafe")
        if isinstance(value, dict):
            out = np.zeros(_column_shape(value, ndim), dt)
            _assign(out, value)
            return out
        if dt.names and ndim == 1:
            return np.array([tuple(r) if not isinstance(r, dict) else tuple(r[k] for k in dt.names)
                             for r in value], dt)
        if dt.kind == "S":
            return np.array([v.encode("latin-1") if isinstance(v, str) else v for v in value], dt)
        return np.asarray(value, dt)
    except (ValueError, TypeError, KeyError, OverflowError) as e:
        raise BuildError(f"cannot make {path[1:] or 'array'} of {dt}: {e}", path=path) from None


def _column_shape(columns: dict, ndim: int) -> tuple[int, ...]:
    leaf = columns
    while isinstance(leaf, dict):
        if not leaf:
            return (0,) * ndim
        leaf = next(iter(leaf.values()))
    shape = []
    for _ in range(ndim):
        shape.append(len(leaf))
        leaf = leaf[0] if len(leaf) else []
    return tuple(shape)


def _assign(out: np.ndarray, value) -> None:
    for name in out.dtype.names:
        src = value[name]
        sub = out.dtype[name]
        if sub.names or (sub.subdtype and sub.subdtype[0].names):
            _assign(out[name], src)
        elif sub.kind == "S" or (sub.subdtype and sub.subdtype[0].kind == "S"):
            out[name] = np.vectorize(lambda s: s.encode("latin-1") if isinstance(s, str) else s,
                                     otypes=[object])(np.asarray(src, dtype=object)) \
                if np.size(src) else src
        else:
            src = np.asarray(src)
            if src.size == out[name].size:     # [[]] for an empty subarray has lost its shape
                src = src.reshape(out[name].shape)
            out[name] = src


# ---------------------------------------------------------------------------------------------
# build

def _interleave(fixed: np.ndarray, items: np.ndarray, var: Variable) -> bytes:
    """Each record's fixed part followed by its items, scattered with one index each."""
    counts = fixed[var.count].astype(np.int64)
    fsize, isize = fixed.dtype.itemsize, items.dtype.itemsize
    sizes = fsize + counts * isize
    starts = np.cumsum(sizes) - sizes
    out = np.empty(int(sizes.sum()), np.uint8)
    out[starts[:, None] + np.arange(fsize)] = np.ascontiguousarray(fixed).view(np.uint8).reshape(-1, fsize)
    item_starts = _item_offsets(starts + fsize, counts, isize)
    out[item_starts[:, None] + np.arange(isize)] = \
        np.ascontiguousarray(items).view(np.uint8).reshape(-1, isize)
    return out.tobytes()


def build(grammar: BinaryGrammar, doc: Document) -> bytes:
    """Document -> bytes. Derived fields are computed; the parsed layout (pins and gaps) is
    reproduced when every block and chain still has its parsed shape."""
    data = coerce(grammar, doc.data)
    unchanged = doc.meta.get("layout") == layout_key(grammar, data)
    pins = doc.meta.get("pins", {}) if unchanged else {}
    writes: list[tuple[int, bytes]] = []
    _emit(grammar, data, 0, "", pins, writes, grammar.name)
    gaps = doc.meta.get("gaps", []) if unchanged else []
    total = max([start + len(raw) for start, raw in writes + list(gaps)] or [0])
    out = bytearray(total)
    for start, raw in list(gaps) + writes:
        out[start:start + len(raw)] = raw
    return bytes(out)


def _emit(section: Section, data: dict, base: int, scope: str, pins: dict, writes: list,
          name: str) -> dict:
    """Queue the section's header, blocks and chains at `base`; returns the header values."""
    derived, _ = derive(section, data, base)
    own = {k[len(scope) + 1:]: v for k, v in pins.items()
           if k.startswith(scope + "/") and "/" not in k[len(scope) + 1:]}
    values = {**{k: v for k, v in data.items() if k not in derived}, **derived, **own}
    header_fields = [sc.name for sc in section.header.subcons]
    missing = [n for n in header_fields if values.get(n) is None and n not in section.const_fields()]
    if missing:
        raise BuildError(f"{name}: header fields missing: {', '.join(missing)}",
                         path=_ptr(scope, missing[0]))
    for sc in section.header.subcons:      # fixed-width names: NUL-padded, like C strings
        if isinstance(sc.subcon, cs.Bytes) and isinstance(values.get(sc.name), (bytes, str)):
            raw = values[sc.name]
            raw = raw.encode("latin-1") if isinstance(raw, str) else raw
            if len(raw) > sc.subcon.length:
                raise BuildError(f"{_ptr(scope, sc.name)[1:]} is {len(raw)} bytes, the field "
                                 f"holds {sc.subcon.length}", path=_ptr(scope, sc.name))
            values[sc.name] = raw.ljust(sc.subcon.length, b"\0")
    try:
        writes.append((base, section.header.build({k: values.get(k) for k in header_fields})))
    except (cs.ConstructError, struct.error, TypeError, ValueError) as e:
        raise BuildError(f"{scope[1:] or name} header: {e}", path=scope or "/") from None
    for item in section.blocks:
        value = data[item.name]
        if isinstance(item, Chain):
            pos = base + values[item.offset]
            for i, element in enumerate(value):
                element_values = _emit(item.section, element, pos, f"{scope}/{item.name}/{i}",
                                       pins, writes, name)
                pos += element_values[item.section.end]
        elif value.size:
            ofs = values[item.offset]
            start = base + (-ofs if item.negative_offset else ofs)
            if item.variable:
                writes.append((start, _interleave(value, data[item.variable.items], item.variable)))
            else:
                writes.append((start, np.ascontiguousarray(value).tobytes()))
    return values


# ---------------------------------------------------------------------------------------------
# run lists (md2 GL commands)

@dataclass
class Run:
    count: int           # as stored: sign selects the primitive
    kind: str
    items: np.ndarray    # structured array of the run list's item
    word: int            # index of the count word in the block


def run_spans(runlist: RunList, words: np.ndarray) -> tuple[np.ndarray, np.ndarray, list]:
    """Walk the words: (the count word of each run, its stored count) and problems as (kind,
    word index): 'unterminated' (the words end before a 0 count), 'overrun' (a run needs more
    words than remain), 'trailing' (words after the terminating 0). The walk is sequential
    (each count says where the next is); runs as long as the one before are found at once (a
    guess that every run from here is as long, checked with one gather: the first that is not
    ends it), the rest stepped over as Python ints, not numpy scalars."""
    per = dtype_of(runlist.item).itemsize // 4
    words = np.asarray(words).astype("<i4", copy=False)
    n = len(words)
    found, at, problems = [], [], []        # runs found by guesses (arrays), then walked
    i = 0
    for _ in range(_GUESSES):
        if i >= n or not words[i]:
            break
        stride = 1 + abs(int(words[i])) * per
        guess = np.arange(i, n, stride)
        same = np.abs(words[guess]) == (stride - 1) // per   # as long as the first
        k = len(guess) if same.all() else int(np.argmin(same))
        found.append(guess[:k])
        i += k * stride
        if k < _GUESS_RUNS:                 # lengths that do not repeat: walk on
            break
    values = memoryview(np.require(words, np.int32, "CA")).cast("B").cast("i")   # Python ints
    step = at.append
    try:            # the hot loop: an IndexError ends it rather than a bound test per run
        while c := values[i]:
            step(i)
            i += 1 + (c if c > 0 else -c) * per
    except IndexError:
        if i > n:   # the last run needs more words than remain
            if at:
                problems.append(("overrun", at.pop()))
            else:
                problems.append(("overrun", int(found[-1][-1])))
                found[-1] = found[-1][:-1]
        else:
            problems.append(("unterminated", n))
    else:
        if i + 1 != n:
            problems.append(("trailing", i + 1))
    at = np.concatenate(found + [np.array(at, np.int64)]) if found else np.array(at, np.int64)
    return at, words[at].astype(np.int64), problems


_GUESSES = 16           # guesses of equal runs a walk tries ...
_GUESS_RUNS = 8         # ... while each finds at least this many


def decode_runs(runlist: RunList, words: np.ndarray) -> tuple[list[Run], list[tuple[str, int]]]:
    """The runs of the words (see run_spans for the walk and its problems)."""
    dt = dtype_of(runlist.item)
    raw = np.ascontiguousarray(words, "<i4").tobytes()
    at, counts, problems = run_spans(runlist, words)
    runs = [Run(c, runlist.positive if c > 0 else runlist.negative,
                np.frombuffer(raw, dt, abs(c), (i + 1) * 4), i)
            for i, c in zip(at.tolist(), counts.tolist())]
    return runs, problems


def encode_runs(runlist: RunList, runs: Sequence[tuple[str, np.ndarray]]) -> np.ndarray:
    """(kind, items) runs -> the int32 words, terminating 0 included."""
    dt = dtype_of(runlist.item)
    parts = []
    for kind, items in runs:
        items = to_records(items, dt)
        sign = 1 if kind == runlist.positive else -1
        parts.append(np.array([sign * len(items)], "<i4"))
        parts.append(np.frombuffer(items.tobytes(), "<i4"))
    parts.append(np.zeros(1, "<i4"))
    return np.concatenate(parts)




# ---------------------------------------------------------------------------------------------
# locations for findings

def locator(grammar: BinaryGrammar, doc: Document) -> Callable:
    """locate(scope, block, record, inner) -> file offset of byte `inner` of record number
    `record` (flat, for blocks of several dimensions) of `block` in the section at JSON
    pointer `scope` ("" for the root, "/surfaces/2"); locate(scope, None, field, 0) is a header
    field's offset. Uses the offsets of the parsed file."""
    if "bases" not in doc.meta:
        doc = parse(grammar, build(grammar, doc), doc.format)
    bases = doc.meta["bases"]

    def section_at(scope: str) -> tuple[Section, dict]:
        section, data = grammar, doc.data
        parts = scope.strip("/").split("/") if scope else []
        for name, index in zip(parts[::2], parts[1::2]):
            section = section.block(name).section
            data = data[name][int(index)]
        return section, data

    def locate(scope, block, record, inner=None):
        inner = inner or 0
        section, data = section_at(scope)
        base = bases.get(scope)
        if base is None:
            return None
        if block is None:
            try:
                return base + section.field_offset(record)
            except KeyError:
                return None
        owner = _items_owner(section, block)
        if owner is not None:          # an item of variable records: find its record first
            fixed = data[owner.name]
            counts = fixed[owner.variable.count].astype(np.int64)
            isize = data[block].dtype.itemsize
            sizes = fixed.dtype.itemsize + counts * isize
            r = int(np.searchsorted(np.cumsum(counts), record, side="right"))
            before = int(counts[:r].sum())
            return base + data[owner.offset] + int(sizes[:r].sum()) + fixed.dtype.itemsize \
                + (record - before) * isize + inner
        b = section.block(block)
        ofs = data[b.offset]
        if b.variable:
            counts = data[block][b.variable.count].astype(np.int64)
            sizes = data[block].dtype.itemsize + counts * dtype_of(b.variable.item).itemsize
            return base + ofs + int(sizes[:record].sum()) + inner
        return base + (-ofs if b.negative_offset else ofs) + record * data[block].dtype.itemsize + inner

    def dtype(scope, block):
        return section_at(scope)[1][block].dtype

    locate.dtype = dtype
    return locate


def _items_owner(section: Section, name: str) -> Block | None:
    for b in section.plain_blocks():
        if b.variable and b.variable.items == name:
            return b
    return None


def content(section: Section, data: dict) -> dict:
    """`data` without what build derives, in every section; fixed-width header strings
    NUL-padded to their width (as they will be written); absent versions as expected."""
    derived = section.derived_fields() | set(section.magic_fields())
    out = dict(section.expected_fields())
    data = coerce(section, data) if section.plain_blocks() else data
    # An empty block whose alternative (sharing its offset field) holds the data is absent, and
    # its record dims mean nothing: MDR's plain frames of a compressed file, typed or parsed.
    absent = {b.name for b in section.plain_blocks() if b.offset in _alternatives(section)
              and not data[b.name].size and any(o is not b and o.offset == b.offset
                                                and data[o.name].size for o in section.plain_blocks())}
    for k, v in data.items():
        if k in derived or k in absent:
            continue
        out[k] = v
    for sc in section.header.subcons:
        if isinstance(sc.subcon, cs.Bytes) and isinstance(out.get(sc.name), (bytes, str)):
            raw = out[sc.name]
            out[sc.name] = (raw.encode("latin-1") if isinstance(raw, str) else raw).ljust(
                sc.subcon.length, b"\0")
    for ch in section.chains():
        out[ch.name] = [content(ch.section, element) for element in data.get(ch.name, [])]
    return out


def complete(grammar: BinaryGrammar, doc: Document) -> Document:
    """The document as its file holds it, every derived field filled in (so rules can run on a
    document built in Python before it is written). A parsed document is returned as it is."""
    if "bases" in doc.meta:
        return doc
    return parse(grammar, build(grammar, doc), doc.format)


# ---------------------------------------------------------------------------------------------
# nested records (runtime/nested.py): the same engine entry points for a NestedGrammar

def _or_nested(fn):
    """The engine function `fn`, or its runtime.nested counterpart for a NestedGrammar."""
    import functools

    @functools.wraps(fn)
    def call(grammar, *args, **kwargs):
        if isinstance(grammar, nested.NestedGrammar):
            return getattr(nested, fn.__name__)(grammar, *args, **kwargs)
        return fn(grammar, *args, **kwargs)
    return call


from modelgram.runtime import nested  # noqa: E402 - it builds on this module's Expect

def build_pieces(grammar: BinaryGrammar, doc: Document) -> list:
    """The file as pieces to write one after the other: `build`'s bytes (a nested grammar's
    records and arrays apart, runtime/nested.py)."""
    return [build(grammar, doc)]


parse, build, build_pieces, coerce, content, complete, locator = (
    _or_nested(f) for f in (parse, build, build_pieces, coerce, content, complete, locator))


def parse_for_scene(grammar, data, fmt_id: str):
    """`parse`, for a scene mapping only: a nested grammar's document keeps no source bytes
    for writing back (runtime/nested.py); any other grammar's is parse's."""
    if isinstance(grammar, nested.NestedGrammar):
        return nested.parse_for_scene(grammar, data, fmt_id)
    return parse(grammar, data, fmt_id)
