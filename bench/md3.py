"""md3 benchmark: modelgram against a bare numpy decoder and assimp.

    python bench/md3.py            # full run (about ten seconds)
    python bench/md3.py --quick    # smoke run: fewer repeats, every peer

One md3 at the Quake III format limits (one surface of 4096 vertices x 1024 frames, 8192
triangles, about 34 MB; random but valid, fixed seed) is built with modelgram in a temporary
folder. Every peer runs in this process, one after another, from the same bytes in memory; a
time is the best of several repeats. Targets are printed PASS/MISS, never asserted: this is a
measurement, not a test. A peer that cannot run here is printed as skipped, with the reason.
Peers: see bench/README.md. The helpers shared by the benchmarks are in bench/_common.py.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import io
import os
import platform
import sys
import tempfile
from pathlib import Path

import numpy as np

from modelgram.runtime import registry
from modelgram.runtime.binary import dtype_of
from modelgram.runtime.document import Document
from modelgram.runtime.validate import validate
from modelgram.runtime.wording import counted
from modelgram.schemas.md3 import md3

from _kaitai import Unavailable
import _calls as calls
from _common import (Table, Target, attempt, best_of, distinct_triples, load_assimp,
                     decoded_memory_note, max_diff, peak_memory, print_report, seconds)

SPEC = registry.get("md3")
# qfiles.h MD3_MAX_VERTS, MD3_MAX_FRAMES, MD3_MAX_TRIANGLES (about 2 triangles a vertex, as
# in a closed mesh); far over the renderer's 1000 vertices and 2000 triangles a surface
NUM_VERTS, NUM_FRAMES, NUM_TRIS = 4096, 1024, 8192
SEED = 3

VS_NUMPY = Target("modelgram / numpy", at_most=2)
VS_ASSIMP = Target("modelgram / assimp", at_most=1)
MEMORY = Target("peak / decoded", at_most=3)

# assimp's LatLngNormalToVec3 (MD3FileData.h) steps by 3.141926 / 128, not pi / 128
ASSIMP_PI = 3.141926


# -- the model ----------------------------------------------------------------------------------

def make_md3(seed: int) -> bytes:
    """Random but valid: any packed xyz (the whole +-512 unit range), normals as q3data's
    NormalToLatLong writes them (zenith byte 0..128, any azimuth byte), three distinct
    corners per triangle, frame bounds and radius that enclose the frame's vertices."""
    rng = np.random.default_rng(seed)
    xyznormals = np.zeros((NUM_FRAMES, NUM_VERTS), dtype_of(md3.md3XyzNormal_t))
    xyznormals["xyz"] = rng.integers(-2**15, 2**15, (NUM_FRAMES, NUM_VERTS, 3))
    xyznormals["normal"] = (rng.integers(0, 129, (NUM_FRAMES, NUM_VERTS))
                            | rng.integers(0, 256, (NUM_FRAMES, NUM_VERTS)) << 8)

    positions = xyznormals["xyz"] * np.float32(md3.MD3_XYZ_SCALE)
    frames = np.zeros(NUM_FRAMES, dtype_of(md3.md3Frame_t))
    # bounds is vec3_t[2] (mins, maxs) in the file; the schema's Float32l[2][3] reads it as
    # 3 x 2, so write the same 24 bytes through that shape
    bounds = np.stack([positions.min(axis=1), positions.max(axis=1)], axis=1)
    frames["bounds"] = bounds.reshape(frames["bounds"].shape)
    frames["radius"] = np.sqrt(np.square(positions, dtype=np.float64).sum(-1).max(-1))
    frames["name"] = [b"frame%04d" % i for i in range(NUM_FRAMES)]

    triangles = np.zeros(NUM_TRIS, dtype_of(md3.md3Triangle_t))
    triangles["indexes"] = distinct_triples(rng, NUM_VERTS, NUM_TRIS)
    st = np.zeros(NUM_VERTS, dtype_of(md3.md3St_t))
    st["st"] = rng.random((NUM_VERTS, 2))
    shaders = np.zeros(1, dtype_of(md3.md3Shader_t))
    shaders["name"] = b"models/bench/skin.tga"

    return SPEC.build(Document("md3", {
        "name": b"models/bench/limits.md3".ljust(64, b"\0"), "flags": 0, "num_skins": 0,
        "frames": frames, "tags": np.zeros((NUM_FRAMES, 0), dtype_of(md3.md3Tag_t)),
        "surfaces": [{"ident": b"IDP3", "name": b"bench".ljust(64, b"\0"), "flags": 0,
                      "shaders": shaders, "triangles": triangles, "st": st,
                      "xyznormals": xyznormals}],
    }))


# -- the decoders -------------------------------------------------------------------------------

def modelgram_all(data: bytes):
    doc = SPEC.parse(data)
    return doc.view("positions", 0), doc.view("normals", 0)


def modelgram_parse(data: bytes):
    return SPEC.parse(data)


def modelgram_frame0(data: bytes):
    doc = SPEC.parse(data)
    return doc.view("positions", 0, 0), doc.view("normals", 0, 0)


