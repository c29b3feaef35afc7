#!/bin/sh
# invalid-output: OBJ_FACE_INDEX: f corner 30 is out of range: the file has 29 vt records; OBJ_FACE_INDEX: f corner 30 is out of range: the file has 29 vt records; OBJ_FACE_INDEX: f corner 31 is out of range: the file 
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.obj out.obj
