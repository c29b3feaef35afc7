"""Steps a user asks of a conversion (`convert --apply STEP,...`, `--up`, `--scale`): each
takes a scene and gives a new one, with the line the plan says of what it did. Built on the
shared tools (topology, transforms); nothing here names a format."""

from __future__ import annotations

import dataclasses

import numpy as np

from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.scene import Mesh, MorphChannel, MorphTarget, Scene, Skin
from modelgram.runtime.scene.conditioners import triangulated
from modelgram.runtime.scene.topology import flip_v, tangents, vertex_normals
from modelgram.runtime.scene.transforms import axis_conversion, quaternions_from_matrices

Step = tuple[str, str]          # (the plan's feature, what the step did)


def _plural(n: int, word: str, words: str | None = None) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {words or word + 's'}"


def _triangles(mesh: Mesh) -> np.ndarray:
    """(m, 3) triangles of a mesh (a polygon mesh's triangulation), for computing on it."""
    if mesh.primitive == "polygons":
        return np.asarray(triangulated(mesh).faces, np.int64)
    return np.asarray(mesh.faces, np.int64).reshape(-1, 3) if mesh.primitive == "triangles" \
        else np.zeros((0, 3), np.int64)


# -- per-mesh steps ------------------------------------------------------------------------------

def triangulate(scene: Scene) -> tuple[Scene, Step | None]:
    polygons = [i for i, m in enumerate(scene.meshes) if m.primitive == "polygons"]
    if not polygons:
        return scene, None
    faces = sum(int((scene.meshes[i].corners()[0] > 3).sum()) for i in polygons)
    meshes = [triangulated(m) if m.primitive == "polygons" else m for m in scene.meshes]
    return dataclasses.replace(scene, meshes=meshes), \
        ("polygons", f"triangulate: {_plural(faces, 'polygon')} of more than 3 corners in "
                     f"{_plural(len(polygons), 'mesh', 'meshes')} made triangles")


def _vertex_rows(mesh: Mesh) -> np.ndarray:
    """One byte row a vertex: every per-vertex array (frames, skin and custom attributes
    included), so equal rows are vertices nothing tells apart."""
    n = mesh.num_vertices
    columns = [mesh.positions, mesh.normals, mesh.tangents, mesh.bitangents, *mesh.texcoords,
               *mesh.colors, *(t.positions for t in mesh.morph_targets),
               *(t.normals for t in mesh.morph_targets),
               *(a for a in mesh.attributes.values() if len(a) == n)]
    if mesh.skin is not None:
        columns += [np.asarray(mesh.skin.joints).reshape(n, -1).astype(np.float64),
                    np.asarray(mesh.skin.weights).reshape(n, -1)]
    parts = [np.ascontiguousarray(np.asarray(c).reshape(n, -1)).view(np.uint8).reshape(n, -1)
             for c in columns if c is not None]
    rows = np.ascontiguousarray(np.concatenate(parts, axis=1))
    return rows.view(np.dtype((np.void, rows.shape[1]))).reshape(-1)


def weld_mesh(mesh: Mesh) -> Mesh:
    """The mesh with vertices equal in every attribute made one, in order of first use; its
    faces renumbered (faces left as they are, none dropped)."""
    n = mesh.num_vertices
    if n < 2:
        return mesh
    _, first, inverse = np.unique(_vertex_rows(mesh), return_index=True, return_inverse=True)
    if len(first) == n:
        return mesh
    order = np.argsort(first)                     # keep the vertices' own order
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    keep, new = first[order], rank[inverse.reshape(-1)]

    def take(a):
        return None if a is None else np.asarray(a)[keep]

    skin = None if mesh.skin is None else Skin(
        np.asarray(mesh.skin.joints).reshape(n, -1)[keep],
        np.asarray(mesh.skin.weights).reshape(n, -1)[keep], mesh.skin.skeleton)
    return dataclasses.replace(
        mesh, positions=take(mesh.positions), faces=new[np.asarray(mesh.faces)].astype(np.int32),
        normals=take(mesh.normals), tangents=take(mesh.tangents),
        bitangents=take(mesh.bitangents), texcoords=[take(t) for t in mesh.texcoords],
        colors=[take(c) for c in mesh.colors],
        attributes={k: take(a) if len(a) == n else a for k, a in mesh.attributes.items()},
        morph_targets=[MorphTarget(t.name, take(t.positions), take(t.normals), t.relative)
                       for t in mesh.morph_targets], skin=skin)


