"""Ogre XML mesh and skeleton <-> the scene model (read direction: to_scene).

Mesh: one scene Mesh per submesh, with the vertex data of the geometry it uses (the shared
geometry's, copied into each submesh that uses it: `metadata["shared_geometry"]`), every
attribute the buffers hold (positions, normals, tangents (w kept), binormals, diffuse and
specular colours as RGBA, every texcoord set with v flipped to the scene's bottom-left origin:
Ogre's origin is top-left), faces as triangles, lines or points (strips and fans unrolled),
bone assignments as a Skin, poses as relative MorphTargets, pose tracks as MorphChannels with
per-pose weights, morph tracks as absolute MorphTargets played one per keyframe.
Skeleton: bones in file order, parents from bonehierarchy (names), bind matrices in model
space from the parent-relative position / axis-angle rotation (radians) / scale; animation
tracks as bone NodeChannels whose keyframes are applied to the binding pose as Ogre does
(translation added, rotation multiplied on the right, scale multiplied).
A mesh read from a file brings its linked skeleton when the file is beside it (x.skeleton.xml):
skin joints then index that skeleton's bones (Ogre's boneindex is the bone id).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, ModelgramError
from modelgram.runtime.registry import OtherFormError
from modelgram.schemas.ogre.rules import (
    MAX_TEXTURE_COORD_SETS, first, flag, items, number, records, submeshes,
)
from modelgram.runtime.convert import Holds
from modelgram.runtime.scene import (
    Animation, Bone, Material, Mesh, MorphChannel, MorphTarget, NodeChannel, Node, Scene,
    Skeleton, Skin,
)
from modelgram.runtime.scene.conditioners import NO_EMPTY, TRIANGLES
from modelgram.runtime.scene.topology import fan_triangles, flip_v
from modelgram.runtime.scene.transforms import (
    acyclic, axis_angles_from_quaternions, compose_transforms, conjugate_quaternions,
    decompose_transforms, global_transforms, local_transforms, multiply_quaternions,
    quaternions_from_axis_angles,
)
from modelgram.runtime.xml import ABSENT_INT

# Ogre holds polygons (written as triangle fans), lines and points: nothing to condition.
NEEDS = {"ogre_mesh": (TRIANGLES, NO_EMPTY)}     # polygons ear-clipped; lines, points kept
# what the Ogre XML formats hold of a scene, for convert's plan (runtime/convert.py)
HOLDS = {
    "ogre_mesh": Holds(unused_materials=False, unique_mesh_names=True,
                       empty_meshes=False, primitives=("triangles", "lines", "points"),
                       uv_sets=8, colours=2,
                       tangents=True, skeletons=1, skinned=True, skeleton_animations=None,
                       poses=True, pose_animations=None, morph_frames=True,
                       unplayed_frames=False, frame_animations=None,
                       notes={"skeletons": "in the .skeleton.xml written beside the mesh",
                              "frame_animations": "as morph tracks, a keyframe a frame",
                              "skeleton_animations": "in the .skeleton.xml"}),
    "ogre_skeleton": Holds(meshes=0, materials=False, textures=False, skeletons=1,
                           skeleton_animations=None, needs=("skeletons",)),
}


def to_scene(doc: Document) -> Scene:
    if doc.format == "ogre_mesh":
        return _mesh_to_scene(doc)
    if doc.format == "ogre_skeleton":
        return _skeleton_to_scene(doc.data, _name(doc, ".skeleton.xml"))
    raise ModelgramError(f"modelgram.schemas.ogre.scene maps ogre_mesh and ogre_skeleton, "
                         f"not {doc.format}")


def _name(doc: Document, suffix: str) -> str:
    source = doc.meta.get("source")
    name = Path(source).name if source else doc.format
    return name[:-len(suffix)] if name.endswith(suffix) else name


def _scales(arr: np.ndarray) -> np.ndarray:
    """Per-axis scales from `scale` (x y z) or `scale_factor`; absent is 1."""
    s = np.ones((len(arr), 3))
    names = arr.dtype.names or ()
    if "scale" in names:
        xyz = arr["scale"]
        s[:, :xyz.shape[1]] = np.where(np.isnan(xyz), 1.0, xyz)
    if "scale_factor" in names:
        f = arr["scale_factor"]
        s = np.where(np.isnan(f)[:, None], s, f[:, None])       # factor wins (Ogre)
    return s


def _column(arr, name, width, fill=0.0) -> np.ndarray:
    if arr is None or name not in (arr.dtype.names or ()):
        return np.full((0 if arr is None else len(arr), width), fill)
    return _width(np.asarray(arr[name], np.float64).reshape(len(arr), -1), width, fill)


def _width(values: np.ndarray, width: int, fill=0.0) -> np.ndarray:
    """`width` columns of (n, k) values: absent ones (NaN, or an attribute no record has,
    which the schema reports) are `fill`."""
    values = np.nan_to_num(values[:, :width], nan=fill)
    if values.shape[1] < width:
        values = np.concatenate([values, np.full((len(values), width - values.shape[1]), fill)],
                                axis=1)
    return values


# -- skeleton -------------------------------------------------------------------------------------

def _skeleton_to_scene(data: dict, name: str) -> Scene:
    bones = records(first(data, "bones"), "bone")
    if bones is None or not len(bones):
        raise ModelgramError("the skeleton has no bones", path="/bones")
    names = [str(n) for n in bones["name"].tolist()]
    index = {n: i for i, n in enumerate(names)}
    parents = [-1] * len(names)
    links = records(first(data, "bonehierarchy"), "boneparent")
    for child, parent in (zip(links["bone"].tolist(), links["parent"].tolist())
                          if links is not None and len(links) else ()):
        if child in index and parent in index and parents[index[child]] == -1:
            parents[index[child]] = index[parent]
    parents = acyclic(parents)
    t = _column(bones, "position", 3)
    q = quaternions_from_axis_angles(_column(bones, "rotation_angle", 1)[:, 0],
                                     _column(bones, "rotation_axis", 3))
    s = _scales(bones)
    model = global_transforms(parents, compose_transforms(t, q, s))
    skeleton = Skeleton(name, [Bone(n, p, m) for n, p, m in zip(names, parents, model)])
    skeleton_meta = {"bone_ids": bones["id"].tolist() if "id" in bones.dtype.names else
                     list(range(len(names))), "blendmode": data.get("@blendmode", "average")}
    animations = []
    for anim in items(first(data, "animations"), "animation"):
        channels = []
        for track in items(first(anim, "tracks"), "track"):
            b = index.get(track.get("@bone"))
            kf = records(first(track, "keyframes"), "keyframe")
            if b is None or kf is None or not len(kf):
                continue
            dq = quaternions_from_axis_angles(_column(kf, "rotate_angle", 1)[:, 0],
                                              _column(kf, "rotate_axis", 3))
            channels.append(NodeChannel(
                "bone", b, np.nan_to_num(kf["time"]).astype(np.float64),
                translations=t[b] + _column(kf, "translate", 3),
                rotations=multiply_quaternions(np.broadcast_to(q[b], dq.shape), dq),
                scales=s[b] * _scales(kf)))
        animations.append(Animation(anim.get("@name", ""), _float(anim.get("@length")), channels))
    return Scene(skeletons=[skeleton], animations=animations, nodes=[Node(name)],
                 metadata={"ogre_skeleton": skeleton_meta})


def _finite(a: np.ndarray) -> np.ndarray:
    """np.nan_to_num(a) (a new array), without its cost where every value is finite."""
    return a.copy() if np.isfinite(a).all() else np.nan_to_num(a)


def _float(text, default=0.0) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return default


# -- mesh -----------------------------------------------------------------------------------------

def _vertex_data(geometry: dict | None) -> dict:
    """The fields of every buffer of a geometry, merged (the first buffer with a field wins)."""
    out: dict = {}
    texcoords = []
    n = None
    for b in items(geometry, "vertexbuffer"):
        v = records(b, "vertex")
        if v is None:
            continue
        n = len(v) if n is None else min(n, len(v))
        for name in v.dtype.names:
            if name.startswith("texcoord_"):
                texcoords.append(np.asarray(v[name], np.float64))
            elif name not in out:
                out[name] = np.asarray(v[name], np.float64)
    n = n or 0
    out = {k: a[:n] for k, a in out.items()}
    out["texcoords"] = [a[:n] for a in texcoords]
    out["n"] = n
    return out


def _uv(t: np.ndarray) -> np.ndarray:
    t = np.nan_to_num(t.reshape(len(t), -1))
    if t.shape[1] == 1:
        t = np.concatenate([t, np.zeros((len(t), 1))], axis=1)
    return flip_v(t[:, :3])                  # Ogre's v grows downward


def _rgba(c: np.ndarray) -> np.ndarray:
    out = np.ones((len(c), 4))
    out[:, :c.shape[1]] = np.nan_to_num(c[:, :4], nan=1.0)
    return out


def _faces(v: np.ndarray, op: str) -> tuple[np.ndarray, str]:
    if op in ("point_list",):
        return v[:, :1], "points"
    if op.startswith("line"):
        if op.startswith("line_strip"):
            idx = v[:, 0] if len(v) <= 1 else np.concatenate([v[0, :2], v[1:, 0]])
            return np.stack([idx[:-1], idx[1:]], -1), "lines"
        return v[:, :2], "lines"
    if op.startswith("triangle_strip") or op == "triangle_fan":
        idx = np.concatenate([v[0, :3], v[1:, 0]]) if len(v) else np.zeros(0, np.int64)
        k = np.arange(max(len(idx) - 2, 0))
        if op == "triangle_fan":
            tris = np.stack([np.full(len(k), idx[0]), idx[k + 1], idx[k + 2]], -1)
        else:                                # every other triangle flips to keep the winding
            odd = k % 2 == 1
            tris = np.stack([idx[k], np.where(odd, idx[k + 2], idx[k + 1]),
                             np.where(odd, idx[k + 1], idx[k + 2])], -1)
        return tris, "triangles"
    return v[:, :3], "triangles"


def _skin(assignments: np.ndarray | None, n: int, bone_index: dict | None) -> Skin | None:
    if assignments is None or not len(assignments) or not n:
        return None
    vi = assignments["vertexindex"]
    bi = assignments["boneindex"]
    w = assignments["weight"] if "weight" in assignments.dtype.names else np.ones(len(vi))
    w = np.where(np.isnan(w), 1.0, w)
    ok = (vi >= 0) & (vi < n)
    vi, bi, w = vi[ok], bi[ok], w[ok]
    if bone_index is not None:               # bone ids -> the skeleton's bone order (-1: none)
        ids = np.array(sorted(bone_index), np.int64)
        order_of = np.array([bone_index[i] for i in ids.tolist()], np.int64)
        at = np.minimum(np.searchsorted(ids, bi), max(len(ids) - 1, 0))
        bi = np.where((ids[at] == bi) if len(ids) else np.zeros(len(bi), bool),
                      order_of[at] if len(ids) else -1, -1)
    order = np.argsort(vi, kind="stable")
    vi, bi, w = vi[order], bi[order], w[order]
    counts = np.bincount(vi, minlength=n)
    k = max(int(counts.max()), 1)
    slot = np.arange(len(vi)) - np.repeat(np.cumsum(counts) - counts, counts)
    joints = np.zeros((n, k), np.int32)
    weights = np.zeros((n, k), np.float32)
    joints[vi, slot] = np.maximum(bi, 0)
    weights[vi, slot] = np.where(bi >= 0, w, 0)
    return Skin(joints, weights)


def _linked_skeleton(doc: Document, unread: list[str]):
    """The skeleton skeletonlink names, its XML form first (robot.skeleton -> robot.skeleton.xml,
    as OgreXMLConverter names it; the binary one is not read); None, with a line in `unread`
    saying why, when no candidate can be read."""
    link = first(doc.data, "skeletonlink")
    source = doc.meta.get("source")
    if link is None or not source or not isinstance(link.get("@name"), str):
        return None
    from modelgram.runtime import companions
    name = link["@name"]
    why = []
    for candidate in dict.fromkeys((name + ".xml", name)):
        try:
            skeleton = companions.read_document(doc, candidate, "ogre_skeleton")
        except companions.Refused as refused:
            if not refused.code and refused.message == companions.ABSENT:
                continue
            why.append(f"{candidate}: {refused.message}")
            if refused.code:                # outside the tree, too large, ...: not read at all
                break
            continue
        except ModelgramError as e:
            why.append(e.message if isinstance(e, OtherFormError) else f"{candidate}: {e}")
            continue
        stem = Path(candidate).name
        return _skeleton_to_scene(skeleton.data, stem[:-len(".skeleton.xml")]
                                  if stem.endswith(".skeleton.xml") else stem)
    unread.append(f"skeletonlink names {name!r}: "
                  + ("; ".join(why) if why else f"not found beside the file (looked for "
                                                f"{name}.xml and {name})")
                  + "; the mesh is read without its skeleton")
    return None


def _mesh_to_scene(doc: Document) -> Scene:
    data = doc.data
    unread: list[str] = []
    skel = _linked_skeleton(doc, unread)
    bone_index = None
    if skel is not None:
        ids = skel.metadata["ogre_skeleton"]["bone_ids"]
        bone_index = {int(i) if i != ABSENT_INT else k: k for k, i in enumerate(ids)}
    shared_geometry = first(data, "sharedgeometry")
    shared = _vertex_data(shared_geometry)
    meshes, materials, names = [], [], {}
    subnames = {number(s, "index"): s.get("@name") for s in
                items(first(data, "submeshnames"), "submeshname")}
    for i, sub in enumerate(submeshes(data)):
        uses_shared = flag(sub, "usesharedvertices", True)
        vd = shared if uses_shared else _vertex_data(first(sub, "geometry"))
        n = vd["n"]
        faces_arr = records(first(sub, "faces"), "face")
        v = faces_arr["v"] if faces_arr is not None and "v" in faces_arr.dtype.names \
            else np.zeros((0, 3), np.int64)
        v = np.where(v == ABSENT_INT, 0, v).reshape(len(v), -1) if len(v) else \
            np.zeros((0, 3), np.int64)
        if v.shape[1] < 3:
            v = np.concatenate([v, np.zeros((len(v), 3 - v.shape[1]), np.int64)], axis=1)
        op = sub.get("@operationtype", "triangle_list")
        if faces_arr is None and op in _UNINDEXED:
            v = _in_order(op, n)
        faces, primitive = _faces(v, op)
        material = sub.get("@material", "")
        if material not in names:
            names[material] = len(materials)
            materials.append(Material(material))
        ba = first(data, "boneassignments") if uses_shared else first(sub, "boneassignments")
        mesh = Mesh(
            name=subnames.get(i) or f"submesh{i}",
            positions=_column_or(vd, "position", n, 3),
            faces=faces, primitive=primitive,
            normals=vd["normal"][:, :3] if "normal" in vd else None,
            texcoords=[_uv(t) for t in vd["texcoords"]],
            tangents=_finite(vd["tangent"]) if "tangent" in vd else None,
            bitangents=_finite(vd["binormal"]) if "binormal" in vd else None,
            colors=[_rgba(vd[k]) for k in ("colour_diffuse", "colour_specular") if k in vd],
            material=names[material],
            skin=_skin(records(ba, "vertexboneassignment"), n, bone_index),
            metadata={"shared_geometry": uses_shared, "operationtype": op,
                      "colour_sets": [k for k in ("colour_diffuse", "colour_specular")
                                      if k in vd]})
        meshes.append(mesh)
    animations = _poses_and_animations(data, meshes)
    from modelgram.schemas.ogre.material_scene import library_near
    library = library_near(doc.meta.get("source"),          # scripts beside or in ../materials
                           wanted={m.name for m in materials})
    materials = [library.get(m.name) or m for m in materials]
    scene = Scene(meshes=meshes, materials=materials, animations=animations,
                  nodes=[Node(_name(doc, ".mesh.xml"), meshes=list(range(len(meshes))))])
    if skel is not None:
        scene.skeletons = skel.skeletons
        scene.animations += skel.animations
    link = first(data, "skeletonlink")
    if link is not None:
        scene.metadata["skeletonlink"] = link.get("@name")
    if unread:
        from modelgram.runtime.companions import UNREAD
        scene.metadata[UNREAD] = unread
    return scene


# Ogre 1.12 reads no faces for these (XMLMeshSerializer: readFaces = false) and draws the
# vertices in order; its converter then writes no <faces> (OGRE_FACES_MISSING).
_UNINDEXED = ("point_list", "line_list", "line_strip")


def _in_order(op: str, n: int) -> np.ndarray:
    """Face records of an unindexed submesh: the vertices in order."""
    k = np.arange(n, dtype=np.int64)
    if op == "line_list":
        k = k[:n - n % 2].reshape(-1, 2)
        return np.concatenate([k, np.zeros((len(k), 1), np.int64)], axis=1)
    if op == "line_strip":                      # first record v1 v2, then one vertex each
        if n < 2:
            return np.zeros((0, 3), np.int64)
        return np.stack([np.concatenate([[0], k[2:]]), np.concatenate([[1], np.zeros(n - 2, np.int64)]),
                         np.zeros(n - 1, np.int64)], 1)
    return np.stack([k, np.zeros(n, np.int64), np.zeros(n, np.int64)], 1)


def _column_or(vd: dict, name: str, n: int, width: int) -> np.ndarray:
    if name in vd:
        return _width(vd[name], width)
    return np.zeros((n, width))


def _targets(data: dict, target, index, meshes) -> list[int]:
    """The scene meshes a pose or track target drives."""
    if target == "mesh":
        return [i for i, m in enumerate(meshes) if m.metadata["shared_geometry"]]
    return [index] if index is not None and 0 <= index < len(meshes) else []


def _poses_and_animations(data: dict, meshes: list[Mesh]) -> list[Animation]:
    """Poses become relative morph targets of the meshes they drive; pose tracks weight
    them per keyframe, morph tracks add one absolute target per keyframe."""
    poses = items(first(data, "poses"), "pose")
    animations = []
    slot = {}                     # (pose, mesh) -> morph target index
    for p, pose in enumerate(poses):
        offsets = records(pose, "poseoffset")
        for m in _targets(data, pose.get("@target"), number(pose, "index", 0), meshes):
            mesh = meshes[m]
            delta = np.zeros((mesh.num_vertices, 3))
            normals = None
            if offsets is not None and len(offsets):
                idx = offsets["index"]
                ok = (idx >= 0) & (idx < mesh.num_vertices)
                delta[idx[ok]] = _finite(offsets["offset"][ok])
                if "normal" in offsets.dtype.names and not np.isnan(offsets["normal"]).all() \
                        and mesh.normals is not None:
                    normals = mesh.normals.astype(np.float64).copy()
                    given = ok & ~np.isnan(offsets["normal"]).any(axis=1)
                    normals[idx[given]] = offsets["normal"][given]
            slot[(p, m)] = len(mesh.morph_targets)
            mesh.morph_targets.append(MorphTarget(pose.get("@name") or f"pose{p}", delta,
                                                  normals, relative=True))
    for a, anim in enumerate(items(first(data, "animations"), "animation")):
        channels = []
        for track in items(first(anim, "tracks"), "track"):
            keyframes = items(first(track, "keyframes"), "keyframe")
            times = np.array([_float(k.get("@time")) for k in keyframes], np.float64)
            for m in _targets(data, track.get("@target"), number(track, "index", 0), meshes):
                mesh = meshes[m]
                if track.get("@type") == "pose":
                    channels.append(MorphChannel(m, times, weights=_pose_weights(
                        keyframes, {p: s for (p, mm), s in slot.items() if mm == m},
                        len(mesh.morph_targets))))
                else:                       # morph: absolute positions per keyframe
                    first_target = len(mesh.morph_targets)
                    for k, kf in enumerate(keyframes):
                        pos = records(kf, "position")
                        p = _finite(pos["position"]) if pos is not None and len(pos) \
                            else mesh.positions.astype(np.float64)
                        nrm = records(kf, "normal")
                        mesh.morph_targets.append(MorphTarget(
                            f"{anim.get('@name', a)}/{k}", p[:mesh.num_vertices],
                            _finite(nrm["normal"]) if nrm is not None and len(nrm)
                            else None))
                    channels.append(MorphChannel(m, times, targets=np.arange(
                        first_target, first_target + len(keyframes))))
        if channels:
            animations.append(Animation(anim.get("@name", ""), _float(anim.get("@length")),
                                        channels))
    return animations


def _pose_weights(keyframes: list, slot: dict, targets: int) -> np.ndarray:
    """(keyframes, targets) weights of a pose track: each keyframe's poserefs (pose index,
    influence; none given: 1) put at the morph target `slot` maps the pose to (a pose it
    does not map: left out); a later poseref of the same pose wins."""
    weights = np.zeros((len(keyframes), targets), np.float32)
    refs = [(k, r) for k, kf in enumerate(keyframes) if (r := records(kf, "poseref")) is not None
            and "influence" in r.dtype.names and len(r)]
    if not refs or not slot:
        return weights
    frame = np.repeat([k for k, _ in refs], [len(r) for _, r in refs])
    pose = np.concatenate([r["poseindex"] for _, r in refs]).astype(np.int64)
    influence = np.concatenate([r["influence"] for _, r in refs]).astype(np.float64)
    top = max(slot)
    lookup = np.full(top + 1, -1)
    lookup[list(slot)] = list(slot.values())
    known = (pose >= 0) & (pose <= top)
    target = np.full(len(pose), -1)
    target[known] = lookup[pose[known]]
    used = target >= 0
    weights[frame[used], target[used]] = np.where(np.isnan(influence[used]), 1.0, influence[used])
    return weights


# -- scene -> Ogre --------------------------------------------------------------------------------

def _table(b, columns: dict) -> np.ndarray:
    """A record array of the columns, in the grammar's field order."""
    n = len(next(iter(columns.values()))) if columns else 0
    order = []
    for f in b.fields:
        order += [k for k in columns if k == f.name or (f.repeat and k.startswith(f.name + "_"))]
    out = np.zeros(n, [(k, np.asarray(columns[k]).dtype, np.asarray(columns[k]).shape[1:])
                       for k in order])
    for k in order:
        out[k] = columns[k]
    return out


