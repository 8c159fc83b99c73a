"""Tactile fingertips: a 4x4 tri-axis taxel patch on each distal pad (XELA uSkin-like).

Each raw PyBullet contact point on a fingertip pad is spread over the taxels with a Gaussian
kernel (the soft skin spreads a load over neighbouring taxels), normalised so a point inside
the patch deposits all of its force. A taxel reads (x, y) shear along the pad's width and
length axes and z normal force (compression positive). Readings then get Gaussian noise, are
clipped at the per-taxel saturation and zeroed below the contact threshold. The contacts the
metrics see under tactile sensing are rebuilt from these readings only: one per fingertip at
the force-weighted centroid of its active taxels, normal along the pad normal.

Patch frame (in the distal link frame of :mod:`graspbo.sim.hand.spec`): the pad is the face at
x = -thickness / 2, its outward normal is local -x, taxel columns run along local y and rows
along local z, row 0 nearest the fingertip. A described hand's pads carry a patch frame of
their own in their link (:attr:`graspbo.robots.hand.DescribedHand.pad_frames`: the pad's face
at x = 0, the same axes); a described hand without one has no taxels (ideal sensing only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspbo.grasp.contact import Contact
from graspbo.grasp.taxels import patch_force
from graspbo.sim.bullet import LINK_FRAME_ORIENTATION, LINK_FRAME_POSITION
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.contacts import ContactPoint
from graspbo.sim.hand.model import HandModel
from graspbo.sim.hand_body import HandBody
from graspbo.transforms import quaternion_to_matrix


@dataclass(frozen=True)
class TactileSpec:
    """Taxel layout and sensor model (estimates; every value is a parameter).

    Parameters
    ----------
    rows, cols : int
        Taxel grid, default 4 x 4.
    pitch : float
        Taxel spacing, metres, default 6 mm (a 24 mm patch on the 25 mm wide pad).
    tip_margin : float
        Gap between the fingertip's end and the patch's edge, metres, default 2 mm.
    spread : float
        Standard deviation of the skin's load spreading, metres, default 4 mm.
    pad_depth : float
        Largest distance of a contact point from the pad plane that still loads the pad,
        metres, default 3 mm (points on the phalanx's sides or back are not sensed).
    capture : float
        How far outside the patch's edge a point still loads it, metres, default 3 mm.
    noise_std : float
        Gaussian noise per axis and taxel, newtons, default 0.01.
    threshold : float
        A taxel whose normal reading is below this reads zero on every axis, newtons,
        default 0.05.
    saturation : float
        Largest magnitude a taxel reports on any axis, newtons, default 3.0 (the uSkin's
        overload limit).
    """

    rows: int = 4
    cols: int = 4
    pitch: float = 0.006
    tip_margin: float = 0.002
    spread: float = 0.004
    pad_depth: float = 0.003
    capture: float = 0.003
    noise_std: float = 0.01
    threshold: float = 0.05
    saturation: float = 3.0

    def __post_init__(self) -> None:
        if self.rows < 1 or self.cols < 1:
            raise ValueError(f"taxel grid must be at least 1x1, got {self.rows}x{self.cols}")
        for name in ("pitch", "spread", "saturation"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"TactileSpec.{name} must be positive, got {getattr(self, name)}")
        for name in ("tip_margin", "pad_depth", "capture", "noise_std", "threshold"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"TactileSpec.{name} must be >= 0, got {getattr(self, name)}")

    def taxel_centers(self, hand: HandModel) -> np.ndarray:
        """Taxel centres in the patch frame (a CLASH distal link's own), metres, shape
        (rows, cols, 3)."""
        length = self.rows * self.pitch
        if length + self.tip_margin > hand.pad_length:
            raise ValueError(
                f"a {self.rows}-row patch of pitch {self.pitch} m does not fit on a "
                f"{hand.pad_length} m pad"
            )
        rows = hand.pad_length - self.tip_margin - self.pitch * (np.arange(self.rows) + 0.5)
        cols = self.pitch * (np.arange(self.cols) - (self.cols - 1) / 2.0)
        z, y = np.meshgrid(rows, cols, indexing="ij")
        x = np.full_like(z, hand.pad_face)
        return np.stack([x, y, z], axis=-1)

    def pad_taxels(self, hand: HandModel, finger: int) -> np.ndarray:
        """Taxel centres of ``finger``'s patch in its pad link's frame, metres, shape
        (rows, cols, 3): :meth:`taxel_centers` placed by the hand's patch frame (CLASH's is
        the distal link's own)."""
        centres = self.taxel_centers(hand)
        if hand.pad_frames is None:
            return centres
        patch = hand.pad_frames[finger]
        return centres @ patch[:3, :3].T + patch[:3, 3]


def _link_frame(hand: HandBody, link: int) -> tuple[np.ndarray, np.ndarray]:
    """World position and rotation matrix of a link's URDF frame."""
    state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                           physicsClientId=hand.client)
    return np.array(state[LINK_FRAME_POSITION]), quaternion_to_matrix(state[LINK_FRAME_ORIENTATION])


def _patch_frame(hand: HandBody, finger: int, link: int) -> tuple[np.ndarray, np.ndarray]:
    """World position and rotation matrix of a finger's taxel patch frame."""
    origin, rotation = _link_frame(hand, link)
    frames = hand.spec.pad_frames
    if frames is None:
        return origin, rotation
    patch = frames[finger]
    return origin + rotation @ patch[:3, 3], rotation @ patch[:3, :3]


class TactileSensor:
    """Maps fingertip contact points to taxel readings and back to contacts.

    Parameters
    ----------
    spec : TactileSpec
        Layout and sensor model.
    hand : HandModel
        The hand carrying one patch per distal phalanx (or pad); a hand without taxels
        (``has_taxels`` false) reads none, and no contacts are rebuilt.
    """

    def __init__(self, spec: TactileSpec, hand: HandModel) -> None:
        self.spec = spec
        self.hand = hand
        self.centers = spec.taxel_centers(hand)
        self.sensing = hand.has_taxels

    def pad_weights(self, local: np.ndarray) -> np.ndarray | None:
        """Kernel weights (rows, cols) of a point in the distal frame, or None if unsensed."""
        spec, centers = self.spec, self.centers
        if abs(local[0] - centers[0, 0, 0]) > spec.pad_depth:
            return None
        half_y = spec.cols * spec.pitch / 2.0
        z_high = centers[0, 0, 2] + spec.pitch / 2.0
        z_low = centers[-1, 0, 2] - spec.pitch / 2.0
        if abs(local[1]) > half_y + spec.capture:
            return None
        if local[2] > z_high + spec.capture or local[2] < z_low - spec.capture:
            return None
        distance2 = (centers[..., 1] - local[1]) ** 2 + (centers[..., 2] - local[2]) ** 2
        weights = np.exp(-0.5 * distance2 / spec.spread**2)
        return weights / weights.sum()

    def ideal_readings(self, hand: HandBody, samples: list[list[ContactPoint]]) -> np.ndarray:
        """Noise-free taxel readings averaged over the given steps of raw contact points
        (:meth:`readings_in` the PyBullet hand's distal link frames)."""
        frames = ({link: _patch_frame(hand, finger, link)
                   for finger, link in enumerate(self.hand.distal_links)}
                  if samples and self.sensing else {})
        return self.readings_in(frames, samples)

    def readings_in(self, frames: dict[int, tuple[np.ndarray, np.ndarray]],
                    samples: list[list[ContactPoint]]) -> np.ndarray:
        """Noise-free taxel readings averaged over the steps of contact points ``samples``,
        the pads posed by ``frames`` (world position and rotation matrix of each distal link's
        frame, by hand link index): the one taxel rule of every engine.

        Returns
        -------
        ndarray, shape (n_fingers, rows, cols, 3)
            (x, y) shear along the pad's width and length axes and z normal force, newtons.
        """
        spec = self.spec
        readings = np.zeros((self.hand.n_fingers, spec.rows, spec.cols, 3))
        if not samples:
            return readings
        for points in samples:
            for point in points:
                if point.link not in frames or point.force <= 0.0:
                    continue
                origin, rotation = frames[point.link]
                local = rotation.T @ (point.position_on_hand - origin)
                weights = self.pad_weights(local)
                if weights is None:
                    continue
                # Force of the object on the pad, in the link frame; the pad faces local -x,
                # so compression is along local +x.
                on_pad = rotation.T @ (-point.force * point.normal - point.friction)
                reading = np.array([on_pad[1], on_pad[2], on_pad[0]])
                finger = self.hand.link_finger(point.link)
                readings[finger] += weights[..., None] * reading
        return readings / len(samples)

    def sense(self, ideal: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Add noise, clip at saturation and apply the threshold; same shape as ``ideal``."""
        spec = self.spec
        noisy = ideal + rng.normal(0.0, spec.noise_std, size=ideal.shape)
        noisy = np.clip(noisy, -spec.saturation, spec.saturation)
        active = noisy[..., 2] >= spec.threshold
        return np.where(active[..., None], noisy, 0.0)

    def active_taxels(self, readings: np.ndarray) -> int:
        """Number of taxels whose normal reading reaches the contact threshold."""
        return int(np.count_nonzero(readings[..., 2] >= self.spec.threshold))

    def blocks(self) -> list[tuple[slice, slice]]:
        """The parts of a patch that each give one contact: the whole patch on a hand of
        point-like fingertips (CLASH), blocks of about the hand's ``contact_cell`` on a flat
        pad (a described hand's), as its ideal contacts are cut."""
        spec, cell = self.spec, self.hand.contact_cell
        if cell is None:
            return [(slice(None), slice(None))]
        size = max(1, round(cell / spec.pitch))
        return [(slice(r, r + size), slice(c, c + size))
                for r in range(0, spec.rows, size) for c in range(0, spec.cols, size)]

    def contacts(self, hand: HandBody, taxels: np.ndarray) -> list[Contact]:
        """One contact per fingertip (per block of a flat pad: :meth:`blocks`) with active
        taxels, rebuilt from the readings alone.

        The rule of :func:`graspbo.grasp.taxels.patch_force`, which a real robot's patches use
        too: the contact sits at the normal-force-weighted centroid of the active taxels, and
        its normal is the direction opposite to the resultant force the tri-axial taxels measure
        (normal and shear together). A contact force inside the friction cone makes that
        estimate deviate from the true normal by at most ``atan(mu)``, where the pad's own
        normal is off by the pad's tilt against the surface (50-60 degrees when a fingertip's
        edge touches a curved object).
        """
        result = []
        for finger, link in enumerate(self.hand.distal_links):
            for rows, cols in self.blocks():
                measured = patch_force(taxels[finger][rows, cols], self.centers[rows, cols],
                                       self.spec.threshold)
                if measured is None:
                    continue
                origin, rotation = _patch_frame(hand, finger, link)
                shear_x, shear_y, normal = measured.resultant
                on_pad = np.array([normal, shear_x, shear_y])  # readings back in the link frame
                result.append(Contact(
                    position=origin + rotation @ measured.centroid,
                    normal=-(rotation @ on_pad),
                    force=measured.force,
                    finger=finger,
                    link=self.hand.link_name(link),
                    patch_radius=self.hand.patch_radius,
                ))
        return result
