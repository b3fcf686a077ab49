"""Screws in Pluecker coordinates (w; v), joint twists, screw systems and the c-xi type.

A screw is a 6-vector $ = (w; v) of exact numbers (Surd). A twist of a joint:

* R (axis u through point p): (u; p x u) — zero pitch;
* P (axis u): (0; u) — infinite pitch;
* H (axis u, point p, pitch h): (u; p x u + h u);
* C (axis u, point p): R and P on one axis, two twists;
* U (point p, ``axes = [u1, u2]``, not parallel): two R through p;
* S (point p): three R through p with axes x, y, z.

The reciprocal product of $1 = (w1; v1) and $2 = (w2; v2) is $1 o $2 = w1 . v2 + w2 . v1; a wrench is
reciprocal to a twist when it does no work on it. The pitch of a screw with w != 0 is h = w . v / w . w;
a screw with w = 0 (and v != 0) is a couple / pure translation: pitch infinite.

Systems are subspaces of K^6 (K the field of their entries, verify/screws/field.py), represented by
generating rows. The reciprocal of a system S is {x : x o s = 0 for all s in S} = Delta ker(S), with
Delta swapping the halves (x o s = s . (Delta x)); dim S^recip = 6 - dim S, and (S^recip)^recip = S,
since o is a non-degenerate symmetric bilinear form. Intersections: rowspace(A) meet rowspace(B) is
the annihilator of ker A + ker B (rowspace = annihilator of the kernel), i.e. the kernel of the rows
of ker A stacked on the rows of ker B.

**The c-xi type** (Kong & Gosselin, ARK 2006, Sect. 2.2: "2-0-1-inf-system, 2-0-system, 1-0-1-inf-system,
1-0-system, 1-inf-system and 0-system"). For a system S of dimension d:

* xi = dim(S meet C), C = {(0; v)} the couples: the number of independent infinite-pitch screws, all of
  them (computed exactly as d + 3 - dim(S + C));
* c = d - xi: the zero-pitch screws completing a basis of S meet C to a basis of S.

S *is* a c-0-xi-inf system iff it is spanned by its screws of zero or infinite pitch, i.e. by the
isotropic vectors of the pitch form Q(s) = w . v (= (s o s) / 2) restricted to S (couples are isotropic).
Then a basis of S meet C extends by c zero-pitch screws (w != 0) to a basis of S (the zero-pitch screws span
S modulo S meet C), and no basis of S has more than xi couples. Decision, exact: the isotropic vectors
of a real quadratic form span the space iff the form is indefinite or identically zero (indefinite:
diagonalise; e_i + t e_j with opposite-sign entries gives isotropic vectors spanning e_i, e_j, and zero
diagonal entries are isotropic; semidefinite non-zero: Q(x) = 0 forces x into the radical, a proper
subspace). The Gram matrix of Q on a basis of S is diagonalised by congruence with exact signs.
The name: "c-0-xi-inf" with a part left out when its count is 0 ("2-0", "1-inf"), and "0" for d = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from ..arith.numbers import Surd
from .field import Field, field_of, sign, to_surd

Screw = tuple  # six Surd values

COUPLES = tuple(tuple(Surd.rational(int(i == j + 3)) for i in range(6)) for j in range(3))


def cross(a: Sequence[Surd], b: Sequence[Surd]) -> tuple:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a: Sequence, b: Sequence) -> Surd:
    total = Surd()
    for x, y in zip(a, b):
        total = total + to_surd(x) * to_surd(y)
    return total


def screw(w: Sequence, v: Sequence) -> Screw:
    return tuple(to_surd(x) for x in tuple(w) + tuple(v))


def reciprocal_product(s: Sequence, t: Sequence) -> Surd:
    return dot(s[:3], t[3:]) + dot(t[:3], s[3:])


def pitch(s: Sequence) -> Surd | None:
    """The pitch w . v / w . w, exactly (a Surd); None for a couple (infinite pitch)."""
    w, v = s[:3], s[3:]
    ww = dot(w, w)
    if ww.is_zero():
        if all(to_surd(x).is_zero() for x in v):
            raise ValueError("the zero screw has no pitch")
        return None
    return dot(w, v) * _inverse(ww)


def revolute(axis, point) -> Screw:
    return screw(axis, cross(point, axis))


def prismatic(axis) -> Screw:
    return screw((0, 0, 0), axis)


def helical(axis, point, h) -> Screw:
    m = cross(point, axis)
    return screw(axis, tuple(mi + to_surd(h) * to_surd(ui) for mi, ui in zip(m, axis)))


X, Y, Z = (1, 0, 0), (0, 1, 0), (0, 0, 1)


def joint_twists(kind: str, axis=None, point=None, pitch_=None, axes=None) -> list[Screw]:
    if kind == "R":
        return [revolute(axis, point)]
    if kind == "P":
        return [prismatic(axis)]
    if kind == "H":
        return [helical(axis, point, pitch_)]
    if kind == "C":
        return [revolute(axis, point), prismatic(axis)]
    if kind == "U":
        return [revolute(axes[0], point), revolute(axes[1], point)]
    if kind == "S":
        return [revolute(X, point), revolute(Y, point), revolute(Z, point)]
    raise ValueError(f"unknown joint type {kind!r}")


def swap(s: Sequence) -> Screw:
    return tuple(s[3:]) + tuple(s[:3])


# systems -------------------------------------------------------------------------------------

def system_field(*systems: Sequence[Sequence]) -> Field:
    return field_of(x for rows in systems for row in rows for x in row)


def dim(rows: Sequence[Sequence], field: Field | None = None) -> int:
    rows = [tuple(map(to_surd, r)) for r in rows]
    return (field or system_field(rows)).rank(rows)


def basis(rows: Sequence[Sequence], field: Field | None = None) -> list[Screw]:
    rows = [tuple(map(to_surd, r)) for r in rows]
    field = field or system_field(rows)
    return [rows[i] for i in field.independent_rows(rows)]


def reciprocal(rows: Sequence[Sequence], field: Field | None = None) -> list[Screw]:
    """A basis of the reciprocal system (a leg's wrench system from its twist system)."""
    rows = [tuple(map(to_surd, r)) for r in rows]
    field = field or system_field(rows)
    return [swap(v) for v in field.kernel(rows, 6)]


def span_sum(a: Sequence[Sequence], b: Sequence[Sequence], field: Field | None = None) -> list[Screw]:
    return basis(list(a) + list(b), field or system_field(a, b))


def intersection(a: Sequence[Sequence], b: Sequence[Sequence], field: Field | None = None) -> list[Screw]:
    a = [tuple(map(to_surd, r)) for r in a]
    b = [tuple(map(to_surd, r)) for r in b]
    field = field or system_field(a, b)
    annihilators = [tuple(v) for v in field.kernel(a, 6)] + [tuple(v) for v in field.kernel(b, 6)]
    return [tuple(v) for v in field.kernel(annihilators, 6)] if annihilators else list(field.kernel([], 6))


@dataclass(frozen=True)
class ScrewType:
    """dim = c + xi; ``spanned`` tells whether S is spanned by its zero- and infinite-pitch screws
    (only then is it a c-0-xi-inf system); ``witness`` = (x, y) coefficient vectors over the basis
    with Q(x) > 0 > Q(y) (indefinite pitch form), or None when Q vanishes on S (or S is not spanned)."""

    dim: int
    xi: int
    spanned: bool
    witness: tuple | None

    @property
    def c(self) -> int:
        return self.dim - self.xi

    @property
    def name(self) -> str | None:
        return type_name(self.c, self.xi) if self.spanned else None


def type_name(c: int, xi: int) -> str:
    parts = ([f"{c}-0"] if c else []) + ([f"{xi}-∞"] if xi else [])
    return "-".join(parts) if parts else "0"


def parse_type(text: str) -> tuple[int, int] | None:
    """(c, xi) of a type name ("2-0-1-∞", "1-inf", "0"); None if it is not one."""
    t = text.strip().replace("inf", "∞")
    parts = t.split("-")
    if parts == ["0"]:
        return 0, 0
    c = xi = 0
    seen = []
    if len(parts) % 2:
        return None
    for count, what in zip(parts[::2], parts[1::2]):
        if not count.isdigit() or what not in ("0", "∞") or what in seen or int(count) == 0:
            return None
        seen.append(what)
        if what == "0":
            if "∞" in seen[:-1]:
                return None
            c = int(count)
        else:
            xi = int(count)
    return c, xi


def gram(rows: Sequence[Sequence]) -> list[list[Surd]]:
    """Gram matrix of the pitch form's bilinear form (s o t) / 2 on the rows."""
    half = Surd.rational(Fraction(1, 2))
    return [[reciprocal_product(s, t) * half for t in rows] for s in rows]


def pitch_form(s: Sequence) -> Surd:
    return dot(s[:3], s[3:])


def _combine(coeffs, rows):
    return tuple(sum((to_surd(c) * to_surd(r[k]) for c, r in zip(coeffs, rows)), Surd()) for k in range(6))


def screw_type(rows: Sequence[Sequence], field: Field | None = None) -> ScrewType:
    """The c-xi type of the system spanned by ``rows`` (module docstring), exactly."""
    rows = basis(rows, field)
    field = field or system_field(rows)
    d = len(rows)
    xi = d + 3 - field.rank(list(rows) + list(COUPLES)) if d else 0
    G = gram(rows)
    if all(x.is_zero() for row in G for x in row):
        return ScrewType(d, xi, True, None)
    # congruence diagonalisation, tracking the transformation: vectors e_i -> rational combinations
    pos = _find_sign(rows, 1)
    neg = _find_sign(rows, -1)
    if pos is not None and neg is not None:
        return ScrewType(d, xi, True, (pos, neg))
    return ScrewType(d, xi, False, None)


def _find_sign(rows, target: int):
    """Coefficients x with sign Q(sum x_i rows_i) = target, or None if Q takes no value of that sign.

    Small rational candidates first (e_i, e_i +- e_j); then the congruence diagonalisation of the Gram
    matrix over K (:func:`_diagonal_sign`), which is complete by Sylvester's law of inertia."""
    d = len(rows)
    cands = []
    for i in range(d):
        cands.append([int(k == i) for k in range(d)])
    for i in range(d):
        for j in range(i + 1, d):
            for s in (1, -1):
                cands.append([1 if k == i else (s if k == j else 0) for k in range(d)])
    for x in cands:
        if sign(pitch_form(_combine(x, rows))) == target:
            return tuple(x)
    return _diagonal_sign(rows, target)


def _diagonal_sign(rows, target: int):
    """Congruence diagonalisation of G over K: returns a coefficient vector (Surd entries) whose Q
    value has sign ``target``, or None if no diagonal entry has that sign (then Q takes no such value,
    by Sylvester's law of inertia)."""
    d = len(rows)
    G = gram(rows)
    T = [[Surd.rational(int(i == j)) for j in range(d)] for i in range(d)]   # rows of T: the new basis
    G = [list(r) for r in G]
    T = [list(r) for r in T]
    for k in range(d):
        p = next((i for i in range(k, d) if not G[i][i].is_zero()), None)
        if p is None:
            q = next(((i, j) for i in range(k, d) for j in range(i + 1, d) if not G[i][j].is_zero()), None)
            if q is None:
                break
            i, j = q   # e_i + e_j has Q = 2 G_ij != 0 (G_ii = G_jj = 0); make it the pivot
            T[i] = [a + b for a, b in zip(T[i], T[j])]
            G[i] = [a + b for a, b in zip(G[i], G[j])]
            for r in range(d):
                G[r][i] = G[r][i] + G[r][j]
            p = i
        T[k], T[p] = T[p], T[k]
        G[k], G[p] = G[p], G[k]
        for r in range(d):
            G[r][k], G[r][p] = G[r][p], G[r][k]
        piv = G[k][k]
        if sign(piv) == target:
            return tuple(T[k])
        inv = _inverse(piv)
        for i in range(k + 1, d):
            f = G[i][k] * inv
            if f.is_zero():
                continue
            T[i] = [a - f * b for a, b in zip(T[i], T[k])]
            G[i] = [a - f * b for a, b in zip(G[i], G[k])]
            for r in range(d):
                G[r][i] = G[r][i] - f * G[r][k]
    return None


def _inverse(x: Surd) -> Surd:
    """1 / x in its field, by multiplying with the conjugates (x * conj = a number of a smaller field)."""
    field = field_of([x])
    num = Surd.rational(1)
    den = x
    for j in reversed(range(field.k)):
        p = field.primes[j]
        cs = Field(field.primes[: j + 1]).coords(den)
        half = len(cs) // 2
        sub = Field(field.primes[:j])
        conj = sub.from_coords(cs[:half]) - sub.from_coords(cs[half:]) * Surd.sqrt_of(Fraction(p))
        num, den = num * conj, den * conj
    q = den.as_rational()
    return num * Surd.rational(1 / q)
