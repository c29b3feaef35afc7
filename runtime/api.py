"""The five entry points every format plugs into: read, write, load, save, validate."""

from __future__ import annotations

import dataclasses
import inspect
import os
import stat
import tempfile
from pathlib import Path

from modelgram.runtime import companions, registry
from modelgram.runtime.document import Document
from modelgram.runtime.errors import ModelgramError
from modelgram.runtime.registry import HEAD
from modelgram.runtime.scene import conditioners
from modelgram.runtime.wording import counted


def read_bytes(path) -> bytes:
    try:
        return Path(path).read_bytes()
    except OSError as e:
        raise ModelgramError(f"cannot read file: {e.strerror or e}", file=str(path)) from None
    except ValueError as e:                     # a name the system cannot hold (a NUL byte)
        raise ModelgramError(f"cannot read file: {e}", file=str(path)) from None


def read(path, format: str | None = None, *, allow_outside: bool = False,
         max_companion_bytes: int = companions.DEFAULT_MAX_BYTES,
         max_depth: int | None = None) -> Document:
    """Parse a file into its format-level document (lossless). The files it names (see
    runtime/companions.py) are read only inside its folder tree unless `allow_outside`, and
    only up to `max_companion_bytes` each. `max_depth`: how deep XML elements may nest, in it
    and in its companions (None: the format's own limit; deeper is XML_TOO_DEEP)."""
    return _read(path, format, allow_outside, max_companion_bytes, max_depth, False)


def _read_head(path) -> bytes:
    try:
        with open(path, "rb") as f:
            return f.read(HEAD)
    except OSError as e:
        raise ModelgramError(f"cannot read file: {e.strerror or e}", file=str(path)) from None
    except ValueError as e:
        raise ModelgramError(f"cannot read file: {e}", file=str(path)) from None


def _read(path, format, allow_outside, max_companion_bytes, max_depth, scene_only) -> Document:
    # a scene read of a regular file: the engine may read it in pieces (the head detects)
    streamed = scene_only and os.path.isfile(path)
    data = _read_head(path) if streamed else read_bytes(path)
    spec = registry.get(format) if format else registry.detect(data[:HEAD], str(path))
    try:
        doc = spec.parse_file_for_scene(path, data, max_depth=max_depth,
                                        name=str(path)) if streamed else None
        if doc is None:
            data = read_bytes(path) if streamed else data
            doc = spec.parse(data, max_depth=max_depth, scene_only=scene_only, name=str(path))
    except ModelgramError as e:
        e.file = e.file or str(path)
        raise
    doc.meta["source"] = str(path)
    doc.meta[companions.META] = companions.granted(path, allow_outside, max_companion_bytes,
                                                   max_depth)
    return doc


def parse(data: bytes, format: str | None = None, filename: str | None = None) -> Document:
    spec = registry.get(format) if format else registry.detect(bytes(data[:HEAD]), filename)
    return spec.parse(data, name=filename)


def dumps(doc: Document) -> bytes:
    return doc.spec.build(doc)


def write(doc: Document, path, format: str | None = None) -> None:
    """Write a document; the file appears atomically (temporary file, then rename). A name
    whose extension is another format's is refused (an md2 document into x.obj)."""
    spec = registry.get(format) if format else doc.spec
    if spec.id != doc.format:
        raise ModelgramError(f"a {doc.format} document cannot be written as {spec.id}; "
                             "use save(load(...)) to convert through the scene")
    if format is None and Path(path).suffix and not Path(path).is_dir():
        try:
            named = _by_extension(path)
        except ModelgramError:
            named = None                         # an extension of no format: as asked
        own = Path(path).suffix.lower() in spec.extensions     # two encodings share one
        if named is not None and named.id != doc.format and not own:
            raise ModelgramError(f"{Path(path).name} names {named.id}; the document is "
                                 f"{doc.format}: convert through the scene (modelgram "
                                 "convert, or save(load(...)))", file=str(path))
    write_atomic(path, spec.build_pieces(doc))