def _grammar(fmt):
    from modelgram.runtime import registry
    return registry.get(fmt).grammar


def from_scene(scene: Scene, format: str = "ogre_mesh", name: str | None = None) -> Document:
    if format == "ogre_skeleton":
        return _skeleton_from_scene(scene)
    if format != "ogre_mesh":
        raise ModelgramError(f"modelgram.schemas.ogre.scene writes ogre_mesh and ogre_skeleton, "
                             f"not {format}")
    return _mesh_from_scene(scene, name)


def _mesh_from_scene(scene: Scene, name: str | None) -> Document:
    g = _grammar("ogre_mesh")
    vb, fb = g.binding("vertexbuffer", "vertex"), g.binding("faces", "face")
    ba = g.binding("boneassignments", "vertexboneassignment")
    if not scene.meshes:                         # the DTD's submeshes needs a submesh
        raise BuildError("the scene has no meshes: an Ogre mesh needs at least one submesh",
                         path="/meshes")
    subs, poses = [], []
    pose_of = {}                                 # (mesh, morph target) -> pose index
    for i, mesh in enumerate(scene.meshes):
        if mesh.primitive in ("points", "lines"):
            mesh = _unindexed(mesh)
        _check_finite(mesh, i)
        n = mesh.num_vertices
        cols = {"position": _short(mesh.positions)}
        flags = {"@positions": "true"}
        if mesh.normals is not None:
            cols["normal"] = _short(mesh.normals)
            flags["@normals"] = "true"
        if mesh.tangents is not None:
            cols["tangent"] = _short(mesh.tangents)
            flags["@tangents"] = "true"
            if cols["tangent"].shape[1] == 4:
                flags["@tangent_dimensions"] = "4"
        if mesh.bitangents is not None:
            cols["binormal"] = _short(mesh.bitangents)
            flags["@binormals"] = "true"
        sets = mesh.metadata.get("colour_sets") or ["colour_diffuse", "colour_specular"]
        for key, colour in zip(sets, mesh.colors[:2]):
            cols[key] = _short(colour)
            flags["@colours_" + key[len("colour_"):]] = "true"   # colours_diffuse, as the DTD
        for k, uv in enumerate(mesh.texcoords[:MAX_TEXTURE_COORD_SETS]):
            t = _short(flip_v(uv))              # back to Ogre's top-left origin
            cols[f"texcoord_{k}"] = t
            flags[f"@texture_coord_dimensions_{k}"] = f"float{t.shape[1]}"
        if mesh.texcoords:
            flags["@texture_coords"] = str(min(len(mesh.texcoords), MAX_TEXTURE_COORD_SETS))
        faces, op = _scene_faces(mesh)
        material = scene.materials[mesh.material].name if mesh.material is not None and \
            mesh.material < len(scene.materials) else "BaseWhite"
        sub = {"@material": material, "@usesharedvertices": "false",
               "@use32bitindexes": "true" if n > 65535 else "false", "@operationtype": op,
               "faces": [{"face": _table(fb, {"v": faces})}],
               "geometry": [{"vertexbuffer": [{**flags, "vertex": _table(vb, cols)}]}]}
        if mesh.skin is not None:
            j, w = np.asarray(mesh.skin.joints), _short(mesh.skin.weights)
            vi, slot = np.nonzero(w > 0)
            sub["boneassignments"] = [{"vertexboneassignment": _table(ba, {
                "vertexindex": vi.astype(np.int64), "boneindex": j[vi, slot].astype(np.int64),
                "weight": w[vi, slot]})}]
        subs.append(sub)
        for t, target in enumerate(mesh.morph_targets):
            if not target.relative:
                continue
            delta = _short(target.positions)
            moved = np.flatnonzero(np.any(delta != 0, axis=1))
            pb = g.binding("pose", "poseoffset")
            normals = np.full((len(moved), 3), np.nan) if target.normals is None else \
                _short(target.normals)[moved]
            pose_of[(i, t)] = len(poses)
            poses.append({"@target": "submesh", "@index": str(i), "@name": target.name,
                          "poseoffset": _table(pb, {"index": moved.astype(np.int64),
                                                    "offset": delta[moved], "normal": normals})})
    data: dict = {"submeshes": [{"submesh": subs}]}
    if scene.skeletons:
        base = name[:-len(".mesh")] if name and name.endswith(".mesh") else (name or "model")
        data["skeletonlink"] = [{"@name": f"{base}.skeleton"}]
    named = _unique_names([(i, m.name) for i, m in enumerate(scene.meshes)
                           if m.name and m.name != f"submesh{i}"])
    if named:
        data["submeshnames"] = [{"submeshname": [{"@name": nm, "@index": str(i)}
                                                 for i, nm in named]}]
    if poses:
        data["poses"] = [{"pose": poses}]
    animations = _morph_animations(scene, g, pose_of)
    if animations:
        data["animations"] = [{"animation": animations}]
    doc = Document("ogre_mesh", data)
    base = name[:-len(".mesh")] if name and name.endswith(".mesh") else (name or "model")
    companions = {}
    if scene.skeletons:
        companions[f"{base}.skeleton.xml"] = _skeleton_from_scene(scene)
    if scene.materials:                      # the submeshes' materials, in a script beside
        from modelgram.schemas.ogre.material_scene import script_document
        companions[f"{base}.material"] = script_document(scene.materials)
    if companions:
        doc.meta["companions"] = companions
    return doc


