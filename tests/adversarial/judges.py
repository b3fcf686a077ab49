"""Independent judges of what the checker prints, for accepted mutations whose sentence differs from the
unmutated certificate's (tests/adversarial/test_mutation_campaign.py).

Nothing here uses the checker's reasoning: polynomials are read with the shared parser
(``canonical.parse_polynomial``) and then evaluated exactly with Fractions, or solved with mpmath at 50
digits (``mpmath.polyroots`` for one unknown, Newton from a grid for two); ranks are computed by our own
Gaussian elimination; tan(θ/2) by mpmath. Each judge returns True only when it can show the printed
sentence (and the verdict) true for the mutated document; False makes the campaign fail.

Design certificates (linkages, robots) are judged against the unmutated certificate's verified figures:
the original [lo, hi] brackets the true maximum distance, so a printed upper bound hi' is true when
hi' >= hi, a printed lower bound lo' when lo' <= lo, "within tol'" when tol' >= hi, "farther than tol'"
when tol' < lo, and a claim over a sub-range of a proved range is true.
"""

from __future__ import annotations

import json
import random
import re
from fractions import Fraction

import mpmath

from kinecert.certificates import canonical
from kinecert.certificates.check import check_document

DPS = 50


# ---------------------------------------------------------------- exact polynomials

def poly(text, names) -> dict:
    return canonical.parse_polynomial(text, names)


def evaluate(p: dict, point) -> Fraction:
    total = Fraction(0)
    for exps, coef in p.items():
        term = coef
        for v, e in zip(point, exps):
            if e:
                term *= Fraction(v) ** e
        total += term
    return total


def expr_value(e, names, point) -> Fraction:
    """Exact value of an identity expression (text or ['+'|'-'|'*'|'^', ...]) at ``point``."""
    if isinstance(e, str):
        return evaluate(poly(e, names), point)
    op, args = e[0], e[1:]
    if op == "^":
        return expr_value(args[0], names, point) ** args[1]
    vals = [expr_value(a, names, point) for a in args]
    if op == "-":
        return -vals[0] if len(vals) == 1 else vals[0] - vals[1]
    out = vals[0]
    for v in vals[1:]:
        out = out + v if op == "+" else out * v
    return out


def _random_points(n: int, count: int = 12, seed: int = 7) -> list:
    rng = random.Random(seed)
    return [[Fraction(rng.randint(-97, 97), rng.randint(1, 13)) for _ in range(n)] for _ in range(count)]


def mp(qv) -> mpmath.mpf:
    qv = Fraction(qv)
    return mpmath.mpf(qv.numerator) / qv.denominator


# ---------------------------------------------------------------- real roots (mpmath, 50 digits)

def _univariate(p: dict, k: int, values: dict) -> list:
    """Coefficients (highest first) of p in unknown k, the other names set to ``values`` (exact)."""
    coeffs: dict = {}
    for exps, c in p.items():
        term = c
        for i, e in enumerate(exps):
            if i != k and e:
                term *= Fraction(values[i]) ** e
        coeffs[exps[k]] = coeffs.get(exps[k], Fraction(0)) + term
    deg = max((d for d, c in coeffs.items() if c), default=0)
    return [coeffs.get(d, Fraction(0)) for d in range(deg, -1, -1)]


@mpmath.workdps(DPS)
def real_roots_1d(p: dict, k: int, values: dict) -> list | None:
    """The real roots of a univariate polynomial (None if it vanishes identically)."""
    coeffs = _univariate(p, k, values)
    if all(c == 0 for c in coeffs):
        return None
    while coeffs and coeffs[0] == 0:
        coeffs.pop(0)
    if len(coeffs) <= 1:
        return []
    with mpmath.workdps(DPS):
        roots = mpmath.polyroots([mp(c) for c in reversed(coeffs)], maxsteps=400, extraprec=400, asc=True)
        return [mpmath.re(r) for r in roots if abs(mpmath.im(r)) < mpmath.mpf(10) ** -30]


