"""The binary engine: one implementation of parse, build and structural checks for every
construct grammar in `schemas/`.

A binary grammar is a fixed-size header (a construct `Struct`) plus blocks: arrays of
fixed-size records at an offset named by a header field, with their length in another.
Records are construct structs too, but blocks are read with `numpy.frombuffer` through a
structured dtype derived from the record, so a million vertices cost one call, and built
back with `tobytes`. Counts, offsets, record sizes and the end offset are *derived*: build
computes them from the arrays, so a user never types them.

Round trips are byte-exact also for files laid out unlike the canonical writer: parse records
the layout it found (offsets that differ from the canonical ones, derived fields that lie,
bytes no block covers) in `Document.meta`, and build reproduces it as long as the blocks
still have the sizes they had. Edit a block's length and the canonical layout is used.
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import construct as cs
import numpy as np

from modelgram.runtime.catalogue import Code, Finding, code
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, ParseError


# ---------------------------------------------------------------------------------------------
# Grammar vocabulary (used by the schema modules)

@dataclass(frozen=True)
class Block:
    """`count` records of `record` at the absolute offset in header field `offset`."""

    name: str
    offset: str
    count: str
    record: cs.Construct
    record_size: str | None = None     # header field that repeats the record size (md2 framesize)
    doc: str = ""


@dataclass(frozen=True)
class RunList:
    """A block of 32-bit words holding runs: a signed count, then |count| items; 0 ends the list.

    md2's GL commands are one: count > 0 a triangle strip, count < 0 a fan. Raw words stay in
    the document; `decode` walks them into runs of structured items."""

    block: str
    item: cs.Construct
    positive: str
    negative: str


@dataclass(frozen=True)
class BinaryGrammar:
    name: str
    header: cs.Struct
    blocks: tuple[Block, ...]
    end: str | None = None               # header field holding the end offset / file size
    runlists: tuple[RunList, ...] = ()

    @property
    def header_size(self) -> int:
        return self.header.sizeof()

    def block(self, name: str) -> Block:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(name)

    def magic(self) -> bytes | None:
        first = self.header.subcons[0].subcon
        return first.value if isinstance(first, cs.Const) else None

    def derived_fields(self) -> set[str]:
        names = {b.count for b in self.blocks} | {b.offset for b in self.blocks}
        names |= {b.record_size for b in self.blocks if b.record_size}
        names |= set(dims_of(self).values())
        if self.end:
            names.add(self.end)
        return names

    def magic_fields(self) -> dict[str, Any]:
        return {sc.name: sc.subcon.value for sc in self.header.subcons
                if isinstance(sc.subcon, cs.Const)}

    def expected_fields(self) -> dict[str, Any]:
        return {sc.name: sc.subcon.value for sc in self.header.subcons
                if isinstance(sc.subcon, Expect)}

    def const_fields(self) -> dict[str, Any]:
        """Header fields with one allowed value: magic (Const) and versions (Expect)."""
        out = {}
        for sc in self.header.subcons:
            if isinstance(sc.subcon, cs.Const):
                out[sc.name] = sc.subcon.value
            elif isinstance(sc.subcon, Expect):
                out[sc.name] = sc.subcon.value
        return out

    def record_dtype(self, block: Block, context: dict) -> np.dtype:
        return dtype_of(block.record, context)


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

    Array counts written `this.field` are taken from `context` (the parsed header)."""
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


def dims_of(grammar: BinaryGrammar) -> dict[tuple[str, str], str]:
    """{(block, record field path): header field} for record arrays sized by the header."""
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

    for b in grammar.blocks:
        walk(b.record, b.name, "")
    return out


def _field_of(arr: np.ndarray, path: str) -> np.ndarray:
    for part in path.split("/"):
        arr = arr[part]
    return arr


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

def _ptr(name: str) -> str:
    return "/" + name


