"""The house's rule: `runtime/` is what every format shares, so no engine module names a
format. A format's words are its id, its family's name, and the words only its grammar spells
(its keywords, element and attribute names, spec vocabulary); runtime code may not hold them
outside docstrings and comments."""

from __future__ import annotations

import ast
import dataclasses
import builtins
import keyword
import io
import re
import tokenize
from pathlib import Path

import pytest

from modelgram.runtime import catalogue, registry
from modelgram.runtime.convert import Holds

REPO = Path(__file__).resolve().parents[1]
SCHEMAS, RUNTIME = REPO / "schemas", REPO / "runtime"
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
SCENE = REPO / "runtime" / "scene" / "__init__.py"
PYTHON_NAMES = {"obj"}        # Python's customary name for "an object", not the format
# Words some grammar alone spells that name no format: the engines' document keys that
# grammars' views and rules address (the text engine's "statements" and "body", the line
# engine's "keyword", "args" and "form", a spec's "profiles"), difflib's "equal" opcode,
# numpy's "stable" sort, the triangle "strip" of the scene's topology, XML Schema's "true",
# the runtime's Document (FBX has a node of that name), a tree's "children" (FBX 5.x has a
# Children node), a command's "output" (COLLADA's sampler input OUTPUT).
SHARED_WORDS = {"statements", "body", "keyword", "args", "form", "count", "profiles", "equal",
                "stable", "strip", "true", "document", "children", "output"}


def words(text: str) -> set[str]:
    """Identifiers in `text`, whole and split at underscores, lower case."""
    out = set()
    for name in IDENTIFIER.findall(text):
        out.add(name.lower())
        out.update(part.lower() for part in name.split("_") if part)
    return out


def grammar_words(family: Path) -> set[str]:
    """Every word a format family's grammar modules and schema files spell."""
    found = {family.name}
    for module in family.glob("*.py"):
        tree = ast.parse(module.read_text(encoding="utf-8"))
        lookups = {id(key) for key in document_keys(tree)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and IDENTIFIER.fullmatch(node.value) and id(node) not in lookups:
                found.add(node.value.lower())      # a keyword, tag or field name it declares
    for xsd in family.glob("*.xsd"):
        found |= {n.lower() for n in re.findall(r'name="([^"]+)"', xsd.read_text(encoding="utf-8"))}
    return found


def document_keys(tree: ast.AST):
    """String keys a module looks up or builds (`item["keyword"]`, `.get("args")`,
    `{"body": ...}`, `getattr(s, "section")`): an engine's document and grammar vocabulary,
    or names the grammar declares elsewhere."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant):
            yield node.slice
        elif isinstance(node, ast.Call) and getattr(node.func, "id", "") in ("getattr", "hasattr") \
                and len(node.args) > 1 and isinstance(node.args[1], ast.Constant):
            yield node.args[1]
        elif isinstance(node, ast.Dict):
            yield from (k for k in node.keys if isinstance(k, ast.Constant))
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                and node.func.attr == "get" and node.args and isinstance(node.args[0], ast.Constant):
            yield node.args[0]


def format_words() -> dict[str, str]:
    """word -> the family it belongs to: words of one family's grammar only, of four letters or
    more (shorter ones are too often ordinary code), with every format id and family name."""
    families = sorted(p for p in SCHEMAS.iterdir() if p.is_dir() and not p.name.startswith("_"))
    spelt = {f.name: grammar_words(f) for f in families}
    # what the scene model, Python and plain English share with a grammar names no format
    shared = words(SCENE.read_text(encoding="utf-8")) | set(keyword.kwlist) | set(dir(builtins))
    # ... and so do the catalogue's pass names, a finding's fields and the profiles
    # the project's own name, which a writer may spell (COLLADA's <extra> profile) names no format
    shared |= {"modelgram"}
    shared |= SHARED_WORDS | {code.pass_name.lower() for code in catalogue.all_codes().values()}
    shared |= {f.name for f in dataclasses.fields(catalogue.Finding)}
    shared |= {f.name for f in dataclasses.fields(Holds)}      # the plan's features
    shared |= {word for spec in registry.formats() for name, tiers in spec.profiles.items()
               for word in (name, *tiers)}
    owner = {}
    for family, found in spelt.items():
        others = set().union(*(w for f, w in spelt.items() if f != family))
        owner.update({w: family for w in found - others - shared if len(w) >= 4})
    owner.update({name: name for name in names_of_formats()})
    return owner


def names_of_formats() -> set[str]:
    """Format ids and family (package) names: runtime code may not spell them, even as names."""
    return {spec.id for spec in registry.formats()} | {
        p.name for p in SCHEMAS.iterdir() if p.is_dir() and not p.name.startswith("_")}


WORDS = format_words()


def code_text(source: str) -> list[tuple[int, int, str]]:
    """(line, token type, text) of a module's names and string literals, without docstrings
    and comments."""
    docstrings, exports = set(), set()       # an `__all__` lists the module's own names
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "__all__" for t in node.targets):
            exports |= set(range(node.lineno, node.end_lineno + 1))
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                docstrings.add(body[0].value.lineno)
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.STRING and (tok.start[0] in docstrings or tok.start[0] in exports):
            continue
        if tok.type in (tokenize.NAME, tokenize.STRING):
            out.append((tok.start[0], tok.type, tok.string))
    return out


def named(kind: int, text: str, owner: dict[str, str]) -> set[str]:
    """The format words a name or string literal spells. A name is checked for format ids and
    family names (`ogre_defaults`); a literal in full when it is one word (a keyword, tag or
    key: "usemtl"), else for ids and for the words of it no prose holds (`map_Kd`, `md5`)."""
    found = words(text) & set(owner)
    if kind == tokenize.NAME:
        return found & names_of_formats() - ({text} & PYTHON_NAMES)
    literal = text.strip("rbuRBUfF").strip("'\"")
    if IDENTIFIER.fullmatch(literal):
        return {literal.lower()} & set(owner)
    return {w for w in found if w in names_of_formats() or not w.isalpha()}


def test_format_words_are_found():
    """The scan would see a format: each family has words of its own."""
    owner = WORDS
    for family in ("md2", "obj", "ogre", "md5"):
        assert family in owner.values()
    assert {"usemtl", "submesh", "ogre_mesh", "md5mesh"} <= set(owner)


@pytest.mark.parametrize("module", sorted(RUNTIME.rglob("*.py")), ids=lambda p: str(p.relative_to(REPO)))
def test_runtime_names_no_format(module: Path):
    owner = WORDS
    hits = sorted({(line, w, owner[w]) for line, kind, text in code_text(module.read_text(encoding="utf-8"))
                   for w in named(kind, text, owner)})
    assert not hits, "\n".join(f"{module.relative_to(REPO)}:{line}: {w!r} ({family})"
                               for line, w, family in hits)


def test_the_scan_sees_a_format_in_code_and_not_in_docstrings():
    source = ('"""Reads usemtl and <submesh>."""\n'
              'KEYWORDS = ("usemtl", "count")    # submesh\n'
              'ogre_defaults = f"{MD5Version} is read"\n')
    found = {w for line, kind, text in code_text(source) for w in named(kind, text, WORDS)}
    assert found == {"usemtl", "ogre", "md5version"}
