"""The one hierarchy of bad-input errors raised by verify/ (outcomes are result objects, never exceptions)."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: the message names the file, the field and the offending value.

    ``file`` and ``field`` are kept as attributes so that the command line can report them in
    JSON (``{"file", "error": {"field", "message"}}``) without parsing the message.
    """

    def __init__(self, message: str, *, field: str | None = None, file: str | None = None):
        self.field = field
        self.file = file
        self.detail = message
        super().__init__(self._compose())

    def _compose(self) -> str:
        where = ""
        if self.file:
            where += f"{self.file}: "
        if self.field:
            where += f"{self.field}: "
        return where + self.detail

    def in_file(self, file: str) -> "InputError":
        """Return the same error, located in ``file`` (keeps the subclass)."""
        self.file = file
        self.args = (self._compose(),)
        return self


class NumberError(InputError):
    """A number that is not in the number grammar of docs/formats.md (or is inf/nan)."""


class SystemError_(InputError):
    """A polynomial system that does not fit the operation (not square, unknown variable, ...)."""


class BoxError(InputError):
    """An empty, inverted or non-finite box."""


class PrecisionError(InputError):
    """A precision outside [MIN_PREC, MAX_PREC] bits."""


class DesignError(InputError):
    """A design file that is malformed or does not describe a valid mechanism."""
