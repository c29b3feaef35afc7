"""Declarative checks that schemas list, and their one generic evaluator.

A schema says *what* must hold (`Limit("num_xyz", 2048, ...)`, `IndexRange("tris",
"index_xyz", bound="num_xyz", ...)`); this module checks it on any document with numpy arrays,
vectorised, and turns each violation into a Finding with a JSON pointer and a byte offset.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import numpy as np

from modelgram.runtime.catalogue import Code, Finding, Severity

E, W, I = Severity.ERROR, Severity.WARNING, Severity.INFO


@dataclass(frozen=True)
class Limit:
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


@dataclass(frozen=True)
class Positive:
    """A count the loader requires to be > 0."""

    field: str
    code: str
    within: str = ""      # chain path the rule applies in, e.g. "surfaces"
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}; the loader requires at least one",
                     "COUNTS", self.doc or f"{self.field} must be greater than zero.")]


@dataclass(frozen=True)
class Equals:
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


@dataclass(frozen=True)
class IndexRange:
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


@dataclass(frozen=True)
class Terminated:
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


@dataclass(frozen=True)
class Finite:
    """Floats in `block[field]` must be finite."""

    block: str
    field: str
    code: str
    within: str = ""      # chain path the rule applies in, e.g. "surfaces"
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}", "FLOAT_FINITE",
                     self.doc or f"{self.block}[].{self.field} must be finite.")]


@dataclass(frozen=True)
class WeightSum:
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


@dataclass(frozen=True)
class Ordinal:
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


@dataclass(frozen=True)
class Parent:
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


@dataclass(frozen=True)
class RunListWalk:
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


# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Scope:
    """Where a rule is evaluated: a section's data, the file's, and the section's pointer."""

    data: dict
    root: dict
    prefix: str = ""

    def value(self, name):
        if isinstance(name, int):
            return name
        return int(self.root[name[1:]] if name.startswith("/") else self.data[name])

    def path(self, name: str) -> str:
        return f"{self.prefix}/{name.lstrip('/')}" if not name.startswith("/") else name


def scopes(doc, within: str) -> Iterator[Scope]:
    """Every section a rule applies to: the file for "", each element of a chain ("surfaces"),
    each element of a nested chain ("lods/surfaces")."""
    current = [Scope(doc.data, doc.data, "")]
    for name in within.split("/") if within else ():
        current = [Scope(element, doc.data, f"{s.prefix}/{name}/{i}")
                   for s in current for i, element in enumerate(s.data[name])]
    return iter(current)


def check(rule, doc, spec, tiers: frozenset[str], locate, budget: int) -> tuple[list[Finding], int]:
    """Findings of one rule (at most `budget` of them) and how many there are in all.
    `locate(scope, block, record, inner)` gives a byte offset (see binary.locator)."""
    if isinstance(rule, Limit) and not set(rule.tiers) & tiers:
        return [], 0
    out, total = [], 0
    for scope in scopes(doc, rule.within):
        found, n = _check(rule, scope, tiers, locate, max(0, budget - len(out)))
        out += found
        total += n
    return out, total


