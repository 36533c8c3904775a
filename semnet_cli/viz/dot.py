"""A scene as Graphviz DOT text, written here (no Graphviz needed to produce it)."""

from __future__ import annotations

from semnet_cli.core.ontology import INHIBITS
from semnet_cli.viz.scene import Scene
from semnet_cli.viz.style import INHIBIT_COLOR, fill_color


def _dot_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


def to_dot(scene: Scene) -> str:
    """The scene as Graphviz DOT text (undirected graph; directed links carry an arrow)."""
    o = scene.ontology
    lines = [
        f'graph "{_dot_escape(o.name)}" {{',
        f'  graph [label="{_dot_escape(scene.title)}", labelloc=t, fontname="Helvetica", rankdir=BT];',
        '  node [shape=ellipse, style=filled, fillcolor="#ffffff", fontname="Helvetica"];',
        '  edge [fontname="Helvetica", fontsize=9, color="#777777"];',
    ]
    for node in o.node_ids:
        label = o.label(node)
        value = scene.activation.get(node, 0.0) if scene.activation is not None else None
        if value is not None:
            label += f"\\n{value:.3f}"
        lines.append(
            f'  "{_dot_escape(node)}" [label="{_dot_escape(label).replace(chr(92) * 2 + "n", chr(92) + "n")}", '
            f'fillcolor="{fill_color(value)}"];'
        )
    for link in o.links:
        attrs = [f'label="{_dot_escape(link.type)}"']
        if link.weight != 1.0:
            attrs.append(f"penwidth={max(0.5, min(5.0, link.weight)):.2f}")
            attrs[0] = f'label="{_dot_escape(link.type)} ({link.weight:g})"'
        if link.type == INHIBITS:  # subtracted (docs/model.md §9): red, a flat bar head
            attrs += ["dir=forward", "arrowhead=tee", f'color="{INHIBIT_COLOR}"', f'fontcolor="{INHIBIT_COLOR}"']
        elif link.directed:
            attrs.append("dir=forward")
        lines.append(f'  "{_dot_escape(link.a)}" -- "{_dot_escape(link.b)}" [{", ".join(attrs)}];')
    for ctx in scene.contexts:
        label = ctx.label + f"\\nA_max = {ctx.a_max:.4f}"
        if ctx.activation is not None and ctx.ratio is not None:
            label += f"\\nA = {ctx.activation:.4f} ({ctx.ratio:.0%})"
        fill = fill_color(ctx.ratio) if ctx.ratio is not None else "#dde8f5"
        lines.append(f'  "{_dot_escape(ctx.node_id)}" [label="{label}", shape=box, fillcolor="{fill}", penwidth=2];')
        for node, weight in ctx.weights.items():
            lines.append(
                f'  "{_dot_escape(ctx.node_id)}" -- "{_dot_escape(node)}" '
                f'[label="{weight:.4f}", style=dashed, color="#1f4e9a", penwidth={0.6 + 8 * weight:.2f}];'
            )
        for node, v in ctx.inhibitors.items():
            lines.append(
                f'  "{_dot_escape(ctx.node_id)}" -- "{_dot_escape(node)}" [label="-{v:.4f}", style=dashed, '
                f'color="{INHIBIT_COLOR}", fontcolor="{INHIBIT_COLOR}", dir=forward, arrowhead=tee, penwidth=2];'
            )
    lines.append("}")
    return "\n".join(lines) + "\n"
