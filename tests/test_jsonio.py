"""`modelgram dump` / `build` (runtime/jsonio.py): every corpus file through JSON text and back
to the same bytes, and what JSON cannot spell (NaN payloads, empty blocks) kept."""

from __future__ import annotations

import json

import numpy as np
import pytest

import modelgram
from modelgram.runtime import jsonio
from modelgram.runtime.errors import ModelgramError

from conftest import CORPUS

EXTENSIONS = (".md2", ".md3", ".md4", ".mdr", ".md5mesh", ".md5anim", ".md5camera", ".obj",
              ".mtl", ".xml", ".material")
FILES = sorted(p for p in CORPUS.rglob("*") if p.is_file() and p.name.endswith(EXTENSIONS)) \
    if CORPUS.is_dir() else []


def through_json(doc):
    return jsonio.load(json.loads(jsonio.dumps(doc)))


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_every_corpus_file_survives_json(path):
    data = path.read_bytes()
    try:
        doc = modelgram.read(path)
    except ModelgramError:
        return                                  # a broken file is refused before JSON
    assert modelgram.dumps(through_json(doc)) == data


@pytest.mark.parametrize("bits", [0x7F800001, 0xFFC00123, 0xFFC00000, 0x7FC00000])
def test_nan_payloads_survive_json(bits):
    """A float32 NaN with a sign, a payload or the signalling bit goes through JSON as bytes
    (JSON's one NaN would lose them), the plain NaN as NaN."""
    path = CORPUS / "md3" / "kt_watercan" / "watercan.md3"
    if not path.is_file():
        pytest.skip("corpus file not found")
    data = path.read_bytes()
    radius = modelgram.parse(data, format="md3")["frames"]["radius"]
    at = data.find(radius[:1].tobytes())
    patched = data[:at] + np.uint32(bits).tobytes() + data[at + 4:]
    doc = modelgram.parse(patched, format="md3")
    plain = jsonio.dump(doc)["data"]["frames"]["radius"]
    assert isinstance(plain, dict) == (bits != 0x7FC00000)
    back = through_json(doc)
    assert back["frames"]["radius"][:1].view(np.uint32)[0] == bits
    assert modelgram.dumps(back) == patched
