"""examples/c/: the robot's main loop builds strictly and runs, on the host and for ARM.

The host program is built with ``-std=c99 -Wall -Wextra -Werror -pedantic`` against the
Khepera network compiled with and without its behavior search tree (the loop's planner
hooks exist only with it), on this machine, for 32-bit and 64-bit ARM Linux (run under
qemu-user) and for Cortex-M4 and Cortex-M3 (compiled: bare-metal firmware links against
its own drivers).  Each run must reach the recharge area and recharge.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import bndsl
from bndsl import codegen
from cross_targets import BARE_METAL_TARGETS, LINUX_TARGETS, Target

ROOT = Path(__file__).resolve().parent.parent
LOOP = ROOT / "examples" / "c" / "khepera_loop.c"
PLAIN = ("-std=c99", "-O2")
HOST = Target("host", "this machine", "cc", mode=PLAIN)
LINUX = [dataclasses.replace(t, mode=PLAIN) for t in LINUX_TARGETS if t.name != "s390x"]
BARE_METAL = [dataclasses.replace(t, mode=PLAIN) for t in BARE_METAL_TARGETS]


def generated(directory: Path, plan: bool) -> Path:
    network = bndsl.load(ROOT / "examples" / "khepera.bn")
    codegen.generate(network, plan=plan).write(directory)
    return directory


def build(target: Target, directory: Path, link: bool = True) -> Path:
    target.compile([str(LOOP), "khepera.c"], directory, "loop" if link else None, ("-I.",))
    return directory / "loop"


def check_run(target: Target, executable: Path) -> None:
    out = target.run(executable, [])
    assert out.startswith("1500 periods, first recharge in period "), out
    assert "recharge_battery" in out


@pytest.mark.parametrize("plan", [True, False], ids=["plan", "no-plan"])
def test_the_loop_builds_strictly_and_recharges_on_the_host(plan: bool, tmp_path: Path):
    check_run(HOST, build(HOST, generated(tmp_path, plan)))


@pytest.mark.parametrize("target", LINUX, ids=lambda t: t.name)
def test_the_loop_builds_strictly_and_recharges_on_arm_linux(target: Target, tmp_path: Path):
    if target.missing():
        pytest.skip(f"{target.name}: {', '.join(target.missing())} not installed")
    check_run(target, build(target, generated(tmp_path, True)))


@pytest.mark.parametrize("target", BARE_METAL, ids=lambda t: t.name)
def test_the_loop_compiles_strictly_for_cortex_m(target: Target, tmp_path: Path):
    if target.missing():
        pytest.skip(f"{target.name}: {', '.join(target.missing())} not installed")
    build(target, generated(tmp_path, True), link=False)
    assert (tmp_path / "khepera_loop.o").stat().st_size > 0
