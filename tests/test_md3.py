"""md3 grammar and validation: corpus round trips (tag-only and pinned layouts included),
derived fields, decoded views against hand computations, every rule with its code, JSON pointer
and byte offset, every limit at max-1 / max / max+1 in its tier, profiles, golden reports."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest

import modelgram
from modelgram.runtime import registry
from modelgram.runtime.binary import dtype_of
from modelgram.runtime.scene.quantize import latlong_normals
from modelgram.schemas.md3 import md3

from conftest import GOLDEN, UPDATE_GOLDEN

SPEC = registry.get("md3")
CORPUS = Path(__file__).parents[2] / "shared" / "corpus" / "md3"
MD3_FILES = sorted(CORPUS.rglob("*.md3")) if CORPUS.is_dir() else []
HEADER = {sc.name: SPEC.grammar.field_offset(sc.name) for sc in md3.md3Header_t.subcons}
SURFACE = {sc.name: md3.surface.field_offset(sc.name) for sc in md3.md3Surface_t.subcons}
HEADER_DERIVED = {"num_frames", "num_tags", "num_surfaces", "ofs_frames", "ofs_tags",
                  "ofs_surfaces", "ofs_end"}
SURFACE_DERIVED = {"num_frames", "num_shaders", "num_verts", "num_triangles", "ofs_triangles",
                   "ofs_shaders", "ofs_st", "ofs_xyznormals", "ofs_end"}


def corpus(name: str) -> Path:
    found = [p for p in MD3_FILES if p.name == name]
    if not found:
        pytest.skip(f"shared corpus file {name} not found under {CORPUS}")
    return found[0]


def patched(data: bytes, offset: int, fmt: str, *values) -> bytes:
    out = bytearray(data)
    struct.pack_into(fmt, out, offset, *values)
    return bytes(out)


def located(report) -> set[tuple[str, str, int | None]]:
    return {(f.code, f.path, f.offset) for f in report.findings}


# -- documents built in Python -----------------------------------------------------------------

def surface(verts=3, triangles=1, shaders=1, frames=1, name=b"s") -> dict:
    """A surface of distinct vertices on a line, `triangles` (repeating) over them."""
    xyznormals = np.zeros((frames, verts), dtype_of(md3.md3XyzNormal_t))
    xyznormals["xyz"][..., 0] = np.arange(verts) % 30000
    xyznormals["xyz"][..., 1] = np.arange(frames)[:, None]
    tris = np.zeros(triangles, dtype_of(md3.md3Triangle_t))
    tris["indexes"] = (np.arange(triangles)[:, None] + np.arange(3)) % verts
    shader = np.zeros(shaders, dtype_of(md3.md3Shader_t))
    shader["name"] = [b"textures/s%d" % k for k in range(shaders)]
    return {"ident": b"IDP3", "name": name.ljust(64, b"\0"), "flags": 0, "shaders": shader,
            "triangles": tris, "st": np.zeros(verts, dtype_of(md3.md3St_t)),
            "xyznormals": xyznormals}


def small_doc(frames=1, tags=0, surfaces=1, **surface_options) -> modelgram.Document:
    """A valid md3: `frames` frames, `tags` tags per frame, `surfaces` small surfaces."""
    fr = np.zeros(frames, dtype_of(md3.md3Frame_t))
    fr["name"] = b"frame"
    fr["radius"] = 1
    tg = np.zeros((frames, tags), dtype_of(md3.md3Tag_t))
    tg["name"] = [b"tag_%d" % k for k in range(tags)]
    tg["axis"] = np.eye(3)
    surface_options.setdefault("frames", frames)
    return modelgram.Document("md3", {
        "version": 15, "name": b"models/test.md3".ljust(64, b"\0"), "flags": 0, "num_skins": 0,
        "frames": fr, "tags": tg,
        "surfaces": [surface(name=b"s%d" % k, **surface_options) for k in range(surfaces)]})


# -- round trips and layout ----------------------------------------------------------------------

def test_corpus_has_md3_files():
    if not MD3_FILES:
        pytest.skip(f"shared corpus not found at {CORPUS}")
    assert len(MD3_FILES) == 6


@pytest.mark.parametrize("path", MD3_FILES, ids=lambda p: p.name)
def test_every_corpus_file_round_trips_byte_exact(path):
    data = path.read_bytes()
    doc = SPEC.parse(data)
    assert SPEC.build(doc) == data
    assert SPEC.parse(SPEC.build(doc)) == doc


def test_record_sizes():
    assert md3.md3Header_t.sizeof() == 108 and md3.md3Surface_t.sizeof() == 108
    sizes = {r: dtype_of(r).itemsize for r in (md3.md3Frame_t, md3.md3Tag_t, md3.md3Shader_t,
                                               md3.md3Triangle_t, md3.md3St_t, md3.md3XyzNormal_t)}
    assert list(sizes.values()) == [56, 112, 68, 12, 8, 8]
    assert np.zeros(1, dtype_of(md3.md3Frame_t))["bounds"].shape == (1, 2, 3)   # bounds[2][3]


def test_derived_fields_are_the_counts_and_offsets():
    assert SPEC.grammar.derived_fields() == HEADER_DERIVED
    assert md3.surface.derived_fields() == SURFACE_DERIVED


@pytest.mark.parametrize("name", ["watercan.md3", "tplgun.md3", "lgun_hand.md3", "rifle_hand.md3"])
def test_canonical_files_build_the_same_bytes_without_derived_fields(name):
    data = corpus(name).read_bytes()
    doc = SPEC.parse(data)
    assert doc.meta["pins"] == {} and doc.meta["gaps"] == []
    stripped = doc.without(*HEADER_DERIVED, "ident", "version")
    stripped["surfaces"] = [{k: v for k, v in s.items() if k not in SURFACE_DERIVED}
                            for s in doc["surfaces"]]
    assert SPEC.build(stripped) == data


def test_tag_only_files_have_no_surfaces():
    for name in ("lgun_hand.md3", "rifle_hand.md3"):
        doc = SPEC.parse(corpus(name).read_bytes())
        assert (doc["num_surfaces"], doc["num_frames"], doc["num_tags"]) == (0, 15, 1)
        assert doc["surfaces"] == [] and doc["tags"].shape == (15, 1)
        assert doc["ofs_surfaces"] == doc["ofs_end"] == 108 + 15 * 56 + 15 * 112
        assert modelgram.validate(corpus(name)).findings == []


@pytest.mark.parametrize("name, shaders, triangles", [("rifle_flash.md3", 468, 108),
                                                      ("tpweapon.md3", 18192, 108)])
def test_triangles_before_shaders_is_pinned_and_reproduced(name, shaders, triangles):
    """These exporters wrote each surface's triangles before its shaders (q3data writes the
    shaders first); the offsets are pinned, and a changed block relays out canonically."""
    data = corpus(name).read_bytes()
    doc = SPEC.parse(data)
    assert doc.meta["pins"] == {"/surfaces/0/ofs_shaders": shaders,
                                "/surfaces/0/ofs_triangles": triangles}
    s = doc["surfaces"][0]
    assert s["ofs_shaders"] == triangles + 12 * s["num_triangles"]
    assert SPEC.build(doc) == data
    assert modelgram.validate(data).errors == (1 if name == "tpweapon.md3" else 0)
    doc["surfaces"][0]["triangles"] = s["triangles"][:-1]
    rebuilt = SPEC.parse(SPEC.build(doc))
    out = rebuilt["surfaces"][0]
    assert (out["ofs_shaders"], out["ofs_triangles"]) == (108, 108 + 68)
    assert rebuilt.meta["pins"] == {} and rebuilt.meta["gaps"] == []


def test_trailing_byte_of_tpweapon_is_kept():
    data = corpus("tpweapon.md3").read_bytes()
    doc = SPEC.parse(data)
    assert doc["ofs_end"] == len(data) - 1 == 43416
    assert doc.meta["gaps"] == [(43416, data[43416:])]
    only = ["STRUCT_END_MISMATCH", "STRUCT_UNREFERENCED_BYTES"]
    got = located(modelgram.validate(data, only=only))
    assert got == {("STRUCT_END_MISMATCH", "/ofs_end", 104),
                   ("STRUCT_UNREFERENCED_BYTES", "", 43416)}


def test_names_keep_bytes_after_their_nul():
    data = corpus("rifle_flash.md3").read_bytes()
    doc = SPEC.parse(data)
    assert doc["surfaces"][0]["name"].startswith(b"flash\0ash\0")
    assert SPEC.build(doc) == data


# -- decoded views -------------------------------------------------------------------------------

def test_views_agree_with_a_hand_decoding():
    data = corpus("watercan.md3").read_bytes()
    doc = SPEC.parse(data)
    base = doc["ofs_surfaces"]                                  # 164: one frame, no tags
    s = doc["surfaces"][0]
    assert base == 164 and (s["ofs_st"], s["ofs_xyznormals"]) == (1112, 1848)
    for v in (0, 41, 91):
        x, y, z, n = struct.unpack_from("<3hH", data, base + 1848 + 8 * v)
        assert doc.view("positions", 0)[0, v].tolist() == [x / 64, y / 64, z / 64]
        lat, lng = n >> 8, n & 0xFF
        a, b = lat * 2 * np.pi / 256, lng * 2 * np.pi / 256
        by_hand = [np.cos(a) * np.sin(b), np.sin(a) * np.sin(b), np.cos(b)]
        np.testing.assert_allclose(doc.view("normals", 0)[0, v], by_hand, atol=1e-6)
        st = struct.unpack_from("<2f", data, base + 1112 + 8 * v)
        assert doc.view("uvs", 0)[v].tolist() == list(st)
    assert doc.view("positions", 0, 0).shape == (92, 3)
    assert doc.view("frame_names") == ["MilkShape 3D"] and doc.view("tag_names") == []


def test_worked_normal_codes_decode():
    decoded = latlong_normals(np.array([0x0000, 0x0080, 0x003F, 0x3F3F, 0x4040], np.uint16))
    np.testing.assert_array_equal(decoded[0], [0, 0, 1])
    np.testing.assert_allclose(decoded[1], [0, 0, -1], atol=1e-7)
    # 0x40 is a quarter turn: zenith 90 degrees, azimuth 90 degrees
    np.testing.assert_allclose(decoded[4], [0, 1, 0], atol=1e-7)
    step = 2 * np.pi / 256 * 0x3F
    np.testing.assert_allclose(decoded[2], [np.sin(step), 0, np.cos(step)], atol=1e-7)
    np.testing.assert_allclose(decoded[3], [np.cos(step) * np.sin(step), np.sin(step) ** 2,
                                            np.cos(step)], atol=1e-7)


def test_tag_views():
    doc = SPEC.parse(corpus("tplgun.md3").read_bytes())
    assert doc.view("tag_names") == ["tag_weapon", "tag_flash"]
    assert doc.view("tag_origins").shape == (1, 2, 3) and doc.view("tag_axes").shape == (1, 2, 3, 3)
    hand = SPEC.parse(corpus("lgun_hand.md3").read_bytes())
    assert hand.view("frame_names") == ["(from 3DSMax)"] * 15
    assert hand.view("tag_names") == ["tag_weapon"]


# -- rules: code, JSON pointer, byte offset --------------------------------------------------------

def test_corpus_models_without_findings():
    for name in ("watercan.md3", "lgun_hand.md3", "rifle_flash.md3", "rifle_hand.md3"):
        assert modelgram.validate(corpus(name)).findings == [], name


def test_triangle_index_out_of_range():
    data = corpus("watercan.md3").read_bytes()
    at = 164 + 176 + 5 * 12 + 2 * 4          # surface, its ofs_triangles, tris[5].indexes[2]
    at_neg = 164 + 176 + 77 * 12
    bad = patched(patched(data, at, "<i", 92), at_neg, "<i", -1)
    assert located(modelgram.validate(bad)) == {
        ("MD3_TRIANGLE_INDEX", "/surfaces/0/triangles/5/indexes/2", at),
        ("MD3_TRIANGLE_INDEX", "/surfaces/0/triangles/77/indexes/0", at_neg)}
    assert SPEC.build(SPEC.parse(bad)) == bad


def test_version_other_than_15():
    data = patched(corpus("watercan.md3").read_bytes(), HEADER["version"], "<i", 14)
    [f] = modelgram.validate(data).findings
    assert (f.code, f.path, f.offset) == ("STRUCT_CONST_MISMATCH", "/version", 4)


def test_wrong_ident_is_one_fatal_finding():
    data = b"IDP4" + corpus("watercan.md3").read_bytes()[4:]
    [f] = modelgram.validate(data, format="md3").findings
    assert (f.code, f.path, f.offset) == ("STRUCT_UNREADABLE", "/ident", 0)


def test_no_frames():
    data = patched(corpus("lgun_hand.md3").read_bytes(), HEADER["num_frames"], "<i", 0)
    report = modelgram.validate(data)
    assert ("MD3_NO_FRAMES", "/num_frames", 76) in located(report) and not report.ok


def test_surface_frames_must_equal_the_models_in_a_real_file():
    """tplgun's second surface (at 388 + 69316) claims 0 frames: its xyznormals are then no
    block (80 bytes nobody references) and R_LoadMD3 would refuse the model."""
    data = corpus("tplgun.md3").read_bytes()
    at = 388 + 69316 + SURFACE["num_frames"]
    bad = patched(data, at, "<i", 0)
    report = modelgram.validate(bad, profile="format")
    assert located(report) == {("MD3_SURFACE_FRAMES", "/surfaces/1/num_frames", at),
                               ("STRUCT_UNREFERENCED_BYTES", "", 69704 + 352)}
    [f] = [f for f in report.findings if f.code == "MD3_SURFACE_FRAMES"]
    assert f.message == "surfaces.1.num_frames is 0, but num_frames is 1"
    assert SPEC.build(SPEC.parse(bad)) == bad


def test_surface_frames_must_equal_the_models():
    doc = small_doc(frames=2)
    doc["surfaces"][0] = surface(frames=1)
    [f] = modelgram.validate(doc).findings
    assert (f.code, f.path, f.offset) == ("MD3_SURFACE_FRAMES", "/surfaces/0/num_frames",
                                          108 + 2 * 56 + 72)
    assert f.message == "surfaces.0.num_frames is 1, but num_frames is 2"


def test_a_surface_claiming_more_frames_than_the_file_holds_is_unreadable():
    data = corpus("watercan.md3").read_bytes()
    [f] = modelgram.validate(patched(data, 164 + SURFACE["num_frames"], "<i", 2)).findings
    assert f.code == "STRUCT_UNREADABLE" and f.path == "/surfaces/0/xyznormals"


@pytest.mark.parametrize("offset, fmt, code, path", [
    (108 + (1 * 3 + 2) * 4, "<f", "MD3_FRAME_BOUNDS_FINITE", "/frames/0/bounds/1/2"),
    (108 + 24 + 4, "<f", "MD3_FRAME_ORIGIN_FINITE", "/frames/0/local_origin/1"),
    (108 + 36, "<f", "MD3_FRAME_RADIUS_FINITE", "/frames/0/radius"),
    (164 + 1112 + 3 * 8 + 4, "<f", "MD3_ST_FINITE", "/surfaces/0/st/3/st/1"),
])
def test_non_finite_floats_of_watercan(offset, fmt, code, path):
    data = patched(corpus("watercan.md3").read_bytes(), offset, fmt, np.nan)
    [f] = modelgram.validate(data).findings
    assert (f.code, f.path, f.offset, str(f.severity)) == (code, path, offset, "error")


@pytest.mark.parametrize("offset, code, path", [
    (164 + 1 * 112 + 64 + 2 * 4, "MD3_TAG_ORIGIN_FINITE", "/tags/0/1/origin/2"),
    (164 + 1 * 112 + 76 + (2 * 3 + 0) * 4, "MD3_TAG_AXIS_FINITE", "/tags/0/1/axis/2/0"),
])
def test_non_finite_tags_of_tplgun(offset, code, path):
    data = patched(corpus("tplgun.md3").read_bytes(), offset, "<f", np.inf)
    [f] = modelgram.validate(data, profile="format").findings
    assert (f.code, f.path, f.offset) == (code, path, offset)


def test_tag_of_a_later_frame_is_located_frame_major():
    at = 948 + (7 * 1 + 0) * 112 + 64 + 4                    # tags[7][0].origin[1] of lgun_hand
    data = patched(corpus("lgun_hand.md3").read_bytes(), at, "<f", -np.inf)
    [f] = modelgram.validate(data).findings
    assert (f.code, f.path, f.offset) == ("MD3_TAG_ORIGIN_FINITE", "/tags/7/0/origin/1", at)


@pytest.mark.parametrize("name, offset, width, code, path", [
    ("watercan.md3", 8, 64, "MD3_NAME_UNTERMINATED", "/name"),
    ("watercan.md3", 108 + 40, 16, "MD3_FRAME_NAME_UNTERMINATED", "/frames/0/name"),
    ("watercan.md3", 164 + 4, 64, "MD3_SURFACE_NAME_UNTERMINATED", "/surfaces/0/name"),
    ("watercan.md3", 164 + 108, 64, "MD3_SHADER_NAME_UNTERMINATED", "/surfaces/0/shaders/0/name"),
    ("tplgun.md3", 164 + 112, 64, "MD3_TAG_NAME_UNTERMINATED", "/tags/0/1/name"),
])
def test_unterminated_names_are_warnings(name, offset, width, code, path):
    data = bytearray(corpus(name).read_bytes())
    data[offset:offset + width] = b"x" * width
    report = modelgram.validate(bytes(data), profile="format")
    [f] = report.findings
    assert (f.code, f.path, f.offset, str(f.severity)) == (code, path, offset, "warning")
    assert report.ok


# -- limits ------------------------------------------------------------------------------------

def limit_doc(what: str, n: int) -> modelgram.Document:
    if what in ("frames", "tags", "surfaces"):
        return small_doc(**{what: n})
    options = {"verts": max(3, n) if what == "verts" else 3, what: n}
    return small_doc(**options)


LIMITS = [
    # what, profile, the largest count allowed, code
    ("frames", "format", 1024, "MD3_MAX_FRAMES"),
    ("surfaces", "format", 32, "MD3_MAX_SURFACES"),
    ("tags", "format", 16, "MD3_MAX_TAGS"),
    ("triangles", "format", 8192, "MD3_MAX_TRIANGLES"),
    ("verts", "format", 4096, "MD3_MAX_VERTS"),
    ("shaders", "format", 256, "MD3_MAX_SHADERS"),
    ("verts", "engine", 1000, "MD3_SHADER_MAX_VERTEXES"),               # Quake III: >
    ("triangles", "engine", 2000, "MD3_SHADER_MAX_INDEXES"),
    ("verts", "ioq3", 999, "MD3_IOQ3_SHADER_MAX_VERTEXES"),             # ioquake3: >=
    ("triangles", "ioq3", 1999, "MD3_IOQ3_SHADER_MAX_INDEXES"),
]
COUNT_FIELD = {"frames": "/num_frames", "surfaces": "/num_surfaces", "tags": "/num_tags",
               "triangles": "/surfaces/0/num_triangles", "verts": "/surfaces/0/num_verts",
               "shaders": "/surfaces/0/num_shaders"}


@pytest.mark.parametrize("what, profile, allowed, code", LIMITS, ids=[l[3] for l in LIMITS])
def test_each_limit_at_max_minus_one_max_and_max_plus_one(what, profile, allowed, code):
    for n in (allowed - 1, allowed):
        report = modelgram.validate(SPEC.build(limit_doc(what, n)), profile=profile)
        assert report.findings == [], (n, report.to_text())
    data = SPEC.build(limit_doc(what, allowed + 1))
    doc = SPEC.parse(data)
    [f] = modelgram.validate(data, profile=profile).findings
    path = COUNT_FIELD[what]
    name = path.rsplit("/", 1)[1]
    expected_offset = HEADER[name] if path.count("/") == 1 else doc["ofs_surfaces"] + SURFACE[name]
    assert (f.code, f.path, f.offset, str(f.severity)) == (code, path, expected_offset, "error")
    assert str(allowed + 1) in f.message and profile in f.message


@pytest.mark.parametrize("counts, profile, expected", [
    ((1000, 2000), "default", set()),
    ((1000, 2000), "engine", set()),
    ((1000, 2000), "format", set()),
    ((1000, 2000), "ioq3", {"MD3_IOQ3_SHADER_MAX_VERTEXES", "MD3_IOQ3_SHADER_MAX_INDEXES"}),
    ((1000, 2000), "strict", {"MD3_IOQ3_SHADER_MAX_VERTEXES", "MD3_IOQ3_SHADER_MAX_INDEXES"}),
    ((1001, 2001), "default", {"MD3_SHADER_MAX_VERTEXES", "MD3_SHADER_MAX_INDEXES"}),
    ((1001, 2001), "format", set()),
    ((4097, 8193), "default", {"MD3_SHADER_MAX_VERTEXES", "MD3_SHADER_MAX_INDEXES",
                               "MD3_MAX_VERTS", "MD3_MAX_TRIANGLES"}),
    ((4097, 8193), "strict", {"MD3_SHADER_MAX_VERTEXES", "MD3_SHADER_MAX_INDEXES", "MD3_MAX_VERTS",
                              "MD3_MAX_TRIANGLES", "MD3_IOQ3_SHADER_MAX_VERTEXES",
                              "MD3_IOQ3_SHADER_MAX_INDEXES"}),
])
def test_profiles_select_limit_tiers(counts, profile, expected):
    verts, triangles = counts
    data = SPEC.build(small_doc(verts=verts, triangles=triangles))
    assert set(modelgram.validate(data, profile=profile).codes()) == expected


def test_the_default_profile_is_format_and_engine():
    assert SPEC.default_profile == "default"
    assert SPEC.profiles["default"] == {"format", "engine"}
    assert modelgram.validate(corpus("tplgun.md3")).profile == "default"


def test_unknown_profile_is_a_modelgram_error():
    with pytest.raises(modelgram.ModelgramError, match="no profile"):
        modelgram.validate(SPEC.build(small_doc()), profile="quake4")


def test_a_document_in_python_validates_as_the_file_it_writes():
    assert modelgram.validate(small_doc(tags=2, surfaces=3)).findings == []


# -- golden reports ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["tplgun.md3", "tpweapon.md3"])
def test_corpus_file_matches_its_golden_report(name):
    path = corpus(name)
    report = modelgram.validate(path).to_json()
    report["file"] = path.name
    # by hand: one frame (56) and two tags (2 x 112) after the header put the surface at 388
    assert [f["offset"] for f in report["findings"] if f["path"] == "/surfaces/0/num_verts"] \
        == [108 + 56 + 2 * 112 + 80]
    golden = GOLDEN / "md3" / (path.stem + ".report.json")
    if UPDATE_GOLDEN:
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(json.dumps(report, indent=2) + "\n")
    assert report == json.loads(golden.read_text())


def test_a_relative_offset_pointing_back_into_its_surface_is_reported():
    import struct as _struct
    from conftest import require_corpus
    data = bytearray((require_corpus("md3") / "kt_watercan" / "watercan.md3").read_bytes())
    surface = _struct.unpack_from("<i", data, 100)[0]            # ofs_surfaces
    _struct.pack_into("<i", data, surface + 96, 40)                # ofs_st -> inside the header
    report = modelgram.validate(bytes(data))
    found = [f for f in report.findings if f.code == "STRUCT_BLOCK_BEFORE_SECTION"]
    assert [(f.path, f.offset) for f in found] == [("/surfaces/0/ofs_st", surface + 96)]
