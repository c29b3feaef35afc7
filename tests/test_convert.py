"""Convert says what changes before it writes (runtime/convert.py): the conversion matrix.

Every source below, converted into every writable format: either the plan has an error (or
the writer a limit) and nothing is written, or the output validates clean and every feature
the read-back scene has less of than the source (meshes, polygons, normals, UV sets,
materials, skeletons, animations, ...) is one the plan converts or drops, said before the
write. Nothing is lost without a line saying so.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import modelgram
from modelgram.runtime import api, registry
from modelgram.runtime.convert import DROP, ConversionError, holds_of, inventory
from modelgram.runtime.errors import BuildError, LimitError, UnsupportedOperation

from conftest import CORPUS

SOURCES = [CORPUS / rel for rel in (
    "obj/assimp/spider.obj", "obj/assimp/concave_polygon.obj", "obj/assimp/testmixed.obj",
    "obj/assimp/cube_with_vertexcolors.obj", "md2/assimp/faerie.md2",
    "md3/unvanquished/lgun/tplgun.md3", "md3/unvanquished/rifle/rifle_hand.md3",
    "md5/katsbits_bob/Bob.md5mesh", "md5/katsbits_bob/Bob.md5anim",
    "ogre/ogre-media/models/robot.mesh.xml", "ogre/ogre-media/models/facial.mesh.xml",
    "ogre/ogre-media/models/robot.skeleton.xml",
)]
TARGETS = [s.id for s in registry.formats() if s.can_write and s.writes_scenes]
EXTENSIONS = {s.id: s.extensions[0] for s in registry.formats() if s.extensions}


def test_every_writable_format_declares_what_it_holds():
    for fmt in TARGETS:
        holds_of(registry.get(fmt))


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("source", SOURCES, ids=lambda p: p.name)
def test_nothing_is_lost_without_a_line_saying_so(source, target, tmp_path):
    if not source.exists():
        pytest.skip(f"{source} not in the corpus")
    out = tmp_path / f"out{EXTENSIONS[target]}"
    said = []
    try:
        plan = api.convert(source, out, target, profile=_profile(target), warn=said.append)
    except (ConversionError, LimitError, BuildError, UnsupportedOperation):
        assert not out.exists()                         # refused before anything is written
        return
    assert said == [plan.line(i) for i in plan.items if i.action in ("convert", "drop")]
    report = modelgram.validate(out, profile=_profile(target) or "default")
    assert report.ok, report.to_text()
    before, after = inventory(api.load(source)), inventory(api.load(out))
    lost = [f for f in before if after[f] < before[f] and not plan.changes(f)]
    assert not lost, (lost, before, after, plan.lines())


def _scenes():
    from modelgram.runtime.scene import Material, Mesh, Node, Scene
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    uv = quad[:, :2].copy()
    empty = Mesh("empty", np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32))
    triangle = Mesh("triangle", quad[:3], np.array([[0, 1, 2]], np.int32), texcoords=[uv[:3]],
                    material=0)
    quads = Mesh("quads", quad, np.array([[0, 1, 2, 3]], np.int32), primitive="polygons",
                 texcoords=[uv], material=0)
    lines = Mesh("lines", quad, np.array([[0, 1], [1, 2]], np.int32), primitive="lines")
    def scene(*meshes):
        return Scene(meshes=list(meshes), materials=[Material("red", diffuse=(1, 0, 0, 1))],
                     nodes=[Node("root", meshes=list(range(len(meshes))))])
    return {"an empty mesh": scene(empty, triangle), "a quad": scene(quads),
            "lines": scene(triangle, lines)}


SCENES = _scenes()


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", SCENES)
def test_a_scene_converts_or_is_refused_with_a_message(name, target, tmp_path):
    """Scenes of the edges (an empty mesh, a polygon, lines): each target writes them and
    the plan names what it lost, or refuses them with one of modelgram's errors."""
    from modelgram.runtime.convert import plan as planned
    from modelgram.runtime.errors import ModelgramError
    scene, spec = SCENES[name], registry.get(target)
    out = tmp_path / f"out{EXTENSIONS[target]}"
    plan = planned(scene, holds_of(spec), target)
    if plan.errors:
        return
    try:
        api.save(scene, out, target)
    except ModelgramError:
        assert not out.exists()
        return
    assert modelgram.validate(out).ok
    before, after = inventory(scene), inventory(api.load(out))
    lost = [f for f in before if after[f] < before[f] and not plan.changes(f)]
    assert not lost, (lost, before, after, plan.lines())


