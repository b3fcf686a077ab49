"""The floating-point rounding mode: verify/'s float paths run in IEEE round-to-nearest, whatever the caller set.

Some libraries change the process-wide mode (codac 2 switches to upward rounding when imported and
leaves it so). The outward-rounded float engine stays sound in any mode (one ``nextafter`` step
covers an error below one ulp), but hints and the float preconditioner were tuned for
round-to-nearest. :func:`round_to_nearest` sets it for the duration of a computation and restores
the caller's mode afterwards, through the C library's ``fesetround``.
"""

from __future__ import annotations

import contextlib
from typing import Iterator

_FE_TONEAREST = 0  # the value of FE_TONEAREST on x86-64 and aarch64 (glibc)
_LOADED = []       # the C maths library (or None), loaded on first need: find_library runs ldconfig, tens of ms


def _libm():
    if not _LOADED:
        import ctypes
        import ctypes.util

        name = ctypes.util.find_library("m")
        try:
            _LOADED.append(ctypes.CDLL(name) if name else ctypes.CDLL(None))
        except OSError:  # pragma: no cover - no C library to ask
            _LOADED.append(None)
    return _LOADED[0]


def __getattr__(name: str):
    if name == "_LIBM":   # the library itself, for callers that switch the mode (tests), loaded then
        return _libm()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def is_round_to_nearest(one: float = 1.0, tiny: float = 2.0 ** -53) -> bool:
    """True when float arithmetic rounds to nearest (checked with run-time values, not folded constants)."""
    up = one + tiny == one  # nearest (ties to even) and toward zero/down keep 1
    down = -one - tiny == -one  # nearest and toward zero/up keep -1
    near = one + 1.5 * tiny == one + 2 * tiny  # nearest rounds 1 + 0.75 ulp up; toward zero does not
    return up and down and near


@contextlib.contextmanager
def round_to_nearest() -> Iterator[None]:
    """Run the block in round-to-nearest; restore the caller's rounding mode afterwards."""
    libm = None if is_round_to_nearest() else _libm()
    if libm is None:
        if not is_round_to_nearest():  # pragma: no cover
            raise RuntimeError("the floating-point rounding mode is not round-to-nearest and cannot be set")
        yield
        return
    saved = libm.fegetround()
    libm.fesetround(_FE_TONEAREST)
    try:
        if not is_round_to_nearest():  # pragma: no cover
            raise RuntimeError("could not set round-to-nearest with fesetround")
        yield
    finally:
        libm.fesetround(saved)


def in_round_to_nearest(func):
    """Decorator: run ``func`` under :func:`round_to_nearest`."""
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with round_to_nearest():
            return func(*args, **kwargs)

    return wrapper
