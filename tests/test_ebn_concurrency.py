"""Rule `ebn`'s running sets beyond the tick: the planner's forward models predict with the
outputs of every behavior of a concurrent set (spec/planner.md section 1)."""

from __future__ import annotations

from bndsl import check_source, ir
from bndsl.runtime.forward_model import ForwardModel, Observation
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.planner import Planner

DRIVE_AND_CHARGE = """
network drive_and_charge
params { rule = ebn }
resource wheels = 1
resource charger = 1
output speed : real = 0 uses wheels
output charging : bool = false uses charger
sensor low : truth = 1
goal moved = 1
goal charged = 1
behavior drive { add moved  uses wheels  do { speed = 1 } }
behavior charge { pre low  add charged  uses charger  do { charging = true } }
"""
"""Both behaviors reach 0.8 = γ · 1 in the first round, θ of either resource, so they run
together: drive first (declaration order), charge beside it."""


def network(text: str) -> ir.Network:
    net, diagnostics = check_source(text)
    assert net is not None, [d.message for d in diagnostics]
    return net


class RecordingModel(ForwardModel):
    """A world model that rolls by the outputs it is handed (a state is the tuple of the
    outputs of every step so far)."""

    def initial(self):
        return ()

    def predict(self, state, behavior, controller):
        return state + (tuple(sorted(controller({}).items())),)

    def observe(self, state):
        return Observation({}, ())


def test_a_world_model_predicts_the_first_child_with_the_outputs_of_the_whole_running_set() -> None:
    interpreter = Interpreter(network(DRIVE_AND_CHARGE))
    state = interpreter.initial_state()
    assert interpreter.tick(state.copy(), {}).running == (0, 1)
    tree = Planner(interpreter, RecordingModel(), ir.Plan(breadth=2, depth=1)).build(state)
    drive, charge = tree.root.children
    assert (drive.behavior, charge.behavior) == (0, 1)
    # the step of drive, the tick's first behavior, is the running set: the charger's
    # output is predicted beside the wheels'; charge alone is a forced tick
    assert drive.model_state == ((("charging", True), ("speed", 1.0)),)
    assert charge.model_state == ((("charging", True), ("speed", 0.0)),)


def test_the_running_set_controller_matches_the_tick_outputs() -> None:
    interpreter = Interpreter(network(DRIVE_AND_CHARGE))
    result = interpreter.tick(interpreter.initial_state(), {})
    for trusted in (False, True):
        assert interpreter.controller(result.running, trusted)({}) == result.outputs