@mpmath.workdps(DPS)
def roots_in_box(polys: list, nvars: int, box, params: list) -> list | None:
    """The real roots in the closed ``box`` of the square system ``polys`` (unknowns first, then the
    parameters set to ``params``); None when the oracle cannot tell (a root within 1e-30 of the boundary)."""
    eps = mpmath.mpf(10) ** -30
    values = {nvars + i: v for i, v in enumerate(params)}
    if nvars == 1:   # the common real roots of every equation
        found = [r for r in (real_roots_1d(p, 0, values) for p in polys) if r is not None]
        if not found:
            return None
        with mpmath.workdps(DPS):
            pt = {i: mp(v) for i, v in values.items()}
            roots = [r for r in found[0] if all(abs(_mp_eval(p, [r] + [pt[i] for i in sorted(pt)])) < eps
                                                for p in polys)]
        lo, hi = mp(box[0][0]), mp(box[0][1])
        if any(abs(r - lo) < eps or abs(r - hi) < eps for r in roots):
            return None
        return sorted({mpmath.nstr(r, 30): r for r in roots if lo < r < hi}.values())
    if nvars == 2 and len(polys) == 2:
        return _roots_2d(polys, box, values)
    return None


def _mp_eval(p: dict, point) -> mpmath.mpf:
    return sum(mp(c) * mpmath.fprod(v ** e for v, e in zip(point, exps)) for exps, c in p.items())


@mpmath.workdps(DPS)
def _roots_2d(polys, box, values) -> list | None:
    found = {}
    with mpmath.workdps(DPS):
        (xl, xh), (yl, yh) = ((mp(a), mp(b)) for a, b in box)
        wx, wy = xh - xl, yh - yl

        def f(x, y):
            pt = [x, y] + [mp(values[i]) for i in sorted(values)]
            return [sum(mp(c) * mpmath.fprod(v ** e for v, e in zip(pt, exps)) for exps, c in p.items())
                    for p in polys]
        for i in range(5):
            for j in range(5):
                start = (xl - wx / 2 + 2 * wx * i / 4, yl - wy / 2 + 2 * wy * j / 4)
                try:
                    r = mpmath.findroot(f, start, tol=mpmath.mpf(10) ** -40, maxsteps=200)
                except (ZeroDivisionError, ValueError):
                    continue
                x, y = r[0], r[1]
                if max(abs(v) for v in f(x, y)) > mpmath.mpf(10) ** -35:
                    continue
                found[(mpmath.nstr(x, 25), mpmath.nstr(y, 25))] = (x, y)
        eps = mpmath.mpf(10) ** -30
        out = []
        for x, y in found.values():
            if min(abs(x - xl), abs(x - xh), abs(y - yl), abs(y - yh)) < eps:
                return None
            if xl < x < xh and yl < y < yh:
                out.append((x, y))
        return out


def param_samples(box) -> list:
    """Corners and centre of a parameter box (exact)."""
    if not box:
        return [[]]
    pts = [[]]
    for lo, hi in box:
        pts = [p + [v] for p in pts for v in (lo, hi)]
    return pts + [[(lo + hi) / 2 for lo, hi in box]]


def _box(value) -> list:
    return [(Fraction(canonical.parse_rational(a)), Fraction(canonical.parse_rational(b))) for a, b in value]


def _equations(doc) -> list:
    names = doc["problem"]["variables"] + doc["problem"]["parameters"]
    return [poly(e, names) for e in doc["problem"]["equations"]], len(doc["problem"]["variables"])


# ---------------------------------------------------------------- generic kinds

def _count_everywhere(doc, box, params_box, want) -> bool:
    polys, n = _equations(doc)
    for params in param_samples(params_box):
        roots = roots_in_box(polys, n, box, params)
        if roots is None or len(roots) != want:
            return False
    return True


def judge_krawczyk(doc, report) -> bool:
    return _count_everywhere(doc, _box(doc["data"]["box"]), _box(doc["data"]["parameters"]), 1)


def judge_exclusion(doc, report) -> bool:
    return _count_everywhere(doc, _box(doc["data"]["box"]), _box(doc["data"]["parameters"]), 0)


