"""The rules package: one protocol for every rule, and no format named in it."""

from __future__ import annotations

import ast
import dataclasses
import io
import re
import tokenize
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from modelgram.runtime import registry, rules
from modelgram.runtime.catalogue import Code
from modelgram.runtime.document import Document
from modelgram.runtime.rules import Context, Limit, Rule

PACKAGE = Path(rules.__file__).parent
FAMILY_WORDS = ("obj", "mtl", "ogre", "md2", "md3", "md4", "mdr", "md5", "newmtl", "usemtl",
                "mtllib", "v/vt/vn", "vt", "vn")


def _registered_rules():
    for spec in registry.formats():
        for rule in (*spec.limits, *spec.rules):
            yield pytest.param(spec, rule, id=f"{spec.id}-{type(rule).__name__}")


@pytest.mark.parametrize("spec, rule", list(_registered_rules()))
def test_every_registered_rule_implements_the_protocol(spec, rule):
    assert isinstance(rule, Rule)
    codes = rule.codes()
    assert codes and all(isinstance(c, Code) for c in codes)
    for legacy in ("check", "evaluate"):
        assert not hasattr(rule, legacy), f"{type(rule).__name__} still has {legacy}()"


def test_every_rule_of_the_package_is_registered_by_a_format():
    """So the formats' own tests (their golden reports) run each rule's findings()."""
    used = {type(rule) for spec in registry.formats() for rule in (*spec.limits, *spec.rules)}
    kinds = [getattr(rules, name) for name in rules.__all__]
    unused = [k.__name__ for k in kinds if dataclasses.is_dataclass(k) and hasattr(k, "codes")
              and hasattr(k, "findings") and k not in used]
    assert unused == []


def test_a_limit_checks_its_own_tiers():
    rule = Limit("num", 2, ("engine",), "TEST_LIMIT", "a test")
    doc = Document("test", {"num": 3}, {})

    def context(tiers):
        return Context(doc, None, frozenset(tiers), lambda *where: 7, 10)

    assert rule.findings(context({"format"})) == ([], 0)
    found, total = rule.findings(context({"engine", "format"}))
    assert total == 1 and [(f.code, f.path, f.offset) for f in found] == [("TEST_LIMIT", "/num", 7)]


def test_a_record_rule_lists_at_most_its_budget_and_counts_all():
    rule = rules.Finite("items", "x", "TEST_FINITE")
    doc = Document("test", {"items": np.array([(np.nan,)] * 5, dtype=[("x", "<f4")])}, {})
    found, total = rule.findings(Context(doc, None, frozenset(), lambda *where: None, 2))
    assert (len(found), total) == (2, 5)


def _docstring_lines(tree: ast.AST) -> set[int]:
    lines = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                lines.add(body[0].lineno)
    return lines


def _words_outside_docstrings(path: Path):
    text = path.read_text()
    docstrings = _docstring_lines(ast.parse(text))
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.STRING and tok.start[0] in docstrings:
            continue
        if tok.type in (tokenize.NAME, tokenize.STRING, tokenize.COMMENT):
            yield tok.start[0], tok.string


@pytest.mark.parametrize("module", sorted(p.name for p in PACKAGE.glob("*.py")))
def test_the_rules_package_names_no_format(module):
    formats = {spec.id for spec in registry.formats()} | set(FAMILY_WORDS)
    pattern = re.compile(r"(?<![\w/])(" + "|".join(sorted(map(re.escape, formats), key=len,
                                                            reverse=True)) + r")(?![\w/])", re.I)
    named = [(line, word) for line, word in _words_outside_docstrings(PACKAGE / module)
             if pattern.search(word)]
    assert not named, f"{module} names a format: {named}"


def test_the_rules_package_is_listed_for_the_wheel():
    import tomllib
    packages = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    assert "modelgram.runtime.rules" in packages
