"""A long Khepera trace for the viewer's tests and benchmark."""

from __future__ import annotations

from pathlib import Path

KHEPERA = str(Path(__file__).resolve().parent.parent / "examples" / "khepera.bn")


def write_long_trace(path: Path, ticks: int) -> None:
    """A Khepera run of ``ticks`` ticks (a full battery, no recharge on the way), traced as
    `bnc run --trace` does; without the livelock stop, which ends a long wander as `stuck`."""
    import bndsl
    from bndsl.runtime.interpreter import Interpreter
    from bndsl.runtime.runner import run
    from bndsl.runtime.trace import JsonLinesSink
    from bndsl.runtime.trace_run import RunTrace
    from bndsl.runtime.worlds import create_world

    network = bndsl.load(KHEPERA)
    world = create_world("khepera", network, {"battery": "999"})
    interpreter = Interpreter(network)
    with open(path, "w", encoding="utf-8") as stream:
        trace = RunTrace(JsonLinesSink(stream), network, interpreter, world, "khepera",
                         run={"world": "khepera", "seed": 1, "plan": False, "max_ticks": ticks})
        record = run(network, world, interpreter=interpreter, seed=1, max_ticks=ticks, on_tick=trace.on_tick,
                     detect_livelock=False)
        trace.close()
    assert record.ticks == ticks, record.stop
