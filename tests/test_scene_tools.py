"""The shared scene tools (runtime/scene: transforms, topology, sampling, names, conditioners),
each tested once here; the formats' scene tests check what the formats make of them."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import modelgram
from modelgram.runtime import registry
from modelgram.runtime.errors import BuildError, UnsupportedOperation
from modelgram.runtime.scene import (
    DEFAULT_MATERIAL, Material, Mesh, Scene, Skeleton, Bone, Skin, conditioners, sampling,
    topology, transforms,
)
from modelgram.runtime.scene.names import c_string

import shapes
from conftest import REPO
from peers import mikktspace

PROPERTY = settings(deadline=None, max_examples=60, derandomize=True)
seeds = st.integers(0, 2 ** 32 - 1)


def unit_quaternions(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def same_rotation(a, b, atol=1e-9):
    return np.allclose(np.abs(np.sum(a * b, axis=-1)), 1, atol=atol)


def area(points2d):
    x, y = points2d[:, 0], points2d[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def triangle_areas(points2d, tris):
    a, b, c = (points2d[tris[:, k]] for k in range(3))
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


# -- transforms: quaternions ----------------------------------------------------------------------

@PROPERTY
@given(seeds)
def test_quaternion_matrix_round_trip(seed):
    rng = np.random.default_rng(seed)
    q = unit_quaternions(rng, 16)
    m = transforms.matrices_from_quaternions(q)
    assert np.allclose(m @ np.swapaxes(m, -1, -2), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(m), 1)
    back = transforms.quaternions_from_matrices(m)
    assert np.all(back[:, 3] >= 0) and same_rotation(back, q)


@PROPERTY
@given(seeds)
def test_products_rotations_and_conjugates_agree_with_matrices(seed):
    rng = np.random.default_rng(seed)
    a, b = unit_quaternions(rng, 8), unit_quaternions(rng, 8)
    v = rng.normal(size=(8, 3))
    ma, mb = transforms.matrices_from_quaternions(a), transforms.matrices_from_quaternions(b)
    ab = transforms.matrices_from_quaternions(transforms.multiply_quaternions(a, b))
    assert np.allclose(ab, ma @ mb, atol=1e-12)
    assert np.allclose(transforms.rotate_vectors(a, v), np.einsum("nij,nj->ni", ma, v), atol=1e-12)
    identity = transforms.multiply_quaternions(a, transforms.conjugate_quaternions(a))
    assert np.allclose(identity, [0, 0, 0, 1], atol=1e-12)


@PROPERTY
@given(seeds, st.floats(0, 1))
def test_nlerp_and_slerp(seed, f):
    rng = np.random.default_rng(seed)
    a, b = unit_quaternions(rng, 8), unit_quaternions(rng, 8)
    for blend in (transforms.nlerp, transforms.slerp):
        assert same_rotation(blend(a, b, 0.0), a) and same_rotation(blend(a, b, 1.0), b)
        assert np.allclose(np.linalg.norm(blend(a, b, f), axis=1), 1)
    # slerp turns at a constant rate along the shorter arc
    total = 2 * np.arccos(np.clip(np.abs(np.sum(a * b, axis=1)), 0, 1))
    part = 2 * np.arccos(np.clip(np.abs(np.sum(a * transforms.slerp(a, b, f), axis=1)), 0, 1))
    assert np.allclose(part, f * total, atol=1e-6)


@PROPERTY
@given(seeds)
def test_axis_angles_round_trip(seed):
    q = unit_quaternions(np.random.default_rng(seed), 8)
    angle, axis = transforms.axis_angles_from_quaternions(q)
    assert np.all((angle >= 0) & (angle <= np.pi + 1e-12))
    assert same_rotation(transforms.quaternions_from_axis_angles(angle, axis), q)
    assert transforms.quaternions_from_axis_angles([0.5], [[0, 0, 0]]).tolist() == [[0, 0, 0, 1]]


def test_normalised_keeps_zero_vectors():
    out = transforms.normalised(np.array([[3.0, 4, 0], [0, 0, 0]]))
    assert out.tolist() == [[0.6, 0.8, 0], [0, 0, 0]]


# -- transforms: 4x4 and hierarchies --------------------------------------------------------------

@PROPERTY
@given(seeds)
def test_compose_then_decompose(seed):
    rng = np.random.default_rng(seed)
    t, q, s = rng.normal(size=(6, 3)), unit_quaternions(rng, 6), rng.uniform(0.1, 3, (6, 3))
    m = transforms.compose_transforms(t, q, s)
    assert np.all(m[:, 3] == [0, 0, 0, 1])
    t2, q2, s2 = transforms.decompose_transforms(m)
    assert np.allclose(t2, t) and np.allclose(s2, s) and same_rotation(q2, q)
    p = rng.normal(size=(6, 3))
    expected = transforms.rotate_vectors(q, p * s) + t
    assert np.allclose(transforms.transform_points(m, p), expected)



@PROPERTY
@given(seeds, st.sampled_from([(1.0, 1.0, 1.0), (2.0, 2.0, 0.5), (0.5, 2.0, 2.0), (3.0, 1.0, 3.0)]))
def test_a_mirror_with_tied_scales_decomposes_exactly(seed, magnitudes):
    """A rotated mirror whose scales tie in magnitude: the SVD's smallest direction is any in
    the tied plane, yet R diag(s) must give the matrix back (hypothesis found a rotated
    diag(1, 1, -1) that came back with scales 1, 0.6, -0.6)."""
    rng = np.random.default_rng(seed)
    q = unit_quaternions(rng, 8)
    s = np.array(magnitudes) * np.where(np.arange(3) == rng.integers(0, 3, (8, 1)), -1.0, 1.0)
    linear = transforms.matrices_from_quaternions(q) * s[:, None, :]
    r, got = transforms.rotations_and_scales(linear)
    assert np.allclose(np.linalg.det(r), 1)
    assert np.allclose(r * got[:, None, :], linear, atol=1e-12)
    assert np.allclose(np.sort(np.abs(got)), np.sort(np.abs(s)))

def random_hierarchy(rng, joints, frames):
    parents = [-1] + [int(rng.integers(-1, j)) for j in range(1, joints)]
    order = rng.permutation(joints)           # any listing order, parents need not come first
    rank = np.argsort(order)
    parents = [int(rank[parents[j]]) if parents[j] >= 0 else -1 for j in order]
    r = transforms.matrices_from_quaternions(unit_quaternions(rng, frames * joints))
    local = transforms.homogeneous(r.reshape(frames, joints, 3, 3),
                                   rng.normal(size=(frames, joints, 3)))
    return parents, local


@PROPERTY
@given(seeds, st.integers(1, 12), st.integers(1, 4))
def test_global_and_local_transforms_invert_each_other(seed, joints, frames):
    parents, local = random_hierarchy(np.random.default_rng(seed), joints, frames)
    model = transforms.global_transforms(parents, local)
    for j, p in enumerate(parents):
        expected = local[:, j] if p < 0 else model[:, p] @ local[:, j]
        assert np.allclose(model[:, j], expected)
    rigid = transforms.global_rigid_transforms(parents, local[..., :3, :3], local[..., :3, 3])
    assert np.allclose(rigid, model)
    for inverse in (False, True):
        assert np.allclose(transforms.local_transforms(parents, model, inverse), local)


def test_parents_first_keeps_the_order_where_it_can_and_refuses_cycles():
    """transforms.parents_first: a listing already parents first stays as it is (not level by
    level), a joint listed before its parent moves to after it, siblings keep their order; a
    cycle or a parent outside the list is a BuildError at the bones."""
    assert transforms.parents_first([-1, 0, 1, 0]) == [0, 1, 2, 3]
    assert transforms.parents_first([1, -1, 1]) == [1, 0, 2]
    assert transforms.parents_first([2, -1, -1]) == [1, 2, 0]
    assert transforms.parents_first([]) == []
    for parents in ([1, 0], [-1, 1], [-1, 5]):
        with pytest.raises(BuildError, match="cycle or point outside") as caught:
            transforms.parents_first(parents, "/skeletons/2/bones")
        assert caught.value.path == "/skeletons/2/bones"



def test_hostile_numbers_computes_without_warnings_and_restores_the_state():
    """A function under hostile_numbers overflows, divides by zero and makes NaN without a
    warning, where warnings are errors, called directly and re-entered; the state after is the
    caller's again."""
    import warnings

    from modelgram.runtime.scene import hostile_numbers

    @hostile_numbers
    def compute(a, depth=1):
        """Huge and non-finite numbers."""
        inner = compute(a, depth - 1) if depth else ()
        return (a * 1e308, a / 0, np.float64(np.inf) - np.inf) + inner

    before = np.geterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = compute(np.float64(10.0))
        with pytest.raises(RuntimeWarning):
            np.float64(10.0) * 1e308
    assert np.isinf(got[0]) and np.isinf(got[1]) and np.isnan(got[2]) and len(got) == 6
    assert np.geterr() == before and compute.__doc__ == "Huge and non-finite numbers."

