"""md2 <-> scene: the mapping against the document's views and against assimp, qdata-style
encoding (quantisation, normals, st, GL commands), limits, and the generic topology helpers."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import modelgram
import shapes
from modelgram.runtime import registry
from modelgram.runtime.binary import decode_runs
from modelgram.runtime.errors import LimitError, ModelgramError
from modelgram.runtime.scene import Material, Mesh, MorphTarget, Scene, Texture
from modelgram.schemas.md2.scene import from_scene, to_scene
from modelgram.runtime.scene.topology import run_triangles, strips_and_fans, vertex_normals
from modelgram.schemas.md2 import md2

SPEC = registry.get("md2")
CORPUS = Path(__file__).parents[2] / "shared" / "corpus"
FAERIE = CORPUS / "md2" / "assimp" / "faerie.md2"


@pytest.fixture(scope="module")
def faerie() -> Path:
    if not FAERIE.is_file():
        pytest.skip(f"shared corpus file not found at {FAERIE}")
    return FAERIE



# -- test scenes -------------------------------------------------------------------------------

def torus(rows=10, cols=14, frames=3, normals=True) -> Scene:
    """A UV-mapped torus with both seams duplicated (so welding has work to do), its corners
    counter-clockwise seen from outside, and `frames` distinct morph targets."""
    t = shapes.torus(rows, cols)
    base, normal, uv, faces = t.positions, t.normals, t.uvs, t.faces
    bulge = np.sin(t.angle_u).reshape(-1, 1)
    targets = [MorphTarget(f"bend{k + 1}", base * (1 + 0.1 * k * bulge) + [k, 0.5 * k, 0],
                           normal if normals else None) for k in range(frames)]
    mesh = Mesh("torus", base, faces, normals=normal if normals else None, texcoords=[uv],
                morph_targets=targets)
    return Scene(meshes=[mesh])


def ribbon(num_vertices: int, num_faces: int | None = None, frames: int = 1) -> Scene:
    """A zigzag strip of distinct vertices; its triangles repeated up to `num_faces`."""
    k = np.arange(num_vertices)
    positions = np.stack([k // 2, k % 2, np.zeros(num_vertices)], 1)
    t = np.arange(num_vertices - 2)
    faces = np.stack([t, t + 1, t + 2], 1)
    faces[1::2] = faces[1::2][:, [1, 0, 2]]
    if num_faces is not None:
        faces = np.resize(faces, (num_faces, 3))
    targets = [MorphTarget(f"f{n}", positions + [0, 0, n]) for n in range(frames)] if frames > 1 else []
    return Scene(meshes=[Mesh("ribbon", positions, faces, morph_targets=targets)])


def canonical(triangles: np.ndarray) -> np.ndarray:
    """Triangles turned to start at their smallest corner (keeping the winding), sorted."""
    t = np.asarray(triangles)
    turn = (np.argmin(t, axis=1)[:, None] + np.arange(3)) % 3
    turned = np.take_along_axis(t, turn, axis=1)
    return turned[np.lexsort(turned.T[::-1])]


def gl_triangles(doc) -> np.ndarray:
    runs, problems = decode_runs(md2.glcmds, doc["glcmds"])
    assert problems == []
    return np.concatenate([run_triangles(r.kind, r.items["index_xyz"]) for r in runs])


# -- md2 -> scene ------------------------------------------------------------------------------

def test_to_scene_of_faerie_matches_the_document_views(faerie):
    doc = modelgram.read(faerie)
    scene = to_scene(doc)
    mesh = scene.meshes[0]
    tris = doc["tris"]
    corners = mesh.faces[:, ::-1]                     # scene faces are md2's, reversed
    pairs = np.stack([tris["index_xyz"], tris["index_st"]], -1).reshape(-1, 2)
    assert mesh.num_vertices == len(np.unique(pairs, axis=0)) == 503
    assert mesh.num_faces == doc["num_tris"] == 654
    assert mesh.faces.dtype == np.int32

    positions, normals, uvs = doc.view("positions"), doc.view("normals"), doc.view("uvs")
    np.testing.assert_array_equal(mesh.positions[corners], positions[0][tris["index_xyz"]])
    np.testing.assert_array_equal(mesh.normals[corners], normals[0][tris["index_xyz"]])
    st = uvs[tris["index_st"]]
    np.testing.assert_allclose(mesh.texcoords[0][corners], np.stack([st[..., 0], 1 - st[..., 1]], -1),
                               atol=1e-6)
    morphed = np.stack([t.positions for t in mesh.morph_targets])
    np.testing.assert_array_equal(morphed[:, corners], positions[:, tris["index_xyz"]])
    assert [t.name for t in mesh.morph_targets] == doc.view("frame_names")

    animations = {a.name: a for a in scene.animations}
    assert list(animations)[:3] == ["stand", "run", "attack"]
    stand = animations["stand"].channels[0]
    np.testing.assert_array_equal(stand.targets, np.arange(40))
    np.testing.assert_allclose(stand.times, np.arange(40) / 10)
    assert animations["stand"].frame_rate == 10 and animations["stand"].duration == pytest.approx(4)
    np.testing.assert_array_equal(np.concatenate([a.channels[0].targets for a in scene.animations]),
                                  np.arange(198))

    assert scene.materials[0].name == "DefaultMaterial" and scene.materials[0].textures == []
    assert scene.nodes[0].meshes == [0] and scene.nodes[0].name == "faerie"
    assert scene.metadata["source_format"] == "md2"
    assert (scene.metadata["skinwidth"], scene.metadata["skinheight"]) == (220, 193)
    assert scene.metadata["frame_names"][39] == "stand40" and scene.metadata["skin_names"] == []


def test_to_scene_agrees_with_assimp(faerie, impasse):
    """Face for face and corner for corner: assimp 5.2 keeps md2 axes in the mesh (its root node
    rotates) and reverses md2's corners, as we do; it duplicates vertices per corner."""
    mesh = to_scene(modelgram.read(faerie)).meshes[0]
    theirs = impasse.load(str(faerie)).meshes[0]
    their_faces = np.asarray(theirs.faces)
    assert len(their_faces) == mesh.num_faces
    np.testing.assert_allclose(mesh.positions[mesh.faces], np.asarray(theirs.vertices)[their_faces],
                               atol=1e-4)
    np.testing.assert_allclose(mesh.normals[mesh.faces], np.asarray(theirs.normals)[their_faces],
                               atol=1e-6)
    # assimp's v is 1 - t / skinheight too: the bottom-left origin.
    their_uv = np.asarray(theirs.texture_coords)[0][:, :2]
    np.testing.assert_allclose(mesh.texcoords[0][mesh.faces], their_uv[their_faces], atol=1e-6)


