"""Robustness (STYLE.md point 10): truncated, mutated and hostile md2 and md3 input gives
findings or modelgram's own located error; never a foreign exception, a hang or a big
allocation.

A seeded sample of the fuzz campaign keeps this to seconds (`python -m modelgram.fuzz.campaign
FILE` runs all of it). Inputs that once broke modelgram are kept in fuzz_regressions/, each
with the findings it must produce.
"""

from __future__ import annotations

import json
import random
import struct
import time
from pathlib import Path

import numpy as np
import pytest

import modelgram
from modelgram.fuzz import campaign
from modelgram.fuzz.campaign import allocation_peak
from modelgram.fuzz.strategies import minimal_document
from modelgram.runtime import binary, registry
from modelgram.runtime.errors import ParseError

import md4_samples

SPEC = registry.get("md2")
MD3 = registry.get("md3")
CORPUS = Path(__file__).parents[2] / "shared" / "corpus"
SAMPLES = {"faerie": CORPUS / "md2" / "assimp" / "faerie.md2",
           "zero_numvertices": CORPUS / "md2" / "assimp" / "broken" / "malformed_zero_numvertices.md2",
           "watercan": CORPUS / "md3" / "kt_watercan" / "watercan.md3",            # 1 surface
           "tplgun": CORPUS / "md3" / "unvanquished" / "lgun" / "tplgun.md3"}      # 2 surfaces
REGRESSIONS = Path(__file__).parent / "fuzz_regressions"
HEADER = {sc.name: 4 * i for i, sc in enumerate(SPEC.grammar.header.subcons)}   # 17 x int32
MiB = 1 << 20
SMALL_MD2 = SPEC.build(minimal_document(SPEC))       # 1 vertex, triangle, st and frame
# 2 frames, 1 tag, 2 surfaces of 1 shader, 1 triangle, 2 vertices (xyznormals 2 x 2)
SMALL_MD3 = MD3.build(minimal_document(MD3, within="surfaces", num_triangles=1, num_verts=2,
                                       num_shaders=1, **{"/num_surfaces": 2, "/num_frames": 2,
                                                         "/num_tags": 1}))


def patched(data: bytes, **fields) -> bytes:
    out = bytearray(data)
    for name, value in fields.items():
        struct.pack_into("<i", out, HEADER[name], value)
    return bytes(out)


def sample(name: str) -> Path:
    path = SAMPLES[name]
    if not path.is_file():
        pytest.skip(f"shared corpus file not found at {path}")
    return path


# -- a seeded sample of the campaign -------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_campaign_sample_has_no_failures(name, tmp_path):
    path = sample(name)
    result = campaign.run(path, mutations=300, truncations=150, seed=20240601, save_dir=tmp_path)
    assert result.ok, result.to_text()
    assert result.inputs == 1 + min(150, path.stat().st_size) + 300
    # Both outcomes occurred, so both kinds of check had something to check.
    assert result.parsed and sum(result.refused.values()), result.to_text()


def _edges(section, data, base=0) -> set[int]:
    """Header and block boundaries, walked from the document's offsets (chains: each element
    at the previous one's start plus its end field)."""
    out = {base, base + section.header_size}
    for item in section.blocks:
        if isinstance(item, binary.Chain):
            start = base + data[item.offset]
            for element in data[item.name]:
                out |= _edges(item.section, element, start)
                start += element[item.section.end]
        else:
            start = base + data[item.offset]
            out |= {start, start + data[item.name].nbytes}
    return out


@pytest.mark.parametrize("spec, data", [(SPEC, SMALL_MD2), (MD3, SMALL_MD3)], ids=["md2", "md3"])
def test_truncation_sample_includes_every_block_boundary(spec, data):
    n = 60
    points = campaign.truncation_points(spec, data, n, random.Random(0))
    edges = _edges(spec.grammar, spec.parse(data).data)
    assert edges - {len(data)} <= set(points)
    assert len(points) == len(set(points)) == n


