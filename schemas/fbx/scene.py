"""FBX -> scene (reading; the writer is `write.py`), binary and ASCII alike (one node tree).

Objects: 7.x keeps them under `Objects` with an id (`L`), a name (`Name\\x00\\x01Class` in
binary, `Class::Name` in ASCII) and a subclass; `Connections` holds `C: "OO", child, parent`
(and `"OP", child, parent, property`). 6.x (and 5.x) names objects by their full name
(`Model::pCube1`), keeps the geometry inside its Model and connects with `Connect`.

Geometry: one scene Mesh per `Geometry` of class `Mesh` (6.x: per Model holding Vertices).
`PolygonVertexIndex` ends each polygon with a negative index (`-1 - i`); polygons stay polygons
(`face_sizes`) unless all are triangles. Layer elements (normals, UV sets, colour sets) are
mapped to corners by their MappingInformationType (ByPolygonVertex, ByVertice / ByVertex,
ByPolygon, AllSame) and ReferenceInformationType (Direct, IndexToDirect / Index); corners whose
(vertex, normal, uv..., colour...) indices agree are one scene vertex (`weld_index_rows`).

Nodes: every `Model` is a Node; an OO connection to another Model makes it its parent (else a
root). Its transform composes FBX's (FBX SDK, "Computing transformation matrix"):
T * Roff * Rp * Rpre * R * Rpost^-1 * Rp^-1 * Soff * Sp * S * Sp^-1, angles in degrees,
R in the node's RotationOrder (XYZ: X applied first), Rpre / Rpost XYZ. A Geometry connected
to a Model is the node's mesh; its first connected Material is the mesh's material.
GlobalSettings' axes and unit scale go to scene.metadata, nothing converted.
Properties an object does not set come from Definitions' PropertyTemplates. Lights and
cameras come from NodeAttributes (6.x: the Model's own properties); blend shape channels are
relative morph targets; skin clusters give one skeleton and per-vertex influences.
Animation stacks (6.x takes) are Animations (`anim.py`).
Facts and decisions: spec_notes/fbx.md ("The scene").
"""

from __future__ import annotations

import numpy as np

from modelgram.runtime.document import Document
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.scene import (
    Bone, Camera, Light, Material, Mesh, MorphTarget, Node, Scene, Skeleton, Skin, Texture,
    hostile_numbers,
)
from modelgram.runtime.scene.posing import influence_tables
from modelgram.runtime.scene.topology import weld_index_rows

ORDERS = ("XYZ", "XZY", "YZX", "YXZ", "ZXY", "ZYX", "XYZ")     # eEulerXYZ .. eSphericXYZ
SETTINGS = ("UpAxis", "UpAxisSign", "FrontAxis", "FrontAxisSign", "CoordAxis", "CoordAxisSign",
            "OriginalUpAxis", "OriginalUpAxisSign", "UnitScaleFactor",
            "OriginalUnitScaleFactor", "TimeMode", "CustomFrameRate")
TEXTURE_SLOTS = {"DiffuseColor": "diffuse", "Diffuse": "diffuse", "SpecularColor": "specular",
                 "NormalMap": "normal", "Bump": "bump", "EmissiveColor": "emissive",
                 "TransparentColor": "opacity", "AmbientColor": "ambient",
                 "ShininessExponent": "shininess", "ReflectionColor": "reflection"}


# ---------------------------------------------------------------------------------------------
# node-tree readers

def _kids(node: dict | None, name: str | None = None) -> list[dict]:
    out = (node or {}).get("children") or []
    return out if name is None else [c for c in out if c.get("name") == name]


def _kid(node: dict | None, name: str) -> dict | None:
    return next(iter(_kids(node, name)), None)


def _plain(value):
    return value.decode("utf-8", "replace") if isinstance(value, (bytes, bytearray)) else value


def _values(node: dict | None) -> list:
    return [_plain(v[1]) for v in (node or {}).get("values") or []]


def _array(node: dict | None, dtype) -> np.ndarray:
    """A node's numbers as one array: its array value (7.x), or its scalar values (6.x ASCII
    and binary write each number as a value of its own)."""
    values = (node or {}).get("values") or []
    if len(values) == 1 and isinstance(values[0][1], np.ndarray):
        found = np.asarray(values[0][1]).reshape(-1)
    else:
        try:
            found = np.array([v[1] for v in values if not isinstance(v[1], (bytes, str))])
        except (TypeError, ValueError):
            return np.zeros(0, dtype)
        if found.dtype.kind not in "iufb":
            return np.zeros(0, dtype)
    if np.dtype(dtype).kind in "iu" and found.dtype.kind == "f":
        # integers wanted, numbers that are none (NaN, inf, past int64) read as a huge negative
        # index: out of range wherever an index is checked
        found = np.where(np.isfinite(found) & (np.abs(found) < 2.0 ** 62), found, -2.0 ** 62)
    return found.astype(dtype, copy=False)


def _indices(node: dict | None) -> np.ndarray:
    """An index array: a 7.x array of 32-bit integers as int32 (no copy; half the memory of
    int64 over a million corners), anything else as int64."""
    values = (node or {}).get("values") or []
    if len(values) == 1 and isinstance(values[0][1], np.ndarray) \
            and values[0][1].dtype.kind == "i" and values[0][1].dtype.itemsize == 4:
        return values[0][1].astype(np.int32, copy=False).reshape(-1)
    return _array(node, np.int64)


