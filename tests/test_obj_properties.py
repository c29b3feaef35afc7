"""Properties of the line engine over OBJ and MTL: documents drawn from the grammar round-trip
and validate clean; texts spelled any way round-trip byte for byte; any bytes at all either
parse (and then write back identically) or raise modelgram's own error; the scene mapping and
validation never raise anything else."""

from __future__ import annotations

import random

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import modelgram
from modelgram.fuzz.line_strategies import documents, texts
from modelgram.runtime.document import Document, same_value
from modelgram.runtime.errors import ModelgramError
from modelgram.schemas.obj import mtl
from modelgram.schemas.obj import obj
from conftest import corpus_files

SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.mark.parametrize("schema", [obj, mtl], ids=["obj", "mtl"])
def test_drawn_documents_round_trip_and_validate_clean(schema):
    @SETTINGS
    @given(documents(schema.grammar))
    def check(data):
        doc = Document(schema.grammar.name, data)
        raw = modelgram.dumps(doc)
        again = modelgram.parse(raw, format=schema.grammar.name)
        assert same_value(again.data, data)
        assert modelgram.dumps(again) == raw
        report = modelgram.validate(raw, format=schema.grammar.name)
        assert report.errors == 0, [f.message for f in report.findings]
    check()


@pytest.mark.parametrize("schema", [obj, mtl], ids=["obj", "mtl"])
def test_texts_in_any_spelling_round_trip_byte_for_byte(schema):
    @SETTINGS
    @given(texts(schema.grammar))
    def check(raw):
        doc = modelgram.parse(raw, format=schema.grammar.name)
        assert modelgram.dumps(doc) == raw
        canonical = modelgram.dumps(Document(doc.format, doc.data))
        assert same_value(modelgram.parse(canonical, format=doc.format).data, doc.data)
    check()


@SETTINGS
@given(documents(obj.grammar))
def test_drawn_documents_map_to_scenes(data):
    doc = Document("obj", data)
    scene = obj_scene().to_scene(doc)
    positions = doc.view("positions")
    for mesh in scene.meshes:
        assert len(mesh.faces) == 0 or mesh.faces.max() < mesh.num_vertices
        assert np.isin(mesh.positions, positions.astype(np.float32)).all()


def obj_scene():
    from modelgram.schemas.obj import scene as module
    return module


@SETTINGS
@given(st.binary(max_size=300))
def test_any_bytes_parse_losslessly_or_fail_cleanly(raw):
    try:
        doc = modelgram.parse(raw, format="obj")
    except ModelgramError as e:
        assert e.offset is not None or e.line is not None
        return
    assert modelgram.dumps(doc) == raw
    obj_scene().to_scene(doc)
    modelgram.validate(raw, format="obj")


LINES = [b"v 1 2 3", b"v 1 2 3 0.5 0.5 0.5", b"vt 0.5 0.5", b"vn 0 0 1", b"f 1 2 3",
         b"f 1/1/1 2/2/1 3/3/1", b"f -1 -2 -3", b"f 1//1 2//1", b"l 1 2", b"p 1", b"g a b",
         b"usemtl x", b"s 1", b"s off", b"o obj", b"# c", b"", b"  ", b"f 1/2/3/4", b"f a b c",
         b"v 1e999 -nan 1.#IND", b"f 99999999999 1 2", b"v \\", b"vt", b"f 0 0 0", b"\xff\xfe"]


@SETTINGS
@given(st.lists(st.sampled_from(LINES), max_size=40), st.sampled_from([b"\n", b"\r\n"]))
def test_line_soup_parses_losslessly_or_fails_cleanly(lines, newline):
    raw = newline.join(lines)
    try:
        doc = modelgram.parse(raw, format="obj")
    except ModelgramError:
        return
    assert modelgram.dumps(doc) == raw
    obj_scene().to_scene(doc)
    report = modelgram.validate(raw, format="obj")
    for f in report.findings:
        assert f.line is not None and f.path.startswith("/statements")


LINES_MORE = LINES + [b"v 1.5 -2.25 +3.0", b"v -0.0 .5 5.", b"v 1 2 -", b"f 1 2 -", b"vn 1.2.3 0 0",
                     b"vt 0.5 0.5 # uv", b"v 1 2 3\\", b"f 1/1/1 2/2/1 3/3/+"]