def test_to_scene_refuses_indices_out_of_range():
    broken = CORPUS / "md2" / "assimp" / "broken" / "malformed_zero_numvertices.md2"
    if not broken.is_file():
        pytest.skip(f"shared corpus file not found at {broken}")
    with pytest.raises(ModelgramError, match="index_xyz is 0, not below 0"):
        to_scene(modelgram.read(broken))


# -- scene -> md2 ------------------------------------------------------------------------------

def test_load_then_save_of_faerie_gives_the_file_back(faerie):
    """Same counts (366 xyz, 487 st, 654 triangles) and, because faerie was packed and stripped
    the way qdata does, the very same bytes, GL commands included."""
    data = faerie.read_bytes()
    doc = from_scene(to_scene(SPEC.parse(data)))
    assert (doc["num_xyz"], doc["num_st"], doc["num_tris"], doc["num_frames"]) == (366, 487, 654, 198)
    assert SPEC.build(doc) == data


def test_encoding_round_trip_is_within_half_a_step():
    scene = torus()
    doc = from_scene(scene)
    report = modelgram.validate(SPEC.build(doc))
    assert report.errors == 0, report.to_text()
    back = SPEC.parse(SPEC.build(doc))
    mesh = scene.meshes[0]
    assert back["num_xyz"] == 10 * 14                  # seam duplicates share one entry
    assert back["num_frames"] == 3 and back.view("frame_names") == ["bend1", "bend2", "bend3"]
    corners = mesh.faces[:, ::-1]
    original = np.stack([t.positions for t in mesh.morph_targets])[:, corners]
    decoded = back.view("positions")[:, back["tris"]["index_xyz"]]
    half_step = back["frames"]["scale"][:, None, None, :] / 2
    assert np.all(np.abs(decoded - original) <= half_step + 1e-5)
    # Each frame spans its whole box, as qdata packs it.
    v = back["frames"]["verts"]["v"]
    assert np.all(v.min(axis=1) == 0) and np.all(v.max(axis=1) == 255)


