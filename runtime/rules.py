"""Declarative checks that schemas list, and their one generic evaluator.

A schema says *what* must hold (`Limit("num_xyz", 2048, ...)`, `IndexRange("tris",
"index_xyz", bound="num_xyz", ...)`); this module checks it on any document with numpy arrays,
vectorised, and turns each violation into a Finding with a JSON pointer and a byte offset.
"""

from __future__ import annotations

import re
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
                   for s in current for i, element in enumerate(s.data.get(name, ()))]
    return iter(current)


def check(rule, doc, spec, tiers: frozenset[str], locate, budget: int) -> tuple[list[Finding], int]:
    """Findings of one rule (at most `budget` of them) and how many there are in all.
    `locate(scope, block, record, inner)` gives a byte offset (see binary.locator)."""
    if hasattr(rule, "evaluate"):         # a rule over a line grammar's statement stream
        return rule.evaluate(doc, spec, tiers, locate, budget)
    if isinstance(rule, Limit) and not set(rule.tiers) & tiers:
        return [], 0
    if hasattr(rule, "check"):      # a rule that evaluates itself (an engine's: xml.SchemaValid)
        return rule.check(doc, spec, tiers, locate, budget)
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


# ---------------------------------------------------------------------------------------------
# rules of line grammars (OBJ, MTL): statement streams, evaluated by the rule itself

def _statements(doc, keyword=None):
    for i, item in enumerate(doc.data.get("statements", [])):
        if keyword is None or item.get("keyword") == keyword:
            yield i, item


def _capped(found: list, budget: int) -> tuple[list, int]:
    return found[:budget], len(found)


def _corner_findings(code, locate, i, item, corners, budget, **fields):
    """Findings for the corners `corners` (flat indices) of a References item."""
    sizes = np.asarray(item["sizes"], np.int64)
    offsets = np.concatenate(([0], np.cumsum(sizes)))
    out = []
    for c in corners[:budget].tolist():
        row = int(np.searchsorted(offsets, c, side="right")) - 1
        out.append(code(path=f"/statements/{i}/index/{c}",
                        offset=locate(i, row, c - int(offsets[row])),
                        **{k: (v(c) if callable(v) else v) for k, v in fields.items()}))
    return out


