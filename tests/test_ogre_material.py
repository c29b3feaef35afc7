"""Ogre .material scripts (schemas/ogre/ogre_material.py) on the text engine's statement trees:
lossless round trips of the corpus, canonical writing, edits in place, every finding code
with its line:column, located errors, robustness, and properties drawn from the grammar."""

from __future__ import annotations

import copy
import difflib
import random

import pytest
from hypothesis import HealthCheck, given, settings

import modelgram
from modelgram.fuzz import campaign
from modelgram.fuzz.text_strategies import documents, texts
from modelgram.runtime import jsonio, registry
from modelgram.runtime.catalogue import Severity
from modelgram.runtime.document import Document
from modelgram.runtime.errors import BuildError, ModelgramError, ParseError

from conftest import CORPUS, corpus_files

SPEC = registry.get("ogre_material")
FILES = corpus_files("ogre", "*.material")
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def parse(text: str):
    return SPEC.parse(text.encode("latin-1"))


def build(data: dict) -> str:
    return SPEC.build(Document("ogre_material", data)).decode("latin-1")


def report(text: str | bytes, **kw):
    data = text.encode("latin-1") if isinstance(text, str) else text
    return modelgram.validate(data, format="ogre_material", **kw)


def located(r) -> list[tuple]:
    return [(f.code, f.line, f.column, f.path) for f in r.findings]


def _diff(a: bytes, b: bytes) -> list[str]:
    return [line for line in difflib.unified_diff(a.decode("latin-1").splitlines(),
                                                  b.decode("latin-1").splitlines(), n=0, lineterm="")
            if line[:1] in "+-" and line[:3] not in ("+++", "---")]


# -- the corpus --------------------------------------------------------------------------------

def test_corpus_is_present():
    if not FILES:
        pytest.skip("shared corpus not found")
    assert len(FILES) == 6


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_every_corpus_material_round_trips_byte_exact(path):
    data = path.read_bytes()
    doc = SPEC.parse(data)
    assert SPEC.build(doc) == data
    # written canonically (no source), it reads back as the same document
    fresh = Document("ogre_material", copy.deepcopy(doc.data))
    text = SPEC.build(fresh)
    assert SPEC.parse(text) == doc
    assert SPEC.build(SPEC.parse(text)) == text


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_corpus_materials_are_found_by_content_and_extension(path):
    head = path.read_bytes()[:4096]
    assert registry.detect(head).id == "ogre_material"
    assert registry.detect(b"", str(path)).id == "ogre_material"


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_corpus_materials_have_no_errors_and_know_every_attribute(path):
    r = modelgram.validate(path)
    assert r.format == "ogre_material" and r.errors == 0, r.to_text()
    # textures that were not copied beside the scripts, and Blender's exporter's empty
    # `illumination_stage` (Ogre: CE_STRINGEXPECTED, the attribute ignored)
    values = [f for f in r.findings if f.code == "OGRE_MATERIAL_VALUE"]
    assert [(f.line, f.column, f.message.split(":")[0]) for f in values] == (
        [(20, 13, "illumination_stage has 0 value(s), not 1")] if path.name == "BlockMat.material"
        else [])
    assert set(r.codes()) <= {"OGRE_MATERIAL_TEXTURE_NOT_FOUND", "OGRE_MATERIAL_VALUE"}, r.to_text()


