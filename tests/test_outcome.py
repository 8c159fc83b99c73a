import numpy as np
import pytest

from graspbo.grasp.contact import Contact
from graspbo.outcome import GraspOutcome, GraspPose


def test_contact_normalizes_normal_and_freezes_arrays():
    contact = Contact(position=[0, 0, 1], normal=[0, 0, -2], force=3.0, finger=1)
    np.testing.assert_allclose(contact.normal, [0, 0, -1])
    with pytest.raises(ValueError):
        contact.position[0] = 1.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"position": [np.nan, 0, 0], "normal": [0, 0, 1]}, "position"),
        ({"position": [0, 0, 0], "normal": [0, 0, 0]}, "normal"),
        ({"position": [0, 0, 0], "normal": [0, 0, 1], "force": -1.0}, "force"),
        ({"position": [0, 0], "normal": [0, 0, 1]}, "position"),
    ],
)
def test_contact_rejects_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Contact(**kwargs)


def test_outcome_contacts_follow_sensing():
    true = (Contact(position=[0, 0, 0], normal=[1, 0, 0]),)
    sensed = (Contact(position=[0, 0, 0.001], normal=[1, 0, 0]), Contact([0, 1, 0], [0, -1, 0]))
    ideal = GraspOutcome(feasible=True, true_contacts=true, tactile_contacts=sensed)
    tactile = GraspOutcome(feasible=True, true_contacts=true, tactile_contacts=sensed,
                           sensing="tactile")
    assert ideal.n_fingertip_contacts == 1
    assert tactile.n_fingertip_contacts == 2


def test_outcome_requires_reason_when_infeasible():
    with pytest.raises(ValueError, match="reason"):
        GraspOutcome(feasible=False)


def test_pose_normalizes_quaternion():
    pose = GraspPose(position=[0, 0, 0.1], orientation=[0, 0, 0, 2])
    np.testing.assert_allclose(pose.orientation, [0, 0, 0, 1])
    with pytest.raises(ValueError):
        GraspPose(position=[0, 0, 0.1], orientation=[0, 0, 0, 0])


def test_contact_points_count_taxels_per_sensing_and_fall_back_to_contacts():
    contacts = (Contact(position=[0, 0, 0], normal=[1, 0, 0]),)
    common = {"feasible": True, "true_contacts": contacts, "tactile_contacts": contacts}
    assert GraspOutcome(**common).n_fingertip_contacts == 1
    both = {**common, "true_contact_points": 17, "tactile_contact_points": 12}
    assert GraspOutcome(**both).n_fingertip_contacts == 17
    assert GraspOutcome(**both, sensing="tactile").n_fingertip_contacts == 12
