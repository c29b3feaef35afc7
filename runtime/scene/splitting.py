"""Meshes split where a format limits a mesh's vertices or triangles (md3's 4096 / 8192 a
surface, Quake III's 1000 / 2000 a surface in the engine): faces taken in order, each part as
many faces as fit, its vertices those its faces use (shared ones copied into each part)."""

from __future__ import annotations

import dataclasses

import numpy as np

from modelgram.runtime.scene import Mesh, MorphChannel, MorphTarget, Scene, Skin
from modelgram.runtime.scene.conditioners import triangulated


def part_ranges(faces: np.ndarray, max_vertices: int | None, max_faces: int | None) -> list[tuple[int, int]]:
    """(start, end) face ranges, in order, each using at most `max_vertices` distinct
    vertices and holding at most `max_faces` faces (None: no limit). A loop a part, not a
    face: the distinct count of every prefix of a window is one unique and one cumsum."""
    faces = np.asarray(faces).reshape(len(faces), -1)
    n, k = faces.shape
    if max_vertices is not None and max_vertices < k:
        raise ValueError(f"a part of at most {max_vertices} vertices cannot hold a face of {k}")
    window = n if max_faces is None else max(1, max_faces)
    ranges, start = [], 0
    while start < n:
        end = min(n, start + window)
        if max_vertices is not None:
            corners = faces[start:end].reshape(-1)
            first = np.zeros(len(corners), bool)
            first[np.unique(corners, return_index=True)[1]] = True
            distinct = np.cumsum(first)[k - 1::k]          # distinct vertices after each face
            end = start + max(1, int(np.searchsorted(distinct, max_vertices, side="right")))
        ranges.append((start, end))
        start = end
    return ranges


def split_mesh(mesh: Mesh, max_vertices: int | None, max_faces: int | None) -> list[Mesh]:
    """The triangle (or line, point) mesh as parts within the limits; itself when it fits.
    Part 0 keeps the name, part k is `<name>_<k>`; every per-vertex array goes along."""
    faces = np.asarray(mesh.faces).reshape(len(mesh.faces), -1)
    ranges = part_ranges(faces, max_vertices, max_faces)
    if len(ranges) <= 1:
        return [mesh]
    parts = []
    for k, (start, end) in enumerate(ranges):
        used = np.unique(faces[start:end])                   # ascending: the mesh's order
        parts.append(_subset(mesh, used, np.searchsorted(used, faces[start:end]),
                             mesh.name if k == 0 else f"{mesh.name}_{k}", k, len(ranges)))
    return parts


def _subset(mesh: Mesh, used: np.ndarray, faces: np.ndarray, name: str, k: int, of: int) -> Mesh:
    def take(a):
        return None if a is None else np.asarray(a)[used]

    skin = mesh.skin
    if skin is not None:
        rows = len(mesh.positions)
        skin = Skin(np.asarray(skin.joints).reshape(rows, -1)[used],
                    np.asarray(skin.weights).reshape(rows, -1)[used], skin.skeleton)
    return dataclasses.replace(
        mesh, name=name, positions=take(mesh.positions), faces=faces.astype(np.int32),
        normals=take(mesh.normals), texcoords=[take(t) for t in mesh.texcoords],
        tangents=take(mesh.tangents), bitangents=take(mesh.bitangents),
        colors=[take(c) for c in mesh.colors],
        attributes={key: take(a) if len(a) == len(mesh.positions) else a
                    for key, a in mesh.attributes.items()},
        morph_targets=[MorphTarget(t.name, t.positions[used], take(t.normals), t.relative)
                       for t in mesh.morph_targets],
        skin=skin, metadata={**mesh.metadata, "split_part": [k, of]})


@dataclasses.dataclass(frozen=True)
class Split:
    mesh: int              # the mesh's index in the scene before the split
    name: str
    parts: int
    vertices: int
    faces: int             # triangles, for a polygon mesh
    polygons: int = 0      # its faces of more than 3 corners, triangulated for the split


def split_plan(scene: Scene, max_vertices: int | None, max_faces: int | None) -> list[Split]:
    """The meshes over the limits and how many parts each becomes (a polygon mesh counted
    as its triangles)."""
    out = []
    for i, m in enumerate(scene.meshes):
        sizes, _ = m.corners()
        triangles = int((sizes - 2).clip(0).sum()) if m.primitive == "polygons" else len(sizes)
        if (max_vertices is None or m.num_vertices <= max_vertices) and \
                (max_faces is None or triangles <= max_faces):
            continue
        faces = np.asarray(_triangles(m).faces)
        out.append(Split(i, m.name, len(part_ranges(faces, max_vertices, max_faces)),
                         m.num_vertices, len(faces),
                         int((sizes > 3).sum()) if m.primitive == "polygons" else 0))
    return out


def split_meshes(scene: Scene, max_vertices: int | None, max_faces: int | None) -> Scene:
    """The scene with every mesh over the limits split into parts placed where it was (a
    polygon mesh is triangulated first); the nodes hold every part of their meshes and the
    morph channels of a split mesh play each part."""
    splits = {s.mesh for s in split_plan(scene, max_vertices, max_faces)}
    if not splits:
        return scene
    meshes, renumber = [], {}
    for i, m in enumerate(scene.meshes):
        parts = split_mesh(_triangles(m), max_vertices, max_faces) if i in splits else [m]
        renumber[i] = list(range(len(meshes), len(meshes) + len(parts)))
        meshes += parts
    nodes = [dataclasses.replace(n, meshes=[j for i in n.meshes for j in renumber.get(i, [])])
             for n in scene.nodes]
    animations = [dataclasses.replace(a, channels=[
        part for c in a.channels for part in (
            [dataclasses.replace(c, mesh=j) for j in renumber.get(c.mesh, [])]
            if isinstance(c, MorphChannel) else [c])]) for a in scene.animations]
    return dataclasses.replace(scene, meshes=meshes, nodes=nodes, animations=animations)


def _triangles(m: Mesh) -> Mesh:
    return triangulated(m) if m.primitive == "polygons" else m
