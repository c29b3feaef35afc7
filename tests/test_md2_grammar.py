"""md2 grammar and binary engine: round trips, derived fields, layout, decoded views."""

from __future__ import annotations

import struct

import numpy as np
import pytest

import modelgram
from modelgram.runtime import binary, registry
from modelgram.runtime.errors import BuildError, ParseError
from modelgram.schemas.md2 import md2

from conftest import corpus_files

SPEC = registry.get("md2")
MD2_FILES = corpus_files("md2", "*.md2")
DERIVED = ("framesize", "num_skins", "num_xyz", "num_st", "num_tris", "num_glcmds", "num_frames",
           "ofs_skins", "ofs_st", "ofs_tris", "ofs_frames", "ofs_glcmds", "ofs_end")


def test_corpus_has_md2_files():
    if not MD2_FILES:
        pytest.skip("shared corpus not found")
    assert len(MD2_FILES) >= 2


@pytest.mark.parametrize("path", MD2_FILES, ids=lambda p: p.name)
def test_every_corpus_file_round_trips_byte_exact(path):
    data = path.read_bytes()
    doc = SPEC.parse(data)
    assert SPEC.build(doc) == data


def test_common_parse_build_sizeof_and_derived_fields(faerie):
    """construct's common(): parse, build, size, and every derived field rebuilt by build."""
    data = faerie.read_bytes()
    doc = SPEC.parse(data)
    assert md2.dmdl_t.sizeof() == 68
    assert binary.dtype_of(md2.dtrivertx_t).itemsize == 4
    assert binary.dtype_of(md2.daliasframe_t, {"num_xyz": 366}).itemsize == 40 + 4 * 366
    assert doc["framesize"] == 40 + 4 * doc["num_xyz"]
    stripped = doc.without(*DERIVED, "ident", "version")
    assert SPEC.build(stripped) == data
    assert SPEC.parse(SPEC.build(stripped)) == doc


def test_stale_counts_typed_by_a_user_are_ignored(faerie):
    doc = SPEC.parse(faerie.read_bytes())
    doc["num_tris"] = 1
    doc["ofs_end"] = 5
    assert SPEC.build(doc) == faerie.read_bytes()


def test_editing_a_block_relays_out_canonically(faerie):
    doc = SPEC.parse(faerie.read_bytes())
    doc["tris"] = doc["tris"][:10]
    out = SPEC.parse(SPEC.build(doc))
    assert out["num_tris"] == 10
    assert out["ofs_frames"] == out["ofs_tris"] + 10 * 12
    assert out["ofs_end"] == len(SPEC.build(doc))
    assert np.array_equal(out["frames"], doc["frames"])


def test_odd_layout_is_pinned_and_reproduced(broken_md2):
    data = broken_md2.read_bytes()
    doc = SPEC.parse(data)
    assert doc.meta["pins"] == {"/ofs_skins": 0, "/ofs_st": 0, "/ofs_glcmds": 0, "/ofs_end": 256}
    assert doc.meta["gaps"] == [(120, data[120:])]
    assert SPEC.build(doc) == data
    # once a block changes size, the parsed layout no longer applies: canonical offsets
    doc["st"] = np.zeros(1, doc["st"].dtype)
    rebuilt = SPEC.parse(SPEC.build(doc))
    assert (rebuilt["ofs_st"], rebuilt["ofs_tris"], rebuilt["ofs_end"]) == (68, 72, 124)
    assert rebuilt.meta["pins"] == {}


def test_views(faerie):
    doc = modelgram.read(faerie)
    pos = doc.view("positions")
    f = doc["frames"]
    assert pos.shape == (198, 366, 3) and pos.dtype == np.float32
    k = 17
    expected = f["verts"]["v"][k].astype(np.float32) * f["scale"][k] + f["translate"][k]
    assert np.array_equal(pos[k], expected)
    normals = doc.view("normals")
    assert np.allclose(np.linalg.norm(normals, axis=-1), 1, atol=1e-6)
    uv = doc.view("uvs")
    assert uv.shape == (487, 2) and 0 <= uv.min() and uv.max() <= 1
    assert np.allclose(uv[:, 0] * 220, doc["st"]["s"])
    assert doc.view("frame_names")[:2] == ["stand01", "stand02"]