@pytest.mark.parametrize("line, problem, at", [
    ("ambient 0.5 0.5 0.5", None, None),
    ("ambient 0.5 0.5 0.5 1", None, None),
    ("ambient vertexcolour", None, None),
    ("ambient $colour", None, None),                   # a variable: known once substituted
    ("ambient 0.5 0.5", "ambient has 2 value(s), not 1 or 3 or 4", "ambient"),
    ("diffuse 1 1 1 1 1", "diffuse has 5 value(s), not 1 or 3 or 4", "diffuse"),
    ("diffuse 1 one 1", "diffuse value 2 is 'one', not a number", "one"),
    ("specular 1 1 1 12.5", None, None),
    ("specular 1 1 1 1 12.5", None, None),
    ("specular vertexcolour 10", None, None),
    ("specular 1 1 1", "specular has 3 value(s), not 1 or 2 or 4 or 5", "specular"),
    ("scene_blend alpha_blend", None, None),
    ("scene_blend src_alpha one_minus_src_alpha", None, None),
    ("scene_blend transparent", "scene_blend value 1 is 'transparent', not add, alpha_blend, "
                                "colour_blend, modulate", "transparent"),
    ("scene_blend one two", "scene_blend value 2 is 'two', not dest_alpha, dest_colour, one, "
                            "one_minus_dest_alpha, one_minus_dest_colour, one_minus_src_alpha, "
                            "one_minus_src_colour, src_alpha, src_colour, zero", "two"),
    ("depth_check off", None, None),
    ("depth_write yes", None, None),
    ("depth_write maybe", "depth_write value 1 is 'maybe', not false, no, off, on, true, yes",
     "maybe"),
    ("lighting", "lighting has 0 value(s), not 1", "lighting"),
    ("cull_hardware back", "cull_hardware value 1 is 'back', not anticlockwise, clockwise, none",
     "back"),
    ("cull_software back", None, None),
    ("alpha_rejection greater_equal 128", None, None),
    ("alpha_rejection greater 0.5", "alpha_rejection value 2 is '0.5', not a whole number", "0.5"),
    ("transparent_sorting force", None, None),
    ("max_lights -1", "max_lights value 1 is '-1', not a whole number", "-1"),
])
def test_each_pass_value_form_with_its_location(line, problem, at):
    """ScriptTranslator's forms, each found at the value it fails on (at the attribute, for
    a wrong count of values)."""
    text = "material m\n{\n\ttechnique\n\t{\n\t\tpass\n\t\t{\n\t\t\t" + line + "\n\t\t}\n\t}\n}\n"
    r = modelgram.validate(text.encode("latin-1"), format="ogre_material")
    values = [(f.message.split(": it reads")[0], f.line, f.column)
              for f in r.findings if f.code == "OGRE_MATERIAL_VALUE"]
    column = 4 + (line.rindex(at) if at and at != line.split()[0] else 0)
    assert values == ([] if problem is None else [(problem, 7, column)])


def test_a_missing_texture_is_reported_at_its_name():
    path = CORPUS / "ogre" / "assimp-ogresdk" / "Scene.material"
    if not path.is_file():
        pytest.skip("shared corpus not found")
    r = modelgram.validate(path)         # fish.jpg and razor.jpg are there, ninja.jpg is not
    assert located(r) == [("OGRE_MATERIAL_TEXTURE_NOT_FOUND", 31, 13,
                           "/statements/1/body/0/body/0/body/0/body/0/values/0")]
    assert r.findings[0].severity == Severity.WARNING
    assert r.findings[0].message == "texture 'ninja.jpg' is not beside Scene.material"


def test_inheritance_within_a_corpus_file_resolves():
    path = CORPUS / "ogre" / "ogre-media" / "materials" / "Examples.material"
    if not path.is_file():
        pytest.skip("shared corpus not found")
    doc = modelgram.read(path)
    children = [n for n in doc["statements"] if "parents" in n]
    assert [(n["values"][0], n["parents"]) for n in children][:2] == [
        ("Examples/OgreParade", ["Examples/OgreDance"]), ("Examples/OgreSpin", ["Examples/OgreDance"])]
    assert "OGRE_MATERIAL_PARENT_NOT_FOUND" not in modelgram.validate(path).codes()


# -- the document ------------------------------------------------------------------------------