def judge_paving(doc, report) -> bool:
    m = re.search(r"has exactly (\d+) root\(s\)", report.established or "")
    return m is not None and int(m.group(1)) == doc["claim"].get("count") and _count_everywhere(
        doc, _box(doc["data"]["domain"]), _box(doc["data"]["parameters"]), int(m.group(1)))


def judge_branch(doc, report) -> bool:
    """For t at both ends and the middle of every piece: exactly one root in the piece's box; the pieces
    tile data.range (the sentence's "one branch over the whole range")."""
    data = doc["data"]
    polys, n = _equations(doc)
    params = doc["problem"]["parameters"]
    t0, t1 = (canonical.parse_rational(v) for v in data["range"])
    pieces = data["pieces"]
    ts = [tuple(canonical.parse_rational(v) for v in p["t"]) for p in pieces]
    if ts[0][0] != t0 or ts[-1][1] != t1 or any(a[1] != b[0] for a, b in zip(ts, ts[1:])):
        return False
    fixed = {p: canonical.parse_rational(v) for p, v in data["parameter_values"].items()}
    for piece, (a, b) in zip(pieces, ts):
        for t in (a, (a + b) / 2, b, a + (b - a) / 7):
            values = [t if p == data["parameter"] else fixed[p] for p in params]
            roots = roots_in_box(polys, n, _box(piece["box"]), values)
            if roots is None or len(roots) != 1:
                return False
    return True


@mpmath.workdps(DPS)
def judge_range_bound(doc, report) -> bool:
    data = doc["data"]
    names = doc["problem"]["variables"]
    if len(names) != 1:
        return False
    p = poly(data["polynomial"], names)
    (lo_box, hi_box), = _box(data["box"])
    lo, hi = (canonical.parse_rational(v) for v in data["bound"])
    deriv = {(e[0] - 1,): c * e[0] for e, c in p.items() if e[0]}
    candidates = [mp(lo_box), mp(hi_box)]
    with mpmath.workdps(DPS):
        if deriv:
            roots = real_roots_1d(deriv, 0, {}) or []
            candidates += [r for r in roots if mp(lo_box) <= r <= mp(hi_box)]
        values = [sum(mp(c) * x ** e[0] for e, c in p.items()) for x in candidates]
        best = max(values) if data["sense"] == "max" else min(values)
        margin = mpmath.mpf(10) ** -40
        return mp(lo) - margin <= best <= mp(hi) + margin and f"lies in [{canonical.rational_text(lo)}, " \
            f"{canonical.rational_text(hi)}]" in (report.established or "")


def judge_identity(doc, report) -> bool:
    data = doc["data"]
    names = doc["problem"]["variables"] + doc["problem"]["parameters"]
    pts = _random_points(len(names))
    if "equals" in data:
        return all(expr_value(data["polynomial"], names, pt) == expr_value(data["equals"], names, pt) for pt in pts)
    if "zero" in data:
        return all(expr_value(z, names, pt) == 0 for z in data["zero"] for pt in pts)
    if "target" in data:
        relations = data.get("relations", doc["problem"]["equations"])
        mult = data["multipliers"]
        if len(mult) != len(relations):
            return False
        return all(expr_value(data["target"], names, pt)
                   == sum(expr_value(m, names, pt) * expr_value(r, names, pt) for m, r in zip(mult, relations))
                   for pt in pts)
    if "nonzero" in data:
        point = [canonical.parse_rational(v) for v in data["point"]]
        value = expr_value(data["nonzero"], names, point)
        return value != 0 and (report.established or "").endswith(f"is {canonical.rational_text(value)}")
    return False


