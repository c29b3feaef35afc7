"""The proof campaigns' pieces (fuzz/findings/run.sh): the example scripts that drive
pycollada's and trimesh's writers run as `fuzz-exporter` commands, and names our COLLADA
writer shows other readers (an xs:NCName: "0" is written name="_0") are not differences."""

from __future__ import annotations

import importlib.util
import shlex
import sys
from pathlib import Path

import numpy as np
import pytest

from modelgram import fuzz
from modelgram.fuzz.equivalence import declare, differences
from modelgram.runtime.scene import Material, Mesh, Scene

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _triangle(material: str) -> Scene:
    mesh = Mesh("tri", np.float32([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.int32([[0, 1, 2]]))
    mesh.material = 0
    return Scene(meshes=[mesh], materials=[Material(material)])


def test_a_material_under_the_name_our_collada_writer_showed_is_the_same():
    reference, result = _triangle("0"), _triangle("_0")
    assert differences(reference, result, declare(reference, "collada", "obj")) == []
    # from OBJ, whose writer keeps the name as it is, the renaming is a difference
    found = differences(reference, result, declare(reference, "obj", "obj"))
    assert found and found[0][0] == "materials"


def _script(name: str) -> str:
    return f"{shlex.quote(sys.executable)} {shlex.quote(str(EXAMPLES / name))} {{in}} {{out}}"


@pytest.mark.skipif(importlib.util.find_spec("collada") is None, reason="pycollada missing")
def test_pycollada_roundtrip_script_passes_one_triangle(tmp_path):
    outcome = fuzz.check_exporter(_script("pycollada_roundtrip.py"), "collada", "collada",
                                  _triangle("red"), folder=tmp_path)
    assert outcome.ok, outcome.detail


@pytest.mark.skipif(importlib.util.find_spec("trimesh") is None, reason="trimesh missing")
def test_trimesh_export_script_passes_one_triangle(tmp_path):
    outcome = fuzz.check_exporter(_script("trimesh_export.py"), "obj", "obj",
                                  _triangle("red"), folder=tmp_path)
    assert outcome.ok, outcome.detail


def test_a_python_wrapper_passing_on_its_childs_signal_is_a_crash(tmp_path):
    """cmeel's `assimp` is a Python script exiting with its child's -6: status 250."""
    from modelgram.fuzz.tools import run_command
    run = run_command(f"{shlex.quote(sys.executable)} -S -c 'import sys; sys.exit(-6)'",
                      tmp_path, 30)
    assert run.returncode == 250 and run.signal == "SIGABRT"


def test_a_bent_quad_triangulated_along_either_diagonal_is_the_same():
    """A non-planar quad (a saddle) has no one area: trimesh's triangulation along the other
    diagonal than ours is no difference (trimesh-export-obj-collada's false positive)."""
    saddle = np.float32([[1, 0, 0], [0, 1, 1], [-1, 0, 0], [0, -1, 1]])
    reference = Scene(meshes=[Mesh("quad", saddle, np.int32([[0, 1, 2, 3]]))])
    for tris in ([[0, 1, 2], [0, 2, 3]], [[1, 2, 3], [1, 3, 0]]):
        result = Scene(meshes=[Mesh("quad", saddle, np.int32(tris))])
        assert differences(reference, result, declare(reference, "obj", "obj")) == []
    # but not a triangle short
    result = Scene(meshes=[Mesh("quad", saddle, np.int32([[1, 2, 3]]))])
    assert differences(reference, result, declare(reference, "obj", "obj"))