def weld(scene: Scene) -> tuple[Scene, Step | None]:
    meshes = [weld_mesh(m) for m in scene.meshes]
    before = sum(m.num_vertices for m in scene.meshes)
    after = sum(m.num_vertices for m in meshes)
    if after == before:
        return scene, None
    return dataclasses.replace(scene, meshes=meshes), \
        ("meshes", f"weld: {before} vertices made {after} (equal in every attribute)")


def normals(scene: Scene) -> tuple[Scene, Step | None]:
    """Area-weighted vertex normals of every triangle and polygon mesh, and of each of its
    absolute frames (a pose's offsets get none)."""
    meshes, done = [], 0
    for m in scene.meshes:
        faces = _triangles(m)
        if not len(faces):
            meshes.append(m)
            continue
        frames = [t for t in m.morph_targets if not t.relative]
        stack = vertex_normals(np.stack([m.positions, *(t.positions for t in frames)]), faces)
        it = iter(stack[1:])
        meshes.append(dataclasses.replace(m, normals=stack[0], morph_targets=[
            t if t.relative else MorphTarget(t.name, t.positions, next(it), t.relative)
            for t in m.morph_targets]))
        done += 1
    if not done:
        return scene, None
    return dataclasses.replace(scene, meshes=meshes), \
        ("normals", f"normals: computed for {_plural(done, 'mesh', 'meshes')} (area-weighted, "
                    "their frames' too)")


def tangent_frames(scene: Scene) -> tuple[Scene, Step | None]:
    """MikkTSpace-style tangents (topology.tangents) of every mesh with UVs; normals are
    computed first where a mesh has none."""
    meshes, done = [], 0
    for m in scene.meshes:
        faces = _triangles(m)
        if not len(faces) or not m.texcoords:
            meshes.append(m)
            continue
        n = m.normals if m.normals is not None else vertex_normals(m.positions, faces)
        meshes.append(dataclasses.replace(m, normals=n, bitangents=None,
                                          tangents=tangents(m.positions, m.texcoords[0], faces, n)))
        done += 1
    if not done:
        return scene, None
    return dataclasses.replace(scene, meshes=meshes), \
        ("tangents", f"tangents: computed for {_plural(done, 'mesh', 'meshes')} from UV set 0")


def flip_vs(scene: Scene) -> tuple[Scene, Step | None]:
    sets = sum(len(m.texcoords) for m in scene.meshes)
    if not sets:
        return scene, None
    meshes = [dataclasses.replace(m, texcoords=[flip_v(t) for t in m.texcoords])
              for m in scene.meshes]
    return dataclasses.replace(scene, meshes=meshes), \
        ("uv_sets", f"flip-v: {_plural(sets, 'UV set')} turned upside down (v -> 1 - v)")


STEPS = {"triangulate": triangulate, "weld": weld, "normals": normals,
         "tangents": tangent_frames, "flip-v": flip_vs}


# -- axes and scale ------------------------------------------------------------------------------

def reframe(scene: Scene, up: str | None = None, scale: float | None = None) -> tuple[Scene, list[Step]]:
    """The scene turned so that `up` ("x", "y", "z", or "FROM:TO") is up, and its lengths
    times `scale`. The source's up is `metadata["up_axis"]` where the file says, else y (the
    common convention of files that do not). Meshes, frames, bind poses, node transforms and
    every keyframe go along: each transform L becomes M L M^-1 (M the turn times the scale),
    so rotations stay rotations; a camera or light node becomes M L, so it still looks at
    what it looked at, and its children L M^-1."""
    steps: list[Step] = []
    if scale is not None and not (np.isfinite(scale) and scale > 0):
        raise ModelgramError(f"--scale {scale}: a scale must be a positive number (a negative "
                             "one would mirror the model and turn its faces inside out)")
    turn = np.eye(3)
    if up:
        source, _, target = up.rpartition(":")
        said = scene.metadata.get("up_axis")
        source = source or said or "y"
        for axis in (source, target):
            if axis not in ("x", "y", "z"):
                raise ModelgramError(f"--up {up}: an axis is x, y or z")
        turn = axis_conversion(source, target)[:3, :3]
        if source != target:
            steps.append(("node_transforms", f"up axis: {source} -> {target}"
                          + ("" if said or ":" in up else
                             " (the file does not say its up axis: y assumed; --up FROM:TO)")
                          + ", meshes, bind poses, nodes and keyframes turned"))
    s = 1.0 if scale is None else float(scale)
    if s != 1.0:
        steps.append(("node_transforms", f"scale: every length times {s:g}"))
    if not steps:
        return scene, steps
    scene = _reframed(scene, turn, s)
    if up:
        scene.metadata["up_axis"] = up.rpartition(":")[2]
    return scene, steps


