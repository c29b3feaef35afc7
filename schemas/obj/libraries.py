"""Files an OBJ or MTL document names, resolved beside the file it was read from: mtllib's
material libraries, texture maps, and the materials the libraries define.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from modelgram.runtime import companions
from modelgram.runtime.companions import access_of
from modelgram.runtime.document import Document
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.lines import FILES, LineGrammar, Statement, read_args
from modelgram.schemas.obj.forms import texture_map


def library_names(args: str, folder) -> list[str]:
    """The files of an `mtllib` line. Names may hold spaces: the whole text when such a file
    exists, else names ending in .mtl (Blender's reading), else one name per token, a
    backslash before a blank keeping it in the name (tinyobjloader's reading)."""
    text = args.strip()
    if not text:
        return []
    if folder is not None and os.path.isfile(Path(folder) / text):
        return [text]
    if text.lower().count(".mtl") > 1 or (" " in text and text.lower().endswith(".mtl")
                                          and folder is not None):
        names = [n.strip() for n in re.findall(r".*?\.mtl(?=\s|$)", text, re.I)]
        if names and all(os.path.isfile(Path(folder) / n) for n in names) if folder else False:
            return names
    return [_ESCAPED_BLANK.sub(r"\1", token) for token in _TOKEN.findall(text)]


_TOKEN = re.compile(r"(?:\\\s|\S)+")
_ESCAPED_BLANK = re.compile(r"\\(\s)")


def referenced_files(doc: Document, grammar: LineGrammar, keywords):
    """(statement, keyword, name, spelled) for each file the `keywords` statements name, where
    `spelled` is the name as the file system reads it (backslashes as folder separators); only
    for a document read from a file."""
    if access_of(doc) is None:
        return
    folder = Path(doc.meta["source"]).parent
    for i, item in enumerate(doc.data.get("statements", [])):
        keyword = item.get("keyword")
        if keyword not in keywords:
            continue
        stmt = grammar.by_keyword.get(keyword)
        if not isinstance(stmt, Statement):
            continue
        if stmt.args == FILES:
            names = library_names(item.get("args", ""), folder)
        elif stmt.args == texture_map:
            value, _ = read_args(grammar, stmt, item.get("args", ""))
            names = [value["file"]] if value and value.get("file") else []
        else:
            names = [item.get("args", "").strip()]
        for name in names:
            yield i, keyword, name, name.replace("\\", "/")


def libraries(doc: Document, grammar: LineGrammar, keyword: str):
    """(statement, name, library or Refused) for each library the `keyword` statements name."""
    for i, _, name, spelled in referenced_files(doc, grammar, (keyword,)):
        try:
            yield i, name, companions.read_document(doc, spelled, "mtl")
        except ModelgramError as e:
            yield i, name, e


def library_materials(doc: Document, grammar: LineGrammar, keyword: str):
    """Material names the document's libraries define and the libraries read; None for the
    libraries when they cannot be checked (no source file, or a library is unreadable)."""
    from modelgram.schemas.obj import mtl
    entry = next(s.keyword for s in mtl.grammar.statements if getattr(s, "section", False))
    if access_of(doc) is None:
        return set(), None
    names, read = set(), []
    for _, name, library in libraries(doc, grammar, keyword):
        if isinstance(library, ModelgramError):
            return set(), None
        read.append(name)
        names.update(it.get("args", "").strip() for it in library.data["statements"]
                     if it.get("keyword") == entry)
    return names, read
