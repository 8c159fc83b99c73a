"""Grasp analysis from contact points: wrench spaces, force closure, quality metrics, heuristics.

The taxel-to-contact rule of fingertip patches is :mod:`graspbo.grasp.taxels`. Pure numpy/scipy;
knows nothing of simulators or robots.
"""

from graspbo.grasp.contact import Contact
from graspbo.grasp.heuristics import (
    COLLISION_PENALTY,
    approximation_reward,
    collision_penalty,
    contact_reward,
)
from graspbo.grasp.metrics import GraspMetrics, force_closure, grasp_metrics
from graspbo.grasp.normalization import RAW_REFERENCES, MetricReferences
from graspbo.grasp.resistance import TRANSPORT_LOADS, transport_resistance
from graspbo.grasp.tolerances import DEFAULT_CONE_EDGES, DEFAULT_FRICTION
from graspbo.grasp.weights import LIFT_WEIGHTS, QualityWeights

__all__ = [
    "COLLISION_PENALTY",
    "DEFAULT_CONE_EDGES",
    "DEFAULT_FRICTION",
    "LIFT_WEIGHTS",
    "RAW_REFERENCES",
    "TRANSPORT_LOADS",
    "Contact",
    "GraspMetrics",
    "MetricReferences",
    "QualityWeights",
    "approximation_reward",
    "collision_penalty",
    "contact_reward",
    "force_closure",
    "grasp_metrics",
    "transport_resistance",
]
