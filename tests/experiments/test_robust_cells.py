"""The robust twin cells of Tables IV and V: same seeds as the paper's cells, the default
search, the answer chosen by the robustness check and then lift-tested."""

from __future__ import annotations

from collections import Counter

import pytest

from graspbo.experiments import CampaignSpec, run_campaign
from graspbo.experiments.campaign import plan
from graspbo.experiments.results import load_campaign
from graspbo.experiments.tables import campaign_table
from graspbo.optimize.robustness import ROBUSTNESS_RUN
from graspbo.store import RunStore


@pytest.mark.parametrize("preset", ["transfer", "real"])
def test_each_paper_cell_has_a_robust_twin_on_its_seeds(preset: str) -> None:
    tasks = plan(CampaignSpec(preset, reps=2, objects=("chips_can",)))
    paper = {(t.cell_key, t.rep): t for t in tasks if not t.robust}
    robust = [t for t in tasks if t.robust]
    assert len(robust) == len(paper) > 0
    for task in robust:
        twin = paper[(task.cell_key.removesuffix("-graspbo"), task.rep)]
        assert task.config.seed == twin.config.seed
        assert task.run != twin.run
        assert (task.config.strategy, twin.config.strategy) == ("graspbo", "paper")
        assert task.run_names()[1].endswith("/robustness")
    assert len({t.config.seed for t in paper.values()}) == len(paper)


@pytest.fixture(scope="module")
def real_campaign(tmp_path_factory, ycb_dir):
    """A tiny Table V campaign (chips can, free hand): one paper run and its robust twin."""
    path = tmp_path_factory.mktemp("robust") / "runs.db"
    spec = CampaignSpec("real", objects=("chips_can",), ycb_dir=ycb_dir, reps=1, n_init=6,
                        iterations=4, mode="free")
    run_campaign(spec, path)
    return path, spec


def test_the_robust_answer_is_the_candidate_lifting_most_and_is_what_is_tested(
        real_campaign) -> None:
    path, spec = real_campaign
    with RunStore(path) as store:
        data = load_campaign(store, spec.campaign_name)
        (robust,) = data.part(robust=True).optimizations
        (plain,) = data.part(robust=False).optimizations
        check = store.trials(f"{robust.run}/{ROBUSTNESS_RUN}")
    assert robust.seed == plain.seed
    assert check, "the robustness check lifted no candidate"
    # independently of check_robustness: the candidate with most lifts, ties by the higher y
    lifts = Counter(int(r.components["trial"]) for r in check if r.y > 0)
    tried = {int(r.components["trial"]) for r in check}
    y = {t.index: t.y for t in robust.trials}
    chosen = max(sorted(tried), key=lambda i: (lifts[i], y[i]))
    assert [int(t.components["trial"]) for t in robust.lift_real] == [chosen]
    assert robust.answer.index == chosen
    # the check never used the test's placement (attempt 1)
    assert min(int(r.components["attempt"]) for r in check) == 2
    assert plain.answer.index == plain.best.index


def test_table_v_has_a_robust_row_beside_the_papers(real_campaign) -> None:
    path, spec = real_campaign
    with RunStore(path) as store:
        table = campaign_table(load_campaign(store, spec.campaign_name))
    names = [row[0] for row in table.rows]
    assert names == ["Pringles (chips can)", "Pringles (chips can), robust"]
    assert table.rows[1][3].endswith("(–)") and not table.rows[0][3].endswith("(–)")
    assert "Robust rows" in table.note
