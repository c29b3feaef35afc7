"""The XML engine on small grammars of its own (no format's): text arrays read and written in
bulk, the reference rule (ids, URI fragments, sid paths), and the engine's neutral defaults."""

from __future__ import annotations

import io
import threading
import time
import tokenize
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modelgram.fuzz.xml_strategies import text_array
from modelgram.runtime import xml
from modelgram.runtime.catalogue import Severity, code
from modelgram.runtime.document import Document, same_value
from modelgram.runtime.errors import BuildError
from modelgram.runtime.xml import BOOL, FLOAT, INT, NAME, TextArray, XmlGrammar
from modelgram.runtime.rules import Context, References

ARRAYS = XmlGrammar(
    name="arrays", root="doc", schema="",
    text_arrays=(TextArray("float_array", FLOAT, count_attr="count"),
                 TextArray("int_array", INT, count_attr="count"),
                 TextArray("bool_array", BOOL, count_attr="count"),
                 TextArray("Name_array", NAME, count_attr="count"),
                 TextArray("p", INT),
                 TextArray("vcount", INT)),
)

SOURCE = b"""<?xml version="1.0" encoding="utf-8"?>
<!-- a hand-written file: odd spacing and line breaks stay as they are -->
<doc>
  <source id="positions">
    <float_array id="positions-array" count="6">0.5 -1  2.25
      1e3 -0 7</float_array>
    <int_array count="3">1 -2 3</int_array>
    <bool_array count="4">true 0 false 1</bool_array>
    <Name_array count='2'>hip knee</Name_array>
  </source>
  <polylist count="2">
    <vcount>3 4</vcount>
    <p>0 1 2  2 1 3 0</p>
  </polylist>
  <p/>
</doc>
"""


def parse(data: bytes, grammar: XmlGrammar = ARRAYS) -> Document:
    return xml.parse(grammar, data, grammar.name)


def element(doc: Document, *path) -> dict:
    d = doc.data
    for key in path:
        d = d[key][0] if isinstance(key, str) else d[key]
    return d


def test_arrays_read_as_numpy_arrays_of_their_kind():
    doc = parse(SOURCE)
    source = element(doc, "source")
    floats = source["float_array"][0]["#text"]
    assert floats.dtype == np.float64
    assert floats.tolist() == [0.5, -1.0, 2.25, 1000.0, 0.0, 7.0]
    assert np.signbit(floats[4])                                     # "-0" stays negative
    assert source["int_array"][0]["#text"].tolist() == [1, -2, 3]
    assert source["int_array"][0]["#text"].dtype == np.int64
    assert source["bool_array"][0]["#text"].tolist() == [True, False, False, True]
    assert source["Name_array"][0]["#text"].tolist() == ["hip", "knee"]
    assert element(doc, "polylist", "vcount")["#text"].tolist() == [3, 4]
    assert element(doc, "polylist", "p")["#text"].tolist() == [0, 1, 2, 2, 1, 3, 0]
    empty = doc.data["p"][0]["#text"]
    assert empty.dtype == np.int64 and empty.shape == (0,)
    assert source["float_array"][0]["@count"] == "6"                # attributes as they are
    assert doc.meta["findings"] == []


def test_untouched_and_attribute_edits_keep_every_other_byte():
    doc = parse(SOURCE)
    assert xml.build(ARRAYS, doc) == SOURCE
    element(doc, "source")["@id"] = "moved"
    out = xml.build(ARRAYS, doc)
    assert out == SOURCE.replace(b'id="positions"', b'id="moved"')


def test_an_edited_array_is_the_only_text_that_changes():
    doc = parse(SOURCE)
    array = element(doc, "source", "float_array")
    array["#text"] = np.array([0.1, 1 / 3, -2.0])
    out = xml.build(ARRAYS, doc)
    old, new = SOURCE.split(b"\n"), out.split(b"\n")
    assert len(new) == len(old) - 1                      # the array's two lines became one
    assert new[4] == b'    <float_array id="positions-array" count="3">0.1 ' \
                     b'0.3333333333333333 -2</float_array>'
    assert new[:4] == old[:4] and new[5:] == old[6:]
    again = parse(out)
    assert same_value(element(again, "source", "float_array")["#text"], array["#text"])
    assert again.meta["findings"] == []


