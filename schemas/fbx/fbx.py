"""Autodesk FBX binary, `.fbx` ("Kaydara FBX Binary"), versions 3000 to 7700: the node layer.

Sources: Blender's FBX add-on (blender/blender-addons `io_scene_fbx/encode_bin.py`,
`parse_fbx.py`, `data_types.py`), A. Gessler's "FBX binary file format specification"
(code.blender.org, 2013), ufbx (ufbx/ufbx `ufbx.c`: `ufbxi_begin_parse`,
`ufbxi_binary_parse_node`, UFBXI_MAX_NODE_DEPTH), fbxcel's footer writer; the fact sheet
../shared/reference/FORMATS.md section 5. Facts, quirks and decisions: spec_notes/fbx.md.

A file: the header, then the top-level node list (closed by a null record), the footer id,
zero padding and the tail. A node: its head (end offset, number of properties, the
properties' size in bytes, the name's length: 32-bit fields before version 7500, 64-bit
from it), its name, its properties, and when it has a `{ }` block in ASCII a child list
closed by a null record. The document keeps nodes as runtime.nested records.
"""

from construct import (
    Bytes, Const, Float32l, Float64l, GreedyBytes, Int8sl, Int8ul, Int16sl, Int32sl, Int32ul,
    Int64sl, Int64ul, Prefixed, Struct,
)

from modelgram.runtime.binary import Expect
from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.nested import NestedCodes, NestedGrammar, Packed
from modelgram.runtime.registry import FormatSpec, register
from modelgram.schemas.fbx.rules import OBJECT_RULES, VersionRange

E, W, I = Severity.ERROR, Severity.WARNING, Severity.INFO

MAGIC = b"Kaydara FBX Binary  \x00"
FOOTER_MAGIC = bytes.fromhex("f85a8c6adef5d97eece90ce3758f290b")
WIDE_FROM = 7500          # node heads widen to 64 bits (ufbx: version >= 7500)
MAX_NODE_DEPTH = 32       # ufbx UFBXI_MAX_NODE_DEPTH

# -- records -----------------------------------------------------------------------------------

fbx_header = Struct(
    "magic" / Const(MAGIC),                # 21 bytes: the text, two spaces, NUL
    "marker" / Expect(Int8ul, 0x1A),        # the byte after the magic
    "big_endian" / Int8ul,                 # 0 little-endian, 1 big-endian (ufbx honours it)
    "version" / Int32ul,                   # 7400 = 7.4; in the file's byte order
)

node_record_32 = Struct(                   # versions before 7500: 13 bytes
    "end_offset" / Int32ul,                # absolute: the first byte after the node
    "num_properties" / Int32ul,
    "property_list_len" / Int32ul,         # bytes of the properties
    "name_len" / Int8ul,                   # the name follows, not NUL-terminated
)

node_record_64 = Struct(                   # 7500 and later: 25 bytes
    "end_offset" / Int64ul,
    "num_properties" / Int64ul,
    "property_list_len" / Int64ul,
    "name_len" / Int8ul,
)

array_header = Struct(                     # 32-bit in every version
    "array_length" / Int32ul,              # elements
    "array_encoding" / Int32ul,            # 0 raw, 1 zlib (RFC 1950)
    "compressed_length" / Int32ul,         # bytes that follow
)

string = Prefixed(Int32ul, GreedyBytes)    # S and R: a u32 length, then the bytes

property_types = {
    "Y": Int16sl,
    "C": Bytes(1),                         # a char ('T', 'Y'), a bare word in ASCII
    "B": Int8ul,                           # bool (Blender, ufbx; rare)
    "Z": Int8sl,                           # int8 (Blender; rare)
    "I": Int32sl,
    "F": Float32l,
    "D": Float64l,
    "L": Int64sl,                          # ids, KTime
    "S": string,                           # "Name\x00\x01Class" for object names
    "R": string,                           # raw: FileId, embedded media
    "f": Packed(Float32l),
    "d": Packed(Float64l),
    "l": Packed(Int64sl),
    "i": Packed(Int32sl),
    "b": Packed(Int8ul, values=(0, 1)),    # bools, kept as their bytes
    "c": Packed(Int8ul),                   # bytes (Blender BYTE_ARRAY; assimp's corpus)
}

fbx_footer = Struct("footer_id" / Bytes(16))      # derived from the time by the SDK

fbx_tail = Struct(                          # the file's last 140 bytes
    "footer_version" / Int32ul,             # the header's version again
    "footer_zeros" / Expect(Bytes(120), bytes(120)),
    "footer_magic" / Expect(Bytes(16), FOOTER_MAGIC),
)

# -- codes ---------------------------------------------------------------------------------------

