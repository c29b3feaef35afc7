"""OBJ (+ MTL) <-> scene.

Reading: one mesh per (object, groups, material) and primitive, in order of first use, as
assimp and ufbx split them. Corners are (v, vt, vn) triplets; equal triplets become one scene
vertex, so a vertex is duplicated only where its corners disagree on vt or vn. Polygons are
triangulated: convex ones as fans (vectorised), concave ones by ear clipping on the polygon's
plane. Lines become 2-vertex segments, points 1-vertex faces. Without `vn`, normals are
generated: smooth within a smoothing group (`s n`), flat for faces with `s off`.
Writing: one `o`/`usemtl` run per mesh, shared streams of v/vt/vn, and an MTL library.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from modelgram.runtime.document import Document
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.lines import read_args
from modelgram.runtime.convert import Holds
from modelgram.runtime.scene.names import readable
from modelgram.runtime.scene.conditioners import NO_EMPTY
from modelgram.runtime.scene import Material, Mesh, Node, Scene, Texture
from modelgram.runtime.scene.topology import (
    triangulate, vertex_normals, weld_index_rows,
)
from modelgram.runtime.textual import integer, shortest_decimals
from modelgram.schemas.obj.views import colors, normals, positions, resolved, texcoords

NEEDS = {"obj": (NO_EMPTY,)}        # OBJ holds polygons, lines and points as they are
# what OBJ holds of a scene, for convert's plan (runtime/convert.py)
HOLDS = {"obj": Holds(unused_materials=False, unique_mesh_names=True,
                      empty_meshes=False, primitives=("triangles", "polygons", "lines", "points"),
                      uv_sets=1, colours=1,
                      notes={"colours": "as RGB after the position (alpha is not kept)"})}


# ---------------------------------------------------------------------------------------------
# OBJ -> scene

def _materials(doc: Document) -> dict[str, Material]:
    """The materials of the libraries the document's mtllib statements name, beside its file."""
    from modelgram.runtime import registry
    from modelgram.schemas.obj.libraries import libraries
    mtl = registry.get("mtl")
    out: dict[str, Material] = {}
    for _, _, library in libraries(doc, doc.spec.grammar, "mtllib"):
        if isinstance(library, ModelgramError):
            continue                                      # validation reports it
        for material in library_materials_of(library, mtl.grammar):
            out.setdefault(material.name, material)
    return out


_TEXTURES = {"map_Kd": "diffuse", "map_Ks": "specular", "map_Ka": "ambient",
             "map_Ke": "emissive", "map_Ns": "shininess", "map_d": "opacity",
             "map_bump": "bump", "map_Bump": "bump", "bump": "bump", "norm": "normal",
             "map_norm": "normal", "disp": "displacement", "map_disp": "displacement",
             "refl": "reflection", "map_refl": "reflection", "decal": "decal",
             "map_Pr": "roughness", "map_Pm": "metallic", "map_Ps": "sheen"}
_COLOURS = {"Kd": "diffuse", "Ks": "specular", "Ka": "ambient", "Ke": "emissive"}


def library_materials_of(library: Document, grammar) -> list[Material]:
    """The materials of an MTL document, in order."""
    out: list[Material] = []
    current = None
    for it in library.data["statements"]:
        keyword, args = it.get("keyword"), it.get("args", "")
        stmt = grammar.by_keyword.get(keyword)
        if keyword == "newmtl":
            current = Material(args.strip())
            out.append(current)
            continue
        if current is None or stmt is None:
            continue
        value, problems = read_args(grammar, stmt, args)
        if keyword in _COLOURS and isinstance(value, dict) and "rgb" in value and None not in value["rgb"]:
            setattr(current, _COLOURS[keyword], (*value["rgb"], 1.0))
        elif keyword in _TEXTURES and isinstance(value, dict) and value.get("file"):
            current.textures.append(Texture(value["file"].replace("\\", "/"), _TEXTURES[keyword],
                                            options=value["options"]))
        elif keyword == "Ns" and value and value[0] is not None:
            current.shininess = value[0]
        elif keyword == "d":
            numbers = [t for t in args.split() if t != "-halo"]
            try:
                current.opacity = float(numbers[-1])
            except (ValueError, IndexError):
                pass
        elif keyword == "Tr" and value and value[0] is not None and current.opacity is None:
            current.opacity = 1.0 - value[0]
        else:
            current.properties[keyword] = value if not problems else args
    for m in out:
        if m.diffuse is not None and m.opacity is not None:
            m.diffuse = (*m.diffuse[:3], m.opacity)
    return out


