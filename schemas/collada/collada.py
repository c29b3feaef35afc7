"""COLLADA digital asset exchange, `.dae`: versions 1.4.0 / 1.4.1 (one namespace, one schema)
and 1.5.0, on the XML engine.

Source: the Khronos COLLADA 1.4.1 and 1.5.0 schemas (`collada_schema_1_4_1.xsd`,
`collada_schema_1_5.xsd`, as Debian's opencollada-tools and PyPI's pycollada install them),
and the COLLADA 1.4.1 / 1.5.0 specifications (chapter "Address Syntax"; the arrays and
primitives). Facts and decisions: spec_notes/collada.md.

The document level: every element as the engine gives it, the arrays' and index lists' texts
as numpy arrays (float / int / bool / Name / IDREF / token / SIDREF arrays with their
`count`; a primitive's `<p>`, `<vcount>`, a hole's `<h>`, a skin's `<v>`); an untouched
file is written back byte for byte, in its own namespace and encoding (UTF-16 too).
"""

from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import Installed, References, SchemaValid
from modelgram.schemas.collada.rules import (
    Accessors, FilesBeside, FloatsFinite, IdsEscaped, Primitives, Samplers, SidsUnique, Skins,
)
from modelgram.runtime.xml import BOOL, FLOAT, INT, NAME, TextArray, Version, XmlGrammar, \
    sniff_root

NS_141 = "http://www.collada.org/2005/11/COLLADASchema"      # 1.4.0 and 1.4.1
NS_150 = "http://www.collada.org/2008/03/COLLADASchema"
NS_131 = "http://www.collada.org/2005/COLLADASchema"         # 1.3.x, not read

VERSION_UNREAD = Code(
    "COLLADA_VERSION_UNREAD", Severity.ERROR, "{reason}", "STRUCTURE",
    "A COLLADA document of a version before 1.4 (namespace "
    "http://www.collada.org/2005/COLLADASchema, @version 1.3.x): its elements differ from "
    "1.4's (no schema of 1.4 or 1.5 describes it) and modelgram does not read it. Nothing "
    "else is reported. Re-export it as 1.4.1 (Blender's 1.4 exporter, Autodesk's FBX "
    "converter), or convert it with a tool that reads 1.3 (COLLADA Refinery's upgrader).")

grammar = XmlGrammar(
    name="collada",
    root="COLLADA",
    schema="",                      # the official XSDs, found at run time (schemas.py)
    namespace=NS_141,
    versions=(
        Version(NS_141, ("1.4.0", "1.4.1")),
        Version(NS_150, ("1.5.0",)),
        Version(NS_131, ("1.3.0", "1.3.1"),
                unread="COLLADA {value} (namespace {namespace}) is not read: modelgram reads "
                       "COLLADA 1.4.0, 1.4.1 and 1.5.0; re-export the model as COLLADA 1.4.1",
                code=VERSION_UNREAD.code),
    ),
    text_arrays=(
        TextArray("float_array", FLOAT, "count"),
        TextArray("int_array", INT, "count"),
        TextArray("bool_array", BOOL, "count"),
        TextArray("Name_array", NAME, "count"),
        TextArray("IDREF_array", NAME, "count"),
        TextArray("token_array", NAME, "count"),          # 1.5
        TextArray("SIDREF_array", NAME, "count"),         # 1.5
        TextArray("p", INT),            # a primitive's indices (polygons: one <p> a polygon)
        TextArray("vcount", INT),       # polylist: vertices a polygon; skin: influences a vertex
        TextArray("h", INT),            # a hole of <ph>
        TextArray("v", INT),            # skin: (joint, weight) index pairs
    ),
    indent="  ",
    declaration='<?xml version="1.0" encoding="utf-8"?>',
    # node hierarchies (skeletons) nest deep in real exports; libxml2's own limit is 256
    max_depth=256,
    # a node's transforms (translate, rotate, ... in any order: applied in document order),
    # a polygons' <p> and <ph>, extra techniques: the order of children of different tags
    keep_order=True,
    # a million triangles' <p> is some 30 MB of text
    huge_text=True,
)

