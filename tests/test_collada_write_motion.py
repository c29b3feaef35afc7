"""Writing skins, morphs, skeletons, animations, cameras and lights into COLLADA 1.4.1
(schemas/collada/write_motion.py): what we write validates clean (the official XSD, our
checks, DAEValidator), loads in assimp, pycollada and trimesh with the counts we wrote, and
reads back to the same bones, weights, morph targets, animation lengths and sampled poses;
skinned and animated corpus scenes of other formats round-trip the same way."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest

import modelgram
from modelgram.runtime import api
from modelgram.runtime.scene import (
    Animation, Bone, Camera, Light, MorphChannel, MorphTarget, Mesh, Node, NodeChannel, Scene,
    Skeleton, Skin,
)
from modelgram.runtime.scene.posing import attach, bone_channels, bone_matrices, key_times
from modelgram.runtime.scene.transforms import compose_transforms, quaternions_from_axis_angles

from conftest import CORPUS
from peers import assimp_info

_MORE = re.compile(r"^(Meshes|Animations|Cameras|Lights|Bones|Animation Channels):\s+(\d+)",
                   re.MULTILINE)


def _moved(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _scene() -> Scene:
    """A skinned arm of 3 bones (a 2-bone chain and a second root), a morphing lid, a plain
    box, two animations (bones, a node, morph weights), a perspective and an orthographic
    camera, four lights."""
    rng = np.random.default_rng(3)
    arm_positions = rng.normal(size=(8, 3)).astype(np.float32)
    arm_faces = np.array([[0, 1, 2], [2, 3, 4], [4, 5, 6], [6, 7, 0]], np.int32)
    weights = rng.random((8, 2)).astype(np.float32)
    weights /= weights.sum(axis=1, keepdims=True)
    weights[0] = (1, 0)                                   # one influence only
    joints = np.array([[0, 1], [1, 2], [2, 0], [0, 2], [1, 0], [2, 1], [0, 1], [1, 2]],
                      np.int32)
    arm = Mesh("arm", arm_positions, arm_faces, skin=Skin(joints, weights, 0))
    lid_positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    lid = Mesh("lid", lid_positions, np.array([[0, 1, 2], [0, 2, 3]], np.int32),
               morph_targets=[MorphTarget("up", np.array([[0, 0, 1]] * 4, np.float32),
                                          relative=True),
                              MorphTarget("out", np.array([[1, 0, 0]] * 4, np.float32),
                                          relative=True)])
    box = Mesh("box", lid_positions + 3, np.array([[0, 1, 2]], np.int32))
    bones = [Bone("shoulder", -1, _moved(0, 1, 0)), Bone("elbow", 0, _moved(0, 2, 0)),
             Bone("hip", -1, _moved(1, 0, 0))]
    nodes = [Node("root"), Node("body", 0, meshes=[0]), Node("lid node", 0, _moved(0, 0, 2),
                                                                  meshes=[1]),
             Node("box", 0, meshes=[2]), Node("eye", 0, _moved(0, 0, 10), camera=0),
             Node("top", 0, _moved(0, 10, 0), camera=1, light=0), Node("lamp", 0, light=1),
             Node("sun", 0, light=2), Node("sky", 0, light=3)]
    times = np.array([0.0, 0.5, 1.0])
    turn = quaternions_from_axis_angles(np.radians([0, 45, 90]), np.tile([0, 0, 1.0], (3, 1)))
    wave = Animation("wave", 1.0, [
        NodeChannel("bone", 0, times, np.array([[0, 1, 0]] * 3), turn),
        NodeChannel("bone", 1, times[[0, 2]], np.array([[0, 1, 0], [0, 1.5, 0]]),
                    scales=np.array([[1, 1, 1], [2, 2, 2]])),
        NodeChannel("node", 3, times, np.array([[3, 0, 0], [3, 1, 0], [3, 2, 0]])),
        MorphChannel(1, times, weights=np.array([[0, 0], [0.5, 0.25], [1, 0]]))])
    nod = Animation("nod", 2.0, [NodeChannel("bone", 2, np.array([0.0, 2.0]),
                                             rotations=turn[[0, 2]])])
    return Scene(meshes=[arm, lid, box], nodes=nodes, skeletons=[Skeleton("arm", bones)],
                 animations=[wave, nod],
                 cameras=[Camera("eye", fov_y=math.radians(40), aspect=1.5, near=0.1,
                                 far=100),
                          Camera("top", "orthographic", aspect=2.0, near=1, far=50,
                                 ortho_height=8)],
                 lights=[Light("spot", "spot", (1, 0.5, 0.25), outer_cone=math.radians(30),
                               metadata={"constant_attenuation": 1.0,
                                         "quadratic_attenuation": 0.01,
                                         "falloff_exponent": 2.0}),
                         Light("lamp", "point", (1, 1, 1)), Light("sun", "directional"),
                         Light("sky", "ambient", (0.2, 0.2, 0.2))])


@pytest.fixture()
def written(tmp_path):
    scene = _scene()
    out = tmp_path / "rig.dae"
    modelgram.save(scene, out)
    return scene, out


def test_written_rig_validates_clean(written):
    from test_collada_rules import daevalidator
    _, out = written
    report = modelgram.validate(out)
    assert not report.findings, report.to_text()
    assert "COLLADA_SCHEMA_UNAVAILABLE" not in report.to_text()
    assert daevalidator(out) == set()


def test_assimp_counts_what_we_wrote(written, tmp_path):
    scene, out = written
    # assimp 5.2.5 keeps the "#" of a <morph source="#geometry1"> and, making any other mesh,
    # resolves every controller's mesh: a document with a morph and another mesh fails
    # (its later versions strip it); CTS morph_two_targets loads only as it has no other mesh
    run = assimp_info(out)
    assert run.returncode != 0 and 'Unable to resolve library reference "#geometry1"' in \
        run.stdout + run.stderr
    scene.meshes[1].morph_targets = []
    scene.animations[0].channels = scene.animations[0].channels[:3]
    plain = tmp_path / "unmorphed.dae"
    modelgram.save(scene, plain)
    run = assimp_info(plain)
    assert run.returncode == 0, run.stdout[-600:] + run.stderr[-600:]
    theirs = {k: int(v) for k, v in _MORE.findall(run.stdout)}
    # bones: the joints weighing on the arm (all 3); animations: one a clip; channels: one an
    # animated node (3 bones and the box); cameras and lights: one an instance
    assert theirs == {"Meshes": 3, "Animations": 2, "Cameras": 2, "Lights": 4, "Bones": 3,
                      "Animation Channels": 4}


def test_pycollada_and_trimesh_load_what_we_wrote(written):
    collada = pytest.importorskip("collada")
    scene, out = written
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = collada.Collada(str(out))           # strict: no error ignored
    kinds = sorted(type(x).__name__ for x in c.controllers)
    assert kinds == ["Morph", "Skin"]
    assert (len(c.animations), len(c.cameras), len(c.lights)) == (2, 2, 4)
    (skin,) = [x for x in c.controllers if type(x).__name__ == "Skin"]
    assert len(skin.joint_matrices) == 3 and len(skin.index) == 8
    bound = list(c.scene.objects("controller"))
    assert sorted(type(b).__name__ for b in bound) == ["BoundMorph", "BoundSkin"]
    trimesh = pytest.importorskip("trimesh")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        loaded = trimesh.load(str(out), force="scene")
    # trimesh reads instance_geometry only: the box (skinned and morphed meshes are
    # instance_controllers)
    assert [len(g.faces) for g in loaded.geometry.values()] == [1]


def _poses(scene, animation, k, times):
    return bone_matrices(scene, k, bone_channels(animation, k), times)


def test_round_trip_keeps_bones_weights_morphs_animations_cameras_lights(written):
    scene, out = written
    back = modelgram.load(out)
    (skeleton,) = back.skeletons
    assert [(b.name, b.parent) for b in skeleton.bones] == \
        [(b.name, b.parent) for b in scene.skeletons[0].bones]
    np.testing.assert_allclose([b.bind_matrix for b in skeleton.bones],
                               [b.bind_matrix for b in scene.skeletons[0].bones], atol=1e-12)
    arm = next(m for m in back.meshes if m.name == "arm")
    source = scene.meshes[0]
    order = arm.metadata["collada_vertex_index"]      # the written vertex of each read back
    want = np.where(source.skin.weights[order] > 0, source.skin.joints[order], -1)
    got = np.where(arm.skin.weights > 0, arm.skin.joints, -1)
    for row in range(len(order)):
        ours = sorted(zip(got[row].tolist(), arm.skin.weights[row].tolist()))
        theirs = sorted(zip(want[row].tolist(), source.skin.weights[order][row].tolist()))
        assert [j for j, _ in ours] == [j for j, _ in theirs]
        np.testing.assert_allclose([w for _, w in ours], [w for _, w in theirs], atol=1e-7)
    lid = next(m for m in back.meshes if m.name == "lid")
    assert [(t.name, t.relative) for t in lid.morph_targets] == [("up", True), ("out", True)]
    np.testing.assert_allclose(lid.morph_targets[0].positions, [[0, 0, 1]] * 4)
    assert [(a.name, a.duration) for a in back.animations] == [("wave", 1.0), ("nod", 2.0)]
    for a, b in zip(scene.animations, back.animations):
        times = np.linspace(0, a.duration, 9)
        np.testing.assert_allclose(_poses(back, b, 0, times), _poses(scene, a, 0, times),
                                   atol=1e-5)
    box = next(c for c in back.animations[0].channels if c.target == "node")
    assert back.nodes[box.index].name == "box"
    np.testing.assert_allclose(box.translations, [[3, 0, 0], [3, 1, 0], [3, 2, 0]], atol=1e-6)
    (weights,) = [c for c in back.animations[0].channels if isinstance(c, MorphChannel)]
    assert back.meshes[weights.mesh].name == "lid"
    np.testing.assert_allclose(weights.weights, [[0, 0], [0.5, 0.25], [1, 0]], atol=1e-6)
    eye, top = back.cameras
    assert eye.fov_y == pytest.approx(math.radians(40)) and eye.aspect == 1.5
    assert (top.projection, top.ortho_height, top.aspect) == ("orthographic", 8, 2)
    assert [(li.name, li.kind) for li in back.lights] == \
        [(li.name, li.kind) for li in scene.lights]
    assert back.lights[0].outer_cone == pytest.approx(math.radians(30))
    assert back.lights[0].metadata["quadratic_attenuation"] == 0.01
    holders = {n.name: (n.camera, n.light) for n in back.nodes}
    assert holders["top"] == (1, 0) and holders["eye"] == (0, None)


def test_the_plan_keeps_what_is_written():
    from modelgram.runtime import registry
    from modelgram.runtime.convert import holds_of, plan
    said = plan(_scene(), holds_of(registry.get("collada")), "collada")
    features = {i.feature for i in said.items}
    assert {"skeletons", "skinned", "poses", "skeleton_animations", "pose_animations",
            "node_animations", "cameras", "lights"} <= features
    assert all(i.action != "drop" for i in said.items), said


# -- corpus scenes round-trip ------------------------------------------------------------------

def _bob():
    folder = CORPUS / "md5" / "katsbits_bob"
    return attach(api.load(folder / "Bob.md5mesh"), api.load(folder / "Bob.md5anim"))


ROUND_TRIPS = {
    "collada/assimp/box_nested_animation.dae": None,
    "collada/assimp/library_animation_clips.dae": None,
    "collada/khronos-cts-1.4.1/skin_1_influence.dae": None,
    "collada/khronos-cts-1.4.1/morph_two_targets.dae": None,
    "collada/castle-engine/cart-collada140.dae": None,
    "md5/katsbits_bob/Bob.md5mesh + Bob.md5anim": _bob,
    "ogre/ogre-media/models/robot.mesh.xml": None,
    "fbx/assimp/huesitos.fbx": None,
    "fbx/ufbx/blender_293_barbarian_7400_binary.fbx": None,
    "fbx/ufbx/maya_game_sausage_7500_binary_wiggle.fbx": None,
}


def _weights_by_vertex(mesh):
    """Each vertex's position and its sorted (joint, weight) influences, as sorted rows."""
    w = np.where(mesh.skin.weights > 0, mesh.skin.weights, 0)
    j = np.where(w > 0, mesh.skin.joints, -1)
    order = np.lexsort((j, -w), axis=1)       # heaviest first, equal weights by joint
    j, w = np.take_along_axis(j, order, 1), np.take_along_axis(w, order, 1)
    used = max(int((w > 0).sum(axis=1).max(initial=1)), 1)   # slots beyond: weight 0 only
    rows = np.hstack([mesh.positions.astype(np.float64), j[:, :used], w[:, :used]])
    return np.unique(np.round(rows, 5), axis=0)


