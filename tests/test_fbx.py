"""FBX binary node layer: every binary corpus file rebuilt byte for byte (zlib streams, footer
padding, a lying property_list_len and the SDK's second node list kept), 32- and 64-bit node
heads, big-endian files, derived fields never typed, the odd/ files' findings (golden), each
node-level check with its code and byte offset, guarded inflation, truncations and flips."""

from __future__ import annotations

import json
import random
import struct
import zlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

import modelgram
from modelgram.fuzz.strategies import documents, invalid_variants
from modelgram.runtime import jsonio, registry
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, ModelgramError, ParseError
from modelgram.runtime.nested import CHILDREN, NAME, RECORDS, VALUES, walk
from modelgram.schemas.fbx import fbx
from modelgram.schemas.fbx.rules import OBJECT_RULES

from fbx_corpus import BINARY, matches_golden, rel
from fbx_corpus import named as corpus

OBJECT_CODES = {c.code for r in OBJECT_RULES for c in r.codes()}

SPEC = registry.get("fbx")
# Files no reader can take (their names or their bytes say why); each has its own test.
UNREADABLE = {"synthetic_node_depth_fail_7400_binary.fbx",   # nests past 32 levels
              "transparentTest.fbx"}                         # every NUL byte became a space
READABLE = [p for p in BINARY if p.name not in UNREADABLE]




def parse(data: bytes) -> Document:
    return SPEC.parse(data)


def find(records, name):
    return next(r for _, r in walk(records) if r[NAME] == name)


def minimal(version=7400, big_endian=0, **extra) -> Document:
    """A document typed by hand: no count, size or offset anywhere."""
    records = [
        {NAME: "FBXHeaderExtension", VALUES: [], CHILDREN: [
            {NAME: "FBXVersion", VALUES: [["I", version]], CHILDREN: None}]},
        {NAME: "Objects", VALUES: [], CHILDREN: [
            {NAME: "Geometry", VALUES: [["L", 123], ["S", b"Cube\x00\x01Geometry"], ["S", b"Mesh"]],
             CHILDREN: [
                 {NAME: "Vertices", VALUES: [["d", np.arange(24, dtype="<f8"), 0]], CHILDREN: None},
                 {NAME: "PolygonVertexIndex", VALUES: [["i", np.array([0, 1, 3, -3], "<i4"), 1]],
                  CHILDREN: None},
                 {NAME: "Flags", VALUES: [["Y", -2], ["C", b"T"], ["F", 0.5], ["D", 0.1],
                                          ["R", b"\x00\xff"], ["b", np.array([1, 0], "u1"), 0]],
                  CHILDREN: None}]}]},
        {NAME: "References", VALUES: [], CHILDREN: []},
    ]
    data = {"version": version, "big_endian": big_endian, RECORDS: records,
            "footer_id": bytes.fromhex("fabcab09d0c8d466b176fb831cf7267e"), **extra}
    return Document("fbx", data)


# -- round trips -------------------------------------------------------------------------------

def test_the_corpus_has_what_the_issue_names():
    versions = {struct.unpack_from(">I" if p.read_bytes()[22] else "<I", p.read_bytes(), 23)[0]
                for p in READABLE}
    assert {3000, 6100, 7100, 7200, 7300, 7400, 7500, 7700} <= versions
    assert any(p.read_bytes()[22] == 1 for p in READABLE)          # a big-endian file


@pytest.mark.parametrize("path", READABLE, ids=rel)
def test_every_binary_corpus_file_rebuilds_byte_for_byte(path):
    raw = path.read_bytes()
    doc = parse(raw)
    assert SPEC.build(doc) == raw
    assert SPEC.parse(SPEC.build(doc)) == doc


def test_the_corpus_covers_every_array_type_both_encodings_and_both_head_widths():
    seen, encodings, heads = set(), set(), set()
    for path in READABLE:
        doc = parse(path.read_bytes())
        heads.add(doc["version"] >= fbx.WIDE_FROM)
        for _, record in walk(doc[RECORDS]):
            for value in record[VALUES]:
                seen.add(value[0])
                if len(value) > 2:
                    encodings.add((value[0], value[2]))
    assert set("YCILFDSR") - {"Y"} <= seen and set("fdlibc") <= seen
    assert {("d", 0), ("d", 1), ("i", 0), ("i", 1), ("c", 0), ("c", 1), ("b", 1)} <= encodings
    assert heads == {False, True}


