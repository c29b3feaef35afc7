"""Rotations, 4x4 transforms, joint hierarchies and axis conventions, shared by every format.

Matrices act on column vectors (the scene model's convention: translation in the last column);
quaternions are (x, y, z, w). Everything works on stacks: leading axes are batch axes.
"""

from __future__ import annotations

import heapq

import numpy as np

from modelgram.runtime.errors import BuildError


# -- quaternions ----------------------------------------------------------------------------------

def normalised(vectors: np.ndarray) -> np.ndarray:
    """Unit vectors (or quaternions) along the last axis; a zero vector stays zero."""
    v = np.asarray(vectors, np.float64)
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, length, out=np.zeros_like(v), where=length > 0)


def multiply_quaternions(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a * b (the rotation b, then a), broadcast over leading axes."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, np.float64), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, np.float64), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], -1)


def conjugate_quaternions(q: np.ndarray) -> np.ndarray:
    """(-x, -y, -z, w): the inverse rotation of a unit quaternion."""
    return np.asarray(q, np.float64) * np.array([-1, -1, -1, 1])


def rotate_vectors(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors (..., 3) turned by unit quaternions (..., 4): v + 2w (u x v) + 2 u x (u x v)."""
    q, v = np.asarray(q, np.float64), np.asarray(v, np.float64)
    u, w = q[..., :3], q[..., 3:]
    twice = 2 * np.cross(u, v)
    return v + w * twice + np.cross(u, twice)


def nlerp(a: np.ndarray, b: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Normalised linear interpolation from a to b by f (..., 1 or broadcastable), on the
    shorter arc (b negated where a . b < 0)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0, -b, b)
    out = a * (1 - f) + b * f
    out /= np.maximum(np.linalg.norm(out, axis=-1, keepdims=True), 1e-300)
    return out


def slerp(a: np.ndarray, b: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Spherical interpolation from unit a to unit b by f, on the shorter arc; nearly equal
    quaternions fall back to nlerp (the angle's sine would divide by ~0)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    f = np.asarray(f, np.float64)
    dot = np.sum(a * b, axis=-1, keepdims=True)
    b = np.where(dot < 0, -b, b)
    angle = np.arccos(np.clip(np.abs(dot), -1, 1))
    sine = np.sin(angle)
    close = sine < 1e-6
    safe = np.where(close, 1, sine)
    wa = np.where(close, 1 - f, np.sin((1 - f) * angle) / safe)
    wb = np.where(close, f, np.sin(f * angle) / safe)
    return normalised(wa * a + wb * b)


def quaternions_from_axis_angles(angle, axis) -> np.ndarray:
    """(angles in radians, axes) -> (n, 4) unit quaternions; a zero or NaN axis is no rotation."""
    angle = np.nan_to_num(np.asarray(angle, np.float64))
    axis = np.nan_to_num(np.asarray(axis, np.float64).reshape(-1, 3))
    length = np.linalg.norm(axis, axis=-1, keepdims=True)
    unit = np.divide(axis, length, out=np.zeros_like(axis), where=length > 0)
    half = angle.reshape(-1, 1) / 2
    q = np.concatenate([unit * np.sin(half), np.cos(half)], axis=-1)
    q[length[:, 0] == 0] = (0, 0, 0, 1)
    return q


def axis_angles_from_quaternions(quaternions) -> tuple[np.ndarray, np.ndarray]:
    """Quaternions (normalised here) -> (angles in radians, unit axes); no rotation is angle 0
    about x."""
    q = np.asarray(quaternions, np.float64).reshape(-1, 4)
    q = q / np.maximum(np.linalg.norm(q, axis=-1, keepdims=True), 1e-300)
    q = np.where(q[:, 3:] < 0, -q, q)
    s = np.linalg.norm(q[:, :3], axis=-1)
    angle = 2 * np.arctan2(s, q[:, 3])
    axis = np.divide(q[:, :3], s[:, None], out=np.tile([1.0, 0, 0], (len(q), 1)),
                     where=s[:, None] > 1e-12)
    return angle, axis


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


def singular(matrices) -> np.ndarray:
    """Which of the (..., n, n) matrices inv and solve cannot invert: not finite, or with a
    zero pivot (det 0, underflow included: such an inverse is garbage)."""
    m = np.asarray(matrices, np.float64)
    finite = np.isfinite(m).all(axis=(-2, -1))
    with np.errstate(all="ignore"):
        det = np.linalg.det(np.where(finite[..., None, None], m, np.eye(m.shape[-1])))
    return ~finite | (det == 0) | ~np.isfinite(det)


def rotations_and_scales(linear: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(..., 3, 3) linear parts L -> (rotations R, scales s) with L = R @ diag(s): R a proper
    rotation, s per axis (one negative for a mirror; 0 for a collapsed axis). Exact up to
    rounding when L's columns are orthogonal (any rotation times per-axis scales, collapsed
    axes included); otherwise R is the nearest rotation (polar decomposition) and the shear is
    dropped."""
    m = np.asarray(linear, np.float64)[..., :3, :3]
    # LAPACK's SVD fails on NaN and never returns on inf: a non-finite L gives NaN R and s
    finite = np.isfinite(m).all(axis=(-2, -1))[..., None, None]
    u, _, vt = np.linalg.svd(np.where(finite, m, np.eye(3)))
    q = u @ vt                                   # the orthogonal polar factor
    mirrored = np.linalg.det(q) < 0
    # A proper rotation: flip the direction of the smallest singular value if needed.
    flipped = u.copy()
    flipped[..., :, 2] *= np.where(mirrored, -1.0, 1.0)[..., None]
    r = flipped @ vt
    s = np.einsum("...ji,...ji->...i", r, m)
    # With that singular value tied (a mirror with equal scales: two or three), its direction
    # is any in the tied plane, not an axis, and R diag(s) misses L. Flipping the axis nearest
    # that direction instead is exact whenever L's columns are orthogonal.
    axis = np.argmax(np.abs(vt[..., 2, :]), axis=-1)
    sign = np.where(mirrored[..., None] & (np.arange(3) == axis[..., None]), -1.0, 1.0)
    r_axis = q * sign[..., None, :]
    s_axis = np.einsum("...ji,...ji->...i", r_axis, m)
    miss = np.abs(r * s[..., None, :] - m).max(axis=(-2, -1))
    miss_axis = np.abs(r_axis * s_axis[..., None, :] - m).max(axis=(-2, -1))
    better = (miss_axis < 0.5 * miss)[..., None]
    r = np.where(better[..., None], r_axis, r)
    s = np.where(better, s_axis, s)
    return np.where(finite, r, np.nan), np.where(finite[..., 0], s, np.nan)


# -- 4x4 transforms -------------------------------------------------------------------------------

def homogeneous(linear: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """(..., 3, 3) linear parts and (..., 3) translations -> (..., 4, 4) float64 transforms."""
    linear = np.asarray(linear)
    out = np.zeros(linear.shape[:-2] + (4, 4))
    out[..., :3, :3] = linear
    out[..., :3, 3] = translation
    out[..., 3, 3] = 1
    return out


def compose_transforms(translations, rotations, scales) -> np.ndarray:
    """(..., 4, 4) transforms T @ R @ S from (..., 3) translations, (..., 4) quaternions and
    (..., 3) per-axis scales."""
    return homogeneous(matrices_from_quaternions(rotations) * np.asarray(scales)[..., None, :],
                       translations)


def decompose_transforms(matrices: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(..., 4, 4) or (..., 3, 4) transforms -> translations (..., 3), quaternions (..., 4) and
    scales (..., 3), with linear = R @ diag(scales) (a mirror is one negative scale; shear is
    dropped)."""
    m = np.asarray(matrices, np.float64)
    rotation, scales = rotations_and_scales(m[..., :3, :3])
    return m[..., :3, 3], quaternions_from_matrices(rotation), scales


def transform_points(matrices: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(..., 3) points through (4, 4) (or broadcastable) transforms."""
    m, p = np.asarray(matrices, np.float64), np.asarray(points, np.float64)
    return np.einsum("...ij,...j->...i", m[..., :3, :3], p) + m[..., :3, 3]


# -- joint hierarchies ----------------------------------------------------------------------------

def parents_first(parents, bones: str = "/skeletons/0/bones") -> list[int]:
    """The joints in an order where each comes after its parent, and otherwise as listed: each
    next is the first-listed joint whose parent is placed, so a listing already parents first
    stays as it is, a joint listed before its parent moves to after it, and siblings keep their
    order. A BuildError at `bones` (the skeleton's bone list) when the parents form a cycle or
    point outside the list (the joints involved in the message)."""
    parents = np.asarray(parents, np.int64).reshape(-1)
    n = len(parents)
    if np.all(parents < np.arange(n)):           # parents first already (roots are negative)
        return list(range(n))
    children = [[] for _ in range(n)]
    for j, p in enumerate(parents.tolist()):
        if 0 <= p < n:
            children[p].append(j)
    ready = np.flatnonzero(parents < 0).tolist()     # ascending: a heap already
    order = []
    while ready:
        j = heapq.heappop(ready)
        order.append(j)
        for c in children[j]:
            heapq.heappush(ready, c)
    if len(order) < n:
        rest = np.setdiff1d(np.arange(n), order).tolist()
        raise BuildError(f"the skeleton's parents form a cycle or point outside it "
                         f"(bones {rest})", path=bones)
    return order


def depth_levels(parents, bones: str = "/skeletons/0/bones") -> list[list[int]]:
    """The joints by depth, each level as listed: the roots, then the joints whose parents are
    roots, and so on (a level's joints can be composed at once); parents_first's BuildError."""
    levels, placed = [], set()
    pending = list(range(len(parents)))
    while pending:
        rest = [j for j in pending if parents[j] >= 0 and parents[j] not in placed]
        ready = [j for j in pending if j not in rest]
        if not ready:
            raise BuildError(f"the skeleton's parents form a cycle or point outside it "
                             f"(bones {rest})", path=bones)
        levels.append(ready)
        placed.update(ready)
        pending = rest
    return levels


def acyclic(parents) -> list[int]:
    """Parents with every cycle cut: the joint that closes one becomes a root."""
    out = list(parents)
    for start in range(len(out)):
        seen, j = {start}, out[start]
        while j >= 0:
            if j in seen:
                out[start] = -1
                break
            seen.add(j)
            j = out[j]
    return out


def global_transforms(parents, local: np.ndarray, bones: str = "/skeletons/0/bones"
                      ) -> np.ndarray:
    """(..., J, 4, 4) joint transforms in model space from parent-relative ones: a root keeps
    its own, a child is parent @ local. One step per joint (parents first, any listing order;
    a cycle is parents_first's BuildError at `bones`), vectorised over the leading axes
    (frames)."""
    local = np.asarray(local, np.float64)
    out = np.empty_like(local)
    for j in parents_first(parents, bones):
        p = parents[j]
        out[..., j, :, :] = local[..., j, :, :] if p < 0 else \
            out[..., p, :, :] @ local[..., j, :, :]
    return out


def global_rigid_transforms(parents, rotations: np.ndarray, translations: np.ndarray,
                            bones: str = "/skeletons/0/bones") -> np.ndarray:
    """global_transforms for joints given as (..., J, 3, 3) rotations and (..., J, 3)
    translations, composed apart as Doom 3's idJointMat does (R = Rp @ R, t = Rp @ t + tp;
    the last bit of a translation can differ from the 4x4 product's)."""
    r, t = np.asarray(rotations, np.float64), np.asarray(translations, np.float64)
    mr, mt = np.empty_like(r), np.empty_like(t)
    for level in depth_levels(parents, bones):  # every joint of a depth at once: the same
        j = np.array(level, np.int64)            # products, joint by joint, as one at a time
        p = np.array([parents[k] for k in level], np.int64)
        root = p < 0
        if root.any():
            mr[..., j[root], :, :], mt[..., j[root], :] = r[..., j[root], :, :], t[..., j[root], :]
        j, p = j[~root], p[~root]
        if len(j):
            mr[..., j, :, :] = mr[..., p, :, :] @ r[..., j, :, :]
            mt[..., j, :] = np.einsum("...ij,...j->...i", mr[..., p, :, :], t[..., j, :]) \
                + mt[..., p, :]
    return homogeneous(mr, mt)


def local_transforms(parents, model: np.ndarray, inverse: bool = False,
                     bones: str = "/skeletons/0/bones") -> np.ndarray:
    """(..., J, 4, 4) parent-relative transforms of model-space ones: solve(parent, joint), or
    inv(parent) @ joint when `inverse` (the two differ in the last bits). A singular parent is
    a BuildError at its pointer under `bones` (the skeleton's bone list)."""
    model = np.asarray(model, np.float64)
    out = model.copy()
    for j, p in enumerate(parents):
        if p < 0:
            continue
        try:
            out[..., j, :, :] = np.linalg.inv(model[..., p, :, :]) @ model[..., j, :, :] \
                if inverse else np.linalg.solve(model[..., p, :, :], model[..., j, :, :])
        except np.linalg.LinAlgError:
            raise BuildError(f"bone {p}'s bind matrix is singular: bone {j}, its child, has no "
                             "transform relative to it", path=f"{bones}/{p}/bind_matrix") from None
    return out


# -- axis conventions and units -------------------------------------------------------------------

_UP = {"x": 0, "y": 1, "z": 2}


def axis_conversion(from_up: str = "z", to_up: str = "y", mirror: str | None = None) -> np.ndarray:
    """A 4x4 rotation that takes a right-handed frame with `from_up` up to one with `to_up` up
    (Z-up -> Y-up turns -90 degrees about x: +z goes to +y, +y to -z). `mirror` ("x", "y" or
    "z") then negates that axis, changing handedness (and every face's winding)."""
    a, b = _UP[from_up], _UP[to_up]
    m = np.eye(4)
    if a != b:              # the quarter turn in the a-b plane: a onto b, b onto -a
        m[:, a], m[:, b] = 0, 0
        m[b, a], m[a, b] = 1, -1
    if mirror is not None:
        m[_UP[mirror], :] *= -1
    return m


UNITS_IN_METRES = {"mm": 0.001, "cm": 0.01, "m": 1.0, "km": 1000.0, "in": 0.0254, "ft": 0.3048}


def unit_scale(from_unit: str, to_unit: str) -> float:
    """The factor that turns lengths in `from_unit` into `to_unit`."""
    return UNITS_IN_METRES[from_unit] / UNITS_IN_METRES[to_unit]
