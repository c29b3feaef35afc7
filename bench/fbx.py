"""FBX benchmark: modelgram against ufbx and assimp, on a 1M-triangle mesh in three encodings.

    python bench/fbx.py                 # the 1M-triangle files and the corpus's largest FBX
    python bench/fbx.py --quick         # smoke run: 20k triangles, fewer repeats
    python bench/fbx.py --triangles 300000 --no-memory

The files are the displaced torus of bench/obj.py (1M triangles, 500k vertices; fixed seed)
as one FBX 7400 Geometry: Vertices, PolygonVertexIndex (triangles), LayerElementNormal
(ByPolygonVertex, Direct: a normal each corner, as Blender and the SDK write) and
LayerElementUV (ByPolygonVertex, IndexToDirect), a Model and its connection. The node
document is built here in Python (numbers rounded to 6 decimals, so the ASCII text and the
binary arrays hold the same values) and written by modelgram's own node writers: binary with
raw arrays, binary with every array zlib-deflated (level 1, as Blender and the SDK), and
ASCII (`encodings.to_ascii`, then the ASCII node writer). Generated once into
build/bench/fbx/ and reused. The corpus's largest binary and ASCII FBX files are measured too
(ratios only).

Timed (bench/_calls.py): `modelgram.read` (the node document), `modelgram.load` (the scene
with numpy arrays), `modelgram.validate` (default profile), against ufbx (`ufbx.load_file`
plus reading every mesh's position, normal and UV values and indices into numpy; in a child
process that reports its own best time and peak, as ufbx 0.0.5's bindings crash on free and
at exit) and assimp (`impasse.load(path, processing=0)`), and the peak memory of one load
against the decoded arrays (the node document's arrays, inflated: 110.6 MiB for the 1M-triangle files;
the scene's mesh arrays, ufbx's and assimp's peaks are shown beside it). Before the timings, ufbx's
first-mesh positions are checked against ours. `save` writes the loaded scene back in the
array encoding its source has (`compress=False` for the raw-array file, the zlib default for
the deflated one and for a corpus file with any deflated array): the pairing the save target
uses. Targets (issue 16): load within 1.5x of ufbx on binary (both forms); within 4x of ufbx
and faster than assimp on ASCII; save no slower than the load of the same file, in each of
the two binary forms (the ratio to the read beside it); peak memory at most 2x the decoded
arrays. Printed PASS/MISS, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import modelgram
from modelgram.runtime.document import Document
from modelgram.runtime.nested import CHILDREN, NAME, RECORDS, VALUES, walk
from modelgram.runtime import registry
from modelgram.schemas.fbx.encodings import to_ascii

import _calls as calls
from _common import Target, seconds
from obj import torus

ROOT = Path(__file__).resolve().parents[1]
CACHE = ROOT / "build" / "bench" / "fbx"
CORPUS = ROOT.parent / "shared" / "corpus" / "fbx"
SEED = 5
GENERATOR = 1           # bump when the generator changes: the cached files' names carry it
TRIANGLES = 1_000_000
QUICK = 20_000
FORMS = ("binary", "zlib", "ascii")

VS_UFBX_BINARY = Target("modelgram / ufbx", at_most=1.5)
VS_UFBX_ASCII = Target("modelgram / ufbx", at_most=4)
VS_ASSIMP = Target("modelgram / assimp", at_most=1)
SAVE_VS_LOAD = Target("save / load", at_most=1)
MEMORY = Target("modelgram peak / decoded arrays", at_most=2)
DECODED = "decoded arrays"          # the node document's arrays, inflated: what the file holds
SCENE_ARRAYS = "scene arrays"       # the mesh arrays of the scene a load gives: ratio only


# -- the files ----------------------------------------------------------------------------------

def _node(name, values=(), children=None):
    return {NAME: name, VALUES: list(values), CHILDREN: children}


def _s(text: str):
    return ["S", text.encode("latin-1")]


def _p(name: str, kind: str, label: str, flags: str, *values):
    codes = {"int": "I", "enum": "I", "double": "D", "KTime": "L"}
    return _node("P", [_s(name), _s(kind), _s(label), _s(flags),
                       *([codes.get(kind, "D"), v] for v in values)])


def geometry_document(triangles: int, deflate: bool) -> tuple[Document, dict]:
    """The torus as a binary FBX 7400 node document, and the generator's arrays."""
    mesh = torus(triangles, SEED)
    fv = mesh.faces[:, :, 0]
    positions = np.round(mesh.positions, 6)
    normals = np.round(mesh.normals, 6)[mesh.faces[:, :, 2].reshape(-1)]     # a corner each
    uv = np.round(mesh.texcoords, 6)
    polygon = fv.astype("<i4").copy()
    polygon[:, 2] = ~polygon[:, 2]                   # the end of each polygon: -1 - index
    enc = 1 if deflate else 0

    def arr(code, values):
        return [code, np.ascontiguousarray(values, {"d": "<f8", "i": "<i4"}[code]).reshape(-1), enc]
    geometry_id, model_id = 1000001, 1000002
    records = [
        _node("FBXHeaderExtension", children=[
            _node("FBXHeaderVersion", [["I", 1003]]), _node("FBXVersion", [["I", 7400]]),
            _node("Creator", [_s("modelgram bench/fbx.py")])]),
        _node("GlobalSettings", children=[
            _node("Version", [["I", 1000]]),
            _node("Properties70", children=[
                _p("UpAxis", "int", "Integer", "", 1), _p("UpAxisSign", "int", "Integer", "", 1),
                _p("FrontAxis", "int", "Integer", "", 2),
                _p("FrontAxisSign", "int", "Integer", "", 1),
                _p("CoordAxis", "int", "Integer", "", 0),
                _p("CoordAxisSign", "int", "Integer", "", 1),
                _p("UnitScaleFactor", "double", "Number", "", 1.0)])]),
        _node("Definitions", children=[
            _node("Version", [["I", 100]]), _node("Count", [["I", 2]]),
            _node("ObjectType", [_s("Model")], [_node("Count", [["I", 1]])]),
            _node("ObjectType", [_s("Geometry")], [_node("Count", [["I", 1]])])]),
        _node("Objects", children=[
            _node("Geometry", [["L", geometry_id], _s("torus\x00\x01Geometry"), _s("Mesh")], [
                _node("Vertices", [arr("d", positions)]),
                _node("PolygonVertexIndex", [arr("i", polygon)]),
                _node("GeometryVersion", [["I", 124]]),
                _node("LayerElementNormal", [["I", 0]], [
                    _node("Version", [["I", 101]]), _node("Name", [_s("")]),
                    _node("MappingInformationType", [_s("ByPolygonVertex")]),
                    _node("ReferenceInformationType", [_s("Direct")]),
                    _node("Normals", [arr("d", normals)])]),
                _node("LayerElementUV", [["I", 0]], [
                    _node("Version", [["I", 101]]), _node("Name", [_s("UVMap")]),
                    _node("MappingInformationType", [_s("ByPolygonVertex")]),
                    _node("ReferenceInformationType", [_s("IndexToDirect")]),
                    _node("UV", [arr("d", uv)]),
                    _node("UVIndex", [arr("i", mesh.faces[:, :, 1])])]),
                _node("Layer", [["I", 0]], [
                    _node("Version", [["I", 100]]),
                    _node("LayerElement", children=[_node("Type", [_s("LayerElementNormal")]),
                                                    _node("TypedIndex", [["I", 0]])]),
                    _node("LayerElement", children=[_node("Type", [_s("LayerElementUV")]),
                                                    _node("TypedIndex", [["I", 0]])])])]),
            _node("Model", [["L", model_id], _s("torus\x00\x01Model"), _s("Mesh")], [
                _node("Version", [["I", 232]]),
                _node("Properties70", children=[]),
                _node("Shading", [["C", b"T"]]), _node("Culling", [_s("CullingOff")])])]),
        _node("Connections", children=[
            _node("C", [_s("OO"), ["L", model_id], ["L", 0]]),
            _node("C", [_s("OO"), ["L", geometry_id], ["L", model_id]])]),
    ]
    doc = Document("fbx", {"marker": 0x1A, "big_endian": 0, "version": 7400, RECORDS: records,
                           "footer_id": bytes.fromhex("fabcab09d0c8d466b176fb831cf7267e")})
    return doc, {"positions": positions, "faces": fv}


