"""Nested records on the binary engine: a file that is a tree of named records, each a
fixed head (its end offset, how many values it holds, their size in bytes, its name's
length), its name, its values (each a one-byte type code and a payload), and optionally a
list of child records closed by a null record (a head of zeros). The top-level list starts
after the file header and is closed the same way; a footer follows it and a fixed tail ends
the file.

A grammar declares it all in construct (`NestedGrammar`): the header, one record head per
range of versions (the version field picks the width), the payload of every type code (a
fixed field, a length-prefixed byte string, or a `Packed` array), the footer and the tail.
The engine compiles the declarations once into `struct` formats, in the byte order a header
field selects (fields after it are read in that order).

The document: the header's fields (magic left out), the top-level records under `RECORDS`
and the footer's fields. A record is a dict: its name (`NAME`, text, latin-1 so every byte
is kept), its values (`VALUES`, a list of [type code, value] or, for an array,
[type code, numpy array, encoding]) and its children (`CHILDREN`, a list, or None when the
record has no child list at all, which is not the same as an empty one: the null record is
written for the empty list only). Arrays are numpy, decoded with `frombuffer`; deflated ones
are inflated with the output bounded by the declared element count.

Derived, never typed: end offsets, value counts, value-list sizes, name lengths, array
counts and sizes, the tail's version and the footer padding. Lossless: a parsed document's
arrays are read-only, and an array that is still the object parse made is written back with
the bytes it was read from (its deflated stream, or whatever a broken one held); a value-list
size that lied is written as it was while the values keep their size; the bytes between the
footer and the tail are kept. Edit a record and its canonical bytes are written.

Problems: an unreadable stream (truncated, a record ending outside the file or its parent,
nesting past `max_depth`, an unknown type code) raises ParseError with the grammar's code and
the byte offset; readable damage (a stream that does not inflate, array lengths that
disagree, a value-list size that lies, a footer or tail that is not what it should be) is a
finding at its offset. The codes are the grammar's (`NestedCodes`), so they carry its names.
"""

from __future__ import annotations

import os
import re
import struct
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from itertools import accumulate
from typing import Any

import construct as cs
import numpy as np

from modelgram.runtime.binary import Expect
from modelgram.runtime.catalogue import Code
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, ParseError

NAME, VALUES, CHILDREN, RECORDS = "name", "values", "children", "records"


# ---------------------------------------------------------------------------------------------
# grammar vocabulary

@dataclass(frozen=True)
class Packed:
    """An array value of `element`s: the grammar's `array_head` (element count, encoding,
    byte size), then that many bytes, raw or (encoding `deflated`) a zlib stream."""

    element: cs.Construct
    values: tuple[int, int] | None = None   # the elements' meaningful range (bools: 0, 1);
                                            # others are read, and the rules report them


@dataclass(frozen=True)
class NestedCodes:
    """The grammar's codes for what the engine finds (see the module docstring)."""

    truncated: Code          # fatal: the file ends inside a record or list
    outside: Code            # fatal: a record ends outside its parent, or before its own data
    depth: Code              # fatal: nesting deeper than max_depth
    type_code: Code          # fatal: a value of an unknown type code
    inflate: Code            # a deflated array that does not inflate
    array_length: Code       # an array's bytes do not hold its declared element count
    encoding: Code           # an array encoding the grammar does not know
    values_size: Code        # a record's value-list size is not its values' size
    footer: Code             # the footer or tail is missing or short
    tail: Code               # a tail field that is not what it must be
    padding: Code            # bytes between footer and tail that are not zeros
    tail_version: Code       # the tail's version is not the header's

    def all(self) -> tuple[Code, ...]:
        return tuple(getattr(self, f) for f in self.__dataclass_fields__)


@dataclass(frozen=True)
class NestedGrammar:
    name: str
    header: cs.Struct
    version: str                              # header field that picks the record head
    heads: tuple[tuple[int, cs.Struct], ...]  # (first version, record head), ascending
    end: str                                  # head fields: absolute end offset,
    count: str                                # number of values,
    size: str                                 # bytes of the values,
    name_length: str                          # bytes of the name (the name follows the head)
    values: dict                              # type code -> construct or Packed
    array_head: cs.Struct
    array_count: str
    array_encoding: str
    array_size: str
    codes: NestedCodes
    deflated: int = 1                         # the encoding value of a zlib stream
    order: str | None = None                  # header field: nonzero = big-endian after it
    footer: cs.Struct | None = None           # right after the top-level list
    tail: cs.Struct | None = None             # the file's last bytes
    tail_version: str | None = None           # tail field repeating the header's version
    padding: tuple[int, int] = (16, 0)        # canonical zeros: up to a multiple of [0], + [1]
    max_depth: int = 32
    versions: tuple[int, ...] = ()            # the versions files are known in, ascending
    doc: str = ""

    def derived_fields(self) -> set[str]:
        """None of the data's fields is derived: counts, sizes and offsets are not in it."""
        return set()

    def chains(self) -> tuple:
        return ()

    def magic(self) -> bytes | None:
        first = self.header.subcons[0].subcon
        return first.value if isinstance(first, cs.Const) else None