def test_an_axis_without_extent_packs_to_scale_zero():
    doc = from_scene(ribbon(6, frames=2))                # flat in z in every frame
    assert np.all(doc["frames"]["scale"][:, 2] == 0) and np.all(doc["frames"]["verts"]["v"][..., 2] == 0)
    np.testing.assert_array_equal(doc.view("positions")[:, :, 2], [[0] * 6, [1] * 6])


def test_gl_commands_draw_every_triangle_once():
    doc = from_scene(torus())
    drawn = gl_triangles(doc)
    np.testing.assert_array_equal(canonical(drawn), canonical(doc["tris"]["index_xyz"]))
    runs, _ = decode_runs(md2.glcmds, doc["glcmds"])
    assert {r.kind for r in runs} == {"strip", "fan"}


def test_normals_are_the_best_table_entries():
    scene = torus()
    doc = from_scene(scene)
    mesh = scene.meshes[0]
    given = np.stack([t.normals for t in mesh.morph_targets])[:, mesh.faces[:, ::-1]]
    chosen = md2.NORMALS[doc["frames"]["verts"]["lightnormalindex"][:, doc["tris"]["index_xyz"]]]
    best = (given @ md2.NORMALS.T).max(axis=-1)
    assert np.all(np.einsum("...k,...k", given, chosen) >= best - 1e-6)


def test_missing_normals_are_computed_area_weighted_per_frame_across_seams():
    rows, cols = 10, 14
    with_normals, without = torus(rows, cols), torus(rows, cols, normals=False)
    doc = from_scene(without)
    mesh = without.meshes[0]
    # The torus without its seams: grid vertex (j, i) is welded vertex (j % rows, i % cols).
    j, i = np.divmod(np.arange(mesh.num_vertices), cols + 1)
    welded = (j % rows) * cols + i % cols
    representative = np.unique(welded, return_index=True)[1]
    shapes = np.stack([t.positions for t in mesh.morph_targets])[:, representative]
    computed = vertex_normals(shapes, welded[mesh.faces])
    wanted = computed[:, welded[mesh.faces[:, ::-1]]]
    chosen = md2.NORMALS[doc["frames"]["verts"]["lightnormalindex"][:, doc["tris"]["index_xyz"]]]
    best = (wanted @ md2.NORMALS.T).max(axis=-1)
    assert np.all(np.einsum("...k,...k", wanted, chosen) >= best - 1e-5)
    # On the undeformed first frame the computed normals are nearly the analytic ones.
    analytic = with_normals.meshes[0].normals[representative]
    assert np.min(np.einsum("ij,ij->i", computed[0], analytic)) > 0.95


def test_vertex_normals_weight_faces_by_area():
    positions = np.array([[0, 0, 0], [4, 0, 0], [0, 4, 0], [0, 0, 1], [0, -1, 0]], np.float32)
    faces = np.array([[0, 1, 2], [0, 3, 4]])   # area 8 facing +z, area 0.5 facing +x
    n = vertex_normals(positions, faces)
    np.testing.assert_allclose(n[0], np.array([0.5, 0, 8]) / np.hypot(0.5, 8), rtol=1e-6)
    np.testing.assert_allclose(n[1], [0, 0, 1])
    stacked = vertex_normals(np.stack([positions, 2 * positions]), faces)
    np.testing.assert_allclose(stacked[1], n, rtol=1e-6)


def test_st_rounds_to_the_nearest_pixel_and_glcmds_take_texel_centres():
    uv = np.array([[10.5 / 256, 1 - 20.49 / 128], [10.49 / 256, 1 - 20.5 / 128], [1, 1]])
    mesh = Mesh("tri", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], texcoords=[uv])
    doc = from_scene(Scene(meshes=[mesh]), skin_size=(256, 128))
    st = doc["st"][doc["tris"]["index_st"][0]]          # md2 corners are (2, 1, 0) of the face
    assert st.tolist() == [(256, 0), (10, 21), (11, 20)]
    runs, _ = decode_runs(md2.glcmds, doc["glcmds"])
    items = runs[0].items
    pixel_of_xyz = dict(zip(doc["tris"]["index_xyz"][0].tolist(), st.tolist()))
    expected = np.array([pixel_of_xyz[x] for x in items["index_xyz"].tolist()])
    np.testing.assert_array_equal(items["s"], ((expected[:, 0] + 0.5) / 256).astype(np.float32))
    np.testing.assert_array_equal(items["t"], ((expected[:, 1] + 0.5) / 128).astype(np.float32))


