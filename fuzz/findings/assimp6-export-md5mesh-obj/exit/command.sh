#!/bin/sh
# exit: exit status 10: 50 %ERROR: Failed to load file: MD5MESH: Invalid vertex index
cd "$(dirname "$0")"
"$ASSIMP6" export in.md5mesh out.obj