def exact_rank(matrix) -> int:
    rows = [[Fraction(canonical.parse_rational(v)) for v in row] for row in matrix]
    rank, col = 0, 0
    ncols = len(rows[0]) if rows else 0
    while rank < len(rows) and col < ncols:
        pivot = next((i for i in range(rank, len(rows)) if rows[i][col] != 0), None)
        if pivot is None:
            col += 1
            continue
        rows[rank], rows[pivot] = rows[pivot], rows[rank]
        for i in range(len(rows)):
            if i != rank and rows[i][col] != 0:
                f = rows[i][col] / rows[rank][col]
                rows[i] = [a - f * b for a, b in zip(rows[i], rows[rank])]
        rank += 1
        col += 1
    return rank


def judge_rank(doc, report) -> bool:
    matrix = doc["data"]["matrix"]
    m = re.fullmatch(r"data\.matrix \((\d+) x (\d+)\) has rank exactly (\d+) \(kernel dimension (\d+)\)"
                     r"(?:: the claimed rank (\d+) is (PROVED|REFUTED))?", report.established or "")
    if m is None:
        return False
    rows, cols, r, k, claimed, verdict = m.groups()
    true_rank = exact_rank(matrix)
    ok = (int(rows), int(cols)) == (len(matrix), len(matrix[0])) and int(r) == true_rank
    ok = ok and int(k) == len(matrix[0]) - true_rank
    if claimed is not None:
        ok = ok and verdict == ("PROVED" if int(claimed) == true_rank else "REFUTED") == doc["verdict"]
    return ok


def _affine_in_params(p: dict, n: int) -> bool:
    """Parameters appear only in terms without unknowns, and to the first power."""
    return all(sum(e[n:]) <= 1 and (sum(e[n:]) == 0 or sum(e[:n]) == 0) for e in p)


def judge_merge(doc, report) -> bool:
    """S = {x in D : g_j <= 0} with every g_j a convex quadratic in (x, y) (constant PSD Hessian) whose
    parameters enter affinely in the constant term: S is convex for every p, so two seeds in S (checked
    exactly at every corner of the parameter box, enough for affine dependence) lie in one component."""
    polys, n = _equations(doc)
    if n != 2:
        return False
    dom = _box(doc["data"]["domain"])
    seeds = [[canonical.parse_rational(v) for v in s] for s in doc["data"]["seeds"]]
    for p in polys:
        if not _affine_in_params(p, n) or any(sum(e[:n]) > 2 for e in p):
            return False
        a = p.get((2, 0) + (0,) * (len(next(iter(p))) - 2), Fraction(0))
        c = p.get((0, 2) + (0,) * (len(next(iter(p))) - 2), Fraction(0))
        b = p.get((1, 1) + (0,) * (len(next(iter(p))) - 2), Fraction(0))
        if not (a >= 0 and c >= 0 and 4 * a * c - b * b >= 0):
            return False
    for seed in seeds:
        if not all(lo <= v <= hi for v, (lo, hi) in zip(seed, dom)):
            return False
        for params in param_samples(_box(doc["data"]["parameters"])):
            if any(evaluate(p, seed + params) > 0 for p in polys):
                return False
    return True


@mpmath.workdps(DPS)
def judge_separation(doc, report) -> bool:
    """Every g_j depends on x (unknown 0) and the parameters only: S = I(p) x [y range] with I(p) the
    x in [x_lo, x_hi] where every g_j <= 0; the seeds are in S and in different intervals of I(p), for
    the corners and centre of the parameter box (the intervals' ends are the real roots of the g_j)."""
    polys, n = _equations(doc)
    dom = _box(doc["data"]["domain"])
    seeds = [[canonical.parse_rational(v) for v in s] for s in doc["data"]["seeds"]]
    if any(any(e[1:n]) for p in polys for e in p):
        return False
    for seed in seeds:
        if not all(lo <= v <= hi for v, (lo, hi) in zip(seed, dom)):
            return False
    for params in param_samples(_box(doc["data"]["parameters"])):
        values = {n + i: v for i, v in enumerate(params)}
        cuts = []
        for p in polys:
            roots = real_roots_1d(p, 0, values)
            if roots is None:
                return False
            cuts += roots
        xs = sorted(seed[0] for seed in seeds)
        if any(evaluate(p, seed + params) > 0 for seed in seeds for p in polys):
            return False
        # between the seeds some x has g_j > 0 for some j: a gap of S separating them
        with mpmath.workdps(DPS):
            between = sorted([mp(xs[0]), mp(xs[1])] + [r for r in cuts if mp(xs[0]) < r < mp(xs[1])])
            gap = False
            for a, b in zip(between, between[1:]):
                mid = (a + b) / 2
                pt = [mid] + [mp(v) for v in seed[1:]] + [mp(v) for v in params]
                for p in polys:
                    val = sum(mp(c) * mpmath.fprod(v ** e for v, e in zip(pt, exps)) for exps, c in p.items())
                    if val > 0:
                        gap = True
            if not gap:
                return False
    return True


