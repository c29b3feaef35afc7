#!/bin/sh
# difference:degenerate-faces: 1 triangle(s) of the input missing from the tool's output (first: [(0, 0, 0.0078125), (0, 0, 0.0078125), (0, 0, 0.0078125)]); 1 triangle(s) in the output not in the input (first: [(0, 0, 0.007812), (0
cd "$(dirname "$0")"
"$ASSIMP6" export in.obj out.fbx -ffbxa
