"""COLLADA -> scene (schemas/collada/scene.py): geometry, the node tree, materials, and the
differential check against assimp and pycollada (spec_notes/collada.md, "The scene")."""

from __future__ import annotations

import numpy as np
import pytest

import modelgram
from modelgram.runtime.scene.topology import run_triangles
from modelgram.schemas.collada import scene as collada_scene

from conftest import CORPUS, corpus_files

NS = "http://www.collada.org/2005/11/COLLADASchema"


def dae(geometry: str = "", scene: str = "", libraries: str = "", asset: str = "") -> str:
    nodes = scene or ('<node id="n"><instance_geometry url="#g"/></node>' if geometry else "")
    return (f'<?xml version="1.0" encoding="utf-8"?>\n<COLLADA xmlns="{NS}" version="1.4.1">'
            f"<asset>{asset}</asset>{libraries}"
            + (f'<library_geometries><geometry id="g" name="geo"><mesh>{geometry}</mesh>'
               f"</geometry></library_geometries>" if geometry else "")
            + f'<library_visual_scenes><visual_scene id="vs">{nodes}</visual_scene>'
              '</library_visual_scenes><scene><instance_visual_scene url="#vs"/></scene>'
              "</COLLADA>")


def source(sid: str, values, stride: int, params: str = "XYZ", offset: int = 0,
           count: int | None = None) -> str:
    values = list(values)
    count = (len(values) - offset) // stride if count is None else count
    ps = "".join(f'<param name="{p}" type="float"/>' if p != "_" else '<param type="float"/>'
                 for p in params)
    return (f'<source id="{sid}"><float_array id="{sid}-a" count="{len(values)}">'
            f'{" ".join(map(str, values))}</float_array><technique_common>'
            f'<accessor source="#{sid}-a" count="{count}" stride="{stride}" offset="{offset}">'
            f"{ps}</accessor></technique_common></source>")


def to_scene(text: str):
    return collada_scene.to_scene(modelgram.parse(text.encode(), "collada"))


QUAD = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]
POS = source("pos", QUAD, 3) + '<vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>'
UV = source("uv", [0, 0, 1, 0, 1, 1, 0, 1], 2, "ST")
NRM = source("nrm", [0, 0, 1], 3)


# -- geometry -------------------------------------------------------------------------------

def test_triangles_weld_corners_by_their_index_tuples():
    # two triangles of a quad; the uv of corner 2 differs between them (a seam)
    s = to_scene(dae(POS + UV + NRM +
                     '<triangles count="2" material="m"><input semantic="VERTEX" source="#v" offset="0"/>'
                     '<input semantic="NORMAL" source="#nrm" offset="1"/>'
                     '<input semantic="TEXCOORD" source="#uv" offset="2" set="0"/>'
                     "<p>0 0 0 1 0 1 2 0 2  0 0 0 2 0 3 3 0 3</p></triangles>"))
    (m,) = s.meshes
    assert m.primitive == "triangles" and m.faces.shape == (2, 3)
    assert m.num_vertices == 5                  # (2, uv 2) and (2, uv 3) are two vertices
    assert m.metadata["collada_material"] == "m"
    np.testing.assert_array_equal(m.positions[m.faces].reshape(-1, 3),
                                  np.array(QUAD).reshape(4, 3)[[0, 1, 2, 0, 2, 3]])
    np.testing.assert_array_equal(m.texcoords[0][m.faces[1]], [[0, 0], [0, 1], [0, 1]])
    np.testing.assert_array_equal(m.normals, np.tile([0, 0, 1], (5, 1)))