@given(st.sampled_from("xyz"), st.sampled_from("xyz"), st.sampled_from([None, "x", "y", "z"]))
def test_axis_conversion_then_back_is_identity(a, b, mirror):
    there = transforms.axis_conversion(a, b, mirror)
    back = np.linalg.inv(there)
    assert np.array_equal(there @ back, np.eye(4))
    assert np.array_equal(transforms.axis_conversion(b, a) @ transforms.axis_conversion(a, b),
                          np.eye(4))
    up = np.eye(4)["xyz".index(a)]
    assert (transforms.axis_conversion(a, b) @ up)["xyz".index(b)] == 1
    assert np.isclose(np.linalg.det(there), -1 if mirror else 1)


def test_z_up_to_y_up_and_units():
    m = transforms.axis_conversion("z", "y")
    assert (m @ [0, 0, 1, 1]).tolist() == [0, 1, 0, 1]
    assert (m @ [0, 1, 0, 1]).tolist() == [0, 0, -1, 1]
    assert transforms.unit_scale("cm", "m") == 0.01
    assert transforms.unit_scale("ft", "in") == pytest.approx(12)


# -- topology -------------------------------------------------------------------------------------

@PROPERTY
@given(seeds, st.integers(0, 400), st.lists(st.integers(1, 50), min_size=1, max_size=3),
       st.sampled_from([0.0, 0.05, 1.0]), st.sampled_from([0, -7, 2 ** 40]))
