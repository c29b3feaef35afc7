"""scene -> COLLADA 1.4.1, or 1.5.0 on request (writing; `scene.py` re-exports `from_scene`,
`HOLDS`, `NEEDS`; the 1.5.0 spellings: `as_version` at the end).

Every scene mesh is one `<geometry>` whose `<mesh>` has a `float_array` source (with its
accessor) for positions, normals, each texcoord set and each colour set, a `<vertices>` of the
positions, and one primitive: `<triangles>`, `<polylist>` (a polygon mesh: `vcount` from
`face_sizes`) or `<lines>`, its inputs all at offset 0 (the scene's vertices are already one
index a corner). Nodes become a `<visual_scene>`'s `<node>` tree (a `<matrix>` where the
transform is not the identity), each mesh of a node an `<instance_geometry>` whose
`<bind_material>` binds the primitive's material symbol (and texcoord sets by
`bind_vertex_input`). Materials: profile_COMMON effects, `<lambert>` (or `<phong>` where a
specular colour or shininess is set), colours or a diffuse `<texture>` through `surface` and
`sampler2D` newparams and an `<image>`. `asset` has `up_axis` / `unit` from scene.metadata.
Skins, morphs, skeletons, animations, cameras and lights: write_motion.py, called last.
Counts and ids are derived here, never taken from the scene. Names are made xs:NCNames (the
1.4.1 schema types `@name` so), a name that is none kept as it is in an `<extra>` of profile
"modelgram" (the reader prefers it). Facts and decisions: spec_notes/collada.md ("Writing").
"""

from __future__ import annotations

import re
from datetime import datetime, timezone
from urllib.parse import quote

import numpy as np

from modelgram.runtime.convert import Holds
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError
from modelgram.runtime.scene import Material, Mesh, Scene
from modelgram.runtime.scene.conditioners import NO_EMPTY
from modelgram.runtime.textual import format_number, shortest_decimals, spell
from modelgram.schemas.collada import write_motion

VERSION = "1.4.1"
PROFILE = "modelgram"           # our <extra> technique: names that are no xs:NCName
NEEDS = {"collada": (NO_EMPTY,)}
# what a COLLADA document we write holds of a scene, for convert's plan (runtime/convert.py):
# skeletons, skins, morphs, animations, cameras and lights too (write_motion.py);
# materials are referred to by id, so two of one name are both kept
HOLDS = {"collada": Holds(empty_meshes=False, primitives=("triangles", "polygons", "lines"),
                          uv_sets=None, colours=8, node_transforms=True, tangents=True,
                          texture_semantics=("diffuse",), merges_named_materials=False,
                          skeletons=None, skinned=True, skeleton_animations=None,
                          morph_frames=True, poses=True, frame_animations=None,
                          pose_animations=None, node_animations=None, cameras=None,
                          lights=None, unplayed_frames=True,
                          notes={"polygons": "as <polylist>",
                                 "tangents": "as TEXTANGENT / TEXBINORMAL, xyz (the "
                                             "handedness w is not kept)",
                                 "skeleton_animations": "as TRANSFORM matrices a key",
                                 "node_animations": "as TRANSFORM matrices a key",
                                 "frame_animations": "as morph weights stepping (STEP)",
                                 "morph_frames": "as morph targets (NORMALIZED)"})}

_PARAMS = {3: ("X", "Y", "Z"), 2: ("S", "T"), 4: ("R", "G", "B", "A")}
_UV_PARAMS = {1: ("S",), 2: ("S", "T"), 3: ("S", "T", "P")}
_NOT_NCNAME = re.compile(r"[^A-Za-z0-9_.\-]")
# characters XML 1.0 cannot hold (controls but tab, newline and return; surrogates; U+FFFE/F)
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def ncname(name: str, fallback: str) -> str:
    """`name` as an xs:NCName: characters other than ASCII letters, digits, "_", ".", "-"
    become "_", and a name not starting with a letter or "_" gets "_" before it."""
    out = _NOT_NCNAME.sub("_", name or "") or fallback
    return out if out[0].isalpha() or out[0] == "_" else "_" + out


