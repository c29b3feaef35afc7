#!/bin/sh
# invalid-output: OBJ_NONFINITE: vn holds nan; OBJ_NONFINITE: vn holds nan; OBJ_NONFINITE: vn holds nan
cd "$(dirname "$0")"
assimp export in.dae out.obj
