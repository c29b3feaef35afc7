"""What the text engines share (runtime/text.py, runtime/lines.py): how numbers are read and
spelled, how a text's encoding is told and kept, and which source items an edited document's
items stand for.

Reading: `DECIMAL` is the pattern of a decimal number, `NUMBER` one that may also be nan or
inf; `read_decimals` reads a buffer of decimals exactly, in bulk.

Spelling, a whole array at a time: Python's `%` formatting costs ~0.2 us a number, two seconds
for a 1M-triangle OBJ. Here the digits of every number are computed with numpy (repeated
division by ten), laid out in a byte matrix together with the separators that go before them,
and the used cells are taken with one boolean index. Floats are spelled in the shortest
fixed-point form with at most `MAX_DECIMALS` decimals that reads back as the same double: x is
written as m / 10**d for the smallest d with float(m / 10**d) == x (IEEE division and strtod
both round correctly, so the check is exact). Other values (nan, inf, magnitudes beyond 4e6 or
needing more decimals) take Python's repr.
"""

from __future__ import annotations

import functools
import re
import threading
import warnings
from difflib import SequenceMatcher

import numpy as np

from modelgram.runtime.errors import ParseError

# ---------------------------------------------------------------------------------------------
# reading numbers

UNSIGNED = r"(?:\d++(?:\.\d*+)?|\.\d++)(?:[eE][-+]?\d++)?"    # possessive: linear on long digit runs
DECIMAL = rf"[-+]?{UNSIGNED}"                 # what strtod reads, without nan and inf
NUMBER = re.compile(rf"[-+]?(?:{UNSIGNED}|nan|inf(?:inity)?)", re.I)
INTEGER = re.compile(r"[-+]?\d+")
_INT_DIGITS = 4000          # int() refuses 4300 digits (and is quadratic): no count needs more


def lenient_float(token: str) -> tuple[float, bool]:
    """The value of a number token and whether it was well-formed; a malformed one takes its
    longest valid prefix, as assimp's and tinyobjloader's parsers do ("3.1+e2" -> 3.1)."""
    m = NUMBER.match(token)
    if m is None:
        return float("nan"), False
    return float(m.group()), m.end() == len(token)


def number(token: str) -> float | None:
    """The value of a whole token that is a number, else None."""
    return float(token) if NUMBER.fullmatch(token) else None


def integer(token: str) -> int | None:
    """The value of a whole token that is an integer of at most 4000 digits, else None."""
    if not INTEGER.fullmatch(token) or len(token.lstrip("+-0")) > _INT_DIGITS:
        return None
    return int(token)


def cut(token: str, limit: int = 40) -> str:
    """A token as a message quotes it: a long one cut, with its length."""
    return token if len(token) <= limit else f"{token[:limit]}... ({len(token)} characters)"


