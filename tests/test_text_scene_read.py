"""The text engine's scene read (runtime/text.py parse_for_scene, what `load` uses): every
md5 file of the corpus gives the very data the full parse gives, and the very scene; texts the
scan does not vouch for (odd numbers, comments inside words, findings, errors) are read by the
full parse, with its findings and its errors."""

from __future__ import annotations

import dataclasses
import re

import pytest

import modelgram
from modelgram.runtime import registry
from modelgram.runtime.document import same_value
from modelgram.runtime.errors import ModelgramError

from conftest import CORPUS, corpus_files

FILES = [p for p in corpus_files("md5", "*.md5*")]
SPECS = {s: registry.get(s) for s in ("md5mesh", "md5anim", "md5camera")}


def _read(spec, data: bytes, scene_only: bool):
    try:
        return spec.parse(data, scene_only=scene_only)
    except ModelgramError as e:
        return e


def _same_read(spec, data: bytes):
    """The scene read against the full parse: the same data and findings, or the same error."""
    fast, full = _read(spec, data, True), _read(spec, data, False)
    if isinstance(full, ModelgramError):
        assert type(fast) is type(full) and str(fast) == str(full)
        return fast
    assert same_value(fast.data, full.data)
    assert [f.code for f in fast.meta["findings"]] == [f.code for f in full.meta["findings"]]
    assert fast.meta["scene_only"]
    return fast


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_every_corpus_file_reads_the_same_for_the_scene(path):
    doc = _same_read(SPECS[path.suffix[1:]], path.read_bytes())
    if "broken" not in path.parts and isinstance(doc, modelgram.Document):
        assert "tokens" not in doc.meta          # read by the scan, not by the fallback


def _scene_of_full_parse(path):
    doc = modelgram.read(path)
    return doc.spec.scene_module().to_scene(doc)


@pytest.mark.parametrize("path", [p for p in FILES if "broken" not in p.parts],
                         ids=lambda p: str(p.relative_to(CORPUS)))
def test_the_scene_from_the_scene_read_is_the_full_reads(path):
    fast, full = modelgram.load(path), _scene_of_full_parse(path)
    for a, b in zip(fast.meshes, full.meshes, strict=True):
        assert same_value(a.positions, b.positions) and same_value(a.faces, b.faces)
    for a, b in zip(fast.skeletons, full.skeletons, strict=True):
        assert [(j.name, j.parent) for j in a.bones] == [(j.name, j.parent) for j in b.bones]
        assert all(same_value(x.bind_matrix, y.bind_matrix) for x, y in zip(a.bones, b.bones))
    for a, b in zip(fast.animations, full.animations, strict=True):
        for x, y in zip(a.channels, b.channels, strict=True):
            assert same_value(x.translations, y.translations)
            assert same_value(x.rotations, y.rotations)
    assert same_value(dataclasses.asdict(fast), dataclasses.asdict(full))     # and all else


BOB = CORPUS / "md5" / "katsbits_bob"
CUBE = CORPUS / "md5" / "assimp" / "SimpleCube.md5mesh"


def _edits():
    """(format, text) of files that stray from what id's exporter writes."""
    cube = CUBE.read_text("latin-1")
    anim = (BOB / "Bob.md5anim").read_text("latin-1")
    first_vert = "vert 0 ( 0.1875 -0.25 ) 0 2"
    yield from (("md5mesh", cube.replace(first_vert, v)) for v in (
        "vert 0 ( 1.875e-1 -0.25 ) 0 2",          # an exponent
        "vert 0 ( +.1875 -.25 ) 0 2",             # signs and points alone at the ends
        "vert 0 ( 0.18.75 -0.25 ) 0 2",           # two points
        "vert 0 ( 0.1875 -0.25 ) 0.0 2",          # a point in an integer
        "vert 0 ( 0.1875 - ) 0 2",                # a sign alone
        "vert 0 ( 0.1875 1-2 ) 0 2",              # a sign inside
        "vert 0 ( 0.1875 -0.25 ) 0 2 // a comment",
        "vert 0 ( 0.1875 -0.25 ) 0 2 /* a block\ncomment */",
        "vert 0 ( 0.1875 -0.25 )0 2",             # punctuation against a number
        "vert 0 (0.1875 -0.25) 0 2",
        "vert 0 ( 0.1875 -0.25 ) 0 2x//x",        # a comment marker inside a word
        "vert 0 ( 0.1875 -0.25 ) 0 12345678901234567890",
        "vert 0 ( nan -0.25 ) 0 2",
        "vert 0 ( 0." + "0" * 5000 + " -0.25 ) 0 2",         # places past 10**22
        "vert 0 ( 0.1875 -0.25 ) 0",              # a short row
        "vert 0 ( 0.1875 -0.25 ) 0 2 vert",
        "vert 0 ( 0.1875 \xe9 ) 0 2",             # past ASCII
    ))
    yield "md5mesh", cube.replace('"root"', '"r\xf6\xf6t"')          # latin-1 in a string
    yield "md5mesh", cube.replace('"root"', '"ro"ot"')
    yield "md5mesh", cube.replace('"root"', '"root//"/*')
    yield "md5mesh", cube.replace('shader ""', 'shader "a b"""')
    yield "md5mesh", cube.replace("numverts 24", "numverts 25")       # a count that lies
    yield "md5mesh", cube.replace("MD5Version 10", "MD5Version 11")   # another version
    yield "md5mesh", cube.replace("numverts 24", "numverts -1")
    yield "md5mesh", cube + "trailing"
    yield "md5mesh", cube.rstrip().rstrip("}")                        # cut short
    yield "md5anim", anim.replace("frame 3 {", "frame 3 {\nframe")     # a keyword in a frame
    yield "md5anim", anim.replace("frame 3 {", "frame 3.5 {")
    yield "md5anim", anim.replace("frame 3 {", "frame 3 }")
    yield "md5anim", anim.replace("frame 3 {", "frame 3 {\n}\n")       # an empty frame
    yield "md5anim", anim.replace("frame 139 {", "frame 139 // last\n{")
    yield "md5anim", anim.rstrip().rstrip("}")
    yield "md5anim", anim.replace("numFrames 140", "numFrames 141")
    bob = (BOB / "Bob.md5mesh").read_text("latin-1")
    for key, by in (("numverts", -1), ("numverts", 1), ("numtris", -1), ("numweights", 1)):
        for which in (0, -1):           # the first mesh's count or the last one's lies
            found = list(re.finditer(rf"{key} (\d+)", bob))[which]
            yield "md5mesh", (bob[:found.start(1)] + str(int(found.group(1)) + by)
                              + bob[found.end(1):])
    yield "md5camera", (CORPUS / "md5" / "assimp" / "broken" / "InvalidCameraCut.md5camera"
                        ).read_text("latin-1")


@pytest.mark.parametrize("fmt, text", list(_edits()))
def test_a_text_the_scan_does_not_vouch_for_reads_as_the_full_parse(fmt, text):
    _same_read(SPECS[fmt], text.encode("latin-1"))
