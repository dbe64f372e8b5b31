"""What the command line shows of the pipeline's progress (:mod:`pipeline.core.progress`).

On a terminal (stderr is a tty): one line redrawn in place, a bar when the total is known;
elsewhere (CI logs, files): plain lines — the start, then (after the first two seconds) one
every ``interval`` seconds or every tenth of the way, whichever comes first, and the end;
with ``-q``: nothing.  All on
stderr, so stdout keeps only what the user asked for.
"""
from __future__ import annotations

import sys
import time
from typing import Callable, Optional, TextIO

from auvmodel.pipeline.core.progress import Reporter, Update

BAR_WIDTH = 24


def _count(u: Update) -> str:
    return f"{u.done}/{u.total}" if u.total else f"{u.done}"


class TerminalBar:
    """``task [#####-----] 3/6 note  12 s`` redrawn in place, at most ``fps`` times a second;
    a finished task leaves its summary line."""

    def __init__(self, stream: TextIO, fps: float = 8.0,
                 clock: Callable[[], float] = time.monotonic):
        self.stream, self.period, self.clock = stream, 1.0 / fps, clock
        self._last = -1e9
        self._width = 0

    def _draw(self, text: str, end: str = "") -> None:
        pad = max(0, self._width - len(text))
        self.stream.write("\r" + text + " " * pad + end)
        self.stream.flush()
        self._width = 0 if end else len(text)

    def __call__(self, u: Update) -> None:
        if u.finished:
            self._draw(f"{u.task}: {u.note or 'done'} ({u.elapsed:.1f} s)", end="\n")
            return
        now = self.clock()
        if now - self._last < self.period and u.done != 0:
            return
        self._last = now
        frac = u.fraction
        bar = "" if frac is None else \
            "[" + "#" * round(frac * BAR_WIDTH) + "-" * (BAR_WIDTH - round(frac * BAR_WIDTH)) + "] "
        note = f" {u.note}" if u.note else ""
        self._draw(f"{u.task} {bar}{_count(u)}{note}  {u.elapsed:.0f} s")


class PlainLines:
    """One line at the start, then — once the step has run ``after`` seconds — one every
    ``interval`` seconds or each further tenth of the total, and one at the end: readable
    in a log that does not redraw, and two lines only for a step of a second or two."""

    def __init__(self, stream: TextIO, interval: float = 5.0, after: float = 2.0):
        self.stream, self.interval, self.after = stream, interval, after
        self._said: dict[str, tuple[float, int]] = {}   # task -> (elapsed, tenths) last said

    def _line(self, text: str) -> None:
        self.stream.write(text + "\n")
        self.stream.flush()

    def __call__(self, u: Update) -> None:
        if u.finished:
            self._said.pop(u.task, None)
            self._line(f"{u.task}: {u.note or 'done'} ({u.elapsed:.1f} s)")
            return
        if u.task not in self._said:
            self._said[u.task] = (u.elapsed, int(10 * (u.fraction or 0.0) + 1e-9))
            self._line(f"{u.task}" + (f" ({u.total} steps)" if u.total else ""))
            return
        at, tenth = self._said[u.task]
        now_frac = u.fraction
        now_tenth = int(10 * now_frac + 1e-9) if now_frac is not None else 0
        if u.elapsed < self.after:
            return
        if u.elapsed - at >= self.interval or now_tenth > tenth:
            self._said[u.task] = (u.elapsed, now_tenth)
            pct = f" ({100 * now_frac:.0f} %)" if now_frac is not None else ""
            note = f", {u.note}" if u.note else ""
            self._line(f"{u.task}: {_count(u)}{pct}{note}, {u.elapsed:.0f} s")


def reporter(quiet: bool = False, stream: Optional[TextIO] = None) -> Optional[Reporter]:
    """The sink for this run: None with ``quiet``; a bar on a terminal, lines otherwise."""
    if quiet:
        return None
    stream = stream or sys.stderr
    isatty = getattr(stream, "isatty", None)
    return TerminalBar(stream) if isatty is not None and isatty() else PlainLines(stream)
