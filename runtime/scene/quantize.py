"""Format-independent quantisation: vertices packed into a per-shape box, directions snapped to
a table of unit vectors (Quake's alias models and their descendants)."""

from __future__ import annotations

import numpy as np


def pack_in_bounds(points: np.ndarray, levels: int = 255):
    """Pack (..., n, k) points into integer codes 0..levels within each shape's bounding box,
    the way id's qdata packs md2 frames: scale = (max - min) / levels and translate = min per
    axis (float32, as stored), code = floor((p - translate) / scale + 0.5) clamped to the range
    (so rounding never wraps 255.6 to 0). An axis of zero extent gets scale 0 and code 0.
    Returns (codes int64 (..., n, k), scale (..., k), translate (..., k))."""
    p = np.asarray(points, np.float32)
    translate = p.min(axis=-2)
    scale = (p.max(axis=-2) - translate) / np.float32(levels)
    step = np.where(scale > 0, scale, 1).astype(np.float64)[..., None, :]
    codes = np.floor((p - translate[..., None, :]) / step + 0.5)
    return np.clip(codes, 0, levels).astype(np.int64), scale, translate


def nearest_direction(vectors: np.ndarray, table: np.ndarray, chunk: int = 1 << 16) -> np.ndarray:
    """Index of the table entry with the largest dot product with each vector (qdata's choice of
    md2 light normal). Only the direction matters, so vectors need not be unit length; a zero
    vector gets entry 0. Works through `chunk` vectors at a time to bound memory."""
    v = np.asarray(vectors, np.float32)
    flat = v.reshape(-1, v.shape[-1])
    table = np.asarray(table, np.float32)
    out = np.empty(len(flat), np.int64)
    for lo in range(0, len(flat), chunk):
        out[lo:lo + chunk] = np.argmax(flat[lo:lo + chunk] @ table.T, axis=1)
    return out.reshape(v.shape[:-1])
