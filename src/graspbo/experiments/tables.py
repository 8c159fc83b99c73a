"""The paper's Tables I-V computed from a campaign, each cell "ours (paper)".

Conventions: an optimization's *found grasp* is its trial with the highest y (by its own
evaluation function); "mean" and "max" are over the optimizations of a cell. Times are the
simulation plus optimizer seconds of a run until y_gr first exceeded 0.5, averaged over the runs
that got there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from graspbo.experiments import paper
from graspbo.experiments.presets import METRIC_LABELS, METRICS
from graspbo.experiments.results import (
    CampaignData,
    Optimization,
    found_values,
    lift_successes,
    lift_tally,
    time_to_threshold,
)

OBJECT_NAMES = {
    "mustard_bottle": "Mustard bottle", "ycb_mug": "Mug", "mug": "Mug (pybullet_data)",
    "power_drill": "Power drill", "chips_can": "Pringles (chips can)",
    "lego_duplo": "Lego (Duplo)", "lego": "Lego (pybullet_data)",
}


@dataclass(frozen=True)
class Table:
    """A titled table of strings."""

    title: str
    header: list[str]
    rows: list[list[str]]
    note: str = ""

    def markdown(self) -> str:
        """The table as GitHub markdown, title and note included."""
        lines = [f"**{self.title}**", "", "| " + " | ".join(self.header) + " |",
                 "|" + "|".join("---" for _ in self.header) + "|"]
        lines += ["| " + " | ".join(row) + " |" for row in self.rows]
        if self.note:
            lines += ["", self.note]
        return "\n".join(lines)


def object_name(name: str) -> str:
    """Display name of a catalogue object."""
    return OBJECT_NAMES.get(name, name)


def _number(value: float | None, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return f"{value:.{digits}f}"


def cell(ours: str, theirs: str | None) -> str:
    """One "ours (paper)" cell; "–" stands for a missing value."""
    return f"{ours} ({theirs if theirs is not None else '–'})"


def _by(data: CampaignData, *keys: str) -> dict[tuple[str, ...], list[Optimization]]:
    groups: dict[tuple[str, ...], list[Optimization]] = {}
    for optimizations in data.cells().values():
        first = optimizations[0]
        key = tuple(str(getattr(first, k)) for k in keys)
        groups.setdefault(key, []).extend(optimizations)
    return groups


def ablation_table(data: CampaignData) -> Table:
    """Table I: mean and max y_simple of the grasps found by each evaluation function."""
    groups = _by(data, "object", "label")
    labels = list(dict.fromkeys(label for _obj, label in groups))
    rows = []
    for obj in data.objects():
        theirs = paper.ABLATION.get(obj, {})
        for statistic in ("mean", "max"):
            row = [object_name(obj), statistic.capitalize() if statistic == "mean" else "Max."]
            for label in labels:
                runs = groups.get((obj, label), [])
                values = found_values(runs, "y_simple")
                ours = None if values.size == 0 else float(getattr(values, statistic)())
                reference = theirs.get(label, {}).get(statistic)
                row.append(cell(_number(ours), None if reference is None
                                else _number(reference)))
            rows.append(row)
    return Table("Table I. Ablation: mean and max y_simple of the found grasps "
                 "(FH free hand, FM full model)", ["object", "", *labels], rows,
                 _runs_note(data))


def objects_table(data: CampaignData) -> Table:
    """Table II: mean and max y_gr (w2 = 1) per object."""
    groups = _by(data, "object")
    objects = data.objects()
    rows = []
    for statistic, name in (("mean", "Mean"), ("max", "Max.")):
        row = [name]
        for obj in objects:
            values = found_values(groups.get((obj,), []))
            ours = None if values.size == 0 else float(getattr(values, statistic)())
            reference = paper.OBJECTS.get(obj, {}).get(statistic)
            row.append(cell(_number(ours), None if reference is None else _number(reference, 4)))
        rows.append(row)
    return Table("Table II. Full model: mean and max y_gr (w2 = 1) of the found grasps",
                 ["", *(object_name(o) for o in objects)], rows, _runs_note(data))


def metrics_table(data: CampaignData) -> Table:
    """Table III: time until y_gr > 0.5 per metric, and runs that never got there."""
    groups = _by(data, "object", "metric")
    rows = []
    for obj in data.objects():
        theirs = paper.METRICS.get(obj)
        times, never = [object_name(obj), "time (s)"], ["", "y_gr < 0.5"]
        for metric in METRICS:
            runs = groups.get((obj, metric), [])
            reached = [t for t in (time_to_threshold(r.trials) for r in runs) if t is not None]
            mean_time = sum(reached) / len(reached) if reached else None
            times.append(cell(_number(mean_time, 2),
                              None if theirs is None else _number(theirs["time"][metric], 2)))
            never.append(cell(f"{len(runs) - len(reached)}/{len(runs)}",
                              None if theirs is None
                              else f"{theirs['never'][metric]}/{paper.METRICS_REPS}"))
        rows += [times, never]
    return Table("Table III. Full model: convergence of each metric until y_gr > 0.5",
                 ["object", "", *(METRIC_LABELS[m] for m in METRICS)], rows,
                 "Time: simulation + optimizer seconds until the first trial with y_gr > 0.5, "
                 "mean over the runs that got there. " + _runs_note(data))


def transfer_table(data: CampaignData) -> Table:
    """Table IV: mean y_gr of the optima and their lift successes in the perturbed world, for
    the paper's search and (rows "robust") for the robust twin cells."""
    parts = [("", data.part(robust=False)), (", robust", data.part(robust=True))]
    parts = [(suffix, part) for suffix, part in parts if part.optimizations]
    rows = []
    groups = {suffix: _by(part, "object", "metric") for suffix, part in parts}
    totals = {suffix: dict.fromkeys(METRICS, 0) for suffix, _part in parts}
    counts = {suffix: dict.fromkeys(METRICS, 0) for suffix, _part in parts}
    for obj in data.objects():
        theirs = paper.TRANSFER.get(obj)
        for i, (suffix, _part) in enumerate(parts):
            reference = None if suffix else theirs
            means = [object_name(obj) if i == 0 else "", f"Mean outcome{suffix}"]
            successes = ["", f"Success{suffix}"]
            for metric in METRICS:
                runs = groups[suffix].get((obj, metric), [])
                values = found_values(runs)
                won, tried = lift_tally(runs)
                totals[suffix][metric] += won
                counts[suffix][metric] += tried
                means.append(cell(
                    _number(float(values.mean()) if values.size else None, 4),
                    None if reference is None else _number(reference["mean"][metric], 4)))
                successes.append(cell(
                    f"{won}/{tried}", None if reference is None
                    else f"{reference['success'][metric]}/{paper.TRANSFER_REPS}"))
            rows += [means, successes]
    paper_totals = {m: sum(paper.TRANSFER[o]["success"][m] for o in paper.TRANSFER)
                    for m in METRICS}
    paper_total_n = paper.TRANSFER_REPS * len(paper.TRANSFER)
    for suffix, _part in parts:
        rows.append([f"Total success{suffix}", ""] + [
            cell(f"{totals[suffix][m]}/{counts[suffix][m]}",
                 None if suffix else f"{paper_totals[m]}/{paper_total_n}") for m in METRICS
        ])
    robust_note = (" Robust rows: graspbo's default search on the same seeds and budget (no "
                   "trial on a pose the cheap check rejects, the surface prior; no extension "
                   "after the check), its answer chosen by the robustness check (the best "
                   "distinct grasps, force-closure ones first, lifted under perturbations) and "
                   "lifted like "
                   "the paper's." if len(parts) > 1 else "")
    return Table("Table IV. Optimized in the ideal simulation, lifted in the perturbed world",
                 ["object", "", *(METRIC_LABELS[m] for m in METRICS)], rows,
                 "Mean outcome: mean y_gr of the optima in simulation. Success: lift (raise, "
                 "hold 5 s, never back on the table) of each optimum in the perturbed world."
                 + robust_note + " " + _runs_note(data))