def judge_composite(doc, report, originals=None) -> bool:
    """Every part is valid by itself and its own sentence is judged true (identical to an original part's
    sentence for an identical part, else by the part kind's judge); the printed conjunction lists them."""
    for part in doc["data"]["parts"]:
        rep = check_document(part)
        if not rep.valid:
            return False
        if originals is not None and any(part == o for o in originals):
            continue
        if not judge_generic(part, rep):
            return False
    return True


GENERIC = {"krawczyk": judge_krawczyk, "exclusion": judge_exclusion, "paving": judge_paving,
           "branch": judge_branch, "range-bound": judge_range_bound, "identity": judge_identity,
           "rank": judge_rank, "merge": judge_merge, "separation": judge_separation}


def judge_generic(doc, report) -> bool:
    kind = doc.get("kind")
    if kind == "composite":
        return judge_composite(doc, report)
    judge = GENERIC.get(kind)
    expected_claim = {"krawczyk": "unique-root", "exclusion": "no-root", "paving": "root-count",
                      "branch": "branch", "range-bound": "range-bound", "identity": "identity",
                      "rank": "rank", "merge": "merged", "separation": "separated"}.get(kind)
    if judge is None or doc["claim"].get("kind") != expected_claim:
        return False
    if kind not in ("rank",) and doc["verdict"] != "PROVED":
        return False
    return judge(doc, report)


def judge(original, original_report, mutated, report) -> bool:
    """The campaign's judge: generic kinds by the independent oracles above, design kinds by figures."""
    if original.get("design") is not None or mutated.get("design") is not None:
        return judge_design(original, original_report, mutated, report)
    if mutated.get("kind") == "composite":
        return judge_composite(mutated, report, originals=original["data"]["parts"])
    return judge_generic(mutated, report)


# ---------------------------------------------------------------- design certificates

_NAME = re.compile(r'"(?:[^"\\]|\\.)*"')
_JOINTS = re.compile(r" \((?:[A-Za-z_][A-Za-z0-9_]* ~ \([^)]*\)(?:, )?)+(?:, \.\.\.)?\)")
_NUM = r"-?[0-9][0-9./e+\-]*"


def _normalise(sentence: str) -> str:
    s = _NAME.sub('"NAME"', sentence)
    s = _JOINTS.sub("", s)
    s = re.sub(rf"(<=|>=) ~?{_NUM}", r"\1 N", s)
    s = re.sub(rf"within {_NUM} of", "within TOL of", s)
    s = re.sub(rf"farther than {_NUM} from", "farther than TOL from", s)
    s = re.sub(rf"θ in \[{_NUM}, {_NUM}\] rad", "θ in RANGE rad", s)
    s = re.sub(rf"θ in \[{_NUM}, {_NUM}\] deg", "θ in RANGE deg", s)
    s = re.sub(rf"at θ = {_NUM} (rad|deg) in data\.branch\.pieces\[\d+\]\.box", r"at θ = START \1 in BOX", s)
    return s


def _same_up_to_factor(a: list, b: list, names) -> bool:
    def norm(text):
        p = poly(text, names)
        lead = p[max(p)] if p else 1
        return tuple(sorted((e, c / lead) for e, c in p.items()))
    return sorted(map(norm, a)) == sorted(map(norm, b))


