"""FBX's object-layer rules (schemas/fbx/rules.py): each check fires on a small edited file
with its code, severity, path and line:column (ASCII) or byte offset (binary: the same tree
written binary), clean files stay clean, and the corpus files with problems match their golden
reports (tests/golden/fbx/)."""

from __future__ import annotations

import pytest

import modelgram
from modelgram.runtime import registry
from modelgram.schemas.fbx.rules import OBJECT_RULES

from fbx_corpus import ALL, matches_golden, named
from test_fbx_anim import ANIMATED
from test_fbx_scene import REFUSED, SMALL

SKIN = SMALL.replace("Connections:  {", """Connections:  {
	C: "OO",40,10
	C: "OO",41,40
	C: "OO",20,41""").replace("}\nConnections:", """	Deformer: 40, "Deformer::skin", "Skin" {
	}
	Deformer: 41, "SubDeformer::c", "Cluster" {
		Indexes: *3 {
			a: 0,1,2
		}
		Weights: *3 {
			a: 1,0.5,0.25
		}
	}
}
Connections:""", 1)


def report(tmp_path, text: str, binary: bool = False):
    path = tmp_path / "m.fbx"
    path.write_text(text)
    if binary:
        from modelgram.schemas.fbx.encodings import to_binary
        doc = to_binary(modelgram.read(path))
        path.write_bytes(registry.get("fbx").build(doc))
    return modelgram.validate(path)


def only(found, code: str):
    hits = [f for f in found.findings if f.code == code]
    assert len(hits) == 1, [f.code for f in found.findings]
    return hits[0]


def test_the_small_files_are_clean(tmp_path):
    for text in (SMALL, SKIN, ANIMATED):
        assert report(tmp_path, text).findings == []
        assert report(tmp_path, text, binary=True).findings == []


@pytest.mark.parametrize("edit,code,severity,path,line", [
    # ids
    (('Model: 21, "Model::child"', 'Model: 20, "Model::child"'), "FBX_OBJECT_ID_DUPLICATE",
     "error", "/records/2/children/2", 58),
    # connections
    (('C: "OO",30,21', 'C: "OO",99,21'), "FBX_CONNECTION_UNKNOWN", "warning",
     "/records/3/children/3", 82),
    # a cycle: parent under child
    (('C: "OO",20,0', 'C: "OO",20,21'), "FBX_MODEL_CYCLE", "error", "/records/2/children/1",
     53),
    # polygons
    (("a: 0,1,2,-4,1,4,-3", "a: 0,1,2,-4,1,9,-3"), "FBX_POLYGON_INDEX_RANGE", "error",
     "/records/2/children/0/children/1", 18),
    (("a: 0,1,2,-4,1,4,-3", "a: 0,1,2,-4,1,4,2"), "FBX_POLYGON_UNCLOSED", "warning",
     "/records/2/children/0/children/1", 18),
    (("a: 0,0,0,1,0,0,1,1,0,0,1,0,2,0,0", "a: 0,0,0,1,0,0,1,1,0,0,1,0,2,0,0,7"),
     "FBX_ARRAY_WIDTH", "warning", "/records/2/children/0/children/0", 15),
    # layers: Direct too short, IndexToDirect out of range, too few indices
    (("Normals: *6 {\n\t\t\t\ta: 0,0,1,0,0,-1", "Normals: *3 {\n\t\t\t\ta: 0,0,1"),
     "FBX_LAYER_LENGTH", "error", "/records/2/children/0/children/2/children/2", 24),
    (("a: 0,1,1,0,0,1,1", "a: 0,1,1,0,0,1,7"), "FBX_LAYER_INDEX_RANGE", "error",
     "/records/2/children/0/children/3/children/3", 34),
    (("UVIndex: *7 {\n\t\t\t\ta: 0,1,1,0,0,1,1", "UVIndex: *6 {\n\t\t\t\ta: 0,1,1,0,0,1"),
     "FBX_LAYER_LENGTH", "error", "/records/2/children/0/children/3/children/3", 34),
    (("Materials: *2 {\n\t\t\t\ta: 0,1", "Materials: *1 {\n\t\t\t\ta: 0"),
     "FBX_LAYER_LENGTH", "error", "/records/2/children/0/children/5/children/2", 48),
])
def test_each_check_in_both_encodings(tmp_path, edit, code, severity, path, line):
    assert edit[0] in SMALL
    text = SMALL.replace(*edit)
    found = only(report(tmp_path, text), code)
    assert (str(found.severity), found.path, found.line) == (severity, path, line)
    binary = only(report(tmp_path, text, binary=True), code)
    assert (binary.path, binary.message) == (path, found.message)
    assert isinstance(binary.offset, int) and binary.offset > 27


