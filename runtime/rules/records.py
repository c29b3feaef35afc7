"""Rules over the fields and record arrays of a document (binary, text and XML records alike),
vectorised with numpy: limits, counts, index ranges, C strings, floats, weights, hierarchies,
runs, unit vectors, table lengths and ordered lists.

A schema says *what* must hold (`Limit("num_xyz", 2048, ...)`, `IndexRange("tris",
"index_xyz", bound="num_xyz", ...)`); each rule checks it in every section its `within` names
and turns each violation into a Finding with a JSON pointer and a location. Where a rule takes
a `bound` or a `count` by name, the name may be a header field ("/name" for the file's), a
number, or (for the rules that say so) a sibling table or list, which then counts by its
length: the rows that are there, not what a count declares (a lying count is
STRUCT_DERIVED_MISMATCH's business).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.rules.base import PerScope, Scope, column, elementwise

E, W, I = Severity.ERROR, Severity.WARNING, Severity.INFO


def _unsigned(values: np.ndarray) -> np.ndarray:
    """Signed integers seen as the unsigned ones of their size: a negative one is then above
    any bound, so one max tells 0 <= v < bound."""
    return values.view(values.dtype.str.replace("i", "u")) if values.dtype.kind == "i" else values


def _max(values: np.ndarray, records: np.ndarray):
    """values.max(); for a byte field strided through contiguous records (md2's normal index,
    one byte in every 4-byte vertex), the max of the little-endian 32-bit words that end at
    each byte, shifted down: the byte is their top one, so the words' max tells the bytes' max,
    one reduction over contiguous words instead of a strided byte pass."""
    if values.dtype != np.uint8 or values.flags.c_contiguous or not records.flags.c_contiguous:
        return values.max()
    raw = records.reshape(-1).view(np.uint8)
    offset = values.__array_interface__["data"][0] - raw.__array_interface__["data"][0] - 3
    if offset < 0 or any(s % 4 for s in values.strides):
        return values.max()
    try:
        words = np.ndarray(values.shape, "<u4", buffer=raw, offset=offset, strides=values.strides)
    except (TypeError, ValueError):             # not inside the records' bytes
        return values.max()
    return int(words.max()) >> 24


def _dotted(path: str) -> str:
    return path[1:].replace("/", ".")


def _size(scope: Scope, name) -> int:
    if isinstance(name, (int, np.integer)):
        return int(name)
    if not name.startswith("/"):
        value = scope.data[name]
        if isinstance(value, (list, tuple, np.ndarray)):
            return len(value)
    return scope.value(name)


def _size_name(scope: Scope, name) -> str:
    return _dotted(scope.path(name)) if isinstance(name, str) else str(name)


def _ints(values: np.ndarray) -> np.ndarray:
    return np.asarray(values).astype(np.int64)


def _popcount(values: np.ndarray) -> np.ndarray:
    v = np.asarray(values).astype(np.int64).view(np.uint64)
    return np.bitwise_count(v).astype(np.int64)


@dataclass(frozen=True)
class Limit(PerScope):
    """`field` must be <= limit (or < limit when `inclusive`, like ioquake3's `>=` checks).
    Applies when one of its `tiers` is in the selected profile."""

    field: str
    limit: int
    tiers: tuple[str, ...]
    code: str
    source: str
    scope: str = "model"
    severity: Severity = E
    inclusive: bool = False
    within: str = ""      # chain path the rule applies in, e.g. "surfaces"
    doc: str = ""

    def codes(self):
        op = ">=" if self.inclusive else ">"
        return [Code(self.code, self.severity,
                     "{field} is {value}, over the {tier} limit {limit} ({source})", "LIMITS",
                     self.doc or f"{self.field} {op} {self.limit} per {self.scope} "
                                 f"({', '.join(self.tiers)}; {self.source}).")]

    def findings(self, context):
        if not set(self.tiers) & context.tiers:
            return [], 0
        return super().findings(context)

    def in_scope(self, scope, codes, context, budget):
        value = scope.value(self.field)
        over = value >= self.limit if self.inclusive else value > self.limit
        if not over:
            return [], 0
        tier = "/".join(t for t in self.tiers if t in context.tiers)
        path = scope.path(self.field)
        return [codes[self.code](field=_dotted(path), value=value, tier=tier, limit=self.limit,
                                 source=self.source, path=path,
                                 offset=context.locate(scope.prefix, None, self.field, 0))], 1


@dataclass(frozen=True)
class Positive(PerScope):
    """A count the loader requires to be > 0."""

    field: str
    code: str
    within: str = ""      # chain path the rule applies in, e.g. "surfaces"
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}; the loader requires at least one",
                     "COUNTS", self.doc or f"{self.field} must be greater than zero.")]

    def in_scope(self, scope, codes, context, budget):
        value = scope.value(self.field)
        if value > 0:
            return [], 0
        path = scope.path(self.field)
        return [codes[self.code](field=_dotted(path), value=value, path=path,
                                 offset=context.locate(scope.prefix, None, self.field, 0))], 1


@dataclass(frozen=True)
class Equals(PerScope):
    """`field` must equal `other` (a header field; "/name" for the file header's), e.g. each
    md3 surface's num_frames equal to the model's."""

    field: str
    other: str
    code: str
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}, but {other_name} is {expected}",
                     "COUNTS", self.doc or f"{self.field} must equal {self.other}.")]

    def in_scope(self, scope, codes, context, budget):
        value, expected = scope.value(self.field), scope.value(self.other)
        if value == expected:
            return [], 0
        path = scope.path(self.field)
        return [codes[self.code](field=_dotted(path), value=value,
                                 other_name=_dotted(scope.path(self.other)), expected=expected,
                                 path=path,
                                 offset=context.locate(scope.prefix, None, self.field, 0))], 1


@dataclass(frozen=True)
class IndexRange(PerScope):
    """Every value of `block[field]` (a record field path) lies in 0 .. bound-1; `bound` is a
    header field name or a number."""

    block: str
    field: str
    bound: str | int
    code: str
    what: str
    within: str = ""      # chain path the rule applies in, e.g. "surfaces"
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}, not below {bound_name} = {bound} ({what})",
                     "INDEX_RANGE", self.doc or f"{self.block}[].{self.field} must index "
                                                f"{self.what} (< {self.bound}).")]

    def in_scope(self, scope, codes, context, budget):
        bound = scope.value(self.bound)
        arr = scope.data[self.block]
        values = column(arr, self.field)
        if not values.size or (_max(_unsigned(values), arr) < bound and
                               (values.dtype.kind in "iu" or values.min() >= 0)):
            return [], 0        # the usual case, told by one reduction without a full-size mask
        bad = (values < 0) | (values >= bound)
        name = _dotted(scope.path(self.bound)) if isinstance(self.bound, str) else self.what
        return elementwise(codes[self.code], scope, self.block, arr, self.field, values, bad,
                           context.locate, budget, bound=bound, bound_name=name, what=self.what)


@dataclass(frozen=True)
class Terminated(PerScope):
    """Fixed-width C strings in `block[field]` (or header `field` when block is None) must
    hold a NUL within their width."""

    block: str | None
    field: str
    code: str
    within: str = ""      # chain path the rule applies in, e.g. "surfaces"
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{field} fills all {size} bytes with no NUL terminator",
                     "STRUCTURE", self.doc or f"{self.field} must be NUL-terminated.")]

    def in_scope(self, scope, codes, context, budget):
        if self.block is None:
            raw = np.array([scope.data[self.field]], dtype=f"S{len(scope.data[self.field])}")
            arr = None
        else:
            arr = scope.data[self.block]
            raw = column(arr, self.field)
        width = raw.dtype.itemsize
        # numpy drops trailing NULs on access: a full-width item had none at all.
        lengths = np.char.str_len(raw) if raw.size else np.zeros(raw.shape, int)
        full = lengths == width
        if np.any(full):
            # a field of a record array is strided; the byte view needs it contiguous
            as_bytes = np.ascontiguousarray(raw).view(np.uint8).reshape(raw.shape + (width,))
            full &= ~np.any(as_bytes == 0, axis=-1)
        if arr is None:
            if not full[0]:
                return [], 0
            path = scope.path(self.field)
            return [codes[self.code](field=_dotted(path), size=width, path=path,
                                     offset=context.locate(scope.prefix, None, self.field, 0))], 1
        return elementwise(codes[self.code], scope, self.block, arr, self.field, raw, full,
                           context.locate, budget, size=width)


@dataclass(frozen=True)
class Finite(PerScope):
    """Floats in `block[field]` must be finite."""

    block: str
    field: str
    code: str
    within: str = ""      # chain path the rule applies in, e.g. "surfaces"
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}", "FLOAT_FINITE",
                     self.doc or f"{self.block}[].{self.field} must be finite.")]

    def in_scope(self, scope, codes, context, budget):
        arr = scope.data[self.block]
        values = column(arr, self.field)
        return elementwise(codes[self.code], scope, self.block, arr, self.field, values,
                           ~np.isfinite(values), context.locate, budget)


@dataclass(frozen=True)
class WeightSum(PerScope):
    """Skinning weights: the `field` of the items each record of `block` owns (`count` of
    them, in order) must be >= 0 and sum to 1 within `tolerance` per record (warnings: the
    engines normalise nothing, they blend what is there)."""

    block: str
    count: str
    items: str
    field: str
    code: str
    tolerance: float = 0.01
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "the {items} of {field} sum to {value:.4g}, not 1 "
                     "(tolerance {tolerance})",
                     "SKIN_WEIGHTS", self.doc or f"the {self.items} of each {self.block} record "
                                                 "must sum to 1."),
                Code(self.code + "_NEGATIVE", W, "{field} is {value}, a weight below 0",
                     "SKIN_WEIGHTS", f"{self.items} {self.field} must not be negative.")]

    def in_scope(self, scope, codes, context, budget):
        records, items = scope.data[self.block], scope.data[self.items]
        with np.errstate(invalid="ignore"):     # a signalling NaN is one more bad weight
            weights = column(items, self.field).astype(np.float64)
        counts = records[self.count].astype(np.int64)
        owner = np.repeat(np.arange(len(records)), counts)
        sums = np.bincount(owner, weights, minlength=len(records))
        bad_sum = ~(np.abs(sums - 1) <= self.tolerance)     # a NaN sum is not near 1 either
        out, total = elementwise(codes[self.code], scope, self.block, records, "", sums,
                                 bad_sum, context.locate, budget, tolerance=self.tolerance,
                                 items=self.items)
        neg, n = elementwise(codes[self.code + "_NEGATIVE"], scope, self.items, items, self.field,
                             weights, weights < 0, context.locate, max(0, budget - len(out)))
        return out + neg, total + n


@dataclass(frozen=True)
class Ordinal(PerScope):
    """`block[field]` numbers the records: record i must say i (md5's leading vert/tri/weight
    index, which Doom 3 skips but other readers index by)."""

    block: str
    field: str
    code: str
    severity: Severity = W
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, self.severity, "{field} is {value}, but the record is number {expected}",
                     "INDEX_RANGE", self.doc or f"{self.block}[i].{self.field} must be i.")]

    def in_scope(self, scope, codes, context, budget):
        arr = scope.data[self.block]
        values = column(arr, self.field)
        expected = np.arange(len(values))
        return elementwise(codes[self.code], scope, self.block, arr, self.field, values,
                           values != expected, context.locate, budget,
                           per_element=lambda pos: {"expected": pos[0]})


@dataclass(frozen=True)
class Parent(PerScope):
    """A hierarchy stored parents first: `block[field]` is -1 (a root) or the index of an
    earlier record."""

    block: str
    field: str
    code: str
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}: a parent must be -1 or an earlier "
                     "record (this is record {expected})", "LINKS",
                     self.doc or f"{self.block}[i].{self.field} must be -1 or < i.")]

    def in_scope(self, scope, codes, context, budget):
        arr = scope.data[self.block]
        values = column(arr, self.field)
        bad = (values < -1) | (values >= np.arange(len(values)))
        return elementwise(codes[self.code], scope, self.block, arr, self.field, values, bad,
                           context.locate, budget, per_element=lambda pos: {"expected": pos[0]})


@dataclass(frozen=True)
class RunListWalk(PerScope):
    """The run list in `block` must end with its 0 exactly at the block's end; item field
    `index` must be < `bound`."""

    runlist: object        # runtime.binary.RunList
    index: str
    bound: str
    code_walk: str
    code_index: str
    what: str
    within: str = ""      # chain path the rule applies in, e.g. "surfaces"
    doc: str = ""

    def codes(self):
        return [Code(self.code_walk, E, "{problem}", "STRUCTURE",
                     self.doc or f"walking {self.runlist.block} must consume exactly its words, "
                                 "ending with the 0 count."),
                Code(self.code_index, E, "{field} is {value}, not below {bound_name} = {bound} ({what})",
                     "INDEX_RANGE", f"{self.runlist.block} vertex {self.index} must be < {self.bound}.")]

    def in_scope(self, scope, codes, context, budget):
        from modelgram.runtime.binary import dtype_of, run_spans

        block, here, locate = self.runlist.block, scope.prefix, context.locate
        words = np.ascontiguousarray(scope.data[block], "<i4")
        at, counts, problems = run_spans(self.runlist, words)
        out, total = [], 0
        for kind, word in problems:
            text = {"unterminated": "the list has no terminating 0 count",
                    "overrun": "a run at word {w} needs more words than the list has",
                    "trailing": "words after the terminating 0 count, from word {w}"}[kind]
            out.append(codes[self.code_walk](problem=text.format(w=word),
                                             path=f"{here}/{block}/{word}",
                                             offset=locate(here, block, word, 0)))
            total += 1
        bound = scope.value(self.bound)
        dt = dtype_of(self.runlist.item)
        per, fo = dt.itemsize // 4, dt.fields[self.index][1] // 4
        sizes = np.abs(counts)
        if _all_below(words, at, sizes, per, fo, bound):
            return out, total
        # the word of every item's index, in run order: all runs checked at once
        first = np.repeat(at + 1 + fo - (np.cumsum(sizes) - sizes) * per, sizes)
        where = first + np.arange(int(sizes.sum()), dtype=np.int64) * per
        values = words[where]
        bad = np.flatnonzero((values < 0) | (values >= bound))
        total += len(bad)
        for k in bad[:max(0, budget - len(out))].tolist():
            word = int(where[k])
            out.append(codes[self.code_index](
                field=f"{block}[{word}]", value=int(values[k]), bound=bound,
                bound_name=self.bound, what=self.what, path=f"{here}/{block}/{word}",
                offset=locate(here, block, word, 0)))
        return out, total


def _all_below(words, at, sizes, per, fo, bound) -> bool:
    """Whether every item's index word is in 0 .. bound-1, told at once where the runs are
    all as long (one after the other: their index words are a strided view, one reduction);
    False where that cannot be told so."""
    if not len(at) or sizes[0] < 1 or (sizes != sizes[0]).any():
        return not len(at)
    n, stride = int(sizes[0]), 1 + int(sizes[0]) * per
    view = np.lib.stride_tricks.as_strided(words[int(at[0]) + 1 + fo:], (len(at), n),
                                           (stride * 4, per * 4), writeable=False)
    return int(_unsigned(view).max()) < bound


@dataclass(frozen=True)
class Span(PerScope):
    """Each record of `block` reads the run of `length` items from `start` (md5 vertices their
    weights, md5anim joints their animated components), which must lie in 0 .. bound-1 (a
    field, a number, or a sibling table or list). With a `bits` mask the run's length is the
    number of the mask's bits set in the `length` field (md5anim's flags, whose six component
    bits are 63).
    `empty_code`: a record whose run is empty (or negative) is an error of its own (md5mesh's
    countWeight 0). `start_code`: the start itself must lie in 0 .. bound-1 whenever bound > 0,
    whatever the length (the loader's own check of md5anim's startIndex); a run whose start is
    reported so is not reported again."""

    block: str
    start: str
    length: str
    bound: str | int
    code: str
    what: str
    bits: int = 0
    empty_code: str = ""
    start_code: str = ""
    within: str = ""
    doc: str = ""

    def codes(self):
        n = f"popcount({self.length})" if self.bits else self.length
        out = [Code(self.code, E, "{field} is {value} and the record reads {count} {what}, up to "
                    "{last}: past the last of {bound_name} = {bound}", "INDEX_RANGE",
                    self.doc or f"{self.block}[].{self.start} + {n} must be at most "
                                f"{self.bound} ({self.what}).")]
        if self.empty_code:
            out.append(Code(self.empty_code, E, "{field} is {value}: the record reads no {what}",
                            "COUNTS", f"{self.block}[].{self.length} must be at least 1 "
                                      f"(the record reads {self.what})."))
        if self.start_code:
            out.append(Code(self.start_code, E, "{field} is {value}, not below {bound_name} = "
                            "{bound} ({what})", "INDEX_RANGE",
                            f"{self.block}[].{self.start} must be below {self.bound} whenever "
                            "that is not 0, even for a record that reads nothing."))
        return out

    def in_scope(self, scope, codes, context, budget):
        locate = context.locate
        arr = scope.data[self.block]
        bound, name = _size(scope, self.bound), _size_name(scope, self.bound)
        starts, raw = _ints(column(arr, self.start)), _ints(column(arr, self.length))
        lengths = _popcount(raw & self.bits) if self.bits else raw
        out, total = [], 0
        reported = np.zeros(starts.shape, bool)
        if self.start_code:
            reported = (bound > 0) & ((starts < 0) | (starts >= bound))
            found, n = elementwise(codes[self.start_code], scope, self.block, arr, self.start,
                                   starts, reported, locate, budget, bound=bound,
                                   bound_name=name, what=self.what)
            out, total = out + found, total + n
        if self.empty_code:
            found, n = elementwise(codes[self.empty_code], scope, self.block, arr, self.length,
                                   raw, lengths <= 0, locate, max(0, budget - len(out)),
                                   what=self.what)
            out, total = out + found, total + n
        over = (lengths > 0) & ((starts < 0) | (starts + lengths > bound)) & ~reported
        found, n = elementwise(codes[self.code], scope, self.block, arr, self.start, starts, over,
                               locate, max(0, budget - len(out)), bound=bound, bound_name=name,
                               what=self.what, per_element=lambda pos: {
                                   "count": int(lengths[pos]),
                                   "last": int(starts[pos] + lengths[pos] - 1)})
        return out + found, total + n


@dataclass(frozen=True)
class SpanSum(PerScope):
    """Blend weights read by runs: each record of `block` blends the `count` items of `items`
    from `start` (md5 vertices their weights), whose `field` must sum to 1 within `tolerance`
    (a warning: engines blend what is there and normalise nothing). Runs that leave the items
    are Span's business and are skipped here. Every item's `field` must be positive:
    `negative_code` (a warning) below 0, `zero_code` (info: a weight that moves nothing) at 0."""

    block: str
    start: str
    count: str
    items: str
    field: str
    code: str
    negative_code: str
    zero_code: str = ""
    tolerance: float = 0.01
    within: str = ""
    doc: str = ""

    def codes(self):
        out = [Code(self.code, W, "the {items} of {field} sum to {value:.7g}, not 1 "
                    "(tolerance {tolerance})", "SKIN_WEIGHTS",
                    self.doc or f"the {self.items} {self.field}s each {self.block} record "
                                f"reads must sum to 1 (within {self.tolerance})."),
               Code(self.negative_code, W, "{field} is {value}, below 0", "SKIN_WEIGHTS",
                    f"{self.items}[].{self.field} must not be negative.")]
        if self.zero_code:
            out.append(Code(self.zero_code, I, "{field} is 0: the item moves nothing",
                            "SKIN_WEIGHTS", f"{self.items}[].{self.field} of 0 contributes "
                                            "nothing (some readers drop it)."))
        return out

    def in_scope(self, scope, codes, context, budget):
        locate = context.locate
        records, items = scope.data[self.block], scope.data[self.items]
        with np.errstate(invalid="ignore"):
            weights = column(items, self.field).astype(np.float64)
        starts, counts = _ints(column(records, self.start)), _ints(column(records, self.count))
        valid = (counts > 0) & (starts >= 0) & (starts + counts <= len(items))
        sums = np.full(len(records), np.nan)
        if np.any(valid):
            c, s = counts[valid], starts[valid]
            first = np.cumsum(c) - c
            picked = np.arange(int(c.sum())) - np.repeat(first, c) + np.repeat(s, c)
            sums[valid] = np.add.reduceat(weights[picked], first)
        with np.errstate(invalid="ignore"):
            bad = valid & ~(np.abs(sums - 1) <= self.tolerance)    # a NaN sum is not near 1
        out, total = elementwise(codes[self.code], scope, self.block, records, "", sums, bad,
                                 locate, budget, tolerance=self.tolerance, items=self.items)
        found, n = elementwise(codes[self.negative_code], scope, self.items, items, self.field,
                               weights, weights < 0, locate, max(0, budget - len(out)))
        out, total = out + found, total + n
        if self.zero_code:
            found, n = elementwise(codes[self.zero_code], scope, self.items, items, self.field,
                                   weights, weights == 0, locate, max(0, budget - len(out)))
            out, total = out + found, total + n
        return out, total


@dataclass(frozen=True)
class UnitLength(PerScope):
    """Vectors in `block[field]` must not be longer than 1 + `tolerance` (the x, y, z of a unit
    quaternion whose w a reader derives as sqrt(1 - x^2 - y^2 - z^2))."""

    block: str
    field: str
    code: str
    tolerance: float = 1e-5
    severity: Severity = W
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, self.severity, "{field} has length {value:.9g}, over 1 "
                     "(tolerance {tolerance})", "FLOAT_RANGE",
                     self.doc or f"|{self.block}[].{self.field}| must be at most 1.")]

    def in_scope(self, scope, codes, context, budget):
        arr = scope.data[self.block]
        with np.errstate(invalid="ignore", over="ignore"):
            lengths = np.linalg.norm(column(arr, self.field).astype(np.float64), axis=-1)
            bad = ~(lengths <= 1 + self.tolerance)            # NaN is not a unit vector either
        return elementwise(codes[self.code], scope, self.block, arr, self.field, lengths, bad,
                           context.locate, budget, tolerance=self.tolerance)


@dataclass(frozen=True)
class RowCount(PerScope):
    """Table `block` must have as many rows as `count` says (a field, or a sibling table or list
    counted by its length), e.g. md5anim's bounds: one row per frame."""

    block: str
    count: str
    code: str
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} has {value} rows, but {count_name} is {expected}",
                     "COUNTS", self.doc or f"{self.block} must have one row per {self.count}.")]

    def in_scope(self, scope, codes, context, budget):
        rows, expected = len(scope.data[self.block]), _size(scope, self.count)
        if rows == expected:
            return [], 0
        path = scope.path(self.block)
        return [codes[self.code](field=_dotted(path), value=rows, expected=expected,
                                 count_name=_size_name(scope, self.count), path=path,
                                 offset=context.locate(scope.prefix, self.block,
                                                       min(rows, expected), 0))], 1


