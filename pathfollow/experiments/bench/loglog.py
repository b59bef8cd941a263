"""Power laws fitted on log-log axes: how a cost grows with a size (`bench scaling`).

A cost that grows as size^k is a straight line of slope k in log-log space, so k is
the slope of the ordinary least-squares line through (log size, log cost).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def fit_line(sizes: Sequence[float], costs: Sequence[float]) -> tuple[float, float]:
    """(slope, intercept) of the least-squares line log(cost) = intercept + slope *
    log(size) over the points with size > 0 and cost > 0; NaNs with fewer than two
    distinct sizes."""
    pts = [(math.log(s), math.log(c)) for s, c in zip(sizes, costs, strict=True) if s > 0 and c > 0]
    if len({x for x, _ in pts}) < 2:
        return math.nan, math.nan
    slope, intercept = np.polyfit([p[0] for p in pts], [p[1] for p in pts], 1)
    return float(slope), float(intercept)


def fit_exponent(sizes: Sequence[float], costs: Sequence[float]) -> float:
    """The exponent k of cost ~ size^k: `fit_line`'s slope."""
    return fit_line(sizes, costs)[0]
