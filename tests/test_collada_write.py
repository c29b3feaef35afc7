"""Writing COLLADA 1.4.1 from a scene (schemas/collada/write.py): what we write validates
clean against the official XSD (and our semantic checks), loads in assimp and pycollada with
the counts we wrote, and reads back to the scene it came from; corpus files of the other
formats convert to .dae."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

import modelgram
from modelgram.runtime import api, registry
from modelgram.runtime.convert import holds_of, inventory
from modelgram.runtime.scene import Material, Mesh, Node, Scene, Texture

from conftest import CORPUS
from peers import assimp_counts, assimp_info

# a texture's image not beside the written file: a warning, the only finding we allow
MISSING_FILE = "COLLADA_FILE_MISSING"


def _scene() -> Scene:
    rng = np.random.default_rng(7)
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 1.5, 0]], np.float32)
    tri_positions = rng.normal(size=(6, 3)).astype(np.float32)
    normals = rng.normal(size=(6, 3)).astype(np.float32)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    triangles = Mesh("body part", tri_positions, np.array([[0, 1, 2], [3, 4, 5], [0, 2, 4]],
                                                           np.int32),
                     normals=normals,
                     texcoords=[rng.random((6, 2)).astype(np.float32),
                                rng.random((6, 2)).astype(np.float32)],
                     colors=[rng.random((6, 4)).astype(np.float32)], material=0,
                     tangents=np.hstack([normals[:, [1, 2, 0]], np.ones((6, 1), np.float32)]),
                     bitangents=normals[:, [2, 0, 1]].copy())
    polygons = Mesh("lid", quad, np.array([0, 1, 2, 3, 3, 2, 4], np.int32),
                    primitive="polygons", face_sizes=np.array([4, 3], np.int32),
                    texcoords=[quad[:, :2].copy()], material=1)
    lines = Mesh("wire", quad[:4], np.array([[0, 1], [1, 2], [2, 3]], np.int32),
                 primitive="lines", material=2)
    materials = [Material("red/paint 1", diffuse=(1.0, 0.0, 0.0, 1.0)),
                 Material("shiny", diffuse=(0.2, 0.4, 0.6, 1.0), specular=(1.0, 1.0, 1.0, 1.0),
                          shininess=32.0, properties={"shading": "blinn", "reflectivity": 0.5,
                                                      "reflective": (0.1, 0.2, 0.3, 1.0),
                                                      "index_of_refraction": 1.5}),
                 Material("painted", textures=[Texture("paint.png")])]
    move = np.eye(4)
    move[:3, 3] = (1.0, 2.0, 3.0)
    turn = np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], np.float64)
    nodes = [Node("root"), Node("arm", parent=0, transform=move, meshes=[0]),
             Node("left hand", parent=1, transform=turn, meshes=[1, 2])]
    return Scene(meshes=[triangles, polygons, lines], materials=materials, nodes=nodes,
                 metadata={"up_axis": "z", "unit_meter": 0.01, "unit_name": "centimeter"})


@pytest.fixture()
def written(tmp_path):
    scene = _scene()
    out = tmp_path / "model.dae"
    (tmp_path / "paint.png").write_bytes(b"\x89PNG\r\n\x1a\n")      # the texture beside it
    modelgram.save(scene, out)
    return scene, out


def test_collada_writes_scenes():
    spec = registry.get("collada")
    assert spec.writes_scenes
    holds = holds_of(spec)
    # skeletons, skins, morphs, animations, cameras and lights: any number (write_motion.py)
    assert holds.skeletons is holds.cameras is holds.lights is None and holds.skinned
    assert holds.poses and holds.morph_frames and holds.skeleton_animations is None
    assert holds.primitives == ("triangles", "polygons", "lines")


def test_written_file_validates_clean(written):
    _, out = written
    report = modelgram.validate(out)
    codes = [f.code for f in report.findings]
    assert "COLLADA_SCHEMA_UNAVAILABLE" not in codes       # the official XSD did check it
    assert report.ok and not codes, report.to_text()


def test_written_file_is_what_we_wrote(written):
    _, out = written
    doc = modelgram.read(out)
    assert doc.meta["namespace"] == "http://www.collada.org/2005/11/COLLADASchema"
    kinds = [next(k for k in ("triangles", "polylist", "lines") if k in g["mesh"][0])
             for g in doc.data["library_geometries"][0]["geometry"]]
    assert kinds == ["triangles", "polylist", "lines"]
    asset = doc.data["asset"][0]
    assert asset["up_axis"][0]["#text"] == "Z_UP"
    assert asset["unit"][0]["@meter"] == "0.01"


def test_round_trip_keeps_the_scene(written):
    scene, out = written
    back = modelgram.load(out)
    assert len(back.meshes) == len(scene.meshes)
    # the scene's float32s are written as their shortest decimals: read back as float64s,
    # they are the same float32s
    f32 = np.float32
    for a, b in zip(scene.meshes, back.meshes):
        assert b.primitive == a.primitive
        np.testing.assert_array_equal(b.positions.astype(f32), a.positions)
        np.testing.assert_array_equal(b.corners()[0], a.corners()[0])
        np.testing.assert_array_equal(b.corners()[1], a.corners()[1])
        if a.normals is not None:
            np.testing.assert_array_equal(b.normals.astype(f32), a.normals)
        assert len(b.texcoords) == len(a.texcoords)
        for u, v in zip(a.texcoords, b.texcoords):
            np.testing.assert_array_equal(v.astype(f32), u)
        for u, v in ((a.tangents, b.tangents), (a.bitangents, b.bitangents)):
            assert (u is None) == (v is None)
            if u is not None:                       # xyz: a tangent's w is not written
                np.testing.assert_array_equal(v.astype(f32), u[:, :3])
        for u, v in zip(a.colors, b.colors):
            np.testing.assert_array_equal(v.astype(f32), u)
        assert scene.materials[a.material].name == back.materials[b.material].name
    # names that are no xs:NCName ("body part", "red/paint 1") are kept in our <extra>
    assert [m.name for m in back.meshes] == [m.name for m in scene.meshes]
    assert [m.name for m in back.materials] == [m.name for m in scene.materials]
    assert [m.diffuse for m in back.materials[:2]] == [m.diffuse for m in scene.materials[:2]]
    assert back.materials[1].specular == scene.materials[1].specular
    assert back.materials[1].shininess == 32.0
    props = back.materials[1].properties
    assert (props["shading"], props["reflectivity"], props["reflective"],
            props["index_of_refraction"]) == ("blinn", 0.5, (0.1, 0.2, 0.3, 1.0), 1.5)
    assert back.materials[2].textures[0].path == "paint.png"
    assert back.metadata["up_axis"] == "z" and back.metadata["unit_meter"] == 0.01
    # the root is the visual scene; arm and hand keep their transforms and meshes (meshes are
    # read back in the order nodes instance them: here the scene's own)
    assert [n.name for n in back.nodes] == ["root", "arm", "left hand"]
    assert [n.parent for n in back.nodes] == [-1, 0, 1]
    for a, b in zip(scene.nodes, back.nodes):
        np.testing.assert_allclose(b.transform, a.transform, atol=0)
        assert b.meshes == a.meshes


def test_assimp_loads_what_we_wrote(written):
    scene, out = written
    run = assimp_info(out)
    assert run.returncode == 0, run.stdout[-600:] + run.stderr[-600:]
    counts = assimp_counts(run.stdout)
    assert counts["Meshes"] == len(scene.meshes)
    assert counts["Faces"] == sum(m.num_faces for m in scene.meshes)
    assert counts["Materials"] == len(scene.materials)


def _pycollada(path):
    collada = pytest.importorskip("collada")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return collada.Collada(str(path))


def test_pycollada_loads_what_we_wrote(written):
    scene, out = written
    c = _pycollada(out)
    primitives = [p for g in c.geometries for p in g.primitives]
    assert len(primitives) == len(scene.meshes)
    assert len(c.materials) == len(scene.materials)
    for p, m in zip(primitives, scene.meshes):
        assert len(p) == m.num_faces
        want = m.positions[m.corners()[1]]
        got = np.asarray(p.vertex)[np.asarray(p.vertex_index).reshape(-1)]
        np.testing.assert_allclose(got, want, atol=1e-6)


CONVERTED = ("obj/assimp/spider.obj", "md2/assimp/faerie.md2", "md5/katsbits_bob/Bob.md5mesh",
             "ogre/ogre-media/models/robot.mesh.xml")


@pytest.mark.parametrize("name", CONVERTED)
def test_corpus_files_convert_to_collada(name, tmp_path):
    source = CORPUS / name
    out = tmp_path / "out.dae"
    said = []
    plan = api.convert(source, out, "collada", warn=said.append)
    report = modelgram.validate(out)
    assert report.ok, report.to_text()
    assert {f.code for f in report.findings} <= {MISSING_FILE}, report.to_text()
    read, back = api.load(source), api.load(out)
    assert [m.num_faces for m in back.meshes] == [m.num_faces for m in read.meshes
                                                   if m.num_faces and len(m.positions)]
    before, after = inventory(read), inventory(back)
    assert after["meshes"] == before["meshes"] - before["empty_meshes"]
    # skeletons, skins, morph targets and animations are kept (write_motion.py)
    assert [len(k.bones) for k in back.skeletons] == [len(k.bones) for k in read.skeletons]
    assert len(back.animations) == len(read.animations)
    assert not plan.changes("skeletons") and not plan.changes("skinned")
    run = assimp_info(out)
    morphed = [m for m in back.meshes if m.morph_targets]
    if not morphed:
        # assimp 5.2.5 makes no mesh of a morph controller (nor of the CTS morph file):
        # faerie's frames, written as morph targets, leave it "No meshes remaining"
        assert run.returncode == 0, run.stdout[-600:] + run.stderr[-600:]
        assert assimp_counts(run.stdout)["Faces"] == sum(m.num_faces for m in back.meshes)
    c = _pycollada(out)
    assert len([p for g in c.geometries for p in g.primitives if "-target" not in g.id]) == \
        len(back.meshes)
    assert len(c.controllers) == sum(m.skin is not None for m in back.meshes) + len(morphed)
    first = back.meshes[0]
    p = c.geometries[0].primitives[0]
    np.testing.assert_allclose(np.asarray(p.vertex)[np.asarray(p.vertex_index).reshape(-1)],
                               first.positions[first.corners()[1]], atol=1e-6)


def test_daevalidator_finds_nothing(written):
    from test_collada_rules import daevalidator
    _, out = written
    assert daevalidator(out) == set()


COLLADA_FILES = sorted(p for p in (CORPUS / "collada").rglob("*") if p.suffix.lower() == ".dae")
# what a file read from the corpus may bring along: its textures' paths, as they were written
AS_THE_SOURCE_SAYS = {MISSING_FILE, "LINK_OUTSIDE"}


@pytest.mark.parametrize("path", COLLADA_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_corpus_collada_written_again(path, tmp_path):
    """Every corpus document we read, written again from its scene: refused (no mesh: cameras,
    lights, BREP only, empty triangles; NaN / INF texcoords) or clean against the XSD and our
    checks, read back with the same faces and corner positions (within 1e-6), and loaded by
    assimp with the meshes and faces read back."""
    from modelgram.runtime.errors import BuildError, ModelgramError
    try:
        scene = modelgram.load(path)
    except ModelgramError:
        return                                            # the 1.3.1 file
    out = tmp_path / "again.dae"
    try:
        modelgram.save(scene, out)
    except BuildError as refused:
        assert not out.exists() and ("no meshes" in str(refused) or "finite" in str(refused))
        return
    report = modelgram.validate(out)
    # the source's own skin weights not summing to 1 (library_animation_clips) are written so
    said = AS_THE_SOURCE_SAYS | ({"COLLADA_SKIN_WEIGHTS"} & {
        f.code for f in modelgram.validate(path).findings})
    assert {f.code for f in report.findings} <= said, report.to_text()
    assert report.ok
    back = modelgram.load(out)
    kept = [m for m in scene.meshes if m.num_faces and len(m.positions)]
    assert sorted(m.num_faces for m in back.meshes) == sorted(m.num_faces for m in kept)
    corners = [np.sort(m.positions[m.corners()[1]].astype(np.float64), axis=0) for m in kept]
    again = [np.sort(m.positions[m.corners()[1]].astype(np.float64), axis=0) for m in back.meshes]
    np.testing.assert_allclose(np.sort(np.concatenate(again), axis=0),
                               np.sort(np.concatenate(corners), axis=0), atol=1e-6)
    def look(m):
        return (m.name, m.diffuse, m.specular, m.ambient, m.emissive, m.shininess,
                [t.path for t in m.textures if t.semantic == "diffuse"][:1])
    assert [look(m) for m in back.materials] == [look(m) for m in scene.materials]
    def look(m):
        return (m.name, m.diffuse, m.specular, m.ambient, m.emissive, m.shininess,
                [t.path for t in m.textures if t.semantic == "diffuse"][:1])
    assert [look(m) for m in back.materials] == [look(m) for m in scene.materials]
    assert [len(k.bones) for k in back.skeletons] == [len(k.bones) for k in scene.skeletons]
    assert [(a.name, round(a.duration, 6), len(a.channels)) for a in back.animations] == \
        [(a.name, round(a.duration, 6), len(a.channels)) for a in scene.animations]
    assert (len(back.cameras), len(back.lights)) == (len(scene.cameras), len(scene.lights))
    run = assimp_info(out)
    if any(m.morph_targets for m in back.meshes):
        return           # assimp 5.2.5 makes no mesh of a morph controller (as of the source)
    assert run.returncode == 0, run.stdout[-600:] + run.stderr[-600:]
    counts = assimp_counts(run.stdout)
    assert (counts["Meshes"], counts["Faces"]) == \
        (len(back.meshes), sum(m.num_faces for m in back.meshes))


@pytest.mark.parametrize("name", CONVERTED)
def test_trimesh_loads_the_converted_files(name, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    out = tmp_path / "out.dae"
    api.convert(CORPUS / name, out, "collada", warn=lambda line: None)
    back = api.load(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        loaded = trimesh.load(str(out), force="scene")
    geometries = list(loaded.geometry.values())
    # trimesh 4 / 5 reads instance_geometry only: a skinned or morphed mesh (an
    # instance_controller) is not among its geometries
    plain = [m for m in back.meshes if m.skin is None and not m.morph_targets]
    assert len(geometries) == len(plain)
    if not plain:
        return
    # trimesh triangulates: a polygon of k corners is k - 2 triangles
    assert sum(len(g.faces) for g in geometries) == \
        sum(int((m.corners()[0] - 2).sum()) for m in plain)


# -- property: any scene of the kinds COLLADA holds writes clean and reads back ---------------

from hypothesis import HealthCheck, given, settings          # noqa: E402
from hypothesis import strategies as st                      # noqa: E402


@st.composite
def scenes(draw):
    names = st.text(max_size=12)
    meshes = []
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["triangles", "polygons", "lines"]))
        n = draw(st.integers(3, 8))
        positions = np.asarray(draw(st.lists(st.tuples(*[st.floats(-1e6, 1e6, width=32)] * 3),
                                             min_size=n, max_size=n)), np.float32)
        if kind == "polygons":
            sizes = np.asarray(draw(st.lists(st.integers(3, 5), min_size=1, max_size=4)), np.int32)
            faces = np.asarray(draw(st.lists(st.integers(0, n - 1), min_size=int(sizes.sum()),
                                             max_size=int(sizes.sum()))), np.int32)
            mesh = Mesh(draw(names), positions, faces, primitive=kind, face_sizes=sizes)
        else:
            k = 3 if kind == "triangles" else 2
            m = draw(st.integers(1, 4))
            faces = np.asarray(draw(st.lists(st.integers(0, n - 1), min_size=m * k,
                                             max_size=m * k)), np.int32).reshape(m, k)
            mesh = Mesh(draw(names), positions, faces, primitive=kind)
        if draw(st.booleans()):
            mesh.texcoords = [positions[:, :2] / 1e6]
        meshes.append(mesh)
    materials = [Material(draw(names), diffuse=(0.5, 0.25, 1.0, 1.0))
                 for _ in range(draw(st.integers(0, 2)))]
    for mesh in meshes:
        mesh.material = draw(st.sampled_from([None, *range(len(materials))]))
    nodes = [Node(draw(names))]
    for i in range(draw(st.integers(0, 3))):
        nodes.append(Node(draw(names), parent=draw(st.integers(0, len(nodes) - 1))))
    for j in range(len(meshes)):
        nodes[draw(st.integers(0, len(nodes) - 1))].meshes.append(j)
    return Scene(meshes=meshes, materials=materials, nodes=nodes)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(scene=scenes())
def test_any_scene_writes_clean_and_reads_back(scene, tmp_path):
    out = tmp_path / "any.dae"
    modelgram.save(scene, out)
    report = modelgram.validate(out)
    assert not report.findings, report.to_text()
    back = modelgram.load(out)
    assert sorted(m.num_faces for m in back.meshes) == sorted(m.num_faces for m in scene.meshes)
    # names as XML holds them (no control characters); an empty name reads back as the id,
    # and so does a name of white space only (U+0085 too: the XML engine reads a text of
    # white space as formatting)
    def kept(name):
        name = re.sub("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]", "", name)
        return name if name.strip() else ""
    named = [m for m in scene.meshes if kept(m.name)]
    assert sorted(kept(m.name) for m in named) == \
        sorted(b.name for m, b in zip(scene.meshes, back.meshes) if kept(m.name)) or \
        {kept(m.name) for m in named} <= {b.name for b in back.meshes}
    assert {kept(n.name) for n in scene.nodes if kept(n.name)} <= {n.name for n in back.nodes}
