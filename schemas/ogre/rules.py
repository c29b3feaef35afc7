"""Ogre's semantic checks, beyond what the XSD says: index ranges that depend on
`usesharedvertices`, bone weights grouped by vertex, the skeleton's name-linked hierarchy,
pose references and the files a mesh names. The schemas declare them
(`FaceIndices("OGRE_FACE_INDEX", ...)`); each evaluates itself over a document's data with
numpy, one finding per bad record at the record's line:column (`findings(context)`, the
rule protocol of runtime/rules).

Sources: OgreXMLMeshSerializer.cpp / OgreXMLSkeletonSerializer.cpp (what the converter reads),
OgreMesh.cpp `_rationaliseBoneAssignments` (at most 4 weights per vertex, normalised),
spec_notes/ogre.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.rules import Scope, elementwise
from modelgram.runtime.rules.links import refusal
from modelgram.runtime.xml import ABSENT_INT, child as first, children as items

E, W = Severity.ERROR, Severity.WARNING


# ---------------------------------------------------------------------------------------------
# reading the data

def records(d: dict | None, key: str) -> np.ndarray | None:
    value = d.get(key) if isinstance(d, dict) else None
    return value if isinstance(value, np.ndarray) and value.dtype.names is not None else None


def flag(d: dict, attr: str, default: bool) -> bool:
    value = d.get(f"@{attr}")
    return default if not isinstance(value, str) else value.strip().lower() == "true"


def number(d: dict, attr: str, default=None):
    try:
        return int(d.get(f"@{attr}"))
    except (TypeError, ValueError):
        return default


def vertex_count(geometry: dict | None) -> int:
    """Vertices every buffer of a geometry has (the smallest buffer bounds the indices)."""
    counts = [len(r) for b in items(geometry, "vertexbuffer")
              if (r := records(b, "vertex")) is not None]
    return min(counts) if counts else 0


def submeshes(data: dict) -> list[dict]:
    return items(first(data, "submeshes"), "submesh")


def bound_of(data: dict, sub: dict) -> tuple[int, str]:
    """The vertices a submesh indexes: the shared geometry's or its own."""
    if flag(sub, "usesharedvertices", True):
        return vertex_count(first(data, "sharedgeometry")), "the shared geometry's vertices"
    return vertex_count(first(sub, "geometry")), "the submesh geometry's vertices"


def target_count(data: dict, target: str | None, index: int | None) -> int | None:
    """Vertices of a pose or track target: 'mesh' the shared geometry, 'submesh' #index."""
    if target == "mesh":
        shared = first(data, "sharedgeometry")
        return vertex_count(shared) if shared is not None else None
    subs = submeshes(data)
    if index is None or not 0 <= index < len(subs):
        return None
    return bound_of(data, subs[index])[0]


def vertex_column(data: dict, geometry: int | None, name: str) -> np.ndarray:
    """A field of the first buffer of a geometry that has it (for views)."""
    geom = first(data, "sharedgeometry") if geometry is None else \
        first(submeshes(data)[geometry], "geometry")
    for b in items(geom, "vertexbuffer"):
        r = records(b, "vertex")
        if r is not None and name in r.dtype.names:
            return r[name]
    return np.zeros((0, 3))


def _scope(data, prefix, d):
    return Scope(d, data, prefix)


# ---------------------------------------------------------------------------------------------
# mesh

