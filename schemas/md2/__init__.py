"""Quake II md2 (IDP2 v8): the grammar (`md2.py`) and its scene mapping (`scene.py`)."""

# Importing the package registers its formats.
from . import md2

__all__ = ["md2"]
