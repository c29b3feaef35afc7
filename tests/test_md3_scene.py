"""md3 <-> scene: the mapping against the document's views and against assimp (command line and
in-process), q3data-style encoding (truncated xyz, NormalToLatLong, frame bounds), tags as
nodes, load-then-save of the corpus, and limits refused before anything is written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import modelgram
import shapes
from modelgram.runtime import registry
from modelgram.runtime.scene.quantize import latlong_normals
from modelgram.runtime.scene.transforms import (
    matrices_from_quaternions, quaternions_from_matrices, rotations_and_scales,
)
from modelgram.runtime.errors import BuildError, LimitError, ModelgramError
from modelgram.runtime.scene import (
    Animation, Material, Mesh, MorphTarget, Node, NodeChannel, Scene, Texture,
)
from modelgram.schemas.md3.scene import FRAME_RATE, from_scene, to_scene
from modelgram.runtime.scene.quantize import latlong_codes
from modelgram.runtime.scene.topology import vertex_normals
from peers import assimp_counts, assimp_info

SPEC = registry.get("md3")
CORPUS = Path(__file__).parents[2] / "shared" / "corpus" / "md3"
MD3_FILES = sorted(CORPUS.rglob("*.md3")) if CORPUS.is_dir() else []
TAG_ONLY = {"lgun_hand.md3", "rifle_hand.md3"}
# Worst angle between a unit vector and decode(encode(it)): each of the two angles (|angle| <=
# 180 degrees) loses the truncated fraction of a code (up to one decode step, 360/256 degrees)
# and, the codes being 255/360 per degree but decoded at 360/256, angle/256 more.
LATLONG_ERROR = np.radians(np.sqrt(2) * (360 + 180) / 256)                  # 2.98 degrees


def errors(report) -> set[tuple[str, str]]:
    return {(f.code, f.path) for f in report.findings if str(f.severity) == "error"}


def corpus(name: str) -> Path:
    found = [p for p in MD3_FILES if p.name == name]
    if not found:
        pytest.skip(f"shared corpus file {name} not found under {CORPUS}")
    return found[0]



# -- test scenes -------------------------------------------------------------------------------

def ribbon(num_vertices: int, num_faces: int | None = None, frames: int = 1) -> Scene:
    """A zigzag strip of distinct vertices; its triangles repeated up to `num_faces`."""
    k = np.arange(num_vertices)
    positions = np.stack([k // 2, k % 2, np.zeros(num_vertices)], 1) / 8
    t = np.arange(num_vertices - 2)
    faces = np.stack([t, t + 1, t + 2], 1)
    faces[1::2] = faces[1::2][:, [1, 0, 2]]
    if num_faces is not None:
        faces = np.resize(faces, (num_faces, 3))
    targets = [MorphTarget(f"f{n}", positions + [0, 0, n / 8]) for n in range(frames)] \
        if frames > 1 else []
    return Scene(meshes=[Mesh("ribbon", positions, faces, morph_targets=targets)])


def torus(rows=8, cols=12, frames=3, normals=True) -> Scene:
    """A UV-mapped torus with both seams duplicated, counter-clockwise from outside, `frames`
    morph targets, a material, and two tags of which one moves."""
    t = shapes.torus(rows, cols)
    base, normal, uv, faces = t.positions, t.normals, t.uvs, t.faces
    targets = [MorphTarget(f"bend{k + 1}", base * (1 + 0.1 * k) + [k, 0, 0],
                           normal if normals else None) for k in range(frames)]
    mesh = Mesh("torus", base, faces, normals=normal if normals else None, texcoords=[uv],
                morph_targets=targets, material=0)
    tip = np.eye(4)
    tip[:3, 3] = [4, 0, 1]
    nodes = [Node("torus", meshes=[0]), Node("tag_top", parent=0, metadata={"md3_tag": True}),
             Node("tag_tip", parent=0, transform=tip)]
    times = np.arange(frames) / FRAME_RATE
    spin = np.stack([np.zeros(frames), np.zeros(frames), np.sin(times), np.cos(times)], 1)
    moving = NodeChannel("node", 2, times, translations=[[4 + k, 0, 1] for k in range(frames)],
                         rotations=spin)
    skin = Material("torus", textures=[Texture("models/torus/skin")])
    return Scene(meshes=[mesh], materials=[skin], nodes=nodes,
                 animations=[Animation("bend", frames / FRAME_RATE, [moving], FRAME_RATE)])


# -- md3 -> scene ------------------------------------------------------------------------------

@pytest.mark.parametrize("path", MD3_FILES, ids=lambda p: p.name)
def test_to_scene_of_every_corpus_file_matches_the_document(path):
    doc = modelgram.read(path)
    scene = to_scene(doc)
    frames = doc["num_frames"]
    assert len(scene.meshes) == len(scene.materials) == doc["num_surfaces"]
    for i, (mesh, surface) in enumerate(zip(scene.meshes, doc["surfaces"])):
        tris = surface["triangles"]["indexes"]
        assert mesh.num_vertices == surface["num_verts"]
        assert mesh.num_faces == surface["num_triangles"]
        np.testing.assert_array_equal(mesh.faces, tris[:, [0, 2, 1]])
        np.testing.assert_array_equal(mesh.positions, doc.view("positions", i)[0])
        np.testing.assert_array_equal(mesh.normals, doc.view("normals", i)[0])
        st = doc.view("uvs", i)
        np.testing.assert_array_equal(mesh.texcoords[0], np.stack([st[:, 0], 1 - st[:, 1]], 1))
        assert [t.name for t in mesh.morph_targets] == doc.view("frame_names")
        np.testing.assert_array_equal(np.stack([t.positions for t in mesh.morph_targets]),
                                      doc.view("positions", i))
        shader = surface["shaders"]["name"][0].decode()
        assert scene.materials[mesh.material].name == shader
        assert [t.path for t in scene.materials[i].textures] == [shader]
    root, *tags = scene.nodes
    assert root.meshes == list(range(doc["num_surfaces"])) and root.parent == -1
    assert [t.name for t in tags] == doc.view("tag_names")
    for t, node in enumerate(tags):
        assert node.parent == 0 and node.metadata == {"md3_tag": True}
        np.testing.assert_array_equal(node.transform[:3, :3], doc["tags"]["axis"][0, t].T)
        np.testing.assert_array_equal(node.transform[:3, 3], doc["tags"]["origin"][0, t])
    assert len(scene.animations) == (1 if frames > 1 else 0)
    meta = scene.metadata
    assert (meta["source_format"], meta["up_axis"], meta["frame_rate"]) == ("md3", "z", FRAME_RATE)
    assert meta["frame_names"] == doc.view("frame_names")
    np.testing.assert_array_equal(meta["frame_bounds"], doc["frames"]["bounds"])
    np.testing.assert_array_equal(meta["frame_radii"], doc["frames"]["radius"])


def test_scene_faces_are_counter_clockwise_from_the_front():
    """md3 stores clockwise triangles: the scene's (c0, c2, c1) faces agree with the normals."""
    for name in ("watercan.md3", "rifle_flash.md3", "tplgun.md3"):
        for mesh in to_scene(modelgram.read(corpus(name))).meshes:
            p = mesh.positions.astype(np.float64)[mesh.faces]
            face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
            agree = np.einsum("ij,ij->i", face, mesh.normals[mesh.faces].sum(1)) > 0
            assert agree.mean() > 0.99, (name, mesh.name, agree.mean())