def named(name: str, fallback: str) -> dict:
    """An element's `@name` (an NCName) and, where the name is none, the name as it is in an
    `<extra>` of our profile (`<technique profile="modelgram"><name>`), which the reader
    prefers: the caller puts `extra` last, where the schema has it."""
    safe = ncname(name, fallback)
    out: dict = {"@name": safe}
    kept = _NOT_XML.sub("", name or "")     # what XML cannot hold is left out of the name
    if kept and safe != kept:
        out["extra"] = [{"technique": [{"@profile": PROFILE, "name": [{"#text": kept}]}]}]
    return out


def _last(d: dict, key: str = "extra") -> dict:
    """`d` with its `key` moved to the end (where the schema puts `<extra>`)."""
    if key in d:
        d[key] = d.pop(key)
    return d


def _numbers(values) -> str:
    """Numbers spelled as format_number spells each, space-separated: one spell of them all."""
    flat = np.asarray(values, np.float64).reshape(-1)
    prefix = np.ones(len(flat), np.int8)
    prefix[:1] = 0
    return spell(flat, [b"", b" "], prefix).decode("ascii")


def _source(sid: str, values: np.ndarray, params: tuple[str, ...]) -> dict:
    values = np.asarray(values)
    width = len(params)
    flat = shortest_decimals(values[:, :width]).reshape(-1)
    return {"@id": sid,
            "float_array": [{"@id": f"{sid}-array", "@count": str(len(flat)), "#text": flat}],
            "technique_common": [{"accessor": [{
                "@source": f"#{sid}-array", "@count": str(len(values)), "@stride": str(width),
                "param": [{"@name": p, "@type": "float"} for p in params]}]}]}


def _check(mesh: Mesh, i: int) -> None:
    if mesh.primitive not in HOLDS["collada"].primitives:
        raise BuildError(f"mesh {i} ({mesh.name!r}) is of primitive {mesh.primitive!r}: COLLADA "
                         "1.4.1 holds triangles, polygons and lines", path=f"/meshes/{i}")
    for what, a in (("positions", mesh.positions), ("normals", mesh.normals),
                    *((f"texcoords/{k}", t) for k, t in enumerate(mesh.texcoords)),
                    *((f"colors/{k}", c) for k, c in enumerate(mesh.colors))):
        if a is not None and not np.isfinite(np.asarray(a, np.float64)).all():
            raise BuildError(f"mesh {i} ({mesh.name!r}): its {what} are not all finite "
                             "numbers (xs:double NaN / INF would be written)",
                             path=f"/meshes/{i}/{what}")


def _geometry(mesh: Mesh, i: int, symbol: str | None) -> dict:
    gid = f"geometry{i}"
    sources = [_source(f"{gid}-positions", mesh.positions, _PARAMS[3])]
    inputs = [{"@semantic": "VERTEX", "@source": f"#{gid}-vertices", "@offset": "0"}]
    if mesh.normals is not None and len(mesh.normals):
        sources.append(_source(f"{gid}-normals", mesh.normals, _PARAMS[3]))
        inputs.append({"@semantic": "NORMAL", "@source": f"#{gid}-normals", "@offset": "0"})
    for k, uv in enumerate(mesh.texcoords):
        sources.append(_source(f"{gid}-texcoords{k}", uv, _UV_PARAMS[min(np.shape(uv)[1], 3)]))
        inputs.append({"@semantic": "TEXCOORD", "@source": f"#{gid}-texcoords{k}",
                       "@offset": "0", "@set": str(k)})
    for semantic, what, values in (("TEXTANGENT", "tangents", mesh.tangents),
                                   ("TEXBINORMAL", "bitangents", mesh.bitangents)):
        if values is not None and len(values):     # xyz: pycollada refuses a fourth param
            sources.append(_source(f"{gid}-{what}", values, _PARAMS[3]))
            inputs.append({"@semantic": semantic, "@source": f"#{gid}-{what}", "@offset": "0",
                           "@set": "0"})
    for k, colour in enumerate(mesh.colors):
        colour = np.asarray(colour)
        sources.append(_source(f"{gid}-colors{k}", colour, _PARAMS[4][:colour.shape[1]]))
        inputs.append({"@semantic": "COLOR", "@source": f"#{gid}-colors{k}", "@offset": "0",
                       "@set": str(k)})
    sizes, flat = mesh.corners()
    primitive: dict = {"@count": str(len(sizes))}
    if symbol is not None:
        primitive["@material"] = symbol
    primitive["input"] = inputs
    if mesh.primitive == "polygons":
        tag = "polylist"
        primitive["vcount"] = [{"#text": sizes.astype(np.int64)}]
    else:
        tag = "lines" if mesh.primitive == "lines" else "triangles"
    primitive["p"] = [{"#text": flat.astype(np.int64)}]
    body = {"source": sources,
            "vertices": [{"@id": f"{gid}-vertices",
                          "input": [{"@semantic": "POSITION", "@source": f"#{gid}-positions"}]}],
            tag: [primitive]}
    return _last({"@id": gid, **named(mesh.name, gid), "mesh": [body]})


