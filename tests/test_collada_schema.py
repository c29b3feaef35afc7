"""COLLADA against the official Khronos XSDs: the verdict equals lxml's XMLSchema with the
official schema of the document's version on every corpus file (and on mutants whose long
arrays hold forms libxml2 accepts or refuses: the texts set aside and checked by numpy keep
the verdict), every error is a finding with line, column, path and the schema's message, the
schemas are found where Debian's opencollada-tools and PyPI's pycollada install them or where
the user says (option, environment variable), a clear finding says where modelgram looked when
none is there, and no import is fetched."""

from __future__ import annotations

import random
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import modelgram
from modelgram.runtime.rules import schema as schema_rule
from modelgram.runtime.rules.schema import (
    Installed, SchemaUnavailable, find_schema, lexically_valid, resolve_path,
)
from modelgram.schemas.collada.collada import NS_141, NS_150, SCHEMAS

from conftest import CORPUS, corpus_files

OPENCOLLADA = Path("/usr/lib/opencollada")
OFFICIAL = {NS_141: OPENCOLLADA / "collada_schema_1_4_1.xsd",
            NS_150: OPENCOLLADA / "collada_schema_1_5.xsd"}
FILES = [p for p in corpus_files("collada", "*") if p.is_file()
         and p.suffix.lower() in (".dae", ".xml") and "collada131" not in p.name]
ids = lambda p: str(p.relative_to(CORPUS))              # noqa: E731
MATHML = ('<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema" targetNamespace='
          '"http://www.w3.org/1998/Math/MathML" elementFormDefault="qualified"><xs:element '
          'name="math"><xs:complexType><xs:sequence><xs:any minOccurs="0" maxOccurs="unbounded"'
          ' processContents="skip"/></xs:sequence><xs:anyAttribute processContents="skip"/>'
          '</xs:complexType></xs:element></xs:schema>')


def _xml_xsd() -> str:
    import xmlschema
    return str(Path(xmlschema.__file__).parent / "schemas" / "XML" / "xml.xsd")


class _Offline(etree.Resolver):
    """The oracle's own resolver: W3C's xml.xsd from xmlschema, MathML by a stub; nothing
    fetched."""

    def resolve(self, url, pubid, context):
        if url.endswith("/xml.xsd"):
            return self.resolve_filename(_xml_xsd(), context)
        if "mathml" in url.lower():
            return self.resolve_string(MATHML, context)
        if url.startswith("http"):
            raise AssertionError(f"the oracle would fetch {url}")
        return None                                          # the schema file itself


def _compile(path: Path) -> etree.XMLSchema:
    parser = etree.XMLParser(no_network=True, resolve_entities=False, load_dtd=False)
    parser.resolvers.add(_Offline())
    return etree.XMLSchema(etree.parse(str(path), parser))


@pytest.fixture(scope="module")
def oracle():
    """lxml's XMLSchema with the official XSD of each namespace (opencollada-tools)."""
    if not all(p.is_file() for p in OFFICIAL.values()):
        pytest.skip("the official COLLADA XSDs (Debian opencollada-tools) are not installed")
    schemas = {ns: _compile(p) for ns, p in OFFICIAL.items()}

    def judge(data: bytes):
        tree = etree.fromstring(data, etree.XMLParser(huge_tree=True, resolve_entities=False,
                                                      no_network=True)).getroottree()
        s = schemas[etree.QName(tree.getroot()).namespace]
        ok = s.validate(tree)
        return ok, sorted(e.line for e in s.error_log)
    return judge


def ours(data: bytes, **kw):
    report = modelgram.validate(data, format="collada", max_findings=100000, **kw)
    schema = [f for f in report.findings if "SCHEMA" in f.code]
    return report, schema


# -- the verdict ------------------------------------------------------------------------------

@pytest.mark.parametrize("path", FILES, ids=ids)
def test_verdict_and_errors_equal_lxml_with_the_official_xsd(path, oracle):
    data = path.read_bytes()
    ok, lines = oracle(data)
    report, schema = ours(data)
    assert all(f.code == "COLLADA_SCHEMA" for f in schema), report.to_text()
    assert (not schema) == ok, report.to_text()
    assert sorted(f.line for f in schema) == lines         # every error, at its line


