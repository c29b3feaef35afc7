"""scene -> FBX 7.4 / 7.5 node document, binary or ASCII (writing; `scene.py` re-exports
`from_scene`, `HOLDS`, `NEEDS`, `plan_lines`).

One node tree, as the FBX SDK (and Blender's exporter) lays it out: FBXHeaderExtension,
FileId, CreationTime, Creator, GlobalSettings (axes, unit scale, time mode), Documents,
References, Definitions (each object type's count, derived), Objects, Connections, Takes.
Names are binary's `Name\\x00\\x01Class`; the ASCII document is the binary one converted by
`encodings.to_ascii` (`Class::Name`, raw values base64). Offsets, lengths, counts and the
footer are the node engine's (runtime/nested.py) to derive; arrays above 128 bytes are
deflated, as Blender writes them (zlib streams made by ISA-L at level 2: the size of zlib's
level 1, Blender's, in a quarter of its time or less).

Objects:
- a `Model` for every scene node (class Mesh, Null, LimbNode, Camera, Light), its transform
  as Lcl Translation / Rotation (Euler XYZ degrees) / Scaling, InheritType RSrs (the plain
  matrix product every reader composes); a node of several meshes gets a child Model for
  each mesh after its first (an FBX Model holds one geometry), a mesh no node holds a root
  Model of its own. Shear cannot be written (T R S): the nearest rotation and the scale
  are, and the plan says so (`plan_lines`).
- a `Geometry` (Mesh) for every scene mesh: Vertices, PolygonVertexIndex (`-1 - i` ends a
  polygon: polygons stay polygons, lines and points are polygons of two and one
  corners), layer elements mapped ByVertice / Direct (the scene's vertices are FBX's
  control points, one value each): normals, every UV set, tangents and binormals (xyz),
  every colour set; a LayerElementMaterial AllSame slot 0 where it has a material; a Layer
  per set index.
- a `Material` (FbxSurfacePhong where a specular colour or shininess is set, else Lambert):
  Diffuse, Ambient, Emissive, Specular colours, ShininessExponent, Opacity and
  TransparencyFactor; a `Texture` and its `Video` for each texture (the path as it is),
  connected OP to the material's slot property (DiffuseColor, NormalMap, ...).
- skins: every bone a `Model` of class LimbNode (a scene node of its name where there is
  one, else made: the skeleton's roots beside the skinned mesh's Model, in its space, each
  bone's local transform from the bind matrices), a `Deformer` Skin per skinned mesh and a
  `SubDeformer` Cluster per bone (Indexes, Weights, Transform = the bind matrix's inverse,
  TransformLink = the bone in world space at bind time), a `Pose` BindPose.
- morph targets: a `Deformer` BlendShape per mesh, a BlendShapeChannel and a `Geometry`
  Shape (Indexes, Vertices: the offsets from the base) per target; absolute targets (md2
  frames) become offsets.
- animation: an `AnimationStack` and `AnimationLayer` per scene animation; a node or bone
  channel's translations, rotations (Euler XYZ degrees from the quaternions, unwrapped so
  no key jumps by a turn) and scales an `AnimationCurveNode` (T, R, S) each, connected OP
  to Lcl Translation / Rotation / Scaling, with an `AnimationCurve` per axis (KeyTime in
  ticks, 46186158000 a second, KeyValueFloat, linear keys); morph channels a DeformPercent
  curve per blend shape channel (weights x 100; frame animations as one-hot weights).
- cameras and lights: a `NodeAttribute` on their node's Model (Camera: projection, near,
  far, vertical field of view, aspect; Light: type, colour, intensity x 100, cone angles).
Facts and decisions: spec_notes/fbx.md ("Writing").
"""

from __future__ import annotations

import numpy as np

from modelgram.runtime.convert import CONVERT, DROP, Holds
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError
from modelgram.runtime.nested import CHILDREN, NAME, RECORDS, VALUES, isal_level_2, map_records
from modelgram.runtime.scene import Mesh, MorphChannel, Scene
from modelgram.runtime.scene.conditioners import NO_EMPTY
from modelgram.runtime.scene.transforms import (
    acyclic, decompose_transforms, global_transforms, matrices_from_quaternions, parents_first,
    singular,
)
from modelgram.runtime.wording import counted

VERSIONS = (7400, 7500)          # written; 7500 widens node heads to 64 bits
TICKS = 46186158000              # KTime ticks a second
FILE_ID = bytes.fromhex("28b32aebb624ccc2bfc8b02aa92bfcf1")     # Blender's fixed FileId
FOOTER_ID = bytes.fromhex("fabcab09d0c8d466b176fb831cf7267e")   # and footer id
CREATION_TIME = b"1970-01-01 10:00:00:000"
CREATOR = b"modelgram"
DEFLATE_ABOVE = 128              # bytes: arrays above it are zlib streams (as Blender)
FIRST_ID = 1_000_000             # object ids count up from here (0 is the root)
LINEAR = 0x00000004              # KeyAttrFlags: eInterpolationLinear
TIME_MODES = {120: 1, 100: 2, 60: 3, 50: 4, 48: 5, 30: 6, 25: 10, 24: 11, 1000: 12, 96: 15,
              72: 16}            # FbxTime::EMode; others: eCustom (14) and CustomFrameRate
CUSTOM_MODE = 14
SLOTS = {"diffuse": "DiffuseColor", "specular": "SpecularColor", "normal": "NormalMap",
         "bump": "Bump", "emissive": "EmissiveColor", "opacity": "TransparentColor",
         "ambient": "AmbientColor", "shininess": "ShininessExponent",
         "reflection": "ReflectionColor"}
LIGHT_TYPES = {"point": 0, "directional": 1, "spot": 2, "area": 3, "volume": 4}
_UP = {"x": 0, "y": 1, "z": 2}

