"""Load a COLLADA document with pycollada and write it back: pycollada's writer as a
converter for `modelgram fuzz-exporter`.

    python examples/pycollada_roundtrip.py IN.dae OUT.dae

    modelgram fuzz-exporter --from collada --to collada \\
        --cmd 'python /path/to/examples/pycollada_roundtrip.py {in} {out}'

The tool runs in a temporary folder: name the script (and a python that has pycollada) by
absolute paths. pycollada keeps each element's XML node and saves it back (`Collada.write`),
so what it does not touch should come out as it went in.
"""

from __future__ import annotations

import sys

import collada


def main(source: str, target: str) -> None:
    document = collada.Collada(source)
    document.write(target)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
