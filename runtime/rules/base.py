"""What every rule is, and what rules share: the context a rule runs in, the cap on the
findings it lists, the sections a rule applies in and the pointers of record elements.

A rule is any object with `codes()` (the catalogue codes it can emit) and `findings(context)`,
which returns the findings it lists (at most `context.budget`) and how many it found in all.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterator, Protocol, runtime_checkable

import numpy as np

from modelgram.runtime.catalogue import Code, Finding

Found = tuple[list[Finding], int]      # the findings listed, and how many there are in all


@dataclass(frozen=True)
class Context:
    """What a rule runs on: the document, its format, the tiers of the selected profile, the
    engine's locator (`locate(...)` gives a finding's offset or line:column), how many
    findings the rule may list and the schema files the user named."""

    doc: Any
    spec: Any
    tiers: frozenset
    locate: Callable
    budget: int
    schemas: tuple = ()     # XSD paths the user gave (an XML rule's official schema)

    def room(self, listed: int) -> int:
        """How many more findings may be listed once `listed` are."""
        return max(0, self.budget - listed)


@runtime_checkable
class Rule(Protocol):
    def codes(self) -> list[Code]: ...

    def findings(self, context: Context) -> Found: ...


def capped(found: list, budget: int) -> Found:
    return found[:budget], len(found)


def code_table(rule) -> dict[str, Code]:
    """The rule's codes by name, worked out once a rule (rules are frozen; validation asks
    for every rule's codes twice a file)."""
    kept = _TABLES.get(id(rule))
    if kept is None or kept[0] is not rule:
        kept = _TABLES[id(rule)] = (rule, {c.code: c for c in rule.codes()})
    return kept[1]


_TABLES: dict[int, tuple[object, dict]] = {}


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


class PerScope:
    """A rule checked in each section its `within` names (a chain path, "" for the file):
    `in_scope(scope, codes, context, budget)` gives one section's findings."""

    def findings(self, context: Context) -> Found:
        codes = code_table(self)
        out, total = [], 0
        for scope in scopes(context.doc, self.within):
            found, n = self.in_scope(scope, codes, context, context.room(len(out)))
            out += found
            total += n
        return out, total


def column(arr: np.ndarray, path: str) -> np.ndarray:
    """The field at `path` ("a/b") of a record array."""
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


def elementwise(code: Code, scope: Scope, block, arr, field, values, bad, locate, budget,
                per_element=None, **args) -> Found:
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