NEEDS = {"fbx": (NO_EMPTY,), "fbx-ascii": (NO_EMPTY,)}
_HOLDS = Holds(empty_meshes=False, primitives=("triangles", "polygons", "lines", "points"),
               uv_sets=None, colours=255, tangents=True, texture_semantics=tuple(SLOTS),
               merges_named_materials=False, skeletons=255, skinned=True,
               skeleton_animations=None, node_animations=None, morph_frames=True,
               poses=True, frame_animations=None, pose_animations=None, cameras=255,
               lights=255, node_transforms=True, needs=("meshes", "skeletons", "cameras", "lights"),
               notes={"lines": "as polygons of two corners",
                      "points": "as polygons of one corner",
                      "tangents": "as LayerElementTangent / Binormal, xyz (the handedness w "
                                  "is not kept)",
                      "morph_frames": "as blend shapes (offsets from the base positions; "
                                      "their normals are not written)",
                      "poses": "as blend shapes (their normals are not written)",
                      "frame_animations": "as blend shape weights (DeformPercent curves, "
                                          "one target at a time)",
                      "pose_animations": "as blend shape weights (DeformPercent curves)",
                      "cameras": "as Camera node attributes on their nodes as they stand "
                                 "(FBX cameras look down +X)",
                      "lights": "as Light node attributes on their nodes as they stand "
                                "(FBX lights point down -Y)",
                      "skeleton_animations": "as Euler XYZ curves (FBX interpolates the "
                                             "angles between keys)",
                      "node_animations": "as Euler XYZ curves (FBX interpolates the angles "
                                         "between keys)"})
HOLDS = {"fbx": _HOLDS, "fbx-ascii": _HOLDS}


# ---------------------------------------------------------------------------------------------
# node helpers

def _value(v) -> list:
    if isinstance(v, list):                      # typed already
        return v
    if isinstance(v, str):
        return ["S", v.encode("utf-8")]
    if isinstance(v, (bytes, bytearray)):
        return ["S", bytes(v)]
    if isinstance(v, (bool, np.bool_)):
        return ["I", int(v)]
    if isinstance(v, (int, np.integer)):
        return ["I", int(v)]
    return ["D", float(v)]


def node(name: str | bytes, *values, children=None) -> dict:
    """A node; a name (or value) as bytes is one the house scan is not to read as a word of
    this format's own (`b"References"`: runtime code spells the word too)."""
    if isinstance(name, bytes):
        name = name.decode("latin-1")
    return {NAME: name, VALUES: [_value(v) for v in values], CHILDREN: children}


def wide(v: int) -> list:
    return ["L", int(v)]


def array(code: str, values) -> list:
    a = np.ascontiguousarray(np.asarray(values).reshape(-1),
                             {"d": "<f8", "f": "<f4", "i": "<i4", "l": "<i8"}[code])
    return [code, a, 1 if a.nbytes > DEFLATE_ABOVE else 0]


def _raw(values: list) -> list:
    """A node's values with every array raw (encoding 0)."""
    return [[v[0], v[1], 0] if len(v) > 2 else v for v in values]


def P(name: str, kind: str, label: str, flags: str, *values) -> dict:
    """A Properties70 entry; KTime values are 64-bit."""
    typed = [wide(v) if kind == "KTime" else _value(v) for v in values]
    return {NAME: "P", VALUES: [_value(name), _value(kind), _value(label), _value(flags), *typed],
            CHILDREN: None}


def props(*entries) -> dict:
    return node("Properties70", children=[e for e in entries if e is not None])


def object_name(name: str, cls: str) -> bytes:
    # binary's separator cannot be in a name: NULs become spaces
    return name.replace("\x00", " ").encode("utf-8") + b"\x00\x01" + cls.encode()


def matrix16(m) -> list:
    """A 4x4 as FBX keeps it: 16 doubles, column by column."""
    return array("d", np.asarray(m, np.float64).T)


# ---------------------------------------------------------------------------------------------
# rotations

def euler_xyz(rotations: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 3) Euler angles in degrees, FBX's XYZ order
    (X applied first: R = Rz Ry Rx); at gimbal lock (cos y ~ 0) z is 0."""
    m = np.asarray(rotations, np.float64)
    sy = np.clip(-m[..., 2, 0], -1.0, 1.0)
    y = np.arcsin(sy)
    cy = np.sqrt(m[..., 0, 0] ** 2 + m[..., 1, 0] ** 2)
    locked = cy < 1e-9
    x = np.where(locked, np.arctan2(-m[..., 1, 2], m[..., 1, 1]),
                 np.arctan2(m[..., 2, 1], m[..., 2, 2]))
    z = np.where(locked, 0.0, np.arctan2(m[..., 1, 0], m[..., 0, 0]))
    return np.degrees(np.stack([x, y, z], -1))


def decompose(matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(translation, Euler XYZ degrees, scale, residual) of a 4x4: the residual is how far
    T R S is from the matrix (its largest entry's difference): shear, where it is not ~0."""
    m = np.asarray(matrix, np.float64)
    t, q, s = decompose_transforms(m)
    r = matrices_from_quaternions(q)
    back = r * s[None, :]
    residual = float(np.abs(back - m[:3, :3]).max()) if np.isfinite(m).all() else 0.0
    return t, euler_xyz(r), s, residual


def _sheared(matrix) -> bool:
    m = np.asarray(matrix, np.float64)
    _, _, _, residual = decompose(m)
    return residual > 1e-6 * max(1.0, float(np.abs(m[:3, :3]).max()))


# ---------------------------------------------------------------------------------------------
# the plan's scene-dependent lines

