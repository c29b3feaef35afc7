"""Fuzz other people's tools: exporters (converters) and importers (readers).

An exporter is a command `TOOL {in} {out}`; for each scene hypothesis draws
(fuzz/edge_scenes.py), `check_exporter`

1. writes it in the input format with our writer and validates the file (a scene our writer
   refuses, or writes invalid, is not the tool's fault: the example is rejected);
2. reads it back: that reference, not the drawn scene, is what the tool was given;
3. runs the command in a fresh folder with a timeout (its process group killed after it);
4. classifies the run: "signal" (killed by one: a crash), "hang" (the timeout), "exit"
   (non-zero status), "no-output" (status 0, no file), "invalid-output" (our validator
   finds errors in it), "unreadable-output" (our reader refuses it), or
   "difference:ASPECT" (the output differs from the reference outside the declared
   equivalence, fuzz/equivalence.py);
5. returns an Outcome with everything needed to replay it.

`fuzz_exporter` runs that under hypothesis: a failing scene is shrunk to a minimal one, each
kind of failure separately (each kind raises its own exception class, which is how
hypothesis tells bugs apart), and the last run of each kind, the minimal one, is saved as a
reproducer folder: the input file(s), the tool's output, report.json, command.sh (the exact
command, runnable) and the tool's version.

An importer is a command `TOOL {in}`: `fuzz_importer` feeds it files our writer made of drawn
scenes (valid) and grammar-aware mutations of them and of given files (fuzz/campaign.py's
mutations at header fields, tokens for text), and records "signal", "hang", "exit" on a
valid file (a reader may refuse a mutated one), and "counts" where `--counts REGEX` finds
numbers the tool prints that differ from our reading of the same valid file.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from hypothesis import HealthCheck, Phase, Verbosity, given, reject, settings
from hypothesis import seed as seeded
from hypothesis import strategies as st

from modelgram.fuzz import edge_scenes
from modelgram.fuzz.equivalence import Undeclarable, declare, differences
from modelgram.runtime import api, registry
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.progress import Progress
from modelgram.runtime.validate import validate

CRASH_SIGNALS = {signal.SIGSEGV, signal.SIGABRT, signal.SIGBUS, signal.SIGFPE, signal.SIGILL,
                 signal.SIGKILL, signal.SIGTRAP}
KINDS = ("signal", "hang", "exit", "no-output", "invalid-output", "unreadable-output",
         "difference", "counts")


@dataclass
class Run:
    command: str
    returncode: int | None
    seconds: float
    stdout: str
    stderr: str
    signal: str | None = None
    hung: bool = False


@dataclass
class Outcome:
    kind: str | None                     # None: passed
    detail: str
    folder: Path
    command: str
    run: Run | None = None
    input: Path | None = None
    output: Path | None = None
    report: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.kind is None


class Rejected(Exception):
    """Our side refused the example (our writer, its validation, or the plan)."""


class ToolFailure(AssertionError):
    """A tool failed; a subclass per kind, so hypothesis shrinks each kind on its own."""

    outcome: Outcome


_CLASSES: dict[str, type] = {}


def failure_class(kind: str) -> type:
    if kind not in _CLASSES:
        _CLASSES[kind] = type("ToolFailure_" + re.sub(r"\W", "_", kind), (ToolFailure,), {})
    return _CLASSES[kind]


# -- running a command --------------------------------------------------------------------------

def command_line(cmd: str, **paths) -> str:
    """The command with {in} and {out} replaced by the quoted paths."""
    for name, path in paths.items():
        cmd = cmd.replace("{" + name + "}", shlex.quote(str(path)))
    return cmd


def run_command(command: str, cwd: Path, timeout: float) -> Run:
    """Run a shell command in its own process group; the group is killed at the timeout."""
    started = time.monotonic()
    proc = subprocess.Popen(command, shell=True, cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
        hung = False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        hung = True
    rc = proc.returncode
    killed = None
    if not hung and rc is not None and rc < 0:
        killed = signal.Signals(-rc).name
    elif not hung and rc is not None and rc > 128 and rc - 128 in {int(s) for s in CRASH_SIGNALS}:
        killed = signal.Signals(rc - 128).name       # the shell reports its child's signal
    elif not hung and rc is not None and 256 - rc in {int(s) for s in CRASH_SIGNALS}:
        killed = signal.Signals(256 - rc).name       # a Python wrapper's sys.exit(-N) (cmeel's)
    return Run(command, rc, time.monotonic() - started, out.decode(errors="replace")[-4000:],
               err.decode(errors="replace")[-4000:], killed, hung)


def tool_version(cmd: str, explicit: str | None = None) -> str:
    """The tool's version: `explicit` (a command whose output says it), else the Debian
    package owning the command's program, else what `PROGRAM --version` prints."""
    if explicit:
        done = subprocess.run(explicit, shell=True, capture_output=True, text=True, timeout=30,
                              errors="replace")
        return (done.stdout + done.stderr).strip()[:400]
    words = shlex.split(cmd)
    while words and words[0] in ("sh", "bash", "-c", "env", "timeout"):
        words = shlex.split(words[1]) if words[0] == "-c" and len(words) > 1 else words[1:]
    program = shutil.which(words[0]) if words else None
    if not program:
        return "unknown"
    if shutil.which("dpkg"):
        found = subprocess.run(["dpkg", "-S", os.path.realpath(program)], capture_output=True,
                               text=True)
        if found.returncode == 0:
            package = found.stdout.split(":")[0].strip()
            version = subprocess.run(["dpkg-query", "-W", "-f", "${Version}", package],
                                     capture_output=True, text=True).stdout.strip()
            return f"{package} {version} ({program})"
    try:
        done = subprocess.run([program, "--version"], capture_output=True, text=True, timeout=10,
                              errors="replace")
        return f"{program}: {(done.stdout or done.stderr).strip().splitlines()[0][:200]}"
    except (OSError, subprocess.TimeoutExpired, IndexError):
        return program


