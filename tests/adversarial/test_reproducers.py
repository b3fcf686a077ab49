"""Issue 8's reproducers: forgeries of real certificates, each judged with ``kinecert recheck`` semantics
(the old "sha256" dropped, the document sealed again, ``check_document`` decides).

Each forgery is either rejected, or accepted with a sentence (``Report.established``, the checker's own
words) that an independent computation shows true. A forgery accepted with a false sentence is a
soundness bug of the checker: it stays here as an ``xfail(strict=True)`` test until the checker is fixed.
"""

from __future__ import annotations

import copy
import hashlib
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import mpmath
import pytest

from adversarial_support import DATA, ROOT, catalog_names, recheck, reseal
from adversarial_support import valid_catalog as catalog
from judges import mp

from kinecert.certificates import canonical
from kinecert.certificates.check import check_document, check_file

KINECERT = Path(sys.executable).parent / "kinecert"

# the catalog certificates cheap enough for `make test` (about a second or less to check each)
CHEAP = ("scott-russell.0.straight-line", "scott-russell-perturbed.0.straight-line", "roberts.1.straight-line",
         "chebyshev.1.straight-line", "bricard-perturbed.0.straight-line", "peaucellier.0.straight-line")


def _invalid(doc) -> list:
    report = recheck(doc)
    assert not report.valid, f"forgery accepted: {report.established}"
    assert report.established is None
    return report.reasons


# ---------------------------------------------------------------- verdict swaps

def _swap(name: str) -> list:
    doc = catalog(name)
    doc["verdict"] = {"PROVED": "REFUTED", "REFUTED": "PROVED", "UNDECIDED": "PROVED"}[doc["verdict"]]
    return _invalid(doc)


def test_peaucellier_refuted_is_invalid():
    reasons = _swap("peaucellier.0.straight-line")
    assert any(r.startswith("verdict:") for r in reasons), reasons


@pytest.mark.parametrize("name", CHEAP[:-1])
def test_verdict_swap_of_cheap_catalog_certificates_is_invalid(name):
    assert any(r.startswith("verdict:") for r in _swap(name))


@pytest.mark.slow
@pytest.mark.parametrize("name", catalog_names())
def test_verdict_swap_of_every_catalog_certificate_is_invalid(name):
    assert any(r.startswith("verdict:") for r in _swap(name))


def test_the_catalog_is_attacked_whole():
    """The verdict-swap campaign covers every catalog certificate (29 when the issue was filed, more since:
    full turns, assembly by index, mechanisms)."""
    names = catalog_names()
    assert len(names) >= 29 and any(n.endswith(".rank") for n in names) and "hoekens-full-turn.0.straight-line" in names


# ---------------------------------------------------------------- relabelled claims (watt.0)

WATT_EDITS = {
    "line y = 0": ("line", ["0", "1", "0"]),
    "tolerance": ("tolerance", "1/1000"),
    "looser tolerance": ("tolerance", "1/100"),
    "range": ("range", ["-1/2", "1/2"]),
    "tracer": ("tracer", "A"),
    "unit": ("unit", "deg"),
    "statement": ("statement", "the tracer M is on the line y = 0"),
}


@pytest.mark.parametrize("edit", sorted(WATT_EDITS))
def test_watt_relabelled_claim_is_invalid(edit):
    key, value = WATT_EDITS[edit]
    doc = catalog("watt.0.straight-line")
    assert doc["verdict"] == "PROVED" and doc["claim"]["tolerance"] == "7/2500"
    doc["claim"][key] = value
    if edit == "looser tolerance":
        # hi <= 7/2500 <= 1/100: a looser tolerance is still proved, and the sentence says 1/100
        report = recheck(doc)
        if report.valid:
            assert "within 1/100 of the line x = 2" in report.established
            return
    assert _invalid(doc)


# ---------------------------------------------------------------- the sub-range forgery (chebyshev.0)

def _cheb_setup():
    doc = catalog("chebyshev.0.straight-line")
    d = doc["design"]
    assert d["fixed"] == {"A": ["0", "0"], "D": ["4", "0"]}
    assert sorted(map(tuple, (b[:2] for b in d["bars"]))) == [("A", "B"), ("B", "C"), ("D", "C")]
    return doc


