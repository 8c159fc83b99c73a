"""One study in memory: its config, its optimizer replayed from the stored trials, and the views,
checks and scores of its trials that :class:`graspbo.service.StudyService` replies with.

The optimizer is the only state kept: it is rebuilt from the stored ``(x, y)`` pairs, told in
index order, whenever it is missing or behind the store (after a restart, or when another process
told a trial).

Trials handed out and not told yet are passed to the optimizer's ``ask`` as pending points: the
model fantasizes them with its batch strategy (by default the constant liar of Ginsbourger et
al. 2010: each gets the worst value told so far, so the proposal keeps away from them; the
hyperparameters are learned from the told trials only), and the initial design and the Sobol and
random baselines continue after them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from graspbo.objective import PoseSpace, pose_in_frame
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize import make_optimizer
from graspbo.outcome import GraspPose
from graspbo.robot.convert import ReportError, report_to_outcome
from graspbo.robot.report import RobotReport
from graspbo.service.config import StudyConfig
from graspbo.service.errors import InvalidInputError
from graspbo.store import PendingRecord, TrialRecord
from graspbo.store.records import Phase


def _pose_json(pose: GraspPose) -> dict[str, Any]:
    return {"position": pose.position.tolist(), "orientation": pose.orientation.tolist(),
            "stiffness": pose.stiffness}


@dataclass
class StudyState:
    """What is known about one study in memory: its config and a synchronized optimizer.

    Parameters
    ----------
    config : StudyConfig
        The study's settings, as stored in its run.
    pose_space : PoseSpace
        The search space of ``config``.
    optimizer : optimizer or None
        The last optimizer built by :meth:`synchronized_optimizer`; ``None`` before.
    """

    config: StudyConfig
    pose_space: PoseSpace
    optimizer: Any = None

    def synchronized_optimizer(self, trials: list[TrialRecord]) -> Any:
        """The study's optimizer, told exactly the stored trials (rebuilt when it is not)."""
        optimizer = self.optimizer
        if optimizer is None or optimizer.n_observations != len(trials):
            optimizer = make_optimizer(self.config.search, self.pose_space)
            if trials:
                optimizer.tell(np.array([t.x for t in trials]), np.array([t.y for t in trials]))
            self.optimizer = optimizer
        return optimizer

    def propose(self, trials: list[TrialRecord],
                pending: list[PendingRecord]) -> tuple[np.ndarray, Phase]:
        """The next point to hand out and its phase, with the ``pending`` points fantasized
        (see the module)."""
        optimizer = self.synchronized_optimizer(trials)
        waiting = np.array([row.x for row in pending]) if pending else None
        return (np.asarray(optimizer.ask(pending=waiting), dtype=float),
                optimizer.phase_after(len(pending)))

    # -- views -------------------------------------------------------------------------------

    def poses(self, pose: GraspPose) -> dict[str, Any]:
        """A world-frame pose in the world and in the object's frame, JSON-ready."""
        local = pose_in_frame(pose, self.config.frame_position, self.config.object_orientation)
        return {"world": _pose_json(pose), "object": _pose_json(local)}

    def trial_view(self, trial: TrialRecord) -> dict[str, Any]:
        """A told trial, JSON-ready: point, parameters, poses, value, components and timings."""
        pose = (pose_from_dict(trial.pose) if trial.pose
                else self.config.decode(self.pose_space, np.array(trial.x)))
        return {
            "trial": trial.index, "phase": trial.phase, "x": list(trial.x),
            "params": dict(zip(self.pose_space.space.names, trial.x, strict=True)),
            "pose": self.poses(pose), "y": trial.y,
            "components": trial.components, "failure": trial.failure,
            "timings": trial.timings, "created": trial.created,
        }

    def ask_view(self, name: str, row: PendingRecord, reissued: bool,
                 n_told: int) -> dict[str, Any]:
        """The reply to an ask of the study ``name`` that handed out the pending trial ``row``
        when ``n_told`` trials were told."""
        pose = pose_from_dict(row.pose)
        return {
            "study": name, "trial": row.index, "phase": row.phase, "x": list(row.x),
            "params": dict(zip(self.pose_space.space.names, row.x, strict=True)),
            "pose": self.poses(pose), "reissued": reissued,
            "attempts": row.attempts, "n_told": n_told, "n_trials": self.config.n_trials,
        }

    # -- told results ------------------------------------------------------------------------

    def checked_point(self, x: list[float] | None) -> np.ndarray:
        """``x`` as a point of the study's space.

        Raises
        ------
        InvalidInputError
            ``x`` has another length than the space's dimension or lies outside its bounds.
        """
        space = self.pose_space.space
        values = np.array(x, dtype=float)
        if values.shape != (space.dim,):
            raise InvalidInputError(
                ("body", "x"), f"expected {space.dim} values ({', '.join(space.names)}), got "
                f"{values.size}"
            )
        try:
            return space.validate(values)
        except ValueError as error:
            outside = [i for i in range(space.dim)
                       if not space.lower[i] <= values[i] <= space.upper[i]]
            location: tuple[str | int, ...] = ("body", "x", *outside[:1])
            raise InvalidInputError(location, str(error)) from None

    def score(self, report: RobotReport | None,
              y: float | None) -> tuple[dict[str, Any], float, str | None]:
        """Components, objective value and failure of a told result: a report or a ready ``y``.

        The components of a report hold its lift test as ``lift`` (``success``, ``rise``,
        ``slip``, ``reason``) when the robot ran one.

        Raises
        ------
        InvalidInputError
            A report that does not fit the study's hand.
        """
        config = self.config
        if report is None:
            assert y is not None
            return {"y": float(y), "source": "client"}, float(y), None
        try:
            outcome = report_to_outcome(
                report, layout=config.layout, n_fingers=config.n_fingers,
                object_center=config.center, torque_scale=float(config.object_radius),
            )
        except ReportError as error:
            location = tuple(int(p) if p.isdigit() else p for p in error.field.split("."))
            raise InvalidInputError(("body", "report", *location), error.message) from None
        evaluation = config.evaluation()(outcome)
        components = evaluation.as_dict()
        components["source"] = "report"
        if outcome.lift is not None:  # the robot's lift test, read by the study's answer
            components["lift"] = asdict(outcome.lift)
        return components, evaluation.y, outcome.infeasible_reason or outcome.failure


__all__ = ["StudyState"]
