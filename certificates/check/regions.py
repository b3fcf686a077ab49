"""Kinds separation and merge: connected components of a semi-algebraic set."""

from __future__ import annotations

from .primitives import _box_inside, _box_separated, _lower, _overlapping_pairs, _point_in, _upper
from .reading import _Invalid, _int, _list, _object
from .sentences import _box_text


class RegionKinds:
    """Methods of the document checker (document._Check) for kinds separation and merge."""

    def _region(self, data) -> tuple:
        if self.n == 0:
            raise _Invalid("problem.variables", "this kind needs at least one variable")
        arith = self._start(data, jacobian=False)
        domain = self.read.box(data["domain"], "data.domain", self.n)
        params = arith.intervals(self.read.box(data["parameters"], "data.parameters", len(self.parameters)))
        seeds = [self.read.point(v, f"data.seeds[{i}]", self.n)
                 for i, v in enumerate(_list(data["seeds"], "data.seeds", 2))]
        return arith, domain, params, seeds

    def _not_in_set(self, xs: list, params: list):
        """(j, enclosure) for the first g_j not certainly <= 0 over xs x params, else None."""
        cache: dict = {}
        for j, f in enumerate(self.system.F):
            value = self.arith.enclose(f, xs + params, cache)
            b = _upper(value)
            if b is None or b > 0:
                return j, value
        return None

    def _kind_separation(self, data) -> None:
        data = _object(data, "data", ("prec", "domain", "parameters", "tree", "seeds"))
        arith, domain, params, seeds = self._region(data)
        for i, seed in enumerate(seeds):
            bad = None if _point_in(seed, domain) is None else (-1, None)
            bad = bad or self._not_in_set(arith.points(seed), params)
            if bad is not None:
                self.fail(f"data.seeds[{i}]", "seed not inside the domain" if bad[0] < 0 else
                          f"inequality {bad[0]} at the seed is not certainly <= 0: {arith.fmt(bad[1])}")
        maybe = []
        nodes = self.read.count(data["tree"], "data.tree", "tree nodes")
        for path, node, box, tag in self._leaves(nodes, domain, "the domain"):
            if tag == "maybe" and len(node) == 1:
                maybe.append((box, len(maybe)))
            elif tag == "out" and len(node) == 2:
                j = _int(node[1], f"{path}[1]", 0, len(self.equations) - 1)
                value = arith.enclose(self.system.F[j], arith.intervals(box) + params, {})
                a = _lower(value)
                if a is None or a <= 0:
                    self.fail(path, f"interval enclosure of inequality {j} over the box is not certainly > 0: "
                                    f"{arith.fmt(value)}")
            else:
                raise _Invalid(path, "expected ['split', dim, at], ['out', j] or ['maybe']")
        parent = list(range(len(maybe)))   # union-find over touching maybe leaves

        def root(k: int) -> int:
            while parent[k] != k:
                parent[k] = parent[parent[k]]
                k = parent[k]
            return k

        for j, k in _overlapping_pairs(maybe):
            parent[root(j)] = root(k)
        holders = [{root(k) for box, k in maybe if _point_in(seed, box) is None} for seed in seeds]
        for i, held in enumerate(holders):
            if not held:
                self.fail(f"data.seeds[{i}]", "no maybe leaf holds the seed")
        if holders[0] & holders[1]:
            self.fail("data.seeds", "the maybe leaves holding the two seeds are joined by a chain of touching "
                                    "maybe leaves: separation not shown")
        self.conclude({"kind": "separated"}, {"PROVED"},
                      f"data.seeds lie in S = {{x in data.domain ({_box_text(domain, self.variables)}) : every "
                      "problem.equations[j] <= 0} and in different connected components of S" + self._for_params())

    def _kind_merge(self, data) -> None:
        data = _object(data, "data", ("prec", "domain", "parameters", "chain", "seeds"))
        arith, domain, params, seeds = self._region(data)
        chain = [self.read.box(b, f"data.chain[{k}]", self.n)
                 for k, b in enumerate(self.read.count(data["chain"], "data.chain", "boxes"))]
        if not chain:
            raise _Invalid("data.chain", "a merge needs at least one box")
        for k, box in enumerate(chain):
            path = f"data.chain[{k}]"
            if not _box_inside(box, domain):
                self.fail(path, "box not inside the domain")
            bad = self._not_in_set(arith.intervals(box), params)
            if bad is not None:
                self.fail(path, f"interval enclosure of inequality {bad[0]} over the box is not certainly <= 0: "
                                f"{arith.fmt(bad[1])}")
            if k and _box_separated(chain[k - 1], box):
                self.fail(path, f"box does not meet data.chain[{k - 1}]")
        for i, k in ((0, 0), (1, len(chain) - 1)):
            if _point_in(seeds[i], chain[k]) is not None:
                self.fail(f"data.seeds[{i}]", f"seed not inside data.chain[{k}]")
        self.conclude({"kind": "merged"}, {"PROVED"},
                      f"data.seeds lie in one connected component of S = {{x in data.domain "
                      f"({_box_text(domain, self.variables)}) : every problem.equations[j] <= 0}}: the chain of "
                      "boxes joins them inside S" + self._for_params())