def _check(rule, scope: Scope, tiers, locate, budget):
    codes = {c.code: c for c in rule.codes()}
    here = scope.prefix
    if isinstance(rule, Limit):
        value = scope.value(rule.field)
        over = value >= rule.limit if rule.inclusive else value > rule.limit
        if not over:
            return [], 0
        tier = "/".join(t for t in rule.tiers if t in tiers)
        path = scope.path(rule.field)
        return [codes[rule.code](field=path[1:].replace("/", "."), value=value, tier=tier,
                                 limit=rule.limit, source=rule.source, path=path,
                                 offset=locate(here, None, rule.field, 0))], 1
    if isinstance(rule, Positive):
        value = scope.value(rule.field)
        if value > 0:
            return [], 0
        path = scope.path(rule.field)
        return [codes[rule.code](field=path[1:].replace("/", "."), value=value, path=path,
                                 offset=locate(here, None, rule.field, 0))], 1
    if isinstance(rule, Equals):
        value, expected = scope.value(rule.field), scope.value(rule.other)
        if value == expected:
            return [], 0
        path = scope.path(rule.field)
        return [codes[rule.code](field=path[1:].replace("/", "."), value=value,
                                 other_name=scope.path(rule.other)[1:].replace("/", "."),
                                 expected=expected, path=path,
                                 offset=locate(here, None, rule.field, 0))], 1
    if isinstance(rule, IndexRange):
        bound = scope.value(rule.bound)
        arr = scope.data[rule.block]
        values = _column(arr, rule.field)
        bad = (values < 0) | (values >= bound)
        name = scope.path(rule.bound)[1:].replace("/", ".") if isinstance(rule.bound, str) else rule.what
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, values, bad,
                            locate, budget, bound=bound, bound_name=name, what=rule.what)
    if isinstance(rule, Finite):
        arr = scope.data[rule.block]
        values = _column(arr, rule.field)
        bad = ~np.isfinite(values)
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, values, bad,
                            locate, budget)
    if isinstance(rule, Terminated):
        if rule.block is None:
            raw = np.array([scope.data[rule.field]], dtype=f"S{len(scope.data[rule.field])}")
            arr = None
        else:
            arr = scope.data[rule.block]
            raw = _column(arr, rule.field)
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
            path = scope.path(rule.field)
            return [codes[rule.code](field=path[1:].replace("/", "."), size=width, path=path,
                                     offset=locate(here, None, rule.field, 0))], 1
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, raw, full,
                            locate, budget, size=width)
    if isinstance(rule, RunListWalk):
        return _check_runs(rule, scope, codes, locate, budget)
    if isinstance(rule, Parent):
        arr = scope.data[rule.block]
        values = _column(arr, rule.field)
        bad = (values < -1) | (values >= np.arange(len(values)))
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, values, bad,
                            locate, budget, per_element=lambda pos: {"expected": pos[0]})
    if isinstance(rule, Ordinal):
        arr = scope.data[rule.block]
        values = _column(arr, rule.field)
        expected = np.arange(len(values))
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, values,
                            values != expected, locate, budget,
                            per_element=lambda pos: {"expected": pos[0]})
    if isinstance(rule, WeightSum):
        records, items = scope.data[rule.block], scope.data[rule.items]
        with np.errstate(invalid="ignore"):     # a signalling NaN is one more bad weight
            weights = _column(items, rule.field).astype(np.float64)
        counts = records[rule.count].astype(np.int64)
        owner = np.repeat(np.arange(len(records)), counts)
        sums = np.bincount(owner, weights, minlength=len(records))
        bad_sum = ~(np.abs(sums - 1) <= rule.tolerance)     # a NaN sum is not near 1 either
        out, total = _elementwise(codes[rule.code], scope, rule.block, records, "", sums,
                                  bad_sum, locate, budget, tolerance=rule.tolerance, items=rule.items)
        neg, n = _elementwise(codes[rule.code + "_NEGATIVE"], scope, rule.items, items, rule.field,
                              weights, weights < 0, locate, max(0, budget - len(out)))
        return out + neg, total + n
    if isinstance(rule, APPENDED_RULES):      # the rules appended at the end of this module
        return _check_appended(rule, scope, codes, locate, budget)
    raise TypeError(f"unknown rule {rule!r}")


def _column(arr: np.ndarray, path: str) -> np.ndarray:
    for part in path.split("/") if path else ():
        arr = arr[part]
    return arr


def element(dtype: np.dtype, field: str, idx: tuple[int, ...]) -> tuple[list[str], int]:
    """JSON-pointer parts and byte offset inside a record of the element `idx` of record field
    `field` (numpy puts subarray axes last, e.g. verts/lightnormalindex -> (num_xyz,))."""
    parts, offset, idx = [], 0, list(idx)
    for name in field.split("/") if field else ():
        sub, o = dtype.fields[name][:2]
        parts.append(name)
        offset += o
        if sub.subdtype is not None:
            base, shape = sub.subdtype
            here, idx = idx[:len(shape)], idx[len(shape):]
            parts += [str(i) for i in here]
            offset += int(np.ravel_multi_index(here, shape)) * base.itemsize if here else 0
            sub = base
        dtype = sub
    if idx:        # a plain (non-structured) block with subarray items
        parts += [str(i) for i in idx]
        if dtype.subdtype is not None:
            offset += int(np.ravel_multi_index(idx, dtype.subdtype[1])) * dtype.subdtype[0].itemsize
    return parts, offset


