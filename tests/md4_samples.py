"""md4 (IDP4 v1) and MDR (RDM5 v2) files packed by hand from the spec with `struct.pack`
(FORMATS.md section 3, Quake III qfiles.h, ioquake3 qfiles.h / R_LoadMDR), and a strategy of
valid documents: no public md4 or MDR file has a usable licence, so the md4 grammar, scene and
robustness tests all read these."""

from __future__ import annotations

import struct

import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from modelgram.runtime import binary, registry
from modelgram.runtime.document import Document
from modelgram.runtime.scene.transforms import matrices_from_quaternions
from modelgram.schemas.md4 import md4, mdr
from modelgram.schemas.md4.frames import compress_bones

MD4, MDR = registry.get("md4"), registry.get("mdr")


def cstr(text: str, width: int) -> bytes:
    return text.encode("latin-1").ljust(width, b"\0")


# -- the model, in plain numbers ----------------------------------------------------------------
#
# Three bones, two frames. Bone matrices are float matrix[3][4]: rotation rows, translation in
# column 3, in model space (the renderer uses them as they are: no hierarchy).

RZ90 = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]      # 90 degrees about z
RX90 = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]      # 90 degrees about x
RZ180 = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]
EYE = np.eye(3).tolist()


def matrix(rotation, translation):
    return [row + [t] for row, t in zip(rotation, translation)]


FRAME_BONES = np.array([
    [matrix(EYE, [0, 0, 0]), matrix(RZ90, [1, 2, 3]), matrix(RX90, [-4, 0, 0.5])],     # frame 0
    [matrix(EYE, [0, 0, 1]), matrix(EYE, [1, 2, 3]), matrix(RZ180, [0, 0, 0])],        # frame 1
], np.float32)                                                       # (frames, bones, 3, 4)
BONE_NAMES = ["pelvis", "spine", "head"]
FRAME_NAMES = ["idle1", "idle2"]                                     # MDR plain frames only
# bounds (mins, maxs), local_origin, radius: the engine culls with them; any values parse.
FRAME_BOUNDS = [([-4, -1, 0], [1, 3, 3], [-1.5, 1, 1.5], 4.0),
                ([-1, -1, 0], [2, 2, 4], [0.5, 0.5, 2], 3.5)]

# Vertices: (normal, tex_coords, weights [(bone_index, bone_weight, offset)]).
SURF0 = dict(
    name="body", shader="models/players/test/body",
    verts=[((0, 0, 1), (0, 0), [(0, 1.0, (1, 0, 0))]),                               # 24+20 = 44
           ((0, 1, 0), (0.5, 0.25), [(1, 0.5, (1, 0, 0)), (0, 0.5, (0, 1, 0))]),     # 24+40 = 64
           ((1, 0, 0), (1, 0.5), [(0, 0.25, (2, 0, 0)), (1, 0.25, (0, 0, 1)),
                                  (2, 0.5, (0, 1, 0))]),                              # 24+60 = 84
           ((0, 0, -1), (0.75, 1), [(2, 1.0, (1, 1, 1))])],                           # 24+20 = 44
    tris=[(0, 1, 2), (0, 2, 3)],
    refs=[0, 1, 2],
    # 168 header + 236 verts (44+64+84+44) + 24 triangles + 12 bone references
    size=440, ofs=dict(verts=168, triangles=404, bone_references=428),
)
SURF1 = dict(
    name="head", shader="models/players/test/head",
    verts=[((0, 0, 1), (0, 0), [(1, 0.75, (0, 0, 0)), (2, 0.25, (0, 0, 0))]),        # 64
           ((0, 0, 1), (1, 0), [(0, 1.0, (0, 0, 2))]),                                # 44
           ((0, 0, 1), (0, 1), [(1, 1.0, (0, 1, 0))])],                               # 44
    tris=[(0, 1, 2)],
    refs=[0, 1, 2],
    size=344, ofs=dict(verts=168, triangles=320, bone_references=332),  # 168 + 152 + 12 + 12
)
SURF2 = dict(                                # LOD 1: the body again, coarser
    name="body", shader="models/players/test/body",
    verts=[((0, 0, 1), (0, 0), [(0, 1.0, (1, 0, 0))]),
           ((0, 0, 1), (1, 0), [(1, 1.0, (1, 0, 0))]),
           ((0, 0, 1), (0, 1), [(2, 1.0, (1, 1, 1))])],                               # 3 x 44
    tris=[(0, 1, 2)],
    refs=[0, 1, 2],
    size=324, ofs=dict(verts=168, triangles=300, bone_references=312),  # 168 + 132 + 12 + 12
)
LODS = [[SURF0, SURF1], [SURF2]]
LOD_SIZES = [796, 336]          # 12 + 440 + 344, 12 + 324
TAGS = [(0, "tag_origin"), (2, "tag_head")]

