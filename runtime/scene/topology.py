"""Format-independent mesh topology: triangulation, welding, normals, tangents, texture
coordinates, triangle strips and fans.

Triangles are (m, 3) vertex ids; a triangle's front is where its corners run counter-clockwise.
Polygons are given as `sizes` (corners per polygon) and their corners in order, flat.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from modelgram.runtime.scene import hostile_numbers
from modelgram.runtime.scene.transforms import normalised


def first_seen_unique(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weld equal rows: `ids` gives each row its entry, numbered in order of first appearance,
    and `first` the row where each entry first appears (so `rows[first][ids] == rows`)."""
    rows = np.asarray(rows)
    flat = rows.reshape(len(rows), -1)
    floats = flat.dtype.kind == "f"
    if flat.dtype.kind in ("f", "i", "u", "b") and flat.shape[1] and not (floats and
                                                                          np.isnan(flat).any()):
        # each row as one opaque item (four times faster than axis=0): equal rows are equal
        # bytes once -0.0 is 0.0 (a NaN, unequal to itself, takes the axis=0 path)
        if floats:
            flat = flat + flat.dtype.type(0)
        flat = np.ascontiguousarray(flat)
        items = flat.view(np.dtype((np.void, flat.itemsize * flat.shape[1]))).reshape(-1)
        _, first, inverse = np.unique(items, return_index=True, return_inverse=True)
    else:
        _, first, inverse = np.unique(flat, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[inverse.reshape(-1)], first[order]


def weld_index_rows(columns) -> tuple[np.ndarray, np.ndarray]:
    """Weld corners given as integer index columns (position, uv, normal ... of each corner):
    (ids, first) with the entries in the rows' lexicographic order, as np.unique(axis=0)
    numbers them, and `first` a row of each entry. Without sorting the rows: each first-column
    value has a representative row (found by a scatter); rows equal to their representative
    (all of them when a position always comes with the same uv and normal, as in most files)
    are numbered through it, and only the others (seams) are sorted, as one mixed-radix int64
    key, then merged in."""
    cols = [np.asarray(c).reshape(-1) for c in columns]      # integers, any width
    n = len(cols[0])
    if not n:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lows = [int(c.min()) for c in cols]
    spans = [int(c.max()) - lo + 1 for c, lo in zip(cols, lows)]
    if spans[0] > 4 * n + 1024 or float(np.prod([float(s) for s in spans])) >= 2.0 ** 62:
        _, first, ids = np.unique(np.stack(cols, axis=1).astype(np.int64), axis=0, return_index=True,
                                  return_inverse=True)
        return ids.reshape(-1), first
    lead = cols[0] - lows[0] if lows[0] else cols[0]
    row = np.int32 if n < 2**31 else np.int64     # row numbers: half the memory of int64
    representative = np.empty(spans[0], row)
    representative[lead] = np.arange(n, dtype=row)   # any one row of each value wins
    used = np.zeros(spans[0], bool)
    used[lead] = True
    leads = np.flatnonzero(used)                 # ascending: the entries' order of lead values
    rank_of_lead = np.cumsum(used) - 1
    rep = representative[lead]
    seam = np.zeros(n, bool)
    for c in cols[1:]:
        seam |= c[rep] != c
    del rep                                      # a row each: gone before the ids are made
    if not seam.any():
        return rank_of_lead[lead], representative[leads].astype(np.int64)

    def key(rows):
        k = lead[rows].astype(np.int64)
        for c, lo, span in zip(cols[1:], lows[1:], spans[1:]):
            k *= span
            k += c[rows].astype(np.int64) - lo
        return k

    seams = np.flatnonzero(seam)
    del seam
    seam_keys, seam_first, seam_ids = np.unique(key(seams), return_index=True,
                                                return_inverse=True)
    # a seam row differs from its lead's representative, so the two key sets are disjoint
    order = np.argsort(np.concatenate([key(representative[leads]), seam_keys]), kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    ids = rank[rank_of_lead][lead]              # the small table composed first: one big gather
    ids[seams] = rank[len(leads) + seam_ids.reshape(-1)]
    first = np.empty(len(order), np.int64)
    first[rank[:len(leads)]] = representative[leads]
    first[rank[len(leads):]] = seams[seam_first]
    return ids, first


def unweld(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Give every corner its own vertex: (the vertex each corner read, to index every
    per-vertex array with; the new faces, numbering the corners in order)."""
    faces = np.asarray(faces)
    return faces.reshape(-1), np.arange(faces.size).reshape(faces.shape)


def welded_normals(positions: np.ndarray, faces: np.ndarray, weld_by: np.ndarray | None = None
                   ) -> np.ndarray:
    """Area-weighted unit normals over the faces of the welded vertices, so that a seam's
    copies of a vertex get one normal. positions (n, 3) or a stack of shapes (f, n, 3) sharing
    `faces`; vertices weld when their `weld_by` rows (n, ...) are equal (by default their
    positions as float32, in every shape of a stack)."""
    p = np.asarray(positions)
    if not p.shape[-2]:
        return np.zeros(p.shape, np.float32)
    if weld_by is None:
        weld_by = np.asarray(p, np.float32)
        weld_by = weld_by if weld_by.ndim == 2 else weld_by.transpose(1, 0, 2)
    welded, first = first_seen_unique(weld_by)
    return vertex_normals(p[..., first, :], welded[faces])[..., welded, :]


def flat_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(m, 3) float32 unit normals of the triangles (zero for a degenerate one)."""
    p = np.asarray(positions, np.float64)
    faces = np.asarray(faces).reshape(-1, 3)
    a, b, c = (p[faces[:, k]] for k in range(3))
    return normalised(np.cross(b - a, c - a)).astype(np.float32)


def angle_normals(positions: np.ndarray, faces: np.ndarray, max_angle: float) -> np.ndarray:
    """(m, 3, 3) float32 corner normals: each corner's is the area-weighted sum of the normals
    of the faces at its vertex that turn less than `max_angle` (radians) from its own face,
    so edges sharper than that stay creased. Vectorised over (corner, face at its vertex)
    pairs."""
    p = np.asarray(positions, np.float64)
    faces = np.asarray(faces).reshape(-1, 3)
    a, b, c = (p[faces[:, k]] for k in range(3))
    weighted = np.cross(b - a, c - a)                  # twice the area long: the weighting
    unit = normalised(weighted)
    corner_vertex = faces.reshape(-1)
    corner_face = np.repeat(np.arange(len(faces)), 3)
    # every (corner, face sharing its vertex) pair, through the corners sorted by vertex
    order = np.argsort(corner_vertex, kind="stable")
    counts = np.bincount(corner_vertex, minlength=len(p))
    starts = np.cumsum(counts) - counts
    per_corner = counts[corner_vertex]
    corner = np.repeat(np.arange(len(corner_vertex)), per_corner)
    within = np.arange(len(corner)) - np.repeat(np.cumsum(per_corner) - per_corner, per_corner)
    other = corner_face[order[starts[corner_vertex[corner]] + within]]
    cosine = np.einsum("ij,ij->i", unit[corner_face[corner]], unit[other])
    keep = cosine >= np.cos(max_angle) - 1e-12
    sums = group_sums(weighted[other[keep]], corner[keep], len(corner_vertex))
    return normalised(sums).reshape(-1, 3, 3).astype(np.float32)


def smoothing_group_normals(positions: np.ndarray, faces: np.ndarray, groups: np.ndarray
                            ) -> np.ndarray:
    """(m, 3, 3) float32 corner normals by smoothing group: a corner's normal is area-weighted
    over the faces at its vertex in the same group; a face in group 0 (none) is flat."""
    faces = np.asarray(faces).reshape(-1, 3)
    groups = np.asarray(groups, np.int64)
    corner_vertex, _ = unweld(faces)
    face = np.repeat(np.arange(len(faces)), 3)
    key = np.stack([corner_vertex, np.where(groups[face] > 0, groups[face], -1 - face)], axis=1)
    shared, first = first_seen_unique(key)
    points = np.asarray(positions)[corner_vertex[first]]
    return vertex_normals(points, shared.reshape(-1, 3))[shared].reshape(-1, 3, 3)


def flip_v(uv: np.ndarray) -> np.ndarray:
    """Texture coordinates with v turned upside down (v -> 1 - v, in the array's own dtype):
    between a bottom-left origin (the scene's) and a top-left one (t growing downward)."""
    out = np.array(uv)
    out[:, 1] = 1 - out[:, 1]
    return out


def tangents(positions: np.ndarray, uv: np.ndarray, faces: np.ndarray,
             normals: np.ndarray, groups: np.ndarray | None = None) -> np.ndarray:
    """(n, 4) unit tangents (the direction of growing u) with the bitangent's sign in w
    (bitangent = w * normal x tangent), as MikkTSpace computes them (mikktspace.c, Morten
    Mikkelsen; the glTF 2.0 reference):

    - vertices equal in position, normal and uv are one vertex (MikkTSpace welds them);
      triangles with two corners on one vertex are left out;
    - each triangle's tangent is its dp/du, unit length, negated where its uv winding is
      mirrored (w -1 there, +1 where the uv area is positive);
    - a vertex's tangent is the sum of its triangles' tangents, each projected onto the plane
      of the vertex normal, made unit and weighted by the triangle's angle at the vertex,
      also projected; then made unit.

    MikkTSpace gives each corner a tangent; here a vertex has one, so where the triangles at a
    vertex disagree in uv winding (a mirrored seam on a welded vertex), the winding with the
    larger angle wins. A vertex whose triangles have no uv area gets a unit tangent
    perpendicular to its normal (MikkTSpace leaves it zero) and w = +1.

    `groups` (n,): several meshes in one call (their faces offset into one vertex list), which
    gives each the tangents it gets alone: vertices of different groups never weld."""
    p = np.asarray(positions, np.float64)
    t = np.asarray(uv, np.float64)[:, :2]
    n = np.asarray(normals, np.float64)
    faces = np.asarray(faces, np.int64).reshape(-1, 3)
    if not len(faces) or not len(p):
        return _fallback_tangents(n).astype(np.float32)
    columns = [p, n, t] if groups is None else [p, n, t, np.asarray(groups).reshape(-1, 1)]
    key = np.ascontiguousarray(np.concatenate(columns, axis=1), np.float32)
    row = np.dtype((np.void, key.itemsize * key.shape[1]))
    _, vertex = np.unique(key.view(row).reshape(-1), return_inverse=True)   # equal rows: one vertex
    vertex = vertex.reshape(-1)
    count = int(vertex.max()) + 1
    welded = vertex[faces]
    kept = (welded[:, 0] != welded[:, 1]) & (welded[:, 1] != welded[:, 2]) \
        & (welded[:, 0] != welded[:, 2])
    faces, welded = faces[kept], welded[kept]
    d1, d2 = p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 0]]
    t21, t31 = t[faces[:, 1]] - t[faces[:, 0]], t[faces[:, 2]] - t[faces[:, 0]]
    area = t21[:, 0] * t31[:, 1] - t21[:, 1] * t31[:, 0]
    preserving = area > 0
    os_ = d1 * t31[:, 1:2] - d2 * t21[:, 1:2]               # dp/du, unscaled
    good = np.abs(area) > np.finfo(np.float32).tiny
    os_ = np.where(good[:, None], _unit(os_) * np.where(preserving, 1.0, -1.0)[:, None], 0.0)
    # every corner of every triangle at once: corner k of triangle f is row k * m + f
    here, prev, after = faces.T.reshape(-1), faces[:, [2, 0, 1]].T.reshape(-1), \
        faces[:, [1, 2, 0]].T.reshape(-1)
    normal = n[here]
    edge1 = _unit(_on_plane(p[prev] - p[here], normal))
    edge2 = _unit(_on_plane(p[after] - p[here], normal))
    angle = np.arccos(np.clip(np.einsum("ij,ij->i", edge1, edge2), -1.0, 1.0))
    tangent = _unit(_on_plane(np.tile(os_, (3, 1)), normal)) * angle[:, None]
    slot = 2 * welded.T.reshape(-1) + np.tile(preserving, 3)
    sums = np.stack([np.bincount(slot, tangent[:, c], minlength=2 * count) for c in range(3)], 1)
    weights = np.bincount(slot, angle * np.tile(good, 3), minlength=2 * count)
    winding = weights[1::2] >= weights[0::2]              # per welded vertex: preserving wins
    chosen = _unit(sums.reshape(count, 2, 3)[np.arange(count), winding.astype(int)][vertex])
    out = np.concatenate([chosen, np.where(winding[vertex], 1.0, -1.0)[:, None]], axis=1)
    lost = ~chosen.any(axis=1)
    if lost.any():
        out[lost] = _fallback_tangents(n[lost])
    return out.astype(np.float32)


def _on_plane(v: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """v without its component along (unit) `normal`."""
    return v - normal * np.einsum("ij,ij->i", normal, v)[:, None]


def _unit(v: np.ndarray) -> np.ndarray:
    """v made unit length; a zero vector stays zero (MikkTSpace's Normalize where NotZero)."""
    v = np.asarray(v, np.float64)
    length = np.sqrt(np.einsum("ij,ij->i", v, v))
    zero = ~(length > np.finfo(np.float32).tiny)      # NaN too, as where= had it
    if not zero.any():                  # a plain division: numpy's where= is the slow loop
        return v / length[:, None]
    out = v / np.where(zero, 1.0, length)[:, None]
    out[zero] = 0.0
    return out


def _fallback_tangents(n: np.ndarray) -> np.ndarray:
    """Unit vectors perpendicular to each normal (x axis for a zero normal), w = 1."""
    axis = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t = axis - n * np.einsum("ij,ij->i", n, axis)[:, None]
    length = np.linalg.norm(t, axis=1, keepdims=True)
    t = np.divide(t, length, out=np.tile([1.0, 0.0, 0.0], (len(n), 1)), where=length > 1e-12)
    return np.concatenate([t, np.ones((len(n), 1))], axis=1)


def bitangents(normals: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """(n, 3) float32 bitangents of (n, 4) tangents: w * (normal x tangent)."""
    t = np.asarray(tangents, np.float64)
    return (t[:, 3:] * np.cross(np.asarray(normals, np.float64), t[:, :3])).astype(np.float32)


def vertex_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals of one shape (n, 3) or of a stack of shapes (f, n, 3)
    sharing `faces`; a vertex no face uses gets (0, 0, 0)."""
    with np.errstate(invalid="ignore", over="ignore"):     # NaN or inf corners give NaN normals
        return _vertex_normals(positions, faces)


def group_sums(values: np.ndarray, index: np.ndarray, n: int) -> np.ndarray:
    """(..., n, k) float64 sums of the rows of `values` (..., m, k) by their `index` (m,),
    over every leading axis at once: np.add.at's float64 result to the bit (bincount adds
    each bin's rows in their order, from zero, as add.at does), without add.at's slow loop."""
    values = np.asarray(values, np.float64)
    index = np.asarray(index, np.int64).reshape(-1)
    lead, (m, k) = values.shape[:-2], values.shape[-2:]
    stack = values.reshape((int(np.prod(lead)), m, k))
    bins = (np.arange(len(stack))[:, None] * n + index).reshape(-1)
    out = np.empty((len(stack) * n, k))
    for c in range(k):
        out[:, c] = np.bincount(bins, weights=stack[..., c].reshape(-1), minlength=len(out))
    return out.reshape(lead + (n, k))


def _vertex_normals(positions, faces):
    p = np.asarray(positions, np.float64)
    if not p.size or not np.asarray(faces).size:       # nothing to weigh: no normal
        return np.zeros(p.shape, np.float32)
    stack = p.reshape(-1, p.shape[-2], 3)
    faces = np.asarray(faces).reshape(-1, 3)
    a, b, c = (stack[:, faces[:, k]] for k in range(3))
    face_normals = np.cross(b - a, c - a)          # twice the area long: the weighting
    # every corner's face normal into its vertex: first corners, then second, then third
    sums = group_sums(np.concatenate([face_normals] * 3, axis=-2), faces.T, stack.shape[-2])
    length = np.linalg.norm(sums, axis=-1, keepdims=True)
    unit = np.divide(sums, length, out=np.zeros_like(sums), where=length > 0)
    return unit.reshape(p.shape).astype(np.float32)


def fan_triangles(sizes: np.ndarray) -> np.ndarray:
    """(t, 3) corner numbers of every polygon fanned from its first corner: polygon i with k
    corners gives (0, j, j + 1), j = 1 .. k - 2, offset by its first corner; polygons of fewer
    than 3 corners give none."""
    sizes = np.asarray(sizes, np.int64)
    fans = np.maximum(sizes - 2, 0)
    first = np.repeat(np.cumsum(sizes) - sizes, fans)
    step = np.arange(int(fans.sum())) - np.repeat(np.cumsum(fans) - fans, fans)
    return np.stack([first, first + step + 1, first + step + 2], -1)


def _plane_coords(points: np.ndarray) -> np.ndarray:
    """(m, k, 2) coordinates of (m, k, 3) polygons in their own plane (Newell's normal, the
    dominant axis dropped, the winding kept counter-clockwise about the normal)."""
    k = points.shape[1]
    uv = _flat_plane_coords(np.full(len(points), k, np.int64), points.reshape(-1, 3))
    return uv.reshape(len(points), k, 2)


def _ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """starts[i] .. starts[i] + lengths[i] - 1 for every i, in one row."""
    starts, lengths = np.asarray(starts, np.int64), np.asarray(lengths, np.int64)
    total = int(lengths.sum())
    before = np.cumsum(lengths) - lengths
    return np.repeat(starts - before, lengths) + np.arange(total)


def _cyclic_neighbours(starts: np.ndarray, lengths: np.ndarray):
    """(segment of each row, previous row, next row) of rows in cyclic segments laid end to
    end: segment i is rows starts[i] .. starts[i] + lengths[i] - 1."""
    seg = np.repeat(np.arange(len(lengths)), lengths)
    pos = np.arange(len(seg))
    first, last = starts[seg], starts[seg] + lengths[seg] - 1
    return seg, np.where(pos == first, last, pos - 1), np.where(pos == last, first, pos + 1)


def _flat_plane_coords(sizes: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(c, 2) coordinates of polygons (their corners' points (c, 3), one polygon after the
    other) each in its own plane: Newell's normal, its dominant axis dropped, the winding kept
    counter-clockwise about it."""
    sizes = np.asarray(sizes, np.int64)
    starts = np.cumsum(sizes) - sizes
    seg, _, nxt = _cyclic_neighbours(starts, sizes)
    p, q = points, points[nxt]
    terms = np.stack([(p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2]),
                      (p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0]),
                      (p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1])], axis=1)
    normal = np.stack([np.bincount(seg, terms[:, c], len(sizes)) for c in range(3)], axis=1)
    axis = np.argmax(np.abs(normal), axis=1)
    keep = np.array([[1, 2], [2, 0], [0, 1]])[axis]
    flip = normal[np.arange(len(sizes)), axis] < 0
    keep[flip] = keep[flip][:, ::-1]
    return np.take_along_axis(points, keep[seg], axis=1)


