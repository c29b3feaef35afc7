"""The FBX scene read (schemas/fbx/scene.py): geometry layers by mapping and reference,
polygons kept, material slots, the Model hierarchy and its transforms, GlobalSettings; every
corpus file gives a scene or modelgram's own error; differential checks against ufbx (PyPI, in
a child process: its bindings crash on free and on exit) and `assimp info`. Every difference
is named below, and in spec_notes/fbx.md ("The scene")."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest

import modelgram
from modelgram.runtime.errors import ModelgramError

from fbx_corpus import ALL, rel
from peers import assimp_counts, assimp_info, ufbx_child

SMALL = """; FBX 7.4.0 project file
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
}
GlobalSettings:  {
	Version: 1000
	Properties70:  {
		P: "UpAxis", "int", "Integer", "",2
		P: "UnitScaleFactor", "double", "Number", "",2.54
	}
}
Objects:  {
	Geometry: 10, "Geometry::g", "Mesh" {
		Vertices: *15 {
			a: 0,0,0,1,0,0,1,1,0,0,1,0,2,0,0
		}
		PolygonVertexIndex: *7 {
			a: 0,1,2,-4,1,4,-3
		}
		LayerElementNormal: 0 {
			MappingInformationType: "ByPolygon"
			ReferenceInformationType: "Direct"
			Normals: *6 {
				a: 0,0,1,0,0,-1
			}
		}
		LayerElementUV: 0 {
			MappingInformationType: "ByPolygonVertex"
			ReferenceInformationType: "IndexToDirect"
			UV: *4 {
				a: 0,0,1,1
			}
			UVIndex: *7 {
				a: 0,1,1,0,0,1,1
			}
		}
		LayerElementColor: 0 {
			MappingInformationType: "ByVertice"
			ReferenceInformationType: "Direct"
			Colors: *20 {
				a: 1,0,0,1,0,1,0,1,0,0,1,1,1,1,1,1,0,0,0,1
			}
		}
		LayerElementMaterial: 0 {
			MappingInformationType: "ByPolygon"
			ReferenceInformationType: "IndexToDirect"
			Materials: *2 {
				a: 0,1
			}
		}
	}
	Model: 20, "Model::parent", "Null" {
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",1,2,3
		}
	}
	Model: 21, "Model::child", "Mesh" {
		Properties70:  {
			P: "Lcl Rotation", "Lcl Rotation", "", "A",90,0,0
			P: "Lcl Scaling", "Lcl Scaling", "", "A",2,2,2
		}
	}
	Material: 30, "Material::red", "" {
		ShadingModel: "lambert"
		Properties70:  {
			P: "DiffuseColor", "Color", "", "A",1,0,0
		}
	}
	Material: 31, "Material::blue", "" {
		ShadingModel: "lambert"
		Properties70:  {
			P: "DiffuseColor", "Color", "", "A",0,0,1
			P: "Opacity", "double", "Number", "",0.5
		}
	}
}
Connections:  {
	C: "OO",20,0
	C: "OO",21,20
	C: "OO",10,21
	C: "OO",30,21
	C: "OO",31,21
}
"""


def load_text(tmp_path, text: str):
    path = tmp_path / "m.fbx"
    path.write_text(text)
    return modelgram.load(path)


def test_layers_mappings_slots_and_hierarchy(tmp_path):
    scene = load_text(tmp_path, SMALL)
    assert scene.metadata["fbx_UpAxis"] == 2 and scene.metadata["fbx_UnitScaleFactor"] == 2.54
    quad, tri = scene.meshes                       # split by LayerElementMaterial (ByPolygon)
    assert quad.primitive == "polygons" and quad.face_sizes.tolist() == [4]
    assert quad.positions[quad.faces].tolist() == [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    assert quad.normals.tolist() == [[0, 0, 1]] * 4                    # ByPolygon, Direct
    assert quad.texcoords[0].tolist() == [[0, 0], [1, 1], [1, 1], [0, 0]]   # IndexToDirect
    assert quad.colors[0][:, 0].tolist() == [1, 0, 0, 1]               # ByVertice
    assert tri.primitive == "triangles"
    assert tri.positions[tri.faces[0]].tolist() == [[1, 0, 0], [2, 0, 0], [1, 1, 0]]
    assert tri.normals.tolist() == [[0, 0, -1]] * 3
    assert [m.material for m in scene.meshes] == [0, 1]
    red, blue = scene.materials
    assert red.diffuse == (1, 0, 0, 1) and blue.diffuse == (0, 0, 1, 0.5) and blue.opacity == 0.5
    parent, child = scene.nodes
    assert (parent.parent, child.parent, child.meshes) == (-1, 0, [0, 1])
    assert parent.transform[:3, 3].tolist() == [1, 2, 3]
    # Lcl Rotation 90 degrees about X, scaled by 2: y goes to z
    assert np.allclose(child.transform[:3, :3], [[2, 0, 0], [0, 0, -2], [0, 2, 0]])


def test_pivots_and_pre_rotation(tmp_path):
    text = SMALL.replace('P: "Lcl Translation", "Lcl Translation", "", "A",1,2,3',
                         'P: "RotationPivot", "Vector3D", "Vector", "",1,0,0\n'
                         '\t\t\tP: "PreRotation", "Vector3D", "Vector", "",0,0,90\n'
                         '\t\t\tP: "Lcl Rotation", "Lcl Rotation", "", "A",0,0,90')
    parent = load_text(tmp_path, text).nodes[0]
    # about the pivot (1, 0, 0) by 180 degrees: the origin goes to (2, 0, 0)
    assert np.allclose(parent.transform @ [0, 0, 0, 1], [2, 0, 0, 1])


@pytest.mark.parametrize("mapping,reference,expect", [
    ("AllSame", "Direct", [[0, 0, 1]] * 7),
    ("ByVertice", "Direct", [[0, 0, 1], [0, 0, -1], [0, 0, 1], [0, 0, -1], [0, 0, -1],
                             [0, 0, 1], [0, 0, 1]]),
])
def test_normal_mappings(tmp_path, mapping, reference, expect):
    text = SMALL.replace('"ByPolygon"\n\t\t\tReferenceInformationType: "Direct"\n\t\t\tNormals: *6 '
                         '{\n\t\t\t\ta: 0,0,1,0,0,-1',
                         f'"{mapping}"\n\t\t\tReferenceInformationType: "{reference}"\n\t\t\t'
                         'Normals: *15 {\n\t\t\t\ta: 0,0,1,0,0,-1,0,0,1,0,0,-1,0,0,1')
    text = text.replace("a: 0,1\n", "a: 0\n").replace('"ByPolygon"\n\t\t\tReferenceInformationType:'
                                                     ' "IndexToDirect"\n\t\t\tMaterials',
                                                     '"AllSame"\n\t\t\tReferenceInformationType:'
                                                     ' "IndexToDirect"\n\t\t\tMaterials')
    mesh, = load_text(tmp_path, text).meshes
    sizes, flat = mesh.corners()
    assert sizes.tolist() == [4, 3]
    assert mesh.normals[flat].tolist() == expect


def test_bad_indices_are_modelgram_errors_or_dropped_layers(tmp_path):
    with pytest.raises(ModelgramError, match="PolygonVertexIndex"):
        load_text(tmp_path, SMALL.replace("a: 0,1,2,-4,1,4,-3", "a: 0,1,2,-4,1,9,-3"))
    scene = load_text(tmp_path, SMALL.replace("a: 0,1,1,0,0,1,1", "a: 0,1,1,0,0,1,7"))
    assert not scene.meshes[0].texcoords
    assert any("LayerElementUV" in u for u in scene.metadata["unread"])


def test_versions_agree_on_the_maya_cube():
    by_name = {p.name: p for p in ALL}
    names = [n for n in ("maya_cube_6100_ascii.fbx", "maya_cube_6100_binary.fbx",
                         "maya_cube_7100_ascii.fbx", "maya_cube_7400_binary.fbx",
                         "maya_cube_7500_ascii.fbx", "maya_cube_big_endian_7500_binary.fbx")
             if n in by_name]
    if len(names) < 2:
        pytest.skip("maya cube files missing")
    scenes = [modelgram.load(by_name[n]) for n in names]
    first = scenes[0].meshes[0]
    for s in scenes[1:]:
        m = s.meshes[0]
        assert m.faces.tolist() == first.faces.tolist()
        assert np.array_equal(m.positions, first.positions)
        assert np.array_equal(m.normals, first.normals)
        assert [t.tolist() for t in m.texcoords] == [t.tolist() for t in first.texcoords]


# -- every corpus file ------------------------------------------------------------------------

REFUSED = {   # the node layer refuses these (tests/test_fbx.py, test_fbx_ascii.py)
    "transparentTest.fbx", "synthetic_node_depth_fail_7400_binary.fbx",
    "synthetic_truncated_quot_fail_7500_ascii.fbx"}


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_corpus_file_gives_a_scene_or_our_error(path):
    try:
        scene = modelgram.load(path)
    except ModelgramError:
        assert path.name in REFUSED
        return
    assert path.name not in REFUSED
    for mesh in scene.meshes:
        sizes, flat = mesh.corners()
        assert int(sizes.sum()) == len(flat)
        assert not len(flat) or int(flat.max()) < mesh.num_vertices
        assert mesh.material is None or 0 <= mesh.material < len(scene.materials)
    for node in scene.nodes:
        assert -1 <= node.parent < len(scene.nodes)
        assert all(0 <= m < len(scene.meshes) for m in node.meshes)


# -- differential: ufbx -----------------------------------------------------------------------

UFBX_SCRIPT = r"""
import json, os, sys
import ufbx
out, keep = {}, []