def to_scene(doc: Document, triangulate_polygons: bool = False) -> Scene:
    items = doc.data["statements"]
    v, vt, vn = positions(doc), texcoords(doc), normals(doc)
    rgba = colors(doc)
    library = _materials(doc)
    state = {"o": "", "g": "default", "usemtl": None, "s": 0}
    pieces: dict[tuple, list] = {}
    order: list[tuple] = []
    elements = {kw: {i: (sizes, idx) for i, sizes, idx, _ in resolved(doc, kw)}
                for kw in ("f", "l", "p")}
    # every material a usemtl names, in order of first use, faces or not (as ufbx lists them)
    materials: list[Material] = []
    material_index: dict[str, int] = {}
    for i, it in enumerate(items):
        kw = it.get("keyword")
        if kw == "o":                  # a new object starts in the default group
            state["o"], state["g"] = it.get("args", "").strip(), "default"
        elif kw == "usemtl":
            state[kw] = name = it.get("args", "").strip()
            if name not in material_index:
                material_index[name] = len(materials)
                materials.append(library.get(name) or Material(name, properties={"undefined": True}))
        elif kw == "g":
            state["g"] = " ".join(it.get("args", "").split()) or "default"
        elif kw == "s":
            a = it.get("args", "").strip().lower()
            state["s"] = integer(a) or 0          # off, none and malformed groups are 0
        elif kw in elements and i in elements[kw]:
            primitive = {"f": "triangles", "l": "lines", "p": "points"}[kw]
            key = (primitive, state["o"], state["g"], state["usemtl"])
            if key not in pieces:
                pieces[key] = []
                order.append(key)
            pieces[key].append((*elements[kw][i], state["s"]))
    meshes, nodes = [], [Node("root")]
    for key in order:
        primitive, obj, group, mat = key
        mesh = _mesh(key, pieces[key], v, vt, vn, rgba, triangulate_polygons)
        if mesh is None:
            continue
        if mat is not None:
            mesh.material = material_index[mat]
        nodes.append(Node(mesh.name, parent=0, meshes=[len(meshes)]))
        meshes.append(mesh)
    if not pieces and len(v):          # vertices and no elements: a point cloud, as assimp reads it
        n = len(v)
        cloud = Mesh("points", positions=v, faces=np.arange(n).reshape(-1, 1), primitive="points",
                     metadata={"obj_object": "", "obj_group": "", "dropped_elements": 0,
                               "obj_corners": n})
        if rgba is not None:
            c = rgba.copy()
            c[np.isnan(c).any(axis=1)] = (0, 0, 0, 1)
            cloud.colors = [c.astype(np.float32)]
        nodes.append(Node("points", parent=0, meshes=[0]))
        meshes.append(cloud)
    for named in (*meshes, *nodes):                # text every writer can encode
        named.name = readable(named.name)
    materials = [dataclasses.replace(m, name=readable(m.name)) for m in materials]
    return Scene(meshes=meshes, materials=materials, nodes=nodes,
                 metadata={"source_format": "obj"})