@dataclass(frozen=True)
class Length(PerScope):
    """The array `field` must hold exactly `bound` values (a field, "/name" for the file's, or
    a number), e.g. each md5anim frame numAnimatedComponents."""

    field: str
    bound: str | int
    code: str
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} holds {value} values, but {bound_name} is {bound}",
                     "COUNTS", self.doc or f"{self.field} must hold {self.bound} values.")]

    def in_scope(self, scope, codes, context, budget):
        values, bound = scope.data[self.field], _size(scope, self.bound)
        if len(values) == bound:
            return [], 0
        path = scope.path(self.field)
        return [codes[self.code](field=_dotted(path), value=len(values), bound=bound,
                                 bound_name=_size_name(scope, self.bound), path=path,
                                 offset=context.locate(scope.prefix, None, self.field, 0))], 1


@dataclass(frozen=True)
class ListOrdinal(PerScope):
    """Element i of the list `chain` must say i in its `field` (md5anim's frame numbers: the
    loader stops at the first frame numbered otherwise)."""

    chain: str
    field: str
    code: str
    severity: Severity = E
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, self.severity, "{field} is {value}, but the element is number "
                     "{expected}", "INDEX_RANGE",
                     self.doc or f"{self.chain}[i].{self.field} must be i.")]

    def in_scope(self, scope, codes, context, budget):
        here = scope.prefix
        chain = scope.data[self.chain]
        values = np.array([item.get(self.field) for item in chain], dtype=object)
        bad = np.flatnonzero(values != np.arange(len(values)))
        out = []
        for i in bad[:budget]:
            i = int(i)
            path = f"{here}/{self.chain}/{i}/{self.field}"
            out.append(codes[self.code](field=_dotted(path), value=values[i], expected=i,
                                        path=path, offset=context.locate(
                                            here, None, f"{self.chain}/{i}/{self.field}", 0)))
        return out, len(bad)


