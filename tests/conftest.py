"""Shared test fixtures. The corpus is read in place from ../shared/corpus, never copied."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO.parent / "shared" / "corpus"
GOLDEN = Path(__file__).resolve().parent / "golden"
UPDATE_GOLDEN = os.environ.get("MODELGRAM_UPDATE_GOLDEN") == "1"
WATCHDOG = 10.0         # seconds before a hostile input counts as a hang (none takes one)


def watchdog(seconds: float = WATCHDOG):
    """Stops what runs inside after `seconds` with campaign.Hang: a test of hostile input fails
    on a hang instead of never ending. It catches runaway work; it is not a claim about speed."""
    from modelgram.fuzz.campaign import deadline
    return deadline(seconds)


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


@pytest.fixture(scope="module")
def impasse():
    """assimp in process. importorskip, widened: without libassimp impasse fails to import
    with its own error."""
    try:
        import impasse
    except Exception as e:  # noqa: BLE001 - any failure to import means "not available"
        pytest.skip(f"impasse or libassimp (assimp) not available: {e}")
    return impasse


# (importorskip says "could not import 'collada'" for pycollada)
PEERS = ("assimp", "impasse", "kaitai", "ufbx", "pycollada", "'collada'", "trimesh", "npm",
         "ogre", "opencollada")


def pytest_runtest_makereport(item, call):
    """In CI (MODELGRAM_REQUIRE_PEERS=1) a test skipped because an independent implementation
    is missing fails instead: CI installs them, so their absence is a broken set-up."""
    if os.environ.get("MODELGRAM_REQUIRE_PEERS") != "1" or call.excinfo is None:
        return None
    if call.excinfo.errisinstance(pytest.skip.Exception):
        reason = str(call.excinfo.value).lower()
        if any(peer in reason for peer in PEERS):
            from _pytest.reports import TestReport
            report = TestReport.from_item_and_call(item, call)
            report.outcome = "failed"
            report.longrepr = f"required peer missing in CI: {reason}"
            return report
    return None
