"""Issue 16: bad input is one line on stderr and exit code 2 with the store byte-identical and
nothing written outside its folder; tables print whole; trial numbers are indices from 0."""

from __future__ import annotations

import hashlib
import logging
import os
import sys
from pathlib import Path

import pytest
from rich.console import Console

from graspbo.cli import main
from graspbo.store import RunStore, TrialRecord

LONG_NAME = "a-run-name-long-enough-to-be-cut-by-an-80-column-table-s0-20250101-120000"


def graspbo(capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
            *args: str) -> tuple[int, str, str]:
    """Run ``graspbo ARGS`` in this process: exit code, stdout, stderr."""
    monkeypatch.setattr(sys, "argv", ["graspbo", *args])
    monkeypatch.setenv("COLUMNS", "80")
    with pytest.raises(SystemExit) as ended:
        main()
    out, err = capfd.readouterr()
    return int(ended.value.code or 0), out, err


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture
def store(tmp_path: Path) -> Path:
    """A store (in its own folder) with one finished run of two trials."""
    path = tmp_path / "stores" / "runs.db"
    path.parent.mkdir()
    with RunStore(path) as opened:
        opened.create_run(LONG_NAME, {"kind": "optimize"}, 0)
        for index, y in enumerate((0.123456, 0.987654)):
            opened.append_trial(LONG_NAME, TrialRecord(
                index=index, phase="init", x=(0.1, 0.2), y=y,
                components={"Q_c": 1.0, "Q_f": 1.0, "Q_m": 0.5, "AR": 0.0, "CR": 0.8,
                            "n_j": 0, "n_c": 12}))
        opened.finish_run(LONG_NAME)
    return path


def one_line_exit_2(code: int, err: str, *words: str) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for word in words:
        assert word in lines[0], err


def optimize_refuses(capfd, monkeypatch, store: Path, obj: str, *words: str) -> None:
    """``graspbo optimize OBJ --mode free`` on ``store`` ends in one line holding ``words``,
    exit 2, with nothing on stdout and the store and its folder unchanged."""
    before, files = digest(store), listing(store.parent.parent)
    code, out, err = graspbo(capfd, monkeypatch, "optimize", obj, "--mode", "free",
                             "--store", str(store))
    one_line_exit_2(code, err, *words)
    assert out == ""
    assert digest(store) == before
    assert listing(store.parent.parent) == files


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--name", "../../escaped"], ["--name"]),
        (["--name", "a/b"], ["--name"]),
        (["--name", ".hidden"], ["--name"]),
        (["--resume", "../x"], ["--resume"]),
        (["--seed", "-5"], ["seed"]),
        (["--seed", str(2**32)], ["seed"]),
        (["--stiffness", "inf"], ["stiffness"]),
        (["--stiffness", "nan"], ["stiffness"]),
        (["--stiffness", "1e9"], ["stiffness"]),
        (["--format", "yaml"], ["--format"]),
        (["--mode", "flying"], ["--mode"]),
        (["--workers", "0"], ["--workers"]),
    ],
)
def test_bad_optimize_input_writes_nothing(capfd, monkeypatch, store, args, words):
    before, files = digest(store), listing(store.parent.parent)
    code, _out, err = graspbo(capfd, monkeypatch, "optimize", "lego", "--mode", "free",
                             "--init", "2", "--iterations", "0", "--no-lift",
                             "--store", str(store), *args)
    one_line_exit_2(code, err, *words)
    assert digest(store) == before
    assert listing(store.parent.parent) == files


@pytest.mark.parametrize("content", ["", "# only a comment\nv 0 0 0\n"])
def test_an_empty_mesh_is_one_line(capfd, monkeypatch, store, content):
    mesh = store.parent / "empty.obj"
    mesh.write_text(content)
    optimize_refuses(capfd, monkeypatch, store, str(mesh), "empty.obj", "no surface")