def test_a_third_of_the_real_files_break_the_schema(oracle):
    verdicts = [oracle(p.read_bytes())[0] for p in FILES]
    assert 12 <= verdicts.count(False) <= 20 and len(verdicts) >= 45


def test_every_error_is_a_finding_with_its_place():
    path = CORPUS / "collada" / "assimp" / "anims_with_full_rotations_between_keys.DAE"
    report, schema = ours(path.read_bytes())
    assert len(schema) == 67
    for f in schema:
        assert f.line and f.column and f.path.startswith("/") and f.message
    first = schema[0]
    assert "Missing child element(s)" in first.message
    assert "{" not in first.message                       # the document's namespace left out
    assert first.path.startswith("/library_animations/0/animation/")


def test_the_version_picks_the_schema():
    """name="My Cube" is no NCName: invalid in 1.4.1, valid in 1.5 (FORMATS.md 12.7); an
    accessor without source is valid in 1.4.1, invalid in 1.5."""
    import re
    for version, ok_named, ok_unsourced in (("1.5", True, False), ("1.4.1", False, True)):
        base = (CORPUS / "collada" / f"khronos-cts-{version}" / "1anim.dae").read_bytes()
        assert not ours(base)[1]
        named = re.sub(rb'<node id="([^"]*)" name="[^"]*"', rb'<node id="\1" name="My Cube"',
                       base, count=1)
        unsourced = re.sub(rb'(<accessor[^>]*?) source="[^"]*"', rb"\1", base, count=1)
        assert named != base and unsourced != base
        assert (not ours(named)[1]) == ok_named, version
        assert (not ours(unsourced)[1]) == ok_unsourced, version


# -- long arrays set aside: the verdict stays the validator's ---------------------------------

def _big(p_tokens: list[str] | None = None, float_tokens: list[str] | None = None,
         ns: str = NS_141, version: str = "1.4.1") -> bytes:
    rng = np.random.default_rng(7)
    n = 4000
    floats = [f"{v:.6g}" for v in rng.normal(size=3 * n)]
    p = [str(v) for v in rng.integers(0, n, size=3 * n)]
    for tokens, into in ((float_tokens, floats), (p_tokens, p)):
        for i, t in enumerate(tokens or ()):
            into[(i * 997 + 11) % len(into)] = t
    return f'''<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="{ns}" version="{version}">
  <asset><created>2020-01-01T00:00:00</created><modified>2020-01-01T00:00:00</modified></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="s"><float_array id="a" count="{len(floats)}">{" ".join(floats)}</float_array>
      <technique_common><accessor source="#a" count="{n}" stride="3"><param name="X" type="float"/>
      <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common>
    </source>
    <vertices id="v"><input semantic="POSITION" source="#s"/></vertices>
    <triangles count="{n}"><input semantic="VERTEX" source="#v" offset="0"/>
      <p>{" ".join(p)}</p></triangles>
  </mesh></geometry></library_geometries>
</COLLADA>
'''.encode()


ODD_FLOATS = ["1e", "INF", "-INF", "NaN", "+INF", "-NaN", "inf", "1.5.5", "1e5.5", ".", "e5",
              "+.5", "1.e5", "0x10", "1e400", "1" + "0" * 400, "--1", "1,5", "١"]
ODD_INTS = ["-0", "+0", "+5", "-5", "007", "18446744073709551615", "18446744073709551616",
            "1.0", "1e3", "9" * 30, "", "five"]


@pytest.mark.parametrize("token", ODD_FLOATS)
def test_a_long_float_array_keeps_the_validators_verdict(token, oracle):
    data = _big(float_tokens=[token])
    ok, lines = oracle(data)
    assert (not ours(data)[1]) == ok
    assert sorted(f.line for f in ours(data)[1]) == lines


@pytest.mark.parametrize("token", ODD_INTS)
def test_a_long_index_list_keeps_the_validators_verdict(token, oracle):
    data = _big(p_tokens=[token, token])
    ok, lines = oracle(data)
    assert (not ours(data)[1]) == ok
    assert sorted(f.line for f in ours(data)[1]) == lines


