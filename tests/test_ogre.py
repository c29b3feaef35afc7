"""Ogre XML mesh and skeleton on the XML engine: the corpus round-trips byte for byte, edits
change only what they touch, our XSDs agree with Ogre's DTDs (lxml's DTD validation, the
oracle) on the corpus and on broken variants, the two tolerated deviations, every semantic
rule alone, golden reports, secure parsing and mutation robustness."""

from __future__ import annotations

import difflib
import json
import random
import re

import numpy as np
import pytest
from lxml import etree

import modelgram
from modelgram.fuzz import campaign
from modelgram.runtime import api, jsonio, registry
from modelgram.runtime.errors import ModelgramError, ParseError
from modelgram.runtime.xml import ABSENT_INT

from conftest import CORPUS, GOLDEN, REPO, UPDATE_GOLDEN, corpus_files
from ogre_samples import MESH, SKELETON

MESH_FILES = corpus_files("ogre", "*.mesh.xml")
SKELETON_FILES = corpus_files("ogre", "*.skeleton.xml")
XML_FILES = MESH_FILES + SKELETON_FILES
PEERS = REPO.parent / "shared" / "peers" / "ogre"
SCHEMA_CODES = {"XML_SCHEMA", "OGRE_BOOLEAN_SPELLING", "OGRE_POSE_EMPTY", "OGRE_FACES_MISSING"}

def edit(text: str, lines: dict[int, str]) -> bytes:
    """The text with its 1-based lines replaced (a line may become several or none)."""
    out = text.split("\n")
    for number, line in lines.items():
        out[number - 1] = line
    return "\n".join(out).encode()


def findings(data: bytes, fmt: str, profile=None) -> set[tuple[str, int, str]]:
    report = modelgram.validate(data, format=fmt, profile=profile)
    return {(f.code, f.line, f.path) for f in report.findings}


@pytest.fixture(scope="module")
def dtds():
    """Ogre's DTDs, the oracle. The mesh DTD's keyframe model is not deterministic, which
    libxml2 refuses for every keyframe; the oracle uses the same language written
    deterministically (as our XSD does). Everything else is Ogre's text."""
    mesh = (PEERS / "ogremeshxml.dtd").read_text()
    fixed = mesh.replace("<!ELEMENT keyframe ((position|(position,normal))*, poseref*)>",
                         "<!ELEMENT keyframe ((position,normal?)*, poseref*)>")
    assert fixed != mesh
    return {"ogre_mesh": etree.DTD(_bytes_io(fixed)),
            "ogre_skeleton": etree.DTD(str(PEERS / "ogreskeletonxml.dtd"))}


def _bytes_io(text):
    import io
    return io.BytesIO(text.encode())


# -- the base texts, the corpus --------------------------------------------------------------------

@pytest.mark.parametrize("text, fmt", [(MESH, "ogre_mesh"), (SKELETON, "ogre_skeleton")])
def test_the_base_texts_are_clean(text, fmt):
    report = modelgram.validate(text.encode(), format=fmt)
    assert report.findings == [], report.to_text()


