"""The text engine: one implementation of parse, write and structural checks for every
token-stream grammar in `schemas/` (md5, Ogre .material; ASCII FBX to come). Grammars of one
statement per line (OBJ, MTL) have their own engine, runtime/lines.py.

A text grammar is a tree of declarative elements that reads like the format's spec:
`Keyword("numJoints")`, `Field("version", INT)`, `Count("num_joints", "joints")`,
`Table("verts", "vert", Column("index", INT), Vec("st", 2), ...)`, `Repeat("meshes", ...)`.
Tables (runs of records of one shape: md5 `vert` lines, joints, frame values) are converted
column by column with numpy, never value by value in Python. A nested block language (Ogre
scripts) is one `Statements` element: properties to the end of their line and sections in
braces, to any depth.

Lossless: parse records, for every element, the source text it came from; write emits that
text again for every element whose value is unchanged, and renders the canonical style only
for what was edited (a whole table or repeat when its length changed). Whitespace and
comments between elements are kept as they were. A document built in Python has no source
and is written canonically.

A scene read of a large file (`parse_file_for_scene`) keeps no text: its large keyed blocks
are read a window at a time into their arrays, and only the rest is parsed as a text.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from modelgram.runtime import allocator
from modelgram.runtime.catalogue import code
from modelgram.runtime.document import Document, same_value
from modelgram.runtime.errors import BuildError, ParseError
from modelgram.runtime.textual import (
    DECIMAL, align, cut, format_ten_places, fromstring, read_decimals, read_separated, scaled,
    span_indices, token_bounds,
)

INT, FLOAT, STRING, NAME = "int", "float", "string", "name"


# ---------------------------------------------------------------------------------------------
# lexing

@dataclass(frozen=True)
class Lexer:
    """Token rules of a format: comment markers, the string quote, punctuation characters.

    The defaults are idLexer's (md5). A script language like Ogre's sets: `space` (the only
    whitespace characters; other control bytes are parts of words), `quote_escape` (a quote
    after it does not close the string, and strings may span lines), `quote_in_words` (a
    quote inside a word is a character of it) and `newlines` (Tokens records which tokens
    begin a line, for statements that end at the end of their line) and `number_blocks` (the
    numbers between a pair of braces that hold nothing else are one token, converted by numpy
    at once: md5anim's frames) and `keyed_blocks` (the comma-separated numbers after that key
    in a pair of braces holding nothing else are one token, converted at once: ASCII arrays
    `{ a: 1,2,3 }`) and `keyed_lists` (a list of at least that many comma-separated numbers
    after a name's `:`, nothing else in it, is one token, converted at once: 6.x ASCII FBX's
    `Vertices: 1,2,3,...` over many lines)."""

    line_comment: str | None = "//"
    block_comment: tuple[str, str] | None = ("/*", "*/")
    quote: str = '"'
    punctuation: str = "(){}"
    space: str | None = None             # None: any Unicode whitespace
    quote_escape: str | None = None
    quote_in_words: bool = False
    newlines: bool = False
    number_blocks: bool = False          # a { } holding only numbers is one token (Values)
    keyed_blocks: str | None = None      # a { key: n,n,... } : its numbers are one token
    keyed_lists: int = 0                 # `name: n,n,...`, this many numbers or more: one token

    def _space(self) -> str:
        return "\\s" if self.space is None else "".join(re.escape(c) for c in self.space)

    def _tokens(self) -> tuple[str, str, str]:
        """The regular expressions of a quoted string, a punctuation mark and a word."""
        q, sp = re.escape(self.quote), self._space()
        punct = "".join(re.escape(c) for c in self.punctuation)
        if self.quote_escape:
            e = re.escape(self.quote_escape)
            quoted = f"{q}(?:[^{q}{e}]|{e}+[^{e}])*{q}"      # OgreScriptLexer's QUOTE state
        else:
            quoted = f"{q}[^{q}\\n]*{q}"
        if self.quote_in_words:
            word = f"[^{sp}{punct}{q}][^{sp}{punct}]*"
        else:
            word = f"[^{sp}{punct}{q}]+"
        return quoted, f"[{punct}]", word

    def pattern(self) -> re.Pattern:
        """Two groups, comments and tokens, so that `split` returns gap, comment, token,
        gap, ... at C speed (the group that did not match is None); gaps must be whitespace."""
        comments = []
        if self.line_comment:
            comments.append(re.escape(self.line_comment) + r"[^\n]*")
        if self.block_comment:
            a, b = map(re.escape, self.block_comment)
            comments.append(f"{a}.*?(?:{b}|\\Z)")
        return re.compile(f"({'|'.join(comments) or '(?!)'})|({'|'.join(self._tokens())})", re.S)

    def unquote(self, token: str) -> str:
        """A token's value: a quoted string without its quotes (and, with `quote_escape`,
        an escaped quote as the quote, as OgreScriptLexer keeps it); a word as it is."""
        q = self.quote
        if len(token) < 2 or token[0] != q or token[-1] != q:
            return token
        inner = token[1:-1]
        return inner.replace(self.quote_escape + q, q) if self.quote_escape else inner

    @functools.lru_cache(maxsize=None)
    def single_token(self) -> re.Pattern:
        """What one value may be written as: a word or a quoted string, that is not a comment."""
        quoted, _, word = self._tokens()
        starts = [re.escape(c[0] if isinstance(c, tuple) else c)
                  for c in (self.line_comment, self.block_comment) if c]
        guard = f"(?!{'|'.join(starts)})" if starts else ""
        return re.compile(f"{guard}(?:{quoted}|{word})", re.S)


_BRACED = re.compile(r"\{([^{}]*)\}")
_NUMBER_CHARS = re.compile(r"[-+.0-9eE\s]+", re.ASCII)     # blanks as strtod has them
_BLOCK_MIN = 64         # characters: smaller blocks are cheaper as tokens
_ROWS_MIN = 8           # rows: a shorter run is cheaper as tokens


class _Braces:
    """The contents of every innermost pair of braces, blanks stripped: found once, when a
    block reader first asks, by numpy over the text's character codes."""

    def __init__(self, text: str, raw: bytes | None = None):
        """`raw`: the text's latin-1 bytes, where the caller has them (the file's own)."""
        self.text, self._spans, self._codes = text, None, None
        self.raw = raw

    def codes(self) -> np.ndarray | None:
        """The text's characters as uint8 codes (None past latin-1: the regex path then);
        `raw` is then their bytes."""
        if self._codes is None:
            try:
                if self.raw is None:
                    self.raw = self.text.encode("latin-1")
                self._codes = np.frombuffer(self.raw, np.uint8)
            except UnicodeEncodeError:
                self._codes = False
        return None if self._codes is False else self._codes

    def __iter__(self):
        if self._spans is None:
            self._spans = self._find()
        return iter(self._spans)

    def _find(self) -> list[tuple[int, int]]:
        c = self.codes()
        if c is None:
            spans = []
            for m in _BRACED.finditer(self.text):
                a, z = m.span(1)
                inner = self.text[a:z]
                start, end = a + len(inner) - len(inner.lstrip()), z - len(inner) + len(inner.rstrip())
                spans.append((start, end) if end > start else (a, a))    # only blanks: empty
            return spans
        marks = np.flatnonzero(np.frombuffer(self.raw.translate(_BRACE_MARKS), bool))
        # an innermost pair: an opening brace whose next brace closes
        pair = np.flatnonzero((c[marks[:-1]] == 123) & (c[marks[1:]] == 125))
        a, z = marks[pair] + 1, marks[pair + 1]
        # str.strip's blanks off both ends: step over them, all pairs at once (a few each)
        first, last = a.copy(), z.copy()
        for bound, step in ((first, 1), (last, -1)):
            at = np.flatnonzero(first < last)
            while len(at):
                probe = bound[at] if step == 1 else bound[at] - 1
                blank = _LATIN1_SPACE[c[probe]]
                at = at[blank]
                bound[at] += step
                at = at[first[at] < last[at]]
        empty = first >= last
        a, z = np.where(empty, a, first), np.where(empty, a, last)
        return list(zip(a.tolist(), z.tolist()))

    def clean(self, spans: list[tuple[int, int]], allowed: np.ndarray) -> list[bool] | None:
        """Whether each span holds only characters `allowed` (a 256 bool table); None past
        latin-1."""
        c = self.codes()
        if c is None:
            return None
        table = bytes((~allowed).astype(np.uint8))       # 1 where not allowed
        bad = np.flatnonzero(np.frombuffer(self.raw.translate(table), bool))
        edges = np.searchsorted(bad, np.array(spans, np.int64).reshape(-1, 2))
        return (edges[:, 0] == edges[:, 1]).tolist()


_LATIN1_SPACE = np.array([chr(i).isspace() for i in range(256)])
_BRACE_MARKS = bytes(int(i in b"{}") for i in range(256))      # a translate table: 1 at braces
_NUMBER_TABLE = np.array([bool(re.fullmatch(r"[-+.0-9eE\s]", chr(i), re.ASCII))
                          for i in range(256)])


def _number_blocks(text: str, braces: _Braces) -> list[tuple[int, int, np.ndarray]]:
    """(start, end, values) of the numbers between braces that hold nothing else: all read
    at once as decimals (read_decimals: exact), else block by block by np.fromstring,
    which must give as many values as there are tokens (a malformed one raises or splits in
    two), so that strtod reads each token whole, as float() does."""
    spans = [(a, z) for a, z in braces if z - a >= _BLOCK_MIN]
    clean = braces.clean(spans, _NUMBER_TABLE)
    spans = [(a, z) for k, (a, z) in enumerate(spans)
             if (_NUMBER_CHARS.fullmatch(text, a, z) if clean is None else clean[k])]
    if not spans:
        return []
    region = ("\n" + "\n".join(text[a:z] for a, z in spans) + "\n").encode("latin-1")
    arr = np.frombuffer(region, np.uint8)
    starts, ends = token_bounds(arr)
    lengths = np.array([z - a for a, z in spans])
    first = np.concatenate(([1], 1 + np.cumsum(lengths + 1)[:-1]))    # each block in region
    tokens = np.diff(np.searchsorted(starts, np.append(first, len(region))))
    values = read_decimals(region, arr, starts, ends)
    if values is not None:
        return [(a, z, v) for (a, z), v in zip(spans, np.split(values, np.cumsum(tokens)[:-1]))]
    out = []
    for (a, z), n in zip(spans, tokens.tolist()):
        try:
            values = np.fromstring(text[a:z], np.float64, sep=" ")
        except ValueError:
            continue
        if len(values) == n:
            out.append((a, z, values))
    return out


