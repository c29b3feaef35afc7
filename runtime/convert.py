"""Conversion through the scene, said before anything is written.

A format's scene module declares, as data, what each format it writes holds of a scene:
`HOLDS = {"md2": Holds(meshes=1, normals=QUANTISED, ...)}`. `plan` compares what a scene
has (`inventory`: meshes, polygons, normals, UV sets, skeletons, animations, ...) with that
declaration and says, feature by feature, what the target keeps, converts (naming the step)
or drops. A target that can hold nothing the scene has, or primitives it cannot hold, is an
error. `convert` loads, plans, reports, and only then writes: nothing is dropped without a
line saying so.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.wording import counted

KEEP, CONVERT, DROP, ERROR = "keep", "convert", "drop", "error"
KEPT, QUANTISED, RECOMPUTED = "kept", "quantised", "recomputed"     # Holds.normals


@dataclass(frozen=True)
class Holds:
    """What a format holds of a scene. A count: at most that many (None: any); the first
    ones are written. `notes`: how the format converts a feature it keeps otherwise, in the
    plan's words ({"materials": "as skin paths: the diffuse texture's"})."""

    meshes: int | None = None
    empty_meshes: bool = True             # a mesh without vertices or faces is written
    primitives: tuple[str, ...] = ("triangles",)    # polygons are triangulated if absent
    normals: str = KEPT                   # KEPT, QUANTISED, RECOMPUTED (on load), "" none
    uv_sets: int | None = 1
    uv_required: bool = False             # every vertex stores a UV (made up where absent)
    mesh_names: str = ""                  # how a mesh is named when read back, where its
                                          # own name is not stored ("" : it is)
    unique_mesh_names: bool = False       # meshes of one name are renamed apart
    colours: int = 0
    tangents: bool = False
    materials: bool = True
    textures: bool = True
    texture_semantics: tuple[str, ...] | None = None   # the kinds of texture kept (None: all)
    unused_materials: bool = True         # materials no mesh uses are written
    merges_named_materials: bool = True   # materials of one name are one (the format refers
                                          # to a material by its name)
    skeletons: int = 0
    bone_parents: bool = True             # the bones' hierarchy (else every bone a root)
    one_root: bool = False                # a skeleton of one root bone (others go under one)
    parents_first: bool = False           # bones listed parents first (others reordered)
    skinned: bool = False
    skeleton_animations: int | None = 0
    morph_frames: bool = False            # absolute morph targets (md2 / md3 frames)
    poses: bool = False                   # relative morph targets (Ogre poses, blend shapes)
    frame_animations: int | None = 0      # morph channels stepping through frames
    pose_animations: int | None = 0       # morph channels blending poses by weights
    node_animations: int | None = 0       # animations of nodes (md3 tags, md5 cameras)
    cameras: int = 0
    lights: int = 0
    node_transforms: bool = False         # nodes' transforms (else ignored, not applied)
    bakes: bool = False                   # skeletal animations baked into morph frames
    merges: bool = False                  # a one-mesh format's meshes merged into one
    frame_ranges: float | None = None     # the rate skeletal animations are sampled at,
                                          # one after another in one frame list
                                          # (posing.frame_ranges)
    unplayed_frames: bool = True          # morph frames no frame animation plays
    frames_field: str = ""                # the limits' field of the file's frame count:
                                          # bakes over it are sampled at a lower rate
    split_by: tuple[str, str] = ()        # the limits' fields of a mesh's vertices and faces:
                                          # a mesh over them is split (runtime/scene/splitting.py)
    needs: tuple[str, ...] = ("meshes",)  # the features of which the scene must have one
    notes: dict = field(default_factory=dict)


