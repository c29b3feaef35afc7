"""Writing FBX from a scene (schemas/fbx/write.py): binary 7400 (the default) and 7500, ASCII;
our reader reads back what we wrote (counts, corner positions within 1e-5); ufbx (PyPI, in a
child process), assimp 6 (PyPI cmeel-assimp's CLI) and Debian's assimp 5.2.5 load every file
we write with the same mesh, face, vertex, material, bone and animation counts and corner
positions within 1e-5; corpus files of the other formats (and FBX) convert to .fbx;
hypothesis scenes round-trip."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

import modelgram
from modelgram.runtime import api, registry
from modelgram.runtime.convert import holds_of
from modelgram.runtime.scene import conditioners
from modelgram.runtime.scene.posing import attach
from modelgram.runtime.scene import (
    Animation, Bone, Camera, Light, Material, Mesh, MorphChannel, MorphTarget, Node,
    NodeChannel, Scene, Skeleton, Skin, Texture,
)
from modelgram.schemas.fbx.write import TICKS, decompose, euler_xyz
from modelgram.schemas.fbx.scene import _rotation

from conftest import CORPUS
from peers import assimp_commands, ufbx_child

TOL = 1e-5

# corpus scenes of every family converted to FBX (present ones only)
SOURCES = [CORPUS / p for p in (
    "obj/ufbx/blender_279_ball_0_obj.obj",
    "obj/ufbx/blender_282_suzanne.obj",
    "obj/ufbx/blender_340_line_point_0_obj.obj",
    "md2/assimp/faerie.md2",
    "md5/assimp/SimpleCube.md5mesh",
    "md5/katsbits_bob/Bob.md5mesh",
    "ogre/ogre-media/models/robot.mesh.xml",
    "ogre/ogre-media/models/facial.mesh.xml",
    "collada/assimp/cube_tristrips.dae",
    "collada/khronos-cts-1.4.1/skin_1_influence.dae",
    "fbx/ufbx/blender_279_default_7400_binary.fbx",
    "fbx/ufbx/maya_cube_7400_binary.fbx",
    "fbx/ufbx/blender_293_barbarian_7400_binary.fbx",
)]
ANIMS = {"Bob.md5mesh": "Bob.md5anim"}          # skeletal animations played on a mesh's bones
SOURCES = [p for p in SOURCES if p.exists()]


# -- the peers ------------------------------------------------------------------------------------

UFBX_SCRIPT = r"""
import json, os, sys
import ufbx
out, keep = {}, []
def kept(items):
    items = list(items); keep.append(items); return items
for path in sys.argv[1:]:
    try:
        scene = ufbx.load_file(path)
    except Exception as e:
        out[path] = str(e); continue
    keep.append(scene)
    meshes = []
    for mesh in kept(scene.meshes):
        p = mesh.vertex_position; keep.append(p)
        values = kept(p.values); indices = kept(p.indices)
        bones = set()
        for d in kept(mesh.skin_deformers):
            for c in kept(d.clusters):
                b = c.bone_node; keep.append(b)
                bones.add(b.name if b else "")
        channels = [c.name for d in kept(mesh.blend_deformers) for c in kept(d.channels)]
        meshes.append({"name": mesh.name, "faces": mesh.num_faces, "indices": mesh.num_indices,
                       "corners": [[values[i].x, values[i].y, values[i].z] for i in indices],
                       "bones": sorted(bones), "channels": channels})
    out[path] = {"meshes": meshes, "materials": [m.name for m in kept(scene.materials)],
                 "stacks": [s.name for s in kept(scene.anim_stacks)],
                 "curves": len(kept(scene.anim_curves)),
                 "cameras": len(kept(scene.cameras)), "lights": len(kept(scene.lights)),
                 "nodes": len([n for n in kept(scene.nodes) if not n.is_root]),
                 "local": {n.name: [[c.x, c.y, c.z] for c in (m.c0, m.c1, m.c2, m.c3)]
                           for n in kept(scene.nodes) if not n.is_root
                           for m in [n.node_to_parent] if not keep.append(m)}}
