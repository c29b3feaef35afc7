"""Doom 3 camera animation, `.md5camera` (MD5Version 10).

Source: dhewm/dhewm3 `neo/game/Camera.cpp` (`idCameraAnim::LoadAnim`). Facts and decisions:
spec_notes/md5.md.
"""

from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import Ascending, Between, Positive, UnitLength
from modelgram.runtime.text import (
    FLOAT, INT, Column, Count, Field, Keyword, Punct, Table, TextGrammar, Vec,
)
from modelgram.schemas.md5.md5mesh import QUATERNION_TOLERANCE, header

grammar = TextGrammar(
    name="md5camera",
    elements=(
        *header,
        Keyword("numFrames", before="\n\n"), Count("num_frames", of="camera"),
        Keyword("frameRate"), Field("frame_rate", INT),
        Keyword("numCuts"), Count("num_cuts", of="cuts"),
        Keyword("cuts", before="\n\n"), Punct("{"),
        Table("cuts", None, (Column("frame", INT),)),
        Punct("}", before="\n"),
        Keyword("camera", before="\n\n"), Punct("{"),
        Table("camera", None, (Vec("position", 3), Vec("orientation", 3), Column("fov", FLOAT))),
        Punct("}", before="\n"),
    ),
)

rules = (
    Positive("num_frames", "MD5CAMERA_NO_FRAMES"),
    Positive("frame_rate", "MD5CAMERA_FRAME_RATE"),
    Between("cuts", "frame", 1, "num_frames", "MD5CAMERA_CUT_FRAME", "camera frame",
            doc="A cut is a camera frame in 1 .. numFrames - 1 ('Invalid camera cut')."),
    Ascending("cuts", "frame", "MD5CAMERA_CUT_ORDER",
              doc="Cuts must ascend strictly: the loader does not check, but its playback skips "
                  "one frame per cut passed, in the order listed."),
    UnitLength("camera", "orientation", "MD5CAMERA_QUATERNION", QUATERNION_TOLERANCE,
               doc="A camera orientation is the (x, y, z) of a unit quaternion: |xyz| must be "
                   "at most 1 (+1e-5)."),
)

register(FormatSpec(
    id="md5camera",
    title="Doom 3 camera (MD5Version 10)",
    extensions=(".md5camera",),
    engine="text",
    grammar=grammar,
    sniff=lambda head: head.lstrip().startswith(b"MD5Version") and b"numCuts" in head,
    rules=rules,
    profiles={"default": frozenset({"engine"}), "strict": frozenset({"engine"})},
    scene="modelgram.schemas.md5.scene",
    spec_note="spec_notes/md5.md",
))
