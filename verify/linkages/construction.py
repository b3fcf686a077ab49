"""Dyad-by-dyad construction of a linkage's configuration, in homogeneous coordinates over a tower.

A *construction* is a list of steps, each defining one named point from earlier ones (the format of
the ``tower-norm`` certificate, certificates/check/tower_norm.py):

* ``fixed`` [x, y]; ``crank`` {pivot, radius}: pivot + r((1 − τ²), 2τ)/(1 + τ²);
* ``affine`` {from [U, V], coef [α, β]}: U + (α + iβ)(V − U) — a point rigid with two known points;
* ``dyad`` {from [P, Q], d1sq, d2sq, sign, root?}: the point at squared distances d1sq from P and d2sq
  from Q, on the side ``sign`` (one new square root, or the root of an earlier dyad with the same data);
* ``slide`` {from P, line [a, b, c], dsq, sign, root?}: the point of the line at squared distance dsq from P.

``plan`` finds one for a parsed Linkage: every bar with its attached points is a rigid body (complex
frame: the bar's ends at 0 and 1, an attached point at u + iv); a body with two known points gives
all its points (affine); a point with known distances to known points of two different bodies is a
dyad; a point on a slide with one known distance is a slide step. The side of each dyad/slide is
chosen by floats to match the assembled configuration — a hint, re-verified by the certificate's pin
(the constructed configuration must lie in the certified branch box). ``realize`` evaluates a
construction exactly in a verify.tower.Tower (formulas of the tower-norm certificate kind).

Not every linkage is dyad-constructible (NotConstructible then says why); exact proofs need rational
data (fixed coordinates, squared bar lengths, u, v, slide lines, crank length).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from flint import fmpq, fmpq_mpoly

from ..arith.numbers import Surd
from ..arith.tower import Element, Tower


class NotConstructible(Exception):
    """The linkage has no dyad-by-dyad construction (or irrational data): the message says why."""


@dataclass(frozen=True)
class Step:
    name: str
    kind: str
    args: dict

    def to_json(self) -> dict:
        def text(v: Any):
            if isinstance(v, Fraction):
                return str(v.numerator) if v.denominator == 1 else f"{v.numerator}/{v.denominator}"
            if isinstance(v, (list, tuple)):
                return [text(x) for x in v]
            return v

        body = {k: text(v) for k, v in self.args.items()}
        return {"name": self.name, self.kind: body["value"] if self.kind == "fixed" else body}


def _rational(value: Surd, what: str) -> Fraction:
    if not value.is_rational():
        raise NotConstructible(f"{what} = {value} is irrational (exact proofs need rational data)")
    return value.as_rational()


# complex frames of rigid bodies (pairs of Fractions) ------------------------------------------------
def _csub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def _cdiv(a, b):
    d = b[0] * b[0] + b[1] * b[1]
    return ((a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d)


def _bodies(linkage) -> list[tuple[dict[str, tuple[Fraction, Fraction]], Fraction]]:
    """[(member -> complex frame coordinate, squared bar length)] — one body per bar."""
    bodies = []
    for bar in linkage.bars:
        frame = {bar.a: (Fraction(0), Fraction(0)), bar.b: (Fraction(1), Fraction(0))}
        for e in linkage.attached.values():
            if frozenset(e.on) != frozenset((bar.a, bar.b)):
                continue
            u, v = _rational(e.u, f"attached.{e.name}.u"), _rational(e.v, f"attached.{e.name}.v")
            frame[e.name] = (u, v) if e.on == (bar.a, bar.b) else (1 - u, -v)
        bodies.append((frame, _rational(bar.length * bar.length, f"bars.{bar.key} (squared length)")))
    return bodies


# float evaluation of steps (to choose sides) ----------------------------------------------------------
def _float_step(kind: str, args: dict, pts: dict, tau: float, sign: int = 1) -> tuple[float, float]:
    if kind == "crank":
        px, py = pts[args["pivot"]]
        r, q = float(args["radius"]), 1 + tau * tau
        return px + r * (1 - tau * tau) / q, py + r * 2 * tau / q
    if kind == "affine":
        (ux, uy), (vx, vy) = pts[args["from"][0]], pts[args["from"][1]]
        a, b = (float(c) for c in args["coef"])
        dx, dy = vx - ux, vy - uy
        return ux + a * dx - b * dy, uy + a * dy + b * dx
    if kind == "dyad":
        (px, py), (qx, qy) = pts[args["from"][0]], pts[args["from"][1]]
        r1, r2 = float(args["d1sq"]), float(args["d2sq"])
        dx, dy = qx - px, qy - py
        D = dx * dx + dy * dy
        t = r1 - r2 + D
        a = t / (2 * D)
        h = math.sqrt(max(r1 * D - t * t / 4, 0.0)) / D   # products only (libm pow may differ by CPU)
        return px + a * dx - sign * h * dy, py + a * dy + sign * h * dx
    if kind == "slide":
        px, py = pts[args["from"]]
        a, b, c = (float(v) for v in args["line"])
        n2 = a * a + b * b
        g = a * px + b * py + c
        h = math.sqrt(max(float(args["dsq"]) * n2 - g * g, 0.0)) / n2
        return px - a * g / n2 - sign * b * h, py - b * g / n2 + sign * a * h
    raise ValueError(kind)


def plan(linkage, assembly) -> list[Step]:
    """A construction of every point of ``linkage`` whose sides match ``assembly`` (NotConstructible if none)."""
    drv = linkage.driver
    tau = assembly.tau0
    target = assembly.positions
    steps: list[Step] = []
    floats: dict[str, tuple[float, float]] = {}
    known: set[str] = set()

    def emit(name: str, kind: str, args: dict) -> None:
        if kind in ("dyad", "slide"):
            cands = [(_float_step(kind, args, floats, tau, s), s) for s in (1, -1)]
            (pos, sign) = min(cands, key=lambda c: math.dist(c[0], target[name]))
            args = dict(args, sign=sign)
            for prev in steps:   # the same dyad/slide data: the same square root
                if prev.kind == kind and all(prev.args[k] == args[k] for k in args if k not in ("sign", "root")):
                    args["root"] = prev.args.get("root", prev.args["radical"])
                    break
            else:
                args["radical"] = 1 + sum(1 for s in steps if s.kind in ("dyad", "slide") and "root" not in s.args)
        else:
            pos = _float_step(kind, args, floats, tau) if kind != "fixed" else tuple(float(v) for v in args["value"])
        steps.append(Step(name, kind, args))
        floats[name] = pos
        known.add(name)

    for n, j in linkage.joints.items():
        if j.is_fixed:
            emit(n, "fixed", {"value": [_rational(j.fixed[0], f"joints.{n}.fixed"),
                                        _rational(j.fixed[1], f"joints.{n}.fixed")]})
    emit(drv.point, "crank", {"pivot": drv.pivot, "radius": _rational(drv.length, "the crank length")})
    bodies = _bodies(linkage)
    slides = {}
    for i, s in enumerate(linkage.slides):
        slides.setdefault(s.point, []).append([_rational(c, f"slides[{i}].line") for c in s.line])
    points = linkage.points
    while len(known) < len(points):
        if _affine_step(bodies, known, emit):
            continue
        if not _radical_step(points, bodies, slides, known, floats, emit):
            missing = [p for p in points if p not in known]
            raise NotConstructible(f"no dyad-by-dyad construction reaches {', '.join(missing)} "
                                   f"(known: {', '.join(p for p in points if p in known)})")
    return [Step(s.name, s.kind, {k: v for k, v in s.args.items() if k != "radical"}) for s in steps]


def _affine_step(bodies, known, emit) -> bool:
    for frame, _ in bodies:
        have = [p for p in frame if p in known]
        if len(have) < 2:
            continue
        p1 = have[0]
        p2 = next((p for p in have[1:] if frame[p] != frame[p1]), None)
        if p2 is None:
            continue
        for p in frame:
            if p not in known:
                coef = _cdiv(_csub(frame[p], frame[p1]), _csub(frame[p2], frame[p1]))
                emit(p, "affine", {"from": [p1, p2], "coef": [coef[0], coef[1]]})
                return True
    return False


def _radical_step(points, bodies, slides, known, floats, emit) -> bool:
    for p in points:
        if p in known:
            continue
        relations = []   # (known point, squared distance, body index)
        for k, (frame, length2) in enumerate(bodies):
            if p not in frame:
                continue
            for x in frame:
                if x in known and x != p:
                    d = _csub(frame[p], frame[x])
                    relations.append((x, (d[0] * d[0] + d[1] * d[1]) * length2, k))
        if p in slides and relations:
            x, rho, _ = relations[0]
            emit(p, "slide", {"from": x, "line": slides[p][0], "dsq": rho})
            return True
        for i, (x, r1, b1) in enumerate(relations):
            for y, r2, b2 in relations[i + 1:]:
                if b1 != b2 and math.dist(floats[x], floats[y]) > 1e-9:
                    emit(p, "dyad", {"from": [x, y], "d1sq": r1, "d2sq": r2})
                    return True
    return False


# exact realisation ------------------------------------------------------------------------------------
Point = tuple[Element, Element, Element]


def crank_point(T: Tower, P: Point, r, tau) -> Point:
    """P + r((1 − τ²), 2τ)/(1 + τ²) (r a constant of the coefficient ring)."""
    X, Y, Z = P
    q = T.lift(1 + tau * tau)
    return (T.add(T.mul(X, q), T.mul(T.lift((1 - tau * tau) * r), Z)),
            T.add(T.mul(Y, q), T.mul(T.lift(2 * tau * r), Z)), T.mul(Z, q))


def affine_point(T: Tower, U: Point, V: Point, alpha, beta, den=1) -> Point:
    """U + ((α + iβ)/den)(V − U); den = 1 in certificates (a family proof may need a symbolic one)."""
    (XU, YU, ZU), (XV, YV, ZV) = U, V
    dx, dy = T.sub(T.mul(XV, ZU), T.mul(XU, ZV)), T.sub(T.mul(YV, ZU), T.mul(YU, ZV))
    return (T.add(T.scale(T.mul(XU, ZV), den), T.sub(T.scale(dx, alpha), T.scale(dy, beta))),
            T.add(T.scale(T.mul(YU, ZV), den), T.add(T.scale(dy, alpha), T.scale(dx, beta))),
            T.scale(T.mul(ZU, ZV), den))


def dyad_radicand(T: Tower, P: Point, Q: Point, r1, r2) -> Element:
    """R = 4 ρ1 G Zd² − A² of the dyad (certificate formula)."""
    return _dyad_parts(T, P, Q, r1, r2)[-1]


def _dyad_parts(T: Tower, P: Point, Q: Point, r1, r2):
    (XP, YP, ZP), (XQ, YQ, ZQ) = P, Q
    dx, dy = T.sub(T.mul(XQ, ZP), T.mul(XP, ZQ)), T.sub(T.mul(YQ, ZP), T.mul(YP, ZQ))
    Zd = T.mul(ZP, ZQ)
    G = T.add(T.mul(dx, dx), T.mul(dy, dy))
    Zd2 = T.mul(Zd, Zd)
    A = T.add(T.scale(Zd2, r1 - r2), G)
    return dx, dy, Zd, G, A, T.sub(T.scale(T.mul(G, Zd2), 4 * r1), T.mul(A, A))


def dyad_point(T: Tower, P: Point, Q: Point, r1, r2, sign: int, w: Element) -> Point:
    """The point at squared distances ρ1 from P and ρ2 from Q, w² = dyad_radicand (certificate formula)."""
    XP, YP, ZP = P
    dx, dy, Zd, G, A, _ = _dyad_parts(T, P, Q, r1, r2)
    sw = T.scale(w, sign)
    GZd2 = T.scale(T.mul(G, Zd), 2)
    return (T.add(T.mul(XP, GZd2), T.mul(ZP, T.sub(T.mul(A, dx), T.mul(sw, dy)))),
            T.add(T.mul(YP, GZd2), T.mul(ZP, T.add(T.mul(A, dy), T.mul(sw, dx)))),
            T.mul(ZP, GZd2))


def distance_identity(T: Tower, P: Point, Q: Point, rho) -> Element:
    """hom(|P − Q|² − ρ) = (X_P Z_Q − X_Q Z_P)² + (Y_P Z_Q − Y_Q Z_P)² − ρ Z_P² Z_Q² (zero iff |PQ|² = ρ)."""
    (XP, YP, ZP), (XQ, YQ, ZQ) = P, Q
    dx, dy = T.sub(T.mul(XP, ZQ), T.mul(XQ, ZP)), T.sub(T.mul(YP, ZQ), T.mul(YQ, ZP))
    Z2 = T.mul(ZP, ZQ)
    return T.sub(T.add(T.mul(dx, dx), T.mul(dy, dy)), T.scale(T.mul(Z2, Z2), rho))


def realize(steps: list[Step], tower: Tower, tau: fmpq_mpoly) -> dict[str, Point]:
    """Homogeneous points (X, Y, Z) in ``tower`` (certificate formulas; radicals adjoined in step order)."""
    T = tower
    pts: dict[str, Point] = {}
    roots: list[Element] = []

    def c(q) -> fmpq:
        return fmpq(q.numerator, q.denominator)

    for s in steps:
        a = s.args
        if s.kind == "fixed":
            pts[s.name] = (T.const(c(a["value"][0])), T.const(c(a["value"][1])), T.const(1))
        elif s.kind == "crank":
            pts[s.name] = crank_point(T, pts[a["pivot"]], c(a["radius"]), tau)
        elif s.kind == "affine":
            pts[s.name] = affine_point(T, pts[a["from"][0]], pts[a["from"][1]], c(a["coef"][0]), c(a["coef"][1]))
        elif s.kind == "dyad":
            P, Q = pts[a["from"][0]], pts[a["from"][1]]
            r1, r2 = c(a["d1sq"]), c(a["d2sq"])
            w = _root(T, roots, a, dyad_radicand(T, P, Q, r1, r2))
            pts[s.name] = dyad_point(T, P, Q, r1, r2, a["sign"], w)
        elif s.kind == "slide":
            XP, YP, ZP = pts[a["from"]]
            la, lb, lc = (c(v) for v in a["line"])
            n2 = la * la + lb * lb
            g = T.add(T.add(T.scale(XP, la), T.scale(YP, lb)), T.scale(ZP, lc))
            w = _root(T, roots, a, T.sub(T.scale(T.mul(ZP, ZP), c(a["dsq"]) * n2), T.mul(g, g)))
            sw = T.scale(w, a["sign"])
            pts[s.name] = (T.sub(T.sub(T.scale(XP, n2), T.scale(g, la)), T.scale(sw, lb)),
                           T.add(T.sub(T.scale(YP, n2), T.scale(g, lb)), T.scale(sw, la)), T.scale(ZP, n2))
        else:
            raise ValueError(f"unknown step kind {s.kind!r}")
    return pts


def _root(T: Tower, roots: list, args: dict, radicand: Element) -> Element:
    if "root" in args:
        return roots[args["root"] - 1]
    roots.append(T.adjoin(radicand))
    return roots[-1]