def test_deflated_arrays_are_decoded_with_numpy_and_equal_their_stream():
    path = corpus("blender_279_default_7400_binary.fbx")
    doc = parse(path.read_bytes())
    deflated = [(r, v) for _, r in walk(doc[RECORDS]) for v in r[VALUES] if len(v) > 2 and v[2] == 1]
    assert deflated
    dtypes = {"f": "<f4", "d": "<f8", "l": "<i8", "i": "<i4", "b": "u1", "c": "u1"}
    for _, (tag, array, _) in deflated:
        assert array.dtype == np.dtype(dtypes[tag])
        assert not array.flags.writeable          # an edit makes a new array (and a new stream)


def test_big_endian_file_holds_the_little_endian_twins_tree():
    little = parse(corpus("maya_cube_7500_binary.fbx").read_bytes())
    big = parse(corpus("maya_cube_big_endian_7500_binary.fbx").read_bytes())
    assert big["big_endian"] == 1 and little["big_endian"] == 0
    pairs = list(zip(walk(little[RECORDS]), walk(big[RECORDS])))
    assert len(pairs) == sum(1 for _ in walk(big[RECORDS]))
    for (pa, a), (pb, b) in pairs:
        assert (pa, a[NAME]) == (pb, b[NAME])
        for va, vb in zip(a[VALUES], b[VALUES]):
            assert va[0] == vb[0]
            if isinstance(va[1], np.ndarray):
                assert vb[1].dtype.byteorder == ">" and np.array_equal(va[1], vb[1])
            elif a[NAME] not in ("CreationTime", "FileId") and "Time" not in a[NAME]:
                assert va[1] == vb[1] or a[NAME] in ("Creator", "P", "OriginalFilename",
                                                     "LastSavedUrl", "Original|ApplicationName")


def test_head_width_follows_the_version():
    narrow, wide = SPEC.build(minimal(7400)), SPEC.build(minimal(7500))
    records = sum(1 for _ in walk(minimal()[RECORDS]))
    nulls = 1 + 4                     # the top-level list and the four child lists
    assert abs(len(wide) - len(narrow) - 12 * (records + nulls)) < 16
    assert struct.unpack_from("<Q", wide, 27)[0] == struct.unpack_from("<I", narrow, 27)[0] + 3 * 12   # itself, its child, its null record


def test_dump_and_build_through_json_keep_the_tree():
    for name in ("maya_cube_7400_binary.fbx", "maya_blend_shape_cube_7700_binary.fbx",
                 "maya_cube_big_endian_7500_binary.fbx", "maya_cube_6100_binary.fbx"):
        raw = corpus(name).read_bytes()
        doc = parse(raw)
        back = jsonio.loads(jsonio.dumps(doc))
        assert back == doc
        assert parse(SPEC.build(back)) == doc


def test_files_of_raw_arrays_and_the_sdks_footer_build_from_plain_data_exactly():
    """No count, size, offset or padding is in the document: plain data rebuilds the file."""
    raw = corpus("maya_cube_7400_binary.fbx").read_bytes()
    plain = jsonio.from_plain(json.loads(json.dumps(jsonio.to_plain(parse(raw).data))))
    assert SPEC.build(Document("fbx", SPEC.engine_module().coerce(SPEC.grammar, plain))) == raw


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents(SPEC))
def test_drawn_documents_round_trip_and_validate_clean(doc):
    raw = SPEC.build(doc)
    back = parse(raw)
    assert back == doc
    assert SPEC.build(back) == raw
    assert jsonio.loads(jsonio.dumps(back)) == doc
    # drawn trees are no FBX scenes: the object layer's rules (test_fbx_rules.py) are left out
    assert modelgram.validate(raw, format="fbx", ignore=OBJECT_CODES).findings == []
    assert (len(raw) - 140) % 16 == 4
    for code, variant in invalid_variants(doc, SPEC):
        assert modelgram.validate(SPEC.build(variant), format="fbx",
                                  ignore=OBJECT_CODES).codes() == [code]


# -- derived fields ------------------------------------------------------------------------------