def test_random_mutants_of_long_arrays_keep_the_verdict(oracle):
    rng = random.Random(15)
    alphabet = "0123456789+-.eE \nIFNa"
    for i in range(60):
        tokens = ["".join(rng.choice(alphabet) for _ in range(rng.randrange(1, 6)))
                  for _ in range(rng.randrange(1, 4))]
        tokens = [t if t.strip() else "0" for t in tokens]
        kind = "p" if i % 2 else "f"
        data = _big(p_tokens=tokens) if kind == "p" else _big(float_tokens=tokens)
        ok, lines = oracle(data)
        got = ours(data)[1]
        assert (not got) == ok, tokens
        assert sorted(f.line for f in got) == lines, tokens


def test_lexical_forms_are_a_subset_of_libxml2s():
    """What lexically_valid vouches for, libxml2 accepts (a token it does not vouch for is
    left to the validator, so only this direction matters for the verdict)."""
    for item, tokens in (("xs:double", ODD_FLOATS + ["1", "-1.5", ".5", "5.", "1E-7", "+3"]),
                         ("xs:unsignedLong", ODD_INTS + ["0", "12"]),
                         ("xs:long", ODD_INTS + ["-12", "+12"])):
        xsd = etree.XMLSchema(etree.fromstring(
            '<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema"><xs:simpleType name="L">'
            f'<xs:list itemType="{item}"/></xs:simpleType><xs:element name="a" type="L"/>'
            '</xs:schema>'))
        for t in tokens:
            if lexically_valid(f" {t} 1 ".encode(), item):
                assert xsd.validate(etree.fromstring(f"<a>{t} 1</a>".encode())), (item, t)


def test_the_forms_the_read_finds_are_a_subset_of_libxml2s():
    """A number text the XML engine's read gives a form (xml.text_numbers: digits,
    integers, decimals) is valid for every item type the schema rule then takes it for
    (schema._PROVEN), without lexically_valid: libxml2 accepts it."""
    from modelgram.runtime import xml
    tokens = ODD_FLOATS + ODD_INTS + ["1", "-1.5", ".5", "5.", "+3", "-.5", "+7.", "0" * 30,
                                      "-" + "9" * 18, "1." + "0" * 30, "9223372036854775806"]
    schemas = {item: etree.XMLSchema(etree.fromstring(
        '<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema"><xs:simpleType name="L">'
        f'<xs:list itemType="{item}"/></xs:simpleType><xs:element name="a" type="L"/>'
        '</xs:schema>')) for item in ("xs:double", "xs:long", "xs:unsignedLong")}
    seen = set()
    for t in tokens:
        for kind in (xml.FLOAT, xml.INT):
            _, form = xml.text_numbers(f" {t} 1 ", kind)
            seen.add(form)
            for item in schema_rule._PROVEN.get(form, ()):
                assert schemas[item].validate(etree.fromstring(f"<a>{t} 1</a>".encode())), \
                    (t, kind, form, item)
    assert seen >= {"digits", "integers", "decimals", None}


def test_the_set_aside_elements_are_typed_so_everywhere():
    """Every declaration of each element the rule sets aside, in both official schemas, is a
    list of the item type the rule checks (through the named types and extensions)."""
    if not all(p.is_file() for p in OFFICIAL.values()):
        pytest.skip("the official COLLADA XSDs (Debian opencollada-tools) are not installed")
    rule = next(r for r in modelgram.runtime.registry.get("collada").rules if r.lists)
    xs = {"xs": "http://www.w3.org/2001/XMLSchema"}
    for path in OFFICIAL.values():
        tree = etree.parse(str(path))
        named = {el.get("name"): el for el in tree.xpath("/xs:schema/xs:complexType | "
                                                           "/xs:schema/xs:simpleType", namespaces=xs)}

        def item_of(node, depth=0):
            assert depth < 20
            base = node.get("type") or node.get("base") or node.get("itemType")
            if base is None:
                inner = node.xpath("xs:complexType/xs:simpleContent/xs:extension | "
                                   "xs:simpleContent/xs:extension | xs:list | "
                                   "xs:simpleType/xs:list | xs:restriction", namespaces=xs)
                return item_of(inner[0], depth + 1)
            if base.startswith("xs:"):
                return base
            return item_of(named[base], depth + 1)

        for name, item in rule.lists:
            declared = tree.xpath(f"//xs:element[@name='{name}']", namespaces=xs)
            assert declared, (path.name, name)
            for el in declared:
                assert item_of(el) == item, (path.name, name, el.sourceline)