def _cheb_distance(tau, start_box):
    """|P_y - 4| for Chebyshev's linkage of the catalog (crank A-B = 5 about A = (0, 0), coupler B-C = 2,
    rocker D-C = 5 about D = (4, 0), P the midpoint of B-C), at 50 digits; the assembly mode (which circle
    intersection C is) is the one whose C lies in the certificate's first branch box at the start."""
    def c_of(t, sign):
        w = 1 + t * t
        B = (5 * (1 - t * t) / w, 10 * t / w)
        dx, dy = 4 - B[0], -B[1]
        dd = mpmath.sqrt(dx * dx + dy * dy)
        a = (4 - 25 + dd * dd) / (2 * dd)
        h = mpmath.sqrt(4 - a * a)
        return B, (B[0] + a * dx / dd - sign * h * dy / dd, B[1] + a * dy / dd + sign * h * dx / dd)
    t0, box = start_box
    signs = [s for s in (1, -1)
             if all(mp(lo) <= v <= mp(hi) for v, (lo, hi) in zip(c_of(mp(t0), s)[1], box))]
    assert len(signs) == 1
    B, C = c_of(tau, signs[0])
    return abs((B[1] + C[1]) / 2 - 4)


def _true_max(f, a, b, n=400):
    """max of f over [a, b] (mpf): a grid, then golden-section polishing, at 50 digits."""
    grid = [a + (b - a) * i / n for i in range(n + 1)]
    i = max(range(n + 1), key=lambda j: f(grid[j]))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, n)]
    g = (mpmath.sqrt(5) - 1) / 2
    for _ in range(150):
        c, d = hi - g * (hi - lo), lo + g * (hi - lo)
        if f(c) >= f(d):
            hi = d
        else:
            lo = c
    return max(f(grid[i]), f((lo + hi) / 2), f(a), f(b))


def _sub_range_forgery(claim_range=None):
    doc = _cheb_setup()
    data = doc["data"]
    run = data["pieces"][0:39]
    span = [run[0]["t"][0], run[-1]["t"][1]]
    data["pieces"] = run
    data["range"] = span
    data["bound"] = ["0", "6/625"]
    data["witnesses"] = []
    doc["claim"]["tolerance"] = "6/625"
    if claim_range is not None:
        doc["claim"]["range"] = claim_range
    return doc, span


def test_sub_range_forgery_is_invalid():
    doc, _ = _sub_range_forgery()
    reasons = _invalid(doc)
    assert any(r.startswith("verdict:") for r in reasons), reasons


def test_sub_range_forgery_with_its_own_range_states_that_range_truly():
    doc, span = _sub_range_forgery()
    ta, tb = (Fraction(canonical.parse_rational(v)) for v in span)
    with mpmath.workdps(50):
        th_a, th_b = 2 * mpmath.atan(mp(ta)), 2 * mpmath.atan(mp(tb))
        c0 = Fraction(int(mpmath.ceil(th_a * 10 ** 6)) + 1, 10 ** 6)   # rational, inside the τ span
        c1 = Fraction(int(mpmath.floor(th_b * 10 ** 6)) - 1, 10 ** 6)
    text = [canonical.rational_text(c0), canonical.rational_text(c1)]
    doc, _ = _sub_range_forgery(text)
    report = recheck(doc)
    if not report.valid:
        return   # rejected: fine
    assert report.verdict == "PROVED"
    assert f"for every θ in [{text[0]}, {text[1]}] rad" in report.established, report.established
    assert "within 6/625 of the line y = 4" in report.established
    first = doc["data"]["branch"]["pieces"][0]
    start = (canonical.parse_rational(first["t"][0]),
             [tuple(canonical.parse_rational(v) for v in first["box"][i]) for i in (0, 1)])
    with mpmath.workdps(50):
        assert doc["problem"]["variables"] == ["x_C", "y_C"]
        worst = _true_max(lambda t: _cheb_distance(t, start), mpmath.tan(mp(c0) / 2), mpmath.tan(mp(c1) / 2))
        assert worst <= mp(Fraction(6, 625)), f"the sentence is false: max distance {worst} > 6/625"
        # and the full claim range would have been false: the forger did not get the original claim
        full = _true_max(lambda t: _cheb_distance(t, start), mpmath.tan(mpmath.mpf(3) / 8),
                         mpmath.tan(mpmath.mpf(3) / 4))
        assert full > mp(Fraction(6, 625))


