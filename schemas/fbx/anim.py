"""FBX animation -> the scene's Animations: 7.x stacks, layers, curve nodes and curves, and the
6.x (5.x) Takes; each animated Model's Lcl Translation / Rotation / Scaling resampled at the
union of its curves' key times into a NodeChannel (a bone's in its parent bone's space, in the
skeleton's), and blend shape channels' DeformPercent into MorphChannels.

7.x: `AnimationStack` <- `AnimationLayer` <- `AnimationCurveNode` (OO), the curve node -> the
animated object (OP, the property: "Lcl Translation"), `AnimationCurve` -> the curve node (OP,
the component: "d|X"). A curve: `KeyTime` (ticks, 46186158000 a second), `KeyValueFloat`,
`KeyAttrFlags` / `KeyAttrDataFloat` (4 floats an attribute: right slope, next key's left slope,
their weights packed as two 16-bit ten-thousandths in the bits of the third, velocities) /
`KeyAttrRefCount` (how many keys in a row share an attribute).
6.x: `Takes/Take/Model/Channel "Transform"/Channel "T"/Channel "X"` with `Key: time, value,
interpolation, [its parameters] ...` (`U` cubic: `s` and two slopes, a weight mode `n`, `a`
(two weights), `r` (one); `L` linear; `C` constant and its mode).
Curves evaluate as ufbx does (ufbx.c `ufbx_evaluate_curve`: constant, linear, or a cubic
Bezier whose control points lie a weight of the interval from each key, along its slope; the
curve's parameter found by Newton's method). Facts and decisions: spec_notes/fbx.md
("Animation").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modelgram.runtime.scene import Animation, MorphChannel, NodeChannel, Scene
from modelgram.runtime.scene.transforms import decompose_transforms, quaternions_from_matrices
from modelgram.schemas.fbx.scene import (
    _array, _kid, _kids, _numbers, model_rotation, model_transform, properties,
)

KTIME_SECOND = 46186158000
CONSTANT, CONSTANT_NEXT, LINEAR, CUBIC = 0, 1, 2, 3
TRANSFORMS = ("Lcl Translation", "Lcl Rotation", "Lcl Scaling")
LEGACY = {"T": "Lcl Translation", "R": "Lcl Rotation", "S": "Lcl Scaling"}
AXES = "XYZ"
# GlobalSettings TimeMode -> frames a second (FbxTime::EMode; 14 is CustomFrameRate)
FRAME_RATES = (24.0, 120.0, 100.0, 60.0, 50.0, 48.0, 30.0, 30.0, 30 / 1.001, 30 / 1.001, 25.0,
               24.0, 1000.0, 24 / 1.001, None, 96.0, 72.0, 60 / 1.001, 120 / 1.001)


@dataclass
class Curve:
    """One animated number: key times (seconds), values, each key's interpolation to the
    next, and its tangents (dx seconds, dy value) to the left and right, as ufbx keeps them."""

    times: np.ndarray
    values: np.ndarray
    interpolation: np.ndarray
    right: np.ndarray            # (n, 2)
    left: np.ndarray             # (n, 2)


# KeyAttrFlags bits (FbxAnimCurveDef): interpolation, tangent mode, weights
CONSTANT_BIT, LINEAR_BIT, CUBIC_BIT = 0x2, 0x4, 0x8
NEXT_BIT, TCB_BIT, USER_BIT = 0x100, 0x200, 0x400      # 0x100 is also "auto" for cubic keys
CLAMP_BIT, TIME_INDEPENDENT_BIT, CLAMP_PROGRESSIVE_BIT = 0x1000, 0x2000, 0x4000
WEIGHTED_RIGHT_BIT, WEIGHTED_NEXT_LEFT_BIT = 0x1000000, 0x2000000
THIRD = 1 / 3


class Keys:
    """Per-key arrays of one curve while its tangents are solved: times, values, and the
    neighbours' (a key without one has itself there)."""

    def __init__(self, times: np.ndarray, values: np.ndarray):
        self.t, self.v = times, values
        n = len(times)
        self.has_prev, self.has_next = np.arange(n) > 0, np.arange(n) < n - 1
        self.t0, self.v0 = np.r_[times[:1], times[:-1]], np.r_[values[:1], values[:-1]]
        self.t1, self.v1 = np.r_[times[1:], times[-1:]], np.r_[values[1:], values[-1:]]

    def secant(self) -> np.ndarray:
        """(v1 - v) / (t1 - t) toward the next key (0 for the last)."""
        return _ratio(self.v1 - self.v, self.t1 - self.t)


