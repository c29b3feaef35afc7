"""The format-level document: everything a file holds, as the grammar names it.

`data` maps the grammar's field names to values (ints, bytes, numpy arrays for bulk blocks);
`meta` is the engine's bookkeeping (the layout found on parse, findings, the source path) and
never part of equality. Decoded views of the format (positions, normals, uvs) are methods
looked up in the format's registration: `doc.view("positions")`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(eq=False)
class Document:
    format: str
    data: dict[str, Any]
    meta: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.data[key] = value

    def __contains__(self, key: str) -> bool:
        return key in self.data

    @property
    def spec(self):
        from modelgram.runtime import registry
        return registry.get(self.format)

    def view(self, name: str, *args, **kwargs):
        """A decoded view declared by the format (e.g. 'positions', 'normals', 'uvs')."""
        views = self.spec.views
        if name not in views:
            raise KeyError(f"{self.format} has no view {name!r} (it has {', '.join(views)})")
        return views[name](self, *args, **kwargs)

    def content(self) -> dict[str, Any]:
        """The data without the fields the engine derives (counts, offsets, sizes, magic; a
        version left out counts as the expected one): what two documents must share to
        describe the same file."""
        return self.spec.engine_module().content(self.spec.grammar, self.data)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Document):
            return NotImplemented
        return self.format == other.format and same_value(self.content(), other.content())

    def without(self, *names: str) -> "Document":
        """A copy without the named fields (to show that build derives them)."""
        return Document(self.format, {k: v for k, v in self.data.items() if k not in names},
                        dict(self.meta))

    def __repr__(self) -> str:
        parts = []
        for k, v in self.data.items():
            if isinstance(v, np.ndarray):
                parts.append(f"{k}=<{len(v)} x {v.dtype.itemsize} B>")
            elif isinstance(v, (list, tuple)):
                parts.append(f"{k}=[{len(v)}]")
            else:
                parts.append(f"{k}={v!r}")
        return f"Document({self.format}: {', '.join(parts)})"


# doc.meta key set while the validator's rules run on a document (none edits it then):
# engines may skip checking that it is unedited (xml.pristine)
FROZEN = "frozen"


def _same_bytes(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two arrays of one dtype and shape hold the same bytes: compared as unsigned
    integers in place (a copy of each as bytes costs eight times as much), as bytes where the
    dtype cannot be viewed so (objects)."""
    if a.nbytes < 1 << 16:                      # small: the copies cost less than the calls
        return np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()
    try:
        words = np.uint64 if a.dtype.itemsize % 8 == 0 else np.uint8
        return bool(np.array_equal(np.ascontiguousarray(a).reshape(-1).view(words),
                                   np.ascontiguousarray(b).reshape(-1).view(words)))
    except (TypeError, ValueError):
        return np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()


def same_value(a: Any, b: Any) -> bool:
    """Deep equality where arrays compare by dtype, shape and bytes (so NaN == NaN, -0 != 0).
    An explicit stack, not recursion: a document nests as deep as its file."""
    pending = [(a, b)]
    while pending:
        a, b = pending.pop()
        if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
            if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)) or \
                    a.dtype != b.dtype or a.shape != b.shape or not _same_bytes(a, b):
                return False
        elif isinstance(a, dict) and isinstance(b, dict):
            if a.keys() != b.keys():
                return False
            pending.extend((a[k], b[k]) for k in a)
        elif isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
            if len(a) != len(b):
                return False
            pending.extend(zip(a, b))
        elif not (type(a) is type(b) and a == b):
            return False
    return True
