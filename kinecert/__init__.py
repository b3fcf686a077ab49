"""kinecert: certified interval arithmetic that proves or refutes claims about mechanism designs.

From Python: ``kinecert.check(path_or_toml_text)`` decides every claim of a design (a
:class:`kinecert.api.Report`), ``kinecert.load(path)`` parses and validates one, ``kinecert.recheck(path)``
re-verifies certificates with the independent checker (see kinecert/api.py). They are imported on
first use, so that ``import kinecert`` stays cheap.
"""

__version__ = "0.1.0"
__all__ = ["__version__", "check", "load", "recheck", "Report", "ClaimReport", "Design", "Interval",
           "RecheckReport"]

_API = frozenset(__all__) - {"__version__"}


def __getattr__(name):
    if name in _API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'kinecert' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _API)