SAMPLE = """// a comment
import * from "base.material"

abstract material Base/Lit
{
    technique
    {
        pass { lighting on }
    }
}

material "My Wall" : Base/Lit
{
\ttechnique  lod0
\t{
\t\tpass
\t\t{
\t\t\tambient 0.5 0.5 0.5 /* block */ 1
\t\t\ttexture_unit
\t\t\t{
\t\t\t\ttexture "wall 1.png" 2d
\t\t\t}
\t\t\trtshader_system HDR {} // the RTSS
\t\t}
\t}
}
"""


def test_statements_read_as_keys_values_parents_and_bodies():
    doc = parse(SAMPLE)
    imp, base, wall = doc["statements"]
    assert imp == {"key": "import", "values": ["*", "from", '"base.material"']}
    assert base["modifiers"] == ["abstract"] and base["key"] == "material"
    assert base["body"][0]["body"][0] == {"key": "pass", "values": [],
                                          "body": [{"key": "lighting", "values": ["on"]}]}
    assert wall["values"] == ['"My Wall"'] and wall["parents"] == ["Base/Lit"]
    technique = wall["body"][0]
    assert technique["values"] == ["lod0"]
    pass_ = technique["body"][0]["body"]
    assert pass_[0] == {"key": "ambient", "values": ["0.5", "0.5", "0.5", "1"]}   # a block comment is not a line end
    assert pass_[1]["body"] == [{"key": "texture", "values": ['"wall 1.png"', "2d"]}]
    assert pass_[2] == {"key": "rtshader_system", "values": ["HDR"], "body": []}
    assert SPEC.build(doc) == SAMPLE.encode()


def test_line_ends_braces_and_colons_as_ogres_parser_reads_them():
    doc = parse('material A :\n  B C\n\n{ technique { pass { lighting off } }\n}\r\n'
                'set $v "two\nlines with \\" quote"\n')
    a, s = doc["statements"]
    assert a["parents"] == ["B", "C"]                 # the first parent may start a new line
    assert a["body"][0]["body"][0]["body"] == [{"key": "lighting", "values": ["off"]}]
    assert s["values"] == ["$v", '"two\nlines with \\" quote"']
    assert SPEC.grammar.lexer.unquote(s["values"][1]) == 'two\nlines with " quote'
    # a word keeps quotes and `//` inside it; `{`, `}` and `:` always end it
    assert parse('texture a"b//c d\n')["statements"][0]["values"] == ['a"b//c', "d"]
    assert parse("material a:b{}\n")["statements"][0] == {
        "key": "material", "values": ["a"], "parents": ["b"], "body": []}


def test_a_property_ends_at_its_line_unless_a_brace_opens_on_the_next():
    doc = parse("a 1\nb 2\n{\n}\nc\n")
    assert doc["statements"] == [{"key": "a", "values": ["1"]},
                                 {"key": "b", "values": ["2"], "body": []},
                                 {"key": "c", "values": []}]


def test_comments_only_and_empty_files_round_trip():
    for text in ("", "\n", "// nothing\n", "/* a\nb */"):
        doc = parse(text)
        assert doc["statements"] == []
        assert SPEC.build(doc) == text.encode()


BUILT = {"statements": [
    {"key": "import", "values": ["*", "from", '"base.material"']},
    {"key": "material", "values": ["Examples/Wall"], "parents": ["Base/Lit"], "body": [
        {"key": "receive_shadows", "values": ["on"]},
        {"key": "technique", "values": [], "body": [
            {"key": "pass", "values": ["main"], "body": [
                {"key": "ambient", "values": ["0.5", "0.5", "0.5"]},
                {"key": "texture_unit", "values": [], "body": [
                    {"key": "texture", "values": ['"wall 1.png"']}]}]}]}]},
    {"key": "material", "values": ["Base/Lit"], "modifiers": ["abstract"], "body": []},
]}


