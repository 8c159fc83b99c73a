"""The report of a preset run in both engines: cells "PyBullet / MuJoCo (paper)", each claim's
verdict in each engine and the two together, the summary near the top; a campaign without its
twin reported as before."""

from __future__ import annotations

import re

import pytest
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.experiments import paper, report
from graspbo.experiments.claims import NOT_TESTED, combined_verdict, engine_claims
from graspbo.experiments.report import (
    EnginePair,
    campaign_section,
    engine_pair_section,
    pair_engines,
    write_report,
)
from graspbo.experiments.results import CampaignData, Optimization
from graspbo.store import TrialRecord

runner = CliRunner()

AR_CP = "AR beats the collision penalty CP"


def _trial(index: int, y: float) -> TrialRecord:
    return TrialRecord(index=index, phase="init", x=(0.0,), y=y, components={"y_simple": y},
                       timings={"simulation": 0.5, "optimizer": 0.5})


def _run(label: str, ys: list[float], *, rep: int, obj: str = "mustard_bottle",
         weights: tuple[float, ...] = (0, 1, 0, 0)) -> Optimization:
    return Optimization(run=f"c/{obj}/{label}/r{rep}", cell=f"{obj}/{label}/{weights}",
                        label=label, object=obj, mode="arm", objective="gr",
                        weights=tuple(float(w) for w in weights), world="ideal", rep=rep,
                        seed=rep, n_init=1, trials=tuple(_trial(i, y) for i, y in enumerate(ys)),
                        finished=True)


def _campaign(name: str, preset: str, runs: list[Optimization], *, engine: str | None = None,
              iterations: int = 2) -> CampaignData:
    record = {"kind": "campaign", "preset": preset, "seed": 0, "reps": 3, "n_init": 1,
              "iterations": iterations, "mode": None, "weights": None, "perturbation": {},
              "ycb_dir": None, **({} if engine is None else {"engine": engine})}
    return CampaignData(name, record, runs)


#: The found y_simple of three repetitions: AR well above CP, well below it, or no telling.
HIGH, LOW, SPREAD = [0.80, 0.82, 0.78], [0.20, 0.22, 0.18], [0.30, 0.50, 0.70]
AR_OVER_CP = {True: (HIGH, LOW), False: (LOW, HIGH), None: (SPREAD, [0.45, 0.50, 0.55])}


def _ar_cp(name: str, agrees: bool | None, engine: str | None = None) -> CampaignData:
    """An ablation campaign of only the AR and CP cells, whose claim "AR beats CP" the values
    decide as ``agrees`` says (each run's found grasp is its only trial)."""
    ar, cp = AR_OVER_CP[agrees]
    runs = [_run("y_AR FM", [v], rep=i) for i, v in enumerate(ar)]
    runs += [_run("Cas. FM", [v], rep=i) for i, v in enumerate(cp)]
    return _campaign(name, "ablation", runs, engine=engine)


@pytest.mark.parametrize(("pybullet", "mujoco", "word"), [
    (True, True, "holds in both"),
    (True, False, "PyBullet only"),
    (False, True, "MuJoCo only"),
    (False, False, "neither"),
    (None, True, "undecided in PyBullet"),
    (False, None, "undecided in MuJoCo"),
    (None, None, "undecided in both"),
    (NOT_TESTED, True, "not tested in PyBullet"),
])
def test_two_verdicts_say_one_phrase(pybullet, mujoco, word) -> None:
    assert combined_verdict(pybullet, mujoco) == word


VERDICT = {True: "agrees", False: "disagrees", None: "undecided"}
CASES = [(True, True, "holds in both"), (True, False, "PyBullet only"),
         (False, True, "MuJoCo only"), (False, False, "neither"),
         (None, False, "undecided in PyBullet"), (True, None, "undecided in MuJoCo")]