@pytest.mark.parametrize("name", sorted(ROUND_TRIPS))
def test_corpus_scenes_round_trip_through_collada(name, tmp_path):
    make = ROUND_TRIPS[name]
    scene = make() if make else api.load(CORPUS / name)
    out = tmp_path / "again.dae"
    modelgram.save(scene, out)
    report = modelgram.validate(out)
    assert report.ok, report.to_text()
    assert {f.code for f in report.findings} <= {"COLLADA_FILE_MISSING", "LINK_OUTSIDE",
                                                 "COLLADA_SKIN_WEIGHTS"}, report.to_text()
    back = modelgram.load(out)
    assert [[(b.name, b.parent) for b in k.bones] for k in back.skeletons] == \
        [[(b.name, b.parent) for b in k.bones] for k in scene.skeletons]
    for k1, k2 in zip(scene.skeletons, back.skeletons):
        np.testing.assert_allclose([b.bind_matrix for b in k2.bones],
                                   [b.bind_matrix for b in k1.bones], rtol=1e-9, atol=1e-9)
    skinned = [m for m in scene.meshes if m.skin is not None and m.num_faces]
    again = [m for m in back.meshes if m.skin is not None]
    assert len(again) == len(skinned)
    for m1, m2 in zip(skinned, again):
        np.testing.assert_allclose(_weights_by_vertex(m2), _weights_by_vertex(m1), atol=1e-5)
    assert [len(m.morph_targets) for m in back.meshes if m.morph_targets] == \
        [len(m.morph_targets) for m in scene.meshes if m.morph_targets and m.num_faces]
    assert [(a.name, round(a.duration, 6)) for a in back.animations] == \
        [(a.name, round(a.duration, 6)) for a in scene.animations]
    for a1, a2 in zip(scene.animations, back.animations):
        for k in range(len(scene.skeletons)):
            times = key_times(a1, k)
            if not len(times):
                continue
            # at the keys: as written; between them the reader's union of key times splits
            # a span, and nlerp over the parts differs from nlerp over the whole by
            # O(angle^3) (robot's Die: 4e-3 of its size)
            between = np.linspace(times[0], times[-1], 11)
            for at, tolerance in ((times, 1e-5), (between, 1e-2)):
                want, got = _poses(scene, a1, k, at), _poses(back, a2, k, at)
                scale = max(1.0, float(np.abs(want[..., :3, 3]).max()))
                np.testing.assert_allclose(got, want, atol=tolerance * scale, err_msg=a1.name)
    assert (len(back.cameras), len(back.lights)) == (len(scene.cameras), len(scene.lights))
    # and assimp loads it with the bones and animations we wrote
    run = assimp_info(out)
    if any(m.morph_targets for m in back.meshes):
        return     # assimp 5.2.5 fails on a morph beside other meshes (test above)
    assert run.returncode == 0, run.stdout[-600:] + run.stderr[-600:]
    theirs = {k: int(v) for k, v in _MORE.findall(run.stdout)}
    assert theirs["Animations"] == len(back.animations)
    assert theirs["Bones"] == sum(len(set(m.skin.joints[m.skin.weights > 0].tolist()))
                                  for m in back.meshes if m.skin is not None)


