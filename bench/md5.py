"""md5 benchmark: modelgram against assimp, on the corpus's Bob (katsbits).

    python bench/md5.py            # full run (a few seconds)
    python bench/md5.py --quick    # smoke run: fewer repeats, every peer

Two cases, each from the file's bytes in memory, every peer in this process, one after
another; a time is the best of several repeats, each after a gc.collect():

* Bob.md5mesh (6 meshes, 875 vertices, 1027 triangles, 33 joints): parse + skin, the bind
  positions of every vertex from its weights. assimp (aiImportFileFromMemory, no
  post-processing) skins too, one vertex per triangle corner.
* Bob.md5anim (33 joints, 140 frames at 24 Hz): parse + decode every frame to model-space joint
  transforms (the baseframe with the animated components, composed through the hierarchy).
  assimp gives parent-relative keys only: it is timed alone, and with our numpy composition of
  its keys, so that both rows do the whole work.

Targets are printed PASS/MISS, never asserted: this is a measurement, not a test. Both peers'
numbers are cross-checked against modelgram's (with assimp's w rule, w = 0 past |xyz| = 1: see
spec_notes/md5.md), so the times compare the same work. A peer that cannot run here is printed
as skipped, with the reason. Peers and set-up: bench/README.md.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import io
import os
import platform
import sys
from pathlib import Path

import numpy as np

from modelgram.runtime import registry
from modelgram.runtime.scene.transforms import global_rigid_transforms
from modelgram.schemas.md5 import scene as md5

import _calls as calls
from _kaitai import Unavailable
from _common import (Table, Target, attempt, best_of, load_assimp, max_diff, peak_memory, print_report,
                     seconds)

MESH, ANIM = registry.get("md5mesh"), registry.get("md5anim")
BOB = Path(__file__).resolve().parents[2] / "shared" / "corpus" / "md5" / "katsbits_bob"

VS_ASSIMP = Target("modelgram / assimp", at_most=1)


# -- modelgram ----------------------------------------------------------------------------------

def modelgram_skin(data: bytes):
    doc = MESH.parse(data)
    return doc, md5.mesh_positions(doc)


def modelgram_parse(spec, data: bytes):
    return spec.parse(data)


def modelgram_scene(data: bytes):
    return md5.to_scene(MESH.parse(data))


def modelgram_frames(data: bytes):
    return md5.model_space(ANIM.parse(data))


# -- assimp -------------------------------------------------------------------------------------

def assimp_mesh(impasse, ffi, data: bytes) -> list[tuple[np.ndarray, np.ndarray]]:
    """(vertices, faces) of every mesh, copied out through cffi (impasse's per-element
    sequences would time Python, not assimp)."""
    scene = impasse.load(io.BytesIO(data), file_type="md5mesh", processing=0)
    out = []
    for m in scene.meshes:
        s = m.struct
        n = s.mNumVertices
        vertices = np.frombuffer(ffi.buffer(s.mVertices, 12 * n), np.float32).reshape(n, 3).copy()
        out.append((vertices, np.asarray(m.faces)))
    return out


KEY = np.dtype([("time", "<f8"), ("value", "<f4", 3), ("pad", "<f4")])     # aiVectorKey
QUAT_KEY = np.dtype([("time", "<f8"), ("wxyz", "<f4", 4)])                  # aiQuatKey


def assimp_keys(impasse, ffi, data: bytes) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Joint name -> (translations (F, 3), quaternions (F, 4) xyzw) of its channel."""
    scene = impasse.load(io.BytesIO(data), file_type="md5anim", processing=0)
    animation = scene.animations[0].struct
    out = {}
    for c in range(animation.mNumChannels):
        ch = animation.mChannels[c]
        t = np.frombuffer(ffi.buffer(ch.mPositionKeys, KEY.itemsize * ch.mNumPositionKeys), KEY)
        q = np.frombuffer(ffi.buffer(ch.mRotationKeys, QUAT_KEY.itemsize * ch.mNumRotationKeys),
                          QUAT_KEY)["wxyz"]
        out[ffi.string(ch.mNodeName.data, ch.mNodeName.length).decode("latin-1")] = (
            t["value"].astype(np.float64), np.concatenate([q[:, 1:], q[:, :1]], 1).astype(np.float64))
    return out


