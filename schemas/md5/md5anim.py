"""Doom 3 animation, `.md5anim` (MD5Version 10).

Source: dhewm/dhewm3 `neo/game/anim/Anim.cpp` (`idMD5Anim::LoadAnim`), `neo/game/anim/Anim.h`
(the ANIM_TX..ANIM_QZ bits), id's writer `neo/MayaImport/maya_main.cpp`. Facts and
decisions: spec_notes/md5.md.
"""

from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.rules import (
    AtMost, IndexRange, Length, ListOrdinal, Parent, Positive, RowCount, SingleRoot, Span,
    UnitLength,
)
from modelgram.runtime.text import (
    FLOAT, INT, STRING, Column, Count, Field, Keyword, Lexer, Punct, Repeat, Table, TextGrammar,
    Values, Vec,
)
from modelgram.schemas.md5.md5mesh import QUATERNION_TOLERANCE, header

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
    lexer=Lexer(number_blocks=True),        # idLexer's rules; a frame's numbers read at once
)

rules = (
    Positive("num_frames", "MD5ANIM_NO_FRAMES"),
    Positive("num_joints", "MD5ANIM_NO_JOINTS"),
    Positive("frame_rate", "MD5ANIM_FRAME_RATE",
             doc="frameRate must be greater than zero: the loader refuses only a negative one, "
                 "then divides by it for the animation's length (a 0 crashes it)."),
    AtMost("num_animated_components", "num_joints", "MD5ANIM_COMPONENT_COUNT", factor=6,
           doc="numAnimatedComponents must be at most 6 x numJoints (the loader's check)."),
    IndexRange("hierarchy", "flags", 64, "MD5ANIM_JOINT_FLAGS",
               "six component bits ANIM_TX..ANIM_QZ: flags & ~63 must be 0"),
    Parent("hierarchy", "parent", "MD5ANIM_PARENT_INDEX"),
    SingleRoot("hierarchy", "parent", "MD5ANIM_ROOT",
               doc="Only joint 0 may be a root: 'Animations may have only one root joint'."),
    Span("hierarchy", "start_index", "flags", "num_animated_components", "MD5ANIM_COMPONENT_RANGE",
         "animated components", bits=63, start_code="MD5ANIM_START_INDEX",
         doc="A joint reads one frame value per set flag bit from startIndex: startIndex + "
             "popcount(flags) must be at most numAnimatedComponents (the loader does not check; "
             "it reads past the frame). The loader itself checks 0 <= startIndex < "
             "numAnimatedComponents whenever that is not 0 (MD5ANIM_START_INDEX)."),
    RowCount("bounds", "frames", "MD5ANIM_BOUNDS_COUNT",
             doc="bounds must have one ( min ) ( max ) row per frame."),
    RowCount("baseframe", "hierarchy", "MD5ANIM_BASEFRAME_COUNT",
             doc="baseframe must have one ( position ) ( orientation ) row per joint."),
    UnitLength("baseframe", "orientation", "MD5ANIM_BASEFRAME_QUATERNION", QUATERNION_TOLERANCE,
               doc="A baseframe orientation is the (x, y, z) of a unit quaternion: |xyz| must "
                   "be at most 1 (+1e-5)."),
    ListOrdinal("frames", "index", "MD5ANIM_FRAME_NUMBER",
                doc="Frames must be numbered 0, 1, 2, ... in order ('Expected frame number')."),
    Length("values", "/num_animated_components", "MD5ANIM_FRAME_LENGTH", within="frames",
           doc="Each frame holds exactly numAnimatedComponents values (the loader reads that "
               "many, then expects '}')."),
)

# The cross-file check (check_anim_against_mesh in schemas/md5/links.py): Doom 3's
# idMD5Anim::CheckModelHierarchy refuses an animation whose joints are not the mesh's.
E = Severity.ERROR
MESH_CODES = (
    Code("MD5ANIM_MESH_JOINT_COUNT", E, "the animation has {value} joints, the mesh {expected}",
         "LINKS", "An animation must have as many joints as the md5mesh it plays on "
                  "(CheckModelHierarchy: 'different # of joints')."),
    Code("MD5ANIM_MESH_JOINT_NAME", E, "{field} is {value!r}, the mesh's joint {index} is "
         "{expected!r}", "LINKS", "Joint i of an animation must be named as the mesh's joint i "
                                  "(CheckModelHierarchy: 'joint names don't match')."),
    Code("MD5ANIM_MESH_JOINT_PARENT", E, "{field} is {value}, the mesh's joint {index} has parent "
         "{expected}", "LINKS", "Joint i of an animation must have the parent of the mesh's "
                                "joint i (CheckModelHierarchy: 'different joint hierarchy')."),
)

register(FormatSpec(
    id="md5anim",
    title="Doom 3 animation (MD5Version 10)",
    extensions=(".md5anim",),
    engine="text",
    grammar=grammar,
    sniff=lambda head: head.lstrip().startswith(b"MD5Version") and b"numAnimatedComponents" in head,
    rules=rules,
    codes=tuple(c for r in rules for c in r.codes()) + MESH_CODES,
    profiles={"default": frozenset({"engine"}), "strict": frozenset({"engine"})},
    scene="modelgram.schemas.md5.scene",
    spec_note="spec_notes/md5.md",
))
