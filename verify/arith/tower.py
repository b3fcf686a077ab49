"""Exact arithmetic in a tower of quadratic extensions T_k = C[w_1, ..., w_k] / (w_j² − R_j).

C is a polynomial ring over Q (an ``fmpq_mpoly`` context: the crank parameter ``tau``, and for family
proofs the symbolic design parameters). R_j lies in T_{j-1}. An element is multilinear in the w's
(each to degree at most 1): a dict {bitmask of the w's present: coefficient in C}; products are
reduced by w_j² -> R_j, so every element has one normal form. No division is ever needed: points are
kept in homogeneous coordinates (verify/linkages/construction.py), so the coefficients stay polynomials.

Guarantees (all exact):
* ``mul``, ``add``, ``sub`` are the ring operations of T_k: the normal form of a product is the
  product of the represented functions for ANY values of the w's satisfying w_j² = R_j.
* ``norm(e)`` = N(e), N(a + b w_k) = a² − b² R_k applied for k, k−1, ..., 1 (Luo & Dai do not use
  it; it is the classical norm of a tower). For every
  assignment of roots, N(e) is the product of the 2^k conjugates of e (each level pairs the two
  roots ±r of its radicand), so N(e) = 0 whenever one conjugate vanishes.
* ``norm(e, down_to=j)`` is the relative norm over levels j+1..k: for every assignment of w_1..w_j,
  the product of the 2^(k−j) conjugates of e that keep them.
* ``conjugate(e, flips)`` substitutes w_j -> −w_j for the flipped j (a formal substitution).
* ``is_zero(e)``: every coefficient is the zero polynomial — a sufficient condition for e to vanish
  as a function (not necessary: a radicand may be a perfect square).
"""

from __future__ import annotations

from typing import Iterable, Sequence

from flint import acb, arb, fmpq, fmpq_mpoly

Element = dict  # {mask: fmpq_mpoly}, no zero coefficients


class Tower:
    """The tower over a coefficient context; radicals are appended with ``adjoin``."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.radicands: list[Element] = []   # R_1, ..., R_k (index j-1)

    # ----------------------------------------------------------- construction
    @property
    def depth(self) -> int:
        return len(self.radicands)

    def adjoin(self, radicand: Element) -> Element:
        """Append w_{k+1} with w² = radicand (an element of the current tower); returns w as an element."""
        if any(m >> self.depth for m in radicand):
            raise ValueError("a radicand must lie in the tower below the new radical")
        self.radicands.append(dict(radicand))
        return {1 << (self.depth - 1): self.ctx.from_dict({(0,) * self.ctx.nvars(): 1})}

    def const(self, value) -> Element:
        c = self.ctx.from_dict({(0,) * self.ctx.nvars(): value}) if not isinstance(value, fmpq_mpoly) else value
        return {} if c.is_zero() else {0: c}

    def lift(self, poly: fmpq_mpoly) -> Element:
        return {} if poly.is_zero() else {0: poly}

    # ----------------------------------------------------------- ring operations
    @staticmethod
    def add(a: Element, b: Element, sign: int = 1) -> Element:
        out = dict(a)
        for m, c in b.items():
            v = out.get(m)
            v = (c if sign > 0 else -c) if v is None else (v + c if sign > 0 else v - c)
            if v.is_zero():
                out.pop(m, None)
            else:
                out[m] = v
        return out

    def sub(self, a: Element, b: Element) -> Element:
        return self.add(a, b, -1)

    @staticmethod
    def scale(a: Element, c) -> Element:
        out = {}
        for m, v in a.items():
            w = v * c
            if not w.is_zero():
                out[m] = w
        return out

    def mul(self, a: Element, b: Element) -> Element:
        out: Element = {}
        for m1, c1 in a.items():
            for m2, c2 in b.items():
                term = {m1 ^ m2: c1 * c2}
                common = m1 & m2
                j = common.bit_length()
                while common:   # reduce w_j² -> R_j, highest level first
                    if common >> (j - 1) & 1:
                        term = self.mul(term, self.radicands[j - 1])
                        common &= ~(1 << (j - 1))
                    j -= 1
                out = self.add(out, term)
        return out

    def power(self, a: Element, e: int) -> Element:
        result, base = self.const(1), a
        while e:
            if e & 1:
                result = self.mul(result, base)
            e >>= 1
            if e:
                base = self.mul(base, base)
        return result

    def product(self, factors: Iterable[Element]) -> Element:
        out = self.const(1)
        for f in factors:
            out = self.mul(out, f)
        return out

    # ----------------------------------------------------------- norm, conjugates, zero test
    def norm(self, e: Element, down_to: int = 0) -> Element:
        """N(e) in the base ring C (mask 0 only); with ``down_to`` = j the relative norm over the levels
        j+1..k, an element of T_j: the product of the 2^(k−j) conjugates that keep w_1..w_j."""
        for j in range(self.depth, down_to, -1):
            e = self.norm_step(e, j)
        return e

    def norm_step(self, e: Element, j: int) -> Element:
        """N_j(a + b w_j) = a² − b² R_j for e in T_j (a, b in T_{j−1})."""
        bit = 1 << (j - 1)
        a = {m: c for m, c in e.items() if not m & bit}
        b = {m ^ bit: c for m, c in e.items() if m & bit}
        return self.sub(self.mul(a, a), self.mul(self.mul(b, b), self.radicands[j - 1]))

    @staticmethod
    def conjugate(e: Element, flips: int) -> Element:
        """w_j -> -w_j for every bit j-1 set in ``flips``."""
        return {m: (-c if bin(m & flips).count("1") % 2 else c) for m, c in e.items()}

    @staticmethod
    def is_zero(e: Element) -> bool:
        return not e

    def fixes_radicands(self, flips: int) -> bool:
        """sigma_flips(R_j) == R_j for every j: the substitution is a ring automorphism of the tower."""
        return all(self.conjugate(r, flips) == r for r in self.radicands)

    # ----------------------------------------------------------- evaluation
    def evaluate(self, e: Element, point: Sequence[fmpq], roots: Sequence[acb]) -> acb:
        """Ball of e at the coefficient point (exact rationals) with w_j = roots[j-1]."""
        total = acb(0)
        for m, c in e.items():
            term = acb(arb(c(*point)))
            j = 0
            while m:
                if m & 1:
                    term *= roots[j]
                m >>= 1
                j += 1
            total += term
        return total

    def conjugate_roots(self, point: Sequence[fmpq], signs: Sequence[int]) -> list[acb]:
        """Root enclosures of the conjugate with the given signs (+1 = the principal root of R_j).

        Level by level: r_j = sqrt(R_j evaluated at the lower signed roots), w_j = signs[j] r_j, so
        flipping one sign flips the same root (the pairs the norm multiplies)."""
        roots: list[acb] = []
        for j, radicand in enumerate(self.radicands):
            value = self.evaluate(radicand, point, roots)
            roots.append(value.sqrt() * signs[j])
        return roots
