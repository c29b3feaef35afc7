"""The conversion matrix over the whole corpus: every file a format here reads into a scene
(broken/ and odd/ aside), into every format that writes scenes. Each conversion is refused
before anything is written, or its output validates clean, loses nothing the plan did not
say, and loads in the independent implementations: assimp (every target it reads, with the
triangle count we read back) and OgreXMLConverter (Ogre meshes, to binary and back)."""

from __future__ import annotations

import numpy as np
import pytest

import modelgram
from modelgram.runtime import api, registry
from modelgram.runtime.convert import ConversionError, inventory
from modelgram.runtime.errors import BuildError, LimitError, UnsupportedOperation

from conftest import CORPUS
from peers import assimp_counts, assimp_info
from test_ogre_oracle import through_binary, unique_materials

PATTERNS = ("*.obj", "*.md2", "*.md3", "*.md4", "*.mdr", "*.md5mesh", "*.md5anim",
            "*.md5camera", "*.mesh.xml", "*.skeleton.xml")
SOURCES = sorted(p for pattern in PATTERNS for p in CORPUS.rglob(pattern)
                 if not {"broken", "odd"} & set(p.parts))
TARGETS = [s.id for s in registry.formats() if s.can_write and s.writes_scenes]
EXTENSIONS = {s.id: s.extensions[0] for s in registry.formats() if s.extensions}
ASSIMP_READS = {"obj", "md2", "md3", "md5mesh", "ogre_mesh", "collada"}
TRIANGLES_ONLY = {"md2", "md3", "md5mesh", "ogre_mesh"}
FACES_AS_WRITTEN = TRIANGLES_ONLY | {"collada"}     # assimp counts the faces we read back


def _profile(target):
    return "format" if "format" in registry.get(target).profiles else None


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("source", SOURCES, ids=lambda p: str(p.relative_to(CORPUS)))
def test_every_corpus_file_converts_or_is_refused(source, target, tmp_path):
    out = tmp_path / f"out{EXTENSIONS[target]}"
    said = []
    try:
        plan = api.convert(source, out, target, profile=_profile(target), warn=said.append)
    except (ConversionError, LimitError, BuildError, UnsupportedOperation) as refused:
        assert not out.exists() and str(refused)          # said, and nothing written
        return
    assert said == [plan.line(i) for i in plan.items if i.action in ("convert", "drop")]
    report = modelgram.validate(out, profile=_profile(target) or "default")
    assert report.ok, report.to_text()
    back = api.load(out)
    before, after = inventory(api.load(source)), inventory(back)
    lost = [f for f in before if after[f] < before[f] and not plan.changes(f)]
    assert not lost, (lost, plan.lines())
    read = api.load(source)
    _same_place(read, back, target, plan)
    _same_skeletons_and_animations(read, back, plan)
    _same_uvs(read, back, plan)
    if not plan.changes("meshes") and len(back.meshes) == len(read.meshes):
        assert [m.name for m in back.meshes] == [m.name for m in read.meshes]
    # assimp's Ogre importer reads triangle lists only (OgreXmlSerializer: v1 v2 v3 a face);
    # assimp 5.2.5 makes no mesh of a COLLADA morph and refuses one beside other meshes
    # (spec_notes/collada.md, "Writing a scene")
    if target in ASSIMP_READS and any(len(m.faces) for m in back.meshes) and not (
            target == "ogre_mesh" and any(m.primitive != "triangles" for m in back.meshes)) \
            and not (target == "collada" and any(m.morph_targets for m in back.meshes)):
        run = assimp_info(out)
        if target == "md5mesh" and run.returncode == -6 and "corrupt" in run.stderr:
            return      # assimp 5.2.5's MakeDataUnique overruns its heap on valid files: A1 of
            #             spec_notes/third_party_findings.md (fixed upstream after 5.2.5)
        assert run.returncode == 0, f"assimp cannot load it: {run.stdout[-600:]}{run.stderr[-600:]}"
        if target in FACES_AS_WRITTEN:
            faces = sum(m.num_faces for m in back.meshes)
            assert assimp_counts(run.stdout)["Faces"] == faces
    if target == "ogre_mesh":
        doc, _ = unique_materials(modelgram.read(out))
        if doc is not None:
            mine = tmp_path / "unique.mesh.xml"
            modelgram.write(doc, mine)
            through_binary(mine, tmp_path)


