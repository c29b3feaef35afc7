"""The lines engine: grammars of one statement per line (Wavefront OBJ and MTL).

A line grammar lists its statements by keyword: `Numbers("v", arity=(3, 4, 6, 7))` for a
line of numbers, `References("f", streams=("v", "vt", "vn"))` for a line of corners (written
as the grammar's `CornerSyntax` says: OBJ's is in schemas/obj/forms.py), `Statement("usemtl",
NAME)` for anything else (its arguments' kind: one of this module's, or a reader the grammar
names, such as MTL's colours). The document is the file's statements
in order (`data["statements"]`); consecutive lines of one bulk statement with one shape become
a single item holding a numpy array, so a million `v` lines are one (n, 3) array.

Speed: bulk lines are never parsed one by one. The whole buffer is split into lines with
numpy, each line's keyword is classified from its first bytes, the lines of one keyword are
gathered into chunks, and `np.fromstring` converts a chunk's numbers in one C call (decimals
as integers with their points deleted, then one exact division: numpy's integer parsing is
the fast one and runs beside other threads); token counts, corner forms and separators are
counted with vectorised masks. From 4 MB a pool thread shares the work with this one. Only
lines of other statements (and bulk lines that hold something unexpected: a trailing comment,
a malformed number) take the per-line path.

Lossless: parse keeps the (normalised UTF-8) text, each item's span and a checksum of its
values. Writing emits the source span of every unchanged item, re-renders changed rows only
(when an item keeps its length), and renders new items canonically. A document built in Python
is written canonically: numbers as Python's shortest round-trip repr, one space between fields.
"""

from __future__ import annotations

import itertools
import os
import re
import threading
import zlib
from dataclasses import dataclass, field
from typing import Any, Callable, NamedTuple

import numpy as np

from modelgram.runtime.catalogue import code
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError
from modelgram.runtime.textual import (
    INTEGER, align, cut, decode, encode, fromstring, integer, lenient_float, number,
    read_decimals, spell, token_bounds,
)

# argument kinds of a Statement; a grammar may name its own: a callable
# (grammar, stmt, args, tokens) -> (value, problems), tokens as (text, column)
TEXT, NAME, NAMES, INT, FLOATS, FILES = "text", "name", "names", "int", "floats", "files"


class Problem(NamedTuple):
    """What is wrong with a statement's arguments, at a character of them."""

    column: int
    message: str
    unknown_option: bool = False     # an option the statement does not take


@dataclass(frozen=True)
class Numbers:
    """A line of numbers after the keyword (`v x y z [w]`); `arity` lists the counts allowed."""

    keyword: str
    arity: tuple[int, ...]
    doc: str = ""


@dataclass(frozen=True)
class References:
    """A line of corners, written as the grammar's `CornerSyntax` says: 1-based indices into
    the numbered `streams`, negative ones relative to the records defined so far."""

    keyword: str
    streams: tuple[str, ...]
    min_corners: int
    doc: str = ""


@dataclass(frozen=True)
class Statement:
    """Any other statement: its arguments are kept as the text after the keyword; `args`
    names their syntax, which validation checks (`arity` bounds FLOATS)."""

    keyword: str
    args: Any = TEXT               # a kind above, or a reader the grammar names
    arity: tuple[int, int] = (0, 0)
    section: bool = False          # starts a section the following statements belong to
    doc: str = ""


@dataclass(frozen=True)
class CornerSyntax:
    """How the corners of References statements are written: the indices of a corner's
    slots joined by `separator` (one byte), an absent slot left empty between two ("1//3"),
    the first slot always present. `forms` names each allowed set of present slots: an
    element item's "form". The vectorised reader tells forms apart by their count of
    separators and of empty slots, so no two forms may share both."""

    separator: str
    forms: dict                    # form name -> the slots present, ascending

    def __post_init__(self):
        slots = tuple(tuple(s) for s in self.forms.values())
        shapes = {(s[-1], s[-1] + 1 - len(s)): k for k, s in enumerate(slots)}
        if len(shapes) != len(slots) or len(self.separator.encode()) != 1 \
                or any(s[0] != 0 for s in slots) or (0,) not in slots:
            raise ValueError("corner forms need one-byte separators, a first slot always "
                             "present, a first-slot-only form, and separator counts and empty "
                             "slots that tell them apart")
        width = max(s[-1] for s in slots) + 1
        # rows: separators written, columns: empty slots among them; -1: no form
        by_shape = np.full((width, width), -1, np.int64)
        for (seps, empty), k in shapes.items():
            by_shape[seps, empty] = k
        set_ = object.__setattr__
        set_(self, "names", tuple(self.forms))
        set_(self, "spelled", " or ".join(filter(None, (", ".join(self.names[:-1]),
                                                           self.names[-1]))))
        set_(self, "slots", slots)
        set_(self, "width", width)
        set_(self, "by_slots", {s: k for k, s in enumerate(slots)})
        set_(self, "by_shape", by_shape)
        set_(self, "numbers", np.array([len(s) for s in slots]))
        # what precedes each slot's index when spelled: 1 a blank, 1 + n: n separators
        set_(self, "prefixes", tuple((1, *(1 + b - a for a, b in zip(s, s[1:]))) for s in slots))

    def present(self, item: dict) -> np.ndarray:
        """(corners, width) bool: which slots each corner of an element item writes."""
        present = np.zeros((len(np.asarray(item["index"]).reshape(-1, self.width)), self.width),
                           bool)
        if item.get("form") == "mixed":
            for c, f in enumerate(item["forms"]):
                present[c, list(self.forms[f])] = True
        else:
            present[:, list(self.forms.get(item.get("form"), (0,)))] = True
        return present


@dataclass(frozen=True)
class LineGrammar:
    name: str
    statements: tuple
    comment: str = "#"
    continuation: str = "\\"          # a line ending in it continues on the next line
    corners: CornerSyntax | None = None       # how References statements write their corners
    options: dict = field(default_factory=dict)   # option -> (min, max) values, for readers of options

    def __post_init__(self):
        object.__setattr__(self, "by_keyword", {s.keyword: s for s in self.statements})
        if self.corners is None and any(isinstance(s, References) for s in self.statements):
            raise ValueError(f"{self.name}: References statements need the grammar's corners")

    @property
    def bulk(self) -> tuple:
        return tuple(s for s in self.statements if isinstance(s, (Numbers, References)))


# ---------------------------------------------------------------------------------------------
# bytes and lines

def _lut(chars: bytes) -> np.ndarray:
    table = np.zeros(256, bool)
    table[list(chars)] = True
    return table


_BLANK = _lut(b" \t")
_SPACE = _lut(b" \t\r\n\v\f")
# bytes a bulk line may hold and still go through the vectorised path
_NUMERIC = _lut(b"0123456789+-.eE \t\r\n/" + b"naifty" + b"NAIFTY")


