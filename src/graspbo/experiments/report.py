"""The campaign report: the paper's tables "ours (paper)", convergence figures and galleries.

``write_report`` reads campaigns from a run store and writes ``results.md`` with the figures in
a ``results/`` folder beside it, all checked before anything is written and moved into place
only when whole. It also checks the paper's claims that the campaign can test
(:mod:`graspbo.experiments.claims`).

A preset run in both engines (a PyBullet campaign and its MuJoCo twin: :func:`pair_engines`)
gets one section: each table cell reads "PyBullet / MuJoCo (paper)" (:func:`engine_table`),
each claim gives its verdict in each engine and the two together, and a table near the top of
the report sums up the claims across engines (:func:`engine_claims_summary`). The engines share
a cell rather than each having a table of its own because the engines are compared on the
same quantity, next to the paper's number: in one cell the three numbers the comparison needs
are side by side, where two stacked tables (Table IV has up to 14 rows) make the reader match
rows between them. A cell grows by one number, which even Table I's eight columns take. In counts
the spaced slash separates the engines and the unspaced one is the fraction
(``1/10 / 2/10 (0/10)``). A preset run in one engine only is reported as before.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from graspbo.experiments.claims import (
    ENGINE_NAMES,
    EngineClaim,
    campaign_claims,
    engine_claims,
)
from graspbo.experiments.presets import PRESETS, get_preset
from graspbo.experiments.results import CampaignData, campaign_names, load_campaign
from graspbo.experiments.tables import Table, campaign_table, object_name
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
    lines = [campaign_heading(data), "",
             f"- Budget: {_budget(data)}",
             f"- Machine: {_machine(data)}",
             f"- Wall time: {data.wall_time:.0f} s over {len(data.sessions)} invocation(s)",
             "", campaign_table(data).markdown(), ""]
    lines += _figures(data, figures, link_base, gallery=gallery)
    claims = campaign_claims(data)
    if claims:
        lines += ["Paper claims:", "", *(c.markdown() for c in claims), ""]
    return "\n".join(lines)


def _figures(data: CampaignData, figures: Path, link_base: str, *, gallery: bool) -> list[str]:
    """Markdown lines of the campaign's convergence figure and gallery, drawn into
    ``figures``."""
    from graspbo.experiments.plots import (
        convergence_panels,
        render_convergence,
        render_gallery,
    )

    lines: list[str] = []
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
    return lines


def engine_of(data: CampaignData) -> str:
    """The physics engine a campaign ran in ("pybullet" unless its record names another)."""
    return str(data.record.get("engine", "pybullet"))


@dataclass(frozen=True)
class EnginePair:
    """A preset's campaign in PyBullet and its twin in MuJoCo (:func:`pair_engines`)."""

    pybullet: CampaignData
    mujoco: CampaignData

    @property
    def preset(self) -> str:
        """The preset both ran."""
        return self.pybullet.preset

    @property
    def name(self) -> str:
        """Both campaigns' names."""
        return f"{self.pybullet.name} and {self.mujoco.name}"

    def claims(self) -> list[EngineClaim]:
        """The preset's claims judged in each engine (:func:`engine_claims`)."""
        return engine_claims(self.pybullet, self.mujoco)


#: What a campaign and its twin in the other engine have in common: the preset, the budget and
#: every setting but the engine. Not the seed, nor where the YCB models are, nor the real
#: preset's Q_m weights, which each engine's campaign takes from its own transfer campaign
#: (``--transfer``; Table V's note gives each engine's).
TWIN_KEYS = ("preset", "reps", "n_init", "iterations", "mode", "perturbation", "robot")


def _twin_key(data: CampaignData) -> str:
    return json.dumps([data.record.get(k) for k in TWIN_KEYS], sort_keys=True)


def pair_engines(data: list[CampaignData]) -> list[CampaignData | EnginePair]:
    """``data`` with each PyBullet campaign that has a MuJoCo twin paired with it, in the
    PyBullet campaign's place (the twin leaves its own).

    A twin has the same preset, budget and settings (:data:`TWIN_KEYS`) in MuJoCo. The MuJoCo
    campaign named like the PyBullet one with ``-mujoco`` (what ``graspbo campaign --engine
    mujoco`` calls it) is the twin; otherwise campaigns named otherwise pair when exactly one of
    each engine has those settings. Every other campaign stays on its own.
    """
    pybullet = [d for d in data if engine_of(d) == "pybullet"]
    mujoco = [d for d in data if engine_of(d) == "mujoco"]
    twins: dict[str, CampaignData] = {}
    for campaign in pybullet:
        for twin in mujoco:
            if twin.name == f"{campaign.name}-mujoco" and _twin_key(twin) == _twin_key(campaign):
                twins[campaign.name] = twin
    paired = {t.name for t in twins.values()}
    left = [d for d in pybullet if d.name not in twins]
    for campaign in left:
        same = [d for d in left if _twin_key(d) == _twin_key(campaign)]
        candidates = [t for t in mujoco
                      if t.name not in paired and _twin_key(t) == _twin_key(campaign)]
        if len(same) == 1 and len(candidates) == 1:
            twins[campaign.name] = candidates[0]
            paired.add(candidates[0].name)
    out: list[CampaignData | EnginePair] = []
    for campaign in data:
        if campaign.name in twins and engine_of(campaign) == "pybullet":
            out.append(EnginePair(campaign, twins[campaign.name]))
        elif not (engine_of(campaign) == "mujoco" and campaign.name in paired):
            out.append(campaign)
    return out