def cached_files(triangles: int) -> tuple[dict[str, Path], dict, str]:
    """{form: path} of the three files (generated unless cached), the generator's arrays, how."""
    start = time.perf_counter()
    stem = f"torus-{triangles}-seed{SEED}-gen{GENERATOR}"
    paths = {form: CACHE / f"{stem}-{form}.fbx" for form in FORMS}
    doc, truth = geometry_document(triangles, deflate=False)
    if all(p.is_file() for p in paths.values()):
        return paths, truth, "cached"
    CACHE.mkdir(parents=True, exist_ok=True)
    built = {"binary": lambda: registry.get("fbx").build(doc),
             "zlib": lambda: registry.get("fbx").build(geometry_document(triangles, True)[0]),
             "ascii": lambda: registry.get("fbx-ascii").build(to_ascii(doc))}
    for form, path in paths.items():
        if not path.is_file():
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_bytes(built[form]())
            os.replace(tmp, path)
    return paths, truth, f"generated in {seconds(time.perf_counter() - start)}"


def largest_corpus_files() -> list[Path]:
    """The corpus's largest binary FBX and its largest ASCII FBX (outside odd/)."""
    best: dict[str, Path] = {}
    for path in sorted(CORPUS.rglob("*")):
        if path.suffix.lower() != ".fbx" or "odd" in path.parts or not path.is_file():
            continue
        kind = "binary" if is_binary(path) else "ascii"
        if kind not in best or path.stat().st_size > best[kind].stat().st_size:
            best[kind] = path
    return [best[k] for k in ("binary", "ascii") if k in best]


