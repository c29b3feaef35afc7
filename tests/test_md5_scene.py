"""md5 <-> scene: the quaternion convention against id's own formulas, skinning by hand, the
differential against assimp (in process through impasse, and `assimp info -r` in a
subprocess), animation frames and their composition, the camera's times and axes, and the way
back: documents read, mapped and written come back equal; synthetic scenes survive the trip;
what md5 cannot hold is refused before anything is written."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import modelgram
from modelgram.runtime import registry
from modelgram.runtime.errors import (
    BuildError, LimitError, ModelgramError, ParseError, UnsupportedOperation,
)
from modelgram.runtime.scene import (
    Animation, Bone, Material, Mesh, NodeChannel, Scene, Skeleton, Skin, Texture,
)
from modelgram.runtime.scene.topology import welded_normals
from modelgram.runtime.scene.transforms import (
    homogeneous, matrices_from_quaternions, quaternions_from_matrices,
)
from modelgram.schemas.md5 import scene as md5
from modelgram.schemas.md5.links import check_anim_against_mesh
from modelgram.schemas.md5.scene import (
    CAMERA_BASIS, STORED, camera_times, frame_components, from_scene, md5_xyz, mesh_positions,
    model_space, quaternion_w, rotations, scene_quaternions, to_scene,
)

from conftest import corpus_files, require_corpus
from peers import assimp_counts, assimp_info

MESH, ANIM, CAMERA = (registry.get(k) for k in ("md5mesh", "md5anim", "md5camera"))
MESHES = [p for p in corpus_files("md5", "*.md5mesh") if "broken" not in p.parts]
ANIMS = corpus_files("md5", "*.md5anim")


def corpus(*parts) -> Path:
    path = require_corpus("md5").joinpath(*parts)
    if not path.is_file():
        pytest.skip(f"shared corpus file {path} not found")
    return path



# -- id's formulas, written out independently ----------------------------------------------------

def id_to_mat3(x, y, z, w):
    """idQuat::ToMat3, row by row (Quat.cpp)."""
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def id_skin_vertex(doc, mesh: int, vertex: int) -> list[float]:
    """Doom 3's TransformVerts for one vertex, scalar by scalar: the joint matrix is ToMat3
    stored transposed (idJointMat::SetRotation), applied to bias * offset, plus bias * t."""
    m = doc["meshes"][mesh]
    v = m["verts"][vertex]
    out = [0.0, 0.0, 0.0]
    for k in range(int(v["count_weight"])):
        w = m["weights"][int(v["start_weight"]) + k]
        joint = doc["joints"][int(w["joint"])]
        x, y, z = (float(c) for c in joint["orientation"])
        mat = id_to_mat3(x, y, z, math.sqrt(abs(1 - x * x - y * y - z * z)))
        jm = [[mat[c][r] for c in range(3)] for r in range(3)]         # transposed
        o = [float(c) * float(w["bias"]) for c in w["position"]]
        for r in range(3):
            out[r] += sum(jm[r][c] * o[c] for c in range(3)) + float(joint["position"][r]) * float(w["bias"])
    return out


def hamilton(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def test_md5_rotations_are_idjointmat_and_the_conjugate_quaternion():
    rng = np.random.default_rng(5)
    q = rng.normal(size=(50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    xyz = q[:, :3] * np.sign(q[:, 3:])                 # md5 keeps the w >= 0 half
    r = rotations(xyz)
    for i in range(5):
        x, y, z = xyz[i]
        w = math.sqrt(abs(1 - x * x - y * y - z * z))
        np.testing.assert_allclose(r[i], np.array(id_to_mat3(x, y, z, w)).T, atol=1e-12)
        # v * ToMat3 (id's row vectors) is conj(q) v q
        v = rng.normal(size=3)
        rotated = hamilton(hamilton((-x, -y, -z, w), (*v, 0.0)), (x, y, z, w))[:3]
        np.testing.assert_allclose(r[i] @ v, rotated, atol=1e-12)
    # the scene quaternion (column vectors, xyzw) of md5 (x, y, z) is (-x, -y, -z, w)
    sq = scene_quaternions(xyz)
    np.testing.assert_allclose(sq, np.concatenate([-xyz, np.abs(q[:, 3:])], 1), atol=1e-12)
    np.testing.assert_allclose(matrices_from_quaternions(sq), r, atol=1e-12)
    np.testing.assert_allclose(md5_xyz(sq), xyz, atol=1e-12)
    np.testing.assert_allclose(md5_xyz(-sq), xyz, atol=1e-12)          # written with w >= 0
    np.testing.assert_allclose(quaternions_from_matrices(r), sq, atol=1e-9)


def test_w_is_the_engines_and_assimps_differs_past_one():
    xyz = np.array([[0.6, 0.0, 0.0], [0.707107, 0.0, 0.707107], [0, 0, 0]])
    np.testing.assert_allclose(quaternion_w(xyz), [0.8, math.sqrt(0.707107 ** 2 * 2 - 1), 1])
    np.testing.assert_allclose(quaternion_w(xyz, "clamp"), [0.8, 0, 1])
    with pytest.raises(ValueError):
        quaternion_w(xyz, "tutorial")


# -- md5mesh -> scene ----------------------------------------------------------------------------

def test_bob_maps_to_skeleton_meshes_and_materials():
    doc = modelgram.read(corpus("katsbits_bob", "Bob.md5mesh"))
    scene = to_scene(doc)
    assert scene.counts() | {"nodes": 0} == {"meshes": 6, "faces": 1027, "vertices": 875,
                                            "materials": 6, "animations": 0, "bones": 33,
                                            "nodes": 0, "cameras": 0, "lights": 0}
    skeleton = scene.skeletons[0]
    joints = doc["joints"]
    assert [b.name for b in skeleton.bones] == joints["name"].tolist()
    assert [b.parent for b in skeleton.bones] == joints["parent"].tolist()
    bind = np.stack([b.bind_matrix for b in skeleton.bones])
    np.testing.assert_array_equal(bind[:, :3, 3], joints["position"])     # model space as stored
    np.testing.assert_allclose(bind[:, :3, :3], rotations(joints["orientation"]))
    assert [m.name for m in scene.meshes] == [m["shader"] for m in doc["meshes"]]
    assert [(m.name, [t.path for t in m.textures]) for m in scene.materials][:2] == [
        ("guard1_body.png", ["guard1_body.png"]), ("guard1_face.png", ["guard1_face.png"])]
    assert [m.material for m in scene.meshes] == list(range(6))
    assert scene.nodes[0].name == "Bob" and scene.nodes[0].meshes == list(range(6))
    assert scene.metadata["source_format"] == "md5mesh" and scene.metadata["up_axis"] == "z"


def test_positions_are_skinned_as_doom3_does():
    doc = modelgram.read(corpus("katsbits_bob", "Bob.md5mesh"))
    scene = to_scene(doc)
    for mesh, vertex in ((0, 0), (0, 8), (0, 113), (1, 37), (5, 100)):
        np.testing.assert_allclose(scene.meshes[mesh].positions[vertex],
                                   id_skin_vertex(doc, mesh, vertex), rtol=0, atol=1e-4)


def test_texcoords_faces_skin():
    doc = modelgram.read(corpus("katsbits_bob", "Bob.md5mesh"))
    scene = to_scene(doc)
    for m, src in zip(scene.meshes, doc["meshes"]):
        st = src["verts"]["st"]
        np.testing.assert_allclose(m.texcoords[0], np.stack([st[:, 0], 1 - st[:, 1]], 1), atol=1e-7)
        np.testing.assert_array_equal(m.faces, src["tris"]["indexes"][:, ::-1])
        counts = src["verts"]["count_weight"]
        assert m.skin.joints.shape == (len(st), counts.max())
        np.testing.assert_array_equal((m.skin.weights != 0).sum(1), counts)
        np.testing.assert_allclose(m.skin.weights.sum(1), 1, atol=2e-6)
        first = src["weights"][src["verts"]["start_weight"]]
        np.testing.assert_array_equal(m.skin.joints[:, 0], first["joint"])


def test_normals_are_welded_area_weighted_and_tangents_follow_u():
    doc = modelgram.read(corpus("assimp", "SimpleCube.md5mesh"))
    m = to_scene(doc).meshes[0]
    # a cube: every corner's normal is its face's, pointing out (faces are counter-clockwise)
    a, b, c = (m.positions[m.faces[:, k]].astype(np.float64) for k in range(3))
    face = np.cross(b - a, c - a)
    face /= np.linalg.norm(face, axis=1, keepdims=True)
    centre = m.positions.mean(0)
    assert np.all(np.einsum("ij,ij->i", face, a - centre) > 0)
    # 24 vertices at 8 positions: a normal sums the (twice-area) normals of every triangle
    # touching its position, whichever copy of the corner the triangle uses
    raw = np.cross(b - a, c - a)
    for v in range(m.num_vertices):
        same = np.all(m.positions[m.faces] == m.positions[v], axis=-1).any(axis=1)
        expected = raw[same].sum(0)
        np.testing.assert_allclose(m.normals[v], expected / np.linalg.norm(expected), atol=1e-6)
    assert len(np.unique(np.round(m.normals, 5), axis=0)) == 8
    t = m.tangents
    assert t.shape == (24, 4) and set(np.unique(t[:, 3])) <= {-1.0, 1.0}
    np.testing.assert_allclose(np.linalg.norm(t[:, :3], axis=1), 1, atol=1e-6)
    np.testing.assert_allclose(np.einsum("ij,ij->i", t[:, :3], m.normals), 0, atol=1e-6)
    # along growing u on each triangle
    uv = m.texcoords[0].astype(np.float64)
    for f in m.faces[:4]:
        e1, e2 = m.positions[f[1]] - m.positions[f[0]], m.positions[f[2]] - m.positions[f[0]]
        d1, d2 = uv[f[1]] - uv[f[0]], uv[f[2]] - uv[f[0]]
        du = (e1 * d2[1] - e2 * d1[1]) / (d1[0] * d2[1] - d2[0] * d1[1])
        assert all(np.dot(t[k, :3], du) > 0 for k in f)


def test_welding_joins_seam_copies_only():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0], [0, -1, 0.5]], np.float32)
    faces = np.array([[0, 1, 2], [3, 4, 1]])
    n = welded_normals(positions, faces)
    np.testing.assert_array_equal(n[0], n[3])
    assert not np.allclose(n[0], [0, 0, 1])


def test_doom3_material_names_get_assimps_texture_guesses():
    rifle = to_scene(modelgram.read(corpus("unvanquished", "rifle", "rifle_view.md5mesh")))
    assert len(rifle.materials) == len(rifle.meshes) == 3
    m = rifle.materials[1]
    assert m.name == "models/weapons/hand" and m.properties["textures_guessed"]
    assert [(t.semantic, t.path) for t in m.textures][:2] == [
        ("diffuse", "models/weapons/hand_d.tga"), ("normal", "models/weapons/hand_local.tga")]
    assert md5.material("").name == "DefaultMaterial"
    assert from_scene(rifle)["meshes"][1]["shader"] == "models/weapons/hand"
    rifle.materials[1].textures = [Texture("hands.tga")]           # edited: the texture wins
    assert from_scene(rifle)["meshes"][1]["shader"] == "hands.tga"


def test_modelgram_load_uses_the_registration():
    scene = modelgram.load(corpus("assimp", "SimpleCube.md5mesh"))
    assert scene.counts()["faces"] == 12 and scene.skeletons[0].bones[2].name == "joint1"


def test_to_scene_refuses_indices_it_would_follow():
    with pytest.raises(ParseError, match="joint 999 is not below 1") as e:
        to_scene(modelgram.read(corpus("assimp", "broken", "InvalidBoneIndex.md5mesh")))
    assert e.value.path == "/meshes/0/weights/0/joint"
    text = MESH.build(MESH.parse(corpus("assimp", "SimpleCube.md5mesh").read_bytes()))
    doc = MESH.parse(text)
    doc["meshes"][0]["verts"]["count_weight"][3] = 0
    with pytest.raises(ParseError, match="vertex 3 reads weights"):
        to_scene(doc)


# -- the differential against assimp -------------------------------------------------------------

def over_unit_vertices(doc, mesh: int) -> np.ndarray:
    """Vertices weighted to a joint whose |xyz| passes 1, where Doom 3's w = sqrt|1 - t| and
    assimp's w = 0 differ."""
    over = np.linalg.norm(doc["joints"]["orientation"], axis=1) > 1
    m = doc["meshes"][mesh]
    owner, _, index = md5.weight_runs(m["verts"]["start_weight"], m["verts"]["count_weight"])
    return np.unique(owner[over[m["weights"]["joint"][index]]])


