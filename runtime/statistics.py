"""The statistics of experiments and sweeps: one percentile bootstrap, location and spread,
and the Wilcoxon signed-rank test of paired trials.

No scipy: the few formulas are below, each tested against hand-computed values and the
published critical values of the signed-rank test.  The bootstrap draws its resamples from
a caller's generator, so every report is the same on every run of the same experiment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

BOOTSTRAP_RESAMPLES = 10_000
CONFIDENCE = 0.95
EXACT_LIMIT = 50
"""Up to this many non-zero differences the signed-rank p-value is exact."""


def finite_or_null(value):
    """``value`` (dicts and lists within) with every NaN or infinity as None: a results file
    is then strict JSON (an undefined ratio, 0 / 0 collisions, is null, not `NaN`)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: finite_or_null(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_null(item) for item in value]
    return value


def bootstrap_rng(seed: int) -> np.random.Generator:
    """The generator of every bootstrap of an experiment seeded ``seed``."""
    return np.random.default_rng((int(seed), 0xB007))


def bootstrap(statistic: Callable[..., np.ndarray], *samples: Sequence[float], rng: np.random.Generator,
              resamples: int = BOOTSTRAP_RESAMPLES, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The percentile bootstrap interval of ``statistic`` over ``samples``.

    ``statistic`` receives one ``(resamples, n)`` array per sample and reduces each row
    (e.g. ``lambda a: a.mean(axis=1)``).  Every sample is resampled with the same indices,
    so paired samples stay paired.  When no resample can differ from the data (one value,
    or all values equal) the interval is the statistic of the data itself."""
    arrays = [np.asarray(s, dtype=float) for s in samples]
    n = arrays[0].size
    if n == 0:
        return math.nan, math.nan
    if all(np.all(a == a[0]) for a in arrays):
        value = float(statistic(*(a[np.newaxis, :] for a in arrays))[0])
        return value, value
    picks = rng.integers(0, n, (resamples, n))
    with np.errstate(divide="ignore", invalid="ignore"):
        values = statistic(*(a[picks] for a in arrays))
    tail = (100.0 - 100.0 * confidence) / 2.0
    low, high = np.percentile(values, [tail, 100.0 - tail])
    return float(low), float(high)


def rows_median(values: np.ndarray) -> np.ndarray:
    return np.median(values, axis=1)


def rows_mean(values: np.ndarray) -> np.ndarray:
    return values.mean(axis=1)


def rows_median_ratio(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.median(x, axis=1) / np.median(y, axis=1)


@dataclass(frozen=True)
class Summary:
    """Location and spread of one condition's measure."""

    n: int
    median: float
    mean: float
    q25: float
    q75: float
    ci_low: float
    ci_high: float


def summarize(values: Sequence[float], rng: np.random.Generator, resamples: int = BOOTSTRAP_RESAMPLES) -> Summary:
    """Median, mean, quartiles (linear interpolation) and a percentile-bootstrap 95% interval
    of the median of ``values``."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        nan = math.nan
        return Summary(0, nan, nan, nan, nan, nan, nan)
    low, high = bootstrap(rows_median, data, rng=rng, resamples=resamples)
    q25, q75 = np.percentile(data, [25.0, 75.0])
    return Summary(int(data.size), float(np.median(data)), float(data.mean()), float(q25), float(q75),
                   float(low), float(high))


def ratio_of_medians(x: Sequence[float], y: Sequence[float], rng: np.random.Generator,
                     resamples: int = BOOTSTRAP_RESAMPLES) -> tuple[float, float, float]:
    """median(x) / median(y) and its paired percentile-bootstrap 95% interval."""
    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if a.size == 0 or a.size != b.size:
        return math.nan, math.nan, math.nan
    low, high = bootstrap(rows_median_ratio, a, b, rng=rng, resamples=resamples)
    with np.errstate(divide="ignore", invalid="ignore"):
        value = float(np.float64(np.median(a)) / np.float64(np.median(b)))
    return value, low, high


@dataclass(frozen=True)
class WilcoxonResult:
    """Two-sided Wilcoxon signed-rank test of paired differences x - y."""

    statistic: float            # W+, the rank sum of the positive differences
    n: int                      # pairs with a non-zero difference
    zeros: int                  # pairs dropped for a zero difference
    p_value: float
    method: str                 # "exact" or "normal"


def average_ranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n of ``values``, ties sharing the average of their ranks."""
    order = np.argsort(values, kind="mergesort")
    ranks = np.empty(len(values), dtype=float)
    sorted_values = values[order]
    start = 0
    while start < len(values):
        end = start
        while end + 1 < len(values) and sorted_values[end + 1] == sorted_values[start]:
            end += 1
        ranks[order[start:end + 1]] = (start + end) / 2.0 + 1.0
        start = end + 1
    return ranks


def signed_rank_distribution(weights: Sequence[int]) -> np.ndarray:
    """How many of the 2^n sign patterns give each signed-rank sum 0 .. sum(weights), for
    integer rank ``weights`` (the ranks, or twice the average ranks when there are ties).
    Exact in float64 for n <= 50, where every count is below 2^53."""
    counts = np.zeros(int(sum(weights)) + 1)
    counts[0] = 1.0
    for weight in weights:
        weight = int(weight)
        if weight:
            counts[weight:] = counts[weight:] + counts[:-weight].copy()
        else:
            counts *= 2.0
    return counts


def wilcoxon_signed_rank(x: Sequence[float], y: Sequence[float]) -> WilcoxonResult:
    """The two-sided signed-rank test of H0: the differences x - y are symmetric about 0.

    For n <= 50 the p-value is exact: the permutation distribution of W+ over all 2^n sign
    patterns of the observed ranks (twice the average ranks when magnitudes tie, so the
    sums stay integers).  Beyond that, the normal approximation with the tie correction of
    the variance and a continuity correction of 0.5.  Zero differences are dropped
    (Wilcoxon's convention)."""
    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    zeros = int(np.count_nonzero(d == 0.0))
    d = d[d != 0.0]
    n = len(d)
    if n == 0:
        return WilcoxonResult(0.0, 0, zeros, 1.0, "exact")
    magnitudes = np.abs(d)
    ranks = average_ranks(magnitudes)
    w_plus = float(ranks[d > 0].sum())
    if n <= EXACT_LIMIT:
        doubled = np.rint(2.0 * ranks).astype(int)
        counts = signed_rank_distribution(doubled.tolist())
        w = int(round(2.0 * w_plus))
        total = 2.0 ** n
        lower = counts[: w + 1].sum() / total
        upper = counts[w:].sum() / total
        return WilcoxonResult(w_plus, n, zeros, min(1.0, 2.0 * min(lower, upper)), "exact")
    mean = n * (n + 1) / 4.0
    _, tie_sizes = np.unique(magnitudes, return_counts=True)
    variance = n * (n + 1) * (2 * n + 1) / 24.0 - float(((tie_sizes ** 3) - tie_sizes).sum()) / 48.0
    corrected = max(0.0, abs(w_plus - mean) - 0.5)
    z = corrected / math.sqrt(variance) if variance > 0 else 0.0
    return WilcoxonResult(w_plus, n, zeros, min(1.0, math.erfc(z / math.sqrt(2.0))), "normal")
