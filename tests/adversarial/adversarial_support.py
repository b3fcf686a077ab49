"""Shared tools of the adversarial campaign (tests/adversarial/): resealing, a deterministic mutation
generator over every field of a certificate, and the oracle that classifies what the checker did.

Every mutated document is judged by ``kinecert recheck`` semantics: the old "sha256" is dropped, the
document (and every composite part on the mutated path) is sealed again with
``kinecert.certificates.canonical.seal``, and ``kinecert.certificates.check.check_document`` decides.

A mutation is fine when the checker REJECTS it, or ACCEPTS it while what it prints is still true. The
oracle (``classify``) is independent of the checker: an accepted document whose claim, verdict, design,
problem, sentence and every datum the sentence refers to are those of the unmutated (valid, true)
certificate states the same true sentence ("same"); otherwise a kind-specific judge compares the
figures the sentence states with the unmutated certificate's verified figures ("weaker"), and anything
it cannot justify fails the test (``Unjustified``).
"""

from __future__ import annotations

import copy
import functools
import json
import os
import random
import re
from collections import Counter, defaultdict
from fractions import Fraction
from pathlib import Path

from kinecert.certificates import canonical
from kinecert.certificates.check import FORMAT, check_document

ROOT = Path(__file__).resolve().parents[2]
# the certificates attacked: the committed catalog, or another folder of the same names (e.g. a catalog
# regenerated with `kinecert check examples/ --out DIR`) given by KINECERT_ADVERSARIAL_CATALOG
CATALOG = Path(os.environ.get("KINECERT_ADVERSARIAL_CATALOG") or ROOT / "certificates" / "catalog")
DATA = Path(__file__).resolve().parent / "data"
SECTIONS = ("claim", "verdict", "problem", "data", "provenance", "design")
_RATIONAL = re.compile(r"-?[0-9]+(/[0-9]+)?")


# ---------------------------------------------------------------- documents

@functools.lru_cache(maxsize=None)
def _catalog_text(name: str) -> str:
    return (CATALOG / f"{name}.json").read_text(encoding="utf-8")


def catalog(name: str) -> dict:
    """A fresh parsed copy of certificates/catalog/<name>.json."""
    return json.loads(_catalog_text(name))


@functools.lru_cache(maxsize=None)
def catalog_report(name: str):
    """The checker's report on the unmutated catalog certificate (checked once per session)."""
    return check_document(json.loads(_catalog_text(name)))


def valid_catalog(name: str) -> dict:
    """A fresh copy of a catalog certificate that the checker accepts as it is: every forgery starts
    from a valid certificate (else a rejection would prove nothing)."""
    report = catalog_report(name)
    assert report.valid, f"{name} is not valid before any mutation: {report.reasons[:3]}"
    return catalog(name)


def catalog_names() -> list:
    return sorted(p.name[:-len(".json")] for p in CATALOG.glob("*.json"))


def reseal(doc: dict) -> dict:
    """The document without its old seal, sealed again (what a forger hands to ``kinecert recheck``)."""
    body = copy.deepcopy(doc)
    body.pop("sha256", None)
    return canonical.seal(body)


def recheck(doc: dict):
    return check_document(reseal(doc))


def is_rational(value) -> bool:
    if not isinstance(value, str) or _RATIONAL.fullmatch(value) is None:
        return False
    try:
        canonical.parse_rational(value, canonical=True)
    except ValueError:
        return False
    return True


def q(value) -> Fraction:
    return canonical.parse_rational(value)


def rt(value) -> str:
    return canonical.rational_text(value)


# ---------------------------------------------------------------- the mutation generator

def field_label(path: tuple) -> str:
    """The field a path belongs to, for the counts: list indices collapsed to [*], at most 3 keys deep."""
    out, keys = [], 0
    for p in path:
        if isinstance(p, int):
            if out and not out[-1].endswith("[*]"):
                out[-1] += "[*]"
            continue
        if keys == 3:
            break
        out.append(p)
        keys += 1
    return ".".join(out)


def _get(doc, path):
    node = doc
    for p in path:
        node = node[p]
    return node


