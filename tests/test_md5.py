"""md5 validation: every rule of md5mesh, md5anim and md5camera broken alone in a small text
(the finding's code, JSON pointer and line), the corpus (clean files stay clean, broken ones
name their line, where assimp 5.2 crashes on two), the findings cap, and the animation against
its mesh (check_anim_against_mesh)."""

from __future__ import annotations

import pytest

import modelgram
from modelgram.runtime import registry
from modelgram.runtime.catalogue import Severity, all_codes, code
from modelgram.runtime.document import same_value
from modelgram.runtime.errors import ModelgramError
from modelgram.schemas.md5.links import check_anim_against_mesh
from modelgram.schemas.md5.scene import to_scene

from conftest import corpus_files, require_corpus

MESH, ANIM, CAMERA = (registry.get(k) for k in ("md5mesh", "md5anim", "md5camera"))

MESH_TEXT = """MD5Version 10
commandline ""

numJoints 2
numMeshes 1

joints {
\t"root" -1 ( 0 0 0 ) ( 0 0 0 )
\t"arm" 0 ( 1 0 0 ) ( 0 0 0.707107 )
}

mesh {
\tshader "skin.tga"

\tnumverts 3
\tvert 0 ( 0 0 ) 0 1
\tvert 1 ( 1 0 ) 1 2
\tvert 2 ( 0 1 ) 3 1

\tnumtris 1
\ttri 0 0 2 1

\tnumweights 4
\tweight 0 0 1 ( 0 0 0 )
\tweight 1 0 0.5 ( 1 0 0 )
\tweight 2 1 0.5 ( 0 0 0 )
\tweight 3 1 1 ( 0 1 0 )
}
"""

ANIM_TEXT = """MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 4

hierarchy {
\t"root" -1 7 0
\t"arm" 0 8 3
}

bounds {
\t( -1 -1 -1 ) ( 1 1 1 )
\t( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
\t( 0 0 0 ) ( 0 0 0 )
\t( 1 0 0 ) ( 0 0 0 )
}

frame 0 {
\t0 0 0 0
}

frame 1 {
\t1 2 3 0.5
}
"""

CAMERA_TEXT = """MD5Version 10
commandline ""

numFrames 4
frameRate 24
numCuts 2

cuts {
\t1
\t3
}

camera {
\t( 0 0 0 ) ( 0 0 0 ) 90
\t( 1 0 0 ) ( 0 0 0 ) 90
\t( 2 0 0 ) ( 0 0 0.382683 ) 80
\t( 3 0 0 ) ( 0 0 0.382683 ) 80
}
"""


def edit(text: str, lines: dict[int, str]) -> bytes:
    """The text with its 1-based lines replaced (the line count stays, so lines keep numbers)."""
    out = text.split("\n")
    for number, line in lines.items():
        out[number - 1] = line
    return "\n".join(out).encode("latin-1")


def findings(data: bytes, fmt: str) -> set[tuple[str, int, str]]:
    report = modelgram.validate(data, format=fmt)
    return {(f.code, f.line, f.path) for f in report.findings}


@pytest.mark.parametrize("text, fmt", [(MESH_TEXT, "md5mesh"), (ANIM_TEXT, "md5anim"),
                                       (CAMERA_TEXT, "md5camera")])
def test_the_base_texts_are_clean(text, fmt):
    assert modelgram.validate(text.encode(), format=fmt).findings == []


# -- md5mesh -------------------------------------------------------------------------------------

