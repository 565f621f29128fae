"""The template context: everything the C templates print, computed here from the IR.

Templates only loop and print (STYLE.md); every decision — identifiers, C expressions,
table contents and their index types, struct layouts — is made in this module, so a reader
can check the generated program's meaning in Python and the report can size it exactly.

Spreading runs over constant tables rather than unrolled code: the static links of
`spec/design.md` section 3 (which propositions a pair of behaviors shares) are known at compile
time, only their truth changes per tick, so a tick walks small CSR-style tables.  That
keeps code size linear in the network and the RAM/ROM split explicit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bndsl import ir, linkplan, reals, rules
from bndsl.codegen import ebn as ebn_c
from bndsl.codegen import tables as tbl
from bndsl.codegen.expressions import ExpressionEmitter, SharedReduction
from bndsl.codegen.layout import Field, Table, index_ctype, struct_size
from bndsl.codegen.names import Namer, c_prefix, c_string, json_key, member_names, sanitize
from bndsl.codegen.numbers import c_bool, c_real
from bndsl.codegen.plan import PlanContext, build_plan
from bndsl.linkplan import LinkPlan
from bndsl.rules import Rule


@dataclass(frozen=True)
class Item:
    """One declared thing: its source name, its C identifier, its JSON key literal."""

    index: int
    name: str
    ident: str
    json: str
    c_name: str          # the source name as a plain C string literal


@dataclass(frozen=True)
class InputItem(Item):
    base: str = ir.REAL
    size: int | None = None
    ctype: str = "double"

    @property
    def is_bool(self) -> bool:
        return self.base == ir.BOOL


@dataclass(frozen=True)
class OutputItem(Item):
    base: str = ir.REAL
    ctype: str = "double"
    default: str = "0.0"

    @property
    def is_bool(self) -> bool:
        return self.base == ir.BOOL


@dataclass(frozen=True)
class Computed:
    """``target = code;`` lines evaluated in order each tick."""

    index: int
    ident: str
    code: str


@dataclass(frozen=True)
class Params:
    """The network's parameters spelled in C (the ``#define``s of ``NAME.c``)."""

    phi: str
    gamma: str
    delta: str
    theta: str
    pi: str
    theta_decay: str
    max_rounds: str
    reset_theta: str
    reset_winner: str


@dataclass(frozen=True)
class DriveRows:
    """What the written-out drive of a small network (`drive_unrolled.c.j2`) spells out."""

    behaviors: list[tuple[int, tuple[int, ...], str]]
    """Per behavior: its index, its preconditions, its Δ2 as a C expression."""
    enable: list[tuple[int, tuple[int, ...], int]]
    """Per enabling pair: its index, its shared sensors, the other behavior."""
    conflict: list[tuple[int, tuple[int, ...]]]
    """Per conflicting pair: its index, its shared sensors."""
    sensors: list[int]
    """The sensors any of it reads, ascending."""


@dataclass(frozen=True)
class Helpers:
    """Which static helpers of `helpers.c.j2` the emitted expressions call (an unused static
    function is a -Wall error, so each is emitted only when called)."""

    clip01: bool = False
    """A goal's activation clipped to [0, 1]."""
    min2: bool = False
    max2: bool = False
    """nan-aware min/max of two reals."""
    min_array: bool = False
    max_array: bool = False
    """The same over a real array, left to right."""
    sum_array: bool = False
    sum_bool_array: bool = False
    any_array: bool = False
    all_array: bool = False

    @classmethod
    def called(cls, names: set[str]) -> "Helpers":
        """The helpers called, from the names `ExpressionEmitter` recorded (a name without
        a field is a generator bug: TypeError)."""
        return cls(**dict.fromkeys(names, True))


