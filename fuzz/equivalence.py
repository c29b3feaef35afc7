"""What must survive a tool's conversion between two formats, and whether it did.

`declare(reference, source, target, level)` reads the convert plan (runtime/convert.py) of
the reference scene (what our reader reads of the file the tool was given) into the target:
a feature the plan keeps is compared, one it converts or drops is not (and the declaration
says so). Levels, each including the one before:

    surface      the faces of non-zero area: their corner positions, polygons up to
                 triangulation (the same area and corners); meshes may be merged or split
    faces        every face kept, degenerate ones too, one-to-one up to re-indexing
                 (a face may start at another corner, but not turn round)
    attributes   per corner the UV sets, normals and colours the plan keeps
    full         the faces' materials (by name, or by texture for a format that names
                 none) with their diffuse colours and texture files, the skeleton (bone names, parents, bind positions) and skeletal
                 animation at the reference's keys

A reference whose file is z up (the Quake formats) matches a tool's output as it is or turned
to y up (`differences`). Geometry is compared pooled over the meshes, as faces of corner rows
(position, then the attributes), so a tool is free to re-index, reorder, merge and split meshes. Faces are paired
one to one: those equal to the bit first (each turned to start at its least corner sequence),
then those within tolerance, nearest first; polygons left over may match the triangles left
over (the same area and the same corners: the tool triangulated them its own way). Tolerances
(`Tolerances`) are relative to a value and absolute to the scene's extent, widened where the
target quantises (md2 packs each frame in 8 bits an axis, md3 stores 1/64 units).

`differences(reference, result, eq)` lists what differs: (aspect, message), the aspect naming
which part ("faces", "degenerate-faces", "uv", "normals", "colours", "materials",
"skeleton", "animation").
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from modelgram.runtime import registry
from modelgram.runtime.convert import DROP, ERROR, holds_of, plan as conversion_plan
from modelgram.runtime.scene import DEFAULT_MATERIAL

LEVELS = ("surface", "faces", "attributes", "full")
# quantising targets: (absolute step in units, or None; step relative to the extent)
QUANTA = {"md2": (None, 1 / 255), "md3": (1 / 64, 0.0), "md4": (None, 0.0), "mdr": (1 / 64, 0.0)}
# sources whose writer shows other readers another name than the one ours reads back:
# (module, function(name, fallback)). Our COLLADA writer makes each @name an xs:NCName and
# keeps the real name in an <extra> only our reader knows ("0" is written name="_0").
SHOWN_NAMES = {"collada": ("modelgram.schemas.collada.write", "ncname")}


def shown_name(source: str, name: str) -> str:
    """The name other readers see for `name` in a file our `source` writer made."""
    if source not in SHOWN_NAMES:
        return name
    import importlib
    module, function = SHOWN_NAMES[source]
    return getattr(importlib.import_module(module), function)(name, name or "_")


@dataclass
class Tolerances:
    position_rtol: float = 1e-5          # text writers print 6 or 7 significant digits
    position_atol: float = 0.0           # set from the extent and the target's quantum
    uv: float = 1e-5
    normal: float = 2e-3
    colour: float = 1 / 255 + 1e-5
    area: float = 0.0                    # a face of at most this area is degenerate


@dataclass
class Equivalence:
    level: str
    compared: list[str]
    not_compared: dict[str, str]         # feature -> why (the plan's line)
    tolerances: Tolerances = field(default_factory=Tolerances)
    uv_sets: int = 1
    plan: list[str] = field(default_factory=list)
    turned: str = ""                     # the up-axis turn the output matched under
    source: str = ""                     # the input's format (names its writer shows: SHOWN_NAMES)

    def to_dict(self) -> dict:
        return {"level": self.level, "compared": self.compared,
                "not_compared": self.not_compared, "tolerances": asdict(self.tolerances),
                "uv_sets": self.uv_sets, "plan": self.plan, "turned": self.turned}


class Undeclarable(Exception):
    """The plan refuses the conversion: the target cannot hold the scene."""


def _extent(scene) -> float:
    values = [np.abs(m.positions[np.isfinite(m.positions).all(axis=1)]).max()
              for m in scene.meshes if len(m.positions)]
    return float(max(values, default=0.0))


def declare(reference, source: str, target: str, level: str = "full", drawn=None) -> Equivalence:
    """The equivalence of a conversion of `reference` from `source` into `target`. `drawn`:
    the scene the input file was written from, where known: normals are compared only if
    each of its meshes had some (else readers, ours and the tool's, make them up, and
    differently on degenerate faces)."""
    if level not in LEVELS:
        raise ValueError(f"equivalence level {level!r}: one of {', '.join(LEVELS)}")
    spec = registry.get(target)
    holds = holds_of(spec)
    planned = conversion_plan(reference, holds, spec.id, source=source)
    if planned.errors:
        raise Undeclarable("; ".join(i.message for i in planned.errors))
    rank = LEVELS.index(level)
    wanted = ["geometry"]
    if rank >= 1:
        wanted.append("faces")
    if rank >= 2:
        wanted += ["uv_sets", "normals", "colours"]
    if rank >= 3:
        wanted += ["materials", "textures", "skeletons", "skeleton_animations"]
    not_compared = {}
    for item in planned.items:
        if item.action != "keep" and item.feature in wanted:
            partly = item.feature == "uv_sets" and item.action == DROP and holds.uv_sets
            if not partly and not (item.feature == "polygons"):
                not_compared[item.feature] = planned.line(item)
        if item.feature == "meshes" and item.action in (DROP, ERROR) and "holds one" in item.message:
            not_compared["geometry"] = planned.line(item)
    if drawn is not None and any(m.normals is None and m.num_faces for m in drawn.meshes):
        not_compared["normals"] = "meshes of the input without normals: readers make them up"
    stored = holds_of(registry.get(source)).normals
    if stored not in ("kept", "quantised"):
        not_compared.setdefault("normals", f"{source} stores normals {stored or 'not at all'}: "
                                           "readers make them up")
    if holds.normals != "kept":
        not_compared.setdefault("normals", f"{spec.id} stores normals {holds.normals or 'not at all'}")
    tol = Tolerances()
    step, relative = QUANTA.get(spec.id, (None, 0.0))
    extent = _extent(reference)
    tol.position_atol = max(1e-6 * extent, (step or 0.0) * 0.5 + relative * extent)
    tol.area = 1e-7 * extent * extent
    if "quantised" in (stored, holds.normals):   # codes decoded by two readers' tables
        tol.normal = 0.01
    uv_sets = min(max((len(m.texcoords) for m in reference.meshes), default=0),
                  holds.uv_sets if holds.uv_sets is not None else 99)
    compared = [f for f in wanted if f not in not_compared]
    return Equivalence(level, compared, not_compared, tol, uv_sets, planned.lines(), source=source)


# -- faces as rows ----------------------------------------------------------------------------

@dataclass
class Faces:
    """Pooled faces of one corner count: corners (m, k, d) of per-corner rows, the columns'
    tolerances (d,) absolute and relative, and which columns are attributes (not positions)."""

    size: int
    corners: np.ndarray
    atol: np.ndarray
    rtol: np.ndarray
    area: np.ndarray


def _file_name(path: str) -> str:
    return path.replace("\\", "/").rsplit("/", 1)[-1]


# properties by which a reader marks a material it made up (a surface without a shader)
MADE_UP = ("md3_no_shader",)


def material_key(material) -> str:
    """What identifies a material across a conversion: its name, or, for a material named
    after its texture (the formats that store a skin or shader path and no name: md2, md3),
    that texture's file name, which a tool may put under a name of its own. "" for none: no
    material, the default one, or one the reader made up."""
    if material is None or material.name == DEFAULT_MATERIAL or \
            any(material.properties.get(p) for p in MADE_UP):
        return ""
    paths = [t.path for t in material.textures]
    if paths and material.name in paths:
        return "texture:" + _file_name(material.name)
    return material.name


def _matching_key(material, known) -> str:
    """The material's key, or that of a texture it has where the reference knows that one."""
    key = material_key(material)
    if material is None or key in known:
        return key
    for t in material.textures:
        if "texture:" + _file_name(t.path) in known:
            return "texture:" + _file_name(t.path)
    return key


