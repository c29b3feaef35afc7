"""Ogre XML mesh, `.mesh.xml` (OgreXMLConverter's text form of a `.mesh`).

Source: OGRECave/ogre `Tools/XMLConverter/docs/ogremeshxml.dtd` (the element tree, written out
as `schemas/ogre/ogre_mesh.xsd`) and `OgreXMLMeshSerializer.cpp` (what the converter reads).
Facts and decisions: spec_notes/ogre.md.
"""

from modelgram.schemas.ogre.rules import (
    BoneWeights, FaceIndices, KeyframeOrder, LinkBeside, MaterialBeside, PoseTargets,
    SubmeshNames, VertexAssignments, VertexBufferFlags,
)
from modelgram.runtime.registry import FormatSpec, OtherForm, register
from modelgram.runtime.rules import DeclaredCounts, SchemaValid, Tolerated
from modelgram.runtime.xml import INT, AttrField, ChildCount, Records, XmlGrammar, sniff_root

XYZ = ("x", "y", "z")

vertex = (
    AttrField("position", XYZ, child="position"),
    AttrField("normal", XYZ, child="normal"),
    AttrField("tangent", ("x", "y", "z", "w"), child="tangent"),
    AttrField("binormal", XYZ, child="binormal"),
    AttrField("colour_diffuse", ("value",), child="colour_diffuse", split=4),     # "r g b [a]"
    AttrField("colour_specular", ("value",), child="colour_specular", split=4),
    AttrField("texcoord", ("u", "v", "w", "x"), child="texcoord", repeat=True),   # texcoord_0 ...
)
face = (AttrField("v", ("v1", "v2", "v3"), kind=INT),)   # strips and fans: later faces v1 only
assignment = (AttrField("vertexindex", ("vertexindex",), kind=INT),
              AttrField("boneindex", ("boneindex",), kind=INT),
              AttrField("weight", ("weight",)))                                    # absent: 1.0

grammar = XmlGrammar(
    name="ogre_mesh",
    root="mesh",
    schema="ogre/ogre_mesh.xsd",
    # written as OgreXMLConverter writes: tabs, no encoding declared, <face v1="0" />
    indent="\t",
    declaration='<?xml version="1.0"?>',
    space_before_slash=True,
    max_depth=32,           # OgreXMLConverter's documents nest 9 levels at most
    records=(
        Records("vertexbuffer", "vertex", vertex),
        Records("faces", "face", face),
        Records("lodfacelist", "face", face),
        Records("boneassignments", "vertexboneassignment", assignment),
        Records("pose", "poseoffset", (AttrField("index", ("index",), kind=INT),
                                       AttrField("offset", XYZ),
                                       AttrField("normal", ("nx", "ny", "nz")))),
        Records("keyframe", "position", (AttrField("position", XYZ),)),          # morph
        Records("keyframe", "normal", (AttrField("normal", XYZ),)),
        Records("keyframe", "poseref", (AttrField("poseindex", ("poseindex",), kind=INT),
                                        AttrField("influence", ("influence",)))),  # absent: 1.0
        Records("submesh_extremes", "position", (AttrField("position", XYZ),)),
    ),
    interleaved=(("keyframe", ("position", "normal")),),     # (position, normal)* per the DTD
    counts=(
        ChildCount("sharedgeometry", "vertexcount", of="vertexbuffer/vertex"),
        ChildCount("geometry", "vertexcount", of="vertexbuffer/vertex"),
        ChildCount("faces", "count", of="face"),
        ChildCount("lodfacelist", "numfaces", of="face"),
    ),
)

BOOLEANS = ("usesharedvertices", "use32bitindexes", "positions", "normals", "colours_diffuse",
            "colours_specular", "tangents", "binormals", "manual")
# where the schema has elements with boolean attributes (paths, not //: a whole-tree walk
# costs more than the file's read); elsewhere such an attribute is a schema error already
BOOLEAN_HOLDERS = ("/mesh/sharedgeometry/vertexbuffer", "/mesh/submeshes/submesh",
                   "/mesh/submeshes/submesh/geometry/vertexbuffer", "/mesh/levelofdetail")

