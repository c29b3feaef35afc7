"""Skeletal poses: bones sampled from an animation's channels, meshes skinned by them, and a
skeletal animation baked into morph frames for the formats that hold frames only.

All vectorised over frames and vertices: one matrix product per frame and skin slot, no
Python loop over vertices.
"""

from __future__ import annotations

import dataclasses
import itertools
import re

import numpy as np

from modelgram.runtime.errors import BuildError
from modelgram.runtime.scene import Animation, Bone, MorphChannel, MorphTarget, NodeChannel, Scene
from modelgram.runtime.scene.sampling import sample_linear, sample_rotations
from modelgram.runtime.scene.transforms import (
    compose_transforms, decompose_transforms, global_transforms, local_transforms, parents_first,
)
from modelgram.runtime.wording import counted

DEFAULT_RATE = 24.0          # frames a second, for an animation that names none


def bone_channels(animation: Animation, skeleton: int) -> dict[int, NodeChannel]:
    """The animation's channels of the skeleton's bones, by bone index."""
    return {c.index: c for c in animation.channels
            if isinstance(c, NodeChannel) and c.target == "bone" and c.skeleton == skeleton}


def key_times(animation: Animation, skeleton: int) -> np.ndarray:
    """The union of the key times of the animation's channels of the skeleton's bones."""
    channels = bone_channels(animation, skeleton)
    if not channels:
        return np.zeros(0)
    return np.unique(np.concatenate([np.asarray(c.times, np.float64) for c in channels.values()]))


@dataclasses.dataclass(frozen=True)
class FrameRange:
    name: str              # the animation's
    first: int
    count: int


def frame_times(animation: Animation, skeleton: int, rate: float) -> np.ndarray:
    """The times a format playing frames at `rate` samples the animation at: 0, 1/rate, ...
    up to its last key (the animation's own key times where they already lie on that grid,
    as a file of frames read back has them)."""
    keys = key_times(animation, skeleton)
    if not len(keys):
        return keys
    n = int(np.ceil(float(keys[-1]) * rate - 1e-6)) + 1
    return np.arange(max(n, 1)) / rate


def frame_ranges(scene: Scene, skeleton: int, rate: float) -> list[FrameRange]:
    """Every skeletal animation of the skeleton, one after another, each sampled at `rate`
    (a format of one frame list at a fixed rate, md4 / MDR, holds them so)."""
    out, first = [], 0
    for i, a in enumerate(scene.animations):
        keys = key_times(a, skeleton)
        if not np.isfinite(keys).all():
            raise BuildError(f"animation {i} ({a.name!r}) has key times that are not finite: "
                             "no frames can sample it", path=f"/animations/{i}/channels")
        n = len(frame_times(a, skeleton, rate))
        if n:
            out.append(FrameRange(a.name, first, n))
            first += n
    return out


def frame_names(ranges: list[FrameRange], length: int = 15) -> list[str]:
    """`<animation><number>` for every frame of the ranges, in at most `length` characters
    (the name cut, never the number), as `bake` names its frames and md2's reader groups
    them back."""
    out = []
    for r in ranges:
        digits = max(3, len(str(r.count - 1)))
        prefix = "".join(ch for ch in r.name if ch.isalnum())[:max(1, length - digits)] or "frame"
        out += [f"{prefix}{f:0{digits}d}" for f in range(r.count)]
    return out


def named_ranges(names: list[str]) -> list[FrameRange]:
    """Runs of frames named alike but for trailing digits (stand01 .. stand40): each run a
    FrameRange named by what its names share, as `frame_names` writes them."""
    base = [re.sub(r"\d+$", "", n) or n for n in names]
    out, first = [], 0
    for name, run in itertools.groupby(base):
        count = len(list(run))
        out.append(FrameRange(name, first, count))
        first += count
    return out


