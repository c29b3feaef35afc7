"""md4 / MDR <-> scene: the golden files' skinned bind positions by hand, skeletons, animation
channels, materials, LODs and tags; loading and saving gives the files back; synthetic scenes
(bone hierarchy, several weights per vertex) survive to_scene(from_scene(scene)); compressed
and plain frames agree within the compression step; limits raise before writing."""

from __future__ import annotations

import dataclasses
import numpy as np
import pytest

import modelgram
from modelgram.runtime import registry
from modelgram.runtime.scene.transforms import matrices_from_quaternions, quaternions_from_matrices
from modelgram.schemas.md4.frames import MC_SCALE_ROTATION, MC_SCALE_TRANSLATION
from modelgram.runtime.errors import (
    BuildError, LimitError, ModelgramError, ParseError, UnsupportedOperation,
)
from modelgram.runtime.scene import (
    Animation, Bone, Material, Mesh, Node, NodeChannel, Scene, Skeleton, Skin, Texture,
)
from modelgram.schemas.md4.scene import FRAME_RATE, from_scene, to_scene

from hypothesis import given

from md4_samples import (
    BONE_NAMES, FRAME_BONES, FRAME_NAMES, GOLDEN, PROPERTY, SKINNED, SURF0, TAGS, golden_md4,
    golden_mdr, golden_mdr_compressed, md4_documents, patched, spec_of,
)

MD4, MDR = registry.get("md4"), registry.get("mdr")
S = np.sqrt(0.5)


def channel_matrices(animation: Animation, num_bones: int) -> np.ndarray:
    """(frames, bones, 4, 4) from the bone channels' translations, rotations and scales."""
    out = []
    for c in sorted(animation.channels, key=lambda c: c.index)[:num_bones]:
        m = np.zeros((len(c.times), 4, 4))
        scales = np.ones((len(c.times), 3)) if c.scales is None else c.scales
        m[:, :3, :3] = matrices_from_quaternions(c.rotations) * scales[:, None, :]
        m[:, :3, 3] = c.translations
        m[:, 3, 3] = 1
        out.append(m)
    return np.stack(out, axis=1)


# -- golden files -> scene ----------------------------------------------------------------------

