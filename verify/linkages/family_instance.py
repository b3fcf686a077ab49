"""A design recognised as an instance of a proved straight-line family: its exact claim PROVED from the family's
certificate without the per-instance branch of pieces, norm and pin (certificate kind family-instance; the
argument is certificates/check/family_instance.py's).

``recognise(linkage)`` maps the design onto a family of verify/linkages/family_catalog.py whose line holds in
every conjugate (level = radicals): design points to family points by name (the crank's pivot and point to the
family's crank step), the parameter values solved exactly from the design's fixed coordinates, crank radius
and bar lengths (one unknown parameter at a time, from a monomial equation with a rational root). Nothing is
believed: the certificate is built and handed to the independent checker, and only a valid one is returned.
What the checker verifies (the family certificate, region membership, the design's equations identically,
the tracer and the line, Sturm sign conditions over the τ range, the pin at the start) is all exact.

Guarantee: ``prove_instance`` returns a PROVED family-instance certificate that the independent checker has
accepted, or None (the caller then runs the per-instance proof).
"""

from __future__ import annotations

import os
import time
from fractions import Fraction
from math import isqrt

from kinecert.certificates.canonical import parse_polynomial, rational_text, seal

from ..arith.polynomial import poly_text
from ..solve.proofs import _document, branch_certificate
from .model import branch, certificate_design

# Off by default until the catalog and the tests that expect tower-norm for these examples are updated (the lead):
# KINECERT_FAMILY_INSTANCES=1 in the environment, or ENABLED = True, turns the family path on.
ENABLED = os.environ.get("KINECERT_FAMILY_INSTANCES") == "1"
START_WIDTH = Fraction(1, 10 ** 6)   # the τ width of the start branch (the assembly's piece)
EVERY_CONJUGATE = ("peaucellier", "hart-inversor", "sylvester-kempe")   # level = radicals, radicands in Q[τ, p]
_FAMILY_DOCS: dict = {}


def _family_doc(name: str) -> dict:
    """The family's sealed family-norm certificate (proved once per process)."""
    if name not in _FAMILY_DOCS:
        from . import family_catalog, family_spec

        family = family_catalog.FAMILIES[name]
        result = family_spec.prove(family)
        _FAMILY_DOCS[name] = seal(family_spec.certificate(family, result)) if result.proved else None
    return _FAMILY_DOCS[name]


def _root(value: Fraction, e: int) -> Fraction | None:
    """The positive rational e-th root of value (e = 1, 2), or None."""
    if e == 1:
        return value if value > 0 else None
    if e != 2 or value <= 0:
        return None
    n, d = isqrt(value.numerator), isqrt(value.denominator)
    return Fraction(n, d) if n * n == value.numerator and d * d == value.denominator else None


def _solve(equations: list, params: list) -> dict | None:
    """Parameter values from equations poly(params) = value (exact), one monomial unknown at a time."""
    known: dict = {}
    progress = True
    while progress and len(known) < len(params):
        progress = False
        for poly, value in equations:
            rest, unknown = Fraction(0), []
            for exps, c in poly.items():
                free = [(params[i], e) for i, e in enumerate(exps) if e and params[i] not in known]
                if not free:
                    term = Fraction(c)
                    for i, e in enumerate(exps):
                        term *= known.get(params[i], 1) ** e
                    rest += term
                else:
                    unknown.append((exps, c, free))
            if len(unknown) != 1 or len(unknown[0][2]) != 1:
                continue
            exps, c, [(p, e)] = unknown[0]
            coef = Fraction(c)
            for i, x in enumerate(exps):
                if x and params[i] != p:
                    coef *= known[params[i]] ** x
            if coef == 0:
                continue
            root = _root((value - rest) / coef, e)
            if root is not None:
                known[p] = root
                progress = True
    return known if len(known) == len(params) else None