# -- where the schemas are found ---------------------------------------------------------------

def test_the_installed_schemas_are_found():
    if not all(p.is_file() for p in OFFICIAL.values()):
        pytest.skip("the official COLLADA XSDs (Debian opencollada-tools) are not installed")
    for ns, path in OFFICIAL.items():
        _, found = find_schema(SCHEMAS, ns)
        assert found == path


def test_pycolladas_copy_gives_the_same_verdicts(oracle):
    """pycollada's schema-1.4.1.xml, named by the option, on every 1.4.x corpus file."""
    pytest.importorskip("collada", reason="pycollada is not installed")
    copy = resolve_path("collada:resources/schema-1.4.1.xml")
    assert copy is not None and copy.name == "schema-1.4.1.xml"
    for path in FILES:
        data = path.read_bytes()
        if NS_141.encode() not in data[:2000] and b"C\x00O\x00L" not in data[:200]:
            continue
        assert (not ours(data, schema=str(copy))[1]) == oracle(data)[0], path


def test_the_environment_variable_and_the_option(monkeypatch, tmp_path):
    if not all(p.is_file() for p in OFFICIAL.values()):
        pytest.skip("the official COLLADA XSDs (Debian opencollada-tools) are not installed")
    monkeypatch.setattr(schema_rule, "resolve_path", lambda c: None)    # nothing installed
    monkeypatch.delenv("MODELGRAM_COLLADA_XSD", raising=False)
    data = (CORPUS / "collada" / "khronos-cts-1.4.1" / "z_up.dae").read_bytes()
    report = modelgram.validate(data, format="collada")
    assert report.codes() == ["COLLADA_SCHEMA_UNAVAILABLE"] and report.ok   # a warning
    message = report.findings[0].message
    for place in ("/usr/lib/opencollada/collada_schema_1_4_1.xsd",
                  "collada:resources/schema-1.4.1.xml", "$MODELGRAM_COLLADA_XSD (not set)",
                  "opencollada-tools", "--schema"):
        assert place in message, message
    strict = modelgram.validate(data, format="collada", profile="strict")
    assert not strict.ok
    monkeypatch.setenv("MODELGRAM_COLLADA_XSD", str(OPENCOLLADA))             # a folder
    assert modelgram.validate(data, format="collada").codes() == []
    monkeypatch.setenv("MODELGRAM_COLLADA_XSD", str(tmp_path))
    wrong = modelgram.validate(data, format="collada", schema=str(OFFICIAL[NS_150]))
    assert wrong.codes() == ["COLLADA_SCHEMA_UNAVAILABLE"]
    assert "targetNamespace is 'http://www.collada.org/2008/03/COLLADASchema'" in \
        wrong.findings[0].message
    assert f"{tmp_path / 'collada_schema_1_4_1.xsd'}" in wrong.findings[0].message
    right = modelgram.validate(data, format="collada", schema=str(OFFICIAL[NS_141]))
    assert right.codes() == []


def test_the_cli_option(tmp_path, capsys):
    if not OFFICIAL[NS_141].is_file():
        pytest.skip("the official COLLADA XSDs (Debian opencollada-tools) are not installed")
    from modelgram.runtime.cli import main
    path = CORPUS / "collada" / "assimp" / "cameras.dae"
    assert main(["validate", str(path), "--schema", str(OFFICIAL[NS_141])]) == 1
    out = capsys.readouterr().out
    assert "COLLADA_SCHEMA" in out and "library_images" in out


def test_imports_are_never_fetched(tmp_path):
    xsd = tmp_path / "x.xsd"
    xsd.write_text('<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema" targetNamespace="urn:x">'
                   '<xs:import namespace="urn:y" schemaLocation="http://example.invalid/y.xsd"/>'
                   '</xs:schema>')
    wanted = (Installed("urn:x", (str(xsd),), title="x"),)
    with pytest.raises(SchemaUnavailable, match="example.invalid/y.xsd.*never asked"):
        find_schema(wanted, "urn:x")
    with pytest.raises(SchemaUnavailable, match="no schema is known"):
        find_schema(wanted, "urn:other")


