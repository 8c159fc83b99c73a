"""NumPy array types for annotations, named by element type.

The numerical code works in float64 throughout (``np.asarray(x, dtype=float)``); boolean masks
and integer indices are the only other element types its functions use.
"""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
import numpy.typing as npt

FloatArray: TypeAlias = npt.NDArray[np.float64]
BoolArray: TypeAlias = npt.NDArray[np.bool_]
IntArray: TypeAlias = npt.NDArray[np.int64]