# The coordinate step of each target's encoding: md2 packs a frame into 255 steps of its box,
# md3 into 1/64 units; the others store floats.
def _step(target, extent):
    return {"md2": extent / 255, "md3": np.full(3, 1 / 64)}.get(target, np.zeros(3))


def _box(scene):
    points = [m.positions for m in scene.meshes if len(m.positions)]
    if not points:
        return None
    p = np.concatenate(points).astype(np.float64)
    p = p[np.isfinite(p).all(axis=1)]
    return (p.min(axis=0), p.max(axis=0)) if len(p) else None


def _same_place(source, back, target, plan):
    """The meshes' box read back is the source's, within the target's coordinate step,
    where no step moves vertices (a bake poses them at the animation's first frame)."""
    if any("baked" in line or "posed" in line for line in plan.lines()) \
            or any(i.feature == "meshes" and i.action == "drop" for i in plan.items) \
            or (plan.changes("skeletons") and source.animations):    # md4: bound at frame 0
        return
    before, after = _box(source), _box(back)
    if before is None or after is None:
        return
    extent = before[1] - before[0]
    tolerance = _step(target, extent) + 1e-5 * max(1.0, float(np.abs(before).max()))
    assert np.all(np.abs(after[0] - before[0]) <= tolerance), (before, after)
    assert np.all(np.abs(after[1] - before[1]) <= tolerance), (before, after)


def _same_skeletons_and_animations(source, back, plan):
    """Where the plan says nothing of them: the bones' names, and each skeletal
    animation's name and length (within a frame of the slowest rate either holds)."""
    if source.skeletons and back.skeletons and not plan.changes("skeletons"):
        assert [b.name for b in back.skeletons[0].bones] == \
            [b.name for b in source.skeletons[0].bones][:len(back.skeletons[0].bones)]
    skeletal = [a for a in source.animations if any(
        getattr(c, "target", None) == "bone" for c in a.channels)]
    if skeletal and back.skeletons and not plan.changes("skeleton_animations"):
        kept = {a.name: a for a in back.animations}
        for a in skeletal:
            assert a.name in kept, (a.name, sorted(kept))
            step = 1 / min(a.frame_rate or 24, kept[a.name].frame_rate or 24)
            assert abs(kept[a.name].duration - a.duration) <= step + 1e-6, a.name


def _uv_box(scene):
    """The box of the first UV set over the vertices faces use (OBJ writes no others)."""
    sets = [m.texcoords[0][np.unique(np.asarray(m.faces).ravel())] for m in scene.meshes
            if m.texcoords and len(m.texcoords[0]) and np.asarray(m.faces).size]
    if not sets:
        return None
    uv = np.concatenate(sets).astype(np.float64)
    uv = uv[np.isfinite(uv).all(axis=1)]
    return (uv.min(axis=0), uv.max(axis=0)) if len(uv) else None


def _same_uvs(source, back, plan):
    """The first UV set's box read back is the source's where the plan says nothing of UVs
    or of the meshes (float32 in every target that keeps them as they are)."""
    if plan.changes("uv_sets") or plan.changes("meshes") or any(
            "baked" in line for line in plan.lines()):
        return
    before, after = _uv_box(source), _uv_box(back)
    if before is None or after is None:
        assert before is None or after is None
        return
    assert np.allclose(before[0], after[0], atol=1e-5) and \
        np.allclose(before[1], after[1], atol=1e-5), (before, after)
