"""Quake III Arena model, `.md3` (IDP3 version 15).

Source: id-Software/Quake-III-Arena `code/qcommon/qfiles.h` (structs and MD3_MAX_*),
`code/renderer/tr_model.c` `R_LoadMD3` (what the engine enforces), `tr_surface.c` (normal
decode), `common/mathlib.c` `NormalToLatLong` (normal encode), GtkRadiant q3data `models.c`
(the writer's layout); ioquake3 `renderergl1/tr_model.c` for its `>=` checks.
Facts and decisions: spec_notes/md3.md.
"""

from construct import Bytes, Const, Float32l, Int16sl, Int16ul, Int32sl, Struct

from modelgram.runtime.binary import BinaryGrammar, Block, Chain, Expect, Section
from modelgram.runtime.scene.quantize import latlong_normals, scale
from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import Equals, Finite, IndexRange, Limit, Positive, Terminated

MD3_XYZ_SCALE = 1.0 / 64

# -- records ----------------------------------------------------------------------------------

md3Header_t = Struct(
    "ident" / Const(b"IDP3"),
    "version" / Expect(Int32sl, 15),     # MD3_VERSION
    "name" / Bytes(64),                  # MAX_QPATH
    "flags" / Int32sl,
    "num_frames" / Int32sl,
    "num_tags" / Int32sl,                # per frame
    "num_surfaces" / Int32sl,
    "num_skins" / Int32sl,               # not read by the engine
    "ofs_frames" / Int32sl,              # absolute
    "ofs_tags" / Int32sl,                # num_frames x num_tags, frame-major
    "ofs_surfaces" / Int32sl,            # first surface; each next one at its start + ofs_end
    "ofs_end" / Int32sl,
)

md3Frame_t = Struct(
    "bounds" / Float32l[3][2],          # float bounds[2][3]: mins, maxs (construct nests the other way)
    "local_origin" / Float32l[3],
    "radius" / Float32l,
    "name" / Bytes(16),
)

md3Tag_t = Struct(
    "name" / Bytes(64),
    "origin" / Float32l[3],
    "axis" / Float32l[3][3],            # three axis vectors
)

md3Surface_t = Struct(
    "ident" / Bytes(4),                  # q3data writes IDP3; the engine never reads it
    "name" / Bytes(64),
    "flags" / Int32sl,
    "num_frames" / Int32sl,              # must equal the header's
    "num_shaders" / Int32sl,
    "num_verts" / Int32sl,
    "num_triangles" / Int32sl,
    "ofs_triangles" / Int32sl,           # every surface offset is relative to the surface
    "ofs_shaders" / Int32sl,
    "ofs_st" / Int32sl,
    "ofs_xyznormals" / Int32sl,          # num_frames x num_verts, frame-major
    "ofs_end" / Int32sl,                 # the surface's size: the next surface starts there
)

md3Shader_t = Struct(
    "name" / Bytes(64),
    "shader_index" / Int32sl,            # filled in by the engine at load time; written 0
)

md3Triangle_t = Struct("indexes" / Int32sl[3])

md3St_t = Struct("st" / Float32l[2])     # already normalised

md3XyzNormal_t = Struct(
    "xyz" / Int16sl[3],                  # x MD3_XYZ_SCALE
    "normal" / Int16ul,                  # low byte zenith, high byte azimuth
)

# -- layout, in the order q3data writes it (shaders before triangles, unlike the fields) -------

surface = Section(
    header=md3Surface_t,
    blocks=(
        Block("shaders", offset="ofs_shaders", count="num_shaders", record=md3Shader_t),
        Block("triangles", offset="ofs_triangles", count="num_triangles", record=md3Triangle_t),
        Block("st", offset="ofs_st", count="num_verts", record=md3St_t),
        Block("xyznormals", offset="ofs_xyznormals", count=("num_frames", "num_verts"),
              record=md3XyzNormal_t),
    ),
    end="ofs_end",
)

grammar = BinaryGrammar(
    name="md3",
    header=md3Header_t,
    blocks=(
        Block("frames", offset="ofs_frames", count="num_frames", record=md3Frame_t),
        Block("tags", offset="ofs_tags", count=("num_frames", "num_tags"), record=md3Tag_t),
        Chain("surfaces", offset="ofs_surfaces", count="num_surfaces", section=surface),
    ),
    end="ofs_end",
)

# -- limits ---------------------------------------------------------------------------------------
# format: qfiles.h MD3_MAX_* (q3data's arrays; the loaders do not check them)
# engine: Quake III's R_LoadMD3 (`numVerts > SHADER_MAX_VERTEXES`, `numTriangles*3 >
#         SHADER_MAX_INDEXES`); ioq3: ioquake3's R_LoadMD3, which rejects at `>=`.

