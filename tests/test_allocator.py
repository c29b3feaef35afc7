"""runtime/allocator.py: the C allocator's thresholds, set once on the first parse."""

import os
import subprocess
import sys

import pytest

from modelgram.runtime import allocator

CHILD = """
import sys
from modelgram.runtime import allocator, api
first = allocator._done
api.parse(b"MD5Version 10\\ncommandline \\"\\"\\nnumJoints 0\\nnumMeshes 0\\njoints {\\n}\\n", "md5mesh")
print(first, allocator._done, allocator.tune())
"""


def _child(**env):
    proc = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True,
                          env={**os.environ, **env}, check=True)
    return proc.stdout.split()


def test_the_first_parse_tunes_once():
    # not before a parse; done by it; a second call does nothing
    assert _child() == ["False", "True", "False"]


def test_tune_is_idempotent():
    allocator.tune()
    assert allocator.tune() is False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_system_allocator_left_alone_when_asked():
    code = ("import os; from modelgram.runtime import allocator; "
            "print(allocator.tune())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "MODELGRAM_MALLOC": "system"}, check=True)
    assert out.stdout.split() == ["False"]