def _material_ids(reference, result) -> dict[str, int]:
    """An id for each material key of the reference; any other (a material the reference
    does not have, or none) is -1, so a face without a material may get one of the tool's
    own (assimp's DefaultMaterial, "$Material_0"), but not another of the reference's."""
    known = sorted({material_key(m) for m in reference.materials} - {""})
    return {k: i for i, k in enumerate(known)}


def _face_rows(scene, eq: Equivalence, columns: dict, ids: dict[str, int]) -> dict[int, Faces]:
    """Every face of the scene as corner rows of the compared columns, grouped by size."""
    tol = eq.tolerances
    groups: dict[int, list] = {}
    for mesh in scene.meshes:
        if not len(mesh.positions) or mesh.primitive not in ("triangles", "polygons", "lines", "points"):
            continue
        sizes, flat = mesh.corners()
        if not len(sizes):
            continue
        parts, atol, rtol = [mesh.positions[flat].astype(np.float64)], [tol.position_atol] * 3, [tol.position_rtol] * 3
        for k in range(columns.get("uv", 0)):
            uv = mesh.texcoords[k][flat, :2] if k < len(mesh.texcoords) else np.full((len(flat), 2), np.nan)
            parts.append(uv)
            atol += [tol.uv] * 2
            rtol += [0.0] * 2
        if columns.get("normals"):
            parts.append(mesh.normals[flat] if mesh.normals is not None and len(mesh.normals)
                         else np.full((len(flat), 3), np.nan))
            atol += [tol.normal] * 3
            rtol += [0.0] * 3
        if columns.get("colours"):
            parts.append(mesh.colors[0][flat, :3] if mesh.colors else np.full((len(flat), 3), np.nan))
            atol += [tol.colour] * 3
            rtol += [0.0] * 3
        if columns.get("materials"):
            key = _matching_key(scene.material_of(mesh), ids)
            parts.append(np.full((len(flat), 1), ids.get(key, -1)))
            atol.append(0.0)
            rtol.append(0.0)
        rows = np.concatenate(parts, axis=1)
        starts = np.cumsum(sizes) - sizes
        for size in np.unique(sizes).tolist():
            which = np.flatnonzero(sizes == size)
            at = starts[which][:, None] + np.arange(size)
            corners = rows[at]
            groups.setdefault(size, []).append((corners, np.array(atol), np.array(rtol)))
    out = {}
    for size, items in groups.items():
        corners = np.concatenate([c for c, _, _ in items])
        out[size] = Faces(size, corners, items[0][1], items[0][2], _areas(corners))
    return out


