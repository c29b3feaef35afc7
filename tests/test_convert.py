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

import pytest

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
TARGETS = [s.id for s in registry.formats() if s.can_write and s.scene]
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
    import numpy as np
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
    run = _cli("convert", spider, tmp_path / "s.md2", "--report", report)
    assert run.returncode == 0, run.stderr
    assert "modelgram: drop: 18 of 19 meshes: md2 holds one; mesh 0 ('HLeib01') is written" \
        in run.stderr
    plan = json.loads(report.read_text())
    assert plan["ok"] and any(i["action"] == DROP and i["feature"] == "meshes"
                              for i in plan["items"])
    quiet = _cli("convert", "-q", "--mesh", "3", spider, tmp_path / "t.md2")
    assert quiet.returncode == 0 and quiet.stderr == ""
    assert len(api.load(tmp_path / "t.md2").meshes) == 1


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