def test_edits_next_to_each_other_and_an_empty_element_given_values():
    doc = parse(SOURCE)
    element(doc, "polylist", "vcount")["#text"] = np.array([3])
    element(doc, "polylist", "p")["#text"] = np.array([9, 8, 7])
    element(doc, "polylist")["@count"] = "1"
    out = xml.build(ARRAYS, doc)
    assert out == SOURCE.replace(b'<polylist count="2">', b'<polylist count="1">') \
        .replace(b"<vcount>3 4</vcount>", b"<vcount>3</vcount>") \
        .replace(b"<p>0 1 2  2 1 3 0</p>", b"<p>9 8 7</p>")
    doc.data["p"][0]["#text"] = np.array([5, 6])        # <p/>: the tree is written again
    again = parse(xml.build(ARRAYS, doc))
    assert again.data["p"][0]["#text"].tolist() == [5, 6]
    assert same_value(element(again, "source"), element(doc, "source"))


def test_the_count_is_derived_never_typed():
    doc = parse(SOURCE)
    for name in ("float_array", "int_array", "bool_array", "Name_array"):
        del element(doc, "source", name)["@count"]
    assert xml.build(ARRAYS, doc) == SOURCE            # removed, derived: the bytes as they were
    doc = parse(SOURCE)
    names = element(doc, "source", "Name_array")
    names["#text"] = np.array(["hip", "knee", "ankle"])
    out = xml.build(ARRAYS, doc)
    assert b"<Name_array count='3'>hip knee ankle</Name_array>" in out   # its quotes kept
    names["@count"] = "7"                               # a count the user sets: written as given
    assert b"count='7'" in xml.build(ARRAYS, doc)


def test_a_document_built_from_nothing():
    data = {"source": [{"@id": "s", "float_array": [{"#text": np.array([1.5, -0.25, 1e-7])}],
                        "bool_array": [{"#text": np.array([True, False])}],
                        "Name_array": [{"#text": np.array(["a", "b&c"])}]}],
            "polylist": [{"vcount": [{"#text": [3]}], "p": [{"#text": np.arange(3)}]}],
            "p": [{}]}
    out = xml.build(ARRAYS, Document("arrays", data))
    assert out == b"""<?xml version="1.0" encoding="UTF-8"?>
<doc>
  <source id="s">
    <float_array count="3">1.5 -0.25 0.0000001</float_array>
    <bool_array count="2">true false</bool_array>
    <Name_array count="2">a b&amp;c</Name_array>
  </source>
  <polylist>
    <vcount>3</vcount>
    <p>0 1 2</p>
  </polylist>
  <p/>
</doc>
"""
    doc = parse(out)
    assert element(doc, "source", "Name_array")["#text"].tolist() == ["a", "b&c"]
    assert element(doc, "source", "float_array")["#text"].tolist() == [1.5, -0.25, 1e-7]
    # parse -> content (no counts) -> build gives the canonical bytes back
    assert xml.build(ARRAYS, Document("arrays", xml.content(ARRAYS, doc.data))) == out


def test_values_an_array_cannot_hold_are_refused():
    for name, bad in (("int_array", np.array([1.5])), ("bool_array", np.array([1, 0])),
                      ("Name_array", np.array(["two words"])), ("float_array", np.ones((2, 2)))):
        doc = parse(SOURCE)
        element(doc, "source", name)["#text"] = bad
        with pytest.raises(BuildError) as e:
            xml.build(ARRAYS, doc)
        assert e.value.path.startswith(f"/source/0/{name}/0/#text")


def test_a_count_the_text_disagrees_with_is_a_finding():
    data = SOURCE.replace(b'<int_array count="3">', b'<int_array count="4">') \
        .replace(b'count="6"', b'count="six"')
    found = parse(data).meta["findings"]
    assert [(f.code, f.path, f.line, f.column, f.severity) for f in found] == [
        ("XML_ARRAY_COUNT", "/source/0/float_array/0/@count", 5, 5, Severity.ERROR),
        ("XML_ARRAY_COUNT", "/source/0/int_array/0/@count", 7, 5, Severity.ERROR)]
    assert found[1].message == "int_array/@count is '4', but its text holds 3 values"
    assert code("XML_ARRAY_COUNT").pass_name == "COUNTS"


