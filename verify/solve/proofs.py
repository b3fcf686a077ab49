"""Certificate documents for verify/'s results, in the format of kinecert.certificates (unsealed).

Each builder embeds the problem exactly (equations as text with exact coefficients), the claim, the
verdict, the method and every number the independent checker needs to re-verify the result, plus
provenance and the assumptions that are not verified. Sealing and writing are done by
``kinecert.certificates.canonical`` (the one serialiser).
"""

from __future__ import annotations

import copy
from fractions import Fraction
from typing import TYPE_CHECKING, Iterable, Sequence

from kinecert import __version__
from kinecert.certificates.canonical import rational_text, seal_digest

if TYPE_CHECKING:   # the solvers' result types (annotations only: a certificate builder imports no solver)
    from ..arith.box import Box
    from ..arith.polynomial import PolySystem
    from .branch_and_prune import SolveResult
    from .connectivity import ConnectivityResult
    from .exact_rank import RankResult
    from .identity import IdentityResult
    from .krawczyk import RootResult
    from .parametric import BranchResult
    from .range_bound import RangeResult

FORMAT = "kinecert.certificate/1"
# The checker re-runs every test at the producer's precision plus this margin: an interval evaluation
# of the same formula at a higher precision is (up to rounding far below the producer's) contained in
# the producer's, so a decision that Arb made with a margin of a few ulps still holds for the checker.
CHECK_PREC_MARGIN = 64


def check_prec(prec: int) -> int:
    """The precision written into a certificate for the checker (producer's precision + margin)."""
    return prec + CHECK_PREC_MARGIN


def _q(value) -> str:
    """Exact text of a rational; a float stands for its exact (dyadic) value."""
    if isinstance(value, float):
        return rational_text(Fraction(value))
    return rational_text(value)


def _box(box: Box | None) -> list:
    return [] if box is None else [[_q(a), _q(b)] for a, b in zip(box.lo, box.hi)]


def _point(values: Iterable) -> list[str]:
    return [_q(v) for v in values]


def _matrix(rows: Sequence[Sequence]) -> list[list[str]]:
    return [[_q(v) for v in row] for row in rows]


def _problem(system: PolySystem) -> dict:
    return {"variables": list(system.variables), "parameters": list(system.parameters),
            "equations": system.equation_texts()}


def provenance(inputs: dict[str, str] | None = None, assumptions: Sequence[str] = ()) -> dict:
    """Tool version, the inputs' SHA-256 by relative path, and the assumptions NOT verified."""
    return {"tool": f"kinecert {__version__}", "inputs": dict(inputs or {}),
            "unverified_assumptions": list(assumptions)}


# What a certificate of each kind establishes when it is not about a design claim: the independent
# checker derives exactly this claim from the data and requires it (kinecert.certificates.check).
_GENERIC_CLAIMS = {"krawczyk": "unique-root", "exclusion": "no-root", "paving": "root-count", "branch": "branch",
                   "range-bound": "range-bound", "identity": "identity", "rank": "rank", "separation": "separated",
                   "merge": "merged", "composite": "all", "branch-max": "max-distance", "tower-norm": "on-line"}


def generic_claim(kind: str, data: dict) -> dict:
    """The claim a certificate of ``kind`` with ``data`` establishes by itself (no design claim)."""
    claim = {"kind": _GENERIC_CLAIMS[kind]}
    if kind == "paving":
        claim["count"] = sum(1 for r in data["roots"] if r["in_domain"] and "alias_of" not in r)
    elif kind == "rank":
        claim["rank"] = data["rank"]
    elif kind == "branch-max" and data["line"] is None:
        claim["kind"] = "not-collinear"
    return claim


def _document(kind: str, claim: dict | None, verdict: str, system: PolySystem | dict, method: dict, data: dict,
              prov: dict) -> dict:
    """A certificate document; ``claim`` None stands for the kind's generic claim (``generic_claim``)."""
    problem = system if isinstance(system, dict) else _problem(system)
    if claim is None:
        claim = generic_claim(kind, data)
    return {"format": FORMAT, "kind": kind, "claim": claim, "verdict": verdict,
            "problem": problem, "method": method, "data": data, "provenance": prov}


_NO_PROBLEM = {"variables": [], "parameters": [], "equations": []}