def _profile(target):
    """The format's own limits (the corpus's md3 surfaces pass 4096 vertices, not the
    engine's 1000)."""
    return "format" if "format" in registry.get(target).profiles else None


def test_a_plan_error_writes_nothing_and_exits_1(tmp_path):
    anim = CORPUS / "md5/katsbits_bob/Bob.md5anim"
    out = tmp_path / "b.md5mesh"
    run = _cli("convert", anim, out)
    assert run.returncode == 1 and not out.exists()
    assert "error: md5mesh holds meshes; Bob.md5anim has none" in run.stderr


def test_the_command_line_says_each_drop_and_reports_the_plan(tmp_path):
    spider = CORPUS / "obj/assimp/spider.obj"
    report = tmp_path / "plan.json"
    run = _cli("convert", spider, tmp_path / "s.md2", "--report", report, "--mesh", "0")
    assert run.returncode == 0, run.stderr
    assert "modelgram: drop: 18 of 19 meshes: md2 holds one; mesh 0 ('HLeib01') is written" \
        in run.stderr
    plan = json.loads(report.read_text())
    assert plan["ok"] and any(i["action"] == DROP and i["feature"] == "meshes"
                              for i in plan["items"])
    quiet = _cli("convert", "-q", "--mesh", "3", spider, tmp_path / "t.md2")
    assert quiet.returncode == 0 and quiet.stderr == ""
    assert len(api.load(tmp_path / "t.md2").meshes) == 1


@pytest.mark.parametrize("rel, faces, frames", [("obj/assimp/spider.obj", 1368, 1),
                                                 ("md3/unvanquished/lgun/tplgun.md3", 2663, 1)])
def test_a_one_mesh_target_gets_every_mesh_merged(rel, faces, frames, tmp_path):
    """md2 holds one mesh: by default every mesh is merged into it (spider.obj's 19, with
    their materials' textures as skins; tplgun.md3's two surfaces), said in the plan."""
    said = []
    api.convert(CORPUS / rel, tmp_path / "m.md2", warn=said.append)
    assert any(line.startswith("convert: ") and "meshes merged into one" in line for line in said)
    (mesh,) = api.load(tmp_path / "m.md2").meshes
    assert mesh.num_faces == faces and len(mesh.morph_targets) == frames
    assert modelgram.validate(tmp_path / "m.md2").ok


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "modelgram.runtime.cli", *map(str, args)],
                          capture_output=True, text=True)


def test_ogre_texture_units_do_not_become_mtl_options(tmp_path):
    robot = CORPUS / "ogre/ogre-media/models/robot.mesh.xml"
    api.convert(robot, tmp_path / "r.obj")
    lines = [line for line in (tmp_path / "r.mtl").read_text().splitlines() if "map_" in line]
    assert lines and all(line.split()[1:] == ["r2skin.jpg"] for line in lines), lines


def test_saving_by_extension_writes_that_md5_kind(tmp_path):
    """An md5anim's scene saved as .md5mesh is refused (it holds no mesh), not written as an
    md5mesh of 0 joints and 0 meshes."""
    anim = api.load(CORPUS / "md5/katsbits_bob/Bob.md5anim")
    with pytest.raises(BuildError, match="no mesh"):
        api.save(anim, tmp_path / "b.md5mesh")
    assert not (tmp_path / "b.md5mesh").exists()
    api.save(anim, tmp_path / "b.md5anim")
    assert modelgram.validate(tmp_path / "b.md5anim").ok


