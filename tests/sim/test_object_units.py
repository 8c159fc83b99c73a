"""Issue 32, defect 8: a mesh in other units is refused naming the likely ``--scale``, and an
unknown object name gets a "did you mean"."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.sim.objects import ObjectNotFoundError
from graspbo.sim.objects.catalogue import closest_name, load_object
from graspbo.sim.objects.units import likely_units, units_hint

FINGER = 0.095  # the default hand's finger length, m


def box_obj(path: Path, size: tuple[float, float, float]) -> Path:
    """Write a closed box mesh of ``size`` (in the file's own numbers) to ``path``."""
    corners = [(x * size[0] / 2, y * size[1] / 2, z * size[2] / 2)
               for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    quads = [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)]
    lines = [f"v {x:g} {y:g} {z:g}" for x, y, z in corners]
    lines += [f"f {a} {b} {c}\nf {a} {c} {d}" for a, b, c, d in quads]
    path.write_text("\n".join(lines) + "\n")
    return path


def refusal(*args: str) -> str:
    """``graspbo ARGS`` ends in exit 2 with one line on stderr and nothing on stdout: the line."""
    result = CliRunner().invoke(app, list(args))
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert result.stdout == ""
    return lines[0]


@pytest.mark.parametrize(("extent", "units"), [
    (190.0, ["millimetres"]),  # a mustard bottle in mm
    (20.0, ["centimetres", "millimetres"]),  # in cm: mm would make it 20 mm, barely graspable
    (7.5, ["centimetres", "inches"]),  # in inches: 2.54 apart, both graspable sizes
    (0.19, []),  # in metres
    (5000.0, []),  # no usual unit makes it graspable
])
def test_the_likely_units_bring_the_size_into_the_graspable_range(extent, units):
    found = likely_units(extent, FINGER)
    assert [unit for unit, _ in found] == units
    for _, scale in found:
        assert 0.2 <= extent * scale / FINGER <= 5.0


def test_the_hint_names_the_scale_judged_on_the_mesh_own_numbers():
    assert units_hint(85.0, FINGER) == ("if its mesh is in millimetres, give --scale 0.001 "
                                        "(then 0.085 m across)")
    # --scale 0.01 given to a mesh in mm: 0.85 m as loaded, 85 in its own numbers
    assert units_hint(0.85, FINGER, scale=0.01) == ("if its mesh is in millimetres, give "
                                                    "--scale 0.001 (then 0.085 m across)")
    assert units_hint(0.085, FINGER) is None  # graspable as it is
    assert units_hint(0.085, FINGER, scale=0.001) is None  # graspable as scaled
    assert units_hint(5000.0, FINGER) is None  # no usual unit makes it graspable


@pytest.mark.parametrize(("size", "unit", "scale"), [
    ((60.0, 90.0, 190.0), "millimetres", "0.001"),
    ((6.0, 9.0, 19.0), "centimetres", "0.01"),
])
def test_a_mesh_in_other_units_is_refused_naming_its_scale(tmp_path, size, unit, scale):
    mesh = box_obj(tmp_path / "bottle.obj", size)
    line = refusal("optimize", str(mesh), "--mode", "free", "--store", str(tmp_path / "r.db"))
    assert "did not come to rest" in line
    hint = re.search(r"if its mesh is in (\w+), give --scale ([\d.]+) \(then ([\d.]+) m across\)",
                     line)
    assert hint is not None, line
    assert hint.group(1, 2) == (unit, scale)  # the likeliest first
    assert 0.19 <= float(hint[3]) <= 0.2, line  # the box's height, metres (and the margins)
    assert not (tmp_path / "r.db").exists()


def test_the_named_scale_makes_the_mesh_rest(tmp_path):
    mesh = box_obj(tmp_path / "bottle.obj", (60.0, 90.0, 190.0))
    result = CliRunner().invoke(app, ["optimize", str(mesh), "--mode", "free", "--scale",
                                      "0.001", "--init", "1", "--iterations", "0", "--no-lift",
                                      "--robustness", "0", "--format", "json", "-q",
                                      "--store", str(tmp_path / "r.db")])
    assert result.exit_code == 0, result.output
    assert "did not come to rest" not in result.stderr


@pytest.mark.parametrize(("typed", "meant"), [
    ("mustard", "mustard_bottle"),
    ("mustrad_bottle", "mustard_bottle"),
    ("006_mustard_bottle", "mustard_bottle"),  # the YCB set's own name
    ("YcbChipsCan", "chips_can"),
    ("drill", "power_drill"),
    ("lego_dulpo", "lego_duplo"),
    ("Mug", "mug"),
])
def test_an_unknown_name_gets_a_did_you_mean(tmp_path, typed, meant):
    assert closest_name(typed) == meant
    line = refusal("optimize", typed, "--mode", "free", "--store", str(tmp_path / "r.db"))
    assert line.startswith(f"graspbo: error: unknown object {typed!r} "
                           f"(did you mean {meant!r}?): give one of mug, lego")


def test_a_name_like_none_gets_no_guess():
    assert closest_name("teapot") is None
    with pytest.raises(ObjectNotFoundError, match=r"^unknown object 'teapot': give one of"):
        load_object("teapot")
