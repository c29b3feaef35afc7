#!/bin/sh
# difference:degenerate-faces: 1 triangle(s) of the input missing from the tool's output (first: [(0, 0, 0), (0, 0, 0), (0, 0, 0)]); 1 triangle(s) in the output not in the input (first: [(1.28301e-22, 1.28301e-22, -1.28301e-22), (1
cd "$(dirname "$0")"
assimp export in.md5mesh out.obj