def hierarchy_nodes(node) -> list:
    out = []
    for child in node.children:
        out.append(child)
        out += hierarchy_nodes(child)
    return out


@pytest.mark.parametrize("path", MESHES, ids=lambda p: p.name)
def test_meshes_agree_with_assimp_in_process(path, impasse):
    doc = modelgram.read(path)
    scene = to_scene(doc)
    theirs = impasse.load(str(path))
    assert len(theirs.meshes) == len(scene.meshes)
    clamped = mesh_positions(doc, rule="clamp")
    for i, (m, t) in enumerate(zip(scene.meshes, theirs.meshes)):
        their_faces = np.asarray(t.faces)
        # assimp gives every triangle corner its own vertex (MakeDataUnique): 3 per face
        assert len(their_faces) == m.num_faces and len(t.vertices) == 3 * m.num_faces
        their_corners = np.asarray(t.vertices)[their_faces]
        np.testing.assert_allclose(clamped[i][m.faces], their_corners, rtol=0, atol=1e-4)
        np.testing.assert_allclose(m.texcoords[0][m.faces],
                                   np.asarray(t.texture_coords)[0][their_faces][..., :2], atol=1e-6)
        # with the engine's w, only vertices on a joint whose |xyz| passes 1 move (Bob's by up
        # to 5.6e-3, rifle_view's by 1.2e-2: spec_notes/md5.md)
        moved = np.zeros(m.num_vertices, bool)
        moved[over_unit_vertices(doc, i)] = True
        corner_moved = moved[m.faces]
        diff = np.abs(m.positions[m.faces] - their_corners).max(axis=-1)
        assert diff[~corner_moved].max(initial=0) <= 1e-4
        assert corner_moved.any() == (diff.max(initial=0) > 1e-4)
    # joints: assimp's <MD5_Hierarchy> nodes, their global transforms our bind matrices
    hierarchy = theirs.root_node.children[1]
    nodes = hierarchy_nodes(hierarchy)
    assert sorted(n.name for n in nodes) == sorted(b.name for b in scene.skeletons[0].bones)
    bind = {b.name: b.bind_matrix for b in scene.skeletons[0].bones}
    clamp_bind = homogeneous(rotations(doc["joints"]["orientation"], "clamp"),
                                  doc["joints"]["position"])
    index = {n: i for i, n in enumerate(doc["joints"]["name"].tolist())}

    def walk(node, parent):
        g = parent @ np.asarray(node.transformation, np.float64)
        np.testing.assert_allclose(g, clamp_bind[index[node.name]], rtol=0, atol=1e-4)
        assert node.name in bind
        for c in node.children:
            walk(c, g)
    for top in hierarchy.children:
        walk(top, np.eye(4))


