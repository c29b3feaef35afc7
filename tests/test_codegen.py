"""Generated files are current: docs/CODES.md is what codegen renders from the catalogue, the
format index what it renders from the registrations (and the registry uses it to import one
format's package, not all)."""

import subprocess
import sys

from modelgram.codegen import codes_doc, format_index_render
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


def test_format_index_is_current():
    assert format_index_render.TARGET.read_text(encoding="utf-8") == format_index_render.render(), \
        "codegen/format_index.py is stale: run `python -m modelgram.codegen.format_index_render`"


def test_a_file_with_a_magic_number_imports_its_format_alone(tmp_path):
    """Detecting an md2 by its magic, getting a format by extension: no other format's
    package (and no other engine) is imported, so `modelgram info` starts quickly."""
    from conftest import CORPUS
    probe = ("import sys, modelgram\n"
             "from modelgram.runtime import registry\n"
             "data = open(sys.argv[1], 'rb').read()\n"
             "assert registry.detect(data[:4096], sys.argv[1]).id == 'md2'\n"
             "assert registry.get('.md3').id == 'md3'\n"
             "print(sorted(m for m in sys.modules if m.startswith('modelgram.schemas.')\n"
             "             and m.count('.') == 2))\n")
    run = subprocess.run([sys.executable, "-c", probe, str(CORPUS / "md2" / "assimp" / "faerie.md2")],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "['modelgram.schemas.md2', 'modelgram.schemas.md3']"