def krawczyk_certificate(system: PolySystem, root: RootResult, claim: dict | None, verdict: str, prov: dict) -> dict:
    """One root: F has exactly one root in root.box (for every parameter in root.parameters)."""
    if not root.certified:
        raise ValueError("only a CERTIFIED root has a certificate")
    data = {"prec": check_prec(root.prec), "box": _box(root.box), "point": _point(root.point),
            "preconditioner": _matrix(root.preconditioner), "parameters": _box(root.parameters)}
    method = {"name": "krawczyk", "reference": "Krawczyk (1969); Moore (1977): K(X) in int(X)"}
    return _document("krawczyk", claim, verdict, system, method, data, prov)


def exclusion_certificate(system: PolySystem, result, claim: dict | None, verdict: str, prov: dict) -> dict:
    """No root in the box: equation ``result.equation``'s natural enclosure misses 0 (verify/solve/exclusion.py)."""
    if not result.excluded:
        raise ValueError("only an EXCLUDED box has a certificate")
    data = {"prec": check_prec(result.prec), "box": _box(result.box), "equation": result.equation,
            "parameters": _box(result.parameters)}
    method = {"name": "exclusion", "form": "natural interval extension"}
    return _document("exclusion", claim, verdict, system, method, data, prov)


def paving_certificate(system: PolySystem, result: SolveResult, claim: dict | None, verdict: str, prov: dict) -> dict:
    """All roots in the domain: the preorder paving, the certified roots and their enclosures."""
    if not result.complete:
        raise ValueError("only a complete search has a certificate")
    roots = []
    for r in result.roots:
        entry = {"box": _box(r.box), "point": _point(r.point), "preconditioner": _matrix(r.preconditioner),
                 "enclosure": _box(r.enclosure), "in_domain": bool(r.in_domain)}
        if r.alias_of is not None:
            entry["alias_of"] = r.alias_of
        roots.append(entry)
    tree = []
    for node in result.tree:
        kind = node[0]
        if kind == "split":
            tree.append(["split", node[1], _q(node[2])])
        elif kind == "exclude":
            tree.append(["exclude", node[1]])
        elif kind == "exclude_centred":
            tree.append(["exclude_centred", node[1], _point(node[2])])
        elif kind == "root":
            tree.append(["root", node[1]])
        elif kind == "project":
            tree.append(["project", node[1], None if node[2] is None else _box(node[2])])
        elif kind == "contract":
            tree.append(["contract", _point(node[1]), _matrix(node[2]), _box(node[3])])
        else:
            raise ValueError(f"a complete paving has no {kind!r} node")
    data = {"prec": check_prec(result.prec), "domain": _box(result.domain), "parameters": _box(result.parameters),
            "roots": roots, "tree": tree}
    method = {"name": "branch-and-prune",
              "steps": "natural and centred-form exclusion, projection and Krawczyk contraction, Krawczyk certification, bisection"}
    return _document("paving", claim, verdict, system, method, data, prov)


def branch_certificate(result: BranchResult, claim: dict | None, verdict: str, prov: dict,
                       parameter_values: dict | None = None) -> dict:
    """A certified branch over [t0, reached] as chained parametric Krawczyk pieces."""
    pieces = [{"t": [_q(p.t_lo), _q(p.t_hi)], "box": _box(p.box), "point": _point(p.point),
               "preconditioner": _matrix(p.preconditioner)} for p in result.pieces]
    data = {"prec": check_prec(result.prec), "parameter": result.parameter,
            "parameter_values": {k: _q(v) for k, v in (parameter_values or {}).items()},
            "range": [_q(result.t0), _q(result.reached)],
            "start": _point(result.start.enclosure.midpoint()), "pieces": pieces}
    method = {"name": "parametric-krawczyk-chain"}
    return _document("branch", claim, verdict, result.system, method, data, prov)


def range_certificate(system: PolySystem, result: RangeResult, box: Box, claim: dict | None, verdict: str,
                      prov: dict) -> dict:
    """max (or min) of the system's first equation over ``box`` lies in [lo, hi]."""
    tree = []
    for node in result.tree:
        if node[0] == "split":
            tree.append(["split", node[1], _q(node[2])])
        elif node[1] == "natural":
            tree.append(["leaf", "natural"])
        else:
            tree.append(["leaf", "centred", _point(node[2])])
    data = {"prec": check_prec(result.prec), "polynomial": system.equation_texts()[0], "box": _box(box),
            "sense": result.sense, "bound": [_q(result.lo), _q(result.hi)],
            "witness": _point(result.witness), "tree": tree}
    problem_system = system
    doc = _document("range-bound", claim, verdict, problem_system, {"name": "branch-and-bound"}, data, prov)
    doc["problem"]["equations"] = []
    return doc