def _short(a) -> np.ndarray:
    """A float32 array as float64s of the shortest decimals that read back the same float32,
    so the file says 0.007262, not float64's 0.007261999882757664 (files ~1.7x smaller).
    Rounding to d = 1..9 significant digits, vectorised; other dtypes are widened as they are."""
    a = np.asarray(a)
    x = a.astype(np.float64)
    if a.dtype != np.float32 or not x.size:
        return x
    out = x.copy()
    todo = np.isfinite(x) & (x != 0)
    e = np.zeros_like(x)
    e[todo] = np.floor(np.log10(np.abs(x[todo])))
    with np.errstate(over="ignore", invalid="ignore"):
        for d in range(1, 10):                   # 9 digits always read back a float32
            m = d - 1 - e                         # decimal places
            scale = 10.0 ** np.abs(m)
            r = np.where(m >= 0, np.round(x * scale) / scale, np.round(x / scale) * scale)
            hit = todo & (r.astype(np.float32) == a)
            out[hit] = r[hit]
            todo &= ~hit
            if not todo.any():
                break
    return out


def _unique_names(named: list[tuple[int, str]]) -> list[tuple[int, str]]:
    """Ogre keeps submesh names in a map (Mesh::nameSubMesh): a name given twice names only
    the last submesh. A repeated name gets ".1", ".2", ... so every submesh keeps one."""
    used = {nm for _, nm in named}
    seen, out = set(), []
    for i, nm in named:
        if nm in seen:
            k = 1
            while f"{nm}.{k}" in used:
                k += 1
            nm = f"{nm}.{k}"
            used.add(nm)
        seen.add(nm)
        out.append((i, nm))
    return out