@pytest.mark.parametrize("kind", list(GOLDEN))
def test_to_scene_of_the_golden_files(kind):
    doc = spec_of(kind).parse(GOLDEN[kind]())
    scene = to_scene(doc)
    exact = kind != "mdr_comp"
    tol = dict(atol=0) if exact else dict(atol=MC_SCALE_ROTATION * 4)

    [skeleton] = scene.skeletons
    names = BONE_NAMES if kind == "md4" else ["bone_0", "bone_1", "bone_2"]
    assert [b.name for b in skeleton.bones] == names
    assert [b.parent for b in skeleton.bones] == [-1, -1, -1]   # model-space matrices per frame
    for b, bone in enumerate(skeleton.bones):
        assert bone.bind_matrix.shape == (4, 4)
        np.testing.assert_allclose(bone.bind_matrix[:3], FRAME_BONES[0, b], **tol)
        np.testing.assert_array_equal(bone.bind_matrix[3], [0, 0, 0, 1])

    # LOD 0's two surfaces, then LOD 1's: positions skinned at frame 0 as computed by hand
    assert [m.name for m in scene.meshes] == ["body", "head", "body"]
    assert [m.metadata["lod"] for m in scene.meshes] == [0, 0, 1]
    for mesh, want in zip(scene.meshes, SKINNED):
        np.testing.assert_allclose(mesh.positions, want, atol=1e-6 if exact else 1e-3)
    body = scene.meshes[0]
    # normals rotated by the weighted bone rotations (tr_animation.c), then unit length:
    #   v1: .5*RZ90@(0,1,0) + .5*(0,1,0) = (-.5,.5,0); v2: .25*(1,0,0) + .25*(0,1,0) + .5*(1,0,0)
    #   v3: RX90 @ (0,0,-1) = (0,1,0)
    np.testing.assert_allclose(body.normals, [[0, 0, 1], [-S, S, 0],
                                              np.array([3, 1, 0]) / np.sqrt(10), [0, 1, 0]],
                               atol=1e-6 if exact else 1e-4)
    np.testing.assert_array_equal(body.texcoords[0], [[0, 1], [0.5, 0.75], [1, 0.5], [0.75, 0]])
    np.testing.assert_array_equal(body.faces, [[2, 1, 0], [3, 2, 0]])     # clockwise -> ccw
    np.testing.assert_array_equal(body.skin.joints, [[0, 0, 0], [1, 0, 0], [0, 1, 2], [2, 0, 0]])
    np.testing.assert_array_equal(body.skin.weights, [[1, 0, 0], [.5, .5, 0], [.25, .25, .5],
                                                      [1, 0, 0]])
    assert scene.meshes[1].skin.joints.shape == (3, 2)                    # max 2 weights there
    assert [scene.materials[m.material].name for m in scene.meshes] == \
        [SURF0["shader"], "models/players/test/head", SURF0["shader"]]
    assert scene.materials[0].textures[0].path == SURF0["shader"]

    model = "models/test/md4" if kind == "md4" else "models/test/mdr"
    assert [(n.name, n.meshes) for n in scene.nodes[:2]] == [(model, [0, 1]), (model + "_lod1", [2])]
    tags = [n for n in scene.nodes if n.metadata.get("tag")]
    if kind == "md4":
        assert tags == []
    else:
        assert [(n.name, n.metadata["bone"], n.parent) for n in tags] == \
            [(name, b, 0) for b, name in TAGS]
        np.testing.assert_allclose(tags[1].transform[:3], FRAME_BONES[0, 2], **tol)

    [animation] = scene.animations
    assert animation.frame_rate == FRAME_RATE == 20 and animation.duration == 2 / 20
    assert scene.metadata["frame_rate_assumed"] is True
    assert [c.target for c in animation.channels] == ["bone"] * 3
    c1, c2 = animation.channels[1], animation.channels[2]
    np.testing.assert_allclose(c1.times, [0, 0.05])
    np.testing.assert_allclose(c1.translations, [[1, 2, 3], [1, 2, 3]], **tol)
    np.testing.assert_allclose(c1.rotations, [[0, 0, S, S], [0, 0, 0, 1]], atol=1e-6 if exact else 1e-4)
    np.testing.assert_allclose(c2.rotations, [[S, 0, 0, S], [0, 0, 1, 0]], atol=1e-6 if exact else 1e-4)
    assert c1.scales is None if exact else True
    np.testing.assert_allclose(channel_matrices(animation, 3)[:, :, :3], FRAME_BONES,
                               atol=1e-6 if exact else 1e-4)
    if kind == "mdr":
        assert scene.metadata["frame_names"] == FRAME_NAMES and not scene.metadata["compressed"]
    if kind == "mdr_comp":
        assert scene.metadata["compressed"] and "frame_names" not in scene.metadata


def test_compressed_and_plain_frames_give_the_same_scene_within_the_step():
    plain, comp = to_scene(MDR.parse(golden_mdr())), to_scene(MDR.parse(golden_mdr_compressed()))
    # a matrix entry is off by at most half a step; a position by that times the offsets
    for a, b in zip(plain.skeletons[0].bones, comp.skeletons[0].bones):
        np.testing.assert_allclose(a.bind_matrix[:3, 3], b.bind_matrix[:3, 3],
                                   atol=MC_SCALE_TRANSLATION / 2)
        np.testing.assert_allclose(a.bind_matrix[:3, :3], b.bind_matrix[:3, :3],
                                   atol=MC_SCALE_ROTATION / 2)
    np.testing.assert_allclose(channel_matrices(plain.animations[0], 3),
                               channel_matrices(comp.animations[0], 3), atol=MC_SCALE_ROTATION)
    for a, b in zip(plain.meshes, comp.meshes):
        np.testing.assert_allclose(a.positions, b.positions, atol=3 * MC_SCALE_ROTATION * 2)
        np.testing.assert_array_equal(a.skin.weights, b.skin.weights)


