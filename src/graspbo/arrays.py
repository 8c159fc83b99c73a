"""NumPy array types for annotations, named by element type.

The numerical code works in float64 throughout (``np.asarray(x, dtype=float)``); boolean masks
are the only other element type its functions return.
"""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
import numpy.typing as npt

FloatArray: TypeAlias = npt.NDArray[np.float64]
BoolArray: TypeAlias = npt.NDArray[np.bool_]
