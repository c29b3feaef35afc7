"""modelgram: read, write and validate classic 3D model formats losslessly.

    doc = modelgram.read("tris.md2")          # the format-level document, lossless
    modelgram.write(doc, "copy.md2")          # byte-identical when untouched
    scene = modelgram.load("tris.md2")        # the shared scene model
    modelgram.save(scene, "out.md2")          # encode a scene into any writable format
    plan = modelgram.convert("a.md3", "b.md2")  # load, say what changes, then save
    report = modelgram.validate("tris.md2")   # every finding, with codes and locations

Heavy modules (numpy, construct, lxml, hypothesis) load on first use, not on import.
"""

__version__ = "0.1.0"

__all__ = ["read", "write", "load", "save", "convert", "validate", "parse", "dumps", "formats",
           "Document", "Scene", "Report", "ModelgramError"]


def __getattr__(name):
    if name in ("read", "write", "load", "save", "convert", "parse", "dumps"):
        from modelgram.runtime import api
        return getattr(api, name)
    if name == "validate":
        from modelgram.runtime.validate import validate
        return validate
    if name == "Report":
        from modelgram.runtime.validate import Report
        return Report
    if name == "formats":
        from modelgram.runtime.registry import formats
        return formats
    if name == "Document":
        from modelgram.runtime.document import Document
        return Document
    if name == "Scene":
        from modelgram.runtime.scene import Scene
        return Scene
    if name == "ModelgramError":
        from modelgram.runtime.errors import ModelgramError
        return ModelgramError
    raise AttributeError(f"module 'modelgram' has no attribute {name!r}")
