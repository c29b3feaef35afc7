"""The mutation campaign (fuzz/campaign.py) on every corpus COLLADA file, with its XML-aware
mutations (attributes replaced, deleted or doubled; elements deleted or duplicated; numbers
corrupted; byte flips) and truncations at lines and tags: each input parsed, mapped to the
scene, rebuilt and validated gives a document, a scene, findings or modelgram's own located
error; never a foreign exception, a warning, a hang or an allocation past the campaign's
limit (64 MiB)."""

from __future__ import annotations

import random

import pytest

from modelgram.fuzz import campaign

from conftest import CORPUS

COLLADA_FILES = sorted(p for p in (CORPUS / "collada").rglob("*") if p.suffix.lower() == ".dae")


@pytest.mark.parametrize("path", COLLADA_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_the_mutation_campaign_finds_no_failures(path, tmp_path):
    big = path.stat().st_size > 200_000              # a second or so an input: fewer of them
    result = campaign.run(path, mutations=8 if big else 24, truncations=4 if big else 8,
                          seed=15, save_dir=tmp_path, scene=True, slow_seconds=60)
    assert result.ok, result.to_text()
    assert result.inputs > 10


def test_xml_mutations_edit_what_they_say():
    data = b'<a x="1"><b y="2.5">3 4</b><c/></a>'
    elements = campaign.xml_elements(data)
    assert sorted(elements) == [(0, len(data)), (9, 27), (27, 31)]
    rng = random.Random(3)
    said = []
    for _ in range(200):
        mutated, how = campaign.mutate_xml(rng, data, elements)
        said += how.split("; ")
    for kind in ("element at 9 deleted", "element at 27 x 2", "@y at 11 twice",
                 "@x at 2 deleted", "'2.5' -> ", "@x at 2 = b''"):
        assert any(s.startswith(kind) for s in said), kind
