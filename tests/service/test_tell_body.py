"""Issue 16: a tell's ready ``y`` is a finite number of sensible size, never a boolean."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from graspbo.service.schemas import Y_LIMIT, TellRequest


@pytest.mark.parametrize("body", [
    '{"trial": 0, "y": true}',
    '{"trial": 0, "y": false}',
    '{"trial": 0, "y": "0.5"}',
    '{"trial": true, "y": 0.5}',
    '{"trial": 0, "y": 1e9}',
    '{"trial": 0, "y": -1e9}',
    '{"trial": 0, "y": 1e308}',
    '{"trial": 0, "y": 0.5, "seconds": true}',
])
def test_booleans_strings_and_absurd_values_are_refused(body):
    with pytest.raises(ValidationError):
        TellRequest.model_validate_json(body)


@pytest.mark.parametrize("y", [0.0, 0.5, 1, -3, Y_LIMIT, -Y_LIMIT])
def test_numbers_of_any_graspbo_objective_are_accepted(y):
    assert TellRequest.model_validate_json(f'{{"trial": 3, "y": {y}}}').y == y
