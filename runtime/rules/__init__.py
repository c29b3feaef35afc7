"""Declarative checks that schemas list. Every rule has `codes()` and `findings(context)`
(base.py); the modules group them by what they look at: records.py fields and record arrays,
statements.py a line grammar's statement stream, trees.py a statement tree, links.py other
files, schema.py an XML document against its grammar, references.py its ids and paths."""

import importlib

from modelgram.runtime.rules.base import (
    Context, Found, PerScope, Rule, Scope, capped, code_table, column, element, elementwise,
    scopes,
)
from modelgram.runtime.rules.records import (
    AtMost, Ascending, Between, Equals, Finite, IndexRange, Length, Limit, ListOrdinal, Ordinal,
    Parent, Positive, RowCount, RunListWalk, SingleRoot, Span, SpanSum, Terminated, UnitLength,
    WeightSum,
)

# the other kinds, by module: imported on first use (a binary format needs none of them, and
# `modelgram info` should not pay for the XML and text engines they bring)
_WHERE = {
    "statements": ("Arguments", "Arity", "Corners", "FiniteNumbers", "InSection", "statements_of"),
    "trees": ("NUMBER", "UINT", "Contents", "Form", "UniqueName", "ValueForms", "Vocabulary",
              "is_variable", "located", "section_name", "statement_tree"),
    "links": ("FileReference", "Inherits", "refusal"),
    "schema": ("DeclaredCounts", "Installed", "SchemaUnavailable", "SchemaValid", "Tolerated",
               "find_schema"),
    "references": ("References",),
}
_MODULE_OF = {name: module for module, names in _WHERE.items() for name in names}


def __getattr__(name: str):
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_MODULE_OF))


__all__ = [
    "Context", "Found", "PerScope", "Rule", "Scope", "capped", "code_table", "column", "element",
    "elementwise", "scopes",
    "AtMost", "Ascending", "Between", "Equals", "Finite", "IndexRange", "Length", "Limit",
    "ListOrdinal", "Ordinal", "Parent", "Positive", "RowCount", "RunListWalk", "SingleRoot",
    "Span", "SpanSum", "Terminated", "UnitLength", "WeightSum",
    "Arguments", "Arity", "Corners", "FiniteNumbers", "InSection", "statements_of",
    "NUMBER", "UINT", "Contents", "Form", "UniqueName", "ValueForms", "Vocabulary",
    "is_variable", "located", "section_name", "statement_tree",
    "FileReference", "Inherits", "refusal",
    "DeclaredCounts", "Installed", "SchemaUnavailable", "SchemaValid", "Tolerated",
    "find_schema", "References",
]
