"""Shared test configuration: hypothesis profiles, the `slow` marker, and a guard on flint's global precision.

Profiles (choose with the environment variable HYPOTHESIS_PROFILE, default "dev"):
- dev: random examples (a fresh search each run), the example database on, no deadline;
- ci:  derandomized (the same examples on every run and machine), no database, no deadline, fewer
       examples, so `make test` is reproducible and stays within a few minutes on 2 cores;
- thorough: ten times dev's examples, for a bug hunt by hand.
Tests that are expensive per example scale their own max_examples from the loaded profile
(``settings.default.max_examples``), so both profiles keep their proportions.
"""

from __future__ import annotations

import os

import pytest
from flint import ctx
from hypothesis import HealthCheck, settings

settings.register_profile(
    "dev",
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "ci",
    max_examples=30,
    derandomize=True,
    deadline=None,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "thorough",  # a bug hunt: HYPOTHESIS_PROFILE=thorough pytest tests/properties
    max_examples=600,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


def pytest_configure(config):
    markers = config.getini("markers")
    if not any(str(m).startswith("slow") for m in markers):
        config.addinivalue_line("markers", "slow: long campaigns, deselected by default; run with `make test-slow`")


def _leak_message(saved: int, leaked: int, where: str) -> str:
    return (f"flint.ctx.prec was {saved} bits before {where} and {leaked} after it: "
            f"set precision with workprec(...) only")


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    """The test body itself fails (not only its teardown) when it leaves ``ctx.prec`` changed."""
    saved = ctx.prec
    try:
        result = yield
    except BaseException:  # the test failed anyway: restore quietly and report its own failure
        ctx.prec = saved
        raise
    leaked = ctx.prec
    if leaked != saved:
        ctx.prec = saved
        raise AssertionError(_leak_message(saved, leaked, "the test"))
    return result


@pytest.fixture(autouse=True)
def _flint_precision_guard():
    """Save flint's process-global ``ctx.prec`` and restore it after the test; a change left by a fixture
    errors the test (a change left by the test body fails it, see pytest_runtest_call).

    verify/README.md: precision is explicit; ``ctx.prec`` may be set only inside a context manager
    (``kinecert.verify.arith.precision.workprec``), so no test can leak a precision into the next one.
    """
    saved = ctx.prec
    yield
    leaked = ctx.prec  # a leak of the test body was already failed (and undone) by pytest_runtest_call
    if leaked != saved:
        ctx.prec = saved
        pytest.fail(_leak_message(saved, leaked, "the test's fixtures ran"), pytrace=False)