def _turning_arm():
    """Bone 1 one unit along x from the root bone 0; it turns 90 degrees about z over a
    second (keys at 0 and 1, 2 frames a second). Vertex 0 rides the root, 1 and 2 bone 1,
    3 both halves."""
    from modelgram.runtime.scene import (
        Animation, Bone, Mesh, NodeChannel, Scene, Skeleton, Skin,
    )
    at = np.eye(4)
    at[0, 3] = 1
    skeleton = Skeleton("arm", [Bone("root", -1, np.eye(4)), Bone("hand", 0, at)])
    positions = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [2, 0, 0]], np.float32)
    skin = Skin(np.array([[0, 0], [1, 0], [1, 0], [0, 1]], np.int32),
                np.array([[1, 0], [1, 0], [1, 0], [0.5, 0.5]], np.float32))
    mesh = Mesh("arm", positions, np.array([[0, 1, 2], [0, 2, 3]], np.int32), skin=skin)
    s = np.sqrt(0.5)
    turn = NodeChannel("bone", 1, np.array([0.0, 1.0]),
                       translations=np.array([[1, 0, 0], [1, 0, 0]], np.float64),
                       rotations=np.array([[0, 0, 0, 1], [0, 0, s, s]], np.float64))
    return Scene(meshes=[mesh], skeletons=[skeleton],
                 animations=[Animation("turn", 1.0, [turn], frame_rate=2.0)])


def test_baking_poses_the_skinned_vertices_at_each_frame():
    from modelgram.runtime.scene.posing import bake, bake_plan
    scene = _turning_arm()
    assert [(b.name, b.frames, b.rate) for b in bake_plan(scene)] == [("turn", 3, 2.0)]
    baked = bake(scene)
    (mesh,) = baked.meshes
    assert [t.name for t in mesh.morph_targets] == ["turn000", "turn001", "turn002"]
    assert baked.skeletons == [] and mesh.skin is None
    first, last = mesh.morph_targets[0].positions, mesh.morph_targets[2].positions
    assert np.allclose(first, scene.meshes[0].positions, atol=1e-6)
    # turned about the hand bone's origin (1, 0, 0): (2, 0) -> (1, 1), (2, 1) -> (0, 1);
    # the vertex on both bones half way between (2, 0) and (1, 1)
    assert np.allclose(last, [[0, 0, 0], [1, 1, 0], [0, 1, 0], [1.5, 0.5, 0]], atol=1e-6)
    (animation,) = baked.animations
    (channel,) = animation.channels
    assert channel.targets.tolist() == [0, 1, 2] and np.allclose(channel.times, [0, 0.5, 1])
    assert baked.animations[0].frame_rate == 2.0
    assert bake_plan(scene, rate=10)[0].frames == 11


def test_a_skeletal_animation_converts_to_md2_frames(tmp_path):
    """robot.mesh.xml's five skeletal animations become md2 frames, said in the plan; the
    file reads back with those animations, frame for frame."""
    robot = CORPUS / "ogre/ogre-media/models/robot.mesh.xml"
    said = []
    api.convert(robot, tmp_path / "r.md2", warn=said.append)
    assert "convert: baked 68 frames of 'Idle' at 24 fps" in said
    back = api.load(tmp_path / "r.md2")
    assert modelgram.validate(tmp_path / "r.md2").ok
    assert len(back.meshes[0].morph_targets) == 14 + 68 + 14 + 19 + 29
    assert sorted(a.name for a in back.animations) == ["Die", "Idle", "Shoot", "Slump", "Walk"]