def test_normal_table_matches_anorms_h():
    n = md2.NORMALS
    assert n.shape == (162, 3)
    assert np.allclose(n[0], (-0.525731, 0.000000, 0.850651))
    assert np.allclose(n[1], (-0.442863, 0.238856, 0.864188))
    assert np.allclose(n[2], (-0.295242, 0.000000, 0.955423))
    assert np.allclose(n[5], (0, 0, 1))
    assert np.allclose(n[161], (-0.688191, -0.587785, -0.425325))
    assert np.all(np.abs(np.linalg.norm(n, axis=1) - 1) < 5e-7)
    assert len(np.unique(n, axis=0)) == 162


def test_glcmd_runs_decode_and_encode(faerie):
    doc = SPEC.parse(faerie.read_bytes())
    runs, problems = binary.decode_runs(md2.glcmds, doc["glcmds"])
    assert problems == []
    assert {r.kind for r in runs} <= {"strip", "fan"}
    covered = sum(len(r.items) - 2 for r in runs)
    assert covered == doc["num_tris"]
    words = binary.encode_runs(md2.glcmds, [(r.kind, r.items) for r in runs])
    assert words.tobytes() == doc["glcmds"].tobytes()


def test_wrong_magic_is_a_parse_error_at_offset_0(faerie):
    data = b"IDP3" + faerie.read_bytes()[4:]
    with pytest.raises(ParseError) as e:
        SPEC.parse(data)
    assert e.value.offset == 0 and e.value.path == "/ident"


@pytest.mark.parametrize("cut", [0, 10, 67])
def test_short_header_is_a_parse_error(faerie, cut):
    with pytest.raises(ParseError) as e:
        SPEC.parse(faerie.read_bytes()[:cut])
    assert e.value.offset == cut


def test_block_past_the_file_is_a_parse_error_naming_it(faerie):
    data = faerie.read_bytes()[:-100]
    with pytest.raises(ParseError) as e:
        SPEC.parse(data)
    assert e.value.path == "/glcmds" and e.value.offset == 307656


def test_lying_count_fails_before_allocating(faerie):
    data = bytearray(faerie.read_bytes())
    struct.pack_into("<i", data, 40, 2**31 - 1)            # num_frames
    with pytest.raises(ParseError) as e:
        SPEC.parse(bytes(data))
    assert e.value.path == "/frames"


def test_negative_count_is_a_parse_error(faerie):
    data = bytearray(faerie.read_bytes())
    struct.pack_into("<i", data, 32, -1)                   # num_tris
    with pytest.raises(ParseError) as e:
        SPEC.parse(bytes(data))
    assert e.value.path == "/num_tris" and e.value.offset == 32


def test_build_rejects_values_that_do_not_fit():
    doc = modelgram.Document("md2", {"skinwidth": 2**40, "skinheight": 8})
    with pytest.raises(BuildError):
        SPEC.build(doc)
    doc = modelgram.Document("md2", {"skinwidth": 8, "skinheight": 8, "st": [[1, 2, 3]]})
    with pytest.raises(BuildError) as e:
        SPEC.build(doc)
    assert e.value.path == "/st"


def test_document_from_plain_python_values_builds():
    frame = {"scale": [[1, 1, 1]], "translate": [[0, 0, 0]], "name": ["f1"],
             "verts": {"v": [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], "lightnormalindex": [[5, 5, 5]]}}
    words = binary.encode_runs(md2.glcmds, [("strip", [(0.5, 0.5, 0), (0.5, 0.5, 1), (0.5, 0.5, 2)])])
    doc = modelgram.Document("md2", binary.coerce(md2.grammar, {
        "skinwidth": 8, "skinheight": 8, "skins": ["a.pcx"], "st": [(0, 0)],
        "tris": [((0, 1, 2), (0, 0, 0))], "frames": frame, "glcmds": words}))
    data = SPEC.build(doc)
    back = SPEC.parse(data)
    assert back == doc
    assert (back["num_xyz"], back["framesize"], back["num_glcmds"]) == (3, 52, 11)
    assert modelgram.validate(data).ok