def test_malformed_tokens_are_findings_at_their_line_and_column():
    data = SOURCE.replace(b"1e3 -0 7", b"1e3 -0x 7").replace(b"1 -2 3", b"1 99999999999999999999 3") \
        .replace(b"true 0 false 1", b"true 0 maybe 1")
    doc = parse(data)
    found = doc.meta["findings"]
    assert [(f.code, f.path, f.line, f.column) for f in found] == [
        ("XML_ARRAY_VALUE", "/source/0/float_array/0/#text/4", 6, 11),
        ("XML_ARRAY_VALUE", "/source/0/int_array/0/#text/1", 7, 28),
        ("XML_ARRAY_VALUE", "/source/0/bool_array/0/#text/2", 8, 34)]
    assert found[0].message == "float_array: '-0x' (value 4) is not a number"
    floats = element(doc, "source", "float_array")["#text"]
    assert np.isnan(floats[4]) and floats[5] == 7                 # the others still read
    assert element(doc, "source", "int_array")["#text"][1] == xml.ABSENT_INT
    assert xml.build(ARRAYS, doc) == data                          # and written back as they were


def test_a_malformed_token_behind_a_reference_is_located_at_its_element():
    data = b'<doc>\n  <p>1 &#50; x</p>\n</doc>\n'
    found = parse(data).meta["findings"]
    assert [(f.code, f.line, f.column) for f in found] == [("XML_ARRAY_VALUE", 2, 3)]


def test_a_million_floats_read_in_bulk():
    n = 1_000_000
    values = np.round(np.random.default_rng(7).standard_normal(n), 6)
    text = xml._array_text(ARRAYS.text_arrays[0], values, "")
    data = f'<doc><float_array count="{n}">{text}</float_array></doc>'.encode()
    start = time.perf_counter()
    doc = parse(data)
    seconds = time.perf_counter() - start
    print(f"\n{n:,} floats ({len(data) / 2 ** 20:.1f} MiB) parsed in {seconds * 1000:.0f} ms")
    assert np.array_equal(doc.data["float_array"][0]["#text"], values)
    assert doc.meta["findings"] == []


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_random_arrays_build_and_parse_back(data):
    doc, arrays = {}, {}
    for a in ARRAYS.text_arrays:
        arrays[a.tag] = data.draw(text_array(a))
        doc[a.tag] = [{"#text": arrays[a.tag]}]
    back = parse(xml.build(ARRAYS, Document("arrays", doc)))
    assert back.meta["findings"] == []
    for tag, values in arrays.items():
        got = back.data[tag][0]["#text"]
        assert got.dtype.kind == values.dtype.kind and got.tolist() == values.tolist(), tag
        if values.dtype.kind == "f":
            assert same_value(got, values)                     # -0.0 and the bits too


def test_json_plain_values_coerce_to_arrays():
    from modelgram.runtime.jsonio import to_plain
    doc = parse(SOURCE)
    assert same_value(xml.coerce(ARRAYS, to_plain(doc.data)), doc.data)


# -- references --------------------------------------------------------------------------------

SCENE = XmlGrammar(name="scene", root="scene", schema="", namespace="urn:example:scene")
REFERENCES = References(uris=("*@url", "input@source", "skeleton"),
                        sids=("channel@target", "bind@ref"))

