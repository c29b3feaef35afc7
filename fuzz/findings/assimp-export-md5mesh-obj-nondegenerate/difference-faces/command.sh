#!/bin/sh
# difference:faces: 2 triangle(s) of the input missing from the tool's output (first: [(1, 0, 0), (0, 1, 0), (-1, 0, 0)]); 2 triangle(s) in the output not in the input (first: [(1, 0, 0), (0, 0, -1), (-1, 0, 0)])
cd "$(dirname "$0")"
assimp export in.md5mesh out.obj
