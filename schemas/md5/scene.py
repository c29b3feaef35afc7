"""Doom 3 md5 (md5mesh, md5anim, md5camera) <-> scene. One module for the three; `to_scene`
dispatches on `doc.format`, `from_scene(scene, kind=...)` writes one of them.

What the files hold and what we make of it (spec_notes/md5.md has the sources and the numbers):

* Quaternions are stored as (x, y, z); w = +sqrt(|1 - x^2 - y^2 - z^2|), as idQuat::CalcW
  (assimp takes 0 when the sum passes 1; `quaternion_w(xyz, rule="clamp")` does that). Doom 3
  turns a quaternion into idQuat::ToMat3 (not normalised) and uses its *transpose* on column
  vectors (idJointMat::SetRotation; id's matrices multiply row vectors), so an md5 rotation is
  the conjugate of the same numbers read as a standard quaternion: the scene quaternion (column
  vectors, xyzw) of md5 (x, y, z) is (-x, -y, -z, w). assimp gets the same rotation by negating
  w. Writing, xyz = -(scene x, y, z) of the quaternion with w >= 0 (idQuat::ToCQuat flips
  when w < 0).
* md5mesh joints are in model space: they are the Bones' bind matrices as they stand. A vertex
  is sum over its weights of bias * (joint position + joint rotation @ weight position).
* md5anim baseframe and frames are parent-relative: a frame is the baseframe with the animated
  components (bit order Tx Ty Tz Qx Qy Qz from startIndex) replaced; NodeChannels hold these
  local transforms and `model_space` composes them through the hierarchy.
* Faces list each file triangle's corners reversed, (c2, c1, c0), as assimp does: id's exporter
  wrote Maya's corners reversed, so scene faces are counter-clockwise seen from the front.
* texcoords[0] is (s, 1 - t): md5's t grows downward (id's exporter writes t = 1 - v), the
  scene's origin is bottom-left.
* md5 stores no normals or tangents: normals are area-weighted over the triangles of the
  positions welded (equal float32 positions share a normal, so UV seams do not crease), tangents
  come from the UV derivatives of each triangle, orthogonalised per vertex, handedness in w.
* Axes stay as the file has them (Doom 3 is right-handed, Z up, X forward); assimp rotates with
  its root node. The md5camera looks down id's +X with +Z up; the scene camera looks down its
  local -Z with +Y up (OpenGL, glTF, COLLADA), so its rotation is the file's times CAMERA_BASIS.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from modelgram.runtime import registry
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, ModelgramError, ParseError, UnsupportedOperation
from modelgram.runtime.convert import RECOMPUTED, Holds
from modelgram.runtime.scene import (
    DEFAULT_MATERIAL, Animation, Bone, Camera, Deferred, Material, Mesh, Node, NodeChannel, Scene,
    Skeleton, Skin, Texture,
)
from modelgram.runtime.scene.conditioners import ONE_SKELETON, TRIANGLES, refuse_unmet
from modelgram.runtime.scene.sampling import sample_linear, sample_rotations
from modelgram.runtime.scene.topology import flip_v, tangents, welded_normals
from modelgram.runtime.scene.transforms import (
    global_rigid_transforms, homogeneous, local_transforms, matrices_from_quaternions,
    quaternions_from_matrices,
)
from modelgram.runtime.validate import as_written

MD5_VERSION = 10
NEEDS = {"md5mesh": (TRIANGLES, ONE_SKELETON)}
# what each md5 file holds of a scene, for convert's plan (runtime/convert.py)
HOLDS = {
    "md5mesh": Holds(texture_semantics=("diffuse",), uv_required=True,
                     mesh_names="by its shader",
                     normals=RECOMPUTED, uv_sets=1, skeletons=1, skinned=True, parents_first=True,
                     notes={"materials": "as shader names"}),
    "md5anim": Holds(meshes=0, materials=False, textures=False, skeletons=1, one_root=True,
                     parents_first=True, skeleton_animations=1, needs=("skeleton_animations",),
                     notes={"skeleton_animations": "sampled at a whole frame rate"}),
    "md5camera": Holds(meshes=0, materials=False, textures=False, cameras=1, node_animations=1,
                       needs=("cameras",)),
}
DEFAULT_FRAME_RATE = 24              # idMD5Anim's default, and what the exporters write
# Doom 3's CalcFov: md5camera's fov is horizontal on a 640 x 480 screen; the vertical one it
# derives from that is what every aspect ratio keeps.
FOV_ASPECT = 4 / 3
# Scene camera axes (x right, y up, z back: it looks down -z) in id's view axes (x forward,
# y left, z up): the columns are the scene camera's axes.
CAMERA_BASIS = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
# Doom 3's material convention that assimp turns a shader without a '.' into.
GUESSED_TEXTURES = (("_d.tga", "diffuse"), ("_local.tga", "normal"), ("_s.tga", "specular"),
                    ("_h.tga", "height"))
STORED = "md5"                       # Mesh/Scene metadata key: what the file held, for writing
MAX_SAMPLED_POSES = 1 << 22          # md5anim frames x joints a scene samples to (~160 B each)


# -- quaternions ---------------------------------------------------------------------------------

def quaternion_w(xyz, rule: str = "engine") -> np.ndarray:
    """w of md5's stored (x, y, z): Doom 3's sqrt(|1 - x^2 - y^2 - z^2|) ("engine"), or
    assimp's 0 when the sum passes 1 ("clamp")."""
    xyz = np.asarray(xyz, np.float64)
    t = 1.0 - np.einsum("...i,...i->...", xyz, xyz)
    if rule == "engine":
        return np.sqrt(np.abs(t))
    if rule == "clamp":
        return np.sqrt(np.maximum(t, 0.0))
    raise ValueError(f"unknown w rule {rule!r} (engine or clamp)")


def rotations(xyz, rule: str = "engine") -> np.ndarray:
    """(..., 3) md5 quaternions -> (..., 3, 3) rotations acting on column vectors: the transpose
    of idQuat::ToMat3 of (x, y, z, w), not normalised, exactly as Doom 3 skins with it."""
    xyz = np.asarray(xyz, np.float64)
    x, y, z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    w = quaternion_w(xyz, rule)
    m = np.empty(xyz.shape[:-1] + (3, 3))
    # ToMat3 row r column c, transposed: m[..., c, r]
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 1, 0] = 2 * (x * y - w * z)
    m[..., 2, 0] = 2 * (x * z + w * y)
    m[..., 0, 1] = 2 * (x * y + w * z)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 2, 1] = 2 * (y * z - w * x)
    m[..., 0, 2] = 2 * (x * z - w * y)
    m[..., 1, 2] = 2 * (y * z + w * x)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def scene_quaternions(xyz, rule: str = "engine") -> np.ndarray:
    """(..., 3) md5 quaternions -> (..., 4) scene quaternions xyzw of the same rotation:
    (-x, -y, -z, w), w >= 0."""
    xyz = np.asarray(xyz, np.float64)
    return np.concatenate([-xyz, quaternion_w(xyz, rule)[..., None]], axis=-1)


