"""Exact algebraic identities, proven with python-flint and written as ``identity`` certificates.

An *expression* is a polynomial leaf -- an ``fmpq_mpoly`` over the names (variables, then
parameters), an exact rational constant (int, Fraction, fmpq) or polynomial text for
:func:`kinecert.verify.arith.polynomial.parse_polynomial` -- or a tuple (or list)::

    ("+", e, ...)   ("*", e, ...)   ("-", e)   ("-", e, e)   ("^", e, k)

the grammar of the certificate's ``data`` (where leaves become canonical polynomial text). Each
function expands its expressions exactly with ``fmpq_mpoly`` arithmetic and returns an
:class:`IdentityResult`; ``holds`` is decided exactly (no floats, no balls). Only a result that
holds gets a certificate (:func:`kinecert.verify.solve.proofs.identity_certificate` refuses the others),
so a false identity is never written. Why it is sound: the checker re-expands the same
expressions with ``Fraction`` arithmetic; equality of expanded polynomials over Q is equality
as polynomial functions, and ``target = sum h_i g_i`` puts the target in the ideal of the g_i, so
it vanishes on their common zero set (over R or C, for every value of the parameters).

* :func:`prove_equal`: lhs == rhs;
* :func:`prove_zero`: every expression is the zero polynomial;
* :func:`prove_membership`: target == sum multipliers[i] * relations[i] (the multipliers are
  inputs: finding them is the caller's business, e.g. a division or a Groebner computation);
* :func:`refute_zero`: an expression is not zero, with an exact point where it is not.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Sequence

from flint import fmpq, fmpq_mpoly, fmpq_mpoly_ctx, fmpz

from kinecert.certificates.canonical import rational_text

from ..arith.arbfun import to_fmpq
from ..arith.numbers import exact_rational
from ..arith.polynomial import parse_polynomial, poly_text
from ..errors import InputError

__all__ = ["IdentityResult", "expand", "to_json", "prove_equal", "prove_zero", "prove_membership",
           "refute_zero"]

_OPS = ("+", "-", "*", "^")
MAX_POWER = 64      # the checker's default degree limit


@dataclass(frozen=True)
class IdentityResult:
    """An exact identity check. ``data`` is the certificate's data (JSON, exact text);
    ``equations`` the texts of problem.equations (the relations when they live in the problem);
    ``residual`` what is left over (all zero when ``holds``)."""

    form: str                        # "equals", "zero", "membership" or "nonzero"
    holds: bool
    variables: tuple[str, ...]
    parameters: tuple[str, ...]
    data: dict
    equations: tuple[str, ...] = ()
    residual: tuple = field(default=(), repr=False)


def _context(variables: Sequence[str], parameters: Sequence[str]) -> fmpq_mpoly_ctx:
    names = tuple(variables) + tuple(parameters)
    if len(set(names)) != len(names):
        raise InputError(f"duplicate names in {names}", field="variables")
    return fmpq_mpoly_ctx.get(names, "lex")


def _leaf(e, ctx: fmpq_mpoly_ctx, where: str) -> fmpq_mpoly:
    if isinstance(e, fmpq_mpoly):
        if e.context().names() != ctx.names():
            raise InputError(f"polynomial over {e.context().names()}, expected {ctx.names()}", field=where)
        return e if e.context() is ctx else ctx.from_dict(dict(e.to_dict()))
    if isinstance(e, str):
        return parse_polynomial(e, ctx, field=where)
    if isinstance(e, fmpz):
        return ctx.constant(fmpq(e))
    try:
        return ctx.constant(to_fmpq(e))
    except TypeError:
        raise InputError(f"not an expression: {e!r}", field=where) from None


def _parts(e, where: str) -> tuple:
    if not e or e[0] not in _OPS or len(e) < 2 or (e[0] == "-" and len(e) > 3) or (e[0] == "^" and len(e) != 3):
        raise InputError(f"expected ('+'|'*', e, ...), ('-', e[, e]) or ('^', e, k), got {e!r}", field=where)
    if e[0] == "^":
        k = e[2]
        if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k <= MAX_POWER:
            raise InputError(f"a power needs an integer exponent in [0, {MAX_POWER}], got {k!r}", field=where)
    return e[0], e[1:]


def expand(e, ctx: fmpq_mpoly_ctx, where: str = "expression") -> fmpq_mpoly:
    """The exact polynomial of an expression over ``ctx``."""
    if not isinstance(e, (tuple, list)):
        return _leaf(e, ctx, where)
    op, args = _parts(e, where)
    if op == "^":
        return expand(args[0], ctx, f"{where}[1]") ** args[1]
    values = [expand(a, ctx, f"{where}[{i}]") for i, a in enumerate(args, 1)]
    if op == "-":
        return -values[0] if len(values) == 1 else values[0] - values[1]
    out = values[0]
    for v in values[1:]:
        out = out + v if op == "+" else out * v
    return out


def _text(p: fmpq_mpoly) -> str:
    return poly_text(p, p.context().names())


def to_json(e, ctx: fmpq_mpoly_ctx, where: str = "expression"):
    """The certificate form of an expression: leaves as canonical text, operators as lists."""
    if not isinstance(e, (tuple, list)):
        return _text(_leaf(e, ctx, where))
    op, args = _parts(e, where)
    if op == "^":
        return ["^", to_json(args[0], ctx, f"{where}[1]"), args[1]]
    return [op] + [to_json(a, ctx, f"{where}[{i}]") for i, a in enumerate(args, 1)]


def prove_equal(lhs, rhs, variables: Sequence[str], parameters: Sequence[str] = ()) -> IdentityResult:
    """lhs == rhs as polynomials (exact expansion of both sides)."""
    ctx = _context(variables, parameters)
    rest = expand(lhs, ctx, "lhs") - expand(rhs, ctx, "rhs")
    data = {"polynomial": to_json(lhs, ctx, "lhs"), "equals": to_json(rhs, ctx, "rhs")}
    return IdentityResult("equals", rest.is_zero(), tuple(variables), tuple(parameters), data, (), (rest,))


def prove_zero(expressions: Sequence, variables: Sequence[str], parameters: Sequence[str] = ()) -> IdentityResult:
    """Every expression expands to the zero polynomial."""
    ctx = _context(variables, parameters)
    values = tuple(expand(e, ctx, f"expressions[{i}]") for i, e in enumerate(expressions))
    data = {"zero": [to_json(e, ctx, f"expressions[{i}]") for i, e in enumerate(expressions)]}
    return IdentityResult("zero", all(v.is_zero() for v in values), tuple(variables), tuple(parameters),
                          data, (), values)


def prove_membership(target, multipliers: Sequence, relations: Sequence, variables: Sequence[str],
                     parameters: Sequence[str] = (), *, relations_in_problem: bool = True) -> IdentityResult:
    """target == sum multipliers[i] * relations[i] exactly (ideal membership with explicit multipliers).

    With ``relations_in_problem`` (default) the relations (leaves only: polynomials or text) are
    written as problem.equations and the data omits them; otherwise they go into data.relations
    (any expressions).
    """
    if len(multipliers) != len(relations):
        raise InputError(f"{len(multipliers)} multipliers for {len(relations)} relations", field="multipliers")
    ctx = _context(variables, parameters)
    rels = [expand(g, ctx, f"relations[{i}]") for i, g in enumerate(relations)]
    total = ctx.constant(0)
    for i, (h, g) in enumerate(zip(multipliers, rels)):
        total = total + expand(h, ctx, f"multipliers[{i}]") * g
    rest = expand(target, ctx, "target") - total
    data = {"target": to_json(target, ctx, "target"),
            "multipliers": [to_json(h, ctx, f"multipliers[{i}]") for i, h in enumerate(multipliers)]}
    equations: tuple = ()
    if relations_in_problem:
        for i, g in enumerate(relations):
            if isinstance(g, (tuple, list)):
                raise InputError("relations written as problem.equations must be polynomials, not trees",
                                 field=f"relations[{i}]")
        equations = tuple(_text(g) for g in rels)
    else:
        data["relations"] = [to_json(g, ctx, f"relations[{i}]") for i, g in enumerate(relations)]
    return IdentityResult("membership", rest.is_zero(), tuple(variables), tuple(parameters), data,
                          equations, (rest,))


def _value(p: fmpq_mpoly, point: Sequence[fmpq]) -> fmpq:
    total = fmpq(0)
    for exps, c in p.terms():
        term = fmpq(c)
        for v, e in zip(point, exps):
            if e:
                term *= v ** int(e)
        total += term
    return total


def refute_zero(expression, variables: Sequence[str], parameters: Sequence[str] = (),
                point: Sequence | None = None) -> IdentityResult:
    """The expression is not the zero polynomial: holds when its exact value at ``point`` is non-zero.

    Without ``point``, the integer grid {0, ..., d}^n (d the largest degree in one name) is searched
    in a fixed order: a non-zero polynomial cannot vanish on all of it, so a point is found iff the
    polynomial is non-zero (the search is exponential in n; pass a point for many names).
    """
    ctx = _context(variables, parameters)
    p = expand(expression, ctx, "expression")
    names = len(ctx.names())
    if point is None:
        found = None
        if not p.is_zero():
            d = max(max((int(e) for e in exps), default=0) for exps, _ in p.terms())
            for candidate in itertools.product(range(d + 1), repeat=names):
                if _value(p, [fmpq(v) for v in candidate]) != 0:
                    found = candidate
                    break
        point = found if found is not None else (0,) * names
    if len(point) != names:
        raise InputError(f"a point of {len(point)} coordinates for {names} names", field="point")
    exact = [exact_rational(v, f"point[{i}]") for i, v in enumerate(point)]
    value = _value(p, exact)
    data = {"nonzero": to_json(expression, ctx, "expression"), "point": [rational_text(v) for v in exact]}
    return IdentityResult("nonzero", value != 0, tuple(variables), tuple(parameters), data, (), (value,))
