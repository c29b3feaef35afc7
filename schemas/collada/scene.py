"""COLLADA <-> scene (reading here; writing in write.py, re-exported at the end).

Geometry: one scene Mesh per primitive element (`<triangles>`, `<polylist>`, `<polygons>`,
`<tristrips>`, `<trifans>`, `<lines>`, `<linestrips>`) of each `<geometry>`'s `<mesh>`, its
material symbol kept (`metadata["collada_material"]`). A primitive's `<p>` holds, per vertex,
one index per input offset; corners whose index tuples agree (over every offset an input
reads) are one scene vertex (`weld_index_rows`, vectorised). Each input's source is read
through its accessor (offset, stride, the named params only, as the specification says);
a `VERTEX` input stands for every input of `<vertices>`, at its offset. Polygons stay
polygons (`face_sizes`) unless all are triangles; strips and fans become triangles with
OpenGL's windings; lines and line strips become 2-vertex segments.

Scene: the visual scene `<scene>/<instance_visual_scene>` names (else the first), as a root
node with the node tree below it; every transform element of a node in document order
(matrix row-major, translate, rotate in degrees about an axis, scale, lookat, skew);
`instance_geometry` (its `bind_material` maps a primitive's symbol to a material),
`instance_node` (the library node's tree copied under the instancing node),
`instance_controller` (the skin's or morph's base geometry as meshes of its own, skinned and
morphed by motion.py, which then reads the animations), `instance_camera` /
`instance_light` (optics.py). `<ph>` holes are bridged into their polygon and triangulated.
`asset/up_axis` and `asset/unit` go to `scene.metadata`, nothing converted.

Materials: each `<material>` of `library_materials` in order, through its effect's
profile_COMMON technique (constant / lambert / phong / blinn): colours, shininess,
transparency; a `<texture>` names a sampler2D newparam -> its surface newparam -> the
surface's image (1.4), or the sampler's instance_image (1.5), or an image id directly (as
some exporters write); the image's init_from is the texture's path.
Facts and decisions: spec_notes/collada.md ("The scene").
"""

from __future__ import annotations

import dataclasses

import numpy as np

from modelgram.runtime.document import Document
from modelgram.runtime.scene import Material, Mesh, Node, Scene, Texture, hostile_numbers
from modelgram.runtime.scene.topology import bridge_holes, triangulate, weld_index_rows
from modelgram.runtime.xml import child as first, children as items, in_order
from modelgram.schemas.collada import motion, optics
from modelgram.schemas.collada.motion import floats
from modelgram.schemas.collada.rules import fragment, ids_of, integer

PRIMITIVES = ("triangles", "polylist", "polygons", "tristrips", "trifans", "lines",
              "linestrips")
TRANSFORMS = ("matrix", "translate", "rotate", "scale", "lookat", "skew")
ARRAYS = ("float_array", "int_array", "bool_array")
MAX_INSTANCE_DEPTH = 32       # instance_node chains (a node instancing itself would not end)


# ---------------------------------------------------------------------------------------------
# small readers

def _text(d: dict | None) -> str:
    text = d.get("#text") if isinstance(d, dict) else None
    return text.strip() if isinstance(text, str) else ""


def _element(ids: dict, uri) -> dict | None:
    found = ids.get(fragment(uri) or "")
    return found[1] if found else None


