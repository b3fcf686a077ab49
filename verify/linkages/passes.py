"""Which precision points the motion of a PROVED exact straight-line certificate passes, exactly.

A straight-line certificate (kind ``tower-norm``, verdict PROVED, exact claim: no tolerance) proves that
the tracer lies on the line for every crank angle of the claim's range, along ONE continuous branch of
configurations (its ``data.branch``: a chain of parametric Krawczyk pieces; x(t) is the only root in
piece k's box X_k for t in T_k, and consecutive pieces share it). Let s be the coordinate along the line
(s = b x − a y for the line a x + b y + c = 0). If one piece whose crank interval lies inside the claim's
range has s < s_k over its whole box and another such piece has s > s_k over its whole box, then s(x(t))
is continuous along the branch between them (intermediate value theorem), so some crank angle of the
range puts the tracer at s = s_k on the line — exactly at precision point k, which lies on the line.

Witnesses sharpen this where the pieces' boxes are too wide (near a turning point of the tracer on the
line): at a crank angle θ_w of the range (a float hint, e.g. where a float sweep puts the tracer
farthest along the line), t_w = tan((θ_w − mπ)/2) rounded to a dyadic, inside piece k's T_k, the
Krawczyk test (verify/solve/krawczyk.py) on the segment's own equations at t = t_w certifies a root in an
enclosure inside the piece's box X_k: x(t_w) is the only root there, so the enclosure holds the branch's
configuration at t_w, and its s-interval counts like a piece's.

The certificate is the decider's own (verify/linkages/check.py), taken as it was just written: this
module adds a consequence of its proof, as trusted as the verdict itself, and re-verifying the file is
the independent checker's part (``kinecert recheck``; the caller's record names the certificate).
Every decision here is exact: rational box bounds, and Arb (flint) enclosures of θ = mπ + 2 atan(t)
compared with the claim's rational range. Anything not of this shape (another kind, not PROVED, a
tolerance, a tracer that is not a joint of the branch) gives None: nothing is concluded.
"""

from __future__ import annotations

from fractions import Fraction


def _q(text) -> Fraction:
    return Fraction(str(text))


def _theta_inside(half_turns: int, ta: Fraction, tb: Fraction, lo: Fraction, hi: Fraction) -> bool:
    """Whether θ = mπ + 2 atan(t) for every t in [ta, tb] lies in [lo, hi] (rigorous: Arb at 128 bits)."""
    from flint import arb, ctx, fmpq

    old = ctx.prec
    ctx.prec = 128
    try:
        def theta(t: Fraction):
            return half_turns * arb.pi() + 2 * arb(fmpq(t.numerator, t.denominator)).atan()

        def ball(q: Fraction):
            return arb(fmpq(q.numerator, q.denominator))

        return bool(theta(ta) >= ball(lo)) and bool(theta(tb) <= ball(hi))
    finally:
        ctx.prec = old


def _half_angle_tangent(theta: Fraction, half_turns: int) -> Fraction:
    """t = tan((θ − mπ)/2) to about 2^-60, a dyadic (Arb's midpoint: the same bits on every machine; any t
    of a piece's T serves, so its accuracy only steers where the witness is tried)."""
    from flint import arb, ctx, fmpq

    old = ctx.prec
    ctx.prec = 128
    try:
        t = ((arb(fmpq(theta.numerator, theta.denominator)) - half_turns * arb.pi()) / 2).tan().mid()
        man, exp = t.man_exp()
        return Fraction(int(man)) * Fraction(2) ** int(exp) if int(exp) >= 0 else \
            Fraction(int(man), 2 ** -int(exp))
    finally:
        ctx.prec = old


