#!/bin/sh
# invalid-output: COLLADA_SCHEMA: Element 'effect', attribute 'id': '153bdfb2c7c44708a212ad11b4b6a9f1' is not a valid value of the atomic type 'xs:ID'.; COLLADA_SCHEMA: Element 'effect', attribute 'name': '153bdfb2c7c4
cd "$(dirname "$0")"
"$PY" "$EXAMPLES/trimesh_export.py" in.obj out.dae
