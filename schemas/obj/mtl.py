"""Wavefront material library (`.mtl`): materials as one statement per line.

Sources: "Material Library File (.mtl)", Alias|Wavefront File Formats 4.2 (1995;
paulbourke.net/dataformats/mtl/); ufbx `ufbxi_obj_parse_mtl` / `ufbxi_obj_parse_mtl_map`
(map options and file names with spaces); tinyobjloader (the PBR extension).
Facts and decisions: spec_notes/obj.md.
"""

from modelgram.runtime.lines import FLOATS, INT, NAME, TEXT, LineGrammar, Statement
from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import Arguments, InSection
from modelgram.schemas.obj.forms import color, texture_map
from modelgram.schemas.obj.rules import FileReferences

ONE = (1, 1)

grammar = LineGrammar(
    name="mtl",
    comment="#",
    statements=(
        Statement("newmtl", NAME, section=True),
        # colours: r [g b], spectral file.rfl [factor], or xyz x [y z]
        Statement("Ka", color),
        Statement("Kd", color),
        Statement("Ks", color),
        Statement("Ke", color, doc="emissive (extension)"),
        Statement("Tf", color, doc="transmission filter"),
        Statement("Kt", color, doc="transmittance (tinyobjloader's name for Tf)"),
        Statement("illum", INT, arity=(0, 10)),
        Statement("d", TEXT, doc="[-halo] factor: dissolve, 1 is opaque"),
        Statement("Tr", FLOATS, arity=ONE, doc="1 - d (exporters disagree on its polarity)"),
        Statement("Ns", FLOATS, arity=ONE),
        Statement("Ni", FLOATS, arity=ONE),
        Statement("sharpness", FLOATS, arity=ONE),
        # texture maps: options, then the file name (the rest of the line)
        Statement("map_Ka", texture_map),
        Statement("map_Kd", texture_map),
        Statement("map_Ks", texture_map),
        Statement("map_Ke", texture_map),
        Statement("map_Ns", texture_map),
        Statement("map_d", texture_map),
        Statement("map_Tr", texture_map),
        Statement("map_bump", texture_map),
        Statement("map_Bump", texture_map),
        Statement("bump", texture_map),
        Statement("disp", texture_map),
        Statement("map_disp", texture_map),
        Statement("decal", texture_map),
        Statement("map_decal", texture_map),
        Statement("refl", texture_map),
        Statement("map_refl", texture_map),
        Statement("map_aat", TEXT),
        # PBR extension (tinyobjloader, Blender 2.8+)
        Statement("Pr", FLOATS, arity=ONE),
        Statement("Pm", FLOATS, arity=ONE),
        Statement("Ps", FLOATS, arity=ONE),
        Statement("Pc", FLOATS, arity=ONE),
        Statement("Pcr", FLOATS, arity=ONE),
        Statement("aniso", FLOATS, arity=ONE),
        Statement("anisor", FLOATS, arity=ONE),
        Statement("map_Pr", texture_map),
        Statement("map_Pm", texture_map),
        Statement("map_Ps", texture_map),
        Statement("norm", texture_map),
        Statement("map_norm", texture_map),
    ),
    options={
        "-blendu": (1, 1), "-blendv": (1, 1), "-bm": (1, 1), "-boost": (1, 1),
        "-cc": (1, 1), "-clamp": (1, 1), "-imfchan": (1, 1), "-mm": (1, 2),
        "-o": (1, 3), "-s": (1, 3), "-t": (1, 3), "-texres": (1, 1), "-type": (1, 1),
    },
)

MAPS = tuple(s.keyword for s in grammar.statements if s.args == texture_map)

rules = (
    InSection("newmtl", "MTL_OUTSIDE_MATERIAL", "MTL_DUPLICATE_MATERIAL"),
    Arguments("MTL_ARGUMENTS", option_code="MTL_MAP_OPTION"),
    FileReferences(MAPS, "MTL_TEXTURE_FILE",
                   doc="A texture map's file is missing or unreadable beside the library."),
)


def _sniff(head: bytes) -> bool:
    import re
    return bool(re.search(rb"(?m)^\s*newmtl\s", head.lstrip(b"\xef\xbb\xbf")))


register(FormatSpec(
    id="mtl",
    title="Wavefront material library",
    extensions=(".mtl",),
    engine="lines",
    grammar=grammar,
    sniff=_sniff,
    rules=rules,
    profiles={"default": frozenset()},
    spec_note="spec_notes/obj.md",
))
