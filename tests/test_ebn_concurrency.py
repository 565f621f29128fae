"""Rule `ebn`'s running sets beyond the tick: the planner's forward models predict with the
outputs of every behavior of a concurrent set (spec/planner.md section 1), and the
symbolic world and its models apply the effects of all of them (spec/worlds.md)."""

from __future__ import annotations

import json

from bndsl import check_source, ir
from bndsl.cli.main import main
from bndsl.runtime.forward_model import ForwardModel, Observation
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.planner import Planner
from bndsl.runtime.strips import StripsProblem
from bndsl.runtime.worlds import BoundWorld
from bndsl.runtime.worlds.symbolic import StripsModel, SymbolicModel, SymbolicWorld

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


TIDY = """
network tidy
params { rule = ebn }
resource left_hand = 1
resource right_hand = 1
sensor cup_held
sensor plate_held
sensor table_set
goal cup_held
goal plate_held
behavior take_cup { pre not cup_held  add cup_held  del table_set  uses left_hand }
behavior take_plate { pre not plate_held  add plate_held, table_set  uses right_hand }
"""
"""Two hands, one behavior each: both run in the first tick; take_plate sets the table
while take_cup clears it."""


def test_the_symbolic_world_applies_the_effects_of_every_running_behavior(tmp_path, capsys) -> None:
    net = network(TIDY)
    interpreter = Interpreter(net)
    world = BoundWorld(SymbolicWorld(net), net, "symbolic")
    first = interpreter.tick(interpreter.initial_state(), {})
    assert first.running == (0, 1)
    world.act(first.outputs, first.selected, first.running)
    # both hands' adds, and the add of table_set wins over the delete of the same tick
    # whatever the grant order
    assert world.summary()["true"] == ["cup_held", "plate_held", "table_set"]
    assert interpreter.apply_running([0, 0, 0], (1, 0)).tolist() == [1, 1, 1]
    assert interpreter.apply_running([0, 0, 1], (0,)).tolist() == interpreter.apply_effects([0, 0, 1], 0).tolist()
    program = tmp_path / "tidy.bn"
    program.write_text(TIDY)
    assert main(["run", str(program), "--world", "symbolic", "--max-ticks", "5", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ticks"] == 1 and report["world_summary"]["true"] == ["cup_held", "plate_held", "table_set"]


def test_the_symbolic_models_predict_a_running_set_like_the_world() -> None:
    net = network(TIDY.replace("pre not cup_held  ", "").replace("pre not plate_held  ", "")
                  .replace("rule = ebn", "rule = ebn  state = strips"))
    interpreter = Interpreter(net)
    counting = SymbolicModel(interpreter, (0, 0, 1))
    bits = StripsModel(StripsProblem.of(net), (0, 0, 1))
    for running in ((0, 1), (1, 0), (0,), (1,)):
        expected = tuple(interpreter.apply_running((0, 0, 1), running).tolist())
        assert counting.predict_running(counting.initial(), running, None) == expected
        assert bits.observe(bits.predict_running(bits.initial(), running, None)).counts == expected


def test_best_first_search_runs_ebn_ticks_and_predicts_running_sets() -> None:
    """`plan { budget = N }` under rule ebn: the first child's step is the running set, so
    taking the cup also takes the plate and that child holds every goal."""
    net = network(TIDY.replace("params { rule = ebn }", "params { rule = ebn }\nplan { budget = 20 }"))
    interpreter = Interpreter(net)
    planner = Planner(interpreter, SymbolicModel(interpreter, net.init))
    tree = planner.build(interpreter.initial_state())
    assert tree.sequence == (0,) and tree.best.achieved == 2 and tree.best.stop == "goals"
    take_cup, take_plate = tree.root.children
    assert take_cup.achieved == 2 and take_plate.achieved == 1