def test_names_flags_and_the_root_node():
    scene = to_scene(modelgram.read(corpus("watercan.md3")))
    assert scene.nodes[0].name == "models/mapobjects/kt_utilities/watercan.md3"
    assert scene.metadata["name"] == scene.nodes[0].name and scene.metadata["flags"] == 0
    assert scene.meshes[0].name == "watercan" and scene.meshes[0].metadata == {"flags": 0}
    unnamed = to_scene(modelgram.read(corpus("tpweapon.md3")))
    assert unnamed.metadata["name"] == "" and unnamed.nodes[0].name == "tpweapon"    # file stem


def test_tag_only_models_give_animated_tag_nodes_without_meshes():
    doc = modelgram.read(corpus("lgun_hand.md3"))
    scene = to_scene(doc)
    assert scene.meshes == []
    assert [n.name for n in scene.nodes] == ["models\\weapons\\lgun\\lgun_hand.md3", "tag_weapon"]
    [animation] = scene.animations
    assert (animation.name, animation.frame_rate) == ("frames", FRAME_RATE)
    assert animation.duration == pytest.approx(15 / FRAME_RATE)
    [channel] = animation.channels
    assert (channel.target, channel.index, channel.scales) == ("node", 1, None)
    np.testing.assert_allclose(channel.times, np.arange(15) / FRAME_RATE)
    np.testing.assert_array_equal(channel.translations, doc["tags"]["origin"][:, 0])
    np.testing.assert_allclose(matrices_from_quaternions(channel.rotations),
                               np.swapaxes(doc["tags"]["axis"][:, 0], -1, -2), atol=1e-6)
    assert np.all(channel.rotations[:, 3] >= 0)


