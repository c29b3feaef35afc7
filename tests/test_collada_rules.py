"""COLLADA's semantic checks: Khronos' DAEValidator (opencollada-tools, `--check-links
--check-unique-ids --check-unique-sids`) is the oracle on every corpus file and on a document
breaking every link kind (each problem it reports is one of our findings at the same line, and
each of our link, id and sid findings one it reports); then each geometry check alone:
accessors within their arrays, primitives' index lists against count / inputs / vcount, indices
within their sources, finite numbers."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

import modelgram
from modelgram.schemas.collada.collada import NS_141

from conftest import CORPUS, corpus_files

DAEVALIDATOR = Path("/usr/lib/opencollada/DAEValidator")
FILES = [p for p in corpus_files("collada", "*") if p.is_file()
         and p.suffix.lower() in (".dae", ".xml") and "collada131" not in p.name]
ids = lambda p: str(p.relative_to(CORPUS))              # noqa: E731
# our codes for what DAEValidator reports
KINDS = {"Duplicated id": {"XML_ID_DUPLICATE"},
         "Duplicated sid": {"COLLADA_SID_DUPLICATE"},
         "contains non-escaped characters": {"COLLADA_ID_UNESCAPED"},
         "Can't resolve #": {"XML_URI_UNRESOLVED"},
         "Can't resolve file:": {"COLLADA_FILE_MISSING", "LINK_OUTSIDE"}}
OURS = set().union(*KINDS.values())
_REPORT = re.compile(r"^file://.*?:(\d+): (.*)$")


def daevalidator(path: Path) -> set[tuple[int, str]]:
    """(line, kind) of each problem DAEValidator reports. Left out: its "Can't resolve" of
    a 1.5 <init_from>'s blank text (before its <ref>) as the document's folder: no link is
    there (spec_notes/collada.md)."""
    if not DAEVALIDATOR.is_file():
        pytest.skip("DAEValidator (Debian opencollada-tools) is not installed")
    run = subprocess.run([str(DAEVALIDATOR), str(path), "--check-links", "--check-unique-ids",
                          "--check-unique-sids"], capture_output=True, text=True, timeout=60)
    found = set()
    for text in (run.stdout + run.stderr).splitlines():
        m = _REPORT.match(text)
        if not m:
            continue
        line, message = int(m.group(1)), m.group(2)
        if message.startswith("Can't resolve file:") and message.endswith("/"):
            continue                                     # the folder: a blank init_from
        kind = next(k for k in KINDS if k in message)
        found.add((line, kind))
    return found


def ours(path_or_data, **kw) -> set[tuple[int, str]]:
    report = modelgram.validate(path_or_data, format="collada", max_findings=10000, **kw)
    return {(f.line, next(k for k, codes in KINDS.items() if f.code in codes))
            for f in report.findings if f.code in OURS}


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_daevalidator_and_we_report_the_same_problems(path):
    assert ours(path) == daevalidator(path)


def test_some_corpus_files_have_such_problems():
    if not FILES:
        pytest.skip("corpus missing")
    assert sum(bool(ours(p)) for p in FILES) >= 12


LINKS = f'''<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="{NS_141}" version="1.4.1">
  <asset><created>2020-01-01T00:00:00</created><modified>2020-01-01T00:00:00</modified></asset>
  <library_images>
    <image id="img1"><init_from>missing.png</init_from></image>
    <image id="img2"><init_from>there.png</init_from></image>
    <image id="img3"><init_from>sub/..%2Fthere.png</init_from></image>
  </library_images>
  <library_effects><effect id="fx"><profile_COMMON><technique sid="t"><constant/></technique>
  </profile_COMMON></effect></library_effects>
  <library_materials><material id="m"><instance_effect url="#fxX"/></material></library_materials>
  <library_geometries><geometry id="g"><mesh>
    <source id="s"><float_array id="a" count="3">1 2 3</float_array>
      <technique_common><accessor source="#aX" count="1" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#sX"/></vertices>
    <triangles count="1" material="mat"><input semantic="VERTEX" source="#vX" offset="0"/><p>0 0 0</p></triangles>
  </mesh></geometry></library_geometries>
  <library_controllers><controller id="c"><skin source="#gX"><joints><input semantic="JOINT" source="#jX"/><input semantic="INV_BIND_MATRIX" source="#ibX"/></joints><vertex_weights count="0"><input semantic="JOINT" source="#jX" offset="0"/><input semantic="WEIGHT" source="#wX" offset="1"/></vertex_weights></skin></controller></library_controllers>
  <library_animations><animation id="an"><source id="as"><float_array id="asa" count="1">0</float_array></source>
    <sampler id="sm"><input semantic="INPUT" source="#asX"/></sampler><channel source="#smX" target="n/t.X"/></animation></library_animations>
  <library_visual_scenes><visual_scene id="vs">
    <node id="n" sid="dup"><translate sid="t">0 0 0</translate><translate sid="t">0 0 0</translate>
      <instance_geometry url="#gX"><bind_material><technique_common><instance_material symbol="mat" target="#mX"/></technique_common></bind_material></instance_geometry>
      <instance_controller url="#c"><skeleton>#skX</skeleton></instance_controller>
      <instance_node url="other.dae#n"/>
      <instance_node url="there.dae#n"/>
      <node id="a:b" sid="dup"/>
      <node id="n"/>
    </node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#vsX"/></scene>
</COLLADA>
'''


def test_every_link_kind_as_daevalidator_sees_it(tmp_path):
    (tmp_path / "there.png").write_bytes(b"")
    (tmp_path / "there.dae").write_text(LINKS)       # its #n is there (DAEValidator looks)
    (tmp_path / "sub").mkdir()
    path = tmp_path / "links.dae"
    path.write_text(LINKS)
    theirs = daevalidator(path)
    assert len(theirs) >= 14
    assert ours(path) == theirs


def test_bytes_have_no_folder_for_files():
    """Files are looked for beside a document read from disk only."""
    report = modelgram.validate(LINKS.encode(), format="collada")
    assert "COLLADA_FILE_MISSING" not in report.codes()
    assert "XML_URI_UNRESOLVED" in report.codes()


def test_a_percent_escaped_fragment_names_its_id():
    """`#a%20b` names id "a b" (RFC 3986: the fragment is unescaped); DAEValidator compares
    the escaped text and reports it unresolved: the one place we disagree (no corpus file
    has it)."""
    text = LINKS.replace('id="a:b"', 'id="a b"').replace('"other.dae#n"', '"#a%20b"')
    report = modelgram.validate(text.encode(), format="collada")
    unresolved = [f.message for f in report.findings if f.code == "XML_URI_UNRESOLVED"]
    assert not any("a%20b" in m for m in unresolved)
    assert "COLLADA_ID_UNESCAPED" in report.codes()


# -- geometry -----------------------------------------------------------------------------------

def mesh(primitive: str, sources: str = "", count: int = 4) -> bytes:
    return f'''<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="{NS_141}" version="1.4.1">
  <asset><created>2020-01-01T00:00:00</created><modified>2020-01-01T00:00:00</modified></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="s"><float_array id="a" count="12">0 0 0 1 0 0 0 1 0 1 1 0</float_array>
      <technique_common><accessor source="#a" count="{count}" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <source id="n"><float_array id="na" count="3">0 0 1</float_array>
      <technique_common><accessor source="#na" count="1" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    {sources}
    <vertices id="v"><input semantic="POSITION" source="#s"/></vertices>
    {primitive}
  </mesh></geometry></library_geometries>
</COLLADA>
'''.encode()


INPUTS = '<input semantic="VERTEX" source="#v" offset="0"/><input semantic="NORMAL" source="#n" offset="1"/>'
GOOD = {
    "triangles": f'<triangles count="2">{INPUTS}<p>0 0 1 0 2 0 1 0 3 0 2 0</p></triangles>',
    "lines": f'<lines count="2">{INPUTS}<p>0 0 1 0 2 0 3 0</p></lines>',
    "polylist": f'<polylist count="2">{INPUTS}<vcount>3 4</vcount>'
                '<p>0 0 1 0 2 0 0 0 1 0 3 0 2 0</p></polylist>',
    "polygons": f'<polygons count="2">{INPUTS}<p>0 0 1 0 2 0</p><ph><p>0 0 1 0 3 0 2 0</p>'
                '<h>0 0 1 0 2 0</h></ph></polygons>',
    "tristrips": f'<tristrips count="1">{INPUTS}<p>0 0 1 0 2 0 3 0</p></tristrips>',
    "trifans": f'<trifans count="1">{INPUTS}<p>0 0 1 0 2 0 3 0</p></trifans>',
    "linestrips": f'<linestrips count="2">{INPUTS}<p>0 0 1 0</p><p>2 0 3 0</p></linestrips>',
}
GEOMETRY = {"COLLADA_ACCESSOR_RANGE", "COLLADA_ACCESSOR_STRIDE", "COLLADA_PRIMITIVE_COUNT",
            "COLLADA_INDEX_RANGE", "COLLADA_FLOAT_FINITE"}


def geometry_findings(data: bytes) -> list[tuple[str, int]]:
    report = modelgram.validate(data, format="collada")
    return [(f.code, f.line) for f in report.findings if f.code in GEOMETRY]


@pytest.mark.parametrize("kind", GOOD)
def test_consistent_primitives_are_clean(kind):
    data = mesh(GOOD[kind])
    assert geometry_findings(data) == []
    assert modelgram.validate(data, format="collada").ok


BAD = [
    ("triangles", ('count="2"', 'count="3"'), "COLLADA_PRIMITIVE_COUNT"),
    ("triangles", ("3 0 2 0</p>", "3 0 2</p>"), "COLLADA_PRIMITIVE_COUNT"),   # odd length
    ("triangles", ("<p>0 0 1", "<p>4 0 1"), "COLLADA_INDEX_RANGE"),           # past 4 vertices
    ("triangles", ("<p>0 0 1 0", "<p>0 1 1 0"), "COLLADA_INDEX_RANGE"),       # 1 normal only
    ("lines", ('count="2"', 'count="1"'), "COLLADA_PRIMITIVE_COUNT"),
    ("polylist", ("<vcount>3 4</vcount>", "<vcount>3 3</vcount>"), "COLLADA_PRIMITIVE_COUNT"),
    ("polylist", ("<vcount>3 4</vcount>", "<vcount>3 4 1</vcount>"), "COLLADA_PRIMITIVE_COUNT"),
    ("polygons", ('count="2"', 'count="3"'), "COLLADA_PRIMITIVE_COUNT"),
    ("polygons", ("<h>0 0 1 0 2 0</h>", "<h>0 0 1 0 9 0</h>"), "COLLADA_INDEX_RANGE"),
    ("tristrips", ('count="1"', 'count="2"'), "COLLADA_PRIMITIVE_COUNT"),
    ("trifans", ("3 0</p>", "3 7</p>"), "COLLADA_INDEX_RANGE"),
    ("linestrips", ('count="2"', 'count="1"'), "COLLADA_PRIMITIVE_COUNT"),
]


@pytest.mark.parametrize("kind, change, code", BAD, ids=[f"{k}-{c}" for k, _, c in BAD])
def test_each_inconsistency_is_its_finding(kind, change, code):
    text = GOOD[kind].replace(*change, 1)
    assert text != GOOD[kind]
    data = mesh(text)
    found = geometry_findings(data)
    line = data.decode().splitlines().index(next(
        x for x in data.decode().splitlines() if f"<{kind}" in x)) + 1
    assert found == [(code, line)], found


def test_accessors_within_their_arrays():
    assert geometry_findings(mesh(GOOD["triangles"])) == []
    past = mesh(GOOD["triangles"].replace("1 0 3 0", "1 0 3 0"), count=5)   # 5 x 3 > 12
    found = geometry_findings(past)
    assert ("COLLADA_ACCESSOR_RANGE", 6) in found
    narrow = mesh(GOOD["triangles"]).replace(b'count="4" stride="3"', b'count="4" stride="2"')
    assert ("COLLADA_ACCESSOR_STRIDE", 6) in geometry_findings(narrow)
    offset = mesh(GOOD["triangles"]).replace(b'count="4" stride="3"',
                                             b'count="4" stride="3" offset="1"')
    assert ("COLLADA_ACCESSOR_RANGE", 6) in geometry_findings(offset)


def test_non_finite_numbers():
    data = mesh(GOOD["triangles"]).replace(b">0 0 0 1 0 0", b">0 NaN 0 1 INF 0")
    report = modelgram.validate(data, format="collada")
    finite = [f for f in report.findings if f.code == "COLLADA_FLOAT_FINITE"]
    assert [(f.line, f.severity.name) for f in finite] == [(5, "WARNING")]
    assert "2 values" in finite[0].message and "COLLADA_SCHEMA" not in report.codes()
    for path in (CORPUS / "collada" / "khronos-cts-1.4.1").glob("[NI][aN]*.dae"):
        assert "COLLADA_FLOAT_FINITE" in modelgram.validate(path).codes()


def test_the_corpus_has_no_geometry_inconsistency():
    """Every real file's accessors, primitives and indices agree (pycollada's empty
    triangles: stride 0 with count 0 reads nothing, not judged)."""
    for path in FILES:
        found = [c for c, _ in geometry_findings(path.read_bytes()) if c != "COLLADA_FLOAT_FINITE"]
        assert found == [], path


# -- skins --------------------------------------------------------------------------------------

SKIN = CORPUS / "collada" / "khronos-cts-1.4.1" / "skin_1_influence.dae"
SKINS = {"COLLADA_SKIN_COUNT", "COLLADA_SKIN_INDEX", "COLLADA_SKIN_WEIGHTS"}


def skin_findings(data: bytes) -> list[tuple[str, int]]:
    report = modelgram.validate(data, format="collada")
    return [(f.code, f.line) for f in report.findings if f.code in SKINS]


def test_a_consistent_skin_is_clean():
    assert skin_findings(SKIN.read_bytes()) == []


@pytest.mark.parametrize("change, found", [
    ((b'<vertex_weights count="1000">', b'<vertex_weights count="999">'),
     [("COLLADA_SKIN_COUNT", 154)]),                               # vcount 1000, base 1000
    ((b"<vcount>1 1 1", b"<vcount>2 1 1"), [("COLLADA_SKIN_COUNT", 154)]),
    ((b"<v>0 0 0 0", b"<v>5 0 0 0"), [("COLLADA_SKIN_INDEX", 158)]),     # one joint
    ((b"<v>0 0 0 0", b"<v>-1 0 0 0"), []),                               # the bind shape
    ((b"<v>0 0 0 0", b"<v>0 9 0 0"), [("COLLADA_SKIN_INDEX", 158)]),     # one weight
], ids=["count", "vcount", "joint", "bind-shape", "weight"])
def test_each_skin_inconsistency_is_its_finding(change, found):
    data = SKIN.read_bytes()
    assert change[0] in data
    assert skin_findings(data.replace(*change, 1)) == found


def test_weights_summing_to_other_than_one():
    """assimp's library_animation_clips.dae: two of its 72 vertices' weights sum to 0.971
    (checked by hand with lxml and numpy)."""
    path = CORPUS / "collada" / "assimp" / "library_animation_clips.dae"
    report = modelgram.validate(path)
    weights = [f for f in report.findings if f.code == "COLLADA_SKIN_WEIGHTS"]
    assert len(weights) == 1 and "2 vertices" in weights[0].message
    assert "vertex 4: 0.971075" in weights[0].message and weights[0].severity.name == "WARNING"


# -- animations and morphs ----------------------------------------------------------------------

ANIM = CORPUS / "collada" / "khronos-cts-1.4.1" / "1anim.dae"
MORPH = CORPUS / "collada" / "khronos-cts-1.4.1" / "morph_two_targets.dae"
SAMPLING = {"COLLADA_SAMPLER_KEYS", "COLLADA_SAMPLER_TIMES", "COLLADA_MORPH_TARGETS"}


def sampling_findings(data: bytes) -> list[tuple[str, int]]:
    report = modelgram.validate(data, format="collada")
    return [(f.code, f.line) for f in report.findings if f.code in SAMPLING]


@pytest.mark.parametrize("path, change, found", [
    (ANIM, None, []),
    (MORPH, None, []),
    (ANIM, (b'<accessor count="2" source="#prop_translate_prop_translate_translate-output-array"',
            b'<accessor count="1" source="#prop_translate_prop_translate_translate-output-array"'),
     [("COLLADA_SAMPLER_KEYS", 81)]),
    (ANIM, (b'translate-input-array" count="2">0 5<', b'translate-input-array" count="2">5 0<'),
     [("COLLADA_SAMPLER_TIMES", 81)]),
    (MORPH, (b'<accessor count="2" source="#morph-weights-array">',
             b'<accessor count="1" source="#morph-weights-array">'),
     [("COLLADA_MORPH_TARGETS", 168)]),
], ids=["anim", "morph", "keys", "times", "targets"])
def test_samplers_and_morphs(path, change, found):
    data = path.read_bytes()
    if change:
        assert change[0] in data
        data = data.replace(*change, 1)
    assert sampling_findings(data) == found
