"""scene -> COLLADA 1.4.1: skins, morphs, skeletons, animations, cameras and lights (write.py
writes geometry, materials and the node tree, then calls `add` on the document's data).

- **Skeletons**: a skeleton whose bones are all scene nodes (one node of each bone's name, a
  bone's parent bone's node an ancestor of its node: a scene read from COLLADA or FBX) uses
  those nodes as joints (`type="JOINT"`); else its bones become a `<node type="JOINT">` tree
  of their own at the visual scene's top, each with its bind pose relative to its parent
  bone (`<matrix sid="transform">`). A joint node's sid is its id, so the skin's Name_array
  names it below the instance's `<skeleton>` (its skeleton's root joints).
- **Skins**: a skinned mesh's `<instance_geometry>` becomes an `<instance_controller>` of a
  `<controller><skin source="#geometryJ">` (or of its morph): bind_shape_matrix identity,
  INV_BIND_MATRIX = inv(bone bind matrix), `vertex_weights` of every influence with a
  weight above 0 (vcount per vertex, (joint, weight) pairs in `<v>`), all at once.
- **Morphs**: a mesh's morph targets are `<geometry>`s of their positions (normals where the
  target has them) over the mesh's faces, in a `<morph method=...>`: RELATIVE when every
  target is relative (offsets as they are), else NORMALIZED with absolute shapes (relative
  ones added to the base); MORPH_WEIGHT 0 each (or `metadata["collada_morph_weights"]`).
- **Animations**: one `<animation>` a scene animation, one child `<animation>` a channel:
  a node or bone channel is a `TRANSFORM` float4x4 sampler (T @ R @ S at its own times, a
  component it lacks from the node's pose) driving the node's `<matrix sid="transform">`
  (`nodeI/transform`); a bone's matrix is made relative to its joint node's scene parent
  where that is no parent bone (the parent's pose at those times). Morph channels: one
  sampler a target (`morphJ-weights(k)`), weights LINEAR, frame steps (targets) STEP.
  An `<animation_clip>` each (start 0, end its duration): names and lengths come back.
- **Cameras / lights**: `library_cameras` (perspective yfov / aspect / znear / zfar, or
  orthographic ymag = ortho_height / 2) and `library_lights` (ambient, directional, point,
  spot: colour, attenuation from metadata, falloff_angle = 2 outer_cone in degrees), each
  node's `instance_camera` / `instance_light`.
Facts and decisions: spec_notes/collada.md ("Writing a scene").
"""

from __future__ import annotations

import math

import numpy as np

from modelgram.runtime.errors import BuildError
from modelgram.runtime.scene import MorphChannel, NodeChannel, Scene
from modelgram.runtime.scene.sampling import sample_linear, sample_rotations
from modelgram.runtime.scene.transforms import (
    compose_transforms, decompose_transforms, local_transforms, singular,
)
from modelgram.runtime.textual import format_number, shortest_decimals

# where a node's children go, in the 1.4.1 schema's order
NODE_ORDER = ("asset", "lookat", "matrix", "rotate", "scale", "skew", "translate",
              "instance_camera", "instance_controller", "instance_geometry", "instance_light",
              "instance_node", "node", "extra")


def _numbers(values) -> str:
    return " ".join(format_number(v) for v in np.asarray(values, np.float64).reshape(-1))