def latlong_table(pi: float = np.pi) -> np.ndarray:
    """Every packed normal -> its unit vector (tr_surface.c: low byte zenith, high byte
    azimuth, steps of 2*pi/256), written here from FORMATS.md 2.5, not taken from modelgram."""
    code = np.arange(65536)
    azimuth, zenith = (code >> 8) * (pi / 128), (code & 0xFF) * (pi / 128)
    return np.stack([np.cos(azimuth) * np.sin(zenith), np.sin(azimuth) * np.sin(zenith),
                     np.cos(zenith)], axis=-1).astype(np.float32)


LATLONG = latlong_table()      # built once, like a decoder's constant table
XYZ_SCALE = np.float32(1 / 64)
XYZNORMAL = np.dtype([("xyz", "<i2", 3), ("normal", "<u2")])
CHUNK = 64                     # frames a take: its intp copy of the indices stays in cache


def numpy_positions(data: bytes) -> np.ndarray:
    return np.multiply(numpy_xyznormals(data)["xyz"], XYZ_SCALE, dtype=np.float32)


def numpy_normals(data: bytes) -> np.ndarray:
    """np.take converts its indices to intp first: a frame chunk at a time that copy is
    small and in cache, instead of 8 bytes for every vertex of every frame."""
    packed = numpy_xyznormals(data)["normal"]
    normals = np.empty(packed.shape + (3,), np.float32)
    for i in range(0, len(packed), CHUNK):
        np.take(LATLONG, packed[i:i + CHUNK], axis=0, out=normals[i:i + CHUNK], mode="clip")
    return normals


def numpy_all(data: bytes):
    """The practical limit: the same numbers with plain numpy, from the header's offsets."""
    return numpy_positions(data), numpy_normals(data)


def numpy_xyznormals(data: bytes) -> np.ndarray:
    """The first surface's (frames, verts) records, read in place (no copy)."""
    head = np.frombuffer(data, "<i4", 27)
    num_frames, ofs_surfaces = int(head[19]), int(head[25])
    surface = np.frombuffer(data, "<i4", 27, ofs_surfaces)
    num_verts, ofs_xyznormals = int(surface[20]), int(surface[25])
    return np.frombuffer(data, XYZNORMAL, num_frames * num_verts,
                         ofs_surfaces + ofs_xyznormals).reshape(num_frames, num_verts)


def assimp_frame0(impasse, ffi, data: bytes):
    scene = impasse.load(io.BytesIO(data), file_type="md3", processing=0)  # no post-processing
    mesh = scene.meshes[0].struct
    n = mesh.mNumVertices
    # assimp's arrays copied out through cffi: impasse's per-element sequences would time
    # Python, not assimp
    positions = np.frombuffer(ffi.buffer(mesh.mVertices, 12 * n), np.float32).reshape(n, 3)
    normals = np.frombuffer(ffi.buffer(mesh.mNormals, 12 * n), np.float32).reshape(n, 3)
    return positions.copy(), normals.copy()


# -- the run ------------------------------------------------------------------------------------

