#!/bin/sh
# difference:faces: 2 triangle(s) of the input missing from the tool's output (first: [(1, 0, 0), (-0.809017, 0, -0.587785), (-0.809017, 0, 0.587785)]); 2 triangle(s) in the output not in the input (first: [(0, 0, 0), (-
cd "$(dirname "$0")"
"$ASSIMP6" export in.md5mesh out.obj
