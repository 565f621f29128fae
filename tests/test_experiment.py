"""`bnc experiment`: the statistics against hand-computed values, and the experiment's
results identical for any number of workers."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import bndsl
from bndsl.cli import main as cli
from bndsl.runtime.execution import InlineExecutor, ProcessExecutor
from bndsl.runtime.experiment import run_experiment
from bndsl.runtime.experiment_report import demo, format_table, write_results
from bndsl.runtime.statistics import (
    average_ranks,
    bootstrap_rng,
    ratio_of_medians,
    signed_rank_distribution,
    summarize,
    wilcoxon_signed_rank,
)

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "khepera.bn"


def test_average_ranks_share_ties():
    assert average_ranks(np.array([3.0, 1.0, 4.0, 1.0, 5.0])).tolist() == [3.0, 1.5, 4.0, 1.5, 5.0]


def test_signed_rank_distribution_counts_subsets():
    # Subsets of {1, 2, 3} by sum: {} {1} {2} {3},{1,2} {1,3} {2,3} {1,2,3}
    assert signed_rank_distribution([1, 2, 3]).tolist() == [1, 1, 1, 2, 1, 1, 1]
    assert signed_rank_distribution(list(range(1, 21))).sum() == 2 ** 20


def test_wilcoxon_exact():
    every_pair_better = wilcoxon_signed_rank(np.arange(11, 21), np.zeros(10))
    assert every_pair_better.method == "exact" and every_pair_better.statistic == 55
    assert every_pair_better.p_value == pytest.approx(2 / 1024)
    # d = 1, -2, 3, 4, 5: W+ = 13; P(W+ >= 13) = 3/32 (complements of {}, {1}, {2}).
    mixed = wilcoxon_signed_rank([1, -2, 3, 4, 5], [0, 0, 0, 0, 0])
    assert mixed.statistic == 13 and mixed.p_value == pytest.approx(6 / 32)
    assert wilcoxon_signed_rank([1, 2], [1, 2]).p_value == 1.0


def test_wilcoxon_exact_with_ties_and_zeros():
    # d = 2, 2, -2, 4, 5, 6 (and one zero, dropped): ranks 2 2 2 4 5 6, W+ = 19, n = 6.
    # Sign patterns with W+ >= 19, i.e. negative ranks summing to <= 2: none, or one of the
    # three 2s: 4 of 64, so p = 2 * 4/64.
    result = wilcoxon_signed_rank([2, 2, -2, 4, 5, 6, 7], [0, 0, 0, 0, 0, 0, 7])
    assert (result.statistic, result.n, result.zeros, result.method) == (19, 6, 1, "exact")
    assert result.p_value == pytest.approx(8 / 64)


def test_wilcoxon_normal_approximation_beyond_fifty_pairs():
    # 60 differences 1..60 with the signs of 1..10 negative: W+ = 1830 - 55 = 1775,
    # mean 915, variance 60*61*121/24 = 18452.5, z = (860 - 0.5) / sqrt(18452.5).
    d = np.arange(1, 61, dtype=float)
    d[:10] *= -1
    result = wilcoxon_signed_rank(d, np.zeros(60))
    assert (result.statistic, result.method) == (1775.0, "normal")
    assert result.p_value == pytest.approx(math.erfc(859.5 / math.sqrt(18452.5) / math.sqrt(2.0)))


def test_summary_and_ratio():
    rng = bootstrap_rng(0)
    summary = summarize(list(range(1, 10)), rng)
    assert (summary.median, summary.mean, summary.q25, summary.q75) == (5.0, 5.0, 3.0, 7.0)
    assert summary.ci_low <= 5.0 <= summary.ci_high
    ratio, low, high = ratio_of_medians([20, 40, 60], [10, 20, 30], rng)
    assert ratio == 2.0 and low == high == 2.0               # every resample has ratio 2


def small_experiment(executor) -> str:
    network = bndsl.load(EXAMPLE)
    result = run_experiment(network, trials=2, seed=3, executor=executor, max_ticks=120,
                            world_options={"plan_step": "2"})
    assert [t["condition"] for t in result.trials] == ["network", "planning"] * 2
    starts = [t["world_summary"]["start"] for t in result.trials]
    assert starts[0] == starts[1] and starts[0] != starts[2]              # same pose, both arms
    assert len(result.trials[0]["activations"]) == result.trials[0]["ticks"] and not result.trials[2]["activations"]
    return json.dumps({"trials": [{k: v for k, v in t.items() if k not in ("timing", "pictures")} for t in result.trials],
                       "statistics": result.statistics})


def test_results_do_not_depend_on_the_number_of_workers():
    inline = small_experiment(InlineExecutor())
    with ProcessExecutor(2) as executor:
        assert small_experiment(executor) == inline


def test_bnc_experiment_writes_table_results_and_plots(tmp_path, capsys):
    status = cli.main(["experiment", str(EXAMPLE), "--world", "khepera", "--trials", "1", "--seed", "2",
                       "--max-ticks", "80", "--workers", "0", "--out", str(tmp_path), "-W", "plan_step=2"])
    assert status == 0
    out = capsys.readouterr().out
    assert "ratio of medians" in out and "Wilcoxon" in out
    document = json.loads((tmp_path / "results.json").read_text())
    assert document["config"]["trials"] == 1 and len(document["trials"]) == 2
    assert (tmp_path / "results.csv").read_text().count("\n") == 2
    for name in ("selections.png", "trajectories.png", "sequences.png", "activations.png", "timing.json"):
        assert (tmp_path / name).stat().st_size > 0


def test_bnc_experiment_rejects_a_network_without_the_task(tmp_path, capsys):
    program = tmp_path / "n.bn"
    program.write_text("network n\ninput ir[8] : real\noutput left : real = 0\n"
                       "sensor s = ir[0] > 1\nbehavior b { pre s do { left = 1 } }\n")
    assert cli.main(["experiment", str(program), "--world", "khepera", "--trials", "1", "--out", str(tmp_path)]) == 1
    assert "recharge_battery" in capsys.readouterr().err


def test_demo_prints_where_the_results_are(tmp_path):
    lines = []

    class Stream:
        def write(self, text):
            lines.append(text)

    result = demo(tmp_path, trials=1, workers=0, max_ticks=60, stream=Stream())
    assert len(result.trials) == 2 and str(tmp_path) in "".join(lines)
    listed = "".join(lines).split(f"results and plots in {tmp_path}: ")[1].split("\n")[0].split(", ")
    assert "traces/trial-0-network.jsonl" in listed and all((tmp_path / name).is_file() for name in listed)
    assert "condition" in format_table(result)
    assert write_results(result, tmp_path / "again", plots=False)[0].name == "results.json"
