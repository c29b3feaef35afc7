"""FBX ASCII node layer on the text engine (runtime/keyed.py): every ASCII corpus file written
back byte for byte (also through `modelgram rewrite`), canonical writing that reads back as
the same tree, edits that change only their own lines, arrays read by numpy as one token,
6.x continuation lines, string escapes, the version from the first comment, detection next to
binary FBX, and the odd files' findings (golden reports)."""

from __future__ import annotations

import re

import numpy as np
import pytest

import modelgram
from modelgram.runtime import jsonio, registry
from modelgram.runtime.document import Document
from modelgram.runtime.errors import ParseError
from modelgram.runtime.nested import CHILDREN, NAME, RECORDS, VALUES, walk

from fbx_corpus import ASCII, FBX, matches_golden, rel
from fbx_corpus import named as corpus

SPEC = registry.get("fbx-ascii")
UNREADABLE = {"synthetic_truncated_quot_fail_7500_ascii.fbx"}      # ends inside a string
READABLE = [p for p in ASCII if p.name not in UNREADABLE]
NAN = {"synthetic_cube_nan_6100_ascii.fbx"}                      # NaN != NaN in a scalar




def parse(raw: bytes) -> Document:
    return SPEC.parse(raw)


def nodes(doc, name):
    return [r for _, r in walk(doc[RECORDS]) if r[NAME] == name]


def test_the_corpus_has_every_ascii_version():
    versions = {parse(p.read_bytes())["version"] for p in READABLE}
    assert {5800, 6100, 7100, 7300, 7400, 7500, 7700} <= versions


@pytest.mark.parametrize("path", READABLE, ids=rel)
def test_every_ascii_corpus_file_is_written_back_byte_for_byte(path):
    raw = path.read_bytes()
    doc = parse(raw)
    assert SPEC.build(doc) == raw


@pytest.mark.parametrize("path", [p for p in READABLE if p.name not in NAN], ids=rel)
def test_canonical_writing_reads_back_as_the_same_tree(path):
    doc = parse(path.read_bytes())
    bare = Document(SPEC.id, dict(doc.data))              # no source: written canonically
    text = SPEC.build(bare)
    assert text.startswith(b"; FBX ")
    assert parse(text) == doc
    assert jsonio.loads(jsonio.dumps(bare)) == doc


def test_modelgram_rewrite_keeps_the_bytes(tmp_path):
    src = corpus("blender_279_default_6100_ascii.fbx")
    out = tmp_path / "out.fbx"
    from modelgram.runtime import cli
    assert cli.main(["rewrite", str(src), str(out)]) in (0, None)
    assert out.read_bytes() == src.read_bytes()


def test_detection_tells_the_encodings_apart():
    assert modelgram.validate(corpus("maya_cube_7500_ascii.fbx")).format == "fbx-ascii"
    binary = FBX / "ufbx" / "maya_cube_7500_binary.fbx"
    assert modelgram.validate(binary).format == "fbx"


def test_values_take_the_binary_type_codes_their_spelling_says():
    doc = parse(corpus("maya_cube_7500_ascii.fbx").read_bytes())
    [model] = [m for m in nodes(doc, "Model") if m[VALUES][0][0] == "L"]
    assert model[VALUES] == [["L", model[VALUES][0][1]], ["S", b"Model::pCube1"], ["S", b"Mesh"]]
    [shading] = nodes(doc, "Shading")
    assert shading[VALUES] == [["C", b"T"]]                 # a bare word: the binary C char
    [verts] = nodes(doc, "Vertices")
    code, array = verts[VALUES][0]
    assert code == "d" and array.dtype == np.dtype("<f8") and array.shape == (24,)
    assert array[:3].tolist() == [-0.5, -0.5, 0.5]
    [index] = nodes(doc, "PolygonVertexIndex")
    assert index[VALUES][0][0] == "i" and index[VALUES][0][1][3] == -3
    key_times = [v for n in nodes(doc, "KeyTime") for v in n[VALUES]]
    assert all(v[0] in "il" for v in key_times)
    assert nodes(doc, "References")[0][CHILDREN] == []          # braces, no children
    assert nodes(doc, "FBXVersion")[0][CHILDREN] is None        # no braces


