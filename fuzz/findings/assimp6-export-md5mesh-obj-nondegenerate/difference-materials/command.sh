#!/bin/sh
# difference:materials: material '0': textures ['0_d.tga', '0_h.tga', '0_local.tga', '0_s.tga'] became ['0_d.tga', '0_h.tga', '0_s.tga']
cd "$(dirname "$0")"
"$ASSIMP6" export in.md5mesh out.obj