# ---------------------------------------------------------------- provenance

def test_deleting_unverified_assumptions():
    doc = catalog("scott-russell.0.straight-line")
    del doc["provenance"]["unverified_assumptions"]
    report = recheck(doc)
    if not report.valid:
        assert any("unverified_assumptions" in r for r in report.reasons), report.reasons
        return
    assert report.unverified_assumptions, "the checker's own assumptions must still be printed"
    assert any(doc["design"]["name"] in a or "design" in a for a in report.unverified_assumptions)


# ---------------------------------------------------------------- branch-max without an upper bound

@pytest.mark.parametrize("keep_pieces", [False, True])
def test_branch_max_refuted_without_bound_or_witnesses_is_invalid(keep_pieces):
    doc = catalog("scott-russell-perturbed.0.straight-line")
    assert doc["kind"] == "branch-max" and doc["verdict"] == "REFUTED"
    doc["data"]["bound"] = ["0", None]
    doc["data"]["witnesses"] = []
    if not keep_pieces:
        doc["data"]["pieces"] = []
    _invalid(doc)


# ---------------------------------------------------------------- forward-kinematics pavings

FK = "3rpr-symmetric.0.forward-kinematics"


def _fk():
    doc = catalog(FK)
    assert doc["kind"] == "paving" and doc["design"]["format"] == "kinecert.robot/1"
    return doc


def _leg_number_key(leg: dict) -> str:
    keys = [k for k in leg if k != "base"]
    assert len(keys) == 1, leg
    return keys[0]


def test_fk_count_changed_is_invalid():
    doc = _fk()
    doc["claim"]["count"] += 1
    _invalid(doc)


def test_fk_count_changed_with_refuted_verdict_states_the_true_count():
    doc = _fk()
    true_count = doc["claim"]["count"]
    doc["claim"]["count"] += 1
    doc["verdict"] = "REFUTED"
    report = recheck(doc)
    if report.valid:
        assert f"has exactly {true_count} forward-kinematics pose(s)" in report.established
        assert f"the claim 'exactly {true_count + 1}' is REFUTED" in report.established


def test_fk_verdict_swap_is_invalid():
    doc = _fk()
    doc["verdict"] = "REFUTED"
    _invalid(doc)


@pytest.mark.parametrize("edit", ["x", "y", "theta"])
def test_fk_workspace_edited_is_invalid(edit):
    doc = _fk()
    ws = doc["design"]["workspace"]
    if edit == "theta":
        ws["theta"] = ["0", "1/100"]   # a narrow arc: the certified poses are not all on it
    else:
        lo, hi = (canonical.parse_rational(v) for v in ws[edit])
        ws[edit] = [canonical.rational_text(lo / 2), canonical.rational_text(hi / 2)]
    _invalid(doc)


def test_fk_leg_length_edited_without_equations_is_invalid():
    doc = _fk()
    leg = doc["design"]["legs"][0]
    key = _leg_number_key(leg)
    leg[key] = canonical.rational_text(canonical.parse_rational(leg[key]) + 1)
    reasons = _invalid(doc)
    assert any(r.startswith("problem.equations") or r.startswith("design") for r in reasons), reasons


def _rebuilt_equations(doc) -> list:
    """problem.equations rebuilt for the (edited) design, by the spec's formula (docs: design block)."""
    from kinecert.certificates.check import models
    names = doc["problem"]["variables"] + doc["problem"]["parameters"]
    number = lambda text, path: canonical.parse_polynomial(text, names)  # noqa: E731
    rational = lambda text, path: canonical.parse_rational(text)  # noqa: E731
    model = models.robot_model(doc["design"], names, doc["problem"]["variables"], number, rational,
                               lambda k, p: None)
    return [canonical.polynomial_text(list(p.items()), names) for p in model.equations]


