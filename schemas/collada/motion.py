"""COLLADA controllers and animations -> scene (reading; scene.py calls it, write_motion.py
writes them).

Skins (`<skin>`): one scene Skeleton an `<instance_controller>`, its bones the skin's joints
in the order of its JOINT source (a Name_array of sids, looked up below the instance's
`<skeleton>` roots, or an IDREF_array of node ids), each bone's parent its nearest ancestor
node among them, its bind matrix inv(INV_BIND_MATRIX @ bind_shape_matrix): the base mesh's
positions stay as stored (as assimp folds the bind shape into its offset matrices), and
skinning by the scene's bones gives COLLADA's own result. `<vertex_weights>` become the
meshes' Skin tables (joint, weight) per scene vertex, influences sorted by weight (joint -1,
the bind shape, dropped), all at once.

Morphs (`<morph>`): the MORPH_TARGET geometries' positions (and normals where their
`<vertices>` has them), read at the base mesh's position indices, are the meshes'
MorphTargets; method RELATIVE makes them relative (offsets), NORMALIZED absolute shapes;
the MORPH_WEIGHT values go to `metadata["collada_morph_weights"]`.

Animations: every `<channel>` of `library_animations` (nested animations too) is sampled at
the union of its animation's key times (plus times where a rotation turns more than 90
degrees between keys, so full turns survive); the animated node's transform stack is
evaluated with the channel's values in place (`translate.X`, `rotate.ANGLE`, `matrix(3)(2)`,
a whole `matrix` or `transform`) and decomposed into translations, rotations (quaternions)
and scales: a NodeChannel "node" for a node that is no bone, "bone" (relative to its parent
bone, a root in model space) for every skeleton the node is a bone of, its path from the
parent bone composed. Morph weights (`<morph-weights-source>(i)`) are MorphChannels.
`library_animation_clips`: one Animation a clip (its instance_animations, times from the
clip's start); else one Animation of every channel, as assimp makes it.
Facts and decisions: spec_notes/collada.md ("Controllers", "Animations").
"""

from __future__ import annotations

import re

import numpy as np

from modelgram.runtime.scene import (
    Animation, Bone, MorphChannel, MorphTarget, NodeChannel, Scene, Skeleton, Skin,
)
from modelgram.runtime.scene.posing import influence_tables
from modelgram.runtime.scene.sampling import sample_linear, sample_rotations, step_indices
from modelgram.runtime.scene.transforms import (
    compose_transforms, decompose_transforms, matrices_from_quaternions,
    quaternions_from_axis_angles, singular,
)
from modelgram.runtime.xml import child as first, children as items
from modelgram.schemas.collada.rules import fragment, integer

ARRAYS = ("float_array", "int_array", "bool_array")
NAMES = ("Name_array", "IDREF_array", "token_array", "SIDREF_array")
WIDTHS = {"float2": 2, "float3": 3, "float4": 4, "float2x2": 4, "float3x3": 9,
          "float4x4": 16, "double2": 2, "double3": 3, "double4": 4, "float7": 7}
# members of a transform element a target names (COLLADA 1.4.1 "Address Syntax")
MEMBERS = {"X": 0, "Y": 1, "Z": 2, "W": 3, "ANGLE": 3, "R": 0, "G": 1, "B": 2, "A": 3,
           "U": 0, "V": 1, "S": 0, "T": 1, "P": 2, "Q": 3}
NEED = {"matrix": 16, "translate": 3, "rotate": 4, "scale": 3, "lookat": 9, "skew": 7}
_ADDRESS = re.compile(r"^([^/()]*)((?:/[^/().]+)*)(?:\.(\w+)|((?:\(\d+\))+))?$")


# ---------------------------------------------------------------------------------------------
# sources

def _element(ids: dict, uri) -> dict | None:
    found = ids.get(fragment(uri) or "")
    return found[1] if found else None