@pytest.mark.parametrize("lines, expected", [
    ({9: '\t"arm" 0 ( 1 0 0 ) ( 0.8 0.8 0 )'},
     {("MD5_JOINT_QUATERNION", 9, "/joints/1/orientation")}),
    ({18: "\tvert 2 ( 0 1 ) 3 2"},
     {("MD5_VERTEX_WEIGHT_RANGE", 18, "/meshes/0/verts/2/start_weight")}),
    ({18: "\tvert 2 ( 0 1 ) -1 1"},
     {("MD5_VERTEX_WEIGHT_INDEX", 18, "/meshes/0/verts/2/start_weight")}),
    ({18: "\tvert 2 ( 0 1 ) 4 1"},
     {("MD5_VERTEX_WEIGHT_INDEX", 18, "/meshes/0/verts/2/start_weight")}),
    ({18: "\tvert 2 ( 0 1 ) 3 0"},
     {("MD5_VERTEX_NO_WEIGHTS", 18, "/meshes/0/verts/2/count_weight")}),
    ({25: "\tweight 1 0 0.4 ( 1 0 0 )"},
     {("MD5_WEIGHT_BIAS_SUM", 17, "/meshes/0/verts/1")}),
    ({25: "\tweight 1 0 -0.5 ( 1 0 0 )", 26: "\tweight 2 1 1.5 ( 0 0 0 )"},
     {("MD5_WEIGHT_BIAS_NEGATIVE", 25, "/meshes/0/weights/1/bias")}),
    ({25: "\tweight 1 0 0 ( 1 0 0 )", 26: "\tweight 2 1 1 ( 0 0 0 )"},
     {("MD5_WEIGHT_BIAS_ZERO", 25, "/meshes/0/weights/1/bias")}),
    ({25: "\tweight 1 0 0.5004 ( 1 0 0 )"}, set()),            # within the 1e-3 tolerance
    ({9: '\t"arm" 0 ( 1 0 0 ) ( 0.7071068 0.7071068 0 )'}, set()),   # six-decimal rounding
])
def test_each_mesh_rule_alone(lines, expected):
    assert findings(edit(MESH_TEXT, lines), "md5mesh") == expected


def test_mesh_finding_severities_and_messages():
    report = modelgram.validate(edit(MESH_TEXT, {18: "\tvert 2 ( 0 1 ) 3 2",
                                                 25: "\tweight 1 0 0 ( 1 0 0 )"}), format="md5mesh")
    by_code = {f.code: f for f in report.findings}
    assert by_code["MD5_VERTEX_WEIGHT_RANGE"].severity == Severity.ERROR
    assert by_code["MD5_VERTEX_WEIGHT_RANGE"].message == (
        "meshes.0.verts.2.start_weight is 3 and the record reads 2 weights, up to 4: past the "
        "last of meshes.0.weights = 4")
    assert by_code["MD5_WEIGHT_BIAS_SUM"].severity == Severity.WARNING
    assert by_code["MD5_WEIGHT_BIAS_SUM"].message.startswith("the weights of meshes.0.verts.1 sum to 0.5,")
    assert by_code["MD5_WEIGHT_BIAS_ZERO"].severity == Severity.INFO
    assert report.ok is False and report.errors == 1 and report.warnings == 1


def test_bias_sums_are_capped_but_all_counted():
    """10 000 vertices with a bad blend: the report lists the cap and counts the rest."""
    n = 10_000
    head = (f'MD5Version 10\ncommandline ""\nnumJoints 1\nnumMeshes 1\njoints {{\n'
            f'"root" -1 ( 0 0 0 ) ( 0 0 0 )\n}}\nmesh {{\nshader ""\nnumverts {n}\n')
    verts = "".join(f"vert {i} ( 0 0 ) {i} 1\n" for i in range(n))
    weights = "".join(f"weight {i} 0 0.5 ( 0 0 0 )\n" for i in range(n))
    text = (head + verts + "numtris 0\n" + f"numweights {n}\n" + weights + "}\n").encode()
    report = modelgram.validate(text, format="md5mesh", max_findings=5)
    assert [f.code for f in report.findings] == ["MD5_WEIGHT_BIAS_SUM"] * 5
    assert report.total == n and report.truncated


# -- md5anim -------------------------------------------------------------------------------------

TWELVE = "\t" + " ".join(["0"] * 13)


