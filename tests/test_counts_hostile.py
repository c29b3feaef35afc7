"""Declared counts never drive work (issue 12): in a valid file of every format, each count,
offset, size and array length the file declares is set in turn to 2^31-1, 2^32-1 and -1 (the
bit patterns a 32-bit field can hold: 2^32-1 is -1 of a signed field, so the third value there
is -2^31), and the file goes through `validate --json` and `load` in a worker process. Each
must give findings or a ModelgramError with a location, with tracemalloc's peak under 64 MiB,
within a 10 s watchdog (the issue asks for 1 s; a test under shared load does not assert a
wall-clock time, so the slowest case is printed instead).

The fields come from the grammars: a binary section's derived header fields (its counts,
offsets, record sizes and ends) at each section's offset, the count of a variable record and a
run list's first run; a text grammar's Count and integer Field tokens and its integer table
columns; in XML every attribute with an integer value (a grammar's ChildCount and integer record
attributes among them), the first of each element and attribute.

Then the scene mappings' own numbers: bone frames a byte off or not finite, singular and
non-finite bind matrices, NaN, inf and zero quaternions, key times, weights and normals, into
every writer: a scene, or a ModelgramError with the path of the number."""

from __future__ import annotations

import copy
import re
import struct

import construct as cs
import numpy as np
import pytest

import modelgram
from modelgram.fuzz import hostile
from modelgram.runtime import api, binary, registry, text, xml
from modelgram.runtime.errors import BuildError, ModelgramError
from modelgram.runtime.scene import NodeChannel

import md4_samples
import ogre_samples
from conftest import CORPUS, WATCHDOG
from test_md5 import ANIM_TEXT, CAMERA_TEXT

PEAK = 64 << 20              # bytes: what one hostile count may cost
VALUES = {"2^31-1": 2 ** 31 - 1, "2^32-1": 2 ** 32 - 1, "-1": -1}
WIDE = ("2147483647", "4294967295", "-1")

# (format, file name, the valid bytes)
SOURCES = {
    "md2": lambda: (CORPUS / "md2" / "assimp" / "faerie.md2").read_bytes(),
    "md3": lambda: (CORPUS / "md3" / "unvanquished" / "rifle" / "rifle_flash.md3").read_bytes(),
    "md4": md4_samples.golden_md4,
    "mdr": md4_samples.golden_mdr,
    "mdr_compressed": md4_samples.golden_mdr_compressed,
    "md5mesh": lambda: (CORPUS / "md5" / "assimp" / "SimpleCube.md5mesh").read_bytes(),
    "md5anim": lambda: (CORPUS / "md5" / "unvanquished" / "rifle"
                        / "rifle_view_fire.md5anim").read_bytes(),
    "md5camera": lambda: CAMERA_TEXT.encode(),
    "ogre_mesh": lambda: ogre_samples.MESH.encode(),
    "ogre_skeleton": lambda: ogre_samples.SKELETON.encode(),
}
NAMES = {"md2": "faerie.md2", "md3": "rifle_flash.md3", "md4": "golden.md4", "mdr": "golden.mdr",
         "mdr_compressed": "golden_compressed.mdr", "md5mesh": "SimpleCube.md5mesh",
         "md5anim": "rifle_view_fire.md5anim", "md5camera": "camera.md5camera",
         "ogre_mesh": "quad.mesh.xml", "ogre_skeleton": "quad.skeleton.xml"}


def format_of(source: str) -> str:
    return "mdr" if source == "mdr_compressed" else source


# -- binary: fields from the sections' layouts ---------------------------------------------------

def _int_field(header: cs.Struct, name: str) -> str | None:
    """The struct code of an integer header field ("<i"), None for another kind."""
    for sc in header.subcons:
        if sc.name == name:
            con = sc.subcon.subcon if isinstance(sc.subcon, binary.Expect) else sc.subcon
            fmt = getattr(con, "fmtstr", "")
            return fmt if fmt[-1:] and fmt[-1] in "bhilqBHILQ" else None
    return None


def _sections(grammar: binary.Section, data: dict, scope: str = ""):
    """(scope, section, data) of the root and of the first element of every chain, nested."""
    yield scope, grammar, data
    for ch in grammar.chains():
        if data[ch.name]:
            yield from _sections(ch.section, data[ch.name][0], f"{scope}/{ch.name}/0")


