"""What writers need of a scene, met or refused in one place.

A writer's scene module declares, per format it writes, the needs it has as data:
`NEEDS = {"md2": (TRIANGLES,)}`. The save path (`runtime.api.save`) calls `condition`, which
changes a copy of the scene to meet the needs it can meet without changing what the scene
shows (polygons become triangles); each writer calls `refuse_unmet` on the meshes it writes,
which raises, naming the need, for what no conditioning can give (lines for a triangle format).
What conditioning leaves out (NO_EMPTY) the format's HOLDS says, so convert's plan names it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from modelgram.runtime.errors import UnsupportedOperation
from modelgram.runtime.scene import Mesh, Scene
from modelgram.runtime.scene.topology import triangulate

TRIANGLES = "triangles"          # faces are (m, 3) triangles: polygons are triangulated
ONE_SKELETON = "one skeleton"    # the written meshes' skins all bind the same skeleton
NO_EMPTY = "no empty meshes"     # meshes without vertices or faces are left out
KNOWN = (TRIANGLES, ONE_SKELETON, NO_EMPTY)


def condition(scene: Scene, needs) -> Scene:
    """The scene with what `needs` asks for and a scene can be given: for TRIANGLES, every
    polygon mesh triangulated (convex polygons fanned, concave ones ear-clipped, in face
    order). The scene passed in is not changed; it is returned itself when nothing is to do."""
    _check_known(needs)
    if NO_EMPTY in needs:
        scene = without_empty_meshes(scene)
    if TRIANGLES not in needs or not any(m.primitive == "polygons" for m in scene.meshes):
        return scene
    meshes = [triangulated(m) if m.primitive == "polygons" else m for m in scene.meshes]
    return dataclasses.replace(scene, meshes=meshes)


def without_empty_meshes(scene: Scene) -> Scene:
    """The scene without its meshes of no vertex or no face, the nodes' mesh lists and the
    morph channels renumbered to the meshes that stay (a channel of a mesh left out goes
    with it). The scene itself when it has none."""
    keep = [i for i, m in enumerate(scene.meshes) if len(m.positions) and len(m.faces)]
    if len(keep) == len(scene.meshes):
        return scene
    new = {old: i for i, old in enumerate(keep)}
    nodes = [dataclasses.replace(n, meshes=[new[i] for i in n.meshes if i in new])
             for n in scene.nodes]
    animations = [dataclasses.replace(a, channels=[
        dataclasses.replace(c, mesh=new[c.mesh]) if hasattr(c, "mesh") else c
        for c in a.channels if not hasattr(c, "mesh") or c.mesh in new]) for a in scene.animations]
    return dataclasses.replace(scene, meshes=[scene.meshes[i] for i in keep], nodes=nodes,
                               animations=animations)


def triangulated(mesh: Mesh) -> Mesh:
    """A polygon mesh as triangles over the same vertices, each polygon's triangles in its
    place and winding."""
    sizes, flat = mesh.corners()
    corners, _ = triangulate(sizes, np.arange(len(flat)), mesh.positions[flat])
    return dataclasses.replace(mesh, faces=flat[corners], primitive="triangles", face_sizes=None)


def refuse_unmet(scene: Scene, needs, format: str, meshes=None) -> None:
    """Raise UnsupportedOperation, naming the need, when one of the meshes (indices into
    scene.meshes; all by default) does not meet `needs`."""
    _check_known(needs)
    chosen = range(len(scene.meshes)) if meshes is None else meshes
    if TRIANGLES in needs:
        for i in chosen:
            m = scene.meshes[i]
            if not _is_triangles(m):
                raise UnsupportedOperation(
                    f"{format} needs triangles (it holds triangles only): mesh {i} ({m.name!r}) "
                    f"has {m.primitive}; triangulate it first (save does, for polygons)",
                    path=f"/meshes/{i}/faces")
    if ONE_SKELETON in needs:
        used = sorted({scene.meshes[i].skin.skeleton for i in chosen
                       if scene.meshes[i].skin is not None})
        if len(used) > 1:
            raise UnsupportedOperation(f"{format} needs one skeleton: the meshes' skins use "
                                       f"skeletons {used}", path="/skeletons")


def _is_triangles(m: Mesh) -> bool:
    return m.primitive == "triangles" and m.face_sizes is None and m.faces.ndim == 2 \
        and (m.faces.shape[1] == 3 or not m.faces.size)


def _check_known(needs) -> None:
    unknown = [n for n in needs if n not in KNOWN]
    if unknown:
        raise ValueError(f"unknown writer needs {unknown} (known: {', '.join(KNOWN)})")
