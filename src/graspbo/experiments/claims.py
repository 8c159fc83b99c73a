"""The paper's claims a campaign can test, judged by the 95 % interval of the difference each
is about (undecided when it contains 0): a section of the campaign report
(:mod:`graspbo.experiments.report`) and of the dashboard's campaign view.

A preset run in both engines has each claim judged in each (:func:`engine_claims`) and the two
verdicts said in one phrase (:func:`combined_verdict`): "holds in both", "PyBullet only",
"MuJoCo only", "neither", or "undecided in" the engine whose interval contains 0."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from graspbo.experiments import paper
from graspbo.experiments.intervals import Interval, mean_difference, proportion_difference
from graspbo.experiments.presets import METRICS
from graspbo.experiments.results import (
    CampaignData,
    found_values,
    lift_successes,
    lift_tally,
    time_to_threshold,
)


@dataclass(frozen=True)
class Claim:
    """A statement of the paper, and whether our campaign agrees: by the 95 % interval of the
    difference the statement is about (undecided when it contains 0)."""

    statement: str
    agrees: bool | None
    evidence: str

    def markdown(self) -> str:
        """One bullet: verdict, statement, evidence."""
        return f"- **{verdict_word(self.agrees)}**: {self.statement} ({self.evidence})"


def verdict_word(agrees: bool | None) -> str:
    """"agrees", "disagrees" or "undecided"."""
    return {True: "agrees", False: "disagrees", None: "undecided"}[agrees]


def _found(data: CampaignData, label: str, component: str = "y_simple") -> np.ndarray:
    runs = [o for group in data.cells().values() for o in group if o.label == label]
    return found_values(runs, component)


def _all_agree(intervals: list[Interval], direction: bool) -> bool | None:
    """Agree when every interval lies on the claimed side of 0, disagree when one lies on the
    other side, undecided otherwise."""
    verdicts = [i.verdict() for i in intervals]
    if any(v is (not direction) for v in verdicts):
        return False
    if all(v is direction for v in verdicts):
        return True
    return None


def _difference(data: CampaignData, a: str, b: str) -> Interval | None:
    x, y = _found(data, a), _found(data, b)
    return mean_difference(x, y) if x.size >= 2 and y.size >= 2 else None


def _ablation_claims(data: CampaignData) -> list[Claim]:
    pairs = {"FM - FH": ("y_simple FM", "y_simple FH"), "AR - FM": ("y_AR FM", "y_simple FM"),
             "gr - AR": ("y_gr FM", "y_AR FM"), "AR - CP": ("y_AR FM", "Cas. FM")}
    diffs = {k: _difference(data, a, b) for k, (a, b) in pairs.items()}

    def shown(*keys: str) -> str:
        parts = []
        for key in keys:
            interval = diffs[key]
            if interval is not None:
                parts.append(f"{key} {interval.text()}")
        return "; ".join(parts)

    claims = []
    if diffs["FM - FH"] is not None:
        claims.append(Claim("adding the arm and workbench lowers the mean outcome",
                            _all_agree([diffs["FM - FH"]], False), shown("FM - FH")))
    if diffs["AR - FM"] is not None and diffs["gr - AR"] is not None:
        claims.append(Claim("adding AR then CR raises the mean outcome",
                            _all_agree([diffs["AR - FM"], diffs["gr - AR"]], True),
                            shown("AR - FM", "gr - AR")))
    if diffs["AR - CP"] is not None:
        claims.append(Claim("AR beats the collision penalty CP",
                            _all_agree([diffs["AR - CP"]], True), shown("AR - CP")))
    return claims


def _metrics_claims(data: CampaignData) -> list[Claim]:
    times: dict[str, list[float]] = {m: [] for m in METRICS}
    never: dict[str, int] = dict.fromkeys(METRICS, 0)
    total: dict[str, int] = dict.fromkeys(METRICS, 0)
    for group in data.cells().values():
        for optimization in group:
            metric = optimization.metric
            if metric is None:
                continue
            total[metric] += 1
            reached = time_to_threshold(optimization.trials)
            if reached is None:
                never[metric] += 1
            else:
                times[metric].append(reached)
    counts = ", ".join(f"{m} {never[m]}/{total[m]} never" for m in METRICS)
    others = [m for m in METRICS if m != "uni"]
    faster = [mean_difference(times["uni"], times[m]) for m in others
              if len(times["uni"]) >= 2 and len(times[m]) >= 2]
    speed = "; ".join(f"t(uni) - t({m}) {i.text(1)} s" for m, i in zip(
        [m for m in others if len(times["uni"]) >= 2 and len(times[m]) >= 2], faster,
        strict=True))

    def never_rate(a: str, b: str) -> Interval | None:
        if total[a] and total[b]:
            return proportion_difference(never[a], total[a], never[b], total[b])
        return None

    more_failures = [i for i in (never_rate(a, b) for a in ("eps", "vol") for b in ("iso", "uni"))
                     if i is not None]
    vol_worst = [i for i in (never_rate("vol", m) for m in ("iso", "eps", "uni"))
                 if i is not None]
    return [
        Claim("Q_uni converges fastest", _all_agree(faster, False) if faster else None,
              speed or counts),
        Claim("Q_uni always reaches y_gr > 0.5",
              never["uni"] == 0 if total["uni"] > 0 else None, counts),
        Claim("Q_eps and Q_v fail to reach 0.5 more often than Q_iso and Q_uni",
              _all_agree(more_failures, True) if more_failures else None,
              counts + "; never-rate differences " + ", ".join(i.text(2) for i in more_failures)),
        Claim("Q_v performs worst", _all_agree(vol_worst, True) if vol_worst else None,
              counts + "; vol minus iso, eps, uni " + ", ".join(i.text(2) for i in vol_worst)),
    ]


def _transfer_claims(data: CampaignData) -> list[Claim]:
    won = dict.fromkeys(METRICS, 0)
    tried = dict.fromkeys(METRICS, 0)
    for group in data.cells().values():
        for optimization in group:
            metric = optimization.metric
            if metric is not None:
                won[metric] += lift_successes(optimization.lift_real)
                tried[metric] += len(optimization.lift_real)
    evidence = ", ".join(f"{m} {won[m]}/{tried[m]}" for m in METRICS)
    lower = [proportion_difference(won["vol"], tried["vol"], won[m], tried[m])
             for m in ("iso", "eps", "uni") if tried["vol"] and tried[m]]
    return [Claim("Q_v is least reliable on transfer",
                  _all_agree(lower, False) if lower else None,
                  evidence + "; lift rate of vol minus iso, eps, uni "
                  + ", ".join(i.text(2) for i in lower))]


def _real_claims(data: CampaignData) -> list[Claim]:
    runs = [o for group in data.cells().values() for o in group]
    won = sum(lift_successes(o.lift_real) for o in runs)
    feasible = sum(1 for o in runs if lift_successes(o.lift_trials) > 0)
    n = len(runs)
    paper_rate = sum(v["success"] for v in paper.REAL.values()) / (
        paper.REAL_REPS * len(paper.REAL))
    rate = won / n if n else 0.0
    return [
        Claim(f"optimizing in the real world lifts the optimum in about {paper_rate:.0%} of "
              "the runs", abs(rate - paper_rate) <= 0.2 if n else None,
              f"ours {won}/{n} = {rate:.0%}"),
        Claim("every real-world optimization found some grasp that lifts", feasible == n,
              f"ours {feasible}/{n}"),
    ]


CLAIMS: dict[str, Callable[[CampaignData], list[Claim]]] = {
    "ablation": _ablation_claims,
    "metrics": _metrics_claims,
    "transfer": _transfer_claims,
    "real": _real_claims,
}


def _robust_claims(data: CampaignData) -> list[Claim]:
    """The project's own claim for campaigns with robust twin cells: their answers lift more
    often than the paper's optima (Newcombe's interval of the difference of lift rates)."""
    robust = [o for o in data.part(robust=True).optimizations if o.finished]
    plain = [o for o in data.part(robust=False).optimizations if o.finished]
    won_r, tried_r = lift_tally(robust)
    won_p, tried_p = lift_tally(plain)
    if not (tried_r and tried_p):
        return []
    difference = proportion_difference(won_r, tried_r, won_p, tried_p)
    return [Claim("(graspbo, not the paper) the robust answers lift more often than the "
                  "paper's optima", difference.verdict(),
                  f"robust {won_r}/{tried_r}, paper's search {won_p}/{tried_p}; difference of "
                  f"lift rates {difference.text(2)}")]


def campaign_claims(data: CampaignData) -> list[Claim]:
    """The paper's claims of the campaign's preset, judged on its paper cells, then the
    comparison of its robust cells with them."""
    paper_claims = CLAIMS.get(data.preset, lambda _d: [])(data.part(robust=False))
    return paper_claims + _robust_claims(data)


#: The engines a claim can be judged in, as the report names them.
ENGINE_NAMES = {"pybullet": "PyBullet", "mujoco": "MuJoCo"}


class Untested(Enum):
    """The verdict of a claim that an engine's campaign cannot test."""

    NOT_TESTED = "not tested"


