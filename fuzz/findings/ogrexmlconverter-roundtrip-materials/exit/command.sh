#!/bin/sh
# exit: exit status 1: 01:46:24: Error: The Mesh you have supplied does not have its bounds completely defined. Define them first before exporting.
cd "$(dirname "$0")"
sh -c 'OgreXMLConverter -q in.mesh.xml mid.mesh && OgreXMLConverter -q mid.mesh out.mesh.xml'