def test_a_degenerate_tag_axis_is_kept_as_a_scale():
    """tpweapon's tag_weapon has axes (-1,0,0), (0,-1,0), (0,0,1.4e-19): a half turn about z
    with its z axis collapsed. The node transform keeps it as it is; decomposed, it is that
    rotation with scales (1, 1, ~0), which is what a NodeChannel carries."""
    doc = modelgram.read(corpus("tpweapon.md3"))
    scene = to_scene(doc)
    axis = doc["tags"]["axis"][0, 0]
    np.testing.assert_allclose(axis, [[-1, 0, 0], [0, -1, 0], [0, 0, 0]], rtol=0, atol=1e-18)
    np.testing.assert_array_equal(scene.nodes[1].transform[:3, :3], axis.T)
    rotation, scale = rotations_and_scales(axis.T)
    np.testing.assert_allclose(scale, [1, 1, 0], atol=1e-12)
    np.testing.assert_allclose(quaternions_from_matrices(rotation), [0, 0, 1, 0], atol=1e-12)


def test_to_scene_refuses_what_it_cannot_map():
    data = bytearray(corpus("watercan.md3").read_bytes())
    data[164 + 176 + 8:164 + 176 + 12] = (92).to_bytes(4, "little")      # triangle 0, corner 2
    with pytest.raises(ModelgramError, match="index 92 is not below num_verts 92") as caught:
        to_scene(SPEC.parse(bytes(data)))
    assert caught.value.path == "/surfaces/0/triangles/0/indexes/2"
    doc = SPEC.parse(corpus("tplgun.md3").read_bytes())
    doc["surfaces"][1]["xyznormals"] = doc["surfaces"][1]["xyznormals"][:0]
    with pytest.raises(ModelgramError, match="surface 1 has 0 frames, the model 1"):
        to_scene(doc)


# -- against assimp ------------------------------------------------------------------------------

@pytest.mark.parametrize("path", MD3_FILES, ids=lambda p: p.name)
def test_counts_agree_with_the_assimp_command_line(path):
    """assimp lists the surfaces last to first and gives each triangle corner its own vertex;
    it refuses tag-only models, which we read."""
    out = assimp_info(path)
    scene = to_scene(modelgram.read(path))
    if path.name in TAG_ONLY:
        assert out.returncode != 0 and "NUM_SURFACES is 0" in out.stdout + out.stderr
        assert len(scene.nodes) == 2
        return
    assert out.returncode == 0, out.stderr
    theirs = assimp_counts(out.stdout)
    ours = scene.counts()
    assert theirs["Meshes"] == ours["meshes"] and theirs["Faces"] == ours["faces"]
    assert theirs["Materials"] == ours["materials"] and theirs["Nodes"] == ours["nodes"]
    assert theirs["Vertices"] == 3 * ours["faces"]
    assert theirs["per_mesh"] == [(3 * m.num_faces, m.num_faces) for m in reversed(scene.meshes)]


@pytest.mark.parametrize("path", [p for p in MD3_FILES if p.name not in TAG_ONLY],
                         ids=lambda p: p.name)
def test_first_frame_agrees_with_assimp_in_process(path, impasse):
    scene = to_scene(modelgram.read(path))
    theirs = impasse.load(str(path))
    assert len(theirs.meshes) == len(scene.meshes)
    for their, mesh in zip(theirs.meshes, reversed(scene.meshes)):
        faces = np.asarray(their.faces)
        assert their.material["?mat.name"] == f"MD3_[default][{mesh.name}]"
        per_corner = np.arange(3 * mesh.num_faces).reshape(-1, 3)
        np.testing.assert_array_equal(faces, per_corner[:, [0, 2, 1]])
        corners = mesh.faces                           # their vertex faces[i][k] is our corner
        np.testing.assert_allclose(np.asarray(their.vertices)[faces], mesh.positions[corners],
                                   atol=1e-4)
        uv = np.asarray(their.texture_coords)[0][:, :2]
        np.testing.assert_allclose(uv[faces], mesh.texcoords[0][corners], atol=1e-6)
        # assimp decodes with pi typed as 3.141926: up to 7e-4 off the file's 2 pi / 256 steps.
        np.testing.assert_allclose(np.asarray(their.normals)[faces], mesh.normals[corners],
                                   atol=1e-3)
    tags = {n.name: n for n in scene.nodes[1:]}
    assert [c.name for c in theirs.root_node.children] == list(tags)
    for child in theirs.root_node.children:
        np.testing.assert_allclose(np.asarray(child.transformation), tags[child.name].transform,
                                   atol=1e-6)


