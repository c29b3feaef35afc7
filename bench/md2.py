"""md2 benchmark: modelgram against Kaitai Struct, a bare numpy decoder and assimp.

    python bench/md2.py            # full run (well under a minute, plus the npm install)
    python bench/md2.py --quick    # smoke run: fewer repeats and Kaitai frames, every peer

One md2 at the Quake II limits (2048 vertices, 4096 triangles, 512 frames; random but valid,
fixed seed) is built with modelgram in a temporary folder. Every peer runs in this process,
one after another, from the same bytes in memory; a time is the best of several repeats.
Targets are printed PASS/MISS, never asserted: this is a measurement, not a test. A peer
that cannot run here is printed as skipped, with the reason. Peers: see bench/README.md.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import io
import os
import platform
import struct
import sys
import tempfile
from pathlib import Path

import numpy as np

from modelgram.runtime import registry
from modelgram.runtime.binary import dtype_of, encode_runs
from modelgram.runtime.document import Document
from modelgram.runtime.validate import validate
from modelgram.runtime.wording import counted
from modelgram.schemas.md2 import md2

from _common import (Table, Target, attempt, best_of, decoded_memory_note, distinct_triples,
                     load_assimp, max_diff, peak_memory, print_report, seconds)
from _kaitai import Unavailable, compile_ksy
import _calls as calls

SPEC = registry.get("md2")
NUM_XYZ, NUM_TRIS, NUM_FRAMES = 2048, 4096, 512    # qfiles.h MAX_VERTS, MAX_TRIANGLES, MAX_FRAMES
SKIN_W = SKIN_H = 256
SEED = 2
# shared/ lies beside the repository (the work tree here, a fresh clone in CI)
KSY = Path(__file__).resolve().parents[2] / "shared" / "peers" / "kaitai" / "quake2_md2.ksy"


VS_KAITAI = Target("Kaitai / modelgram", at_least=1000)
VS_NUMPY = Target("modelgram / numpy", at_most=2)
VS_ASSIMP = Target("modelgram / assimp", at_most=1)
MEMORY = Target("peak / decoded", at_most=3)


# -- the model ----------------------------------------------------------------------------------

def make_md2(seed: int) -> bytes:
    """Random but valid: three distinct corners per triangle, normal indices in the table, and
    GL commands covering every triangle once (one 3-vertex strip or fan each, alternating)."""
    rng = np.random.default_rng(seed)
    st = np.zeros(NUM_XYZ, dtype_of(md2.dstvert_t))
    st["s"] = rng.integers(0, SKIN_W, NUM_XYZ)
    st["t"] = rng.integers(0, SKIN_H, NUM_XYZ)

    tris = np.zeros(NUM_TRIS, dtype_of(md2.dtriangle_t))
    tris["index_xyz"] = distinct_triples(rng, NUM_XYZ, NUM_TRIS)
    tris["index_st"] = tris["index_xyz"]                      # one st per vertex: no seams

    frames = np.zeros(NUM_FRAMES, dtype_of(md2.daliasframe_t, {"num_xyz": NUM_XYZ}))
    frames["scale"] = rng.uniform(0.05, 0.25, (NUM_FRAMES, 3))    # qdata: bbox extent / 255
    frames["translate"] = rng.uniform(-32, 0, (NUM_FRAMES, 3))    # qdata: bbox minimum
    frames["name"] = [b"frame%03d" % i for i in range(NUM_FRAMES)]
    frames["verts"]["v"] = rng.integers(0, 256, (NUM_FRAMES, NUM_XYZ, 3))
    frames["verts"]["lightnormalindex"] = rng.integers(0, len(md2.NORMALS), (NUM_FRAMES, NUM_XYZ))

    corners = np.zeros((NUM_TRIS, 3), dtype_of(md2.glcmd_vertex_t))
    corners["index_xyz"] = tris["index_xyz"]
    corners["s"] = (st["s"][tris["index_st"]] + 0.5) / SKIN_W     # qdata's half-texel centre
    corners["t"] = (st["t"][tris["index_st"]] + 0.5) / SKIN_H
    glcmds = encode_runs(md2.glcmds, [("fan" if i % 2 else "strip", c)
                                      for i, c in enumerate(corners)])

    return SPEC.build(Document("md2", {
        "skinwidth": SKIN_W, "skinheight": SKIN_H,
        "skins": np.array([b"models/bench/skin.pcx"], "S64"),
        "st": st, "tris": tris, "frames": frames, "glcmds": glcmds,
    }))


# -- the decoders -------------------------------------------------------------------------------

def modelgram_all(data: bytes):
    doc = SPEC.parse(data)
    return doc.view("positions"), doc.view("normals")


def modelgram_frame0(data: bytes):
    doc = SPEC.parse(data)
    return doc.view("positions", 0), doc.view("normals", 0)


def numpy_all(data: bytes):
    """The practical limit: the same numbers with plain numpy, from the header's offsets."""
    head = np.frombuffer(data, "<i4", 17)
    num_xyz, num_frames, ofs_frames = int(head[6]), int(head[10]), int(head[14])
    frame = np.dtype([("scale", "<f4", 3), ("translate", "<f4", 3), ("name", "S16"),
                      ("verts", "u1", (num_xyz, 4))])
    frames = np.frombuffer(data, frame, num_frames, ofs_frames)
    v, scale, translate = frames["verts"], frames["scale"], frames["translate"]
    positions = np.empty((num_frames, num_xyz, 3), np.float32)
    for k in range(3):  # an axis at a time, so numpy's inner loop runs over vertices, not 3 axes
        np.multiply(v[:, :, k], scale[:, k, None], out=positions[:, :, k])
        positions[:, :, k] += translate[:, k, None]
    # take, not fancy indexing (several times faster); clip like modelgram's view
    normals = np.take(md2.NORMALS, v[:, :, 3], axis=0, mode="clip")
    return positions, normals


