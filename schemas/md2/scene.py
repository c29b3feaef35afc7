"""Quake II md2 <-> scene.

Reading follows assimp's MD2 importer (code/AssetLib/MD2/MD2Loader.cpp) where it makes a
choice: first-frame geometry, v = 1 - t / skinheight, and face windings. Writing follows id's
qdata (Quake-2-Tools qdata/models.c): per-frame packing, best-dot normals, st rounding, the
half-texel glcmd coordinates and the greedy strips and fans.

Axes stay as the file has them (Quake's right-handed Z-up); assimp rotates with its root node.
md2 triangles are clockwise seen from the front (qdata's face normal is (v0-v1) x (v2-v1)), so
scene faces list each triangle's corners reversed, (c2, c1, c0), exactly as assimp 5.2 does:
fronts are counter-clockwise and the corner order matches assimp's face for face.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from modelgram.runtime import registry
from modelgram.runtime.binary import dtype_of, encode_runs
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, LimitError, ModelgramError, ParseError
from modelgram.runtime.convert import QUANTISED, Holds
from modelgram.runtime.scene import (
    DEFAULT_MATERIAL, Animation, Material, Mesh, MorphChannel, MorphTarget, Node, Scene, Texture,
)
from modelgram.runtime.scene.conditioners import TRIANGLES, refuse_unmet
from modelgram.runtime.scene.names import c_string
from modelgram.runtime.scene.posing import named_ranges
from modelgram.runtime.scene.quantize import nearest_direction, pack_in_bounds
from modelgram.runtime.scene.topology import (
    first_seen_unique, flip_v, group_sums, strips_and_fans, vertex_normals, weld_index_rows,
)
from modelgram.runtime.validate import as_written
from modelgram.schemas.md2 import md2

FRAME_RATE = 10.0               # Quake II's server runs at 10 Hz and steps one frame a tick
DEFAULT_SKIN_SIZE = (256, 256)  # when neither the caller nor the scene gives one
NEEDS = {"md2": (TRIANGLES,)}
# what md2 holds of a scene, for convert's plan (runtime/convert.py)
HOLDS = {"md2": Holds(
    texture_semantics=("diffuse",),
    frames_field="num_frames", uv_required=True, mesh_names="after the file",
    meshes=1, empty_meshes=False, normals=QUANTISED, uv_sets=1, morph_frames=True, bakes=True,
    merges=True,
    frame_animations=None,
    notes={"normals": "the nearest of Quake II's 162 directions, one a position",
           "materials": "as skin paths (the mesh's material's diffuse textures); names and "
                        "colours are not kept",
           "frame_animations": "as frame names (name + number); their times are not kept",
           "uv_sets": "rounded to whole pixels of the skin"})}


# -- md2 -> scene --------------------------------------------------------------------------------

def to_scene(doc: Document) -> Scene:
    """One mesh whose vertices are the distinct (index_xyz, index_st) corners of the triangles.

    Positions and normals come from frame 0, every frame is also a MorphTarget (named by the
    frame) and frames named alike but for trailing digits (stand01..stand40) form an Animation
    at 10 frames per second. texcoords[0] is (s / skinwidth, 1 - t / skinheight): the scene's UV
    origin is bottom-left, md2's t grows downward. The material is named by the first skin and
    holds one diffuse Texture per skin."""
    _check_mappable(doc)
    tris = doc["tris"]
    corners = np.stack([tris["index_xyz"], tris["index_st"]], axis=-1).reshape(-1, 2)
    corner_vertex, first = weld_index_rows(corners.T)
    xyz, st = corners[first, 0], corners[first, 1]
    faces = corner_vertex.reshape(-1, 3)[:, ::-1]       # clockwise md2 -> counter-clockwise

    if np.array_equal(xyz, np.arange(doc["frames"]["verts"].shape[1])):
        xyz = slice(None)       # every vertex once, in file order (no seams): nothing to pick
    positions = doc.view("positions")[:, xyz]       # floats pick faster than 3-byte codes
    normals = doc.view("normals", vertices=xyz)
    # A zero skin size divides by 1, as assimp does.
    width, height = (np.float32(doc[k] or 1) for k in ("skinwidth", "skinheight"))
    uv = flip_v(np.stack([doc["st"]["s"][st] / width, doc["st"]["t"][st] / height], axis=1))

    frame_names = [c_string(n) for n in doc["frames"]["name"].tolist()]
    skin_names = [c_string(n) for n in doc["skins"].tolist()]
    name = Path(doc.meta["source"]).stem if "source" in doc.meta else "md2"
    mesh = Mesh(name, positions[0], faces, normals=normals[0], texcoords=[uv], material=0,
                morph_targets=[MorphTarget(n, p, v) for n, p, v in
                               zip(frame_names, positions, normals)])
    material = Material(skin_names[0] if skin_names else DEFAULT_MATERIAL,
                        textures=[Texture(path) for path in skin_names])
    return Scene(meshes=[mesh], materials=[material], nodes=[Node(name, meshes=[0])],
                 animations=_animations(frame_names),
                 metadata={"source_format": "md2", "up_axis": "z",
                           "skinwidth": int(doc["skinwidth"]), "skinheight": int(doc["skinheight"]),
                           "skin_names": skin_names, "frame_names": frame_names})


def _check_mappable(doc: Document) -> None:
    """Indices the mapping follows must exist; anything else is the validator's business."""
    frames, tris = doc["frames"], doc["tris"]
    if not len(frames):
        raise ParseError("md2 has no frames, so no positions to map", path="/frames")
    for field, bound in (("index_xyz", frames["verts"].shape[1]), ("index_st", len(doc["st"]))):
        bad = np.argwhere((tris[field] < 0) | (tris[field] >= bound))
        if len(bad):
            t, c = bad[0]
            raise ParseError(f"triangle {t} corner {c}: {field} is {tris[field][t, c]}, "
                             f"not below {bound}", path=f"/tris/{t}/{field}/{c}")