def keep_all(items):
    items = list(items)
    keep.append(items)
    return items


def read(path):
    try:
        return ufbx.load_file(path)
    except Exception:
        return None


for path in sys.argv[1:]:
    scene = out[path] = read(path)
    if scene is None:
        continue
    keep.append(scene)            # never freed: its bindings crash on free and on exit
    meshes = list(scene.meshes); keep.append(meshes)
    corners = []              # per mesh, per corner: positions, normals, UVs, ...
    for mesh in meshes:
        layers = []
        for attribute, width in (("vertex_position", 3), ("vertex_normal", 3),
                                 ("vertex_uv", 2), ("vertex_color", 4),
                                 ("vertex_tangent", 3), ("vertex_bitangent", 3)):
            a = getattr(mesh, attribute); keep.append(a)
            if not a.exists or (attribute == "vertex_normal" and mesh.generated_normals):
                layers.append(None)
                continue
            values = list(a.values); indices = list(a.indices); keep.append((values, indices))
            axes = "xyzw"[:width]
            layers.append([[getattr(values[i], c) for c in axes] for i in indices])
        corners.append(layers)
    morphs, bound = [], []        # per mesh: [channel, offset at each corner] of its channels
    for mesh in meshes:
        indices = list(mesh.vertex_position.indices); keep.append(indices)
        found = []
        for deformer in keep_all(mesh.blend_deformers):
            for channel in keep_all(deformer.channels):
                shape = channel.target_shape; keep.append(shape)
                if shape is None:
                    continue
                full = [[0.0, 0.0, 0.0] for _ in range(mesh.num_vertices)]
                for v, o in zip(keep_all(shape.offset_vertices), keep_all(shape.position_offsets)):
                    full[v] = [o.x, o.y, o.z]
                found.append([channel.name, [full[i] for i in indices]])
        morphs.append(found)
        found = []                # [bone, its weight at each corner] of each cluster
        for deformer in keep_all(mesh.skin_deformers):
            for cluster in keep_all(deformer.clusters):
                bone = cluster.bone_node; keep.append(bone)
                full = [0.0] * mesh.num_vertices
                for v, w in zip(keep_all(cluster.vertices), keep_all(cluster.weights)):
                    full[v] += w
                b = cluster.bind_to_world; keep.append(b)
                found.append([bone.name if bone else "", [full[i] for i in indices],
                              [[c.x, c.y, c.z] for c in (b.c0, b.c1, b.c2, b.c3)]])
        bound.append(found)
    nodes = [n for n in scene.nodes if not n.is_root]; keep.append(nodes)
    matrices = []
    for n in nodes:
        m = n.node_to_parent; g = n.geometry_to_node; keep.append((m, g))
        matrices.append([n.name, [[c.x, c.y, c.z] for c in (m.c0, m.c1, m.c2, m.c3)],
                         [[c.x, c.y, c.z] for c in (g.c0, g.c1, g.c2, g.c3)]])
    materials = list(scene.materials); keep.append(materials)
    colours = []
    for m in materials:
        c, f = m.fbx.diffuse_color, m.fbx.diffuse_factor; keep.append((c, f))
        v = c.value_vec4; keep.append(v)
        colours.append([m.name, [v.x, v.y, v.z] if c.has_value else None,
                        f.value_vec4.x if f.has_value else None])
    out[path] = {"meshes": len(meshes), "faces": [m.num_faces for m in meshes],
                 "corners": [m.num_indices for m in meshes], "values": corners,
                 "morphs": morphs, "skins": bound,
                 "nodes": matrices, "materials": colours,
                 "lights": [[l.type.name.lower(), [l.color.x, l.color.y, l.color.z], l.intensity]
                            for l in keep_all(scene.lights)],
                 "cameras": [[c.projection_mode.name.lower(), c.near_plane, c.far_plane]
                             for c in keep_all(scene.cameras)]}