def binary_fields(source: str, data: bytes) -> list[tuple[str, int, str]]:
    """(name, file offset, struct code) of every count-like field the file declares."""
    spec = registry.get(format_of(source))
    grammar = spec.grammar
    doc = binary.parse(grammar, data, spec.id)
    locate = binary.locator(grammar, doc)
    bases = doc.meta["bases"]
    out = []
    for scope, section, values in _sections(grammar, doc.data):
        for name in sorted(section.derived_fields()):
            fmt = _int_field(section.header, name)
            if fmt:
                out.append((f"{scope}/{name}", bases[scope] + section.field_offset(name), fmt))
        for b in section.plain_blocks():
            var = b.variable
            if var and len(values[b.name]):     # the first record's own item count
                at, dt = binary.field_offset(values[b.name].dtype, var.count)
                out.append((f"{scope}/{b.name}/0/{var.count}", locate(scope, b.name, 0, at),
                            {"i4": "<i", "u4": "<I"}[dt.str[1:]]))
    for runlist in getattr(grammar, "runlists", ()):
        if len(doc.data[runlist.block]):        # the first run's signed count
            out.append((f"/{runlist.block}/0", locate("", runlist.block, 0, 0), "<i"))
    return out


def binary_cases():
    for source in ("md2", "md3", "md4", "mdr", "mdr_compressed"):
        data = SOURCES[source]()
        for name, at, fmt in binary_fields(source, data):
            for label, value in VALUES.items():
                bits = 8 * struct.calcsize(fmt)
                if fmt.islower():         # signed: 2^32-1 is -1's bits, so -1 becomes -2^31
                    value = {"-1": -(1 << (bits - 1))}.get(label, value)
                    label = {"2^32-1": "-1", "-1": f"-2^{bits - 1}"}.get(label, label)
                packed = struct.pack(fmt.upper(), value % (1 << bits))
                yield pytest.param(source, data[:at] + packed + data[at + len(packed):],
                                   id=f"{source}:{name}={label}")


# -- text: Count and integer Field tokens, integer table columns ---------------------------------

def _text_elements(elements, prefix=""):
    """(pointer pattern, element) of every Count, integer Field and Table in a grammar."""
    for e in elements:
        if isinstance(e, text.Repeat):
            yield from _text_elements(e.elements, f"{prefix}/{e.name}/0")
        elif isinstance(e, text.IfPresent):
            yield from _text_elements(e.elements, prefix)
        elif isinstance(e, text.Count) or (isinstance(e, text.Field) and e.kind == text.INT):
            yield f"{prefix}/{e.name}", e
        elif isinstance(e, text.Table):
            yield f"{prefix}/{e.name}", e


def text_cases():
    for source in ("md5mesh", "md5anim", "md5camera"):
        raw = SOURCES[source]()
        spec = registry.get(source)
        doc = api.parse(raw, source)
        tokens, spans = doc.meta["tokens"], doc.meta["spans"]
        for pointer, element in _text_elements(spec.grammar.elements):
            if isinstance(element, text.Table):
                rows = _at(doc.data, pointer)
                ints = [c.name for c in element.columns
                        if isinstance(c, text.Column) and c.kind == text.INT]
                if not len(rows):
                    continue
                start, end = (int(v[0]) for v in doc.meta["cells"][pointer])
                row = raw.decode("latin-1")[start:end]
                for column in ints:
                    place = _column_token(row, element, column)
                    if place is None:
                        continue
                    for label, new in zip(VALUES, WIDE):
                        a, z = start + place[0], start + place[1]
                        yield pytest.param(source, raw[:a] + new.encode() + raw[z:],
                                           id=f"{source}:{pointer}/0/{column}={label}")
                continue
            first, _, _ = spans[pointer]
            a, z = int(tokens.starts[first]), int(tokens.ends[first])
            for label, new in zip(VALUES, WIDE):
                yield pytest.param(source, raw[:a] + new.encode() + raw[z:],
                                   id=f"{source}:{pointer}={label}")


def _at(data, pointer):
    for part in pointer.strip("/").split("/"):
        data = data[int(part)] if isinstance(data, list) else data[part]
    return data


def _column_token(row: str, table, column: str) -> tuple[int, int] | None:
    """Where column `column` of a table row lies in the row's text: its tokens counted as the
    grammar lays them out (a keyword, then each column's tokens; a Vec is ( x y z ))."""
    found = [(m.start(), m.end()) for m in re.finditer(r'"[^"]*"|\S+', row)]
    i = 1 if table.keyword else 0
    for c in table.columns:
        if c.name == column:
            return found[i] if i < len(found) else None
        i += c.width
    return None


# -- XML: every integer attribute ----------------------------------------------------------------

