"""COLLADA skins, morphs, animations, cameras and lights -> scene (schemas/collada/motion.py,
optics.py): hand-made documents for each addressing and interpolation case, and every
corpus file against assimp (`assimp info`'s counts, impasse's sampled poses) and pycollada
(controllers, weights, bind matrices, cameras, lights). Differences are explained here and
in spec_notes/collada.md ("Controllers, animations, cameras and lights")."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest

import modelgram
from modelgram.runtime.scene import MorphChannel, NodeChannel
from modelgram.runtime.scene.sampling import sample_linear, sample_rotations
from modelgram.runtime.scene.transforms import compose_transforms

from conftest import CORPUS
from test_collada_scene import (
    ASSIMP_FILES, ASSIMP_SKELETON, CORPUS_FILES, dae, rel, source, to_scene,
)

TRI = (source("pos", [0, 0, 0, 1, 0, 0, 0, 1, 0], 3) +
       '<vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>'
       '<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p>'
       "</triangles>")


def _names(sid: str, names: list[str], kind: str = "Name_array", param: str = "JOINT") -> str:
    return (f'<source id="{sid}"><{kind} id="{sid}-a" count="{len(names)}">{" ".join(names)}'
            f'</{kind}><technique_common><accessor source="#{sid}-a" count="{len(names)}" '
            f'stride="1"><param name="{param}" type="name"/></accessor></technique_common>'
            "</source>")


def _matrices(sid: str, matrices) -> str:
    flat = np.asarray(matrices, np.float64).reshape(-1)
    return (f'<source id="{sid}"><float_array id="{sid}-a" count="{len(flat)}">'
            f'{" ".join(map(str, flat))}</float_array><technique_common>'
            f'<accessor source="#{sid}-a" count="{len(flat) // 16}" stride="16">'
            '<param name="TRANSFORM" type="float4x4"/></accessor></technique_common></source>')


def _geometry_library(extra: str = "") -> str:
    return (f'<library_geometries><geometry id="g" name="geo"><mesh>{TRI}</mesh></geometry>'
            f"{extra}</library_geometries>")


def _moved(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _skin_document(joints="Name_array", skeleton=True, bind_shape=None) -> str:
    names = ["b0", "b1"] if joints == "Name_array" else ["j0", "j1"]
    ibm = [np.linalg.inv(_moved(0, 0, 0)), np.linalg.inv(_moved(0, 1, 0))]
    shape = "" if bind_shape is None else \
        f"<bind_shape_matrix>{' '.join(map(str, np.ravel(bind_shape)))}</bind_shape_matrix>"
    controller = (
        '<library_controllers><controller id="c"><skin source="#g">' + shape +
        _names("joints", names, joints) + _matrices("ibm", ibm) +
        source("w", [1.0, 0.25, 0.75, 0.5], 1, "W") +
        '<joints><input semantic="JOINT" source="#joints"/>'
        '<input semantic="INV_BIND_MATRIX" source="#ibm"/></joints>'
        '<vertex_weights count="3"><input semantic="JOINT" source="#joints" offset="0"/>'
        '<input semantic="WEIGHT" source="#w" offset="1"/>'
        "<vcount>1 2 2</vcount><v>0 0 0 1 1 2 1 3 -1 3</v></vertex_weights>"
        "</skin></controller></library_controllers>")
    nodes = ('<node id="j0" sid="b0" name="root" type="JOINT"><translate sid="t">0 0 0</translate>'
             '<node id="j1" sid="b1" name="tip" type="JOINT"><translate sid="t">0 1 0</translate>'
             "</node></node>"
             '<node id="body"><instance_controller url="#c">' +
             ("<skeleton>#j0</skeleton>" if skeleton else "") + "</instance_controller></node>")
    return dae(scene=nodes, libraries=_geometry_library() + controller)


# -- skins -------------------------------------------------------------------------------------

@pytest.mark.parametrize("joints", ["Name_array", "IDREF_array"])
def test_skin_bones_weights_and_bind_matrices(joints):
    s = to_scene(_skin_document(joints))
    ((skeleton,), (mesh,)) = s.skeletons, s.meshes
    assert [b.name for b in skeleton.bones] == ["root", "tip"]
    assert [b.parent for b in skeleton.bones] == [-1, 0]
    np.testing.assert_allclose(skeleton.bones[1].bind_matrix, _moved(0, 1, 0))
    # vertex 0: joint 0 weight 1; vertex 1: (1, 0.75), (0, 0.25) heaviest first; vertex 2:
    # the bind shape's influence (joint -1) dropped, joint 1 weight 0.5
    order = mesh.metadata["collada_vertex_index"]
    joints_, weights = mesh.skin.joints[np.argsort(order)], mesh.skin.weights[np.argsort(order)]
    assert joints_.tolist() == [[0, 0], [1, 0], [1, 0]]
    np.testing.assert_allclose(weights, [[1, 0], [0.75, 0.25], [0.5, 0]])


def test_skin_bind_shape_folds_into_the_bind_matrices():
    shape = _moved(5, 0, 0)
    s = to_scene(_skin_document(bind_shape=shape))
    np.testing.assert_allclose(s.skeletons[0].bones[1].bind_matrix,
                               np.linalg.inv(np.linalg.inv(_moved(0, 1, 0)) @ shape))
    np.testing.assert_allclose(s.meshes[0].metadata["collada_bind_shape_matrix"], shape)
    np.testing.assert_allclose(s.meshes[0].positions[:, 0].max(), 1)   # positions as stored


def test_skin_without_skeleton_element_finds_sids_in_the_whole_tree():
    s = to_scene(_skin_document(skeleton=False))
    assert [b.name for b in s.skeletons[0].bones] == ["root", "tip"]


def test_two_instances_of_one_skeleton_share_it():
    text = _skin_document().replace(
        '<node id="body">', '<node id="body2"><instance_controller url="#c"><skeleton>#j0'
        '</skeleton></instance_controller></node><node id="body">')
    s = to_scene(text)
    assert len(s.skeletons) == 1 and len(s.meshes) == 2
    assert all(m.skin is not None and m.skin.skeleton == 0 for m in s.meshes)


# -- morphs ------------------------------------------------------------------------------------

def _morph_document(method="NORMALIZED", animate="") -> str:
    target = ('<geometry id="t1"><mesh>' + source("tpos", [0, 0, 1, 1, 0, 1, 0, 1, 1], 3) +
              '<vertices id="tv"><input semantic="POSITION" source="#tpos"/></vertices>'
              '<triangles count="1"><input semantic="VERTEX" source="#tv" offset="0"/>'
              "<p>0 1 2</p></triangles></mesh></geometry>")
    controller = ('<library_controllers><controller id="m"><morph source="#g" method="' + method +
                  '">' + _names("targets", ["t1"], "IDREF_array", "IDREF") +
                  source("mw", [0.3], 1, "W") +
                  '<targets><input semantic="MORPH_TARGET" source="#targets"/>'
                  '<input semantic="MORPH_WEIGHT" source="#mw"/></targets></morph></controller>'
                  "</library_controllers>")
    nodes = '<node id="n"><instance_controller url="#m"/></node>'
    return dae(scene=nodes, libraries=_geometry_library(target) + controller + animate)


@pytest.mark.parametrize("method", ["NORMALIZED", "RELATIVE"])
def test_morph_targets_and_method(method):
    s = to_scene(_morph_document(method))
    (mesh,) = s.meshes
    (target,) = mesh.morph_targets
    assert target.relative == (method == "RELATIVE")
    np.testing.assert_allclose(target.positions[:, 2], 1)
    assert mesh.metadata["collada_morph_weights"] == [0.3]


def _animation(aid: str, target: str, times, values, params="X", interpolation="LINEAR",
               width=1, extra_sources="", extra_inputs="") -> str:
    times, values = list(times), list(values)
    kind = {1: "float", 16: "float4x4"}[width]
    return (f'<animation id="{aid}"><source id="{aid}-in"><float_array id="{aid}-in-a" '
            f'count="{len(times)}">{" ".join(map(str, times))}</float_array><technique_common>'
            f'<accessor source="#{aid}-in-a" count="{len(times)}" stride="1">'
            '<param name="TIME" type="float"/></accessor></technique_common></source>'
            f'<source id="{aid}-out"><float_array id="{aid}-out-a" count="{len(values)}">'
            f'{" ".join(map(str, values))}</float_array><technique_common>'
            f'<accessor source="#{aid}-out-a" count="{len(values) // width}" stride="{width}">'
            f'<param name="{params}" type="{kind}"/></accessor></technique_common></source>'
            + _names(f"{aid}-interp", [interpolation] * len(times), param="INTERPOLATION")
            + extra_sources +
            f'<sampler id="{aid}-s"><input semantic="INPUT" source="#{aid}-in"/>'
            f'<input semantic="OUTPUT" source="#{aid}-out"/>'
            f'<input semantic="INTERPOLATION" source="#{aid}-interp"/>{extra_inputs}</sampler>'
            f'<channel source="#{aid}-s" target="{target}"/></animation>')


def test_morph_weights_are_a_morph_channel():
    anim = ("<library_animations>" + _animation("a", "mw(0)", [0, 1], [0, 1]) +
            "</library_animations>")
    s = to_scene(_morph_document(animate=anim))
    (a,) = s.animations
    (c,) = a.channels
    assert isinstance(c, MorphChannel) and c.mesh == 0
    np.testing.assert_allclose(c.weights[:, 0], [0, 1])


# -- animations --------------------------------------------------------------------------------

NODE = ('<node id="n" name="moved"><translate sid="t">1 2 3</translate>'
        '<rotate sid="rz">0 0 1 0</rotate><scale sid="s">1 1 1</scale>'
        '<instance_geometry url="#g"/></node>')


def _animated(*animations, clips="", node=NODE) -> object:
    return to_scene(dae(scene=node, libraries=_geometry_library() + "<library_animations>" +
                        "".join(animations) + "</library_animations>" + clips))


def _pose(c: NodeChannel, t: float) -> np.ndarray:
    return compose_transforms(sample_linear(c.times, c.translations, [t], None)[0],
                              sample_rotations(c.times, c.rotations, np.array([t]), None)[0],
                              sample_linear(c.times, c.scales, [t], None)[0])


def test_member_targets_compose_the_node_stack():
    s = _animated(_animation("x", "n/t.X", [0, 1, 2], [0, 10, 20]),
                  _animation("r", "n/rz.ANGLE", [0, 2], [0, 90]))
    (a,) = s.animations
    (c,) = a.channels
    assert c.target == "node" and s.nodes[c.index].name == "moved"
    np.testing.assert_allclose(c.times, [0, 1, 2])        # the union of the key times
    np.testing.assert_allclose(c.translations[:, 0], [0, 10, 20])
    np.testing.assert_allclose(c.translations[:, 1:], [[2, 3]] * 3)
    turn = math.radians(45) / 2                        # 45 degrees at t = 1, z up
    np.testing.assert_allclose(c.rotations[1], [0, 0, math.sin(turn), math.cos(turn)],
                               atol=1e-12)
    assert a.duration == 2


def test_full_turns_between_keys_are_kept():
    s = _animated(_animation("r", "n/rz.ANGLE", [0, 1], [0, 720]))
    c = s.animations[0].channels[0]
    assert len(c.times) >= 9                           # at most 90 degrees a step
    angles = 2 * np.degrees(np.arctan2(c.rotations[:, 2], c.rotations[:, 3]))
    steps = np.abs((np.diff(angles) + 180) % 360 - 180)
    assert (steps <= 90 + 1e-9).all() and steps.sum() == pytest.approx(720)


def test_matrix_element_and_whole_matrix_targets():
    node = ('<node id="n"><matrix sid="m">1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</matrix>'
            '<instance_geometry url="#g"/></node>')
    s = _animated(_animation("e", "n/m(1)(3)", [0, 1], [0, 4]), node=node)
    c = s.animations[0].channels[0]
    np.testing.assert_allclose(c.translations[:, 1], [0, 4])     # row 1, column 3: y
    whole = np.stack([_moved(0, 0, 0), _moved(3, 0, 0)]).reshape(-1)
    s = _animated(_animation("w", "n/m", [0, 1], whole, "TRANSFORM", width=16), node=node)
    c = s.animations[0].channels[0]
    np.testing.assert_allclose(c.translations[:, 0], [0, 3])


def test_step_and_bezier_interpolation_between_other_keys():
    # the X channel's keys at 0 and 2; another channel's key at 1 makes a time between them
    tangents = ('<source id="b-it"><float_array id="b-it-a" count="4">0 0 1.5 10</float_array>'
                '<technique_common><accessor source="#b-it-a" count="2" stride="2">'
                '<param name="X" type="float"/><param name="Y" type="float"/></accessor>'
                '</technique_common></source>'
                '<source id="b-ot"><float_array id="b-ot-a" count="4">0.5 0 2 10</float_array>'
                '<technique_common><accessor source="#b-ot-a" count="2" stride="2">'
                '<param name="X" type="float"/><param name="Y" type="float"/></accessor>'
                '</technique_common></source>')
    inputs = ('<input semantic="IN_TANGENT" source="#b-it"/>'
              '<input semantic="OUT_TANGENT" source="#b-ot"/>')
    other = _animation("o", "n/s.X", [0, 1, 2], [1, 1, 1])
    s = _animated(_animation("b", "n/t.X", [0, 2], [0, 10], interpolation="BEZIER",
                             extra_sources=tangents, extra_inputs=inputs), other)
    c = s.animations[0].channels[0]
    # control points (0, 0), (0.5, 0), (1.5, 10), (2, 10): symmetric, so x(1) = 5
    np.testing.assert_allclose(c.translations[:, 0], [0, 5, 10], atol=1e-6)
    s = _animated(_animation("st", "n/t.X", [0, 2], [0, 10], interpolation="STEP"), other)
    np.testing.assert_allclose(s.animations[0].channels[0].translations[:, 0], [0, 0, 10])


def test_nested_animations_and_clips():
    nested = ('<animation id="outer" name="outer">' +
              _animation("x", "n/t.X", [0, 1], [0, 1]) +
              _animation("y", "n/t.Y", [0, 3], [0, 1]) + "</animation>")
    s = _animated(nested)
    assert [(a.name, a.duration, len(a.channels)) for a in s.animations] == [("outer", 3, 1)]
    clips = ('<library_animation_clips><animation_clip id="c1" name="walk" start="1" end="2">'
             '<instance_animation url="#y"/></animation_clip>'
             '<animation_clip id="c2" name="wave" start="0" end="1">'
             '<instance_animation url="#x"/></animation_clip></library_animation_clips>')
    s = _animated(nested, clips=clips)
    assert [(a.name, a.duration) for a in s.animations] == [("walk", 1), ("wave", 1)]
    walk = s.animations[0].channels[0]
    np.testing.assert_allclose(walk.times, [0, 1])           # from the clip's start
    np.testing.assert_allclose(walk.translations[:, 1], [1 / 3, 2 / 3])


def test_joint_channels_are_bone_channels_relative_to_their_parent_bone():
    anim = ("<library_animations>" + _animation("a", "j1/t.Y", [0, 1], [1, 3]) +
            _animation("r", "j0/t.X", [0, 1], [0, 2]) + "</library_animations>")
    text = _skin_document().replace("</library_controllers>", "</library_controllers>" + anim)
    s = to_scene(text)
    channels = sorted(s.animations[0].channels, key=lambda c: c.index)
    assert [(c.target, c.index) for c in channels] == [("bone", 0), ("bone", 1)]
    np.testing.assert_allclose(channels[1].translations, [[0, 1, 0], [0, 3, 0]])
    np.testing.assert_allclose(channels[0].translations, [[0, 0, 0], [2, 0, 0]])


def test_unresolved_targets_are_said():
    s = _animated(_animation("x", "nowhere/t.X", [0, 1], [0, 1]))
    assert not s.animations
    assert any("nowhere/t.X" in line for line in s.metadata["unread"])


# -- cameras and lights ------------------------------------------------------------------------

def test_cameras_and_lights():
    libraries = (
        '<library_cameras><camera id="p" name="persp"><optics><technique_common><perspective>'
        "<xfov>90</xfov><aspect_ratio>2</aspect_ratio><znear>0.5</znear><zfar>50</zfar>"
        "</perspective></technique_common></optics></camera>"
        '<camera id="o"><optics><technique_common><orthographic><xmag>4</xmag><ymag>2</ymag>'
        "<znear>1</znear><zfar>9</zfar></orthographic></technique_common></optics></camera>"
        "</library_cameras><library_lights>"
        '<light id="s" name="spot"><technique_common><spot><color>1 0.5 0.25</color>'
        "<constant_attenuation>1</constant_attenuation><quadratic_attenuation>0.1"
        "</quadratic_attenuation><falloff_angle>60</falloff_angle><falloff_exponent>2"
        "</falloff_exponent></spot></technique_common></light>"
        '<light id="a"><technique_common><ambient><color>0.1 0.1 0.1</color></ambient>'
        "</technique_common></light></library_lights>")
    nodes = ('<node id="c"><instance_camera url="#p"/><instance_camera url="#o"/></node>'
             '<node id="l"><instance_light url="#s"/></node>')
    s = to_scene(dae(scene=nodes, libraries=libraries))
    persp, ortho = s.cameras
    assert persp.aspect == 2 and (persp.near, persp.far) == (0.5, 50)
    assert persp.fov_y == pytest.approx(2 * math.atan(math.tan(math.radians(45)) / 2))
    assert ortho.projection == "orthographic" and ortho.ortho_height == 4 and ortho.aspect == 2
    spot, ambient = s.lights
    assert (spot.kind, spot.color, ambient.kind) == ("spot", (1.0, 0.5, 0.25), "ambient")
    assert spot.outer_cone == pytest.approx(math.radians(30))
    assert spot.metadata["quadratic_attenuation"] == 0.1
    holders = {n.name: (n.camera, n.light) for n in s.nodes}
    assert holders["c"] == (0, None) and holders["l"] == (None, 0)
    assert holders["c-o"] == (1, None)          # a second camera: a child node of its own


# -- the corpus against assimp and pycollada --------------------------------------------------

MOTION_FILES = [p for p in CORPUS_FILES if re.search(
    rb"<(controller|animation|camera|light)[ >]", p.read_bytes().replace(b"\x00", b""))]
_MORE = re.compile(r"^(Animations|Cameras|Lights|Bones|Animation Channels):\s+(\d+)", re.MULTILINE)


def test_motion_files_are_there():
    assert len(MOTION_FILES) >= 30


@pytest.mark.parametrize("path", [p for p in MOTION_FILES if p in ASSIMP_FILES],
                         ids=lambda p: str(p.relative_to(CORPUS)))
def test_motion_counts_equal_assimp(path):
    """Bones (assimp counts, per mesh, the joints that weigh on it), animations (one of
    every channel, or one a clip), channels (one an animated node), cameras and lights (an
    instance each)."""
    from peers import assimp_info
    run = assimp_info(path)
    assert run.returncode == 0
    theirs = {k: int(v) for k, v in _MORE.findall(run.stdout)}
    scene = modelgram.load(path)
    ours = {"Animations": len(scene.animations),
            "Animation Channels": sum(len(a.channels) for a in scene.animations),
            "Cameras": sum(n.camera is not None for n in scene.nodes),
            "Lights": sum(n.light is not None for n in scene.nodes),
            "Bones": sum(len(set(m.skin.joints[m.skin.weights > 0].tolist()))
                         for m in scene.meshes if m.skin is not None)}
    if rel(path) in ASSIMP_SKELETON:
        # assimp draws the node tree as a mesh of bones (a bone a node): no skin of ours
        assert theirs.pop("Bones") > 0 and ours.pop("Bones") == 0
    assert ours == {k: theirs[k] for k in ours}


def _pycollada(path):
    collada = pytest.importorskip("collada")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return collada.Collada(str(path), ignore=[collada.common.DaeError])


@pytest.mark.parametrize("path", MOTION_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_motion_equals_pycollada(path):
    """Controllers (a skin and a morph each), top-level animations, cameras and lights of the
    libraries; each skin's weights per vertex and bind matrices."""
    import collada
    c = _pycollada(path)
    scene = modelgram.load(path)
    controllers = sum(m.skin is not None for m in scene.meshes) + \
        sum(bool(m.morph_targets) for m in scene.meshes)
    assert len(c.controllers) == controllers
    assert len(c.animations) == scene.metadata.get("collada_animation_elements", 0)
    # cube_tristrips declares ids "light" and "pointLightShape1" twice each: pycollada keeps
    # one light an id, we keep every library light (the first of an id is the one instanced)
    ids = [li.metadata["collada_id"] for li in scene.lights]
    assert len(c.lights) == len(set(ids))
    assert len(c.cameras) == len(scene.cameras)
    assert [type(x).__name__ == "OrthographicCamera" for x in c.cameras] == \
        [x.projection == "orthographic" for x in scene.cameras]
    for skin in (x for x in c.controllers if isinstance(x, collada.controller.Skin)):
        (mesh,) = [m for m in scene.meshes if m.skin is not None]
        bones = scene.skeletons[mesh.skin.skeleton].bones
        bind = np.stack([b.bind_matrix for b in bones])
        joints = [str(j) for j in skin.weight_joints.data.reshape(-1)]      # in joint order
        theirs = np.stack([skin.joint_matrices[j] for j in joints])
        np.testing.assert_allclose(np.linalg.inv(bind), theirs @ skin.bind_shape_matrix,
                                   atol=1e-5)
        vertex = mesh.metadata["collada_vertex_index"]
        for v in np.unique(vertex)[:200]:
            row = np.flatnonzero(vertex == v)[0]
            pairs = np.asarray(skin.index[v]).reshape(-1, 2)
            pairs = pairs[pairs[:, 0] >= 0]
            theirs = sorted(zip(pairs[:, 0].tolist(),
                                np.asarray(skin.weights)[pairs[:, 1]].reshape(-1).tolist()))
            got = mesh.skin.weights[row] > 0
            ours = sorted(zip(mesh.skin.joints[row][got].tolist(),
                              mesh.skin.weights[row][got].tolist()))
            assert [j for j, _ in ours] == [j for j, _ in theirs]
            np.testing.assert_allclose([w for _, w in ours], [w for _, w in theirs], atol=1e-6)
        sums = mesh.skin.weights.sum(axis=1)
        assert np.abs(sums - 1).max() < 0.03              # library_animation_clips: 0.971


