"""A progress bar on stderr for work that takes a while (a fuzz campaign, a conversion's
steps): drawn only where stderr is a terminal, only once the work has run for `after`
seconds (MODELGRAM_PROGRESS_AFTER, default 2), redrawn at most ten times a second (by a
ticker thread too, so one long step, a big file's read, still shows its time) and cleared
when the work ends, so quick work and logs piped to a file never see it."""

from __future__ import annotations

import os
import sys
import threading
import time

WIDTH = 24


def _after() -> float:
    try:
        return float(os.environ.get("MODELGRAM_PROGRESS_AFTER", "2"))
    except ValueError:
        return 2.0


class Progress:
    def __init__(self, label: str, total: int | None = None, *, enabled: bool = True,
                 stream=None):
        self.label, self.total, self.done = label, total, 0
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and _is_terminal(self.stream)
        self.started = time.monotonic()
        self.after = _after()
        self.drawn_at = None
        self.note = ""
        self._lock = threading.Lock()
        self._stop = threading.Event()
        if self.enabled:
            threading.Thread(target=self._tick, daemon=True).start()

    def _tick(self) -> None:
        while not self._stop.wait(0.25):
            self._draw(time.monotonic())

    def advance(self, n: int = 1, note: str | None = None) -> None:
        self.done += n
        if note is not None:
            self.note = note
        if self.enabled:
            self._draw(time.monotonic())

    def _draw(self, now: float) -> None:
        with self._lock:
            if not self.enabled or now - self.started < self.after or (
                    self.drawn_at is not None and now - self.drawn_at < 0.1):
                return
            self.drawn_at = now
            self.stream.write("\r" + self.line(now - self.started) + "\x1b[K")
            self.stream.flush()

    def line(self, seconds: float) -> str:
        if self.total:
            share = min(self.done / self.total, 1.0)
            filled = int(share * WIDTH)
            bar = f"[{'#' * filled}{'.' * (WIDTH - filled)}] {share:4.0%} {self.done}/{self.total}"
        else:
            bar = ""                            # stages: the note says which
        return " ".join(p for p in (self.label, bar, self.note, f"{seconds:.0f}s") if p)

    def close(self) -> None:
        self._stop.set()
        with self._lock:
            if self.enabled and self.drawn_at is not None:
                self.stream.write("\r\x1b[K")
                self.stream.flush()
            self.enabled = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _is_terminal(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
