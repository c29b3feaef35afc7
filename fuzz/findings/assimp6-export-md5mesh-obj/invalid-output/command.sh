#!/bin/sh
# invalid-output: OBJ_NONFINITE: vt holds nan
cd "$(dirname "$0")"
"$ASSIMP6" export in.md5mesh out.obj
