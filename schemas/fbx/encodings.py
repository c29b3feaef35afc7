"""One node document, two encodings: the binary type codes of values read from ASCII (what
its spelling cannot tell), and the conversions between a binary and an ASCII document.

ASCII says 1 where binary says I (int32) or L (int64), 0.5 where it says F or D, and arrays
of integers or decimals where it says i / l / b / c or f / d. `ascii_types` gives the codes the
FBX SDK writes, from where a value stands (checked against every binary file of the corpus:
binary -> ASCII -> binary keeps every code):

- L: an object's id (the first value of a node under Objects; Document, RootNode, PoseNode's
  Node), a connection's ids (C), KTime values (a P or Property of type KTime, a 6.x Key's
  integers, Take LocalTime / ReferenceTime, TimeLineStart/StopTime); any integer beyond int32.
- I: every other integer (binary FBX's counts, flags and versions are int32), and a P's value
  of an integer type (int, bool, enum, ...) also where it is spelt as a decimal.
- F: a P's value of type Float; D: other decimals, and a P's number of any other type
  (the SDK writes doubles such as `0` without a point).
- arrays: KeyTime l, KeyValueFloat / KeyAttrDataFloat f, Hole b (bools), ImageData c
  (bytes); the SDK's integer arrays i; geometry's double arrays d also where every number
  is integral (`Normals: *3 {a: 0,0,1}`), and so are 6.x lists of such a name's numbers
  (`Normals: 0,0,1,...` are D scalars); others by their spelling.

Conversions (`to_ascii`, `to_binary`): binary names `Name\\x00\\x01Class` are ASCII's
`Class::Name`; raw (R) values are base64 strings in ASCII (as the SDK writes embedded media);
arrays keep their values, their encoding is binary's choice (zlib above 128 bytes, as
Blender does). The header's version goes along; the byte order and footer id are binary's.
"""

from __future__ import annotations

import base64
import re

import numpy as np

from modelgram.runtime.document import Document
from modelgram.runtime.keyed import LIST
from modelgram.runtime.nested import NAME, RECORDS, VALUES, map_records

INT32 = (-(1 << 31), (1 << 31) - 1)

# where integers are 64-bit: (parent, node) -> which values (None: every integer)
WIDE = {("Documents", "Document"): {0}, ("Document", "RootNode"): None,
        ("PoseNode", "Node"): None, ("Connections", "C"): {1, 2},
        ("Settings", "TimeLineStartTime"): None, ("Settings", "TimeLineStopTime"): None,
        ("Take", "LocalTime"): None, ("Take", "ReferenceTime"): None, ("Channel", "Key"): None}
OBJECTS = "Objects"                            # its children's first value is their id

# property nodes: the node, how many strings lead (name, type, [label,] flags), the type's index
PROPERTIES = {"P": (4, 1), "Property": (3, 1)}
INT_TYPES = {b"int", b"bool", b"enum", b"Integer", b"Bool", b"Visibility Inheritance",
             b"Action", b"Blob"}
WIDE_TYPES = {b"KTime", b"ULongLong"}
FLOAT32_TYPES = {b"Float"}

ARRAYS = {"KeyTime": "l", "KeyValueFloat": "f", "KeyAttrDataFloat": "f", "Hole": "b",
          "ImageData": "c"}
# float32 arrays the SDK prints as the integers of their bits (packed weights and velocities:
# 218434821 = 0x0D050D05, two 16-bit weights of 0.3333)
BITS = {"KeyAttrDataFloat"}
INT_ARRAYS = {"PolygonVertexIndex", "Edges", "Materials", "UVIndex", "NormalsIndex",
              "BinormalsIndex", "TangentsIndex", "ColorIndex", "Smoothing", "Visibility",
              "Indexes", "KeyAttrFlags", "KeyAttrRefCount", "TextureId", "PolygonGroup"}
DOUBLE_ARRAYS = {"Vertices", "Normals", "NormalsW", "Binormals", "BinormalsW", "Tangents",
                 "TangentsW", "UV", "Colors", "Weights", "Transform", "TransformLink",
                 "TransformAssociateModel", "Matrix", "FullWeights", "EdgeCrease",
                 "VertexCrease", "KnotVector", "KnotVectorU", "KnotVectorV", "Points",
                 "KeyValueDouble"}
DTYPES = {"i": "<i4", "l": "<i8", "d": "<f8", "f": "<f4", "b": "u1", "c": "u1"}
SCALARS = {"i": "I", "l": "L", "d": "D", "f": "F"}     # a 6.x list's numbers in binary
BLOBS = {"FileId", "Content", "BinaryData"}     # raw values, base64 strings in ASCII

_CLASS_NAME = re.compile(rb"^([A-Za-z][A-Za-z0-9_]*)::(.*)$", re.S)


