"""Ogre XML <-> scene: the corpus maps with every attribute (counts, skins, poses, skeletal
animation), assimp agrees on positions and UVs, strips unroll, and scene -> Ogre -> scene
keeps geometry, skin, morph targets, bind pose and animation."""

from __future__ import annotations

import numpy as np
import pytest

import modelgram
from modelgram.runtime import api
from modelgram.runtime.scene.transforms import (
    axis_angles_from_quaternions, quaternions_from_axis_angles,
)

from conftest import CORPUS, corpus_files

OGRE = CORPUS / "ogre"


def corpus(*parts):
    path = OGRE.joinpath(*parts)
    if not path.is_file():
        pytest.skip(f"shared corpus file not found at {path}")
    return path


@pytest.mark.parametrize("parts, counts", [
    (("ogre-media", "models", "robot.mesh.xml"),
     {"meshes": 1, "faces": 308, "vertices": 295, "materials": 1, "animations": 5, "bones": 18}),
    (("ogre-media", "models", "facial.mesh.xml"),
     {"meshes": 5, "faces": 3004, "vertices": 1830, "materials": 5, "animations": 1, "bones": 0}),
    (("assimp-ogresdk", "razor.mesh.xml"),
     {"meshes": 1, "faces": 468, "vertices": 588, "materials": 1, "animations": 0, "bones": 0}),
    (("ogre-media", "models", "penguin.skeleton.xml"),
     {"meshes": 0, "faces": 0, "vertices": 0, "materials": 0, "animations": 1, "bones": 24}),
])
def test_corpus_counts(parts, counts):
    scene = api.load(corpus(*parts))
    got = scene.counts()
    assert {k: got[k] for k in counts} == counts


def test_mesh_attributes_skin_and_linked_skeleton():
    scene = api.load(corpus("ogre-media", "models", "penguin.mesh.xml"))
    [mesh] = scene.meshes
    assert mesh.normals.shape == (279, 3) and len(mesh.texcoords) == 1
    assert mesh.skin.joints.shape == (279, 4)
    np.testing.assert_allclose(mesh.skin.weights.sum(axis=1), 1, atol=1e-5)
    assert mesh.skin.joints.max() < len(scene.skeletons[0].bones)
    assert scene.metadata["skeletonlink"] == "penguin.skeleton"


def test_poses_are_morph_targets_played_by_weights():
    scene = api.load(corpus("ogre-media", "models", "facial.mesh.xml"))
    head = scene.meshes[3]
    assert head.name == "head" and len(head.morph_targets) == 22
    assert all(t.relative for t in head.morph_targets)
    assert not head.morph_targets[19].positions.any()        # the empty pose moves nothing
    [channel] = scene.animations[0].channels
    assert channel.mesh == 3 and channel.weights.shape == (73, 22)


def test_bind_pose_and_keyframes_on_top_of_it():
    scene = api.load(corpus("ogre-media", "models", "robot.skeleton.xml"))
    skeleton = scene.skeletons[0]
    root = skeleton.bones[0]
    assert root.parent == -1
    np.testing.assert_allclose(root.bind_matrix[:3, 3], [0, 51.5913, -0.0159202])
    doc = api.read(corpus("ogre-media", "models", "robot.skeleton.xml"))
    bones = doc["bones"][0]["bone"]
    for j, bone in enumerate(skeleton.bones):
        if bone.parent >= 0:
            local = np.linalg.inv(skeleton.bones[bone.parent].bind_matrix) @ bone.bind_matrix
            np.testing.assert_allclose(local[:3, 3], bones["position"][j], atol=1e-9)
    channel = scene.animations[0].channels[0]
    kf = doc["animations"][0]["animation"][0]["tracks"][0]["track"][0]["keyframes"][0]["keyframe"]
    j = channel.index
    np.testing.assert_allclose(channel.translations, bones["position"][j] + kf["translate"])


def test_strips_and_fans_unroll_into_triangles():
    from modelgram.schemas.ogre.scene import _faces
    v = np.array([[0, 1, 2], [3, 0, 0], [4, 0, 0]])
    tris, kind = _faces(v, "triangle_strip")
    assert kind == "triangles" and tris.tolist() == [[0, 1, 2], [1, 3, 2], [2, 3, 4]]
    tris, _ = _faces(v, "triangle_fan")
    assert tris.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 4]]


