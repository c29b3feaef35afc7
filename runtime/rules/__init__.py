"""Declarative checks that schemas list. Every rule has `codes()` and `findings(context)`
(base.py); the modules group them by what they look at: records.py fields and record arrays,
statements.py a line grammar's statement stream, trees.py a statement tree, links.py other
files, schema.py an XML document against its grammar, references.py its ids and paths."""

from modelgram.runtime.rules.base import (
    Context, Found, PerScope, Rule, Scope, capped, code_table, column, element, elementwise,
    scopes,
)
from modelgram.runtime.rules.records import (
    AtMost, Ascending, Between, Equals, Finite, IndexRange, Length, Limit, ListOrdinal, Ordinal,
    Parent, Positive, RowCount, RunListWalk, SingleRoot, Span, SpanSum, Terminated, UnitLength,
    WeightSum,
)
from modelgram.runtime.rules.statements import (
    Arguments, Arity, Corners, FiniteNumbers, InSection, statements_of,
)
from modelgram.runtime.rules.trees import (
    NUMBER, UINT, Contents, Form, UniqueName, ValueForms, Vocabulary, is_variable, located,
    section_name, statement_tree,
)
from modelgram.runtime.rules.links import FileReference, Inherits, refusal
from modelgram.runtime.rules.schema import DeclaredCounts, SchemaValid, Tolerated
from modelgram.runtime.rules.references import References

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
    "DeclaredCounts", "SchemaValid", "Tolerated", "References",
]