def _colour(value) -> dict:
    c = [float(x) for x in value] + [1.0] * (4 - len(value))
    return {"color": [{"#text": _numbers(c[:4])}]}


_OPAQUE = ("A_ONE", "RGB_ZERO")          # 1.4.1's fx_opaque_enum


def _float(value) -> dict:
    return {"float": [{"#text": format_number(float(value))}]}


def _effect(material: Material, k: int, images: list[dict]) -> dict:
    eid = f"effect{k}"
    newparams, texture = [], None
    diffuse_textures = [t for t in material.textures if t.semantic == "diffuse"]
    if diffuse_textures:
        t = diffuse_textures[0]
        image = f"image{len(images)}"
        images.append({"@id": image, "@name": ncname(t.path.rsplit("/", 1)[-1], image),
                       "init_from": [{"#text": quote(t.path, safe="/:._-~")}]})
        newparams = [{"@sid": f"{image}-surface",
                      "surface": [{"@type": "2D", "init_from": [{"#text": image}]}]},
                     {"@sid": f"{image}-sampler",
                      "sampler2D": [{"source": [{"#text": f"{image}-surface"}]}]}]
        texture = {"texture": [{"@texture": f"{image}-sampler", "@texcoord": f"UVSET{t.uv_set}"}]}
    phong = material.specular is not None or material.shininess is not None
    props = material.properties
    # blinn where the scene says so (read from COLLADA), else phong; it has phong's children
    kind = ("blinn" if props.get("shading") == "blinn" else "phong") if phong else "lambert"
    shader: dict = {}
    if material.emissive is not None:
        shader["emission"] = [_colour(material.emissive)]
    if material.ambient is not None:
        shader["ambient"] = [_colour(material.ambient)]
    if texture is not None:
        shader["diffuse"] = [texture]
    elif material.diffuse is not None:
        shader["diffuse"] = [_colour(material.diffuse)]
    if phong and material.specular is not None:
        shader["specular"] = [_colour(material.specular)]
    if phong and material.shininess is not None:
        shader["shininess"] = [_float(material.shininess)]
    if props.get("reflective") is not None:
        shader["reflective"] = [_colour(props["reflective"])]
    if props.get("reflectivity") is not None:
        shader["reflectivity"] = [_float(props["reflectivity"])]
    if material.opacity is not None:         # A_ONE: opacity = transparent.a x transparency
        shader["transparent"] = [{"@opaque": "A_ONE", **_colour((1.0, 1.0, 1.0, 1.0))}]
        shader["transparency"] = [_float(material.opacity)]
    else:                                     # as read from COLLADA
        if props.get("transparent") is not None:
            opaque = props.get("opaque")
            shader["transparent"] = [{**({"@opaque": opaque} if opaque in _OPAQUE else {}),
                                      **_colour(props["transparent"])}]
        if props.get("transparency") is not None:
            shader["transparency"] = [_float(props["transparency"])]
    if props.get("index_of_refraction") is not None:
        shader["index_of_refraction"] = [_float(props["index_of_refraction"])]
    profile = {**({"newparam": newparams} if newparams else {}),
               "technique": [{"@sid": "common", kind: [shader]}]}
    return {"@id": eid, "@name": ncname(material.name, eid), "profile_COMMON": [profile]}


