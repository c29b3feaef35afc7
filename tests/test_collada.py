"""COLLADA 1.4.x and 1.5 on the XML engine, the document level: every corpus file that is
well-formed XML reads and writes back byte for byte (through JSON too), in its namespace and
encoding (UTF-16, a UTF-8 byte order mark); a document without its tree is written from its
data in its version's namespace; edits stay in the file's namespace and encoding; a 1.3.1 file
is one clear finding; broken and mutated files give findings or modelgram's error, never a
foreign exception."""

from __future__ import annotations

import random

import numpy as np
import pytest
from lxml import etree

import modelgram
from modelgram.runtime import api, jsonio
from modelgram.runtime.document import Document
from modelgram.runtime.errors import ModelgramError, ParseError
from modelgram.schemas.collada.collada import NS_141, NS_150

from conftest import CORPUS, corpus_files

FILES = [p for p in corpus_files("collada", "*") if p.is_file()
         and p.suffix.lower() in (".dae", ".xml")]
OLD = {"cart-collada131-no-matrix.dae"}                 # COLLADA 1.3.1: not read
READ = [p for p in FILES if p.name not in OLD]
ids = lambda p: str(p.relative_to(CORPUS))              # noqa: E731


def test_the_corpus_is_there():
    if not FILES:
        pytest.skip("shared corpus not found")
    assert len(READ) >= 45 and len(FILES) - len(READ) == 1


@pytest.mark.parametrize("path", READ, ids=ids)
def test_corpus_round_trips_byte_for_byte(path):
    data = path.read_bytes()
    doc = api.read(path)
    assert doc.format == "collada"
    assert doc.meta["namespace"] == etree.QName(etree.fromstring(data)).namespace
    assert api.dumps(doc) == data
    back = jsonio.loads(jsonio.dumps(doc))               # through JSON too
    assert back == doc and api.dumps(back) == data


@pytest.mark.parametrize("path", READ, ids=ids)
def test_corpus_without_the_tree_rebuilds_the_same_infoset(path):
    """A document with no tree (as built in Python) is written from its data alone, in the
    namespace its @version names: parsing that gives an equal document, the same elements,
    attributes and order (a node's transforms interleave: kept in order)."""
    doc = api.read(path)
    fresh = Document(doc.format, doc.data)
    out = api.dumps(fresh)
    again = api.parse(out, "collada")
    assert again == doc
    assert again.meta["namespace"] == doc.meta["namespace"]
    # an array's count the text disagrees with (XML_ARRAY_COUNT) is written as the real one
    miscounted = any(f.code == "XML_ARRAY_COUNT" for f in doc.meta["findings"])
    assert _infoset(etree.fromstring(out), miscounted) == \
        _infoset(etree.fromstring(path.read_bytes()), miscounted)


def _infoset(el, uncounted=False):
    """Tags, attributes, text (list texts by their tokens' values: one written from data is
    spelled canonically) and element order."""
    def value(text):
        tokens = (text or "").split()
        try:
            return [repr(float(t)) for t in tokens]
        except ValueError:
            return tokens
    attrs = {k: v for k, v in el.attrib.items() if not (uncounted and k == "count")}
    return (el.tag, attrs, value(el.text),
            [_infoset(c, uncounted) for c in el if isinstance(c.tag, str)])


def test_arrays_are_numpy_arrays():
    path = CORPUS / "collada" / "assimp" / "duck.dae"
    if not path.is_file():
        pytest.skip("corpus missing")
    doc = api.read(path)
    mesh = doc["library_geometries"][0]["geometry"][0]["mesh"][0]
    positions = mesh["source"][0]["float_array"][0]
    assert positions["#text"].dtype == np.float64
    assert len(positions["#text"]) == int(positions["@count"]) == 6324
    p = mesh["polylist"][0]["p"][0]["#text"] if "polylist" in mesh else \
        mesh["triangles"][0]["p"][0]["#text"]
    assert p.dtype == np.int64 and p.min() >= 0


def test_versions_by_namespace():
    v141 = api.read(CORPUS / "collada" / "khronos-cts-1.4.1" / "1anim.dae")
    v150 = api.read(CORPUS / "collada" / "khronos-cts-1.5" / "1anim.dae")
    v140 = api.read(CORPUS / "collada" / "castle-engine" / "cart-collada140.dae")
    assert (v141["@version"], v141.meta["namespace"]) == ("1.4.1", NS_141)
    assert (v150["@version"], v150.meta["namespace"]) == ("1.5.0", NS_150)
    assert (v140["@version"], v140.meta["namespace"]) == ("1.4.0", NS_141)   # read as 1.4.x


