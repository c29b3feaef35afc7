#!/bin/sh
# signal: killed by SIGABRT
cd "$(dirname "$0")"
assimp export in.md5mesh out.obj
