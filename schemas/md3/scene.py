"""Quake III md3 <-> scene.

Reading follows assimp's MD3 importer (code/AssetLib/MD3/MD3Loader.cpp) where it makes a
choice: first-frame geometry, v = 1 - t, each face's corner order, one material per surface
and the tags as nodes under the model's node. Writing follows id's q3data (GtkRadiant
tools/quake3/q3data/models.c): `xyz = (short)(v / MD3_XYZ_SCALE)` (truncation toward zero),
`NormalToLatLong`, st = (u, 1 - v), per frame the bounds of every surface's vertices, a local
origin of 0 and the radius of the farthest bounding-box corner, and its layout (header, frames,
tags, surfaces; in a surface shaders, triangles, st, xyznormals).

Axes stay as the file has them (Quake's right-handed Z-up, `metadata["up_axis"] = "z"`);
assimp rotates with its root node instead. md3 triangles are clockwise seen from the front
(on every corpus surface the stored normals agree with (v2 - v0) x (v1 - v0), never with
(v1 - v0) x (v2 - v0)), so scene faces are (c0, c2, c1): counter-clockwise, and corner for
corner what assimp 5.2 gives.

Tags are nodes. `to_scene` makes one node per tag, a child of the model's node (node 0, which
holds the meshes), with `metadata["md3_tag"] = True`. Its transform is the tag in frame 0, in
the scene's convention (4x4, column vectors): column k of the upper-left 3x3 is `axis[k]`,
the tag's x, y or z axis in model space, and the last column is `origin`, so
`transform @ (p, 1) = origin + p.x axis[0] + p.y axis[1] + p.z axis[2]`, where Quake III puts
a point given in the tag's space (`CG_PositionEntityOnTag`; assimp transposes the same way).
When the model has more than one frame, one Animation "frames" at FRAME_RATE plays them all:
a MorphChannel per mesh and a NodeChannel per tag (translations, rotations as xyzw
quaternions, and scales when an axis is not of unit length).

`from_scene` writes as tags the nodes marked `md3_tag` and every node a NodeChannel animates,
in node order, with their local transforms (so a tag belongs directly under the model's node),
frame f taking each channel's key f (or, when the channel has another number of keys, its last
key at or before f / frame rate).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from modelgram.runtime import registry
from modelgram.runtime.binary import dtype_of
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, LimitError, ModelgramError, ParseError
from modelgram.runtime.convert import QUANTISED, Holds
from modelgram.runtime.scene import (
    Animation, Material, Mesh, MorphChannel, MorphTarget, Node, NodeChannel, Scene, Texture,
)
from modelgram.runtime.scene.conditioners import TRIANGLES, refuse_unmet
from modelgram.runtime.scene.names import c_string
from modelgram.runtime.scene.quantize import latlong_codes, latlong_normals
from modelgram.runtime.scene.sampling import step_indices
from modelgram.runtime.scene.topology import flip_v, welded_normals
from modelgram.runtime.scene.transforms import (
    decompose_transforms, homogeneous, matrices_from_quaternions, normalised,
    rotations_and_scales,
)
from modelgram.runtime.validate import as_written
from modelgram.schemas.md3 import md3

# md3 stores no rate. Quake III plays player and weapon-hand frames at the rate each model's
# animation.cfg gives per animation; 15 frames per second is our default (stated in the note).
FRAME_RATE = 15.0
SCENE_TO_MD3 = [0, 2, 1]   # scene face (c0, c2, c1) <-> md3 triangle (c0, c1, c2); self-inverse
XYZ_RANGE = (np.iinfo(np.int16).min, np.iinfo(np.int16).max)
MAX_QPATH = 64
NEEDS = {"md3": (TRIANGLES,)}
# what md3 holds of a scene, for convert's plan (runtime/convert.py)
HOLDS = {"md3": Holds(
    texture_semantics=("diffuse",),
    frames_field="num_frames", uv_required=True,
    normals=QUANTISED, uv_sets=1, morph_frames=True, bakes=True, frame_animations=None,
    node_animations=None, split_by=("num_verts", "num_triangles"),
    notes={"normals": "latitude / longitude codes of 8 bits each",
           "materials": "as shader names (the diffuse texture's path, else the name); "
                        "colours are not kept",
           "frame_animations": "as one run of frames at the file's rate",
           "node_animations": "as tag frames"})}


# -- md3 -> scene --------------------------------------------------------------------------------

def to_scene(doc: Document) -> Scene:
    """One mesh per surface, in file order, its vertices the surface's vertices.

    Positions and normals are frame 0's (the document's views), every frame is also a
    MorphTarget named by the frame; texcoords[0] is (s, 1 - t) (the scene's UV origin is
    bottom-left, md3's t grows downward); faces are the triangles' corners (c0, c2, c1). Each
    surface gets a material named by its first shader (by the surface when it has none) with one
    diffuse Texture per shader. Node 0 is the model (named by the header, else the file) holding
    the meshes; the tags follow as its children (see the module docstring). A tag-only file
    (no surfaces) gives a scene with no meshes.

    metadata: source_format, up_axis "z", name and flags (header), num_skins, frame_names,
    frame_bounds (frames, 2, 3), frame_local_origins (frames, 3), frame_radii (frames,),
    frame_rate; each mesh's metadata["flags"] is its surface's flags and
    attributes["md3_normal_codes"] (n, frames) the packed normals as read, which from_scene
    keeps for normals left unchanged."""
    num_frames = _check_mappable(doc)
    frame_names = doc.view("frame_names")
    meshes, materials = [], []
    for i, surface in enumerate(doc["surfaces"]):
        positions, normals = doc.view("positions", i), doc.view("normals", i)
        st = surface["st"]["st"]
        uv = flip_v(st)                                                 # as assimp: 1.0f - v
        name = c_string(surface["name"])
        shaders = [c_string(n) for n in surface["shaders"]["name"].tolist()]
        codes = np.ascontiguousarray(surface["xyznormals"]["normal"].T)       # (n, frames)
        materials.append(Material(shaders[0] if shaders else name,
                                  textures=[Texture(path) for path in shaders],
                                  properties={} if shaders else {"md3_no_shader": True}))
        meshes.append(Mesh(name, positions[0], surface["triangles"]["indexes"][:, SCENE_TO_MD3],
                           normals=normals[0], texcoords=[uv], material=i,
                           attributes={"md3_normal_codes": codes},
                           morph_targets=[MorphTarget(n, p, v) for n, p, v in
                                          zip(frame_names, positions, normals)],
                           metadata={"flags": int(surface.get("flags", 0))}))

    model = c_string(doc.data.get("name", b""))
    node_name = model or (Path(doc.meta["source"]).stem if "source" in doc.meta else "md3")
    nodes = [Node(node_name, meshes=list(range(len(meshes))))]
    tags = doc["tags"]
    transforms = _tag_transforms(tags)                         # (frames, tags, 4, 4)
    for t, name in enumerate(doc.view("tag_names")):
        nodes.append(Node(name, parent=0, transform=transforms[0, t], metadata={"md3_tag": True}))

    animations = []
    if num_frames > 1:
        times = np.arange(num_frames) / FRAME_RATE
        channels = [MorphChannel(i, times, np.arange(num_frames)) for i in range(len(meshes))]
        _, quaternions, scales = decompose_transforms(transforms)
        for t in range(tags.shape[1]):
            unit = np.allclose(scales[:, t], 1, rtol=0, atol=1e-6)
            channels.append(NodeChannel("node", 1 + t, times, translations=transforms[:, t, :3, 3],
                                        rotations=quaternions[:, t],
                                        scales=None if unit else scales[:, t]))
        animations.append(Animation("frames", num_frames / FRAME_RATE, channels, FRAME_RATE))

    frames = doc["frames"]
    return Scene(meshes=meshes, materials=materials, nodes=nodes, animations=animations,
                 metadata={"source_format": "md3", "up_axis": "z", "name": model,
                           "flags": int(doc.data.get("flags", 0)),
                           "num_skins": int(doc.data.get("num_skins", 0)),
                           "frame_names": frame_names,
                           "frame_bounds": np.array(frames["bounds"]),
                           "frame_local_origins": np.array(frames["local_origin"]),
                           "frame_radii": np.array(frames["radius"]),
                           "frame_rate": FRAME_RATE})


def _check_mappable(doc: Document) -> int:
    """What the mapping follows must exist: a frame, each surface's frames, triangle corners
    within the surface. Anything else is the validator's business. Returns the frame count."""
    num_frames = len(doc["frames"])
    if not num_frames:
        raise ParseError("md3 has no frames, so nothing to map (Quake III refuses it too)",
                         path="/num_frames")
    for i, surface in enumerate(doc["surfaces"]):
        own = surface["xyznormals"].shape[0]
        if own != num_frames:
            raise ParseError(f"surface {i} has {own} frames, the model {num_frames}; md3 surfaces "
                             "share the model's frames", path=f"/surfaces/{i}/num_frames")
        indexes = surface["triangles"]["indexes"]
        bound = surface["xyznormals"].shape[1]
        bad = np.argwhere((indexes < 0) | (indexes >= bound))
        if len(bad):
            t, c = bad[0]
            raise ParseError(f"surface {i} triangle {t} corner {c}: index {indexes[t, c]} is not "
                             f"below num_verts {bound}",
                             path=f"/surfaces/{i}/triangles/{t}/indexes/{c}")
    return num_frames


def _tag_transforms(tags: np.ndarray) -> np.ndarray:
    """(frames, tags) md3 tags -> (frames, tags, 4, 4) float64 transforms: axis[k] is column k."""
    return homogeneous(np.swapaxes(tags["axis"], -1, -2), tags["origin"])


# -- scene -> md3 --------------------------------------------------------------------------------

def from_scene(scene: Scene, profile: str = "default") -> Document:
    """Encode the scene as q3data would, and check the document against md3's limits and rules
    under `profile`, raising LimitError (with the findings) before anything is written.

    Every mesh (triangles only) becomes a surface, in scene order. Its frames are its morph
    targets, or its positions as one frame "frame1"; all meshes must have the same number of
    frames. Each scene vertex is one md3 vertex, in order (q3data merges equal base vertices;
    we do not, so load then save keeps every count: tplgun.md3 holds 273 duplicates). xyz is
    `(short)(p * 64)`, truncated toward zero, and a coordinate outside -512 .. 511.984375 is
    refused (LimitError) rather than wrapped. Normals are each frame's own, or area-weighted
    over the triangles welded by position (so UV seams do not crease them), encoded with
    NormalToLatLong, except that an unchanged normal read from md3 keeps its code (see
    `_normal_codes`); st = (u, 1 - v). Shaders are the diffuse
    texture paths of the mesh's material, or its name when it has none (a material made from a
    shaderless surface, `properties["md3_no_shader"]`, gives none). Surface flags come from
    `mesh.metadata["flags"]`.

    Frames: names from the first mesh's morph targets (else `metadata["frame_names"]`, else
    frame1, frame2 ...; 15 bytes kept); bounds over all surfaces' vertices of the frame, local
    origin 0 and radius the length of the farthest bounding-box corner, as q3data computes them.
    A scene without meshes (a tag-only model) keeps `metadata["frame_bounds"]`,
    `["frame_local_origins"]` and `["frame_radii"]` when they have a row per frame (zeros
    otherwise), and has as many frames as its longest tag channel (or its frame_names).

    Tags: see the module docstring. Header: `metadata["name"]`, `["flags"]`, `["num_skins"]`.
    Model, surface, shader and tag names longer than 63 bytes are refused (MAX_QPATH)."""
    spec = registry.get("md3")
    if profile not in spec.profiles:
        raise ModelgramError(f"md3 has no profile {profile!r} (it has {', '.join(spec.profiles)})")
    refuse_unmet(scene, NEEDS["md3"], "md3")
    meshes = [_checked_faces(scene, i) for i in range(len(scene.meshes))]
    shapes = [_frames(m, i) for i, m in enumerate(meshes)]
    counts = sorted({len(positions) for positions, _ in shapes})
    if len(counts) > 1:
        per_mesh = ", ".join(f"mesh {i} ({m.name!r}) {len(p)}" for i, (m, (p, _)) in
                             enumerate(zip(meshes, shapes)))
        raise BuildError("md3 surfaces share the model's frames, but the meshes have different "
                         f"numbers of frames (morph targets): {per_mesh}", path="/meshes")
    tag_nodes = _tag_nodes(scene)
    num_frames = counts[0] if counts else _tagged_frame_count(scene, tag_nodes)

    surfaces = [_surface(scene, m, i, positions, normals)
                for i, (m, (positions, normals)) in enumerate(zip(meshes, shapes))]
    frames = _frame_records(scene, meshes, [positions for positions, _ in shapes], num_frames)
    name = scene.metadata.get("name")
    doc = Document("md3", {
        "version": 15,
        "name": _qpath(name if isinstance(name, str) else "", "model name",
                       "/metadata/name").ljust(MAX_QPATH, b"\0"),
        "flags": _int(scene.metadata.get("flags")),
        "num_skins": _int(scene.metadata.get("num_skins")),
        "frames": frames,
        "tags": _tag_records(scene, tag_nodes, num_frames),
        "surfaces": surfaces,
    })
    return as_written(spec, doc, profile)


def _checked_faces(scene: Scene, index: int) -> Mesh:
    m = scene.meshes[index]
    if m.faces.size and (m.faces.min() < 0 or m.faces.max() >= m.num_vertices):
        raise BuildError(f"mesh {index} faces index vertices outside 0..{m.num_vertices - 1}",
                         path=f"/meshes/{index}/faces")
    return m


def _frames(m: Mesh, index: int) -> tuple[np.ndarray, list[np.ndarray | None]]:
    """(frames, n, 3) float32 positions and each frame's normals (None where to compute them)."""
    targets = m.morph_targets or [MorphTarget("frame1", m.positions, m.normals)]
    for k, t in enumerate(targets):
        if t.positions.shape != m.positions.shape:
            raise BuildError(f"mesh {index} morph target {k} ({t.name!r}) has {len(t.positions)} "
                             f"vertices, its mesh {m.num_vertices}",
                             path=f"/meshes/{index}/morph_targets/{k}")
        if t.normals is not None and t.normals.shape != m.positions.shape:
            raise BuildError(f"mesh {index} morph target {k} ({t.name!r}) has {len(t.normals)} "
                             f"normals for {m.num_vertices} vertices",
                             path=f"/meshes/{index}/morph_targets/{k}/normals")
    positions = np.stack([t.positions + m.positions if t.relative else t.positions
                          for t in targets]).astype(np.float32)
    where = f"/meshes/{index}/" + ("morph_targets" if m.morph_targets else "positions")
    if not np.all(np.isfinite(positions)):
        raise BuildError(f"mesh {index} ({m.name!r}) has positions that are not finite", path=where)
    # Relative targets' normal offsets have no agreed meaning: their normals are recomputed.
    normals = [None if t.relative else t.normals for t in targets]
    if any(n is not None and not np.all(np.isfinite(n)) for n in normals):
        raise BuildError(f"mesh {index} ({m.name!r}) has normals that are not finite", path=where)
    return positions, normals


def _surface(scene: Scene, m: Mesh, index: int, positions: np.ndarray, normals: list) -> dict:
    """One surface; its vertices are the mesh's, in order."""
    xyznormals = np.zeros(positions.shape[:2], dtype_of(md3.md3XyzNormal_t))
    xyznormals["xyz"] = _xyz_codes(positions, m, index)
    xyznormals["normal"] = _normal_codes(m, positions, normals)
    triangles = np.zeros(m.num_faces, dtype_of(md3.md3Triangle_t))
    triangles["indexes"] = m.faces[:, SCENE_TO_MD3]
    st = np.zeros(m.num_vertices, dtype_of(md3.md3St_t))
    if m.texcoords:
        st["st"] = flip_v(m.texcoords[0][:, :2].astype(np.float32))
    names = _shader_names(scene, m, index)
    shaders = np.zeros(len(names), dtype_of(md3.md3Shader_t))
    shaders["name"] = names
    return {"ident": b"IDP3",
            "name": _qpath(m.name, "surface name", f"/meshes/{index}/name").ljust(MAX_QPATH, b"\0"),
            "flags": _int(m.metadata.get("flags")),
            "shaders": shaders, "triangles": triangles, "st": st, "xyznormals": xyznormals}


def _normal_codes(m: Mesh, positions: np.ndarray, normals: list) -> np.ndarray:
    """(frames, n) packed normals: NormalToLatLong of each unit normal, except that a normal
    still equal, bit for bit, to the decoding of the code it was read from keeps that code
    (`mesh.attributes["md3_normal_codes"]`, (n, frames)). md3's encode and decode scales differ,
    so re-encoding a decoded normal moves its code by a step: without this, every load and save
    would turn every normal by about a degree."""
    codes = latlong_codes(_unit_normals(positions, normals, m.faces))
    read = m.attributes.get("md3_normal_codes")
    if read is None or np.shape(read) != (m.num_vertices, len(normals)):
        return codes
    read = np.asarray(read, np.uint16).T
    decoded = latlong_normals(read)
    frames = [f for f, given in enumerate(normals) if given is not None]
    if frames:                       # every frame at once
        given = np.stack([normals[f] for f in frames])
        same = np.all(decoded[frames] == given, axis=-1)
        codes[frames] = np.where(same, read[frames], codes[frames])
    return codes


def _xyz_codes(positions: np.ndarray, m: Mesh, index: int) -> np.ndarray:
    """q3data's `(short)(v / MD3_XYZ_SCALE)`: float32 v times 64 (exact), truncated toward zero;
    what would not fit an int16 is refused here, before any cast could wrap it."""
    codes = np.trunc(positions.astype(np.float64) / md3.MD3_XYZ_SCALE)
    bad = (codes < XYZ_RANGE[0]) | (codes > XYZ_RANGE[1])
    if np.any(bad):
        f, v, k = (int(i) for i in np.argwhere(bad)[0])
        low, high = XYZ_RANGE[0] * md3.MD3_XYZ_SCALE, XYZ_RANGE[1] * md3.MD3_XYZ_SCALE
        where = f"/meshes/{index}/" + (f"morph_targets/{f}/positions/{v}/{k}" if m.morph_targets
                                       else f"positions/{v}/{k}")
        raise LimitError(f"mesh {index} ({m.name!r}): {int(np.count_nonzero(bad))} coordinates are "
                         f"outside md3's range {low:g} .. {high:g} (int16 x 1/64), the first "
                         f"{positions[f, v, k]:g} (frame {f}, vertex {v}, axis {'xyz'[k]})",
                         path=where)
    return codes.astype(np.int16)


def _unit_normals(positions: np.ndarray, normals: list, faces: np.ndarray) -> np.ndarray:
    """(frames, n, 3) unit normals: the given ones normalised, the missing ones area-weighted
    over the faces welded by position (vertices equal in every frame share their normal)."""
    out = np.zeros(positions.shape, np.float64)
    missing = [f for f, n in enumerate(normals) if n is None]
    if missing and positions.shape[1]:
        out[missing] = welded_normals(positions[missing], faces,
                                      weld_by=positions.transpose(1, 0, 2))
    for f, n in enumerate(normals):
        if n is not None:
            out[f] = n
    return normalised(out)


def _shader_names(scene: Scene, m: Mesh, index: int) -> list[bytes]:
    material = scene.material_of(m)
    if material is None:
        return []
    names = [t.path for t in material.textures if t.semantic == "diffuse"]
    if not names and not material.properties.get("md3_no_shader"):
        names = [material.name]
    return [_qpath(n, "shader name", f"/materials/{m.material}") for n in names]


def _int(value) -> int:
    """A header integer from metadata: 0 unless the metadata holds an int."""
    return int(value) if isinstance(value, (int, np.integer)) and not isinstance(value, bool) else 0


def _qpath(text: str, what: str, path: str) -> bytes:
    raw = text.encode("latin-1", "replace")
    if len(raw) >= MAX_QPATH:
        raise LimitError(f"{what} {text!r} is {len(raw)} bytes; md3 holds 63 and a NUL (MAX_QPATH)",
                         path=path)
    return raw


def _frame_records(scene: Scene, meshes: list[Mesh], positions: list[np.ndarray],
                   num_frames: int) -> np.ndarray:
    frames = np.zeros(num_frames, dtype_of(md3.md3Frame_t))
    names = _frame_names(scene, meshes, num_frames)
    frames["name"] = [n.encode("latin-1", "replace")[:15] for n in names]     # 15 and a NUL
    everything = np.concatenate(positions, axis=1) if positions else np.zeros((num_frames, 0, 3))
    if everything.shape[1]:
        frames["bounds"][:, 0] = everything.min(axis=1)          # q3data: AddPointToBounds
        frames["bounds"][:, 1] = everything.max(axis=1)
    elif not meshes:
        for key, field in (("frame_bounds", "bounds"), ("frame_local_origins", "local_origin"),
                           ("frame_radii", "radius")):
            given = scene.metadata.get(key)
            if given is not None and np.shape(given) == frames[field].shape:
                frames[field] = given
        return frames
    # q3data: localOrigin 0, radius the longest of the eight corners of the bounds.
    corner = (np.arange(8)[:, None] >> np.arange(3)) & 1                    # (8, 3) of 0/1
    corners = frames["bounds"].astype(np.float64)[:, corner, np.arange(3)]  # (frames, 8, 3)
    frames["radius"] = np.linalg.norm(corners, axis=-1).max(axis=-1)
    return frames


def _frame_names(scene: Scene, meshes: list[Mesh], num_frames: int) -> list[str]:
    if meshes and meshes[0].morph_targets:
        return [t.name for t in meshes[0].morph_targets]
    names = scene.metadata.get("frame_names")
    if isinstance(names, (list, tuple)) and len(names) == num_frames:
        return [str(n) for n in names]
    return [f"frame{k + 1}" for k in range(num_frames)]


def _tag_nodes(scene: Scene) -> list[int]:
    animated = {c.index for a in scene.animations for c in a.channels
                if isinstance(c, NodeChannel) and c.target == "node"}
    return [i for i, n in enumerate(scene.nodes) if n.metadata.get("md3_tag") or i in animated]


def _channel(scene: Scene, node: int) -> tuple[Animation, NodeChannel] | None:
    for a in scene.animations:
        for c in a.channels:
            if isinstance(c, NodeChannel) and c.target == "node" and c.index == node \
                    and len(c.times):
                return a, c
    return None


def _tagged_frame_count(scene: Scene, tag_nodes: list[int]) -> int:
    """Frames of a scene without meshes: its longest tag channel, else its frame names, else 1."""
    keys = [len(found[1].times) for i in tag_nodes if (found := _channel(scene, i))]
    if keys:
        return max(keys)
    names = scene.metadata.get("frame_names")
    return len(names) if isinstance(names, (list, tuple)) and names else 1


def _tag_records(scene: Scene, tag_nodes: list[int], num_frames: int) -> np.ndarray:
    tags = np.zeros((num_frames, len(tag_nodes)), dtype_of(md3.md3Tag_t))
    for t, index in enumerate(tag_nodes):
        node = scene.nodes[index]
        tags["name"][:, t] = _qpath(node.name, "tag name", f"/nodes/{index}/name")
        origins, linear = _tag_frames(scene, index, num_frames)
        tags["origin"][:, t] = origins
        tags["axis"][:, t] = np.swapaxes(linear, -1, -2)          # axis[k] is column k
    return tags


def _tag_frames(scene: Scene, index: int, num_frames: int) -> tuple[np.ndarray, np.ndarray]:
    """(frames, 3) origins and (frames, 3, 3) linear parts of a tag node: its transform, with
    what its channel animates replaced key by key."""
    base = np.asarray(scene.nodes[index].transform, np.float64)
    origins = np.repeat(base[None, :3, 3], num_frames, axis=0)
    linear = np.repeat(base[None, :3, :3], num_frames, axis=0)
    found = _channel(scene, index)
    if found is None:
        return origins, linear
    animation, channel = found
    keys = _key_of_frame(np.asarray(channel.times, np.float64), num_frames,
                         animation.frame_rate or FRAME_RATE)
    if channel.translations is not None:
        origins = np.asarray(channel.translations, np.float64)[keys]
    if channel.rotations is not None or channel.scales is not None:
        rotation, scale = rotations_and_scales(base)
        rotations = np.repeat(rotation[None], num_frames, axis=0) if channel.rotations is None \
            else matrices_from_quaternions(np.asarray(channel.rotations)[keys])
        scales = np.repeat(scale[None], num_frames, axis=0) if channel.scales is None \
            else np.asarray(channel.scales, np.float64)[keys]
        linear = rotations * scales[:, None, :]
    return origins, linear


def _key_of_frame(times: np.ndarray, num_frames: int, rate: float) -> np.ndarray:
    """Key f for frame f when there is a key per frame; else the last key at or before f / rate."""
    if len(times) == num_frames:
        return np.arange(num_frames)
    return step_indices(times, np.arange(num_frames) / rate)