def test_index_rows_weld_as_numpys_unique_rows_does(seed, n, ranges, seams, shift):
    """Same entries, numbered in the same order, as np.unique(axis=0): columns a function of
    the first, with a few seams or all random, and past the mixed-radix key's range."""
    rng = np.random.default_rng(seed)
    lead = rng.integers(0, ranges[0], n)
    cols = [lead + shift] + [np.where(rng.random(n) < seams, rng.integers(0, r, n),
                                      (lead * 7 + k) % r) for k, r in enumerate(ranges[1:])]
    if shift == 2 ** 40 and len(cols) > 1:
        cols[-1] = cols[-1] * 2 ** 55                   # spans whose product passes 2^62
    ids, first = topology.weld_index_rows(cols)
    rows = np.stack(cols, axis=1).reshape(n, len(cols))
    unique, inverse = np.unique(rows, axis=0, return_inverse=True)
    assert np.array_equal(ids, inverse.reshape(-1))
    assert np.array_equal(rows[first], unique)


@PROPERTY
@given(seeds, st.integers(0, 60), st.integers(1, 20), st.integers(0, 3))
def test_group_sums_are_np_add_at_to_the_bit(seed, m, n, frames):
    rng = np.random.default_rng(seed)
    values = rng.standard_normal((frames, m, 3)) * 10.0 ** rng.integers(-8, 8, (frames, m, 1))
    index = rng.integers(0, n, m)
    expected = np.zeros((frames, n, 3))
    np.add.at(expected, (slice(None), index), values)
    assert np.array_equal(topology.group_sums(values, index, n), expected)