def test_to_scene_of_md4_read_from_disk(tmp_path):
    path = tmp_path / "model.md4"
    path.write_bytes(golden_md4())
    scene = modelgram.load(path)
    assert scene.metadata["source_format"] == "md4" and scene.counts()["bones"] == 3
    assert scene.counts()["meshes"] == 3 and scene.counts()["faces"] == 4


# -- scene -> md4 / MDR and back ---------------------------------------------------------------

@pytest.mark.parametrize("kind", list(GOLDEN))
def test_load_then_save_gives_the_file_back(kind):
    data = GOLDEN[kind]()
    spec = spec_of(kind)
    scene = to_scene(spec.parse(data))
    doc = from_scene(scene, format=spec.id, compressed=kind == "mdr_comp", all_lods=True)
    assert spec.build(doc) == data
    one = from_scene(scene, format=spec.id, compressed=kind == "mdr_comp")     # LOD 0 only
    assert one["num_lods"] == 1 and one["lods"][0]["num_surfaces"] == 2
    for a, b in zip(one["lods"][0]["surfaces"], doc["lods"][0]["surfaces"]):
        for k in ("verts", "weights", "triangles", "bone_references"):
            assert a[k].tobytes() == b[k].tobytes()


def test_convert_md4_to_mdr_and_back():
    scene = to_scene(MD4.parse(golden_md4()))
    doc = from_scene(scene, format="mdr")
    assert doc["lods"][0]["surfaces"][0]["ident"] == b"RDM5"
    assert doc.view("frame_names") == ["frame0", "frame1"]
    again = to_scene(MDR.parse(MDR.build(doc)))
    for a, b in zip(scene.meshes, again.meshes):
        np.testing.assert_array_equal(a.positions, b.positions)
    comp = from_scene(scene, format="mdr", compressed=True)
    assert comp["ofs_frames"] < 0 and len(comp["frames"]) == 0
    np.testing.assert_allclose(comp.view("bone_matrices"), FRAME_BONES, atol=MC_SCALE_ROTATION / 2)


def rotation_x(degrees):
    a = np.radians(degrees)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def rotation_z(degrees):
    a = np.radians(degrees)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def rigid(rotation, translation):
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rotation, translation
    return m