# Skinned positions at frame 0, by hand: sum of weight * (R @ offset + t).
#   surf0 v1: 0.5 * (RZ90 @ (1,0,0) + (1,2,3)) + 0.5 * (0,1,0) = 0.5*(1,3,3) + (0,.5,0)
#   surf0 v2: 0.25*(2,0,0) + 0.25*((0,0,1)+(1,2,3)) + 0.5*(RX90 @ (0,1,0) + (-4,0,.5))
#           = (.5,0,0) + (.25,.5,1) + 0.5*(-4,0,1.5)
#   surf0 v3: RX90 @ (1,1,1) + (-4,0,.5) = (1,-1,1) + (-4,0,.5)
SKINNED = [np.array([[1, 0, 0], [0.5, 2, 1.5], [-1.25, 0.5, 1.75], [-3, -1, 1.5]]),
           np.array([[-0.25, 1.5, 2.375], [0, 0, 2], [0, 2, 3]]),   # .75*(1,2,3)+.25*(-4,0,.5)
           np.array([[1, 0, 0], [1, 3, 3], [-3, -1, 1.5]])]


# -- packing by the spec ------------------------------------------------------------------------

def pack_surface(ident: bytes, s: dict, at: int, order=("verts", "triangles", "bone_references")):
    """md4Surface_t (168 bytes: i32 ident, char[64] name, char[64] shader, 9 x i32) and its
    data, relative offsets from the surface start; `at` is where the surface lies in the file
    (ofs_header = -at). `order` lays the three blocks out in another order."""
    parts = {
        "verts": b"".join(struct.pack("<3f2fi", *n, *tc, len(ws))
                          + b"".join(struct.pack("<if3f", b, w, *o) for b, w, o in ws)
                          for n, tc, ws in s["verts"]),
        "triangles": b"".join(struct.pack("<3i", *t) for t in s["tris"]),
        "bone_references": struct.pack(f"<{len(s['refs'])}i", *s["refs"]),
    }
    ofs, pos = {}, 168
    for name in order:
        ofs[name] = pos
        pos += len(parts[name])
    if order[0] == "verts":
        assert ofs == s["ofs"] and pos == s["size"]        # the hand-computed layout
    header = struct.pack("<4s64s64s9i", ident, cstr(s["name"], 64), cstr(s["shader"], 64),
                         0, -at, len(s["verts"]), ofs["verts"], len(s["tris"]), ofs["triangles"],
                         len(s["refs"]), ofs["bone_references"], pos)
    return header + b"".join(parts[name] for name in order)


def pack_lods(ident: bytes, at: int, **layout) -> bytes:
    """md4LOD_t (i32 num_surfaces, ofs_surfaces, ofs_end; relative to the LOD), each followed
    by its surfaces; the LODs are chained by ofs_end."""
    out = b""
    for surfaces, size in zip(LODS, LOD_SIZES):
        body, pos = b"", at + 12
        for s in surfaces:
            body += pack_surface(ident, s, pos, **layout)
            pos += s["size"]
        assert 12 + len(body) == size
        out += struct.pack("<3i", len(surfaces), 12, size) + body
        at += size
    return out


def bones_plain(frame) -> bytes:
    return FRAME_BONES[frame].astype("<f4").tobytes()                # 3 x 48 bytes


def frame_head(frame) -> bytes:
    mins, maxs, origin, radius = FRAME_BOUNDS[frame]
    return struct.pack("<6f3ff", *mins, *maxs, *origin, radius)     # 40 bytes


