"""Wavefront OBJ and its MTL material library: the grammars (`obj.py`, `mtl.py`), their own
rules (`rules.py`) and the scene mapping (`scene.py`)."""

# Importing the package registers its formats.
from . import obj, mtl

__all__ = ["obj", "mtl"]