def load(path, format: str | None = None, *, allow_outside: bool = False,
         max_companion_bytes: int = companions.DEFAULT_MAX_BYTES, max_depth: int | None = None):
    """Read a file and map it into the scene model (companion files and nesting as `read`
    reads them). The document is read for the scene alone (the engines' `parse_for_scene`).
    A companion the mapping could not use (missing, refused, or in a form modelgram does
    not read) is a line in `scene.metadata["unread"]`."""
    doc = _read(path, format, allow_outside, max_companion_bytes, max_depth, True)
    try:
        scene = doc.spec.scene_module().to_scene(doc)
    except ModelgramError as e:
        e.file = e.file or str(path)
        raise
    scene.metadata.setdefault("source_format", doc.format)
    return scene


def save(scene, path, format: str | None = None, **options) -> Document:
    """Encode a scene into a format (by name or by the path's extension) and write it. The
    scene is first conditioned to what the writer declares it needs (its module's NEEDS, see
    runtime/scene/conditioners.py): e.g. polygons triangulated for a triangle format.

    Options, where the format has them: `profile` (the limits checked before writing, e.g.
    md3's "format" for the 4096-vertex format limit rather than the engine's 1000), `mesh`
    (md2: which mesh, it holds one), `compressed` (MDR frames), `all_lods` (md4 / MDR),
    `version` (FBX: 7400, the default, or 7500), `compress` (FBX: zlib arrays, the default).
    `save` writes what the format holds and drops the rest without a word: `convert` says
    what, before writing."""
    spec = registry.get(format) if format else _by_extension(path)
    module = spec.scene_writer()
    scene = conditioners.condition(scene, module.NEEDS.get(spec.id, ()))
    encode = module.from_scene
    parameters = inspect.signature(encode).parameters
    if "format" in parameters:                              # one mapping serving several formats
        options.setdefault("format", spec.id)
    if "kind" in parameters:                                # md5: the file kind is the format
        options.setdefault("kind", spec.id)
    if "name" in parameters:                                # files that name their companions
        options.setdefault("name", Path(path).stem)
    if options.get("version") is not None and "version" not in parameters:
        raise ModelgramError(f"{spec.id} is written in one version: a version "
                             f"({options['version']}) does not apply", file=str(path))
    doc = encode(scene, **options)
    companions = doc.meta.get("companions", {})
    for name, companion in companions.items():              # an OBJ's MTL library beside it
        write_atomic(Path(path).parent / name, companion.spec.build(companion))
    write_atomic(path, spec.build_pieces(doc))
    return doc


def _convert_pair(source, target, pair, options):
    """A mesh format and its animation format written together: OUT.<mesh> and, where the
    scene has skeletal animations, OUT_<animation>.<anim> each (or into OUT, a folder). Each
    says what it changes; the mesh file does not say it drops the animations the other
    writes, nor the animation files the meshes. The plan returned is the mesh file's."""
    mesh_format, anim_format = (registry.get(f) for f in pair)
    base = Path(target) / Path(source).stem if _is_folder(target) else Path(target)
    for spec in (mesh_format, anim_format):
        if base.suffix in spec.extensions:
            base = base.with_suffix("")
    animation_features = {"skeleton_animations", "skeletons", "bone_parents"}
    # the plan names skeletal animations only where the scene has some: the other file's
    plan = convert(source, f"{base}{mesh_format.extensions[0]}", mesh_format.id, **options,
                   _said=lambda i: i.feature != "skeleton_animations")
    if any(i.feature == "skeleton_animations" for i in plan.items):
        convert(source, f"{base}_{{animation}}{anim_format.extensions[0]}", anim_format.id,
                **{**options, "animation": options.get("animation") or "all",
                   "report": None}, _said=lambda i: i.feature in animation_features)
    return plan


