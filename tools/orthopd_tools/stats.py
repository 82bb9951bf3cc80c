"""The A/B statistics of alternated benchmark runs: each round's ratio of the two times, and
the median, quartiles and range of those ratios (docs/performance.md: the VM's speed drifts, so
a claim rests on the ratios of runs seconds apart, not on two medians an hour apart)."""

import statistics
from dataclasses import dataclass


@dataclass(frozen=True)
class Spread:
    median: float
    q1: float      # first quartile
    q3: float      # third quartile
    low: float
    high: float


def ratios(a_times, b_times):
    """Each round's B/A time ratio."""
    return [b / a for a, b in zip(a_times, b_times)]


def spread(values):
    """Median, quartiles (statistics.quantiles, exclusive method) and range of the values;
    with one value all of them are that value."""
    q = statistics.quantiles(values, n=4) if len(values) > 1 else [values[0]] * 3
    return Spread(statistics.median(values), q[0], q[2], min(values), max(values))
