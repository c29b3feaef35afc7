"""Ogre XML benchmark: modelgram against assimp, parse + bind of a .mesh.xml.

    python bench/ogre.py                      # facial.mesh.xml and a 200k-vertex synthetic mesh
    python bench/ogre.py --quick              # smoke run: a 20k-vertex synthetic, fewer repeats
    python bench/ogre.py --vertices 500000    # other synthetic sizes (repeatable); --no-memory

Cases: the corpus's largest mesh.xml (OGRE's facial.mesh.xml: 5 submeshes, 1830 vertices,
3004 triangles, 22 poses) and a synthetic displaced torus (positions, normals, one texcoord,
triangles; fixed seed) written once by modelgram's own `save` into build/bench/ogre/ (the name
carries the size and the generator's version). Each peer, in this process, one after another,
from the file's bytes in memory; a time is the best of several repeats, each after a
gc.collect():

* modelgram: `spec.parse(data)` (lxml, then the record columns: regular records read from the
  bytes by one regex a run, the rest by XPath on the tree; numpy conversion) + the arrays of
  every submesh: positions, normals, texcoords, faces (contiguous copies out of the record
  arrays); also with the byte scan off (`xml.BYTE_SCAN = False`: every column by XPath, as
  before the scan), for the record.
* assimp (impasse): aiImportFileFromMemory without post-processing, positions, normals, uvs
  copied out through cffi (assimp gives one vertex per face corner, so its faces are 0..3F-1:
  checked against its own faces, not timed); and the same with impasse's mesh.faces accessor.

Every peer's arrays are checked against modelgram's, per face corner. Peak memory: the RSS
high-water of one parse + bind, each peer in a fresh process (tracemalloc cannot see
assimp's C++ heap). Targets are printed PASS/MISS, never asserted. Set-up: bench/README.md.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import io
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

from modelgram.runtime import api, registry
from modelgram.schemas.ogre.rules import first, items, records
from modelgram.runtime.scene import Mesh, Scene
from modelgram.runtime import xml
from modelgram.runtime.xml import parse_tree

from _kaitai import Unavailable
import _calls as calls
from _common import Table, Target, attempt, best_of, load_assimp, max_diff, mib, peak_rss, \
    print_report, seconds

REPO = Path(__file__).resolve().parents[1]
FACIAL = REPO.parent / "shared" / "corpus" / "ogre" / "ogre-media" / "models" / "facial.mesh.xml"
OUT = REPO / "build" / "bench" / "ogre"
GENERATOR = 2                       # bump when the synthetic mesh changes
SPEC = registry.get("ogre_mesh")

VS_ASSIMP = Target("modelgram / assimp", at_most=2)
# an lxml tree alone is ~10x the file: the target is against assimp's own peak
MEMORY = Target("modelgram / assimp peak", at_most=2)


# -- the synthetic mesh ---------------------------------------------------------------------------

def torus(vertices: int, seed: int = 6) -> Scene:
    """A displaced torus of about `vertices` vertices, two triangles a quad."""
    rows = max(8, int(np.sqrt(vertices / 4)))
    cols = max(8, vertices // rows)
    u, v = np.meshgrid(np.arange(rows) / rows * 2 * np.pi, np.arange(cols) / cols * 2 * np.pi,
                       indexing="ij")
    rng = np.random.default_rng(seed)
    r = 1 + 0.02 * rng.standard_normal(u.shape)
    ring = 3 + r * np.cos(v)
    positions = np.stack([ring * np.cos(u), ring * np.sin(u), r * np.sin(v)], -1).reshape(-1, 3)
    normals = np.stack([np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)], -1).reshape(-1, 3)
    uv = np.stack([u / (2 * np.pi), v / (2 * np.pi)], -1).reshape(-1, 2)
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a, b = i * cols + j, ((i + 1) % rows) * cols + j
    c, d = ((i + 1) % rows) * cols + (j + 1) % cols, i * cols + (j + 1) % cols
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([a, c, d], -1).reshape(-1, 3)])
    return Scene(meshes=[Mesh("torus", positions.round(6), faces, normals=normals.round(6),
                              texcoords=[uv.round(6)])])


def synthetic(vertices: int) -> Path:
    path = OUT / f"torus-v{vertices}-g{GENERATOR}.mesh.xml"
    if not path.is_file():
        OUT.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.mesh.xml")
        api.save(torus(vertices), tmp)
        tmp.rename(path)
    return path


# -- modelgram ------------------------------------------------------------------------------------

def modelgram_arrays(data: bytes) -> list[dict]:
    """parse + every submesh's positions, normals, texcoords (set 0) and faces. Each dict keeps
    the document (freeing the lxml tree is not timed, as assimp's scene is kept too)."""
    doc = SPEC.parse(data)
    shared = first(doc.data, "sharedgeometry")
    out = []
    for sub in items(first(doc.data, "submeshes"), "submesh"):
        geometry = shared if sub.get("@usesharedvertices", "true") == "true" else first(sub, "geometry")
        columns = {}
        for buffer in items(geometry, "vertexbuffer"):
            v = records(buffer, "vertex")
            for name in v.dtype.names:
                columns.setdefault(name, v[name])
        out.append({"positions": np.ascontiguousarray(columns["position"]),
                    "normals": np.ascontiguousarray(columns["normal"]),
                    "texcoords": np.ascontiguousarray(columns["texcoord_0"][:, :2])
                    if "texcoord_0" in columns else None,
                    "faces": np.ascontiguousarray(records(first(sub, "faces"), "face")["v"]),
                    "doc": doc})
    return out


def modelgram_scene(data: bytes):
    return SPEC.scene_module().to_scene(SPEC.parse(data))


def edited(data: bytes, every: bool):
    """The parsed document with one position moved, or every position of every vertex buffer
    (the writer's two cases: a value spliced in, whole runs rendered from their bytes)."""
    doc = SPEC.parse(data)
    shared = first(doc.data, "sharedgeometry")
    buffers = [b for g in [shared] + [first(s, "geometry") for s in
                                      items(first(doc.data, "submeshes"), "submesh")] if g
               for b in items(g, "vertexbuffer") if "position" in records(b, "vertex").dtype.names]
    for b in buffers if every else buffers[:1]:
        position = records(b, "vertex")["position"]
        if every:
            position *= 2.0
        else:
            position[len(position) // 2, 1] += 1.0
    return doc


# -- assimp ---------------------------------------------------------------------------------------

def assimp_arrays(impasse, ffi, data: bytes, faces: bool = False) -> list[dict]:
    """One vertex per face corner (float32), copied out through cffi; faces 0..3F-1 unless
    `faces`: then through impasse's mesh.faces (one Python object a face)."""
    scene = impasse.load(io.BytesIO(data), file_type="mesh.xml", processing=0)
    out = []
    for m in scene.meshes:
        s = m.struct
        n = s.mNumVertices

        def floats(ptr, width):
            if ptr == ffi.NULL:
                return None
            return np.frombuffer(ffi.buffer(ptr, 12 * n), np.float32).reshape(n, 3)[:, :width].copy()
        out.append({"positions": floats(s.mVertices, 3), "normals": floats(s.mNormals, 3),
                    "texcoords": floats(s.mTextureCoords[0], 2),
                    "faces": np.asarray(m.faces) if faces else
                    np.arange(3 * s.mNumFaces, dtype=np.int64).reshape(-1, 3),
                    "struct": s, "scene": scene})      # the scene owns the struct
    return out


def assimp_faces_check(ffi, theirs: list[dict]) -> str | None:
    """The faces the timed row assumes (0..3F-1), against assimp's own."""
    face = np.dtype([("count", "<u4"), ("pad", "<u4"), ("indices", "<u8")])      # aiFace
    for k, m in enumerate(theirs):
        s = m["struct"]
        raw = np.frombuffer(ffi.buffer(s.mFaces, face.itemsize * s.mNumFaces), face)
        if (raw["count"] != 3).any():
            return f"mesh {k}: assimp has faces of other than 3 corners"
        for f in np.unique(np.linspace(0, s.mNumFaces - 1, 500).astype(int)).tolist():
            got = list(ffi.cast("unsigned int *", int(raw["indices"][f]))[0:3])
            if got != [3 * f, 3 * f + 1, 3 * f + 2]:
                return f"mesh {k}: assimp's face {f} is {got}, not 3f..3f+2"
    return None


def corner_diff(ours: list[dict], theirs: list[dict]) -> dict[str, float]:
    """Max |difference| per stream, per face corner (assimp flips v to a bottom-left origin)."""
    if len(ours) != len(theirs):
        return {"meshes": float("inf")}
    diffs = {"positions": 0.0, "normals": 0.0, "texcoords": 0.0}
    for o, t in zip(ours, theirs):
        corners = o["faces"].ravel()
        tf = t["faces"].ravel()
        diffs["positions"] = max(diffs["positions"], max_diff(t["positions"][tf], o["positions"][corners]))
        diffs["normals"] = max(diffs["normals"], max_diff(t["normals"][tf], o["normals"][corners]))
        if o["texcoords"] is not None:
            flipped = o["texcoords"][corners] * [1, -1] + [0, 1]
            diffs["texcoords"] = max(diffs["texcoords"], max_diff(t["texcoords"][tf], flipped))
    return diffs


# -- memory: one peer in a fresh process ----------------------------------------------------------

def memory_child(peer: str, path: Path) -> int:
    data = path.read_bytes()
    warm = synthetic(64).read_bytes()          # small: its pages are not the measured load's
    if peer == "modelgram":
        load = modelgram_arrays
    else:
        impasse, ffi = load_assimp()

        def load(d):
            return assimp_arrays(impasse, ffi, d)
    load(warm)                                  # imports and caches are not counted
    peak, _ = peak_rss(load, data)
    print(json.dumps({"peak": peak}))
    return 0


def memory_of(peer: str, path: Path) -> int | str:
    proc = subprocess.run([sys.executable, __file__, "--memory-child", peer, str(path)],
                          capture_output=True, text=True)
    if proc.returncode:
        return f"failed: {(proc.stderr.strip().splitlines() or ['?'])[-1]}"
    return json.loads(proc.stdout.strip().splitlines()[-1])["peak"]


# -- the run --------------------------------------------------------------------------------------

def run_case(name: str, path: Path, repeats: int, memory: bool, table: Table, notes: list,
             checks: list) -> None:
    data = path.read_bytes()
    ours = modelgram_arrays(data)
    vertices = sum(len(m["positions"]) for m in ours)
    triangles = sum(len(m["faces"]) for m in ours)
    case = f"{name} ({len(data) / 2**20:.1f} MiB, {len(ours)} submeshes, {vertices:,} v, {triangles:,} tris)"
    t_ours, _ = best_of(repeats, modelgram_arrays, data)
    t_tree, _ = best_of(repeats, parse_tree, data)
    table.add(case, "modelgram", seconds(t_ours),
              note=f"of which libxml2's parse (lxml) {seconds(t_tree)}")
    xml.BYTE_SCAN = False                      # the engine's tree-only reading, for the record
    try:
        t_tree_only, slow = best_of(max(1, repeats // 2), modelgram_arrays, data)
    finally:
        xml.BYTE_SCAN = True
    same = all(np.array_equal(a[k], b[k]) for a, b in zip(ours, slow)
               for k in ("positions", "normals", "faces"))
    table.add("", "modelgram, tree only", seconds(t_tree_only),
              note=f"BYTE_SCAN off: {t_tree_only / t_ours:.2g}x the time"
                   f"{'' if same else ', DIFFERENT arrays'}")
    t_scene, _ = best_of(max(1, repeats // 2), modelgram_scene, data)
    table.add("", "modelgram, to_scene", seconds(t_scene),
              note="parse + the scene mapping (the document freed inside)")
    for every, label in ((False, "one position moved"), (True, "every position moved")):
        doc = edited(data, every)
        t_write, out = best_of(max(1, repeats // 2), api.dumps, doc)
        right = api.parse(out, "ogre_mesh") == doc
        changed = sum(a != b for a, b in zip(out.splitlines(), data.splitlines()))
        table.add("", f"modelgram, write: {label}", seconds(t_write),
                  note=f"{changed:,} lines differ from the source"
                       f"{'' if right else ', READS BACK DIFFERENT'}; {t_write / t_ours:.2g}x the parse")
        del doc, out
    peers = attempt(load_assimp)
    if isinstance(peers, Unavailable):
        table.add("", "assimp", "skipped", VS_ASSIMP, note=str(peers))
    else:
        impasse, ffi = peers
        label = f"assimp (impasse {importlib.metadata.version('impasse')})"
        t_theirs, theirs = best_of(repeats, assimp_arrays, impasse, ffi, data)
        table.add("", f"{label}, streams", seconds(t_theirs), VS_ASSIMP, t_ours / t_theirs)
        t_faces, with_faces = best_of(max(1, repeats // 2), assimp_arrays, impasse, ffi, data, True)
        table.add("", f"{label}, + mesh.faces", seconds(t_faces), VS_ASSIMP, t_ours / t_faces)
        problem = assimp_faces_check(ffi, theirs)
        if problem:
            notes.append(f"{name}: {problem}: the streams row compares other work")
        for stream, diff in corner_diff(ours, with_faces).items():
            checks.append((f"{name} assimp {stream}", diff))
    if memory:
        size = len(data)
        ours, theirs = memory_of("modelgram", path), memory_of("assimp", path)
        if isinstance(theirs, str) or isinstance(ours, str):
            table.add("", "peak memory, modelgram", "-" if isinstance(ours, str) else mib(ours),
                      MEMORY, note=ours if isinstance(ours, str) else str(theirs))
        else:
            table.add("", "peak memory, modelgram", mib(ours), MEMORY, ours / theirs)
        if not isinstance(theirs, str):
            table.add("", "peak memory, assimp", mib(theirs), note=f"{theirs / size:.2f}x the file")
        if not isinstance(ours, str):
            notes.append(f"{name}: modelgram's peak is {ours / size:.1f}x the file")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: small synthetic, fewer repeats")
    ap.add_argument("--vertices", type=int, action="append", help="synthetic sizes (repeatable)")
    ap.add_argument("--repeats", type=int, help="repeats per timing (default 5, quick 2)")
    ap.add_argument("--no-memory", action="store_true", help="skip the memory subprocesses")
    ap.add_argument("--no-calls", action="store_true",
                    help="skip the user-call rows (read, load, save, convert, validate)")
    ap.add_argument("--memory-child", nargs=2, metavar=("PEER", "PATH"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.memory_child:
        return memory_child(args.memory_child[0], Path(args.memory_child[1]))
    repeats = args.repeats or (2 if args.quick else 5)
    sizes = args.vertices or ([20_000] if args.quick else [200_000])
    cases = [("facial.mesh.xml", FACIAL)] if FACIAL.is_file() else []
    cases += [(f"torus {v:,}", synthetic(v)) for v in sizes]
    print(f"Ogre XML benchmark{' (quick)' if args.quick else ''}: parse + bind of positions, "
          f"normals, texcoords, faces")
    print(f"  python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cpus; "
          f"every peer in this process, one after another, from the bytes in memory")
    print(f"  a time is the best of {repeats} repeats, each after a gc.collect()"
          + ("" if FACIAL.is_file() else f"; {FACIAL} not found, synthetic only") + "\n")
    table, notes, checks = Table(), [], []
    for name, path in cases:
        run_case(name, path, repeats, not args.no_memory, table, notes, checks)
    notes.append("assimp: aiImportFileFromMemory (hint mesh.xml), no post-processing; one vertex "
                 "per face corner, so it builds 3 vertices a triangle where modelgram keeps the "
                 "file's indexed vertices; the cross-checks compare per corner")
    notes.append("memory: RSS high-water above the RSS before, one parse + bind in a fresh "
                 "process after a warm-up load (bench/README.md)")
    print_report(table, notes, checks, tolerance=1e-5)
    if not args.no_calls:
        calls.section("ogre_mesh", [path for _, path in cases], convert_to="obj",
                      peers={"load": [calls.assimp_load()]},
                      targets={"load": [(VS_ASSIMP, None)],
                               "peak": [(Target("modelgram / assimp", at_most=1.5), None)]},
                      memory={} if args.no_memory else {"assimp (impasse)": "assimp"},
                      repeats=repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
