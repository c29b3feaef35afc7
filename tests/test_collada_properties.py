"""Property tests for COLLADA from the XSD- and grammar-derived strategies
(fuzz/xml_strategies.py, `collada_documents`): drawn 1.4.1 and 1.5 documents with every
primitive kind pass the official XSD of their version and every semantic check, read to
the scene with the faces they hold, and round trip byte for byte."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import modelgram
from modelgram.fuzz.xml_strategies import COLLADA_VERSIONS, PRIMITIVES, collada_documents
from modelgram.runtime import api, jsonio, registry

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
UNAVAILABLE = "COLLADA_SCHEMA_UNAVAILABLE"


def test_the_official_schemas_are_there_to_check_the_drawn_documents():
    from modelgram.runtime.rules.schema import SchemaUnavailable, find_schema
    from modelgram.schemas.collada.collada import SCHEMAS
    for version, namespace in COLLADA_VERSIONS.items():
        try:
            find_schema(SCHEMAS, namespace)
        except SchemaUnavailable as e:
            pytest.skip(f"COLLADA {version}: {e}")


def _faces(kind: str, primitive: dict) -> int:
    """The scene faces a primitive element reads as (spec_notes/collada.md, "The scene")."""
    lists = [len(p["#text"]) // len(primitive["input"]) for p in primitive.get("p", [])]
    if kind in ("tristrips", "trifans"):
        return sum(n - 2 for n in lists)
    if kind == "linestrips":
        return sum(n - 1 for n in lists)
    return int(primitive["@count"])


@SETTINGS
@given(collada_documents())
def test_drawn_documents_validate_clean_read_and_round_trip(doc):
    data = api.dumps(doc)
    report = modelgram.validate(data, format="collada")
    assert [f for f in report.findings if f.code != UNAVAILABLE] == [], report.to_text()
    again = api.parse(data, "collada")
    assert again == doc                                  # parse(build(d)) == d
    assert again.meta["namespace"] == COLLADA_VERSIONS[doc.data["@version"]]
    assert api.dumps(again) == data                      # build(parse(b)) == b
    back = jsonio.loads(jsonio.dumps(again))
    assert back == doc and api.dumps(back) == data
    scene = registry.get("collada").scene_module().to_scene(again)
    primitives = [(kind, p) for g in doc.data["library_geometries"][0]["geometry"]
                  for kind, ps in g["mesh"][0].items() if kind in PRIMITIVES for p in ps]
    assert len(scene.meshes) == len(primitives)          # one mesh a primitive element
    assert [m.num_faces for m in scene.meshes] == [_faces(k, p) for k, p in primitives]


@SETTINGS
@given(collada_documents(kinds=("polygons",)), st.data())
def test_an_edited_position_changes_one_line(doc, data):
    """An edit of one float of a read document is spliced in: one line of the file moves."""
    text = api.dumps(doc)
    parsed = api.parse(text, "collada")
    array = parsed.data["library_geometries"][0]["geometry"][0]["mesh"][0]["source"][0][
        "float_array"][0]["#text"]
    i = data.draw(st.integers(0, len(array) - 1))
    array[i] = 0.5 if array[i] != 0.5 else 0.25
    out = api.dumps(parsed)
    before, after = text.split(b"\n"), out.split(b"\n")
    assert len(before) == len(after)
    assert sum(a != b for a, b in zip(before, after)) == 1
    assert api.parse(out, "collada") == parsed
