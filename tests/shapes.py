"""Test geometry shared by the scene tests."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Torus:
    positions: np.ndarray      # (n, 3)
    normals: np.ndarray        # (n, 3) unit
    uvs: np.ndarray            # (n, 2)
    faces: np.ndarray          # (m, 3), counter-clockwise seen from outside
    angle_u: np.ndarray        # (n,) the angle around the ring, for deformations


def torus(rows: int, cols: int) -> Torus:
    """A UV-mapped torus with both seams duplicated (so welding has work to do). Angles come
    from the wrapped index, so seam duplicates get bit-identical positions."""
    j, i = np.meshgrid(np.arange(rows + 1), np.arange(cols + 1), indexing="ij")
    a_u = 2 * np.pi * (i % cols) / cols
    a_v = 2 * np.pi * (j % rows) / rows
    ring = 3 + np.cos(a_v)
    positions = np.stack([ring * np.cos(a_u), ring * np.sin(a_u), np.sin(a_v)], -1).reshape(-1, 3)
    normals = np.stack([np.cos(a_v) * np.cos(a_u), np.cos(a_v) * np.sin(a_u), np.sin(a_v)],
                       -1).reshape(-1, 3)
    uvs = np.stack([i / cols, j / rows], -1).reshape(-1, 2)
    a = (j[:-1, :-1] * (cols + 1) + i[:-1, :-1]).ravel()
    b, c, d = a + 1, a + cols + 2, a + cols + 1
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return Torus(positions, normals, uvs, faces, a_u.reshape(-1))