def identity_certificate(result: IdentityResult, claim: dict | None, verdict: str, prov: dict) -> dict:
    """An exact identity (``verify.identity``): only one that holds exactly has a certificate."""
    if not result.holds:
        raise ValueError(f"the {result.form} identity does not hold exactly: no certificate")
    problem = {"variables": list(result.variables), "parameters": list(result.parameters),
               "equations": list(result.equations)}
    names = {"equals": "exact expansion", "zero": "exact expansion",
             "membership": "ideal membership with explicit multipliers", "nonzero": "exact evaluation"}
    method = {"name": names[result.form], "arithmetic": "python-flint fmpq_mpoly (producer), Fraction (checker)"}
    return _document("identity", claim, verdict, problem, method, copy.deepcopy(result.data), prov)


def rank_certificate(result: RankResult, claim: dict | None, verdict: str, prov: dict) -> dict:
    """rank(matrix) = r exactly: a non-zero r x r minor and n - r independent kernel vectors.

    With ``claim["claimed_rank"]`` the verdict must be PROVED iff the claimed rank is the proven one.
    """
    if claim and "claimed_rank" in claim and (claim["claimed_rank"] == result.rank) != (verdict == "PROVED"):
        raise ValueError(f"verdict {verdict} does not follow: claimed rank {claim['claimed_rank']}, "
                         f"proven {result.rank}")
    data = {"matrix": _matrix(result.matrix), "rank": result.rank,
            "witness": {"rows": list(result.rows), "cols": list(result.cols)},
            "kernel": {"basis": _matrix(result.kernel), "cols": list(result.kernel_cols)}}
    method = {"name": "exact rank", "steps": "fmpq_mat rref: pivot minor, kernel basis from the free columns"}
    return _document("rank", claim, verdict, dict(_NO_PROBLEM), method, data, prov)


def connectivity_certificate(result: ConnectivityResult, claim: dict | None, verdict: str, prov: dict) -> dict:
    """A ``separation`` (outer paving) or ``merge`` (inner chain) certificate of ``verify.connectivity``."""
    from .connectivity import CONNECTED, SEPARATED

    common = {"prec": check_prec(result.prec), "domain": _box(result.domain), "parameters": _box(result.parameters),
              "seeds": [_point(s) for s in result.seeds]}
    if result.outcome == SEPARATED:
        tree = [["split", node[1], _q(node[2])] if node[0] == "split" else list(node) for node in result.tree]
        method = {"name": "outer paving", "steps": "float screening, Arb confirmation, bisection"}
        return _document("separation", claim, verdict, result.system, method, dict(common, tree=tree), prov)
    if result.outcome == CONNECTED:
        method = {"name": "inner chain", "steps": "float screening, Arb confirmation, bisection"}
        chain = [_box(b) for b in result.chain]
        return _document("merge", claim, verdict, result.system, method, dict(common, chain=chain), prov)
    raise ValueError(f"an {result.outcome} connectivity search has no certificate ({result.reason})")


def composite_certificate(parts: Sequence[dict], claim: dict | None, verdict: str, prov: dict) -> dict:
    """The conjunction of sealed certificates (see ``verify.composite.combine``, which checks them)."""
    for k, part in enumerate(parts):
        if not isinstance(part, dict) or part.get("sha256") != seal_digest(part):
            raise ValueError(f"parts[{k}] is not a sealed certificate")
    data = {"parts": copy.deepcopy(list(parts)), "combine": "all"}
    return _document("composite", claim, verdict, dict(_NO_PROBLEM), {"name": "conjunction"}, data, prov)


def partial_certificate(parts: Sequence[dict], claim: dict, reason: str, prov: dict,
                        problem: PolySystem | dict | None = None) -> dict:
    """Kind ``partial``, verdict UNDECIDED: what was established for a claim that is not decided (``parts``:
    full certificates, sealed here), with the producer's reason. ``problem``: the system the parts are about
    (with a design, the design's model: the checker requires every part's problem to be this one)."""
    from kinecert.certificates.canonical import seal

    if not parts:
        raise ValueError("a partial certificate needs at least one part")
    sealed = [seal(copy.deepcopy(p)) for p in parts]
    problem = problem if problem is not None else sealed[0]["problem"]
    return _document("partial", claim, "UNDECIDED", problem, {"name": "partial"},
                     {"parts": sealed, "reason": reason}, prov)