@pytest.mark.parametrize(("pybullet", "mujoco", "word"), CASES)
def test_a_claim_is_judged_in_each_engine_and_in_both(pybullet, mujoco, word,
                                                      tmp_path) -> None:
    pair = EnginePair(_ar_cp("ablation", pybullet),
                      _ar_cp("ablation-mujoco", mujoco, "mujoco"))
    (claim,) = engine_claims(pair.pybullet, pair.mujoco)
    assert claim.statement == AR_CP
    assert (claim.verdict("pybullet"), claim.verdict("mujoco")) == (VERDICT[pybullet],
                                                                    VERDICT[mujoco])
    assert claim.together == word
    text = engine_pair_section(pair, tmp_path, "figures", gallery=False)
    bullet = text.split(f"- **{word}**: {AR_CP}\n", 1)[1].splitlines()
    assert bullet[0].startswith(f"  - PyBullet: **{VERDICT[pybullet]}** (AR - CP ")
    assert bullet[1].startswith(f"  - MuJoCo: **{VERDICT[mujoco]}** (AR - CP ")
    # the verdicts of the section are the engines' own, not a mix
    assert f"- **{VERDICT[pybullet]}**: {AR_CP}" in campaign_section(
        pair.pybullet, tmp_path, "figures", gallery=False)


def test_a_cell_holds_both_engines_and_the_paper(tmp_path) -> None:
    theirs = paper.ABLATION["mustard_bottle"]
    pybullet = _campaign("ablation", "ablation", [
        _run("y_gr FM", [0.1, 0.6, 0.3], rep=0), _run("y_gr FM", [0.2, 0.2, 0.8], rep=1)])
    mujoco = _campaign("ablation-mujoco", "ablation", [
        _run("y_gr FM", [0.5, 0.1], rep=0), _run("y_gr FM", [0.3], rep=1),
        _run("y_AR FM", [0.25], rep=0), _run("y_AR FM", [0.35], rep=1)], engine="mujoco")
    text = engine_pair_section(EnginePair(pybullet, mujoco), tmp_path, "figures",
                               gallery=False)
    assert "| object |  | y_gr FM | y_AR FM |" in text
    # mean and max of the found grasps: (0.6 + 0.8) / 2, 0.8; (0.5 + 0.3) / 2, 0.5
    assert (f"| Mustard bottle | Mean | 0.700 / 0.400 ({theirs['y_gr FM']['mean']:.3f}) "
            f"| – / 0.300 ({theirs['y_AR FM']['mean']:.3f}) |") in text
    assert (f"| Mustard bottle | Max. | 0.800 / 0.500 ({theirs['y_gr FM']['max']:.3f}) "
            f"| – / 0.350 ({theirs['y_AR FM']['max']:.3f}) |") in text
    assert "PyBullet / MuJoCo (paper)" in text
    assert "## Table I: ablation and ablation-mujoco (" in text


def test_objects_and_counts_of_one_engine_only_stay_in_their_rows(tmp_path) -> None:
    w1 = (1, 0, 0, 0)
    pybullet = _campaign("metrics", "metrics", [
        _run("w1 = 1", [0.1, 0.6], rep=0, weights=w1), _run("w1 = 1", [0.1, 0.2], rep=1,
                                                             weights=w1)])
    mujoco = _campaign("metrics-mujoco", "metrics", [
        _run("w1 = 1", [0.7, 0.1], rep=0, weights=w1),
        _run("w1 = 1", [0.9], rep=0, weights=w1, obj="ycb_mug")], engine="mujoco")
    text = engine_pair_section(EnginePair(pybullet, mujoco), tmp_path, "figures",
                               gallery=False)
    ours, mug = paper.METRICS["mustard_bottle"], paper.METRICS["ycb_mug"]
    lines = text.splitlines()
    # 1 s a trial: the first run got above 0.5 after 2 s, the MuJoCo one after 1 s
    start = lines.index(f"| Mustard bottle | time (s) | 2.00 / 1.00 ({ours['time']['iso']:.2f})"
                        f" | – / – ({ours['time']['eps']:.2f}) | – / – "
                        f"({ours['time']['vol']:.2f}) | – / – ({ours['time']['uni']:.2f}) |")
    assert lines[start + 1].startswith(
        f"|  | y_gr < 0.5 | 1/2 / 0/1 (0/{paper.METRICS_REPS}) | 0/0 / 0/0 ")
    assert lines[start + 2].startswith(f"| Mug | time (s) | – / 1.00 ({mug['time']['iso']:.2f})")
    assert lines[start + 3].startswith("|  | y_gr < 0.5 | – / 0/1 (0/")


def _names(reported) -> list[str | tuple[str, str]]:
    return [(r.pybullet.name, r.mujoco.name) if isinstance(r, EnginePair) else r.name
            for r in reported]


