"""Robustness campaign: truncate and mutate real files; modelgram must fail only in its own way.

For every input made from a source file (the file itself, its prefixes, random mutations):

* `spec.parse` returns a document or raises a ModelgramError that says where (an offset, or a
  line for text formats);
* a parsed document builds back to exactly the input bytes: the engine keeps layouts and
  bytes it would not write itself, so this holds for any readable input;
* `modelgram.validate(data)` returns a report, never raises, and reports STRUCT_UNREADABLE
  exactly when parse refused the input;
* none of it warns (numpy's "invalid value" on a signalling NaN, say): a warning is noise to
  the user, and an exception under `-W error`;
* nothing takes longer than `slow_seconds` or allocates more than `memory_limit`: tracemalloc
  measures a sample of the inputs exactly, the process's peak RSS is watched on all of them.

Truncations include every header and block boundary of the parsed source (chain elements',
such as md3 surfaces, too). Half the integer mutations hit a header field of some section
(`header_fields`): counts that lie (num_surfaces), chains that break (a surface's ofs_end a
little off, 0 or negative), offsets that point before their section.

Anything else is a failure, saved with its input so it can be replayed alone:

    python -m modelgram.fuzz.campaign FILE... [--mutations N] [--seed S] [--truncations all|N]
    python -m modelgram.fuzz.campaign fuzz-failures/faerie-roundtrip-0123abcd.md2 \\
        --mutations 0 --truncations 0
"""

from __future__ import annotations

import argparse
import hashlib
import json
import random
import re
import signal
import sys
import time
import tracemalloc
import traceback
import warnings
from collections import Counter
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import construct as cs

from modelgram.runtime import registry
from modelgram.runtime.binary import Section
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.progress import Progress
from modelgram.runtime.text import TextGrammar, Tokens
from modelgram.runtime.validate import validate
from modelgram.runtime.wording import counted

try:
    import resource
except ImportError:             # not POSIX: no RSS watch, no address-space cap
    resource = None

MiB = 1 << 20

