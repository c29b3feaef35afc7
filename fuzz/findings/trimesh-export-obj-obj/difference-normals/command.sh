#!/bin/sh
# difference:normals: 2 triangle(s) whose corners' positions came through but not their normals: first reference corners [(0, 0, 0), (0, -13.261, 0), (-39.7433, 0, 0)], a tool face [(0, 0, 0), (0, -13.261, 0), (-39.7433, 0
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.obj out.obj
