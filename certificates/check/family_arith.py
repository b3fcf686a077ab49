"""Exact sparse polynomial arithmetic of the family-norm checker (check/family.py): packed monomials, the
schoolbook and the Kronecker-packed products, the work counter. Integers and Fractions only; every product
is exact (the packing argument is in :func:`packed_product`)."""

from __future__ import annotations

from collections import defaultdict
from fractions import Fraction
from math import gcd

from . import tower


def _num(q: Fraction):
    return q.numerator if q.denominator == 1 else q


class _Work:
    """Term multiplications counted against a limit (WorkExceeded past it)."""

    def __init__(self, limit: int | None):
        self.n, self.limit = 0, limit

    def charge(self, k: int) -> None:
        self.n += k
        if self.limit is not None and self.n > self.limit:
            raise tower.WorkExceeded(f"more than {self.limit} term multiplications")


class SPoly:
    """A sparse polynomial in (τ, p_1..p_n) with exact coefficients (ints or Fractions): {packed monomial:
    coefficient}, no zero coefficients. A monomial τ^e0 p_1^e1 ... is the integer sum e_i << (i B) with B bits
    per exponent; the caller chooses B above every exponent that can occur (from the degree shadow), so
    packing is injective and adding packed monomials multiplies monomials. ``ring`` (a ``_Sparse``) gives B,
    the number of variables and the work counter."""

    __slots__ = ("t", "ring")

    def __init__(self, t: dict, ring):
        self.t, self.ring = t, ring

    def __add__(self, o):
        if len(self.t) < len(o.t):
            self, o = o, self
        out = dict(self.t)
        for m, c in o.t.items():
            v = out.get(m, 0) + c
            if v:
                out[m] = v
            else:
                out.pop(m, None)
        return SPoly(out, self.ring)

    def __neg__(self):
        return SPoly({m: -c for m, c in self.t.items()}, self.ring)

    def __sub__(self, o):
        return self + (-o)

    def __mul__(self, o):
        a, b = self.t, o.t
        ring = self.ring
        if not a or not b:
            return SPoly({}, ring)
        square = a is b
        pairs = len(a) * (len(a) + 1) // 2 if square else len(a) * len(b)
        ring.work.charge(pairs)
        out = None
        if pairs >= PACK_MIN_PAIRS:
            out = packed_product(a, b, ring.bits, ring.n + 1)
        if out is None:
            out = schoolbook_product(a, b)
        return SPoly(out, ring)


PACK_MIN_PAIRS = 2000   # below, packing costs more than it saves
PACK_MIN_GAIN = 8       # term pairs per packed-row pair below which packing is not tried


def schoolbook_product(a: dict, b: dict) -> dict:
    """a · b for {packed monomial: coefficient} (every pair of terms; a square takes each unordered pair once)."""
    out = defaultdict(int)
    if a is b:
        items = list(a.items())
        for i, (m1, c1) in enumerate(items):
            out[m1 + m1] += c1 * c1
            c2 = c1 + c1
            for m2, c in items[i + 1:]:
                out[m1 + m2] += c2 * c
    else:
        terms = list(b.items())
        for m1, c1 in a.items():
            for m2, c2 in terms:
                out[m1 + m2] += c1 * c2
    return {m: c for m, c in out.items() if c}


def _exponent_ranges(t: dict, mask: int, shifts: list):
    """(every term's exponents, the least and largest exponent of each variable, the gcd of each variable's
    exponent differences, the set of total degrees in the parameters, variables 1..)."""
    exps = [[(m >> s) & mask for s in shifts] for m in t]
    cols = list(zip(*exps))
    lo, hi = [min(c) for c in cols], [max(c) for c in cols]
    step = [gcd(*[x - c[0] for x in c]) for c in cols]
    return exps, lo, hi, step, {sum(e) - e[0] for e in exps}