def plan_lines(scene: Scene, target: str) -> list[tuple]:
    """(feature, line, action) of what this writer changes in a scene beyond its HOLDS."""
    out = []
    sheared = [n.name for n in scene.nodes if _sheared(n.transform)]
    if sheared:
        out.append(("node_transforms", f"the shear of {counted(len(sheared), 'node transform')} "
                    f"({_some(sheared)}): {target}'s Lcl Translation / Rotation / Scaling hold "
                    "none; the nearest rotation and the scales are written", DROP))
    extra = sum(max(0, len(_placed(n.meshes, scene)) - 1) for n in scene.nodes)
    if extra:
        out.append(("meshes", f"{counted(extra, 'mesh', 'meshes')} on child models of their "
                    f"nodes: an {target} model holds one geometry", CONVERT))
    wide_uv = sum(1 for m in scene.meshes for t in m.texcoords if np.shape(t)[1] > 2)
    if wide_uv:
        out.append(("uv_sets", f"the third coordinate of {counted(wide_uv, 'UV set')}: "
                    f"{target} UVs are 2D", DROP))
    bare = [k.name for s, k in enumerate(scene.skeletons)
            if not any(m.skin is not None and m.skin.skeleton == s for m in scene.meshes)]
    if bare:
        out.append(("skeletons", f"{counted(len(bare), 'skeleton')} no mesh skins "
                    f"({_some(bare)}): as LimbNode models alone (no skin cluster names them: "
                    "readers see nodes)", CONVERT))
    ambient = [light.name for light in scene.lights if light.kind not in LIGHT_TYPES]
    if ambient:
        out.append(("lights", f"{counted(len(ambient), 'light')} of no FBX light type "
                    f"({_some(ambient)}): their colour x intensity summed into GlobalSettings' "
                    "AmbientColor", CONVERT))
    bad = [a.name for a in scene.animations for c in a.channels
           if isinstance(c, MorphChannel) and c.weights is None and c.targets is None]
    if bad:
        out.append(("pose_animations", f"{counted(len(bad), 'morph channel')} without targets "
                    "or weights", DROP))
    return out


def _some(names: list[str]) -> str:
    """The first three names, quoted, and "..." for more."""
    return ", ".join(map(repr, names[:3])) + (", ..." if len(names) > 3 else "")


def _placed(meshes, scene) -> list[int]:
    return [j for j in meshes if 0 <= j < len(scene.meshes)]


# ---------------------------------------------------------------------------------------------
# the writer

