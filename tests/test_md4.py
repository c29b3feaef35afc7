"""md4 (IDP4 v1) and MDR (RDM5 v2): golden files packed by hand from the spec with
`struct.pack` (FORMATS.md section 3, Quake III qfiles.h, ioquake3 qfiles.h / R_LoadMDR), parsed
field by field, rebuilt byte for byte, and every validation rule with its code, JSON-pointer
path and byte offset. No public md4 or MDR file has a usable licence, so these files, the
spec and the property tests are the evidence."""

from __future__ import annotations

import struct
import tracemalloc

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import modelgram
from modelgram.runtime import binary, registry
from modelgram.schemas.md4.frames import MC_SCALE_ROTATION, MC_SCALE_TRANSLATION
from modelgram.runtime.document import Document
from modelgram.runtime.errors import ParseError
from modelgram.schemas.md4 import md4
from modelgram.schemas.md4 import mdr

from md4_samples import (
    BONE_NAMES, COMP_BONES, FRAME_BONES, FRAME_BOUNDS, FRAME_NAMES, GOLDEN, LODS, LOD_AT,
    LOD_SIZES, PROPERTY, SURFACE_AT, TAGS, golden_md4, golden_mdr, golden_mdr_compressed,
    md4_documents, patched, spec_of,
)

MD4, MDR = registry.get("md4"), registry.get("mdr")


def strip_derived(section, data: dict) -> dict:
    """The data without what build derives, at every level (root, LODs, surfaces)."""
    out = {k: v for k, v in data.items() if k not in section.derived_fields()}
    for ch in section.chains():
        out[ch.name] = [strip_derived(ch.section, e) for e in data[ch.name]]
    return out


# -- golden files: parse field by field ---------------------------------------------------------

@pytest.mark.parametrize("kind", list(GOLDEN))
def test_golden_header_and_frames(kind):
    data = GOLDEN[kind]()
    doc = spec_of(kind).parse(data)
    assert doc.meta["findings"] == []
    assert (doc["num_frames"], doc["num_bones"], doc["num_lods"]) == (2, 3, 2)
    assert doc["ofs_end"] == len(data) and doc["ofs_lods"] == LOD_AT[kind][0]
    if kind == "md4":
        assert (doc["ident"], doc["version"]) == (b"IDP4", 1)
        assert doc["name"].rstrip(b"\0") == b"models/test/md4"
        assert (doc["ofs_bone_names"], doc["ofs_frames"]) == (100, 292)
        assert doc.view("bone_names") == BONE_NAMES
    else:
        assert (doc["ident"], doc["version"]) == (b"RDM5", 2)
        assert (doc["num_tags"], doc["ofs_tags"]) == (2, {"mdr": 1636, "mdr_comp": 1460}[kind])
        assert [(int(t["bone_index"]), t["name"].decode()) for t in doc["tags"]] == TAGS
    frames = doc["comp_frames"] if kind == "mdr_comp" else doc["frames"]
    for f, (mins, maxs, origin, radius) in enumerate(FRAME_BOUNDS):
        np.testing.assert_array_equal(frames["bounds"][f], [mins, maxs])
        np.testing.assert_array_equal(frames["local_origin"][f], origin)
        assert frames["radius"][f] == radius
    if kind == "mdr_comp":
        assert doc["ofs_frames"] == -104 and len(doc["frames"]) == 0
        np.testing.assert_array_equal(doc["comp_frames"]["bones"]["comp"], COMP_BONES)
        # decoded within the quantisation: translations exact (multiples of 1/64), rotations
        # within half a step of 1/32766
        decoded = doc.view("bone_matrices")
        assert decoded.shape == (2, 3, 3, 4) and decoded.dtype == np.float32
        np.testing.assert_array_equal(decoded[..., 3], FRAME_BONES[..., 3])
        assert np.abs(decoded[..., :3] - FRAME_BONES[..., :3]).max() <= MC_SCALE_ROTATION / 2
        assert decoded[0, 1, 0, 1] == -1 and decoded[0, 0, 1, 0] == 0
    else:
        np.testing.assert_array_equal(doc.view("bone_matrices"), FRAME_BONES)
        np.testing.assert_array_equal(doc.view("bone_matrices", 1), FRAME_BONES[1])
    if kind == "mdr":
        assert doc.view("frame_names") == FRAME_NAMES and doc["ofs_frames"] == 104