def _float_source(sid: str, values, params: tuple[tuple[str, str], ...], stride: int,
                  exact: bool = False) -> dict:
    """A float source; float32 data as its shortest decimals, `exact` (times, matrices) as
    float64."""
    values = np.asarray(values, np.float64)
    flat = values.reshape(-1) if exact or params[0][1] == "float4x4" else \
        shortest_decimals(values.astype(np.float32)).reshape(-1)
    return {"@id": sid,
            "float_array": [{"@id": f"{sid}-array", "@count": str(len(flat)), "#text": flat}],
            "technique_common": [{"accessor": [{
                "@source": f"#{sid}-array", "@count": str(len(flat) // stride),
                "@stride": str(stride),
                "param": [{"@name": n, "@type": t} for n, t in params]}]}]}


def _name_source(sid: str, names: list[str], kind: str = "Name_array",
                 param: tuple[str, str] = ("JOINT", "name")) -> dict:
    return {"@id": sid,
            kind: [{"@id": f"{sid}-array", "@count": str(len(names)),
                    "#text": np.array(names, dtype=str)}],
            "technique_common": [{"accessor": [{
                "@source": f"#{sid}-array", "@count": str(len(names)), "@stride": "1",
                "param": [{"@name": param[0], "@type": param[1]}]}]}]}


def ordered_node(d: dict) -> dict:
    """A node's children in the schema's order (attributes first)."""
    attrs = {k: v for k, v in d.items() if k.startswith("@")}
    rest = {k: d[k] for k in NODE_ORDER if k in d}
    rest.update({k: v for k, v in d.items() if not k.startswith("@") and k not in rest})
    return {**attrs, **rest}


class _Nodes:
    """The written node dicts by scene node index, and new joint trees."""

    def __init__(self, visual: dict):
        self.visual = visual
        self.by_index: dict[int, dict] = {}
        pending = list(visual.get("node", []))
        while pending:
            d = pending.pop()
            ident = d.get("@id", "")
            if ident.startswith("node") and ident[4:].isdigit():
                self.by_index[int(ident[4:])] = d
            pending.extend(d.get("node", []))


def _ancestors(scene: Scene, n: int) -> list[int]:
    out, at, seen = [], scene.nodes[n].parent, {n}
    while 0 <= at < len(scene.nodes) and at not in seen:
        out.append(at)
        seen.add(at)
        at = scene.nodes[at].parent
    return out


def joint_nodes(scene: Scene, k: int) -> list[int] | None:
    """The scene nodes a skeleton's bones are (module docstring), or None."""
    names: dict[str, list[int]] = {}
    for i, n in enumerate(scene.nodes):
        names.setdefault(n.name, []).append(i)
    bones = scene.skeletons[k].bones
    nodes = [names.get(b.name, []) for b in bones]
    if not bones or any(len(n) != 1 for n in nodes):
        return None
    nodes = [n[0] for n in nodes]
    if len(set(nodes)) != len(nodes):
        return None
    for b, bone in enumerate(bones):
        if 0 <= bone.parent < len(bones) and nodes[bone.parent] not in _ancestors(scene, nodes[b]):
            return None
    return nodes


class Joints:
    """Each skeleton's joint node ids (by bone) and, for the bones written as scene nodes,
    which scene node each is."""

    def __init__(self, scene: Scene, nodes: _Nodes):
        self.ids: dict[int, list[str]] = {}
        self.scene_nodes: dict[int, list[int] | None] = {}
        for k, skeleton in enumerate(scene.skeletons):
            if not skeleton.bones:            # nothing to joint (its skins: written plain)
                self.ids[k], self.scene_nodes[k] = [], None
                continue
            found = joint_nodes(scene, k)
            self.scene_nodes[k] = found
            if found is not None and all(n in nodes.by_index for n in found):
                for n in found:
                    d = nodes.by_index[n]
                    d["@sid"] = d["@id"]
                    d["@type"] = "JOINT"
                self.ids[k] = [f"node{n}" for n in found]
                continue
            self.scene_nodes[k] = None
            self.ids[k] = self._tree(scene, k, nodes)

    @staticmethod
    def _tree(scene: Scene, k: int, nodes: _Nodes) -> list[str]:
        from modelgram.schemas.collada.write import named
        bones = scene.skeletons[k].bones
        parents = [b.parent if 0 <= b.parent < len(bones) else -1 for b in bones]
        bind = np.stack([np.asarray(b.bind_matrix, np.float64) for b in bones])
        try:
            local = local_transforms(parents, bind, bones=f"/skeletons/{k}/bones")
        except BuildError:                    # a singular parent: model-space poses
            local = bind
        ids = [f"skeleton{k}-joint{b}" for b in range(len(bones))]
        made = {}
        for b, bone in enumerate(bones):
            made[b] = {"@id": ids[b], "@sid": ids[b], **named(bone.name, ids[b]),
                       "@type": "JOINT",
                       "matrix": [{"@sid": "transform", "#text": _numbers(local[b])}]}
        for b in range(len(bones)):
            holder = made[parents[b]] if parents[b] >= 0 else nodes.visual
            holder.setdefault("node", []).append(made[b])
        for b in range(len(bones)):
            extra = made[b].pop("extra", None)
            if extra is not None:
                made[b]["extra"] = extra
        return ids


def _skin_controller(scene: Scene, j: int, joints: Joints, source: str) -> dict:
    mesh = scene.meshes[j]
    skin = mesh.skin
    k = skin.skeleton
    bones = scene.skeletons[k].bones
    cid = f"controller{j}"
    bind = np.stack([np.asarray(b.bind_matrix, np.float64) for b in bones])
    bad = singular(bind)
    inverse = np.linalg.inv(np.where(bad[:, None, None], np.eye(4), bind))
    weights = np.asarray(skin.weights, np.float64)
    joint = np.asarray(skin.joints, np.int64)
    used = (weights > 0) & (joint >= 0) & (joint < len(bones))
    vcount = used.sum(axis=1)
    w = weights[used]
    v = np.stack([joint[used], np.arange(len(w))], axis=1).reshape(-1)
    return {"@id": cid, "skin": [{
        "@source": source,
        "bind_shape_matrix": [{"#text": _numbers(np.eye(4))}],
        "source": [_name_source(f"{cid}-joints", joints.ids[k]),
                   _float_source(f"{cid}-bind_poses", inverse, (("TRANSFORM", "float4x4"),), 16),
                   _float_source(f"{cid}-weights", w, (("WEIGHT", "float"),), 1)],
        "joints": [{"input": [{"@semantic": "JOINT", "@source": f"#{cid}-joints"},
                              {"@semantic": "INV_BIND_MATRIX",
                               "@source": f"#{cid}-bind_poses"}]}],
        "vertex_weights": [{"@count": str(len(vcount)),
                            "input": [{"@semantic": "JOINT", "@source": f"#{cid}-joints",
                                       "@offset": "0"},
                                      {"@semantic": "WEIGHT", "@source": f"#{cid}-weights",
                                       "@offset": "1"}],
                            "vcount": [{"#text": vcount.astype(np.int64)}],
                            "v": [{"#text": v.astype(np.int64)}]}]}]}


def _morph(scene: Scene, j: int, geometries: list) -> dict:
    """A mesh's morph controller, its target geometries appended to `geometries`."""
    from modelgram.schemas.collada.write import _geometry
    import dataclasses
    mesh = scene.meshes[j]
    relative = all(t.relative for t in mesh.morph_targets)
    mid = f"morph{j}"
    ids = []
    for t, target in enumerate(mesh.morph_targets):
        positions = np.asarray(target.positions, np.float64)
        if not relative and target.relative:
            positions = positions + mesh.positions
        shape = dataclasses.replace(mesh, name=target.name or f"{mesh.name}-{t}",
                                    positions=positions.astype(np.float32),
                                    normals=target.normals, morph_targets=[], skin=None,
                                    texcoords=[], colors=[], tangents=None, bitangents=None)
        g = _geometry(shape, j, None)
        gid = f"geometry{j}-target{t}"
        _rename(g, f"geometry{j}", gid)
        geometries.append(g)
        ids.append(gid)
    weights = mesh.metadata.get("collada_morph_weights")
    if not isinstance(weights, list) or len(weights) != len(ids):
        weights = [0.0] * len(ids)
    return {"@id": mid, "morph": [{
        "@source": f"#geometry{j}", "@method": "RELATIVE" if relative else "NORMALIZED",
        "source": [_name_source(f"{mid}-targets", ids, "IDREF_array", ("IDREF", "IDREF")),
                   _float_source(f"{mid}-weights", weights, (("WEIGHT", "float"),), 1)],
        "targets": [{"input": [{"@semantic": "MORPH_TARGET", "@source": f"#{mid}-targets"},
                               {"@semantic": "MORPH_WEIGHT", "@source": f"#{mid}-weights"}]}]}]}


def _rename(d, old: str, new: str) -> None:
    """Every id and #URI starting with `old` in a written element, renamed to `new`."""
    pending = [d]
    while pending:
        e = pending.pop()
        for key, value in e.items():
            if key in ("@id", "@source") and isinstance(value, str):
                head = "#" if value.startswith("#") else ""
                if value[len(head):].startswith(old):
                    e[key] = head + new + value[len(head) + len(old):]
            elif isinstance(value, list):
                pending.extend(x for x in value if isinstance(x, dict))


# ---------------------------------------------------------------------------------------------
# animations

def _node_pose(scene: Scene, animation, n: int, times: np.ndarray) -> np.ndarray:
    """(T, 4, 4) a node's transform at `times`: its node channel in this animation sampled,
    else its static transform."""
    static = np.asarray(scene.nodes[n].transform, np.float64)
    c = next((c for c in animation.channels if isinstance(c, NodeChannel)
              and c.target == "node" and c.index == n), None)
    if c is None:
        return np.broadcast_to(static, (len(times), 4, 4))
    return _channel_matrices(c, static, times)


def _channel_matrices(c: NodeChannel, pose: np.ndarray, times: np.ndarray) -> np.ndarray:
    t0, r0, s0 = decompose_transforms(pose)
    return compose_transforms(sample_linear(c.times, c.translations, times, t0),
                              sample_rotations(c.times, c.rotations, times, r0),
                              sample_linear(c.times, c.scales, times, s0))


def _world(scene: Scene, animation, n: int, times: np.ndarray) -> np.ndarray:
    m = np.broadcast_to(np.eye(4), (len(times), 4, 4))
    for a in reversed([n] + _ancestors(scene, n)):
        m = m @ _node_pose(scene, animation, a, times)
    return m


def _sampler(aid: str, times, outputs, params, stride: int, interpolation: str) -> dict:
    return [
        _float_source(f"{aid}-input", np.asarray(times, np.float64).reshape(-1, 1),
                      (("TIME", "float"),), 1, exact=True),
        _float_source(f"{aid}-output", outputs, params, stride),
        _name_source(f"{aid}-interpolation", [interpolation] * len(times),
                     param=("INTERPOLATION", "name"))]


def _transform_animation(aid: str, times, matrices, target: str) -> dict:
    return {"@id": aid,
            "source": _sampler(aid, times, matrices, (("TRANSFORM", "float4x4"),), 16,
                               "LINEAR"),
            "sampler": [{"@id": f"{aid}-sampler", "input": [
                {"@semantic": "INPUT", "@source": f"#{aid}-input"},
                {"@semantic": "OUTPUT", "@source": f"#{aid}-output"},
                {"@semantic": "INTERPOLATION", "@source": f"#{aid}-interpolation"}]}],
            "channel": [{"@source": f"#{aid}-sampler", "@target": target}]}


def _animation(scene: Scene, a: int, joints: Joints, written: set, node_ids: dict) -> dict | None:
    animation = scene.animations[a]
    parts = []
    poses: dict[int, np.ndarray] = {}
    for c, channel in enumerate(animation.channels):
        aid = f"animation{a}-channel{c}"
        times = np.asarray(channel.times, np.float64).reshape(-1)
        if not len(times) or not np.isfinite(times).all():
            continue
        if isinstance(channel, NodeChannel) and channel.target == "node":
            if channel.index not in node_ids:
                continue
            pose = np.asarray(scene.nodes[channel.index].transform, np.float64)
            m = _channel_matrices(channel, pose, times)
            written.add(node_ids[channel.index])
            parts.append(_transform_animation(aid, times, m, f"{node_ids[channel.index]}/transform"))
        elif isinstance(channel, NodeChannel) and channel.target == "bone":
            k, b = channel.skeleton, channel.index
            if k not in joints.ids or not 0 <= b < len(joints.ids[k]):
                continue
            bones = scene.skeletons[k].bones
            parents = [x.parent for x in bones]
            if k not in poses:                # each bone's bind pose in its parent's space
                bind = np.stack([np.asarray(x.bind_matrix, np.float64) for x in bones])
                try:
                    poses[k] = local_transforms(parents, bind)
                except BuildError:
                    poses[k] = bind
            m = _channel_matrices(channel, poses[k][b], times)
            found = joints.scene_nodes.get(k)
            if found is not None:         # relative to the node's scene parent
                node = found[b]
                parent = scene.nodes[node].parent
                stop = found[parents[b]] if 0 <= parents[b] < len(bones) else None
                if parent >= 0 and parent != stop:
                    above = _world(scene, animation, parent, times)
                    if stop is not None:
                        above = np.linalg.solve(_world(scene, animation, stop, times), above)
                    m = np.linalg.solve(above, m)
            written.add(joints.ids[k][b])
            parts.append(_transform_animation(aid, times, m, f"{joints.ids[k][b]}/transform"))
        elif isinstance(channel, MorphChannel):
            mesh = scene.meshes[channel.mesh] if 0 <= channel.mesh < len(scene.meshes) else None
            if mesh is None or not mesh.morph_targets:
                continue
            n = len(mesh.morph_targets)
            if channel.weights is not None:
                w = np.asarray(channel.weights, np.float64).reshape(len(times), -1)[:, :n]
                kind = "LINEAR"
            else:
                w = np.zeros((len(times), n))
                t = np.clip(np.asarray(channel.targets, np.int64).reshape(-1)[:len(times)], 0, n - 1)
                w[np.arange(len(t)), t] = 1
                kind = "STEP"
            rest = mesh.metadata.get("collada_morph_weights")
            rest = rest if isinstance(rest, list) and len(rest) == n else [0.0] * n
            for k in range(w.shape[1]):
                if np.all(w[:, k] == rest[k]) and k:    # unanimated: the morph's own weight
                    continue
                sub = f"{aid}-weight{k}"
                parts.append({"@id": sub,
                              "source": _sampler(sub, times, w[:, k:k + 1],
                                                 (("WEIGHT", "float"),), 1, kind),
                              "sampler": [{"@id": f"{sub}-sampler", "input": [
                                  {"@semantic": "INPUT", "@source": f"#{sub}-input"},
                                  {"@semantic": "OUTPUT", "@source": f"#{sub}-output"},
                                  {"@semantic": "INTERPOLATION",
                                   "@source": f"#{sub}-interpolation"}]}],
                              "channel": [{"@source": f"#{sub}-sampler",
                                           "@target": f"morph{channel.mesh}-weights({k})"}]})
    if not parts:
        return None
    from modelgram.schemas.collada.write import named
    out = {"@id": f"animation{a}", **named(animation.name, f"animation{a}"), "animation": parts}
    extra = out.pop("extra", None)
    if extra is not None:
        out["extra"] = extra
    return out


# ---------------------------------------------------------------------------------------------
# cameras and lights

def _camera(c, i: int) -> dict:
    from modelgram.schemas.collada.write import named
    body: dict = {}
    if c.projection == "orthographic":
        height = c.ortho_height if c.ortho_height else 2.0
        body["ymag"] = [{"#text": format_number(height / 2)}]
        tag = "orthographic"
    else:
        fov = c.fov_y if c.fov_y else math.radians(45)
        body["yfov"] = [{"#text": format_number(math.degrees(fov))}]
        tag = "perspective"
    if c.aspect:
        body["aspect_ratio"] = [{"#text": format_number(c.aspect)}]
    body["znear"] = [{"#text": format_number(c.near if c.near is not None else 0.1)}]
    body["zfar"] = [{"#text": format_number(c.far if c.far is not None else 1000.0)}]
    out = {"@id": f"camera{i}", **named(c.name, f"camera{i}"),
           "optics": [{"technique_common": [{tag: [body]}]}]}
    extra = out.pop("extra", None)
    if extra is not None:
        out["extra"] = extra
    return out


def _light(li, i: int) -> dict:
    from modelgram.schemas.collada.write import named
    kind = li.kind if li.kind in ("ambient", "directional", "point", "spot") else "point"
    colour = np.asarray(li.color, np.float64)[:3] * float(li.intensity)
    body: dict = {"color": [{"#text": _numbers(colour)}]}
    meta = li.metadata
    if kind in ("point", "spot"):
        for k in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
            if meta.get(k) is not None:
                body[k] = [{"#text": format_number(float(meta[k]))}]
    if kind == "spot":
        if li.outer_cone is not None:
            body["falloff_angle"] = [{"#text": format_number(math.degrees(2 * li.outer_cone))}]
        if meta.get("falloff_exponent") is not None:
            body["falloff_exponent"] = [{"#text": format_number(float(meta["falloff_exponent"]))}]
    out = {"@id": f"light{i}", **named(li.name, f"light{i}"),
           "technique_common": [{kind: [body]}]}
    extra = out.pop("extra", None)
    if extra is not None:
        out["extra"] = extra
    return out


# ---------------------------------------------------------------------------------------------
# the whole

def _swap_instance(node: dict, j: int, controller: str, skeleton: list[str] | None) -> None:
    """The node's instance_geometry of geometryJ made an instance_controller."""
    kept = []
    for inst in node.get("instance_geometry", []):
        if inst.get("@url") != f"#geometry{j}":
            kept.append(inst)
            continue
        made = {"@url": f"#{controller}"}
        if skeleton:
            made["skeleton"] = [{"#text": f"#{s}"} for s in skeleton]
        made.update({k: v for k, v in inst.items() if k != "@url"})
        node.setdefault("instance_controller", []).append(made)
    if kept:
        node["instance_geometry"] = kept
    else:
        node.pop("instance_geometry", None)


def _all_nodes(visual: dict):
    pending = list(visual.get("node", []))
    while pending:
        d = pending.pop()
        yield d
        pending.extend(d.get("node", []))


def add(scene: Scene, data: dict) -> None:
    """Skins, morphs, skeletons, animations, cameras and lights into the written data."""
    visual = data["library_visual_scenes"][0]["visual_scene"][0]
    nodes = _Nodes(visual)
    joints = Joints(scene, nodes) if scene.skeletons else None
    geometries = data["library_geometries"][0]["geometry"]
    controllers = []
    for j, mesh in enumerate(scene.meshes):
        if not mesh.morph_targets and mesh.skin is None:
            continue
        source = f"#geometry{j}"
        if mesh.morph_targets:
            controllers.append(_morph(scene, j, geometries))
            source = f"#morph{j}"
        top = source[1:]
        skeleton = None
        if mesh.skin is not None and joints is not None and 0 <= mesh.skin.skeleton < \
                len(scene.skeletons) and scene.skeletons[mesh.skin.skeleton].bones:
            k = mesh.skin.skeleton
            controllers.append(_skin_controller(scene, j, joints, source))
            top = f"controller{j}"
            bones = scene.skeletons[k].bones
            skeleton = [joints.ids[k][b] for b, bone in enumerate(bones)
                        if not 0 <= bone.parent < len(bones)]
        if top == f"geometry{j}":             # no controller after all (no bones)
            continue
        for node in _all_nodes(visual):
            _swap_instance(node, j, top, skeleton)
    _keep_mesh_order(scene, geometries)
    libraries: dict = {}
    if controllers:
        libraries["library_controllers"] = [{"controller": controllers}]
    if scene.cameras:
        libraries["library_cameras"] = [{"camera": [_camera(c, i) for i, c in
                                                    enumerate(scene.cameras)]}]
    if scene.lights:
        libraries["library_lights"] = [{"light": [_light(li, i) for i, li in
                                                  enumerate(scene.lights)]}]
    for i, n in enumerate(scene.nodes):
        d = nodes.by_index.get(i)
        if d is None:
            continue
        if n.camera is not None and 0 <= n.camera < len(scene.cameras):
            d["instance_camera"] = [{"@url": f"#camera{n.camera}"}]
        if n.light is not None and 0 <= n.light < len(scene.lights):
            d["instance_light"] = [{"@url": f"#light{n.light}"}]
    written: set = set()
    node_ids = {i: d["@id"] for i, d in nodes.by_index.items()}
    animations = [a for a in (_animation(scene, a, joints or _NoJoints(), written, node_ids)
                              for a in range(len(scene.animations))) if a is not None]
    if animations:
        libraries["library_animations"] = [{"animation": animations}]
    if animations:                 # a clip each: the reader gives them back apart, with
        libraries["library_animation_clips"] = [{"animation_clip": [
            {"@id": f"{a['@id']}-animation_clip", **_clip_name(a), "@start": "0",
             "@end": format_number(max(_duration(scene, a), 0.0)),
             "instance_animation": [{"@url": f"#{a['@id']}"}],
             **({"extra": a["extra"]} if "extra" in a else {})}      # the name as it is
            for k, a in enumerate(animations)]}]
    # every animated node has its <matrix sid="transform">
    for d in _all_nodes(visual):
        if d.get("@id") in written and "matrix" not in d:
            d["matrix"] = [{"@sid": "transform", "#text": _numbers(np.eye(4))}]
    for holder in [visual] + list(_all_nodes(visual)):
        for i, d in enumerate(holder.get("node", [])):
            holder["node"][i] = ordered_node(d)
    tail = {k: data.pop(k) for k in ("library_visual_scenes", "scene") if k in data}
    data.update(libraries)
    data.update(tail)


def _keep_mesh_order(scene: Scene, geometries: list) -> None:
    """A node's instance_controllers come before its instance_geometries (the schema's
    order), so the reader, placing meshes as nodes instance them, would read a skinned or
    morphed mesh before a plain one the node lists first: there, every geometry keeps its
    scene mesh's index in our `<extra>` (`<mesh_index>`), by which the reader puts them back."""
    def controlled(j):
        m = scene.meshes[j]
        return bool(m.morph_targets) or (m.skin is not None and 0 <= m.skin.skeleton <
                                         len(scene.skeletons) and
                                         bool(scene.skeletons[m.skin.skeleton].bones))
    moved = any(controlled(b) and not controlled(a) for n in scene.nodes
                for a, b in zip(n.meshes, n.meshes[1:])
                if 0 <= a < len(scene.meshes) and 0 <= b < len(scene.meshes))
    if not moved:
        return
    from modelgram.schemas.collada.write import PROFILE
    for g in geometries:
        ident = g.get("@id", "")
        if not (ident.startswith("geometry") and ident[8:].isdigit()):
            continue                          # a morph target's geometry
        extra = g.pop("extra", None) or [{"technique": [{"@profile": PROFILE}]}]
        technique = next((t for t in extra[0].get("technique", []) if t.get("@profile") ==
                          PROFILE), None)
        if technique is None:
            technique = {"@profile": PROFILE}
            extra[0].setdefault("technique", []).append(technique)
        technique["mesh_index"] = [{"#text": ident[8:]}]
        g["extra"] = extra


def _clip_name(a: dict) -> dict:
    return {"@name": a["@name"]} if "@name" in a else {}


def _duration(scene: Scene, a: dict) -> float:
    """The clip's end: the animation's duration, or its last key where that is later."""
    animation = scene.animations[int(a["@id"][len("animation"):])]
    last = max((float(np.max(c.times)) for c in animation.channels if len(c.times)),
               default=0.0)
    return max(float(animation.duration), last)


class _NoJoints:
    ids: dict = {}
    scene_nodes: dict = {}