def test_version_131_is_one_clear_finding():
    path = CORPUS / "collada" / "castle-engine" / "warnings" / "cart-collada131-no-matrix.dae"
    if not path.is_file():
        pytest.skip("corpus missing")
    report = modelgram.validate(path)
    assert [(f.code, f.line) for f in report.findings] == [("COLLADA_VERSION_UNREAD", 2)]
    assert "1.3.1" in report.findings[0].message and "1.4.1" in report.findings[0].message
    with pytest.raises(ParseError, match="COLLADA 1.3.1"):
        api.read(path)


def test_another_namespace_or_none_is_a_clear_error():
    for root in (b'<COLLADA version="1.4.1">', b'<COLLADA xmlns="urn:x" version="1.4.1">'):
        report = modelgram.validate(root + b"<asset/></COLLADA>", format="collada")
        assert [f.code for f in report.findings] == ["STRUCT_UNREADABLE"]
        assert NS_141 in report.findings[0].message


def test_encodings_are_detected_and_kept():
    """UTF-16 (with a byte order mark, no encoding declared) and UTF-8 with a byte order mark:
    detected by content whatever the name, read, and an edit stays in the file's encoding."""
    for name, encoding in (("cube_UTF16LE.dae", "utf-16"), ("cube_UTF8BOM.dae", "utf-8")):
        data = (CORPUS / "collada" / "assimp" / name).read_bytes()
        doc = api.parse(data)                            # no name: the content says it
        assert doc.format == "collada"
        text = doc["library_geometries"][0]["geometry"][0]["mesh"][0]["source"][0]["float_array"][0]
        text["#text"] = text["#text"] * 2
        out = api.dumps(doc)
        assert out[:3] == data[:3]                       # the byte order mark stays
        again = api.parse(out)
        edited = again["library_geometries"][0]["geometry"][0]["mesh"][0]["source"][0]["float_array"][0]
        assert np.array_equal(edited["#text"], text["#text"])
        assert edited["@count"] == str(len(text["#text"]))
        assert out.decode(encoding).lstrip("\ufeff")[:5] == "<?xml"


def test_an_edited_array_is_spliced_into_the_source():
    path = CORPUS / "collada" / "khronos-cts-1.4.1" / "shared_array.dae"
    data = path.read_bytes()
    doc = api.read(path)
    arrays = doc["library_geometries"][0]["geometry"][0]["mesh"][0]["source"]
    arrays[0]["float_array"][0]["#text"][0] = 0.5
    doc["@version"] = "1.4.0"
    out = api.dumps(doc)
    start = data.index(b">", data.index(b"<float_array")) + 1
    end = data.index(b"</float_array>")
    assert out.startswith(data[:start].replace(b'version="1.4.1"', b'version="1.4.0"'))
    assert out.endswith(data[end:])                      # the rest as it was
    assert api.parse(out)["library_geometries"][0]["geometry"][0]["mesh"][0]["source"][0][
        "float_array"][0]["#text"][0] == 0.5


def test_interleaved_children_keep_their_order():
    """A node's transforms apply in document order: translate, rotate, translate is no
    translate, translate, rotate. Read, built from data, and reordered by an edit."""
    text = (f'<COLLADA xmlns="{NS_141}" version="1.4.1"><library_nodes><node id="n">'
            '<translate>1 0 0</translate><rotate>0 0 1 90</rotate><translate>0 2 0</translate>'
            '</node></library_nodes></COLLADA>').encode()
    doc = api.parse(text, "collada")
    node = doc["library_nodes"][0]["node"][0]
    assert node["#order"] == ["translate", "rotate", "translate"]
    fresh = api.dumps(Document("collada", doc.data))
    tags = [etree.QName(c).localname for c in etree.fromstring(fresh).iter()][3:]
    assert tags == ["translate", "rotate", "translate"]
    node["#order"] = ["rotate", "translate", "translate"]
    edited = etree.fromstring(api.dumps(doc))
    assert [(etree.QName(c).localname, c.text) for c in edited[0][0]] == [
        ("rotate", "0 0 1 90"), ("translate", "1 0 0"), ("translate", "0 2 0")]
    plain = api.parse(f'<COLLADA xmlns="{NS_141}" version="1.4.1"><asset/><asset/>'
                      '</COLLADA>'.encode(), "collada")
    assert "#order" not in plain.data                  # runs one after another: no order kept


