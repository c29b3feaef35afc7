"""Names between fixed-size byte fields (C strings) and scene strings."""

from __future__ import annotations


def c_string(raw) -> str:
    """The text of a NUL-terminated fixed field: the bytes before the first NUL, as latin-1
    (every byte is a character, so nothing fails to decode)."""
    return bytes(raw).split(b"\0", 1)[0].decode("latin-1")
