"""FBX animation (schemas/fbx/anim.py): curves (constant, linear, cubic with slopes and
weights), 7.x stacks and 6.x takes into the scene's Animations, node and bone channels, blend
shape weights; checked against ufbx (PyPI, in a child process: its bindings crash on free
and on exit) at every sample time of every channel of every corpus file, and against assimp's
animation and channel counts. Differences are named below and in spec_notes/fbx.md
("Animation")."""

from __future__ import annotations

import json

import numpy as np
import pytest

import modelgram
from modelgram.runtime.scene import MorphChannel, NodeChannel
from modelgram.runtime.scene.transforms import compose_transforms
from modelgram.schemas.fbx import anim

from fbx_corpus import ALL, named, rel
from peers import assimp_info, ufbx_child
from test_fbx_scene import REFUSED, UFBX_REFUSES, load_text

SECOND = anim.KTIME_SECOND

ANIMATED = """; FBX 7.4.0 project file
GlobalSettings:  {
	Properties70:  {
		P: "TimeMode", "enum", "", "",14
		P: "CustomFrameRate", "double", "Number", "",12.5
	}
}
Objects:  {
	Model: 20, "Model::mover", "Null" {
		Properties70:  {
			P: "RotationOrder", "enum", "", "",4
			P: "PreRotation", "Vector3D", "Vector", "",0,0,90
			P: "Lcl Translation", "Lcl Translation", "", "A",5,6,7
		}
	}
	AnimationStack: 1, "AnimStack::walk", "" {
		Properties70:  {
			P: "LocalStart", "KTime", "Time", "",%(start)d
			P: "LocalStop", "KTime", "Time", "",%(stop)d
		}
	}
	AnimationLayer: 2, "AnimLayer::base", "" {
	}
	AnimationCurveNode: 3, "AnimCurveNode::T", "" {
		Properties70:  {
			P: "d|X", "Number", "", "A",0
			P: "d|Y", "Number", "", "A",0
			P: "d|Z", "Number", "", "A",9
		}
	}
	AnimationCurveNode: 4, "AnimCurveNode::R", "" {
		Properties70:  {
			P: "d|X", "Number", "", "A",0
			P: "d|Y", "Number", "", "A",0
			P: "d|Z", "Number", "", "A",0
		}
	}
	AnimationCurve: 5, "AnimCurve::", "" {
		KeyTime: *3 {
			a: %(t0)d,%(t1)d,%(t2)d
		}
		KeyValueFloat: *3 {
			a: 0,10,10
		}
		KeyAttrFlags: *2 {
			a: 4,2
		}
		KeyAttrDataFloat: *8 {
			a: 0,0,0,0,0,0,0,0
		}
		KeyAttrRefCount: *2 {
			a: 1,2
		}
	}
	AnimationCurve: 6, "AnimCurve::", "" {
		KeyTime: *2 {
			a: %(t0)d,%(t2)d
		}
		KeyValueFloat: *2 {
			a: 0,90
		}
		KeyAttrFlags: *1 {
			a: 8
		}
		KeyAttrDataFloat: *4 {
			a: 0,0,218434821,0
		}
		KeyAttrRefCount: *1 {
			a: 2
		}
	}
}
Connections:  {
	C: "OO",20,0
	C: "OO",2,1
	C: "OO",3,2
	C: "OO",4,2
	C: "OP",3,20, "Lcl Translation"
	C: "OP",4,20, "Lcl Rotation"
	C: "OP",5,3, "d|X"
	C: "OP",6,4, "d|Y"
}
""" % {"start": SECOND, "stop": 3 * SECOND, "t0": SECOND, "t1": 2 * SECOND, "t2": 3 * SECOND}


def test_a_stack_of_linear_constant_and_cubic_curves(tmp_path):
    scene = load_text(tmp_path, ANIMATED)
    walk, = scene.animations
    assert (walk.name, walk.duration, walk.frame_rate) == ("walk", 2.0, 12.5)
    assert scene.metadata["fbx_animation_starts"] == [1.0]
    channel, = walk.channels
    assert (channel.target, channel.index) == ("node", 0)
    assert channel.times.tolist() == [0.0, 1.0, 2.0]         # the union, from LocalStart
    # X: linear 0 -> 10, then constant; Y and Z: the curve node's defaults (Z 9, not the
    # model's 7)
    assert np.allclose(channel.translations, [[0, 0, 9], [10, 0, 9], [10, 0, 9]])
    # Y rotation: one cubic segment 0 -> 90 (flat tangents: 45 in the middle), after the
    # PreRotation of 90 about Z, in ZXY order
    for at, degrees in zip(channel.times, (0.0, 45.0, 90.0)):
        want = anim.model_rotation({"PreRotation": [0, 0, 90], "RotationOrder": [4]},
                                   {"Lcl Rotation": np.array([[0, degrees, 0]])})[0]
        got = compose_transforms(np.zeros(3), channel.rotations[int(at)], np.ones(3))[:3, :3]
        assert np.allclose(got, want), at
    assert np.allclose(channel.scales, 1)