@pytest.mark.parametrize("path", MESHES, ids=lambda p: p.name)
def test_meshes_agree_with_the_assimp_command_line(path):
    run = assimp_info(path)
    assert run.returncode == 0, run.stderr
    out, counts = run.stdout, assimp_counts(run.stdout)
    doc = modelgram.read(path)
    scene = to_scene(doc)
    totals = {k: counts[k] for k in ("Meshes", "Vertices", "Faces", "Materials", "Nodes")}
    faces = scene.counts()["faces"]
    assert totals == {"Meshes": len(scene.meshes), "Vertices": 3 * faces, "Faces": faces,
                      "Materials": len(scene.materials),
                      # <MD5_Root>, <MD5_Mesh>, <MD5_Hierarchy> and one node per joint
                      "Nodes": 3 + len(scene.skeletons[0].bones)}
    rows = [(v, bones, f) for (v, f), bones in zip(counts["per_mesh"], counts["bones_per_mesh"])]
    ours = []
    for m in scene.meshes:
        used = np.unique(m.skin.joints[m.skin.weights > 1e-5])      # assimp drops |bias| < 1e-5
        ours.append((3 * m.num_faces, len(used), m.num_faces))
    assert rows == ours
    # assimp's box is of its Y-up scene: the root node turns md5's (x, y, z) into (x, z, -y)
    lo = [float(v) for v in re.search(r"^Minimum point\s+\((\S+) (\S+) (\S+)\)", out, re.M).groups()]
    hi = [float(v) for v in re.search(r"^Maximum point\s+\((\S+) (\S+) (\S+)\)", out, re.M).groups()]
    p = np.concatenate(mesh_positions(doc, rule="clamp"))
    p = np.stack([p[:, 0], p[:, 2], -p[:, 1]], 1)
    np.testing.assert_allclose(p.min(0), lo, atol=1e-4)
    np.testing.assert_allclose(p.max(0), hi, atol=1e-4)