def _keyed_blocks(text: str, braces: _Braces, key: str) -> list[tuple[int, int, np.ndarray]]:
    """(start, end, values) of the comma-separated numbers after `key:` in braces that hold
    nothing else: int64 when no number has a point or an exponent, else float64, each block
    read at once (`read_separated`), which must give one value per comma-separated item (else
    the block is left to the tokens, to fail or read where they do)."""
    head = re.compile(rf"{re.escape(key)}\s*:\s*")
    raw = braces.raw if braces.codes() is not None else None
    out = []
    for a, z in braces:
        m = head.match(text, a, z)
        if m is None or m.end() >= z:
            continue
        start = m.end()
        if raw is None:
            body = text[start:z]
            if not _NUMBER_CHARS.fullmatch(body.replace(",", " ")):
                continue
            dtype = np.float64 if any(c in body for c in ".eE") else np.int64
            values = fromstring(body.replace(",", " "), dtype)
            if values is not None and len(values) == body.count(",") + 1:
                out.append((start, z, values))
            continue
        floats = any(raw.find(c, start, z) >= 0 for c in (b".", b"e", b"E"))
        values = read_separated(raw, floats, start=start, end=z)
        if values is not None:
            out.append((start, z, values))
    return out


_LIST = re.compile(r":[ \t]*([-+.0-9eE]+(?:[ \t\r\n]*,[ \t\r\n]*[-+.0-9eE]+)*)[ \t\r\n]*")


def _keyed_lists(text: str, least: int, key: str | None,
                 skip=()) -> list[tuple[int, int, np.ndarray]]:
    """(start, end, values) of each list of `least` or more comma-separated numbers after a
    `:` (not the `key:` of a keyed block), nothing else in the list (the next character no
    comma or colon), read as _keyed_blocks reads a block. The spans in `skip` (the keyed
    blocks already read: a 7.x file's arrays, most of its text) are not searched."""
    out = []
    gaps, at = [], 0
    for a, z in sorted(skip):
        gaps.append((at, a))
        at = max(at, z)
    gaps.append((at, len(text)))
    for m in (m for a, z in gaps if z > a for m in _LIST.finditer(text, a, z)):
        body = m.group(1)
        count = body.count(",") + 1
        if count < least or text[m.end():m.end() + 1] in (",", ":") and m.end() < len(text):
            continue
        if key and text[max(0, m.start() - len(key)):m.start()] == key and (
                m.start() == len(key) or not text[m.start() - len(key) - 1].isalnum()):
            continue
        flat = body.replace(",", " ")
        values = fromstring(flat, np.float64 if any(c in body for c in ".eE") else np.int64)
        if values is not None and len(values) == count:
            out.append((m.start(1), m.start(1) + len(body), values))
    return out


@dataclass
class RowBlock:
    """A run of one keyword table's rows read at once: their values and where each row's
    text starts and ends."""

    keyword: str | None         # None: a table without one, all of a pair of braces
    width: int                  # tokens a row has
    values: np.ndarray
    row_starts: np.ndarray
    row_ends: np.ndarray


_INT_TEXT = r"[-+]?\d{1,15}"          # 15 digits: exact through a float64


def _row_text(table: "Table") -> str | None:
    """One row of `table` as a regular expression, exactly the row's tokens (integers of at
    most 15 digits, decimals, parentheses); None for a table with strings."""
    number = {INT: _INT_TEXT, FLOAT: DECIMAL}
    parts = [re.escape(table.keyword)] if table.keyword else []
    for c in table.columns:
        if c.kind not in number:
            return None
        value = number[c.kind]
        if isinstance(c, Vec):
            parts.append(r"\s*\(\s*" + r"\s+".join([value] * c.n) + r"\s*\)")
        else:
            parts.append(r"\s+" + r"\s+".join([value] * getattr(c, "n", 1)))
    row = "".join(parts)
    return row if table.keyword else row[3:]            # no blank before a first column


def _row_pattern(table: "Table") -> re.Pattern | None:
    """A run of `table`'s rows (a comment, a short or a malformed row ends it), from and to
    token boundaries."""
    row = _row_text(table)
    if row is None:
        return None
    return re.compile(f'(?<![^\\s(){{}}"])(?:{row})(?:\\s+(?:{row}))*(?![^\\s(){{}}"])', re.ASCII)


def _row_blocks(text: str, table: "Table", braces: _Braces) -> list[tuple[int, int, RowBlock]]:
    """(start, end, rows) of every run of `table`'s rows (8 or more; of a table without a
    keyword, all of a pair of braces): the keywords and parentheses blanked, the numbers read
    at once, the columns cut from each row's numbers as a token by token read makes them."""
    pattern = _row_pattern(table)
    if pattern is None:
        return []
    out = []
    for a, z, row_starts, row_ends in _row_runs(text, table, pattern, braces):
        if len(row_starts) < _ROWS_MIN:
            continue
        raw = b" " + text[a:z].encode("latin-1")
        if table.keyword:
            raw = raw.replace(table.keyword.encode("latin-1"), b" " * len(table.keyword))
        raw = raw.translate(_PARENS)
        arr = np.frombuffer(raw, np.uint8)
        values = read_decimals(raw, arr, *token_bounds(arr))
        if values is None:
            values = fromstring(raw, np.float64)
        per = sum(getattr(c, "n", 1) for c in table.columns)
        if values is None or len(values) != per * len(row_starts):
            continue
        grid = values.reshape(len(row_starts), per)
        columns, j = {}, 0
        for c in table.columns:
            n = getattr(c, "n", 1)
            cell = grid[:, j:j + n].astype(_dtype(c.kind))
            columns[c.name] = (cell if isinstance(c, (Vec, Several)) else cell[:, 0],
                               (n,) if isinstance(c, (Vec, Several)) else ())
            j += n
        rows = np.zeros(len(row_starts), [(k, v.dtype, shape) for k, (v, shape) in columns.items()])
        for k, (v, _) in columns.items():
            rows[k] = v
        out.append((a, z, RowBlock(table.keyword, table.width, rows, row_starts, row_ends)))
    return out


def _row_runs(text: str, table: "Table", pattern: re.Pattern, braces: _Braces):
    """(start, end, row starts, row ends) of each run of the table's rows."""
    if not table.keyword:          # all between a pair of braces, its rows found one by one
        row = re.compile(_row_text(table), re.ASCII)
        for a, z in braces:
            if z > a and pattern.fullmatch(text, a, z):
                spans = np.array([r.span() for r in row.finditer(text, a, z)], np.int64)
                yield a, z, spans[:, 0], spans[:, 1]
        return
    if not set(table.keyword) - set("0123456789+-.eE"):
        return                     # a keyword that numbers could hold: not found by position
    keyword = table.keyword.encode("latin-1")
    for m in _runs(pattern, text, table.keyword):
        a, z = m.span()
        arr = np.frombuffer(text[a:z].encode("latin-1"), np.uint8)
        # the run holds its keyword only where rows start (numbers have no letter but e)
        hit = np.ones(len(arr) - len(keyword) + 1, bool)
        for k, byte in enumerate(keyword):
            hit &= arr[k:len(arr) - len(keyword) + 1 + k] == byte
        row_starts = np.flatnonzero(hit)
        nonspace = np.flatnonzero(arr > 32)
        # a row ends at its last character before the next row's keyword
        row_ends = np.append(nonspace[np.searchsorted(nonspace, row_starts[1:]) - 1] + 1, len(arr))
        yield a, z, row_starts + a, row_ends + a


_PARENS = bytes.maketrans(b"()", b"  ")


def _runs(pattern: re.Pattern, text: str, keyword: str):
    """The pattern's matches, tried only where the keyword stands (str.find, not the regex,
    walks the text between them)."""
    at = text.find(keyword)
    while at >= 0:
        m = pattern.match(text, at)
        if m is None:
            at = text.find(keyword, at + 1)
            continue
        yield m
        at = text.find(keyword, m.end())


class Tokens:
    """The token stream of a text, with source offsets; line:column computed on demand."""

    def __init__(self, text: str, lexer: Lexer, file: str | None = None, blocks: bool = True,
                 tables: tuple = (), raw: bytes | None = None):
        """`raw`: the text's latin-1 bytes where the caller has them (saves encoding it)."""
        self.text, self.file = text, file
        self._line_starts = None
        self.blocks: dict[int, np.ndarray] = {}      # token index -> the numbers it stands for
        self.rows: dict[int, RowBlock] = {}         # token index -> the table rows it stands for
        braces = _Braces(text, raw)
        found = _number_blocks(text, braces) if blocks and lexer.number_blocks else []
        if blocks and lexer.keyed_blocks:
            found += _keyed_blocks(text, braces, lexer.keyed_blocks)
        if blocks and lexer.keyed_lists:
            found += _keyed_lists(text, lexer.keyed_lists, lexer.keyed_blocks,
                                  [(a, z) for a, z, _ in found])
        found += [(a, z, rows) for table in (tables if blocks else ())
                  for a, z, rows in _row_blocks(text, table, braces)]
        found = sorted({f[0]: f for f in reversed(found)}.values(), key=lambda f: f[0])
        self._lex(text, lexer, found)      # (two tables of one layout find the same braces)
        # a run of rows is a whole table or nothing: next to a row the run refused (a malformed
        # one), its rows are read as tokens, to fail where a token by token read fails
        partial = {i for i, rows in self.rows.items()
                   if rows.keyword in self.values[max(0, i - rows.width):i]
                   or (i + 1 < len(self.values) and self.values[i + 1] == rows.keyword)}
        if partial:
            self.blocks, self.rows = {}, {}
            self._lex(text, lexer, [f for f in found if not (
                isinstance(f[2], RowBlock) and int(np.searchsorted(
                    self.starts, f[0])) in partial)])

    def _lex(self, text: str, lexer: Lexer, found: list):
        file = self.file
        if found:           # each block's numbers become one word, "~", its length restored after
            parts, at = [], 0
            for a, z, _ in found:
                parts += [text[at:a], "~"]
                at = z
            lexed = "".join(parts + [text[at:]])
        else:
            lexed = text
        pieces = np.array(lexer.pattern().split(lexed), dtype=object)
        absent = pieces == None                      # noqa: E711 (elementwise)
        pieces[absent] = ""
        lengths = np.fromiter(map(len, pieces), np.int64, len(pieces))
        if found:
            shrunk = np.array([z - a - 1 for a, z, _ in found], np.int64)
            lexed_at = np.array([a for a, _, _ in found], np.int64) - np.concatenate(
                [[0], np.cumsum(shrunk)[:-1]])
            token_at = (np.cumsum(lengths) - lengths)[2::3]
            k = np.minimum(np.searchsorted(token_at, lexed_at), max(len(token_at) - 1, 0))
            alone = (token_at[k] == lexed_at) & (pieces[2::3][k] == "~") if len(token_at) \
                else np.zeros(len(found), bool)
            if not alone.all():         # a block inside a comment, a string or a longer word
                self._lex(text, lexer, [f for f, ok in zip(found, alone.tolist()) if ok])
                return
            lengths[3 * k + 2] += shrunk
        offsets = np.concatenate([[0], np.cumsum(lengths)])
        gaps = pieces[0::3]
        space = None if lexer.space is None else re.compile(f"[^{lexer._space()}]")
        joined = "".join(gaps)
        if joined and (not joined.isspace() if space is None else space.search(joined)):
            for i, gap in enumerate(gaps):          # only to name the bad character
                bad = (gap and not gap.isspace()) if space is None else space.search(gap)
                if bad:
                    at = int(offsets[3 * i]) + (len(gap) - len(gap.lstrip()) if space is None
                                                else bad.start())
                    line, col = self.line_col(at)
                    what = ("a quoted string that is never closed" if text[at] == lexer.quote
                            else f"unexpected character {text[at]!r}")
                    raise ParseError(what, line=line, column=col, offset=at, file=file)
        present = ~absent[2::3]
        self.breaks = None
        if lexer.newlines:              # a line break before token k: in a gap since token k-1
            broken = np.fromiter(("\n" in g or "\r" in g for g in gaps), bool, len(gaps))
            seen = np.cumsum(broken)
            at = np.flatnonzero(present)             # match index of each token
            since = seen[at] - np.concatenate([[0], seen[at[:-1]]]) if len(at) else seen[:0]
            self.breaks = (since > 0).tolist()      # read token by token: a list is faster
        values = pieces[2::3][present].tolist()
        starts = offsets[2::3][present]
        quote, punct = lexer.quote, lexer.punctuation
        self.kinds = ["string" if v[0] == quote else "punct" if v in punct else "word"
                      for v in values]
        self.values = values
        self.starts = np.append(starts, len(text))
        self.ends = np.append(starts + lengths[2::3][present], len(text))
        self.pos = 0
        if found:
            at = np.searchsorted(self.starts, [a for a, _, _ in found])
            # a block inside a comment or a quoted string (one never closed) is not a token:
            # the text is lexed again with it as it is
            whole = (self.starts[at] == [a for a, _, _ in found]) & (
                self.ends[at] == [z for _, z, _ in found])
            if not whole.all():
                self._lex(text, lexer, [f for f, ok in zip(found, whole.tolist()) if ok])
                return
            for i, (_, _, content) in zip(at.tolist(), found):
                if isinstance(content, RowBlock):
                    self.rows[i] = content
                    self.kinds[i] = "rows"
                else:
                    self.blocks[i] = content
                    self.kinds[i] = "numbers"

    def offset_of(self, i: int, inner: int = 0) -> int:
        """Where token i starts; in a number block, where its inner-th number starts."""
        start = int(self.starts[min(i, len(self.values))])
        if i in self.blocks and inner:
            words = list(re.finditer(r"\S+", self.text[start:int(self.ends[i])]))
            return start + words[min(inner, len(words) - 1)].start()
        return start

    def __len__(self):
        return len(self.values)

    def line_col(self, offset: int) -> tuple[int, int]:
        if self._line_starts is None:
            self._line_starts = np.flatnonzero(np.frombuffer(self.text.encode("utf-32-le"),
                                                             np.uint32) == 10) + 1
        line = int(np.searchsorted(self._line_starts, offset, side="right"))
        start = int(self._line_starts[line - 1]) if line else 0
        return line + 1, offset - start + 1

    def peek(self, k: int = 0) -> str | None:
        i = self.pos + k
        return self.values[i] if i < len(self.values) else None

    def error(self, message: str, path: str, at: int | None = None) -> ParseError:
        offset = int(self.starts[min(self.pos if at is None else at, len(self.values))])
        line, col = self.line_col(offset)
        return ParseError(message, path=path, line=line, column=col, offset=offset, file=self.file)

    def take(self, path: str, expected: str) -> str:
        if self.pos >= len(self.values):
            raise self.error(f"expected {expected}, the file ends", path)
        self.pos += 1
        return self.values[self.pos - 1]


