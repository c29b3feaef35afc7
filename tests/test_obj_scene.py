"""OBJ <-> scene: meshes per object/group/material, welded corners, triangulation of concave
polygons, smoothing groups, lines and points, materials; and the differential checks against
assimp (`assimp info -r`) and ufbx on every corpus file."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

import modelgram
from modelgram.runtime.scene import Material, Mesh, Scene, Texture
from modelgram.runtime.scene import topology
from modelgram.runtime.scene import conditioners
from modelgram.schemas.obj import scene as obj_scene
from conftest import CORPUS, corpus_files
from peers import assimp_counts, assimp_info, ufbx_child

OBJ_FILES = corpus_files("obj", "*.obj")


def load_text(tmp_path: Path, text: str, name: str = "m.obj", triangulated: bool = False,
              **files) -> Scene:
    """The scene `load` gives (polygons kept), or `to_scene`'s with polygons triangulated."""
    for fname, body in files.items():
        (tmp_path / fname.replace("_", ".")).write_text(body)
    (tmp_path / name).write_text(text)
    if triangulated:
        return obj_scene.to_scene(modelgram.read(tmp_path / name), triangulate_polygons=True)
    return modelgram.load(tmp_path / name)


def plane_area(points: np.ndarray) -> np.ndarray:
    """Twice-signed area vector of a 3D polygon (Newell), as a 3-vector."""
    return np.cross(points, np.roll(points, -1, axis=0)).sum(axis=0) / 2


# -- triangulation -----------------------------------------------------------------------------

def check_triangulation(positions: np.ndarray, polygon: np.ndarray, triangles: np.ndarray):
    """A triangulation of a simple polygon: every triangle turns the polygon's way and their
    areas add up to the polygon's (overlaps or triangles outside would exceed it)."""
    normal = plane_area(positions[polygon])
    area = np.linalg.norm(normal)
    unit = normal / area
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    signed = np.cross(b - a, c - a) @ unit / 2
    assert (signed > -1e-9 * area).all(), "a triangle turns against the polygon"
    assert signed.sum() == pytest.approx(area, rel=1e-9)
    assert len(triangles) == len(polygon) - 2


def test_concave_corpus_polygon_is_triangulated_correctly():
    path = CORPUS / "obj" / "assimp" / "concave_polygon.obj"
    if not path.exists():
        pytest.skip("corpus file missing")
    doc = modelgram.read(path)
    assert modelgram.load(path).meshes[0].face_sizes.tolist() == [66]     # kept as stored
    scene = obj_scene.to_scene(doc, triangulate_polygons=True)
    mesh = scene.meshes[0]
    sizes, index = doc.view("faces")
    assert sizes.tolist() == [66]               # 64 vertices, two of them twice: a slit ring
    assert mesh.num_vertices == 64              # one normal for all: scene vertex i is v i+1
    polygon = index[:, 0]
    check_triangulation(mesh.positions.astype(np.float64), polygon, mesh.faces)
    # a fan from the first corner would not do here
    fan = polygon[np.stack([np.zeros(64, int), np.arange(1, 65), np.arange(2, 66)], axis=1)]
    with pytest.raises(AssertionError):
        check_triangulation(mesh.positions.astype(np.float64), polygon, fan)


@pytest.mark.parametrize("k", [5, 8, 13, 40])
def test_star_and_comb_polygons(k):
    t = np.linspace(0, 2 * np.pi, 2 * k, endpoint=False)
    r = np.where(np.arange(2 * k) % 2, 0.3, 1.0)             # a star: every other corner reflex
    star = np.stack([r * np.cos(t), r * np.sin(t), np.zeros_like(t)], axis=1)
    x = np.repeat(np.arange(k + 1), 2)[1:-1].astype(float)   # a comb: teeth up, gaps down
    comb = np.concatenate([np.stack([x, np.tile([0, 3.0], k), np.zeros(2 * k)], axis=1),
                           [[k, -1, 0], [0, -1, 0]]])
    for shape in (star, comb, star[::-1], star[:, [2, 0, 1]] + [0.5, 7, -3]):
        tri = topology.ear_clip(topology._plane_coords(shape[None])[0])
        check_triangulation(shape, np.arange(len(shape)), np.array(tri))


def test_convex_polygons_are_fanned_and_mixed_sizes_keep_their_order(tmp_path):
    scene = load_text(tmp_path, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                                "s 1\nf 1 2 3 4\nf 2 5 6\nf 2 5 6 3\n", triangulated=True)
    mesh = scene.meshes[0]
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 4, 5], [1, 5, 2]]
    kept = modelgram.load(tmp_path / "m.obj").meshes[0]            # load keeps the polygons
    assert kept.primitive == "polygons" and kept.face_sizes.tolist() == [4, 3, 4]
    assert conditioners.triangulated(kept).faces.tolist() == mesh.faces.tolist()