@dataclass(frozen=True)
class FaceIndices:
    """Face (and generated-LOD face) indices lie below the vertex count of the geometry the
    submesh uses; a triangle list needs three indices per face, a strip or fan three in its
    first face (lines two, points one)."""

    code: str
    incomplete_code: str

    def codes(self):
        return [Code(self.code, E, "{field} is {value}, not below {bound} ({what})",
                     "INDEX_RANGE", "A face index must be below the number of vertices of the "
                     "geometry its submesh uses: the shared geometry when usesharedvertices is "
                     "true (the default), else the submesh's own."),
                Code(self.incomplete_code, E, "{field} is missing: a {operation} face has "
                     "{needed} indices", "STRUCTURE",
                     "v2 and v3 are optional in the DTD only for strips and fans, whose faces "
                     "after the first add one vertex each.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        data = doc.data
        c, inc = self.codes()
        out, total = [], 0
        subs = submeshes(data)
        runs = []
        for i, sub in enumerate(subs):
            ptr = f"/submeshes/0/submesh/{i}/faces/0"
            runs.append((ptr, first(sub, "faces"), sub))
        lod = first(data, "levelofdetail")
        for j, gen in enumerate(items(lod, "lodgenerated")):
            for k, facelist in enumerate(items(gen, "lodfacelist")):
                index = number(facelist, "submeshindex")
                if index is not None and 0 <= index < len(subs):
                    runs.append((f"/levelofdetail/0/lodgenerated/{j}/lodfacelist/{k}", facelist,
                                 subs[index]))
        for ptr, faces, sub in runs:
            arr = records(faces, "face")
            if arr is None or "v" not in arr.dtype.names or not len(arr):
                continue
            v = arr["v"].reshape(len(arr), -1)
            bound, what = bound_of(data, sub)
            scope = _scope(data, ptr, faces)
            present = v != ABSENT_INT
            bad = present & ((v < 0) | (v >= bound))
            found, n = elementwise(c, scope, "face", arr, "v", v, bad, locate,
                                    max(0, budget - len(out)), bound=bound, what=what)
            out, total = out + found, total + n
            op = sub.get("@operationtype", "triangle_list")
            needed = 1 if op == "point_list" else 2 if op.startswith("line") else 3
            missing = np.zeros((len(arr), 3), bool)
            width = v.shape[1]
            have = np.zeros((len(arr), 3), bool)
            have[:, :width] = present
            rows = np.ones(len(arr), bool) if op in ("triangle_list", "line_list", "point_list",
                                                      "triangle_list_adj", "line_list_adj") \
                else np.arange(len(arr)) == 0
            missing[:, :needed] = ~have[:, :needed] & rows[:, None]
            if missing.any():
                for r, j in np.argwhere(missing)[:max(0, budget - len(out))]:
                    at = locate(ptr, "face", int(r), 0)
                    out.append(inc(field=f"{ptr}/face/{r}/@v{j + 1}"[1:].replace("/", "."),
                                   operation=op, needed=needed, path=f"{ptr}/face/{r}/v/{j}",
                                   offset=at))
                total += int(missing.sum())
        return out, total


# a vertexbuffer's declarations: (its boolean attribute, the vertex child it declares)
_DECLARED = (("positions", "position"), ("normals", "normal"), ("tangents", "tangent"),
             ("binormals", "binormal"), ("colours_diffuse", "colour_diffuse"),
             ("colours_specular", "colour_specular"))


def declarations_of(vertices: np.ndarray) -> dict:
    """The vertexbuffer attributes that declare what its vertices hold (a record array with
    every row holding each of its fields), as VertexBufferFlags wants them."""
    names = vertices.dtype.names
    out = {f"@{flag}": "true" for flag, child in _DECLARED if child in names}
    if "tangent" in names and vertices["tangent"].shape[1:] == (4,):
        out["@tangent_dimensions"] = "4"
    sets = sorted(n for n in names if n.startswith("texcoord_"))
    if sets:
        out["@texture_coords"] = str(len(sets))
    for k, name in enumerate(sets):
        width = vertices[name].shape[1] if vertices[name].ndim > 1 else 1
        if width != 2:
            out[f"@texture_coord_dimensions_{k}"] = str(width)
    return out


MAX_TEXTURE_COORD_SETS = 8      # OGRE_MAX_TEXTURE_COORD_SETS; the XSD's texture_coords enumeration
_TEXCOORD_WIDTH = {"1": 1, "2": 2, "3": 3, "4": 4, "float1": 1, "float2": 2, "float3": 3,
                   "float4": 4, "short1": 1, "short2": 2, "short3": 3, "short4": 4}


def _geometries(data: dict):
    """(pointer, geometry) of the shared geometry and every submesh's own."""
    shared = first(data, "sharedgeometry")
    if shared is not None:
        yield "/sharedgeometry/0", shared
    for i, sub in enumerate(submeshes(data)):
        geometry = first(sub, "geometry")
        if geometry is not None:
            yield f"/submeshes/0/submesh/{i}/geometry/0", geometry


@dataclass(frozen=True)
class VertexBufferFlags:
    """A vertexbuffer's attributes declare what each of its vertices holds (positions="true",
    texture_coords="2", texture_coord_dimensions_0="float2" ...): OgreXMLConverter builds the
    vertex declaration from them and then requires every declared child of every vertex
    ("Missing <normal> element.", "Texcoord 'v' attribute not found."), and never reads a child
    that is not declared. One finding per buffer and child, at the first vertex concerned."""

    missing_code: str
    undeclared_code: str

    def codes(self):
        return [Code(self.missing_code, E, "{declared} but {count} of {total} vertices have no "
                     "{what} (the first: vertex {first})", "STRUCTURE",
                     "Every vertex must hold what its vertexbuffer declares: OgreXMLConverter "
                     "stops at the first vertex that does not."),
                Code(self.undeclared_code, W, "{count} of {total} vertices have {what}, which "
                     "the vertexbuffer does not declare ({declare}): Ogre never reads it (the "
                     "first: vertex {first})", "STRUCTURE",
                     "A vertex child (or texcoord component) its vertexbuffer does not declare "
                     "is ignored by Ogre: the data is lost on conversion.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        missing, undeclared = self.codes()
        out, total = [], 0

        def report(code, ptr, rows, n, **fields):
            nonlocal total
            total += 1
            if len(out) < budget:
                out.append(code(count=f"{len(rows):,}", total=f"{n:,}", first=int(rows[0]),
                                path=f"{ptr}/vertex/{int(rows[0])}",
                                offset=locate(ptr, "vertex", int(rows[0]), 0), **fields))

        for gptr, geometry in _geometries(doc.data):
            for k, buffer in enumerate(items(geometry, "vertexbuffer")):
                v = records(buffer, "vertex")
                if v is None or not len(v):
                    continue
                ptr, n = f"{gptr}/vertexbuffer/{k}", len(v)

                def has(name):          # per vertex: the child with any attribute
                    if name not in v.dtype.names:
                        return np.zeros(n, bool)
                    return ~np.isnan(v[name].reshape(n, -1)).all(axis=1)
                for attr, child in _DECLARED:
                    there = has(child)
                    if flag(buffer, attr, False):
                        if not there.all():
                            report(missing, ptr, np.flatnonzero(~there), n,
                                   declared=f'{attr}="true"', what=f"<{child}>")
                    elif there.any():
                        report(undeclared, ptr, np.flatnonzero(there), n, what=f"<{child}>",
                               declare=f'{attr}="true" is not set')
                sets = number(buffer, "texture_coords", 0) or 0
                fields = [f for f in v.dtype.names if f.startswith("texcoord_")]
                # sets past Ogre's 8 are the schema's finding, not 2^31 loops here
                for t in range(max(min(sets, MAX_TEXTURE_COORD_SETS), len(fields))):
                    name = f"texcoord_{t}"
                    there = has(name)
                    if t >= sets:
                        if there.any():
                            report(undeclared, ptr, np.flatnonzero(there), n,
                                   what=f"a texcoord #{t + 1}",
                                   declare=f'texture_coords="{sets}"')
                        continue
                    if not there.all():
                        report(missing, ptr, np.flatnonzero(~there), n,
                               declared=f'texture_coords="{sets}"', what=f"texcoord #{t + 1}")
                        continue
                    dims = buffer.get(f"@texture_coord_dimensions_{t}", "2")
                    width = _TEXCOORD_WIDTH.get(dims)
                    if width is None:           # colours, ubyte4: not checked here
                        continue
                    uvwx = np.ones((n, 4), bool)        # components no record has: missing
                    given = np.isnan(v[name].reshape(n, -1))
                    uvwx[:, :given.shape[1]] = given
                    for j, component in enumerate("uvwx"):
                        if j < width and uvwx[:, j].any():
                            report(missing, ptr, np.flatnonzero(uvwx[:, j]), n,
                                   declared=f'texture_coord_dimensions_{t}="{dims}"',
                                   what=f"texcoord #{t + 1} {component!r}")
                        elif j >= width and not uvwx[:, j].all():
                            report(undeclared, ptr, np.flatnonzero(~uvwx[:, j]), n,
                                   what=f"texcoord #{t + 1} {component!r}",
                                   declare=f'texture_coord_dimensions_{t}="{dims}"')
        return out, total


def _assignment_runs(data: dict):
    """(pointer, boneassignments dict, vertex count, what) of the mesh and each submesh."""
    shared = first(data, "boneassignments")
    if shared is not None:
        yield ("/boneassignments/0", shared, vertex_count(first(data, "sharedgeometry")),
               "the shared geometry's vertices")
    for i, sub in enumerate(submeshes(data)):
        own = first(sub, "boneassignments")
        if own is not None:
            yield (f"/submeshes/0/submesh/{i}/boneassignments/0", own, *bound_of(data, sub))


@dataclass(frozen=True)
class VertexAssignments:
    """A bone assignment's vertexindex lies below the vertex count of its geometry."""

    code: str

    def codes(self):
        return [Code(self.code, E, "{field} is {value}, not below {bound} ({what})",
                     "INDEX_RANGE", "vertexboneassignment/@vertexindex must name a vertex: of the "
                     "shared geometry for the mesh's assignments, of the submesh's geometry "
                     "for a submesh's.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        c = self.codes()[0]
        out, total = [], 0
        for ptr, ba, bound, what in _assignment_runs(doc.data):
            arr = records(ba, "vertexboneassignment")
            if arr is None or "vertexindex" not in arr.dtype.names:
                continue
            vi = arr["vertexindex"]
            bad = (vi < 0) | (vi >= bound)
            found, n = elementwise(c, _scope(doc.data, ptr, ba), "vertexboneassignment", arr,
                                    "vertexindex", vi, bad, locate, max(0, budget - len(out)),
                                    bound=bound, what=what)
            out, total = out + found, total + n
        return out, total


@dataclass(frozen=True)
class BoneWeights:
    """Per vertex: at most `limit` bone assignments, weights (absent = 1.0) summing to 1.
    Both warnings: Ogre's _rationaliseBoneAssignments keeps the 4 largest and normalises."""

    count_code: str
    sum_code: str
    limit: int = 4
    tolerance: float = 0.01

    def codes(self):
        return [Code(self.count_code, W, "vertex {vertex} has {value} bone assignments, over "
                     "{limit}", "SKIN_WEIGHTS", f"A vertex may blend at most {self.limit} bones "
                     "(Ogre drops the smallest weights and renormalises)."),
                Code(self.sum_code, W, "the weights of vertex {vertex} sum to {value:.6g}, not 1 "
                     "(tolerance {tolerance})", "SKIN_WEIGHTS",
                     "The weights of a vertex's assignments should sum to 1 (an absent weight "
                     "is 1.0); Ogre normalises them.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        cc, sc = self.codes()
        out, total = [], 0
        for ptr, ba, bound, _ in _assignment_runs(doc.data):
            arr = records(ba, "vertexboneassignment")
            if arr is None or not len(arr) or "vertexindex" not in arr.dtype.names:
                continue
            vi = arr["vertexindex"]
            w = arr["weight"] if "weight" in arr.dtype.names else np.ones(len(arr))
            w = np.where(np.isnan(w), 1.0, w)
            ok = (vi >= 0) & (vi < bound)          # the others are VertexAssignments' findings
            if not ok.any():
                continue
            counts = np.bincount(vi[ok], minlength=bound)
            sums = np.bincount(vi[ok], weights=w[ok], minlength=bound)
            firsts = np.zeros(len(arr), bool)
            _, at = np.unique(np.where(ok, vi, -1), return_index=True)
            firsts[at] = True
            firsts &= ok
            safe = np.where(ok, vi, 0)
            scope = _scope(doc.data, ptr, ba)
            per = counts[safe]
            found, n = elementwise(cc, scope, "vertexboneassignment", arr, "vertexindex", per,
                                    firsts & (per > self.limit), locate,
                                    max(0, budget - len(out)), limit=self.limit,
                                    per_element=lambda pos: {"vertex": int(vi[pos[0]])})
            out, total = out + found, total + n
            s = sums[safe]
            with np.errstate(invalid="ignore"):
                bad = firsts & ~(np.abs(s - 1) <= self.tolerance)
            found, n = elementwise(sc, scope, "vertexboneassignment", arr, "weight" if "weight"
                                    in arr.dtype.names else "vertexindex", s, bad, locate,
                                    max(0, budget - len(out)), tolerance=self.tolerance,
                                    per_element=lambda pos: {"vertex": int(vi[pos[0]])})
            out, total = out + found, total + n
        return out, total


@dataclass(frozen=True)
class PoseTargets:
    """Poses and animation tracks name a target that exists (the shared geometry, or a
    submesh by index); pose offsets name a vertex of it; keyframe poserefs name a pose, whose
    target is the track's."""

    target_code: str
    vertex_code: str
    ref_code: str

    def codes(self):
        return [Code(self.target_code, E, "{field}: {problem}", "LINKS",
                     "A pose's or track's target must exist: target='mesh' needs sharedgeometry, "
                     "target='submesh' an index below the number of submeshes."),
                Code(self.vertex_code, E, "{field} is {value}, not below {bound} (the target's "
                     "vertices)", "INDEX_RANGE", "poseoffset/@index must name a vertex of the "
                     "pose's target geometry."),
                Code(self.ref_code, E, "{field} is {value}: {problem}", "LINKS",
                     "poseref/@poseindex must name a pose (0-based, in file order) whose target "
                     "is the track's (DTD comment).")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        tc, vc, rc = self.codes()
        data = doc.data
        out, total = [], 0
        poses = items(first(data, "poses"), "pose")

        def target_of(d, ptr):
            nonlocal total
            target, index = d.get("@target"), number(d, "index", 0)
            count = target_count(data, target, index)
            if count is None and target in ("mesh", "submesh"):
                total += 1
                if len(out) < budget:
                    problem = ("the mesh has no sharedgeometry" if target == "mesh" else
                               f"submesh {index} does not exist (there are "
                               f"{len(submeshes(data))})")
                    out.append(tc(field=ptr[1:].replace("/", "."), problem=problem, path=ptr,
                                  offset=locate.element(ptr)))
            return count

        for p, pose in enumerate(poses):
            ptr = f"/poses/0/pose/{p}"
            count = target_of(pose, ptr)
            arr = records(pose, "poseoffset")
            if count is None or arr is None or "index" not in arr.dtype.names:
                continue
            idx = arr["index"]
            found, n = elementwise(vc, _scope(data, ptr, pose), "poseoffset", arr, "index", idx,
                                    (idx < 0) | (idx >= count), locate,
                                    max(0, budget - len(out)), bound=count)
            out, total = out + found, total + n
        for a, anim in enumerate(items(first(data, "animations"), "animation")):
            for t, track in enumerate(items(first(anim, "tracks"), "track")):
                ptr = f"/animations/0/animation/{a}/tracks/0/track/{t}"
                target_of(track, ptr)
                key = (track.get("@target"), number(track, "index", 0) if
                       track.get("@target") == "submesh" else 0)
                for k, kf in enumerate(items(first(track, "keyframes"), "keyframe")):
                    arr = records(kf, "poseref")
                    if arr is None or not len(arr) or "poseindex" not in arr.dtype.names:
                        continue
                    where = f"{ptr}/keyframes/0/keyframe/{k}"
                    pi = arr["poseindex"]
                    missing = (pi < 0) | (pi >= len(poses))
                    found, n = elementwise(rc, _scope(data, where, kf), "poseref", arr,
                                            "poseindex", pi, missing, locate,
                                            max(0, budget - len(out)),
                                            problem=f"no such pose (there are {len(poses)})")
                    out, total = out + found, total + n
                    targets = [(pz.get("@target"), number(pz, "index", 0)
                                if pz.get("@target") == "submesh" else 0) for pz in poses]
                    other = np.array([not missing[i] and targets[int(pi[i])] != key
                                      for i in range(len(pi))], bool)
                    found, n = elementwise(rc, _scope(data, where, kf), "poseref", arr,
                                            "poseindex", pi, other, locate,
                                            max(0, budget - len(out)),
                                            problem="the pose's target is not the track's")
                    out, total = out + found, total + n
        return out, total


def _time(value) -> float | None:
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


@dataclass(frozen=True)
class KeyframeOrder:
    """A mesh animation track's keyframe times never decrease."""

    code: str

    def codes(self):
        return [Code(self.code, W, "{field} is {value}, not at least the previous {previous}",
                     "ORDER", "A track's keyframe times must not decrease (Ogre looks keyframes "
                     "up by time, in order).")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        c = self.codes()[0]
        out, total = [], 0
        for a, anim in enumerate(items(first(doc.data, "animations"), "animation")):
            for t, track in enumerate(items(first(anim, "tracks"), "track")):
                previous = None
                for k, kf in enumerate(items(first(track, "keyframes"), "keyframe")):
                    now = _time(kf.get("@time"))
                    if now is None:
                        continue
                    if previous is not None and now < previous:
                        total += 1
                        ptr = f"/animations/0/animation/{a}/tracks/0/track/{t}/keyframes/0/" \
                              f"keyframe/{k}"
                        if len(out) < budget:
                            out.append(c(field=f"{ptr}/@time"[1:].replace("/", "."), value=now,
                                         previous=previous, path=f"{ptr}/@time",
                                         offset=locate.element(ptr)))
                    previous = now
        return out, total


def _walk(data, key):
    """Every (pointer, dict or array) under `key`, anywhere in the data."""
    stack = [("", data)]
    while stack:
        ptr, d = stack.pop()
        for k, v in d.items():
            if k.startswith(("@", "#")):
                continue
            if isinstance(v, list):
                for i, item in enumerate(v):
                    if isinstance(item, dict):
                        if k == key:
                            yield f"{ptr}/{k}/{i}", item
                        stack.append((f"{ptr}/{k}/{i}", item))
            elif isinstance(v, np.ndarray) and k == key:
                yield f"{ptr}/{k}", v


@dataclass(frozen=True)
class LinkBeside:
    """The file an element's attribute names (skeletonlink/@name) lies beside the document,
    as itself or with one of `suffixes` (OgreXMLConverter's x.skeleton.xml), where a
    companion may be read (runtime/companions.py: a LINK_* finding says why not). Checked
    only for a document read from a file. A file there in one of `format`'s other forms
    (Ogre's binary skeleton), with no readable one beside it, is `other_code`."""

    code: str
    element: str
    attr: str
    suffixes: tuple[str, ...] = ("",)
    format: str = ""
    other_code: str = ""

    def codes(self):
        missing = Code(self.code, W, "{element}/@{attr} names {value!r}, not found beside the "
                       "file (looked for {looked})", "LINKS",
                       f"{self.element}/@{self.attr} names a file that should be beside the "
                       "document (Ogre finds it through its resource paths, so this is a "
                       "warning).")
        if not self.other_code:
            return [missing]
        return [missing, Code(
            self.other_code, W, "{element}/@{attr} names {value!r}: {reason}; the scene is "
            "read without it", "LINKS",
            f"{self.element}/@{self.attr} names a file that is there only in a form modelgram "
            f"does not read (a binary {self.format} beside no XML one): the message names the "
            "OgreXMLConverter command that writes the XML form.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        if not doc.meta.get("source"):
            return [], 0
        c = self.codes()[0]
        out, total = [], 0
        for ptr, found in _walk(doc.data, self.element):
            names = [(ptr, found.get(f"@{self.attr}"))] if isinstance(found, dict) else \
                [(f"{ptr}/{i}", str(v)) for i, v in enumerate(found[self.attr])] \
                if self.attr in (found.dtype.names or ()) else []
            for where, name in names:
                if not isinstance(name, str) or not name:
                    continue
                tried = [name + s for s in self.suffixes]
                refused, other = _first_refusal(doc, tried, self.format)
                if refused is False:
                    continue
                total += 1
                if len(out) < budget:
                    at = dict(path=f"{where}/@{self.attr}", offset=locate.element(where))
                    if other and self.other_code:
                        out.append(self.codes()[1](element=self.element, attr=self.attr,
                                                   value=name, reason=other, **at))
                        continue
                    out.append(refused and refusal(refused, self.element, **at)
                               or c(element=self.element, attr=self.attr, value=name,
                                    looked=", ".join(tried), **at))
        return out, total


def _first_refusal(doc, names, format=""):
    """(False, "") when one of `names` is a companion `doc` may read as `format`; else the
    first refusal with a LINK_* reason (or None when none is there), and the message of the
    first one in another form of `format` ("" when none is)."""
    from modelgram.runtime import companions, registry
    forms = registry.get(format).other_forms if format else ()
    first, other = None, ""
    for name in names:
        try:
            path = companions.check(doc, name)
        except companions.Refused as refused:
            first = first or (refused if refused.code else None)
            continue
        form = next((f for f in forms if f.holds(_head(path))), None)
        if form is None:
            return False, ""
        other = other or registry.unread_message(registry.get(format), form, name)
    return first, other


def _head(path, size: int = 64) -> bytes:
    try:
        with open(path, "rb") as f:
            return f.read(size)
    except OSError:
        return b""


def materials_beside(path: Path, wanted: set[str] | None = None) -> tuple[set[str], list[str]]:
    """Material names the scripts a mesh can use define (beside it or in ../materials, read
    with the .material grammar; with `wanted`, at least those of them defined), and those
    scripts' names."""
    from modelgram.schemas.ogre.material_scene import library_near, script_paths
    return set(library_near(str(path), wanted)), [p.name for p in script_paths(path)]


@dataclass(frozen=True)
class SubmeshNames:
    """submeshnames name existing submeshes, each once and each with its own name: Ogre keeps a
    name -> index map, so a repeated name loses all but the last submesh of that name."""

    index_code: str
    duplicate_code: str

    def codes(self):
        return [Code(self.index_code, E, "submeshname {name!r} has index {value}: {problem}",
                     "INDEX_RANGE", "submeshname/@index must be the 0-based index of a submesh."),
                Code(self.duplicate_code, W, "{what} {value!r} is given twice (first at "
                     "submeshname {first}): Ogre keeps one of them", "LINKS",
                     "Submesh names and the submeshes they name should be unique.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        ic, dc = self.codes()
        n = len(submeshes(doc.data))
        out, total = [], 0
        names: dict = {}
        indices: dict = {}
        for k, entry in enumerate(items(first(doc.data, "submeshnames"), "submeshname")):
            ptr = f"/submeshnames/0/submeshname/{k}"
            index, name = number(entry, "index"), entry.get("@name")
            found = []
            if index is None or not 0 <= index < n:
                found.append(ic(name=name, value=entry.get("@index"), path=f"{ptr}/@index",
                                problem=f"there are {n} submeshes", offset=locate.element(ptr)))
            for what, key, seen in (("name", name, names), ("index", index, indices)):
                if key in seen:
                    found.append(dc(what=what, value=key, first=seen[key], path=ptr,
                                    offset=locate.element(ptr)))
                seen.setdefault(key, k)
            total += len(found)
            out += found[:max(0, budget - len(out))]
        return out, total


@dataclass(frozen=True)
class MaterialBeside:
    """A submesh's material is defined by a `.material` script beside the mesh (or in
    ../materials, Ogre's sample media layout)."""

    code: str

    def codes(self):
        return [Code(self.code, W, "material {value!r} {problem}", "LINKS",
                     "submesh/@material should be defined in a .material script beside the "
                     "mesh or in ../materials (Ogre looks in its resource groups, so this is a "
                     "warning).")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        source = doc.meta.get("source")
        if not source:
            return [], 0
        wanted = {sub.get("@material") for sub in submeshes(doc.data)}
        names, files = materials_beside(Path(source), {w for w in wanted if isinstance(w, str)})
        c = self.codes()[0]
        out, total = [], 0
        for i, sub in enumerate(submeshes(doc.data)):
            name = sub.get("@material")
            if not isinstance(name, str) or name in names:
                continue
            total += 1
            ptr = f"/submeshes/0/submesh/{i}"
            problem = (f"is not defined in {', '.join(files)}" if files else
                       "is not defined: no .material script beside the file")
            if len(out) < budget:
                out.append(c(value=name, problem=problem, path=f"{ptr}/@material",
                             offset=locate.element(ptr)))
        return out, total


# ---------------------------------------------------------------------------------------------
# skeleton

def _duplicates(values: np.ndarray, ignore=None) -> np.ndarray:
    """True for every occurrence of a value after its first."""
    out = np.zeros(len(values), bool)
    if not len(values):
        return out
    _, first_at = np.unique(values, return_index=True)
    out[:] = True
    out[first_at] = False
    if ignore is not None:
        out &= values != ignore
    return out


@dataclass(frozen=True)
class BoneHierarchy:
    """Bone names (and ids) are unique; boneparent names existing bones; a bone has one parent;
    following parents always reaches a root."""

    name_code: str
    id_code: str
    unknown_code: str
    parents_code: str
    cycle_code: str

    def codes(self):
        return [Code(self.name_code, E, "{field} is {value!r}, the name of an earlier bone",
                     "UNIQUE_ID", "Bone names must be unique: boneparent and tracks name bones."),
                Code(self.id_code, E, "{field} is {value}, the id of an earlier bone", "UNIQUE_ID",
                     "Bone ids (the handles a mesh's boneindex uses) must be unique."),
                Code(self.unknown_code, E, "{field} is {value!r}: no bone has that name", "LINKS",
                     "boneparent/@bone and @parent are bone names (not ids) of this skeleton."),
                Code(self.parents_code, E, "{field} is {value!r}, a bone given a parent before",
                     "LINKS", "A bone has at most one parent."),
                Code(self.cycle_code, E, "{field} is {value!r}: its parents never reach a root "
                     "(a cycle)", "LINKS", "The hierarchy must be a forest: following parents "
                     "from any bone ends at a root.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        nc, ic, uc, pc, cc = self.codes()
        data = doc.data
        out, total = [], 0

        def add(found_n):
            nonlocal out, total
            out, total = out + found_n[0], total + found_n[1]

        bones_d = first(data, "bones")
        bones = records(bones_d, "bone")
        names = np.array([], "U1")
        if bones is not None and len(bones):
            scope = _scope(data, "/bones/0", bones_d)
            if "name" in bones.dtype.names:
                names = bones["name"]
                add(elementwise(nc, scope, "bone", bones, "name", names, _duplicates(names),
                                 locate, max(0, budget - len(out))))
            if "id" in bones.dtype.names:
                ids = bones["id"]
                add(elementwise(ic, scope, "bone", bones, "id", ids,
                                 _duplicates(ids, ABSENT_INT), locate, max(0, budget - len(out))))
        hier_d = first(data, "bonehierarchy")
        links = records(hier_d, "boneparent")
        if links is None or not len(links) or not {"bone", "parent"} <= set(links.dtype.names):
            return out, total
        scope = _scope(data, "/bonehierarchy/0", hier_d)
        child, parent = links["bone"], links["parent"]
        for fname, values in (("bone", child), ("parent", parent)):
            add(elementwise(uc, scope, "boneparent", links, fname, values,
                             ~np.isin(values, names), locate, max(0, budget - len(out))))
        twice = _duplicates(child)
        add(elementwise(pc, scope, "boneparent", links, "bone", child, twice, locate,
                         max(0, budget - len(out))))
        # parent index per bone (first boneparent wins), then pointer doubling: a bone still
        # not at a root after n steps is in, or under, a cycle
        n = len(names)
        if not n:
            return out, total
        order = np.argsort(names, kind="stable")
        sorted_names = names[order]

        def index_of(values):
            pos = np.clip(np.searchsorted(sorted_names, values), 0, n - 1)
            return np.where(sorted_names[pos] == values, order[pos], -1)
        ci, pi = index_of(child), index_of(parent)
        up = np.full(n, -1)
        keep = (ci >= 0) & (pi >= 0) & ~twice
        up[ci[keep]] = pi[keep]
        reach, steps = up.copy(), 1
        while steps < n:
            reach = np.where(reach >= 0, reach[np.maximum(reach, 0)], -1)
            steps *= 2
        looped = keep & (reach[np.maximum(ci, 0)] >= 0)
        add(elementwise(cc, scope, "boneparent", links, "bone", child, looped, locate,
                         max(0, budget - len(out))))
        return out, total


@dataclass(frozen=True)
class TrackBones:
    """A skeleton animation track names an existing bone."""

    code: str

    def codes(self):
        return [Code(self.code, E, "{field} is {value!r}: no bone has that name", "LINKS",
                     "track/@bone names the bone the track animates.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        bones = records(first(doc.data, "bones"), "bone")
        names = set(bones["name"].tolist()) if bones is not None and \
            "name" in bones.dtype.names else set()
        c = self.codes()[0]
        out, total = [], 0
        for a, anim in enumerate(items(first(doc.data, "animations"), "animation")):
            for t, track in enumerate(items(first(anim, "tracks"), "track")):
                bone = track.get("@bone")
                if not isinstance(bone, str) or bone in names:
                    continue
                total += 1
                ptr = f"/animations/0/animation/{a}/tracks/0/track/{t}"
                if len(out) < budget:
                    out.append(c(field=f"{ptr}/@bone"[1:].replace("/", "."), value=bone,
                                 path=f"{ptr}/@bone", offset=locate.element(ptr)))
        return out, total


@dataclass(frozen=True)
class ScaleForms:
    """A scale is uniform (factor) or per axis (x y z), not both (DTD comment)."""

    code: str

    def codes(self):
        return [Code(self.code, W, "{field} has both factor and x y z", "STRUCTURE",
                     "<scale> is uniform (factor) or per axis (x, y, z), not both (DTD comment); "
                     "Ogre then uses factor.")]

    def findings(self, context):
        doc, locate, budget = context.doc, context.locate, context.budget
        c = self.codes()[0]
        out, total = [], 0
        runs = [("/bones/0", first(doc.data, "bones"), "bone")]
        runs += [(ptr, d, "keyframe") for ptr, d in _walk(doc.data, "keyframes")]
        for ptr, d, block in runs:
            arr = records(d, block)
            if arr is None or not {"scale", "scale_factor"} <= set(arr.dtype.names):
                continue
            both = ~np.isnan(arr["scale_factor"]) & ~np.isnan(arr["scale"]).all(axis=-1)
            found, n = elementwise(c, _scope(doc.data, ptr, d), block, arr, "scale_factor",
                                    arr["scale_factor"], both, locate, max(0, budget - len(out)))
            out, total = out + found, total + n
        return out, total