#: The columns that label a row (not "ours (paper)" cells) of each preset's table.
LABEL_COLUMNS = {"ablation": 2, "objects": 1, "metrics": 2, "transfer": 2, "real": 1}

_MISSING = "–"


def _split_cell(text: str) -> tuple[str, str | None]:
    """``("ours", "paper")`` of an "ours (paper)" cell; ``(text, None)`` of any other."""
    if text.endswith(")") and " (" in text:
        ours, _, theirs = text[:-1].rpartition(" (")
        return ours, theirs
    return text, None


def _keyed_rows(table: Table, labels: int) -> dict[tuple[str, ...], list[str]]:
    """The rows by their labels, a blank first label (a further row of the same object) taken
    from the row above."""
    rows: dict[tuple[str, ...], list[str]] = {}
    first = ""
    for row in table.rows:
        if labels > 1 and row[0] == "" and any(row[1:labels]):
            key = (first, *row[1:labels])
        else:
            first = row[0]
            key = tuple(row[:labels])
        rows.setdefault(key, row)
    return rows


def _merged_order(ours: list[tuple[str, ...]],
                  theirs: list[tuple[str, ...]]) -> list[tuple[str, ...]]:
    """``ours`` with each key only in ``theirs`` placed after the key it follows there."""
    order = list(ours)
    previous: tuple[str, ...] | None = None
    for key in theirs:
        if key not in order:
            order.insert(0 if previous is None else order.index(previous) + 1, key)
        previous = key
    return order


def _engine_cell(in_pybullet: str | None, in_mujoco: str | None) -> str:
    """The "PyBullet / MuJoCo (paper)" cell of each engine's "ours (paper)" cell (``None``:
    that engine's table lacks it)."""
    if in_pybullet is None and in_mujoco is None:
        return f"{_MISSING} / {_MISSING} ({_MISSING})"
    if in_pybullet is None or in_mujoco is None:
        value, reference = _split_cell(in_pybullet if in_pybullet is not None
                                       else in_mujoco or "")
        pybullet, mujoco = (value, _MISSING) if in_pybullet is not None else (_MISSING, value)
    else:
        (pybullet, reference), (mujoco, other) = _split_cell(in_pybullet), _split_cell(in_mujoco)
        if reference is None and other is None:  # not an "ours (paper)" cell
            return in_pybullet if in_pybullet == in_mujoco else f"{in_pybullet} / {in_mujoco}"
        reference = reference if reference is not None else other
    return f"{pybullet} / {mujoco} ({reference if reference is not None else _MISSING})"


def _engine_sentence(ours: str, theirs: str) -> str:
    """One sentence of a table's note from the sentences of each engine's: the same one once
    (the runs "in each engine"), or the part after their common ``label: `` for each engine."""
    if ours == theirs:
        return ours.replace("Ours: ", "Ours, in each engine: ", 1)
    common = next((i for i, (a, b) in enumerate(zip(ours, theirs, strict=False)) if a != b),
                  min(len(ours), len(theirs)))
    cut = ours.rfind(": ", 0, common)
    head = "" if cut < 0 else ours[:cut + 2]
    if not head:
        return f"PyBullet: {ours}; MuJoCo: {theirs}"
    return f"{head}PyBullet {ours[len(head):]}; MuJoCo {theirs[len(head):]}"


def _engine_note(pybullet: Table, mujoco: Table) -> str:
    """The note of a table with both engines: sentence by sentence, each engine's where they
    differ (the runs, Table V's weights)."""
    ours, theirs = (t.note.removesuffix(".").split(". ") for t in (pybullet, mujoco))
    if len(ours) != len(theirs):
        return f"PyBullet: {pybullet.note} MuJoCo: {mujoco.note}"
    note = ". ".join(_engine_sentence(a, b) for a, b in zip(ours, theirs, strict=True))
    return note + "." if pybullet.note.endswith(".") else note


