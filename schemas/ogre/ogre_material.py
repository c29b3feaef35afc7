"""Ogre material scripts, `.material` (Ogre 1.x script language, fixed-function and program
references).

Source: OGRECave/ogre `OgreMain/src/OgreScriptLexer.cpp` (tokens), `OgreScriptParser.cpp`
(statements: objects and properties, `import`, `set`), `OgreScriptCompiler.cpp`
(`locateTarget`: inheritance by name), `Docs/src/material-scripts.md` (sections and their
attributes). Facts and decisions: spec_notes/ogre.md, section ".material scripts".

The grammar is Ogre's own: a tree of statements, each `key values...` to the end of its line
or an object `[abstract] key [name] [values] [: parents] { ... }`; nothing here is specific
to a section. What each section may hold is the table SECTIONS, used by validation.
"""

import re

from modelgram.runtime.registry import FormatSpec, register
from modelgram.runtime.rules import (
    NUMBER, UINT, Contents, FileReference, Form, Inherits, UniqueName, ValueForms, Vocabulary,
)
from modelgram.runtime.text import Lexer, Statements, TextGrammar

# OgreScriptLexer: whitespace is space, tab and CR/LF only; `{`, `}` and `:` end a word; a
# quoted string may span lines and escape its quote with a backslash; a quote inside a word
# is part of it; `//` and `/* */` comments; line ends end properties.
lexer = Lexer(line_comment="//", block_comment=("/*", "*/"), quote='"', punctuation="{}:",
              space=" \t\r\n", quote_escape="\\", quote_in_words=True, newlines=True)

grammar = TextGrammar(
    name="ogre_material",
    elements=(Statements("statements", inherit=":", modifiers=("abstract",), indent="\t"),),
    lexer=lexer,
    encoding="latin-1",          # Ogre reads bytes; latin-1 keeps every byte as it is
)

# -- what each section may hold (material-scripts.md; OgreScriptTranslator.cpp) --------------

SAMPLER = {"filtering", "max_anisotropy", "tex_address_mode", "tex_border_colour", "mipmap_bias",
           "compare_test", "comp_func"}
PARAMS = {"param_indexed", "param_indexed_auto", "param_named", "param_named_auto",
          "shared_params_ref"}
STAGES = ("vertex", "fragment", "geometry", "tessellation_hull", "tessellation_domain",
          "compute", "mesh", "task")
PROGRAMS = {f"{s}_program" for s in STAGES}
PROGRAM_REFS = {f"{s}_program_ref" for s in STAGES} | {
    "shadow_caster_vertex_program_ref", "shadow_caster_fragment_program_ref",
    "shadow_receiver_vertex_program_ref", "shadow_receiver_fragment_program_ref"}
# program definitions: the common attributes and those of the bundled language plugins
# (asm, cg, hlsl, glsl, glsles, glslang, metal, unified); a plugin may take more
PROGRAM = {"source", "syntax", "entry_point", "profiles", "target", "delegate", "attach",
           "includes_skeletal_animation", "includes_morph_animation", "includes_pose_animation",
           "uses_vertex_texture_fetch", "uses_adjacency_information", "manual_named_constants",
           "column_major_matrices", "preprocessor_defines", "compile_arguments",
           "optimisation_level", "enable_backwards_compatibility", "has_sampler_binding",
           "input_operation_type", "output_operation_type", "max_output_vertices",
           "use_optimiser", "backwards_compatibility", "shader_reflection_pair_hint"}

