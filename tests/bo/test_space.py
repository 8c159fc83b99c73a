"""Space: unit-cube maps and validation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from graspbo.bo import Space


@given(st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=5),
       st.lists(st.floats(1e-3, 1e3), min_size=5, max_size=5),
       st.integers(0, 2**32 - 1))
def test_unit_round_trip(lower, widths, seed):
    lo = np.array(lower)
    space = Space.box(lo, lo + np.array(widths[: lo.size]))
    u = np.random.default_rng(seed).random((4, space.dim))
    x = space.from_unit(u)
    assert np.all(x >= space.lower) and np.all(x <= space.upper)
    np.testing.assert_allclose(space.to_unit(x), u, atol=1e-9)
    np.testing.assert_array_equal(space.validate(x), x)


def test_names_and_dict_round_trip():
    space = Space.box([0, -1], [1, 1], names=["a", "b"])
    assert space.dim == 2 and space.names == ("a", "b")
    assert Space.from_dict(space.to_dict()) == space
    assert Space.box([0, 0], [1, 1]).names == ("x0", "x1")


@pytest.mark.parametrize("lower, upper, names, match", [
    ([0, 1], [1], None, "equal length"),
    ([0, 1], [1, 1], None, "lower < upper"),
    ([0, np.nan], [1, 1], None, "finite"),
    ([0, 0], [1, 1], ["a"], "names"),
    ([0, 0], [1, 1], ["a", "a"], "unique"),
    ([], [], None, "non-empty"),
])
def test_bad_boxes(lower, upper, names, match):
    with pytest.raises(ValueError, match=match):
        Space.box(lower, upper, names)


def test_validate_rejects_bad_points():
    space = Space.box([0, 0], [1, 2], names=["a", "b"])
    with pytest.raises(ValueError, match="shape"):
        space.validate([0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match="shape"):
        space.validate(np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="finite"):
        space.validate([np.nan, 0.5])
    with pytest.raises(ValueError, match=r"b = 2\.5"):
        space.validate([[0.5, 0.5], [0.5, 2.5]])
    # round-off just outside a bound is clipped, not rejected
    assert space.validate([1.0 + 1e-13, 0.0])[0] == 1.0
