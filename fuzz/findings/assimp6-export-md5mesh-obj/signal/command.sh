#!/bin/sh
# signal: killed by SIGABRT
cd "$(dirname "$0")"
"$ASSIMP6" export in.md5mesh out.obj