def _text(node: dict | None) -> str:
    values = _values(node)
    return str(values[0]) if values and isinstance(values[0], str) else ""


def split_name(raw) -> tuple[str, str]:
    """(class, name) of an object name: binary `Name\\x00\\x01Class`, ASCII `Class::Name`."""
    text = str(_plain(raw)) if raw is not None else ""
    if "\x00\x01" in text:
        name, _, cls = text.partition("\x00\x01")
        return cls, name
    cls, sep, name = text.partition("::")
    return (cls, name) if sep else ("", text)


LEGACY_CHANNELS = {"T": "Lcl Translation", "R": "Lcl Rotation", "S": "Lcl Scaling"}


def _legacy_transform(obj: dict | None) -> dict[str, list]:
    """5.x: `Channel: "Transform" { Channel: "T" { Channel: "X" { Default: 0 } ... } }`."""
    out = {}
    for transform in (c for c in _kids(obj, "Channel") if _values(c)[:1] == ["Transform"]):
        for channel in _kids(transform, "Channel"):
            name = LEGACY_CHANNELS.get((_values(channel) or [""])[0])
            axes = {(_values(a) or [""])[0]: (_values(_kid(a, "Default")) or [None])[0]
                    for a in _kids(channel, "Channel")}
            if name and all(isinstance(axes.get(k), (int, float)) for k in "XYZ"):
                out[name] = [axes["X"], axes["Y"], axes["Z"]]
    return out


def properties(obj: dict | None) -> dict[str, list]:
    """Properties70 (`P: name, type, label, flags, values...`) or Properties60
    (`Property: name, type, flags, values...`): name -> values."""
    out = _legacy_transform(obj)
    for p in _kids(_kid(obj, "Properties70"), "P"):
        v = _values(p)
        if v:
            out[str(v[0])] = v[4:]
    for p in _kids(_kid(obj, "Properties60"), "Property"):
        v = _values(p)
        if v:
            out[str(v[0])] = v[3:]
    return out


def _numbers(props: dict, name: str, n: int, default=None):
    v = [x for x in props.get(name, []) if isinstance(x, (int, float)) and not isinstance(x, bool)]
    return np.array(v[:n], np.float64) if len(v) >= n else default


def _int(props: dict, name: str) -> int | None:
    """An enum-like property as an int; None when absent or no finite number."""
    v = _numbers(props, name, 1)
    return int(v[0]) if v is not None and np.isfinite(v[0]) and abs(v[0]) < 2 ** 31 else None


# ---------------------------------------------------------------------------------------------
# geometry

