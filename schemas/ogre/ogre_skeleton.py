"""Ogre XML skeleton, `.skeleton.xml` (OgreXMLConverter's text form of a `.skeleton`).

Source: OGRECave/ogre `Tools/XMLConverter/docs/ogreskeletonxml.dtd` (written out as
`schemas/ogre/ogre_skeleton.xsd`) and `OgreXMLSkeletonSerializer.cpp`. Facts and decisions:
spec_notes/ogre.md.
"""

from modelgram.schemas.ogre.rules import BoneHierarchy, LinkBeside, ScaleForms, TrackBones
from modelgram.runtime.registry import FormatSpec, OtherForm, register
from modelgram.runtime.rules import Ascending, SchemaValid
from modelgram.runtime.xml import INT, STRING, AttrField, Records, XmlGrammar, sniff_root

XYZ = ("x", "y", "z")

transform = (                              # a bone's binding pose, a keyframe's change of it
    AttrField("rotation_angle", ("angle",), child="rotation"),                 # radians
    AttrField("rotation_axis", XYZ, child="rotation/axis"),
    AttrField("scale_factor", ("factor",), child="scale"),                     # uniform, or ...
    AttrField("scale", XYZ, child="scale"),                                    # ... per axis
)

grammar = XmlGrammar(
    name="ogre_skeleton",
    root="skeleton",
    schema="ogre/ogre_skeleton.xsd",
    # written as OgreXMLConverter writes: tabs, no encoding declared, <face v1="0" />
    indent="\t",
    declaration='<?xml version="1.0"?>',
    space_before_slash=True,
    max_depth=32,           # OgreXMLConverter's documents nest 9 levels at most
    records=(
        Records("bones", "bone", (AttrField("id", ("id",), kind=INT),
                                  AttrField("name", ("name",), kind=STRING),
                                  AttrField("position", XYZ, child="position"),
                                  *transform)),
        Records("bonehierarchy", "boneparent", (AttrField("bone", ("bone",), kind=STRING),
                                                AttrField("parent", ("parent",), kind=STRING))),
        Records("keyframes", "keyframe", (AttrField("time", ("time",)),
                                          AttrField("translate", XYZ, child="translate"),
                                          AttrField("rotate_angle", ("angle",), child="rotate"),
                                          AttrField("rotate_axis", XYZ, child="rotate/axis"),
                                          AttrField("scale_factor", ("factor",), child="scale"),
                                          AttrField("scale", XYZ, child="scale"))),
        Records("animationlinks", "animationlink", (AttrField("skeletonName", ("skeletonName",),
                                                          kind=STRING),
                                                    AttrField("scale", ("scale",)))),
    ),
)

TRACKS = "animations/animation/tracks/track/keyframes"
rules = (
    SchemaValid(),
    BoneHierarchy("OGRE_BONE_NAME_DUPLICATE", "OGRE_BONE_ID_DUPLICATE", "OGRE_BONE_UNKNOWN",
                  "OGRE_BONE_TWO_PARENTS", "OGRE_BONE_CYCLE"),
    TrackBones("OGRE_TRACK_BONE_UNKNOWN"),
    Ascending("keyframe", "time", "OGRE_KEYFRAME_ORDER", strict=False, within=TRACKS,
              doc="A track's keyframe times must not decrease: Ogre's "
                  "AnimationTrack::getKeyFramesAtTime searches them in order."),
    ScaleForms("OGRE_SCALE_BOTH"),
    LinkBeside("OGRE_ANIMATION_LINK_MISSING", "animationlink", "skeletonName", ("", ".xml"),
               "ogre_skeleton", "OGRE_ANIMATION_LINK_BINARY"),
)

register(FormatSpec(
    id="ogre_skeleton",
    title="Ogre XML skeleton (OgreXMLConverter .skeleton.xml)",
    extensions=(".skeleton.xml",),
    engine="xml",
    grammar=grammar,
    sniff=sniff_root("skeleton"),
    rules=rules,
    profiles={"default": frozenset({"ogre"}), "strict": frozenset({"ogre", "strict"})},
    scene="modelgram.schemas.ogre.scene",
    spec_note="spec_notes/ogre.md",
    # Ogre's own binary .skeleton: chunk 0x1000 then "[Serializer_v1.10]" (OgreSkeletonSerializer.cpp)
    other_forms=(OtherForm("Ogre's binary skeleton", ".skeleton",
                           (b"\x00\x10[Serializer_v", b"\x10\x00[Serializer_v"),
                           "OgreXMLConverter {source} {target}"),),
))