def token_bounds(arr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the tokens of a buffer (bytes above space) start and end; arr[0] is a blank."""
    word = arr > 32
    edges = np.flatnonzero(word[1:] != word[:-1]) + 1
    if len(edges) % 2:                  # a token up to the end of the buffer
        edges = np.append(edges, len(arr))
    return edges[0::2], edges[1::2]


_POW10_FLOAT = 10.0 ** np.arange(23)         # exact doubles, every one
_SAME = bytes(range(256))


def read_decimals(region: bytes, arr: np.ndarray, starts: np.ndarray, ends: np.ndarray,
                  table: bytes = _SAME) -> np.ndarray | None:
    """The numbers of `region` (its tokens [starts, ends); `table` blanks all else, the
    points aside), when every one is [+-]digits[.digits]: read as integers with the points
    deleted (numpy's integer parsing is three times its float parsing and runs beside other
    threads), then m / 10**k, one correctly rounded division of exact integers: the very
    double strtod gives. None for any other form."""
    parts = _decimal_parts(region, arr, starts, ends, table)
    if parts is None or (np.abs(parts[0]) >= 2**53).any():
        return None
    return scaled(parts[0], -parts[1], arr[starts] == 45)


def _decimal_parts(region, arr, starts, ends, table=_SAME):
    """(m, places): each token [+-]digits[.digits] as the integer of its digits and the
    digits after its point; None for any other form."""
    if not len(starts) or (ends - starts).max() > 18:      # 18 digits stay inside int64
        return None
    dots = np.flatnonzero(arr == 46)
    if len(dots) == len(starts) and ((dots > starts) & (dots < ends)).all():
        places = ends - dots - 1                            # one point in every number
        pointed = 1
    else:
        owner = owners(starts, dots)
        if owner is None or (len(dots) and (dots >= ends[owner]).any()):
            return None
        places = np.zeros(len(starts), np.int64)
        places[owner] = ends[owner] - dots - 1
        pointed = np.zeros(len(starts), np.int64)
        pointed[owner] = 1
    # a digit at least besides sign and point: numpy reads a lone sign as 0
    first = arr[starts]
    if ((ends - starts - ((first == 45) | (first == 43)) - pointed) < 1).any():
        return None
    m = fromstring(region.translate(table, b"."), np.int64)
    if m is None or len(m) != len(starts):
        return None
    return m, places


def owners(starts: np.ndarray, marks: np.ndarray) -> np.ndarray | None:
    """For each of the sorted positions `marks`, the index of the last of the sorted
    `starts` at or before it (its token); None where a mark comes before every start or
    two marks share a token. One stable sort of the two runs side by side (timsort merges
    them in a linear pass: faster than a binary search of each mark, whose probes miss the
    cache; 23 ms against 33 for 1.5M points): a mark's token is the start just before it."""
    if not len(marks):
        return np.zeros(0, np.int64)
    order = np.argsort(np.concatenate([starts, marks]), kind="stable")
    is_mark = order >= len(starts)
    if is_mark[0] or (is_mark[1:] & is_mark[:-1]).any():
        return None
    return order[np.flatnonzero(is_mark) - 1]


def scaled(m: np.ndarray, exponent: np.ndarray, negative: np.ndarray) -> np.ndarray:
    """m * 10**exponent, exponents within [-22, 22]: one correctly rounded multiplication or
    division of exact doubles (m < 2**53, 10**22 at most), as strtod rounds; -0 kept."""
    low, high = (int(exponent.min()), int(exponent.max())) if len(exponent) else (0, 0)
    if low == high and -22 <= low <= 0:                   # one number of places (%f's 6)
        out = m / _POW10_FLOAT[-low]
    elif high <= 0:                                       # decimals: a division alone
        out = m / _POW10_FLOAT[-exponent]
    else:
        out = m / _POW10_FLOAT[np.maximum(-exponent, 0)]  # one of the two powers is 1:
        out *= _POW10_FLOAT[np.maximum(exponent, 0)]      # one rounding either way
    zero = np.flatnonzero(m == 0)                         # "-0.0" is -0.0
    if len(zero):
        out[zero[negative[zero]]] = -0.0
    return out


def span_indices(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Every index of the spans [start, start + length), span after span, in one gather."""
    return np.repeat(starts - np.cumsum(lengths) + lengths, lengths) + np.arange(int(lengths.sum()))


def read_numbers(region: bytes, arr: np.ndarray, starts: np.ndarray, ends: np.ndarray
                 ) -> np.ndarray | None:
    """read_decimals, where tokens may also carry an exponent ([eE][+-]digits: mantissa and
    exponent read as integers, then one rounding, as read_decimals does), and a few may be
    spelled otherwise (inf, nan, more than 18 characters, an exponent past 22 places): those
    are read by np.array(tokens, float64), as a list of attribute values is, the rest at
    once. None where a token is malformed."""
    other = ends - starts > 18
    letters = np.flatnonzero(arr > 57)      # e, E, inf, nan; other odd bytes fail read_decimals
    if not len(letters) and not other.any():
        parts = _decimal_parts(region, arr, starts, ends)
        if parts is None:
            return None
        if (np.abs(parts[0]) < 2**53).all():
            return scaled(parts[0], -parts[1], arr[starts] == 45)
    owner = np.searchsorted(starts, letters, side="right") - 1
    if len(letters) and _FEW_OTHERS * (np.count_nonzero(other) + len(letters)) <= len(starts):
        other[owner] = True             # few exponents: each read alone, as the other forms
        return _with_others(region, arr, starts, ends, other)
    held = np.bincount(owner, minlength=len(starts))
    e = ((arr[letters] | 32) == 101) & (held[owner] == 1) & (letters > starts[owner]) & \
        (letters < ends[owner] - 1)
    other[owner[~e]] = True
    e_at, e_token = letters[e], owner[e]
    keep = ~other[e_token]
    e_at, e_token = e_at[keep], e_token[keep]
    out = np.empty(len(starts), np.float64)
    plain = ~other
    if plain.any():
        blanked = arr.copy()
        a, z = starts[other], ends[other]
        blanked[span_indices(a, z - a)] = 32
        blanked[e_at] = 32                  # mantissa and exponent: two tokens
        kept = np.flatnonzero(plain)
        token_starts = np.concatenate([starts[kept], e_at + 1])
        token_ends = np.concatenate([ends[kept], ends[e_token]])
        ends_of = np.searchsorted(kept, e_token)        # each exponent's mantissa, in kept
        token_ends[ends_of] = e_at
        order = np.argsort(token_starts, kind="stable")
        parts = _decimal_parts(blanked.tobytes(), blanked, token_starts[order], token_ends[order])
        if parts is None:
            return None
        m, places = np.empty_like(parts[0]), np.empty_like(parts[1])
        m[order], places[order] = parts
        exponent = -places[:len(kept)]
        if len(e_token):
            dots = np.flatnonzero(arr == 46)
            e_of = np.full(len(starts), len(arr))
            e_of[e_token] = e_at
            if (dots > e_of[np.searchsorted(starts, dots, side="right") - 1]).any():
                return None                             # a point in an exponent
            exponent[ends_of] += m[len(kept):]
        far = (np.abs(exponent) > 22) | (np.abs(m[:len(kept)]) >= 2**53)
        if far.any():                                   # beyond exact doubles
            other[kept[far]] = True
        near = ~other[kept]
        values = scaled(m[:len(kept)][near], exponent[near], arr[starts[kept[near]]] == 45)
        out[kept[near]] = values
    values = _odd_tokens(region, starts[other], ends[other])
    if values is None:
        return None
    out[other] = values
    return out


def _odd_tokens(region: bytes, starts: np.ndarray, ends: np.ndarray) -> np.ndarray | None:
    """The tokens [starts, ends) of `region` read one by one by np.array(tokens, float64)
    (strtod's double); None where one is malformed. Python's float() and numpy take digit
    groups ('1_0' as 10), which strtod and the formats do not: such a token is malformed."""
    tokens = [region[a:z] for a, z in zip(starts.tolist(), ends.tolist())]
    if any(b"_" in t for t in tokens):
        return None
    try:
        return np.array(tokens, np.float64)
    except (ValueError, OverflowError):
        return None


_FEW_OTHERS = 8            # tokens per one read alone: fewer such tokens take _with_others


def _with_others(region: bytes, arr: np.ndarray, starts: np.ndarray, ends: np.ndarray,
                 other: np.ndarray) -> np.ndarray | None:
    """The numbers of tokens [starts, ends) of `region` (`arr` its bytes), the tokens `other`
    (a bool mask: an exponent, inf, nan, more than 18 characters) read one by one by np.array
    (strtod: the double the bulk read gives too), the rest, blanked of them, by read_decimals;
    None where one is malformed. The reader of a few odd tokens for both read_numbers and
    read_separated."""
    if not other.any():
        return read_decimals(region, arr, starts, ends)
    out = np.empty(len(starts), np.float64)
    a, z = starts[other], ends[other]
    values = _odd_tokens(region, a, z)
    if values is None:
        return None
    out[other] = values
    plain = ~other
    if plain.any():
        blanked = arr.copy()
        blanked[span_indices(a, z - a)] = 32
        values = read_decimals(blanked.tobytes(), blanked, starts[plain], ends[plain])
        if values is None:
            return None
        out[plain] = values
    return out


_SEPARATED_CHUNK = 1 << 18       # bytes: a chunk's temporaries stay in the cache
_SEPARATED_SMALL = 1 << 12       # a shorter list goes to np.fromstring whole (less overhead)
_NUMBER_BYTES = b"-+.0123456789eE \t\n\r\f\v"     # what strtod reads, blanks as it skips


@functools.lru_cache(maxsize=None)
def _separated_table(separator: bytes) -> bytes:
    """A translate table: the separator a blank, number bytes themselves, any other byte an
    'x' (which no reading below takes for a number: the list is then refused)."""
    return bytes(32 if i == separator[0] else i if i in _NUMBER_BYTES else 120
                 for i in range(256))


def read_separated(body: bytes, floats: bool, separator: bytes = b",", start: int = 0,
                   end: int | None = None) -> np.ndarray | None:
    """The numbers of `body[start:end]`, a list of them with `separator` between (blanks
    around allowed), each item exactly one number: float64 (`floats`) or int64; None where an
    item is empty, holds two numbers, is malformed or holds a byte of no number (nan and inf
    included). The values are strtod's (exact), read in chunks that stay in the cache (each
    sliced from `body`: the list is never copied whole), by `read_decimals` (numpy's integer
    parsing), the few tokens of other forms (an exponent, more than 18 characters) by float()
    one by one."""
    table = _separated_table(separator)
    end = len(body) if end is None else end
    dtype = np.float64 if floats else np.int64
    if end - start <= _SEPARATED_SMALL:
        part = body[start:end]
        values = fromstring(part.translate(table), dtype)
        ok = values is not None and len(values) == part.count(separator) + 1
        return values if ok else None
    out = np.empty(body.count(separator, start, end) + 1, dtype)
    a, k = start, 0
    while a < end:
        z = body.find(separator, a + _SEPARATED_CHUNK, end) if a + _SEPARATED_CHUNK < end else -1
        z = end if z < 0 else z
        items = body.count(separator, a, z) + 1
        region = body[a:z].translate(table)
        values = _read_chunk(region) if floats else fromstring(region, np.int64)
        if values is None or len(values) != items or k + items > len(out):
            return None
        out[k:k + items] = values
        k += items
        a = z + 1
    return out if k == len(out) else None            # short: an empty last item


def _read_chunk(region: bytes) -> np.ndarray | None:
    """The numbers of a blank-separated region: `_with_others`, the tokens read_decimals
    cannot read (an exponent, more than 18 characters) the ones set aside; numpy's own float
    parsing where they are many, or where read_decimals refuses the rest (more digits than a
    double holds exactly)."""
    arr = np.frombuffer(region, np.uint8)
    word = arr > 32
    edges = np.flatnonzero(np.diff(word, prepend=False, append=False))
    starts, ends = edges[0::2], edges[1::2]
    if not len(starts):
        return np.zeros(0)
    odd = (ends - starts) > 18
    letters = np.flatnonzero(arr > 57)
    if len(letters):
        odd[np.searchsorted(starts, letters, side="right") - 1] = True
    if _FEW_OTHERS * np.count_nonzero(odd) > len(starts):
        return fromstring(region, np.float64)
    values = _with_others(region, arr, starts, ends, odd)
    return fromstring(region, np.float64) if values is None else values


def fromstring(region, dtype) -> np.ndarray | None:
    """All numbers of a buffer, or None where one is malformed. numpy 2 raises for that;
    numpy 1.26 warns and returns a prefix, which the callers' counts then reject (warning
    filters are global state, so only the main thread turns that warning into an error)."""
    try:
        if threading.current_thread() is not threading.main_thread():
            out = np.fromstring(region, dtype=dtype, sep=" ")
            return out if _last_token_whole(region, dtype) else None
        with warnings.catch_warnings():
            warnings.simplefilter("error", DeprecationWarning)
            return np.fromstring(region, dtype=dtype, sep=" ")
    except (ValueError, DeprecationWarning):
        return None


def _last_token_whole(region, dtype) -> bool:
    """Whether the last token of a buffer is one number: numpy 1.26's prefix of a bad token
    ("1 2x" as 1, 2) has the count of the tokens when the bad one is last."""
    tail = region[-256:]
    tail = tail.tobytes() if isinstance(tail, np.ndarray) else tail
    tail = bytes(tail) if isinstance(tail, (bytearray, memoryview)) else tail
    parts = tail.rsplit(None, 1)
    token = parts[-1] if parts else tail[:0]
    if ("_" if isinstance(token, str) else b"_") in token:    # Python's digit groups
        return False
    try:
        if token:
            (float if np.dtype(dtype).kind == "f" else int)(token)
    except ValueError:
        return False
    return True


# ---------------------------------------------------------------------------------------------
# spelling numbers

MAX_DECIMALS = 9
_EXACT_BELOW = 4e6                   # |x| * 10**9 stays below 2**52: rint is exact there
_ROWS = 1 << 19                      # numbers per block: the byte matrix stays ~10 MB
_POW10 = 10 ** np.arange(19, dtype=np.int64)


def shortest_decimals(values) -> np.ndarray:
    """float64 values to spell: a float32 value becomes the decimal of fewest places (up to
    MAX_DECIMALS) that reads back as the same float32 ("1.352135", not the float64 expansion
    "1.3521349430084229"), as a double; others, and float64 input, are kept as they are."""
    a = np.asarray(values)
    x = a.astype(np.float64)
    if a.dtype != np.float32:
        return x
    flat, out = a.reshape(-1), x.reshape(-1).copy()
    todo = np.flatnonzero(np.isfinite(out) & (np.abs(out) < _EXACT_BELOW))
    for places in range(MAX_DECIMALS + 1):
        if not len(todo):
            break
        y = np.round(out[todo], places)
        hit = y.astype(np.float32) == flat[todo]
        out[todo[hit]] = y[hit]
        todo = todo[~hit]
    return out.reshape(a.shape)


def format_number(value: float) -> str:
    """One number in the spelling `spell` gives floats in bulk: "1", "0.25", "-0", "1e-12"."""
    return spell(np.array([float(value)], np.float64), [b""], np.zeros(1, np.int8)).decode()


def format_ten_places(value: float) -> str:
    """%1.10f with trailing zeros and a trailing point removed (id's FS_WriteFloatString)."""
    text = f"{value:.10f}".rstrip("0").rstrip(".")
    return text or "0"           # "-0" stays: it keeps the value's sign, as id's writer does


def spell(values: np.ndarray, prefixes: list[bytes], prefix: np.ndarray,
          newline: bytes = b"", last: np.ndarray | None = None) -> bytes:
    """`prefixes[prefix[i]]` then number i, for each i; `newline` after number i where `last`
    is set. Integer arrays are spelled as integers, floats as described above."""
    out = []
    for a in range(0, len(values), _ROWS):
        sl = slice(a, a + _ROWS)
        out.append(_block(values[sl], prefixes, prefix[sl], newline,
                          None if last is None else last[sl]))
    return b"".join(out)


def _decimals(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(m, d, ok): |x| = m / 10**d exactly as doubles go, for the smallest d; ok is false where
    no d <= MAX_DECIMALS does (those take repr)."""
    ax = np.abs(x)
    ok = ax < _EXACT_BELOW                       # false for nan and inf too
    scaled = np.rint(np.where(ok, ax, 0) * 10.0 ** MAX_DECIMALS)
    ok &= scaled / 10.0 ** MAX_DECIMALS == ax
    m = np.where(ok, scaled, 0).astype(np.int64)
    d = np.where(ok, MAX_DECIMALS, 0).astype(np.int64)
    for step in (8, 4, 2, 1):                    # strip trailing zeros, binary search
        q = m // _POW10[step]                    # whole-array steps: no masked writes
        z = (d >= step) & (q * _POW10[step] == m)
        m = np.where(z, q, m)
        d -= z * step
    return m, d, ok


def _digit_columns(q: np.ndarray, width: int, keep: np.ndarray) -> np.ndarray:
    """(width, n) ASCII decimal digits of q >= 0, most significant first; 0 (a hole, removed
    later) where `keep` (width, n) is false."""
    q = q.astype(np.uint32) if len(q) and int(q.max()) < 2**32 else q    # 32-bit division is 3x faster
    out = np.empty((width, len(q)), np.uint8)
    for c in range(width - 1, -1, -1):
        nxt = q // 10
        out[c] = q - nxt * 10
        q = nxt
    out += ord("0")
    out *= keep
    return out


def _block(values, prefixes, prefix, newline, last) -> bytes:
    n = len(values)
    if n == 0:
        return b""
    if values.dtype.kind == "f":
        m, d, ok = _decimals(values)
        negative = np.signbit(values) & ok
    else:
        v = values.astype(np.int64)
        m, d, ok = np.abs(v), np.zeros(n, np.int64), np.ones(n, bool)
        negative = v < 0
    whole = m // _POW10[d]
    frac_width = int(d.max())
    nint = np.maximum(np.searchsorted(_POW10, whole, side="right"), 1)   # digits, at least one
    nint[~ok] = 0
    int_width = int(nint.max()) or 1
    pw = max(len(p) for p in prefixes)
    nl = len(newline)
    # column groups: prefix | sign | whole digits | point | fraction digits | newline; unused
    # cells hold NUL, which no spelling contains, and are deleted in one bytes.translate
    cols = pw + 1 + int_width + (1 + frac_width if frac_width else 0) + nl
    cells = np.empty((cols, n), np.uint8)       # column by column: each write contiguous
    table = np.zeros((pw, len(prefixes)), np.uint8)
    for i, p in enumerate(prefixes):
        if p:
            table[pw - len(p):, i] = np.frombuffer(p, np.uint8)
    cells[:pw] = table[:, prefix]
    c = pw
    cells[c] = negative * np.uint8(ord("-"))
    c += 1
    cells[c:c + int_width] = _digit_columns(
        whole, int_width, np.arange(int_width)[:, None] >= (int_width - nint)[None, :])
    c += int_width
    if frac_width:
        cells[c] = (d > 0) * np.uint8(ord("."))
        c += 1
        left_aligned = (m - whole * _POW10[d]) * _POW10[frac_width - d]
        cells[c:c + frac_width] = _digit_columns(
            left_aligned, frac_width, np.arange(frac_width)[:, None] < d[None, :])
        c += frac_width
    if nl:
        keep = last[None, :] if last is not None else np.zeros((1, n), bool)
        cells[c:] = np.frombuffer(newline, np.uint8)[:, None] * keep
    rows = np.ascontiguousarray(cells.T)
    body = rows.tobytes().translate(None, b"\0")
    bad = np.flatnonzero(~ok)
    if not len(bad):
        return body
    # splice repr spellings where the digits are missing
    ends = np.cumsum((rows != 0).sum(axis=1))
    tail = nl * (last[bad] if last is not None else 0)
    pieces, prev = [], 0
    for i, pos in zip(bad.tolist(), (ends[bad] - tail).tolist()):
        pieces.append(body[prev:pos])
        x = float(values[i])
        pieces.append((repr(x) if x == x else "nan").encode())
        prev = pos
    pieces.append(body[prev:])
    return b"".join(pieces)


# ---------------------------------------------------------------------------------------------
# encodings

_BOMS = ((b"\xef\xbb\xbf", "utf-8-sig"), (b"\xff\xfe", "utf-16-le"), (b"\xfe\xff", "utf-16-be"))


def decode(data: bytes) -> tuple[bytes, str]:
    """The text as UTF-8 bytes (other bytes passed through) and the encoding to write back."""
    for bom, encoding in _BOMS:
        if data.startswith(bom):
            if encoding == "utf-8-sig":
                return data[len(bom):], encoding
            try:
                text = data[len(bom):].decode(encoding)
            except UnicodeDecodeError as e:
                raise ParseError(f"not valid {encoding.upper()}: {e.reason}",
                                 offset=len(bom) + e.start) from None
            return text.encode("utf-8", "surrogateescape"), encoding
    return data, "utf-8"


def encode(text: bytes, encoding: str) -> bytes:
    """`decode`'s inverse: the UTF-8 text in the encoding it was read in, with its BOM."""
    if encoding == "utf-8":
        return text
    if encoding == "utf-8-sig":
        return b"\xef\xbb\xbf" + text
    bom = b"\xff\xfe" if encoding == "utf-16-le" else b"\xfe\xff"
    return bom + text.decode("utf-8", "surrogateescape").encode(encoding, "surrogatepass")


# ---------------------------------------------------------------------------------------------
# rewriting unchanged source text

def align(current: list, source: list) -> list:
    """For each current item (compared by value: a frozen form or a fingerprint), the index
    of the source item it stands for, or None (a new one). Unchanged items match wherever they
    moved to; between them, edited ones pair with removed ones in order, so an insertion or a
    deletion leaves the other items' text alone."""
    if len(current) == len(source) and all(a == b for a, b in zip(current, source)):
        return list(range(len(current)))
    out: list = [None] * len(current)
    matcher = SequenceMatcher(None, current, list(source), autojunk=False)
    for op, i1, i2, j1, j2 in matcher.get_opcodes():
        if op in ("equal", "replace"):
            for k in range(min(i2 - i1, j2 - j1)):
                out[i1 + k] = j1 + k
    return out