def test_md2_frames_round_trip_as_stepping_morph_weights(tmp_path):
    source = api.load(CORPUS / "md2" / "assimp" / "faerie.md2")
    out = tmp_path / "faerie.dae"
    plan = api.convert(CORPUS / "md2" / "assimp" / "faerie.md2", out, "collada",
                       warn=lambda line: None)
    assert all(i.action != "drop" for i in plan.items)
    report = modelgram.validate(out)
    assert {f.code for f in report.findings} <= {"COLLADA_FILE_MISSING"}, report.to_text()
    back = api.load(out)
    ((mesh,), (original,)) = back.meshes, source.meshes
    assert len(mesh.morph_targets) == len(original.morph_targets) == 198
    assert not any(t.relative for t in mesh.morph_targets)
    order = mesh.metadata["collada_vertex_index"]
    np.testing.assert_allclose(mesh.morph_targets[57].positions,
                               original.morph_targets[57].positions[order], atol=1e-6)
    assert [(a.name, a.duration) for a in back.animations] == \
        [(a.name, a.duration) for a in source.animations]
    for a1, a2 in zip(source.animations, back.animations):
        (c1,), (c2,) = a1.channels, a2.channels
        np.testing.assert_allclose(c2.times, c1.times)
        assert (np.asarray(c2.weights).argmax(axis=1) == np.asarray(c1.targets)).all()


