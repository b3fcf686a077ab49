"""The document checker: the common parts of every certificate (format, seal, claim, verdict, problem,
provenance, design), the comparison of the claim with what the data establish, and the public entry
points. Each kind's rules are a mixin class in a module of their own."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from kinecert.certificates import canonical

from . import models
from . import screws  # kinecert.mechanism/1 designs (screw systems)
from . import morphing  # kinecert.morphing/1 designs (rigid links for morphing curves), kind morphing-error
from . import primitives
from .primitives import _Arith, _System, _Undecided, _arith, _float_ok, _point_in, _strictly_inside
from .reading import (
    CheckerError, DEFAULT_LIMITS, FORMAT, KINDS, LimitExceeded, Limits, MAX_REASONS, TOP_LEVEL,
    UnreadableCertificate, VERDICTS, _HEX64, _Invalid, _Reader, _check_depth, _header, _int, _list,
    _object, _show, _str, _type, load_certificate,
)
from .sentences import _brief, _quote
from .roots import RootKinds
from .paving import PavingKind
from .branches import BranchKind
from .range_bound import RangeBoundKind
from .branch_max import BranchMaxKind
from .tower_norm import TowerNormKind
from .straight_line import StraightLineClaim
from .exact import ExactKinds
from .regions import ClearanceBracket, RegionKinds
from .composite import CompositeKind
from .partial import PartialKind
from .family import FamilyNormKind
from .family_instance import FamilyInstanceKind


class _FastRejected(Exception):
    """A check failed in the fast path; the document is checked again in mpmath (document._fast_check)."""


@dataclasses.dataclass
class Report:
    """Outcome of checking one certificate. ``valid`` is True only if every check passed."""

    path: str | None
    valid: bool
    kind: str | None = None
    claim: dict | None = None
    verdict: str | None = None
    reasons: list = dataclasses.field(default_factory=list)
    unverified_assumptions: list = dataclasses.field(default_factory=list)
    unreadable: bool = False
    established: str | None = None   # what the checker verified, in words (None unless valid)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


class _Check(RootKinds, PavingKind, BranchKind, RangeBoundKind, BranchMaxKind, TowerNormKind, StraightLineClaim,
             ExactKinds, RegionKinds, ClearanceBracket, CompositeKind, PartialKind, FamilyNormKind,
             FamilyInstanceKind):
    """Checks one parsed document; collects reasons, raises _Invalid / LimitExceeded."""

    def __init__(self, doc: dict, limits: Limits, budget: list | None = None, depth: int = 1,
                 work: list | None = None, fast: bool = False):
        self.doc = doc
        self.fast = fast                   # interval arithmetic: the fast path (primitives._FastArith) or mpmath
        self.digest = None                 # the seal computed by check_document (once for both passes)
        self.read = _Reader(limits, budget, work)
        self.limits = limits
        self.depth = depth                 # nesting level of this document in composites
        self.reasons: list = []
        self.extra_failures = 0
        self.established: str | None = None
        self.part_assumptions: list = []   # unverified assumptions of composite parts
        self.assumptions: list = []        # what the checker knows it did not verify (its own words)
        self.conclusion = None             # (derived claim, verdicts that follow) set by each kind

    def fail(self, path: str, message: str) -> None:
        if self.fast:   # the fast path only ever accepts: the first failure sends the document to mpmath
            raise _FastRejected(path)
        if len(self.reasons) < MAX_REASONS:
            self.reasons.append(f"{path}: {message}")
        else:
            self.extra_failures += 1

    def run(self) -> None:
        doc = self.doc
        _object(doc, "$", TOP_LEVEL, ("design",))
        sha = _str(doc["sha256"], "sha256")
        if sha != (self.digest or canonical.seal_digest(doc)):
            self.fail("sha256", "seal mismatch: the document is not the one that was sealed "
                                "(sha256 of its canonical bytes differs)")
        kind = _str(doc["kind"], "kind")
        if kind not in KINDS:
            raise _Invalid("kind", f"unknown kind {kind[:40]!r} (known: {', '.join(KINDS)})")
        verdict = _str(doc["verdict"], "verdict")
        if verdict not in VERDICTS:
            raise _Invalid("verdict", f"unknown verdict {verdict[:40]!r} (known: {', '.join(VERDICTS)})")
        if (verdict == "UNDECIDED") != (kind == "partial"):
            raise _Invalid("verdict", "UNDECIDED is the verdict of kind partial, and only of it")
        self.claim = self._claim(doc["claim"])
        method = doc["method"]
        _object(method, "method", ("name",), tuple(method) if isinstance(method, dict) else ())
        _str(method["name"], "method.name")
        self._provenance(doc["provenance"])
        self._problem(doc["problem"])
        self.model = self._design(doc.get("design"))
        dispatch = {"krawczyk": self._kind_krawczyk, "exclusion": self._kind_exclusion,
                    "paving": self._kind_paving, "branch": self._kind_branch,
                    "range-bound": self._kind_range_bound, "identity": self._kind_identity,
                    "rank": self._kind_rank, "separation": self._kind_separation,
                    "merge": self._kind_merge, "composite": self._kind_composite,
                    "branch-max": self._kind_branch_max, "tower-norm": self._kind_tower_norm,
                    "partial": self._kind_partial,
                    "family-norm": self._kind_family_norm,
                    "family-instance": self._kind_family_instance,
                    "morphing-error": lambda data: morphing.check_morphing(self, data)}
        dispatch[kind](doc["data"])
        self._radicals_positive(doc["data"])
        self._compare_claim()

    def _radicals_positive(self, data) -> None:
        """A design's radical unknown r_m stands for +sqrt(m): every box of the data (branch pieces, leaves,
        witnesses, root boxes, domains) must have r_m's lower end > 0, or the proof could be about the
        conjugate design (r_m -> -r_m). Boxes are the lists of n [lo, hi] pairs under a "box" or "domain" key."""
        if not isinstance(self.model, (models.LinkageModel, models.RobotModel)) or not self.model.radicals:
            return
        indices = [i for i in self.model.radicals if i < self.n]
        stack = [(data, "data")]
        while stack:
            value, path = stack.pop()
            if isinstance(value, dict):
                for key, item in value.items():
                    where = f"{path}.{key}"
                    if key in ("box", "domain") and isinstance(item, list) and len(item) == self.n:
                        for i in indices:
                            lo = self.read.rational(_list(item[i], f"{where}[{i}]", 2)[0], f"{where}[{i}][0]")
                            if not lo > 0:
                                self.fail(f"{where}[{i}]", f"the radical unknown {self.names[i]} (+sqrt("
                                                           f"{self.model.radicals[i]})) is not positive on this box")
                    else:
                        stack.append((item, where))
            elif isinstance(value, list):
                stack.extend((item, f"{path}[{k}]") for k, item in enumerate(value))

    def conclude(self, claim: dict, verdicts, sentence: str) -> None:
        """What the verified data establish: the claim they support (compared field by field with the
        certificate's), the verdicts that follow for it, and the checker's own sentence."""
        self.conclusion = (claim, set(verdicts))
        self.established = sentence

    def _compare_claim(self) -> None:
        if self.conclusion is None:   # the kind stopped early (it has already failed)
            if not self.reasons:
                self.fail("claim", "the data establish no claim")
            return
        derived, verdicts = self.conclusion
        given = self.doc["claim"]
        for key in sorted(set(derived) | set(given)):
            if key not in given:
                self.fail(f"claim.{key}", f"missing: the data establish {_brief(derived[key])}")
            elif key not in derived:
                self.fail(f"claim.{key}", "is not a field of this kind's claim (nothing in the data supports it)")
            elif given[key] != derived[key]:
                self.fail(f"claim.{key}", f"is {_brief(given[key])}, the data establish {_brief(derived[key])}")
        verdict = self.doc["verdict"]
        if verdict not in verdicts:
            follows = " or ".join(sorted(verdicts)) if verdicts else "no verdict"
            self.fail("verdict", f"{verdict} does not follow from the data ({follows} does)")

    def _design(self, design):
        """The checker's own model of the embedded design (check/models.py), compared with the
        problem's equations; None for a certificate without a design."""
        if design is None:
            return None
        fmt = design.get("format") if isinstance(design, dict) else None
        if fmt == morphing.FORMAT:   # rigid links for morphing curves (certificates/check/morphing.py)
            return morphing.morphing_design(self, design)
        if fmt == screws.FORMAT:   # screw systems: no polynomial model to compare (certificates/check/screws.py)
            return screws.mechanism_design(self, design)
        number = lambda text, path: self.read.polynomial(text, path, self.names)  # noqa: E731
        try:
            if fmt == "kinecert.linkage/1":
                model = models.linkage_model(design, self.names, self.variables, self.parameters, number,
                                             self.read.charge)
            elif fmt == "kinecert.robot/1":
                model = models.robot_model(design, self.names, self.variables, number, self.read.rational,
                                           self.read.charge)
            else:
                raise _Invalid("design.format", f"unknown design format {str(fmt)[:40]!r} "
                                                "(known: kinecert.linkage/1, kinecert.robot/1)")
        except models.ModelError as exc:
            raise _Invalid(exc.path, exc.message) from None
        if not isinstance(design.get("name"), str):
            raise _Invalid("design.name", "expected a string")
        message = models.same_system(model.polys, self.equations, model.equations, model.radicals)
        if message:
            self.fail("problem.equations", message)
        model.format = fmt
        self.assumptions.append(
            f"the design data embedded in this certificate (the {fmt} design {_quote(design['name'])}) are those "
            f"of the design file {self._source()} as kinecert read it: the checker rebuilt the model from the "
            "embedded data, not from the file")
        return model

    def _source(self) -> str:
        prov = self.doc["provenance"]
        source = prov.get("source") if isinstance(prov, dict) else None
        if isinstance(source, dict) and isinstance(source.get("file"), str):
            return _quote(source["file"])
        return "(not named)"

    def _claim(self, claim) -> dict:
        claim = _object(claim, "claim", ("kind",), tuple(claim) if isinstance(claim, dict) else ())
        _str(claim["kind"], "claim.kind")
        for key, value in claim.items():
            stack = [value]
            while stack:
                v = stack.pop()
                if isinstance(v, list):
                    stack.extend(v)
                elif not (v is None or isinstance(v, (str, int))):
                    raise _Invalid(f"claim.{key}", f"claim values are strings, integers, booleans, "
                                                   f"null or lists of them, got {_type(v)}")
        return claim

    def _provenance(self, prov) -> None:
        prov = _object(prov, "provenance", ("tool", "inputs", "unverified_assumptions"), ("source",))
        _str(prov["tool"], "provenance.tool")
        if "source" in prov:
            source = _object(prov["source"], "provenance.source", ("file", "claim"))
            _str(source["file"], "provenance.source.file")
            _int(source["claim"], "provenance.source.claim", 0)
        inputs = prov["inputs"]
        if not isinstance(inputs, dict):
            raise _Invalid("provenance.inputs", f"expected an object, got {_type(inputs)}")
        for name, digest in inputs.items():
            if not isinstance(digest, str) or _HEX64.fullmatch(digest) is None:
                raise _Invalid(f"provenance.inputs[{name[:60]!r}]", "expected a sha256 hex digest")
        for i, text in enumerate(_list(prov["unverified_assumptions"], "provenance.unverified_assumptions")):
            _str(text, f"provenance.unverified_assumptions[{i}]")

    def _problem(self, problem) -> None:
        problem = _object(problem, "problem", ("variables", "parameters", "equations"))
        names = []
        for field in ("variables", "parameters"):
            for i, name in enumerate(_list(problem[field], f"problem.{field}")):
                path = f"problem.{field}[{i}]"
                if canonical.NAME_RE.fullmatch(_str(name, path)) is None:
                    raise _Invalid(path, f"not a name: {name[:40]!r}")
                if name in names:
                    raise _Invalid(path, f"name {name!r} given twice")
                names.append(name)
        if len(names) > self.limits.max_variables:
            raise LimitExceeded("problem", "number of variables and parameters", len(names),
                                self.limits.max_variables)
        self.variables = list(problem["variables"])
        self.parameters = list(problem["parameters"])
        self.names = names
        self.n = len(self.variables)
        equations = _list(problem["equations"], "problem.equations")
        if len(equations) > self.limits.max_variables:
            raise LimitExceeded("problem.equations", "number of equations", len(equations),
                                self.limits.max_variables)
        self.equations = [self.read.polynomial(text, f"problem.equations[{i}]", names)
                          for i, text in enumerate(equations)]

    def _square(self) -> None:
        if self.n == 0 or len(self.equations) != self.n:
            raise _Invalid("problem", f"this kind needs a square system: {len(self.equations)} "
                                      f"equation(s) in {self.n} variable(s)")

    def _start(self, data: dict, path: str = "data.prec", jacobian: bool = True) -> _Arith:
        self.arith = _arith(self.read.prec(data["prec"], path), self.read.charge_work, self.fast)
        if jacobian:   # charged before it is computed: at most n derived terms per term
            self.read.charge(len(self.names) * sum(len(p) for p in self.equations), "problem.equations (Jacobian)")
        self.system = _System(self.equations, self.n if jacobian else 0, self.arith,
                              len(self.names) - self.n if jacobian else 0)
        self._refuse_hopeless_work(data)
        return self.arith

    def _refuse_hopeless_work(self, data: dict) -> None:
        """Refuse at once a document whose work certainly exceeds ``Limits.max_interval_work``: every entry
        of its box lists (tree nodes, pieces, roots, leaves, witnesses, chain boxes) costs at least one
        evaluation of the cheapest equation, so entries x that cost is a lower bound of the work."""
        if not self.system.F:
            return
        lists = [v for v in data.values() if isinstance(v, list)]
        if isinstance(data.get("branch"), dict):
            lists += [v for v in data["branch"].values() if isinstance(v, list)]
        entries = sum(len(v) for v in lists)
        cheapest = min(f.cost for f in self.system.F) * self.arith.weight
        if entries * cheapest > self.limits.max_interval_work:
            raise LimitExceeded("data", "interval work (operations x precision weight; at least one evaluation "
                                        "per box entry)", entries * cheapest, self.limits.max_interval_work)

    def _name(self, i: int) -> str:
        return f"component {i} = {self.variables[i]}"

    def _system_text(self) -> str:
        eqs = len(self.equations)
        return (f"the system problem.equations ({eqs} equation{'s' if eqs != 1 else ''} in "
                f"{', '.join(self.variables) or 'no unknowns'})")

    def _for_params(self) -> str:
        return f", for every value of {', '.join(self.parameters)} in data.parameters" if self.parameters else ""

    def _krawczyk_strict(self, path: str, box, point, precond, params) -> list | None:
        """Check y in X and K strictly inside X; returns K (None if y is outside X)."""
        outside = _point_in(point, box)
        if outside is not None:
            self.fail(f"{path}.point", f"point not inside the box ({self._name(outside)})")
            return None
        K = self.arith.krawczyk_until(self.system, box, point, precond, params,
                                      lambda K: all(_strictly_inside(k, lo, hi) for k, (lo, hi) in zip(K, box)))
        for i, (k, (lo, hi)) in enumerate(zip(K, box)):
            if not _strictly_inside(k, lo, hi):
                self.fail(f"{path}.box", f"Krawczyk image not strictly inside the box "
                                         f"({self._name(i)}): K = {self.arith.fmt(k)}")
        return K

    def _split(self, node, path: str, box) -> tuple:
        dim = _int(node[1], f"{path}[1]", 0, self.n - 1)
        at = self.read.rational(node[2], f"{path}[2]")
        lo, hi = box[dim]
        if not lo < at < hi:
            raise _Invalid(f"{path}[2]", f"split point {_show(at)} not strictly inside [{_show(lo)}, {_show(hi)}] "
                                         f"({self._name(dim)})")
        left, right = list(box), list(box)
        left[dim], right[dim] = (lo, at), (at, hi)
        return (left, False), (right, False)

    def _leaves(self, nodes: list, root, what: str):
        """Preorder walk of a split tree covering ``root``: yields (path, node, box, tag) per leaf."""
        stack, pos = [root], 0
        while stack:
            if pos == len(nodes):
                self.fail("data.tree", f"ends after {len(nodes)} node(s) with {len(stack)} box(es) not covered")
                return
            box = stack.pop()
            path, node = f"data.tree[{pos}]", nodes[pos]
            pos += 1
            tag = _str(_list(node, path)[0] if node else None, f"{path}[0]")
            if tag == "split":
                _list(node, path, 3)
                stack.extend(b for b, _ in reversed(self._split(node, path, box)))
            else:
                yield path, node, box, tag
        if pos < len(nodes):
            self.fail("data.tree", f"{len(nodes) - pos} node(s) left over after {what} is covered")


def _unreadable(path, message: str, doc=None) -> Report:
    return Report(path=path, valid=False, reasons=[message], unreadable=True, **_header(doc))

def check_document(doc, limits: Limits = DEFAULT_LIMITS, path: str | None = None) -> Report:
    """Check one parsed certificate; never raises for bad content (see Report.unreadable)."""
    try:
        if not isinstance(doc, dict):
            raise UnreadableCertificate(f"a certificate is a JSON object, got {_type(doc)}")
        _check_depth(doc, limits.max_depth)
        try:
            canonical.canonical_bytes(doc)   # refuses floats and non-JSON values
        except ValueError as exc:
            raise UnreadableCertificate(str(exc)) from None
        if doc.get("format") != FORMAT:
            shown = str(doc.get("format"))[:60]
            raise UnreadableCertificate(f"format: not a {FORMAT} document (format is {shown!r})")
        digest = canonical.seal_digest(doc)
        check = _fast_check(doc, limits, digest) if primitives.FAST and _float_ok() else None
        if check is None:   # mpmath at the certificate's precision: the answer, reasons and all
            check = _Check(doc, limits)
            check.digest = digest
            try:
                check.run()
            except _Invalid as exc:
                check.fail(exc.path, exc.message)
    except CheckerError as exc:
        return _unreadable(path, str(exc), doc)
    reasons = list(check.reasons)
    if check.extra_failures:
        reasons.append(f"... and {check.extra_failures} more failure(s)")
    valid = not reasons
    header = _header(doc)
    header["unverified_assumptions"] = (check.assumptions + check.part_assumptions
                                        + [f"(stated by the producer) {a}" for a in header["unverified_assumptions"]])
    return Report(path=path, valid=valid, reasons=reasons,
                  established=check.established if valid else None, **header)

def _fast_check(doc: dict, limits: Limits, digest: str):
    """The check in the fast path (primitives._FastArith), if the certificate is valid there; else None.
    A valid fast check is a complete proof in sound (if wider) enclosures; anything else -- a failed
    check, an operation the doubles cannot represent, an unreadable or over-limit part -- is decided
    again from scratch in mpmath, so reports of invalid certificates never come from the fast path."""
    check = _Check(doc, limits, fast=True)
    check.digest = digest
    try:
        check.run()
    except (_Invalid, _Undecided, _FastRejected, CheckerError, ArithmeticError):
        return None
    if check.reasons or check.extra_failures or check.established is None:
        return None
    return check

def check_file(path, limits: Limits = DEFAULT_LIMITS) -> Report:
    """Read and check one certificate file."""
    where = os.fspath(path)
    try:
        doc = load_certificate(where, limits)
    except CheckerError as exc:
        return _unreadable(where, str(exc))
    return check_document(doc, limits, where)

def recheck_paths(paths, limits: Limits = DEFAULT_LIMITS) -> list:
    """Check files and folders (every ``*.json`` below a folder, sorted), in the order given."""
    reports = []
    for item in paths:
        p = Path(item)
        if p.is_dir():
            reports.extend(check_file(f, limits) for f in sorted(p.rglob("*.json")) if f.is_file())
        elif p.exists():
            reports.append(check_file(p, limits))
        else:
            reports.append(_unreadable(os.fspath(item), f"{os.fspath(item)}: no such file or folder"))
    return reports
