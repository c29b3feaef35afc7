"""The hostile-input campaign: real files mutated at byte and at token or element level, each
input run through `modelgram validate --json` and `load` in a worker process with a time limit
and a capped address space. Independent of `fuzz/campaign.py` (which runs in-process and knows
the grammars): this one knows only bytes, tokens and tags, as an attacker does.

Good: validate exits 0 or 1 with a JSON report, and load returns a scene or raises
ModelgramError with a location. Anything else is a failure: another exception, a dead worker
(a signal), a timeout or the memory cap. Each failure is minimised and saved under
`fuzz/regressions/` (`tests/test_hostile.py` runs every saved input).

    python -m modelgram.fuzz.hostile FILE... [--inputs 10000] [--jobs N] [--seed 0] [--save fuzz/regressions]
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import os
import random
import re
import select
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from modelgram.runtime.wording import counted

TIMEOUT = 20.0                   # seconds an input may take (validate and load together)
MEMORY = 1 << 30                 # the worker's address space: 1 GiB
GOOD = "good"

# What replaces a number token: overflowing, special, negative zero, long, the count limits.
NUMBERS = (b"1e999", b"-1e999", b"nan", b"-0", b"99999999999999999999", b"2147483647",
           b"4294967295", b"-1", b"9" * 5000, b"0." + b"0" * 5000 + b"1")
JUNK = (b"\xff\xfe", b"\x80\x81\x82", b"\x00", b"\xc3\x28", b"\xef\xbb\xbf", b'"', b"\\\n",
        b"&amp;", b"]]>", b"<!--", b"{", b"}", b"(", b")")
_TOKEN = re.compile(rb"[^\s{}()<>\"=/]+|\S")
_NUMBER = re.compile(rb"^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$")
_ELEMENT = re.compile(rb"<([A-Za-z_][\w.-]*)\b[^<>]*/>|<([A-Za-z_][\w.-]*)\b[^<>]*>[^<]*</\2>")
_OPEN_TAG = re.compile(rb"<([A-Za-z_][\w.-]*)\b[^<>/]*>")


# -- mutations ----------------------------------------------------------------------------------

def mutate(rng: random.Random, data: bytes) -> tuple[str, bytes]:
    """One mutation of `data`, chosen at random, and what it did."""
    kind = rng.choice(_MUTATORS)
    return kind(rng, data)


def _flip(rng, data):
    buf = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        if buf:
            at = rng.randrange(len(buf))
            buf[at] ^= 1 << rng.randrange(8)
    return "bit flips", bytes(buf)


def _insert_run(rng, data):
    at = rng.randint(0, len(data))
    run = bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
    return f"random bytes at {at}", data[:at] + run + data[at:]


def _truncate(rng, data):
    at = rng.randint(0, max(0, len(data) - 1))
    return f"truncated at {at}", data[:at]


def _delete_range(rng, data):
    a = rng.randint(0, len(data))
    b = min(len(data), a + rng.randint(1, 256))
    return f"bytes {a}..{b} deleted", data[:a] + data[b:]


def _tokens(data):
    return [(m.start(), m.end()) for m in _TOKEN.finditer(data)]


def _replace_number(rng, data):
    numbers = [t for t in _tokens(data) if _NUMBER.match(data[t[0]:t[1]])]
    if not numbers:
        return _flip(rng, data)
    a, b = rng.choice(numbers)
    new = rng.choice(NUMBERS)
    return f"number at {a} -> {new[:24]!r}", data[:a] + new + data[b:]


def _insert_junk(rng, data):
    tokens = _tokens(data)
    at = rng.choice(tokens)[rng.randrange(2)] if tokens else 0
    junk = rng.choice(JUNK)
    return f"{junk!r} at {at}", data[:at] + junk + data[at:]


def _delete_token(rng, data):
    tokens = _tokens(data)
    if not tokens:
        return _truncate(rng, data)
    a, b = rng.choice(tokens)
    return f"token {data[a:b][:24]!r} at {a} deleted", data[:a] + data[b:]


def _long_token(rng, data):
    tokens = _tokens(data)
    if not tokens:
        return _insert_run(rng, data)
    a, b = rng.choice(tokens)
    return f"token at {a} x 10,000", data[:a] + data[a:b] * 10_000 + data[b:]


def _duplicate_line(rng, data):
    lines = data.splitlines(keepends=True)
    if not lines:
        return _insert_run(rng, data)
    i = rng.randrange(len(lines))
    times = rng.choice((1, 2, 100))
    return f"line {i + 1} x {times + 1}", b"".join(lines[:i] + [lines[i]] * (times + 1) + lines[i + 1:])


def _delete_line(rng, data):
    lines = data.splitlines(keepends=True)
    if not lines:
        return _truncate(rng, data)
    i = rng.randrange(len(lines))
    return f"line {i + 1} deleted", b"".join(lines[:i] + lines[i + 1:])


def _element(rng, data, duplicate: bool):
    found = list(_ELEMENT.finditer(data))
    if not found:
        return (_duplicate_line if duplicate else _delete_line)(rng, data)
    m = rng.choice(found)
    if duplicate:
        return f"element at {m.start()} x 2", data[:m.end()] + m.group() + data[m.end():]
    return f"element at {m.start()} deleted", data[:m.start()] + data[m.end():]


def _deepen(rng, data):
    """Nesting made deeper: an element's content wrapped in many elements, or braces opened."""
    depth = rng.choice((100, 300, 5000))
    tags = list(_OPEN_TAG.finditer(data))
    if tags:
        m = rng.choice(tags)
        name = m.group(1)
        closing = data.find(b"</" + name + b">", m.end())
        if closing >= 0:
            return (f"<{name.decode('latin-1')}> content nested {depth} deep",
                    data[:m.end()] + b"<x>" * depth + data[m.end():closing] + b"</x>" * depth
                    + data[closing:])
    at = rng.choice([t[0] for t in _tokens(data)] or [0])
    return f"{depth} braces at {at}", data[:at] + b"{ " * depth + data[at:]


