"""MDR's compressed bone frames (ioquake3 tr_local.h MC_* macros, MC_UnCompress): a 3x4 bone
matrix as twelve 16-bit codes, the translation in steps of 1/64 and the rotation entries in
steps of 1/32766, each offset by 32768."""

from __future__ import annotations

import numpy as np

from modelgram.runtime.errors import LimitError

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
    """The inverse of uncompress_bones: (..., 3, 4) matrices -> (..., 12) uint16 codes, rounded
    to the nearest in the matrices' own float precision. A value outside the 16-bit range is a
    LimitError, not a silent clamp."""
    m = np.asarray(matrices)
    if not np.issubdtype(m.dtype, np.floating):
        m = m.astype(np.float64)
    t = m[..., :, 3] / MC_SCALE_TRANSLATION
    r = m[..., :, :3].reshape(m.shape[:-2] + (9,)) / MC_SCALE_ROTATION
    codes = np.rint(np.concatenate([t, r], axis=-1)) + 32768
    if np.any(codes < 0) or np.any(codes > 65535) or not np.all(np.isfinite(codes)):
        raise LimitError("MDR compressed frames hold translations in -512 .. 511.98 and rotation "
                         "entries in -1.00006 .. 1.00003; a bone matrix is outside",
                         path="/comp_frames")
    return codes.astype(np.uint16)