def _sample(n: int, key: str, limit: int, extra: int) -> list:
    """All indices of a short list; first, middle, last and ``extra`` seeded random ones of a long one."""
    if n <= limit:
        return list(range(n))
    rng = random.Random(key)
    picks = {0, n // 2, n - 1} | {rng.randrange(n) for _ in range(extra)}
    return sorted(picks)


def _names(doc) -> list:
    problem = doc.get("problem")
    if isinstance(problem, dict):
        return list(problem.get("variables", [])) + list(problem.get("parameters", []))
    return []


def _poly(value, names):
    if not isinstance(value, str) or is_rational(value):
        return None
    try:
        return canonical.parse_polynomial(value, names)
    except ValueError:
        return None


_SWAPS = {"PROVED": "REFUTED", "REFUTED": "PROVED", "rad": "deg", "deg": "rad", "max": "min", "min": "max",
          "x": "y", "y": "x", "all": "any", "natural": "centred", "centred": "natural"}


def _string_alternatives(value: str, path: tuple, doc) -> list:
    out = []
    if value in _SWAPS:
        out.append(_SWAPS[value])
    names = _names(doc)
    if value in names and len(names) > 1:
        out.append(next(n for n in names if n != value))
    out.append(value + "x")
    out.append("")
    return out


def _ops(value, path: tuple, doc) -> list:
    """(description, new value or _DELETE) for one node."""
    ops = []
    if len(path) > 1:
        ops.append(("delete", _DELETE))
    if isinstance(value, bool):
        ops.append(("flip", not value))
    elif isinstance(value, int):
        ops += [("+1", value + 1), ("-1", value - 1)]
    elif value is None:
        ops += [("null->'0'", "0"), ("null->'1'", "1")]
    elif isinstance(value, str):
        if is_rational(value):
            v = q(value)
            ops.append(("+small", rt(v + (abs(v) + 1) / 2 ** 30)))
            ops.append(("-small", rt(v - (abs(v) + 1) / 2 ** 30)))
            if v:
                ops.append(("negate", rt(-v)))
            ops.append(("+1/8", rt(v + Fraction(1, 8))))
        else:
            poly = _poly(value, _names(doc))
            if poly is not None:
                names = _names(doc)
                ops.append(("+1/1024", canonical.polynomial_text(
                    list(poly.items()) + [((0,) * len(names), Fraction(1, 1024))], names)))
                ops.append(("negate", canonical.polynomial_text([(e, -c) for e, c in poly.items()], names)))
                ops.append(("double", canonical.polynomial_text([(e, 2 * c) for e, c in poly.items()], names)))
            for alt in _string_alternatives(value, path, doc):
                ops.append((f"-> {alt[:20]!r}", alt))
    elif isinstance(value, list):
        if value:
            ops.append(("duplicate first", [value[0]] + value))
            ops.append(("drop last", value[:-1]))
            if len(value) > 1 and value[0] != value[-1]:
                ops.append(("swap first/last", [value[-1]] + value[1:-1] + [value[0]]))
        else:
            ops.append(("empty -> ['0']", ["0"]))
        if len(value) == 2 and all(is_rational(v) for v in value) and q(value[0]) < q(value[1]):
            a, b = q(value[0]), q(value[1])
            m = (a + b) / 2
            ops += [("lower half", [rt(a), rt(m)]), ("upper half", [rt(m), rt(b)]),
                    ("widen", [rt(a - (b - a) / 8), rt(b + (b - a) / 8)])]
    elif isinstance(value, dict):
        ops.append(("add unknown field", dict(value, zz_unknown="1")))
    return ops


class _Delete:
    pass


_DELETE = _Delete()


def _walk(node, path: tuple, doc, limit: int, extra: int):
    yield path, node
    if isinstance(node, dict):
        for key in sorted(node):
            if key == "sha256" and node.get("format") == FORMAT:
                continue
            yield from _walk(node[key], path + (key,), doc, limit, extra)
    elif isinstance(node, list):
        for i in _sample(len(node), "/".join(map(str, path)), limit, extra):
            yield from _walk(node[i], path + (i,), doc, limit, extra)


def mutations(doc: dict, *, limit: int = 10 ** 9, extra: int = 4, sections=SECTIONS):
    """Every mutation of every field of ``sections`` (lists longer than ``limit`` sampled: first, middle,
    last and ``extra`` seeded random elements): yields (field, path, description, mutated document)."""
    for section in sections:
        if section not in doc:
            continue
        for path, value in _walk(doc[section], (section,), doc, limit, extra):
            for what, new in _ops(value, path, doc):
                yield field_label(path), path, what, apply(doc, path, new)
        if section not in ("verdict",) and section in doc:
            yield section, (section,), "delete section", apply(doc, (section,), _DELETE)


def apply(doc: dict, path: tuple, new) -> dict:
    """A copy of ``doc`` with the node at ``path`` replaced by ``new`` (or deleted), every composite part on
    the path resealed, and the document's own seal dropped (``reseal`` seals it)."""
    out = copy.copy(doc)
    chain = [out]
    node = out
    for p in path[:-1]:
        child = copy.copy(node[p])
        node[p] = child
        node = child
        chain.append(node)
    last = path[-1]
    if new is _DELETE:
        del node[last]
    else:
        node[last] = copy.deepcopy(new)
    for i in range(len(chain) - 1, 0, -1):   # reseal the nested documents (composite parts), deepest first
        part = chain[i]
        if isinstance(part, dict) and part.get("format") == FORMAT and "sha256" in part:
            sealed = canonical.seal({k: v for k, v in part.items() if k != "sha256"})
            part["sha256"] = sealed["sha256"]
    out.pop("sha256", None)
    return out


# ---------------------------------------------------------------- the oracle

class Unjustified(AssertionError):
    """The checker accepted a mutation and the oracle cannot show that what it prints is true."""


def classify(original: dict, original_report, mutated: dict, report, judge=None) -> str:
    """'rejected', 'same' or 'weaker' (see the module docstring); raises Unjustified otherwise."""
    if not report.valid:
        return "rejected"
    same = all(original.get(k) == mutated.get(k) for k in ("claim", "verdict", "design", "problem", "kind"))
    same = same and report.established == original_report.established
    referenced = REFERENCED.get(original["kind"], ())
    if same and all(_lookup(original, p) == _lookup(mutated, p) for p in referenced):
        return "same"
    if judge is not None:
        verdict = judge(original, original_report, mutated, report)
        if verdict:
            return "weaker"
    raise Unjustified(f"accepted, and the oracle cannot show the sentence true: {report.established!r} "
                      f"(claim {mutated.get('claim')!r}, verdict {mutated.get('verdict')!r})")


_MISSING = object()


def _lookup(doc, dotted: str):
    node = doc
    for key in dotted.split("."):
        if not isinstance(node, dict) or key not in node:
            return _MISSING
        node = node[key]
    return node


# The data each kind's sentence refers to (by name, e.g. "data.box"): a change there changes what the
# sentence states even when its text is the same (numbers are printed rounded). The design kinds' sentences
# name the design and the claim only, and print their figures (judged by ``judge_design``).
REFERENCED = {
    "krawczyk": ("data.box", "data.parameters"),
    "exclusion": ("data.box", "data.parameters"),
    "paving": ("data.domain", "data.parameters"),
    "branch": ("data.range", "data.parameter", "data.parameter_values", "data.pieces"),
    "range-bound": ("data.box", "data.bound", "data.polynomial", "data.sense"),
    "identity": ("data",),
    "rank": ("data.matrix",),
    "separation": ("data.domain", "data.parameters", "data.seeds"),
    "merge": ("data.domain", "data.parameters", "data.seeds"),
    "composite": ("data.parts",),
    "branch-max": ("data.bound", "data.range", "data.line"),
    "tower-norm": ("data.line",),
}


class Tally:
    """Counts per (kind, field, outcome), for the table of tests/README.md."""

    def __init__(self):
        self.counts = defaultdict(Counter)
        self.judged = []

    def add(self, kind: str, field: str, outcome: str, note: str | None = None):
        self.counts[(kind, field)][outcome] += 1
        if note:
            self.judged.append(note)

    def table(self, depth: int = 2) -> str:
        """The counts per kind and per field (the field cut to ``depth`` keys: data.branch, claim.range, ...)."""
        merged = defaultdict(Counter)
        for (kind, field), c in self.counts.items():
            merged[(kind, ".".join(field.split(".")[:depth]))].update(c)
        lines = ["| kind | field | mutations | rejected | accepted, same sentence | accepted, weaker sentence |",
                 "| --- | --- | --- | --- | --- | --- |"]
        for (kind, field), c in sorted(merged.items()):
            lines.append(f"| {kind} | `{field}` | {sum(c.values())} | {c['rejected']} | {c['same']} | {c['weaker']} |")
        return "\n".join(lines)

    def summary(self) -> str:
        """One row per kind, one column per section: mutations (rejected / same / weaker)."""
        merged = defaultdict(Counter)
        for (kind, field), c in self.counts.items():
            merged[(kind, field.split(".")[0].split("[")[0])].update(c)
        return summary_table(merged)

    def totals(self) -> dict:
        out = defaultdict(Counter)
        for (kind, _), c in self.counts.items():
            out[kind].update(c)
        return out


def summary_table(counts: dict) -> str:
    """``counts``: {(kind, section): Counter} -> a markdown table, one row per kind, one column per section,
    each cell "mutations: rejected / same / weaker"."""
    merged = defaultdict(Counter)
    for (kind, section), c in counts.items():
        merged[(kind, section)].update(c)
        merged[(kind, "all")].update(c)
    cols = [c for c in SECTIONS if any(k[1] == c for k in merged)] + ["all"]
    lines = ["| kind | " + " | ".join(cols) + " |", "| --- |" + " --- |" * len(cols)]
    for kind in sorted({k for k, _ in merged}):
        cells = []
        for col in cols:
            c = merged.get((kind, col))
            cells.append("" if not c else f"{sum(c.values())}: {c['rejected']} / {c['same']} / {c['weaker']}")
        lines.append(f"| {kind} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
