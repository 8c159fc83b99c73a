"""The same seeds give the same trials as the reference file (written before the redesign)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from reference_runs import CASES, REFERENCE, run_case

pytestmark = pytest.mark.slow


def _assert_same(actual: object, expected: object, where: str) -> None:
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and set(actual) == set(expected), where
        for key in expected:
            _assert_same(actual[key], expected[key], f"{where}.{key}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), where
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            _assert_same(a, e, f"{where}[{i}]")
    elif isinstance(expected, float) and not isinstance(actual, bool):
        assert isinstance(actual, int | float), where
        np.testing.assert_allclose(actual, expected, rtol=0.0, atol=1e-12, err_msg=where)
    else:
        assert actual == expected, where


@pytest.mark.parametrize("name", sorted(CASES))
def test_seeded_run_matches_reference(name: str) -> None:
    expected = json.loads(REFERENCE.read_text())[name]
    _assert_same(run_case(CASES[name]), expected, name)