def test_twins_pair_by_name_or_alone_and_only_with_the_same_budget() -> None:
    ablation = _ar_cp("ablation", True)
    twin = _ar_cp("ablation-mujoco", True, "mujoco")
    other = _campaign("objects-mujoco", "objects", [_run("y_gr w2 = 1", [0.3], rep=0)],
                      engine="mujoco")
    longer = _campaign("ablation-1+5-mujoco", "ablation", twin.optimizations,
                       engine="mujoco", iterations=5)
    assert _names(pair_engines([other, ablation, longer, twin])) == [
        "objects-mujoco", ("ablation", "ablation-mujoco"), "ablation-1+5-mujoco"]
    # named otherwise: the only MuJoCo campaign of the same settings
    mine = _ar_cp("mine-in-mujoco", False, "mujoco")
    assert _names(pair_engines([ablation, mine])) == [("ablation", "mine-in-mujoco")]
    # two PyBullet campaigns of those settings: no telling which, so none pairs
    seed = _ar_cp("ablation-seed1", True)
    assert _names(pair_engines([ablation, seed, mine])) == [
        "ablation", "ablation-seed1", "mine-in-mujoco"]
    assert _names(pair_engines([ablation, longer])) == ["ablation", "ablation-1+5-mujoco"]
    # the twin's name with another budget (named so by hand): no twin
    named = _campaign("ablation-mujoco", "ablation", twin.optimizations, engine="mujoco",
                      iterations=5)
    assert _names(pair_engines([ablation, named])) == ["ablation", "ablation-mujoco"]


def test_real_campaigns_pair_with_the_weights_of_their_own_transfer(tmp_path) -> None:
    runs = [_run("Q_m", [0.4], rep=0)]
    pybullet = _campaign("real", "real", runs)
    pybullet.record["weights"] = [0.25, 0.25, 0.25, 0.25]
    mujoco = _campaign("real-mujoco", "real", runs, engine="mujoco")
    mujoco.record["weights"] = [0.4, 0.2, 0.2, 0.2]
    assert _names(pair_engines([pybullet, mujoco])) == [("real", "real-mujoco")]
    text = engine_pair_section(EnginePair(pybullet, mujoco), tmp_path, "figures",
                               gallery=False)
    assert ("Q_m weights (w1..w4): PyBullet 0.250, 0.250, 0.250, 0.250; MuJoCo 0.400, 0.200, "
            "0.200, 0.200. ") in text
    assert "Ours, in each engine: 1 optimizations per cell, 1 trials each." in text
    robot = _campaign("real-mujoco", "real", runs, engine="mujoco")
    robot.record["robot"] = "panda"
    assert _names(pair_engines([pybullet, robot])) == ["real", "real-mujoco"]


def _report(monkeypatch, tmp_path, data: list[CampaignData], name: str) -> str:
    monkeypatch.setattr(report, "read_campaigns", lambda _store, _campaigns: data)
    return write_report(tmp_path / "runs.db", tmp_path / name, gallery=False).read_text()


def test_the_report_sums_up_the_claims_across_engines_first(monkeypatch, tmp_path) -> None:
    pybullet, mujoco = _ar_cp("ablation", True), _ar_cp("ablation-mujoco", False, "mujoco")
    text = _report(monkeypatch, tmp_path, [pybullet, mujoco], "both")
    summary = text.index("## Paper claims in PyBullet and in MuJoCo")
    assert summary < text.index("## Table I")
    assert "| table | claim | PyBullet | MuJoCo | together |" in text
    assert f"| Table I | {AR_CP} | agrees | disagrees | **PyBullet only** |" in text
    assert len(re.findall(r"^## Table", text, re.MULTILINE)) == 1  # no section of the twin
    assert "## Table I: ablation and ablation-mujoco (" in text
    assert "- Machine, MuJoCo: no recorded session" in text


def test_a_campaign_without_its_twin_is_reported_as_before(monkeypatch, tmp_path) -> None:
    theirs = paper.ABLATION["mustard_bottle"]["y_gr FM"]
    ablation = _campaign("ablation", "ablation", [
        _run("y_gr FM", [0.1, 0.6, 0.3], rep=0), _run("y_gr FM", [0.2, 0.2, 0.8], rep=1)])
    other = _campaign("objects-mujoco", "objects", [_run("y_gr w2 = 1", [0.3], rep=0)],
                      engine="mujoco")
    alone = _report(monkeypatch, tmp_path, [ablation], "alone")
    beside = _report(monkeypatch, tmp_path, [ablation, other], "beside")
    assert f"| Mustard bottle | Mean | 0.700 ({theirs['mean']:.3f}) |" in alone
    for text in (alone, beside):
        assert "PyBullet" not in text and " / " not in text.split("## Table I", 1)[1].split(
            "## Table II", 1)[0]
        assert "- Budget: " in text and "- Wall time: 0 s over 0 invocation(s)" in text
    assert "MuJoCo" not in alone
    # the MuJoCo campaign of another preset changes nothing before its own section
    assert beside.startswith(alone.rstrip("\n"))
    assert "## Table II: objects-mujoco (" in beside


