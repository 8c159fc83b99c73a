"""``graspbo fit-weights STORE...``: Q_m weights learned from the lift outcomes in run stores
(the transport outcomes when one holds them)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.table import Table

from graspbo.cli.app import app, fail
from graspbo.cli.tables import print_table

if TYPE_CHECKING:
    from graspbo.choices import CheckTest
    from graspbo.experiments.lift_data import LiftOutcomes
    from graspbo.experiments.weight_fit import WeightFit

#: File name of the weights written next to the store when ``--out`` is not given.
DEFAULT_WEIGHTS_FILE = "weights.txt"


@app.command("fit-weights")
def fit_weights(
    stores: list[Path] = typer.Argument(..., metavar="STORE...",
                                        help="Run stores holding lift tests (campaigns' lift "
                                             "runs, robustness checks), fitted as one."),
    out: Path | None = typer.Option(None, "--out", help="Weights file for `optimize --weights "
                                                        "@FILE` (default: weights.txt next to "
                                                        "the first store)."),
    folds: int = typer.Option(5, help="Folds of the cross-validation, grouped by grasp."),
    seed: int = typer.Option(0, help="Seed of the folds and the bootstrap."),
    object_name: str | None = typer.Option(None, "--object", help="Fit to this object's lift "
                                                                  "outcomes alone."),
    test: str | None = typer.Option(None, "--test", help="The outcomes to fit: lift or "
                                                         "transport (default: transport when "
                                                         "the store holds any, else lift)."),
    compare: str | None = typer.Option(None, "--compare", metavar="A,B",
                                       help="Also print metric A's one-metric model's held-out "
                                            "scores minus metric B's (e.g. res,sup)."),
) -> None:
    """Fit Q_m weights to lift (or transport) outcomes, validate them held-out, and write
    them."""
    from graspbo.choices import CHECK_TESTS
    from graspbo.experiments.lift_data import join_outcomes, lift_outcomes
    from graspbo.experiments.weight_fit import compare_metrics
    from graspbo.experiments.weight_fit import fit_weights as fit
    from graspbo.files import atomic_write
    from graspbo.store import RunStore, StoreError

    for store in stores:
        if not store.is_file():
            raise fail(f"no run store at {store}")
    chosen = next((t for t in CHECK_TESTS if t == test), None)
    if test is not None and chosen is None:
        raise fail(f"--test must be one of {', '.join(CHECK_TESTS)}, got {test!r}")

    def read(test: CheckTest | None) -> list[LiftOutcomes]:
        parts = []
        for store in stores:
            with RunStore(store) as opened:
                parts.append(lift_outcomes(opened, test))
        return parts

    try:
        parts = read(chosen)
        if chosen is None and len({part.test for part in parts}) > 1:
            parts = read("transport")  # some stores hold transports: every store's
        outcomes = join_outcomes(parts)
        if object_name is not None:
            outcomes = outcomes.of_object(object_name)
        result = fit(outcomes, folds=folds, seed=seed)
        pair = None if compare is None else compare.split(",")
        if pair is not None and len(pair) != 2:
            raise ValueError(f"--compare takes two metrics A,B, got {compare!r}")
        difference = (None if pair is None else
                      compare_metrics(outcomes, pair[0], pair[1], folds=folds, seed=seed))
    except (StoreError, ValueError) as error:
        raise fail(str(error)) from None
    print_table(_table(result))
    if pair is not None and difference is not None:
        typer.echo(f"{pair[0]} minus {pair[1]} (one-metric models, the same held-out grasps): "
                   f"log-loss {difference[0].text()}, AUC {difference[1].text()}")
    typer.echo("one intercept per object; AUC: of a lift and a drop of the same object (in the "
               "same held-out fold), how often the lift has the higher Q_m. delta: fitted minus "
               "the row's model on the same held-out grasps, 95 % bootstrap interval over "
               "grasps; the fitted weights predict better where delta log-loss < 0 and delta "
               "AUC > 0")
    if not result.fitted.model.favours_weights:
        raise fail("the lift outcomes favour no weighting (every metric goes with drops, or "
                   "with nothing: fitted slope 0); no weights written", code=1)
    target = out if out is not None else stores[0].parent / DEFAULT_WEIGHTS_FILE
    try:
        atomic_write(target, result.weights_line() + "\n")
    except OSError as error:
        raise fail(f"cannot write the weights to {target}: {error}", code=1) from None
    typer.echo(f"weights: {target} (use: graspbo optimize OBJECT --weights @{target})")


def _table(result: WeightFit) -> Table:
    """The fitted and single-metric models' weights and held-out scores."""
    objects = ", ".join(result.object_names)
    verb = "carried" if result.test == "transport" else "lifted"
    table = Table(title=f"Q_m weights from {result.n_outcomes} {result.test} outcomes of "
                        f"{result.n_grasps} force-closure grasps ({result.n_lifts} {verb}, "
                        f"{result.excluded} without force closure left out) of "
                        f"{len(result.object_names)} object(s) ({objects}), "
                        f"{result.folds}-fold CV grouped by grasp")
    weights = [f"w{k} {term}" for k, term in enumerate(result.terms, start=1)]
    for column in ("model", *weights, "slope", "log-loss", "delta log-loss", "AUC",
                   "delta AUC"):
        table.add_column(column, justify="left" if column == "model" else "right")
    for score in (result.fitted, *result.singles):
        deltas = ["-" if d is None else d.text() for d in (score.delta_log_loss, score.delta_auc)]
        table.add_row(score.name, *(f"{w:.3f}" for w in score.model.weights),
                      f"{score.model.slope:.2f}", f"{score.log_loss:.3f}", deltas[0],
                      f"{score.auc:.3f}", deltas[1])
    return table
