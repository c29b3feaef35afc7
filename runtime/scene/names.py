"""Names between fixed-size byte fields (C strings) and scene strings."""

from __future__ import annotations


def c_string(raw) -> str:
    """The text of a NUL-terminated fixed field: the bytes before the first NUL, as latin-1
    (every byte is a character, so nothing fails to decode)."""
    return bytes(raw).split(b"\0", 1)[0].decode("latin-1")


def readable(name: str) -> str:
    """A name read with surrogate escapes (a file's bytes that were no UTF-8: an OBJ from a
    latin-1 exporter) as text, those bytes read as latin-1; any other name as it is. Scene
    names are text every writer can encode."""
    try:
        name.encode("utf-8")
        return name
    except UnicodeEncodeError:
        return name.encode("utf-8", "surrogateescape").decode("latin-1")


def utf8_via_latin1(text: str) -> str:
    """What a grammar of latin-1 text holds so that `text` is written as its UTF-8 bytes
    (an Ogre script naming what a UTF-8 XML names: Ogre compares the bytes)."""
    return text.encode("utf-8", "surrogateescape").decode("latin-1")


def from_latin1(held: str) -> str:
    """Text read as latin-1 whose bytes are UTF-8, as UTF-8 (the reverse of utf8_via_latin1);
    other text as it is."""
    if held.isascii():
        return held
    try:
        return held.encode("latin-1").decode("utf-8")
    except (UnicodeEncodeError, UnicodeDecodeError):
        return held
