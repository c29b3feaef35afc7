"""Quake III md4 and Raven's MDR skeletal models: the grammars (`md4.py`, `mdr.py`) and
their scene mapping (`scene.py`)."""

# Importing the package registers its formats.
from . import md4, mdr

__all__ = ["md4", "mdr"]