def test_a_built_document_is_written_canonically_with_tabs():
    text = build(copy.deepcopy(BUILT))
    assert text == ('import * from "base.material"\n'
                    "\n"
                    "material Examples/Wall : Base/Lit\n"
                    "{\n"
                    "\treceive_shadows on\n"
                    "\ttechnique\n"
                    "\t{\n"
                    "\t\tpass main\n"
                    "\t\t{\n"
                    "\t\t\tambient 0.5 0.5 0.5\n"
                    "\t\t\ttexture_unit\n"
                    "\t\t\t{\n"
                    '\t\t\t\ttexture "wall 1.png"\n'
                    "\t\t\t}\n"
                    "\t\t}\n"
                    "\t}\n"
                    "}\n"
                    "\n"
                    "abstract material Base/Lit\n"
                    "{\n"
                    "}\n")
    again = parse(text)
    assert again == Document("ogre_material", BUILT)
    assert SPEC.build(again) == text.encode()


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["statements"][1]["values"].__setitem__(0, "two words"), "is not one token"),
    (lambda d: d["statements"][1]["values"].__setitem__(0, "a{b"), "is not one token"),
    (lambda d: d["statements"][1]["values"].__setitem__(0, "// x"), "is not one token"),
    (lambda d: d["statements"][1]["values"].__setitem__(0, 3), "must be a string"),
    (lambda d: d["statements"][1].__setitem__("key", '"material"'), "is not one word"),
    (lambda d: d["statements"][1].__setitem__("parents", []), "at least one parent"),
    (lambda d: d["statements"][2].__setitem__("modifiers", ["virtual"]), "not a modifier"),
    (lambda d: d["statements"][1].__setitem__("body", "x"), "must be a list of statements"),
    (lambda d: d["statements"].append({"key": "abstract", "values": ["material", "X"]}),
     "reads back as a modifier"),
])
def test_a_document_that_cannot_be_written_is_a_located_build_error(edit, message):
    data = copy.deepcopy(BUILT)
    edit(data)
    with pytest.raises(BuildError, match=message) as e:
        build(data)
    assert e.value.path.startswith("/statements/")
    r = modelgram.validate(Document("ogre_material", data))
    assert r.codes() == ["DOCUMENT_UNBUILDABLE"]


def test_json_dump_and_load_keep_the_source_and_edits():
    path = FILES[0] if FILES else pytest.skip("shared corpus not found")
    data = path.read_bytes()
    doc = SPEC.parse(data)
    assert SPEC.build(jsonio.loads(jsonio.dumps(doc))) == data
    plain = jsonio.dump(doc)
    plain["layout"] = {}                         # no source: canonical, same content
    assert jsonio.load(plain) == doc


# -- edits in place ----------------------------------------------------------------------------

def _examples() -> bytes:
    path = CORPUS / "ogre" / "ogre-media" / "materials" / "Ogre.material"
    if not path.is_file():
        pytest.skip("shared corpus not found")
    return path.read_bytes()


def test_an_edited_value_changes_only_its_own_line():
    data = _examples()
    doc = SPEC.parse(data)
    pass_ = doc["statements"][1]["body"][0]["body"][0]["body"]
    pass_[0]["values"] = ["0.1", "0.2", "0.3"]
    pass_[1]["body"][1]["values"] = ["clamp"]
    assert _diff(data, SPEC.build(doc)) == ["-\t\t\tambient 0.3 0.8 0.3", "+\t\t\tambient 0.1 0.2 0.3",
                                            "-\t\t\t\ttex_address_mode mirror",
                                            "+\t\t\t\ttex_address_mode clamp"]


def test_an_inserted_statement_adds_only_its_lines():
    data = _examples()
    doc = SPEC.parse(data)
    doc["statements"][0]["body"][0]["body"][0]["body"].insert(0, {"key": "lighting", "values": ["off"]})
    doc["statements"].append({"key": "material", "values": ["New"], "parents": ["Ogre/Eyes"],
                              "body": []})
    out = SPEC.build(doc)
    assert _diff(data, out) == ["+\t\t\tlighting off", "+", "+material New : Ogre/Eyes", "+{", "+}"]
    assert SPEC.parse(out) == doc


