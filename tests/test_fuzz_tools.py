"""The third-party tool harness (fuzz/tools.py) against small deliberately faulty exporters
and importers, Python scripts run as commands: each fault is caught, classified and shrunk to
a small reproducer, and a faithful copier passes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from modelgram import fuzz
from modelgram.fuzz import tools
from modelgram.runtime.scene import Mesh, Scene

# -S: no site module, so each run starts in a few milliseconds
PY = f"{sys.executable} -S"

FAULTY = {
    # drops the last face
    "drop_face": """
import sys
lines = open(sys.argv[1], encoding="utf-8").read().splitlines(keepends=True)
faces = [i for i, line in enumerate(lines) if line.startswith("f ")]
if faces:
    del lines[faces[-1]]
open(sys.argv[2], "w", encoding="utf-8").writelines(lines)
""",
    # swaps the first two texture coordinates
    "swap_uv": """
import sys
lines = open(sys.argv[1], encoding="utf-8").read().splitlines(keepends=True)
uvs = [i for i, line in enumerate(lines) if line.startswith("vt ")]
if len(uvs) >= 2:
    lines[uvs[0]], lines[uvs[1]] = lines[uvs[1]], lines[uvs[0]]
open(sys.argv[2], "w", encoding="utf-8").writelines(lines)
""",
    # a face naming a vertex the file does not have
    "invalid": """
import sys
text = open(sys.argv[1], encoding="utf-8").read()
open(sys.argv[2], "w", encoding="utf-8").write(text + "f 1 2 999999\\n")
""",
    # faithful, but splits every polygon into triangles its own way (a fan from the
    # second corner), renumbers the vertices backwards and starts each face elsewhere
    "retriangulate": """
import sys
lines = open(sys.argv[1], encoding="utf-8").read().splitlines()
v = [ln for ln in lines if ln.startswith("v ")]
n = len(v)
out = []
def corner(c):
    parts = c.split("/")
    parts[0] = str(n + 1 - int(parts[0]))
    return "/".join(parts)
for ln in lines:
    if ln.startswith("v "):
        continue
    if ln.startswith("f "):
        c = [corner(x) for x in ln.split()[1:]]
        c = c[1:] + c[:1]
        out += ["f " + " ".join((c[0], c[i], c[i + 1])) for i in range(1, len(c) - 1)]
    else:
        out.append(ln)
open(sys.argv[2], "w", encoding="utf-8").write("\\n".join(v[::-1] + out) + "\\n")
""",
    "crash": """
import os, signal
os.kill(os.getpid(), signal.SIGSEGV)
""",
    "hang": """
import time
time.sleep(600)
""",
    "silent": """