def test_baked_md5_frames_are_doom3s_own_skinning():
    """Bob.md5mesh with Bob.md5anim attached and baked: each frame of each mesh is what
    Doom 3's TransformVerts gives for that frame's joints (the md5 documents' own path,
    schemas/md5/scene.py model_space and skin_positions). Not to the last bit: the scene's
    skin blends each bone's move of the bind position (linear blend skinning), where md5
    moves each weight's own offset; on Bob (70 units tall) they differ by 0.0021 at most, a
    seventh of md3's quantisation step (1/64) and far below md2's."""
    from modelgram.runtime.scene.posing import attach, bake
    from modelgram.schemas.md5 import scene as md5_scene
    folder = CORPUS / "md5/katsbits_bob"
    mesh_doc, anim_doc = modelgram.read(folder / "Bob.md5mesh"), modelgram.read(folder / "Bob.md5anim")
    scene = attach(api.load(folder / "Bob.md5mesh"), api.load(folder / "Bob.md5anim"))
    baked = bake(scene)
    joints = md5_scene.model_space(anim_doc)                      # (frames, joints, 4, 4)
    assert len(baked.meshes[0].morph_targets) == len(joints) == 140
    worst = 0.0
    for m, raw in zip(baked.meshes, mesh_doc["meshes"]):
        for f in (0, 1, 70, 139):
            want = md5_scene.skin_positions(raw, joints[f, :, :3, :3], joints[f, :, :3, 3])
            worst = max(worst, float(np.abs(m.morph_targets[f].positions - want).max()))
    assert worst < 1 / 256, worst


def test_an_animation_of_other_bones_is_refused():
    from modelgram.runtime.errors import ModelgramError
    from modelgram.runtime.scene.posing import attach
    folder = CORPUS / "md5/katsbits_bob"
    robot = api.load(CORPUS / "ogre/ogre-media/models/robot.mesh.xml")
    with pytest.raises(ModelgramError, match="bones the scene's skeletons do not have"):
        attach(robot, api.load(folder / "Bob.md5anim"), "Bob.md5anim")


_FACES = st.integers(1, 60).flatmap(lambda n: st.lists(
    st.lists(st.integers(0, 40), min_size=3, max_size=3, unique=True), min_size=1, max_size=n))


@settings(max_examples=200, deadline=None)
@given(_FACES, st.one_of(st.none(), st.integers(3, 30)), st.one_of(st.none(), st.integers(1, 20)))
def test_split_parts_are_in_order_within_the_limits_and_each_as_large_as_fits(faces, vertices, most):
    from modelgram.runtime.scene.splitting import part_ranges
    faces = np.array(faces)
    ranges = part_ranges(faces, vertices, most)
    assert ranges[0][0] == 0 and ranges[-1][1] == len(faces)
    assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:]))
    for start, end in ranges:
        assert end > start
        assert most is None or end - start <= most
        assert vertices is None or len(np.unique(faces[start:end])) <= vertices
        if end < len(faces):               # one face more would break a limit
            assert (most is not None and end + 1 - start > most) or \
                len(np.unique(faces[start:end + 1])) > vertices


def test_a_split_mesh_keeps_every_face_where_it_was_and_its_frames_follow():
    from modelgram.runtime.scene.posing import attach, bake
    from modelgram.runtime.scene.splitting import split_meshes
    folder = CORPUS / "md5/katsbits_bob"
    scene = bake(attach(api.load(folder / "Bob.md5mesh"), api.load(folder / "Bob.md5anim")))
    split = split_meshes(scene, 300, 500)
    groups, i = [], 0                      # each mesh's parts, in order
    while i < len(split.meshes):
        k, of = split.meshes[i].metadata.get("split_part", (0, 1))
        assert k == 0
        groups.append(split.meshes[i:i + of])
        i += of
    assert len(groups) == len(scene.meshes) and len(split.meshes) > len(scene.meshes)
    for old, parts in zip(scene.meshes, groups):
        assert [p.name for p in parts] == [old.name] + [f"{old.name}_{k}" for k in range(1, len(parts))]
        assert all(p.num_vertices <= 300 and len(p.faces) <= 500 for p in parts)
        corners = np.concatenate([p.positions[p.faces] for p in parts])
        assert np.array_equal(corners, old.positions[old.faces])
        for f in range(len(old.morph_targets)):
            frame = np.concatenate([p.morph_targets[f].positions[p.faces] for p in parts])
            assert np.array_equal(frame, old.morph_targets[f].positions[old.faces])
    played = sorted(c.mesh for a in split.animations for c in a.channels)
    assert played == list(range(len(split.meshes)))
    assert all(len(p.morph_targets) == 140 for p in split.meshes)
    assert sorted(j for n in split.nodes for j in n.meshes) == list(range(len(split.meshes)))


