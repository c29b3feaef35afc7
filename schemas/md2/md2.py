"""Quake II alias model, `.md2` (IDP2 version 8).

Source: id-Software/Quake-2 `qcommon/qfiles.h` (structs and limits), `ref_gl/gl_model.c`
`Mod_LoadAliasModel` (what the engine enforces), `ref_gl/anorms.h` (normal table), and
Quake-2-Tools `qdata/models.c` (the writer). Facts and decisions: spec_notes/md2.md.
"""

import numpy as np
from construct import Bytes, Const, Float32l, Int8ub, Int16sl, Int32sl, Struct, this

from modelgram.runtime.binary import BinaryGrammar, Block, Expect, RunList
from modelgram.runtime.catalogue import Severity
from modelgram.runtime.scene.quantize import dequantize, lookup, normalise_pixels
from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import Finite, IndexRange, Limit, Positive, RunListWalk, Terminated

# -- records ----------------------------------------------------------------------------------

dmdl_t = Struct(
    "ident" / Const(b"IDP2"),
    "version" / Expect(Int32sl, 8),     # ALIAS_VERSION
    "skinwidth" / Int32sl,              # pixels
    "skinheight" / Int32sl,
    "framesize" / Int32sl,              # bytes per frame: 40 + 4 * num_xyz
    "num_skins" / Int32sl,
    "num_xyz" / Int32sl,
    "num_st" / Int32sl,                 # can exceed num_xyz because of texture seams
    "num_tris" / Int32sl,
    "num_glcmds" / Int32sl,             # 32-bit words, the terminating 0 included
    "num_frames" / Int32sl,
    "ofs_skins" / Int32sl,              # every offset is absolute
    "ofs_st" / Int32sl,
    "ofs_tris" / Int32sl,
    "ofs_frames" / Int32sl,
    "ofs_glcmds" / Int32sl,
    "ofs_end" / Int32sl,
)

skin_t = Bytes(64)                       # MAX_SKINNAME, NUL-padded path of a .pcx

dstvert_t = Struct(
    "s" / Int16sl,                       # pixels
    "t" / Int16sl,
)

dtriangle_t = Struct(
    "index_xyz" / Int16sl[3],
    "index_st" / Int16sl[3],
)

dtrivertx_t = Struct(
    "v" / Int8ub[3],                     # packed position, scaled and translated per frame
    "lightnormalindex" / Int8ub,         # into NORMALS
)

daliasframe_t = Struct(
    "scale" / Float32l[3],
    "translate" / Float32l[3],
    "name" / Bytes(16),
    "verts" / dtrivertx_t[this.num_xyz],
)

glcmd_vertex_t = Struct(
    "s" / Float32l,                      # already normalised, with qdata's half-texel offset
    "t" / Float32l,
    "index_xyz" / Int32sl,
)

# -- file layout, in the order qdata writes it -------------------------------------------------

grammar = BinaryGrammar(
    name="md2",
    header=dmdl_t,
    blocks=(
        Block("skins", offset="ofs_skins", count="num_skins", record=skin_t),
        Block("st", offset="ofs_st", count="num_st", record=dstvert_t),
        Block("tris", offset="ofs_tris", count="num_tris", record=dtriangle_t),
        Block("frames", offset="ofs_frames", count="num_frames", record=daliasframe_t,
              record_size="framesize"),
        Block("glcmds", offset="ofs_glcmds", count="num_glcmds", record=Int32sl),
    ),
    end="ofs_end",
    runlists=(glcmds := RunList("glcmds", item=glcmd_vertex_t, positive="strip", negative="fan"),),
)

# -- the 162 vertex normals of anorms.h (NUMVERTEXNORMALS) --------------------------------------