def test_header_fields_of_every_section_are_mutation_targets():
    fields = {f.path: f for f in campaign.header_fields(MD3, SMALL_MD3)}
    doc = MD3.parse(SMALL_MD3)
    second = doc["ofs_surfaces"] + doc["surfaces"][0]["ofs_end"]
    assert fields["/num_surfaces"].offset == 84
    assert fields["/surfaces/1/ofs_end"].offset == second + 104
    assert {"/version", "/surfaces/0/num_frames", "/surfaces/1/ofs_xyznormals"} <= set(fields)
    assert "/ident" not in fields and "/surfaces/0/name" not in fields
    rng = random.Random(3)
    edits = [campaign.mutate(rng, SMALL_MD3, fields=list(fields.values()))[1] for _ in range(200)]
    assert any("/surfaces/1/ofs_end = " in how for how in edits)


# -- the campaign notices what it is meant to ----------------------------------------------------

def _parse_raising(error):
    def parse(grammar, data, fmt_id):
        raise error
    return parse


@pytest.mark.parametrize("engine_function, replacement, kinds", [
    ("parse", _parse_raising(IndexError("planted")), ["foreign-exception", "validate-raised"]),
    ("parse", _parse_raising(ParseError("planted, with no location")), ["unlocated-error"]),
    ("build", lambda grammar, doc: b"\0", ["roundtrip"]),
    ("build", lambda grammar, doc: {}[0], ["rebuild"]),
], ids=["foreign", "unlocated", "roundtrip", "rebuild"])
def test_campaign_reports_and_saves_planted_faults(engine_function, replacement, kinds,
                                                   monkeypatch, tmp_path):
    monkeypatch.setattr(binary, engine_function, replacement)
    result = campaign.run(SMALL_MD2, mutations=0, truncations=0, save_dir=tmp_path)
    assert [f.kind for f in result.failures] == kinds
    for failure in result.failures:
        assert Path(failure.saved).read_bytes() == SMALL_MD2
        assert failure.kind in Path(failure.saved + ".txt").read_text()
    # The saved input replays alone through the CLI, which exits 1 for it.
    assert campaign.main([failure.saved, "--mutations", "0", "--truncations", "0",
                          "--save-failures", str(tmp_path / "again"), "--memory-cap", "0"]) == 1


def test_campaign_flags_slow_hanging_and_allocating_inputs(monkeypatch):
    real_parse = binary.parse

    def stuck_parse(grammar, data, fmt_id):
        time.sleep(2)
        return real_parse(grammar, data, fmt_id)

    assert [f.kind for f in campaign.run(SMALL_MD2, 0, 0, slow_seconds=0).failures] == ["slow"]
    big = campaign.run(SMALL_MD2, 0, 0, memory_limit=1, memory_sample=1).failures
    assert "memory" in {f.kind for f in big}
    monkeypatch.setattr(binary, "parse", stuck_parse)
    assert [f.kind for f in campaign.run(SMALL_MD2, 0, 0, hang_seconds=0.1).failures] == ["hang"]


def test_campaign_flags_warnings(monkeypatch):
    # numpy's "invalid value encountered" reaches the user as noise, and raises under -W error
    real_parse = binary.parse

    def noisy_parse(grammar, data, fmt_id):
        np.array([np.nan], np.float32).astype(np.int32)
        return real_parse(grammar, data, fmt_id)

    monkeypatch.setattr(binary, "parse", noisy_parse)
    failures = campaign.run(SMALL_MD3, 0, 0).failures
    assert [f.kind for f in failures] == ["warning"]
    assert "RuntimeWarning: invalid value encountered in cast" in failures[0].detail


# -- hostile headers -----------------------------------------------------------------------------
# md2: fields of its one header, by name