def test_arrays_are_one_token_converted_by_numpy():
    doc = parse(corpus("jeep1.fbx").read_bytes())
    tokens = doc.meta["tokens"]
    assert tokens.blocks                                    # the arrays' numbers, read at once
    largest = max(tokens.blocks.values(), key=len)
    assert len(largest) > 3000
    assert len(tokens) < 60000                              # not a token per number


def test_legacy_long_lists_are_one_array():
    """6.x `Vertices: -0.5,-0.5,...` (16 numbers or more, nothing else): one array, tagged as
    a list (written back as one, binary: a scalar each); shorter lists stay scalars."""
    from modelgram.runtime.keyed import LIST
    doc = parse(corpus("maya_cube_6100_ascii.fbx").read_bytes())
    [verts] = [n for n in nodes(doc, "Vertices") if n[VALUES]]
    [(code, numbers, tag)] = verts[VALUES]
    assert (code, tag, len(numbers)) == ("d", LIST, 24) and numbers[:3].tolist() == [-0.5, -0.5, 0.5]
    [edges] = nodes(doc, "Edges")
    assert edges[VALUES][0][0] == "I" and len(edges[VALUES]) == 12          # 12 numbers


@pytest.mark.parametrize("body,kind", [
    (",\n".join(",".join(str(k + 8 * row) for k in range(8)) for row in range(3)), "list"),
    ("1,2,3,4,5,6,7,8, ; a comment in the list\n9,10,11,12,13,14,15,16,17", "scalars"),
    ("1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,\"text\"", "scalars"),
    ("1,2,3,4,5,6,7,8,9,10,11,12,13,14,15", "scalars"),
    ("1.5,2,3,4,5,6,7,8,9,10,11,12,13,14,15,1e3", "list"),
])
def test_long_lists_read_at_once_only_when_they_are_numbers_alone(body, kind):
    raw = f"; FBX 6.1.0 project file\nA:  {{\n\tVertices: {body}\n\tB: 1\n}}\n".encode()
    doc = parse(raw)
    [verts] = nodes(doc, "Vertices")
    values = verts[VALUES]
    assert (len(values) == 1 and isinstance(values[0][1], np.ndarray)) == (kind == "list")
    numbers = values[0][1].tolist() if kind == "list" else [v[1] for v in values]
    assert [float(x) for x in numbers if not isinstance(x, bytes)][:3] == \
        [float(x) for x in re.findall(r"[-+.0-9e]+", body)[:3]]
    assert SPEC.build(doc) == raw                                # byte for byte
    if kind == "list":                        # an edit writes it back as a list
        verts[VALUES] = [["d", np.arange(20.0), values[0][2]]]
        text = SPEC.build(doc)
        assert b"Vertices: 0.0,1.0,2.0," in text and b"*20" not in text
        again = nodes(parse(text), "Vertices")[0][VALUES][0][1]
        assert again.tolist() == list(range(20))


def test_a_utf8_byte_order_mark_is_read_and_written_back(tmp_path):
    """A BOM before the first comment reads as the file without it (the same tree, lines and
    columns; the version from the comment) and is written back, also after an edit."""
    plain = corpus("synthetic_cube_nan_6100_ascii.fbx").read_bytes()
    raw = b"\xef\xbb\xbf" + plain
    doc, before = parse(raw), parse(plain)
    assert doc["version"] == 6100 and len(doc[RECORDS]) == len(before[RECORDS])
    assert SPEC.build(doc) == raw
    assert [(f.code, f.line, f.column) for f in doc.meta["findings"]] == \
        [(f.code, f.line, f.column) for f in before.meta["findings"]]
    doc[RECORDS][0][CHILDREN][0][VALUES] = [["I", 1004]]
    edited = SPEC.build(doc)
    assert edited.startswith(b"\xef\xbb\xbf; FBX 6.1.0") and parse(edited)[RECORDS][0][
        CHILDREN][0][VALUES] == [["I", 1004]]
    (tmp_path / "bom.fbx").write_bytes(raw)
    (tmp_path / "plain.fbx").write_bytes(plain)
    loaded = [modelgram.load(tmp_path / n).meshes[0] for n in ("bom.fbx", "plain.fbx")]
    assert loaded[0].num_faces == loaded[1].num_faces == 6