def parse(grammar: BinaryGrammar, data: bytes | bytearray | memoryview, fmt_id: str) -> Document:
    """Bytes -> Document. Raises ParseError (with offset and path) when the bytes cannot be
    read; inconsistencies that still leave the file readable become findings in
    `doc.meta['findings']`, reported by `validate`."""
    buf = bytearray(data)      # one copy, so the arrays are writable and independent of `data`
    size = len(buf)
    hsize = grammar.header_size
    if size < hsize:
        raise ParseError(f"{grammar.name} header needs {hsize} bytes, the file has {size}",
                         offset=size, path="/")
    try:
        header = grammar.header.parse(bytes(buf[:hsize]))
    except cs.ConstError as e:
        first = grammar.header.subcons[0]
        got = bytes(buf[:len(first.subcon.value)]) if isinstance(first.subcon, cs.Const) else "?"
        raise ParseError(f"not a {grammar.name} file: {first.name} is {got!r}, "
                         f"expected {grammar.magic()!r}", offset=0, path=_ptr(first.name)) from None
    except cs.ConstructError as e:  # pragma: no cover - fixed-size header of plain fields
        raise ParseError(f"{grammar.name} header: {e}", offset=0, path="/") from None

    values: dict[str, Any] = {k: v for k, v in header.items() if not k.startswith("_")}
    findings: list[Finding] = []
    spans: list[tuple[int, int, str]] = [(0, hsize, "header")]
    blocks: dict[str, np.ndarray] = {}
    for b in grammar.blocks:
        count, ofs = values[b.count], values[b.offset]
        if count < 0:
            raise ParseError(f"{b.count} is {count}, a count cannot be negative",
                             offset=_header_offset(grammar, b.count), path=_ptr(b.count))
        try:
            dt = grammar.record_dtype(b, values)
            # numpy wraps a record size past 2 GiB around (even to a negative itemsize)
            if dt.itemsize != _exact_itemsize(dt):
                raise ValueError(dt.itemsize)
        except ValueError:
            bad = [n for (blk, _), n in dims_of(grammar).items() if blk == b.name]
            why = "negative" if any(values[n] < 0 for n in bad) else "over numpy's 2 GiB per record"
            raise ParseError(f"record size of {b.name} is {why} ({', '.join(f'{n}={values[n]}' for n in bad)})",
                             offset=_header_offset(grammar, bad[0]), path=_ptr(bad[0])) from None
        nbytes = count * dt.itemsize
        if nbytes and (ofs < 0 or ofs + nbytes > size):
            raise ParseError(
                f"{b.name}: {count} records of {dt.itemsize} bytes at offset {ofs} need bytes "
                f"{ofs}..{ofs + nbytes}, the file has {size}",
                offset=max(0, min(ofs, size)), path=_ptr(b.name))
        blocks[b.name] = np.frombuffer(buf, dt, count, ofs if nbytes else 0) if count else np.zeros(0, dt)
        if nbytes:
            spans.append((ofs, ofs + nbytes, b.name))
        if b.record_size and values[b.record_size] != dt.itemsize:
            findings.append(code("STRUCT_DERIVED_MISMATCH")(
                field=b.record_size, value=values[b.record_size], expected=dt.itemsize,
                path=_ptr(b.record_size), offset=_header_offset(grammar, b.record_size)))

    for sc in grammar.header.subcons:
        if isinstance(sc.subcon, Expect) and values[sc.name] != sc.subcon.value:
            findings.append(code("STRUCT_CONST_MISMATCH")(
                field=sc.name, value=values[sc.name], expected=sc.subcon.value,
                path=_ptr(sc.name), offset=_header_offset(grammar, sc.name)))
    derived = _derive(grammar, blocks)
    pins = {k: values[k] for k in derived if values.get(k) != derived[k]}
    findings += _layout_findings(grammar, values, spans, size)
    gaps = _gaps(buf, spans, size)
    for start, raw in gaps:
        findings.append(code("STRUCT_UNREFERENCED_BYTES")(size=len(raw), start=start, offset=start))

    doc = Document(fmt_id, {**values, **blocks})
    doc.meta.update(size=size, pins=pins, gaps=gaps, layout=_layout_key(grammar, blocks),
                    findings=findings)
    return doc


def _header_offset(grammar: BinaryGrammar, name: str) -> int:
    off = 0
    for sc in grammar.header.subcons:
        if sc.name == name:
            return off
        off += sc.sizeof()
    raise KeyError(name)


def _layout_findings(grammar, values, spans, size) -> list[Finding]:
    out = []
    if grammar.end:
        end = values[grammar.end]
        for start, stop, name in spans[1:]:
            if stop > end:
                out.append(code("STRUCT_BLOCK_PAST_END")(block=name, stop=stop, end=end,
                                                         path=_ptr(name), offset=start))
        if end != size:
            name = "STRUCT_END_PAST_FILE" if end > size else "STRUCT_END_MISMATCH"
            out.append(code(name)(end=end, size=size, path=_ptr(grammar.end),
                                  offset=_header_offset(grammar, grammar.end)))
    ordered = sorted(spans)
    for (s1, e1, n1), (s2, e2, n2) in zip(ordered, ordered[1:]):
        if s2 < e1:
            out.append(code("STRUCT_BLOCK_OVERLAP")(block=n2, other=n1, path=_ptr(n2), offset=s2))
    return out


