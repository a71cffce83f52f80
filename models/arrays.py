"""The array type and the full turn, defined once for every layer."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

#: A float64 array (configurations [rad] or [m], targets [m, rad], ...).
FloatArray = NDArray[np.float64]
#: One full turn [rad].
TWO_PI = 2.0 * math.pi
