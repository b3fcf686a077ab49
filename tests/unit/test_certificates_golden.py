"""The golden certificate corpus: valid ones check, invalid ones fail for the stated reason,
malformed ones are refused as unreadable; and the committed files are exactly what
tests/golden/make_golden.py writes (so the same proof always gives the same bytes)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from kinecert.certificates.check import check_file

GOLDEN = Path(__file__).resolve().parents[1] / "golden"
SIDECAR = "expected_reasons.json"


def _corpus(sub: str) -> list:
    return sorted(p for p in (GOLDEN / sub).glob("*.json") if p.name != SIDECAR)


def _expected(sub: str) -> dict:
    return json.loads((GOLDEN / sub / SIDECAR).read_text(encoding="utf-8"))


def test_every_corpus_file_has_an_expectation():
    for sub in ("invalid", "malformed"):
        assert {p.name for p in _corpus(sub)} == set(_expected(sub)), sub
    assert len(_corpus("valid")) >= 5


@pytest.mark.parametrize("path", _corpus("valid"), ids=lambda p: p.stem)
def test_valid_certificates_check(path):
    report = check_file(path)
    assert report.valid, report.reasons
    assert not report.unreadable and report.reasons == []


@pytest.mark.parametrize("path", _corpus("invalid"), ids=lambda p: p.stem)
def test_invalid_certificates_are_rejected_for_the_stated_reason(path):
    report = check_file(path)
    expected = _expected("invalid")[path.name]
    assert not report.valid and not report.unreadable, report
    assert any(expected in reason for reason in report.reasons), report.reasons


@pytest.mark.parametrize("path", _corpus("malformed"), ids=lambda p: p.stem)
def test_malformed_certificates_are_unreadable(path):
    report = check_file(path)
    expected = _expected("malformed")[path.name]
    assert report.unreadable and not report.valid, report
    assert any(expected in reason for reason in report.reasons), report.reasons


def test_corpus_is_reproducible_byte_for_byte(tmp_path):
    from golden_builders import B

    written = B.write_corpus(tmp_path)
    for sub in ("valid", "invalid", "malformed"):
        fresh = sorted(p.name for p in (tmp_path / sub).iterdir())
        committed = sorted(p.name for p in (GOLDEN / sub).iterdir() if p.suffix == ".json")
        assert fresh == committed, sub
        for name in fresh:
            assert (tmp_path / sub / name).read_bytes() == (GOLDEN / sub / name).read_bytes(), name
    assert written
