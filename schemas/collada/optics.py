"""COLLADA cameras and lights -> scene (reading; write_motion.py writes them).

`library_cameras`: each `<camera>`'s `optics/technique_common`: `perspective` (`yfov`, else
`xfov` and `aspect_ratio`: yfov = 2 atan(tan(xfov / 2) / aspect), degrees in the file,
radians in the scene; `znear`, `zfar`) or `orthographic` (`ymag`, else `xmag` / aspect:
`ortho_height` = 2 ymag, the view's full height; `xmag` / `ymag` kept in metadata).
`library_lights`: `technique_common`'s `ambient`, `directional`, `point`, `spot`: colour;
`constant_`, `linear_`, `quadratic_attenuation` in `metadata`; a spot's `falloff_angle`
(degrees, the cone's full angle) is `outer_cone` = its half in radians, `falloff_exponent` in
metadata. One scene camera / light each in library order; `instance_camera` /
`instance_light` set the node's `camera` / `light` (a second one on one node: a child node
of its own, named after it).
"""

from __future__ import annotations

import math

import numpy as np

from modelgram.runtime.scene import Camera, Light, Node, Scene
from modelgram.runtime.xml import child as first, children as items
from modelgram.schemas.collada.rules import fragment

LIGHT_KINDS = ("ambient", "directional", "point", "spot")


def _number(d: dict | None) -> float | None:
    text = d.get("#text") if isinstance(d, dict) else None
    try:
        value = float(np.asarray(text).reshape(-1)[0]) if isinstance(text, np.ndarray) \
            else float(str(text).split()[0])
    except (ValueError, IndexError, TypeError):
        return None
    return value if math.isfinite(value) else None


def _name(el: dict, fallback: str) -> str:
    from modelgram.schemas.collada.scene import own_name
    return own_name(el, el.get("@id") or fallback)


def camera_of(el: dict) -> Camera:
    common = first(first(el, "optics"), "technique_common")
    persp, ortho = first(common, "perspective"), first(common, "orthographic")
    cam = Camera(_name(el, "camera"), metadata={"collada_id": el.get("@id")})
    kind = persp if persp is not None else ortho
    if kind is None:
        cam.metadata["collada_unread"] = "no technique_common projection"
        return cam
    values = {k: _number(first(kind, k)) for k in ("xfov", "yfov", "xmag", "ymag",
                                                   "aspect_ratio", "znear", "zfar")}
    cam.near, cam.far, aspect = values["znear"], values["zfar"], values["aspect_ratio"]
    if persp is not None:
        x, y = values["xfov"], values["yfov"]
        if x and y and not aspect:
            aspect = math.tan(math.radians(x) / 2) / math.tan(math.radians(y) / 2)
        if y is None and x is not None and aspect:
            y = math.degrees(2 * math.atan(math.tan(math.radians(x) / 2) / aspect))
        cam.fov_y = math.radians(y) if y is not None else None
        cam.metadata.update({k: values[k] for k in ("xfov", "yfov") if values[k] is not None})
    else:
        cam.projection = "orthographic"
        x, y = values["xmag"], values["ymag"]
        if x and y and not aspect:
            aspect = x / y
        if y is None and x is not None and aspect:
            y = x / aspect
        cam.ortho_height = 2 * y if y is not None else None
        cam.metadata.update({k: values[k] for k in ("xmag", "ymag") if values[k] is not None})
    cam.aspect = aspect
    return cam


def light_of(el: dict) -> Light:
    common = first(el, "technique_common")
    kind = next((k for k in LIGHT_KINDS if first(common, k) is not None), None)
    light = Light(_name(el, "light"), metadata={"collada_id": el.get("@id")})
    if kind is None:
        light.metadata["collada_unread"] = "no technique_common light"
        return light
    body = first(common, kind)
    light.kind = kind
    colour = (first(body, "color") or {}).get("#text")
    try:
        c = [float(v) for v in (colour.split() if isinstance(colour, str) else
                                np.asarray(colour).reshape(-1))]
        if len(c) >= 3:
            light.color = (c[0], c[1], c[2])
    except (TypeError, ValueError):
        pass
    for k in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation",
              "falloff_exponent"):
        v = _number(first(body, k))
        if v is not None:
            light.metadata[k] = v
    angle = _number(first(body, "falloff_angle"))
    if kind == "spot":
        light.metadata["falloff_angle"] = 180.0 if angle is None else angle
        light.outer_cone = math.radians(light.metadata["falloff_angle"]) / 2
    return light


def library(data: dict, ids: dict, scene: Scene) -> tuple[dict, dict]:
    """Every library camera and light into the scene, in order; id -> index of each."""
    cameras, lights = {}, {}
    for lib in items(data, "library_cameras"):
        for el in items(lib, "camera"):
            cameras.setdefault(el.get("@id"), len(scene.cameras))
            scene.cameras.append(camera_of(el))
    for lib in items(data, "library_lights"):
        for el in items(lib, "light"):
            lights.setdefault(el.get("@id"), len(scene.lights))
            scene.lights.append(light_of(el))
    return cameras, lights


def place(scene: Scene, node: int, tag: str, el: dict, index: dict) -> None:
    """An instance_camera / instance_light on the node (a second one: a child node)."""
    found = index.get(fragment(el.get("@url")) or "")
    attr = "camera" if tag == "instance_camera" else "light"
    if found is None:
        scene.nodes[node].metadata.setdefault("collada_unread", []).append(
            f"{tag} {el.get('@url')!r} not in this document")
        return
    holder = scene.nodes[node]
    if getattr(holder, attr) is not None:
        thing = (scene.cameras if attr == "camera" else scene.lights)[found]
        scene.nodes.append(Node(f"{holder.name}-{thing.name}", parent=node,
                                metadata={"collada_instance": tag}))
        holder = scene.nodes[-1]
    setattr(holder, attr, found)