HOSTILE = [
    # field, value, where the error must point
    ("num_frames", 2**31 - 1, "/frames"),
    ("num_xyz", 2**31 - 1, "/num_xyz"),            # a frame record numpy cannot describe
    ("num_xyz", (2**31 - 1) // 4, "/num_xyz"),     # 40 + 4 * num_xyz wraps numpy's itemsize
    ("num_xyz", 2**27, "/frames"),                 # a 512 MiB frame the file does not hold
    ("num_tris", 2**31 - 1, "/tris"),
    ("num_glcmds", 2**31 - 1, "/glcmds"),
    ("num_skins", -1, "/num_skins"),
    ("num_xyz", -1, "/num_xyz"),
    ("num_st", -2**31, "/num_st"),
    ("num_frames", -1, "/num_frames"),
    ("ofs_frames", -4, "/frames"),
    ("ofs_tris", 2**31 - 1, "/tris"),
]


def refused_without_allocating(spec, data: bytes, path: str) -> None:
    """A lying header: parse raises at `path`, validate reports only that, both cheaply."""
    with allocation_peak() as peak:
        with pytest.raises(ParseError) as raised:
            spec.parse(data)
        report = modelgram.validate(data)
    assert peak.bytes < 16 * MiB
    assert raised.value.path == path and 0 <= raised.value.offset <= len(data)
    assert [(f.code, f.path) for f in report.findings] == [("STRUCT_UNREADABLE", path)]


@pytest.mark.parametrize("field, value, path", HOSTILE, ids=[f"{f}={v}" for f, v, _ in HOSTILE])
def test_hostile_header_is_refused_without_allocating(field, value, path):
    refused_without_allocating(SPEC, patched(SMALL_MD2, **{field: value}), path)


def test_largest_frame_record_without_frames_reads_and_validates_cheaply():
    # 40 + 4 * num_xyz is just under 2 GiB: a valid record type, and no frame to allocate.
    data = patched(SMALL_MD2, num_xyz=(2**31 - 1 - 40) // 4, num_frames=0)
    with allocation_peak() as peak:
        doc = SPEC.parse(data)
        rebuilt = SPEC.build(doc)
        codes = modelgram.validate(data).codes()
    assert peak.bytes < 16 * MiB
    assert rebuilt == data
    assert {"MD2_MAX_VERTS", "MD2_NO_FRAMES", "STRUCT_DERIVED_MISMATCH"} <= set(codes)
    assert "STRUCT_UNREADABLE" not in codes


# md3: fields of any section, by JSON pointer; surface offsets are relative to the surface
MD3_FIELDS = {f.path: f for f in campaign.header_fields(MD3, SMALL_MD3)}
MD3_HOSTILE = [
    # field, value, where the error must point
    ("/num_surfaces", 2**31 - 1, "/num_surfaces"),         # headers that cannot fit the file
    ("/num_surfaces", -1, "/num_surfaces"),
    ("/num_surfaces", 3, "/surfaces/2"),                   # one more than the file holds
    ("/ofs_surfaces", -1, "/surfaces/0"),
    ("/ofs_surfaces", 2**31 - 1, "/surfaces/0"),
    ("/surfaces/0/ofs_end", 0, "/surfaces/0/ofs_end"),      # the next surface is this one
    ("/surfaces/0/ofs_end", -108, "/surfaces/0/ofs_end"),
    ("/surfaces/0/ofs_end", -2**31, "/surfaces/0/ofs_end"),
    ("/surfaces/0/ofs_end", 2**31 - 1, "/surfaces/1"),     # the next surface is past the end
    ("/surfaces/0/num_frames", 2**31 - 1, "/surfaces/0/xyznormals"),   # xyznormals that lie
    ("/surfaces/1/num_frames", 2**28, "/surfaces/1/xyznormals"),
    ("/surfaces/0/num_verts", 2**31 - 1, "/surfaces/0/st"),
    ("/surfaces/1/num_verts", -1, "/surfaces/1/num_verts"),
    ("/surfaces/0/num_triangles", 2**31 - 1, "/surfaces/0/triangles"),
    ("/surfaces/1/num_shaders", (2**31 - 1) // 68, "/surfaces/1/shaders"),
    ("/surfaces/0/ofs_xyznormals", -2**31, "/surfaces/0/xyznormals"),  # before the file
    ("/surfaces/1/ofs_st", 2**31 - 1, "/surfaces/1/st"),
    ("/num_frames", 2**31 - 1, "/frames"),
    ("/num_tags", 2**31 - 1, "/tags"),
    ("/num_tags", -2**31, "/num_tags"),
]


def md3_patched(**fields) -> bytes:
    out = bytearray(SMALL_MD3)
    for path, value in fields.items():
        f = MD3_FIELDS[path]
        out[f.offset:f.offset + f.size] = value.to_bytes(f.size, "little", signed=f.signed)
    return bytes(out)


@pytest.mark.parametrize("field, value, path", MD3_HOSTILE,
                         ids=[f"{f[1:]}={v}" for f, v, _ in MD3_HOSTILE])
def test_hostile_md3_header_is_refused_without_allocating(field, value, path):
    refused_without_allocating(MD3, md3_patched(**{field: value}), path)


def test_md3_surface_frames_that_lie_without_vertices_read_cheaply():
    # 2**31 - 1 frames of no vertices are no bytes: the surface reads, and says it lies.
    data = md3_patched(**{"/surfaces/0/num_frames": 2**31 - 1, "/surfaces/0/num_verts": 0,
                          "/surfaces/0/num_triangles": 0})
    with allocation_peak() as peak:
        doc = MD3.parse(data)
        rebuilt = MD3.build(doc)
        report = modelgram.validate(data)
    assert peak.bytes < 16 * MiB
    assert rebuilt == data
    assert doc["surfaces"][0]["xyznormals"].shape == (2**31 - 1, 0)
    assert ("MD3_SURFACE_FRAMES", "/surfaces/0/num_frames") in [(f.code, f.path)
                                                                 for f in report.findings]
    assert "STRUCT_UNREADABLE" not in report.codes()


def test_md3_last_surface_ofs_end_that_lies_is_a_finding():
    # Nothing follows the last surface, so its ofs_end is not needed to read the file.
    data = md3_patched(**{"/surfaces/1/ofs_end": -8})
    doc = MD3.parse(data)
    assert MD3.build(doc) == data
    codes = modelgram.validate(data).codes()
    assert "STRUCT_BLOCK_PAST_END" in codes and "STRUCT_UNREADABLE" not in codes


# -- kept regressions ----------------------------------------------------------------------------

REGRESSION_FILES = sorted(p for p in REGRESSIONS.iterdir() if p.suffix != ".json")


def test_every_regression_input_states_its_findings():
    assert REGRESSION_FILES
    assert {p.stem for p in REGRESSION_FILES} == {p.stem for p in REGRESSIONS.glob("*.json")}


@pytest.mark.parametrize("path", REGRESSION_FILES, ids=lambda p: p.stem)
def test_fuzz_regression(path):
    expected = json.loads(path.with_suffix(".json").read_text())["findings"]
    report = modelgram.validate(path)
    assert [{"code": f.code, "path": f.path, "offset": f.offset} for f in report.findings] == expected
    # every cut of a small input; a larger one's every block edge (and a byte either side) and
    # random others: all 26,688 cuts of the 26 KB FBX took 100 s, a tenth of the suite
    cuts = "all" if path.stat().st_size <= ALL_CUTS_UP_TO else 3000
    result = campaign.run(path, mutations=100, truncations=cuts, seed=7, scene=True)
    assert result.ok, result.to_text()


ALL_CUTS_UP_TO = 8192      # bytes


@pytest.mark.parametrize("golden", ["golden_md4", "golden_mdr", "golden_mdr_compressed"])
def test_campaign_sample_of_the_spec_built_md4_and_mdr_files(golden):
    """No md4 or MDR file exists with a usable licence: the campaign runs on the golden files
    tests/md4_samples.py packs from the spec (the full campaign: 10,000 mutations each)."""
    data = getattr(md4_samples, golden)()
    result = campaign.run(data, mutations=150, truncations=60, seed=7,
                          format="md4" if golden == "golden_md4" else "mdr")
    assert result.ok, result.to_text()