def real_table(data: CampaignData) -> Table:
    """Table V: optimization in the perturbed world, for the paper's search and (rows
    "robust") for the robust twin cells."""
    rows = []
    groups = {robust: _by(data.part(robust=robust), "object") for robust in (False, True)}
    for obj in data.objects():
        for robust in (False, True):
            runs = groups[robust].get((obj,), [])
            if not runs:
                continue
            values = found_values(runs)
            theirs = None if robust else paper.REAL.get(obj)
            won = sum(lift_successes(r.lift_real) for r in runs)
            feasible = sum(1 for r in runs if lift_successes(r.lift_trials) > 0)
            n = len(runs)
            rows.append([
                object_name(obj) + (", robust" if robust else ""),
                cell(_number(float(values.mean()), 4),
                     None if theirs is None else _number(theirs["mean"], 4)),
                cell(_number(float(values.max()), 4),
                     None if theirs is None else _number(theirs["best"], 4)),
                cell(f"{won}/{n}", None if theirs is None
                     else f"{theirs['success']}/{paper.REAL_REPS}"),
                cell(f"{feasible}/{n}", None if theirs is None
                     else f"{theirs['feasible']}/{paper.REAL_REPS}"),
            ])
    weights = data.record.get("weights")
    shown = "the paper's transfer shares" if weights is None else ", ".join(
        f"{w:.3f}" for w in weights)
    robust_note = (" Robust rows: graspbo's default search on the same seeds and budget (no "
                   "extension after the check), its answer chosen by the robustness check "
                   "(placements other than the test's)."
                   if groups[True] else "")
    return Table("Table V. Optimization in the perturbed world: y_gr and lift successes",
                 ["object", "Mean outcome", "Best outcome", "Success over n",
                  "Feasible grasp found"], rows,
                 f"Q_m weights (w1..w4): {shown}. Success: lift of each run's optimum in a "
                 "fresh placement; feasible grasp found: some trial's grasp lifted."
                 + robust_note + " " + _runs_note(data))


def _runs_note(data: CampaignData) -> str:
    sizes = sorted({len(v) for v in data.cells().values()})
    trials = sorted({len(o.trials) for o in data.optimizations if o.finished})
    reps = "/".join(str(s) for s in sizes) or "0"
    budget = "/".join(str(t) for t in trials) or "0"
    return f"Ours: {reps} optimizations per cell, {budget} trials each."


BUILDERS = {
    "ablation": ablation_table,
    "objects": objects_table,
    "metrics": metrics_table,
    "transfer": transfer_table,
    "real": real_table,
}


def campaign_table(data: CampaignData) -> Table:
    """The paper's table of the campaign's preset."""
    return BUILDERS[data.preset](data)
