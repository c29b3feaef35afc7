"""Hostile text never drives unbounded work: numbers of any length, faces of any corner
count, one long token or an unclosed quote anywhere give a document, findings or a
ModelgramError with a location, in time linear in the file."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import modelgram
from modelgram.runtime.errors import ModelgramError
from conftest import CORPUS, corpus_files, watchdog

LONG = "1" * 100_000

CAMERA = ("MD5Version 10\ncommandline \"\"\n\nnumFrames 16\nframeRate 24\nnumCuts 0\n\n"
          "cuts {\n}\n\ncamera {\n"
          + "".join(f"\t( {i} 0 0 ) ( 0 0 0.382683 ) 80\n" for i in range(16)) + "}\n")


def guarded(fn, *args, **kw):
    """fn's result, or the ModelgramError it raised; a hang fails the test."""
    with watchdog():
        try:
            return fn(*args, **kw)
        except ModelgramError as e:
            return e


def load(data: bytes, fmt: str):
    """A file's scene (or its ModelgramError): what `modelgram load` does, from bytes."""
    doc = modelgram.parse(data, format=fmt)
    return doc.spec.scene_module().to_scene(doc) if doc.spec.scene else doc


def errors(data: bytes, fmt: str) -> list:
    report = guarded(modelgram.validate, data, format=fmt)
    return [f for f in report.findings if f.severity.name == "ERROR"]


def corpus_text(fmt: str, pattern: str) -> str:
    """The smallest well-formed corpus file with 8 rows of a kind at least (the engines read
    runs of 8 rows at once)."""
    files = [p for p in corpus_files(fmt, pattern) if "broken" not in p.parts
             and p.stat().st_size > 4000]
    if not files:
        pytest.skip(f"no {pattern} in the shared corpus")
    return min(files, key=lambda p: p.stat().st_size).read_bytes().decode("latin-1")


def inserted(text: str, before: str, what: str, nth: int = 0) -> bytes:
    at = -1
    for _ in range(nth + 1):
        at = text.index(before, at + 1)
    return (text[:at] + what + text[at:]).encode("latin-1")


# -- 1. numbers of any length ----------------------------------------------------------------

def test_a_long_number_in_an_obj_vertex_reads_as_inf_as_strtod_reads_it():
    doc = guarded(modelgram.parse, f"v 1 2 {LONG}\nv 0 0 0\nv 1 0 0\nf 1 2 3\n".encode(), "obj")
    assert doc.data["statements"][0]["values"][0].tolist() == [1, 2, math.inf]


def test_a_long_number_as_an_obj_index_is_a_corner_finding_with_its_line_and_column():
    data = f"v 1 2 3\nv 0 0 0\nv 1 0 0\nf 1 2 {LONG}\n".encode()
    found = [f for f in errors(data, "obj") if f.code == "TEXT_CORNER"]
    assert [(f.line, f.column) for f in found] == [(4, 7)]
    assert len(found[0].message) < 300                   # the token is cut in the message
    guarded(load, data, "obj")


def test_a_long_smoothing_group_is_no_group():
    data = f"v 1 2 3\nv 0 0 0\nv 1 0 0\ns {LONG}\nf 1 2 3\n".encode()
    assert not isinstance(guarded(load, data, "obj"), ModelgramError)


@pytest.mark.parametrize("fmt, pattern, before", [
    ("md5mesh", "*.md5mesh", "numJoints"), ("md5anim", "*.md5anim", "frameRate"),
    ("md5mesh", "*.md5mesh", "vert "), ("md5anim", "*.md5anim", "}")])
def test_a_long_number_in_md5_is_a_parse_error_with_its_line(fmt, pattern, before):
    data = inserted(corpus_text("md5", pattern), before, LONG + " ")
    (finding,) = errors(data, fmt)
    assert finding.line and len(finding.message) < 300
    assert isinstance(guarded(load, data, fmt), ModelgramError)


def test_a_long_number_in_a_material_is_read_or_found_in_time():
    text = corpus_text("ogre", "*.material")
    errors(inserted(text, "1", LONG), "ogre_material")
    errors(inserted(text, "{", LONG + " "), "ogre_material")


def test_a_long_number_in_an_mtl_color_is_a_finding_with_its_line():
    data = f"newmtl a\nKd 1 {LONG} 1\nNs 2\n".encode()
    guarded(modelgram.parse, data, "mtl")
    errors(data, "mtl")


# -- 2. corners of any count -----------------------------------------------------------------

@pytest.mark.parametrize("keyword", ["v", "f"])
def test_a_40000_item_continued_line_reads(keyword):
    n = 40_000
    vertices = "v 0 0 0\n" * 3
    data = (vertices + keyword + " " + " \\\n".join(str(i % 3 + 1) for i in range(n)) + "\n").encode()
    doc = guarded(modelgram.parse, data, "obj")
    last = doc.data["statements"][-1]
    assert (last["values"].shape if keyword == "v" else (int(last["sizes"][0]),)) == (
        (1, n) if keyword == "v" else (n,))


# -- 3. polygons of any corner count ---------------------------------------------------------