@dataclass(frozen=True)
class SingleRoot(PerScope):
    """Only the first record of `block` may be a root (a negative `field`)."""

    block: str
    field: str
    code: str
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}: only the first record may be a root",
                     "LINKS", self.doc or f"{self.block}[i].{self.field} must be >= 0 for i > 0.")]

    def in_scope(self, scope, codes, context, budget):
        arr = scope.data[self.block]
        values = column(arr, self.field)
        bad = (values < 0) & (np.arange(len(values)) > 0)
        return elementwise(codes[self.code], scope, self.block, arr, self.field, values, bad,
                           context.locate, budget)


@dataclass(frozen=True)
class Between(PerScope):
    """Every value of `block[field]` lies in low .. high-1 (each a number, a field, or a
    sibling table or list counted by its length), e.g. md5camera's cuts in 1 .. numFrames-1."""

    block: str
    field: str
    low: str | int
    high: str | int
    code: str
    what: str
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}, outside {low} .. {high_name} - 1 = {last} "
                     "({what})", "INDEX_RANGE",
                     self.doc or f"{self.block}[].{self.field} must be in {self.low} .. "
                                 f"{self.high} - 1 ({self.what}).")]

    def in_scope(self, scope, codes, context, budget):
        arr = scope.data[self.block]
        values = column(arr, self.field)
        low, high = _size(scope, self.low), _size(scope, self.high)
        bad = (values < low) | (values >= high)
        return elementwise(codes[self.code], scope, self.block, arr, self.field, values, bad,
                           context.locate, budget, low=low,
                           high_name=_size_name(scope, self.high), last=high - 1, what=self.what)