# (feature, one, many): what it counts, in the order a plan lists them
FEATURES = (
    ("meshes", "mesh", "meshes"), ("empty_meshes", "empty mesh", "empty meshes"),
    ("polygons", "polygon", "polygons"), ("lines", "line", "lines"),
    ("points", "point", "points"), ("normals", "mesh with normals", "meshes with normals"),
    ("uv_sets", "UV set", "UV sets"), ("colours", "colour set", "colour sets"),
    ("tangents", "mesh with tangents", "meshes with tangents"),
    ("materials", "material", "materials"), ("textures", "texture", "textures"),
    ("skeletons", "skeleton", "skeletons"), ("bone_parents", "bone with a parent", "bones with a parent"),
    ("skinned", "skinned mesh", "skinned meshes"),
    ("skeleton_animations", "skeletal animation", "skeletal animations"),
    ("morph_frames", "morph frame", "morph frames"), ("poses", "pose", "poses"),
    ("frame_animations", "frame animation", "frame animations"),
    ("pose_animations", "pose animation", "pose animations"),
    ("node_animations", "node animation", "node animations"), ("cameras", "camera", "cameras"),
    ("lights", "light", "lights"), ("node_transforms", "node transform", "node transforms"),
)
_WORDS = {f: (one, many) for f, one, many in FEATURES}
_PER_MESH = ("normals", "tangents", "skinned")     # counted in meshes that have it
_COVERS = {"empty_meshes": ("meshes",),       # an empty mesh left out is a mesh less
           "skeletons": ("skinned", "bone_parents")}


def _count(n: int, feature: str) -> str:
    return counted(n, *_WORDS[feature])


def inventory(scene) -> dict[str, int]:
    """How much of each feature the scene has (0: none)."""
    meshes = scene.meshes
    sizes = [m.corners()[0] for m in meshes]
    out = dict.fromkeys(_WORDS, 0)
    out.update(
        meshes=len(meshes),
        empty_meshes=sum(len(m.positions) == 0 or len(s) == 0 for m, s in zip(meshes, sizes)),
        polygons=sum(int((s > 3).sum()) for m, s in zip(meshes, sizes)
                     if m.primitive in ("triangles", "polygons")),
        lines=sum(len(s) for m, s in zip(meshes, sizes) if m.primitive == "lines"),
        points=sum(len(s) for m, s in zip(meshes, sizes) if m.primitive == "points"),
        normals=sum(m.normals is not None and len(m.normals) > 0 for m in meshes),
        uv_sets=max((len(m.texcoords) for m in meshes), default=0),
        colours=max((len(m.colors) for m in meshes), default=0),
        tangents=sum(m.tangents is not None for m in meshes),
        materials=len(scene.materials),
        textures=sum(len(mat.textures) for mat in scene.materials),
        skeletons=len(scene.skeletons),
        bone_parents=sum(b.parent >= 0 for k in scene.skeletons for b in k.bones),
        skinned=sum(m.skin is not None for m in meshes),
        morph_frames=sum(not t.relative for m in meshes for t in m.morph_targets),
        poses=sum(t.relative for m in meshes for t in m.morph_targets),
        cameras=len(scene.cameras),
        lights=len(scene.lights),
        node_transforms=sum(not np.allclose(n.transform, np.eye(4)) for n in scene.nodes),
    )
    for a in scene.animations:
        for kind in animation_kinds(a):
            out[kind] += 1
    return out


def animation_kinds(animation) -> set[str]:
    """The features an animation's channels are (skeletal, frame, pose, node)."""
    return {_channel_kind(c) for c in animation.channels}


def _unplayed_frames(scene) -> int:
    """Absolute morph targets no frame animation's channel steps through."""
    played = {(c.mesh, int(t)) for a in scene.animations for c in a.channels
              if getattr(c, "targets", None) is not None and getattr(c, "weights", None) is None
              for t in np.asarray(c.targets).reshape(-1).tolist()}
    return sum(not t.relative and (i, k) not in played
               for i, m in enumerate(scene.meshes) for k, t in enumerate(m.morph_targets))