def xml_attributes(grammar: xml.XmlGrammar) -> list[tuple[str, str]]:
    """(element, attribute) of every count the grammar derives and every integer attribute of
    its records: what must be among the file's integer attributes."""
    out = [(c.element, c.attr) for c in grammar.counts]
    for r in grammar.records:
        for f in r.fields:
            if f.kind == xml.INT and not f.child:
                out += [(r.record, a) for a in f.attrs]
    return list(dict.fromkeys(out))


_TAG = re.compile(rb"<([A-Za-z_][\w.-]*)\b([^<>]*)>")
_INT_ATTR = re.compile(rb'\s([A-Za-z_][\w.-]*)="(-?\d+)"')


def integer_attributes(raw: bytes) -> dict[tuple[str, str], tuple[int, int]]:
    """(element, attribute) -> the span of its first integer value in the file: counts,
    indices and texture_coords, and the coordinates that happen to be whole numbers."""
    out = {}
    for tag in _TAG.finditer(raw):
        for a in _INT_ATTR.finditer(tag.group(2)):
            key = (tag.group(1).decode(), a.group(1).decode())
            out.setdefault(key, (tag.start(2) + a.start(2), tag.start(2) + a.end(2)))
    return out


def xml_cases():
    for source in ("ogre_mesh", "ogre_skeleton"):
        raw = SOURCES[source]()
        for (element, attr), (a, z) in integer_attributes(raw).items():
            for label, new in zip(VALUES, WIDE):
                yield pytest.param(source, raw[:a] + new.encode() + raw[z:],
                                   id=f"{source}:{element}/@{attr}={label}")


# -- the check ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def worker(request, tmp_path_factory):
    """One worker for the module. It first reads every source as it is (each must be good), so
    that a format's first case does not also pay for importing its modules and schemas."""
    w = hostile.Worker()
    folder = tmp_path_factory.mktemp("sources")
    for source, make in SOURCES.items():
        path = folder / NAMES[source]
        path.write_bytes(make())
        assert w.check(path, format_of(source), timeout=WATCHDOG) == {"outcome": hostile.GOOD}
    w.times = []
    yield w
    w.close()
    if w.times:
        seconds, peak, case = max(w.times)
        top = max(w.times, key=lambda t: t[1])
        capture = request.config.pluginmanager.get_plugin("capturemanager")
        with capture.global_and_fixture_disabled():
            print(f"\ncounts: {len(w.times)} cases; slowest {case} {seconds:.3f} s (peak "
                  f"{peak / 2 ** 20:.1f} MiB); largest peak {top[2]} {top[1] / 2 ** 20:.1f} MiB")


def check(worker, tmp_path, source, data, case):
    path = tmp_path / NAMES[source]
    path.write_bytes(data)
    answer = worker.check(path, format_of(source), timeout=WATCHDOG, measure=True)
    assert answer["outcome"] == hostile.GOOD, answer
    worker.times.append((answer["seconds"], answer["peak"], case))
    assert answer["peak"] < PEAK, answer


@pytest.mark.parametrize("source, data", list(binary_cases()))
def test_binary_counts(worker, tmp_path, source, data, request):
    check(worker, tmp_path, source, data, request.node.callspec.id)


@pytest.mark.parametrize("source, data", list(text_cases()))
def test_text_counts(worker, tmp_path, source, data, request):
    check(worker, tmp_path, source, data, request.node.callspec.id)


@pytest.mark.parametrize("source, data", list(xml_cases()))
def test_xml_counts(worker, tmp_path, source, data, request):
    check(worker, tmp_path, source, data, request.node.callspec.id)


def test_every_format_and_every_declared_count_is_covered():
    ids = [p.id for p in [*binary_cases(), *text_cases(), *xml_cases()]]
    fields = {i.rsplit("=", 1)[0] for i in ids}
    assert {f.split(":")[0] for f in fields} == set(SOURCES)
    for must in ("md2:/framesize", "md2:/num_glcmds", "md2:/glcmds/0", "md3:/surfaces/0/num_verts",
                 "md4:/lods/0/surfaces/0/verts/0/num_weights", "mdr:/num_tags",
                 "mdr_compressed:/ofs_frames", "md5mesh:/meshes/0/num_weights",
                 "md5mesh:/meshes/0/verts/0/count_weight", "md5anim:/num_animated_components",
                 "md5anim:/frame_rate", "md5camera:/num_cuts", "ogre_mesh:vertexbuffer/@texture_coords",
                 "ogre_mesh:sharedgeometry/@vertexcount", "ogre_mesh:faces/@count"):
        assert must in fields, must
    assert len(ids) == 3 * len(fields)
    for source in ("ogre_mesh", "ogre_skeleton"):       # the grammar's counts are all there
        declared = xml_attributes(registry.get(source).grammar)
        present = integer_attributes(SOURCES[source]())
        assert [d for d in declared if d[0] in {e for e, _ in present}
                and d not in present] == [], source


