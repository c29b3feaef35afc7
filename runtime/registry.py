"""The format registry. Each module in `schemas/` ends with one `register(FormatSpec(...))`;
nothing central lists the formats. Modules are imported on first use, so `import modelgram`
stays light."""

from __future__ import annotations

import importlib
import pkgutil
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

from modelgram.runtime import allocator
from modelgram.runtime.errors import FormatNotFound

HEAD = 4096          # bytes of a file that content detection looks at


@dataclass(frozen=True)
class OtherForm:
    """Another encoding of a format that modelgram neither reads nor writes, and the tool
    that turns one into the other. A file in it, given or named by a model, gets a message
    saying what it is and the command that makes the form modelgram reads, not a parse error."""

    title: str                        # what it is, as a message names it
    extension: str                    # lower case, with the dot
    magic: tuple[bytes, ...] = ()     # its first bytes, any of these
    tool: str = ""                    # the command turning file {source} into file {target}

    def holds(self, head: bytes) -> bool:
        return any(head.startswith(m) for m in self.magic)

    def named(self, name: str | None) -> bool:
        return bool(name) and str(name).lower().endswith(self.extension)


class OtherFormError(FormatNotFound):
    """A file in a format's other form (OtherForm); validate reports it as FORMAT_UNKNOWN."""

    code = "FORMAT_UNKNOWN"

# engine name -> the module implementing runtime.engine.Engine
ENGINES = {"binary": "modelgram.runtime.binary", "text": "modelgram.runtime.text",
           "lines": "modelgram.runtime.lines", "xml": "modelgram.runtime.xml"}


