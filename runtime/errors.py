"""modelgram's own exceptions: every failure a user sees is one of these, with a location."""

from __future__ import annotations


class ModelgramError(Exception):
    """Base class. Carries where the problem is: file, JSON-pointer path, byte offset or line:column."""

    def __init__(self, message: str, *, path: str = "", offset: int | None = None,
                 line: int | None = None, column: int | None = None, file: str | None = None):
        super().__init__(message)
        self.message = message
        self.path = path
        self.offset = offset
        self.line = line
        self.column = column
        self.file = file

    def where(self) -> str:
        parts = []
        if self.file:
            parts.append(str(self.file))
        if self.offset is not None:
            parts.append(f"offset {self.offset}")
        if self.line is not None:
            parts.append(f"{self.line}:{self.column or 0}")
        if self.path:
            parts.append(self.path)
        return ", ".join(parts)

    def __str__(self) -> str:
        where = self.where()
        return f"{self.message} ({where})" if where else self.message


class ParseError(ModelgramError):
    """The bytes or text cannot be read as the format claims. `code`: the finding validate
    reports it as."""

    def __init__(self, message: str, *, code: str = "STRUCT_UNREADABLE", **where):
        super().__init__(message, **where)
        self.code = code


class BuildError(ModelgramError):
    """A document cannot be written: wrong types, shapes, or values out of a field's range."""


class LimitError(BuildError):
    """A scene or document exceeds a format limit; raised before anything is written."""

    def __init__(self, message: str, findings=(), **kw):
        super().__init__(message, **kw)
        self.findings = list(findings)


class FormatNotFound(ModelgramError):
    """No registered format matches a name, an extension or a file's content."""


class UnsupportedOperation(ModelgramError):
    """The format does not support what was asked (e.g. writing a read-only format)."""