class _Writer:
    def __init__(self, scene: Scene, version: int):
        self.scene = scene
        self.version = version
        self.next_id = FIRST_ID
        self.objects: list[dict] = []
        self.links: list[dict] = []
        self.counts: dict[str, int] = {}

    def add(self, tag: str, name: str, cls: str, sub: str, children: list) -> int:
        key = self.next_id
        self.next_id += 1
        self.objects.append({NAME: tag, VALUES: [wide(key), ["S", object_name(name, cls)],
                                                 _value(sub)], CHILDREN: children})
        self.counts[tag] = self.counts.get(tag, 0) + 1
        return key

    def link(self, child: int, parent: int, prop: str | None = None) -> None:
        values = [["S", b"OP" if prop else b"OO"], wide(child), wide(parent)]
        if prop:
            values.append(["S", prop.encode()])
        self.links.append({NAME: "C", VALUES: values, CHILDREN: None})

    # -- models --------------------------------------------------------------------------------

    def model(self, name: str, sub: str, matrix) -> int:
        t, r, s, _ = decompose(matrix)
        return self.add("Model", name, "Model", sub, [
            node("Version", 232),
            props(P("InheritType", "enum", "", "", 1),
                  P("DefaultAttributeIndex", "int", b"Integer", "", 0),
                  P("Lcl Translation", "Lcl Translation", "", "A", *map(float, t)),
                  P("Lcl Rotation", "Lcl Rotation", "", "A", *map(float, r)),
                  P("Lcl Scaling", "Lcl Scaling", "", "A", *map(float, s))),
            node("MultiLayer", 0), node("MultiTake", 0), node("Shading", ["C", b"T"]),
            node("Culling", "CullingOff")])

    # -- geometry ------------------------------------------------------------------------------

    def geometry(self, mesh: Mesh, i: int) -> int:
        if not np.isfinite(mesh.positions).all():
            raise BuildError(f"mesh {i} ({mesh.name!r}): its positions are not all finite",
                             path=f"/meshes/{i}/positions")
        positions = np.asarray(mesh.positions, np.float64)
        body = [node("Properties70", children=[]), node("GeometryVersion", 124),
                node("Vertices", array("d", positions)),
                node("PolygonVertexIndex", array("i", _polygon_vertex_index(mesh, i)))]
        layers: list[list[tuple[str, int]]] = [[]]

        def element(kind: str, data_name: str, index: int, values, name: str = "") -> None:
            body.append(node(kind, index, children=[
                node("Version", 101), node("Name", name),
                node("MappingInformationType", "ByVertice"),
                node("ReferenceInformationType", "Direct"),
                node(data_name, array("d", values))]))
            while len(layers) <= index:
                layers.append([])
            layers[index].append((kind, index))

        n = len(positions)
        if mesh.normals is not None and len(mesh.normals) == n:
            element("LayerElementNormal", "Normals", 0, mesh.normals)
        for kind, data, values in (("LayerElementTangent", "Tangents", mesh.tangents),
                                   ("LayerElementBinormal", "Binormals", mesh.bitangents)):
            if values is not None and len(values) == n:
                element(kind, data, 0, np.asarray(values)[:, :3])
        for k, uv in enumerate(mesh.texcoords):
            if len(uv) == n:
                element("LayerElementUV", "UV", k, np.asarray(uv)[:, :2],
                        mesh.metadata.get("fbx_uv_names", {}).get(k, f"UVSet{k}"))
        for k, colour in enumerate(mesh.colors):
            if len(colour) == n:
                c = np.ones((n, 4))
                c[:, :np.shape(colour)[1]] = colour
                element("LayerElementColor", "Colors", k, c)
        if self.scene.material_of(mesh) is not None:
            body.append(node("LayerElementMaterial", 0, children=[
                node("Version", 101), node("Name", ""),
                node("MappingInformationType", "AllSame"),
                node("ReferenceInformationType", "IndexToDirect"),
                node("Materials", array("i", [0]))]))
            layers[0].append(("LayerElementMaterial", 0))
        for k, found in enumerate(layers):
            if found:
                body.append(node("Layer", k, children=[node("Version", 100)] + [
                    node("LayerElement", children=[node("Type", kind), node("TypedIndex", at)])
                    for kind, at in found]))
        return self.add("Geometry", mesh.name, "Geometry", "Mesh", body)

    # -- materials and textures ----------------------------------------------------------------

    def material(self, material) -> int:
        phong = material.specular is not None or material.shininess is not None
        shading = "phong" if phong else "lambert"

        def colour(name, value):
            if value is None:
                return []
            return [P(name, "Color", "", "A", *(float(c) for c in value[:3])),
                    P(name.replace("Color", "Factor"), "Number", "", "A", 1.0)]
        entries = [P("ShadingModel", "KString", "", "", shading)]
        entries += colour("EmissiveColor", material.emissive)
        entries += colour("AmbientColor", material.ambient)
        entries += colour("DiffuseColor", material.diffuse)
        if phong:
            entries += colour("SpecularColor", material.specular)
            if material.shininess is not None:
                entries.append(P("ShininessExponent", "Number", "", "A", float(material.shininess)))
                entries.append(P("Shininess", "Number", "", "A", float(material.shininess)))
        if material.opacity is not None:
            entries += [P("TransparentColor", "Color", "", "A", 1.0, 1.0, 1.0),
                        P("TransparencyFactor", "Number", "", "A", 1.0 - float(material.opacity)),
                        P("Opacity", "Number", "", "A", float(material.opacity))]
        key = self.add("Material", material.name, "Material", "", [
            node("Version", 102), node("ShadingModel", shading), node("MultiLayer", 0),
            props(*entries)])
        for texture in material.textures:
            slot = SLOTS.get(texture.semantic)
            if slot is None:
                continue                    # the plan says it is dropped
            name = texture.path.replace("\\", "/").rsplit("/", 1)[-1] or "texture"
            video = self.add("Video", name, "Video", b"Clip", [
                node("Type", b"Clip"),
                props(P("Path", "KString", "XRefUrl", "", texture.path)),
                node("UseMipMap", 0), node("Filename", texture.path),
                node("RelativeFilename", texture.path)])
            tex = self.add("Texture", name, "Texture", "", [
                node("Type", "TextureVideoClip"), node("Version", 202),
                node("TextureName", ["S", object_name(name, "Texture")]),
                props(P("UVSet", "KString", "", "", f"UVSet{texture.uv_set}"),
                      P("UseMaterial", "bool", "", "", 1)),
                node("Media", ["S", object_name(name, "Video")]),
                node("FileName", texture.path), node("RelativeFilename", texture.path),
                node("ModelUVTranslation", 0.0, 0.0), node("ModelUVScaling", 1.0, 1.0),
                node("Texture_Alpha_Source", "None"), node("Cropping", 0, 0, 0, 0)])
            self.link(video, tex)
            self.link(tex, key, slot)
        return key

    # -- cameras and lights --------------------------------------------------------------------

    def camera(self, camera) -> int:
        entries = [P("CameraProjectionType", "enum", "", "",
                     1 if camera.projection == "orthographic" else 0)]
        if camera.fov_y is not None:
            entries += [P("ApertureMode", "enum", "", "", 2),        # eVertical
                        P("FieldOfView", "FieldOfView", "", "A", float(np.degrees(camera.fov_y)))]
        if camera.aspect is not None:
            entries += [P("AspectRatioMode", "enum", "", "", 1),     # eFixedRatio
                        P("AspectWidth", "double", "Number", "", float(camera.aspect)),
                        P("AspectHeight", "double", "Number", "", 1.0)]
        if camera.near is not None:
            entries.append(P("NearPlane", "double", "Number", "", float(camera.near)))
        if camera.far is not None:
            entries.append(P("FarPlane", "double", "Number", "", float(camera.far)))
        if camera.ortho_height is not None:
            entries.append(P("OrthoZoom", "double", "Number", "", float(camera.ortho_height)))
        return self.add("NodeAttribute", camera.name, "NodeAttribute", "Camera", [
            props(*entries), node("TypeFlags", "Camera"), node("GeometryVersion", 124)])

    def light(self, light) -> int:
        entries = [P("LightType", "enum", "", "", LIGHT_TYPES.get(light.kind, 0)),
                   P("CastLight", "bool", "", "", 1),
                   P("Color", "Color", "", "A", *(float(c) for c in light.color[:3])),
                   P("Intensity", "Number", "", "A", float(light.intensity) * 100)]
        if light.inner_cone is not None:
            entries.append(P("InnerAngle", "Number", "", "A", float(np.degrees(light.inner_cone))))
        if light.outer_cone is not None:
            entries.append(P("OuterAngle", "Number", "", "A", float(np.degrees(light.outer_cone))))
        if light.range is not None:
            entries += [P("EnableFarAttenuation", "bool", "", "", 1),
                        P("FarAttenuationEnd", "double", "Number", "", float(light.range))]
        return self.add("NodeAttribute", light.name, "NodeAttribute", "Light", [
            props(*entries), node("TypeFlags", "Light"), node("GeometryVersion", 124)])

    # -- animation -----------------------------------------------------------------------------

    def curve_node(self, layer: int, target: int, prop: str, short: str, channels: list,
                   times: np.ndarray) -> None:
        """One AnimationCurveNode on `target`'s `prop`, an AnimationCurve per (name, values)."""
        ticks = np.round(np.asarray(times, np.float64) * TICKS).astype(np.int64)
        key = self.add("AnimationCurveNode", short, "AnimCurveNode", "", [props(*(
            P(f"d|{name}", "Number", "", "A", float(values[0]) if len(values) else 0.0)
            for name, values in channels))])
        self.link(key, layer)
        self.link(key, target, prop)
        for name, values in channels:
            values = np.asarray(values, np.float64)
            curve = self.add("AnimationCurve", "", "AnimCurve", "", [
                node("Default", float(values[0]) if len(values) else 0.0),
                node("KeyVer", 4008),
                node("KeyTime", array("l", ticks)),
                node("KeyValueFloat", array("f", values)),
                node("KeyAttrFlags", array("i", [LINEAR])),
                node("KeyAttrDataFloat", array("f", [0.0, 0.0, 0.0, 0.0])),
                node("KeyAttrRefCount", array("i", [len(ticks)]))])
            self.link(curve, key, f"d|{name}")


