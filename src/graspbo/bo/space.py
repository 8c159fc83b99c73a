"""Search spaces: boxes of named real parameters, mapped to and from the unit cube."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import FloatArray
from graspbo.bo.constants import BOUNDS_TOLERANCE


@dataclass(frozen=True, eq=False)
class Space:
    """A box ``lower <= x <= upper`` of ``dim`` named real parameters.

    Build it with :meth:`Space.box`. Points are 1-D arrays ``(dim,)`` or 2-D stacks ``(n, dim)``.
    """

    lower: FloatArray
    upper: FloatArray
    names: tuple[str, ...]

    @classmethod
    def box(
        cls, lower: ArrayLike, upper: ArrayLike, names: Sequence[str] | None = None
    ) -> Space:
        """Create the box ``[lower, upper]``; names default to ``x0, x1, ...``.

        Raises
        ------
        ValueError
            If the bounds are not finite 1-D arrays of equal length with ``lower < upper``, or
            the names are not unique or do not match the dimension.
        """
        lo = np.array(lower, dtype=float).reshape(-1)
        hi = np.array(upper, dtype=float).reshape(-1)
        if lo.size == 0 or lo.shape != hi.shape:
            raise ValueError(
                f"lower and upper must be non-empty and of equal length, got {lo.size} and "
                f"{hi.size}"
            )
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError("bounds must be finite")
        bad = np.flatnonzero(~(lo < hi))
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"lower < upper required, dimension {i}: {lo[i]} >= {hi[i]}")
        if names is None:
            names = [f"x{i}" for i in range(lo.size)]
        names = tuple(str(n) for n in names)
        if len(names) != lo.size:
            raise ValueError(f"{len(names)} names given for a {lo.size}-dimensional space")
        if len(set(names)) != len(names):
            raise ValueError(f"parameter names must be unique, got {names}")
        lo.setflags(write=False)
        hi.setflags(write=False)
        return cls(lower=lo, upper=hi, names=names)

    @property
    def dim(self) -> int:
        """Number of parameters."""
        return int(self.lower.size)

    @property
    def width(self) -> FloatArray:
        """``upper - lower``, shape ``(dim,)``."""
        return self.upper - self.lower

    def to_unit(self, x: ArrayLike) -> FloatArray:
        """Map points of the box to the unit cube (no validation)."""
        unit: FloatArray = (np.asarray(x, dtype=float) - self.lower) / self.width
        return unit

    def from_unit(self, u: ArrayLike) -> FloatArray:
        """Map points of the unit cube to the box, clipped exactly onto the bounds."""
        x = self.lower + np.asarray(u, dtype=float) * self.width
        clipped: FloatArray = np.clip(x, self.lower, self.upper)
        return clipped

    def validate(self, x: ArrayLike) -> FloatArray:
        """Return ``x`` as a float array ``(dim,)`` or ``(n, dim)`` after checking it.

        Points within a relative round-off of a bound are clipped onto it.

        Raises
        ------
        ValueError
            If ``x`` has the wrong shape, is not finite, or lies outside the box.
        """
        arr = np.array(x, dtype=np.float64)
        if arr.ndim not in (1, 2) or arr.shape[-1] != self.dim:
            raise ValueError(
                f"a point of this space has shape ({self.dim},) and a stack (n, {self.dim}); "
                f"got shape {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise ValueError("points must be finite (found NaN or inf)")
        tol = BOUNDS_TOLERANCE * self.width
        outside = (arr < self.lower - tol) | (arr > self.upper + tol)
        if np.any(outside):
            flat = np.atleast_2d(arr)
            row, col = np.argwhere(np.atleast_2d(outside))[0]
            raise ValueError(
                f"point outside the space: {self.names[col]} = {float(flat[row, col])!r} not "
                f"in [{float(self.lower[col])!r}, {float(self.upper[col])!r}]"
            )
        return np.clip(arr, self.lower, self.upper)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serializable description (inverse: :meth:`from_dict`)."""
        return {
            "lower": self.lower.tolist(),
            "upper": self.upper.tolist(),
            "names": list(self.names),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Space:
        """Rebuild a space from :meth:`to_dict` output."""
        return cls.box(data["lower"], data["upper"], data["names"])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Space):
            return NotImplemented
        return (
            self.names == other.names
            and np.array_equal(self.lower, other.lower)
            and np.array_equal(self.upper, other.upper)
        )

    def __hash__(self) -> int:
        return hash((self.names, self.lower.tobytes(), self.upper.tobytes()))
