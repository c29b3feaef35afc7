"""Doom 3 mesh, `.md5mesh` (MD5Version 10).

Source: dhewm/dhewm3 `neo/renderer/Model_md5.cpp` (`idRenderModelMD5::LoadModel`,
`ParseJoint`, `idMD5Mesh::ParseMesh`), `neo/idlib/Lexer.cpp` (tokens), id's writer
`neo/MayaImport/maya_main.cpp`. Facts and decisions: spec_notes/md5.md.
"""

from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import IndexRange, Ordinal, Parent
from modelgram.runtime.text import (
    FLOAT, INT, STRING, Column, Count, Field, Keyword, Optional, Punct, Repeat, Several,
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
            Optional(Keyword("name"), Field("name", STRING), present="name"),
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
rules = (
    Parent("joints", "parent", "MD5_JOINT_PARENT"),
    IndexRange("weights", "joint", "/num_joints", "MD5_WEIGHT_JOINT_INDEX", "joint", within=M),
    IndexRange("tris", "indexes", "num_verts", "MD5_TRIANGLE_INDEX", "mesh vertex", within=M),
    IndexRange("verts", "start_weight", "num_weights", "MD5_VERTEX_WEIGHT_INDEX", "mesh weight",
               within=M),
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
    spec_note="spec_notes/md5.md",
))