def _extension(fmt: str) -> str:
    return registry.get(fmt).extensions[0]


def _summary(scene) -> dict:
    return {**scene.counts(), "mesh_names": [m.name for m in scene.meshes][:8],
            "polygon_sizes": sorted({int(s) for m in scene.meshes for s in m.corners()[0]})}


# -- exporters ----------------------------------------------------------------------------------

def write_input(scene, fmt: str, folder: Path) -> tuple[Path, object]:
    """Write the scene with our writer, validate it, read it back: (file, reference)."""
    path = folder / f"in{_extension(fmt)}"
    try:
        api.save(scene, path, fmt)
    except (ModelgramError, ValueError) as e:
        raise Rejected(f"our {fmt} writer refused the scene: {e}") from None
    report = validate(path, format=fmt)
    if not report.ok:
        raise Rejected(f"our {fmt} writer wrote an invalid file: {report.codes()[:3]}")
    try:
        return path, api.load(path, fmt)
    except ModelgramError as e:
        raise Rejected(f"our {fmt} reader refused our writer's file: {e}") from None


def check_exporter(cmd: str, from_: str, to: str, scene, *, timeout: float = 30,
                   equivalence: str = "full", folder: str | Path | None = None,
                   ignore=()) -> Outcome:
    """Run exporter `cmd` ('TOOL {in} {out}') on `scene` written as `from_`, and judge its
    `to` output (see the module's docstring). Raises Rejected when our side cannot make the
    input. `folder`: where to work (default: a new temporary folder, kept: the Outcome
    names its files). `ignore`: validation codes that do not make the output invalid (a
    finding already known, to look past it)."""
    folder = Path(folder) if folder else Path(tempfile.mkdtemp(prefix="modelgram-fuzz-"))
    folder.mkdir(parents=True, exist_ok=True)
    source, reference = write_input(scene, from_, folder)
    try:
        eq = declare(reference, from_, to, equivalence, drawn=scene)
    except Undeclarable as e:
        raise Rejected(f"{to} cannot hold the scene: {e}") from None
    output = folder / f"out{_extension(to)}"
    command = command_line(cmd, **{"in": source.name, "out": output.name})
    run = run_command(command, folder, timeout)
    report = {"from": from_, "to": to, "command": command, "equivalence": eq.to_dict(),
              "input": _summary(reference), "returncode": run.returncode,
              "seconds": round(run.seconds, 3), "stderr": run.stderr[-1500:]}

    def outcome(kind, detail, **more):
        report.update(kind=kind, detail=detail, **more)
        return Outcome(kind, detail, folder, command, run, source, output, report)

    if run.hung:
        return outcome("hang", f"no exit within {timeout:g} s")
    if run.signal:
        return outcome("signal", f"killed by {run.signal}")
    if run.returncode:
        said = run.stderr.strip() or run.stdout.strip() or _log_errors(folder)
        return outcome("exit", f"exit status {run.returncode}: {_last_line(said)}")
    if not output.exists():
        return outcome("no-output", f"exit status 0 but no {output.name} written")
    checked = validate(output, format=to, ignore=ignore)
    if not checked.ok:
        errors = [f for f in checked.findings if str(f.severity) == "error"]
        return outcome("invalid-output", "; ".join(f"{f.code}: {f.message}" for f in errors[:3]),
                       findings=[f.to_json() for f in errors[:20]])
    try:
        result = api.load(output, to)
    except ModelgramError as e:
        return outcome("unreadable-output", str(e))
    report["output"] = _summary(result)
    found = differences(reference, result, eq)
    if found:
        aspect = found[0][0]
        return outcome(f"difference:{aspect}", found[0][1],
                       differences=[{"aspect": a, "message": m} for a, m in found[:10]])
    return outcome(None, "ok")


