#!/bin/sh
# exit: exit status 10: ERROR: Failed to load file: MD5MESH: Invalid vertex index
cd "$(dirname "$0")"
assimp export in.md5mesh out.obj
