"""md2 properties that come from the grammar and the rules (STYLE.md point 9).

Documents drawn by `fuzz.strategies` (valid by construction, derived fields computed for the
canonical layout without the engine) round-trip byte-exactly and validate clean; build derives
what they leave out; every rule can be broken alone; and every limit gives no finding at max-1
and max and exactly its own finding at max+1. The limit tests build their documents directly,
so they do not depend on what hypothesis happens to draw.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, find, given, settings

import modelgram
from modelgram.fuzz.strategies import (
    documents, invalid_variants, minimal_document, scenes,
)
from modelgram.runtime import registry
from modelgram.schemas.md2.scene import from_scene

SPEC = registry.get("md2")
GRAMMAR = SPEC.grammar
DERIVED = sorted(GRAMMAR.derived_fields())
HEADER_OFFSET = dict(zip([sc.name for sc in GRAMMAR.header.subcons],
                         np.cumsum([0] + [sc.sizeof() for sc in GRAMMAR.header.subcons]).tolist()))

# Reproducible in CI; the fuzz campaign is where randomness explores.
PROPERTY = settings(deadline=None, max_examples=60, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])
PROFILES = sorted(SPEC.profiles)
# For finding one kind of example: the first found will do, no shrinking.
SEARCH = settings(max_examples=300, derandomize=True, database=None,
                  phases=[Phase.generate], suppress_health_check=list(HealthCheck))


def validate(data, profile=None):
    return modelgram.validate(data, format="md2", profile=profile)


# -- round trips ---------------------------------------------------------------------------------

@PROPERTY
@given(documents(SPEC))
def test_build_derives_what_a_document_leaves_out(doc):
    data = SPEC.build(doc)
    assert len(data) == doc[GRAMMAR.end]
    assert SPEC.parse(SPEC.build(doc.without(*DERIVED))) == doc
    parsed = SPEC.parse(data)           # with the layout it was read with in meta
    assert SPEC.build(parsed.without(*DERIVED)) == data


# -- validity ------------------------------------------------------------------------------------

def test_every_rule_has_a_variant_that_breaks_it_alone():
    # Zero vertices or st coordinates also put the triangles' indices out of range, so those
    # two Positive rules never fire alone; every other code must have a variant.
    doc = find(documents(SPEC, profile="strict"),
               lambda d: len(d["skins"]) and len(d["glcmds"]) > 1, settings=SEARCH)
    codes = {code for code, _ in invalid_variants(doc, SPEC, profile="strict")}
    every = {c.code for c in SPEC.codes}
    assert codes == every - {"MD2_NO_VERTICES", "MD2_NO_ST"}


# -- limits at max-1, max, max+1 -----------------------------------------------------------------

def _profiles_for(limit) -> tuple[list[str], list[str]]:
    selecting = [p for p in PROFILES if set(limit.tiers) & SPEC.profiles[p]]
    return selecting, [p for p in PROFILES if p not in selecting]


@pytest.mark.parametrize("limit", SPEC.limits, ids=lambda limit: limit.code)
def test_limit_boundary(limit):
    top = limit.limit - 1 if limit.inclusive else limit.limit       # largest allowed value
    below, at, over = (SPEC.build(minimal_document(SPEC, **{limit.field: value}))
                       for value in (top - 1, top, top + 1))
    assert SPEC.parse(at)[limit.field] == top
    selecting, others = _profiles_for(limit)
    assert selecting, f"no profile selects {limit.code}"
    for profile in selecting:
        assert validate(below, profile).findings == []
        assert validate(at, profile).findings == []
        report = validate(over, profile)
        assert report.codes() == [limit.code], report.to_text()
        (finding,) = report.findings
        assert finding.severity == limit.severity
        assert (finding.path, finding.offset) == ("/" + limit.field, HEADER_OFFSET[limit.field])
    for profile in others:          # a tier the profile leaves out is not checked at all
        assert validate(over, profile).findings == []


# -- the strategy's edge mode ---------------------------------------------------------------------

@pytest.mark.parametrize("condition", [
    lambda d: d["num_skins"] == 32,
    lambda d: any(len(name) == 15 for name in d["frames"]["name"]),
    lambda d: bool(np.isin(d["st"]["s"], [-32768, 32767]).any()),
], ids=["skins at the 32 limit", "a 15-byte frame name", "an int16 extreme st"])
def test_edge_mode_draws_extremes(condition):
    find(documents(SPEC), condition, settings=SEARCH)


# -- scenes --------------------------------------------------------------------------------------

@PROPERTY
@given(scenes(max_vertices=10, max_faces=10))
def test_drawn_scenes_encode_to_valid_md2(scene):
    doc = from_scene(scene)
    report = validate(SPEC.build(doc))
    assert report.errors == 0, report.to_text()
    mesh = scene.meshes[0]
    assert doc["num_tris"] == len(mesh.faces)
    assert doc["num_frames"] == max(1, len(mesh.morph_targets))