@pytest.mark.parametrize("path", XML_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_corpus_round_trips_byte_for_byte(path):
    data = path.read_bytes()
    doc = api.read(path)
    assert doc.format == ("ogre_mesh" if path.name.endswith(".mesh.xml") else "ogre_skeleton")
    assert api.dumps(doc) == data
    back = jsonio.loads(jsonio.dumps(doc))               # through JSON too
    assert back == doc and api.dumps(back) == data


@pytest.mark.parametrize("path", XML_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_corpus_without_the_tree_rebuilds_the_same_infoset(path):
    """A document with no tree (as built in Python) is written from its data alone: parsing
    that gives an equal document and the same elements, attributes and order."""
    doc = api.read(path)
    fresh = modelgram.runtime.document.Document(doc.format, doc.data)
    again = api.parse(api.dumps(fresh), doc.format)
    assert again == doc
    assert _infoset(etree.fromstring(api.dumps(fresh))) == _infoset(etree.fromstring(path.read_bytes()))


def _infoset(el):
    """Tags, attributes (numbers by value: a document without its tree writes them in the
    canonical spelling), text and element order."""
    def value(text):
        try:
            return float(text)
        except ValueError:
            return text
    return (el.tag, {k: value(v) for k, v in el.attrib.items()}, (el.text or "").strip(),
            [_infoset(c) for c in el if isinstance(c.tag, str)])


def test_corpus_verdicts():
    """Clean files stay clean (warnings only: missing materials, tolerated deviations)."""
    for path in XML_FILES:
        report = modelgram.validate(path)
        assert report.ok, report.to_text()


def test_bulk_data_is_bound_to_arrays():
    path = CORPUS / "ogre" / "assimp-ogresdk" / "razor.mesh.xml"
    if not path.is_file():
        pytest.skip("corpus missing")
    doc = api.read(path)
    vertices = doc["sharedgeometry"][0]["vertexbuffer"][0]["vertex"]
    assert vertices.dtype.names == ("position", "normal", "texcoord_0")
    assert vertices["position"].shape == (588, 3) and vertices["texcoord_0"].shape == (588, 2)
    assert vertices["position"][0].tolist() == [-22.9469, -0.241053, 23.6274]
    faces = doc["submeshes"][0]["submesh"][0]["faces"][0]["face"]
    assert faces["v"].shape == (468, 3) and faces["v"].dtype == np.int64
    assert doc.view("positions").shape == (588, 3)


def test_skeleton_arrays():
    doc = api.parse(SKELETON.encode(), "ogre_skeleton")
    bones = doc["bones"][0]["bone"]
    assert bones["name"].tolist() == ["root", "arm", "hand"]
    assert np.isnan(bones["scale_factor"][[0, 2]]).all() and bones["scale_factor"][1] == 1
    kf = doc["animations"][0]["animation"][0]["tracks"][0]["track"][0]["keyframes"][0]["keyframe"]
    assert kf["time"].tolist() == [0, 0.5]
    assert kf["rotate_axis"].tolist() == [[0, 0, 1], [0, 0, 1]]
    assert np.isnan(kf["scale"][0]).all() and kf["scale"][1].tolist() == [1, 2, 1]
    assert "scale_factor" not in kf.dtype.names          # no keyframe has a factor


# -- edits ---------------------------------------------------------------------------------------

def _diff(a: bytes, b: bytes) -> list[str]:
    return [line for line in difflib.unified_diff(a.decode().split("\n"), b.decode().split("\n"),
                                                  lineterm="", n=0)
            if line[:1] in "+-" and not line.startswith(("+++", "---"))]


def test_editing_a_position_changes_only_that_attribute():
    doc = api.parse(MESH.encode(), "ogre_mesh")
    doc["sharedgeometry"][0]["vertexbuffer"][0]["vertex"]["position"][2, 1] = 0.75
    out = api.dumps(doc)
    assert _diff(MESH.encode(), out) == ['-\t\t\t\t<position x="1" y="1" z="0" />',
                                         '+\t\t\t\t<position x="1" y="0.75" z="0" />']
    assert len(out) == len(MESH.encode()) + 3


def test_editing_a_corpus_position_keeps_the_attribute_order_and_quotes():
    path = CORPUS / "ogre" / "assimp-thething" / "Mesh.mesh.xml"    # y x z order
    if not path.is_file():
        pytest.skip("corpus missing")
    data = path.read_bytes()
    doc = api.read(path)
    doc["sharedgeometry"][0]["vertexbuffer"][0]["vertex"]["position"][0, 0] = 1.5
    assert _diff(data, api.dumps(doc)) == [
        '-                <position y="0.199978" x="0.021103" z="0.188280"/>',
        '+                <position y="0.199978" x="1.5" z="0.188280"/>']


def test_attribute_edits_and_removals():
    doc = api.parse(MESH.encode(), "ogre_mesh")
    doc["submeshes"][0]["submesh"][0]["@material"] = 'a "quoted" <name>'
    del doc["submeshes"][0]["submesh"][0]["@use32bitindexes"]
    out = api.dumps(doc)
    assert _diff(MESH.encode(), out) == [
        '-\t\t<submesh material="quad" usesharedvertices="true" use32bitindexes="false" '
        'operationtype="triangle_list">',
        '+\t\t<submesh material="a &quot;quoted&quot; &lt;name>" usesharedvertices="true" '
        'operationtype="triangle_list">']
    assert api.parse(out, "ogre_mesh")["submeshes"][0]["submesh"][0]["@material"] == \
        'a "quoted" <name>'


def test_adding_and_dropping_records_derives_the_counts():
    doc = api.parse(MESH.encode(), "ogre_mesh")
    geometry = doc["sharedgeometry"][0]
    v = geometry["vertexbuffer"][0]["vertex"]
    geometry["vertexbuffer"][0]["vertex"] = np.concatenate([v, v[:1]])
    faces = doc["submeshes"][0]["submesh"][0]["faces"][0]
    faces["face"] = faces["face"][:1]
    out = api.dumps(doc)
    assert _diff(MESH.encode(), out) == [
        '-\t<sharedgeometry vertexcount="4">', '+\t<sharedgeometry vertexcount="5">',
        '+\t\t\t<vertex>', '+\t\t\t\t<position x="0" y="0" z="0" />',
        '+\t\t\t\t<normal x="0" y="0" z="1" />', '+\t\t\t\t<texcoord u="0" v="0" />',
        '+\t\t\t</vertex>',
        '-\t\t\t<faces count="2">', '+\t\t\t<faces count="1">',
        '-\t\t\t\t<face v1="0" v2="2" v3="3" />']
    again = api.parse(out, "ogre_mesh")
    assert again == doc and modelgram.validate(out, format="ogre_mesh").findings == []


def test_counts_are_derived_when_left_out():
    doc = api.parse(MESH.encode(), "ogre_mesh")
    del doc["sharedgeometry"][0]["@vertexcount"]
    del doc["submeshes"][0]["submesh"][0]["faces"][0]["@count"]
    assert api.dumps(doc) == MESH.encode()
    fresh = modelgram.runtime.document.Document("ogre_mesh", doc.data)
    assert b'vertexcount="4"' in api.dumps(fresh) and b'<faces count="2">' in api.dumps(fresh)


def test_absent_attributes_read_as_markers_and_stay_absent():
    data = edit(MESH, {28: '\t\t<submesh material="quad" operationtype="triangle_strip">',
                       31: '\t\t\t\t<face v1="3" />'})
    doc = api.parse(data, "ogre_mesh")
    faces = doc["submeshes"][0]["submesh"][0]["faces"][0]["face"]
    assert faces["v"].tolist() == [[0, 1, 2], [3, ABSENT_INT, ABSENT_INT]]
    faces["v"][1, 0] = 1
    assert _diff(data, api.dumps(doc)) == ['-\t\t\t\t<face v1="3" />', '+\t\t\t\t<face v1="1" />']
    weights = doc["boneassignments"][0]["vertexboneassignment"]["weight"]
    assert np.isnan(weights[3]) and weights[:3].tolist() == [1, 0.5, 0.5]


def test_a_lying_count_is_kept_while_its_records_are_untouched():
    data = edit(MESH, {29: '\t\t\t<faces count="7">'})
    doc = api.parse(data, "ogre_mesh")
    assert api.dumps(doc) == data
    assert findings(data, "ogre_mesh") == {
        ("OGRE_COUNT_MISMATCH", 29, "/submeshes/0/submesh/0/faces/0/@count")}
    doc["submeshes"][0]["submesh"][0]["faces"][0]["face"] = \
        doc["submeshes"][0]["submesh"][0]["faces"][0]["face"][:1]
    assert b'<faces count="1">' in api.dumps(doc)


def test_adding_a_child_element_list():
    doc = api.parse(MESH.encode(), "ogre_mesh")
    doc.data = {k: v for k, v in doc.data.items() if k != "skeletonlink"}
    out = api.dumps(doc)
    assert _diff(MESH.encode(), out) == ['-\t<skeletonlink name="quad.skeleton" />']
    items = list(doc.data.items())
    at = [k for k, _ in items].index("boneassignments")
    doc.data = dict(items[:at] + [("skeletonlink", [{"@name": "other.skeleton"}])] + items[at:])
    out = api.dumps(doc)
    assert _diff(MESH.encode(), out) == ['-\t<skeletonlink name="quad.skeleton" />',
                                         '+\t<skeletonlink name="other.skeleton" />']


# -- the XSDs against Ogre's DTDs ---------------------------------------------------------------

MESH_VARIANTS = {
    "missing required attribute": {28: '\t\t<submesh usesharedvertices="true">'},
    "bad operationtype": {28: '\t\t<submesh material="quad" operationtype="quads">'},
    "bad vertexbuffer flag": {4: '\t\t<vertexbuffer positions="yes" normals="true" '
                                 'texture_coords="1">'},
    "texture_coords out of range": {4: '\t\t<vertexbuffer positions="true" texture_coords="9">'},
    "bad dimension": {4: '\t\t<vertexbuffer positions="true" texture_coord_dimensions_0="float5">'},
    "unknown element": {31: '\t\t\t\t<face v1="0" v2="2" v3="3" /><quad/>'},
    "unknown attribute": {31: '\t\t\t\t<face v1="0" v2="2" v3="3" v4="1" />'},
    "missing face v1": {31: '\t\t\t\t<face v2="2" v3="3" />'},
    "wrong child order in vertex": {
        6: '\t\t\t\t<normal x="0" y="0" z="1" />', 7: '\t\t\t\t<position x="0" y="0" z="0" />'},
    "wrong child order in mesh": {35: "", 42: '\t</boneassignments><skeletonlink name="x" />'},
    "empty faces": {30: "", 31: ""},
    "text in an EMPTY element": {30: '\t\t\t\t<face v1="0" v2="1" v3="2">x</face>'},
    "bad pose target": {44: '\t\t<pose target="vertex" index="0" name="lift">'},
    "bad track type": {51: '\t\t\t\t<track target="mesh" index="0" type="skeletal">'},
    "missing keyframe time": {53: "\t\t\t\t\t\t<keyframe>"},
    "poseref before position": {54: '\t\t\t\t\t\t\t<poseref poseindex="0" /><position x="0" '
                                    'y="0" z="0" />'},
    "morph positions with normals": {54: '\t\t\t\t\t\t\t<position x="0" y="0" z="0" /><normal '
                                         'x="0" y="0" z="1" /><position x="0" y="0" z="0" />'},
    "normal without position": {54: '\t\t\t\t\t\t\t<normal x="0" y="0" z="1" />'},
    "numbers are CDATA in the DTD": {6: '\t\t\t\t<position x="left" y="0" z="0" />'},
    "a boolean in capitals": {28: '\t\t<submesh material="quad" usesharedvertices="TRUE">'},
    "an empty pose": {45: ""},
    "a submesh without faces": {29: "", 30: "", 31: "", 32: ""},
    "levelofdetail mixing manual and generated": {
        42: '\t</boneassignments><levelofdetail numlevels="2"><lodmanual value="10" meshname="a.mesh" />'
            '<lodgenerated value="20" meshname="b"><lodfacelist submeshindex="0" numfaces="1">'
            '<face v1="0" v2="1" v3="2" /></lodfacelist></lodgenerated></levelofdetail>'},
    "lodgenerated without facelist": {
        42: '\t</boneassignments><levelofdetail numlevels="1"><lodgenerated value="20" '
            'meshname="b" /></levelofdetail>'},
}

SKELETON_VARIANTS = {
    "bone without name": {4: '\t\t<bone id="0">'},
    "bone without rotation": {6: "", 7: "", 8: ""},
    "scale before rotation": {12: '\t\t\t<scale factor="1" /><rotation angle="1.5708">',
                              15: ""},
    "empty keyframes": {33: "", 34: "", 35: "", 36: "", 37: "", 38: "", 39: "", 40: "", 41: "",
                        42: "", 43: "", 44: "", 45: ""},
    "no bonehierarchy": {24: "", 25: "", 26: "", 27: ""},
    "unknown attribute": {25: '\t\t<boneparent bone="arm" parent="root" weight="1" />'},
    "rotate without axis": {35: "", 36: "", 37: ""},
    "blendmode is CDATA": {2: '<skeleton blendmode="anything">'},
    "bone without id": {4: '\t\t<bone name="root">'},
    "animationlinks after animations": {51: "\t<animationlinks><animationlink "
                                            "skeletonName=\"a.skeleton\" /></animationlinks>"
                                            "\n</skeleton>"},
    "empty animationlinks": {51: "\t<animationlinks/>\n</skeleton>"},
}


def _variants():
    for name, lines in MESH_VARIANTS.items():
        yield pytest.param("ogre_mesh", edit(MESH, lines), id=f"mesh: {name}")
    for name, lines in SKELETON_VARIANTS.items():
        yield pytest.param("ogre_skeleton", edit(SKELETON, lines), id=f"skeleton: {name}")
    for path in XML_FILES:
        fmt = "ogre_mesh" if path.name.endswith(".mesh.xml") else "ogre_skeleton"
        yield pytest.param(fmt, path.read_bytes(), id=str(path.relative_to(CORPUS)))


@pytest.mark.parametrize("fmt, data", list(_variants()))
def test_our_schema_verdict_is_the_dtds(fmt, data, dtds):
    """Under the strict profile (tolerated deviations are errors), the schema findings say
    invalid exactly when Ogre's DTD does, and on the DTD's first error line."""
    dtd = dtds[fmt]
    valid = dtd.validate(etree.fromstring(data))
    dtd_lines = {e.line for e in dtd.error_log if e.line > 0}
    report = modelgram.validate(data, format=fmt, profile="strict")
    ours = [f for f in report.findings if f.code in SCHEMA_CODES]
    assert (not ours) == valid, (report.to_text(), [e.message for e in dtd.error_log])
    if not valid:       # the DTD names the parent whose content is wrong, the XSD the child
        root = etree.fromstring(data)
        lines = {f.line for f in ours} | {_parent_line(registry.get(fmt).grammar, root, f.path)
                                          for f in ours}
        assert lines & dtd_lines, \
            (report.to_text(), [(e.line, e.message) for e in dtd.error_log])


def _parent_line(grammar, root, ptr):
    from modelgram.runtime.xml import element_at
    el = element_at(grammar, root, ptr)
    return el.getparent().sourceline if el.getparent() is not None else el.sourceline


def test_every_dtd_element_and_attribute_is_in_the_xsd():
    for dtd_name, xsd_name in (("ogremeshxml.dtd", "ogre_mesh.xsd"),
                               ("ogreskeletonxml.dtd", "ogre_skeleton.xsd")):
        dtd = etree.DTD(str(PEERS / dtd_name)) if "skeleton" in dtd_name else \
            etree.DTD(_bytes_io((PEERS / dtd_name).read_text().replace(
                "((position|(position,normal))*, poseref*)", "((position,normal?)*, poseref*)")))
        xsd = (REPO / "schemas" / "ogre" / xsd_name).read_text()
        for el in dtd.iterelements():
            assert f'name="{el.name}"' in xsd, el.name
            for attr in el.iterattributes():
                assert f'name="{attr.name}"' in xsd, (el.name, attr.name)
                if attr.default_value is not None:
                    assert f'default="{attr.default_value}"' in xsd, (el.name, attr.name)
                if set(attr.values()) == {"true", "false"}:
                    continue            # our boolean type (every letter case; OGRE_BOOLEAN_SPELLING)
                for value in attr.values():
                    assert f'value="{value}"' in xsd, (el.name, attr.name, value)


def test_xmlschema_agrees_that_the_xsds_are_valid_xsd_1_0():
    xmlschema = pytest.importorskip("xmlschema")
    for name in ("ogre_mesh.xsd", "ogre_skeleton.xsd"):
        schema = xmlschema.XMLSchema10(str(REPO / "schemas" / "ogre" / name))
        sample = MESH if "mesh" in name else SKELETON
        assert schema.is_valid(sample)


# -- the tolerated deviations --------------------------------------------------------------------

def test_the_false_in_capitals_is_a_warning_and_an_error_when_strict():
    path = CORPUS / "ogre" / "assimp-thething" / "Mesh.mesh.xml"
    if not path.is_file():
        pytest.skip("corpus missing")
    default = modelgram.validate(path)
    strict = modelgram.validate(path, profile="strict")
    expected = {("OGRE_BOOLEAN_SPELLING", 4, "/sharedgeometry/0/vertexbuffer/0/@colours_diffuse"),
                ("OGRE_BOOLEAN_SPELLING", 7038, "/submeshes/0/submesh/0/@use32bitindexes")}
    assert {(f.code, f.line, f.path) for f in default.findings
            if f.code.startswith("OGRE_BOOL")} == expected
    assert default.ok and not strict.ok and strict.errors == 2
    assert api.read(path)["sharedgeometry"][0]["vertexbuffer"][0]["@colours_diffuse"] == "False"


def test_the_empty_pose_is_a_warning_and_an_error_when_strict():
    path = CORPUS / "ogre" / "ogre-media" / "models" / "facial.mesh.xml"
    if not path.is_file():
        pytest.skip("corpus missing")
    default = modelgram.validate(path, only=["OGRE_POSE_EMPTY"])
    [f] = default.findings
    assert (f.severity.name, f.line, f.column, f.path) == ("WARNING", 14937, 3, "/poses/0/pose/19")
    [f] = modelgram.validate(path, profile="strict", only=["OGRE_POSE_EMPTY"]).findings
    assert f.severity.name == "ERROR"


# -- semantic rules, each alone -----------------------------------------------------------------

@pytest.mark.parametrize("fmt, lines, expected", [
    ("ogre_mesh", {31: '\t\t\t\t<face v1="0" v2="2" v3="4" />'},
     {("OGRE_FACE_INDEX", 31, "/submeshes/0/submesh/0/faces/0/face/1/v/2")}),
    ("ogre_mesh", {31: '\t\t\t\t<face v1="0" v2="2" />'},
     {("OGRE_FACE_INCOMPLETE", 31, "/submeshes/0/submesh/0/faces/0/face/1/v/2")}),
    ("ogre_mesh", {28: '\t\t<submesh material="quad" operationtype="triangle_strip">',
                   31: '\t\t\t\t<face v1="3" />'}, set()),
    ("ogre_mesh", {28: '\t\t<submesh material="quad" usesharedvertices="false">'},
     {("OGRE_FACE_INDEX", 30, "/submeshes/0/submesh/0/faces/0/face/0/v/0"),
      ("OGRE_FACE_INDEX", 30, "/submeshes/0/submesh/0/faces/0/face/0/v/1"),
      ("OGRE_FACE_INDEX", 30, "/submeshes/0/submesh/0/faces/0/face/0/v/2"),
      ("OGRE_FACE_INDEX", 31, "/submeshes/0/submesh/0/faces/0/face/1/v/0"),
      ("OGRE_FACE_INDEX", 31, "/submeshes/0/submesh/0/faces/0/face/1/v/1"),
      ("OGRE_FACE_INDEX", 31, "/submeshes/0/submesh/0/faces/0/face/1/v/2")}),
    ("ogre_mesh", {41: '\t\t<vertexboneassignment vertexindex="4" boneindex="1" weight="1" />'},
     {("OGRE_BONE_ASSIGNMENT_VERTEX", 41, "/boneassignments/0/vertexboneassignment/4/vertexindex")}),
    ("ogre_mesh", {39: '\t\t<vertexboneassignment vertexindex="1" boneindex="1" weight="0.4" />'},
     {("OGRE_BONE_WEIGHT_SUM", 38, "/boneassignments/0/vertexboneassignment/1/weight")}),
    ("ogre_mesh", {40: '\t\t<vertexboneassignment vertexindex="2" boneindex="1" weight="0.995" />'},
     set()),
    ("ogre_mesh", {37: '\t\t<vertexboneassignment vertexindex="0" boneindex="0" weight="0.2" />' * 5},
     {("OGRE_BONE_WEIGHT_COUNT", 37, "/boneassignments/0/vertexboneassignment/0/vertexindex")}),
    ("ogre_mesh", {44: '\t\t<pose target="submesh" index="1" name="lift">'},
     {("OGRE_POSE_TARGET", 44, "/poses/0/pose/0"),
      ("OGRE_POSE_REF", 54, "/animations/0/animation/0/tracks/0/track/0/keyframes/0/keyframe/0/"
                            "poseref/0/poseindex"),
      ("OGRE_POSE_REF", 57, "/animations/0/animation/0/tracks/0/track/0/keyframes/0/keyframe/1/"
                            "poseref/0/poseindex")}),
    ("ogre_mesh", {45: '\t\t\t<poseoffset index="9" x="0" y="0" z="1" />'},
     {("OGRE_POSE_VERTEX", 45, "/poses/0/pose/0/poseoffset/0/index")}),
    ("ogre_mesh", {57: '\t\t\t\t\t\t\t<poseref poseindex="1" influence="1" />'},
     {("OGRE_POSE_REF", 57, "/animations/0/animation/0/tracks/0/track/0/keyframes/0/keyframe/1/"
                            "poseref/0/poseindex")}),
    ("ogre_mesh", {56: '\t\t\t\t\t\t<keyframe time="-1">'},
     {("OGRE_KEYFRAME_ORDER", 56, "/animations/0/animation/0/tracks/0/track/0/keyframes/0/"
                                  "keyframe/1/@time")}),
    ("ogre_mesh", {6: '\t\t\t\t<position x="1,5" y="0" z="0" />'},
     {("XML_NUMBER", 5, "/sharedgeometry/0/vertexbuffer/0/vertex/0/position")}),
    ("ogre_mesh", {30: '\t\t\t\t<face v1="0" v2="1.0" v3="2" />'},
     {("XML_NUMBER", 30, "/submeshes/0/submesh/0/faces/0/face/0/v"),     # then v2 is absent
      ("OGRE_FACE_INCOMPLETE", 30, "/submeshes/0/submesh/0/faces/0/face/0/v/1")}),
    ("ogre_mesh", {42: '\t</boneassignments>\n\t<submeshnames>\n'
                       '\t\t<submeshname name="a" index="0" />\n'
                       '\t\t<submeshname name="a" index="1" />\n\t</submeshnames>'},
     {("OGRE_SUBMESH_NAME_INDEX", 45, "/submeshnames/0/submeshname/1/@index"),
      ("OGRE_SUBMESH_NAME_DUPLICATE", 45, "/submeshnames/0/submeshname/1")}),
    ("ogre_skeleton", {10: '\t\t<bone id="1" name="root">'},
     {("OGRE_BONE_NAME_DUPLICATE", 10, "/bones/0/bone/1/name"),
      ("OGRE_BONE_UNKNOWN", 26, "/bonehierarchy/0/boneparent/1/parent"),
      ("OGRE_BONE_UNKNOWN", 25, "/bonehierarchy/0/boneparent/0/bone"),
      ("OGRE_TRACK_BONE_UNKNOWN", 31, "/animations/0/animation/0/tracks/0/track/0/@bone")}),
    ("ogre_skeleton", {10: '\t\t<bone id="0" name="arm">'},
     {("OGRE_BONE_ID_DUPLICATE", 10, "/bones/0/bone/1/id")}),
    ("ogre_skeleton", {26: '\t\t<boneparent bone="arm" parent="hand" />'},
     {("OGRE_BONE_TWO_PARENTS", 26, "/bonehierarchy/0/boneparent/1/bone")}),
    ("ogre_skeleton", {25: '\t\t<boneparent bone="arm" parent="hand" />'},
     {("OGRE_BONE_CYCLE", 25, "/bonehierarchy/0/boneparent/0/bone"),
      ("OGRE_BONE_CYCLE", 26, "/bonehierarchy/0/boneparent/1/bone")}),
    ("ogre_skeleton", {31: '\t\t\t\t<track bone="leg">'},
     {("OGRE_TRACK_BONE_UNKNOWN", 31, "/animations/0/animation/0/tracks/0/track/0/@bone")}),
    ("ogre_skeleton", {39: '\t\t\t\t\t\t<keyframe time="-0.5">'},
     {("OGRE_KEYFRAME_ORDER", 39, "/animations/0/animation/0/tracks/0/track/0/keyframes/0/"
                                  "keyframe/1/time")}),
    ("ogre_skeleton", {15: '\t\t\t<scale factor="1" x="1" y="1" z="1" />'},
     {("OGRE_SCALE_BOTH", 15, "/bones/0/bone/1/scale_factor")}),
])
def test_each_rule_alone(fmt, lines, expected):
    assert findings(edit(MESH if fmt == "ogre_mesh" else SKELETON, lines), fmt) == expected


def test_links_beside_the_file(tmp_path):
    mesh = tmp_path / "quad.mesh.xml"
    mesh.write_bytes(MESH.encode())
    codes = {f.code: f for f in modelgram.validate(mesh).findings}
    assert set(codes) == {"OGRE_SKELETON_MISSING", "OGRE_MATERIAL_MISSING"}
    assert codes["OGRE_SKELETON_MISSING"].line == 35
    assert codes["OGRE_SKELETON_MISSING"].severity.name == "WARNING"
    (tmp_path / "quad.skeleton.xml").write_bytes(SKELETON.encode())
    (tmp_path / "quad.material").write_text("material quad\n{\n}\n")
    assert modelgram.validate(mesh).findings == []
    (tmp_path / "quad.material").write_text("material other\n{\n}\n")
    [f] = modelgram.validate(mesh).findings
    assert f.message == "material 'quad' is not defined in quad.material"


def test_findings_of_an_edited_document_locate_in_what_it_would_write():
    doc = api.parse(MESH.encode(), "ogre_mesh")
    doc["submeshes"][0]["submesh"][0]["faces"][0]["face"]["v"][1, 2] = 9
    [f] = modelgram.validate(doc).findings
    assert (f.code, f.line, f.column) == ("OGRE_FACE_INDEX", 31, 5)


# -- golden reports -------------------------------------------------------------------------------

BROKEN = {
    "broken_mesh": ("ogre_mesh", {28: '\t\t<submesh material="quad" operationtype="quads">',
                                  31: '\t\t\t\t<face v1="0" v2="2" v3="7" /><extra/>',
                                  38: '\t\t<vertexboneassignment vertexindex="1" boneindex="0" '
                                      'weight="0.2" />'}),
    "broken_skeleton": ("ogre_skeleton", {4: '\t\t<bone id="0">', 26: '\t\t<boneparent bone="hand" '
                                          'parent="hand" />', 39: '\t\t\t\t\t\t<keyframe time="x">'}),
}


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_texts_match_their_golden_reports(name):
    fmt, lines = BROKEN[name]
    report = modelgram.validate(edit(MESH if fmt == "ogre_mesh" else SKELETON, lines),
                                format=fmt).to_json()
    golden = GOLDEN / "ogre" / f"{name}.report.json"
    if UPDATE_GOLDEN:
        golden.parent.mkdir(exist_ok=True)
        golden.write_text(json.dumps(report, indent=2) + "\n")
    assert report == json.loads(golden.read_text())


# -- reading safely -------------------------------------------------------------------------------

@pytest.mark.parametrize("data, line, column", [
    (b"", 1, 1),
    (b"<mesh>\n  <submeshes>\n</mesh>", 3, 8),
    (b'<mesh a="1" a="2"/>', 1, 18),
    (b"<mesh>&undefined;</mesh>", 1, 18),
])
def test_not_well_formed_is_a_parse_error_with_line_and_column(data, line, column):
    with pytest.raises(ParseError) as e:
        api.parse(data, "ogre_mesh")
    assert (e.value.line, e.value.column) == (line, column)
    [f] = modelgram.validate(data, format="ogre_mesh").findings
    assert (f.code, f.line, f.column) == ("STRUCT_UNREADABLE", line, column)


def test_the_wrong_root_is_a_parse_error():
    with pytest.raises(ParseError, match="root element is <skeleton>"):
        api.parse(SKELETON.encode(), "ogre_mesh")


def test_entities_are_not_expanded_nor_fetched(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("SECRET")
    xxe = (f'<?xml version="1.0"?><!DOCTYPE mesh [<!ENTITY x SYSTEM "file://{secret}">]>'
           '<mesh><submeshes><submesh material="&x;"><faces><face v1="0"/></faces></submesh>'
           '</submeshes></mesh>').encode()
    try:
        doc = api.parse(xxe, "ogre_mesh")
    except ParseError:
        return
    assert "SECRET" not in json.dumps(jsonio.dump(doc)["data"])
    lol = b'<!DOCTYPE m [<!ENTITY a "aaaaaaaaaa">' + b"".join(
        b'<!ENTITY %s "%s">' % (b"a" * (i + 1), (b"&" + b"a" * i + b";") * 10) for i in range(1, 9)) \
        + b']><mesh a="&aaaaaaaaa;"/>'
    with pytest.raises(ParseError):
        api.parse(lol, "ogre_mesh")


def test_detection_by_root_and_by_extension():
    assert registry.detect(MESH.encode()[:4096]).id == "ogre_mesh"
    assert registry.detect(SKELETON.encode()[:4096]).id == "ogre_skeleton"
    assert registry.detect(b"<!-- x --><mesh>").id == "ogre_mesh"
    assert registry.get(".mesh.xml").id == "ogre_mesh"
    assert registry.detect(b"<other/>", "a.skeleton.xml").id == "ogre_skeleton"


def test_unbuildable_documents_are_build_errors():
    doc = api.parse(MESH.encode(), "ogre_mesh")
    doc["submeshes"][0]["submesh"][0]["faces"][0]["face"] = [[0, 1, 2]]
    with pytest.raises(ModelgramError):
        api.dumps(doc)
    report = modelgram.validate(doc)
    assert report.codes() == ["DOCUMENT_UNBUILDABLE"]


def _xml_mutations(rng: random.Random, text: str) -> str:
    """Edits a parser meets in broken XML: drop or duplicate a tag, change an attribute value,
    cut a quote or a bracket, swap two lines."""
    lines = text.split("\n")
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    kind = rng.randrange(6)
    if kind == 0:
        lines[i] = ""
    elif kind == 1:
        lines.insert(i, lines[j])
    elif kind == 2:
        lines[i] = re.sub(r'"[^"]*"', lambda m: rng.choice(['"-1"', '"1e400"', '"nan"', '""',
                                                           '"99999999999999999999"', '"x"']),
                          lines[i], count=1)
    elif kind == 3:
        lines[i] = lines[i].replace('"', "", 1)
    elif kind == 4:
        lines[i] = lines[i].replace(">", "", 1)
    else:
        lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines)


@pytest.mark.parametrize("fmt, text", [("ogre_mesh", MESH), ("ogre_skeleton", SKELETON)])
def test_mutations_give_findings_or_modelgram_errors(fmt, text, tmp_path):
    spec = registry.get(fmt)
    result = campaign.CampaignResult(fmt, spec.id, len(text), 7)
    checker = campaign._Checker(spec, result, save_dir=tmp_path, slow_seconds=2.0,
                                hang_seconds=30.0, memory_limit=64 * 2 ** 20, memory_sample=50)
    rng = random.Random(7)
    data = text.encode()
    for cut in range(0, len(data), 37):
        checker.check(data[:cut], f"truncated to {cut}")
    for i in range(300):
        checker.check(_xml_mutations(rng, text).encode(), f"xml mutation {i}")
        mutated, how = campaign.mutate(rng, data)
        checker.check(mutated, f"byte mutation {i}: {how}")
    assert result.ok, result.to_text()
    assert result.parsed and sum(result.refused.values())


def test_a_built_morph_keyframe_alternates_positions_and_normals():
    """(position, normal)* is the DTD's keyframe: a document without a tree writes each
    position's normal right after it, and reads back the same."""
    import numpy as np
    from modelgram.runtime.document import Document, same_value
    path = CORPUS / "ogre" / "ogre-media" / "models" / "facial.mesh.xml"
    if not path.exists():
        pytest.skip("corpus file missing")
    doc = modelgram.read(path)
    track = doc["animations"][0]["animation"][0]["tracks"][0]["track"][0]
    key = track["keyframes"][0]["keyframe"][0]
    track["@type"] = "morph"
    key["position"] = np.array([((0.0, 1.0, 2.0),), ((3.0, 4.0, 5.0),)], key["position"].dtype)
    key["normal"] = np.array([((0.0, 0.0, 1.0),), ((0.0, 1.0, 0.0),)], key["normal"].dtype)
    key["poseref"] = key["poseref"][:0]
    raw = modelgram.dumps(Document(doc.format, doc.data))
    start = raw.index(b"<keyframe ")
    block = raw[start:raw.index(b"</keyframe>", start)].decode()
    tags = [t.split()[0] for t in block.split("<")[2:]]
    assert tags == ["position", "normal", "position", "normal"]
    assert "XML_SCHEMA" not in {f.code for f in modelgram.validate(raw, format="ogre_mesh").findings}
    again = modelgram.parse(raw, format="ogre_mesh")
    key2 = again["animations"][0]["animation"][0]["tracks"][0]["track"][0]["keyframes"][0]["keyframe"][0]
    assert same_value(key2["position"], key["position"]) and same_value(key2["normal"], key["normal"])
