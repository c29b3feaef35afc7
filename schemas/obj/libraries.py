"""Files an OBJ or MTL document names, resolved beside the file it was read from: mtllib's
material libraries, texture maps, and the materials the libraries define.
"""

from __future__ import annotations

import re
from pathlib import Path

from modelgram.runtime.document import Document
from modelgram.runtime.lines import FILES, LineGrammar, Statement, read_args
from modelgram.schemas.obj.forms import texture_map


def library_names(args: str, folder) -> list[str]:
    """The files of an `mtllib` line. Names may hold spaces: the whole text when such a file
    exists, else names ending in .mtl (Blender's reading), else one name per token."""
    text = args.strip()
    if not text:
        return []
    if folder is not None and (Path(folder) / text).is_file():
        return [text]
    if text.lower().count(".mtl") > 1 or (" " in text and text.lower().endswith(".mtl")
                                          and folder is not None):
        names = [n.strip() for n in re.findall(r".*?\.mtl(?=\s|$)", text, re.I)]
        if names and all((Path(folder) / n).is_file() for n in names) if folder else False:
            return names
    return text.split()


def _folder(doc: Document):
    source = doc.meta.get("source")
    return Path(source).parent if source else None


def referenced_files(doc: Document, grammar: LineGrammar, keywords):
    """(statement, keyword, name, path) for each file the `keywords` statements name."""
    folder = _folder(doc)
    if folder is None:
        return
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
            yield i, keyword, name, folder / name.replace("\\", "/")


def library_materials(doc: Document, grammar: LineGrammar, keyword: str):
    """Material names the document's libraries define and the libraries read; None for the
    libraries when they cannot be checked (no source file, or a library is unreadable)."""
    from modelgram.runtime import api
    from modelgram.runtime.errors import ModelgramError
    from modelgram.schemas.obj import mtl
    entry = next(s.keyword for s in mtl.grammar.statements if getattr(s, "section", False))
    folder = _folder(doc)
    if folder is None:
        return set(), None
    names, libraries = set(), []
    for _, _, name, path in referenced_files(doc, grammar, (keyword,)):
        try:
            library = api.read(path, format="mtl")
        except ModelgramError:
            return set(), None
        libraries.append(name)
        names.update(it.get("args", "").strip() for it in library.data["statements"]
                     if it.get("keyword") == entry)
    return names, libraries
