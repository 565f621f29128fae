"""`ast.Program` → `ir.Network`: names, types, lists, settings, and the warnings.

The checker is the only producer of the IR.  It runs in passes so that declaration order
never matters for name resolution: (1) collect every declared name, in source order (so
the later of two declarations is the duplicate), (2) evaluate constants, each after the
constants it reads, (3) check expressions, behaviors and settings, (4) derive the
sensors' evaluation order and the warnings.  Every problem is reported as a diagnostic and checking goes
on; the IR is only returned when there is no error.
"""

from __future__ import annotations

import dataclasses

from bndsl import ast, ir, rules
from bndsl.diagnostics import Diagnostic, DiagnosticSink, NameIndex, Span, did_you_mean
from bndsl.expressions import KIND_WORDS, ExpressionChecker, Symbol
from bndsl.graphs import is_circle, strongly_connected_components
from bndsl.settings import (EBN_GAIN_LIMIT, MAX_COUNT, MAX_PLAN_NODES, PARAMS, PLAN, SettingSpec, number_text,
                             plan_nodes)

RUNTIME_KINDS = frozenset({"input", "const", "sensor"})
CONSTANT_KINDS = frozenset({"const"})
TYPE_NAMES = ("real", "bool")
SENSOR_TYPES = ("bool", "truth")
MAX_UNITS = 1_000_000
"""Most units a resource holds (and a behavior claims): far beyond any robot, and every
sum of them fits a C `int`."""
MAX_ARRAY = 1 << 16
MAX_NAME = 64
"""Longest name (BN0105): the network's name becomes C file names and every C identifier's
prefix, the others C identifiers and string literals, which must stay within what file
systems (255 bytes) and C compilers (4,095 characters in a literal) accept."""


def _names_in(node) -> list[str]:
    """Every name an AST expression reads."""
    if isinstance(node, ast.Name):
        return [node.id]
    if isinstance(node, ast.Index):
        return [node.base.id] + _names_in(node.index)
    if isinstance(node, ast.Call):
        return [n for a in node.args for n in _names_in(a)]
    if isinstance(node, ast.Unary):
        return _names_in(node.operand)
    if isinstance(node, ast.Binary):
        return _names_in(node.left) + _names_in(node.right)
    if isinstance(node, ast.IfElse):
        return _names_in(node.cond) + _names_in(node.then) + _names_in(node.otherwise)
    return []


def negated_goal_name(sensor: str) -> str:
    """The name of ``goal not SENSOR`` in traces and tables: ``not_SENSOR``."""
    return f"not_{sensor}"


def check_program(program: ast.Program, filename: str = "<input>") -> tuple[ir.Network | None, list[Diagnostic]]:
    checker = _Checker(program, filename)
    network = checker.run()
    return network, checker.sink.items