@dataclass(frozen=True)
class StreamIndex:
    """Each corner index of `keyword` names a record of its stream: 1..n counts from the
    file's first record, -1..-k back from the last record defined before the element
    (relative), 0 is no record (tinyobjloader and Blender reject it, ufbx reads it as absent)."""

    keyword: str
    code: str
    zero_code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{keyword} corner {value} is out of range: {what}", "INDEX_RANGE",
                     self.doc or f"{self.keyword} indices must name defined records."),
                Code(self.zero_code, E, "{keyword} corner has index 0 in its {stream} slot "
                     "(indices count from 1)", "INDEX_RANGE",
                     "OBJ indices are 1-based; 0 names nothing.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        from modelgram.runtime.lines import row_counts
        from modelgram.schemas.obj.forms import present_slots
        codes = {c.code: c for c in self.codes()}
        stmt = spec.grammar.by_keyword[self.keyword]
        counted = {s: row_counts(doc, s) for s in stmt.streams}   # before each; the total last
        out, total = [], 0
        for i, item in _statements(doc, self.keyword):
            index = np.asarray(item["index"], np.int64).reshape(-1, 3)
            present = present_slots(item)
            for slot, stream in enumerate(stmt.streams):
                vals = index[:, slot]
                here, n = int(counted[stream][i]), int(counted[stream][-1])
                zero = np.flatnonzero(present[:, slot] & (vals == 0))
                high = present[:, slot] & (vals > n)
                low = present[:, slot] & (vals < 0) & (-vals > here)
                bad = np.flatnonzero(high | low)
                total += len(zero) + len(bad)
                room = max(0, budget - len(out))
                out += _corner_findings(codes[self.zero_code], locate, i, item, zero, room,
                                        keyword=self.keyword, stream=stream)
                room = max(0, budget - len(out))
                out += _corner_findings(
                    codes[self.code], locate, i, item, bad, room, keyword=self.keyword,
                    value=lambda c, vals=vals: int(vals[c]),
                    what=lambda c, vals=vals, here=here, stream=stream, n=n:
                        f"{stream} {int(vals[c])} relative to the {here} {stream} records defined "
                        "so far" if vals[c] < 0 else f"the file has {n} {stream} records")
        return out, total


@dataclass(frozen=True)
class Corners:
    """An element needs at least its statement's `min_corners` corners (a face 3, a line 2)."""

    keyword: str
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{keyword} has {value} corner(s); it needs at least {least}",
                     "STRUCTURE", self.doc or f"{self.keyword} needs enough corners.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        least = spec.grammar.by_keyword[self.keyword].min_corners
        code = self.codes()[0]
        found = []
        for i, item in _statements(doc, self.keyword):
            sizes = np.asarray(item["sizes"])
            for row in np.flatnonzero(sizes < least)[:budget].tolist():
                found.append(code(keyword=self.keyword, value=int(sizes[row]), least=least,
                                  path=f"/statements/{i}/sizes/{row}", offset=locate(i, row)))
        return _capped(found, budget)


@dataclass(frozen=True)
class CornerForms:
    """All corners of an element share one index form (the spec forbids mixing), and the form
    uses only the element's streams (a point has no vt, a line no vn)."""

    keyword: str
    mixed_code: str
    form_code: str
    doc: str = ""

    def codes(self):
        return [Code(self.mixed_code, E, "{keyword} mixes index forms {forms}", "STRUCTURE",
                     self.doc or "One element's corners must all use one index form."),
                Code(self.form_code, E, "{keyword} corners of the form {form} use a stream "
                     "{keyword} does not have ({streams})", "STRUCTURE",
                     f"{self.keyword} corners may only reference its own streams.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        from modelgram.schemas.obj.forms import FORM_SLOTS
        codes = {c.code: c for c in self.codes()}
        streams = spec.grammar.by_keyword[self.keyword].streams
        found = []
        for i, item in _statements(doc, self.keyword):
            forms = item["forms"] if item.get("form") == "mixed" else (item.get("form"),)
            if item.get("form") == "mixed":
                found.append(codes[self.mixed_code](keyword=self.keyword,
                                                    forms=", ".join(sorted(set(forms))),
                                                    path=f"/statements/{i}", offset=locate(i)))
            for f in sorted(set(forms)):
                if f in FORM_SLOTS and max(FORM_SLOTS[f]) >= len(streams):
                    found.append(codes[self.form_code](keyword=self.keyword, form=f,
                                                       streams="/".join(streams),
                                                       path=f"/statements/{i}", offset=locate(i)))
        return _capped(found, budget)


@dataclass(frozen=True)
class Arity:
    """A numbers statement has one of its allowed counts of numbers (v: 3, 4, 6 or 7)."""

    keyword: str
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{keyword} has {value} numbers; it takes {allowed}",
                     "STRUCTURE", self.doc or f"{self.keyword} takes a fixed count of numbers.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        allowed = spec.grammar.by_keyword[self.keyword].arity
        code = self.codes()[0]
        found = []
        for i, item in _statements(doc, self.keyword):
            n = np.asarray(item["values"]).shape[1] if np.ndim(item["values"]) == 2 else 1
            if n not in allowed:
                found.append(code(keyword=self.keyword, value=n,
                                  allowed=", ".join(map(str, allowed)),
                                  path=f"/statements/{i}/values", offset=locate(i)))
        return _capped(found, budget)


@dataclass(frozen=True)
class FiniteNumbers:
    """Numbers of the `keywords` statements are finite (nan/inf parse, but mean nothing)."""

    keywords: tuple[str, ...]
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{keyword} holds {value}", "FLOAT_FINITE",
                     self.doc or "Vertex data must be finite.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        code = self.codes()[0]
        found, total = [], 0
        for i, item in _statements(doc):
            if item.get("keyword") not in self.keywords or "values" not in item:
                continue
            values = np.asarray(item["values"], np.float64)
            rows, cols = np.nonzero(~np.isfinite(values.reshape(len(values), -1)))
            total += len(rows)
            for r, c in zip(rows[:max(0, budget - len(found))].tolist(), cols.tolist()):
                found.append(code(keyword=item["keyword"], value=float(values[r, c]),
                                  path=f"/statements/{i}/values/{r}/{c}", offset=locate(i, r)))
        return found, total


@dataclass(frozen=True)
class SomeColored:
    """Vertex colours (`v x y z r g b`) on some vertices but not all: readers then invent the
    missing ones (assimp black, ufbx white)."""

    keyword: str
    colored: int             # numbers of a coloured record (6 or more)
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{colored} of {total} {keyword} records have colours; the "
                     "first without is record {first}", "CONSISTENCY",
                     self.doc or "Vertex colours should be on every vertex or none.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        items = [(i, it) for i, it in _statements(doc, self.keyword)]
        widths = [(i, np.shape(it["values"])[1] if np.ndim(it["values"]) == 2 else 1,
                   len(it["values"])) for i, it in items]
        colored = sum(n for _, w, n in widths if w >= self.colored)
        total = sum(n for _, _, n in widths)
        if colored in (0, total):
            return [], 0
        first_item = next(i for i, w, n in widths if w < self.colored and n)
        before = sum(n for i, _, n in widths if i < first_item)
        return [self.codes()[0](keyword=self.keyword, colored=colored, total=total,
                                first=before + 1, path=f"/statements/{first_item}",
                                offset=locate(first_item))], 1


@dataclass(frozen=True)
class Arguments:
    """Each statement's arguments follow its declared syntax (an integer for illum, r g b for
    Kd, options then a file for map_Kd ...)."""

    code: str
    option_code: str = ""
    doc: str = ""

    def codes(self):
        out = [Code(self.code, E, "{problem}", "SYNTAX",
                    self.doc or "A statement's arguments do not follow its syntax.")]
        if self.option_code:
            out.append(Code(self.option_code, W, "{problem}", "SYNTAX",
                            "A texture map option that the format does not define."))
        return out

    def evaluate(self, doc, spec, tiers, locate, budget):
        from modelgram.runtime.lines import Statement, read_args
        codes = {c.code: c for c in self.codes()}
        grammar = spec.grammar
        found = []
        for i, item in _statements(doc):
            stmt = grammar.by_keyword.get(item.get("keyword"))
            if not isinstance(stmt, Statement):
                continue
            _, problems = read_args(grammar, stmt, item.get("args", ""))
            for column, problem in problems:
                name = (self.option_code if self.option_code and "unknown option" in problem
                        else self.code)
                found.append(codes[name](problem=problem, path=f"/statements/{i}/args",
                                         offset=locate.args(i, column)))
        return _capped(found, budget)


@dataclass(frozen=True)
class InSection:
    """Statements that describe a section (a material's Kd) come after the statement that
    opens one (`newmtl`); each section's name is unique."""

    opener: str
    code: str
    duplicate_code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{keyword} before any {opener}: it belongs to no section",
                     "STRUCTURE", self.doc or f"statements must follow a {self.opener}."),
                Code(self.duplicate_code, W, "{opener} {name!r} again (first at statement {first});"
                     " readers keep one of them", "LINKS", f"{self.opener} names must be unique.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        codes = {c.code: c for c in self.codes()}
        found, seen, opened = [], {}, False
        for i, item in _statements(doc):
            keyword = item.get("keyword")
            if keyword == self.opener:
                opened = True
                name = item.get("args", "").strip()
                if name in seen:
                    found.append(codes[self.duplicate_code](
                        opener=self.opener, name=name, first=seen[name],
                        path=f"/statements/{i}", offset=locate(i)))
                seen.setdefault(name, i)
            elif not opened and keyword != spec.grammar.comment:
                found.append(codes[self.code](keyword=keyword, opener=self.opener,
                                              path=f"/statements/{i}", offset=locate(i)))
        return _capped(found, budget)


@dataclass(frozen=True)
class FileReferences:
    """Files a statement names (mtllib's libraries, a material's maps) exist beside the file
    and can be read; checked only when the document was read from a file."""

    keywords: tuple[str, ...]
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{keyword} names {file!r}, which {problem}", "LINKS",
                     self.doc or "Referenced files must exist beside the file.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        from modelgram.schemas.obj.libraries import referenced_files
        code = self.codes()[0]
        found = []
        for i, keyword, name, path in referenced_files(doc, spec.grammar, self.keywords):
            problem = _unreadable(path)
            if problem:
                found.append(code(keyword=keyword, file=name, problem=problem,
                                  path=f"/statements/{i}/args", offset=locate(i)))
        return _capped(found, budget)


def _unreadable(path) -> str:
    if path is None:
        return ""
    try:
        with open(path, "rb") as f:
            f.read(1)
    except FileNotFoundError:
        return "does not exist"
    except IsADirectoryError:
        return "is a directory"
    except OSError as e:
        return f"cannot be read ({e.strerror or e})"
    return ""


@dataclass(frozen=True)
class MaterialReferences:
    """`usemtl` names a material of the libraries `mtllib` loads (checked when they can be
    read); a name no library defines gives the default material in every reader."""

    keyword: str
    library: str
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{keyword} {name!r} names no material of {libraries}",
                     "LINKS", self.doc or "usemtl must name a material of the mtllib files.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        from modelgram.schemas.obj.libraries import library_materials
        names, libraries = library_materials(doc, spec.grammar, self.library)
        if libraries is None:
            return [], 0
        code = self.codes()[0]
        found = []
        for i, item in _statements(doc, self.keyword):
            name = item.get("args", "").strip()
            if name not in names:
                found.append(code(keyword=self.keyword, name=name,
                                  libraries=", ".join(libraries) or "no library",
                                  path=f"/statements/{i}/args", offset=locate(i)))
        return _capped(found, budget)


# ---------------------------------------------------------------------------------------------
# rules over statement trees (runtime/text.py `Statements`: `key values`, nested sections),
# evaluated by the rule itself. A statement is located by its pointer: the text engine's
# locator answers "statements/3/body/0" with its first token, ".../values" + k with its
# k-th value.

def _tree(items, where: str):
    """(pointer, statement, key of the enclosing section or "" for the file) of every
    statement, in file order, without recursion."""
    stack = [(where, items, "")]
    pending: list = []
    while stack or pending:
        if pending:
            path, node, parent = pending.pop()
            yield path, node, parent
            body = node.get("body")
            if isinstance(body, list):
                pending.extend((f"{path}/body/{i}", c, node.get("key", ""))
                               for i, c in reversed(list(enumerate(body))))
            continue
        prefix, nodes, parent = stack.pop()
        pending.extend((f"{prefix}/{i}", c, parent) for i, c in reversed(list(enumerate(nodes))))


def _where(locate, path: str, part: str | None = None, k: int = 0):
    return locate("", None, path[1:] + (f"/{part}" if part else ""), k)


def _at(location) -> str:
    if isinstance(location, tuple):
        return f"line {location[0]}, column {location[1]}"
    return "" if location is None else f"byte {location}"


def _hint(word: str, known) -> str:
    import difflib
    close = difflib.get_close_matches(word, sorted(known), n=1, cutoff=0.75)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _name(spec, node) -> str | None:
    values = node.get("values") or ()
    return spec.grammar.lexer.unquote(values[0]) if values else None


@dataclass(frozen=True)
class Section:
    """What a section of a statement tree may hold: attribute keys and the keys of nested
    sections. An `open` section (an extension point, Ogre's rtshader_system) is not checked
    inside."""

    attributes: frozenset = frozenset()
    sections: frozenset = frozenset()
    open: bool = False


@dataclass(frozen=True)
class Vocabulary:
    """Every attribute is one its section knows, and every section one its parent may hold
    (`sections` by section key, "" for the file; `anywhere`: keys valid in every section)."""

    tree: str
    sections: dict               # section key -> Section
    code: str
    section_code: str
    anywhere: frozenset = frozenset()
    doc: str = ""
    section_doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{section} has no attribute {key!r}{hint}", "VOCABULARY",
                     self.doc or "An attribute its section does not know."),
                Code(self.section_code, W, "{key!r} is not a section {section} can hold{hint}",
                     "VOCABULARY", self.section_doc or "A nested section its parent cannot hold.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        codes = {c.code: c for c in self.codes()}
        found = []
        unchecked: set = set()        # pointers of sections nobody knows: not looked into
        for path, node, parent in _tree(doc.data.get(self.tree, []), f"/{self.tree}"):
            owner = path.rsplit("/body/", 1)[0] if "/body/" in path else None
            if owner in unchecked:
                unchecked.add(path)
                continue
            known = self.sections.get(parent)
            if known is None or known.open:
                unchecked.add(path)
                continue
            key = node.get("key", "")
            where = f"{parent}" if parent else "the file"
            if "body" in node:
                if key not in known.sections:
                    hint = (" (it is an attribute: it takes no { } body)" if key in known.attributes
                            else _hint(key, known.sections))
                    found.append(codes[self.section_code](key=key, section=where, hint=hint, path=path,
                                                          offset=_where(locate, path)))
                if key not in self.sections:
                    unchecked.add(path)
            elif key not in known.attributes and key not in self.anywhere:
                hint = (" (it is a section: it needs a { } body)" if key in known.sections
                        else _hint(key, known.attributes))
                found.append(codes[self.code](key=key, section=where, hint=hint, path=path,
                                              offset=_where(locate, path)))
        return _capped(found, budget)


@dataclass(frozen=True)
class UniqueName:
    """Top-level sections of one namespace (a tuple of keys) have distinct names (their
    first value). Flagged sections (`abstract`) form namespaces of their own."""

    tree: str
    namespaces: tuple
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{key} {name!r} is defined again (first at {first})",
                     "UNIQUE_ID", self.doc or "Two sections of one namespace share a name.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        code = self.codes()[0]
        space = {k: i for i, keys in enumerate(self.namespaces) for k in keys}
        first: dict = {}
        found = []
        for i, node in enumerate(doc.data.get(self.tree, [])):
            key = node.get("key")
            if "body" not in node or key not in space or not node.get("values"):
                continue
            name = _name(spec, node)
            ident = (space[key], tuple(node.get("modifiers", ())), name)
            path = f"/{self.tree}/{i}"
            if ident in first:
                found.append(code(key=key, name=name, first=_at(_where(locate, first[ident], "values")),
                                  path=f"{path}/values/0", offset=_where(locate, path, "values")))
            else:
                first[ident] = path
        return _capped(found, budget)


@dataclass(frozen=True)
class Inherits:
    """Each parent a section names (`key name : parent`) is a top-level section of the file
    or of what it imports (`import <name | *> from <file>`, files beside this one, followed
    recursively). Sections are matched by name whatever their key, as Ogre's
    ScriptCompiler::locateTarget does. Imports are only read when the file was read from
    disk; a parent that may be in an import that could not be read is a warning."""

    tree: str
    import_key: str
    code: str
    unresolved_code: str
    import_code: str
    wildcard: str = "*"
    max_files: int = 64           # imported files read in all (cycles are followed once)
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{key} {name!r} inherits from {parent!r}, defined neither in "
                     "this file nor in what it imports", "LINKS",
                     self.doc or "A parent section that exists nowhere."),
                Code(self.unresolved_code, W, "{key} {name!r} inherits from {parent!r}: not in this "
                     "file; {why}", "LINKS",
                     "A parent section that is not in the file, where an import that may define "
                     "it could not be read."),
                Code(self.import_code, W, "import of {file!r}: {reason}", "LINKS",
                     "An imported file that is not beside the importing one, or cannot be read.")]

    def _imports(self, spec, items):
        """(index, target, file) of each well-formed import statement at the top level."""
        unquote = spec.grammar.lexer.unquote
        for i, node in enumerate(items):
            values = node.get("values") or ()
            if node.get("key") == self.import_key and "body" not in node and len(values) >= 3:
                yield i, unquote(values[0]), unquote(values[-1])

    def _names(self, spec, items, base, seen: set):
        """Top-level section names of `items` and of what they import (read from `base`);
        and whether some import could not be read."""
        from modelgram.runtime.errors import ModelgramError
        names = {_name(spec, n) for n in items if "body" in n and n.get("values")}
        blind = False
        for _, target, file in self._imports(spec, items):
            path = (base / file).resolve() if base is not None else None
            if path is None or not path.is_file() or len(seen) >= self.max_files:
                blind = True
                continue
            if path in seen:
                continue
            seen.add(path)
            try:
                other = spec.parse(path.read_bytes()).data.get(self.tree, [])
            except (ModelgramError, OSError):
                blind = True
                continue
            theirs, unread = self._names(spec, other, path.parent, seen)
            blind |= unread
            names |= theirs if target == self.wildcard else theirs & {target}
        return names, blind

    def evaluate(self, doc, spec, tiers, locate, budget):
        from pathlib import Path
        from modelgram.runtime.errors import ModelgramError
        codes = {c.code: c for c in self.codes()}
        items = doc.data.get(self.tree, [])
        source = doc.meta.get("source")
        base = Path(source).parent if source else None
        found = []
        if base is not None:            # each import's own file, named where it is imported
            for i, target, file in self._imports(spec, items):
                path = f"/{self.tree}/{i}"
                values = items[i]["values"]
                reason = None
                if not (base / file).is_file():
                    reason = f"no such file beside {Path(source).name}"
                else:
                    try:
                        spec.parse((base / file).read_bytes())
                    except (ModelgramError, OSError) as e:
                        reason = f"cannot be read ({getattr(e, 'message', e)})"
                if reason:
                    found.append(codes[self.import_code](
                        file=file, reason=reason, path=f"{path}/values/{len(values) - 1}",
                        offset=_where(locate, path, "values", len(values) - 1)))
        names, blind = self._names(spec, items, base, {Path(source).resolve()} if source else set())
        if base is None and any(True for _ in self._imports(spec, items)):
            why = "this file imports others, which are only read when it is read from disk"
        else:
            why = "an import that may define it could not be read"
        unquote = spec.grammar.lexer.unquote
        for path, node, _ in _tree(items, f"/{self.tree}"):
            for k, parent in enumerate(node.get("parents") or ()):
                name = unquote(parent)
                if name in names:
                    continue
                args = dict(key=node.get("key"), name=_name(spec, node), parent=name,
                            path=f"{path}/parents/{k}", offset=_where(locate, path, "parents", k))
                if blind:
                    found.append(codes[self.unresolved_code](why=why, **args))
                else:
                    found.append(codes[self.code](**args))
        return _capped(found, budget)


@dataclass(frozen=True)
class FileReference:
    """The file that value `value` of each `key` attribute of a `section` names lies beside
    the document's file (checked only for a document read from disk; `$variables` are not
    resolved). Engines look resources up in their own search paths, hence a warning."""

    tree: str
    section: str
    key: str
    code: str
    value: int = 0
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{key} {file!r} is not beside {document}", "LINKS",
                     self.doc or f"A file that `{self.key}` names is missing.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        from pathlib import Path
        source = doc.meta.get("source")
        if not source:
            return [], 0
        base, code = Path(source).parent, self.codes()[0]
        found = []
        for path, node, parent in _tree(doc.data.get(self.tree, []), f"/{self.tree}"):
            values = node.get("values") or ()
            if parent != self.section or node.get("key") != self.key or "body" in node \
                    or len(values) <= self.value:
                continue
            file = spec.grammar.lexer.unquote(values[self.value])
            if file.startswith("$") or (base / file).is_file():
                continue
            found.append(code(key=self.key, file=file, document=Path(source).name,
                              path=f"{path}/values/{self.value}",
                              offset=_where(locate, path, "values", self.value)))
        return _capped(found, budget)


NUMBER, UINT = "a number", "a whole number"      # slots of ValueForms besides word sets
_NUMBER_TOKEN = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _slot_takes(slot, value: str) -> bool:
    if slot == NUMBER:
        return _NUMBER_TOKEN.fullmatch(value) is not None
    if slot == UINT:
        return value.isdigit()
    return value.lower() in slot


@dataclass(frozen=True)
class ValueForms:
    """The values of an attribute read one of its forms (`forms`: (section key, attribute key)
    -> (usage, alternatives), an alternative a tuple of slots: a set of words, NUMBER or
    UINT). A statement with a $variable among its values is not checked (its value is known
    only once substituted)."""

    tree: str
    forms: dict
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, W, "{key} {problem}: it reads {usage!r}", "VALUES",
                     self.doc or "An attribute whose values are none of its forms.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        code = self.codes()[0]
        found = []
        for path, node, parent in _tree(doc.data.get(self.tree, []), f"/{self.tree}"):
            form = self.forms.get((parent, node.get("key")))
            values = list(node.get("values") or ())
            if form is None or "body" in node or any(v.startswith("$") for v in values):
                continue
            usage, alternatives = form
            fitting = [a for a in alternatives if len(a) == len(values)]
            if any(all(_slot_takes(s, v) for s, v in zip(a, values)) for a in fitting):
                continue
            k = 0
            if not fitting:
                counts = sorted({len(a) for a in alternatives})
                problem = f"has {len(values)} value(s), not {' or '.join(map(str, counts))}"
            else:              # the first value no alternative of this length takes
                k = next((j for j in range(len(values))
                          if not any(_slot_takes(a[j], values[j]) for a in fitting)), 0)
                wanted = sorted({w for a in fitting for w in
                                 ([a[k]] if isinstance(a[k], str) else sorted(a[k]))})
                problem = f"value {k + 1} is {values[k]!r}, not {', '.join(wanted)}"
            found.append(code(key=node.get("key"), problem=problem, usage=usage, path=path,
                              offset=_where(locate, path, "values", k) if fitting
                              else _where(locate, path)))     # a count: at the statement
        return _capped(found, budget)


@dataclass(frozen=True)
class Form:
    """Each `key` statement reads exactly `form`: per value a literal word, "$" for a
    variable, or None for any value (Ogre `import <name> from <file>`, `set $var <value>`)."""

    tree: str
    key: str
    form: tuple
    usage: str
    code: str
    doc: str = ""

    def codes(self):
        return [Code(self.code, E, "{key} must read {usage!r}: {problem}", "STRUCTURE",
                     self.doc or "A statement of a fixed form that does not have it.")]

    def evaluate(self, doc, spec, tiers, locate, budget):
        code = self.codes()[0]
        found = []
        for path, node, _ in _tree(doc.data.get(self.tree, []), f"/{self.tree}"):
            if node.get("key") != self.key:
                continue
            values = node.get("values") or ()
            problem = None
            if "body" in node:
                problem = "it takes no { } body"
            elif len(values) != len(self.form):
                problem = f"it has {len(values)} value(s), not {len(self.form)}"
            else:
                for v, want in zip(values, self.form):
                    if want == "$" and not (len(v) > 1 and v.startswith("$")):
                        problem = f"{v!r} is not a $variable"
                    elif want not in (None, "$") and v != want:
                        problem = f"{v!r} where {want!r} belongs"
                    if problem:
                        break
            if problem:
                found.append(code(key=self.key, usage=self.usage, problem=problem, path=path,
                                  offset=_where(locate, path)))
        return _capped(found, budget)