@pytest.mark.slow
def test_an_object_that_falls_off_the_table_is_one_line(capfd, monkeypatch, store):
    """PyBullet's duck mesh in its own units (2 m across, its URDF scales it by 0.05) falls off
    the table while settling: one line naming --scale, the store unchanged; scaled, it rests."""
    import pybullet_data

    from graspbo.sim.executor import SimExecutor
    from graspbo.sim.objects import ObjectPlacementError

    duck = Path(pybullet_data.getDataPath()) / "duck_vhacd.obj"
    optimize_refuses(capfd, monkeypatch, store, str(duck), "duck_vhacd", "did not come to rest",
                     "--scale")
    with pytest.raises(ObjectPlacementError):
        SimExecutor.build(str(duck), "free").close()
    with SimExecutor.build(str(duck), "free", scale=0.05) as scaled:
        low, high = scaled.object_bounds
        assert 0.05 < max(high - low) < 0.15


def test_an_object_put_off_the_table_creates_no_store(capfd, monkeypatch, tmp_path):
    # the world is built before the store is opened: a new store path stays absent
    folder = tmp_path / "fresh"
    folder.mkdir()
    code, out, err = graspbo(capfd, monkeypatch, "optimize", "lego", "--mode", "free",
                             "--object-pose", "5,5,0", "--store", str(folder / "runs.db"))
    one_line_exit_2(code, err, "did not come to rest", "--object-pose")
    assert out == ""
    assert listing(folder) == []


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("<robot", ["not readable XML"]),
        ("<robot name='empty'></robot>", ["not a URDF with a link", "0 links"]),
        ("<model><link name='a'/></model>", ["not a URDF with a link", "<model>"]),
        # well-formed, but its joint names a child link that does not exist
        ("<robot name='x'><link name='a'/><joint name='j' type='fixed'><parent link='a'/>"
         "<child link='missing'/></joint></robot>",
         ["PyBullet cannot load", "Cannot find child link for joint j"]),
    ],
    ids=["unclosed", "no-link", "not-a-robot", "pybullet-refuses"],
)
def test_a_broken_urdf_is_one_line(capfd, monkeypatch, store, text, words):
    urdf = store.parent / "broken.urdf"
    urdf.write_text(text)
    optimize_refuses(capfd, monkeypatch, store, str(urdf), "broken.urdf", *words)


SHEET_URDF = """<robot name="sheet"><link name="base">
<inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>
</inertial><collision><geometry><mesh filename="{mesh}"/></geometry></collision></link></robot>"""


def test_a_urdf_whose_collision_mesh_is_flat_is_one_line(capfd, monkeypatch, store):
    """A URDF's flat collision mesh loads as a hull without an inside (it used to run to "no
    contacts" without a word); the same footprint 2 cm thick is an object."""
    from graspbo.sim.executor import SimExecutor

    corners = [(-0.05, -0.05), (0.05, -0.05), (0.05, 0.05), (-0.05, 0.05)]
    flat = "".join(f"v {x} {y} 0\n" for x, y in corners) + "f 1 2 3\nf 1 3 4\n"
    (store.parent / "sheet.obj").write_text(flat)
    urdf = store.parent / "sheet.urdf"
    urdf.write_text(SHEET_URDF.format(mesh="sheet.obj"))
    optimize_refuses(capfd, monkeypatch, store, str(urdf), "'sheet'", "is flat",
                     "no inside to grasp")
    slab = flat + "".join(f"v {x} {y} 0.02\n" for x, y in corners) + "f 5 6 7\nf 5 7 8\n"
    (store.parent / "slab.obj").write_text(slab)
    (store.parent / "slab.urdf").write_text(SHEET_URDF.format(mesh="slab.obj"))
    with SimExecutor.build(str(store.parent / "slab.urdf"), "free") as executor:
        low, high = executor.object_bounds
        assert 0.015 < high[2] - low[2] < 0.03


