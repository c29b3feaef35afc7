"""Doom 3 camera animation, `.md5camera` (MD5Version 10).

Source: dhewm/dhewm3 `neo/game/Camera.cpp` (`idCameraAnim::LoadAnim`). Facts and decisions:
spec_notes/md5.md.
"""

from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import IndexRange, Positive
from modelgram.runtime.text import (
    FLOAT, INT, Column, Count, Field, Keyword, Punct, Table, TextGrammar, Vec,
)
from modelgram.schemas.md5mesh import header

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
    IndexRange("cuts", "frame", "num_frames", "MD5CAMERA_CUT_FRAME", "camera frame"),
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
    spec_note="spec_notes/md5.md",
))