def _unindexed(mesh: Mesh) -> Mesh:
    """Points and lines with one vertex per index, in order: Ogre 1.12 ignores their faces and
    draws the vertices in order, older readers use the faces; written so, both agree."""
    import dataclasses
    order = np.asarray(mesh.faces, np.int64).ravel()

    def take(a):
        return None if a is None else np.asarray(a)[order]
    skin = None if mesh.skin is None else dataclasses.replace(
        mesh.skin, joints=take(mesh.skin.joints), weights=take(mesh.skin.weights))
    targets = [dataclasses.replace(t, positions=take(t.positions), normals=take(t.normals))
               for t in mesh.morph_targets]
    width = 1 if mesh.primitive == "points" else 2
    return dataclasses.replace(
        mesh, positions=take(mesh.positions), normals=take(mesh.normals),
        faces=np.arange(len(order)).reshape(-1, width), face_sizes=None,
        texcoords=[take(t) for t in mesh.texcoords], tangents=take(mesh.tangents),
        bitangents=take(mesh.bitangents), colors=[take(c) for c in mesh.colors],
        attributes={k: take(a) for k, a in mesh.attributes.items()}, morph_targets=targets,
        skin=skin)


def _check_finite(mesh: Mesh, index: int) -> None:
    """NaN in the document means an absent attribute: a NaN or infinite value would be
    written as nothing or as text Ogre cannot read."""
    arrays = [("positions", mesh.positions), ("normals", mesh.normals),
              ("tangents", mesh.tangents), ("bitangents", mesh.bitangents)]
    arrays += [(f"texcoords/{k}", t) for k, t in enumerate(mesh.texcoords)]
    arrays += [(f"colors/{k}", c) for k, c in enumerate(mesh.colors)]
    arrays += [(f"morph_targets/{k}/positions", t.positions)
               for k, t in enumerate(mesh.morph_targets)]
    if mesh.skin is not None:
        arrays.append(("skin/weights", mesh.skin.weights))
    for what, a in arrays:
        if a is not None and not np.isfinite(np.asarray(a, np.float64)).all():
            raise BuildError(f"mesh {index} ({mesh.name!r}) has {what} that are not finite; "
                             "Ogre XML has no spelling for them", path=f"/meshes/{index}/{what}")


