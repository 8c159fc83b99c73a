"""The end-of-run table of ``graspbo optimize`` and ``graspbo demo``: the answer first."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.table import Table

from graspbo.choices import QUALITY_TERMS
from graspbo.robots.catalogue import DEFAULT_ROBOT
from graspbo.world.spec import ENGINE_NAMES

if TYPE_CHECKING:  # the optimize package is imported when a command runs
    from graspbo.optimize.summary_record import AnswerRecord, PoseRecord, RunSummary


def trials_text(n_trials: int, infeasible: dict[str, int] | None) -> str:
    """The trial count, with the infeasible poses among them by reason when there are any."""
    if not infeasible:
        return str(n_trials)
    reasons = ", ".join(f"{reason} {count}" for reason, count in infeasible.items())
    return f"{n_trials} ({sum(infeasible.values())} infeasible poses: {reasons})"


def answer_text(answer: AnswerRecord) -> str:
    """The answer in one line (a summary's ``answer``, :meth:`RunAnswer.as_dict`):
    ``"trial #24 (bo), y 0.8123, lifts 5 of 5 (48-100 % at 95 %)"`` (``"...; 4 of 5 in
    MuJoCo (28-99 %)"`` after it when the check lifted in the other engine too), or for a
    best-y answer ``"trial #18 (bo), y 0.8609: the best y (not checked)"``."""
    text = f"trial #{answer['trial']} ({answer['phase']}), y {answer['y']:.4f}"
    interval = answer["lift_rate_interval"]
    if answer["source"] == "robustness_check" and interval is not None:
        low, high = interval
        verb = "carried" if answer.get("test") == "transport" else "lifts"
        text += (f", {verb} {answer['lifts']} of {answer['attempts']} "
                 f"({100 * low:.0f}-{100 * high:.0f} % at 95 %)")
        other, elsewhere = answer.get("other_engine"), answer.get("other_lift_rate_interval")
        if other and elsewhere:
            low, high = elsewhere
            text += (f"; {answer['other_lifts']} of {answer['other_attempts']} in "
                     f"{ENGINE_NAMES.get(other, other)} ({100 * low:.0f}-{100 * high:.0f} %)")
        from graspbo.optimize.robustness import reach_words, start_words

        reach = reach_words(answer.get("reached"), answer.get("reach_draws"))
        if reach:
            text += f"; {reach}"
        links = answer.get("colliding_links")
        if links:  # no candidate started clear of the object
            text += f"; {start_words(links)}"
        return text
    return f"{text}: the best y ({answer.get('note') or 'not checked'})"


def pose_rows(pose: PoseRecord) -> list[tuple[str, str]]:
    """The rows of a pose (an answer's ``pose``): position, quaternion, parameters."""
    rows = []
    position = pose.get("position")
    if position:
        rows.append(("  position", "x {:.4f}, y {:.4f}, z {:.4f} m (world)".format(*position)))
    quaternion = pose.get("quaternion")
    if quaternion:
        rows.append(("  quaternion", "x {:.4f}, y {:.4f}, z {:.4f}, w {:.4f}".format(*quaternion)))
    params = pose.get("params") or {}
    rows.append(("  parameters", ", ".join(f"{k}={v:.3f}" for k, v in params.items())))
    return rows


def _component_rows(components: Mapping[str, Any]) -> list[tuple[str, str]]:
    rows = []
    for key, value in components.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            continue  # the kind is in the title; a reason only where there is one
        rows.append((f"  {key}", f"{value:.4f}" if isinstance(value, float) else str(value)))
    reason = components.get("reason")
    if reason:
        rows.append(("  no force closure", str(reason)))
    return rows


def _candidate_order(candidate: Mapping[str, Any]) -> tuple[bool, float, float, float,
                                                             float, float, int]:
    """The check's ranking: a start clear of the object first, then most lifts in both
    engines, then in the run's, then (a transport check) the lifts that held, then the
    placements it is reached at, then the highest y, then the earliest trial."""
    both = candidate["lifts"] + (candidate.get("other_lifts") or 0)
    held = candidate.get("held", candidate["lifts"])
    return (bool(candidate.get("colliding_links")), -both, -candidate["lifts"], -held,
            -(candidate.get("reached") or 0), -candidate["y"], candidate["trial"])


def summary_table(summary: RunSummary) -> Table:
    """The end-of-run table of a run summary (:func:`graspbo.optimize.summarize`).

    It leads with the answer, the grasp to execute (its trial, y, lifts in the check, pose as
    position and quaternion and as the optimized parameters, components); the best-y trial
    follows on its own labelled line when it is another. An object given as a file is named
    by the file's name in the title, by its path in the ``object`` row. The check's candidates
    are listed in its ranking (those that start clear of the object first, then most lifts,
    in both engines when it lifted in the other too, then the lifts that held, the placements
    it is reached at, then y).
    """
    answer = summary["answer"]
    robot = ((summary.get("world") or {}).get("robot") or {}).get("name")
    on = ("" if robot in (None, DEFAULT_ROBOT)  # the paper's CLASH: the title as it was
          else f"robot {Path(robot).stem if '/' in robot else robot}, ")
    table = Table(title=f"answer for {Path(summary['object']).name}, {on}{summary['mode']} "
                        f"mode, y_{summary['objective']} (run {summary['run']})",
                  show_header=False)
    table.add_column("quantity", style="bold")
    table.add_column("value")
    source = summary.get("object_source")
    if source:  # a file's path, or where a catalogue object comes from
        table.add_row("object", source if "/" in source else f"{summary['object']} ({source})")
    table.add_row("answer", answer_text(answer))
    for row in pose_rows(answer["pose"]):
        table.add_row(*row)
    for row in _component_rows(summary.get("answer_components") or {}):
        table.add_row(*row)
    best = answer["best_y"]
    if best["trial"] != answer["trial"]:
        table.add_row("best y", f"{best['y']:.4f} (trial #{best['trial']}, {best['phase']}): "
                                "the highest y, not the answer")
    weights = summary.get("weights")
    if weights:
        terms = zip(QUALITY_TERMS, weights, strict=False)
        table.add_row("Q_m weights", ", ".join(f"{term} {w:g}" for term, w in terms))
    first = summary["first_trial_above_0_5"]
    table.add_row("first y > 0.5", "never" if first is None else f"trial #{first}")
    table.add_row("trials", trials_text(summary["n_trials"], summary.get("infeasible_trials")))
    executions = summary.get("executions")
    if executions is not None:  # not in a summary written before it was counted
        table.add_row("executions", executions_text(executions))
    table.add_row("time", f"{summary['wall_time_s']:.1f} s (simulation "
                          f"{summary['simulation_time_s']:.1f} s, optimizer "
                          f"{summary['optimizer_time_s']:.1f} s, feasibility checks "
                          f"{summary.get('check_time_s', 0.0):.1f} s, "
                          f"lifts {summary['lift_time_s']:.1f} s"
                          + (f", cross-check {summary['cross_check_time_s']:.1f} s"
                             if summary.get("cross_check_time_s") else "") + ")")
    lift = summary["lift"]
    table.add_row("lift test", "skipped" if lift is None else (
        f"trial #{lift['trial']}: "
        + ("success" if lift["success"] else f"failed ({lift['reason']})")))
    other = summary.get("cross_check")
    if other is not None:
        from graspbo.optimize.cross_check import CrossCheck

        table.add_row("cross-check", CrossCheck(**other).text())
    robustness = summary.get("robustness")
    if robustness is not None:
        if summary.get("extended_trials"):
            table.add_row("extended", f"+{summary['extended_trials']} trials: after "
                                      f"{summary['n_trials'] - summary['extended_trials']}, "
                                      f"{summary['first_check']}")
        table.add_row("robustness check", robustness["summary"])
        other = robustness.get("other_engine")
        elsewhere = ENGINE_NAMES.get(other, other) if other else None
        from graspbo.optimize.robustness import reach_words, start_words

        for candidate in sorted(robustness["candidates"], key=_candidate_order):
            low, high = candidate["lift_rate_interval"]
            verb = "carried" if robustness.get("test") == "transport" else "lifts"
            text = (f"y {candidate['y']:.3f}, {verb} {candidate['lifts']} of "
                    f"{candidate['attempts']} ({100 * low:.0f}-{100 * high:.0f} %)")
            if elsewhere and candidate.get("other_lifts") is not None:
                low, high = candidate["other_lift_rate_interval"]
                text += (f"; {candidate['other_lifts']} of {candidate['other_attempts']} in "
                         f"{elsewhere} ({100 * low:.0f}-{100 * high:.0f} %)")
            reach = reach_words(candidate.get("reached"), candidate.get("reach_draws"))
            if reach:
                text += f"; {reach}"
            if candidate.get("colliding_links"):
                text += f"; {start_words(candidate['colliding_links'])}"
            table.add_row(f"  trial #{candidate['trial']}", text)
    return table


def executions_text(executions: Mapping[str, int | None]) -> str:
    """``"70 of 70 (54 trials, 15 check lifts, the lift test)"``: the grasps a run made, of
    its budget when it had one."""
    budget = executions.get("budget")
    lifts = executions["check_lifts"]
    parts = [f"{executions['trials']} trials", f"{lifts} check lift{'' if lifts == 1 else 's'}"]
    if executions["lift_test"]:
        parts.append("the lift test")
    made = f"{executions['total']}" + ("" if budget is None else f" of {budget}")
    return f"{made} ({', '.join(parts)})"


__all__ = ["answer_text", "executions_text", "pose_rows", "summary_table", "trials_text"]
