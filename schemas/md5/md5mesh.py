"""Doom 3 mesh, `.md5mesh` (MD5Version 10).

Source: dhewm/dhewm3 `neo/renderer/Model_md5.cpp` (`idRenderModelMD5::LoadModel`,
`ParseJoint`, `idMD5Mesh::ParseMesh`), `neo/idlib/Lexer.cpp` (tokens), id's writer
`neo/MayaImport/maya_main.cpp`. Facts and decisions: spec_notes/md5.md.
"""

from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import IndexRange, Ordinal, Parent, Span, SpanSum, UnitLength
from modelgram.runtime.text import (
    FLOAT, INT, STRING, Column, Count, Field, IfPresent, Keyword, Punct, Repeat, Several,
    Table, TextGrammar, Vec,
)

header = (
    Keyword("MD5Version", before=""), Field("version", INT, expect=10),
    Keyword("commandline"), Field("commandline", STRING),
)

grammar = TextGrammar(
    name="md5mesh",
    elements=(
        *header,
        Keyword("numJoints", before="\n\n"), Count("num_joints", of="joints"),
        Keyword("numMeshes"), Count("num_meshes", of="meshes"),
        Keyword("joints", before="\n\n"), Punct("{"),
        Table("joints", None, (Column("name", STRING), Column("parent", INT),
                               Vec("position", 3), Vec("orientation", 3))),
        Punct("}", before="\n"),
        Repeat("meshes", (
            Keyword("mesh", before="\n\n"), Punct("{"),
            IfPresent(Keyword("name"), Field("name", STRING), present="name"),
            Keyword("shader"), Field("shader", STRING),
            Keyword("numverts", before="\n\n"), Count("num_verts", of="verts"),
            Table("verts", "vert", (Column("index", INT), Vec("st", 2),
                                    Column("start_weight", INT), Column("count_weight", INT))),
            Keyword("numtris", before="\n\n"), Count("num_tris", of="tris"),
            Table("tris", "tri", (Column("index", INT), Several("indexes", 3, INT))),
            Keyword("numweights", before="\n\n"), Count("num_weights", of="weights"),
            Table("weights", "weight", (Column("index", INT), Column("joint", INT),
                                        Column("bias", FLOAT), Vec("position", 3))),
            Punct("}", before="\n"),
        )),
    ),
)

M = "meshes"
# Tolerances: id's exporter writes six decimals, so a unit quaternion's (x, y, z) may come out
# up to ~4e-7 longer than 1 (Bob's do), and four biases may sum to 1 +- 2e-6.
QUATERNION_TOLERANCE = 1e-5
BIAS_TOLERANCE = 1e-3
rules = (
    Parent("joints", "parent", "MD5_JOINT_PARENT"),
    UnitLength("joints", "orientation", "MD5_JOINT_QUATERNION", QUATERNION_TOLERANCE,
               doc="A joint orientation is the (x, y, z) of a unit quaternion: |xyz| must be at "
                   "most 1 (+1e-5). Longer, the engine's w = sqrt(|1 - |xyz|^2|) makes a "
                   "quaternion that is not a unit one and a matrix that is not a rotation "
                   "(assimp takes w = 0 instead)."),
    IndexRange("weights", "joint", "/num_joints", "MD5_WEIGHT_JOINT_INDEX", "joint", within=M),
    IndexRange("tris", "indexes", "num_verts", "MD5_TRIANGLE_INDEX", "mesh vertex", within=M),
    Span("verts", "start_weight", "count_weight", "weights", "MD5_VERTEX_WEIGHT_RANGE", "weights",
         empty_code="MD5_VERTEX_NO_WEIGHTS", start_code="MD5_VERTEX_WEIGHT_INDEX", within=M,
         doc="A vertex blends the countWeight weights from startWeight: startWeight + "
             "countWeight must be at most the mesh's number of weights (Doom 3 only warns, then "
             "reads past its weight list; assimp throws 'Invalid weight index')."),
    SpanSum("verts", "start_weight", "count_weight", "weights", "bias", "MD5_WEIGHT_BIAS_SUM",
            negative_code="MD5_WEIGHT_BIAS_NEGATIVE", zero_code="MD5_WEIGHT_BIAS_ZERO",
            tolerance=BIAS_TOLERANCE, within=M,
            doc="The biases of a vertex's weights should sum to 1 (+-1e-3): Doom 3 blends them "
                "as they are, so other sums scale the vertex about the joints (assimp "
                "normalises its bone weights but places the vertex with the raw biases)."),
    Ordinal("verts", "index", "MD5_VERT_NUMBER", within=M),
    Ordinal("tris", "index", "MD5_TRI_NUMBER", within=M),
    Ordinal("weights", "index", "MD5_WEIGHT_NUMBER", within=M),
)

register(FormatSpec(
    id="md5mesh",
    title="Doom 3 mesh (MD5Version 10)",
    extensions=(".md5mesh",),
    engine="text",
    grammar=grammar,
    sniff=lambda head: head.lstrip().startswith(b"MD5Version") and b"numMeshes" in head,
    rules=rules,
    profiles={"default": frozenset({"engine"}), "strict": frozenset({"engine"})},
    scene="modelgram.schemas.md5.scene",
    spec_note="spec_notes/md5.md",
    pair=("md5", "md5anim"),      # `--to md5`: the mesh and an md5anim an animation beside it
))
