#!/bin/sh
# difference:degenerate-faces: 4 triangle(s) of the input missing from the tool's output (first: [(1e-05, 97.3884, 0), (-0, 0, -35.3045), (-0, 0, -35.3045)]); 27 triangle(s) in the output not in the input (first: [(1e-05, 97.3884, 
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.obj out.dae
