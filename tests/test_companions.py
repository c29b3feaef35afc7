"""Companion files on hostile input: every file a model names is resolved inside the model's
folder tree, read only when it is a regular file under the size cap, and a name no file can
have is a finding. Each case through Python (validate and load) and through the CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from modelgram.runtime import api
from modelgram.runtime.validate import validate

from conftest import watchdog

TRIANGLE = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
SECRET = "secret_texture_marker_5f3a.png"       # in a library outside the tree only


@pytest.fixture(autouse=True)
def no_hang():
    """A read that blocks (a FIFO) fails the test instead of hanging the suite."""
    with watchdog(20):
        yield


def model(folder: Path, mtllib: str, usemtl: str = "m") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "model.obj"
    path.write_bytes(f"mtllib {mtllib}\nusemtl {usemtl}\n{TRIANGLE}".encode("utf-8",
                                                                            "surrogatepass"))
    return path


def cli(*args):
    proc = subprocess.run([sys.executable, "-m", "modelgram.runtime.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=60)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def cli_codes(path: Path, *options) -> list[str]:
    proc = cli("validate", "--json", path, *options)
    assert proc.returncode in (0, 1), proc.stderr
    return [f["code"] for f in json.loads(proc.stdout)[0]["findings"]]


def codes(path: Path, **options) -> list[str]:
    return validate(path, **options).codes()


def materials(path: Path, **options) -> dict:
    return {m.name: [t.path for t in m.textures] for m in api.load(path, **options).materials}


def test_dev_zero_is_outside_and_not_a_regular_file(tmp_path):
    path = model(tmp_path, "/dev/zero")
    assert "LINK_OUTSIDE" in codes(path) and "LINK_OUTSIDE" in cli_codes(path)
    assert "LINK_NOT_REGULAR" in codes(path, allow_outside=True)
    assert "LINK_NOT_REGULAR" in cli_codes(path, "--allow-outside")
    assert materials(path, allow_outside=True)["m"] == []


def test_a_fifo_is_not_opened(tmp_path):
    path = model(tmp_path, "lib.mtl")
    os.mkfifo(tmp_path / "lib.mtl")
    assert "LINK_NOT_REGULAR" in codes(path) and "LINK_NOT_REGULAR" in cli_codes(path)
    assert materials(path)["m"] == []
    library = tmp_path / "maps.mtl"
    library.write_text("newmtl m\nmap_Kd pipe.png\n")
    os.mkfifo(tmp_path / "pipe.png")
    assert "LINK_NOT_REGULAR" in codes(library) and "LINK_NOT_REGULAR" in cli_codes(library)


def test_a_name_with_a_nul_byte_is_a_finding(tmp_path):
    path = model(tmp_path, "lib\0.mtl")
    assert "LINK_NAME" in codes(path) and "LINK_NAME" in cli_codes(path)
    assert materials(path)["m"] == []


def test_a_name_over_the_system_limit_is_a_finding(tmp_path):
    path = model(tmp_path, "a" * 5000 + ".mtl")
    report = validate(path)
    assert "LINK_NAME" in report.codes() and "LINK_NAME" in cli_codes(path)
    assert all(len(f.message) < 400 for f in report.findings)
    assert materials(path)["m"] == []


@pytest.mark.parametrize("name", ["../../etc/passwd", "/etc/passwd"])
def test_system_files_are_outside(tmp_path, name):
    path = model(tmp_path / "a" / "b", name)
    assert "LINK_OUTSIDE" in codes(path) and "LINK_OUTSIDE" in cli_codes(path)


def test_a_library_outside_the_tree_is_reported_not_read(tmp_path):
    (tmp_path / "outside.mtl").write_text(f"newmtl m\nmap_Kd {SECRET}\n")
    for path in (model(tmp_path / "model", "../outside.mtl"),
                 model(tmp_path / "model2", str(tmp_path / "outside.mtl"))):
        report = validate(path)
        assert "LINK_OUTSIDE" in report.codes()
        proc = cli("validate", "--json", path)
        assert proc.returncode in (0, 1) and "LINK_OUTSIDE" in proc.stdout
        loaded = api.load(path)
        for text in (json.dumps(report.to_json()), report.to_text(), proc.stdout,
                     repr(loaded.materials)):
            assert SECRET not in text
        assert materials(path, allow_outside=True)["m"] == [SECRET]
        assert "LINK_OUTSIDE" not in codes(path, allow_outside=True)
        assert "LINK_OUTSIDE" not in cli_codes(path, "--allow-outside")


def test_a_symlink_leaving_the_tree_is_outside(tmp_path):
    (tmp_path / "outside.mtl").write_text(f"newmtl m\nmap_Kd {SECRET}\n")
    path = model(tmp_path / "model", "inside.mtl")
    (tmp_path / "model" / "inside.mtl").symlink_to(tmp_path / "outside.mtl")
    assert "LINK_OUTSIDE" in codes(path)
    assert materials(path)["m"] == []


def test_an_oversized_library_is_not_read(tmp_path):
    path = model(tmp_path, "big.mtl")
    (tmp_path / "big.mtl").write_text("newmtl m\nmap_Kd big.png\n" + "# padding\n" * 200)
    report = validate(path, max_companion_bytes=1000)
    assert "LINK_TOO_LARGE" in report.codes()
    assert any("bytes" in f.message for f in report.findings if f.code == "LINK_TOO_LARGE")
    assert "LINK_TOO_LARGE" in cli_codes(path, "--max-companion-bytes", "1000")
    assert materials(path, max_companion_bytes=1000)["m"] == []
    assert materials(path)["m"] == ["big.png"]
    assert "LINK_TOO_LARGE" not in codes(path)


def test_backslash_escaped_blanks_name_one_library(tmp_path):
    (tmp_path / "mtl filename with whitespace.mtl").write_text("newmtl m\nKd 1 0 0\n")
    path = model(tmp_path, r"mtl\ filename\ with\ whitespace.mtl")
    assert codes(path) == [] and cli_codes(path) == []
    [material] = api.load(path).materials
    assert material.name == "m" and material.diffuse[:3] == (1.0, 0.0, 0.0)


def test_cli_load_paths_take_the_options(tmp_path):
    (tmp_path / "outside.mtl").write_text(f"newmtl m\nmap_Kd {SECRET}\n")
    path = model(tmp_path / "model", "../outside.mtl")
    for options in ((), ("--allow-outside",)):
        proc = cli("info", "--json", path, *options)
        assert proc.returncode == 0, proc.stderr
        proc = cli("convert", path, tmp_path / "out.obj", *options)
        assert proc.returncode == 0, proc.stderr
        written = (tmp_path / "out.mtl").read_text() if (tmp_path / "out.mtl").exists() else ""
        assert (SECRET in written) == bool(options)


def test_ogre_script_imports_and_textures_stay_in_the_tree(tmp_path):
    (tmp_path / "base.material").write_text("material base\n{\n}\n")
    (tmp_path / "model").mkdir()
    script = tmp_path / "model" / "child.material"
    script.write_text('import * from "../base.material"\nmaterial child : base\n{\n'
                      "    technique\n    {\n        pass\n        {\n"
                      "            texture_unit\n            {\n"
                      "                texture /etc/passwd\n            }\n        }\n    }\n}\n")
    found = codes(script)
    assert found.count("LINK_OUTSIDE") == 2 and "OGRE_MATERIAL_PARENT_UNRESOLVED" in found
    assert cli_codes(script).count("LINK_OUTSIDE") == 2
    assert "OGRE_MATERIAL_PARENT_UNRESOLVED" not in codes(script, allow_outside=True)


def test_ogre_skeleton_link_stays_in_the_tree(tmp_path):
    from conftest import CORPUS
    models = CORPUS / "ogre" / "ogre-media" / "models"
    if not models.is_dir():
        pytest.skip("shared corpus not found")
    (tmp_path / "model").mkdir()
    (tmp_path / "penguin.skeleton.xml").write_bytes((models / "penguin.skeleton.xml").read_bytes())
    mesh = tmp_path / "model" / "penguin.mesh.xml"
    mesh.write_bytes((models / "penguin.mesh.xml").read_bytes()
                     .replace(b'"penguin.skeleton"', b'"../penguin.skeleton"'))
    assert api.load(mesh).skeletons == []
    assert len(api.load(mesh, allow_outside=True).skeletons) == 1
    assert cli("info", "--json", mesh).returncode == 0
    assert "LINK_OUTSIDE" in codes(mesh) and "LINK_OUTSIDE" in cli_codes(mesh)
    assert "OGRE_SKELETON_MISSING" not in codes(mesh, allow_outside=True)


def test_ogre_skeleton_link_to_a_fifo_is_not_regular(tmp_path):
    from conftest import CORPUS
    models = CORPUS / "ogre" / "ogre-media" / "models"
    if not models.is_dir():
        pytest.skip("shared corpus not found")
    mesh = tmp_path / "penguin.mesh.xml"
    mesh.write_bytes((models / "penguin.mesh.xml").read_bytes())
    os.mkfifo(tmp_path / "penguin.skeleton.xml")
    assert "LINK_NOT_REGULAR" in codes(mesh) and api.load(mesh).skeletons == []
