"""Property tests for the Ogre XML formats, from the grammar-derived strategies in
fuzz/xml_strategies.py: a drawn document validates clean, writes and reads back equal,
and its bytes read and write back identical; an edit of one value changes one attribute."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import modelgram
from modelgram.fuzz.xml_strategies import meshes, skeletons
from modelgram.runtime import api, jsonio

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@SETTINGS
@given(st.one_of(meshes(), skeletons()))
def test_drawn_documents_validate_clean_and_round_trip(doc):
    data = api.dumps(doc)
    report = modelgram.validate(data, format=doc.format)
    assert report.findings == [], report.to_text()
    again = api.parse(data, doc.format)
    assert again == doc                                  # parse(build(d)) == d
    assert api.dumps(again) == data                      # build(parse(b)) == b
    back = jsonio.loads(jsonio.dumps(again))
    assert back == doc and api.dumps(back) == data


@SETTINGS
@given(meshes(), st.data())
def test_one_edited_value_changes_one_attribute(doc, data):
    text = api.dumps(doc)
    parsed = api.parse(text, "ogre_mesh")
    sub = parsed["submeshes"][0]["submesh"][0]
    geometry = sub.get("geometry") or parsed["sharedgeometry"]
    vertices = geometry[0]["vertexbuffer"][0]["vertex"]
    i = data.draw(st.integers(0, len(vertices) - 1))
    j = data.draw(st.integers(0, 2))
    old = vertices["position"][i, j]
    new = data.draw(st.floats(allow_nan=False, allow_infinity=False).filter(lambda x: x != old))
    vertices["position"][i, j] = new
    out = api.dumps(parsed)
    before, after = text.decode().split("\n"), out.decode().split("\n")
    changed = [(a, b) for a, b in zip(before, after) if a != b]
    assert len(before) == len(after) and len(changed) == 1
    assert api.parse(out, "ogre_mesh") == parsed
    assert np.array_equal(api.parse(out, "ogre_mesh")["submeshes"][0]["submesh"][0]["faces"][0]
                          ["face"], sub["faces"][0]["face"])


@SETTINGS
@given(st.one_of(meshes(), skeletons()))
def test_runs_rendered_as_text_are_the_bytes_of_records_made_one_by_one(doc):
    """Written from scratch, a run of records alike is rendered as text at once: the bytes
    are those of its records made as elements one by one (every run rendered here, however
    short: the drawn documents are small)."""
    from modelgram.runtime import xml
    saved = xml._RENDER_MIN, xml.RENDER_RUNS
    try:
        xml._RENDER_MIN = 1
        whole = api.dumps(doc)
        xml.RENDER_RUNS = False
        one_by_one = api.dumps(doc)
    finally:
        xml._RENDER_MIN, xml.RENDER_RUNS = saved
    assert whole == one_by_one


@SETTINGS
@given(st.one_of(meshes(), skeletons()))
def test_a_scene_read_of_drawn_documents_gives_their_data(doc):
    """Runs cut out of the bytes before the parse (every run of two records or more here)
    read as the document's records do."""
    from modelgram.runtime import registry, xml
    from modelgram.runtime.document import same_value
    data = api.dumps(doc)
    saved = xml._CUT_MIN, xml._CHUNK
    try:
        xml._CUT_MIN, xml._CHUNK = 2, 32
        scene = registry.get(doc.format).parse(data, scene_only=True)
    finally:
        xml._CUT_MIN, xml._CHUNK = saved
    assert same_value(scene.data, api.parse(data, doc.format).data)


@SETTINGS
@given(st.one_of(meshes(), skeletons()))
def test_a_few_children_read_as_their_xpaths_do(doc):
    """A parent's few children listed in Python read as the XPaths over them do."""
    from modelgram.runtime import xml
    data = api.dumps(doc)
    saved = xml._FEW, xml.BYTE_SCAN
    try:
        xml.BYTE_SCAN = False
        xml._FEW = 10**9
        few = api.parse(data, doc.format)
        xml._FEW = -1
        xpath = api.parse(data, doc.format)
    finally:
        xml._FEW, xml.BYTE_SCAN = saved
    assert few == xpath
