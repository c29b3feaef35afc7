#!/bin/sh
# difference:faces: 2 triangle(s) of the input missing from the tool's output (first: [(0, -39.7433, 0), (0, -39.7433, 0), (0, -39.7433, 0)]); 4 triangle(s) in the output not in the input (first: [(0, -39.7433, 0), (0, -
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.obj out.obj
