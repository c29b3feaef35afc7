"""Format-independent mesh topology: triangulation, welding, normals, tangents, texture
coordinates, triangle strips and fans.

Triangles are (m, 3) vertex ids; a triangle's front is where its corners run counter-clockwise.
Polygons are given as `sizes` (corners per polygon) and their corners in order, flat.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from modelgram.runtime.scene.transforms import normalised


def first_seen_unique(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weld equal rows: `ids` gives each row its entry, numbered in order of first appearance,
    and `first` the row where each entry first appears (so `rows[first][ids] == rows`)."""
    rows = np.asarray(rows)
    _, first, inverse = np.unique(rows.reshape(len(rows), -1), axis=0, return_index=True,
                                  return_inverse=True)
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
    representative = np.empty(spans[0], np.int64)
    representative[lead] = np.arange(n)          # any one row of each value wins
    used = np.zeros(spans[0], bool)
    used[lead] = True
    leads = np.flatnonzero(used)                 # ascending: the entries' order of lead values
    rank_of_lead = np.cumsum(used) - 1
    rep = representative[lead]
    seam = np.zeros(n, bool)
    for c in cols[1:]:
        seam |= c[rep] != c
    if not seam.any():
        return rank_of_lead[lead], representative[leads]

    def key(rows):
        k = lead[rows].astype(np.int64)
        for c, lo, span in zip(cols[1:], lows[1:], spans[1:]):
            k *= span
            k += c[rows].astype(np.int64) - lo
        return k

    seams = np.flatnonzero(seam)
    seam_keys, seam_first, seam_ids = np.unique(key(seams), return_index=True,
                                                return_inverse=True)
    # a seam row differs from its lead's representative, so the two key sets are disjoint
    order = np.argsort(np.concatenate([key(representative[leads]), seam_keys]), kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    ids = rank[rank_of_lead[lead]]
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
    length = np.sqrt(np.einsum("ij,ij->i", v, v))[:, None]
    return np.divide(v, length, out=np.zeros_like(v), where=length > np.finfo(np.float32).tiny)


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
    nxt = np.roll(points, -1, axis=1)
    normal = np.stack([
        ((points[..., 1] - nxt[..., 1]) * (points[..., 2] + nxt[..., 2])).sum(1),
        ((points[..., 2] - nxt[..., 2]) * (points[..., 0] + nxt[..., 0])).sum(1),
        ((points[..., 0] - nxt[..., 0]) * (points[..., 1] + nxt[..., 1])).sum(1)], axis=1)
    axis = np.argmax(np.abs(normal), axis=1)
    keep = np.array([[1, 2], [2, 0], [0, 1]])[axis]
    uv = np.take_along_axis(points, keep[:, None, :].repeat(points.shape[1], 1), axis=2)
    flip = np.take_along_axis(normal, axis[:, None], 1)[:, 0] < 0
    uv[flip] = uv[flip][..., ::-1]
    return uv


def _convex(uv: np.ndarray) -> np.ndarray:
    a = uv
    b = np.roll(uv, -1, axis=1)
    c = np.roll(uv, -2, axis=1)
    cross = (b[..., 0] - a[..., 0]) * (c[..., 1] - b[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - b[..., 0])
    return (cross >= -1e-12 * np.abs(cross).max(axis=1, keepdims=True).clip(1e-300)).all(axis=1)


def ear_clip(uv: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles of one polygon (k, 2) by ear clipping, in the polygon's own winding. A corner
    is an ear when it turns the polygon's way and no other corner lies in or on its triangle
    (corners at the same place as the ear's, as a slit's two sides have, do not block it).
    Should no ear exist (a self-intersecting polygon), the most convex corner is clipped."""
    k = len(uv)
    area = 0.5 * float(np.sum(uv[:, 0] * np.roll(uv[:, 1], -1) - np.roll(uv[:, 0], -1) * uv[:, 1]))
    order = list(range(k)) if area >= 0 else list(range(k))[::-1]
    span = float(np.ptp(uv, axis=0).max()) if k else 0.0
    eps = 1e-12 * span * span
    pts = [tuple(map(float, p)) for p in uv]

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    tris = []
    while len(order) > 3:
        n = len(order)
        best, best_turn, clipped = 0, -np.inf, False
        for j in range(n):
            i0, i1, i2 = order[j - 1], order[j], order[(j + 1) % n]
            a, b, c = pts[i0], pts[i1], pts[i2]
            turn = cross(a, b, c)
            if turn > best_turn:
                best, best_turn = j, turn
            if turn <= eps:
                continue                              # reflex or flat corner
            blocked = False
            for m in order:
                p = pts[m]
                if m in (i0, i1, i2) or p == a or p == b or p == c:
                    continue
                if cross(a, b, p) >= -eps and cross(b, c, p) >= -eps and cross(c, a, p) >= -eps:
                    blocked = True
                    break
            if not blocked:
                tris.append((i0, i1, i2))
                order.pop(j)
                clipped = True
                break
        if not clipped:
            tris.append((order[best - 1], order[best], order[(best + 1) % n]))
            order.pop(best)
    tris.append(tuple(order))
    if area < 0:                                      # back to the polygon's own winding
        tris = [(a, c, b) for a, b, c in tris]
    return tris


EAR_CLIP_CORNERS = 256      # ear clipping is cubic at worst: a larger polygon is fanned


def triangulate(sizes: np.ndarray, corners: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles (t, 3) as corner numbers, and the polygon each came from. `points` are the
    corners' positions (c, 3); a polygon with NaN corners (which validation reports), or with
    more than EAR_CLIP_CORNERS, is fanned."""
    with np.errstate(invalid="ignore", over="ignore"):
        return _triangulate(sizes, corners, points)


def _triangulate(sizes, corners, points):
    offsets = np.concatenate(([0], np.cumsum(sizes)))[:-1]
    tris, owner = [], []
    for k in np.unique(sizes[sizes >= 3]).tolist():
        polys = np.flatnonzero(sizes == k)
        first = offsets[polys]
        if k == 3:
            tris.append(first[:, None] + np.arange(3))
            owner.append(polys)
            continue
        corner_ids = first[:, None] + np.arange(k)
        if k > EAR_CLIP_CORNERS:
            tris.append(corner_ids[:, fan_triangles([k])].reshape(-1, 3))
            owner.append(np.repeat(polys, k - 2))
            continue
        uv = _plane_coords(points[corner_ids])
        convex = _convex(uv)
        fan = np.stack([np.zeros(k - 2, np.int64), np.arange(1, k - 1), np.arange(2, k)], axis=1)
        cp = np.flatnonzero(convex)
        tris.append(corner_ids[cp][:, fan].reshape(-1, 3))
        owner.append(np.repeat(polys[cp], k - 2))
        for p in np.flatnonzero(~convex).tolist():
            local = np.array(ear_clip(uv[p]), np.int64).reshape(-1, 3)
            tris.append(corner_ids[p][local])
            owner.append(np.full(len(local), polys[p]))
    if not tris:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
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
