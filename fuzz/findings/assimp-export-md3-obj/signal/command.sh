#!/bin/sh
# signal: killed by SIGSEGV
cd "$(dirname "$0")"
assimp export in.md3 out.obj
