"""Graphviz DOT of the link graph, drawn like Figure 5 of Min, Kim & Cho.

Sensors sit in the top rank, behaviors in the middle, goals at the bottom.  Successor
and sensor links are dashed, predecessor and goal links solid, conflictors red with a
tee head, protected-goal links dotted; under rule ebn its own kinds (`bndsl.linkgraph`), with
the resources beside the sensors and the literal on every link.  Wide layers wrap into rows as in
`bndsl.graph_layout`, and a legend cluster names the edge styles.  Rendering to SVG/PNG
shells out to Graphviz's ``dot`` when it is installed; without it `bndsl.graph_picture`
draws the same layers with matplotlib.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess

from bndsl import ir, rules
from bndsl.graph_layout import layered_layout
from bndsl.linkgraph import EBN_LINK_MEANINGS, build_links, graph_json

_STYLE = {
    "predecessor": 'style=solid color="#1f4e79"',
    "successor": 'style=dashed color="#1f4e79"',
    "conflictor": 'style=solid color="#c00000" arrowhead=tee',
    "sensor": 'style=dashed color="#555555"',
    "goal": 'style=solid color="#2e7d32"',
    "protected_goal": 'style=dotted color="#c00000" arrowhead=tee',
    "resource": 'style=dotted color="#7b5ea7" arrowhead=odot',
}


LEGEND = {
    "predecessor": "predecessor: needs what the target adds",
    "successor": "successor: adds what the target needs",
    "conflictor": "conflictor: target deletes its precondition",
    "sensor": "sensor: a precondition",
    "goal": "goal: the behavior adds it",
    "protected_goal": "protected goal: the behavior undoes it",
}


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(network: ir.Network) -> str:
    lines = [
        f"digraph {_quote(network.name)} {{",
        "  rankdir=TB; newrank=true; nodesep=0.4; ranksep=0.9; size=\"22,16\";",
        '  node [fontname="Helvetica" fontsize=11];',
        '  edge [fontname="Helvetica" fontsize=9];',
        f"  label={_quote(f'behavior network {network.name}')}; labelloc=t;",
    ]
    layout = layered_layout(graph_json(network))
    shapes = {"sensor": "shape=ellipse", "behavior": "shape=box style=rounded", "goal": "shape=doubleoctagon"}
    for kind, cluster in (("sensor", "sensors"), ("behavior", "behaviors"), ("goal", "goals")):
        rows: dict[int, list[str]] = {}
        for place in layout.places:
            if place.kind == kind:
                rows.setdefault(place.row, []).append(place.id)
        lines.append(f'  subgraph cluster_{cluster} {{ label="{cluster}"; style=dotted;')
        for row in rows.values():
            # a wide layer wraps into rows (`bndsl.graph_layout`), each its own rank
            lines.append("    { rank=same;")
            lines.extend(f"      {_quote(node)} [label={_quote(node[2:])} {shapes[kind]}];" for node in row)
            lines.append("    }")
        firsts = [row[0] for row in rows.values()]
        for upper, lower in zip(firsts, firsts[1:]):     # stacks the rows; not a link
            lines.append(f"    {_quote(upper)} -> {_quote(lower)} [style=invis];")
        lines.append("  }")
    ebn = rules.is_ebn(network.params.rule)
    if ebn and network.resources:
        lines.append('  subgraph cluster_resources { label="resources"; style=dotted;')
        lines.append("    { rank=same;")
        lines.extend(f"      {_quote('r:' + r.name)} [label={_quote(f'{r.name} ({r.units})')} shape=cylinder];"
                     for r in network.resources)
        lines.append("    }")
        lines.append("  }")
    for link in build_links(network):
        if link.type == "sensor":
            source, target = "s:" + link.source, "b:" + link.target
        elif link.type in ("goal", "protected_goal"):
            source, target = "g:" + link.source, "b:" + link.target
        elif link.type == "resource":
            source, target = "r:" + link.source, "b:" + link.target
        else:
            source, target = "b:" + link.source, "b:" + link.target
        if ebn:    # every ebn link is about a literal; a resource link's label is its units
            text = str(link.units) if link.type == "resource" else link.via
            label = "" if text == link.source and link.type != "resource" else f" label={_quote(text)}"
        else:
            label = "" if link.type in ("sensor", "goal", "protected_goal") else f" label={_quote(link.via)}"
        if link.type in ("goal", "protected_goal"):
            # drawn upwards so goals stay in the bottom rank
            lines.append(f"  {_quote(target)} -> {_quote(source)} [{_STYLE[link.type]} dir=back{label}];")
        else:
            lines.append(f"  {_quote(source)} -> {_quote(target)} [{_STYLE[link.type]}{label}];")
    lines.extend(_legend(EBN_LINK_MEANINGS if ebn else LEGEND))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _legend(legend: dict[str, str]) -> list[str]:
    """A cluster naming each edge style (the picture explains itself)."""
    lines = ['  subgraph cluster_legend { label="legend"; style=solid; fontsize=9;',
             '    node [shape=plaintext fontsize=9 label=""];']
    for number, (kind, meaning) in enumerate(legend.items()):
        lines.append(f'    "legend{number}a" -> "legend{number}b" [{_STYLE[kind]} label={_quote(meaning)}];')
    lines.append("  }")
    return lines


def graph_json_text(network: ir.Network) -> str:
    """Exactly what `bnc graph --format json` prints; a trace's header holds the same
    dictionary and the SHA-256 of these bytes (`network_digest`)."""
    return json.dumps(graph_json(network), indent=2) + "\n"


def network_digest(graph_text: str) -> str:
    """The hex SHA-256 of ``graph_text``'s UTF-8 bytes: ``bnc graph F --format json |
    sha256sum`` gives the same, so a trace names the very network it ran."""
    return hashlib.sha256(graph_text.encode("utf-8")).hexdigest()


def graphviz_available() -> bool:
    return shutil.which("dot") is not None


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