def convert(source, target, format: str | None = None, *, from_format: str | None = None,
            anims=(), profile: str | None = None, mesh: int | str | None = None,
            animation: str | int | None = None,
            rate: float | None = None, apply=(), up: str | None = None,
            scale: float | None = None, version: int | str | None = None, report=None, warn=None,
            allow_outside: bool = False, max_companion_bytes: int = companions.DEFAULT_MAX_BYTES,
            max_depth: int | None = None, progress: bool = False, _said=None):
    """Convert file `source` into file `target` (format `format`, else by its extension)
    through the scene, and return the plan (runtime/convert.py). Before anything is written
    the plan says, feature by feature, what the target keeps, converts (the step named) and
    drops; `warn(line)` is called with each conversion and drop, and `report` (a path) gets
    the plan as JSON. An error in the plan (the target holds none of the scene, or lines a
    triangle format cannot hold) raises ConversionError and writes nothing; so does a limit
    the writer checks (LimitError). Where the target holds frames but no skeleton (md2, md3),
    skeletal animations are baked into frames at `rate` frames a second (default: each
    animation's own; runtime/scene/posing.py). A target of one mesh (md2) gets every mesh
    merged into one unless `mesh` picks one (its number or name; "merge" is the default).
    `animation` (a name or number) keeps that animation alone, "all" (the default) every one:
    a target of one skeletal animation a file then needs `{animation}` in the output name,
    or a folder as `target` (a file each in it, named by the animation). `anims`: files whose
    skeletal animations play on the source's skeleton (an md5anim beside its md5mesh; bones
    matched by name). An output name with `{animation}` writes one file a skeletal animation,
    for a target that holds one. `apply`: steps run on the scene first, in order
    ("triangulate", "weld", "normals", "tangents", "flip-v"; runtime/scene/steps.py), then
    `up` ("z", or "y:z" from one axis to the other; the source's own, where the file says,
    else y) turns it and `scale` multiplies its lengths. `profile`, `mesh` and `version` (the
    target format's version, where its writer writes several) are save's options; the
    reading options are load's. `progress`: a bar on stderr, where it is a
    terminal, once the work has run for two seconds (runtime/progress.py)."""
    if format in registry.pairs():              # a mesh format and its animations' together
        options = {k: v for k, v in locals().items()
                   if k not in ("source", "target", "format", "_said")}
        return _convert_pair(source, target, registry.pairs()[format], options)
    from modelgram.runtime import convert as planning
    from modelgram.runtime.progress import Progress
    from modelgram.runtime.scene.posing import (
        attach, bake, bake_plan, bones_parents_first, fitting_rate, under_one_root, without_poses)
    reading = dict(allow_outside=allow_outside, max_companion_bytes=max_companion_bytes,
                   max_depth=max_depth)

    def loaded(path, format=None):
        scene = load(path, format, **reading)
        for line in scene.metadata.get(companions.UNREAD, ()) if warn is not None else ():
            warn(f"warning: {line}")            # a companion the read could not use
        return scene

    bar = Progress(f"convert {Path(source).name}", enabled=progress)
    bar.advance(0, "reading")
    scene = loaded(source, from_format)
    for anim in anims:                          # skeletal animations of the scene's skeleton
        scene = attach(scene, loaded(anim), Path(anim).name)
    if _is_folder(target) and format:           # OUT a folder: a file each, or one named so
        target = Path(target) / ("{animation}" if _animated(scene) else Path(source).stem)
        target = Path(f"{target}{registry.get(format).extensions[0]}")
    spec = registry.get(format) if format else _by_extension(target)
    mesh = _mesh_index(scene, mesh)
    applied = []
    if animation not in (None, "all"):          # pick one
        scene, line = _picked(scene, animation)
        applied.append(line)
    if apply or up or scale is not None:
        from modelgram.runtime.scene.steps import apply as run_steps
        bar.advance(note="steps")
        scene, lines = run_steps(scene, apply, up, scale)
        applied += lines
    module = spec.scene_module()
    holds = planning.holds_of(spec)
    if hasattr(module, "plan_lines"):           # what the writer changes of this scene
        applied += module.plan_lines(scene, spec.id)
    # several roots: one above them; a child listed before its parent: put after it
    for wanted, step in ((holds.one_root, under_one_root),
                         (holds.parents_first, bones_parents_first)):
        if wanted:
            scene, line = step(scene, spec.id)
            if line:
                applied.append(("skeletons", line))
    limits = planning.mesh_limits(spec, holds, profile)
    split = []
    if limits.vertices is not None or limits.faces is not None:   # meshes over them: parts
        from modelgram.runtime.scene.splitting import split_meshes, split_plan
        bar.advance(note="splitting")
        split = split_plan(scene, limits.vertices, limits.faces)
        scene = split_meshes(scene, limits.vertices, limits.faces)
    baked = None
    if holds.bakes:                             # frames, not skeletons or poses: baked
        steps = bake_plan(scene, rate)
        most = planning.frame_limit(spec, holds, profile)
        if most and sum(b.frames for b in steps) > most[0]:      # fewer frames a second
            fitted = fitting_rate(scene, most[0], rate)
            if fitted is not None:
                applied.append(("skeleton_animations",
                                f"{counted(sum(b.frames for b in steps), 'frame')} to bake, over "
                                f"{spec.id}'s {most[0]} ({most[1]}): sampled at {fitted:.4g} fps "
                                f"instead"))
                rate = fitted
                steps = bake_plan(scene, rate)
        if steps:
            baked = (steps, planning.inventory(scene))
            bar.advance(note="baking")
            scene = bake(scene, rate)
    merged = None
    if holds.merges and mesh is None:           # a one-mesh target: every mesh, merged
        from modelgram.runtime.scene.merging import merge_meshes, mergeable
        taken = mergeable(scene)
        if len(taken) > 1:
            materials = {scene.meshes[i].material for i in taken} - {None}
            merged = (len(taken), len(materials), planning.inventory(scene))
            bar.advance(note="merging")
            scene = merge_meshes(scene)
    each = "{animation}" in str(target)         # one file a skeletal animation
    if each and holds.skeleton_animations != 1 and not holds.frame_ranges:
        raise ModelgramError(f"{{animation}} in the output name: {spec.id} holds "
                             + ("no skeletal animation" if holds.skeleton_animations == 0
                                else "every skeletal animation in one file"),
                             file=str(target))
    plan = planning.plan(scene, holds, spec.id, source=Path(source).name, mesh=mesh or 0,
                         merged=merged, each=each, split=split, limits=limits, baked=baked,
                         applied=applied, every=animation == "all")
    if report is not None:
        write_atomic(report, (plan.to_json() + "\n").encode())
    bar.close()                                 # the plan's lines are not drawn over
    for item in plan.items:
        if warn is not None and item.action in (planning.CONVERT, planning.DROP) \
                and (_said is None or _said(item)):
            warn(plan.line(item))
    if plan.errors:
        raise planning.ConversionError(plan)
    if not holds.poses:                         # as the plan says: dropped
        scene = without_poses(scene)
    parameters = inspect.signature(module.from_scene).parameters
    options = {k: v for k, v in (("profile", profile), ("mesh", mesh if mesh else None),
                                 ("version", version))
               if v is not None and k in parameters}
    if version is not None and "version" not in parameters:
        raise ModelgramError(f"{spec.id} is written in one version: --format-version does "
                             "not apply", file=str(target))
    if not each:
        with Progress(f"convert {Path(source).name}", enabled=progress) as bar:
            bar.advance(0, f"writing {Path(target).name}")
            save(scene, target, spec.id, **options)
        return plan
    skeletal = [a for a in scene.animations if "skeleton_animations" in planning.animation_kinds(a)]
    names = [_file_part(a.name) or f"animation{i}" for i, a in enumerate(skeletal)]
    if len(set(names)) < len(names):
        names = [f"{i}_{n}" for i, n in enumerate(names)]
    others = [a for a in scene.animations if a not in skeletal]
    with Progress(f"convert {Path(source).name}", len(names) or 1, enabled=progress) as bar:
        for animation, part in zip(skeletal or [None], names or [""]):
            alone = scene if animation is None else \
                dataclasses.replace(scene, animations=[animation, *others])
            bar.advance(0, f"writing {part}")
            save(alone, str(target).replace("{animation}", part), spec.id, **options)
            bar.advance()
    return plan