def kaitai_all(parser, data: bytes):
    """Parse every block modelgram's parse offers, and read every decoded position and normal
    into float arrays, as a user of the Kaitai parser would."""
    model = parser.from_bytes(data)
    _ = model.skins, model.tex_coords, model.triangles, model.gl_cmds   # lazy: parse them
    positions = [[(p.x, p.y, p.z) for p in (v.position for v in f.vertices)] for f in model.frames]
    normals = [[v.normal for v in f.vertices] for f in model.frames]
    return np.array(positions, np.float32), np.array(normals, np.float32)


def with_frame_count(data: bytes, frames: int) -> bytes:
    """The same file claiming only its first `frames` frames (num_frames is at byte 40)."""
    patched = bytearray(data)
    struct.pack_into("<i", patched, 40, frames)
    return bytes(patched)


def assimp_frame0(impasse, ffi, data: bytes):
    scene = impasse.load(io.BytesIO(data), file_type="md2", processing=0)  # no post-processing
    mesh = scene.meshes[0].struct
    n = mesh.mNumVertices
    # assimp's arrays copied out through cffi: impasse's per-element sequences would time
    # Python, not assimp
    positions = np.frombuffer(ffi.buffer(mesh.mVertices, 12 * n), np.float32).reshape(n, 3)
    normals = np.frombuffer(ffi.buffer(mesh.mNormals, 12 * n), np.float32).reshape(n, 3)
    return positions.copy(), normals.copy()


# -- the run ------------------------------------------------------------------------------------

def run_kaitai(ksy: Path, workdir: Path, data: bytes, frames: int, repeats: int, reference):
    """(estimated seconds for all frames, peer label, note, max |difference|)."""
    if not ksy.is_file():
        raise Unavailable(f"{ksy} not found")
    module, version = compile_ksy(ksy, workdir)
    parser = module.Quake2Md2
    kaitai_all(parser, with_frame_count(data, 1))     # warm up: the first call costs more
    t_fixed, _ = best_of(repeats, kaitai_all, parser, with_frame_count(data, 0))
    t_some, decoded = best_of(repeats, kaitai_all, parser, with_frame_count(data, frames))
    per_frame = (t_some - t_fixed) / frames
    runtime = f"kaitaistruct {importlib.metadata.version('kaitaistruct')}"
    if frames == NUM_FRAMES:
        estimate = t_some
        note = f"Kaitai: measured on all {NUM_FRAMES} frames ({runtime})"
    else:
        estimate = t_fixed + per_frame * NUM_FRAMES
        note = (f"* Kaitai: estimated. {frames} of {NUM_FRAMES} frames timed, scaled linearly: "
                f"{seconds(t_fixed)} for header, skins, st, triangles and GL commands + "
                f"{seconds(per_frame)} a frame x {NUM_FRAMES} ({runtime})")
    diff = max(max_diff(k, r[:frames]) for k, r in zip(decoded, reference))
    return estimate, f"Kaitai Struct {version}", note, diff


