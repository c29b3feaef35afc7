"""md4 (id, IDP4 v1) and MDR (Raven / ioquake3, RDM5 v2) <-> scene. One module for both: the
two share LODs, surfaces, variable-length vertices and weights; md4 adds bone names, MDR frame
names, compressed frames and tags. `to_scene` dispatches on `doc.format`.

What the formats hold and what we make of it (spec_notes/md4.md has the sources):

* Bones are stored per frame as model-space 3x4 matrices (rotation rows, translation in column
  3), with no hierarchy: every scene bone is a root (parent -1), and frame 0 is the bind pose
  (the files have no other).
* A vertex is skinned as the renderers do (Quake III RB_SurfaceAnim, ioquake3
  RB_MDRSurfaceAnim): position = sum of weight * (bone matrix @ offset), normal = sum of weight *
  (bone rotation @ normal). `boneIndex` is the global bone number (the renderers index the
  frame's bones with it), whatever the qfiles.h comment says about bone references.
* Faces list each file triangle's corners reversed: Quake III culls GL_FRONT for front-sided
  shaders, so file triangles are clockwise seen from the front; scene faces are
  counter-clockwise.
* texcoords[0] is (s, 1 - t): Quake III's t grows downward from the image's top row, the scene's
  origin is bottom-left.
* The files carry no frame rate. We assume FRAME_RATE (20 Hz, Quake III's default server rate
  sv_fps 20); to_scene takes another one as an argument and metadata records the assumption.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from modelgram.runtime import registry
from modelgram.runtime.binary import complete, dtype_of
from modelgram.runtime.document import Document
from modelgram.runtime.errors import (
    BuildError, LimitError, ModelgramError, ParseError, UnsupportedOperation,
)
from modelgram.runtime.convert import Holds
from modelgram.runtime.scene.posing import (
    FrameRange, bone_channels, bone_matrices, frame_names, frame_ranges, frame_times, named_ranges)
from modelgram.runtime.scene import (
    DEFAULT_MATERIAL, Animation, Bone, Material, Mesh, Node, NodeChannel, Scene, Skeleton, Skin,
    Texture, hostile_numbers,
)
from modelgram.runtime.scene.conditioners import ONE_SKELETON, TRIANGLES, refuse_unmet
from modelgram.runtime.scene.names import c_string
from modelgram.runtime.scene.topology import flip_v, vertex_normals
from modelgram.runtime.scene.transforms import decompose_transforms, homogeneous, normalised, singular
from modelgram.runtime.validate import as_written
from modelgram.schemas.md4 import md4 as md4_schema
from modelgram.schemas.md4 import mdr as mdr_schema
from modelgram.schemas.md4.frames import compress_bones

FRAME_RATE = 20.0
MAGIC = {"md4": b"IDP4", "mdr": b"RDM5"}
NEEDS = {"md4": (TRIANGLES, ONE_SKELETON), "mdr": (TRIANGLES, ONE_SKELETON)}
# what md4 and MDR hold of a scene, for convert's plan (runtime/convert.py)
_MD4 = Holds(texture_semantics=("diffuse",), uv_required=True,
             uv_sets=1, skeletons=1, bone_parents=False, skinned=True, skeleton_animations=None,
             frame_ranges=FRAME_RATE,
             split_by=("num_verts", "num_triangles"),
             notes={"materials": "as one shader name a mesh (the diffuse texture's path, "
                                 "else the name)",
                    "skeletons": "bound at frame 0: md4 keeps no bind pose apart from its "
                                 "frames, so the mesh reads back posed as the first frame",
                    "skeleton_animations": "sampled at 20 fps (md4 keeps no rate) one after "
                                           "another, as frame ranges (MDR's frame names "
                                           "name them)"})
HOLDS = {"md4": _MD4, "mdr": _MD4}
# Per-vertex attributes that keep what a scene cannot say, so that a file read and written back
# keeps its per-weight offsets (each weight has its own point, not one bind position) and its
# normals as stored (in bone space).
OFFSETS_ATTRIBUTE = "md4_weight_offsets"     # (n, 3 * k): offset of slot j in columns 3j..3j+2
NORMALS_ATTRIBUTE = "md4_normals"            # (n, 3)
TEXCOORDS_ATTRIBUTE = "md4_tex_coords"       # (n, 2) s, t as stored (1 - v loses float32 bits)
# Scene metadata with the same purpose: the frames' bone matrices as stored (float32, exact
# where the quaternions are not) and the frames' bounds, local origins and radii.
STORED_MATRICES = "md4_bone_matrices"        # (frames, bones, 3, 4)
STORED_FRAMES = "md4_frame_bounds"           # structured: bounds (2, 3), local_origin, radius


# -- md4 / MDR -> scene ------------------------------------------------------------------------

@hostile_numbers                                  # NaN, huge: the rules' to report
def to_scene(doc: Document, frame_rate: float = FRAME_RATE) -> Scene:
    """A Skeleton of root bones (md4 names, `bone_N` for MDR) bound at frame 0, one Animation
    with a bone NodeChannel per bone (translation, rotation, and scale when a matrix is not a
    pure rotation), every surface of every LOD a skinned Mesh (LOD 0 under the model's node,
    LOD n under a node `<name>_lod<n>`, each mesh's metadata["lod"] saying which), one
    Material per distinct shader name, and MDR tags as Nodes on their bones' frame-0 matrices."""
    fmt = doc.format
    if fmt not in MAGIC:
        raise ModelgramError(f"modelgram.schemas.md4.scene maps md4 and mdr, not {fmt}")
    return _to_scene(doc, fmt, frame_rate)


def _to_scene(doc: Document, fmt: str, frame_rate: float) -> Scene:
    doc = complete(doc.spec.grammar, doc)      # a document typed in Python: counts filled in
    _check_mappable(doc)
    stored = np.asarray(doc.view("bone_matrices"), np.float32)           # (F, B, 3, 4)
    matrices = stored.astype(np.float64)
    num_frames, num_bones = matrices.shape[:2]
    stored_name = c_string(doc["name"])
    name = stored_name or fmt
    bone_names = doc.view("bone_names") if fmt == "md4" else [f"bone_{b}" for b in range(num_bones)]
    bind = homogeneous(matrices[0][..., :3], matrices[0][..., 3])
    skeleton = Skeleton(name, [Bone(n, -1, bind[b]) for b, n in enumerate(bone_names)])

    _, rotations, scales = decompose_transforms(matrices)
    times = np.arange(num_frames) / frame_rate
    unit = np.all(np.abs(scales - 1) <= 1e-5, axis=(0, 2))                 # per bone
    channels = [NodeChannel("bone", b, times, matrices[:, b, :, 3].copy(), rotations[:, b],
                            None if unit[b] else scales[:, b]) for b in range(num_bones)]
    names = doc.view("frame_names") if fmt == "mdr" and len(doc["frames"]) else []
    ranges = named_ranges(names) if len(names) == num_frames else []
    if len(ranges) <= 1:                       # one list of frames: one animation
        ranges = [FrameRange(name, 0, num_frames)]
    animations = [Animation(r.name, r.count / frame_rate,
                            [_cut(c, r, frame_rate) for c in channels], frame_rate)
                  for r in ranges]

    meshes, materials, shader_index, nodes = [], [], {}, []
    for l, lod in enumerate(doc["lods"]):
        first = len(meshes)
        for s, surf in enumerate(lod["surfaces"]):
            shader = c_string(surf["shader"])
            if shader not in shader_index:
                shader_index[shader] = len(materials)
                materials.append(Material(shader or DEFAULT_MATERIAL,
                                          textures=[Texture(shader)] if shader else []))
            mesh = _surface_mesh(surf, matrices[0])
            mesh.material = shader_index[shader]
            mesh.metadata.update(lod=l, surface=s)
            meshes.append(mesh)
        nodes.append(Node(name if l == 0 else f"{name}_lod{l}", meshes=list(range(first, len(meshes))),
                          metadata={"lod": l}))
    if not nodes:
        nodes.append(Node(name, metadata={"lod": 0}))
    for tag in doc["tags"] if fmt == "mdr" else ():
        b = int(tag["bone_index"])
        nodes.append(Node(c_string(tag["name"]), parent=0, transform=bind[b].copy(),
                          metadata={"tag": True, "bone": b}))

    frames = doc["comp_frames"] if fmt == "mdr" and len(doc["comp_frames"]) else doc["frames"]
    metadata = {"source_format": fmt, "name": stored_name, "frame_rate": frame_rate,
                "frame_rate_assumed": True, "num_frames": num_frames,
                # as stored, for a writer: used again while the animation still gives them
                STORED_MATRICES: stored.copy(),
                STORED_FRAMES: frames[["bounds", "local_origin", "radius"]].copy()}
    if fmt == "mdr":
        metadata["compressed"] = bool(len(doc["comp_frames"]))
        if len(doc["frames"]):
            metadata["frame_names"] = doc.view("frame_names")
    return Scene(meshes=meshes, materials=materials, nodes=nodes, skeletons=[skeleton],
                 animations=animations, metadata=metadata)


def _cut(channel: NodeChannel, r: FrameRange, frame_rate: float) -> NodeChannel:
    """The channel's keys of one frame range, timed from its first frame."""
    keys = slice(r.first, r.first + r.count)
    return dataclasses.replace(
        channel, times=np.arange(r.count) / frame_rate, translations=channel.translations[keys],
        rotations=channel.rotations[keys],
        scales=None if channel.scales is None else channel.scales[keys])


def _check_mappable(doc: Document) -> None:
    """Indices the mapping follows must exist; anything else is the validator's business."""
    num_frames, num_bones = doc["num_frames"], doc["num_bones"]
    if num_frames < 1:
        raise ParseError(f"{doc.format} has no frames, so no bind pose to map", path="/num_frames")
    for l, lod in enumerate(doc["lods"]):
        for s, surf in enumerate(lod["surfaces"]):
            here = f"/lods/{l}/surfaces/{s}"
            weights = surf["weights"]["bone_index"]
            bad = np.flatnonzero((weights < 0) | (weights >= num_bones))
            if len(bad):
                raise ParseError(f"{here[1:]}/weights/{bad[0]}: bone_index is {weights[bad[0]]}, "
                                 f"not below num_bones = {num_bones}",
                                 path=f"{here}/weights/{bad[0]}/bone_index")
            indexes = surf["triangles"]["indexes"]
            bad = np.argwhere((indexes < 0) | (indexes >= surf["num_verts"]))
            if len(bad):
                t, c = bad[0]
                raise ParseError(f"{here[1:]}/triangles/{t}: index {c} is {indexes[t, c]}, not "
                                 f"below num_verts = {surf['num_verts']}",
                                 path=f"{here}/triangles/{t}/indexes/{c}")
    if doc.format == "mdr":
        bad = np.flatnonzero((doc["tags"]["bone_index"] < 0) | (doc["tags"]["bone_index"] >= num_bones))
        if len(bad):
            raise ParseError(f"tags/{bad[0]}: bone_index is {doc['tags']['bone_index'][bad[0]]}, "
                             f"not below {num_bones}", path=f"/tags/{bad[0]}/bone_index")


def _surface_mesh(surf: dict, bind: np.ndarray) -> Mesh:
    """One surface as a skinned mesh, skinned at the bind frame `bind` (B, 3, 4)."""
    verts, items = surf["verts"], surf["weights"]
    counts = verts["num_weights"].astype(np.int64)
    joints, weights, offsets = _padded(counts, items["bone_index"], items["bone_weight"],
                                       items["offset"])
    m = bind[joints]                                                     # (n, k, 3, 4)
    points = np.einsum("nkij,nkj->nki", m[..., :3], offsets) + m[..., 3]
    positions = np.einsum("nk,nki->ni", weights, points)
    blend = np.einsum("nk,nkij->nij", weights, m[..., :3])
    normals = normalised(np.einsum("nij,nj->ni", blend, verts["normal"].astype(np.float64)))
    st = verts["tex_coords"].astype(np.float32)
    uv = flip_v(st)
    faces = surf["triangles"]["indexes"][:, ::-1]                        # clockwise -> ccw
    flat_offsets = offsets.reshape(len(counts), 3 * joints.shape[1]).astype(np.float32)
    return Mesh(c_string(surf["name"]), positions, faces, normals=normals, texcoords=[uv],
                skin=Skin(joints, weights.astype(np.float32)),
                attributes={OFFSETS_ATTRIBUTE: flat_offsets,
                            NORMALS_ATTRIBUTE: verts["normal"].astype(np.float32),
                            TEXCOORDS_ATTRIBUTE: st.copy()},
                metadata={"shader": c_string(surf["shader"]), "ident": bytes(surf["ident"]),
                          "bone_references": surf["bone_references"].astype(np.int32)})


def _padded(counts, bone_index, bone_weight, offset):
    """Each vertex's weights, in file order, in k = max(counts, 1) slots; unused slots have
    joint 0 and weight 0."""
    n = len(counts)
    k = max(int(counts.max(initial=0)), 1)
    owner = np.repeat(np.arange(n), counts)
    slot = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
    joints = np.zeros((n, k), np.int32)
    weights = np.zeros((n, k), np.float64)
    offsets = np.zeros((n, k, 3), np.float64)
    joints[owner, slot] = bone_index
    weights[owner, slot] = bone_weight
    offsets[owner, slot] = offset
    return joints, weights, offsets


# -- scene -> md4 / MDR ------------------------------------------------------------------------

def from_scene(scene: Scene, format: str = "md4", compressed: bool = False,
               profile: str = "default", all_lods: bool = False) -> Document:
    """Encode the scene's triangle meshes as one LOD (meshes whose metadata["lod"] is 0 or
    absent; `all_lods` writes every LOD the metadata names) and check the document against the
    format's limits and rules under `profile`, raising LimitError before anything is written.

    Bones are the skeleton of the meshes' skins (every bone a root, its model-space matrix
    per frame); frames are every skeletal animation of that skeleton sampled at 20 fps up to
    its last key, one after another (MDR's frame names `<animation><number>` say where each
    starts), else the bind pose alone. Each weight's offset is the
    vertex's bind position in its bone's space (the inverse of the bone's bind matrix, which is
    frame 0 for a scene read from md4/MDR); a file read with to_scene gets its own offsets and
    normals back when the geometry is unchanged. Meshes without a skin ride on bone 0 (a scene
    without skeleton gets one identity bone "root"). MDR frames are compressed when
    `compressed` (MC_UnCompress's 16-bit codes; translations within -512 .. 511.98)."""
    if format not in MAGIC:
        raise ModelgramError(f"modelgram.schemas.md4.scene writes md4 and mdr, not {format!r}")
    spec = registry.get(format)
    if profile not in spec.profiles:
        raise ModelgramError(f"{format} has no profile {profile!r} (it has {', '.join(spec.profiles)})")
    if compressed and format != "mdr":
        raise UnsupportedOperation("only MDR has compressed frames")
    lods = _lods(scene, all_lods)
    refuse_unmet(scene, NEEDS[format], format, [i for _, group in lods for i, _ in group])
    skeleton, sk = _skeleton(scene, [m for _, group in lods for _, m in group])
    bind = np.stack([np.asarray(b.bind_matrix, np.float64) for b in skeleton.bones])   # (B, 4, 4)
    bones = f"/skeletons/{sk}/bones"
    bad = np.flatnonzero(~np.isfinite(bind).all(axis=(1, 2)))
    if len(bad):          # frame 0 holds them: the validator would refuse them there anyway
        raise BuildError(f"bone {bad[0]}'s bind matrix is not finite",
                         path=f"{bones}/{bad[0]}/bind_matrix")
    frames = _frames(scene, skeleton, sk, bind)                                        # (F, B, 4, 4)
    num_bones = len(skeleton.bones)

    m34 = frames[:, :, :3, :].astype(np.float32)
    stored = scene.metadata.get(STORED_MATRICES)
    # (1e-4: what rotation, translation and scale keep of a compressed, slightly skewed matrix)
    kept = isinstance(stored, np.ndarray) and stored.shape == m34.shape and np.allclose(
        m34, stored, rtol=0, atol=1e-4 * max(1.0, float(np.abs(stored).max(initial=0))))
    if kept:
        m34 = stored.astype(np.float32)

    same_format = scene.metadata.get("source_format") == format
    lod_data, skinned = [], []
    for lod, group in lods:
        surfaces = []
        for index, m in group:
            surface, parts = _surface(scene, index, m, bind, num_bones, bones)
            # the engines overwrite it (SF_MD4, SF_MDR); we write the file's magic, or keep
            # what a file of the same format had
            ident = m.metadata.get("ident")
            surface["ident"] = ident if same_format and isinstance(ident, bytes) \
                and len(ident) == 4 else MAGIC[format]
            surfaces.append(surface)
            skinned.append(parts)
        lod_data.append({"surfaces": surfaces})

    name = scene.metadata.get("name")
    if not isinstance(name, str):
        name = skeleton.name or (scene.nodes[0].name if scene.nodes else "") or format
    data = {"name": _fixed(name, 64, "/name")}
    record = md4_schema.md4Frame_t if format == "md4" else \
        mdr_schema.mdrCompFrame_t if compressed else mdr_schema.mdrFrame_t
    records = np.zeros(len(frames), dtype_of(record, {"num_bones": num_bones}))
    boxes = scene.metadata.get(STORED_FRAMES)
    if kept and all(part[5] for part in skinned) and isinstance(boxes, np.ndarray) \
            and boxes.shape == (len(frames),) \
            and boxes.dtype.names == ("bounds", "local_origin", "radius"):
        # Nothing moved: the frames keep the bounds the file declared.
        records["bounds"], records["local_origin"], records["radius"] = \
            boxes["bounds"], boxes["local_origin"], boxes["radius"]
    else:
        records["bounds"], records["local_origin"], records["radius"] = _bounds(frames, skinned)
    if compressed:
        records["bones"]["comp"] = compress_bones(m34)
        data["comp_frames"] = records
    else:
        records["bones"]["matrix"] = m34
        data["frames"] = records
    if format == "md4":
        data["bone_names"] = np.array([_fixed(b.name, 64, f"/skeletons/{sk}/bones/{i}/name")
                                       for i, b in enumerate(skeleton.bones)], "S64")
    elif not compressed:
        names = scene.metadata.get("frame_names")
        ranges = frame_ranges(scene, sk, FRAME_RATE)
        told = [r.count for r in named_ranges(names)] if isinstance(names, list) else []
        if not (isinstance(names, list) and len(names) == len(frames)
                and (len(ranges) <= 1 or told == [r.count for r in ranges])):
            names = frame_names(ranges) if len(ranges) > 1 and \
                sum(r.count for r in ranges) == len(frames) else \
                [f"frame{i}" for i in range(len(frames))]      # one range: nothing to tell
        records["name"] = [_fixed(n, 16, f"/metadata/frame_names/{i}") for i, n in enumerate(names)]
    if format == "mdr":
        data["tags"] = _tags(scene, num_bones)
    data["lods"] = lod_data
    doc = Document(format, data)

    return as_written(spec, doc, profile)


def _lods(scene: Scene, all_lods: bool) -> list[tuple[int, list[tuple[int, Mesh]]]]:
    groups: dict[int, list[tuple[int, Mesh]]] = {}
    for i, m in enumerate(scene.meshes):
        lod = int(m.metadata.get("lod", 0) or 0)
        if lod == 0 or all_lods:
            groups.setdefault(lod, []).append((i, m))
    if not groups.get(0):
        raise BuildError("the scene has no mesh for LOD 0; md4 and MDR need at least one surface",
                         path="/meshes")
    return sorted(groups.items())


def _skeleton(scene: Scene, meshes: list[Mesh]) -> tuple[Skeleton, int]:
    """The skeleton the meshes' skins use; one identity bone "root" (index -1) when no mesh
    has a skin. Meshes without a skin ride on bone 0."""
    used = {m.skin.skeleton for m in meshes if m.skin is not None}
    if not used:
        name = scene.metadata.get("name")
        return Skeleton(name if isinstance(name, str) else "", [Bone("root", -1, np.eye(4))]), -1
    index = used.pop()
    if not 0 <= index < len(scene.skeletons) or not scene.skeletons[index].bones:
        raise BuildError(f"the meshes' skins use skeleton {index}, which the scene does not have "
                         "(or which has no bones)", path=f"/skeletons/{index}")
    return scene.skeletons[index], index


def _frames(scene: Scene, skeleton: Skeleton, sk: int, bind: np.ndarray) -> np.ndarray:
    """(F, B, 4, 4) model-space bone matrices: every skeletal animation of this skeleton, one
    after another (`frame_ranges`), each at its key times (the bind pose when there is
    none)."""
    ranges = frame_ranges(scene, sk, FRAME_RATE) if sk >= 0 else []
    if not ranges:
        return bind[None].copy()
    return np.concatenate([bone_matrices(scene, sk, bone_channels(a, sk), times)
                           for a in scene.animations
                           if len(times := frame_times(a, sk, FRAME_RATE))])


def _surface(scene: Scene, index: int, m: Mesh, bind: np.ndarray, num_bones: int, bones: str):
    """The surface dict of one mesh, and what the frame bounds need: the written weights'
    joints, weights, offsets and vertices, the vertex count, and whether the offsets were the
    stored ones. `bones` is the skeleton's bone list, for the path of a bone that fails."""
    where = f"/meshes/{index}"
    n = m.num_vertices
    if len(m.faces) and (m.faces.min() < 0 or m.faces.max() >= n):
        raise BuildError(f"mesh {index} faces index vertices outside 0..{n - 1}", path=f"{where}/faces")
    positions = m.positions.astype(np.float64)
    if not np.all(np.isfinite(positions)):
        raise BuildError(f"mesh {index} ({m.name!r}) has positions that are not finite",
                         path=f"{where}/positions")
    if m.skin is not None:
        joints = np.asarray(m.skin.joints, np.int64)
        weights = np.asarray(m.skin.weights, np.float64)
        joints, weights = (a.reshape(n, 1) if a.ndim == 1 else a for a in (joints, weights))
        if joints.shape != weights.shape or len(joints) != n or joints.ndim != 2:
            raise BuildError(f"mesh {index} skin joints {joints.shape} and weights {weights.shape} "
                             f"must both be ({n}, k)", path=f"{where}/skin")
        if joints.size and (joints.min() < 0 or joints.max() >= num_bones):
            raise BuildError(f"mesh {index} skin joints index bones outside 0..{num_bones - 1}",
                             path=f"{where}/skin/joints")
    if m.skin is None or joints.shape[1] == 0:
        joints, weights = np.zeros((n, 1), np.int64), np.ones((n, 1))
    if not np.all(np.isfinite(weights)):      # NaN would reach LAPACK's SVD (pinv) below
        raise BuildError(f"mesh {index} ({m.name!r}) has skin weights that are not finite",
                         path=f"{where}/skin/weights")
    used = weights != 0
    lonely = ~used.any(axis=1)              # no weight at all: all on its first slot's bone
    used[lonely, 0] = True
    weights = np.where(lonely[:, None] & (np.arange(weights.shape[1]) == 0), 1.0, weights)

    m_bind = bind[joints]                                                # (n, k, 4, 4)
    offsets = _stored_offsets(m, joints, weights, m_bind, positions)
    kept = offsets is not None
    if offsets is None:
        bad = np.unique(joints[used & singular(m_bind)])
        if len(bad):          # a weight's offset is the vertex in its bone's space
            raise BuildError(f"bone {bad[0]}'s bind matrix is singular: mesh {index}'s vertices "
                             "have no offset in its space", path=f"{bones}/{bad[0]}/bind_matrix")
        homogeneous = np.concatenate([positions, np.ones((n, 1))], axis=1)
        offsets = np.einsum("nkij,nj->nki", np.linalg.inv(m_bind), homogeneous)[..., :3]
    normals = _file_normals(m, joints, weights, m_bind, positions, where)

    verts = np.zeros(n, [("normal", "<f4", (3,)), ("tex_coords", "<f4", (2,)),
                         ("num_weights", "<i4")])
    verts["normal"] = normals
    verts["tex_coords"] = _file_tex_coords(m, n)
    verts["num_weights"] = used.sum(axis=1)
    items = np.zeros(int(used.sum()), [("bone_index", "<i4"), ("bone_weight", "<f4"),
                                       ("offset", "<f4", (3,))])
    items["bone_index"], items["bone_weight"], items["offset"] = \
        joints[used], weights[used], offsets[used]
    triangles = np.zeros(len(m.faces), [("indexes", "<i4", (3,))])
    triangles["indexes"] = m.faces[:, ::-1]
    surface = {"name": _fixed(m.name, 64, f"{where}/name"),
               "shader": _fixed(_shader(scene, m), 64, f"{where}/material"),
               "shader_index": 0, "verts": verts, "weights": items, "triangles": triangles,
               "bone_references": _bone_references(m, joints[used], num_bones)}
    owner = np.nonzero(used)[0]
    return surface, (joints[used], weights[used], offsets[used].astype(np.float32), owner, n, kept)


def _stored_offsets(m, joints, weights, m_bind, positions):
    """The per-weight offsets to_scene kept, when they still skin to the mesh's positions."""
    stored = m.attributes.get(OFFSETS_ATTRIBUTE)
    if stored is None or np.shape(stored) != (len(positions), 3 * joints.shape[1]):
        return None
    offsets = np.asarray(stored, np.float64).reshape(len(positions), joints.shape[1], 3)
    points = np.einsum("nkij,nkj->nki", m_bind[..., :3, :3], offsets) + m_bind[..., :3, 3]
    skinned = np.einsum("nk,nki->ni", weights, points)
    scale = max(1.0, float(np.abs(positions).max(initial=0)))
    return offsets if np.allclose(skinned, positions, rtol=0, atol=1e-5 * scale) else None


def _file_normals(m, joints, weights, m_bind, positions, where: str) -> np.ndarray:
    """Normals as the file stores them: n with sum(weight * bone rotation) @ n along the scene
    normal (the inverse of to_scene's skinning), unit length; the stored ones when they still
    give the mesh's normals."""
    blend = np.einsum("nk,nkij->nij", weights, m_bind[..., :3, :3])
    wanted = m.normals.astype(np.float64) if m.normals is not None else \
        vertex_normals(positions, m.faces).astype(np.float64)
    stored = m.attributes.get(NORMALS_ATTRIBUTE)
    if stored is not None and np.shape(stored) == (len(positions), 3):
        stored = np.asarray(stored, np.float64)
        again = normalised(np.einsum("nij,nj->ni", blend, stored))
        if np.allclose(again, normalised(wanted), rtol=0, atol=1e-5):
            return stored
    if not np.all(np.isfinite(blend)):        # LAPACK's SVD never returns on inf
        raise BuildError("the skin's weighted bone rotations overflow", path=f"{where}/skin/weights")
    return normalised(np.einsum("nij,nj->ni", np.linalg.pinv(blend), wanted))


def _file_tex_coords(m: Mesh, n: int) -> np.ndarray:
    """(s, t) = (u, 1 - v); the stored ones while they still give the mesh's texcoords."""
    if not m.texcoords:
        return np.zeros((n, 2), np.float32)
    uv = m.texcoords[0][:, :2].astype(np.float32)
    st = np.stack([uv[:, 0], 1 - uv[:, 1]], axis=1)
    stored = m.attributes.get(TEXCOORDS_ATTRIBUTE)
    if stored is not None and np.shape(stored) == (n, 2):
        stored = np.asarray(stored, np.float32)
        again = np.stack([stored[:, 0], 1 - stored[:, 1]], axis=1)
        if np.array_equal(again, uv):
            return stored
    return st


def _bone_references(m: Mesh, used: np.ndarray, num_bones: int) -> np.ndarray:
    """The bones the surface's weights use, in order; the stored list (its order, extra bones)
    while it still names every bone used and nothing outside the skeleton."""
    stored = m.metadata.get("bone_references")
    if stored is not None:
        stored = np.asarray(stored, np.int64).ravel()
        if np.all((stored >= 0) & (stored < num_bones)) and np.all(np.isin(used, stored)):
            return stored.astype("<i4")
    return np.unique(used).astype("<i4")


def _shader(scene: Scene, m: Mesh) -> str:
    material = scene.material_of(m)
    if material is None:
        return ""
    for t in material.textures:
        if t.semantic == "diffuse":
            return t.path
    return "" if material.name == DEFAULT_MATERIAL else material.name


def _bounds(frames: np.ndarray, skinned: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per frame: bounds of every written vertex (all LODs, skinned as the renderer does),
    their midpoint and the distance from it to a corner (qfiles.h: localOrigin, radius)."""
    joints = np.concatenate([s[0] for s in skinned])
    weights = np.concatenate([s[1] for s in skinned])
    offsets = np.concatenate([s[2] for s in skinned]).astype(np.float64)
    starts = np.cumsum([0] + [s[4] for s in skinned])
    owner = np.concatenate([s[3] + start for s, start in zip(skinned, starts)])
    total = int(starts[-1])
    bounds = np.zeros((len(frames), 2, 3))
    for f, m in enumerate(frames):            # one pass per frame, vectorised over the weights
        mb = m[joints]
        points = weights[:, None] * (np.einsum("tij,tj->ti", mb[:, :3, :3], offsets) + mb[:, :3, 3])
        p = np.stack([np.bincount(owner, points[:, i], minlength=total) for i in range(3)], axis=1)
        if total:
            bounds[f] = p.min(axis=0), p.max(axis=0)
    origin = bounds.mean(axis=1)
    return bounds, origin, np.linalg.norm(bounds[:, 1] - origin, axis=1)


def _tags(scene: Scene, num_bones: int) -> np.ndarray:
    tags = [(i, n) for i, n in enumerate(scene.nodes) if n.metadata.get("tag")
            and isinstance(n.metadata.get("bone"), (int, np.integer))]
    out = np.zeros(len(tags), [("bone_index", "<i4"), ("name", "S32")])
    for row, (i, node) in enumerate(tags):
        out[row] = (node.metadata["bone"], _fixed(node.name, 32, f"/nodes/{i}/name"))
    return out


def _fixed(text, width: int, path: str) -> bytes:
    raw = text if isinstance(text, bytes) else str(text).encode("latin-1", "replace")
    if len(raw) > width - 1:
        raise LimitError(f"{raw.decode('latin-1')!r} is {len(raw)} bytes; the field holds "
                         f"{width - 1} and a NUL", path=path)
    return raw
