"""Generate the demo model: a wobbling sphere with 3 animations, written as md2.

    python examples/make_example.py OUT.md2

Built as a modelgram Scene (positions, UVs, morph targets, animations) and encoded by
`modelgram.save`, the same path a converter takes.
"""

from __future__ import annotations

import sys

import numpy as np

import modelgram
from modelgram.runtime.scene import Animation, Material, Mesh, MorphChannel, MorphTarget, Node, Scene, Texture


def uv_sphere(rows: int = 12, cols: int = 24) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit sphere on a latitude/longitude grid; the seam column is doubled so UVs do not wrap."""
    lat = np.linspace(-np.pi / 2, np.pi / 2, rows + 1)
    lon = np.linspace(0, 2 * np.pi, cols + 1)
    lon_grid, lat_grid = np.meshgrid(lon, lat)
    unit = np.stack([np.cos(lat_grid) * np.cos(lon_grid), np.cos(lat_grid) * np.sin(lon_grid),
                     np.sin(lat_grid)], axis=-1).reshape(-1, 3).astype(np.float32)
    uv = np.stack([lon_grid / (2 * np.pi), (lat_grid + np.pi / 2) / np.pi], axis=-1)
    v = np.arange((rows + 1) * (cols + 1)).reshape(rows + 1, cols + 1)
    a, b, c, d = v[:-1, :-1], v[:-1, 1:], v[1:, 1:], v[1:, :-1]
    quads = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], 2).reshape(-1, 3)
    # the pole rows' degenerate triangles (two corners at the same point) are dropped
    keep = ~((np.arange(len(quads)) // (2 * cols) == 0) & (np.arange(len(quads)) % 2 == 0)) & \
        ~((np.arange(len(quads)) // (2 * cols) == rows - 1) & (np.arange(len(quads)) % 2 == 1))
    return unit, quads[keep].astype(np.int32), uv.reshape(-1, 2).astype(np.float32)


def main(argv: list[str]) -> int:
    out = argv[0] if argv else "blob.md2"
    unit, faces, uv = uv_sphere()
    radius = 16.0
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
