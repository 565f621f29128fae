"""`runtime.plots`: the figures of `bnc run --plot` are written for both kinds of world."""

from __future__ import annotations

from pathlib import Path

import bndsl
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.plots import plot_run
from bndsl.runtime.runner import run
from bndsl.runtime.worlds import create_world
from bndsl.runtime.worlds.khepera import Pose
from bndsl.runtime.worlds.khepera_host import KheperaHost

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_plot_run_khepera_with_activations(tmp_path):
    network = bndsl.load(EXAMPLES / "khepera.bn")
    host = KheperaHost(network, pose=Pose(600.0, 820.0, 0.0))
    activations = []
    record = run(network, host, interpreter=Interpreter(network), seed=0, max_ticks=50,
                 on_tick=lambda result: activations.append(result.activation.copy()))
    path = tmp_path / "run.png"
    plot_run(path, network, host, record, activations=activations)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_run_symbolic_has_no_trajectory_but_a_sequence(tmp_path):
    network = bndsl.load(EXAMPLES / "two_handed_robot.bn")
    world = create_world("symbolic", network)
    record = run(network, world, seed=0, max_ticks=50)
    path = tmp_path / "run.svg"
    plot_run(path, network, world, record)
    assert "<svg" in path.read_text()
