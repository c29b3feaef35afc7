"""Drivers for the independent implementations the differential tests compare against, one
each, so every test reads their output the same way."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

_TOTAL = re.compile(r"^(Meshes|Vertices|Faces|Nodes|Materials|Bones):\s+(\d+)", re.MULTILINE)
_MESH_ROW = re.compile(r"^\s+\d+ \(.*\): \[(\d+) / (\d+) / (\d+) \|", re.MULTILINE)


def system_assimp() -> str | None:
    """The system's assimp CLI (Debian's assimp-utils, 5.2.5), never the venv's: PyPI's
    cmeel-assimp (assimp 6) puts an `assimp` in the venv's bin, which an activated venv would
    put first on PATH."""
    venv = Path(sys.executable).parent.resolve()
    path = os.pathsep.join(p for p in os.environ.get("PATH", "").split(os.pathsep)
                           if p and Path(p).resolve() != venv)
    return shutil.which("assimp", path=path)


def assimp_commands() -> list[tuple[str, str]]:
    """(label, command) of the assimp CLIs here: assimp 6 from PyPI's cmeel-assimp (in this
    venv's bin), the system's assimp 5.2.5."""
    out = []
    venv = Path(sys.executable).parent / "assimp"
    if venv.exists():
        out.append(("assimp 6", str(venv)))
    system = system_assimp()
    if system:
        out.append(("assimp 5", system))
    return out


def assimp_info(path: Path) -> subprocess.CompletedProcess:
    """`assimp info` of a file (the system's 5.2.5), with its raw per-mesh listing (-r: a
    vertex per face corner)."""
    command = system_assimp()
    if command is None:
        pytest.skip("the assimp command line tool (assimp-utils) is not installed")
    # assimp 5.2's tool takes the file first: `assimp info -r FILE` reads "-r" as the file.
    return subprocess.run([command, "info", str(path), "-r"], capture_output=True, text=True,
                          errors="replace", timeout=60)


def assimp_counts(out: str) -> dict:
    """The totals of an `assimp info` report by name ("Meshes", "Faces", ...), and per mesh
    its (vertices, faces) in "per_mesh" and its bone count in "bones_per_mesh"."""
    totals = {k: int(v) for k, v in _TOTAL.findall(out)}
    rows = [tuple(map(int, row)) for row in _MESH_ROW.findall(out)]
    totals["per_mesh"] = [(v, f) for v, _, f in rows]
    totals["bones_per_mesh"] = [b for _, b, _ in rows]
    return totals


MIKKTSPACE = "mikktspace@1.1.1"       # Don McCurdy's WebAssembly build of MikkTSpace (npm)
_MIKKTSPACE_JS = """
const fs = require("fs");
const { generateTangents } = require("mikktspace");
const [dir] = process.argv.slice(2);
const read = (name) => { const b = fs.readFileSync(`${dir}/${name}`);
  return new Float32Array(b.buffer, b.byteOffset, b.length / 4); };
const t = generateTangents(read("position"), read("normal"), read("texcoord"));
fs.writeFileSync(`${dir}/tangent`, Buffer.from(t.buffer, t.byteOffset, t.byteLength));
"""


def mikktspace(positions: np.ndarray, normals: np.ndarray, texcoords: np.ndarray,
               workdir: Path) -> np.ndarray:
    """MikkTSpace's (k, 4) tangents of unindexed triangles (3 corners a triangle, in order),
    from the npm package run by node; installed into `workdir` on first use."""
    for tool in ("node", "npm"):
        if shutil.which(tool) is None:
            pytest.skip(f"{tool} (for npm's {MIKKTSPACE}) is not installed")
    package = workdir / "node_modules" / "mikktspace"
    if not package.exists():
        workdir.mkdir(parents=True, exist_ok=True)
        (workdir / "package.json").write_text('{"private": true}\n')
        done = subprocess.run(["npm", "install", "--no-audit", "--no-fund", "--loglevel=error",
                               MIKKTSPACE], cwd=workdir, capture_output=True, text=True,
                              timeout=300)
        if done.returncode:
            pytest.skip(f"npm install {MIKKTSPACE} failed: {done.stderr.strip()[-200:]}")
    (workdir / "tangents.js").write_text(_MIKKTSPACE_JS)
    for name, values in (("position", positions), ("normal", normals), ("texcoord", texcoords)):
        (workdir / name).write_bytes(np.ascontiguousarray(values, np.float32).tobytes())
    subprocess.run(["node", "tangents.js", str(workdir)], cwd=workdir, check=True, timeout=120)
    return np.frombuffer((workdir / "tangent").read_bytes(), np.float32).reshape(-1, 4)


def ufbx_child(script: str, paths) -> dict:
    """The JSON a script prints after reading `paths` with ufbx (PyPI) in a child process
    (ufbx 0.0.5's bindings crash on free and on exit: the script frees nothing and leaves with
    os._exit); skipped where ufbx is not installed."""
    import importlib.util
    import json
    import sys
    if importlib.util.find_spec("ufbx") is None:
        pytest.skip("ufbx (PyPI) is not installed")
    run = subprocess.run([sys.executable, "-c", script, *map(str, paths)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    return json.loads(run.stdout)
