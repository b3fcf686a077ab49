"""The exclusion test and its certificate (verify/solve/exclusion.py, proofs.exclusion_certificate)."""

from __future__ import annotations

import pytest
from kinecert.certificates.canonical import seal
from kinecert.certificates.check import check_document
from kinecert.verify.solve import proofs
from kinecert.verify.arith.box import Box
from kinecert.verify.errors import InputError
from kinecert.verify.solve.exclusion import exclude
from kinecert.verify.solve.krawczyk import Status
from kinecert.verify.arith.polynomial import PolySystem

CIRCLE_LINE = PolySystem.from_strings(["x^2 + y^2 - 1", "x - y"], ["x", "y"])


def test_a_box_away_from_the_circle_is_excluded_and_certified():
    box = Box.from_intervals([[2, 3], [-1, 1]])
    result = exclude(CIRCLE_LINE, box)
    assert result.status is Status.EXCLUDED and result.equation == 0
    assert result.enclosure > 0  # x^2 + y^2 - 1 >= 3 on the box
    doc = proofs.exclusion_certificate(CIRCLE_LINE, result, None, "PROVED",
                                       proofs.provenance())
    report = check_document(seal(doc))
    assert report.valid, report.reasons


def test_the_second_equation_can_exclude():
    box = Box.from_intervals([["9/10", "1"], ["1/10", "1/5"]])  # meets the circle, but x > y
    result = exclude(CIRCLE_LINE, box)
    assert result.status is Status.EXCLUDED and result.equation == 1


def test_a_box_with_a_root_is_never_excluded():
    box = Box.from_intervals([["7/10", "3/4"], ["7/10", "3/4"]])  # holds (1/sqrt(2), 1/sqrt(2))
    result = exclude(CIRCLE_LINE, box)
    assert result.status is Status.UNDECIDED and result.equation is None
    with pytest.raises(ValueError):
        proofs.exclusion_certificate(CIRCLE_LINE, result, None, "PROVED", proofs.provenance())


def test_parameters_hold_for_every_value_of_the_box():
    system = PolySystem.from_strings(["x^2 - t"], ["x"], ["t"])
    assert exclude(system, Box.from_intervals([[2, 3]]), Box.from_intervals([[1, 2]])).excluded
    assert not exclude(system, Box.from_intervals([[1, 3]]), Box.from_intervals([[1, 2]])).excluded
    with pytest.raises(InputError):
        exclude(system, Box.from_intervals([[2, 3]]))
