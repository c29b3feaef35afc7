"""Raven's skeletal model as ioquake3 loads it, `.mdr` (RDM5 version 2).

Source: ioquake/ioq3 `code/qcommon/qfiles.h` (mdr structs, MDR_MAX_BONES),
`code/renderergl1/tr_model.c` `R_LoadMDR`, `tr_animation.c` (`MC_UnCompress`, skinning),
`tr_local.h` (MC_* constants). md4's layout with frame names, compressed frames and tags.
Facts and decisions: spec_notes/md4.md.
"""

from construct import Bytes, Const, Float32l, Int16ul, Int32sl, Struct, this

from modelgram.runtime.binary import BinaryGrammar, Block, Chain, Expect
from modelgram.schemas.md4.frames import uncompress_bones
from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import Finite, IndexRange, Limit, Positive, Terminated, WeightSum
from modelgram.schemas.md4 import md4

# -- records ----------------------------------------------------------------------------------

mdrHeader_t = Struct(
    "ident" / Const(b"RDM5"),
    "version" / Expect(Int32sl, 2),      # MDR_VERSION
    "name" / Bytes(64),
    "num_frames" / Int32sl,
    "num_bones" / Int32sl,
    "ofs_frames" / Int32sl,              # absolute; negative: compressed frames at -ofs_frames
    "num_lods" / Int32sl,
    "ofs_lods" / Int32sl,
    "num_tags" / Int32sl,
    "ofs_tags" / Int32sl,
    "ofs_end" / Int32sl,                 # ioq3 rejects ofs_end > file size
)

mdrBone_t = Struct("matrix" / Float32l[4][3])     # float matrix[3][4]: translation in column 3

mdrFrame_t = Struct(
    "bounds" / Float32l[3][2],          # float bounds[2][3]
    "local_origin" / Float32l[3],
    "radius" / Float32l,
    "name" / Bytes(16),
    "bones" / mdrBone_t[this.num_bones],
)

mdrCompBone_t = Struct("comp" / Int16ul[12])      # MC_UnCompress: 3 translations, 9 rotations

mdrCompFrame_t = Struct(
    "bounds" / Float32l[3][2],
    "local_origin" / Float32l[3],
    "radius" / Float32l,
    "bones" / mdrCompBone_t[this.num_bones],
)

mdrTag_t = Struct(
    "bone_index" / Int32sl,
    "name" / Bytes(32),
)

# -- layout: header, frames (plain or compressed), LODs, tags -----------------------------------

# LODs and surfaces are md4's, record for record (mdrLOD_t, mdrSurface_t, mdrVertex_t).
grammar = BinaryGrammar(
    name="mdr",
    header=mdrHeader_t,
    blocks=(
        Block("frames", offset="ofs_frames", count="num_frames", record=mdrFrame_t),
        Block("comp_frames", offset="ofs_frames", count="num_frames", record=mdrCompFrame_t,
              negative_offset=True),
        Chain("lods", offset="ofs_lods", count="num_lods", section=md4.lod),
        Block("tags", offset="ofs_tags", count="num_tags", record=mdrTag_t),
    ),
    end="ofs_end",
)

# -- limits and rules: ioquake3's R_LoadMDR checks with `>=` ------------------------------------

SURFACES = "lods/surfaces"
limits = (
    Limit("num_bones", 128, ("format", "engine"), "MDR_MAX_BONES",
          "qfiles.h MDR_MAX_BONES; the renderer's bone stack array"),
    Limit("num_verts", 1000, ("engine",), "MDR_SHADER_MAX_VERTEXES",
          "ioquake3 R_LoadMDR: numVerts >= SHADER_MAX_VERTEXES", scope="surface",
          within=SURFACES, inclusive=True),
    Limit("num_triangles", 2000, ("engine",), "MDR_SHADER_MAX_INDEXES",
          "ioquake3 R_LoadMDR: numTriangles*3 >= SHADER_MAX_INDEXES (6000)", scope="surface",
          within=SURFACES, inclusive=True),
)

rules = (
    Positive("num_frames", "MDR_NO_FRAMES"),
    Positive("num_lods", "MDR_NO_LODS"),
    IndexRange("triangles", "indexes", "num_verts", "MDR_TRIANGLE_INDEX", "surface vertex",
               within=SURFACES),
    IndexRange("weights", "bone_index", "/num_bones", "MDR_WEIGHT_BONE_INDEX", "bone",
               within=SURFACES),
    IndexRange("bone_references", "", "/num_bones", "MDR_BONE_REFERENCE_INDEX", "bone",
               within=SURFACES),
    IndexRange("tags", "bone_index", "num_bones", "MDR_TAG_BONE_INDEX", "bone"),
    WeightSum("verts", "num_weights", "weights", "bone_weight", "MDR_WEIGHT_SUM",
              within=SURFACES),
    Finite("frames", "bones/matrix", "MDR_BONE_MATRIX_FINITE"),
    Finite("weights", "offset", "MDR_WEIGHT_OFFSET_FINITE", within=SURFACES),
    Terminated(None, "name", "MDR_NAME_UNTERMINATED"),
    Terminated("frames", "name", "MDR_FRAME_NAME_UNTERMINATED"),
    Terminated("tags", "name", "MDR_TAG_NAME_UNTERMINATED"),
    Terminated(None, "name", "MDR_SURFACE_NAME_UNTERMINATED", within=SURFACES),
    Terminated(None, "shader", "MDR_SHADER_NAME_UNTERMINATED", within=SURFACES),
)

# Bone matrices of either frame kind, (frames, bones, 3, 4) float32.
views = dict(
    bone_matrices=lambda d, frames=slice(None): d["frames"]["bones"]["matrix"][frames]
    if len(d["frames"]) else uncompress_bones(d["comp_frames"]["bones"]["comp"][frames]),
    frame_names=lambda d: [n.split(b"\0", 1)[0].decode("latin-1") for n in d["frames"]["name"].tolist()],
)

register(FormatSpec(
    id="mdr",
    title="Raven/ioquake3 skeletal model (RDM5 v2)",
    extensions=(".mdr",),
    engine="binary",
    grammar=grammar,
    magic=b"RDM5",
    limits=limits,
    rules=rules,
    profiles={"default": frozenset({"format", "engine"}),
              "format": frozenset({"format"}),
              "engine": frozenset({"engine"}),
              "strict": frozenset({"format", "engine"})},
    views=views,
    scene="modelgram.schemas.md4.scene",
    spec_note="spec_notes/md4.md",
))
