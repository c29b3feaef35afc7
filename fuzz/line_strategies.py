"""Hypothesis strategies for line grammars (OBJ, MTL), derived from the grammar.

`documents(grammar)` draws valid documents: numbers statements with an allowed arity,
elements whose corners use an allowed index form and name records defined before them
(absolute or relative), other statements with arguments of their declared kind.
`texts(grammar)` draws source texts of such documents in any spelling a writer may use
(spaces or tabs, several of them, trailing blanks, blank lines, CRLF, comments, a missing final
newline), so that parse -> build can be checked byte for byte.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from modelgram.runtime.lines import (
    FILES, FLOATS, INDEX, INT, NAME, NAMES, TEXT, LineGrammar, Numbers, References, Statement,
)
from modelgram.runtime.textual import format_number
from modelgram.schemas.obj.forms import (
    FORM_SLOTS, FORMS, color as COLOR, smoothing_group as SMOOTHING, texture_map as MAP,
)

_finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False, width=32).map(float)
_word = st.text(st.characters(min_codepoint=33, max_codepoint=0x2FF,
                              blacklist_characters="#\\"), min_size=1, max_size=8)
# a word must not be mistaken for an option (-o) or a keyword's continuation
_name = st.lists(_word.filter(lambda w: not w.startswith("-")), min_size=1, max_size=3).map(" ".join)


def _args(grammar: LineGrammar, stmt: Statement):
    kind = stmt.args
    if kind in (TEXT, NAME, FILES):
        return _name
    if kind == NAMES:
        return _name
    if kind == INT:
        low, high = stmt.arity if stmt.arity != (0, 0) else (0, 1000)
        return st.integers(low, high).map(str)
    if kind == SMOOTHING:
        return st.one_of(st.just("off"), st.integers(0, 64).map(str))
    if kind == FLOATS:
        low, high = stmt.arity
        return st.lists(_finite, min_size=low, max_size=high).map(
            lambda xs: " ".join(map(format_number, xs)))
    if kind == COLOR:
        return st.one_of(
            st.lists(_finite, min_size=3, max_size=3).map(lambda xs: " ".join(map(format_number, xs))),
            st.tuples(_word, _finite).map(lambda t: f"spectral {t[0]} {format_number(t[1])}"),
            st.lists(_finite, min_size=3, max_size=3).map(
                lambda xs: "xyz " + " ".join(map(format_number, xs))))
    if kind == MAP:
        options = st.sampled_from(sorted(grammar.options)).flatmap(
            lambda o: st.lists(_finite, min_size=grammar.options[o][0],
                               max_size=grammar.options[o][1]).map(
                lambda xs, o=o: f"{o} " + " ".join(map(format_number, xs))))
        # a file name that reads as a number would be an option's value: real ones have a suffix
        return st.tuples(st.lists(options, max_size=2), _name.map(lambda n: n + ".png")).map(
            lambda t: " ".join([*t[0], t[1]]))
    raise ValueError(kind)


@st.composite
def documents(draw, grammar: LineGrammar, max_items: int = 12, max_rows: int = 6) -> dict:
    """A valid document of `grammar` as data: {"statements": [...]}."""
    counts = {s.keyword: 0 for s in grammar.statements if isinstance(s, Numbers)}
    items = []
    for _ in range(draw(st.integers(0, max_items))):
        stmt = draw(st.sampled_from(grammar.statements))
        if isinstance(stmt, Numbers):
            arity = draw(st.sampled_from(stmt.arity))
            rows = draw(st.integers(1, max_rows))
            values = draw(st.lists(_finite, min_size=rows * arity, max_size=rows * arity))
            items.append({"keyword": stmt.keyword,
                          "values": np.array(values, np.float64).reshape(rows, arity)})
            counts[stmt.keyword] += rows
        elif isinstance(stmt, References):
            forms = [f for f in FORMS if max(FORM_SLOTS[f]) < len(stmt.streams)
                     and all(counts[stmt.streams[s]] for s in FORM_SLOTS[f])]
            if not forms:
                continue
            form = draw(st.sampled_from(forms))
            sizes = draw(st.lists(st.integers(stmt.min_corners, stmt.min_corners + 3),
                                  min_size=1, max_size=max_rows))
            index = np.zeros((sum(sizes), 3), INDEX)
            for slot in FORM_SLOTS[form]:
                n = counts[stmt.streams[slot]]
                picks = draw(st.lists(st.integers(1, n), min_size=len(index), max_size=len(index)))
                relative = draw(st.lists(st.booleans(), min_size=len(index), max_size=len(index)))
                index[:, slot] = [p - n - 1 if r else p for p, r in zip(picks, relative)]
            items.append({"keyword": stmt.keyword, "form": form,
                          "sizes": np.array(sizes, np.int32), "index": index})
        else:
            openers = {s.keyword for s in grammar.statements if getattr(s, "section", False)}
            if stmt.section or not openers or any(it["keyword"] in openers for it in items):
                items.append({"keyword": stmt.keyword, "args": draw(_args(grammar, stmt))})
    if draw(st.booleans()):
        items.insert(draw(st.integers(0, len(items))),
                     {"keyword": grammar.comment, "args": " " + draw(_name)})
    return {"statements": merge_runs(items)}


def merge_runs(items: list[dict]) -> list[dict]:
    """Adjacent bulk items of one keyword and shape, as a parse reads them: one item."""
    out: list[dict] = []
    for it in items:
        prev = out[-1] if out else None
        if prev and prev["keyword"] == it["keyword"] and "values" in it and "values" in prev \
                and prev["values"].shape[1] == it["values"].shape[1]:
            prev["values"] = np.vstack([prev["values"], it["values"]])
        elif prev and prev["keyword"] == it["keyword"] and "index" in it and "index" in prev \
                and prev["form"] == it["form"]:
            prev["sizes"] = np.concatenate([prev["sizes"], it["sizes"]])
            prev["index"] = np.concatenate([prev["index"], it["index"]])
        else:
            out.append(dict(it))
    return out


_gap = st.sampled_from([" ", "  ", "\t", " \t"])


@st.composite
def texts(draw, grammar: LineGrammar) -> bytes:
    """The source of a valid document, spelled the many ways files in the wild spell it."""
    from modelgram.runtime.lines import render_item
    data = draw(documents(grammar))
    newline = draw(st.sampled_from(["\n", "\r\n"]))
    out = []
    for item in data["statements"]:
        for line in render_item(grammar, item, "\n").decode("utf-8", "surrogateescape").splitlines():
            words = line.split(" ")
            if item["keyword"] == grammar.comment:
                spelled = line
            elif "args" in item:
                head, _, rest = line.partition(" ")
                spelled = head + (draw(_gap) + rest if rest else "")
            else:
                spelled = words[0] + "".join(draw(_gap) + w for w in words[1:])
            if draw(st.integers(0, 5)) == 0:
                spelled += draw(_gap)
            out.append(spelled + newline)
            if draw(st.integers(0, 6)) == 0:
                out.append(newline)
    text = "".join(out)
    if text and draw(st.booleans()):
        text = text[:-len(newline)]
    return text.encode("utf-8")