def _turns(x, y, prv, nxt, at=slice(None)):
    """Twice the signed area of each corner's triangle (previous, corner, next): of every
    corner, or of the corners `at`."""
    px, py, a, b = x[at], y[at], prv[at], nxt[at]
    return (px - x[a]) * (y[b] - py) - (py - y[a]) * (x[b] - px)


def ear_clip(uv: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles of one polygon (k, 2) by ear clipping (see `clip_ears`), in its winding."""
    uv = np.asarray(uv, np.float64).reshape(-1, 2)
    tris, _ = clip_ears(np.array([len(uv)]), uv)
    return [tuple(t) for t in tris.tolist()]


PAIRS_AT_ONCE = 1 << 22      # (ear, blocker) pairs tested in one numpy pass: bounds memory
MOST_RESTARTS = 64           # clipping started anew without its flat corners, at most


def clip_ears(sizes: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles (t, 3) as corner numbers, and the polygon of each (in polygon order), of
    polygons given as their corners' plane coordinates (c, 2), one polygon after the other.

    Ear clipping, every polygon at once: each round clips, in every polygon still open, ears
    of which no two are neighbours (so each stays an ear of what the others leave). A corner
    is an ear when it turns the polygon's way and no corner that does not (reflex or flat,
    the only ones that can lie in a simple polygon's ear) lies in or on its triangle; corners
    at the same place as the ear's, as a slit's two sides have, do not block it. Only the
    corners a clip changes are tested again: the two beside it, and those whose recorded
    blocker it was or made convex. A polygon left with convex corners only, or three, is
    fanned. Should a polygon have no ear (self-intersecting, degenerate), its most convex
    corner is clipped: a polygon of k >= 3 corners always gives k - 2 triangles, in its own
    winding; smaller ones give none."""
    sizes, uv = np.asarray(sizes, np.int64), np.asarray(uv, np.float64).reshape(-1, 2)
    polys = np.flatnonzero(sizes >= 3)
    if not len(polys):
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    rows = _ranges((np.cumsum(sizes) - sizes)[polys], sizes[polys])
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        tris, owner = _clip_without_flat_corners(sizes[polys], uv[rows])
    return rows[tris], polys[owner]


STRAIGHT = 1e-10      # the sine of a turn below which a corner counts as straight


def _bend(x, y, prv, nxt, at=slice(None)):
    """Each corner's turn (or the corners `at`'s) as the sine of its angle, and whether its
    way goes on ahead."""
    px, py, a, b = x[at], y[at], prv[at], nxt[at]
    ux, uy, vx, vy = px - x[a], py - y[a], x[b] - px, y[b] - py
    length = np.sqrt((ux * ux + uy * uy) * (vx * vx + vy * vy))
    sine = (ux * vy - uy * vx) / np.where(length > 0, length, 1)
    return sine, ux * vx + uy * vy > 0


def _flat(x, y, prv, nxt, at=slice(None)):
    """Corners (of all, or of those `at`) on the straight way from their previous corner to
    their next."""
    sine, ahead = _bend(x, y, prv, nxt, at)
    return (np.abs(sine) <= STRAIGHT) & ahead


def _clip_without_flat_corners(sizes, uv):
    """Ear clipping with the corners that lie straight between their neighbours set aside,
    then set back into the triangle on the edge they lie on: a long straight side would
    otherwise be clipped one ear a round. Clipping makes corners flat too (a comb's gaps once
    its teeth are gone): when enough have, what is left starts again without them."""
    rows, owner_of = np.arange(len(uv)), np.arange(len(sizes))   # what is left, in the input
    tris, owners, stages = [], [], []
    while len(rows):
        starts = np.cumsum(sizes) - sizes
        poly, prv, nxt = _cyclic_neighbours(starts, sizes)
        flat = _flat(uv[rows, 0], uv[rows, 1], prv, nxt)
        flat &= (np.bincount(poly, ~flat, len(sizes)) >= 3)[poly]     # three corners stay
        if flat.any():
            stages.append(_flat_chains(sizes, starts, poly, flat, rows, owner_of))
        kept = np.flatnonzero(~flat)
        clipping = _EarClipping(np.bincount(poly[kept], minlength=len(sizes)), uv[rows[kept]])
        again = (flat.any() or not tris) and len(tris) < MOST_RESTARTS   # else no change
        t, o, left = clipping.run(
            restart=(lambda alive, now_flat: now_flat > max(8, alive // 8)) if again else None)
        tris.append(rows[kept][t])
        owners.append(owner_of[o])
        left_poly = clipping.poly[left]
        sizes = np.bincount(left_poly)[np.unique(left_poly)] if len(left) else sizes[:0]
        owner_of = owner_of[np.unique(left_poly)] if len(left) else owner_of[:0]
        rows = rows[kept][left]
    t, o = np.concatenate(tris), np.concatenate(owners)
    for chains in reversed(stages):
        t, o = _set_back(t, o, *chains)
    order = np.argsort(o, kind="stable")
    return t[order], o[order]


def _flat_chains(sizes, starts, poly, flat, rows, owner_of):
    """Each kept corner a followed by flat ones: (a, the next kept corner b, the rows a, the
    flat ones and b one chain after the other, each chain's length, its polygon), as input
    rows and polygons."""
    kept = np.flatnonzero(~flat)
    g = poly[kept]
    b = np.roll(kept, -1)
    last = np.append(g[1:] != g[:-1], True)
    b[last] = kept[np.searchsorted(g, g[last])]                 # the polygon's first kept
    gap = (b - kept - 1) % sizes[g]
    has = gap > 0
    a, b, gap, g = kept[has], b[has], gap[has], g[has]
    at = _ranges(a - starts[g], gap + 2) % np.repeat(sizes[g], gap + 2)
    return rows[a], rows[b], rows[starts[np.repeat(g, gap + 2)] + at], gap + 2, owner_of[g]


def _set_back(tris, owner, a, b, chain, length, who):
    """Each chain a, f.., b set into the triangle holding the directed edge a -> b, fanned
    from its third corner; a triangle with chains on several edges takes them in turns."""
    while len(a):
        c = int(max(tris.max(initial=0), chain.max(initial=0))) + 1
        keys = np.concatenate([tris[:, 0] * c + tris[:, 1], tris[:, 1] * c + tris[:, 2],
                               tris[:, 2] * c + tris[:, 0]])
        order = np.argsort(keys)
        at = np.minimum(np.searchsorted(keys[order], a * c + b), len(keys) - 1)
        edge = order[at]
        tri = edge % len(tris)
        found = keys[edge] == a * c + b
        first = np.zeros(len(a), bool)                 # one chain a triangle this turn
        _, one = np.unique(np.where(found, tri, -1 - np.arange(len(a))), return_index=True)
        first[one] = True
        now = found & first
        later = found & ~first
        # no such edge (a triangulation gone wrong): degenerate triangles keep the count
        apex = np.where(now, tris[tri, (edge // len(tris) + 2) % 3], b)
        go = now | ~found
        starts = np.cumsum(length) - length
        links = np.where(now, length - 1, length - 2)
        step = _ranges(starts[go], links[go])
        fans = np.stack([chain[step], chain[step + 1], np.repeat(apex[go], links[go])], 1)
        keep = np.ones(len(tris), bool)
        keep[tri[now]] = False
        fan_owner = np.repeat(who[go], links[go])
        tris = np.concatenate([tris[keep], fans])
        owner = np.concatenate([owner[keep], fan_owner])
        rest = _ranges(starts[later], length[later])
        a, b, chain, length, who = a[later], b[later], chain[rest], length[later], who[later]
    return tris, owner


class _EarClipping:
    """Polygons being clipped: their corners (one polygon after the other) linked in a cycle
    each (prv, nxt), which are alive, their turns, which are ears, and for each convex corner
    that is no ear one corner in its triangle (its blocker)."""

    def __init__(self, sizes, uv):
        n, c = len(sizes), len(uv)
        self.sizes, self.starts = sizes, np.cumsum(sizes) - sizes
        self.poly, self.prv, self.nxt = _cyclic_neighbours(self.starts, sizes)
        x, y = uv[:, 0].copy(), uv[:, 1].copy()
        area = np.bincount(self.poly, x * y[self.nxt] - x[self.nxt] * y, n)
        mirrored = (area < 0)[self.poly]        # clockwise ones mirrored: all turn left
        x[mirrored] = -x[mirrored]
        self.x, self.y = x, y
        self.low = np.stack([np.minimum.reduceat(v, self.starts) for v in (x, y)], 1)
        self.extent = np.stack([np.maximum.reduceat(v, self.starts) for v in (x, y)], 1) - self.low
        span = self.extent.max(1)
        self.eps = (1e-12 * span * span)[self.poly]
        self.margin = 1e-9 * span
        self.turn = _turns(x, y, self.prv, self.nxt)
        self.convex = _bend(x, y, self.prv, self.nxt)[0] > STRAIGHT
        self.alive = np.ones(c, bool)
        self.ear = np.zeros(c, bool)
        self.none = c                            # no blocker; gone[c] stays False
        self.blocker = np.full(c, c)
        self.gone = np.zeros(c + 1, bool)
        self.length = sizes.copy()
        self.bent = np.bincount(self.poly, ~self.convex, n)     # alive corners not convex
        self.ears = np.zeros(n, np.int64)
        self._grid(np.flatnonzero(~self.convex))

    def _grid(self, blockers):
        """Bins the corners that can block into a grid a polygon, about two a cell, so an
        ear's triangle meets those of the cells its box covers, not every one. Corners only
        ever turn convex (or die), never the other way, so the grid stays good."""
        n = len(self.sizes)
        count = np.maximum(np.bincount(self.poly[blockers], minlength=n), 1)
        w, h = self.extent[:, 0], self.extent[:, 1]
        side = np.sqrt(2 * w * h / count)

        def cells(length):
            q = np.minimum(np.ceil(length / side), count)           # inf (a flat box): count
            return np.where(np.isnan(q), 1, np.maximum(q, 1)).astype(np.int64)

        self.cells = np.stack([cells(w), cells(h)], 1)
        size = self.extent / self.cells
        self.cell_size = np.where(size > 0, size, 1.0)
        area = self.cells[:, 0] * self.cells[:, 1]
        self.base = np.cumsum(area) - area
        g = self.poly[blockers]
        keys = self.base[g] + self._cell(self.x[blockers], g, 0) * self.cells[g, 1] \
            + self._cell(self.y[blockers], g, 1)
        order = np.argsort(keys, kind="stable")
        self.blockers, self.keys = blockers[order], keys[order]

    def _cell(self, v, g, axis):
        at = (v - self.low[g, axis]) / self.cell_size[g, axis]
        return np.clip(at, 0, self.cells[g, axis] - 1).astype(np.int64)

    def _blocked(self, corners):
        """Whether each convex corner's triangle holds a live corner of its polygon that is
        not convex (other than at its three corners' places), and such a corner."""
        x, y = self.x, self.y
        blocker = np.full(len(corners), self.none)
        a, b, c = self.prv[corners], corners, self.nxt[corners]
        g = self.poly[corners]
        margin = self.margin[g]
        xs, ys = np.stack([x[a], x[b], x[c]]), np.stack([y[a], y[b], y[c]])
        x0, x1 = self._cell(xs.min(0) - margin, g, 0), self._cell(xs.max(0) + margin, g, 0)
        y0, y1 = self._cell(ys.min(0) - margin, g, 1), self._cell(ys.max(0) + margin, g, 1)
        # one row a (corner, grid column of its box): the blockers of the cells of that
        # column the triangle crosses (a long thin one crosses few of its box's)
        which = np.repeat(np.arange(len(corners)), x1 - x0 + 1)
        col = _ranges(x0, x1 - x0 + 1)
        gw = g[which]
        left = self.low[gw, 0] + col * self.cell_size[gw, 0] - margin[which]
        right = left + self.cell_size[gw, 0] + 2 * margin[which]
        low, high = np.full(len(which), np.inf), np.full(len(which), -np.inf)
        for p, q in ((a, b), (b, c), (c, a)):        # each edge's stretch within the column
            px, py, qx, qy = x[p][which], y[p][which], x[q][which], y[q][which]
            lo_x, hi_x = np.minimum(px, qx), np.maximum(px, qx)
            meets = (hi_x >= left) & (lo_x <= right)
            slope = np.where(qx != px, (qy - py) / np.where(qx != px, qx - px, 1), 0)
            for at in (np.clip(left, lo_x, hi_x), np.clip(right, lo_x, hi_x)):
                yy = np.where(qx != px, py + (at - px) * slope, py)
                low = np.where(meets, np.minimum(low, yy), low)
                high = np.where(meets, np.maximum(high, yy), high)
            vertical = meets & (qx == px)
            low = np.where(vertical, np.minimum(low, np.minimum(py, qy)), low)
            high = np.where(vertical, np.maximum(high, np.maximum(py, qy)), high)
        m = margin[which]
        y_lo = np.maximum(self._cell(low - m, gw, 1), y0[which])
        y_hi = np.minimum(self._cell(high + m, gw, 1), y1[which])
        y_hi = np.where(np.isfinite(low), y_hi, y_lo - 1)      # no stretch here: no cells
        column = self.base[gw] + col * self.cells[gw, 1]
        first = np.searchsorted(self.keys, column + y_lo)
        counts = np.maximum(np.searchsorted(self.keys, column + y_hi, side="right") - first, 0)
        bounds = np.cumsum(counts)
        begin = 0
        while begin < len(which):                   # PAIRS_AT_ONCE pairs at a time
            end = max(int(np.searchsorted(bounds, bounds[begin] - counts[begin] + PAIRS_AT_ONCE,
                                          "right")), begin + 1)
            part = slice(begin, end)
            pair = np.repeat(which[part], counts[part])
            p = self.blockers[_ranges(first[part], counts[part])]
            live = self.alive[p] & ~self.convex[p]
            pair, p = pair[live], p[live]
            ia, ib, ic = a[pair], b[pair], c[pair]
            e = -self.eps[p]
            px, py = x[p], y[p]
            inside = ((x[ib] - x[ia]) * (py - y[ia]) - (y[ib] - y[ia]) * (px - x[ia]) >= e) \
                & ((x[ic] - x[ib]) * (py - y[ib]) - (y[ic] - y[ib]) * (px - x[ib]) >= e) \
                & ((x[ia] - x[ic]) * (py - y[ic]) - (y[ia] - y[ic]) * (px - x[ic]) >= e)
            for q in (ia, ib, ic):                  # a corner at the triangle's corner's place
                inside &= (px != x[q]) | (py != y[q])
            blocker[pair[inside]] = p[inside]
            begin = end
        return blocker

    def _assess(self, corners):
        """Whether each of these live corners is an ear now, and if not, what blocks it."""
        n = len(self.sizes)
        self.ears -= np.bincount(self.poly[corners[self.ear[corners]]], minlength=n)
        self.ear[corners] = False
        self.blocker[corners] = self.none
        convex = corners[self.convex[corners]]
        blocker = self._blocked(convex)
        ears = convex[blocker == self.none]
        self.ear[ears] = True
        self.blocker[convex] = blocker
        self.ears += np.bincount(self.poly[ears], minlength=n)

    def _independent(self, ears):
        """Every other ear of each run of neighbouring ears (in cycle order, as `ears` sorted
        are): no two chosen are neighbours, and each polygon with an ear gets one."""
        at = np.arange(len(ears))
        poly = self.poly[ears]
        start = ~self.ear[self.prv[ears]]
        start[1:] |= poly[1:] != poly[:-1]          # a run that wraps: its two ends apart
        start[0] = True
        since = at - np.maximum.accumulate(np.where(start, at, 0))
        chosen = ears[since % 2 == 0]
        self.gone[chosen] = True                    # where a run wraps, two neighbours
        keep = ~self.gone[self.prv[chosen]]
        self.gone[chosen] = False
        return chosen[keep]

    def _fan(self, polys):
        rows = _ranges(self.starts[polys], self.sizes[polys])
        rows = rows[self.alive[rows]]
        self.alive[rows] = False
        self.ear[rows] = False
        return rows[fan_triangles(self.length[polys])], np.repeat(polys, self.length[polys] - 2)

    def _most_convex(self, polys):
        rows = _ranges(self.starts[polys], self.sizes[polys])
        rows = rows[self.alive[rows]]
        order = rows[np.lexsort((-np.nan_to_num(self.turn[rows], nan=-np.inf), self.poly[rows]))]
        first = np.concatenate(([True], self.poly[order][1:] != self.poly[order][:-1]))
        return order[first]

    def run(self, restart=None):
        """Triangles and their polygons, and the corners left alive when `restart(alive
        corners, flat ones)` said to stop (polygons not finished: to be clipped anew)."""
        n = len(self.sizes)
        self._assess(np.flatnonzero(self.convex))
        tris, owners = [], []
        open_ = np.arange(n)
        left = np.zeros(0, np.int64)
        while len(open_):
            closed = self.length[open_] < 3         # a quad clipped at two opposite ears
            if closed.any():
                rows = _ranges(self.starts[open_[closed]], self.sizes[open_[closed]])
                self.alive[rows] = self.ear[rows] = False
                open_ = open_[~closed]
                if not len(open_):
                    break
            done = (self.bent[open_] == 0) | (self.length[open_] == 3)
            if done.any():                          # convex, or a triangle: fanned
                t, o = self._fan(open_[done])
                tris.append(t)
                owners.append(o)
                open_ = open_[~done]
                if not len(open_):
                    break
            stuck = open_[self.ears[open_] == 0]
            if len(stuck):                          # no ear: the most convex corner
                self.ear[self._most_convex(stuck)] = True
                self.ears[stuck] += 1
            clip = self._independent(np.flatnonzero(self.ear))
            before, after, poly = self.prv[clip], self.nxt[clip], self.poly[clip]
            tris.append(np.stack([before, clip, after], 1))
            owners.append(poly)
            clipped = np.bincount(poly, minlength=n)
            self.length -= clipped
            self.ears -= clipped
            self.bent -= np.bincount(poly[~self.convex[clip]], minlength=n)
            self.alive[clip] = False
            self.ear[clip] = False
            self.nxt[before], self.prv[after] = after, before
            # the corners beside a clip turn anew (only ever more convex, for a simple polygon)
            beside = np.unique(np.concatenate([before, after]))
            was = self.convex[beside]
            self.turn[beside] = _turns(self.x, self.y, self.prv, self.nxt, beside)
            now = _bend(self.x, self.y, self.prv, self.nxt, beside)[0] > STRAIGHT
            self.convex[beside] = now
            self.bent += np.bincount(self.poly[beside], was.astype(np.int64) - now, n)
            # what blocked an ear and is clipped or convex now blocks no more
            self.gone[clip] = True
            self.gone[beside[now & ~was]] = True
            unblocked = np.flatnonzero(self.gone[self.blocker])
            self.gone[:] = False
            self._assess(np.union1d(beside, unblocked[self.alive[unblocked]]))
            if restart is not None and len(beside):
                alive = np.flatnonzero(self.alive)
                flat = _flat(self.x, self.y, self.prv, self.nxt, alive)
                if restart(len(alive), int(flat.sum())):
                    left = alive
                    break
        t = np.concatenate(tris) if tris else np.zeros((0, 3), np.int64)
        o = np.concatenate(owners) if owners else np.zeros(0, np.int64)
        order = np.argsort(o, kind="stable")
        return t[order], o[order], left


def triangulate(sizes: np.ndarray, corners: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles (t, 3) as corner numbers, and the polygon each came from, in polygon order.
    `points` are the corners' positions (c, 3). Convex polygons are fanned from their first
    corner, the others ear-clipped (`clip_ears`) in their own plane; a polygon with NaN or
    infinite corners (which validation reports) is fanned."""
    with np.errstate(invalid="ignore", over="ignore"):
        return _triangulate(np.asarray(sizes, np.int64), np.asarray(points, np.float64))


def _triangulate(sizes, points):
    starts = np.cumsum(sizes) - sizes
    polys = np.flatnonzero(sizes >= 3)
    if not len(polys):
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    rows = _ranges(starts[polys], sizes[polys])
    uv = _flat_plane_coords(sizes[polys], points[rows])
    seg, prv, nxt = _cyclic_neighbours(np.cumsum(sizes[polys]) - sizes[polys], sizes[polys])
    cross = _turns(uv[:, 0], uv[:, 1], prv, nxt)
    most = np.zeros(len(polys))
    np.maximum.at(most, seg, np.abs(np.nan_to_num(cross)))
    bent = ~(cross >= -1e-12 * np.maximum(most, 1e-300)[seg])       # NaN too
    finite = np.bincount(seg, ~np.isfinite(uv).all(axis=1), len(polys)) == 0
    clipped = finite & (np.bincount(seg, bent, len(polys)) > 0)
    fanned = ~clipped
    fans = fan_triangles(sizes[polys[fanned]])
    tris = [rows[fanned[seg]][fans]]
    owner = [np.repeat(polys[fanned], sizes[polys[fanned]] - 2)]
    if clipped.any():
        mine = clipped[seg]
        local, which = clip_ears(sizes[polys[clipped]], uv[mine])
        tris.append(rows[mine][local])
        owner.append(polys[clipped][which])
    t, o = np.concatenate(tris), np.concatenate(owner)
    order = np.argsort(o, kind="stable")                # keep the file's polygon order
    return t[order], o[order]


class TriangleRun(NamedTuple):
    kind: str                # "strip" or "fan"
    vertices: np.ndarray     # vertex ids in drawing order, len(triangles) + 2 of them
    triangles: np.ndarray    # indices of the input triangles it draws, in drawing order


def strips_and_fans(triangles: np.ndarray) -> list[TriangleRun]:
    """Cover every triangle exactly once with triangle strips and fans.

    Greedy, as id's qdata (`BuildGlCmds`): take each triangle not covered yet, in order; from
    each of its three corners grow the longest fan and the longest strip over triangles that
    follow it, and keep the longest run (fans win ties). A run only crosses an edge that the
    next triangle holds with the same two vertex ids in the opposite direction, so every run
    draws its triangles with their input winding (strips alternating the way OpenGL does,
    see `run_triangles`)."""
    corners = np.asarray(triangles, np.int64).reshape(-1, 3)
    tris = corners.tolist()
    used = [False] * len(tris)
    # Edge k of a triangle runs from corner k to corner k+1: (a, b) -> its (triangle, k), in
    # triangle order (a dict of Python ints: the greedy walk below asks once a step)
    edges: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for t, (a, b, c) in enumerate(tris):
        for k, edge in enumerate(((a, b), (b, c), (c, a))):
            edges.setdefault(edge, []).append((t, k))

    def holder(a, b, after):
        """The first triangle after `after` with the edge a -> b, and the corner holding a."""
        for t, k in edges.get((a, b), ()):
            if t > after:
                return t, k
        return None

    def grow(start, first, fan):
        a, b, c = (tris[start][(first + j) % 3] for j in range(3))
        verts, covered = [a, b, c], [start]
        edge = [a, c] if fan else [c, b]
        while (found := holder(*edge, start)) is not None:
            t, k = found
            if used[t] or t in covered:     # as in qdata: a taken neighbour ends the run
                break
            new = tris[t][(k + 2) % 3]
            # A fan keeps its hub; a strip alternates which end of the shared edge it keeps.
            edge[0 if not fan and len(covered) % 2 == 0 else 1] = new
            verts.append(new)
            covered.append(t)
        return "fan" if fan else "strip", verts, covered

    runs = []
    for start in range(len(tris)):
        if used[start]:
            continue
        kind, verts, covered = max((grow(start, first, fan) for fan in (True, False)
                                    for first in range(3)), key=lambda run: len(run[2]))
        for t in covered:
            used[t] = True
        runs.append(TriangleRun(kind, np.array(verts, np.int64), np.array(covered, np.int64)))
    return runs


def run_triangles(kind: str, vertices: np.ndarray) -> np.ndarray:
    """The (len(vertices) - 2, 3) triangles a strip or fan draws, with OpenGL's windings:
    strip triangle i is (v[i], v[i+1], v[i+2]), its odd ones (v[i+1], v[i], v[i+2]); fan
    triangle i is (v[0], v[i+1], v[i+2])."""
    v = np.asarray(vertices)
    i = np.arange(max(len(v) - 2, 0))
    if kind == "fan":
        return np.stack([np.full(len(i), v[0] if len(v) else 0), v[i + 1], v[i + 2]], axis=1)
    odd = i % 2 == 1
    return np.stack([np.where(odd, v[i + 1], v[i]), np.where(odd, v[i], v[i + 1]), v[i + 2]],
                    axis=1)


def _segments_cross(a, b, c, d) -> np.ndarray:
    """Whether segment a-b properly crosses each segment c[i]-d[i] (2D; touching ends not)."""
    def side(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - \
            (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])
    d1, d2 = side(c, d, a), side(c, d, b)
    d3, d4 = side(a, b, c), side(a, b, d)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


@hostile_numbers                                  # huge or non-finite corners: validation's to report
def bridge_holes(outer: np.ndarray, holes: list[np.ndarray]) -> np.ndarray:
    """One ring of corner numbers for a polygon with holes (corners: the outer ring's, then
    each hole's, numbered in that order): each hole joined to the ring by a bridge from its
    corner of largest x (in the polygon's plane) to the nearest ring corner the bridge can
    reach without crossing an edge, both bridge ends repeated (a weakly simple polygon that
    `triangulate` clips). Holes are wound opposite to the ring first. Loops per hole and per
    candidate corner, arrays per edge."""
    points = np.concatenate([np.asarray(outer, np.float64)] +
                            [np.asarray(h, np.float64) for h in holes])
    uv = _flat_plane_coords(np.array([len(points)]), points)
    sizes = [len(outer)] + [len(h) for h in holes]
    starts = np.cumsum(sizes) - sizes
    rings = [np.arange(s, s + n) for s, n in zip(starts, sizes)]

    def area(ring):
        x, y = uv[ring, 0], uv[ring, 1]
        return float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    ring = rings[0] if area(rings[0]) >= 0 else rings[0][::-1]
    hole_rings = [h if area(h) < 0 else h[::-1] for h in rings[1:] if len(h) >= 3]
    for h in sorted(hole_rings, key=lambda h: -uv[h, 0].max()):
        m = h[int(np.argmax(uv[h, 0]))]
        edges = [ring] + [g for g in hole_rings]
        c = np.concatenate([uv[e] for e in edges])
        d = np.concatenate([uv[np.roll(e, -1)] for e in edges])
        ends = np.concatenate([np.stack([e, np.roll(e, -1)], 1) for e in edges])
        distance = np.linalg.norm(uv[ring] - uv[m], axis=1)
        chosen = None
        for at in np.argsort(distance, kind="stable"):
            p = ring[at]
            touching = (ends == p).any(axis=1) | (ends == m).any(axis=1)
            if not (_segments_cross(uv[m], uv[p], c, d) & ~touching).any():
                chosen = at
                break
        at = int(np.argsort(distance)[0]) if chosen is None else int(chosen)
        k = int(np.flatnonzero(h == m)[0])
        loop = np.concatenate([h[k:], h[:k + 1]])
        ring = np.concatenate([ring[:at + 1], loop, ring[at:]])
    return ring
