"""The text engine on md5mesh: lossless round trips, edits that touch only what changed,
canonical writing, and errors/findings with line:column."""

from __future__ import annotations

import difflib

import numpy as np
import pytest

import modelgram
from modelgram.runtime import registry
from modelgram.runtime.errors import ParseError

from conftest import corpus_files

SPEC = registry.get("md5mesh")
FILES = [p for p in corpus_files("md5", "*.md5mesh") if p.stat().st_size]


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_every_corpus_mesh_round_trips_byte_exact(path):
    data = path.read_bytes()
    assert SPEC.build(SPEC.parse(data)) == data


def test_corpus_is_present():
    if not FILES:
        pytest.skip("shared corpus not found")
    assert len(FILES) >= 6


def _diff(a: bytes, b: bytes) -> list[str]:
    return [line for line in difflib.unified_diff(a.decode("latin-1").splitlines(),
                                                  b.decode("latin-1").splitlines(), n=0, lineterm="")
            if line[:1] in "+-" and line[:3] not in ("+++", "---")]


def test_an_edit_changes_only_its_own_line(faerie_free_bob):
    data = faerie_free_bob.read_bytes()
    doc = SPEC.parse(data)
    doc["meshes"][0]["verts"]["st"][3, 0] = 0.25
    doc["meshes"][1]["shader"] = "new.png"
    assert _diff(data, SPEC.build(doc)) == [
        "-\tvert 3 ( 0.394531 0.449219 ) 4 2", "+\tvert 3 ( 0.25 0.449219 ) 4 2",
        '-\tshader "guard1_face.png"', '+\tshader "new.png"']


def test_a_document_without_source_is_written_canonically(faerie_free_bob):
    doc = SPEC.parse(faerie_free_bob.read_bytes())
    fresh = modelgram.Document("md5mesh", doc.data)
    text = SPEC.build(fresh)
    assert text.startswith(b'MD5Version 10\ncommandline ""\n\nnumJoints 33\nnumMeshes 6\n\njoints {\n'
                           b'\t"origin" -1 ( -0 0.01643 -0.006044 ) ( 0.707107 0 0.707107 )\n')
    again = SPEC.parse(text)
    assert again == doc
    assert SPEC.build(again) == text


def test_removed_rows_update_the_declared_count(faerie_free_bob):
    doc = SPEC.parse(faerie_free_bob.read_bytes())
    mesh = doc["meshes"][2]
    mesh["tris"] = mesh["tris"][:5]
    back = SPEC.parse(SPEC.build(doc))
    assert back["meshes"][2]["num_tris"] == 5 and len(back["meshes"][2]["tris"]) == 5
    assert back.meta["findings"] == []


def test_broken_corpus_files_name_their_line(md5_broken):
    bad_joint = modelgram.validate(md5_broken / "InvalidBoneIndex.md5mesh")
    assert {(f.code, f.line) for f in bad_joint.findings} == {
        ("MD5_WEIGHT_JOINT_INDEX", 23), ("MD5_WEIGHT_JOINT_INDEX", 24), ("MD5_WEIGHT_JOINT_INDEX", 25)}
    tri = modelgram.validate(md5_broken / "OverflowingTriangleIndex.md5mesh")
    assert [(f.code, f.line, f.path) for f in tri.findings] == [
        ("MD5_TRI_NUMBER", 18, "/meshes/0/tris/0/index")]
    vert = modelgram.validate(md5_broken / "OverflowingVertexIndex.md5mesh")
    assert [(f.code, f.line) for f in vert.findings] == [("MD5_VERT_NUMBER", 15)]
    empty = modelgram.validate(md5_broken / "empty.md5mesh")
    assert [(f.code, f.line, f.column) for f in empty.findings] == [("STRUCT_UNREADABLE", 1, 1)]


def test_a_lying_count_is_a_finding_at_its_token():
    text = (b'MD5Version 10\ncommandline ""\nnumJoints 2\nnumMeshes 0\n'
            b'joints {\n\t"origin" -1 ( 0 0 0 ) ( 0 0 0 )\n}\n')
    [f] = modelgram.validate(text, format="md5mesh").findings
    assert (f.code, f.path, f.line, f.column) == ("STRUCT_DERIVED_MISMATCH", "/num_joints", 3, 11)