#: The verdict of a claim that an engine's campaign cannot test (:func:`combined_verdict`).
NOT_TESTED = Untested.NOT_TESTED


def combined_verdict(pybullet: bool | Untested | None, mujoco: bool | Untested | None) -> str:
    """The verdicts of a claim in PyBullet and in MuJoCo in one phrase.

    Each verdict is ``True`` (agrees), ``False`` (disagrees), ``None`` (undecided) or absent
    (the campaign of that engine cannot test the claim: :data:`NOT_TESTED`). Two decided
    verdicts give "holds in both", "PyBullet only", "MuJoCo only" or "neither": a disagreement
    that holds in both engines is about the method, one that flips is about an engine. An
    undecided verdict gives "undecided in PyBullet", "undecided in MuJoCo" or "undecided in
    both"; an absent one "not tested in ...".
    """
    verdicts = {"PyBullet": pybullet, "MuJoCo": mujoco}
    for engine, verdict in verdicts.items():
        if verdict is NOT_TESTED:
            return f"not tested in {engine}"
    undecided = [engine for engine, verdict in verdicts.items() if verdict is None]
    if len(undecided) == 2:
        return "undecided in both"
    if undecided:
        return f"undecided in {undecided[0]}"
    holds = [engine for engine, verdict in verdicts.items() if verdict is True]
    if len(holds) == 2:
        return "holds in both"
    if holds:
        return f"{holds[0]} only"
    return "neither"


