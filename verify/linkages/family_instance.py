"""A design recognised as an instance of a proved straight-line family: its exact claim PROVED from the family's
certificate without the per-instance branch of pieces, norm and pin (certificate kind family-instance; the
argument is certificates/check/family_instance.py's).

``recognise(linkage)`` maps the design onto a family of verify/linkages/family_catalog.py whose line holds in
every conjugate (level = radicals): design points to family points by name (the crank's pivot and point to the
family's crank step), the parameter values solved exactly from the design's fixed coordinates, crank radius
and bar lengths (one unknown parameter at a time, from a monomial equation with a rational root). Nothing is
believed: with flint, exactly, at those values (the family specialised, verify/linkages/family_spec.py), the
construction must satisfy every design equation identically, the tracer's distance Φ to the claim's line must
vanish in every conjugate, and over the τ range [τa, τb] (from the driver's start to the claim's end) every
radicand must be > 0 and N(Z) of every point, N(hom(W)) and N(hom(det ∂F/∂x)) must have no real root (roots
enclosed by flint's certified complex root isolation; a root not certainly off [τa, τb] fails); a one-piece
certified branch at the start (verify/linkages/model.branch) holds the assembly, and the conjugate strictly
inside its box is the pinned one (verify/linkages/exact.py's test). The checker redoes it all in its own way
(certificates/check/family_instance.py), from the family certificate instead of Φ.

Guarantee: ``prove_instance`` returns a PROVED family-instance certificate for which every condition above
holds (the argument of certificates/check/family_instance.py then proves the claim), or None (the caller runs
the per-instance proof).
"""

from __future__ import annotations

import os
from fractions import Fraction
from math import isqrt
from math import prod as _prod

from kinecert.certificates.canonical import parse_polynomial, rational_text, seal

from ..arith.polynomial import poly_text
from ..solve.proofs import _document, branch_certificate
from .model import branch, certificate_design

# On by default; KINECERT_FAMILY_INSTANCES=0 in the environment turns the family path off (the per-instance
# branch, norm and pin then decide every exact claim, as for designs that are no family's instance).
ENABLED = os.environ.get("KINECERT_FAMILY_INSTANCES", "1") != "0"
START_WIDTH = Fraction(1, 10 ** 6)   # the τ width of the start branch (the assembly's piece)
_FAMILY_DOCS: dict = {}


def every_conjugate() -> list[str]:
    """The catalog's families whose line holds in every conjugate: level = radicals, the checker's criterion
    (certificates/check/family_instance.py) for the symbolic pin."""
    from . import family_catalog, family_spec

    return [name for name, family in family_catalog.FAMILIES.items()
            if family_spec.level_of(family) == family_spec.radicals_of(family)]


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
        for point in linkage.attached.values():   # a plate point U + (u + i v)(V − U): an affine step with den 1
            step = steps.get(names.get(point.name))
            if step and "affine" in step and step["affine"]["den"] == "1" and \
                    [names.get(point.on[0]), names.get(point.on[1])] == step["affine"]["from"]:
                for text, v in zip(step["affine"]["coef"], (point.u, point.v)):
                    equations.append((parse_polynomial(text, params), Fraction(str(v.as_rational()))))
    except (AttributeError, ValueError, TypeError):
        return None
    values = _solve(equations, params)
    return None if values is None else ([values[p] for p in params], names)


def prove_instance(decision):
    """A PROVED family-instance certificate for ``decision``'s exact claim (check.py's _Decision) and the figures,
    or None (module docstring)."""
    linkage, sl = decision.linkage, decision.sl
    if not ENABLED:
        return None
    if sl.tolerance is not None or sl.line is None or not all(v.is_rational() for v in sl.line):
        return None
    if linkage.model.radicals or linkage.assembly is None:
        return None
    line = [v.as_rational() for v in sl.line]
    system = linkage.model.system
    for name in every_conjugate():
        found = recognise(linkage, name)
        if found is None:
            continue
        values, names = found
        assign = {}
        for joint, (i, j) in linkage.model.joint_unknowns.items():
            if joint not in names:
                break
            assign[system.names[i]] = (names[joint], 0)
            assign[system.names[j]] = (names[joint], 1)
        else:
            checked = _verify(decision, name, values, assign, line)
            if checked is None:
                continue
            br, t_pin, signs, (lo, hi) = checked
            fam = _family_doc(name)
            if fam is None:
                continue
            doc = _certificate(decision, fam, values, assign, line, br, t_pin, signs, (lo, hi))
            figures = {"exact_method": "family-instance", "family": name,
                       "family_values": dict(zip(fam["data"]["parameters"], (rational_text(v) for v in values))),
                       "per_instance_pin": False, "start_pieces": len(br.pieces)}
            return doc, figures
    return None


def _value_at(poly, t):
    """poly (fmpq_mpoly in τ alone) at τ = t (an fmpq), exactly."""
    from flint import fmpq

    total = fmpq(0)
    for (e,), c in poly.to_dict().items():
        total += c * t ** e
    return total


def _no_real_root(poly, lo, hi) -> bool:
    """poly (fmpq_mpoly in τ alone) has no real root in [lo, hi], by flint's certified root isolation (a root
    enclosure not certainly non-real and meeting [lo, hi] counts as a root)."""
    from flint import arb, fmpq_poly

    coeffs = [0] * (poly.degrees()[0] + 1) if not poly.is_zero() else []
    if not coeffs:
        return False
    for (e,), c in poly.to_dict().items():
        coeffs[e] = c
    p = fmpq_poly(coeffs)
    if p.degree() == 0:
        return True
    a, b = arb(lo), arb(hi)
    for root, _ in p.numer().complex_roots():
        if root.imag.contains(0) and not (root.real < a or root.real > b):
            return False
    return True


