"""Hypothesis strategies for scenes: meshes of every primitive with the attributes the scene
model has (normals, texcoords, colours, materials), for the mapping round trips of any format
that can hold them (scene -> file -> scene)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from modelgram.runtime.scene import Material, Mesh, Scene, Texture

_coord = st.floats(-1e4, 1e4, allow_nan=False, width=32)
_unit = st.floats(0, 1, allow_nan=False, width=32)
_name = st.text(st.characters(min_codepoint=48, max_codepoint=122,
                              whitelist_categories=("Ll", "Lu", "Nd")), min_size=1, max_size=10)


def _array(n: int, k: int, values) -> st.SearchStrategy[np.ndarray]:
    return st.lists(values, min_size=n * k, max_size=n * k).map(
        lambda xs: np.array(xs, np.float32).reshape(n, k))


@st.composite
def meshes(draw, primitives=("triangles", "polygons", "lines", "points"), max_vertices: int = 12,
           materials: int = 0) -> Mesh:
    primitive = draw(st.sampled_from(primitives))
    n = draw(st.integers(3, max_vertices))
    positions = draw(_array(n, 3, _coord))
    corners = {"triangles": 3, "lines": 2, "points": 1}.get(primitive)
    sizes = None
    if primitive == "polygons":
        sizes = np.array(draw(st.lists(st.integers(3, 6), min_size=1, max_size=6)), np.int32)
        faces = np.array(draw(st.lists(st.integers(0, n - 1), min_size=int(sizes.sum()),
                                       max_size=int(sizes.sum()))), np.int32)
    else:
        m = draw(st.integers(1, 8))
        faces = np.array(draw(st.lists(st.integers(0, n - 1), min_size=m * corners,
                                       max_size=m * corners)), np.int32).reshape(m, corners)
    mesh = Mesh(draw(_name), positions=positions, faces=faces, primitive=primitive,
                face_sizes=sizes)
    if primitive in ("triangles", "polygons") and draw(st.booleans()):
        mesh.normals = draw(_array(n, 3, _unit))
    if primitive != "points" and draw(st.booleans()):
        mesh.texcoords = [draw(_array(n, 2, _unit))]
    if draw(st.booleans()):
        rgb = draw(_array(n, 3, _unit))
        mesh.colors = [np.concatenate([rgb, np.ones((n, 1), np.float32)], axis=1)]
    if materials:
        mesh.material = draw(st.integers(0, materials - 1))
    return mesh


@st.composite
def material_lists(draw, max_size: int = 3) -> list[Material]:
    names = draw(st.lists(_name, min_size=1, max_size=max_size, unique=True))
    out = []
    for name in names:
        m = Material(name)
        if draw(st.booleans()):
            m.diffuse = (*draw(st.tuples(_unit, _unit, _unit)), 1.0)
        if draw(st.booleans()):
            m.textures.append(Texture(draw(_name) + ".png", "diffuse"))
        out.append(m)
    return out


@st.composite
def scenes(draw, primitives=("triangles", "polygons", "lines", "points"),
           with_materials: bool = True) -> Scene:
    materials = draw(material_lists()) if with_materials and draw(st.booleans()) else []
    ms = draw(st.lists(meshes(primitives, materials=len(materials)), min_size=1, max_size=3))
    return Scene(meshes=ms, materials=materials)