def _asset(meta: dict) -> dict:
    now = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    asset: dict = {"contributor": [{"authoring_tool": [{"#text": "modelgram"}]}],
                   "created": [{"#text": str(meta.get("collada_created", now))}],
                   "modified": [{"#text": now}]}
    if "unit_meter" in meta:
        asset["unit"] = [{"@name": ncname(str(meta.get("unit_name", "meter")), "meter"),
                          "@meter": format_number(float(meta["unit_meter"]))}]
    up = meta.get("collada_up_axis") or (f"{str(meta['up_axis']).upper()}_UP"
                                         if meta.get("up_axis") else None)
    if up in ("X_UP", "Y_UP", "Z_UP"):
        asset["up_axis"] = [{"#text": up}]
    return asset


def _node(scene: Scene, i: int, symbols: dict, children: dict) -> dict:
    node = scene.nodes[i]
    out: dict = {"@id": f"node{i}", **named(node.name, f"node{i}")}
    m = np.asarray(node.transform, np.float64)
    if not np.allclose(m, np.eye(4), rtol=0, atol=0):
        out["matrix"] = [{"@sid": "transform", "#text": _numbers(m)}]
    instances = [_instance(scene, j, symbols) for j in node.meshes if 0 <= j < len(scene.meshes)]
    if instances:
        out["instance_geometry"] = instances
    below = [_node(scene, c, symbols, children) for c in children.get(i, [])]
    if below:
        out["node"] = below
    return _last(out)


def _instance(scene: Scene, j: int, symbols: dict) -> dict:
    inst: dict = {"@url": f"#geometry{j}"}
    symbol = symbols.get(j)
    if symbol is not None:
        binding = {"@symbol": symbol, "@target": f"#{symbol}"}
        sets = {t.uv_set for t in scene.materials[scene.meshes[j].material].textures}
        if sets:
            binding["bind_vertex_input"] = [
                {"@semantic": f"UVSET{s}", "@input_semantic": "TEXCOORD", "@input_set": str(s)}
                for s in sorted(sets)]
        inst["bind_material"] = [{"technique_common": [{"instance_material": [binding]}]}]
    return inst


def from_scene(scene: Scene, version: str | None = None, **_) -> Document:
    """A COLLADA document of the scene's meshes, materials and node tree: 1.4.1, or 1.5.0
    where `version` says so ("1.5" / "1.5.0"; `as_version`)."""
    target = _version(version)
    if not scene.meshes:
        raise BuildError("the scene has no meshes: nothing to write into a COLLADA document",
                         path="/meshes")
    for i, mesh in enumerate(scene.meshes):
        _check(mesh, i)
    symbols = {j: f"material{m.material}" for j, m in enumerate(scene.meshes)
               if m.material is not None and 0 <= m.material < len(scene.materials)}
    images: list[dict] = []
    effects = [_effect(m, k, images) for k, m in enumerate(scene.materials)]
    materials = [_last({"@id": f"material{k}", **named(m.name, f"material{k}"),
                        "instance_effect": [{"@url": f"#effect{k}"}]})
                 for k, m in enumerate(scene.materials)]
    geometries = [_geometry(m, j, symbols.get(j)) for j, m in enumerate(scene.meshes)]

    children: dict[int, list[int]] = {}
    roots = []
    for i, node in enumerate(scene.nodes):
        parent = node.parent if 0 <= node.parent < len(scene.nodes) and node.parent != i else -1
        (children.setdefault(parent, []) if parent >= 0 else roots).append(i)
    # one root without a transform or meshes is the visual scene itself (as the reader makes it)
    top = roots
    name = "scene"
    if len(roots) == 1 and not scene.nodes[roots[0]].meshes and \
            np.allclose(scene.nodes[roots[0]].transform, np.eye(4), rtol=0, atol=0):
        name = scene.nodes[roots[0]].name
        top = children.get(roots[0], [])
    nodes = [_node(scene, i, symbols, children) for i in top]
    placed = {j for n in scene.nodes for j in n.meshes}
    unplaced = [j for j in range(len(scene.meshes)) if j not in placed]
    if unplaced or not nodes:          # a mesh no node holds is not lost: a node of its own
        nodes.append({"@id": f"node{len(scene.nodes)}", "@name": "meshes",
                      "instance_geometry": [_instance(scene, j, symbols) for j in unplaced]})

    data: dict = {"@version": VERSION, "asset": [_asset(scene.metadata)]}
    if images:
        data["library_images"] = [{"image": images}]
    if effects:
        data["library_effects"] = [{"effect": effects}]
        data["library_materials"] = [{"material": materials}]
    data["library_geometries"] = [{"geometry": geometries}]
    data["library_visual_scenes"] = [{"visual_scene": [
        _last({"@id": "visual_scene", **named(name, "scene"), "node": nodes})]}]
    data["scene"] = [{"instance_visual_scene": [{"@url": "#visual_scene"}]}]
    write_motion.add(scene, data)        # skins, morphs, animations, cameras, lights
    return Document("collada", as_version(data, target))