def _log_errors(folder: Path) -> str:
    """The lines saying "error" of the logs a silent tool left in its folder."""
    lines = [ln for log in sorted(folder.glob("*.log"))
             for ln in log.read_text(errors="replace").splitlines() if "error" in ln.lower()]
    return "\n".join(lines)


def _last_line(text: str) -> str:
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    return lines[-1][:300] if lines else ""


@dataclass
class Summary:
    tool: str
    version: str
    examples: int
    runs: int = 0
    rejected: int = 0
    passed: int = 0
    failures: dict[str, int] = field(default_factory=dict)       # kind -> failing runs
    reproducers: dict[str, str] = field(default_factory=dict)    # kind -> folder
    minimal: dict[str, dict] = field(default_factory=dict)       # kind -> its report
    seconds: float = 0.0
    note: str = ""

    @property
    def ok(self) -> bool:
        return not self.failures

    def to_dict(self) -> dict:
        return dataclasses.asdict(self) | {"ok": self.ok}

    def table(self) -> str:
        lines = [f"{self.tool}  ({self.version})",
                 f"examples asked {self.examples}, tool runs {self.runs} (shrinking included), "
                 f"passed {self.passed}, rejected by our side {self.rejected}, "
                 f"{self.seconds:.1f} s"]
        if not self.failures:
            lines.append("no failure")
        else:
            width = max(len(k) for k in self.failures)
            lines.append(f"{'KIND':<{width}}  RUNS  MINIMAL REPRODUCER")
            for kind, n in sorted(self.failures.items()):
                lines.append(f"{kind:<{width}}  {n:>4}  {self.reproducers.get(kind, '-')}")
                detail = self.minimal.get(kind, {}).get("detail", "")
                if detail:
                    lines.append(f"{'':<{width}}        {detail[:160]}")
        if self.note:
            lines.append(self.note)
        return "\n".join(lines)