def test_files_dir_refuses_names_outside_the_store_folder(tmp_path):
    from graspbo.store.run_files import files_dir

    assert files_dir(tmp_path / "runs.db", "mug-1.b") == tmp_path / "runs-files" / "mug-1.b"
    for bad in ("../../escaped", "a/b", "..", "", "/abs", "x" * 65):
        with pytest.raises(ValueError, match="letters, digits"):
            files_dir(tmp_path / "runs.db", bad)


def test_the_service_shares_the_run_name_pattern():
    from graspbo.service.schemas import StudyCreate
    from graspbo.store.names import NAME_PATTERN

    assert StudyCreate.model_fields["name"].metadata[0].pattern == NAME_PATTERN


def test_default_run_names_are_valid_names():
    from graspbo.cli.optimize import default_run_name
    from graspbo.store.names import check_run_name

    name = default_run_name(f"some dir{os.sep}my mesh (v2) ünïcode {'x' * 80}.obj", "arm",
                            "gr", 3)
    assert check_run_name(name) == name


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["runs", "list", "--format", "yaml"], ["--format", "yaml"]),
        (["runs", "show", LONG_NAME, "--format", "yaml"], ["--format"]),
        (["runs", "export", "--out", "/no/such/dir/x.csv"], ["/no/such/dir"]),
        (["runs", "export", "--format", "xml"], ["--format"]),
    ],
)
def test_bad_runs_input(capfd, monkeypatch, store, args, words):
    before, files = digest(store), listing(store.parent.parent)
    code, out, err = graspbo(capfd, monkeypatch, *args, "--store", str(store))
    one_line_exit_2(code, err, *words)
    assert out == ""
    assert digest(store) == before
    assert listing(store.parent.parent) == files


def test_ask_without_a_server_is_one_line_exit_2(capfd, monkeypatch, tmp_path):
    token = tmp_path / "token.txt"
    token.write_text("t" * 32)
    token.chmod(0o600)
    code, _out, err = graspbo(capfd, monkeypatch, "ask", "study", "--url",
                             "http://127.0.0.1:9", "--token-file", str(token))
    one_line_exit_2(code, err)


def test_runs_list_and_show_print_names_and_values_whole(capfd, monkeypatch, store):
    code, out, err = graspbo(capfd, monkeypatch, "runs", "list", "--store", str(store))
    assert code == 0, err
    assert LONG_NAME in out and "…" not in out
    code, out, err = graspbo(capfd, monkeypatch, "runs", "show", LONG_NAME, "--store",
                             str(store))
    assert code == 0, err
    assert "0.1235" in out and "0.9877" in out and "…" not in out


def _answer(trial: int, y: float, phase: str, *, best: int) -> dict:
    """A best-y answer as RunAnswer.as_dict() gives it."""
    return {"source": "best_y", "trial": trial, "phase": phase, "y": y,
            "pose": {"position": [0.0, 0.0, 0.2], "quaternion": [0.0, 0.0, 0.0, 1.0],
                     "params": {"x": 0.0}},
            "lifts": None, "attempts": None, "lift_rate_interval": None, "perturbation": None,
            "note": None, "best_y": {"trial": best, "y": y, "phase": phase}}