def _areas(corners: np.ndarray) -> np.ndarray:
    if corners.shape[1] < 3:
        return np.zeros(len(corners))
    p = corners[:, :, :3]
    with np.errstate(all="ignore"):
        cross = np.cross(p[:, 1:-1] - p[:, :1], p[:, 2:] - p[:, :1]).sum(axis=1)
        return 0.5 * np.linalg.norm(cross, axis=1)


def _keys(values: np.ndarray, atol: np.ndarray, rtol: np.ndarray) -> np.ndarray:
    """Values snapped to their tolerance (a grid; neighbours across a grid line are caught by
    the exact comparison afterwards): absolute steps, or significant bits where relative."""
    v = np.nan_to_num(values.astype(np.float64), nan=1e300)
    with np.errstate(all="ignore"):
        step = np.where(atol > 0, atol * 2, 1.0)
        snapped = np.where(atol > 0, np.round(v / step), v)
        bits = np.where(rtol > 0, np.floor(-np.log2(np.where(rtol > 0, rtol, 1))), 52)
        mantissa, exponent = np.frexp(snapped)
        kept = np.ldexp(np.round(np.ldexp(mantissa, bits.astype(int))), exponent - bits.astype(int))
    small = (np.abs(v) <= atol) & (atol > 0)
    return np.where(small, 0.0, np.where(rtol > 0, kept, snapped))


def _rotated(corners: np.ndarray, atol, rtol) -> np.ndarray:
    """Each face turned to start where its corner sequence is least (lexicographically, by
    snapped positions), the corners' order kept: the same face written from another corner
    comes out the same, ties between equal corners included."""
    m, k, _ = corners.shape
    if k < 2 or not m:
        return corners
    keys = _keys(corners[:, :, :3], atol[:3], rtol[:3])                  # (m, k, 3)
    turns = (np.arange(k)[:, None] + np.arange(k)[None, :]) % k          # turn t, corner i
    sequences = keys[:, turns, :].reshape(m, k, k * 3)                   # (m, turn, values)
    mask = np.ones((m, k), bool)
    for c in range(k * 3):
        col = np.where(mask, sequences[:, :, c], np.inf)
        mask &= col == col.min(axis=1, keepdims=True)
    start = mask.argmax(axis=1)
    return np.take_along_axis(corners, turns[start][:, :, None], axis=1)