print(json.dumps(out), flush=True)
os._exit(0)
"""


def ufbx_read(paths) -> dict:
    return ufbx_child(UFBX_SCRIPT, paths)


ASSIMPS = assimp_commands() or [pytest.param("", "", marks=pytest.mark.skip(
    reason="no assimp command line tool (cmeel-assimp, assimp-utils)"))]
_MESH = re.compile(r'<Mesh types="[^"]*" material_index="(\d+)">(.*?)</Mesh>', re.S)
_POSITIONS = re.compile(r'<Positions num="(\d+)"[^>]*>(.*?)</Positions>', re.S)
_FACES = re.compile(r'<FaceList num="(\d+)"')
_BONES = re.compile(r'<Bone name="')
_COUNT = {k: re.compile(rf'<{k} num="(\d+)"') for k in ("MaterialList", "AnimationList")}


def assimp_dump(command: str, path: Path, tmp: Path) -> dict | None:
    """What `assimp dump` (assxml) says of a file: per mesh its corner positions, faces and
    bones; the materials and animations; None where it does not load."""
    out = tmp / (path.stem + ".assxml")
    run = subprocess.run([command, "dump", str(path), str(out)], capture_output=True,
                         text=True, errors="replace", timeout=120)
    if run.returncode or not out.exists():
        return None
    text = out.read_text(errors="replace")
    meshes = []
    for material, body in _MESH.findall(text):
        found = _POSITIONS.search(body)
        positions = np.array(found.group(2).split(), np.float64).reshape(-1, 3) if found \
            else np.zeros((0, 3))
        meshes.append({"positions": positions, "faces": int(_FACES.search(body).group(1)),
                       "bones": len(_BONES.findall(body)), "material": int(material)})
    counts = {k: int(m.group(1)) if (m := rx.search(text)) else 0 for k, rx in _COUNT.items()}
    return {"meshes": meshes, "materials": counts["MaterialList"],
            "animations": counts["AnimationList"]}


# -- what a scene should show ---------------------------------------------------------------------

def corners(mesh: Mesh) -> np.ndarray:
    return np.asarray(mesh.positions, np.float64)[mesh.corners()[1]]


def close(a, b) -> bool:
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= TOL * np.maximum(1, np.abs(a))))


def check_round_trip(scene: Scene, path: Path) -> Scene:
    back = modelgram.load(path)
    assert len(back.meshes) == len(scene.meshes)
    assert len(back.materials) == len(scene.materials)
    for a, b in zip(scene.meshes, back.meshes):
        assert a.name == b.name
        assert np.array_equal(a.corners()[0], b.corners()[0])           # polygons as polygons
        assert close(corners(a), corners(b)), a.name
        if a.normals is not None:
            assert close(np.asarray(a.normals)[a.corners()[1]],
                         np.asarray(b.normals)[b.corners()[1]])
        assert len(a.texcoords) == len(b.texcoords) and len(a.colors) == len(b.colors)
        assert (a.material is None) == (b.material is None)
        if a.material is not None:
            assert scene.materials[a.material].name == back.materials[b.material].name
        assert len(a.morph_targets) == len(b.morph_targets)
        assert (a.skin is None) == (b.skin is None)
    assert sum(len(s.bones) for s in back.skeletons) == sum(
        len(s.bones) for s in scene.skeletons if any(
            m.skin is not None and m.skin.skeleton == k for m in scene.meshes
            for k in [scene.skeletons.index(s)]))
    assert len(back.cameras) == len(scene.cameras) and len(back.lights) == len(scene.lights)
    assert len(back.nodes) >= len(scene.nodes)
    return back


def check_ufbx(scene: Scene, theirs) -> None:
    assert isinstance(theirs, dict), theirs
    assert len(theirs["meshes"]) == len(scene.meshes)
    for ours, mesh in zip(scene.meshes, theirs["meshes"]):
        assert mesh["faces"] == ours.num_faces
        assert close(corners(ours), np.array(mesh["corners"]).reshape(-1, 3)), ours.name
        assert len(mesh["bones"]) == skin_bones(scene, ours)
        assert len(mesh["channels"]) == len(ours.morph_targets)
    assert theirs["materials"] == [m.name for m in scene.materials]
    assert len(theirs["stacks"]) == len(scene.animations)
    assert theirs["cameras"] == len(scene.cameras) and theirs["lights"] == len(scene.lights)


def skin_bones(scene: Scene, mesh: Mesh) -> int:
    """The bones of a mesh's skeleton: a cluster each is written, weights or none."""
    return len(scene.skeletons[mesh.skin.skeleton].bones) if mesh.skin is not None else 0


def check_assimp(scene: Scene, theirs) -> None:
    """assimp lists meshes in the order it walks the nodes: each of ours is one of its, by
    faces, corner positions and bones (a bone a cluster: every bone of the skeleton)."""
    assert theirs is not None, "assimp does not load it"
    assert len(theirs["meshes"]) == len(scene.meshes)
    left = list(theirs["meshes"])
    for ours in scene.meshes:
        found = next((k for k, m in enumerate(left) if m["faces"] == ours.num_faces and
                      close(corners(ours), m["positions"])
                      and m["bones"] == skin_bones(scene, ours)), None)
        assert found is not None, f"mesh {ours.name!r} is none of assimp's"
        del left[found]
    used = {m.material for m in scene.meshes if scene.material_of(m) is not None}
    default = any(scene.material_of(m) is None for m in scene.meshes)
    assert theirs["materials"] == len(used) + default
    animated = [a for a in scene.animations if any(
        not isinstance(c, MorphChannel) for c in a.channels)]
    assert theirs["animations"] == len(scene.animations) >= len(animated)