SECTIONS = {
    "": Contents(attributes=frozenset({"import"}),
                sections=frozenset({"material", "sampler", "shared_params", *PROGRAMS,
                                    # abstract templates, and the other script objects one
                                    # compiler serves in any script file
                                    "technique", "pass", "texture_unit", "compositor",
                                    "particle_system"})),
    "material": Contents(
        attributes=frozenset({"lod_strategy", "lod_values", "lod_distances", "receive_shadows",
                              "transparency_casts_shadows", "set_texture_alias"}),
        sections=frozenset({"technique"})),
    "technique": Contents(
        attributes=frozenset({"scheme", "lod_index", "shadow_caster_material",
                              "shadow_receiver_material", "gpu_vendor_rule", "gpu_device_rule"}),
        sections=frozenset({"pass"})),
    "pass": Contents(
        attributes=frozenset({
            "ambient", "diffuse", "specular", "emissive", "scene_blend", "separate_scene_blend",
            "scene_blend_op", "separate_scene_blend_op", "depth_check", "depth_write",
            "depth_func", "depth_bias", "iteration_depth_bias", "alpha_rejection",
            "alpha_to_coverage", "light_scissor", "light_clip_planes", "illumination_stage",
            "transparent_sorting", "normalise_normals", "cull_hardware", "cull_software",
            "lighting", "shading", "polygon_mode", "polygon_mode_overrideable", "fog_override",
            "colour_write", "max_lights", "start_light", "light_mask", "iteration",
            "point_size", "point_sprites", "point_size_attenuation", "point_size_min",
            "point_size_max", "line_width"}),
        sections=frozenset({"texture_unit", "rtshader_system", *PROGRAM_REFS})),
    "texture_unit": Contents(
        attributes=frozenset({
            "texture_alias", "texture", "anim_texture", "cubic_texture", "tex_coord_set",
            "colour_op", "colour_op_ex", "colour_op_multipass_fallback", "alpha_op_ex",
            "env_map", "scroll", "scroll_anim", "rotate", "rotate_anim", "scale", "wave_xform",
            "transform", "binding_type", "content_type", "sampler_ref", *SAMPLER}),
        sections=frozenset({"texture_source", "rtshader_system"})),
    "sampler": Contents(attributes=frozenset(SAMPLER)),
    "shared_params": Contents(attributes=frozenset({"shared_param_named"})),
    "default_params": Contents(attributes=frozenset(PARAMS)),
    **{ref: Contents(attributes=frozenset(PARAMS)) for ref in PROGRAM_REFS},
    **{program: Contents(attributes=frozenset(PROGRAM), sections=frozenset({"default_params"}))
       for program in PROGRAMS},
    # extension points: the RTSS's sub-render states, texture source plugins, other scripts
    "rtshader_system": Contents(open=True),
    "texture_source": Contents(open=True),
    "compositor": Contents(open=True),
    "particle_system": Contents(open=True),
}

ANYWHERE = frozenset({"set"})        # `set $var value`: the parser takes it at any level

# What ScriptTranslator's Material, Pass and TextureUnit translators accept (OgreScriptTranslator.cpp;
# getBoolean, getColour, getSceneBlendFactor, getCompareFunction), for the attributes whose
# values are fixed: (usage, alternatives), an alternative a slot per value.
BOOLEAN = frozenset({"true", "false", "yes", "no", "on", "off"})
COMPARE = frozenset({"always_fail", "always_pass", "less", "less_equal", "equal", "not_equal",
                     "greater_equal", "greater"})
BLEND = frozenset({"add", "modulate", "colour_blend", "alpha_blend"})
FACTOR = frozenset({"one", "zero", "dest_colour", "src_colour", "one_minus_dest_colour",
                    "one_minus_src_colour", "dest_alpha", "src_alpha", "one_minus_dest_alpha",
                    "one_minus_src_alpha"})
VERTEXCOLOUR = frozenset({"vertexcolour"})
ADDRESS = frozenset({"wrap", "clamp", "mirror", "border"})
FILTER = frozenset({"none", "point", "linear", "anisotropic"})
COLOUR = ("<r> <g> <b> [<a>] | vertexcolour",
          ((VERTEXCOLOUR,), (NUMBER,) * 3, (NUMBER,) * 4))
SWITCH = ("on | off", ((BOOLEAN,),))


def _one_of(*words: str):
    return " | ".join(words), ((frozenset(words),),)


VALUES = {
    **{("material", key): SWITCH for key in ("receive_shadows", "transparency_casts_shadows")},
    **{("pass", key): COLOUR for key in ("ambient", "diffuse", "emissive")},
    ("pass", "specular"): ("<r> <g> <b> [<a>] <shininess> | vertexcolour [<shininess>]",
                           ((VERTEXCOLOUR,), (VERTEXCOLOUR, NUMBER), (NUMBER,) * 4, (NUMBER,) * 5)),
    ("pass", "scene_blend"): ("add | modulate | colour_blend | alpha_blend | <src> <dest>",
                              ((BLEND,), (FACTOR, FACTOR))),
    ("pass", "separate_scene_blend"): ("<colour blend> <alpha blend> | <4 blend factors>",
                                       ((BLEND, BLEND), (FACTOR,) * 4)),
    **{("pass", key): SWITCH for key in (
        "depth_check", "depth_write", "light_scissor", "light_clip_planes", "normalise_normals",
        "lighting", "polygon_mode_overrideable")},
    ("pass", "transparent_sorting"): ("on | off | force", ((BOOLEAN | {"force"},),)),
    ("pass", "depth_func"): (" | ".join(sorted(COMPARE)), ((COMPARE,),)),
    ("pass", "depth_bias"): ("<constant> [<slope scale>]", ((NUMBER,), (NUMBER, NUMBER))),
    ("pass", "iteration_depth_bias"): ("<bias>", ((NUMBER,),)),
    ("pass", "alpha_rejection"): ("<function> [<value>]", ((COMPARE,), (COMPARE, UINT))),
    ("pass", "illumination_stage"): _one_of("ambient", "per_light", "decal"),
    ("pass", "cull_hardware"): _one_of("clockwise", "anticlockwise", "none"),
    ("pass", "cull_software"): _one_of("back", "front", "none"),
    ("pass", "shading"): _one_of("flat", "gouraud", "phong"),
    ("pass", "polygon_mode"): _one_of("solid", "wireframe", "points"),
    ("pass", "max_lights"): ("<count>", ((UINT,),)),
    ("pass", "start_light"): ("<index>", ((UINT,),)),
    ("texture_unit", "tex_coord_set"): ("<index>", ((UINT,),)),
    **{(section, key): form for section in ("texture_unit", "sampler") for key, form in {
        "tex_address_mode": ("<uvw> | <u> <v> [<w>], each wrap, clamp, mirror or border",
                             ((ADDRESS,), (ADDRESS,) * 2, (ADDRESS,) * 3)),
        "filtering": ("none | bilinear | trilinear | anisotropic | <min> <mag> <mip>",
                      ((frozenset({"none", "bilinear", "trilinear", "anisotropic"}),),
                       (FILTER,) * 3)),
        "max_anisotropy": ("<count>", ((UINT,),)),
        "mipmap_bias": ("<bias>", ((NUMBER,),)),
        "tex_border_colour": ("<r> <g> <b> [<a>]", ((NUMBER,) * 3, (NUMBER,) * 4)),
    }.items()},
}