class _Campaign:
    """The state one hypothesis run shares: counts, and the last failing folder per kind
    (hypothesis replays each kind's minimal example last)."""

    def __init__(self, summary: Summary, out: Path | None, progress: bool, label: str):
        self.summary = summary
        self.out = out
        self.last: dict[str, Outcome] = {}
        self.known: set[str] = set()
        self.known_hits = 0                    # runs of this round failing in a known way
        self.round_start = 0                   # runs before this round
        self.bar = Progress(label, summary.examples, enabled=progress)
        self.work = Path(tempfile.mkdtemp(prefix="modelgram-fuzz-"))

    def folder(self) -> Path:
        return Path(tempfile.mkdtemp(dir=self.work))

    def record(self, outcome: Outcome) -> None:
        s = self.summary
        s.runs += 1
        self.bar.advance(note=f"{sum(s.failures.values()) + (not outcome.ok)} failing runs")
        if outcome.ok:
            s.passed += 1
            shutil.rmtree(outcome.folder, ignore_errors=True)
            return
        s.failures[outcome.kind] = s.failures.get(outcome.kind, 0) + 1
        if outcome.kind in self.known:         # found and shrunk in an earlier round
            shutil.rmtree(outcome.folder, ignore_errors=True)
            self.known_hits += 1
            reject()
        previous = self.last.get(outcome.kind)
        if previous is not None:
            shutil.rmtree(previous.folder, ignore_errors=True)
        self.last[outcome.kind] = outcome
        failure = failure_class(outcome.kind)(f"{outcome.kind}: {outcome.detail}")
        failure.outcome = outcome
        raise failure

    def finish(self, extra: dict) -> Summary:
        self.bar.close()
        out = self.out or Path("fuzz-findings")
        for kind, outcome in self.last.items():
            where = out / re.sub(r"\W+", "-", kind).strip("-")
            if where.exists():
                shutil.rmtree(where)
            shutil.copytree(outcome.folder, where)
            report = {**outcome.report, **extra, "kind": kind}
            (where / "report.json").write_text(json.dumps(report, indent=2, default=str) + "\n")
            (where / "command.sh").write_text(
                f"#!/bin/sh\n# {kind}: {outcome.detail[:200]}\ncd \"$(dirname \"$0\")\"\n"
                f"{outcome.command}\n")
            (where / "version.txt").write_text(self.summary.version + "\n")
            self.summary.reproducers[kind] = str(where)
            self.summary.minimal[kind] = {"detail": outcome.detail,
                                          "input": outcome.report.get("input")}
        shutil.rmtree(self.work, ignore_errors=True)
        return self.summary


def _hypothesis_settings(examples: int) -> settings:
    return settings(max_examples=examples, database=None, deadline=None,
                    suppress_health_check=list(HealthCheck), report_multiple_bugs=True,
                    phases=(Phase.explicit, Phase.generate, Phase.shrink),
                    verbosity=Verbosity.quiet, print_blob=False)


ROUNDS = 4


class _RoundOver(BaseException):
    """Not an Exception: hypothesis lets it through at once, unshrunk."""


def _drive(campaign: _Campaign, strategy, body, examples: int, seed: int) -> None:
    """Run `body(value)` over `strategy` under hypothesis; failures end as reproducers.
    Hypothesis stops looking soon after its first failure, so the campaign runs in rounds
    (at most ROUNDS, each with the next seed, while examples remain): a round treats the
    kinds found before as rejected examples, so it looks for other kinds, and shrinks those."""
    from hypothesis.errors import HypothesisException, Unsatisfiable

    def test(value):
        hits, others = campaign.known_hits, campaign.summary.runs - campaign.round_start - campaign.known_hits
        if hits >= examples or hits >= 20 and hits > 9 * others:
            raise _RoundOver                   # the tool fails mostly in known ways
        try:
            outcome = body(value, campaign.folder())
        except Rejected:
            campaign.summary.rejected += 1
            reject()
        campaign.record(outcome)

    for round in range(ROUNDS):
        campaign.known, campaign.known_hits = set(campaign.last), 0
        campaign.round_start = campaign.summary.runs
        remaining = examples - campaign.summary.passed
        if remaining <= 0:
            break
        try:
            seeded(seed + round)(_hypothesis_settings(remaining)(given(strategy)(test)))()
        except (ToolFailure, BaseExceptionGroup):
            pass
        except (Unsatisfiable, _RoundOver):    # every example failed in a known way
            break
        except HypothesisException as e:       # a failure it could not replay, say
            campaign.summary.note = f"hypothesis: {type(e).__name__}: {str(e).splitlines()[0][:200]}"
        if set(campaign.last) == campaign.known:
            break                              # nothing new this round