# -- a scene of every feature ---------------------------------------------------------------------

def full_scene() -> Scene:
    rng = np.random.default_rng(3)
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 1.5, 0]], np.float32)
    normals = np.tile(np.float32([0, 0, 1]), (5, 1))
    lid = Mesh("lid", quad, np.array([0, 1, 2, 3, 3, 2, 4], np.int32), primitive="polygons",
               face_sizes=np.array([4, 3], np.int32), normals=normals,
               texcoords=[quad[:, :2].copy(), rng.random((5, 2)).astype(np.float32)],
               colors=[rng.random((5, 4)).astype(np.float32)], material=0,
               morph_targets=[MorphTarget("up", np.tile([0, 0, 1], (5, 1)), relative=True),
                              MorphTarget("far", quad * 2)])
    arm_positions = rng.normal(size=(6, 3)).astype(np.float32)
    skin = Skin(np.array([[0, 1]] * 3 + [[1, 0]] * 3, np.int32),
                np.array([[0.75, 0.25]] * 3 + [[1.0, 0.0]] * 3, np.float32))
    arm = Mesh("arm", arm_positions, np.array([[0, 1, 2], [3, 4, 5], [0, 2, 4]], np.int32),
               material=1, skin=skin)
    line = Mesh("wire", quad[:4], np.array([[0, 1], [1, 2]], np.int32), primitive="lines")
    dots = Mesh("dots", quad, np.array([[0], [4]], np.int32), primitive="points")
    up = np.eye(4)
    up[:3, 3] = (0, 1, 0)
    skeleton = Skeleton("rig", [Bone("hip", -1, np.eye(4)), Bone("knee", 0, up)])
    move = np.eye(4)
    move[:3, 3] = (1.0, 2.0, 3.0)
    turn = np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]], np.float64)
    nodes = [Node("root", meshes=[3]), Node("body", 0, move, [0, 2]), Node("hand", 1, turn, [1]),
             Node("eye", 0, move, camera=0), Node("lamp", 0, light=0)]
    times = np.array([0.0, 0.5, 1.0])
    angle = np.radians([0, 90, 170]) / 2
    quats = np.stack([np.zeros(3), np.zeros(3), np.sin(angle), np.cos(angle)], -1)
    animations = [Animation("walk", 1.0, [
        NodeChannel("bone", 1, times, translations=np.array([[0, 1, 0]] * 3), rotations=quats),
        NodeChannel("node", 2, times, scales=np.array([[1, 1, 1], [2, 2, 2], [1, 1, 1]])),
        MorphChannel(0, times, weights=np.array([[0, 0], [1, 0.5], [0, 1]]))], frame_rate=24.0)]
    materials = [Material("paint", diffuse=(1, 0, 0, 1), textures=[Texture("paint.png")]),
                 Material("shiny", diffuse=(0.2, 0.4, 0.6, 0.5), specular=(1, 1, 1, 1),
                          shininess=32.0, opacity=0.5)]
    return Scene(meshes=[lid, arm, line, dots], materials=materials, nodes=nodes,
                 skeletons=[skeleton], animations=animations,
                 cameras=[Camera("eye", fov_y=0.8, near=0.1, far=100.0)],
                 lights=[Light("lamp", "spot", (1, 0.5, 0.25), 2.0, outer_cone=0.5)],
                 metadata={"up_axis": "z", "unit_meter": 0.01})


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("fbx")
    scene = full_scene()
    files = {}
    for fmt, version in (("fbx", 7400), ("fbx", 7500), ("fbx-ascii", 7400), ("fbx-ascii", 7500)):
        path = out / f"full_{version}_{fmt}.fbx"
        modelgram.save(scene, path, fmt, version=version)
        files[(fmt, version)] = path
    return scene, files


def test_fbx_writes_scenes():
    for fmt in ("fbx", "fbx-ascii"):
        spec = registry.get(fmt)
        assert spec.writes_scenes and "node layer" not in spec.title
        holds = holds_of(spec)
        assert holds.skinned and holds.poses and holds.node_transforms


def test_the_header_says_the_version(written):
    _, files = written
    for (fmt, version), path in files.items():
        data = path.read_bytes()
        if fmt == "fbx":
            assert data[:21] == b"Kaydara FBX Binary  \x00"
            assert int.from_bytes(data[23:27], "little") == version
        else:
            assert data.startswith(f"; FBX {version // 1000}.{version // 100 % 10}.0".encode())
        assert modelgram.validate(path).ok