@pytest.mark.parametrize("path", ANIMS, ids=lambda p: p.name)
def test_animations_agree_with_assimp(path, impasse):
    doc = modelgram.read(path)
    scene = to_scene(doc)
    theirs = impasse.load(str(path)).animations[0]
    assert theirs.ticks_per_second == doc["frame_rate"]
    assert scene.animations[0].duration == pytest.approx(theirs.duration / theirs.ticks_per_second)
    channels = {c.node_name: c for c in theirs.channels}
    components = frame_components(doc)
    clamped = scene_quaternions(components[..., 3:], "clamp")
    names = doc["hierarchy"]["name"].tolist()
    assert sorted(channels) == sorted(names)
    for j, ours in enumerate(scene.animations[0].channels):
        t = channels[names[j]]
        np.testing.assert_allclose(ours.translations,
                                   np.stack([k.value for k in t.position_keys]), atol=1e-4)
        wxyz = np.stack([k.value for k in t.rotation_keys])
        # assimp negates w (w = -sqrt): the same rotation as ours, of the other sign
        np.testing.assert_allclose(clamped[:, j], -np.concatenate([wxyz[:, 1:], wxyz[:, :1]], 1),
                                   atol=2e-5)                   # assimp's w is a float32 sqrt
        np.testing.assert_allclose(ours.times * doc["frame_rate"],
                                   [k.time for k in t.position_keys])


# -- md5anim -> scene ----------------------------------------------------------------------------

ANIM_TEXT = b"""MD5Version 10
commandline ""
numFrames 3
numJoints 3
frameRate 10
numAnimatedComponents 5
hierarchy {
"root" -1 41 0
"arm" 0 0 0
"hand" 1 6 3
}
bounds {
( 0 0 0 ) ( 1 1 1 )
( 0 0 0 ) ( 1 1 1 )
( 0 0 0 ) ( 1 1 1 )
}
baseframe {
( 9 9 9 ) ( 0.1 0.2 0.3 )
( 1 0 0 ) ( 0 0 0.6 )
( 0 2 0 ) ( 0 0 0 )
}
frame 0 { 0 0.5 0.5 7 8 }
frame 1 { 1 0.6 0.0 7 8 }
frame 2 { 2 0 0.6 7 9 }
"""


