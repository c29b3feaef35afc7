"""Load a model with trimesh and export it, the format chosen by OUT's extension (.obj,
.dae, .ply, .stl, .glb, ...): trimesh's writers as a converter for `modelgram fuzz-exporter`.

    python examples/trimesh_export.py IN OUT

    modelgram fuzz-exporter --from obj --to collada \\
        --cmd 'python /path/to/examples/trimesh_export.py {in} {out}'

The tool runs in a temporary folder: name the script (and a python that has trimesh, and
pycollada for .dae) by absolute paths. The model is loaded as a Scene and exported by file
type; COLLADA through `trimesh.exchange.dae.export_collada` of its meshes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import trimesh


def main(source: str, target: str) -> None:
    scene = trimesh.load(source, force="scene", process=False)   # no merging: the writer as is
    file_type = Path(target).suffix.lstrip(".").lower()
    if file_type == "dae":               # trimesh's COLLADA writer takes meshes, not a Scene
        meshes = list(scene.dump())      # each geometry placed by its node's transform
        Path(target).write_bytes(trimesh.exchange.dae.export_collada(meshes))
    else:
        scene.export(target, file_type=file_type)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