NORMALS = np.array([
    (-0.525731, 0.000000, 0.850651), (-0.442863, 0.238856, 0.864188), (-0.295242, 0.000000, 0.955423),
    (-0.309017, 0.500000, 0.809017), (-0.162460, 0.262866, 0.951056), (0.000000, 0.000000, 1.000000),
    (0.000000, 0.850651, 0.525731), (-0.147621, 0.716567, 0.681718), (0.147621, 0.716567, 0.681718),
    (0.000000, 0.525731, 0.850651), (0.309017, 0.500000, 0.809017), (0.525731, 0.000000, 0.850651),
    (0.295242, 0.000000, 0.955423), (0.442863, 0.238856, 0.864188), (0.162460, 0.262866, 0.951056),
    (-0.681718, 0.147621, 0.716567), (-0.809017, 0.309017, 0.500000), (-0.587785, 0.425325, 0.688191),
    (-0.850651, 0.525731, 0.000000), (-0.864188, 0.442863, 0.238856), (-0.716567, 0.681718, 0.147621),
    (-0.688191, 0.587785, 0.425325), (-0.500000, 0.809017, 0.309017), (-0.238856, 0.864188, 0.442863),
    (-0.425325, 0.688191, 0.587785), (-0.716567, 0.681718, -0.147621), (-0.500000, 0.809017, -0.309017),
    (-0.525731, 0.850651, 0.000000), (0.000000, 0.850651, -0.525731), (-0.238856, 0.864188, -0.442863),
    (0.000000, 0.955423, -0.295242), (-0.262866, 0.951056, -0.162460), (0.000000, 1.000000, 0.000000),
    (0.000000, 0.955423, 0.295242), (-0.262866, 0.951056, 0.162460), (0.238856, 0.864188, 0.442863),
    (0.262866, 0.951056, 0.162460), (0.500000, 0.809017, 0.309017), (0.238856, 0.864188, -0.442863),
    (0.262866, 0.951056, -0.162460), (0.500000, 0.809017, -0.309017), (0.850651, 0.525731, 0.000000),
    (0.716567, 0.681718, 0.147621), (0.716567, 0.681718, -0.147621), (0.525731, 0.850651, 0.000000),
    (0.425325, 0.688191, 0.587785), (0.864188, 0.442863, 0.238856), (0.688191, 0.587785, 0.425325),
    (0.809017, 0.309017, 0.500000), (0.681718, 0.147621, 0.716567), (0.587785, 0.425325, 0.688191),
    (0.955423, 0.295242, 0.000000), (1.000000, 0.000000, 0.000000), (0.951056, 0.162460, 0.262866),
    (0.850651, -0.525731, 0.000000), (0.955423, -0.295242, 0.000000), (0.864188, -0.442863, 0.238856),
    (0.951056, -0.162460, 0.262866), (0.809017, -0.309017, 0.500000), (0.681718, -0.147621, 0.716567),
    (0.850651, 0.000000, 0.525731), (0.864188, 0.442863, -0.238856), (0.809017, 0.309017, -0.500000),
    (0.951056, 0.162460, -0.262866), (0.525731, 0.000000, -0.850651), (0.681718, 0.147621, -0.716567),
    (0.681718, -0.147621, -0.716567), (0.850651, 0.000000, -0.525731), (0.809017, -0.309017, -0.500000),
    (0.864188, -0.442863, -0.238856), (0.951056, -0.162460, -0.262866), (0.147621, 0.716567, -0.681718),
    (0.309017, 0.500000, -0.809017), (0.425325, 0.688191, -0.587785), (0.442863, 0.238856, -0.864188),
    (0.587785, 0.425325, -0.688191), (0.688191, 0.587785, -0.425325), (-0.147621, 0.716567, -0.681718),
    (-0.309017, 0.500000, -0.809017), (0.000000, 0.525731, -0.850651), (-0.525731, 0.000000, -0.850651),
    (-0.442863, 0.238856, -0.864188), (-0.295242, 0.000000, -0.955423), (-0.162460, 0.262866, -0.951056),
    (0.000000, 0.000000, -1.000000), (0.295242, 0.000000, -0.955423), (0.162460, 0.262866, -0.951056),
    (-0.442863, -0.238856, -0.864188), (-0.309017, -0.500000, -0.809017), (-0.162460, -0.262866, -0.951056),
    (0.000000, -0.850651, -0.525731), (-0.147621, -0.716567, -0.681718), (0.147621, -0.716567, -0.681718),
    (0.000000, -0.525731, -0.850651), (0.309017, -0.500000, -0.809017), (0.442863, -0.238856, -0.864188),
    (0.162460, -0.262866, -0.951056), (0.238856, -0.864188, -0.442863), (0.500000, -0.809017, -0.309017),
    (0.425325, -0.688191, -0.587785), (0.716567, -0.681718, -0.147621), (0.688191, -0.587785, -0.425325),
    (0.587785, -0.425325, -0.688191), (0.000000, -0.955423, -0.295242), (0.000000, -1.000000, 0.000000),
    (0.262866, -0.951056, -0.162460), (0.000000, -0.850651, 0.525731), (0.000000, -0.955423, 0.295242),
    (0.238856, -0.864188, 0.442863), (0.262866, -0.951056, 0.162460), (0.500000, -0.809017, 0.309017),
    (0.716567, -0.681718, 0.147621), (0.525731, -0.850651, 0.000000), (-0.238856, -0.864188, -0.442863),
    (-0.500000, -0.809017, -0.309017), (-0.262866, -0.951056, -0.162460), (-0.850651, -0.525731, 0.000000),
    (-0.716567, -0.681718, -0.147621), (-0.716567, -0.681718, 0.147621), (-0.525731, -0.850651, 0.000000),
    (-0.500000, -0.809017, 0.309017), (-0.238856, -0.864188, 0.442863), (-0.262866, -0.951056, 0.162460),
    (-0.864188, -0.442863, 0.238856), (-0.809017, -0.309017, 0.500000), (-0.688191, -0.587785, 0.425325),
    (-0.681718, -0.147621, 0.716567), (-0.442863, -0.238856, 0.864188), (-0.587785, -0.425325, 0.688191),
    (-0.309017, -0.500000, 0.809017), (-0.147621, -0.716567, 0.681718), (-0.425325, -0.688191, 0.587785),
    (-0.162460, -0.262866, 0.951056), (0.442863, -0.238856, 0.864188), (0.162460, -0.262866, 0.951056),
    (0.309017, -0.500000, 0.809017), (0.147621, -0.716567, 0.681718), (0.000000, -0.525731, 0.850651),
    (0.425325, -0.688191, 0.587785), (0.587785, -0.425325, 0.688191), (0.688191, -0.587785, 0.425325),
    (-0.955423, 0.295242, 0.000000), (-0.951056, 0.162460, 0.262866), (-1.000000, 0.000000, 0.000000),
    (-0.850651, 0.000000, 0.525731), (-0.955423, -0.295242, 0.000000), (-0.951056, -0.162460, 0.262866),
    (-0.864188, 0.442863, -0.238856), (-0.951056, 0.162460, -0.262866), (-0.809017, 0.309017, -0.500000),
    (-0.864188, -0.442863, -0.238856), (-0.951056, -0.162460, -0.262866), (-0.809017, -0.309017, -0.500000),
    (-0.681718, 0.147621, -0.716567), (-0.681718, -0.147621, -0.716567), (-0.850651, 0.000000, -0.525731),
    (-0.688191, 0.587785, -0.425325), (-0.587785, 0.425325, -0.688191), (-0.425325, 0.688191, -0.587785),
    (-0.425325, -0.688191, -0.587785), (-0.587785, -0.425325, -0.688191), (-0.688191, -0.587785, -0.425325),
], dtype=np.float32)