def default_scenes(from_: str, to: str, **knobs):
    """The scene strategy for a pair of formats: every knob on, the sizes at the input
    format's limits now and then (see fuzz/edge_scenes.py)."""
    knobs.setdefault("limits", from_ if _has_limits(from_) else None)
    return edge_scenes.scenes(**knobs)


def _has_limits(fmt: str) -> bool:
    from modelgram.runtime.convert import holds_of, mesh_limits
    spec = registry.get(fmt)
    limits = mesh_limits(spec, holds_of(spec))
    return limits.vertices is not None or limits.faces is not None


def fuzz_exporter(cmd: str, from_: str, to: str, *, examples: int = 100, seed: int = 0,
                  timeout: float = 30, out: str | Path | None = None,
                  equivalence: str = "full", strategy=None, progress: bool = True,
                  version: str | None = None, ignore=()) -> Summary:
    """Fuzz exporter `cmd` from format `from_` to `to`; reproducers go under `out`."""
    started = time.monotonic()
    summary = Summary(cmd, tool_version(cmd, version), examples)
    campaign = _Campaign(summary, Path(out) if out else None, progress, f"fuzz-exporter {to}")
    strategy = strategy if strategy is not None else default_scenes(from_, to)
    _drive(campaign, strategy, lambda scene, folder: check_exporter(
        cmd, from_, to, scene, timeout=timeout, equivalence=equivalence, folder=folder,
        ignore=ignore), examples, seed)
    summary.seconds = time.monotonic() - started
    return campaign.finish({"found_by": f"modelgram fuzz-exporter --from {from_} --to {to} "
                                        f"--cmd {shlex.quote(cmd)} --examples {examples} "
                                        f"--seed {seed} --equivalence {equivalence}"
                                        + "".join(f" --ignore {c}" for c in ignore),
                            "version": summary.version})


# -- importers ----------------------------------------------------------------------------------

@st.composite
def importer_inputs(draw, fmt: str, corpus: tuple[Path, ...] = (), mutate: bool = True,
                    **knobs):
    """(bytes, file name, scene counts or None when mutated, what was done): a file our
    writer made of a drawn scene, or a corpus file, and 0..3 grammar-aware mutations."""
    from modelgram.fuzz import campaign
    import random
    if corpus and draw(st.booleans()):
        path = draw(st.sampled_from(corpus))
        data, name, counts, how = path.read_bytes(), path.name, None, f"corpus {path.name}"
    else:
        scene = draw(edge_scenes.scenes(**knobs))
        folder = Path(tempfile.mkdtemp(prefix="modelgram-fuzz-in-"))
        try:
            path, reference = write_input(scene, fmt, folder)
            data, name, counts, how = path.read_bytes(), path.name, reference.counts(), "generated"
        except Rejected:
            reject()
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    edits = draw(st.sampled_from([1, 2, 3, 0])) if mutate else 0     # most inputs mutated
    if edits:
        rng = random.Random(draw(st.integers(0, 2 ** 32 - 1)))
        spec = registry.get(fmt)
        done = []
        for _ in range(edits):
            data, what = _mutated(campaign, spec, data, rng)
            done.append(what)
        how += "; mutated: " + "; ".join(done)
        counts = None
    return data, name, counts, how


def _mutated(campaign, spec, data: bytes, rng) -> tuple[bytes, str]:
    """One grammar-aware mutation: a header field or bytes (binary), a token (text)."""
    from modelgram.runtime.text import TextGrammar
    grammar = getattr(spec, "grammar", None)
    if isinstance(grammar, TextGrammar):
        text = data.decode(grammar.encoding, errors="replace")
        new, what = campaign.mutate_text(rng, text, campaign.text_tokens(grammar, text))
        return new.encode(grammar.encoding, errors="replace"), what
    try:
        fields = campaign.header_fields(spec, data)
    except Exception:                           # a grammar without binary sections
        fields = ()
    try:
        return campaign.mutate(rng, data, fields=fields)
    except Exception:
        i = rng.randrange(max(len(data), 1))
        return data[:i] + bytes([rng.randrange(256)]) + data[i + 1:], f"byte {i}"