rules = (
    SchemaValid(),
    Tolerated("OGRE_BOOLEAN_SPELLING",
              " | ".join(f"{holder}/@*[(" + " or ".join(f"name()='{a}'" for a in BOOLEANS) + ")"
                         " and . != 'true' and . != 'false']" for holder in BOOLEAN_HOLDERS),
              "{element}/@{attribute} is {value!r}: the DTD allows only 'true' or 'false'",
              "A boolean attribute spelt in another letter case ('False'). The DTD forbids it; "
              "Ogre's StringConverter::parseBool lower-cases and reads it (assimp's "
              "TheThing/Mesh.mesh.xml). A warning; an error under the strict profile."),
    Tolerated("OGRE_POSE_EMPTY", "/mesh/poses/pose[not(poseoffset)]",
              "pose has no poseoffset: the DTD requires at least one",
              "A pose without offsets. The DTD says poseoffset+, but OgreXMLConverter writes "
              "such poses and reads them back (OGRE's facial.mesh). A warning; an error under "
              "the strict profile."),
    Tolerated("OGRE_FACES_MISSING", "/mesh/submeshes/submesh[not(faces)]",
              "submesh has no faces: the DTD requires them",
              "A submesh without faces. The DTD requires faces, but Ogre 1.12 reads none for "
              "point_list, line_list and line_strip (it draws the vertices in order) and "
              "OgreXMLConverter writes such submeshes without them. A warning; an error under "
              "the strict profile."),
    DeclaredCounts("OGRE_COUNT_MISMATCH",
                   doc="vertexcount, faces/@count or lodfacelist/@numfaces differs from the "
                       "elements there are. OgreXMLMeshSerializer only warns and reads the "
                       "elements; modelgram writes the real count when the elements change."),
    FaceIndices("OGRE_FACE_INDEX", "OGRE_FACE_INCOMPLETE"),
    VertexBufferFlags("OGRE_VERTEX_MISSING", "OGRE_VERTEX_UNDECLARED"),
    VertexAssignments("OGRE_BONE_ASSIGNMENT_VERTEX"),
    BoneWeights("OGRE_BONE_WEIGHT_COUNT", "OGRE_BONE_WEIGHT_SUM", limit=4, tolerance=0.01),
    PoseTargets("OGRE_POSE_TARGET", "OGRE_POSE_VERTEX", "OGRE_POSE_REF"),
    KeyframeOrder("OGRE_KEYFRAME_ORDER"),
    LinkBeside("OGRE_SKELETON_MISSING", "skeletonlink", "name", ("", ".xml"), "ogre_skeleton",
               "OGRE_SKELETON_BINARY"),
    MaterialBeside("OGRE_MATERIAL_MISSING"),
    SubmeshNames("OGRE_SUBMESH_NAME_INDEX", "OGRE_SUBMESH_NAME_DUPLICATE"),
)


def positions(doc, geometry: int | None = None):
    """Positions of the shared geometry (geometry=None) or of submesh `geometry`'s own."""
    from modelgram.schemas.ogre.rules import vertex_column
    return vertex_column(doc.data, geometry, "position")


register(FormatSpec(
    id="ogre_mesh",
    title="Ogre XML mesh (OgreXMLConverter .mesh.xml)",
    extensions=(".mesh.xml",),
    engine="xml",
    grammar=grammar,
    sniff=sniff_root("mesh"),
    rules=rules,
    profiles={"default": frozenset({"ogre"}), "strict": frozenset({"ogre", "strict"})},
    views={"positions": positions},
    scene="modelgram.schemas.ogre.scene",
    spec_note="spec_notes/ogre.md",
    # Ogre's own binary .mesh: chunk M_HEADER (0x1000, in the writer's byte order), then
    # its version string (OgreMeshSerializerImpl.cpp); the converter turns either way
    other_forms=(OtherForm("Ogre's binary mesh", ".mesh",
                           (b"\x00\x10[MeshSerializer_v", b"\x10\x00[MeshSerializer_v"),
                           "OgreXMLConverter {source} {target}"),),
))