def test_skin_size_comes_from_the_argument_then_metadata_then_a_default():
    def skin(scene, **options):
        doc = from_scene(scene, **options)
        return doc["skinwidth"], doc["skinheight"]

    scene = torus(frames=1)
    assert skin(scene) == (256, 256)
    scene.metadata.update(skinwidth=128, skinheight=64)
    assert skin(scene) == (128, 64)
    assert skin(scene, skin_size=(64, 32)) == (64, 32)


def test_skins_and_frame_names_round_trip():
    scene = torus(frames=2)
    scene.meshes[0].material = 0
    scene.meshes[0].morph_targets[0].name = "a_rather_long_frame_name01"
    scene.materials = [Material("skin", textures=[Texture("models/test/skin.pcx"),
                                                  Texture("models/test/bump.pcx", "normal"),
                                                  Texture("models/test/alt.pcx")])]
    doc = from_scene(scene)
    assert doc.view("skin_names") == ["models/test/skin.pcx", "models/test/alt.pcx"]
    assert doc["frames"]["name"][0] == b"a_rather_long_f"              # 15 bytes and the NUL
    assert modelgram.validate(doc).findings == []
    back = to_scene(doc)
    assert back.materials[0].name == "models/test/skin.pcx"
    assert [t.path for t in back.materials[0].textures] == doc.view("skin_names")
    assert back.metadata["frame_names"] == ["a_rather_long_f", "bend2"]


def test_a_mesh_without_morph_targets_is_one_frame():
    scene = torus(frames=0)
    doc = from_scene(scene)
    assert doc.view("frame_names") == ["frame1"]


# -- limits and refusals -----------------------------------------------------------------------

@pytest.mark.parametrize("field, code, fits, exceeds", [
    ("num_xyz", "MD2_MAX_VERTS", lambda: ribbon(2048), lambda: ribbon(2049)),
    ("num_tris", "MD2_MAX_TRIANGLES", lambda: ribbon(1500, 4096), lambda: ribbon(1500, 4097)),
    ("num_frames", "MD2_MAX_FRAMES", lambda: ribbon(4, frames=512), lambda: ribbon(4, frames=513)),
])
def test_limits_are_checked_before_writing(field, code, fits, exceeds):
    assert modelgram.validate(from_scene(fits())).ok
    with pytest.raises(LimitError, match=field) as caught:
        from_scene(exceeds())
    assert code in [f.code for f in caught.value.findings]


def test_profile_selects_the_limit_tiers():
    scene = ribbon(1500, 4097)                 # MAX_TRIANGLES is a format limit, not the engine's
    assert from_scene(scene, profile="engine")["num_tris"] == 4097
    with pytest.raises(ModelgramError, match="no profile"):
        from_scene(scene, profile="lenient")


def test_save_reports_a_limit_before_any_file_exists(tmp_path):
    target = tmp_path / "big.md2"
    with pytest.raises(LimitError):
        modelgram.save(ribbon(2049), target)
    assert list(tmp_path.iterdir()) == []


# -- generic topology --------------------------------------------------------------------------

def test_strips_and_fans_cover_each_triangle_once_with_its_winding():
    rng = np.random.default_rng(7)
    soup = np.array([rng.choice(40, 3, replace=False) for _ in range(300)])
    for triangles in (soup, torus().meshes[0].faces):
        runs = strips_and_fans(triangles)
        covered = np.concatenate([r.triangles for r in runs])
        np.testing.assert_array_equal(np.sort(covered), np.arange(len(triangles)))
        for r in runs:
            assert len(r.vertices) == len(r.triangles) + 2
            np.testing.assert_array_equal(canonical(run_triangles(r.kind, r.vertices)),
                                          canonical(triangles[r.triangles]))


# -- assimp command line -----------------------------------------------------------------------

def test_a_saved_file_loads_in_the_assimp_command_line(tmp_path):
    if shutil.which("assimp") is None:
        pytest.skip("the assimp command line tool is not installed")
    scene = torus()
    path = tmp_path / "torus.md2"
    modelgram.save(scene, path)
    out = subprocess.run(["assimp", "info", str(path)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    faces = re.search(r"^Faces:\s+(\d+)", out.stdout, re.MULTILINE)
    assert faces and int(faces.group(1)) == scene.meshes[0].num_faces