def _shared(pool, fn: Callable, items: list):
    """fn(item) for every item, yielded in order: with a pool, its threads and this one take
    the next item not yet taken, this one whenever the result it is to yield is not ready, so
    that no thread waits while there is work; each result is let go once yielded."""
    if pool is None:
        yield from map(fn, items)
        return
    n = len(items)
    results: list = [None] * n
    ready = [threading.Event() for _ in range(n)]
    taken = itertools.count()            # next() on it is atomic: each item is taken once

    def take() -> bool:
        i = next(taken)
        if i >= n:
            return False
        try:
            results[i] = (True, fn(items[i]))
        except BaseException as e:        # raised where the result is yielded
            results[i] = (False, e)
        ready[i].set()
        return True

    def work():
        while take():
            pass
    helpers = [pool.submit(work) for _ in range(_WORKERS - 1)]
    for i in range(n):
        while not ready[i].is_set() and take():
            pass
        ready[i].wait()
        ok, value = results[i]
        results[i] = None
        if not ok:
            raise value
        yield value
    for h in helpers:
        h.result()


def _pieces(pool, fn: Callable, n: int, piece: int, dtype) -> np.ndarray:
    """fn(a, b) over [0, n) in pieces (shared with the pool's threads); concatenated."""
    bounds = [(a, min(a + piece, n)) for a in range(0, n, piece)]
    parts = list(_shared(pool, lambda ab: fn(*ab), bounds))
    return np.concatenate(parts) if parts else np.zeros(0, dtype)


class Lines:
    """Logical lines of a text (a `\\` continuation joins physical lines) with line:column."""

    def __init__(self, text: bytes, continuation: str = "\\", pool=None):
        self.text = text
        buf = np.frombuffer(text, np.uint8)
        self.buf = buf
        offset = np.int32 if len(buf) < 2**31 - 1 else np.int64     # halves the line tables

        def newlines(a, b):
            return (np.flatnonzero(buf[a:b] == 10) + a).astype(offset)
        # in slices: a 100 MB mask would cost more than the search
        self.newlines = _pieces(pool, newlines, len(buf), 1 << 20, offset)
        breaks = self.newlines
        c = continuation.encode()
        self.continued = False
        if c and text.find(c) >= 0:
            before = buf[np.maximum(breaks - 1, 0)]
            before2 = buf[np.maximum(breaks - 2, 0)]
            joined = (breaks >= 1) & ((before == c[0]) | ((before == 13) & (breaks >= 2)
                                                          & (before2 == c[0])))
            if joined.any():
                breaks = breaks[~joined]
                self.continued = True
        # line i spans starts[i] .. next[i] (after its newline): one table, two views
        edges = np.concatenate((np.zeros(1, offset), (breaks + 1).astype(offset)))
        final_newline = len(buf) > 0 and edges[-1] == len(buf)
        if not final_newline:
            edges = np.append(edges, offset(len(buf)))
        if len(buf) == 0:
            edges = np.zeros(1, offset)
        self.starts, self.next = edges[:-1], edges[1:]
        ends = self.next - 1
        if len(ends) and not final_newline:
            ends[-1] += 1
        if len(buf):
            def cr(a, b):
                return (ends[a:b] > self.starts[a:b]) & (buf[np.maximum(ends[a:b] - 1, 0)] == 13)
            has_cr = _pieces(pool, cr, len(ends), 1 << 20, bool)
        else:
            has_cr = ends > 0
        ends -= has_cr
        self.ends = ends                                  # content end, before CR LF
        self.crlf = bool(len(breaks)) and bool(has_cr[:len(breaks)].mean() > 0.5)

    def __len__(self):
        return len(self.starts)

    def line_col(self, offset: int) -> tuple[int, int]:
        line = int(np.searchsorted(self.newlines, offset, side="left"))
        start = int(self.newlines[line - 1]) + 1 if line else 0
        column = len(self.text[start:offset].decode("utf-8", "replace")) + 1
        return line + 1, column

    def content(self, i: int) -> bytes:
        return self.text[self.starts[i]:self.ends[i]]


def _line_text(raw: bytes, continuation: str) -> str:
    text = raw.decode("utf-8", "surrogateescape")
    if continuation and continuation in text:
        text = re.sub(re.escape(continuation) + r"\r?\n", " ", text)
    return text


# ---------------------------------------------------------------------------------------------
# numbers, one line at a time (the path for the few lines the vectorised one leaves)

_WS = " \t\r\n\v\f"            # ASCII blanks only: a name may hold a non-breaking space
_TOKEN = re.compile(r"[^ \t\r\n\v\f]+")
_SPLIT = re.compile(r"[ \t\r\n\v\f]+")


def _corner(token: str, syntax: CornerSyntax) -> tuple[int, tuple[int, ...]] | None:
    """A corner token's form (its index in syntax.forms) and indices; None if malformed."""
    parts = token.split(syntax.separator)
    if len(parts) > syntax.width or not parts[0] or not parts[-1]:
        return None
    values = [integer(p) for p in parts if p]
    if not all(v is not None and -2**31 <= v < 2**31 for v in values):
        return None
    form = syntax.by_slots.get(tuple(i for i, p in enumerate(parts) if p))
    return None if form is None else (form, tuple(values))


# ---------------------------------------------------------------------------------------------
# parse

class _Bulk:
    """What the lines of one bulk statement hold, in line order."""

    def __init__(self, stmt, lines: np.ndarray, corners: CornerSyntax | None):
        self.stmt, self.lines, self.corners = stmt, lines, corners
        self.counts = np.zeros(len(lines), np.int32)   # numbers, or corners, per line
        self.sub = np.zeros(len(lines), np.int32)      # arity, or form index (-1 mixed)
        self.values = None                             # numbers, or (corners, width) indices
        self.forms: dict[int, tuple[str, ...]] = {}    # mixed-form lines: per-corner forms
        self.bad: dict[int, list] = {}                 # line rank -> malformed token spans


INDEX = np.int32                # element corners: indices far below 2**31
_INT32 = np.iinfo(np.int32)
_WORKERS = min(2, os.cpu_count() or 1)      # threads converting bulk chunks, this one too
_THREADED_BYTES = 4 << 20                    # ... from 4 MB of text (below, threads cost
#                                              more memory than they save time)
# bulk lines are converted in chunks, temporaries stay small: 1 MB, or a 16th of a smaller
# file (a thread's malloc arena keeps a chunk's temporaries: they stay small beside the file)
_CHUNK_BYTES = 1 << 20