@pytest.mark.parametrize("kind", list(GOLDEN))
def test_golden_lods_surfaces_and_every_weight(kind):
    doc = spec_of(kind).parse(GOLDEN[kind]())
    ident = b"IDP4" if kind == "md4" else b"RDM5"
    assert doc.meta["bases"]["/lods/1"] == LOD_AT[kind][1]
    for l, (surfaces, size) in enumerate(zip(LODS, LOD_SIZES)):
        lod = doc["lods"][l]
        assert (lod["num_surfaces"], lod["ofs_surfaces"], lod["ofs_end"]) == (len(surfaces), 12, size)
        for s, (want, at) in enumerate(zip(surfaces, SURFACE_AT[kind][l])):
            got = lod["surfaces"][s]
            assert doc.meta["bases"][f"/lods/{l}/surfaces/{s}"] == at
            assert got["ofs_header"] == -at                       # back to the file header
            assert got["ident"] == ident and got["shader_index"] == 0
            assert got["name"].rstrip(b"\0").decode() == want["name"]
            assert got["shader"].rstrip(b"\0").decode() == want["shader"]
            assert (got["num_verts"], got["num_triangles"], got["num_bone_references"]) == \
                (len(want["verts"]), len(want["tris"]), len(want["refs"]))
            assert (got["ofs_verts"], got["ofs_triangles"], got["ofs_bone_references"],
                    got["ofs_end"]) == (*want["ofs"].values(), want["size"])
            verts = got["verts"]
            np.testing.assert_array_equal(verts["normal"], [v[0] for v in want["verts"]])
            np.testing.assert_array_equal(verts["tex_coords"], [v[1] for v in want["verts"]])
            np.testing.assert_array_equal(verts["num_weights"], [len(v[2]) for v in want["verts"]])
            weights = [w for v in want["verts"] for w in v[2]]
            assert got["weights"]["bone_index"].tolist() == [w[0] for w in weights]
            assert got["weights"]["bone_weight"].tolist() == [w[1] for w in weights]
            assert got["weights"]["offset"].tolist() == [list(map(float, w[2])) for w in weights]
            assert got["triangles"]["indexes"].tolist() == [list(t) for t in want["tris"]]
            assert got["bone_references"].tolist() == want["refs"]


@pytest.mark.parametrize("kind", list(GOLDEN))
def test_golden_rebuilds_byte_for_byte_with_and_without_derived_fields(kind):
    data = GOLDEN[kind]()
    spec = spec_of(kind)
    doc = spec.parse(data)
    assert spec.build(doc) == data
    bare = strip_derived(spec.grammar, doc.data)
    assert "ofs_header" not in bare["lods"][0]["surfaces"][1] and "ofs_end" not in bare["lods"][1]
    assert "num_bones" not in bare and "ofs_frames" not in bare
    rebuilt = Document(spec.id, bare)
    assert spec.build(rebuilt) == data
    assert rebuilt == doc and modelgram.validate(rebuilt).findings == []


@pytest.mark.parametrize("kind", ["md4", "mdr"])
def test_non_canonical_layout_round_trips_pinned(kind):
    """Surfaces with their triangles and bone references before the vertices: parse follows
    the offsets, build reproduces them; an edit that changes a block's size writes the
    canonical layout again."""
    order = ("triangles", "bone_references", "verts")
    data = GOLDEN[kind](order=order)
    assert len(data) == len(GOLDEN[kind]())
    spec = spec_of(kind)
    doc = spec.parse(data)
    surf = doc["lods"][0]["surfaces"][0]
    assert (surf["ofs_triangles"], surf["ofs_bone_references"], surf["ofs_verts"]) == (168, 192, 204)
    assert doc.meta["findings"] == []
    canonical = spec.parse(GOLDEN[kind]())
    assert doc == canonical                          # the same content, laid out differently
    assert spec.build(doc) == data
    assert spec.build(canonical) == GOLDEN[kind]()
    surf["triangles"] = surf["triangles"][:1]
    assert spec.parse(spec.build(doc))["lods"][0]["surfaces"][0]["ofs_verts"] == 168


