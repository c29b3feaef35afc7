#!/bin/sh
# exit: exit status 10: 50 %ERROR: Failed to load file: Invalid MD3 header: some surfaces are outside the file
cd "$(dirname "$0")"
"$ASSIMP6" export in.md3 out.obj