def source_values(ids: dict, uri) -> np.ndarray | None:
    """A source's (count, width) float64 values through its accessor, a param of type
    float4x4 (and the other vector types) 16 (...) values wide, an unnamed param skipped;
    None where it has no numeric array."""
    d = _element(ids, uri)
    accessor = first(first(d, "technique_common"), "accessor")
    array = next((first(d, a) for a in ARRAYS if first(d, a) is not None), None)
    values = array.get("#text") if isinstance(array, dict) else None
    if accessor is None or not isinstance(values, np.ndarray) or values.dtype.kind not in "fiub":
        return None
    params = items(accessor, "param")
    places, at = [], 0
    for p in params:
        width = WIDTHS.get(str(p.get("@type", "")).strip(), 1)
        if p.get("@name") or len(params) == 1:
            places.extend(range(at, at + width))
        at += width
    places = places or [0]
    count = integer(accessor, "count") or 0
    stride = integer(accessor, "stride", 1) or 1
    offset = integer(accessor, "offset", 0) or 0
    if count < 0 or offset < 0 or stride < 0:
        return None
    count = min(count, max(0, -(-(len(values) - offset) // stride)))
    index = offset + np.arange(count, dtype=np.int64)[:, None] * stride + np.array(places)
    inside = index < len(values)
    values = values.astype(np.float64, copy=False)
    return np.where(inside, values[np.clip(index, 0, max(len(values) - 1, 0))]
                    if len(values) else np.nan, np.nan)


def source_names(ids: dict, uri) -> list[str]:
    """A Name / IDREF / token / SIDREF source's names, through its accessor's offset, stride
    and count."""
    d = _element(ids, uri)
    array = next((first(d, a) for a in NAMES if first(d, a) is not None), None)
    values = array.get("#text") if isinstance(array, dict) else None
    if values is None:
        return []
    names = [str(v) for v in np.asarray(values).reshape(-1)] if not isinstance(values, str) \
        else values.split()
    accessor = first(first(d, "technique_common"), "accessor")
    stride = max(integer(accessor, "stride", 1) or 1, 1)
    offset = max(integer(accessor, "offset", 0) or 0, 0)
    count = integer(accessor, "count", len(names)) if accessor else len(names)
    return names[offset::stride][:max(count or 0, 0)]


def _input(holder: dict | None, semantic: str) -> dict | None:
    return next((i for i in items(holder, "input") if i.get("@semantic") == semantic), None)


def floats(d: dict | None) -> np.ndarray:
    """An element's text as float64 numbers (a bound array as it is); empty when it holds
    none or something that is no number."""
    text = d.get("#text") if isinstance(d, dict) else None
    if isinstance(text, np.ndarray):
        return text.astype(np.float64, copy=False)
    try:
        return np.array(str(text or "").split(), np.float64)
    except ValueError:
        return np.zeros(0)


# ---------------------------------------------------------------------------------------------
# the node tree as the reader built it

class Tree:
    """What animations and skins need of the scene's nodes: each node's COLLADA id and sid,
    its transform elements (tag, sid, values) in order, and lookups by id and sid."""

    def __init__(self, scene: Scene):
        self.scene = scene
        self.stacks: dict[int, list[tuple[str, str | None, np.ndarray]]] = {}
        self.sids: dict[int, str | None] = {}
        self.skeleton_nodes: dict[int, list[int | None]] = {}     # skeleton -> its bones' nodes
        self._sid_maps: dict[tuple, dict] = {}
        self._ids = None
        self._counted = 0

    def by_id(self, node_id: str) -> list[int]:
        """The scene nodes of a COLLADA node id (every copy instance_node made)."""
        if self._ids is None or self._counted != len(self.scene.nodes):
            self._ids: dict[str, list[int]] = {}
            for i, n in enumerate(self.scene.nodes):
                self._ids.setdefault(n.metadata.get("collada_id"), []).append(i)
            self._counted = len(self.scene.nodes)
        return self._ids.get(node_id, [])

    def below(self, roots: list[int]) -> list[int]:
        """The nodes of the subtrees at `roots`, roots first."""
        kids: dict[int, list[int]] = {}
        for i, n in enumerate(self.scene.nodes):
            kids.setdefault(n.parent, []).append(i)
        out, pending = [], list(roots)
        while pending:
            i = pending.pop(0)
            out.append(i)
            pending.extend(kids.get(i, []))
        return out

    def joint(self, name: str, roots: list[int], by_sid: bool) -> int | None:
        """The node a joint names: a sid below the skeleton roots (the whole tree without
        roots), else an id, else a node name."""
        if by_sid:
            key = tuple(roots or [0])
            if key not in self._sid_maps:
                found: dict = {}
                for i in self.below(list(key)):
                    found.setdefault(self.sids.get(i), i)
                self._sid_maps[key] = found
            if name in self._sid_maps[key]:
                return self._sid_maps[key][name]
        found = self.by_id(name)
        if found:
            return found[0]
        return next((i for i, n in enumerate(self.scene.nodes) if n.name == name), None)


# ---------------------------------------------------------------------------------------------
# controllers

def controller_chain(ids: dict, controller: dict | None) -> tuple[dict | None, dict | None]:
    """(skin, morph) of a controller: a skin's source may be a morph controller."""
    skin, morph = first(controller, "skin"), first(controller, "morph")
    if skin is not None:
        below = _element(ids, skin.get("@source"))
        morph = first(below, "morph") if below is not None else None
    return skin, morph


def skin_tables(ids: dict, skin: dict) -> tuple[np.ndarray, np.ndarray] | None:
    """The skin's (vertices, k) joint and weight tables, vertices being the base mesh's
    position indices."""
    vw = first(skin, "vertex_weights")
    joint_input, weight_input = _input(vw, "JOINT"), _input(vw, "WEIGHT")
    if joint_input is None or weight_input is None:
        return None
    vcount = (first(vw, "vcount") or {}).get("#text")
    v = (first(vw, "v") or {}).get("#text")
    vcount = np.asarray(vcount, np.int64).reshape(-1) if isinstance(vcount, np.ndarray) \
        else np.zeros(0, np.int64)
    v = np.asarray(v, np.int64).reshape(-1) if isinstance(v, np.ndarray) else np.zeros(0, np.int64)
    width = max(integer(i, "offset", 0) or 0 for i in items(vw, "input")) + 1
    if (vcount < 0).any() or int(vcount.sum()) * width != len(v):
        return None                          # the rules report it (COLLADA_SKIN_COUNT)
    rows = v.reshape(-1, width)
    joint = rows[:, integer(joint_input, "offset", 0) or 0]
    weight_values = source_values(ids, weight_input.get("@source"))
    if weight_values is None:
        return None
    wi = rows[:, integer(weight_input, "offset", 0) or 0]
    bad = (wi < 0) | (wi >= len(weight_values))
    weight = np.where(bad, 0.0, weight_values[np.clip(wi, 0, max(len(weight_values) - 1, 0)), 0]
                      if len(weight_values) else 0.0)
    vertex = np.repeat(np.arange(len(vcount)), vcount)
    keep = joint >= 0                      # -1: the bind shape itself
    return influence_tables(vertex[keep], joint[keep], weight[keep], len(vcount))


def read_skin(ids: dict, tree: Tree, skin: dict, instance: dict, meshes: list[int],
              name: str) -> str | None:
    """Map a skin instanced by `instance` onto the scene meshes `meshes`: a new Skeleton and
    each mesh's Skin. Returns what was not read, or None."""
    scene = tree.scene
    joints = first(skin, "joints")
    joint_input, ibm_input = _input(joints, "JOINT"), _input(joints, "INV_BIND_MATRIX")
    if joint_input is None:
        return f"skin of {name!r}: no JOINT input"
    source = _element(ids, joint_input.get("@source"))
    by_sid = first(source, "IDREF_array") is None
    names = source_names(ids, joint_input.get("@source"))
    if not names:
        return f"skin of {name!r}: no joints: not skinned"
    ibm = source_values(ids, ibm_input.get("@source")) if ibm_input is not None else None
    ibm = ibm[:, :16].reshape(-1, 4, 4) if ibm is not None and ibm.shape[1] >= 16 else \
        np.broadcast_to(np.eye(4), (len(names), 4, 4))
    shape = floats(first(skin, "bind_shape_matrix"))
    bind_shape = shape[:16].reshape(4, 4) if len(shape) >= 16 else np.eye(4)
    roots = [r for s in items(instance, "skeleton") for r in tree.by_id(fragment(_text(s)) or "")]
    nodes = [tree.joint(n, roots, by_sid) for n in names]
    offsets = np.stack([ibm[j] if j < len(ibm) else np.eye(4) for j in range(len(names))]) \
        if names else np.zeros((0, 4, 4))
    folded = offsets @ bind_shape
    bad = singular(folded)
    bind = np.linalg.inv(np.where(bad[:, None, None], np.eye(4), folded)) if len(folded) \
        else folded
    bone_of = {n: b for b, n in enumerate(nodes) if n is not None}
    skeleton = Skeleton(name)
    for b, (joint, node) in enumerate(zip(names, nodes)):
        parent, at = -1, scene.nodes[node].parent if node is not None else -1
        while at >= 0 and parent < 0:
            parent = bone_of.get(at, -1)
            at = scene.nodes[at].parent
        skeleton.bones.append(Bone(scene.nodes[node].name if node is not None else joint,
                                   parent if parent != b else -1, bind[b]))
    # skins of one skeleton (the same joint nodes, names and bind poses) share it
    k = next((j for j, known in tree.skeleton_nodes.items() if known == nodes and
              [b.name for b in scene.skeletons[j].bones] == [b.name for b in skeleton.bones]
              and np.allclose([b.bind_matrix for b in scene.skeletons[j].bones], bind,
                              rtol=0, atol=1e-6)), None)
    if k is None:
        k = len(scene.skeletons)
        scene.skeletons.append(skeleton)
        tree.skeleton_nodes[k] = nodes
    tables = skin_tables(ids, skin)
    missing = [n for n, j in zip(names, nodes) if j is None]
    for m in meshes:
        mesh = scene.meshes[m]
        if tables is not None:
            at = mesh.metadata.get("collada_vertex_index")
            at = np.zeros(mesh.num_vertices, np.int64) if at is None else at
            inside = (at >= 0) & (at < len(tables[0]))
            joints_of = tables[0][np.clip(at, 0, max(len(tables[0]) - 1, 0))]
            weights_of = np.where(inside[:, None], tables[1][np.clip(at, 0,
                                                                   max(len(tables[1]) - 1, 0))], 0)
            mesh.skin = Skin(joints_of.astype(np.int32), weights_of.astype(np.float32), k)
        if not np.allclose(bind_shape, np.eye(4)):
            mesh.metadata["collada_bind_shape_matrix"] = bind_shape
    notes = []
    if missing:
        notes.append(f"skin of {name!r}: joints {missing[:5]} name no node: bones without a "
                     "node")
    if bad.any():
        notes.append(f"skin of {name!r}: {int(bad.sum())} singular inverse bind matrices: "
                     "identity bind")
    if tables is None:
        notes.append(f"skin of {name!r}: vertex_weights not readable: no weights")
    return "; ".join(notes) or None


def _text(d) -> str:
    t = d.get("#text") if isinstance(d, dict) else None
    return t.strip() if isinstance(t, str) else ""


def read_morph(ids: dict, scene: Scene, morph: dict, meshes: list[int], library: dict) -> str | None:
    """The morph's targets onto the scene meshes (one a primitive of the base geometry):
    MorphTargets read at each mesh's position indices."""
    targets = first(morph, "targets")
    target_input, weight_input = _input(targets, "MORPH_TARGET"), _input(targets, "MORPH_WEIGHT")
    if target_input is None:
        return "morph: no MORPH_TARGET input"
    names = source_names(ids, target_input.get("@source"))
    weights = source_values(ids, weight_input.get("@source")) if weight_input is not None \
        else None
    relative = str(morph.get("@method", "NORMALIZED")).strip() == "RELATIVE"
    for m in meshes:
        mesh = scene.meshes[m]
        at = mesh.metadata.get("collada_vertex_index")
        if at is None:
            continue
        for target in names:
            geometry = (ids.get(target) or (None, None))[1]
            vertices = first(first(geometry, "mesh"), "vertices")
            got = {}
            for semantic in ("POSITION", "NORMAL"):
                inp = _input(vertices, semantic)
                values = source_values(ids, inp.get("@source")) if inp is not None else None
                if values is not None and values.shape[1] >= 3:
                    inside = (at >= 0) & (at < len(values))
                    got[semantic] = np.where(inside[:, None], values[np.clip(
                        at, 0, max(len(values) - 1, 0))][:, :3], np.nan)
            if "POSITION" not in got:
                continue
            mesh.morph_targets.append(MorphTarget(
                library.get(target, target), got["POSITION"], got.get("NORMAL"), relative))
        if weights is not None:
            mesh.metadata["collada_morph_weights"] = weights[:, 0].tolist()
        mesh.metadata["collada_morph_method"] = "RELATIVE" if relative else "NORMALIZED"
    return None


# ---------------------------------------------------------------------------------------------
# animations

class Sampler:
    """A sampler's keys: times (k,), values (k, w), interpolation per key, tangents."""

    def __init__(self, ids: dict, sampler: dict):
        inputs = {i.get("@semantic"): i.get("@source") for i in items(sampler, "input")}
        times = source_values(ids, inputs.get("INPUT"))
        values = source_values(ids, inputs.get("OUTPUT"))
        n = min(len(times), len(values)) if times is not None and values is not None else 0
        self.times = times[:n, 0] if n else np.zeros(0)
        self.values = values[:n] if n else np.zeros((0, 1))
        self.interpolation = (source_names(ids, inputs.get("INTERPOLATION")) or ["LINEAR"])
        self.in_tangents = source_values(ids, inputs.get("IN_TANGENT"))
        self.out_tangents = source_values(ids, inputs.get("OUT_TANGENT"))
        order = np.argsort(self.times, kind="stable")
        if (np.diff(self.times) < 0).any():
            self.times, self.values = self.times[order], self.values[order]

    def sample(self, times: np.ndarray) -> np.ndarray:
        """(len(times), w) values: linear between keys (BEZIER with 2D tangents solved for
        its time; STEP held), held beyond the ends."""
        kt, v = self.times, self.values
        if len(kt) == 0:
            return np.full((len(times), v.shape[1]), np.nan)
        if len(kt) == 1:
            return np.broadcast_to(v[0], (len(times), v.shape[1])).copy()
        hi = np.clip(np.searchsorted(kt, times, side="right"), 1, len(kt) - 1)
        lo = hi - 1
        span = kt[hi] - kt[lo]
        f = np.clip(np.divide(times - kt[lo], span, out=np.zeros_like(times), where=span > 0),
                    0, 1)
        kinds = np.array([self.interpolation[min(i, len(self.interpolation) - 1)].upper()
                          for i in range(len(kt))])
        out = v[lo] * (1 - f[:, None]) + v[hi] * f[:, None]
        step = kinds[lo] == "STEP"
        out[step] = v[step_indices(kt, times[step])]
        bezier = kinds[lo] == "BEZIER"
        w = v.shape[1]
        if bezier.any() and self.out_tangents is not None and self.in_tangents is not None \
                and len(self.out_tangents) >= len(kt) and len(self.in_tangents) >= len(kt):
            out[bezier] = self._bezier(lo[bezier], hi[bezier], f[bezier], times[bezier], w)
        before, after = times <= kt[0], times >= kt[-1]
        out[before], out[after] = v[0], v[-1]
        return out

    def sample_matrices(self, times: np.ndarray) -> np.ndarray:
        """(T, 16) a TRANSFORM sampler at `times`: each key's matrix decomposed, translations
        and scales linear, rotations nlerp on the shorter arc (a matrix lerped element by
        element would shrink a turn), STEP keys held; composed again row-major."""
        kt = self.times
        m = self.values[:, :16].reshape(-1, 4, 4)
        if len(kt) < 2:
            return self.sample(times)
        t, q, sc = decompose_transforms(m)
        out = compose_transforms(sample_linear(kt, t, times, None),
                                 sample_rotations(kt, q, times, None),
                                 sample_linear(kt, sc, times, None))
        kinds = [self.interpolation[min(i, len(self.interpolation) - 1)].upper()
                 for i in range(len(kt))]
        step = np.array(kinds)[np.clip(np.searchsorted(kt, times, side="right") - 1, 0,
                                       len(kt) - 1)] == "STEP"
        out[step] = m[step_indices(kt, times[step])]
        exact = np.searchsorted(kt, times)
        at_key = (exact < len(kt)) & (kt[np.minimum(exact, len(kt) - 1)] == times)
        out[at_key] = m[exact[at_key]]              # a key's own matrix, shear and all
        return out.reshape(len(times), 16)

    def _bezier(self, lo, hi, f, times, w):
        kt, v = self.times, self.values
        ot, it = self.out_tangents, self.in_tangents
        if not (ot.shape[1] >= 2 * w and it.shape[1] >= 2 * w):
            # 1D tangents (Maya's old exporters: slopes or values, the files do not say):
            # linear, as assimp reads every curve
            return v[lo] * (1 - f[:, None]) + v[hi] * f[:, None]
        c1t, c1v = ot[lo, 0:2 * w:2], ot[lo, 1:2 * w:2]      # (time, value) per component
        c2t, c2v = it[hi, 0:2 * w:2], it[hi, 1:2 * w:2]
        p0t, p3t = kt[lo][:, None], kt[hi][:, None]
        target = times[:, None]
        s = np.broadcast_to(f[:, None], c1t.shape).copy()
        lo_s, hi_s = np.zeros_like(s), np.ones_like(s)
        for _ in range(30):                       # bisection: time(s) rises from p0 to p3
            t = _cubic(p0t, c1t, c2t, p3t, s)
            below = t < target
            lo_s, hi_s = np.where(below, s, lo_s), np.where(below, hi_s, s)
            s = (lo_s + hi_s) / 2
        return _cubic(v[lo], c1v, c2v, v[hi], s)


def _cubic(p0, p1, p2, p3, s):
    u = 1 - s
    return u ** 3 * p0 + 3 * u * u * s * p1 + 3 * u * s * s * p2 + s ** 3 * p3


def channels_of(animation: dict) -> list[tuple[dict, dict]]:
    """(channel, the animation holding it) of an animation and its nested ones."""
    out, pending = [], [animation]
    while pending:
        a = pending.pop(0)
        out.extend((c, a) for c in items(a, "channel"))
        pending.extend(items(a, "animation"))
    return out


def parse_target(target: str) -> tuple[str, list[str], list[int] | str | None] | None:
    """`node/sid.MEMBER` or `node/sid(i)(j)` -> (id, [sids], member name or indices)."""
    m = _ADDRESS.match(str(target or "").strip())
    if m is None:
        return None
    element, path, member, index = m.groups()
    sids = [s for s in path.split("/") if s]
    if index:
        return element, sids, [int(x) for x in re.findall(r"\d+", index)]
    return element, sids, member


def _stack_matrices(tag: str, values: np.ndarray) -> np.ndarray:
    """(T, 4, 4) matrices of one transform element's (T, n) values, vectorised."""
    t = len(values)
    out = np.broadcast_to(np.eye(4), (t, 4, 4)).copy()
    if values.shape[1] < NEED[tag]:
        return out
    if tag == "matrix":
        return values[:, :16].reshape(t, 4, 4).copy()
    if tag == "translate":
        out[:, :3, 3] = values[:, :3]
    elif tag == "scale":
        out[:, [0, 1, 2], [0, 1, 2]] = values[:, :3]
    elif tag == "rotate":
        q = quaternions_from_axis_angles(np.radians(values[:, 3]), values[:, :3])
        out[:, :3, :3] = matrices_from_quaternions(q)
    else:                                   # lookat, skew: rarely animated, one at a time
        from modelgram.schemas.collada.scene import transform_matrix
        out = np.stack([transform_matrix(tag, row) for row in values]) if t else out
    return out


class _Animated:
    """One node's transform stack with channels in place."""

    def __init__(self, stack):
        self.stack = stack
        self.parts: list[tuple[int, list[int] | None, Sampler]] = []


def _resolve(tree: Tree, address, animated: dict, sampler: Sampler) -> bool:
    """Attach a channel to the node stacks it targets; False when it names no transform."""
    element, sids, member = address
    nodes = tree.by_id(element)
    if not nodes or not sids:
        return False
    hit = False
    for n in nodes:
        stack = tree.stacks.get(n, [])
        at = next((k for k, (_, sid, _) in enumerate(stack) if sid == sids[-1]), None)
        if at is None:
            continue
        tag = stack[at][0]
        if isinstance(member, list):
            index = [member[0] * 4 + member[1]] if len(member) == 2 else [member[0]]
        elif isinstance(member, str):
            if member not in MEMBERS:
                continue
            index = [MEMBERS[member] if tag != "rotate" or member != "ANGLE" else 3]
        else:
            index = None                     # the whole element
        animated.setdefault(n, _Animated(stack)).parts.append((at, index, sampler))
        hit = True
    return hit


def _extra_times(sampler: Sampler, index) -> np.ndarray:
    """Times between keys where an ANGLE turns by more than 90 degrees, so resampled
    quaternions keep full turns."""
    if index != [3] or len(sampler.times) < 2:
        return np.zeros(0)
    steps = np.nan_to_num(np.abs(np.diff(sampler.values[:, 0])), posinf=0.0)
    # at most 16 turns between two keys are kept (a hostile angle allocates no more)
    pieces = np.minimum(np.ceil(steps / 90.0), 64).astype(np.int64)
    more = np.flatnonzero(pieces > 1)
    extra = [sampler.times[i] + (sampler.times[i + 1] - sampler.times[i]) * np.arange(1, pieces[i])
             / pieces[i] for i in more[:10000]]
    return np.concatenate(extra) if extra else np.zeros(0)


def _locals(animated: _Animated, times: np.ndarray) -> np.ndarray:
    """(T, 4, 4) local transforms of an animated node at `times`."""
    m = np.broadcast_to(np.eye(4), (len(times), 4, 4)).copy()
    for k, (tag, _, values) in enumerate(animated.stack):
        row = np.broadcast_to(values, (len(times), len(values))).copy()
        if row.shape[1] < NEED[tag]:
            row = np.pad(row, ((0, 0), (0, NEED[tag] - row.shape[1])))
        for at, index, sampler in animated.parts:
            if at != k:
                continue
            got = sampler.sample_matrices(times) if tag == "matrix" and index is None and \
                sampler.values.shape[1] >= 16 else sampler.sample(times)
            if index is None:
                width = min(got.shape[1], row.shape[1])
                row[:, :width] = got[:, :width]
            elif index[0] < row.shape[1]:
                row[:, index[0]] = got[:, 0]
        m = m @ _stack_matrices(tag, row)
    return m


def _static(tree: Tree, n: int) -> np.ndarray:
    return np.asarray(tree.scene.nodes[n].transform, np.float64)


def read_animations(ids: dict, data: dict, tree: Tree, morphs: dict) -> list[str]:
    """The scene's Animations (module docstring); returns what was not read."""
    scene = tree.scene
    unread: list[str] = []
    tops = [a for lib in items(data, "library_animations") for a in items(lib, "animation")]
    if not tops:
        return unread
    scene.metadata["collada_animation_elements"] = len(tops)
    clips = [c for lib in items(data, "library_animation_clips")
             for c in items(lib, "animation_clip")]
    groups = []
    for clip in clips:
        parts = [_element(ids, i.get("@url")) for i in items(clip, "instance_animation")]
        start = _number(clip.get("@start"), 0.0)
        end = _number(clip.get("@end"), None)
        groups.append((_own_name(clip, clip.get("@id") or "animation_clip"),
                       [c for a in parts if a is not None for c in channels_of(a)], start, end))
    if not clips:
        name = _own_name(tops[0], tops[0].get("@id") or "animation") if len(tops) == 1 \
            else "animation"
        groups.append((name, [c for a in tops for c in channels_of(a)], 0.0, None))
    skeleton_nodes = tree.skeleton_nodes
    for name, channels, start, end in groups:
        animated: dict[int, _Animated] = {}
        weights: list[tuple[list[int], int | None, int, Sampler]] = []
        times = []
        for channel, holder in channels:
            sampler_el = _element(ids, channel.get("@source"))
            if sampler_el is None:
                unread.append(f"channel {channel.get('@target')!r}: no sampler")
                continue
            sampler = Sampler(ids, sampler_el)
            address = parse_target(channel.get("@target", ""))
            if address is None:
                unread.append(f"channel target {channel.get('@target')!r} not understood")
                continue
            morph = morphs.get(address[0])
            if morph is not None:
                index = address[2][0] if isinstance(address[2], list) else None
                weights.append((morph[0], index, morph[1], sampler))
            elif not _resolve(tree, address, animated, sampler):
                unread.append(f"channel target {channel.get('@target')!r} names no node "
                              "transform")
                continue
            times.append(sampler.times)
            if not isinstance(address[2], list) or morph is not None:
                times.append(_extra_times(sampler, [3] if address[2] == "ANGLE" else None))
        if not animated and not weights:
            continue
        t = np.unique(np.concatenate(times)) if times else np.zeros(0)
        t = t[np.isfinite(t)]
        if end is not None:                  # a clip: its keys, its length, and its ends
            cut = [start] if len(t) and t[0] < start - 1e-9 else []   # where it cuts keys
            cut += [end] if len(t) and t[-1] > end + 1e-9 else []
            t = np.unique(np.concatenate([t[(t >= start - 1e-9) & (t <= end + 1e-9)], cut]))
        if not len(t):
            continue
        local = {n: _locals(a, t) for n, a in animated.items()}
        out = Animation(name, float((end if end is not None else t[-1]) - start),
                        frame_rate=None)
        bone_nodes = {n for nodes in skeleton_nodes.values() for n in nodes if n is not None}
        for n in sorted(local):
            if n in bone_nodes:
                continue
            tr, rot, sc = decompose_transforms(local[n])
            out.channels.append(NodeChannel("node", n, t - start, tr, rot, sc))
        for k, nodes in skeleton_nodes.items():
            bones = scene.skeletons[k].bones
            for b, node in enumerate(nodes):
                if node is None:
                    continue
                stop = nodes[bones[b].parent] if bones[b].parent >= 0 else None
                path, at = [], node
                while at is not None and at >= 0 and at != stop:
                    path.append(at)
                    at = scene.nodes[at].parent
                if not any(p in local for p in path):
                    continue
                m = np.broadcast_to(np.eye(4), (len(t), 4, 4)).copy()
                for p in reversed(path):
                    m = m @ (local[p] if p in local else _static(tree, p))
                tr, rot, sc = decompose_transforms(m)
                out.channels.append(NodeChannel("bone", b, t - start, tr, rot, sc, skeleton=k))
        for meshes, index, count, sampler in weights:
            got = sampler.sample(t)
            # a weight no channel animates keeps the morph's own (MORPH_WEIGHT) value
            rest = scene.meshes[meshes[0]].metadata.get("collada_morph_weights") if meshes \
                else None
            rest = rest if isinstance(rest, list) and len(rest) == count else [0.0] * count
            w = np.broadcast_to(np.asarray(rest, np.float64), (len(t), count)).copy()
            if index is None:
                w[:, :min(count, got.shape[1])] = got[:, :count]
            elif 0 <= index < count:
                w[:, index] = got[:, 0]
            for m in meshes:
                found = next((c for c in out.channels if isinstance(c, MorphChannel)
                              and c.mesh == m), None)
                if found is None:
                    out.channels.append(MorphChannel(m, t - start, weights=w.copy()))
                elif index is not None and 0 <= index < count:
                    found.weights[:, index] = w[:, index]
        scene.animations.append(out)
    return unread


def _own_name(el: dict, fallback: str) -> str:
    from modelgram.schemas.collada.scene import own_name
    return own_name(el, fallback)


def _number(text, default):
    try:
        return float(text)
    except (TypeError, ValueError):
        return default
