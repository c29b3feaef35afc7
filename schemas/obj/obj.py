"""Wavefront OBJ (`.obj`): geometry as one statement per line.

Sources: the OBJ spec "B1. Object Files (.obj)" (Wavefront Advanced Visualizer manual,
paulbourke.net/dataformats/obj/); de-facto behaviour from ufbx `ufbx.c` (`ufbxi_obj_*`),
Blender's `io_scene_obj/import_obj.py`, tinyobjloader and assimp's `ObjFileParser.cpp`.
Facts, quirks and decisions: spec_notes/obj.md.
"""

from modelgram.runtime.lines import (
    FILES, INT, NAME, NAMES, TEXT, LineGrammar, Numbers, References, Statement,
)
from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import Arguments, Arity, Corners, FiniteNumbers
from modelgram.schemas.obj.rules import (
    CornerForms, FileReferences, MaterialReferences, SomeColored, StreamIndex,
)
from modelgram.schemas.obj import views
from modelgram.schemas.obj.forms import CORNERS, smoothing_group

grammar = LineGrammar(
    name="obj",
    comment="#",
    corners=CORNERS,
    statements=(
        # vertex data: each kind numbered from 1 in file order, across the whole file
        Numbers("v", arity=(3, 4, 6, 7), doc="x y z [w]; x y z r g b [a] is the vertex-colour "
                                             "extension (6 or 7 numbers, never 5)"),
        Numbers("vt", arity=(1, 2, 3), doc="u [v [w]]"),
        Numbers("vn", arity=(3,), doc="i j k (need not be unit length)"),
        Numbers("vp", arity=(1, 2, 3), doc="u [v [w]]: a free-form parameter-space vertex"),
        # elements
        References("p", streams=("v",), min_corners=1),
        References("l", streams=("v", "vt"), min_corners=2),
        References("f", streams=("v", "vt", "vn"), min_corners=3),
        # grouping
        Statement("g", NAMES),
        Statement("s", smoothing_group),
        Statement("mg", TEXT),
        Statement("o", NAME),
        # display and render attributes
        Statement("usemtl", NAME),
        Statement("mtllib", FILES),
        Statement("usemap", NAME),
        Statement("maplib", FILES),
        Statement("bevel", TEXT),
        Statement("c_interp", TEXT),
        Statement("d_interp", TEXT),
        Statement("lod", INT, arity=(0, 100)),
        Statement("shadow_obj", NAME),
        Statement("trace_obj", NAME),
        Statement("ctech", TEXT),
        Statement("stech", TEXT),
        # free-form curves and surfaces: kept and written back, not interpreted
        Statement("cstype", TEXT),
        Statement("deg", TEXT),
        Statement("bmat", TEXT),
        Statement("step", TEXT),
        Statement("curv", TEXT),
        Statement("curv2", TEXT),
        Statement("surf", TEXT),
        Statement("parm", TEXT),
        Statement("trim", TEXT),
        Statement("hole", TEXT),
        Statement("scrv", TEXT),
        Statement("sp", TEXT),
        Statement("end", TEXT),
        Statement("con", TEXT),
        # general statements
        Statement("call", TEXT),
        Statement("csh", TEXT),
    ),
)

rules = (
    StreamIndex("f", "OBJ_FACE_INDEX", "OBJ_FACE_INDEX_ZERO"),
    StreamIndex("l", "OBJ_LINE_INDEX", "OBJ_LINE_INDEX_ZERO"),
    StreamIndex("p", "OBJ_POINT_INDEX", "OBJ_POINT_INDEX_ZERO"),
    Corners("f", "OBJ_FACE_CORNERS", doc="A face needs at least 3 corners (assimp and "
                                         "tinyobjloader drop smaller ones, ufbx keeps them)."),
    Corners("l", "OBJ_LINE_CORNERS", doc="A line needs at least 2 vertices."),
    Corners("p", "OBJ_POINT_CORNERS", doc="A point statement needs at least 1 vertex."),
    CornerForms("f", "OBJ_FACE_MIXED_FORMS", "OBJ_FACE_FORM"),
    CornerForms("l", "OBJ_LINE_MIXED_FORMS", "OBJ_LINE_FORM"),
    CornerForms("p", "OBJ_POINT_MIXED_FORMS", "OBJ_POINT_FORM"),
    Arity("v", "OBJ_V_ARITY", doc="v takes 3 (x y z), 4 (w), 6 or 7 (colour) numbers; 5 is "
                                  "neither (ufbx reads 5 as xyzw and drops one)."),
    Arity("vt", "OBJ_VT_ARITY"),
    Arity("vn", "OBJ_VN_ARITY"),
    Arity("vp", "OBJ_VP_ARITY"),
    FiniteNumbers(("v", "vt", "vn", "vp"), "OBJ_NONFINITE",
                  doc="nan and inf read as numbers but place nothing: tinyobjloader keeps them, "
                      "assimp and ufbx pass them to the renderer."),
    SomeColored("v", 6, "OBJ_SOME_COLORS"),
    Arguments("OBJ_ARGUMENTS"),
    FileReferences(("mtllib",), "OBJ_MTLLIB_FILE",
                   doc="A material library named by mtllib is missing or unreadable beside the "
                       "file (readers then use default materials)."),
    MaterialReferences("usemtl", "mtllib", "OBJ_USEMTL_UNKNOWN"),
)


def _sniff(head: bytes) -> bool:
    """Lines that start with v/vn/vt/f/o/g/mtllib/usemtl and no newmtl."""
    import re
    if head[:2] in (b"\xff\xfe", b"\xfe\xff"):
        head = head[2:].decode("utf-16-le" if head[:1] == b"\xff" else "utf-16-be",
                               "ignore").encode()
    text = head.lstrip(b"\xef\xbb\xbf")
    if re.search(rb"(?m)^\s*newmtl\s", text) or b"\0" in text:
        return False
    return bool(re.search(rb"(?m)^(v|vt|vn|f|mtllib|usemtl) [^\n]*\d", text))


register(FormatSpec(
    id="obj",
    title="Wavefront OBJ",
    extensions=(".obj",),
    engine="lines",
    grammar=grammar,
    sniff=_sniff,
    rules=rules,
    profiles={"default": frozenset()},
    views=views.VIEWS,
    scene="modelgram.schemas.obj.scene",
    spec_note="spec_notes/obj.md",
))