def test_trial_numbers_are_indices_from_zero(capfd, monkeypatch, store):
    from graspbo.cli.run_summary import summary_table

    _code, out, _err = graspbo(capfd, monkeypatch, "runs", "show", LONG_NAME, "--store",
                             str(store))
    rows = [line.split("│")[1].strip() for line in out.splitlines() if "│ init" in line]
    assert rows == ["0", "1"]
    summary = {
        "object": "lego", "mode": "free", "objective": "gr", "run": "r", "best_y": 0.9,
        "best_trial": 8, "best_phase": "bo", "best_components": {}, "best_pose": None,
        "answer": _answer(8, 0.9, "bo", best=8),
        "first_trial_above_0_5": 3, "n_trials": 10, "wall_time_s": 1.0,
        "simulation_time_s": 0.5, "optimizer_time_s": 0.4, "lift_time_s": 0.1, "lift": None,
        "robustness": {"summary": "trial #8 lifts 2 of 2 under x", "candidates": [
            # 2 of 2: Clopper-Pearson's lower bound is 0.025 ** (1 / 2)
            {"trial": 8, "y": 0.9, "lifts": 2, "attempts": 2,
             "lift_rate_interval": [0.025 ** 0.5, 1.0]}]},
    }
    console = Console(width=200, record=True)
    console.print(summary_table(summary))
    text = console.export_text()
    assert "trial #8 (bo)" in text and "trial #3" in text and "  trial #8 " in text
    assert "trial 9" not in text
    assert "Q_m weights" not in text  # a summary without weights gets no row
    console = Console(width=200, record=True)
    console.print(summary_table({**summary, "weights": [0.0, 0.25, 0.0, 0.0, 0.75]}))
    assert "iso 0, eps 0.25, vol 0, uni 0, sup 0.75" in console.export_text()


def test_a_file_object_is_named_by_its_file_in_the_title_and_by_its_path_in_a_row():
    from graspbo.cli.run_summary import summary_table

    path = "/data/objects/scans/2026/blob_513/blob_513.urdf"
    summary = {
        "object": path, "object_source": path, "mode": "arm", "objective": "gr", "run": "r",
        "best_y": 0.7, "best_trial": 4, "best_phase": "bo", "best_components": {},
        "answer": _answer(4, 0.7, "bo", best=4),
        "best_pose": None, "first_trial_above_0_5": None, "n_trials": 10, "wall_time_s": 1.0,
        "simulation_time_s": 0.5, "optimizer_time_s": 0.4, "lift_time_s": 0.0, "lift": None,
    }
    console = Console(width=120, record=True)
    console.print(summary_table(summary))
    lines = console.export_text().splitlines()
    assert "answer for blob_513.urdf, arm mode" in lines[0]
    assert any(path in line and "object" in line for line in lines[1:])


def test_help_lists_choices_and_no_flag_types(capfd, monkeypatch):
    for command in (["optimize"], ["runs", "list"], ["runs", "export"], ["demo"],
                    ["capability-map", "show"], []):
        code, out, err = graspbo(capfd, monkeypatch, *command, "--help")
        assert code == 0, err
        assert "<bool>" not in out, command
    code, out, _ = graspbo(capfd, monkeypatch, "optimize", "--help")
    for choices in ("<free|arm>", "<gr|ar|cp|simple>", "<table|json>", "<bo|random|sobol>"):
        assert choices in out
    code, out, _ = graspbo(capfd, monkeypatch, "capability-map", "show", "--help")
    assert "--out" in out and "--output" not in out


def test_a_capability_map_build_is_announced_on_stderr(capfd):
    from graspbo.cli.optimize_progress import announce_builds
    from graspbo.sim.arm.capability_cache import LOG

    with announce_builds(Console(stderr=True)):
        LOG.info("building the arm's capability map (about 15 s, cached afterwards)...")
    with announce_builds(Console(stderr=True, quiet=True)):
        LOG.info("not shown when quiet")
    out, err = capfd.readouterr()
    assert out == ""
    assert err.strip() == "building the arm's capability map (about 15 s, cached afterwards)..."
    assert LOG.level == logging.NOTSET and not LOG.handlers


def test_the_progress_line_keeps_its_times_and_eta_at_80_columns():
    import io
    import time

    from graspbo.cli.optimize_progress import check_caption, progress_bars

    buffer = io.StringIO()
    with progress_bars(Console(file=buffer, width=80)) as progress:
        task = progress.add_task("optimizing", total=70, y="", best="")
        progress.add_task("checking", total=100, start=False, y="",
                          best=check_caption(10, 10))
        progress.update(task, completed=33, y="y 0.123",
                        best="best 0.523 (Q_m=0.500, AR=0.000, CR=0.876)")
        time.sleep(0.05)
        progress.refresh()
    line, check = buffer.getvalue().splitlines()[-2:]
    assert "33/70" in line and "eta" in line and "y 0.123" in line and "best 0.523" in line
    assert "0:00:00" in line and "…" not in line.split("eta")[0]
    assert "0/100" in check and "eta" in check and "10 lifts x 10 grasps" in check