def polygons(pvi: np.ndarray, count: int, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertex of each corner, corners of each polygon) from PolygonVertexIndex: a polygon's last
    index is written `-1 - i`. A last polygon without its end is closed (as ufbx does)."""
    if pvi.dtype != np.int32:
        pvi = pvi.astype(np.int64, copy=False)
    ends = pvi < 0
    vertex = np.where(ends, -1 - pvi, pvi)
    if len(pvi) and not ends[-1]:
        ends = ends.copy()
        ends[-1] = True
    stops = np.flatnonzero(ends)
    sizes = np.diff(np.concatenate(([-1], stops)))
    if len(vertex) and int(vertex.max()) >= count:
        bad = int(np.flatnonzero(vertex >= count)[0])
        raise ModelgramError(f"{where}: PolygonVertexIndex[{bad}] names vertex "
                             f"{int(vertex[bad])}, the geometry has {count}")
    return vertex, sizes


def _layer_indices(element: dict, index_name: str, vertex: np.ndarray, sizes: np.ndarray,
                   rows: int, where: str) -> np.ndarray | None:
    """Each corner's row in the element's data, or None when its mapping is none we read."""
    mapping = _text(_kid(element, "MappingInformationType"))
    reference = _text(_kid(element, "ReferenceInformationType"))
    by_corner = mapping == "ByPolygonVertex"
    if by_corner:
        at = np.arange(len(vertex), dtype=vertex.dtype)
    elif mapping in ("ByVertice", "ByVertex"):
        at = vertex
    elif mapping == "ByPolygon":
        at = np.repeat(np.arange(len(sizes), dtype=np.int64), sizes)
    elif mapping == "AllSame":
        at = np.zeros(len(vertex), np.int64)
    else:
        return None
    # IndexToDirect without its index array reads as Direct (ufbx; assimp's box.fbx colours)
    if reference in ("IndexToDirect", "Index") and _kid(element, index_name) is not None:
        index = _indices(_kid(element, index_name))
        if len(at) and (len(index) == 0 or int(at.max()) >= len(index)):
            raise ModelgramError(f"{where}: {element['name']} maps {int(at.max()) + 1} entries "
                                 f"by {mapping}, its index array holds {len(index)}")
        at = index[:len(at)] if by_corner else index[at]      # (a corner each: in order)
    if len(at) and (int(at.max()) >= rows or int(at.min()) < -1):
        raise ModelgramError(f"{where}: {element['name']} refers to row {int(at.max())}, its "
                             f"data holds {rows}")
    return at


def _layer_data(element: dict, data_name: str, width: int) -> np.ndarray:
    values = _array(_kid(element, data_name), np.float64)
    return values[:len(values) // width * width].reshape(-1, width)


LAYERS = (("LayerElementNormal", "Normals", 3, "normals"),
          ("LayerElementUV", "UV", 2, "texcoords"),
          ("LayerElementColor", "Colors", 4, "colors"),
          ("LayerElementTangent", "Tangents", 3, "tangents"),
          ("LayerElementBinormal", "Binormals", 3, "bitangents"))
INDEX = {"Normals": "NormalsIndex", "UV": "UVIndex", "Colors": "ColorIndex",
         "Tangents": "TangentsIndex", "Binormals": "BinormalsIndex"}
ONE_ONLY = ("normals", "tangents", "bitangents")      # the scene holds one of each


def _node(name: str, values: list, children=None) -> dict:
    return {"name": name, "values": values, "children": children}


def legacy_layers(geometry: dict, vertices: int, corners: int) -> dict:
    """5.x keeps normals as a Model's `Normals` (a vertex or a corner each, by their count)
    and UVs as `GeometryUVInfo` (MappingInformationType, TextureUV, TextureUVVerticeIndex):
    as 7.x layer elements. An index of a corner each is read per corner whatever the mapping
    says (3ds Max writes "ByPolygon" there)."""
    out = {}
    normals = _kid(geometry, "Normals")
    if normals is not None:
        count = len(_array(normals, np.float64)) // 3
        mapping = b"ByVertice" if count == vertices else b"ByPolygonVertex"
        out["LayerElementNormal"] = [_node("Normals", [], [
            _node("MappingInformationType", [["S", mapping]]),
            _node("ReferenceInformationType", [["S", b"Direct"]]), normals])]
    for info in _kids(geometry, "GeometryUVInfo"):
        index = _kid(info, "TextureUVVerticeIndex")
        # Max's 5.x files say ByPolygon with an index a corner each: read per corner (ufbx)
        mapping = _kid(info, "MappingInformationType") or _node("MappingInformationType", [])
        if index is not None and len(_array(index, np.int64)) == corners:
            mapping = _node("MappingInformationType", [["S", b"ByPolygonVertex"]])
        out.setdefault("LayerElementUV", []).append(_node("GeometryUVInfo", [], [
            mapping,
            _node("ReferenceInformationType", [["S", b"IndexToDirect" if index else b"Direct"]]),
            _node("UV", (_kid(info, "TextureUV") or {}).get("values") or []),
            _node("UVIndex", (index or {}).get("values") or [])]))
    return out


SAME_ROWS_CHUNK = 1 << 18        # corners compared at a time: the temporaries stay small


def same_rows(vertex: np.ndarray, at: np.ndarray, data: np.ndarray) -> np.ndarray:
    """Each corner's row of `data`, made the row of a representative corner of its control
    point wherever the two rows hold the same bits: corners that agree by value, not only by
    row, are then one vertex (normals a corner each, ByPolygonVertex Direct, as most exporters
    write them, weld to the control points but at hard edges). Vectorised, 262,144 corners
    at a time: one scatter for the representatives, then a gather of the rows (each one
    item of raw bytes) of the corners whose row differs from their representative's."""
    if not len(at):
        return at
    corner = np.int32 if len(vertex) < 2**31 else np.int64
    representative = np.empty(int(vertex.max()) + 1, corner)
    representative[vertex] = np.arange(len(vertex), dtype=corner)  # any corner of each wins
    data = np.ascontiguousarray(data)
    rows = data.view(np.dtype((np.void, data.itemsize * data[0].size))).reshape(-1) \
        if len(data) else data.reshape(-1)
    out = None
    for start in range(0, len(at), SAME_ROWS_CHUNK):
        mine = at[start:start + SAME_ROWS_CHUNK]
        theirs = at[representative[vertex[start:start + SAME_ROWS_CHUNK]]]
        differ = np.flatnonzero(theirs != mine)
        if not len(differ):
            continue
        theirs = theirs[differ]
        same = rows.take(mine[differ]) == rows.take(theirs)     # byte for byte
        if out is None:
            out = at.copy()
        out[start + differ[same]] = theirs[same]
    return at if out is None else out


