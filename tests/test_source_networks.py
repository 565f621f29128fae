"""Generated `.bn` programs: printed from random IR, parsed and checked by the real front
end, they must trace exactly like the IR they came from (the interpreter's laws then hold
for programs, not just for hand-built IR)."""

from __future__ import annotations

from hypothesis import HealthCheck, assume, given, settings

import bndsl
from bn_source import NotPrintable, source
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.trace import format_record, trace_record
from strategies import input_records, networks
from test_interpreter_properties import EXAMPLES, runs

SOURCE = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                  suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
"""About half of the random IR networks name a proposition in both a behavior's add and
delete lists, which no program can write (`NotPrintable`): the filtering is by design,
and a fixed seed keeps the suite's examples the same from run to run."""


def trace(network, records) -> list[str]:
    it = Interpreter(network)
    state = it.initial_state()
    return [format_record(trace_record(it, it.tick(state, r))) for r in records]


@SOURCE
@given(runs(max_size=8))
def test_a_printed_program_traces_like_its_ir(run):
    network, records = run
    try:
        text = source(network)
    except NotPrintable:
        assume(False)
    try:
        checked = bndsl.loads(text, "<generated>")
    except bndsl.CheckFailed as failure:
        if {d.code for d in failure.diagnostics} <= {"BN0207", "BN0214"}:
            assume(False)               # a divisor that folds to 0, a constant that overflows: rejected by design
        raise
    assert trace(checked, records) == trace(network, records), text
