"""Quake III md3 (IDP3 v15): the grammar (`md3.py`) and its scene mapping (`scene.py`)."""

# Importing the package registers its formats.
from . import md3

__all__ = ["md3"]
