"""Confidence intervals: Student's t, two-sided 95%, for the mean time to target.

Means carry a 95% confidence interval from Student's t over the reached runs: the
half-width t(0.975, n-1) * s / sqrt(n), with t from the standard table for 1..30
degrees of freedom and the normal 1.96 beyond.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence

# Student's t, two-sided 95%, by degrees of freedom (1..30); 1.96 beyond.
_T95 = (
    12.706,
    4.303,
    3.182,
    2.776,
    2.571,
    2.447,
    2.365,
    2.306,
    2.262,
    2.228,
    2.201,
    2.179,
    2.160,
    2.145,
    2.131,
    2.120,
    2.110,
    2.101,
    2.093,
    2.086,
    2.080,
    2.074,
    2.069,
    2.064,
    2.060,
    2.056,
    2.052,
    2.048,
    2.045,
    2.042,
)


def ci95(values: Sequence[float]) -> float:
    """Half-width of the 95% confidence interval of the mean (Student's t)."""
    n = len(values)
    if n < 2:
        return math.nan
    t = _T95[n - 2] if n - 1 <= len(_T95) else 1.96
    return t * statistics.stdev(values) / math.sqrt(n)


Z95 = 1.959963984540054  # the normal quantile of 0.975


def wilson(successes: int, n: int) -> tuple[float, float]:
    """95% Wilson score interval of a rate (Wilson 1927; Brown, Cai and DasGupta 2001
    recommend it over the normal interval, which collapses at 0 and 1)."""
    if n == 0:
        return (math.nan, math.nan)
    p = successes / n
    z2 = Z95 * Z95
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = Z95 * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def paired_difference(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """Mean of the paired differences a[i] - b[i] and the half-width of its 95%
    confidence interval (Student's t on the differences: the worlds are the pairs)."""
    diffs = [x - y for x, y in zip(a, b, strict=True)]
    if not diffs:
        return (math.nan, math.nan)
    return (statistics.fmean(diffs), ci95(diffs) if len(diffs) > 1 else math.nan)
