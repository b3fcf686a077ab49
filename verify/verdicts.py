"""The interface of every claim checker: its budgets (``Options``), the verdicts (PROVED, REFUTED, UNDECIDED)
and the result object it returns."""

from __future__ import annotations

import contextlib
import enum
from dataclasses import dataclass, field
from typing import Any, Callable

from .arith.precision import DEFAULT_PREC
from .solve.progress import reporting


class Verdict(str, enum.Enum):
    """The three outcomes of a claim. PROVED and REFUTED always carry a certificate."""

    PROVED = "PROVED"
    REFUTED = "REFUTED"
    UNDECIDED = "UNDECIDED"


@dataclass
class ClaimResult:
    """What a claim checker decided, why (``reason`` when UNDECIDED), its figures and its certificate.

    ``figures`` hold JSON-ready values: exact numbers or outward-rounded decimal strings, enclosures as
    ``{"lo", "hi"}``. ``certificate`` is the unsealed certificate document (None when UNDECIDED).
    """

    index: int
    kind: str
    verdict: Verdict
    expect: Verdict
    reason: str | None = None
    figures: dict[str, Any] = field(default_factory=dict)
    certificate: dict | None = None

    def __post_init__(self):
        if self.verdict is not Verdict.UNDECIDED and self.certificate is None:
            raise ValueError(f"claim {self.index}: a {self.verdict.value} verdict needs a certificate")
        if self.verdict is Verdict.UNDECIDED and not self.reason:
            raise ValueError(f"claim {self.index}: an UNDECIDED verdict needs a reason")

    @property
    def as_expected(self) -> bool:
        return self.verdict is self.expect


@dataclass(frozen=True)
class Options:
    """Budgets for one claim: caps (the command line's, else these defaults) that a claim may only lower.

    A claim's own ``seconds``, ``max_boxes`` or ``max_prec`` (designfile.Claim) applies when it is
    smaller than these; a claim asking for more gets these (see :meth:`for_claim`). So ``kinecert
    check --seconds 5`` spends at most 5 seconds per claim, whatever the design file says.

    ``progress``: an optional callback ``(stage, done, total)`` for progress within a claim (the
    pieces of a branch, the leaves of a deviation bound, the boxes of a paving; verify/solve/progress.py).
    A claim checker runs under :meth:`reporting`; the callback only ever sees counts, never a verdict.
    """

    seconds: float = 120.0
    max_boxes: int = 500_000
    max_prec: int = 212
    prec: int = DEFAULT_PREC
    progress: Callable[[str, float, float | None], None] | None = field(default=None, compare=False, repr=False)

    def reporting(self):
        """A context in which the loops of verify/ report to ``progress`` (rate-limited); when None, the
        caller's reporter (if any) stays in place."""
        return contextlib.nullcontext() if self.progress is None else reporting(self.progress)

    def for_claim(self, claim) -> "Options":
        """The budgets of a designfile.Claim: for each of seconds, max_boxes and max_prec, the smaller of
        the claim's own (when it sets one) and these."""
        def capped(own, cap):
            return cap if own is None else min(own, cap)

        return Options(capped(claim.seconds, self.seconds), capped(claim.max_boxes, self.max_boxes),
                       capped(claim.max_prec, self.max_prec), self.prec, self.progress)