# -- property: random rigs write clean and read back --------------------------------------------

from hypothesis import HealthCheck, given, settings          # noqa: E402
from hypothesis import strategies as st                      # noqa: E402


@st.composite
def rigs(draw):
    """A mesh skinned to a random bone tree (random rigid bind poses), 1 or 2 animations of
    random bone channels (each with some of translations, rotations, scales), maybe a
    relative morph target."""
    seed = draw(st.integers(0, 2 ** 31 - 1))
    rng = np.random.default_rng(seed)
    b = draw(st.integers(1, 6))
    parents = [-1] + [int(rng.integers(-1, i)) for i in range(1, b)]
    turn = quaternions_from_axis_angles(rng.uniform(-3, 3, b), rng.normal(size=(b, 3)))
    bind = compose_transforms(rng.normal(size=(b, 3)), turn, np.ones((b, 3)))
    n = draw(st.integers(3, 12))
    k = draw(st.integers(1, 3))
    weights = rng.random((n, k)).astype(np.float32)
    weights[rng.random((n, k)) < 0.3] = 0
    weights[:, 0] += 0.1
    weights /= weights.sum(axis=1, keepdims=True)
    mesh = Mesh("skin", rng.normal(size=(n, 3)).astype(np.float32),
                (np.arange(n)[:, None] + np.arange(3)) % n,     # every vertex used
                skin=Skin(rng.integers(0, b, (n, k)).astype(np.int32), weights, 0))
    if draw(st.booleans()):
        mesh.morph_targets = [MorphTarget("bulge", rng.normal(size=(n, 3)).astype(np.float32),
                                          relative=True)]
    animations = []
    for a in range(draw(st.integers(1, 2))):
        channels = []
        for bone in rng.choice(b, size=int(rng.integers(1, b + 1)), replace=False):
            keys = int(rng.integers(1, 5))
            times = np.sort(rng.choice(np.arange(0, 48) / 24, size=keys, replace=False))
            channels.append(NodeChannel(
                "bone", int(bone), times,
                rng.normal(size=(keys, 3)) if rng.random() < 0.7 else None,
                quaternions_from_axis_angles(rng.uniform(-1.5, 1.5, keys),
                                             rng.normal(size=(keys, 3)))
                if rng.random() < 0.7 else None,
                rng.uniform(0.5, 2, (keys, 3)) if rng.random() < 0.3 else None))
        animations.append(Animation(f"take {a}", float(max(c.times[-1] for c in channels)),
                                    channels))
    return Scene(meshes=[mesh], nodes=[Node("root"), Node("body", 0, meshes=[0])],
                 skeletons=[Skeleton("rig", [Bone(f"bone {i}", p, bind[i])
                                             for i, p in enumerate(parents)])],
                 animations=animations)