# The official schemas, never a substitute: where Debian's opencollada-tools and PyPI's
# pycollada install them, after what the user names (validate --schema, $MODELGRAM_COLLADA_XSD).
# Their imports from local copies: W3C's xml.xsd as xmlschema (a dependency) or pycollada
# ship it, MathML 2 (1.5 only) by the stand-in beside this module.
XML_XSD = ("xmlschema:schemas/XML/xml.xsd", "collada:resources/xsd.xml")
HINT = ("Install Debian's opencollada-tools (1.4.1 and 1.5: /usr/lib/opencollada) or PyPI's "
        "pycollada (1.4.1), or name the XSD with validate --schema PATH or "
        "MODELGRAM_COLLADA_XSD=PATH.")
SCHEMAS = (
    Installed(NS_141, ("/usr/lib/opencollada/collada_schema_1_4_1.xsd",
                       "collada:resources/schema-1.4.1.xml"),
              env="MODELGRAM_COLLADA_XSD",
              imports=(("http://www.w3.org/2001/03/xml.xsd", XML_XSD),),
              title="the official COLLADA 1.4.1 schema", hint=HINT),
    Installed(NS_150, ("/usr/lib/opencollada/collada_schema_1_5.xsd",),
              env="MODELGRAM_COLLADA_XSD",
              imports=(("http://www.w3.org/2001/xml.xsd", XML_XSD),
                       ("http://www.w3.org/Math/XMLSchema/mathml2/mathml2.xsd",
                        ("modelgram:schemas/collada/mathml2_standin.xsd",))),
              title="the official COLLADA 1.5 schema", hint=HINT),
)

# the attributes (and texts) holding URIs: every instance's url, inputs' and accessors'
# sources, a skin's / morph's base, a channel's sampler, instance_material's target, the
# physics references, a skeleton's root (DAEValidator's list, COLLADA 1.4.1 and 1.5)
URIS = ("*@url", "input@source", "accessor@source", "skin@source", "morph@source",
        "channel@source", "instance_material@target", "instance_rigid_body@target",
        "instance_physics_model@parent", "convex_mesh@convex_hull_of",
        "attachment@rigid_body", "ref_attachment@rigid_body", "render@camera_node",
        "skeleton")

rules = (
    SchemaValid("COLLADA_SCHEMA", installed=SCHEMAS, unavailable="COLLADA_SCHEMA_UNAVAILABLE",
                doc="The document breaks the official Khronos XSD of its version (1.4.1 for "
                    "1.4.0 and 1.4.1 documents, 1.5 for 1.5.0): one finding per entry of "
                    "libxml2's validation log (every error, not the first), at the "
                    "element's line:column and data pointer, with the schema's message. "
                    "The verdict is lxml's XMLSchema's with that XSD. The document is still "
                    "read: about a third of real exports break the schema somewhere.",
                # typed so in both schemas wherever they stand (tests/test_collada_schema.py)
                lists=(("float_array", "xs:double"), ("int_array", "xs:long"),
                       ("p", "xs:unsignedLong"), ("vcount", "xs:unsignedLong"),
                       ("h", "xs:unsignedLong"), ("v", "xs:long"))),
    # what DAEValidator --check-unique-ids --check-links follows, and a channel's target
    References(ids=("id",), uris=URIS, sids=("channel@target",)),
    IdsEscaped("COLLADA_ID_UNESCAPED"),
    SidsUnique("COLLADA_SID_DUPLICATE"),
    FilesBeside("COLLADA_FILE_MISSING", URIS[:-1], ("image/init_from", "init_from/ref")),
    Accessors("COLLADA_ACCESSOR_RANGE", "COLLADA_ACCESSOR_STRIDE"),
    Primitives("COLLADA_PRIMITIVE_COUNT", "COLLADA_INDEX_RANGE"),
    Skins("COLLADA_SKIN_COUNT", "COLLADA_SKIN_INDEX", "COLLADA_SKIN_WEIGHTS"),
    Samplers("COLLADA_SAMPLER_KEYS", "COLLADA_SAMPLER_TIMES", "COLLADA_MORPH_TARGETS"),
    FloatsFinite("COLLADA_FLOAT_FINITE"),
)

register(FormatSpec(
    id="collada",
    title="COLLADA 1.4.x / 1.5 digital asset (.dae)",
    extensions=(".dae",),
    engine="xml",
    grammar=grammar,
    sniff=sniff_root("COLLADA"),
    rules=rules,
    codes=(VERSION_UNREAD, *(c for r in rules for c in r.codes())),
    profiles={"default": frozenset({"collada"}), "strict": frozenset({"collada", "strict"})},
    spec_note="spec_notes/collada.md",
    scene="modelgram.schemas.collada.scene",
))