def test_a_document_built_from_data_is_in_its_versions_namespace():
    doc = Document("collada", {"@version": "1.5.0", "asset": [{}]})
    out = api.dumps(doc)
    assert etree.QName(etree.fromstring(out)).namespace == NS_150
    doc = Document("collada", {"@version": "1.4.1", "asset": [{}]})
    assert etree.QName(etree.fromstring(api.dumps(doc))).namespace == NS_141


def test_bad_array_tokens_and_counts_are_findings():
    path = CORPUS / "collada" / "assimp" / "broken" / "box_nested_animation_4286.dae"
    report = modelgram.validate(path)
    assert ("XML_ARRAY_COUNT", 39) in {(f.code, f.line) for f in report.findings}
    fresh = api.dumps(Document("collada", api.read(path).data))     # the count is derived
    assert b'count="24">1 1 1' in fresh
    assert "XML_ARRAY_COUNT" not in modelgram.validate(fresh, format="collada").codes()
    data = (CORPUS / "collada" / "khronos-cts-1.4.1" / "shared_array.dae").read_bytes()
    broken = data.replace(b"<float_array", b"<float_array", 1)
    at = broken.index(b">", broken.index(b"<float_array")) + 1
    broken = broken[:at] + b"1.0f " + broken[at:]
    report = modelgram.validate(broken, format="collada")
    assert "XML_ARRAY_VALUE" in report.codes()


@pytest.mark.parametrize("path", FILES[::3], ids=ids)
def test_truncations_and_flips_never_raise_a_foreign_exception(path):
    """Every 97th truncation and 60 random byte flips of a third of the corpus: findings or
    modelgram's own error."""
    data = path.read_bytes()
    rng = random.Random(path.name)
    cuts = list(range(0, len(data), max(1, len(data) // 40)))
    variants = [data[:n] for n in cuts]
    for _ in range(60):
        b = bytearray(data)
        b[rng.randrange(len(b))] = rng.randrange(256)
        variants.append(bytes(b))
    for v in variants:
        report = modelgram.validate(v, format="collada")
        assert report is not None
        try:
            api.dumps(api.parse(v, "collada"))
        except ModelgramError:
            pass


def test_info_on_a_format_without_a_scene_mapping(capsys):
    from modelgram.runtime.cli import main
    assert main(["info", str(CORPUS / "collada" / "assimp" / "duck.dae")]) == 0
    out = capsys.readouterr()
    assert "format:" in out.out and "collada" in out.out and "broken" not in out.err


def _xml_mutants(data: bytes, rng: random.Random, n: int) -> list[bytes]:
    """Mutants an XML-aware fuzzer makes: an element dropped or doubled, an attribute dropped
    or set to a number, a token of a list text corrupted."""
    out = []
    for _ in range(n):
        root = etree.fromstring(data, etree.XMLParser(huge_tree=True))
        nodes = [e for e in root.iter() if isinstance(e.tag, str) and e is not root]
        el = rng.choice(nodes)
        how = rng.randrange(5)
        if how == 0:
            el.getparent().remove(el)
        elif how == 1:
            el.addnext(etree.fromstring(etree.tostring(el)))
        elif how == 2 and el.attrib:
            del el.attrib[rng.choice(list(el.attrib))]
        elif how == 3 and el.attrib:
            el.set(rng.choice(list(el.attrib)), rng.choice(["-1", "0", "999999999999", "x", ""]))
        elif el.text and el.text.split():
            tokens = el.text.split()
            tokens[rng.randrange(len(tokens))] = rng.choice(["-5", "1e999", "nan", "x", "9" * 30])
            el.text = " ".join(tokens)
        out.append(etree.tostring(root.getroottree(), xml_declaration=True, encoding="utf-8"))
    return out


@pytest.mark.parametrize("path", READ[::2], ids=ids)
def test_xml_aware_mutants_give_findings_never_a_foreign_exception(path):
    rng = random.Random(path.name)
    for mutant in _xml_mutants(path.read_bytes(), rng, 25):
        report = modelgram.validate(mutant, format="collada")
        assert report is not None
        try:
            doc = api.parse(mutant, "collada")
            api.dumps(Document("collada", doc.data))
        except ModelgramError:
            pass
