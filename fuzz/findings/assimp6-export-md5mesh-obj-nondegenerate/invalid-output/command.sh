#!/bin/sh
# invalid-output: OBJ_NONFINITE: v holds nan; OBJ_NONFINITE: v holds nan; OBJ_NONFINITE: v holds nan
cd "$(dirname "$0")"
"$ASSIMP6" export in.md5mesh out.obj