def _elementwise(code: Code, scope: Scope, block, arr, field, values, bad, locate, budget,
                 per_element=None, **args):
    """One finding per bad element; `arr.ndim` leading axes index records (md3's
    xyznormals are frames x vertices), the rest the field's own subarray."""
    total = int(np.count_nonzero(bad))
    if not total:
        return [], 0
    out = []
    lead = arr.ndim
    for pos in np.argwhere(bad)[:budget]:
        record_idx, rest = tuple(int(p) for p in pos[:lead]), tuple(int(p) for p in pos[lead:])
        record = int(np.ravel_multi_index(record_idx, arr.shape))
        parts, inner = element(arr.dtype, field, rest)
        ptr = "/".join([scope.prefix, block, *map(str, record_idx), *parts])
        v = values[tuple(pos)]
        v = v.decode("latin-1") if isinstance(v, bytes) else v.item() if hasattr(v, "item") else v
        more = per_element(record_idx) if per_element else {}
        out.append(code(field=ptr[1:].replace("/", "."), value=v, path=ptr,
                        offset=locate(scope.prefix, block, record, inner), **args, **more))
    return out, total


def _check_runs(rule: RunListWalk, scope: Scope, codes, locate, budget):
    from modelgram.runtime.binary import decode_runs

    block = rule.runlist.block
    here = scope.prefix
    runs, problems = decode_runs(rule.runlist, scope.data[block])
    out, total = [], 0
    for kind, word in problems:
        text = {"unterminated": "the list has no terminating 0 count",
                "overrun": "a run at word {w} needs more words than the list has",
                "trailing": "words after the terminating 0 count, from word {w}"}[kind]
        out.append(codes[rule.code_walk](problem=text.format(w=word), path=f"{here}/{block}/{word}",
                                         offset=locate(here, block, word, 0)))
        total += 1
    bound = scope.value(rule.bound)
    for run in runs:
        values = run.items[rule.index]
        bad = (values < 0) | (values >= bound)
        n = int(np.count_nonzero(bad))
        if not n:
            continue
        total += n
        per = run.items.dtype.itemsize // 4
        fo = run.items.dtype.fields[rule.index][1] // 4
        for j in np.flatnonzero(bad)[:max(0, budget - len(out))]:
            word = run.word + 1 + int(j) * per + fo
            out.append(codes[rule.code_index](
                field=f"{block}[{word}]", value=int(values[j]), bound=bound, bound_name=rule.bound,
                what=rule.what, path=f"{here}/{block}/{word}", offset=locate(here, block, word, 0)))
    return out, total


# ---------------------------------------------------------------------------------------------
# Runs, blends, unit vectors, table lengths and ordered lists (md5 first). Where a rule takes a
# `bound` or a `count` by name, the name may be a header field ("/name" for the file's), a
# number, or a sibling table or list, which then counts by its length (the rows that are there,
# not what a count declares: a lying count is STRUCT_DERIVED_MISMATCH's business).

def _size(scope: Scope, name) -> int:
    if isinstance(name, (int, np.integer)):
        return int(name)
    if not name.startswith("/"):
        value = scope.data[name]
        if isinstance(value, (list, tuple, np.ndarray)):
            return len(value)
    return scope.value(name)


def _size_name(scope: Scope, name) -> str:
    return scope.path(name)[1:].replace("/", ".") if isinstance(name, str) else str(name)


