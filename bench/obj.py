"""obj benchmark: modelgram against trimesh, PyWavefront, tinyobjloader, assimp and bare numpy.

    python bench/obj.py                     # 100k and 1M triangles (a few minutes)
    python bench/obj.py --quick             # smoke run: 20k triangles, fewer repeats
    python bench/obj.py --triangles 300000  # other sizes (repeatable)

Each file is a displaced torus (v/vt/vn streams of their own: the texcoords have a seam, the
normals are in an order of their own; `f a/b/c d/e/f g/h/i` triangles, `%.6f` floats; random
but fixed seed), generated once with numpy into build/bench/obj/ and reused from there.

For each file, in this process, one after another, from the path (every loader reads the file
itself; it is in the page cache after the first): the time to load it into numpy arrays
(positions, texcoords, normals, face indices) for every peer, the best of a few runs, each
after a gc.collect(); then the time to write it back out (modelgram's writer against trimesh's
OBJ export and a bare numpy %-format); then each loader's peak memory, each in a fresh
subprocess (the RSS high-water: see bench/README.md). Every loader's and writer's numbers are
checked against the generator's arrays, corner by corner, so the times compare the same work.
Targets are printed PASS/MISS, never asserted: this is a measurement, not a test. A peer that
cannot run here is printed as skipped, with the reason. Peers and set-up: bench/README.md.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import logging
import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

import _calls as calls
from _kaitai import Unavailable
from _common import (Table, Target, mib, peak_rss, print_columns, seconds, timed)


# -- modelgram: the functions to adapt as the OBJ format lands ----------------------------------

def _modelgram_arrays(doc) -> dict[str, np.ndarray]:
    """The arrays every peer is asked for, from modelgram's document: positions (V, 3),
    texcoords (T, 2), normals (N, 3), faces (F, 3, 3) of 0-based (v, vt, vn) indices per
    corner. view("faces") gives (corners per face, (corners, 3) indices), as the format in
    progress does; a structured array (fields v, vt, vn) is taken too."""
    faces = doc.view("faces")
    if isinstance(faces, tuple):     # (corners per face, (corners, 3) 0-based v/vt/vn, -1 absent)
        sizes, faces = faces
        if len(sizes) and not (np.asarray(sizes) == 3).all():
            raise ValueError("faces of other than 3 corners: the bench's files are triangles")
    elif getattr(faces, "dtype", None) is not None and faces.dtype.names:   # fields v, vt, vn
        faces = np.stack([faces[n] for n in faces.dtype.names[:3]], axis=-1)
    return {"positions": np.asarray(doc.view("positions")),
            "texcoords": np.asarray(doc.view("texcoords")),
            "normals": np.asarray(doc.view("normals")),
            "faces": np.asarray(faces).reshape(-1, 3, 3)}


def _modelgram_built(path: Path):
    """The document the writer is timed on: read, with meta cleared of what came from the
    source (the path, the layout found on parse), so that the writer builds the file from the
    data rather than echo the source."""
    import modelgram
    doc = modelgram.read(path)
    doc.meta.clear()
    return doc


def _modelgram_write(doc, path: Path) -> None:
    # TO FILL when modelgram writes OBJ: this is the call that is timed (modelgram.write
    # writes atomically: a temporary file, fsync, rename; the fsync is in its time).
    import modelgram
    modelgram.write(doc, path)


# -- the files ----------------------------------------------------------------------------------

ROOT = Path(__file__).resolve().parents[1]
CACHE = ROOT / "build" / "bench" / "obj"
SEED = 5
GENERATOR = 2          # bump when the generator changes: the cached files' names carry it
SIZES = (100_000, 1_000_000)
QUICK = 20_000
WARM_UP = 200          # the tiny file every loader reads once before it is measured


@dataclass
class Mesh:
    """What a file holds: three streams and the corners' (v, vt, vn) indices, 0-based."""
    positions: np.ndarray       # (V, 3) float64
    texcoords: np.ndarray       # (T, 2)
    normals: np.ndarray         # (N, 3)
    faces: np.ndarray           # (F, 3, 3) int64

    def corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        f = self.faces.reshape(-1, 3)
        return self.positions[f[:, 0]], self.texcoords[f[:, 1]], self.normals[f[:, 2]]