def test_a_deleted_statement_takes_only_its_lines_away():
    data = _examples()
    doc = SPEC.parse(data)
    del doc["statements"][1]                        # Ogre/Skin
    del doc["statements"][0]["body"][0]["body"][0]["body"][2]["body"][2]     # a fallback line
    out = SPEC.build(doc)
    skin, tusks = data.index(b"material Ogre/Skin"), data.index(b"material Ogre/Tusks")
    expected = (data[:skin] + data[tusks:]).replace(
        b"\t\t\t\tcolour_op_multipass_fallback one one\n", b"", 1)
    assert out == expected
    assert SPEC.parse(out) == doc


# -- findings, each at its place ---------------------------------------------------------------

def test_unknown_attributes_and_sections_are_warnings_at_their_key():
    r = report("material M\n{\n\ttechnique\n\t{\n\t\tpass\n\t\t{\n\t\t\tambiant 1 1 1\n"
               "\t\t\ttexture_unit\n\t\t\tfrobnicate on\n\t\t\tset $x 1\n\t\t}\n"
               "\t\ttexture_unit\n\t\t{\n\t\t\tnonsense here\n\t\t}\n\t\tpas\n\t\t{\n\t\t}\n\t}\n}\n"
               "rtshader_system\n{\n}\n")
    assert located(r) == [
        ("OGRE_MATERIAL_UNKNOWN_ATTRIBUTE", 7, 4, "/statements/0/body/0/body/0/body/0"),
        ("OGRE_MATERIAL_UNKNOWN_ATTRIBUTE", 8, 4, "/statements/0/body/0/body/0/body/1"),
        ("OGRE_MATERIAL_UNKNOWN_ATTRIBUTE", 9, 4, "/statements/0/body/0/body/0/body/2"),
        ("OGRE_MATERIAL_UNKNOWN_SECTION", 12, 3, "/statements/0/body/0/body/1"),
        ("OGRE_MATERIAL_UNKNOWN_ATTRIBUTE", 14, 4, "/statements/0/body/0/body/1/body/0"),
        ("OGRE_MATERIAL_UNKNOWN_SECTION", 16, 3, "/statements/0/body/0/body/2"),
        ("OGRE_MATERIAL_UNKNOWN_SECTION", 21, 1, "/statements/1"),
    ]
    messages = [f.message for f in r.findings]
    assert messages[0] == "pass has no attribute 'ambiant' (did you mean 'ambient'?)"
    assert messages[1] == "pass has no attribute 'texture_unit' (it is a section: it needs a { } body)"
    assert messages[3] == "'texture_unit' is not a section technique can hold"
    assert messages[5] == "'pas' is not a section technique can hold (did you mean 'pass'?)"
    assert {f.severity for f in r.findings} == {Severity.WARNING} and r.ok


def test_inside_an_open_section_anything_goes():
    r = report("material M { technique { pass {\n rtshader_system\n {\n  anything at all\n"
               "  nested { deeper 1 }\n }\n} } }\n")
    assert r.findings == []


def test_duplicate_names_are_errors_at_the_second_name():
    r = report("material A\n{\n}\nvertex_program A cg\n{\n}\nmaterial \"A\"\n{\n}\n"
               "abstract material A\n{\n}\nfragment_program A glsl\n{\n}\n")
    assert located(r) == [("OGRE_MATERIAL_DUPLICATE_NAME", 7, 10, "/statements/2/values/0"),
                          ("OGRE_MATERIAL_DUPLICATE_NAME", 13, 18, "/statements/4/values/0")]
    assert r.findings[0].message == "material 'A' is defined again (first at line 1, column 10)"
    assert r.findings[1].message == "fragment_program 'A' is defined again (first at line 4, column 16)"
    assert not r.ok