S = "surfaces"
limits = (
    Limit("num_frames", 1024, ("format",), "MD3_MAX_FRAMES", "qfiles.h MD3_MAX_FRAMES"),
    Limit("num_surfaces", 32, ("format",), "MD3_MAX_SURFACES", "qfiles.h MD3_MAX_SURFACES"),
    Limit("num_tags", 16, ("format",), "MD3_MAX_TAGS", "qfiles.h MD3_MAX_TAGS", scope="frame"),
    Limit("num_triangles", 8192, ("format",), "MD3_MAX_TRIANGLES", "qfiles.h MD3_MAX_TRIANGLES",
          scope="surface", within=S),
    Limit("num_verts", 4096, ("format",), "MD3_MAX_VERTS", "qfiles.h MD3_MAX_VERTS",
          scope="surface", within=S),
    Limit("num_shaders", 256, ("format",), "MD3_MAX_SHADERS", "qfiles.h MD3_MAX_SHADERS",
          scope="surface", within=S),
    Limit("num_verts", 1000, ("engine",), "MD3_SHADER_MAX_VERTEXES",
          "Quake III tr_model.c: numVerts > SHADER_MAX_VERTEXES", scope="surface", within=S),
    Limit("num_triangles", 2000, ("engine",), "MD3_SHADER_MAX_INDEXES",
          "Quake III tr_model.c: numTriangles*3 > SHADER_MAX_INDEXES (6000)", scope="surface",
          within=S),
    Limit("num_verts", 1000, ("ioq3",), "MD3_IOQ3_SHADER_MAX_VERTEXES",
          "ioquake3 tr_model.c: numVerts >= SHADER_MAX_VERTEXES", scope="surface", within=S,
          inclusive=True),
    Limit("num_triangles", 2000, ("ioq3",), "MD3_IOQ3_SHADER_MAX_INDEXES",
          "ioquake3 tr_model.c: numTriangles*3 >= SHADER_MAX_INDEXES (6000)", scope="surface",
          within=S, inclusive=True),
)

rules = (
    Positive("num_frames", "MD3_NO_FRAMES"),
    Equals("num_frames", "/num_frames", "MD3_SURFACE_FRAMES", within=S,
           doc="Every surface has as many frames as the model (R_LoadMD3 rejects others)."),
    IndexRange("triangles", "indexes", "num_verts", "MD3_TRIANGLE_INDEX", "surface vertex",
               within=S),
    Finite("frames", "bounds", "MD3_FRAME_BOUNDS_FINITE"),
    Finite("frames", "local_origin", "MD3_FRAME_ORIGIN_FINITE"),
    Finite("frames", "radius", "MD3_FRAME_RADIUS_FINITE"),
    Finite("tags", "origin", "MD3_TAG_ORIGIN_FINITE"),
    Finite("tags", "axis", "MD3_TAG_AXIS_FINITE"),
    Finite("st", "st", "MD3_ST_FINITE", within=S),
    Terminated(None, "name", "MD3_NAME_UNTERMINATED"),
    Terminated("frames", "name", "MD3_FRAME_NAME_UNTERMINATED"),
    Terminated("tags", "name", "MD3_TAG_NAME_UNTERMINATED"),
    Terminated(None, "name", "MD3_SURFACE_NAME_UNTERMINATED", within=S),
    Terminated("shaders", "name", "MD3_SHADER_NAME_UNTERMINATED", within=S),
)

# -- decoded views (per surface: `surface` is its index; `frames` selects frames) --------------

views = dict(
    positions=lambda d, surface, frames=slice(None): scale(
        d["surfaces"][surface]["xyznormals"]["xyz"][frames], MD3_XYZ_SCALE),
    normals=lambda d, surface, frames=slice(None): latlong_normals(
        d["surfaces"][surface]["xyznormals"]["normal"][frames]),
    uvs=lambda d, surface: d["surfaces"][surface]["st"]["st"],
    tag_origins=lambda d: d["tags"]["origin"],
    tag_axes=lambda d: d["tags"]["axis"],
    frame_names=lambda d: [n.split(b"\0", 1)[0].decode("latin-1") for n in d["frames"]["name"].tolist()],
    tag_names=lambda d: [n.split(b"\0", 1)[0].decode("latin-1") for n in d["tags"]["name"][0].tolist()]
    if d["tags"].size else [],
)

register(FormatSpec(
    id="md3",
    title="Quake III model (IDP3 v15)",
    extensions=(".md3",),
    engine="binary",
    grammar=grammar,
    magic=b"IDP3",
    limits=limits,
    rules=rules,
    profiles={"default": frozenset({"format", "engine"}),
              "format": frozenset({"format"}),
              "engine": frozenset({"engine"}),
              "ioq3": frozenset({"ioq3"}),
              "strict": frozenset({"format", "engine", "ioq3"})},
    views=views,
    scene="modelgram.schemas.md3.scene",
    spec_note="spec_notes/md3.md",
))