# ---------------------------------------------------------------------------------------------
# values

def parse_number(token: str, kind: str, tokens: Tokens, path: str, at: int):
    try:
        if kind == INT:
            return int(token)
        return float(token)
    except ValueError:
        raise tokens.error(f"expected {'an integer' if kind == INT else 'a number'}, "
                           f"found {cut(token)!r}", path, at) from None


def render(value, kind: str) -> str:
    if kind == STRING:
        return f'"{value}"'
    if kind == INT:
        return str(int(value))
    if kind == FLOAT:
        return format_ten_places(float(value))
    return str(value)


# ---------------------------------------------------------------------------------------------
# parse state and output pieces

class _Parse:
    def __init__(self, tokens: Tokens):
        self.tokens = tokens
        self.spans: dict[str, tuple[int, int, Any]] = {}   # path -> (first token, end token, value)
        self.findings: list = []
        self.cells: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # table path -> rows' text starts, ends


@dataclass
class Piece:
    text: str
    before: str                      # the canonical separator before it
    source: tuple[int, int] | None   # token range it was copied from
    gap: str | None = None           # the source's text before it, where no token range says


class _Writer:
    def __init__(self, doc_meta: dict, text: str | None, tokens: Tokens | None):
        self.spans = doc_meta.get("spans", {}) if text is not None else {}
        self.rows = doc_meta.get("cells", {}) if text is not None else {}
        self.text, self.tokens = text, tokens
        self.pieces: list[Piece] = []
        self.depth = 0
        self.indent = "\t"              # per nesting level, in canonical text

    def sep(self, before: str) -> str:
        """Indent after the last newline only: blank lines stay empty."""
        return before + self.indent * self.depth if before.endswith("\n") else before

    def emit(self, text: str, before: str):
        self.pieces.append(Piece(text, self.sep(before), None))

    def reuse(self, path: str, value, before: str) -> bool:
        """Copy the source text of `path` when its value is what was parsed."""
        span = self.spans.get(path)
        if span is None or not same_value(span[2], value):
            return False
        first, end = span[0], span[1]
        if end <= first:
            return False
        text = self.text[int(self.tokens.starts[first]):int(self.tokens.ends[end - 1])]
        self.pieces.append(Piece(text, self.sep(before), (first, end)))
        return True

    def result(self) -> str:
        """The pieces joined. Before a piece copied from the source, the source's own gap
        before it (whitespace and comments only: no token lies in a gap, so nothing deleted
        comes back); before a new piece, the canonical separator. A piece whose `source` is
        set but whose text is new replaces those tokens in place (an edited statement keeps
        the comments around it)."""
        if self.text is not None and not self.pieces and not len(self.tokens):
            return self.text                     # nothing but whitespace and comments
        out = []
        prev = None
        for i, piece in enumerate(self.pieces):
            if i == 0 and piece.source:         # what precedes the first token of the source
                out.append(self.text[:int(self.tokens.starts[0])])
            elif i and piece.gap is not None:
                out.append(piece.gap)
            elif i and piece.source and piece.source[0] > 0:
                # the source's gap before this piece: its comments belong to it
                out.append(self.text[int(self.tokens.ends[piece.source[0] - 1]):
                                     int(self.tokens.starts[piece.source[0]])])
            elif i:
                out.append(piece.before)
            out.append(piece.text)
            prev = piece
        if prev is not None and prev.source:    # what follows the last token of the source
            out.append(self.text[int(self.tokens.ends[len(self.tokens) - 1]):])
        elif out:
            out.append("\n")
        return "".join(out)


# ---------------------------------------------------------------------------------------------
# grammar vocabulary

class Element:
    before = " "

    def starts_with(self) -> str | None:
        return None

    def parse(self, p: _Parse, data: dict, path: str) -> None:
        raise NotImplementedError

    def write(self, w: _Writer, data: dict, path: str) -> None:
        raise NotImplementedError

    def derived(self) -> set[str]:
        return set()


@dataclass
class Keyword(Element):
    text: str
    before: str = "\n"

    def starts_with(self):
        return self.text

    def key(self, path: str) -> str:
        return f"{path}#{id(self)}"      # a literal has no value: its span is keyed by element

    def parse(self, p, data, path):
        t = p.tokens
        got = t.take(path, repr(self.text))
        if got != self.text:
            raise t.error(f"expected {self.text!r}, found {cut(got)!r}", path or "/", t.pos - 1)
        p.spans[self.key(path)] = (t.pos - 1, t.pos, None)

    def write(self, w, data, path):
        if not w.reuse(self.key(path), None, self.before):
            w.emit(self.text, self.before)


@dataclass
class Punct(Keyword):
    before: str = " "

    def write(self, w, data, path):
        if self.text == "}":
            w.depth -= 1
        super().write(w, data, path)
        if self.text == "{":
            w.depth += 1


def _read_value(p: _Parse, kind: str, path: str):
    t = p.tokens
    at = t.pos
    token = t.take(path, f"a {kind}")
    if kind == STRING:
        if t.kinds[at] != "string":
            raise t.error(f"expected a quoted string, found {cut(token)!r}", path, at)
        return token[1:-1]
    if kind == NAME:
        return token
    return parse_number(token, kind, t, path, at)


@dataclass
class Field(Element):
    name: str
    kind: str
    expect: Any = None           # the one correct value (a version), reported when it differs
    before: str = " "

    def parse(self, p, data, path):
        at = p.tokens.pos
        value = _read_value(p, self.kind, f"{path}/{self.name}")
        data[self.name] = value
        p.spans[f"{path}/{self.name}"] = (at, p.tokens.pos, value)
        if self.expect is not None and value != self.expect:
            line, col = p.tokens.line_col(int(p.tokens.starts[at]))
            p.findings.append(code("STRUCT_CONST_MISMATCH")(
                field=f"{path}/{self.name}"[1:], value=value, expected=self.expect,
                path=f"{path}/{self.name}", line=line, column=col))

    def write(self, w, data, path):
        value = data.get(self.name, self.expect)
        if value is None:
            raise BuildError(f"{(path + '/' + self.name)[1:]} is missing", path=f"{path}/{self.name}")
        if not w.reuse(f"{path}/{self.name}", value, self.before):
            w.emit(render(value, self.kind), self.before)


@dataclass
class Count(Element):
    """A declared count, derived on write from the length of `of` (a sibling table or repeat).
    The declared value is kept for validation (it may lie)."""

    name: str
    of: str
    before: str = " "

    def derived(self):
        return {self.name}

    def parse(self, p, data, path):
        at = p.tokens.pos
        value = _read_value(p, INT, f"{path}/{self.name}")
        if value < 0:
            raise p.tokens.error(f"{self.name} is {value}, a count cannot be negative",
                                 f"{path}/{self.name}", at)
        data[self.name] = value
        p.spans[f"{path}/{self.name}"] = (at, p.tokens.pos, value)

    def write(self, w, data, path):
        value = len(data.get(self.of, ()))
        where = f"{path}/{self.name}"
        span = w.spans.get(where)
        # a count that lied when parsed is copied as it was while its records are untouched
        if span is not None and w.spans.get(where + "#records") == value:
            if w.reuse(where, span[2], self.before):
                return
        if not w.reuse(where, value, self.before):
            w.emit(str(value), self.before)


@dataclass(init=False)
class IfPresent(Element):
    """Elements present only when the next token is their first keyword; written when the
    data has the key `present`."""

    elements: tuple
    present: str

    def __init__(self, *elements, present: str):
        self.elements, self.present = tuple(elements), present

    def starts_with(self):
        return self.elements[0].starts_with()

    def parse(self, p, data, path):
        if p.tokens.peek() == self.starts_with():
            for e in self.elements:
                e.parse(p, data, path)

    def write(self, w, data, path):
        if data.get(self.present) is not None:
            for e in self.elements:
                e.write(w, data, path)


@dataclass
class Column:
    name: str
    kind: str

    width = 1


@dataclass
class Vec:
    """A parenthesised vector `( a b c )`."""

    name: str
    n: int
    kind: str = FLOAT

    @property
    def width(self):
        return self.n + 2


