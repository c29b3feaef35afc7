#!/bin/sh
# exit: exit status 10: ERROR: Failed to load file: Invalid MD3 header: some surfaces are outside the file
cd "$(dirname "$0")"
assimp export in.md3 out.obj
