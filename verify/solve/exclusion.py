"""The exclusion test: a box holds no root when the natural interval enclosure of one equation misses 0.

``exclude`` evaluates every equation over the box (and a parameter box) in Arb at ``prec`` bits and
reports the first whose enclosure certainly excludes 0: then F has no root in the box, for every
parameter value (the enclosure contains F_i at every point). Otherwise the answer is UNDECIDED, never
"no": an enclosure that contains 0 says nothing. This is the test the "exclusion" certificate records
and the independent checker repeats (natural form, the same term lists).
"""

from __future__ import annotations

from dataclasses import dataclass

from flint import arb

from ..arith.box import Box
from ..arith.polynomial import PolySystem
from ..arith.precision import check_prec, workprec
from ..errors import BoxError, InputError
from .krawczyk import Status


@dataclass(frozen=True)
class ExclusionResult:
    """EXCLUDED with the excluding ``equation`` and its ``enclosure``, or UNDECIDED (``equation`` None)."""

    status: Status
    equation: int | None
    enclosure: arb | None
    box: Box
    parameters: Box | None
    prec: int

    @property
    def excluded(self) -> bool:
        return self.status is Status.EXCLUDED


def exclude(system: PolySystem, box: Box, parameters: Box | None = None, prec: int = 53) -> ExclusionResult:
    """EXCLUDED if some equation's natural Arb enclosure over ``box`` x ``parameters`` excludes 0."""
    check_prec(prec)
    if not isinstance(box, Box) or box.dim != system.nvars:
        raise BoxError(f"the box must have {system.nvars} components (one per unknown)", field="box")
    if system.nparams:
        if not isinstance(parameters, Box) or parameters.dim != system.nparams:
            raise InputError(f"the system has parameters {system.parameters}: give a Box of "
                             f"{system.nparams} intervals", field="parameters")
    elif parameters is not None and parameters.dim:
        raise InputError("the system has no parameters, but a parameter box was given", field="parameters")
    with workprec(prec):
        values = box.to_arbs() + (parameters.to_arbs() if system.nparams else [])
        for i, value in enumerate(system.evaluate_arb(values)):
            if value > 0 or value < 0:
                return ExclusionResult(Status.EXCLUDED, i, value, box, parameters, prec)
    return ExclusionResult(Status.UNDECIDED, None, None, box, parameters, prec)