def test_cubic_curve_evaluates_as_a_weighted_bezier():
    def curve(times, values, slopes):
        k = anim.Keys(np.array(times), np.array(values))
        return anim._curve(k, np.full(2, anim.CUBIC), np.array(slopes), np.array(slopes),
                           np.full(2, 1 / 3), np.full(2, 1 / 3))
    keys = curve([0.0, 1.0], [0.0, 1.0], [1.0, 1.0])
    at = np.linspace(0, 1, 11)
    assert np.allclose(anim.evaluate(keys, at), at)          # slope 1 both ends: a line
    flat = curve([0.0, 2.0], [0.0, 1.0], [0.0, 0.0])
    got = anim.evaluate(flat, np.array([-1.0, 0.5, 1.0, 1.5, 3.0]))
    assert np.allclose(got, [0, 0.15625, 0.5, 0.84375, 1])  # smoothstep, held at the ends


def test_legacy_key_lists():
    key = [0, 0, "U", "s", 0, 0, "a", 0.25, 0.25, SECOND, -70, "U", "s", 0, -0, "a", 1 / 3,
           1 / 3, 2 * SECOND, 70, "L", 3 * SECOND, 5, "C", "n", 4 * SECOND, 7, "L"]
    curve = anim._legacy_keys(key)
    assert curve.times.tolist() == [0, 1, 2, 3, 4]
    assert curve.values.tolist() == [0, -70, 70, 5, 7]
    assert curve.interpolation.tolist() == [anim.CUBIC, anim.CUBIC, anim.LINEAR,
                                            anim.CONSTANT_NEXT, anim.LINEAR]
    assert np.allclose(curve.right[:2, 0], [0.25, 1 / 3]) and np.allclose(curve.left[1, 0], 0.25)
    assert anim.evaluate(curve, np.array([2.5, 3.5])).tolist() == [37.5, 7]
    assert isinstance(anim._legacy_keys([1, 2]), str)


def test_bad_curves_are_noted_not_read(tmp_path):
    text = ANIMATED.replace("a: 0,10,10", "a: 0,10")
    scene = load_text(tmp_path, text)
    assert any("3 key times, 2 values" in u for u in scene.metadata["unread"])
    assert all(c.translations[:, 0].tolist() == [0.0] * len(c.times)
               for c in scene.animations[0].channels)


# -- differential: ufbx -----------------------------------------------------------------------

UFBX_SCRIPT = r"""
import json, os, sys
import ufbx
keep = []


def matrix(m):
    keep.append(m)
    return [[c.x, c.y, c.z] for c in (m.c0, m.c1, m.c2, m.c3)]


requests = json.load(open(sys.argv[1]))
out = {}
for path, asked in requests.items():
    scene = ufbx.load_file(path); keep.append(scene)
    stacks = list(scene.anim_stacks); keep.append(stacks)
    found = {"fps": scene.settings.frames_per_second,
             "stacks": [[s.name, s.time_begin, s.time_end] for s in stacks], "at": {}}
    for index, times in asked.items():
        stack = stacks[int(index)]; keep.append(stack)
        a = stack.anim; keep.append(a)
        frames = []
        for t in times:
            ev = ufbx.evaluate_scene(scene, a, t); keep.append(ev)
            nodes = list(ev.nodes); keep.append(nodes)
            channels = []
            for mesh in list(ev.meshes):
                keep.append(mesh)
                for d in list(mesh.blend_deformers):
                    keep.append(d)
                    for c in list(d.channels):
                        keep.append(c)
                        channels.append([c.name, c.weight])
            frames.append({"nodes": [[n.name, matrix(n.node_to_parent), matrix(n.node_to_world)]
                                     for n in nodes if not n.is_root],
                           "blend": channels})
        found["at"][index] = frames
    curves = []                 # every curve of the file's stacks: keys, values between them
    for index, stack in enumerate(stacks):
        for layer in list(stack.layers):
            keep.append(layer)
            for prop in list(layer.anim_props):
                keep.append(prop)
                value = prop.anim_value; keep.append(value)
                for axis, curve in enumerate(value.curves):
                    if curve is None:
                        continue
                    keep.append(curve)
                    keys = [k.time for k in list(curve.keyframes)]
                    mids = [a + (b - a) * f for a, b in zip(keys, keys[1:])
                            for f in (0.1, 0.37, 0.5, 0.81)]
                    times = keys + mids + [keys[0] - 1, keys[-1] + 1]
                    curves.append([index, prop.element.name, prop.prop_name, axis, times,
                                   [ufbx.evaluate_curve(curve, t, 0.0) for t in times]])
    found["curves"] = curves
    out[path] = found
print(json.dumps(out), flush=True)
os._exit(0)
"""