def _gaps(buf: bytearray, spans, size) -> list[tuple[int, bytes]]:
    gaps, pos = [], 0
    for start, stop, _ in sorted(spans):
        if start > pos:
            gaps.append((pos, bytes(buf[pos:start])))
        pos = max(pos, stop)
    if pos < size:
        gaps.append((pos, bytes(buf[pos:size])))
    return gaps


# ---------------------------------------------------------------------------------------------
# build

def _derive(grammar: BinaryGrammar, blocks: dict[str, np.ndarray]) -> dict[str, int]:
    """The derived header fields implied by the blocks, canonical layout (blocks in grammar
    order right after the header)."""
    out: dict[str, int] = {}
    for (bname, fpath), dim in dims_of(grammar).items():
        arr = blocks[bname]
        sub = field_offset(arr.dtype, fpath)[1]
        out[dim] = sub.shape[0] if sub.shape else 0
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


def _layout_key(grammar, blocks) -> tuple:
    return tuple((b.name, blocks[b.name].dtype.itemsize, len(blocks[b.name])) for b in grammar.blocks)


def coerce_blocks(grammar: BinaryGrammar, data: dict) -> dict[str, np.ndarray]:
    """Each block as a structured array of the record's dtype, from an array or the columnar
    form `{field: column}` that `dump` writes. Header-sized record dims (num_xyz) are taken
    from the data's shapes, not from a count the user typed."""
    dims = dims_of(grammar)
    out = {}
    for b in grammar.blocks:
        value = data.get(b.name)
        if value is None:
            value = []
        context = {}
        for (bname, fpath), dim in dims.items():
            if bname != b.name:
                continue
            context[dim] = _infer_dim(value, fpath, data.get(dim))
        dt = grammar.record_dtype(b, context)
        out[b.name] = to_records(value, dt, path=_ptr(b.name))
    return out


def _infer_dim(value, fpath, fallback) -> int:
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
        if arr.ndim >= 2:
            return arr.shape[1]
    return int(fallback or 0)


def to_records(value, dt: np.dtype, path: str = "") -> np.ndarray:
    """A structured (or plain) array of dtype `dt` from an array, a list, or columns."""
    try:
        if isinstance(value, np.ndarray):
            if value.dtype == dt:
                return value
            if dt.names:
                out = np.zeros(len(value), dt)
                _assign(out, value)
                return out
            return value.astype(dt, casting="same_kind" if dt.kind == value.dtype.kind else "unsafe")
        if isinstance(value, dict):
            n = _column_length(value)
            out = np.zeros(n, dt)
            _assign(out, value)
            return out
        if dt.names:
            return np.array([tuple(r) if not isinstance(r, dict) else tuple(r[k] for k in dt.names)
                             for r in value], dt)
        if dt.kind == "S":
            return np.array([v.encode("latin-1") if isinstance(v, str) else v for v in value], dt)
        return np.asarray(value, dt)
    except (ValueError, TypeError, KeyError, OverflowError) as e:
        raise BuildError(f"cannot make {path or 'array'} of {dt}: {e}", path=path) from None


def _column_length(columns: dict) -> int:
    leaf = columns
    while isinstance(leaf, dict):
        if not leaf:
            return 0
        leaf = next(iter(leaf.values()))
    return len(leaf)


def _assign(out: np.ndarray, value) -> None:
    for name in out.dtype.names:
        src = value[name]
        if out.dtype[name].names or (out.dtype[name].subdtype and out.dtype[name].subdtype[0].names):
            _assign(out[name], src)
        elif out.dtype[name].kind == "S" or (out.dtype[name].subdtype and out.dtype[name].subdtype[0].kind == "S"):
            out[name] = [s.encode("latin-1") if isinstance(s, str) else s for s in src]
        else:
            src = np.asarray(src)
            if src.size == out[name].size:     # [[]] for an empty subarray has lost its shape
                src = src.reshape(out[name].shape)
            out[name] = src