@PROPERTY
@given(seeds, st.integers(3, 24))
def test_a_convex_polygon_becomes_a_fan_of_n_minus_2_triangles_covering_it(seed, n):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    if len(np.unique(angles)) < n:
        return
    flat = np.stack([np.cos(angles), np.sin(angles)], axis=1) * rng.uniform(0.5, 5)
    points = np.concatenate([flat, np.zeros((n, 1))], axis=1)
    tris, owner = topology.triangulate(np.array([n]), np.arange(n), points)
    assert len(tris) == n - 2 and np.all(owner == 0)
    assert np.array_equal(tris, topology.fan_triangles([n]))
    assert np.all(triangle_areas(flat, tris) >= -1e-12)
    assert np.isclose(triangle_areas(flat, tris).sum(), area(flat))


@pytest.mark.parametrize("k", [4, 7, 16])
def test_a_concave_polygon_is_ear_clipped_inside_itself(k):
    t = np.linspace(0, 2 * np.pi, 2 * k, endpoint=False)
    r = np.where(np.arange(2 * k) % 2, 0.3, 1.0)
    star = np.stack([r * np.cos(t), r * np.sin(t)], axis=1)
    points = np.concatenate([star, np.ones((2 * k, 1))], axis=1)
    tris, _ = topology.triangulate(np.array([2 * k]), np.arange(2 * k), points)
    assert len(tris) == 2 * k - 2
    areas = triangle_areas(star, tris)
    assert np.all(areas > 0) and np.isclose(areas.sum(), area(star))


def test_fans_of_mixed_sizes():
    assert topology.fan_triangles([4, 3, 2]).tolist() == [[0, 1, 2], [0, 2, 3], [4, 5, 6]]


def grid(rng, n=5):
    """A bumpy n x n height field: (n*n, 3) positions, (n, 2) uv, triangles."""
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    positions = np.stack([u.ravel(), v.ravel(), 0.2 * rng.random(n * n)], axis=1)
    i = np.arange(n * n).reshape(n, n)
    a, b, c, d = i[:-1, :-1].ravel(), i[:-1, 1:].ravel(), i[1:, 1:].ravel(), i[1:, :-1].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return positions, np.stack([u.ravel(), v.ravel()], 1), faces


@PROPERTY
@given(seeds)
def test_tangents_are_unit_orthogonal_to_normals_and_handed(seed):
    rng = np.random.default_rng(seed)
    positions, uv, faces = grid(rng)
    normals = topology.vertex_normals(positions, faces)
    t = topology.tangents(positions, uv, faces, normals)
    assert t.shape == (len(positions), 4) and set(np.unique(t[:, 3])) <= {-1.0, 1.0}
    assert np.allclose(np.linalg.norm(t[:, :3], axis=1), 1, atol=1e-6)
    assert np.allclose(np.einsum("ij,ij->i", t[:, :3], normals), 0, atol=1e-6)
    # u grows along +x here: tangents point that way, and the uv frame is right-handed
    assert np.all(t[:, 0] > 0) and np.all(t[:, 3] == 1)
    mirrored = topology.tangents(positions, uv * [-1, 1], faces, normals)
    assert np.all(mirrored[:, 3] == -1)
    b = topology.bitangents(normals, t)
    assert np.allclose(np.einsum("ij,ij->i", b, t[:, :3]), 0, atol=1e-6)
    assert np.all(b[:, 1] > 0)                       # v grows along +y


@PROPERTY
@given(seeds)
def test_tangents_of_meshes_together_are_each_ones_alone_to_the_bit(seed):
    """groups= runs several meshes in one call: a copy of a mesh, lying on it (every vertex
    equal in position, normal and uv, which would weld), changes nothing."""
    rng = np.random.default_rng(seed)
    positions, uv, faces = grid(rng)
    normals = topology.vertex_normals(positions, faces)
    alone = topology.tangents(positions, uv, faces, normals)
    mirrored = uv * [-1, 1]
    n = len(positions)
    both = topology.tangents(np.concatenate([positions, positions]),
                             np.concatenate([uv, mirrored]), np.concatenate([faces, faces + n]),
                             np.concatenate([normals, normals]), groups=np.repeat([0, 1], n))
    assert both[:n].tobytes() == alone.tobytes()
    assert both[n:].tobytes() == topology.tangents(positions, mirrored, faces, normals).tobytes()


