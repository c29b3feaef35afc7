"""Companion files: the files a model names beside it (material libraries, textures,
skeletons, imported scripts), resolved and read only where that is safe on untrusted input.

A name resolves against the folder of the file that names it. It must stay inside the model's
folder tree (unless the user allows more), name a regular file (os.stat before any open: no
FIFO, device or socket) and hold at most a size cap. A refusal is a `Refused` carrying the
finding code that reports it, never an OSError or a ValueError.
"""

from __future__ import annotations

import errno
import os
import stat
from dataclasses import dataclass
from pathlib import Path

from modelgram.runtime.errors import ModelgramError

DEFAULT_MAX_BYTES = 64 << 20
META = "companion_access"       # doc.meta key: the Access the document was read under
# scene.metadata key: one line for each companion a scene mapping could not use (missing,
# refused, broken, or in a form modelgram does not read) and what the scene lacks for it;
# `load` callers say them (convert warns, info prints them on stderr)
UNREAD = "unread"
SHOWN = 80                      # characters of a name a message quotes
ABSENT = "does not exist"

# codes of refusals; "" is a missing or unreadable file, which the caller's own code reports
OUTSIDE, NOT_REGULAR, TOO_LARGE, BAD_NAME = ("LINK_OUTSIDE", "LINK_NOT_REGULAR",
                                             "LINK_TOO_LARGE", "LINK_NAME")

_KINDS = ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


@dataclass(frozen=True)
class Access:
    """Where a model's companions may be read from: inside `root` (the model's folder) unless
    `allow_outside`, and at most `max_bytes` each; parsed with the model's `max_depth`."""

    root: Path | None = None
    allow_outside: bool = False
    max_bytes: int = DEFAULT_MAX_BYTES
    max_depth: int | None = None


class Refused(ModelgramError):
    """A companion that is not read; `code` is the finding that says why ("" when missing)."""

    def __init__(self, code: str, reason: str, name: str):
        super().__init__(reason, file=shown(name))
        self.code = code


def shown(name: str) -> str:
    """A name as a message quotes it: long ones cut."""
    return name if len(name) <= SHOWN else f"{name[:SHOWN]}... ({len(name)} characters)"


def granted(path, allow_outside: bool = False, max_bytes: int = DEFAULT_MAX_BYTES,
            max_depth: int | None = None) -> Access:
    """The access of a model read from `path`: its own folder tree."""
    return Access(Path(os.path.realpath(Path(path).parent)), allow_outside, max_bytes, max_depth)


def access_of(doc) -> Access | None:
    """The access a document's companions are read under (None: not read from disk)."""
    given = doc.meta.get(META)
    if given is not None:
        return given
    source = doc.meta.get("source")
    return granted(source) if source else None


def _inside(path: str, root: Path) -> bool:
    return Path(path) == root or root in Path(path).parents


def locate(folder, name: str, access: Access) -> Path:
    """The regular file `name` names from `folder`, checked without opening it; Refused."""
    if "\0" in name:
        raise Refused(BAD_NAME, "the name holds a NUL byte", name)
    if os.path.isabs(name) and not access.allow_outside:
        raise Refused(OUTSIDE, "an absolute path, outside the model's folder", name)
    try:
        real = os.path.realpath(Path(folder) / name) if access.root is not None else \
            os.fspath(Path(folder) / name)      # no tree to stay in: no links to resolve
        if not access.allow_outside and access.root is not None \
                and not _inside(real, access.root):
            raise Refused(OUTSIDE, "outside the model's folder", name)
        info = os.stat(real)
    except FileNotFoundError:
        raise Refused("", ABSENT, name) from None
    except OSError as e:
        if e.errno == errno.ENAMETOOLONG:
            raise Refused(BAD_NAME, "the name is longer than the system allows", name) from None
        raise Refused("", f"cannot be read ({e.strerror or e})", name) from None
    except ValueError as e:
        raise Refused(BAD_NAME, f"not a file name ({e})", name) from None
    if stat.S_ISDIR(info.st_mode):
        raise Refused("", "is a directory", name)
    if not stat.S_ISREG(info.st_mode):
        kind = next((k for test, k in _KINDS if test(info.st_mode)), "not a regular file")
        raise Refused(NOT_REGULAR, f"{kind}, not a regular file", name)
    if info.st_size > access.max_bytes:
        raise Refused(TOO_LARGE, f"{info.st_size} bytes, over the {access.max_bytes} a "
                      "companion file may hold", name)
    return Path(real)


def read(folder, name: str, access: Access) -> bytes:
    """The bytes of companion `name` (see `locate`); opened without blocking and read to at
    most the cap, so a file swapped after the check cannot hang or flood the reader."""
    path = locate(folder, name, access)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as e:
        raise Refused("", f"cannot be read ({e.strerror or e})", name) from None
    with os.fdopen(fd, "rb") as f:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise Refused(NOT_REGULAR, "not a regular file", name)
        # the size it has, then (grown since) more up to the cap: a read of the cap at once
        # would allocate the cap first (64 MiB for a 1 KiB script)
        data = f.read(min(info.st_size, access.max_bytes) + 1)
        if len(data) > info.st_size:
            data += f.read(access.max_bytes + 1 - len(data))
    if len(data) > access.max_bytes:
        raise Refused(TOO_LARGE, f"over the {access.max_bytes} bytes a companion file may "
                      "hold", name)
    return data


def _beside(doc, name: str, folder):
    """The folder `name` resolves from (default: beside `doc`'s file) and `doc`'s access."""
    access = access_of(doc)
    if access is None:
        raise Refused("", "the document was not read from a file", name)
    return (folder if folder is not None else Path(doc.meta["source"]).parent), access


def check(doc, name: str, folder=None) -> Path:
    """The regular file companion `name` of `doc` names (see `locate`), unopened."""
    folder, access = _beside(doc, name, folder)
    return locate(folder, name, access)


def read_document(doc, name: str, format: str, folder=None):
    """Companion `name` of `doc` parsed as `format`, read under `doc`'s access from `folder`
    (default: beside `doc`'s file); it keeps that access for the files it names in turn, and
    is read for a scene alone when `doc` was."""
    from modelgram.runtime import registry
    folder, access = _beside(doc, name, folder)
    data = read(folder, name, access)
    path = Path(folder) / name
    try:
        companion = registry.get(format).parse(data, max_depth=access.max_depth,
                                               scene_only=doc.meta.get("scene_only", False),
                                               name=str(path))
    except ModelgramError as e:
        e.file = e.file or str(path)
        raise
    companion.meta.update({"source": str(path), META: access})
    return companion