def _angle(text: str):
    """An angle text of a certificate in its unit: a rational, or (radians) "pi", "-pi", "q*pi"."""
    with mpmath.workdps(DPS):
        if text.endswith("pi"):
            q = text[:-2].rstrip("*")
            q = {"": "1", "-": "-1"}.get(q, q)
            return mp(canonical.parse_rational(q)) * mpmath.pi
        return mp(canonical.parse_rational(text))


def _tau(theta, unit: str):
    with mpmath.workdps(DPS):
        t = theta if isinstance(theta, mpmath.mpf) else mp(theta)
        t = t if unit == "rad" else t * mpmath.pi / 180
        return mpmath.tan(t / 2)


def _number(text, radicals) -> tuple:
    return tuple(sorted(poly(text, radicals).items()))


def _line_key(abc, radicals) -> tuple:
    """A slide's line a x + b y + c = 0 up to a non-zero factor (rational coefficients), else as written."""
    if all(map(_is_rational, abc)):
        a, b, c = (canonical.parse_rational(v) for v in abc)
        lead = a if a else b
        return ("line", a / lead, b / lead, c / lead)
    return ("text", tuple(_number(v, radicals) for v in abc))


def _is_rational(v) -> bool:
    try:
        canonical.parse_rational(v, canonical=True)
        return True
    except (ValueError, TypeError):
        return False


def design_key(design: dict):
    """What the design IS, independently of how it is written: its label, the order of its lists (the
    checker's rebuild refuses an attached point listed before a point it hangs on), a slide line's scale
    and the driver's range (of which only the start, design.driver.range[0], enters a sentence) do not
    matter. None if unreadable."""
    try:
        rad = list(design.get("radicals", {}))
        num = lambda v: _number(v, rad)  # noqa: E731
        if design["format"] == "kinecert.robot/1":
            # a leg's number fields by value; a 3-RRR's crank (a table) as written
            field = lambda v: num(v) if isinstance(v, str) else json.dumps(v, sort_keys=True)  # noqa: E731
            return ("robot", design["architecture"], tuple(sorted(design["radicals"].items())),
                    tuple((tuple(map(num, p)), tuple(map(num, leg["base"])),
                           tuple(sorted((k, field(v)) for k, v in leg.items() if k != "base")))
                          for p, leg in zip(design["platform"], design["legs"])),
                    json.dumps(design["workspace"], sort_keys=True), design["unit"], design["scale"],
                    design.get("formulation", "expanded"))
        drv = design["driver"]
        return ("linkage", tuple(sorted(design["radicals"].items())),
                tuple(sorted((j, tuple(map(num, xy))) for j, xy in design["fixed"].items())),
                frozenset(design["free"]), len(design["free"]),
                frozenset((frozenset(b[:2]), num(b[2])) for b in design["bars"]), len(design["bars"]),
                frozenset((e[0], e[1], e[2], num(e[3]), num(e[4])) for e in design["attached"]),
                len(design["attached"]),
                frozenset((sl[0], _line_key(sl[1:], rad)) for sl in design["slides"]), len(design["slides"]),
                (drv["pivot"], drv["point"], num(drv["length"]), drv["unit"]))
    except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError, AttributeError):
        return None


def _start(design):
    return design["driver"]["range"][0] if "driver" in design else None