def source_columns(ids: dict, uri) -> np.ndarray | None:
    """The (count, named params) float64 values of the source a URI names, read through its
    accessor: element i's param j is array[offset + i * stride + j's place]. An unnamed param
    is skipped (COLLADA 1.4.1, "accessor"); values past the array are NaN (the
    COLLADA_ACCESSOR_RANGE rule reports them)."""
    d = _element(ids, uri)
    accessor = first(first(d, "technique_common"), "accessor")
    if accessor is None:
        return None
    array = next((first(d, a) for a in ARRAYS if first(d, a) is not None), None)
    if array is None:                                   # the accessor's own @source
        array = _element(ids, accessor.get("@source"))
    values = array.get("#text") if isinstance(array, dict) else None
    if not isinstance(values, np.ndarray) or values.dtype.kind not in "fiub":
        return None
    count = integer(accessor, "count") or 0
    params = items(accessor, "param")
    stride = integer(accessor, "stride", 1) or 1
    offset = integer(accessor, "offset", 0) or 0
    places = np.array([j for j, p in enumerate(params) if p.get("@name")] or
                      ([] if params else [0]), np.int64)
    if count < 0 or offset < 0 or stride < 0:
        return None
    # elements past the array are NaN whatever the count says: make no more of them than it
    # holds (a count of 10^9 in a hostile file allocates nothing)
    count = min(count, max(0, -(-(len(values) - offset) // stride)))
    values = values.astype(np.float64, copy=False)
    if offset == 0 and len(places) == stride and count * stride <= len(values) and \
            (places == np.arange(stride)).all():
        return values[:count * stride].reshape(count, stride)   # every param, packed: a view
    at = offset + np.arange(count, dtype=np.int64)[:, None] * stride + places[None, :]
    inside = (at >= 0) & (at < len(values))
    return np.where(inside, values[np.clip(at, 0, max(len(values) - 1, 0))] if len(values)
                    else np.nan, np.nan)


# ---------------------------------------------------------------------------------------------
# geometry

@dataclasses.dataclass
class _Input:
    semantic: str
    source: str
    offset: int
    set: int


def _inputs(ids: dict, primitive: dict) -> list[_Input]:
    """A primitive's inputs, a VERTEX input replaced by its <vertices>' inputs (at its
    offset)."""
    out = []
    for inp in items(primitive, "input"):
        offset = integer(inp, "offset", 0) or 0
        semantic = inp.get("@semantic", "")
        if semantic == "VERTEX":
            vertices = _element(ids, inp.get("@source"))
            for v in items(vertices, "input"):
                out.append(_Input(v.get("@semantic", ""), v.get("@source", ""), offset,
                                  integer(v, "set", 0) or 0))
        else:
            out.append(_Input(semantic, inp.get("@source", ""), offset,
                              integer(inp, "set", 0) or 0))
    return out


def _ints(d: dict | None) -> np.ndarray:
    text = d.get("#text") if isinstance(d, dict) else None
    return text.astype(np.int64, copy=False) if isinstance(text, np.ndarray) \
        else np.zeros(0, np.int64)


def _runs(sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(run of each position, position within its run) over runs of the given sizes."""
    sizes = np.asarray(sizes, np.int64)
    run = np.repeat(np.arange(len(sizes)), sizes)
    starts = np.concatenate(([0], np.cumsum(sizes)[:-1])) if len(sizes) else sizes
    return run, np.arange(int(sizes.sum())) - starts[run]


def strip_triangles(kind: str, sizes: np.ndarray) -> np.ndarray:
    """The triangles (corner numbers, (m, 3)) of strips or fans of the given corner counts,
    all at once: runtime.scene.topology.run_triangles' windings (strip triangle i is (v[i],
    v[i+1], v[i+2]), the odd ones (v[i+1], v[i], v[i+2]); fan triangle i (v[0], v[i+1],
    v[i+2])), strips shorter than 3 drawing none."""
    sizes = np.asarray(sizes, np.int64)
    starts = np.concatenate(([0], np.cumsum(sizes)[:-1])) if len(sizes) else sizes
    tris = np.maximum(sizes - 2, 0)
    run, i = _runs(tris)
    j = starts[run] + i
    if kind == "fan":
        return np.stack([starts[run], j + 1, j + 2], axis=1)
    odd = i % 2 == 1
    return np.stack([np.where(odd, j + 1, j), np.where(odd, j, j + 1), j + 2], axis=1)


def _polygon_lists(d: dict) -> tuple[list[np.ndarray], list[tuple[int, list[np.ndarray]]]]:
    """A <polygons>' polygons in document order (each <p>, and each <ph>'s outer <p>), and
    the holes (<h>) of each <ph> by its polygon's place."""
    lists, holes = [], []
    for tag, el in in_order(d):
        if tag == "p":
            lists.append(_ints(el))
        elif tag == "ph":
            lists.append(_ints(first(el, "p")))
            if items(el, "h"):
                holes.append((len(lists) - 1, [_ints(h) for h in items(el, "h")]))
    return lists, holes


def _cut_holes(ids: dict, inputs: list, k: int, lists: list, holes: list) -> tuple[list, int]:
    """Polygons with holes as triangles: each hole bridged into its polygon's ring
    (topology.bridge_holes) and the ring triangulated, in the corners' positions (the
    POSITION input's); each triangle becomes a polygon list of its own. Returns the lists and
    how many polygons could not be cut (kept without their holes)."""
    position = next((i for i in inputs if i.semantic == "POSITION"), None)
    values = source_columns(ids, position.source) if position is not None else None
    if values is None or not len(values):
        return lists, len(holes)
    out, failed, at = [], 0, dict(holes)
    for i, outer in enumerate(lists):
        if i not in at:
            out.append(outer)
            continue
        rings = [a[:len(a) - len(a) % k].reshape(-1, k) for a in [outer, *at[i]]]
        corners = np.concatenate(rings)
        index = corners[:, position.offset]
        points = np.where(((index >= 0) & (index < len(values)))[:, None],
                          _width(values[np.clip(index, 0, len(values) - 1)], 3), np.nan)
        starts = np.cumsum([len(r) for r in rings]) - [len(r) for r in rings]
        if len(rings[0]) < 3 or not np.isfinite(points).all():
            out.append(outer)
            failed += 1
            continue
        ring = bridge_holes(points[:len(rings[0])],
                            [points[s:s + len(r)] for s, r in zip(starts[1:], rings[1:])])
        tris, _ = triangulate(np.array([len(ring)]), ring, points[ring])
        out.extend(corners[ring][t].reshape(-1) for t in tris)
    return out, failed


def primitive_mesh(ids: dict, tag: str, d: dict, name: str) -> Mesh:
    """One primitive element as a scene Mesh."""
    meta = {"collada_primitive": tag, "collada_material": d.get("@material")}
    holes = None
    if tag == "polygons":
        lists, holes = _polygon_lists(d)
    else:
        lists = [_ints(p) for p in items(d, "p")]
    # a negative offset, or one past every list (it indexes nothing): the rules' findings
    longest = max((len(a) for a in lists), default=0)
    inputs = [i for i in _inputs(ids, d) if 0 <= i.offset < max(longest, 1)]
    k = max((i.offset for i in inputs), default=0) + 1
    if holes:
        lists, failed = _cut_holes(ids, inputs, k, lists, holes)
        meta["collada_holes_cut"] = len(holes) - failed
        if failed:
            meta["unsupported"] = [f"{failed} polygons' holes (<ph>/<h>) left out: "
                                   "their polygons are read without them"]
    lists = [a[:len(a) - len(a) % k] for a in lists]
    flat = (lists[0] if len(lists) == 1 else np.concatenate(lists)) if lists else \
        np.zeros(0, np.int64)
    index = flat.reshape(-1, k)
    per_list = np.array([len(a) // k for a in lists], np.int64)
    if tag == "triangles":
        index = index[:len(index) - len(index) % 3]
        sizes = np.full(len(index) // 3, 3, np.int64)
    elif tag == "lines":
        index = index[:len(index) - len(index) % 2]
        sizes = np.full(len(index) // 2, 2, np.int64)
    elif tag == "polylist":
        sizes = _ints(first(d, "vcount"))
        if sizes.sum() != len(index) or (sizes < 0).any():   # the rules report it
            sizes = np.zeros(0, np.int64)
            index = index[:0]
    else:                                   # one <p> a polygon, strip, fan or line strip
        sizes = per_list
    # as stored: corners and runs (a strip's, fan's or line strip's <p>), as assimp counts
    meta["collada_corners"] = int(sizes.sum())
    meta["collada_runs"] = len(sizes)
    used = sorted({i.offset for i in inputs})
    columns = [index[:, o] for o in used] or [np.zeros(len(index), np.int64)]
    ids_, firsts = weld_index_rows(columns)
    src = index[firsts]
    vertex_offset = next((integer(i, "offset", 0) or 0 for i in items(d, "input")
                          if i.get("@semantic") == "VERTEX"), None)
    if vertex_offset is not None and 0 <= vertex_offset < k:
        # each scene vertex's index into <vertices>: what skins and morphs address
        meta["collada_vertex_index"] = src[:, vertex_offset].copy() if len(src) else \
            np.zeros(0, np.int64)
    if tag in ("tristrips", "trifans"):
        faces, face_sizes, primitive = ids_[strip_triangles(tag[3:-1], sizes)], None, \
            "triangles"
    elif tag in ("lines", "linestrips"):
        run, i = _runs(np.maximum(sizes - 1, 0))
        starts = np.concatenate(([0], np.cumsum(sizes)[:-1])) if len(sizes) else sizes
        j = starts[run] + i
        faces, face_sizes, primitive = np.stack([ids_[j], ids_[j + 1]], axis=1), None, "lines"
    else:
        keep = sizes >= 3
        if not keep.all():                  # a polygon of fewer than 3 corners: no face
            meta["dropped_polygons"] = int((~keep).sum())
            corner_kept = np.repeat(keep, sizes)
            ids_kept, sizes = ids_[corner_kept], sizes[keep]
        else:
            ids_kept = ids_
        if len(sizes) and (sizes == 3).all():
            faces, face_sizes, primitive = ids_kept.reshape(-1, 3), None, "triangles"
        elif len(sizes):
            faces, face_sizes, primitive = ids_kept, sizes, "polygons"
        else:
            faces, face_sizes, primitive = np.zeros((0, 3), np.int64), None, "triangles"
    mesh = Mesh(name=name, positions=np.zeros((len(src), 3)), faces=faces,
                primitive=primitive, face_sizes=face_sizes, metadata=meta)
    sets: dict[str, list[int]] = {}
    for inp in inputs:
        values = source_columns(ids, inp.source)
        if values is None:
            continue
        at = src[:, inp.offset] if len(src) else np.zeros(0, np.int64)
        if len(at) and 0 <= at.min() and at.max() < len(values):
            got = values[at]                            # every index inside: one gather
        else:
            bad = (at < 0) | (at >= len(values))
            got = values[np.clip(at, 0, max(len(values) - 1, 0))] if len(values) else \
                np.full((len(at), values.shape[1]), np.nan)
            got[bad] = np.nan
        _assign(mesh, inp, got, sets)
    if sets:
        mesh.metadata["collada_sets"] = sets
    return mesh


def _width(values: np.ndarray, n: int, fill: float = 0.0) -> np.ndarray:
    if values.shape[1] >= n:
        return values[:, :n]
    return np.pad(values, ((0, 0), (0, n - values.shape[1])), constant_values=fill)


def _assign(mesh: Mesh, inp: _Input, values: np.ndarray, sets: dict) -> None:
    s = inp.semantic
    if s == "POSITION":
        mesh.positions = _width(values, 3)
    elif s == "NORMAL" and mesh.normals is None:
        mesh.normals = _width(values, 3)
    elif s == "TEXCOORD":
        sets.setdefault(s, []).append(inp.set)
        uv = values if values.shape[1] in (2, 3) else _width(values, 2)
        mesh.texcoords = [*mesh.texcoords, uv.astype(np.float32)]
    elif s == "COLOR":
        sets.setdefault(s, []).append(inp.set)
        mesh.colors = [*mesh.colors, _width(values, 4, 1.0).astype(np.float32)]
    elif s == "TEXTANGENT" and mesh.tangents is None:
        mesh.tangents = _width(values, 3).astype(np.float32)
    elif s == "TEXBINORMAL" and mesh.bitangents is None:
        mesh.bitangents = _width(values, 3).astype(np.float32)
    else:
        mesh.attributes[f"{s}{inp.set}" if inp.set else s] = values.astype(np.float32)


def own_name(el: dict, fallback: str | None = None) -> str | None:
    """An element's name: the one our writer keeps in an `<extra>` of profile "modelgram"
    where it is no xs:NCName (write.py), else its `@name`, else `fallback`."""
    for extra in items(el, "extra"):
        for technique in items(extra, "technique"):
            text = (first(technique, "name") or {}).get("#text")     # as written, unstripped
            if technique.get("@profile") == "modelgram" and isinstance(text, str) and text:
                return text
    return el.get("@name") or fallback


def _mesh_index(el: dict) -> int | None:
    """The scene mesh index our writer keeps in its `<extra>` where a node's controllers
    would reorder its meshes (write_motion._keep_mesh_order)."""
    for extra in items(el, "extra"):
        for technique in items(extra, "technique"):
            text = (first(technique, "mesh_index") or {}).get("#text")
            if technique.get("@profile") == "modelgram" and isinstance(text, str) and \
                    text.strip().isdigit():
                return int(text)
    return None


def _in_written_order(scene: Scene) -> None:
    """Meshes back in the order our writer had them, where it kept each one's index."""
    order = [m.metadata.get("collada_mesh_index") for m in scene.meshes]
    if not order or None in order or len(set(order)) != len(order):
        return
    new = np.argsort(order, kind="stable")
    place = np.empty(len(new), np.int64)
    place[new] = np.arange(len(new))
    scene.meshes = [scene.meshes[i] for i in new]
    for node in scene.nodes:
        node.meshes = [int(place[i]) for i in node.meshes]
    for animation in scene.animations:
        for c in animation.channels:
            if hasattr(c, "mesh"):
                c.mesh = int(place[c.mesh])


def _geometry_meshes(ids: dict, geometry: dict) -> list[Mesh]:
    name = own_name(geometry, geometry.get("@id") or "geometry")
    index = _mesh_index(geometry)
    out = []
    for mesh in items(geometry, "mesh"):
        for tag, d in in_order(mesh):
            if tag in PRIMITIVES:
                m = primitive_mesh(ids, tag, d, name)
                m.metadata["collada_geometry"] = geometry.get("@id")
                if index is not None:
                    m.metadata["collada_mesh_index"] = index
                out.append(m)
    return out


def library_meshes(data: dict, ids: dict) -> tuple[dict[str, list[Mesh]], list[str]]:
    """Every <geometry>'s meshes by its id, instanced or not, and what was not mapped."""
    out: dict[str, list[Mesh]] = {}
    unread: list[str] = []
    for library in items(data, "library_geometries"):
        for g in items(library, "geometry"):
            out.setdefault(g.get("@id"), _geometry_meshes(ids, g))
            other = [k for k in ("convex_mesh", "spline", "brep") if k in g]
            if other:
                unread.append(f"geometry {g.get('@id')!r}: {other[0]} is not mapped")
    return out, unread


# ---------------------------------------------------------------------------------------------
# transforms

def _rotation(axis, degrees: float) -> np.ndarray:
    axis = np.asarray(axis, np.float64)
    norm = np.linalg.norm(axis)
    m = np.eye(4)
    if not norm:
        return m
    x, y, z = axis / norm
    a = np.radians(degrees)
    c, s, t = np.cos(a), np.sin(a), 1 - np.cos(a)
    m[:3, :3] = [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
                 [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
                 [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]
    return m


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    return v / n if n else v


def transform_matrix(tag: str, values: np.ndarray) -> np.ndarray:
    """The 4x4 matrix (column vectors) of one transform element's values; the identity when
    they are too few (validation reports the schema's complaint). Non-finite values give
    non-finite matrices, without numpy's warnings (COLLADA_FLOAT_FINITE reports them)."""
    with np.errstate(all="ignore"):
        return _transform_matrix(tag, values)


def _transform_matrix(tag: str, values: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    need = {"matrix": 16, "translate": 3, "rotate": 4, "scale": 3, "lookat": 9, "skew": 7}
    if len(values) < need[tag]:
        return m
    v = values
    if tag == "matrix":                      # row-major, column vectors (COLLADA 1.4.1 5-77)
        return v[:16].reshape(4, 4).copy()
    if tag == "translate":
        m[:3, 3] = v[:3]
    elif tag == "rotate":
        return _rotation(v[:3], v[3])
    elif tag == "scale":
        m[[0, 1, 2], [0, 1, 2]] = v[:3]
    elif tag == "lookat":                    # eye, interest, up: the camera's frame, -z ahead
        eye, interest, up = v[:3], v[3:6], v[6:9]
        f = _unit(interest - eye)
        s = _unit(np.cross(f, up))
        u = np.cross(s, f)
        m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = s, u, -f, eye
    elif tag == "skew":                      # angle, rotation axis, translation axis
        a, b = _unit(v[1:4]), _unit(v[4:7])
        m[:3, :3] += np.tan(np.radians(v[0])) * np.outer(b, a)
    return m


def node_transform(node: dict) -> np.ndarray:
    """A node's transform: its transform elements multiplied in document order."""
    m = np.eye(4)
    for tag, el in in_order(node):
        if tag in TRANSFORMS:
            with np.errstate(all="ignore"):             # inf * 0: the file's NaN
                m = m @ transform_matrix(tag, floats(el))
    return m


# ---------------------------------------------------------------------------------------------
# materials

def _colour(d: dict | None):
    c = floats(first(d, "color"))
    if len(c) < 3:
        return None
    return tuple(float(x) for x in (*c[:3], c[3] if len(c) > 3 else 1.0))


def _float(d: dict | None):
    f = floats(first(d, "float"))
    return float(f[0]) if len(f) else None


def _newparams(effect: dict, profile: dict) -> dict:
    out = {}
    for holder in (effect, profile, first(profile, "technique")):
        for p in items(holder, "newparam"):
            if p.get("@sid"):
                out[p["@sid"]] = p
    return out


def _image_path(image: dict | None) -> str | None:
    init = first(image, "init_from")
    if init is None:
        return None
    ref = first(init, "ref")                       # 1.5
    return _text(ref) if ref is not None else _text(init)


def _texture_path(ids: dict, params: dict, name: str) -> str | None:
    """The image file a <texture texture=...> reaches: sampler2D -> surface -> image (1.4),
    a sampler's instance_image (1.5), or an image id named directly."""
    for _ in range(4):
        p = params.get(name)
        if p is None:
            break
        sampler = first(p, "sampler2D")
        surface = first(p, "surface")
        if sampler is not None:
            image = first(sampler, "instance_image")
            if image is not None:
                return _image_path(_element(ids, image.get("@url")))
            name = _text(first(sampler, "source"))
        elif surface is not None:
            return _image_path((ids.get(_text(first(surface, "init_from"))) or
                                (None, None))[1])
        else:
            break
    found = ids.get(name)
    return _image_path(found[1]) if found else None


def _kept_image(ids: dict, texture: dict) -> str | None:
    """The image our 1.5 writer names in the texture's `<extra>` of profile "modelgram"
    (`<instance_image url=>`), where its sampler is empty (write.py, `as_version`)."""
    for extra in items(texture, "extra"):
        for technique in items(extra, "technique"):
            image = first(technique, "instance_image")
            if technique.get("@profile") == "modelgram" and image is not None:
                return _image_path(_element(ids, image.get("@url")))
    return None


_SHADERS = ("constant", "lambert", "phong", "blinn")
_COLOURS = {"emission": "emissive", "ambient": "ambient", "diffuse": "diffuse",
            "specular": "specular"}


def material_of(ids: dict, material: dict) -> Material:
    out = Material(own_name(material, material.get("@id") or "material"),
                   properties={"collada_id": material.get("@id")})
    effect = _element(ids, (first(material, "instance_effect") or {}).get("@url"))
    profile = first(effect, "profile_COMMON")
    technique = first(profile, "technique")
    shader = next(((s, first(technique, s)) for s in _SHADERS
                   if first(technique, s) is not None), (None, None))
    if shader[0] is None:
        if effect is not None and profile is None:
            out.properties["collada_profiles"] = [k for k in effect if k.startswith("profile_")]
        return out
    out.properties["shading"] = shader[0]
    params = _newparams(effect, profile)
    for tag, el in in_order(shader[1]):
        if tag in _COLOURS:
            colour = _colour(el)
            if colour is not None:
                setattr(out, _COLOURS[tag], colour)
            tex = first(el, "texture")
            if tex is not None:
                path = _texture_path(ids, params, tex.get("@texture", "")) or \
                    _kept_image(ids, tex)
                out.textures.append(Texture(path or tex.get("@texture", ""), _COLOURS[tag],
                                            options={"texcoord": tex.get("@texcoord"),
                                                     "resolved": path is not None}))
        elif tag == "shininess":
            out.shininess = _float(el)
        elif tag == "transparency":
            out.properties["transparency"] = _float(el)
        elif tag == "transparent":
            out.properties["transparent"] = _colour(el)
            out.properties["opaque"] = el.get("@opaque", "A_ONE")
        elif tag in ("reflective", "reflectivity", "index_of_refraction"):
            out.properties[tag] = _colour(el) if tag == "reflective" else _float(el)
    return out


# ---------------------------------------------------------------------------------------------
# the document

def _asset(data: dict) -> dict:
    asset = first(data, "asset")
    meta = {}
    up = _text(first(asset, "up_axis"))
    if up:
        meta["up_axis"] = up[0].lower() if up.endswith("_UP") else up
        meta["collada_up_axis"] = up
    unit = first(asset, "unit")
    if unit is not None:
        try:
            meta["unit_meter"] = float(unit.get("@meter", 1.0))
        except ValueError:
            pass
        meta["unit_name"] = unit.get("@name", "meter")
    return meta


def to_scene(doc: Document) -> Scene:
    data = doc.data
    ids = ids_of(data)
    scene = Scene(metadata={"collada_version": data.get("@version"), **_asset(data)})
    material_index = {}
    for library in items(data, "library_materials"):
        for m in items(library, "material"):
            material_index.setdefault(m.get("@id"), len(scene.materials))
            scene.materials.append(material_of(ids, m))
    geometry_meshes, unread = library_meshes(data, ids)
    placed: dict[tuple, int] = {}        # (geometry, primitive, bound material) -> mesh index

    def instance(node_index: int, geometry_id, bind: dict | None, controlled=None) -> list:
        """Place the geometry's meshes on the node; their scene indices. `controlled`: the
        instance_controller (its meshes are its own: a skin or morph goes on them)."""
        out = []
        for j, m in enumerate(geometry_meshes.get(geometry_id, [])):
            symbol = m.metadata.get("collada_material")
            target = (bind or {}).get(symbol)
            material = material_index.get(fragment(target) if target else symbol)
            key = (geometry_id, j, material, controlled)
            if key not in placed:           # bound otherwise before: a mesh sharing its arrays
                again = controlled is not None or any(k[:2] == key[:2] for k in placed)
                mesh = dataclasses.replace(m, metadata=dict(m.metadata), morph_targets=[],
                                           skin=None) if again else m
                mesh.material = material
                placed[key] = len(scene.meshes)
                scene.meshes.append(mesh)
            scene.nodes[node_index].meshes.append(placed[key])
            out.append(placed[key])
        return out

    def bindings(inst: dict) -> dict:
        tc = first(first(inst, "bind_material"), "technique_common")
        return {im.get("@symbol"): im.get("@target") for im in items(tc, "instance_material")}

    def base_geometry(controller: dict | None, depth: int = 0):
        skin = first(controller, "skin")
        morph = first(controller, "morph")
        base = (skin or morph or {}).get("@source")
        el = _element(ids, base)
        if el is not None and depth < 4 and (first(el, "skin") or first(el, "morph")):
            return base_geometry(el, depth + 1)
        return fragment(base)

    visual = _element(ids, (first(first(data, "scene"), "instance_visual_scene") or {})
                      .get("@url"))
    if visual is None:
        visual = next((vs for lib in items(data, "library_visual_scenes")
                       for vs in items(lib, "visual_scene")), None)
    if visual is None:
        for geometry_id in geometry_meshes:          # no scene: every geometry once, at the root
            if not scene.nodes:
                scene.nodes.append(Node("root"))
            instance(0, geometry_id, None)
        if unread:
            scene.metadata["unread"] = unread
        return scene
    tree = motion.Tree(scene)
    controllers: list[tuple[dict, dict, list[int], str]] = []
    cameras, lights = optics.library(data, ids, scene)
    scene.nodes.append(Node(own_name(visual, visual.get("@id") or "scene"),
                            metadata={"collada_id": visual.get("@id")}))
    pending = [(n, 0, 0) for n in reversed(items(visual, "node"))]
    while pending:
        node, parent, depth = pending.pop()
        index = len(scene.nodes)
        scene.nodes.append(Node(own_name(node, node.get("@id") or node.get("@sid") or
                                         f"node{index}"), parent=parent,
                                transform=node_transform(node),
                                metadata={"collada_id": node.get("@id"),
                                          "collada_type": node.get("@type", "NODE")}))
        tree.sids[index] = node.get("@sid")
        tree.stacks[index] = [(tag, el.get("@sid"), floats(el)) for tag, el in in_order(node)
                              if tag in TRANSFORMS]
        below = []
        for tag, el in in_order(node):
            if tag == "instance_geometry":
                instance(index, fragment(el.get("@url")), bindings(el))
            elif tag == "instance_controller":
                controller = _element(ids, el.get("@url"))
                placed_here = instance(index, base_geometry(controller), bindings(el),
                                       controlled=id(el))
                if controller is not None:
                    controllers.append((controller, el, placed_here,
                                        own_name(controller, controller.get("@id") or
                                                 "controller")))
            elif tag == "instance_node":
                target = _element(ids, el.get("@url"))
                if target is not None and depth < MAX_INSTANCE_DEPTH:
                    below.append((target, index, depth + 1))
                elif target is None:
                    unread.append(f"node {scene.nodes[index].name!r}: instance_node "
                                  f"{el.get('@url')!r} not in this document")
            elif tag == "node":
                below.append((el, index, depth + 1))
            elif tag in ("instance_camera", "instance_light"):
                optics.place(scene, index, tag, el, cameras if tag == "instance_camera"
                             else lights)
        pending.extend(reversed(below))
    unread.extend(controlled_meshes(ids, data, tree, controllers))
    _in_written_order(scene)
    if unread:
        scene.metadata["unread"] = unread
    return scene


@hostile_numbers
def controlled_meshes(ids: dict, data: dict, tree, controllers: list) -> list[str]:
    """Skins and morphs onto the meshes their instance_controllers placed, then the
    animations (they address the skeletons' joints and the morphs' weights)."""
    unread, morphs = [], {}
    geometry_names = {g.get("@id"): own_name(g, g.get("@id"))
                      for lib in items(data, "library_geometries") for g in items(lib, "geometry")}
    for controller, inst, meshes, name in controllers:
        skin, morph = motion.controller_chain(ids, controller)
        if morph is not None:
            note = motion.read_morph(ids, tree.scene, morph, meshes, geometry_names)
            if note:
                unread.append(note)
            weights = motion._input(first(morph, "targets"), "MORPH_WEIGHT")
            count = len(tree.scene.meshes[meshes[0]].morph_targets) if meshes else 0
            for key in (fragment((weights or {}).get("@source")), controller.get("@id")):
                if key:
                    entry = morphs.setdefault(key, ([], count))
                    entry[0].extend(meshes)
        if skin is not None:
            note = motion.read_skin(ids, tree, skin, inst, meshes, name)
            if note:
                unread.append(note)
    unread.extend(motion.read_animations(ids, data, tree, morphs))
    return unread


# writing: schemas/collada/write.py
from modelgram.schemas.collada.write import HOLDS, NEEDS, from_scene  # noqa: E402,F401