def build(grammar: BinaryGrammar, doc: Document) -> bytes:
    """Document -> bytes. Derived fields are computed; the parsed layout (pins and gaps) is
    reproduced when every block still has its parsed size."""
    blocks = coerce_blocks(grammar, doc.data)
    derived = _derive(grammar, blocks)
    unchanged = doc.meta.get("layout") == _layout_key(grammar, blocks)
    pins = doc.meta.get("pins", {}) if unchanged else {}
    values = {**{k: v for k, v in doc.data.items() if k not in blocks}, **derived, **pins}

    header_fields = [sc.name for sc in grammar.header.subcons]
    missing = [n for n in header_fields if n not in values
               and n not in grammar.const_fields()]
    if missing:
        raise BuildError(f"{grammar.name}: header fields missing: {', '.join(missing)}",
                         path=_ptr(missing[0]))
    try:
        head = grammar.header.build({k: values.get(k) for k in header_fields})
    except (cs.ConstructError, struct.error, TypeError, ValueError) as e:
        raise BuildError(f"{grammar.name} header: {e}", path="/") from None

    spans = [(values[b.offset], blocks[b.name]) for b in grammar.blocks if len(blocks[b.name])]
    total = max([len(head)] + [o + a.nbytes for o, a in spans])
    gaps = doc.meta.get("gaps", []) if unchanged else []
    if gaps:
        total = max(total, max(s + len(g) for s, g in gaps))
    out = bytearray(total)
    for start, raw in gaps:
        out[start:start + len(raw)] = raw
    out[:len(head)] = head
    for ofs, arr in spans:
        out[ofs:ofs + arr.nbytes] = np.ascontiguousarray(arr).tobytes()
    return bytes(out)


# ---------------------------------------------------------------------------------------------
# run lists (md2 GL commands)

@dataclass
class Run:
    count: int           # as stored: sign selects the primitive
    kind: str
    items: np.ndarray    # structured array of the run list's item
    word: int            # index of the count word in the block


def decode_runs(runlist: RunList, words: np.ndarray) -> tuple[list[Run], list[tuple[str, int]]]:
    """Walk the words. Returns the runs and problems as (kind, word index): 'unterminated'
    (the words end before a 0 count), 'overrun' (a run needs more words than remain),
    'trailing' (words after the terminating 0)."""
    dt = dtype_of(runlist.item)
    per = dt.itemsize // 4
    words = np.ascontiguousarray(words, "<i4")
    raw = words.tobytes()
    n = len(words)
    runs, problems = [], []
    i = 0
    while True:
        if i >= n:
            problems.append(("unterminated", n))
            break
        c = int(words[i])
        if c == 0:
            if i + 1 != n:
                problems.append(("trailing", i + 1))
            break
        k = abs(c)
        if i + 1 + k * per > n:
            problems.append(("overrun", i))
            break
        items = np.frombuffer(raw, dt, k, (i + 1) * 4)
        runs.append(Run(c, runlist.positive if c > 0 else runlist.negative, items, i))
        i += 1 + k * per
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
    """locate(block, record, inner) -> file offset of byte `inner` of that record; for the
    header, locate(None, field_name, 0). Uses the parsed offsets (or the canonical layout of a
    built document). `locate.dtype(block)` is the block's record dtype."""
    derived = _derive(grammar, coerce_blocks(grammar, doc.data))

    def locate(block, record, inner):
        if block is None:
            try:
                return _header_offset(grammar, record)
            except KeyError:
                return None
        b = grammar.block(block)
        arr = doc.data[block]
        return int(doc.data.get(b.offset, derived[b.offset])) + record * arr.dtype.itemsize + inner

    locate.dtype = lambda block: doc.data[block].dtype
    return locate


def coerce(grammar: BinaryGrammar, data: dict) -> dict:
    """Plain data (from JSON or a user) -> document data: blocks as structured arrays."""
    return {**data, **coerce_blocks(grammar, data)}


def complete(grammar: BinaryGrammar, doc: Document) -> Document:
    """The document with every missing derived field filled in as build would write it (so
    rules can run on a document built in Python, before it is written). A parsed document
    keeps the values its file holds."""
    blocks = coerce_blocks(grammar, doc.data)
    values = {**grammar.magic_fields(), **grammar.expected_fields(), **_derive(grammar, blocks),
              **doc.data, **blocks}
    return Document(doc.format, values, dict(doc.meta))