def _witness(seg: dict, piece: dict, t: Fraction, ix: int, iy: int) -> tuple[tuple, tuple] | None:
    """The certified (x, y) intervals of the tracer on the branch at parameter ``t`` of ``piece`` (whose
    T holds t), or None when the Krawczyk enclosure at t is not certified inside the piece's box."""
    from flint import fmpq

    from kinecert.verify.arith.polynomial import PolySystem
    from kinecert.verify.solve.krawczyk import certify_root

    prob = seg["problem"]
    (param,) = prob["parameters"]
    system = PolySystem.from_strings(prob["equations"], prob["variables"], prob["parameters"])
    system = system.with_parameters_fixed({param: fmpq(t.numerator, t.denominator)})
    root = certify_root(system, [float(_q(v)) for v in piece["point"]])
    if not root.certified:
        return None
    lo = [Fraction(int(v.p), int(v.q)) for v in root.enclosure.lo]
    hi = [Fraction(int(v.p), int(v.q)) for v in root.enclosure.hi]
    box = [(_q(u), _q(v)) for u, v in piece["box"]]
    if not all(bl <= l and h <= bh for l, h, (bl, bh) in zip(lo, hi, box)):
        return None
    return (lo[ix], hi[ix]), (lo[iy], hi[iy])


def points_passed(doc: dict, points, witnesses=()) -> list[int] | None:
    """The precision points (indices into ``points``, exact rationals on the claim's line) that the
    certified motion of the decider's certificate ``doc`` provably passes, or None when the certificate
    does not support the argument above (not PROVED, a tolerance, a tracer that is not a joint of the
    branch). ``witnesses``: float crank angles (hints) where a certified configuration is tried too."""
    if doc.get("kind") != "tower-norm" or doc.get("verdict") != "PROVED":
        return None
    claim = doc.get("claim") or {}
    if claim.get("tolerance") is not None or claim.get("unit") != "rad" or not claim.get("line"):
        return None
    a, b, c = (_q(v) for v in claim["line"])
    lo, hi = (_q(v) for v in claim["range"])
    if any(a * x + b * y + c != 0 for x, y in points):
        return None
    tracer = doc["data"].get("tracer")
    if not (isinstance(tracer, list) and len(tracer) == 3 and tracer[2] == "1"):
        return None
    branch = doc["data"].get("branch") or {}
    segments = branch.get("segments")
    if segments is None:       # a single chart: θ = 2 atan(τ), the certificate's own problem (check/branches.py)
        if "pieces" not in branch:
            return None
        segments = [{"problem": doc["problem"], "branch": branch, "half_turns": 0}]
    below, above = [], []      # per inner piece: the max and the min of s over its box
    for seg in segments:
        names = seg["problem"]["variables"]
        if tracer[0] not in names or tracer[1] not in names:
            return None
        ix, iy = names.index(tracer[0]), names.index(tracer[1])
        for piece in seg["branch"]["pieces"]:
            ta, tb = (_q(v) for v in piece["t"])
            if not _theta_inside(int(seg["half_turns"]), ta, tb, lo, hi):
                continue
            (xl, xh), (yl, yh) = ((_q(u), _q(v)) for u, v in (piece["box"][ix], piece["box"][iy]))
            ends = [b * x - a * y for x in (xl, xh) for y in (yl, yh)]   # s is linear: extremes at corners
            below.append(max(ends))
            above.append(min(ends))
        for theta in witnesses:      # float crank angles (hints): certified configurations on the branch
            m = int(seg["half_turns"])
            tw = _half_angle_tangent(Fraction(theta), m)
            piece = next((pc for pc in seg["branch"]["pieces"] if _q(pc["t"][0]) <= tw <= _q(pc["t"][1])), None)
            if piece is None or not _theta_inside(m, tw, tw, lo, hi):
                continue
            got = _witness(seg, piece, tw, ix, iy)
            if got is None:
                continue
            (xl, xh), (yl, yh) = got
            ends = [b * x - a * y for x in (xl, xh) for y in (yl, yh)]
            below.append(max(ends))
            above.append(min(ends))
    if not below:
        return None
    smin, smax = min(below), max(above)    # some piece has s < sk throughout iff min(max) < sk, etc.
    return [k for k, (x, y) in enumerate(points) if smin < b * x - a * y < smax]