def test_a_typed_document_gets_every_offset_count_and_size_derived():
    doc = minimal()
    raw = SPEC.build(doc)
    back = parse(raw)
    assert back == doc
    assert back.meta["findings"] == []
    assert raw[:27] == fbx.MAGIC + b"\x1a\x00" + struct.pack("<I", 7400)
    assert raw[-16:] == fbx.FOOTER_MAGIC and struct.unpack_from("<I", raw, len(raw) - 140)[0] == 7400
    assert (len(raw) - 140) % 16 == 4                     # the SDK's padding
    # the first record's end offset is where the second starts
    end = struct.unpack_from("<I", raw, 27)[0]
    assert raw[end + 13:end + 13 + 7] == b"Objects"
    verts = find(back[RECORDS], "Vertices")[VALUES][0]
    assert verts[1].tolist() == list(range(24)) and verts[2] == 0
    index = find(back[RECORDS], "PolygonVertexIndex")[VALUES][0]
    assert index[1].tolist() == [0, 1, 3, -3] and index[2] == 1
    assert find(back[RECORDS], "References")[CHILDREN] == []
    assert find(back[RECORDS], "FBXVersion")[CHILDREN] is None


def test_an_empty_child_list_differs_from_none():
    doc = minimal()
    with_list = SPEC.build(doc)
    find(doc[RECORDS], "References")[CHILDREN] = None
    without = SPEC.build(doc)
    assert abs(len(with_list) - len(without) - 13) < 16     # a 13-byte null record (and padding)
    assert find(parse(without)[RECORDS], "References")[CHILDREN] is None


def test_big_endian_documents_build_big_endian():
    raw = SPEC.build(minimal(7500, big_endian=1))
    assert raw[22] == 1 and struct.unpack_from(">I", raw, 23)[0] == 7500
    back = parse(raw)
    assert find(back[RECORDS], "Vertices")[VALUES][0][1].tolist() == list(range(24))
    assert struct.unpack_from(">I", raw, len(raw) - 140)[0] == 7500


def test_an_edited_array_is_written_anew_an_untouched_one_as_it_was():
    raw = corpus("blender_279_default_7400_binary.fbx").read_bytes()
    doc = parse(raw)
    value = next(v for _, r in walk(doc[RECORDS]) for v in r[VALUES] if len(v) > 2 and v[2] == 1)
    edited = value[1].copy()
    edited[0] = 42
    value[1] = edited
    back = parse(SPEC.build(doc))
    assert back.meta["findings"] == []
    again = next(v for _, r in walk(back[RECORDS]) for v in r[VALUES] if len(v) > 2 and v[2] == 1)
    assert again[1][0] == 42 and np.array_equal(again[1], edited)


def test_a_wrong_value_is_a_build_error_with_its_path():
    doc = minimal()
    find(doc[RECORDS], "Flags")[VALUES][0] = ["Y", 1 << 20]
    with pytest.raises(BuildError) as e:
        SPEC.build(doc)
    assert e.value.path.endswith("/values/0")
    doc = minimal()
    find(doc[RECORDS], "Flags")[VALUES].append(["Q", 1])
    with pytest.raises(BuildError, match="type code 'Q'"):
        SPEC.build(doc)


# -- the odd files and each node-level check -----------------------------------------------------

ODD = [p for p in BINARY if p.parent.name == "odd"] + \
    [p for p in BINARY if p.name in ("max7_cube_5000_binary.fbx", "maya_cube_6100_binary.fbx",
                                     "transparentTest.fbx")]


@pytest.mark.parametrize("path", ODD, ids=rel)
def test_odd_files_match_their_golden_reports(path):
    matches_golden(path)


def codes_of(path):
    return [(f.code, f.offset) for f in modelgram.validate(path).findings]


def test_the_odd_files_say_what_their_names_say():
    assert codes_of(corpus("synthetic_node_depth_fail_7400_binary.fbx")) == [("FBX_NODE_DEPTH", 572)]
    found = codes_of(corpus("synthetic_unsupported_cube_fail_2000_binary.fbx"))
    assert ("FBX_VERSION_UNSUPPORTED", 23) in found
    assert ("FBX_PROPERTY_LIST_LEN", 14405) in found          # the synthetic edit at 14405
    # integer holes: a bool array holding 0 to 3 (the object layer's rules, test_fbx_rules.py)
    assert codes_of(corpus("synthetic_integer_holes_7700_binary.fbx")) == [
        ("FBX_BOOL_VALUE", 20837)]
    assert codes_of(corpus("transparentTest.fbx")) == [("STRUCT_UNREADABLE", 20)]


def test_clean_corpus_files_have_no_findings_but_the_footers_they_really_have():
    for path in READABLE:
        if path.parent.name == "odd":
            continue
        found = {c for c, _ in codes_of(path)} - OBJECT_CODES   # test_fbx_rules.py's
        assert found <= {"FBX_FOOTER_PADDING", "FBX_FOOTER_VERSION"}, rel(path)


def small() -> bytes:
    return SPEC.build(minimal())