codes = NestedCodes(
    truncated=Code("FBX_TRUNCATED", E, "{reason}", "STRUCTURE",
                   "The file ends inside a node, a property or the header: the stream cannot "
                   "be read past this point."),
    outside=Code("FBX_NODE_OUTSIDE", E, "{reason}", "OFFSETS",
                 "A node's end offset lies outside its parent (or before its own name and "
                 "properties), or a property runs past its node's end, or a child list does "
                 "not end where its node says: the tree cannot be read past this point."),
    depth=Code("FBX_NODE_DEPTH", E, "{reason}", "STRUCTURE",
               f"Nodes nest deeper than {MAX_NODE_DEPTH} levels (ufbx's UFBXI_MAX_NODE_DEPTH); "
               "the file is refused there, as ufbx refuses it."),
    type_code=Code("FBX_TYPE_CODE", E, "{reason}", "STRUCTURE",
                   "A property's type code is none of Y C B Z I F D L S R f d l i b c: its size "
                   "is unknown, so the stream cannot be read past it."),
    inflate=Code("FBX_ARRAY_INFLATE", E, "{value}: the zlib stream does not inflate: {reason}",
                 "DATA", "An array of encoding 1 whose bytes are no valid zlib stream. Its bytes "
                 "are kept as they are (the file round-trips); its value reads as empty."),
    array_length=Code("FBX_ARRAY_LENGTH", E, "{value}: {count} elements of {size} bytes need "
                      "{want} bytes, its data holds {actual}", "COUNTS",
                      "An array's data (raw, or inflated) does not hold the element count its "
                      "header declares. Inflation stops at the declared size, never at the "
                      "stream's; the bytes are kept for the round trip."),
    encoding=Code("FBX_ARRAY_ENCODING", E, "{value}: encoding {encoding} is neither 0 (raw) nor 1 "
                  "(zlib)", "STRUCTURE", "An array encoding no reader knows; its bytes are kept, "
                  "its value reads as empty."),
    values_size=Code("FBX_PROPERTY_LIST_LEN", E, "{record}: {field} is {declared}, its "
                     "properties take {actual} bytes", "COUNTS",
                     "A node's property_list_len disagrees with the properties it holds (read "
                     "by their own sizes, as ufbx and Blender do); modelgram writes it as it "
                     "was while they are unchanged."),
    footer=Code("FBX_FOOTER_MISSING", W, "the file ends {size} bytes after the node list; a "
                "footer needs {need}", "STRUCTURE",
                "No footer (footer id, padding, version, 120 zeros, magic) after the top-level "
                "node list. ufbx and Blender read such files; the FBX SDK writes the footer."),
    tail=Code("FBX_FOOTER_MISMATCH", E, "{field} is {value}, expected {expected}", "STRUCTURE",
              "A footer or header field with one correct value has another: the footer's 120 "
              "reserved bytes are zeros, its last 16 bytes the footer magic; the byte after "
              "the header magic is 0x1A."),
    tail_version=Code("FBX_FOOTER_VERSION", W, "{field} is {value}, the header's version is "
                      "{expected}", "STRUCTURE",
                      "The footer's version does not repeat the header's (3ds Max 7's files: "
                      "header 3000, footer 5000). Readers go by the header's."),
    padding=Code("FBX_FOOTER_PADDING", I, "{size} bytes between the footer id at {start} and the "
                 "footer's version are not all zeros (the first non-zero at {first})", "STRUCTURE",
                 "What lies between the footer id and the footer's version is not zero padding "
                 "(the FBX SDK's 6100 binaries hold a second node list and footer there). Kept "
                 "as it is, not read."),
)

grammar = NestedGrammar(
    name="fbx",
    header=fbx_header,
    order="big_endian",
    version="version",
    heads=((0, node_record_32), (WIDE_FROM, node_record_64)),
    end="end_offset", count="num_properties", size="property_list_len", name_length="name_len",
    values=property_types,
    array_head=array_header, array_count="array_length", array_encoding="array_encoding",
    array_size="compressed_length", deflated=1,
    footer=fbx_footer, tail=fbx_tail, tail_version="footer_version",
    padding=(16, 4),            # the SDK's: zeros to a multiple of 16, then 4 more
    max_depth=MAX_NODE_DEPTH,
    # in the corpus or the fact sheet; 3000 is 3ds Max 7's (FBX SDK 5), 7700 FBX 2019+
    versions=(3000, 6100, 7100, 7200, 7300, 7400, 7500, 7600, 7700),
    codes=codes,
)

rules = (
    VersionRange("version", grammar.versions[0], grammar.versions[-1], "FBX_VERSION_UNSUPPORTED",
                 "FBX_VERSION_NEWER"),
    *OBJECT_RULES,
)

register(FormatSpec(
    id="fbx",
    title="Autodesk FBX binary",
    extensions=(".fbx",),
    engine="binary",
    grammar=grammar,
    magic=MAGIC,
    rules=rules,
    codes=codes.all() + tuple(c for r in rules for c in r.codes()),
    profiles={"default": frozenset({"format"})},
    scene="modelgram.schemas.fbx.scene",
    spec_note="spec_notes/fbx.md",
))