import sys
""",
}


@pytest.fixture(scope="module")
def scripts(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("faulty")
    for name, text in FAULTY.items():
        (folder / f"{name}.py").write_text(text)
    return folder


# small scenes: shrinking them takes fewer runs
SMALL = dict(max_meshes=2, max_vertices=6, max_faces=4, materials=2, long_names=16)


def fuzzed(scripts, name, tmp_path, examples=10, timeout=30.0):   # long: a busy machine is no hang
    cmd = f"{PY} {scripts / name}.py {{in}} {{out}}"
    return tools.fuzz_exporter(cmd, "obj", "obj", examples=examples, seed=1, timeout=timeout,
                               out=tmp_path / "found", progress=False,
                               strategy=tools.default_scenes("obj", "obj", **SMALL))


def faces_in(obj: Path) -> int:
    return sum(line.startswith("f ") for line in obj.read_text(encoding="utf-8").splitlines())


def test_a_dropped_face_is_a_difference_shrunk_to_a_few_faces(scripts, tmp_path):
    summary = fuzzed(scripts, "drop_face", tmp_path)
    assert not summary.ok
    kinds = set(summary.failures)
    assert kinds <= {"difference:faces", "difference:degenerate-faces"} and kinds
    for kind, folder in summary.reproducers.items():
        folder = Path(folder)
        assert faces_in(folder / "in.obj") <= 3
        assert faces_in(folder / "out.obj") == faces_in(folder / "in.obj") - 1
        report = json.loads((folder / "report.json").read_text())
        assert report["kind"] == kind and "missing" in report["detail"]
        assert report["found_by"].startswith("modelgram fuzz-exporter --from obj --to obj")
        assert (folder / "command.sh").read_text().splitlines()[-1] == report["command"]
        assert "Python" in (folder / "version.txt").read_text()


def test_swapped_uvs_are_a_uv_difference(scripts, tmp_path):
    summary = fuzzed(scripts, "swap_uv", tmp_path, examples=30)
    assert set(summary.failures) == {"difference:uv"}
    folder = Path(summary.reproducers["difference:uv"])
    assert faces_in(folder / "in.obj") <= 2
    assert "uv" in json.loads((folder / "report.json").read_text())["differences"][0]["aspect"]


@pytest.mark.parametrize("name, kind, words", [
    ("invalid", "invalid-output", "OBJ_FACE_INDEX"),
    ("crash", "signal", "SIGSEGV"),
    ("silent", "no-output", "no out.obj"),
])
def test_broken_runs_are_classified_and_shrunk(scripts, tmp_path, name, kind, words):
    summary = fuzzed(scripts, name, tmp_path, examples=5)
    assert set(summary.failures) == {kind}
    folder = Path(summary.reproducers[kind])
    report = json.loads((folder / "report.json").read_text())
    assert words in report["detail"]
    assert report["input"]["meshes"] == 1 and report["input"]["faces"] == 1   # shrunk


def test_a_hang_is_killed_at_the_timeout(scripts, tmp_path):
    summary = fuzzed(scripts, "hang", tmp_path, examples=2, timeout=0.5)
    assert set(summary.failures) == {"hang"}
    report = json.loads((Path(summary.reproducers["hang"]) / "report.json").read_text())
    assert report["seconds"] < 5 and report["input"]["faces"] == 1


def test_a_faithful_copier_passes_100_examples(tmp_path):
    summary = tools.fuzz_exporter("cp {in} {out}", "obj", "obj", examples=100, seed=3,
                                  out=tmp_path / "found", progress=False)
    assert summary.ok, summary.table()
    assert summary.passed >= 100 and not (tmp_path / "found").exists()


def test_reindexing_and_another_triangulation_are_equivalent(scripts, tmp_path):
    strategy = tools.default_scenes("obj", "obj", **{**SMALL, "polygons": 6}, uv_sets=0,
                                    normals=False)
    summary = tools.fuzz_exporter(f"{PY} {scripts / 'retriangulate'}.py {{in}} {{out}}",
                                  "obj", "obj", examples=25, seed=4, out=tmp_path / "found",
                                  progress=False, strategy=strategy)
    assert summary.ok, summary.table()


def test_check_exporter_for_a_users_test(scripts, tmp_path):
    """The Python API: one scene, one verdict."""
    scene = Scene(meshes=[Mesh("tri", np.float32([[0, 0, 0], [1, 0, 0], [0, 1, 0]]),
                               np.int32([[0, 1, 2]]))])
    assert fuzz.check_exporter("cp {in} {out}", "obj", "obj", scene).ok
    outcome = fuzz.check_exporter(f"{PY} {scripts / 'drop_face'}.py {{in}} {{out}}", "obj",
                                  "obj", scene)
    assert outcome.kind == "difference:faces"
    # a looser equivalence: only faces of non-zero area count; the drop is still seen
    outcome = fuzz.check_exporter(f"{PY} {scripts / 'drop_face'}.py {{in}} {{out}}", "obj",
                                  "obj", scene, equivalence="surface")
    assert outcome.kind == "difference:faces"


def test_the_command_line_exits_1_with_a_table_and_0_when_clean(scripts, tmp_path):
    cli = [sys.executable, "-m", "modelgram.runtime.cli"]
    done = subprocess.run([*cli, "fuzz-exporter", "--from", "obj", "--to", "obj", "--cmd",
                           f"{PY} {scripts / 'crash'}.py {{in}} {{out}}", "--examples", "3",
                           "--out", str(tmp_path / "a")], capture_output=True, text=True)
    assert done.returncode == 1, done.stderr
    assert "signal" in done.stdout and "KIND" in done.stdout
    done = subprocess.run([*cli, "fuzz-exporter", "--from", "obj", "--to", "obj", "--cmd",
                           "cp {in} {out}", "--examples", "5", "--json",
                           "--out", str(tmp_path / "b")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["ok"] is True and done.stderr == ""


IMPORTERS = {
    # crashes when the file holds a face of four corners or more, else prints counts
    "reader": """
import sys
text = open(sys.argv[1], encoding="utf-8", errors="replace").read()
faces = [line.split() for line in text.splitlines() if line.startswith("f ")]
if any(len(f) > 4 for f in faces):
    import os, signal
    os.kill(os.getpid(), signal.SIGABRT)
print("Faces:", len(faces) + (len(faces) >= 2))
""",
}


def test_importer_crashes_and_wrong_counts_are_found(tmp_path):
    script = tmp_path / "reader.py"
    script.write_text(IMPORTERS["reader"])
    summary = tools.fuzz_importer(f"{PY} {script} {{in}}", "obj", examples=40, seed=2,
                                  out=tmp_path / "found", counts_pattern=r"^Faces: (?P<faces>\d+)",
                                  progress=False, **{**SMALL, "max_meshes": 1})
    assert {"signal", "counts"} <= set(summary.failures), summary.table()
    report = json.loads((Path(summary.reproducers["counts"]) / "report.json").read_text())
    assert report["ours"]["faces"] == 2 and "faces: tool 3, ours 2" in report["detail"]


def test_a_reader_may_refuse_a_mutated_file_but_not_a_valid_one(tmp_path):
    summary = tools.fuzz_importer("sh -c 'exit 1' {in}", "md2", examples=8, seed=5,
                                  out=tmp_path / "found", mutate=True, progress=False,
                                  **{**SMALL, "max_meshes": 1})
    assert set(summary.failures) == {"exit"}
    report = json.loads((Path(summary.reproducers["exit"]) / "report.json").read_text())
    assert report["valid_input"] is True and report["made"] == "generated"
