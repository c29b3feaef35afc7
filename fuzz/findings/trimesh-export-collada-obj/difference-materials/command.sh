#!/bin/sh
# difference:materials: material '0' missing from the output (it has ['material_0'])
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.dae out.obj
