"""What every binary grammar's strategies promise, per format and profile: a drawn document
validates clean, and each of its invalid variants (`fuzz.strategies.invalid_variants`) breaks
exactly the one rule it targets. The formats' own property modules test the rest."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

import modelgram
from modelgram.fuzz.strategies import documents, invalid_variants
from modelgram.runtime import registry

EXAMPLES = {"md2": 25, "md3": 15}       # per profile; md3's documents are larger
CASES = [(fmt, profile) for fmt in EXAMPLES for profile in sorted(registry.get(fmt).profiles)]


def per_profile(fmt: str):
    # Reproducible in CI; the fuzz campaign is where randomness explores.
    return settings(deadline=None, max_examples=EXAMPLES[fmt], derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.mark.parametrize("fmt, profile", CASES)
def test_drawn_documents_have_no_findings_and_each_rule_breaks_alone(fmt, profile):
    spec = registry.get(fmt)

    @per_profile(fmt)
    @given(documents(spec, profile=profile))
    def check(doc):
        report = modelgram.validate(spec.build(doc), format=fmt, profile=profile)
        assert report.findings == [], report.to_text()
        for code, variant in invalid_variants(doc, spec, profile=profile):
            report = modelgram.validate(spec.build(variant), format=fmt, profile=profile)
            assert report.codes() == [code], report.to_text()

    check()