def _with_meshes(scene, chosen: list[int]):
    """The scene as a writer of those meshes sees it: their materials; skeletons as they are
    (a skeleton is written without meshes too)."""
    import dataclasses
    meshes = [scene.meshes[i] for i in chosen]
    used = sorted({m.material for m in meshes if m.material is not None
                   and 0 <= m.material < len(scene.materials)})
    return dataclasses.replace(scene, meshes=meshes,
                               materials=[scene.materials[i] for i in used])


def _channel_kind(channel) -> str:
    if getattr(channel, "target", None) == "bone":
        return "skeleton_animations"
    if getattr(channel, "target", None) == "node":
        return "node_animations"
    return "pose_animations" if channel.weights is not None else "frame_animations"


class ConversionError(ModelgramError):
    """The plan has an error: nothing was written. `plan` is the whole plan."""

    def __init__(self, plan: "Plan"):
        super().__init__("; ".join(i.message for i in plan.errors))
        self.plan = plan


def holds_of(spec) -> Holds:
    """What format `spec` holds of a scene (its scene module's HOLDS)."""
    held = getattr(spec.scene_writer(), "HOLDS", {}).get(spec.id)
    if held is None:
        raise ModelgramError(f"{spec.id} declares no feature table (HOLDS): cannot plan a "
                             "conversion into it")
    return held


@dataclass(frozen=True)
class MeshLimits:
    """The most vertices and faces a mesh may have in a format under a profile (None: no
    limit), and the limits' sources, for the plan's words."""

    vertices: int | None
    faces: int | None
    sources: tuple[str, ...] = ()


def mesh_limits(spec, holds: Holds, profile: str | None = None) -> MeshLimits:
    """The lowest of the format's per-mesh limits on the fields `holds.split_by` names, of
    the tiers `profile` selects (the format's default profile when None)."""
    if not holds.split_by:
        return MeshLimits(None, None)
    tiers = spec.profiles.get(profile or spec.default_profile, frozenset())
    found = []
    for field_name in holds.split_by:
        held = [(lim.limit - 1 if lim.inclusive else lim.limit, lim.source)
                for lim in spec.limits if lim.field == field_name and lim.within
                and set(lim.tiers) & tiers]
        found.append(min(held) if held else (None, None))
    (vertices, one), (faces, other) = found
    return MeshLimits(vertices, faces, tuple(s for s in (one, other) if s))


def frame_limit(spec, holds: Holds, profile: str | None = None) -> tuple[int, str] | None:
    """The lowest limit on the file's frame count (`holds.frames_field`) of the tiers
    `profile` selects, and its source; None where there is none."""
    tiers = spec.profiles.get(profile or spec.default_profile, frozenset())
    held = [(lim.limit - 1 if lim.inclusive else lim.limit, lim.source) for lim in spec.limits
            if holds.frames_field and lim.field == holds.frames_field and not lim.within
            and set(lim.tiers) & tiers]
    return min(held) if held else None


@dataclass(frozen=True)
class Item:
    feature: str
    action: str              # KEEP, CONVERT, DROP, ERROR
    message: str

    def to_dict(self) -> dict:
        return {"feature": self.feature, "action": self.action, "message": self.message}


@dataclass
class Plan:
    source: str
    target: str
    items: list[Item]

    @property
    def errors(self) -> list[Item]:
        return [i for i in self.items if i.action == ERROR]

    def changes(self, feature: str) -> bool:
        """Whether the plan says the feature is converted, dropped or refused."""
        return any(i.action != KEEP and feature in (i.feature, *_COVERS.get(i.feature, ()))
                   for i in self.items)

    def line(self, item: Item) -> str:
        return f"{item.action}: {item.message}"

    def lines(self) -> list[str]:
        return [self.line(i) for i in self.items]

    def to_dict(self) -> dict:
        return {"source": self.source, "target": self.target, "ok": not self.errors,
                "items": [i.to_dict() for i in self.items]}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)


