"""The two paths of verify/solve/hints.py batch_inverse_float: a few small matrices are inverted in CPython
float scalars (_gauss_inverse_scalar), a larger stack by numpy elementwise arrays (_gauss_arrays). The
inverse is a preconditioner written into certificates, so both must give the same bits and the same
verdict (ok) on every matrix: singular, with NaN, with huge or exactly representable entries."""

from __future__ import annotations

import math

import numpy as np

from kinecert.verify.solve import hints


def _arrays_path(a: np.ndarray):
    with np.errstate(all="ignore"):
        finite = bool(np.all(np.isfinite(a)))
        x, ok = hints._gauss_arrays(np.where(finite, a, 1.0)[None], np.eye(len(a))[None])
        return x[0], bool(ok[0] and finite and np.all(np.isfinite(x[0])))


def _matrices(count: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n = int(rng.integers(1, 10))
        a = rng.standard_normal((n, n)) * 10.0 ** rng.integers(-6, 7, (n, 1))
        kind = rng.random()
        if kind < 0.08:
            a[:, 0] = a[:, min(1, n - 1)]           # equal columns (a pivot may round away from 0)
        elif kind < 0.12:
            a[rng.integers(n), rng.integers(n)] = math.nan
        elif kind < 0.15:
            a[:] = 0.0
        elif kind < 0.25:
            a = np.round(a)                         # exact ties between pivot candidates, zeros
        elif kind < 0.3:
            a[rng.integers(n), :] = 1e300           # overflow on the way
        yield a


def test_scalar_inverse_has_the_bits_and_verdict_of_the_array_elimination():
    checked = 0
    for a in _matrices(600, 7):
        want, want_ok = _arrays_path(a)
        got = hints._gauss_inverse_scalar(a.tolist()) if np.all(np.isfinite(a)) else None
        got_ok = got is not None and all(math.isfinite(v) for row in got for v in row)
        assert got_ok == want_ok
        if want_ok:
            assert np.array(got, dtype=np.float64).tobytes() == want.tobytes()
            checked += 1
    assert checked > 300


def test_batch_inverse_gives_the_same_bits_on_either_path():
    rng = np.random.default_rng(2)
    stack = rng.standard_normal((6, 8, 8))
    stack[1] = 0.0
    stack[4, 3, 3] = math.nan
    assert hints._scalar_inverses_cheaper(1, 8) and not hints._scalar_inverses_cheaper(6, 8)
    inv, ok = hints.batch_inverse_float(stack)           # arrays
    assert not ok[1] and not ok[4] and ok[0]
    for k in range(len(stack)):
        alone, ok_alone = hints.batch_inverse_float(stack[k:k + 1])   # scalars
        assert bool(ok_alone[0]) == bool(ok[k])
        if ok[k]:
            assert alone[0].tobytes() == inv[k].tobytes()
