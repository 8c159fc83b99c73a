"""``graspbo robots``: the robots a world can hold, and what their descriptions say."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Literal

import typer

from graspbo.cli.app import app, command_app, fail
from graspbo.cli.tables import print_table

if TYPE_CHECKING:
    from graspbo.robots.description import HandJoint


def _table(header: list[str], rows: list[list[str]]) -> None:
    from rich.table import Table

    table = Table(*header, show_header=any(header))
    for row in rows:
        table.add_row(*row)
    print_table(table)

robots_app = command_app(help="The robots a world can hold (built in, or a description file).")
app.add_typer(robots_app, name="robots")


def _summary(name: str) -> dict[str, object]:
    """What a robot's description says, JSON-ready."""
    from graspbo.robots import DescribedHand, describe_robot

    description = describe_robot(name)
    hand = description.hand
    record: dict[str, object] = {
        "name": description.name, "summary": description.summary,
        "description": str(description.source),
        "urdf": None if description.urdf is None else str(description.urdf),
        "modes": ["free", "arm"] if description.arm is not None else ["free"],
        "engines": ["pybullet", "mujoco"],
    }
    if hand.generated is not None:
        record["hand"] = {"generated": hand.generated}
    else:
        described = DescribedHand.from_description(description)
        record["hand"] = {
            "root": hand.root, "finger_length": described.finger_length,
            "joints": [_joint_record(joint, kind)
                       for joint, kind in zip(hand.joints, described.kinds, strict=True)],
            "fingers": [{"name": finger.name, "joints": list(finger.joints), "pad": finger.pad,
                         "taxels": finger.pad_frame is not None} for finger in hand.fingers],
        }
    arm = description.arm
    record["arm"] = None if arm is None else {
        "urdf": str(arm.urdf), "base": arm.base, "tip": arm.tip,
        "home": None if arm.home is None else list(arm.home)}
    return record


def _joint_record(joint: HandJoint, kind: str) -> dict[str, object]:
    """A hand joint as ``robots show`` gives it: its drive, or the joint it follows."""
    from graspbo.robots.description import JointCoupling

    if isinstance(joint, JointCoupling):
        return {"name": joint.name, "kind": kind, "follows": joint.follows,
                "ratio": joint.ratio, "offset": joint.offset}
    return {"name": joint.name, "kind": kind, "open": joint.open, "closed": joint.closed,
            "stiffness": joint.stiffness, "limit": joint.limit}


@robots_app.command("list")
def list_robots(
    output_format: Literal["table", "json"] = typer.Option("table", "--format",
                                                          help="Table or JSON."),
) -> None:
    """List the built-in robots."""
    from graspbo.robots import RobotDescriptionError, builtin_robots

    try:
        records = [_summary(name) for name in builtin_robots()]
    except RobotDescriptionError as error:
        raise fail(str(error)) from None
    if output_format == "json":
        typer.echo(json.dumps(records, sort_keys=True))
        return
    rows = [[str(r["name"]), "/".join(r["modes"]), "/".join(r["engines"]),  # type: ignore[arg-type]
             str(r["summary"])] for r in records]
    _table(["robot", "modes", "engines", "what"], rows)


@robots_app.command("show")
def show_robot(
    robot: str = typer.Argument(..., metavar="ROBOT",
                                help="A built-in robot or a robot description file (.toml)."),
    output_format: Literal["table", "json"] = typer.Option("table", "--format",
                                                          help="Table or JSON."),
) -> None:
    """Show what a robot's description says (validating it: one line and exit 2 if not)."""
    from graspbo.robots import RobotDescriptionError

    try:
        record = _summary(robot)
    except RobotDescriptionError as error:
        raise fail(str(error)) from None
    if output_format == "json":
        typer.echo(json.dumps(record, sort_keys=True))
        return
    hand = record["hand"]
    assert isinstance(hand, dict)
    rows = [["robot", str(record["name"])], ["what", str(record["summary"])],
            ["description", str(record["description"])], ["urdf", str(record["urdf"])],
            ["modes", "/".join(record["modes"])],  # type: ignore[arg-type]
            ["engines", "/".join(record["engines"])]]  # type: ignore[arg-type]
    if "generated" in hand:
        rows.append(["hand", f"generated ({hand['generated']})"])
    else:
        rows.append(["hand root", str(hand["root"])])
        rows.append(["finger length", f"{hand['finger_length']} m"])
        for joint in hand["joints"]:
            rows.append([f"joint {joint['name']}", f"{joint['kind']}: " + (
                f"follows {joint['follows']} (ratio {joint['ratio']}, offset {joint['offset']})"
                if "follows" in joint else f"{joint['open']} -> {joint['closed']}, "
                f"k {joint['stiffness']}, limit {joint['limit']}")])
        for finger in hand["fingers"]:
            rows.append([f"finger {finger['name']}",
                         f"joints {', '.join(finger['joints'])}; pad {finger['pad']}"
                         f"{' (taxels)' if finger['taxels'] else ''}"])
    arm = record["arm"]
    rows.append(["arm", "none (free-floating only)" if arm is None else
                 f"{arm['urdf']}" + (f" ({arm['base']} -> {arm['tip']})"  # type: ignore[index]
                                     if arm["base"] else "")])  # type: ignore[index]
    _table(["", ""], rows)
