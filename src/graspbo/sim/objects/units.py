"""The units a mesh far from the hand's size was likely written in, and the scale that fixes it.

A mesh file carries no units: PyBullet reads its numbers as metres, so a mustard bottle modelled
in millimetres loads 190 m tall and falls through or off the table. Of the usual modelling units
(:data:`UNITS`), the ones whose conversion brings the object's size into the range the hand can
plausibly grasp (:data:`GRASPABLE_SIZE_RATIO` times its finger length) are the likely ones.
"""

from __future__ import annotations

import math

#: Object sizes (largest side over the hand's finger length) the hand can plausibly grasp;
#: outside them the object is in other units, or the wrong object.
GRASPABLE_SIZE_RATIO = (0.2, 5.0)

#: Units meshes are commonly modelled in, with the ``--scale`` that converts each to metres.
UNITS = (("millimetres", 0.001), ("centimetres", 0.01), ("inches", 0.0254))


def graspable_size(extent: float, finger_length: float) -> bool:
    """Whether an object ``extent`` metres across (its largest side) is within
    :data:`GRASPABLE_SIZE_RATIO` of the hand's ``finger_length``."""
    low, high = GRASPABLE_SIZE_RATIO
    return low * finger_length <= extent <= high * finger_length


def likely_units(extent: float, finger_length: float) -> list[tuple[str, float]]:
    """The units of :data:`UNITS` a mesh ``extent`` across in its own numbers was likely
    modelled in.

    Parameters
    ----------
    extent : float
        The mesh's largest side in its own numbers (read as metres).
    finger_length : float
        The hand's finger length, metres.

    Returns
    -------
    list of (str, float)
        ``(unit, scale)`` of every unit whose conversion brings ``extent`` into the graspable
        range (:func:`graspable_size`), the one bringing it nearest the range's geometric
        middle first; empty when none does (a mesh already in metres, or one no usual unit
        explains).
    """
    middle = finger_length * math.sqrt(math.prod(GRASPABLE_SIZE_RATIO))
    fitting = [(unit, scale) for unit, scale in UNITS
               if graspable_size(extent * scale, finger_length)]
    return sorted(fitting, key=lambda pair: abs(math.log(extent * pair[1] / middle)))


def units_hint(extent: float, finger_length: float, scale: float = 1.0) -> str | None:
    """The ``--scale`` advice for an object loaded ``extent`` metres across, or ``None``.

    Parameters
    ----------
    extent : float
        The object's largest side as loaded, metres.
    finger_length : float
        The hand's finger length, metres.
    scale : float
        The scale it was loaded with: the units are judged on the mesh's own numbers,
        ``extent / scale``.

    Returns
    -------
    str or None
        E.g. ``"if its mesh is in millimetres, give --scale 0.001 (then 0.190 m across)"``, one
        clause per likely unit (:func:`likely_units`), likeliest first; ``None`` when the object
        is of a graspable size as loaded (with a given scale the units suggest), or no unit is
        likely.
    """
    own = extent / scale
    units = [] if graspable_size(extent, finger_length) else likely_units(own, finger_length)
    if not units:
        return None
    clauses = [f"in {unit}, give --scale {factor:g} (then {own * factor:.3f} m across)"
               for unit, factor in units]
    return "if its mesh is " + "; if ".join(clauses)
