"""Doom 3 animation, `.md5anim` (MD5Version 10).

Source: dhewm/dhewm3 `neo/game/anim/Anim.cpp` (`idMD5Anim::LoadAnim`), `neo/game/anim/Anim.h`
(the ANIM_TX..ANIM_QZ bits), id's writer `neo/MayaImport/maya_main.cpp`. Facts and
decisions: spec_notes/md5.md.
"""

from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import IndexRange, Parent, Positive
from modelgram.runtime.text import (
    FLOAT, INT, STRING, Column, Count, Field, Keyword, Punct, Repeat, Table, TextGrammar,
    Values, Vec,
)
from modelgram.schemas.md5mesh import header

grammar = TextGrammar(
    name="md5anim",
    elements=(
        *header,
        Keyword("numFrames", before="\n\n"), Count("num_frames", of="frames"),
        Keyword("numJoints"), Count("num_joints", of="hierarchy"),
        Keyword("frameRate"), Field("frame_rate", INT),
        Keyword("numAnimatedComponents"), Field("num_animated_components", INT),
        Keyword("hierarchy", before="\n\n"), Punct("{"),
        Table("hierarchy", None, (Column("name", STRING), Column("parent", INT),
                                  Column("flags", INT), Column("start_index", INT))),
        Punct("}", before="\n"),
        Keyword("bounds", before="\n\n"), Punct("{"),
        Table("bounds", None, (Vec("min", 3), Vec("max", 3))),
        Punct("}", before="\n"),
        Keyword("baseframe", before="\n\n"), Punct("{"),
        Table("baseframe", None, (Vec("position", 3), Vec("orientation", 3))),
        Punct("}", before="\n"),
        Repeat("frames", (
            Keyword("frame", before="\n\n"), Field("index", INT), Punct("{"),
            Values("values", FLOAT),
            Punct("}", before="\n"),
        )),
    ),
)

rules = (
    Positive("num_frames", "MD5ANIM_NO_FRAMES"),
    Positive("num_joints", "MD5ANIM_NO_JOINTS"),
    IndexRange("hierarchy", "flags", 64, "MD5ANIM_JOINT_FLAGS",
               "six component bits ANIM_TX..ANIM_QZ: flags & ~63 must be 0"),
    Parent("hierarchy", "parent", "MD5ANIM_PARENT_INDEX"),
    IndexRange("hierarchy", "start_index", "num_animated_components", "MD5ANIM_START_INDEX",
               "animated component"),
)

register(FormatSpec(
    id="md5anim",
    title="Doom 3 animation (MD5Version 10)",
    extensions=(".md5anim",),
    engine="text",
    grammar=grammar,
    sniff=lambda head: head.lstrip().startswith(b"MD5Version") and b"numAnimatedComponents" in head,
    rules=rules,
    profiles={"default": frozenset({"engine"}), "strict": frozenset({"engine"})},
    spec_note="spec_notes/md5.md",
))