def _stack_index(path, name) -> int:
    """The stack's place among the file's stacks (ours keep only those with channels)."""
    doc = modelgram.read(path)
    from modelgram.schemas.fbx import scene as fbx_scene
    records = doc.data.get("records") or []
    objects, order = fbx_scene._objects(records)
    names = [objects[k][2] for k in order if objects[k][0] == "AnimationStack"]
    if not names:
        names = [str((t.get("values") or [[None, ""]])[0][1], "latin-1")
                 if isinstance((t.get("values") or [[None, ""]])[0][1], bytes)
                 else (t.get("values") or [[None, ""]])[0][1]
                 for r in records if r.get("name") == "Takes" for t in r.get("children") or []
                 if t.get("name") == "Take"]
    return names.index(name)


@pytest.fixture(scope="module")
def animated(tmp_path_factory):
    """Our scene of every corpus file with animation, and ufbx's evaluation of it at every
    sample time of ours (plus LocalStart)."""
    scenes, requests = {}, {}
    for path in ALL:
        if path.name in REFUSED | UFBX_REFUSES:
            continue
        scene = modelgram.load(path)
        if not scene.animations:
            continue
        scenes[str(path)] = scene
        asked = {}
        for a, start in zip(scene.animations, scene.metadata["fbx_animation_starts"]):
            times = np.unique(np.concatenate([c.times for c in a.channels])) + start
            asked[_stack_index(path, a.name)] = times.tolist()
        requests[str(path)] = asked
    if not scenes:
        pytest.skip("no animated corpus file")
    ask = tmp_path_factory.mktemp("ufbx") / "requests.json"
    ask.write_text(json.dumps(requests))
    return scenes, requests, ufbx_child(UFBX_SCRIPT, [ask])


def test_every_animated_corpus_file_is_checked(animated):
    scenes, _, _ = animated
    names = sorted(rel(p).split("/")[-1] for p in map(__import__("pathlib").Path, scenes))
    assert names == sorted([
        "animation_with_skeleton.fbx", "huesitos.fbx", "blender_279_default_6100_ascii.fbx",
        "blender_293_barbarian_7400_binary.fbx", "max2009_cube_anim_5800_ascii.fbx",
        "max2009_cube_anim_6100_binary.fbx", "maya_blend_shape_cube_7700_binary.fbx",
        "maya_game_sausage_7500_binary_wiggle.fbx"])


def test_stacks_agree_with_ufbx(animated):
    """Names, starts, durations (LocalStop - LocalStart) and the frame rate."""
    scenes, requests, theirs = animated
    for path, scene in scenes.items():
        found = theirs[path]
        for a, start, index in zip(scene.animations, scene.metadata["fbx_animation_starts"],
                                   requests[path]):
            name, begin, end = found["stacks"][int(index)]
            assert (a.name, a.frame_rate) == (name, found["fps"]), path
            assert abs(start - begin) < 1e-9 and abs(a.duration - (end - begin)) < 1e-9, path


def _ours(scene, channel) -> np.ndarray:
    return compose_transforms(channel.translations, channel.rotations, channel.scales)


def test_channels_agree_with_ufbx_at_every_sample_time(animated):
    """Every node channel, composed (T R S), is ufbx's node_to_parent of the evaluated scene
    at each of its times; every bone channel is ufbx's world matrix of the bone relative to
    its parent bone's (the models between composed); blend weights are ufbx's evaluated
    channel weights. Within 1e-5 of the matrix's size (float64 both, rounding only)."""
    scenes, requests, theirs = animated
    checked = {"node": 0, "bone": 0, "morph": 0}
    for path, scene in scenes.items():
        for a, start, index in zip(scene.animations, scene.metadata["fbx_animation_starts"],
                                   requests[path]):
            asked = np.array(requests[path][index])
            frames = theirs[path]["at"][str(index)]
            for channel in a.channels:
                rows = np.searchsorted(asked, channel.times + start - 1e-12)
                assert np.allclose(asked[rows], channel.times + start, atol=1e-9)
                if isinstance(channel, MorphChannel):
                    names = [t.name for t in scene.meshes[channel.mesh].morph_targets]
                    for row, weights in zip(rows, channel.weights):
                        blend = dict(map(tuple, frames[row]["blend"]))
                        expect = [blend[n] for n in names]
                        assert np.allclose(weights, expect, atol=1e-6), path
                    checked["morph"] += 1
                    continue
                mine = _ours(scene, channel)
                if channel.target == "node":
                    name = scene.nodes[channel.index].name
                    parent_name = None
                else:
                    bones = scene.skeletons[channel.skeleton].bones
                    name = bones[channel.index].name
                    parent = bones[channel.index].parent
                    parent_name = bones[parent].name if parent >= 0 else None
                for row, m in zip(rows, mine):
                    nodes = {n: (np.array(p).T, np.array(w).T)
                             for n, p, w in frames[row]["nodes"]}
                    if channel.target == "node":
                        expect = nodes[name][0]
                    else:
                        world = np.vstack([nodes[name][1], [0, 0, 0, 1]])
                        if parent_name is not None:
                            world = np.linalg.inv(np.vstack([nodes[parent_name][1],
                                                             [0, 0, 0, 1]])) @ world
                        expect = world[:3]
                    assert np.allclose(m[:3], expect, atol=1e-5 * max(1, np.abs(expect).max()),
                                       rtol=0), (path, name, channel.times[0])
                checked[channel.target] += 1
    assert checked["node"] and checked["bone"] and checked["morph"], checked