def test_compressed_and_plain_mdr_hold_the_same_model():
    plain, comp = MDR.parse(golden_mdr()), MDR.parse(golden_mdr_compressed())
    step = max(MC_SCALE_TRANSLATION, MC_SCALE_ROTATION)
    assert np.abs(plain.view("bone_matrices") - comp.view("bone_matrices")).max() <= step
    assert plain["lods"][0]["surfaces"][1]["weights"].tobytes() == \
        comp["lods"][0]["surfaces"][1]["weights"].tobytes()


def test_python_built_document_needs_only_the_content():
    """Counts, offsets, ofs_end and ofs_header are derived: a document typed in Python builds
    to the golden bytes."""
    data = golden_md4()
    doc = MD4.parse(data)
    typed = Document("md4", {
        "name": "models/test/md4",
        "bone_names": np.array([n.encode() for n in BONE_NAMES], "S64"),
        "frames": doc["frames"].copy(),
        "lods": [{"surfaces": [{k: s[k] for k in ("ident", "name", "shader", "shader_index",
                                                    "verts", "weights", "triangles",
                                                    "bone_references")}
                               for s in lod["surfaces"]]} for lod in doc["lods"]],
    })
    assert MD4.build(typed) == data


# -- validation: each rule with its code, path and offset ---------------------------------------

def found(data, **kw):
    return {(f.code, f.path, f.offset) for f in modelgram.validate(data, **kw).findings}


# md4 surface 0 @672: verts @840 (v0 @840, v1 @884, v2 @948, v3 @1032), triangles @1076,
# bone references @1100. Surface 1 @1112: verts @1280 (v0 @1280, v1 @1344, v2 @1388),
# triangles @1432, bone references @1444. Weights of surface 1: v0 -> 0, 1; v1 -> 2; v2 -> 3.

def test_weight_bone_index_must_be_below_num_bones():
    at = 1388 + 24                                   # surface 1, v2's first weight
    data = patched(golden_md4(), "<i", at, 3)
    assert found(data) == {("MD4_WEIGHT_BONE_INDEX", "/lods/0/surfaces/1/weights/3/bone_index", at)}
    data = patched(golden_md4(), "<i", at, -1)
    assert found(data) == {("MD4_WEIGHT_BONE_INDEX", "/lods/0/surfaces/1/weights/3/bone_index", at)}


def test_weight_bone_index_is_global_not_a_bone_reference_index():
    """qfiles.h calls boneIndex an index into the bone references; both renderers index the
    frame's bones with it. A surface whose references list only bone 2 may still weight bone
    0 (the validator follows the renderers), and to_scene reads it as global."""
    data = bytearray(golden_md4())
    struct.pack_into("<3i", data, 1444, 2, 2, 2)     # surface 1 references 2, 2, 2
    assert modelgram.validate(bytes(data)).findings == []


def test_bone_references_must_name_bones():
    at = 1100 + 2 * 4                                # surface 0, bone_references[2]
    for value in (3, -1):
        assert found(patched(golden_md4(), "<i", at, value)) == \
            {("MD4_BONE_REFERENCE_INDEX", "/lods/0/surfaces/0/bone_references/2", at)}


def test_triangle_index_range():
    at = 1076 + 12 + 2 * 4                           # surface 0, triangles[1].indexes[2]
    assert found(patched(golden_md4(), "<i", at, 4)) == \
        {("MD4_TRIANGLE_INDEX", "/lods/0/surfaces/0/triangles/1/indexes/2", at)}
    # MDR: surface 1 @956, triangles @956 + 320, triangles[0].indexes[0]
    assert found(patched(golden_mdr(), "<i", 1276, -2)) == \
        {("MDR_TRIANGLE_INDEX", "/lods/0/surfaces/1/triangles/0/indexes/0", 1276)}