# -- vertices, normals, groups -----------------------------------------------------------------

def test_corners_are_welded_only_where_they_agree(tmp_path):
    cube = CORPUS / "obj" / "tinyobjloader" / "cube-vertex-w-component.obj"
    doc = modelgram.read(cube)
    scene = modelgram.load(cube)
    sizes, index = doc.view("faces")
    triplets = {tuple(r) for r in index.tolist()}
    assert sum(m.num_vertices for m in scene.meshes) <= len(index)
    for m in scene.meshes:                          # no two scene vertices share a triplet
        rows = np.concatenate([m.positions, m.texcoords[0] if m.texcoords else
                               np.zeros((m.num_vertices, 0))], axis=1)
        assert len(np.unique(rows, axis=0)) == m.num_vertices or m.normals is not None
    assert len(triplets) >= max(m.num_vertices for m in scene.meshes)


def test_smoothing_groups_decide_generated_normals(tmp_path):
    # two quads meeting at a right angle along x = 1
    body = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 0 -1\nv 1 1 -1\n"
    smooth = load_text(tmp_path, body + "s 1\nf 1 2 3 4\nf 2 5 6 3\n", triangulated=True).meshes[0]
    assert smooth.num_vertices == 6                  # shared edge vertices are shared
    shared = smooth.normals[1]                  # between the two faces' normals
    assert shared[0] > 0.1 and shared[2] > 0.1 and abs(shared[1]) < 1e-6
    assert np.allclose(smooth.normals[[0, 3]], [0, 0, 1]) and np.allclose(smooth.normals[4:], [1, 0, 0])
    flat = load_text(tmp_path, body + "s off\nf 1 2 3 4\nf 2 5 6 3\n", triangulated=True).meshes[0]
    kept = load_text(tmp_path, body + "s off\nf 1 2 3 4\nf 2 5 6 3\n").meshes[0]
    assert np.array_equal(kept.normals, flat.normals)      # polygons kept get the same normals
    assert flat.num_vertices == 8                    # each face its own vertices
    first_quad, second_quad = flat.faces[:2].ravel(), flat.faces[2:].ravel()
    assert np.allclose(flat.normals[first_quad], [0, 0, 1])
    assert np.allclose(flat.normals[second_quad], [1, 0, 0])
    split = load_text(tmp_path, body + "s 1\nf 1 2 3 4\ns 2\nf 2 5 6 3\n").meshes[0]
    assert split.num_vertices == 8
    given = load_text(tmp_path, body + "vn 0 1 0\ns off\nf 1//1 2//1 3//1 4//1\n").meshes[0]
    assert np.allclose(given.normals, [0, 1, 0])     # vn wins over smoothing


def test_meshes_per_object_group_material_and_primitive(tmp_path):
    text = ("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"
            "o first\ng a\nusemtl red\nf 1 2 3\nusemtl blue\nf 1 2 3\ng b\nf 1 2 3\nl 1 2 3\np 1 2\n"
            "o second\nusemtl red\nf 1/1 2/1 3/1\n")
    scene = load_text(tmp_path, text, m_mtl="newmtl red\nKd 1 0 0\nd 0.5\nmap_Kd -s 2 2 red.png\n"
                                            "newmtl blue\nKd 0 0 1\nNs 20\n")
    summary = [(m.name, m.primitive, scene.materials[m.material].name, m.num_faces)
               for m in scene.meshes]
    assert summary == [("first a", "triangles", "red", 1), ("first a", "triangles", "blue", 1),
                       ("first b", "triangles", "blue", 1), ("first b", "lines", "blue", 2),
                       ("first b", "points", "blue", 2), ("second", "triangles", "red", 1)]
    red = scene.materials[0]
    assert red.diffuse == (1, 0, 0, 0.5) and red.opacity == 0.5
    assert red.textures[0].path == "red.png" and red.textures[0].options == {"-s": ["2", "2"]}
    assert scene.materials[1].shininess == 20
    assert scene.meshes[-1].texcoords[0].tolist() == [[0, 0]] * 3


def test_vertex_colours_and_point_clouds(tmp_path):
    scene = load_text(tmp_path, "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n")
    assert scene.meshes[0].colors[0].tolist() == [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]]
    cloud = load_text(tmp_path, "v 0 0 0\nv 1 0 0\n")
    assert [(m.primitive, m.num_vertices) for m in cloud.meshes] == [("points", 2)]


def test_zbrush_mrgb_comments_colour_the_vertices(tmp_path):
    scene = load_text(tmp_path, "v 0 0 0\nv 1 0 0\nv 0 1 0\n#MRGB ff0000ff80ff0000\n#MRGB 7f00ff00\n"
                                "f 1 2 3\n")
    colours = scene.meshes[0].colors[0]
    assert np.allclose(colours, [[0, 0, 1, 1], [1, 0, 0, 128 / 255], [0, 1, 0, 127 / 255]])