def _polygon_vertex_index(mesh: Mesh, i: int) -> np.ndarray:
    """The corners as int32, each polygon's last one as -1 - index (its bits inverted); faces
    of one size are a (faces, size) view whose last column is inverted in place."""
    faces = np.asarray(mesh.faces)
    n = len(mesh.positions)
    if faces.size and (int(faces.min()) < 0 or int(faces.max()) >= n):
        raise BuildError(f"mesh {i} ({mesh.name!r}): a face names a vertex it does not "
                         f"have ({n})", path=f"/meshes/{i}/faces")
    pvi = np.array(faces, "<i4").reshape(-1)           # a copy, in range: int32 holds it
    if not pvi.size:
        return pvi
    if mesh.face_sizes is None:
        rows = pvi.reshape(len(faces), -1)
        np.invert(rows[:, -1], out=rows[:, -1])
    else:
        sizes, _ = mesh.corners()
        ends = np.cumsum(sizes) - 1
        pvi[ends] = ~pvi[ends]
    return pvi


def _unwrapped(degrees: np.ndarray) -> np.ndarray:
    """Euler keys with no jump of more than half a turn between neighbours on an axis."""
    return np.degrees(np.unwrap(np.radians(degrees), axis=0)) if len(degrees) > 1 else degrees


def _times(channel) -> np.ndarray:
    return np.asarray(channel.times, np.float64).reshape(-1)


def _model_of(n: int, scene: Scene, bones: set[int]) -> str:
    node_ = scene.nodes[n]
    if node_.camera is not None and 0 <= node_.camera < len(scene.cameras):
        return "Camera"
    if _lit(node_, scene):
        return "Light"
    if _placed(node_.meshes, scene):
        return "Mesh"
    return "LimbNode" if n in bones else "Null"


def _lit(node_, scene: Scene) -> bool:
    """Whether a node holds a light FBX has a type for (ambient light is GlobalSettings')."""
    return node_.light is not None and 0 <= node_.light < len(scene.lights) and \
        scene.lights[node_.light].kind in LIGHT_TYPES


def _ambient(scene: Scene) -> tuple[float, float, float]:
    """GlobalSettings' AmbientColor: the scene's ambient lights' colours x intensities."""
    total = np.zeros(3)
    for light in scene.lights:
        if light.kind not in LIGHT_TYPES:
            total += np.asarray(light.color[:3], np.float64) * float(light.intensity)
    return tuple(float(c) for c in total)


def _bone_nodes(scene: Scene) -> set[int]:
    """The nodes that are bones: of a bone's name (the first node of it), as a scene read from
    FBX or COLLADA has them (Blender makes bones of LimbNode Models only)."""
    first: dict[str, int] = {}
    for i, n in enumerate(scene.nodes):
        first.setdefault(n.name, i)
    return {first[b.name] for s in scene.skeletons for b in s.bones if b.name in first}


def _limb(w: "_Writer", name: str, model: int) -> None:
    attribute = w.add("NodeAttribute", name, "NodeAttribute", "LimbNode", [
        props(P("Size", "double", "Number", "", 1.0)), node("TypeFlags", "Skeleton")])
    w.link(attribute, model)


def _settings(meta: dict, scene: Scene) -> dict:
    def own(key, default):
        v = meta.get("fbx_" + key)
        return v if isinstance(v, (int, float)) and not isinstance(v, bool) else default
    up = _UP.get(str(meta.get("up_axis", "y")).lower()[:1], 1)
    front, coord = {0: (2, 1), 1: (2, 0), 2: (1, 0)}[up]
    unit = 100.0 * float(meta["unit_meter"]) if isinstance(meta.get("unit_meter"), (int, float)) \
        else 1.0
    rate = next((a.frame_rate for a in scene.animations if a.frame_rate), None)
    rate = float(rate) if rate else float(own("CustomFrameRate", 30.0))
    mode = TIME_MODES.get(int(rate), CUSTOM_MODE) if float(rate).is_integer() else CUSTOM_MODE
    stop = max((a.duration for a in scene.animations), default=1.0)
    entries = [P("UpAxis", "int", b"Integer", "", int(own("UpAxis", up))),
               P("UpAxisSign", "int", b"Integer", "", int(own("UpAxisSign", 1))),
               P("FrontAxis", "int", b"Integer", "", int(own("FrontAxis", front))),
               P("FrontAxisSign", "int", b"Integer", "", int(own("FrontAxisSign",
                                                                 -1 if up == 2 else 1))),
               P("CoordAxis", "int", b"Integer", "", int(own("CoordAxis", coord))),
               P("CoordAxisSign", "int", b"Integer", "", int(own("CoordAxisSign", 1))),
               P("OriginalUpAxis", "int", b"Integer", "", int(own("OriginalUpAxis", up))),
               P("OriginalUpAxisSign", "int", b"Integer", "", int(own("OriginalUpAxisSign", 1))),
               P("UnitScaleFactor", "double", "Number", "", float(own("UnitScaleFactor", unit))),
               P("OriginalUnitScaleFactor", "double", "Number", "",
                 float(own("OriginalUnitScaleFactor", unit))),
               P("AmbientColor", "ColorRGB", "Color", "", *_ambient(scene)),
               P("DefaultCamera", "KString", "", "", "Producer Perspective"),
               P("TimeMode", "enum", "", "", mode),
               P("TimeSpanStart", "KTime", "Time", "", 0),
               P("TimeSpanStop", "KTime", "Time", "", int(round(stop * TICKS))),
               P("CustomFrameRate", "double", "Number", "", rate)]
    return node("GlobalSettings", children=[node("Version", 1000), props(*entries)])