def test_accessor_stride_offset_and_unnamed_params():
    # stride 4 with an unnamed param skipped, offset 2 into the array
    values = [9, 9] + [v for i in range(4) for v in (QUAD[3 * i], 7, QUAD[3 * i + 1], QUAD[3 * i + 2])]
    src = source("pos", values, 4, "X_YZ", offset=2)
    s = to_scene(dae(src + '<vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>'
                     '<polylist count="1"><input semantic="VERTEX" source="#v" offset="0"/>'
                     "<vcount>4</vcount><p>0 1 2 3</p></polylist>"))
    (m,) = s.meshes
    np.testing.assert_array_equal(m.positions, np.array(QUAD).reshape(4, 3))
    assert m.primitive == "polygons" and m.face_sizes.tolist() == [4]


def test_polylist_keeps_polygons_and_mixed_sizes():
    s = to_scene(dae(POS + '<polylist count="2"><input semantic="VERTEX" source="#v" offset="0"/>'
                     "<vcount>4 3</vcount><p>0 1 2 3 0 1 2</p></polylist>"))
    (m,) = s.meshes
    assert m.face_sizes.tolist() == [4, 3] and m.faces.tolist() == [0, 1, 2, 3, 0, 1, 2]
    assert m.num_vertices == 4


def _area(points, triangles):
    a, b, c = (points[triangles[:, k]] for k in range(3))
    return np.linalg.norm(np.cross(b - a, c - a), axis=1) / 2


def test_polygons_with_holes_are_cut_into_triangles():
    # a 4 x 4 square with two 1 x 1 square holes (wound either way), and a plain triangle
    ring = [0, 0, 0, 4, 0, 0, 4, 4, 0, 0, 4, 0]
    hole = [1, 1, 0, 2, 1, 0, 2, 2, 0, 1, 2, 0]
    other = [2.5, 2.5, 0, 2.5, 3.5, 0, 3.5, 3.5, 0, 3.5, 2.5, 0]
    pos = source("pos", ring + hole + other, 3) + \
        '<vertices id="v"><input semantic="POSITION" source="#v-p"/></vertices>'
    pos = pos.replace('id="pos"', 'id="v-p"')
    s = to_scene(dae(pos + '<polygons count="2"><input semantic="VERTEX" source="#v" offset="0"/>'
                     "<p>0 1 2</p><ph><p>0 1 2 3</p><h>4 5 6 7</h><h>8 9 10 11</h></ph>"
                     "</polygons>"))
    (m,) = s.meshes
    assert m.primitive == "triangles" and m.metadata["collada_holes_cut"] == 1
    assert "unsupported" not in m.metadata
    tris = m.faces[1:]
    area = _area(m.positions.astype(np.float64), tris)
    assert np.isclose(area.sum(), 16 - 2) and (area > 1e-9).all()
    centres = m.positions[tris].mean(axis=1)
    inside_hole = ((centres[:, 0] > 1) & (centres[:, 0] < 2) & (centres[:, 1] > 1) &
                   (centres[:, 1] < 2))
    assert not inside_hole.any()
    assert len(tris) == 12 + 2 * 2 - 2          # n + 2h - 2 for n corners in all, h holes


def test_holes_that_cannot_be_cut_are_said_so():
    s = to_scene(dae(POS + '<polygons count="2"><input semantic="VERTEX" source="#v" offset="0"/>'
                     "<p>0 1 2</p><ph><p>0 1 2 3</p><h>0 1 9</h></ph></polygons>"))
    (m,) = s.meshes
    assert m.face_sizes.tolist() == [3, 4]
    assert "holes" in m.metadata["unsupported"][0]


