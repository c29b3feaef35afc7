"""Differential read check against trimesh 4 (its COLLADA loader reads through pycollada):
for every corpus file it loads, the triangles of each mesh instance (triangles, polylist and
polygons fan-triangulated, strips and fans as triangles; lines it skips) and the first
instance's corner positions within 1e-6 (spec_notes/collada.md, "Differential checks")."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import modelgram

from conftest import CORPUS

COLLADA_FILES = sorted(p for p in (CORPUS / "collada").rglob("*") if p.suffix.lower() == ".dae")
# what trimesh makes triangles of: pycollada's triangle sets, polylists and polygons (through
# its triangleset(), a fan a polygon), strips and fans
TRIANGULATED = ("triangles", "polylist", "polygons", "tristrips", "trifans")
# trimesh loads these but finds no mesh where we read one: it reads no instance_controller
# (we read the skin's or morph's base mesh), no primitive of shared_array.dae (pycollada's
# ignore=[DaeError] drops the geometry, its sources sharing one float_array), nothing of the
# 1.5 documents pycollada reads no scene of, and cube_emptyTags' empty <library_*> and
# <extra/> tags make pycollada drop its scene
NO_MESH_IN_TRIMESH = {
    "assimp/box_nested_animation.dae", "assimp/broken/box_nested_animation_4286.dae",
    "assimp/library_animation_clips.dae", "assimp/cube_emptyTags.dae",
    "khronos-cts-1.4.1/morph_two_targets.dae", "khronos-cts-1.4.1/shared_array.dae",
    "khronos-cts-1.4.1/skin_1_influence.dae", "khronos-cts-1.5/skin_1_influence.dae",
    "khronos-cts-1.5/simple.dae", "khronos-cts-1.5/position_texcoord_color_normal.dae"}
# trimesh raises on these: 1.3.1 (we refuse it too, with one finding) and two 1.5 documents
TRIMESH_FAILS = {"castle-engine/warnings/cart-collada131-no-matrix.dae",
                 "khronos-cts-1.5/limit.dae", "khronos-cts-1.5/one_formula.dae"}


def _trimesh(path):
    trimesh = pytest.importorskip("trimesh")
    pytest.importorskip("collada")          # trimesh reads COLLADA through pycollada
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return trimesh.load(str(path), process=False, force="scene")


def _triangle_corners(mesh) -> np.ndarray:
    """(3T, 3) positions of a mesh's triangles, polygons fanned from their first corner as
    pycollada's triangleset() does."""
    positions, faces = np.asarray(mesh.positions), np.asarray(mesh.faces).reshape(-1)
    if mesh.primitive == "triangles":
        return positions[faces]
    sizes = np.asarray(mesh.face_sizes)
    starts = np.repeat(np.cumsum(sizes) - sizes, sizes - 2)
    step = np.arange(len(starts)) - np.repeat(np.cumsum(sizes - 2) - (sizes - 2), sizes - 2)
    fans = np.stack([starts, starts + step + 1, starts + step + 2], axis=1)
    return positions[faces[fans.reshape(-1)]]


def _sorted_triangles(corners: np.ndarray) -> np.ndarray:
    """Triangles (rows of 9) in lexicographic order: pycollada lists a strip's even
    triangles before its odd ones."""
    rows = corners.reshape(-1, 9)
    return rows[np.lexsort(rows.T[::-1])]


@pytest.mark.parametrize("path", COLLADA_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_triangles_and_first_positions_equal_trimesh(path):
    name = str(path.relative_to(CORPUS / "collada"))
    if name in TRIMESH_FAILS:
        with pytest.raises(Exception):
            _trimesh(path)
        return
    loaded = _trimesh(path)
    theirs = [loaded.geometry[loaded.graph[n][1]] for n in loaded.graph.nodes_geometry]
    theirs = [g for g in theirs if hasattr(g, "faces") and len(g.faces)]
    scene = modelgram.load(path)
    ours = [scene.meshes[j] for node in scene.nodes for j in node.meshes]
    ours = [m for m in ours if m.metadata.get("collada_primitive") in TRIANGULATED
            and m.num_faces]
    if name in NO_MESH_IN_TRIMESH:
        assert not theirs and ours
        return
    assert sorted(len(g.faces) for g in theirs) == \
        sorted(len(_triangle_corners(m)) // 3 for m in ours)
    if not theirs:
        return
    first = theirs[0]
    want = _sorted_triangles(np.asarray(first.vertices)[np.asarray(first.faces).reshape(-1)])
    candidates = [_sorted_triangles(_triangle_corners(m)) for m in ours]
    # pycollada's triangleset() gives float32 vertices: ours then agree rounded so
    diffs = [min(np.abs(c - want).max(), np.abs(c.astype(np.float32) - want).max())
             for c in candidates if c.shape == want.shape]
    assert diffs and min(diffs) <= 1e-6, diffs
