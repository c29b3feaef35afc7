"""Autodesk FBX: the binary node layer (`fbx.py`, on the binary engine's nested records)."""

# Importing the package registers its formats.
from . import fbx, fbx_ascii

__all__ = ["fbx", "fbx_ascii"]
