#!/bin/sh
# exit: exit status 1: 01:45:41: Error: Material with the name BaseWhite already exists.
cd "$(dirname "$0")"
sh -c 'OgreXMLConverter -q in.mesh.xml mid.mesh && OgreXMLConverter -q mid.mesh out.mesh.xml'