def _ratio(a, b):
    with np.errstate(all="ignore"):
        return np.where(b != 0, a / np.where(b != 0, b, 1), 0.0)


def _clamp_progressive(k: Keys, slope, reach_left, reach_right):
    """The slope limited so the tangent overshoots neither neighbour within its reach."""
    sign = np.where(slope >= 0, 1.0, -1.0)
    most_left = _ratio(sign * (k.v - k.v0), reach_left * (k.t - k.t0))
    most_right = _ratio(sign * (k.v1 - k.v), reach_right * (k.t1 - k.t))
    most = np.minimum(np.where(most_left > 0, most_left, 0), np.where(most_right > 0, most_right,
                                                                      0))
    return sign * np.minimum(sign * slope, most)


def auto_tangent(k: Keys, bias, bits, reach_left, reach_right):
    """An inner key's auto slope (ufbx's ufbxi_solve_auto_tangent, after the FBX SDK): the
    neighbours' secant; time-dependent keys blend it with the one-sided secants and lean a
    bias percent toward one side; clamped keys at an extremum are flat; progressive clamping
    keeps the tangent inside both neighbours."""
    slope = _ratio(k.v1 - k.v0, k.t1 - k.t0)
    incoming, outgoing = _ratio(k.v - k.v0, k.t - k.t0), k.secant()
    delta = _ratio(k.t - k.t0, k.t1 - k.t0)
    blended = slope * 0.5 + (incoming * (1 - delta) + outgoing * delta) * 0.5
    weight = np.abs(bias) / 100
    target = np.where(bias > 0, outgoing, incoming)
    pull = target - blended
    leaned = np.where(weight > 0.0001, blended * (1 - weight) + target * weight, blended)
    excess = weight - 5
    towards = np.where(np.abs(pull) > 0.00001, pull, bias)
    leaned = leaned + np.where((weight > 0.0001) & (excess > 0),
                               excess * excess * np.where(towards > 0, 1.0, -1.0) * 40, 0.0)
    slope = np.where((bits & TIME_INDEPENDENT_BIT) != 0, slope, leaned)
    slope = np.where((bits & CLAMP_PROGRESSIVE_BIT) != 0,
                     _clamp_progressive(k, slope, reach_left, reach_right), slope)
    flat = ((bits & CLAMP_BIT) != 0) & (np.minimum(np.abs(k.v0 - k.v), np.abs(k.v1 - k.v)) <= 0)
    return np.where(flat, 0.0, slope)


def edge_tangent(k: Keys, bias, bits):
    """An end key's auto slope: its one segment's (flat when progressively clamped)."""
    t0, t1 = np.where(k.has_prev, k.t0, k.t), np.where(k.has_prev, k.t, k.t1)
    v0, v1 = np.where(k.has_prev, k.v0, k.v), np.where(k.has_prev, k.v, k.v1)
    slope = _ratio(v1 - v0, t1 - t0)
    excess = np.abs(bias) / 100 - 5
    slope = slope + np.where(((bits & TIME_INDEPENDENT_BIT) == 0) & (excess > 0),
                             excess * excess * np.where(bias > 0, 1.0, -1.0) * 40, 0.0)
    flat = ((bits & CLAMP_PROGRESSIVE_BIT) != 0) | (((bits & CLAMP_BIT) != 0) & (v1 == v0))
    return np.where(flat, 0.0, slope)


def _curve(k: Keys, interpolation, left, right, reach_left, reach_right) -> Curve:
    """The curve of keys with their slopes and reaches (the weights: a fraction of the
    interval on each side)."""
    out_right = np.stack([reach_right * (k.t1 - k.t), np.zeros(len(k.t))], 1)
    out_right[:, 1] = right * out_right[:, 0]
    out_left = np.stack([reach_left * (k.t - k.t0), np.zeros(len(k.t))], 1)
    out_left[:, 1] = left * out_left[:, 0]
    return Curve(k.t, k.v, interpolation.astype(np.int8), out_right, out_left)


def _bits(node: dict | None) -> np.ndarray:
    """KeyAttrDataFloat as the uint32 bits of its float32s (the third of each holds packed
    weights; ASCII writes those bits as integers)."""
    values = (node or {}).get("values") or []
    if len(values) == 1 and isinstance(values[0][1], np.ndarray):
        a = np.asarray(values[0][1])
    else:
        a = np.array([v[1] for v in values if isinstance(v[1], (int, float))])
    if a.dtype.kind in "iu":
        return a.astype(np.int64).astype(np.uint32)
    return np.ascontiguousarray(a, dtype=np.float32).reshape(-1).view(np.uint32)