def test_the_check_gets_a_bar_of_its_own_below_the_trials(tmp_path, monkeypatch):
    """`graspbo optimize` shows the robustness check's lift attempts as they happen."""
    import io

    import graspbo.cli.optimize as cli
    from graspbo.optimize import CheckedRun, OptimizeConfig, run_loop

    seen: list[tuple[int, int]] = []

    def run_and_check(problem, store, name, *, resume, on_trial, on_check_attempt, on_replay,
                      lift_workers, on_open):
        assert lift_workers == 3  # what the command was given
        on_open()
        result = run_loop(problem, store, name, on_trial=on_trial, on_replay=on_replay)
        for done in range(1, 7):
            on_check_attempt(done, 6, 1)
            seen.append((done, 6))
        return CheckedRun(result, None)

    monkeypatch.setattr("graspbo.optimize.run_and_check", run_and_check)
    monkeypatch.setattr("graspbo.optimize.summarize", lambda *args, **kwargs: {})
    buffer = io.StringIO()
    config = OptimizeConfig(object="lego", mode="free", n_init=2, iterations=0,
                            robustness_candidates=2, robustness_attempts=3)
    cli.run_and_summarize(config, tmp_path / "runs.db", "r", False,
                          Console(file=buffer, width=100, force_terminal=False), 3)
    assert seen == [(d, 6) for d in range(1, 7)]
    lines = buffer.getvalue().splitlines()
    assert any(line.startswith("checking") and "6/6" in line for line in lines), lines
    assert any(line.startswith("optimizing") and "2/2" in line for line in lines), lines


def test_atomic_writes_get_the_umask_permissions(tmp_path):
    from graspbo.files import atomic_write

    umask = os.umask(0o022)
    try:
        path = atomic_write(tmp_path / "best_grasp.png", b"png")
    finally:
        os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o644


def test_a_resume_that_parts_from_its_stored_trials_is_said_in_one_line():
    from graspbo.cli.optimize_progress import replay_warning

    assert replay_warning(0, None) is None  # a new run
    assert replay_warning(35, 35) is None  # replayed exactly
    line = replay_warning(35, 12)
    assert line is not None and "#12" in line and "\n" not in line


def test_a_resume_of_another_kind_of_run_or_other_settings_is_one_line_before_any_build(
        capfd, monkeypatch, tmp_path):
    from dataclasses import asdict

    from graspbo.optimize import OptimizeConfig

    def no_world(*_args, **_kwargs):
        raise AssertionError("the world was built for a resume that is refused")

    monkeypatch.setattr("graspbo.optimize.GraspProblem", no_world)
    monkeypatch.delenv("GRASPBO_YCB_DIR", raising=False)
    store = tmp_path / "runs.db"
    with RunStore(store) as runs:
        runs.create_run("camp", {"kind": "campaign", "preset": "metrics", "seed": 0}, 0)
        started = OptimizeConfig(object="lego", mode="free", seed=7)
        runs.create_run("opt", {"kind": "optimize", **asdict(started)}, 7)
    before = digest(store)
    code, out, err = graspbo(capfd, monkeypatch, "optimize", "lego", "--mode", "free",
                             "--resume", "camp", "--store", str(store))
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "run 'camp' is of kind 'campaign', not an optimization" in err
    code, out, err = graspbo(capfd, monkeypatch, "optimize", "lego", "--mode", "free",
                             "--seed", "9", "--resume", "opt", "--store", str(store))
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "was started with other settings: seed 7 (now 9); resume it" in err
    assert digest(store) == before
