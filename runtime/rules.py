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
