"""Kind branch-max: bounds of a tracer's maximum distance to a line along a branch."""

from __future__ import annotations

from contextlib import contextmanager
from fractions import Fraction

from kinecert.certificates import canonical

from .primitives import _System, _add, _box_inside, _derivative, _excludes_zero, _lower, _magnitude, _upper
from .branches import Segment
from .reading import _Invalid, _int, _list, _object, _show
from .sentences import _approx, _bound_text, _line_text


def _quadratic_max(a, b_left, b_right, c, left, right) -> Fraction:
    """max over τ in [left, right] (left <= 0 <= right) of a + b τ + c τ² with b = b_left for τ <= 0 and
    b_right for τ >= 0, exactly: the ends, τ = 0 and the vertex -b/(2c) when c < 0 and it lies inside."""
    best = Fraction(0)
    for b, lo, hi in ((b_left, left, Fraction(0)), (b_right, Fraction(0), right)):
        for tau in (lo, hi):
            best = max(best, b * tau + c * tau * tau)
        if c < 0 and lo < -b / (2 * c) < hi:
            best = max(best, -b * b / (4 * c))
    return a + best


def _taylor_range(qc, qpc, qpp, left, right) -> tuple:
    """[lo, hi] holding q(c + τ) for τ in [left, right] when q(c) ∈ A, q'(c) ∈ B and q'' ∈ C on the range
    (exact ends; Taylor with Lagrange's remainder, q(c + τ) = q(c) + q'(c) τ + q''(ξ) τ²/2): q <= A_hi +
    max_τ (B τ + C_hi τ²/2) with B's upper end for τ >= 0 and its lower end for τ <= 0, and -q likewise."""
    (a0, a1), (b0, b1), (c0, c1) = qc, qpc, qpp
    return -_quadratic_max(-a0, -b1, -b0, -c0 / 2, left, right), _quadratic_max(a1, b0, b1, c1 / 2, left, right)


class _View:
    """What kind branch-max reads differently for one chart and for a chain of chart segments: the segments
    (one for a chart), the range's first and last positions (segment, t), ``at`` (a point's values: the
    unknowns, then the parameters), the t name index ``ti``, the tracer, the linkage setting (None without a
    design), ``chart(seg)`` (that segment's system, equations, tracer and compiled forms, cached), and the
    range tests (``outside`` text, ``covered``, ``inside``)."""

    def __init__(self, chained: bool, segments, first, last, ti: int, tracer):
        self.chained, self.segments, self.first, self.last, self.ti, self.tracer = \
            chained, segments, first, last, ti, tracer
        self.charts: dict = {}
        self.count = None      # "a chain of k chart segments" (chains only)
        self.t_name = None     # the parameter (one chart only)
        self.setting = self.at = self.chart = self.outside = self.covered = self.inside = None


