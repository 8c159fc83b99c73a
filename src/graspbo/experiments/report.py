"""The campaign report: the paper's tables "ours (paper)", convergence figures and galleries.

``write_report`` reads campaigns from a run store and writes ``results.md`` with the figures in
a ``results/`` folder beside it, all checked before anything is written and moved into place
only when whole. It also checks the paper's claims that the campaign can test.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.experiments import paper
from graspbo.experiments.intervals import Interval, mean_difference, proportion_difference
from graspbo.experiments.presets import METRICS, PRESETS, get_preset
from graspbo.experiments.results import (
    CampaignData,
    campaign_names,
    found_values,
    lift_successes,
    lift_tally,
    load_campaign,
    time_to_threshold,
)
from graspbo.experiments.tables import campaign_table, object_name
from graspbo.store import ReadOnlyRunStore

YLABEL = {"ablation": "best y_simple so far", "objects": "best y_gr so far",
          "metrics": "best y_gr so far", "transfer": "best y_gr so far",
          "real": "best y_gr so far"}


@dataclass(frozen=True)
class Claim:
    """A statement of the paper, and whether our campaign agrees: by the 95 % interval of the
    difference the statement is about (undecided when it contains 0)."""

    statement: str
    agrees: bool | None
    evidence: str

    def markdown(self) -> str:
        """One bullet: verdict, statement, evidence."""
        verdict = {True: "agrees", False: "disagrees", None: "undecided"}[self.agrees]
        return f"- **{verdict}**: {self.statement} ({self.evidence})"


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


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]+", "-", name)


def _budget(data: CampaignData) -> str:
    preset = get_preset(data.preset)
    reps = max((len(v) for v in data.cells().values()), default=0)
    n_init, iterations = data.record["n_init"], data.record["iterations"]
    full = (reps, n_init, iterations) == (preset.reps, preset.n_init, preset.iterations)
    mode = data.record.get("mode")
    label = "the paper's budget" if full else (
        f"reduced budget (paper: {preset.reps} x {preset.n_init}+{preset.iterations})")
    forced = f", every cell in {mode} mode" if mode else ""
    return f"{reps} optimizations per cell x ({n_init} initial + {iterations} BO trials): " \
           f"{label}{forced}"


def campaign_heading(data: CampaignData) -> str:
    """The Markdown heading of a campaign's section: its table, name, what the preset runs and
    the objects this campaign ran (``2 objects: Pringles (chips can), Mug``)."""
    preset = get_preset(data.preset)
    objects = data.objects()
    count = "1 object" if len(objects) == 1 else f"{len(objects)} objects"
    names = ", ".join(object_name(o) for o in objects)
    return f"## {preset.table}: {data.name} ({preset.description}; {count}: {names})"


def _machine(data: CampaignData) -> str:
    if not data.sessions:
        return "no recorded session"
    machine = data.sessions[-1].machine
    backends = sorted({s.backend for s in data.sessions})
    load = machine.get("load_1min")
    load_text = f", load {load:.1f} at start" if load is not None else ""
    codes = sorted({s.code for s in data.sessions if s.code})
    code_text = f"; code {', '.join(codes)}" if codes else ""
    return (f"{machine.get('cpu')}, {machine.get('cores')} cores{load_text}; "
            f"{', '.join(backends)}{code_text}")


def campaign_section(data: CampaignData, figures: Path, link_base: str, *,
                     gallery: bool = True) -> str:
    """Markdown of one campaign: budget, machine, wall time, table, figures, claims."""
    from graspbo.experiments.plots import (
        convergence_panels,
        render_convergence,
        render_gallery,
    )

    lines = [campaign_heading(data), "",
             f"- Budget: {_budget(data)}",
             f"- Machine: {_machine(data)}",
             f"- Wall time: {data.wall_time:.0f} s over {len(data.sessions)} invocation(s)",
             "", campaign_table(data).markdown(), ""]
    slug = _slug(data.name)
    panels = convergence_panels(data)
    if panels:
        path = render_convergence(panels, figures / f"{slug}-convergence.png",
                                  ylabel=YLABEL[data.preset],
                                  title=f"{data.name}: mean best-so-far, 95 % band")
        lines += [f"![convergence of {data.name}]({link_base}/{path.name})", ""]
    if gallery:
        gallery_path = render_gallery(data, figures / f"{slug}-gallery.png")
        if gallery_path is not None:
            lines += [f"![best grasps of {data.name}]({link_base}/{gallery_path.name})", ""]
    claims = campaign_claims(data)
    if claims:
        lines += ["Paper claims:", "", *(c.markdown() for c in claims), ""]
    return "\n".join(lines)


#: The folder of a report's figures, beside its ``results.md``.
FIGURES = "results"


class ReportDestinationError(ValueError):
    """The report cannot be written where it was asked for (checked before anything is)."""


def read_campaigns(store_path: str | Path,
                   campaigns: list[str] | None = None) -> list[CampaignData]:
    """The ``campaigns`` of the store (default all, in the order of the paper's tables), read
    without writing anything.

    Raises
    ------
    ValueError
        The store holds no campaign, none of the given names, or a campaign of a preset this
        graspbo does not know.
    StoreError
        The file is not a readable run store.
    """
    with ReadOnlyRunStore(store_path) as store:
        names = campaigns or campaign_names(store)
        if not names:
            raise ValueError(f"{store_path} holds no campaign; run `graspbo campaign` first")
        data = [load_campaign(store, name) for name in names]
    for campaign in data:
        try:
            get_preset(campaign.preset)
        except ValueError as error:
            raise ValueError(f"campaign {campaign.name!r}: {error}") from None
    if not campaigns:
        # the paper's order (Tables I to V), whatever order the campaigns ran in
        order = list(PRESETS)
        data.sort(key=lambda d: order.index(d.preset))
    return data


def _nearest_existing(path: Path) -> Path:
    """``path`` or the closest of its ancestors that exists."""
    return next(p for p in (path, *path.parents) if p.exists())


def check_destination(out: Path) -> None:
    """Refuse a report folder ``out`` that cannot take ``results.md`` and its figures: a file,
    or a folder (or, where they do not exist yet, the closest existing ancestor) that this
    process may not write.

    Raises
    ------
    ReportDestinationError
        One line naming the path that stands in the way.
    """
    for path in (out, out / FIGURES):
        if path.exists() and not path.is_dir():
            raise ReportDestinationError(f"cannot write the report to {out}: {path} is not a "
                                         "folder")
    if (out / "results.md").is_dir():
        raise ReportDestinationError(f"cannot write the report to {out}: {out / 'results.md'} "
                                     "is a folder")
    for path in (out, out / FIGURES):
        folder = _nearest_existing(path.absolute())
        if not folder.is_dir():
            raise ReportDestinationError(f"cannot write the report to {out}: {folder} is not "
                                         "a folder")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise ReportDestinationError(f"cannot write the report to {out}: {folder} is not "
                                         "writable")


@contextmanager
def _staging(out: Path) -> Iterator[Path]:
    """A private folder on ``out``'s file system (in ``out`` or its closest existing ancestor)
    to write the report into; removed at the end, whatever happened."""
    stage = Path(tempfile.mkdtemp(prefix=".graspbo-report-",
                                  dir=_nearest_existing(out.absolute())))
    try:
        yield stage
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _publish(stage: Path, out: Path) -> Path:
    """Move the staged figures into ``out/results`` and then ``results.md`` into ``out``, each
    file replaced in one step; return the path of ``results.md``."""
    figures = out / FIGURES
    figures.mkdir(parents=True, exist_ok=True)
    for figure in sorted((stage / FIGURES).iterdir()):
        os.replace(figure, figures / figure.name)
    path = out / "results.md"
    os.replace(stage / "results.md", path)
    return path


def write_report(store_path: str | Path, out_dir: str | Path, *,
                 campaigns: list[str] | None = None, gallery: bool = True) -> Path:
    """Write ``out_dir/results.md`` and its figures (in ``out_dir/results``) for
    ``campaigns`` (default all, in the order of the paper's tables).

    Everything is checked and read first, then drawn into a private folder, and only a report
    drawn whole is moved into ``out_dir``: a refusal or a failure writes nothing there.

    Raises
    ------
    ValueError
        The store holds no campaign, or none of the given names
        (:class:`ReportDestinationError`: ``out_dir`` cannot be written).
    StoreError
        The file is not a readable run store.
    """
    data = read_campaigns(store_path, campaigns)
    out = Path(out_dir)
    check_destination(out)
    sections = [
        "# Reproduced results", "",
        "Generated by `graspbo report` from the campaigns in the run store "
        f"`{Path(store_path).name}`. Each table cell reads **ours (paper)**; figures show the "
        "mean best-so-far outcome over the repetitions with its 95 % t-interval band, cut to "
        "the score's range [0, 1] and drawn only for three or more repetitions (the grey span "
        "is the initial design). Galleries show each cell's best grasp, rendered from the "
        "simulator, its contacts ringed. Each campaign names the machine it ran on, its wall "
        "time, and the source revision at the start of each invocation (`+dirty`: with "
        "uncommitted changes in the work tree).", "",
        "The paper's real robot is replaced by a perturbed simulation "
        "(`graspbo.sim.perturbed`): contacts only through the noisy 4x4 taxels, an object "
        "friction coefficient drawn per execution, an object pose error, and finger joint "
        "errors with a changed stiffness from the tendon pretension. Its numbers are compared "
        "with the paper's real-robot numbers (Tables IV and V) as a model of that gap, not as "
        "a replacement for the robot.", "",
    ]
    with _staging(out) as stage:
        figures = stage / FIGURES
        figures.mkdir()
        sections += [campaign_section(d, figures, FIGURES, gallery=gallery) for d in data]
        (stage / "results.md").write_text("\n".join(sections).rstrip() + "\n", encoding="utf-8")
        return _publish(stage, out)