def test_strips_and_fans_equal_run_triangles():
    sizes = np.array([5, 3, 4])
    for kind in ("strip", "fan"):
        got = collada_scene.strip_triangles(kind, sizes)
        starts = np.concatenate(([0], np.cumsum(sizes)[:-1]))
        want = np.concatenate([run_triangles(kind, np.arange(s, s + n)) for s, n in zip(starts, sizes)])
        np.testing.assert_array_equal(got, want)
    s = to_scene(dae(POS + '<tristrips count="1"><input semantic="VERTEX" source="#v" offset="0"/>'
                     "<p>0 1 3 2</p></tristrips>"
                     '<trifans count="1"><input semantic="VERTEX" source="#v" offset="0"/>'
                     "<p>0 1 2 3</p></trifans>"))
    strip, fan = s.meshes
    assert strip.faces.tolist() == [[0, 1, 3], [3, 1, 2]]     # scene vertices in index order
    assert fan.faces.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_lines_and_linestrips_are_segments():
    s = to_scene(dae(POS + '<lines count="2"><input semantic="VERTEX" source="#v" offset="0"/>'
                     "<p>0 1 2 3</p></lines>"
                     '<linestrips count="1"><input semantic="VERTEX" source="#v" offset="0"/>'
                     "<p>0 1 2 3</p></linestrips>"))
    lines, strip = s.meshes
    assert lines.primitive == strip.primitive == "lines"
    assert lines.faces.tolist() == [[0, 1], [2, 3]]
    assert strip.faces.tolist() == [[0, 1], [1, 2], [2, 3]]


def test_texcoord_sets_and_colours():
    col = source("col", [1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1], 3, "RGB")
    s = to_scene(dae(POS + UV + col +
                     '<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/>'
                     '<input semantic="TEXCOORD" source="#uv" offset="0" set="1"/>'
                     '<input semantic="TEXCOORD" source="#uv" offset="1" set="0"/>'
                     '<input semantic="COLOR" source="#col" offset="1"/>'
                     "<p>0 3 1 2 2 1</p></triangles>"))
    (m,) = s.meshes
    assert len(m.texcoords) == 2 and m.metadata["collada_sets"]["TEXCOORD"] == [1, 0]
    np.testing.assert_array_equal(m.texcoords[0], [[0, 0], [1, 0], [1, 1]])
    np.testing.assert_array_equal(m.texcoords[1], [[0, 1], [1, 1], [1, 0]])
    np.testing.assert_array_equal(m.colors[0], [[1, 1, 1, 1], [0, 0, 1, 1], [0, 1, 0, 1]])


def test_one_mesh_per_primitive_with_its_symbol():
    tri = '<triangles count="1" material="{}"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>'
    s = to_scene(dae(POS + tri.format("a") + tri.format("b")))
    assert [m.metadata["collada_material"] for m in s.meshes] == ["a", "b"]


CORPUS_FILES = [p for p in corpus_files("collada", "*") if p.suffix.lower() in (".dae", ".xml")
                and p.name != "cart-collada131-no-matrix.dae"]      # 1.3.1: not read


@pytest.mark.parametrize("path", CORPUS_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_every_corpus_file_loads(path):
    s = modelgram.load(path)
    for m in s.meshes:
        if m.num_faces:
            assert 0 <= m.faces.min() and m.faces.max() < m.num_vertices, path
        assert m.positions.shape == (m.num_vertices, 3)


# -- the node tree and transforms -------------------------------------------------------------

def _rot_z(deg):
    a = np.radians(deg)
    m = np.eye(4)
    m[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    return m


def test_transforms_apply_in_document_order():
    node = ('<node id="n"><translate>1 2 3</translate><rotate>0 0 1 90</rotate>'
            '<scale>2 2 2</scale><translate>1 0 0</translate>'
            '<matrix>1 0 0 5 0 1 0 6 0 0 1 7 0 0 0 1</matrix></node>')
    s = to_scene(dae(scene=node))
    t = np.eye(4)
    t[:3, 3] = (1, 2, 3)
    sc = np.diag([2.0, 2, 2, 1])
    t2 = np.eye(4)
    t2[0, 3] = 1
    mx = np.eye(4)
    mx[:3, 3] = (5, 6, 7)                       # row-major: translation in the last column
    np.testing.assert_allclose(s.nodes[1].transform, t @ _rot_z(90) @ sc @ t2 @ mx, atol=1e-12)


def test_lookat_and_skew():
    m = collada_scene.transform_matrix("lookat", np.array([0, 0, 5, 0, 0, 0, 0, 1, 0.0]))
    np.testing.assert_allclose(m, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5], [0, 0, 0, 1]],
                               atol=1e-12)         # at (0 0 5) looking down -z: no rotation
    m = collada_scene.transform_matrix("lookat", np.array([5, 0, 0, 0, 0, 0, 0, 1, 0.0]))
    np.testing.assert_allclose(m[:3, :3] @ [0, 0, -1], [-1, 0, 0], atol=1e-12)
    m = collada_scene.transform_matrix("skew", np.array([45, 0, 1, 0, 1, 0, 0.0]))
    np.testing.assert_allclose(m[:3, :3] @ [0, 2, 0], [2, 2, 0], atol=1e-12)  # x += tan45 * y


