"""The ablation's cells: the paper's five, and y_gr with n_c counting contacts beside taxels."""

from __future__ import annotations

from graspbo.experiments import CampaignSpec
from graspbo.experiments.campaign import plan


def test_the_ablation_measures_both_readings_of_n_c() -> None:
    tasks = plan(CampaignSpec("ablation", reps=1))
    by_label = {t.label: t.config for t in tasks}
    assert list(by_label) == ["y_simple FH", "y_simple FM", "Cas. FM", "y_AR FM", "y_gr FM",
                              "y_gr FM, n_c contacts"]
    assert by_label["y_gr FM, n_c contacts"].contact_count == "contacts"
    assert {c.contact_count for label, c in by_label.items()
            if label != "y_gr FM, n_c contacts"} == {"taxels"}
    contacts, taxels = by_label["y_gr FM, n_c contacts"], by_label["y_gr FM"]
    assert (contacts.objective, contacts.mode, contacts.weights) == (
        taxels.objective, taxels.mode, taxels.weights)
    assert contacts.seed != taxels.seed  # its own cell, its own seeds