def torus(triangles: int, seed: int = SEED) -> Mesh:
    """A torus of R x C quads (2RC triangles: `triangles` when it has a divisor between R/2 and
    R for C = 2R, about as many otherwise; C >= 2R), its radius displaced
    by up to 1%, normals jittered. Texcoords are an (R+1) x (C+1) grid (a seam at each wrap, so
    vt != v); normals are per vertex but written in a shuffled order (so vn != v)."""
    quads = max(9, triangles // 2)
    near = max(3, round((quads / 2) ** 0.5))         # the rows for C = 2R
    rows = next((r for r in range(near, max(3, near // 2) - 1, -1) if quads % r == 0), near)
    cols = max(3, round(quads / rows))               # exact when a divisor is near enough
    rng = np.random.default_rng(seed)
    phi = 2 * np.pi * np.arange(rows)[:, None] / rows          # around the tube
    theta = 2 * np.pi * np.arange(cols)[None, :] / cols        # around the hole
    ones = np.ones((rows, cols))
    out = np.stack([np.cos(phi) * np.cos(theta), np.cos(phi) * np.sin(theta), np.sin(phi) * ones],
                   -1).reshape(-1, 3)
    centre = np.stack([np.cos(theta) * ones, np.sin(theta) * ones, 0 * ones], -1).reshape(-1, 3)
    positions = centre + out * (0.35 * (1 + rng.uniform(-0.01, 0.01, (rows * cols, 1))))
    normals = out + rng.normal(0, 0.02, out.shape)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    order = rng.permutation(rows * cols)                       # normal k is vertex order[k]'s
    where = np.empty_like(order)
    where[order] = np.arange(rows * cols)
    s, t = np.meshgrid(np.arange(cols + 1) / cols, np.arange(rows + 1) / rows)
    texcoords = np.stack([s, t], -1).reshape(-1, 2)

    i, j = (a.ravel() for a in np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij"))
    quad = [(i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j)]
    v = np.stack([(a % rows) * cols + b % cols for a, b in quad], 1)
    vt = np.stack([a * (cols + 1) + b for a, b in quad], 1)
    split = [[0, 1, 2], [0, 2, 3]]
    fv, fvt = v[:, split].reshape(-1, 3), vt[:, split].reshape(-1, 3)
    return Mesh(positions, texcoords, normals[order], np.stack([fv, fvt, where[fv]], -1))


def obj_text(mesh: Mesh, header: str = "") -> bytes:
    """The OBJ file: one %-format per block (no per-line Python)."""
    p, t, n = mesh.positions, mesh.texcoords, mesh.normals
    return "".join([
        header, "o torus\n",
        ("v %.6f %.6f %.6f\n" * len(p)) % tuple(p.ravel().tolist()),
        ("vt %.6f %.6f\n" * len(t)) % tuple(t.ravel().tolist()),
        ("vn %.6f %.6f %.6f\n" * len(n)) % tuple(n.ravel().tolist()),
        "s 1\n",
        ("f %d/%d/%d %d/%d/%d %d/%d/%d\n" * len(mesh.faces)) % tuple((mesh.faces + 1).ravel().tolist()),
    ]).encode("ascii")


def cached_obj(triangles: int, seed: int = SEED) -> tuple[Path, Mesh, str]:
    """The file (generated unless cached), the generator's arrays, how it was obtained."""
    start = time.perf_counter()
    mesh = torus(triangles, seed)
    path = CACHE / f"torus-{len(mesh.faces)}-seed{seed}-gen{GENERATOR}.obj"
    if path.is_file():
        return path, mesh, "cached"
    data = obj_text(mesh, f"# modelgram bench/obj.py: torus, {len(mesh.faces)} triangles, "
                          f"seed {seed}, generator {GENERATOR}\n")
    CACHE.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
    return path, mesh, f"generated in {seconds(time.perf_counter() - start)}"


# -- the loaders --------------------------------------------------------------------------------
# Each peer's `load(path)` is what is timed and returns its arrays; `corners(arrays)` (not
# timed) expands them to positions, texcoords and normals per triangle corner, in file order,
# for the check against the generator.

@dataclass
class Peer:
    key: str
    label: str
    load: Callable[[Path], dict]
    corners: Callable[[dict], tuple]
    note: str = ""
    extra_check: Callable[[dict, Mesh], list[str]] | None = None   # problems found, if any


def triplet_corners(a: dict) -> tuple:
    return Mesh(a["positions"], a["texcoords"], a["normals"], a["faces"]).corners()


def modelgram_peer() -> Peer:
    from modelgram.runtime import registry
    from modelgram.runtime.errors import FormatNotFound
    try:
        spec = registry.get("obj")
    except FormatNotFound:
        raise Unavailable("modelgram has no OBJ format yet (registry.get('obj') fails)") from None
    except Exception as e:      # another format's module, half-written, breaks the registry
        raise Unavailable(f"modelgram's registry does not load ({type(e).__name__}: {e})") from None
    if not spec.can_read:
        raise Unavailable("modelgram's OBJ format cannot read yet")
    import modelgram

    def load(path):
        return _modelgram_arrays(modelgram.read(path))
    return Peer("modelgram", "modelgram", load, triplet_corners,
                "modelgram.read + views positions, texcoords, normals, faces")


# bare numpy: lines classified by their first two bytes; each run of lines of one kind is
# sliced out of the bytes, the keywords' letters and '/' blanked in one bytes.translate (no
# number here holds them: no nan, no inf), then np.fromstring.
KINDS = {b"v ": ("positions", 3, np.float64), b"vt": ("texcoords", 2, np.float64),
         b"vn": ("normals", 3, np.float64), b"f ": ("faces", 9, np.int64)}
BLANK = bytes.maketrans(b"vtnf/", b"     ")


def bare_numpy(path: Path) -> dict:
    data = Path(path).read_bytes()
    d = np.frombuffer(data, np.uint8)
    starts = np.flatnonzero(d[:-1] == 10) + 1
    starts = np.concatenate([[0], starts]).astype(np.int64)
    second = d[np.minimum(starts + 1, len(d) - 1)].astype(np.uint16)
    kind = d[starts].astype(np.uint16) << 8 | np.where(second == 9, 32, second)  # 'v\t' = 'v '
    runs = np.concatenate([[0], np.flatnonzero(kind[1:] != kind[:-1]) + 1])
    ends = np.append(starts[runs[1:]], len(data))
    pieces: dict[bytes, list[bytes]] = {k: [] for k in KINDS}
    for r, end in zip(runs.tolist(), ends.tolist()):
        k = int(kind[r]).to_bytes(2, "big")
        if k in pieces:
            pieces[k].append(data[starts[r]:end])
    out = {}
    for k, (name, width, dtype) in KINDS.items():
        text = b"".join(pieces[k]).translate(BLANK)
        out[name] = np.fromstring(text, dtype=dtype, sep=" ").reshape(-1, width)
    out["faces"] = out["faces"].reshape(-1, 3, 3) - 1     # only full v/vt/vn triangles, >= 1
    return out


def numpy_peer() -> Peer:
    return Peer("numpy", "bare numpy", bare_numpy, triplet_corners,
                "read_bytes, lines sorted by keyword with numpy, bytes.translate, np.fromstring per block "
                "(float64 / int64); this file's shape only (v/vt/vn triangles, positive indices)")


def tinyobj_parse(path: Path):
    import tinyobjloader
    reader = tinyobjloader.ObjReader()
    if not reader.ParseFromFile(str(path)):
        raise RuntimeError(f"tinyobjloader: {reader.Error()}")
    return reader


def tinyobj_lists(path: Path) -> dict:
    """The path a numpy-2 user has: the list accessors, through np.asarray."""
    reader = tinyobj_parse(path)
    attrib = reader.GetAttrib()
    mesh = reader.GetShapes()[0].mesh
    return {"positions": np.asarray(attrib.vertices).reshape(-1, 3),
            "texcoords": np.asarray(attrib.texcoords).reshape(-1, 2),
            "normals": np.asarray(attrib.normals).reshape(-1, 3),
            "faces": np.stack([np.asarray(mesh.vertex_indices()),
                               np.asarray(mesh.texcoord_indices()),
                               np.asarray(mesh.normal_indices())], -1).reshape(-1, 3, 3),
            "reader": reader}


def tinyobj_numpy(path: Path) -> dict:
    """The numpy accessors (tinyobjloader#401: wrong under numpy 2)."""
    reader = tinyobj_parse(path)
    attrib = reader.GetAttrib()
    i = reader.GetShapes()[0].mesh.numpy_indices().reshape(-1, 3, 3)    # (v, vn, vt) per corner
    return {"positions": attrib.numpy_vertices().reshape(-1, 3),
            "texcoords": attrib.numpy_texcoords().reshape(-1, 2),
            "normals": attrib.numpy_normals().reshape(-1, 3),
            "faces": i[..., [0, 2, 1]].astype(np.int64), "indices": i, "reader": reader}


def tinyobj_accessors_vs_lists(a: dict, mesh: Mesh) -> list[str]:
    """How the numpy accessors differ from the list accessors of the same parse, if they do."""
    attrib, m = a["reader"].GetAttrib(), a["reader"].GetShapes()[0].mesh
    lists = {"numpy_vertices()": np.asarray(attrib.vertices),
             "numpy_texcoords()": np.asarray(attrib.texcoords),
             "numpy_normals()": np.asarray(attrib.normals),
             "numpy_indices()": np.stack([np.asarray(m.vertex_indices()),
                                          np.asarray(m.normal_indices()),
                                          np.asarray(m.texcoord_indices())], -1).ravel()}
    got = {"numpy_vertices()": a["positions"].ravel(), "numpy_texcoords()": a["texcoords"].ravel(),
           "numpy_normals()": a["normals"].ravel(), "numpy_indices()": a["indices"].ravel()}
    found = []
    for name, want in lists.items():
        g = got[name]
        if g.shape == want.shape and np.array_equal(g, want):
            continue
        if g.shape != want.shape:
            how = f"shape {g.shape}, the list's {want.shape}"
        elif g.size and (g == g.flat[0]).all():
            how = (f"every element is the first one ({g.flat[0]:g})" if g.flat[0] == want[0]
                   else f"every element is {g.flat[0]:g}")
        else:
            how = f"{np.count_nonzero(g != want):,} of {g.size:,} elements differ"
        found.append(f"{name} against the lists: {how}")
    return found


def tinyobj_peers() -> list[Peer]:
    try:
        import tinyobjloader  # noqa: F401
    except ImportError:
        raise Unavailable("the PyPI package tinyobjloader (2.0.0rc13) is not installed") from None
    version = importlib.metadata.version("tinyobjloader")
    return [Peer("tinyobj", f"tinyobjloader {version}, lists", tinyobj_lists, triplet_corners,
                 "ObjReader().ParseFromFile, then attrib.vertices / texcoords / normals and "
                 "mesh.vertex_indices() / texcoord_indices() / normal_indices(), np.asarray "
                 "(float64: this build's real_t is double)"),
            Peer("tinyobj-numpy", f"tinyobjloader {version}, numpy accessors", tinyobj_numpy,
                 triplet_corners, "attrib.numpy_vertices() etc. and mesh.numpy_indices(): "
                 "the fast path, wrong under numpy 2 (tinyobjloader#401); not a target",
                 extra_check=tinyobj_accessors_vs_lists)]


def trimesh_load(path: Path) -> dict:
    import trimesh
    mesh = trimesh.load(str(path), process=False)
    return {"positions": mesh.vertices, "texcoords": mesh.visual.uv, "normals": mesh.vertex_normals,
            "faces": mesh.faces, "mesh": mesh}


def split_corners(a: dict) -> tuple:
    """One vertex per corner combination (trimesh, assimp): every stream indexed by faces."""
    f = np.asarray(a["faces"]).ravel()
    return a["positions"][f], a["texcoords"][f], a["normals"][f]


def trimesh_peer() -> Peer:
    try:
        import trimesh
    except ImportError:
        raise Unavailable("the PyPI package trimesh is not installed") from None
    logging.getLogger("trimesh").setLevel(logging.ERROR)
    return Peer("trimesh", f"trimesh {trimesh.__version__}", trimesh_load, split_corners,
                "trimesh.load(path, process=False): a Trimesh whose vertices are the distinct "
                "(v, vt) pairs, with uv and vertex_normals per vertex (float64); "
                "force='mesh' is not used: with one geometry load returns the Trimesh anyway, "
                "and force='mesh' goes through Scene.to_mesh, which copies the material and "
                "needs Pillow")


def pywavefront_load(path: Path) -> dict:
    import pywavefront
    scene = pywavefront.Wavefront(str(path), collect_faces=True, create_materials=True)
    (material,) = scene.materials.values()
    assert material.vertex_format == "T2F_N3F_V3F", material.vertex_format
    return {"positions": np.asarray(scene.vertices),
            "texcoords": np.asarray(scene.parser.tex_coords),
            "normals": np.asarray(scene.parser.normals),
            "faces": np.asarray(scene.mesh_list[0].faces),
            "interleaved": np.asarray(material.vertices).reshape(-1, 8)}


def pywavefront_corners(a: dict) -> tuple:
    c = a["interleaved"]
    return c[:, 5:8], c[:, 0:2], c[:, 2:5]


def pywavefront_peer() -> Peer:
    try:
        import pywavefront  # noqa: F401
    except ImportError:
        raise Unavailable("the PyPI package PyWavefront is not installed") from None
    logging.getLogger("pywavefront").setLevel(logging.ERROR)

    def positions_by_face(a: dict, mesh: Mesh) -> list[str]:
        f = a["faces"]
        if f.shape != mesh.faces[..., 0].shape or not np.array_equal(f, mesh.faces[..., 0]):
            return ["mesh.faces are not the file's position indices"]
        return []
    return Peer("pywavefront", f"PyWavefront {importlib.metadata.version('PyWavefront')}",
                pywavefront_load, pywavefront_corners,
                "Wavefront(path, collect_faces=True, create_materials=True): vertices, "
                "parser.tex_coords / normals, mesh.faces (position indices only: it keeps no vt "
                "or vn indices) and the material's interleaved T2F_N3F_V3F corners, np.asarray",
                extra_check=positions_by_face)


AI_FACE = np.dtype([("count", "<u4"), ("pad", "<u4"), ("indices", "<u8")])   # struct aiFace


def assimp_streams(path: Path) -> dict:
    """aiImportFile without post-processing; the per-corner streams copied out through cffi.
    The OBJ importer gives one vertex per corner, in face order, so the faces are 0..3F-1
    (checked, not timed, in assimp_faces_check)."""
    from impasse.structs import ffi
    import impasse
    scene = impasse.load(str(path), processing=0)
    (m,) = scene.meshes
    s = m.struct
    n = s.mNumVertices

    def floats(ptr, width):
        return np.frombuffer(ffi.buffer(ptr, 12 * n), np.float32).reshape(n, 3)[:, :width].copy()
    return {"positions": floats(s.mVertices, 3), "texcoords": floats(s.mTextureCoords[0], 2),
            "normals": floats(s.mNormals, 3),
            "faces": np.arange(3 * s.mNumFaces, dtype=np.int64).reshape(-1, 3),
            "scene": scene}


def assimp_accessor(path: Path) -> dict:
    """The same, with the faces through impasse's own accessor (one Python object a face)."""
    a = assimp_streams(path)
    a["faces"] = np.asarray(a["scene"].meshes[0].faces)
    return a


def assimp_peers() -> list[Peer]:
    from _common import load_assimp
    load_assimp()
    from impasse.structs import ffi
    label = f"assimp (impasse {importlib.metadata.version('impasse')})"

    def faces_check(a: dict, mesh: Mesh) -> list[str]:
        """The faces the streams row assumes, against assimp's own, at up to 2000 faces."""
        s = a["scene"].meshes[0].struct
        count = s.mNumFaces
        raw = np.frombuffer(ffi.buffer(s.mFaces, AI_FACE.itemsize * count), AI_FACE)
        if (raw["count"] != 3).any():
            return ["assimp has faces of other than 3 corners"]
        rng = np.random.default_rng(0)
        for k in np.unique(np.concatenate([[0, count - 1], rng.integers(0, count, 2000)])).tolist():
            got = list(ffi.cast("unsigned int *", int(raw["indices"][k]))[0:3])
            if got != [3 * k, 3 * k + 1, 3 * k + 2]:
                return [f"assimp's face {k} is {got}, not 3k..3k+2"]
        return []
    return [Peer("assimp", f"{label}, streams", assimp_streams, split_corners,
                 "impasse.load(path, processing=0): one vertex per corner (float32), copied out "
                 "through cffi; faces 0..3F-1 (checked against assimp's at 2000 faces)",
                 extra_check=faces_check),
            Peer("assimp-faces", f"{label}, + mesh.faces", assimp_accessor, split_corners,
                 "the same, with the faces through impasse's mesh.faces accessor")]


def all_peers() -> list[Peer | tuple[str, Unavailable]]:
    found = []
    for key, make in [("modelgram", modelgram_peer), ("numpy", numpy_peer),
                      ("tinyobj", tinyobj_peers), ("trimesh", trimesh_peer),
                      ("pywavefront", pywavefront_peer), ("assimp", assimp_peers)]:
        try:
            made = make()
        except Unavailable as e:
            found.append((key, e))
            continue
        found.extend(made if isinstance(made, list) else [made])
    return found


def check(peer: Peer, arrays: dict, mesh: Mesh, truth: tuple, tolerance: float) -> str:
    """'ok' or what is wrong: the corners against the generator's, then the peer's own check."""
    try:
        got = peer.corners(arrays)
    except Exception as e:      # wrong shapes or indices out of range: the data is wrong
        return f"DIFFER: cannot expand to corners ({type(e).__name__}: {e})"
    problems = []
    for name, g, t in zip(("positions", "texcoords", "normals"), got, truth):
        g = np.asarray(g)
        if g.shape != t.shape:
            problems.append(f"{name} by corner: shape {g.shape}, expected {t.shape}")
            continue
        diff = float(np.abs(g.astype(np.float64) - t).max())
        if not diff <= tolerance:
            problems.append(f"{name} by corner differ by up to {diff:.3g}")
    if peer.extra_check:
        problems += peer.extra_check(arrays, mesh)
    return "ok" if not problems else "DIFFER: " + "; ".join(problems)


# -- memory: one loader in a fresh process ------------------------------------------------------

def memory_child(key: str, path: Path, warm: Path) -> int:
    """Print {"peak": bytes} for one load of `path` by peer `key`, after a load of `warm`
    (so its imports and caches are not counted)."""
    peer = next(p for p in all_peers() if isinstance(p, Peer) and p.key == key)
    peer.load(warm)
    peak, result = peak_rss(peer.load, path)
    print(json.dumps({"peak": peak, "kept": sum(
        v.nbytes for v in result.values() if isinstance(v, np.ndarray))}))
    return 0


def memory_of(key: str, path: Path, warm: Path) -> dict | str:
    proc = subprocess.run([sys.executable, __file__, "--memory-child", key, str(path), str(warm)],
                          capture_output=True, text=True)
    if proc.returncode:
        return f"failed: {(proc.stderr.strip().splitlines() or ['?'])[-1]}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


# -- writers ------------------------------------------------------------------------------------

def trimesh_exportable(mesh):
    """Without Pillow, the material trimesh gives a mesh loaded without an MTL holds a
    placeholder that raises when hashed, and export_obj then drops the texcoords silently
    (it catches the error): give it a plain material, as a user without Pillow would."""
    try:
        import PIL  # noqa: F401
    except ImportError:
        from trimesh.visual.material import SimpleMaterial
        mesh.visual.material = SimpleMaterial(image=None)
    return mesh


def trimesh_export(mesh, path: Path) -> None:
    from trimesh.exchange.obj import export_obj
    text = export_obj(mesh, include_normals=True, include_color=False, include_texture=True,
                      write_texture=False, digits=6)
    with open(path, "w") as f:
        f.write(text)


def numpy_write(mesh: Mesh, path: Path) -> None:
    with open(path, "wb") as f:
        f.write(obj_text(mesh))


# -- the run ------------------------------------------------------------------------------------

VS_TRIMESH = Target("trimesh / modelgram", at_least=5)
VS_TINYOBJ = Target("modelgram / tinyobjloader lists", at_most=1)
VS_EXPORT = Target("trimesh export / modelgram write", at_least=3)
MEMORY = Target("modelgram peak / file", at_most=4)


def run_file(triangles: int, peers: list, args) -> tuple[Table, list[str]]:
    path, mesh, how = cached_obj(triangles)
    size = path.stat().st_size
    warm, _, _ = cached_obj(WARM_UP)
    truth = mesh.corners()
    print(f"== {len(mesh.faces):,} triangles: {path.relative_to(ROOT)} ({size / 1e6:.1f} MB, "
          f"{len(mesh.positions):,} v, {len(mesh.texcoords):,} vt, {len(mesh.normals):,} vn; "
          f"{how})")
    runnable = [p for p in peers if isinstance(p, Peer)]
    times, runs, verdicts, kept = {}, {}, {}, {}
    for peer in runnable:
        try:
            peer.load(warm)                     # imports, caches
            t, n, arrays = timed(args.repeats, args.budget, peer.load, path)
        except Exception as e:
            if peer.key != "modelgram":
                raise
            # the OBJ format is being written: a failure there must not hide the peers
            verdicts[peer.key] = f"failed: {type(e).__name__}: {e}"
            continue
        times[peer.key], runs[peer.key] = t, n
        verdicts[peer.key] = check(peer, arrays, mesh, truth, args.tolerance)
        if peer.key == "trimesh":
            kept[peer.key] = arrays             # its mesh, for its exporter
        del arrays

    # writers, each checked by reading its file back with the bare numpy parser
    out = CACHE / "out"
    out.mkdir(parents=True, exist_ok=True)
    writes: dict[str, tuple] = {}
    if "modelgram" in times:
        try:
            doc = _modelgram_built(path)
            t, n, _ = timed(args.repeats, args.budget, _modelgram_write, doc, out / "modelgram.obj")
            writes["modelgram"] = (t, n, out / "modelgram.obj")
        except Exception as e:
            writes["modelgram"] = f"failed: {type(e).__name__}: {e}"
    if "trimesh" in kept:
        t, n, _ = timed(args.repeats, args.budget, trimesh_export,
                        trimesh_exportable(kept["trimesh"]["mesh"]), out / "trimesh.obj")
        writes["trimesh"] = (t, n, out / "trimesh.obj")
    t, n, _ = timed(args.repeats, args.budget, numpy_write, mesh, out / "numpy.obj")
    writes["numpy"] = (t, n, out / "numpy.obj")
    kept.clear()
    write_checks = {}
    for key, w in writes.items():
        if isinstance(w, str):
            continue
        try:
            back = bare_numpy(w[2])
            write_checks[key] = check(numpy_peer(), back, mesh, truth, args.tolerance)
        except Exception as e:
            write_checks[key] = f"cannot read back with bare numpy: {type(e).__name__}: {e}"

    memory = {}
    if not args.no_memory:
        for peer in runnable:
            if peer.key in times:
                memory[peer.key] = memory_of(peer.key, path, warm)

    # the table
    ours, base = times.get("modelgram"), times.get("numpy")
    rows, details = [], []
    for peer in peers:
        if not isinstance(peer, Peer):
            key, why = peer
            rows.append((key, "load", "skipped", "", "", "", "", str(why)))
            continue
        if peer.key not in times:
            rows.append((peer.label, "load", "failed", "", "", "", "", verdicts[peer.key]))
            continue
        t = times[peer.key]
        m = memory.get(peer.key)
        peak = m["peak"] if isinstance(m, dict) else None
        verdict = verdicts[peer.key]
        if len(verdict) > 60:                   # the details go below the table
            details.append(f"{peer.label}: {verdict}")
            verdict = verdict.split(":")[0] + ", see below"
        rows.append((peer.label, "load", seconds(t) + ("" if runs[peer.key] > 1 else " (1 run)"),
                     f"{t / ours:.2f}x" if ours else "-", f"{t / base:.2f}x" if base else "-",
                     mib(peak) if peak is not None else (m or "-"),
                     f"{peak / size:.2f}x" if peak is not None else "-", verdict))
    for key, label in [("modelgram", "modelgram"), ("trimesh", "trimesh export_obj"),
                       ("numpy", "bare numpy %-format")]:
        w = writes.get(key)
        if w is None:
            continue
        if isinstance(w, str):
            rows.append((label, "write", "failed", "", "", "", "", w))
            continue
        ratio = writes.get("modelgram")
        ratio = f"{w[0] / ratio[0]:.2f}x" if isinstance(ratio, tuple) else "-"
        rows.append((label, "write", seconds(w[0]) + ("" if w[1] > 1 else " (1 run)"), ratio,
                     f"{w[0] / writes['numpy'][0]:.2f}x", "", "",
                     f"{write_checks[key]} ({w[2].stat().st_size / 1e6:.1f} MB)"))
    print_columns(("tool", "", "seconds", "/ modelgram", "/ bare numpy", "peak RSS", "/ file",
                   "check against the generator"), rows, right={2, 3, 4, 5, 6})
    for line in details:
        print("  " + line)

    # the targets
    table = Table()
    case = f"{len(mesh.faces):,} triangles"
    missing = next((str(p[1]) for p in peers if isinstance(p, tuple) and p[0] == "modelgram"),
                   "" if ours else verdicts.get("modelgram", ""))
    for target, peer_key in [(VS_TRIMESH, "trimesh"), (VS_TINYOBJ, "tinyobj")]:
        if ours and peer_key in times:
            ratio = times[peer_key] / ours if target is VS_TRIMESH else ours / times[peer_key]
            table.add(case, f"load vs {peer_key}", seconds(ours), target, ratio)
        else:
            table.add(case, f"load vs {peer_key}", "-", target,
                      note=missing if not ours else f"{peer_key} did not run")
    w_ours, w_them = writes.get("modelgram"), writes.get("trimesh")
    if isinstance(w_ours, tuple) and isinstance(w_them, tuple):
        table.add(case, "write vs trimesh", seconds(w_ours[0]), VS_EXPORT, w_them[0] / w_ours[0])
    else:
        table.add(case, "write vs trimesh", "-", VS_EXPORT,
                  note=w_ours if isinstance(w_ours, str) else missing or "trimesh did not run")
    m = memory.get("modelgram")
    if isinstance(m, dict):
        table.add(case, "peak memory", mib(m["peak"]), MEMORY, m["peak"] / size)
    else:
        table.add(case, "peak memory", "-", MEMORY,
                  note=m or missing or "not measured (--no-memory)")
    notes = [f"{p.label}: {p.note}" for p in runnable if p.key in times and p.note]
    return table, notes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help=f"smoke run: {QUICK:,} triangles, 2 runs")
    ap.add_argument("--triangles", type=int, action="append",
                    help=f"triangles of a file (repeatable; default {', '.join(map(str, SIZES))})")
    ap.add_argument("--repeats", type=int, help="runs per timing at most (default 3, quick 2)")
    ap.add_argument("--budget", type=float, default=10.0,
                    help="seconds after which a timing stops repeating (default %(default)s)")
    ap.add_argument("--no-memory", action="store_true", help="skip the memory subprocesses")
    ap.add_argument("--no-calls", action="store_true",
                    help="skip the user-call rows (read, load, save, convert, validate)")
    ap.add_argument("--tolerance", type=float, default=1e-6,
                    help="max |difference| from the generator's arrays (default %(default)s: "
                         "%%.6f rounding plus float32)")
    ap.add_argument("--memory-child", nargs=3, metavar=("PEER", "PATH", "WARM"),
                    help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.memory_child:
        key, path, warm = args.memory_child
        return memory_child(key, Path(path), Path(warm))
    args.repeats = args.repeats or (2 if args.quick else 3)
    sizes = args.triangles or ([QUICK] if args.quick else list(SIZES))

    peers = all_peers()
    print(f"obj benchmark{' (quick)' if args.quick else ''}: python {platform.python_version()}, "
          f"numpy {np.__version__}, {os.cpu_count()} cpus")
    print(f"  every loader in this process, one after another, from the file (page-cached); a time "
          f"is the best of up to {args.repeats} runs, each after a gc.collect(), fewer once "
          f"{args.budget:g} s are spent; peak RSS: one load in a fresh process each, above its "
          f"resident set before the load (imports and a warm-up load excluded)\n")
    tables, notes = [], []
    for n in sizes:
        table, file_notes = run_file(n, peers, args)
        tables.append(table)
        notes += [x for x in file_notes if x not in notes]
        print()
    merged = Table()
    for t in tables:
        merged.rows += t.rows
    merged.print()
    print()
    for note in notes:
        print(note)
    if not args.no_calls:
        measure_calls([cached_obj(n)[0] for n in sizes] + [LARGEST_CORPUS_FILE], args)
    return 0


LARGEST_CORPUS_FILE = calls.corpus_file("obj", "assimp", "spider.obj")


def measure_calls(files: list[Path], args) -> list:
    """modelgram's read, load, save, convert and validate of each file against trimesh,
    tinyobjloader and assimp; the targets are issue 13's."""
    exported = {}

    def tinyobj(path, scratch):
        calls.needs("tinyobjloader")
        return tinyobj_lists(path)

    def trimesh_save(path, scratch):
        if path not in exported:        # one mesh: what trimesh's OBJ exporter takes
            exported[path] = trimesh_exportable(
                calls.needs("trimesh").load(str(path), process=False, force="mesh"))
        trimesh_export(exported[path], scratch / "trimesh.obj")

    peers = {"load": [calls.trimesh_load(), calls.Peer("tinyobjloader (lists)", tinyobj),
                      calls.assimp_load()],
             "save": [calls.Peer("trimesh export", trimesh_save)]}
    targets = {"load": [(Target("trimesh / modelgram", at_least=5), "trimesh.load"),
                        (Target("modelgram / tinyobjloader", at_most=1), "tinyobjloader (lists)")],
               "save": [(Target("trimesh / modelgram", at_least=3), "trimesh export")]}
    memory = {} if args.no_memory else {"trimesh.load": "trimesh", "assimp (impasse)": "assimp"}
    aimed = [f for f in files if f.name.startswith("torus-1000000-")]    # issue 13's: 1M
    return calls.section("obj", files, targeted=aimed, convert_to="md5mesh", peers=peers,
                         targets=targets,
                         memory=memory, repeats=args.repeats, budget=args.budget)


if __name__ == "__main__":
    sys.exit(main())
