"""Triangulation (runtime/scene/topology.py triangulate): every polygon at once, ear clipping in
numpy rounds with no loop over one polygon's corners. Property tests on the shapes that break
naive clipping: stars (every other corner reflex), combs (slabs of corners made straight once
the teeth are gone), straight sides, and many polygons of different sizes together, each in any
plane and winding. A triangulation of a simple polygon has k - 2 triangles, each turning the
polygon's way, whose areas add up to the polygon's."""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from modelgram.runtime.scene import topology


def newell(points: np.ndarray) -> np.ndarray:
    nxt = np.roll(points, -1, axis=0)
    return 0.5 * np.cross(points, nxt).sum(axis=0)


def assert_triangulates(polygons: list[np.ndarray]):
    sizes = np.array([len(p) for p in polygons])
    points = np.concatenate(polygons)
    tris, owner = topology.triangulate(sizes, np.arange(len(points)), points)
    assert np.array_equal(np.bincount(owner, minlength=len(sizes)), sizes - 2)
    assert np.all(np.diff(owner) >= 0)                       # in the polygons' order
    starts = np.cumsum(sizes) - sizes
    for i, polygon in enumerate(polygons):
        mine = tris[owner == i]
        assert ((mine >= starts[i]) & (mine < starts[i] + sizes[i])).all()
        normal = newell(polygon)
        area = np.linalg.norm(normal)
        a, b, c = (points[mine[:, k]] for k in range(3))
        signed = np.cross(b - a, c - a) @ (normal / area) / 2
        assert (signed > -1e-9 * area).all(), f"polygon {i}: a triangle turns against it"
        assert signed.sum() == pytest.approx(area, rel=1e-7), f"polygon {i}: overlaps"


def placed(flat: np.ndarray, turn: np.ndarray, shift: np.ndarray, reverse: bool) -> np.ndarray:
    """A 2-D polygon put in a plane of 3-D space (a rotation and a shift), maybe reversed."""
    q, _ = np.linalg.qr(turn)
    points = np.column_stack([flat, np.zeros(len(flat))]) @ q.T + shift
    return points[::-1] if reverse else points


def star(k: int, inner: float, phase: float) -> np.ndarray:
    t = phase + np.linspace(0, 2 * np.pi, 2 * k, endpoint=False)
    r = np.where(np.arange(2 * k) % 2, inner, 1.0)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def comb(heights: list[float]) -> np.ndarray:
    k = len(heights)
    x = np.repeat(np.arange(k + 1), 2)[1:-1].astype(float)
    y = np.column_stack([np.zeros(k), heights]).ravel()
    return np.concatenate([np.column_stack([x, y]), [[k, -1.0], [0, -1.0]]])


def straight_sided(n: int) -> np.ndarray:
    """A rectangle whose top holds n corners in a row, and a notch under it."""
    top = np.column_stack([np.linspace(10, 0, n), np.ones(n)])
    return np.concatenate([[[0, 0], [4.5, 0], [5, 0.5], [5.5, 0], [10, 0]], top[1:-1]])


def frames():
    return st.tuples(st.lists(st.floats(-1, 1), min_size=9, max_size=9).map(
        lambda v: np.array(v).reshape(3, 3) + np.eye(3) * 3),
        st.lists(st.floats(-100, 100), min_size=3, max_size=3).map(np.array), st.booleans())


shapes = st.one_of(
    st.builds(star, st.integers(3, 60), st.floats(0.05, 0.9), st.floats(0, 6.3)),
    st.builds(comb, st.lists(st.floats(0.5, 5), min_size=1, max_size=60)),
    st.builds(straight_sided, st.integers(3, 80)))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(shapes, frames()), min_size=1, max_size=6))
def test_stars_combs_and_straight_sides_triangulate(polygons):
    assert_triangulates([placed(flat, *frame) for flat, frame in polygons])


@settings(max_examples=60, deadline=None)
@given(st.integers(4, 12), st.integers(0, 2 ** 32 - 1))
def test_random_convex_and_concave_mixes(k, seed):
    rng = np.random.default_rng(seed)
    polygons = []
    while len(polygons) < 20:               # star-shaped about the origin: simple
        gaps = rng.uniform(0.2, 1.0, k)
        gaps *= 2 * np.pi / gaps.sum()
        if gaps.max() >= np.pi - 0.05:      # an edge would pass the origin's other side
            continue
        t = rng.uniform(0, 2 * np.pi) + np.cumsum(gaps)
        r = rng.uniform(0.2, 1.0, len(t))
        polygons.append(placed(np.column_stack([r * np.cos(t), r * np.sin(t)]),
                               rng.normal(size=(3, 3)) + 3 * np.eye(3), rng.normal(size=3),
                               bool(rng.integers(2))))
    assert_triangulates(polygons)


@pytest.mark.parametrize("shape", ["star", "comb"])
def test_a_5000_corner_concave_face_is_clipped_whole(shape):
    flat = star(2500, 0.5, 0.0) if shape == "star" else comb([3.0] * 2499)
    polygon = placed(flat, np.eye(3), np.zeros(3), False)
    started = time.perf_counter()
    assert_triangulates([polygon])
    print(f"{shape}: {len(polygon)} corners in {time.perf_counter() - started:.3f} s")


def test_degenerate_polygons_still_give_k_minus_2_triangles():
    line = np.column_stack([np.arange(6.0), np.zeros(6), np.zeros(6)])   # all in a row
    bow = np.array([[0, 0, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0.]])        # crossing itself
    slit = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [1, 2, 0], [1, 1, 0], [1, 2, 0],
                     [0, 2, 0.]])                                          # a corner twice
    sizes = np.array([6, 4, 7])
    tris, owner = topology.triangulate(sizes, np.arange(17), np.concatenate([line, bow, slit]))
    assert np.bincount(owner).tolist() == [4, 2, 5]