# Compressed bones: 12 x u16, c0..c2 translation (c - 32768) / 64, c3..c11 the rotation rows
# (c - 32768) / 32766 (MC_UnCompress). Rotation entries 1, 0, -1 are 65534, 32768, 2.
def comp_codes(m) -> list[int]:
    t = [32768 + round(v * 64) for v in np.asarray(m)[:, 3]]
    r = [32768 + round(v * 32766) for v in np.asarray(m)[:, :3].ravel()]
    return t + r


COMP_BONES = np.array([[comp_codes(m) for m in frame] for frame in FRAME_BONES], np.uint16)
assert COMP_BONES[0, 1].tolist() == [32832, 32896, 32960,          # (1, 2, 3) * 64 + 32768
                                     32768, 2, 32768, 65534, 32768, 32768, 32768, 32768, 65534]


def golden_md4(**layout) -> bytes:
    """header 100 @0 | bone names 3 x 64 @100 | frames 2 x (40 + 3*48 = 184) @292 |
    LOD 0 @660 (surface 0 @672, surface 1 @1112) | LOD 1 @1456 (surface @1468) | end 1792."""
    head = struct.pack("<4si64s7i", b"IDP4", 1, cstr("models/test/md4", 64),
                       2, 3, 100, 292, 2, 660, 1792)
    names = b"".join(cstr(n, 64) for n in BONE_NAMES)
    frames = b"".join(frame_head(f) + bones_plain(f) for f in range(2))
    data = head + names + frames + pack_lods(b"IDP4", 660, **layout)
    assert (len(head), len(head + names), len(head + names + frames), len(data)) == (100, 292, 660, 1792)
    return data


def tags_bytes() -> bytes:
    return b"".join(struct.pack("<i32s", b, cstr(n, 32)) for b, n in TAGS)     # 2 x 36


def golden_mdr(**layout) -> bytes:
    """header 104 @0 | frames 2 x (56 + 3*48 = 200) @104 | LOD 0 @504 (surfaces @516, @956) |
    LOD 1 @1300 (surface @1312) | tags 2 x 36 @1636 | end 1708."""
    head = struct.pack("<4si64s8i", b"RDM5", 2, cstr("models/test/mdr", 64),
                       2, 3, 104, 2, 504, 2, 1636, 1708)
    frames = b"".join(frame_head(f) + cstr(FRAME_NAMES[f], 16) + bones_plain(f) for f in range(2))
    data = head + frames + pack_lods(b"RDM5", 504, **layout) + tags_bytes()
    assert (len(head), len(head + frames), len(data)) == (104, 504, 1708)
    return data


def golden_mdr_compressed() -> bytes:
    """header 104 @0 | compressed frames 2 x (40 + 3*24 = 112) @104, so ofs_frames = -104 |
    LOD 0 @328 (surfaces @340, @780) | LOD 1 @1124 (surface @1136) | tags @1460 | end 1532."""
    head = struct.pack("<4si64s8i", b"RDM5", 2, cstr("models/test/mdr", 64),
                       2, 3, -104, 2, 328, 2, 1460, 1532)
    frames = b"".join(frame_head(f) + COMP_BONES[f].astype("<u2").tobytes() for f in range(2))
    data = head + frames + pack_lods(b"RDM5", 328) + tags_bytes()
    assert (len(head + frames), len(data)) == (328, 1532)
    return data


GOLDEN = {"md4": golden_md4, "mdr": golden_mdr, "mdr_comp": golden_mdr_compressed}
SURFACE_AT = {"md4": [[672, 1112], [1468]], "mdr": [[516, 956], [1312]],
              "mdr_comp": [[340, 780], [1136]]}
LOD_AT = {"md4": [660, 1456], "mdr": [504, 1300], "mdr_comp": [328, 1124]}


def spec_of(kind):
    return MD4 if kind == "md4" else MDR


def patched(data: bytes, fmt: str, at: int, *values) -> bytes:
    out = bytearray(data)
    struct.pack_into(fmt, out, at, *values)
    return bytes(out)