def test_bad_elements_are_dropped_not_fatal(tmp_path):
    scene = load_text(tmp_path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\nf 1 2\nf 1 2 3\nf 0 1 2\n")
    assert scene.meshes[0].num_faces == 1
    assert scene.meshes[0].metadata["dropped_elements"] == 3


# -- scene -> OBJ + MTL ------------------------------------------------------------------------

def test_scene_to_obj_and_mtl_and_back(tmp_path):
    mesh = Mesh("quad", positions=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
                faces=[[0, 1, 2], [0, 2, 3]], normals=[[0, 0, 1]] * 4,
                texcoords=[np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)], material=0)
    lines = Mesh("edge", positions=[[0, 0, 1], [1, 0, 1]], faces=[[0, 1]], primitive="lines")
    scene = Scene(meshes=[mesh, lines], materials=[Material(
        "paint", diffuse=(0.5, 0.25, 1, 1), shininess=12.5,
        textures=[Texture("tex/paint.png", "diffuse"), Texture("n.png", "normal")])])
    modelgram.save(scene, tmp_path / "out.obj")
    assert (tmp_path / "out.mtl").exists()
    mtl = (tmp_path / "out.mtl").read_text()
    assert mtl == "newmtl paint\nKd 0.5 0.25 1\nNs 12.5\nmap_Kd tex/paint.png\nnorm n.png\n"
    back = modelgram.load(tmp_path / "out.obj")
    assert [(m.name, m.primitive, m.num_faces, m.num_vertices) for m in back.meshes] == \
        [("quad", "triangles", 2, 4), ("edge", "lines", 1, 2)]
    assert np.allclose(back.meshes[0].positions, mesh.positions)
    assert np.allclose(back.meshes[0].texcoords[0], mesh.texcoords[0])
    assert back.materials[0].diffuse == (0.5, 0.25, 1, 1)
    assert modelgram.validate(tmp_path / "out.obj").ok


def test_corpus_scene_round_trip_keeps_geometry(tmp_path):
    for path in OBJ_FILES:
        if "broken" in path.parts:
            continue
        scene = modelgram.load(path)
        out = tmp_path / (path.stem + ".obj")
        modelgram.save(scene, out)
        again = modelgram.load(out)
        got = [(m.primitive, m.num_faces, m.num_vertices) for m in again.meshes]
        assert got == [(m.primitive, m.num_faces, m.num_vertices) for m in scene.meshes], path
        for a, b in zip(scene.meshes, again.meshes):
            assert np.allclose(a.positions, b.positions, equal_nan=True), path


# -- differential: assimp and ufbx -------------------------------------------------------------

def assimp_totals(path: Path) -> dict:
    return assimp_counts(assimp_info(path).stdout)


# Where a reader disagrees with us, and why (spec_notes/obj.md, "Differential checks").
ASSIMP_MESHES = {       # assimp keeps points, lines and faces of one group in one mesh
    "testmixed.obj": 1, "blender_340_line_point_0_obj.obj": 1,
    # ... reads 2-corner faces as lines, where we drop them
    "invalid-face-definition.obj": 2,
    # ... and makes a mesh for a usemtl run with no faces, or for a group's lone usemtl
    "segment.obj": 3, "cube_usemtl.obj": 4,
}
ASSIMP_UNREADABLE = {"malformed.obj", "empty.obj", "invalid-relative-vertex-index.obj",
                     "issue-140-zero-face-idx.obj", "leading-decimal-dot-issue-201.obj",
                     "pbr-mat-ext.obj", "box_UTF16BE.obj"}
ASSIMP_FACES = {        # assimp reads "f 1 2" (2 corners) as a line; we drop it (< 3)
    "invalid-face-definition.obj": 2, "point_cloud.obj": 0}
ASSIMP_CORNERS = {"invalid-face-definition.obj": 3}


def ours(path: Path) -> dict:
    doc = modelgram.read(path)
    scene = obj_scene.to_scene(doc, triangulate_polygons=False)
    undefined = {m.name for m in scene.materials if m.properties.get("undefined")}
    return {"meshes": len(scene.meshes), "faces": sum(m.num_faces for m in scene.meshes),
            "corners": sum(m.metadata["obj_corners"] for m in scene.meshes),
            "library": len(obj_scene._materials(doc)), "undefined": len(undefined),
            "materials": len(scene.materials)}