def geometry_meshes(geometry: dict, name: str, unread: list) -> list[Mesh]:
    """The geometry's mesh, split by material slot where its polygons use several."""
    where = f"geometry {name!r}"
    positions = _array(_kid(geometry, "Vertices"), np.float64)
    positions = positions[:len(positions) // 3 * 3].reshape(-1, 3)
    vertex, sizes = polygons(_indices(_kid(geometry, "PolygonVertexIndex")), len(positions),
                             where)
    columns = [vertex]
    layers = []                 # (attribute, data, column number)
    legacy = legacy_layers(geometry, len(positions), len(vertex))
    for element_name, data_name, width, attribute in LAYERS:
        for element in _kids(geometry, element_name) or legacy.get(element_name, []):
            if attribute in ONE_ONLY and any(a == attribute for a, _, _ in layers):
                continue        # a second normal (tangent, binormal) layer
            data = _layer_data(element, data_name, width)
            try:
                at = _layer_indices(element, INDEX[data_name], vertex, sizes, len(data),
                                    where) if len(vertex) else np.zeros(0, np.int64)
            except ModelgramError as e:     # the layer is dropped, the mesh stays
                unread.append(f"{e.args[0]}: the layer is not read")
                continue
            if at is None:
                unread.append(f"{where}: {element_name} mapping "
                              f"{_text(_kid(element, 'MappingInformationType'))!r} not read")
                continue
            if len(at) and int(at.min()) < 0:          # -1: no value (ufbx reads it as zero)
                data = np.vstack([data, np.zeros((1, width))])
                at = np.where(at < 0, len(data) - 1, at)
            layers.append((attribute, data, len(columns)))
            columns.append(same_rows(vertex, at, data))
    ids, first = weld_index_rows(columns) if len(vertex) else (np.zeros(0, np.int64),
                                                                np.zeros(0, np.int64))
    # each vertex's values, then the corners' columns let go before the mesh is made
    values_of = [(attribute, data[columns[column][first]]) for attribute, data, column in layers]
    points = vertex[first]
    del columns, vertex, layers
    triangles = len(sizes) and bool((sizes == 3).all())
    mesh = Mesh(name=name, positions=positions[points] if len(first) else np.zeros((0, 3)),
                faces=ids.reshape(-1, 3) if triangles else ids,
                primitive="triangles" if triangles or not len(sizes) else "polygons",
                face_sizes=None if triangles or not len(sizes) else sizes)
    for attribute, values in values_of:
        if attribute == "normals":
            mesh.normals = values
        elif attribute == "texcoords":
            mesh.texcoords.append(values.astype(np.float32))
        elif attribute in ("tangents", "bitangents"):
            setattr(mesh, attribute, values.astype(np.float32))
        else:
            mesh.colors.append(values.astype(np.float32))
    mesh.metadata["fbx_control_points"] = points              # dropped again by to_scene
    slots = material_slots(geometry, len(sizes), where, unread)
    if slots is None or len(np.unique(slots)) < 2:
        mesh.metadata["fbx_material_slot"] = int(slots[0]) if slots is not None and len(slots) \
            else 0
        return [mesh]
    return split_by_slot(mesh, ids, sizes, slots)


def material_slots(geometry: dict, polygons_: int, where: str, unread: list):
    """Each polygon's material slot (LayerElementMaterial: AllSame or ByPolygon), or None."""
    element = _kid(geometry, "LayerElementMaterial")
    if element is None:
        return None
    slots = _array(_kid(element, "Materials"), np.int64)
    mapping = _text(_kid(element, "MappingInformationType"))
    if mapping == "AllSame" and len(slots):
        return np.full(polygons_, slots[0], np.int64)
    if mapping == "ByPolygon" and len(slots) >= polygons_:
        return slots[:polygons_]
    unread.append(f"{where}: LayerElementMaterial ({mapping!r}, {len(slots)} entries for "
                  f"{polygons_} polygons) not read: one material")
    return None


def split_by_slot(mesh: Mesh, ids: np.ndarray, sizes: np.ndarray, slots: np.ndarray) -> list:
    """One mesh per material slot a polygon uses (in slot order), each with the vertices its
    polygons use, in the whole mesh's order."""
    out = []
    corner_slot = np.repeat(slots, sizes)
    for slot in np.unique(slots):
        keep = corner_slot == slot
        used, local = np.unique(ids[keep], return_inverse=True)
        part_sizes = sizes[slots == slot]
        triangles = bool((part_sizes == 3).all())
        part = Mesh(name=mesh.name, positions=mesh.positions[used],
                    faces=local.reshape(-1, 3) if triangles else local,
                    primitive="triangles" if triangles else "polygons",
                    face_sizes=None if triangles else part_sizes,
                    normals=None if mesh.normals is None else mesh.normals[used],
                    texcoords=[t[used] for t in mesh.texcoords],
                    colors=[c[used] for c in mesh.colors],
                    tangents=None if mesh.tangents is None else mesh.tangents[used],
                    bitangents=None if mesh.bitangents is None else mesh.bitangents[used],
                    metadata={"fbx_material_slot": int(slot),
                              "fbx_control_points": mesh.metadata["fbx_control_points"][used]})
        out.append(part)
    return out


# ---------------------------------------------------------------------------------------------
# transforms

def _rotation(degrees: np.ndarray, order: str = "XYZ") -> np.ndarray:
    """The (..., 4, 4) rotations of (..., 3) Euler angles in degrees, the first axis of
    `order` applied first."""
    r = np.radians(np.asarray(degrees, np.float64))
    c, s = np.cos(r), np.sin(r)
    one, zero = np.ones_like(r[..., 0]), np.zeros_like(r[..., 0])

    def rows(*m):
        return np.stack([np.stack(row, -1) for row in m], -2)
    axes = {"X": rows((one, zero, zero), (zero, c[..., 0], -s[..., 0]),
                      (zero, s[..., 0], c[..., 0])),
            "Y": rows((c[..., 1], zero, s[..., 1]), (zero, one, zero),
                      (-s[..., 1], zero, c[..., 1])),
            "Z": rows((c[..., 2], -s[..., 2], zero), (s[..., 2], c[..., 2], zero),
                      (zero, zero, one))}
    m = np.zeros(r.shape[:-1] + (4, 4))
    m[..., :3, :3] = axes[order[2]] @ axes[order[1]] @ axes[order[0]]
    m[..., 3, 3] = 1
    return m


def _translation(v) -> np.ndarray:
    v = np.asarray(v, np.float64)
    m = np.zeros(v.shape[:-1] + (4, 4))
    m[..., :3, 3] = v
    m[..., [0, 1, 2, 3], [0, 1, 2, 3]] = 1
    return m


def rotation_order(props: dict) -> str:
    order = _int(props, "RotationOrder")
    return ORDERS[order] if order is not None and 0 <= order < 7 else "XYZ"


def model_transform(props: dict, animated: dict | None = None) -> np.ndarray:
    """The local matrix of a Model's properties (FBX SDK's composition, as ufbx and Blender):
    (4, 4); (k, 4, 4) where `animated` gives some properties (k, 3) values instead."""
    zero, one = np.zeros(3), np.ones(3)
    animated = animated or {}

    def vector(name, default):
        return animated[name] if name in animated else _numbers(props, name, 3, default)
    rp, sp = vector("RotationPivot", zero), vector("ScalingPivot", zero)
    return (_translation(vector("Lcl Translation", zero)) @
            _translation(vector("RotationOffset", zero)) @
            _translation(rp) @ _rotation(vector("PreRotation", zero)) @
            _rotation(vector("Lcl Rotation", zero), rotation_order(props)) @
            np.swapaxes(_rotation(vector("PostRotation", zero)), -1, -2) @
            _translation(-rp) @ _translation(vector("ScalingOffset", zero)) @
            _translation(sp) @ _scaling(vector("Lcl Scaling", one)) @ _translation(-sp))


def model_rotation(props: dict, animated: dict | None = None) -> np.ndarray:
    """(..., 3, 3) Rpre * R * Rpost^-1: the rotation of the local matrix (its linear part is
    this times diag(Lcl Scaling))."""
    zero = np.zeros(3)
    animated = animated or {}
    r = animated.get("Lcl Rotation", _numbers(props, "Lcl Rotation", 3, zero))
    return (_rotation(_numbers(props, "PreRotation", 3, zero)) @
            _rotation(r, rotation_order(props)) @
            np.swapaxes(_rotation(_numbers(props, "PostRotation", 3, zero)), -1, -2))[..., :3, :3]


def _scaling(v) -> np.ndarray:
    v = np.asarray(v, np.float64)
    m = np.zeros(v.shape[:-1] + (4, 4))
    m[..., [0, 1, 2], [0, 1, 2]] = v
    m[..., 3, 3] = 1
    return m


def geometric_transform(props: dict) -> np.ndarray | None:
    """GeometricTranslation / Rotation (XYZ) / Scaling: T * R * S, applied to the geometry
    only (not inherited); None when they are absent or the identity."""
    zero = np.zeros(3)
    t = _numbers(props, "GeometricTranslation", 3, zero)
    r = _numbers(props, "GeometricRotation", 3, zero)
    s = _numbers(props, "GeometricScaling", 3, np.ones(3))
    if not (t.any() or r.any() or (s != 1).any()):
        return None
    return _translation(t) @ _rotation(r) @ _scaling(s)


# ---------------------------------------------------------------------------------------------
# materials

def _colour(props: dict, names: tuple[str, ...], factor: str | None = None):
    for n in names:
        c = _numbers(props, n, 3)
        if c is not None:
            f = _numbers(props, factor, 1) if factor else None
            k = float(f[0]) if f is not None else 1.0
            return (float(c[0]) * k, float(c[1]) * k, float(c[2]) * k, 1.0)
    return None


def material_of(name: str, obj: dict, props: dict) -> Material:
    m = Material(name)
    m.diffuse = _colour(props, ("DiffuseColor", "Diffuse"), "DiffuseFactor")
    m.specular = _colour(props, ("SpecularColor", "Specular"), "SpecularFactor")
    m.ambient = _colour(props, ("AmbientColor", "Ambient"), "AmbientFactor")
    m.emissive = _colour(props, ("EmissiveColor", "Emissive"), "EmissiveFactor")
    shininess = _numbers(props, "ShininessExponent", 1, _numbers(props, "Shininess", 1))
    m.shininess = float(shininess[0]) if shininess is not None else None
    opacity = _numbers(props, "Opacity", 1)
    transparency = _numbers(props, "TransparencyFactor", 1)
    if opacity is not None:
        m.opacity = float(opacity[0])
    elif transparency is not None:
        m.opacity = 1.0 - float(transparency[0])
    if m.diffuse is not None and m.opacity is not None:
        m.diffuse = (*m.diffuse[:3], m.opacity)
    shading = _text(_kid(obj, "ShadingModel"))
    if shading:
        m.properties["fbx_shading_model"] = shading
    return m


# ---------------------------------------------------------------------------------------------
# lights and cameras

LIGHT_TYPES = {0: "point", 1: "directional", 2: "spot", 3: "area", 4: "volume"}


def light_of(name: str, props: dict) -> Light:
    """LightType, Color, Intensity (a percentage: 100 is 1, as ufbx reads it). The cone
    angles are not mapped yet."""
    kind = _int(props, "LightType")
    colour = _numbers(props, "Color", 3, np.ones(3))
    intensity = _numbers(props, "Intensity", 1, np.array([100.0]))
    return Light(name, kind=LIGHT_TYPES.get(kind if kind is not None else 0, "point"),
                 color=tuple(float(c) for c in colour), intensity=float(intensity[0]) / 100)


def camera_of(name: str, props: dict) -> Camera:
    """Projection (CameraProjectionType 1: orthographic), NearPlane, FarPlane; the field of
    view (aperture, focal length and gate fit) is not mapped yet."""
    projection = _int(props, "CameraProjectionType")
    near, far = _numbers(props, "NearPlane", 1), _numbers(props, "FarPlane", 1)
    return Camera(name, projection="orthographic" if projection == 1 else "perspective",
                  near=float(near[0]) if near is not None else None,
                  far=float(far[0]) if far is not None else None)


# ---------------------------------------------------------------------------------------------
# the scene

def object_entries(records: list) -> list[tuple]:
    """(key, tag, subclass, name, node, pointer) of every object, repeated ids included:
    under Objects, then (5.x) the top-level Models; the key is the id (7.x) or the full name
    (5.x, 6.x); an object whose key is no number or string is left out."""
    found = [(o, f"/records/{i}/children/{j}") for i, r in enumerate(records)
             if r.get("name") == "Objects" for j, o in enumerate(_kids(r))]
    found += [(r, f"/records/{i}") for i, r in enumerate(records) if r.get("name") == "Model"]
    out = []
    for obj, pointer in found:
        values = _values(obj)
        if values and isinstance(values[0], int) and not isinstance(values[0], bool):
            key, raw, sub = values[0], values[1] if len(values) > 1 else "", values[2:3]
        else:
            key, raw, sub = (values[0] if values else ""), (values[0] if values else ""), \
                values[1:2]
        if isinstance(key, (int, float, str)):
            out.append((key, obj["name"], str(sub[0]) if sub else "", split_name(raw)[1], obj,
                        pointer))
    return out


def _objects(records: list) -> tuple[dict, list]:
    """key -> (tag, subclass, name, node) of every object (`object_entries`), in order; of a
    repeated id the first one stands (ufbx keeps both)."""
    objects, order = {}, []
    for key, tag, sub, name, obj, _ in object_entries(records):
        if key not in objects:
            objects[key] = (tag, sub, name, obj)
            order.append(key)
    return objects, order


def _connections(records: list) -> list[tuple]:
    out = []
    for model in (r for r in records if r.get("name") == "Model"):       # 5.x: Children lists
        parent = (_values(model) or [""])[0]
        for listed in _kids(model, "Children"):
            out.extend(("OO", child, parent, None) for child in _values(listed))
    for section in (r for r in records if r.get("name") == "Connections"):
        for c in _kids(section):
            if c["name"] in ("C", "Connect"):
                v = _values(c)
                if len(v) >= 3 and all(isinstance(x, (int, float, str)) for x in v[1:3]):
                    out.append((str(v[0]), v[1], v[2], v[3] if len(v) > 3 else None))
    return out


def _templates(records: list) -> dict:
    """Definitions' PropertyTemplates (7.x): object tag -> {template name: properties}, the
    defaults of what an object of the tag does not set (as ufbx and the SDK read them)."""
    out: dict = {}
    for definitions in (r for r in records if r.get("name") == "Definitions"):
        for kind in _kids(definitions, "ObjectType"):
            for template in _kids(kind, "PropertyTemplate"):
                out.setdefault(_text(kind), {})[_text(template)] = properties(template)
    return out


def defaults(templates: dict, tag: str, sub: str, obj: dict) -> dict:
    """The template an object takes: `Fbx<subclass>` (FbxCamera, FbxLight, FbxMesh),
    FbxSurfacePhong / FbxSurfaceLambert by a Material's ShadingModel, else the tag's only
    one (FbxNode for Models)."""
    found = templates.get(tag) or {}
    if tag == "Material":
        shading = _text(_kid(obj, "ShadingModel")).lower()
        name = "FbxSurfacePhong" if shading == "phong" else "FbxSurfaceLambert"
    else:
        name = "Fbx" + sub
    if name in found:
        return found[name]
    return next(iter(found.values())) if len(found) == 1 else {}


def _take_models(records: list) -> dict:
    """5.x: name -> the Model of the current take (else the first), whose channels' Default
    values are the model's transform where the Model itself has none (Max 2009's 5800)."""
    for takes in (r for r in records if r.get("name") == "Takes"):
        current = _text(_kid(takes, "Current"))
        found = _kids(takes, "Take")
        take = next((t for t in found if (_values(t) or [None])[0] == current),
                    found[0] if found else None)
        return {(_values(m) or [""])[0]: m for m in _kids(take, "Model")}
    return {}


def _settings(records: list) -> dict:
    meta = {}
    for r in records:
        if r.get("name") == "GlobalSettings":
            props = properties(r)
            for key in SETTINGS:
                if key in props and props[key]:
                    meta["fbx_" + key] = props[key][0]
    return meta


def blend_shapes(scene: Scene, objects: dict, links: list, meshes: dict, unread: list) -> dict:
    """7.x blend shapes: a Geometry of class Shape (Indexes: control points, Vertices: their
    offsets) -> BlendShapeChannel -> Deformer BlendShape -> the Geometry, each by an OO
    connection; a morph target (relative) of every mesh of the geometry, named by its channel,
    in connection order. Returns {channel key: [(mesh, morph target)]}."""
    up, out = {}, {}
    for kind, child, parent, _ in links:
        if kind == "OO":
            up.setdefault(child, []).append(parent)
    for kind, child, parent, _ in links:
        tag, sub, name, shape = objects.get(child, ("", "", "", None))
        if kind != "OO" or tag != "Geometry" or sub != "Shape" or \
                objects.get(parent, ("",))[0] != "Deformer":
            continue
        channel = objects[parent][2] or name
        targets = [g for d in up.get(parent, []) if objects.get(d, ("", ""))[1] == "BlendShape"
                   for g in up.get(d, []) if g in meshes]
        indexes = _array(_kid(shape, "Indexes"), np.int64)
        offsets = _array(_kid(shape, "Vertices"), np.float64)
        offsets = offsets[:len(offsets) // 3 * 3].reshape(-1, 3)
        for geometry in targets:
            parts = [scene.meshes[m] for m in meshes[geometry]]
            points = max((int(p.metadata["fbx_control_points"].max(initial=-1)) for p in parts),
                         default=-1) + 1
            if len(indexes) != len(offsets) or (len(indexes) and (
                    int(indexes.min()) < 0 or int(indexes.max()) >= points)):
                unread.append(f"shape {name!r}: {len(indexes)} indexes, {len(offsets)} offsets "
                              f"for {points} control points: not read")
                continue
            full = np.zeros((points, 3))
            full[indexes] = offsets
            for part in parts:
                out.setdefault(parent, []).append((scene.meshes.index(part),
                                                   len(part.morph_targets)))
                part.morph_targets.append(MorphTarget(
                    channel, full[part.metadata["fbx_control_points"]], relative=True))
    return out




def skins(scene: Scene, objects: dict, links: list, meshes: dict, node_of: dict,
          unread: list) -> None:
    """7.x skins: Deformer Skin -> Geometry, SubDeformer Cluster -> Skin, the bone Model ->
    Cluster (OO). One skeleton of every bone a cluster names, each bone's parent its nearest
    ancestor among them, its bind matrix the cluster's TransformLink (16 doubles, column by
    column); each control point's influences sorted by weight, spread to the scene vertices."""
    up, down = {}, {}
    for kind, child, parent, _ in links:
        if kind == "OO":
            up.setdefault(child, []).append(parent)
            down.setdefault(parent, []).append(child)
    bones, bone_of, cluster_of = [], {}, {}
    found = []                       # (geometry, cluster, bone model)
    for key, (tag, sub, _, _) in objects.items():
        if tag != "Deformer" or sub != "Skin":
            continue
        geometries = [g for g in up.get(key, []) if g in meshes]
        for cluster in down.get(key, []):
            if objects.get(cluster, ("", ""))[1] != "Cluster":
                continue
            model = next((b for b in down.get(cluster, []) if b in node_of), None)
            if model is None:
                continue
            if model not in bone_of:
                bone_of[model] = len(bones)
                bones.append(model)
                cluster_of[model] = cluster      # the first cluster naming it: its bind
            found.extend((g, cluster, model) for g in geometries)
    if not bones:
        return

    bone_of = {model: i for i, model in enumerate(bones)}
    skeleton = Skeleton("skeleton")
    for model in bones:
        link = _array(_kid(objects[cluster_of[model]][3], "TransformLink"), np.float64)
        bind = link.reshape(4, 4).T if len(link) == 16 else np.eye(4)
        at, parent = scene.nodes[node_of[model]].parent, -1
        while at >= 0 and parent < 0:
            parent = next((bone_of[m] for m in bones if node_of[m] == at), -1)
            at = scene.nodes[at].parent
        skeleton.bones.append(Bone(scene.nodes[node_of[model]].name, parent, bind))
        scene.nodes[node_of[model]].metadata["fbx_bone"] = (len(scene.skeletons),
                                                            len(skeleton.bones) - 1)
    scene.skeletons.append(skeleton)
    for geometry in dict.fromkeys(g for g, _, _ in found):
        parts = [scene.meshes[m] for m in meshes[geometry]]
        points = max(int(p.metadata["fbx_control_points"].max(initial=-1)) for p in parts) + 1
        rows, joints, weights = [], [], []
        for g, cluster, model in found:
            if g != geometry:
                continue
            index = _array(_kid(objects[cluster][3], "Indexes"), np.int64)
            weight = _array(_kid(objects[cluster][3], "Weights"), np.float64)
            if len(index) != len(weight) or (len(index) and (int(index.min()) < 0 or
                                                             int(index.max()) >= points)):
                unread.append(f"cluster {objects[cluster][2]!r}: {len(index)} indexes, "
                              f"{len(weight)} weights for {points} control points: not read")
                continue
            rows.append(index)
            joints.append(np.full(len(index), bone_of[model]))
            weights.append(weight)
        if not rows:
            continue
        table_j, table_w = influence_tables(*(np.concatenate(a) for a in
                                              (rows, joints, weights)), points)
        for part in parts:
            cp = part.metadata["fbx_control_points"]
            part.skin = Skin(table_j[cp], table_w[cp], skeleton=len(scene.skeletons) - 1)


@hostile_numbers
def to_scene(doc: Document) -> Scene:
    """The document's scene. Huge or non-finite numbers (the rules report them) are computed
    with as they are, without numpy's warnings."""
    data = doc.data
    records = data.get("records") or []
    scene = Scene(metadata={"fbx_version": data.get("version"), **_settings(records)})
    objects, order = _objects(records)
    templates = _templates(records)

    def props_of(key) -> dict:
        tag, sub, _, obj = objects[key]
        return {**defaults(templates, tag, sub, obj), **properties(obj)}
    for key in order:           # 6.x keeps GlobalSettings among the Objects
        if objects[key][0] == "GlobalSettings":
            for k, v in _settings([objects[key][3]]).items():
                scene.metadata.setdefault(k, v)
    links = _connections(records)
    unread: list[str] = []
    parents: dict = {}              # child key -> parent keys (OO), in order
    for kind, child, parent, _ in links:
        parents.setdefault(child, []).append((parent, kind))

    materials, textures = {}, {}
    for key in order:
        tag, _, name, obj = objects[key]
        if tag == "Material":
            materials[key] = len(scene.materials)
            scene.materials.append(material_of(name, obj, props_of(key)))
        elif tag == "Texture":
            path = _text(_kid(obj, "RelativeFilename")) or _text(_kid(obj, "FileName"))
            textures[key] = path
    for kind, child, parent, prop in links:
        if child in textures and parent in materials and textures[child]:
            semantic = TEXTURE_SLOTS.get(str(prop or ""), str(prop or "diffuse"))
            scene.materials[materials[parent]].textures.append(Texture(textures[child], semantic))

    meshes = {}                      # geometry key -> mesh index
    for key in order:
        tag, sub, name, obj = objects[key]
        holds = _kid(obj, "Vertices") is not None      # without polygons: no faces (a curve)
        if (tag == "Geometry" and sub == "Mesh") or (tag == "Model" and holds):
            if not holds:
                unread.append(f"geometry {name!r}: no Vertices")
                continue
            meshes[key] = []
            for mesh in geometry_meshes(obj, name, unread):
                mesh.metadata["fbx_id"] = key
                meshes[key].append(len(scene.meshes))
                scene.meshes.append(mesh)

    models = [k for k in order if objects[k][0] == "Model"]
    node_of = {}
    takes = _take_models(records)
    for key in models:
        tag, sub, name, obj = objects[key]
        props = props_of(key)
        if "Lcl Translation" not in props and key in takes:   # 5800: the take's defaults
            props.update(_legacy_transform(takes[key]))
        node_of[key] = len(scene.nodes)
        scene.nodes.append(Node(name or f"node{len(scene.nodes)}",
                                transform=model_transform(props),
                                metadata={"fbx_id": key, "fbx_type": sub}))
    for key in models:
        node = scene.nodes[node_of[key]]
        parent = next((p for p, kind in parents.get(key, []) if kind == "OO" and p in node_of
                       and p != key), None)
        if parent is not None:
            node.parent = node_of[parent]
        if key in meshes:            # 6.x: the Model holds its geometry
            node.meshes.extend(meshes[key])
    # a cycle in the hierarchy would leave no root: break it where it closes
    for i, node in enumerate(scene.nodes):
        seen, at = {i}, node.parent
        while at >= 0:
            if at in seen:
                unread.append(f"model {node.name!r}: its parents form a cycle; made a root")
                node.parent = -1
                break
            seen.add(at)
            at = scene.nodes[at].parent
    for kind, child, parent, _ in links:
        if kind != "OO" or parent not in node_of:
            continue
        node = scene.nodes[node_of[parent]]
        if child in meshes:
            node.meshes.extend(m for m in meshes[child] if m not in node.meshes)
    slots: dict = {}                 # model -> its materials in connection order (the slots)
    for kind, child, parent, _ in links:
        if child in materials and parent in node_of:
            slots.setdefault(parent, []).append(materials[child])
    for key, found in slots.items():
        for m in scene.nodes[node_of[key]].meshes:
            mesh = scene.meshes[m]
            slot = mesh.metadata.get("fbx_material_slot", 0)
            if mesh.material is None and 0 <= slot < len(found):
                mesh.material = found[slot]      # a mesh shared by models: the first one's
    morphs = blend_shapes(scene, objects, links, meshes, unread)
    attributes = {}                  # NodeAttribute (7.x) or the Model itself (6.x)
    for key in order:
        tag, sub, name, obj = objects[key]
        if tag == "NodeAttribute" or (tag == "Model" and not str(key).isdigit()):
            attributes[key] = (sub, name, obj)
    for kind, child, parent, _ in [("OO", k, k, None) for k in models] + links:
        if kind != "OO" or child not in attributes or parent not in node_of:
            continue
        sub, name, obj = attributes[child]
        props = props_of(child)
        node = scene.nodes[node_of[parent]]
        if sub == "Light" and node.light is None:
            node.light = len(scene.lights)
            scene.lights.append(light_of(node.name, props))
        elif sub == "Camera" and node.camera is None:
            node.camera = len(scene.cameras)
            scene.cameras.append(camera_of(node.name, props))
    skins(scene, objects, links, meshes, node_of, unread)
    for mesh in scene.meshes:
        mesh.metadata.pop("fbx_control_points", None)
    for key in models:                # the geometric transform moves the meshes, not the children
        index = node_of[key]
        node = scene.nodes[index]
        shift = geometric_transform(props_of(key))
        if node.meshes and shift is not None:
            scene.nodes.append(Node(node.name, parent=index, transform=shift, meshes=node.meshes,
                                    metadata={"fbx_geometric_transform": True}))
            node.meshes = []
    from modelgram.schemas.fbx.anim import animations
    animations(scene, records, objects, order, links, node_of, props_of, morphs, unread)
    if unread:
        scene.metadata["unread"] = unread
    return scene


from modelgram.schemas.fbx.write import HOLDS, NEEDS, from_scene, plan_lines  # noqa: E402,F401
