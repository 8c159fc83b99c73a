"""The same seeds give the same trials as the reference file (written before the redesign).

A closed-loop comparison of whole runs cannot hold across machines: the simulator maps a pose
change of 1e-17 to a different grasp (measured: one ULP of NumPy's AVX-512 arithmetic in a
proposal turned a later trial's y from 0.49 into 0.83), and every later proposal follows that
y. So each layer is replayed against the pinned data on its own: the reference poses executed
and scored give the reference components, the optimizer told the reference history proposes
the reference's next poses, and the top grasp lifts as pinned. Floating-point values agree to
1e-9 (rounding differences of SIMD and BLAS kernels are 1e-15; a change of behaviour moves
them by far more), discrete ones exactly; proposals to :data:`PROPOSAL_TOLERANCE`, as the
acquisition polish that ends them stops on a relative decrease of 2.2e-9 (``box_newton``'s
``ftol``), which lets a rounding difference move its end point further (measured on an AMD
EPYC without AVX-512: the seventh free_mustard proposal 2.9e-8 from the pinned one, the
later ones 1e-13; a change of the search moves proposals by millimetres).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest
from reference_runs import CASES, REFERENCE, case_config, top_grasp

from graspbo.optimize import GraspProblem
from graspbo.optimize.problem import make_optimizer

pytestmark = pytest.mark.slow

TOLERANCE = 1e-9
#: How far a proposal (metres, radians) may be from the pinned one: 1 micrometre.
PROPOSAL_TOLERANCE = 1e-6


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
        np.testing.assert_allclose(actual, expected, rtol=0.0, atol=TOLERANCE, err_msg=where)
    else:
        assert actual == expected, where


def _reference(name: str) -> dict[str, Any]:
    reference: dict[str, Any] = json.loads(REFERENCE.read_text())[name]
    return reference


@pytest.mark.parametrize("name", sorted(CASES))
def test_reference_poses_score_as_pinned(name: str) -> None:
    trials = _reference(name)["trials"]
    with GraspProblem(case_config(CASES[name])) as problem:
        for i, trial in enumerate(trials):
            point = problem.evaluate(np.array(trial["x"]))
            _assert_same(point.evaluation.y, trial["y"], f"{name}.trials[{i}].y")
            _assert_same(point.evaluation.as_dict(), trial["components"],
                         f"{name}.trials[{i}].components")


@pytest.mark.parametrize("name", sorted(CASES))
def test_optimizer_told_the_reference_history_proposes_its_poses(name: str) -> None:
    trials = _reference(name)["trials"]
    config = case_config(CASES[name])
    with GraspProblem(config) as problem:
        optimizer = make_optimizer(config.search, problem.pose_space)
        for i, trial in enumerate(trials):
            x = optimizer.ask()
            np.testing.assert_allclose(x, trial["x"], rtol=0.0, atol=PROPOSAL_TOLERANCE,
                                       err_msg=f"{name}.trials[{i}].x")
            optimizer.tell(np.array(trial["x"]), trial["y"])


@pytest.mark.parametrize("name", sorted(CASES))
def test_top_grasp_lifts_as_pinned(name: str) -> None:
    expected = _reference(name)["top_grasp"]
    with GraspProblem(case_config(CASES[name])) as problem:
        actual = top_grasp(problem)
    _assert_same(actual, expected, f"{name}.top_grasp")