def test_written_files_read_back(written):
    scene, files = written
    for path in files.values():
        back = check_round_trip(scene, path)
        # the skinned mesh's bones are its nodes' bind matrices (its node is not moved)
        knee = next(b for s in back.skeletons for b in s.bones if b.name == "knee")
        hand = np.asarray(full_scene().nodes[1].transform) @ \
            np.asarray(full_scene().nodes[2].transform)
        assert np.allclose(knee.bind_matrix, hand @ scene.skeletons[0].bones[1].bind_matrix)
        # the relative target as it was, the absolute one as offsets
        lid = back.meshes[0]
        assert [t.name for t in lid.morph_targets] == ["up", "far"]
        assert all(t.relative for t in lid.morph_targets)
        rows = lid.corners()[1]
        assert close(np.asarray(lid.morph_targets[1].positions)[rows],
                     corners(scene.meshes[0]))       # far = quad * 2 - quad
        assert back.lights[0].kind == "spot" and np.isclose(back.lights[0].intensity, 2.0)
        assert back.cameras[0].near == pytest.approx(0.1)
        assert back.materials[1].opacity == pytest.approx(0.5)
        assert back.materials[0].textures[0].path == "paint.png"
        assert back.metadata["fbx_UpAxis"] == 2 and back.metadata["fbx_UnitScaleFactor"] == 1.0
        # the node transforms as they were (hand scales z by 2)
        names = {n.name: n for n in back.nodes}
        for n in scene.nodes:
            assert np.allclose(names[n.name].transform, n.transform, atol=1e-9), n.name


def test_written_files_load_in_ufbx(written):
    scene, files = written
    read = ufbx_read(files.values())
    for path in files.values():
        check_ufbx(scene, read[str(path)])
        for n in scene.nodes:                    # ufbx composes our Lcl back to the matrix
            local = np.array(read[str(path)]["local"][n.name]).T
            assert np.allclose(local, np.asarray(n.transform)[:3], atol=1e-9), n.name
        assert read[str(path)]["curves"] == 3 + 3 + 3 + 2         # T, R, S and two weights


@pytest.mark.parametrize("label,command", ASSIMPS)
def test_written_files_load_in_assimp(written, label, command, tmp_path):
    scene, files = written
    for path in files.values():
        check_assimp(scene, assimp_dump(command, path, tmp_path))


def test_rotations_become_euler_degrees_and_back():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    from modelgram.runtime.scene.transforms import matrices_from_quaternions
    m = matrices_from_quaternions(q)
    angles = euler_xyz(m)
    back = np.array([_rotation(a)[:3, :3] for a in angles])
    assert np.allclose(back, m, atol=1e-9)
    locked = np.array([_rotation([30, 90, 0])[:3, :3], _rotation([10, -90, 40])[:3, :3]])
    assert np.allclose([_rotation(a)[:3, :3] for a in euler_xyz(locked)], locked, atol=1e-9)