@pytest.mark.parametrize("shape", ["torus", "torus, jittered, one half mirrored in u"])
def test_tangents_agree_with_mikktspace(shape, tmp_path):
    """Against MikkTSpace itself (npm's WebAssembly build): every corner's tangent and sign."""
    torus = shapes.torus(12, 24)
    p = torus.positions.astype(np.float32)
    n = torus.normals.astype(np.float32)
    uv = torus.uvs.astype(np.float32)
    faces = torus.faces
    if shape != "torus":
        rng = np.random.default_rng(5)
        p = (p + rng.normal(scale=0.05, size=p.shape)).astype(np.float32)
        n = topology.vertex_normals(p, faces).astype(np.float32)
        uv = np.where(uv[:, :1] < 0.5, uv, [[1.5, 0.0]] - uv * [[1, -1]]).astype(np.float32)
    ours = topology.tangents(p, uv, faces, n)[faces.reshape(-1)]
    theirs = mikktspace(p[faces.reshape(-1)], n[faces.reshape(-1)], uv[faces.reshape(-1)],
                        REPO / "build" / "peers" / "mikktspace")
    # MikkTSpace gives a corner on a vertex whose triangles disagree in uv winding the tangent
    # of its own triangle's side; a vertex here has one: the larger side's
    winding = triangle_areas(uv.astype(np.float64), faces) > 0
    vertices = np.arange(len(p))
    mixed = np.isin(vertices, faces[winding]) & np.isin(vertices, faces[~winding])
    single = ~mixed[faces.reshape(-1)]
    assert single.mean() > 0.9 and (shape == "torus") == single.all()
    np.testing.assert_array_equal(ours[single, 3], theirs[single, 3])
    np.testing.assert_allclose(ours[single, :3], theirs[single, :3], atol=1e-5)


def test_welded_normals_ignore_seams():
    rng = np.random.default_rng(3)
    positions, _, faces = grid(rng)
    # split the middle column: its copies serve the faces on its right
    n = len(positions)
    column = np.arange(2, n, 5)
    copies = n + np.arange(len(column))
    split = np.concatenate([positions, positions[column]])
    right = faces.copy()
    x_of = positions[:, 0]
    on_right = np.isin(faces, column) & (x_of[faces].max(axis=1, keepdims=True) > 0.5)
    right[on_right] = copies[np.searchsorted(column, faces[on_right])]
    welded = topology.welded_normals(split, right)
    assert np.array_equal(welded[copies], welded[column])
    assert np.allclose(welded[:n], topology.vertex_normals(positions, faces), atol=1e-6)
    stacked = topology.welded_normals(np.stack([split, split * 2]), right)
    assert stacked.shape == (2,) + split.shape and np.array_equal(stacked[0], welded)


def test_flat_angle_and_smoothing_group_normals():
    # two faces folded 90 degrees along the edge 0-1
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    faces = np.array([[0, 1, 2], [1, 0, 3]])
    flat = topology.flat_normals(positions, faces)
    assert np.allclose(flat, [[0, 0, 1], [0, 1, 0]])
    creased = topology.angle_normals(positions, faces, np.radians(60))
    assert np.allclose(creased, np.repeat(flat[:, None], 3, axis=1))
    smooth = topology.angle_normals(positions, faces, np.radians(120))
    assert np.allclose(smooth[0, :2], [0, np.sqrt(0.5), np.sqrt(0.5)])
    assert np.allclose(topology.smoothing_group_normals(positions, faces, [0, 0]), creased)
    assert np.allclose(topology.smoothing_group_normals(positions, faces, [1, 1]), smooth)
    assert np.allclose(topology.smoothing_group_normals(positions, faces, [1, 2]), creased)


