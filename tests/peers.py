"""Drivers for the independent implementations the differential tests compare against, one
each, so every test reads their output the same way."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

_TOTAL = re.compile(r"^(Meshes|Vertices|Faces|Nodes|Materials|Bones):\s+(\d+)", re.MULTILINE)
_MESH_ROW = re.compile(r"^\s+\d+ \(.*\): \[(\d+) / (\d+) / (\d+) \|", re.MULTILINE)


def assimp_info(path: Path) -> subprocess.CompletedProcess:
    """`assimp info` of a file, with its raw per-mesh listing (-r: a vertex per face corner)."""
    if shutil.which("assimp") is None:
        pytest.skip("the assimp command line tool (assimp-utils) is not installed")
    # assimp 5.2's tool takes the file first: `assimp info -r FILE` reads "-r" as the file.
    return subprocess.run(["assimp", "info", str(path), "-r"], capture_output=True, text=True,
                          errors="replace", timeout=60)


def assimp_counts(out: str) -> dict:
    """The totals of an `assimp info` report by name ("Meshes", "Faces", ...), and per mesh
    its (vertices, faces) in "per_mesh" and its bone count in "bones_per_mesh"."""
    totals = {k: int(v) for k, v in _TOTAL.findall(out)}
    rows = [tuple(map(int, row)) for row in _MESH_ROW.findall(out)]
    totals["per_mesh"] = [(v, f) for v, _, f in rows]
    totals["bones_per_mesh"] = [b for _, b, _ in rows]
    return totals
