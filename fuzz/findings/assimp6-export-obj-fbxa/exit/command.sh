#!/bin/sh
# exit: exit status 11: ERROR: failed to convert double to string
cd "$(dirname "$0")"
"$ASSIMP6" export in.obj out.fbx -ffbxa