def _flat(corners: np.ndarray) -> np.ndarray:
    """(m, k, d) corner rows -> (m, k * d) face rows (m may be 0)."""
    return corners.reshape(corners.shape[0], corners.shape[1] * corners.shape[2])


def _distance(a: np.ndarray, b: np.ndarray, atol, rtol) -> np.ndarray:
    """(len(a), len(b)): how far each pair of rows is apart in units of the tolerance, the
    worst column's (at most 1: they agree; NaN = NaN)."""
    with np.errstate(all="ignore"):
        diff = np.abs(a[:, None, :] - b[None, :, :])
        bound = 2 * atol + 2 * rtol * np.maximum(np.abs(a[:, None, :]), np.abs(b[None, :, :]))
        far = np.where(diff == 0, 0.0, diff / np.where(bound > 0, bound, np.inf))
        far = np.where(np.isnan(a[:, None, :]) & np.isnan(b[None, :, :]), 0.0, far)
        far = np.where(np.isnan(far), np.inf, far)
    return far.max(axis=2)


def unmatched(a: np.ndarray, b: np.ndarray, atol, rtol, rotations: int = 1):
    """Rows of `a` and of `b` left over once equal rows are paired one to one: an exact pass
    on snapped keys, then the rest pairwise within tolerance (each rotation of b's faces of
    `rotations` corners). Returns (indices into a, indices into b)."""
    n = len(a)
    if not n or not len(b):
        return np.arange(n), np.arange(len(b))
    # equal rows first, so that rows merely within tolerance of several others (features
    # smaller than the tolerance) do not take another's partner
    same_a, same_b = _paired(np.nan_to_num(a, nan=1e300), np.nan_to_num(b, nan=1e300))
    snap_a, snap_b = _paired(_keys(a[same_a], atol, rtol), _keys(b[same_b], atol, rtol))
    left_a, left_b = same_a[snap_a], same_b[snap_b]
    if not len(left_a) or not len(left_b) or len(left_a) * len(left_b) > 4_000_000:
        return left_a, left_b
    width = a.shape[1] // rotations
    far = np.full((len(left_a), len(left_b)), np.inf)
    for r in range(rotations):
        turned = np.roll(b[left_b].reshape(len(left_b), rotations, width), r, axis=1).reshape(len(left_b), -1)
        far = np.minimum(far, _distance(a[left_a], turned, atol, rtol))
    used_a, used_b = np.zeros(len(left_a), bool), np.zeros(len(left_b), bool)
    rows, cols = np.nonzero(far <= 1)
    for k in np.argsort(far[rows, cols], kind="stable"):   # nearest pairs first, greedy
        i, j = rows[k], cols[k]
        if not used_a[i] and not used_b[j]:
            used_a[i], used_b[j] = True, True
    return left_a[~used_a], left_b[~used_b]


