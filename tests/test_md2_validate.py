"""md2 validation: every rule of FORMATS.md 1.4/1.5 fires with its code, path and offset;
profiles pick limit tiers; settings ignore, keep, re-rate and cap findings."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

import modelgram
from modelgram.runtime import binary, registry
from modelgram.schemas.md2 import md2

from conftest import GOLDEN, UPDATE_GOLDEN

SPEC = registry.get("md2")
HEADER = {sc.name: 4 * i for i, sc in enumerate(md2.dmdl_t.subcons)}


def patched(data: bytes, **fields) -> bytes:
    out = bytearray(data)
    for name, value in fields.items():
        struct.pack_into("<i", out, HEADER[name], value)
    return bytes(out)


def errors(report):
    return [f for f in report.findings if str(f.severity) == "error"]


def test_corpus_model_is_clean(faerie):
    report = modelgram.validate(faerie)
    assert report.ok and report.findings == [] and report.format == "md2"


def test_broken_corpus_file_matches_its_golden_report(broken_md2):
    report = modelgram.validate(broken_md2).to_json()
    report["file"] = broken_md2.name
    golden = GOLDEN / "md2" / (broken_md2.stem + ".report.json")
    if UPDATE_GOLDEN:
        golden.write_text(json.dumps(report, indent=2) + "\n")
    assert report == json.loads(golden.read_text())


def test_version_other_than_8(faerie):
    report = modelgram.validate(patched(faerie.read_bytes(), version=7))
    [f] = report.findings
    assert (f.code, f.path, f.offset) == ("STRUCT_CONST_MISMATCH", "/version", 4)


def test_wrong_ident_is_one_fatal_finding(faerie):
    report = modelgram.validate(b"IDPX" + faerie.read_bytes()[4:], format="md2")
    [f] = report.findings
    assert (f.code, f.offset, f.path) == ("STRUCT_UNREADABLE", 0, "/ident")


def test_framesize_must_match(faerie):
    report = modelgram.validate(patched(faerie.read_bytes(), framesize=1500))
    [f] = report.findings
    assert (f.code, f.path, f.offset) == ("STRUCT_DERIVED_MISMATCH", "/framesize", 16)
    # and the lie survives a round trip, byte for byte
    data = patched(faerie.read_bytes(), framesize=1500)
    assert SPEC.build(SPEC.parse(data)) == data


def test_triangle_index_out_of_range_has_path_and_offset(faerie):
    data = bytearray(faerie.read_bytes())
    doc = SPEC.parse(bytes(data))
    at = doc["ofs_tris"] + 17 * 12 + 2 * 2           # tris[17].index_xyz[2]
    struct.pack_into("<h", data, at, 366)
    at_st = doc["ofs_tris"] + 3 * 12 + 6 + 1 * 2     # tris[3].index_st[1]
    struct.pack_into("<h", data, at_st, -1)
    report = modelgram.validate(bytes(data))
    got = {(f.code, f.path, f.offset) for f in report.findings}
    assert got == {("MD2_TRIANGLE_XYZ_INDEX", "/tris/17/index_xyz/2", at),
                   ("MD2_TRIANGLE_ST_INDEX", "/tris/3/index_st/1", at_st)}


def test_normal_index_must_be_below_162(faerie):
    data = bytearray(faerie.read_bytes())
    doc = SPEC.parse(bytes(data))
    at = doc["ofs_frames"] + 5 * doc["framesize"] + 40 + 9 * 4 + 3     # frames[5].verts[9]
    data[at] = 162
    [f] = modelgram.validate(bytes(data)).findings
    assert (f.code, f.path, f.offset) == ("MD2_NORMAL_INDEX", "/frames/5/verts/9/lightnormalindex", at)


@pytest.mark.parametrize("words, problem", [
    ([3, 0, 0, 0, 0, 0, 1, 0, 0, 2], "no terminating 0"),
    ([3, 0, 0, 0, 0, 0, 1, 0, 0, 2, 0, 7], "words after"),
    ([5, 0, 0, 0, 0], "needs more words"),
])
def test_glcmd_walk_must_consume_exactly_num_glcmds(words, problem):
    doc = small_doc()
    doc["glcmds"] = np.array(words, "<i4")
    report = modelgram.validate(SPEC.build(doc))
    [f] = report.findings
    assert f.code == "MD2_GLCMD_WALK" and problem in f.message


def test_glcmd_vertex_index_range():
    doc = small_doc()
    doc["glcmds"] = binary.encode_runs(md2.glcmds, [("fan", [(0, 0, 0), (0, 0, 1), (0, 0, 3)])])
    data = SPEC.build(doc)
    [f] = modelgram.validate(data).findings
    assert f.code == "MD2_GLCMD_XYZ_INDEX" and f.path == "/glcmds/9"
    assert f.offset == SPEC.parse(data)["ofs_glcmds"] + 9 * 4


def test_counts_must_be_positive():
    doc = small_doc()
    doc["tris"] = doc["tris"][:0]
    codes = modelgram.validate(SPEC.build(doc)).codes()
    assert "MD2_NO_TRIANGLES" in codes


def test_non_finite_frame_scale():
    doc = small_doc()
    doc["frames"]["scale"][0, 1] = np.inf
    [f] = modelgram.validate(SPEC.build(doc)).findings
    assert (f.code, f.path) == ("MD2_FRAME_SCALE_FINITE", "/frames/0/scale/1")


def test_unterminated_names():
    doc = small_doc()
    doc["frames"]["name"][0] = b"x" * 16
    doc["skins"] = np.array([b"s" * 64], "S64")
    got = {(f.code, f.path) for f in modelgram.validate(SPEC.build(doc)).findings}
    assert got == {("MD2_FRAME_NAME_UNTERMINATED", "/frames/0/name"),
                   ("MD2_SKIN_NAME_UNTERMINATED", "/skins/0")}


@pytest.mark.parametrize("profile, expected", [
    ("default", {"MD2_MAX_SKIN_HEIGHT"}),
    ("engine", {"MD2_MAX_SKIN_HEIGHT"}),
    ("format", set()),
    ("strict", {"MD2_MAX_SKIN_HEIGHT", "MD2_MAX_ST"}),
])
def test_profiles_select_limit_tiers(profile, expected):
    doc = small_doc(skinheight=481, num_st=2049)
    report = modelgram.validate(SPEC.build(doc), profile=profile)
    assert set(report.codes()) == expected


def test_tool_tier_limit_is_a_warning():
    doc = small_doc(num_st=2049)
    report = modelgram.validate(SPEC.build(doc), profile="strict")
    [f] = report.findings
    assert str(f.severity) == "warning" and report.ok


def test_unknown_profile_is_a_modelgram_error():
    with pytest.raises(modelgram.ModelgramError):
        modelgram.validate(SPEC.build(small_doc()), profile="nope")


def test_settings_ignore_only_severity_and_cap(broken_md2):
    full = modelgram.validate(broken_md2)
    assert not full.ok
    ignored = modelgram.validate(broken_md2, ignore=["MD2_TRIANGLE_XYZ_INDEX"])
    assert "MD2_TRIANGLE_XYZ_INDEX" not in ignored.codes()
    only = modelgram.validate(broken_md2, only=["MD2_NO_ST"])
    assert only.codes() == ["MD2_NO_ST"]
    downgraded = modelgram.validate(broken_md2, only=["MD2_NO_ST"], severity={"MD2_NO_ST": "warning"})
    assert downgraded.ok and downgraded.warnings == 1
    capped = modelgram.validate(broken_md2, max_findings=2)
    assert len(capped.findings) == 2 and capped.truncated and capped.total == full.total


def test_a_million_bad_indices_stay_cheap():
    doc = small_doc()
    n = 200_000
    tris = np.zeros(n, doc["tris"].dtype)
    tris["index_xyz"] = 9
    doc["tris"] = tris
    report = modelgram.validate(SPEC.build(doc), max_findings=50, ignore=["MD2_MAX_TRIANGLES"])
    assert len(report.findings) == 50 and report.truncated
    assert report.total >= 3 * n


def test_validate_accepts_a_document():
    doc = small_doc()
    assert modelgram.validate(doc).ok


def small_doc(skinheight=8, num_st=3):
    """A minimal valid md2 (one triangle, one frame), as a document built in Python."""
    frames = np.zeros(1, binary.dtype_of(md2.daliasframe_t, {"num_xyz": 3}))
    frames["scale"] = 1
    frames["name"] = b"frame1"
    frames["verts"]["v"][0] = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    frames["verts"]["lightnormalindex"] = 5
    st = np.zeros(num_st, binary.dtype_of(md2.dstvert_t))
    tris = np.zeros(1, binary.dtype_of(md2.dtriangle_t))
    tris["index_xyz"] = [0, 1, 2]
    tris["index_st"] = [0, 1, 2]
    words = binary.encode_runs(md2.glcmds, [("strip", [(0, 0, 0), (0, 0, 1), (0, 0, 2)])])
    return modelgram.Document("md2", {"skinwidth": 8, "skinheight": skinheight,
                                      "skins": np.zeros(0, "S64"), "st": st, "tris": tris,
                                      "frames": frames, "glcmds": words})


def test_end_offset_past_the_file_is_an_error_and_trailing_bytes_a_warning(faerie):
    data = faerie.read_bytes()
    [f] = modelgram.validate(patched(data, ofs_end=len(data) + 4)).findings
    assert (f.code, str(f.severity), f.path, f.offset) == ("STRUCT_END_PAST_FILE", "error", "/ofs_end", 64)
    codes = modelgram.validate(data + b"\0" * 8).codes()
    assert codes == ["STRUCT_END_MISMATCH", "STRUCT_UNREFERENCED_BYTES"]
    assert SPEC.build(SPEC.parse(data + b"junk")) == data + b"junk"


def test_detection_by_content_first_then_extension(faerie, tmp_path):
    no_ext = tmp_path / "model"
    no_ext.write_bytes(faerie.read_bytes())
    assert modelgram.read(no_ext).format == "md2"
    wrong = tmp_path / "model.md2"
    wrong.write_bytes(b"IDPX" + faerie.read_bytes()[4:])
    [f] = modelgram.validate(wrong).findings
    assert f.code == "STRUCT_UNREADABLE" and f.path == "/ident"
    assert registry.detect(b"IDP2....", "x.bin").id == "md2"


def test_an_unbuildable_document_is_a_finding_not_an_exception():
    doc = small_doc()
    doc["st"] = [[1, 2, 3]]
    [f] = modelgram.validate(doc).findings
    assert (f.code, f.path) == ("DOCUMENT_UNBUILDABLE", "/st")