@pytest.mark.parametrize("lines, expected", [
    ({6: "frameRate 0"}, {("MD5ANIM_FRAME_RATE", 6, "/frame_rate")}),
    ({7: "numAnimatedComponents 13", 25: TWELVE, 29: TWELVE},
     {("MD5ANIM_COMPONENT_COUNT", 7, "/num_animated_components")}),
    ({11: '\t"arm" -1 8 3'}, {("MD5ANIM_ROOT", 11, "/hierarchy/1/parent")}),
    ({11: '\t"arm" 0 24 3'}, {("MD5ANIM_COMPONENT_RANGE", 11, "/hierarchy/1/start_index")}),
    ({11: '\t"arm" 0 8 -1'}, {("MD5ANIM_START_INDEX", 11, "/hierarchy/1/start_index")}),
    ({11: '\t"arm" 0 0 4'}, {("MD5ANIM_START_INDEX", 11, "/hierarchy/1/start_index")}),
    ({7: "numAnimatedComponents 0", 10: '\t"root" -1 0 0', 11: '\t"arm" 0 0 0', 25: "", 29: ""},
     set()),                                   # nothing animated: startIndex 0 is fine
    ({11: '\t"arm" 0 72 3'}, {("MD5ANIM_JOINT_FLAGS", 11, "/hierarchy/1/flags")}),
    ({16: ""}, {("MD5ANIM_BOUNDS_COUNT", 17, "/bounds")}),
    ({21: "\t( 1 0 0 ) ( 0 0 0 ) ( 0 0 0 ) ( 0 0 0 )"},
     {("MD5ANIM_BASEFRAME_COUNT", 21, "/baseframe")}),
    ({21: "\t( 1 0 0 ) ( 1 0.5 0 )"},
     {("MD5ANIM_BASEFRAME_QUATERNION", 21, "/baseframe/1/orientation")}),
    ({28: "frame 2 {"}, {("MD5ANIM_FRAME_NUMBER", 28, "/frames/1/index")}),
    ({29: "\t1 2 3"}, {("MD5ANIM_FRAME_LENGTH", 29, "/frames/1/values")}),
    ({11: '\t"arm" 1 8 3'}, {("MD5ANIM_PARENT_INDEX", 11, "/hierarchy/1/parent")}),
])
def test_each_anim_rule_alone(lines, expected):
    assert findings(edit(ANIM_TEXT, lines), "md5anim") == expected


def test_anim_frames_and_counts_have_their_messages():
    report = modelgram.validate(edit(ANIM_TEXT, {11: '\t"arm" 0 56 3', 29: "\t1 2 3"}),
                                format="md5anim")
    messages = {f.code: f.message for f in report.findings}
    assert messages == {
        "MD5ANIM_COMPONENT_RANGE": "hierarchy.1.start_index is 3 and the record reads 3 animated "
                                   "components, up to 5: past the last of "
                                   "num_animated_components = 4",
        "MD5ANIM_FRAME_LENGTH": "frames.1.values holds 3 values, but num_animated_components is 4"}


# -- md5camera -----------------------------------------------------------------------------------

@pytest.mark.parametrize("lines, expected", [
    ({5: "frameRate 0"}, {("MD5CAMERA_FRAME_RATE", 5, "/frame_rate")}),
    ({9: "\t0"}, {("MD5CAMERA_CUT_FRAME", 9, "/cuts/0/frame")}),
    ({10: "\t4"}, {("MD5CAMERA_CUT_FRAME", 10, "/cuts/1/frame")}),
    ({10: "\t1"}, {("MD5CAMERA_CUT_ORDER", 10, "/cuts/1/frame")}),
    ({16: "\t( 2 0 0 ) ( 0.9 0.9 0 ) 80"}, {("MD5CAMERA_QUATERNION", 16, "/camera/2/orientation")}),
])
def test_each_camera_rule_alone(lines, expected):
    assert findings(edit(CAMERA_TEXT, lines), "md5camera") == expected