@dataclass
class Several:
    """`n` values of one kind in a row, without parentheses (md5 `tri 0 0 2 1`)."""

    name: str
    n: int
    kind: str = INT

    @property
    def width(self):
        return self.n


def _dtype(kind: str, values=None):
    if kind == INT:
        return np.dtype(np.int64)
    if kind == FLOAT:
        return np.dtype(np.float64)
    longest = max((len(v) for v in values), default=1) if values is not None else 1
    return np.dtype(f"U{max(longest, 1)}")


@dataclass
class Table(Element):
    """Rows of one shape, each starting with `keyword` (md5 `vert ...`) or, with no keyword,
    running up to the closing brace (md5 joints). Parsed column by column with numpy."""

    name: str
    keyword: str | None
    columns: tuple
    before: str = "\n"

    def starts_with(self):
        return self.keyword

    @property
    def width(self) -> int:
        return (1 if self.keyword else 0) + sum(c.width for c in self.columns)

    def parse(self, p, data, path):
        t, w = p.tokens, self.width
        where = f"{path}/{self.name}"
        start = pos = t.pos
        parts = []                   # (rows, row starts, row ends): token runs and row blocks
        if self.keyword:
            while pos < len(t):
                block = t.rows.get(pos)
                if block is not None and block.keyword == self.keyword:
                    parts.append((block.values, block.row_starts, block.row_ends))
                    pos += 1
                    continue
                n = 0
                while pos + n * w < len(t) and t.values[pos + n * w] == self.keyword:
                    n += 1
                if not n:
                    break
                parts.append(self._from_tokens(t, pos, n, where, sum(len(q[0]) for q in parts)))
                pos += n * w
        elif (block := t.rows.get(start)) is not None and block.keyword is None and \
                t.values[start + 1:start + 2] == ["}"] and (rows := self._as_mine(block.values)) is not None:
            parts.append((rows, block.row_starts, block.row_ends))
            pos = start + 1
        else:
            try:
                end = t.values.index("}", start)
            except ValueError:
                raise t.error(f"{self.name}: no closing '}}'", where, len(t)) from None
            n, rest = divmod(end - start, w)
            if rest:
                n += 1        # a short row: the structure check below names it
            parts.append(self._from_tokens(t, start, n, where, 0))
            pos = start + n * w
        if parts:
            out = np.concatenate([q[0] for q in parts]) if len(parts) > 1 else parts[0][0]
        else:
            out = self._from_tokens(t, start, 0, where, 0)[0]
        t.pos = pos
        data[self.name] = out
        p.spans[where] = (start, t.pos, out.copy())
        p.cells[where] = tuple(np.concatenate([q[k] for q in parts]) if parts
                               else np.zeros(0, np.int64) for k in (1, 2))

    def _as_mine(self, rows: np.ndarray) -> np.ndarray | None:
        """A row block found for a table of this one's layout, with this table's column names
        (bounds and baseframe look alike); None when the layout differs."""
        if len(rows.dtype.names) != len(self.columns):
            return None
        mine = np.dtype([(c.name, rows.dtype[i]) for i, c in enumerate(self.columns)])
        if [np.dtype((_dtype(c.kind), (c.n,) if isinstance(c, (Vec, Several)) else ()))
                for c in self.columns] != [rows.dtype[i] for i in range(len(self.columns))]:
            return None
        out = np.empty(len(rows), mine)
        for name, c in zip(rows.dtype.names, self.columns):
            out[c.name] = rows[name]
        return out

    def _from_tokens(self, t, start, n, where, row0):
        """n rows from token `start`: (rows, row starts, row ends); `row0` rows come before."""
        w = self.width
        if start + n * w > len(t):
            raise t.error(f"{self.name}: row {row0 + n - 1} is cut short by the end of the file",
                          f"{where}/{row0 + n - 1}", len(t))
        cells = np.array(t.values[start:start + n * w], dtype=object).reshape(n, w)
        kinds = np.array(t.kinds[start:start + n * w], dtype=object).reshape(n, w)
        j = 1 if self.keyword else 0
        columns = {}
        for c in self.columns:
            if isinstance(c, Vec):
                self._expect(t, cells, j, "(", where, start, row0)
                self._expect(t, cells, j + c.n + 1, ")", where, start, row0)
                raw = cells[:, j + 1:j + 1 + c.n]
                columns[c.name] = (self._convert(t, raw, c.kind, kinds[:, j + 1:j + 1 + c.n],
                                                 where, start, j + 1, row0), (c.n,))
            elif isinstance(c, Several):
                raw = cells[:, j:j + c.n]
                columns[c.name] = (self._convert(t, raw, c.kind, kinds[:, j:j + c.n], where,
                                                 start, j, row0), (c.n,))
            else:
                columns[c.name] = (self._convert(t, cells[:, j:j + 1], c.kind, kinds[:, j:j + 1],
                                                 where, start, j, row0)[:, 0], ())
            j += c.width
        dtype = np.dtype([(name, arr.dtype, shape) for name, (arr, shape) in columns.items()])
        out = np.zeros(n, dtype)
        for name, (arr, _) in columns.items():
            out[name] = arr
        return out, t.starts[start:start + n * w:w], t.ends[start + w - 1:start + n * w:w]

    def _expect(self, t, cells, j, text, where, start, row0=0):
        bad = np.flatnonzero(cells[:, j] != text)
        if len(bad):
            r = int(bad[0])
            raise t.error(f"{self.name} row {row0 + r}: expected {text!r}, found "
                          f"{cut(cells[r, j])!r}", f"{where}/{row0 + r}", start + r * self.width + j)

    def _convert(self, t, raw, kind, kinds, where, start, j, row0=0):
        if kind == STRING:
            bad = np.argwhere(kinds != "string")
            if len(bad):
                r, c = map(int, bad[0])
                raise t.error(f"{self.name} row {row0 + r}: expected a quoted string, found "
                              f"{cut(raw[r, c])!r}", f"{where}/{row0 + r}", start + r * self.width + j + c)
            flat = [s[1:-1] for s in raw.ravel()]
            return np.array(flat, _dtype(STRING, flat)).reshape(raw.shape)
        try:
            return raw.astype(_dtype(kind))
        except (ValueError, TypeError, OverflowError):
            for (r, c), token in np.ndenumerate(raw):     # only to name the bad token
                try:
                    value = parse_number(token, kind, t, where, 0)
                except ParseError:
                    raise t.error(f"{self.name} row {row0 + r}: expected "
                                  f"{'an integer' if kind == INT else 'a number'}, found {cut(token)!r}",
                                  f"{where}/{row0 + r}", start + r * self.width + j + c) from None
                if kind == INT and not -2**63 <= value < 2**63:      # numpy's OverflowError
                    raise t.error(f"{self.name} row {row0 + r}: {cut(token)} is out of the 64-bit "
                                  "integer range", f"{where}/{row0 + r}", start + r * self.width + j + c)
            raise

    def write(self, w, data, path):
        where = f"{path}/{self.name}"
        rows = data.get(self.name)
        if rows is None:
            rows = np.zeros(0, [(c.name, _dtype(c.kind)) for c in self.columns])
        if w.reuse(where, rows, self.before):
            return
        span = w.spans.get(where)
        unchanged = np.zeros(len(rows), bool)
        if span is not None and len(span[2]) == len(rows) and span[2].dtype == rows.dtype:
            unchanged = rows == span[2]          # row by row: edits touch only their rows
        if unchanged.any():          # where each row's text starts and ends in the source
            row_starts, row_ends = w.rows[where]
            before_table = int(w.tokens.ends[span[0] - 1]) if span[0] else 0
        for r in range(len(rows)):
            if unchanged[r]:
                a, z = int(row_starts[r]), int(row_ends[r])
                gap = w.text[int(row_ends[r - 1]) if r else before_table:a]
                w.pieces.append(Piece(w.text[a:z], w.sep(self.before), (span[0], span[1]), gap))
                continue
            parts = [self.keyword] if self.keyword else []
            for c in self.columns:
                v = rows[c.name][r]
                if isinstance(c, Vec):
                    parts.append("( " + " ".join(render(x, c.kind) for x in v) + " )")
                elif isinstance(c, Several):
                    parts.append(" ".join(render(x, c.kind) for x in v))
                else:
                    parts.append(render(v, c.kind))
            w.emit(" ".join(parts), self.before)


@dataclass
class Values(Element):
    """Numbers up to the closing brace (an md5anim frame), as one numpy array."""

    name: str
    kind: str = FLOAT
    per_line: int = 6
    before: str = "\n"

    def parse(self, p, data, path):
        t = p.tokens
        where = f"{path}/{self.name}"
        start = t.pos
        try:
            end = t.values.index("}", start)
        except ValueError:
            raise t.error(f"{self.name}: no closing '}}'", where, len(t)) from None
        if end == start + 1 and start in t.blocks and self.kind == FLOAT:
            arr = t.blocks[start]               # read by the lexer, with numpy
        else:
            raw = np.array(t.values[start:end], dtype=object)
            try:
                arr = raw.astype(_dtype(self.kind))
            except (ValueError, TypeError):
                for i, token in enumerate(raw):
                    parse_number(token, self.kind, t, f"{where}/{i}", start + i)
                raise
        t.pos = end
        data[self.name] = arr
        p.spans[where] = (start, end, arr.copy())

    def write(self, w, data, path):
        values = np.asarray(data.get(self.name, ()))
        if w.reuse(f"{path}/{self.name}", values, self.before):
            return
        for a in range(0, len(values), self.per_line):
            w.emit(" ".join(render(v, self.kind) for v in values[a:a + self.per_line]), self.before)


@dataclass
class Repeat(Element):
    """Records of `elements` while the next token is their first keyword."""

    name: str
    elements: tuple

    def starts_with(self):
        return self.elements[0].starts_with()

    def derived(self):
        return set().union(*(e.derived() for e in self.elements))

    def parse(self, p, data, path):
        items = []
        first = self.starts_with()
        while p.tokens.peek() == first:
            item: dict = {}
            for e in self.elements:
                e.parse(p, item, f"{path}/{self.name}/{len(items)}")
            items.append(item)
        data[self.name] = items

    def write(self, w, data, path):
        for i, item in enumerate(data.get(self.name, [])):
            for e in self.elements:
                e.write(w, item, f"{path}/{self.name}/{i}")