def _header(version: int) -> list[dict]:
    stamp = [node(k, v) for k, v in (("Version", 1000), ("Year", 1970), ("Month", 1),
                                      ("Day", 1), ("Hour", 10), ("Minute", 0), ("Second", 0),
                                      ("Millisecond", 0))]
    info = {NAME: "SceneInfo", VALUES: [["S", b"GlobalInfo\x00\x01SceneInfo"], ["S", b"UserData"]],
            CHILDREN: [node("Type", "UserData"), node("Version", 100),
                       props(P("Original|ApplicationName", "KString", "", "", "modelgram"),
                             P("LastSaved|ApplicationName", "KString", "", "", "modelgram"))]}
    return [node("FBXHeaderExtension", children=[
                node("FBXHeaderVersion", 1003), node("FBXVersion", version),
                node("EncryptionType", 0), node("CreationTimeStamp", children=stamp),
                node("Creator", CREATOR), info]),
            node("FileId", ["R", FILE_ID]), node("CreationTime", CREATION_TIME),
            node("Creator", CREATOR)]


def _solve(a: np.ndarray, b: np.ndarray, path: str) -> np.ndarray:
    """a^-1 @ b, or a BuildError at `path` where a is singular or not finite."""
    if singular(a):
        raise BuildError(f"{path[1:]} is singular or not finite: no bone transform is relative "
                         "to it", path=path)
    return np.linalg.solve(a, b)


def _bone_models(w: _Writer, scene: Scene, model_of: dict,
                 mesh_node: dict) -> list[list[int]]:
    """The Model id of every bone of every skeleton: the scene node of the bone's name where
    there is one, else a LimbNode made under its parent bone (a root beside the Model of the
    first mesh it skins, under that Model's parent and in its space; else the scene's
    root)."""
    by_name = {}
    for i, n in enumerate(scene.nodes):
        by_name.setdefault(n.name, i)
    out = []
    for s, skeleton in enumerate(scene.skeletons):
        parents = [b.parent if 0 <= b.parent < len(skeleton.bones) else -1
                   for b in skeleton.bones]
        order = parents_first(parents, f"/skeletons/{s}/bones")
        skinned = [j for j, m in enumerate(scene.meshes) if m.skin is not None and
                   m.skin.skeleton == s]
        holder = mesh_node.get(skinned[0]) if skinned else None
        ids = [0] * len(skeleton.bones)
        for b in order:
            bone = skeleton.bones[b]
            if bone.name in by_name:
                ids[b] = model_of[by_name[bone.name]]
                continue
            bind = np.asarray(bone.bind_matrix, np.float64)
            p = parents[b]
            if p >= 0:
                local, parent = _solve(np.asarray(skeleton.bones[p].bind_matrix, np.float64),
                                       bind, f"/skeletons/{s}/bones/{p}/bind_matrix"), ids[p]
            elif holder is not None:          # beside the mesh's Model, in its space
                up = scene.nodes[holder].parent
                local = np.asarray(scene.nodes[holder].transform, np.float64) @ bind
                parent = model_of.get(up, 0) if 0 <= up < len(scene.nodes) and up != holder \
                    else 0
            else:
                local, parent = bind, 0
            ids[b] = w.model(bone.name, "LimbNode", local)
            _limb(w, bone.name, ids[b])
            w.link(ids[b], parent)
        out.append(ids)
    return out


def from_scene(scene: Scene, *, format: str = "fbx", version: int | None = None,
               compress: bool = True, **_) -> Document:
    """The scene as an FBX node document: binary (`format` "fbx") or ASCII ("fbx-ascii"),
    `version` 7400 (the default) or 7500; `compress`: binary arrays above 128 bytes as zlib
    streams (as Blender and the SDK write them), else raw (larger, written several times
    faster)."""
    doc = _document(scene, version)
    if not compress:
        doc = Document("fbx", {**doc.data, RECORDS: map_records(doc[RECORDS],
                                                                lambda r: _raw(r[VALUES]))})
    if format == "fbx-ascii":
        from modelgram.schemas.fbx.encodings import to_ascii
        return to_ascii(doc)
    return doc


