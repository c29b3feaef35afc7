"""Numbers spelled as text, a whole array at a time (the text engine's writer).

Python's `%` formatting costs ~0.2 us a number: two seconds for a 1M-triangle OBJ. Here the
digits of every number are computed with numpy (repeated division by ten), laid out in a byte
matrix together with the separators that go before them, and the used cells are taken with one
boolean index.

Floats are spelled in the shortest fixed-point form with at most `MAX_DECIMALS` decimals that
reads back as the same double: x is written as m / 10**d for the smallest d with
float(m / 10**d) == x (IEEE division and strtod both round correctly, so the check is exact).
Other values (nan, inf, magnitudes beyond 4e6 or needing more decimals) take Python's repr.
"""

from __future__ import annotations

import numpy as np

MAX_DECIMALS = 9
_EXACT_BELOW = 4e6                   # |x| * 10**9 stays below 2**52: rint is exact there
_ROWS = 1 << 19                      # numbers per block: the byte matrix stays ~10 MB
_POW10 = 10 ** np.arange(19, dtype=np.int64)


def spell_float(value: float) -> str:
    """One number in the same spelling as `spell` gives it in bulk."""
    return spell(np.array([value], np.float64), [b""], np.zeros(1, np.int8)).decode()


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
        z = (d >= step) & (m % _POW10[step] == 0)
        m[z] //= _POW10[step]
        d[z] -= step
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