@dataclass
class Context:
    prefix: str
    PREFIX: str
    network: ir.Network
    source: str
    behaviors: list[Item]
    sensors: list[Item]
    goals: list[Item]
    inputs: list[InputItem]
    outputs: list[OutputItem]
    state_sensors: list[int]
    sensor_code: list[Computed]
    goal_code: list[Computed]
    actions: list[list[Computed]]
    params: Params
    rule: str
    spread_template: str
    tables: list[Table]
    state_fields: list[Field]
    input_fields: list[Field]
    output_fields: list[Field]
    helpers: Helpers
    init_counts: list[tuple[str, int]]
    n_enable: int
    n_conflict: int
    behavior_type: str
    """The C type of a behavior index (`layout.index_ctype`)."""
    pair_type: str
    """The C type of a pair index."""
    unrolled: bool
    """The threshold loop is written out (engine ``unrolled``), not the list-walking loop."""
    local_perception: bool
    """A tick's truths are computed in a local array and copied into the state once."""
    shared_reductions: list[SharedReduction]
    trees: dict[tuple[str, int], str]
    """(min|max, n): the body of the written-out ``NAME_max_array<n>`` helper."""
    drive_rows: DriveRows | None
    """The written-out drive (only when ``unrolled``)."""
    enable_multi: bool
    """Some enabling pair shares several sensors."""
    conflict_multi: bool
    """Some conflicting pair shares several sensors."""
    n_goal_behaviors: int
    add_goals: bool
    """Some behavior lists a goal in its add list."""
    del_goals: bool
    """Some behavior lists a goal in its delete list."""
    positive_weights: bool
    """Every link weight is finite and positive (`_weight_facts`)."""
    finite_weights: bool
    """Every weight of the rule's tables is finite (`_weight_facts`)."""
    plan: PlanContext | None = None
    permanent_goals: tuple[int, ...] = ()
    real: str = reals.DOUBLE
    """The precision of `real` values (`bndsl.reals`): their C type is `real_ctype`."""
    ebn: ebn_c.EbnContext | None = None
    """Rule ebn's tick (`spread_ebn.c.j2`) in place of the threshold loop; None otherwise."""

    @property
    def real_ctype(self) -> str:
        return reals.C_TYPES[self.real]

    @property
    def single_precision(self) -> bool:
        """Reals are C floats (`--real float`), not doubles."""
        return self.real == reals.FLOAT

    @property
    def real_suffix(self) -> str:
        """The suffix of a literal of the real type (``f`` for float)."""
        return reals.C_SUFFIXES[self.real]

    @property
    def engine(self) -> str:
        """The C threshold loop: one of `ENGINES`."""
        return "unrolled" if self.unrolled else "general"

    @property
    def want_array(self) -> str:
        """The state array the terms spreading a goal's want read: `want` (filled by
        `NAME_prepare`, 1 for a permanent goal) when there are permanent goals, else `goal`."""
        return "want" if self.permanent_goals else "goal"

    @property
    def all_tables(self) -> list[Table]:
        return self.tables + (self.plan.tables if self.plan is not None else [])

    @property
    def n_behaviors(self) -> int:
        return len(self.behaviors)

    @property
    def n_sensors(self) -> int:
        return len(self.sensors)

    @property
    def n_goals(self) -> int:
        return len(self.goals)

    @property
    def state_size(self) -> int:
        return struct_size(self.state_fields)


FIXED_MACROS = ("H", "N_BEHAVIORS", "N_SENSORS", "N_GOALS", "PHI", "GAMMA", "DELTA", "THETA", "PI",
                "THETA_DECAY", "MAX_ROUNDS", "RESET_THETA", "RESET_WINNER", "N_ENABLE", "N_CONFLICT",
                "PLAN_BREADTH", "PLAN_DEPTH", "PLAN_MAX_NODES")
"""The upper-case names every generated file defines after the network's prefix."""


UNROLL_BEHAVIORS, UNROLL_PAIRS = 16, 64
"""mkc networks up to these sizes get the threshold loop written out (`loop_unrolled.c.j2`):
activations in registers and no list walks, which is what bounds a small network's
rounds; beyond them the code would grow faster than the time it saves."""


LOCAL_SENSORS = 256
"""Networks with at most this many sensors compute a tick's truths in a local array (on the
stack: at most this many bytes) and copy them into the state once."""


def _weight_facts(rule: Rule, links: LinkPlan, params: ir.Params, real: str) -> tuple[bool, bool]:
    """Whether every weight of a rule with tables is finite, and whether every link weight
    is finite and positive (then a sum of such weights over a nonempty set is positive, so
    a link is listed exactly when one of its sensors counts).  Decided from the numbers;
    a rule whose weights are its parameters prints no table and needs neither."""
    if rule.pair_weight == "once":
        return True, True
    w = rule.weights_in(links, params, real)
    link_weights = w.backward + w.forward + w.conflict
    finite = all(math.isfinite(v) for v in w.pre + w.add_goal + w.del_goal + link_weights)
    return finite, all(0.0 < v < math.inf for v in link_weights)