def _verify(decision, family_name: str, values: list, assign: dict, line: list):
    """The producer's exact checks (module docstring): (start branch, pin τ, signs, (τa, τb)) or None."""
    from flint import fmpq, fmpq_mpoly_ctx

    from ..arith.precision import workprec
    from ..arith.tower import Tower
    from . import family_catalog, family_spec
    from .exact import PIN_PREC, _Hom, _ours_inside

    linkage = decision.linkage
    model = linkage.model
    system = model.system
    names = list(system.names)
    family = family_catalog.FAMILIES[family_name]
    region = family_spec.certificate_data(family)["region"]
    at = dict(zip(family.params, values))

    def value(text):
        return sum((Fraction(c) * _prod(at[p] ** e for p, e in zip(family.params, exps))
                    for exps, c in parse_polynomial(text, list(family.params)).items()), Fraction(0))

    if any(value(t) == 0 for t in region["nonzero"]) or any(not value(t) > 0 for t in region["positive"]):
        return None   # outside the family's region
    subs = {p: rational_text(v) for p, v in zip(family.params, values)}
    try:
        inst = family_spec.specialise(family, name="instance", title="instance", params=(), subs=subs, witness=(0, ()))
    except (ValueError, ZeroDivisionError):
        return None
    ctx = fmpq_mpoly_ctx.get(("tau",), "lex")
    T = Tower(ctx)
    pts = family_spec.realize(inst, T)
    if any(m for R in T.radicands for m in R):
        return None   # a nested radicand: the sign conditions are over Q[τ] only
    hom = _Hom(T, names, assign, pts, names.index(system.parameters[0]))
    if any(not T.is_zero(hom(f)) for f in system.equations):
        return None
    a, b, c = (fmpq(v.numerator, v.denominator) for v in line)
    X, Y, W = decision.tracer.homogeneous
    if not T.is_zero(hom(X * a + Y * b + W * c)):
        return None
    t_start, t_end = decision.tau_lo, decision.claim_tau[1]
    lo, hi = min(t_start, decision.claim_tau[0]), t_end
    conditions = [R.get(0) for R in T.radicands]
    # every radicand without a real root on the τ range and positive at its start (so positive throughout:
    # a real assembly), as the checker requires
    if any(R is None or not _no_real_root(R, lo, hi) or not _value_at(R, lo) > 0 for R in conditions):
        return None
    n = len(system.variables)
    if len(system.equations) != n:
        return None
    jac = [[f.derivative(v) for v in system.variables] for f in system.equations]
    memo: dict = {}

    def det(i: int, cols: int):
        if i == n:
            return system.equations[0].context().from_dict({}) + 1
        if cols in memo:
            return memo[cols]
        total, sign = system.equations[0].context().from_dict({}), 1
        for j in range(n):
            if cols >> j & 1:
                if not jac[i][j].is_zero():
                    total += sign * jac[i][j] * det(i + 1, cols & ~(1 << j))
                sign = -sign
        memo[cols] = total
        return total

    others = [T.norm(P[2]).get(0) for P in pts.values()] + [T.norm(hom(W)).get(0), T.norm(hom(det(0, (1 << n) - 1))).get(0)]
    if any(v is None or not _no_real_root(v, lo, hi) for v in others):
        return None
    width = fmpq(START_WIDTH.numerator, START_WIDTH.denominator)
    end = min(t_start + width, t_end)
    br = branch(linkage, linkage.assembly, (t_start, end), seconds=decision.opts.seconds)
    if not br.pieces or br.reached < end:
        return None
    piece = br.pieces[0]
    t_pin = (piece.t_lo + piece.t_hi) / 2
    index = {v: i for i, v in enumerate(br.system.variables)}
    k = T.depth
    with workprec(PIN_PREC):
        for signs in ([1] * k, [-1] * k):
            if _ours_inside(T, pts, assign, index, piece, T.conjugate_roots([t_pin], signs), t_pin) is None:
                return br, t_pin, signs, (lo, hi)
    return None


def _certificate(decision, fam: dict, values: list, assign: dict, line: list, br, t_pin, signs, bounds) -> dict:
    linkage = decision.linkage
    prov = decision.prov()
    start = branch_certificate(br, None, "PROVED", prov)["data"]
    X, Y, W = (poly_text(p, linkage.model.system.names) for p in decision.tracer.homogeneous)
    q = lambda v: rational_text(Fraction(int(v.p), int(v.q)) if hasattr(v, "p") else Fraction(v))   # noqa: E731
    data = {"family": fam, "values": [rational_text(v) for v in values],
            "assign": {v: [p, "xy"[c]] for v, (p, c) in assign.items()},
            "tracer": [X, Y, W], "line": [rational_text(Fraction(v.numerator, v.denominator)) for v in line],
            "range": [q(bounds[0]), q(bounds[1])], "start": start, "pin": {"t": q(t_pin), "signs": list(signs)}}
    method = {"name": "family-instance",
              "steps": "the design as an instance of a proved straight-line family: exact match of its equations, "
                       "region membership, Sturm sign conditions over the tau range, pin at the start"}
    doc = _document("family-instance", decision.cert_claim(), "PROVED", linkage.model.system, method, data, prov)
    doc["design"] = certificate_design(linkage)
    return doc
