"""Scenes for testing other people's tools: the shapes that trip exporters and importers.

`scenes(...)` draws a Scene whose every knob can be turned off; each edge case is drawn
sometimes, never always, so a campaign mixes ordinary scenes with hard ones, and hypothesis
shrinks a failing scene towards the ordinary (one small triangle mesh, short ASCII names):

    empty_meshes     a mesh without faces (and one without vertices)
    degenerate       faces repeating a corner, and collinear (zero-area) triangles
    polygons         the largest polygon drawn (planar and convex: any triangulation of it
                     covers the same area); 0 or 3: triangles only
    materials        at most this many materials (a mesh each, or shared)
    unmaterialled    meshes without a material (else every mesh has one)
    unicode_names    names outside ASCII (accents, CJK, emoji)
    long_names       the longest name drawn (0: short names only)
    extreme          coordinates up to 1e30 in magnitude, and tiny ones
    denormal         float32 subnormal coordinates (below 1.2e-38)
    uv_sets          at most this many UV sets a mesh
    depth            the deepest node hierarchy (a chain of nodes)
    influences       joints a vertex is skinned to at most (0: no skeleton)
    keys             keyframes of the longest skeletal animation (0: none)
    limits           a format id: meshes at its vertex / face limits (limit - 1 and limit),
                     read from the format's declared limits under its default profile

A scene is what the tool is given once our writer has written it: the harness reads it back
and compares with what the tool made of that file (fuzz/tools.py), so a knob the input format
cannot hold only costs a rejected example.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from modelgram.runtime.scene import (
    Animation, Bone, Material, Mesh, Node, NodeChannel, Scene, Skeleton, Skin, Texture,
)

_ASCII = st.text(st.characters(min_codepoint=48, max_codepoint=122,
                               whitelist_categories=("Ll", "Lu", "Nd")), min_size=1, max_size=8)
_WIDE = st.text(st.characters(whitelist_categories=("Ll", "Lu", "Lo", "Nd", "So"),
                              min_codepoint=0xC0, max_codepoint=0x1FAFF), min_size=1, max_size=8)
_UNIT = st.floats(0, 1, allow_nan=False, width=32)
DENORMAL = float(np.finfo(np.float32).tiny)         # the smallest normal float32


def _sometimes(draw, one_in: int) -> bool:
    """True one time in `one_in`; False is what hypothesis shrinks towards."""
    return draw(st.integers(0, one_in - 1)) == one_in - 1


def names(unicode: bool = False, longest: int = 0) -> st.SearchStrategy[str]:
    """Mesh, material and bone names: short ASCII words, sometimes non-ASCII or long."""
    kinds = [_ASCII]
    if unicode:
        kinds.append(_WIDE)
        kinds.append(st.tuples(_ASCII, _WIDE).map("".join))
    if longest > 8:
        kinds.append(st.integers(9, longest).flatmap(
            lambda n: st.text("abcdefghij_0123456789", min_size=n, max_size=n)))
    return st.one_of(kinds)


def _coordinates(extreme: bool, denormal: bool) -> st.SearchStrategy[float]:
    kinds = [st.floats(-100, 100, allow_nan=False, width=32)]
    if extreme:
        big, small = float(np.float32(1e30)), float(np.float32(1e-6))
        kinds.append(st.floats(-big, big, allow_nan=False, width=32))
        kinds.append(st.floats(-small, small, allow_nan=False, width=32))
    if denormal:
        kinds.append(st.floats(-DENORMAL, DENORMAL, allow_nan=False, allow_subnormal=True,
                               width=32))
    return st.one_of(kinds)


def _array(rows: int, width: int, values) -> st.SearchStrategy[np.ndarray]:
    return st.lists(values, min_size=rows * width, max_size=rows * width).map(
        lambda xs: np.array(xs, np.float32).reshape(rows, width))


def _polygon(centre: np.ndarray, corners: int, radius: float, tilt: float) -> np.ndarray:
    """A planar convex polygon: `corners` points on a circle in a tilted plane."""
    angle = np.linspace(0, 2 * np.pi, corners, endpoint=False)
    ring = np.stack([np.cos(angle), np.sin(angle) * np.cos(tilt), np.sin(angle) * np.sin(tilt)],
                    axis=1)
    return (centre + radius * ring).astype(np.float32)


def _limit_sizes(fmt: str) -> tuple[int | None, int | None]:
    """The vertex and face limits of a mesh in format `fmt` (its default profile)."""
    from modelgram.runtime import registry
    from modelgram.runtime.convert import holds_of, mesh_limits
    spec = registry.get(fmt)
    limits = mesh_limits(spec, holds_of(spec))
    return limits.vertices, limits.faces


@st.composite
def meshes(draw, *, max_vertices: int = 10, max_faces: int = 6, polygons: int = 8,
           degenerate: bool = True, extreme: bool = False, denormal: bool = False,
           uv_sets: int = 1, normals: bool = True, colours: bool = False,
           name=None, limits: tuple[int | None, int | None] = (None, None)) -> Mesh:
    """A mesh of triangles and, when `polygons` > 3, planar convex polygons of up to that
    many corners, every face's corners its own vertices or shared ones."""
    coordinate = _coordinates(extreme, denormal)
    n = draw(st.integers(3, max_vertices))
    big_vertices, big_faces = limits
    at_limit = (big_vertices or big_faces) and _sometimes(draw, 10)
    if at_limit:                                         # limit - 1 or limit vertices / faces
        n = draw(st.sampled_from([v for v in (big_vertices, (big_vertices or 1) - 1) if v]
                                 or [max_vertices]))
    positions = draw(_array(n, 3, coordinate))
    if at_limit:
        m = min(big_faces or n, n) - draw(st.integers(0, 1))
        faces = np.arange(max(m, 1) * 3, dtype=np.int32).reshape(-1, 3) % n
        sizes = None
    else:
        sizes_drawn = draw(st.lists(st.sampled_from([3] * 3 + list(range(4, max(polygons, 3) + 1))),
                                    min_size=1, max_size=max_faces))
        rows = []
        for size in sizes_drawn:
            if size == 3:
                rows.append(np.array(draw(st.lists(st.integers(0, n - 1), min_size=3, max_size=3)),
                                     np.int32) if degenerate else
                            np.array(draw(st.permutations(range(n)))[:3], np.int32))
            else:                                        # its own planar corners
                centre = positions[draw(st.integers(0, n - 1))]
                ring = _polygon(centre, size, draw(st.floats(0.01, 10)), draw(st.floats(0, 3)))
                rows.append(np.arange(len(positions), len(positions) + size, dtype=np.int32))
                positions = np.concatenate([positions, ring])
        if degenerate and _sometimes(draw, 5):  # collinear: zero area, distinct corners
            a, b = positions[0], positions[1]
            line = np.stack([a, (a + b) / 2, b]).astype(np.float32)
            rows.append(np.arange(len(positions), len(positions) + 3, dtype=np.int32))
            positions = np.concatenate([positions, line])
        n = len(positions)
        lengths = np.array([len(r) for r in rows], np.int32)
        if (lengths == 3).all():
            faces, sizes = np.stack(rows), None
        else:
            faces, sizes = np.concatenate(rows), lengths
    mesh = Mesh(draw(name) if name is not None else draw(_ASCII), positions=positions,
                faces=faces, primitive="triangles" if sizes is None else "polygons",
                face_sizes=sizes)
    if normals and draw(st.booleans()):
        v = draw(_array(n, 3, st.floats(-1, 1, width=32)))
        length = np.linalg.norm(v, axis=1, keepdims=True)
        mesh.normals = np.where(length > 1e-3, v / np.maximum(length, 1e-3), [0, 0, 1]).astype(np.float32)
    for _ in range(draw(st.integers(0, uv_sets))):
        mesh.texcoords.append(draw(_array(n, 2, _UNIT)))
    if colours and draw(st.booleans()):
        rgb = draw(_array(n, 3, _UNIT))
        mesh.colors = [np.concatenate([rgb, np.ones((n, 1), np.float32)], axis=1)]
    return mesh


