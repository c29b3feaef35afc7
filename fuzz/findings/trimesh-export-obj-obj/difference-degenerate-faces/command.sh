#!/bin/sh
# difference:degenerate-faces: 2 triangle(s) of the input missing from the tool's output (first: [(0, -13.261, 0), (0, -13.261, 0), (0, -13.261, 0)]); 4 triangle(s) in the output not in the input (first: [(0, -13.261, 0), (0, -13.2
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.obj out.obj
