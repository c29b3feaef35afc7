"""Keyframe sampling: a channel's keys read at other times, vectorised over the channel's
components (and, for rotations, over the times)."""

from __future__ import annotations

import numpy as np

from modelgram.runtime.scene.transforms import nlerp


def step_indices(key_times, times, tolerance: float = 1e-9) -> np.ndarray:
    """For each time, the last key at or before it (within `tolerance`); the first key before
    the first time."""
    kt = np.asarray(key_times, np.float64)
    at = np.searchsorted(kt, np.asarray(times, np.float64) + tolerance, side="right") - 1
    return np.clip(at, 0, len(kt) - 1)


def sample_linear(key_times, values, times, default) -> np.ndarray:
    """(len(times), k) float64 values linearly interpolated between keys (held beyond the
    ends); `default` (k,) at every time when the channel has no values."""
    if values is None or len(values) == 0:
        return np.broadcast_to(default, (len(times), len(default))).astype(np.float64)
    v = np.asarray(values, np.float64).reshape(len(values), -1)
    kt = np.asarray(key_times, np.float64)
    return np.stack([np.interp(times, kt, v[:, i]) for i in range(v.shape[1])], axis=1)


def sample_rotations(key_times, values, times, default, keys_as_given: bool = False) -> np.ndarray:
    """(len(times), 4) quaternions: nlerp between the neighbouring keys on the shorter arc
    (held beyond the ends); `default` when the channel has none. With `keys_as_given`, a time
    equal to a key's gives that key unnormalised."""
    if values is None or len(values) == 0:
        return np.broadcast_to(default, (len(times), 4)).astype(np.float64)
    q = np.asarray(values, np.float64).reshape(len(values), 4)
    kt = np.asarray(key_times, np.float64)
    if len(kt) == 1:
        return np.broadcast_to(q[0], (len(times), 4)).copy()
    hi = np.clip(np.searchsorted(kt, times, side="right"), 1, len(kt) - 1)
    lo = hi - 1
    span = kt[hi] - kt[lo]
    f = np.clip(np.divide(times - kt[lo], span, out=np.zeros_like(times), where=span > 0), 0, 1)
    out = nlerp(q[lo], q[hi], f[:, None])
    if keys_as_given:
        exact = np.searchsorted(kt, times)
        at_key = (exact < len(kt)) & (kt[np.minimum(exact, len(kt) - 1)] == times)
        out[at_key] = q[exact[at_key]]
    return out
