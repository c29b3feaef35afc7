"""Writing COLLADA 1.5.0 on request (`save(..., version="1.5")`, `convert --format-version
1.5`; schemas/collada/write.py, `as_version`): valid against the official 1.5 XSD, clean in
DAEValidator, loaded by assimp, read back by us to the scene written."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import modelgram
from modelgram.runtime.errors import ModelgramError
from modelgram.schemas.collada.collada import NS_150

from conftest import CORPUS
import test_collada_write
from test_collada_write import _scene

XSD_15 = "/usr/lib/opencollada/collada_schema_1_5.xsd"


@pytest.fixture()
def written(tmp_path):
    scene = _scene()
    out = tmp_path / "model.dae"
    (tmp_path / "paint.png").write_bytes(b"\x89PNG\r\n\x1a\n")      # the texture beside it
    modelgram.save(scene, out, version="1.5")
    return scene, out


def test_written_15_validates_clean_against_the_official_15_schema(written):
    from lxml import etree
    from pathlib import Path
    _, out = written
    if not Path(XSD_15).is_file():
        pytest.skip("the official 1.5 XSD (Debian opencollada-tools) is not installed")
    report = modelgram.validate(out)
    assert report.ok and not report.findings, report.to_text()
    # the same verdict from lxml with the XSD itself (its imports as modelgram resolves them)
    from modelgram.runtime.rules.schema import find_schema
    from modelgram.schemas.collada.collada import SCHEMAS
    schema, where = find_schema(SCHEMAS, NS_150)
    assert str(where) == XSD_15
    assert schema.validate(etree.parse(str(out))), schema.error_log


def test_written_15_spells_15(written):
    _, out = written
    doc = modelgram.read(out)
    assert doc.meta["namespace"] == NS_150 and doc.data["@version"] == "1.5.0"
    image = doc.data["library_images"][0]["image"][0]
    assert image["init_from"][0]["ref"][0]["#text"] == "paint.png"
    text = out.read_text()
    assert "<surface" not in text and "<sampler2D" not in text


def test_written_15_reads_back(written):
    scene, out = written
    back = modelgram.load(out)
    assert back.metadata["collada_version"] == "1.5.0"
    assert [m.name for m in back.meshes] == [m.name for m in scene.meshes]
    for a, b in zip(scene.meshes, back.meshes):
        assert b.primitive == a.primitive
        np.testing.assert_array_equal(b.positions.astype(np.float32), a.positions)
        np.testing.assert_array_equal(b.corners()[1], a.corners()[1])
    assert [m.name for m in back.materials] == [m.name for m in scene.materials]
    texture = back.materials[2].textures[0]
    assert (texture.path, texture.options["resolved"]) == ("paint.png", True)
    assert [n.name for n in back.nodes] == [n.name for n in scene.nodes]
    for a, b in zip(scene.nodes, back.nodes):
        np.testing.assert_allclose(b.transform, a.transform, atol=0)


def test_assimp_loads_written_15(written):
    test_collada_write.test_assimp_loads_what_we_wrote(written)


def test_daevalidator_finds_nothing_in_15(written):
    from test_collada_rules import daevalidator
    _, out = written
    assert daevalidator(out) == set()


def test_convert_format_version_15(tmp_path):
    out = tmp_path / "spider.dae"
    run = subprocess.run([sys.executable, "-m", "modelgram.runtime.cli", "convert",
                          str(CORPUS / "obj" / "assimp" / "spider.obj"), str(out),
                          "--format-version", "1.5", "-q"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert modelgram.read(out).meta["namespace"] == NS_150
    report = modelgram.validate(out)
    assert not [f for f in report.findings if f.code != "COLLADA_FILE_MISSING"], \
        report.to_text()
    default = tmp_path / "default.dae"
    modelgram.save(modelgram.load(out), default)             # 1.4.1 unless asked
    assert modelgram.read(default).data["@version"] == "1.4.1"


def test_versions_not_written_are_refused(tmp_path):
    scene = _scene()
    with pytest.raises(ModelgramError, match="1.4.1"):
        modelgram.save(scene, tmp_path / "x.dae", version="1.3")
    with pytest.raises(ModelgramError, match="written in one version"):
        modelgram.convert(CORPUS / "obj" / "assimp" / "spider.obj", tmp_path / "x.obj",
                          version="1.5")
    with pytest.raises(ModelgramError, match="written in one version"):
        modelgram.save(scene, tmp_path / "x.obj", version="1.5")
