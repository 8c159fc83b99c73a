"""The campaign report: the paper's tables "ours (paper)", convergence figures and galleries.

``write_report`` reads campaigns from a run store and writes ``results.md`` with the figures in
a ``results/`` folder beside it, all checked before anything is written and moved into place
only when whole. It also checks the paper's claims that the campaign can test
(:mod:`graspbo.experiments.claims`).
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from graspbo.experiments.claims import campaign_claims
from graspbo.experiments.presets import PRESETS, get_preset
from graspbo.experiments.results import CampaignData, campaign_names, load_campaign
from graspbo.experiments.tables import campaign_table, object_name
from graspbo.store import ReadOnlyRunStore

YLABEL = {"ablation": "best y_simple so far", "objects": "best y_gr so far",
          "metrics": "best y_gr so far", "transfer": "best y_gr so far",
          "real": "best y_gr so far"}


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


__all__ = [
    "FIGURES",
    "YLABEL",
    "ReportDestinationError",
    "campaign_heading",
    "campaign_section",
    "check_destination",
    "read_campaigns",
    "write_report",
]