def _is_folder(target) -> bool:
    """An output that is a folder, or named as one (a trailing separator)."""
    return Path(target).is_dir() or str(target).endswith(("/", "\\"))


def _animated(scene) -> bool:
    from modelgram.runtime.convert import animation_kinds
    return any("skeleton_animations" in animation_kinds(a) for a in scene.animations)


def _mesh_index(scene, mesh) -> int | None:
    """A mesh named by number or name as its index; None (and "merge") for every mesh."""
    if mesh is None or mesh == "merge":
        return None
    if isinstance(mesh, int) or str(mesh).lstrip("-").isdigit():
        return int(mesh)
    names = [m.name for m in scene.meshes]
    if mesh not in names:
        raise ModelgramError(f"no mesh named {mesh!r} (meshes: {', '.join(map(repr, names))}; "
                             "or a number, or 'merge')")
    return names.index(mesh)


def _picked(scene, animation):
    """The scene with one animation (by name or number) and the plan's line for the rest."""
    names = [a.name for a in scene.animations]
    if isinstance(animation, int) or str(animation).isdigit():
        index = int(animation)
        if not 0 <= index < len(names):
            raise ModelgramError(f"no animation {index}: the scene has {len(names)}")
    elif animation in names:
        index = names.index(animation)
    else:
        raise ModelgramError(f"no animation named {animation!r} (animations: "
                             f"{', '.join(map(repr, names)) or 'none'}; or a number, or 'all')")
    rest = len(names) - 1
    line = ("animations", f"{rest} other animation{'s' if rest != 1 else ''} left out: "
                          f"--animation picks {names[index]!r}", "drop")
    return dataclasses.replace(scene, animations=[scene.animations[index]]), line


