"""The settled object's checks and measures, on geometry whose answers are known."""

import numpy as np
import pytest

from graspbo.sim.objects import ObjectPlacementError
from graspbo.sim.settled import (
    RESTING_TOLERANCE,
    check_resting,
    check_solid,
    max_radius,
    resting_bottom,
)

CUBE = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])


def test_the_box_bottom_stands_unless_it_is_far_below_the_table():
    vertices = CUBE * 0.1 + [0.0, 0.0, 0.7]
    assert resting_bottom(0.705, vertices, table_top=0.7) == 0.705
    # a box reaching 3 cm below the table top: the lowest vertex is where the object is
    assert resting_bottom(0.67, vertices, table_top=0.7) == pytest.approx(0.7)
    assert resting_bottom(0.67, None, table_top=0.7) == 0.67


def test_a_flat_mesh_is_refused_and_a_thin_solid_is_not():
    sheet = CUBE.copy()
    sheet[:, 2] = 0.0
    with pytest.raises(ObjectPlacementError, match="is flat"):
        check_solid("sheet", sheet)
    slab = CUBE * [0.1, 0.1, 0.002]
    check_solid("slab", slab)
    check_solid("primitive", None)


def test_an_object_off_the_table_is_refused_naming_its_likely_scale():
    top = 0.7
    check_resting("mug", np.array([0.0, 0.0, top + RESTING_TOLERANCE / 2]),
                  np.array([0.1, 0.1, 0.8]), top, finger_length=0.095, scale=1.0)
    with pytest.raises(ObjectPlacementError, match=r"--scale 0\.001") as refused:
        # a bottle modelled in millimetres: 190 m tall, sunk through the table
        check_resting("bottle", np.array([0.0, 0.0, top - 5.0]), np.array([60.0, 90.0, 185.0]),
                      top, finger_length=0.095, scale=1.0)
    assert "did not come to rest" in str(refused.value)


def test_the_reach_from_the_centre_is_the_farthest_vertex_or_corner():
    center = np.array([0.5, 0.5, 0.5])
    assert max_radius(center, CUBE, (CUBE.min(0), CUBE.max(0))) == pytest.approx(np.sqrt(3) / 2)
    assert max_radius(np.zeros(3), None, (np.zeros(3), np.ones(3))) == pytest.approx(np.sqrt(3))
