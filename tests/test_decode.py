"""The shared decoders give the same numbers split over threads as in one pass."""

import numpy as np
import pytest

from modelgram.runtime.scene import quantize
from modelgram.schemas.md4 import frames


@pytest.mark.parametrize("frames", [1, 7, 300])
def test_dequantize_matches_the_formula(frames):
    rng = np.random.default_rng(frames)
    codes = rng.integers(0, 256, (frames, 4000, 3), dtype=np.uint8)
    scale = rng.random((frames, 3), np.float32)
    translate = rng.random((frames, 3), np.float32) - 0.5
    expected = (codes * scale[:, None, :] + translate[:, None, :]).astype(np.float32)
    assert np.array_equal(quantize.dequantize(codes, scale, translate), expected)
    assert np.array_equal(quantize.dequantize(codes[0], scale[0], translate[0]), expected[0])


def test_lookup_clips_and_matches_fancy_indexing():
    table = np.arange(30, dtype=np.float32).reshape(10, 3)
    index = np.random.default_rng(0).integers(0, 12, (600, 2000)).astype(np.uint8)
    assert index.size > quantize.PARALLEL_MIN
    assert np.array_equal(quantize.lookup(table, index), table[np.minimum(index, 9)])


def test_latlong_worked_values():
    got = quantize.latlong_normals(np.array([0, 0x0080, 0x0040, 0x4040], np.uint16))
    assert np.allclose(got, [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, 1, 0)], atol=1e-6)


def test_bone_compression_round_trip():
    rng = np.random.default_rng(1)
    m = np.zeros((5, 3, 3, 4))
    m[..., :3] = np.linalg.qr(rng.normal(size=(5, 3, 3, 3)))[0]
    m[..., 3] = rng.uniform(-100, 100, (5, 3, 3))
    back = frames.uncompress_bones(frames.compress_bones(m))
    assert np.abs(back[..., 3] - m[..., 3]).max() <= 0.5 / 64 + 1e-6
    assert np.abs(back[..., :3] - m[..., :3]).max() <= 0.5 / 32766 + 1e-6