def run_assimp(data: bytes, repeats: int, frame0):
    """(seconds, peer label, note, checks) for frame 0."""
    impasse, ffi = load_assimp()
    try:
        t, (positions, normals) = best_of(repeats, assimp_frame0, impasse, ffi, data)
    except impasse.errors.AssimpError as e:
        raise Unavailable(f"assimp cannot read the file: {e}") from None
    note = ("assimp: aiImportFileFromMemory without post-processing; it decodes frame 0 only, "
            f"3 vertices a triangle ({len(positions)})")
    corners = SPEC.parse(data)["surfaces"][0]["triangles"]["indexes"].ravel()  # assimp's order
    packed = numpy_xyznormals(data)["normal"][0][corners]
    checks = [
        ("assimp frame 0 positions by triangle corner", max_diff(positions, frame0[0][corners]),
         1e-6),
        # assimp's pi is off by 3.3e-4, so its angles run up to 6.7e-4 rad ahead of ours
        ("assimp frame 0 normals", max_diff(normals, frame0[1][corners]), 1e-3),
        (f"assimp frame 0 normals against the decode with its pi {ASSIMP_PI}",
         max_diff(normals, latlong_table(ASSIMP_PI)[packed]), 1e-6),
    ]
    return t, f"assimp (impasse {importlib.metadata.version('impasse')})", note, checks


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: fewer repeats")
    ap.add_argument("--repeats", type=int, help="repeats per timing (default 20, quick 3)")
    ap.add_argument("--no-calls", action="store_true",
                    help="skip the user-call rows (read, load, save, convert, validate)")
    args = ap.parse_args(argv)
    repeats = args.repeats or (3 if args.quick else 20)

    with tempfile.TemporaryDirectory(prefix="md3-bench-") as tmp:
        path = Path(tmp) / "limits.md3"
        path.write_bytes(make_md3(SEED))
        data = path.read_bytes()
        report = validate(data, format="md3", profile="format")
        engine = validate(data, format="md3", profile="strict")
        print(f"md3 benchmark{' (quick)' if args.quick else ''}: 1 surface, {NUM_VERTS} vertices, "
              f"{NUM_TRIS} triangles, {NUM_FRAMES} frames, seed {SEED}: {len(data):,} bytes "
              f"written to {path}")
        print(f"  modelgram validate (format limits): {'ok' if report.ok else 'FAILED'}, "
              f"{counted(len(report.findings), 'finding')}; over the renderer's limits on purpose "
              f"(strict: {', '.join(sorted(set(engine.codes())))})")
        if not report.ok:
            print(report.to_text())
            return 1
        print(f"  python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cpus; "
              f"every peer in this process, one after another, from the bytes in memory")
        print(f"  a time is the best of {repeats} repeats, each after a gc.collect()\n")

        # memory first, before anything else has run
        modelgram_all(data)                                 # warm up imports and caches
        peak, (positions, normals) = peak_memory(modelgram_all, data)
        decoded = positions.nbytes + normals.nbytes
        numpy_peak, _ = peak_memory(numpy_all, data)
        modelgram_all(data)     # untimed: the first call after tracemalloc runs a few times slower
        t_all, _ = best_of(repeats, modelgram_all, data)
        t_np, bare = best_of(repeats, numpy_all, data)
        checks = [("bare numpy positions", max_diff(bare[0], positions), 1e-6),
                  ("bare numpy normals", max_diff(bare[1], normals), 1e-6)]
        del bare

        # where the time goes: the parse, then each view on a parsed document
        doc = SPEC.parse(data)
        t_parse, _ = best_of(repeats, modelgram_parse, data)
        t_pos, _ = best_of(repeats, doc.view, "positions", 0)
        t_nrm, _ = best_of(repeats, doc.view, "normals", 0)
        t_np_pos, _ = best_of(repeats, numpy_positions, data)
        t_np_nrm, _ = best_of(repeats, numpy_normals, data)
        del doc

        t_f0, frame0 = best_of(repeats, modelgram_frame0, data)
        checks.append(("modelgram frame 0 against all frames",
                       max(max_diff(f, a[0]) for f, a in zip(frame0, (positions, normals))), 0))
        assimp = attempt(run_assimp, data, repeats, frame0)
        if not args.no_calls:
            bare = calls.Peer("bare numpy decode", lambda p, _: numpy_all(p.read_bytes()))
            calls.section("md3", [path, calls.corpus_file("md3", "unvanquished", "lgun",
                                                          "tplgun.md3")],
                          targeted=[path], convert_to="obj", peers={"load": [bare, calls.assimp_load()]},
                          targets={"load": [(VS_NUMPY, "bare numpy decode")]},
                          memory={"assimp (impasse)": "assimp"}, repeats=repeats,
                          save_options={"profile": "format"})   # the file is past the engine's

    table, notes = Table(), []
    table.add(f"all {NUM_FRAMES} frames, positions + normals", "modelgram", seconds(t_all),
              note="parse + views")
    table.add("", "bare numpy", seconds(t_np), VS_NUMPY, t_all / t_np)
    table.add("  of which: parse", "modelgram", seconds(t_parse),
              note=f"bytes -> document ({len(data) / 2**20:.1f} MiB)")
    table.add("  positions, all frames", "modelgram", seconds(t_pos),
              note=f"view; modelgram / numpy {t_pos / t_np_pos:.3g}x")
    table.add("", "bare numpy", seconds(t_np_pos), note="x 1/64")
    table.add("  normals, all frames", "modelgram", seconds(t_nrm),
              note=f"view; modelgram / numpy {t_nrm / t_np_nrm:.3g}x")
    table.add("", "bare numpy", seconds(t_np_nrm), note="65536-entry table")
    table.add("frame 0, positions + normals", "modelgram", seconds(t_f0),
              note="parse + views of frame 0")
    if isinstance(assimp, Unavailable):
        table.add("", "assimp", "skipped", VS_ASSIMP, note=str(assimp))
    else:
        t, label, note, assimp_checks = assimp
        table.add("", label, seconds(t), VS_ASSIMP, t_f0 / t)
        notes.append(note)
        checks += assimp_checks
    table.add("peak memory, parse + all frames", "modelgram", f"{peak / 2**20:.1f} MiB",
              MEMORY, peak / decoded)
    table.add("", "bare numpy", f"{numpy_peak / 2**20:.1f} MiB",
              note=f"peak / decoded {numpy_peak / decoded:.3g}x")

    notes.append("frame 0: doc.view(name, surface, frames=0) decodes that frame only")
    notes.append(f"bare numpy: np.frombuffer at the header's offsets (no copy), xyz x 1/64 in one "
                 f"multiply, normals by np.take from its own 65536-entry lat/long table, "
                 f"{CHUNK} frames a take")
    notes.append(decoded_memory_note(decoded, data))

    print_report(table, notes, checks)
    return 0


if __name__ == "__main__":
    sys.exit(main())
