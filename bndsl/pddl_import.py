"""`bnc import`: a PDDL domain and problem written as a `.bn` behavior network.

A STRIPS operator is a competence module (preconditions, add list, delete list), so a
grounded task (`bndsl.grounding`) maps one to one: a state proposition per ground atom,
a bare `goal` per goal atom, a behavior per ground operator, `init` for the initial
state, `params { state = strips }` so that adds and deletes set and clear rather than
count, and a `plan` block for `bnc run --plan`.  The text goes through the formatter, so
the file is `bnc fmt`-clean, and through the checker before it is returned.
"""

from __future__ import annotations

import re
from pathlib import Path

from bndsl import parser
from bndsl.grounding import MAX_OPERATORS, Atom, Task, ground
from bndsl.pddl_reader import PddlError, parse_domain, parse_problem, read_file

KEYWORDS = frozenset(parser.KEYWORDS)

PLAN_SETTINGS = (("breadth", "16"), ("budget", "50000"))
"""The `plan` block written for every imported network."""


def _identifier(words: tuple[str, ...]) -> str:
    text = "_".join(re.sub(r"[^A-Za-z0-9_]", "_", w) for w in words if w) or "x"
    if text[0].isdigit():
        text = "_" + text
    return text + "_" if text in KEYWORDS else text


class _Names:
    """One .bn name per atom, complement and operator; clashes after spelling a PDDL name
    in .bn characters get a numbered suffix."""

    def __init__(self) -> None:
        self.used: set[str] = set()

    def take(self, words: tuple[str, ...]) -> str:
        base = _identifier(words)
        name, n = base, 2
        while name in self.used:
            name, n = f"{base}_{n}", n + 1
        self.used.add(name)
        return name


def write_network(task: Task, domain_file: str, problem_file: str) -> str:
    """The `.bn` text of ``task`` (before formatting)."""
    names = _Names()
    atom_name = {atom: names.take(atom) for atom in task.atoms}
    complement = {atom: names.take(("not", *atom)) for atom in task.complements}
    operator_names = [names.take((o.action, *o.arguments)) for o in task.operators]
    network = names.take((task.problem,)) if task.problem else "imported"
    lines = [
        f"# Imported by `bnc import` from {Path(domain_file).name} (domain `{task.domain}`) and",
        f"# {Path(problem_file).name} (problem `{task.problem}`): {len(task.atoms)} ground atoms, "
        f"{len(task.operators)} ground operators.",
    ]
    if task.complements:
        lines.append("# A `not_` proposition is true exactly while its atom is false (negative preconditions).")
    lines += [f"network {network}", "", "params { state = strips }", ""]
    lines += [f"sensor {atom_name[a]}" for a in task.atoms]
    lines += [f"sensor {complement[a]}" for a in task.complements]
    lines.append("")
    lines += [f"goal {atom_name[a]}" for a in task.goals]
    lines += [f"goal {complement[a]}" for a in task.negative_goals]
    true = [atom_name[a] for a in task.atoms if a in task.init]
    true += [complement[a] for a in task.complements if a not in task.init]
    lines += ["", "init { " + "  ".join(true) + " }", ""]
    for name, operator in zip(operator_names, task.operators):
        pre = [atom_name[a] for a in operator.pre] + [complement[a] for a in operator.negative]
        add = [atom_name[a] for a in operator.add]
        add += [complement[a] for a in operator.delete if a in complement]
        delete = [atom_name[a] for a in operator.delete]
        delete += [complement[a] for a in operator.add if a in complement]
        lines.append(f"behavior {name} {{")
        for keyword, items in (("pre", pre), ("add", add), ("del", delete)):
            if items:
                lines.append(f"    {keyword} {', '.join(dict.fromkeys(items))}")
        lines.append("}")
    lines += ["", "plan {"] + [f"    {k} = {v}" for k, v in PLAN_SETTINGS] + ["}", ""]
    return "\n".join(lines)


def import_pddl(domain_path: str | Path, problem_path: str | Path, max_operators: int = MAX_OPERATORS) -> str:
    """The formatted, checked `.bn` text for a PDDL domain and problem (raises `PddlError`)."""
    from bndsl.formatter import format_program
    from bndsl.frontend import check_source
    from bndsl.parser import parse

    domain_source, problem_source = read_file(domain_path), read_file(problem_path)
    domain = parse_domain(domain_source)
    problem = parse_problem(problem_source)
    if problem.domain_name is not None and str(problem.domain_name).lower() != str(domain.name).lower():
        raise problem_source.error(max(problem_source.find(r"\(\s*:domain\b"), 0),
                                   f"the problem is for domain `{problem.domain_name}`, not `{domain.name}`")
    task = ground(domain, problem, domain_source, problem_source, max_operators)
    text = write_network(task, str(domain_path), str(problem_path))
    program, diagnostics = parse(text, "<import>")
    if diagnostics:
        raise PddlError(str(problem_path), 1, 1, f"internal error: the written network does not parse: "
                                                 f"{diagnostics[0].message}")
    text = format_program(program, text)
    network, diagnostics = check_source(text, "<import>")
    errors = [d for d in diagnostics if d.is_error]
    if errors or network is None:
        raise PddlError(str(problem_path), 1, 1, f"internal error: the written network does not check: "
                                                 f"{errors[0].message if errors else 'no network'}")
    return text


__all__ = ["PddlError", "import_pddl", "write_network", "PLAN_SETTINGS"]