@dataclass
class Statements(Element):
    """A nested block language (Ogre scripts; ASCII FBX's `Key: values { ... }` next): the
    statements up to the end of the file, each one of

        key values...                          a property, up to the end of its line
        key values... [: parents...] {         an object (section): the brace may open on
            statements                         the same line or a later one, as Ogre's
        }                                      ScriptParser allows

    `modifiers` are words that may precede a key and flag its statement (Ogre `abstract`).
    A statement is a dict: {"key", "values"} plus "parents" (after `inherit`), "body" (the
    statements of an object) and "modifiers" when present. Keys, values and parents are the
    tokens as written (a quoted value keeps its quotes: `"my file"` and `$var` differ in
    meaning), so a parsed file writes back exactly; views unquote. A statement that did not
    change is copied from the source with its comments; an edited one is rewritten in place;
    a new one is written canonically: one statement a line, `indent` per level, the brace of
    an object on a line of its own when `brace_own_line` (Ogre's MaterialSerializer), a blank
    line between top-level objects. The lexer must say `newlines=True`."""

    name: str
    inherit: str | None = ":"
    modifiers: tuple[str, ...] = ()
    indent: str = "\t"
    brace_own_line: bool = True
    max_depth: int = 64          # deeper nesting is refused: no runaway recursion later
    before: str = "\n"

    # -- parse

    def parse(self, p, data, path):
        t = p.tokens
        if t.breaks is None:
            raise TypeError("Statements needs a Lexer(newlines=True)")
        where = f"{path}/{self.name}"
        items, frozen = self._body(p, where, 0, None)
        data[self.name] = items
        p.spans[where] = (0, t.pos, frozen)

    def _body(self, p, where, depth, opened):
        t = p.tokens
        n = len(t)
        items, frozen = [], []
        while t.pos < n:
            value, kind = t.values[t.pos], t.kinds[t.pos]
            if kind == "punct" and value == "}":
                if opened is None:
                    raise t.error("'}' closes no section", where or "/")
                return items, tuple(frozen)
            if kind != "word":
                raise t.error(f"a statement starts with a name, found {cut(value)!r}", where or "/")
            node, f = self._statement(p, f"{where}/{len(items)}", depth)
            items.append(node)
            frozen.append(f)
        if opened is not None:
            raise t.error("this '{' is never closed (the file ends first)", where, opened)
        return items, tuple(frozen)

    def _line(self, t, n):
        """Tokens up to the end of the line or a punctuation mark."""
        start = t.pos
        while t.pos < n and not t.breaks[t.pos] and t.kinds[t.pos] != "punct":
            t.pos += 1
        return t.values[start:t.pos]

    def _statement(self, p, path, depth):
        t = p.tokens
        n = len(t)
        first = t.pos
        modifiers = []
        while (t.values[t.pos] in self.modifiers and t.pos + 1 < n and not t.breaks[t.pos + 1]
               and t.kinds[t.pos + 1] == "word"):
            modifiers.append(t.values[t.pos])
            t.pos += 1
        key = t.values[t.pos]
        t.pos += 1
        at_values = t.pos
        values = self._line(t, n)
        node = {"modifiers": modifiers} if modifiers else {}
        node["key"], node["values"] = key, values
        if values:
            p.spans[f"{path}/values"] = (at_values, t.pos, None)
        parents = None
        if (self.inherit and t.pos < n and not t.breaks[t.pos] and t.kinds[t.pos] == "punct"
                and t.values[t.pos] == self.inherit):
            mark = t.pos
            t.pos += 1
            if t.pos >= n or t.kinds[t.pos] == "punct":     # the first may be on a later line
                raise t.error(f"expected a parent name after {self.inherit!r}", path, mark)
            at_parents = t.pos
            t.pos += 1
            parents = [t.values[at_parents], *self._line(t, n)]
            node["parents"] = parents
            p.spans[f"{path}/parents"] = (at_parents, t.pos, None)
        head = (tuple(modifiers), key, tuple(values), None if parents is None else tuple(parents))
        p.spans[f"{path}#header"] = (first, t.pos, head)
        body = None
        if t.pos < n and t.kinds[t.pos] == "punct" and t.values[t.pos] == "{":
            if depth >= self.max_depth:
                raise t.error(f"sections nest deeper than {self.max_depth} levels", path)
            opened = t.pos
            t.pos += 1
            node["body"], body = self._body(p, f"{path}/body", depth + 1, opened)
            p.spans[f"{path}#open"] = (opened, opened + 1, None)
            p.spans[f"{path}#close"] = (t.pos, t.pos + 1, None)
            t.pos += 1
        elif (t.pos < n and not t.breaks[t.pos] and t.kinds[t.pos] == "punct"
              and t.values[t.pos] != "}"):
            raise t.error(f"unexpected {cut(t.values[t.pos])!r} in a statement", path)
        frozen = (head, body)
        p.spans[path] = (first, t.pos, frozen)
        return node, frozen

    # -- write

    def _freeze(self, node, path, lexer, out: dict, depth: int = 0):
        """The node as nested tuples (what spans compare with), checked to be writable;
        every node's is kept in `out` by its path."""
        token = lexer.single_token()
        if depth > self.max_depth:
            raise BuildError(f"sections nest deeper than {self.max_depth} levels", path=path)
        if not isinstance(node, dict):
            raise BuildError(f"{path[1:]} must be a statement (a dict), not "
                             f"{type(node).__name__}", path=path)

        def tokens(name, kinds_ok, default=()):
            got = node.get(name, default)
            if got is None and name == "parents":
                return None
            if isinstance(got, str) or not isinstance(got, (list, tuple)):
                raise BuildError(f"{path[1:]}/{name} must be a list of tokens", path=f"{path}/{name}")
            for i, v in enumerate(got):
                self._check_token(v, f"{path}/{name}/{i}", token, kinds_ok, lexer.quote)
            return tuple(got)

        modifiers = tokens("modifiers", "word")
        for i, m in enumerate(modifiers):
            if m not in self.modifiers:
                raise BuildError(f"{m!r} is not a modifier of this grammar "
                                 f"({', '.join(self.modifiers) or 'it has none'})",
                                 path=f"{path}/modifiers/{i}")
        key = node.get("key")
        self._check_token(key, f"{path}/key", token, "word", lexer.quote)
        values = tokens("values", "any")
        if key in self.modifiers and values and not values[0].startswith(lexer.quote):
            raise BuildError(f"{path[1:]}: a statement keyed {key!r} followed by a value reads "
                             "back as a modifier; put it in 'modifiers'", path=f"{path}/key")
        parents = tokens("parents", "any", None)
        if parents is not None and (not parents or not self.inherit):
            raise BuildError(f"{path[1:]}/parents: " + ("at least one parent, or no 'parents'"
                             if self.inherit else "this grammar has no inheritance"),
                             path=f"{path}/parents")
        head = (modifiers, key, values, parents)
        body = None
        if "body" in node:
            items = node["body"]
            if isinstance(items, (str, dict)) or not isinstance(items, (list, tuple)):
                raise BuildError(f"{path[1:]}/body must be a list of statements", path=f"{path}/body")
            body = tuple(self._freeze(c, f"{path}/body/{i}", lexer, out, depth + 1)
                         for i, c in enumerate(items))
        frozen = (head, body)
        out[path] = frozen
        return frozen

    @staticmethod
    def _check_token(value, path, token, kinds, quote):
        if not isinstance(value, str):
            raise BuildError(f"{path[1:]} must be a string (a token as written), not "
                             f"{type(value).__name__}", path=path)
        if not token.fullmatch(value) or (kinds == "word" and value.startswith(quote)):
            raise BuildError(f"{path[1:]} = {value!r} is not one {'word' if kinds == 'word' else 'token'}"
                             " (quote a value with spaces, braces or a colon)", path=path)

    def write(self, w, data, path):
        where = f"{path}/{self.name}"
        items = data.get(self.name, [])
        if isinstance(items, (str, dict)) or not isinstance(items, (list, tuple)):
            raise BuildError(f"{where[1:]} must be a list of statements", path=where)
        frozen: dict = {}
        for i, node in enumerate(items):
            self._freeze(node, f"{where}/{i}", w.lexer, frozen)
        w.indent = self.indent
        root = w.spans.get(where)
        self._write_list(w, items, where, where if root else None, root[2] if root else (),
                         frozen, top=True)

    def _write_list(self, w, items, where, source_where, source, frozen, top=False):
        pairs = align([frozen[f"{where}/{i}"] for i in range(len(items))], list(source))
        previous = None
        for i, node in enumerate(items):
            before = "\n\n" if top and previous is not None and (
                "body" in node or "body" in previous) else "\n"
            j = pairs[i]
            self._write(w, node, f"{where}/{i}", None if j is None else f"{source_where}/{j}",
                        frozen, before)
            previous = node

    def _write(self, w, node, path, source, frozen, before):
        mine = frozen[path]
        span = w.spans.get(source) if source else None
        if span is not None and span[2] == mine and span[1] > span[0]:
            w.pieces.append(Piece(w.text[int(w.tokens.starts[span[0]]):int(w.tokens.ends[span[1] - 1])],
                                  w.sep(before), (span[0], span[1])))
            return
        head = mine[0]
        old = w.spans.get(f"{source}#header") if source else None
        if old is not None and old[2] == head:
            text = w.text[int(w.tokens.starts[old[0]]):int(w.tokens.ends[old[1] - 1])]
        else:
            words = [*head[0], head[1], *head[2]]
            if head[3] is not None:
                words += [self.inherit, *head[3]]
            text = " ".join(words)
        # an edited header takes the old one's place, keeping the comments around it
        w.pieces.append(Piece(text, w.sep(before), (old[0], old[1]) if old else None))
        if "body" not in node:
            return
        self._brace(w, f"{source}#open" if source else None, "{",
                    "\n" if self.brace_own_line else " ")
        w.depth += 1
        old_body = span[2][1] if span is not None and span[2][1] is not None else ()
        self._write_list(w, node["body"], f"{path}/body", f"{source}/body" if source else None,
                         old_body, frozen)
        w.depth -= 1
        self._brace(w, f"{source}#close" if source else None, "}", "\n")

    @staticmethod
    def _brace(w, key, brace, before):
        span = w.spans.get(key) if key else None
        w.pieces.append(Piece(brace, w.sep(before), (span[0], span[1]) if span else None))


@dataclass(frozen=True)
class TextGrammar:
    name: str
    elements: tuple
    lexer: Lexer = Lexer()
    encoding: str = "latin-1"       # byte-transparent: idLexer reads bytes

    def derived_fields(self) -> set[str]:
        return set().union(*(e.derived() for e in self.elements))

    def row_tables(self) -> tuple:
        """The tables whose rows hold only numbers: Tokens reads runs of their rows at once."""
        def walk(elements):
            for e in elements:
                if isinstance(e, Table) and _row_pattern(e) is not None:
                    yield e
                yield from walk(getattr(e, "elements", ()))
        return tuple(walk(self.elements))


# ---------------------------------------------------------------------------------------------
# the scene read: the data alone, every number of the file converted at once

class _Decline(Exception):
    """What the scene read cannot vouch for: `parse` reads the file instead."""


_SPACE, _WORD, _PUNCT, _STRING, _OTHER = 0, 1, 2, 3, 4
_SCAN_ELEMENTS = (Keyword, Field, Count, IfPresent, Table, Values, Repeat)


def _scannable(grammar: TextGrammar) -> bool:
    """Whether the scene read knows every element and the lexer (idLexer's rules: no
    escapes, no line-ended statements, whitespace as ASCII has it)."""
    lexer = grammar.lexer
    if grammar.encoding != "latin-1" or (lexer.space is not None or lexer.quote_escape or lexer.quote_in_words or lexer.newlines
            or len(lexer.quote) != 1 or not (lexer.quote + lexer.punctuation).isascii()):
        return False

    def known(elements):
        return all(isinstance(e, _SCAN_ELEMENTS) and known(getattr(e, "elements", ()))
                   for e in elements)
    return known(grammar.elements)


