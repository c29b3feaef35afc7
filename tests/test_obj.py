"""Wavefront OBJ and MTL: every statement, losslessness, edits, encodings, and each finding with
its line:column."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import modelgram
from modelgram.runtime.document import Document, same_value
from modelgram.runtime.errors import ModelgramError
from conftest import corpus_files

OBJ_FILES = corpus_files("obj", "*.obj")
MTL_FILES = corpus_files("obj", "*.mtl")


def parse(text: str | bytes, fmt: str = "obj"):
    return modelgram.parse(text.encode() if isinstance(text, str) else text, format=fmt)


def canonical(doc) -> bytes:
    return modelgram.dumps(Document(doc.format, doc.data))


def codes(report) -> list[tuple[str, int, int]]:
    return [(f.code, f.line, f.column) for f in report.findings]


def validate(text: str, fmt: str = "obj", **kw):
    return modelgram.validate(text.encode(), format=fmt, **kw)


# -- the corpus ------------------------------------------------------------------------------

@pytest.mark.parametrize("path", OBJ_FILES + MTL_FILES, ids=lambda p: str(p).split("corpus/")[1])
def test_corpus_round_trips_byte_for_byte(path: Path):
    raw = path.read_bytes()
    doc = modelgram.read(path)
    assert modelgram.dumps(doc) == raw


@pytest.mark.parametrize("path", OBJ_FILES + MTL_FILES, ids=lambda p: str(p).split("corpus/")[1])
def test_corpus_written_canonically_reads_back_the_same(path: Path):
    doc = modelgram.read(path)
    again = parse(canonical(doc), doc.format)
    assert same_value(again.data, doc.data)
    assert canonical(again) == canonical(doc)          # canonical style is a fixed point


def test_clean_bulk_lines_never_take_the_per_line_path():
    """The vectorised path is the one a clean file takes (a fallback would be right, but slow)."""
    for path in OBJ_FILES:
        if path.name in ("spider.obj", "blender_282_suzanne.obj", "max2009_blob.obj",
                         "cube_usemtl.obj", "cornell_box.obj", "segment.obj"):
            assert modelgram.read(path).meta["per_line"] == 0, path
    doc = parse("v 1 2 3\nv 1 2 3 # why\nf 1 2 3\nf 1/ 2 3\nf 1 2 3\n")
    assert doc.meta["per_line"] == 2


def test_corpus_is_detected_by_content():
    for path in OBJ_FILES:
        if path.stat().st_size > 40:
            assert modelgram.parse(path.read_bytes(), filename="x.bin").format == "obj", path
    for path in MTL_FILES:
        assert modelgram.parse(path.read_bytes(), filename="x.bin").format == "mtl", path


# -- statements ------------------------------------------------------------------------------

def test_every_vertex_statement_and_arity():
    doc = parse("v 1 2 3\nv 1 2 3 0.5\nv 1 2 3 0.1 0.2 0.3\nv 1 2 3 .1 .2 .3 1\n"
                "vt 0.5\nvt 0.5 0.25\nvt 0.5 0.25 1\nvn 0 0 1\nvp 0.2 0.3\n")
    shapes = [(s["keyword"], s["values"].shape) for s in doc["statements"]]
    assert shapes == [("v", (1, 3)), ("v", (1, 4)), ("v", (1, 6)), ("v", (1, 7)), ("vt", (1, 1)),
                      ("vt", (1, 2)), ("vt", (1, 3)), ("vn", (1, 3)), ("vp", (1, 2))]
    assert doc["statements"][3]["values"][0].tolist() == [1, 2, 3, .1, .2, .3, 1]
    assert validate("v 1 2 3 0.1 0.2 0.3\nv 1 2 3 0.1 0.2 0.3\n").ok


def test_index_forms_and_relative_indices():
    doc = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                "f 1 2 3\nf 1/1 2/2 3/3\nf 1//1 2//1 3//1\nf -3/-3/-1 -2/-2/-1 -1/-1/-1\n"
                "l 1 2 3\nl 1/1 2/2\np 1 2 3\n")
    elements = [(s["keyword"], s["form"], s["sizes"].tolist()) for s in doc["statements"]
                if "index" in s]
    assert elements == [("f", "v", [3]), ("f", "v/vt", [3]), ("f", "v//vn", [3]),
                        ("f", "v/vt/vn", [3]), ("l", "v", [3]), ("l", "v/vt", [2]),
                        ("p", "v", [3])]
    sizes, index = doc.view("faces")
    assert index[-3:].tolist() == [[0, 0, 0], [1, 1, 0], [2, 2, 0]]     # relative resolved
    assert index[6:9, 1].tolist() == [-1, -1, -1]                        # v//vn: no vt
    assert validate("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n").ok


def test_grouping_material_and_other_statements_are_kept():
    text = ("mtllib a.mtl b.mtl\no thing\ng left  arm\ns 1\ns off\nusemtl red wood\n"
            "mg 1 0.5\ncstype bspline\ndeg 3\nend\nvw 0 0 1.0\n# a comment\n")
    doc = parse(text)
    kept = [(s["keyword"], s["args"]) for s in doc["statements"]]
    assert kept == [("mtllib", "a.mtl b.mtl"), ("o", "thing"), ("g", "left  arm"), ("s", "1"),
                    ("s", "off"), ("usemtl", "red wood"), ("mg", "1 0.5"),
                    ("cstype", "bspline"), ("deg", "3"), ("end", ""), ("vw", "0 0 1.0"),
                    ("#", " a comment")]
    report = validate(text)
    assert ("TEXT_UNKNOWN_STATEMENT", 11, 1) in codes(report)
    assert [f.severity.name for f in report.findings if f.code == "TEXT_UNKNOWN_STATEMENT"] == ["INFO"]


def test_lexical_edge_cases_round_trip_exactly():
    cases = [
        b"v 1 2 3\r\nv 4 5 6\r\nf 1 2 -1\r\n",                 # CRLF
        b"v 1 2 3\nv 4 5 6\nv 7 8 9\nf 1 2 3",                   # no final newline
        b"v 1 2 \\\n 3\nv\t4\t5\t6  \n\n\n  v 7 8 9\nf 1 2 \\\r\n 3\n",   # continuation, tabs
        b"\xef\xbb\xbfv 1 2 3\nv 4 5 6\nv 7 8 9\nf 1 2 3\n",     # UTF-8 BOM
        "o caf\u00e9\nv 1 2 3\n".encode("utf-16-le").join([b"\xff\xfe", b""]),
        "o caf\u00e9\nv 1 2 3\n".encode("utf-16-be").join([b"\xfe\xff", b""]),
        b"o \xe9t\xe9\nv 1 2 3\n",                               # Latin-1 bytes pass through
        b"",
        b"\n\n# only a comment",
    ]
    for raw in cases:
        doc = parse(raw)
        assert modelgram.dumps(doc) == raw, raw
    doc = parse(cases[2])
    assert [s["values"].tolist() for s in doc["statements"] if s["keyword"] == "v"] == \
        [[[1, 2, 3], [4, 5, 6], [7, 8, 9]]]
    assert doc["statements"][-1]["index"][:, 0].tolist() == [1, 2, 3]
    utf16 = parse(cases[4])
    assert utf16["statements"][0]["args"] == "caf\u00e9"
    assert modelgram.dumps(Document("obj", utf16.data, {"encoding": "utf-16-le"})) == cases[4]


def test_utf16_corpus_file_reads_like_its_utf8_twin():
    files = {p.name: p for p in OBJ_FILES}
    if "box_UTF16BE.obj" not in files:
        pytest.skip("corpus file missing")
    doc = modelgram.read(files["box_UTF16BE.obj"])
    assert doc.meta["encoding"] == "utf-16-be"
    assert doc.view("positions").shape == (8, 3)
    assert doc.view("faces")[0].tolist() == [4] * 6


def test_numbers_of_every_spelling():
    doc = parse("v 1 2. 3.0\nv +1 -2. .5\nv 1e2 2.e1 3.1E-2\nv nan inf -inf\n")
    values = doc["statements"][0]["values"]
    assert values[:3].tolist() == [[1, 2, 3], [1, -2, .5], [100, 20, 0.031]]
    assert np.isnan(values[3, 0]) and values[3, 1:].tolist() == [np.inf, -np.inf]


# -- edits -----------------------------------------------------------------------------------

BOX = ("# a box\nmtllib box.mtl\n\nv 0 0 0\nv 1.000000 0 0\nv 1 1 0\nv 0 1 0\n\n"
       "vt 0 0\nvt 1 0\n\ng box\nusemtl red\nf 1/1 2/2 3/2\nf 1/1 3/2 4/1\n")


def test_an_edited_row_changes_only_its_line():
    doc = parse(BOX)
    doc["statements"][2]["values"][1, 1] = 0.25
    out = modelgram.dumps(doc).decode()
    changed = [(a, b) for a, b in zip(BOX.splitlines(), out.splitlines()) if a != b]
    assert changed == [("v 1.000000 0 0", "v 1 0.25 0")]
    doc["statements"][-1]["index"][4, 0] = 2
    out = modelgram.dumps(doc).decode()
    assert out.splitlines()[-1] == "f 1/1 2/2 4/1"
    assert sum(a != b for a, b in zip(BOX.splitlines(), out.splitlines())) == 2


def test_inserted_and_removed_statements_keep_the_rest():
    doc = parse(BOX)
    doc["statements"].insert(5, {"keyword": "s", "args": "1"})
    out = modelgram.dumps(doc).decode()
    assert out == BOX.replace("g box\n", "g box\ns 1\n")
    del doc["statements"][5]
    del doc["statements"][0]
    assert modelgram.dumps(doc).decode() == BOX.replace("# a box\n", "")


def test_a_grown_item_is_written_canonically_and_the_rest_kept():
    doc = parse(BOX)
    item = doc["statements"][2]
    item["values"] = np.vstack([item["values"], [[2, 2, 2.5]]])
    out = modelgram.dumps(doc).decode()
    assert "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 2 2.5\n\nvt 0 0" in out
    assert out.startswith("# a box\nmtllib box.mtl\n\n") and out.endswith("f 1/1 3/2 4/1\n")


def test_a_built_document_is_written_canonically():
    doc = Document("obj", {"statements": [
        {"keyword": "o", "args": "tri"},
        {"keyword": "v", "values": np.array([[0, 0, 0], [1, 0, 0], [0.1, 1e-7, -0.0]])},
        {"keyword": "f", "form": "v", "sizes": np.array([3]), "index": np.array(
            [[1, 0, 0], [2, 0, 0], [3, 0, 0]])},
        {"keyword": "l", "form": "v", "sizes": np.array([2]), "index": np.array(
            [[1, 0, 0], [-1, 0, 0]])},
    ]})
    assert modelgram.dumps(doc) == (b"o tri\nv 0 0 0\nv 1 0 0\nv 0.1 0.0000001 -0\n"
                                    b"f 1 2 3\nl 1 -1\n")
    with pytest.raises(ModelgramError, match="sizes add up"):
        modelgram.dumps(Document("obj", {"statements": [
            {"keyword": "f", "form": "v", "sizes": np.array([4]), "index": np.zeros((3, 3))}]}))


def test_json_dump_and_build_are_lossless(tmp_path):
    from modelgram.runtime import jsonio
    raw = "v 1 2 3\r\nv 4 5 6\r\nf 1 2 -1\r\n".encode("utf-16-le")
    doc = parse(b"\xff\xfe" + raw)
    again = jsonio.loads(jsonio.dumps(doc))
    assert modelgram.dumps(again) == b"\xff\xfe" + raw
    again["statements"][0]["values"][0, 0] = 9
    assert modelgram.dumps(again).decode("utf-16").startswith("v 9 2 3\r\nv 4 5 6")


# -- validation: each finding with its line and column -----------------------------------------

VERTS = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


@pytest.mark.parametrize("text, expected", [
    (VERTS + "f 1 2 0\n", [("OBJ_FACE_INDEX_ZERO", 4, 7)]),
    (VERTS + "f 1 2 4\n", [("OBJ_FACE_INDEX", 4, 7)]),
    (VERTS + "f -4 2 3\n", [("OBJ_FACE_INDEX", 4, 3)]),
    ("v 0 0 0\nf -1 -2 1\n" + VERTS, [("OBJ_FACE_INDEX", 2, 6)]),   # relative: defined so far
    (VERTS + "f 1 2\n", [("OBJ_FACE_CORNERS", 4, 1)]),
    (VERTS + "f\n", [("OBJ_FACE_CORNERS", 4, 1)]),
    (VERTS + "l 1\n", [("OBJ_LINE_CORNERS", 4, 1)]),
    (VERTS + "vt 0 0\nf 1/1 2 3\n", [("OBJ_FACE_MIXED_FORMS", 5, 1)]),
    (VERTS + "vn 0 0 1\nl 1//1 2//1\n", [("OBJ_LINE_FORM", 5, 1)]),
    (VERTS + "vt 0 0\np 1/1\n", [("OBJ_POINT_FORM", 5, 1)]),
    (VERTS + "vt 0 0\nf 1/2 2/1 3/1\n", [("OBJ_FACE_INDEX", 5, 3)]),
    (VERTS + "f 1/1 2/1 3/1\n", [("OBJ_FACE_INDEX", 4, 3), ("OBJ_FACE_INDEX", 4, 7),
                                 ("OBJ_FACE_INDEX", 4, 11)]),
    ("v 0 0 0 1 1\n", [("OBJ_V_ARITY", 1, 1)]),
    ("vn 0 1\n", [("OBJ_VN_ARITY", 1, 1)]),
    ("v 0 nan 0\nv inf 0 0\n", [("OBJ_NONFINITE", 1, 1), ("OBJ_NONFINITE", 2, 1)]),
    ("v 0 0 0 1 0 0\nv 0 0 0\n", [("OBJ_SOME_COLORS", 2, 1)]),
    ("v 0 0 0x\n", [("TEXT_NUMBER", 1, 7)]),
    ("v 0 0 3.1+e2\n", [("TEXT_NUMBER", 1, 7)]),
    (VERTS + "f 1/a 2 3\n", [("TEXT_CORNER", 4, 3), ("OBJ_FACE_INDEX_ZERO", 4, 3)]),
    # a lone sign is no number (numpy's integer parsing reads it as 0)
    ("v 0 0 -\n", [("TEXT_NUMBER", 1, 7), ("OBJ_NONFINITE", 1, 1)]),      # read as NaN
    ("v 0 + 0\n", [("TEXT_NUMBER", 1, 5), ("OBJ_NONFINITE", 1, 1)]),
    (VERTS + "f 1 2 -\n", [("TEXT_CORNER", 4, 7), ("OBJ_FACE_INDEX_ZERO", 4, 7)]),
    (VERTS + "vt 0 0\nf 1/1 2/1 3/+\n", [("TEXT_CORNER", 5, 11), ("OBJ_FACE_INDEX_ZERO", 5, 11),
                                         ("OBJ_FACE_MIXED_FORMS", 5, 1)]),
    (VERTS + "f 1 2 +3\nf 1 2 -1\n", []),
    ("s one\n", [("OBJ_ARGUMENTS", 1, 3)]),
    ("lod x\n", [("OBJ_ARGUMENTS", 1, 5)]),
    ("usemtl\n", [("OBJ_ARGUMENTS", 1, 7)]),
    ("v 1 2 3 # trailing comment\nv 4 5 6\nv 7 8 9\nf 1 2 3\n", []),
    ("  v 1 2 3\n\tv 4 5 6\nv 7 8 9\n f 1 2 3\n", []),
])
def test_each_obj_finding_with_its_location(text, expected):
    report = validate(text)
    assert codes(report) == expected
    for f in report.findings:
        assert f.path.startswith("/statements/")


def test_findings_on_a_utf8_line_count_characters():
    report = validate("o caf\u00e9\u00e9\nv 0 0 0\nv \u00e9 0 0\n")
    assert ("TEXT_NUMBER", 3, 3) in codes(report)


@pytest.mark.parametrize("text, expected", [
    ("Kd 1 1 1\nnewmtl a\n", [("MTL_OUTSIDE_MATERIAL", 1, 1)]),
    ("newmtl a\nnewmtl a\n", [("MTL_DUPLICATE_MATERIAL", 2, 1)]),
    ("newmtl a\nillum 12\n", [("MTL_ARGUMENTS", 2, 7)]),
    ("newmtl a\nKd 1 x 1\n", [("MTL_ARGUMENTS", 2, 6)]),
    ("newmtl a\nKd 1 1\n", [("MTL_ARGUMENTS", 2, 4)]),
    ("newmtl a\nNs 1 2\n", [("MTL_ARGUMENTS", 2, 4)]),
    ("newmtl a\nmap_Kd -zz 1 a.png\n", [("MTL_MAP_OPTION", 2, 8)]),
    ("newmtl a\nmap_Kd -s\n", [("MTL_ARGUMENTS", 2, 8), ("MTL_ARGUMENTS", 2, 8)]),
    ("newmtl a\nKd spectral a.rfl 0.5\nKa xyz 1 1 1\nKs 0.5\nd -halo 0.5\nTr 0.1\nPr 0.5\n"
     "map_Kd -o 0.1 0.2 -s 2 2 2 -clamp on -blendu off my file.png\naniso 0.2\n", []),
])
def test_each_mtl_finding_with_its_location(text, expected):
    assert codes(validate(text, "mtl")) == expected


def test_map_arguments_are_read_like_ufbx():
    from modelgram.runtime.lines import read_args
    from modelgram.schemas.obj import mtl
    stmt = mtl.grammar.by_keyword["map_Kd"]
    value, problems = read_args(mtl.grammar, stmt, "-o 0.1 0.2 -clamp on -bm 2 my texture.png")
    assert value == {"options": {"-o": ["0.1", "0.2"], "-clamp": ["on"], "-bm": ["2"]},
                     "file": "my texture.png"} and not problems
    value, _ = read_args(mtl.grammar, stmt, "bumpmap2.jpg -bm 1.5")
    assert value == {"options": {"-bm": ["1.5"]}, "file": "bumpmap2.jpg"}


def test_files_beside_the_obj_are_checked(tmp_path):
    (tmp_path / "lib one.mtl").write_text("newmtl red\nKd 1 0 0\nmap_Kd red.png\n"
                                          "newmtl blue\nmap_Kd -s 2 2 blue tex.png\n")
    (tmp_path / "blue tex.png").write_bytes(b"png")
    (tmp_path / "m.obj").write_text("mtllib lib one.mtl\nmtllib gone.mtl\n" + VERTS +
                                    "usemtl red\nf 1 2 3\nusemtl green\nf 1 2 3\n")
    report = modelgram.validate(tmp_path / "m.obj")
    assert codes(report) == [("OBJ_MTLLIB_FILE", 2, 1)]
    (tmp_path / "m.obj").write_text("mtllib lib one.mtl\n" + VERTS +
                                    "usemtl red\nf 1 2 3\nusemtl green\nf 1 2 3\n")
    assert codes(modelgram.validate(tmp_path / "m.obj")) == [("OBJ_USEMTL_UNKNOWN", 7, 1)]
    assert codes(modelgram.validate(tmp_path / "lib one.mtl")) == [("MTL_TEXTURE_FILE", 3, 1)]
    # from bytes there is no folder to look in: nothing to report
    assert validate((tmp_path / "m.obj").read_text()).ok
    (tmp_path / "lib.mtl").mkdir()                   # there, but not a readable file
    (tmp_path / "m.obj").write_text("mtllib lib.mtl\n" + VERTS + "f 1 2 3\n")
    report = modelgram.validate(tmp_path / "m.obj")
    assert codes(report) == [("OBJ_MTLLIB_FILE", 1, 1)] and "directory" in report.findings[0].message


def test_findings_are_capped_and_counted():
    text = VERTS + "f 1 2 9\n" * 5000
    report = validate(text, max_findings=10)
    assert len(report.findings) == 10 and report.truncated and report.total == 5000


def test_corpus_broken_files_report_findings():
    broken = [p for p in OBJ_FILES if "broken" in p.parts and p.stat().st_size]
    assert broken
    for path in broken:
        assert not modelgram.validate(path).ok, path