def test_unweld_and_flip_v():
    faces = np.array([[0, 1, 2], [2, 1, 3]])
    corners, new = topology.unweld(faces)
    assert corners.tolist() == [0, 1, 2, 2, 1, 3] and new.tolist() == [[0, 1, 2], [3, 4, 5]]
    uv = np.array([[0.25, 0.0], [1.0, 0.75]], np.float32)
    flipped = topology.flip_v(uv)
    assert flipped.dtype == np.float32 and flipped.tolist() == [[0.25, 1.0], [1.0, 0.25]]
    assert np.array_equal(topology.flip_v(flipped), uv) and uv[0, 1] == 0


# -- sampling -------------------------------------------------------------------------------------

def test_sampling_at_between_and_beyond_keys():
    times = np.array([0.0, 1.0, 3.0])
    values = np.array([[0.0, 0, 0], [1, 2, 3], [3, 2, 1]])
    at = np.array([-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 9.0])
    linear = sampling.sample_linear(times, values, at, np.zeros(3))
    assert linear[:, 1].tolist() == [0, 0, 1, 2, 2, 2, 2]
    assert sampling.sample_linear(times, None, at, np.ones(3)).tolist() == [[1, 1, 1]] * 7
    assert sampling.step_indices(times, at).tolist() == [0, 0, 0, 1, 1, 2, 2]
    turn = transforms.quaternions_from_axis_angles([0.0, np.pi / 2, np.pi], [[0, 0, 1]] * 3)
    q = sampling.sample_rotations(times, turn * 2, at, np.array([0, 0, 0, 1.0]))
    assert np.allclose(np.linalg.norm(q, axis=1), 1)
    angle, _ = transforms.axis_angles_from_quaternions(q)
    assert np.allclose(angle, [0, 0, np.pi / 4, np.pi / 2, 3 * np.pi / 4, np.pi, np.pi])
    given_keys = sampling.sample_rotations(times, turn * 2, at, None, keys_as_given=True)
    assert np.array_equal(given_keys[[1, 3, 5]], turn * 2)


# -- names, materials -----------------------------------------------------------------------------

def test_c_strings_and_the_mesh_material():
    assert c_string(b"tris.md2\0junk\xff") == "tris.md2" and c_string(b"\xe9t\xe9") == "été"
    scene = Scene(meshes=[Mesh("a", np.zeros((3, 3)), [[0, 1, 2]], material=0),
                          Mesh("b", np.zeros((3, 3)), [[0, 1, 2]], material=4)],
                  materials=[Material(DEFAULT_MATERIAL)])
    assert scene.material_of(scene.meshes[0]).name == "DefaultMaterial"
    assert scene.material_of(scene.meshes[1]) is None


# -- conditioners ---------------------------------------------------------------------------------

def polygon_scene():
    positions = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [1, 0.5, 0], [0, 2, 0]], np.float32)
    return Scene(meshes=[Mesh("p", positions, np.arange(5), primitive="polygons",
                              face_sizes=np.array([5]))])


def test_every_scene_mapping_declares_known_needs_for_its_formats():
    for spec in registry.formats():
        if spec.writes_scenes:          # a writer declares what it needs
            needs = spec.scene_module().NEEDS
            assert set(needs) <= {s.id for s in registry.formats()}
            assert all(n in conditioners.KNOWN for n in needs.get(spec.id, ()))
    with pytest.raises(ValueError, match="unknown"):
        conditioners.condition(Scene(), ("wings",))


def test_conditioning_triangulates_polygons_and_leaves_the_rest():
    scene = polygon_scene()
    lines = Mesh("l", np.zeros((2, 3)), [[0, 1]], primitive="lines")
    scene.meshes.append(lines)
    done = conditioners.condition(scene, (conditioners.TRIANGLES,))
    assert scene.meshes[0].primitive == "polygons"                  # the caller's scene stays
    m = done.meshes[0]
    assert m.primitive == "triangles" and m.face_sizes is None and m.faces.shape == (3, 3)
    xy = m.positions[:, :2].astype(np.float64)
    assert np.isclose(triangle_areas(xy, m.faces).sum(), area(xy))  # concave: ear-clipped
    assert done.meshes[1] is lines
    assert conditioners.condition(scene, ()) is scene