def _gather(lines: Lines, idx: np.ndarray) -> tuple[bytes, np.ndarray]:
    """The lines `idx` (each to its newline) in one buffer, each line after a newline; and
    where each line starts in it."""
    text, starts, nexts = lines.text, lines.starts, lines.next
    run_breaks = np.flatnonzero(np.diff(idx) != 1) + 1
    run_first = np.concatenate(([0], run_breaks))
    run_last = np.concatenate((run_breaks, [len(idx)])) - 1
    view = memoryview(text)
    a, z = starts[idx[run_first]], nexts[idx[run_last]]
    pieces = [view[s:e] for s, e in zip(a.tolist(), z.tolist())]
    region = b"\n".join([b"", *pieces])
    run_len = z - a + 1
    run_base = np.concatenate(([1], 1 + np.cumsum(run_len)[:-1]))
    run_of = np.repeat(np.arange(len(run_first)), run_last - run_first + 1)
    at = starts[idx] - a[run_of] + run_base[run_of]
    if lines.continued:             # a backslash joins lines only before the newline
        region = region.replace(b"\\\n", b" \n").replace(b"\\\r\n", b" \r\n")
    return region, at


def _tokens(arr: np.ndarray, skip: np.ndarray | None = None) -> np.ndarray:
    """Where tokens start (a byte above space after one at or below it); not at `skip`."""
    word = arr > 32
    first = word[1:] & ~word[:-1]          # arr[0] is the leading newline
    if skip is not None and len(skip):
        first[skip - 1] = False
    return np.flatnonzero(first) + 1


def _without_keywords(region: bytes, at: np.ndarray, length: int) -> np.ndarray:
    """The region with each line's keyword blanked (only there: a continued line may hold the
    keyword's letters again, which are then no number), read-only for np.fromstring."""
    arr = np.frombuffer(region, np.uint8).copy()
    for j in range(length):
        arr[at + j] = 32
    arr.flags.writeable = False
    return arr


