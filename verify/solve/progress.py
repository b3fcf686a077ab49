"""Progress within a long computation: a context-local reporter that the loops of verify/ call.

verify/ never prints. A long loop (the pieces of a certified branch, the leaves of a deviation bound,
the boxes of a paving) calls :func:`tick` where it advances; nothing happens unless a caller installed
a reporter with :func:`reporting` (the command line does, on a terminal, to draw a progress bar).
A tick without a reporter costs one context-variable lookup; with one, calls are forwarded at most
every ``interval`` seconds, so the callback may be slow (it draws) without slowing the loop.

The callback receives ``(stage, done, total)``: ``stage`` a short name ("branch", "deviation",
"paving"), ``done`` and ``total`` floats (``total`` None when the end is not known in advance).
"""

from __future__ import annotations

import contextlib
import time
from contextvars import ContextVar
from typing import Callable, Iterator

Callback = Callable[[str, float, "float | None"], None]

INTERVAL = 0.1   # seconds between two forwarded ticks


class _Reporter:
    __slots__ = ("callback", "interval", "last")

    def __init__(self, callback: Callback, interval: float):
        self.callback, self.interval, self.last = callback, interval, 0.0

    def tick(self, stage: str, done, total) -> None:
        now = time.monotonic()
        if now - self.last < self.interval:
            return
        self.last = now
        self.callback(stage, float(done), None if total is None else float(total))


_REPORTER: ContextVar[_Reporter | None] = ContextVar("kinecert_progress", default=None)


def tick(stage: str, done, total=None) -> None:
    """Report that ``stage`` has done ``done`` of ``total`` (numbers: int, float or fmpq); cheap, rate-limited."""
    reporter = _REPORTER.get()
    if reporter is not None:
        reporter.tick(stage, done, total)


@contextlib.contextmanager
def reporting(callback: Callback | None, interval: float = INTERVAL) -> Iterator[None]:
    """Forward the ticks inside the block to ``callback`` (None: no reporting; the previous reporter
    is kept out either way and restored afterwards)."""
    token = _REPORTER.set(None if callback is None else _Reporter(callback, interval))
    try:
        yield
    finally:
        _REPORTER.reset(token)
