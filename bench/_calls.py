"""What users call, timed against the peers' equivalent call in the same run.

Each bench/<format>.py ends with `measure(...)` over its files: modelgram's `read`, `load`,
`save` (the loaded scene written back in the same format), `convert` (load, then save in
another format: what `modelgram convert` does) and `validate` (default profile), each the best
of several runs, and the peers' calls that do the same job (`trimesh.load`, `impasse.load`,
tinyobjloader, a bare numpy decoder, ...). Peak memory of a load is the resident-set
high-water in a fresh process, modelgram's and each peer's alike (native loaders allocate
outside Python). The rows go to build/bench/calls.jsonl; `python bench/summary.py` prints
every format's rows as one table (`make bench` ends with it).

A row compares modelgram with the best peer that ran; its target is what the issue asks
(`validate` against modelgram's own `read`). A missed target is printed MISS, never asserted.
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import modelgram

from _common import Target, mib, peak_rss, seconds, timed
from _kaitai import Unavailable

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "build" / "bench" / "calls.jsonl"
OPERATIONS = ("read", "load", "save", "convert", "validate", "peak")

# the targets, by (format, operation); `validate` is against modelgram's own read
VALIDATE = Target("validate / read", at_most=1.5)


@dataclass
class Peer:
    name: str
    call: Callable[[Path, Path], object]        # (input, a scratch folder) -> anything
    self_timed: bool = False    # call returns its own best seconds (a peer in a child process)


@dataclass
class Row:
    format: str
    file: str
    operation: str
    modelgram: float | None             # seconds, or bytes for "peak"; None: refused
    peer: str = ""                      # the best peer that ran, or modelgram's own read
    theirs: float | None = None
    target: str = ""
    ratio_of: str = ""                  # what the ratio divides
    at_most: float | None = None        # modelgram / theirs must be at most this ...
    at_least: float | None = None       # ... or theirs / modelgram at least this
    skipped: list[str] = field(default_factory=list)

    def ratio(self) -> float | None:
        if not self.theirs or not self.modelgram:
            return None
        return self.theirs / self.modelgram if self.at_least is not None \
            else self.modelgram / self.theirs

    def verdict(self) -> str:
        r = self.ratio()
        if r is None or (self.at_most is None and self.at_least is None):
            return ""
        return "PASS" if (r <= self.at_most if self.at_most is not None
                          else r >= self.at_least) else "MISS"

    def shown(self, value: float | None) -> str:
        if value is None:
            return "-"
        return mib(value) if self.operation == "peak" else seconds(value)


def _best(repeats: int, budget: float, fn, *args) -> float:
    return timed(repeats, budget, fn, *args)[0]


def measure(fmt: str, path: Path, *, convert_to: str, peers: dict[str, list[Peer]] = (),
            targets: dict[str, list[tuple[Target, str | None]]] = (),
            memory: dict[str, str] = (), repeats: int = 10, budget: float = 5.0,
            load: Callable[[Path], object] | None = None, loader: str = "modelgram",
            save_options: dict | Callable[[Path], dict] | None = None, aimed: bool = True,
            peak_refs: Callable[[Path], dict[str, float]] | None = None,
            validate_against: str = "read",
            own_targets: dict[str, list[tuple[Target | None, str]]] = (),
            results: Path = RESULTS) -> list[Row]:
    """Time modelgram's calls on `path` and the peers' (by operation), append the rows to
    `results` and return them. `targets`: by operation, (target, peer) pairs: the ratio
    modelgram must meet against that peer (None: the fastest that ran); an operation without
    one gets a row against the fastest peer. `memory`: peer name -> loader key of `LOADERS`
    for the peak row (modelgram's own, `loader`, is always measured). `load`: what a user calls
    to load the file when it is more than `modelgram.load(path)` (an md5mesh with its md5anim;
    `loader` then names its twin in LOADERS). `save_options` go to the same-format save (a
    profile for a file past the default one's limits; a function of the path: options by
    file, FBX's array encoding as the source has it). `peak_refs(path)`: more bytes the peak
    row may compare with, by name (the decoded arrays; a peak a self-timed peer reported).
    `aimed` False: the file is measured against the same peers, but the targets are not its
    (they name other files). `validate_against`: modelgram's own call the validate row is
    divided by ("read", or "load" where the issue sets the target against the load).
    `own_targets`: by operation, (target, own call) pairs: a row of the operation against
    modelgram's own call (FBX's save against its load and read; None: the ratio only)."""
    peers, targets, memory = dict(peers), dict(targets) if aimed else {}, dict(memory)
    own_targets = dict(own_targets)
    if callable(save_options):
        save_options = save_options(Path(path))
    load = load or modelgram.load
    name = Path(path).name
    rows: list[Row] = []
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        same = scratch / f"saved{name[name.index('.'):] if '.' in name else ''}"
        other = scratch / f"converted{modelgram_extension(convert_to)}"
        scene = _first(load(path))                      # warm: imports and caches
        ours, refused = {}, {}
        for op, call in (("read", lambda: modelgram.read(path)), ("load", lambda: load(path)),
                         ("save", lambda: modelgram.save(scene, same, **(save_options or {}))),
                         ("convert", lambda: modelgram.save(_first(load(path)), other)),
                         ("validate", lambda: modelgram.validate(path))):
            try:
                ours[op] = _best(repeats, budget, call)
            except modelgram.ModelgramError as e:       # a refusal is a result too
                ours[op], refused[op] = None, [f"modelgram refuses: {str(e)[:160]}"]
        for op in OPERATIONS[:-1]:
            if op == "validate":
                own = f"modelgram {validate_against}"
                target = Target(f"validate / {validate_against}", VALIDATE.at_most)
                rows.append(_row(fmt, name, op, ours[op], {own: ours[validate_against]},
                                 [], (target if aimed else None, own)))
                continue
            for target, call in own_targets.get(op, []):
                own = f"modelgram {call}"
                rows.append(_row(fmt, name, op, ours[op], {own: ours[call]},
                                 refused.get(op, []), (target if aimed else None, own)))
            if op in own_targets and not peers.get(op):
                continue
            theirs, skipped = _peers(peers.get(op, []), scratch, path, repeats, budget)
            for want in targets.get(op) or [(None, None)]:
                rows.append(_row(fmt, name, op, ours[op], theirs,
                                 refused.get(op, []) + skipped, want))
        theirs, skipped = {}, []
        for peer, key in memory.items():
            got = _peak_in_child(key, path)
            if isinstance(got, str):
                skipped.append(f"{peer}: {got}")
            else:
                theirs[peer] = got
        if peak_refs is not None:
            theirs.update(peak_refs(path))
        ours_peak = _peak_in_child(loader, path)
        for want in targets.get("peak") or [(None, None)]:
            rows.append(_row(fmt, name, "peak", ours_peak, theirs, skipped, want))
    _append(rows, results)
    return rows


INFO_BUDGET = 0.3                   # seconds `modelgram info` may take on a small file, wall


def info_row(fmt: str, path: Path, repeats: int = 5, results: Path = RESULTS) -> Row:
    """`modelgram info FILE` in a fresh process, import cost included, against 0.3 s. With
    bytecode caches, as an installed package has them (an untimed first run writes them,
    whatever PYTHONDONTWRITEBYTECODE says here)."""
    cli = Path(sys.executable).with_name("modelgram")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    best = float("inf")
    for run in range(repeats + 1):
        start = time.perf_counter()
        subprocess.run([str(cli), "info", str(path)], capture_output=True, check=True, env=env)
        if run:
            best = min(best, time.perf_counter() - start)
    row = Row(fmt, Path(path).name, "cli info", best, "a budget", INFO_BUDGET,
              target="<= 1x", ratio_of="wall / 0.3 s", at_most=1.0)
    _append([row], results)
    return row


def _first(loaded):
    """The scene a save writes: a `load` of several files gives the first's first."""
    return loaded[0] if isinstance(loaded, tuple) else loaded


def section(fmt: str, files, targeted=None, **options) -> list[Row]:
    """`measure` over `files` (those that exist), the rows printed as one table. The targets
    are the files' in `targeted` (default: all of them); the others get ratios only."""
    print(f"\nwhat users call, {fmt} (bench/_calls.py; python bench/summary.py shows every "
          "format's):")
    aimed = {Path(p) for p in (files if targeted is None else targeted)}
    rows = [row for path in files if Path(path).is_file()
            for row in measure(fmt, Path(path), aimed=Path(path) in aimed, **options)]
    print_rows(rows)
    return rows


def corpus_file(*parts: str) -> Path:
    return ROOT.parent / "shared" / "corpus" / Path(*parts)


def _peers(peers: list[Peer], scratch: Path, path: Path, repeats: int, budget: float):
    """{peer: best seconds} of those that ran, and why the others did not."""
    theirs, skipped = {}, []
    for peer in peers:
        try:
            if peer.self_timed:
                theirs[peer.name] = peer.call(path, scratch)
                continue
            peer.call(path, scratch)                    # warm, and proves it runs here
            theirs[peer.name] = _best(repeats, budget, peer.call, path, scratch)
        except Unavailable as e:
            skipped.append(f"{peer.name}: {e}")
        except Exception as e:          # a peer that fails on this file is a finding, not a stop
            skipped.append(f"{peer.name} fails on it: {type(e).__name__}: {str(e)[:100]}")
    return theirs, skipped


def _row(fmt, name, op, ours, theirs: dict, skipped, want) -> Row:
    target, against = want
    row = Row(fmt, name, op, ours, skipped=list(skipped))
    if against is None and theirs:
        against = min(theirs, key=theirs.get)
    if against in theirs:
        row.peer, row.theirs = against, theirs[against]
    if target is not None:
        row.target, row.ratio_of = target.text(), target.ratio
        row.at_most, row.at_least = target.at_most, target.at_least
    return row


# -- peers every format shares ------------------------------------------------------------------

def needs(module: str):
    """The module, or Unavailable naming the package to install."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise Unavailable(f"the PyPI package {module} is not installed") from None


def _assimp(path, scratch=None):
    """impasse.load without post-processing: the scene assimp gives a user."""
    from _common import load_assimp
    impasse, _ = load_assimp()
    return impasse.load(str(path), processing=0)


def _trimesh(path, scratch=None):
    return needs("trimesh").load(str(path), process=False)


def assimp_load() -> Peer:
    return Peer("assimp (impasse)", _assimp)


def trimesh_load() -> Peer:
    return Peer("trimesh.load", _trimesh)


# -- peak memory in a fresh process ------------------------------------------------------------

def modelgram_with_anim(path):
    """A mesh and the animation of the same name beside it, as assimp's md5 importer reads."""
    anim = Path(path).with_suffix(".md5anim")
    return modelgram.load(path), modelgram.load(anim) if anim.is_file() else None


LOADERS = {"modelgram": modelgram.load, "modelgram with anim": modelgram_with_anim,
           "assimp": _assimp, "trimesh": _trimesh}


def _peak_in_child(key: str, path: Path) -> float | str:
    """Bytes the loader's resident set grew by, in a fresh process (imports done first); or
    why it could not run."""
    proc = subprocess.run([sys.executable, __file__, "peak", key, str(path)],
                          capture_output=True, text=True, cwd=Path(__file__).parent)
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["failed"])[-1]
        return last[:120]
    return float(proc.stdout.split()[-1])