def _mesh(key, parts, v, vt, vn, rgba, triangulate_polygons):
    primitive, obj, group, mat = key
    sizes = np.concatenate([p[0] for p in parts])
    index = np.concatenate([p[1] for p in parts])
    smooth = np.concatenate([np.full(len(p[0]), p[2]) for p in parts])
    least = {"triangles": 3, "lines": 2, "points": 1}[primitive]
    # an element with a missing position or too few corners is dropped, as assimp does
    bad_corner = index[:, 0] < 0
    keep = sizes >= least                   # least >= 1: an empty element is dropped too
    if bad_corner.any():
        keep &= np.bincount(np.repeat(np.arange(len(sizes)), sizes)[bad_corner],
                            minlength=len(sizes)) == 0
    dropped = int(len(sizes) - np.count_nonzero(keep))
    if dropped:
        corner_keep = np.repeat(keep, sizes)
        sizes, index, smooth = sizes[keep], index[corner_keep], smooth[keep]
    if not len(sizes):
        return None
    has_vt = (index[:, 1] >= 0).any()
    has_vn = (index[:, 2] >= 0).all() and primitive == "triangles"
    face_of_corner = np.repeat(np.arange(len(sizes)), sizes)
    key_cols = [index[:, 0], index[:, 1] if has_vt else np.zeros(len(index), np.int64)]
    generate = primitive == "triangles" and not has_vn
    if has_vn:
        key_cols.append(index[:, 2])
    elif generate:          # a vertex is shared only within its smoothing group
        corner_smooth = smooth[face_of_corner]
        key_cols.append(np.where(corner_smooth > 0, corner_smooth, -1 - face_of_corner))
    # scene vertices in (v, vt, vn) order: a file whose corners never split writes back as it was
    ids, first = weld_index_rows(key_cols)
    src = index[first]
    name = " ".join(x for x in (obj, group if group != "default" or not obj else "") if x) or group
    mesh_positions = v[src[:, 0]]
    if primitive == "triangles":
        if (sizes == 3).all():
            faces_, face_sizes = ids.reshape(-1, 3), None
        elif triangulate_polygons:
            tri, _ = triangulate(sizes, np.arange(len(index)), v[index[:, 0]])
            faces_ = ids[tri]
            face_sizes = None
        else:
            faces_, face_sizes = ids, sizes
            primitive = "polygons"
    elif primitive == "lines":
        starts = np.concatenate(([0], np.cumsum(sizes)))[:-1]
        seg_first = np.concatenate([s + np.arange(n - 1) for s, n in zip(starts.tolist(), sizes.tolist())])
        faces_, face_sizes = np.stack([ids[seg_first], ids[seg_first + 1]], axis=1), None
    else:
        faces_, face_sizes = ids.reshape(-1, 1), None
    mesh = Mesh(name=name or "default", positions=mesh_positions, faces=faces_,
                primitive=primitive, face_sizes=face_sizes,
                metadata={"obj_object": obj, "obj_group": group, "dropped_elements": dropped,
                          # corners as assimp and ufbx count them: a polyline's per segment
                          "obj_corners": int(faces_.size if primitive == "lines" else sizes.sum())})
    if has_vt:
        uv = vt[np.maximum(src[:, 1], 0)] if len(vt) else np.zeros((len(src), 2))
        uv[src[:, 1] < 0] = 0
        mesh.texcoords = [uv[:, :2] if uv.shape[1] >= 2 else np.pad(uv, ((0, 0), (0, 1)))]
    if has_vn:
        mesh.normals = vn[src[:, 2]]
    elif generate and primitive in ("triangles", "polygons"):
        weighed = mesh.faces if primitive == "triangles" else \
            ids[triangulate(sizes, np.arange(len(index)), v[index[:, 0]])[0]]
        mesh.normals = vertex_normals(mesh.positions, weighed)
    if rgba is not None:
        c = rgba[src[:, 0]]
        c[np.isnan(c).any(axis=1)] = (0, 0, 0, 1)         # assimp's colour for uncoloured ones
        with np.errstate(over="ignore"):
            mesh.colors = [c.astype(np.float32)]
    return mesh


# ---------------------------------------------------------------------------------------------
# scene -> OBJ (+ MTL)