def assimp_frames(impasse, ffi, data: bytes, names: list[str], parents: list[int]) -> np.ndarray:
    """assimp's keys, composed to model space with modelgram's numpy composition."""
    keys = assimp_keys(impasse, ffi, data)
    t = np.stack([keys[n][0] for n in names], axis=1)
    q = np.stack([keys[n][1] for n in names], axis=1)
    return global_rigid_transforms(parents, md5.matrices_from_quaternions(q), t)


# -- the run ------------------------------------------------------------------------------------

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: fewer repeats")
    ap.add_argument("--repeats", type=int, help="repeats per timing (default 20, quick 3)")
    ap.add_argument("--bob", type=Path, default=BOB, help="folder of Bob.md5mesh and Bob.md5anim")
    ap.add_argument("--no-calls", action="store_true",
                    help="skip the user-call rows (read, load, save, convert, validate)")
    args = ap.parse_args(argv)
    repeats = args.repeats or (3 if args.quick else 20)
    mesh_path, anim_path = args.bob / "Bob.md5mesh", args.bob / "Bob.md5anim"
    if not (mesh_path.is_file() and anim_path.is_file()):
        print(f"md5 benchmark: {args.bob} has no Bob.md5mesh and Bob.md5anim (the shared corpus)")
        return 1
    mesh_data, anim_data = mesh_path.read_bytes(), anim_path.read_bytes()

    doc, positions = modelgram_skin(mesh_data)
    anim = ANIM.parse(anim_data)
    names = anim["hierarchy"]["name"].tolist()
    parents = [int(p) for p in anim["hierarchy"]["parent"]]
    print(f"md5 benchmark{' (quick)' if args.quick else ''}: {mesh_path.name} ({len(mesh_data):,} "
          f"bytes: {doc['num_meshes']} meshes, {sum(len(p) for p in positions)} vertices, "
          f"{sum(len(m['tris']) for m in doc['meshes'])} triangles, {doc['num_joints']} joints) "
          f"and {anim_path.name} ({len(anim_data):,} bytes: {anim['num_frames']} frames of "
          f"{anim['num_animated_components']} components at {anim['frame_rate']} Hz)")
    print(f"  python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cpus; "
          f"every peer in this process, one after another, from the bytes in memory")
    print(f"  a time is the best of {repeats} repeats, each after a gc.collect()\n")

    modelgram_skin(mesh_data)                           # warm up imports and caches
    peak, (_, skinned) = peak_memory(modelgram_skin, mesh_data)
    t_skin, _ = best_of(repeats, modelgram_skin, mesh_data)
    t_mesh_parse, _ = best_of(repeats, modelgram_parse, MESH, mesh_data)
    t_scene, _ = best_of(repeats, modelgram_scene, mesh_data)
    t_frames, frames = best_of(repeats, modelgram_frames, anim_data)
    t_anim_parse, _ = best_of(repeats, modelgram_parse, ANIM, anim_data)
    decoded = frames.nbytes
    anim_peak, _ = peak_memory(modelgram_frames, anim_data)

    table, notes, checks = Table(), [], []
    table.add("Bob.md5mesh: parse + skin", "modelgram", seconds(t_skin),
              note=f"parse {seconds(t_mesh_parse)}, skin {seconds(t_skin - t_mesh_parse)}")
    peers = attempt(load_assimp)
    label = "assimp"
    if not isinstance(peers, Unavailable):
        impasse, ffi = peers
        label = f"assimp (impasse {importlib.metadata.version('impasse')})"
        t_assimp_mesh, theirs = best_of(repeats, assimp_mesh, impasse, ffi, mesh_data)
        table.add("", label, seconds(t_assimp_mesh), VS_ASSIMP, t_skin / t_assimp_mesh)
        clamped = md5.mesh_positions(doc, rule="clamp")
        corners = [(p[m["tris"]["indexes"][:, ::-1]], v[f]) for p, m, (v, f) in
                   zip(clamped, doc["meshes"], theirs)]
        checks.append(("assimp bind positions by corner",
                       max(max_diff(b, a) for a, b in corners)))
        engine = max(max_diff(b, p[m["tris"]["indexes"][:, ::-1]]) for p, m, (v, f), (_, b) in
                     zip(positions, doc["meshes"], theirs, corners))
        notes.append(f"assimp: aiImportFileFromMemory without post-processing, 3 vertices a "
                     f"triangle ({sum(len(v) for v, _ in theirs)}); with Doom 3's w = sqrt|1 - t| "
                     f"instead of assimp's 0 past |xyz| = 1 the positions differ by up to "
                     f"{engine:.2g} (joints whose |xyz| passes 1 by 3e-7)")
    else:
        table.add("", "assimp", "skipped", VS_ASSIMP, note=str(peers))
    table.add("Bob.md5mesh: parse + to_scene", "modelgram", seconds(t_scene),
              note="skin, normals, tangents, texcoords, skin weights, materials")
    table.add("Bob.md5anim: parse + all frames, model space", "modelgram", seconds(t_frames),
              note=f"parse {seconds(t_anim_parse)}, decode + compose {seconds(t_frames - t_anim_parse)}")
    if not isinstance(peers, Unavailable):
        t_keys, _ = best_of(repeats, assimp_keys, impasse, ffi, anim_data)
        t_composed, their_frames = best_of(repeats, assimp_frames, impasse, ffi, anim_data, names,
                                           parents)
        table.add("", label + " keys", seconds(t_keys), VS_ASSIMP, t_frames / t_keys)
        table.add("", label + " keys + numpy compose", seconds(t_composed), VS_ASSIMP,
                  t_frames / t_composed)
        components = md5.frame_components(anim)
        exact = global_rigid_transforms(parents, md5.rotations(components[..., 3:], "clamp"),
                                        components[..., :3])
        # assimp reads float32 and takes w = sqrt(1 - |xyz|^2) in float32, which loses digits
        # when w is small; our components through the same float32 steps:
        c32 = components.astype(np.float32)
        x, y, z = c32[..., 3], c32[..., 4], c32[..., 5]
        w32 = np.sqrt(np.maximum(np.float32(1) - x * x - y * y - z * z, np.float32(0)))
        q32 = np.concatenate([-c32[..., 3:], w32[..., None]], -1).astype(np.float64)
        as_assimp = global_rigid_transforms(parents, md5.matrices_from_quaternions(q32), c32[..., :3])
        checks.append(("assimp model-space joints, float32 as assimp", max_diff(their_frames, as_assimp)))
        notes.append(f"assimp: the md5anim from memory gives parent-relative keys only (float32); "
                     f"'+ numpy compose' adds modelgram's composition of them, so that the row does "
                     f"the same work as modelgram's. Against our float64 decode its model-space "
                     f"joints differ by up to {max_diff(their_frames, exact):.2g}: its float32 "
                     f"w = sqrt(1 - |xyz|^2) loses digits when w is small; our components taken "
                     f"through the same float32 steps agree (cross-check)")
    else:
        table.add("", "assimp", "skipped", VS_ASSIMP, note=str(peers))
    table.add("peak memory, parse + skin", "modelgram", f"{peak / 2**20:.2f} MiB",
              note=f"{peak / len(mesh_data):.1f}x the file")
    table.add("peak memory, parse + frames", "modelgram", f"{anim_peak / 2**20:.2f} MiB",
              note=f"{anim_peak / len(anim_data):.1f}x the file")
    notes.append("memory: tracemalloc peak of one parse + decode; no target: a text parse holds "
                 "every token (a Python string and its offsets) while it runs, so the peak "
                 "follows the file's size, not the decoded arrays (positions "
                 f"{sum(p.nbytes for p in skinned) / 2**10:.0f} KiB, model-space matrices "
                 f"{decoded / 2**10:.0f} KiB)")

    print_report(table, notes, checks)
    if not args.no_calls:
        measure_calls(mesh_path, repeats)
    return 0


def measure_calls(mesh_path: Path, repeats: int) -> None:
    """A mesh with its animation, as assimp loads it (it reads the md5anim beside the
    md5mesh of the same name), and the corpus's largest md5mesh alone."""
    options = dict(convert_to="obj", peers={"load": [calls.assimp_load()]},
                   targets={"load": [(Target("modelgram / assimp", at_most=1.5), None)]},
                   memory={"assimp (impasse)": "assimp"}, repeats=repeats)
    calls.section("md5mesh + md5anim", [mesh_path], load=calls.modelgram_with_anim,
                  loader="modelgram with anim", **options)
    calls.section("md5mesh", [calls.corpus_file("md5", "unvanquished", "rifle",
                                                "rifle_view.md5mesh")], targeted=[], **options)


if __name__ == "__main__":
    sys.exit(main())