@pytest.mark.parametrize("text, line, column, path", [
    (b'MD5Version 10\ncommandline ""\nnumJoints 1\nnumMeshes 0\njoints {\n"a" -1 ( 0 0 ) ( 0 0 0 )\n}\n',
     6, 16, "/joints/0"),
    (b'MD5Version 10\ncommandline ""\nnumJoints x\n', 3, 11, "/num_joints"),
    (b'MD5Version 10\ncommandline ""\nnumJoints 1\nnumMeshes 0\njoints {\n"a" -1 ( 0 0 z ) ( 0 0 0 )\n}\n',
     6, 14, "/joints/0"),
    (b'MD5Version 10\ncommandline unquoted\n', 2, 13, "/commandline"),
    (b'MD5Version 10\ncommandline ""\nnumJoints 1\nnumMeshes 0\njoints {\n"a" -1 ( 0 0 0 ) ( 0 0 0 )\n',
     7, 1, "/joints"),
])
def test_malformed_text_is_a_parse_error_with_line_and_column(text, line, column, path):
    with pytest.raises(ParseError) as e:
        SPEC.parse(text)
    assert (e.value.line, e.value.column, e.value.path) == (line, column, path)


def test_every_truncation_is_a_clean_error_or_a_document(faerie_free_bob):
    data = faerie_free_bob.read_bytes()[:3000]
    for cut in range(0, len(data), 7):
        try:
            SPEC.parse(data[:cut])
        except ParseError as e:
            assert e.line is not None and e.column is not None
        report = modelgram.validate(data[:cut], format="md5mesh")
        assert report.total >= 0


@pytest.fixture
def faerie_free_bob():
    from conftest import require_corpus
    return require_corpus("md5") / "katsbits_bob" / "Bob.md5mesh"


@pytest.fixture
def md5_broken():
    from conftest import require_corpus
    return require_corpus("md5") / "assimp" / "broken"


ALL_MD5 = [p for ext in ("*.md5anim", "*.md5camera") for p in corpus_files("md5", ext)]


@pytest.mark.parametrize("path", ALL_MD5, ids=lambda p: p.name)
def test_anim_and_camera_files_round_trip_and_are_detected_by_content(path, tmp_path):
    data = path.read_bytes()
    doc = modelgram.parse(data)                      # no file name: content alone decides
    assert doc.format == path.suffix[1:]
    assert doc.spec.build(doc) == data


def test_anim_frames_are_numpy_arrays_of_the_declared_width():
    from conftest import require_corpus
    doc = modelgram.read(require_corpus("md5") / "katsbits_bob" / "Bob.md5anim")
    assert doc["num_frames"] == len(doc["frames"]) == 140
    assert {len(f["values"]) for f in doc["frames"]} == {doc["num_animated_components"]}
    assert doc["frames"][0]["values"].dtype == np.float64
    assert doc["hierarchy"]["parent"][0] == -1 and modelgram.validate(doc).ok


def test_camera_cut_past_the_last_frame_names_its_line(md5_broken):
    [f] = modelgram.validate(md5_broken / "InvalidCameraCut.md5camera").findings
    assert (f.code, f.path, f.line) == ("MD5CAMERA_CUT_FRAME", "/cuts/0/frame", 9)


def test_a_parent_after_its_child_is_reported():
    text = (b'MD5Version 10\ncommandline ""\nnumJoints 2\nnumMeshes 0\njoints {\n'
            b'"a" 1 ( 0 0 0 ) ( 0 0 0 )\n"b" -1 ( 0 0 0 ) ( 0 0 0 )\n}\n')
    [f] = modelgram.validate(text, format="md5mesh").findings
    assert (f.code, f.path, f.line) == ("MD5_JOINT_PARENT", "/joints/0/parent", 6)


def test_a_lying_count_round_trips_until_its_records_change():
    text = (b'MD5Version 10\ncommandline ""\nnumJoints 2\nnumMeshes 0\n'
            b'joints {\n\t"origin" -1 ( 0 0 0 ) ( 0 0 0 )\n}\n')
    doc = SPEC.parse(text)
    assert SPEC.build(doc) == text
    doc["joints"] = np.concatenate([doc["joints"], doc["joints"]])
    assert b"numJoints 2\n" in SPEC.build(doc) and SPEC.parse(SPEC.build(doc)).meta["findings"] == []
    doc["joints"] = doc["joints"][:1]            # back as parsed: the file as it was
    assert SPEC.build(doc) == text
    fresh = modelgram.Document("md5mesh", doc.data)  # no source: counts are derived
    assert b"numJoints 1\n" in SPEC.build(fresh)


def test_a_removed_mesh_or_optional_field_does_not_come_back(faerie_free_bob):
    """Source gaps are copied only next to the piece they preceded: text of what was deleted
    (the last mesh, an optional `name`) never reappears (it once did, with a lying count)."""
    data = faerie_free_bob.read_bytes()
    doc = SPEC.parse(data)
    doc["meshes"] = doc["meshes"][:1]
    out = SPEC.build(doc)
    again = SPEC.parse(out)
    assert len(again["meshes"]) == again["num_meshes"] == 1
    assert again == doc