def _empty(name: str, vertices: bool) -> Mesh:
    positions = np.zeros((3 if vertices else 0, 3), np.float32)
    return Mesh(name, positions=positions, faces=np.zeros((0, 3), np.int32))


@st.composite
def _skeleton(draw, bones: int, depth: int, name) -> Skeleton:
    out = Skeleton("skeleton")
    for i in range(bones):
        parent = -1 if i == 0 else draw(st.integers(max(0, i - 1 - depth), i - 1))
        bind = np.eye(4)
        bind[:3, 3] = draw(st.tuples(*[st.floats(-10, 10)] * 3))
        if parent >= 0:
            bind[:3, 3] += out.bones[parent].bind_matrix[:3, 3]
        out.bones.append(Bone(f"{draw(name)}_{i}", parent, bind))
    return out


@st.composite
def scenes(draw, *, max_meshes: int = 3, max_vertices: int = 10, max_faces: int = 6,
           empty_meshes: bool = True, degenerate: bool = True, polygons: int = 8,
           materials: int = 4, unicode_names: bool = True, long_names: int = 64,
           extreme: bool = True, denormal: bool = True, uv_sets: int = 1, normals: bool = True,
           colours: bool = False, depth: int = 0, influences: int = 0, keys: int = 0,
           limits: str | None = None, textures: bool = True,
           unmaterialled: bool = True) -> Scene:
    """A scene with the edge cases the knobs allow (see the module's docstring)."""
    name = names(unicode_names and _sometimes(draw, 4),
                 long_names if _sometimes(draw, 4) else 0)
    wild = _sometimes(draw, 4)               # one scene in four: far or tiny values
    size_limits = _limit_sizes(limits) if limits else (None, None)
    scene = Scene()
    count = draw(st.integers(0 if unmaterialled else 1, max(materials, 1))) \
        if materials or not unmaterialled else 0
    if count:
        for material_name in draw(st.lists(name, min_size=count, max_size=count, unique=True)):
            m = Material(material_name)
            if draw(st.booleans()):
                m.diffuse = (*draw(st.tuples(_UNIT, _UNIT, _UNIT)), 1.0)
            if textures and draw(st.booleans()):
                m.textures.append(Texture(draw(_ASCII) + ".png", "diffuse"))
            scene.materials.append(m)
    for i in range(draw(st.integers(1, max_meshes))):
        if empty_meshes and _sometimes(draw, 8):
            mesh = _empty(draw(name), draw(st.booleans()))
        else:
            mesh = draw(meshes(max_vertices=max_vertices, max_faces=max_faces, polygons=polygons,
                               degenerate=degenerate, extreme=extreme and wild,
                               denormal=denormal and wild, uv_sets=uv_sets, normals=normals,
                               colours=colours, name=name, limits=size_limits))
        if scene.materials:
            mesh.material = draw(st.integers(0, len(scene.materials) - 1))
        scene.meshes.append(mesh)
    for i in range(draw(st.integers(0, depth)) if depth else 0):   # a chain of nodes
        scene.nodes.append(Node(f"node{i}", parent=i - 1))
    if scene.nodes:
        scene.nodes[-1].meshes = list(range(len(scene.meshes)))
    if influences:
        bones = draw(st.integers(1, max(2, influences + 1)))
        scene.skeletons.append(draw(_skeleton(bones, max(depth, 1), _ASCII)))
        for mesh in scene.meshes:
            n = len(mesh.positions)
            k = draw(st.integers(1, influences))
            joints = np.array(draw(st.lists(st.integers(0, bones - 1), min_size=n * k,
                                            max_size=n * k)), np.int32).reshape(n, k)
            weights = draw(_array(n, k, st.floats(0.05, 1, width=32)))
            weights /= np.maximum(weights.sum(axis=1, keepdims=True), 1e-6)
            mesh.skin = Skin(joints, weights.astype(np.float32))
        if keys:
            t = draw(st.integers(2, keys))
            rate = draw(st.sampled_from([24.0, 30.0]))
            times = np.arange(t) / rate
            channels = [NodeChannel("bone", b, times, translations=draw(
                _array(t, 3, st.floats(-5, 5, width=32))) + bone.bind_matrix[:3, 3].astype(np.float32),
                rotations=np.tile(np.float32([0, 0, 0, 1]), (t, 1)))
                for b, bone in enumerate(scene.skeletons[0].bones)]
            scene.animations.append(Animation(draw(_ASCII), float(times[-1]), channels, rate))
    return scene
