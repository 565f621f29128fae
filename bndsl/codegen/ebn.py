"""The C of rule `ebn` (spec/semantics.md section 14): its tables, state and spelled parameters.

`spread_ebn.c.j2` walks flat constant tables built here from the link plan and the ebn
link entries (`bndsl.ebnlinks`), the ones the Python engines walk: per behavior its
preconditions, its goal entries and the link entries into it in tie order, and the
resources it uses.  Each per-tick and per-round product is spelled in the template in the
order `runtime/ebn_kernels.py` writes it, so C and Python give the same bits.  A truth
array has one slot more than there are sensors, always 1.0: an entry without a degree
reads it, and ``prob * 1.0`` is ``prob`` to the bit, as the Python engines compute it.
"""

from __future__ import annotations

from dataclasses import dataclass

from bndsl import ebnlinks, ir, linkplan
from bndsl.codegen.expressions import ExpressionEmitter
from bndsl.codegen.layout import Field, Table, index_ctype
from bndsl.codegen.names import Namer, c_string, json_key, sanitize
from bndsl.codegen.numbers import c_double
from bndsl.codegen.tables import csr, reals_table
from bndsl.linkplan import LinkPlan
from bndsl.rules.ebn import EXECUTION_FLOOR, THRESHOLD_FLOOR


@dataclass(frozen=True)
class Resource:
    index: int
    name: str
    ident: str
    json: str
    c_name: str
    units: int


@dataclass(frozen=True)
class EbnParams:
    """The rule's parameters spelled in C (the ``#define``s of ``NAME.c``)."""

    beta: str
    theta: str
    theta_reduction: str
    execution_floor: str
    threshold_floor: str
    sigma: str
    gain: str
    sequential: bool
    concurrent: bool
    transfer: bool


@dataclass(frozen=True)
class Strength:
    """A goal's strength ι · r as C: ``importance`` and, with a relevance, its code."""

    index: int
    ident: str
    importance: str
    relevance: str | None


@dataclass
class EbnContext:
    resources: list[Resource]
    params: EbnParams
    tables: list[Table]
    strengths: list[Strength]
    n_goal_entries: int
    n_links: int
    n_levels: int
    """Truth levels per sensor in the state's `truth`: τ, 1 − τ and, where a successor link's
    holder needs `not p`, 1 − (1 − τ) (which is not always τ to the bit)."""
    link_type: str
    """The C type of a link entry's index."""
    links_graded: bool
    """Some link entry has a degree: expectations are computed per tick (else each is its
    probability)."""
    links_certain: bool
    """No link entry has a degree or a probability below 1: every expectation is 1.0."""
    row_in_locals: bool
    """A round weighs a row in locals (registers), the goals written out: at most
    `LOCAL_GOALS` goals.  Otherwise in memory, the goal loop left to the vectorizer."""
    stop_early: bool
    """Every behavior uses a resource: a grant may stop once no later behavior can run."""

    @property
    def n_resources(self) -> int:
        return len(self.resources)


LOCAL_GOALS = 4
"""Up to this many goals a round keeps a row's cells in locals: fewer than a vector loop
needs to pay off at -O2, few enough to stay in registers."""


def sensor_reader(network: ir.Network, idents: list[str]):
    """How C expressions read sensor ``i`` under ebn: a truth sensor as its real truth, any
    other as a bool (its truth, 0 or 1, is not 0)."""
    def read(i: int) -> str:
        return f"truth[{idents[i]}]" if network.sensors[i].truth else f"(truth[{idents[i]}] != 0.0)"
    return read


def sensor_code(network: ir.Network, emitter: ExpressionEmitter, i: int) -> str:
    """Sensor ``i``'s truth as C: a truth sensor's expression clipped to [0, 1], a bool
    sensor's 1.0 or 0.0 (as the Python engines convert `_clip` and `_bool` values)."""
    expr = network.sensors[i].expr
    if network.sensors[i].truth:
        emitter.helpers.add("clip01")
        return f"{emitter.prefix}_clip01({emitter.emit_real(expr)})"
    return f"({emitter.emit(expr)} ? 1.0 : 0.0)"