def test_shear_is_said_in_the_plan(tmp_path):
    scene = full_scene()
    scene.nodes[2].transform = np.array([[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                                         [0, 0, 0, 1]], np.float64)
    assert decompose(scene.nodes[2].transform)[3] > 0.1
    scene.meshes.pop()                          # the points: COLLADA holds none
    scene.nodes[0].meshes = []
    src = tmp_path / "in.dae"                   # COLLADA keeps the matrix as it is
    modelgram.save(scene, src)
    items = api.convert(src, tmp_path / "out.fbx").items
    assert any(i.feature == "node_transforms" and i.action == "drop" and "shear" in i.message
               for i in items)


def test_animation_keys_are_ticks_and_degrees(written):
    _, files = written
    doc = modelgram.read(files[("fbx", 7400)])
    objects = next(r for r in doc["records"] if r["name"] == "Objects")["children"]
    curves = [o for o in objects if o["name"] == "AnimationCurve"]
    times = next(c for c in curves[0]["children"] if c["name"] == "KeyTime")["values"][0][1]
    assert times.tolist() == [0, TICKS // 2, TICKS]
    # the knee's rotation about z: 0, 90, 170 degrees (R's Z curve)
    z = [next(c for c in k["children"] if c["name"] == "KeyValueFloat")["values"][0][1]
         for k in curves[3:6]]
    assert np.allclose(z[2], [0, 90, 170], atol=1e-4)


UFBX_ANIMATION = r"""
import json, os, sys
import ufbx
out, keep = {}, []
for path in sys.argv[1:]:
    scene = ufbx.load_file(path); keep.append(scene)
    stacks = list(scene.anim_stacks); keep.append(stacks)
    found = {}
    for stack in stacks:
        anim = stack.anim; keep.append(anim)
        for name in ("knee", "hand"):
            node = scene.find_node(name); keep.append(node)
            rows = []
            for t in (0.0, 0.25, 0.5, 1.0):
                tr = ufbx.evaluate_transform(anim, node, t); keep.append(tr)
                rows.append([[tr.translation.x, tr.translation.y, tr.translation.z],
                             [tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w],
                             [tr.scale.x, tr.scale.y, tr.scale.z]])
            found[name] = rows
        ch = [c for c in scene.blend_channels]; keep.append(ch)
        found["weights"] = []
        for c in ch:
            keep.append(c)
            found["weights"].append([c.name] + [ufbx.evaluate_blend_weight(anim, c, t)
                                                for t in (0.0, 0.5, 1.0)])
    out[path] = found
print(json.dumps(out), flush=True)
os._exit(0)
"""


def test_animation_plays_in_ufbx(written):
    """ufbx evaluates what we wrote to the scene's keys: the knee's translation and rotation
    (0, 90, 170 degrees about z; 45 halfway between the first two), the hand's scales, the
    blend shape weights."""
    scene, files = written
    read = ufbx_child(UFBX_ANIMATION, [files[("fbx", 7400)], files[("fbx-ascii", 7500)]])
    for found in read.values():
        knee = found["knee"]
        q = np.array([row[1] for row in knee])
        angles = np.degrees(2 * np.arctan2(q[:, 2], q[:, 3]))
        assert np.allclose(angles, [0, 45, 90, 170], atol=1e-4)
        assert np.allclose([row[0] for row in knee], [[0, 1, 0]] * 4)
        assert np.allclose([row[2][0] for row in found["hand"]], [1, 1.5, 2, 1])
        assert found["weights"] == [["up", 0.0, 1.0, 0.0], ["far", 0.0, 0.5, 1.0]]


# -- corpus scenes -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def converted(tmp_path_factory):
    out = tmp_path_factory.mktemp("converted")
    done = []
    for src in SOURCES:
        target = out / f"{src.parent.name}_{src.stem.replace('.', '_')}.fbx"
        anims = [src.parent / ANIMS[src.name]] if src.name in ANIMS else []
        plan = api.convert(src, target, anims=anims)
        assert not plan.errors
        scene = modelgram.load(src)
        for anim in anims:
            scene = attach(scene, modelgram.load(anim), anim.name)
        done.append((src, target, scene, plan))
    return done


@pytest.mark.skipif(not SOURCES, reason="no corpus files")
def test_corpus_scenes_convert_and_read_back(converted):
    for src, target, scene, plan in converted:
        written = conditioners.condition(
            scene, registry.get("fbx").scene_writer().NEEDS["fbx"])
        check_round_trip(written, target)


@pytest.mark.skipif(not SOURCES, reason="no corpus files")
def test_corpus_conversions_load_in_ufbx(converted):
    """The binary conversions, and each again as ASCII 7500 (`--to fbx-ascii`)."""
    texts = []
    for src, target, _, _ in converted:
        text = target.with_name(target.stem + "_ascii.fbx")
        anims = [src.parent / ANIMS[src.name]] if src.name in ANIMS else []
        api.convert(src, text, "fbx-ascii", anims=anims, version=7500)
        texts.append(text)
    read = ufbx_read([t for _, t, _, _ in converted] + texts)
    for (src, target, scene, _), text in zip(converted, texts):
        written = conditioners.condition(
            scene, registry.get("fbx").scene_writer().NEEDS["fbx"])
        check_ufbx(written, read[str(target)])
        check_ufbx(written, read[str(text)])
        check_round_trip(written, text)


@pytest.mark.skipif(not SOURCES, reason="no corpus files")
@pytest.mark.parametrize("label,command", ASSIMPS)
def test_corpus_conversions_load_in_assimp(converted, label, command, tmp_path):
    for src, target, scene, _ in converted:
        written = conditioners.condition(
            scene, registry.get("fbx").scene_writer().NEEDS["fbx"])
        check_assimp(written, assimp_dump(command, target, tmp_path))


def test_cli_writes_binary_ascii_and_7500(tmp_path):
    src = tmp_path / "in.fbx"
    modelgram.save(full_scene(), src)
    for args, head in (([], b"Kaydara"), (["--to", "fbx-ascii"], b"; FBX 7.4.0"),
                       (["--format-version", "7500"], b"Kaydara"),
                       (["--to", "fbx-ascii", "--format-version", "7500"], b"; FBX 7.5.0")):
        out = tmp_path / f"out{len(args)}{head[:1].decode()}.fbx"
        run = subprocess.run([sys.executable, "-m", "modelgram.runtime.cli", "convert", str(src),
                              str(out), "-q", *args], capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        assert out.read_bytes().startswith(head)
        if "7500" in args and head == b"Kaydara":
            assert int.from_bytes(out.read_bytes()[23:27], "little") == 7500
    run = subprocess.run([sys.executable, "-m", "modelgram.runtime.cli", "convert", str(src),
                          str(tmp_path / "x.fbx"), "--format-version", "6100"],
                         capture_output=True, text=True)
    assert run.returncode != 0 and "6100" in run.stderr


# -- hypothesis scenes --------------------------------------------------------------------------

from modelgram.fuzz.scene_strategies import scenes  # noqa: E402


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_generated_scenes_round_trip(tmp_path_factory, scene):
    out = tmp_path_factory.mktemp("gen") / "scene.fbx"
    for fmt in ("fbx", "fbx-ascii"):
        modelgram.save(scene, out, fmt)
        written = conditioners.condition(
            scene, registry.get(fmt).scene_writer().NEEDS[fmt])
        check_round_trip(written, out)


def test_generated_scenes_load_in_ufbx(tmp_path):
    from hypothesis.strategies import lists
    drawn = []

    @settings(max_examples=25, deadline=None, database=None)
    @given(lists(scenes(), min_size=1, max_size=1))
    def collect(found):
        drawn.append(found[0])
    collect()
    paths = []
    for k, scene in enumerate(drawn):
        path = tmp_path / f"gen{k}.fbx"
        modelgram.save(scene, path)
        paths.append(path)
    read = ufbx_read(paths)
    for scene, path in zip(drawn, paths):
        check_ufbx(scene, read[str(path)])


# -- Blender (optional) -----------------------------------------------------------------------

BPY_PYTHON = Path(__file__).resolve().parents[1] / ".venv-bpy" / "bin" / "python"
BLENDER_SCRIPT = r"""
import json, sys
import bpy
out = {}
for path in sys.argv[1:]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    # bpy 5.0.1's importer sets a light's cycles.cast_shadow, which 5.0's Cycles no longer
    # has (every FBX with a light fails): the property is added first
    probe = bpy.data.lights.new("probe", "POINT")
    if "cast_shadow" not in probe.cycles.bl_rna.properties:
        type(probe.cycles).cast_shadow = bpy.props.BoolProperty()
    bpy.data.lights.remove(probe)
    bpy.ops.import_scene.fbx(filepath=path)
    meshes = {}
    for o in bpy.data.objects:
        if o.type == "MESH" and o.data.name not in meshes:
            m = o.data
            meshes[m.name] = {"faces": len(m.polygons), "vertices": len(m.vertices),
                              "positions": [list(v.co) for v in m.vertices],
                              "shape_keys": len(m.shape_keys.key_blocks) - 1 if m.shape_keys else 0,
                              "groups": len(o.vertex_groups)}
    out[path] = {"meshes": meshes, "materials": sorted(m.name for m in bpy.data.materials),
                 "bones": sum(len(a.bones) for a in bpy.data.armatures),
                 "actions": len(bpy.data.actions),
                 "cameras": len(bpy.data.cameras), "lights": len(bpy.data.lights)}
print("JSON" + json.dumps(out), flush=True)
"""


def blender_read(paths) -> dict:
    """What Blender's FBX importer (bpy in .venv-bpy, a child process) makes of binary files."""
    if not BPY_PYTHON.exists():
        pytest.skip("Blender as a Python module is not set up (make bpy-venv: .venv-bpy)")
    run = subprocess.run([str(BPY_PYTHON), "-c", BLENDER_SCRIPT, *map(str, paths)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    line = next(x for x in run.stdout.splitlines() if x.startswith("JSON"))
    return json.loads(line[4:])


@pytest.mark.blender
def test_written_files_load_in_blender(written, converted):
    """Blender imports our binary FBX (it refuses ASCII) with our meshes (a geometry each, its
    control points our vertices: positions within 1e-5), faces, shape keys, materials, bones
    and actions (robot's 5 skeletal animations, faerie's 16 frame animations, ...)."""
    scene, files = written
    cases = [(scene, files[("fbx", 7400)]), (scene, files[("fbx", 7500)])] + [
        (conditioners.condition(s, registry.get("fbx").scene_writer().NEEDS["fbx"]), t)
        for _, t, s, _ in converted]
    read = blender_read([path for _, path in cases])
    for ours, path in cases:
        theirs = read[str(path)]
        assert len(theirs["meshes"]) == len(ours.meshes), path.name
        left = list(theirs["meshes"].values())
        for mesh in ours.meshes:
            found = next((k for k, m in enumerate(left) if m["vertices"] == len(mesh.positions)
                          and close(mesh.positions, np.array(m["positions"]).reshape(-1, 3))),
                         None)
            assert found is not None, f"{path.name}: mesh {mesh.name!r} is none of Blender's"
            if mesh.primitive not in ("lines", "points"):      # loose edges and vertices
                assert left[found]["faces"] == mesh.num_faces
            assert left[found]["shape_keys"] == len(mesh.morph_targets)
            del left[found]
        # Blender names a second material of one name "name.001"
        assert len(theirs["materials"]) == len(ours.materials)
        assert {m.name for m in ours.materials} <= set(theirs["materials"])
        assert theirs["bones"] == sum(len(s.bones) for s in ours.skeletons)
        assert theirs["cameras"] == len(ours.cameras) and theirs["lights"] == len(ours.lights)
        # an action per animated object and stack: at least one an animation
        assert theirs["actions"] >= len(ours.animations)


def test_arrays_raw_on_request(tmp_path):
    """compress=False writes every array raw (encoding 0): larger, several times faster to
    write; the same scene reads back."""
    scene = full_scene()
    packed, raw = tmp_path / "packed.fbx", tmp_path / "raw.fbx"
    modelgram.save(scene, packed)
    modelgram.save(scene, raw, compress=False)
    assert raw.stat().st_size > packed.stat().st_size
    from modelgram.runtime.nested import walk
    encodings = {v[2] for _, r in walk(modelgram.read(raw)["records"]) for v in r["values"]
                 if len(v) > 2}
    assert encodings == {0}
    check_round_trip(scene, raw)


def test_plan_lines_name_what_is_written_otherwise():
    scene = full_scene()
    scene.lights.append(Light("sky", "ambient", (0.5, 0.5, 0.5), 0.5))
    scene.cameras.append(Camera("loose"))          # no node holds it
    scene.meshes[0].texcoords[1] = np.hstack([scene.meshes[0].texcoords[1],
                                              np.zeros((5, 1), np.float32)])
    from modelgram.schemas.fbx.write import plan_lines
    lines = {(f, a): line for f, line, a in plan_lines(scene, "fbx")}
    assert "1 mesh on child models" in lines[("meshes", "convert")]
    assert "AmbientColor" in lines[("lights", "convert")]
    assert "third coordinate" in lines[("uv_sets", "drop")]
    assert "no mesh skins" not in " ".join(lines.values())
    doc = from_scene_doc(scene)
    settings = next(r for r in doc["records"] if r["name"] == "GlobalSettings")
    ambient = next(p for p in settings["children"][1]["children"]
                   if p["values"][0][1] == b"AmbientColor")
    assert [v[1] for v in ambient["values"][4:]] == [0.25, 0.25, 0.25]
    objects = next(r for r in doc["records"] if r["name"] == "Objects")["children"]
    assert sum(o["values"][2][1] == b"Camera" for o in objects if o["name"] == "Model") == 2
    assert sum(o["values"][2][1] == b"Light" for o in objects if o["name"] == "Model") == 1


def from_scene_doc(scene):
    from modelgram.schemas.fbx.write import from_scene
    return from_scene(scene)


from hypothesis import strategies as hs  # noqa: E402


@hs.composite
def node_trees(draw):
    count = draw(hs.integers(1, 6))
    finite = hs.floats(-100, 100, allow_nan=False)
    nodes = []
    for i in range(count):
        q = np.array(draw(hs.lists(hs.floats(-1, 1, allow_nan=False), min_size=4, max_size=4)))
        if np.linalg.norm(q) < 1e-3:
            q = np.array([0.0, 0.0, 0.0, 1.0])
        scale = np.array(draw(hs.lists(hs.floats(0.01, 10), min_size=3, max_size=3)))
        if draw(hs.booleans()):
            scale[draw(hs.integers(0, 2))] *= -1             # a mirror
        t = np.array(draw(hs.lists(finite, min_size=3, max_size=3)))
        from modelgram.runtime.scene.transforms import compose_transforms
        parent = draw(hs.integers(-1, i - 1)) if i else -1
        nodes.append(Node(f"n{i}", parent, compose_transforms(t, q, scale), meshes=[0] if i == 0
                          else []))
    return nodes


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(node_trees())
def test_generated_node_transforms_round_trip(tmp_path, nodes):
    """Translation, rotation (any quaternion: Euler XYZ, gimbal lock included) and per-axis
    scales, a mirror among them, through Lcl Translation / Rotation / Scaling and back."""
    tri = Mesh("t", np.eye(3, dtype=np.float32), np.array([[0, 1, 2]]))
    scene = Scene(meshes=[tri], nodes=nodes)
    out = tmp_path / "nodes.fbx"
    modelgram.save(scene, out)
    back = {n.name: n for n in modelgram.load(out).nodes}
    for n in nodes:
        m = np.asarray(n.transform)
        assert np.allclose(back[n.name].transform, m, atol=1e-9 * max(1.0, np.abs(m).max())), n.name
        assert back[n.name].parent == (-1 if n.parent < 0 else n.parent)


UFBX_SKINNED = r"""
import json, os, sys
import ufbx
out, keep = {}, []
for path in sys.argv[1:]:
    scene = ufbx.load_file(path, evaluate_skinning=True); keep.append(scene)
    found = []
    for m in scene.meshes:
        keep.append(m)
        sp = m.skinned_position; keep.append(sp)
        values = list(sp.values); keep.append(values)
        found.append([m.name, m.skinned_is_local, [[v.x, v.y, v.z] for v in values]])
    out[path] = found
print(json.dumps(out), flush=True)
os._exit(0)
"""


def test_skins_bind_in_ufbx(written, converted):
    """ufbx skins each skinned mesh at the pose we wrote (made bones at their bind matrices):
    its skinned positions are the mesh's vertices through its node's world transform, so
    Transform / TransformLink and the bones' placement say what the scene says (the full
    scene's arm, on a moved, turned and scaled node; md5's Bob, Ogre's robot, ...)."""
    from modelgram.runtime.scene.transforms import global_transforms, transform_points
    scene, files = written
    cases = [(scene, files[("fbx", 7400)]), (scene, files[("fbx-ascii", 7500)])] + [
        (s, t) for _, t, s, _ in converted if s.skeletons and not any(
            n.name == b.name for n in s.nodes for k in s.skeletons for b in k.bones)]
    assert len(cases) > 3
    read = ufbx_child(UFBX_SKINNED, [path for _, path in cases])
    for ours, path in cases:
        ours = conditioners.condition(ours, registry.get("fbx").scene_writer().NEEDS["fbx"])
        world = global_transforms([n.parent for n in ours.nodes],
                                  np.array([np.asarray(n.transform) for n in ours.nodes]))
        holder = {}
        for i, n in enumerate(ours.nodes):
            for j in n.meshes:
                holder.setdefault(j, i)
        for j, mesh in enumerate(ours.meshes):
            if mesh.skin is None:
                continue
            name, local, positions = read[str(path)][j]
            assert name == mesh.name and not local
            expect = transform_points(world[holder[j]], mesh.positions) if j in holder \
                else mesh.positions
            # through a chain of bones (Bob's are 30 deep): within 1e-5 of the mesh's size
            got = np.array(positions).reshape(-1, 3)
            size = max(1.0, float(np.abs(expect).max()))
            assert np.abs(got - expect).max() <= TOL * size, (path.name, name)


def test_definitions_count_the_objects(written):
    """Definitions' counts are derived from the objects written: one ObjectType a tag, the
    total with GlobalSettings."""
    _, files = written
    for path in files.values():
        records = modelgram.read(path)["records"]
        objects = next(r for r in records if r["name"] == "Objects")["children"]
        definitions = next(r for r in records if r["name"] == "Definitions")["children"]
        kinds = {t["values"][0][1].decode(): t["children"][0]["values"][0][1]
                 for t in definitions if t["name"] == "ObjectType"}
        found = {}
        for o in objects:
            found[o["name"]] = found.get(o["name"], 0) + 1
        assert kinds == {"GlobalSettings": 1, **found}
        total = next(t for t in definitions if t["name"] == "Count")["values"][0][1]
        assert total == sum(kinds.values())


def test_written_files_rebuild_byte_for_byte(written):
    """What we write is canonical: read and written back, the same bytes (binary and ASCII);
    the engine derived every offset, length and the footer."""
    _, files = written
    for (fmt, _), path in files.items():
        data = path.read_bytes()
        assert registry.get(fmt).build(modelgram.read(path)) == data, path.name


@pytest.mark.parametrize("fmt", ["fbx", "fbx-ascii"])
def test_skeletal_animation_reads_back_as_written(tmp_path, fmt):
    """Bob's md5anim written into FBX comes back through our own reader: the same animation,
    length and channels, each bone's pose at every key within float32 of the source's."""
    bob = CORPUS / "md5" / "katsbits_bob"
    anim = modelgram.load(bob / "Bob.md5anim")
    source = anim.animations[0]
    out = tmp_path / f"bob.{fmt}"
    modelgram.convert(bob / "Bob.md5mesh", out, format=fmt, anims=[bob / "Bob.md5anim"])
    scene = modelgram.load(out, format=fmt)
    back = scene.animations
    assert [(a.name, len(a.channels)) for a in back] == [(source.name, len(source.channels))]
    assert back[0].duration == pytest.approx(source.duration, abs=1e-6)
    # bones come back parents first, in the reader's order: matched by name
    names = [b.name for b in anim.skeletons[0].bones]      # what the channels index
    read_names = [b.name for b in scene.skeletons[0].bones]
    theirs = {read_names[c.index]: c for c in back[0].channels}
    for ours in source.channels:
        got = theirs[names[ours.index]]
        np.testing.assert_allclose(got.times, ours.times, atol=1e-6)
        np.testing.assert_allclose(got.translations, ours.translations, atol=1e-4)
        same_sign = np.sign(np.sum(got.rotations * ours.rotations, axis=1))[:, None]
        np.testing.assert_allclose(got.rotations * same_sign, ours.rotations, atol=1e-4)