def md5_xyz(quaternions) -> np.ndarray:
    """(..., 4) scene quaternions xyzw -> the (..., 3) md5 stores: the conjugate's x, y, z, of
    the sign with w >= 0 (idQuat::ToCQuat)."""
    q = np.asarray(quaternions, np.float64)
    q = np.where(q[..., 3:] < 0, -q, q)
    return -q[..., :3] + 0.0                    # + 0.0: a zero is written 0, not -0


# -- md5mesh: skinning -----------------------------------------------------------------------------

def weight_runs(starts, counts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For vertices reading counts[i] weights from starts[i]: (owner vertex, slot within the
    vertex, weight index) of every weight read, in vertex order."""
    starts, counts = np.asarray(starts, np.int64), np.asarray(counts, np.int64)
    first = np.cumsum(counts) - counts
    owner = np.repeat(np.arange(len(counts)), counts)
    slot = np.arange(int(counts.sum())) - np.repeat(first, counts)
    return owner, slot, slot + np.repeat(starts, counts)


def skin_positions(mesh: dict, joint_rotations: np.ndarray, joint_positions: np.ndarray) -> np.ndarray:
    """(n, 3) float64 positions of an md5mesh mesh dict: per vertex, the sum over its weights of
    bias * (joint position + joint rotation @ weight position), as Doom 3's TransformVerts."""
    verts, weights = mesh["verts"], mesh["weights"]
    owner, _, index = weight_runs(verts["start_weight"], verts["count_weight"])
    w = weights[index]
    j = w["joint"]
    points = joint_positions[j] + np.einsum("kij,kj->ki", joint_rotations[j], w["position"])
    points *= w["bias"][:, None]
    n = len(verts)
    return np.stack([np.bincount(owner, points[:, k], minlength=n) for k in range(3)], axis=1)


def mesh_positions(doc: Document, rule: str = "engine") -> list[np.ndarray]:
    """Every mesh's bind positions (float64), skinned with w by `rule` ("clamp": as assimp)."""
    _check_mesh_mappable(doc)
    joints = doc["joints"]
    r = rotations(joints["orientation"], rule)
    return [skin_positions(m, r, joints["position"]) for m in doc["meshes"]]


def _padded_skin(mesh: dict) -> tuple[np.ndarray, np.ndarray]:
    """(n, k) joints and biases, in file order, k = the largest countWeight (at least 1);
    unused slots are joint 0 with weight 0."""
    verts, weights = mesh["verts"], mesh["weights"]
    counts = verts["count_weight"]
    owner, slot, index = weight_runs(verts["start_weight"], counts)
    k = max(int(counts.max(initial=0)), 1)
    joints = np.zeros((len(verts), k), np.int32)
    biases = np.zeros((len(verts), k), np.float32)
    joints[owner, slot] = weights["joint"][index]
    biases[owner, slot] = weights["bias"][index]
    return joints, biases


def _joined(meshes: list[dict]) -> tuple[dict, np.ndarray, np.ndarray]:
    """The meshes as one (verts, weights and tris, their indices offset) and where each one's
    vertices and triangles start and end in it."""
    def cuts(key):
        return np.concatenate([[0], np.cumsum([len(m[key]) for m in meshes])]).astype(np.int64)
    vertex_cuts, weight_cuts, tri_cuts = cuts("verts"), cuts("weights"), cuts("tris")
    verts, weights, tris = (np.concatenate([m[key] for m in meshes])
                            for key in ("verts", "weights", "tris"))
    verts["start_weight"] += np.repeat(weight_cuts[:-1], np.diff(vertex_cuts)).astype(
        verts["start_weight"].dtype)
    tris["indexes"] += np.repeat(vertex_cuts[:-1], np.diff(tri_cuts))[:, None].astype(
        tris["indexes"].dtype)
    return {"verts": verts, "weights": weights, "tris": tris}, vertex_cuts, tri_cuts


def _texcoords(mesh: dict) -> np.ndarray:
    st = mesh["verts"]["st"]
    return flip_v(st).astype(np.float32)


def material(shader: str) -> Material:
    """A Material from an md5 shader, as assimp makes it: a shader with a '.' is a texture file
    (the diffuse one); one without names a Doom 3 material, whose textures follow the
    _d/_local/_s/_h.tga convention (guesses, flagged in properties)."""
    if not shader:
        return Material(DEFAULT_MATERIAL, properties={"md5_shader": ""})
    if "." in shader:
        return Material(shader, textures=[Texture(shader)], properties={"md5_shader": shader})
    return Material(shader, textures=[Texture(shader + suffix, semantic)
                                      for suffix, semantic in GUESSED_TEXTURES],
                    properties={"md5_shader": shader, "textures_guessed": True})


# -- md5anim: frames -------------------------------------------------------------------------------

def frame_components(doc: Document) -> np.ndarray:
    """(frames, joints, 6) local Tx Ty Tz Qx Qy Qz of every joint in every frame: the baseframe,
    with each joint's animated components (its flag bits, in bit order) read from its frame
    values at startIndex on (idMD5Anim::GetSingleFrame), vectorised over frames and joints."""
    _check_anim_mappable(doc)
    h = doc["hierarchy"]
    base = np.concatenate([doc["baseframe"]["position"], doc["baseframe"]["orientation"]], axis=1)
    values = np.stack([f["values"] for f in doc["frames"]]) if doc["frames"] else np.zeros((0, 0))
    bits = (h["flags"][:, None].astype(np.int64) >> np.arange(6)) & 1         # (J, 6)
    columns = h["start_index"][:, None] + np.cumsum(bits, axis=1) - bits
    out = np.broadcast_to(base, (len(values),) + base.shape).copy()
    if not len(values):                 # no frame holds a column the flags could index
        return out
    joint, component = np.nonzero(bits)
    out[:, joint, component] = values[:, columns[joint, component]]
    return out


def model_space(doc: Document, rule: str = "engine") -> np.ndarray:
    """(frames, joints, 4, 4) model-space joint transforms of every frame of an md5anim."""
    c = frame_components(doc)
    parents = _parents(doc["hierarchy"]["parent"])
    return global_rigid_transforms(parents, rotations(c[..., 3:], rule), c[..., :3])


def _parents(raw) -> list[int]:
    return [int(p) if p >= 0 else -1 for p in np.asarray(raw).tolist()]


# -- md5 -> scene ----------------------------------------------------------------------------------

def to_scene(doc: Document) -> Scene:
    """md5mesh: a Skeleton bound as the joints stand and one skinned Mesh (and Material) per
    mesh. md5anim: a Skeleton bound at the baseframe and an Animation of bone NodeChannels.
    md5camera: a Camera on a Node with an Animation. See the module's docstring."""
    mapping = {"md5mesh": _mesh_to_scene, "md5anim": _anim_to_scene, "md5camera": _camera_to_scene}
    if doc.format not in mapping:
        raise ModelgramError(f"modelgram.schemas.md5.scene maps md5mesh, md5anim and md5camera, "
                             f"not {doc.format}")
    return mapping[doc.format](doc)


def _name(doc: Document) -> str:
    source = doc.meta.get("source")
    return Path(source).stem if source else doc.format


def _check_mesh_mappable(doc: Document) -> None:
    """Indices the mapping follows must exist; anything else is the validator's business."""
    joints = doc["joints"]
    parents = joints["parent"]
    bad = np.flatnonzero(parents >= np.arange(len(parents)))
    if len(bad):
        raise ParseError(f"joint {bad[0]} has parent {parents[bad[0]]}: parents must come first",
                         path=f"/joints/{bad[0]}/parent")
    parts = doc["meshes"]
    if not parts or _all_mappable(parts, len(joints)):
        return
    for i, m in enumerate(parts):         # only to name the first problem
        here = f"/meshes/{i}"
        verts, weights = m["verts"], m["weights"]
        s, c = verts["start_weight"], verts["count_weight"]
        bad = np.flatnonzero((c < 1) | (s < 0) | (s + c > len(weights)))
        if len(bad):
            v = int(bad[0])
            raise ParseError(f"mesh {i} vertex {v} reads weights {s[v]} .. {s[v] + c[v] - 1} "
                             f"of {len(weights)}", path=f"{here}/verts/{v}")
        bad = np.flatnonzero((weights["joint"] < 0) | (weights["joint"] >= len(joints)))
        if len(bad):
            raise ParseError(f"mesh {i} weight {bad[0]}: joint {weights['joint'][bad[0]]} is not "
                             f"below {len(joints)}", path=f"{here}/weights/{bad[0]}/joint")
        tris = m["tris"]["indexes"]
        bad = np.argwhere((tris < 0) | (tris >= len(verts)))
        if len(bad):
            t, k = map(int, bad[0])
            raise ParseError(f"mesh {i} triangle {t}: index {tris[t, k]} is not below "
                             f"{len(verts)}", path=f"{here}/tris/{t}/indexes/{k}")


def _all_mappable(parts: list[dict], num_joints: int) -> bool:
    """Whether every mesh's weight runs, weight joints and triangle corners are in range,
    told over all meshes at once (each value against its own mesh's bound)."""
    nv, nw = ([len(m[key]) for m in parts] for key in ("verts", "weights"))
    nt = [len(m["tris"]) for m in parts]
    s = np.concatenate([m["verts"]["start_weight"] for m in parts]).astype(np.int64)
    c = np.concatenate([m["verts"]["count_weight"] for m in parts]).astype(np.int64)
    joint = np.concatenate([m["weights"]["joint"] for m in parts])
    corners = np.concatenate([m["tris"]["indexes"] for m in parts]).astype(np.int64)
    return bool(c.min(initial=1) >= 1 and s.min(initial=0) >= 0
                and (s + c <= np.repeat(nw, nv)).all()
                and joint.min(initial=0) >= 0 and joint.max(initial=-1) < num_joints
                and corners.min(initial=0) >= 0
                and (corners < np.repeat(nv, nt)[:, None]).all())


def _mesh_to_scene(doc: Document) -> Scene:
    _check_mesh_mappable(doc)
    joints = doc["joints"]
    r = rotations(joints["orientation"])
    bind = homogeneous(r, joints["position"])
    name = _name(doc)
    parents = _parents(joints["parent"])
    skeleton = Skeleton(name, [Bone(str(n), p, bind[j]) for j, (n, p) in
                               enumerate(zip(joints["name"].tolist(), parents))])
    parts = doc["meshes"]
    if not parts:
        return Scene(skeletons=[skeleton], nodes=[Node(name)], metadata=_mesh_metadata(doc))
    # every mesh at once (one skinning, one weld, one tangent pass), then cut apart: a mesh
    # gets what it gets alone, as no vertex welds across meshes
    every, vertex_cuts, tri_cuts = _joined(parts)
    group = np.repeat(np.arange(len(parts)), np.diff(vertex_cuts))
    positions = skin_positions(every, r, joints["position"])
    faces = every["tris"]["indexes"][:, ::-1].astype(np.int32)
    uv = _texcoords(every)
    weld = np.concatenate([positions.astype(np.float32), group[:, None].astype(np.float32)], 1)
    normals = welded_normals(positions, faces, weld_by=weld)
    tangent = _Tangents(positions, uv, faces, normals, group)   # when first read
    joint_slots, biases = _padded_skin(every)
    meshes, materials = [], []
    for i, m in enumerate(parts):
        v, t = slice(*vertex_cuts[i:i + 2]), slice(*tri_cuts[i:i + 2])
        k = max(int(m["verts"]["count_weight"].max(initial=0)), 1)
        shader = m["shader"]
        meshes.append(Mesh(m.get("name") or shader or f"mesh{i}", positions[v],
                           faces[t] - np.int32(vertex_cuts[i]),
                           normals=normals[v], texcoords=[uv[v]],
                           tangents=Deferred(tangent.part, v),
                           material=len(materials),
                           skin=Skin(joint_slots[v, :k].copy(), biases[v, :k].copy()),
                           metadata={STORED: {"name": m.get("name"), "shader": shader,
                                              "verts": m["verts"].copy(), "tris": m["tris"].copy(),
                                              "weights": m["weights"].copy()}}))
        materials.append(material(shader))
    return Scene(meshes=meshes, materials=materials, skeletons=[skeleton],
                 nodes=[Node(name, meshes=list(range(len(meshes))))],
                 metadata=_mesh_metadata(doc))


class _Tangents:
    """Every mesh's tangents at once (one pass, as they would be alone: `groups`), computed
    when the first mesh's are read; `part(v)` is one mesh's vertices of them."""

    def __init__(self, positions, uv, faces, normals, groups):
        self.args, self.value = (positions, uv, faces, normals), None
        self.groups = groups

    def part(self, vertices: slice) -> np.ndarray:
        if self.value is None:
            self.value = tangents(*self.args, groups=self.groups)
            self.args = None
        return self.value[vertices]


def _mesh_metadata(doc: Document) -> dict:
    return {"source_format": "md5mesh", "up_axis": "z", "commandline": doc["commandline"],
            STORED: {"joints": doc["joints"].copy()}}


def _check_anim_mappable(doc: Document) -> None:
    h, n = doc["hierarchy"], doc["num_animated_components"]
    if len(doc["baseframe"]) != len(h):
        raise ParseError(f"md5anim has {len(h)} joints and {len(doc['baseframe'])} baseframe rows",
                         path="/baseframe")
    bad = np.flatnonzero(h["parent"] >= np.arange(len(h)))
    if len(bad):
        raise ParseError(f"joint {bad[0]} has parent {h['parent'][bad[0]]}: parents must come "
                         "first", path=f"/hierarchy/{bad[0]}/parent")
    for i, f in enumerate(doc["frames"]):
        if len(f["values"]) != n:
            raise ParseError(f"frame {i} holds {len(f['values'])} values, not "
                             f"numAnimatedComponents = {n}", path=f"/frames/{i}/values")
    flags = h["flags"]
    length = np.bitwise_count(flags.astype(np.int64).view(np.uint64) & np.uint64(63))
    bad = np.flatnonzero((flags & ~63) | ((length > 0) & ((h["start_index"] < 0) |
                                                          (h["start_index"] + length > n))))
    if len(bad):
        j = int(bad[0])
        raise ParseError(f"joint {j}: flags {flags[j]} from startIndex {h['start_index'][j]} "
                         f"read past the {n} animated components", path=f"/hierarchy/{j}")


def _frame_rate(doc: Document) -> float:
    rate = doc["frame_rate"]
    if rate <= 0:
        raise ParseError(f"frameRate is {rate}: no times for the frames", path="/frame_rate")
    return float(rate)


def _anim_to_scene(doc: Document) -> Scene:
    rate = _frame_rate(doc)
    components = frame_components(doc)
    h = doc["hierarchy"]
    parents = _parents(h["parent"])
    base = np.concatenate([doc["baseframe"]["position"], doc["baseframe"]["orientation"]], axis=1)
    bind = global_rigid_transforms(parents, rotations(base[:, 3:]), base[:, :3])
    name = _name(doc)
    skeleton = Skeleton(name, [Bone(str(n), p, bind[j]) for j, (n, p) in
                               enumerate(zip(h["name"].tolist(), parents))])
    frames = len(components)
    times = np.arange(frames) / rate
    # joint by joint, each channel's keys contiguous: two copies, not two a joint
    moves = np.ascontiguousarray(components[..., :3].transpose(1, 0, 2))
    quats = np.ascontiguousarray(scene_quaternions(components[..., 3:]).transpose(1, 0, 2))
    channels = [NodeChannel("bone", j, times, moves[j], quats[j]) for j in range(len(h))]
    animation = Animation(name, max(frames - 1, 0) / rate, channels, rate)
    stored = {"hierarchy": h.copy(), "baseframe": doc["baseframe"].copy(),
              "bounds": doc["bounds"].copy(),
              "values": np.stack([f["values"] for f in doc["frames"]]) if frames else np.zeros((0, 0))}
    return Scene(skeletons=[skeleton], animations=[animation], nodes=[Node(name)],
                 metadata={"source_format": "md5anim", "up_axis": "z",
                           "commandline": doc["commandline"], "frame_rate": rate, STORED: stored})


def camera_times(num_frames: int, cuts, rate: float) -> np.ndarray:
    """Seconds of each md5camera frame as Doom 3 plays them (idCameraAnim::GetViewParms skips a
    frame per cut passed): frame f at (f - number of cuts below f) / rate, so the frames c and
    c + 1 of a cut c share a time, the last of one shot and the first of the next."""
    f = np.arange(num_frames)
    below = np.searchsorted(np.sort(np.asarray(cuts, np.int64)), f, side="left")
    return (f - below) / rate


def horizontal_to_vertical(fov_x_degrees) -> np.ndarray:
    """Doom 3's CalcFov on its 640 x 480 basis: the vertical fov (radians) of a horizontal one
    (degrees)."""
    return 2 * np.arctan(np.tan(np.radians(np.asarray(fov_x_degrees, np.float64)) / 2) / FOV_ASPECT)


def vertical_to_horizontal(fov_y) -> np.ndarray:
    return np.degrees(2 * np.arctan(np.tan(np.asarray(fov_y, np.float64) / 2) * FOV_ASPECT))


def _camera_to_scene(doc: Document) -> Scene:
    rate = _frame_rate(doc)
    cam = doc["camera"]
    cuts = doc["cuts"]["frame"].astype(np.int64)
    r = rotations(cam["orientation"]) @ CAMERA_BASIS
    quats = quaternions_from_matrices(r)
    times = camera_times(len(cam), cuts, rate)
    fov_y = horizontal_to_vertical(cam["fov"])
    name = _name(doc)
    first = homogeneous(r[0], cam["position"][0]) if len(cam) else np.eye(4)
    channel = NodeChannel("node", 0, times, cam["position"].copy(), quats)
    return Scene(cameras=[Camera(name, fov_y=float(fov_y[0]) if len(cam) else None,
                                 aspect=FOV_ASPECT)],
                 nodes=[Node(name, camera=0, transform=first)],
                 animations=[Animation(name, float(times[-1]) if len(cam) else 0.0, [channel], rate)],
                 metadata={"source_format": "md5camera", "up_axis": "z",
                           "commandline": doc["commandline"], "frame_rate": rate,
                           "cuts": cuts.tolist(), "fov_x_degrees": cam["fov"].copy(),
                           "fov_y": fov_y, "fov_aspect": FOV_ASPECT,
                           STORED: {"camera": cam.copy()}})


# -- scene -> md5 ----------------------------------------------------------------------------------

JOINT_DTYPE = [("parent", "<i8"), ("position", "<f8", (3,)), ("orientation", "<f8", (3,))]
VERT_DTYPE = np.dtype([("index", "<i8"), ("st", "<f8", (2,)), ("start_weight", "<i8"),
                       ("count_weight", "<i8")])
TRI_DTYPE = np.dtype([("index", "<i8"), ("indexes", "<i8", (3,))])
WEIGHT_DTYPE = np.dtype([("index", "<i8"), ("joint", "<i8"), ("bias", "<f8"),
                         ("position", "<f8", (3,))])
BOUNDS_DTYPE = np.dtype([("min", "<f8", (3,)), ("max", "<f8", (3,))])
POSE_DTYPE = np.dtype([("position", "<f8", (3,)), ("orientation", "<f8", (3,))])
CAMERA_DTYPE = np.dtype([("position", "<f8", (3,)), ("orientation", "<f8", (3,)), ("fov", "<f8")])


def _names_dtype(names: list[str], rest) -> np.dtype:
    return np.dtype([("name", f"U{max([len(n) for n in names] + [1])}")] + list(rest))


def from_scene(scene: Scene, kind: str | None = None, profile: str = "default",
               xyz_precision: float = 0.0, quat_precision: float = 0.0) -> Document:
    """Encode a scene as an md5mesh, md5anim or md5camera document (`kind`; by default the one
    the scene holds: meshes, else a skeletal animation, else a camera; a scene with both meshes
    and a skeletal animation must say which) and check it against the format's rules under
    `profile`, raising LimitError with the findings before anything is written.

    md5mesh: the joints are the skin's skeleton's bones (their bind matrices, model space;
    rotation and translation only), each triangle mesh an md5 mesh (faces reversed back to the
    file's corners, t = 1 - v), its weights those of the skin with a weight != 0 (a vertex
    without one rides fully on its first slot's joint; a mesh without skin on joint 0), each
    weight's position the vertex's bind position in its joint's space. A mesh read from md5
    whose geometry, texcoords and skin are unchanged gets its own verts, tris and weights back
    (shared weights and zero biases included). md5anim: frames sampled at the animation's
    integral frame rate, from the bone channels (parent-relative), a component animated when
    some frame differs from the baseframe (frame 0) by more than `xyz_precision` /
    `quat_precision` (0: exactly; id's exporter used 0.125 and 1/8192), startIndex assigned in
    joint order; bounds of the skinned meshes in each frame, else of the joints. md5camera: the
    first Node with a camera and its node channel, keys on the frame grid (two keys at one time
    are a cut), fov from metadata fov_x_degrees, else the Camera's fov_y on Doom 3's 4:3 basis."""
    kind = kind or _kind(scene)
    writers = {"md5mesh": _mesh_document, "md5anim": _anim_document, "md5camera": _camera_document}
    if kind not in writers:
        raise ModelgramError(f"md5 kinds are md5mesh, md5anim and md5camera, not {kind!r}")
    spec = registry.get(kind)
    if profile not in spec.profiles:
        raise ModelgramError(f"{kind} has no profile {profile!r} (it has {', '.join(spec.profiles)})")
    if kind == "md5anim":
        data = _anim_document(scene, xyz_precision, quat_precision)
    else:
        data = writers[kind](scene)
    return as_written(spec, Document(kind, data), profile)


def _skeleton_animations(scene: Scene) -> list[Animation]:
    return [a for a in scene.animations
            if any(isinstance(c, NodeChannel) and c.target == "bone" for c in a.channels)]


def _kind(scene: Scene) -> str:
    meshes, animated = bool(scene.meshes), bool(_skeleton_animations(scene))
    if meshes and animated:
        raise ModelgramError("the scene holds meshes and a skeletal animation: say which to "
                             "write, kind='md5mesh' or kind='md5anim'")
    if meshes:
        return "md5mesh"
    if animated:
        return "md5anim"
    if scene.cameras:
        return "md5camera"
    raise BuildError("the scene has no mesh, skeletal animation or camera to write as md5")


def _string(value, path: str) -> str:
    """md5 strings are quoted without escapes: no '\"' and no line break inside."""
    value = str(value)
    if '"' in value or "\n" in value or "\r" in value:
        raise BuildError(f"{value!r} cannot be an md5 string (no quote or line break inside)",
                         path=path)
    try:
        value.encode("latin-1")
    except UnicodeEncodeError:
        raise BuildError(f"{value!r} is not latin-1 text", path=path) from None
    return value


def _skeleton_of(scene: Scene, meshes: list[Mesh]) -> tuple[Skeleton, int]:
    used = {m.skin.skeleton for m in meshes if m.skin is not None}
    index = used.pop() if used else 0
    if index < len(scene.skeletons) and scene.skeletons[index].bones:
        return scene.skeletons[index], index
    if any(m.skin is not None for m in meshes):
        raise BuildError(f"the meshes' skins use skeleton {index}, which the scene does not have",
                         path=f"/skeletons/{index}")
    return Skeleton("origin", [Bone("origin", -1, np.eye(4))]), -1


def _bind_matrices(skeleton: Skeleton, where: str) -> np.ndarray:
    bind = np.stack([np.asarray(b.bind_matrix, np.float64).reshape(4, 4) for b in skeleton.bones])
    if not np.all(np.isfinite(bind)):
        raise BuildError("bone bind matrices must be finite", path=where)
    linear = bind[:, :3, :3]
    gram = np.einsum("bki,bkj->bij", linear, linear)
    bad = np.flatnonzero(np.abs(gram - np.eye(3)).max(axis=(1, 2)) > 1e-4)
    bad = np.union1d(bad, np.flatnonzero(np.linalg.det(linear) < 0))
    if len(bad):
        raise BuildError(f"bone {bad[0]} ({skeleton.bones[bad[0]].name!r}) has a scale, shear or "
                         "mirror: md5 joints hold a rotation and a translation only",
                         path=f"{where}/bones/{bad[0]}")
    return bind


def _joints(scene: Scene, skeleton: Skeleton, bind: np.ndarray) -> np.ndarray:
    """The joints table; the stored one while it still gives the bones' names, parents and
    bind matrices (so that their numbers stay as the file wrote them)."""
    names = [_string(b.name, f"/skeletons/bones/{i}/name") for i, b in enumerate(skeleton.bones)]
    parents = [int(b.parent) for b in skeleton.bones]
    stored = scene.metadata.get(STORED, {}).get("joints") if isinstance(
        scene.metadata.get(STORED), dict) else None
    if isinstance(stored, np.ndarray) and len(stored) == len(names) \
            and stored["name"].tolist() == names \
            and _parents(stored["parent"]) == parents:
        again = homogeneous(rotations(stored["orientation"]), stored["position"])
        scale = max(1.0, float(np.abs(bind[:, :3, 3]).max(initial=0)))
        if np.allclose(again, bind, rtol=0, atol=1e-9 * scale):
            return stored.copy()
    out = np.zeros(len(names), _names_dtype(names, JOINT_DTYPE))
    out["name"], out["parent"] = names, parents
    out["position"] = bind[:, :3, 3]
    out["orientation"] = md5_xyz(quaternions_from_matrices(bind[:, :3, :3]))
    return out


def _mesh_document(scene: Scene) -> dict:
    refuse_unmet(scene, NEEDS["md5mesh"], "md5mesh")
    meshes = scene.meshes
    if not meshes:
        raise BuildError("the scene has no mesh to write as md5mesh", path="/meshes")
    skeleton, sk = _skeleton_of(scene, meshes)
    where = f"/skeletons/{sk}" if sk >= 0 else "/skeletons"
    bind = _bind_matrices(skeleton, where)
    joints = _joints(scene, skeleton, bind) if sk >= 0 else \
        np.zeros(1, _names_dtype(["origin"], JOINT_DTYPE))
    if sk < 0:
        joints["name"], joints["parent"] = "origin", -1
    r = rotations(joints["orientation"])
    items = [_mesh_dict(scene, i, m, bind, r, joints["position"]) for i, m in enumerate(meshes)]
    commandline = scene.metadata.get("commandline", "") if \
        scene.metadata.get("source_format") == "md5mesh" else ""
    return {"version": MD5_VERSION, "commandline": _string(commandline or "", "/metadata/commandline"),
            "joints": joints, "meshes": items}


def _shader(scene: Scene, m: Mesh, where: str) -> str:
    stored = m.metadata.get(STORED, {}) if isinstance(m.metadata.get(STORED), dict) else {}
    mat = scene.material_of(m)
    if mat is None:
        return _string(stored.get("shader", ""), where)
    shader = mat.properties.get("md5_shader")
    if isinstance(shader, str) and [(t.path, t.semantic) for t in mat.textures] == \
            [(t.path, t.semantic) for t in material(shader).textures]:
        return _string(shader, where)          # the shader read, while its textures are as read
    for t in mat.textures:
        if t.semantic == "diffuse":
            return _string(t.path, where)
    return _string("" if mat.name == DEFAULT_MATERIAL else mat.name, where)


def _mesh_dict(scene: Scene, index: int, m: Mesh, bind, r, joint_positions) -> dict:
    where = f"/meshes/{index}"
    n = m.num_vertices
    faces = np.asarray(m.faces, np.int64).reshape(-1, 3)
    if len(faces) and (faces.min() < 0 or faces.max() >= n):
        raise BuildError(f"mesh {index} faces index vertices outside 0..{n - 1}", path=f"{where}/faces")
    positions = m.positions.astype(np.float64)
    if not np.all(np.isfinite(positions)):
        raise BuildError(f"mesh {index} ({m.name!r}) has positions that are not finite",
                         path=f"{where}/positions")
    out = {"shader": _shader(scene, m, f"{where}/material")}
    stored = m.metadata.get(STORED) if isinstance(m.metadata.get(STORED), dict) else None
    if stored and stored.get("name") is not None:
        out["name"] = _string(stored["name"], f"{where}/name")
    kept = _stored_mesh(m, stored, faces, positions, r, joint_positions)
    if kept is not None:
        out.update(kept)
        return out
    num_joints = len(bind)
    if m.skin is not None:
        joints = np.asarray(m.skin.joints, np.int64).reshape(n, -1)
        weights = np.asarray(m.skin.weights, np.float64).reshape(n, -1)
        if joints.shape != weights.shape:
            raise BuildError(f"mesh {index} skin joints {joints.shape} and weights "
                             f"{weights.shape} differ in shape", path=f"{where}/skin")
        if joints.size and (joints.min() < 0 or joints.max() >= num_joints):
            raise BuildError(f"mesh {index} skin joints index bones outside 0..{num_joints - 1}",
                             path=f"{where}/skin/joints")
        if not np.all(np.isfinite(weights)):
            raise BuildError(f"mesh {index} skin weights must be finite", path=f"{where}/skin/weights")
    else:
        joints, weights = np.zeros((n, 1), np.int64), np.ones((n, 1))
    if not joints.shape[1]:
        joints, weights = np.zeros((n, 1), np.int64), np.zeros((n, 1))
    used = weights != 0
    lonely = ~used.any(axis=1)            # no weight at all: all on its first slot's joint
    used[lonely, 0] = True
    weights = np.where(lonely[:, None] & (np.arange(weights.shape[1]) == 0), 1.0, weights)
    counts = used.sum(axis=1)
    owner = np.nonzero(used)[0]
    joint = joints[used]
    # each weight places the vertex where it is: its bind position in the joint's space
    offsets = np.einsum("kji,kj->ki", r[joint], positions[owner] - joint_positions[joint])
    w = np.zeros(len(joint), WEIGHT_DTYPE)
    w["index"], w["joint"], w["bias"], w["position"] = np.arange(len(joint)), joint, weights[used], offsets
    verts = np.zeros(n, VERT_DTYPE)
    verts["index"] = np.arange(n)
    verts["start_weight"] = np.cumsum(counts) - counts
    verts["count_weight"] = counts
    if m.texcoords:
        uv = np.asarray(m.texcoords[0], np.float64)[:, :2]
        if uv.shape != (n, 2) or not np.all(np.isfinite(uv)):
            raise BuildError(f"mesh {index} texcoords[0] must be finite, one per vertex",
                             path=f"{where}/texcoords/0")
        verts["st"] = np.stack([uv[:, 0], 1 - uv[:, 1]], axis=1)
    tris = np.zeros(len(faces), TRI_DTYPE)
    tris["index"], tris["indexes"] = np.arange(len(faces)), faces[:, ::-1]
    out.update(verts=verts, tris=tris, weights=w)
    return out


def _stored_mesh(m: Mesh, stored, faces, positions, r, joint_positions) -> dict | None:
    """The verts, tris and weights to_scene kept, when they still give the mesh's faces,
    texcoords, skin and (within 1e-5 of its size) positions."""
    if not stored or not all(isinstance(stored.get(k), np.ndarray) for k in ("verts", "tris", "weights")):
        return None
    verts, tris, weights = stored["verts"], stored["tris"], stored["weights"]
    d = {"verts": verts, "tris": tris, "weights": weights}
    if len(verts) != m.num_vertices or tris["indexes"].shape != faces.shape \
            or not np.array_equal(tris["indexes"][:, ::-1], faces) or m.skin is None:
        return None
    s, c = verts["start_weight"], verts["count_weight"]
    if np.any((c < 1) | (s < 0) | (s + c > len(weights))) or \
            np.any((weights["joint"] < 0) | (weights["joint"] >= len(r))):
        return None
    uv = m.texcoords[0][:, :2] if m.texcoords else None
    if uv is None or not np.array_equal(_texcoords(d), uv):
        return None
    joints, biases = _padded_skin(d)
    if not (np.array_equal(joints, np.asarray(m.skin.joints)) and
            np.array_equal(biases, np.asarray(m.skin.weights))):
        return None
    again = skin_positions(d, r, joint_positions)
    scale = max(1.0, float(np.abs(positions).max(initial=0)))
    if not np.allclose(again, positions, rtol=0, atol=1e-5 * scale):
        return None
    return {k: v.copy() for k, v in d.items()}


# -- scene -> md5anim --------------------------------------------------------------------------

def _integral_rate(rate, where: str) -> int:
    if rate is None or not np.isfinite(rate) or rate <= 0:
        raise BuildError(f"the frame rate is {rate}; md5 needs a positive integral one", path=where)
    if abs(rate - round(rate)) > 1e-6:
        raise BuildError(f"the frame rate is {rate}; md5 frame rates are integers", path=where)
    return int(round(rate))


def _anim_document(scene: Scene, xyz_precision: float = 0.0, quat_precision: float = 0.0) -> dict:
    animations = _skeleton_animations(scene)
    if not animations:
        raise BuildError("the scene has no skeletal animation to write as md5anim", path="/animations")
    animation = animations[0]
    a_index = scene.animations.index(animation)
    channels = [c for c in animation.channels if isinstance(c, NodeChannel) and c.target == "bone"]
    sk = channels[0].skeleton
    if any(c.skeleton != sk for c in channels):
        raise UnsupportedOperation("an md5anim animates one skeleton; the channels use several",
                                   path=f"/animations/{a_index}")
    if not 0 <= sk < len(scene.skeletons) or not scene.skeletons[sk].bones:
        raise BuildError(f"the animation's channels use skeleton {sk}, which the scene does not "
                         "have", path=f"/skeletons/{sk}")
    skeleton = scene.skeletons[sk]
    bind = _bind_matrices(skeleton, f"/skeletons/{sk}")
    names = [_string(b.name, f"/skeletons/{sk}/bones/{i}/name") for i, b in enumerate(skeleton.bones)]
    parents = [int(b.parent) for b in skeleton.bones]
    bad = [j for j, p in enumerate(parents) if not -1 <= p < j]
    if bad:
        raise BuildError(f"bone {bad[0]} has parent {parents[bad[0]]}: md5 lists parents first",
                         path=f"/skeletons/{sk}/bones/{bad[0]}/parent")
    rate = _integral_rate(animation.frame_rate or scene.metadata.get("frame_rate")
                          or DEFAULT_FRAME_RATE, f"/animations/{a_index}/frame_rate")
    by_joint = {}
    for c in channels:
        if not 0 <= c.index < len(names):
            raise BuildError(f"a channel animates bone {c.index}, outside the skeleton",
                             path=f"/animations/{a_index}")
        by_joint[c.index] = c
    for k, c in enumerate(animation.channels):
        if isinstance(c, NodeChannel) and c.target == "bone" \
                and not np.all(np.isfinite(np.asarray(c.times, np.float64))):
            raise BuildError("the animation's key times must be finite",
                             path=f"/animations/{a_index}/channels/{k}/times")
    end = max([float(np.max(c.times)) for c in channels if len(c.times)], default=0.0)
    if abs(end * rate + 1) * len(names) > MAX_SAMPLED_POSES:    # one stray key time, not work
        raise BuildError(f"the animation lasts {end:g} s: {rate} frames a second of {len(names)} "
                         f"joints make more than {MAX_SAMPLED_POSES} poses",
                         path=f"/animations/{a_index}")
    count = int(round(end * rate)) + 1
    times = np.arange(count) / rate

    # the bind pose, parent-relative: what a joint without a channel keeps
    local_bind = local_transforms(parents, bind, bones=f"/skeletons/{sk}/bones")
    base_q = quaternions_from_matrices(local_bind[:, :3, :3])
    translations = np.empty((count, len(names), 3))
    quats = np.empty((count, len(names), 4))
    for j in range(len(names)):
        c = by_joint.get(j)
        if c is not None and c.scales is not None and len(c.scales) and \
                not np.allclose(np.asarray(c.scales, np.float64), 1, rtol=0, atol=1e-5):
            raise BuildError(f"bone {j} ({names[j]!r}) is scaled: md5anim joints hold a rotation "
                             "and a translation only", path=f"/animations/{a_index}")
        translations[:, j] = sample_linear(c.times if c else (), c.translations if c else None,
                                           times, local_bind[j, :3, 3])
        quats[:, j] = sample_rotations(c.times if c else (), c.rotations if c else None, times,
                                       base_q[j], keys_as_given=True)
    components = np.concatenate([translations, md5_xyz(quats)], axis=2)       # (F, J, 6)
    if not np.all(np.isfinite(components)):
        raise BuildError("the animation's keys must be finite", path=f"/animations/{a_index}")

    h_dtype = _names_dtype(names, [("parent", "<i8"), ("flags", "<i8"), ("start_index", "<i8")])
    stored = scene.metadata.get(STORED) if isinstance(scene.metadata.get(STORED), dict) else {}
    kept = _stored_anim(stored, names, parents, components)
    if kept is not None:
        hierarchy, baseframe, bounds, values = kept
    else:
        base = components[0]
        precision = np.array([xyz_precision] * 3 + [quat_precision] * 3)
        animated = np.any(np.abs(components - base) > precision, axis=0)          # (J, 6)
        flags = (animated * (1 << np.arange(6))).sum(axis=1)
        lengths = animated.sum(axis=1)
        hierarchy = np.zeros(len(names), h_dtype)
        hierarchy["name"], hierarchy["parent"], hierarchy["flags"] = names, parents, flags
        hierarchy["start_index"] = np.where(lengths > 0, np.cumsum(lengths) - lengths, 0)
        baseframe = np.zeros(len(names), POSE_DTYPE)
        baseframe["position"], baseframe["orientation"] = base[:, :3], base[:, 3:]
        values = components[:, animated]                                          # (F, N)
        bounds = _anim_bounds(scene, sk, parents, components)
    frames = [{"index": i, "values": values[i].copy()} for i in range(len(values))]
    commandline = scene.metadata.get("commandline", "") if \
        scene.metadata.get("source_format") == "md5anim" else ""
    return {"version": MD5_VERSION, "commandline": _string(commandline or "", "/metadata/commandline"),
            "frame_rate": rate, "num_animated_components": int(values.shape[1]),
            "hierarchy": hierarchy, "bounds": bounds, "baseframe": baseframe, "frames": frames}


def _stored_anim(stored: dict, names, parents, components):
    """The hierarchy, baseframe, bounds and frame values to_scene kept, when they still decode
    to the animation's components."""
    h, base, bounds, values = (stored.get(k) for k in ("hierarchy", "baseframe", "bounds", "values"))
    if not all(isinstance(x, np.ndarray) for x in (h, base, bounds, values)):
        return None
    if len(h) != len(names) or h["name"].tolist() != names or _parents(h["parent"]) != parents \
            or len(base) != len(names) or values.shape[0] != len(components) \
            or len(bounds) != len(components):
        return None
    doc = Document("md5anim", {"hierarchy": h, "baseframe": base,
                               "num_animated_components": values.shape[1],
                               "frames": [{"values": v} for v in values]})
    try:
        again = frame_components(doc)
    except ParseError:
        return None
    if not np.allclose(again, components, rtol=0, atol=1e-12):
        return None
    return h.copy(), base.copy(), bounds.copy(), values.copy()


def _anim_bounds(scene: Scene, sk: int, parents, components) -> np.ndarray:
    """Per frame, the box of the meshes skinned on this skeleton (each weight's offset from its
    bind position, as an md5mesh of the scene would hold it), else of the joints."""
    model = global_rigid_transforms(parents, rotations(components[..., 3:]),
                                    components[..., :3])                        # (F, J, 4, 4)
    out = np.zeros(len(components), BOUNDS_DTYPE)
    points = []
    for m in scene.meshes:
        if m.skin is None or m.skin.skeleton != sk or not m.num_vertices:
            continue
        joints = np.asarray(m.skin.joints, np.int64).reshape(m.num_vertices, -1)
        weights = np.asarray(m.skin.weights, np.float64).reshape(m.num_vertices, -1)
        if joints.size and (joints.min() < 0 or joints.max() >= model.shape[1]):
            continue
        bind = np.stack([np.asarray(b.bind_matrix, np.float64) for b in scene.skeletons[sk].bones])
        owner, slot = np.nonzero(weights != 0)
        j = joints[owner, slot]
        p = m.positions.astype(np.float64)[owner]
        offsets = np.einsum("kji,kj->ki", bind[j, :3, :3], p - bind[j, :3, 3])
        points.append((owner, j, weights[owner, slot], offsets, m.num_vertices))
    for f in range(len(components)):          # one pass per frame, vectorised over the weights
        if points:
            boxes = []
            for owner, j, w, offsets, n in points:
                placed = (np.einsum("kij,kj->ki", model[f, j, :3, :3], offsets) + model[f, j, :3, 3]) * w[:, None]
                boxes.append(np.stack([np.bincount(owner, placed[:, k], minlength=n) for k in range(3)], 1))
            p = np.concatenate(boxes)
        else:
            p = model[f, :, :3, 3]
        out["min"][f], out["max"][f] = p.min(axis=0), p.max(axis=0)
    return out


# -- scene -> md5camera ------------------------------------------------------------------------

def _camera_document(scene: Scene) -> dict:
    found = [(i, n) for i, n in enumerate(scene.nodes) if n.camera is not None]
    if not found or not scene.cameras:
        raise BuildError("the scene has no camera node to write as md5camera", path="/nodes")
    node_index, node = found[0]
    if not 0 <= node.camera < len(scene.cameras):
        raise BuildError(f"node {node_index} names camera {node.camera}, which the scene does not "
                         "have", path=f"/nodes/{node_index}/camera")
    camera = scene.cameras[node.camera]
    channel, animation = None, None
    for a in scene.animations:
        for c in a.channels:
            if isinstance(c, NodeChannel) and c.target == "node" and c.index == node_index:
                channel, animation = c, a
                break
        if channel is not None:
            break
    where = f"/animations/{scene.animations.index(animation)}" if animation else "/animations"
    if channel is None or not len(channel.times):
        m = np.asarray(node.transform, np.float64)
        times = np.zeros(1)
        positions, quats = m[None, :3, 3], quaternions_from_matrices(m[None, :3, :3])
        rate = _integral_rate(scene.metadata.get("frame_rate") or DEFAULT_FRAME_RATE, where)
    else:
        rate = _integral_rate(animation.frame_rate or scene.metadata.get("frame_rate")
                              or DEFAULT_FRAME_RATE, f"{where}/frame_rate")
        times = np.asarray(channel.times, np.float64)
        m = np.asarray(node.transform, np.float64)
        # the keys as they are (a cut's two keys share a time: no sampling can tell them apart)
        positions = _keys(channel.translations, len(times), m[:3, 3], 3, where)
        quats = _keys(channel.rotations, len(times), quaternions_from_matrices(m[:3, :3]), 4, where)
    slots = times * rate
    steps = np.diff(np.rint(slots))
    if np.any(np.abs(slots - np.rint(slots)) > 1e-6) or np.any((steps != 0) & (steps != 1)) \
            or (len(slots) and np.rint(slots[0]) != 0):
        raise BuildError("md5camera keys lie on a frame grid from 0 (1 / frame rate apart, two "
                         "keys at one time for a cut)", path=where)
    cuts = np.flatnonzero(steps == 0)
    # the file's rotation is the scene camera's without its basis change
    r = matrices_from_quaternions(quats) @ CAMERA_BASIS.T
    cam = np.zeros(len(times), CAMERA_DTYPE)
    cam["position"] = positions
    cam["orientation"] = _file_xyz(r)
    stored = scene.metadata.get(STORED, {}).get("camera") if isinstance(
        scene.metadata.get(STORED), dict) else None
    if isinstance(stored, np.ndarray) and stored.shape == cam.shape:
        # the numbers the file had, while they still give these rotations
        again = quaternions_from_matrices(rotations(stored["orientation"]) @ CAMERA_BASIS)
        if np.allclose(np.abs(np.einsum("ij,ij->i", again, quats / np.linalg.norm(
                quats, axis=1, keepdims=True))), 1, rtol=0, atol=1e-12):
            cam["orientation"] = stored["orientation"]
    fov = scene.metadata.get("fov_x_degrees")
    if isinstance(fov, np.ndarray) and fov.shape == (len(times),):
        cam["fov"] = fov
    elif camera.fov_y is not None:
        cam["fov"] = vertical_to_horizontal(camera.fov_y)
    else:
        raise BuildError(f"camera {node.camera} ({camera.name!r}) has no field of view",
                         path=f"/cameras/{node.camera}")
    commandline = scene.metadata.get("commandline", "") if \
        scene.metadata.get("source_format") == "md5camera" else ""
    cut_rows = np.zeros(len(cuts), [("frame", "<i8")])
    cut_rows["frame"] = cuts
    return {"version": MD5_VERSION, "commandline": _string(commandline or "", "/metadata/commandline"),
            "frame_rate": rate, "cuts": cut_rows, "camera": cam}


def _keys(values, count: int, default, width: int, where: str) -> np.ndarray:
    if values is None or len(values) == 0:
        return np.broadcast_to(default, (count, width)).astype(np.float64)
    values = np.asarray(values, np.float64)
    if values.shape != (count, width):
        raise BuildError(f"a camera channel has {count} times and values of shape {values.shape}",
                         path=where)
    return values


def _file_xyz(r: np.ndarray) -> np.ndarray:
    """md5 (x, y, z) of rotations `r` on column vectors (the inverse of `rotations`)."""
    return md5_xyz(quaternions_from_matrices(r))
