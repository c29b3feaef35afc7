#!/bin/sh
# difference:faces: 1 4-gon(s) of the input missing from the tool's output (first: [(1, 0, 0), (6.12323e-17, 1, 0), (-1, 1.22465e-16, 0), (-1.83697e-16, -1, 0)])
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.dae out.obj