def _impasse_scene(path):
    impasse = pytest.importorskip("impasse")
    return impasse.load(str(path))


ANIMATED = [p for p in MOTION_FILES if p in ASSIMP_FILES and b"<channel" in p.read_bytes()]


@pytest.mark.parametrize("path", ANIMATED, ids=lambda p: str(p.relative_to(CORPUS)))
def test_sampled_poses_equal_assimp(path):
    """Each channel's pose at 7 times across it against assimp's (impasse: its channel keys
    sampled the same way, node-local; a root bone's in model space: its path from the scene's
    root, assimp's own root node (its up-axis turn) left out)."""
    sc = _impasse_scene(path)
    anim = sc.animations[0]
    tps = anim.ticks_per_second or 1.0
    parent, local = {}, {}

    def walk(n, up):
        parent[n.name], local[n.name] = up, np.array(n.transformation, np.float64)
        for k in n.children:
            walk(k, n.name)
    walk(sc.root_node, None)
    keys = {c.node_name: c for c in anim.channels}

    def theirs(name, t):
        if name not in keys:
            return local[name]
        c = keys[name]

        def times(ks):
            return np.array([k.time for k in ks]) / tps
        return compose_transforms(
            sample_linear(times(c.position_keys), [k.value for k in c.position_keys], [t], None)[0],
            sample_rotations(times(c.rotation_keys),
                             np.array([k.value for k in c.rotation_keys])[:, [1, 2, 3, 0]],
                             np.array([t]), None)[0],
            sample_linear(times(c.scaling_keys), [k.value for k in c.scaling_keys], [t], None)[0])

    def world(name, t):
        m, at = np.eye(4), name
        while at is not None and parent[at] is not None:
            m, at = theirs(at, t) @ m, parent[at]
        return m
    scene = modelgram.load(path)
    (a,) = scene.animations
    assert len(a.channels) == len(anim.channels)
    for c in a.channels:
        if c.target == "node":
            node = scene.nodes[c.index]
            name = node.metadata["collada_id"] if node.metadata["collada_id"] in keys \
                else node.name
        else:
            bone = scene.skeletons[c.skeleton].bones[c.index]
            name = next(n.metadata["collada_id"] for n in scene.nodes if n.name == bone.name)
        for t in np.linspace(c.times[0], c.times[-1], 7):
            expected = theirs(name, t) if c.target == "node" else world(name, t)
            np.testing.assert_allclose(_pose(c, t), expected, atol=2e-4, err_msg=name)


