"""Explicit working precision for Arb: a context manager around python-flint's process-global ``ctx.prec``."""

from __future__ import annotations

import contextlib
from typing import Iterator

from flint import ctx

from ..errors import PrecisionError

MIN_PREC = 20
MAX_PREC = 4096
DEFAULT_PREC = 53
DEFAULT_MAX_PREC = 848  # 53 * 2**4: the ladder 53, 106, 212, 424, 848


def check_prec(prec: int, field: str = "prec") -> int:
    """Return ``prec`` if it is an integer in [MIN_PREC, MAX_PREC], else raise PrecisionError."""
    if isinstance(prec, bool) or not isinstance(prec, int):
        raise PrecisionError(f"precision must be an integer number of bits, got {prec!r}", field=field)
    if not MIN_PREC <= prec <= MAX_PREC:
        raise PrecisionError(
            f"precision must lie in [{MIN_PREC}, {MAX_PREC}] bits, got {prec}", field=field
        )
    return prec


@contextlib.contextmanager
def workprec(prec: int) -> Iterator[int]:
    """Set flint's working precision to ``prec`` bits inside the block and restore it afterwards."""
    check_prec(prec)
    saved = ctx.prec
    ctx.prec = prec
    try:
        yield prec
    finally:
        ctx.prec = saved


def precision_ladder(start: int = DEFAULT_PREC, cap: int = DEFAULT_MAX_PREC) -> list[int]:
    """The precisions tried in turn: start, 2*start, 4*start, ... up to and including ``cap``."""
    check_prec(start, "prec")
    check_prec(cap, "max_prec")
    if cap < start:
        raise PrecisionError(f"max_prec ({cap}) is below the starting precision ({start})", field="max_prec")
    ladder = [start]
    while ladder[-1] * 2 <= cap:
        ladder.append(ladder[-1] * 2)
    if ladder[-1] != cap:
        ladder.append(cap)
    return ladder