@dataclass(frozen=True)
class Span:
    """Each record of `block` reads the run of `length` items from `start` (md5 vertices their
    weights, md5anim joints their animated components), which must lie in 0 .. bound-1. With
    a `bits` mask the run's length is the number of the mask's bits set in the `length` field
    (md5anim's flags, whose six component bits are 63).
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
                                f"{self.bound} ({self.what})."),
               ]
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


@dataclass(frozen=True)
class SpanSum:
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


@dataclass(frozen=True)
class UnitLength:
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


@dataclass(frozen=True)
class RowCount:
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


@dataclass(frozen=True)
class Length:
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


@dataclass(frozen=True)
class ListOrdinal:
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


@dataclass(frozen=True)
class SingleRoot:
    """Only the first record of `block` may be a root (a negative `field`)."""

    block: str
    field: str
    code: str
    within: str = ""
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{field} is {value}: only the first record may be a root",
                     "LINKS", self.doc or f"{self.block}[i].{self.field} must be >= 0 for i > 0.")]


@dataclass(frozen=True)
class Between:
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


@dataclass(frozen=True)
class Ascending:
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


@dataclass(frozen=True)
class AtMost:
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


def _popcount(values: np.ndarray) -> np.ndarray:
    v = np.asarray(values).astype(np.int64).view(np.uint64)
    return np.bitwise_count(v).astype(np.int64)


def _ints(values: np.ndarray) -> np.ndarray:
    return np.asarray(values).astype(np.int64)


def _check_appended(rule, scope: Scope, codes, locate, budget):
    here = scope.prefix
    if isinstance(rule, Span):
        arr = scope.data[rule.block]
        bound, name = _size(scope, rule.bound), _size_name(scope, rule.bound)
        starts, raw = _ints(_column(arr, rule.start)), _ints(_column(arr, rule.length))
        lengths = _popcount(raw & rule.bits) if rule.bits else raw
        out, total = [], 0
        reported = np.zeros(starts.shape, bool)
        if rule.start_code:
            reported = (bound > 0) & ((starts < 0) | (starts >= bound))
            found, n = _elementwise(codes[rule.start_code], scope, rule.block, arr, rule.start,
                                    starts, reported, locate, budget, bound=bound,
                                    bound_name=name, what=rule.what)
            out, total = out + found, total + n
        if rule.empty_code:
            found, n = _elementwise(codes[rule.empty_code], scope, rule.block, arr, rule.length,
                                    raw, lengths <= 0, locate, max(0, budget - len(out)),
                                    what=rule.what)
            out, total = out + found, total + n
        over = (lengths > 0) & ((starts < 0) | (starts + lengths > bound)) & ~reported
        found, n = _elementwise(codes[rule.code], scope, rule.block, arr, rule.start, starts, over,
                                locate, max(0, budget - len(out)), bound=bound, bound_name=name,
                                what=rule.what, per_element=lambda pos: {
                                    "count": int(lengths[pos]),
                                    "last": int(starts[pos] + lengths[pos] - 1)})
        return out + found, total + n
    if isinstance(rule, SpanSum):
        records, items = scope.data[rule.block], scope.data[rule.items]
        with np.errstate(invalid="ignore"):
            weights = _column(items, rule.field).astype(np.float64)
        starts, counts = _ints(_column(records, rule.start)), _ints(_column(records, rule.count))
        valid = (counts > 0) & (starts >= 0) & (starts + counts <= len(items))
        sums = np.full(len(records), np.nan)
        if np.any(valid):
            c, s = counts[valid], starts[valid]
            first = np.cumsum(c) - c
            picked = np.arange(int(c.sum())) - np.repeat(first, c) + np.repeat(s, c)
            sums[valid] = np.add.reduceat(weights[picked], first)
        with np.errstate(invalid="ignore"):
            bad = valid & ~(np.abs(sums - 1) <= rule.tolerance)    # a NaN sum is not near 1
        out, total = _elementwise(codes[rule.code], scope, rule.block, records, "", sums, bad,
                                  locate, budget, tolerance=rule.tolerance, items=rule.items)
        found, n = _elementwise(codes[rule.negative_code], scope, rule.items, items, rule.field,
                                weights, weights < 0, locate, max(0, budget - len(out)))
        out, total = out + found, total + n
        if rule.zero_code:
            found, n = _elementwise(codes[rule.zero_code], scope, rule.items, items, rule.field,
                                    weights, weights == 0, locate, max(0, budget - len(out)))
            out, total = out + found, total + n
        return out, total
    if isinstance(rule, UnitLength):
        arr = scope.data[rule.block]
        with np.errstate(invalid="ignore", over="ignore"):
            lengths = np.linalg.norm(_column(arr, rule.field).astype(np.float64), axis=-1)
            bad = ~(lengths <= 1 + rule.tolerance)            # NaN is not a unit vector either
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, lengths, bad,
                            locate, budget, tolerance=rule.tolerance)
    if isinstance(rule, RowCount):
        rows, expected = len(scope.data[rule.block]), _size(scope, rule.count)
        if rows == expected:
            return [], 0
        path = scope.path(rule.block)
        return [codes[rule.code](field=path[1:].replace("/", "."), value=rows, expected=expected,
                                 count_name=_size_name(scope, rule.count), path=path,
                                 offset=locate(here, rule.block, min(rows, expected), 0))], 1
    if isinstance(rule, Length):
        values, bound = scope.data[rule.field], _size(scope, rule.bound)
        if len(values) == bound:
            return [], 0
        path = scope.path(rule.field)
        return [codes[rule.code](field=path[1:].replace("/", "."), value=len(values), bound=bound,
                                 bound_name=_size_name(scope, rule.bound), path=path,
                                 offset=locate(here, None, rule.field, 0))], 1
    if isinstance(rule, ListOrdinal):
        chain = scope.data[rule.chain]
        values = np.array([item.get(rule.field) for item in chain], dtype=object)
        bad = np.flatnonzero(values != np.arange(len(values)))
        out = []
        for i in bad[:budget]:
            i = int(i)
            path = f"{here}/{rule.chain}/{i}/{rule.field}"
            out.append(codes[rule.code](field=path[1:].replace("/", "."), value=values[i],
                                        expected=i, path=path,
                                        offset=locate(here, None, f"{rule.chain}/{i}/{rule.field}", 0)))
        return out, len(bad)
    if isinstance(rule, SingleRoot):
        arr = scope.data[rule.block]
        values = _column(arr, rule.field)
        bad = (values < 0) & (np.arange(len(values)) > 0)
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, values, bad,
                            locate, budget)
    if isinstance(rule, Between):
        arr = scope.data[rule.block]
        values = _column(arr, rule.field)
        low, high = _size(scope, rule.low), _size(scope, rule.high)
        bad = (values < low) | (values >= high)
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, values, bad,
                            locate, budget, low=low, high_name=_size_name(scope, rule.high),
                            last=high - 1, what=rule.what)
    if isinstance(rule, Ascending):
        arr = scope.data[rule.block]
        values = _column(arr, rule.field)
        bad = np.zeros(values.shape, bool)
        if len(values) > 1:
            bad[1:] = values[1:] <= values[:-1] if rule.strict else values[1:] < values[:-1]
        return _elementwise(codes[rule.code], scope, rule.block, arr, rule.field, values, bad,
                            locate, budget, per_element=lambda pos: {
                                "previous": values[pos[0] - 1].item()})
    if isinstance(rule, AtMost):
        value, bound = scope.value(rule.field), _size(scope, rule.bound)
        if value <= rule.factor * bound:
            return [], 0
        path = scope.path(rule.field)
        return [codes[rule.code](field=path[1:].replace("/", "."), value=value,
                                 bound_name=_size_name(scope, rule.bound), limit=rule.factor * bound,
                                 path=path, offset=locate(here, None, rule.field, 0))], 1
    raise TypeError(f"unknown rule {rule!r}")


APPENDED_RULES = (Span, SpanSum, UnitLength, RowCount, Length, ListOrdinal, SingleRoot, Between,
                  Ascending, AtMost)
