"""One node document for both FBX encodings (schemas/fbx/encodings.py): every binary corpus
file goes binary -> ASCII text -> binary with its node tree kept exactly (names, values,
type codes, child lists), every ASCII file ASCII -> binary bytes -> ASCII; and the FBX SDK's
ASCII and binary exports of one scene read as the same type codes everywhere."""

from __future__ import annotations

import numpy as np
import pytest

import modelgram
from modelgram.runtime import registry
from modelgram.runtime.errors import BuildError
from modelgram.runtime.nested import CHILDREN, NAME, RECORDS, VALUES, walk
from modelgram.schemas.fbx.encodings import to_ascii, to_binary

from fbx_corpus import ASCII, BINARY, named, rel

B, A = registry.get("fbx"), registry.get("fbx-ascii")


def tree(records) -> list:
    """Every node as (pointer, name, values, has a child list): arrays by code, little-endian
    dtype and bytes, floats by their bits; what "kept exactly" compares."""
    out = []
    for path, node in walk(records):
        values = []
        for v in node[VALUES]:
            if isinstance(v[1], np.ndarray):
                dt = v[1].dtype.newbyteorder("<")
                values.append((v[0], dt.str, v[1].astype(dt).tobytes()))
            elif isinstance(v[1], float):
                values.append((v[0], v[1].hex()))
            else:
                values.append((v[0], v[1]))
        out.append((path, node[NAME], tuple(values), node[CHILDREN] is None))
    return out


def readable(paths, spec):
    out = []
    for p in paths:
        try:
            spec.parse(p.read_bytes())
        except Exception:            # noqa: BLE001 - the unreadable ones have their own tests
            continue
        out.append(p)
    return out


@pytest.mark.parametrize("path", readable(BINARY, B), ids=rel)
def test_binary_to_ascii_to_binary_keeps_the_node_tree(path):
    doc = B.parse(path.read_bytes())
    text = A.build(to_ascii(doc))
    assert text.startswith(b"; FBX ")
    again = B.parse(B.build(to_binary(A.parse(text), big_endian=doc["big_endian"])))
    assert tree(again[RECORDS]) == tree(doc[RECORDS])
    assert again["version"] == doc["version"] and again["big_endian"] == doc["big_endian"]


@pytest.mark.parametrize("path", [p for p in readable(ASCII, A)
                                  if "unquoted_child" not in p.name], ids=rel)
def test_ascii_to_binary_to_ascii_keeps_the_node_tree(path):
    doc = A.parse(path.read_bytes())
    binary = B.build(to_binary(doc))
    again = A.parse(A.build(to_ascii(B.parse(binary))))
    assert tree(again[RECORDS]) == tree(doc[RECORDS])
    assert again["version"] == doc["version"]


def test_a_bare_word_is_no_binary_char():
    doc = A.parse(named("synthetic_legacy_unquoted_child_fail_5800_ascii.fbx").read_bytes())
    with pytest.raises(BuildError, match="1 byte"):
        B.build(to_binary(doc))


@pytest.mark.parametrize("ascii_name, binary_name", [
    ("maya_cube_7500_ascii.fbx", "maya_cube_7500_binary.fbx"),
    ("maya_cube_7100_ascii.fbx", "maya_cube_7100_binary.fbx"),
    ("maya_cube_6100_ascii.fbx", "maya_cube_6100_binary.fbx"),
])
def test_the_sdks_two_encodings_of_one_scene_read_as_the_same_type_codes(ascii_name, binary_name):
    """Maya's exports of one cube (ids and time stamps differ): every node of the scene's
    sections has the same name and type codes read from ASCII as read from binary."""
    from_ascii = to_binary(A.parse(named(ascii_name).read_bytes()))
    binary = B.parse(named(binary_name).read_bytes())
    for section in ("GlobalSettings", "Definitions", "Objects", "Connections", "Takes"):
        def codes(doc):
            return [(p, r[NAME], tuple(v[0] for v in r[VALUES]))
                    for p, r in walk([r for r in doc[RECORDS] if r[NAME] == section])]
        assert codes(from_ascii) == codes(binary), section


def test_names_and_raw_values_change_spelling_between_encodings():
    doc = B.parse(named("maya_textured_cube_7500_binary.fbx").read_bytes())
    text = A.build(to_ascii(doc))
    assert b'Model: ' in text and b'"Model::pCube1", "Mesh"' in text
    ascii_doc = A.parse(text)
    content = [n for _, n in walk(ascii_doc[RECORDS]) if n[NAME] == "Content"]
    assert len(content) == 6 and {n[VALUES][0][0] for n in content} == {"S"}   # base64
    raw = [n for _, n in walk(to_binary(ascii_doc)[RECORDS]) if n[NAME] == "Content"]
    assert {n[VALUES][0][0] for n in raw} == {"R"}
    assert raw[0][VALUES][0][1][:4] == b"\x89PNG"                # the embedded texture


def test_decimals_where_integers_stand_keep_their_values():
    """An array typed integer by its name (KeyTime: `l`) that holds decimals, NaN or numbers
    past int64 stays doubles (no cast loses them); integral ones take the name's code."""
    text = (b"; FBX 7.4.0 project file\nA: 1 {\n\tKeyTime: *2 {\n\t\ta: 1.5,1e400\n\t}\n"
            b"\tKeyTime: *2 {\n\t\ta: 1,2\n\t}\n}\n")
    odd, plain = A.parse(text)[RECORDS][0]["children"]
    assert odd[VALUES][0][0] == "d" and odd[VALUES][0][1].tolist() == [1.5, float("inf")]
    assert plain[VALUES][0][0] == "l" and plain[VALUES][0][1].tolist() == [1, 2]
    assert modelgram.validate(text, format="fbx-ascii").codes() == []
