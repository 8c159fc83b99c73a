"""A deterministic stand-in executor, to test the loop's bookkeeping without physics."""

import struct
import zlib

import numpy as np
import pytest

from graspbo.grasp import RAW_REFERENCES, Contact
from graspbo.outcome import GraspOutcome, LiftResult


class AnalyticExecutor:
    """Three fingertip contacts around a unit-radius object whose spread depends on the pose.

    The closer the palm is to ``sweet_spot``, the closer the contacts are to an ideal 120-degree
    grasp, so the outcome has a clear optimum and a BO run must find force closure near it.
    """

    object_bounds = (np.array([-0.05, -0.05, 0.0]), np.array([0.05, 0.05, 0.1]))
    object_center = np.array([0.0, 0.0, 0.05])
    sweet_spot = np.array([0.0, 0.0, 0.2])
    finger_length = 0.095
    open_reach = 0.095

    def __init__(self):
        self.calls = 0
        self.closed = False

    def check(self, pose):
        return None

    def metric_references(self, mu, edges):
        return RAW_REFERENCES

    def surface_distances(self, poses):
        # The palm reaches the object when it is within a finger's length of its centre.
        return np.array([float(np.linalg.norm(pose.position - self.object_center))
                         for pose in poses])

    def check_many(self, poses):
        return [self.check(pose) for pose in poses]

    def execute(self, pose, *, lift=False):
        self.calls += 1
        distance = float(np.linalg.norm(pose.position - self.sweet_spot))
        spread = np.deg2rad(120.0) * np.exp(-4.0 * distance)
        angles = np.array([0.0, spread, -spread])
        contacts = tuple(
            Contact(position=self.object_center + 0.05 * np.array([np.cos(a), np.sin(a), 0.0]),
                    normal=[-np.cos(a), -np.sin(a), 0.0], force=1.0, finger=i)
            for i, a in enumerate(angles)
        )
        return GraspOutcome(feasible=True, true_contacts=contacts, tactile_contacts=contacts,
                            object_center=self.object_center, torque_scale=0.05,
                            lift=self.lift(pose) if lift else None)

    def lift(self, pose):
        return LiftResult(success=True, rise=0.1, slip=0.0)

    def render(self, pose, *, width=320, height=240):
        return tiny_png()

    def close(self):
        self.closed = True


class GatedAnalyticExecutor(AnalyticExecutor):
    """The stand-in whose cheap check rejects every pose on one side of the object, so a gated
    search's asks meet rejections."""

    def check(self, pose):
        return "outside the capability map" if pose.position[0] > 0.02 else None


@pytest.fixture
def analytic_executor():
    return AnalyticExecutor()


@pytest.fixture
def gated_analytic_executor():
    return GatedAnalyticExecutor()


class SweepingExecutor(GatedAnalyticExecutor):
    """The gated stand-in whose closing reaches the object only from palms below
    ``reach_height``; it records the poses it was asked to sweep."""

    #: Palms at or above this height, metres, close on air.
    reach_height = 0.12

    def __init__(self):
        super().__init__()
        self.swept = []

    def closing_reaches(self, poses):
        self.swept.extend(pose.position for pose in poses)
        return np.array([pose.position[2] < self.reach_height for pose in poses])


@pytest.fixture
def sweeping_executor():
    return SweepingExecutor()


class StartingExecutor(SweepingExecutor):
    """The sweeping stand-in whose open hand starts inside the object from palms below
    ``inside_height``; it records the poses it was asked about."""

    #: Palms below this height, metres, start inside the object.
    inside_height = 0.06

    def __init__(self):
        super().__init__()
        self.started = []

    def starts_in_object(self, poses):
        self.started.extend(pose.position for pose in poses)
        return np.array([pose.position[2] < self.inside_height for pose in poses])


@pytest.fixture
def starting_executor():
    return StartingExecutor()


def tiny_png() -> bytes:
    """A valid 1x1 PNG (the stand-in has nothing to render)."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0)
    pixels = zlib.compress(b"\x00\xff\x00\x00")
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", pixels) + chunk(
        b"IEND", b""
    )
