"""md3 properties that come from the grammar and the rules (STYLE.md point 9).

The same strategies as for md2 (`fuzz.strategies`, nothing md3-specific in them) draw md3
documents: a header, frames, tags shaped num_frames x num_tags, and a chain of surfaces whose
offsets are relative to each surface and whose xyznormals are num_frames x num_verts, with
every surface's num_frames tied to the model's by the Equals rule. They round-trip
byte-exactly, validate clean under every profile, rebuild when their derived fields (root and
per surface) are left out, and break one rule at a time. Every limit (the per-surface ones
too) is checked at max-1, max and max+1 on small documents built directly, so the test does
not depend on what hypothesis happens to draw.

At the end, a small grammar md3 does not need (a negative-offset alternative, nested chains,
a `back` field) shows the strategies follow those too.
"""

from __future__ import annotations

import numpy as np
import pytest
from construct import Bytes, Const, Float32l, Int8sl, Int16sl, Int32sl, Struct, this
from hypothesis import HealthCheck, Phase, find, given, settings
from hypothesis import strategies as st

import modelgram
from modelgram.fuzz.strategies import (
    canonical_layout, documents, elements_of, invalid_variants, minimal_document, with_value,
)
from modelgram.runtime import registry
from modelgram.runtime.binary import BinaryGrammar, Block, Chain, Expect, Section
from modelgram.runtime.registry import FormatSpec
from modelgram.runtime.rules import Finite, IndexRange, Limit, Positive, Terminated

# `find` prints the example it found; a drawn md3 (a dataclass of arrays) prints long.
pytestmark = pytest.mark.filterwarnings("ignore:Generating overly large repr")

SPEC = registry.get("md3")
GRAMMAR = SPEC.grammar
SURFACE = GRAMMAR.block("surfaces").section
PROFILES = sorted(SPEC.profiles)