def test_frame_components_replace_the_baseframe_in_bit_order():
    doc = ANIM.parse(ANIM_TEXT)
    c = frame_components(doc)
    # root: flags 41 = Tx | Qx | Qz from 0; hand: 6 = Ty | Tz from 3; arm keeps its baseframe
    np.testing.assert_array_equal(c[1, 0], [1, 9, 9, 0.6, 0.2, 0.0])
    np.testing.assert_array_equal(c[2, 0], [2, 9, 9, 0.0, 0.2, 0.6])
    np.testing.assert_array_equal(c[:, 1], np.broadcast_to([1, 0, 0, 0, 0, 0.6], (3, 6)))
    np.testing.assert_array_equal(c[:, 2, :3], [[0, 7, 8], [0, 7, 8], [0, 7, 9]])


def test_model_space_composes_through_the_hierarchy():
    doc = ANIM.parse(ANIM_TEXT)
    c = frame_components(doc)
    m = model_space(doc)
    for f in range(3):                      # parent @ local, joint by joint, written out
        r = [None] * 3
        t = [None] * 3
        for j, p in enumerate([-1, 0, 1]):
            x, y, z = c[f, j, 3:]
            local = np.array(id_to_mat3(x, y, z, math.sqrt(abs(1 - x * x - y * y - z * z)))).T
            if p < 0:
                r[j], t[j] = local, c[f, j, :3]
            else:
                r[j], t[j] = r[p] @ local, r[p] @ c[f, j, :3] + t[p]
            np.testing.assert_allclose(m[f, j, :3, :3], r[j], atol=1e-12)
            np.testing.assert_allclose(m[f, j, :3, 3], t[j], atol=1e-12)


def test_anim_scene_has_bone_channels_at_frame_times():
    doc = modelgram.read(corpus("katsbits_bob", "Bob.md5anim"))
    scene = to_scene(doc)
    [animation] = scene.animations
    assert animation.frame_rate == 24 and animation.duration == pytest.approx(139 / 24)
    assert len(animation.channels) == 33 and not scene.meshes
    c = animation.channels[5]
    assert c.target == "bone" and c.index == 5
    np.testing.assert_allclose(c.times, np.arange(140) / 24)
    comps = frame_components(doc)
    np.testing.assert_array_equal(c.translations, comps[:, 5, :3])
    np.testing.assert_allclose(md5_xyz(c.rotations), comps[:, 5, 3:], atol=1e-12)
    # the skeleton is bound at the baseframe, composed to model space
    base = ANIM.parse(ANIM.build(doc))
    for f in base["frames"]:
        f["values"] = f["values"][:0]
    base["num_animated_components"] = 0
    base["hierarchy"]["flags"] = 0
    np.testing.assert_allclose(np.stack([b.bind_matrix for b in scene.skeletons[0].bones]),
                               model_space(base)[0], atol=1e-12)


def test_bob_anim_frames_pose_the_mesh_to_its_bounds_in_x_and_z():
    """Skinning Bob's mesh with the animation's model-space joints fills each frame's declared
    box in x and z within 0.03 (the exporter's six decimals and its own sampling); the conjugate
    rotation misses by units. Its y extents are no box of the mesh (up to 60 units loose)."""
    mesh = modelgram.read(corpus("katsbits_bob", "Bob.md5mesh"))
    anim = modelgram.read(corpus("katsbits_bob", "Bob.md5anim"))
    m = model_space(anim)
    bounds = anim["bounds"]
    for f in range(0, 140, 10):
        p = np.concatenate([md5.skin_positions(x, m[f, :, :3, :3], m[f, :, :3, 3])
                            for x in mesh["meshes"]])
        np.testing.assert_allclose(p.min(0)[[0, 2]], bounds["min"][f][[0, 2]], atol=0.03)
        np.testing.assert_allclose(p.max(0)[[0, 2]], bounds["max"][f][[0, 2]], atol=0.03)


# -- md5camera -> scene --------------------------------------------------------------------------

CAMERA_TEXT = b"""MD5Version 10
commandline "cam"
numFrames 6
frameRate 24
numCuts 2
cuts {
2
4
}
camera {
( 0 0 0 ) ( 0 0 0 ) 90
( 1 0 0 ) ( 0 0 0 ) 90
( 2 0 0 ) ( 0 0 0.382683 ) 80
( 9 0 0 ) ( 0 0 -0.382683 ) 70
( 10 0 0 ) ( 0.1 0.2 0.3 ) 60
( 11 0 0 ) ( -0.1 0.2 0.3 ) 50
}
"""


def test_camera_times_skip_a_frame_per_cut():
    np.testing.assert_allclose(camera_times(6, [2, 4], 24) * 24, [0, 1, 2, 2, 3, 3])
    doc = CAMERA.parse(CAMERA_TEXT)
    scene = to_scene(doc)
    [camera], [node], [animation] = scene.cameras, scene.nodes, scene.animations
    assert node.camera == 0 and scene.metadata["cuts"] == [2, 4]
    c = animation.channels[0]
    assert (c.target, c.index) == ("node", 0)
    np.testing.assert_allclose(c.times * 24, [0, 1, 2, 2, 3, 3])
    assert animation.duration == pytest.approx(3 / 24)
    # CalcFov: 90 degrees across a 640 x 480 screen is 2 atan(3/4) down it
    assert camera.fov_y == pytest.approx(2 * math.atan(0.75)) and camera.aspect == pytest.approx(4 / 3)
    np.testing.assert_allclose(scene.metadata["fov_x_degrees"], [90, 90, 80, 70, 60, 50])


