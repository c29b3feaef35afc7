"""Ogre `.material` scripts <-> scene materials.

Reading: a mesh names its submeshes' materials; the scripts that define them are looked for
beside the mesh and in a sibling `materials/` folder (with `scripts/` in it, as Ogre's sample
media lay them out). A material takes its first technique's first pass: ambient, diffuse,
specular (r g b [a] shininess), emissive; each texture_unit's `texture` becomes a texture (the
first the diffuse map). `material A : B` starts from B's values.
Writing: one script beside the mesh with a material per scene material, in Ogre's layout.
"""

from __future__ import annotations

import copy
import os
from pathlib import Path

from modelgram.runtime.scene.names import from_latin1, utf8_via_latin1
from modelgram.runtime.document import Document
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.scene import Material, Texture


def _numbers(values: list[str]) -> list[float] | None:
    try:
        return [float(v) for v in values]
    except ValueError:
        return None          # "vertexcolour" and other words: not a colour we can take


def _colour(values: list[str]) -> tuple[float, float, float, float] | None:
    x = _numbers(values[:4])
    if not x or len(x) < 3:
        return None
    return (x[0], x[1], x[2], x[3] if len(x) > 3 else 1.0)


def _unquote(value: str) -> str:
    """A script's word as text: unquoted, its bytes read as UTF-8 where they are (the XML
    naming it is UTF-8), else as latin-1."""
    return from_latin1(value[1:-1] if len(value) >= 2 and value[0] == value[-1] == '"' else value)


def _first(body: list[dict], key: str) -> dict | None:
    return next((s for s in body if s.get("key") == key), None)


def _apply(material: Material, statement: dict) -> None:
    technique = _first(statement.get("body", []), "technique")
    p = _first(technique.get("body", []), "pass") if technique else None
    if p is None:
        return
    for s in p.get("body", []):
        key, values = s.get("key"), [_unquote(v) for v in s.get("values", [])]
        if key in ("ambient", "diffuse", "emissive") and _colour(values):
            setattr(material, key, _colour(values))
        elif key == "specular":
            x = _numbers(values)
            if x and len(x) >= 4:
                material.specular = (x[0], x[1], x[2], x[3] if len(x) == 5 else 1.0)
                material.shininess = x[-1]
        elif key == "texture_unit":
            texture = _first(s.get("body", []), "texture")
            if texture and texture.get("values"):
                semantic = "diffuse" if not material.textures else "layer"
                material.textures.append(Texture(_unquote(texture["values"][0]), semantic,
                                                 options={"unit": " ".join(s.get("values", []))}))
        elif key in ("scene_blend", "lighting", "cull_hardware", "depth_write"):
            material.properties[key] = " ".join(values)


def materials_of(doc: Document) -> dict[str, Material]:
    """Every material a script defines, by name, inheritance resolved within the script."""
    found: dict[str, Material] = {}
    for s in doc.data.get("statements", []):
        if s.get("key") != "material" or not s.get("values"):
            continue
        name = _unquote(s["values"][0])
        parents = [_unquote(p) for p in s.get("parents", [])]
        base = found.get(parents[0]) if parents else None
        material = copy.deepcopy(base) if base else Material(name)
        material.name = name
        _apply(material, s)
        found[name] = material
    return found


def script_paths(source: str | Path) -> list[Path]:
    """The .material scripts a mesh file can use: beside it, then in ../materials and
    ../materials/scripts."""
    folder = Path(source).parent
    places = [folder, folder.parent / "materials", folder.parent / "materials" / "scripts"]
    return [place / name for place in places for name in sorted(_named(place, ".material"))]


def _named(folder: Path, suffix: str) -> list[str]:
    """The names in `folder` that end in `suffix` (what glob("*" + suffix) finds: any kind
    of entry, hidden ones too; none where the folder cannot be listed)."""
    try:
        with os.scandir(folder) as entries:
            return [e.name for e in entries if e.name.endswith(suffix)]
    except OSError:
        return []


def library_near(source: str | None, wanted: set[str] | None = None) -> dict[str, Material]:
    """The materials of the scripts a mesh file can use (unreadable scripts are skipped:
    validating the script reports them); the first definition of a name wins. With `wanted`,
    only those names matter: a script that spells none of the ones still missing is not
    parsed (a script resolves inheritance within itself), and the search stops once all are
    found."""
    if not source:
        return {}
    from modelgram.runtime import companions, registry
    spec = registry.get("ogre_material")
    searched = companions.Access()      # Ogre's own places, not names from a file: no tree
    out: dict[str, Material] = {}
    missing = None if wanted is None else set(wanted)
    for script in script_paths(source):
        if missing is not None and not missing:
            break
        try:
            data = companions.read(script.parent, script.name, searched)
            if missing is not None and not any(_spelled(name, data) for name in missing):
                continue
            found = materials_of(spec.parse(data))
        except ModelgramError:
            continue
        out.update({k: v for k, v in found.items() if k not in out})
        if missing is not None:
            missing -= set(found)
    return out


def _spelled(name: str, data: bytes) -> bool:
    """Whether a script may define `name`: its text is there (a name a script could only
    spell escaped, or in no encoding a script uses, is assumed there)."""
    if not name or '"' in name or "\\" in name:
        return True
    try:
        return name.encode("utf-8") in data or name.encode("latin-1") in data
    except UnicodeEncodeError:
        return name.encode("utf-8") in data


def _spell(values) -> list[str]:
    from modelgram.runtime.textual import format_number
    return [format_number(v) for v in values]


def script_document(materials: list[Material]) -> Document:
    """A .material script defining `materials` (Ogre's layout: technique, pass, texture_unit)."""
    statements = []
    for m in materials:
        body = []
        for key in ("ambient", "diffuse", "emissive"):
            value = getattr(m, key)
            if value is not None:
                body.append({"key": key, "values": _spell(value)})
        if m.specular is not None:
            body.append({"key": "specular", "values": _spell(
                (*m.specular, m.shininess if m.shininess is not None else 0))})
        for t in m.textures:
            path = utf8_via_latin1(t.path if " " not in t.path else f'"{t.path}"')
            body.append({"key": "texture_unit", "values": [], "body": [
                {"key": "texture", "values": [path]}]})
        name = utf8_via_latin1(m.name if m.name and " " not in m.name else f'"{m.name}"')
        statements.append({"key": "material", "values": [name], "body": [
            {"key": "technique", "values": [], "body": [
                {"key": "pass", "values": [], "body": body}]}]})
    return Document("ogre_material", {"statements": statements})