def test_weights_must_sum_to_one_and_not_be_negative():
    # surface 0 v1 @884: weights @908 (index 1) and @928 (index 2); bone_weight at +4
    data = patched(golden_md4(), "<f", 912, 0.25)
    report = modelgram.validate(data)
    [f] = report.findings
    assert (f.code, f.path, f.offset, str(f.severity)) == \
        ("MD4_WEIGHT_SUM", "/lods/0/surfaces/0/verts/1", 884, "warning")
    assert report.ok and "0.75" in f.message
    data = patched(patched(golden_md4(), "<f", 912, 1.5), "<f", 932, -0.5)
    [f] = modelgram.validate(data).findings
    assert (f.code, f.path, f.offset, str(f.severity)) == \
        ("MD4_WEIGHT_SUM_NEGATIVE", "/lods/0/surfaces/0/weights/2/bone_weight", 932, "warning")


def test_mdr_tag_bone_index():
    at = 1636 + 36                                   # tags[1].bone_index
    assert found(patched(golden_mdr(), "<i", at, 3)) == \
        {("MDR_TAG_BONE_INDEX", "/tags/1/bone_index", at)}


def test_non_finite_bone_matrix_and_offset():
    at = 292 + 40 + 48 * 2 + 4 * 7                   # frames[0].bones[2].matrix[1][3]
    data = patched(golden_md4(), "<f", at, np.inf)
    at_offset = 1412 + 8 + 4                         # surface 1 weights[3].offset[1]
    data = patched(data, "<f", at_offset, np.nan)
    assert found(data) == {("MD4_BONE_MATRIX_FINITE", "/frames/0/bones/2/matrix/1/3", at),
                           ("MD4_WEIGHT_OFFSET_FINITE", "/lods/0/surfaces/1/weights/3/offset/1",
                            at_offset)}


def test_unterminated_names():
    data = bytearray(golden_md4())
    data[100 + 64:100 + 128] = b"x" * 64             # bone_names[1]
    data[1112 + 68:1112 + 132] = b"s" * 64           # surface 1 shader
    assert found(bytes(data)) == {
        ("MD4_BONE_NAME_UNTERMINATED", "/bone_names/1", 164),
        ("MD4_SHADER_NAME_UNTERMINATED", "/lods/0/surfaces/1/shader", 1180)}
    data = bytearray(golden_mdr())
    data[104 + 40:104 + 56] = b"f" * 16              # frames[0].name
    data[1672 + 4:1672 + 36] = b"t" * 32            # tags[1] @1672, its name @1676
    assert found(bytes(data)) == {("MDR_FRAME_NAME_UNTERMINATED", "/frames/0/name", 144),
                                  ("MDR_TAG_NAME_UNTERMINATED", "/tags/1/name", 1676)}


@pytest.mark.parametrize("kind", ["md4", "mdr", "mdr_comp"])
def test_no_frames(kind):
    data = patched(GOLDEN[kind](), "<i", 72, 0)      # num_frames
    report = modelgram.validate(data)
    code = "MD4_NO_FRAMES" if kind == "md4" else "MDR_NO_FRAMES"
    assert (code, "/num_frames", 72) in {(f.code, f.path, f.offset) for f in report.findings}
    assert not report.ok and "STRUCT_UNREFERENCED_BYTES" in report.codes()   # the frames' bytes


def test_no_lods():
    data = bytearray(golden_md4()[:660])
    struct.pack_into("<i", data, 88, 0)
    struct.pack_into("<i", data, 96, 660)
    assert found(bytes(data)) == {("MD4_NO_LODS", "/num_lods", 88)}


def test_version_mismatch():
    assert found(patched(golden_mdr(), "<i", 4, 3)) == {("STRUCT_CONST_MISMATCH", "/version", 4)}


# -- limits at max-1, max, max+1 ---------------------------------------------------------------

