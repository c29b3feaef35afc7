"""Properties of the text engine on md5 documents drawn from the grammars and their rules
(fuzz/text_strategies.py), and a seeded sample of the text robustness campaign."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import modelgram
from modelgram.fuzz import campaign
from modelgram.fuzz.strategies import documents as any_documents
from modelgram.fuzz.text_strategies import documents
from modelgram.runtime import registry
from modelgram.runtime.catalogue import Severity
from modelgram.runtime.text import FLOAT, INT, Several, Table, Vec

FORMATS = ("md5mesh", "md5anim", "md5camera")
SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
CORPUS = Path(__file__).parents[2] / "shared" / "corpus" / "md5"


@pytest.mark.parametrize("fmt", FORMATS)
def test_canonical_write_parses_back_equal_and_rewrites_the_same_bytes(fmt):
    spec = registry.get(fmt)

    @SETTINGS
    @given(documents(fmt))
    def check(doc):
        data = spec.build(doc)
        parsed = spec.parse(data)
        assert parsed == doc
        assert spec.build(parsed) == data

    check()


@pytest.mark.parametrize("fmt", FORMATS)
def test_drawn_documents_have_no_error_findings(fmt):
    @SETTINGS
    @given(documents(fmt))
    def check(doc):
        report = modelgram.validate(doc)
        assert [f.message for f in report.findings if f.severity == Severity.ERROR] == []

    check()


@settings(max_examples=5, deadline=None)
@given(any_documents("md5camera"))
def test_documents_dispatches_text_formats(doc):
    assert doc.format == "md5camera"


def _tables(grammar_elements, data, path=""):
    """(pointer, Table, rows) of every table in document data, Repeats' included."""
    from modelgram.runtime.text import IfPresent, Repeat
    for e in grammar_elements:
        if isinstance(e, Table):
            yield f"{path}/{e.name}", e, data[e.name]
        elif isinstance(e, IfPresent):
            yield from _tables(e.elements, data, path)
        elif isinstance(e, Repeat):
            for i, item in enumerate(data.get(e.name, [])):
                yield from _tables(e.elements, item, f"{path}/{e.name}/{i}")


@pytest.mark.parametrize("fmt", FORMATS)
def test_an_edit_of_one_table_cell_changes_exactly_one_line(fmt):
    spec = registry.get(fmt)

    @SETTINGS
    @given(documents(fmt), st.data())
    def check(doc, data):
        text = spec.build(doc)
        parsed = spec.parse(text)
        cells = [(t, rows, c) for _, t, rows in _tables(spec.grammar.elements, parsed.data)
                 if len(rows) for c in t.columns if c.kind in (INT, FLOAT)]
        if not cells:
            return
        table, rows, column = data.draw(st.sampled_from(cells))
        r = data.draw(st.integers(0, len(rows) - 1))
        cell = (r, data.draw(st.integers(0, column.n - 1))) if isinstance(column, (Vec, Several)) \
            else r
        old = rows[column.name][cell]
        # a float stays one of six decimals, so the edited text reads back exactly
        rows[column.name][cell] = old + 1 if column.kind == INT else round(float(old) + 1, 6)
        edited = spec.build(parsed)
        before, after = text.split(b"\n"), edited.split(b"\n")
        assert len(before) == len(after)
        assert sum(a != b for a, b in zip(before, after)) == 1
        assert spec.parse(edited) == parsed

    check()


# -- a seeded sample of the text campaign --------------------------------------------------------

SAMPLES = [CORPUS / "assimp" / "SimpleCube.md5mesh",
           CORPUS / "assimp" / "broken" / "InvalidCameraCut.md5camera",
           CORPUS / "assimp" / "broken" / "empty.md5mesh",
           CORPUS / "unvanquished" / "rifle" / "rifle_view_fire.md5anim"]


@pytest.mark.parametrize("path", SAMPLES, ids=lambda p: p.name)
def test_seeded_text_campaign_sample(path):
    if not path.is_file():
        pytest.skip(f"shared corpus file not found at {path}")
    small = path.stat().st_size < 10_000
    result = campaign.run(path, mutations=300 if small else 60,
                          truncations="all" if small else 40, seed=7)
    assert result.ok, result.to_text()
    assert result.inputs >= 1


def test_text_mutations_cover_every_kind():
    text = 'MD5Version 10\ncommandline "x"\njoints {\n"a" -1 ( 0 0 0 ) ( 0 0 0 )\n}\n'
    grammar = registry.get("md5mesh").grammar
    tokens = campaign.text_tokens(grammar, text)
    rng = random.Random(1)
    labels = " ".join(campaign.mutate_text(rng, text, tokens)[1] for _ in range(300))
    for word in ("delete", "duplicate", "->", "quote", "remove '{'", "remove '}'"):
        assert word in labels


def test_a_huge_integer_in_a_table_is_a_located_parse_error():
    """It once escaped as numpy's OverflowError."""
    data = (b'MD5Version 10\ncommandline ""\nnumJoints 1\nnumMeshes 0\njoints {\n'
            b'\t"a" 99999999999999999999999 ( 0 0 0 ) ( 0 0 0 )\n}\n')
    with pytest.raises(modelgram.ModelgramError) as e:
        registry.get("md5mesh").parse(data)
    assert (e.value.line, e.value.column) == (6, 6)
    report = modelgram.validate(data)
    assert "STRUCT_UNREADABLE" in report.codes()