@dataclass(frozen=True)
class FormatSpec:
    id: str
    title: str
    extensions: tuple[str, ...]           # lower case, with the dot: (".md2",)
    engine: str                           # key of ENGINES
    grammar: Any
    magic: bytes | None = None            # content at offset 0 that identifies the format
    sniff: Callable[[bytes], bool] | None = None   # for formats without magic
    limits: tuple = ()                    # runtime.rules.Limit
    rules: tuple = ()                     # other runtime.rules checks
    codes: tuple = ()                     # every Code it can emit; default: its rules' codes
    profiles: dict[str, frozenset[str]] = field(default_factory=dict)   # name -> limit tiers
    default_profile: str = "default"
    views: dict[str, Callable] = field(default_factory=dict)
    scene: str | None = None              # module with to_scene(doc) / from_scene(scene)
    can_read: bool = True
    can_write: bool = True
    can_validate: bool = True
    spec_note: str = ""                   # spec_notes/<file>
    other_forms: tuple[OtherForm, ...] = ()   # encodings of it modelgram does not read
    pair: tuple[str, str] | None = None   # (a target id, a format written beside this one):
                                          # the mesh file and its animations' files together

    def __post_init__(self):
        if not self.codes:     # every code the format's limits and rules can emit
            object.__setattr__(self, "codes", tuple(
                c for r in (*self.limits, *self.rules) for c in r.codes()))

    def engine_module(self):
        return importlib.import_module(ENGINES[self.engine])

    @property
    def writes_scenes(self) -> bool:
        """Whether its scene mapping has a writer (`from_scene`): a mapping may read only."""
        return self.scene is not None and hasattr(self.scene_module(), "from_scene")

    def scene_writer(self):
        """The scene module, which must write scenes (else UnsupportedOperation)."""
        module = self.scene_module()
        if not hasattr(module, "from_scene"):
            from modelgram.runtime.errors import UnsupportedOperation
            raise UnsupportedOperation(f"{self.id}: its scene mapping reads only; writing a "
                                       "scene into it is not done (its documents are written "
                                       "by modelgram.write)")
        return module

    def scene_module(self):
        if not self.scene:
            from modelgram.runtime.errors import UnsupportedOperation
            raise UnsupportedOperation(f"{self.id} has no scene mapping")
        try:
            return importlib.import_module(self.scene)
        except ModuleNotFoundError as e:
            from modelgram.runtime.errors import UnsupportedOperation
            raise UnsupportedOperation(f"{self.id}: scene mapping {self.scene} is missing ({e})") from None

    def parse(self, data: bytes, *, max_depth: int | None = None, scene_only: bool = False,
              name: str | None = None):
        """The document of `data`. `max_depth` overrides how deep the grammar lets elements
        nest (the XML formats: deep node hierarchies are real), None keeps its own limit.
        `scene_only`: the data alone, for a scene mapping, where the engine reads that
        faster (`parse_for_scene`); such a document is not written back byte for byte.
        Data in one of the format's other forms is an OtherFormError saying how to convert
        it (`name`: the file's, for the command)."""
        grammar = self._grammar(data, max_depth, name)
        engine = self.engine_module()
        read = getattr(engine, "parse_for_scene", engine.parse) if scene_only else engine.parse
        return read(grammar, data, self.id)

    def parse_file_for_scene(self, path, head: bytes, *, max_depth: int | None = None,
                             name: str | None = None):
        """`parse(data, scene_only=True)` of the file at `path` (`head`: its first bytes),
        where the engine reads a large file in bounded pieces (its `parse_file_for_scene`:
        the memory of the values, not of the file); None where it does not, and the caller
        reads the bytes whole for `parse`."""
        engine = self.engine_module()
        read = getattr(engine, "parse_file_for_scene", None)
        if read is None:
            return None
        return read(self._grammar(head, max_depth, name), path, self.id)

    def _grammar(self, head, max_depth, name):
        """The grammar a parse uses (nesting deepened or not), once data in one of the
        format's other forms is refused."""
        allocator.tune()
        for form in self.other_forms:
            if form.holds(bytes(head[:64])):
                raise OtherFormError(unread_message(self, form, name), file=name)
        grammar = self.grammar
        if max_depth is not None and hasattr(grammar, "max_depth"):
            grammar = replace(grammar, max_depth=max_depth)
        return grammar

    def build(self, doc) -> bytes:
        return self.engine_module().build(self.grammar, doc)

    def build_pieces(self, doc) -> list:
        """The file as bytes-like pieces to write in turn (an engine's `build_pieces`, where it
        has one: no copy of the whole file is made), else [build's bytes]."""
        engine = self.engine_module()
        if hasattr(engine, "build_pieces"):
            return engine.build_pieces(self.grammar, doc)
        return [engine.build(self.grammar, doc)]

    def matches(self, head: bytes) -> bool:
        if self.magic is not None:
            return head.startswith(self.magic)
        return bool(self.sniff and self.sniff(head))


_FORMATS: dict[str, FormatSpec] = {}
_loaded = False


_ORIGINS: dict[str, str] = {}             # format id -> the module that registered it


def register(spec: FormatSpec) -> FormatSpec:
    if spec.id in _FORMATS and _FORMATS[spec.id] is not spec:
        raise ValueError(f"format {spec.id!r} registered twice")
    _FORMATS[spec.id] = spec
    _ORIGINS[spec.id] = sys._getframe(1).f_globals.get("__name__", "")
    return spec


def origin(format_id: str) -> str:
    """The module whose import registered the format."""
    _load_all()
    return _ORIGINS[format_id]


def _index() -> tuple:
    """(id, package, extensions, magic) of the built-in formats (codegen/format_index.py,
    generated from the registrations): which package to import for a name or a magic, without
    importing the others."""
    try:
        from modelgram.codegen.format_index import FORMATS
    except ImportError:            # pragma: no cover - the generated file is committed
        return ()
    return FORMATS


def _load_one(package: str, format_id: str) -> FormatSpec | None:
    importlib.import_module(package)
    return _FORMATS.get(format_id)


def _load_all() -> None:
    global _loaded
    if _loaded:
        return
    import modelgram.schemas as pkg
    for info in pkgutil.iter_modules(pkg.__path__):
        if not info.name.startswith("_"):
            importlib.import_module(f"{pkg.__name__}.{info.name}")
    _loaded = True


