"""The benchmark's ask/tell adapters: unit-cube points, seeded reproducibility, real progress."""

from __future__ import annotations

import numpy as np
import pytest

from peers import OPTIMIZERS


def sphere(u: np.ndarray) -> float:
    """A maximization problem with its optimum 0 at (0.3, 0.7, ...)."""
    target = np.resize([0.3, 0.7], u.size)
    return -float(np.sum((u - target) ** 2))


def run(key: str, dim: int, n: int, seed: int, n_init: int = 5) -> tuple[np.ndarray, np.ndarray]:
    optimizer = OPTIMIZERS[key].make(dim, seed=seed, n_init=n_init)
    points, values = [], []
    for _ in range(n):
        u = optimizer.ask()
        y = sphere(u)
        optimizer.tell(u, y)
        points.append(u)
        values.append(y)
    return np.array(points), np.array(values)


def available(key: str) -> str:
    missing = OPTIMIZERS[key].missing()
    if missing:
        pytest.skip(f"{key} needs {', '.join(missing)} (the compare extra)")
    return key


FAST = ["bo-ml2", "random", "sobol", "cma-es", "tpe", "optuna-gp"]


@pytest.mark.parametrize("key", FAST)
def test_points_lie_in_the_unit_cube_and_repeat_with_the_seed(key):
    available(key)
    first, _ = run(key, 3, 12, seed=4)
    again, _ = run(key, 3, 12, seed=4)
    other, _ = run(key, 3, 12, seed=5)
    assert first.shape == (12, 3)
    assert np.all((first >= 0.0) & (first <= 1.0))
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first, other)


def test_cma_es_converges_on_a_sphere():
    available("cma-es")
    points, values = run("cma-es", 2, 160, seed=0)
    assert values.max() > -1e-4
    # it follows its population: the last points crowd around the optimum, the first do not
    target = np.array([0.3, 0.7])
    assert np.linalg.norm(points[-8:] - target, axis=1).max() < 0.05
    assert np.linalg.norm(points[:8] - target, axis=1).max() > 0.1


def test_tpe_beats_its_own_start_up_phase():
    available("tpe")
    _, values = run("tpe", 2, 60, seed=1, n_init=10)
    assert values[10:].max() > values[:10].max()
    assert values.max() > -5e-3


def test_botorch_finds_a_quadratic_optimum():
    available("botorch")
    points, values = run("botorch", 2, 14, seed=0, n_init=6)
    np.testing.assert_array_less(-1e-3, values.max())
    # the design is BoTorch's scrambled Sobol sequence: seeded, reproducible
    again, _ = run("botorch", 2, 6, seed=0, n_init=6)
    np.testing.assert_array_equal(points[:6], again)


def test_optuna_gp_finds_a_quadratic_optimum_after_its_start_up_trials():
    available("optuna-gp")
    _, values = run("optuna-gp", 2, 20, seed=0, n_init=6)
    assert values[6:].max() > values[:6].max()
    np.testing.assert_array_less(-1e-3, values.max())


def test_optuna_observations_added_without_asks_count_as_trials():
    """Prior data skips the start-up phase: the next ask is the GP's, near the optimum."""
    available("optuna-gp")
    from peers.optuna_study import StudyOptimizer

    optimizer = OPTIMIZERS["optuna-gp"].make(2, seed=0, n_init=6)
    assert isinstance(optimizer, StudyOptimizer)
    u = np.random.default_rng(0).random((12, 2))
    optimizer.add_observations(u, np.array([sphere(p) for p in u]))
    best = max(sphere(p) for p in u)
    assert sphere(optimizer.ask()) > best
    # an observation that was asked is told; one that was not is refused
    with pytest.raises(RuntimeError, match="without a preceding ask"):
        OPTIMIZERS["optuna-gp"].make(2, seed=0, n_init=6).tell(np.zeros(2), 0.0)


def test_cma_es_tell_without_ask_is_refused():
    available("cma-es")
    optimizer = OPTIMIZERS["cma-es"].make(2, seed=0, n_init=1)
    with pytest.raises(RuntimeError, match="without a preceding ask"):
        optimizer.tell(np.zeros(2), 0.0)


def test_graspbo_bo_in_the_unit_cube_matches_bo_in_the_box():
    """graspbo normalizes to the unit cube, so the adapter proposes the affine image."""
    from graspbo.bo import BayesianOptimizer, Space

    lower, upper = np.array([-2.0, 10.0]), np.array([3.0, 12.0])
    box = BayesianOptimizer(Space.box(lower, upper), n_init=4, seed=3,
                            hyperparameters="ml2")
    cube = OPTIMIZERS["bo-ml2"].make(2, seed=3, n_init=4)
    for _ in range(6):
        u = cube.ask()
        x = box.ask()
        np.testing.assert_allclose(lower + u * (upper - lower), x, atol=1e-6)
        cube.tell(u, sphere(u))
        box.tell(x, sphere(u))
