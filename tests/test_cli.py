"""The command line, run as a user runs it: a subprocess, its output and its exit code."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest



def run(*args, cwd=None):
    proc = subprocess.run([sys.executable, "-m", "modelgram.runtime.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def test_help_and_formats():
    assert run("--help").returncode == 0
    out = run("formats", "--json")
    assert out.returncode == 0
    assert any(f["id"] == "md2" and ".md2" in f["extensions"] for f in json.loads(out.stdout))


def test_no_command_prints_help_and_exits_2():
    proc = run()
    assert proc.returncode == 2 and "COMMAND" in proc.stdout


def test_info_json_uses_assimp_names(faerie):
    proc = run("info", faerie, "--json")
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["format"] == "md2" and info["version"] == 8
    assert (info["meshes"], info["faces"], info["frames"], info["tris"]) == (1, 654, 198, 654)
    assert {"vertices", "materials", "animations", "bones", "nodes", "cameras", "lights"} <= info.keys()


def test_validate_exit_codes(faerie, broken_md2, tmp_path):
    assert run("validate", faerie).returncode == 0
    bad = run("validate", broken_md2)
    assert bad.returncode == 1 and "MD2_NO_VERTICES" in bad.stdout and "@24" in bad.stdout
    both = run("validate", faerie, broken_md2, "--json")
    reports = json.loads(both.stdout)
    assert both.returncode == 1 and [r["ok"] for r in reports] == [True, False]
    keys = {"code", "severity", "message", "path", "offset", "line", "column"}
    assert all(keys <= f.keys() for f in reports[1]["findings"])
    missing = run("validate", tmp_path / "nope.md2")
    assert missing.returncode == 2 and "IO_UNREADABLE" in missing.stdout
    (tmp_path / "x.txt").write_text("hello")
    assert run("validate", tmp_path / "x.txt").returncode == 2


def test_validate_settings(broken_md2):
    codes = ["MD2_NO_VERTICES", "MD2_NO_ST", "MD2_TRIANGLE_XYZ_INDEX", "MD2_TRIANGLE_ST_INDEX",
             "MD2_GLCMD_WALK"]
    args = [a for c in codes for a in ("--ignore", c)]
    assert run("validate", broken_md2, *args).returncode == 0
    assert run("validate", broken_md2, "--only", "MD2_NO_ST", "--severity", "MD2_NO_ST=info").returncode == 0
    capped = json.loads(run("validate", broken_md2, "--json", "--max", "1").stdout)[0]
    assert len(capped["findings"]) == 1 and capped["truncated"]
    assert run("validate", broken_md2, "--profile", "format").returncode == 1


@pytest.mark.parametrize("args", [
    ("validate", "--severity", "X=loud", "f.md2"),
    ("validate", "--max", "0", "f.md2"),
    ("validate",),
    ("frobnicate",),
    ("convert", "a.md2", "b.md2", "--to", "nosuchformat"),
])
def test_bad_usage_exits_2_with_a_message(args, tmp_path):
    proc = run(*args, cwd=tmp_path)
    assert proc.returncode == 2 and "modelgram: error:" in proc.stderr


def test_unknown_profile_is_a_clear_error(faerie):
    proc = run("validate", faerie, "--profile", "nope")
    assert proc.returncode == 2 and "no profile 'nope'" in proc.stderr


def test_dump_then_build_gives_the_same_bytes(faerie, broken_md2, tmp_path):
    for src in (faerie, broken_md2):
        dump = tmp_path / (src.stem + ".json")
        out = tmp_path / src.name
        assert run("dump", src, "-o", dump).returncode == 0
        assert json.loads(dump.read_text())["format"] == "md2"
        assert run("build", dump, "-o", out).returncode == 0
        assert out.read_bytes() == src.read_bytes()


def test_build_rejects_a_bad_dump(tmp_path):
    (tmp_path / "d.json").write_text("{not json")
    proc = run("build", tmp_path / "d.json", "-o", tmp_path / "o.md2")
    assert proc.returncode == 2 and "invalid JSON" in proc.stderr
    assert not (tmp_path / "o.md2").exists()


def test_rewrite_is_byte_identical(faerie, broken_md2, tmp_path):
    for src in (faerie, broken_md2):
        out = tmp_path / src.name
        assert run("rewrite", src, out).returncode == 0
        assert out.read_bytes() == src.read_bytes()


def test_rewrite_of_an_unreadable_file_leaves_no_output(faerie, tmp_path):
    cut = tmp_path / "cut.md2"
    cut.write_bytes(faerie.read_bytes()[:5000])
    proc = run("rewrite", cut, tmp_path / "out.md2")
    assert proc.returncode == 2 and "offset" in proc.stderr
    assert not (tmp_path / "out.md2").exists()
    assert list(tmp_path.iterdir()) == [cut]          # no temporary file left behind


def test_convert_md2_to_md2_reencodes(faerie, tmp_path):
    out = tmp_path / "again.md2"
    proc = run("convert", faerie, out, "--to", "md2")
    assert proc.returncode == 0, proc.stderr
    assert run("validate", out).returncode == 0
    info = json.loads(run("info", out, "--json").stdout)
    assert (info["faces"], info["frames"]) == (654, 198)


def test_codes_lists_the_catalogue():
    out = json.loads(run("codes", "--format", "md2", "--json").stdout)
    names = {c["code"] for c in out}
    assert {"STRUCT_UNREADABLE", "MD2_MAX_VERTS", "MD2_GLCMD_WALK"} <= names


def test_import_is_light():
    """`import modelgram` and `--help` must not pull in numpy, construct, lxml or hypothesis."""
    code = ("import sys, modelgram, modelgram.runtime.cli as c; c.build_parser().format_help(); "
            "heavy = {'numpy', 'construct', 'lxml', 'xmlschema', 'hypothesis'} & set(sys.modules); "
            "print(sorted(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_dump_and_build_of_a_text_format_keeps_the_source(tmp_path):
    from conftest import require_corpus
    src = require_corpus("md5") / "katsbits_bob" / "Bob.md5mesh"
    dump = tmp_path / "bob.json"
    assert run("dump", src, "-o", dump).returncode == 0
    assert run("build", dump, "-o", tmp_path / "same.md5mesh").returncode == 0
    assert (tmp_path / "same.md5mesh").read_bytes() == src.read_bytes()
    edited = json.loads(dump.read_text())
    edited["data"]["meshes"][1]["shader"] = "new.png"
    dump.write_text(json.dumps(edited))
    assert run("build", dump, "-o", tmp_path / "edited.md5mesh").returncode == 0
    before = src.read_text("latin-1").splitlines()
    after = (tmp_path / "edited.md5mesh").read_text("latin-1").splitlines()
    assert len(before) == len(after)
    assert [(a, b) for a, b in zip(before, after) if a != b] == [
        ('\tshader "guard1_face.png"', '\tshader "new.png"')]


def test_max_limits_what_is_printed_never_the_verdict(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\nv 1 1 1\nf 1 2 3 4 7\n")
    proc = run("validate", "--json", "--max", "1", bad)
    (report,) = json.loads(proc.stdout)
    assert proc.returncode == 1 and not report["ok"] and report["errors"] >= 1 and report["truncated"]
    assert len(report["findings"]) == 1


def test_an_unknown_code_is_a_usage_error(tmp_path):
    box = tmp_path / "b.obj"
    box.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    for option in (["--only", "OBJ_NO_SUCH"], ["--ignore", "NOPE"], ["--severity", "NOPE=info"]):
        proc = run("validate", *option, box)
        assert proc.returncode == 2 and "no such code: " in proc.stderr, option


def test_a_code_of_another_format_is_a_usage_error(faerie, tmp_path):
    for option in (["--only", "OBJ_NONFINITE"], ["--ignore", "MD3_MAX_FRAMES"],
                   ["--severity", "OGRE_SKELETON_BINARY=info"]):
        proc = run("validate", *option, faerie)
        assert proc.returncode == 2, option
        assert f"faerie.md2 is md2, which never reports {option[1].split('=')[0]}" in proc.stderr
    proc = run("validate", "--only", "MD2_MAX_FRAMES", "--ignore", "IO_UNREADABLE", faerie)
    assert proc.returncode == 0, proc.stderr                  # its own and generic ones


def test_a_bug_exits_3_with_please_report(monkeypatch, capsys):
    from modelgram.runtime import cli
    monkeypatch.setitem(cli.COMMANDS, "formats", lambda args: 1 / 0)
    assert cli.main(["formats"]) == 3
    err = capsys.readouterr().err
    assert "internal error, please report it" in err and "ZeroDivisionError" in err
    assert "Traceback" not in err
    assert cli.main(["--debug", "formats"]) == 3
    assert "Traceback" in capsys.readouterr().err


def test_an_output_name_must_say_its_format(tmp_path):
    src = tmp_path / "t.obj"
    src.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    for name, why in (("out", "a name without an extension"), (".", "a folder"),
                      ("x.xyz", "no format has the extension '.xyz'")):
        proc = run("convert", src, tmp_path / name)
        assert proc.returncode == 2 and why in proc.stderr, (name, proc.stderr)
    assert run("convert", "-q", src, tmp_path / "out", "--to", "md3").returncode == 0
    dump = tmp_path / "t.json"
    assert run("dump", src, "-o", dump).returncode == 0
    proc = run("build", dump, "-o", tmp_path / "t.md2")
    assert proc.returncode == 2 and "t.md2 names md2; the document is obj" in proc.stderr
    assert not (tmp_path / "t.md2").exists()


def test_info_on_a_broken_file_says_so_and_exits_1():
    from conftest import CORPUS
    broken = CORPUS / "md5/assimp/broken/InvalidBoneIndex.md5mesh"
    if not broken.exists():
        pytest.skip("corpus file missing")
    proc = run("info", broken)
    assert proc.returncode == 1 and "is broken: mesh 0 weight 0: joint 999" in proc.stderr


def _ogre_binary(xml: Path, binary: Path) -> Path:
    """`binary` made by OgreXMLConverter from `xml` (a real Ogre binary file)."""
    if shutil.which("OgreXMLConverter") is None:
        pytest.skip("OgreXMLConverter not installed")
    subprocess.run(["OgreXMLConverter", str(xml), str(binary)], capture_output=True, check=True,
                   cwd=binary.parent, timeout=120)
    assert binary.read_bytes()[:2] == b"\x00\x10"
    return binary


@pytest.fixture
def robot(tmp_path):
    """robot.mesh.xml and robot.skeleton.xml copied beside each other, and their binary forms."""
    from conftest import require_corpus
    models = require_corpus("ogre") / "ogre-media" / "models"
    for name in ("robot.mesh.xml", "robot.skeleton.xml"):
        (tmp_path / name).write_bytes((models / name).read_bytes())
    _ogre_binary(tmp_path / "robot.mesh.xml", tmp_path / "robot.mesh")
    _ogre_binary(tmp_path / "robot.skeleton.xml", tmp_path / "robot.skeleton")
    return tmp_path


def test_a_binary_ogre_file_alone_says_how_to_convert_it(robot):
    for name, xml, format in (("robot.mesh", "robot.mesh.xml", "ogre_mesh"),
                              ("robot.skeleton", "robot.skeleton.xml", "ogre_skeleton")):
        for args in (["info", robot / name], ["convert", robot / name, robot / "r.obj"],
                     ["info", "--format", format, robot / name], ["validate", robot / name],
                     ["validate", "--format", format, robot / name]):
            proc = run(*args)
            out = proc.stderr + proc.stdout
            assert proc.returncode == 2, (args, out)
            assert f"{name} is Ogre's binary" in out and f"OgreXMLConverter {name} {xml}" in out
    assert not (robot / "r.obj").exists()
    proc = run("info", "--format", ".mesh", robot / "robot.mesh.xml")
    assert proc.returncode == 2 and ".mesh is Ogre's binary mesh" in proc.stderr
    assert "ogre_mesh (.mesh.xml) is the form it reads" in proc.stderr
    proc = run("convert", robot / "robot.mesh.xml", robot / "out.mesh")
    assert proc.returncode == 2 and "OgreXMLConverter out.mesh.xml out.mesh" in proc.stderr
    assert not (robot / "out.mesh").exists()


def test_the_xml_skeleton_is_used_beside_a_binary_one(robot):
    from modelgram.runtime import api
    scene = api.load(robot / "robot.mesh.xml")       # skeletonlink names robot.skeleton
    assert len(scene.skeletons[0].bones) == 18 and len(scene.animations) == 5
    assert "unread" not in scene.metadata
    assert run("validate", robot / "robot.mesh.xml").returncode == 0
    assert "OGRE_SKELETON" not in run("validate", robot / "robot.mesh.xml").stdout


def test_a_binary_skeleton_alone_is_said_never_dropped_silently(robot):
    from modelgram.runtime import api
    (robot / "robot.skeleton.xml").unlink()
    scene = api.load(robot / "robot.mesh.xml")
    assert not scene.skeletons
    (line,) = scene.metadata["unread"]
    assert "OgreXMLConverter robot.skeleton robot.skeleton.xml" in line
    proc = run("validate", robot / "robot.mesh.xml")
    assert "warning: OGRE_SKELETON_BINARY" in proc.stdout and "OgreXMLConverter" in proc.stdout
    for args in (["info", robot / "robot.mesh.xml"],
                 ["convert", robot / "robot.mesh.xml", robot / "r.obj"]):
        proc = run(*args)
        assert proc.returncode == 0 and "robot.skeleton is Ogre's binary skeleton" in proc.stderr
    (robot / "robot.skeleton").unlink()
    proc = run("validate", robot / "robot.mesh.xml")
    assert "OGRE_SKELETON_MISSING" in proc.stdout
    assert "not found beside the file" in api.load(robot / "robot.mesh.xml").metadata["unread"][0]


OBJ_TRIANGLE = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


def test_counts_are_said_in_the_singular_and_the_plural(tmp_path):
    one = tmp_path / "one.obj"
    one.write_text(OBJ_TRIANGLE + "f 1 2 9\n")
    two = tmp_path / "two.obj"
    two.write_text(OBJ_TRIANGLE + "f 1 2 9\nf 1 8 3\nusemtl nothing\nf 1 2 3\n")
    assert "FAILED (obj, profile default): 1 error, 0 warnings" in run("validate", one).stdout
    assert "FAILED (obj, profile default): 2 errors, 1 warning" in run("validate", two).stdout
    numbers = tmp_path / "numbers.obj"
    numbers.write_text("v 0 0 0\nv 1 x 0\nv 0 1 y\nf 1 2 3\n")
    assert "(and 1 more error; `modelgram validate`" in run("info", numbers).stderr
    numbers.write_text("v 0 0 0\nv 1 x 0\nv 0 1 y\nv z 0 0\nf 1 2 3\n")
    assert "(and 2 more errors; `modelgram validate`" in run("info", numbers).stderr
    fuzzed = run("fuzz", one, "--mutations", "0", "--truncations", "1").stdout
    assert "traced over 1 sampled input " in fuzzed and " 2 inputs in " in fuzzed



def test_codes_prints_one_codes_entry():
    proc = run("codes", "OGRE_KEYFRAME_ORDER")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "OGRE_KEYFRAME_ORDER"
    assert "  severity:  warning" in lines and "  formats:   ogre_mesh, ogre_skeleton" in lines
    assert "  spec note: spec_notes/ogre.md" in lines
    assert any(line.startswith("    spec_notes/ogre.md:") and "`OGRE_KEYFRAME_ORDER`" in line
               for line in lines)
    entry = json.loads(run("codes", "md2_no_st", "--json").stdout)     # any case
    assert (entry["code"], entry["severity"], entry["formats"]) == ("MD2_NO_ST", "error", ["md2"])
    assert entry["doc"] == "num_st must be greater than zero."
    generic = json.loads(run("codes", "XML_TOO_DEEP", "--json").stdout)
    assert generic["formats"] == ["every format (generic)"] and generic["mentions"]
    assert run("codes", "--format", "md2", "STRUCT_UNREADABLE").returncode == 0


def test_codes_of_an_unknown_code_names_the_close_ones():
    proc = run("codes", "MD2_NO_S")
    assert proc.returncode == 1 and proc.stdout == ""
    assert "no code 'MD2_NO_S'; did you mean MD2_NO_ST" in proc.stderr
    proc = run("codes", "--format", "md3", "MD2_NO_ST")
    assert proc.returncode == 1 and "it is a code of md2" in proc.stderr
    proc = run("codes", "NOTHING_LIKE_IT_AT_ALL")
    assert proc.returncode == 1 and "did you mean" not in proc.stderr


def test_formats_explains_its_columns():
    lines = run("formats").stdout.splitlines()
    assert lines[0].split() == ["FORMAT", "FLAGS", "EXTENSIONS", "TITLE", "PROFILES"]
    rows = {line.split()[0]: line.split() for line in lines[1:] if line and line[0] != " "}
    assert rows["md2"][1:3] == ["rwvs", ".md2"] and rows["mtl"][1] == "rwv-"
    assert rows["md3"][-5:] == ["default*,", "format,", "engine,", "ioq3,", "strict"]
    legend = lines[lines.index("") + 1:]
    labels = {line[:10].strip(): line[10:] for line in legend if line[:10].strip()}
    assert [line[10:].split()[0] for line in legend[1:6]] == list("rwvs-")
    assert labels["FLAGS"].startswith("r  reads it") and "* the default" in labels["PROFILES"]
    assert "OgreXMLConverter x.mesh x.mesh.xml" in "\n".join(lines)
    rows = {r["id"]: r for r in json.loads(run("formats", "--json").stdout)}
    assert rows["obj"]["scene"] and not rows["mtl"]["scene"]
    assert rows["ogre_mesh"]["other_forms"][0]["extension"] == ".mesh"


def _parsers(parser, name="modelgram"):
    """`parser` and every subcommand's parser below it, with the command line naming it."""
    import argparse
    yield name, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for command, sub in action.choices.items():
                yield from _parsers(sub, f"{name} {command}")


def test_every_option_and_argument_has_a_help_text():
    import argparse
    from modelgram.runtime import cli
    parsers = dict(_parsers(cli.build_parser()))
    assert set(cli.COMMANDS) == {name.split()[-1] for name in parsers} - {"modelgram"}
    bare = [f"{name} {'/'.join(a.option_strings) or a.dest}"
            for name, parser in parsers.items() for a in parser._actions
            if not isinstance(a, argparse._SubParsersAction)
            and (not a.help or not a.help.strip() or a.help == argparse.SUPPRESS)]
    assert not bare, "no help text: " + ", ".join(bare)
    for name, parser in parsers.items():       # each --help shows every option it has
        text = parser.format_help()
        assert all(o in text for a in parser._actions for o in a.option_strings), name
