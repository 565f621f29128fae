"""Grounding a parsed PDDL domain and problem into a STRIPS task of ground atoms and operators.

A state proposition per ground atom that can change, a behavior per ground operator
that can run: only the STRIPS fragment (typing, negative preconditions, equality) is
grounded, everything else is refused with the requirement it would need and its
position.  Three prunings keep the network small and free of dead parts:

- *static facts*: predicates no action changes are decided while grounding (their
  atoms hold exactly where `:init` says), and so are equalities;
- *reachability*: operators are grounded from the delete relaxation outward, so an
  operator whose positive preconditions can never hold together with what the
  initial state and earlier operators add is never emitted;
- *constant and irrelevant atoms*: an atom no remaining operator adds or deletes keeps
  its initial value and is decided like a static fact; an effect on an atom no
  precondition or goal reads is dropped, and an operator left without effects is
  dropped too (a plan using it stays valid without it).

A negative precondition `(not p)` becomes a precondition on a complement proposition
`not_p`, true exactly while `p` is false: operators that add `p` delete it and
operators that delete `p` add it.  PDDL applies deletes before adds, so an atom both
deleted and added by one operator ends true: it is kept in the add list only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

from bndsl.pddl_reader import EXIT_UNSUPPORTED, PddlError, SourceFile, action_offsets, declared_order

MAX_OPERATORS = 100_000
"""Ground operators beyond which grounding stops (a network for a behavior network
interpreter, not a grounder for large planning problems)."""

MAX_BINDINGS = 5_000_000
"""Partial parameter bindings tried before grounding stops, whatever the operator count."""

Atom = tuple[str, ...]
"""A ground atom: the predicate's name, then its arguments (all lower case)."""


@dataclass(frozen=True)
class Operator:
    """A ground operator: ``pre`` must hold, ``negative`` must not hold."""

    action: str
    arguments: tuple[str, ...]
    pre: tuple[Atom, ...]
    negative: tuple[Atom, ...]
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]


@dataclass
class Task:
    """A grounded STRIPS task.  ``complements`` are the atoms some negative
    precondition or goal reads (each gets a `not_` proposition)."""

    domain: str
    problem: str
    atoms: list[Atom]
    init: set[Atom]
    goals: list[Atom]
    negative_goals: list[Atom]
    operators: list[Operator]
    complements: list[Atom] = field(default_factory=list)


@dataclass(frozen=True)
class _Literal:
    kind: str                  # "pos", "neg", "eq", "neq"
    predicate: str
    terms: tuple[str, ...]     # variable names start with "?"; constants are lower case


@dataclass
class _Schema:
    name: str
    parameters: list[tuple[str, frozenset[str]]]
    pre: list[_Literal]
    add: list[tuple[str, tuple[str, ...]]]
    delete: list[tuple[str, tuple[str, ...]]]


# --- formulas of the supported fragment ----------------------------------------------

_CONSTRUCTS = {
    # class name in the pddl package: (PDDL keyword, requirement it needs)
    "Or": ("or", ":disjunctive-preconditions"),
    "Imply": ("imply", ":disjunctive-preconditions"),
    "OneOf": ("oneof", ":non-deterministic"),
    "ForallCondition": ("forall", ":universal-preconditions"),
    "ExistsCondition": ("exists", ":existential-preconditions"),
    "When": ("when", ":conditional-effects"),
    "Forall": ("forall", ":conditional-effects"),
    "DerivedPredicate": ("", ":derived-predicates"),
}


def _term(term) -> str:
    from pddl.logic.terms import Variable

    return ("?" + str(term.name) if isinstance(term, Variable) else str(term.name)).lower()


