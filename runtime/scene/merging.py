"""Meshes merged into one, for formats that hold one mesh (md2): vertices and faces
concatenated, attributes kept where every mesh has them, frames where every mesh has as many,
the materials' textures gathered into one material (a one-mesh format's skins)."""

from __future__ import annotations

import dataclasses

import numpy as np

from modelgram.runtime.scene import MorphChannel, MorphTarget, Node, Scene, Skin
from modelgram.runtime.scene.topology import vertex_normals


def mergeable(scene: Scene) -> list[int]:
    """The meshes a merge takes: triangle or polygon meshes with vertices and faces, whose
    morph targets (frames) are as many as the first one's."""
    faced = [i for i, m in enumerate(scene.meshes)
             if m.primitive in ("triangles", "polygons") and len(m.positions) and len(m.faces)]
    if not faced:
        return []
    frames = len(scene.meshes[faced[0]].morph_targets)
    return [i for i in faced if len(scene.meshes[i].morph_targets) == frames]


def merge_meshes(scene: Scene) -> Scene:
    """The scene with the mergeable meshes as one (first in place of them, the others after
    it, unchanged): faces renumbered, polygons kept as polygons, normals computed for a
    mesh without them when another has them, UV set 0 (zeros for a mesh without), colours
    and skins only where every merged mesh has them (one skeleton), frames target by target,
    and one material holding every merged material's textures (named after the first)."""
    chosen = mergeable(scene)
    if len(chosen) < 2:
        return scene
    meshes = [scene.meshes[i] for i in chosen]
    starts = np.cumsum([0] + [len(m.positions) for m in meshes])
    polygons = any(m.primitive == "polygons" for m in meshes)
    corners = [m.corners() for m in meshes]
    sizes = [s for s, _ in corners]
    faces = np.concatenate([flat + start for (_, flat), start in zip(corners, starts)])
    merged = dataclasses.replace(
        meshes[0], name=meshes[0].name,
        positions=np.concatenate([m.positions for m in meshes]).astype(np.float32),
        faces=(faces if polygons else faces.reshape(-1, 3)).astype(np.int32),
        primitive="polygons" if polygons else "triangles",
        face_sizes=np.concatenate(sizes).astype(np.int32) if polygons else None,
        normals=_normals(meshes), texcoords=_texcoords(meshes), tangents=None, bitangents=None,
        colors=[np.concatenate([m.colors[0] for m in meshes])]
        if all(m.colors for m in meshes) else [],
        attributes={}, material=None, morph_targets=_frames(meshes), skin=_skin(meshes),
        metadata={**meshes[0].metadata, "merged_meshes": [m.name for m in meshes]})
    def used_by(group):
        return list(dict.fromkeys(m.material for m in group if m.material is not None
                                  and 0 <= m.material < len(scene.materials)))

    rest = [m for i, m in enumerate(scene.meshes) if i not in chosen]
    materials = []
    used = used_by(meshes)
    if used:                 # one material: the first's, with every merged one's textures
        materials.append(dataclasses.replace(scene.materials[used[0]], textures=[
            t for i in used for t in scene.materials[i].textures]))
        merged.material = 0
    others = used_by(rest)
    materials += [scene.materials[i] for i in others]
    rest = [dataclasses.replace(m, material=len(materials) - len(others) + others.index(m.material)
                                if m.material in others else None) for m in rest]
    renumber = {old: 0 for old in chosen}
    renumber.update({old: 1 + k for k, old in enumerate(i for i in range(len(scene.meshes))
                                                           if i not in chosen)})
    animations = [dataclasses.replace(a, channels=[
        dataclasses.replace(c, mesh=renumber[c.mesh]) if isinstance(c, MorphChannel) else c
        for c in a.channels if not isinstance(c, MorphChannel) or c.mesh == chosen[0]
        or c.mesh not in chosen]) for a in scene.animations]
    nodes = [Node(merged.name, meshes=[0])] + [Node(m.name, meshes=[1 + k])
                                               for k, m in enumerate(rest)]
    return dataclasses.replace(scene, meshes=[merged, *rest], materials=materials, nodes=nodes,
                               animations=animations)


def _normals(meshes) -> np.ndarray | None:
    if all(m.normals is None for m in meshes):
        return None
    return np.concatenate([m.normals if m.normals is not None else vertex_normals(
        m.positions, _triangles(m)) for m in meshes]).astype(np.float32)


def _triangles(m) -> np.ndarray:
    from modelgram.runtime.scene.conditioners import triangulated
    return triangulated(m).faces if m.primitive == "polygons" else m.faces


def _texcoords(meshes) -> list[np.ndarray]:
    if not any(m.texcoords for m in meshes):
        return []
    return [np.concatenate([m.texcoords[0][:, :2] if m.texcoords else
                            np.zeros((len(m.positions), 2), np.float32) for m in meshes])]


def _frames(meshes) -> list[MorphTarget]:
    out = []
    for k, first in enumerate(meshes[0].morph_targets):
        parts = [m.morph_targets[k] for m in meshes]
        relative = first.relative
        positions = np.concatenate([t.positions if t.relative == relative else
                                    (t.positions - m.positions if relative else
                                     t.positions + m.positions) for t, m in zip(parts, meshes)])
        normals = None if any(t.normals is None for t in parts) else \
            np.concatenate([t.normals for t in parts])
        out.append(MorphTarget(first.name, positions.astype(np.float32), normals, relative))
    return out


def _skin(meshes) -> Skin | None:
    skins = [m.skin for m in meshes]
    if any(s is None for s in skins) or len({s.skeleton for s in skins}) > 1:
        return None
    k = max(np.asarray(s.joints).reshape(len(m.positions), -1).shape[1]
            for s, m in zip(skins, meshes))

    def padded(a, m, dtype):
        a = np.asarray(a, dtype).reshape(len(m.positions), -1)
        return np.pad(a, ((0, 0), (0, k - a.shape[1])))

    return Skin(np.concatenate([padded(s.joints, m, np.int32) for s, m in zip(skins, meshes)]),
                np.concatenate([padded(s.weights, m, np.float32) for s, m in zip(skins, meshes)]),
                skins[0].skeleton)