def _scene_faces(mesh: Mesh) -> tuple[np.ndarray, str]:
    faces = np.asarray(mesh.faces, np.int64)
    if mesh.primitive == "points":
        return faces.reshape(-1, 1)[:, :1], "point_list"
    if mesh.primitive == "lines":
        return faces.reshape(-1, 2), "line_list"
    if mesh.face_sizes is not None:             # polygons: fans of triangles
        return faces.ravel()[fan_triangles(mesh.face_sizes)], "triangle_list"
    if faces.ndim == 2 and faces.shape[1] > 3:   # k-gons: fans
        return faces.ravel()[fan_triangles(np.full(len(faces), faces.shape[1]))], "triangle_list"
    return faces.reshape(-1, 3), "triangle_list"


def _morph_animations(scene: Scene, g, pose_of) -> list[dict]:
    """Pose tracks for the channels that weigh poses, morph tracks (a keyframe of absolute
    positions, and normals, a frame) for the channels that step through frames."""
    pr = g.binding("keyframe", "poseref")
    out = []
    for anim in scene.animations:
        tracks = []
        for ch in anim.channels:
            if not isinstance(ch, MorphChannel):
                continue
            if ch.weights is None and ch.targets is not None:
                tracks.append(_morph_track(scene, g, ch))
                continue
            if ch.weights is None:
                continue
            keyframes = []
            for k, t in enumerate(np.asarray(ch.times, np.float64).tolist()):
                w = np.asarray(ch.weights[k], np.float64)
                live = [j for j in np.flatnonzero(w != 0).tolist() if (ch.mesh, j) in pose_of]
                keyframes.append({"@time": repr(t), "poseref": _table(pr, {
                    "poseindex": np.array([pose_of[(ch.mesh, j)] for j in live], np.int64),
                    "influence": w[live]})})
            tracks.append({"@target": "submesh", "@index": str(ch.mesh), "@type": "pose",
                           "keyframes": [{"keyframe": keyframes}]})
        if tracks:
            out.append({"@name": anim.name, "@length": repr(float(anim.duration)),
                        "tracks": [{"track": tracks}]})
    return out


