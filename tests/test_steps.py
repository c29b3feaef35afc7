"""The steps a user asks of a conversion (runtime/scene/steps.py): weld, normals, tangents,
flip-v, triangulate, the up axis and the scale; through the Python API and the command line."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import modelgram
from modelgram.runtime import api
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.scene import Camera, Mesh, Node, NodeChannel, Animation, Scene
from modelgram.runtime.scene import steps
from modelgram.runtime.scene.posing import attach, bake
from modelgram.runtime.scene.transforms import (axis_conversion, compose_transforms,
                                                matrices_from_quaternions)

from conftest import CORPUS

BOB = CORPUS / "md5/katsbits_bob"
SPIDER = CORPUS / "obj/assimp/spider.obj"


def _bob():
    return attach(api.load(BOB / "Bob.md5mesh"), api.load(BOB / "Bob.md5anim"))


def test_turning_and_scaling_a_skinned_model_turns_and_scales_every_baked_pose():
    """Bind poses, bones' keyframes and vertices go along, so each frame the skin gives is
    the old frame turned and scaled, and the bones stay rotations (no scale in a joint)."""
    scene = _bob()
    turned, said = steps.reframe(scene, "y", 2.5)
    assert [f for f, _ in said] == ["node_transforms"] * 2
    assert "up axis: z -> y" in said[0][1] and turned.metadata["up_axis"] == "y"
    m = axis_conversion("z", "y")[:3, :3] * 2.5
    before, after = bake(scene), bake(turned)
    for a, b in zip(before.meshes, after.meshes):
        for f in (0, 33, 139):
            want = a.morph_targets[f].positions.astype(np.float64) @ m.T
            assert np.abs(b.morph_targets[f].positions - want).max() < 2e-3 * 2.5
    for bone in turned.skeletons[0].bones:
        r = np.asarray(bone.bind_matrix)[:3, :3]
        assert np.allclose(r @ r.T, np.eye(3), atol=1e-5) and np.linalg.det(r) > 0
    assert scene.metadata["up_axis"] == "z"              # the scene passed in is unchanged


def test_a_camera_keeps_looking_where_it_looked_and_a_child_of_it_stays_in_place():
    """A camera node becomes M L (its own axes kept), a plain node M L M^-1, the child of a
    camera L M^-1: every node's world transform is M W (or M W M^-1), keys included."""
    camera_at = compose_transforms([1.0, 2.0, 3.0], [0.0, 0.0, np.sin(0.3), np.cos(0.3)], [1.0] * 3)
    nodes = [Node("root", transform=compose_transforms([0, 0, 1.0], [0, 0, 0, 1.0], [1.0] * 3)),
             Node("camera", parent=0, transform=camera_at, camera=0),
             Node("held", parent=1, transform=compose_transforms([0, 0, -2.0], [0, 0, 0, 1.0], [1.0] * 3))]
    keys = NodeChannel("node", 1, np.array([0.0, 1.0]), translations=np.array([[1.0, 2, 3], [4, 5, 6]]),
                       rotations=np.array([[0, 0, 0, 1.0], [np.sin(0.4), 0, 0, np.cos(0.4)]]))
    scene = Scene(nodes=nodes, cameras=[Camera("eye", near=1.0, far=100.0)],
                  animations=[Animation("fly", 1.0, [keys])], metadata={"up_axis": "z"})
    turned, _ = steps.reframe(scene, "y", 3.0)
    m = np.eye(4)
    m[:3, :3] = axis_conversion("z", "y")[:3, :3] * 3.0

    def world(s, i):
        n = s.nodes[i]
        local = np.asarray(n.transform)
        return local if n.parent < 0 else world(s, n.parent) @ local

    assert np.allclose(world(turned, 0), m @ world(scene, 0) @ np.linalg.inv(m))
    assert np.allclose(world(turned, 1), m @ world(scene, 1))          # looks the same way
    assert np.allclose(world(turned, 2), m @ world(scene, 2) @ np.linalg.inv(m))
    k, k2 = scene.animations[0].channels[0], turned.animations[0].channels[0]
    for i in range(2):
        old = compose_transforms(k.translations[i], k.rotations[i], [1.0] * 3)
        new = compose_transforms(k2.translations[i], k2.rotations[i], k2.scales[i])
        assert np.allclose(world(turned, 0) @ new, m @ world(scene, 0) @ old)
    assert turned.cameras[0].near == 3.0 and turned.cameras[0].far == 300.0


def test_a_scale_that_would_mirror_and_an_unknown_axis_or_step_are_refused():
    scene = _bob()
    for bad in (-1.0, 0.0, float("nan")):
        with pytest.raises(ModelgramError, match="positive"):
            steps.reframe(scene, None, bad)
    with pytest.raises(ModelgramError, match="x, y or z"):
        steps.reframe(scene, "w")
    with pytest.raises(ModelgramError, match="unknown step 'smooth'"):
        steps.apply(scene, ["smooth"])