def test_a_parent_defined_nowhere_is_an_error_at_its_name():
    r = report("material Child : Missing\n{\n}\nmaterial Other : Child Base\n{\n}\n"
               "abstract pass Base\n{\n}\n"
               "material M { technique { pass P : Nowhere { } } }\n")
    assert located(r) == [
        ("OGRE_MATERIAL_PARENT_NOT_FOUND", 1, 18, "/statements/0/parents/0"),
        ("OGRE_MATERIAL_PARENT_NOT_FOUND", 10, 35, "/statements/3/body/0/body/0/parents/0")]
    assert r.findings[0].severity == Severity.ERROR
    assert r.findings[0].message == ("material 'Child' inherits from 'Missing', defined neither "
                                     "in this file nor in what it imports")


def test_a_parent_that_may_come_from_an_unread_import_is_a_warning():
    r = report('import * from "lib.material"\nmaterial A : B\n{\n}\n')
    assert located(r) == [("OGRE_MATERIAL_PARENT_UNRESOLVED", 2, 14, "/statements/1/parents/0")]
    assert r.ok


def test_imports_beside_the_file_are_read_and_followed(tmp_path):
    (tmp_path / "lib.material").write_text('import Deep from "deep.material"\n'
                                           "material Lib/Base\n{\n}\nmaterial Lib/Other\n{\n}\n")
    (tmp_path / "deep.material").write_text("material Deep\n{\n}\nmaterial NotImported\n{\n}\n")
    main = tmp_path / "main.material"
    main.write_text('import * from "lib.material"\nimport Gone from nowhere.material\n'
                    "material A : Lib/Base\n{\n}\nmaterial B : Deep\n{\n}\n"
                    "material C : NotImported\n{\n}\n")
    r = modelgram.validate(main)
    assert located(r) == [
        ("OGRE_MATERIAL_IMPORT_NOT_FOUND", 2, 18, "/statements/1/values/2"),
        ("OGRE_MATERIAL_PARENT_UNRESOLVED", 9, 14, "/statements/4/parents/0")]
    assert r.findings[0].message == "import of 'nowhere.material': no such file beside main.material"
    # with every import readable, what is still not found is an error
    main.write_text('import * from "lib.material"\nmaterial C : NotImported\n{\n}\n'
                    "material D : Lib/Other\n{\n}\n")
    assert located(modelgram.validate(main)) == [
        ("OGRE_MATERIAL_PARENT_NOT_FOUND", 2, 14, "/statements/1/parents/0")]


def test_an_import_that_does_not_parse_is_reported(tmp_path):
    (tmp_path / "bad.material").write_text("material X\n{\n")
    main = tmp_path / "main.material"
    main.write_text('import X from "bad.material"\nmaterial A : X\n{\n}\n')
    r = modelgram.validate(main)
    assert [f.code for f in r.findings] == ["OGRE_MATERIAL_IMPORT_NOT_FOUND",
                                            "OGRE_MATERIAL_PARENT_UNRESOLVED"]
    assert "cannot be read" in r.findings[0].message


def test_imports_that_import_each_other_are_read_once(tmp_path):
    (tmp_path / "a.material").write_text('import * from "b.material"\nmaterial A : B\n{\n}\n')
    (tmp_path / "b.material").write_text('import * from "a.material"\nmaterial B : A\n{\n}\n')
    assert modelgram.validate(tmp_path / "a.material").findings == []


def test_textures_are_looked_for_beside_the_file_only_when_it_is_on_disk(tmp_path):
    (tmp_path / "here.png").write_bytes(b"")
    text = ("material M\n{\n\ttechnique\n\t{\n\t\tpass\n\t\t{\n\t\t\ttexture_unit\n\t\t\t{\n"
            '\t\t\t\ttexture here.png\n\t\t\t\ttexture "not here.png" 2d\n'
            "\t\t\t\ttexture $var\n\t\t\t}\n\t\t}\n\t}\n}\n")
    path = tmp_path / "m.material"
    path.write_text(text)
    r = modelgram.validate(path)
    assert located(r) == [("OGRE_MATERIAL_TEXTURE_NOT_FOUND", 10, 13,
                           "/statements/0/body/0/body/0/body/0/body/1/values/0")]
    assert r.findings[0].message == "texture 'not here.png' is not beside m.material"
    assert report(text).findings == []                              # bytes: not checked
    assert modelgram.validate(modelgram.read(path)).codes() == ["OGRE_MATERIAL_TEXTURE_NOT_FOUND"]