@mpmath.workdps(DPS)
def judge_design(original, original_report, mutated, report) -> bool:
    od, md = original.get("design"), mutated.get("design")
    if od is None or md is None or design_key(od) is None or design_key(od) != design_key(md):
        return False   # another linkage or robot: not judged here
    if mutated["kind"] != original["kind"] or mutated["verdict"] != original["verdict"]:
        return False
    if _start(od) != _start(md):
        # the sentence names the branch "through the assembly at θ = start'": the same (unchanged, verified)
        # branch passes through it when tan(start'/2) lies inside the branch's τ range
        key = "branch" if "branch" in original["data"] else "start"   # (family-instance: its start branch)
        if key not in original["data"] or mutated["data"][key] != original["data"][key] \
                or "segments" in original["data"][key]:
            return False   # (a chain of chart segments: a changed start is not judged)
        t0, t1 = (mp(canonical.parse_rational(v)) for v in original["data"][key]["range"])
        unit = md["driver"]["unit"]
        if not t0 < _tau(_angle(_start(md)), unit) < t1:
            return False
    op, mpb = original["problem"], mutated["problem"]
    if op != mpb and not (op["variables"] == mpb["variables"] and op["parameters"] == mpb["parameters"]
                          and _same_up_to_factor(op["equations"], mpb["equations"],
                                                 op["variables"] + op["parameters"])):
        return False
    if original["kind"] == "partial":
        # UNDECIDED: "nothing is decided about <the claim as written>; what was established: <facts about the
        # problem and its branch>" -- true, whatever the claim says, when the established facts are the original's
        # (each fact "[k] ..." one of the original's: a part listed twice states nothing new)
        mark = "; what was established: "
        got, was = report.established or "", original_report.established or ""
        if mark not in got or mark not in was:
            return False
        # (the producer's reason, quoted at the end as "not verified", asserts nothing)
        facts = lambda text: re.split(r"(?:^|; )\[\d+\] ", re.sub(  # noqa: E731
            r" \(the producer's reason, not verified: .*\)$", "", text.split(mark, 1)[1]))[1:]
        return bool(facts(got)) and set(facts(got)) <= set(facts(was))
    oc, mc = original["claim"], mutated["claim"]
    if set(oc) != set(mc) or any(oc[k] != mc[k] for k in oc if k not in ("range", "tolerance")):
        return False
    kind, verdict = original["kind"], original["verdict"]
    if kind == "paving":   # forward kinematics: nothing but the label may change the sentence
        return _normalise(report.established) == _normalise(original_report.established)
    o_range = [_angle(v) for v in oc["range"]]
    m_range = [_angle(v) for v in mc["range"]]
    if "segments" in original["data"].get("branch", {}) and m_range != o_range:
        return False   # a chain of chart segments: only the unchanged range is judged
    if kind in ("tower-norm", "family-instance"):   # an exact line over the whole branch: any covered sub-range
        if not (o_range[0] <= m_range[0] < m_range[1] <= o_range[1]):
            return False
        return _normalise(report.established) == _normalise(original_report.established)
    # branch-max: the original [lo, hi] brackets the true maximum over the original claim range
    lo, hi = (None if v is None else canonical.parse_rational(v) for v in original["data"]["bound"])
    mlo, mhi = (None if v is None else canonical.parse_rational(v) for v in mutated["data"]["bound"])
    tol = canonical.parse_rational(mc["tolerance"]) if mc["tolerance"] is not None else Fraction(0)
    if mlo is not None and mlo > lo:   # a printed lower bound above the verified one: not shown
        return False
    if verdict == "PROVED":   # within tol' over a sub-range: true when tol' and hi' are >= the verified hi
        if not (o_range[0] <= m_range[0] < m_range[1] <= o_range[1]):
            return False
        if hi is None or tol < hi or mhi is None or mhi < hi:
            return False
    else:   # REFUTED: the (unchanged) witness, distance >= lo, lies inside the claim's range
        if mutated["data"]["witnesses"] != original["data"]["witnesses"] or not tol < lo:
            return False
        if mhi is not None and (hi is None or mhi < hi):
            return False
        if "segments" not in original["data"]["branch"]:   # (a chain: the range is the original's, above)
            ta, tb = _tau(m_range[0], mc["unit"]), _tau(m_range[1], mc["unit"])
            with mpmath.workdps(DPS):
                if not all(ta < mp(canonical.parse_rational(w["t"])) < tb for w in mutated["data"]["witnesses"]):
                    return False
    stated = report.established
    if f"θ in [{mc['range'][0]}, {mc['range'][1]}] {mc['unit']}" not in stated:
        return False
    if verdict == "PROVED" and mc["tolerance"] is not None and f"within {mc['tolerance']} of" not in stated:
        return False
    return _normalise(stated) == _normalise(original_report.established)
