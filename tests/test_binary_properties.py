"""What every binary grammar's strategies promise: a drawn document builds to bytes that parse
back to it and build again to the same bytes; per profile, it validates clean, and each of its
invalid variants (`fuzz.strategies.invalid_variants`) breaks exactly the one rule it targets.
The formats' own property modules test the rest."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

import modelgram
from modelgram.fuzz.strategies import documents, invalid_variants
from modelgram.runtime import registry

EXAMPLES = {"md2": 25, "md3": 15}       # per profile; md3's documents are larger
ROUND_TRIPS = {"md2": 60, "md3": 50}
CASES = [(fmt, profile) for fmt in EXAMPLES for profile in sorted(registry.get(fmt).profiles)]


def reproducible(examples: int):
    # Reproducible in CI; the fuzz campaign is where randomness explores.
    return settings(deadline=None, max_examples=examples, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.mark.parametrize("fmt", list(ROUND_TRIPS))
def test_build_and_parse_invert_each_other(fmt):
    spec = registry.get(fmt)

    @reproducible(ROUND_TRIPS[fmt])
    @given(documents(spec))
    def check(doc):
        data = spec.build(doc)
        assert spec.parse(data) == doc
        assert spec.build(spec.parse(data)) == data

    check()


@pytest.mark.parametrize("fmt, profile", CASES)
def test_drawn_documents_have_no_findings_and_each_rule_breaks_alone(fmt, profile):
    spec = registry.get(fmt)

    @reproducible(EXAMPLES[fmt])
    @given(documents(spec, profile=profile))
    def check(doc):
        report = modelgram.validate(spec.build(doc), format=fmt, profile=profile)
        assert report.findings == [], report.to_text()
        for code, variant in invalid_variants(doc, spec, profile=profile):
            report = modelgram.validate(spec.build(variant), format=fmt, profile=profile)
            assert report.codes() == [code], report.to_text()

    check()