def run_assimp(data: bytes, repeats: int, reference):
    """(seconds, peer label, note, max |difference|) for frame 0."""
    impasse, ffi = load_assimp()
    try:
        t, decoded = best_of(repeats, assimp_frame0, impasse, ffi, data)
    except impasse.errors.AssimpError as e:
        raise Unavailable(f"assimp cannot read the file: {e}") from None
    note = ("assimp: aiImportFileFromMemory without post-processing; it decodes frame 0 only, "
            f"3 vertices a triangle ({len(decoded[0])})")
    corners = SPEC.parse(data)["tris"]["index_xyz"].ravel()   # assimp's vertex order
    diff = max(max_diff(a, r[corners]) for a, r in zip(decoded, reference))
    return t, f"assimp (impasse {importlib.metadata.version('impasse')})", note, diff


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: fewer repeats and frames")
    ap.add_argument("--repeats", type=int, help="repeats per timing (default 20, quick 3)")
    ap.add_argument("--kaitai-frames", type=int,
                    help=f"frames Kaitai decodes, scaled to {NUM_FRAMES} (default 32, quick 8)")
    ap.add_argument("--ksy", type=Path, default=KSY, help="Kaitai grammar (default: %(default)s)")
    ap.add_argument("--no-calls", action="store_true",
                    help="skip the user-call rows (read, load, save, convert, validate)")
    args = ap.parse_args(argv)
    repeats = args.repeats or (3 if args.quick else 20)
    kaitai_repeats = 2 if args.quick else 3
    kaitai_frames = min(args.kaitai_frames or (8 if args.quick else 32), NUM_FRAMES)

    with tempfile.TemporaryDirectory(prefix="md2-bench-") as tmp:
        tmp = Path(tmp)
        path = tmp / "limits.md2"
        path.write_bytes(make_md2(SEED))
        data = path.read_bytes()
        report = validate(data, format="md2", profile="strict")
        print(f"md2 benchmark{' (quick)' if args.quick else ''}: {NUM_XYZ} vertices, {NUM_TRIS} "
              f"triangles, {NUM_FRAMES} frames, seed {SEED}: {len(data):,} bytes written to {path}")
        print(f"  modelgram validate (strict): {'ok' if report.ok else 'FAILED'}, "
              f"{counted(len(report.findings), 'finding')}")
        if not report.ok:
            print(report.to_text())
            return 1
        print(f"  python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cpus; "
              f"every peer in this process, one after another, from the bytes in memory")
        print(f"  a time is the best of {repeats} repeats (Kaitai: {kaitai_repeats}), "
              f"each after a gc.collect()\n")

        # memory first, before anything else has run; Kaitai last, as it leaves a large heap
        modelgram_all(data)                                 # warm up imports and caches
        peak, (positions, normals) = peak_memory(modelgram_all, data)
        decoded = positions.nbytes + normals.nbytes
        t_all, _ = best_of(repeats, modelgram_all, data)
        t_np, bare = best_of(repeats, numpy_all, data)
        checks = [("bare numpy", max(max_diff(b, r) for b, r in zip(bare, (positions, normals))))]
        del bare
        t_f0, frame0 = best_of(repeats, modelgram_frame0, data)
        assimp = attempt(run_assimp, data, repeats, frame0)
        kaitai = attempt(run_kaitai, args.ksy, tmp / "kaitai", data, kaitai_frames,
                         kaitai_repeats, (positions, normals))
        if not args.no_calls:
            bare = calls.Peer("bare numpy decode", lambda p, _: numpy_all(p.read_bytes()))
            faerie = calls.corpus_file("md2", "assimp", "faerie.md2")
            calls.section("md2", [path, faerie], targeted=[path],       # issue 13's: the limits
                          convert_to="obj", peers={"load": [bare, calls.assimp_load()]},
                          targets={"load": [(VS_NUMPY, "bare numpy decode")]},
                          memory={"assimp (impasse)": "assimp"}, repeats=repeats)
            if faerie.is_file():
                calls.print_rows([calls.info_row("md2", faerie)])

    table, notes = Table(), []
    table.add(f"all {NUM_FRAMES} frames, positions + normals", "modelgram", seconds(t_all),
              note="parse + views")
    table.add("", "bare numpy", seconds(t_np), VS_NUMPY, t_all / t_np)
    if isinstance(kaitai, Unavailable):
        table.add("", "Kaitai Struct", "skipped", VS_KAITAI, note=str(kaitai))
    else:
        t, label, note, diff = kaitai
        estimated = " *" if kaitai_frames < NUM_FRAMES else ""
        table.add("", label, seconds(t) + estimated, VS_KAITAI, t / t_all)
        notes.append(note)
        checks.append((f"Kaitai frames 0-{kaitai_frames - 1}", diff))
    table.add("frame 0, positions + normals", "modelgram", seconds(t_f0),
              note="parse + views of frame 0")
    if isinstance(assimp, Unavailable):
        table.add("", "assimp", "skipped", VS_ASSIMP, note=str(assimp))
    else:
        t, label, note, diff = assimp
        table.add("", label, seconds(t), VS_ASSIMP, t_f0 / t)
        notes.append(note)
        checks.append(("assimp frame 0 by triangle corner", diff))
    table.add("peak memory, parse + all frames", "modelgram", f"{peak / 2**20:.1f} MiB",
              MEMORY, peak / decoded)
    notes.append(decoded_memory_note(decoded, data))

    # float32 v*scale+translate against Kaitai's doubles differs by rounding only
    print_report(table, notes, checks)
    return 0


if __name__ == "__main__":
    sys.exit(main())