def test_a_cut_message_names_the_range():
    [f] = modelgram.validate(edit(CAMERA_TEXT, {10: "\t4"}), format="md5camera").findings
    assert f.message == "cuts.1.frame is 4, outside 1 .. num_frames - 1 = 3 (camera frame)"


# -- documents built in Python -------------------------------------------------------------------

def test_a_document_typed_in_python_is_located_through_its_canonical_text():
    doc = MESH.parse(MESH_TEXT.encode())
    fresh = modelgram.Document("md5mesh", doc.data)
    fresh["meshes"][0]["weights"]["bias"][1] = 0.25
    [f] = modelgram.validate(fresh).findings
    assert (f.code, f.path, f.line) == ("MD5_WEIGHT_BIAS_SUM", "/meshes/0/verts/1", 17)


# -- the corpus ----------------------------------------------------------------------------------

CLEAN = [p for ext in ("*.md5mesh", "*.md5anim", "*.md5camera") for p in corpus_files("md5", ext)
         if "broken" not in p.parts]


@pytest.mark.parametrize("path", CLEAN, ids=lambda p: p.name)
def test_corpus_files_have_no_errors_or_warnings(path):
    report = modelgram.validate(path)
    assert report.errors == 0 and report.warnings == 0, report.to_text()
    # rifle_view's first mesh has 232 weights of bias 0 beside a weight of 1: info only
    assert {f.code for f in report.findings} <= {"MD5_WEIGHT_BIAS_ZERO"}


def test_rifle_zero_biases_are_info():
    path = require_corpus("md5") / "unvanquished" / "rifle" / "rifle_view.md5mesh"
    report = modelgram.validate(path, max_findings=10_000)
    assert len(report.findings) == 232 and report.ok
    assert report.findings[0].line == 12008 and report.findings[0].path == "/meshes/0/weights/57/bias"


BROKEN = {
    # file: the finding that names the offending line (assimp 5.2: see spec_notes/md5.md)
    "InvalidBoneIndex.md5mesh": ("MD5_WEIGHT_JOINT_INDEX", 23, "/meshes/0/weights/0/joint"),
    "OverflowingTriangleIndex.md5mesh": ("MD5_TRI_NUMBER", 18, "/meshes/0/tris/0/index"),
    "OverflowingVertexIndex.md5mesh": ("MD5_VERT_NUMBER", 15, "/meshes/0/verts/0/index"),
    "InvalidCameraCut.md5camera": ("MD5CAMERA_CUT_FRAME", 9, "/cuts/0/frame"),
    "empty.md5mesh": ("STRUCT_UNREADABLE", 1, ""),
}


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_corpus_files_name_their_line(name):
    path = require_corpus("md5") / "assimp" / "broken" / name
    report = modelgram.validate(path)
    first = report.findings[0]
    assert (first.code, first.line, first.path) == BROKEN[name]
    assert first.column == 1


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_corpus_files_never_crash_reading_or_mapping(name):
    """assimp 5.2.5 segfaults on the two Overflowing files and reads or writes out of bounds on
    the other two (a bone index of 999, a cut past the only frame); we answer each with a
    finding, a document or a ModelgramError."""
    path = require_corpus("md5") / "assimp" / "broken" / name
    try:
        doc = modelgram.read(path)
    except ModelgramError as e:
        assert e.line == 1 and name == "empty.md5mesh"
        return
    try:
        scene = to_scene(doc)
    except ModelgramError as e:
        assert name == "InvalidBoneIndex.md5mesh" and e.path == "/meshes/0/weights/0/joint"
        return
    assert scene.metadata["source_format"] == doc.format


# -- the animation against its mesh --------------------------------------------------------------