# ---------------------------------------------------------------------------------------------
# construct -> struct formats

def _unwrap(con):
    while isinstance(con, cs.Renamed):
        con = con.subcon
    return con


def _expected(con):
    """The one allowed value of an Expect or Const field, else None."""
    con = _unwrap(con)
    if isinstance(con, cs.Const):
        return con.value
    return con.value if isinstance(con, Expect) else None


def _format(con) -> str:
    """The struct code of a fixed field (without byte order)."""
    con = _unwrap(con)
    if isinstance(con, (cs.Const, cs.Subconstruct)) and not isinstance(con, cs.FormatField) \
            and not isinstance(con, cs.Bytes):
        return _format(con.subcon)
    if isinstance(con, cs.FormatField):
        return con.fmtstr.lstrip("<>=!")
    if isinstance(con, cs.Bytes) and isinstance(con.length, int):
        return f"{con.length}s"
    raise TypeError(f"{type(con).__name__} is not a fixed field of a nested-record grammar")


@dataclass
class _Fields:
    """A construct Struct of fixed fields as one struct.Struct in a byte order."""

    names: list[str]
    expected: dict[str, Any]
    packer: struct.Struct

    @classmethod
    def of(cls, con: cs.Struct, order: str) -> "_Fields":
        subcons = _unwrap(con).subcons
        return cls([sc.name for sc in subcons],
                   {sc.name: _expected(sc.subcon) for sc in subcons if _expected(sc.subcon) is not None},
                   struct.Struct(order + "".join(_format(sc.subcon) for sc in subcons)))

    def read(self, buf, pos: int) -> dict:
        return dict(zip(self.names, self.packer.unpack_from(buf, pos)))

    def _codes(self) -> list[str]:
        return re.findall(r"\d*[a-zA-Z?]", self.packer.format[1:])


def _element_dtype(con, order: str) -> np.dtype:
    code = _format(con)
    kind = code[-1]
    size = struct.calcsize("<" + code)
    if kind in "efd":
        return np.dtype(f"{order}f{size}")
    if kind in "bhilq":
        return np.dtype(f"{order}i{size}")
    return np.dtype(f"{order}u{size}")


@dataclass
class _Compiled:
    """A grammar's declarations in one byte order."""

    head_narrow: list[tuple[int, _Fields]]
    scalars: dict[str, struct.Struct]
    prefixed: dict[str, struct.Struct]
    arrays: dict[str, np.dtype]
    array_head: _Fields
    footer: _Fields | None
    tail: _Fields | None

    def head(self, version: int) -> _Fields:
        chosen = self.head_narrow[0][1]
        for first, fields in self.head_narrow:
            if version >= first:
                chosen = fields
        return chosen


_COMPILED: dict[tuple[int, str], _Compiled] = {}


def compiled(grammar: NestedGrammar, order: str) -> _Compiled:
    key = (id(grammar), order)
    if key not in _COMPILED:
        scalars, prefixed, arrays = {}, {}, {}
        for tag, con in grammar.values.items():
            if isinstance(con, Packed):
                arrays[tag] = _element_dtype(con.element, order)
                continue
            con = _unwrap(con)
            if isinstance(con, cs.Prefixed):
                prefixed[tag] = struct.Struct(order + _format(con.lengthfield))
            else:
                scalars[tag] = struct.Struct(order + _format(con))
        _COMPILED[key] = _Compiled(
            [(first, _Fields.of(h, order)) for first, h in grammar.heads], scalars, prefixed,
            arrays, _Fields.of(grammar.array_head, order),
            _Fields.of(grammar.footer, order) if grammar.footer is not None else None,
            _Fields.of(grammar.tail, order) if grammar.tail is not None else None)
    return _COMPILED[key]


def _header(grammar: NestedGrammar, buf: bytes) -> tuple[dict, str, int]:
    """The header's fields, the byte order of what follows, and the header's size. Fields up
    to the order flag read little-endian, the rest in the order it selects."""
    values, pos, order = {}, 0, "<"
    for sc in _unwrap(grammar.header).subcons:
        fmt = struct.Struct(order + _format(sc.subcon))
        if pos + fmt.size > len(buf):
            raise ParseError(f"{grammar.name} header needs {pos + fmt.size} bytes, the file has "
                             f"{len(buf)}", code=grammar.codes.truncated.code, offset=len(buf),
                             path=f"/{sc.name}")
        (value,) = fmt.unpack_from(buf, pos)
        want = _expected(sc.subcon)
        if isinstance(_unwrap(sc.subcon), cs.Const) and value != want:
            at = next((i for i, (a, b) in enumerate(zip(value, want)) if a != b), 0)
            raise ParseError(f"not a {grammar.name} file: {sc.name} is {value!r}, expected "
                             f"{want!r} (byte {pos + at} differs)", offset=pos + at,
                             path=f"/{sc.name}")
        values[sc.name] = value
        if sc.name == grammar.order:
            order = ">" if value else "<"
        pos += fmt.size
    return values, order, pos


