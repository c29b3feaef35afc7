"""The catalogue of finding codes, and the Finding itself.

Every code any validator can emit is a `Code` here: the engine's generic codes are declared in
this module, each format's own codes in its schema module's registration. `all_codes()` gathers
both; `codegen/` renders the catalogue into docs/CODES.md.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Severity(enum.IntEnum):
    INFO = 0
    WARNING = 1
    ERROR = 2

    @classmethod
    def parse(cls, text: str) -> "Severity":
        try:
            return cls[text.strip().upper()]
        except KeyError:
            raise ValueError(f"unknown severity {text!r} (use error, warning or info)") from None

    def __str__(self) -> str:
        return self.name.lower()


@dataclass(frozen=True)
class Code:
    """A stable finding code: what it means, how bad by default, which pass emits it."""

    code: str
    severity: Severity
    message: str          # str.format template over the finding's arguments
    pass_name: str        # STRUCTURE, COUNTS, LIMITS, INDEX_RANGE, OFFSETS, ...
    doc: str

    def __call__(self, *, path: str = "", offset: int | tuple | None = None,
                 line: int | None = None, column: int | None = None, **args) -> "Finding":
        if isinstance(offset, tuple):      # a text engine's locator answers (line, column)
            (line, column), offset = offset, None
        return Finding(self.code, self.severity, self.message.format(**args), path, offset,
                       line, column)


@dataclass
class Finding:
    code: str
    severity: Severity
    message: str
    path: str = ""
    offset: int | None = None
    line: int | None = None
    column: int | None = None
    count: int = 1            # identical findings folded into one

    def to_json(self) -> dict:
        return {"code": self.code, "severity": str(self.severity), "message": self.message,
                "path": self.path, "offset": self.offset, "line": self.line,
                "column": self.column, **({"count": self.count} if self.count != 1 else {})}

    def location(self) -> str:
        if self.line is not None:
            return f"{self.line}:{self.column or 0}"
        if self.offset is not None:
            return f"@{self.offset}"
        return ""


E, W, I = Severity.ERROR, Severity.WARNING, Severity.INFO

# Codes of the shared engines, emitted for any format.
GENERIC: tuple[Code, ...] = (
    Code("IO_UNREADABLE", E, "cannot read file: {reason}", "IO",
         "The file could not be opened or read."),
    Code("FORMAT_UNKNOWN", E, "{reason}", "IO",
         "Neither the content nor the extension identify a known format (or they name a "
         "form of one that modelgram does not read, such as a binary form that a tool "
         "converts: the message names the command)."),
    Code("DOCUMENT_UNBUILDABLE", E, "the document cannot be written: {reason}", "STRUCTURE",
         "A document given to validate cannot be built into bytes (wrong types or shapes)."),
    Code("STRUCT_UNREADABLE", E, "{reason}", "STRUCTURE",
         "The stream cannot be parsed past this point (truncated, wrong magic, lying count). "
         "Validation stops here with this one fatal finding."),
    Code("STRUCT_BLOCK_PAST_END", E,
         "{block} ends at byte {stop}, past the declared end {end}", "OFFSETS",
         "A block lies (partly) beyond the end offset the header declares."),
    Code("STRUCT_END_PAST_FILE", E, "declared end {end} is past the end of the file ({size} bytes)",
         "OFFSETS", "The header's end offset points beyond the file: the file is truncated or the "
         "offset lies."),
    Code("STRUCT_END_MISMATCH", W, "declared end {end} is before the file's end ({size} bytes)",
         "OFFSETS", "Bytes follow the header's end offset (trailing data)."),
    Code("STRUCT_BLOCK_BEFORE_SECTION", W,
         "{block} starts at byte {start}, inside or before its section (header ends at {header_end})",
         "OFFSETS", "A relative offset points back into its own section's header or before it."),
    Code("STRUCT_BLOCK_OVERLAP", W, "{block} overlaps {other}", "OFFSETS",
         "Two blocks share bytes; a writer never produces this."),
    Code("STRUCT_UNREFERENCED_BYTES", I, "{size} bytes at {start} belong to no block", "OFFSETS",
         "Bytes that no offset points to; kept so that the file round-trips exactly."),
    Code("STRUCT_DERIVED_MISMATCH", E, "{field} is {value}, the data implies {expected}", "COUNTS",
         "A size or count field disagrees with the data it describes."),
    Code("STRUCT_CONST_MISMATCH", E, "{field} is {value}, expected {expected}", "STRUCTURE",
         "A field with one allowed value (a version number) has another."),
    Code("TEXT_UNKNOWN_STATEMENT", I, "unknown statement {keyword!r}: kept, not interpreted",
         "STRUCTURE", "A line statement whose keyword the grammar does not know. It is kept "
         "and written back, but means nothing to the scene mapping."),
    Code("TEXT_NUMBER", E, "{keyword}: {token!r} is not a number (its valid prefix is used, as "
         "assimp and tinyobjloader do)", "SYNTAX",
         "A number field that is not a well-formed decimal float."),
    Code("TEXT_CORNER", E, "{keyword}: {token!r} is not a corner of the form {forms}", "SYNTAX",
         "An element corner that is not one of the forms the grammar's corner syntax names."),
    Code("XML_SCHEMA", E, "{reason}", "SCHEMA",
         "The XML breaks the format's XSD (schemas/<format>/<id>.xsd): one finding per entry of "
         "libxml2's validation log, at the element's line:column and data pointer."),
    Code("XML_TOO_DEEP", E, "{reason}", "STRUCTURE",
         "The elements nest deeper than the limit (the format's own, 256 unless it declares "
         "another; max_depth= or --max-depth sets it): the file is refused before any walk "
         "over its elements."),
    Code("XML_DOCTYPE_ENTITY", E, "the DOCTYPE declares {declaration}: kept as written, "
         "never expanded or fetched", "STRUCTURE",
         "A DOCTYPE with an entity declaration or an external DTD. modelgram never expands "
         "or fetches it, so what the file means depends on the reader: an error."),
    Code("XML_NUMBER", E, "{element}/@{attribute} is {value!r}, not {expected}", "STRUCTURE",
         "An attribute the grammar binds to a numeric array does not hold a number of its "
         "kind; the cell reads as absent (NaN, or the engine's ABSENT_INT)."),
    Code("XML_ARRAY_VALUE", E, "{element}: {token!r} (value {index}) is not {expected}",
         "STRUCTURE", "A token of an element's text the grammar reads as an array of numbers "
         "or booleans is not one; it reads as absent (NaN, ABSENT_INT or false)."),
    Code("XML_ARRAY_COUNT", E, "{element}/@{attribute} is {value!r}, but its text holds "
         "{actual} values", "COUNTS", "An array element's count attribute disagrees with the "
         "values in its text. modelgram writes the real count when the values change."),
    Code("XML_ID_DUPLICATE", E, "id {value!r} is declared {count} times (first at line {first})",
         "LINKS", "Two elements share an id: a URI fragment naming it is ambiguous."),
    Code("XML_URI_UNRESOLVED", E, "{holder} is {value!r}: no element has that id",
         "LINKS", "A URI fragment (#id) that names no element of the document."),
    Code("XML_SID_UNRESOLVED", W, "{holder} is {value!r}: {reason}", "LINKS",
         "A scoped-identifier path (id/sid/sid.member) whose id or one of whose sids is not "
         "found below the element before it, searched breadth-first."),
    Code("LINK_OUTSIDE", W, "{keyword} names {file!r}: {reason}; reported, not read "
         "(allow_outside=True or --allow-outside reads it)", "LINKS",
         "A companion file (a library, texture, skeleton or import) named by an absolute path, "
         "or by one that leaves the model's folder tree; it is not read."),
    Code("LINK_NOT_REGULAR", W, "{keyword} names {file!r}: {reason}; not read", "LINKS",
         "A companion file that is a FIFO, a device or a socket: reading it could block or "
         "never end, so it is not opened."),
    Code("LINK_TOO_LARGE", W, "{keyword} names {file!r}: {reason}; not read", "LINKS",
         "A companion file larger than the cap (64 MiB unless max_companion_bytes says "
         "otherwise); it is not read."),
    Code("LINK_NAME", W, "{keyword} names {file!r}: {reason}", "LINKS",
         "A companion file name no file can have: a NUL byte, or longer than the system's "
         "limit."),
)


def all_codes() -> dict[str, Code]:
    """Generic codes plus every registered format's codes, by code."""
    from modelgram.runtime import registry

    codes = {c.code: c for c in GENERIC}
    for fmt in registry.formats():
        for c in fmt.codes:
            codes.setdefault(c.code, c)
    return codes


def formats_of(name: str) -> list:
    """The registered formats declaring code `name` (none for a generic code)."""
    from modelgram.runtime import registry

    return [spec for spec in registry.formats() if any(c.code == name for c in spec.codes)]


def close_codes(name: str, n: int = 5) -> list[str]:
    """Known codes spelt most like `name` (a typo's likely meaning), best first."""
    import difflib

    known = all_codes()
    key = name.strip().upper()
    near = difflib.get_close_matches(key, known, n=n, cutoff=0.6)
    return near or [c for c in sorted(known) if key and key in c][:n]


def code(name: str) -> Code:
    for c in GENERIC:
        if c.code == name:
            return c
    codes = all_codes()
    if name in codes:
        return codes[name]
    raise KeyError(name)