LINKED = b"""<scene xmlns="urn:example:scene">
  <mesh id="m"><input source="#m"/><input source="#gone"/></mesh>
  <mesh id="m"/>
  <node id="arm" sid="arm">
    <translate sid="move">0 1 0</translate>
    <group sid="g">
      <rotate sid="turn">0 0 1 90</rotate>
      <group sid="g2"><rotate sid="deep">1 0 0 0</rotate></group>
    </group>
    <node id="hand" sid="hand"><rotate sid="turn">0 1 0 0</rotate></node>
    <bind ref="./arm/move"/>
    <bind ref="./hand/turn.ANGLE"/>
  </node>
  <instance url="#arm"/><instance url="#nowhere"/><instance url="other.dae#x"/>
  <instance url="#h%61nd"/>
  <skeleton>#hand</skeleton><skeleton> #ghost </skeleton>
  <channel target="arm/move.X"/>
  <channel target="arm/g/turn.ANGLE"/>
  <channel target="arm/g/g2/deep(3)"/>
  <channel target="arm/g2/deep(0)(1)"/>
  <channel target="arm/turn"/>
  <channel target="arm/hand/turn"/>
  <channel target="hand"/>
  <channel target="arm/wrist.X"/>
  <channel target="arm/g/move"/>
  <channel target="leg/move"/>
</scene>
"""


def run(rule, doc, budget: int = 100):
    return rule.findings(Context(doc, SimpleNamespace(grammar=SCENE), frozenset(), None, budget))


def check(rule, data: bytes, budget: int = 100):
    return run(rule, parse(data, SCENE), budget)


def test_references_resolve_through_ids_uris_and_nested_sids():
    found, total = check(REFERENCES, LINKED)
    assert [(f.code, f.severity, f.path, f.line, f.column) for f in found] == [
        ("XML_ID_DUPLICATE", Severity.ERROR, "/mesh/1/@id", 3, 3),
        ("XML_URI_UNRESOLVED", Severity.ERROR, "/mesh/0/input/1/@source", 2, 36),
        ("XML_URI_UNRESOLVED", Severity.ERROR, "/instance/1/@url", 14, 25),
        ("XML_URI_UNRESOLVED", Severity.ERROR, "/skeleton/1/#text", 16, 29),
        ("XML_SID_UNRESOLVED", Severity.WARNING, "/channel/7/@target", 24, 3),
        ("XML_SID_UNRESOLVED", Severity.WARNING, "/channel/8/@target", 25, 3),
        ("XML_SID_UNRESOLVED", Severity.WARNING, "/channel/9/@target", 26, 3)]
    assert total == len(found)
    messages = [f.message for f in found]
    assert messages[0] == "id 'm' is declared 2 times (first at line 2)"
    assert messages[1] == "input/@source is '#gone': no element has that id"
    assert messages[3] == "skeleton is '#ghost': no element has that id"
    assert messages[4] == "channel/@target is 'arm/wrist.X': no sid 'wrist' below 'arm'"
    assert messages[5] == "channel/@target is 'arm/g/move': no sid 'move' below 'arm/g'"
    assert messages[6] == "channel/@target is 'leg/move': no element has id 'leg'"


def test_the_rule_lists_at_most_its_budget_and_counts_the_rest():
    found, total = check(REFERENCES, LINKED, budget=2)
    assert len(found) == 2 and total == 7
    found, _ = check(REFERENCES, LINKED, budget=3)
    assert [f.code for f in found] == ["XML_ID_DUPLICATE", "XML_URI_UNRESOLVED", "XML_URI_UNRESOLVED"]


def test_an_unresolved_sid_is_an_error_where_the_grammar_says():
    strict = References(sids=("channel@target",), sid_severity=Severity.ERROR)
    found, _ = check(strict, LINKED)
    assert {f.severity for f in found if f.code == "XML_SID_UNRESOLVED"} == {Severity.ERROR}
    assert [c.severity for c in strict.codes()] == [Severity.ERROR] * 3
    assert {c.code for c in REFERENCES.codes()} == {
        "XML_ID_DUPLICATE", "XML_URI_UNRESOLVED", "XML_SID_UNRESOLVED"}


def test_references_of_an_edited_document_are_found_in_what_it_writes():
    doc = parse(LINKED, SCENE)
    doc.data["node"][0]["@id"] = "leg"                 # now arm/... is dangling, leg/move is not
    found, _ = run(REFERENCES, doc)
    unresolved = [f.message.split(" is ")[1] for f in found if f.code != "XML_ID_DUPLICATE"]
    assert "'#arm': no element has that id" in unresolved
    assert not any(m.startswith("'leg/move'") for m in unresolved)


