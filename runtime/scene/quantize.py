"""Vertex quantisation in both directions, format-independent: integer codes to float32
(dequantize, scale, lookup in a table of directions, latitude/longitude normals) and back
(packing into a per-shape box, snapping directions to a table, latitude/longitude codes), as
Quake's alias models and their descendants store vertices.

The decoders are written for speed: one pass per output component with `out=`, so numpy's
inner loop runs over whole columns and no full-size temporaries are made; `take` rather than
fancy indexing.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np


# -- codes -> float32 -----------------------------------------------------------------------------

PARALLEL_MIN = 1 << 20      # elements; below this a thread hand-off costs more than it saves
CHUNK = 1 << 18             # indices per take: a 2 MB temporary
_POOL = None


def _in_parallel(work, rows: int, size: int) -> None:
    """Run work(slice) over row ranges, on every core for large arrays: numpy releases the
    GIL inside ufuncs and take, so the parts really run at once."""
    global _POOL
    workers = os.cpu_count() or 1
    if size < PARALLEL_MIN or workers == 1 or rows < 2:
        work(slice(None))
        return
    if _POOL is None:
        _POOL = ThreadPoolExecutor(workers, thread_name_prefix="modelgram-quantize")
    bounds = np.linspace(0, rows, min(workers, rows) + 1).astype(int)
    list(_POOL.map(work, [slice(a, b) for a, b in zip(bounds, bounds[1:])]))


def dequantize(codes: np.ndarray, scale: np.ndarray, translate: np.ndarray) -> np.ndarray:
    """codes (frames, n, k) integers -> float32 `codes * scale + translate`, where scale and
    translate are per frame and component, (frames, k)."""
    out = np.empty(codes.shape, np.float32)
    if codes.ndim < 3:          # one frame: (n, k) with (k,) scale
        codes, scale, translate, view = codes[None], scale[None], translate[None], out[None]
    else:
        view = out

    def work(rows):
        for axis in range(codes.shape[-1]):
            column = view[rows, ..., axis]
            np.multiply(codes[rows, ..., axis], scale[rows, axis, None], out=column,
                        dtype=np.float32)
            np.add(column, translate[rows, axis, None], out=column)

    _in_parallel(work, len(codes), codes.size)
    return out


def lookup(table: np.ndarray, index: np.ndarray) -> np.ndarray:
    """table[index] for each index (any shape), indices past the table clamped to its last
    row (a validator reports them; a decoder must still return something)."""
    out = np.empty(index.shape + table.shape[1:], table.dtype)
    flat_index, flat_out = index.reshape(-1), out.reshape((-1,) + table.shape[1:])

    def work(rows):
        # in chunks: take converts indices to intp, a full-size temporary otherwise
        start, stop, _ = rows.indices(len(flat_index))
        for a in range(start, stop, CHUNK):
            b = min(a + CHUNK, stop)
            np.take(table, flat_index[a:b], axis=0, out=flat_out[a:b], mode="clip")

    _in_parallel(work, len(flat_index), flat_index.size)
    return out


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
    return lookup(_LATLONG, packed.astype(np.uint16, copy=False))


# -- float32 -> codes -----------------------------------------------------------------------------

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

    The encode scale is 255/360 but the decode step (`latlong_normals`) is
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
