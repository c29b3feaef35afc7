#!/bin/sh
# difference:degenerate-faces: 1 triangle(s) of the input missing from the tool's output (first: [(0, 0, 0), (0, 0, 0), (0, 0, 0)]); 3 triangle(s) in the output not in the input (first: [(1, 0, 0), (0, 1, 0), (-1, 0, 0)])
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.dae out.obj
