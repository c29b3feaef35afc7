"""COLLADA benchmark: modelgram against pycollada, trimesh and assimp (load), lxml and
xmlschema (validation with the official XSD), pycollada (writing).

    python bench/collada.py                    # the corpus's largest .dae and a 1M-triangle torus
    python bench/collada.py --quick            # smoke run: a 50k-triangle torus, fewer repeats
    python bench/collada.py --triangles 300000 # other synthetic sizes (repeatable)
    python bench/collada.py --no-memory --no-xmlschema --no-calls

Cases: the corpus's largest .dae (assimp's anims_with_full_rotations_between_keys.DAE) and a
displaced torus (positions, normals, one texcoord set, triangles; bench/ogre.py's, fixed seed)
written once by modelgram's own `save` (COLLADA 1.4.1) into build/bench/collada/ (the name
carries the size and the generator's version). Every peer in this process, one after
another, from the path (the file is in the page cache); a time is the best of several runs,
each after a gc.collect(), fewer once a peer has spent its budget:

* load: `modelgram.load(path)` (the scene, numpy arrays) against `collada.Collada(path)` plus
  every primitive's vertex / normal / texcoord arrays and their indices (pycollada),
  `trimesh.load(path, process=False)` and `impasse.load(path, processing=0)` (assimp);
* validate: `modelgram.validate(path)` (the read, the official XSD of the document's version,
  every semantic check) against lxml's XMLSchema with the same XSD (parse + validate) and
  xmlschema's `is_valid` (the schema built first, not timed); the verdicts must agree;
* save: `modelgram.save(scene, path)` of the loaded scene against pycollada's `write` of its
  loaded document (which renders every array again);
* peak memory: the RSS high-water of one load, modelgram's and assimp's, each in a fresh
  process (bench/_calls.py).

modelgram's first mesh's corner positions are checked against pycollada's first primitive
(`vertex[vertex_index]`) and assimp's (one vertex a corner). Targets (issue 15) are printed
PASS/MISS, never asserted; the user-call rows go to the `make bench` summary. Set-up:
bench/README.md.
"""

from __future__ import annotations

import argparse
import importlib
import os
import platform
import sys
from pathlib import Path

import numpy as np

import modelgram
from modelgram.schemas.collada.collada import NS_141, NS_150, SCHEMAS
from modelgram.runtime.rules.schema import find_schema, resolve_path
from lxml import etree

import _calls as calls
from _calls import Peer, needs
from _common import Table, Target, attempt, load_assimp, max_diff, mib, print_report, seconds, \
    timed
from _kaitai import Unavailable
from ogre import torus



def _pycollada():
    """pycollada's package `collada`, which this file's name shadows (the bench folder is
    first on sys.path): imported without that folder and put in sys.modules, so trimesh's
    `import collada` finds it too; Unavailable when it is not installed."""
    module = sys.modules.get("collada")
    if module is not None and hasattr(module, "Collada"):
        return module
    here = Path(__file__).resolve().parent
    saved = sys.path[:]
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != here]
    sys.modules.pop("collada", None)
    try:
        return importlib.import_module("collada")
    except ImportError:
        raise Unavailable("the PyPI package pycollada is not installed") from None
    finally:
        sys.path[:] = saved


try:
    _pycollada()
except Unavailable:
    pass

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO.parent / "shared" / "corpus" / "collada"
OUT = REPO / "build" / "bench" / "collada"
GENERATOR = 1                       # bump when the synthetic document changes

VS_PYCOLLADA = Target("modelgram / pycollada", at_most=1)
VS_ASSIMP = Target("modelgram / assimp", at_most=1.3)
VALIDATE = Target("validate / load", at_most=1.5)
SAVE = Target("pycollada write / modelgram", at_least=3)
MEMORY = Target("modelgram / assimp peak", at_most=2)


NOTES = ["validate: modelgram reads the file, checks it against the official XSD (long number "
         "lists checked by numpy and set aside: the verdict and every message stay libxml2's) "
         "and runs every semantic check; lxml: parse + validate",
         "memory: RSS high-water above the RSS before, one load in a fresh process after the "
         "imports (bench/_calls.py)"]


def largest_corpus_file() -> Path | None:
    files = [p for p in CORPUS.rglob("*") if p.suffix.lower() == ".dae" and p.is_file()]
    return max(files, key=lambda p: p.stat().st_size) if files else None