def _ctype(base: str, real: str) -> str:
    return "int" if base == ir.BOOL else reals.C_TYPES[real]


def _state_fields(rule: Rule, nb: int, ns: int, ng: int, n_enable: int, n_conflict: int,
                  pair_type: str, permanent: bool, real: str) -> list[Field]:
    """The members of `NAME_state`, in order (the header prints them, the report sizes them)."""
    R = reals.C_TYPES[real]
    state_fields = [
        Field(R, "activation", nb, "a: after the last round, or after the commit's reset"),
        Field(R, "committed_activation", None, "the committed behavior's activation before its reset"),
        Field(R, "theta", None, "the threshold the next tick starts from"),
        Field(R, "theta_compared", None, "the threshold the last round was compared with"),
        Field(R, "theta_after", None, "the threshold after the last spread's loop"),
        Field(R, "goal", ng, "goal activations of the last perception"),
        *([Field(R, "want", ng, "the goals' drive: goal, or 1 for a permanent goal")] if permanent else []),
        Field(R, "drive", nb, "delta1 + delta2 of this tick"),
        Field(R, "internal", nb, "scratch: delta3 of the round being computed"),
    ]
    if rule.conflict == "stronger_takes":
        state_fields.append(Field(R, "inhibition", nb, "scratch: activation taken by conflictors"))
    if rule.pair_weight == "per_sensor":
        state_fields += [
            Field(R, "backward_weight", n_enable, "per enabling pair: its backward link's weight this tick"),
            Field(R, "forward_weight", n_enable, "per enabling pair: its forward link's weight this tick"),
            Field(R, "take_weight", n_conflict, "per conflicting pair: its conflictor link's weight this tick"),
        ]
    state_fields += [
        Field("long", "tick", None, "ticks committed since init"),
        Field("int", "rounds", None, "spreading rounds of the last spread"),
        Field("int", "winner", None, "the last spread's winner, -1 for none"),
        Field("int", "committed", None, "the behavior the last commit ran, -1 for none"),
        Field("int", "n_executable", None, "executable behaviors this tick (the list-walking loop only)"),
        Field("int", "n_backward", None, "active predecessor (backward) links this tick (likewise)"),
        Field("int", "n_forward", None, "active successor (forward) links this tick (likewise)"),
        Field("int", "n_conflict", None, "active conflictor links this tick (likewise)"),
        Field("int", "count", ns, "proposition counts (state propositions are true while > 0)"),
        Field(index_ctype(max(nb - 1, 0)), "executable_list", nb, "the executable behaviors, in order (likewise)"),
        Field(pair_type, "backward", n_enable, "enabling pairs whose predecessor link is active (or a flag per pair)"),
        Field(pair_type, "forward", n_enable, "enabling pairs whose successor link is active (or a flag per pair)"),
        Field(pair_type, "conflict", n_conflict, "conflicting pairs whose conflictor link is active (or a flag per pair)"),
        Field("unsigned char", "sensor", ns, "sensor truth of the last perception"),
        Field("unsigned char", "executable", nb, "executable behaviors of the last perception"),
    ]
    if rule.conflict == "stronger_takes":
        state_fields += [
            Field("unsigned char", "conflict_listed", n_conflict + 1,
                  "per conflicting pair: its conflictor link is active (one more: never)"),
            Field("unsigned char", "conflict_mutual", n_conflict,
                  "per active conflictor link (list order): the reverse link is active too"),
        ]
    return state_fields


