"""Autodesk FBX ASCII, `.fbx` ("; FBX 7.4.0 project file"), versions 5800 to 7700: the node
layer, on the text engine's keyed nodes (runtime/keyed.py), into the same node records as the
binary grammar (`fbx.py`).

Sources: ufbx (ufbx/ufbx `ufbx.c`: `ufbxi_ascii_next_token`, `ufbxi_ascii_parse_node`, the
version from the first comment, `&quot;` `&lf;` `&cr;`, MSVC's `1.#INF`), A. Gessler's notes
on the text form, the fact sheet ../shared/reference/FORMATS.md section 6. Facts, quirks and
decisions: spec_notes/fbx.md.
"""

from modelgram.runtime.catalogue import Code, Severity
from modelgram.runtime.keyed import KeyedNodes
from modelgram.runtime.nested import RECORDS
from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.text import Lexer, TextGrammar
from modelgram.schemas.fbx.encodings import DTYPES, ascii_spelling, ascii_types
from modelgram.schemas.fbx.fbx import grammar as binary_grammar
from modelgram.schemas.fbx.rules import OBJECT_RULES, VersionRange

E, W = Severity.ERROR, Severity.WARNING

BINARY_TEXT = binary_grammar.magic()[:18]      # "Kaydara FBX Binary"
HEADING = (r"; FBX (\d+)\.(\d)\.(\d) project file", "; FBX {0}.{1}.{2} project file")

lexer = Lexer(
    line_comment=";",
    block_comment=None,
    quote='"',
    punctuation="{}:,*",
    keyed_blocks="a",            # `Vertices: *24 { a: ... }`: the numbers read at once
    keyed_lists=16,              # 6.x `Vertices: 1,2,3,...`: one array (binary: scalars each)
)

nodes = KeyedNodes(
    RECORDS,                     # the document key binary FBX keeps its nodes under
    heading=HEADING,
    heading_field="version",
    escapes=(("&quot;", '"'), ("&lf;", "\n"), ("&cr;", "\r")),   # no &amp;: a lone & is itself
    array_key="a",
    typing=ascii_types,          # the binary codes the spelling cannot tell (encodings.py)
    spelling=ascii_spelling,     # and how the SDK writes them
    single=("F", "f"),           # float32: the fewest digits that read back the same
    arrays=DTYPES,               # the binary array codes' dtypes (JSON lists become these)
    bare_word=Code("FBX_BARE_WORD", E, "{token!r} is a bare word of more than one character "
                   "(quote it)", "SYNTAX",
                   "An unquoted value that is no number and longer than one character. Bare "
                   "words are the binary C chars (`Shading: T`); ufbx refuses longer ones "
                   "(synthetic_legacy_unquoted_child_fail_5800_ascii.fbx). Read as bytes."),
    nonfinite=Code("FBX_NUMBER_MSVC", W, "{token!r} is MSVC's spelling of {value}", "SYNTAX",
                   "A number printed by MSVC's printf for an infinity or a NaN (`1.#INF`, "
                   "`-1.#IND`, `1.#NAN`): ufbx reads it as that value, most readers do not."),
)

grammar = TextGrammar(name="fbx-ascii", elements=(nodes,), lexer=lexer, encoding="latin-1")


def _sniff(head: bytes) -> bool:
    text = head.lstrip(b"\xef\xbb\xbf \t\r\n")
    # a binary file whose magic is damaged is no ASCII file (transparentTest.fbx)
    return text.startswith(b"; FBX") or (b"FBXHeaderExtension" in head[:2048]
                                         and not head.startswith(BINARY_TEXT))


rules = (
    VersionRange("version", 5800, binary_grammar.versions[-1], "FBX_VERSION_UNSUPPORTED",
                 "FBX_VERSION_NEWER"),
    *OBJECT_RULES,
)

register(FormatSpec(
    id="fbx-ascii",
    title="Autodesk FBX ASCII",
    extensions=(".fbx",),
    engine="text",
    grammar=grammar,
    sniff=_sniff,
    rules=rules,
    codes=(nodes.bare_word, nodes.nonfinite, *(c for r in rules for c in r.codes())),
    profiles={"default": frozenset({"format"})},
    scene="modelgram.schemas.fbx.scene",
    spec_note="spec_notes/fbx.md",
))
