"""The ``c`` tick backend of rule `ebn`: perception, rounds, grants and `do` blocks compiled.

The network's generated C (`bndsl/codegen/templates/spread_ebn.c.j2`), loaded as a shared
library, computes a tick's truths, goals and strengths, every round of per-goal
activations and the running-set grant; this class copies an `EbnState` into the compiled
state and the outcome back into an `EbnSpread`.  What the rule does with a spread once it
is computed -- which set runs when a behavior is committed, the thresholds after it, the
state the next tick starts from -- is `runtime.ebn.EbnEngine`'s, inherited, so both
backends commit by one definition; their spreads agree to the bit (the conformance corpus
and the differential tests run both).
"""

from __future__ import annotations

import ctypes

import numpy as np

from bndsl import ir
from bndsl.runtime.c_backend import CompiledNetwork, flatten
from bndsl.runtime.ebn import EbnEngine, EbnSpread, EbnState

ENGINE = "general"
"""The C engine of rule ebn: the generated loops over flat link tables."""


class CEbnEngine(EbnEngine):
    """Rule ebn on the network compiled to C (`RULE_BACKENDS[("c", "ebn")]`)."""

    name = "c"

    def __init__(self, network: ir.Network, rule: str, topology=None, engine: str | None = None):
        super().__init__(network, rule, topology, engine="numpy")   # the rule's states and commits
        self.engine = ENGINE
        self.compiled = c = CompiledNetwork(network, rule, plan=False)
        B, S, G, R = len(network.behaviors), len(network.sensors), len(network.goals), len(network.resources)
        self._shape = (B, G)
        self._work, self._inputs, self._outputs = c.buffer("state"), c.buffer("inputs"), c.buffer("outputs")
        c.init(self._work)
        self._arrays = {
            "activation": np.zeros(B), "goal_activation": np.zeros(B * G), "thresholds": np.zeros(R),
            "counts": np.zeros(S, dtype=np.intc), "executability": np.zeros(B), "truths": np.zeros(S),
            "goals": np.zeros(G), "compared": np.zeros(R), "after": np.zeros(R),
            "requested": np.zeros(R, dtype=np.uint8), "granted": np.zeros(B, dtype=np.intc), "info": np.zeros(3),
            "values": np.zeros(max(c.n_input_values, 1)), "truth_input": np.zeros(S), "goal_input": np.zeros(G),
            "behaviors": np.zeros(B, dtype=np.intc), "output_values": np.zeros(max(len(network.outputs), 1)),
        }
        self._at = {name: ctypes.c_void_p(array.ctypes.data) for name, array in self._arrays.items()}
        for name, buffer in (("work", self._work), ("inputs", self._inputs), ("outputs", self._outputs)):
            self._at[name] = ctypes.c_void_p(ctypes.addressof(buffer))
        vp, c_int = ctypes.c_void_p, ctypes.c_int
        self._c_load_state = c.raw("load_state", None, [vp, vp, vp, vp, vp, ctypes.c_long])
        self._c_read_state = c.raw("read_state", None, [vp] * 11)
        self._c_spread = c.raw("spread", c_int, [vp, vp])
        self._c_spread_evaluated = c.raw("spread_evaluated", c_int, [vp, vp, vp, vp])
        self._c_perceive = c.raw("perceive", None, [vp, vp])
        self._c_inputs_from_doubles = c.raw("inputs_from_doubles", None, [vp, vp])
        self._c_outputs_of_set = c.raw("outputs_of_set", None, [vp, vp, vp, c_int, vp])
        self._c_outputs_to_doubles = c.raw("outputs_to_doubles", None, [vp, vp])
        self._array_inputs = c.array_inputs
        self._n_input_values = c.n_input_values
        self._loaded_values: tuple | None = None      # the values the inputs buffer holds
        self._perceived: tuple | None = None          # (values, counts) the compiled state was perceived from
        self._output_kinds = tuple((o.name, o.type.base == ir.BOOL) for o in network.outputs)

    # --- restore and save ------------------------------------------------------------------

    def _load_values(self, values: tuple) -> None:
        if values is self._loaded_values:
            return
        flat = flatten(values, self._array_inputs)
        self._arrays["values"][:len(flat)] = flat
        if len(flat) < self._n_input_values:          # a host that predicts truths gives no inputs
            self._arrays["values"][len(flat):] = 0.0
        self._c_inputs_from_doubles(self._at["inputs"], self._at["values"])
        self._loaded_values = values

    def _restore(self, state: EbnState, counts: np.ndarray) -> None:
        arrays = self._arrays
        arrays["activation"][:] = state.activation
        arrays["goal_activation"][:] = state.goal_activation.ravel()
        arrays["thresholds"][:] = state.thresholds
        arrays["counts"][:] = np.minimum(np.maximum(counts, 0), np.iinfo(np.intc).max)
        at = self._at
        self._c_load_state(at["work"], at["activation"], at["goal_activation"], at["thresholds"], at["counts"],
                           int(state.tick))

    def _save(self, state: EbnState, truths, goals, counts: np.ndarray, values: tuple) -> EbnSpread:
        """The tick just spread from ``state``, out of the compiled state; ``truths`` and
        ``goals`` None: the compiled perception's."""
        arrays, at = self._arrays, self._at
        self._c_read_state(at["work"], at["activation"], at["goal_activation"], at["executability"], at["truths"],
                           at["goals"], at["compared"], at["after"], at["requested"], at["granted"], at["info"])
        info = arrays["info"].tolist()
        running = tuple(arrays["granted"][:int(info[2])].tolist())
        executability = arrays["executability"].copy()
        if truths is None:
            truths, goals = arrays["truths"].copy(), arrays["goals"].copy()
        return EbnSpread(state.tick + 1, info[0], info[0], int(info[1]), arrays["activation"].copy(),
                         executability > 0.0, running[0] if running else None, truths, goals, counts, values,
                         running=running, executability=executability,
                         goal_activation=arrays["goal_activation"].reshape(self._shape).copy(),
                         thresholds=arrays["compared"].copy(),
                         requested=tuple(arrays["requested"].astype(bool).tolist()),
                         thresholds_after=tuple(arrays["after"].tolist()))

    # --- the protocol ------------------------------------------------------------------------

    def spread(self, state: EbnState, values: tuple, counts: np.ndarray) -> EbnSpread:
        self._restore(state, counts)
        self._load_values(values)
        self._c_spread(self._at["work"], self._at["inputs"])
        self._perceived = (values, counts)
        spread = self._save(state, None, None, counts, values)
        self._held = (state, spread)
        return spread

    def spread_evaluated(self, state: EbnState, truths, goals, counts=None, values: tuple = ()) -> EbnSpread:
        truths = np.asarray(truths, dtype=np.float64)
        goals = np.asarray(goals, dtype=np.float64)
        counts = state.counts if counts is None else counts
        self._restore(state, counts)
        self._load_values(values)
        self._arrays["truth_input"][:] = truths
        self._arrays["goal_input"][:] = goals
        at = self._at
        self._c_spread_evaluated(at["work"], at["inputs"], at["truth_input"], at["goal_input"])
        self._perceived = None
        spread = self._save(state, truths, goals, counts, values)
        self._held = (state, spread)
        return spread

    def evaluate(self, values: tuple, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor truths and goal activations, perceived by the compiled code (skipped when
        the compiled state was last spread from these same objects)."""
        last = self._perceived
        if last is None or last[0] is not values or last[1] is not counts:
            self._restore(self.initial_state(), counts)
            self._load_values(values)
            self._c_perceive(self._at["work"], self._at["inputs"])
            self._perceived = (values, counts)
        arrays, at = self._arrays, self._at
        self._c_read_state(at["work"], at["activation"], at["goal_activation"], at["executability"], at["truths"],
                           at["goals"], at["compared"], at["after"], at["requested"], at["granted"], at["info"])
        return arrays["truths"].copy(), arrays["goals"].copy()

    def outputs_of(self, running, values: tuple, truths: np.ndarray) -> dict[str, float | bool]:
        """Defaults, then each running behavior's compiled `do` block, in grant order."""
        arrays, at = self._arrays, self._at
        self._load_values(values)
        arrays["truth_input"][:] = truths
        arrays["behaviors"][:len(running)] = running
        self._c_outputs_of_set(at["truth_input"], at["inputs"], at["behaviors"], len(running), at["outputs"])
        self._c_outputs_to_doubles(at["outputs"], at["output_values"])
        return {name: (bool(v) if is_bool else v)
                for (name, is_bool), v in zip(self._output_kinds, arrays["output_values"].tolist())}
