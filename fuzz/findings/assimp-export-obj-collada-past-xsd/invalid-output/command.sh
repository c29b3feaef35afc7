#!/bin/sh
# invalid-output: STRUCT_UNREADABLE: not well-formed XML: invalid character in attribute value
cd "$(dirname "$0")"
assimp export in.obj out.dae
