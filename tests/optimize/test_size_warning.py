"""The warning of an object far from the hand's size names the scale that explains it."""

import numpy as np

from graspbo.optimize.problem import size_warning

FINGER = 0.095


def test_a_mesh_in_millimetres_is_told_its_scale():
    # a bottle 190 mm tall, read as metres
    warning = size_warning(np.zeros(3), np.array([60.0, 90.0, 190.0]), FINGER)
    assert warning is not None and "190.000 m across" in warning
    assert "--scale 0.001 (then 0.190 m across)" in warning


def test_the_scale_is_judged_on_the_meshs_own_numbers():
    # the same mesh loaded with --scale 0.01 (as if in cm): 1.9 m, still in millimetres
    warning = size_warning(np.zeros(3), np.array([0.6, 0.9, 1.9]), FINGER, scale=0.01)
    assert warning is not None and "--scale 0.001" in warning


def test_a_graspable_object_gets_no_warning_and_an_unexplained_one_no_scale():
    assert size_warning(np.zeros(3), np.array([0.06, 0.09, 0.19]), FINGER) is None
    # 5 mm: every unit's scale would make it smaller still
    odd = size_warning(np.zeros(3), np.array([0.005, 0.005, 0.005]), FINGER)
    assert odd is not None and "--scale" not in odd and "wrong object" in odd
