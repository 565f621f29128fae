"""Graphviz DOT of the link graph, drawn like Figure 5 of Min, Kim & Cho.

Sensors sit in the top rank, behaviors in the middle, goals at the bottom.  Successor
and sensor links are dashed, predecessor and goal links solid, conflictors red with a
tee head, protected-goal links dotted.  Rendering to SVG/PNG shells out to Graphviz's
``dot`` when it is installed (imported lazily, as lark's ``tree.py`` does for pydot).
"""

from __future__ import annotations

import shutil
import subprocess

from bndsl import ir
from bndsl.linkgraph import build_links

_STYLE = {
    "predecessor": 'style=solid color="#1f4e79"',
    "successor": 'style=dashed color="#1f4e79"',
    "conflictor": 'style=solid color="#c00000" arrowhead=tee',
    "sensor": 'style=dashed color="#555555"',
    "goal": 'style=solid color="#2e7d32"',
    "protected_goal": 'style=dotted color="#c00000" arrowhead=tee',
}


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(network: ir.Network) -> str:
    lines = [
        f"digraph {_quote(network.name)} {{",
        "  rankdir=TB; newrank=true; nodesep=0.4; ranksep=0.9;",
        '  node [fontname="Helvetica" fontsize=11];',
        '  edge [fontname="Helvetica" fontsize=9];',
        f"  label={_quote(f'behavior network {network.name}')}; labelloc=t;",
    ]
    lines.append('  subgraph cluster_sensors { label="sensors"; style=dotted; rank=same;')
    for s in network.sensors:
        lines.append(f"    {_quote('s:' + s.name)} [label={_quote(s.name)} shape=ellipse];")
    lines.append("  }")
    lines.append('  subgraph cluster_behaviors { label="behaviors"; style=dotted; rank=same;')
    for b in network.behaviors:
        lines.append(f"    {_quote('b:' + b.name)} [label={_quote(b.name)} shape=box style=rounded];")
    lines.append("  }")
    lines.append('  subgraph cluster_goals { label="goals"; style=dotted; rank=same;')
    for g in network.goals:
        lines.append(f"    {_quote('g:' + g.name)} [label={_quote(g.name)} shape=doubleoctagon];")
    lines.append("  }")
    for link in build_links(network):
        if link.type == "sensor":
            source, target = "s:" + link.source, "b:" + link.target
        elif link.type in ("goal", "protected_goal"):
            source, target = "g:" + link.source, "b:" + link.target
        else:
            source, target = "b:" + link.source, "b:" + link.target
        label = "" if link.type in ("sensor", "goal", "protected_goal") else f" label={_quote(link.via)}"
        if link.type in ("goal", "protected_goal"):
            # drawn upwards so goals stay in the bottom rank
            lines.append(f"  {_quote(target)} -> {_quote(source)} [{_STYLE[link.type]} dir=back{label}];")
        else:
            lines.append(f"  {_quote(source)} -> {_quote(target)} [{_STYLE[link.type]}{label}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_dot(dot_source: str, fmt: str, path: str) -> None:
    """Render with Graphviz; raises `RuntimeError` with a readable reason when it cannot."""
    executable = shutil.which("dot")
    if executable is None:
        raise RuntimeError(
            f"cannot render {fmt.upper()}: Graphviz's `dot` is not installed "
            "(install it, e.g. `apt-get install graphviz`, or use --format dot and render elsewhere)")
    result = subprocess.run([executable, f"-T{fmt}", "-o", path], input=dot_source.encode(),
                            capture_output=True, check=False)
    if result.returncode != 0:
        raise RuntimeError(f"`dot` failed: {result.stderr.decode(errors='replace').strip()}")
