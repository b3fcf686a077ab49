"""Polynomial systems with exact rational coefficients: named unknowns and parameters, exact Jacobian,
and compiled term lists that evaluate over Arb balls (natural and centred forms).

The exact objects are python-flint ``fmpq_mpoly`` over one context whose generators are the unknowns
followed by the parameters. python-flint does not evaluate an ``fmpq_mpoly`` at ``arb`` balls, so each
polynomial is compiled once into a term list (:class:`TermList`) that :class:`ArbProgram` evaluates
with + - x only; the enclosure is rigorous at whatever precision the caller has set.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property
from typing import Iterable, Sequence

from flint import arb, arb_mat, fmpq, fmpq_mpoly, fmpq_mpoly_ctx

from ..errors import SystemError_
from .arbfun import arb_endpoints, arb_pow, to_fmpq
from .precision import workprec

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class TermList:
    """A polynomial as terms: ``sum coefficients[k] * prod names[v]**exponents[k][v]`` (exact)."""

    exponents: tuple[tuple[int, ...], ...]
    coefficients: tuple[fmpq, ...]

    @classmethod
    def of(cls, poly: fmpq_mpoly) -> "TermList":
        items = sorted(poly.terms(), reverse=True)
        return cls(tuple(tuple(int(e) for e in m) for m, _ in items), tuple(c for _, c in items))

    def as_pair(self) -> tuple[tuple[tuple[int, ...], ...], tuple[fmpq, ...]]:
        return self.exponents, self.coefficients


class ArbProgram:
    """Evaluates a list of term lists over Arb balls; returns enclosures of every polynomial.

    Powers of each name are formed once per call (even powers of balls straddling 0 stay >= 0).
    Coefficients are converted to balls at the caller's precision on each call, so a program may be
    reused across the precision ladder.
    """

    def __init__(self, polys: Sequence[TermList], nnames: int):
        self.nnames = nnames
        self.polys = tuple(polys)
        maxdeg = [0] * nnames
        compiled = []
        for poly in self.polys:
            terms = []
            for exps, coeff in zip(poly.exponents, poly.coefficients):
                factors = tuple((v, e) for v, e in enumerate(exps) if e)
                for v, e in factors:
                    maxdeg[v] = max(maxdeg[v], e)
                terms.append((coeff, factors))
            compiled.append(tuple(terms))
        self._compiled = tuple(compiled)
        self._maxdeg = tuple(maxdeg)

    def __call__(self, values: Sequence[arb]) -> list[arb]:
        if len(values) != self.nnames:
            raise SystemError_(f"expected {self.nnames} values, got {len(values)}")
        powers = []
        for v, x in enumerate(values):
            row = [arb(1), x]
            for k in range(2, self._maxdeg[v] + 1):
                row.append(arb_pow(x, k) if k % 2 == 0 else row[k - 1] * x)
            powers.append(row)
        out = []
        for terms in self._compiled:
            total = arb(0)
            for coeff, factors in terms:
                term = arb(coeff)
                for v, e in factors:
                    term *= powers[v][e]
                total += term
            out.append(total)
        return out


@dataclass(frozen=True)
class PolySystem:
    """Polynomial equations F(x, p) = 0 in unknowns ``variables`` and parameters ``parameters``.

    Coefficients are exact rationals; ``jacobian`` is exact (d F_i / d x_j, unknowns only).
    """

    variables: tuple[str, ...]
    parameters: tuple[str, ...]
    equations: tuple[fmpq_mpoly, ...]
    context: fmpq_mpoly_ctx = field(repr=False, compare=False)

    # construction -------------------------------------------------------------------------
    @staticmethod
    def make_context(variables: Sequence[str], parameters: Sequence[str] = ()) -> fmpq_mpoly_ctx:
        names = tuple(variables) + tuple(parameters)
        for name in names:
            if not isinstance(name, str) or not _NAME.match(name):
                raise SystemError_(f"invalid variable name {name!r}", field="variables")
        if len(set(names)) != len(names):
            raise SystemError_(f"duplicate names in {names}", field="variables")
        if not variables:
            raise SystemError_("a system needs at least one unknown", field="variables")
        return fmpq_mpoly_ctx.get(names, "lex")

    @classmethod
    def from_polys(cls, equations: Iterable[fmpq_mpoly], variables: Sequence[str],
                   parameters: Sequence[str] = ()) -> "PolySystem":
        ctx = cls.make_context(variables, parameters)
        eqs = []
        for i, eq in enumerate(equations):
            if not isinstance(eq, fmpq_mpoly) or eq.context() is not ctx:
                raise SystemError_(f"equation {i} is not a polynomial over {ctx.names()}", field=f"equations[{i}]")
            eqs.append(eq)
        if not eqs:
            raise SystemError_("a system needs at least one equation", field="equations")
        return cls(tuple(variables), tuple(parameters), tuple(eqs), ctx)

    @classmethod
    def from_strings(cls, equations: Iterable[str], variables: Sequence[str],
                     parameters: Sequence[str] = ()) -> "PolySystem":
        """Parse equations such as ``"x^2 + (y - 1/3)*y - 2"`` (+ - * ^, parentheses, rationals)."""
        ctx = cls.make_context(variables, parameters)
        eqs = tuple(parse_polynomial(text, ctx, field=f"equations[{i}]") for i, text in enumerate(equations))
        return cls.from_polys(eqs, variables, parameters)

    # structure ----------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return self.variables + self.parameters

    @property
    def nvars(self) -> int:
        return len(self.variables)

    @property
    def nparams(self) -> int:
        return len(self.parameters)

    @property
    def neqs(self) -> int:
        return len(self.equations)

    @property
    def is_square(self) -> bool:
        return self.neqs == self.nvars

    def require_square(self, what: str) -> None:
        if not self.is_square:
            raise SystemError_(
                f"{what} needs a square system, got {self.neqs} equations in {self.nvars} unknowns",
                field="equations",
            )

    @cached_property
    def jacobian(self) -> tuple[tuple[fmpq_mpoly, ...], ...]:
        """Exact partial derivatives d F_i / d x_j with respect to the unknowns."""
        return tuple(tuple(eq.derivative(j) for j in range(self.nvars)) for eq in self.equations)

    @cached_property
    def parameter_jacobian(self) -> tuple[tuple[fmpq_mpoly, ...], ...]:
        """Exact partial derivatives d F_i / d p_k with respect to the parameters."""
        return tuple(
            tuple(eq.derivative(self.nvars + k) for k in range(self.nparams)) for eq in self.equations
        )

    @cached_property
    def term_lists(self) -> tuple[TermList, ...]:
        return tuple(TermList.of(eq) for eq in self.equations)

    @cached_property
    def jacobian_term_lists(self) -> tuple[TermList, ...]:
        """Row-major term lists of the Jacobian entries."""
        return tuple(TermList.of(d) for row in self.jacobian for d in row)

    @cached_property
    def _f_program(self) -> ArbProgram:
        return ArbProgram(self.term_lists, len(self.names))

    @cached_property
    def _j_program(self) -> ArbProgram:
        return ArbProgram(self.jacobian_term_lists, len(self.names))

    @cached_property
    def _pj_program(self) -> ArbProgram:
        return ArbProgram(tuple(TermList.of(d) for row in self.parameter_jacobian for d in row), len(self.names))

    def evaluate_parameter_centred(self, point: Sequence, pballs: Sequence[arb], pcentre: Sequence[fmpq]) -> list[arb]:
        """F(y, P) enclosed as F(y, p_c) + dF/dp(y, P)(P - p_c) (mean value theorem in the parameters,
        p_c inside P) intersected with the natural form: for every p in P, F(y, p) lies in it."""
        y = [to_fmpq(v) for v in point]
        pc = [to_fmpq(v) for v in pcentre]
        ybs = [arb(v) for v in y]
        natural = self._f_program(ybs + list(pballs))
        fc = self.evaluate_exact(y, pc)
        dp = self._pj_program(ybs + list(pballs))
        m = self.nparams
        out = []
        for i in range(self.neqs):
            total = arb(fc[i])
            for k in range(m):
                total += dp[i * m + k] * (pballs[k] - arb(pc[k]))
            both = natural[i].intersection(total) if natural[i].overlaps(total) else total
            out.append(both)
        return out

    def degree(self) -> int:
        return max(eq.total_degree() for eq in self.equations)

    # evaluation ---------------------------------------------------------------------------
    def evaluate_exact(self, point: Sequence, params: Sequence = ()) -> list[fmpq]:
        """F at an exact rational point (exact rationals)."""
        values = [to_fmpq(v) for v in point] + [to_fmpq(v) for v in params]
        self._check_len(values)
        return [eq(*values) if not eq.is_constant() else _constant(eq) for eq in self.equations]

    def evaluate_arb(self, values: Sequence[arb], prec: int | None = None) -> list[arb]:
        """Natural interval extension: balls enclosing F over the balls ``values`` (unknowns, then parameters).

        At ``prec`` bits when given, else at the caller's working precision (verify.precision.workprec).
        """
        self._check_len(values)
        if prec is not None:
            with workprec(prec):
                return self._f_program(values)
        return self._f_program(values)

    def jacobian_arb(self, values: Sequence[arb], prec: int | None = None) -> arb_mat:
        """An ``arb_mat`` enclosing d F / d x over the balls ``values`` (at ``prec`` bits when given)."""
        self._check_len(values)
        if prec is not None:
            with workprec(prec):
                return self.jacobian_arb(values)
        entries = self._j_program(values)
        return arb_mat(self.neqs, self.nvars, entries)

    def evaluate_centred(self, values: Sequence[arb], centre: Sequence[fmpq], prec: int | None = None) -> list[arb]:
        """Mean-value (centred) form: F(c) + J(X)(X - c) encloses F over X (parameters as given).

        ``centre`` gives the unknowns' centre (exact, inside X); the parameters are taken as in
        ``values``. At ``prec`` bits when given.
        """
        if prec is not None:
            with workprec(prec):
                return self.evaluate_centred(values, centre)
        self._check_len(values)
        n = self.nvars
        if len(centre) != n:
            raise SystemError_(f"expected a centre of {n} coordinates, got {len(centre)}", field="centre")
        for j, c in enumerate(centre):
            # the mean-value theorem needs c in X: a centre outside gives a wrong "enclosure"
            if values[j].is_finite():
                lo, hi = arb_endpoints(values[j])
                if not lo <= to_fmpq(c) <= hi:
                    raise SystemError_(f"centre coordinate {j} = {c} lies outside the ball {values[j]}",
                                       field="centre")
        cvals = [arb(to_fmpq(c)) for c in centre] + list(values[n:])
        fc = self._f_program(cvals)
        jac = self._j_program(values)
        out = []
        for i in range(self.neqs):
            total = fc[i]
            for j in range(n):
                total += jac[i * n + j] * (values[j] - cvals[j])
            out.append(total)
        return out

    def _check_len(self, values: Sequence) -> None:
        if len(values) != len(self.names):
            raise SystemError_(
                f"expected {len(self.names)} values for {self.names}, got {len(values)}", field="point"
            )

    # text ---------------------------------------------------------------------------------
    def equation_texts(self) -> list[str]:
        """Exact text of each equation (the certificate grammar: terms, rationals, ``^``)."""
        return [poly_text(eq, self.names) for eq in self.equations]

    def with_parameters_fixed(self, values: dict[str, fmpq]) -> "PolySystem":
        """Substitute exact values for some parameters (they disappear from the system)."""
        keep = tuple(p for p in self.parameters if p not in values)
        unknown = set(values) - set(self.parameters)
        if unknown:
            raise SystemError_(f"not parameters of the system: {sorted(unknown)}", field="parameters")
        ctx = self.make_context(self.variables, keep)
        gens = ctx.gens()
        images = []
        for name in self.names:
            if name in values:
                images.append(ctx.constant(to_fmpq(values[name])))
            else:
                images.append(gens[(self.variables + keep).index(name)])
        eqs = tuple(eq.compose(*images, ctx=ctx) for eq in self.equations)
        return PolySystem(self.variables, keep, eqs, ctx)


def _constant(poly: fmpq_mpoly) -> fmpq:
    coeffs = poly.coeffs()
    return coeffs[0] if coeffs else fmpq(0)


# a small safe parser (no eval) ----------------------------------------------------------------
# re.ASCII: "\d" must not read the digits of other scripts as numbers
_TOKEN = re.compile(r"\s*(?:(\d+(?:\.\d+)?)|([A-Za-z_][A-Za-z0-9_]*)|(\*\*|[-+*^()/]))", re.ASCII)


def poly_text(poly: fmpq_mpoly, names) -> str:
    """Exact certificate text of a polynomial (terms, rationals, ``^``) over the variable ``names``."""
    from kinecert.certificates.canonical import polynomial_text

    t = TermList.of(poly)
    return polynomial_text(zip(t.exponents, t.coefficients), list(names))


def parse_polynomial(text: str, ctx: fmpq_mpoly_ctx, field: str = "polynomial") -> fmpq_mpoly:
    """Parse ``text`` into an exact polynomial over ``ctx``; raise SystemError_ naming ``field``."""
    if not isinstance(text, str):
        raise SystemError_(f"expected polynomial text, got {text!r}", field=field)
    tokens = []
    pos = 0
    stripped = text.rstrip()
    while pos < len(stripped):
        m = _TOKEN.match(stripped, pos)
        if not m or m.end() == pos:
            raise SystemError_(f"cannot parse {text!r} at position {pos}", field=field)
        tokens.append(m.group(1) and ("num", m.group(1)) or m.group(2) and ("name", m.group(2))
                      or ("op", "^" if m.group(3) == "**" else m.group(3)))
        pos = m.end()
    names = ctx.names()
    gens = dict(zip(names, ctx.gens()))
    index = 0

    def peek():
        return tokens[index] if index < len(tokens) else (None, None)

    def take():
        nonlocal index
        index += 1
        return tokens[index - 1]

    def fail(msg):
        raise SystemError_(f"cannot parse {text!r}: {msg}", field=field)

    def expression():
        kind, val = peek()
        sign = 1
        if (kind, val) in (("op", "-"), ("op", "+")):
            take()
            sign = -1 if val == "-" else 1
        total = term() * sign
        while peek() in (("op", "+"), ("op", "-")):
            _, op = take()
            total = total + term() if op == "+" else total - term()
        return total

    def term():
        value = power()
        while peek() in (("op", "*"), ("op", "/")):
            _, op = take()
            rhs = power()
            if op == "*":
                value = value * rhs
            else:
                if not rhs.is_constant() or rhs.is_zero():
                    fail("division only by a non-zero constant")
                value = value * ctx.constant(1 / _constant(rhs))
        return value

    def power():
        base = atom()
        if peek() == ("op", "^"):
            take()
            kind, val = take() if index < len(tokens) else (None, None)
            if kind != "num" or not val.isdigit():
                fail("exponent must be a non-negative integer")
            if int(val) > 1000:
                fail("exponent too large")
            base = base ** int(val)
        return base

    def atom():
        if index >= len(tokens):
            fail("unexpected end")
        kind, val = take()
        if kind == "num":
            return ctx.constant(to_fmpq(Fraction(val)))
        if kind == "name":
            if val not in gens:
                fail(f"unknown name {val!r} (known: {', '.join(names)})")
            return gens[val]
        if val == "(":
            inner = expression()
            if take() != ("op", ")"):
                fail("missing ')'")
            return inner
        if val == "-":
            return -power()
        fail(f"unexpected {val!r}")

    try:
        result = expression()
    except IndexError:
        fail("unexpected end")
    if index != len(tokens):
        fail(f"unexpected {tokens[index][1]!r}")
    return result