def _paired(ka: np.ndarray, kb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the rows of ka and of kb left once equal rows are paired one to one."""
    if not len(ka) or not len(kb):
        return np.arange(len(ka)), np.arange(len(kb))
    n = len(ka)
    _, inverse = np.unique(np.concatenate([ka, kb]), axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    groups = inverse.max() + 1
    return (_surplus(inverse[:n], np.bincount(inverse[n:], minlength=groups)),
            _surplus(inverse[n:], np.bincount(inverse[:n], minlength=groups)))


def _surplus(groups: np.ndarray, other_counts: np.ndarray) -> np.ndarray:
    """Indices of rows whose group has more rows here than the other side has."""
    order = np.argsort(groups, kind="stable")
    sorted_groups = groups[order]
    first = np.searchsorted(sorted_groups, sorted_groups, side="left")
    rank = np.arange(len(groups)) - first
    return np.sort(order[rank >= other_counts[sorted_groups]])


# -- comparison -------------------------------------------------------------------------------

def differences(reference, result, eq: Equivalence) -> list[tuple[str, str]]:
    """What differs; a reference whose file says another up axis than y (Quake's z) may also
    come through turned to y up, as many tools turn it: the turned reference is tried too,
    and the closer of the two kept (`eq.turned` says which)."""
    found = _differences(reference, result, eq)
    up = reference.metadata.get("up_axis")
    if found and up in ("x", "z"):
        from modelgram.runtime.scene.steps import reframe
        turned = _differences(reframe(reference, f"{up}:y")[0], result, eq)
        if _weight(turned) <= _weight(found):       # a tie: most tools turn it
            eq.turned = f"{up}:y"
            return turned
    return found


def _weight(found) -> tuple[int, int, int]:
    """Faces that differ in place count first, then the corners' attributes (which turn
    with the axes), then the rest."""
    return (sum(a in ("faces", "degenerate-faces") for a, _ in found),
            sum(a in ("uv", "normals", "colours") for a, _ in found), len(found))


def _differences(reference, result, eq: Equivalence) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    if "geometry" in eq.compared:
        out += _geometry(reference, result, eq)
    if "materials" in eq.compared:
        out += _materials(reference, result, eq)
    if "skeletons" in eq.compared and reference.skeletons:
        out += _skeleton(reference, result, eq)
    if "skeleton_animations" in eq.compared:
        out += _animation(reference, result, eq)
    return out


def _geometry(reference, result, eq: Equivalence) -> list[tuple[str, str]]:
    columns = {"uv": eq.uv_sets if "uv_sets" in eq.compared else 0,
               "normals": "normals" in eq.compared and any(
                   m.normals is not None and len(m.normals) for m in reference.meshes),
               "colours": "colours" in eq.compared and any(m.colors for m in reference.meshes),
               "materials": "materials" in eq.compared}
    ids = _material_ids(reference, result)
    shown = dict(ids)                    # the result may know a material by its shown name
    for key, i in ids.items():
        if not key.startswith("texture:"):
            shown.setdefault(shown_name(eq.source, key), i)
    ref, res = _face_rows(reference, eq, columns, ids), _face_rows(result, eq, columns, shown)
    strict = "faces" in eq.compared
    out = []
    left_ref, left_res = {}, {}
    for size in sorted(set(ref) | set(res)):
        a, b = ref.get(size), res.get(size)
        if a is not None and not strict:
            a = _nonzero(a, eq.tolerances.area)
        if b is not None and not strict:
            b = _nonzero(b, eq.tolerances.area)
        if a is None or b is None:
            left_ref[size], left_res[size] = a, b
            continue
        # faces equal to the bit first (turned to their least corner exactly), then the
        # rest within tolerance
        exact = np.zeros_like(a.atol)
        ea = _flat(_rotated(a.corners, exact, exact))
        eb = _flat(_rotated(b.corners, exact, exact))
        ja, jb = _paired(np.nan_to_num(ea, nan=1e300), np.nan_to_num(eb, nan=1e300))
        a, b = _subset(a, ja), _subset(b, jb)
        if not len(a.corners) or not len(b.corners):
            left_ref[size], left_res[size] = a, b
            continue
        ra = _flat(_rotated(a.corners, a.atol, a.rtol))
        rb = _flat(_rotated(b.corners, b.atol, b.rtol))
        ia, ib = unmatched(ra, rb, np.tile(a.atol, size), np.tile(a.rtol, size), rotations=size)
        left_ref[size] = _subset(a, ia)
        left_res[size] = _subset(b, ib)
    # polygons the tool triangulated: the same area and the same corners
    polys = [f for s, f in left_ref.items() if s > 3 and f is not None and len(f.corners)]
    tris = left_res.get(3)
    if polys and tris is not None and len(tris.corners):
        area = sum(float(f.area.sum()) for f in polys)
        same_area = np.isclose(area, float(tris.area.sum()), rtol=1e-4,
                               atol=eq.tolerances.position_atol * 10)
        # a polygon off its plane has no one area: each diagonal gives its own; then the
        # triangles must be as many as a triangulation makes (k - 2 a k-gon)
        bent = all(_bent(f, eq.tolerances).all() for f in polys) and \
            len(tris.corners) == sum(len(f.corners) * (f.size - 2) for f in polys)
        if same_area or bent:
            corners_ref = np.unique(np.concatenate([f.corners.reshape(-1, f.corners.shape[2]) for f in polys]), axis=0)
            corners_res = np.unique(tris.corners.reshape(-1, tris.corners.shape[2]), axis=0)
            ia, ib = unmatched(corners_ref, corners_res, tris.atol, tris.rtol)
            if not len(ia) and not len(ib):
                for s in [s for s in left_ref if s > 3]:
                    left_ref[s] = None
                left_res[3] = None
    for size in sorted(set(left_ref) | set(left_res)):
        a, b = left_ref.get(size), left_res.get(size)
        lost = 0 if a is None else len(a.corners)
        extra = 0 if b is None else len(b.corners)
        if not lost and not extra:
            continue
        out.append((not lost, _classify(size, a, b, lost, extra, columns, eq.tolerances.area)))
    return [found for _, found in sorted(out, key=lambda x: x[0])]   # faces lost first


def _bent(f: Faces, tol: Tolerances) -> np.ndarray:
    """Per polygon: whether a corner lies off the plane of its Newell normal by more than
    the position tolerance (a non-planar polygon, whose area depends on its triangulation)."""
    p = f.corners[:, :, :3].astype(np.float64)
    normal = np.cross(p, np.roll(p, -1, axis=1)).sum(axis=1)
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.divide(normal, length, out=np.zeros_like(normal), where=length > 0)
    off = np.abs(np.einsum("mkd,md->mk", p - p.mean(axis=1, keepdims=True), normal)).max(axis=1)
    scale = np.abs(p).max(axis=(1, 2))
    return off > 10 * (tol.position_atol + tol.position_rtol * scale)


def _classify(size, a, b, lost, extra, columns, area) -> tuple[str, str]:
    word = {1: "point", 2: "line", 3: "triangle"}.get(size, f"{size}-gon")
    if a is not None and lost and b is not None and extra:
        aspect = _which_attribute(a, b, columns)
        if aspect:
            return aspect, (f"{lost} {word}(s) whose corners' positions came through but not "
                            f"their {aspect}: first reference corners {_show(a.corners[0])}, "
                            f"a tool face {_show(b.corners[0])}")
    degenerate = a is not None and lost and bool((a.area <= area).all()) and size >= 3
    aspect = "degenerate-faces" if degenerate else "faces"
    parts = []
    if lost:
        parts.append(f"{lost} {word}(s) of the input missing from the tool's output "
                     f"(first: {_show(a.corners[0])})")
    if extra:
        parts.append(f"{extra} {word}(s) in the output not in the input (first: {_show(b.corners[0])})")
    return aspect, "; ".join(parts)


def _which_attribute(a: Faces, b: Faces, columns) -> str | None:
    """The attribute that differs, where the same faces match on positions alone."""
    pa = _flat(_rotated(a.corners, a.atol, a.rtol)[:, :, :3])
    pb = _flat(_rotated(b.corners, b.atol, b.rtol)[:, :, :3])
    ia, ib = unmatched(pa, pb, np.tile(a.atol[:3], a.size), np.tile(a.rtol[:3], a.size), a.size)
    if len(ia) or len(ib):
        return None                             # faces differ in place: a faces difference
    at = 3
    for name, width in (("uv", 2 * columns["uv"]), ("normals", 3 * bool(columns["normals"])),
                        ("colours", 3 * bool(columns["colours"])),
                        ("materials", 1 * bool(columns["materials"]))):
        if not width:
            continue
        cols = list(range(3)) + list(range(at, at + width))
        ra = _flat(_rotated(a.corners, a.atol, a.rtol)[:, :, cols])
        rb = _flat(_rotated(b.corners, b.atol, b.rtol)[:, :, cols])
        ia, _ = unmatched(ra, rb, np.tile(a.atol[cols], a.size), np.tile(a.rtol[cols], a.size), a.size)
        if len(ia):
            return name
        at += width
    return "faces"


def _show(corners: np.ndarray) -> str:
    return "[" + ", ".join("(" + ", ".join(f"{v:.6g}" for v in c[:3]) + ")" for c in corners) + "]"


def _nonzero(f: Faces, area: float) -> Faces:
    keep = f.area > area if f.size >= 3 else np.ones(len(f.corners), bool)
    return _subset(f, np.flatnonzero(keep))


def _subset(f: Faces, index) -> Faces:
    return Faces(f.size, f.corners[index], f.atol, f.rtol, f.area[index])


def _materials(reference, result, eq) -> list[tuple[str, str]]:
    used = {id(m) for m in (reference.material_of(x) for x in reference.meshes
                            if len(x.positions) and x.num_faces) if m is not None}
    known = {material_key(m) for m in reference.materials}
    theirs = {_matching_key(m, known): m for m in result.materials}
    out = []
    for m in reference.materials:
        if id(m) not in used or not material_key(m):
            continue
        other = theirs.get(material_key(m))
        if other is None and material_key(m) == m.name:
            other = theirs.get(shown_name(eq.source, m.name))
        if other is None:
            out.append(("materials", f"material {m.name!r} missing from the output "
                                     f"(it has {sorted(theirs)[:5]})"))
            continue
        textured = bool({_file_name(t.path) for t in m.textures if t.semantic == "diffuse"}
                        & {_file_name(t.path) for t in other.textures if t.semantic == "diffuse"})
        # a diffuse colour may give way to the diffuse texture (COLLADA's common profile
        # holds one or the other)
        if m.diffuse is not None and not (textured and other.diffuse is None) and (
                other.diffuse is None or not np.allclose(
                m.diffuse[:3], other.diffuse[:3], atol=eq.tolerances.colour)):
            out.append(("materials", f"material {m.name!r}: diffuse {m.diffuse[:3]} became "
                                     f"{None if other.diffuse is None else tuple(other.diffuse[:3])}"))
        if "textures" in eq.compared:
            mine = sorted(_file_name(t.path) for t in m.textures)
            got = {_file_name(t.path) for t in other.textures}
            if not set(mine) <= got:
                out.append(("materials", f"material {m.name!r}: textures {mine} became {sorted(got)}"))
    return out


def _bones(scene):
    return {b.name: (b, scene.skeletons[0].bones[b.parent].name if b.parent >= 0 else None)
            for b in (scene.skeletons[0].bones if scene.skeletons else [])}


def _skeleton(reference, result, eq) -> list[tuple[str, str]]:
    mine, theirs = _bones(reference), _bones(result)
    if eq.source in SHOWN_NAMES and set(mine) - set(theirs):      # the names others saw
        shown = {name: shown_name(eq.source, name) for name in mine}
        mine = {shown[n]: (b, None if p is None else shown[p]) for n, (b, p) in mine.items()}
    out = []
    if set(mine) - set(theirs):
        out.append(("skeleton", f"bones missing: {sorted(set(mine) - set(theirs))[:5]}"))
    for name, (bone, parent) in mine.items():
        if name not in theirs:
            continue
        other, other_parent = theirs[name]
        if parent != other_parent:
            out.append(("skeleton", f"bone {name!r}: parent {parent!r} became {other_parent!r}"))
        elif not np.allclose(bone.bind_matrix[:3, 3], other.bind_matrix[:3, 3],
                             rtol=1e-4, atol=max(eq.tolerances.position_atol, 1e-5)):
            out.append(("skeleton", f"bone {name!r}: bind position {bone.bind_matrix[:3, 3]} "
                                    f"became {other.bind_matrix[:3, 3]}"))
    return out


def _animation(reference, result, eq) -> list[tuple[str, str]]:
    mine = [a for a in reference.animations if any(getattr(c, "target", "") == "bone" for c in a.channels)]
    theirs = {a.name: a for a in result.animations}
    out = []
    names = [b.name for b in result.skeletons[0].bones] if result.skeletons else []
    for i, anim in enumerate(mine):
        other = theirs.get(anim.name) or (result.animations[i] if i < len(result.animations) else None)
        if other is None:
            out.append(("animation", f"animation {anim.name!r} missing"))
            continue
        by_bone = {names[c.index]: c for c in other.channels
                   if getattr(c, "target", "") == "bone" and c.index < len(names)}
        for c in anim.channels:
            if getattr(c, "target", "") != "bone":
                continue
            bone = reference.skeletons[c.skeleton].bones[c.index].name
            o = by_bone.get(bone)
            if o is None:
                out.append(("animation", f"animation {anim.name!r}: bone {bone!r} has no channel"))
                continue
            for what in ("translations", "rotations"):
                keys, got = getattr(c, what), getattr(o, what)
                if keys is None or got is None or not len(o.times):
                    continue
                sampled = np.stack([np.interp(c.times, o.times, got[:, j]) for j in range(got.shape[1])], axis=1)
                if what == "rotations":
                    bad = np.abs((sampled * keys).sum(axis=1)) < 1 - 1e-3
                else:
                    bad = ~np.isclose(sampled, keys, rtol=1e-4, atol=1e-4).all(axis=1)
                if bad.any():
                    k = int(np.argmax(bad))
                    out.append(("animation", f"animation {anim.name!r}, bone {bone!r}: {what[:-1]} "
                                             f"at {c.times[k]:.4g} s is {sampled[k]}, the input's "
                                             f"key {keys[k]}"))
                    break
    return out