class _Formulas:
    """Flattens the package's formula objects into literals, refusing what is not STRIPS."""

    def __init__(self, source: SourceFile, start: int, end: int):
        self.source, self.start, self.end = source, start, end

    def refuse(self, formula) -> PddlError:
        kind = type(formula).__name__
        keyword, requirement = _CONSTRUCTS.get(kind, ("", ":numeric-fluents"))
        offset = self.source.find(r"\(\s*" + keyword + r"\b", self.start, self.end) if keyword else -1
        if offset < 0:
            offset = self.start
        what = f"`{keyword}`" if keyword else "this construct"
        return self.source.error(offset, f"{what} needs the PDDL requirement `{requirement}`, which bnc import "
                                         "does not support", EXIT_UNSUPPORTED)

    def condition(self, formula, negated: bool = False) -> list[_Literal]:
        from pddl.logic.base import And, Not
        from pddl.logic.predicates import EqualTo, Predicate

        if formula is None:
            return []
        if isinstance(formula, And) and not negated:
            return [literal for operand in formula.operands for literal in self.condition(operand)]
        if isinstance(formula, Not):
            return self.condition(formula.argument, not negated)
        if isinstance(formula, Predicate):
            return [_Literal("neg" if negated else "pos", str(formula.name).lower(),
                             tuple(_term(t) for t in formula.terms))]
        if isinstance(formula, EqualTo):
            return [_Literal("neq" if negated else "eq", "=", (_term(formula.left), _term(formula.right)))]
        if isinstance(formula, And):                     # not (and …) is a disjunction
            raise self.refuse(_Or())
        raise self.refuse(formula)

    def effect(self, formula) -> tuple[list, list]:
        from pddl.logic.base import And, Not
        from pddl.logic.predicates import Predicate

        add: list = []
        delete: list = []
        for part in (formula.operands if isinstance(formula, And) else (() if formula is None else (formula,))):
            if isinstance(part, Predicate):
                add.append((str(part.name).lower(), tuple(_term(t) for t in part.terms)))
            elif isinstance(part, Not) and isinstance(part.argument, Predicate):
                atom = part.argument
                delete.append((str(atom.name).lower(), tuple(_term(t) for t in atom.terms)))
            else:
                raise self.refuse(part)
        return add, delete


class _Or:
    """Stands for a negated conjunction, which is a disjunction."""


_CONSTRUCTS["_Or"] = ("not", ":disjunctive-preconditions")


# --- types and objects -------------------------------------------------------------------

def _objects(domain, problem, domain_source: SourceFile, problem_source: SourceFile) -> dict[str, list[str]]:
    """Objects of every type (an object belongs to its types and all their ancestors), in
    the order the files declare them: domain constants first, then problem objects."""
    parents = {str(k).lower(): (str(v).lower() if v is not None else "object") for k, v in domain.types.items()}
    constants = {str(c.name).lower(): c for c in domain.constants}
    objects = {str(o.name).lower(): o for o in problem.objects}
    order = [n for n in declared_order(domain_source, "constants") if n in constants]
    order += [n for n in declared_order(problem_source, "objects") if n in objects and n not in order]
    every = {**constants, **objects}
    order += sorted(n for n in every if n not in order)
    by_type: dict[str, list[str]] = {"object": []}
    for name in order:
        types = {str(t).lower() for t in every[name].type_tags} or {"object"}
        ancestors: set[str] = set()
        for kind in types:
            seen = 0
            while kind not in ancestors and seen < 1000:
                ancestors.add(kind)
                kind = parents.get(kind, "object")
                seen += 1
        ancestors.add("object")
        for kind in ancestors:
            by_type.setdefault(kind, []).append(name)
    return by_type


def _schemas(domain, source: SourceFile) -> list[_Schema]:
    offsets = action_offsets(source)
    starts = sorted(offsets.values()) + [len(source.text)]
    if domain.derived_predicates:
        offset = source.find(r"\(\s*:derived\b")
        raise source.error(max(offset, 0), "derived predicates need the PDDL requirement `:derived-predicates`, "
                                           "which bnc import does not support", EXIT_UNSUPPORTED)
    if domain.functions:
        offset = source.find(r"\(\s*:functions\b")
        raise source.error(max(offset, 0), "functions need the PDDL requirement `:numeric-fluents`, "
                                           "which bnc import does not support", EXIT_UNSUPPORTED)
    schemas = []
    for action in sorted(domain.actions, key=lambda a: (offsets.get(str(a.name).lower(), 0), str(a.name))):
        name = str(action.name).lower()
        start = offsets.get(name, 0)
        end = next((s for s in starts if s > start), len(source.text))
        formulas = _Formulas(source, start, end)
        parameters = [(_term(p), frozenset(str(t).lower() for t in p.type_tags) or frozenset({"object"}))
                      for p in action.parameters]
        add, delete = formulas.effect(action.effect)
        schemas.append(_Schema(name, parameters, formulas.condition(action.precondition), add, delete))
    return schemas


# --- grounding ---------------------------------------------------------------------------

def _bind(terms: Iterable[str], binding: dict[str, str]) -> tuple[str, ...]:
    return tuple(binding.get(t, t) for t in terms)