class BranchMaxKind:
    """Methods of the document checker (document._Check) for kind branch-max."""

    def _not_collinear(self, rows) -> None:
        """Three tracer points given as enclosures of homogeneous (X, Y, W), each with its path: every W
        excludes 0 and det[X_i, Y_i, W_i] excludes 0 (the three points are not on one line)."""
        for row, path in rows:
            if not _excludes_zero(row[2]):
                self.fail(path, f"the tracer's W does not exclude 0: {self.arith.fmt(row[2])}")
        (a, b, c), (d, e, f), (g, h, i) = (row for row, _ in rows)
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
        if not _excludes_zero(det):
            self.fail("data.witnesses", f"the tracer determinant does not exclude 0: {self.arith.fmt(det)}")

    def _kind_branch_max(self, data) -> None:
        data = _object(data, "data", ("prec", "branch", "range", "tracer", "line", "bound", "pieces", "witnesses"))
        chained = isinstance(data["branch"], dict) and "segments" in data["branch"]
        self._branch_max(data, self._chain_view(data) if chained else self._chart_view(data))

    def _chart_view(self, data) -> "_View":
        """One chart (kind branch data over the parameter t_name, the others fixed): a chain of one segment,
        positions (0, t); without a design (setting None) the bound is about the system's branch."""
        t_name, _, pieces = self._branch(data["branch"], "data.branch")
        arith = self._start(data)
        r0, r1 = self.read.point(data["range"], "data.range", 2)
        if not (pieces[0][0][0] <= r0 < r1 <= pieces[-1][0][1]):
            raise _Invalid("data.range", f"expected t0 <= lo < hi <= t1 of data.branch, got [{_show(r0)}, {_show(r1)}]")
        values = data["branch"]["parameter_values"]
        fixed = {p: arith.num(self.read.rational(values[p], f"data.branch.parameter_values.{p}"))
                 for p in self.parameters if p != t_name}
        view = _View(False, [Segment(0, None, t_name, self.equations, self.names, pieces, *self.branch_range)],
                     (0, r0), (0, r1), self.n + self.parameters.index(t_name), self._tracer(data))
        view.t_name = t_name
        view.at = lambda xs, t: xs + [t if p == t_name else fixed[p] for p in self.parameters]
        view.setting = setting = self._straight_line_setting(pieces, view.tracer)
        view.chart = lambda seg: view.charts.setdefault("chart", {"system": self.system, "tracer": view.tracer,
                                                                   "equations": self.equations})
        view.outside = lambda s, t: f"{_show(t)} is not in data.range"
        view.covered = lambda: r0 <= setting["tau"][0][0] and r1 >= setting["tau"][1][1]
        view.inside = lambda positions: self._witnesses_inside(setting, [t for _, t in positions])
        return view

    def _chain_view(self, data) -> "_View":
        """A chain of chart segments (check/branches.py): positions are (segment, t); leaves and witnesses name
        their segment, and each segment's chart has its own system and tracer (the τ chart's is data.tracer,
        checked against the design; the σ chart's is the checker's rebuild)."""
        segments = self._chain(data["branch"], "data.branch")
        arith = self._start(data)
        tracer = self._tracer(data)
        setting = self._straight_line_setting(None, tracer, segments)
        first = self._chain_position(_list(data["range"], "data.range", 2)[0], "data.range[0]", segments)
        last = self._chain_position(data["range"][1], "data.range[1]", segments)
        if not first < last:
            raise _Invalid("data.range", "expected a first position before the last one")
        view = _View(True, segments, first, last, self.n, tracer)
        view.setting = setting
        view.at = lambda xs, t: xs + [t]
        view.count = f"a chain of {len(segments)} chart segment{'s' if len(segments) != 1 else ''}"

        def chart(seg) -> dict:
            if seg.param not in view.charts:
                if seg.param == "tau":
                    view.charts["tau"] = {"system": self.system, "tracer": tracer, "equations": self.equations}
                else:
                    sm = self.sigma_model
                    Xs, Ys, k = sm.points[setting["tracer"]]
                    view.charts["sigma"] = {"system": _System(seg.equations, self.n, arith, 1),
                                            "equations": seg.equations, "tracer": (Xs, Ys, sm.polys.power(sm.w, k))}
            return view.charts[seg.param]
        view.chart = chart
        view.outside = lambda s, t: f"{_show(t)} (segment {s}) is not in data.range"
        view.covered = lambda: self._covers(segments, first, last, setting)
        view.inside = lambda positions: self._positions_inside(segments, setting, positions)
        return view

    def _tracer(self, data) -> tuple:
        return tuple(self.read.polynomial(v, f"data.tracer[{i}]", self.names)
                     for i, v in enumerate(_list(data["tracer"], "data.tracer", 3)))

    def _segment_of(self, view, obj, path):
        """The segment an object (witness, leaf) names: its ``segment`` in a chain, the one chart otherwise."""
        if not view.chained:
            return view.segments[0]
        return view.segments[_int(obj["segment"], f"{path}.segment", 0, len(view.segments) - 1)]

    def _branch_max(self, data, view) -> None:
        """Kind branch-max over ``view`` (_View: one chart or a chain of chart segments)."""
        arith, n, at, setting = self.arith, self.n, view.at, view.setting
        extra = ("segment",) if view.chained else ()
        witnesses, positions = [], []
        for j, w in enumerate(self.read.count(data["witnesses"], "data.witnesses", "witnesses")):
            path = f"data.witnesses[{j}]"
            w = _object(w, path, extra + ("t", "piece", "box", "point", "preconditioner"))
            seg = self._segment_of(view, w, path)
            k = _int(w["piece"], f"{path}.piece", 0, len(seg.pieces) - 1)
            t = self.read.rational(w["t"], f"{path}.t")
            box = self.read.box(w["box"], f"{path}.box", n)
            if not view.first <= (seg.index, t) <= view.last:
                self.fail(f"{path}.t", view.outside(seg.index, t))
            with self._system_of(view.chart(seg)["system"]):
                self._on_branch(path, seg.pieces[k], (t, t), box, w["point"], w["preconditioner"], at)
            witnesses.append((at(arith.intervals(box), arith.num(t)), path, seg))
            positions.append((seg.index, t))
        count = f" ({view.count})" if view.count else ""
        if data["line"] is None:   # three configurations whose tracer points are not collinear
            if data["bound"] is not None or _list(data["pieces"], "data.pieces"):
                raise _Invalid("data", "without a line, bound is null and pieces is empty")
            if len(witnesses) != 3:
                raise _Invalid("data.witnesses", f"without a line, expected 3 witnesses, got {len(witnesses)}")
            self._not_collinear([([arith.enclose(arith.compile(p), vals, {}) for p in view.chart(seg)["tracer"]], path)
                                 for vals, path, seg in witnesses])   # homogeneous points (X, Y, W) of their charts
            if setting is None:
                self.conclude({"kind": "not-collinear"}, {"PROVED"},
                              "the tracer points (X/W, Y/W) of data.tracer at three configurations of the branch "
                              f"(data.witnesses) are not collinear: over {view.t_name} in data.range it moves on no "
                              "straight line")
                return
            inside = view.inside(positions)
            claim = dict(setting["claim"], line=None, tolerance=None)
            self.conclude(claim, {"REFUTED"} if inside else set(),
                          f"the tracer {setting['tracer']} of the linkage {setting['name']} is on no straight line "
                          f"over θ in {setting['range_text']}: three certified positions in that range, on the "
                          f"branch {setting['through']}{count}, are not collinear (the claim is REFUTED)")
            return
        a, b, c = self.read.point(data["line"], "data.line", 3)
        if a == 0 and b == 0:
            raise _Invalid("data.line", "a and b cannot both be 0")
        n2 = a * a + b * b
        lo, hi = _list(data["bound"], "data.bound", 2)
        lo = self.read.rational(lo, "data.bound[0]")
        hi = None if hi is None else self.read.rational(hi, "data.bound[1]")
        if lo < 0 or (hi is not None and hi < lo):
            raise _Invalid("data.bound", f"needs 0 <= lo <= hi, got [{_show(lo)}, {_show(hi)}]")

        def forms(ch) -> dict:   # the distance's numerator N and W of the chart, compiled
            if "N" not in ch:
                TX, TY, TW = ch["tracer"]
                ch["N"] = _add(_add({e: a * v for e, v in TX.items()}, {e: b * v for e, v in TY.items()}),
                               {e: c * v for e, v in TW.items()})
                ch["W"] = TW
                ch["q_terms"] = [arith.compile(ch["N"]), arith.compile(TW)]
            return ch

        def quotient(ch, vals, ar=arith):
            num, den = (ar.enclose(p, vals, {}) for p in forms(ch)["q_terms"])
            return None if not _excludes_zero(den) else num / den, num, den

        if lo > 0:
            def best_of(ar):   # the witnesses' largest certain |q|, in the arithmetic ar
                return max((_magnitude(q)[0] for q, _, _ in (quotient(view.chart(seg), [ar.mine(x) for x in v], ar)
                                                             for v, _, seg in witnesses)
                            if q is not None), default=Fraction(0))
            best = arith.until(best_of, lambda b: b * b >= lo * lo * n2)
            if best * best < lo * lo * n2:
                self.fail("data.bound[0]", f"no witness shows a distance >= {_show(lo)}")
        leaves = self.read.count(data["pieces"], "data.pieces", "pieces")
        if hi is None and leaves:
            raise _Invalid("data.pieces", "without an upper bound, pieces is empty")
        if hi is not None:
            ti = view.ti
            position = view.first
            for j, leaf in enumerate(leaves):
                path = f"data.pieces[{j}]"
                leaf = _object(leaf, path, extra + ("piece", "t", "box", "point", "preconditioner", "centre"))
                seg = self._segment_of(view, leaf, path)
                k = _int(leaf["piece"], f"{path}.piece", 0, len(seg.pieces) - 1)
                ta, tb = self.read.point(leaf["t"], f"{path}.t", 2)
                s_prev, t_prev = position
                if seg.index == s_prev:
                    follows = ta == t_prev
                else:   # the next segment, from its start, once the previous one is covered to its end
                    follows = seg.index == s_prev + 1 and t_prev == view.segments[s_prev].t1 and ta == seg.t0
                if not follows or not ta < tb:
                    raise _Invalid(f"{path}.t", f"expected to continue the cover from segment {s_prev} at "
                                                f"{_show(t_prev)} (the next segment from its start once a segment "
                                                "is covered to its end)" if view.chained else
                                   f"expected [{_show(t_prev)}, tb] with tb > {_show(t_prev)}")
                position = (seg.index, tb)
                ch = forms(view.chart(seg))
                if "derivs" not in ch:
                    N, TW = ch["N"], ch["W"]
                    self.read.charge((len(self.equations) + 2 * n + 2) * (len(N) + len(TW)), "data (derivatives)")
                    ch["derivs"] = [arith.compile(_derivative(p, v)) for p in (N, TW) for v in list(range(n)) + [ti]]
                    ch["f_t"] = [arith.compile(_derivative(p, ti)) for p in ch["equations"]]
                    ch.update(ti=ti, equations=list(ch["equations"]))
                box = self.read.box(leaf["box"], f"{path}.box", n)
                with self._system_of(ch["system"]):
                    precond = self._on_branch(path, seg.pieces[k], (ta, tb), box, leaf["point"],
                                              leaf["preconditioner"], at)
                    vals = at(arith.intervals(box), arith.span(ta, tb))
                    q = self._leaf_distance(path, leaf["centre"], box, (ta, tb), precond, vals, ch, at,
                                            lambda v, ar, ch=ch: quotient(ch, v, ar), hi * hi * n2)
                if q is None or _magnitude(q)[1] is None or _magnitude(q)[1] ** 2 > hi * hi * n2:
                    self.fail(path, f"the distance on this piece is not shown <= {_show(hi)}: q = "
                                    f"{'undefined' if q is None else arith.fmt(q)}")
            if position != view.last:
                self.fail("data.pieces", f"cover data.range only up to segment {position[0]} at {_show(position[1])}"
                          if view.chained else f"cover data.range only up to {_show(position[1])}")
        line_text = _line_text(a, b, c)
        bounds = f"the maximum distance of the tracer to {line_text} is >= {_bound_text(lo, False)}" + \
            ("" if hi is None else f" and <= {_bound_text(hi, True)}")
        if setting is None:   # a bound on the system's branch; with a tolerance, the verdict follows from it
            (_, r0), (_, r1) = view.first, view.last
            where = f"over {view.t_name} in data.range [{_approx(r0)}, {_approx(r1)}] along data.branch, {bounds}"
            if "tolerance" not in self.claim:
                self.conclude({"kind": "max-distance"}, {"PROVED"}, where)
                return
            tol = self.read.rational(self.claim["tolerance"], "claim.tolerance")
            verdicts = {"PROVED"} if hi is not None and hi <= tol else {"REFUTED"} if lo > tol else set()
            self.conclude({"kind": "max-distance", "tolerance": self.claim["tolerance"]}, verdicts,
                          f"{where}: the claim 'within {_show(tol)}' is {' '.join(verdicts) or 'not decided'}")
            return
        claim, tol = setting["claim"], setting["tolerance"]
        tol = Fraction(0) if tol is None else tol
        given_line = [canonical.rational_text(v) for v in (a, b, c)]
        if claim["line"] is not None and claim["line"] != given_line:
            claim = dict(claim, line=given_line)   # the line the data bound the distance to
        verdicts, name, tracer = set(), setting["name"], setting["tracer"]
        if hi is not None and hi <= tol and view.covered() and \
                (claim["line"] is not None or setting["tolerance"] is not None):
            verdicts.add("PROVED")
            sentence = (f"the tracer {tracer} of the linkage {name} stays within {_show(tol)} of {line_text} for every "
                        f"θ in {setting['range_text']} along the branch {setting['through']} "
                        f"({view.count + '; ' if view.count else ''}certified maximum distance <= "
                        f"{_bound_text(hi, True)}; >= {_bound_text(lo, False)} at a certified configuration): "
                        "the claim is PROVED")
        elif lo > tol and claim["line"] is not None and view.inside(positions):
            verdicts.add("REFUTED")
            sentence = (f"the tracer {tracer} of the linkage {name} is farther than {_show(tol)} from {line_text} at a "
                        f"certified configuration with θ in {setting['range_text']} on the branch {setting['through']} "
                        f"({view.count + '; ' if view.count else ''}distance >= {_bound_text(lo, False)}): "
                        "the claim is REFUTED")
        else:
            sentence = (f"over {'' if view.chained else 'θ in '}data.range along the branch {setting['through']}"
                        f"{count}, {bounds}; no verdict on the claim follows (bounds straddle the tolerance, the range "
                        "is not covered, or a witness lies outside the claim's θ range)")
        self.conclude(claim, verdicts, sentence)

    def _leaf_distance(self, path, centre, box, t, precond, vals, forms, at, quotient, bound2):
        """An enclosure of q = N/W over a leaf (None if W is not shown non-zero): the natural form, or with a
        centre the mean-value form (order 1) or the Taylor form of order 2; in the fast path computed again
        in mpmath when its magnitude is not shown <= sqrt(bound2). The centre's checks run (and fail) once.
        ``forms``: the chart's compiled q_terms, derivs (N, W in x then t), f_t, and ti (t's name index)."""
        checked = []

        def centre_once():
            if not checked:
                checked.append(self._centre(path, centre, box, t, precond, at))
            return checked[0]

        def compute(ar):
            v = [ar.mine(x) for x in vals]
            q, _, den = quotient(v, ar)
            if q is not None and centre is not None:
                c = centre_once()
                q = None if c is None else self._centred(ar, path, c, box, t, precond, v, q, den, forms, at)
            return q

        def shown(q):
            return q is not None and _magnitude(q)[1] is not None and _magnitude(q)[1] ** 2 <= bound2
        return self.arith.until(compute, shown)

    def _centre(self, path, centre, box, t, precond, at):
        """The leaf's centre (tc, box, order): t = tc inside the leaf's t range, its box inside the leaf's box
        and passing the Krawczyk test at t = tc (so it holds x(tc)); order 1 (absent) or 2. None if it fails."""
        centre = _object(centre, f"{path}.centre", ("t", "box", "point"), ("order",))
        tc = self.read.rational(centre["t"], f"{path}.centre.t")
        cbox = self.read.box(centre["box"], f"{path}.centre.box", self.n)
        order = _int(centre.get("order", 1), f"{path}.centre.order", 1, 2)
        if not (t[0] <= tc <= t[1] and _box_inside(cbox, box)):
            self.fail(f"{path}.centre", "centre t or box not inside the piece")
            return None
        cpoint = self.read.point(centre["point"], f"{path}.centre.point", self.n)
        self._krawczyk_strict(f"{path}.centre", cbox, cpoint, precond, at([], self.arith.num(tc)))
        return tc, cbox, order

    def _velocity(self, ar, path, system, box, vals, ym, f_t, cache):
        """(M, x') over ``vals``: M = I - Y J and x' = -J^-1 F_t enclosed in V = -Y F_t + M[-r, r],
        r = |Y F_t| / (1 - |M|) (inf-norms); None when an entry is unbounded or |M| >= 1 (a failure)."""
        n = self.n
        jac = ar.jacobian(system, box, vals, cache)
        ft = [ar.enclose(p, vals, cache) for p in f_t]
        # (an identically zero entry of J adds Y_ik * 0 = 0 exactly: only system.rows[j] contribute)
        m = [[(ar.one if i == j else ar.zero) - sum((ym[i][k] * jac[k][j] for k in system.rows[j]), ar.zero)
              for j in range(n)] for i in range(n)]
        yb = [sum((ym[i][k] * ft[k] for k in range(n)), ar.zero) for i in range(n)]
        mag = [_magnitude(x)[1] for x in [e for row in m for e in row] + yb]
        if None in mag:
            return None
        rho = max(sum(mag[i * n:(i + 1) * n]) for i in range(n))
        if rho >= 1:
            self.fail(f"{path}.preconditioner", "|I - Y J| >= 1 over the piece: no enclosure of dx/dt")
            return None
        r = ar.span(-max(mag[n * n:]) / (1 - rho), max(mag[n * n:]) / (1 - rho))
        return m, rho, [ar.zero - yb[i] + sum((m[i][j] * r for j in range(n)), ar.zero) for i in range(n)]

    def _slope(self, ar, d, v, q, den):
        """(N', W', q'): N' = N_t + N_x x', W' likewise, q' = (N' - q W') / W."""
        n = self.n
        dn = d[n] + sum((d[j] * v[j] for j in range(n)), ar.zero)
        dw = d[2 * n + 1] + sum((d[n + 1 + j] * v[j] for j in range(n)), ar.zero)
        return dn, dw, (dn - q * dw) / den

    def _centred(self, ar, path, centre, box, t, precond, vals, q, den, forms, at):
        """In the arithmetic ``ar``, with x(c) from the centre's Krawczyk box at t = c: order 1, the
        mean-value form q(c) + q'(T)(T - c); order 2, the Taylor form q(c) + q'(c)(T - c) + q''(ξ)(T - c)²/2
        (Lagrange's remainder, ξ in T; its exact range over T, _taylor_range), q'' = (N'' - 2 q' W' - q W'') / W with
        x'' = -J^-1 G in -Y G + M[-r2, r2], r2 = |Y G| / (1 - |M|), G = F''(w, w), N'' = N''(w, w) + N_x x''
        (w = (x', 1); second derivatives in (x, t))."""
        tc, cbox, order = centre
        q_terms, derivs, f_t = forms["q_terms"], forms["derivs"], forms["f_t"]
        cvals = [ar.mine(x) for x in at(ar.intervals(cbox), ar.num(tc))]
        nc, wc = (ar.enclose(p, cvals, {}) for p in q_terms)
        qc = nc / wc if _excludes_zero(wc) else None
        cache = {}
        system = ar.own_system(self.system)
        ym = [[ar.num(v) for v in row] for row in precond]
        flow = self._velocity(ar, path, system, box, vals, ym, f_t, cache)
        if qc is None or flow is None:
            return None
        m, rho, v = flow
        dn, dw, qp = self._slope(ar, [ar.enclose(p, vals, cache) for p in derivs], v, q, den)
        offset = ar.span(*t) - ar.num(tc)
        if order == 1:
            return qc + qp * offset
        n = self.n
        ccache = {}
        at_centre = self._velocity(ar, path, system, cbox, cvals, ym, f_t, ccache)
        if at_centre is None:
            return None
        qpc = self._slope(ar, [ar.enclose(p, cvals, ccache) for p in derivs], at_centre[2], qc, wc)[2]
        f_second, nw_second = self._second_forms(forms)
        w = v + [ar.one]
        g = [self._pairs(ar, [ar.enclose(p, vals, cache) for p in row], w) for row in f_second]
        yg = [sum((ym[i][k] * g[k] for k in range(n)), ar.zero) for i in range(n)]
        mag = [_magnitude(x)[1] for x in yg]
        if None in mag:
            return None
        r2 = ar.span(-max(mag) / (1 - rho), max(mag) / (1 - rho))
        acc = [ar.zero - yg[i] + sum((m[i][j] * r2 for j in range(n)), ar.zero) for i in range(n)]
        d = [ar.enclose(p, vals, cache) for p in derivs]
        n2, w2 = (self._pairs(ar, [ar.enclose(p, vals, cache) for p in row], w) for row in nw_second)
        n2 = n2 + sum((d[j] * acc[j] for j in range(n)), ar.zero)
        w2 = w2 + sum((d[n + 1 + j] * acc[j] for j in range(n)), ar.zero)
        qpp = (n2 - (qp + qp) * dw - q * w2) / den
        ends = [(_lower(x), _upper(x)) for x in (qc, qpc, qpp)]
        if None in [e for pair in ends for e in pair]:
            return None
        return ar.span(*_taylor_range(*ends, t[0] - tc, t[1] - tc))

    def _pairs(self, ar, h, w):
        """sum over j <= k of h_jk w_j w_k, doubled for j < k (h: the upper triangle, row by row)."""
        total, i = ar.zero, 0
        for j in range(len(w)):
            for k in range(j, len(w)):
                term = h[i] * w[j] * w[k]
                total = total + (term if j == k else term + term)
                i += 1
        return total

    def _second_forms(self, forms):
        """The second derivatives in (x, t), upper triangles row by row, compiled once per chart: of every
        equation ([[...] per equation]) and of N and W."""
        if "f_second" not in forms:
            names = list(range(self.n)) + [forms["ti"]]
            polys = forms["equations"] + [forms["N"], forms["W"]]
            self.read.charge(len(names) ** 2 * sum(len(p) for p in polys), "data (second derivatives)")
            rows = [[self.arith.compile(_derivative(_derivative(p, a), b))
                     for i, a in enumerate(names) for b in names[i:]] for p in polys]
            forms["f_second"], forms["nw_second"] = rows[:-2], rows[-2:]
        return forms["f_second"], forms["nw_second"]

    # ------------------------------------------------------------------ a chain of chart segments
    @contextmanager
    def _system_of(self, system):
        saved = self.system
        self.system = system
        try:
            yield
        finally:
            self.system = saved

    def _chain_position(self, value, path: str, segments) -> tuple:
        s, t = _list(value, path, 2)
        s = _int(s, f"{path}[0]", 0, len(segments) - 1)
        t = self.read.rational(t, f"{path}[1]")
        if not segments[s].t0 <= t <= segments[s].t1:
            raise _Invalid(f"{path}[1]", f"{_show(t)} is not in the range of data.branch.segments[{s}]")
        return s, t