def _reframed(scene: Scene, turn: np.ndarray, s: float) -> Scene:
    linear = turn * s
    m4 = np.eye(4)
    m4[:3, :3] = linear
    inv4 = np.linalg.inv(m4)
    q_turn = quaternions_from_matrices(turn)

    def points(p):
        return None if p is None else (np.asarray(p, np.float64) @ linear.T).astype(np.float32)

    def directions(v):
        if v is None:
            return None
        v = np.asarray(v)
        out = v.astype(np.float64).copy()
        out[:, :3] = v[:, :3] @ turn.T             # a tangent's w (handedness) stays
        return out.astype(v.dtype)

    meshes = [dataclasses.replace(
        m, positions=points(m.positions), normals=directions(m.normals),
        tangents=directions(m.tangents), bitangents=directions(m.bitangents),
        morph_targets=[MorphTarget(t.name, points(t.positions), directions(t.normals), t.relative)
                       for t in m.morph_targets]) for m in scene.meshes]
    skeletons = [dataclasses.replace(sk, bones=[
        dataclasses.replace(b, bind_matrix=m4 @ np.asarray(b.bind_matrix, np.float64) @ inv4)
        for b in sk.bones]) for sk in scene.skeletons]
    # per node: (left, right) = (M, M^-1) by default; a camera or light keeps its own axes
    seeing = [n.camera is not None or n.light is not None for n in scene.nodes]
    sides = []
    for i, n in enumerate(scene.nodes):
        parent_sees = 0 <= n.parent < len(seeing) and seeing[n.parent]
        sides.append((not parent_sees, not seeing[i]))   # (M on the left, M^-1 on the right)
    nodes = [dataclasses.replace(n, transform=(m4 if left else np.eye(4))
                                 @ np.asarray(n.transform, np.float64)
                                 @ (inv4 if right else np.eye(4)))
             for n, (left, right) in zip(scene.nodes, sides)]

    def channel(c):
        if isinstance(c, MorphChannel):
            return c
        left, right = sides[c.index] if c.target == "node" and 0 <= c.index < len(sides) \
            else (True, True)
        t = c.translations
        if t is not None and left:
            t = np.asarray(t, np.float64) @ linear.T
        r = c.rotations
        if r is not None:
            r = np.asarray(r, np.float64)
            if left:
                r = _quat_mul(q_turn, r)
            if right:
                r = _quat_mul(r, q_turn * [-1, -1, -1, 1])
        sc = c.scales
        if sc is None and left != right and s != 1.0:    # M L or L M^-1 carries the scale
            sc = np.ones((len(c.times), 3))
        if sc is not None:
            sc = np.asarray(sc, np.float64)
            if left and right:
                sc = sc @ (turn ** 2).T           # the turn permutes the scaled axes
            elif left:
                sc = sc * s
            elif right:
                sc = (sc @ (turn ** 2).T) / s
        return dataclasses.replace(c, translations=t, rotations=r, scales=sc)

    animations = [dataclasses.replace(a, channels=[channel(c) for c in a.channels])
                  for a in scene.animations]
    cameras = [dataclasses.replace(c, near=c.near and c.near * s, far=c.far and c.far * s,
                                   ortho_height=c.ortho_height and c.ortho_height * s)
               for c in scene.cameras]
    lights = [dataclasses.replace(li, range=li.range and li.range * s) for li in scene.lights]
    return dataclasses.replace(scene, meshes=meshes, skeletons=skeletons, nodes=nodes,
                               animations=animations, cameras=cameras, lights=lights,
                               metadata=dict(scene.metadata))


def _quat_mul(a, b) -> np.ndarray:
    """Hamilton products of (..., 4) xyzw quaternions, broadcast."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, np.float64), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, np.float64), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def apply(scene: Scene, steps=(), up: str | None = None, scale: float | None = None
          ) -> tuple[Scene, list[Step]]:
    """The scene after `steps` (names of STEPS, in the order given), then the turn and the
    scale; with the plan's line of each step that changed something."""
    unknown = [s for s in steps if s not in STEPS]
    if unknown:
        raise ModelgramError(f"unknown step {unknown[0]!r} (steps: {', '.join(STEPS)})")
    said = []
    for name in steps:
        scene, line = STEPS[name](scene)
        if line:
            said.append(line)
    scene, lines = reframe(scene, up, scale)
    return scene, said + lines
