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


def scale(values: np.ndarray, factor: float) -> np.ndarray:
    """Fixed-point integers -> float32 (md3's xyz x 1/64)."""
    return np.multiply(values, np.float32(factor), dtype=np.float32)


_LATLONG: np.ndarray | None = None


def latlong_normals(packed: np.ndarray) -> np.ndarray:
    """md3/MDS packed normals -> unit float32 vectors. The low byte is the zenith, the high
    byte the azimuth, each in steps of 2*pi/256 (Quake III's tr_surface.c decode)."""
    global _LATLONG
    if _LATLONG is None:       # all 65536 codes, once: a decode is then one take
        step = 2 * np.pi / 256
        codes = np.arange(65536)
        azimuth, zenith = (codes >> 8 & 0xFF) * step, (codes & 0xFF) * step
        _LATLONG = np.stack([np.cos(azimuth) * np.sin(zenith), np.sin(azimuth) * np.sin(zenith),
                             np.cos(zenith)], axis=-1).astype(np.float32)
    return np.take(_LATLONG, packed.astype(np.uint16, copy=False), axis=0)


MC_SCALE_TRANSLATION = 1.0 / 64          # tr_local.h MC_SCALE_X/Y/Z
MC_SCALE_ROTATION = 1.0 / ((1 << 15) - 2)  # MC_SCALE_VECT


def uncompress_bones(comp: np.ndarray) -> np.ndarray:
    """MDR compressed bones (..., 12) uint16 -> (..., 3, 4) float32 matrices, as ioquake3's
    MC_UnCompress: c0..c2 the translation column, c3..c11 the rotation rows."""
    c = comp.astype(np.float32) - 32768
    out = np.empty(comp.shape[:-1] + (3, 4), np.float32)
    out[..., :, 3] = c[..., 0:3] * np.float32(MC_SCALE_TRANSLATION)
    out[..., :, :3] = c[..., 3:12].reshape(comp.shape[:-1] + (3, 3)) * np.float32(MC_SCALE_ROTATION)
    return out


def compress_bones(matrices: np.ndarray) -> np.ndarray:
    """The inverse of uncompress_bones, rounding to the nearest code (clamped to 16 bits)."""
    m = np.asarray(matrices, np.float64)
    t = m[..., :, 3] / MC_SCALE_TRANSLATION
    r = m[..., :, :3].reshape(m.shape[:-2] + (9,)) / MC_SCALE_ROTATION
    codes = np.concatenate([t, r], axis=-1) + 32768
    return np.clip(np.rint(codes), 0, 65535).astype(np.uint16)
