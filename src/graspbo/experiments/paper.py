"""The numbers the paper reports in Tables I-V, for the "ours (paper)" cells of a report.

Keys follow the campaign presets: cell labels of :mod:`graspbo.experiments.presets`, catalogue
object names (the paper's Pringles can is the YCB chips can, its Lego toy the YCB Duplo brick).
"""

from __future__ import annotations

from typing import TypedDict


class MetricsRow(TypedDict):
    """One object of Table III: seconds per metric, and runs per metric that never got there."""

    time: dict[str, float]
    never: dict[str, int]


class TransferRow(TypedDict):
    """One object of Table IV: mean y_gr per metric, and real lift successes per metric."""

    mean: dict[str, float]
    success: dict[str, int]


#: Table I: mean and maximum y_simple of the found grasps, mustard bottle.
ABLATION = {
    "mustard_bottle": {
        "y_simple FH": {"mean": 0.599, "max": 0.967},
        "y_simple FM": {"mean": 0.318, "max": 0.518},
        "Cas. FM": {"mean": 0.546, "max": 0.815},
        "y_AR FM": {"mean": 0.562, "max": 0.901},
        "y_gr FM": {"mean": 0.657, "max": 0.935},
    }
}

#: Table II: mean and maximum y_gr (w2 = 1) on the arm.
OBJECTS = {
    "mustard_bottle": {"mean": 0.6572, "max": 0.9345},
    "ycb_mug": {"mean": 0.6062, "max": 0.8713},
    "power_drill": {"mean": 0.4964, "max": 0.6246},
}

#: Table III: seconds until y_gr > 0.5, and runs (of 10) that never got there.
METRICS: dict[str, MetricsRow] = {
    "mustard_bottle": {"time": {"iso": 12.52, "eps": 31.00, "vol": 55.46, "uni": 18.77},
                       "never": {"iso": 0, "eps": 3, "vol": 5, "uni": 0}},
    "ycb_mug": {"time": {"iso": 21.31, "eps": 32.93, "vol": 46.13, "uni": 14.94},
                "never": {"iso": 0, "eps": 4, "vol": 5, "uni": 0}},
    "power_drill": {"time": {"iso": 27.16, "eps": 38.95, "vol": 38.15, "uni": 12.02},
                    "never": {"iso": 3, "eps": 6, "vol": 6, "uni": 0}},
}
METRICS_REPS = 10

#: Table IV: mean y_gr of the optima and real-robot lift successes (of 5) per metric.
TRANSFER: dict[str, TransferRow] = {
    "chips_can": {"mean": {"iso": 0.8023, "eps": 0.6991, "vol": 0.8913, "uni": 0.7722},
                  "success": {"iso": 3, "eps": 3, "vol": 1, "uni": 3}},
    "ycb_mug": {"mean": {"iso": 0.8943, "eps": 0.7526, "vol": 0.6972, "uni": 0.7354},
                "success": {"iso": 2, "eps": 4, "vol": 3, "uni": 4}},
    "lego_duplo": {"mean": {"iso": 0.8623, "eps": 0.6537, "vol": 0.4590, "uni": 0.7974},
                   "success": {"iso": 3, "eps": 2, "vol": 1, "uni": 2}},
}
TRANSFER_REPS = 5

#: Table V: optimization on the real robot: mean and best y_gr, lift successes of the optima
#: (of 5), and optimizations in which some trial's grasp lifted (of 5).
REAL = {
    "chips_can": {"mean": 0.6436, "best": 0.8423, "success": 3, "feasible": 5},
    "ycb_mug": {"mean": 0.7189, "best": 0.8579, "success": 4, "feasible": 5},
}
REAL_REPS = 5
