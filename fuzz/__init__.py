"""Fuzzing: our own reader's robustness campaign (campaign.py), and other people's tools
(tools.py). The public strategies and checks, for a user's own tests:

    scenes(...)                      scenes with edge-case knobs (edge_scenes.py)
    documents(format)                valid documents of a format, from its grammar
    check_exporter(cmd, from_, to, scene)    run an exporter on one scene and judge it
    check_importer(cmd, format, data, name)  run an importer on one file
    fuzz_exporter / fuzz_importer    whole campaigns, shrunk reproducers (the CLI's)
"""

_EXPORTS = {"scenes": "edge_scenes", "documents": "strategies",
            "check_exporter": "tools", "check_importer": "tools",
            "fuzz_exporter": "tools", "fuzz_importer": "tools"}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        import importlib
        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