def test_what_cannot_be_conditioned_is_refused_naming_the_need():
    scene = Scene(meshes=[Mesh("l", np.zeros((2, 3)), [[0, 1]], primitive="lines")])
    with pytest.raises(UnsupportedOperation, match="md2 needs triangles.*mesh 0 \\('l'\\) has lines"):
        conditioners.refuse_unmet(scene, (conditioners.TRIANGLES,), "md2")
    conditioners.refuse_unmet(scene, (conditioners.TRIANGLES,), "md2", meshes=[])
    bones = [Bone("b", -1, np.eye(4))]
    skinned = [Mesh(str(k), np.zeros((3, 3)), [[0, 1, 2]],
                    skin=Skin(np.zeros((3, 1), np.int32), np.ones((3, 1)), skeleton=k))
               for k in range(2)]
    two = Scene(meshes=skinned, skeletons=[Skeleton("a", bones), Skeleton("b", bones)])
    with pytest.raises(UnsupportedOperation, match="md4 needs one skeleton"):
        conditioners.refuse_unmet(two, (conditioners.ONE_SKELETON,), "md4")


@pytest.mark.parametrize("suffix", [".md2", ".md3", ".md5mesh"])
def test_save_meets_a_triangle_writers_need_and_its_encoder_refuses_it_unmet(tmp_path, suffix):
    scene = polygon_scene()
    modelgram.save(scene, tmp_path / f"p{suffix}")
    back = modelgram.load(tmp_path / f"p{suffix}")
    assert back.meshes[0].num_faces == 3
    module = registry.get(suffix).scene_module()
    with pytest.raises(UnsupportedOperation, match="triangles only"):
        module.from_scene(scene)


@pytest.mark.parametrize("fmt", ["md2", "md3"])
@pytest.mark.parametrize("primitive, faces", [("lines", [[0, 1], [1, 2]]),
                                              ("polygons", [[0, 1, 2, 3]])])
def test_a_triangle_encoder_refuses_other_meshes(fmt, primitive, faces):
    mesh = Mesh("m", np.eye(4, 3), faces, primitive=primitive)
    with pytest.raises(UnsupportedOperation, match="triangles only"):
        registry.get(fmt).scene_module().from_scene(Scene(meshes=[mesh]))


def test_bones_listed_before_their_parents_are_put_after_them():
    """posing.bones_parents_first: a child listed before its parent moves after it, the rest
    keep their order, and every bone index follows (parents, skin joints, bone channels)."""
    from modelgram.runtime.scene import Animation, Bone, Mesh, NodeChannel, Scene, Skeleton, Skin
    from modelgram.runtime.scene.posing import bones_parents_first
    eye = np.eye(4)
    bones = [Bone("hand", 2, eye), Bone("root", -1, eye), Bone("arm", 1, eye), Bone("leg", 1, eye)]
    skin = Skin(np.array([[0, 3], [2, 1]], np.int32), np.array([[0.5, 0.5], [1, 0]], np.float32))
    mesh = Mesh("m", np.zeros((2, 3), np.float32), np.zeros((0, 3), np.int32), skin=skin)
    channel = NodeChannel("bone", 0, np.zeros(1), translations=np.ones((1, 3)))
    scene = Scene(meshes=[mesh], skeletons=[Skeleton("s", bones)],
                  animations=[Animation("a", 1.0, [channel])])
    ordered, line = bones_parents_first(scene, "md5mesh")
    assert [b.name for b in ordered.skeletons[0].bones] == ["root", "arm", "hand", "leg"]
    assert [b.parent for b in ordered.skeletons[0].bones] == [-1, 0, 1, 0]
    assert ordered.meshes[0].skin.joints.tolist() == [[2, 3], [1, 0]]
    assert ordered.animations[0].channels[0].index == 2          # still the hand
    assert line == "3 bones reordered, parents first: md5mesh lists them so"
    assert bones_parents_first(ordered, "md5mesh") == (ordered, None)