def test_the_scene_camera_looks_down_minus_z_with_y_up():
    scene = to_scene(CAMERA.parse(CAMERA_TEXT))
    r = matrices_from_quaternions(scene.animations[0].channels[0].rotations)
    # frame 0: id's view axis is the identity, looking down world +x with +z up
    np.testing.assert_allclose(r[0] @ [0, 0, -1], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(r[0] @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(r[0] @ [1, 0, 0], [0, -1, 0], atol=1e-12)     # right = -left
    # frame 2: ( 0 0 0.382683 ) turns the view 45 degrees; forward is ToMat3's first row
    x, y, z = 0, 0, 0.382683
    forward = np.array(id_to_mat3(x, y, z, math.sqrt(1 - z * z))[0])
    np.testing.assert_allclose(r[2] @ [0, 0, -1], forward, atol=1e-12)
    np.testing.assert_allclose(CAMERA_BASIS @ CAMERA_BASIS.T, np.eye(3), atol=0)


def test_camera_round_trips():
    doc = CAMERA.parse(CAMERA_TEXT)
    back = from_scene(to_scene(doc), kind="md5camera")
    assert back == doc
    assert from_scene(to_scene(doc)) == doc                    # a camera scene says what it is


# -- scene -> md5 --------------------------------------------------------------------------------

@pytest.mark.parametrize("path", MESHES + ANIMS, ids=lambda p: p.name)
def test_read_map_write_gives_the_document_back(path, tmp_path):
    doc = modelgram.read(path)
    back = from_scene(to_scene(doc), kind=doc.format)
    assert back == doc
    # and through the files: load, save (the kind comes from the path), read
    target = tmp_path / path.name
    modelgram.save(modelgram.load(path), target)
    assert modelgram.read(target) == doc


def test_a_scene_with_meshes_and_an_animation_must_say_which():
    mesh = to_scene(modelgram.read(corpus("katsbits_bob", "Bob.md5mesh")))
    anim = to_scene(modelgram.read(corpus("katsbits_bob", "Bob.md5anim")))
    mesh.animations = anim.animations
    with pytest.raises(ModelgramError, match="kind='md5mesh' or kind='md5anim'"):
        from_scene(mesh)
    assert from_scene(mesh, kind="md5mesh")["num_meshes"] == 6
    with pytest.raises(ModelgramError, match="not 'md5'"):
        from_scene(mesh, kind="md5")


def strip_stored(scene: Scene) -> Scene:
    scene.metadata.pop(STORED, None)
    for m in scene.meshes:
        m.metadata.pop(STORED, None)
    return scene


def test_an_edited_mesh_is_encoded_from_its_skin():
    """Without what to_scene kept, weights come from the skin and their positions from the
    vertices: the same shape, the zero-bias weights dropped."""
    doc = modelgram.read(corpus("unvanquished", "rifle", "rifle_view.md5mesh"))
    scene = to_scene(doc)
    written = from_scene(strip_stored(scene))
    again = to_scene(written)
    for a, b, src in zip(scene.meshes, again.meshes, doc["meshes"]):
        np.testing.assert_allclose(b.positions, a.positions, rtol=0, atol=1e-4)
        np.testing.assert_array_equal(b.faces, a.faces)
        np.testing.assert_allclose(b.texcoords[0], a.texcoords[0], atol=1e-7)
    # the file shares weights between vertices (3614 for 5709 vertices, 324 of them reading two,
    # one of bias 0): written from the skin, each vertex gets its own, the zero ones dropped
    assert len(doc["meshes"][0]["weights"]) == 3614
    assert len(written["meshes"][0]["weights"]) == int((scene.meshes[0].skin.weights != 0).sum()) == 5709
    np.testing.assert_allclose(written["joints"]["position"], doc["joints"]["position"], atol=1e-9)
    np.testing.assert_allclose(np.abs(written["joints"]["orientation"]),
                               np.abs(doc["joints"]["orientation"]), atol=1e-6)
    assert modelgram.validate(written).ok


def two_bone_tube(frames: int = 5) -> Scene:
    """A tube of 8 rings along x, skinned to two bones, the second bent about z over time."""
    rings, sides = 8, 6
    a = 2 * np.pi * np.arange(sides) / sides
    x = np.repeat(np.arange(rings, dtype=float), sides)
    positions = np.stack([x, np.tile(np.cos(a), rings), np.tile(np.sin(a), rings)], 1)
    uv = np.stack([x / (rings - 1), np.tile(np.arange(sides) / sides, rings)], 1)
    i = np.arange(rings - 1)[:, None] * sides + np.arange(sides)
    j = (i + 1) % sides + (i // sides) * sides
    faces = np.concatenate([np.stack([i, j, i + sides], -1).reshape(-1, 3),
                            np.stack([j, j + sides, i + sides], -1).reshape(-1, 3)])
    w1 = np.clip(x / (rings - 1), 0, 1)
    skin = Skin(np.tile([0, 1], (len(x), 1)), np.stack([1 - w1, w1], 1))
    root, elbow = np.eye(4), np.eye(4)
    elbow[:3, 3] = [3.5, 0, 0]
    turn = np.pi / 2
    elbow[:3, :3] = [[np.cos(turn), -np.sin(turn), 0], [np.sin(turn), np.cos(turn), 0], [0, 0, 1]]
    skeleton = Skeleton("arm", [Bone("root", -1, root), Bone("elbow", 0, elbow)])
    times = np.arange(frames) / 10
    angles = turn + np.linspace(0, 1, frames)
    rot = np.stack([np.zeros(frames), np.zeros(frames), np.sin(angles / 2), np.cos(angles / 2)], 1)
    channels = [NodeChannel("bone", 0, times, np.zeros((frames, 3)) + [0, 0, 1] * times[:, None],
                            np.tile([0, 0, 0, 1.0], (frames, 1))),
                NodeChannel("bone", 1, times, np.tile([3.5, 0, 0], (frames, 1)), rot)]
    mesh = Mesh("tube", positions, faces, texcoords=[uv], skin=skin, material=0)
    return Scene(meshes=[mesh], materials=[Material("tube", textures=[Texture("tube.tga")])],
                 skeletons=[skeleton], animations=[Animation("bend", times[-1], channels, 10)])


def test_a_synthetic_skinned_scene_survives_both_files():
    scene = two_bone_tube()
    mesh_doc = from_scene(scene, kind="md5mesh")
    assert modelgram.validate(mesh_doc).findings == []
    back = to_scene(mesh_doc)
    m, b = scene.meshes[0], back.meshes[0]
    np.testing.assert_allclose(b.positions, m.positions, atol=1e-6)
    np.testing.assert_array_equal(b.faces, m.faces)
    np.testing.assert_allclose(b.texcoords[0], m.texcoords[0], atol=1e-7)
    w = m.skin.weights
    first = np.where(w[:, 0] != 0, 0, 1)           # zero weights are not written
    np.testing.assert_array_equal(b.skin.joints[:, 0], m.skin.joints[np.arange(len(w)), first])
    np.testing.assert_allclose(b.skin.weights.sum(1), 1, atol=1e-6)
    assert back.materials[0].name == "tube.tga" and mesh_doc["meshes"][0]["shader"] == "tube.tga"
    np.testing.assert_allclose(np.stack([x.bind_matrix for x in back.skeletons[0].bones]),
                               np.stack([x.bind_matrix for x in scene.skeletons[0].bones]),
                               atol=1e-9)                  # the text keeps ten decimals

    anim_doc = from_scene(scene, kind="md5anim")
    assert modelgram.validate(anim_doc).findings == []
    assert check_fits(anim_doc, mesh_doc)
    h = anim_doc["hierarchy"]
    # the root only moves in z, the elbow only turns about z: two components, one each
    assert h["flags"].tolist() == [4, 32] and h["start_index"].tolist() == [0, 1]
    assert anim_doc["num_animated_components"] == 2 and anim_doc["frame_rate"] == 10
    anim = to_scene(anim_doc).animations[0]
    for ours, theirs in zip(anim.channels, scene.animations[0].channels):
        np.testing.assert_allclose(ours.times, theirs.times)
        np.testing.assert_allclose(ours.translations, theirs.translations, atol=1e-12)
        dots = np.abs(np.einsum("ij,ij->i", ours.rotations, theirs.rotations))
        np.testing.assert_allclose(dots, 1, atol=1e-12)
    # bounds: the tube skinned in each frame
    m = model_space(anim_doc)
    for f in range(len(m)):
        p = md5.skin_positions(mesh_doc["meshes"][0], m[f, :, :3, :3], m[f, :, :3, 3])
        np.testing.assert_allclose(anim_doc["bounds"]["min"][f], p.min(0), atol=1e-9)
        np.testing.assert_allclose(anim_doc["bounds"]["max"][f], p.max(0), atol=1e-9)


def check_fits(anim_doc, mesh_doc) -> bool:
    return check_anim_against_mesh(anim_doc, mesh_doc) == []


def test_precision_leaves_small_motions_unanimated():
    scene = two_bone_tube()
    c = scene.animations[0].channels[0]
    c.translations = c.translations + [1e-4, 0, 0] * np.arange(5)[:, None]
    assert from_scene(scene, kind="md5anim")["hierarchy"]["flags"].tolist() == [5, 32]
    doc = from_scene(scene, kind="md5anim", xyz_precision=0.125)
    assert doc["hierarchy"]["flags"].tolist() == [4, 32]


def test_rotations_with_negative_w_are_written_flipped():
    scene = two_bone_tube()
    c = scene.animations[0].channels[1]
    c.rotations = -c.rotations                            # the same rotations, w < 0
    doc = from_scene(scene, kind="md5anim")
    comps = frame_components(doc)
    # about z by a: scene (0, 0, sin a/2, cos a/2), md5 z = -sin a/2, of either sign given
    np.testing.assert_allclose(comps[:, 1, 5], -np.sin((np.pi / 2 + np.linspace(0, 1, 5)) / 2),
                               atol=1e-12)
    w = quaternion_w(comps[:, 1, 3:])
    assert np.all(w >= 0)
    q = scene_quaternions(comps[:, 1, 3:])
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", q, c.rotations)), 1, atol=1e-12)


def test_bob_anim_reencoded_from_its_channels_decodes_the_same():
    doc = modelgram.read(corpus("katsbits_bob", "Bob.md5anim"))
    scene = strip_stored(to_scene(doc))
    fresh = from_scene(scene, kind="md5anim")
    np.testing.assert_allclose(frame_components(fresh), frame_components(doc), atol=1e-12)
    assert fresh["num_animated_components"] <= doc["num_animated_components"]
    np.testing.assert_allclose(model_space(fresh), model_space(doc), atol=1e-9)


# -- refusals ------------------------------------------------------------------------------------

def test_what_md5_cannot_hold_is_refused_before_writing(tmp_path):
    scene = two_bone_tube()
    scene.meshes[0].primitive, scene.meshes[0].faces = "polygons", np.array([[0, 1, 7, 6]])
    with pytest.raises(UnsupportedOperation, match="triangles only"):
        from_scene(scene, kind="md5mesh")

    scene = two_bone_tube()
    scene.skeletons[0].bones[1].bind_matrix = np.diag([2.0, 1, 1, 1])
    with pytest.raises(BuildError, match="rotation and a translation only"):
        from_scene(scene, kind="md5mesh")

    scene = two_bone_tube()
    scene.skeletons[0].bones[0].name = 'say "cheese"'
    with pytest.raises(BuildError, match="cannot be an md5 string"):
        modelgram.save(scene, tmp_path / "quote.md5mesh", kind="md5mesh")

    scene = two_bone_tube()
    scene.meshes[0].skin.joints[0, 0] = 7
    with pytest.raises(BuildError, match="outside 0..1"):
        from_scene(scene, kind="md5mesh")

    scene = two_bone_tube()
    scene.animations[0].frame_rate = 12.5
    with pytest.raises(BuildError, match="integers"):
        from_scene(scene, kind="md5anim")

    scene = two_bone_tube()
    scene.animations[0].channels[1].scales = np.full((5, 3), 2.0)
    with pytest.raises(BuildError, match="scaled"):
        from_scene(scene, kind="md5anim")

    assert list(tmp_path.iterdir()) == []


def test_rules_raise_limit_error_with_findings(tmp_path):
    """A parent listed after its child passes every pre-check but the grammar's rule."""
    scene = two_bone_tube()
    bones = scene.skeletons[0].bones
    bones[0].parent, bones[1].parent = 1, -1
    with pytest.raises(LimitError) as e:
        modelgram.save(scene, tmp_path / "x.md5mesh", kind="md5mesh")
    assert [f.code for f in e.value.findings if str(f.severity) == "error"] == ["MD5_JOINT_PARENT"]
    assert e.value.path == "/joints/0/parent" and list(tmp_path.iterdir()) == []
    with pytest.raises(BuildError, match="md5 lists parents first"):
        from_scene(scene, kind="md5anim")


def test_a_mesh_without_skin_rides_on_one_joint():
    scene = two_bone_tube()
    scene.meshes[0].skin = None
    scene.skeletons = []
    doc = from_scene(scene, kind="md5mesh")
    assert doc["joints"]["name"].tolist() == ["origin"] and doc["num_joints"] == 1
    np.testing.assert_allclose(to_scene(doc).meshes[0].positions, scene.meshes[0].positions, atol=1e-6)


def test_nothing_to_write():
    with pytest.raises(BuildError, match="no mesh, skeletal animation or camera"):
        from_scene(Scene())
    with pytest.raises(ModelgramError, match="no profile"):
        from_scene(two_bone_tube(), kind="md5mesh", profile="lenient")


@pytest.mark.parametrize("path", MESHES, ids=lambda p: p.name)
def test_each_mesh_maps_as_it_would_alone(path):
    """to_scene maps every mesh at once (one skinning, weld and tangent pass): each comes out
    bit for bit as a document holding only that mesh gives it."""
    doc = modelgram.read(path)
    together = to_scene(doc)
    for i, m in enumerate(doc["meshes"]):
        alone = to_scene(modelgram.Document("md5mesh", {**doc.data, "meshes": [m]}))
        a, b = together.meshes[i], alone.meshes[0]
        for attr in ("positions", "faces", "normals", "tangents"):
            assert getattr(a, attr).tobytes() == getattr(b, attr).tobytes(), attr
        assert a.texcoords[0].tobytes() == b.texcoords[0].tobytes()
        assert a.skin.joints.tobytes() == b.skin.joints.tobytes()
        assert a.skin.weights.tobytes() == b.skin.weights.tobytes()