def check_importer(cmd: str, fmt: str, data: bytes, name: str, counts: dict | None = None, *,
                   timeout: float = 30, counts_pattern: str | None = None,
                   folder: str | Path | None = None, how: str = "") -> Outcome:
    """Run importer `cmd` ('TOOL {in}') on one file; `counts`: our reading of it when it is
    valid (then a non-zero exit is a failure, and so are counts the tool prints that differ)."""
    folder = Path(folder) if folder else Path(tempfile.mkdtemp(prefix="modelgram-fuzz-"))
    folder.mkdir(parents=True, exist_ok=True)
    source = folder / name
    source.write_bytes(data)
    command = command_line(cmd, **{"in": source.name})
    run = run_command(command, folder, timeout)
    report = {"format": fmt, "command": command, "made": how, "valid_input": counts is not None,
              "ours": counts, "returncode": run.returncode, "seconds": round(run.seconds, 3),
              "stderr": run.stderr[-1500:], "stdout": run.stdout[-1500:]}

    def outcome(kind, detail):
        report.update(kind=kind, detail=detail)
        return Outcome(kind, detail, folder, command, run, source, None, report)

    if run.hung:
        return outcome("hang", f"no exit within {timeout:g} s")
    if run.signal:
        return outcome("signal", f"killed by {run.signal}")
    if counts is not None and run.returncode:
        return outcome("exit", f"exit status {run.returncode} on a valid file: "
                               f"{_last_line(run.stderr or run.stdout)}")
    if counts is not None and counts_pattern and not run.returncode:
        theirs = {k.lower(): int(v) for m in re.finditer(counts_pattern, run.stdout, re.MULTILINE)
                  for k, v in m.groupdict().items() if v is not None}
        wrong = {k: (v, counts[k]) for k, v in theirs.items() if k in counts and counts[k] != v}
        if wrong:
            return outcome("counts", ", ".join(f"{k}: tool {a}, ours {b}" for k, (a, b) in wrong.items()))
    return outcome(None, "ok")


def fuzz_importer(cmd: str, fmt: str, *, examples: int = 100, seed: int = 0,
                  timeout: float = 30, out: str | Path | None = None, corpus=(),
                  counts_pattern: str | None = None, mutate: bool = False,
                  progress: bool = True, version: str | None = None, **knobs) -> Summary:
    started = time.monotonic()
    summary = Summary(cmd, tool_version(cmd, version), examples)
    campaign = _Campaign(summary, Path(out) if out else None, progress, f"fuzz-importer {fmt}")
    strategy = importer_inputs(fmt, tuple(Path(p) for p in corpus), mutate, **knobs)
    _drive(campaign, strategy, lambda value, folder: check_importer(
        cmd, fmt, value[0], value[1], value[2], timeout=timeout, counts_pattern=counts_pattern,
        folder=folder, how=value[3]), examples, seed)
    summary.seconds = time.monotonic() - started
    found_by = (f"modelgram fuzz-importer --format {fmt} --cmd {shlex.quote(cmd)} "
                f"--examples {examples} --seed {seed}"
                + "".join(f" --mutate {shlex.quote(str(p))}" for p in corpus)
                + (f" --counts {shlex.quote(counts_pattern)}" if counts_pattern else ""))
    return campaign.finish({"found_by": found_by, "version": summary.version})


# -- command line -------------------------------------------------------------------------------

def print_summary(summary: Summary, as_json: bool) -> int:
    if as_json:
        print(json.dumps(summary.to_dict(), indent=2, default=str))
    else:
        print(summary.table())
    return 0 if summary.ok else 1