SLOW_OK = settings(max_examples=10, deadline=None,
                   suppress_health_check=[HealthCheck.too_slow,
                                          HealthCheck.function_scoped_fixture])


def _clean_and_back(scene, out):
    """The scene saved to `out`, which must validate with no finding at all, read back."""
    modelgram.save(scene, out)
    findings = modelgram.validate(out).findings
    assert not findings, findings
    return modelgram.load(out)


@SLOW_OK
@given(scene=rigs())
def test_any_rig_writes_clean_and_reads_back(scene, tmp_path):
    back = _clean_and_back(scene, tmp_path / "rig.dae")
    assert [(b.name, b.parent) for b in back.skeletons[0].bones] == \
        [(b.name, b.parent) for b in scene.skeletons[0].bones]
    np.testing.assert_allclose([b.bind_matrix for b in back.skeletons[0].bones],
                               [b.bind_matrix for b in scene.skeletons[0].bones], atol=1e-9)
    (mesh,) = back.meshes
    np.testing.assert_allclose(_weights_by_vertex(mesh), _weights_by_vertex(scene.meshes[0]),
                               atol=1e-5)
    assert [(a.name, a.duration) for a in back.animations] == \
        [(a.name, a.duration) for a in scene.animations]
    for a1, a2 in zip(scene.animations, back.animations):
        times = key_times(a1, 0)
        np.testing.assert_allclose(_poses(back, a2, 0, times), _poses(scene, a1, 0, times),
                                   atol=1e-6)
