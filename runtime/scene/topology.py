"""Format-independent mesh topology: welding, vertex normals, triangle strips and fans.

Triangles are (m, 3) vertex ids; a triangle's front is where its corners run counter-clockwise.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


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


def vertex_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals of one shape (n, 3) or of a stack of shapes (f, n, 3)
    sharing `faces`; a vertex no face uses gets (0, 0, 0)."""
    with np.errstate(invalid="ignore", over="ignore"):     # NaN or inf corners give NaN normals
        return _vertex_normals(positions, faces)


def _vertex_normals(positions, faces):
    p = np.asarray(positions, np.float64)
    stack = p.reshape(-1, p.shape[-2], 3)
    faces = np.asarray(faces).reshape(-1, 3)
    a, b, c = (stack[:, faces[:, k]] for k in range(3))
    face_normals = np.cross(b - a, c - a)          # twice the area long: the weighting
    sums = np.zeros_like(stack)
    for k in range(3):
        np.add.at(sums, (slice(None), faces[:, k]), face_normals)
    length = np.linalg.norm(sums, axis=-1, keepdims=True)
    unit = np.divide(sums, length, out=np.zeros_like(sums), where=length > 0)
    return unit.reshape(p.shape).astype(np.float32)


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
    span = int(corners.max(initial=-1)) + 1
    # Edge k of a triangle runs from corner k to corner k+1; sorted by key, then triangle.
    edge_keys = (corners * span + np.roll(corners, -1, axis=1)).ravel()
    order = np.argsort(edge_keys, kind="stable")
    sorted_keys = edge_keys[order]
    tris = corners.tolist()
    used = [False] * len(tris)

    def holder(a, b, after):
        """The first triangle after `after` with the edge a -> b, and the corner holding a."""
        key = a * span + b
        i = int(np.searchsorted(sorted_keys, key))
        while i < len(sorted_keys) and sorted_keys[i] == key:
            t, k = divmod(int(order[i]), 3)
            if t > after:
                return t, k
            i += 1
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