@SETTINGS
@given(st.lists(st.sampled_from(LINES_MORE), max_size=60), st.sampled_from([b"\n", b"\r\n"]))
def test_line_soup_reads_the_same_in_tiny_threaded_chunks(lines, newline):
    """The threaded path with chunks of a few lines (every chunk boundary, odd lines in first
    and later chunks, the integer reading declined midway) gives what one thread does."""
    from modelgram.runtime import lines as engine
    raw = newline.join(lines)
    try:
        single = modelgram.parse(raw, format="obj")
    except ModelgramError:
        return
    saved = engine._THREADED_BYTES, engine._CHUNK_BYTES, engine._WORKERS
    engine._THREADED_BYTES, engine._CHUNK_BYTES, engine._WORKERS = 1, 64, 2
    try:
        threaded = modelgram.parse(raw, format="obj")
    finally:
        engine._THREADED_BYTES, engine._CHUNK_BYTES, engine._WORKERS = saved
    assert same_value(threaded.data, single.data)
    assert [(f.code, f.line, f.column) for f in threaded.meta["findings"]] == \
        [(f.code, f.line, f.column) for f in single.meta["findings"]]
    assert modelgram.dumps(threaded) == raw


@pytest.mark.parametrize("path", [p for p in corpus_files("obj", "*.obj") + corpus_files("obj", "*.mtl")
                                  if p.stat().st_size < 120_000],
                         ids=lambda p: str(p).split("corpus/")[1])
def test_corpus_mutations_and_truncations(path):
    raw = path.read_bytes()
    rng = random.Random(path.name)
    inputs = [raw[:rng.randrange(len(raw) + 1)] for _ in range(20)]
    for _ in range(40):
        b = bytearray(raw)
        for _ in range(rng.randint(1, 8)):
            if not b:
                break
            i = rng.randrange(len(b))
            b[i] = rng.choice(b"0123456789 /-.\n\r\t#\\efnv" + bytes([rng.randrange(256)]))
        inputs.append(bytes(b))
    fmt = "mtl" if path.suffix == ".mtl" else "obj"
    for data in inputs:
        try:
            doc = modelgram.parse(data, format=fmt)
        except ModelgramError:
            continue
        assert modelgram.dumps(doc) == data
        report = modelgram.validate(data, format=fmt)
        assert all(f.line is not None for f in report.findings if f.code != "FORMAT_UNKNOWN")
        if fmt == "obj":
            obj_scene().to_scene(doc)


def test_a_lying_file_costs_no_huge_allocation():
    import tracemalloc
    raw = b"v 1 2 3\n" + b"f " + b"2147483647/2147483647/2147483647 " * 3 + b"\n" + \
        b"v " + b"9" * 100_000 + b" 1 2\n"
    tracemalloc.start()
    doc = modelgram.parse(raw, format="obj")
    obj_scene().to_scene(doc)
    report = modelgram.validate(raw, format="obj")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 20 * len(raw) + (8 << 20)
    assert {f.code for f in report.findings} >= {"OBJ_FACE_INDEX", "OBJ_NONFINITE"}


@SETTINGS
@given(scene=__import__("modelgram.fuzz.scene_strategies", fromlist=["scenes"]).scenes())
def test_scenes_survive_obj_and_mtl(scene, tmp_path_factory):
    """scene -> OBJ + MTL -> scene keeps every mesh's geometry, attributes and material."""
    folder = tmp_path_factory.mktemp("scene")
    modelgram.save(scene, folder / "s.obj")
    back = obj_scene().to_scene(modelgram.read(folder / "s.obj"), triangulate_polygons=False)
    assert len(back.meshes) == len(scene.meshes)
    for a, b in zip(scene.meshes, back.meshes):
        all_triangles = a.primitive == "polygons" and (a.face_sizes == 3).all()
        assert b.primitive == ("triangles" if all_triangles else a.primitive)
        assert b.num_faces == a.num_faces
        expect = a.positions[np.asarray(a.faces).reshape(-1)]
        got = b.positions[np.asarray(b.faces).reshape(-1)]
        assert np.array_equal(got, expect)                  # float32 survives the spelling
        if a.texcoords:
            assert np.array_equal(b.texcoords[0][np.asarray(b.faces).reshape(-1)],
                                  a.texcoords[0][np.asarray(a.faces).reshape(-1)])
        if a.material is not None:
            assert back.materials[b.material].name == scene.materials[a.material].name


@SETTINGS
@given(st.lists(st.floats(-1e7, 1e7, allow_nan=False), min_size=1, max_size=50),
       st.integers(0, 12), st.sampled_from(["v", "vt", "vn"]))