# Reproducible in CI; the fuzz campaign is where randomness explores.
PROPERTY = settings(deadline=None, max_examples=50, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
# For finding one kind of example: the first found will do, no shrinking.
SEARCH = settings(max_examples=300, derandomize=True, database=None,
                  phases=[Phase.generate], suppress_health_check=list(HealthCheck))


def validate(data, profile=None):
    return modelgram.validate(data, format="md3", profile=profile)


def header_offsets(section: Section) -> dict[str, int]:
    """Each header field's offset from the section's start, from the construct sizes."""
    sizes = [sc.sizeof() for sc in section.header.subcons]
    return dict(zip([sc.name for sc in section.header.subcons],
                    np.cumsum([0] + sizes).tolist()))


def without_derived(section: Section, data: dict) -> dict:
    """Section data with no derived field left, in it or in any chain element."""
    out = {k: v for k, v in data.items() if k not in section.derived_fields()}
    for chain in section.chains():
        out[chain.name] = [without_derived(chain.section, e) for e in data[chain.name]]
    return out


# -- round trips ---------------------------------------------------------------------------------

@PROPERTY
@given(documents(SPEC))
def test_build_derives_what_a_document_leaves_out(doc):
    data = SPEC.build(doc)
    assert len(data) == doc["ofs_end"]
    bare = modelgram.Document("md3", without_derived(GRAMMAR, doc.data))
    assert SPEC.build(bare) == data
    parsed = SPEC.parse(data)           # with the layout it was read with in meta
    assert SPEC.build(modelgram.Document("md3", without_derived(GRAMMAR, parsed.data),
                                         parsed.meta)) == data


@PROPERTY
@given(documents(SPEC))
def test_canonical_layout_is_q3datas(doc):
    # FORMATS.md 2.3/2.4: header, frames, tags, surfaces; in a surface (offsets relative to
    # it) header (108), shaders, triangles, st, xyznormals; each next surface at ofs_end.
    frames, tags = doc["num_frames"], doc["num_frames"] * doc["num_tags"]
    assert (doc["ofs_frames"], doc["ofs_tags"]) == (108, 108 + 56 * frames)
    assert doc["ofs_surfaces"] == doc["ofs_tags"] + 112 * tags
    start = doc["ofs_surfaces"]
    for s in doc["surfaces"]:
        assert s["num_frames"] == frames
        assert s["ofs_shaders"] == 108
        assert s["ofs_triangles"] == 108 + 68 * s["num_shaders"]
        assert s["ofs_st"] == s["ofs_triangles"] + 12 * s["num_triangles"]
        assert s["ofs_xyznormals"] == s["ofs_st"] + 8 * s["num_verts"]
        assert s["ofs_end"] == s["ofs_xyznormals"] + 8 * s["num_verts"] * frames
        start += s["ofs_end"]
    assert doc["ofs_end"] == start


# -- validity ------------------------------------------------------------------------------------

def test_every_rule_has_a_variant_that_breaks_it_alone():
    # A document with tags and a surface with triangles and shaders has something to break
    # for every rule; each limit binds alone in some profile (num_verts: 4096 in format, 1000
    # in engine, 999 in ioq3).
    codes = set()
    for profile in PROFILES:
        doc = find(documents(SPEC, profile=profile),
                   lambda d: d["num_tags"] and any(len(s["triangles"]) and len(s["shaders"])
                                                   for s in d["surfaces"]), settings=SEARCH)
        codes |= {code for code, _ in invalid_variants(doc, SPEC, profile=profile)}
    assert codes == {c.code for c in SPEC.codes}


def test_model_frames_resize_every_surface():
    doc = minimal_document(SPEC, within="surfaces", num_verts=2, **{"/num_surfaces": 2})
    grown = with_value(SPEC, doc, "num_frames", 3)
    assert grown["tags"].shape == (3, 0)
    assert [s["xyznormals"].shape for s in grown["surfaces"]] == [(3, 2), (3, 2)]
    assert validate(SPEC.build(grown)).findings == []
    # ... while one surface's num_frames alone breaks the tie, at that surface
    lying = with_value(SPEC, doc, "num_frames", 2, at="/surfaces/1")
    report = validate(SPEC.build(lying))
    assert [(f.code, f.path) for f in report.findings] == [
        ("MD3_SURFACE_FRAMES", "/surfaces/1/num_frames")]


# -- limits at max-1, max, max+1 -----------------------------------------------------------------

def _limits_on(limit, profile):
    """The limits `profile` selects on the same field of the same sections."""
    return [other for other in SPEC.limits
            if (other.field, other.within) == (limit.field, limit.within)
            and set(other.tiers) & SPEC.profiles[profile]]


def _top(limit) -> int:
    return limit.limit - 1 if limit.inclusive else limit.limit        # largest allowed value


def _binds(limit, profile) -> bool:
    """Selected in `profile`, and no stricter selected limit on the same field."""
    on = _limits_on(limit, profile)
    return limit in on and all(_top(other) >= _top(limit) for other in on)


def _field_offset(doc, limit) -> int:
    """File offset of the limited field in the first section it applies in."""
    section, data, base = GRAMMAR, doc.data, 0
    for name in limit.within.split("/") if limit.within else ():
        chain = section.block(name)
        base += data[chain.offset]
        section, data = chain.section, data[name][0]
    return base + header_offsets(section)[limit.field]


def test_every_limit_binds_in_some_profile():
    assert all(any(_binds(limit, p) for p in PROFILES) for limit in SPEC.limits)


@pytest.mark.parametrize("limit", SPEC.limits, ids=lambda limit: limit.code)
def test_limit_boundary(limit):
    top = _top(limit)
    docs = [minimal_document(SPEC, within=limit.within, **{limit.field: value})
            for value in (top - 1, top, top + 1)]
    below, at, over = (SPEC.build(d) for d in docs)
    ((ptr, element),) = elements_of(SPEC.parse(at).data, limit.within)   # one section: small
    assert element[limit.field] == top
    path = f"{ptr}/{limit.field}"
    binding = [p for p in PROFILES if _binds(limit, p)]
    assert binding, f"no profile selects {limit.code} as its strictest limit"
    for profile in binding:                          # its tier: nothing else to cross
        assert validate(below, profile).findings == []
        assert validate(at, profile).findings == []
        report = validate(over, profile)
        assert report.codes() == [limit.code], report.to_text()
        (finding,) = report.findings
        assert finding.severity == limit.severity
        assert (finding.path, finding.offset) == (path, _field_offset(docs[2], limit))
    for profile in PROFILES:
        codes = validate(over, profile).codes()
        if limit in _limits_on(limit, profile):      # selected, a stricter limit fires too
            assert limit.code in codes
        else:                                        # a tier the profile leaves out
            assert limit.code not in codes
            crossed = [o.code for o in _limits_on(limit, profile) if top + 1 > _top(o)]
            assert sorted(codes) == sorted(crossed)


# -- the strategy's edge mode ---------------------------------------------------------------------

@pytest.mark.parametrize("condition", [
    lambda d: d["num_tags"] == 16,
    lambda d: any(s["name"].index(b"\0") == 63 for s in d["surfaces"]),
    lambda d: any(np.isin(s["xyznormals"]["xyz"], [-32768, 32767]).any() for s in d["surfaces"]),
    lambda d: any(s["num_verts"] == 0 and s["num_shaders"] for s in d["surfaces"]),
], ids=["tags at the 16 limit", "a 63-byte surface name", "an int16 extreme xyz",
        "a surface with shaders and no vertices"])
def test_edge_mode_draws_extremes(condition):
    find(documents(SPEC), condition, settings=SEARCH)


# -- grammar shapes md3 does not have ------------------------------------------------------------
# MDR keeps compressed frames at minus ofs_frames instead of plain ones; md4 nests surfaces in
# LODs and has each surface say where the file starts (`back`). A toy format with both.

toy_frame = Struct("scale" / Float32l, "name" / Bytes(8), "verts" / Int16sl[this.num_verts])
toy_packed_frame = Struct("scale" / Float32l, "verts" / Int8sl[this.num_verts])
toy_surface = Section(
    header=Struct("ofs_header" / Int32sl, "name" / Bytes(8), "num_tris" / Int32sl,
                  "ofs_tris" / Int32sl, "ofs_end" / Int32sl),
    blocks=(Block("tris", offset="ofs_tris", count="num_tris",
                  record=Struct("indexes" / Int32sl[3])),),
    end="ofs_end", back="ofs_header")
toy_lod = Section(
    header=Struct("num_surfaces" / Int32sl, "ofs_surfaces" / Int32sl, "ofs_end" / Int32sl),
    blocks=(Chain("surfaces", offset="ofs_surfaces", count="num_surfaces", section=toy_surface),),
    end="ofs_end")
toy_grammar = BinaryGrammar(
    name="toy",
    header=Struct("ident" / Const(b"TOY1"), "version" / Expect(Int32sl, 2),
                  "num_frames" / Int32sl, "num_verts" / Int32sl, "num_lods" / Int32sl,
                  "ofs_frames" / Int32sl, "ofs_lods" / Int32sl, "ofs_end" / Int32sl),
    blocks=(Block("frames", offset="ofs_frames", count="num_frames", record=toy_frame),
            Block("packed_frames", offset="ofs_frames", count="num_frames",
                  record=toy_packed_frame, negative_offset=True),
            Chain("lods", offset="ofs_lods", count="num_lods", section=toy_lod)),
    end="ofs_end")
toy_limits = (Limit("num_lods", 3, ("format",), "TOY_MAX_LODS", "test"),
              Limit("num_tris", 4, ("format",), "TOY_MAX_TRIS", "test", within="lods/surfaces"))
toy_rules = (Positive("num_frames", "TOY_NO_FRAMES"),
             IndexRange("tris", "indexes", "/num_verts", "TOY_TRI_INDEX", "vertex",
                        within="lods/surfaces"),
             Finite("frames", "scale", "TOY_SCALE_FINITE"),
             Finite("packed_frames", "scale", "TOY_PACKED_SCALE_FINITE"),
             Terminated("frames", "name", "TOY_FRAME_NAME_UNTERMINATED"),
             Terminated(None, "name", "TOY_SURFACE_NAME_UNTERMINATED", within="lods/surfaces"))
TOY = FormatSpec(id="toy-md4ish", title="test format", extensions=(".toy-md4ish",),
                 engine="binary", grammar=toy_grammar, magic=b"TOY1", limits=toy_limits,
                 rules=toy_rules,
                 codes=tuple(c for r in toy_limits + toy_rules for c in r.codes()),
                 profiles={"default": frozenset({"format"})})


@pytest.fixture(scope="module")
def toy():
    registry.formats()                  # load the real ones first
    registry.register(TOY)
    yield TOY
    registry._FORMATS.pop(TOY.id)


def _toy_documents_roundtrip_and_validate(doc):
    data = TOY.build(doc)
    assert TOY.parse(data) == doc
    assert TOY.build(TOY.parse(data)) == data
    assert TOY.build(modelgram.Document(TOY.id, without_derived(toy_grammar, doc.data))) == data
    assert modelgram.validate(data, format=TOY.id).findings == []
    for code, variant in invalid_variants(doc, TOY):
        assert modelgram.validate(TOY.build(variant), format=TOY.id).codes() == [code]


@settings(PROPERTY, max_examples=30)
@given(data=st.data())
def test_toy_documents_roundtrip_and_validate(toy, data):
    _toy_documents_roundtrip_and_validate(data.draw(documents(toy, max_records=3)))


@pytest.mark.parametrize("which", ["frames", "packed_frames"])
def test_toy_draws_either_alternative(toy, which):
    other = {"frames": "packed_frames", "packed_frames": "frames"}[which]
    doc = find(documents(toy, max_records=3),
               lambda d: len(d[which]) and any(s["num_tris"] for lod in d["lods"]
                                               for s in lod["surfaces"]), settings=SEARCH)
    assert len(doc[other]) == 0
    assert (doc["ofs_frames"] < 0) == (which == "packed_frames")
    surface = next(s for lod in doc["lods"] for s in lod["surfaces"] if s["num_tris"])
    assert surface["ofs_header"] < 0            # minus the surface's start in the file
    _toy_documents_roundtrip_and_validate(doc)


def test_toy_layout_matches_by_hand(toy):
    doc = minimal_document(toy, within="lods/surfaces", num_tris=2, **{"/num_verts": 3})
    frame = 4 + 8 + 2 * 3
    assert (doc["ofs_frames"], doc["ofs_lods"]) == (32, 32 + frame)
    (lod,) = doc["lods"]
    (surface,) = lod["surfaces"]
    lod_start = 32 + frame
    assert (lod["ofs_surfaces"], lod["ofs_end"]) == (12, 12 + 24 + 2 * 12)
    assert (surface["ofs_tris"], surface["ofs_end"]) == (24, 24 + 24)
    assert surface["ofs_header"] == -(lod_start + 12)
    assert doc["ofs_end"] == lod_start + lod["ofs_end"] == len(toy.build(doc))
    assert canonical_layout(toy_grammar, doc.data)["ofs_end"] == doc["ofs_end"]


# -- every other binary format ---------------------------------------------------------------------
# Nothing in the strategies names a format: any binary grammar registered later (md4's nested
# chains and variable-length vertices, MDR's compressed frames) is drawn, round-trips, validates
# clean and breaks one rule at a time without a line of its own here.

OTHER_BINARY = [s for s in registry.formats()
                if s.engine == "binary" and s.id not in ("md2", "md3")]


@pytest.mark.parametrize("spec", OTHER_BINARY, ids=lambda s: s.id)
def test_other_binary_formats_follow_the_same_properties(spec):
    @settings(PROPERTY, max_examples=15)
    @given(documents(spec, max_records=3))
    def check(doc):
        data = spec.build(doc)
        assert spec.parse(data) == doc
        bare = modelgram.Document(spec.id, without_derived(spec.grammar, doc.data))
        assert spec.build(bare) == data
        assert modelgram.validate(data, format=spec.id).findings == []
        for code, variant in invalid_variants(doc, spec):
            report = modelgram.validate(spec.build(variant), format=spec.id)
            assert report.codes() == [code], report.to_text()

    check()
