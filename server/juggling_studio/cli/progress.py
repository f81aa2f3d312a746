"""Progress bars: tqdm on a terminal; a few plain lines in a log.

tqdm redraws its line with `\\r` on every refresh, which a file or a pipe keeps as one line per
update (a 1000-catch run wrote 1000 of them). Off a terminal a bar writes a line at each tenth of
the way, at least one every HEARTBEAT_S while it moves (a tenth of a million-catch walk took an hour), and one
at the end.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

PLAIN_STEPS = 10
"""Lines a plain bar writes (plus the last one)."""
HEARTBEAT_S = 600.0
"""Seconds after which a plain bar that moved writes a line even between tenths."""


class PlainProgress:
    """tqdm's `update`, `n` + `refresh` and `close`, printed as `desc: n/total unit (p %, t s)` lines."""

    def __init__(self, total: int, desc: str, unit: str, file: TextIO) -> None:
        self.total, self.desc, self.unit, self.file = max(0, total), desc, unit, file
        self.n = 0
        self._shown = -1  # last tenth written
        self._start = self._last = time.monotonic()
        self._closed = False

    def update(self, k: int = 1) -> None:
        self.n += k
        self.refresh()

    def refresh(self) -> None:
        step = PLAIN_STEPS * self.n // self.total if self.total else PLAIN_STEPS
        if step > self._shown and step < PLAIN_STEPS:
            self._shown = step
            self._write()
        elif step < PLAIN_STEPS and time.monotonic() - self._last >= HEARTBEAT_S:
            self._write()

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._write()

    def _write(self) -> None:
        self._last = time.monotonic()
        percent = f"{100 * self.n / self.total:.0f} %" if self.total else "-"
        print(f"{self.desc}: {self.n}/{self.total} {self.unit} ({percent}, {time.monotonic() - self._start:.1f} s)",
              file=self.file, flush=True)


def progress_bar(total: int, desc: str, unit: str, file: TextIO | None = None, **tqdm_options: Any) -> Any:
    """A tqdm bar when `file` (default stderr) is a terminal, else a PlainProgress."""
    file = file or sys.stderr
    if file.isatty():
        from tqdm import tqdm

        return tqdm(total=total, desc=desc, unit=unit, file=file, **tqdm_options)
    return PlainProgress(total, desc, unit, file)
