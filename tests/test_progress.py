"""Progress bars (runtime/progress.py) on a real terminal: `modelgram fuzz` and `modelgram
convert` run under a pseudo-terminal draw one on stderr once the work has run a while
(MODELGRAM_PROGRESS_AFTER seconds: 0 here, so a short campaign shows it) and clear it at the
end; -q, or stderr that is no terminal, draw none."""

from __future__ import annotations

import os
import pty
import subprocess
import sys

import pytest

from conftest import CORPUS

FAERIE = CORPUS / "md2" / "assimp" / "faerie.md2"


def _on_a_terminal(*args, env_after="0"):
    """Run the command line with stderr on a pseudo-terminal: (exit code, what it drew)."""
    primary, secondary = pty.openpty()
    env = {**os.environ, "MODELGRAM_PROGRESS_AFTER": env_after}
    proc = subprocess.Popen([sys.executable, "-m", "modelgram.runtime.cli", *map(str, args)],
                            stdout=subprocess.DEVNULL, stderr=secondary, env=env)
    os.close(secondary)
    drawn = b""
    while True:
        try:
            chunk = os.read(primary, 65536)
        except OSError:                         # the child closed the terminal
            break
        if not chunk:
            break
        drawn += chunk
    os.close(primary)
    return proc.wait(timeout=300), drawn.decode(errors="replace")


@pytest.fixture(autouse=True)
def _corpus():
    if not FAERIE.exists():
        pytest.skip("corpus file missing")


def test_a_fuzz_campaign_draws_a_bar_and_clears_it():
    code, drawn = _on_a_terminal("fuzz", FAERIE, "--mutations", "300", "--truncations", "20")
    assert code == 0
    assert "\rfuzz faerie.md2 [" in drawn and "/321" in drawn
    assert drawn.rstrip("\n").endswith("\x1b[K") or "\r\x1b[K" in drawn     # cleared


def test_quiet_and_a_pipe_draw_none(tmp_path):
    code, drawn = _on_a_terminal("fuzz", FAERIE, "--mutations", "50", "--truncations", "5", "-q")
    assert code == 0 and "fuzz faerie.md2 [" not in drawn
    piped = subprocess.run([sys.executable, "-m", "modelgram.runtime.cli", "fuzz", str(FAERIE),
                            "--mutations", "50", "--truncations", "5"], capture_output=True,
                           text=True, env={**os.environ, "MODELGRAM_PROGRESS_AFTER": "0"})
    assert piped.returncode == 0 and "\r" not in piped.stderr


def test_quick_work_draws_none_and_a_conversion_names_its_stage(tmp_path):
    code, drawn = _on_a_terminal("fuzz", FAERIE, "--mutations", "20", "--truncations", "2",
                                 env_after="60")
    assert code == 0 and "fuzz faerie.md2" not in drawn
    code, drawn = _on_a_terminal("convert", CORPUS / "md5/katsbits_bob/Bob.md5mesh",
                                 tmp_path / "bob.md2", "--anim",
                                 CORPUS / "md5/katsbits_bob/Bob.md5anim")
    assert code == 0
    assert "\rconvert Bob.md5mesh writing bob.md2" in drawn


def test_one_long_step_still_shows_its_time():
    """A read that takes a while draws the bar while it runs (a ticker, not only between
    steps): a big OBJ converted, the bar showing 'reading' before the plan is said."""
    import tempfile
    with tempfile.TemporaryDirectory() as folder:
        big = os.path.join(folder, "grid.obj")
        n = 600
        with open(big, "w") as f:
            f.writelines(f"v {i % n} {i // n} 0\n" for i in range(n * n))
            f.writelines(f"f {i + 1} {i + 2} {i + n + 2} {i + n + 1}\n"
                         for i in range(n * (n - 1)) if (i + 1) % n)
        code, drawn = _on_a_terminal("convert", big, os.path.join(folder, "g.md3"), "-q")
        assert "convert grid.obj" not in drawn                  # -q: no bar
        # drawn 0.3 s in: by the ticker, while the read (over a second here) runs
        code, drawn = _on_a_terminal("convert", big, os.path.join(folder, "g.mesh.xml"),
                                     env_after="0.3")
        assert code == 0 and "\rconvert grid.obj reading" in drawn


def test_validate_draws_a_bar_over_many_files():
    files = [FAERIE] * 40
    code, drawn = _on_a_terminal("validate", *files)
    assert code == 0 and "\rvalidate [" in drawn and "faerie.md2" in drawn
    code, drawn = _on_a_terminal("validate", "-q", *files)
    assert code == 0 and "\rvalidate [" not in drawn
