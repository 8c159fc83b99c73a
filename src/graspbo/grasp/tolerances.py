"""Defaults and numerical tolerances of the grasp analysis, each with the reason for its value."""

from __future__ import annotations

#: Coulomb friction coefficient: rubber or silicone fingertip pads on plastic and cardboard
#: (YCB objects) lie around 0.5-1.0, plastic on plastic around 0.3; 0.5 is the usual default
#: and the lateral friction of the YCB chips-can URDF.
DEFAULT_FRICTION = 0.5

#: Edges of the linearized friction cone; GraspIt! uses 8 for a point contact with friction.
DEFAULT_CONE_EDGES = 8

#: Distance (in scaled wrench units, where a unit normal force has norm 1) by which the origin
#: must lie inside every facet of the grasp wrench space to count as force closure. Far above
#: qhull's round-off (about 1e-13 here) and far below the epsilon of any usable grasp (> 1e-3).
DEFAULT_CLOSURE_MARGIN = 1e-6

#: Relative singular-value cut-off below which a matrix direction counts as lost (rank
#: deficiency): float64 round-off on matrices with entries of order one is about 1e-15.
RANK_TOLERANCE = 1e-10

#: Relative thickness (smallest over largest singular value of the centred wrenches) below which
#: the wrench set counts as flat: the hull volume would be round-off and joggle noise, and the
#: origin cannot lie deeper than the margin inside such a sliver.
FLATNESS_TOLERANCE = 1e-7

#: Relative eigenvalue gap below which the tangent-plane moment of a contact is treated as
#: isotropic, so that no direction of the grasp itself can orient its friction cone.
FRAME_GAP_TOLERANCE = 1e-8

#: A joint whose Jacobian column has a norm below this fraction of the largest column moves
#: none of the contact points (a finger without contact, a joint distal to the contact).
IDLE_JOINT_TOLERANCE = 1e-9