def bone_matrices(scene: Scene, skeleton: int, channels: dict, times) -> np.ndarray:
    """(F, B, 4, 4) model-space bone matrices at `times`: each channel sampled over its
    bone's bind-relative pose (a bone without a channel keeps its bind pose)."""
    bones = scene.skeletons[skeleton].bones
    bind = np.stack([np.asarray(b.bind_matrix, np.float64) for b in bones])
    times = np.asarray(times, np.float64)
    parents = [b.parent for b in bones]
    local_bind = local_transforms(parents, bind, bones=f"/skeletons/{skeleton}/bones")
    local = np.broadcast_to(local_bind, (len(times),) + local_bind.shape).copy()
    for b, c in channels.items():
        if not 0 <= b < len(bones):
            continue
        t0, r0, s0 = decompose_transforms(local_bind[b])
        local[:, b, :3] = compose_transforms(sample_linear(c.times, c.translations, times, t0),
                                             sample_rotations(c.times, c.rotations, times, r0),
                                             sample_linear(c.times, c.scales, times, s0))[:, :3]
    return global_transforms(parents, local, bones=f"/skeletons/{skeleton}/bones")


def influence_tables(vertex: np.ndarray, joints: np.ndarray, weights: np.ndarray, n: int
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(n, k) joint and weight tables (a Skin's) of influences given as (vertex, joint,
    weight) rows in any order, each vertex's sorted by weight, heaviest first; unused slots
    joint 0, weight 0. All at once, no loop per vertex: rows already grouped by vertex (a
    COLLADA skin's) are placed as they are and each table row sorted (a sort of k items);
    others are sorted by (vertex, weight) first."""
    if not len(vertex):
        return np.zeros((n, 1), np.int32), np.zeros((n, 1), np.float32)
    grouped = bool((np.diff(vertex) >= 0).all())
    if not grouped:
        order = np.lexsort((-weights, vertex))
        vertex, joints, weights = vertex[order], joints[order], weights[order]
    starts = np.flatnonzero(np.r_[True, vertex[1:] != vertex[:-1]])
    rank = np.arange(len(vertex)) - np.repeat(starts, np.diff(np.r_[starts, len(vertex)]))
    k = int(rank.max()) + 1
    table_j, table_w = np.zeros((n, k), np.int32), np.zeros((n, k), np.float32)
    table_j[vertex, rank], table_w[vertex, rank] = joints, weights
    if grouped and k > 1:            # heaviest first; a stable sort keeps equal weights' order
        by_weight = np.argsort(-table_w, axis=1, kind="stable")
        table_j = np.take_along_axis(table_j, by_weight, axis=1)
        table_w = np.take_along_axis(table_w, by_weight, axis=1)
    return table_j, table_w


def skinned(mesh, bind: np.ndarray, posed: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """(F, n, 3) positions and normals of a skinned mesh at the (F, B, 4, 4) posed bones
    (linear blend: each slot's weight times its bone's posed @ inverse(bind) applied)."""
    joints = np.asarray(mesh.skin.joints, np.int64).reshape(len(mesh.positions), -1)
    weights = np.asarray(mesh.skin.weights, np.float64).reshape(len(mesh.positions), -1)
    moves = posed @ np.linalg.inv(bind)                          # (F, B, 4, 4)
    p = np.asarray(mesh.positions, np.float64)
    positions = np.zeros((len(posed), len(p), 3))
    normals = None if mesh.normals is None else np.zeros((len(posed), len(p), 3))
    for k in range(joints.shape[1]):                             # a skin slot at a time
        m = moves[:, joints[:, k]]                               # (F, n, 4, 4)
        w = weights[:, k][None, :, None]
        positions += w * (np.einsum("fnij,nj->fni", m[..., :3, :3], p) + m[..., :3, 3])
        if normals is not None:
            normals += w * np.einsum("fnij,nj->fni", m[..., :3, :3], mesh.normals)
    if normals is not None:
        length = np.linalg.norm(normals, axis=-1, keepdims=True)
        normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    return positions, normals


@dataclasses.dataclass(frozen=True)
class Baked:
    name: str
    frames: int
    rate: float
    kinds: tuple[str, ...] = ("skeleton_animations",)   # the plan's features it bakes


def pose_channels(animation: Animation) -> list[MorphChannel]:
    """The animation's channels blending morph targets by weights (pose animation)."""
    return [c for c in animation.channels
            if isinstance(c, MorphChannel) and c.weights is not None]


def bake_plan(scene: Scene, rate: float | None = None) -> list[Baked]:
    """What `bake` makes: each skeletal animation of a skeleton a skinned mesh binds, and
    each pose animation, its frames sampled from 0 to its duration at `rate` (else its own,
    else DEFAULT_RATE)."""
    used = {m.skin.skeleton for m in scene.meshes if m.skin is not None}
    out = []
    for a in scene.animations:
        kinds = (("skeleton_animations",) if any(bone_channels(a, s) for s in used) else ()) + \
            (("pose_animations",) if pose_channels(a) else ())
        if kinds:
            fps = float(rate or a.frame_rate or DEFAULT_RATE)
            out.append(Baked(a.name, int(np.floor(max(a.duration, 0.0) * fps + 1e-6)) + 1, fps,
                             kinds))
    return out


def fitting_rate(scene: Scene, most: int, rate: float | None = None) -> float | None:
    """The highest rate, at most the bake's own (`rate`, else each animation's), at which
    every baked animation's frames together are at most `most`; None where even one frame
    each is too many."""
    baked = bake_plan(scene, rate)
    if sum(b.frames for b in baked) <= most:
        return rate
    if len(baked) > most:
        return None
    total = sum(b.frames / b.rate for b in baked)          # seconds, as bake_plan counts
    fitted = (most - len(baked)) / max(total, 1e-9)
    while fitted > 0 and sum(b.frames for b in bake_plan(scene, fitted)) > most:
        fitted *= 0.999                                      # floor() may round one over
    return fitted if fitted > 0 else None


def bake(scene: Scene, rate: float | None = None, name_length: int = 15) -> Scene:
    """The scene with its skeletal and pose animations baked into morph frames: every mesh
    gets one absolute morph target a frame (a skinned mesh its skinned pose, its poses'
    offsets blended by the frame's weights added; another its own positions), named
    `<animation><frame number>` in at most `name_length` characters, and one frame animation
    a baked one (a MorphChannel a mesh stepping through its frames). Skeletons, skins, poses
    (relative targets) and the baked animations are left out; other animations stay."""
    baked = bake_plan(scene, rate)
    if not baked:
        return scene
    names = {b.name for b in baked}
    stripped = without_poses(scene)
    meshes = [dataclasses.replace(m, morph_targets=list(m.morph_targets), skin=None)
              for m in stripped.meshes]
    animations = [a for a in stripped.animations if a.name not in names]
    for plan in baked:
        animation = next(a for a in scene.animations if a.name == plan.name)
        times = np.arange(plan.frames) / plan.rate
        names = frame_names([FrameRange(plan.name, 0, plan.frames)], name_length)
        channels = []
        posed = {}
        for i, (old, new) in enumerate(zip(scene.meshes, meshes)):
            first = len(new.morph_targets)
            if old.skin is not None:
                sk = old.skin.skeleton
                if sk not in posed:
                    bones = scene.skeletons[sk].bones
                    posed[sk] = (np.stack([np.asarray(b.bind_matrix, np.float64) for b in bones]),
                                 bone_matrices(scene, sk, bone_channels(animation, sk), times))
                positions, normals = skinned(old, *posed[sk])
            else:
                positions = np.broadcast_to(old.positions, (plan.frames,) + old.positions.shape)
                normals = None if old.normals is None else \
                    np.broadcast_to(old.normals, (plan.frames,) + old.normals.shape)
            blend = _pose_offsets(old, i, animation, times)
            if blend is not None:            # poses move the vertices: normals recomputed
                positions, normals = positions + blend, None
            for f in range(plan.frames):
                new.morph_targets.append(MorphTarget(
                    names[f], positions[f].astype(np.float32),
                    None if normals is None else normals[f].astype(np.float32)))
            channels.append(MorphChannel(i, times, targets=np.arange(first, first + plan.frames)))
        animations.append(Animation(plan.name, float(times[-1]), channels, plan.rate))
    return dataclasses.replace(stripped, meshes=meshes, skeletons=[], animations=animations)


def _pose_offsets(mesh, index: int, animation: Animation, times) -> np.ndarray | None:
    """(F, n, 3) offsets of the mesh's morph targets blended by the animation's weights at
    `times` (an absolute target counts as its offset from the mesh), None when no channel of
    the animation blends this mesh."""
    channels = [c for c in pose_channels(animation) if c.mesh == index]
    if not channels or not mesh.morph_targets:
        return None
    base = np.asarray(mesh.positions, np.float64)
    offsets = np.stack([np.asarray(t.positions, np.float64) - (0 if t.relative else base)
                        for t in mesh.morph_targets])                     # (T, n, 3)
    blend = np.zeros((len(times),) + base.shape)
    for c in channels:
        weights = np.asarray(c.weights, np.float64).reshape(len(c.times), -1)
        weights = weights[:, :len(offsets)]
        sampled = sample_linear(c.times, weights, times, np.zeros(weights.shape[1]))
        blend += np.einsum("ft,tnk->fnk", sampled, offsets[:weights.shape[1]])
    return blend


def without_poses(scene: Scene) -> Scene:
    """The scene without relative morph targets (poses) and the channels blending them:
    frame channels' targets renumbered to the targets that stay, an animation left without
    channels left out. The scene itself when it has no pose."""
    if not any(t.relative for m in scene.meshes for t in m.morph_targets):
        return scene
    # each absolute target's index among the absolute ones
    renumber = [np.cumsum([not t.relative for t in m.morph_targets]) - 1 for m in scene.meshes]
    meshes = [dataclasses.replace(m, morph_targets=[t for t in m.morph_targets if not t.relative])
              for m in scene.meshes]
    animations = []
    for a in scene.animations:
        channels = [_renumbered(c, renumber) for c in a.channels
                    if not (isinstance(c, MorphChannel) and c.weights is not None)]
        if channels or not a.channels:
            animations.append(dataclasses.replace(a, channels=channels))
    return dataclasses.replace(scene, meshes=meshes, animations=animations)


def _renumbered(channel, renumber):
    """A frame channel's targets as indices among its mesh's absolute targets (an index out
    of range stays, for validation to report)."""
    if not isinstance(channel, MorphChannel) or channel.targets is None \
            or not 0 <= channel.mesh < len(renumber) or not len(renumber[channel.mesh]):
        return channel
    index = renumber[channel.mesh]
    targets = np.asarray(channel.targets, np.int64)
    inside = (targets >= 0) & (targets < len(index))
    return dataclasses.replace(channel, targets=np.where(
        inside, index[np.clip(targets, 0, len(index) - 1)], targets))


def attach(scene: Scene, other: Scene, source: str = "the animation") -> Scene:
    """The scene with `other`'s skeletal animations (an md5anim beside its md5mesh, say)
    playing on the scene's skeleton whose bones have the same names, their channels
    renumbered to its bones. A ModelgramError names the bones that do not match."""
    from modelgram.runtime.errors import ModelgramError
    animations = list(scene.animations)
    for a in other.animations:
        used = sorted({c.skeleton for c in a.channels if isinstance(c, NodeChannel)
                       and c.target == "bone"})
        if not used:
            continue
        if len(used) > 1:
            raise ModelgramError(f"{source}: animation {a.name!r} plays {len(used)} skeletons; "
                                 "one can be attached")
        theirs = [b.name for b in other.skeletons[used[0]].bones]
        mine = next((k for k, s in enumerate(scene.skeletons)
                     if set(theirs) <= {b.name for b in s.bones}), None)
        if mine is None:
            names = {b.name for s in scene.skeletons for b in s.bones}
            missing = [n for n in theirs if n not in names]
            raise ModelgramError(f"{source}: animation {a.name!r} moves bones the scene's "
                                 f"skeletons do not have: {', '.join(missing[:5]) or 'none'}"
                                 f"{' ...' if len(missing) > 5 else ''}")
        index = {b.name: i for i, b in enumerate(scene.skeletons[mine].bones)}
        channels = [dataclasses.replace(c, index=index[theirs[c.index]], skeleton=mine)
                    if isinstance(c, NodeChannel) and c.target == "bone" else c
                    for c in a.channels]
        animations.append(dataclasses.replace(a, channels=channels))
    return dataclasses.replace(scene, animations=animations)


def bones_parents_first(scene: Scene, target: str) -> tuple[Scene, str | None]:
    """Each skeleton whose bones are not listed parents first reordered so they are
    (transforms.parents_first: a bone listed before its parent moves to after it, the others
    keep their order); bone indices renumbered (parents, skins, bone channels, nodes on
    bones). And the plan's line, or None where every skeleton was so listed. A cycle is a
    BuildError at its skeleton's bones."""
    orders = []
    for i, k in enumerate(scene.skeletons):
        order = parents_first([b.parent for b in k.bones], f"/skeletons/{i}/bones")
        orders.append(None if order == list(range(len(k.bones))) else np.array(order))
    moved = {i for i, o in enumerate(orders) if o is not None}
    if not moved:
        return scene, None
    renumber = {}
    skeletons = []
    for i, k in enumerate(scene.skeletons):
        if i not in moved:
            skeletons.append(k)
            continue
        new = np.empty(len(k.bones), np.int64)
        new[orders[i]] = np.arange(len(k.bones))
        renumber[i] = new
        skeletons.append(dataclasses.replace(k, bones=[dataclasses.replace(
            k.bones[b], parent=int(new[k.bones[b].parent]) if k.bones[b].parent >= 0 else -1)
            for b in orders[i].tolist()]))
    meshes = [m if m.skin is None or m.skin.skeleton not in moved else dataclasses.replace(
        m, skin=dataclasses.replace(m.skin, joints=renumber[m.skin.skeleton][
            np.asarray(m.skin.joints)].astype(np.asarray(m.skin.joints).dtype)))
        for m in scene.meshes]
    animations = [dataclasses.replace(a, channels=[
        dataclasses.replace(c, index=int(renumber[c.skeleton][c.index]))
        if isinstance(c, NodeChannel) and c.target == "bone" and c.skeleton in moved else c
        for c in a.channels]) for a in scene.animations]
    nodes = [dataclasses.replace(n, metadata={**n.metadata, "bone": int(renumber[0][n.metadata["bone"]])})
             if isinstance(n.metadata.get("bone"), int) and 0 in moved else n for n in scene.nodes]
    count = sum(int((orders[i] != np.arange(len(orders[i]))).sum()) for i in moved)
    line = f"{counted(count, 'bone')} reordered, parents first: {target} lists them so"
    return dataclasses.replace(scene, skeletons=skeletons, meshes=meshes, animations=animations,
                               nodes=nodes), line


def under_one_root(scene: Scene, target: str, name: str = "origin") -> tuple[Scene, str | None]:
    """Each skeleton of several root bones with one new root bone (`name`, at the model's
    origin, bone 0) above them, every bone index shifted one along (parents, skins, bone
    channels, nodes on bones); and the plan's line, or None where no skeleton needed it."""
    roots = [sum(b.parent < 0 for b in k.bones) for k in scene.skeletons]
    many = {i for i, n in enumerate(roots) if n > 1}
    if not many:
        return scene, None
    skeletons = []
    for i, k in enumerate(scene.skeletons):
        if i not in many:
            skeletons.append(k)
            continue
        taken, root = {b.name for b in k.bones}, name
        while root in taken:
            root += "_"
        bones = [Bone(root, -1, np.eye(4))] + [
            dataclasses.replace(b, parent=b.parent + 1 if b.parent >= 0 else 0) for b in k.bones]
        skeletons.append(dataclasses.replace(k, bones=bones))
    meshes = [m if m.skin is None or m.skin.skeleton not in many else dataclasses.replace(
        m, skin=dataclasses.replace(m.skin, joints=np.asarray(m.skin.joints) + 1))
        for m in scene.meshes]
    animations = [dataclasses.replace(a, channels=[
        dataclasses.replace(c, index=c.index + 1)
        if isinstance(c, NodeChannel) and c.target == "bone" and c.skeleton in many else c
        for c in a.channels]) for a in scene.animations]
    nodes = [dataclasses.replace(n, metadata={**n.metadata, "bone": n.metadata["bone"] + 1})
             if isinstance(n.metadata.get("bone"), int) and 0 in many else n for n in scene.nodes]
    moved = sum(roots[i] for i in many)
    line = (f"{counted(moved, 'root bone')} put under a new root bone {name!r} at the origin: "
            f"{target} holds one root")
    return dataclasses.replace(scene, skeletons=skeletons, meshes=meshes, animations=animations,
                               nodes=nodes), line
