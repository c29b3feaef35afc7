#!/bin/sh
# signal: killed by SIGSEGV
cd "$(dirname "$0")"
assimp info in.md3 -r