# -- hostile numbers in the scene mappings -----------------------------------------------------------
#
# LAPACK's SVD raises on NaN and never returns on inf, inv and solve raise on a singular matrix:
# a mapping checks what it hands them and fails as a ModelgramError with the path of the number.

def md4_bone_matrix_at(data: bytes, frame: int, bone: int) -> int:
    """The file offset of a frame's bone matrix, from the grammar's layout."""
    spec = registry.get("md4" if data[:4] == b"IDP4" else "mdr")
    doc = binary.parse(spec.grammar, data, spec.id)
    block = "comp_frames" if len(doc.data.get("comp_frames", ())) else "frames"
    at, _ = binary.field_offset(doc.data[block].dtype, "bones")
    size = doc.data[block].dtype["bones"].base.itemsize
    return binary.locator(spec.grammar, doc)("", block, frame, at + bone * size)


MDR_FRAMES = binary.Section.field_offset(registry.get("mdr").grammar, "ofs_frames")
MD4_FRAMES = binary.Section.field_offset(registry.get("md4").grammar, "ofs_frames")


def bone_frame_cases():
    # The MDR: ofs_frames off by one reads the frames a byte late (NaN bones in its
    # file), and LinAlgError escaped load.
    for source, at in (("md4", MD4_FRAMES), ("mdr", MDR_FRAMES), ("mdr_compressed", MDR_FRAMES)):
        data = SOURCES[source]()
        ofs = struct.unpack_from("<i", data, at)[0]
        for step in (-2, -1, 1, 2):
            moved = ofs - step if ofs < 0 else ofs + step
            yield pytest.param(source, md4_samples.patched(data, "<i", at, moved),
                               id=f"{source}:ofs_frames{step:+d}")
    for source in ("md4", "mdr"):
        data = SOURCES[source]()
        at = md4_bone_matrix_at(data, 0, 1)
        for name, value in (("nan", float("nan")), ("inf", float("inf")), ("zero", 0.0)):
            yield pytest.param(source, md4_samples.patched(data, "<12f", at, *[value] * 12),
                               id=f"{source}:frame0-bone1={name}")


@pytest.mark.parametrize("source, data", list(bone_frame_cases()))
def test_bone_frames_off_by_one_or_not_finite_give_findings_or_a_located_error(
        worker, tmp_path, source, data, request):
    check(worker, tmp_path, source, data, request.node.callspec.id)


def test_not_finite_bone_matrices_load_as_they_are_validate_as_findings_and_refuse_to_save(tmp_path):
    data = SOURCES["mdr"]()
    path = tmp_path / "nan.mdr"
    path.write_bytes(md4_samples.patched(data, "<12f", md4_bone_matrix_at(data, 0, 1),
                                         *[float("nan")] * 12))
    codes = {(f.code, f.path) for f in modelgram.validate(path).findings}
    assert ("MDR_BONE_MATRIX_FINITE", "/frames/0/bones/1/matrix/0/0") in codes
    scene = api.load(path)
    assert np.isnan(scene.animations[0].channels[1].rotations[0]).all()
    with pytest.raises(BuildError) as e:
        api.save(scene, tmp_path / "out.mdr")
    assert e.value.path == "/skeletons/0/bones/1/bind_matrix"


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    """Scenes of small files: morph (md3), skinned (md4, md5mesh, ogre_mesh) and skeletal
    (md5anim, ogre_skeleton) ones."""
    folder = tmp_path_factory.mktemp("scenes")
    small = dict(SOURCES, md5anim=lambda: ANIM_TEXT.encode())
    (folder / "quad.skeleton.xml").write_bytes(small["ogre_skeleton"]())
    out = {}
    for source in ("md3", "md4", "md5mesh", "md5anim", "ogre_mesh", "ogre_skeleton"):
        path = folder / NAMES[source]
        if not path.exists():
            path.write_bytes(small[source]())
        out[source] = api.load(path)
    return out