@pytest.mark.parametrize("edit,code", [
    (("a: 1,0.5,0.25", "a: 1,0.5"), "FBX_CLUSTER_LENGTH"),
    (("a: 0,1,2\n", "a: 0,1,5\n"), "FBX_CLUSTER_INDEX_RANGE"),
    (("a: 1,0.5,0.25", "a: 1,1.5,0.25"), "FBX_CLUSTER_WEIGHT"),
])
def test_cluster_checks(tmp_path, edit, code):
    assert edit[0] in SKIN
    found = only(report(tmp_path, SKIN.replace(*edit)), code)
    assert found.path.startswith("/records/2/children/6/children/")
    assert code in [f.code for f in report(tmp_path, SKIN.replace(*edit), binary=True).findings]


@pytest.mark.parametrize("edit,code", [
    (("a: 0,10,10", "a: 0,10"), "FBX_CURVE_LENGTH"),
    (("KeyAttrRefCount: *2 {\n\t\t\ta: 1,2", "KeyAttrRefCount: *2 {\n\t\t\ta: 1,1"),
     "FBX_CURVE_ATTRIBUTES"),
])
def test_curve_checks(tmp_path, edit, code):
    assert edit[0] in ANIMATED
    found = report(tmp_path, ANIMATED.replace(*edit))
    if code is None:
        assert found.findings == []
        return
    assert only(found, code).path.startswith("/records/1/children/")


def test_key_times_going_back(tmp_path):
    second = 46186158000
    text = ANIMATED.replace(f"a: {second},{2 * second},{3 * second}",
                            f"a: {second},{3 * second},{2 * second}")
    found = only(report(tmp_path, text), "FBX_CURVE_TIME_ORDER")
    assert "key time 2" in found.message
    assert any("not ascending" in u for u in modelgram.load(tmp_path / "m.fbx")
               .metadata["unread"])


def test_legacy_take_key_count(tmp_path):
    text = named("max2009_cube_anim_5800_ascii.fbx").read_text("latin-1")
    text = text.replace("KeyCount: 3", "KeyCount: 4", 1)
    found = only(report(tmp_path, text), "FBX_CURVE_LENGTH")
    assert "Box01" in found.message and found.line == 82      # its Key


GOLDEN = ["box.fbx", "phong_cube.fbx"]       # clean at the node level, not at the object layer


@pytest.mark.parametrize("name", GOLDEN)
def test_corpus_files_with_object_problems_match_their_golden_reports(name):
    matches_golden(named(name))


# the object layer's codes, and which corpus files have any (the odd files' golden reports
# are in test_fbx.py / test_fbx_ascii.py)
OBJECT_CODES = {c.code for r in OBJECT_RULES for c in r.codes()}
EXPECTED = {"box.fbx": {"FBX_LAYER_LENGTH"}, "phong_cube.fbx": {"FBX_CONNECTION_UNKNOWN"},
            "synthetic_duplicate_id_7700_ascii.fbx": {"FBX_OBJECT_ID_DUPLICATE"},
            "synthetic_integer_holes_7700_binary.fbx": {"FBX_BOOL_VALUE"}}


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.name)
def test_the_corpus_is_clean_but_for_the_named_files(path):
    if path.name in REFUSED:
        return
    codes = {f.code for f in modelgram.validate(path).findings} & OBJECT_CODES
    assert codes == EXPECTED.get(path.name, set())