def engine_table(pybullet: Table, mujoco: Table, labels: int) -> Table:
    """One table of a preset's two tables (PyBullet's, MuJoCo's), each cell "PyBullet /
    MuJoCo (paper)" ("–" for a value one engine lacks), rows and columns matched by their
    labels (``labels``: how many leading columns label a row)."""
    columns = _merged_order([(h,) for h in pybullet.header[labels:]],
                            [(h,) for h in mujoco.header[labels:]])
    ours, theirs = _keyed_rows(pybullet, labels), _keyed_rows(mujoco, labels)
    our_index = {h: i for i, h in enumerate(pybullet.header) if i >= labels}
    their_index = {h: i for i, h in enumerate(mujoco.header) if i >= labels}
    rows = []
    for key in _merged_order(list(ours), list(theirs)):
        shown = ours.get(key) or theirs[key]
        row = list(shown[:labels])
        for (column,) in columns:
            mine = ours.get(key)
            other = theirs.get(key)
            row.append(_engine_cell(
                None if mine is None or column not in our_index else mine[our_index[column]],
                None if other is None or column not in their_index
                else other[their_index[column]]))
        rows.append(row)
    return Table(f"{pybullet.title}; PyBullet / MuJoCo (paper)",
                 [*pybullet.header[:labels], *(c for (c,) in columns)], rows,
                 _engine_note(pybullet, mujoco))


def engine_pair_section(pair: EnginePair, figures: Path, link_base: str, *,
                        gallery: bool = True) -> str:
    """Markdown of a preset run in both engines: each engine's budget, machine and wall time,
    the table with both engines in each cell, both engines' figures, the claims judged in
    each."""
    both = CampaignData(pair.name, pair.pybullet.record,
                        [*pair.pybullet.optimizations, *pair.mujoco.optimizations])
    campaigns = {"PyBullet": pair.pybullet, "MuJoCo": pair.mujoco}
    lines = [campaign_heading(both), ""]
    budgets = {engine: _budget(d) for engine, d in campaigns.items()}
    if len(set(budgets.values())) == 1:
        lines.append(f"- Budget, both engines: {budgets['PyBullet']}")
    else:
        lines += [f"- Budget, {engine}: {budget}" for engine, budget in budgets.items()]
    lines += [f"- Machine, {engine}: {_machine(d)}" for engine, d in campaigns.items()]
    lines += [f"- Wall time, {engine}: {d.wall_time:.0f} s over {len(d.sessions)} "
              "invocation(s)" for engine, d in campaigns.items()]
    table = engine_table(campaign_table(pair.pybullet), campaign_table(pair.mujoco),
                         LABEL_COLUMNS[pair.preset])
    lines += ["", table.markdown(), ""]
    for campaign in campaigns.values():
        lines += _figures(campaign, figures, link_base, gallery=gallery)
    claims = pair.claims()
    if claims:
        lines += ["Paper claims, in PyBullet and in MuJoCo:", "",
                  *(c.markdown() for c in claims), ""]
    return "\n".join(lines)


def engine_claims_summary(pairs: list[EnginePair]) -> str:
    """Markdown of the claims of every preset run in both engines: a table of each claim's
    verdict in PyBullet, in MuJoCo, and the two together ("" when no preset has a claim)."""
    rows = [[get_preset(pair.preset).table, claim.statement,
             *(claim.verdict(engine) for engine in ENGINE_NAMES), f"**{claim.together}**"]
            for pair in pairs for claim in pair.claims()]
    if not rows:
        return ""
    table = Table("Paper claims in both engines",
                  ["table", "claim", *ENGINE_NAMES.values(), "together"], rows,
                  "A disagreement that holds in both engines is about the method; one that "
                  "flips between them is about an engine. Undecided: the 95 % interval of the "
                  "difference contains 0 in that engine.")
    return "\n".join(["## Paper claims in PyBullet and in MuJoCo", "",
                      f"Presets run in both engines: {', '.join(p.name for p in pairs)}.", "",
                      table.markdown(), ""])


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
    reported = pair_engines(data)
    pairs = [r for r in reported if isinstance(r, EnginePair)]
    if pairs:
        sections += [
            "Where a preset ran in both physics engines (a PyBullet campaign and its MuJoCo "
            "twin of the same preset and budget), its table's cells read **PyBullet / MuJoCo "
            "(paper)** and each claim gives its verdict in each engine and the two together: "
            "*holds in both*, *PyBullet only*, *MuJoCo only* or *neither* (*undecided in* an "
            "engine whose 95 % interval contains 0). A disagreement that holds in both engines "
            "is about the method; one that flips between them is about an engine.", "",
        ]
        summary = engine_claims_summary(pairs)
        if summary:
            sections.append(summary)
    with _staging(out) as stage:
        figures = stage / FIGURES
        figures.mkdir()
        sections += [engine_pair_section(r, figures, FIGURES, gallery=gallery)
                     if isinstance(r, EnginePair)
                     else campaign_section(r, figures, FIGURES, gallery=gallery)
                     for r in reported]
        (stage / "results.md").write_text("\n".join(sections).rstrip() + "\n", encoding="utf-8")
        return _publish(stage, out)


__all__ = [
    "FIGURES",
    "LABEL_COLUMNS",
    "TWIN_KEYS",
    "YLABEL",
    "EnginePair",
    "ReportDestinationError",
    "campaign_heading",
    "campaign_section",
    "check_destination",
    "engine_claims_summary",
    "engine_of",
    "engine_pair_section",
    "engine_table",
    "pair_engines",
    "read_campaigns",
    "write_report",
]