def test_weld_makes_equal_vertices_one_and_keeps_every_face_where_it_was():
    scene = api.load(BOB / "Bob.md5mesh")
    welded, said = steps.weld(scene)
    assert said and said[0] == "meshes"
    assert sum(m.num_vertices for m in welded.meshes) < sum(m.num_vertices for m in scene.meshes)
    for a, b in zip(scene.meshes, welded.meshes):
        assert np.array_equal(a.positions[a.faces], b.positions[b.faces])
        assert np.array_equal(a.texcoords[0][a.faces], b.texcoords[0][b.faces])
        assert np.array_equal(a.skin.weights[a.faces], b.skin.weights[b.faces])
    again, said = steps.weld(welded)
    assert said is None and again is welded                 # nothing left to weld


@settings(max_examples=60, deadline=None)
@given(st.integers(3, 40).flatmap(lambda n: st.tuples(
    st.just(n), st.lists(st.integers(0, 5), min_size=n, max_size=n),
    st.lists(st.lists(st.integers(0, n - 1), min_size=3, max_size=3, unique=True), min_size=1,
             max_size=30))))
def test_weld_of_vertices_drawn_from_few_values(data):
    """Vertices drawn from six points: welded, each distinct point is one vertex, in order
    of first appearance, and every corner is where it was."""
    n, pick, faces = data
    points = np.arange(18, dtype=np.float32).reshape(6, 3)[pick]
    mesh = Mesh("m", points, np.array(faces))
    welded = steps.weld_mesh(mesh)
    assert welded.num_vertices == len(set(pick))
    assert np.array_equal(welded.positions[welded.faces], points[np.array(faces)])
    assert [int(p[0]) // 3 for p in welded.positions] == list(dict.fromkeys(pick))


def test_normals_and_tangents_are_unit_and_tangents_lie_on_the_surface():
    scene = api.load(SPIDER)
    with_normals, said = steps.normals(scene)
    assert said[0] == "normals"
    framed, said = steps.tangent_frames(with_normals)
    assert said[0] == "tangents"
    for m in framed.meshes:
        faces = steps._triangles(m)
        p = m.positions.astype(np.float64)
        area = np.linalg.norm(np.cross(p[faces[:, 1]] - p[faces[:, 0]],
                                       p[faces[:, 2]] - p[faces[:, 0]]), axis=1)
        used = np.unique(faces[area > 0])          # a vertex of degenerate faces only: none
        assert not np.linalg.norm(m.normals[np.setdiff1d(np.unique(faces), used)], axis=1).any()
        n, t = m.normals[used], m.tangents[used]
        assert np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-4)
        assert np.allclose(np.linalg.norm(t[:, :3], axis=1), 1, atol=1e-4)
        assert np.abs(np.einsum("ij,ij->i", n, t[:, :3])).max() < 1e-3
        assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}


def test_flip_v_twice_is_where_it_started():
    scene = api.load(SPIDER)
    twice, said = steps.apply(scene, ["flip-v", "flip-v"])
    assert [f for f, _ in said] == ["uv_sets", "uv_sets"]
    for a, b in zip(scene.meshes, twice.meshes):
        assert np.allclose(a.texcoords[0], b.texcoords[0], atol=1e-6)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "modelgram.runtime.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_the_command_line_applies_steps_and_says_each(tmp_path):
    out = tmp_path / "bob.mesh.xml"
    run = _cli("convert", BOB / "Bob.md5mesh", out, "--anim", BOB / "Bob.md5anim",
               "--apply", "weld,normals,tangents", "--up", "y", "--scale", "0.0254")
    assert run.returncode == 0, run.stderr
    for said in ("weld: ", "normals: computed for 6 meshes", "tangents: computed for 6 meshes",
                 "up axis: z -> y", "scale: every length times 0.0254"):
        assert said in run.stderr
    assert modelgram.validate(out).ok
    back = api.load(out)
    size = np.ptp(np.concatenate([m.positions for m in back.meshes]), axis=0)
    source = np.ptp(np.concatenate([m.positions for m in api.load(BOB / "Bob.md5mesh").meshes]), axis=0)
    assert np.allclose(size, source[[0, 2, 1]] * 0.0254, rtol=1e-4)    # z up became y up
    assert all(m.tangents is not None for m in back.meshes)
    bad = _cli("convert", SPIDER, tmp_path / "s.obj", "--apply", "weld,smooth")
    assert bad.returncode == 2 and "unknown step 'smooth'" in bad.stderr
    assert not (tmp_path / "s.obj").exists()


def test_matrices_from_quaternions_agree_with_the_turns_quaternion():
    """The quaternion the reframe composes keys with is the turn's own."""
    from modelgram.runtime.scene.transforms import quaternions_from_matrices
    turn = axis_conversion("z", "y")[:3, :3]
    assert np.allclose(matrices_from_quaternions(quaternions_from_matrices(turn)), turn)