def test_hierarchy_instance_node_and_bind_material():
    libraries = ('<library_nodes><node id="lib"><translate>0 0 1</translate>'
                 '<instance_geometry url="#g"><bind_material><technique_common>'
                 '<instance_material symbol="s" target="#red"/></technique_common>'
                 "</bind_material></instance_geometry></node></library_nodes>"
                 '<library_effects><effect id="fx"><profile_COMMON><technique sid="t"><phong>'
                 "<diffuse><color>1 0 0 1</color></diffuse><shininess><float>20</float></shininess>"
                 "</phong></technique></profile_COMMON></effect></library_effects>"
                 '<library_materials><material id="blue" name="Blue"><instance_effect url="#fx"/>'
                 '</material><material id="red" name="Red"><instance_effect url="#fx"/></material>'
                 "</library_materials>")
    tree = ('<node id="a" name="A"><node id="b" name="B"><instance_node url="#lib"/></node>'
            '<instance_geometry url="#g"><bind_material><technique_common>'
            '<instance_material symbol="s" target="#blue"/></technique_common></bind_material>'
            "</instance_geometry></node>")
    tri = ('<triangles count="1" material="s"><input semantic="VERTEX" source="#v" offset="0"/>'
           "<p>0 1 2</p></triangles>")
    s = to_scene(dae(POS + tri, scene=tree, libraries=libraries,
                     asset='<unit meter="0.01" name="centimeter"/><up_axis>Z_UP</up_axis>'))
    names = [(n.name, n.parent) for n in s.nodes]
    assert names == [("vs", -1), ("A", 0), ("B", 1), ("lib", 2)]
    assert [m.name for m in s.materials] == ["Blue", "Red"]
    assert s.materials[1].diffuse == (1, 0, 0, 1) and s.materials[1].shininess == 20
    # one geometry, bound to two materials: two meshes sharing its arrays
    assert len(s.meshes) == 2
    assert s.nodes[1].meshes == [0] and s.nodes[3].meshes == [1]
    assert [m.material for m in s.meshes] == [0, 1]
    assert s.metadata["up_axis"] == "z" and s.metadata["unit_meter"] == 0.01
    assert s.metadata["unit_name"] == "centimeter"


def test_textures_through_sampler_surface_and_image():
    libraries = ('<library_images><image id="img"><init_from>tex/duck.png</init_from></image>'
                 '</library_images><library_effects><effect id="fx"><profile_COMMON>'
                 '<newparam sid="surf"><surface type="2D"><init_from>img</init_from></surface></newparam>'
                 '<newparam sid="samp"><sampler2D><source>surf</source></sampler2D></newparam>'
                 '<technique sid="t"><lambert><emission><color>0 0 0 1</color></emission>'
                 '<diffuse><texture texture="samp" texcoord="UV0"/></diffuse>'
                 '</lambert></technique></profile_COMMON></effect></library_effects>'
                 '<library_materials><material id="m"><instance_effect url="#fx"/></material>'
                 "</library_materials>")
    s = to_scene(dae(scene='<node id="n"/>', libraries=libraries))
    (m,) = s.materials
    assert m.properties["shading"] == "lambert" and m.emissive == (0, 0, 0, 1)
    (t,) = m.textures
    assert (t.path, t.semantic, t.options["texcoord"]) == ("tex/duck.png", "diffuse", "UV0")