def value_offset(raw: bytes, name: str) -> int:
    """Offset of the first property of the node called `name` (7400: 13-byte heads)."""
    at = raw.index(bytes([len(name)]) + name.encode()) + 1 + len(name)
    return at


def test_unknown_type_code_is_fatal_at_its_byte():
    raw = bytearray(small())
    at = value_offset(raw, "Flags")
    raw[at] = ord("Q")
    with pytest.raises(ParseError) as e:
        parse(bytes(raw))
    assert (e.value.code, e.value.offset) == ("FBX_TYPE_CODE", at)


def test_a_node_ending_past_its_parent_is_fatal():
    raw = bytearray(small())
    at = raw.index(b"\x0aFBXVersion") - 12
    struct.pack_into("<I", raw, at, len(raw) - 200)          # beyond FBXHeaderExtension's end
    with pytest.raises(ParseError) as e:
        parse(bytes(raw))
    assert e.value.code == "FBX_NODE_OUTSIDE"


def test_a_node_ending_before_its_own_name_is_fatal():
    raw = bytearray(small())
    at = raw.index(b"\x0aFBXVersion") - 12
    struct.pack_into("<I", raw, at, at + 3)
    with pytest.raises(ParseError) as e:
        parse(bytes(raw))
    assert (e.value.code, e.value.offset) == ("FBX_NODE_OUTSIDE", at)


def test_every_truncation_is_a_parse_error_or_a_footer_finding():
    raw = small()
    records_end = parse(raw).meta["records_end"]
    for n in range(len(raw)):
        try:
            doc = parse(raw[:n])
        except ParseError as e:
            assert e.code in ("FBX_TRUNCATED", "FBX_NODE_OUTSIDE", "STRUCT_UNREADABLE"), n
            assert 0 <= e.offset <= n
            continue
        assert n >= records_end
        assert {f.code for f in doc.meta["findings"]} & {"FBX_FOOTER_MISSING", "FBX_FOOTER_MISMATCH",
                                                         "FBX_FOOTER_VERSION", "FBX_FOOTER_PADDING"}
        assert SPEC.build(doc) == raw[:n]


def test_a_broken_zlib_stream_is_a_finding_at_its_offset_and_round_trips():
    raw = bytearray(small())
    at = value_offset(raw, "PolygonVertexIndex")
    data_at = at + 1 + 12
    raw[data_at] ^= 0xFF                                   # the zlib header
    doc = parse(bytes(raw))
    [f] = doc.meta["findings"]
    assert (f.code, f.offset) == ("FBX_ARRAY_INFLATE", data_at)
    assert SPEC.build(doc) == bytes(raw)


def with_stream(count: int, stream: bytes) -> bytes:
    """small() with an R value the size of an int32 array of `count` elements deflated into
    `stream`, then turned into that array: every node's sizes stay consistent."""
    doc = minimal()
    find(doc[RECORDS], "Flags")[VALUES].append(["R", bytes(len(stream) + 8)])
    raw = bytearray(SPEC.build(doc))
    at = raw.rindex(b"R" + struct.pack("<I", len(stream) + 8))
    raw[at:at + 13 + len(stream)] = b"i" + struct.pack("<III", count, 1, len(stream)) + stream
    return bytes(raw)


def test_inflation_is_bounded_by_the_declared_count_not_the_stream():
    import tracemalloc
    bomb = zlib.compress(bytes(256 << 20), 9)            # 256 MiB of zeros in ~256 KB
    raw = with_stream(4, bomb)
    tracemalloc.start()
    doc = parse(raw)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 16 << 20
    [f] = doc.meta["findings"]
    assert f.code == "FBX_ARRAY_LENGTH" and "holds more" in f.message
    assert f.offset == raw.rindex(b"i" + struct.pack("<III", 4, 1, len(bomb))) + 1
    assert find(doc[RECORDS], "Flags")[VALUES][-1][1].tolist() == [0, 0, 0, 0]
    assert SPEC.build(doc) == raw


def test_a_short_stream_is_a_length_finding():
    raw = with_stream(5, zlib.compress(np.arange(4, dtype="<i4").tobytes()))
    doc = parse(raw)
    [f] = doc.meta["findings"]
    assert f.code == "FBX_ARRAY_LENGTH" and "16 bytes" in f.message
    assert find(doc[RECORDS], "Flags")[VALUES][-1][1].tolist() == [0, 1, 2, 3]
    assert SPEC.build(doc) == raw


