"""How messages say a count: "1 error", "2 errors", "0 errors"."""

from __future__ import annotations


def counted(n: int, one: str, many: str | None = None) -> str:
    """`n` and the noun in the number it needs (`many` defaults to `one` + "s")."""
    return f"{n} {one if n == 1 else (many or one + 's')}"
