"""Type aliases shared across modules."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

# A gain given once for every joint or once per joint.
Gain = float | Sequence[float] | np.ndarray