def is_binary(path: Path) -> bool:
    with open(path, "rb") as f:
        return f.read(18) == b"Kaydara FBX Binary"


def save_options(path: Path) -> dict:
    """A binary file's save writes the array encoding the file has: raw (`compress=False`)
    where none of its arrays is deflated, else zlib (the default)."""
    if not is_binary(path):
        return {}
    deflated = any(len(v) > 2 and v[2] == 1 for _, record in walk(modelgram.read(path)[RECORDS])
                   for v in record[VALUES] if isinstance(v[1], np.ndarray))
    return {} if deflated else {"compress": False}


def node_array_bytes(path: Path) -> int:
    """Bytes of every array in the node document (inflated)."""
    doc = modelgram.read(path)
    return sum(v[1].nbytes for _, record in walk(doc[RECORDS]) for v in record[VALUES]
               if isinstance(v[1], np.ndarray))


def scene_array_bytes(path: Path) -> int:
    """Bytes of the scene's mesh arrays (positions, normals, UVs, faces, ...): what a load
    decodes the file into and a user keeps."""
    scene = modelgram.load(path)
    return sum(v.nbytes for mesh in scene.meshes for v in vars(mesh).values()
               if isinstance(v, np.ndarray)) + sum(
        t.nbytes for mesh in scene.meshes for t in [*mesh.texcoords, *mesh.colors])


# -- ufbx in a child process --------------------------------------------------------------------

UFBX_CHILD = r"""
import gc, json, os, sys, time
import numpy as np
sys.path.insert(0, os.getcwd())
from _common import peak_rss
import ufbx
path, warm, repeats, budget = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
keep = []                   # never freed: ufbx 0.0.5's bindings crash on free and at exit


def load(p):
    scene = ufbx.load_file(p)
    arrays = []
    for mesh in scene.meshes:
        for a in (mesh.vertex_position, mesh.vertex_normal, mesh.vertex_uv):
            if a.exists:
                arrays += [np.array(a.values), np.array(a.indices)]
        keep.append(mesh)
    keep.append(scene)
    return arrays


try:
    load(warm)
    peak, arrays = peak_rss(load, path)
    first = arrays[0] if arrays else np.zeros((0, 3))     # the first mesh's control points
    best, runs, spent = float("inf"), 0, 0.0
    while runs < repeats and (runs == 0 or spent < budget):
        gc.collect()
        start = time.perf_counter()
        load(path)
        took = time.perf_counter() - start
        best, runs, spent = min(best, took), runs + 1, spent + took
    print(json.dumps({"best": best, "runs": runs, "peak": peak,
                      "count": len(first), "sum": float(first.sum())}), flush=True)
except Exception as e:
    print(json.dumps({"error": f"{type(e).__name__}: {e}"}), flush=True)
os._exit(0)
"""

_UFBX: dict[Path, dict | str] = {}


def ufbx_run(path: Path, repeats: int, budget: float, warm: Path) -> dict | str:
    """ufbx's best load time and peak of `path` from a child process (memoised), or why not."""
    import importlib.util
    if importlib.util.find_spec("ufbx") is None:
        return "the PyPI package ufbx is not installed"
    if path not in _UFBX:
        proc = subprocess.run([sys.executable, "-c", UFBX_CHILD, str(path), str(warm),
                               str(repeats), str(budget)], capture_output=True, text=True,
                              cwd=Path(__file__).parent)
        lines = proc.stdout.strip().splitlines()
        got = json.loads(lines[-1]) if lines else {"error": (proc.stderr.strip().splitlines()
                                                             or [f"exit {proc.returncode}"])[-1]}
        _UFBX[path] = got["error"] if "error" in got else got
    return _UFBX[path]


# -- the run ------------------------------------------------------------------------------------

