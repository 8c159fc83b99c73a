"""Checks of input shared by the plain-data types (contacts, poses, robot reports, configs)."""

from __future__ import annotations

from typing import Any, TypeVar

import numpy as np

from graspbo.arrays import FloatArray


def finite_array(value: Any, shape: tuple[int, ...] | None, name: str) -> FloatArray:
    """A read-only float copy of ``value``, of ``shape`` when given, with finite entries.

    Raises
    ------
    ValueError
        Naming ``name``: not numbers, another shape, or a NaN or infinite entry.
    """
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers") from None
    if shape is not None and array.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite (found NaN or infinity)")
    array.setflags(write=False)
    return array


Choice = TypeVar("Choice", bound=str)


def choice(name: str, value: object, allowed: tuple[Choice, ...]) -> Choice:
    """``value`` as the member of ``allowed`` it equals, typed as ``allowed``'s members.

    Narrows a plain string (a CLI option, a preset's field) to the ``Literal`` type a config
    expects: pass the choices typed, e.g. ``MODES: tuple[Mode, ...] = get_args(Mode)``.

    Raises
    ------
    ValueError
        Naming ``name`` and the choices, when ``value`` is none of them.
    """
    for option in allowed:
        if value == option:
            return option
    raise ValueError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