@functools.lru_cache(maxsize=None)
def _byte_classes(lexer: Lexer) -> bytes:
    """Each byte's class outside strings and comments, as a bytes.translate table (faster
    than numpy's indexing): blanks, punctuation, word characters; the quote and anything but
    printable ASCII are _OTHER (the scene read declines them)."""
    classes = np.full(256, _OTHER, np.uint8)
    classes[33:127] = _WORD
    classes[list(b" \t\n\v\f\r")] = _SPACE
    classes[list(lexer.punctuation.encode())] = _PUNCT
    classes[ord(lexer.quote)] = _OTHER
    return classes.tobytes()


_NUMBER_START = np.zeros(256, bool)
_NUMBER_START[list(b"0123456789+-.")] = True


class _Scan:
    """The tokens of a text as arrays (start, end, kind), found by numpy over its bytes, and
    the value of every token that starts like a number, all read by one integer parse."""

    def __init__(self, text: str, raw: bytes, lexer: Lexer):
        self.text, self.pos = text, 0
        arr = self._arr = np.frombuffer(raw, np.uint8)
        classes = np.frombuffer(bytearray(raw.translate(_byte_classes(lexer))), np.uint8)
        strings, blanked = self._strings_and_comments(text, arr, classes, lexer)
        if (classes == _OTHER).any():
            raise _Decline
        # a token starts where the class changes, at every punctuation mark and every string
        # (one may follow another); it ends where the next change or mark is
        edge = classes == _PUNCT
        edge[:1] |= classes[:1] != _SPACE
        edge[1:] |= classes[1:] != classes[:-1]
        edge[strings] = True
        stops = np.flatnonzero(edge)
        kinds = classes[stops]
        begins = np.flatnonzero(kinds != _SPACE)
        self.starts = stops[begins]
        self.ends = np.append(stops, len(arr))[begins + 1]
        self.kinds = kinds[begins]
        self.n = len(self.starts)
        self._first = arr[self.starts]
        self._matches: dict[str, np.ndarray] = {}
        self.closes = np.flatnonzero((self.kinds == _PUNCT) & (self._first == ord("}")))
        self._numbers(raw, blanked, lexer)

    @staticmethod
    def _strings_and_comments(text, arr, classes, lexer) -> tuple[list[int], list]:
        """Marks the quoted strings and blanks the comments in `classes`, in the lexer's order
        (a quote in a comment, a comment marker in a string or inside a word are neither);
        returns where the strings start, and the (start, end) of strings and comments."""
        quote, line, block = lexer.quote, lexer.line_comment, lexer.block_comment
        marked = arr == ord(quote)
        for marker in (line, block and block[0]):
            if marker:
                marked |= arr == ord(marker[0])
        strings, blanked, covered = [], [], 0
        for i in np.flatnonzero(marked).tolist():
            if i < covered:
                continue
            if text[i] == quote:
                close = text.find(quote, i + 1)
                if close < 0 or "\n" in text[i + 1:close]:
                    raise _Decline                     # never closed: parse says where
                classes[i:close + 1] = _STRING
                strings.append(i)
                covered = close + 1
                blanked.append((i, covered))
                continue
            if i and i != covered and classes[i - 1] == _WORD:
                continue                               # inside a word: a character of it
            if line and text.startswith(line, i):
                end = text.find("\n", i)
            elif block and text.startswith(block[0], i):
                end = text.find(block[1], i + len(block[0]))
                end = end + len(block[1]) if end >= 0 else -1
            else:
                continue
            covered = len(text) if end < 0 else end
            classes[i:covered] = _SPACE
            blanked.append((i, covered))
        return strings, blanked

    def _numbers(self, raw: bytes, blanked: list, lexer: Lexer):
        """Every word that starts like a number, [+-]digits[.digits]: the digits read as
        integers (the points deleted, all else blanked), then m / 10**places, as read_decimals
        does; another form anywhere declines the read."""
        word = self.kinds == _WORD
        numeric = word & _NUMBER_START[self._first]
        buf = bytearray(raw)
        view = np.frombuffer(buf, np.uint8)
        if blanked:
            spans = np.array(blanked, np.int64)
            view[span_indices(spans[:, 0], spans[:, 1] - spans[:, 0])] = 32
        words = word & ~numeric
        if words.any():
            a, z = self.starts[words], self.ends[words]
            view[span_indices(a, z - a)] = 32
        starts, ends = self.starts[numeric], self.ends[numeric]
        places, pointed = _places(buf, view, starts, ends)
        first = self._first[numeric]
        signed = (first == 45) | (first == 43)
        if ((ends - starts - signed - pointed) < 1).any() or \
                np.count_nonzero((view == 45) | (view == 43)) != np.count_nonzero(signed):
            raise _Decline                             # a sign or a point alone, a sign inside
        if len(places) and int(places.max()) > 22:
            raise _Decline                             # past 10**22: scaled is exact to there
        # any byte but digits, signs and blanks (an exponent, a letter) is refused by numpy's
        # integer read, the marks blanked and the points deleted (one translate)
        m = fromstring(bytes(buf).translate(_marks_blanked(lexer), b"."), np.int64) \
            if len(starts) else np.zeros(0, np.int64)
        if m is None or len(m) != len(starts) or (np.abs(m) >= 2**53).any():
            raise _Decline                             # more digits than a double holds
        self.index = np.cumsum(numeric) - 1
        self.index[~numeric] = -1
        self.integers, self.integral = m, ~pointed
        self.floats = scaled(m, -places, first == 45)

    # -- reading

    def value(self, i: int) -> str:
        return self.text[int(self.starts[i]):int(self.ends[i])]

    def peek(self) -> str | None:
        return self.value(self.pos) if self.pos < self.n else None

    def take(self) -> str:
        if self.pos >= self.n:
            raise _Decline
        self.pos += 1
        return self.value(self.pos - 1)

    def matches(self, word: str) -> np.ndarray:
        """Which tokens are `word`."""
        hit = self._matches.get(word)
        if hit is None:
            raw = word.encode("latin-1")
            hit = self._first == raw[0]
            if len(raw) == 1:                   # a mark: a token of its own
                hit &= (self.kinds == _PUNCT) | (self.ends - self.starts == 1)
            else:
                at = np.flatnonzero(hit)
                at = at[self.ends[at] - self.starts[at] == len(raw)]
                for k, byte in enumerate(raw[1:], 1):
                    at = at[self._arr[self.starts[at] + k] == byte]
                hit = np.zeros(self.n, bool)
                hit[at] = True
            self._matches[word] = hit
        return hit

    def close(self, start) -> np.ndarray:
        """The first '}' token from each of `start`."""
        k = np.searchsorted(self.closes, start)
        if (k == len(self.closes)).any():
            raise _Decline
        return self.closes[k]

    def cells(self, at: np.ndarray, kind: str) -> np.ndarray:
        """The values of tokens `at` (any shape) as `kind`."""
        if kind == STRING:
            if (self.kinds[at] != _STRING).any():
                raise _Decline
            flat = [self.text[a + 1:z - 1] for a, z in zip(self.starts[at].ravel().tolist(),
                                                           self.ends[at].ravel().tolist())]
            return np.array(flat, _dtype(STRING, flat)).reshape(at.shape)
        if kind == NAME:
            flat = [self.text[a:z] for a, z in zip(self.starts[at].ravel().tolist(),
                                                   self.ends[at].ravel().tolist())]
            return np.array(flat, object).reshape(at.shape)
        k = self.index[at]
        if kind not in (INT, FLOAT) or (k < 0).any() or (kind == INT and not self.integral[k].all()):
            raise _Decline
        return self.integers[k] if kind == INT else self.floats[k]


def _places(buf: bytearray, view: np.ndarray, starts, ends) -> tuple[np.ndarray, np.ndarray]:
    """Digits after the point of each number, and which have one (two points decline): the
    places of the first point are tried on every number at once, the rest found by search."""
    places, pointed = np.zeros(len(starts), np.int64), np.zeros(len(starts), bool)
    dots = np.count_nonzero(view == 46)
    if not dots:
        return places, pointed
    first = buf.find(b".")
    guess = int(ends[np.searchsorted(starts, first, side="right") - 1]) - first - 1
    at = ends - 1 - guess
    pointed = (at >= starts) & (view[np.maximum(at, 0)] == 46)
    places[pointed] = guess
    if np.count_nonzero(pointed) == dots:             # every point found, one a number
        return places, pointed
    at = np.flatnonzero(view == 46)
    owner = np.searchsorted(starts, at, side="right") - 1
    if (np.diff(owner) == 0).any():
        raise _Decline                                 # two points in a number
    pointed = np.zeros(len(starts), bool)
    pointed[owner] = True
    places[owner] = ends[owner] - at - 1
    return places, pointed


@functools.lru_cache(maxsize=None)
def _marks_blanked(lexer: Lexer) -> bytes:
    """A translate table: the lexer's punctuation marks blanks, all else as it is."""
    table = bytearray(range(256))
    for c in lexer.punctuation.encode():
        table[c] = 32
    return bytes(table)


def _scan(elements, s: _Scan, data: dict, later: list | None = None) -> None:
    """The elements' values into `data`. A keyword table whose count was read before it (md5
    `numverts` then the `vert` rows) is stepped over by that count and read later, with every
    other such table of its element at once (`later` collects them; `_scan_later` reads and
    checks them: a count that lies declines the read there)."""
    for e in elements:
        if isinstance(e, Keyword):                     # Punct too
            if s.take() != e.text:
                raise _Decline
        elif isinstance(e, Field | Count):
            data[e.name] = _checked(e, _scan_value(s, e.kind if isinstance(e, Field) else INT))
        elif isinstance(e, IfPresent):
            if s.peek() == e.starts_with():
                _scan(e.elements, s, data, later)
        elif isinstance(e, Table):
            n = _declared(elements, e, data) if later is not None and e.keyword else None
            if n is None:
                data[e.name] = _scan_table(e, s)
            else:
                later.append((e, s.pos, n, data))
                s.pos += n * e.width
                if s.pos > s.n:
                    raise _Decline
        elif isinstance(e, Values):
            end = int(s.close(s.pos))
            data[e.name] = s.cells(np.arange(s.pos, end), e.kind)
            s.pos = end
        else:
            data[e.name] = _scan_repeat(e, s, later)


def _declared(elements, table: Table, data: dict) -> int | None:
    """The count read before `table` that counts its rows, if any."""
    for c in elements:
        if isinstance(c, Count) and c.of == table.name and c.name in data:
            return data[c.name]
    return None


def _scan_later(later: list, s: _Scan) -> None:
    """The tables `_scan` stepped over, each table element's rows read at once: every row
    must start with the keyword, and the token after a table's last row must not (as
    `_scan_table` finds the rows), else the read declines."""
    groups: dict[int, tuple[Table, list]] = {}
    for job in later:
        groups.setdefault(id(job[0]), (job[0], []))[1].append(job)
    for table, jobs in groups.values():
        w = table.width
        starts = np.array([j[1] for j in jobs], np.int64)
        counts = np.array([j[2] for j in jobs], np.int64)
        first = np.cumsum(counts) - counts
        rows = np.repeat(starts - first * w, counts) + w * np.arange(int(counts.sum()))
        hit = s.matches(table.keyword)
        after = starts + counts * w
        if not hit[rows].all() or hit[after[after < s.n]].any():
            raise _Decline
        out = _table_cells(table, s, rows)
        for (_, _, _, data), part in zip(jobs, np.split(out, np.cumsum(counts)[:-1])):
            data[table.name] = part