print(json.dumps(out), flush=True)
os._exit(0)
"""

# ufbx refuses them, we read them: a version it does not take (2000), and the 5800 file whose
# name says it should fail (ufbx's legacy parser wants child names quoted; ours reads bare words)
UFBX_REFUSES = {"synthetic_unsupported_cube_fail_2000_binary.fbx",
                "synthetic_legacy_unquoted_child_fail_5800_ascii.fbx"}
# two Geometry and two Model objects share ids: ufbx keeps both, we keep the first of each id
# (which one a connection names is undecidable; semantic validation is to report it)
UFBX_MESHES = {"synthetic_duplicate_id_7700_ascii.fbx": (1, [6], [24])}


@pytest.fixture(scope="module")
def ufbx_read() -> dict:
    return ufbx_child(UFBX_SCRIPT, ALL)


def per_geometry(scene) -> tuple[int, list, list]:
    """(geometries, faces of each, corners of each): ufbx keeps a geometry as one mesh; we
    split one by material slot."""
    faces, corners = defaultdict(int), defaultdict(int)
    for m in scene.meshes:
        faces[m.metadata["fbx_id"]] += m.num_faces
        corners[m.metadata["fbx_id"]] += len(m.corners()[1])
    return len(faces), list(faces.values()), list(corners.values())


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_meshes_agree_with_ufbx(path, ufbx_read):
    theirs = ufbx_read[str(path)]
    if theirs is None:
        assert path.name in REFUSED | UFBX_REFUSES
        return
    scene = modelgram.load(path)
    mine = per_geometry(scene)
    if path.name in UFBX_MESHES:
        assert mine == UFBX_MESHES[path.name]
        return
    assert mine == (theirs["meshes"], theirs["faces"], theirs["corners"])
    # every mesh's corner positions, normals, first UV and colour sets, tangents and
    # binormals, in the file's corner order.
    # Our scene keeps float32 (the scene model's type), ufbx doubles: compared at float32,
    # within 1e-6; NaN for NaN (synthetic_cube_nan). A geometry we split by material is
    # compared as sets of values.
    geometries = list(dict.fromkeys(m.metadata["fbx_id"] for m in scene.meshes))
    for geometry, values in zip(geometries, theirs["values"]):
        parts = [m for m in scene.meshes if m.metadata["fbx_id"] == geometry]
        for ours_of, expect in zip((lambda m: m.positions, lambda m: m.normals,
                                    lambda m: m.texcoords[0] if m.texcoords else None,
                                    lambda m: m.colors[0] if m.colors else None,
                                    lambda m: m.tangents, lambda m: m.bitangents), values):
            if expect is None:
                continue
            assert all(ours_of(m) is not None for m in parts)
            got = np.concatenate([ours_of(m)[m.corners()[1]] for m in parts])
            if not len(got):            # a geometry without faces (Blender's curves)
                assert not expect
                continue
            expect = np.array(expect, np.float64).reshape(len(got), -1).astype(np.float32)
            if len(parts) > 1:
                got, expect = (np.unique(a, axis=0) for a in (got, expect))
            assert np.allclose(got, expect, atol=1e-6, rtol=0, equal_nan=True), parts[0].name


def geometry_parts(path, ufbx_read, key: str):
    """(our scene, [(the meshes of each geometry, ufbx's `key` of its mesh)]); (None, []) where
    ufbx does not read the file."""
    theirs = ufbx_read[str(path)]
    if theirs is None:
        return None, []
    scene = modelgram.load(path)
    geometries = list(dict.fromkeys(m.metadata["fbx_id"] for m in scene.meshes))
    return scene, [([m for m in scene.meshes if m.metadata["fbx_id"] == g], value)
                   for g, value in zip(geometries, theirs[key])]


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_blend_shapes_agree_with_ufbx(path, ufbx_read):
    """Every mesh's blend shape channels are its morph targets (relative), by channel name
    in order, the offsets at every corner equal to ufbx's at float32 within 1e-6."""
    for parts, channels in geometry_parts(path, ufbx_read, "morphs")[1]:
        for part in parts:
            assert [t.name for t in part.morph_targets] == [name for name, _ in channels]
            assert all(t.relative for t in part.morph_targets)
        for i, (name, offsets) in enumerate(channels):
            got = np.concatenate([m.morph_targets[i].positions[m.corners()[1]] for m in parts])
            expect = np.array(offsets, np.float64).reshape(-1, 3).astype(np.float32)
            if len(parts) > 1:
                got, expect = (np.unique(a, axis=0) for a in (got, expect))
            assert np.allclose(got, expect, atol=1e-6, rtol=0), name


# -- differential: assimp ---------------------------------------------------------------------

# assimp refuses what its FBX importer does not take: versions before 7100 ("FBX-DOM
# unsupported, old format version"), the big-endian file (it reads the record heads as
# little-endian: "FBX-Tokenize (offset 0x23) block offset is out of range"), and what our
# node layer refuses
ASSIMP_REFUSES = {"blender_279_default_6100_ascii.fbx", "max2009_cube_anim_5800_ascii.fbx",
                  "max2009_cube_anim_6100_binary.fbx", "max7_cube_5000_binary.fbx",
                  "maya_cube_6100_ascii.fbx", "maya_cube_6100_binary.fbx",
                  "maya_cube_big_endian_7500_binary.fbx", "synthetic_cube_nan_6100_ascii.fbx",
                  "synthetic_legacy_unquoted_child_fail_5800_ascii.fbx",
                  "synthetic_unsupported_cube_fail_2000_binary.fbx"}


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_mesh_and_face_counts_agree_with_assimp(path):
    theirs = assimp_counts(assimp_info(path).stdout)
    if path.name in REFUSED | ASSIMP_REFUSES:
        assert theirs.get("Meshes", 0) == 0
        return
    scene = modelgram.load(path)
    # assimp splits by material slot as we do, but drops meshes without faces (Blender's
    # faceless curve geometries: blender_292_circle, a tree in blender_293_barbarian)
    meshes = [m for m in scene.meshes if m.num_faces]
    assert theirs["Meshes"] == len(meshes)
    assert theirs["Faces"] == sum(m.num_faces for m in meshes)


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_node_transforms_agree_with_ufbx(path, ufbx_read):
    """Every ufbx node (a Model) is one of ours by name, with ufbx's node_to_parent as its
    transform (within 1e-5 of the matrix's size), and ufbx's geometry_to_node as the transform
    of the helper node holding its meshes (GeometricTranslation / Rotation / Scaling)."""
    theirs = ufbx_read[str(path)]
    if theirs is None:
        return
    scene = modelgram.load(path)
    helpers = {n.parent: n for n in scene.nodes if n.metadata.get("fbx_geometric_transform")}
    ours = defaultdict(list)
    for i, n in enumerate(scene.nodes):
        if not n.metadata.get("fbx_geometric_transform"):
            ours[n.name].append(i)
    # synthetic_duplicate_id: we keep the first object of each duplicated id (pCube2 and
    # pointLight2 share ids with pCube1 and pointLight1)
    missing = {"synthetic_duplicate_id_7700_ascii.fbx": {"pCube2", "pointLight2"}}.get(
        path.name, set())
    assert sum(map(len, ours.values())) == len(theirs["nodes"]) - len(missing)
    for name, to_parent, geometry in theirs["nodes"]:
        if name in missing:
            assert name not in ours
            continue
        if len(ours[name]) != 1:       # names repeat: not told apart by name
            continue
        index = ours[name][0]
        expect = np.array(to_parent).T
        assert np.allclose(scene.nodes[index].transform[:3], expect,
                           atol=1e-5 * max(1.0, np.abs(expect).max()), rtol=0), name
        helper = helpers[index].transform[:3] if index in helpers else np.eye(4)[:3]
        assert np.allclose(helper, np.array(geometry).T, atol=1e-6), name


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_materials_agree_with_ufbx(path, ufbx_read):
    """ufbx's materials are ours, in order, by name; our diffuse colour is its DiffuseColor
    times DiffuseFactor (where it has them)."""
    theirs = ufbx_read[str(path)]
    if theirs is None:
        return
    scene = modelgram.load(path)
    names = [name for name, _, _ in theirs["materials"]]
    if path.name == "synthetic_duplicate_id_7700_ascii.fbx":    # lambert2 repeats an id
        names.remove("lambert2")
    assert [m.name for m in scene.materials] == names
    for mine, (name, colour, factor) in zip(scene.materials, [m for m in theirs["materials"]
                                                              if m[0] in names]):
        if colour is None:
            continue
        expect = np.array(colour) * (1.0 if factor is None else factor)
        assert mine.diffuse is not None and np.allclose(mine.diffuse[:3], expect, atol=1e-6), name


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_lights_and_cameras_agree_with_ufbx(path, ufbx_read):
    """ufbx's lights (type, colour, intensity) and cameras (projection, near and far planes)
    are ours, as sets (ours come in connection order)."""
    theirs = ufbx_read[str(path)]
    if theirs is None:
        return
    scene = modelgram.load(path)
    lights = sorted((l.kind, *np.round(l.color, 6), round(l.intensity, 6)) for l in scene.lights)
    expect = sorted((kind, *np.round(colour, 6), round(i, 6)) for kind, colour, i in
                    theirs["lights"])
    cameras = sorted((c.projection, round(c.near, 4) if c.near is not None else None,
                      round(c.far, 4) if c.far is not None else None) for c in scene.cameras)
    expect_cameras = sorted((p, round(n, 4), round(f, 4)) for p, n, f in theirs["cameras"])
    if path.name == "synthetic_duplicate_id_7700_ascii.fbx":   # pointLight2 repeats an id
        expect = expect[:1]
    assert lights == expect
    assert cameras == expect_cameras


def test_enum_properties_that_are_no_numbers_fall_back():
    from modelgram.schemas.fbx import scene as fbx_scene
    nan = float("nan")
    assert np.array_equal(fbx_scene.model_transform({"RotationOrder": [nan]}), np.eye(4))
    assert np.array_equal(fbx_scene.model_transform({"RotationOrder": [1e300]}), np.eye(4))
    assert fbx_scene.light_of("l", {"LightType": [float("inf")]}).kind == "point"
    assert fbx_scene.camera_of("c", {"CameraProjectionType": [nan]}).projection == "perspective"


def test_fbx_converts_through_the_scene(tmp_path):
    """An FBX scene converts into a format that writes scenes (OBJ here) and reads back with
    its polygons and positions; FBX writes scenes too (tests/test_fbx_write.py)."""
    from modelgram.runtime import api, registry
    source = [p for p in ALL if p.name == "maya_cube_7400_binary.fbx"]
    if not source:
        pytest.skip("maya_cube_7400_binary.fbx not in the corpus")
    out = tmp_path / "cube.obj"
    api.convert(source[0], out, "obj", warn=lambda line: None)
    before, after = modelgram.load(source[0]).meshes[0], modelgram.load(out).meshes[0]
    assert after.num_faces == before.num_faces == 6
    assert np.allclose(np.unique(after.positions, axis=0), np.unique(before.positions, axis=0))
    assert registry.get("fbx").writes_scenes and registry.get("fbx-ascii").writes_scenes


@pytest.mark.parametrize("path", ALL, ids=rel)
def test_skins_agree_with_ufbx(path, ufbx_read):
    """Every ufbx skin cluster is a bone of our skeleton, by name, with its bind_to_world as
    the bone's bind matrix, and its weight at every corner is the weight our skin gives that
    bone there (float32, within 1e-6)."""
    scene, geometries = geometry_parts(path, ufbx_read, "skins")
    for parts, clusters in geometries:
        if not clusters:
            assert all(m.skin is None for m in parts)
            continue
        skeleton = scene.skeletons[parts[0].skin.skeleton]
        bones = [b.name for b in skeleton.bones]
        for bone, weights, bind in clusters:
            j = bones.index(bone)
            expect = np.array(bind).T              # ufbx's bind_to_world, 3x4
            assert np.allclose(skeleton.bones[j].bind_matrix[:3], expect,
                               atol=1e-6 * max(1.0, np.abs(expect).max()), rtol=0), bone
            got = np.concatenate([((m.skin.joints == j) * m.skin.weights).sum(1)[m.corners()[1]]
                                  for m in parts])
            expect = np.array(weights, np.float64).astype(np.float32)
            if len(parts) > 1:
                got, expect = np.sort(got), np.sort(expect)
            assert np.allclose(got, expect, atol=1e-6, rtol=0), bone