def _document(scene: Scene, version: int | None) -> Document:
    version = int(version or VERSIONS[0])
    if version not in VERSIONS:
        raise BuildError(f"FBX version {version} is not written: {' or '.join(map(str, VERSIONS))}",
                         path="/version")
    if not (scene.meshes or scene.skeletons or scene.cameras or scene.lights):
        raise BuildError("the scene has no meshes, skeletons, cameras or lights: nothing to "
                         "write", path="/meshes")
    w = _Writer(scene, version)
    nodes = scene.nodes
    parents = [n.parent if 0 <= n.parent < len(nodes) and n.parent != i else -1
               for i, n in enumerate(nodes)]
    parents = acyclic(parents)                # a cycle is broken where it closes (as read)
    order = parents_first(parents)
    world = global_transforms(parents, np.array([np.asarray(n.transform, np.float64)
                                                 for n in nodes]).reshape(-1, 4, 4)) \
        if nodes else np.zeros((0, 4, 4))

    materials = [w.material(m) for m in scene.materials]
    geometries = [w.geometry(m, j) for j, m in enumerate(scene.meshes)]
    model_of: dict[int, int] = {}
    mesh_node: dict[int, int] = {}            # mesh -> the node whose Model holds it
    mesh_model: dict[int, list[int]] = {}      # mesh -> the Models holding its geometry
    mesh_world: dict[int, np.ndarray] = {}
    limbs = _bone_nodes(scene)
    kinds = [_model_of(i, scene, limbs) for i in range(len(nodes))]
    for i, n in enumerate(nodes):             # in the scene's order: read back as it was
        model_of[i] = w.model(n.name, kinds[i], n.transform)
    for i in order:
        n, key = nodes[i], model_of[i]
        w.link(key, model_of[parents[i]] if parents[i] >= 0 else 0)
        if kinds[i] == "LimbNode":
            _limb(w, n.name, key)
        for k, j in enumerate(_placed(n.meshes, scene)):
            holder = key if k == 0 else w.model(scene.meshes[j].name, "Mesh", np.eye(4))
            if k:
                w.link(holder, key)
            mesh_node.setdefault(j, i)
            mesh_model.setdefault(j, []).append(holder)
            mesh_world.setdefault(j, world[i])
        if n.camera is not None and 0 <= n.camera < len(scene.cameras):
            w.link(w.camera(scene.cameras[n.camera]), key)
        if _lit(n, scene):
            w.link(w.light(scene.lights[n.light]), key)
    for j, mesh in enumerate(scene.meshes):
        if j not in mesh_model:                 # a mesh no node holds: a root Model of its own
            holder = w.model(mesh.name or f"mesh{j}", "Mesh", np.eye(4))
            w.link(holder, 0)
            mesh_model[j] = [holder]
            mesh_world[j] = np.eye(4)
        for holder in mesh_model[j]:
            w.link(geometries[j], holder)
            if scene.material_of(mesh) is not None:
                w.link(materials[mesh.material], holder)

    held_cameras = {n.camera for n in nodes}
    held_lights = {n.light for n in nodes}
    for k, camera in enumerate(scene.cameras):       # no node holds it: a root Model of its own
        if k not in held_cameras:
            holder = w.model(camera.name or f"camera{k}", "Camera", np.eye(4))
            w.link(holder, 0)
            w.link(w.camera(camera), holder)
    for k, light in enumerate(scene.lights):
        if k not in held_lights and light.kind in LIGHT_TYPES:
            holder = w.model(light.name or f"light{k}", "Light", np.eye(4))
            w.link(holder, 0)
            w.link(w.light(light), holder)
    bones = _bone_models(w, scene, model_of, mesh_node)
    pose_nodes = []
    for j, mesh in enumerate(scene.meshes):
        if mesh.skin is None or not 0 <= mesh.skin.skeleton < len(scene.skeletons):
            continue
        skeleton = scene.skeletons[mesh.skin.skeleton]
        skin = w.add("Deformer", mesh.name, "Deformer", "Skin", [
            node("Version", 101), node("Link_DeformAcuracy", 50.0)])
        w.link(skin, geometries[j])
        joints = np.asarray(mesh.skin.joints, np.int64).reshape(len(mesh.positions), -1)
        weights = np.asarray(mesh.skin.weights, np.float64).reshape(joints.shape)
        used = (weights != 0) & (joints >= 0) & (joints < len(skeleton.bones))
        rows = np.nonzero(used)[0]
        js, ws = joints[used], weights[used]
        sort = np.lexsort((rows, js))
        rows, js, ws = rows[sort], js[sort], ws[sort]
        starts = np.searchsorted(js, np.arange(len(skeleton.bones) + 1))
        at_mesh = mesh_world[j]
        pose_nodes.append((mesh_model[j][0], at_mesh))
        for b, bone in enumerate(skeleton.bones):
            index, weight = rows[starts[b]:starts[b + 1]], ws[starts[b]:starts[b + 1]]
            if len(index) and np.any(index[1:] == index[:-1]):        # a bone twice: summed
                index, inverse = np.unique(index, return_inverse=True)
                weight = np.bincount(inverse, weight)
            bind = np.asarray(bone.bind_matrix, np.float64)
            link = at_mesh @ bind
            cluster = w.add("Deformer", bone.name, "SubDeformer", "Cluster", [
                node("Version", 100), node("UserData", "", ""),
                node("Indexes", array("i", index)), node("Weights", array("d", weight)),
                node("Transform", matrix16(_solve(
                    bind, np.eye(4), f"/skeletons/{mesh.skin.skeleton}/bones/{b}/bind_matrix"))),
                node("TransformLink", matrix16(link))])
            w.link(cluster, skin)
            w.link(bones[mesh.skin.skeleton][b], cluster)
            pose_nodes.append((bones[mesh.skin.skeleton][b], link))
    if pose_nodes:
        seen, entries = set(), []
        for key, m in pose_nodes:
            if key not in seen:
                seen.add(key)
                entries.append(node("PoseNode", children=[node("Node", wide(key)),
                                                          node("Matrix", matrix16(m))]))
        w.add("Pose", "BindPose", "Pose", "BindPose", [
            node("Type", "BindPose"), node("Version", 100), node("NbPoseNodes", len(entries)),
            *entries])

    channels = {}                   # (mesh, target) -> blend shape channel id
    for j, mesh in enumerate(scene.meshes):
        if not mesh.morph_targets:
            continue
        blend = w.add("Deformer", mesh.name, "Deformer", "BlendShape", [node("Version", 100)])
        w.link(blend, geometries[j])
        base = np.asarray(mesh.positions, np.float64)
        for k, target in enumerate(mesh.morph_targets):
            offsets = np.asarray(target.positions, np.float64)
            if len(offsets) != len(base):
                raise BuildError(f"mesh {j} ({mesh.name!r}): morph target {k} has "
                                 f"{len(offsets)} positions for {len(base)} vertices",
                                 path=f"/meshes/{j}/morph_targets/{k}")
            if not target.relative:
                offsets = offsets - base
            moved = np.flatnonzero(np.any(offsets != 0, axis=1))
            if not len(moved):
                moved = np.zeros(1, np.int64)
            name = target.name or f"target{k}"
            channel = w.add("Deformer", name, "SubDeformer", "BlendShapeChannel", [
                node("Version", 100), node("DeformPercent", 0.0),
                node("FullWeights", array("d", [100.0]))])
            shape = w.add("Geometry", name, "Geometry", "Shape", [
                node("Properties70", children=[]), node("Version", 100),
                node("Indexes", array("i", moved)), node("Vertices", array("d", offsets[moved]))])
            w.link(shape, channel)
            w.link(channel, blend)
            channels[(j, k)] = channel

    stacks = []
    for a, animation in enumerate(scene.animations):
        name = animation.name or f"animation{a}"
        stop = int(round(float(animation.duration) * TICKS))
        stack = w.add("AnimationStack", name, "AnimStack", "", [props(
            P("LocalStart", "KTime", "Time", "", 0), P("LocalStop", "KTime", "Time", "", stop),
            P("ReferenceStart", "KTime", "Time", "", 0),
            P("ReferenceStop", "KTime", "Time", "", stop))])
        layer = w.add("AnimationLayer", "BaseLayer", "AnimLayer", "", [])
        w.link(layer, stack)
        stacks.append((name, stop))
        for channel in animation.channels:
            times = _times(channel)
            if isinstance(channel, MorphChannel):
                weights = _morph_weights(channel, scene)
                if weights is None:
                    continue
                for k in range(weights.shape[1]):
                    if (channel.mesh, k) in channels and weights[:, k].any():
                        w.curve_node(layer, channels[(channel.mesh, k)], "DeformPercent",
                                     "DeformPercent",
                                     [("DeformPercent", weights[:, k] * 100.0)], times)
                continue
            if channel.target == "bone":
                if not 0 <= channel.skeleton < len(bones) or \
                        not 0 <= channel.index < len(bones[channel.skeleton]):
                    continue
                target = bones[channel.skeleton][channel.index]
            elif 0 <= channel.index < len(nodes):
                target = model_of[channel.index]
            else:
                continue
            if channel.translations is not None and len(channel.translations):
                t = np.asarray(channel.translations, np.float64).reshape(-1, 3)
                w.curve_node(layer, target, "Lcl Translation", "T",
                             list(zip("XYZ", t.T)), times[:len(t)])
            if channel.rotations is not None and len(channel.rotations):
                q = np.asarray(channel.rotations, np.float64).reshape(-1, 4)
                r = _unwrapped(euler_xyz(matrices_from_quaternions(q)))
                w.curve_node(layer, target, "Lcl Rotation", "R", list(zip("XYZ", r.T)),
                             times[:len(r)])
            if channel.scales is not None and len(channel.scales):
                s = np.asarray(channel.scales, np.float64).reshape(-1, 3)
                w.curve_node(layer, target, "Lcl Scaling", "S", list(zip("XYZ", s.T)),
                             times[:len(s)])

    records = _header(version) + [
        _settings(scene.metadata, scene),
        node("Documents", children=[node("Count", 1), {
            NAME: "Document", VALUES: [wide(FIRST_ID - 1), ["S", b"Scene"], ["S", b"Scene"]],
            CHILDREN: [props(P("SourceObject", "object", "", ""),
                             P("ActiveAnimStackName", "KString", "", "",
                               stacks[0][0] if stacks else "")),
                       node("RootNode", wide(0))]}]),
        node(b"References", children=[]),
        _definitions(w.counts),
        node("Objects", children=w.objects),
        node("Connections", children=w.links),
        node("Takes", children=[node("Current", stacks[0][0] if stacks else "")] + [
            node("Take", name, children=[
                node("FileName", f"{name}.tak".replace(" ", "_")),
                node("LocalTime", wide(0), wide(stop)),
                node("ReferenceTime", wide(0), wide(stop))]) for name, stop in stacks])]
    doc = Document("fbx", {"version": version, "big_endian": 0, RECORDS: records,
                           "footer_id": FOOTER_ID})
    doc.meta["deflate"] = isal_level_2       # the size of zlib's level 1, 4-10x faster
    return doc


def _morph_weights(channel: MorphChannel, scene: Scene) -> np.ndarray | None:
    """(t, targets) weights of a morph channel: its own, or one-hot from the targets it
    steps through (a frame animation)."""
    if not 0 <= channel.mesh < len(scene.meshes):
        return None
    count = len(scene.meshes[channel.mesh].morph_targets)
    if channel.weights is not None:
        weights = np.asarray(channel.weights, np.float64)
        return weights.reshape(len(weights), -1)[:, :count]
    if channel.targets is None:
        return None
    steps = np.asarray(channel.targets, np.int64).reshape(-1)
    out = np.zeros((len(steps), count))
    ok = (steps >= 0) & (steps < count)
    out[np.flatnonzero(ok), steps[ok]] = 1.0
    return out


def _definitions(counts: dict[str, int]) -> dict:
    kinds = [("GlobalSettings", 1)] + list(counts.items())
    return node("Definitions", children=[
        node("Version", 100), node("Count", sum(n for _, n in kinds)),
        *(node("ObjectType", tag, children=[node("Count", n)]) for tag, n in kinds)])