def from_scene(scene: Scene, name: str = "model", **_) -> Document:
    """An OBJ document with shared v/vt/vn streams, one `o` + `usemtl` run of faces per mesh,
    and an MTL library beside it (doc.meta["companions"])."""
    items: list[dict] = []
    materials = scene.materials
    library = f"{name}.mtl"
    if materials:
        items.append({"keyword": "mtllib", "args": library})
    base = {"v": 0, "vt": 0, "vn": 0}
    taken: set[str] = set()
    for m in scene.meshes:
        n = len(m.positions)
        name = m.name or "mesh"
        while name in taken:           # one object per mesh: a repeated name would merge them
            name += "_"
        taken.add(name)
        # a float32's own digits, not float64's: to_scene reads positions and colours back as
        # float32 (uv and normals as float64, so those keep every digit of what they hold)
        vals = shortest_decimals(m.positions)
        if m.colors:
            vals = np.concatenate([vals, shortest_decimals(np.asarray(m.colors[0])[:, :3])],
                                  axis=1)
        items.append({"keyword": "o", "args": name})
        items.append({"keyword": "v", "values": vals})
        uv = m.texcoords[0] if m.texcoords else None
        if uv is not None:
            items.append({"keyword": "vt", "values": np.asarray(uv, np.float64)})
        if m.normals is not None and m.primitive in ("triangles", "polygons"):
            items.append({"keyword": "vn", "values": np.asarray(m.normals, np.float64)})
        if m.material is not None and m.material < len(materials):
            items.append({"keyword": "usemtl", "args": materials[m.material].name})
        faces_ = np.asarray(m.faces, np.int64)
        if m.primitive == "polygons" and m.face_sizes is not None:
            sizes, flat = np.asarray(m.face_sizes, np.int64), faces_.reshape(-1)
        else:
            faces_ = faces_.reshape(len(faces_), -1)
            sizes, flat = np.full(len(faces_), faces_.shape[1]), faces_.reshape(-1)
        keyword = {"triangles": "f", "polygons": "f", "lines": "l", "points": "p"}[m.primitive]
        slots = [True, uv is not None and keyword != "p",
                 m.normals is not None and keyword == "f"]
        form = {(True, False, False): "v", (True, True, False): "v/vt",
                (True, False, True): "v//vn", (True, True, True): "v/vt/vn"}[tuple(slots)]
        index = np.zeros((len(flat), 3), np.int64)
        index[:, 0] = flat + base["v"] + 1
        if slots[1]:
            index[:, 1] = flat + base["vt"] + 1
        if slots[2]:
            index[:, 2] = flat + base["vn"] + 1
        items.append({"keyword": keyword, "form": form, "sizes": sizes, "index": index})
        base["v"] += n
        base["vt"] += n if uv is not None else 0
        base["vn"] += n if m.normals is not None and m.primitive in ("triangles", "polygons") else 0
    doc = Document("obj", {"statements": items})
    if materials:
        doc.meta["companions"] = {library: mtl_document(materials)}
    return doc


_SEMANTIC_MAP = {v: k for k, v in reversed(list(_TEXTURES.items()))}


def mtl_document(materials: list[Material]) -> Document:
    from modelgram.runtime.textual import format_number
    items = []
    for m in materials:
        items.append({"keyword": "newmtl", "args": m.name})
        for attr, keyword in (("ambient", "Ka"), ("diffuse", "Kd"), ("specular", "Ks"),
                              ("emissive", "Ke")):
            value = getattr(m, attr)
            if value is not None:
                items.append({"keyword": keyword, "args": " ".join(format_number(x) for x in value[:3])})
        if m.shininess is not None:
            items.append({"keyword": "Ns", "args": format_number(m.shininess)})
        if m.opacity is not None:
            items.append({"keyword": "d", "args": format_number(m.opacity)})
        for t in m.textures:
            keyword = _SEMANTIC_MAP.get(t.semantic, "map_Kd")
            options = " ".join(f"{k} {v if isinstance(v, str) else ' '.join(map(str, v))}"
                               .strip() for k, v in (t.options or {}).items()
                               if k.startswith("-"))       # MTL's own options: -s, -bm, ...
            items.append({"keyword": keyword, "args": f"{options} {t.path}".strip()})
    return Document("mtl", {"statements": items})