def _odd_lines(arr: np.ndarray, at: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    odd = np.flatnonzero(~allowed[arr])
    return np.unique(np.searchsorted(at, odd, side="right") - 1) if len(odd) else odd


def _blank_lines(region: bytes, at: np.ndarray, ranks) -> bytes:
    """The lines `ranks` blanked up to their newline (the file's last line may have none)."""
    out = bytearray(region)
    ends = np.append(at[1:] - 1, len(region) - region.endswith(b"\n"))
    for r in ranks:
        out[at[r]:ends[r]] = b" " * int(ends[r] - at[r])
    return bytes(out)


_DIGIT = _lut(b"0123456789")


def _fixed_point(region: bytes, arr: np.ndarray, at: np.ndarray, keyword: bytes):
    """The lines' numbers by `read_decimals`: (numbers per line, values), or None where one
    is of another form. The keywords are still in place."""
    if not len(at):
        return None
    starts, ends = token_bounds(arr)                       # arr[0] is the leading newline
    # tokens: each line's keyword, then its numbers; most files give every line as many
    per = len(starts) // len(at)
    if per > 1 and len(starts) == per * len(at) and np.array_equal(starts[::per], at):
        keywords = len(at)
        counts = np.full(len(at), per - 1, np.int64)
        starts, ends = (a.reshape(-1, per)[:, 1:].ravel() for a in (starts, ends))
    else:                         # (a line set aside as odd is blank: no keyword, no numbers)
        line_first = np.minimum(np.searchsorted(starts, at), max(len(starts) - 1, 0))
        has = (starts[line_first] == at) if len(starts) else np.zeros(len(at), bool)
        keyword_tokens = line_first[has]
        keywords = len(keyword_tokens)
        counts = np.zeros(len(at), np.int64)
        counts[has] = np.diff(np.append(keyword_tokens, len(starts))) - 1
        number = np.ones(len(starts), bool)
        number[keyword_tokens] = False
        starts, ends = starts[number], ends[number]
    # the keyword's letters turn into blanks below: none may stand anywhere else
    if any(region.count(c) != keywords for c in set(keyword)):
        return None
    table = _KEYWORD_BLANKS.get(keyword) or _KEYWORD_BLANKS.setdefault(
        keyword, bytes.maketrans(keyword, b" " * len(keyword)))
    values = read_decimals(region, arr, starts, ends, table)
    return None if values is None else (counts, values)


_KEYWORD_BLANKS: dict[bytes, bytes] = {}


def _numbers_chunk(region: bytes, at: np.ndarray, keyword: bytes, fixed: bool = False):
    """`fixed`: try the integer reading first (it fails fast where it does not apply)."""
    arr = np.frombuffer(region, np.uint8)
    got = _fixed_point(region, arr, at, keyword) if fixed else None
    if got is not None:
        counts, values = got
        return counts, counts, values, {}, True
    arr = _without_keywords(region, at, len(keyword))
    tok = _tokens(arr)
    counts = np.diff(np.append(np.searchsorted(tok, at), len(tok)))
    with _FLOAT_PARSING:
        values = fromstring(arr, np.float64) if len(tok) else np.zeros(0)
    if values is None or len(values) != len(tok):
        return None
    return counts, counts, values, {}, False


# numpy's float parsing takes the GIL per number: two threads at it at once take longer than
# one doing both in turn, so one at a time (the other thread meanwhile does integer work)
_FLOAT_PARSING = threading.Lock()


def _references_chunk(region: bytes, at: np.ndarray, translation: bytes, keyword: bytes,
                      syntax: CornerSyntax):
    """`translation` turns separators and the `keyword`'s letters (left in place) into spaces."""
    arr = np.frombuffer(region, np.uint8)
    tok = _tokens(arr, at if keyword else None)     # keywords, still in place, are no corners
    ntok = len(tok)
    first = np.searchsorted(tok, at)
    corners = np.diff(np.append(first, ntok))
    separator = ord(syntax.separator)
    sp = np.flatnonzero(arr == separator)
    uniform = None
    # every corner with as many separators (up to two), inside it: one form, or two told
    # apart by whether the separators are adjacent
    if ntok and len(sp) % ntok == 0 and len(sp) // ntok <= min(2, syntax.width - 1):
        k = len(sp) // ntok
        if k == 0:
            uniform = syntax.by_shape[0, 0]
        else:
            after = np.append(tok[1:], len(arr))
            within = sp.reshape(ntok, k)
            if ((within[:, 0] > tok) & (within[:, -1] < after)).all():
                adjacent = within[:, 1] - within[:, 0] == 1 if k == 2 else None
                if k == 1:
                    uniform = syntax.by_shape[1, 0]
                elif not adjacent.any():
                    uniform = syntax.by_shape[2, 0]
                elif adjacent.all():
                    uniform = syntax.by_shape[2, 1]
    if uniform is not None and uniform >= 0:
        uniform = int(uniform)
        form = None
    else:
        uniform = None
        owner = np.searchsorted(tok, sp, side="right") - 1
        n_slash = np.bincount(owner, minlength=ntok)
        adjacent = np.flatnonzero(np.diff(sp) == 1)
        n_pair = np.bincount(owner[adjacent], minlength=ntok)
        fits = n_slash < syntax.width
        form = np.full(ntok, -1, np.int64)
        form[fits] = syntax.by_shape[n_slash[fits], np.minimum(n_pair[fits], syntax.width - 1)]
        # an empty slot ("1/", "/2", "1///2") is no form either
        empty = (arr[np.minimum(sp + 1, len(arr) - 1)] <= 32) | (sp + 1 >= len(arr))
        form[owner[empty]] = -1
        form[arr[tok] == separator] = -1
        if (form < 0).any():        # "1/" or "1/2/3/4": those lines go one by one
            return np.unique(np.searchsorted(at, tok[form < 0], side="right") - 1)
    if b"-" in region or b"+" in region:    # numpy reads a lone sign as 0: those lines go one by one
        signs = np.flatnonzero((arr == 45) | (arr == 43))
        lone = signs[~_DIGIT[arr[np.minimum(signs + 1, len(arr) - 1)]]]
        if len(lone):
            return np.unique(np.searchsorted(at, lone, side="right") - 1)
    values = fromstring(region.translate(translation), np.int64) if ntok else np.zeros(0, np.int64)
    if values is None or (len(values) and (values.min() < _INT32.min or values.max() > _INT32.max)):
        return None
    index = np.zeros((ntok, syntax.width), INDEX)
    if uniform is not None:
        slots = list(syntax.slots[uniform])
        if len(values) != ntok * len(slots):
            return None
        index[:, slots] = values.reshape(ntok, len(slots))
        return corners, np.full(len(at), uniform, np.int64), index, {}, True
    numbers = syntax.numbers[form]
    if len(values) != int(numbers.sum()):
        return None
    ends = np.cumsum(numbers)
    for f, slots in enumerate(syntax.slots):
        sel = np.flatnonzero(form == f)
        for j, slot in enumerate(slots):
            index[sel, slot] = values[ends[sel] - len(slots) + j]
    has = corners > 0
    lo = np.zeros(len(at), np.int64)
    hi = np.zeros(len(at), np.int64)
    if has.any():
        lo[has] = np.minimum.reduceat(form, first[has])
        hi[has] = np.maximum.reduceat(form, first[has])
    line_form = np.where(lo != hi, -1, lo)
    forms = {int(r): tuple(syntax.names[f] for f in form[first[r]:first[r] + corners[r]].tolist())
             for r in np.flatnonzero(lo != hi).tolist()}
    return corners, line_form, index, forms, True


class _Conversion:
    """The vectorised conversion of one bulk statement's lines (ranks `idx` into bulk.lines),
    chunk by chunk: `chunk` converts one (in any thread), `collect` puts them in line order."""

    def __init__(self, bulk: _Bulk, lines: Lines, idx: np.ndarray, chunk: int):
        self.bulk, self.lines = bulk, lines
        self.numbers = isinstance(bulk.stmt, Numbers)
        self.keyword = bulk.stmt.keyword.encode()
        self.syntax = bulk.corners
        if self.numbers:
            self.allowed = _NUMERIC
        else:
            separator = self.syntax.separator.encode()
            self.allowed = _lut(b"0123456789+- \t\r\n" + separator)
            # an element's keyword letters never occur in its indices: one translate blanks them
            self.translation = bytes.maketrans(separator + self.keyword,
                                               b" " * (1 + len(self.keyword)))
        self.fixed = self.numbers          # integer reading first, until a chunk is not that form
        self.size, self.parts = 0, []
        if len(idx):
            # chunks cut by where the lines start (other lines between them make one smaller);
            # size: from the first line to the end of the last, at least their bytes
            at = lines.starts[bulk.lines[idx]]
            self.size = int(lines.next[bulk.lines[idx[-1]]] - at[0])
            cuts = np.searchsorted(at, at[0] + np.arange(chunk, self.size, chunk))
            self.parts = [p for p in np.split(idx, cuts) if len(p)]

    def _convert(self, region: bytes, at: np.ndarray):
        if self.numbers:
            return _numbers_chunk(region, at, self.keyword, self.fixed)
        return _references_chunk(region, at, self.translation, self.keyword, self.syntax)

    def chunk(self, part: np.ndarray):
        region, at = _gather(self.lines, self.bulk.lines[part])
        got = self._convert(region, at)
        skipped = np.zeros(0, np.int64)
        for attempt in range(3):          # set the odd lines aside, retry
            if got is not None and not isinstance(got, np.ndarray):
                break
            odd = got if isinstance(got, np.ndarray) else np.zeros(0, np.int64)
            if attempt == 0:
                odd = np.union1d(odd, _odd_lines(_without_keywords(region, at, len(self.keyword)),
                                                 at, self.allowed))
            fresh = np.setdiff1d(odd, skipped)
            skipped = np.union1d(skipped, odd)
            got = None
            if not len(fresh) or len(skipped) >= len(part):
                break
            region = _blank_lines(region, at, fresh.tolist())
            got = self._convert(region, at)
        if got is not None and not isinstance(got, np.ndarray) and not got[4]:
            self.fixed = False             # (a flag other threads may read late: harmless)
        return part, skipped, got

    def collect(self, results) -> np.ndarray:
        """Take the chunks' results in order; returns the ranks left for the per-line path."""
        bulk, numbers = self.bulk, self.numbers
        # every number (corner) takes a byte and a blank at least: the output's size at most;
        # np.empty touches no page, so only what is filled becomes memory, then it is cut
        bound = self.size // 2 + 1
        shape = bound if numbers else (bound, self.syntax.width)
        out = np.empty(shape, np.float64 if numbers else INDEX)
        filled, slow = 0, []
        for part, skipped, got in results:
            if got is None or isinstance(got, np.ndarray):
                slow.append(part)
                continue
            counts, sub, vals, forms = got[:4]
            counts[skipped] = 0
            bulk.counts[part] = counts
            bulk.sub[part] = sub
            for r, f in forms.items():
                bulk.forms[int(part[r])] = f
            out[filled:filled + len(vals)] = vals
            filled += len(vals)
            slow.append(part[skipped])
        out.resize((filled,) if numbers else (filled, self.syntax.width), refcheck=False)
        bulk.values = out
        return np.concatenate(slow) if slow else np.zeros(0, np.int64)


def _convert_all(conversions: list[_Conversion], pool) -> list[np.ndarray]:
    """Every bulk statement's chunks, shared with the pool's threads if there is one (numpy's
    integer parsing and masks release the GIL). Returns each one's per-line ranks."""
    return [c.collect(_shared(pool, c.chunk, c.parts)) for c in conversions]


def _slow_line(bulk: _Bulk, rank: int, text: str, base: int, col0: int):
    """One bulk line by regex (`text`: after the keyword, `base`: its offset in the line)."""
    tokens = [(m.group(), m.start() + base) for m in _TOKEN.finditer(text)]
    comment = next((k for k, (t, _) in enumerate(tokens) if t.startswith("#")), len(tokens))
    tokens = tokens[:comment]
    if isinstance(bulk.stmt, Numbers):
        out = []
        for t, at in tokens:
            value, ok = lenient_float(t)
            out.append(value)
            if not ok:
                bulk.bad.setdefault(rank, []).append((at + col0, t))
        bulk.counts[rank] = len(out)
        bulk.sub[rank] = len(out)
        return np.array(out, np.float64)
    syntax = bulk.corners
    parsed = []
    for t, at in tokens:
        c = _corner(t, syntax)
        if c is None:
            bulk.bad.setdefault(rank, []).append((at + col0, t))
            c = (syntax.by_slots[(0,)], (0,))
        parsed.append(c)
    forms = [c[0] for c in parsed]
    index = np.zeros((len(parsed), syntax.width), INDEX)
    for k, (f, vals) in enumerate(parsed):
        index[k, list(syntax.slots[f])] = vals
    bulk.counts[rank] = len(parsed)
    if len(set(forms)) > 1:
        bulk.sub[rank] = -1
        bulk.forms[rank] = tuple(syntax.names[f] for f in forms)
    else:
        bulk.sub[rank] = forms[0] if forms else 0
    return index


def _merge_slow(bulk: _Bulk, slow: np.ndarray, pieces: dict[int, np.ndarray]) -> None:
    """Put the slow lines' values among the vectorised ones, in line order."""
    if not len(slow):
        return
    numbers = isinstance(bulk.stmt, Numbers)
    fast_values = bulk.values                   # what was vectorised, in line order
    counts = bulk.counts
    offsets = np.concatenate(([0], np.cumsum(counts)))
    shape = (int(offsets[-1]),) if numbers else (int(offsets[-1]), bulk.corners.width)
    out = np.zeros(shape, np.float64 if numbers else INDEX)
    is_slow = np.zeros(len(counts), bool)
    is_slow[slow] = True
    fast_pos = np.repeat(~is_slow, counts)
    out[fast_pos] = fast_values.reshape((-1,) if numbers else (-1, bulk.corners.width))[
        :int(fast_pos.sum())]
    for r, v in pieces.items():
        out[offsets[r]:offsets[r + 1]] = v
    bulk.values = out


def _classify(buf, starts, length, bulk_stmts, slow: int, pool=None) -> np.ndarray:
    """Each line's bulk statement (its index in bulk_stmts), or `slow`: the first two bytes
    looked up in a 64k table, a two-letter keyword's third byte checked to be a blank."""
    n = len(starts)
    if not len(buf):
        return np.full(n, slow, np.int8)
    last = len(buf) - 1
    table = np.full(1 << 16, slow, np.int8)
    two = np.zeros(1 << 16, bool)
    for k, stmt in enumerate(bulk_stmts):
        kw = stmt.keyword.encode()
        if len(kw) == 1:
            table[[kw[0] << 8 | 32, kw[0] << 8 | 9]] = k
        elif len(kw) == 2:
            table[kw[0] << 8 | kw[1]] = k
            two[kw[0] << 8 | kw[1]] = True
        else:
            raise ValueError(f"bulk keywords have one or two letters, not {stmt.keyword!r}")

    def classify(a, b):
        at, size = starts[a:b], length[a:b]
        # a short line's next bytes are its line end (a newline or CR), which no keyword has
        c0 = buf[at].astype(np.uint16)
        c1 = buf[np.minimum(at + 1, last)].astype(np.uint16)
        c1[size < 1] = 0
        key = c0 << 8 | c1
        kind = table[key]
        sel = np.flatnonzero(two[key])
        if len(sel):
            third = np.where(size[sel] > 2, buf[np.minimum(at[sel] + 2, last)], 0)
            kind[sel[~_BLANK[third]]] = slow
        return kind
    return _pieces(pool, classify, n, 1 << 20, np.int8)


def parse(grammar: LineGrammar, data: bytes, fmt_id: str) -> Document:
    text, encoding = decode(bytes(data))
    if len(text) < _THREADED_BYTES or _WORKERS < 2:
        return _parse(grammar, text, encoding, fmt_id, len(data), None)
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(_WORKERS - 1) as pool:      # and this thread
        return _parse(grammar, text, encoding, fmt_id, len(data), pool)


def _parse(grammar: LineGrammar, text: bytes, encoding: str, fmt_id: str, size: int,
           pool) -> Document:
    lines = Lines(text, grammar.continuation, pool)
    buf, starts, length = lines.buf, lines.starts, lines.ends - lines.starts
    bulk_stmts = grammar.bulk
    SLOW, BLANK = -1, -2
    kind = _classify(buf, starts, length, bulk_stmts, SLOW, pool)
    kind[length == 0] = BLANK
    findings: list = []
    located: list = []           # (code, fields, offset) resolved to line:column at the end
    # per-line path: other statements, comments, indented or odd lines
    other: dict[int, dict] = {}
    slow_bulk: dict[int, list[int]] = {}
    comment = grammar.comment
    for i in np.flatnonzero(kind == SLOW).tolist():
        raw = lines.content(i)
        s = _line_text(raw, grammar.continuation)
        stripped = s.strip(_WS)
        if not stripped:
            kind[i] = BLANK
            continue
        lead = len(s) - len(s.lstrip(_WS))
        if stripped.startswith(comment):
            other[i] = {"keyword": comment, "args": stripped[len(comment):].rstrip(_WS)}
            continue
        parts = _SPLIT.split(stripped, 1)
        keyword = parts[0]
        stmt = grammar.by_keyword.get(keyword)
        if isinstance(stmt, (Numbers, References)):
            k = bulk_stmts.index(stmt)
            kind[i] = k
            slow_bulk.setdefault(k, []).append(i)
            continue
        other[i] = {"keyword": keyword, "args": parts[1].rstrip(_WS) if len(parts) > 1 else ""}
        if stmt is None:
            located.append(("TEXT_UNKNOWN_STATEMENT", {"keyword": keyword},
                            int(starts[i]) + lead))
    bulks = [_Bulk(stmt, np.flatnonzero(kind == k).astype(lines.starts.dtype), grammar.corners)
             for k, stmt in enumerate(bulk_stmts)]
    forced = [np.searchsorted(b.lines, np.array(slow_bulk.get(k, []), np.int64))
              for k, b in enumerate(bulks)]
    candidates = []
    for b, f in zip(bulks, forced):
        mask = np.ones(len(b.lines), bool)
        mask[f] = False
        candidates.append(np.flatnonzero(mask))
    chunk = min(_CHUNK_BYTES, max(_CHUNK_BYTES // 4, len(text) // 16))
    lefts = _convert_all([_Conversion(b, lines, c, chunk) for b, c in zip(bulks, candidates)], pool)
    per_line = 0                 # bulk lines the vectorised path left to the per-line one
    for bulk, left, f in zip(bulks, lefts, forced):
        stmt, idx = bulk.stmt, bulk.lines
        slow_ranks = np.union1d(left, f) if len(f) else left
        pieces = {}
        for r in slow_ranks.tolist():
            i = int(idx[r])
            s = _line_text(lines.content(i), grammar.continuation)
            lead = len(s) - len(s.lstrip(_WS))
            body = s[lead + len(stmt.keyword):]
            pieces[r] = _slow_line(bulk, r, body, lead + len(stmt.keyword), 0)
        _merge_slow(bulk, slow_ranks, pieces)
        per_line += len(slow_ranks)
        for r, spans in bulk.bad.items():
            i = int(idx[r])
            for col, token in spans:
                if isinstance(stmt, Numbers):
                    name, fields = "TEXT_NUMBER", {}
                else:
                    name, fields = "TEXT_CORNER", {"forms": grammar.corners.spelled}
                located.append((name, {"keyword": stmt.keyword, "token": cut(token), **fields},
                                int(starts[i]) + _byte_len(lines, i, col)))
    statements, spans, rows = _items(grammar, lines, kind, bulks, other)
    doc = Document(fmt_id, {"statements": statements})
    for name, fields, offset in located:
        line, col = lines.line_col(offset)
        findings.append(code(name)(**fields, line=line, column=col, offset=offset,
                                     path=_path_of(spans, offset)))
    doc.meta.update(source=None, lines=lines, text=text, encoding=encoding, spans=spans,
                    rows=rows, fingerprints=list(_shared(pool, fingerprint, statements)),
                    findings=findings, size=size, newline="\r\n" if lines.crlf else "\n",
                    per_line=per_line)
    return doc


def _byte_len(lines: Lines, i: int, col: int) -> int:
    """Bytes of the first `col` characters of line i (columns count characters)."""
    raw = lines.content(i)
    return len(_line_text(raw, "")[:col].encode("utf-8", "surrogateescape"))


def _path_of(spans: np.ndarray, offset: int) -> str:
    item = int(np.searchsorted(spans[:, 0], offset, side="right")) - 1
    return f"/statements/{max(item, 0)}"


def _items(grammar, lines: Lines, kind: np.ndarray, bulks: list[_Bulk], other: dict):
    """Group lines into statements: a run of bulk lines of one keyword and shape is one item."""
    blank = kind == -2
    if blank.any():
        nonblank = np.flatnonzero(~blank).astype(lines.starts.dtype)
        k = kind[nonblank]
    else:                                  # the common case: no blank line to step over
        nonblank, k = np.arange(len(kind), dtype=lines.starts.dtype), kind
    sub = np.zeros(len(nonblank), np.int32)
    for bulk in bulks:                     # each bulk's lines, placed among the others
        if len(bulk.lines):
            at = bulk.lines if len(nonblank) == len(kind) else np.searchsorted(nonblank, bulk.lines)
            sub[at] = bulk.sub
    single = (k < 0) | (sub < 0)
    new = np.ones(len(nonblank), bool)
    new[1:] = (k[1:] != k[:-1]) | (sub[1:] != sub[:-1]) | single[1:] | single[:-1]
    first = np.flatnonzero(new)
    last = np.append(first[1:], len(nonblank)) - 1
    # where each item's first line stands among its bulk's lines, and its first value: the
    # items of a bulk come in line order, so a running count of their values gives it
    item_kind = k[first]
    rank = np.zeros(len(first), np.int64)
    for b, bulk in enumerate(bulks):
        sel = np.flatnonzero(item_kind == b)
        if len(sel):
            rank[sel] = np.searchsorted(bulk.lines, nonblank[first[sel]])
    value_at = [0] * len(bulks)
    statements = []
    row_lines = []
    for a, z, kk, r0 in zip(first.tolist(), last.tolist(), item_kind.tolist(), rank.tolist()):
        if kk < 0:
            statements.append(other[int(nonblank[a])])
            row_lines.append(None)
            continue
        bulk = bulks[kk]
        r1 = r0 + z - a + 1
        if isinstance(bulk.stmt, Numbers):
            arity = int(bulk.sub[r0])
            v0 = value_at[kk]
            value_at[kk] = v1 = v0 + (r1 - r0) * arity
            statements.append({"keyword": bulk.stmt.keyword,
                               "values": bulk.values[v0:v1].reshape(r1 - r0, arity)})
        else:
            sub0 = int(bulk.sub[r0])
            sizes = bulk.counts[r0:r1].copy()
            v0 = value_at[kk]
            value_at[kk] = v1 = v0 + int(sizes.sum())
            item = {"keyword": bulk.stmt.keyword,
                    "form": grammar.corners.names[sub0] if sub0 >= 0 else "mixed",
                    "sizes": sizes, "index": bulk.values[v0:v1]}
            if sub0 < 0:
                item["forms"] = bulk.forms[r0]
            statements.append(item)
        row_lines.append(nonblank[a:z + 1] if z > a else None)
    first_line = nonblank[first]
    spans = np.zeros((len(statements), 2), np.int64)
    if len(statements):
        spans[:, 0] = lines.starts[first_line]
        spans[:, 1] = lines.next[nonblank[last]]       # end of the item's last line
    return statements, spans, row_lines


def fingerprint(item: dict) -> int:
    crc = zlib.crc32(repr(sorted((k, v) for k, v in item.items()
                                 if not isinstance(v, np.ndarray))).encode())
    for key, dtype in (("values", np.float64), ("sizes", np.int32), ("index", INDEX)):
        if key in item:
            a = np.ascontiguousarray(item[key], dtype)
            crc = zlib.crc32(repr((key, a.shape, a.dtype.str)).encode(), crc)
            crc = zlib.crc32(a.view(np.uint8).reshape(-1), crc) if a.size else crc
    return crc


# ---------------------------------------------------------------------------------------------
# write


def _render_numbers(keyword: str, values: np.ndarray, newline: str) -> bytes:
    values = np.asarray(values, np.float64)
    if values.ndim == 1:
        values = values.reshape(-1, 1)
    n, k = values.shape
    prefix = np.ones((n, k), np.int8)
    prefix[:, 0] = 0
    last = np.zeros((n, k), bool)
    last[:, -1] = True
    return spell(values.reshape(-1), [f"{keyword} ".encode(), b" "], prefix.reshape(-1),
                 newline.encode(), last.reshape(-1))


def _render_references(syntax: CornerSyntax, item: dict, newline: str) -> bytes:
    keyword, form = item["keyword"], item.get("form", syntax.names[syntax.by_slots[(0,)]])
    sizes = np.asarray(item["sizes"], np.int64).reshape(-1)
    index = np.asarray(item["index"], np.int64).reshape(-1, syntax.width)
    prefixes = [f"{keyword} ".encode(), b" ",
                *(syntax.separator.encode() * n for n in range(1, syntax.width))]
    if form == "mixed":
        forms = tuple(item["forms"])
        if len(forms) != len(index):
            raise BuildError(f"{keyword}: {len(forms)} forms for {len(index)} corners")
        unknown = set(forms) - set(syntax.forms)
        if unknown:
            raise BuildError(f"{keyword}: unknown index form {sorted(unknown)[0]!r} "
                             f"(one of {', '.join(syntax.names)})")
        numbers = [int(index[c, s]) for c, f in enumerate(forms) for s in syntax.forms[f]]
        prefix = [p for f in forms for p in syntax.prefixes[syntax.names.index(f)]]
        if prefix:
            prefix[0] = 0
        last = np.zeros(len(numbers), bool)
        last[-1:] = True
        return spell(np.array(numbers, np.int64), prefixes, np.array(prefix, np.int8),
                     newline.encode(), last) if numbers else f"{keyword}{newline}".encode()
    if form not in syntax.forms:
        raise BuildError(f"{keyword}: unknown index form {form!r} (one of {', '.join(syntax.names)})")
    if int(sizes.sum()) != len(index):
        raise BuildError(f"{keyword}: the sizes add up to {int(sizes.sum())} corners, "
                         f"the index has {len(index)}")
    if (sizes < 0).any():
        raise BuildError(f"{keyword}: a negative corner count")
    empty = np.flatnonzero(sizes == 0)
    if len(empty):                 # a keyword alone (malformed, but a file may have it): its own line
        pieces, at, prev = [], 0, 0
        for e in empty.tolist():
            n = int(sizes[prev:e].sum())
            if e > prev:
                pieces.append(_render_references(
                    syntax, {**item, "sizes": sizes[prev:e], "index": index[at:at + n]}, newline))
            pieces.append(f"{keyword}{newline}".encode())
            at, prev = at + n, e + 1
        if prev < len(sizes):
            pieces.append(_render_references(
                syntax, {**item, "sizes": sizes[prev:], "index": index[at:]}, newline))
        return b"".join(pieces)
    slots = list(syntax.forms[form])
    k = len(slots)
    numbers = index[:, slots].reshape(-1)
    prefix = np.tile(np.array(syntax.prefixes[syntax.names.index(form)], np.int8), len(index))
    first_corner = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    prefix[first_corner * k] = 0
    last = np.zeros(len(numbers), bool)
    last[np.cumsum(sizes) * k - 1] = True
    return spell(numbers, prefixes, prefix, newline.encode(), last)


def render_item(grammar: LineGrammar, item: dict, newline: str = "\n") -> bytes:
    """One statement item in the canonical style."""
    keyword = item.get("keyword")
    if not isinstance(keyword, str) or not keyword:
        raise BuildError("a statement needs a keyword", path="/statements")
    if "values" in item:
        return _render_numbers(keyword, item["values"], newline)
    if "index" in item:
        return _render_references(grammar.corners, item, newline)
    args = str(item.get("args", ""))
    comment = grammar.comment
    line = comment + args if keyword == comment else keyword + (" " + args if args else "")
    return (line + newline).encode("utf-8", "surrogateescape")


def build(grammar: LineGrammar, doc: Document) -> bytes:
    items = doc.data.get("statements", [])
    meta = doc.meta
    newline = meta.get("newline", "\n")
    text = meta.get("text")
    if text is None or "spans" not in meta:
        body = b"".join(render_item(grammar, it, newline) for it in items)
        return encode(body, meta.get("encoding", "utf-8"))
    spans, old = meta["spans"], meta["fingerprints"]
    new = [fingerprint(it) for it in items]
    out = [text[:int(spans[0, 0])] if len(spans) else text]     # blank lines before the first

    def end(j):                    # where the source's item j and the blank lines after it end
        return int(spans[j + 1, 0]) if j + 1 < len(spans) else len(text)

    def source(j):
        return text[int(spans[j, 0]):end(j)]

    def gap(j):
        return text[int(spans[j, 1]):end(j)]

    # an edit that keeps the number of items rewrites them in place
    pairs = list(range(len(new))) if len(new) == len(old) else align(new, old)
    for j, src in enumerate(pairs):
        if src is not None and old[src] == new[j]:
            out.append(source(src))
            continue
        rendered = None
        if src is not None:
            rendered = _rerender(grammar, meta, src, items[j], newline)
        if rendered is None:
            rendered = render_item(grammar, items[j], newline)
            if src is not None:
                rendered += gap(src)
        out.append(rendered)   # (deleted items leave nothing behind)
    return encode(b"".join(out), meta.get("encoding", "utf-8"))


def _rerender(grammar, meta, j: int, item: dict, newline: str) -> bytes | None:
    """An edited bulk item that kept its rows: unchanged rows keep their source text."""
    rows = meta["rows"][j]
    if rows is None or not ("values" in item or "index" in item):
        return None
    lines: Lines = meta["lines"]
    text = meta["text"]
    spans = meta["spans"]
    end = int(spans[j + 1, 0]) if j + 1 < len(spans) else len(text)
    original = parse(grammar, text[int(spans[j, 0]):int(spans[j, 1])], "").data["statements"]
    if len(original) != 1 or original[0].keys() != item.keys():
        return None
    before = original[0]
    if "values" in item:
        new = np.asarray(item["values"], np.float64)
        old = before["values"]
        if new.shape != old.shape:
            return None
        changed = ~((new == old) | (np.isnan(new) & np.isnan(old))).all(axis=1)
        row_text = lambda r: render_item(grammar, {"keyword": item["keyword"],
                                                   "values": new[r:r + 1]}, newline)
    else:
        if (item.get("form") != before.get("form") or item.get("form") == "mixed"
                or not np.array_equal(np.asarray(item["sizes"]), before["sizes"])):
            return None
        new = np.asarray(item["index"], np.int64)
        old = before["index"]
        if new.shape != old.shape:
            return None
        offs = np.concatenate(([0], np.cumsum(before["sizes"])))
        diff = (new != old).any(axis=1)
        sizes = np.asarray(before["sizes"], np.int64)
        changed = np.bincount(np.repeat(np.arange(len(sizes)), sizes)[diff],
                              minlength=len(sizes)) > 0
        row_text = lambda r: render_item(grammar, {"keyword": item["keyword"], "form": item["form"],
                                          "sizes": before["sizes"][r:r + 1],
                                          "index": new[offs[r]:offs[r + 1]]}, newline)
    out = []
    row_starts = lines.starts[rows]
    row_ends = np.append(row_starts[1:], spans[j, 1])
    for r in range(len(rows)):
        if changed[r]:
            piece = text[int(lines.starts[rows[r]]):int(row_ends[r])]
            tail = piece[len(text[int(lines.starts[rows[r]]):int(lines.next[rows[r]])]):]
            out.append(row_text(r) + tail)
        else:
            out.append(text[int(row_starts[r]):int(row_ends[r])])
    out.append(text[int(spans[j, 1]):end])
    return b"".join(out)


# ---------------------------------------------------------------------------------------------
# the rest of the engine interface

def coerce(grammar: LineGrammar, data: dict) -> dict:
    items = []
    for it in data.get("statements", []):
        it = dict(it)
        if "values" in it:
            it["values"] = np.asarray(it["values"], np.float64)
            if it["values"].ndim == 1:
                it["values"] = it["values"].reshape(-1, 1)
        if "index" in it:
            it["index"] = np.asarray(it["index"], INDEX).reshape(-1, grammar.corners.width)
            it["sizes"] = np.asarray(it["sizes"], np.int32)
            if "forms" in it:
                it["forms"] = tuple(it["forms"])
        items.append(it)
    return {"statements": items}


def content(grammar: LineGrammar, data: dict) -> dict:
    return data


def complete(grammar: LineGrammar, doc: Document) -> Document:
    if "lines" in doc.meta:
        return doc
    built = parse(grammar, build(grammar, doc), doc.format)
    built.meta["source"] = doc.meta.get("source")
    return built


def locator(grammar: LineGrammar, doc: Document) -> Callable:
    """locate(scope, block, record, inner) -> (line, column), as runtime/engine.py describes
    it: a statement, a row of a bulk item, a corner of a face, a character of the arguments."""
    doc = complete(grammar, doc)
    lines: Lines = doc.meta["lines"]
    spans, rows = doc.meta["spans"], doc.meta["rows"]
    statements = doc.data["statements"]

    def at(item: int, row: int | None, token: int | None):
        """Token `token` (0: the keyword) of row `row` of statement `item`."""
        if item >= len(spans):
            return None
        offset = int(spans[item, 0])
        if row and rows[item] is not None and row < len(rows[item]):
            offset = int(lines.starts[rows[item][row]])
        if token:
            end = int(lines.ends[np.searchsorted(lines.starts, offset, side="right") - 1])
            words = list(re.finditer(rb"\S+", lines.text[offset:end]))
            if token < len(words):
                offset += words[token].start()
        return lines.line_col(offset)

    def at_args(item: int, column: int):
        """The line:column of character `column` of a statement's arguments."""
        if item >= len(spans):
            return None
        offset = int(spans[item, 0])
        end = int(lines.ends[np.searchsorted(lines.starts, offset, side="right") - 1])
        raw = _line_text(lines.text[offset:end], "")
        m = re.match(r"\s*\S+\s*", raw)
        start = len(raw[:m.end() if m else 0].encode("utf-8", "surrogateescape"))
        return lines.line_col(offset + start + len(raw[m.end() if m else 0:][:column].encode(
            "utf-8", "surrogateescape")))

    def locate(scope, block=None, record=None, inner=None):
        if not scope:
            return at(int(record), None, inner) if block == "statements" else None
        item = int(scope.rsplit("/", 1)[-1])
        if block is None:
            return at_args(item, int(inner or 0)) if record == "args" else at(item, None, None)
        if block == "index" and item < len(statements) and "sizes" in statements[item]:
            offsets = np.cumsum(statements[item]["sizes"])
            row = int(np.searchsorted(offsets, record, side="right"))
            return at(item, row, int(record) - int(offsets[row - 1] if row else 0) + 1)
        return at(item, int(record), inner)

    locate.dtype = lambda scope, block: None
    locate.doc = doc
    return locate


def row_counts(doc: Document, keyword: str) -> np.ndarray:
    """Records of `keyword` defined before each statement (for relative indices), and after
    the last one at the end: the file's count."""
    n = [len(it["values"]) if it.get("keyword") == keyword and "values" in it else 0
         for it in doc.data["statements"]]
    return np.concatenate(([0], np.cumsum(n, dtype=np.int64)))


# ---------------------------------------------------------------------------------------------
# statement arguments: what a Statement's text means (views, validation and the scene use it)

def _spread(text: str):
    """Tokens of an argument text with their character offsets."""
    return [(m.group(), m.start()) for m in _TOKEN.finditer(text)]


def read_integer(stmt: Statement, tokens: list, what: str = "integer",
                 words: dict | None = None) -> tuple[int | None, list[tuple[int, str]]]:
    """One integer (within `stmt.arity` if it has one), or one of `words` (any case), which
    stand for values: (value, problems)."""
    problems: list[Problem] = []
    if len(tokens) != 1:
        problems.append(Problem(tokens[1][1] if len(tokens) > 1 else 0,
                         f"{stmt.keyword} takes one {what}"))
    if not tokens:
        return None, problems
    t, at = tokens[0]
    if words and t.lower() in words:
        return words[t.lower()], problems
    value = integer(t)
    if value is None:
        problems.append(Problem(at, f"{stmt.keyword}: {cut(t)!r} is not an integer"
                                    + (" of at most 4000 digits" if INTEGER.fullmatch(t) else "")))
        return None, problems
    low, high = stmt.arity if stmt.arity != (0, 0) else (None, None)
    if low is not None and not low <= value <= high:
        problems.append(Problem(at, f"{stmt.keyword} {value} is outside {low}..{high}"))
    return value, problems


def read_args(grammar: LineGrammar, stmt: Statement, args: str) -> tuple[Any, list[Problem]]:
    """The value of a statement's arguments and its Problems."""
    kind, tokens = stmt.args, _spread(args)
    problems: list[Problem] = []
    if kind == TEXT:
        return args, problems
    if kind in (NAME, FILES):
        if not tokens:
            problems.append(Problem(0, f"{stmt.keyword} needs a {'name' if kind == NAME else 'file name'}"))
        return args.strip(), problems
    if kind == NAMES:
        return [t for t, _ in tokens], problems
    if kind == INT:
        return read_integer(stmt, tokens)
    if kind == FLOATS:
        values = []
        for t, at in tokens:
            v = number(t)
            if v is None:
                problems.append(Problem(at, f"{stmt.keyword}: {cut(t)!r} is not a number"))
            values.append(v)
        low, high = stmt.arity
        if not low <= len(tokens) <= high:
            problems.append(Problem(0, f"{stmt.keyword} takes {low if low == high else f'{low} to {high}'}"
                                f" numbers, not {len(tokens)}"))
        return values, problems
    if callable(kind):
        return kind(grammar, stmt, args, tokens)
    raise ValueError(f"unknown argument kind {kind!r}")