def test_an_md3_over_the_engines_limits_is_split_into_surfaces_assimp_reads(tmp_path):
    from peers import assimp_counts, assimp_info
    source = CORPUS / "md3/unvanquished/lgun/tplgun.md3"
    out = tmp_path / "t.md3"
    lines = []
    api.convert(source, out, warn=lines.append)
    assert any("split into" in line and "1000 vertices and 2000 triangles a mesh" in line
               for line in lines), lines
    assert modelgram.validate(out).ok
    back = api.load(out)
    assert all(m.num_vertices <= 1000 and len(m.faces) <= 2000 for m in back.meshes)
    assert sum(len(m.faces) for m in back.meshes) == 2663
    counts = assimp_counts(assimp_info(out).stdout)
    assert counts["Meshes"] == len(back.meshes) and counts["Faces"] == 2663


def test_ogre_poses_bake_into_md3_frames_as_their_weighted_offsets(tmp_path):
    """Each baked frame is the mesh plus its poses' offsets weighted by the animation's
    keys sampled at the frame's time (the weights interpolated linearly, as Ogre blends)."""
    from modelgram.runtime.scene.posing import bake, pose_channels
    from modelgram.runtime.scene.sampling import sample_linear
    source = CORPUS / "ogre/ogre-media/models/facial.mesh.xml"
    scene = api.load(source)
    animation = next(a for a in scene.animations if pose_channels(a))
    index = pose_channels(animation)[0].mesh
    mesh, baked = scene.meshes[index], bake(scene)
    frames = next(c for a in baked.animations if a.name == animation.name
                  for c in a.channels if c.mesh == index)
    base = np.asarray(mesh.positions, np.float64)
    offsets = np.stack([np.asarray(t.positions, np.float64) - (0 if t.relative else base)
                        for t in mesh.morph_targets])
    moved = 0.0
    for f in range(0, len(frames.targets), 7):
        want = base.copy()
        for c in pose_channels(animation):
            if c.mesh == index:
                w = np.asarray(c.weights, np.float64).reshape(len(c.times), -1)
                s = sample_linear(c.times, w, frames.times[f:f + 1], np.zeros(w.shape[1]))[0]
                want += np.einsum("t,tnk->nk", s, offsets[:len(s)])
        got = baked.meshes[index].morph_targets[frames.targets[f]].positions
        assert np.abs(got - want).max() < 1e-4
        moved = max(moved, float(np.abs(want - base).max()))
    assert moved > 0.01                    # the poses do move the face
    out = tmp_path / "f.md3"
    api.convert(source, out)
    assert modelgram.validate(out).ok
    assert len(api.load(out).meshes[0].morph_targets) == len(frames.targets)


def test_convert_attaches_an_md5anim_to_its_md5mesh(tmp_path):
    folder = CORPUS / "md5/katsbits_bob"
    run = _cli("convert", folder / "Bob.md5mesh", tmp_path / "b.md3", "--anim",
               folder / "Bob.md5anim", "--profile", "format")
    assert run.returncode == 0, run.stderr
    assert "convert: baked 140 frames of 'Bob' at 24 fps" in run.stderr
    back = api.load(tmp_path / "b.md3")
    assert [len(m.morph_targets) for m in back.meshes] == [140] * 6