# Values that break size arithmetic: zero, signs, int32 and int16 edges, powers of two, and
# counts of k-byte items that just fill 2 GiB (a record of a few more bytes then overflows
# int32: md2 frames of (2**31 - 1) // 4 vertices did). The file's length is added per input.
INTERESTING_INTS = (0, 1, -1, 2**31 - 1, -2**31, 2**15 - 1, -2**15, 2**16, 2**24, 2**30,
                    *((2**31 - 1) // k for k in (2, 4, 8, 12, 16)))
KEPT_FAILURE_INPUTS = 100      # inputs kept in memory; every failure is still counted


class Hang(BaseException):
    """Raised by the alarm inside a stuck input; BaseException so no `except Exception` in the
    code under test swallows it."""


@dataclass
class Failure:
    kind: str           # foreign-exception, unlocated-error, rebuild, roundtrip, validate-raised,
                        # inconsistent, warning, hang, slow, memory
    label: str          # how the input was made from the source
    detail: str
    data: bytes = field(default=b"", repr=False)
    saved: str | None = None

    def to_json(self) -> dict:
        return {"kind": self.kind, "input": self.label, "detail": self.detail,
                "size": len(self.data), "saved": self.saved}


@dataclass
class CampaignResult:
    source: str
    format: str
    size: int
    seed: int
    inputs: int = 0
    parsed: int = 0
    refused: Counter = field(default_factory=Counter)       # ModelgramError class -> inputs
    refused_at: Counter = field(default_factory=Counter)    # error path -> inputs
    findings: Counter = field(default_factory=Counter)      # validate's code -> findings
    failures: list[Failure] = field(default_factory=list)
    failure_kinds: Counter = field(default_factory=Counter)
    seconds: float = 0.0
    traced_inputs: int = 0
    peak_traced: int = 0
    peak_traced_input: str = ""
    slowest: float = 0.0
    slowest_input: str = ""

    @property
    def ok(self) -> bool:
        return not self.failure_kinds

    def to_json(self) -> dict:
        return {"source": self.source, "format": self.format, "size": self.size,
                "seed": self.seed, "inputs": self.inputs, "seconds": round(self.seconds, 3),
                "parsed": self.parsed, "refused": dict(self.refused),
                "refused_at": dict(self.refused_at.most_common()),
                "findings": dict(self.findings.most_common()),
                "slowest": {"seconds": round(self.slowest, 4), "input": self.slowest_input},
                "memory": {"traced_inputs": self.traced_inputs, "peak_bytes": self.peak_traced,
                           "input": self.peak_traced_input},
                "failure_kinds": dict(self.failure_kinds),
                "failures": [f.to_json() for f in self.failures]}

    def to_text(self) -> str:
        refused = sum(self.refused.values())
        lines = [f"{self.source} ({self.format}, {counted(self.size, 'byte')}, seed {self.seed}): "
                 f"{counted(self.inputs, 'input')} in {self.seconds:.1f} s",
                 f"  parsed           {self.parsed}",
                 f"  refused          {refused}  "
                 + ", ".join(f"{k} {v}" for k, v in self.refused.most_common()),
                 "    where          " + ", ".join(f"{k} {v}" for k, v in self.refused_at.most_common(8)),
                 "  findings         " + (", ".join(f"{k} {v}" for k, v in self.findings.most_common())
                                         or "none"),
                 f"  slowest input    {self.slowest * 1000:.1f} ms ({self.slowest_input})",
                 f"  peak memory      {self.peak_traced / MiB:.1f} MiB traced over "
                 f"{counted(self.traced_inputs, 'sampled input')} ({self.peak_traced_input})"]
        if self.ok:
            lines.append("  failures         none")
        else:
            lines.append("  failures         " + ", ".join(f"{k} {v}" for k, v in self.failure_kinds.items()))
            for f in self.failures:
                where = f" -> {f.saved}" if f.saved else ""
                lines.append(f"    {f.kind}: {f.label}{where}\n      " + f.detail.strip().replace("\n", "\n      "))
        return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# inputs

@dataclass(frozen=True)
class HeaderField:
    """An integer field of a section header, located in one file."""

    offset: int         # in the file
    size: int           # bytes
    signed: bool
    path: str           # JSON pointer: /surfaces/0/ofs_end


def mutate(rng: random.Random, data: bytes, *, fields: Sequence[HeaderField] = (),
           byteorder: str = "little") -> tuple[bytes, str]:
    """1 to 3 random edits of `data`, and what they were. `fields` are the integer header
    fields of the source (`header_fields`): half of the integer edits hit one of them."""
    buf = bytearray(data)
    done = [_edit(rng, buf, fields, byteorder) for _ in range(rng.randint(1, 3))]
    return bytes(buf), "; ".join(done)


def _edit(rng, buf: bytearray, fields: Sequence[HeaderField], byteorder: str) -> str:
    if len(buf) < 4:
        buf.append(rng.randrange(256))
        return "append a byte"
    op = rng.choice(("bit", "byte", "int", "int", "splice"))
    if op == "bit":
        pos, bit = rng.randrange(len(buf)), rng.randrange(8)
        buf[pos] ^= 1 << bit
        return f"flip bit {bit} of byte {pos}"
    if op == "byte":
        pos, value = rng.randrange(len(buf)), rng.choice((0x00, 0xFF, rng.randrange(256)))
        buf[pos] = value
        return f"byte {pos} = 0x{value:02x}"
    if op == "int":
        usable = [f for f in fields if f.offset + f.size <= len(buf)]
        if usable and rng.random() < 0.5:
            return _edit_field(rng, buf, rng.choice(usable), byteorder)
        pos = rng.randrange(len(buf) - 3)
        value = rng.choice(INTERESTING_INTS + (len(buf), len(buf) + 1, rng.randrange(-2**31, 2**31)))
        buf[pos:pos + 4] = value.to_bytes(4, byteorder, signed=True)
        return f"int32 {value} at {pos}"
    start = rng.randrange(len(buf))
    n = min(rng.choice((1, 4, 16, 64, 1024)), len(buf) - start)
    chunk = bytes(buf[start:start + n])
    kind = rng.choice(("copy", "insert", "delete"))
    if kind == "delete":
        del buf[start:start + n]
        return f"delete {n} bytes at {start}"
    dest = rng.randrange(len(buf) + 1)
    if kind == "insert":
        buf[dest:dest] = chunk
        return f"insert {n} bytes from {start} at {dest}"
    buf[dest:dest + n] = chunk
    return f"copy {n} bytes from {start} to {dest}"


def _edit_field(rng, buf: bytearray, f: HeaderField, byteorder: str) -> str:
    """A count, offset or size that lies: an interesting value, a little off the true one (a
    chain's next element inside the previous one), or its negation (an offset before its
    section)."""
    raw = bytes(buf[f.offset:f.offset + f.size])
    current = int.from_bytes(raw, byteorder, signed=f.signed)
    value = rng.choice(INTERESTING_INTS + (len(buf), len(buf) + 1, -current,
                                           *(current + d for d in (-8, -4, -1, 1, 4, 8))))
    bits = 8 * f.size
    value &= (1 << bits) - 1                      # what the field's bytes can hold
    if f.signed and value >= 1 << (bits - 1):
        value -= 1 << bits
    buf[f.offset:f.offset + f.size] = value.to_bytes(f.size, byteorder, signed=f.signed)
    return f"{f.path} = {value} (was {current}, at {f.offset})"


def _sections(spec, data: bytes):
    """(pointer, section, section data, file offset) of every section of a binary file as the
    engine reads it: the root, then each chain element. Just the root's header (with no data)
    when the file does not parse; nothing for formats without sections."""
    grammar = spec.grammar
    if not isinstance(grammar, Section):
        return []
    try:
        with warnings.catch_warnings():     # as a foreign exception, the checker's to report
            warnings.simplefilter("ignore")
            doc = spec.parse(data)
    except Exception:
        return [("", grammar, None, 0)]
    out = []

    def walk(section, values, ptr):
        out.append((ptr, section, values, doc.meta["bases"][ptr]))
        for chain in section.chains():
            for i, element in enumerate(values[chain.name]):
                walk(chain.section, element, f"{ptr}/{chain.name}/{i}")

    walk(grammar, doc.data, "")
    return out


def header_fields(spec, data: bytes) -> list[HeaderField]:
    """The integer header fields of every section of `data` (md3: the model's header and each
    surface's): where counts, offsets and sizes live."""
    out = []
    for ptr, section, _, base in _sections(spec, data):
        pos = base
        for sc in section.header.subcons:
            con = _format_field(sc)
            code = con.fmtstr[-1] if con is not None else ""
            if code and code in "bhilqBHILQ":
                out.append(HeaderField(pos, sc.sizeof(), code.islower(), f"{ptr}/{sc.name}"))
            pos += sc.sizeof()
    return out


def block_edges(spec, data: bytes) -> set[int]:
    """Where every section's header and every block of the parsed `data` start and end."""
    edges = set()
    for _, section, values, base in _sections(spec, data):
        edges |= {base, base + section.header_size}
        for b in section.plain_blocks() if values is not None else ():
            ofs, arr = values[b.offset], values[b.name]
            if not arr.size or (b.negative_offset and ofs >= 0):
                continue
            start = base + (-ofs if b.negative_offset else ofs)
            items = values[b.variable.items].nbytes if b.variable else 0   # md4's weights
            edges |= {start, start + arr.nbytes + items}
    return edges


def truncation_points(spec, data: bytes, truncations, rng: random.Random) -> list[int]:
    """Prefix lengths to try: all of them, or N of them that include every header and block
    boundary (and one byte either side) of the parsed original, chain elements' included."""
    if truncations == "all":
        return list(range(len(data)))
    n = int(truncations)
    if n <= 0:
        return []
    marks = {0, 1}
    for edge in block_edges(spec, data):
        marks |= {edge - 1, edge, edge + 1}
    points = sorted(p for p in marks if 0 <= p < len(data))[:n]
    rest = sorted(set(range(len(data))) - set(points))
    return sorted(points + rng.sample(rest, min(len(rest), n - len(points))))


def _format_field(con) -> cs.FormatField | None:
    """The plain number a header field is, under its names and wrappers (Expect)."""
    while not isinstance(con, cs.FormatField) and hasattr(con, "subcon"):
        con = con.subcon
    return con if isinstance(con, cs.FormatField) else None


def _byteorder(grammar) -> str:
    for sc in getattr(getattr(grammar, "header", None), "subcons", ()):
        con = _format_field(sc)
        if con is not None:
            return "big" if con.fmtstr[0] == ">" else "little"
    return "little"


# ---------------------------------------------------------------------------------------------
# text inputs: token-level mutations

# What a number token may become: digits turned letters, too big for any type, not a number,
# a negative zero, an int32 edge, an exponent past double.
NUMBER_CORRUPTIONS = ("nan", "-nan", "inf", "-inf", "-0", "-0.0", "1e400", "-1e400",
                      "99999999999999999999999999", "2147483648", "-2147483649", "-1", "0",
                      "0x10", "1e5", "+1", "1.", ".5", "1,5")
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def text_tokens(grammar: TextGrammar, text: str) -> list[tuple[int, int, str, str]]:
    """(start, end, kind, value) of every token of `text`; [] when it does not lex."""
    try:
        t = Tokens(text, grammar.lexer, blocks=False)      # every number a token of its own
    except ModelgramError:
        return []
    return [(int(t.starts[i]), int(t.ends[i]), t.kinds[i], t.values[i]) for i in range(len(t))]


def mutate_text(rng: random.Random, text: str, tokens) -> tuple[str, str]:
    """1 or 2 token-level edits of `text` (latin-1 decoded bytes, so offsets are bytes'):
    a token deleted or duplicated, a number corrupted, a quote or a brace removed."""
    if not tokens:
        return text, "none: no tokens"
    numbers = [t for t in tokens if NUMBER.match(t[3])]
    strings = [t for t in tokens if t[2] == "string"]
    braces = [t for t in tokens if t[3] in "{}"]
    edits = []
    for _ in range(rng.randint(1, 2)):
        op = rng.choice(("delete", "duplicate", "number", "number", "quote", "brace"))
        pool = {"number": numbers, "quote": strings, "brace": braces}.get(op) or tokens
        edits.append((op, rng.choice(pool)))
    # right to left, one edit per token, so the offsets of the others stay valid
    done, seen = [], set()
    for op, (start, end, kind, value) in sorted(edits, key=lambda e: -e[1][0]):
        if start in seen:
            continue
        seen.add(start)
        if op == "delete":
            text = text[:start] + text[end:]
            done.append(f"delete {value[:20]!r} at {start}")
        elif op == "duplicate":
            text = text[:end] + " " + value + text[end:]
            done.append(f"duplicate {value[:20]!r} at {start}")
        elif op == "number":
            if NUMBER.match(value) and rng.random() < 0.3:
                new = value.translate(str.maketrans("0123456789", "oIzEhSGTBq"))
            else:
                new = rng.choice(NUMBER_CORRUPTIONS)
            text = text[:start] + new + text[end:]
            done.append(f"{value[:20]!r} -> {new!r} at {start}")
        elif op == "quote":
            at = start if kind != "string" or rng.random() < 0.5 else end - 1
            if text[at] == '"':
                text = text[:at] + text[at + 1:]
                done.append(f"remove the quote at {at}")
            else:
                text = text[:start] + text[end:]
                done.append(f"delete {value[:20]!r} at {start}")
        else:
            text = text[:start] + text[end:]
            done.append(f"remove {value!r} at {start}")
    return text, "; ".join(reversed(done))


# -- XML documents: attributes, elements, numbers (any grammar of the XML engine) -------------

_XML_TAG = re.compile(rb"<(/?)([A-Za-z_][\w.:-]*)(?:\s[^<>]*?)?(/?)>")
_XML_ATTRIBUTE = re.compile(rb"""\s([A-Za-z_][\w.:-]*)\s*=\s*("[^"<]*"|'[^'<]*')""")
_XML_NUMBER = re.compile(rb"(?<![\w.#-])[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?(?![\w.])")
ATTRIBUTE_VALUES = (b"", b"-1", b"0", b"4294967296", b"99999999999999999999", b"nan", b"#",
                    b"#nowhere", b"x y", b"&amp;", b"&#0;", b"\xc3\x28", b"1e999")


def xml_elements(data: bytes, most: int = 20000) -> list[tuple[int, int]]:
    """(start, end) of the elements of a document, by its tags (a stack of open tags;
    comments, processing instructions and CDATA are not tags here): at most `most`, the
    first ones."""
    spans, open_tags = [], []
    for m in _XML_TAG.finditer(data):
        if len(spans) >= most:
            break
        if m.group(1):                                   # an end tag
            while open_tags and open_tags[-1][0] != m.group(2):
                open_tags.pop()
            if open_tags:
                spans.append((open_tags.pop()[1], m.end()))
        elif m.group(3):                                 # an empty element
            spans.append((m.start(), m.end()))
        else:
            open_tags.append((m.group(2), m.start()))
    return spans


def mutate_xml(rng: random.Random, data: bytes, elements) -> tuple[bytes, str]:
    """One or two XML-aware edits: an attribute's value replaced, the attribute deleted or
    given twice; an element deleted, or duplicated (1, 2 or 100 times; 100 only where that
    adds at most 1 MiB); a number in a text
    or an attribute corrupted (NUMBER_CORRUPTIONS, or its digits turned to letters)."""
    done = []
    for _ in range(rng.randint(1, 2)):
        op = rng.choice(("attribute", "attribute", "delete", "duplicate", "number", "number"))
        if op in ("delete", "duplicate") and elements:
            a, b = rng.choice(elements)
            if b > len(data) or data[a:a + 1] != b"<":
                continue                                 # moved by the first edit
            if op == "delete":
                data = data[:a] + data[b:]
                done.append(f"element at {a} deleted")
            else:
                times = rng.choice((1, 2, 100))
                if times == 100 and (b - a) * times > 1 << 20:
                    times = 2                # a copy, not a larger file (hostile.py's job)
                data = data[:b] + data[a:b] * times + data[b:]
                done.append(f"element at {a} x {times + 1}")
        elif op == "attribute":
            found = list(_XML_ATTRIBUTE.finditer(data, 0, min(len(data), 1 << 20)))
            if not found:
                continue
            m = rng.choice(found)
            how = rng.choice(("value", "value", "delete", "twice"))
            if how == "value":
                value = rng.choice(ATTRIBUTE_VALUES)
                data = data[:m.start(2)] + b'"' + value + b'"' + data[m.end(2):]
                done.append(f"@{m.group(1).decode(errors='replace')} at {m.start()} = {value!r}")
            elif how == "delete":
                data = data[:m.start()] + data[m.end():]
                done.append(f"@{m.group(1).decode(errors='replace')} at {m.start()} deleted")
            else:
                data = data[:m.end()] + data[m.start():m.end()] + data[m.end():]
                done.append(f"@{m.group(1).decode(errors='replace')} at {m.start()} twice")
        else:
            found = list(_XML_NUMBER.finditer(data, 0, min(len(data), 1 << 20)))
            if not found:
                continue
            m = rng.choice(found)
            value = m.group().decode()
            new = value.translate(str.maketrans("0123456789", "oIzEhSGTBq")) \
                if rng.random() < 0.3 else rng.choice(NUMBER_CORRUPTIONS)
            data = data[:m.start()] + new.encode() + data[m.end():]
            done.append(f"{value[:20]!r} -> {new[:20]!r} at {m.start()}")
    return data, "; ".join(done) or "none"


def xml_truncations(data: bytes, truncations, rng: random.Random) -> list[int]:
    """Line truncations, and cuts just inside and after tags (a sample of N, or 400)."""
    cuts = set(line_truncations(data, truncations, rng))
    tags = [p for m in _XML_TAG.finditer(data) for p in (m.start() + 1, m.end() - 1, m.end())]
    n = 400 if truncations == "all" else int(truncations)
    cuts |= set(rng.sample(tags, min(len(tags), n)))
    return sorted(p for p in cuts if 0 <= p < len(data))


def line_truncations(data: bytes, truncations, rng: random.Random,
                     max_lines: int = 6000) -> list[int]:
    """Prefix lengths of a text: "all" cuts at every line end and start (a sample of
    `max_lines` lines for longer files) and a sample of byte offsets; N: N of each."""
    ends = [i for i, b in enumerate(data) if b == 10]
    marks = {0}
    lines = ends if truncations == "all" and len(ends) <= max_lines else \
        sorted(rng.sample(ends, min(len(ends), max_lines if truncations == "all" else int(truncations))))
    for e in lines:
        marks |= {e, e + 1}
    n = 200 if truncations == "all" else int(truncations)
    if n <= 0:
        return []
    marks |= set(rng.sample(range(len(data)), min(len(data), n)))
    return sorted(p for p in marks if 0 <= p < len(data))


# ---------------------------------------------------------------------------------------------
# checking one input

@contextmanager
def deadline(seconds: float):
    """Interrupt the block with Hang after `seconds` (main thread on POSIX; else no guard)."""
    try:
        previous = signal.signal(signal.SIGALRM, _raise_hang)
    except (ValueError, AttributeError):
        yield
        return
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _raise_hang(signum, frame):
    raise Hang()


@dataclass
class Peak:
    bytes: int = 0


@contextmanager
def allocation_peak(enabled: bool = True):
    """Measure the most memory allocated at once inside the block (`peak.bytes`, by tracemalloc;
    numpy reports its buffers to it). Works when tracing is already on, and leaves it as found."""
    peak = Peak()
    if not enabled:
        yield peak
        return
    was_tracing = tracemalloc.is_tracing()
    if not was_tracing:
        tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    try:
        yield peak
    finally:
        peak.bytes = tracemalloc.get_traced_memory()[1] - base
        if not was_tracing:
            tracemalloc.stop()


def _max_rss() -> int:
    if resource is None:
        return 0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024    # KiB on Linux


def _short_traceback() -> str:
    return "".join(traceback.format_exc(limit=-6))


class _Checker:
    def __init__(self, spec, result: CampaignResult, *, save_dir, slow_seconds, hang_seconds,
                 memory_limit, memory_sample):
        self.spec, self.result = spec, result
        self.save_dir = Path(save_dir) if save_dir else None
        self.slow_seconds, self.hang_seconds = slow_seconds, hang_seconds
        self.memory_limit, self.memory_sample = memory_limit, max(1, memory_sample)
        self.text = spec.engine == "text"
        self.xml = spec.engine == "xml"
        self.scene = False            # also map each parsed document to the scene

    def check(self, data: bytes, label: str) -> None:
        r = self.result
        traced = r.inputs % self.memory_sample == 0
        r.inputs += 1
        rss = _max_rss()
        with allocation_peak(enabled=traced) as peak:
            start = time.perf_counter()
            try:
                with deadline(self.hang_seconds), warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    self._exercise(data, label)
                # A warning reaches the user as noise, and as an exception under -W error.
                for w in {(w.category.__name__, str(w.message), w.filename, w.lineno)
                          for w in caught}:
                    self.fail("warning", label, "{}: {} ({}:{})".format(*w), data)
            except Hang:
                self.fail("hang", label, f"interrupted after {self.hang_seconds} s", data)
            elapsed = time.perf_counter() - start
        if elapsed > r.slowest:
            r.slowest, r.slowest_input = elapsed, label
        if elapsed > self.slow_seconds:
            self.fail("slow", label, f"took {elapsed:.2f} s", data)
        if traced:
            r.traced_inputs += 1
            if peak.bytes > r.peak_traced:
                r.peak_traced, r.peak_traced_input = peak.bytes, label
            if peak.bytes > self.memory_limit:
                self.fail("memory", label, f"allocated {peak.bytes / MiB:.1f} MiB (tracemalloc peak)", data)
        # Cheap enough for every input, but it only sees new highs of the process.
        grown = _max_rss() - rss
        if grown > self.memory_limit:
            self.fail("memory", label, f"peak RSS grew by {grown / MiB:.1f} MiB", data)

    def _exercise(self, data: bytes, label: str) -> None:
        spec, r = self.spec, self.result
        parsed = None               # True, False, or None when parse failed in a foreign way
        fatal = "STRUCT_UNREADABLE"     # the code validate reports a refusal as (the error's)
        try:
            doc = spec.parse(data)
            parsed = True
        except ModelgramError as e:
            parsed = False
            fatal = getattr(e, "code", fatal)
            r.refused[type(e).__name__] += 1
            r.refused_at[e.path or "/"] += 1
            if e.offset is None and e.line is None:
                self.fail("unlocated-error", label, f"{type(e).__name__} without a location: {e}", data)
            elif self.text and (e.line is None or e.column is None):
                self.fail("unlocated-error", label, f"{type(e).__name__} without a line and "
                          f"column: {e}", data)
        except Exception:
            self.fail("foreign-exception", label, "spec.parse: " + _short_traceback(), data)
        if parsed and self.scene:
            try:
                spec.scene_module().to_scene(doc)
            except ModelgramError:
                pass
            except Exception:
                self.fail("scene-raised", label, "to_scene(spec.parse(data)): "
                          + _short_traceback(), data)
        if parsed:
            r.parsed += 1
            try:
                rebuilt = spec.build(doc)
            except Exception:
                self.fail("rebuild", label, "spec.build(spec.parse(data)): " + _short_traceback(), data)
            else:
                if rebuilt != data:
                    at = next((i for i, (a, b) in enumerate(zip(rebuilt, data)) if a != b),
                              min(len(rebuilt), len(data)))
                    self.fail("roundtrip", label, f"build(parse(data)) differs from data at byte {at} "
                              f"({len(rebuilt)} bytes built, {len(data)} read)", data)
        try:
            report = validate(data)
        except Exception:
            self.fail("validate-raised", label, "modelgram.validate: " + _short_traceback(), data)
            return
        for f in report.findings:
            r.findings[f.code] += f.count
        if parsed is not None and report.format == spec.id:
            unreadable = fatal in report.codes()
            if unreadable == parsed:
                self.fail("inconsistent", label,
                          f"parse {'succeeded' if parsed else 'failed'} but validate "
                          f"{'reports' if unreadable else 'does not report'} {fatal}", data)

    def fail(self, kind: str, label: str, detail: str, data: bytes) -> None:
        r = self.result
        r.failure_kinds[kind] += 1
        if len(r.failures) >= KEPT_FAILURE_INPUTS:
            return
        failure = Failure(kind, label, detail, data)
        if self.save_dir is not None:
            failure.saved = str(self._save(failure))
        r.failures.append(failure)

    def _save(self, failure: Failure) -> Path:
        self.save_dir.mkdir(parents=True, exist_ok=True)
        source = Path(self.result.source)
        digest = hashlib.sha1(failure.data).hexdigest()[:12]
        path = self.save_dir / f"{source.stem}-{failure.kind}-{digest}{source.suffix}"
        path.write_bytes(failure.data)
        path.with_name(path.name + ".txt").write_text(
            f"{failure.kind}: {failure.label}\nsource: {source}\n\n{failure.detail}\n")
        return path


# ---------------------------------------------------------------------------------------------

def run(source, mutations: int = 10000, truncations="all", seed: int = 0, *,
        format: str | None = None, save_dir=None, slow_seconds: float = 2.0,
        hang_seconds: float = 30.0, memory_limit: int = 64 * MiB,
        memory_sample: int = 100, progress: bool = False, scene: bool = False
        ) -> CampaignResult:
    """Check the source (bytes or a path), its prefixes (`truncations`: "all", or how many)
    and `mutations` random mutations of it. Inputs that fail are kept on the result and, with
    `save_dir`, written there. Every `memory_sample`-th input runs under tracemalloc.
    `progress`: a bar on stderr where it is a terminal (runtime/progress.py). `scene`: each
    parsed input is mapped to the scene too (a scene or modelgram's error). An XML format
    gets XML-aware mutations (mutate_xml) and truncations at tags."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        data, name = bytes(source), "<bytes>"
    else:
        data, name = Path(source).read_bytes(), str(source)
    spec = registry.get(format) if format else registry.detect(data[:64], name)
    result = CampaignResult(name, spec.id, len(data), seed)
    checker = _Checker(spec, result, save_dir=save_dir, slow_seconds=slow_seconds,
                       hang_seconds=hang_seconds, memory_limit=memory_limit,
                       memory_sample=memory_sample)
    checker.scene = scene and spec.scene is not None
    rng = random.Random(seed)
    started = time.perf_counter()
    with Progress(f"fuzz {Path(name).name}", enabled=progress) as bar:
        checker.check = _counted(checker.check, bar)
        checker.check(data, "the file itself")
        if checker.text or checker.xml:
            (_run_text if checker.text else _run_xml)(checker, spec, data, mutations,
                                                      truncations, rng, bar)
            result.seconds = time.perf_counter() - started
            return result
        fields = header_fields(spec, data)
        byteorder = _byteorder(spec.grammar)
        cuts = truncation_points(spec, data, truncations, rng)
        bar.total = 1 + len(cuts) + mutations
        for cut in cuts:
            checker.check(data[:cut], f"truncated to {cut} bytes")
        for i in range(mutations):
            mutated, how = mutate(rng, data, fields=fields, byteorder=byteorder)
            checker.check(mutated, f"mutation {i}: {how}")
    result.seconds = time.perf_counter() - started
    return result


def _counted(check, bar):
    def counted(data, how):
        check(data, how)
        bar.advance()
    return counted


def _run_text(checker: _Checker, spec, data: bytes, mutations: int, truncations,
              rng: random.Random, bar) -> None:
    """Text formats: prefixes at line ends and byte offsets, then token-level mutations. An
    empty (or token-less) source has nothing to mutate but what the raw edits add."""
    cuts = line_truncations(data, truncations, rng)
    bar.total = 1 + len(cuts) + mutations
    for cut in cuts:
        checker.check(data[:cut], f"truncated to {cut} bytes")
    encoding = spec.grammar.encoding
    text = data.decode(encoding, errors="replace")
    tokens = text_tokens(spec.grammar, text)
    if not tokens:
        mutations = 0               # nothing to delete, duplicate, corrupt or unquote
    for i in range(mutations):
        mutated, how = mutate_text(rng, text, tokens)
        checker.check(mutated.encode(encoding, errors="replace"), f"mutation {i}: {how}")


def _run_xml(checker: _Checker, spec, data: bytes, mutations: int, truncations,
             rng: random.Random, bar) -> None:
    """XML formats: prefixes at lines and tags, then XML-aware mutations; a third of them
    byte-level ones (flips, inserted runs), as the binary formats get."""
    cuts = xml_truncations(data, truncations, rng)
    bar.total = 1 + len(cuts) + mutations
    for cut in cuts:
        checker.check(data[:cut], f"truncated to {cut} bytes")
    elements = xml_elements(data)
    for i in range(mutations):
        if i % 3 == 2:
            mutated, how = mutate(rng, data)
        else:
            mutated, how = mutate_xml(rng, data, elements)
        checker.check(mutated, f"mutation {i}: {how}")


def _cap_address_space(extra: int) -> None:
    """Let the process map at most `extra` bytes more than it has now, so a runaway
    allocation becomes a MemoryError (a recorded failure) rather than the OOM killer."""
    if resource is None:
        return
    try:
        status = Path("/proc/self/status").read_text()
        size_kib = int(next(line.split()[1] for line in status.splitlines()
                            if line.startswith("VmSize:")))
        limit = size_kib * 1024 + extra
        resource.setrlimit(resource.RLIMIT_AS, (limit, resource.getrlimit(resource.RLIMIT_AS)[1]))
    except (OSError, ValueError, StopIteration):
        pass                                            # not Linux: no cap


def _truncations(text: str):
    if text == "all":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError("--truncations takes 'all' or a number") from None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m modelgram.fuzz.campaign",
                                 description="Truncate and mutate model files; report every "
                                             "input that modelgram does not handle in its own way.")
    ap.add_argument("files", nargs="+", metavar="FILE")
    ap.add_argument("--mutations", type=int, default=10000)
    ap.add_argument("--truncations", type=_truncations, default="all", metavar="all|N")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--format", help="format id (default: detect)")
    ap.add_argument("--save-failures", "--save", dest="save", default="fuzz-failures",
                    metavar="DIR", help="folder for failing inputs (default: %(default)s)")
    ap.add_argument("--memory-cap", type=int, default=4096, metavar="MiB",
                    help="address space the campaign may add (0: no cap; default %(default)s)")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    if args.memory_cap:
        _cap_address_space(args.memory_cap * MiB)
    results = [run(f, args.mutations, args.truncations, args.seed, format=args.format,
                   save_dir=args.save, progress=not args.quiet) for f in args.files]
    if args.json:
        print(json.dumps([r.to_json() for r in results], indent=2))
    else:
        print("\n".join(r.to_text() for r in results))
    return 0 if all(r.ok for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
