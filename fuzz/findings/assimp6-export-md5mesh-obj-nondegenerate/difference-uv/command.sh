#!/bin/sh
# difference:uv: 1 triangle(s) whose corners' positions came through but not their uv: first reference corners [(0, 0, 0), (0, 0, 0), (0, 0, 0)], a tool face [(8.67808e-23, 2.51037e-28, 0), (0, 0, -4.62428e-44), (0, 0
cd "$(dirname "$0")"
"$ASSIMP6" export in.md5mesh out.obj
