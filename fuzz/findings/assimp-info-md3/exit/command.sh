#!/bin/sh
# exit: exit status 3 on a valid file: assimp info: Unable to load input file in.md3
cd "$(dirname "$0")"
assimp info in.md3 -r