_MUTATORS = (
    _flip, _insert_run, _truncate, _delete_range, _replace_number, _replace_number, _insert_junk,
    _delete_token, _long_token, _duplicate_line, _delete_line,
    lambda rng, data: _element(rng, data, duplicate=True),
    lambda rng, data: _element(rng, data, duplicate=False), _deepen,
)


# -- the worker -----------------------------------------------------------------------------------

def _check(path: str, format: str | None) -> dict:
    """What validate --json and load make of one file, in this (worker) process."""
    from modelgram.runtime import api, cli
    from modelgram.runtime.errors import ModelgramError
    try:
        out = io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            argv = ["validate", "--json", path] + (["--format", format] if format else [])
            rc = cli.main(argv)
        if rc not in (0, 1):
            return {"outcome": "exit", "detail": f"validate --json exited {rc}"}
        json.loads(out.getvalue())
        try:
            api.load(path, format)
        except ModelgramError as e:
            if not (e.path or e.offset is not None or e.line is not None or e.file):
                return {"outcome": "no location", "detail": f"{type(e).__name__}: {e}"[:300]}
        return {"outcome": GOOD}
    except MemoryError:
        return {"outcome": "memory", "detail": "MemoryError"}
    except RecursionError as e:
        return {"outcome": "exception", "detail": f"RecursionError: {e}"[:300], "where": _where()}
    except Exception as e:                   # the failures this campaign looks for
        return {"outcome": "exception", "detail": f"{type(e).__name__}: {e}"[:300],
                "where": _where()}


def _measured(path: str, format: str | None) -> dict:
    """_check with the time it took and tracemalloc's peak (numpy's buffers included)."""
    import tracemalloc
    tracemalloc.start()
    started = time.perf_counter()
    try:
        answer = _check(path, format)
    finally:
        seconds, peak = time.perf_counter() - started, tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return {**answer, "seconds": seconds, "peak": peak}


def _where() -> str:
    import traceback
    frames = traceback.extract_tb(sys.exc_info()[2])
    inside = [f for f in frames if "modelgram" in f.filename or "/runtime/" in f.filename] or frames
    f = inside[-1]
    return f"{Path(f.filename).name}:{f.lineno} {f.name}"


def _worker() -> int:
    """Read one JSON request a line ({"path", "format"}), answer one JSON line each."""
    import importlib
    import resource

    importlib.import_module("modelgram.runtime.cli")    # before the cap: what loads is counted
    from modelgram.runtime import registry
    registry.formats()
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, resource.getrlimit(resource.RLIMIT_AS)[1]))
    for line in sys.stdin:
        request = json.loads(line)
        answer = (_measured if request.get("measure") else _check)(request["path"],
                                                                   request.get("format"))
        sys.stdout.write(json.dumps(answer) + "\n")
        sys.stdout.flush()
    return 0


