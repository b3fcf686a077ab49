"""The outward step of the batched screens (verify/solve/outward_np.py): the same bits as numpy.nextafter
on both of its paths (NaN excepted, which becomes the infinite bound), on special values and random floats."""

from __future__ import annotations

import numpy as np
import pytest

from kinecert.verify.solve.outward_np import _INT_PATH_FROM, down, up

SPECIAL = [0.0, -0.0, np.inf, -np.inf, np.nan, -np.nan, 5e-324, -5e-324, 2.2250738585072014e-308,
           -2.2250738585072014e-308, 2.225073858507201e-308, np.finfo(float).max, -np.finfo(float).max, 1.0, -1.0,
           0.5, -0.5, 1.0 - 2 ** -53, 2.0 ** 1023, -(2.0 ** -1022)]


def samples(size: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(size) * 10.0 ** rng.integers(-320, 308, size)
    bits = rng.integers(-2 ** 63, 2 ** 63 - 1, size, dtype=np.int64).view(np.float64)   # any pattern
    x[: size // 3] = bits[: size // 3]
    x[: len(SPECIAL)] = SPECIAL
    # NaN patterns next to a float (a stepped NaN pattern must not become one): +-max payload, signalling
    x[len(SPECIAL): len(SPECIAL) + 4] = np.array([0x7FFFFFFFFFFFFFFF, -1, 0x7FF0000000000001, -0x000FFFFFFFFFFFFF],
                                                 dtype=np.int64).view(np.float64)
    return x


def reference(x: np.ndarray, direction: float) -> np.ndarray:
    out = np.nextafter(x, direction)
    out[np.isnan(x)] = direction
    return out


@pytest.mark.parametrize("size", [len(SPECIAL) + 4, _INT_PATH_FROM - 1, _INT_PATH_FROM, 5000])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_up_and_down_are_nextafter(size, seed):
    x = samples(size, seed)
    for step, direction in ((up, np.inf), (down, -np.inf)):
        got = step(x.copy())
        assert got.view(np.int64).tolist() == reference(x, direction).view(np.int64).tolist()


def test_a_step_is_in_place_and_strictly_outward():
    x = np.linspace(-3.0, 3.0, 2 * _INT_PATH_FROM)
    y = x.copy()
    assert up(y) is y and np.all(y > x)
    z = x.copy()
    assert down(z) is z and np.all(z < x)


def test_views_take_the_nextafter_path():
    x = samples(4 * _INT_PATH_FROM, 3).reshape(4, -1)
    view = x.copy()[:, ::2]
    assert up(view).view(np.int64).tolist() == reference(x[:, ::2], np.inf).view(np.int64).tolist()
