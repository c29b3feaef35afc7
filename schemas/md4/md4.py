"""id's skeletal model for Quake III, `.md4` (IDP4 version 1).

Source: id-Software/Quake-III-Arena `code/qcommon/qfiles.h` (md4 structs, MD4_MAX_BONES) and
`code/renderer/tr_model.c` `R_LoadMD4`, `tr_animation.c` (skinning). No shipped content used
it; ioquake3 removed it (commit 6f3edb20). Facts and decisions: spec_notes/md4.md.
"""

from construct import Bytes, Const, Float32l, Int32sl, Struct, this

from modelgram.runtime.binary import BinaryGrammar, Block, Chain, Expect, Section
from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import Finite, IndexRange, Limit, Positive, Terminated, WeightSum

# -- records ----------------------------------------------------------------------------------

md4Header_t = Struct(
    "ident" / Const(b"IDP4"),
    "version" / Expect(Int32sl, 1),      # MD4_VERSION
    "name" / Bytes(64),
    "num_frames" / Int32sl,
    "num_bones" / Int32sl,
    "ofs_bone_names" / Int32sl,          # absolute: num_bones x char[64]
    "ofs_frames" / Int32sl,
    "num_lods" / Int32sl,
    "ofs_lods" / Int32sl,                # the first LOD; each next one at its start + ofs_end
    "ofs_end" / Int32sl,
)

md4Bone_t = Struct("matrix" / Float32l[4][3])     # float matrix[3][4]: rotation rows, translation in column 3

md4Frame_t = Struct(
    "bounds" / Float32l[3][2],          # float bounds[2][3]: construct nests the other way
    "local_origin" / Float32l[3],
    "radius" / Float32l,
    "bones" / md4Bone_t[this.num_bones],
)

md4LOD_t = Struct(
    "num_surfaces" / Int32sl,
    "ofs_surfaces" / Int32sl,            # relative to the LOD
    "ofs_end" / Int32sl,                 # the LOD's size: the next LOD starts there
)

md4Surface_t = Struct(
    "ident" / Bytes(4),
    "name" / Bytes(64),
    "shader" / Bytes(64),
    "shader_index" / Int32sl,            # filled in by the engine at load time
    "ofs_header" / Int32sl,              # file start minus surface start (negative)
    "num_verts" / Int32sl,
    "ofs_verts" / Int32sl,               # every surface offset is relative to the surface
    "num_triangles" / Int32sl,
    "ofs_triangles" / Int32sl,
    "num_bone_references" / Int32sl,
    "ofs_bone_references" / Int32sl,
    "ofs_end" / Int32sl,                 # the surface's size
)

md4Weight_t = Struct(
    "bone_index" / Int32sl,              # the renderers index the frame's bones with it
    "bone_weight" / Float32l,
    "offset" / Float32l[3],              # the vertex in that bone's space
)

md4Vertex_t = Struct(
    "normal" / Float32l[3],
    "tex_coords" / Float32l[2],
    "num_weights" / Int32sl,
    "weights" / md4Weight_t[this.num_weights],
)

md4Triangle_t = Struct("indexes" / Int32sl[3])

# -- layout: header, bone names, frames, LODs (each: surfaces with vertices, triangles and
#    bone references, in the surface header's field order) ---------------------------------

surface = Section(
    header=md4Surface_t,
    blocks=(
        Block("verts", offset="ofs_verts", count="num_verts", record=md4Vertex_t),
        Block("triangles", offset="ofs_triangles", count="num_triangles", record=md4Triangle_t),
        Block("bone_references", offset="ofs_bone_references", count="num_bone_references",
              record=Int32sl),
    ),
    end="ofs_end",
    back="ofs_header",
)

lod = Section(
    header=md4LOD_t,
    blocks=(Chain("surfaces", offset="ofs_surfaces", count="num_surfaces", section=surface),),
    end="ofs_end",
)

grammar = BinaryGrammar(
    name="md4",
    header=md4Header_t,
    blocks=(
        Block("bone_names", offset="ofs_bone_names", count="num_bones", record=Bytes(64)),
        Block("frames", offset="ofs_frames", count="num_frames", record=md4Frame_t),
        Chain("lods", offset="ofs_lods", count="num_lods", section=lod),
    ),
    end="ofs_end",
)

# -- limits and rules -------------------------------------------------------------------------

SURFACES = "lods/surfaces"
limits = (
    Limit("num_bones", 128, ("format", "engine"), "MD4_MAX_BONES",
          "qfiles.h MD4_MAX_BONES; the renderer's bone array"),
    Limit("num_verts", 1000, ("engine",), "MD4_SHADER_MAX_VERTEXES",
          "Quake III R_LoadMD4: numVerts > SHADER_MAX_VERTEXES", scope="surface", within=SURFACES),
    Limit("num_triangles", 2000, ("engine",), "MD4_SHADER_MAX_INDEXES",
          "Quake III R_LoadMD4: numTriangles*3 > SHADER_MAX_INDEXES (6000)", scope="surface",
          within=SURFACES),
)

rules = (
    Positive("num_frames", "MD4_NO_FRAMES"),
    Positive("num_lods", "MD4_NO_LODS"),
    IndexRange("triangles", "indexes", "num_verts", "MD4_TRIANGLE_INDEX", "surface vertex",
               within=SURFACES),
    IndexRange("weights", "bone_index", "/num_bones", "MD4_WEIGHT_BONE_INDEX", "bone",
               within=SURFACES),
    IndexRange("bone_references", "", "/num_bones", "MD4_BONE_REFERENCE_INDEX", "bone",
               within=SURFACES),
    WeightSum("verts", "num_weights", "weights", "bone_weight", "MD4_WEIGHT_SUM",
              within=SURFACES),
    Finite("frames", "bones/matrix", "MD4_BONE_MATRIX_FINITE"),
    Finite("weights", "offset", "MD4_WEIGHT_OFFSET_FINITE", within=SURFACES),
    Terminated(None, "name", "MD4_NAME_UNTERMINATED"),
    Terminated("bone_names", "", "MD4_BONE_NAME_UNTERMINATED"),
    Terminated(None, "name", "MD4_SURFACE_NAME_UNTERMINATED", within=SURFACES),
    Terminated(None, "shader", "MD4_SHADER_NAME_UNTERMINATED", within=SURFACES),
)

views = dict(
    bone_matrices=lambda d, frames=slice(None): d["frames"]["bones"]["matrix"][frames],
    bone_names=lambda d: [n.split(b"\0", 1)[0].decode("latin-1") for n in d["bone_names"].tolist()],
)

register(FormatSpec(
    id="md4",
    title="Quake III skeletal model (IDP4 v1)",
    extensions=(".md4",),
    engine="binary",
    grammar=grammar,
    magic=b"IDP4",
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