# -- the version written ----------------------------------------------------------------------
# The document is made as 1.4.1; `as_version` then changes what 1.5.0 spells otherwise (the
# engine puts a document whose @version is 1.5.0 in 1.5's namespace).

VERSIONS = {"1.4": "1.4.1", "1.4.1": "1.4.1", "1.5": "1.5.0", "1.5.0": "1.5.0"}


def _version(version: str | None) -> str:
    if version is None:
        return VERSION
    if str(version) not in VERSIONS:
        raise BuildError(f"COLLADA {version} is not written: modelgram writes COLLADA 1.4.1 "
                         "(the default) and 1.5.0 (\"1.5\")", path="/@version")
    return VERSIONS[str(version)]


def as_version(data: dict, version: str) -> dict:
    """A 1.4.1 document's data as `version` writes it. 1.5.0: an `<image>`'s path in
    `<init_from><ref>`; no `<surface>` or `<sampler2D>` newparam: the official 1.5 XSD
    derives `sampler2D` by a restriction without a content model, so a sampler holding its
    `<instance_image>` breaks it (the Khronos CTS 1.5 files too), and assimp 5.2.5 fails on
    an empty sampler and on a `<texture>` reaching a 1.5 image (it never reads a 1.5 image's
    path). So the texture's `<instance_image>` goes in its `<extra>` of our profile, which
    the reader follows (spec_notes/collada.md, "Writing 1.5"). Everything else is spelled
    alike in the two schemas."""
    if version == VERSION:
        return data
    data["@version"] = version
    for library in data.get("library_images", []):
        for image in library.get("image", []):
            image["init_from"] = [{"ref": [{"#text": i["#text"]}]} for i in image["init_from"]]
    for library in data.get("library_effects", []):
        for effect in library.get("effect", []):
            for profile in effect.get("profile_COMMON", []):
                params = profile.pop("newparam", [])
                images = {p["@sid"]: p["surface"][0]["init_from"][0]["#text"]
                          for p in params if "surface" in p}
                images.update({p["@sid"]: images[p["sampler2D"][0]["source"][0]["#text"]]
                               for p in params if "sampler2D" in p})
                for technique in profile["technique"]:
                    for texture in _textures(technique):
                        texture["extra"] = [{"technique": [{
                            "@profile": PROFILE,
                            "instance_image": [{"@url": f"#{images[texture['@texture']]}"}]}]}]
    return data


def _textures(technique: dict) -> list[dict]:
    """The `<texture>` elements of a technique's shader's colour-or-texture children."""
    return [t for shader in technique.values() if isinstance(shader, list)
            for s in shader for child in s.values() if isinstance(child, list)
            for c in child if isinstance(c, dict) for t in c.get("texture", [])]
