"""OBJ's views: the document's v, vt and vn streams as arrays, its elements' corners resolved
to 0-based indices (absolute and relative), and its grouping statements. `doc.view(name)`
runs them; the scene mapping builds on them."""

from __future__ import annotations

import numpy as np

from modelgram.runtime.document import Document
from modelgram.runtime.lines import row_counts
from modelgram.schemas.obj.forms import present_slots

STREAMS = ("v", "vt", "vn")


def _stream(doc: Document, keyword: str, width: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """All records of `keyword` as one array, short ones padded with 0 (to `width` columns if
    given), and each record's own count of numbers."""
    parts = [np.asarray(it["values"], np.float64) for it in doc.data["statements"]
             if it.get("keyword") == keyword and "values" in it]
    parts = [p.reshape(len(p), -1) for p in parts]
    widest = max((p.shape[1] for p in parts), default=0)
    width = widest if width is None else width
    counts = np.concatenate([np.full(len(p), p.shape[1]) for p in parts]) if parts else np.zeros(0, int)
    if len(parts) == 1 and widest == width:
        return parts[0], counts
    out = np.zeros((int(sum(len(p) for p in parts)), width))
    at = 0
    for p in parts:
        k = min(width, p.shape[1])
        out[at:at + len(p), :k] = p[:, :k]
        at += len(p)
    return out, counts


def positions(doc):
    return _stream(doc, "v", 3)[0]


def colors(doc):
    """(n, 4) RGBA for `v x y z r g b [a]`, or ZBrush's `#MRGB` comments (AARRGGBB hex per
    vertex, in order, replacing the others, as ufbx reads them); NaN rows for vertices
    without; None when none has."""
    v, counts = _stream(doc, "v")
    mrgb = _mrgb(doc, len(v))
    if mrgb is not None:
        return mrgb
    if not (counts >= 6).any():
        return None
    out = np.full((len(v), 4), np.nan)
    has = counts >= 6
    out[has, :3] = v[has, 3:6]
    out[has, 3] = np.where(counts[has] >= 7, v[has, 6] if v.shape[1] > 6 else 1.0, 1.0)
    return out


def _mrgb(doc, n: int) -> np.ndarray | None:
    text = "".join(it.get("args", "")[5:].strip() for it in doc.data["statements"]
                   if it.get("keyword") == "#" and it.get("args", "").startswith("MRGB "))
    if not text or n == 0:
        return None
    digits = np.frombuffer(text[:len(text) // 8 * 8].encode("ascii", "replace"), np.uint8)
    value = np.full(len(digits), 255, np.int64)          # a non-hex digit spoils its group
    for lo, hi, base in ((48, 57, 0), (65, 70, 10), (97, 102, 10)):
        sel = (digits >= lo) & (digits <= hi)
        value[sel] = digits[sel] - lo + base
    groups = value.reshape(-1, 8)
    ok = (groups < 16).all(axis=1)
    argb = (groups[:, 0::2] * 16 + groups[:, 1::2]) / 255.0
    out = np.full((n, 4), np.nan)
    k = min(n, len(argb))
    rgba = argb[:k][:, [1, 2, 3, 0]]
    out[:k][ok[:k]] = rgba[ok[:k]]
    return out


def texcoords(doc):
    vt, counts = _stream(doc, "vt")
    return vt if len(vt) else np.zeros((0, 2))


def normals(doc):
    return _stream(doc, "vn", 3)[0]


def resolved(doc: Document, keyword: str = "f"):
    """Per element item: (statement index, sizes, (corners, 3) 0-based indices with -1 for an
    absent or invalid slot, per-corner present mask)."""
    counted = {s: row_counts(doc, s) for s in STREAMS}   # before each statement; the total last
    totals = {s: int(counted[s][-1]) for s in STREAMS}
    out = []
    for i, it in enumerate(doc.data["statements"]):
        if it.get("keyword") != keyword or "index" not in it:
            continue
        counts = {s: int(counted[s][i]) for s in STREAMS}
        index = np.asarray(it["index"]).reshape(-1, 3)
        present = present_slots(it)
        absolute = index.astype(np.int32) - 1         # 1-based -> 0-based, one pass
        for slot, stream in enumerate(STREAMS):
            col = absolute[:, slot]
            if not present[:, slot].any():
                col[:] = -1
                continue
            if len(col) and col.min() < -1:           # relative indices: from the end so far
                neg = col < -1
                col[neg] += counts[stream] + 1
                col[neg & (col < 0)] = -1
            if len(col) and (col.max() >= totals[stream] or not present[:, slot].all()):
                col[(col >= totals[stream]) | ~present[:, slot]] = -1
        out.append((i, np.asarray(it["sizes"]), absolute, present))
    return out


def faces(doc, keyword="f"):
    """(sizes, index): every `keyword` element's corner count and its corners' 0-based
    (v, vt, vn) indices, -1 where a slot is absent or invalid."""
    parts = resolved(doc, keyword)
    if not parts:
        return np.zeros(0, np.int64), np.zeros((0, 3), np.int64)
    if len(parts) == 1:                  # (a fresh array already: no copy)
        return parts[0][1], parts[0][2]
    return (np.concatenate([p[1] for p in parts]), np.concatenate([p[2] for p in parts]))


def groups(doc):
    """The grouping statements in order: (statement index, keyword, arguments)."""
    return [(i, it["keyword"], it.get("args", "")) for i, it in enumerate(doc.data["statements"])
            if it.get("keyword") in ("g", "o", "s", "usemtl", "mtllib")]


VIEWS = {"positions": positions, "texcoords": texcoords, "normals": normals, "colors": colors,
         "faces": faces, "groups": groups}