def read_curve(obj: dict) -> Curve | str:
    """A 7.x AnimationCurve, or why it cannot be read. Each key takes its attribute (runs of
    KeyAttrRefCount): constant (0x100: the next key's value), linear, or cubic with the
    stored right slope and the previous key's stored next-left slope (user tangents, 0x400),
    solved from the neighbours otherwise (auto), or TCB (0x200: tension, continuity and bias
    stored); weights from the packed third float where flagged, else 1/3."""
    ticks = _array(_kid(obj, "KeyTime"), np.int64)
    values = _array(_kid(obj, "KeyValueFloat"), np.float64)
    if not len(values):
        values = _array(_kid(obj, "KeyValueDouble"), np.float64)
    if len(values) != len(ticks):
        return f"{len(ticks)} key times, {len(values)} values"
    if not len(ticks):
        return "no keys"
    times = ticks / KTIME_SECOND
    if (np.diff(times) < 0).any():
        return "key times not ascending"
    flags = _array(_kid(obj, "KeyAttrFlags"), np.int64)
    data = _bits(_kid(obj, "KeyAttrDataFloat"))
    refs = _array(_kid(obj, "KeyAttrRefCount"), np.int64)
    n = len(times)
    k = Keys(times, values)
    if not len(flags):
        bits, stored = np.full(n, LINEAR_BIT, np.int64), np.zeros((n, 4), np.uint32)
    else:
        refs = np.clip(refs[:len(flags)], 0, n) if len(refs) else np.zeros(0, np.int64)
        attr = np.repeat(np.arange(len(refs)), refs)[:n]
        attr = np.concatenate([attr, np.full(n - len(attr), len(flags) - 1)]).astype(np.int64)
        bits = flags[attr]
        table = np.zeros((len(flags), 4), np.uint32)
        whole = min(len(data) // 4, len(flags))
        table[:whole] = data[:4 * whole].reshape(-1, 4)
        stored = table[attr]
    floats = stored.view(np.float32).astype(np.float64)
    constant, cubic = (bits & CONSTANT_BIT) != 0, (bits & CUBIC_BIT) != 0
    cubic &= ~constant
    interpolation = np.where(constant, np.where((bits & NEXT_BIT) != 0, CONSTANT_NEXT, CONSTANT),
                             np.where(cubic, CUBIC, LINEAR))
    packed = stored[:, 2].astype(np.int64)
    weighted = cubic & ((bits & (WEIGHTED_RIGHT_BIT | WEIGHTED_NEXT_LEFT_BIT)) != 0)
    reach_right = np.where(weighted & ((bits & WEIGHTED_RIGHT_BIT) != 0),
                           (packed & 0xFFFF) * 0.0001, THIRD)
    next_reach = np.where(weighted & ((bits & WEIGHTED_NEXT_LEFT_BIT) != 0),
                          (packed >> 16) * 0.0001, THIRD)
    right, next_left = floats[:, 0].copy(), floats[:, 1].copy()
    secant = k.secant()
    right = np.where(constant, 0.0, np.where(cubic, right, secant))
    next_left = np.where(constant, 0.0, np.where(cubic, next_left, secant))
    tcb = cubic & ((bits & TCB_BIT) != 0)
    if tcb.any():
        incoming = np.where(k.has_prev, _ratio(k.v - k.v0, k.t - k.t0), 0.0)
        outgoing = np.where(k.has_next, secant, 0.0)
        tension, continuity, bias = floats[:, 0], floats[:, 1], floats[:, 2]
        factor = np.where(k.has_prev & k.has_next, 0.5, 1.0) * (1 - tension)
        tcb_left = factor * ((1 + bias) * (1 - continuity) * incoming +
                             (1 - bias) * (1 + continuity) * outgoing)
        tcb_right = factor * ((1 + bias) * (1 + continuity) * incoming +
                              (1 - bias) * (1 - continuity) * outgoing)
        next_left = np.where(tcb, 0.0, next_left)
        next_reach = np.where(tcb, THIRD, next_reach)
    left = np.r_[0.0, next_left[:-1]]             # the previous key's next-left slope
    reach_left = np.r_[THIRD, next_reach[:-1]]
    solved = cubic & ~tcb & ((bits & USER_BIT) == 0)
    if solved.any():
        inner = k.has_prev & k.has_next
        together = np.abs(left + right) <= 0.0001
        both = auto_tangent(k, right, bits, reach_left, reach_right)
        apart_left = auto_tangent(k, -left, bits, reach_left, reach_right)
        edge = edge_tangent(k, np.where(k.has_prev, -left, right), bits)
        edge = np.where(k.has_prev | k.has_next, edge, 0.0)
        new_left = np.where(inner, np.where(together, both, apart_left), edge)
        new_right = np.where(inner, both, edge)
        left, right = np.where(solved, new_left, left), np.where(solved, new_right, right)
    if tcb.any():
        left, right = np.where(tcb, tcb_left, left), np.where(tcb, tcb_right, right)
    return _curve(k, interpolation, left, right, reach_left, reach_right)


# 6.x cubic keys: the slope mode's count of numbers, whether it is solved automatically, and
# how many weight entries follow (by KeyVer: <= 4004 first, else second); ufbx's table
SLOPE_MODES = {"s": (2, False, (1, 1)), "b": (2, False, (1, 1)), "a": (0, True, (0, 1)),
               "p": (2, True, (1, 2)), "q": (2, True, (1, 2)), "t": (3, True, (0, 0)),
               "d": (1, True, (1, 1))}


def _legacy_keys(values: list, key_ver: int = 4005) -> Curve | str:
    """A 6.x `Key:` list (numbers and interpolation letters) as a curve, vectorised: a key
    starts where two numbers precede one of U, L, C; `U` (cubic) is followed by a slope mode
    (SLOPE_MODES) and its numbers, then weight entries: `n` or `c` (1/3 each), `a` (right
    and next-left weights), `r` (right), `l` (next-left). Automatic slopes are solved as
    ufbx does for takes (progressively clamped, time independent; none at the ends)."""
    if not values:
        return "no keys"
    text = np.array([v if isinstance(v, str) else "" for v in values], dtype=object)
    number = np.array([isinstance(v, (int, float)) and not isinstance(v, bool) for v in values])
    nums = np.array([float(v) if n else 0.0 for v, n in zip(values, number)])
    n = len(values)
    mode = np.isin(text, ["U", "L", "C"])
    start = np.flatnonzero(number[:-2] & number[1:-1] & mode[2:]) if n >= 3 else \
        np.zeros(0, np.int64)
    if not len(start):
        return "no keys in the Key list"
    if (np.diff(start) < 3).any():
        return "keys overlap in the Key list"

    def at(offset):
        return np.minimum(start + offset, n - 1)
    times = nums[start] / KTIME_SECOND
    if (np.diff(times) < 0).any():
        return "key times not ascending"
    k = Keys(times, nums[at(1)])
    kind, slope_mode = text[at(2)], text[at(3)]
    cubic = kind == "U"
    unknown = sorted(set(slope_mode[cubic]) - set(SLOPE_MODES))
    if unknown:
        return f"slope mode {unknown[0]!r} unknown"
    interpolation = np.where(cubic, CUBIC, np.where(kind == "L", LINEAR, CONSTANT))
    if key_ver >= 4004:
        interpolation[(kind == "C") & (slope_mode == "n")] = CONSTANT_NEXT
    spec = [SLOPE_MODES.get(m, (0, False, (0, 0))) for m in slope_mode]
    counts = np.array([c for c, _, _ in spec])
    automatic = cubic & np.array([a for _, a, _ in spec])
    weighs = cubic & (np.array([w[0 if key_ver <= 4004 else 1] for _, _, w in spec]) > 0)
    if key_ver == 4003:
        weighs &= automatic
    given = cubic & ~automatic
    right = np.where(given, nums[at(4)], 0.0)
    next_left = np.where(given, nums[at(5)], 0.0)
    w = start + 4 + counts                         # the first weight entry
    weight_mode = np.where(weighs, text[np.minimum(w, n - 1)], "n")
    first, second = nums[np.minimum(w + 1, n - 1)], nums[np.minimum(w + 2, n - 1)]
    reach_right = np.where(np.isin(weight_mode, ["a", "r"]), first, THIRD)
    next_reach = np.where(weight_mode == "a", second, np.where(weight_mode == "l", first, THIRD))
    secant = k.secant()
    right = np.where(kind == "L", secant, right)
    next_left = np.where(kind == "L", secant, next_left)
    left, reach_left = np.r_[0.0, next_left[:-1]], np.r_[THIRD, next_reach[:-1]]
    if automatic.any():
        bits = np.full(len(start), CLAMP_PROGRESSIVE_BIT | TIME_INDEPENDENT_BIT, np.int64)
        solved = auto_tangent(k, np.zeros(len(start)), bits, reach_left, reach_right)
        solved = np.where(k.has_prev & k.has_next, solved, 0.0)
        right = np.where(automatic, solved, right)
        left = np.where(automatic, solved, left)
    return _curve(k, interpolation, left, right, reach_left, reach_right)


def _bezier_parameter(p1, p2, x0):
    """The t at which the Bezier x(t) (control x 0, p1, p2, 1) is x0: Newton's method as
    ufbx's ufbxi_find_cubic_bezier_t (three steps, then up to eight more to 4 ulp)."""
    a, b, c = 3 * p1 - 3 * p2 + 1, 3 * p2 - 6 * p1, 3 * p1
    t = x0.copy()
    done = np.zeros(len(t), bool)
    for i in range(11):
        x = ((a * t + b) * t + c) * t - x0
        d = (3 * a * t + 2 * b) * t + c
        step = np.divide(x, d, out=np.zeros_like(x), where=(d != 0) & ~done)
        t = t - step
        if i >= 2 and i % 2 == 0:
            done |= np.abs(x) <= 8.881784197001252e-16
    return t


def evaluate(curve: Curve, at: np.ndarray) -> np.ndarray:
    """The curve's values at times `at` (held before the first key and after the last)."""
    kt, v = curve.times, curve.values
    if len(kt) == 1:
        return np.full(len(at), v[0])
    hi = np.clip(np.searchsorted(kt, at, side="right"), 1, len(kt) - 1)
    lo = hi - 1
    span = kt[hi] - kt[lo]
    u = np.clip(np.divide(at - kt[lo], span, out=np.zeros_like(at), where=span > 0), 0, 1)
    kind = curve.interpolation[lo]
    out = v[lo] + (v[hi] - v[lo]) * u
    out = np.where(kind == CONSTANT, v[lo], np.where(kind == CONSTANT_NEXT, v[hi], out))
    cubic = (kind == CUBIC) & (span > 0)
    if cubic.any():
        s = span[cubic]
        x1 = curve.right[lo[cubic], 0] / s
        x2 = 1 - curve.left[hi[cubic], 0] / s
        t = _bezier_parameter(x1, x2, u[cubic])
        y0, y3 = v[lo[cubic]], v[hi[cubic]]
        y1 = y0 + curve.right[lo[cubic], 1]
        y2 = y3 - curve.left[hi[cubic], 1]
        w = 1 - t
        out[cubic] = w ** 3 * y0 + 3 * (w * w * t * y1 + w * t * t * y2) + t ** 3 * y3
    out[at <= kt[0]] = v[0]
    out[at >= kt[-1]] = v[-1]
    exact = np.searchsorted(kt, at)
    hit = (exact < len(kt)) & (kt[np.minimum(exact, len(kt) - 1)] == at)
    out[hit] = v[exact[hit]]
    return out


@dataclass
class Property:
    """An animated property of one object in one stack: its components' curves (None where
    a component has none) and defaults (the curve node's `d|X`, else the object's value)."""

    curves: list
    defaults: np.ndarray

    def times(self) -> np.ndarray:
        found = [c.times for c in self.curves if c is not None]
        return np.unique(np.concatenate(found)) if found else np.zeros(0)

    def at(self, times: np.ndarray) -> np.ndarray:
        return np.stack([evaluate(c, times) if c is not None else np.full(len(times), d)
                         for c, d in zip(self.curves, self.defaults)], -1)


def frame_rate(metadata: dict, records: list) -> float | None:
    """GlobalSettings' TimeMode (14: CustomFrameRate), else 5.x / 6.x `Settings: {FrameRate:
    "30"}` (top level or in Version5), else 24 (TimeMode 0, the default, as ufbx)."""
    mode = metadata.get("fbx_TimeMode")
    if not isinstance(mode, (int, float)) or isinstance(mode, bool) or not np.isfinite(mode):
        settings = [r for r in records if r.get("name") == "Settings"] + [
            c for r in records if r.get("name") == "Version5" for c in _kids(r, "Settings")]
        for found in settings:
            try:
                rate = float(_first(_kid(found, "FrameRate")))
            except (TypeError, ValueError):
                continue
            if np.isfinite(rate) and rate > 0:
                return rate
        return FRAME_RATES[0]
    mode = int(mode)
    if mode == 14:
        rate = metadata.get("fbx_CustomFrameRate")
        return float(rate) if isinstance(rate, (int, float)) and rate > 0 else None
    return FRAME_RATES[mode] if 0 <= mode < len(FRAME_RATES) else FRAME_RATES[0]


class Stack:
    """One animation being gathered: its name, start and stop (seconds, or None), and each
    animated (object key, property) with its Property."""

    def __init__(self, name: str, start, stop):
        self.name, self.start, self.stop = name, start, stop
        self.properties: dict = {}


def stacks_7x(objects: dict, order: list, links: list, unread: list) -> list[Stack]:
    """7.x stacks: each AnimationStack's layers (OO), their curve nodes (OO), each curve
    node's animated objects and properties (OP) and its components' curves (OP `d|X`, in X
    Y Z order); a property animated in two layers is read from the first (noted)."""
    down: dict = {}
    for kind, child, parent, prop in links:
        down.setdefault(parent, []).append((child, kind, prop))
    up_prop: dict = {}                 # curve node -> [(target, property)]
    for kind, child, parent, prop in links:
        if kind == "OP" and objects.get(child, ("",))[0] == "AnimationCurveNode":
            up_prop.setdefault(child, []).append((parent, str(prop or "")))
    curves: dict = {}
    out = []
    for key in order:
        tag, _, name, obj = objects[key]
        if tag != "AnimationStack":
            continue
        props = properties(obj)
        ticks = [props.get(k, [None])[0] for k in ("LocalStart", "LocalStop")]
        start, stop = (t / KTIME_SECOND if isinstance(t, (int, float)) else None for t in ticks)
        stack = Stack(name, start, stop)
        layers = [c for c, kind, _ in down.get(key, []) if objects.get(c, ("",))[0] ==
                  "AnimationLayer"]
        for depth, layer in enumerate(layers):
            for node_key, kind, _ in down.get(layer, []):
                if objects.get(node_key, ("",))[0] != "AnimationCurveNode":
                    continue
                node_props = properties(objects[node_key][3])
                for target, prop in up_prop.get(node_key, []):
                    if (target, prop) in stack.properties:
                        unread.append(f"animation {name!r}: {prop} of {target} in layer "
                                      f"{depth}: only the first layer's is read")
                        continue
                    wired = {str(p): c for c, k, p in reversed(down.get(node_key, []))
                             if k == "OP" and objects.get(c, ("",))[0] == "AnimationCurve"}
                    components = sorted(dict.fromkeys(
                        [k for k in node_props if k.startswith("d|")] + list(wired)),
                        key=lambda c: AXES.find(c[2:]) if c[2:] in AXES and len(c) == 3
                        else 3)
                    found, defaults = [], []
                    for component in components:
                        value = [x for x in node_props.get(component, [])
                                 if isinstance(x, (int, float))]
                        defaults.append(float(value[0]) if value else np.nan)
                        curve = wired.get(component)
                        if curve is not None and curve not in curves:
                            curves[curve] = read_curve(objects[curve][3])
                            if isinstance(curves[curve], str):
                                unread.append(f"animation curve {curve}: {curves[curve]}: "
                                              "not read")
                        c = curves.get(curve)
                        found.append(c if isinstance(c, Curve) else None)
                    stack.properties[(target, prop)] = Property(found, np.array(defaults))
        out.append(stack)
    return out


def stacks_6x(records: list, objects: dict, unread: list, version=None) -> list[Stack]:
    """6.x (and 5.x) Takes: each Take a stack, each Model's `Channel: "Transform"` its
    T / R / S; KeyVer by channel, else by the file's version (before 5000: 4003, before
    6000: 4004, else 4005, as ufbx)."""
    version = version if isinstance(version, int) else 6100
    default_ver = 4003 if version < 5000 else 4004 if version < 6000 else 4005
    out = []
    for takes in (r for r in records if r.get("name") == "Takes"):
        for take in _kids(takes, "Take"):
            name = str(_first(take) or "")
            local = [v[1] for v in (_kid(take, "LocalTime") or {}).get("values") or []]
            start, stop = ((local[0] / KTIME_SECOND, local[1] / KTIME_SECOND)
                           if len(local) == 2 and all(isinstance(t, int) for t in local)
                           else (None, None))
            stack = Stack(name, start, stop)
            for model in _kids(take, "Model"):
                target = _first(model)
                if target not in objects:
                    continue
                for transform in (c for c in _kids(model, "Channel") if _first(c) == "Transform"):
                    for channel in _kids(transform, "Channel"):
                        prop = LEGACY.get(_first(channel))
                        if prop is None:
                            continue
                        found, defaults = [], []
                        for axis in AXES:
                            c = next((a for a in _kids(channel, "Channel") if _first(a) == axis),
                                     None)
                            default = _first(_kid(c, "Default")) if c is not None else None
                            defaults.append(float(default) if isinstance(default, (int, float))
                                            else np.nan)
                            keys = _kid(c, "Key") if c is not None else None
                            ver = _first(_kid(c, "KeyVer")) if c is not None else None
                            curve = _legacy_keys([_value(v) for v in keys["values"]],
                                                 ver if isinstance(ver, int) and ver > 0
                                                 else default_ver) \
                                if keys is not None else None
                            if isinstance(curve, str):
                                unread.append(f"take {name!r}: {target} {prop} {axis}: "
                                              f"{curve}: not read")
                                curve = None
                            found.append(curve)
                        if any(c is not None for c in found):
                            stack.properties[(target, prop)] = Property(found,
                                                                        np.array(defaults))
            out.append(stack)
    return out


def _value(v):
    x = v[1]
    return x.decode("latin-1") if isinstance(x, (bytes, bytearray)) else x


def _first(node):
    values = (node or {}).get("values") or []
    return _value(values[0]) if values else None


# ---------------------------------------------------------------------------------------------
# into the scene

def _values_at(stack: Stack, key, props: dict, times: np.ndarray) -> dict:
    """{property: (len(times), 3) values} of the model's animated transform properties; a
    component without a curve takes its default (the curve node's, else the model's)."""
    out = {}
    for prop in TRANSFORMS:
        found = stack.properties.get((key, prop))
        if found is None:
            continue
        own = _numbers(props, prop, 3, np.ones(3) if prop == "Lcl Scaling" else np.zeros(3))
        defaults = found.defaults
        if len(defaults) != 3:
            continue
        filled = Property(found.curves, np.where(np.isfinite(defaults), defaults, own))
        out[prop] = filled.at(times)
    return out


def _model_times(stack: Stack, key) -> np.ndarray:
    found = [stack.properties[(key, p)].times() for p in TRANSFORMS
             if (key, p) in stack.properties and len(stack.properties[(key, p)].defaults) == 3]
    return np.unique(np.concatenate(found)) if found else np.zeros(0)


def _bones(scene: Scene, node_of: dict) -> dict:
    """model key -> (skeleton, bone) for every Model that is a bone (skins mark them)."""
    return {key: scene.nodes[i].metadata["fbx_bone"] for key, i in node_of.items()
            if "fbx_bone" in scene.nodes[i].metadata}


def animations(scene: Scene, records: list, objects: dict, order: list, links: list,
               node_of: dict, props_of, morphs: dict, unread: list) -> None:
    """Every stack (7.x) or take (6.x) with something mapped is an Animation; the scene's
    times start at the stack's LocalStart (kept in metadata `fbx_animation_starts`)."""
    stacks = stacks_7x(objects, order, links, unread) if any(
        objects[k][0] == "AnimationStack" for k in order) else stacks_6x(records, objects, unread,
                                                         scene.metadata.get("fbx_version"))
    rate = frame_rate(scene.metadata, records)
    bones = _bones(scene, node_of)
    model_of = {i: k for k, i in node_of.items()}
    starts = []
    for stack in stacks:
        animated = list(dict.fromkeys(k for k, p in stack.properties if p in TRANSFORMS
                                      and k in node_of))
        times_of = {k: _model_times(stack, k) for k in animated}
        animated = [k for k in animated if len(times_of[k])]
        start = stack.start if stack.start is not None else 0.0
        channels: list = []
        for key in animated:
            channels.append(_node_channel(scene, stack, key, times_of, node_of, model_of,
                                          bones, props_of, start))
        channels += _morph_channels(stack, morphs, objects, start)
        mapped = {(k, p) for k in animated for p in TRANSFORMS} | {
            (k, "DeformPercent") for k in morphs}
        skipped = sorted({p for (k, p), prop in stack.properties.items()
                          if (k, p) not in mapped and prop.times().size})
        if skipped:
            unread.append(f"animation {stack.name!r}: animated {', '.join(skipped)} not mapped")
        if not channels:
            continue
        keys = np.concatenate([c.times for c in channels])
        if stack.stop is not None and stack.start is not None and stack.stop > stack.start:
            duration = stack.stop - stack.start
        else:
            duration = max(float(keys.max()) - (0.0 if stack.start is not None else
                                                float(keys.min())), 0.0)
        if stack.start is None:               # no start given: the keys' span from the first
            shift = float(keys.min())
            for c in channels:
                c.times = c.times - shift
            start = shift
        scene.animations.append(Animation(stack.name, duration, channels, frame_rate=rate))
        starts.append(start)
    if starts:
        scene.metadata["fbx_animation_starts"] = starts


def _local(scene: Scene, stack: Stack, key, times, node_of, props_of) -> np.ndarray:
    """(len(times), 4, 4) local matrices of a model in the stack (its static transform where
    nothing of it is animated)."""
    values = _values_at(stack, key, props_of(key), times)
    if not values:
        return np.broadcast_to(scene.nodes[node_of[key]].transform, (len(times), 4, 4))
    return np.broadcast_to(model_transform(props_of(key), values), (len(times), 4, 4))


def _node_channel(scene, stack, key, times_of, node_of, model_of, bones, props_of, start):
    """A model's channel: its local transform as T, R (Rpre * R * Rpost^-1) and S; a bone's in
    its parent bone's space (the models between them composed in, at the union of their
    key times)."""
    props = props_of(key)
    if key not in bones:
        times = times_of[key]
        values = _values_at(stack, key, props, times)
        matrices = model_transform(props, values)
        scales = values.get("Lcl Scaling", np.broadcast_to(
            _numbers(props, "Lcl Scaling", 3, np.ones(3)), (len(times), 3)))
        rotations = quaternions_from_matrices(np.broadcast_to(
            model_rotation(props, values), (len(times), 3, 3)))
        return NodeChannel("node", node_of[key], times - start,
                           np.broadcast_to(matrices[..., :3, 3], (len(times), 3)).copy(),
                           rotations, np.array(scales, np.float64))
    skeleton, bone = bones[key]
    parent_bone = scene.skeletons[skeleton].bones[bone].parent
    stop = next((i for i, n in enumerate(scene.nodes)
                 if n.metadata.get("fbx_bone") == (skeleton, parent_bone)), None)
    chain, at = [], node_of[key]
    while at >= 0 and at != stop:
        chain.append(at)
        at = scene.nodes[at].parent
    found = [times_of[model_of[i]] for i in chain if model_of.get(i) in times_of]
    times = np.unique(np.concatenate(found))
    matrix = np.broadcast_to(np.eye(4), (len(times), 4, 4))
    for i in chain:                           # from the bone up: parent @ ... @ bone
        matrix = _local(scene, stack, model_of[i], times, node_of, props_of) @ matrix \
            if i in model_of else scene.nodes[i].transform @ matrix
    t, q, s = decompose_transforms(matrix)
    return NodeChannel("bone", bone, times - start, t, q, s, skeleton=skeleton)


def _morph_channels(stack: Stack, morphs: dict, objects: dict, start: float) -> list:
    """A MorphChannel for each mesh with an animated blend shape channel: weights (t, its
    targets) = DeformPercent / 100 at the union of its channels' key times (a channel not
    animated keeps its DeformPercent)."""
    by_mesh: dict = {}
    for channel, targets in morphs.items():
        found = stack.properties.get((channel, "DeformPercent"))
        if found is None or not found.times().size:
            continue
        for mesh, target in targets:
            by_mesh.setdefault(mesh, []).append((target, found))
    out = []
    for mesh, animated in by_mesh.items():
        times = np.unique(np.concatenate([p.times() for _, p in animated]))
        count = 1 + max(t for targets in morphs.values() for m, t in targets if m == mesh)
        weights = np.zeros((len(times), count))
        for channel, targets in morphs.items():
            for m, t in targets:
                if m == mesh:
                    weights[:, t] = _static_percent(objects.get(channel)) / 100
        for target, prop in animated:
            weights[:, target] = prop.at(times)[:, 0] / 100
        out.append(MorphChannel(mesh, times - start, weights=weights))
    return out


def _static_percent(obj) -> float:
    value = _numbers(properties(obj[3]) if obj else {}, "DeformPercent", 1)
    return float(value[0]) if value is not None else 0.0
