"""One table over every format: what users call (read, load, save, convert, validate, peak
memory), modelgram against the best peer of the same run, the ratio, the target and PASS/MISS.

    python bench/summary.py

The rows come from the format benches (bench/_calls.py appends them to
build/bench/calls.jsonl); `make bench` clears the file first, so the table is one run's.
"""

from __future__ import annotations

import argparse
import sys

from _calls import RESULTS, print_rows, read_rows


def main(argv=None) -> int:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0]).parse_args(argv)
    rows = read_rows(RESULTS)
    if not rows:
        print(f"no rows in {RESULTS}: run the format benches (make bench) first")
        return 1
    print(f"what users call, modelgram against the best peer of the same run ({RESULTS}):\n")
    print_rows(rows)
    verdicts = [r.verdict() for r in rows if r.verdict()]
    print(f"\n{verdicts.count('PASS')} of {len(verdicts)} targets met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