@pytest.mark.parametrize("path", OBJ_FILES, ids=lambda p: str(p).split("corpus/")[1])
def test_counts_agree_with_assimp(path: Path):
    theirs = assimp_totals(path)
    if path.name in ASSIMP_UNREADABLE:
        assert theirs.get("Meshes", 0) == 0
        return
    assert "Meshes" in theirs, "assimp reads this file"
    mine = ours(path)
    assert theirs["Meshes"] == ASSIMP_MESHES.get(path.name, mine["meshes"])
    assert theirs["Faces"] == ASSIMP_FACES.get(path.name, mine["faces"])
    # assimp -r makes a vertex per corner: our corners, before welding
    assert theirs["Vertices"] == ASSIMP_CORNERS.get(path.name, mine["corners"])
    # assimp lists every library material, each undefined name used, and its default
    # (and none at all when it found no mesh)
    expected = mine["library"] + mine["undefined"] + 1 if theirs["Meshes"] else 0
    assert theirs["Materials"] == expected


# ufbx 0.0.5 segfaults when a freed or collected scene is touched again (pytest's failure
# report walks the locals), and on free and exit: it runs in a child process, one for all
# corpus files, that frees nothing and leaves with os._exit.
UFBX_SCRIPT = """
import json, sys
import ufbx
out, keep = {}, []
for path in sys.argv[1:]:
    try:
        scene = ufbx.load_file(path)
    except Exception as e:
        out[path] = None
        continue
    keep.append(scene)          # never freed: its bindings crash on free and on exit
    meshes = list(scene.meshes)
    keep.append(meshes)
    materials = list(scene.materials)
    keep.append(materials)
    out[path] = {"meshes": len(meshes), "faces": sum(m.num_faces for m in meshes),
                 "corners": sum(m.num_indices for m in meshes),
                 "materials": sorted(m.name for m in materials)}
print(json.dumps(out), flush=True)
import os
os._exit(0)                 # its interpreter teardown crashes too
"""


@pytest.fixture(scope="module")
def ufbx_counts() -> dict:
    return ufbx_child(UFBX_SCRIPT, OBJ_FILES)


UFBX_UNREADABLE = {"empty.obj", "number_formats.obj", "catmark_torus_creases0.obj",
                   "invalid-relative-vertex-index.obj", "smoothing-group-two-squares.obj",
                   "synthetic_missing_position_fail_0_obj.obj"}
UFBX_FACES = {          # ufbx keeps faces we drop: index 0 read as absent, 2-corner faces
    "malformed.obj": 6, "issue-140-zero-face-idx.obj": 2, "invalid-face-definition.obj": 2,
    "box_UTF16BE.obj": 0,   # ufbx reads no UTF-16
    "point_cloud.obj": 0}   # ufbx makes no point mesh of loose vertices
UFBX_CORNERS = {"malformed.obj": 24, "issue-140-zero-face-idx.obj": 6,
                "invalid-face-definition.obj": 3, "box_UTF16BE.obj": 0, "point_cloud.obj": 0}


@pytest.mark.parametrize("path", OBJ_FILES, ids=lambda p: str(p).split("corpus/")[1])
def test_counts_agree_with_ufbx(path: Path, ufbx_counts):
    theirs = ufbx_counts[str(path)]
    if theirs is None:
        assert path.name in UFBX_UNREADABLE, "ufbx reads this file"
        return
    assert path.name not in UFBX_UNREADABLE
    mine = ours(path)
    assert theirs["faces"] == UFBX_FACES.get(path.name, mine["faces"])
    assert theirs["corners"] == UFBX_CORNERS.get(path.name, mine["corners"])
    # the materials usemtl names: the same names
    names = sorted(m.name for m in obj_scene.to_scene(modelgram.read(path)).materials)
    assert theirs["materials"] == ([] if path.name == "box_UTF16BE.obj" else names)


@pytest.mark.parametrize("name", ["spider.obj", "cornell_box.obj", "testmixed.obj",
                                  "concave_polygon.obj", "blender_282_suzanne.obj"])
def test_files_we_write_load_in_assimp_and_ufbx_with_our_counts(name, tmp_path):
    source = next((p for p in OBJ_FILES if p.name == name), None)
    if source is None:
        pytest.skip("corpus file missing")
    scene = modelgram.load(source)
    modelgram.save(scene, tmp_path / "out.obj")
    mine = ours(tmp_path / "out.obj")
    theirs = assimp_totals(tmp_path / "out.obj")
    assert theirs["Faces"] == mine["faces"] == sum(m.num_faces for m in scene.meshes)
    assert theirs["Materials"] == mine["library"] + mine["undefined"] + 1
    import json
    import sys
    if __import__("importlib.util").util.find_spec("ufbx") is None:
        pytest.skip("ufbx (PyPI) is not installed")
    run = subprocess.run([sys.executable, "-c", UFBX_SCRIPT, str(tmp_path / "out.obj")],
                         capture_output=True, text=True, timeout=120)
    assert json.loads(run.stdout)[str(tmp_path / "out.obj")]["faces"] == mine["faces"]