class Worker:
    """A worker process; restarted after a timeout or a death."""

    def __init__(self):
        self.proc = None

    def _start(self):
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")  # no thread arenas
        self.proc = subprocess.Popen([sys.executable, "-m", "modelgram.fuzz.hostile", "--worker"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True, bufsize=1, env=env)

    def check(self, path: Path, format: str | None, timeout: float = TIMEOUT,
              measure: bool = False) -> dict:
        """The worker's verdict; `measure` adds "seconds" and tracemalloc's "peak" bytes."""
        if self.proc is None or self.proc.poll() is not None:
            self._start()
        request = {"path": str(path), "format": format, **({"measure": True} if measure else {})}
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
        if not ready:
            self.close()
            return {"outcome": "timeout", "detail": f"no answer in {timeout:.0f} s"}
        line = self.proc.stdout.readline()
        if not line:
            code = self.proc.wait()
            self.proc = None
            return {"outcome": "signal" if code < 0 else "died",
                    "detail": f"worker exited {code}"}
        return json.loads(line)

    def close(self):
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()
            self.proc = None


# -- the campaign ---------------------------------------------------------------------------------

@dataclass
class Failure:
    source: str
    how: str
    outcome: str
    detail: str
    saved: str = ""


@dataclass
class Tally:
    inputs: int = 0
    good: int = 0
    failures: Counter = field(default_factory=Counter)
    seconds: float = 0.0         # all inputs' validate and load
    slowest: float = 0.0         # one input's


def shares(files, inputs: int) -> list[tuple[Path, str, int]]:
    """(file, format, its share of `inputs`): each format's inputs spread over its files."""
    from modelgram.runtime import registry
    from modelgram.runtime.errors import ModelgramError
    by_format: dict[str, list[Path]] = {}
    for source in map(Path, files):
        try:
            fmt = registry.detect(source.read_bytes()[:4096], source.name).id
        except (ModelgramError, OSError):
            continue
        by_format.setdefault(fmt, []).append(source)
    out = []
    for fmt, sources in sorted(by_format.items()):
        each, extra = divmod(inputs, len(sources))
        out += [(s, fmt, each + (k < extra)) for k, s in enumerate(sources) if each + (k < extra)]
    return out


CHUNK = 250          # inputs a task: small enough to spread a format over the workers
SAVED_A_KIND = 3     # failures minimised and saved per (outcome, where): the rest are counted


def run(files, inputs: int = 10_000, seed: int = 0, save: Path | None = None,
        progress=None, timeout: float = TIMEOUT, jobs: int = 1
        ) -> tuple[dict[str, Tally], list[Failure]]:
    """`inputs` mutations per format, spread over its files, on `jobs` workers;
    (tally by format, failures). Seeded per file and chunk: the same inputs for any `jobs`."""
    tasks = [(source, fmt, start, min(CHUNK, share - start))
             for source, fmt, share in shares(files, inputs) for start in range(0, share, CHUNK)]
    planned = Counter()
    for _, fmt, _, n in tasks:
        planned[fmt] += n
    tallies = {fmt: Tally() for fmt in planned}
    failures: list[Failure] = []
    seen: Counter = Counter()
    lock = threading.Lock()
    pending = iter(tasks)

    def work():
        worker = Worker()
        try:
            with tempfile.TemporaryDirectory(prefix="modelgram-hostile-") as tmp:
                while True:
                    with lock:
                        task = next(pending, None)
                    if task is None:
                        return
                    _run_task(worker, Path(tmp), *task)
        finally:
            worker.close()

    def _run_task(worker, tmp: Path, source: Path, fmt: str, start: int, count: int):
        data = source.read_bytes()
        rng = random.Random(f"{seed}:{source.name}:{start}")
        for old in tmp.iterdir():
            old.unlink()
        # the input keeps its name: companions beside the source still resolve
        target = tmp / source.name
        for link in source.parent.iterdir():
            if link != source and not (tmp / link.name).exists():
                (tmp / link.name).symlink_to(link.resolve())
        for _ in range(count):
            how, mutated = mutate(rng, data)
            target.write_bytes(mutated)
            started = time.monotonic()
            answer = worker.check(target, fmt, timeout)
            took = time.monotonic() - started
            failure = None
            if answer["outcome"] != GOOD:
                failure = Failure(str(source), how, answer["outcome"], answer.get("detail", "") + (
                    f" at {answer['where']}" if "where" in answer else ""))
                kind = (answer["outcome"], answer.get("where", answer.get("detail", "")[:60]))
                with lock:
                    seen[kind] += 1
                    fresh = seen[kind] <= SAVED_A_KIND
                if save is not None and fresh:
                    small = minimise(worker, target, mutated, fmt, answer["outcome"], timeout)
                    with lock:
                        failure.saved = str(_save(save, source, small, failure))
            with lock:
                tally = tallies[fmt]
                tally.inputs += 1
                tally.seconds += took
                tally.slowest = max(tally.slowest, took)
                if failure is None:
                    tally.good += 1
                else:
                    tally.failures[failure.outcome] += 1
                    failures.append(failure)
        if progress:
            with lock:
                done = sum(t.inputs for t in tallies.values())
                progress(f"{fmt} {tallies[fmt].inputs}/{planned[fmt]}; all {done}/{planned.total()}, "
                         f"{counted(len(failures), 'failure')}")

    threads = [threading.Thread(target=work, daemon=True) for _ in range(max(1, jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return tallies, failures


def minimise(worker: Worker, target: Path, data: bytes, fmt: str, outcome: str,
             timeout: float, budget: int = 60) -> bytes:
    """A smaller input failing the same way: chunks removed while the outcome stays."""
    chunk = max(1, len(data) // 2)
    while chunk >= 1 and budget > 0:
        at, shrunk = 0, False
        while at < len(data) and budget > 0:
            candidate = data[:at] + data[at + chunk:]
            target.write_bytes(candidate)
            budget -= 1
            if worker.check(target, fmt, timeout)["outcome"] == outcome:
                data, shrunk = candidate, True
            else:
                at += chunk
        if not shrunk:
            chunk //= 2
    return data


def _save(folder: Path, source: Path, data: bytes, failure: Failure) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    digest = hashlib.sha256(data).hexdigest()[:12]
    path = folder / f"{source.stem}-{digest}{''.join(source.suffixes)}"
    path.write_bytes(data)
    path.with_name(path.name + ".json").write_text(json.dumps(
        {"source": source.name, "mutation": failure.how, "outcome": failure.outcome,
         "detail": failure.detail}, indent=2) + "\n")
    return path


def table(tallies: dict[str, Tally]) -> str:
    kinds = sorted({k for t in tallies.values() for k in t.failures})
    head = ["format", "inputs", "good", *(kinds or ["failures"]), "mean ms", "slowest s"]
    rows = [[fmt, str(t.inputs), str(t.good), *([str(t.failures[k]) for k in kinds] or ["0"]),
             f"{1000 * t.seconds / max(1, t.inputs):.0f}", f"{t.slowest:.2f}"] for fmt, t in sorted(tallies.items())]
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in [head, *rows])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m modelgram.fuzz.hostile",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*", metavar="FILE")
    ap.add_argument("--inputs", type=int, default=10_000,
                    help="mutations per format, spread over its files (%(default)s)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="workers (one a core)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--save", type=Path, default=Path("fuzz/regressions"), metavar="DIR",
                    help="where minimised failures go (default: %(default)s)")
    ap.add_argument("--timeout", type=float, default=TIMEOUT)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return _worker()
    if not args.files:
        ap.error("name at least one file")
    started = time.monotonic()
    tallies, failures = run(args.files, args.inputs, args.seed, args.save,
                            progress=lambda s: print(f"  {s}", file=sys.stderr, flush=True),
                            timeout=args.timeout, jobs=args.jobs)
    print(table(tallies))
    for f in failures[:50]:
        print(f"FAIL {f.outcome}: {Path(f.source).name}: {f.how}: {f.detail}"
              + (f" -> {f.saved}" if f.saved else ""))
    print(f"{counted(sum(t.inputs for t in tallies.values()), 'input')}, "
          f"{counted(len(failures), 'failure')}, "
          f"{time.monotonic() - started:.0f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
