"""`bnc plan FILE [--state ...|--inputs ...] [--format text|dot|json] [-o FILE]`: one behavior search tree.

Builds the tree of one decision (Figure 2 of the paper) from the program's `init` state,
or a given proposition state (``--state``), or given inputs (``--inputs``, the world then
holding them fixed while the add and delete lists change the state propositions), or a
world's start (``--world khepera --seed N``), and shows every node with the activation
that put it in the tree, every leaf with its score, and the chosen path highlighted; with
``-o TREE.svg|png|pdf`` as a picture (`_plan_picture`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path
from typing import Any

from bndsl import ir
from bndsl.cli.errors import InputError, UsageError
from bndsl.cli.commands._arguments import add_layout_option, add_seed_option, output_file
from bndsl.cli.commands._load import ProgramInvalid, load_or_report
from bndsl.cli.commands._plan_picture import PICTURE_SUFFIXES, draw_tree
from bndsl.cli.commands._world import add_world_arguments, open_world, world_failed
from bndsl.cli.commands.run import add_plan_overrides, plan_settings, world_options
from bndsl.runtime.inputs import MAX_COUNT, parse_line, read_lines
from bndsl.runtime.interpreter import InputValueError, Interpreter
from bndsl.runtime.planner import Planner, SearchNode, SearchTree
from bndsl.runtime.trace_tree import plan_json


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("plan", help="build one behavior search tree and show it (Figure 2)")
    parser.add_argument("file", help="the .bn program")
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--state", metavar="PROPS",
                        help="true state propositions, e.g. 'hand_is_empty*2, operational' or a JSON object name->count")
    source.add_argument("--inputs", metavar="JSON",
                        help="input values as a JSON object, or @FILE holding one (first line of a .jsonl)")
    add_world_arguments(parser, required=False, group=source)
    add_seed_option(parser, "world seed with --world")
    add_layout_option(parser)
    parser.add_argument("--format", choices=("text", "dot", "json"), default="text",
                        help="text (an indented tree, default), dot (Graphviz) or json")
    parser.add_argument("-o", "--output", metavar="FILE", type=output_file,
                        help="write to FILE instead of stdout: a picture for .svg, .png or .pdf (drawn with "
                             "matplotlib), else the --format text (default: stdout)")
    add_plan_overrides(parser)
    parser.set_defaults(func=run, execute=None)


def run(args: argparse.Namespace) -> int:
    try:
        network = load_or_report(args.file)
    except ProgramInvalid:
        return 1
    from bndsl.runtime.worlds.symbolic import symbolic_model

    interpreter = Interpreter(network)
    if args.world is not None:
        world = open_world(args.file, args.world, network, world_options(args))
        try:
            world.reset(args.seed)
            model = world.forward_model()
        except Exception as exc:       # the world's own code: one line unless --debug
            from bndsl.runtime.worlds import WorldError

            if isinstance(exc, WorldError):
                raise InputError(f"{args.file}: {exc}") from None
            raise world_failed(RuntimeError(f"world `{args.world}` failed: {type(exc).__name__}: {exc}"),
                               args.debug) from exc
    else:
        counts = parse_state(network, args.state) if args.state is not None else tuple(network.init)
        inputs = parse_inputs(network, args.inputs) if args.inputs is not None else {}
        if network.inputs and args.inputs is None:
            names = ", ".join(i.name for i in network.inputs)
            raise UsageError(f"`{network.name}` reads inputs ({names}): give them with --inputs or use --world")
        try:
            interpreter.convert_inputs(inputs)
        except InputValueError as exc:
            raise InputError(f"--inputs: {exc}") from None
        model = symbolic_model(interpreter, counts, inputs)
    planner = Planner(interpreter, model, plan_settings(network, args))
    tree = planner.build(interpreter.initial_state())
    if args.output is not None and Path(args.output).suffix.lower() in PICTURE_SUFFIXES:
        _draw(args.output, network, planner, tree)
        return 0
    if args.format == "json":
        p = planner.plan_settings
        document = plan_json(network.name, tree, [b.name for b in network.behaviors], p,
                             planner.step if planner.interpreter.ebn is not None else None)
        text = json.dumps(document, indent=2) + "\n"
    elif args.format == "dot":
        text = tree_dot(network, planner, tree)
    else:
        text = tree_text(network, planner, tree)
    if args.output is None:
        print(text, end="")
        return 0
    try:
        Path(args.output).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write `{args.output}`: {exc.strerror or exc}") from None
    return 0


def _draw(path: str, network: ir.Network, planner: Planner, tree: SearchTree) -> None:
    """The tree as a picture (`_plan_picture.draw_tree`), labelled as the DOT view is."""
    def label(node: SearchNode) -> str:
        if node.behavior is None:
            return "root"
        text = f"B{node.depth}: {_step_name(network, planner, node)}\na={_number(node.activation)}"
        if node.stop is not None:
            text += f"\n[{node.stop}]"
            if node.score is not None:
                text += f"\nscore {_score_text(node.score)}"
        return text

    try:
        draw_tree(path, tree.root, _chosen(tree), label, _header(network, planner, tree))
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot draw to `{path}`: {exc}") from None


def parse_state(network: ir.Network, text: str) -> tuple[int, ...]:
    """Counts from ``name*2, other`` or a JSON object ``{"name": 2, "other": true}``."""
    names = {s.name: i for i, s in enumerate(network.sensors)}
    counts = [0] * len(network.sensors)
    text = text.strip()
    entries: list[tuple[str, Any]]
    if text.startswith(("[", '"')):
        raise UsageError("--state expects a JSON object of counts or `name*count, ...`")
    if text.startswith("{"):
        try:
            data = parse_line(text)
        except InputValueError as exc:
            raise UsageError(f"--state: {exc}") from None
        if not isinstance(data, dict):
            raise UsageError("--state JSON must be an object mapping proposition names to counts")
        entries = list(data.items())
    else:
        entries = []
        for part in text.replace(",", " ").split():
            name, _, times = part.partition("*")
            entries.append((name, times or "1"))
    for name, value in entries:
        if name not in names:
            raise UsageError(f"--state: no sensor `{name}` in `{network.name}`")
        if not network.sensors[names[name]].is_state:
            raise UsageError(f"--state: `{name}` is computed from the inputs; give --inputs instead")
        if isinstance(value, bool):
            count = int(value)
        else:
            try:
                count = int(value)
                if isinstance(value, float) and count != value:
                    raise ValueError(value)
            except (TypeError, ValueError, OverflowError):
                raise UsageError(f"--state: count of `{name}` must be a non-negative integer, got `{value}`") from None
        if not 0 <= count <= MAX_COUNT:
            raise UsageError(f"--state: count of `{name}` must be an integer from 0 to {MAX_COUNT}, "
                             f"got `{str(value)[:20]}`")
        counts[names[name]] = count
    return tuple(counts)


def parse_inputs(network: ir.Network, text: str) -> dict[str, Any]:
    """Input values from a JSON object (or ``@FILE`` whose first line is one)."""
    if text.startswith("@"):
        name = text[1:]
        try:
            with open(name, encoding="utf-8") as handle:
                _, text = next(read_lines(handle, name), (0, None))
        except OSError as exc:
            raise InputError(f"cannot read `{name}`: {exc.strerror}") from None
        except InputValueError as exc:
            raise InputError(f"--inputs: {exc}") from None
        if text is None:
            raise InputError(f"--inputs: `{name}` holds no line of inputs")
    try:
        data = parse_line(text.rstrip("\r\n"))
    except InputValueError as exc:
        hint = f" (to read the file `{text}`, write --inputs @{text})" if os.path.isfile(text) else ""
        raise InputError(f"--inputs: {exc}{hint}") from None
    if not isinstance(data, dict):
        raise InputError("--inputs must be a JSON object mapping input names to values")
    return data


# --- views -----------------------------------------------------------------------------


def _chosen(tree: SearchTree) -> set[int]:
    return {id(node) for node in tree.best.path()} | {id(tree.root)}


def _step_name(network: ir.Network, planner: Planner, node: SearchNode) -> str:
    """The behaviors of ``node``'s step: under rule ebn a concurrent set joined by ``+``
    (``go_straight + charge``), otherwise the one behavior; ``root`` at the root."""
    if node.behavior is None:
        return "root"
    return " + ".join(network.behaviors[b].name for b in planner.step(node))


def _number(value: float) -> str:
    return f"{value:.3f}".rstrip("0").rstrip(".") if math.isfinite(value) else str(value)


def _score_text(score: Any) -> str:
    if isinstance(score, tuple):
        achieved, path, activation = score
        return f"goals {achieved}, path {-path}, a {_number(activation)}"
    return _number(float(score))


def _header(network: ir.Network, planner: Planner, tree: SearchTree) -> str:
    p = planner.plan_settings
    if p.budget > 0:        # best first: the budget and the goals end the search, no depth or leaf score
        governs = f"best first, budget {p.budget} expansions, breadth {p.breadth}"
    else:
        governs = f"breadth {p.breadth}, depth {p.depth}, score {tree.score_mode}"
    return (f"{network.name}: {governs}; "
            f"{tree.nodes} nodes, {tree.expanded} expanded, {tree.leaves} leaves, "
            f"{tree.transposition_hits} transpositions, {tree.seconds * 1000:.2f} ms")


def tree_text(network: ir.Network, planner: Planner, tree: SearchTree) -> str:
    """The tree as indented lines; ``*`` marks the chosen path (py_trees style)."""
    chosen = _chosen(tree)
    lines = [_header(network, planner, tree)]
    goals = len(network.goals)

    def label(node: SearchNode) -> str:
        mark = "*" if id(node) in chosen else " "
        text = f"{mark} {_step_name(network, planner, node)}"
        if node.behavior is not None:
            text += f"  a={_number(node.activation)}"
        text += f"  goals {node.achieved}/{goals}"
        if node.stop is not None:
            text += f"  [{node.stop}]"
            if node.score is not None:
                text += f"  score {_score_text(node.score)}"
        return text

    def walk(node: SearchNode, prefix: str, last: bool, top: bool) -> None:
        branch = "" if top else ("└── " if last else "├── ")
        lines.append(prefix + branch + label(node))
        child_prefix = prefix if top else prefix + ("    " if last else "│   ")
        for i, child in enumerate(node.children):
            walk(child, child_prefix, i == len(node.children) - 1, False)

    walk(tree.root, "", True, True)
    sequence = [_step_name(network, planner, node) for node in tree.best.path()]
    lines.append("chosen: " + (" -> ".join(sequence) if sequence else "(nothing executable)"))
    return "\n".join(lines) + "\n"


def tree_dot(network: ir.Network, planner: Planner, tree: SearchTree) -> str:
    """Graphviz DOT: one box per node, labelled as Figure 2 (B_ij, the j-th node of level
    i, with its behavior and a_ij), the chosen path bold."""
    chosen = _chosen(tree)
    out = [f"digraph {json.dumps(network.name + '_plan')} {{",
           f"  label={json.dumps(_header(network, planner, tree))};",
           "  node [shape=box, fontname=Helvetica];"]
    numbers: dict[int, int] = {}
    per_level: dict[int, int] = {}

    def visit(node: SearchNode) -> None:
        numbers[id(node)] = len(numbers)
        per_level[node.depth] = j = per_level.get(node.depth, 0) + 1
        name = _step_name(network, planner, node)
        label = name if node.behavior is None else f"B{node.depth},{j}: {name}\\na={_number(node.activation)}"
        if node.stop is not None:
            label += f"\\n[{node.stop}]"
            if node.score is not None:
                label += f"\\nscore {_score_text(node.score)}"
        style = ', style="bold,filled", fillcolor="#ffe9a8"' if id(node) in chosen else ""
        out.append(f'  n{numbers[id(node)]} [label="{label}"{style}];')
        for child in node.children:
            visit(child)
            edge = " [penwidth=3]" if id(child) in chosen else ""
            out.append(f"  n{numbers[id(node)]} -> n{numbers[id(child)]}{edge};")

    visit(tree.root)
    out.append("}")
    return "\n".join(out) + "\n"