def _checked(e, value):
    """A field's value; one parse would report (another version) or refuse (a negative
    count) declines."""
    if (isinstance(e, Field) and e.expect is not None and value != e.expect) or \
            (isinstance(e, Count) and value < 0):
        raise _Decline
    return value


def _scan_value(s: _Scan, kind: str):
    at = s.pos
    token = s.take()
    if kind == STRING:
        if s.kinds[at] != _STRING:
            raise _Decline
        return token[1:-1]
    if kind == NAME:
        return token
    try:
        return int(token) if kind == INT else float(token)
    except ValueError:
        raise _Decline from None


@dataclass(frozen=True)
class _TablePlan:
    """Where a table's cells stand in a row, worked out once a table: the punctuation marks
    (offset, code), the number cells' offsets, each column's (column, offsets, shape, first
    number), and, for a table of numbers alone, which number cells are integers and the
    dtype its rows have (one int64 or float64 cell after another)."""

    parens: np.ndarray
    codes: np.ndarray
    numbers: list
    layout: list
    integer: np.ndarray | None
    dtype: np.dtype | None


_PLANS: dict[int, tuple[Table, _TablePlan]] = {}


def _table_plan(table: Table) -> _TablePlan:
    kept = _PLANS.get(id(table))
    if kept is not None and kept[0] is table:
        return kept[1]
    j = 1 if table.keyword else 0
    parens, numbers, layout = [], [], []
    for c in table.columns:
        if isinstance(c, Vec):
            parens += [(j, "("), (j + c.n + 1, ")")]
            offsets, shape = list(range(j + 1, j + 1 + c.n)), (c.n,)
        elif isinstance(c, Several):
            offsets, shape = list(range(j, j + c.n)), (c.n,)
        else:
            offsets, shape = [j], ()
        layout.append((c, offsets, shape, len(numbers)))
        if c.kind in (INT, FLOAT):
            numbers += offsets
        j += c.width
    numeric = all(c.kind in (INT, FLOAT) for c in table.columns)
    plan = _TablePlan(
        np.array([o for o, _ in parens], np.int64), np.array([ord(p) for _, p in parens], np.uint8),
        numbers, layout,
        np.array([c.kind == INT for c, offsets, _, _ in layout for _ in offsets]) if numeric else None,
        np.dtype([(c.name, _dtype(c.kind), shape) for c, _, shape, _ in layout]) if numeric else None)
    _PLANS[id(table)] = (table, plan)
    return plan


def _scan_table(table: Table, s: _Scan) -> np.ndarray:
    """Table.parse's rows, every cell taken from the converted tokens at once."""
    w, start = table.width, s.pos
    if table.keyword:
        rows = s.matches(table.keyword)[start::w]
        n = len(rows) if rows.all() else int(np.argmin(rows))
    else:
        n, short = divmod(int(s.close(start)) - start, w)
        if short:
            raise _Decline
    if start + n * w > s.n:
        raise _Decline
    out = _table_cells(table, s, start + w * np.arange(n))
    s.pos = start + n * w
    return out


def _table_cells(table: Table, s: _Scan, rows: np.ndarray) -> np.ndarray:
    """The rows of `table` whose first tokens are `rows`, from the converted tokens."""
    n = len(rows)
    plan = _table_plan(table)
    rows = rows[:, None]
    if len(plan.parens):
        at = rows + plan.parens
        if ((s.kinds[at] != _PUNCT) | (s._first[at] != plan.codes)).any():
            raise _Decline
    k = s.index[rows + plan.numbers]
    if (k < 0).any():
        raise _Decline
    if plan.dtype is not None:          # numbers alone: the rows are the cells' 8 bytes each
        cells = s.floats[k].view(np.int64)
        if plan.integer.any():
            whole = k[:, plan.integer]
            if not s.integral[whole].all():
                raise _Decline
            cells[:, plan.integer] = s.integers[whole]
        return cells.view(plan.dtype).reshape(n)
    columns = []
    for c, offsets, shape, first in plan.layout:
        if c.kind == INT:
            cell = k[:, first:first + len(offsets)]
            if not s.integral[cell].all():
                raise _Decline
            v = s.integers[cell]
        elif c.kind == FLOAT:
            v = s.floats[k[:, first:first + len(offsets)]]
        elif c.kind == STRING:
            v = s.cells(rows + offsets, STRING)
        else:
            raise _Decline
        columns.append((c.name, v if shape else v[:, 0], shape))
    out = np.zeros(n, [(name, v.dtype, shape) for name, v, shape in columns])
    for name, v, _ in columns:
        out[name] = v
    return out


def _scan_repeat(e: Repeat, s: _Scan, later: list | None = None) -> list:
    """Repeat.parse's records. Records of single tokens around at most one Values (md5anim
    frames) are read all at once: they start where the first keyword stands, each one's
    values run to the next '}'."""
    first = e.starts_with()
    if first is None:
        raise _Decline
    shape = [isinstance(x, Values) for x in e.elements]
    if sum(shape) > 1 or not all(isinstance(x, Keyword | Field | Count | Values) for x in e.elements):
        items = []
        while s.peek() == first:
            item: dict = {}
            _scan(e.elements, s, item, later)
            items.append(item)
        return items
    if not s.pos < s.n or not s.matches(first)[s.pos]:
        return []
    head = shape.index(True) if any(shape) else len(shape)
    at = np.flatnonzero(s.matches(first)[s.pos:]) + s.pos
    if any(shape):
        ends = s.closes[np.minimum(np.searchsorted(s.closes, at + head), len(s.closes) - 1)] \
            if len(s.closes) else at
        after = ends + len(shape) - head - 1
    else:
        ends = after = at + head
    chained = after[:-1] == at[1:]
    n = 1 + (len(chained) if chained.all() else int(np.argmin(chained)))
    at, ends, after = at[:n], ends[:n], after[:n]
    if n < len(s.matches(first)) and (s.matches(first)[at[-1] + 1:after[-1]]).any():
        raise _Decline                                 # a keyword inside a record
    columns = []
    for i, x in enumerate(e.elements):
        where = at + i if i < head else ends + (i - head - 1)
        if isinstance(x, Values):
            if (ends < at + head).any() or (s.kinds[ends] != _PUNCT).any():
                raise _Decline
            lengths = ends - at - head
            flat = span_indices(at + head, lengths)
            cells = s.cells(flat, x.kind)
            if (lengths == lengths[0]).all():           # as long as each other: rows of one
                columns.append(list(cells.reshape(n, int(lengths[0]))))
            else:
                columns.append(np.split(cells, np.cumsum(lengths)[:-1]))
        elif where.max(initial=0) >= s.n:
            raise _Decline
        elif isinstance(x, Keyword):
            if not s.matches(x.text)[where].all():
                raise _Decline
        else:
            kind = x.kind if isinstance(x, Field) else INT
            values = s.cells(where, kind).tolist()
            columns.append([_checked(x, v) for v in values]
                           if getattr(x, "expect", None) is not None or isinstance(x, Count)
                           else values)
    names = [x.name for x in e.elements if not isinstance(x, Keyword)]
    s.pos = int(after[-1])
    return [dict(zip(names, record)) for record in zip(*columns)] if names else [{} for _ in range(n)]


def _counts_agree(elements, data) -> bool:
    if not _counted(elements):
        return True                     # nothing counted in these records (md5anim frames)
    for e in elements:
        if isinstance(e, Count) and data.get(e.name) != len(data.get(e.of, ())):
            return False
        if isinstance(e, Repeat) and _counted(e.elements) and not all(
                _counts_agree(e.elements, item) for item in data.get(e.name, [])):
            return False
        if isinstance(e, IfPresent) and not _counts_agree(e.elements, data):
            return False
    return True


def _counted(elements: tuple) -> bool:
    """Whether the elements hold a count, here or in a repeat or an optional part (worked
    out once an element tuple)."""
    kept = _COUNTED.get(id(elements))
    if kept is None or kept[0] is not elements:
        kept = _COUNTED[id(elements)] = (elements, any(
            isinstance(e, Count) or _counted(getattr(e, "elements", ())) for e in elements))
    return kept[1]


_COUNTED: dict[int, tuple[tuple, bool]] = {}


# ---------------------------------------------------------------------------------------------
# the engine's entry points (the registry calls these)

UTF8_BOM = b"\xef\xbb\xbf"


def _without_bom(data) -> tuple[bytes, bool]:
    """The bytes with a leading UTF-8 byte order mark read as three spaces (every offset and
    column stays the file's), and whether there was one: `build` writes it back."""
    raw = bytes(data)
    return (b"   " + raw[3:], True) if raw.startswith(UTF8_BOM) else (raw, False)


def parse(grammar: TextGrammar, data: bytes, fmt_id: str) -> Document:
    data, bom = _without_bom(data)
    text = data.decode(grammar.encoding)
    tokens = Tokens(text, grammar.lexer, tables=grammar.row_tables(),
                    raw=data if grammar.encoding == "latin-1" else None)
    p = _Parse(tokens)
    values: dict = {}
    for e in grammar.elements:
        e.parse(p, values, "")
    if tokens.pos < len(tokens):
        raise tokens.error(f"unexpected {cut(tokens.peek())!r} after the end of the {grammar.name} "
                           "grammar", "/")
    _count_findings(grammar.elements, values, "", p)
    doc = Document(fmt_id, values)
    doc.meta.update(source=None, text=text, spans=p.spans, cells=p.cells, tokens=tokens,
                    findings=p.findings, size=len(data), bom=bom)
    return doc


def parse_for_scene(grammar: TextGrammar, data: bytes, fmt_id: str) -> Document:
    """The document's data as `parse` gives it, for a scene mapping only: tokens found and
    every number read by numpy over the whole text at once (`_Scan`), no spans or source kept,
    so it cannot be written back as it was. Anything the scan cannot vouch for (a lexer or
    element it does not know, a number of another form, a finding, an error) is read by
    `parse` instead, whose errors and positions are the file's own."""
    raw, _ = _without_bom(data)
    if _scannable(grammar):
        try:
            s = _Scan(raw.decode("latin-1"), raw, grammar.lexer)
            values: dict = {}
            later: list = []
            _scan(grammar.elements, s, values, later)
            _scan_later(later, s)
            if s.pos == s.n and _counts_agree(grammar.elements, values):
                doc = Document(fmt_id, values)
                doc.meta.update(source=None, findings=[], size=len(raw), scene_only=True)
                return doc
        except _Decline:
            pass
    doc = parse(grammar, raw, fmt_id)
    doc.meta["scene_only"] = True
    return doc


