"""The bundled example that `make demo` generates is a valid, well-formed model."""

import runpy

import numpy as np

import modelgram
from conftest import REPO


def test_example_model(tmp_path):
    out = tmp_path / "blob.md2"
    runpy.run_path(str(REPO / "examples" / "make_example.py"), run_name="example")["main"]([str(out)])
    assert modelgram.validate(out, profile="strict").findings == []
    scene = modelgram.load(out)
    mesh = scene.meshes[0]
    p, f = mesh.positions, mesh.faces
    normal = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    assert np.all((normal * p[f].mean(axis=1)).sum(axis=1) > 0)     # every front faces out
    assert [a.name for a in scene.animations] == ["stand", "pulse", "squash"]
    assert len(mesh.morph_targets) == 20