def _prepare(key: str, path: str) -> None:
    """What the loader imports, outside the measure; its first load is measured, one-off
    caches included (a user pays them too, and a warm second load would reuse freed pages)."""
    if key.startswith("modelgram"):
        from modelgram.runtime import registry
        spec = registry.detect(Path(path).read_bytes()[:registry.HEAD], path)
        spec.engine_module(), spec.scene_module()
    elif key == "assimp":
        from _common import load_assimp
        load_assimp()
    else:
        needs(key)


def _peak_main(key: str, path: str) -> int:
    try:
        _prepare(key, path)
    except Unavailable as e:
        print(e, file=sys.stderr)
        return 1
    grown, _ = peak_rss(LOADERS[key], path)
    print(grown)
    return 0


# -- results -----------------------------------------------------------------------------------

def modelgram_extension(fmt: str) -> str:
    from modelgram.runtime import registry
    return registry.get(fmt).extensions[0]


def _append(rows: list[Row], results: Path) -> None:
    results.parent.mkdir(parents=True, exist_ok=True)
    with results.open("a") as f:
        for row in rows:
            f.write(json.dumps({**asdict(row), "when": time.time()}) + "\n")


def print_rows(rows: list[Row]) -> None:
    head = ("format", "file", "call", "modelgram", "best peer", "theirs", "ratio", "target", "")
    lines = []
    for r in rows:
        ratio = r.ratio()
        lines.append((r.format, r.file, r.operation, r.shown(r.modelgram), r.peer or "-",
                      r.shown(r.theirs), "-" if ratio is None else f"{ratio:.2f}x",
                      f"{r.ratio_of} {r.target}".strip(), r.verdict()))
    widths = [max(len(x[i]) for x in lines + [head]) for i in range(len(head))]
    for line in [head] + lines:
        print("  ".join(c.rjust(w) if i in (3, 5, 6) else c.ljust(w)
                        for i, (c, w) in enumerate(zip(line, widths))).rstrip())
    for r in rows:
        for why in r.skipped:
            print(f"  skipped for {r.format} {r.operation}: {why}")


def read_rows(results: Path = RESULTS) -> list[Row]:
    rows = []
    if results.is_file():
        for line in results.read_text().splitlines():
            data = json.loads(line)
            data.pop("when", None)
            rows.append(Row(**data))
    return rows


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "peak":
        sys.exit(_peak_main(sys.argv[2], sys.argv[3]))
    sys.exit("usage: python bench/_calls.py peak LOADER PATH")