@dataclass(frozen=True)
class EngineClaim:
    """A claim judged on a preset's campaign in each engine (``None``: that campaign cannot
    test it), and the two verdicts together (:func:`combined_verdict`)."""

    statement: str
    pybullet: Claim | None
    mujoco: Claim | None

    @property
    def together(self) -> str:
        """"holds in both", "PyBullet only", "MuJoCo only", "neither", "undecided in ..." or
        "not tested in ..."."""
        return combined_verdict(*(NOT_TESTED if c is None else c.agrees
                          for c in (self.pybullet, self.mujoco)))

    def verdict(self, engine: str) -> str:
        """The claim's verdict in ``engine`` ("pybullet" or "mujoco"): "agrees", "disagrees",
        "undecided" or "not tested"."""
        claim = self.pybullet if engine == "pybullet" else self.mujoco
        return "not tested" if claim is None else verdict_word(claim.agrees)

    def markdown(self) -> str:
        """One bullet: the verdicts together and the statement, then a bullet per engine with
        its verdict and evidence."""
        lines = [f"- **{self.together}**: {self.statement}"]
        for engine, name in ENGINE_NAMES.items():
            claim = self.pybullet if engine == "pybullet" else self.mujoco
            evidence = "" if claim is None else f" ({claim.evidence})"
            lines.append(f"  - {name}: **{self.verdict(engine)}**{evidence}")
        return "\n".join(lines)


def engine_claims(pybullet: CampaignData, mujoco: CampaignData) -> list[EngineClaim]:
    """The claims of a preset judged on its PyBullet campaign and its MuJoCo twin, matched by
    statement: those of the PyBullet campaign in its order, then any only the twin tests."""
    ours = {c.statement: c for c in campaign_claims(pybullet)}
    theirs = {c.statement: c for c in campaign_claims(mujoco)}
    statements = list(dict.fromkeys([*ours, *theirs]))
    return [EngineClaim(s, ours.get(s), theirs.get(s)) for s in statements]


__all__ = [
    "CLAIMS",
    "ENGINE_NAMES",
    "NOT_TESTED",
    "Claim",
    "EngineClaim",
    "Untested",
    "campaign_claims",
    "combined_verdict",
    "engine_claims",
    "verdict_word",
]