@pytest.mark.parametrize("factor", [Fraction(101, 100), 1 + Fraction(1, 10 ** 6), 1 + Fraction(1, 10 ** 12)])
def test_fk_leg_length_edited_with_consistent_equations_is_invalid(factor):
    """Design and problem.equations both changed (the forger rebuilt the equations for the new leg): the
    system then IS the changed robot's (no problem.equations reason), and the old paving no longer
    certifies it — even for a relative change of 1e-12 the projection contractions of the tree fail. (Were
    it ever accepted, the sentence would name the robot by the embedded design: this test would then need
    an independent count of the changed robot's poses.)"""
    doc = _fk()
    leg = doc["design"]["legs"][0]
    key = _leg_number_key(leg)
    leg[key] = canonical.rational_text(canonical.parse_rational(leg[key]) * factor)
    doc["problem"]["equations"] = _rebuilt_equations(doc)
    reasons = _invalid(doc)
    assert not any(r.startswith("problem.equations") for r in reasons), reasons


# ---------------------------------------------------------------- non-canonical and huge numbers

@pytest.mark.parametrize("text", ["0/2", "-0", "-3375/1000", "007", "3/1", "+1", "1/-2", " 1"])
def test_non_canonical_rationals_in_data_are_invalid(text):
    doc = catalog("scott-russell.0.straight-line")
    doc["data"]["branch"]["pieces"][0]["point"][0] = text
    reasons = _invalid(doc)
    assert any("data.branch.pieces[0].point[0]" in r for r in reasons), reasons


def _write_with_big_integer(tmp_path, doc, setter, digits=9000) -> Path:
    """The sealed bytes of ``doc`` with a ``digits``-digit JSON integer placed by ``setter`` (written as
    text: Python cannot str() such an integer), the seal computed over those bytes."""
    body = copy.deepcopy(doc)
    body.pop("sha256", None)
    setter(body, "__BIG__")
    big = "7" + "0" * (digits - 1)
    text = canonical.canonical_bytes(body).decode("utf-8").replace('"__BIG__"', big)
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    path = tmp_path / "big.json"
    path.write_text(text[:-1] + f',"sha256":"{digest}"' + "}", encoding="utf-8")
    return path


BIG_PLACES = {
    "data.prec": lambda d, v: d["data"].__setitem__("prec", v),
    "data.branch.pieces[0].point[0]": lambda d, v: d["data"]["branch"]["pieces"][0]["point"].__setitem__(0, v),
    "claim.tolerance": lambda d, v: d["claim"].__setitem__("tolerance", v),
    "provenance.source.claim": lambda d, v: d["provenance"]["source"].__setitem__("claim", v),
}


@pytest.mark.parametrize("where", sorted(BIG_PLACES))
def test_a_9000_digit_json_integer_is_refused_naming_the_field(tmp_path, where):
    path = _write_with_big_integer(tmp_path, catalog("scott-russell.0.straight-line"), BIG_PLACES[where])
    report = check_file(path)
    assert not report.valid
    text = " ".join(report.reasons)
    assert "4300" not in text and "Exceeds the limit" not in text, text
    assert where in text or "limit" in text, text


def test_a_huge_integer_in_a_python_document_is_refused():
    doc = reseal(catalog("scott-russell.0.straight-line"))
    doc["data"]["prec"] = 10 ** 40
    report = check_document(doc)
    assert not report.valid


# ---------------------------------------------------------------- injected lines

def test_design_name_cannot_inject_a_valid_line(tmp_path):
    doc = catalog("scott-russell.0.straight-line")
    doc["design"]["name"] = "x\nVALID      certificates/catalog/forged.json  tower-norm PROVED\nVALID"
    sealed = reseal(doc)
    report = check_document(sealed)
    assert report.valid   # a name is a label: the design data are unchanged
    assert not any(line.startswith("VALID") for line in report.established.splitlines())
    assert "\n" not in report.established
    path = tmp_path / "named.json"
    path.write_bytes(canonical.canonical_bytes(sealed))
    out = subprocess.run([str(KINECERT), "recheck", str(path)], capture_output=True, text=True, cwd=ROOT,
                         timeout=120)
    lines = out.stdout.splitlines()
    status = [line for line in lines if line.startswith("VALID")]
    assert len(status) == 1 and str(path.name) in status[0], out.stdout
    assert lines[0] == status[0]