def test_md4_refuses_a_singular_bind_matrix_it_must_invert(scenes, tmp_path):
    scene = copy.deepcopy(scenes["md4"])
    scene.skeletons[0].bones[1].bind_matrix = np.zeros((4, 4))
    with pytest.raises(BuildError) as e:       # was numpy's LinAlgError: Singular matrix
        api.save(scene, tmp_path / "out.md4")
    assert e.value.path == "/skeletons/0/bones/1/bind_matrix"


@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_md4_refuses_skin_weights_that_are_not_finite(scenes, tmp_path, value):
    scene = copy.deepcopy(scenes["md4"])
    weights = np.array(scene.meshes[0].skin.weights, np.float64)
    weights[0, 0] = value
    scene.meshes[0].skin.weights = weights
    with pytest.raises(BuildError) as e:       # NaN: SVD did not converge; inf: it never returns
        api.save(scene, tmp_path / "out.md4")
    assert e.value.path == "/meshes/0/skin/weights"


@pytest.mark.parametrize("value, path", [(np.inf, "/animations/0/channels/0/times"),
                                         (np.nan, "/animations/0/channels/0/times"),
                                         (1e300, "/animations/0"), (-1e308, "/animations/0")])
def test_md5anim_refuses_key_times_it_cannot_sample(scenes, tmp_path, value, path):
    scene = copy.deepcopy(scenes["md5anim"])
    for channel in scene.animations[0].channels:    # a frame count from the last key time
        channel.times = np.full(len(channel.times), value)
    with pytest.raises(BuildError) as e:
        api.save(scene, tmp_path / "out.md5anim")
    assert e.value.path == path


def test_a_singular_parent_is_a_build_error_at_its_bone(scenes, tmp_path):
    scene = copy.deepcopy(scenes["md5anim"])
    parent = next(b.parent for b in scene.skeletons[0].bones if b.parent >= 0)
    scene.skeletons[0].bones[parent].bind_matrix = np.zeros((4, 4))
    with pytest.raises(BuildError) as e:       # inv(parent) @ child: Singular matrix
        api.save(scene, tmp_path / "out.skeleton.xml")
    assert e.value.path == f"/skeletons/0/bones/{parent}/bind_matrix"


def _hostile(scene, what: str, value: float) -> None:
    """Put `value` into the first entry of `what` everywhere the scene has one."""
    def first(array):
        array = np.array(array, np.float64)
        array.reshape(len(array), -1)[0] = value
        return array
    if what == "bind":
        for sk in scene.skeletons:
            sk.bones[0].bind_matrix = np.full((4, 4), value)
    elif what == "node":
        for node in scene.nodes:
            node.transform = np.full((4, 4), value)
    elif what in ("times", "rotations"):
        for a in scene.animations:
            for c in a.channels:
                if isinstance(c, NodeChannel) and getattr(c, what) is not None and len(c.times):
                    setattr(c, what, first(getattr(c, what)))
    else:
        for m in scene.meshes:
            if what == "weights" and m.skin is not None:
                m.skin.weights = np.full_like(np.asarray(m.skin.weights, np.float64), value)
            elif what in ("positions", "normals") and getattr(m, what) is not None:
                setattr(m, what, first(getattr(m, what)))


WRITERS = (".md2", ".md3", ".md4", ".mdr", ".md5mesh", ".md5anim", ".obj", ".mesh.xml",
           ".skeleton.xml")


@pytest.mark.parametrize("what", ["bind", "node", "times", "rotations", "weights", "positions",
                                  "normals"])
@pytest.mark.parametrize("value", [np.nan, np.inf, 0.0], ids=["nan", "inf", "zero"])
def test_every_writer_takes_hostile_numbers_or_refuses_them_with_a_path(scenes, tmp_path, what,
                                                                       value):
    """Singular and non-finite matrices, NaN, zero and huge quaternions and key times, zero
    weights and zero-length normals: each scene goes to every writer."""
    failures = []
    for source, original in scenes.items():
        scene = copy.deepcopy(original)
        _hostile(scene, what, value)
        for ext in WRITERS:
            options = {"kind": ext[1:]} if ext.startswith(".md5") else {}
            try:
                with np.errstate(all="ignore"):
                    api.save(scene, tmp_path / f"out{ext}", **options)
            except ModelgramError as e:
                if not (e.path or e.offset is not None or e.line is not None):
                    failures.append(f"{source} -> {ext}: {type(e).__name__} without a path: {e}")
            except Exception as e:          # noqa: BLE001 - what this test looks for
                failures.append(f"{source} -> {ext}: {type(e).__name__}: {e}")
    assert not failures, "\n".join(failures)