def _animations(frame_names: list[str]) -> list[Animation]:
    out = []
    for r in named_ranges(frame_names):
        targets = np.arange(r.first, r.first + r.count)
        out.append(Animation(r.name, r.count / FRAME_RATE,
                             [MorphChannel(0, np.arange(r.count) / FRAME_RATE, targets)], FRAME_RATE))
    return out


# -- scene -> md2 --------------------------------------------------------------------------------

def from_scene(scene: Scene, mesh: int = 0, skin_size: tuple[int, int] | None = None,
               profile: str = "default") -> Document:
    """Encode one triangle mesh as qdata would, and check it against md2's limits and rules
    under `profile` (raising LimitError, with the findings, before anything is written).

    Frames are the mesh's morph targets, or its positions as one frame "frame1"; each frame's
    normals are its own, or area-weighted over the welded triangles (so texture seams do not
    crease them). Vertices identical
    in every frame share an xyz entry (in scene vertex order) and corners with the same pixel
    st share an st entry (numbered by first use, as qdata does), so reading and writing a file
    keeps its counts. The skin size is `skin_size`, else the scene's skinwidth/skinheight
    metadata, else 256 x 256; skins are the diffuse textures of the mesh's material."""
    spec = registry.get("md2")
    if profile not in spec.profiles:
        raise ModelgramError(f"md2 has no profile {profile!r} (it has {', '.join(spec.profiles)})")
    m = _triangle_mesh(scene, mesh)
    width, height = _skin_size(scene, skin_size)
    positions, normals, frame_names = _frames(m)
    md2_faces = m.faces[:, ::-1]                        # back to md2's clockwise corners

    xyz_of_vertex, xyz_first = first_seen_unique(positions.transpose(1, 0, 2))
    pixels = _st_pixels(m, width, height)
    st_of_corner, st_first = first_seen_unique(pixels[md2_faces.ravel()])
    st_px = pixels[md2_faces.ravel()[st_first]]
    index_xyz, index_st = xyz_of_vertex[md2_faces], st_of_corner.reshape(-1, 3)

    codes, scale, translate = pack_in_bounds(positions[:, xyz_first])
    normal_sums = _xyz_normals(normals, positions[:, xyz_first], xyz_of_vertex, index_xyz[:, ::-1])
    frames = np.zeros(len(codes), dtype_of(md2.daliasframe_t, {"num_xyz": codes.shape[1]}))
    frames["scale"], frames["translate"] = scale, translate
    frames["name"] = [n.encode("latin-1", "replace")[:15] for n in frame_names]
    frames["verts"]["v"] = codes
    frames["verts"]["lightnormalindex"] = nearest_direction(normal_sums, md2.NORMALS)

    st = np.zeros(len(st_px), dtype_of(md2.dstvert_t))
    st["s"], st["t"] = st_px[:, 0], st_px[:, 1]
    tris = np.zeros(len(md2_faces), dtype_of(md2.dtriangle_t))
    tris["index_xyz"], tris["index_st"] = index_xyz, index_st
    doc = Document("md2", {"skinwidth": width, "skinheight": height,
                           "skins": _skins(scene, m), "st": st, "tris": tris, "frames": frames,
                           "glcmds": _gl_commands(index_xyz, index_st, st_px, width, height)})
    return as_written(spec, doc, profile, f"mesh {mesh}")