def small_doc(fmt="md4", num_bones=3, num_verts=3, num_triangles=1, compressed=False):
    """One LOD, one surface, two frames of identity bones; every vertex weighted 1 to bone 0."""
    grammar = MD4.grammar if fmt == "md4" else MDR.grammar
    record = md4.md4Frame_t if fmt == "md4" else mdr.mdrCompFrame_t if compressed else mdr.mdrFrame_t
    frames = np.zeros(2, binary.dtype_of(record, {"num_bones": num_bones}))
    if compressed:
        frames["bones"]["comp"] = [32768, 32768, 32768, 65534, 32768, 32768,
                                   32768, 65534, 32768, 32768, 32768, 65534]
    else:
        frames["bones"]["matrix"][..., :3] = np.eye(3)
    surface_section = grammar.block("lods").section.block("surfaces").section
    fixed = binary.dtype_of(surface_section.block("verts").fixed_record)
    verts = np.zeros(num_verts, fixed)
    verts["num_weights"] = 1
    weights = np.zeros(num_verts, binary.dtype_of(md4.md4Weight_t))
    weights["bone_weight"] = 1
    weights["offset"][:, 0] = np.arange(num_verts)
    tris = np.zeros(num_triangles, binary.dtype_of(md4.md4Triangle_t))
    tris["indexes"] = np.arange(3 * num_triangles).reshape(-1, 3) % num_verts
    surface = {"ident": fmt.upper().encode()[:4], "name": b"s", "shader": b"t", "shader_index": 0,
               "verts": verts, "weights": weights, "triangles": tris,
               "bone_references": np.zeros(1, "<i4")}
    data = {"name": b"small", "lods": [{"surfaces": [surface]}]}
    if fmt == "md4":
        data["bone_names"] = np.array([b"b%d" % i for i in range(num_bones)], "S64")
        data["frames"] = frames
    else:
        data["frames" if not compressed else "comp_frames"] = frames
    return Document(fmt, data)


def surface_field_offset(doc, field):
    """By hand: header, [bone names], frames, the LOD header (12), then the surface field."""
    nb = doc["num_bones"] if "num_bones" in doc else len(doc["frames"]["bones"][0])
    if doc.format == "md4":
        return 100 + 64 * nb + 2 * (40 + 48 * nb) + 12 + {"num_verts": 140, "num_triangles": 148}[field]
    return 104 + 2 * (56 + 48 * nb) + 12 + {"num_verts": 140, "num_triangles": 148}[field]


@pytest.mark.parametrize("fmt, code", [("md4", "MD4_MAX_BONES"), ("mdr", "MDR_MAX_BONES")])
@pytest.mark.parametrize("num_bones, fires", [(127, False), (128, False), (129, True)])
def test_max_bones(fmt, code, num_bones, fires):
    data = (MD4 if fmt == "md4" else MDR).build(small_doc(fmt, num_bones=num_bones))
    got = found(data)
    assert got == ({(code, "/num_bones", 76)} if fires else set())
    assert found(data, profile="format") == got       # a format limit as well as an engine one


@pytest.mark.parametrize("fmt, field, fits, exceeds, code", [
    ("md4", "num_verts", 1000, 1001, "MD4_SHADER_MAX_VERTEXES"),      # R_LoadMD4: >
    ("md4", "num_triangles", 2000, 2001, "MD4_SHADER_MAX_INDEXES"),
    ("mdr", "num_verts", 999, 1000, "MDR_SHADER_MAX_VERTEXES"),       # R_LoadMDR: >=
    ("mdr", "num_triangles", 1999, 2000, "MDR_SHADER_MAX_INDEXES"),
])
def test_per_surface_engine_limits(fmt, field, fits, exceeds, code):
    spec = MD4 if fmt == "md4" else MDR
    for n, fires in ((fits - 1, False), (fits, False), (exceeds, True)):
        doc = small_doc(fmt, **{field: n})
        data = spec.build(doc)
        at = surface_field_offset(spec.parse(data), field)
        assert found(data) == ({(code, f"/lods/0/surfaces/0/{field}", at)} if fires else set()), n
        if fires:
            assert found(data, profile="format") == set()       # an engine limit only


