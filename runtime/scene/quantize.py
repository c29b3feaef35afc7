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


_LATLONG_STEP = float(np.float32(255) / np.float32(360))   # C's `255.0f / 360.0f`


def latlong_codes(normals: np.ndarray) -> np.ndarray:
    """(..., 3) directions -> 16-bit packed normals (md3, MDS) exactly as id's `NormalToLatLong`
    (Quake III `common/mathlib.c`, used by q3data): azimuth `a = (int)(RAD2DEG(atan2(y, x)) *
    (255.0f / 360.0f)) & 0xFF` in the high byte, zenith `b = (int)(RAD2DEG(acos(z)) * ...) & 0xFF`
    in the low byte, in double precision with C's truncation toward zero (a negative azimuth
    wraps: -90 degrees is 193). x == y == 0 is a pole: 0 when z > 0, else 0x0080.

    The encode scale is 255/360 but the decode step (`runtime.decode.latlong_normals`) is
    360/256, so codes drift on a round trip: for zenith bytes 1..127, encode(decode(c)) has
    the zenith one lower and the azimuth one lower (azimuth 1..128) or one higher (129..255,
    where atan2 is negative and truncation rounds up). The function does not normalise
    (NormalToLatLong does not either); z is clipped to [-1, 1] where C's acos would give NaN."""
    n = np.asarray(normals, np.float64)
    x, y, z = n[..., 0], n[..., 1], n[..., 2]
    azimuth = np.trunc(np.arctan2(y, x) * 180.0 / np.pi * _LATLONG_STEP).astype(np.int64) & 0xFF
    zenith = np.trunc(np.arccos(np.clip(z, -1, 1)) * 180.0 / np.pi * _LATLONG_STEP) \
        .astype(np.int64) & 0xFF
    pole = (x == 0) & (y == 0)
    zenith = np.where(pole, np.where(z > 0, 0, 128), zenith)
    azimuth = np.where(pole, 0, azimuth)
    return (zenith | azimuth << 8).astype(np.uint16)