def test_a_leading_comma_before_embedded_content_is_skipped():
    doc = parse(corpus("box_orphant_embedded_texture.fbx").read_bytes())
    [content] = [n for n in nodes(doc, "Content") if n[VALUES]]
    assert content[VALUES][0][0] == "S" and content[VALUES][0][1].startswith(b"AAAK")


def test_strings_undo_the_escapes_and_canonical_writing_redoes_them():
    raw = b'; FBX 7.4.0 project file\nA: "say &quot;hi&quot;&lf;", "a & b"\n'
    doc = parse(raw)
    assert doc[RECORDS][0][VALUES] == [["S", b'say "hi"\n'], ["S", b"a & b"]]
    assert SPEC.build(doc) == raw
    text = SPEC.build(Document(SPEC.id, dict(doc.data)))
    assert b'"say &quot;hi&quot;&lf;"' in text and parse(text) == doc


def test_an_edit_changes_its_own_lines_only():
    raw = corpus("maya_cube_7500_ascii.fbx").read_bytes()
    doc = parse(raw)
    nodes(doc, "Year")[0][VALUES][0][1] = 2030
    verts = nodes(doc, "Vertices")[0][VALUES][0]
    edited = verts[1].copy()
    edited[0] = 7.25
    verts[1] = edited
    nodes(doc, "References")[0][CHILDREN].append(
        {NAME: "Extra", VALUES: [["S", b'q"x'], ["D", 1.5]], CHILDREN: None})
    del nodes(doc, "Definitions")[0][CHILDREN][0]
    out = SPEC.build(doc)
    old, new = raw.decode("latin-1").splitlines(), out.decode("latin-1").splitlines()
    import difflib
    changed = [line for line in difflib.unified_diff(old, new, lineterm="", n=0)
               if line[:1] in "+-" and not line.startswith(("+++", "---"))]
    assert changed == ["-\t\tYear: 2020", "+\t\tYear: 2030", '+\tExtra: "q&quot;x", 1.5',
                       "-\tVersion: 100", changed[4], changed[5]]
    assert changed[4].startswith("-\t\t\ta: -0.5,") and changed[5].startswith("+\t\t\ta: 7.25,")
    assert parse(out) == doc


def test_the_version_comes_from_the_first_comment():
    doc = parse(corpus("synthetic_unsupported_cube_8000_ascii.fbx").read_bytes())
    assert doc["version"] == 8000                         # FBXVersion says 7500; ufbx reads 8000
    assert nodes(doc, "FBXVersion")[0][VALUES] == [["I", 7500]]


@pytest.mark.parametrize("text, where", [
    (b"A: 1 {\n B: 2\n", (1, 6)),           # never closed: at its '{'
    (b"A 1\n", (1, 1)),                     # no ':'
    (b"A: *2 { a: 1,2\n", (2, 1)),          # an array without its '}': where the file ends
    (b"A: 1\n}\n", (2, 1)),                 # a '}' closing nothing
])
def test_malformed_text_is_a_parse_error_at_its_line_and_column(text, where):
    with pytest.raises(ParseError) as e:
        parse(text)
    assert (e.value.line, e.value.column) == where


def test_an_array_whose_count_lies_is_reported():
    doc = parse(b"; FBX 7.4.0 project file\nV: *3 {\n\ta: 1,2\n}\n")
    [f] = doc.meta["findings"]
    assert (f.code, f.line, f.column) == ("STRUCT_DERIVED_MISMATCH", 2, 4)


ODD = [p for p in ASCII if p.parent.name == "odd"]


@pytest.mark.parametrize("path", ODD, ids=rel)
def test_odd_ascii_files_match_their_golden_reports(path):
    matches_golden(path)