def test_assimp_refuses_tag_only_models_in_process(impasse):
    from impasse.errors import AssimpError          # a BaseException, not an Exception
    with pytest.raises(AssimpError):
        impasse.load(str(corpus("rifle_hand.md3")))
    assert len(modelgram.load(corpus("rifle_hand.md3")).nodes) == 2


# -- normal encoding ---------------------------------------------------------------------------

def test_worked_normal_values():
    vectors = np.array([[0, 0, 1], [0, 0, -1], [1, 0, 0], [0, 1, 0], [0, 0, 0]], np.float32)
    assert latlong_codes(vectors).tolist() == [0x0000, 0x0080, 0x003F, 0x3F3F, 0x0080]


def test_negative_azimuths_wrap_through_the_byte():
    # atan2 = -90 degrees: (int)(-90 * 255/360) = -63 (toward zero), & 0xFF = 193
    assert latlong_codes(np.array([0, -1, 0], np.float32)) == (193 << 8 | 63)
    # -179.9 degrees: -127 -> 129, while +179.9 gives 127
    y = np.sin(np.radians(179.9))
    codes = latlong_codes(np.array([[-1, -y, 0], [-1, y, 0]]))
    assert codes.tolist() == [129 << 8 | 63, 127 << 8 | 63]


def test_encode_then_decode_of_random_unit_vectors_is_within_the_quantisation_error():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(50_000, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    back = latlong_normals(latlong_codes(v.astype(np.float32))).astype(np.float64)
    angle = np.arccos(np.clip(np.einsum("ij,ij->i", v, back), -1, 1))
    assert angle.max() <= LATLONG_ERROR
    assert np.median(angle) < np.radians(1.5)


def test_decode_then_encode_drifts_by_one_step():
    """The asymmetry: 255/360 to encode, 360/256 to decode. Zenith 1..127 comes back one lower;
    the azimuth one lower in 1..128 and one higher in 129..255 (negative atan2, truncated up)."""
    lat, lng = np.meshgrid(np.arange(1, 256), np.arange(1, 128), indexing="ij")
    codes = (lat << 8 | lng).astype(np.uint16)
    again = latlong_codes(latlong_normals(codes)).astype(np.int64)
    np.testing.assert_array_equal(again & 0xFF, lng - 1)
    np.testing.assert_array_equal(again >> 8, np.where(lat <= 128, lat - 1, (lat + 1) % 256))


# -- scene -> md3 ----------------------------------------------------------------------------------

@pytest.mark.parametrize("path", MD3_FILES, ids=lambda p: p.name)
def test_load_then_save_of_each_corpus_file(path):
    """Builds, validates with no error the file had not already, keeps every count, xyz, the
    triangles, shaders, unchanged normal codes; st to float32 rounding; tags within 1e-6."""
    data = path.read_bytes()
    doc = SPEC.parse(data)
    original = modelgram.validate(data)
    profile = "default" if original.ok else "format"     # tplgun/tpweapon exceed Quake III's limits
    back = from_scene(to_scene(doc), profile=profile)
    written = SPEC.build(back)
    report = modelgram.validate(written)
    assert errors(report) <= errors(original), report.to_text()
    for key in ("num_frames", "num_tags", "num_surfaces", "num_skins", "flags", "name"):
        assert back[key] == doc[key], key
    for a, b in zip(doc["surfaces"], back["surfaces"]):
        for key in ("num_verts", "num_triangles", "num_shaders", "num_frames"):
            assert a[key] == b[key], key
        np.testing.assert_array_equal(b["xyznormals"]["xyz"], a["xyznormals"]["xyz"])
        np.testing.assert_array_equal(b["xyznormals"]["normal"], a["xyznormals"]["normal"])
        np.testing.assert_array_equal(b["triangles"], a["triangles"])
        np.testing.assert_array_equal(b["shaders"]["name"], a["shaders"]["name"])
        np.testing.assert_allclose(b["st"]["st"], a["st"]["st"], rtol=0, atol=6e-8)
        assert b["name"].split(b"\0")[0] == a["name"].split(b"\0")[0]
    assert back.view("tag_names") == doc.view("tag_names")      # the C strings: 3DS Max's bytes
    # after the NUL ("\0unknown\0Writing Tags in Frame %d of %d\n...") are not kept
    np.testing.assert_allclose(back["tags"]["origin"], doc["tags"]["origin"], atol=1e-6)
    np.testing.assert_allclose(back["tags"]["axis"], doc["tags"]["axis"], atol=1e-6)
    assert back.view("frame_names") == doc.view("frame_names")
    if path.name in TAG_ONLY or path.name == "rifle_flash.md3":     # rifle_flash came from q3data
        np.testing.assert_array_equal(back["frames"], doc["frames"])


def test_a_saved_file_loads_in_the_assimp_command_line(tmp_path):
    scene = torus()
    path = tmp_path / "torus.md3"
    modelgram.save(scene, path)
    out = assimp_info(path)
    assert out.returncode == 0, out.stderr
    counts = assimp_counts(out.stdout)
    faces = scene.meshes[0].num_faces
    got = counts["Meshes"], counts["Faces"], counts["Vertices"], counts["Nodes"]
    assert got == (1, faces, 3 * faces, 3)
    # and a corpus file through the scene
    copy = tmp_path / "watercan.md3"
    modelgram.save(modelgram.load(corpus("watercan.md3")), copy)
    assert assimp_counts(assimp_info(copy).stdout)["per_mesh"] == [(234, 78)]


def test_xyz_is_truncated_toward_zero():
    almost = 1 / 64 - 1e-4
    mesh = Mesh("t", [[0.03, -0.03, 1.0], [almost, -almost, 511.99], [-512.01, 0, 0]], [[0, 1, 2]])
    doc = from_scene(Scene(meshes=[mesh]))
    assert doc["surfaces"][0]["xyznormals"]["xyz"][0].tolist() == [[1, -1, 64], [0, 0, 32767],
                                                                 [-32768, 0, 0]]


@pytest.mark.parametrize("value", [512.0, -512.015625, 1e6])
def test_coordinates_outside_the_int16_range_are_refused_before_writing(value, tmp_path):
    scene = ribbon(4)
    scene.meshes[0].positions[2, 1] = value
    with pytest.raises(LimitError, match="outside md3's range -512 .. 511.984") as caught:
        modelgram.save(scene, tmp_path / "far.md3")
    assert caught.value.path == "/meshes/0/positions/2/1"
    assert list(tmp_path.iterdir()) == []


def test_frames_bounds_radius_and_local_origin_as_q3data():
    a = Mesh("a", [[1, 2, 3], [-4, 0, 0], [0, 5, 0]], [[0, 1, 2]],
             morph_targets=[MorphTarget("one", [[1, 2, 3], [-4, 0, 0], [0, 5, 0]]),
                            MorphTarget("two", [[0, 0, 0], [1, 0, 0], [0, 1, 0]])])
    b = Mesh("b", [[0, 0, -6], [2, 0, 0], [0, 0, 1]], [[0, 1, 2]],
             morph_targets=[MorphTarget("x", [[0, 0, -6], [2, 0, 0], [0, 0, 1]]),
                            MorphTarget("y", [[0, 0, 0], [0, 0, 0], [0, 0, 0.5]])])
    doc = from_scene(Scene(meshes=[a, b]))
    frames = doc["frames"]
    assert doc.view("frame_names") == ["one", "two"]                    # the first mesh's targets
    np.testing.assert_array_equal(frames["bounds"][0], [[-4, 0, -6], [2, 5, 3]])
    np.testing.assert_array_equal(frames["bounds"][1], [[0, 0, 0], [1, 1, 0.5]])
    np.testing.assert_array_equal(frames["local_origin"], 0)
    farthest = [np.sqrt(16 + 25 + 36), np.sqrt(1 + 1 + 0.25)]      # corners (-4, 5, -6), (1, 1, .5)
    np.testing.assert_allclose(frames["radius"], farthest, rtol=1e-7)


def test_every_mesh_must_have_the_models_frames():
    scene = torus(frames=3)
    scene.meshes.append(ribbon(4).meshes[0])
    with pytest.raises(BuildError, match=r"different numbers of frames.*"
                                         r"mesh 0 \('torus'\) 3, mesh 1 \('ribbon'\) 1"):
        from_scene(scene)


def test_uvs_flip_and_shaders_come_from_the_material():
    scene = torus(frames=1)
    doc = from_scene(scene)
    s = doc["surfaces"][0]
    uv = scene.meshes[0].texcoords[0]
    np.testing.assert_array_equal(s["st"]["st"], np.stack([uv[:, 0], np.float32(1) - uv[:, 1]], 1))
    assert s["shaders"]["name"].tolist() == [b"models/torus/skin"]
    np.testing.assert_array_equal(s["triangles"]["indexes"], scene.meshes[0].faces[:, [0, 2, 1]])
    scene.materials[0].textures = []
    assert from_scene(scene)["surfaces"][0]["shaders"]["name"].tolist() == [b"torus"]
    scene.materials[0].properties["md3_no_shader"] = True
    assert from_scene(scene)["surfaces"][0]["num_shaders"] == 0
    scene.meshes[0].material = None
    assert from_scene(scene)["surfaces"][0]["num_shaders"] == 0


def test_tags_from_marked_and_animated_nodes():
    scene = torus(frames=3)
    doc = from_scene(scene)
    assert doc.view("tag_names") == ["tag_top", "tag_tip"] and doc["tags"].shape == (3, 2)
    tags = doc["tags"]
    np.testing.assert_array_equal(tags["origin"][:, 0], 0)                  # static: its transform
    np.testing.assert_array_equal(tags["axis"][:, 0], np.broadcast_to(np.eye(3), (3, 3, 3)))
    np.testing.assert_allclose(tags["origin"][:, 1], [[4, 0, 1], [5, 0, 1], [6, 0, 1]])
    angle = 2 * np.arange(3) / FRAME_RATE                                   # quaternion half angles
    x_axis = np.stack([np.cos(angle), np.sin(angle), 0 * angle], 1)        # the tag's x axis turns
    np.testing.assert_allclose(tags["axis"][:, 1, 0], x_axis, atol=1e-7)


def test_channel_keys_are_sampled_at_the_frames():
    scene = ribbon(4, frames=4)
    scene.nodes = [Node("ribbon", meshes=[0]), Node("tag_a", parent=0)]
    channel = NodeChannel("node", 1, np.array([0.0, 0.15]), translations=[[1, 0, 0], [2, 0, 0]])
    scene.animations = [Animation("a", 0.4, [channel], frame_rate=10)]
    doc = from_scene(scene)
    np.testing.assert_array_equal(doc["tags"]["origin"][:, 0, 0], [1, 1, 2, 2])  # t 0, .1, .2, .3


def test_collapsed_and_scaled_axes_survive_through_channel_scales():
    scene = ribbon(4, frames=2)
    scene.nodes = [Node("ribbon", meshes=[0]), Node("tag_flat", parent=0)]
    channel = NodeChannel("node", 1, np.arange(2) / FRAME_RATE,
                          rotations=[[0, 0, 1, 0], [0, 0, 0, 1]], scales=[[1, 1, 0], [2, 2, 2]])
    scene.animations = [Animation("a", 2 / FRAME_RATE, [channel], FRAME_RATE)]
    axis = from_scene(scene)["tags"]["axis"][:, 0]
    np.testing.assert_allclose(axis[0], [[-1, 0, 0], [0, -1, 0], [0, 0, 0]], atol=1e-7)
    np.testing.assert_allclose(axis[1], 2 * np.eye(3))


def test_a_tag_only_scene_writes_a_tag_only_file():
    data = corpus("lgun_hand.md3").read_bytes()
    doc = from_scene(to_scene(SPEC.parse(data)))
    assert (doc["num_surfaces"], doc["num_frames"], doc["num_tags"]) == (0, 15, 1)
    assert SPEC.build(doc)[:948] == data[:948]          # header and frames (kept from metadata)
    bare = Scene(nodes=[Node("hand"), Node("tag_weapon", parent=0, metadata={"md3_tag": True})])
    doc = from_scene(bare)
    assert (doc["num_surfaces"], doc["num_frames"], doc["num_tags"]) == (0, 1, 1)
    assert modelgram.validate(doc).findings == []


def test_unchanged_normals_keep_their_codes_and_changed_ones_are_encoded():
    scene = to_scene(modelgram.read(corpus("watercan.md3")))
    mesh = scene.meshes[0]
    codes = mesh.attributes["md3_normal_codes"][:, 0]
    mesh.morph_targets[0].normals[5] = [0, 1, 0]
    out = from_scene(scene)["surfaces"][0]["xyznormals"]["normal"][0]
    assert out[5] == 0x3F3F
    np.testing.assert_array_equal(np.delete(out, 5), np.delete(codes, 5))
    del mesh.attributes["md3_normal_codes"]
    again = from_scene(scene)["surfaces"][0]["xyznormals"]["normal"][0]
    np.testing.assert_array_equal(again, latlong_codes(np.stack(
        [n / np.linalg.norm(n) for n in mesh.morph_targets[0].normals.astype(np.float64)])))


def test_missing_normals_are_area_weighted_across_uv_seams():
    scene = torus(frames=2, normals=False)
    doc = from_scene(scene)
    mesh = scene.meshes[0]
    codes = doc["surfaces"][0]["xyznormals"]["normal"]
    rows, cols = 8, 12
    j, i = np.divmod(np.arange(mesh.num_vertices), cols + 1)
    welded = (j % rows) * cols + i % cols
    first = np.unique(welded, return_index=True)[1]
    shapes = np.stack([t.positions for t in mesh.morph_targets])[:, first]
    expected = vertex_normals(shapes, welded[mesh.faces])[:, welded]
    unit = expected.astype(np.float64) / np.linalg.norm(expected, axis=-1, keepdims=True)
    np.testing.assert_array_equal(codes, latlong_codes(unit))
    seam = np.flatnonzero(i == cols)                      # duplicates of the i == 0 column
    np.testing.assert_array_equal(codes[:, seam], codes[:, seam - cols])
    flat = Mesh("quad", [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    up = from_scene(Scene(meshes=[flat]))["surfaces"][0]["xyznormals"]["normal"]
    assert up.tolist() == [[0] * 4]                                  # (0, 0, 1): the pole code


def test_api_load_and_save_round_trip(tmp_path):
    path = tmp_path / "copy.md3"
    saved = modelgram.save(modelgram.load(corpus("rifle_flash.md3")), path)
    assert modelgram.read(path) == saved and modelgram.validate(path).findings == []


# -- limits and refusals -----------------------------------------------------------------------

@pytest.mark.parametrize("scene, profile, code", [
    (lambda: ribbon(1001), "default", "MD3_SHADER_MAX_VERTEXES"),
    (lambda: ribbon(1000, 2001), "engine", "MD3_SHADER_MAX_INDEXES"),
    (lambda: ribbon(1000), "ioq3", "MD3_IOQ3_SHADER_MAX_VERTEXES"),
    (lambda: ribbon(4097), "format", "MD3_MAX_VERTS"),
    (lambda: ribbon(4, frames=1025), "format", "MD3_MAX_FRAMES"),
])
def test_a_scene_over_a_limit_is_refused_before_writing(scene, profile, code, tmp_path):
    target = tmp_path / "big.md3"
    with pytest.raises(LimitError) as caught:
        modelgram.save(scene(), target, profile=profile)
    assert code in [f.code for f in caught.value.findings]
    assert list(tmp_path.iterdir()) == []


def test_limits_follow_the_profile():
    assert from_scene(ribbon(1000))["surfaces"][0]["num_verts"] == 1000
    assert from_scene(ribbon(999), profile="ioq3")["surfaces"][0]["num_verts"] == 999
    assert from_scene(ribbon(1001), profile="format")["surfaces"][0]["num_verts"] == 1001
    with pytest.raises(ModelgramError, match="no profile"):
        from_scene(ribbon(4), profile="lenient")


def test_corpus_files_over_quake_iiis_limits_are_refused_by_default():
    scene = to_scene(modelgram.read(corpus("tplgun.md3")))
    with pytest.raises(LimitError, match="profile default") as caught:
        from_scene(scene)
    codes = {f.code for f in caught.value.findings}
    assert codes == {"MD3_SHADER_MAX_VERTEXES", "MD3_SHADER_MAX_INDEXES"}


def test_long_names_are_refused():
    scene = torus(frames=1)
    scene.nodes[1].name = "tag_" + "x" * 60
    with pytest.raises(LimitError, match="tag name .* is 64 bytes; md3 holds 63"):
        from_scene(scene)
