#!/bin/sh
# difference:degenerate-faces: 1 triangle(s) of the input missing from the tool's output (first: [(0, 0, 0), (0, 0, 0), (0, 0, 0)]); 1 triangle(s) in the output not in the input (first: [(0, 0, -1.45875e-42), (0, 0, 0), (0, 0, 0)])
cd "$(dirname "$0")"
"$ASSIMP6" export in.md5mesh out.obj
