"""Ogre XML mesh and skeleton, and `.material` scripts: the grammars (`ogre_mesh.py`,
`ogre_skeleton.py`, `ogre_material.py`), their XSDs, the rules they share (`rules.py`) and the
scene mappings (`scene.py`, `material_scene.py`)."""

# Importing the package registers its formats.
from . import ogre_mesh, ogre_skeleton, ogre_material

__all__ = ["ogre_mesh", "ogre_skeleton", "ogre_material"]
