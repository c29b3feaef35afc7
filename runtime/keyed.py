"""Keyed nodes on the text engine: a nested language of `Key: value, value, ... { children }`
(ASCII FBX), read into the records runtime/nested.py holds for a binary tree, so both
encodings give one node shape: {name, values, children}.

    Name: 1, 2.5, "text", W          values: integers, decimals, quoted strings, bare words
    Name: *3 {                       an array: a count, then one `a:` node of its numbers
        a: 1,2,3
    }
    Name: v, v {                     children in braces; without braces: no child list
        Child: ...
    }
    Name: 1,2,                       a value list goes on after a comma, on later lines too
    ,3,4
    Name: ,                          a comma before the first value is skipped (the FBX
    "value"                          SDK writes embedded media so)

A name is a word or a quoted string followed by the lexer's `:`. A value's type code is
inferred from its spelling (the text has none): an integer `L`, a decimal `D`, a string `S`
(bytes, the grammar's `escapes` undone), a bare word `C` (bytes); an array of integers `i`
(`l` when one is beyond int32), else `d`. The grammar's `typing` then gives the codes the
spelling cannot tell (which integers are 32-bit, which arrays float32). The numbers of an array are one token of the lexer's
`keyed_blocks`, converted by numpy at once.

A value list the lexer read as one token (its `keyed_lists`: `Vertices: 1,2,3,...` over many
lines) is one array tagged LIST (written back as a list of numbers, not as `*N {a: }`).

Lossless: every node keeps the tokens it came from; write copies a node that did not change
(its comments and spacing with it), rewrites an edited node's own line in place and keeps its
children's text where they did not change, and writes new nodes canonically (the FBX SDK's
style: tab indents, `Name:  {` for a node with children and no values).

Findings (the grammar's codes): a bare word longer than one character (ufbx refuses it), a
number in MSVC's spelling of infinity or NaN (`1.#INF`, `-1.#IND`), which reads as that value.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from modelgram.runtime.catalogue import Code
from modelgram.runtime.errors import BuildError
from modelgram.runtime.nested import CHILDREN, NAME, VALUES, map_records
from modelgram.runtime.text import Element, Piece
from modelgram.runtime.textual import INTEGER, NUMBER, align, cut, shortest_decimals

_MSVC = re.compile(r"([-+]?)\d+(?:\.\d*)?#(INF|IND|NAN|QNAN|SNAN)\d*", re.I)
LIST = ","                   # an array value's third item: written as a list of numbers
_INT32 = (-(1 << 31), (1 << 31) - 1)
ARRAY_DTYPES = {"i": np.dtype("<i4"), "l": np.dtype("<i8"), "d": np.dtype("<f8")}


class _Same:
    """An array in a frozen node: equal only to the very array parse made (read-only), so
    comparing never costs a pass over its numbers."""

    __slots__ = ("array",)

    def __init__(self, array):
        self.array = array

    def __eq__(self, other):
        return isinstance(other, _Same) and other.array is self.array

    def __hash__(self):
        return id(self.array)


def _frozen_values(values) -> tuple:
    out = []
    for v in values:
        if isinstance(v, (list, tuple)) and len(v) > 1 and isinstance(v[1], np.ndarray):
            out.append((v[0], _Same(v[1])))
        elif isinstance(v, (list, tuple)):
            out.append(tuple(_key(x) for x in v))
        else:
            out.append(_key(v))
    return tuple(out)


def _key(x):
    """A scalar as a frozen form can hold it (NaN equal to itself, -0.0 apart from 0.0)."""
    if isinstance(x, float):
        return ("float", x.hex())
    return x


@dataclass
class KeyedNodes(Element):
    """The whole file's nodes under data[name] (see the module docstring). `escapes`: the
    string escapes as (written, meant) pairs; `array_key`: the key of the node holding an
    array's numbers; `bare_word`, `nonfinite`: the grammar's codes for those findings."""

    name: str
    heading: tuple[str, str] | None = None    # (pattern, template) of a first comment line
    heading_field: str = "version"            # what its digits say (7.4.0 -> 7400)
    escapes: tuple[tuple[str, str], ...] = ()
    array_key: str = "a"
    bare_word: Code | None = None
    nonfinite: Code | None = None
    # the grammar's typing of what the spelling cannot tell: (parent's name, name, values
    # with the codes inferred from the spelling) -> the values with the codes it means
    typing: Any = None
    # and its spelling of what it typed so: (name, value) -> the value as written (a float
    # array written as the integers of its bits, say), or None
    spelling: Any = None
    single: tuple[str, ...] = ()              # codes of single floats: the fewest digits
    arrays: Any = None                        # array code -> dtype (default ARRAY_DTYPES)
    indent: str = "\t"
    max_depth: int = 32
    before: str = ""

    # -- parse

    def parse(self, p, data, path):
        t = p.tokens
        where = f"{path}/{self.name}"
        self._p, self._t = p, t
        if self.heading:
            m = re.search(self.heading[0], t.text[:int(t.starts[0])] if len(t) else t.text)
            if m:
                data[self.heading_field] = int("".join(m.groups()).ljust(4, "0"))
                p.spans[f"{path}/{self.heading_field}"] = (0, 0, None)
        self._parents = [None]
        items = self._list(f"{where}", 0, None)
        data[self.name] = items
        p.spans[where] = (0, t.pos, None)

    def _list(self, where, depth, opened):
        t = self._t
        n = len(t)
        items = []
        while t.pos < n:
            if t.kinds[t.pos] == "punct" and t.values[t.pos] == "}":
                if opened is None:
                    raise t.error("'}' closes no node", where or "/")
                return items
            items.append(self._node(f"{where}/{len(items)}", depth))
        if opened is not None:
            raise t.error("this '{' is never closed (the file ends first)", where, opened)
        return items

    def _node(self, path, depth):
        t, p = self._t, self._p
        n = len(t)
        first = t.pos
        kind, name = t.kinds[t.pos], t.values[t.pos]
        if kind not in ("word", "string") or t.pos + 1 >= n or t.values[t.pos + 1] != ":":
            raise t.error(f"a node starts with a name and ':', found {cut(name)!r}", path)
        name = name[1:-1] if kind == "string" else name
        t.pos += 2
        values = []
        at_values = t.pos
        if t.pos + 1 < n and t.values[t.pos] == "," and t.kinds[t.pos] == "punct":
            t.pos += 1              # `Content: ,` then the value on the next line (the SDK's)
        listed = t.pos < n and t.kinds[t.pos] == "numbers"   # a list the lexer read at once
        if listed:
            values.append([*_typed(t.blocks[t.pos]), LIST])
            t.pos += 1
        while not listed and t.pos < n and not self._ends_values(t):
            values.append(self._value(f"{path}/{VALUES}/{len(values)}"))
            if t.pos < n and t.values[t.pos] == "," and t.kinds[t.pos] == "punct":
                t.pos += 1
                if t.pos >= n:
                    raise t.error("the file ends after a ','", path)
                continue
            break
        if self.typing is not None:
            values = self.typing(self._parents[-1], name, values)
        p.spans[f"{path}#header"] = (first, t.pos, (name, _frozen_values(values)))
        if values:
            p.spans[f"{path}/{VALUES}"] = (at_values, t.pos, None)
        node = {NAME: name, VALUES: values, CHILDREN: None}
        if t.pos < n and t.kinds[t.pos] == "punct" and t.values[t.pos] == "{":
            if depth + 1 >= self.max_depth:
                raise t.error(f"nodes nest deeper than {self.max_depth} levels", path)
            opened = t.pos
            t.pos += 1
            self._parents.append(name)
            node[CHILDREN] = self._list(f"{path}/{CHILDREN}", depth + 1, opened)
            self._parents.pop()
            p.spans[f"{path}#open"] = (opened, opened + 1, None)
            p.spans[f"{path}#close"] = (t.pos, t.pos + 1, None)
            t.pos += 1
        p.spans[path] = (first, t.pos, _frozen(node))
        return node

    @staticmethod
    def _ends_values(t) -> bool:
        """No value here: a brace, or the next node's name (a word or string and ':')."""
        if t.kinds[t.pos] == "punct":
            return t.values[t.pos] in "{}"
        return t.pos + 1 < len(t) and t.values[t.pos + 1] == ":" and t.kinds[t.pos + 1] == "punct"

    def _value(self, path):
        t = self._t
        kind, token = t.kinds[t.pos], t.values[t.pos]
        at = t.pos
        t.pos += 1
        if kind == "string":
            return ["S", self._unescape(token[1:-1]).encode("latin-1")]
        if kind == "punct" and token == "*":
            return self._array(path, at)
        if kind != "word":
            raise t.error(f"expected a value, found {cut(token)!r}", path, at)
        if INTEGER.fullmatch(token):
            return ["L", int(token)]
        if NUMBER.fullmatch(token):
            return ["D", float(token)]
        m = _MSVC.fullmatch(token)
        if m:
            value = float("nan") if m.group(2).upper() != "INF" else float("inf")
            if self.nonfinite is not None:
                self._finding(self.nonfinite, path, at, token=token, value=repr(-value if m.group(1) == "-" else value))
            return ["D", -value if m.group(1) == "-" else value]
        if len(token) > 1 and self.bare_word is not None:
            self._finding(self.bare_word, path, at, token=cut(token))
        return ["C", token.encode("latin-1")]

    def _finding(self, code, path, at, **args):
        line, col = self._t.line_col(int(self._t.starts[at]))
        self._p.findings.append(code(path=path, line=line, column=col, **args))

    def _array(self, path, star):
        t = self._t
        n = len(t)
        if t.pos >= n or t.kinds[t.pos] != "word" or not INTEGER.fullmatch(t.values[t.pos]):
            raise t.error("expected an element count after '*'", path)
        declared = int(t.values[t.pos])
        t.pos += 1
        for want in ("{", self.array_key, ":"):
            if t.pos >= n or t.values[t.pos] != want:
                raise t.error(f"an array is '*N {{ {self.array_key}: numbers }}': expected {want!r}",
                              path)
            t.pos += 1
        if t.pos < n and t.kinds[t.pos] == "numbers":
            values = t.blocks[t.pos]
            t.pos += 1
        else:                                   # a few numbers, or malformed: token by token
            words = []
            while t.pos < n and t.values[t.pos] != "}":
                if t.kinds[t.pos] == "word":
                    words.append(t.values[t.pos])
                elif t.values[t.pos] != ",":
                    raise t.error(f"unexpected {cut(t.values[t.pos])!r} in an array", path)
                t.pos += 1
            values = _numbers(words, t, path)
        if t.pos >= n or t.values[t.pos] != "}":
            raise t.error("an array's '}' is missing", path)
        t.pos += 1
        if declared != len(values):
            self._p.findings.append(_count_finding(self, path, t, star, declared, len(values)))
        return _typed(values)

    def _unescape(self, text):
        for written, meant in self.escapes:
            text = text.replace(written, meant)
        return text

    # -- write

    def coerce(self, records):
        """Plain data (JSON) as parsed records: arrays as numpy of their code's dtype."""
        dtypes = self.arrays or ARRAY_DTYPES
        return map_records(records or [], lambda node: [
            [v[0], np.asarray(v[1], dtypes[v[0]]), *v[2:]]
            if v[0] in dtypes and not isinstance(v[1], np.ndarray) else v
            for v in node.get(VALUES) or []])

    def write(self, w, data, path):
        where = f"{path}/{self.name}"
        items = data.get(self.name, [])
        if not isinstance(items, list):
            raise BuildError(f"{where[1:]} must be a list of nodes", path=where)
        w.indent = self.indent
        root = w.spans.get(where)
        version = data.get(self.heading_field)
        if self.heading and root is None and version is not None:
            digits = str(int(version)).ljust(4, "0")
            w.pieces.append(Piece(self.heading[1].format(*digits[:3]), "", None))
        self._write_list(w, items, where, where if root else None, 0,
                         top=not (self.heading and root is None and version is not None))

    def _write_list(self, w, items, where, source_where, depth, top=False):
        if depth > self.max_depth:
            raise BuildError(f"nodes nest deeper than {self.max_depth} levels", path=where)
        mine = [_frozen(node, where) for node in items]
        source = []
        if source_where is not None:
            k = 0
            while f"{source_where}/{k}" in w.spans:
                source.append(w.spans[f"{source_where}/{k}"][2])
                k += 1
        pairs = align(mine, source)
        for i, node in enumerate(items):
            j = pairs[i]
            before = "\n" if (i or not top) else ""
            self._write(w, node, mine[i], f"{where}/{i}",
                        None if j is None else f"{source_where}/{j}", depth, before)

    def _write(self, w, node, mine, path, source, depth, before):
        span = w.spans.get(source) if source else None
        if span is not None and span[2] == mine and span[1] > span[0]:
            w.pieces.append(Piece(w.text[int(w.tokens.starts[span[0]]):int(w.tokens.ends[span[1] - 1])],
                                  w.sep(before), (span[0], span[1])))
            return
        old = w.spans.get(f"{source}#header") if source else None
        if old is not None and old[2] == mine[0] and old[1] > old[0]:
            text = w.text[int(w.tokens.starts[old[0]]):int(w.tokens.ends[old[1] - 1])]
        else:
            text = self._render_header(node, path, w.indent * w.depth)
        w.pieces.append(Piece(text, w.sep(before), (old[0], old[1]) if old and old[1] > old[0] else None))
        if node.get(CHILDREN) is None:
            return
        opened = w.spans.get(f"{source}#open") if source else None
        w.pieces.append(Piece("{", " " if node.get(VALUES) or old is None else " ",
                              (opened[0], opened[1]) if opened else None))
        w.depth += 1
        has_source = source is not None and f"{source}#open" in w.spans
        self._write_list(w, node[CHILDREN], f"{path}/{CHILDREN}",
                         f"{source}/{CHILDREN}" if has_source else None, depth + 1)
        w.depth -= 1
        closed = w.spans.get(f"{source}#close") if source else None
        w.pieces.append(Piece("}", w.sep("\n"), (closed[0], closed[1]) if closed else None))

    def _render_header(self, node, path, indent):
        name = node.get(NAME)
        if not isinstance(name, str) or not name:
            raise BuildError(f"{path[1:]}: a node needs a name (text)", path=path)
        if re.search(r"[\s:{},;\"*]", name):
            name = f'"{name}"'
        values = node.get(VALUES) or []
        if self.spelling is not None:
            values = [self.spelling(name, v) or v for v in values]
        values = ", ".join(self._render_value(v, f"{path}/{VALUES}/{k}", indent)
                           for k, v in enumerate(values))
        if node.get(CHILDREN) is not None and not values:
            return f"{name}: "                   # the SDK's `Name:  {`
        return f"{name}: {values}"

    def _render_value(self, value, path, indent):
        try:
            tag, payload = value[0], value[1]
        except (TypeError, IndexError, KeyError):
            raise BuildError(f"{path[1:]}: a value is [type code, value]", path=path) from None
        if isinstance(payload, np.ndarray):
            flat = payload.reshape(-1)
            if tag in self.single and flat.dtype.kind == "f":
                flat = shortest_decimals(flat.astype(np.float32))
            numbers = ",".join(map(_spell, flat.tolist()))
            if len(value) > 2 and value[2] == LIST:
                return numbers
            inner = indent + self.indent
            return f"*{len(flat)} {{\n{inner}{self.array_key}: {numbers}\n{indent}}}"
        if isinstance(payload, (bytes, bytearray)) and tag != "C":
            text = bytes(payload).decode("latin-1")
            for written, meant in reversed(self.escapes):
                text = text.replace(meant, written)
            return f'"{text}"'
        if isinstance(payload, (bytes, bytearray)):
            return bytes(payload).decode("latin-1")
        if isinstance(payload, str):
            return f'"{payload}"'
        if isinstance(payload, (bool, int, np.integer)):
            return str(int(payload))
        if isinstance(payload, (float, np.floating)):
            if tag in self.single:
                return _spell(float(shortest_decimals(np.float32([payload]))[0]))
            return _spell(float(payload))
        raise BuildError(f"{path[1:]}: {type(payload).__name__} is no value of a node", path=path)


