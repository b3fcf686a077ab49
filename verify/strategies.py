"""Public hypothesis strategies for property-testing code against kinecert: exact rationals, boxes,
points, polynomials, and polynomial systems whose roots are known exactly.

Import them as ``from kinecert.verify import strategies as kst``. Every value they draw is exact
(``flint.fmpq`` numbers, :class:`~kinecert.verify.arith.box.Box` objects with rational endpoints,
``fmpq_mpoly`` polynomials, :class:`~kinecert.verify.arith.polynomial.PolySystem` systems), so a property
can compare against the truth with exact arithmetic instead of a tolerance. Strategies shrink towards
small integers, narrow boxes and few terms. Arguments that cannot produce a value raise
``hypothesis.errors.InvalidArgument`` naming the argument and repeating its value.

Guarantees of the system strategies (they are what makes "finds every root and nothing else" testable):

- :func:`square_systems_with_planted_roots` -- the planted root is the ONLY root of the system in the
  returned domain, and the Jacobian is non-singular on the whole domain (strict diagonal dominance,
  see its docstring for the argument), so the root is regular and well conditioned.
- :func:`systems_with_all_roots_known` -- in 1-D and 2-D, ``roots`` is the complete list of real roots
  in the domain, every root is simple (regular), and no face of the domain passes through a root
  (faces keep a distance ``margin`` from the roots where their spacing allows).
- :func:`square_systems_with_singular_root` -- the planted root is isolated and singular (the
  Jacobian there is exactly singular): a correct certifier must never call it CERTIFIED.
- :func:`square_systems_with_planted_branch` -- F(x, t) with the exact regular branch
  x(t) = base + t * velocity over a range of t (for parametric Krawczyk and continuation).

Example::

    from hypothesis import given
    from kinecert.verify import strategies as kst
    from kinecert.verify.solve.branch_and_prune import solve_all
    from kinecert.verify.testing import assert_all_roots

    @given(kst.systems_with_all_roots_known(dim=2))
    def test_solve_all(planted):
        assert_all_roots(solve_all(planted.system, planted.domain), planted.roots)
"""

from __future__ import annotations

from math import comb
from typing import NamedTuple, Sequence

from flint import fmpq, fmpq_mpoly
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from .arith.arbfun import to_fmpq
from .arith.box import Box
from .arith.polynomial import PolySystem

__all__ = [
    "PlantedSystem",
    "rationals",
    "dyadics",
    "boxes",
    "points_in",
    "boxes_in",
    "polynomials",
    "poly_systems",
    "square_systems_with_planted_roots",
    "systems_with_all_roots_known",
    "square_systems_with_singular_root",
    "PlantedBranch",
    "square_systems_with_planted_branch",
]


class PlantedSystem(NamedTuple):
    """A system with exactly known roots: unpack as ``system, roots, domain = planted``.

    ``roots`` holds exact rational points (tuples of ``fmpq``), all strictly inside ``domain``; what is
    known about OTHER roots depends on the strategy that drew it (see its docstring).
    """

    system: PolySystem
    roots: list[tuple[fmpq, ...]]
    domain: Box


class PlantedBranch(NamedTuple):
    """A system F(x, t) = 0 (one parameter ``t``) whose root branch is known exactly on ``t_range``:
    x(t) = base + t * velocity, a regular root for every t. Use :meth:`root` for the exact point."""

    system: PolySystem
    base: tuple[fmpq, ...]
    velocity: tuple[fmpq, ...]
    t_range: tuple[fmpq, fmpq]

    def root(self, t) -> tuple[fmpq, ...]:
        t = to_fmpq(t)
        return tuple(b + t * v for b, v in zip(self.base, self.velocity))


# helpers ------------------------------------------------------------------------------------------
def _exact(value, name: str) -> fmpq:
    try:
        return to_fmpq(value)
    except TypeError:
        raise InvalidArgument(f"{name} must be an exact rational (int, Fraction or fmpq), got {value!r}") from None