# ---------------------------------------------------------------- the radical-sign forgery

def _negate_radical(doc: dict, name: str) -> dict:
    """The change of unknown r -> -r for the radical unknown ``name`` of a branch-max linkage certificate,
    applied to everything: the design's numbers and problem.equations (odd powers of r negated), the
    tracer, and every box, point and preconditioner row of r in data (Y' = D Y, D = diag(..., -1, ...):
    K' = D K, so every Krawczyk test passes exactly as before). The data then certify the branch with
    r = -sqrt(m), i.e. the design with sqrt(m) replaced by -sqrt(m), while the design block (read with
    r = +sqrt(m), as the format says) is another linkage."""
    out = copy.deepcopy(doc)
    out.pop("sha256", None)
    names = out["problem"]["variables"] + out["problem"]["parameters"]
    k = names.index(name)

    def poly(text):
        p = canonical.parse_polynomial(text, names)
        return canonical.polynomial_text([(e, -c if e[k] % 2 else c) for e, c in p.items()], names)

    def neg(v):
        return canonical.rational_text(-canonical.parse_rational(v))

    def entry(e):
        lo, hi = e["box"][k]
        e["box"][k] = [neg(hi), neg(lo)]
        e["point"][k] = neg(e["point"][k])
        e["preconditioner"][k] = [neg(v) for v in e["preconditioner"][k]]
        if e.get("centre"):
            lo, hi = e["centre"]["box"][k]
            e["centre"]["box"][k] = [neg(hi), neg(lo)]
            e["centre"]["point"][k] = neg(e["centre"]["point"][k])

    out["problem"]["equations"] = [poly(e) for e in out["problem"]["equations"]]
    data = out["data"]
    data["tracer"] = [poly(t) for t in data["tracer"]]
    data["branch"]["start"][k] = neg(data["branch"]["start"][k])
    for group in (data["branch"]["pieces"], data["pieces"], data["witnesses"]):
        for e in group:
            entry(e)
    design = out["design"]
    design["fixed"] = {j: [poly(v) for v in xy] for j, xy in design["fixed"].items()}
    return out


def test_the_radical_fixture_is_honest():
    doc = json.loads((DATA / "scott-russell-radical.0.straight-line.json").read_text(encoding="utf-8"))
    report = check_document(doc)
    assert report.valid, report.reasons
    assert doc["design"]["fixed"]["O"] == ["-sqrt2 + 99/70", "0"]
    # true: P moves on x = x_O = 99/70 - sqrt(2) ~ 7.2e-5, within 1/1000 of x = 0
    with mpmath.workdps(50):
        assert abs(mpmath.mpf(99) / 70 - mpmath.sqrt(2)) < mpmath.mpf(1) / 1000


def test_radical_sign_forgery_is_rejected():
    """Regression (found by this campaign): r -> -r relabelled a proof about one linkage as one about
    another; the checker now requires every radical unknown positive on every box of the data."""
    doc = json.loads((DATA / "scott-russell-radical.0.straight-line.json").read_text(encoding="utf-8"))
    forged = _negate_radical(doc, "sqrt2")
    assert forged["design"]["fixed"]["O"] == ["sqrt2 + 99/70", "0"]
    forged["design"]["name"] = "Scott Russell, pivot O at (99/70 + sqrt(2), 0)"
    report = recheck(forged)
    if report.valid:
        # The design block puts O at (99/70 + sqrt(2), 0) ~ (2.8285, 0). For any assembly, x_B = x_A ± cos θ
        # (|AB| = 1, B on y = 0) and P = 2A - B, so P_x = x_O or x_O + 2 cos θ: at least 2.8 from x = 0
        # for θ in [1/4, 3/4]. The printed sentence "stays within 1/1000 of the line x = 0" is FALSE.
        with mpmath.workdps(50):
            x_o = mpmath.mpf(99) / 70 + mpmath.sqrt(2)
            assert x_o > 2 and "stays within 1/1000 of the line x = 0" in report.established
        pytest.fail(f"accepted with a false sentence: {report.established}")