def build_ebn(network: ir.Network, links: LinkPlan, prefix: str, goal_idents: list[str],
              emitter: ExpressionEmitter) -> EbnContext:
    """Tables, strengths and parameters of ``network``'s ebn tick."""
    PREFIX = prefix.upper()
    namer = Namer()
    resources = [Resource(r, res.name, namer.take(f"{PREFIX}_R_{sanitize(res.name).upper()}"), json_key(res.name),
                          c_string(res.name), res.units) for r, res in enumerate(network.resources)]
    nb, ns, nr = links.n_behaviors, links.n_sensors, len(resources)
    entries = ebnlinks.derive(network, links)
    negated = [set(row) for row in links.pre_negated] if links.pre_negated else [set()] * nb

    def degree(d: int) -> int:
        return ns if d == ebnlinks.NO_DEGREE else d

    goal_rows: list[list[ebnlinks.GoalEntry]] = [[] for _ in range(nb)]
    for (k, _), entry in entries.goal_cells().items():
        goal_rows[k].append(entry)
    goal_flat = [e for row in goal_rows for e in row]
    link_flat = [entries.links[i] for i in entries.by_target()]
    link_starts = [0] * (nb + 1)
    for e in link_flat:
        link_starts[e.target + 1] += 1
    for b in range(nb):
        link_starts[b + 1] += link_starts[b]
    goal_starts = [0]
    for row in goal_rows:
        goal_starts.append(goal_starts[-1] + len(row))
    behavior_type = index_ctype(max(nb - 1, 0))
    truth_type = index_ctype(ns)
    levels = 3 if any(e.successor and e.negated for e in link_flat) else 2
    graded = any(e.degree != ebnlinks.NO_DEGREE for e in link_flat)
    certain = not graded and all(e.prob == 1.0 for e in link_flat)

    def level(sensor: int, inverted: bool) -> int:
        return (ns + 1) * inverted + sensor

    def link_level(e: ebnlinks.LinkEntry) -> int:
        """The level of a link entry's factor: a successor's 1 - l, a conflictor's l, where
        l is the holder's precondition truth (1 - the truth for `not p`)."""
        return (ns + 1) * (e.negated + e.successor) + e.sensor

    level_type = index_ctype(levels * (ns + 1) - 1)
    stop_early = all(b.uses for b in network.behaviors)
    fewest = [min((u for b in network.behaviors for used, u in b.uses if used == r), default=resources[r].units + 1)
              for r in range(nr)]
    tables = [
        Table(index_ctype(sum(map(len, links.pre))), f"{prefix}_pre_start",
              tuple(map(str, linkplan.csr(links.pre)[0])), "preconditions: row offsets"),
        Table(level_type, f"{prefix}_pre_level",
              tuple(str(level(s, s in negated[k])) for k, row in enumerate(links.pre) for s in row),
              "preconditions: the truth level each reads, p's truth or (`not p`) 1 - it"),
        *csr(prefix, "uses", [[r for r, _ in b.uses] for b in network.behaviors], nr, "resources used"),
        Table(index_ctype(max([u for b in network.behaviors for _, u in b.uses], default=0)), f"{prefix}_uses_units",
              tuple(str(u) for b in network.behaviors for _, u in b.uses), "units of each resource used"),
        Table("int", f"{prefix}_resource_units", tuple(str(r.units) for r in resources), "units of each resource"),
        *([Table("int", f"{prefix}_fewest_units", tuple(str(fewest[r]) for r in range(nr)),
                 "per resource: the fewest units a behavior uses of it (more than it has: none does)")]
          if stop_early else []),
        Table(index_ctype(len(goal_flat)), f"{prefix}_goal_entry_start",
              tuple(map(str, goal_starts)),
              "goal entries per behavior: row offsets"),
        Table(index_ctype(max(links.n_goals - 1, 0)), f"{prefix}_goal_entry_goal",
              tuple(str(e.goal) for e in goal_flat), "goal entries: the goal"),
        reals_table(prefix, "goal_entry_gain", [e.gain for e in goal_flat], "goal entries: gamma, or -delta"),
        reals_table(prefix, "goal_entry_prob", [e.prob for e in goal_flat], "goal entries: probability"),
        Table(truth_type, f"{prefix}_goal_entry_degree", tuple(str(degree(e.degree)) for e in goal_flat),
              "goal entries: the sensor grading them (N_SENSORS: none)"),
        Table("int", f"{prefix}_link_start",
              tuple(map(str, link_starts)),
              "link entries into each behavior, in tie order: row offsets"),
        Table(behavior_type, f"{prefix}_link_source", tuple(str(e.source) for e in link_flat),
              "link entries: the precondition holder"),
        Table(level_type, f"{prefix}_link_level", tuple(str(link_level(e)) for e in link_flat),
              "link entries: the truth level their factor multiplies (1 - l for a successor, l for a "
              "conflictor, l the holder's precondition truth)"),
        reals_table(prefix, "link_gain", [e.gain for e in link_flat], "link entries: gamma, or -delta"),
        *([] if certain else [reals_table(prefix, "link_prob", [e.prob for e in link_flat], "link entries: probability")]),
        *([Table(truth_type, f"{prefix}_link_degree", tuple(str(degree(e.degree)) for e in link_flat),
                 "link entries: the sensor grading them (N_SENSORS: none)")] if graded else []),
    ]
    strengths = []
    relevant = any(g.relevance is not None for g in network.goals)
    for j, g in enumerate(network.goals):
        relevance = None
        if g.relevance is not None:
            emitter.helpers.add("clip01")
            relevance = f"{prefix}_clip01({emitter.emit_real(g.relevance)})"
        elif relevant:
            relevance = "1.0"      # the Python engine multiplies every importance once some goal has a relevance
        strengths.append(Strength(j, goal_idents[j], c_double(float(g.importance)), relevance))
    p = network.params
    params = EbnParams(
        beta=c_double(float(p.beta)), theta=c_double(float(p.theta)), theta_reduction=c_double(float(p.theta_reduction)),
        execution_floor=c_double(EXECUTION_FLOOR), threshold_floor=c_double(THRESHOLD_FLOOR),
        sigma=c_double(float(p.sigma)), gain=c_double(float(p.gain)),
        sequential=p.order == "sequential", concurrent=bool(p.concurrent), transfer=bool(p.transfer))
    return EbnContext(resources, params, tables, strengths, len(goal_flat), len(link_flat), levels,
                      index_ctype(max(len(link_flat) - 1, 0)), graded, certain, links.n_goals <= LOCAL_GOALS,
                      stop_early)


