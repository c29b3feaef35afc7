#!/bin/sh
# exit: exit status 3 on a valid file: assimp info: Unable to load input file in.obj
cd "$(dirname "$0")"
assimp info in.obj -r
