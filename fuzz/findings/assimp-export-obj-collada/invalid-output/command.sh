#!/bin/sh
# invalid-output: COLLADA_SCHEMA: Element 'library_images': Missing child element(s). Expected is one of ( asset, image ).; COLLADA_SCHEMA: Element 'geometry', attribute 'name': '0' is not a valid value of the atomic t
cd "$(dirname "$0")"
assimp export in.obj out.dae