def test_import_and_set_must_have_their_form():
    r = report('import * "x.material"\nimport a from b c\nset x 1\nset $x\nset $x 1\n'
               'import * from "ok.material"\n')
    assert located(r) == [("OGRE_MATERIAL_IMPORT_FORM", 1, 1, "/statements/0"),
                          ("OGRE_MATERIAL_IMPORT_FORM", 2, 1, "/statements/1"),
                          ("OGRE_MATERIAL_SET_FORM", 3, 1, "/statements/2"),
                          ("OGRE_MATERIAL_SET_FORM", 4, 1, "/statements/3")]
    assert r.findings[0].message == ("import must read 'import <name|*> from <file>': "
                                     "it has 2 value(s), not 3")
    assert r.findings[2].message == "set must read 'set $<variable> <value>': 'x' is not a $variable"


def test_findings_can_be_ignored_and_re_rated():
    r = report("material A : B\n{\n}\n", severity={"OGRE_MATERIAL_PARENT_NOT_FOUND": "warning"})
    assert r.ok and r.warnings == 1
    assert report("material A : B\n{\n}\n", ignore=["OGRE_MATERIAL_PARENT_NOT_FOUND"]).findings == []


# -- errors: modelgram's own, with line:column and path ----------------------------------------

@pytest.mark.parametrize("text, message, line, column, path", [
    ("material A\n{\n\ttechnique\n\t{\n", "this '{' is never closed", 4, 2, "/statements/0/body/0/body"),
    ("material A\n{\n}\n}\n", "'}' closes no section", 4, 1, "/statements"),
    ("material A : \n{\n}\n", "expected a parent name after ':'", 1, 12, "/statements/0"),
    ("material A : B : C\n{\n}\n", "unexpected ':' in a statement", 1, 16, "/statements/0"),
    ('material A\n{\n\ttexture "open\n', "a quoted string that is never closed", 3, 10, ""),
    ("{\n}\n", "a statement starts with a name, found '{'", 1, 1, "/statements"),
    (': x\n', "a statement starts with a name, found ':'", 1, 1, "/statements"),
    ('"quoted" key\n', "a statement starts with a name, found '\"quoted\"'", 1, 1, "/statements"),
    ("a {" * 70, "sections nest deeper than 64 levels", 1, 195, None),
])
def test_unreadable_scripts_raise_a_located_parse_error(text, message, line, column, path):
    with pytest.raises(ParseError, match=message) as e:
        parse(text)
    assert (e.value.line, e.value.column) == (line, column)
    if path is not None:
        assert e.value.path == path
    r = report(text)
    assert r.codes() == ["STRUCT_UNREADABLE"] and (r.findings[0].line, r.findings[0].column) == (line, column)


# -- robustness --------------------------------------------------------------------------------

@pytest.mark.parametrize("path", FILES[:3], ids=lambda p: p.name)
def test_campaign_sample_has_no_failures(path, tmp_path):
    result = campaign.run(path, mutations=300, truncations=150, seed=20240607, save_dir=tmp_path)
    assert result.ok, result.to_text()
    assert result.parsed and sum(result.refused.values())


