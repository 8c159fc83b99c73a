"""``graspbo fit-weights STORE`` end to end on a synthetic store, and ``--weights @FILE``."""

from __future__ import annotations

import pytest
from lift_store import CONFOUNDED, TRUE_A, TRUE_B, TRUE_WEIGHTS, add_transports, write_lift_store
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.cli.optimize_options import parse_weights
from graspbo.store import RunStore


def test_fit_weights_prints_the_table_and_writes_what_optimize_reads(tmp_path) -> None:
    path = tmp_path / "runs.db"
    write_lift_store(path, runs=12, attempts=2).close()
    result = CliRunner().invoke(app, ["fit-weights", str(path)], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    words = " ".join(result.output.split())  # the table's title may wrap
    for text in ("fitted", "iso", "eps", "vol", "uni", "slope", "log-loss", "AUC",
                 "204 lift outcomes of 96 force-closure grasps", "1 object(s) (thing)",
                 "5-fold CV grouped by grasp", "one intercept per object"):
        assert text in words
    written = tmp_path / "weights.txt"
    assert f"weights: {written}" in result.output
    line = written.read_text()
    assert line.endswith("\n") and line.count("\n") == 1
    weights = parse_weights(None, f"@{written}")
    assert sum(weights) == pytest.approx(1.0, abs=1e-12)
    assert weights == pytest.approx(TRUE_WEIGHTS, abs=0.2)
    assert not list(tmp_path.glob(".weights.txt.*"))  # the atomic write left no temporary


def test_out_chooses_the_weights_file(tmp_path) -> None:
    path = tmp_path / "runs.db"
    write_lift_store(path, runs=10, attempts=1).close()
    out = tmp_path / "sub" / "w.txt"
    result = CliRunner().invoke(app, ["fit-weights", str(path), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert parse_weights(None, f"@{out}") == pytest.approx(
        [float(v) for v in out.read_text().split(",")])
    assert not (tmp_path / "weights.txt").exists()


def test_object_fits_one_objects_outcomes(tmp_path) -> None:
    path = tmp_path / "runs.db"
    write_lift_store(path, runs=20, attempts=2, objects=CONFOUNDED).close()
    runner = CliRunner()
    both = runner.invoke(app, ["fit-weights", str(path)], env={"COLUMNS": "250"})
    assert both.exit_code == 0, both.output
    assert "2 object(s) (brick, can)" in " ".join(both.output.split())
    one = runner.invoke(app, ["fit-weights", str(path), "--object", "can"],
                        env={"COLUMNS": "250"})
    assert one.exit_code == 0, one.output
    words = " ".join(one.output.split())
    assert "170 lift outcomes of 80 force-closure grasps" in words  # 10 of the 20 runs
    assert "1 object(s) (can)" in words
    missing = runner.invoke(app, ["fit-weights", str(path), "--object", "mug"])
    assert missing.exit_code == 2
    assert "no lift outcomes of object 'mug' (objects: brick, can)" in missing.output


def test_outcomes_that_favour_no_weighting_write_nothing(tmp_path) -> None:
    path = tmp_path / "runs.db"
    write_lift_store(path, runs=12, attempts=2, a=-TRUE_A, b=-TRUE_B).close()
    result = CliRunner().invoke(app, ["fit-weights", str(path)], env={"COLUMNS": "200"})
    assert result.exit_code == 1
    assert "fitted" in result.output  # the table still shows what was measured
    last = [line for line in result.output.splitlines() if line.strip()][-1]
    assert last.startswith("graspbo: error: the lift outcomes favour no weighting")
    assert not (tmp_path / "weights.txt").exists()


@pytest.mark.parametrize("setup", ["empty", "missing"])
def test_too_few_outcomes_is_one_line_exit_2(tmp_path, setup) -> None:
    path = tmp_path / "runs.db"
    if setup == "empty":
        write_lift_store(path, runs=1, attempts=2).close()  # 17 outcomes
    result = CliRunner().invoke(app, ["fit-weights", str(path)])
    assert result.exit_code == 2
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("graspbo: error: ")
    assert ("at least 20" if setup == "empty" else "no run store") in lines[0]
    assert not (tmp_path / "weights.txt").exists()


def test_weights_at_file(tmp_path) -> None:
    good = tmp_path / "w.txt"
    good.write_text("0.25,0.25,0.5,0\n")
    assert parse_weights(None, f"@{good}") == (0.25, 0.25, 0.5, 0.0)
    assert parse_weights(None, "0,0,1,0") == (0.0, 0.0, 1.0, 0.0)
    # five values weight the gravity support too; a zero fifth weight is the paper's four
    assert parse_weights(None, "0,0.25,0,0,0.75") == (0.0, 0.25, 0.0, 0.0, 0.75)
    assert parse_weights(None, "0,1,0,0,0") == (0.0, 1.0, 0.0, 0.0)
    assert parse_weights("sup", None) == (0.0, 0.0, 0.0, 0.0, 1.0)
    assert parse_weights(None, None) == ()  # the strategy's default (OptimizeConfig)


@pytest.mark.parametrize(("content", "message"), [
    (None, "does not exist"),
    ("", "one line"),
    ("0.5,0.5,0,0\n0,1,0,0\n", "one line"),
    ("0.5,0.5,0\n", "four comma-separated"),
    ("0.2,0.2,0.2,0.1,0.1,0.1,0.1\n", "or six with w6"),
    ("0.5,0.6,0,0\n", "sum to 1"),
    (b"\xff\xfe\n", "cannot read"),
])
def test_bad_weights_file_is_one_line_exit_2(tmp_path, content, message) -> None:
    path = tmp_path / "w.txt"
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        path.write_text(content)
    with pytest.raises(ValueError, match=message):
        parse_weights(None, f"@{path}")
    store = tmp_path / "runs.db"
    RunStore(store).close()
    result = CliRunner().invoke(app, ["optimize", "lego", "--weights", f"@{path}",
                                      "--store", str(store)])
    assert result.exit_code == 2
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0]


def test_a_resumed_run_keeps_the_weights_it_was_started_with(tmp_path) -> None:
    from graspbo.cli.optimize_options import stored_config, stored_weights
    from graspbo.optimize import OptimizeConfig
    from graspbo.optimize.loop import open_run

    path = tmp_path / "runs.db"
    # no store: nothing to keep, nothing created
    assert stored_weights(stored_config(path, "old")) == ()
    assert not path.exists()
    paper = OptimizeConfig(object="lego", mode="free", weights=(0.0, 1.0, 0.0, 0.0))
    with RunStore(path) as store:
        open_run(store, "old", paper, resume=False)
    assert stored_weights(stored_config(path, "old")) == (0.0, 1.0, 0.0, 0.0)
    assert stored_weights(stored_config(path, "new")) == ()
    # resuming with the weights the CLI would now pass is the same problem again
    with RunStore(path) as store:
        again = OptimizeConfig(object="lego", mode="free",
                               weights=stored_weights(stored_config(path, "old")))
        assert open_run(store, "old", again, resume=True) == []


def test_transport_outcomes_are_fitted_when_the_store_has_them(tmp_path) -> None:
    path = tmp_path / "runs.db"
    with write_lift_store(path, runs=10, attempts=1) as store:
        add_transports(store, lambda trial: trial < 4)
    wide = {"COLUMNS": "200"}
    result = CliRunner().invoke(app, ["fit-weights", str(path)], env=wide)
    assert result.exit_code == 0, result.output
    assert "80 transport outcomes of 80 force-closure grasps (40 carried" in " ".join(
        result.output.split())
    lifts = CliRunner().invoke(app, ["fit-weights", str(path), "--test", "lift"], env=wide)
    assert "lift outcomes of" in " ".join(lifts.output.split())
    wrong = CliRunner().invoke(app, ["fit-weights", str(path), "--test", "throw"])
    assert wrong.exit_code != 0 and "--test must be one of lift, transport" in wrong.output


def test_several_stores_are_fitted_as_one(tmp_path) -> None:
    first, second = tmp_path / "a" / "runs.db", tmp_path / "b" / "runs.db"
    first.parent.mkdir()
    second.parent.mkdir()
    write_lift_store(first, runs=6, attempts=2).close()
    with write_lift_store(second, runs=6, attempts=2, seed=1) as store:
        add_transports(store, lambda trial: trial < 4)
    wide = {"COLUMNS": "200"}
    lifts = CliRunner().invoke(app, ["fit-weights", str(first), str(second), "--test", "lift"],
                               env=wide)
    assert lifts.exit_code == 0, lifts.output
    assert "204 lift outcomes of 96 force-closure grasps" in " ".join(lifts.output.split())
    assert (first.parent / "weights.txt").is_file()  # next to the first store
    either = CliRunner().invoke(app, ["fit-weights", str(first), str(second)], env=wide)
    # one store holds transports: the transports of both (the first has none)
    assert "48 transport outcomes of 48 force-closure grasps (24 carried" in " ".join(
        either.output.split())


def test_compare_prints_one_metric_minus_another(tmp_path) -> None:
    path = tmp_path / "runs.db"
    write_lift_store(path, runs=12, attempts=2).close()
    result = CliRunner().invoke(app, ["fit-weights", str(path), "--compare", "iso,eps"])
    assert result.exit_code == 0, result.output
    assert "iso minus eps (one-metric models, the same held-out grasps): log-loss -" in \
        result.output
    wrong = CliRunner().invoke(app, ["fit-weights", str(path), "--compare", "iso"])
    assert wrong.exit_code != 0 and "--compare takes two metrics A,B" in wrong.output