def test_corpus_animations_fit_their_meshes():
    md5 = require_corpus("md5")
    bob = md5 / "katsbits_bob"
    rifle = md5 / "unvanquished" / "rifle"
    assert check_anim_against_mesh(bob / "Bob.md5anim", bob / "Bob.md5mesh") == []
    for anim in ("rifle_view_fire.md5anim", "rifle_view_raise.md5anim"):
        assert check_anim_against_mesh(modelgram.read(rifle / anim),
                                       modelgram.read(rifle / "rifle_view.md5mesh")) == []


def test_a_mismatched_hierarchy_is_reported_joint_by_joint():
    bob = require_corpus("md5") / "katsbits_bob"
    data = (bob / "Bob.md5anim").read_bytes().decode("latin-1")
    data = data.replace('"sword"\t1 63 12', '"blade"\t1 63 12').replace('"head"\t6 63 42', '"head"\t5 63 42')
    anim = ANIM.parse(data.encode("latin-1"))
    found = check_anim_against_mesh(anim, modelgram.read(bob / "Bob.md5mesh"))
    assert [(f.code, f.path, f.line) for f in found] == [
        ("MD5ANIM_MESH_JOINT_NAME", "/hierarchy/2/name", 12),
        ("MD5ANIM_MESH_JOINT_PARENT", "/hierarchy/7/parent", 17)]
    assert found[0].message == "hierarchy.2.name is 'blade', the mesh's joint 2 is 'sword'"
    assert found[1].message == "hierarchy.7.parent is 5, the mesh's joint 7 has parent 6"
    assert all(f.severity == Severity.ERROR for f in found)


def test_a_different_joint_count_is_reported_at_the_count():
    md5 = require_corpus("md5")
    found = check_anim_against_mesh(md5 / "katsbits_bob" / "Bob.md5anim",
                                    md5 / "unvanquished" / "rifle" / "rifle_view.md5mesh")
    assert (found[0].code, found[0].path, found[0].line, found[0].column) == \
        ("MD5ANIM_MESH_JOINT_COUNT", "/num_joints", 5, 11)
    assert found[0].message == "the animation has 33 joints, the mesh 46"
    assert {f.code for f in found[1:]} <= {"MD5ANIM_MESH_JOINT_NAME", "MD5ANIM_MESH_JOINT_PARENT"}


def test_check_anim_against_mesh_wants_the_right_formats():
    with pytest.raises(ModelgramError, match="expected an md5anim"):
        check_anim_against_mesh(MESH.parse(MESH_TEXT.encode()), MESH.parse(MESH_TEXT.encode()))


def test_every_md5_code_is_in_the_catalogue():
    codes = all_codes()
    for spec in (MESH, ANIM, CAMERA):
        for c in spec.codes:
            assert codes[c.code] is c or codes[c.code] == c
    assert code("MD5ANIM_MESH_JOINT_COUNT").severity == Severity.ERROR
    assert {"MD5_VERTEX_WEIGHT_RANGE", "MD5_WEIGHT_BIAS_SUM", "MD5ANIM_COMPONENT_RANGE",
            "MD5CAMERA_CUT_ORDER"} <= set(codes)


# -- frames read as number blocks (runtime/text.py `Lexer.number_blocks`) -------------------------

LONG = "\t" + " ".join(f"{x:.6f}" for x in [0.25, -1.5, 2.0, 0.125] * 4)    # 16 numbers, one line


def _both_ways(data: bytes, monkeypatch):
    """The md5anim read with its frames as number blocks, and token by token."""
    from modelgram.runtime import text
    blocks = modelgram.parse(data, format="md5anim")
    monkeypatch.setattr(text, "_BLOCK_MIN", 10**9)
    monkeypatch.setattr(text, "_ROWS_MIN", 10**9)
    tokens = modelgram.parse(data, format="md5anim")
    report = modelgram.validate(data, format="md5anim")
    monkeypatch.undo()
    return blocks, tokens, report, modelgram.validate(data, format="md5anim")


