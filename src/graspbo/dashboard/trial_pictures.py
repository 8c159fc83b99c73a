"""Pictures of any trial on demand: the trial's pose executed again in a fresh simulator.

A run of ``graspbo optimize`` (or a campaign's optimization) stores the settings that build its
simulator (:func:`graspbo.world.build_world`) and every trial's palm pose, so the
dashboard can rebuild the world, close the hand at the pose and render it. Pictures are cached
as PNG files in the user's cache directory (:func:`graspbo.cache.cache_dir`, never next to
the store, which the dashboard only reads), keyed by the store, the run, the trial and the code
version. One simulator at a time is built: a lock serializes the renderings, and a request that
waited for it finds the picture another request just made.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import threading
from collections.abc import Callable
from pathlib import Path

from graspbo import __version__
from graspbo.dashboard.kinds import run_kind
from graspbo.files import atomic_write
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize.config import OptimizeConfig
from graspbo.outcome import INFEASIBLE_REASONS
from graspbo.store import RunRecord, TrialRecord

#: Run config ``kind`` whose settings rebuild the simulator its trials ran in.
SIMULATED_KIND = "optimize"

#: Size of each of the picture's two views, pixels.
WIDTH, HEIGHT = 480, 360


class PictureUnavailableError(LookupError):
    """No picture can be made of the trial; the message says why."""


def simulator_config(run: RunRecord) -> OptimizeConfig:
    """The settings that rebuild the simulator of ``run``.

    Raises
    ------
    PictureUnavailableError
        ``run`` is no simulated optimization (a study of a real robot, a lift test), or its
        stored settings are not those of one.
    """
    kind = run_kind(run)
    if kind != SIMULATED_KIND:
        raise PictureUnavailableError(
            f"run {run.name!r} is a {kind} run: only the runs of graspbo optimize and of "
            "campaigns store a simulator to render their trials in")
    try:
        return OptimizeConfig.from_dict({k: v for k, v in run.config.items() if k != "kind"})
    except (TypeError, ValueError) as error:
        raise PictureUnavailableError(
            f"the settings of run {run.name!r} do not rebuild a simulator: {error}") from None


def world_problem(run: RunRecord) -> str | None:
    """Why no trial of ``run`` can be pictured, found without building its world (``None``
    when one may be): it stores no simulator (:func:`simulator_config`), or its object is
    neither a catalogue name nor an existing file."""
    from graspbo.sim.objects.catalogue import catalogue_names

    try:
        config = simulator_config(run)
    except PictureUnavailableError as error:
        return str(error)
    if config.object in catalogue_names() or Path(config.object).expanduser().is_file():
        return None
    return f"cannot build the simulator of {config.object!r}: no such object or file"


def trial_problem(trial: TrialRecord) -> str | None:
    """Why ``trial`` has no picture (``None`` when it may have one): it stored no pose, or its
    pose was infeasible (:data:`graspbo.outcome.INFEASIBLE_REASONS`), never executed."""
    if trial.pose is None:
        return f"trial #{trial.index} stored no pose"
    if trial.failure in INFEASIBLE_REASONS:
        return (f"trial #{trial.index} is an infeasible pose ({trial.failure}): it was never "
                "executed")
    return None


def _render(config: OptimizeConfig, trial: TrialRecord, width: int, height: int) -> bytes:
    """PNG of ``trial``'s pose executed in a fresh simulator of ``config``."""
    from graspbo.executor import Renders
    from graspbo.sim.objects import ObjectNotFoundError
    from graspbo.world import build_world

    problem = trial_problem(trial)
    if problem is not None or trial.pose is None:
        raise PictureUnavailableError(problem or f"trial #{trial.index} stored no pose")
    try:
        executor = build_world(config.world)
    except (ObjectNotFoundError, FileNotFoundError, ValueError) as error:
        first = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise PictureUnavailableError(f"cannot build the simulator of {config.object!r}: "
                                      f"{first}") from None
    try:
        if not isinstance(executor, Renders):
            raise PictureUnavailableError(f"the world of {config.object!r} cannot render")
        return executor.render(pose_from_dict(trial.pose), width=width, height=height)
    finally:
        executor.close()


class TrialPictures:
    """Rendered trial pictures of one store, cached on disk. Thread-safe.

    Parameters
    ----------
    store : Path
        The run store whose trials are pictured (part of the cache key).
    directory : Path or None
        The cache folder; default ``dashboard-pictures`` in :func:`graspbo.cache.cache_dir`,
        looked up at the first picture (a dashboard whose user cannot write a cache still
        serves its pages, and its pictures uncached).
    width, height : int
        Size of each of a picture's two views, pixels.
    """

    def __init__(self, store: Path, directory: Path | None = None, *, width: int = WIDTH,
                 height: int = HEIGHT) -> None:
        self.store = Path(store).resolve()
        self.width = width
        self.height = height
        self._directory = directory
        self._lock = threading.Lock()

    def _cached(self, run: RunRecord, index: int) -> Path | None:
        """Where the picture of trial ``index`` of ``run`` is cached, ``None`` without a cache
        folder. Trials never change, so the run's name and creation time and the trial's index
        identify the picture."""
        if self._directory is None:
            from graspbo.cache import cache_dir

            try:
                self._directory = cache_dir() / "dashboard-pictures"
            except OSError:
                return None
        key = json.dumps([str(self.store), run.name, run.created, index, __version__,
                          self.width, self.height])
        return self._directory / f"{hashlib.sha256(key.encode()).hexdigest()[:32]}.png"

    def picture(self, run: RunRecord, index: int,
                trial: Callable[[], TrialRecord | None]) -> bytes:
        """The PNG of trial ``index`` of ``run``: from the cache, else rendered (and cached).

        Parameters
        ----------
        run : RunRecord
            The run.
        index : int
            The trial's index.
        trial : callable
            Reads the trial (``None`` when the run has none of that index); called only when
            the picture must be rendered.

        Raises
        ------
        PictureUnavailableError
            No simulator can be built for the run, or the trial is missing, has no pose or
            was infeasible.
        """
        path = self._cached(run, index)
        if path is not None and path.is_file():
            return path.read_bytes()
        config = simulator_config(run)
        with self._lock:
            if path is not None and path.is_file():  # rendered while this request waited
                return path.read_bytes()
            record = trial()
            if record is None:
                raise PictureUnavailableError(f"run {run.name!r} has no trial #{index}")
            png = _render(config, record, self.width, self.height)
            if path is not None:
                with contextlib.suppress(OSError):  # an unwritable cache: served uncached
                    atomic_write(path, png)
        return png


__all__ = ["HEIGHT", "SIMULATED_KIND", "WIDTH", "PictureUnavailableError", "TrialPictures",
           "simulator_config", "trial_problem", "world_problem"]
