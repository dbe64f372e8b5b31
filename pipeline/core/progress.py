"""Progress of the long steps (BEM solves, batches, builds, samplings), told to a callback.

The pipeline never prints: a step that can take more than a few seconds takes an optional
``progress`` reporter — any callable taking an :class:`Update` — and tells it when it starts,
as it advances and when it ends.  What the user sees is chosen by whoever calls the pipeline
(the command line draws a bar on a terminal, writes a plain line now and then in a CI log,
and nothing with ``-q``); ``None`` means nobody is listening.

    with progress.task(report, "solving hull.stl", total=6) as t:
        for problem in problems:
            ...
            t.advance(note=problem.name)
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Optional


@dataclass(frozen=True)
class Update:
    """Where a step stands: ``done`` of ``total`` items (``total`` None: not known)."""
    task: str                       # what is being done, said once ("solving hull.stl: ...")
    done: int = 0
    total: Optional[int] = None
    note: str = ""                  # the item just finished, or the closing summary
    finished: bool = False
    elapsed: float = 0.0            # seconds since the step started

    @property
    def fraction(self) -> Optional[float]:
        if not self.total:
            return None
        return min(1.0, self.done / self.total)


Reporter = Callable[[Update], None]


class Task:
    """One long step: tells ``report`` (if any) its start, each advance and its end."""

    def __init__(self, report: Optional[Reporter], name: str, total: Optional[int] = None,
                 clock: Callable[[], float] = time.perf_counter):
        self.report, self.name, self.total, self.done = report, name, total, 0
        self._clock = clock
        self._start = clock()
        self._finished = False
        self._tell("")

    @property
    def elapsed(self) -> float:
        return self._clock() - self._start

    def _tell(self, note: str, finished: bool = False) -> None:
        if self.report is not None:
            self.report(Update(self.name, self.done, self.total, note, finished, self.elapsed))

    def advance(self, n: int = 1, note: str = "") -> None:
        self.done += n
        self._tell(note)

    def finish(self, note: str = "") -> None:
        """The step is over (``note``: its summary, e.g. "solved in 4.2 s"); told once."""
        if not self._finished:
            self._finished = True
            self._tell(note, finished=True)

    def __enter__(self) -> "Task":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.finish()
        # on an error nothing more is told: the error itself is the last word


def task(report: Optional[Reporter], name: str, total: Optional[int] = None) -> Task:
    return Task(report, name, total)


def forward(report: Optional[Reporter], prefix: str) -> Optional[Reporter]:
    """A reporter for a sub-step that passes its updates on with ``prefix`` in front of the
    task's name (a build's stage, a study's depth)."""
    if report is None:
        return None

    def tell(update: Update) -> None:
        report(Update(f"{prefix}{update.task}", update.done, update.total, update.note,
                      update.finished, update.elapsed))
    return tell