class _Checker:
    def __init__(self, program: ast.Program, filename: str):
        self.program = program
        self.filename = filename
        self.sink = DiagnosticSink()
        self.symbols: dict[str, Symbol] = {}
        self.goal_names: dict[str, int] = {}
        self.negated_goals: dict[int, int] = {}
        """Per sensor, the index of the goal ``goal not SENSOR`` that makes it false."""
        self.exprs = ExpressionChecker(self.symbols, self.sink, program.broken_names)
        self._indices: dict[str, NameIndex] = {}

    def _suggest(self, name: str, key: str, candidates) -> str | None:
        """A "did you mean" hint for ``name`` among ``candidates()``, indexed once per
        ``key`` (the lists are read after the symbol table is complete)."""
        index = self._indices.get(key)
        if index is None:
            index = self._indices[key] = NameIndex(candidates())
        return did_you_mean(name, index)

    # -- pass 1: declarations ---------------------------------------------------------
    def _name_fits(self, name: ast.Name) -> bool:
        if len(name.id) <= MAX_NAME:
            return True
        self.sink.error("BN0105", name.span, f"a name has at most {MAX_NAME} characters; this one has {len(name.id)}")
        self._quiet(name.id)
        return False

    def _declare(self, name: ast.Name, kind: str, index: int, decl, **extra) -> bool:
        if not self._name_fits(name):
            return False
        previous = self.symbols.get(name.id)
        if previous is not None:
            self.sink.error("BN0103", name.span,
                            f"`{name.id}` is already declared as {KIND_WORDS[previous.kind]}",
                            secondary=previous.decl.name.span, secondary_message="first declared here")
            return False
        self.symbols[name.id] = Symbol(kind, index, decl, **extra)
        return True

    def _type(self, type_name: ast.Name, size: int | None = None) -> ir.ValueType | None:
        if type_name.id not in TYPE_NAMES:
            self.sink.error("BN0202", type_name.span, f"unknown type `{type_name.id}`",
                            hint=did_you_mean(type_name.id, TYPE_NAMES) or "the types are `real` and `bool`")
            return None
        return ir.ValueType(type_name.id, size)

    def run(self) -> ir.Network | None:
        items = self.program.items
        by_kind: dict[type, list] = {}
        for item in items:
            by_kind.setdefault(type(item), []).append(item)
        get = lambda cls: by_kind.get(cls, [])  # noqa: E731

        networks = get(ast.NetworkDecl)
        if not networks:
            if ast.BROKEN_NETWORK not in self.program.broken_names:
                self.sink.error("BN0101", Span(1, 1, 1, 2), "missing `network NAME` declaration",
                                hint="start the file with `network my_robot`")
        for network in networks[:1]:
            self._name_fits(network.name)
        for extra in networks[1:]:
            self.sink.error("BN0102", extra.span, "a file declares exactly one network",
                            secondary=networks[0].span, secondary_message="first declared here")

        # Declarations in source order, so that of two declarations of one name the later
        # is the duplicate, whatever their kinds.
        self.inputs: list[ir.Input] = []
        self.output_decls: list[ast.OutputDecl] = []
        self.sensor_decls: list[ast.SensorDecl] = []
        self.behavior_decls: list[ast.BehaviorDecl] = []
        self.resource_decls: list[ast.ResourceDecl] = []
        self.const_decls: dict[str, ast.ConstDecl] = {}
        goal_candidates: list[ast.GoalDecl] = []
        for decl in items:
            kind = type(decl)
            if kind is ast.InputDecl:
                size = decl.size
                if size is not None and not 1 <= size <= MAX_ARRAY:
                    self.sink.error("BN0208", decl.size_span,
                                    f"array size must be between 1 and {MAX_ARRAY}, not {size}")
                    size = 1
                value_type = self._type(decl.type_name, size) or ir.ValueType("real", size)
                if self._declare(decl.name, "input", len(self.inputs), decl, type=value_type):
                    self.inputs.append(ir.Input(decl.name.id, value_type))
            elif kind is ast.OutputDecl:
                value_type = self._type(decl.type_name) or ir.REAL_T
                if self._declare(decl.name, "output", len(self.output_decls), decl, type=value_type):
                    self.output_decls.append(decl)
            elif kind is ast.SensorDecl:
                if self._declare(decl.name, "sensor", len(self.sensor_decls), decl, type=self._sensor_type(decl)):
                    self.sensor_decls.append(decl)
            elif kind is ast.ResourceDecl:
                if self._declare(decl.name, "resource", len(self.resource_decls), decl):
                    self.resource_decls.append(decl)
            elif kind is ast.BehaviorDecl:
                if self._declare(decl.name, "behavior", len(self.behavior_decls), decl):
                    self.behavior_decls.append(decl)
            elif kind is ast.ConstDecl:
                if self._declare(decl.name, "const", len(self.const_decls), decl):
                    self.const_decls[decl.name.id] = decl
            elif kind is ast.GoalDecl:
                if decl.expr is None or decl.negated or self._declare(decl.name, "goal", 0, decl):
                    goal_candidates.append(decl)
        self._goals(goal_candidates)

        # -- pass 2: constants, each after the constants it reads -----------------------
        self._constants()

        # -- pass 3: everything that reads expressions ----------------------------------
        params = self._settings(get(ast.ParamsBlock), PARAMS, "params")
        self.ebn = rules.is_ebn(params["rule"])
        self.rule = params["rule"]
        # a params block that failed to parse may have named any rule: no rule errors then
        self.rule_unknown = ast.BROKEN_PARAMS in self.program.broken_names and not get(ast.ParamsBlock)
        self._rule_settings(params)
        plan_blocks = get(ast.PlanBlock)
        plan = self._settings(plan_blocks, PLAN, "plan") if plan_blocks else None
        self.resource_units: list[int | None] = []          # None: reported invalid
        self.uses_reported: set[str] = set()                 # behaviors with a reported `uses` entry
        resources = [self._resource(d) for d in self.resource_decls]
        outputs = [self._output(d, i) for i, d in enumerate(self.output_decls)]
        self.sensor_deps: dict[int, set[int]] = {}
        sensors = [self._sensor(d, i) for i, d in enumerate(self.sensor_decls)]
        goals = [self._goal(d) for d in self.goal_decls]
        behaviors = [self._behavior(d) for d in self.behavior_decls]
        self._output_writers(outputs, behaviors, resources)
        init = self._init(get(ast.InitBlock), params["state"])
        order = self._sensor_order()
        if networks and not get(ast.BehaviorDecl) and not self.sink.has_errors and self.program.complete:
            self.sink.error("BN0106", networks[0].name.span, f"network `{networks[0].name.id}` has no behavior",
                            hint="declare at least one `behavior NAME { … }`: a network selects among its behaviors")
        if self.sink.has_errors or not networks:
            return None

        network = ir.Network(
            name=networks[0].name.id,
            source=self.filename,
            params=ir.Params(**params),
            plan=ir.Plan(**plan) if plan is not None else None,
            inputs=tuple(self.inputs),
            outputs=tuple(outputs),
            sensors=tuple(sensors),
            goals=tuple(goals),
            behaviors=tuple(behaviors),
            init=init,
            sensor_order=order,
            resources=tuple(resources),
        )
        if self.program.complete:
            self._warnings(network)
        return network

    def _goals(self, decls: list[ast.GoalDecl]) -> None:
        """Number the goals in source order; `goal NAME` must name a sensor (declared anywhere)."""
        self.goal_decls: list[ast.GoalDecl] = []
        for decl in decls:
            name = negated_goal_name(decl.name.id) if decl.negated else decl.name.id
            if decl.negated and decl.expr is not None:
                self.sink.error("BN0611", decl.name.span,
                                f"`goal not {decl.name.id}` names the sensor it makes false and takes no expression",
                                hint=f"write `goal not {decl.name.id}`, or `goal NAME = EXPR` for a graded goal")
                continue
            if name in self.goal_names:
                first = self.goal_decls[self.goal_names[name]]
                self.sink.error("BN0103", decl.name.span, f"`{name}` is already declared as a goal",
                                secondary=first.name.span, secondary_message="first declared here")
                continue
            symbol = self.symbols.get(decl.name.id)
            if decl.expr is None and (symbol is None or symbol.kind != "sensor"):
                if decl.name.id not in self.program.broken_names:
                    written = f"not {decl.name.id}" if decl.negated else name
                    what = f"`{decl.name.id}` is {KIND_WORDS[symbol.kind]}" if symbol else f"there is no sensor `{decl.name.id}`"
                    self.sink.error("BN0503", decl.name.span,
                                    f"`goal {written}` without an expression must name a sensor, and {what}",
                                    hint=self._suggest(decl.name.id, "sensors", lambda: (d.name.id for d in self.sensor_decls))
                                    or f"declare `sensor {decl.name.id}` or give the goal an expression")
                continue
            if decl.permanent and decl.expr is not None:
                self.sink.error("BN0506", decl.name.span,
                                f"goal `{name}` has an expression and is `permanent`",
                                hint="only a goal naming a sensor is permanent; "
                                     "an expression goal grades its own activation")
                continue
            self.goal_names[name] = len(self.goal_decls)
            if decl.negated:
                self.negated_goals[symbol.index] = len(self.goal_decls)
            self.goal_decls.append(decl)

    def _constants(self) -> None:
        """Evaluate every constant after the constants its value reads; report each circle."""
        names = list(self.const_decls)
        reads = {n: [m for m in _names_in(self.const_decls[n].value) if m in self.const_decls] for n in names}
        for name in names:  # unevaluated: not readable until its value is known
            del self.symbols[name]
        self.exprs.names_changed()
        failed: set[str] = set()
        for component in strongly_connected_components(names, reads):
            if is_circle(component, reads):
                ordered = sorted(component, key=lambda n: self.const_decls[n].span.line)
                circle = " → ".join(f"`{n}`" for n in ordered + ordered[:1])
                self.sink.error("BN0215", self.const_decls[ordered[0]].name.span,
                                f"constants are defined in a circle: {circle}")
                failed.update(component)
                self._quiet(*component)
                continue
            name = component[0]
            if any(m in failed for m in reads[name]):
                failed.add(name)
                self._quiet(name)
                continue
            decl = self.const_decls[name]
            value = self.exprs.check(decl.value, CONSTANT_KINDS)
            if value is not None and not isinstance(value, ir.Const):
                self.sink.error("BN0209", decl.value.span, "a constant's value must be constant")
                value = None
            if value is None:
                failed.add(name)
                self._quiet(name)
                continue
            self.symbols[name] = Symbol("const", 0, decl, type=value.type, value=value.value)
            self.exprs.names_changed()

    def _quiet(self, *names: str) -> None:
        """Names whose declaration is broken: reading them raises no further error."""
        self.program = dataclasses.replace(self.program, broken_names=self.program.broken_names | set(names))
        self.exprs.quiet_names = self.program.broken_names

    # -- settings ---------------------------------------------------------------------
    def _settings(self, blocks, catalogue: dict[str, SettingSpec], block_name: str) -> dict:
        values = {name: spec.default for name, spec in catalogue.items()}
        for extra in blocks[1:]:
            self.sink.error("BN0405", extra.span, f"a file has at most one `{block_name}` block",
                            secondary=blocks[0].span, secondary_message="first block here")
        seen: dict[str, ast.Setting] = {}
        accepted: set[str] = set()
        for block in blocks[:1]:
            for setting in block.settings:
                name = setting.name.id
                spec = catalogue.get(name)
                if spec is None:
                    self.sink.error("BN0401", setting.name.span, f"unknown {block_name} setting `{name}`",
                                    hint=did_you_mean(name, catalogue) or f"the settings are {', '.join(catalogue)}")
                    continue
                if name in seen:
                    self.sink.error("BN0404", setting.name.span, f"`{name}` is set twice",
                                    secondary=seen[name].name.span, secondary_message="first set here")
                    continue
                seen[name] = setting
                value = self._setting_value(setting, spec)
                if value is not None:
                    values[name] = value
                    accepted.add(name)
        if block_name == "params":
            self.params_seen, self.params_accepted = seen, accepted
        if block_name == "plan" and values.get("score") == "default":
            values["score"] = None
        if block_name == "plan" and plan_nodes(values["breadth"], values["depth"]) > MAX_PLAN_NODES:
            last = max((seen[n] for n in ("breadth", "depth") if n in seen), key=lambda s: (s.span.line, s.span.col))
            self.sink.error("BN0402", last.value.span,
                            f"a search tree of breadth {values['breadth']} and depth {values['depth']} has "
                            f"{plan_nodes(values['breadth'], values['depth']):,} nodes; at most {MAX_PLAN_NODES:,}",
                            hint="lower `depth` or `breadth`")
        return values

    def _setting_value(self, setting: ast.Setting, spec: SettingSpec):
        node = setting.value
        if spec.kind in ("word", "score") and isinstance(node, ast.Name) and node.id not in self.symbols:
            if node.id in spec.words:
                return node.id
            if spec.kind == "word":
                self.sink.error("BN0403", node.span, f"`{spec.name}` must be {spec.range_text()}, not `{node.id}`",
                                hint=did_you_mean(node.id, spec.words))
                return None
        if spec.kind == "score":
            return self.exprs.expect(node, ir.REAL_T, "the plan's `score`", RUNTIME_KINDS)
        value = self.exprs.check(node, CONSTANT_KINDS)
        if value is None:
            return None
        if not isinstance(value, ir.Const):
            self.sink.error("BN0209", node.span, f"`{spec.name}` must be a constant")
            return None
        if spec.kind == "bool":
            if value.type != ir.BOOL_T:
                self.sink.error("BN0403", node.span, f"`{spec.name}` must be `true` or `false`")
                return None
            return bool(value.value)
        if spec.kind == "word" or value.type != ir.REAL_T:
            self.sink.error("BN0403", node.span, f"`{spec.name}` must be {spec.range_text()}")
            return None
        if not spec.accepts(value.value):
            self.sink.error("BN0402", node.span, f"`{spec.name}` must be {spec.range_text()}, not {number_text(value.value)}")
            return None
        return int(value.value) if spec.kind == "integer" else float(value.value)

    def _rule_settings(self, params: dict) -> None:
        """Settings of one rule used under another are errors (BN0601); under `ebn`, the
        shared settings left unset take Dorer's defaults, and γ, δ stay at most 1."""
        ebn = rules.RULES["ebn"]
        seen = getattr(self, "params_seen", {})
        self.params_accepted = getattr(self, "params_accepted", set())
        for name, setting in seen.items():
            if self.ebn and name in ebn.unused_settings:
                self.sink.error("BN0601", setting.name.span, f"`{name}` has no meaning under `rule = ebn`",
                                hint="remove it; ebn's settings are " + ", ".join(ebn.own_settings))
            elif not self.ebn and name in ebn.own_settings:
                self.sink.error("BN0601", setting.name.span, f"`{name}` is a setting of `rule = ebn` only",
                                hint="add `rule = ebn` to the params block, or remove the setting")
        if not self.ebn:
            return
        for name, value in ebn.defaults.items():
            if name not in seen:
                params[name] = value
        for name in ("gamma", "delta"):
            if name in self.params_accepted and params[name] > EBN_GAIN_LIMIT:
                self.sink.error("BN0402", seen[name].value.span,
                                f"under `rule = ebn`, `{name}` must be at most {number_text(EBN_GAIN_LIMIT)}, "
                                f"not {number_text(params[name])}",
                                hint="ebn's gains are fractions: Dorer's defaults are gamma = 0.8, delta = 0.7")
                params[name] = ebn.defaults[name]

    def _ebn_only(self, node, what: str) -> bool:
        """False, with a BN0601 at ``node``, when the network's rule is not `ebn`."""
        if self.ebn or self.rule_unknown:
            return True
        self.sink.error("BN0601", node.span, f"{what} belongs to `rule = ebn`",
                        hint="add `rule = ebn` to the params block")
        return False

    def _negation_needs_ebn(self, name: ast.Name, what: str) -> None:
        """BN0610 at ``name`` unless the rule is `ebn`: under mkc and maes89 a proposition
        is true or false and spreads through positive preconditions and goals only."""
        if self.ebn or self.rule_unknown:
            return
        self.sink.error("BN0610", name.span, f"{what} needs `rule = ebn`: `{self.rule}` links behaviors "
                        "through propositions as they are named, never negated",
                        hint=f"add `rule = ebn` to the params block, or declare a sensor for the negation "
                             f"(`sensor no_{name.id} = not {name.id}`) and name that")

    def _units(self, node: ast.Expr, what: str) -> int | None:
        """A constant positive integer of units (BN0602), or None after reporting it."""
        value = self.exprs.check(node, CONSTANT_KINDS)
        if value is None:
            return None
        if not isinstance(value, ir.Const) or value.type != ir.REAL_T or value.value != int(value.value) \
                or not 1 <= value.value <= MAX_UNITS:
            shown = number_text(value.value) if isinstance(value, ir.Const) and value.type == ir.REAL_T else "not"
            self.sink.error("BN0602", node.span, f"{what} must be a whole number of units from 1 to {MAX_UNITS:,}"
                            + (f", not {shown}" if shown != "not" else ""))
            return None
        return int(value.value)

    def _fraction(self, node: ast.Expr, what: str) -> float | None:
        """A constant in [0, 1] (BN0603), or None after reporting it."""
        value = self.exprs.check(node, CONSTANT_KINDS)
        if value is None:
            return None
        if not isinstance(value, ir.Const) or value.type != ir.REAL_T or not 0.0 <= value.value <= 1.0:
            shown = f", not {number_text(value.value)}" if isinstance(value, ir.Const) and value.type == ir.REAL_T else ""
            self.sink.error("BN0603", node.span, f"{what} must be a constant from 0 to 1{shown}")
            return None
        return float(value.value)

    def _resource(self, decl: ast.ResourceDecl) -> ir.Resource:
        self._ebn_only(decl.name, f"resource `{decl.name.id}`")
        units = self._units(decl.units, f"resource `{decl.name.id}`")
        self.resource_units.append(units)
        return ir.Resource(decl.name.id, units or 1)

    def _resource_index(self, name: ast.Name, what: str) -> int | None:
        """The resource ``name`` names (BN0605 when there is none at all, BN0604 when it
        names something else, BN0104 when nothing)."""
        symbol = self.symbols.get(name.id)
        if symbol is None and name.id in self.program.broken_names:
            return None
        if not self.resource_decls:
            self.sink.error("BN0605", name.span, f"{what} names `{name.id}`, but the network declares no resource",
                            hint=f"declare it with `resource {name.id} = 1`")
            return None
        symbol = self._symbol_of_kind(name, "resource", "BN0604", f"{what} names a resource",
                                      "resources", self.resource_decls)
        return None if symbol is None else symbol.index

    def _symbol_of_kind(self, name: ast.Name, kind: str, code: str, expected: str, candidates: str,
                        decls) -> Symbol | None:
        """The symbol ``name`` names when it is a ``kind``; else None after BN0104 (nothing
        by that name: the nearest of ``decls`` as a hint) or ``code`` (something else,
        ``expected`` saying what belongs there)."""
        symbol = self.symbols.get(name.id)
        if symbol is None:
            if name.id not in self.program.broken_names:
                self.sink.error("BN0104", name.span, f"unknown name `{name.id}`",
                                hint=self._suggest(name.id, candidates, lambda: (d.name.id for d in decls)))
            return None
        if symbol.kind != kind:
            self.sink.error(code, name.span, f"`{name.id}` is {KIND_WORDS[symbol.kind]}; {expected}",
                            secondary=symbol.decl.name.span, secondary_message=f"`{name.id}` declared here")
            return None
        return symbol

    def _sensor_type(self, decl: ast.SensorDecl) -> ir.ValueType:
        if decl.type_name is None or decl.type_name.id == "bool":
            return ir.BOOL_T
        if decl.type_name.id == "truth":
            return ir.REAL_T
        self.sink.error("BN0202", decl.type_name.span, f"unknown sensor type `{decl.type_name.id}`",
                        hint=did_you_mean(decl.type_name.id, SENSOR_TYPES) or "a sensor is `bool` or `truth`")
        return ir.BOOL_T

    # -- declarations that hold expressions --------------------------------------------
    def _output(self, decl: ast.OutputDecl, index: int) -> ir.Output:
        value_type = self.symbols[decl.name.id].type
        default = self.exprs.expect(decl.default, value_type, f"the default of `{decl.name.id}`", CONSTANT_KINDS)
        if default is not None and not isinstance(default, ir.Const):
            self.sink.error("BN0209", decl.default.span, "an output's default must be constant")
            default = None
        value = default.value if default is not None else (False if value_type == ir.BOOL_T else 0.0)
        resource = None
        if decl.resource is not None and self._ebn_only(decl.resource, "`output ... uses`"):
            resource = self._resource_index(decl.resource, f"output `{decl.name.id}`")
        return ir.Output(decl.name.id, value_type, value, resource)

    def _sensor(self, decl: ast.SensorDecl, index: int) -> ir.Sensor:
        truth = decl.type_name is not None and decl.type_name.id == "truth"
        if truth:
            self._ebn_only(decl.type_name, f"truth sensor `{decl.name.id}`")
        if decl.expr is None:
            if truth:
                self.sink.error("BN0606", decl.type_name.span,
                                f"truth sensor `{decl.name.id}` needs an expression: `sensor {decl.name.id} : truth = …`",
                                hint="a state proposition (a sensor without `=`) is true or false")
            return ir.Sensor(decl.name.id, None)
        deps = self.sensor_deps.setdefault(index, set())
        if truth:
            expr = self._truth(decl.expr, f"truth sensor `{decl.name.id}`", deps.add)
            return ir.Sensor(decl.name.id, expr if expr is not None else ir.Const(0.0, ir.REAL_T), truth=True)
        expr = self.exprs.expect(decl.expr, ir.BOOL_T, f"sensor `{decl.name.id}`", RUNTIME_KINDS, deps.add)
        return ir.Sensor(decl.name.id, expr if expr is not None else ir.Const(False, ir.BOOL_T))

    def _truth(self, node: ast.Expr, what: str, on_sensor=None):
        """A runtime real or bool scalar: a truth once clipped to [0, 1] (BN0201 otherwise)."""
        expr = self.exprs.check(node, RUNTIME_KINDS, on_sensor)
        if expr is not None and expr.type not in (ir.REAL_T, ir.BOOL_T):
            self.sink.error("BN0201", node.span, f"{what} must be real or bool, but this expression is {expr.type}")
            return None
        return expr

    def _goal(self, decl: ast.GoalDecl) -> ir.Goal:
        importance, relevance = 1.0, None
        if decl.importance is not None and self._ebn_only(decl.importance, "`importance`"):
            importance = self._fraction(decl.importance, f"the importance of goal `{decl.name.id}`")
            importance = 1.0 if importance is None else importance
        if decl.relevance is not None and self._ebn_only(decl.relevance, "`relevance`"):
            relevance = self._truth(decl.relevance, f"the relevance of goal `{decl.name.id}`")
        if decl.permanent and self.ebn:
            written = f"not {decl.name.id}" if decl.negated else decl.name.id
            self.sink.error("BN0601", decl.name.span, f"`permanent` goal `{written}` has no meaning under `rule = ebn`",
                            hint="an ebn goal pulls by its importance times its relevance, achieved or not")
        if decl.negated:
            self._negation_needs_ebn(decl.name, f"`goal not {decl.name.id}`")
        if decl.expr is None:
            return ir.Goal(negated_goal_name(decl.name.id) if decl.negated else decl.name.id, None,
                           self.symbols[decl.name.id].index, decl.permanent,
                           importance=importance, relevance=relevance, negated=decl.negated)
        expr = self.exprs.check(decl.expr, RUNTIME_KINDS)
        return ir.Goal(decl.name.id, expr if expr is not None else ir.Const(0.0, ir.REAL_T), None,
                       importance=importance, relevance=relevance)

    def _sensor_order(self) -> tuple[int, ...]:
        """Computed sensors, each after the sensors it reads; one BN0210 per circle."""
        reads = {i: sorted(d) for i, d in self.sensor_deps.items()}
        order = []
        for component in strongly_connected_components(sorted(reads), reads):
            if is_circle(component, reads):
                members = sorted(component)
                names = " → ".join(f"`{self.sensor_decls[i].name.id}`" for i in members + members[:1])
                self.sink.error("BN0210", self.sensor_decls[members[0]].name.span,
                                f"sensors are defined in a circle: {names}")
            order.extend(component)
        return tuple(order)

    def _resolve_list(self, clause: ast.Clause, behavior: str):
        """The sensors and goals a ``pre``/``add``/``del`` list names, each once, and the
        goals it reaches the other way (``goal not SENSOR``, which deleting the sensor
        achieves and adding it undoes); for ``pre``, the sensors written ``not NAME``."""
        sensors: list[int] = []
        goals: list[int] = []
        opposite: list[int] = []
        negated: list[int] = []
        seen: dict[str, ast.Name] = {}
        seen_negated: set[str] = set()
        for name, negation in zip(clause.names, clause.negated or [False] * len(clause.names)):
            if name.id in seen:
                self.sink.error("BN0307", name.span, f"`{name.id}` is listed twice in `{clause.kind}`",
                                secondary=seen[name.id].span, secondary_message="first listed here",
                                hint=f"a precondition is `{name.id}` or `not {name.id}`, not both"
                                if negation != (name.id in seen_negated) else None)
                continue
            seen[name.id] = name
            if negation:
                seen_negated.add(name.id)
            symbol = self.symbols.get(name.id)
            if symbol is None:
                if name.id not in self.program.broken_names:
                    def candidates(pre=clause.kind == "pre"):
                        names = [n for n, s in self.symbols.items() if s.kind == "sensor" or (not pre and s.kind == "goal")]
                        return names + (list(self.goal_names) if not pre else [])
                    key = "pre" if clause.kind == "pre" else "effects"
                    self.sink.error("BN0104", name.span, f"unknown name `{name.id}`",
                                    hint=self._suggest(name.id, key, candidates))
                continue
            if clause.kind == "pre" and symbol.kind != "sensor":
                self.sink.error("BN0301", name.span,
                                f"`{name.id}` is {KIND_WORDS[symbol.kind]}; a precondition must be a sensor",
                                secondary=symbol.decl.name.span, secondary_message=f"`{name.id}` declared here")
                continue
            if symbol.kind not in ("sensor", "goal"):
                self.sink.error("BN0302", name.span,
                                f"`{name.id}` is {KIND_WORDS[symbol.kind]}; `{clause.kind}` lists sensors and goals",
                                secondary=symbol.decl.name.span, secondary_message=f"`{name.id}` declared here")
                continue
            if symbol.kind == "sensor":
                sensors.append(symbol.index)
                if negation:
                    self._negation_needs_ebn(name, f"the precondition `not {name.id}`")
                    negated.append(symbol.index)
                if clause.kind != "pre" and symbol.index in self.negated_goals:
                    opposite.append(self.negated_goals[symbol.index])
            goal = self.goal_names.get(name.id)
            if goal is not None and clause.kind != "pre":
                goals.append(goal)
        return tuple(sensors), tuple(goals), seen, tuple(opposite), tuple(negated)

    def _behavior(self, decl: ast.BehaviorDecl) -> ir.Behavior:
        lists = {"pre": ((), (), {}, (), ()), "add": ((), (), {}, (), ()), "del": ((), (), {}, (), ())}
        actions: list[ir.Assign] = []
        effects: list[ir.Effect] = []
        uses: tuple[tuple[int, int], ...] = ()
        seen_clauses: dict[str, ast.Clause] = {}
        for clause in decl.clauses:
            if clause.kind in seen_clauses:
                self.sink.error("BN0305", clause.span, f"behavior `{decl.name.id}` has two `{clause.kind}` clauses",
                                secondary=seen_clauses[clause.kind].span, secondary_message="first one here",
                                hint="put every assignment in one `do` block" if clause.kind == "do"
                                else "list every name in one clause, separated by commas")
                continue
            seen_clauses[clause.kind] = clause
            if clause.kind == "do":
                actions = self._actions(clause)
            elif clause.kind == "uses":
                uses = self._uses(clause, decl.name.id)
            else:
                lists[clause.kind] = self._resolve_list(clause, decl.name.id)
                if clause.kind != "pre":
                    effects.extend(self._effects(clause))
        for name_id, name in lists["add"][2].items():
            if name_id in lists["del"][2]:
                self.sink.error("BN0308", lists["del"][2][name_id].span,
                                f"behavior `{decl.name.id}` both adds and deletes `{name_id}`",
                                secondary=name.span, secondary_message="added here")
        return ir.Behavior(
            name=decl.name.id,
            pre=lists["pre"][0],
            add_sensors=lists["add"][0],
            del_sensors=lists["del"][0],
            add_goals=lists["add"][1] + lists["del"][3],
            del_goals=lists["del"][1] + lists["add"][3],
            actions=tuple(actions),
            effects=tuple(effects),
            uses=uses,
            pre_negated=lists["pre"][4],
        )

    def _effects(self, clause: ast.Clause) -> list[ir.Effect]:
        """The entries of an add/del list with their probability and degree."""
        effects = []
        options = clause.options or (None,) * len(clause.names)
        for name, option in zip(clause.names, options):
            symbol = self.symbols.get(name.id)
            sensor = symbol.index if symbol is not None and symbol.kind == "sensor" else None
            goal = self.goal_names.get(name.id)
            if sensor is None and goal is None:
                continue                    # reported by _resolve_list
            prob, degree = 1.0, None
            if option is not None and option.prob is not None and self._ebn_only(option.prob, "`prob`"):
                prob = self._fraction(option.prob, f"the probability of `{name.id}`")
                prob = 1.0 if prob is None else prob
            if option is not None and option.degree is not None and self._ebn_only(option.degree, "`degree`"):
                degree = self._degree(option.degree)
            effects.append(ir.Effect(clause.kind == "add", sensor, goal, prob, degree))
        return effects

    def _degree(self, name: ast.Name) -> int | None:
        symbol = self._symbol_of_kind(name, "sensor", "BN0607", "`degree` names a sensor", "sensor names",
                                      self.sensor_decls)
        if symbol is None:
            return None
        self.exprs.read_sensors.add(symbol.index)
        return symbol.index

    def _uses(self, clause: ast.Clause, behavior: str) -> tuple[tuple[int, int], ...]:
        """(resource, units) per ``uses`` entry, ascending by resource."""
        if not clause.uses or not self._ebn_only(clause.uses[0].name, "`uses`"):
            return ()
        claimed: dict[int, int] = {}
        seen: dict[str, ast.Use] = {}
        for use in clause.uses:
            if use.name.id in seen:
                self.sink.error("BN0307", use.name.span, f"`{use.name.id}` is listed twice in `uses`",
                                secondary=seen[use.name.id].span, secondary_message="first listed here")
                continue
            seen[use.name.id] = use
            index = self._resource_index(use.name, f"`uses` of `{behavior}`")
            units = 1 if use.units is None else self._units(use.units, f"the units `{behavior}` uses of `{use.name.id}`")
            available = None if index is None else self.resource_units[index]
            if units is None or available is None:
                self.uses_reported.add(behavior)
                continue
            if units > available:
                self.sink.error("BN0608", use.span,
                                f"`{behavior}` uses {units} unit{'s' if units != 1 else ''} of `{use.name.id}`, "
                                f"which has {available}",
                                secondary=self.resource_decls[index].name.span, secondary_message="declared here",
                                hint="such a behavior could never run")
                self.uses_reported.add(behavior)
                continue
            claimed[index] = units
        return tuple(sorted(claimed.items()))

    def _output_writers(self, outputs: list[ir.Output], behaviors: list[ir.Behavior],
                        resources: list[ir.Resource]) -> None:
        """Under `ebn` several behaviors run at once, so two must never write one output
        in the same tick (BN0609).  The rule: an output written by more than one behavior
        is declared `uses R`, and each of its writers holds more than half of R's units,
        so no two of them ever hold R together."""
        if not self.ebn:
            return
        for index, output in enumerate(outputs):
            writers = [k for k, b in enumerate(behaviors) if any(a.output == index for a in b.actions)]
            # what the writers hold is unknown where an error was reported on it already
            if self.output_decls[index].resource is not None and output.resource is None:
                continue
            if output.resource is not None and self.resource_units[output.resource] is None:
                continue
            writers = [k for k in writers if self.behavior_decls[k].name.id not in self.uses_reported]
            if output.resource is None:
                if len(writers) > 1:
                    first, second = (self.behavior_decls[k] for k in writers[:2])
                    self.sink.error("BN0609", self._assignment_span(second, output.name),
                                    f"`{first.name.id}` and `{second.name.id}` both write output `{output.name}`, "
                                    "and under `rule = ebn` they may run at once",
                                    secondary=self._assignment_span(first, output.name),
                                    secondary_message="also written here",
                                    hint=f"declare `output {output.name} : … uses R` with a resource R both use")
                continue
            units = resources[output.resource].units
            for k in writers:
                held = dict(behaviors[k].uses).get(output.resource, 0)
                if 2 * held <= units:
                    decl = self.behavior_decls[k]
                    self.sink.error("BN0609", self._assignment_span(decl, output.name),
                                    f"`{decl.name.id}` writes output `{output.name}`, which uses "
                                    f"`{resources[output.resource].name}`, but holds {held} of its {units} units",
                                    hint=f"add `uses {resources[output.resource].name}"
                                         + (f" * {units // 2 + 1}" if units > 1 else "") + f"` to `{decl.name.id}`: "
                                         "a writer holds more than half of the output's resource")

    @staticmethod
    def _assignment_span(decl: ast.BehaviorDecl, output: str) -> Span:
        return next(a.target.span for c in decl.clauses for a in c.assignments if a.target.id == output)

    def _actions(self, clause: ast.Clause) -> list[ir.Assign]:
        actions = []
        assigned: dict[str, ast.Assignment] = {}
        for assignment in clause.assignments:
            target = assignment.target
            symbol = self.symbols.get(target.id)
            value_ok = True
            if symbol is None or symbol.kind != "output":
                if symbol is None and target.id in self.program.broken_names:
                    pass
                elif symbol is None:
                    outputs = lambda: (d.name.id for d in self.output_decls)  # noqa: E731
                    self.sink.error("BN0303", target.span, f"`{target.id}` is not an output",
                                    hint=self._suggest(target.id, "outputs", outputs)
                                    or "declare it with `output NAME : real = 0`")
                else:
                    self.sink.error("BN0303", target.span,
                                    f"`{target.id}` is {KIND_WORDS[symbol.kind]}; a `do` block assigns outputs only",
                                    secondary=symbol.decl.name.span, secondary_message=f"`{target.id}` declared here")
                self.exprs.check(assignment.value, RUNTIME_KINDS)
                continue
            if target.id in assigned:
                self.sink.error("BN0306", target.span, f"`{target.id}` is assigned twice in one `do` block",
                                secondary=assigned[target.id].span, secondary_message="first assigned here")
                value_ok = False
            assigned[target.id] = assignment
            value = self.exprs.check(assignment.value, RUNTIME_KINDS)
            if value is not None and value.type != symbol.type:
                self.sink.error("BN0304", assignment.value.span,
                                f"output `{target.id}` is {symbol.type}, but this value is {value.type}",
                                secondary=symbol.decl.span, secondary_message=f"`{target.id}` declared here")
                value = None
            if value is not None and value_ok:
                actions.append(ir.Assign(symbol.index, value))
        return actions

    def _init(self, blocks, state: str) -> tuple[int, ...]:
        counts = [0] * len(self.sensor_decls)
        for extra in blocks[1:]:
            self.sink.error("BN0405", extra.span, "a file has at most one `init` block",
                            secondary=blocks[0].span, secondary_message="first block here")
        seen: dict[str, ast.InitEntry] = {}
        for entry in (blocks[0].entries if blocks else ()):
            name = entry.name
            symbol = self.symbols.get(name.id)
            if symbol is None:
                if name.id not in self.program.broken_names:
                    states = lambda: (d.name.id for d in self.sensor_decls if d.expr is None)  # noqa: E731
                    self.sink.error("BN0104", name.span, f"unknown name `{name.id}`",
                                    hint=self._suggest(name.id, "states", states))
                continue
            if symbol.kind != "sensor" or self.sensor_decls[symbol.index].expr is not None:
                what = KIND_WORDS[symbol.kind] if symbol.kind != "sensor" else "a sensor computed from the inputs"
                self.sink.error("BN0501", name.span,
                                f"`{name.id}` is {what}; `init` lists state propositions (sensors without `=`)",
                                secondary=symbol.decl.name.span, secondary_message=f"`{name.id}` declared here")
                continue
            if name.id in seen:
                self.sink.error("BN0504", name.span, f"`{name.id}` is listed twice in `init`",
                                secondary=seen[name.id].span, secondary_message="first listed here",
                                hint=f"write `{name.id} * N` for a count")
                continue
            seen[name.id] = entry
            if not 1 <= entry.count <= MAX_COUNT:
                self.sink.error("BN0502", entry.span,
                                f"the count of `{name.id}` must be between 1 and {MAX_COUNT:,}")
                continue
            if entry.count > 1 and state == "strips":
                self.sink.error("BN0505", entry.span,
                                f"`{name.id}` has a count of {entry.count}, but under `state = strips` "
                                "a proposition is only true or false",
                                hint=f"write `{name.id}` alone, or use `state = counts`")
                continue
            counts[symbol.index] = entry.count
        return tuple(counts)

    # -- pass 4: warnings ------------------------------------------------------------------
    def _warnings(self, network: ir.Network) -> None:
        added_goals = {g for b in network.behaviors for g in b.add_goals}
        added_sensors = {s for b in network.behaviors for s in b.add_sensors}
        preconditions = {s for b in network.behaviors for s in b.pre}
        goal_targets = {g.sensor for g in network.goals if g.sensor is not None}
        for index, goal in enumerate(network.goals):
            if index not in added_goals:
                decl = self.goal_decls[index]
                if goal.negated:      # achieved by deleting its sensor
                    sensor = network.sensors[goal.sensor].name
                    self.sink.warning("BN1001", decl.name.span, f"no behavior achieves goal `not {sensor}`",
                                      hint=f"add `{sensor}` to the `del` list of the behavior that achieves it")
                    continue
                self.sink.warning("BN1001", decl.name.span, f"no behavior adds goal `{goal.name}`",
                                  hint=f"add `{goal.name}` to the `add` list of the behavior that achieves it")
        for decl, behavior in zip(self.behavior_decls, network.behaviors):
            if not behavior.add_sensors and not behavior.add_goals:
                self.sink.warning("BN1002", decl.name.span, f"behavior `{behavior.name}` adds nothing",
                                  hint="without an `add` list it receives no activation from goals or successors")
            for s in behavior.pre:
                if s in behavior.pre_negated:
                    continue
                sensor = network.sensors[s]
                if sensor.is_state and s not in added_sensors and network.init[s] == 0:
                    clause = next(c for c in decl.clauses if c.kind == "pre")
                    name = next(n for n in clause.names if n.id == sensor.name)
                    self.sink.warning("BN1004", name.span,
                                      f"precondition `{sensor.name}` of `{behavior.name}` can never become true: "
                                      "no behavior adds it and `init` does not set it")
                elif isinstance(sensor.expr, ir.Const) and sensor.expr.value is False:
                    clause = next(c for c in decl.clauses if c.kind == "pre")
                    name = next(n for n in clause.names if n.id == sensor.name)
                    self.sink.warning("BN1004", name.span,
                                      f"precondition `{sensor.name}` of `{behavior.name}` is always false")
        for index, decl in enumerate(self.sensor_decls):
            if index not in preconditions and index not in self.exprs.read_sensors and index not in goal_targets:
                self.sink.warning("BN1003", decl.name.span, f"nothing reads sensor `{decl.name.id}`",
                                  hint="use it as a precondition, in an expression, or as a goal")
        used = {r for b in network.behaviors for r, _ in b.uses}
        for index, decl in enumerate(self.resource_decls):
            if index not in used:
                self.sink.warning("BN1006", decl.name.span, f"no behavior uses resource `{decl.name.id}`",
                                  hint=f"add `uses {decl.name.id}` to the behaviors that need it, or remove it")
        for index, item in enumerate(network.inputs):
            if index not in self.exprs.read_inputs:
                decl = self.symbols[item.name].decl
                self.sink.warning("BN1005", decl.name.span, f"nothing reads input `{item.name}`")
