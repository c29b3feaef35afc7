"""Robustness (STYLE.md point 10): truncated, mutated and hostile md2 input gives findings or
modelgram's own located error; never a foreign exception, a hang or a big allocation.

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

import pytest

import modelgram
from modelgram.fuzz import campaign
from modelgram.fuzz.campaign import allocation_peak
from modelgram.fuzz.strategies import minimal_document
from modelgram.runtime import binary, registry
from modelgram.runtime.errors import ParseError

SPEC = registry.get("md2")
CORPUS = Path(__file__).parents[2] / "shared" / "corpus"
SAMPLES = {"faerie": CORPUS / "md2" / "assimp" / "faerie.md2",
           "zero_numvertices": CORPUS / "md2" / "assimp" / "broken" / "malformed_zero_numvertices.md2"}
REGRESSIONS = Path(__file__).parent / "fuzz_regressions"
HEADER = {sc.name: 4 * i for i, sc in enumerate(SPEC.grammar.header.subcons)}   # 17 x int32
MiB = 1 << 20
SMALL_MD2 = SPEC.build(minimal_document(SPEC))       # 1 vertex, triangle, st and frame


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


def test_truncation_sample_includes_every_block_boundary():
    points = campaign.truncation_points(SPEC, SMALL_MD2, 20, random.Random(0))
    doc = SPEC.parse(SMALL_MD2)
    edges = {SPEC.grammar.header_size}
    for b in SPEC.grammar.blocks:
        edges |= {doc[b.offset], doc[b.offset] + doc[b.name].nbytes}
    assert edges - {len(SMALL_MD2)} <= set(points)
    assert len(points) == len(set(points)) == 20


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


# -- hostile headers -----------------------------------------------------------------------------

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


@pytest.mark.parametrize("field, value, path", HOSTILE, ids=[f"{f}={v}" for f, v, _ in HOSTILE])
def test_hostile_header_is_refused_without_allocating(field, value, path):
    data = patched(SMALL_MD2, **{field: value})
    with allocation_peak() as peak:
        with pytest.raises(ParseError) as raised:
            SPEC.parse(data)
        report = modelgram.validate(data)
    assert peak.bytes < 16 * MiB
    assert raised.value.path == path and 0 <= raised.value.offset <= len(data)
    assert [(f.code, f.path) for f in report.findings] == [("STRUCT_UNREADABLE", path)]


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


# -- kept regressions ----------------------------------------------------------------------------

REGRESSION_FILES = sorted(REGRESSIONS.glob("*.md2"))


def test_every_regression_input_states_its_findings():
    assert REGRESSION_FILES
    assert {p.stem for p in REGRESSION_FILES} == {p.stem for p in REGRESSIONS.glob("*.json")}


@pytest.mark.parametrize("path", REGRESSION_FILES, ids=lambda p: p.stem)
def test_fuzz_regression(path):
    expected = json.loads(path.with_suffix(".json").read_text())["findings"]
    report = modelgram.validate(path)
    assert [{"code": f.code, "path": f.path, "offset": f.offset} for f in report.findings] == expected
    result = campaign.run(path, mutations=100, truncations="all", seed=7)
    assert result.ok, result.to_text()
