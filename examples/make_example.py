"""Generate the demo model: a wobbling icosphere with 3 animations, written as md2.

    python examples/make_example.py OUT.md2

Built as a modelgram Scene (positions, UVs, morph targets, animations) and encoded by
`modelgram.save`, the same path a converter takes.
"""

from __future__ import annotations

import sys

import numpy as np

import modelgram
from modelgram.runtime.scene import Animation, Material, Mesh, MorphChannel, MorphTarget, Node, Scene, Texture


def icosphere(subdivisions: int = 2) -> tuple[np.ndarray, np.ndarray]:
    t = (1 + 5 ** 0.5) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
             (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    v = [np.array(p, float) / np.linalg.norm(p) for p in verts]
    f = faces
    for _ in range(subdivisions):
        cache: dict[tuple[int, int], int] = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = v[a] + v[b]
                v.append(m / np.linalg.norm(m))
                cache[key] = len(v) - 1
            return cache[key]

        f = [tri for a, b, c in f for tri in
             ((a, mid(a, b), mid(c, a)), (b, mid(b, c), mid(a, b)), (c, mid(c, a), mid(b, c)),
              (mid(a, b), mid(b, c), mid(c, a)))]
    return np.array(v, np.float32), np.array(f, np.int32)


def main(argv: list[str]) -> int:
    out = argv[0] if argv else "blob.md2"
    unit, faces = icosphere(2)
    radius = 16.0
    uv = np.stack([0.5 + np.arctan2(unit[:, 1], unit[:, 0]) / (2 * np.pi),
                   0.5 + np.arcsin(np.clip(unit[:, 2], -1, 1)) / np.pi], axis=1)
    targets, animations = [], []
    for name, count, wobble in (("stand", 8, 0.05), ("pulse", 6, 0.25), ("squash", 6, 0.4)):
        start = len(targets)
        for k in range(count):
            phase = 2 * np.pi * k / count
            shape = 1 + wobble * np.sin(phase + 3 * unit[:, 2:3])
            squash = np.array([1, 1, 1 - wobble * np.sin(phase) ** 2], np.float32) if name == "squash" else 1
            targets.append(MorphTarget(f"{name}{k + 1:02d}", unit * radius * shape * squash))
        animations.append(Animation(name, duration=count / 10, frame_rate=10.0, channels=[
            MorphChannel(0, np.arange(count) / 10.0, np.arange(start, start + count))]))
    mesh = Mesh("blob", unit * radius, faces, texcoords=[uv], morph_targets=targets, material=0)
    scene = Scene(meshes=[mesh], materials=[Material("blob", textures=[Texture("models/blob/skin.pcx")])],
                  nodes=[Node("blob", meshes=[0])], animations=animations,
                  metadata={"skinwidth": 128, "skinheight": 128})
    modelgram.save(scene, out)
    print(f"wrote {out}: {len(mesh.positions)} vertices, {len(faces)} triangles, {len(targets)} frames")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