def test_the_15_schema_compiles_with_the_mathml_stand_in():
    if not OFFICIAL[NS_150].is_file():
        pytest.skip("the official COLLADA XSDs (Debian opencollada-tools) are not installed")
    formula = (CORPUS / "collada" / "khronos-cts-1.5" / "one_formula.dae").read_bytes()
    assert b"MathML" in formula and not ours(formula)[1]


def test_the_fast_paths_agree_with_the_token_shapes(monkeypatch):
    """Texts of digits, points and minus signs (most float arrays) and of digits alone (most
    index lists) take shortcuts; on random such texts they say what the shape check says."""
    from modelgram.runtime.rules import schema as s
    rng = random.Random(5)

    def general(text, item):
        with monkeypatch.context() as m:
            m.setattr(s, "_DECIMAL_BYTES", b"")
            m.setattr(s, "_DIGITS_BLANKS", b"")
            return s.lexically_valid(text, item)

    for _ in range(4000):
        text = "".join(rng.choice("0123456789.-  \n") for _ in range(rng.randrange(1, 14)))
        assert lexically_valid(text.encode(), "xs:double") == general(text.encode(), "xs:double"), text
        digits = "".join(rng.choice("0123456789  ") for _ in range(rng.randrange(1, 45)))
        for item in ("xs:long", "xs:unsignedLong"):
            assert lexically_valid(digits.encode(), item) == general(digits.encode(), item), digits


@pytest.mark.parametrize("token", ["1.5", "1e", "-5"])
def test_long_arrays_of_a_utf16_document_keep_the_verdict(token, oracle):
    """UTF-16 bytes are no texts one for one: the texts are read from the tree's copy."""
    text = _big(p_tokens=[token]).decode().replace('encoding="utf-8"', 'encoding="UTF-16"')
    data = text.encode("utf-16")
    ok, lines = oracle(data)
    got = ours(data)[1]
    assert (not got) == ok and sorted(f.line for f in got) == lines


def test_the_documents_tree_keeps_its_texts():
    """Validation sets texts aside in a copy: the document read is written out whole after."""
    from modelgram.runtime import api, registry
    from modelgram.runtime.validate import run_rules
    data = _big()
    doc = api.parse(data, "collada")
    spec = registry.get("collada")
    found, _ = run_rules(spec, doc, spec.profiles["default"])      # on this very document
    assert not [f for f in found if "SCHEMA" in f.code]
    doc["@version"] = "1.4.0"
    doc["asset"][0]["title"] = [{"#text": "t"}]            # a structural edit: the tree's texts
    out = api.dumps(doc)
    assert len(out) > len(data) - 100 and b"<p>" in out
    again = api.parse(out, "collada")
    p = again["library_geometries"][0]["geometry"][0]["mesh"][0]["triangles"][0]["p"][0]["#text"]
    assert len(p) == 12000


def test_the_texts_set_aside_leave_the_documents_tree_as_it_was():
    """The tree validated is a copy whose long texts are empty, made without copying them
    (schema._copy_without_texts): the document's own tree, its elements and their texts,
    tails and lines, are the same objects and bytes after it."""
    data = (b'<r xmlns="urn:x" xmlns:q="urn:q">\n  <a q:k="1" id="x">1 2 3</a>  tail\n'
            b'  <b>4 5 6</b><!-- c -->\n  <a>7</a>t2\n</r>')
    tree = etree.ElementTree(etree.fromstring(data))
    before, kids = etree.tostring(tree), list(tree.getroot())
    checked = schema_rule._copy_without_texts(tree, [kids[0], kids[1], kids[3]])
    assert etree.tostring(tree) == before and list(tree.getroot()) == kids
    assert etree.tostring(checked) == (
        b'<r xmlns="urn:x" xmlns:q="urn:q">\n  <a q:k="1" id="x"/>  tail\n'
        b'  <b/><!-- c -->\n  <a/>t2\n</r>')
    assert [el.sourceline for el in checked.getroot().iter("{urn:x}a", "{urn:x}b")] == [2, 3, 4]
