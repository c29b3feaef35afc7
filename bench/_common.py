"""What the benchmarks share: targets, timing, memory, the printed table, the assimp peer."""

from __future__ import annotations

import gc
import sys
import time
import tracemalloc
from dataclasses import dataclass

import numpy as np

from _kaitai import Unavailable


@dataclass(frozen=True)
class Target:
    ratio: str          # what is divided by what
    at_most: float | None = None
    at_least: float | None = None

    def text(self) -> str:
        return f"<= {self.at_most:g}x" if self.at_most is not None else f">= {self.at_least:g}x"

    def met(self, value: float) -> bool:
        return value <= self.at_most if self.at_most is not None else value >= self.at_least


def distinct_triples(rng: np.random.Generator, n: int, count: int) -> np.ndarray:
    """`count` rows of three different indices below n: draw from the values left and shift
    past the ones taken, so no triangle is degenerate."""
    a = rng.integers(0, n, count)
    b = rng.integers(0, n - 1, count)
    b += b >= a
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    c = rng.integers(0, n - 2, count)
    c += c >= lo
    c += c >= hi
    return np.stack([a, b, c], axis=1)


def load_assimp():
    try:
        import impasse
        from impasse.structs import ffi
    except ImportError:
        raise Unavailable("the PyPI package impasse is not installed") from None
    except Exception as e:  # impasse looks for libassimp when imported
        raise Unavailable(f"impasse cannot load libassimp ({e}); apt-get install libassimp5") from None
    return impasse, ffi


def best_of(repeats: int, fn, *args):
    """Best wall time of `repeats` calls, and the last result (for the cross-checks)."""
    best, result = float("inf"), None
    for _ in range(repeats):
        result = None           # free the last result and any garbage, so every call starts alike
        gc.collect()
        start = time.perf_counter()
        result = fn(*args)
        best = min(best, time.perf_counter() - start)
    return best, result


def timed(repeats: int, budget: float, fn, *args):
    """Like best_of, but stops repeating once `budget` seconds have gone (a slow peer runs
    once or twice, a fast one `repeats` times): (best, runs, last result)."""
    best, runs, spent, result = float("inf"), 0, 0.0, None
    while runs < max(1, repeats) and (runs == 0 or spent < budget):
        result = None
        gc.collect()
        start = time.perf_counter()
        result = fn(*args)
        took = time.perf_counter() - start
        best, runs, spent = min(best, took), runs + 1, spent + took
    return best, runs, result


def _status_kib(key: str) -> int | None:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def peak_rss(fn, *args):
    """Resident-set high-water while fn runs, above the resident set before it: (bytes, result).
    Unlike tracemalloc it sees every allocation, C and C++ ones included (a native loader's
    heap), but also pages the allocator keeps: run it in a fresh process, one fn per process.
    On Linux the high-water mark is reset first (/proc/self/clear_refs); elsewhere the
    process's lifetime maximum (getrusage) is used, so call it before anything large."""
    gc.collect()
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass
    before = _status_kib("VmRSS")
    result = fn(*args)
    high = _status_kib("VmHWM")
    if before is None or high is None:     # no /proc: ru_maxrss is KiB on Linux, bytes on macOS
        import resource     # Unix only, and only needed here
        scale = 1 if sys.platform == "darwin" else 1024
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * scale, result
    return (high - before) * 1024, result


def decoded_memory_note(decoded: int, data: bytes) -> str:
    return (f"memory: tracemalloc peak during one parse + decode of all frames, against the "
            f"decoded positions + normals ({decoded / 2**20:.1f} MiB); the input bytes "
            f"({len(data) / 2**20:.1f} MiB) were allocated before and are not counted")


def peak_memory(fn, *args):
    """Peak bytes allocated while fn runs. tracemalloc sees Python objects and numpy's
    buffers; the input, allocated before, is not counted."""
    tracemalloc.start()
    try:
        result = fn(*args)
        return tracemalloc.get_traced_memory()[1], result
    finally:
        tracemalloc.stop()


def max_diff(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a.astype(np.float64) - b).max()) if a.shape == b.shape else float("inf")


class Table:
    def __init__(self):
        self.rows: list[tuple[str, ...]] = []

    def add(self, case="", peer="", value="", target: Target | None = None, ratio=None, note=""):
        if target is None:
            self.rows.append((case, peer, value, note, "", ""))
        elif ratio is None:
            self.rows.append((case, peer, value, note or target.ratio, target.text(), "SKIP"))
        else:
            self.rows.append((case, peer, value, f"{target.ratio} {ratio:.3g}x", target.text(),
                              "PASS" if target.met(ratio) else "MISS"))

    def print(self):
        head = ("case", "peer", "measured", "ratio", "target", "")
        widths = [max(len(r[i]) for r in self.rows + [head]) for i in range(len(head) - 1)]
        for r in [head] + self.rows:
            cells = [c.rjust(w) if i == 2 else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))]
            print("  ".join(cells + [r[-1]]).rstrip())


def print_columns(head: tuple[str, ...], rows: list[tuple[str, ...]], right: set[int] = frozenset()):
    """A plain table: the columns in `right` (indices) right-aligned, the others left."""
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(len(head))]
    for r in [head] + rows:
        print("  ".join(c.rjust(w) if i in right else c.ljust(w)
                        for i, (c, w) in enumerate(zip(r, widths))).rstrip())


def mib(n: float) -> str:
    return f"{n / 2**20:.1f} MiB"


def seconds(t: float) -> str:
    return f"{t:.2f} s" if t >= 1 else f"{t * 1e3:.3g} ms"


def attempt(fn, *args):
    """fn's result, or the Unavailable it raised (a skipped peer)."""
    try:
        return fn(*args)
    except Unavailable as e:
        return e


def print_report(table: Table, notes: list[str], checks: list[tuple], tolerance=1e-4):
    """Print the table, the notes, and whether every peer decoded the same numbers (or the
    times would compare different work). A check is (name, difference) against `tolerance`,
    or (name, difference, its own tolerance), which is then printed with it."""
    def verdict(name, diff, own=None):
        limit = tolerance if own is None else own
        shown = "" if own is None else f" (<= {own:g})"
        return f"{name} {diff:.2g} {'agree' if diff <= limit else 'DIFFER'}{shown}"

    table.print()
    print()
    for note in notes:
        print(note)
    print("cross-checks against modelgram, max |difference|: "
          + "; ".join(verdict(*check) for check in checks))
