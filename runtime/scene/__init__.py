"""The scene model: what every format maps into and out of.

Plain dataclasses holding numpy arrays. Conventions, the same for every format:

* Arrays are per vertex (`positions` is (n, 3) float32) and faces index them (`faces` is (m, k)
  int32 for k-gons, with `face_sizes` for mixed polygons). A mesh's `primitive` says what the
  faces are: "triangles", "polygons", "lines" or "points".
* Right-handed, units as the source file has them; `metadata["up_axis"]` when the file says.
* UV origin is the bottom-left (OpenGL): formats whose t grows downward flip on the way in and
  out, and say so in their spec note.
* Rotations are unit quaternions (x, y, z, w); transforms are 4x4 row-major matrices acting on
  column vectors (translation in the last column).
* Times are seconds.
* Morph (vertex) animation: a mesh's `morph_targets` hold whole alternative position/normal
  sets (md2/md3 frames, Ogre poses, COLLADA morph targets); a `MorphChannel` plays them.
* Skinning: `Skin` gives each vertex up to k (joint, weight) pairs into a `Skeleton`;
  `NodeChannel`s with target "bone" animate joints in their parent's space.
* `metadata` keeps what a format has beyond this model (source format, names, flags), so that
  a writer of the same format can use it.

The tools every format's mapping shares live beside the model, one home each: `transforms`
(quaternions, 4x4 transforms, joint hierarchies, axes and units), `topology` (triangulation,
welding, normals, tangents, flip V, strips and fans), `sampling` (keyframes), `quantize`
(vertex codes both ways), `names` (C strings) and `conditioners` (what writers need).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

DEFAULT_MATERIAL = "DefaultMaterial"   # assimp's name for the material of a model without one


def hostile_numbers(function):
    """`function` computing with a file's numbers as they are, without numpy's warnings for
    overflow, invalid operations (NaN) and division by zero: a hostile or broken file's numbers
    may be huge or not finite, validation's findings report them, and a warning would say it
    again (and fail where warnings are errors). For a format's to_scene and the tools it runs
    on such numbers; a caller of the function gets the same, not only load()'s. A new
    errstate each call (numpy 1.x's keeps its saved state on itself: no re-entry)."""
    @functools.wraps(function)
    def computed(*args, **kwargs):
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return function(*args, **kwargs)
    return computed


def _f32(a, cols=None):
    if a is None:
        return None
    if not (isinstance(a, np.ndarray) and a.dtype == np.float32):     # most arrive as float32
        with np.errstate(over="ignore"):   # beyond float32: inf, as validation reports
            a = np.asarray(a, np.float32)
    if cols is not None and (a.ndim != 2 or a.shape[1] != cols):
        raise ValueError(f"expected an (n, {cols}) array, got shape {a.shape}")
    return a


class Deferred:
    """A value computed when first asked for: `fn(*args)`, run once, by a field that takes
    one (`Mesh.tangents`). What a loader computes for every mesh but few callers read (md5's
    tangents, a third of its mesh mapping) is then paid by those that read it."""

    __slots__ = ("fn", "args")

    def __init__(self, fn, *args):
        self.fn, self.args = fn, args

    def __call__(self):
        return self.fn(*self.args)


class _Lazy:
    """A dataclass field that may be given a Deferred: computed on its first read and kept.
    Every read goes through getattr (==, repr, asdict, replace), so none sees the Deferred."""

    def __set_name__(self, owner, name):
        self.slot = f"_{name}"

    def __get__(self, obj, owner=None):
        if obj is None:
            return None                   # the field's default
        value = obj.__dict__[self.slot]
        if isinstance(value, Deferred):
            value = obj.__dict__[self.slot] = value()
        return value

    def __set__(self, obj, value):
        obj.__dict__[self.slot] = value


@dataclass
class Texture:
    path: str
    semantic: str = "diffuse"          # diffuse, specular, normal, bump, emissive, opacity, ...
    uv_set: int = 0
    options: dict[str, Any] = field(default_factory=dict)


@dataclass
class Material:
    name: str
    diffuse: tuple[float, float, float, float] | None = None
    specular: tuple[float, float, float, float] | None = None
    ambient: tuple[float, float, float, float] | None = None
    emissive: tuple[float, float, float, float] | None = None
    shininess: float | None = None
    opacity: float | None = None
    textures: list[Texture] = field(default_factory=list)
    properties: dict[str, Any] = field(default_factory=dict)


@dataclass
class MorphTarget:
    """One alternative shape of a mesh: a keyframe of md2/md3, a pose, a morph target."""

    name: str
    positions: np.ndarray               # (n, 3), same vertex order as the mesh
    normals: np.ndarray | None = None
    relative: bool = False              # offsets from the base positions rather than absolute

    def __post_init__(self):
        self.positions = _f32(self.positions, 3)
        self.normals = _f32(self.normals, 3)


@dataclass
class Skin:
    joints: np.ndarray                  # (n, k) int32 into the skeleton's bones
    weights: np.ndarray                 # (n, k) float32; unused slots have weight 0
    skeleton: int = 0


@dataclass
class Mesh:
    name: str
    positions: np.ndarray               # (n, 3) float32
    faces: np.ndarray                   # (m, k) int32, or flat indices with face_sizes
    primitive: str = "triangles"
    face_sizes: np.ndarray | None = None
    normals: np.ndarray | None = None
    texcoords: list[np.ndarray] = field(default_factory=list)    # each (n, 2) or (n, 3)
    tangents: np.ndarray | None = _Lazy()   # (n, 3) or (n, 4) with handedness in w; or a Deferred
    bitangents: np.ndarray | None = None
    colors: list[np.ndarray] = field(default_factory=list)       # each (n, 4) float32 RGBA
    attributes: dict[str, np.ndarray] = field(default_factory=dict)
    material: int | None = None
    morph_targets: list[MorphTarget] = field(default_factory=list)
    skin: Skin | None = None
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        self.positions = _f32(self.positions, 3)
        self.normals = _f32(self.normals, 3)
        self.faces = np.asarray(self.faces, np.int32)
        self.texcoords = [_f32(t) for t in self.texcoords]

    @property
    def num_vertices(self) -> int:
        return len(self.positions)

    @property
    def num_faces(self) -> int:
        return len(self.face_sizes) if self.face_sizes is not None else len(self.faces)

    def corners(self) -> tuple[np.ndarray, np.ndarray]:
        """(sizes, flat): every face's corner count, and all faces' corners in one row."""
        faces = np.asarray(self.faces, np.int64)
        if self.face_sizes is not None:
            return np.asarray(self.face_sizes, np.int64), faces.reshape(-1)
        if not faces.size:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        faces = faces.reshape(len(faces), -1)
        return np.full(len(faces), faces.shape[1], np.int64), faces.reshape(-1)


@dataclass
class Bone:
    name: str
    parent: int                          # -1 for a root
    bind_matrix: np.ndarray              # 4x4, the bone in model space at bind time


@dataclass
class Skeleton:
    name: str
    bones: list[Bone] = field(default_factory=list)

    def index(self, name: str) -> int:
        for i, b in enumerate(self.bones):
            if b.name == name:
                return i
        raise KeyError(name)


@dataclass
class Node:
    name: str
    parent: int = -1
    transform: np.ndarray = field(default_factory=lambda: np.eye(4, dtype=np.float64))
    meshes: list[int] = field(default_factory=list)
    camera: int | None = None
    light: int | None = None
    metadata: dict[str, Any] = field(default_factory=dict)


@dataclass
class NodeChannel:
    """Keyframes of a node (target="node") or of a bone (target="bone", index into the
    skeleton); any of translations (t, 3), rotations (t, 4) xyzw, scales (t, 3)."""

    target: str
    index: int
    times: np.ndarray
    translations: np.ndarray | None = None
    rotations: np.ndarray | None = None
    scales: np.ndarray | None = None
    skeleton: int = 0


@dataclass
class MorphChannel:
    """Plays a mesh's morph targets: at times[i] the mesh is `targets[i]` (a target index),
    or a blend with `weights` (t, number of targets) when given."""

    mesh: int
    times: np.ndarray
    targets: np.ndarray | None = None
    weights: np.ndarray | None = None


@dataclass
class Animation:
    name: str
    duration: float                      # seconds
    channels: list[NodeChannel | MorphChannel] = field(default_factory=list)
    frame_rate: float | None = None


@dataclass
class Camera:
    name: str
    projection: str = "perspective"      # or "orthographic"
    fov_y: float | None = None           # radians
    aspect: float | None = None
    near: float | None = None
    far: float | None = None
    ortho_height: float | None = None
    metadata: dict[str, Any] = field(default_factory=dict)


@dataclass
class Light:
    name: str
    kind: str = "point"                  # point, directional, spot, ambient
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    range: float | None = None
    inner_cone: float | None = None      # radians
    outer_cone: float | None = None
    metadata: dict[str, Any] = field(default_factory=dict)     # what the format has beyond


@dataclass
class Scene:
    meshes: list[Mesh] = field(default_factory=list)
    materials: list[Material] = field(default_factory=list)
    nodes: list[Node] = field(default_factory=list)
    skeletons: list[Skeleton] = field(default_factory=list)
    animations: list[Animation] = field(default_factory=list)
    cameras: list[Camera] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    metadata: dict[str, Any] = field(default_factory=dict)

    def material_of(self, mesh: Mesh) -> Material | None:
        """The mesh's material, or None when it has none or names one the scene lacks."""
        if mesh.material is None or not 0 <= mesh.material < len(self.materials):
            return None
        return self.materials[mesh.material]

    def counts(self) -> dict[str, int]:
        """Counts under the names `assimp info` prints, faces as stored (like `-r`)."""
        return {"meshes": len(self.meshes),
                "faces": sum(m.num_faces for m in self.meshes),
                "vertices": sum(m.num_vertices for m in self.meshes),
                "materials": len(self.materials),
                "animations": len(self.animations),
                "bones": sum(len(s.bones) for s in self.skeletons),
                "nodes": len(self.nodes),
                "cameras": len(self.cameras),
                "lights": len(self.lights)}