def test_md2_frames_become_ogre_morph_tracks_ogre_reads(tmp_path):
    """faerie.md2's 198 frames in 16 animations: 16 morph tracks of 198 keyframes in all,
    which OgreXMLConverter takes to a binary .mesh and back."""
    import shutil
    out = tmp_path / "f.mesh.xml"
    api.convert(CORPUS / "md2/assimp/faerie.md2", out)
    back = api.load(out)
    assert len(back.animations) == 16
    assert sum(len(m.morph_targets) for m in back.meshes) == 198
    if shutil.which("OgreXMLConverter") is None:
        pytest.skip("OgreXMLConverter not installed")
    for a, b in ((out, tmp_path / "f.mesh"), (tmp_path / "f.mesh", tmp_path / "again.mesh.xml")):
        subprocess.run(["OgreXMLConverter", str(a), str(b)], capture_output=True, check=True,
                       timeout=300, cwd=tmp_path)
    again = (tmp_path / "again.mesh.xml").read_text()
    assert again.count('type="morph"') == 16 and again.count("<keyframe ") == 198


@pytest.mark.parametrize("target", ["ogre_mesh", "md5mesh", "md3", "obj"])
def test_a_latin1_material_name_converts_as_text(target, tmp_path):
    """An OBJ whose material name is latin-1, not UTF-8 (exporters of the nineties): the
    scene names it as text ('café'), every writer encodes it, and Ogre's script spells it in
    the UTF-8 bytes its mesh.xml does."""
    (tmp_path / "m.mtl").write_bytes(b"newmtl caf\xe9\nKd 1 0 0\n")
    (tmp_path / "lat.obj").write_bytes(b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                       b"usemtl caf\xe9\nf 1 2 3\n")
    scene = api.load(tmp_path / "lat.obj")
    assert [m.name for m in scene.materials] == ["café"]
    out = tmp_path / f"out{EXTENSIONS[target]}"
    api.convert(tmp_path / "lat.obj", out, profile=_profile(target))
    assert modelgram.validate(out, profile=_profile(target) or "default").ok
    assert "café" in [m.name for m in api.load(out).materials] or target == "md3"
    if target == "ogre_mesh":
        assert b"material caf\xc3\xa9\n" in (tmp_path / "out.material").read_bytes()


@pytest.mark.parametrize("target", ["md5anim", "md4", "mdr"])
def test_an_output_name_with_animation_writes_one_file_each(target, tmp_path):
    """robot.mesh.xml's five animations into targets that hold one: one file each, said in
    the plan; without {animation}, one is written and the plan says which and how."""
    robot = CORPUS / "ogre/ogre-media/models/robot.mesh.xml"
    ext = EXTENSIONS[target]
    said = []
    api.convert(robot, tmp_path / f"r_{{animation}}{ext}", warn=said.append)
    assert "convert: 5 skeletal animations, one file each: 'Die', 'Idle', 'Shoot', 'Slump', " \
           "'Walk'" in said
    names = sorted(p.name for p in tmp_path.glob(f"r_*{ext}"))
    assert names == [f"r_{n}{ext}" for n in ("Die", "Idle", "Shoot", "Slump", "Walk")]
    for name in names:
        assert modelgram.validate(tmp_path / name).ok
        assert len(api.load(tmp_path / name).animations) == 1
    said.clear()
    api.convert(robot, tmp_path / f"one{ext}", warn=said.append)
    if holds_of(registry.get(target)).frame_ranges:       # md4 / MDR: all, one after another
        assert any(line.startswith("convert: 5 skeletal animations, sampled at 20 fps")
                   and "'Die' frames 0-11, 'Idle' frames 12-69" in line
                   and line.endswith("'Walk' frames 90-115") for line in said), said
        assert modelgram.validate(tmp_path / f"one{ext}").ok
        doc = modelgram.read(tmp_path / f"one{ext}")
        assert doc["num_frames"] == 116
        if target == "mdr":                               # its frame names say the ranges
            names = doc.view("frame_names")
            assert names[0] == "Die000" and names[12] == "Idle000" and names[115] == "Walk025"
    else:
        assert any("4 of 5 skeletal animations" in line and "{animation}" in line
                   for line in said)
    with pytest.raises(modelgram.ModelgramError, match="holds every skeletal animation"):
        api.convert(robot, tmp_path / "r_{animation}.mesh.xml")


