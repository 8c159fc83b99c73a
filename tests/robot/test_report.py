"""Robot reports: validation, the wire format, and their conversion into scored outcomes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspbo.executor import Executor
from graspbo.grasp import QualityWeights
from graspbo.grasp.contact import Contact
from graspbo.objective import make_evaluation
from graspbo.outcome import GraspOutcome, GraspPose, LiftResult
from graspbo.robot import (
    FingertipReading,
    ReportError,
    ReportingRobot,
    RobotReport,
    TaxelLayout,
    report_to_outcome,
)

LAYOUT = TaxelLayout()
CENTER = np.array([0.0, 0.0, 0.05])
RADIUS = 0.03


def _patch_facing_center(direction: np.ndarray, load: float) -> FingertipReading:
    """A patch on the sphere of RADIUS around CENTER, +z pointing away from the centre, every
    taxel pressed with ``load`` newtons (so the contact is at the patch origin)."""
    z = direction / np.linalg.norm(direction)
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    rotation = np.column_stack([x, np.cross(z, x), z])
    taxels = np.zeros(LAYOUT.shape)
    taxels[..., 2] = load
    return FingertipReading(taxels=taxels, position=CENTER + RADIUS * z,
                            orientation=Rotation.from_matrix(rotation).as_quat())


def _three_finger_report(**kwargs) -> RobotReport:
    angles = np.deg2rad([0.0, 120.0, 240.0])
    tips = tuple(_patch_facing_center(np.array([np.cos(a), np.sin(a), 0.0]), 0.2 + 0.1 * i)
                 for i, a in enumerate(angles))
    return RobotReport(fingertips=tips, joint_angles=np.full(6, 0.8), **kwargs)


def test_report_contacts_are_where_the_patches_press() -> None:
    report = _three_finger_report()
    outcome = report_to_outcome(report, layout=LAYOUT, n_fingers=3, object_center=CENTER,
                                torque_scale=RADIUS)
    assert outcome.sensing == "tactile" and outcome.feasible
    assert [c.finger for c in outcome.contacts] == [0, 1, 2]
    for contact, tip in zip(outcome.contacts, report.fingertips, strict=True):
        np.testing.assert_allclose(contact.position, tip.position, atol=1e-15)
        inward = (CENTER - tip.position) / RADIUS
        np.testing.assert_allclose(contact.normal, inward, atol=1e-12)
        assert contact.force == pytest.approx(16 * tip.taxels[0, 0, 2])
    assert outcome.hand_jacobian is None  # no patch reported its Jacobian


def test_a_report_scores_as_the_same_grasp_built_by_hand() -> None:
    evaluate = make_evaluation("gr", QualityWeights(0.25, 0.25, 0.25, 0.25))
    report = _three_finger_report()
    from_report = evaluate(report_to_outcome(report, layout=LAYOUT, n_fingers=3,
                                             object_center=CENTER, torque_scale=RADIUS))
    contacts = []
    for i, a in enumerate(np.deg2rad([0.0, 120.0, 240.0])):
        u = np.array([np.cos(a), np.sin(a), 0.0])
        contacts.append(Contact(CENTER + RADIUS * u, -u, force=16 * (0.2 + 0.1 * i), finger=i))
    # every taxel of the three uniformly pressed 4x4 patches is a contact point
    by_hand = evaluate(GraspOutcome(feasible=True, tactile_contacts=tuple(contacts),
                                    sensing="tactile", object_center=CENTER,
                                    torque_scale=RADIUS, tactile_contact_points=48))
    assert from_report.Q_f == 1.0 and from_report.n_c == 48
    assert from_report.as_dict() == pytest.approx(by_hand.as_dict())


def test_patch_jacobians_become_contact_jacobians() -> None:
    rng = np.random.default_rng(2)
    base = _three_finger_report()
    tips = tuple(FingertipReading(t.taxels, t.position, t.orientation,
                                  jacobian=rng.normal(size=(6, 6))) for t in base.fingertips)
    report = RobotReport(fingertips=tips, joint_angles=base.joint_angles)
    outcome = report_to_outcome(report, layout=LAYOUT, n_fingers=3, object_center=CENTER,
                                torque_scale=RADIUS)
    # Every contact sits on its patch origin, so its Jacobian is the patch's linear rows.
    np.testing.assert_allclose(outcome.hand_jacobian, np.vstack([t.jacobian[:3] for t in tips]),
                               atol=1e-12)


@pytest.mark.parametrize(("flags", "reason"), [
    ({"reachable": False}, "no_ik"),
    ({"workbench_collision": True}, "workbench_collision"),
    ({"reachable": False, "workbench_collision": True}, "no_ik"),
])
def test_infeasible_reports_score_zero(flags, reason) -> None:
    outcome = report_to_outcome(_three_finger_report(**flags), layout=LAYOUT, n_fingers=3,
                                object_center=CENTER, torque_scale=RADIUS)
    assert not outcome.feasible and outcome.infeasible_reason == reason
    assert make_evaluation("gr")(outcome).y == 0.0


def test_colliding_links_failures_and_lifts_are_passed_on() -> None:
    lift = LiftResult(success=True, rise=0.05, slip=0.001)
    report = RobotReport(colliding_links=("palm", "finger0_proximal"), lift=lift)
    outcome = report_to_outcome(report, layout=LAYOUT, n_fingers=3, object_center=CENTER,
                                torque_scale=RADIUS)
    assert outcome.n_colliding_links == 2 and outcome.lift == lift
    evaluation = make_evaluation("gr")(outcome)
    assert evaluation.n_j == 2 and evaluation.AR == pytest.approx(np.exp(-0.2))
    failed = report_to_outcome(RobotReport(failure="object_lost"), layout=LAYOUT, n_fingers=3,
                               object_center=CENTER, torque_scale=RADIUS)
    assert make_evaluation("gr")(failed).Q_c == 0.0


def test_reports_that_do_not_fit_the_hand_name_the_field() -> None:
    report = _three_finger_report()
    with pytest.raises(ReportError) as error:
        report_to_outcome(report, layout=LAYOUT, n_fingers=2, object_center=CENTER,
                          torque_scale=RADIUS)
    assert error.value.field == "fingertips"
    with pytest.raises(ReportError) as error:
        report_to_outcome(report, layout=TaxelLayout(rows=3), n_fingers=3,
                          object_center=CENTER, torque_scale=RADIUS)
    assert error.value.field == "fingertips.0.taxels"


def test_report_validation() -> None:
    good = {"taxels": np.zeros((4, 4, 3)), "position": [0, 0, 0], "orientation": [0, 0, 0, 1]}
    with pytest.raises(ValueError, match="taxels"):
        FingertipReading(**{**good, "taxels": np.zeros((4, 4))})
    with pytest.raises(ValueError, match="finite"):
        FingertipReading(**{**good, "position": [0, np.nan, 0]})
    with pytest.raises(ValueError, match="unit quaternion"):
        FingertipReading(**{**good, "orientation": [0, 0, 0, 2]})
    with pytest.raises(ValueError, match="6, n_joints"):
        FingertipReading(**good, jacobian=np.zeros((3, 6)))
    tip = FingertipReading(**good, jacobian=np.zeros((6, 4)))
    with pytest.raises(ValueError, match="columns"):
        RobotReport(fingertips=(tip,), joint_angles=np.zeros(6))
    with pytest.raises(ValueError, match="failure"):
        RobotReport(failure="exploded")
    with pytest.raises(ValueError, match="same taxel shape"):
        RobotReport(fingertips=(FingertipReading(**good),
                                FingertipReading(**{**good, "taxels": np.zeros((3, 3, 3))})))


def test_reports_round_trip_through_their_wire_format() -> None:
    rng = np.random.default_rng(5)
    tips = tuple(FingertipReading(rng.normal(size=(4, 4, 3)), rng.normal(size=3),
                                  Rotation.random(random_state=i).as_quat(),
                                  jacobian=rng.normal(size=(6, 6))) for i in range(3))
    report = RobotReport(fingertips=tips, joint_angles=rng.normal(size=6),
                         colliding_links=("palm",), lift=LiftResult(False, 0.0, 0.0, "dropped"),
                         object_center=[0.0, 0.1, 0.2], wall_time=1.5)
    again = RobotReport.from_dict(report.to_dict())
    assert again.to_dict() == report.to_dict()


def test_reporting_robot_is_an_adapter_scoring_its_driver_reports() -> None:
    seen: list[GraspPose] = []

    def driver(pose: GraspPose, lift: bool) -> RobotReport:
        seen.append(pose)
        return _three_finger_report()

    robot = ReportingRobot(driver, bounds_lower=[-0.03, -0.03, 0.0],
                           bounds_upper=[0.03, 0.03, 0.1], center=CENTER)
    assert isinstance(robot, Executor)
    pose = GraspPose([0.0, 0.0, 0.2], [1.0, 0.0, 0.0, 0.0])
    outcome = robot.execute(pose)
    assert seen == [pose] and len(outcome.contacts) == 3
    assert outcome.n_fingertip_contacts == 48  # every taxel of the three patches presses
    assert robot.torque_scale == pytest.approx(np.linalg.norm([0.03, 0.03, 0.05]))