def tube(rings=9, sides=8):
    """A tube along z over a chain of three bones (root, mid at z=2 turned 30 degrees about z,
    tip at z=4), each vertex blended between its two nearest bones; an animation of three
    keys (0, 0.5, 1 s) whose first is the bind pose, bending the chain about x."""
    ring, side = np.meshgrid(np.arange(rings), np.arange(sides), indexing="ij")
    angle = 2 * np.pi * side / sides
    positions = np.stack([np.cos(angle), np.sin(angle), ring * 0.5], -1).reshape(-1, 3)
    normals = np.stack([np.cos(angle), np.sin(angle), 0 * angle], -1).reshape(-1, 3)
    uv = np.stack([side / sides, ring / (rings - 1)], -1).reshape(-1, 2)
    a = (ring[:-1] * sides + side[:-1]).ravel()
    b = (ring[:-1] * sides + (side[:-1] + 1) % sides).ravel()
    faces = np.concatenate([np.stack([a, b, b + sides], 1), np.stack([a, b + sides, a + sides], 1)])
    z = positions[:, 2]
    lower = np.clip((z // 2).astype(int), 0, 1)
    t = np.clip((z - 2 * lower) / 2, 0, 1)
    joints = np.stack([lower, lower + 1], 1)
    weights = np.stack([1 - t, t], 1)
    binds = [rigid(np.eye(3), [0, 0, 0]), rigid(rotation_z(30), [0, 0, 2]),
             rigid(rotation_z(30), [0, 0, 4])]
    parents = [-1, 0, 1]
    skeleton = Skeleton("arm", [Bone(n, p, m)
                                for n, p, m in zip(["root", "mid", "tip"], parents, binds)])
    local = [binds[0], np.linalg.inv(binds[0]) @ binds[1], np.linalg.inv(binds[1]) @ binds[2]]
    times = np.array([0, 0.5, 1.0])
    channels = []
    for i, m in enumerate(local):
        rotations, translations = [], []
        for bend in (0, 20, 40):
            r = m[:3, :3] @ rotation_x(bend if i else 0)
            rotations.append(quaternion_of(r))
            translations.append(m[:3, 3])
        channels.append(NodeChannel("bone", i, times, np.array(translations), np.array(rotations)))
    mesh = Mesh("tube", positions, faces, normals=normals, texcoords=[uv], material=0,
                skin=Skin(joints.astype(np.int32), weights.astype(np.float32)))
    return Scene(meshes=[mesh], materials=[Material("arm", textures=[Texture("models/arm/skin")])],
                 nodes=[Node("arm", meshes=[0]),
                        Node("tag_hand", parent=0, metadata={"tag": True, "bone": 2})],
                 skeletons=[skeleton], animations=[Animation("bend", 1.0, channels)],
                 metadata={"name": "models/arm"})


def quaternion_of(r):
    return quaternions_from_matrices(r)


def forward_kinematics(scene) -> np.ndarray:
    """(keys, bones, 4, 4) model-space matrices of the scene's one animation, by hand."""
    bones = scene.skeletons[0].bones
    local = channel_matrices(scene.animations[0], len(bones))
    model = np.empty_like(local)
    for b, bone in enumerate(bones):                 # parents come first in tube()
        model[:, b] = local[:, b] if bone.parent < 0 else model[:, bone.parent] @ local[:, b]
    return model


def lbs(scene, frame_matrices) -> np.ndarray:
    """Linear blend skinning of mesh 0 at each frame: sum w * M_f inv(bind) p."""
    mesh = scene.meshes[0]
    bind = np.stack([b.bind_matrix for b in scene.skeletons[0].bones])
    p = np.concatenate([mesh.positions, np.ones((mesh.num_vertices, 1))], 1).astype(np.float64)
    skin = frame_matrices @ np.linalg.inv(bind)                             # (F, B, 4, 4)
    per = np.einsum("fnkij,nj->fnki", skin[:, mesh.skin.joints], p)[..., :3]
    return np.einsum("nk,fnki->fni", mesh.skin.weights, per)


@pytest.mark.parametrize("fmt, compressed", [("md4", False), ("mdr", False), ("mdr", True)])
def test_round_trip_of_a_skinned_scene(fmt, compressed):
    scene = tube()
    doc = from_scene(scene, format=fmt, compressed=compressed)
    spec = MD4 if fmt == "md4" else MDR
    data = spec.build(doc)
    report = modelgram.validate(data)
    assert report.findings == [], report.to_text()
    back = to_scene(spec.parse(data))
    # compressed: translations round to 1/64, rotation entries to 1/32766
    step = MC_SCALE_TRANSLATION / 2 + MC_SCALE_ROTATION * 8 if compressed else 1e-5
    fk = forward_kinematics(scene)

    # the animation sampled at md4's 20 Hz up to its last key (the file keeps no times):
    # keys at 0, 0.5 and 1 s are frames 0, 10 and 20
    [animation] = back.animations
    np.testing.assert_allclose(animation.channels[0].times, np.arange(21) / FRAME_RATE)
    played = channel_matrices(animation, 3)
    np.testing.assert_allclose(played[[0, 10, 20]], fk, atol=step)
    animation = dataclasses.replace(animation, channels=[dataclasses.replace(
        c, times=c.times[[0, 10, 20]], translations=c.translations[[0, 10, 20]],
        rotations=c.rotations[[0, 10, 20]],
        scales=None if c.scales is None else c.scales[[0, 10, 20]]) for c in animation.channels])
    np.testing.assert_allclose(np.stack([b.bind_matrix for b in back.skeletons[0].bones]), fk[0],
                               atol=step)
    assert [b.name for b in back.skeletons[0].bones] == \
        (["root", "mid", "tip"] if fmt == "md4" else ["bone_0", "bone_1", "bone_2"])

    mesh, original = back.meshes[0], scene.meshes[0]
    np.testing.assert_allclose(mesh.positions, original.positions, atol=step * 3)
    np.testing.assert_allclose(mesh.normals, original.normals, atol=1e-3 if compressed else 1e-5)
    np.testing.assert_allclose(mesh.texcoords[0], original.texcoords[0], atol=1e-6)
    np.testing.assert_array_equal(mesh.faces, original.faces)
    dense = np.zeros((mesh.num_vertices, 3))
    np.add.at(dense, (np.arange(mesh.num_vertices)[:, None], mesh.skin.joints), mesh.skin.weights)
    want = np.zeros_like(dense)
    np.add.at(want, (np.arange(mesh.num_vertices)[:, None], original.skin.joints), original.skin.weights)
    np.testing.assert_allclose(dense, want, atol=1e-7)
    # every weight with weight 0 is dropped: vertices at a bone carry one weight only
    assert spec.parse(data)["lods"][0]["surfaces"][0]["verts"]["num_weights"].min() == 1
    # the engine's skinning of the file at every frame is the scene's blend skinning
    np.testing.assert_allclose(lbs(back, channel_matrices(animation, 3)), lbs(scene, fk), atol=step * 3)
    assert back.materials[0].name == "models/arm/skin" and mesh.name == "tube"
    if fmt == "mdr":
        [tag] = [n for n in back.nodes if n.metadata.get("tag")]
        assert tag.name == "tag_hand" and tag.metadata["bone"] == 2
        np.testing.assert_allclose(tag.transform, fk[0, 2], atol=step)
    # and once more: a scene read from the file writes the same file
    assert spec.build(from_scene(back, format=fmt, compressed=compressed)) == data


def test_frame_bounds_enclose_every_vertex_of_every_frame():
    scene = tube()
    doc = MD4.parse(MD4.build(from_scene(scene)))
    positions = lbs(scene, forward_kinematics(scene))                      # (keys, n, 3)
    frames = doc["frames"][[0, 10, 20]]                  # the keys' frames, at 20 Hz
    np.testing.assert_allclose(frames["bounds"][:, 0], positions.min(axis=1), atol=1e-5)
    np.testing.assert_allclose(frames["bounds"][:, 1], positions.max(axis=1), atol=1e-5)
    np.testing.assert_allclose(frames["local_origin"], positions.min(1) / 2 + positions.max(1) / 2,
                               atol=1e-5)
    np.testing.assert_allclose(frames["radius"], np.linalg.norm(
        positions.max(1) - frames["local_origin"], axis=1), atol=1e-5)


def test_edited_positions_are_written_with_new_offsets():
    scene = to_scene(MD4.parse(golden_md4()))
    scene.meshes[0].positions[1] += [0, 0, 1]
    back = to_scene(MD4.parse(MD4.build(from_scene(scene))))
    np.testing.assert_allclose(back.meshes[0].positions, scene.meshes[0].positions, atol=1e-6)
    # v1's two weights now share one point p = (0.5, 2, 2.5), in each bone's space:
    # bone 1: RZ90^T @ (p - (1, 2, 3)) = RZ90^T @ (-0.5, 0, -0.5) = (0, 0.5, -0.5); bone 0: p
    w = MD4.parse(MD4.build(from_scene(scene)))["lods"][0]["surfaces"][0]["weights"]
    np.testing.assert_allclose(w["offset"][1:3], [[0, 0.5, -0.5], [0.5, 2, 2.5]], atol=1e-6)
    assert w["bone_index"][1:3].tolist() == [1, 0]


def test_a_mesh_without_skin_or_skeleton_rides_on_one_root_bone():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    scene = Scene(meshes=[Mesh("tri", positions, [[0, 1, 2]])])
    doc = from_scene(scene)
    assert doc.view("bone_names") == ["root"] and doc["num_frames"] == 1
    back = to_scene(MD4.parse(MD4.build(doc)))
    np.testing.assert_array_equal(back.meshes[0].positions, positions)
    np.testing.assert_allclose(back.meshes[0].normals, [[0, 0, 1]] * 3, atol=1e-6)   # computed
    assert back.meshes[0].skin.joints.tolist() == [[0], [0], [0]]


def test_further_lods_are_written_on_request():
    scene = to_scene(MD4.parse(golden_md4()))
    assert from_scene(scene)["num_lods"] == 1
    doc = from_scene(scene, all_lods=True)
    assert doc["num_lods"] == 2 and doc["lods"][1]["num_surfaces"] == 1
    del scene.meshes[0].metadata["lod"], scene.meshes[1].metadata["lod"]
    assert from_scene(scene)["lods"][0]["num_surfaces"] == 2      # no lod metadata: LOD 0


# -- limits and refusals -----------------------------------------------------------------------

def strip(n_verts, n_faces=None):
    k = np.arange(n_verts)
    positions = np.stack([k // 2, k % 2, 0 * k], 1)
    t = np.arange(max(n_verts - 2, 1))
    faces = np.resize(np.stack([t, t + 1, t + 2], 1) % n_verts, (n_faces or len(t), 3))
    return Scene(meshes=[Mesh("strip", positions, faces)])


@pytest.mark.parametrize("fmt, fits, exceeds, code", [
    ("md4", 1000, 1001, "MD4_SHADER_MAX_VERTEXES"),
    ("mdr", 999, 1000, "MDR_SHADER_MAX_VERTEXES"),
])
def test_vertex_limit_is_checked_before_writing(fmt, fits, exceeds, code):
    assert from_scene(strip(fits), format=fmt)["lods"][0]["surfaces"][0]["num_verts"] == fits
    with pytest.raises(LimitError) as caught:
        from_scene(strip(exceeds), format=fmt)
    assert caught.value.path == "/lods/0/surfaces/0/num_verts"
    assert code in {f.code for f in caught.value.findings}
    assert from_scene(strip(exceeds), format=fmt, profile="format")["num_lods"] == 1


@pytest.mark.parametrize("fmt, fits, exceeds", [("md4", 2000, 2001), ("mdr", 1999, 2000)])
def test_triangle_limit_is_checked_before_writing(fmt, fits, exceeds):
    from_scene(strip(10, fits), format=fmt)
    with pytest.raises(LimitError, match="num_triangles"):
        from_scene(strip(10, exceeds), format=fmt)


def test_bone_limit_is_checked_before_writing():
    def scene(n):
        bones = [Bone(f"b{i}", -1, np.eye(4)) for i in range(n)]
        s = strip(3)
        s.skeletons = [Skeleton("s", bones)]
        s.meshes[0].skin = Skin(np.full((3, 1), n - 1, np.int32), np.ones((3, 1), np.float32))
        return s
    assert from_scene(scene(128))["num_bones"] == 128
    with pytest.raises(LimitError, match="MD4_MAX_BONES|num_bones"):
        from_scene(scene(129))


def test_compressed_range_and_names_are_limits():
    scene = to_scene(MDR.parse(golden_mdr()))
    scene.animations = []
    scene.skeletons[0].bones[1].bind_matrix[0, 3] = 600.0         # beyond 32767 / 64
    with pytest.raises(LimitError, match="compressed"):
        from_scene(scene, format="mdr", compressed=True)
    scene = to_scene(MD4.parse(golden_md4()))
    scene.meshes[0].name = "x" * 64
    with pytest.raises(LimitError) as caught:
        from_scene(scene)
    assert caught.value.path == "/meshes/0/name"


def test_refusals():
    scene = to_scene(MD4.parse(golden_md4()))
    with pytest.raises(UnsupportedOperation):
        from_scene(scene, format="md4", compressed=True)
    with pytest.raises(ModelgramError, match="md4 and mdr"):
        from_scene(scene, format="md2")
    with pytest.raises(ModelgramError, match="profile"):
        from_scene(scene, profile="nope")
    quads = Scene(meshes=[Mesh("q", np.zeros((4, 3)), [[0, 1, 2, 3]], primitive="polygons")])
    with pytest.raises(UnsupportedOperation, match="triangulate"):
        from_scene(quads)
    with pytest.raises(BuildError, match="LOD 0"):
        from_scene(Scene())
    bad = strip(3)
    bad.meshes[0].skin = Skin(np.full((3, 1), 5, np.int32), np.ones((3, 1), np.float32))
    bad.skeletons = [Skeleton("s", [Bone("a", -1, np.eye(4))])]
    with pytest.raises(BuildError, match="joints"):
        from_scene(bad)


def test_to_scene_refuses_indices_the_mapping_follows():
    at = 1388 + 24                                   # md4 surface 1, weights[3].bone_index
    with pytest.raises(ParseError) as caught:
        to_scene(MD4.parse(patched(golden_md4(), "<i", at, 9)))
    assert caught.value.path == "/lods/0/surfaces/1/weights/3/bone_index"
    with pytest.raises(ParseError) as caught:
        to_scene(MD4.parse(patched(golden_md4(), "<i", 1076 + 20, 4)))
    assert caught.value.path == "/lods/0/surfaces/0/triangles/1/indexes/2"
    with pytest.raises(ParseError, match="no frames"):
        to_scene(MD4.parse(patched(golden_md4(), "<i", 72, 0)))
    with pytest.raises(ParseError) as caught:
        to_scene(MDR.parse(patched(golden_mdr(), "<i", 1636 + 36, 3)))
    assert caught.value.path == "/tags/1/bone_index"


def test_save_and_load_an_md4_file(tmp_path):
    scene = tube()
    path = tmp_path / "arm.md4"
    modelgram.save(scene, path)
    assert modelgram.validate(path).ok
    np.testing.assert_allclose(modelgram.load(path).meshes[0].positions, scene.meshes[0].positions,
                               atol=1e-5)


def test_save_to_an_mdr_path(tmp_path):
    modelgram.save(tube(), tmp_path / "arm.mdr")
    assert modelgram.read(tmp_path / "arm.mdr").format == "mdr"


def test_to_scene_of_a_document_typed_in_python():
    doc = MD4.parse(golden_md4())
    typed = modelgram.Document("md4", {k: v for k, v in doc.data.items()
                                       if k not in MD4.grammar.derived_fields()})
    assert "num_bones" not in typed
    np.testing.assert_array_equal(to_scene(typed).meshes[1].positions, SKINNED[1])


# -- properties ----------------------------------------------------------------------------------

def rb_surface_anim(surf, bones):
    """Quake III's RB_SurfaceAnim for one frame, vertex by vertex, as the C code walks it."""
    xyz, normals, k = [], [], 0
    for v in surf["verts"]:
        p, n = np.zeros(3), np.zeros(3)
        for _ in range(int(v["num_weights"])):
            w = surf["weights"][k]
            bone = bones[w["bone_index"]].astype(np.float64)
            p += w["bone_weight"] * (bone[:, :3] @ w["offset"] + bone[:, 3])
            n += w["bone_weight"] * (bone[:, :3] @ v["normal"])
            k += 1
        xyz.append(p)
        normals.append(n)
    return np.array(xyz).reshape(-1, 3), np.array(normals).reshape(-1, 3)


@PROPERTY
@given(md4_documents())
def test_property_positions_and_normals_are_the_renderers(doc):
    parsed = doc.spec.parse(doc.spec.build(doc))
    scene = to_scene(parsed)
    bones = parsed.view("bone_matrices")[0]
    surfaces = [s for lod in parsed["lods"] for s in lod["surfaces"]]
    assert len(scene.meshes) == len(surfaces)
    for mesh, surf in zip(scene.meshes, surfaces):
        xyz, normals = rb_surface_anim(surf, bones)
        scale = 1 + np.abs(xyz).max(initial=0)
        np.testing.assert_allclose(mesh.positions, xyz, rtol=0, atol=1e-5 * scale)
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        np.testing.assert_allclose(mesh.normals, normals / np.where(length > 0, length, 1),
                                   rtol=0, atol=1e-5)
        np.testing.assert_array_equal(mesh.faces, surf["triangles"]["indexes"][:, ::-1])


@PROPERTY
@given(md4_documents(rigid=True))
def test_property_load_then_save_gives_the_file_back(doc):
    data = doc.spec.build(doc)
    parsed = doc.spec.parse(data)
    scene = to_scene(parsed)
    back = from_scene(scene, format=doc.format, compressed=bool(scene.metadata.get("compressed")),
                      all_lods=True)
    assert doc.spec.build(back) == data