def codes_of(path):
    return [(f.code, f.line, f.column) for f in modelgram.validate(path).findings]


def test_the_odd_ascii_files_say_what_their_names_say():
    assert codes_of(corpus("synthetic_legacy_unquoted_child_fail_5800_ascii.fbx")) == [
        ("FBX_BARE_WORD", 58, 28)]
    assert codes_of(corpus("synthetic_truncated_quot_fail_7500_ascii.fbx")) == [
        ("STRUCT_UNREADABLE", 358, 24)]
    assert [c for c, _, _ in codes_of(corpus("synthetic_unsupported_cube_8000_ascii.fbx"))] == [
        "FBX_VERSION_NEWER"]
    nan = codes_of(corpus("synthetic_cube_nan_6100_ascii.fbx"))
    assert [c for c, _, _ in nan] == ["FBX_NUMBER_MSVC"] * 3 and {line for _, line, _ in nan} == {148}
    # duplicate ids are an object-layer matter (tests/test_fbx_rules.py): each repeated id
    # at its object's line
    assert codes_of(corpus("synthetic_duplicate_id_7700_ascii.fbx")) == [
        ("FBX_OBJECT_ID_DUPLICATE", line, 2) for line in (382, 482, 501, 526, 553)]


def test_msvc_numbers_read_as_their_values():
    doc = parse(corpus("synthetic_cube_nan_6100_ascii.fbx").read_bytes())
    [verts] = [n for n in nodes(doc, "Vertices") if len(n[VALUES]) > 3]
    first = [v[1] for v in verts[VALUES][:3]]
    assert np.isnan(first[0]) and first[1] == -np.inf and first[2] == np.inf


def test_quoted_names_crlf_and_comments_anywhere():
    raw = (b'; FBX 6.1.0 project file\r\n"Transport Tool Settings": {\r\n'
           b'\tA: 1, ; a comment between values\r\n\t2\r\n}\r\n')
    doc = parse(raw)
    [node] = doc[RECORDS]
    assert node[NAME] == "Transport Tool Settings"
    assert node[CHILDREN][0][VALUES] == [["I", 1], ["I", 2]]
    assert SPEC.build(doc) == raw
    text = SPEC.build(Document(SPEC.id, dict(doc.data)))
    assert text.startswith(b'; FBX 6.1.0 project file\n"Transport Tool Settings":  {')
    assert parse(text) == doc


# -- the scene read of a large file, in bounded pieces (runtime/text.py parse_file_for_scene)

@pytest.fixture
def small_pieces(monkeypatch):
    """Every file streamed, every array of 8 bytes or more read in windows of 64 bytes."""
    from modelgram.runtime import text
    monkeypatch.setattr(text, "STREAM_FILE_MIN", 0)
    monkeypatch.setattr(text, "STREAM_ARRAY_MIN", 8)
    monkeypatch.setattr(text, "STREAM_WINDOW", 64)


