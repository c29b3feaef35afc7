#!/bin/sh
# counts: meshes: tool 0, ours 1
cd "$(dirname "$0")"
assimp info in.md5mesh -r
