"""What an engine is: the module a format's `FormatSpec.engine` names in `registry.ENGINES`
(binary, text, lines, xml). Each implements `Engine` as module-level functions, every one
taking the format's grammar first; nothing calls an engine by any other way.

A locator is how findings get their location without a rule knowing the engine. Every
engine's `locator(grammar, doc)` returns a `Locate`, called with one shape:

    locate(scope, block, record, inner) -> location or None

- `scope`: JSON pointer of the part that holds the block ("" for the document, "/surfaces/2",
  "/statements/4").
- `block`: the name of a run of records in it ("triangles", "verts", "statements", "sizes"),
  or None for a field of the scope, named by `record` ("num_frames", "args").
- `record`: the record's number in the block (flat for blocks of several dimensions), or the
  field's name.
- `inner`: where inside the record or field, 0 (or None) for its start: a byte for binary, a
  token for text and lines (lines: token 0 is the keyword, token k the k-th argument; for the
  field "args", a character of the arguments), the byte of the record's dtype for xml.

The location is what the engine's findings carry: a file offset for binary, (line, column) for
the others. A `Locate` also has `dtype(scope, block)`: the record dtype of a block (binary)
or None.

The lines engine's blocks: "statements" (in scope ""), and in scope "/statements/<i>" the
item's rows ("values", "sizes"), its corners ("index", by flat corner number) and the field
"args" (inner: a character of the arguments). So a rule locates a finding by the parts of the
path it reports.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from modelgram.runtime.document import Document


class Locate(Protocol):
    def __call__(self, scope: Any, block: str | None = None, record: Any = None,
                 inner: int | None = None) -> Any: ...

    def dtype(self, scope: str, block: str) -> np.dtype | None: ...


class Engine(Protocol):
    """The functions of an engine module. `grammar` is the format's grammar object."""

    def parse(self, grammar: Any, data: bytes, fmt_id: str) -> Document:
        """The document of a file's bytes; raises ParseError (with its location) when the
        bytes cannot be read. Structural findings go to doc.meta["findings"]."""

    def build(self, grammar: Any, doc: Document) -> bytes:
        """The file's bytes, derived fields computed; a parsed document's untouched parts
        written as they were read. Raises BuildError."""

    # optional: build_pieces(grammar, doc) -> list of bytes-like pieces whose join is build's
    # bytes, written in turn by save (runtime/registry.py FormatSpec.build_pieces)

    def coerce(self, grammar: Any, data: dict) -> dict:
        """Plain data (from JSON) as the document data a parse gives (arrays, dtypes)."""

    def content(self, grammar: Any, data: dict) -> dict:
        """The data without what build derives: what two documents of one file share."""

    def complete(self, grammar: Any, doc: Document) -> Document:
        """The document as its file would hold it (a built document parsed again), so that
        rules and locators see derived fields and source positions; a parsed one as it is."""

    def locator(self, grammar: Any, doc: Document) -> Locate:
        """The document's `Locate` (see the module docstring)."""
