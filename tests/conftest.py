"""Shared test fixtures. The corpus is read in place from ../shared/corpus, never copied."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO.parent / "shared" / "corpus"
GOLDEN = Path(__file__).resolve().parent / "golden"
UPDATE_GOLDEN = os.environ.get("MODELGRAM_UPDATE_GOLDEN") == "1"


def corpus_files(fmt: str, pattern: str) -> list[Path]:
    return sorted((CORPUS / fmt).rglob(pattern)) if (CORPUS / fmt).is_dir() else []


def require_corpus(fmt: str) -> Path:
    path = CORPUS / fmt
    if not path.is_dir():
        pytest.skip(f"shared corpus not found at {path}")
    return path


@pytest.fixture
def faerie() -> Path:
    return require_corpus("md2") / "assimp" / "faerie.md2"


@pytest.fixture
def broken_md2() -> Path:
    return require_corpus("md2") / "assimp" / "broken" / "malformed_zero_numvertices.md2"
