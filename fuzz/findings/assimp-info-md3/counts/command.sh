#!/bin/sh
# counts: meshes: tool 1, ours 2
cd "$(dirname "$0")"
assimp info in.md3 -r