def formats() -> list[FormatSpec]:
    _load_all()
    return sorted(_FORMATS.values(), key=lambda s: s.id)


def get(name: str) -> FormatSpec:
    """A format by id or extension ('md2', '.md2', 'MD2'), importing only its package when
    the index knows it."""
    key = name.lower().strip()
    if key in _FORMATS:
        return _FORMATS[key]
    ext = key if key.startswith(".") else "." + key
    for fmt, package, extensions, _ in _index():
        if key == fmt or ext in extensions:
            spec = _load_one(package, fmt)
            if spec is not None:
                return spec
    _load_all()
    if key in _FORMATS:
        return _FORMATS[key]
    for spec in _FORMATS.values():
        if ext in spec.extensions:
            return spec
    known = ", ".join(sorted(_FORMATS))
    for spec, form in _other_forms():
        if ext == form.extension:
            raise OtherFormError(f"{form.extension} is {form.title}, which modelgram neither "
                                 f"reads nor writes; {spec.id} ({spec.extensions[0]}) is the "
                                 f"form it reads and writes (known: {known})")
    raise FormatNotFound(f"unknown format {name!r} (known: {known})")


def detect(head: bytes, filename: str | None = None) -> FormatSpec:
    """Content first (a magic number, then the sniffing rules), the file name's extension
    second. A magic number is found in the index: only that format's package is imported."""
    for fmt, package, _, magic in _index():
        if magic is not None and head.startswith(magic):
            spec = _load_one(package, fmt)
            if spec is not None and spec.matches(head):
                return spec
    _load_all()
    specs = formats()
    for spec in [s for s in specs if s.magic is not None] + [s for s in specs if s.magic is None]:
        if spec.matches(head):
            return spec
    if filename:
        suffixes = [s.lower() for s in Path(filename).suffixes]
        for n in range(len(suffixes), 0, -1):
            ext = "".join(suffixes[-n:])
            for spec in formats():
                if ext in spec.extensions:
                    return spec
    found = other_form(head, filename)
    if found:
        raise OtherFormError(unread_message(*found, filename), file=filename)
    raise FormatNotFound("no registered format matches this file", file=filename)


def pairs() -> dict[str, tuple[str, str]]:
    """Targets written as two formats together: id -> (the mesh format, the animation one)."""
    return {spec.pair[0]: (spec.id, spec.pair[1]) for spec in formats() if spec.pair}


def _other_forms():
    _load_all()
    return [(spec, form) for spec in formats() for form in spec.other_forms]


def other_form(head: bytes, name: str | None = None) -> tuple[FormatSpec, OtherForm] | None:
    """The format and other form a file is in, by its first bytes, else by its name."""
    forms = _other_forms()
    return next(((s, f) for s, f in forms if f.holds(head)), None) or \
        next(((s, f) for s, f in forms if f.named(name)), None)


def readable_name(spec: FormatSpec, form: OtherForm, name: str) -> str:
    """The name of the file in the form modelgram reads (robot.x -> robot.x.xml)."""
    stem = name[:-len(form.extension)] if form.named(name) else name
    return stem + spec.extensions[0]


def unread_message(spec: FormatSpec, form: OtherForm, name: str | None) -> str:
    shown = Path(name).name if name else "the file"
    readable = readable_name(spec, form, shown) if name else f"x{spec.extensions[0]}"
    how = form.tool.format(source=shown if name else f"x{form.extension}", target=readable)
    return (f"{shown} is {form.title}, which modelgram does not read; convert it to {spec.id} "
            f"({spec.extensions[0]}) first: {how}")


def unwritten_message(spec: FormatSpec, form: OtherForm, name: str) -> str:
    shown = Path(name).name
    readable = readable_name(spec, form, shown)
    return (f"{shown} would be {form.title}, which modelgram does not write; write "
            f"{readable} ({spec.id}), then {form.tool.format(source=readable, target=shown)}")