@pytest.mark.slow
def test_tiny_campaigns_in_both_engines_share_one_section(tmp_path, ycb_dir) -> None:
    store = tmp_path / "runs.db"
    common = ["ablation", "--reps", "2", "--init", "3", "--iterations", "2", "--objects",
              "mustard_bottle", "--store", str(store), "--ycb-dir", ycb_dir, "--quiet"]
    for engine in ("pybullet", "mujoco"):
        result = runner.invoke(app, ["campaign", *common, "--engine", engine])
        assert result.exit_code == 0, result.output
    out = tmp_path / "report"
    result = runner.invoke(app, ["report", str(store), "--out", str(out), "--no-gallery"])
    assert result.exit_code == 0, result.output
    text = (out / "results.md").read_text()
    assert "## Table I: ablation-3+2 and ablation-3+2-mujoco (" in text
    assert "## Table I: ablation-3+2-mujoco" not in text
    fh = paper.ABLATION["mustard_bottle"]["y_simple FH"]["mean"]
    assert re.search(rf"\| Mustard bottle \| Mean \| \d\.\d{{3}} / \d\.\d{{3}} \({fh:.3f}\) \|",
                     text)
    rows = re.findall(r"^\| Table I \| (.+?) \| (\w+) \| (\w+) \| \*\*(.+?)\*\* \|$", text,
                      re.MULTILINE)
    assert [r[0] for r in rows] == ["adding the arm and workbench lowers the mean outcome",
                                    "adding AR then CR raises the mean outcome", AR_CP]
    word = {("agrees", "agrees"): "holds in both", ("agrees", "disagrees"): "PyBullet only",
            ("disagrees", "agrees"): "MuJoCo only", ("disagrees", "disagrees"): "neither"}
    for _claim, ours, theirs, together in rows:
        if "undecided" in (ours, theirs):
            engines = [e for e, v in (("PyBullet", ours), ("MuJoCo", theirs))
                       if v == "undecided"]
            expected = "undecided in both" if len(engines) == 2 else f"undecided in {engines[0]}"
        else:
            expected = word[ours, theirs]
        assert together == expected
    pictures = {p.name for p in (out / "results").iterdir()}
    assert pictures == {"ablation-3+2-convergence.png", "ablation-3+2-mujoco-convergence.png"}
    for name in pictures:
        assert f"](results/{name})" in text


@pytest.mark.parametrize("preset", ["ablation", "objects", "metrics", "transfer", "real"])
def test_every_table_has_both_engines_in_each_cell(preset, tmp_path) -> None:
    def runs(engine: str) -> list[Optimization]:
        made = []
        for rep in range(2):
            for i, weights in enumerate(((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0),
                                         (0, 0, 0, 1))):
                run = _run(f"w{i + 1} = 1", [0.3, 0.6 + 0.1 * rep], rep=rep, weights=weights,
                           obj="ycb_mug" if engine == "mujoco" and i == 0 else "mustard_bottle")
                made.append(Optimization(**{**run.__dict__, "lift_real": (_trial(0, 1.0),)}))
        return made

    pair = EnginePair(_campaign(preset, preset, runs("pybullet")),
                      _campaign(f"{preset}-mujoco", preset, runs("mujoco"), engine="mujoco"))
    text = engine_pair_section(pair, tmp_path, "figures", gallery=False)
    table = [line for line in text.splitlines() if line.startswith("| ")]
    header, rows = table[0].split("|")[1:-1], table[2:]
    assert rows
    labels = report.LABEL_COLUMNS[preset]
    for row in rows:
        cells = [c.strip() for c in row.split("|")[1:-1]]
        assert len(cells) == len(header), row
        for value in cells[labels:]:
            assert re.fullmatch(r"\S+ / \S+ \(\S+\)", value), (row, value)