def _triangle_mesh(scene: Scene, index: int) -> Mesh:
    if not 0 <= index < len(scene.meshes):
        raise ModelgramError(f"the scene has {len(scene.meshes)} meshes, no mesh {index}",
                             path="/meshes")
    refuse_unmet(scene, NEEDS["md2"], "md2", [index])
    m = scene.meshes[index]
    if not m.num_faces:
        raise BuildError(f"mesh {index} ({m.name!r}) has no triangles; md2 needs at least one",
                         path=f"/meshes/{index}/faces")
    if m.faces.min() < 0 or m.faces.max() >= m.num_vertices:
        raise BuildError(f"mesh {index} faces index vertices outside 0..{m.num_vertices - 1}",
                         path=f"/meshes/{index}/faces")
    return m


def _skin_size(scene: Scene, skin_size) -> tuple[int, int]:
    if skin_size is None:
        skin_size = scene.metadata.get("skinwidth"), scene.metadata.get("skinheight")
        if not all(skin_size):
            return DEFAULT_SKIN_SIZE
    width, height = (int(n) for n in skin_size)
    if width <= 0 or height <= 0:
        raise BuildError(f"skin size must be positive, not {width} x {height}")
    return width, height


def _frames(m: Mesh) -> tuple[np.ndarray, list[np.ndarray | None], list[str]]:
    """(frames, n, 3) positions, each frame's normals (None where to compute them), names."""
    targets = m.morph_targets or [MorphTarget("frame1", m.positions, m.normals)]
    for i, t in enumerate(targets):
        if t.positions.shape != m.positions.shape:
            raise BuildError(f"morph target {i} ({t.name!r}) has {len(t.positions)} vertices, "
                             f"its mesh {m.num_vertices}", path=f"/morph_targets/{i}")
    positions = np.stack([t.positions + m.positions if t.relative else t.positions
                          for t in targets])
    if not np.all(np.isfinite(positions)):
        raise BuildError(f"mesh {m.name!r} has positions that are not finite", path="/positions")
    # Relative targets' normal offsets have no agreed meaning: their normals are recomputed.
    normals = [None if t.relative else t.normals for t in targets]
    return positions, normals, [t.name for t in targets]


def _xyz_normals(normals, xyz_positions, xyz_of_vertex, xyz_faces) -> np.ndarray:
    """(frames, num_xyz, 3) normal directions of the xyz entries: the sum of the given normals
    of the vertices sharing an entry (qdata averages; the best dot needs only the direction),
    or area-weighted over the welded faces, so that texture seams do not crease them."""
    out = np.zeros(xyz_positions.shape, np.float64)
    missing = [i for i, n in enumerate(normals) if n is None]
    if missing:
        out[missing] = vertex_normals(xyz_positions[missing], xyz_faces)
    given = [i for i, n in enumerate(normals) if n is not None]
    if given:
        out[given] = group_sums(np.stack([normals[i] for i in given]).astype(np.float64),
                                xyz_of_vertex, out.shape[-2])
    return out


def _st_pixels(m: Mesh, width: int, height: int) -> np.ndarray:
    """(n, 2) pixel st: rounded to the nearest pixel like qdata's Q_rint, t grown downward."""
    if not m.texcoords:
        return np.zeros((m.num_vertices, 2), np.int64)
    st = flip_v(m.texcoords[0][:, :2].astype(np.float64))
    pixels = np.floor(st * (width, height) + 0.5)
    if not np.all(np.isfinite(pixels)) or np.any(np.abs(pixels) > np.iinfo(np.int16).max):
        raise BuildError("texcoords[0] must be finite and within the int16 range of md2's pixel "
                         f"st (skin {width} x {height})", path="/texcoords/0")
    return pixels.astype(np.int64)


def _skins(scene: Scene, m: Mesh) -> np.ndarray:
    material = scene.material_of(m)
    names = [t.path.encode("latin-1", "replace") for t in (material.textures if material else ())
             if t.semantic == "diffuse"]
    for n in names:
        if len(n) > 63:
            raise LimitError(f"skin path {n.decode('latin-1')!r} is {len(n)} bytes; md2 holds 63 "
                             "and a NUL (MAX_SKINNAME)", path="/skins")
    return np.array(names, "S64")


def _gl_commands(index_xyz, index_st, st_px, width, height) -> np.ndarray:
    # A GL vertex is an (xyz, st) pair: runs join triangles only across edges of equal pairs.
    num_st = len(st_px)
    runs = strips_and_fans(index_xyz.astype(np.int64) * num_st + index_st)
    keys = np.concatenate([r.vertices for r in runs])
    items = np.zeros(len(keys), dtype_of(md2.glcmd_vertex_t))
    st = keys % num_st
    items["s"] = (st_px[st, 0] + 0.5) / width          # qdata's half-texel centres
    items["t"] = (st_px[st, 1] + 0.5) / height
    items["index_xyz"] = keys // num_st
    ends = np.cumsum([len(r.vertices) for r in runs])[:-1]
    return encode_runs(md2.glcmds, [(r.kind, part) for r, part in zip(runs, np.split(items, ends))])
