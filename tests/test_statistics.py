"""`runtime.statistics`: the signed-rank test against the published table of critical values,
and the bootstrap's contract."""

from __future__ import annotations

import numpy as np
import pytest

from bndsl.runtime.statistics import bootstrap, bootstrap_rng, rows_mean, wilcoxon_signed_rank

# Critical values T of the two-sided Wilcoxon signed-rank test at alpha = 0.05: the largest
# smaller rank sum that is significant (as printed in the standard tables, e.g. Siegel's
# Nonparametric Statistics, Table G).
CRITICAL_05 = {6: 0, 7: 2, 8: 3, 9: 5, 10: 8, 11: 10, 12: 13, 13: 17, 14: 21, 15: 25, 16: 29, 17: 34,
               18: 40, 19: 46, 20: 52, 21: 58, 22: 65, 23: 73, 24: 81, 25: 89}


def differences_with_smaller_rank_sum(n: int, t: int) -> list[float]:
    """n differences of distinct magnitudes 1..n whose negative ranks sum to ``t``."""
    negative, left = set(), t
    for rank in range(n, 0, -1):
        if rank <= left:
            negative.add(rank)
            left -= rank
    assert left == 0
    return [-float(r) if r in negative else float(r) for r in range(1, n + 1)]


@pytest.mark.parametrize("n, critical", sorted(CRITICAL_05.items()))
def test_exact_p_value_matches_the_published_critical_values(n, critical):
    zeros = [0.0] * n
    significant = wilcoxon_signed_rank(differences_with_smaller_rank_sum(n, critical), zeros)
    just_not = wilcoxon_signed_rank(differences_with_smaller_rank_sum(n, critical + 1), zeros)
    assert significant.method == "exact" and significant.p_value <= 0.05 < just_not.p_value


def test_bootstrap_is_reproducible_paired_and_a_point_when_nothing_varies():
    values = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0]
    first = bootstrap(rows_mean, values, rng=bootstrap_rng(7), resamples=500)
    assert first == bootstrap(rows_mean, values, rng=bootstrap_rng(7), resamples=500)
    assert first[0] < np.mean(values) < first[1]
    assert bootstrap(rows_mean, [2.0, 2.0, 2.0], rng=bootstrap_rng(0)) == (2.0, 2.0)
    ratio = bootstrap(lambda a, b: a.mean(axis=1) / b.mean(axis=1), [2.0, 4.0, 6.0], [1.0, 2.0, 3.0],
                      rng=bootstrap_rng(0), resamples=200)
    assert ratio == pytest.approx((2.0, 2.0))             # pairs resampled together keep their ratio