def test_animation_picks_one_or_insists_on_all(tmp_path):
    """--animation NAME keeps that one (said as a drop of the others); --animation all into
    a target of one skeletal animation a file is an error without {animation} or a folder;
    an unknown name is an error naming the animations there are."""
    robot = CORPUS / "ogre/ogre-media/models/robot.mesh.xml"
    said = []
    api.convert(robot, tmp_path / "w.md5anim", animation="Walk", warn=said.append)
    assert said[0] == "drop: 4 other animations left out: --animation picks 'Walk'"
    assert len(api.load(tmp_path / "w.md5anim").animations) == 1
    assert modelgram.validate(tmp_path / "w.md5anim").ok
    with pytest.raises(ConversionError) as e:
        api.convert(robot, tmp_path / "a.md5anim", animation="all")
    assert "--animation all needs an output name with {animation}, or a folder" in \
        e.value.plan.errors[0].message
    assert not (tmp_path / "a.md5anim").exists()
    with pytest.raises(modelgram.ModelgramError, match="animations: 'Die', 'Idle'"):
        api.convert(robot, tmp_path / "r.md5anim", animation="Run")
    folder = tmp_path / "anims"
    folder.mkdir()
    run = _cli("convert", robot, folder, "--to", "md5anim", "--animation", "all")
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in folder.iterdir()) == \
        [f"{n}.md5anim" for n in ("Die", "Idle", "Shoot", "Slump", "Walk")]
    assert (folder / "Walk.md5anim").read_bytes() == (tmp_path / "w.md5anim").read_bytes()


def test_mesh_by_name_or_merge(tmp_path):
    spider = CORPUS / "obj/assimp/spider.obj"
    api.convert(spider, tmp_path / "k.md2", mesh="Kopf")
    kopf = next(m for m in api.load(spider).meshes if m.name == "Kopf")
    assert len(api.load(tmp_path / "k.md2").meshes[0].faces) == len(kopf.faces)
    api.convert(spider, tmp_path / "m.md2", mesh="merge")
    assert len(api.load(tmp_path / "m.md2").meshes[0].faces) == 1368
    run = _cli("convert", spider, tmp_path / "n.md2", "--mesh", "nope")
    assert run.returncode == 2 and "no mesh named 'nope' (meshes: 'HLeib01'" in run.stderr


def test_mdr_frame_ranges_read_back_as_the_animations_they_were(tmp_path):
    """MDR names its frames <animation><number>: the reader cuts them into those animations
    again, and writes them back byte for byte."""
    robot = CORPUS / "ogre/ogre-media/models/robot.mesh.xml"
    api.convert(robot, tmp_path / "r.mdr")
    scene = api.load(tmp_path / "r.mdr")
    source = api.load(robot)
    assert [(a.name, len(a.channels[0].times)) for a in scene.animations] == \
        [("Die", 12), ("Idle", 58), ("Shoot", 12), ("Slump", 8), ("Walk", 26)]
    assert [a.name for a in source.animations] == [a.name for a in scene.animations]
    assert all(a.channels[0].times[0] == 0 for a in scene.animations)
    api.convert(tmp_path / "r.mdr", tmp_path / "again.mdr")
    assert (tmp_path / "again.mdr").read_bytes() == (tmp_path / "r.mdr").read_bytes()


