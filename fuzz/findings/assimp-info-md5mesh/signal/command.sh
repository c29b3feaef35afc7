#!/bin/sh
# signal: killed by SIGABRT
cd "$(dirname "$0")"
assimp info in.md5mesh -r
