"""Documents as JSON (`modelgram dump` / `modelgram build`), losslessly.

Blocks of records become columns ({field: nested lists}), fixed-width byte strings become
latin-1 text (one character per byte, so nothing is lost), floats are written with repr
(exact for float32 and float64); an array holding a NaN JSON cannot spell (signed, with a
payload, signalling) goes as its bytes ({"$bits": hex, "dtype", "shape"}). The parsed layout (pinned offsets, unreferenced bytes) goes
in "layout", so dump -> build reproduces the original bytes of an odd file too.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError

LAYOUT_KEYS = ("pins", "gaps", "layout", "size")


def to_plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        if value.dtype.names:
            return {name: to_plain(value[name]) for name in value.dtype.names}
        if value.dtype.kind == "f" and _odd_nans(value):
            return {"$bits": np.ascontiguousarray(value).tobytes().hex(),
                    "dtype": value.dtype.str, "shape": list(value.shape)}
        if value.dtype.kind == "S":       # (an empty block keeps its shape: [[]] for (1, 0))
            return np.vectorize(lambda b: b.decode("latin-1"), otypes=[object])(value).tolist() \
                if value.size else np.empty(value.shape, object).tolist()
        return value.tolist()
    if isinstance(value, bytes):
        return {"$bytes": value.decode("latin-1")}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    return value


def _odd_nans(values: np.ndarray) -> bool:
    """NaNs JSON cannot keep: a sign, a payload or a signalling one (JSON has one NaN)."""
    nan = np.isnan(values)
    if not nan.any():
        return False
    bits = values[nan].view(f"u{values.itemsize}")
    return bool((bits != np.array(np.nan, values.dtype).view(f"u{values.itemsize}")).any())


def from_plain(value: Any) -> Any:
    if isinstance(value, dict):
        if set(value) == {"$bytes"}:
            return value["$bytes"].encode("latin-1")
        if set(value) == {"$bits", "dtype", "shape"}:    # floats with NaNs of their own
            return np.frombuffer(bytes.fromhex(value["$bits"]),
                                 np.dtype(value["dtype"])).reshape(value["shape"]).copy()
        return {k: from_plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [from_plain(v) for v in value]
    return value


def dump(doc: Document) -> dict:
    layout = {k: doc.meta[k] for k in LAYOUT_KEYS if k in doc.meta}
    if "text" in doc.meta:          # a text format keeps its source, to write it back as it was
        text = doc.meta["text"]
        if isinstance(text, bytes):     # a line grammar's text: kept as the file's own bytes
            from modelgram.runtime.textual import encode
            text = {"$bytes": encode(text, doc.meta.get("encoding", "utf-8")).decode("latin-1")}
        layout["source"] = text
    if "gaps" in layout:
        layout["gaps"] = [[start, raw.hex()] for start, raw in layout["gaps"]]
    return {"format": doc.format, "data": to_plain(doc.data), "layout": to_plain(layout)}


def dumps(doc: Document, indent: int | None = None) -> str:
    return json.dumps(dump(doc), indent=indent)


def load(obj: dict) -> Document:
    from modelgram.runtime import registry

    try:
        spec = registry.get(obj["format"])
        data = from_plain(obj["data"])
    except (KeyError, TypeError):
        raise BuildError("not a modelgram dump: it needs 'format' and 'data'") from None
    doc = Document(spec.id, spec.engine_module().coerce(spec.grammar, data))
    layout = obj.get("layout") or {}
    if "source" in layout:          # the spans of the source; unedited values write it back
        raw = from_plain(layout["source"])
        source = spec.parse(raw if isinstance(raw, bytes) else raw.encode(spec.grammar.encoding))
        doc.meta.update(source.meta)
    if "gaps" in layout:
        doc.meta["gaps"] = [(int(s), bytes.fromhex(h)) for s, h in layout["gaps"]]
    if "pins" in layout:
        doc.meta["pins"] = dict(layout["pins"])
    if "layout" in layout:
        doc.meta["layout"] = _tuples(layout["layout"])
    return doc


def _tuples(value):
    return tuple(_tuples(v) for v in value) if isinstance(value, list) else value


def loads(text: str) -> Document:
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as e:
        raise BuildError(f"invalid JSON: {e.msg}", line=e.lineno, column=e.colno) from None
    return load(obj)