T = "statements"
VARIABLE = "$"          # `set $name value`; a value naming a variable is known once substituted
rules = (
    Form(T, "import", (None, "from", None), "import <name|*> from <file>",
         "OGRE_MATERIAL_IMPORT_FORM",
         doc="`import` reads `import <name|*> from <file>`; Ogre's ScriptParser throws "
             "('expected import target/source') and the whole file fails to load."),
    Form(T, "set", (VARIABLE, None), "set $<variable> <value>", "OGRE_MATERIAL_SET_FORM",
         variable=VARIABLE,
         doc="`set` reads `set $<variable> <value>`; Ogre's ScriptParser throws ('expected "
             "variable name/value') and the whole file fails to load."),
    Vocabulary(T, SECTIONS, "OGRE_MATERIAL_UNKNOWN_ATTRIBUTE", "OGRE_MATERIAL_UNKNOWN_SECTION",
               anywhere=ANYWHERE,
               doc="An attribute its section does not have (material-scripts.md lists them per "
                   "section). Ogre logs 'token is not recognized' and ignores the line.",
               section_doc="A nested section its parent cannot hold (a pass outside a "
                           "technique, a misspelt texture_unit). Ogre ignores it."),
    ValueForms(T, VALUES, "OGRE_MATERIAL_VALUE", variable=VARIABLE,
               doc="An attribute whose values are none of its forms (ambient needs 3 or 4 "
                   "numbers or vertexcolour, cull_hardware clockwise, anticlockwise or none "
                   "...). Ogre's ScriptTranslator reports CE_INVALIDPARAMETERS or "
                   "CE_FEWERPARAMETERSEXPECTED and ignores the attribute."),
    UniqueName(T, (("material",), tuple(sorted(PROGRAMS)), ("sampler",), ("shared_params",)),
               "OGRE_MATERIAL_DUPLICATE_NAME",
               doc="Two materials (or GPU programs, samplers, shared parameter sets) of one "
                   "name: Ogre's resource manager refuses the second ('Resource with the name "
                   "... already exists'), so its definition is lost."),
    Inherits(T, "import", "OGRE_MATERIAL_PARENT_NOT_FOUND", "OGRE_MATERIAL_PARENT_UNRESOLVED",
             "OGRE_MATERIAL_IMPORT_NOT_FOUND",
             doc="`material A : B` copies B, which must be a top-level object of the file or of "
                 "an import (ScriptCompiler::locateTarget looks by name only). Otherwise Ogre "
                 "reports CE_OBJECTBASENOTFOUND and A loses everything B would have given it."),
    FileReference(T, "texture_unit", "texture", "OGRE_MATERIAL_TEXTURE_NOT_FOUND",
                  variable=VARIABLE,
                  doc="The image a texture_unit's `texture` names is not beside the material "
                      "file. Ogre searches its resource locations, so it may be elsewhere; "
                      "checked only for a file read from disk."),
)

# a script starts, after comments, with one of the top-level keywords
_HEAD = re.compile(rb"(?:\s|//[^\n]*|/\*.*?\*/)*(?:abstract\s+)?(?:material|import|sampler|"
                   rb"shared_params|(?:vertex|fragment|geometry|tessellation_hull|"
                   rb"tessellation_domain|compute|mesh|task)_program)[ \t\r\n]", re.S)

register(FormatSpec(
    id="ogre_material",
    title="Ogre material script",
    extensions=(".material",),
    engine="text",
    grammar=grammar,
    sniff=lambda head: _HEAD.match(head) is not None,
    rules=rules,
    profiles={"default": frozenset()},
    spec_note="spec_notes/ogre.md",
))
