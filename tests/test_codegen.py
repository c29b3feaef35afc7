"""Generated files are current: docs/CODES.md is what codegen renders from the catalogue."""

from modelgram.codegen import codes_doc
from modelgram.runtime import catalogue


def test_codes_doc_is_current():
    assert codes_doc.TARGET.read_text(encoding="utf-8") == codes_doc.render(), \
        "docs/CODES.md is stale: run `python -m modelgram.codegen.codes_doc`"


def test_every_code_is_unique_and_documented():
    codes = catalogue.all_codes()
    assert len(codes) == len(set(codes))
    for c in codes.values():
        assert c.code.isupper() and c.doc and c.pass_name
        text = codes_doc.render()
        assert f"`{c.code}`" in text
