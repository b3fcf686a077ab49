"""Kind paving: every root of a square system in a domain, and forward-kinematics claims."""

from __future__ import annotations

from . import trig
from .models import RobotModel, number_bounds
from .primitives import (
    _box_inside, _box_separated, _excludes_zero, _inside, _lower, _overlapping_pairs, _point_in, _upper,
)
from .reading import _Invalid, _int, _list, _object, _show, _str, _type
from .sentences import _box_text, _quote


class PavingKind:
    """Methods of the document checker (document._Check) for kind paving."""

    def _kind_paving(self, data) -> None:
        data = _object(data, "data", ("prec", "domain", "parameters", "roots", "tree"))
        self._square()
        arith = self._start(data)
        n = self.n
        domain = self.read.box(data["domain"], "data.domain", n)
        params = arith.intervals(self.read.box(data["parameters"], "data.parameters", len(self.parameters)))
        roots = []
        for j, entry in enumerate(self.read.count(data["roots"], "data.roots", "roots")):
            path = f"data.roots[{j}]"
            entry = _object(entry, path, ("box", "point", "preconditioner", "enclosure", "in_domain"),
                            ("alias_of",))
            if not isinstance(entry["in_domain"], bool):
                raise _Invalid(f"{path}.in_domain", f"expected a boolean, got {_type(entry['in_domain'])}")
            alias = None
            if "alias_of" in entry:
                if j == 0:
                    raise _Invalid(f"{path}.alias_of", "the first root cannot be an alias")
                alias = _int(entry["alias_of"], f"{path}.alias_of", 0, j - 1)
                if roots[alias][5] is not None:
                    raise _Invalid(f"{path}.alias_of", f"data.roots[{alias}] is itself an alias")
            roots.append((self.read.box(entry["box"], f"{path}.box", n),
                          self.read.point(entry["point"], f"{path}.point", n),
                          self.read.matrix(entry["preconditioner"], f"{path}.preconditioner", n),
                          self.read.box(entry["enclosure"], f"{path}.enclosure", n),
                          entry["in_domain"], alias))
        self._paving_tree(self.read.count(data["tree"], "data.tree", "tree nodes"), domain, roots, params)
        for j, (box, point, precond, enclosure, in_domain, alias) in enumerate(roots):
            # X = box holds exactly one root; E = enclosure (inside X) passes the same test, so that
            # root lies in E. An alias's X holds the enclosure of an earlier root: the same root.
            # E holds the root when it contains K(X) (every root of X is in K(X)), or when it passes
            # the test itself with the same point and preconditioner.
            path = f"data.roots[{j}]"
            K = self._krawczyk_strict(path, box, point, precond, params)
            if not _box_inside(enclosure, box):
                self.fail(f"{path}.enclosure", "enclosure not inside the root box")
            if K is None or not all(_inside(k, lo, hi) for k, (lo, hi) in zip(K, enclosure)):
                self._krawczyk_strict(f"{path}.enclosure", enclosure, point, precond, params)
            if alias is not None:
                if not _box_inside(roots[alias][3], box):
                    self.fail(f"{path}.alias_of", f"the enclosure of data.roots[{alias}] is not inside this box")
                if in_domain != roots[alias][4]:
                    self.fail(f"{path}.in_domain", f"differs from data.roots[{alias}].in_domain")
                continue
            if in_domain and not _box_inside(enclosure, domain):
                self.fail(f"{path}.enclosure", "in_domain is true but the enclosure is not inside the domain")
            if not in_domain and not _box_separated(enclosure, domain):
                self.fail(f"{path}.enclosure", "in_domain is false but the enclosure meets the domain")
        inside = [(roots[j][3], j) for j in range(len(roots)) if roots[j][4] and roots[j][5] is None]
        for j, k in _overlapping_pairs(inside):
            self.fail(f"data.roots[{k}].enclosure", f"not disjoint from data.roots[{j}].enclosure "
                                                    "(the two roots may coincide)")
        if self.model is not None:
            self._forward_kinematics(domain, [roots[j] for _, j in inside])
            return
        self.conclude({"kind": "root-count", "count": len(inside)}, {"PROVED"},
                      f"{self._system_text()} has exactly {len(inside)} root(s) in data.domain "
                      f"({_box_text(domain, self.variables)})" + self._for_params())

    def _forward_kinematics(self, domain, roots) -> None:
        """A robot design's forward-kinematics claim: the domain is the design's workspace (x, y exactly;
        c and s over the whole circle; each radical unknown on a box holding +sqrt(m) and excluding -sqrt(m)),
        and the poses counted are the roots whose angle lies on the workspace's θ arc (certainly)."""
        model = self.model
        if model.format != "kinecert.robot/1":
            raise _Invalid("design.format", "a paving certificate's design is a kinecert.robot/1 design")
        if not isinstance(model, RobotModel):
            raise _Invalid("design.clearance", "a paving certificate's design is a forward-kinematics model "
                                               "(no clearance)")
        claim = self.claim
        if claim.get("kind") != "forward-kinematics" or set(claim) != {"kind", "count"}:
            raise _Invalid("claim", "a robot design's paving claim is {kind: 'forward-kinematics', count}")
        claimed = claim["count"]
        if isinstance(claimed, bool) or not isinstance(claimed, int) or claimed < 0:
            raise _Invalid("claim.count", "expected a non-negative integer")
        for i, want in ((0, model.x), (1, model.y)):
            if tuple(domain[i]) != tuple(want):
                self.fail(f"data.domain[{i}]", f"is not the design's workspace {self.variables[i]} range divided "
                                               f"by design.scale: [{_show(want[0])}, {_show(want[1])}]")
        for i in (2, 3):
            if not (domain[i][0] <= -1 and domain[i][1] >= 1):
                self.fail(f"data.domain[{i}]", f"{self.variables[i]} must range over [-1, 1] at least (the whole "
                                               "circle of angles is paved)")
        for i, m in model.radicals.items():
            lo, hi = domain[i]
            if not (lo > 0 and lo * lo < m < hi * hi):
                self.fail(f"data.domain[{i}]", f"the radical unknown {self.names[i]} must range over an interval "
                                               f"[lo, hi] with 0 < lo and lo^2 < {m} < hi^2")
        for i, l2 in model.aux.items():
            # a leg-vector unknown of the lifted formulation (models.robot_model): its domain [lo, hi] must hold
            # [-l, l] in its interior, l² = l_i²/L² bounded exactly, so that no root is lost to the e-box
            lo, hi = domain[i]
            _, top = number_bounds(l2, model.radicals)
            if not (lo < 0 < hi and lo * lo > top and hi * hi > top):
                self.fail(f"data.domain[{i}]", f"the leg-vector unknown {self.names[i]} must range over [lo, hi] with "
                                               f"lo < 0 < hi and lo^2, hi^2 > the leg's squared length / scale^2 "
                                               f"(<= {_show(top)})")
        count, where = 0, "at every angle"
        if model.theta != "all":
            lo, hi = model.theta
            if not hi - lo < 2 * trig.pi_bounds()[0]:
                raise _Invalid("design.workspace.theta", "the θ range must be shorter than 2π (or 'all')")
            where = f"with θ in [{_show(lo)}, {_show(hi)}] rad (mod 2π)"
        for j, (_, _, _, enclosure, _, _) in enumerate(roots):
            if model.theta == "all":
                count += 1
                continue
            place = trig.arc_position(enclosure[2], enclosure[3], model.theta[0], model.theta[1])
            if place == 0:
                self.fail(f"data.roots[{j}].enclosure", "the root's angle cannot be placed certainly on or off "
                                                        "the workspace's θ range")
            count += place > 0
        verdict = "PROVED" if count == claimed else "REFUTED"
        L = model.scale
        xr = f"[{_show(model.x[0] * L)}, {_show(model.x[1] * L)}]"
        yr = f"[{_show(model.y[0] * L)}, {_show(model.y[1] * L)}]"
        self.conclude({"kind": "forward-kinematics", "count": claimed}, {verdict},
                      f"the robot {_quote(self.doc['design']['name'])} (legs and platform of the embedded design) "
                      f"has exactly {count} forward-kinematics pose(s) (x, y, θ) with x in {xr}, y in {yr}, {where}: "
                      f"the claim 'exactly {claimed}' is {verdict}")

    def _paving_tree(self, nodes: list, domain, roots, params) -> None:
        n, arith = self.n, self.arith
        stack = [(domain, False)]   # (box still to cover, emptied by the contract node above it)
        pos = 0
        while stack:
            if pos == len(nodes):
                self.fail("data.tree", f"ends after {len(nodes)} node(s) with {len(stack)} box(es) "
                                       "not covered")
                return
            box, emptied = stack.pop()
            path, node = f"data.tree[{pos}]", nodes[pos]
            pos += 1
            tag = _str(_list(node, path)[0] if node else None, f"{path}[0]")
            if tag == "split":
                _list(node, path, 3)
                stack.extend(reversed(self._split(node, path, box)))
            elif tag == "exclude":
                i = _int(_list(node, path, 2)[1], f"{path}[1]", -1, len(self.equations) - 1)
                if i == -1:
                    if not emptied:
                        self.fail(path, "exclude -1 is only allowed directly after a contract node "
                                        "whose Krawczyk image misses the box")
                    continue
                value = arith.until(lambda ar: ar.enclose(self.system.F[i], ar.intervals(box) + [ar.mine(p) for p in params],
                                                          {}), _excludes_zero)
                if not _excludes_zero(value):
                    self.fail(path, f"interval enclosure of equation {i} over the box does not "
                                    f"exclude 0: {arith.fmt(value)}")
            elif tag == "exclude_centred":
                _list(node, path, 3)
                i = _int(node[1], f"{path}[1]", 0, len(self.equations) - 1)
                centre = self.read.point(node[2], f"{path}[2]", n)
                outside = _point_in(centre, box)
                if outside is not None:
                    self.fail(f"{path}[2]", f"centre not inside the box ({self._name(outside)})")
                    continue
                value = arith.until(lambda ar: ar.centred(self.system, i, box, centre, [ar.mine(p) for p in params]),
                                    _excludes_zero)
                if not _excludes_zero(value):
                    self.fail(path, f"centred-form enclosure of equation {i} over the box does not "
                                    f"exclude 0: {arith.fmt(value)}")
            elif tag == "root":
                j = _int(_list(node, path, 2)[1], f"{path}[1]", 0, len(roots) - 1)
                if not _box_inside(box, roots[j][0]):
                    self.fail(path, f"box not inside data.roots[{j}].box")
            elif tag == "project":
                _list(node, path, 3)
                passes = _int(node[1], f"{path}[1]", 1, 8)
                target = None if node[2] is None else self.read.box(node[2], f"{path}[2]", n)
                result = arith.until(lambda ar: ar.project(self.system, box, [ar.mine(p) for p in params], passes),
                                     lambda r: r is None or (target is not None and _box_inside(r, target)))
                if node[2] is None:
                    if result is not None:
                        self.fail(path, "the projection contraction does not empty the box")
                    continue
                if not _box_inside(target, box):
                    self.fail(f"{path}[2]", "contracted box not inside the box")
                if result is not None and not _box_inside(result, target):
                    self.fail(f"{path}[2]", "the projection contraction leaves points outside the contracted box")
                stack.append((target, False))
            elif tag == "contract":
                _list(node, path, 4)
                point = self.read.point(node[1], f"{path}[1]", n)
                precond = self.read.matrix(node[2], f"{path}[2]", n)
                target = self.read.box(node[3], f"{path}[3]", n)
                outside = _point_in(point, box)
                if outside is not None:
                    self.fail(f"{path}[1]", f"point not inside the box ({self._name(outside)})")
                    stack.append((target, False))
                    continue
                K = arith.krawczyk_until(self.system, box, point, precond, params,
                                         lambda K: _contracted(K, box, target))
                empty = any((_upper(k) is not None and _upper(k) < lo)
                            or (_lower(k) is not None and _lower(k) > hi)
                            for k, (lo, hi) in zip(K, box))
                if not empty:
                    if not _box_inside(target, box):
                        self.fail(f"{path}[3]", "contracted box not inside the box")
                    for i, (k, (lo, hi), (tlo, thi)) in enumerate(zip(K, box, target)):
                        a, b = _lower(k), _upper(k)
                        a = lo if a is None else max(a, lo)
                        b = hi if b is None else min(b, hi)
                        if a < tlo or b > thi:
                            self.fail(f"{path}[3]", f"Krawczyk image meets the box outside the "
                                                    f"contracted box ({self._name(i)}): K = {arith.fmt(k)}")
                stack.append((target, empty))
            else:
                raise _Invalid(f"{path}[0]", f"unknown node {tag[:40]!r} (split, exclude, exclude_centred, project, root, contract)")
        if pos != len(nodes):
            self.fail("data.tree", f"{len(nodes) - pos} node(s) left over after the domain is covered")


def _contracted(K, box, target) -> bool:
    """The Krawczyk image K misses the box, or its meet with the box lies in the target box."""
    if any((_upper(k) is not None and _upper(k) < lo) or (_lower(k) is not None and _lower(k) > hi)
           for k, (lo, hi) in zip(K, box)):
        return True
    for k, (lo, hi), (tlo, thi) in zip(K, box, target):
        a, b = _lower(k), _upper(k)
        a = lo if a is None else max(a, lo)
        b = hi if b is None else min(b, hi)
        if a < tlo or b > thi:
            return False
    return True