def drive_rows(plan: LinkPlan, prefix: str, real: str = reals.DOUBLE) -> DriveRows:
    """What the written-out drive of a small network (`drive_unrolled.c.j2`) spells out:
    per behavior its preconditions (deduplicated, in index order, as the semantics count
    them) and its delta2, the sum from 0.0 of gamma * G over added goals, then -delta * G
    over deleted goals, parenthesized left to right as the general loop adds; per pair its
    shared sensors and the other behavior; and the sensors any of it reads."""
    PU = prefix.upper()
    behaviors = []
    for k in range(plan.n_behaviors):
        text = c_real(0.0, real)
        for term in ([f"{PU}_GAMMA * g[{j}]" for j in plan.add_goals[k]]
                     + [f"(-{PU}_DELTA) * g[{j}]" for j in plan.del_goals[k]]):   # g: the goals' want
            text = f"({text} + {term})"
        behaviors.append((k, plan.pre[k], text))
    enable = [(k, p.shared, p.other) for k, p in enumerate(plan.enabling)]
    conflict = [(k, p.shared) for k, p in enumerate(plan.conflicting)]
    used = sorted({s for _, pre, _ in behaviors for s in pre} | {s for _, shared, _ in enable for s in shared}
                  | {s for _, shared in conflict for s in shared})
    return DriveRows(behaviors, enable, conflict, used)


ENGINES = ("general", "unrolled")
"""The C threshold loops: the list-walking loop, and the loop written out for one network."""