def check_positions(path: Path, truth: dict, ufbx: dict | str) -> str:
    """modelgram's scene positions against the generator's (max |difference|, float32 kept)
    and the number and sum of ufbx's control points."""
    scene = modelgram.load(path)
    if len(scene.meshes) != 1:
        return f"DIFFER: {len(scene.meshes)} meshes, the file has one"
    mesh = scene.meshes[0]
    faces = np.asarray(mesh.faces).reshape(-1, 3)
    ours = np.asarray(mesh.positions, np.float64)[faces]
    diff = float(np.abs(ours - truth["positions"][truth["faces"]]).max())
    text = f"corner positions within {diff:.1e} of the generator's"
    ok = diff <= 1e-6
    if isinstance(ufbx, str):
        text += f"; ufbx: {ufbx}"
    else:
        want = truth["positions"]
        off = abs(ufbx["sum"] - float(want.sum())) / float(np.abs(want).sum())
        text += f"; ufbx {ufbx['count']:,} control points (the file {len(want):,}), sums " \
                f"{off:.1e} apart"
        ok = ok and ufbx["count"] == len(want) and off <= 1e-9
    return f"{text}: {'agree' if ok else 'DIFFER'}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help=f"smoke run: {QUICK:,} triangles")
    ap.add_argument("--triangles", type=int, help=f"triangles (default {TRIANGLES:,})")
    ap.add_argument("--repeats", type=int, help="runs per timing at most (default 3, quick 2)")
    ap.add_argument("--budget", type=float, default=8.0,
                    help="seconds after which a timing stops repeating (default %(default)s)")
    ap.add_argument("--no-memory", action="store_true", help="skip the memory subprocesses")
    ap.add_argument("--no-corpus", action="store_true", help="skip the corpus's largest files")
    ap.add_argument("--form", choices=FORMS, action="append",
                    help="only these of the generated files (repeatable; default all)")
    args = ap.parse_args(argv)
    repeats = args.repeats or (2 if args.quick else 3)
    triangles = args.triangles or (QUICK if args.quick else TRIANGLES)
    paths, truth, how = cached_files(triangles)
    paths = {form: path for form, path in paths.items() if form in (args.form or FORMS)}
    warm_paths, _, _ = cached_files(200)
    print(f"fbx benchmark{' (quick)' if args.quick else ''}: python {platform.python_version()}, "
          f"numpy {np.__version__}, {os.cpu_count()} cpus")
    print(f"  torus, {len(truth['faces']):,} triangles, {len(truth['positions']):,} vertices "
          f"({how}):")
    for form, path in paths.items():
        print(f"    {form:6} {path.relative_to(ROOT)} ({path.stat().st_size / 1e6:.1f} MB)")
    corpus = [] if args.no_corpus else largest_corpus_files()
    for path in corpus:
        print(f"    corpus {path.relative_to(ROOT.parent)} ({path.stat().st_size / 1e6:.2f} MB)")

    def ufbx_peer(path, scratch):
        warm = warm_paths["binary" if is_binary(path) else "ascii"]
        got = ufbx_run(Path(path), repeats, args.budget, warm)
        if isinstance(got, str):
            raise calls.Unavailable(got)
        return got["best"]

    def peak_refs(path):
        refs = {DECODED: float(node_array_bytes(path)), SCENE_ARRAYS: float(scene_array_bytes(path))}
        got = _UFBX.get(Path(path))
        if isinstance(got, dict):
            refs["ufbx"] = float(got["peak"])
        return refs

    print("\nthe mesh against the generator's and ufbx's (not timed):")
    for form, path in paths.items():
        got = ufbx_run(path, repeats, args.budget, warm_paths["binary" if form != "ascii"
                                                              else "ascii"])
        print(f"  {form:6} {check_positions(path, truth, got)}")

    peers = {"load": [calls.Peer("ufbx", ufbx_peer, self_timed=True), calls.assimp_load()]}
    memory = {} if args.no_memory else {"assimp (impasse)": "assimp"}
    binary = [paths[f] for f in ("binary", "zlib") if f in paths] + [p for p in corpus
                                                                     if is_binary(p)]
    ascii_files = [paths[f] for f in ("ascii",) if f in paths] + [p for p in corpus
                                                                  if not is_binary(p)]
    peak = [(MEMORY, DECODED), (None, SCENE_ARRAYS), (None, "ufbx")] + ([(None, "assimp (impasse)")] if memory else [])
    common = dict(convert_to="obj", peers=peers, memory=memory, repeats=repeats,
                  budget=args.budget, peak_refs=None if args.no_memory else peak_refs)
    if binary:
        calls.section("fbx", binary, targeted=[p for f, p in paths.items() if f != "ascii"],
                      targets={"load": [(VS_UFBX_BINARY, "ufbx"), (None, "assimp (impasse)")],
                               "peak": peak}, save_options=save_options,
                      own_targets={"save": [(SAVE_VS_LOAD, "load"), (None, "read")]}, **common)
    if ascii_files:
        calls.section("fbx-ascii", ascii_files, targeted=[p for f, p in paths.items()
                                                          if f == "ascii"],
                      targets={"load": [(VS_UFBX_ASCII, "ufbx"), (VS_ASSIMP, "assimp (impasse)")],
                               "peak": peak}, **common)
    return 0


if __name__ == "__main__":
    sys.exit(main())