def test_axis_angle_conversions_invert():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 3] < 0] *= -1
    angle, axis = axis_angles_from_quaternions(q)
    np.testing.assert_allclose(quaternions_from_axis_angles(angle, axis), q, atol=1e-12)
    assert quaternions_from_axis_angles([0.0], [[0, 0, 0]]).tolist() == [[0, 0, 0, 1]]


@pytest.mark.parametrize("parts", [("ogre-media", "models", "robot.mesh.xml"),
                                   ("ogre-media", "models", "facial.mesh.xml"),
                                   ("assimp-ogresdk", "fish.mesh.xml")])
def test_scene_to_ogre_and_back(parts, tmp_path):
    a = api.load(corpus(*parts))
    out = tmp_path / parts[-1]
    api.save(a, out)
    report = modelgram.validate(out)
    assert report.ok, report.to_text()
    b = api.load(out)
    assert a.counts() == b.counts()
    for ma, mb in zip(a.meshes, b.meshes):
        assert ma.name == mb.name
        np.testing.assert_array_equal(ma.positions, mb.positions)
        np.testing.assert_array_equal(ma.faces, mb.faces)
        for x, y in zip(ma.texcoords, mb.texcoords):
            np.testing.assert_allclose(x, y, atol=1e-6)
        if ma.skin is not None:
            np.testing.assert_allclose(np.sort(ma.skin.weights, 1), np.sort(mb.skin.weights, 1))
        for ta, tb in zip(ma.morph_targets, mb.morph_targets):
            np.testing.assert_array_equal(ta.positions, tb.positions)
    for sa, sb in zip(a.skeletons, b.skeletons):
        for x, y in zip(sa.bones, sb.bones):
            assert (x.name, x.parent) == (y.name, y.parent)
            np.testing.assert_allclose(x.bind_matrix, y.bind_matrix, atol=1e-9)
    for aa, ab in zip(a.animations, b.animations):
        for ca, cb in zip(aa.channels, ab.channels):
            np.testing.assert_allclose(ca.times, cb.times)
            if hasattr(ca, "rotations"):
                same = np.minimum(np.abs(ca.rotations - cb.rotations).max(1),
                                  np.abs(ca.rotations + cb.rotations).max(1))
                assert same.max() < 1e-9
                np.testing.assert_allclose(ca.translations, cb.translations, atol=1e-9)
            else:
                np.testing.assert_allclose(ca.weights, cb.weights)


@pytest.mark.parametrize("path", corpus_files("ogre", "*.mesh.xml"), ids=lambda p: p.name)
def test_assimp_agrees_on_positions_and_uvs(path):
    """Per face corner (assimp unshares vertices): the same positions, and UVs with v flipped
    to the bottom-left origin as assimp does too."""
    impasse = pytest.importorskip("impasse", reason="impasse (assimp) not installed")
    try:
        theirs = impasse.load(str(path))
    except Exception as e:                      # libassimp missing or refusing the file
        pytest.skip(f"assimp cannot load {path.name}: {e}")
    ours = api.load(path)
    assert len(theirs.meshes) == len(ours.meshes)
    for t, m in zip(theirs.meshes, ours.meshes):
        tf = np.array([list(f) for f in t.faces])
        np.testing.assert_allclose(np.array(t.vertices)[tf], m.positions[m.faces], atol=1e-6)
        if m.texcoords:
            np.testing.assert_allclose(np.array(t.texture_coords[0])[:, :2][tf],
                                       m.texcoords[0][:, :2][m.faces], atol=1e-6)


def test_polygons_are_written_as_fans():
    from modelgram.runtime.scene import Mesh
    from modelgram.schemas.ogre.scene import _scene_faces
    mesh = Mesh("p", np.zeros((6, 3)), np.array([0, 1, 2, 3, 3, 4, 5]), primitive="polygons",
                face_sizes=np.array([4, 3]))
    faces, op = _scene_faces(mesh)
    assert op == "triangle_list" and faces.tolist() == [[0, 1, 2], [0, 2, 3], [3, 4, 5]]