def test_what_the_target_cannot_keep_of_materials_is_said(tmp_path):
    """A material no mesh uses (cornell_box's 'blue') into OBJ, textures of other kinds than
    diffuse into md2, positions that are not finite anywhere: each a line of the plan."""
    said = []
    api.convert(CORPUS / "obj/tinyobjloader/cornell_box.obj", tmp_path / "c.obj", warn=said.append)
    assert "drop: 1 material no mesh uses ('blue'): obj writes the materials of its meshes" in said
    said = []
    api.convert(CORPUS / "obj/tinyobjloader/pbr-mat-ext.obj", tmp_path / "p.md2", warn=said.append)
    (line,) = [s for s in said if "of other kinds" in s]
    assert line.startswith("drop: ") and line.endswith("md2 keeps none") and "diffuse" in line
    with pytest.raises(ConversionError) as e:
        api.convert(CORPUS / "obj/tinyobjloader/test-nan.obj", tmp_path / "n.obj")
    assert "positions that are not finite" in e.value.plan.errors[0].message
    assert not (tmp_path / "n.obj").exists()


def test_a_skeleton_of_many_roots_goes_under_one_for_md5anim(tmp_path):
    """MDR's bones are all roots; md5anim holds one: a new root bone 'origin' goes above
    them (said in the plan), and every frame poses the bones as before."""
    from modelgram.runtime.scene.posing import bone_channels, bone_matrices, frame_times
    api.convert(CORPUS / "ogre/ogre-media/models/robot.mesh.xml", tmp_path / "r.mdr")
    said = []
    api.convert(tmp_path / "r.mdr", tmp_path / "w.md5anim", animation="Walk", warn=said.append)
    assert "convert: 18 root bones put under a new root bone 'origin' at the origin: md5anim " \
        "holds one root" in said
    assert modelgram.validate(tmp_path / "w.md5anim").ok
    mdr, md5 = api.load(tmp_path / "r.mdr"), api.load(tmp_path / "w.md5anim")
    walk = next(a for a in mdr.animations if a.name == "Walk")
    times = frame_times(walk, 0, 20.0)
    before = bone_matrices(mdr, 0, bone_channels(walk, 0), times)
    after = bone_matrices(md5, 0, bone_channels(md5.animations[0], 0), times)
    assert md5.skeletons[0].bones[0].name == "origin"
    assert np.allclose(after[:, 1:], before, atol=1e-5) and np.allclose(after[:, 0], np.eye(4))


def test_a_bake_over_the_frame_limit_is_sampled_at_a_rate_that_fits(tmp_path):
    """Bob's 5.8 s at --fps 200 would be 1159 md2 frames, over qfiles.h's 512: the bake runs
    at the highest rate that fits, said in the plan; the file validates."""
    said = []
    api.convert(CORPUS / "md5/katsbits_bob/Bob.md5mesh", tmp_path / "b.md2",
                anims=[CORPUS / "md5/katsbits_bob/Bob.md5anim"], rate=200, warn=said.append)
    (line,) = [s for s in said if "to bake, over" in s]
    assert line.startswith("convert: 1159 frames to bake, over md2's 512 (qfiles.h MAX_FRAMES)")
    frames = len(modelgram.read(tmp_path / "b.md2")["frames"])
    assert 500 <= frames <= 512 and modelgram.validate(tmp_path / "b.md2").ok


def test_the_md5_pair_is_written_together(tmp_path):
    """--to md5: the md5mesh and an md5anim a skeletal animation beside it, each valid; the
    mesh file does not call the animations dropped; a scene without animations gets the
    md5mesh alone."""
    said = []
    api.convert(CORPUS / "ogre/ogre-media/models/robot.mesh.xml", tmp_path / "r", "md5",
                warn=said.append)
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == ["r.md5mesh"] + [f"r_{n}.md5anim" for n in
                                       ("Die", "Idle", "Shoot", "Slump", "Walk")]
    assert all(modelgram.validate(tmp_path / n).ok for n in written)
    assert "convert: 5 skeletal animations, one file each: 'Die', 'Idle', 'Shoot', 'Slump', " \
        "'Walk'" in said and not any("md5mesh holds none" in s or "md5anim holds none" in s
                                     for s in said)
    run = _cli("convert", CORPUS / "obj/assimp/spider.obj", tmp_path / "s.md5mesh", "--to", "md5")
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "s.md5mesh").exists() and not list(tmp_path.glob("s_*.md5anim"))