def test_compressed_small_doc_is_clean():
    data = MDR.build(small_doc("mdr", compressed=True))
    doc = MDR.parse(data)
    assert doc["ofs_frames"] == -104 and modelgram.validate(data).findings == []
    np.testing.assert_array_equal(doc.view("bone_matrices")[..., :3],
                                  np.broadcast_to(np.eye(3), (2, 3, 3, 3)))


# -- unreadable files: fail fast, with path and offset, without big allocations ------------------

BIG = 0x7FFFFFFF


@pytest.mark.parametrize("kind, at, value, path, offset", [
    ("md4", 672 + 140, BIG, "/lods/0/surfaces/0/verts", 840),             # num_verts
    ("md4", 948 + 20, -1, "/lods/0/surfaces/0/verts/2/num_weights", 968),  # v2 num_weights
    ("md4", 948 + 20, BIG, "/lods/0/surfaces/0/verts/2/num_weights", 968),
    ("md4", 672 + 148, -3, "/lods/0/surfaces/0/num_triangles", 820),
    ("md4", 672 + 148, BIG, "/lods/0/surfaces/0/triangles", 1076),
    ("md4", 1112 + 156, BIG, "/lods/0/surfaces/1/bone_references", 1444),
    ("md4", 660, BIG, "/lods/0/num_surfaces", 660),
    ("md4", 88, BIG, "/num_lods", 88),
    ("md4", 88, -1, "/num_lods", 88),
    ("md4", 72, BIG, "/frames", 292),
    ("md4", 76, BIG, "/bone_names", 100),
    ("md4", 76, -2, "/num_bones", 76),
    ("md4", 672 + 164, 0, "/lods/0/surfaces/0/ofs_end", 836),             # no next surface
    ("mdr", 76, BIG, "/num_bones", 76),               # frame record size over 2 GiB
    ("mdr", 92, BIG, "/tags", 1636),
    ("mdr_comp", 72, BIG, "/comp_frames", 104),
    # ofs_verts past the end: the vertices would start at 5516; offsets are clamped to the file
    ("mdr", 516 + 144, 5000, "/lods/0/surfaces/0/verts", 1708),
])
def test_lying_counts_fail_fast(kind, at, value, path, offset):
    data = patched(GOLDEN[kind](), "<i", at, value)
    tracemalloc.start()
    try:
        with pytest.raises(ParseError) as caught:
            spec_of(kind).parse(data)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert (caught.value.path, caught.value.offset) == (path, offset), caught.value
    assert peak < 1 << 20                              # no allocation sized by the lie
    [f] = modelgram.validate(data).findings
    assert (f.code, f.path, f.offset) == ("STRUCT_UNREADABLE", path, offset)


