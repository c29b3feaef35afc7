"""Ogre's own tools as oracles for the Ogre XML we read and write.

OgreXMLConverter (Debian ogre-1.12-tools) turns what modelgram writes into binary .mesh /
.skeleton and back to XML; modelgram re-parses that and must find what it wrote: the counts
(vertices, faces per submesh, bone assignments, poses, bones, animations, keyframes) and the
arrays (positions, normals, texcoords, bind pose and keys within float32 and the converter's 6
significant digits; indices exact). What is written: (a) every corpus file rewritten from its
data alone (a document without a tree, written in the converter's style), (b) scenes saved
with `save(scene, "x.mesh.xml")` from the md5 / md2 / md3 / obj / Ogre corpus. The corpus
binaries converted to XML by the converter must also match the corpus XML beside them (our
reader against Ogre's writer). assimp (`assimp info`) must count what we write as we do."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import modelgram
from modelgram.runtime import api
from modelgram.runtime.document import Document, same_value
from modelgram.runtime.errors import BuildError, ModelgramError
from modelgram.schemas.ogre.rules import first, items, records
from modelgram.runtime.scene import Mesh, Scene
from modelgram.runtime.scene.transforms import quaternions_from_axis_angles

from conftest import CORPUS, corpus_files
from ogre_samples import MESH
from peers import assimp_counts, assimp_info

MESH_FILES = corpus_files("ogre", "*.mesh.xml")
SKELETON_FILES = corpus_files("ogre", "*.skeleton.xml")
BINARIES = [p for p in corpus_files("ogre", "*.mesh") + corpus_files("ogre", "*.skeleton")
            if p.with_name(p.name + ".xml").is_file()]

# Scenes from the other formats' corpus (not the broken/ folders): skins and skeletons (md5),
# vertex animation (md2, md3), polygons, lines, points, colours, many groups (obj).
SCENE_SOURCES = [
    "md5/katsbits_bob/Bob.md5mesh", "md5/assimp/SimpleCube.md5mesh",
    "md5/unvanquished/firebomb/firebomb.md5mesh", "md5/unvanquished/rifle/rifle_view.md5mesh",
    "md2/assimp/faerie.md2",
    "md3/kt_watercan/watercan.md3", "md3/unvanquished/lgun/tplgun.md3",
    "md3/unvanquished/rifle/tpweapon.md3",
    "obj/assimp/box.obj", "obj/assimp/spider.obj", "obj/assimp/concave_polygon.obj",
    "obj/assimp/testline.obj", "obj/assimp/cube_usemtl.obj", "obj/assimp/cube_with_vertexcolors.obj",
    "obj/assimp-nonbsd/segment.obj", "obj/tinyobjloader/cornell_box.obj",
    "obj/tinyobjloader/points-prim.obj", "obj/ufbx/blender_282_suzanne.obj",
    "obj/ufbx/maya_axes.obj",
] + [str(p.relative_to(CORPUS)) for p in MESH_FILES]

FLOATS = dict(rtol=1e-5, atol=1e-5)      # float32 in the binary, "%g"-style 6 digits in its XML


# -- the converter --------------------------------------------------------------------------------

def converter() -> str:
    tool = shutil.which("OgreXMLConverter")
    if tool is None:
        pytest.skip("OgreXMLConverter (Debian ogre-1.12-tools) is not installed")
    return tool


def convert(source: Path, dest: Path) -> subprocess.CompletedProcess:
    """One conversion, in dest's folder (the converter writes its log into the cwd). `-o`: keep
    every track and keyframe (by default it drops the ones it finds redundant)."""
    return subprocess.run([converter(), "-q", "-o", "-log", "converter.log", str(source), str(dest)],
                          cwd=dest.parent, capture_output=True, text=True, timeout=120)


def through_binary(xml: Path, tmp: Path) -> Path:
    """xml -> binary -> xml with the converter, both steps without error: the final XML."""
    kind = "skeleton" if xml.name.endswith(".skeleton.xml") else "mesh"
    binary, back = tmp / f"oracle.{kind}", tmp / f"oracle.back.{kind}.xml"
    for src, dst in ((xml, binary), (binary, back)):
        run = convert(src, dst)
        log = (tmp / "converter.log").read_text(errors="replace")
        assert run.returncode == 0 and dst.is_file(), f"{src.name}: {run.stdout[-400:]}{log[-400:]}"
    return back


def unique_materials(doc: Document) -> tuple[Document, list[str]]:
    """OgreXMLConverter 1.12.10 creates a material for every submesh as it reads it
    (main.cpp's MaterialCreator calls MaterialManager::create), so a material name used twice,
    or "BaseWhite" (built in), aborts the conversion: "Material with the name X already exists".
    Ogre itself reads such meshes; this is the converter's quirk, not copied by our writer. The
    converter gets a copy with unique names; the comparison ignores material names then."""
    subs = items(first(doc.data, "submeshes"), "submesh")
    names = [s.get("@material", "") for s in subs]
    clash = sorted({n for i, n in enumerate(names) if n in names[:i] or n == "BaseWhite"})
    if not clash:
        return doc, []
    copy = api.parse(api.dumps(doc), "ogre_mesh")
    for i, sub in enumerate(items(first(copy.data, "submeshes"), "submesh")):
        sub["@material"] = f"oracle_{i}"
    return copy, clash


# -- what is compared -----------------------------------------------------------------------------

class Colour:
    """Colour values: compared within one 8-bit step (the binary packs them)."""

    def __init__(self, values):
        self.values = values


def _geometry(geom: dict | None) -> dict | None:
    """Columns of all the buffers of a geometry by name (texcoord sets renumbered across
    buffers: the converter may split a geometry into other buffers than the source's)."""
    if geom is None:
        return None
    out, sets = {"vertexcount": int(geom.get("@vertexcount", -1))}, 0
    for buffer in items(geom, "vertexbuffer"):
        v = records(buffer, "vertex")
        for name in v.dtype.names:
            if name.startswith("texcoord_"):
                out[f"texcoord_{sets}"] = _width(v[name])
                sets += 1
            elif name in ("position", "normal", "tangent", "binormal"):
                out[name] = v[name]
            else:                                   # colours: 8 bits a channel in the binary
                out[name] = Colour(v[name])
    return out


def _width(t: np.ndarray) -> np.ndarray:
    """Texcoord columns the set uses (the rest is NaN: absent)."""
    t = t.reshape(len(t), -1)
    used = ~np.all(np.isnan(t), axis=0)
    return t[:, :int(used.sum())]


def _assignments(d: dict | None) -> np.ndarray | None:
    a = records(first(d, "boneassignments"), "vertexboneassignment")
    if a is None or not len(a):
        return None
    w = np.where(np.isnan(a["weight"]), 1.0, a["weight"])
    table = np.stack([a["vertexindex"], a["boneindex"], w], 1)
    return table[np.lexsort((table[:, 1], table[:, 0]))]


def _faces(sub: dict, vertices: int) -> np.ndarray:
    """Face records; for points and lines the vertex sequence drawn: Ogre 1.12 reads no faces
    for them and draws the vertices in order (what the converter writes back has none)."""
    f = records(first(sub, "faces"), "face")
    op = sub.get("@operationtype", "triangle_list")
    if op in ("point_list", "line_list", "line_strip"):
        if f is None:
            return np.arange(vertices)
        v = f["v"]
        if op == "line_strip":
            return np.concatenate([v[0, :2], v[1:, 0]]) if len(v) else v[:, 0]
        return v[:, :1 if op == "point_list" else 2].ravel()
    return np.zeros((0, 3), np.int64) if f is None else f["v"]


def mesh_summary(doc: Document, materials: bool = True) -> dict:
    data = doc.data
    subs = []
    shared = first(data, "sharedgeometry")
    for sub in items(first(data, "submeshes"), "submesh"):
        geometry = shared if sub.get("@usesharedvertices", "true").lower() == "true" \
            else first(sub, "geometry")
        vertices = len(records(first(geometry, "vertexbuffer"), "vertex")) if geometry else 0
        subs.append({
            "material": sub.get("@material") if materials else None,
            "usesharedvertices": sub.get("@usesharedvertices", "true").lower(),
            "operationtype": sub.get("@operationtype", "triangle_list"),
            "faces": _faces(sub, vertices),
            "geometry": _geometry(first(sub, "geometry")),
            "boneassignments": _assignments(sub)})
    poses = []
    for p in items(first(data, "poses"), "pose"):
        off = records(p, "poseoffset")
        normal = off["normal"] if off is not None and "normal" in off.dtype.names else None
        poses.append({"target": p.get("@target"), "index": p.get("@index", "0"),
                      "name": p.get("@name", ""),
                      "index_offsets": None if off is None else off["index"],
                      "offset": None if off is None else off["offset"],
                      # Ogre writes normals for every offset once any has one (0 0 0)
                      "normal": None if normal is None else np.nan_to_num(normal)})
    animations = []
    for a in items(first(data, "animations"), "animation"):
        tracks = []
        for t in items(first(a, "tracks"), "track"):
            keys = items(first(t, "keyframes"), "keyframe")
            tracks.append({
                "target": t.get("@target"), "index": t.get("@index", "0"), "type": t.get("@type"),
                "times": np.array([float(k.get("@time", "nan")) for k in keys]),
                "poserefs": [None if records(k, "poseref") is None else
                             np.stack([records(k, "poseref")["poseindex"],
                                       np.nan_to_num(records(k, "poseref")["influence"], nan=1.0)], 1)
                             for k in keys],
                "positions": [None if records(k, "position") is None else records(k, "position")["position"]
                              for k in keys]})
        animations.append({"name": a.get("@name"), "length": float(a.get("@length")),
                           "tracks": tracks})
    names = {int(n["@index"]): n["@name"]
             for n in items(first(data, "submeshnames"), "submeshname")}
    link = first(data, "skeletonlink")
    return {"sharedgeometry": _geometry(shared), "submeshes": subs,
            "boneassignments": _assignments(data), "poses": poses,
            # Ogre keeps a mesh's animations by name, as a skeleton's: it writes them sorted
            "animations": sorted(animations, key=lambda a: a["name"]),
            "submeshnames": names, "skeletonlink": None if link is None else link.get("@name")}


def _quaternions(angle, axis) -> np.ndarray:
    """Axis-angle as unit quaternions with w >= 0 (the converter renormalises the axis and may
    write the opposite angle and axis)."""
    q = quaternions_from_axis_angles(np.nan_to_num(angle), np.nan_to_num(axis))
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    return np.where(q[:, 3:] < 0, -q, q)


def _scale(arr) -> np.ndarray:
    names = arr.dtype.names
    s = arr["scale"] if "scale" in names else np.full((len(arr), 3), np.nan)
    s = np.where(np.isnan(s), 1.0, s)
    if "scale_factor" in names:
        f = arr["scale_factor"]
        s = np.where(np.isnan(f)[:, None], s, f[:, None])
    return s


def skeleton_summary(doc: Document) -> dict:
    data = doc.data
    bones = records(first(data, "bones"), "bone")
    hierarchy = records(first(data, "bonehierarchy"), "boneparent")
    animations = []
    for a in items(first(data, "animations"), "animation"):
        tracks = {}
        for t in items(first(a, "tracks"), "track"):
            k = records(first(t, "keyframes"), "keyframe")
            tracks[t["@bone"]] = {
                "times": k["time"],
                "translate": np.nan_to_num(k["translate"]) if "translate" in k.dtype.names
                else np.zeros((len(k), 3)),
                "rotate": _quaternions(k["rotate_angle"], k["rotate_axis"])
                if "rotate_angle" in k.dtype.names else np.tile([0.0, 0, 0, 1], (len(k), 1)),
                "scale": _scale(k)}
        animations.append({"name": a.get("@name"), "length": float(a.get("@length")),
                           "tracks": dict(sorted(tracks.items()))})
    return {"bones": {"id": bones["id"], "name": bones["name"].tolist(),
                      "position": bones["position"],
                      "rotation": _quaternions(bones["rotation_angle"], bones["rotation_axis"]),
                      "scale": _scale(bones)},
            "hierarchy": sorted(zip(hierarchy["bone"].tolist(), hierarchy["parent"].tolist()))
            if hierarchy is not None else [],
            "animations": sorted(animations, key=lambda a: a["name"])}


def summary(doc: Document, materials: bool = True) -> dict:
    return mesh_summary(doc, materials) if doc.format == "ogre_mesh" else skeleton_summary(doc)


def assert_same(ours, theirs, where="") -> None:
    """Equal structure; strings and ints exact, floats within FLOATS, colours within 8 bits."""
    if isinstance(ours, dict):
        assert isinstance(theirs, dict) and ours.keys() == theirs.keys(), \
            f"{where}: keys {sorted(ours)} != {sorted(theirs) if isinstance(theirs, dict) else theirs}"
        for k in ours:
            assert_same(ours[k], theirs[k], f"{where}/{k}")
    elif isinstance(ours, Colour):
        assert isinstance(theirs, Colour), where
        np.testing.assert_allclose(np.nan_to_num(theirs.values, nan=1),
                                   np.nan_to_num(ours.values, nan=1), atol=1 / 255, err_msg=where)
    elif isinstance(ours, (list, tuple)):
        assert isinstance(theirs, (list, tuple)) and len(ours) == len(theirs), \
            f"{where}: {len(ours)} items != {theirs if theirs is None else len(theirs)}"
        for i, (x, y) in enumerate(zip(ours, theirs)):
            assert_same(x, y, f"{where}/{i}")
    elif isinstance(ours, np.ndarray):
        assert isinstance(theirs, np.ndarray) and ours.shape == theirs.shape, \
            f"{where}: shape {ours.shape} != {getattr(theirs, 'shape', theirs)}"
        if ours.dtype.kind == "f":
            np.testing.assert_allclose(theirs, ours, equal_nan=True, err_msg=where, **FLOATS)
        else:
            np.testing.assert_array_equal(theirs, ours, err_msg=where)
    elif isinstance(ours, float):
        assert theirs == pytest.approx(ours, rel=FLOATS["rtol"], abs=FLOATS["atol"]), where
    else:
        assert ours == theirs, f"{where}: {ours!r} != {theirs!r}"


def check_through_converter(xml: Path, tmp: Path) -> dict:
    """Our file through the converter and back: it re-parses to what we wrote. Returns our
    summary (for the callers' own checks)."""
    ours = api.read(xml)
    fed, clash = (ours, []) if ours.format != "ogre_mesh" else unique_materials(ours)
    if clash:
        # the quirk is real: the converter refuses our file, naming a clashing material
        run = convert(xml, tmp / "refused.mesh")
        log = (tmp / "converter.log").read_text(errors="replace")
        assert run.returncode != 0
        named = re.search(r"Material with the name (.*) already exists", log)
        assert named and named.group(1) in clash, log[-400:]
        xml = tmp / "unique.mesh.xml"
        api.write(fed, xml)
    back = api.read(through_binary(xml, tmp))
    expected = summary(ours, materials=not clash)
    assert_same(expected, summary(back, materials=not clash))
    return expected


# -- (a) corpus files rewritten from their data alone ----------------------------------------------

@pytest.mark.parametrize("path", MESH_FILES + SKELETON_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_canonical_rewrite_survives_the_converter(path, tmp_path):
    doc = api.read(path)
    fresh = Document(doc.format, doc.data)             # no tree: written from the data alone
    out = tmp_path / path.name
    out.write_bytes(api.dumps(fresh))
    check_through_converter(out, tmp_path)


# -- (b) scenes saved as Ogre XML ------------------------------------------------------------------

def _source(rel: str) -> Path:
    path = CORPUS / rel
    if not path.is_file():
        pytest.skip(f"shared corpus file not found at {path}")
    return path


@pytest.mark.parametrize("rel", SCENE_SOURCES)
def test_saved_scenes_survive_the_converter(rel, tmp_path):
    converter()
    scene = api.load(_source(rel))
    out = tmp_path / "saved.mesh.xml"
    api.save(scene, out)
    ours = check_through_converter(out, tmp_path)
    assert len(ours["submeshes"]) == len(scene.meshes)
    if scene.skeletons:
        skeleton = check_through_converter(tmp_path / "saved.skeleton.xml", tmp_path)
        assert len(skeleton["bones"]["name"]) == len(scene.skeletons[0].bones)


# -- the corpus binaries: Ogre's XML writer against our reader -------------------------------------

@pytest.mark.parametrize("path", BINARIES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_converted_corpus_binaries_match_the_xml_beside_them(path, tmp_path):
    out = tmp_path / (path.name + ".xml")
    run = convert(path, out)
    assert run.returncode == 0, run.stdout[-400:]
    ours, theirs = summary(api.read(path.with_name(path.name + ".xml"))), summary(api.read(out))
    if path.name == "fish.mesh":          # assimp's copy of the XML links the skeleton's XML
        assert (ours["skeletonlink"], theirs["skeletonlink"]) == ("fish.skeleton.xml", "fish.skeleton")
        ours["skeletonlink"] = theirs["skeletonlink"]
    assert_same(ours, theirs)


def test_the_converters_faceless_points_and_lines_read_as_drawn(tmp_path):
    """What the converter writes for lines and points has no <faces> (Ogre 1.12 draws their
    vertices in order): a tolerated deviation, read as the same lines."""
    scene = api.load(_source("obj/assimp/testline.obj"))
    out = tmp_path / "lines.mesh.xml"
    api.save(scene, out)
    fed, _ = unique_materials(api.read(out))
    api.write(fed, out)
    back = through_binary(out, tmp_path)
    assert b"<faces" not in back.read_bytes()
    report = modelgram.validate(back)
    assert report.ok and {f.code for f in report.findings} >= {"OGRE_FACES_MISSING"}
    assert not modelgram.validate(back, profile="strict").ok
    ours, theirs = api.load(out).meshes[0], api.load(back).meshes[0]
    assert theirs.primitive == "lines"
    np.testing.assert_allclose(theirs.positions[theirs.faces], ours.positions[ours.faces], **FLOATS)
    [source] = scene.meshes                      # and what was drawn in the obj, line for line
    np.testing.assert_allclose(theirs.positions[theirs.faces],
                               source.positions[np.asarray(source.faces).reshape(-1, 2)], **FLOATS)


# -- found by the oracle: what the writer refuses or changes --------------------------------------

def test_non_finite_values_are_refused_when_writing(tmp_path):
    """NaN is the document's "absent": a NaN position would be written as a vertex without
    one (the converter: "Missing <position> element")."""
    positions = np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]])
    scene = Scene(meshes=[Mesh("m", positions, np.array([[0, 1, 2]]))])
    with pytest.raises(BuildError, match="positions that are not finite"):
        api.save(scene, tmp_path / "nan.mesh.xml")
    assert not (tmp_path / "nan.mesh.xml").exists()
    with pytest.raises(BuildError, match="no meshes"):
        api.save(Scene(), tmp_path / "empty.mesh.xml")


def test_repeated_submesh_names_are_made_unique(tmp_path):
    """Ogre keeps submesh names in a map: the converter drops all but the last of a repeated
    name. Bob's md5 meshes repeat one shader."""
    scene = api.load(_source("md5/katsbits_bob/Bob.md5mesh"))
    names = [m.name for m in scene.meshes]
    assert len(set(names)) < len(names)
    api.save(scene, tmp_path / "bob.mesh.xml")
    back = [m.name for m in api.load(tmp_path / "bob.mesh.xml").meshes]
    assert names[0] == names[5] == "guard1_body.png"
    assert back == names[:5] + ["guard1_body.png.1"]


# -- assimp ---------------------------------------------------------------------------------------

def _assimp_expected(path: Path) -> dict:
    """What assimp reports for a mesh.xml: it gives every face corner its own vertex and
    counts, per mesh, the bones with a weight."""
    scene = api.load(path)
    per_mesh = [(int(np.asarray(m.faces).size), m.num_faces) for m in scene.meshes]
    bones = sum(0 if m.skin is None else len(np.unique(m.skin.joints[m.skin.weights > 0]))
                for m in scene.meshes)
    return {"Meshes": len(scene.meshes), "Vertices": sum(v for v, _ in per_mesh),
            "Faces": sum(f for _, f in per_mesh), "Bones": bones, "per_mesh": per_mesh}


def _assimp_report(path: Path) -> dict:
    out = assimp_info(path)
    assert out.returncode == 0, out.stdout[-400:] + out.stderr[-400:]
    counts = assimp_counts(out.stdout)
    return {k: counts[k] for k in ("Meshes", "Vertices", "Faces", "Bones", "per_mesh")}


TRIANGLE_SOURCES = [r for r in SCENE_SOURCES if r not in ("obj/assimp/testline.obj",
                                                          "obj/tinyobjloader/points-prim.obj")]


@pytest.mark.parametrize("rel", TRIANGLE_SOURCES)
def test_assimp_counts_saved_scenes_as_we_do(rel, tmp_path):
    scene = api.load(_source(rel))
    out = tmp_path / "saved.mesh.xml"
    api.save(scene, out)
    assert _assimp_report(out) == _assimp_expected(out)


@pytest.mark.parametrize("path", MESH_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_assimp_counts_canonical_rewrites_as_we_do(path, tmp_path):
    doc = api.read(path)
    out = tmp_path / path.name
    out.write_bytes(api.dumps(Document(doc.format, doc.data)))
    for skeleton in path.parent.glob("*.skeleton.xml"):       # the link resolves beside it
        shutil.copy(skeleton, tmp_path / skeleton.name)
    assert _assimp_report(out) == _assimp_expected(out)


@pytest.mark.parametrize("rel", ["obj/assimp/testline.obj", "obj/tinyobjloader/points-prim.obj"])
def test_assimp_refuses_points_and_lines(rel, tmp_path):
    """assimp 5.2's Ogre importer reads every face as v1 v2 v3 whatever the operationtype, so
    line and point submeshes (faces with v1 v2 or v1 only: valid, the DTD's v2 and v3 are
    optional) fail to import. A limitation of assimp; spec_notes/ogre.md."""
    out = tmp_path / "saved.mesh.xml"
    api.save(api.load(_source(rel)), out)
    assert modelgram.validate(out).ok
    run = assimp_info(out)
    assert run.returncode != 0
    assert "Not found in node 'face' and attribute 'v" in run.stdout + run.stderr


# -- the engine's byte scan (runtime/xml.py _Scan) against its tree read --------------------------

def _both(data: bytes, fmt: str, monkeypatch, alike_min: int = 0):
    from modelgram.runtime import xml
    monkeypatch.setattr(xml, "_SCAN_MIN", 0)        # the samples' runs are short: scan them
    monkeypatch.setattr(xml, "_BULK", 0)            # and read their values in bulk
    monkeypatch.setattr(xml, "_ALIKE_MIN", alike_min)   # 0: by the quotes' positions
    fast = api.parse(data, fmt)
    monkeypatch.setattr(xml, "BYTE_SCAN", False)
    slow = api.parse(data, fmt)
    monkeypatch.setattr(xml, "BYTE_SCAN", True)
    return fast, slow


def _findings(doc):
    return [(f.code, f.path, f.line, f.column) for f in doc.meta["findings"]]


SCAN_VARIANTS = {
    "as written": lambda t: t,
    "attribute order differs in one record": lambda t: t.replace(
        '<position x="1" y="0" z="0" />', '<position z="0" x="1" y="0" />', 1),
    "a comment between records": lambda t: t.replace("\t\t\t<vertex>", "\t\t\t<!-- v -->\n\t\t\t<vertex>", 2),
    "a character reference": lambda t: t.replace('<position x="1"', '<position x="&#49;"', 1),
    "single quotes": lambda t: t.replace('<normal x="0"', "<normal x='0'", 1),
    "not a number": lambda t: t.replace('<texcoord u="1" v="0" />', '<texcoord u="one" v="0" />', 1),
    "one record without a child": lambda t: t.replace('\t\t\t\t<normal x="0" y="0" z="1" />\n', "", 1),
    "an extra attribute in one record": lambda t: t.replace('<face v1="0" v2="1" v3="2" />',
                                                            '<face v1="0" v2="1" v3="2" w="9" />'),
    "whitespace inside tags": lambda t: t.replace('<position x="0" y="0" z="0" />',
                                                  '<position\n x = "0"\ty="0"  z="0"/>'),
    "all on one line": lambda t: re.sub(r"\n\s*", "", t),
    "a second texcoord set in one record": lambda t: t.replace(
        '<texcoord u="0" v="1" />', '<texcoord u="0" v="1" /><texcoord u="5" v="6" />'),
    "two texcoord sets in every record": lambda t: re.sub(r"(<texcoord [^>]*/>)", r"\1\1", t),
    "text with quotes in a record": lambda t: t.replace('<face v1="0" v2="1" v3="2" />',
                                                        '<face v1="0" v2="1" v3="2">v1"5"</face>'),
    "an exponent": lambda t: t.replace('<position x="1" y="1"', '<position x="1e0" y="1.5E-3"', 1),
    "inf and nan": lambda t: t.replace('<normal x="0" y="0" z="1" />',
                                       '<normal x="inf" y="-nan" z="1" />', 1),
    "an integer with a point": lambda t: t.replace('<face v1="0" v2="2"', '<face v1="0.0" v2="2"'),
    "an integer with an exponent": lambda t: t.replace('<face v1="0" v2="2"', '<face v1="0e0" v2="2"'),
    "a signed integer": lambda t: t.replace('<face v1="0" v2="2"', '<face v1="+0" v2="-2"'),
    "a value with blanks": lambda t: t.replace('<texcoord u="1" v="1" />', '<texcoord u=" 1 " v="1" />'),
    "two numbers in a value": lambda t: t.replace('<texcoord u="1" v="1" />', '<texcoord u="1 2" v="1" />'),
    "an empty value": lambda t: t.replace('<texcoord u="1" v="1" />', '<texcoord u="" v="1" />'),
    "a long number": lambda t: t.replace('<position x="1" y="1"', '<position x="1.00000000000000000001" y="1"'),
    "one record indented otherwise": lambda t: t.replace("\t\t\t\t<normal", "  <normal", 1),
    "records apart": lambda t: t.replace("\t\t\t</vertex>\n\t\t\t<vertex>", "</vertex>\n\n<vertex>", 1),
}


@pytest.mark.parametrize("quick", ["numbers", "regex"])
@pytest.mark.parametrize("variant", SCAN_VARIANTS)
def test_byte_scan_reads_what_the_tree_reads(variant, quick, monkeypatch):
    """The same document and findings with the scan as without; the variants break the
    regularity it relies on in one place each. Runs alike are read by the quotes' positions
    (numbers) or, shorter ones, by the first record's regex."""
    from modelgram.runtime import xml
    text = SCAN_VARIANTS[variant](MESH)
    alike, scan = [], xml._alike
    monkeypatch.setattr(xml, "_alike", lambda *a: alike.append(scan(*a)) or alike[-1])
    fast, slow = _both(text.encode(), "ogre_mesh", monkeypatch,
                       alike_min=0 if quick == "numbers" else 10**9)
    assert fast == slow and _findings(fast) == _findings(slow)
    if variant == "as written" and quick == "numbers":          # the runs alike (all but the bone assignments, one
        declined = [c is None for c in alike]    # of which has no weight) read the quick way
        assert len(alike) >= 4 and sum(declined) == 1


@pytest.mark.parametrize("path", MESH_FILES + SKELETON_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_byte_scan_reads_the_corpus_as_the_tree(path, monkeypatch):
    fmt = "ogre_mesh" if path.name.endswith(".mesh.xml") else "ogre_skeleton"
    fast, slow = _both(path.read_bytes(), fmt, monkeypatch)
    assert fast == slow and _findings(fast) == _findings(slow)


def _few_and_xpath(data: bytes, fmt: str, monkeypatch):
    """The document read with a parent's few children listed in Python, and by XPath."""
    from modelgram.runtime import xml
    monkeypatch.setattr(xml, "BYTE_SCAN", False)
    monkeypatch.setattr(xml, "_FEW", 10**9)
    few = api.parse(data, fmt)
    monkeypatch.setattr(xml, "_FEW", -1)
    return few, api.parse(data, fmt)


@pytest.mark.parametrize("variant", SCAN_VARIANTS)
def test_a_few_children_read_as_their_xpaths_do(variant, monkeypatch):
    few, xpath = _few_and_xpath(SCAN_VARIANTS[variant](MESH).encode(), "ogre_mesh", monkeypatch)
    assert few == xpath and _findings(few) == _findings(xpath)


@pytest.mark.parametrize("path", MESH_FILES + SKELETON_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_a_few_children_read_the_corpus_as_xpaths_do(path, monkeypatch):
    fmt = "ogre_mesh" if path.name.endswith(".mesh.xml") else "ogre_skeleton"
    few, xpath = _few_and_xpath(path.read_bytes(), fmt, monkeypatch)
    assert same_value(few.data, xpath.data) and _findings(few) == _findings(xpath)


# -- reading for a scene (runtime/xml.py parse_for_scene: runs cut out before the parse) --------

def _for_scene(data: bytes, fmt: str, monkeypatch):
    """The scene read and the document read of `data`, and whether runs were cut (the
    samples' runs are short: every run of two records or more is a candidate; the values
    are read in several chunks)."""
    from modelgram.runtime import registry, xml
    monkeypatch.setattr(xml, "_CUT_MIN", 2)
    monkeypatch.setattr(xml, "_CHUNK", 4096 if len(data) > 1 << 16 else 64)   # several reads
    spec = registry.get(fmt)
    cut = xml._read_cut(spec.grammar, data, fmt) is not None
    return spec.parse(data, scene_only=True), api.parse(data, fmt), cut


CUT_VARIANTS = {
    **SCAN_VARIANTS,
    "a run in a comment": lambda t: t.replace("<submeshes>", "<!--" + t[t.index("\t\t\t<vertex>"):
                                              t.index("\t\t</vertexbuffer>")] + "-->\n<submeshes>"),
    "a run in CDATA": lambda t: t.replace("\t<submeshes>", "<![CDATA[" + t[t.index("\t\t\t<face "):
                                          t.index("\t\t\t</faces>")] + "]]>\n\t<submeshes>"),
    "records under another parent": lambda t: t.replace("\t\t\t<vertex>", "\t\t\t<extra><vertex>", 1)
    .replace("\t\t</vertexbuffer>", "\t\t</extra></vertexbuffer>"),
    "a processing instruction in a run": lambda t: t.replace("\t\t\t\t<face v1=\"0\" v2=\"2\"",
                                                             "<?modelgram-cut 0?><face v1=\"0\" v2=\"2\""),
    "a DOCTYPE": lambda t: t.replace("<mesh>", "<!DOCTYPE mesh>\n<mesh>"),
    "a DOCTYPE after a comment": lambda t: t.replace(
        "<mesh>", "<!-- <mesh> -->\n<!DOCTYPE mesh [<!ENTITY e 'x'>]>\n<mesh>"),
    "nested records of one name": lambda t: t.replace("<texcoord u=\"0\" v=\"0\" />",
                                                      "<vertex><texcoord u=\"0\" v=\"0\" /></vertex>"),
}


@pytest.mark.parametrize("variant", CUT_VARIANTS)
def test_a_scene_read_gives_the_documents_data(variant, monkeypatch):
    """What `load` reads (runs cut out of the bytes, no tree kept) is the document's data
    and findings, whatever breaks the runs; the file as written is read by the cut."""
    text = CUT_VARIANTS[variant](MESH)
    scene, full, cut = _for_scene(text.encode(), "ogre_mesh", monkeypatch)
    assert same_value(scene.data, full.data)
    assert _findings(scene) == _findings(full)
    assert "tree" not in scene.meta and scene.meta["scene_only"]
    if variant in ("as written", "an exponent", "all on one line"):
        assert cut


@pytest.mark.parametrize("path", MESH_FILES + SKELETON_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_a_scene_read_gives_the_corpus_documents_data(path, monkeypatch):
    fmt = "ogre_mesh" if path.name.endswith(".mesh.xml") else "ogre_skeleton"
    scene, full, cut = _for_scene(path.read_bytes(), fmt, monkeypatch)
    assert same_value(scene.data, full.data) and _findings(scene) == _findings(full)
    assert cut or fmt == "ogre_skeleton"


def test_a_scene_read_keeps_the_files_error_and_position(monkeypatch):
    """A malformed file read for a scene fails as its document read does: the same message
    at the same line and column, though the runs before the error were cut."""
    text = MESH.replace('<face v1="0" v2="2" v3="3" />', '<face v1="0" v2="2" v3="3" >')
    with pytest.raises(ModelgramError) as full:
        api.parse(text.encode(), "ogre_mesh")
    from modelgram.runtime import registry, xml
    monkeypatch.setattr(xml, "_CUT_MIN", 2)
    with pytest.raises(ModelgramError) as scene:
        registry.get("ogre_mesh").parse(text.encode(), scene_only=True)
    assert str(scene.value) == str(full.value) and full.value.line


# -- the writer's whole-run rendering (runtime/xml.py _Writer.render_run) against record by record

def _edit_every_value(data):
    """Every record array's float columns moved (absent ones stay absent) and its integer
    columns' rows reversed (an absent attribute moves to other records: an attribute added and
    one dropped, which whole-run rendering declines)."""
    if isinstance(data, dict):
        for value in data.values():
            _edit_every_value(value)
    elif isinstance(data, list):
        for value in data:
            _edit_every_value(value)
    elif isinstance(data, np.ndarray) and data.dtype.names:
        for name in data.dtype.names:
            column = data[name]
            if column.dtype.kind == "f":
                column *= -2.0
                column += 0.125
            elif column.dtype.kind == "i":
                column[:] = column[::-1].copy()


def _written_both_ways(doc, monkeypatch):
    from modelgram.runtime import xml
    taken = []
    render = xml._Writer.render_run

    def counted(self, *args):
        taken.append(render(self, *args))
        return taken[-1]
    monkeypatch.setattr(xml._Writer, "render_run", counted)
    monkeypatch.setattr(xml, "_RUN_MIN", 0)
    whole = api.dumps(doc)
    monkeypatch.setattr(xml, "_RUN_MIN", 10**9)
    one_by_one = api.dumps(doc)
    return whole, one_by_one, taken


@pytest.mark.parametrize("path", MESH_FILES + SKELETON_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_from_scratch_runs_rendered_as_text_write_what_elements_write(path, monkeypatch):
    """A corpus document written from scratch (its data alone): the runs rendered as text at
    once give the bytes their records made one by one give."""
    from modelgram.runtime import xml
    doc = api.read(path)
    fresh = Document(doc.format, doc.data)
    rendered, render = [], xml._Writer._render_run
    monkeypatch.setattr(xml._Writer, "_render_run",
                        lambda *a: rendered.append(render(*a)) or rendered[-1])
    whole = api.dumps(fresh)
    monkeypatch.setattr(xml, "RENDER_RUNS", False)
    assert whole == api.dumps(fresh)
    if path.name == "facial.mesh.xml":         # its vertices, faces and pose offsets
        assert sum(rendered) >= 20


@pytest.mark.parametrize("variant", SCAN_VARIANTS)
def test_runs_rendered_whole_write_what_records_one_by_one_write(variant, monkeypatch):
    """Whole-run rendering finds each changed value by the run's quotes: on every regularity
    the scan relies on, broken in one place each, the bytes equal the record-by-record edit's
    (or the run is declined), and they read back as the edited document."""
    from modelgram.runtime import xml
    monkeypatch.setattr(xml, "_SCAN_MIN", 0)        # the sample's runs are short: scan them
    doc = api.parse(SCAN_VARIANTS[variant](MESH).encode(), "ogre_mesh")
    _edit_every_value(doc.data)
    whole, one_by_one, taken = _written_both_ways(doc, monkeypatch)
    assert whole == one_by_one
    assert api.parse(whole, "ogre_mesh") == doc
    if variant == "as written":
        assert True in taken


@pytest.mark.parametrize("path", MESH_FILES + SKELETON_FILES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_corpus_runs_rendered_whole_write_what_records_one_by_one_write(path, monkeypatch):
    fmt = "ogre_mesh" if path.name.endswith(".mesh.xml") else "ogre_skeleton"
    doc = api.parse(path.read_bytes(), fmt)
    _edit_every_value(doc.data)
    whole, one_by_one, taken = _written_both_ways(doc, monkeypatch)
    assert whole == one_by_one
    assert api.parse(whole, fmt) == doc


def test_a_structural_edit_beside_edited_runs_goes_through_the_tree(monkeypatch):
    """Runs rendered whole by the first (dry) pass are dropped when another edit adds a record:
    the second pass edits a copy of the tree and serialises it."""
    from modelgram.runtime import xml
    monkeypatch.setattr(xml, "_RUN_MIN", 0)
    path = next(p for p in MESH_FILES if p.name == "facial.mesh.xml")
    doc = api.parse(path.read_bytes(), "ogre_mesh")
    _edit_every_value(doc.data)
    faces = doc["submeshes"][0]["submesh"][0]["faces"][0]
    faces["face"] = np.concatenate([faces["face"], faces["face"][:1]])
    out = api.dumps(doc)
    again = api.parse(out, "ogre_mesh")
    assert again["submeshes"][0]["submesh"][0]["faces"][0]["@count"] == str(len(faces["face"]))
    del faces["@count"], again["submeshes"][0]["submesh"][0]["faces"][0]["@count"]
    assert again == doc


# -- a vertexbuffer's declarations against what its vertices hold (OGRE_VERTEX_*) -----------------

def _vertexbuffer_variants():
    declare = lambda extra: MESH.replace('texture_coords="1"', f'texture_coords="1" {extra}')  # noqa: E731
    return {
        "as written": (MESH, []),
        "a vertex without position": (MESH.replace('\t\t\t\t<position x="1" y="1" z="0" />\n', "", 1),
                                      [("OGRE_VERTEX_MISSING", 15)]),
        "a vertex without normal": (MESH.replace('\t\t\t\t<normal x="0" y="0" z="1" />\n', "", 1),
                                    [("OGRE_VERTEX_MISSING", 5)]),
        "a texcoord without v": (MESH.replace('<texcoord u="1" v="0" />', '<texcoord u="1" />', 1),
                                 [("OGRE_VERTEX_MISSING", 10)]),
        "two texcoord sets declared, one given": (
            MESH.replace('texture_coords="1"', 'texture_coords="2"'), [("OGRE_VERTEX_MISSING", 5)]),
        "float3 texcoords given as u v": (declare('texture_coord_dimensions_0="float3"'),
                                          [("OGRE_VERTEX_MISSING", 5)]),
        "normals not declared": (MESH.replace(' normals="true"', ""), [("OGRE_VERTEX_UNDECLARED", 5)]),
        "texcoords not declared": (MESH.replace(' texture_coords="1"', ""),
                                   [("OGRE_VERTEX_UNDECLARED", 5)]),
        "1-d texcoords given as u v": (declare('texture_coord_dimensions_0="1"'),
                                       [("OGRE_VERTEX_UNDECLARED", 5)]),
    }


@pytest.mark.parametrize("variant", list(_vertexbuffer_variants()))
def test_vertexbuffer_declarations_as_the_converter_reads_them(variant, tmp_path):
    """Our findings at the first vertex concerned, and the converter's verdict: it stops at a
    declared child or component a vertex lacks (our errors), converts with the undeclared ones
    dropped (our warnings)."""
    text, expected = _vertexbuffer_variants()[variant]
    report = modelgram.validate(text.encode(), format="ogre_mesh")
    found = [(f.code, f.line) for f in report.findings if f.code.startswith("OGRE_VERTEX_")]
    assert found == expected
    source = tmp_path / "variant.mesh.xml"
    source.write_text(text)
    run = convert(source, tmp_path / "variant.mesh")
    refused = any(code == "OGRE_VERTEX_MISSING" for code, _ in expected)
    assert (run.returncode != 0) == refused, run.stdout[-400:]
