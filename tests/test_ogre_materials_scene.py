"""Ogre .material scripts in the scene: a mesh's materials resolved from the scripts beside it
(or in ../materials), compared with assimp's reading; and written back as a script beside the
mesh when a scene is saved."""

from __future__ import annotations

import numpy as np
import pytest

import modelgram
from modelgram.runtime.scene import Material, Mesh, Scene, Texture
from modelgram.schemas.ogre.material_scene import library_near, materials_of
from conftest import CORPUS

OGRE = CORPUS / "ogre"



def test_materials_come_from_the_scripts_beside_and_in_materials():
    if not OGRE.is_dir():
        pytest.skip("corpus missing")
    thing = modelgram.load(OGRE / "assimp-thething" / "Mesh.mesh.xml").materials[0]
    assert thing.name == "BlockMat" and thing.shininess == 12.5
    assert np.allclose(thing.diffuse, (0.64, 0.64, 0.64, 1)) and thing.specular == (0.5, 0.5, 0.5, 1)
    assert [t.path for t in thing.textures] == ["Wrinkles.jpg"]
    facial = modelgram.load(OGRE / "ogre-media" / "models" / "facial.mesh.xml")
    head = next(m for m in facial.materials if m.name == "drbunsen_head")
    assert [t.path for t in head.textures] == ["Dr_Bunsen_Head.jpg"]   # from ../materials


def test_a_search_for_some_names_finds_what_the_whole_library_has(tmp_path):
    """library_near(wanted=) skips the scripts that spell none of the names still missing: the
    materials it finds are the whole library's, the first definition winning, inheritance
    within a script (corpus scripts, then a name defined twice and one by inheritance)."""
    for mesh in sorted(OGRE.rglob("*.mesh.xml")):
        library = library_near(str(mesh))
        names = {m.name for m in modelgram.load(mesh).materials} | {"nowhere"}
        found = library_near(str(mesh), wanted=names)
        assert {k: v for k, v in library.items() if k in names} == \
            {k: v for k, v in found.items() if k in names}
    (tmp_path / "a.material").write_text("material base { technique { pass { diffuse 1 0 0 } } }\n"
                                         "material twice { technique { pass { diffuse 0 1 0 } } }\n")
    (tmp_path / "b.material").write_text("material twice { technique { pass { diffuse 0 0 1 } } }\n"
                                         "material child : base { }\n"
                                         "material base { technique { pass { diffuse 0 0 0 } } }\n")
    mesh = str(tmp_path / "m.mesh.xml")
    whole = library_near(mesh)
    some = library_near(mesh, wanted={"twice", "child"})
    assert {k: some[k] for k in ("twice", "child")} == {k: whole[k] for k in ("twice", "child")}
    assert whole["twice"].diffuse[:3] == (0, 1, 0)


@pytest.mark.parametrize("mesh", ["assimp-ogresdk/fish.mesh.xml", "assimp-ogresdk/razor.mesh.xml",
                                  "assimp-thething/Mesh.mesh.xml"])
def test_materials_agree_with_assimp(mesh, impasse):
    path = OGRE / mesh
    if not path.exists():
        pytest.skip("corpus file missing")
    ours = {m.name: m for m in modelgram.load(path).materials}
    theirs = impasse.load(str(path), processing=0)
    for m in theirs.materials:
        props = {k[0]: m[k] for k in m.keys()}
        name = props["?mat.name"]
        if name == "DefaultMaterial":
            continue
        mine = ours[name]
        if "$tex.file" in props:
            assert mine.textures[0].path == props["$tex.file"]
        if mine.diffuse is not None:
            assert np.allclose(mine.diffuse[:3], props["$clr.diffuse"], atol=1e-6)
        if mine.specular is not None:
            assert np.allclose(mine.specular[:3], props["$clr.specular"], atol=1e-6)


def test_inheritance_starts_from_the_parent(tmp_path):
    (tmp_path / "a.material").write_text(
        "material Base\n{\n\ttechnique\n\t{\n\t\tpass\n\t\t{\n\t\t\tdiffuse 1 0 0\n"
        "\t\t\ttexture_unit\n\t\t\t{\n\t\t\t\ttexture base.png\n\t\t\t}\n\t\t}\n\t}\n}\n"
        "material Child : Base\n{\n\ttechnique\n\t{\n\t\tpass\n\t\t{\n\t\t\tspecular 0 1 0 8\n"
        "\t\t}\n\t}\n}\n")
    found = materials_of(modelgram.read(tmp_path / "a.material"))
    child = found["Child"]
    assert child.diffuse == (1, 0, 0, 1) and child.specular == (0, 1, 0, 1)
    assert child.shininess == 8 and [t.path for t in child.textures] == ["base.png"]


def test_saving_a_scene_writes_its_materials_beside_the_mesh(tmp_path, impasse):
    mesh = Mesh("quad", positions=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
                faces=[[0, 1, 2], [0, 2, 3]], normals=[[0, 0, 1]] * 4,
                texcoords=[np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)], material=0)
    scene = Scene(meshes=[mesh], materials=[Material(
        "Paint/Red", diffuse=(1, 0, 0, 1), specular=(0.5, 0.5, 0.5, 1), shininess=20,
        textures=[Texture("red.png")])])
    modelgram.save(scene, tmp_path / "quad.mesh.xml")
    script = tmp_path / "quad.material"
    assert script.exists() and modelgram.validate(script).errors == 0
    back = modelgram.load(tmp_path / "quad.mesh.xml").materials[0]
    assert (back.name, back.diffuse, back.specular, back.shininess) == \
        ("Paint/Red", (1, 0, 0, 1), (0.5, 0.5, 0.5, 1), 20)
    assert [t.path for t in back.textures] == ["red.png"]
    theirs = impasse.load(str(tmp_path / "quad.mesh.xml"), processing=0).materials
    props = {k[0]: theirs[0][k] for k in theirs[0].keys()}
    assert props["?mat.name"] == "Paint/Red" and props["$tex.file"] == "red.png"
    assert np.allclose(props["$clr.diffuse"], (1, 0, 0))
