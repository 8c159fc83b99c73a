"""The options of ``graspbo optimize`` that need parsing: Q_m weights, the object's pose, a
resumed run's stored settings and budget."""

from __future__ import annotations

from pathlib import Path

from graspbo.choices import QualityTerm
from graspbo.store import StoreError


def parse_weights(metric: QualityTerm | None, weights: str | None) -> tuple[float, ...]:
    """Q_m weights from ``--metric`` or ``--weights``; ``()`` when neither is given (the
    strategy's default, :func:`graspbo.optimize.config.default_weights`).

    ``weights`` is ``"w1,w2,w3,w4"`` (or five values, with the gravity support's ``w5``) or
    ``"@FILE"``, a file whose one line holds them (as ``graspbo fit-weights`` writes it). Four
    values come back unless ``w5`` is not 0.

    Raises
    ------
    ValueError
        Both given, malformed weights, or a weights file that is missing, unreadable or not
        one line of weights.
    """
    from graspbo.grasp import QualityWeights

    if metric is not None and weights is not None:
        raise ValueError("give either --metric or --weights, not both")
    if metric is not None:
        chosen = QualityWeights.single(metric)
    elif weights is not None and weights.startswith("@"):
        chosen = QualityWeights.parse(_weights_file(Path(weights[1:])))
    elif weights is not None:
        chosen = QualityWeights.parse(weights)
    else:
        return ()
    return chosen.as_tuple()


def stored_config(store_path: Path, run: str) -> dict | None:
    """The config the stored run ``run`` was started with, or None when the store or the run
    does not exist (a new run) or the store cannot be read (the run itself reports on it)."""
    from graspbo.store import RunNotFoundError, RunStore

    if not store_path.is_file():
        return None
    try:
        with RunStore(store_path) as store:
            return store.get_run(run).config
    except (RunNotFoundError, StoreError):
        return None


def stored_weights(stored: dict | None) -> tuple[float, ...]:
    """The Q_m weights a stored run was started with (its config ``stored``, from
    :func:`stored_config`), or ``()`` without one: a run resumed without ``--metric`` or
    ``--weights`` keeps its weights, whatever the default of this version."""
    weights = (stored or {}).get("weights") or ()
    return tuple(float(w) for w in weights)


def _weights_file(path: Path) -> str:
    """The one line of weights (``w1,w2,w3,w4[,w5]``) of the weights file ``path``."""
    try:
        lines = path.read_text(encoding="utf-8").strip().splitlines()
    except FileNotFoundError:
        raise ValueError(f"weights file {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"cannot read the weights file {path}: {error}") from None
    if len(lines) != 1:
        raise ValueError(f"weights file {path} must hold one line w1,w2,w3,w4[,w5]; "
                         f"it has {len(lines)}")
    return lines[0]


def parse_object_pose(text: str) -> tuple[float, float, float]:
    """``x,y,yaw`` of ``--object-pose`` as three floats."""
    parts = text.split(",")
    try:
        values = tuple(float(part) for part in parts)
    except ValueError:
        values = ()
    if len(values) != 3:
        raise ValueError(f"--object-pose must be x,y,yaw (three numbers); got {text!r}")
    return values[0], values[1], values[2]


def budget_option(given: int | None, stored: dict | None, key: str, default: int) -> int:
    """A budget option: as given, else the resumed run's own, else the default."""
    if given is not None:
        return given
    if stored is not None and isinstance(stored.get(key), int):
        return int(stored[key])
    return default


__all__ = ["budget_option", "parse_object_pose", "parse_weights", "stored_config",
           "stored_weights"]