def _spell(x) -> str:
    """A number as it reads back with its type: a float always with a point or exponent."""
    return repr(x) if isinstance(x, float) else str(x)


def _frozen(node, path: str = "") -> tuple:
    """(name, values) and the children's frozen forms (None: no child list), iteratively."""
    if not isinstance(node, dict):
        raise BuildError(f"{path[1:]} must be a node (a dict), not {type(node).__name__}", path=path)
    children = node.get(CHILDREN)
    head = (node.get(NAME), _frozen_values(node.get(VALUES) or []))
    if children is None:
        return (head, None)
    return (head, tuple(_frozen(c, f"{path}/{CHILDREN}/{i}") for i, c in enumerate(children)))


def _numbers(words, t, path) -> np.ndarray:
    try:
        if all(INTEGER.fullmatch(w) for w in words):
            return np.array([int(w) for w in words], np.int64)
        return np.array([float(w) for w in words], np.float64)
    except (ValueError, OverflowError):
        bad = next(w for w in words if not NUMBER.fullmatch(w))
        raise t.error(f"{cut(bad)!r} in an array is not a number", path) from None


def _typed(values: np.ndarray) -> list:
    if values.dtype.kind == "f":
        arr = values.astype("<f8", copy=False)
        code = "d"
    elif len(values) and (values.min() < _INT32[0] or values.max() > _INT32[1]):
        arr, code = values.astype("<i8", copy=False), "l"
    else:
        arr, code = values.astype("<i4", copy=False), "i"      # int32 already: no copy
    arr.setflags(write=False)
    return [code, arr]


def _count_finding(element, path, t, at, declared, actual):
    line, col = t.line_col(int(t.starts[at]))
    from modelgram.runtime.catalogue import code as lookup
    return lookup("STRUCT_DERIVED_MISMATCH")(field=path[1:], value=declared, expected=actual,
                                             path=path, line=line, column=col)