def ascii_types(parent: str | None, name: str, values: list) -> list:
    """The values of node `name` (under `parent`) with the binary codes they stand for."""
    if name in PROPERTIES and len(values) > PROPERTIES[name][0]:
        lead, at = PROPERTIES[name]
        kind = values[at][1] if values[at][0] == "S" else b""
        code = "L" if kind in WIDE_TYPES else "I" if kind in INT_TYPES else \
            "F" if kind in FLOAT32_TYPES else "D"
        return values[:lead] + [[code, _as(code, v[1])] if v[0] in "LD" else v
                                for v in values[lead:]]
    wide = WIDE.get((parent, name), ())
    if name in DOUBLE_ARRAYS and values and all(v[0] in "LD" for v in values):
        return [["D", float(v[1])] for v in values]      # 6.x: a double array as scalars
    out = []
    for k, v in enumerate(values):
        code, value = v[0], v[1]
        if code == "L":
            is_wide = wide is None or k in wide or (parent == OBJECTS and k == 0) \
                or not INT32[0] <= value <= INT32[1]
            out.append(v if is_wide else ["I", value])
        elif isinstance(value, np.ndarray) and name in BITS and code in "il":
            bits = np.ascontiguousarray(value, "<i8").astype("<u4").view("<f4")  # two's complement
            bits.setflags(write=False)
            out.append(["f", bits, *v[2:]])
        elif isinstance(value, np.ndarray):
            out.append([_array_code(name, code), _array(value, _array_code(name, code)), *v[2:]])
        else:
            out.append(v)
    return out


def _as(code, value):
    """A number as the code holds it: a single float rounded to float32, as binary keeps it."""
    if code in "LI" and float(value).is_integer():
        return int(value)
    if code == "F":
        return float(np.float32(value))
    return float(value) if code == "D" else value


def ascii_spelling(name: str, value: list):
    """How the SDK writes a value it typed so: a BITS array as the integers of its bits."""
    if name in BITS and isinstance(value[1], np.ndarray) and value[1].dtype.kind == "f":
        return [value[0], value[1].astype("<f4").view("<i4"), *value[2:]]
    return None


def _array_code(name: str, code: str) -> str:
    if name in ARRAYS:
        return ARRAYS[name]
    if name in DOUBLE_ARRAYS:
        return "d"
    if name in INT_ARRAYS and code in "il":
        return "i" if code == "i" else "l"
    return code


def _array(values: np.ndarray, code: str) -> np.ndarray:
    out = np.ascontiguousarray(values, DTYPES[code])
    out.setflags(write=False)
    return out


# ---------------------------------------------------------------------------------------------
# conversions

def to_ascii(doc: Document) -> Document:
    """A binary document as an ASCII one (names `Class::Name`, raw values base64)."""
    def value(name, values):
        out = []
        for v in values:
            code, payload = v[0], v[1]
            if code == "S" and b"\x00\x01" in payload:
                head, _, cls = payload.partition(b"\x00\x01")
                payload = cls + b"::" + head
            elif code == "R":
                code, payload = "S", base64.b64encode(payload)
            elif isinstance(payload, np.ndarray):
                payload = payload.astype(payload.dtype.newbyteorder("<"), copy=False)
                out.append([code, payload])
                continue
            out.append([code, payload])
        return out
    return Document("fbx-ascii", {"version": doc["version"], RECORDS: map_records(doc[RECORDS], lambda r: value(r[NAME], r[VALUES]))})


def to_binary(doc: Document, *, big_endian: int = 0,
              footer_id: bytes = bytes.fromhex("fabcab09d0c8d466b176fb831cf7267e")) -> Document:
    """An ASCII document as a binary one (names `Name\\x00\\x01Class`, base64 strings of raw
    nodes as bytes, arrays deflated above 128 bytes). The footer id defaults to Blender's."""
    order = ">" if big_endian else "<"

    def value(name, values):
        out = []
        for v in values:
            code, payload = v[0], v[1]
            if code == "S" and name in BLOBS:
                try:
                    out.append(["R", base64.b64decode(payload, validate=False)])
                    continue
                except ValueError:
                    pass
            if code == "S":
                m = _CLASS_NAME.match(payload)
                if m:
                    payload = m.group(2) + b"\x00\x01" + m.group(1)
            if isinstance(payload, np.ndarray) and len(v) > 2 and v[2] == LIST:
                scalar = SCALARS.get(code, "D")       # 6.x: a list of numbers, scalars each
                out += [[scalar, x] for x in payload.tolist()]
                continue
            if isinstance(payload, np.ndarray):
                arr = np.ascontiguousarray(payload, np.dtype(DTYPES[code]).newbyteorder(order))
                out.append([code, arr, 1 if arr.nbytes > 128 else 0])
                continue
            out.append([code, payload])
        return out
    return Document("fbx", {"version": doc["version"], "big_endian": big_endian,
                            RECORDS: map_records(doc[RECORDS], lambda r: value(r[NAME], r[VALUES])),
                            "footer_id": footer_id})