def _located(report):
    return [(f.code, f.line, f.column, f.path) for f in report.findings]


@pytest.mark.parametrize("path", corpus_files("md5", "*.md5anim"), ids=lambda p: p.name)
def test_number_blocks_read_what_tokens_read(path, monkeypatch):
    """Same values to the bit, same findings, the same bytes written, unedited and with every
    frame value changed."""
    data = path.read_bytes()
    blocks, tokens, by_tokens, by_blocks = _both_ways(data, monkeypatch)
    assert blocks.meta["tokens"].blocks                # the frames were blocks
    assert not tokens.meta["tokens"].blocks and not tokens.meta["tokens"].rows
    assert same_value(blocks.data, tokens.data)
    assert _located(by_blocks) == _located(by_tokens)
    assert modelgram.dumps(blocks) == data
    for doc in (blocks, tokens):
        for frame in doc["frames"]:
            frame["values"] = frame["values"] * 2 + 1
    assert modelgram.dumps(blocks) == modelgram.dumps(tokens)


@pytest.mark.parametrize("lines", [
    {25: LONG, 29: LONG},                                 # both frames 16 values: too long
    {25: LONG, 29: "\t1 2 3 0.5"},
    {25: LONG.replace("2.000000", "2.0.0"), 29: LONG},    # malformed: no block, the token's error
    {25: LONG.replace("2.000000", "1e"), 29: LONG},
    {25: LONG.replace("2.000000", "-"), 29: LONG},
    {25: LONG + " // a comment", 29: LONG},
])
def test_number_blocks_find_and_locate_as_tokens_do(lines, monkeypatch):
    data = edit(ANIM_TEXT, lines)
    try:
        blocks, tokens, by_tokens, by_blocks = _both_ways(data, monkeypatch)
    except ModelgramError as e:                          # the same error both ways
        from modelgram.runtime import text
        monkeypatch.setattr(text, "_BLOCK_MIN", 10**9)
        with pytest.raises(ModelgramError) as again:
            modelgram.parse(data, format="md5anim")
        assert (again.value.line, again.value.column, str(again.value)) == (e.line, e.column, str(e))
        return
    assert same_value(blocks.data, tokens.data)
    assert _located(by_blocks) == _located(by_tokens)
    assert modelgram.dumps(blocks) == data


def test_a_number_in_a_block_is_located_where_its_token_is(monkeypatch):
    """The locator's inner-th value of a frame: in a block, found in the block's text."""
    from modelgram.runtime import text
    data = edit(ANIM_TEXT, {25: LONG, 29: LONG + "\n\t" + LONG[1:]})
    spec = registry.get("md5anim")

    def located(doc):
        locate = text.locator(spec.grammar, doc)
        return [locate("/frames/1", None, "values", k) for k in (0, 1, 7, 15, 16, 31)]
    blocks = modelgram.parse(data, format="md5anim")
    assert blocks.meta["tokens"].blocks
    monkeypatch.setattr(text, "_BLOCK_MIN", 10**9)
    tokens = modelgram.parse(data, format="md5anim")
    assert located(blocks) == located(tokens)
    assert located(blocks)[4] == (30, 2)                # value 16: the second line's first


# -- table rows read as row blocks (runtime/text.py `_row_blocks`) --------------------------------

def _rows_both_ways(data: bytes, fmt: str, monkeypatch, least: int = 1):
    """The document, its findings and its bytes read with runs of rows as blocks (runs of
    `least` rows or more), and token by token."""
    from modelgram.runtime import text
    out = []
    for rows_min in (least, 10**9):
        monkeypatch.setattr(text, "_ROWS_MIN", rows_min)
        try:
            doc = modelgram.parse(data, format=fmt)
        except ModelgramError as e:
            out.append(("error", str(e), e.line, e.column))
            continue
        out.append((doc, _located(modelgram.validate(data, format=fmt))))
    monkeypatch.undo()
    return out


