"""COLLADA 1.4.x and 1.5 (`.dae`): the grammar (`collada.py`), checked against the official
Khronos XSDs, found at run time (`schemas.py`). Facts and decisions: spec_notes/collada.md."""

# Importing the package registers its format.
from . import collada

__all__ = ["collada"]