# -- limits (qfiles.h unless said) --------------------------------------------------------------

limits = (
    Limit("num_tris", 4096, ("format",), "MD2_MAX_TRIANGLES", "qfiles.h MAX_TRIANGLES"),
    Limit("num_xyz", 2048, ("format", "engine"), "MD2_MAX_VERTS",
          "qfiles.h MAX_VERTS; gl_model.c rejects more"),
    Limit("num_frames", 512, ("format",), "MD2_MAX_FRAMES", "qfiles.h MAX_FRAMES"),
    Limit("num_skins", 32, ("format", "engine"), "MD2_MAX_SKINS",
          "qfiles.h MAX_MD2SKINS; the renderer's skins[32]"),
    Limit("skinheight", 480, ("engine",), "MD2_MAX_SKIN_HEIGHT",
          "gl_local.h MAX_LBM_HEIGHT; gl_model.c rejects more"),
    Limit("num_st", 2048, ("tool",), "MD2_MAX_ST", "qdata's st buffer (MAX_VERTS)",
          severity=Severity.WARNING),
)

rules = (
    Positive("num_xyz", "MD2_NO_VERTICES"),
    Positive("num_st", "MD2_NO_ST"),
    Positive("num_tris", "MD2_NO_TRIANGLES"),
    Positive("num_frames", "MD2_NO_FRAMES"),
    IndexRange("tris", "index_xyz", "num_xyz", "MD2_TRIANGLE_XYZ_INDEX", "frame vertex"),
    IndexRange("tris", "index_st", "num_st", "MD2_TRIANGLE_ST_INDEX", "st coordinate"),
    IndexRange("frames", "verts/lightnormalindex", len(NORMALS), "MD2_NORMAL_INDEX",
               "NUMVERTEXNORMALS"),
    RunListWalk(glcmds, "index_xyz", "num_xyz", "MD2_GLCMD_WALK", "MD2_GLCMD_XYZ_INDEX",
                "frame vertex"),
    Finite("frames", "scale", "MD2_FRAME_SCALE_FINITE"),
    Finite("frames", "translate", "MD2_FRAME_TRANSLATE_FINITE"),
    Terminated("skins", "", "MD2_SKIN_NAME_UNTERMINATED"),
    Terminated("frames", "name", "MD2_FRAME_NAME_UNTERMINATED"),
)

# -- decoded views ------------------------------------------------------------------------------

# `frames` selects frames (an index, a slice or an index array) before decoding, and
# `vertices` (an index array, repeats allowed) the normals' vertices: one byte each to pick.
views = dict(
    positions=lambda d, frames=slice(None): dequantize(
        d["frames"]["verts"]["v"][frames], d["frames"]["scale"][frames],
        d["frames"]["translate"][frames]),
    normals=lambda d, frames=slice(None), vertices=slice(None): lookup(
        NORMALS, d["frames"]["verts"]["lightnormalindex"][frames][..., vertices]),
    uvs=lambda d: np.stack([normalise_pixels(d["st"]["s"], d["skinwidth"]),
                            normalise_pixels(d["st"]["t"], d["skinheight"])], axis=-1),
    frame_names=lambda d: [n.decode("latin-1") for n in d["frames"]["name"].tolist()],
    skin_names=lambda d: [n.decode("latin-1") for n in d["skins"].tolist()],
)

register(FormatSpec(
    id="md2",
    title="Quake II model (IDP2 v8)",
    extensions=(".md2",),
    engine="binary",
    grammar=grammar,
    magic=b"IDP2",
    limits=limits,
    rules=rules,
    profiles={"default": frozenset({"format", "engine"}),
              "format": frozenset({"format"}),
              "engine": frozenset({"engine"}),
              "strict": frozenset({"format", "engine", "tool"})},
    views=views,
    scene="modelgram.schemas.md2.scene",
    spec_note="spec_notes/md2.md",
))