def test_curves_agree_with_ufbx_between_keys(animated):
    """Every curve ufbx reads in the animated files (mapped or not: light colours, focal
    lengths, custom properties), evaluated at its keys, between them (at 0.1, 0.37, 0.5 and
    0.81 of each interval) and beyond both ends, equals ours within 1e-6 of its size."""
    from modelgram.schemas.fbx import scene as fbx_scene
    scenes, _, theirs = animated
    checked = 0
    for path in scenes:
        records = modelgram.read(path).data.get("records") or []
        objects, order = fbx_scene._objects(records)
        links = fbx_scene._connections(records)
        stacks = anim.stacks_7x(objects, order, links, []) if any(
            objects[k][0] == "AnimationStack" for k in order) else \
            anim.stacks_6x(records, objects, [])
        names = {}
        for k, (tag, _, name, _) in objects.items():
            names.setdefault(name, []).append(k)
        for index, element, prop, axis, times, values in theirs[path]["curves"]:
            keys = names.get(element, [])
            found = [stacks[index].properties.get((k, prop)) for k in keys]
            found = [f for f in found if f is not None]
            if len(found) != 1:          # names repeat (or ufbx's element is a node's
                continue                 # attribute, named differently): not told apart
            curve = found[0].curves[axis]
            assert curve is not None, (path, element, prop, axis)
            got = anim.evaluate(curve, np.array(times))
            size = max(1.0, np.abs(values).max())
            assert np.allclose(got, values, atol=1e-6 * size, rtol=0), (path, element, prop)
            checked += 1
    assert checked > 400, checked


# -- differential: assimp ---------------------------------------------------------------------

@pytest.mark.parametrize("path", ALL, ids=rel)
def test_animation_counts_agree_with_assimp(path):
    """assimp's `Animations` and `Animation Channels` (node channels; its morph channels are
    not counted there) where it reads the file."""
    import re
    out = assimp_info(path).stdout
    if path.name in REFUSED or "Animations:" not in out:
        return
    scene = modelgram.load(path)
    count = int(re.search(r"^Animations:\s+(\d+)", out, re.M).group(1))
    channels = int(re.search(r"^Animation Channels:\s+(\d+)", out, re.M).group(1))
    assert count == len(scene.animations)
    assert channels == sum(isinstance(c, NodeChannel) for a in scene.animations
                           for c in a.channels)


def test_a_skeletal_animation_converts_to_md5anim_with_the_same_poses(tmp_path):
    """Maya's wiggling sausage (3 joints, cubic curves, a child listed before its parent):
    the plan says the bones are put parents first, and the md5anim written from it poses each
    bone as the FBX does at any time (within 1e-6)."""
    from modelgram.runtime import api
    from modelgram.runtime.scene.posing import bone_channels, bone_matrices
    source = named("maya_game_sausage_7500_binary_wiggle.fbx")
    fbx = modelgram.load(source)
    bones = fbx.skeletons[0].bones
    out = tmp_path / "wiggle.md5anim"
    said = []
    api.convert(source, out, "md5anim", warn=said.append)
    if any(b.parent > i for i, b in enumerate(bones)):
        assert any("parents first" in line for line in said), said
    md5 = modelgram.load(out)
    names = [b.name for b in md5.skeletons[0].bones]
    assert sorted(names) == sorted(b.name for b in bones)
    assert all(b.parent < i for i, b in enumerate(md5.skeletons[0].bones))
    times = np.linspace(0, fbx.animations[0].duration, 17)
    posed = [bone_matrices(s, 0, bone_channels(s.animations[0], 0), times) for s in (fbx, md5)]
    order = [names.index(b.name) for b in bones]
    assert np.allclose(posed[0], posed[1][:, order], atol=1e-6)