def test_offsets_outside_their_section_are_findings():
    # LOD 1's only surface @1468 ends at 1468 + 324; say 300: its triangles (@1768) and bone
    # references (@1780) now lie past the surface's end.
    data = patched(golden_md4(), "<i", 1468 + 164, 300)
    assert found(data) == {
        ("STRUCT_BLOCK_PAST_END", "/lods/1/surfaces/0/triangles", 1768),
        ("STRUCT_BLOCK_PAST_END", "/lods/1/surfaces/0/bone_references", 1780)}
    assert MD4.build(MD4.parse(data)) == data            # and the lie round-trips
    # LOD 1 @1456 says it is 300 bytes long: its surface's vertices, triangles and references
    # end past 1756.
    data = patched(golden_md4(), "<i", 1456 + 8, 300)
    assert found(data) == {
        ("STRUCT_BLOCK_PAST_END", "/lods/1/surfaces/0/verts", 1636),
        ("STRUCT_BLOCK_PAST_END", "/lods/1/surfaces/0/triangles", 1768),
        ("STRUCT_BLOCK_PAST_END", "/lods/1/surfaces/0/bone_references", 1780)}
    # Surface 0's triangles moved into surface 1's header: past surface 0's end, overlapping
    # surface 1, and the bytes where they were belong to no block. Read as indices, the ident
    # "IDP4" and the name "head" are out of range; the NULs after them are vertex 0.
    data = patched(golden_md4(), "<i", 672 + 152, 440)
    assert found(data) == {
        ("STRUCT_BLOCK_PAST_END", "/lods/0/surfaces/0/triangles", 1112),
        ("STRUCT_BLOCK_OVERLAP", "/lods/0/surfaces/1/header", 1112),
        ("STRUCT_UNREFERENCED_BYTES", "", 1076),
        ("MD4_TRIANGLE_INDEX", "/lods/0/surfaces/0/triangles/0/indexes/0", 1112),
        ("MD4_TRIANGLE_INDEX", "/lods/0/surfaces/0/triangles/0/indexes/1", 1116)}
    # Before its surface: surface 1 @1112 with ofs_triangles -12 reads surface 0's bone
    # references (0, 1, 2, valid indices): reported at the offset field, with the overlap and
    # the orphaned triangle bytes.
    data = patched(golden_md4(), "<i", 1112 + 152, -12)
    assert found(data) == {
        ("STRUCT_BLOCK_BEFORE_SECTION", "/lods/0/surfaces/1/ofs_triangles", 1112 + 152),
        ("STRUCT_BLOCK_OVERLAP", "/lods/0/surfaces/1/triangles", 1100),
        ("STRUCT_UNREFERENCED_BYTES", "", 1432)}


def test_end_offset_and_detection():
    data = golden_mdr()
    assert found(patched(data, "<i", 100, 4000)) == {("STRUCT_END_PAST_FILE", "/ofs_end", 100)}
    assert registry.detect(golden_md4()[:64]).id == "md4"
    assert registry.detect(golden_mdr_compressed()[:64]).id == "mdr"


# -- properties: documents drawn at random --------------------------------------------------

@PROPERTY
@given(md4_documents())
def test_property_build_and_parse_invert_each_other(doc):
    spec = doc.spec
    data = spec.build(doc)
    back = spec.parse(data)
    assert back == doc and spec.build(back) == data
    assert back["ofs_end"] == len(data) and back.meta["findings"] == []
    for l, lod in enumerate(back["lods"]):
        for s, surf in enumerate(lod["surfaces"]):
            assert surf["ofs_header"] == -back.meta["bases"][f"/lods/{l}/surfaces/{s}"]
    report = modelgram.validate(data)
    assert report.findings == [], report.to_text()


@PROPERTY
@given(md4_documents(), st.data())
def test_property_one_bad_weight_bone_is_found_where_it_is(doc, data):
    surfaces = [(l, s) for l, lod in enumerate(doc["lods"]) for s, surf in enumerate(lod["surfaces"])
                if len(surf["weights"])]
    if not surfaces:
        return
    l, s = data.draw(st.sampled_from(surfaces))
    weights = doc["lods"][l]["surfaces"][s]["weights"]
    i = data.draw(st.integers(0, len(weights) - 1))
    weights["bone_index"][i] = doc.spec.parse(doc.spec.build(doc))["num_bones"]
    raw = doc.spec.build(doc)
    parsed = doc.spec.parse(raw)
    [f] = modelgram.validate(raw).findings
    code = "MD4_WEIGHT_BONE_INDEX" if doc.format == "md4" else "MDR_WEIGHT_BONE_INDEX"
    assert (f.code, f.path) == (code, f"/lods/{l}/surfaces/{s}/weights/{i}/bone_index")
    # by hand: the surface's base, its vertex block, the vertices before, the weights before
    surf = parsed["lods"][l]["surfaces"][s]
    counts = surf["verts"]["num_weights"]
    v = int(np.searchsorted(np.cumsum(counts), i, side="right"))
    at = parsed.meta["bases"][f"/lods/{l}/surfaces/{s}"] + surf["ofs_verts"] + 24 * (v + 1) \
        + 20 * i
    assert f.offset == at
