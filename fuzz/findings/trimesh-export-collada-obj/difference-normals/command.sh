#!/bin/sh
# difference:normals: 1 triangle(s) whose corners' positions came through but not their normals: first reference corners [(0, 0, 0), (0, 0, 0), (0, 0, 0)], a tool face [(0, 0, 0), (0, 0, 0), (0, 0, 0)]
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.dae out.obj