def plan(scene, holds: Holds, target: str, source: str = "the scene", mesh: int = 0,
         merged: tuple[int, int, dict] | None = None, each: bool = False, split=(),
         limits: MeshLimits | None = None, baked: tuple[list, dict] | None = None,
         applied=(), every: bool = False) -> Plan:
    """What `target` (holding `holds`) keeps, converts and drops of the scene; `mesh`: the
    mesh a one-mesh target writes; `baked`: (what `bake_plan` said, the inventory before) of
    a scene whose skeletal and pose animations were baked into frames
    (runtime/scene/posing.py); `merged`: (meshes,
    materials, the inventory before) of a scene whose mesh 0 was merged from those meshes
    (runtime/scene/merging.py); `each`: one file a skeletal animation is written (the
    output names `{animation}`), so a target of one holds them all; `split`: the meshes a
    split to `limits` makes parts of (runtime/scene/splitting.py `split_plan`), in the
    scene before the split; `applied`: (feature, line) of each step the user asked for
    (runtime/scene/steps.py), or (feature, line, action) of a pick; `every`: the user asked
    for every animation, so one the target cannot hold is an error; `scene` is the one
    written."""
    have = inventory(scene)
    items: list[Item] = []

    def say(feature, action, message):
        items.append(Item(feature, action, message))

    # steps first: what they turn into other features is not dropped below
    for feature, line, *action in applied:
        say(feature, action[0] if action else CONVERT, line)
    if merged:
        say("meshes", CONVERT, f"{merged[0]} meshes merged into one: {target} holds one "
                               f"(--mesh N writes mesh N alone)" + (
                                   f"; the {merged[1]} materials' textures are its skins, shown "
                                   "one at a time" if merged[1] > 1 else ""))
        one = inventory(_with_meshes(scene, [0]))         # the merged mesh
        for feature, *_ in FEATURES:                      # what the merge itself changes
            before = merged[2][feature]
            if feature in _PER_MESH and one[feature]:
                continue                                  # fewer meshes, each still has it
            if feature != "meshes" and have[feature] < before:
                what = _count(before - have[feature], feature)
                say(feature, CONVERT if feature in ("morph_frames", "materials") else DROP,
                    f"{what} merged, frame by frame" if feature == "morph_frames" else
                    f"{what} merged into one" if feature == "materials" else
                    f"{what}: dropped by the merge (kept only where every merged mesh has "
                    "them)")
    for s in split:
        over = [f"{s.vertices} vertices" if limits.vertices is not None and
                s.vertices > limits.vertices else "",
                f"{s.faces} triangles" if limits.faces is not None and s.faces > limits.faces
                else ""]
        say("meshes", CONVERT, f"mesh {s.mesh} ({s.name!r}) split into {s.parts} at "
                               f"{limits.vertices} vertices and {limits.faces} triangles a mesh"
                               f" ({' and '.join(o for o in over if o)}; "
                               f"{'; '.join(limits.sources)})")
        if s.polygons:
            say("polygons", CONVERT, f"{_count(s.polygons, 'polygons')} of mesh {s.mesh} "
                                     "triangulated, to split it")
    if baked:
        steps, before = baked
        for b in steps:
            say(b.kinds[0], CONVERT, f"baked {counted(b.frames, 'frame')} of {b.name!r} at "
                                     f"{b.rate:g} fps")
            for kind in b.kinds[1:]:
                say(kind, CONVERT, f"the {_WORDS[kind][0]} of {b.name!r}, baked with it")
        if before["skeletons"]:
            say("skeletons", CONVERT, f"{_count(before['skeletons'], 'skeletons')} and "
                                      f"{_count(before['skinned'], 'skinned')}: posed into the "
                                      "baked frames")
        if before["poses"]:
            say("poses", CONVERT, f"{_count(before['poses'], 'poses')}: blended into the baked "
                                  "frames, by the pose animations' weights")
    if holds.meshes is not None and holds.meshes < have["meshes"] and \
            (holds.meshes == 0 or 0 <= mesh < have["meshes"]):
        kept = inventory(_with_meshes(scene, [] if holds.meshes == 0 else [mesh]))
        for feature, *_ in FEATURES:                      # what goes with the other meshes
            if feature != "meshes" and kept[feature] < have[feature]:
                say(feature, DROP, f"{_count(have[feature] - kept[feature], feature)} with the "
                                   "meshes not written")
                have[feature] = kept[feature]
    unplayed = _unplayed_frames(scene)
    if unplayed and holds.morph_frames and not holds.unplayed_frames:
        say("morph_frames", DROP, f"{_count(unplayed, 'morph_frames')} no animation plays: "
                                  f"{target} holds frames as animations' keyframes only")
        have["morph_frames"] -= unplayed
    names = [m.name for m in scene.materials]
    twins = [m for i, m in enumerate(scene.materials) if m.name in names[:i]]
    if holds.materials and twins and holds.merges_named_materials:
        say("materials", CONVERT, f"{_count(len(twins), 'materials')} merged with one of the "
                                  "same name before it")
        lost = sum(len(m.textures) for m in twins)
        if lost:
            say("textures", DROP, f"{_count(lost, 'textures')} of the merged materials")

    unused = [m for i, m in enumerate(scene.materials)
              if not any(mesh.material == i for mesh in scene.meshes)]
    if holds.materials and not holds.unused_materials and unused and have["materials"]:
        say("materials", DROP, f"{_count(len(unused), 'materials')} no mesh uses "
                               f"({', '.join(repr(m.name) for m in unused[:3])}"
                               f"{', ...' if len(unused) > 3 else ''}): {target} writes the "
                               "materials of its meshes")
        have["materials"] -= len(unused)
        lost = sum(len(m.textures) for m in unused)
        if lost:
            say("textures", DROP, f"{_count(lost, 'textures')} of the materials no mesh uses")
            have["textures"] -= lost
    else:
        unused = []
    kinds = holds.texture_semantics
    other = [t for m in scene.materials if not any(m is u for u in unused)
             for t in m.textures if kinds is not None and t.semantic not in kinds]
    if holds.textures and other:
        say("textures", DROP, f"{_count(len(other), 'textures')} of other kinds than "
                              f"{' or '.join(kinds)} ({', '.join(sorted({t.semantic for t in other}))}): "
                              f"{target} keeps none")
        have["textures"] -= len(other)
    if holds.mesh_names and have["meshes"] and any(m.name for m in scene.meshes):
        say("meshes", CONVERT, f"the names of {_count(have['meshes'], 'meshes')} not kept: "
                               f"{target} names a mesh {holds.mesh_names}")
    names = [m.name for m in scene.meshes]
    repeated = len(names) - len(set(names))
    if holds.unique_mesh_names and repeated and not holds.mesh_names:
        say("meshes", CONVERT, f"{_count(repeated, 'meshes')} renamed apart from a mesh of the "
                               f"same name before it: {target} tells meshes apart by name")
    bare = [m for m in scene.meshes if len(m.positions) and not m.texcoords]
    if holds.uv_required and bare and have["meshes"]:
        say("uv_sets", CONVERT, f"{_count(len(bare), 'meshes')} without UVs written with UV "
                                f"(0, 0) at every vertex: {target} stores one a vertex")
    bad = [i for i, m in enumerate(scene.meshes)
           if len(m.positions) and not np.isfinite(m.positions).all()]
    if bad:
        say("meshes", ERROR, f"{_count(len(bad), 'meshes')} with positions that are not finite "
                             f"(NaN or infinite: mesh {bad[0]}, {scene.meshes[bad[0]].name!r}"
                             f"{', ...' if len(bad) > 1 else ''}): no {target} file holds them")

    def count(feature, held):
        """A feature the target holds `held` of (None: any, 0 / False: none)."""
        n = have[feature]
        note = holds.notes.get(feature)
        if held is None or held is True or (held is not False and n <= held):
            say(feature, CONVERT if note else KEEP, _count(n, feature) + (f", {note}" if note else ""))
        elif not held:
            say(feature, DROP, f"{_count(n, feature)}: {target} holds none")
        else:
            say(feature, DROP, f"{n - held} of {_count(n, feature)}: {target} holds {held}; "
                               f"the first {'is' if held == 1 else f'{held} are'} written")

    if not any(have[f] for f in holds.needs):
        say(holds.needs[0], ERROR, f"{target} holds {' or '.join(_WORDS[f][1] for f in holds.needs)}"
                                   f"; {source} has none")
    for feature, *_ in FEATURES:
        n = have[feature]
        if not n:
            continue
        if feature == "meshes":
            if holds.meshes == 0:
                say(feature, DROP, f"{_count(n, feature)}: {target} holds none")
            elif holds.meshes is not None and n > holds.meshes:
                chosen = scene.meshes[mesh] if 0 <= mesh < n else None
                if chosen is None:
                    say(feature, ERROR, f"no mesh {mesh}: {source} has {n}")
                else:
                    say(feature, DROP, f"{n - 1} of {n} meshes: {target} holds one; mesh {mesh} "
                                       f"({chosen.name!r}) is written (--mesh chooses)")
            else:
                count(feature, None)
        elif feature == "empty_meshes":
            if not holds.empty_meshes:
                say(feature, DROP, f"{_count(n, feature)}: {target} cannot hold a mesh "
                                   "without vertices or faces")
        elif feature in ("polygons", "lines", "points"):
            if feature in holds.primitives:
                count(feature, None)
            elif feature == "polygons":                   # save's conditioner ear-clips them
                say(feature, CONVERT, f"{_count(n, feature)} triangulated: {target} holds "
                                      "triangles")
            else:
                say(feature, ERROR, f"{_count(n, feature)}: {target} holds "
                                    f"{', '.join(holds.primitives)} only")
        elif feature == "skeleton_animations" and holds.frame_ranges and n > 1 and not each:
            from modelgram.runtime.scene.posing import frame_ranges
            ranges = [f"{r.name!r} frames {r.first}-{r.first + r.count - 1}"
                      for s in range(len(scene.skeletons))
                      for r in frame_ranges(scene, s, holds.frame_ranges)]
            say(feature, CONVERT, f"{_count(n, feature)}, {holds.notes.get(feature, 'as frame ranges')}"
                                  f": {', '.join(ranges)}")
        elif feature == "skeleton_animations" and n > 1 and \
                (holds.skeleton_animations == 1 or holds.frame_ranges and each):
            names = [a.name for a in scene.animations if animation_kinds(a) & {feature}]
            if each:
                say(feature, CONVERT, f"{_count(n, feature)}, one file each: "
                                      f"{', '.join(repr(x) for x in names)}")
            else:
                say(feature, ERROR if every else DROP,
                    f"{n - 1} of {_count(n, feature)}: {target} holds one; "
                    + ("--animation all needs " if every else f"{names[0]!r} is written (")
                    + "an output name with {animation}, or a folder, for one file each"
                    + ("" if every else "; --animation NAME picks one)"))
        elif feature == "bone_parents":
            if holds.skeletons == 0:                   # None: any number
                say(feature, DROP, f"the parents of {counted(n, 'bone')}, with the skeletons")
            elif not holds.bone_parents:
                say(feature, DROP, f"the parents of {counted(n, 'bone')}: {target} makes every bone a root")
            else:
                count(feature, None)
        elif feature == "normals":
            if holds.normals == KEPT:
                count(feature, None)
            elif holds.normals == QUANTISED:
                say(feature, CONVERT, f"normals of {_count(n, 'meshes')} quantised: "
                                      f"{holds.notes.get('normals', 'the format stores codes')}")
            elif holds.normals == RECOMPUTED:
                say(feature, CONVERT, f"normals of {_count(n, 'meshes')} not stored: "
                                      "recomputed when read")
            else:
                say(feature, DROP, f"normals of {_count(n, 'meshes')}: {target} holds none")
        else:
            count(feature, getattr(holds, feature))
    return Plan(source, target, items)