# ---------------------------------------------------------------------------------------------
# parse

class _Reader:
    def __init__(self, grammar: NestedGrammar, buf: bytes, order: str, version: int,
                 keep: bool = True):
        self.g, self.buf, self.size = grammar, buf, len(buf)
        self.keep = keep                     # the bytes arrays were read from, to write back
        self.view = memoryview(buf)          # arrays are read from it without a copy
        self.c = compiled(grammar, order)
        self.head = self.c.head(version)
        self.order = order
        self.findings: list = []
        self.packed: dict[int, tuple[np.ndarray, memoryview]] = {}
        self.pins: dict[int, tuple[dict, int, int]] = {}
        self.bases: dict[str, int] = {}

    def fatal(self, code: Code, message: str, offset: int, path: str):
        raise ParseError(message, code=code.code, offset=max(0, min(offset, self.size)),
                         path=path or "/")

    def records(self, pos: int) -> tuple[list, int]:
        """The top-level list from `pos`; returns it and where its null record ends. One
        explicit stack, not recursion: a file nests as deep as max_depth allows.

        A record's end offset is checked where the reading gets there, as ufbx reads: its
        values and children are read within the bytes its parent and the file have, and the
        end must be where its child list ends. So the deepest problem is the one reported
        (nodes nested past max_depth whose ends also lie are refused for their depth)."""
        g, head, buf, size = self.g, self.head, self.buf, self.size
        hsize = head.packer.size
        i_end, i_count = head.names.index(g.end), head.names.index(g.count)
        i_size, i_name = head.names.index(g.size), head.names.index(g.name_length)
        unpack = head.packer.unpack_from
        top: list = []
        # frame: siblings, the parent's declared end, the bytes it may use (its end, its
        # parent's, the file's), depth, pointer prefix, the parent's head offset (None: top)
        stack = [(top, size, size, 1, f"/{RECORDS}", None)]
        while stack:
            siblings, declared, bound, depth, prefix, parent_at = stack[-1]
            path = f"{prefix}/{len(siblings)}"
            if pos + hsize > bound:
                self.beyond(bound, f"{path[1:]}: a record head needs bytes {pos}..{pos + hsize}",
                            pos, path)
            fields = unpack(buf, pos)
            if not any(fields):                      # the null record closes the list
                pos += hsize
                stack.pop()
                if parent_at is not None and pos != declared:
                    parent = prefix.rsplit("/", 1)[0]
                    outer = stack[-1][2]
                    why = f", past the file's end {size}" if declared > size else \
                        f", past its parent's end {outer}" if declared > outer else ""
                    self.fatal(g.codes.truncated if declared > size else g.codes.outside,
                               f"{parent[1:]}: its children end at {pos}, its {g.end} says "
                               f"{declared}{why}", parent_at, parent)
                continue
            end, n_values, n_bytes, n_name = fields[i_end], fields[i_count], fields[i_size], fields[i_name]
            start = pos
            pos += hsize
            if end < pos + n_name:
                self.fatal(g.codes.outside, f"{path[1:]}: {g.end} is {end}, before the end of "
                           f"its own head and name ({pos + n_name})", start, path)
            inner = min(end, bound)
            if pos + n_name > inner:
                self.beyond(inner, f"{path[1:]}: its name runs to {pos + n_name}", start, path)
            name = buf[pos:pos + n_name].decode("latin-1")
            pos += n_name
            values_at = pos
            values, pos = self.values(pos, inner, n_values, path)
            record = {NAME: name, VALUES: values, CHILDREN: None}
            if pos - values_at != n_bytes:
                self.findings.append(g.codes.values_size(
                    record=path[1:], declared=n_bytes, actual=pos - values_at, field=g.size,
                    path=path, offset=start + _field_start(head, g.size)))
                self.pins[id(record)] = (record, n_bytes, pos - values_at)
            siblings.append(record)
            self.bases[path] = start
            if pos < end:                              # a child list, closed by a null record
                if depth + 1 > g.max_depth:
                    self.fatal(g.codes.depth, f"{name!r} at depth {depth} (offset {start}) has "
                               f"children, which would nest {depth + 1} deep: over the limit of "
                               f"{g.max_depth}", start, path)
                record[CHILDREN] = []
                stack.append((record[CHILDREN], end, inner, depth + 1, f"{path}/{CHILDREN}", start))
        return top, pos

    def beyond(self, bound: int, what: str, at: int, path: str):
        """Fatal: reading needs bytes past `bound`, the file's end or a record's."""
        if bound >= self.size:
            self.fatal(self.g.codes.truncated, f"{what}, the file has {self.size}", at, path)
        self.fatal(self.g.codes.outside, f"{what}, past the end of its record at {bound}", at, path)

    def values(self, pos: int, end: int, n: int, path: str) -> tuple[list, int]:
        g, c, buf = self.g, self.c, self.buf
        out = []
        for k in range(n):
            if pos >= end:
                self.beyond(end, f"{path[1:]}/{VALUES}/{k}: value {k} of {n} would start at "
                            f"{pos}", pos, f"{path}/{VALUES}/{k}")
            tag = chr(buf[pos])
            at = pos
            pos += 1
            if tag in c.scalars:
                fmt = c.scalars[tag]
                self.fits(pos + fmt.size, end, at, path, k)
                (value,) = fmt.unpack_from(buf, pos)
                pos += fmt.size
                out.append([tag, value])
            elif tag in c.prefixed:
                fmt = c.prefixed[tag]
                self.fits(pos + fmt.size, end, at, path, k)
                (length,) = fmt.unpack_from(buf, pos)
                pos += fmt.size
                self.fits(pos + length, end, at, path, k)
                out.append([tag, buf[pos:pos + length]])
                pos += length
            elif tag in c.arrays:
                ah = c.array_head
                self.fits(pos + ah.packer.size, end, at, path, k)
                head = ah.read(buf, pos)
                pos += ah.packer.size
                nbytes = head[g.array_size]
                self.fits(pos + nbytes, end, at, path, k)
                out.append(self.array(tag, head, pos, nbytes, at, f"{path}/{VALUES}/{k}"))
                pos += nbytes
            else:
                self.fatal(g.codes.type_code, f"{path[1:]}/{VALUES}/{k}: type code "
                           f"{buf[at:at + 1]!r} is none of {''.join(g.values)}", at,
                           f"{path}/{VALUES}/{k}")
        return out, pos

    def fits(self, stop: int, end: int, at: int, path: str, k: int):
        if stop > end:
            self.beyond(end, f"{path[1:]}/{VALUES}/{k}: the value at {at} runs to {stop}", at,
                        f"{path}/{VALUES}/{k}")

    def array(self, tag: str, head: dict, pos: int, nbytes: int, at: int, path: str) -> list:
        g = self.g
        dt = self.c.arrays[tag]
        count, encoding = head[g.array_count], head[g.array_encoding]
        want = count * dt.itemsize
        raw = self.view[pos:pos + nbytes]       # a raw array is a view of the file's bytes
        broken = False
        data_at = at + 1 + self.c.array_head.packer.size
        count_at = at + 1 + _field_start(self.c.array_head, g.array_count)
        if encoding == 0:
            data = raw
            if nbytes != want:
                broken = True
                self.findings.append(g.codes.array_length(
                    value=path[1:], count=count, size=dt.itemsize, want=want,
                    actual=f"{nbytes} bytes", path=path, offset=count_at))
        elif encoding == g.deflated:
            data, problem = _inflate(raw, want)
            if problem is not None:
                broken = True
                self.findings.append(g.codes.inflate(
                    value=path[1:], reason=problem, path=path, offset=data_at))
            longer = isinstance(data, _Longer)
            if problem is None and (len(data) != want or longer):
                broken = True
                self.findings.append(g.codes.array_length(
                    value=path[1:], count=count, size=dt.itemsize, want=want,
                    actual="more" if longer else f"{len(data)} bytes", path=path,
                    offset=count_at))
                data = bytes(data[:want])
        else:
            broken, data = True, b""
            self.findings.append(g.codes.encoding(
                value=path[1:], encoding=encoding, path=path,
                offset=at + 1 + _field_start(self.c.array_head, g.array_encoding)))
        usable = len(data) // dt.itemsize * dt.itemsize
        array = np.frombuffer(data, dt, usable // dt.itemsize)
        array.setflags(write=False)             # parsed arrays are read-only (an edit is new)
        if (broken or encoding != 0) and self.keep:
            # the bytes it was read from, written back while it is unchanged (a view of the
            # file's: no copy of every deflated stream)
            self.packed[id(array)] = (array, self.view[at + 1:pos + nbytes])
        return [tag, array, encoding]


class _Longer(bytes):
    """Inflated bytes of a stream that holds more than was asked for."""


_INFLATE_CHUNK = 1 << 20          # compressed bytes fed at a time
_DEFLATE_RATIO = 1032             # deflate's largest expansion (258 bytes from 2 bits)


def _inflate(raw, want: int) -> tuple[bytes | bytearray, str | None]:
    """At most `want` bytes of the zlib stream `raw` (the output bounded by the declared
    size, whatever the stream would give), as a _Longer when the stream holds more; and what
    is wrong with the stream, or None. Inflated into one buffer of the declared size, the
    stream fed a megabyte at a time (zlib's own output buffer would grow to twice the array
    on the way)."""
    inflater = zlib.decompressobj()
    view = memoryview(raw)
    got, fed, n = 0, 0, len(raw)
    # deflate expands 1032 times at most: a count that lies allocates no more than that
    want = min(want, _DEFLATE_RATIO * n + 1024)
    out = bytearray(want)
    try:
        while fed < n and got < want and not inflater.eof:
            piece = inflater.decompress(view[fed:fed + _INFLATE_CHUNK], want - got)
            fed = min(fed + _INFLATE_CHUNK, n)
            out[got:got + len(piece)] = piece
            got += len(piece)
            if inflater.unconsumed_tail:     # the bound is reached inside this piece
                break
        unfed = n - fed
        extra = b""
        if not inflater.eof:                # what is left: its end marker, or more data
            rest = bytes(inflater.unconsumed_tail) + bytes(view[fed:])
            unfed = 0
            extra = inflater.decompress(rest, 1)
    except zlib.error as e:
        return b"", str(e)
    data = out if got == want else bytes(out[:got])
    if extra:
        return _Longer(data), None
    if not inflater.eof:
        return data, "the stream ends before its end marker"
    after = len(inflater.unused_data) + unfed
    if after:
        return data, f"{after} bytes follow the stream's end"
    return data, None


def _field_start(fields: _Fields, name: str) -> int:
    codes = fields._codes()
    i = fields.names.index(name)
    return struct.calcsize("<" + "".join(codes[:i]))


def parse_for_scene(grammar: NestedGrammar, data: bytes | bytearray | memoryview,
                    fmt_id: str) -> Document:
    """`parse`, for a scene mapping only: the bytes of deflated and broken arrays are not
    kept (no view of the file outlives the read but the raw arrays'), so the document is not
    written back byte for byte."""
    doc = parse(grammar, data, fmt_id, keep=False)
    doc.meta["scene_only"] = True
    return doc


def parse(grammar: NestedGrammar, data: bytes | bytearray | memoryview, fmt_id: str,
          keep: bool = True) -> Document:
    buf = bytes(data)
    header, order, pos = _header(grammar, buf)
    findings = []
    for sc in _unwrap(grammar.header).subcons:
        want = _expected(sc.subcon)
        if want is not None and not isinstance(_unwrap(sc.subcon), cs.Const) and header[sc.name] != want:
            findings.append(grammar.codes.tail(field=sc.name, value=header[sc.name],
                                               expected=want, path=f"/{sc.name}",
                                               offset=_header_offset(grammar, sc.name)))
    reader = _Reader(grammar, buf, order, header[grammar.version], keep)
    top, pos = reader.records(pos)
    values = {k: v for k, v in header.items()
              if not isinstance(_unwrap(_subcon_or_none(grammar.header, k)), cs.Const)}
    values[RECORDS] = top
    between = _footer(grammar, reader, header, values, pos)
    doc = Document(fmt_id, values)
    doc.meta.update(size=len(buf), findings=findings + reader.findings, bases=reader.bases,
                    packed=reader.packed, record_pins=reader.pins, between=between,
                    records_end=pos)
    return doc


def _header_offset(grammar: NestedGrammar, name: str) -> int:
    pos = 0
    for sc in _unwrap(grammar.header).subcons:
        if sc.name == name:
            return pos
        pos += struct.calcsize("<" + _format(sc.subcon))
    raise KeyError(name)


def _footer(grammar, reader: _Reader, header: dict, values: dict, pos: int):
    """Read the footer after the list and the tail at the file's end into `values`; returns
    the bytes between them (None: canonical zeros) and records findings."""
    c, g, buf, size = reader.c, grammar, reader.buf, reader.size
    if c.footer is None:
        return buf[pos:] or None
    need = c.footer.packer.size + (c.tail.packer.size if c.tail else 0)
    if size - pos < need:
        reader.findings.append(g.codes.footer(
            size=size - pos, need=need, path="/", offset=pos))
        for name in c.footer.names:
            values[name] = None
        return buf[pos:]
    values.update(c.footer.read(buf, pos))
    after = pos + c.footer.packer.size
    if c.tail is None:
        return buf[after:] or None
    tail_at = size - c.tail.packer.size
    tail = c.tail.read(buf, tail_at)
    between = buf[after:tail_at]
    for name in c.tail.names:
        want = header[g.version] if name == g.tail_version else c.tail.expected.get(name)
        if want is not None and tail[name] != want:
            reader.findings.append((g.codes.tail_version if name == g.tail_version else g.codes.tail)(field=name, value=_shown(tail[name]),
                                                expected=_shown(want), path=f"/{name}",
                                                offset=tail_at + _field_start(c.tail, name)))
    if any(between):
        first = next(i for i, b in enumerate(between) if b)
        reader.findings.append(g.codes.padding(size=len(between), start=after,
                                               first=after + first, path="/", offset=after + first))
    canonical = bytes(_padding(g, after)) + c.tail.packer.pack(
        *[header[g.version] if n == g.tail_version else c.tail.expected.get(n, tail[n])
          for n in c.tail.names])
    return None if between + buf[tail_at:] == canonical else buf[after:]


def _shown(value):
    if isinstance(value, bytes) and len(value) > 16:
        return f"{len(value)} bytes ({sum(1 for b in value if b)} not zero)"
    return value


def _padding(grammar: NestedGrammar, at: int) -> bytes:
    unit, extra = grammar.padding
    return b"\0" * ((-at) % unit + extra)


# ---------------------------------------------------------------------------------------------
# build

def build(grammar: NestedGrammar, doc: Document) -> bytes:
    return b"".join(build_pieces(grammar, doc))


def build_pieces(grammar: NestedGrammar, doc: Document) -> list:
    """The file as its pieces (bytes-like, in order; joined, `build`'s bytes), for writing
    without joining them: its pieces (heads, names, values, array payloads: byte views of the numpy
    arrays, not copies) gathered in one list, the large arrays deflated on every core once
    the walk has found them (`_Deflater`), the heads' offsets and sizes then computed from
    the pieces' lengths (`_Pieces`). Arrays are deflated by the
    document's `meta["deflate"]` (data -> a zlib stream), else by `zlib_level_1`."""
    data = doc.data         # not coerced: the records must stay the objects parse made
    order = ">" if grammar.order and data.get(grammar.order) else "<"
    c = compiled(grammar, order)
    packed = doc.meta.get("packed", {})
    pins = doc.meta.get("record_pins", {})
    out = bytearray()
    _build_header(grammar, data, out)
    version = data[grammar.version]
    head = c.head(version)
    pieces, deflater = _Pieces([bytes(out)]), _Deflater(doc.meta.get("deflate") or zlib_level_1)
    _build_records(grammar, c, head, data[RECORDS], pieces, packed, pins, deflater)
    deflater.run()
    length = pieces.resolve(grammar, c, head)
    tail = bytearray()
    _build_footer(grammar, c, data, tail, doc.meta.get("between"), length)
    pieces.parts.append(tail)
    return pieces.parts


DEFLATE_APART = 1 << 16     # bytes: arrays above it are deflated in worker threads


def zlib_level_1(data) -> bytes:
    """zlib's level 1: the streams of nearly every deflated array in the corpus (Blender's
    and the SDK's), so a parsed document's edited arrays deflate to the bytes a file of
    theirs would hold. The default."""
    return zlib.compress(data, 1)


def isal_level_2(data) -> bytes:
    """ISA-L's level 2 (the PyPI package isal): zlib streams of about zlib level 1's size,
    four to ten times faster; for documents written from scratch. zlib's level 1 where it
    cannot be imported."""
    try:
        from isal import isal_zlib
    except ImportError:             # pragma: no cover - isal is a dependency
        return zlib_level_1(data)
    return isal_zlib.compress(data, 2)


class _Deflater:
    """zlib streams of arrays (by `deflate`). Small ones at once (a thread costs more than
    they do); the large ones once the walk has found them all, the largest first, by this
    thread and a helper thread for each other core this process may run on (zlib releases
    the GIL). Each is one stream of the array, so the bytes are those of deflating in
    turn."""

    def __init__(self, deflate):
        self.deflate = deflate
        self.jobs: list[_Deflation] = []

    def __call__(self, arr: np.ndarray):
        """The stream's bytes, or a job whose `raw` they are once `run` returns."""
        if arr.nbytes <= DEFLATE_APART:
            return self.deflate(arr)
        job = _Deflation(arr)
        self.jobs.append(job)
        return job

    def run(self) -> None:
        todo = sorted(self.jobs, key=lambda j: j.arr.nbytes)     # pop() takes the largest
        deflate = self.deflate

        def drain():
            while todo:
                try:
                    job = todo.pop()
                except IndexError:          # another thread took the last one
                    return
                job.raw = deflate(job.arr)
        try:
            cores = len(os.sched_getaffinity(0))
        except AttributeError:              # pragma: no cover - not Linux
            cores = os.cpu_count() or 1
        helpers = min(cores, len(todo)) - 1
        if helpers < 1:
            drain()
            return
        with ThreadPoolExecutor(helpers) as pool:
            started = [pool.submit(drain) for _ in range(helpers)]
            drain()
            for done in started:
                done.result()


class _Deflation:
    def __init__(self, arr: np.ndarray):
        self.arr, self.raw = arr, None


class _Pieces:
    """The file's pieces in order, each bytes-like with its length in bytes; a record's head
    (with its name) and a deflated array's head are zeros of their size until every length
    is known, a large deflated stream a `_Deflation` until it has run."""

    def __init__(self, parts: list):
        self.parts = parts
        self.records: list[list] = []   # [head piece, values from, values to, end, count,
                                        #  name, pin, path]
        self.arrays: list[tuple] = []   # (head piece, tag, count, path)

    def resolve(self, g, c: _Compiled, head: _Fields) -> int:
        """Pack every placeholder head (the deflated streams are in); the pieces' length."""
        parts = self.parts
        array_head = c.array_head.packer.pack
        arrange = _arrangement(c.array_head.names, g.array_count, g.array_encoding, g.array_size)
        for at, tag, count, path in self.arrays:
            raw = parts[at + 1]
            if isinstance(raw, _Deflation):
                raw = parts[at + 1] = raw.raw
            try:
                parts[at] = tag + array_head(*arrange(count, g.deflated, len(raw)))
            except struct.error as e:
                raise BuildError(f"{path[1:]}: {e}", path=path) from None
        pos = list(accumulate(map(len, parts), initial=0))
        pack = head.packer.pack
        arrange = _arrangement(head.names, g.end, g.count, g.size, g.name_length)
        for at, first, last, end, count, raw_name, pin, path in self.records:
            size = pos[last] - pos[first]
            declared = pin[1] if pin is not None and pin[2] == size else size
            try:
                parts[at] = pack(*arrange(pos[end], count, declared, len(raw_name))) + raw_name
            except struct.error as e:
                raise BuildError(f"{path[1:]}: {e}", path=path) from None
        return pos[-1]


def _arrangement(names: list[str], *given: str):
    """A function of the `given` fields' values (in that order) giving every field's value in
    `names`' order, 0 for the others."""
    if list(names) == list(given):
        return lambda *values: values
    where = [given.index(n) if n in given else None for n in names]
    return lambda *values: [0 if k is None else values[k] for k in where]


def _build_header(grammar, data, out):
    order = "<"
    for sc in _unwrap(grammar.header).subcons:
        value = data.get(sc.name)
        if value is None:
            value = _expected(sc.subcon)
        if value is None:
            raise BuildError(f"{grammar.name}: header field {sc.name} missing", path=f"/{sc.name}")
        try:
            out += struct.pack(order + _format(sc.subcon), value)
        except struct.error as e:
            raise BuildError(f"header field {sc.name}: {e}", path=f"/{sc.name}") from None
        if sc.name == grammar.order:
            order = ">" if value else "<"


def _build_records(grammar, c: _Compiled, head: _Fields, top: list, pieces: _Pieces,
                   packed: dict, pins: dict, deflater: _Deflater):
    g = grammar
    null = bytes(head.packer.size)
    parts, records = pieces.parts, pieces.records
    add = parts.append
    # frame: (siblings, next index, pointer prefix, the parent's entry in records or None)
    stack = [(top, 0, f"/{RECORDS}", None)]
    while stack:
        siblings, i, prefix, parent = stack[-1]
        if i == len(siblings):
            stack.pop()
            add(null)
            if parent is not None:
                parent[3] = len(parts)
            continue
        stack[-1] = (siblings, i + 1, prefix, parent)
        record = siblings[i]
        path = f"{prefix}/{i}"
        try:
            name = record[NAME]
            raw_name = name.encode("latin-1") if isinstance(name, str) else bytes(name)
            values = record.get(VALUES) or []
            children = record.get(CHILDREN)
        except (AttributeError, KeyError, TypeError, UnicodeEncodeError) as e:
            raise BuildError(f"{path[1:]}: not a record ({e})", path=path) from None
        at = len(parts)
        add(null + raw_name)
        for k, value in enumerate(values):
            _build_value(g, c, value, pieces, packed, path, k, deflater)
        pin = pins.get(id(record))
        entry = [at, at + 1, len(parts), len(parts), len(values), raw_name,
                 pin if pin is not None and pin[0] is record else None, path]
        records.append(entry)
        if children is not None:
            if not isinstance(children, list):
                raise BuildError(f"{path[1:]}/{CHILDREN} must be a list or None", path=path)
            stack.append((children, 0, f"{path}/{CHILDREN}", entry))


def _build_value(g, c: _Compiled, value, pieces: _Pieces, packed: dict, record: str, k: int,
                 deflater: _Deflater):
    """Value `k` of the record at pointer `record` onto the pieces."""
    add = pieces.parts.append
    try:
        tag, payload = value[0], value[1]
        if not isinstance(tag, str):
            raise TypeError
    except (TypeError, IndexError, KeyError):
        path = f"{record}/{VALUES}/{k}"
        raise BuildError(f"{path[1:]}: a value is [type code, value], not {value!r}", path=path) from None
    code = tag.encode("latin-1")
    try:
        if tag in c.scalars:
            fmt = c.scalars[tag]
            if isinstance(payload, str):
                payload = payload.encode("latin-1")
            if fmt.format.endswith("s") and len(payload) != fmt.size:    # struct would cut it
                path = f"{record}/{VALUES}/{k}"
                raise BuildError(f"{path[1:]}: a {tag!r} value is {fmt.size} byte(s), not "
                                 f"{len(payload)} ({_shown_value(payload)})", path=path)
            add(code + fmt.pack(payload))
        elif tag in c.prefixed:
            raw = payload.encode("utf-8") if isinstance(payload, str) else bytes(payload)
            add(code + c.prefixed[tag].pack(len(raw)) + raw)
        elif tag in c.arrays:
            kept = packed.get(id(payload))
            if kept is not None and kept[0] is payload:
                add(code)
                add(kept[1])
                return
            encoding = value[2] if len(value) > 2 else 0
            arr = np.ascontiguousarray(payload, dtype=c.arrays[tag]).reshape(-1)
            if encoding == g.deflated:
                pieces.arrays.append((len(pieces.parts), code, len(arr), f"{record}/{VALUES}/{k}"))
                add(bytes(1 + c.array_head.packer.size))
                add(deflater(arr))
                return
            if encoding != 0:
                path = f"{record}/{VALUES}/{k}"
                raise BuildError(f"{path[1:]}: encoding {encoding} is neither 0 nor {g.deflated}",
                                 path=path)
            fields = {g.array_count: len(arr), g.array_encoding: 0, g.array_size: arr.nbytes}
            add(code + c.array_head.packer.pack(*[fields[n] for n in c.array_head.names]))
            add(memoryview(arr).cast("B"))
        else:
            path = f"{record}/{VALUES}/{k}"
            raise BuildError(f"{path[1:]}: type code {tag!r} is none of {''.join(g.values)}",
                             path=path)
    except (struct.error, TypeError, ValueError, OverflowError) as e:
        path = f"{record}/{VALUES}/{k}"
        raise BuildError(f"{path[1:]}: {tag!r} value {_shown_value(payload)}: {e}", path=path) from None


def _shown_value(value) -> str:
    text = repr(value)
    return text if len(text) < 60 else text[:57] + "..."


def _build_footer(grammar, c: _Compiled, data: dict, out: bytearray, between, at: int):
    """The footer and tail after the records, which end at byte `at`."""
    if c.footer is None:
        if between:
            out += between
        return
    if any(data.get(n) is None for n in c.footer.names):
        if between:
            out += between
        return
    out += c.footer.packer.pack(*[data[n] for n in c.footer.names])
    if between is not None:
        out += between
        return
    if c.tail is None:
        return
    out += _padding(grammar, at + len(out))
    out += c.tail.packer.pack(*[data[grammar.version] if n == grammar.tail_version
                                else c.tail.expected.get(n, bytes(0)) for n in c.tail.names])


# ---------------------------------------------------------------------------------------------
# plain data, content, locations

def coerce(grammar: NestedGrammar, data: dict) -> dict:
    """Plain data (JSON) as parsed data: array values as numpy arrays of their type's dtype."""
    out = dict(data)
    order = ">" if grammar.order and data.get(grammar.order) else "<"
    c = compiled(grammar, order)
    out[RECORDS] = map_records(data.get(RECORDS) or [],
                               lambda r: [_coerce_value(c, v) for v in r.get(VALUES) or []])
    return out


def _coerce_value(c: _Compiled, value):
    if isinstance(value, (list, tuple)) and value and value[0] in c.arrays \
            and not isinstance(value[1], np.ndarray):
        try:
            arr = np.asarray(value[1], dtype=c.arrays[value[0]])
        except (TypeError, ValueError) as e:
            raise BuildError(f"a {value[0]!r} array: {e}") from None
        return [value[0], arr, *value[2:]]
    return value


def map_records(records: list, values) -> list:
    """A copy of the tree whose records' value lists are values(record) (explicit stack)."""
    top: list = []
    stack = [(records, top)]
    while stack:
        src, dst = stack.pop()
        for record in src:
            if not isinstance(record, dict):
                raise BuildError(f"a record must be a dict, not {type(record).__name__}")
            copy = dict(record)
            copy[VALUES] = values(record)
            children = record.get(CHILDREN)
            if children is not None:
                copy[CHILDREN] = []
                stack.append((children, copy[CHILDREN]))
            dst.append(copy)
    return top


def content(grammar: NestedGrammar, data: dict) -> dict:
    out = {sc.name: _expected(sc.subcon) for sc in _unwrap(grammar.header).subcons
           if _expected(sc.subcon) is not None and not isinstance(_unwrap(sc.subcon), cs.Const)}
    out.update({k: v for k, v in data.items()
                if not isinstance(_unwrap(_subcon_or_none(grammar.header, k)), cs.Const)})
    out[RECORDS] = coerce(grammar, data)[RECORDS]
    return out


def _subcon_or_none(con, name):
    for sc in _unwrap(con).subcons:
        if sc.name == name:
            return sc.subcon
    return None


def complete(grammar: NestedGrammar, doc: Document) -> Document:
    if "bases" in doc.meta:
        return doc
    return parse(grammar, build(grammar, doc), doc.format)


def locator(grammar: NestedGrammar, doc: Document):
    """locate(scope, ...) -> the file offset of the record at pointer `scope`
    ("/records/3/children/0"), or of a header field (scope "", record its name)."""
    if "bases" not in doc.meta:
        doc = parse(grammar, build(grammar, doc), doc.format)
    bases = doc.meta["bases"]

    def locate(scope, block=None, record=None, inner=None):
        if not scope and block is None and isinstance(record, str):
            try:
                return _header_offset(grammar, record)
            except KeyError:
                return None
        at = bases.get(scope)
        return None if at is None else at + (inner or 0)

    locate.dtype = lambda scope, block: None
    return locate


def walk(records: list):
    """(pointer, record) of every record, parents before children, in file order."""
    stack = [(f"/{RECORDS}", records, 0)]
    while stack:
        prefix, siblings, i = stack.pop()
        if i == len(siblings):
            continue
        stack.append((prefix, siblings, i + 1))
        record = siblings[i]
        path = f"{prefix}/{i}"
        yield path, record
        if record.get(CHILDREN):
            stack.append((f"{path}/{CHILDREN}", record[CHILDREN], 0))