def _morph_track(scene: Scene, g, ch: MorphChannel) -> dict:
    mesh = scene.meshes[ch.mesh]
    pb, nb = g.binding("keyframe", "position"), g.binding("keyframe", "normal")
    keyframes = []
    for t, target in zip(np.asarray(ch.times, np.float64).tolist(),
                         np.asarray(ch.targets, np.int64).tolist()):
        frame = mesh.morph_targets[target]
        keyframe = {"@time": repr(t), "position": _table(pb, {"position": _short(frame.positions)})}
        if frame.normals is not None:
            keyframe["normal"] = _table(nb, {"normal": _short(frame.normals)})
        keyframes.append(keyframe)
    return {"@target": "submesh", "@index": str(ch.mesh), "@type": "morph",
            "keyframes": [{"keyframe": keyframes}]}


def _skeleton_from_scene(scene: Scene) -> Document:
    if not scene.skeletons:
        raise ModelgramError("the scene has no skeleton to write as an Ogre skeleton",
                             path="/skeletons")
    g = _grammar("ogre_skeleton")
    sk = scene.skeletons[0]
    n = len(sk.bones)
    parents = [b.parent for b in sk.bones]
    model = np.array([b.bind_matrix for b in sk.bones], np.float64).reshape(n, 4, 4)
    local = local_transforms(parents, model, inverse=True)
    _, q, scl = decompose_transforms(local)
    angle, axis = axis_angles_from_quaternions(q)
    names = [b.name for b in sk.bones]
    columns = {"id": np.arange(n, dtype=np.int64), "name": _strings(names),
               "position": local[:, :3, 3], "rotation_angle": angle, "rotation_axis": axis}
    if not np.allclose(scl, 1, atol=1e-6):
        columns["scale"] = scl
    bones = _table(g.binding("bones", "bone"), columns)
    pairs = [(names[j], names[p]) for j, p in enumerate(parents) if p >= 0]
    links = _table(g.binding("bonehierarchy", "boneparent"),
                   {"bone": _strings([c for c, _ in pairs]),
                    "parent": _strings([p for _, p in pairs])})
    data = {"@blendmode": "average", "bones": [{"bone": bones}],
            "bonehierarchy": [{"boneparent": links}]}
    kb = g.binding("keyframes", "keyframe")
    animations = []
    for anim in scene.animations:
        tracks = []
        for ch in anim.channels:
            if not isinstance(ch, NodeChannel) or ch.target != "bone" or not 0 <= ch.index < n:
                continue
            j, times = ch.index, np.asarray(ch.times, np.float64)
            cols = {"time": times}
            tr = ch.translations if ch.translations is not None else \
                np.broadcast_to(local[j, :3, 3], (len(times), 3))
            cols["translate"] = np.asarray(tr, np.float64) - local[j, :3, 3]
            rq = np.asarray(ch.rotations, np.float64) if ch.rotations is not None else \
                np.broadcast_to(q[j], (len(times), 4))
            a, ax = axis_angles_from_quaternions(multiply_quaternions(
                np.broadcast_to(conjugate_quaternions(q[j]), rq.shape), rq))
            cols["rotate_angle"], cols["rotate_axis"] = a, ax
            if ch.scales is not None:
                cols["scale"] = np.asarray(ch.scales, np.float64) / np.where(scl[j] == 0, 1, scl[j])
            tracks.append({"@bone": names[j], "keyframes": [{"keyframe": _table(kb, cols)}]})
        if tracks:
            animations.append({"@name": anim.name, "@length": repr(float(anim.duration)),
                               "tracks": [{"track": tracks}]})
    if animations:
        data["animations"] = [{"animation": animations}]
    return Document("ogre_skeleton", data)


def _strings(values) -> np.ndarray:
    return np.array(list(values), f"U{max((len(v) for v in values), default=1) or 1}")