PROPERTY = settings(deadline=None, max_examples=40, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def md4_documents(draw, fmt=None, rigid=False):
    """Valid md4/MDR documents (plain or compressed frames), small: 1-4 bones, 1-3 frames,
    1-2 LODs of 1-2 surfaces, 0-5 vertices of 1-3 weights (positive, summing to 1), valid
    triangles and bone references. Counts come from hypothesis, values from a seeded
    generator. `rigid`: bone matrices are rotations and translations (what a scene holds)."""
    fmt = fmt or draw(st.sampled_from(["md4", "mdr"]))
    compressed = fmt == "mdr" and draw(st.booleans())
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    nb, nf = draw(st.integers(1, 4)), draw(st.integers(1, 3))
    q = rng.normal(size=(nf, nb, 4))
    m = np.zeros((nf, nb, 3, 4))
    m[..., :3] = matrices_from_quaternions(q) if rigid or compressed else rng.normal(size=(nf, nb, 3, 3))
    m[..., 3] = rng.uniform(-100, 100, (nf, nb, 3))
    spec = MD4 if fmt == "md4" else MDR
    record = md4.md4Frame_t if fmt == "md4" else mdr.mdrCompFrame_t if compressed else mdr.mdrFrame_t
    frames = np.zeros(nf, binary.dtype_of(record, {"num_bones": nb}))
    frames["bounds"] = rng.normal(size=(nf, 2, 3))
    frames["local_origin"] = rng.normal(size=(nf, 3))
    frames["radius"] = rng.random(nf)
    if compressed:
        frames["bones"]["comp"] = compress_bones(m)
    else:
        frames["bones"]["matrix"] = m
    word = st.text("abcdefghijklmnopqrstuvwxyz_/0123456789", min_size=1, max_size=12)
    lods = []
    for _ in range(draw(st.integers(1, 2))):
        surfaces = []
        for _ in range(draw(st.integers(1, 2))):
            nv = draw(st.integers(0, 5))
            counts = rng.integers(1, 4, nv)
            verts = np.zeros(nv, binary.dtype_of(binary.variable_part(md4.md4Vertex_t).fixed))
            normal = rng.normal(size=(nv, 3))
            verts["normal"] = normal / np.linalg.norm(normal, axis=1, keepdims=True)
            verts["tex_coords"] = rng.random((nv, 2))
            verts["num_weights"] = counts
            weights = np.zeros(int(counts.sum()), binary.dtype_of(md4.md4Weight_t))
            weights["bone_index"] = rng.integers(0, nb, len(weights))
            w = rng.uniform(0.1, 1, len(weights))
            owner = np.repeat(np.arange(nv), counts)
            weights["bone_weight"] = w / np.bincount(owner, w)[owner]
            weights["offset"] = rng.normal(size=(len(weights), 3)) * 10
            tris = np.zeros(rng.integers(0, 4) if nv else 0, binary.dtype_of(md4.md4Triangle_t))
            tris["indexes"] = rng.integers(0, max(nv, 1), (len(tris), 3))
            surfaces.append({"ident": spec.magic, "name": draw(word), "shader": draw(word),
                             "shader_index": 0, "verts": verts, "weights": weights,
                             "triangles": tris,
                             "bone_references": np.unique(weights["bone_index"]).astype("<i4")})
        lods.append({"surfaces": surfaces})
    data = {"name": draw(word), "lods": lods}
    if fmt == "md4":
        data["frames"] = frames
        data["bone_names"] = np.array([draw(word).encode() for _ in range(nb)], "S64")
    else:
        data["comp_frames" if compressed else "frames"] = frames
        if not compressed:
            frames["name"] = [draw(word).encode()[:15] for _ in range(nf)]
        tags = np.zeros(draw(st.integers(0, 2)), binary.dtype_of(mdr.mdrTag_t))
        tags["bone_index"] = rng.integers(0, nb, len(tags))
        tags["name"] = [draw(word).encode() for _ in range(len(tags))]
        data["tags"] = tags
    return Document(fmt, data)




if __name__ == "__main__":          # the golden files, for campaigns outside the suite
    import sys
    from pathlib import Path
    folder = Path(sys.argv[1])
    folder.mkdir(parents=True, exist_ok=True)
    for name, make in {"golden.md4": golden_md4, "golden.mdr": golden_mdr,
                       "golden-compressed.mdr": golden_mdr_compressed}.items():
        (folder / name).write_bytes(make())
