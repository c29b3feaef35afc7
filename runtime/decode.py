"""Vectorised decoders that schemas use in their views (shared by every format).

Written for speed: one pass per output component with `out=`, so numpy's inner loop runs over
whole columns and no full-size temporaries are made; `take` rather than fancy indexing.
"""

from __future__ import annotations

import numpy as np


def dequantize(codes: np.ndarray, scale: np.ndarray, translate: np.ndarray) -> np.ndarray:
    """codes (frames, n, k) integers -> float32 `codes * scale + translate`, where scale and
    translate are per frame and component, (frames, k)."""
    out = np.empty(codes.shape, np.float32)
    for axis in range(codes.shape[-1]):
        column = out[..., axis]
        np.multiply(codes[..., axis], scale[..., axis, None], out=column, dtype=np.float32)
        np.add(column, translate[..., axis, None], out=column)
    return out


def lookup(table: np.ndarray, index: np.ndarray) -> np.ndarray:
    """table[index] for each index (any shape), indices past the table clamped to its last
    row (a validator reports them; a decoder must still return something)."""
    return np.take(table, index, axis=0, mode="clip")


def normalise_pixels(pixels: np.ndarray, size: int) -> np.ndarray:
    """Pixel coordinates -> 0..1 texture coordinates (float32)."""
    return np.divide(pixels, np.float32(size or 1), dtype=np.float32)
