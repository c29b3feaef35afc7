#!/bin/sh
# invalid-output: FBX_NODE_OUTSIDE: records/0/children/3/children/8: a record head needs bytes 528..553, past the end of its record at 528
cd "$(dirname "$0")"
assimp export in.obj out.fbx -ffbx