def packed_product(a: dict, b: dict, bits: int, nv: int):
    """a · b (``a is b``: a square) for {packed monomial: integer coefficient}, the same dict the schoolbook
    product gives, computed by Kronecker substitution in one variable; None where it would not pay (or a
    coefficient is not an integer).

    Exactness. One variable x_v is packed: a = Σ_K K · A_K(x_v) over the monomials K in the other variables, and
    A_K(2^W) is an integer (evaluation at 2^W is a ring homomorphism Z[x_v] → Z). Then
    C_K(2^W) = Σ_{K1 + K2 = K} A_K1(2^W) B_K2(2^W) for the product's C_K. Every coefficient c of a · b is a sum
    of at most min(#a, #b) products of a coefficient of a and one of b (a term of a meets at most one term of
    b per monomial), so |c| ≤ min(#a, #b) max|a| max|b| < 2^(W−1); the digits of C_K(2^W) + Σ_j 2^(W−1) 2^(W j)
    in base 2^W are then c_j + 2^(W−1) ∈ [0, 2^W) without carries, so the c_j are read back exactly. When both
    factors are homogeneous in the parameters (every term of the same total degree), the product is too and a
    second variable x_u is dropped from K: its exponent is the total degree minus the others'."""
    if any(type(c) is not int for c in a.values()) or any(type(c) is not int for c in b.values()):
        return None
    mask = (1 << bits) - 1
    shifts = [i * bits for i in range(nv)]
    square = a is b
    ea, loa, hia, ga, tot_a = _exponent_ranges(a, mask, shifts)
    eb, lob, hib, gb, tot_b = (ea, loa, hia, ga, tot_a) if square else _exponent_ranges(b, mask, shifts)
    span = [hia[i] - loa[i] + hib[i] - lob[i] for i in range(nv)]
    u = -1
    if len(tot_a) == 1 and len(tot_b) == 1 and nv > 1:
        u = max(range(1, nv), key=lambda i: span[i])
        if span[u] == 0:
            u = -1
    v = max((i for i in range(nv) if i != u), key=lambda i: span[i] // max(gcd(ga[i], gb[i]), 1), default=-1)
    if v < 0 or span[v] == 0:
        return None
    g = gcd(ga[v], gb[v])   # every exponent of x_v in a is loa[v] + g j (in b: lob[v] + g j)
    sv, su = shifts[v], shifts[u] if u >= 0 else 0

    def keys(exps, t):
        if u >= 0:
            return [m - (e[v] << sv) - (e[u] << su) for m, e in zip(t, exps)]
        return [m - (e[v] << sv) for m, e in zip(t, exps)]

    ka = keys(ea, a)
    kb = ka if square else keys(eb, b)
    rows_a, rows_b = len(set(ka)), len(set(kb))
    if (rows_a * (rows_a + 1) // 2 if square else rows_a * rows_b) * PACK_MIN_GAIN > (
            len(a) * (len(a) + 1) // 2 if square else len(a) * len(b)):
        return None
    ma = max(abs(c) for c in a.values())
    mb = ma if square else max(abs(c) for c in b.values())
    nbytes = (min(len(a), len(b)) * ma * mb).bit_length() // 8 + 1   # the bound < 2^(8 nbytes − 1)
    W = 8 * nbytes

    def pack(t, exps, ks, lv):
        rows = defaultdict(int)
        for c, e, k in zip(t.values(), exps, ks):
            rows[k] += c << (W * ((e[v] - lv) // g))
        return list(rows.items())

    ra = pack(a, ea, ka, loa[v])
    prod: dict = defaultdict(int)
    if square:
        for i, (k1, x1) in enumerate(ra):
            prod[k1 + k1] += x1 * x1
            x2 = x1 << 1
            for k2, y in ra[i + 1:]:
                prod[k1 + k2] += x2 * y
    else:
        rb = pack(b, eb, kb, lob[v])
        for k1, x in ra:
            for k2, y in rb:
                prod[k1 + k2] += x * y
    R = span[v] // g + 1
    half = 1 << (W - 1)
    half_bytes = half.to_bytes(nbytes, "little")
    offset = int.from_bytes(half_bytes * R, "little")
    size = R * nbytes
    low_v = loa[v] + lob[v]
    total = next(iter(tot_a)) + next(iter(tot_b)) if u >= 0 else 0
    param_shifts = shifts[1:]
    out = {}
    for key, value in prod.items():
        if not value:
            continue
        digits = (value + offset).to_bytes(size, "little")
        if u >= 0:
            rest = total - sum((key >> s) & mask for s in param_shifts)
        for j in range(R):
            d = digits[j * nbytes:(j + 1) * nbytes]
            if d != half_bytes:
                ev = low_v + g * j
                m = key + (ev << sv)
                if u >= 0:
                    m += (rest - ev if v else rest) << su
                out[m] = int.from_bytes(d, "little") - half
    return out



class _Sparse:
    """The exact domain Q[τ, p_1..p_n] (SPoly) with B bits per exponent."""

    def __init__(self, n: int, bits: int, work: _Work, at: dict | None = None):
        self.n, self.bits, self.work = n, bits, work
        self.at = dict(at or {})   # variable index (0 = τ, i = parameter i) -> the integer it is set to
        self.zero, self.one = SPoly({}, self), SPoly({0: 1}, self)
        self.tau = SPoly({1: 1}, self) if 0 not in self.at else self.const(self.at[0])

    def const(self, q):
        return SPoly({0: _num(Fraction(q))} if q else {}, self)

    def poly(self, p: dict):
        B = self.bits
        out = {}
        at = self.at
        for exps, c in p.items():
            m, c = 0, _num(c)
            for i, e in enumerate(exps):
                if e:
                    if i + 1 in at:
                        c = c * at[i + 1] ** e
                    else:
                        m += e << ((i + 1) * B)
            out[m] = out.get(m, 0) + c
        return SPoly({m: c for m, c in out.items() if c}, self)

    def tau_power(self, e: int):
        """τ^e (τ at position 0 of the packed monomial, or its integer value)."""
        if 0 in self.at:
            return self.const(self.at[0] ** e)
        return SPoly({e: 1}, self) if e else self.one

    @staticmethod
    def is_zero(c) -> bool:
        return not c.t

    def unpack(self, m: int) -> tuple:
        mask = (1 << self.bits) - 1
        return tuple((m >> (i * self.bits)) & mask for i in range(self.n + 1))
