"""The C allocator's settings for bulk numpy work: temporaries that stay in the heap.

glibc's malloc serves a request of 128 KiB or more by mmap and gives the pages back on free,
so every such numpy temporary (a 30,000-number int64 column is 240 KiB) costs fresh pages:
one page fault per 4 KiB, and on a virtual machine a fault is dear (measured here: `a - 1 - 5`
on 30,000 int64, two such temporaries, took 230 us; 19 us with the settings below, 8 us into
an array made before). glibc raises that threshold
itself when an mmapped chunk is freed (up to 32 MiB, trimming the heap above twice it), but
only to the size of the last one freed, so a parse of many columns keeps paying. `tune` sets
the two at the values glibc's own heuristic reaches at most: requests up to 32 MiB come from
the heap, and up to 64 MiB of freed heap is kept for the next ones rather than given back.

Done once, on the first parse or load (registry.FormatSpec.parse), on glibc only;
MODELGRAM_MALLOC=system in the environment leaves the allocator as it is.
"""

from __future__ import annotations

import os
import sys

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3       # glibc's malloc.h
MMAP_THRESHOLD = 32 << 20                          # glibc's DEFAULT_MMAP_THRESHOLD_MAX (64-bit)
TRIM_THRESHOLD = 2 * MMAP_THRESHOLD                # what glibc pairs with it

_done = False


def tune() -> bool:
    """Set the thresholds (once); whether they were set."""
    global _done
    if _done:
        return False
    _done = True
    if not sys.platform.startswith("linux") or os.environ.get("MODELGRAM_MALLOC") == "system":
        return False
    try:
        if not (os.confstr("CS_GNU_LIBC_VERSION") or "").startswith("glibc"):
            return False
        import ctypes
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, ValueError):
        return False
    global _tuned
    _tuned = bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and \
        bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD))
    return _tuned


_tuned = False


def trim() -> None:
    """Give the free pages the heap keeps back to the system (glibc's malloc_trim), where
    `tune` set the thresholds: after a read whose temporaries are all freed, so that they
    do not stay resident under what is made next (a scene from the arrays read)."""
    if _tuned:
        import ctypes
        ctypes.CDLL(None).malloc_trim(0)