def test_many_references_stay_linear():
    n = 20_000
    nodes = "".join(f'<node id="n{i}"><translate sid="t"/><group sid="g"><rotate sid="r"/>'
                    f'</group></node>' for i in range(n))
    channels = "".join(f'<channel target="n{i}/g/r.ANGLE"/><instance url="#n{i}"/>'
                       for i in range(n))
    data = f'<scene xmlns="urn:example:scene"><node id="root">{nodes}</node>{channels}' \
           f'</scene>'.encode()
    doc = parse(data, SCENE)
    start = time.perf_counter()
    problems = REFERENCES._problems(doc.meta["tree"])
    seconds = time.perf_counter() - start
    print(f"\n{2 * n:,} references over {4 * n:,} elements resolved in {seconds * 1000:.0f} ms")
    assert problems == []


# -- the engine names no format ----------------------------------------------------------------

def test_the_engine_has_format_neutral_defaults():
    g = XmlGrammar(name="plain", root="r", schema="")
    assert (g.space_before_slash, g.indent) == (False, "  ")
    out = xml.build(g, Document("plain", {"a": [{"@k": "v"}]}))
    assert out == b'<?xml version="1.0" encoding="UTF-8"?>\n<r>\n  <a k="v"/>\n</r>\n'


@pytest.mark.parametrize("module", ["xml.py", "rules/references.py"])
def test_the_engine_code_names_no_format(module):
    """Outside docstrings (comments included), the XML engine's modules name no format."""
    path = Path(xml.__file__).parent / module
    words = ("ogre", "collada", "vertex", "submesh", "face", "bone", "skeleton", "texcoord",
             "float_array", "mesh")
    prev = None
    for tok in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
        docstring = tok.type == tokenize.STRING and prev in (None, tokenize.INDENT,
                                                             tokenize.NEWLINE, tokenize.DEDENT)
        if tok.type in (tokenize.STRING, tokenize.COMMENT, tokenize.NAME) and not docstring:
            found = [w for w in words if w in tok.string.lower()]
            assert not found, f"{module}:{tok.start[0]} names {found}: {tok.string[:60]}"
        if tok.type not in (tokenize.NL, tokenize.COMMENT):
            prev = tok.type


def test_long_number_texts_read_ahead_in_a_second_thread_as_alone(monkeypatch):
    """Texts past xml._THREADED_TEXT are converted ahead, two lanes at once (prefetch): the
    document, its findings and their order are those of the read one element at a time."""
    rng = np.random.default_rng(3)
    floats = " ".join(f"{v:.6f}" for v in rng.standard_normal(300)) + " 0 -0 1e-3"
    ints = " ".join(map(str, rng.integers(0, 1000, 400)))
    data = (f'<doc>\n<float_array count="303">{floats}</float_array>\n'
            f'<p>{ints}</p>\n<int_array count="3">1 -2 3</int_array>\n'
            f'<float_array>{floats} 1_0 x</float_array>\n<p>{ints} -1</p>\n'
            f'<vcount>{ints} 1.5</vcount>\n</doc>\n').encode()
    alone = parse(data)
    monkeypatch.setattr(xml, "_THREADED_TEXT", 1000)
    monkeypatch.setattr(xml, "_spare_core", lambda: True)
    calls = []
    real = xml.text_numbers
    monkeypatch.setattr(xml, "text_numbers",
                        lambda *a: calls.append(threading.current_thread()) or real(*a))
    ahead = parse(data)
    assert len(calls) == 5 and threading.main_thread() in calls     # every long one, ahead
    assert len(set(calls)) == (2 if xml._WORKERS > 1 else 1)
    assert same_value(ahead.data, alone.data)
    assert [(f.code, f.path, f.line, f.column) for f in ahead.meta["findings"]] == \
        [(f.code, f.path, f.line, f.column) for f in alone.meta["findings"]] == [
        ("XML_ARRAY_VALUE", "/float_array/1/#text/303", 5, 2872),
        ("XML_ARRAY_VALUE", "/float_array/1/#text/304", 5, 2876),
        ("XML_ARRAY_VALUE", "/vcount/0/#text/400", 7, 1559)]