def _count_findings(elements, data, path, p: _Parse) -> None:
    """A declared count that differs from what follows it."""
    for e in elements:
        if isinstance(e, Count):
            actual = len(data.get(e.of, ()))
            p.spans[f"{path}/{e.name}#records"] = actual
            if data.get(e.name) != actual:
                first = p.spans[f"{path}/{e.name}"][0]
                line, col = p.tokens.line_col(int(p.tokens.starts[first]))
                p.findings.append(code("STRUCT_DERIVED_MISMATCH")(
                    field=f"{path}/{e.name}"[1:], value=data.get(e.name), expected=actual,
                    path=f"{path}/{e.name}", line=line, column=col))
        elif isinstance(e, Repeat):
            for i, item in enumerate(data.get(e.name, [])):
                _count_findings(e.elements, item, f"{path}/{e.name}/{i}", p)
        elif isinstance(e, IfPresent):
            _count_findings(e.elements, data, path, p)


def build(grammar: TextGrammar, doc: Document) -> bytes:
    w = _Writer(doc.meta, doc.meta.get("text"), doc.meta.get("tokens"))
    w.lexer = grammar.lexer
    for e in grammar.elements:
        e.write(w, doc.data, "")
    out = w.result().encode(grammar.encoding)
    if doc.meta.get("bom"):             # the mark parse read as three spaces, written back
        out = UTF8_BOM + (out[3:] if out.startswith(b"   ") else out)
    return out


def coerce(grammar: TextGrammar | tuple, data: dict) -> dict:
    """Plain data (from JSON) -> document data: tables as structured arrays of the dtypes a
    parse gives, values as arrays, repeats as lists of element dicts."""
    elements = grammar.elements if isinstance(grammar, TextGrammar) else grammar
    out = dict(data)
    for e in elements:
        if isinstance(e, Table) and isinstance(data.get(e.name), dict):
            out[e.name] = _table_from_columns(e, data[e.name])
        elif isinstance(e, Values) and e.name in data:
            out[e.name] = np.asarray(data[e.name], _dtype(e.kind))
        elif isinstance(e, Repeat):
            out[e.name] = [coerce(e.elements, item) for item in data.get(e.name, [])]
        elif isinstance(e, IfPresent):
            out = coerce(e.elements, out)
        elif hasattr(e, "coerce") and e.name in data:     # an element that converts its own
            out[e.name] = e.coerce(data[e.name])
    return out


def _table_from_columns(table: Table, columns: dict) -> np.ndarray:
    arrays = {}
    for c in table.columns:
        if c.kind == STRING:
            values = list(np.ravel(columns[c.name]))
            arrays[c.name] = np.array(values, _dtype(STRING, values))
        else:
            arrays[c.name] = np.asarray(columns[c.name], _dtype(c.kind))
    n = len(next(iter(arrays.values()))) if arrays else 0
    dtype = np.dtype([(c.name, arrays[c.name].dtype, arrays[c.name].shape[1:]) for c in table.columns])
    out = np.zeros(n, dtype)
    for name, arr in arrays.items():
        out[name] = arr
    return out


def content(grammar: TextGrammar, data: dict) -> dict:
    derived = grammar.derived_fields()

    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in derived}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return strip(data)


def locator(grammar: TextGrammar, doc: Document) -> Callable:
    """locate(scope, block, record, inner) -> (line, column) of a table row or a field."""
    if "tokens" not in doc.meta:
        doc = parse(grammar, build(grammar, doc), doc.format)
    tokens, spans, cells = doc.meta["tokens"], doc.meta["spans"], doc.meta["cells"]

    def at_token(i: int):
        return tokens.line_col(int(tokens.starts[min(i, len(tokens))]))

    def locate(scope, block, record, inner=None):
        if block is None:           # a field; `inner`: the how-many-th token of its span
            span = spans.get(f"{scope}/{record}")
            if span and span[0] in tokens.blocks:       # the inner-th number of a block
                return tokens.line_col(tokens.offset_of(span[0], int(inner or 0)))
            return at_token(span[0] + int(inner or 0)) if span else None
        cell = cells.get(f"{scope}/{block}")
        if cell is None:
            return None
        row_starts = cell[0]
        if record < len(row_starts):
            return tokens.line_col(int(row_starts[record]))
        return at_token(spans[f"{scope}/{block}"][1])       # past the last row: what follows

    locate.dtype = lambda scope, block: None
    return locate


def complete(grammar: TextGrammar, doc: Document) -> Document:
    if "tokens" in doc.meta:
        return doc
    return parse(grammar, build(grammar, doc), doc.format)


# ---------------------------------------------------------------------------------------------
# the scene read of a large file, in bounded pieces

STREAM_FILE_MIN = 1 << 23     # bytes: a smaller file is read whole (parse_for_scene)
STREAM_ARRAY_MIN = 1 << 16    # bytes of numbers: a shorter keyed block stays in the outline
STREAM_WINDOW = 1 << 20       # bytes of the file resident at a time while numbers are read


class _Pieces:
    """A file read a window at a time at any offset (os.pread where the system has it):
    what is resident is the window being read, not the file (a mapping would also be, but
    a file cut short meanwhile kills the process there)."""

    def __init__(self, f):
        import os
        self.f, self.size = f, os.fstat(f.fileno()).st_size
        self._pread = getattr(os, "pread", None)

    def read(self, at: int, n: int) -> bytes:
        if self._pread is not None:
            return self._pread(self.f.fileno(), n, at)
        self.f.seek(at)
        return self.f.read(n)


def _pages(count: int, dtype) -> np.ndarray:
    """An array of pages mapped for it alone (zeros until written; unmapped with it): not
    the heap, where the windows' temporaries freed between such arrays would leave holes
    that stay resident."""
    import mmap
    nbytes = max(count * np.dtype(dtype).itemsize, 1)
    private = getattr(mmap, "MAP_PRIVATE", None)        # Unix: the process's own pages
    pages = mmap.mmap(-1, nbytes) if private is None else mmap.mmap(
        -1, nbytes, flags=private | mmap.MAP_ANONYMOUS)
    return np.frombuffer(pages, dtype, count)


def _stream_numbers(file: _Pieces, start: int, count: int,
                    floats: bool = False) -> tuple[np.ndarray, int] | None:
    """The `count` comma-separated numbers from `start` up to the next '}' of the file,
    read a window at a time (read_separated: what the keyed blocks read gives) into one
    array made beforehand: int32 while every number is an integer within it, int64 past
    it, float64 when one has a point or an exponent (the windows before read again as
    decimals: `-0` is -0.0 there); and where the '}' is. None for anything else (another
    count, a malformed item, no '}'): the whole read decides."""
    out = None                                    # made at the first window
    at, k = start, 0
    while True:
        chunk = file.read(at, STREAM_WINDOW)
        close = chunk.find(b"}")
        if close >= 0:
            part = close
        else:
            part = chunk.rfind(b",")
            if part < 0 or at + len(chunk) >= file.size:
                return None
        floats = floats or any(chunk.find(c, 0, part) >= 0 for c in (b".", b"e", b"E"))
        values = read_separated(chunk, floats, end=part)
        if values is None or k + len(values) > count:
            return None
        if floats and out is not None and out.dtype.kind != "f":
            return _stream_numbers(file, start, count, floats=True)
        if out is None:
            out = _pages(count, np.float64 if floats else np.int32)
        if out.dtype == np.int32 and len(values) and (
                values.min() < -(1 << 31) or values.max() >= 1 << 31):
            out = out.astype(np.int64)
        out[k:k + len(values)] = values
        k += len(values)
        at += part + 1
        if close >= 0:
            return (out, at - 1) if k == count else None


_HEAD_SPAN = 256       # bytes: a head (`*N {` to `a:`) across two windows and longer stays text


def _outline(file: _Pieces, key: str) -> tuple[bytes, list[tuple[int, np.ndarray]]] | None:
    """The file with the numbers of each large `*N { key: ... }` block replaced by a `0`
    (the outline: the rest of the text, small next to the numbers), and (where each `0`
    stands in the outline, the numbers read). None where a block's numbers do not read."""
    head = re.compile(rb"\*[ \t\r\n]*(\d{1,15})[ \t\r\n]*\{[ \t\r\n]*" + re.escape(key.encode())
                      + rb"[ \t\r\n]*:[ \t\r\n]*")
    pieces, blocks, at, length = [], [], 0, 0     # the outline holds the file up to `at`
    base, window, pos = 0, file.read(0, STREAM_WINDOW), 0     # searched: window[pos:]
    while True:
        found = head.search(window, pos)
        if found is None:          # the next window, a head's length back from this one's end
            if base + len(window) >= file.size:
                break
            base += max(len(window) - min(_HEAD_SPAN, len(window) // 2), pos, 1)
            window, pos = file.read(base, STREAM_WINDOW), 0
            continue
        start = base + found.end()
        short = window.find(b"}", found.end(), found.end() + STREAM_ARRAY_MIN)
        if short < 0 and found.end() + STREAM_ARRAY_MIN > len(window):    # past the window
            short = file.read(start, STREAM_ARRAY_MIN).find(b"}")
            short = -1 if short < 0 else found.end() + short
        if short >= 0:                               # a short block: the outline keeps it
            pos = short
            continue
        count = int(found.group(1))
        if count > (file.size - start) // 2 + 1:    # more numbers than the file has room for
            return None
        pieces += [file.read(at, start - at), b"0"]
        length += start - at
        read = _stream_numbers(file, start, count)
        if read is None:
            return None
        blocks.append((length, read[0]))
        length += 1
        at = base = read[1]
        window, pos = file.read(base, STREAM_WINDOW), 0
    pieces.append(file.read(at, file.size - at))
    return b"".join(pieces), blocks


def parse_file_for_scene(grammar: TextGrammar, path, fmt_id: str) -> Document | None:
    """`parse_for_scene` of a large file without holding its text: the numbers of its large
    keyed blocks (`Vertices: *N { a: ... }`) are read from the file a window at a time into
    their arrays, and the rest, the outline, is
    parsed as `parse` parses a text, each block's token given its numbers. The values are
    those `parse` gives (the same number reads). None (the caller reads the bytes whole)
    for a small file, a grammar without keyed blocks or of another encoding than latin-1,
    and whatever the outline cannot vouch for: a block that does not read, an error or a
    finding (their lines and columns are the file's own only in the whole read)."""
    key = grammar.lexer.keyed_blocks
    if not key or grammar.encoding != "latin-1":
        return None
    try:
        with open(path, "rb") as f:
            file = _Pieces(f)
            if file.size < STREAM_FILE_MIN:
                return None
            outlined = _outline(file, key)
    except (OSError, ValueError):
        return None
    if outlined is None:
        return None
    data, blocks = outlined
    data, _ = _without_bom(data)
    tokens = Tokens(data.decode("latin-1"), grammar.lexer, tables=grammar.row_tables(), raw=data)
    del data
    for offset, values in blocks:
        i = int(np.searchsorted(tokens.starts, offset))
        if tokens.starts[i] != offset or tokens.kinds[i] != "numbers":
            return None                  # a block in a comment or string: the whole read
        tokens.blocks[i] = values
    blocks = values = None
    p = _Parse(tokens)
    out: dict = {}
    try:
        for e in grammar.elements:
            e.parse(p, out, "")
    except ParseError:
        return None
    if tokens.pos < len(tokens) or p.findings:
        return None
    doc = Document(fmt_id, out)
    doc.meta.update(source=None, findings=[], size=file.size, scene_only=True)
    allocator.trim()                     # the windows' temporaries: not resident any more
    return doc