def test_fixed_point_numbers_read_exactly_as_strtod(xs, places, keyword):
    """The integer reading of fixed-point numbers (points deleted) gives the very doubles
    float() does, signed zeros included; integers (no point) too."""
    from modelgram.runtime import lines
    text = " ".join(f"{x:.{places}f}" for x in xs)
    region = f"\n{keyword} {text}\n".encode()
    got = lines._fixed_point(region, np.frombuffer(region, np.uint8), np.array([1]),
                             keyword.encode())
    want = np.array([float(t) for t in text.split()])
    digits = max(len(t.lstrip("-").replace(".", "")) for t in text.split())
    if got is None:                  # only where the integers would not be exact
        assert np.abs(want).max() * 10 ** places >= 2**53 or digits > 17
        return
    counts, values = got
    assert counts.tolist() == [len(xs)]
    assert np.array_equal(values, want) and np.array_equal(np.signbit(values), np.signbit(want))


@pytest.mark.parametrize("line", [b"v 1 2 -", b"v 1 + 2", b"v 1.2.3 4 5", b"v 1 2 3v", b"v 1 2 3e1",
                                  b"v .5 1 2", b"v 1. 2 3", b"v -.5 1 2", b"v 1 2 -."])
def test_fixed_point_takes_only_its_form_and_the_line_reads_as_strtod(line):
    """Lone signs (numpy reads them as 0), two points, stray letters, exponents: the integer
    reading declines what it cannot read exactly, and the line reads as the slow path says."""
    from modelgram.runtime import lines
    region = b"\n" + line + b"\n"
    got = lines._fixed_point(region, np.frombuffer(region, np.uint8), np.array([1]), b"v")
    doc = modelgram.parse(line + b"\n", format="obj")
    slow = [lines.lenient_float(t)[0] for t in line.decode().split()[1:]]
    if got is not None:
        assert np.array_equal(got[1], slow)
    else:
        assert line in (b"v 1 2 -", b"v 1 + 2", b"v 1.2.3 4 5", b"v 1 2 3v", b"v 1 2 3e1",
                        b"v 1 2 -.")
    assert np.array_equal(doc["statements"][0]["values"].ravel()[:len(slow)], slow,
                          equal_nan=True) or doc.meta["findings"]


def test_threads_and_one_thread_read_the_same(monkeypatch):
    """Bulk chunks are converted in two threads when there are enough of them: fixed-point,
    integer and exponent numbers, an odd line in a statement's first chunk, odd lines later."""
    from modelgram.runtime import lines
    rng = np.random.default_rng(7)
    n = 60_000                                   # > 4 chunks of 1 MB
    v = rng.random((n, 3))
    vt = rng.normal(size=(n, 2)) * 1e-3
    vn = rng.integers(-1, 2, (n, 3))
    faces = rng.integers(1, n, (n, 9))
    text = ("v 1.#IND 2 3\n" + "v %.6f %.6f %.6f\n" * n % tuple(v.ravel().tolist()) +
            "vt %.4e %.4e\n" * n % tuple(vt.ravel().tolist()) +
            "vn %d %d %d\n" * n % tuple(vn.ravel().tolist()) +
            "f %d/%d/%d %d/%d/%d %d/%d/%d\n" * n % tuple(faces.ravel().tolist()) +
            "f 1 2\nf 1/ 2 3\nv 1e5 2 3 # odd\nf 1 2 -\n").encode()
    monkeypatch.setattr(lines, "_THREADED_BYTES", 2 << 20)
    monkeypatch.setattr(lines, "_WORKERS", 2)
    threaded = modelgram.parse(text, format="obj")
    monkeypatch.setattr(lines, "_WORKERS", 1)
    single = modelgram.parse(text, format="obj")
    assert same_value(threaded.data, single.data)
    assert threaded.meta["per_line"] == single.meta["per_line"] == 4
    assert [(f.code, f.line) for f in threaded.meta["findings"]] == \
        [(f.code, f.line) for f in single.meta["findings"]]
    values = {s["keyword"]: s["values"] for s in single["statements"] if "values" in s}
    assert np.array_equal(values["vt"], [[float(f"{x:.4e}") for x in row] for row in vt])
    assert np.array_equal(values["vn"], vn)
    assert modelgram.dumps(threaded) == text


def test_numbers_that_are_not_fixed_point_stay_in_one_thread_and_read_right(monkeypatch):
    from modelgram.runtime import lines
    rng = np.random.default_rng(3)
    v = rng.normal(size=(40_000, 3)) * 1e-3
    text = ("v %.4e %.4e %.4e\n" * len(v) % tuple(v.ravel().tolist())).encode()
    monkeypatch.setattr(lines, "_THREADED_BYTES", 2 << 20)
    doc = modelgram.parse(text, format="obj")
    want = np.array([float(t) for t in text.split() if t != b"v"]).reshape(-1, 3)
    assert np.array_equal(doc["statements"][0]["values"], want)
    assert modelgram.dumps(doc) == text