def build_context(network: ir.Network, plan: bool = True, rule: str | None = None,
                  engine: str | None = None, real: str | None = None) -> Context:
    """Everything the templates need for ``network`` (``plan=False`` leaves the tree out;
    ``rule`` overrides the program's spreading dialect, as `bnc step --rule` does;
    ``engine`` forces one of `ENGINES`, None chooses by the network's size; ``real`` is
    the precision of `real` values, `bndsl.reals`, None for double)."""
    real = reals.check(real)
    spec = rules.get(rule or network.params.rule)
    rule = spec.name
    if engine not in (None, *ENGINES):
        raise ValueError(f"unknown C engine `{engine}` (expected one of {', '.join(ENGINES)})")
    if engine == "unrolled" and not spec.written_out:
        raise ValueError(f"rule `{rule}` has no written-out C loop (engine `unrolled`)")
    ebn = rules.is_ebn(rule)
    if ebn and real != reals.DOUBLE:
        raise ValueError(f"rule `{rule}` runs in double only (no --real {real})")
    links = linkplan.derive(network)
    prefix = c_prefix(network.name)
    PREFIX = prefix.upper()
    namer = Namer()
    for fixed in FIXED_MACROS:   # source-derived constants are PREFIX_B_/_S_/_G_…; keep these apart anyway
        namer.take(f"{PREFIX}_{fixed}")

    def items(kind: str, names: list[str]) -> list[Item]:
        return [Item(i, n, namer.take(f"{PREFIX}_{kind}_{sanitize(n).upper()}"), json_key(n), c_string(n))
                for i, n in enumerate(names)]

    behaviors = items("B", [b.name for b in network.behaviors])
    sensors = items("S", [s.name for s in network.sensors])
    goals = items("G", [g.name for g in network.goals])

    state_sensors = [i for i, s in enumerate(network.sensors) if s.is_state]
    input_names = [i.name for i in network.inputs]
    members = member_names(input_names)
    inputs = [InputItem(i, inp.name, members[i], json_key(inp.name), c_string(inp.name),
                        base=inp.type.base, size=inp.type.size, ctype=_ctype(inp.type.base, real))
              for i, inp in enumerate(network.inputs)]
    out_members = member_names([o.name for o in network.outputs])
    outputs = [OutputItem(i, o.name, out_members[i], json_key(o.name), c_string(o.name),
                          base=o.type.base, ctype=_ctype(o.type.base, real),
                          default=c_bool(bool(o.default)) if o.type.base == ir.BOOL else c_real(o.default, real))
               for i, o in enumerate(network.outputs)]

    sensor_idents = [s.ident for s in sensors]
    read_sensor = ebn_c.sensor_reader(network, sensor_idents) if ebn else lambda i: f"sensor[{sensor_idents[i]}]"
    emitter = ExpressionEmitter(prefix, network.inputs, lambda i: f"in->{inputs[i].ident}", read_sensor, real)
    order = list(network.sensor_order)
    shared = emitter.share([network.sensors[i].expr for i in order] + [g.expr for g in network.goals if g.expr is not None])
    sensor_code = [Computed(i, sensors[i].ident, ebn_c.sensor_code(network, emitter, i) if ebn
                            else emitter.emit(network.sensors[i].expr)) for i in order]
    goal_code = []
    for j, g in enumerate(network.goals):
        if g.expr is not None:
            emitter.helpers.add("clip01")
            goal_code.append(Computed(j, goals[j].ident, f"{prefix}_clip01({emitter.emit_real(g.expr)})"))
        elif ebn:       # 1 - the truth of the goal's condition, p or `not p`
            condition = f"(1.0 - truth[{sensors[g.sensor].ident}])" if g.negated else f"truth[{sensors[g.sensor].ident}]"
            goal_code.append(Computed(j, goals[j].ident, f"(1.0 - {condition})"))
        else:
            goal_code.append(Computed(j, goals[j].ident, f"(sensor[{sensors[g.sensor].ident}] ? "
                                                         f"{c_real(0.0, real)} : {c_real(1.0, real)})"))
    emitter.stop_sharing()
    actions = []
    for b in network.behaviors:
        actions.append([Computed(a.output, outputs[a.output].ident,
                                 emitter.emit(a.expr) if outputs[a.output].base == ir.BOOL else emitter.emit_real(a.expr))
                        for a in b.actions])

    p = network.params
    params = Params(
        phi=c_real(p.phi, real), gamma=c_real(p.gamma, real), delta=c_real(p.delta, real),
        theta=c_real(p.theta, real), pi=c_real(p.pi, real), theta_decay=c_real(p.theta_decay, real),
        max_rounds=str(int(p.max_rounds)), reset_theta=c_bool(p.reset_theta),
        reset_winner=c_bool(p.reset_winner),
    )
    nb, ns, ng = len(behaviors), len(sensors), len(goals)
    n_enable, n_conflict = len(links.enabling), len(links.conflicting)
    pair_type = index_ctype(max(n_enable, n_conflict, 1))
    unrolled = engine == "unrolled" or (engine is None and spec.written_out and nb <= UNROLL_BEHAVIORS
                                        and n_enable + n_conflict <= UNROLL_PAIRS)
    ebn_context = ebn_c.build_ebn(network, links, prefix, [g.ident for g in goals], emitter) if ebn else None
    if ebn_context is not None:
        state_fields = ebn_c.state_fields(nb, ns, ng, ebn_context, index_ctype(max(nb - 1, 0)))
        tables = ebn_context.tables
        finite_weights = positive_weights = True
    else:
        state_fields = _state_fields(spec, nb, ns, ng, n_enable, n_conflict, pair_type, bool(links.permanent_goals),
                                     real)
        tables = tbl.written_out_tables(links, prefix) if unrolled else (
            tbl.spreading_tables(links, prefix) + tbl.weight_tables(links, spec, p, prefix, real))
        finite_weights, positive_weights = _weight_facts(spec, links, p, real)
    input_fields = [Field(i.ctype, i.ident, i.size, f"input `{i.name}`") for i in inputs]
    output_fields = [Field(o.ctype, o.ident, None, f"output `{o.name}`") for o in outputs]
    init_counts = [(sensors[i].ident, int(network.init[i])) for i in range(ns) if network.init and network.init[i]]

    plan_context = build_plan(network, links, prefix, emitter) if plan else None
    return Context(prefix=prefix, PREFIX=PREFIX, network=network, source=network.source,
                   behaviors=behaviors, sensors=sensors, goals=goals, inputs=inputs, outputs=outputs,
                   state_sensors=state_sensors, sensor_code=sensor_code, goal_code=goal_code,
                   actions=actions, params=params, rule=rule, spread_template=spec.c_template, tables=tables,
                   state_fields=state_fields, input_fields=input_fields, output_fields=output_fields,
                   helpers=Helpers.called(emitter.helpers), init_counts=init_counts, plan=plan_context,
                   n_enable=n_enable, n_conflict=n_conflict,
                   behavior_type=index_ctype(max(nb - 1, 0)), pair_type=pair_type,
                   unrolled=unrolled, local_perception=ns <= LOCAL_SENSORS,
                   shared_reductions=shared, trees=emitter.trees,
                   drive_rows=drive_rows(links, prefix, real) if unrolled else None,
                   enable_multi=tbl.has_several(links.enabling), conflict_multi=tbl.has_several(links.conflicting),
                   n_goal_behaviors=len(links.goal_behaviors),
                   add_goals=any(links.add_goals), del_goals=any(links.del_goals),
                   positive_weights=positive_weights, finite_weights=finite_weights,
                   permanent_goals=links.permanent_goals, real=real, ebn=ebn_context)