def synthetic(triangles: int) -> Path:
    path = OUT / f"torus-t{triangles}-g{GENERATOR}.dae"
    if not path.is_file():
        OUT.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.dae")
        modelgram.save(torus(triangles // 2 + 1000), tmp)
        tmp.rename(path)
    return path


# -- the peers ------------------------------------------------------------------------------------

def pycollada_arrays(path, scratch=None):
    """collada.Collada(path) and every primitive's arrays, as a user reading the mesh does."""
    collada = _pycollada()
    c = collada.Collada(str(path), ignore=[collada.common.DaeUnsupportedError,
                                          collada.common.DaeBrokenRefError])
    for g in c.geometries:
        for p in g.primitives:
            for name in ("vertex", "vertex_index", "normal", "normal_index", "texcoordset",
                         "texcoord_indexset"):
                getattr(p, name, None)
    return c


class PycolladaWriter:
    """pycollada's `write` of its loaded document (loaded once a path, not timed)."""

    def __init__(self):
        self.loaded = {}

    def __call__(self, path, scratch):
        c = self.loaded.get(path) or self.loaded.setdefault(path, pycollada_arrays(path))
        c.write(str(Path(scratch) / "pycollada.dae"))


def _parse(path: Path):
    """lxml's parse as a user validating a large document calls it (huge_tree: a 1M-triangle
    <p> is past libxml2's 10 MB text limit), nothing fetched."""
    return etree.parse(str(path), etree.XMLParser(huge_tree=True, no_network=True,
                                                  resolve_entities=False))


def _namespace(path: Path) -> str | None:
    return next(etree.iterparse(str(path), events=("start",), huge_tree=True))[1].nsmap.get(None)


def lxml_validator(path: Path):
    """parse + XMLSchema.validate with the official XSD of the document's namespace (the
    one modelgram finds, compiled once: not timed)."""
    schema, _ = find_schema(SCHEMAS, _namespace(path))
    return lambda: schema.validate(_parse(path))


def xmlschema_validator(path: Path):
    xmlschema = needs("xmlschema")
    namespace = _namespace(path)
    _, xsd = find_schema(SCHEMAS, namespace)
    xml = resolve_path("xmlschema:schemas/XML/xml.xsd")
    locations = [("http://www.w3.org/XML/1998/namespace", str(xml))]
    if namespace == NS_150:
        locations.append(("http://www.w3.org/1998/Math/MathML",
                          str(resolve_path("modelgram:schemas/collada/mathml2_standin.xsd"))))
    schema = xmlschema.XMLSchema(str(xsd), allow="local", locations=locations)
    return lambda: schema.is_valid(str(path))


def corners(scene) -> np.ndarray:
    mesh = scene.meshes[0]
    return np.asarray(mesh.positions)[np.asarray(mesh.faces).reshape(-1)]


def assimp_corners(path) -> np.ndarray:
    impasse, ffi = load_assimp()
    scene = impasse.load(str(path), processing=0)
    s = scene.meshes[0].struct
    # copied while the scene, which owns the buffer, is alive
    return np.frombuffer(ffi.buffer(s.mVertices, 12 * s.mNumVertices), np.float32).reshape(-1, 3).copy()


# -- the run --------------------------------------------------------------------------------------

def run_case(name: str, path: Path, args, table: Table, checks: list, aimed: bool) -> None:
    """One file's rows; `aimed` False: ratios only (the targets name the synthetic file)."""
    repeats, budget = args.repeats, args.budget

    def add(case="", peer="", value="", target=None, ratio=None, note=""):
        if not aimed and target is not None:
            note = note or (f"{target.ratio} {ratio:.3g}x" if ratio is not None else "")
            target = ratio = None
        table.add(case, peer, value, target, ratio, note)
    best = lambda fn, *a: timed(repeats, budget, fn, *a)[0::2]     # (seconds, result)
    scene = modelgram.load(path)                                  # warm: imports, caches
    triangles = sum(len(m.faces) for m in scene.meshes)
    case = f"{name} ({path.stat().st_size / 2**20:.1f} MiB, {len(scene.meshes)} meshes, " \
           f"{triangles:,} faces)"
    t_load, scene = best(modelgram.load, path)
    t_read, _ = best(modelgram.read, path)
    add(case, "modelgram.load", seconds(t_load), note=f"modelgram.read {seconds(t_read)}")
    ours = corners(scene) if scene.meshes and len(scene.meshes[0].faces) else None
    for peer, target, call, check in (
            ("pycollada", VS_PYCOLLADA, pycollada_arrays, _pycollada_corners),
            ("assimp (impasse)", VS_ASSIMP, calls._assimp, assimp_corners),
            ("trimesh.load", None, calls._trimesh, None)):
        try:
            call(path)
            t, got = best(call, path)
        except Unavailable as e:
            add("", peer, "skipped", target, note=str(e))
            continue
        except Exception as e:          # a peer failing on a file is a finding
            add("", peer, "fails", target, note=f"{type(e).__name__}: {str(e)[:80]}")
            continue
        add("", peer, seconds(t), target, t_load / t if target else None,
                  note="" if target else f"modelgram {t_load / t:.2g}x its time")
        if check is not None and ours is not None:
            theirs = attempt(check, got if peer == "pycollada" else path)
            if not isinstance(theirs, Unavailable) and theirs is not None:
                checks.append((f"{name} {peer} first-mesh corners", max_diff(theirs, ours)))
        del got
    t_validate, report = best(modelgram.validate, path)
    verdict = not any(f.code == "COLLADA_SCHEMA" for f in report.findings)
    unchecked = [f.code for f in report.findings if f.code == "COLLADA_SCHEMA_UNAVAILABLE"]
    add("", "modelgram.validate", seconds(t_validate), VALIDATE, t_validate / t_load,
              note="" if not unchecked else "NO XSD FOUND")
    validators = [("lxml XMLSchema", lxml_validator)]
    if not args.no_xmlschema:
        validators.append(("xmlschema", xmlschema_validator))
    for peer, make in validators:
        try:
            run = make(path)
            t, valid = timed(1 if peer == "xmlschema" else repeats, budget, run)[0::2]
        except Unavailable as e:
            add("", peer, "skipped", note=str(e))
            continue
        agree = "agrees" if bool(valid) == verdict else f"DISAGREES (modelgram: {verdict})"
        add("", peer, seconds(t), note=f"valid: {bool(valid)}, {agree}; "
                                       f"{t / t_validate:.2g}x modelgram's time")
    if scene.meshes:
        save_to = OUT / f"saved-{path.stem}.dae"
        t_save, _ = best(modelgram.save, scene, save_to)
        add("", "modelgram.save", seconds(t_save),
                  note=f"{save_to.stat().st_size / 2**20:.1f} MiB written")
        writer = PycolladaWriter()
        try:
            writer(path, OUT)
            t, _ = best(writer, path, OUT)
            add("", "pycollada write", seconds(t), SAVE, t / t_save)
        except Unavailable as e:
            add("", "pycollada write", "skipped", SAVE, note=str(e))
        save_to.unlink(missing_ok=True)
        (OUT / "pycollada.dae").unlink(missing_ok=True)
    del scene
    if not args.no_memory:
        peaks = {key: calls._peak_in_child(key, path) for key in ("modelgram", "assimp")}
        ours, theirs = peaks["modelgram"], peaks["assimp"]
        if isinstance(ours, str) or isinstance(theirs, str):
            add("", "peak memory, modelgram", ours if isinstance(ours, str) else mib(ours),
                      MEMORY, note=theirs if isinstance(theirs, str) else "")
        else:
            add("", "peak memory, modelgram", mib(ours), MEMORY, ours / theirs,
                      note=f"{ours / path.stat().st_size:.1f}x the file")
            add("", "peak memory, assimp", mib(theirs))


def _pycollada_corners(c) -> np.ndarray | None:
    for g in c.geometries:
        for p in g.primitives:
            if getattr(p, "vertex_index", None) is not None and len(p.vertex_index):
                return np.asarray(p.vertex)[np.asarray(p.vertex_index).reshape(-1)]
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: small torus, fewer repeats")
    ap.add_argument("--triangles", type=int, action="append", help="synthetic sizes (repeatable)")
    ap.add_argument("--repeats", type=int, help="runs a timing at most (default 5, quick 2)")
    ap.add_argument("--budget", type=float, default=10.0, help="seconds a peer's repeats may take")
    ap.add_argument("--no-memory", action="store_true", help="skip the memory subprocesses")
    ap.add_argument("--no-xmlschema", action="store_true",
                    help="skip xmlschema's validation (about a minute on 1M triangles)")
    ap.add_argument("--no-calls", action="store_true",
                    help="skip the user-call rows (read, load, save, convert, validate)")
    args = ap.parse_args(argv)
    args.repeats = args.repeats or (2 if args.quick else 5)
    sizes = args.triangles or ([50_000] if args.quick else [1_000_000])
    largest = largest_corpus_file()
    cases = [(largest.name, largest)] if largest else []
    cases += [(f"torus {t:,}", synthetic(t)) for t in sizes]
    print(f"COLLADA benchmark{' (quick)' if args.quick else ''}: load, validate, save")
    print(f"  python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cpus; "
          f"every peer in this process, one after another, from the path")
    print(f"  a time is the best of {args.repeats} runs (fewer past {args.budget:g} s), each "
          f"after a gc.collect()" + ("" if largest else f"; no corpus at {CORPUS}") + "\n")
    table, checks = Table(), []
    for name, path in cases:
        run_case(name, path, args, table, checks, aimed=path != largest)
    print_report(table, NOTES, checks, tolerance=1e-6)
    if not args.no_calls:
        targeted = [path for name, path in cases if path != largest]
        calls.section("collada", [path for _, path in cases], targeted, convert_to="obj",
                      peers={"load": [Peer("pycollada", pycollada_arrays), calls.assimp_load(),
                                      calls.trimesh_load()],
                             "save": [Peer("pycollada write", PycolladaWriter())]},
                      targets={"load": [(VS_PYCOLLADA, "pycollada"),
                                        (VS_ASSIMP, "assimp (impasse)")],
                               "save": [(SAVE, "pycollada write")],
                               "peak": [(MEMORY, None)]},
                      memory={} if args.no_memory else {"assimp (impasse)": "assimp"},
                      validate_against="load", repeats=args.repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