def test_a_lying_huge_count_allocates_nothing_big():
    import tracemalloc
    raw = bytearray(small())
    at = value_offset(raw, "PolygonVertexIndex")
    struct.pack_into("<I", raw, at + 1, 0x3FFFFFFF)        # a billion int32 declared
    tracemalloc.start()
    doc = parse(bytes(raw))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 8 << 20
    [f] = doc.meta["findings"]
    assert f.code == "FBX_ARRAY_LENGTH"
    assert SPEC.build(doc) == bytes(raw)


def test_raw_array_length_mismatch_and_unknown_encoding():
    raw = bytearray(small())
    at = value_offset(raw, "Vertices")
    struct.pack_into("<I", raw, at + 1, 25)                 # 25 doubles declared, 24 stored
    doc = parse(bytes(raw))
    assert [(f.code, f.offset) for f in doc.meta["findings"]] == [("FBX_ARRAY_LENGTH", at + 1)]
    assert SPEC.build(doc) == bytes(raw)
    raw = bytearray(small())
    struct.pack_into("<I", raw, at + 5, 7)
    doc = parse(bytes(raw))
    assert [(f.code, f.offset) for f in doc.meta["findings"]] == [("FBX_ARRAY_ENCODING", at + 5)]
    assert SPEC.build(doc) == bytes(raw)


def test_a_lying_property_list_len_is_reported_and_kept_until_the_properties_change():
    raw = bytearray(small())
    at = raw.index(b"\x05Flags") - 12
    struct.pack_into("<I", raw, at + 8, 999)
    doc = parse(bytes(raw))
    assert [(f.code, f.offset) for f in doc.meta["findings"]] == [("FBX_PROPERTY_LIST_LEN", at + 8)]
    assert SPEC.build(doc) == bytes(raw)
    find(doc[RECORDS], "Flags")[VALUES].append(["I", 1])
    assert parse(SPEC.build(doc)).meta["findings"] == []


def test_footer_damage_is_found():
    raw = bytearray(small())
    raw[-1] ^= 1
    struct.pack_into("<I", raw, len(raw) - 140, 7000)
    raw[len(raw) - 100] = 5
    found = [(f.code, f.path) for f in parse(bytes(raw)).meta["findings"]]
    assert found == [("FBX_FOOTER_VERSION", "/footer_version"), ("FBX_FOOTER_MISMATCH", "/footer_zeros"),
                     ("FBX_FOOTER_MISMATCH", "/footer_magic")]
    assert SPEC.build(parse(bytes(raw))) == bytes(raw)
    raw = bytearray(small())
    raw[22 - 1] = 0x1B                                      # the byte after the magic
    assert [(f.code, f.offset) for f in parse(bytes(raw)).meta["findings"]] == [("FBX_FOOTER_MISMATCH", 21)]


def test_random_byte_flips_give_findings_or_our_errors_only():
    rng = random.Random(16)
    for path in (corpus("maya_cube_7500_binary.fbx"), corpus("maya_cube_6100_binary.fbx"),
                 corpus("blender_279_default_7400_binary.fbx")):
        raw = path.read_bytes()
        for _ in range(300):
            data = bytearray(raw)
            for _ in range(rng.randint(1, 4)):
                data[rng.randrange(len(data))] = rng.randrange(256)
            try:
                doc = parse(bytes(data))
            except ModelgramError:
                continue
            assert SPEC.build(doc) == bytes(data)
            modelgram.validate(bytes(data))


@pytest.mark.parametrize("name", ["maya_cube_7500_binary.fbx", "maya_cube_6100_binary.fbx",
                                  "maya_cube_7500_ascii.fbx"])
def test_the_mutation_campaign_finds_no_failures(name, tmp_path):
    """A seeded sample of `modelgram fuzz` (every input parsed, rebuilt, validated): findings
    or modelgram's own located errors only, parsed inputs rebuilt byte for byte, validate
    reporting each refusal by the error's code."""
    from modelgram.fuzz import campaign
    result = campaign.run(corpus(name), mutations=300, truncations=150, seed=16,
                          save_dir=tmp_path)
    assert result.ok, result.to_text()
    assert result.parsed and sum(result.refused.values()), result.to_text()


def test_the_nesting_limit_can_be_raised_and_the_deep_file_then_fails_on_its_end_offsets():
    path = corpus("synthetic_node_depth_fail_7400_binary.fbx")
    deeper = modelgram.validate(path, max_depth=10_000)
    assert [f.code for f in deeper.findings] in (["FBX_TRUNCATED"], ["FBX_NODE_OUTSIDE"])
    assert [f.code for f in modelgram.validate(path, max_depth=8).findings] == ["FBX_NODE_DEPTH"]