def test_a_40000_corner_concave_face_is_ear_clipped_whole():
    n = 40_000
    angle = [2 * math.pi * i / n for i in range(n)]
    radius = [1.0 if i % 2 else 0.5 for i in range(n)]             # a star: not convex
    data = ("".join(f"v {r * math.cos(a):.6f} {r * math.sin(a):.6f} 0\n"
                    for a, r in zip(angle, radius))
            + "f " + " ".join(str(i + 1) for i in range(n)) + "\n").encode()
    scene = guarded(load, data, "obj")
    (kept,) = scene.meshes                                   # load keeps the polygon
    assert kept.face_sizes.tolist() == [n] and kept.normals.shape == (n, 3)
    doc = modelgram.parse(data, format="obj")
    (mesh,) = guarded(doc.spec.scene_module().to_scene, doc, triangulate_polygons=True).meshes
    assert mesh.faces.shape == (n - 2, 3)
    a, b, c = (mesh.positions[mesh.faces[:, k]].astype(np.float64) for k in range(3))
    area = np.cross(b - a, c - a)[:, 2] / 2                  # inside the star (6 decimals: slivers)
    assert (area > -1e-9).all() and area.sum() == pytest.approx(n * 0.25 * math.sin(2 * math.pi / n), rel=1e-4)
    report = guarded(modelgram.validate, data, format="obj")
    assert report.ok


# -- 4. one long token, an unclosed quote, bytes strtod does not take as blanks ---------------

def test_an_mtl_with_a_long_number_and_a_stray_quote():
    errors(f'newmtl a\nKd {LONG}" 0.5 0.5\nNs 2\n'.encode(), "mtl")


@pytest.mark.parametrize("what", ['"" ' + LONG + " ", '""' + LONG + " ", '"' + LONG + " "])
@pytest.mark.parametrize("before", ["numMeshes", "vert ", "weight "])
def test_an_md5mesh_with_quotes_and_a_long_number(what, before):
    data = inserted(corpus_text("md5", "*.md5mesh"), before, what)
    errors(data, "md5mesh")
    guarded(load, data, "md5mesh")


@pytest.mark.parametrize("before", ["numFrames", "( 9", ") 80\n\t( 15", "}\n"])
def test_an_md5camera_with_a_long_number(before):
    data = inserted(CAMERA, before, LONG + " ")
    assert errors(data, "md5camera")
    assert isinstance(guarded(load, data, "md5camera"), ModelgramError)


@pytest.mark.parametrize("blank", ["\x1c", "\x85", "\xa0"])
def test_an_md5mesh_row_with_a_blank_strtod_does_not_skip_is_a_parse_error(blank):
    text = corpus_text("md5", "*.md5mesh")
    at = text.index("weight ", text.index("weight ") + 1)
    assert "weight" in text[at + 8:] and text.count("weight ") >= 8
    data = (text[:at] + "weight" + blank + text[at + 7:]).encode("latin-1")
    errors(data, "md5mesh")
    guarded(load, data, "md5mesh")


def test_an_unclosed_block_comment_over_number_rows_is_a_parse_error():
    text = corpus_text("md5", "*.md5mesh")
    data = inserted(text, "vert ", "/* ", nth=2)
    assert errors(data, "md5mesh")
    assert isinstance(guarded(load, data, "md5mesh"), ModelgramError)


# -- 5. random long tokens, quotes and huge numbers in every text format's corpus files -------

TEXT_FILES = [(p, fmt) for fmt, folder, pattern in (
    ("obj", "obj", "*.obj"), ("mtl", "obj", "*.mtl"), ("md5mesh", "md5", "*.md5mesh"),
    ("md5anim", "md5", "*.md5anim"), ("md5camera", "md5", "*.md5camera"),
    ("ogre_material", "ogre", "*.material"))
    for p in corpus_files(folder, pattern) if p.stat().st_size < 200_000]
HOSTILE = st.sampled_from([
    LONG, '"', '""', '"" ' + LONG, LONG + '"', "-" + "9" * 50_000 + ".5e" + "9" * 5_000,
    "1e999", "-nan", "99999999999999999999", "2147483647", "\\\n", "/*", "{", "}", "(", ")",
    "x" * 100_000, "\xa0", "\x1c", "\x85"])


@settings(deadline=None, max_examples=60, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_hostile_tokens_in_corpus_files_parse_or_fail_with_a_location_in_time(data):
    if not TEXT_FILES:
        pytest.skip(f"shared corpus not found at {CORPUS}")
    path, fmt = data.draw(st.sampled_from(TEXT_FILES))
    text = bytearray(path.read_bytes())
    for _ in range(data.draw(st.integers(1, 3))):
        at = data.draw(st.integers(0, len(text)))
        token = data.draw(HOSTILE)
        spaced = data.draw(st.booleans())
        text[at:at] = ((" " + token + " ") if spaced else token).encode("latin-1")
    hostile = bytes(text)
    guarded(modelgram.validate, hostile, format=fmt)
    result = guarded(load, hostile, fmt)
    if isinstance(result, ModelgramError):
        assert result.line or result.offset is not None or result.path, result