def _file_part(name: str) -> str:
    """An animation's name as part of a file name: letters, digits, - and _ only."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name).strip("_")


def _by_extension(path):
    """The format of a file name, the longest extension first (x.mesh.xml is ogre_mesh)."""
    if Path(path).is_dir() or not Path(path).suffix:
        what = "a folder" if Path(path).is_dir() else "a name without an extension"
        raise ModelgramError(f"cannot tell the format from {str(path)!r} ({what}): give it "
                             "(--to FORMAT, or format=)")
    suffixes = Path(path).suffixes
    for n in range(len(suffixes), 1, -1):
        try:
            return registry.get("".join(suffixes[-n:]))
        except ModelgramError:
            pass
    try:
        return registry.get(Path(path).suffix)
    except ModelgramError:
        found = registry.other_form(b"", str(path))
        if found:                               # a form a tool makes from one modelgram writes
            raise ModelgramError(registry.unwritten_message(*found, str(path)),
                                 file=str(path)) from None
        raise ModelgramError(f"cannot tell the format from {str(path)!r}: no format has the "
                             f"extension {Path(path).suffix!r} (give it: --to FORMAT, or "
                             "format=)") from None


def write_atomic(path, data: bytes | list) -> None:
    """Never leaves a half-written file: write beside the target, fsync, rename over it. The
    file gets the mode it had, or a new file's mode under the umask (mkstemp's is 0600).
    `data`: bytes, or bytes-like pieces written in turn (never joined into one copy)."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    except OSError as e:
        raise ModelgramError(f"cannot write file: {e.strerror or e}", file=str(path)) from None
    try:
        with os.fdopen(fd, "wb") as f:
            os.fchmod(f.fileno(), _mode_for(path))
            if isinstance(data, list):
                f.writelines(data)
            else:
                f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise ModelgramError(f"cannot write file: {e.strerror or e}", file=str(path)) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _mode_for(path: Path) -> int:
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask
