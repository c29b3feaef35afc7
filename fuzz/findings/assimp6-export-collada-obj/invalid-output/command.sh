#!/bin/sh
# invalid-output: TEXT_CORNER: f: '1/' is not a corner of the form v, v/vt, v//vn or v/vt/vn; TEXT_CORNER: f: '2/' is not a corner of the form v, v/vt, v//vn or v/vt/vn; TEXT_CORNER: f: '3/' is not a corner of the form
cd "$(dirname "$0")"
"$ASSIMP6" export in.dae out.obj
