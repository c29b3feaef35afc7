"""What the FBX tests share: the corpus files of each encoding, names relative to the FBX
corpus, and the golden-report check."""

from __future__ import annotations

import json

import pytest

import modelgram
from conftest import CORPUS, GOLDEN, UPDATE_GOLDEN, corpus_files

FBX = CORPUS / "fbx"
ALL = [p for p in corpus_files("fbx", "*") if p.suffix.lower() == ".fbx"]
BINARY = [p for p in ALL if p.read_bytes()[:18] == b"Kaydara FBX Binary"]
ASCII = [p for p in ALL if p not in BINARY]


def rel(path) -> str:
    return str(path.relative_to(FBX))


def named(name: str):
    found = [p for p in ALL if p.name == name]
    if not found:
        pytest.skip(f"corpus file {name} not found under {FBX}")
    return found[0]


def matches_golden(path) -> None:
    """validate's whole report of a corpus file equals tests/golden/fbx/<name>.report.json
    (MODELGRAM_UPDATE_GOLDEN=1 writes it)."""
    report = modelgram.validate(path).to_json()
    report["file"] = rel(path)
    golden = GOLDEN / "fbx" / (path.name + ".report.json")
    if UPDATE_GOLDEN:
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(json.dumps(report, indent=2) + "\n")
    assert report == json.loads(golden.read_text())
