"""The static type of a vector argument: a sequence of floats or a float array.

numpy's arrays are not :class:`collections.abc.Sequence` for a type checker, though every
function here that indexes, iterates or unpacks a vector takes either.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, TypeAlias

import numpy as np
from numpy.typing import NDArray

#: A vector: shape and units are the receiving function's (see its docstring).
FloatVector: TypeAlias = Sequence[float] | NDArray[np.floating[Any]]
