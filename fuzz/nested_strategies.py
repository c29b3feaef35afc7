"""Hypothesis strategies derived from a nested-record grammar (runtime/nested.py).

`documents(fmt)` draws node documents from the grammar alone, naming no field of any format:
a version among the grammar's `versions` (so both record-head widths are drawn), either byte
order when the grammar has an order flag, the footer's fields, and a tree of records (at most
`max_records` a list, three levels deep) whose names are short words and whose values cover
every type code the grammar declares: fixed fields over their construct type's range (finite
floats of their width), byte strings, and arrays of the element dtype in the file's byte
order, raw or deflated. A record's children are None (no child list) or a list, empty or not.

`invalid_variants(doc, fmt)` changes the version to one outside the grammar's versions, once
below and once above, for the rules that check it.
"""

from __future__ import annotations

import construct as cs
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from modelgram.runtime import registry
from modelgram.runtime.document import Document
from modelgram.runtime.nested import CHILDREN, NAME, RECORDS, VALUES, NestedGrammar, Packed, compiled

DEPTH = 3


def _spec(fmt):
    return registry.get(fmt) if isinstance(fmt, str) else fmt


def is_nested(fmt) -> bool:
    return isinstance(_spec(fmt).grammar, NestedGrammar)


def _scalar(con, order: str) -> st.SearchStrategy:
    while isinstance(con, cs.Renamed):
        con = con.subcon
    if isinstance(con, cs.Bytes):
        return st.binary(min_size=con.length, max_size=con.length)
    if isinstance(con, cs.Prefixed):
        return st.binary(max_size=24)
    code = con.fmtstr[-1]
    size = con.sizeof()
    if code in "efd":
        return st.floats(allow_nan=False, width=8 * size)
    if code in "bhilq":
        return st.integers(-(1 << (8 * size - 1)), (1 << (8 * size - 1)) - 1)
    return st.integers(0, (1 << (8 * size)) - 1)


def _value(grammar: NestedGrammar, order: str) -> st.SearchStrategy:
    dtypes = compiled(grammar, order).arrays
    options = []
    for tag, con in grammar.values.items():
        if isinstance(con, Packed):
            dt = dtypes[tag]
            elements = st.floats(allow_nan=False, width=8 * dt.itemsize) if dt.kind == "f" else \
                st.integers(*con.values) if con.values else None
            arrays = hnp.arrays(dt, st.integers(0, 12), elements=elements)
            options.append(st.tuples(st.just(tag), arrays, st.sampled_from((0, grammar.deflated)))
                           .map(list))
        else:
            options.append(st.tuples(st.just(tag), _scalar(con, order)).map(list))
    return st.one_of(options)


def _records(grammar: NestedGrammar, order: str, cap: int) -> st.SearchStrategy:
    names = st.text("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz|0123456789",
                    min_size=1, max_size=12)
    values = st.lists(_value(grammar, order), max_size=4)
    leaf = st.fixed_dictionaries({NAME: names, VALUES: values, CHILDREN: st.none()})

    def extend(children):
        return st.fixed_dictionaries({NAME: names, VALUES: values,
                                      CHILDREN: st.one_of(st.none(), st.lists(children, max_size=cap))})

    return st.lists(st.recursive(leaf, extend, max_leaves=3 * cap), max_size=cap)


@st.composite
def _document(draw, spec, grammar: NestedGrammar, cap: int):
    big = draw(st.sampled_from((0, 1))) if grammar.order else 0
    order = ">" if big else "<"
    data = {}
    if grammar.order:
        data[grammar.order] = big
    data[grammar.version] = draw(st.sampled_from(grammar.versions)) if grammar.versions \
        else draw(st.integers(0, 1 << 16))
    data[RECORDS] = draw(_records(grammar, order, cap))
    if grammar.footer is not None:
        for sc in grammar.footer.subcons:
            data[sc.name] = draw(_scalar(sc.subcon, order))
    return Document(spec.id, data)


def documents(fmt, *, max_records: int = 4) -> st.SearchStrategy[Document]:
    spec = _spec(fmt)
    return _document(spec, spec.grammar, max(1, max_records))


def invalid_variants(doc: Document, fmt=None):
    spec = _spec(fmt or doc.format)
    grammar = spec.grammar
    if not grammar.versions:
        return
    # the rules on the version field: their codes in order, the one for too old first
    codes = [c.code for r in spec.rules if getattr(r, "field", None) == grammar.version
             for c in r.codes()]
    below, above = grammar.versions[0] - 1, grammar.versions[-1] + 1
    for value, code in zip((below, above), codes):
        yield code, Document(doc.format, {**doc.data, grammar.version: value}, {})