def same_data(a, b) -> bool:
    """Equal values of equal types, arrays of one dtype and the same bytes (NaN, -0.0)."""
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape and \
            a.tobytes() == b.tobytes() and a.flags.writeable == b.flags.writeable
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same_data(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(map(same_data, a, b))
    return type(a) is type(b) and (a == b or a != a and b != b)


def streamed(path):
    with open(path, "rb") as f:
        head = f.read(registry.HEAD)
    return SPEC.parse_file_for_scene(path, head)


def test_the_streamed_scene_read_gives_the_values_of_the_whole_read(small_pieces):
    read = 0
    for path in READABLE:
        doc = streamed(path)
        if doc is None:              # what the outline cannot vouch for: the whole read
            continue
        read += 1
        whole = SPEC.parse(path.read_bytes(), scene_only=True)
        assert same_data(doc.data, whole.data), rel(path)
        assert doc.meta["scene_only"] and "text" not in doc.meta
    assert read >= len(READABLE) // 2          # the 7.x files at least


def array_file(tmp_path, body: bytes, name="big.fbx"):
    path = tmp_path / name
    path.write_bytes(b"; FBX 7.4.0 project file\nObjects:  {\n\tGeometry: 1, \"Geometry::g\", "
                     b"\"Mesh\" {\n" + body + b"\t}\n}\n")
    return path


NUMBERS = b",".join(b"%d" % i for i in range(-500, 500))


@pytest.mark.parametrize("numbers, dtype", [
    (NUMBERS, "<i4"),                                       # integers: int32
    (NUMBERS + b",4294967296", "<i8"),                      # one past int32, late: int64
    (NUMBERS + b",1.5e-3,7", "<f8"),                        # a decimal late: all float64
    (b"0.25," + NUMBERS, "<f8"),
    (b"-0," + NUMBERS + b",0.5", "<f8"),                    # -0 before a decimal: -0.0
])
def test_streamed_arrays_take_the_type_their_numbers_need(tmp_path, small_pieces, numbers, dtype):
    count = numbers.count(b",") + 1
    path = array_file(tmp_path, b"\t\tKnots: *%d {\n\t\t\ta: %s\n\t\t} \n" % (count, numbers))
    doc = streamed(path)
    assert doc is not None
    whole = SPEC.parse(path.read_bytes(), scene_only=True)
    assert same_data(doc.data, whole.data)
    [knots] = nodes(doc, "Knots")
    assert knots[VALUES][0][1].dtype == np.dtype(dtype) and len(knots[VALUES][0][1]) == count
    from modelgram.runtime import text
    with open(path, "rb") as f:
        outline, [(_, values)] = text._outline(text._Pieces(f), "a")
    assert len(outline) < 150 and b"a: 0" in outline          # the numbers are not kept
    assert same_data(values, knots[VALUES][0][1].astype(values.dtype))


@pytest.mark.parametrize("body", [
    b"\t\tV: *1000 {\n\t\t\ta: " + NUMBERS[:-4] + b",x12\n\t\t}\n",      # no number
    b"\t\tV: *1000 {\n\t\t\ta: " + NUMBERS.replace(b",7,", b",,") + b"\n\t\t}\n",   # empty item
    b"\t\tV: *999 {\n\t\t\ta: " + NUMBERS + b"\n\t\t}\n",                # the count lies
    b"\t\tV: *1000 {\n\t\t\ta: " + NUMBERS + b"\n",                      # never closed
    b"\t\tV: *1000 {\n\t\t\ta: " + NUMBERS.replace(b",", b",\n", 3) + b"\n\t\t}\n\t\tA 1\n",
    b"\t\t; V: *1000 { a: " + NUMBERS + b" }\n",                          # in a comment
    b"\t\tV: \"*1000 { a: " + NUMBERS + b" }\"\n",                        # in a string
])
def test_what_the_outline_cannot_vouch_for_is_read_whole(tmp_path, small_pieces, body):
    """A malformed file is the whole read's: its error at the file's line and column, its
    findings; a block in a comment or a string is no array."""
    path = array_file(tmp_path, body)
    assert streamed(path) is None
    try:
        want = SPEC.parse(path.read_bytes(), scene_only=True)
    except ParseError as e:
        with pytest.raises(ParseError) as got:
            modelgram.load(path)
        assert (got.value.line, got.value.column) == (e.line, e.column)
    else:
        assert same_data(modelgram.read(path).data, want.data)


def test_a_streamed_file_with_a_byte_order_mark(tmp_path, small_pieces):
    path = array_file(tmp_path, b"\t\tV: *1000 {\n\t\t\ta: " + NUMBERS + b"\n\t\t}\n")
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    doc = streamed(path)
    assert doc is not None and doc["version"] == 7400
    assert same_data(doc.data, SPEC.parse(path.read_bytes(), scene_only=True).data)


def test_a_small_file_is_read_whole(tmp_path):
    path = array_file(tmp_path, b"\t\tV: *1000 {\n\t\t\ta: " + NUMBERS + b"\n\t\t}\n")
    assert streamed(path) is None                # below STREAM_FILE_MIN
