"""A campaign's data for its page: the report's table "ours (paper)", claims, convergence."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from fake_runs import write_sample_store
from fastapi.testclient import TestClient
from made_runs import CAMPAIGN

from graspbo.dashboard import campaigns, create_app
from graspbo.experiments import paper
from graspbo.experiments.results import load_campaign
from graspbo.experiments.tables import campaign_table
from graspbo.store import ReadOnlyRunStore


@pytest.fixture
def view(made_store: Path) -> dict:
    reply = TestClient(create_app(made_store)).get("/api/campaign",
                                                   params={"name": CAMPAIGN.name})
    assert reply.status_code == 200
    return reply.json()


def test_the_table_is_the_reports_with_the_papers_values(made_store: Path, view: dict) -> None:
    with ReadOnlyRunStore(made_store) as reader:
        table = campaign_table(load_campaign(reader, CAMPAIGN.name))
    assert view["table"] == {"title": table.title, "header": table.header, "rows": table.rows,
                             "note": table.note}
    assert view["table"]["title"].startswith("Table IV.")
    means = view["table"]["rows"][0]
    theirs = paper.TRANSFER["chips_can"]["mean"]
    for cell, metric in zip(means[2:], ("iso", "eps", "vol", "uni"), strict=True):
        assert re.fullmatch(rf"\d\.\d{{4}} \({theirs[metric]:.4f}\)", cell)
    # 4 metrics x 2 reps x 3 trials, for the paper's cells and their robust twins
    assert (view["runs"], view["finished"], view["trials"]) == (16, 16, 48)
    assert view["table"]["rows"][2][1] == "Mean outcome, robust"
    assert view["preset"]["table"] == "Table IV" and view["problem"] is None
    assert (view["status"], view["state"], view["state_text"]) == ("finished",) * 3
    assert [claim["statement"] for claim in view["claims"]] == [
        "Q_v is least reliable on transfer",
        "(graspbo, not the paper) the robust answers lift more often than the paper's optima"]


def test_convergence_is_the_mean_best_so_far_with_a_band_in_0_1(made_store: Path,
                                                                view: dict) -> None:
    (panel,) = view["convergence"]["panels"]
    assert panel["title"] == "Pringles (chips can)" and panel["n_init"] == 2
    labels = ["w1 = 1", "w2 = 1", "w3 = 1", "w4 = 1"]
    assert [line["label"] for line in panel["lines"]] == labels + [f"{label}, robust"
                                                                   for label in labels]
    with ReadOnlyRunStore(made_store) as reader:
        data = load_campaign(reader, CAMPAIGN.name)
    for line, (robust, weights) in zip(panel["lines"], [(r, w) for r in (False, True)
                                                        for w in np.eye(4)], strict=True):
        runs = [o for o in data.optimizations
                if np.allclose(o.weights, weights) and o.robust == robust]
        best = np.array([[max(t.y for t in o.trials[: i + 1]) for i in range(3)] for o in runs])
        points = np.array(line["points"])
        assert line["n_runs"] == len(runs) == 2
        assert line["band"] is False  # two runs: the chart leaves the band out
        assert line["legend"] == f"{line['label']} (n=2, too few runs for a band)"
        assert points[:, 0].tolist() == [0, 1, 2]  # trial numbers start at 0
        assert np.allclose(points[:, 1], best.mean(axis=0))
        half = 12.7062047 * best.std(axis=0, ddof=1) / np.sqrt(2)  # t(0.975, 1 dof)
        assert np.allclose(points[:, 2], np.clip(best.mean(axis=0) - half, 0, 1), atol=1e-6)
        assert np.allclose(points[:, 3], np.clip(best.mean(axis=0) + half, 0, 1), atol=1e-6)
    assert view["convergence"]["ylabel"] == "best y_gr so far"


def test_the_view_is_kept_while_the_campaign_is_unchanged(
    made_store: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    client = TestClient(create_app(made_store))
    first = client.get("/api/campaign", params={"name": CAMPAIGN.name}).text

    def unexpected(*_args: object) -> None:
        raise AssertionError("an unchanged campaign was read again")

    monkeypatch.setattr(campaigns, "load_campaign", unexpected)
    assert client.get("/api/campaign", params={"name": CAMPAIGN.name}).text == first


def test_unknown_presets_and_names(tmp_path: Path) -> None:
    store = tmp_path / "runs.db"
    write_sample_store(store)
    client = TestClient(create_app(store))
    camp = client.get("/api/campaign", params={"name": "camp"}).json()
    assert camp["table"] is None and camp["convergence"] is None
    assert "unknown preset 'smoke'" in camp["problem"]
    assert camp["runs"] == 0  # its runs are no campaign optimizations (no campaign in extra)
    for name in ("mug-free", "nothing"):
        reply = client.get("/api/campaign", params={"name": name})
        assert reply.status_code == 404
        assert f"no campaign named {name!r}" in reply.json()["detail"]