# -- differential: assimp and pycollada --------------------------------------------------------
# Every difference is explained here and in spec_notes/collada.md ("The scene", "Differential
# checks").

def assimp_view(scene) -> tuple:
    """Our (meshes, faces, corners, materials) as `assimp info -r` counts them: polygons as
    stored, strips as triangles, a fan as one polygon; a vertex per corner."""
    faces = corners = 0
    for m in scene.meshes:
        kind = m.metadata["collada_primitive"]
        faces += m.metadata["collada_runs"] if kind == "trifans" else m.num_faces
        corners += m.faces.size if kind in ("tristrips", "linestrips") else \
            m.metadata["collada_corners"]
    return len(scene.meshes), faces, corners, len(scene.materials)


# assimp 5.2.5 cannot load these: UTF-16 (it reads the bytes as UTF-8), "  0.0 0.0 0.0 1.0  "
# in library_animation_clips.dae ("does not start with digit"), and the CTS 1.5 files it
# fails on (limit, one_formula: physics/formula only; simple and
# position_texcoord_color_normal: 1.5 <init_from><ref>)
ASSIMP_UNREADABLE = {"assimp/cube_UTF16LE.dae", "assimp/library_animation_clips.dae",
                     "khronos-cts-1.5/limit.dae", "khronos-cts-1.5/one_formula.dae",
                     "khronos-cts-1.5/simple.dae",
                     "khronos-cts-1.5/position_texcoord_color_normal.dae"}
# assimp finds no mesh and draws the node tree instead (its SkeletonMeshBuilder: one mesh,
# 3 vertices a face, a bone a node, 'SkeletonMaterial' when the file has no material): no geometry (cameras, lights,
# _reference_orthographic_no_geometry), only BREP geometry (CTS 1.5 line, sphere: not mapped
# by us either), a primitive of count 0 (pycollada's empty_triangles: we keep the empty mesh),
# or a morph controller (morph_two_targets: assimp makes no mesh of it; we instance its base
# geometry, unmorphed)
ASSIMP_SKELETON = {"assimp/cameras.dae", "assimp/lights.dae",
                   "khronos-cts-1.4.1/_reference_orthographic_no_geometry.dae",
                   "khronos-cts-1.5/line.dae", "khronos-cts-1.5/sphere.dae",
                   "pycollada/empty_triangles.dae",
                   "pycollada/empty_triangles_with_multiple_ns.dae",
                   "khronos-cts-1.4.1/morph_two_targets.dae"}


def rel(path) -> str:
    return path.relative_to(CORPUS / "collada").as_posix()


ASSIMP_FILES = [p for p in CORPUS_FILES if rel(p) not in ASSIMP_UNREADABLE]


