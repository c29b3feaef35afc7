"""Doom 3 md5 (MD5Version 10): the grammars (`md5mesh.py`, `md5anim.py`, `md5camera.py`) and
their scene mapping (`scene.py`)."""

# Importing the package registers its formats.
from . import md5mesh, md5anim, md5camera

__all__ = ["md5mesh", "md5anim", "md5camera"]