def _ground_schema(schema: _Schema, objects: dict[str, list[str]], static: set[str], init: set[Atom],
                   reached: set[Atom], budget: list[int], source: SourceFile) -> Iterable[dict[str, str]]:
    """Every binding of ``schema``'s parameters whose static and equality literals hold
    and whose positive fluent preconditions are all in ``reached`` (negative fluent
    preconditions are left to the search: relaxed, any fluent may be false)."""
    names = [p for p, _ in schema.parameters]
    position = {name: i for i, name in enumerate(names)}
    checks: list[list[_Literal]] = [[] for _ in names]
    always: list[_Literal] = []
    for literal in schema.pre:
        bound = [position[t] for t in literal.terms if t in position]
        (checks[max(bound)] if bound else always).append(literal)
    candidates = []
    for _, types in schema.parameters:
        merged: list[str] = []
        for kind in sorted(types):
            merged += [o for o in objects.get(kind, []) if o not in merged]
        candidates.append(merged)

    def holds(literal: _Literal, binding: dict[str, str]) -> bool:
        terms = _bind(literal.terms, binding)
        if literal.kind == "eq":
            return terms[0] == terms[1]
        if literal.kind == "neq":
            return terms[0] != terms[1]
        atom = (literal.predicate, *terms)
        if literal.predicate in static:
            return (atom in init) == (literal.kind == "pos")
        return literal.kind == "neg" or atom in reached

    if not all(holds(literal, {}) for literal in always):
        return
    binding: dict[str, str] = {}

    def extend(index: int):
        if index == len(names):
            yield dict(binding)
            return
        for value in candidates[index]:
            budget[0] -= 1
            if budget[0] < 0:
                raise source.error(0, f"grounding tries more than {MAX_BINDINGS:,} parameter bindings; "
                                      "bnc import is meant for small problems")
            binding[names[index]] = value
            if all(holds(literal, binding) for literal in checks[index]):
                yield from extend(index + 1)
        binding.pop(names[index], None)

    yield from extend(0)


def _operator(schema: _Schema, binding: dict[str, str], static: set[str]) -> Operator:
    pre = tuple(dict.fromkeys((l.predicate, *_bind(l.terms, binding)) for l in schema.pre
                              if l.kind == "pos" and l.predicate not in static))
    negative = tuple(dict.fromkeys((l.predicate, *_bind(l.terms, binding)) for l in schema.pre
                                   if l.kind == "neg" and l.predicate not in static))
    add = tuple(dict.fromkeys((p, *_bind(t, binding)) for p, t in schema.add))
    delete = tuple(a for a in dict.fromkeys((p, *_bind(t, binding)) for p, t in schema.delete) if a not in add)
    return Operator(schema.name, tuple(binding[p] for p, _ in schema.parameters), pre, negative, add, delete)


def _goal_literals(problem, source: SourceFile) -> list[_Literal]:
    offset = max(source.find(r"\(\s*:goal\b"), 0)
    literals = _Formulas(source, offset, len(source.text)).condition(problem.goal)
    for literal in literals:
        if any(t.startswith("?") for t in literal.terms):
            raise source.error(offset, "the goal has a free variable")
    return literals


def ground(domain, problem, domain_source: SourceFile, problem_source: SourceFile,
           max_operators: int = MAX_OPERATORS) -> Task:
    """The grounded, pruned task of ``domain`` and ``problem`` (see the module docstring)."""
    schemas = _schemas(domain, domain_source)
    objects = _objects(domain, problem, domain_source, problem_source)
    changed = {p for s in schemas for p, _ in s.add + s.delete}
    predicates = {str(p.name).lower() for p in domain.predicates}
    static = predicates - changed
    init: set[Atom] = set()
    for fact in problem.init:
        if not hasattr(fact, "terms"):
            raise problem_source.error(max(problem_source.find(r"\(\s*:init\b"), 0),
                                       f"`{fact}` in `:init` is not an atom (numeric fluents are not supported)",
                                       EXIT_UNSUPPORTED)
        init.add((str(fact.name).lower(), *(_term(t) for t in fact.terms)))
    goal_literals = _goal_literals(problem, problem_source)

    # Reachability: ground from the delete relaxation outward until nothing new is reached.
    reached = {atom for atom in init if atom[0] not in static}
    found: dict[tuple[str, tuple[str, ...]], Operator] = {}
    budget = [MAX_BINDINGS]
    while True:
        new_atoms: set[Atom] = set()
        for schema in schemas:
            for binding in _ground_schema(schema, objects, static, init, reached, budget, domain_source):
                key = (schema.name, tuple(binding[p] for p, _ in schema.parameters))
                if key in found:
                    continue
                operator = found[key] = _operator(schema, binding, static)
                if len(found) > max_operators:
                    raise problem_source.error(0, f"grounding exceeds {max_operators:,} operators; bnc import "
                                                  "is meant for problems a behavior network can hold")
                new_atoms.update(a for a in operator.add if a not in reached)
        if not new_atoms:
            break
        reached |= new_atoms
    order = {schema.name: i for i, schema in enumerate(schemas)}
    operators = sorted(found.values(), key=lambda o: (order[o.action], _object_key(o.arguments, objects)))
    return _prune(domain, problem, operators, init, static, goal_literals, objects, problem_source)