@pytest.mark.parametrize("path", ASSIMP_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_counts_equal_assimp(path):
    from peers import assimp_counts, assimp_info
    run = assimp_info(path)
    assert run.returncode == 0, path
    theirs = assimp_counts(run.stdout)
    scene = modelgram.load(path)
    if rel(path) in ASSIMP_SKELETON:
        # the node tree drawn: one mesh of 3 vertices a face, a bone a node
        ((vertices, faces),) = theirs["per_mesh"]
        assert vertices == 3 * faces and theirs["bones_per_mesh"][0] > 0
        assert all(not m.num_faces for m in scene.meshes) or "morph" in path.name
        return
    meshes, faces, corners, materials = assimp_view(scene)
    assert (meshes, faces, corners) == (theirs["Meshes"], theirs["Faces"], theirs["Vertices"])
    assert theirs["per_mesh"] == [(assimp_view(_alone(m))[2], assimp_view(_alone(m))[1])
                                  for m in scene.meshes]
    if materials == 0:
        # assimp adds its DefaultMaterial when no mesh has one (we add none)
        assert theirs["Materials"] == 1 and all(m.material is None for m in scene.meshes)
    else:
        assert materials == theirs["Materials"]


def _alone(mesh):
    from modelgram.runtime.scene import Scene
    return Scene(meshes=[mesh])


@pytest.mark.parametrize("name", sorted(ASSIMP_UNREADABLE))
def test_assimp_cannot_load_these(name):
    from peers import assimp_info
    (path,) = [p for p in CORPUS_FILES if rel(p) == name]
    assert assimp_info(path).returncode != 0
    assert modelgram.load(path) is not None


def test_assimp_lists_are_current():
    names = {rel(p) for p in CORPUS_FILES}
    assert ASSIMP_UNREADABLE <= names and ASSIMP_SKELETON <= names


def _pycollada(path):
    collada = pytest.importorskip("collada")
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return collada.Collada(str(path), ignore=[collada.common.DaeError])


# pycollada 0.9.3 reads no primitive of shared_array.dae's geometry (its <source>s share one
# float_array, which pycollada's ignore=[DaeError] skips), and no 1.5 <material> (it reads
# 1.4's effects only: CTS 1.5 simple, position_texcoord_color_normal)
PYCOLLADA_NO_PRIMITIVES = {"khronos-cts-1.4.1/shared_array.dae"}
PYCOLLADA_NO_MATERIALS = {"khronos-cts-1.5/simple.dae",
                          "khronos-cts-1.5/position_texcoord_color_normal.dae"}


@pytest.mark.parametrize("path", CORPUS_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_primitives_materials_and_positions_equal_pycollada(path):
    c = _pycollada(path)
    doc = modelgram.read(path)
    from modelgram.schemas.collada.rules import ids_of
    ours, _ = collada_scene.library_meshes(doc.data, ids_of(doc.data))
    ours = [m for ms in ours.values() for m in ms]
    theirs = [p for g in c.geometries for p in g.primitives]
    name = rel(path)
    if name in PYCOLLADA_NO_PRIMITIVES:
        assert not theirs and ours
        return
    assert len(ours) == len(theirs), name
    scene = collada_scene.to_scene(doc)
    if name in PYCOLLADA_NO_MATERIALS:
        assert not c.materials and scene.materials
    else:
        assert len(scene.materials) == len(c.materials), name
    if not theirs or theirs[0].vertex_index is None or not len(theirs[0].vertex_index):
        assert not ours or not ours[0].num_faces       # pycollada's empty_triangles: count 0
        return
    p, m = theirs[0], ours[0]
    want = np.asarray(p.vertex)[np.asarray(p.vertex_index).reshape(-1)]
    got = m.positions[m.faces.reshape(-1)]
    if m.metadata["collada_primitive"] == "tristrips":
        # pycollada lists a strip's even triangles, then its odd ones (same windings): compare
        # the triangles as a set
        got, want = (np.sort(t.reshape(-1, 9).view([("", t.dtype)] * 9), axis=0)
                     .view(t.dtype).reshape(-1, 3) for t in (got.astype(np.float64), want.astype(np.float64)))
    np.testing.assert_allclose(got, want, atol=1e-6, err_msg=name)
    if m.metadata["collada_primitive"] == "tristrips":
        return
    corners = m.faces.reshape(-1)
    if p.normal is not None and m.normals is not None:
        want = np.asarray(p.normal)[np.asarray(p.normal_index).reshape(-1)]
        np.testing.assert_allclose(m.normals[corners], want, atol=1e-6, err_msg=name)
    if len(p.texcoordset) and m.texcoords:
        want = np.asarray(p.texcoordset[0])[np.asarray(p.texcoord_indexset[0]).reshape(-1)]
        got = m.texcoords[0][corners][:, :want.shape[1]]
        if name == "khronos-cts-1.4.1/NaN.dae":
            # its texcoords are all NaN: we keep them (COLLADA_FLOAT_FINITE warns), pycollada
            # reads them as 0
            assert np.isnan(got).all() and not want.any()
            return
        np.testing.assert_allclose(got, want, atol=1e-6, err_msg=name)


def _pycollada_nodes(nodes, out):
    import collada
    for n in nodes:
        if isinstance(n, collada.scene.Node):
            out.setdefault(n.id, n.matrix)
            _pycollada_nodes(n.children, out)
    return out


@pytest.mark.parametrize("path", CORPUS_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_node_transforms_equal_pycollada(path):
    c = _pycollada(path)
    if c.scene is None:
        return
    theirs = _pycollada_nodes(c.scene.nodes, {})
    scene = modelgram.load(path)
    ours = {n.metadata.get("collada_id"): n.transform for n in scene.nodes[1:]}
    compared = 0
    for id_, matrix in theirs.items():
        if id_ in ours:
            np.testing.assert_allclose(ours[id_], matrix, atol=1e-5, rtol=1e-5, err_msg=id_)
            compared += 1
    assert compared or not theirs


def test_the_scene_mapping_writes_too(tmp_path):
    from modelgram.runtime import registry
    spec = registry.get("collada")
    assert spec.scene and spec.writes_scenes      # more in tests/test_collada_write.py
    scene = modelgram.load(CORPUS / "collada/assimp/duck.dae")
    modelgram.save(scene, tmp_path / "again.dae")
    assert modelgram.load(tmp_path / "again.dae").counts() == scene.counts()


def test_hostile_documents_give_a_scene_or_our_error():
    """Numbers in tags and attributes replaced (negative offsets and strides, huge counts,
    indices past their sources), elements dropped, lists cut or doubled: to_scene returns a
    scene or raises modelgram's own error, never another exception."""
    import copy
    import random
    import re

    from modelgram.runtime.errors import ModelgramError
    rng = random.Random(15)
    files = [p for p in CORPUS_FILES if p.stat().st_size < 100_000]
    for path in files:
        data = path.read_bytes()
        for _ in range(4):
            b = bytearray(data)
            for _ in range(rng.randrange(1, 6)):
                spans = [m.span() for m in re.finditer(rb"\d+", bytes(b))]
                s, e = spans[rng.randrange(len(spans))]
                b[s:e] = rng.choice([b"0", b"-1", b"999999999", b"3", b"nan", b"x"])
            try:
                doc = modelgram.parse(bytes(b), "collada")
            except ModelgramError:
                continue
            try:
                collada_scene.to_scene(doc)
            except ModelgramError:
                pass
        base = modelgram.parse(data, "collada")
        for _ in range(4):
            doc = copy.deepcopy(base)
            mutate(doc.data, rng, ["", "-5", "#nothing", "99999999"])
            try:
                collada_scene.to_scene(doc)
            except ModelgramError:
                pass


def mutate(data: dict, rng, attributes: list[str], arrays: bool = False) -> None:
    """1 to 4 random edits of a document's data: an attribute set to one of `attributes`,
    an array cut (with `arrays`, also doubled or given a wild value), an element dropped."""
    elements = list(_walk(data))
    for _ in range(rng.randrange(1, 5)):
        d = rng.choice(elements)
        keys = [k for k in d if k != "#order"]
        if not keys:
            continue
        k = rng.choice(keys)
        if k.startswith("@"):
            d[k] = rng.choice(attributes)
        elif isinstance(d[k], np.ndarray):
            a, pick = d[k], rng.randrange(3) if arrays else 0
            if pick == 0:
                d[k] = a[:rng.randrange(len(a) + 1)]
            elif pick == 1 and a.dtype.kind in "if" and len(a):
                a = a.copy()
                a[rng.randrange(len(a))] = rng.choice([-1, 10 ** 9, 3])
                d[k] = a
            else:
                d[k] = np.concatenate([a, a])
        else:
            del d[k]


def _walk(d):
    pending = [d]
    while pending:
        d = pending.pop()
        yield d
        pending.extend(x for v in d.values() if isinstance(v, list) for x in v
                       if isinstance(x, dict))
