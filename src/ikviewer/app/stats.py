"""Frame-time statistics of the window."""

from __future__ import annotations

from collections import deque

import numpy as np


class FrameStats:
    """The last ``maxlen`` frame periods, seconds."""

    def __init__(self, maxlen: int = 3000) -> None:
        self.periods: deque[float] = deque(maxlen=maxlen)

    def add(self, seconds: float) -> None:
        self.periods.append(float(seconds))

    def summary(self, last: int = 240) -> dict[str, float] | None:
        """Median / p99 frame period (ms) and fps over the last ``last`` frames."""
        if len(self.periods) < 3:
            return None
        a = np.asarray(list(self.periods)[-last:]) * 1000.0
        med = float(np.median(a))
        return {
            "median_ms": med,
            "p99_ms": float(np.percentile(a, 99)),
            "fps": 1000.0 / med if med > 0 else 0.0,
        }