def recognise(linkage, family_name: str):
    """(values, {design point: family point}) when the design's numbers determine the family's parameters, else
    None (a hint for ``prove_instance``; the checker decides)."""
    from . import family_catalog, family_spec

    family = family_catalog.FAMILIES[family_name]
    data = family_spec.certificate_data(family)
    params = list(family.params)
    steps = {s["name"]: s for s in data["steps"]}
    crank = next((s for s in data["steps"] if "crank" in s), None)
    drv = linkage.driver
    if crank is None or linkage.slides:
        return None
    names = {drv.pivot: crank["crank"]["pivot"], drv.point: crank["name"]}
    for p in linkage.points:
        if p not in names and p in steps and p not in names.values():
            names[p] = p
    equations = []
    try:
        radius = Fraction(str(drv.length.as_rational()))
        equations.append((parse_polynomial(crank["crank"]["radius"], params), abs(radius)))
        for p, pos in linkage.ground.items():
            q = names.get(p)
            if q in steps and "fixed" in steps[q]:
                for text, v in zip(steps[q]["fixed"], pos):
                    equations.append((parse_polynomial(text, params), Fraction(str(v.as_rational()))))
        for bar in linkage.bars:
            a, b = names.get(bar.a), names.get(bar.b)
            for pa, pb, rho in data["bars"]:
                if {pa, pb} == {a, b}:
                    length = Fraction(str(bar.length.as_rational()))
                    equations.append((parse_polynomial(rho, params), length * length))
    except (AttributeError, ValueError, TypeError):
        return None
    values = _solve(equations, params)
    return None if values is None else ([values[p] for p in params], names)


def prove_instance(decision):
    """A checked PROVED family-instance certificate for ``decision``'s exact claim (check.py's _Decision) and the
    figures, or None."""
    from kinecert.certificates.check import check_document

    linkage, sl = decision.linkage, decision.sl
    if not ENABLED:
        return None
    if sl.tolerance is not None or sl.line is None or not all(v.is_rational() for v in sl.line):
        return None
    if linkage.model.radicals or linkage.assembly is None:
        return None
    line = [v.as_rational() for v in sl.line]
    start = time.perf_counter()
    system = linkage.model.system
    for name in EVERY_CONJUGATE:
        found = recognise(linkage, name)
        if found is None:
            continue
        values, names = found
        fam = _family_doc(name)
        if fam is None:
            continue
        assign = {}
        for joint, (i, j) in linkage.model.joint_unknowns.items():
            if joint not in names:
                break
            assign[system.names[i]] = [names[joint], "x"]
            assign[system.names[j]] = [names[joint], "y"]
        else:
            doc = _certificate(decision, fam, values, assign, line)
            if doc is None:
                continue
            for signs in ([1], [-1]):
                doc["data"]["pin"]["signs"] = signs * len(doc["data"]["pin"]["signs"])
                sealed = seal(doc)
                report = check_document(sealed)
                if report.valid and report.verdict == "PROVED":
                    figures = {"exact_method": "family-instance", "family": name,
                               "family_values": dict(zip(fam["data"]["parameters"], (rational_text(v) for v in values))),
                               "per_instance_pin": False, "start_pieces": len(doc["data"]["start"]["pieces"]),
                               "family_instance_seconds": round(time.perf_counter() - start, 3)}
                    return doc, figures
    return None


def _certificate(decision, fam: dict, values: list, assign: dict, line: list) -> dict | None:
    from flint import fmpq

    linkage = decision.linkage
    t_start, t_end = decision.tau_lo, decision.claim_tau[1]
    lo, hi = min(t_start, decision.claim_tau[0]), t_end
    k = sum(1 for s in fam["data"]["steps"] if "dyad" in s and "root" not in s["dyad"])
    width = fmpq(START_WIDTH.numerator, START_WIDTH.denominator)
    br = branch(linkage, linkage.assembly, (t_start, min(t_start + width, t_end)), seconds=decision.opts.seconds)
    if not br.pieces or br.reached < min(t_start + width, t_end):
        return None
    prov = decision.prov()
    start = branch_certificate(br, None, "PROVED", prov)["data"]
    piece = br.pieces[0]
    t_pin = (piece.t_lo + piece.t_hi) / 2
    X, Y, W = (poly_text(p, linkage.model.system.names) for p in decision.tracer.homogeneous)
    q = lambda v: rational_text(Fraction(int(v.p), int(v.q)) if hasattr(v, "p") else Fraction(v))   # noqa: E731
    data = {"family": fam, "values": [rational_text(v) for v in values], "assign": assign,
            "tracer": [X, Y, W], "line": [rational_text(Fraction(v.numerator, v.denominator)) for v in line],
            "range": [q(lo), q(hi)], "start": start, "pin": {"t": q(t_pin), "signs": [1] * k}}
    method = {"name": "family-instance",
              "steps": "the design as an instance of a proved straight-line family: exact match of its equations, "
                       "region membership, Sturm sign conditions over the tau range, pin at the start"}
    doc = _document("family-instance", decision.cert_claim(), "PROVED", linkage.model.system, method, data, prov)
    doc["design"] = certificate_design(linkage)
    return doc