def state_fields(nb: int, ns: int, ng: int, ebn: EbnContext, behavior_type: str) -> list[Field]:
    """The members of `NAME_state` under rule ebn, in order."""
    cells, nr = nb * ng, ebn.n_resources
    return [
        Field("double", "activation", nb, "a(k) after the last round"),
        *([Field("double", "goal_activation", cells, "a(k, g) after the last round, behavior-major")]
          if ebn.params.sequential else
          [Field("double", "goal_activation", 2 * cells, "a(k, g), behavior-major: the last round's, and the next"),
           Field("int", "side", None, "which half of goal_activation holds the last round's")]),
        *([Field("double", "spread_from", cells, "scratch: sigma(a(k, g)) as the links read it")]
          if ebn.params.transfer else []),
        Field("double", "truth", ebn.n_levels * (ns + 1),
              "sensor truths of the last perception, then 1.0; then 1 - each (and 1 - (1 - each))"),
        Field("double", "goal", ng, "goal activations of the last perception"),
        Field("double", "strength", ng, "goal strengths (importance * relevance) of the last perception"),
        Field("double", "executability", nb, "product of the precondition truths"),
        Field("double", "value", nb, "scratch: executability * activation of the round"),
        Field("double", "goal_term", ebn.n_goal_entries, "per goal entry: (gain * strength) * expectation"),
        *([Field("double", "expectation", ebn.n_links, "per link entry: probability * truth of its degree")]
          if ebn.links_graded else []),
        Field("double", "threshold", nr, "per resource: the threshold the next tick starts from"),
        Field("double", "threshold_compared", nr, "per resource: the threshold the last round compared with"),
        Field("double", "threshold_after", nr, "per resource: after the last round, when its own set runs"),
        Field("double", "theta_compared", None, "the lowest compared threshold (the floor 0.01 without resources)"),
        Field("long", "tick", None, "ticks committed since init"),
        Field("int", "rounds", None, "rounds of the last spread"),
        Field("int", "winner", None, "the first behavior the last spread granted, -1 for none"),
        Field("int", "committed", None, "the behavior the last commit ran first, -1 for none"),
        Field("int", "n_granted", None, "behaviors the last spread's round granted"),
        Field("int", "n_running", None, "behaviors the last commit ran"),
        Field("int", "count", ns, "proposition counts (state propositions are true while > 0)"),
        Field("int", "listed", None, "1 once this tick's carrying link entries are listed"),
        Field("int", "carrying_start", nb + 1, "per behavior: its first carrying link entry in `carrying`"),
        Field(ebn.link_type, "carrying", ebn.n_links, "the carrying link entries, per receiving behavior"),
        Field(behavior_type, "order", nb, "scratch: the candidates not yet tried, a binary heap"),
        Field(behavior_type, "granted", nb, "the last spread's running set, in grant order"),
        Field(behavior_type, "running", nb, "the last commit's running set, in grant order"),
        Field("unsigned char", "requested", nr, "per resource: requested in the last round"),
        Field("unsigned char", "executable", nb, "executability > 0 in the last perception"),
    ]