@pytest.mark.parametrize("path", corpus_files("md5", "*.md5mesh"), ids=lambda p: p.name)
def test_row_blocks_read_what_tokens_read(path, monkeypatch):
    """Same values to the bit, same findings, the same bytes, unedited, with one vertex moved
    and with every row of every table edited."""
    data = path.read_bytes()
    both = _rows_both_ways(data, "md5mesh", monkeypatch, 8)
    if "error" in (both[0][0], both[1][0]):           # a broken file: refused alike
        assert both[0] == both[1]
        return
    (rows, found_rows), (tokens, found_tokens) = both
    if path.name == "Bob.md5mesh":
        assert rows.meta["tokens"].rows and not tokens.meta["tokens"].rows
    assert same_value(rows.data, tokens.data)
    assert found_rows == found_tokens
    assert modelgram.dumps(rows) == modelgram.dumps(tokens) == data
    for doc in (rows, tokens):
        verts = doc["meshes"][0]["verts"]
        verts["st"][len(verts) // 2] += 0.5
    assert modelgram.dumps(rows) == modelgram.dumps(tokens)
    for doc in (rows, tokens):
        for mesh in doc["meshes"]:
            mesh["weights"]["bias"] = mesh["weights"]["bias"] * 0.5
            mesh["tris"]["indexes"] = mesh["tris"]["indexes"][:, ::-1].copy()
    assert modelgram.dumps(rows) == modelgram.dumps(tokens)


@pytest.mark.parametrize("lines", [
    {},
    {17: "\tvert 1 (1 0) 1 2"},                            # parentheses against numbers
    {17: "\tvert 1 ( 1e-1 -0 ) +1 2\t\t"},
    {17: "\tvert 1 ( 1 0 ) 1 2 // a comment"},             # a run broken in two
    {17: "\tvert 1 ( 1 0 ) 1.5 2"},                        # malformed: tokens, their error
    {17: "\tvert 1 ( 1 0 ) 1"},
    {17: "\tvert 1 ( 1 0 ) x 2"},
    {18: "\tvert 2 ( 0 1 ) 3 1 vert 3 ( 0 1 ) 3 1"},      # two rows on a line
    {24: "\tweight 0 0 1 ( 0 0 0 ) weight"},
])
def test_row_blocks_find_locate_and_refuse_as_tokens_do(lines, monkeypatch):
    data = edit(MESH_TEXT, lines)
    rows, tokens = _rows_both_ways(data, "md5mesh", monkeypatch)
    if rows[0] == "error" or tokens[0] == "error":
        assert rows == tokens
        return
    assert same_value(rows[0].data, tokens[0].data)
    assert rows[1] == tokens[1]
    assert modelgram.dumps(rows[0]) == data


@pytest.mark.parametrize("path", corpus_files("md5", "*.md5anim") + corpus_files("md5", "*.md5camera"),
                         ids=lambda p: p.name)
def test_tables_without_keywords_read_as_row_blocks_as_tokens(path, monkeypatch):
    """bounds, baseframe (md5anim) and camera (md5camera) rows, a pair of braces each: the
    block found for one table of a layout is read by the other with its own names."""
    fmt = path.suffix[1:]
    data = path.read_bytes()
    both = _rows_both_ways(data, fmt, monkeypatch)
    (rows, found_rows), (tokens, found_tokens) = both
    if fmt == "md5anim":
        assert len(rows.meta["tokens"].rows) == 2          # bounds and baseframe
        assert rows["baseframe"].dtype.names == tokens["baseframe"].dtype.names
    assert same_value(rows.data, tokens.data)
    assert found_rows == found_tokens
    assert modelgram.dumps(rows) == modelgram.dumps(tokens) == data
    table = "baseframe" if fmt == "md5anim" else "camera"
    for doc in (rows, tokens):
        doc[table]["position"][1::2] += 1.0
    assert modelgram.dumps(rows) == modelgram.dumps(tokens)