def _ceil(q: fmpq) -> int:
    return -((-int(q.p)) // int(q.q))


def _floor(q: fmpq) -> int:
    return int(q.p) // int(q.q)


@st.composite
def _rational_between(draw, lo: fmpq, hi: fmpq, max_denominator: int, dyadic: bool) -> fmpq:
    """A rational in [lo, hi] whose denominator is <= max_denominator (a power of 2 if dyadic)."""
    if lo == hi:
        return lo
    if dyadic:
        den = 2 ** draw(st.integers(0, max(0, max_denominator.bit_length() - 1)))
    else:
        den = draw(st.integers(1, max_denominator))
    a, b = _ceil(lo * den), _floor(hi * den)
    if a > b:  # no fraction with this denominator in a very narrow interval: take an end
        return draw(st.sampled_from([lo, hi]))
    return fmpq(draw(st.integers(a, b)), den)


def _names(variables, n: int | None = None) -> tuple[str, ...]:
    if variables is None:
        return tuple(f"x{i}" for i in range(n))
    if isinstance(variables, str):
        raise InvalidArgument(f"variables must be a sequence of names, got the string {variables!r}")
    names = tuple(variables)
    if n is not None and len(names) != n:
        raise InvalidArgument(f"expected {n} variable names, got {names!r}")
    return names


# numbers ------------------------------------------------------------------------------------------
def rationals(max_denominator: int = 64, bound=10, *, min_value=None, max_value=None) -> st.SearchStrategy[fmpq]:
    """Exact rationals (``fmpq``) in [-bound, bound] (or [min_value, max_value]), denominator <= max_denominator.

    Shrinks towards integers of small magnitude. Every value is exact: ``parse_number(str(q))`` and
    ``Fraction(str(q))`` give back ``q``.
    """
    if not (isinstance(max_denominator, int) and max_denominator >= 1):
        raise InvalidArgument(f"max_denominator must be an integer >= 1, got {max_denominator!r}")
    lo = _exact(min_value, "min_value") if min_value is not None else -_exact(bound, "bound")
    hi = _exact(max_value, "max_value") if max_value is not None else _exact(bound, "bound")
    if lo > hi:
        raise InvalidArgument(f"empty range: min_value={lo} > max_value={hi} (bound={bound!r})")
    return _rational_between(lo, hi, max_denominator, False)


def dyadics(max_exponent: int = 20, bound=10, *, min_value=None, max_value=None) -> st.SearchStrategy[fmpq]:
    """Exact dyadic rationals m / 2**k (k <= max_exponent) in [-bound, bound] (or [min_value, max_value]).

    Dyadics are exactly representable as Arb midpoints and, with few bits, as floats.
    """
    if not (isinstance(max_exponent, int) and 0 <= max_exponent <= 1000):
        raise InvalidArgument(f"max_exponent must be an integer in [0, 1000], got {max_exponent!r}")
    lo = _exact(min_value, "min_value") if min_value is not None else -_exact(bound, "bound")
    hi = _exact(max_value, "max_value") if max_value is not None else _exact(bound, "bound")
    if lo > hi:
        raise InvalidArgument(f"empty range: min_value={lo} > max_value={hi} (bound={bound!r})")
    return _rational_between(lo, hi, 2 ** max_exponent, True)


# boxes and points ---------------------------------------------------------------------------------
@st.composite
def _boxes(draw, dim, bound, min_width, max_width, dyadic, max_denominator):
    lo, hi = [], []
    for _ in range(dim):
        kind = dyadic if dyadic is not None else draw(st.booleans())
        w = draw(_rational_between(min_width, max_width, max_denominator, kind))
        a = draw(_rational_between(-bound, bound - w, max_denominator, kind))
        lo.append(a)
        hi.append(a + w)
    return Box(tuple(lo), tuple(hi))


def boxes(dim: int, bound=10, min_width=0, max_width=None, *, dyadic: bool | None = None,
          max_denominator: int = 64) -> st.SearchStrategy[Box]:
    """Boxes of ``dim`` components inside [-bound, bound]**dim with widths in [min_width, max_width].

    Endpoints are exact: dyadic (denominators powers of 2, up to ``max_denominator``) if ``dyadic`` is
    True, other rationals if False, either (chosen per component) if None. ``max_width`` defaults to
    ``2 * bound``; ``min_width = 0`` allows degenerate (point) components.
    """
    if not (isinstance(dim, int) and dim >= 1):
        raise InvalidArgument(f"dim must be an integer >= 1, got {dim!r}")
    bound = _exact(bound, "bound")
    min_width = _exact(min_width, "min_width")
    max_width = 2 * bound if max_width is None else _exact(max_width, "max_width")
    if bound <= 0:
        raise InvalidArgument(f"bound must be > 0, got {bound}")
    if not 0 <= min_width <= max_width <= 2 * bound:
        raise InvalidArgument(f"need 0 <= min_width <= max_width <= 2 * bound, got min_width={min_width}, "
                              f"max_width={max_width}, bound={bound}")
    return _boxes(dim, bound, min_width, max_width, dyadic, max_denominator)


@st.composite
def _points_in(draw, box, max_denominator):
    point = []
    for a, b in box.intervals():
        if a == b:
            point.append(a)
            continue
        choice = draw(st.integers(0, 3))
        if choice == 0:
            point.append(a)
        elif choice == 1:
            point.append(b)
        elif choice == 2:
            point.append((a + b) / 2)
        else:
            u = draw(_rational_between(fmpq(0), fmpq(1), max_denominator, False))
            point.append(a + (b - a) * u)
    return tuple(point)


def points_in(box: Box, max_denominator: int = 64) -> st.SearchStrategy[tuple[fmpq, ...]]:
    """Exact rational points (tuples of ``fmpq``) of the closed ``box``: corners, midpoints and
    ``lo + u * (hi - lo)`` with rational u in [0, 1] (denominator <= max_denominator)."""
    if not isinstance(box, Box):
        raise InvalidArgument(f"points_in needs a Box, got {box!r}")
    return _points_in(box, max_denominator)


@st.composite
def _boxes_in(draw, box, min_width, max_denominator):
    lo, hi = [], []
    for a, b in box.intervals():
        w = draw(_rational_between(min(min_width, b - a), b - a, max_denominator, False))
        start = draw(_rational_between(a, b - w, max_denominator, False))
        lo.append(start)
        hi.append(start + w)
    return Box(tuple(lo), tuple(hi))


def boxes_in(box: Box, min_width=0, max_denominator: int = 64) -> st.SearchStrategy[Box]:
    """Sub-boxes of ``box`` (exact rational endpoints), each component at least ``min_width`` wide (or the
    whole component when it is narrower)."""
    if not isinstance(box, Box):
        raise InvalidArgument(f"boxes_in needs a Box, got {box!r}")
    min_width = _exact(min_width, "min_width")
    if min_width < 0:
        raise InvalidArgument(f"min_width must be >= 0, got {min_width}")
    return _boxes_in(box, min_width, max_denominator)


# polynomials --------------------------------------------------------------------------------------
def _nonzero_coefficients(bound: int = 4, max_denominator: int = 8) -> st.SearchStrategy[fmpq]:
    return st.builds(lambda sign, num, den: fmpq(sign * num, den), st.sampled_from([1, -1]),
                     st.integers(1, bound * max_denominator), st.integers(1, max_denominator))


@st.composite
def _exponents(draw, nnames, max_degree):
    remaining = draw(st.integers(0, max_degree))
    out = []
    for _ in range(nnames):
        e = draw(st.integers(0, remaining))
        out.append(e)
        remaining -= e
    return tuple(out)


def polynomials(variables: Sequence[str], max_degree: int = 3, max_terms: int = 6, *, min_terms: int = 1,
                parameters: Sequence[str] = (), coefficients: st.SearchStrategy | None = None
                ) -> st.SearchStrategy[fmpq_mpoly]:
    """Exact polynomials (``fmpq_mpoly``) of total degree <= max_degree with min_terms..max_terms terms.

    The polynomial lives over the context ``PolySystem.make_context(variables, parameters)`` (python-flint
    caches contexts by names, so it is the context of every PolySystem with those names): pass it to
    ``PolySystem.from_polys([p, ...], variables, parameters)``, or use :func:`poly_systems`.
    Coefficients are drawn from ``coefficients`` (default: non-zero rationals, |c| <= 4, denominator
    <= 8); a drawn zero coefficient just drops its term.
    """
    names = tuple(variables) + tuple(parameters)
    ctx = PolySystem.make_context(tuple(variables), tuple(parameters))
    if not (isinstance(max_degree, int) and 0 <= max_degree <= 50):
        raise InvalidArgument(f"max_degree must be an integer in [0, 50], got {max_degree!r}")
    monomials = comb(len(names) + max_degree, max_degree)
    if not (isinstance(max_terms, int) and 1 <= min_terms <= max_terms):
        raise InvalidArgument(f"need 1 <= min_terms <= max_terms, got min_terms={min_terms!r}, max_terms={max_terms!r}")
    hi = min(max_terms, monomials)
    lo = min(min_terms, hi)
    coeffs = coefficients if coefficients is not None else _nonzero_coefficients()
    terms = st.dictionaries(_exponents(len(names), max_degree), coeffs.map(lambda c: _exact(c, "coefficient")),
                            min_size=lo, max_size=hi)
    return terms.map(ctx.from_dict)


def poly_systems(variables: Sequence[str], equations: int | None = None, max_degree: int = 3,
                 max_terms: int = 6, *, parameters: Sequence[str] = ()) -> st.SearchStrategy[PolySystem]:
    """PolySystems of ``equations`` random polynomials (default: square) from :func:`polynomials`.

    Nothing is known about their roots: use them for evaluation and enclosure properties.
    """
    names = _names(variables)
    count = len(names) if equations is None else equations
    if not (isinstance(count, int) and count >= 1):
        raise InvalidArgument(f"equations must be an integer >= 1, got {equations!r}")
    polys = polynomials(names, max_degree, max_terms, parameters=parameters)
    return st.lists(polys, min_size=count, max_size=count).map(
        lambda eqs: PolySystem.from_polys(eqs, names, tuple(parameters)))


# systems with planted roots ---------------------------------------------------------------------
@st.composite
def _planted(draw, n, names, bound, max_denominator, max_quadratic_terms, max_radius):
    ctx = PolySystem.make_context(names)
    gens = ctx.gens()
    root = tuple(draw(rationals(max_denominator, bound)) for _ in range(n))
    d = [gens[j] - root[j] for j in range(n)]
    small = rationals(4, 1)
    pairs = [(j, k) for j in range(n) for k in range(j, n)]
    equations, radius = [], max_radius
    for i in range(n):
        off = [draw(small) if j != i else fmpq(0) for j in range(n)]
        diag = draw(st.sampled_from([1, -1])) * fmpq(n + draw(st.integers(0, 2 * n)))
        delta = abs(diag) - sum(abs(c) for c in off)  # >= 1: |diag| >= n, |off| <= 1
        quad = draw(st.dictionaries(st.sampled_from(pairs), small, max_size=max_quadratic_terms))
        q = sum((abs(c) for c in quad.values()), fmpq(0))
        if q > 0:
            radius = min(radius, delta / (4 * q))
        eq = ctx.constant(0)
        for j in range(n):
            coeff = diag if j == i else off[j]
            if coeff:
                eq += coeff * d[j]
        for (j, k), c in quad.items():
            if c:
                eq += c * d[j] * d[k]
        equations.append(eq)
    lo, hi = [], []
    part = _rational_between(fmpq(1, 8), fmpq(1), 16, False)
    for j in range(n):
        lo.append(root[j] - radius * draw(part))
        hi.append(root[j] + radius * draw(part))
    domain = Box(tuple(lo), tuple(hi))
    return PlantedSystem(PolySystem.from_polys(equations, names), [root], domain)


def square_systems_with_planted_roots(n: int, *, variables: Sequence[str] | None = None, bound=4,
                                      max_denominator: int = 16, max_quadratic_terms: int = 3,
                                      max_radius=2) -> st.SearchStrategy[PlantedSystem]:
    """Square systems F(x) = A (x - r) + Q(x - r) of n equations with one planted rational root r.

    A has |A_ii| in [n, 3n] and off-diagonal entries in [-1, 1] (strictly diagonally dominant:
    delta_i = |A_ii| - sum_{j != i} |A_ij| >= 1); Q_i is a sum of at most ``max_quadratic_terms`` products
    c (x_j - r_j)(x_k - r_k) with |c| <= 1, q_i = sum |c|. The domain lies inside r + [-rho, rho]**n with
    rho = min(max_radius, min_i delta_i / (4 q_i)), and contains r strictly inside. Then:

    - r is the only root in the domain: for d = x - r != 0, |(A d)_i| >= delta_i |d|_inf for the row i
      where |d_i| = |d|_inf, while |Q_i(d)| <= q_i |d|_inf**2 <= delta_i |d|_inf / 4;
    - the Jacobian A + Q'(d) is strictly diagonally dominant on the domain (the row sums of |Q_i'| are
      <= 2 q_i rho <= delta_i / 2), hence non-singular: r is a regular root.

    Returns a :class:`PlantedSystem` ``(system, [r], domain)``; variables are ``x0 .. x{n-1}`` unless
    ``variables`` names them.
    """
    if not (isinstance(n, int) and 1 <= n <= 64):
        raise InvalidArgument(f"n must be an integer in [1, 64], got {n!r}")
    names = _names(variables, n)
    PolySystem.make_context(names)
    max_radius = _exact(max_radius, "max_radius")
    if max_radius <= 0:
        raise InvalidArgument(f"max_radius must be > 0, got {max_radius}")
    return _planted(n, names, _exact(bound, "bound"), max_denominator, max_quadratic_terms, max_radius)


@st.composite
def _distinct(draw, count, bound, max_denominator):
    values = draw(st.lists(rationals(max_denominator, bound), min_size=1, max_size=count, unique_by=lambda q: q))
    return values


@st.composite
def _interval_avoiding(draw, coords: list[fmpq], margin: fmpq, max_denominator: int, cut: bool):
    """(lo, hi) with lo < hi, neither equal to a value of coords, at distance >= margin from them
    where the spacing of coords allows (else a quarter of the gap)."""
    cs = sorted(set(coords))
    gaps = len(cs) + 1  # gap g is the open interval between cs[g-1] and cs[g] (unbounded at the ends)

    def allowed(g):
        left = cs[0] - 2 if g == 0 else cs[g - 1]
        right = cs[-1] + 2 if g == len(cs) else cs[g]
        a = left if g == 0 else left + margin
        b = right if g == len(cs) else right - margin
        if a >= b:  # a gap narrower than 2 * margin: keep a quarter of it on each side
            a, b = left + (right - left) / 4, right - (right - left) / 4
        return a, b

    if cut:
        g_lo = draw(st.integers(0, gaps - 1))
        g_hi = gaps - 1 - draw(st.integers(0, gaps - 1 - g_lo))  # shrinks towards the widest interval
    else:
        g_lo, g_hi = 0, gaps - 1
    a, b = allowed(g_lo)
    if g_lo == g_hi:
        mid = (a + b) / 2
        lo = draw(_rational_between(a, mid, max_denominator, False))
        hi = draw(_rational_between(mid, b, max_denominator, False))
        if hi == lo:
            hi = b
    else:
        c, d = allowed(g_hi)
        lo = draw(_rational_between(a, b, max_denominator, False))
        hi = draw(_rational_between(c, d, max_denominator, False))
    return lo, hi


@st.composite
def _all_roots(draw, dim, names, max_factors, bound, max_denominator, mix, margin):
    ctx = PolySystem.make_context(names)
    xs = draw(_distinct(max_factors, bound, max_denominator))
    scale = draw(rationals(4, 3).filter(lambda q: q != 0))
    if dim == 1:
        (x,) = ctx.gens()
        eq = ctx.constant(scale)
        for a in xs:
            eq *= x - a
        roots = [(a,) for a in xs]
        lo, hi = draw(_interval_avoiding(xs, margin, max_denominator, draw(st.booleans())))
        inside = sorted(r for r in roots if lo < r[0] < hi)
        return PlantedSystem(PolySystem.from_polys([eq], names), inside, Box((lo,), (hi,)))
    u, v = ctx.gens()
    bs = draw(_distinct(max_factors, bound, max_denominator))
    slope = draw(rationals(4, 1))
    if mix:
        m1, m2 = draw(rationals(4, 1)), draw(rationals(4, 1))
        lam, mu = draw(rationals(4, 1)), draw(rationals(4, 1))
    else:
        m1 = m2 = lam = mu = fmpq(0)
    # (x, y) = M (u, v) with M = [[1 + m1 m2, m1], [m2, 1]] (det 1), so (u, v) = M^-1 (x, y)
    x_of = (1 + m1 * m2) * u + m1 * v
    y_of = m2 * u + v
    f1 = ctx.constant(scale)
    for a in xs:
        f1 *= x_of - a
    f2 = ctx.constant(1)
    for b in bs:
        f2 *= y_of - slope * x_of - b
    # row operations with determinant 1 keep the zero set and the regularity of every root
    g2 = f2 + lam * f1
    g1 = f1 + mu * g2
    roots = []
    for a in xs:
        for b in bs:
            x, y = a, slope * a + b
            roots.append((x - m1 * y, -m2 * x + (1 + m1 * m2) * y))
    cut = draw(st.booleans())  # False (where it shrinks to): the domain holds every root
    lo0, hi0 = draw(_interval_avoiding([r[0] for r in roots], margin, max_denominator, cut))
    lo1, hi1 = draw(_interval_avoiding([r[1] for r in roots], margin, max_denominator, cut))
    inside = sorted(r for r in roots if lo0 < r[0] < hi0 and lo1 < r[1] < hi1)
    return PlantedSystem(PolySystem.from_polys([g1, g2], names), inside, Box((lo0, lo1), (hi0, hi1)))


def systems_with_all_roots_known(dim: int = 1, *, variables: Sequence[str] | None = None, max_factors: int = 3,
                                 bound=3, max_denominator: int = 8, mix: bool = True,
                                 margin=fmpq(1, 8)) -> st.SearchStrategy[PlantedSystem]:
    """Square systems in 1 or 2 unknowns whose real roots are ALL known exactly, with a domain.

    dim = 1: F(x) = c (x - a_1) ... (x - a_K) with distinct rationals a_k.
    dim = 2: F1 = c prod_k (x - a_k), F2 = prod_l (y - s x - b_l) with distinct a_k and distinct b_l (a
    triangular system whose K * L roots (a_k, s a_k + b_l) are all simple), then, if ``mix``, made
    non-triangular by a unimodular change of variables (x, y) = M (u, v) and unimodular row operations
    (G2 = F2 + lam F1, G1 = F1 + mu G2), which keep the zero set (mapped by M^-1) and regularity.

    ``roots`` are exactly the roots strictly inside ``domain`` (sorted); the domain's faces keep a distance
    >= ``margin`` from every root coordinate where the roots' spacing allows (a face never passes through
    a root). About half the draws (and every shrunk example) hold all roots; the others cut the domain
    through the roots' gaps and may hold none.
    """
    if dim not in (1, 2):
        raise InvalidArgument(f"dim must be 1 or 2, got {dim!r}")
    if not (isinstance(max_factors, int) and 1 <= max_factors <= 8):
        raise InvalidArgument(f"max_factors must be an integer in [1, 8], got {max_factors!r}")
    names = _names(variables, dim) if variables is not None else (("x",) if dim == 1 else ("u", "v"))
    PolySystem.make_context(names)
    margin = _exact(margin, "margin")
    if not 0 < margin < 1:
        raise InvalidArgument(f"margin must lie in (0, 1), got {margin}")
    return _all_roots(dim, names, max_factors, _exact(bound, "bound"), max_denominator, mix, margin)


@st.composite
def _singular(draw, n, names, bound, max_denominator):
    ctx = PolySystem.make_context(names)
    gens = ctx.gens()
    root = tuple(draw(rationals(max_denominator, bound)) for _ in range(n))
    # d = P (x - r) with P unit upper triangular (unimodular): d_0 = x_0 - r_0 + sum p_j (x_j - r_j)
    shifts = [gens[j] - root[j] for j in range(n)]
    d = []
    for i in range(n):
        comb_i = shifts[i]
        for j in range(i + 1, n):
            p = draw(rationals(4, 1))
            if p:
                comb_i += p * shifts[j]
        d.append(comb_i)
    f = [d[0] ** 2 + sum((draw(rationals(4, 1)) * d[0] * d[j] for j in range(1, n)), ctx.constant(0))]
    f += [d[i] for i in range(1, n)]
    # unit lower triangular row operations: the zero set and the singular Jacobian are kept
    eqs = []
    for i in range(n):
        g = f[i]
        for j in range(i):
            c = draw(rationals(4, 1))
            if c:
                g += c * eqs[j]
        eqs.append(g)
    radius = draw(_rational_between(fmpq(1, 4), fmpq(2), 8, False))
    part = _rational_between(fmpq(1, 8), fmpq(1), 16, False)
    lo = tuple(root[j] - radius * draw(part) for j in range(n))
    hi = tuple(root[j] + radius * draw(part) for j in range(n))
    return PlantedSystem(PolySystem.from_polys(eqs, names), [root], Box(lo, hi))


def square_systems_with_singular_root(n: int, *, variables: Sequence[str] | None = None, bound=3,
                                      max_denominator: int = 8) -> st.SearchStrategy[PlantedSystem]:
    """Square systems with an isolated SINGULAR rational root r (a double root), and a domain around it.

    With d = P (x - r), P unit upper triangular: F_0 = d_0**2 + sum_j c_j d_0 d_j, F_i = d_i (i >= 1),
    then unit lower triangular row operations. The zero set is {r} (d_i = 0 for i >= 1 forces d_0**2 = 0)
    and the Jacobian at r has rank n - 1. No Krawczyk box containing r can pass (K(X) inside X implies a
    non-singular Jacobian on X), so a sound certifier returns UNDECIDED there, never CERTIFIED. The
    domain contains r strictly inside (r is its only root).
    """
    if not (isinstance(n, int) and 1 <= n <= 64):
        raise InvalidArgument(f"n must be an integer in [1, 64], got {n!r}")
    names = _names(variables, n)
    PolySystem.make_context(names)
    return _singular(n, names, _exact(bound, "bound"), max_denominator)


@st.composite
def _branch(draw, n, names, parameter, bound, max_denominator, max_quadratic_terms):
    ctx = PolySystem.make_context(names, (parameter,))
    gens = ctx.gens()
    t = gens[n]
    base = tuple(draw(rationals(max_denominator, bound)) for _ in range(n))
    velocity = tuple(draw(rationals(max_denominator, 2)) for _ in range(n))
    d = [gens[j] - base[j] - velocity[j] * t for j in range(n)]
    small = rationals(4, 1)
    pairs = [(j, k) for j in range(n) for k in range(j, n)]
    equations = []
    for i in range(n):
        diag = draw(st.sampled_from([1, -1])) * fmpq(n + draw(st.integers(0, 2 * n)))
        eq = diag * d[i]
        for j in range(n):
            if j != i:
                c = draw(small)
                if c:
                    eq += c * d[j]
        for (j, k), c in draw(st.dictionaries(st.sampled_from(pairs), small, max_size=max_quadratic_terms)).items():
            if c:
                eq += c * d[j] * d[k]
        equations.append(eq)
    t0 = draw(rationals(8, 1))
    t1 = t0 + draw(_rational_between(fmpq(1, 8), fmpq(2), 8, False))
    return PlantedBranch(PolySystem.from_polys(equations, names, (parameter,)), base, velocity, (t0, t1))


def square_systems_with_planted_branch(n: int, *, variables: Sequence[str] | None = None, parameter: str = "t",
                                       bound=3, max_denominator: int = 16,
                                       max_quadratic_terms: int = 2) -> st.SearchStrategy[PlantedBranch]:
    """Square systems F(x, t) = A d + Q(d), d = x - base - t * velocity, with the planted branch
    x(t) = base + t * velocity over t_range.

    A is strictly diagonally dominant (as in :func:`square_systems_with_planted_roots`) and Q is quadratic
    in d, so F(x(t), t) = 0 and the Jacobian there is A: the branch is regular for every t, and a
    certified continuation over t_range must be complete (budgets permitting). Other branches may exist
    away from it (Q can create them), never crossing it.
    """
    if not (isinstance(n, int) and 1 <= n <= 16):
        raise InvalidArgument(f"n must be an integer in [1, 16], got {n!r}")
    names = _names(variables, n)
    PolySystem.make_context(names, (parameter,))
    return _branch(n, names, parameter, _exact(bound, "bound"), max_denominator, max_quadratic_terms)