def test_random_byte_edits_and_truncations_give_documents_or_modelgram_errors():
    if not FILES:
        pytest.skip("shared corpus not found")
    rng = random.Random(7)
    alphabet = b'{}:"\\/*$ \t\r\n\x00\xff\x85\xa0abc01'
    for path in FILES:
        data = path.read_bytes()
        for i in range(150):
            buf = bytearray(data)
            for _ in range(rng.randint(1, 4)):
                at = rng.randrange(len(buf) + 1)
                how = rng.randrange(3)
                if how == 0 and at < len(buf):
                    buf[at] = rng.choice(alphabet)
                elif how == 1:
                    buf[at:at] = bytes(rng.choice(alphabet) for _ in range(rng.randint(1, 3)))
                else:
                    del buf[at:at + rng.randint(1, 8)]
            if i % 5 == 0:
                buf = buf[:rng.randrange(len(buf) + 1)]
            mutated = bytes(buf)
            try:
                doc = SPEC.parse(mutated)
            except ModelgramError as e:
                assert e.line is not None and e.column is not None
            else:
                assert SPEC.build(doc) == mutated
            modelgram.validate(mutated, format="ogre_material")       # never raises


def test_hostile_inputs_are_refused_quickly():
    for data in (b"a {" * 100_000, b"{" * 100_000, b"}" * 100_000, b'x "' + b"y" * 1_000_000,
                 b"/*" * 100_000, b"\x00" * 100_000):
        try:
            SPEC.parse(data)
        except ParseError as e:
            assert e.line is not None
    doc = SPEC.parse(b"a " * 100_000)                 # one long line: one property
    assert len(doc["statements"][0]["values"]) == 99_999


def test_a_built_document_nested_too_deep_is_a_build_error():
    node: dict = {"key": "a", "values": [], "body": []}
    root = node
    for _ in range(100):
        child = {"key": "a", "values": [], "body": []}
        node["body"].append(child)
        node = child
    with pytest.raises(BuildError, match="deeper than 64"):
        build({"statements": [root]})


# -- properties derived from the grammar -------------------------------------------------------

@SETTINGS
@given(texts("ogre_material"))
def test_a_hand_laid_out_script_reads_as_its_document_and_writes_back_byte_exact(pair):
    doc, data = pair
    parsed = SPEC.parse(data)
    assert parsed == doc
    assert SPEC.build(parsed) == data


@SETTINGS
@given(documents("ogre_material"))
def test_canonical_write_parses_back_equal_and_rewrites_the_same_bytes(doc):
    data = SPEC.build(doc)
    parsed = SPEC.parse(data)
    assert parsed == doc
    assert SPEC.build(parsed) == data


@SETTINGS
@given(documents("ogre_material"))
def test_drawn_documents_have_no_error_findings(doc):
    r = modelgram.validate(doc)
    assert [f.message for f in r.findings if f.severity == Severity.ERROR] == []
    assert "OGRE_MATERIAL_UNKNOWN_ATTRIBUTE" not in r.codes()
    assert "OGRE_MATERIAL_UNKNOWN_SECTION" not in r.codes()


@pytest.mark.parametrize("line, problem", [
    ("tex_coord_set 1", None),
    ("tex_coord_set one", "tex_coord_set value 1 is 'one', not a whole number"),
    ("tex_address_mode clamp", None),
    ("tex_address_mode wrap clamp", None),
    ("tex_address_mode wrap clamp border", None),
    ("tex_address_mode repeat", "tex_address_mode value 1 is 'repeat', not border, clamp, "
                                "mirror, wrap"),
    ("filtering trilinear", None),
    ("filtering linear linear point", None),
    ("filtering linear", "filtering value 1 is 'linear', not anisotropic, bilinear, none, "
                         "trilinear"),
    ("filtering linear linear", "filtering has 2 value(s), not 1 or 3"),
    ("max_anisotropy 8", None),
    ("tex_border_colour 0 0 0 1", None),
])
def test_each_texture_unit_value_form(line, problem):
    text = ("material m\n{\n\ttechnique\n\t{\n\t\tpass\n\t\t{\n\t\t\ttexture_unit\n"
            "\t\t\t{\n\t\t\t\t" + line + "\n\t\t\t}\n\t\t}\n\t}\n}\n")
    r = modelgram.validate(text.encode("latin-1"), format="ogre_material")
    values = [f.message.split(": it reads")[0] for f in r.findings if f.code == "OGRE_MATERIAL_VALUE"]
    assert values == ([] if problem is None else [problem])