def _object_key(arguments: tuple[str, ...], objects: dict[str, list[str]]) -> tuple[int, ...]:
    index = {name: i for i, name in enumerate(objects["object"])}
    return tuple(index.get(a, len(index)) for a in arguments)


def _prune(domain, problem, operators: list[Operator], init: set[Atom], static: set[str],
           goal_literals: list[_Literal], objects, source: SourceFile) -> Task:
    goals: list[Atom] = []
    negative_goals: list[Atom] = []
    for literal in goal_literals:
        if literal.kind in ("eq", "neq"):
            if (literal.terms[0] == literal.terms[1]) != (literal.kind == "eq"):
                raise source.error(max(source.find(r"\(\s*:goal\b"), 0), "the goal can never hold (an equality is false)")
            continue
        atom = (literal.predicate, *literal.terms)
        if literal.predicate in static:
            if (atom in init) != (literal.kind == "pos"):
                raise source.error(max(source.find(r"\(\s*:goal\b"), 0),
                                   f"goal `{_show(atom, literal.kind)}` can never hold (its predicate is static)")
            continue
        (goals if literal.kind == "pos" else negative_goals).append(atom)
    goals, negative_goals = list(dict.fromkeys(goals)), list(dict.fromkeys(negative_goals))

    # Constant and irrelevant atoms, until nothing changes (dropping an operator can make
    # more atoms constant and fewer relevant).
    while True:
        touched = {a for o in operators for a in o.add + o.delete}
        kept: list[Operator] = []
        for o in operators:
            if any(a not in touched and a not in init for a in o.pre):
                continue                                  # needs a constant false atom
            if any(a not in touched and a in init for a in o.negative):
                continue                                  # needs a constant true atom false
            kept.append(Operator(o.action, o.arguments, tuple(a for a in o.pre if a in touched),
                                 tuple(a for a in o.negative if a in touched), o.add, o.delete))
        complements = {a for o in kept for a in o.negative} | set(negative_goals)
        relevant = set(goals) | complements | {a for o in kept for a in o.pre}
        pruned = []
        for o in kept:
            add = tuple(a for a in o.add if a in relevant)
            delete = tuple(a for a in o.delete if a in relevant)
            if not add and not any(a in complements for a in delete):
                continue                                  # makes nothing true that anything reads
            pruned.append(Operator(o.action, o.arguments, o.pre, o.negative, add, delete))
        if pruned == operators:
            break
        operators = pruned
    touched = {a for o in operators for a in o.add + o.delete}
    for atom in goals:
        if atom not in touched and atom not in init:
            raise source.error(max(source.find(r"\(\s*:goal\b"), 0), f"goal `{_show(atom, 'pos')}` can never hold: "
                                                                    "no reachable operator adds it")
    for atom in negative_goals:
        if atom not in touched and atom in init:
            raise source.error(max(source.find(r"\(\s*:goal\b"), 0), f"goal `{_show(atom, 'neg')}` can never hold: "
                                                                    "no reachable operator deletes it")
    goals = [a for a in goals if a in touched]
    negative_goals = [a for a in negative_goals if a in touched]
    if not goals and not negative_goals:
        raise source.error(max(source.find(r"\(\s*:goal\b"), 0), "the goal already holds in the initial state "
                                                                "and nothing can undo it: there is nothing to plan")
    complements = [a for a in dict.fromkeys([n for o in operators for n in o.negative] + negative_goals)]
    atoms = _atom_order(touched | set(goals) | set(negative_goals), objects)
    return Task(str(domain.name), str(problem.name), atoms, {a for a in init if a in touched},
                goals, negative_goals, operators, sorted(complements, key=atoms.index))


def _atom_order(atoms: set[Atom], objects) -> list[Atom]:
    """Atoms by predicate name, then by their arguments in the order the objects were declared."""
    names = sorted({a[0] for a in atoms})
    return sorted(atoms, key=lambda a: (names.index(a[0]), _object_key(a[1:], objects)))


def _show(atom: Atom, kind: str) -> str:
    text = "(" + " ".join(atom) + ")"
    return text if kind == "pos" else f"(not {text})"