@dataclass(frozen=True)
class Ascending(PerScope):
    """The values of `block[field]` must increase from record to record (strictly, unless
    `strict` is False)."""

    block: str
    field: str
    code: str
    strict: bool = True
    severity: Severity = W
    within: str = ""
    doc: str = ""

    def codes(self):
        order = "above" if self.strict else "at least"
        return [Code(self.code, self.severity, "{field} is {value}, not " + order +
                     " the previous {previous}", "ORDER",
                     self.doc or f"{self.block}[].{self.field} must increase.")]

    def in_scope(self, scope, codes, context, budget):
        arr = scope.data[self.block]
        values = column(arr, self.field)
        bad = np.zeros(values.shape, bool)
        if len(values) > 1:
            bad[1:] = values[1:] <= values[:-1] if self.strict else values[1:] < values[:-1]
        return elementwise(codes[self.code], scope, self.block, arr, self.field, values, bad,
                           context.locate, budget, per_element=lambda pos: {
                               "previous": values[pos[0] - 1].item()})


@dataclass(frozen=True)
class AtMost(PerScope):
    """Header field `field` must be at most `factor` times `bound` (a field, or a table or list
    counted by its length), e.g. md5anim's numAnimatedComponents <= 6 numJoints."""

    field: str
    bound: str | int
    code: str
    factor: int = 1
    within: str = ""
    doc: str = ""

    def codes(self):
        times = f"{self.factor} x " if self.factor != 1 else ""
        return [Code(self.code, E, "{field} is {value}, over " + times + "{bound_name} = {limit}",
                     "COUNTS", self.doc or f"{self.field} must be at most {times}{self.bound}.")]

    def in_scope(self, scope, codes, context, budget):
        value, bound = scope.value(self.field), _size(scope, self.bound)
        if value <= self.factor * bound:
            return [], 0
        path = scope.path(self.field)
        return [codes[self.code](field=_dotted(path), value=value,
                                 bound_name=_size_name(scope, self.bound),
                                 limit=self.factor * bound, path=path,
                                 offset=context.locate(scope.prefix, None, self.field, 0))], 1