def test_assimp_loads_the_motion_files_we_name():
    assert len(ANIMATED) >= 5
    assert all(rel(p) not in ("assimp/library_animation_clips.dae",) for p in ANIMATED)


def test_daevalidator_has_no_opinion_on_channel_targets():
    """Only our XML_SID_UNRESOLVED checks channel targets (rules), and the reader says in
    `unread` what a target it cannot place names: none in the corpus."""
    for path in MOTION_FILES:
        scene = modelgram.load(path)
        assert not [u for u in scene.metadata.get("unread", []) if "channel" in u], path



def test_hostile_controllers_and_animations_give_a_scene_or_our_error(tmp_path):
    """Attributes replaced (targets, counts, methods, URIs), arrays cut, doubled or given a
    wild value, elements dropped, in every corpus file with controllers, animations,
    cameras or lights: to_scene gives a scene (and save writes it or refuses it) or
    modelgram's own error, never another exception."""
    import copy
    import random

    from modelgram.runtime.errors import ModelgramError
    from modelgram.schemas.collada import scene as collada_scene
    from test_collada_scene import mutate
    rng = random.Random(1515)
    for path in [p for p in MOTION_FILES if p.stat().st_size < 200_000]:
        base = modelgram.parse(path.read_bytes(), "collada")
        for _ in range(10):
            doc = copy.deepcopy(base)
            mutate(doc.data, rng, ["", "-5", "#nothing", "99999999", "a/b.X", "n(3)(9)",
                                   "RELATIVE", "0"], arrays=True)
            try:
                scene = collada_scene.to_scene(doc)
                modelgram.save(scene, tmp_path / "again.dae")
            except ModelgramError:
                pass
