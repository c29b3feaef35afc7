"""Vectorised decoders that schemas use in their views (shared by every format).

Written for speed: one pass per output component with `out=`, so numpy's inner loop runs over
whole columns and no full-size temporaries are made; `take` rather than fancy indexing.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np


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
        _POOL = ThreadPoolExecutor(workers, thread_name_prefix="modelgram-decode")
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


# -- rotations (tags, bones) ----------------------------------------------------------------------
# Matrices act on column vectors (the scene model's convention); quaternions are (x, y, z, w).

def quaternions_from_matrices(rotations: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices (or the upper-left 3x3 of 4x4 transforms) -> (..., 4) unit
    quaternions xyzw with w >= 0, float64. Each matrix uses the best-conditioned of the four
    standard formulas (the largest of 4x^2, 4y^2, 4z^2, 4w^2), so no branch divides by ~0."""
    r = np.asarray(rotations, np.float64)[..., :3, :3]
    r00, r01, r02 = r[..., 0, 0], r[..., 0, 1], r[..., 0, 2]
    r10, r11, r12 = r[..., 1, 0], r[..., 1, 1], r[..., 1, 2]
    r20, r21, r22 = r[..., 2, 0], r[..., 2, 1], r[..., 2, 2]
    # Row k is 4 * q_k * q: pick the row whose own component (4 q_k^2) is largest.
    rows = np.stack([
        np.stack([1 + r00 - r11 - r22, r01 + r10, r02 + r20, r21 - r12], -1),
        np.stack([r01 + r10, 1 - r00 + r11 - r22, r12 + r21, r02 - r20], -1),
        np.stack([r02 + r20, r12 + r21, 1 - r00 - r11 + r22, r10 - r01], -1),
        np.stack([r21 - r12, r02 - r20, r10 - r01, 1 + r00 + r11 + r22], -1)], -2)
    best = np.argmax(np.diagonal(rows, axis1=-2, axis2=-1), axis=-1)
    q = np.take_along_axis(rows, best[..., None, None], axis=-2)[..., 0, :]
    q /= np.maximum(np.linalg.norm(q, axis=-1, keepdims=True), 1e-300)   # a zero matrix stays 0
    return np.where(q[..., 3:] < 0, -q, q)


def matrices_from_quaternions(quaternions: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions xyzw (normalised here) -> (..., 3, 3) rotation matrices, float64."""
    q = np.asarray(quaternions, np.float64)
    q = q / np.maximum(np.linalg.norm(q, axis=-1, keepdims=True), 1e-300)
    x, y, z, w = (q[..., k] for k in range(4))
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def rotations_and_scales(linear: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(..., 3, 3) linear parts L -> (rotations R, scales s) with L = R @ diag(s): R a proper
    rotation, s per axis (one negative for a mirror; 0 for a collapsed axis). Exact up to
    rounding when L's columns are orthogonal (any rotation times per-axis scales, collapsed
    axes included); otherwise R is the nearest rotation (polar decomposition) and the shear is
    dropped."""
    m = np.asarray(linear, np.float64)[..., :3, :3]
    u, _, vt = np.linalg.svd(m)
    # A proper rotation: flip the direction of the smallest singular value if needed.
    sign = np.where(np.linalg.det(u @ vt) < 0, -1.0, 1.0)
    u = u.copy()
    u[..., :, 2] *= sign[..., None]
    r = u @ vt
    return r, np.einsum("...ji,...ji->...i", r, m)
