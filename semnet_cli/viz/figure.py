"""A scene drawn as SVG or PNG with matplotlib's Agg and SVG backends (no pyplot: no global state).

SVG ids are salted with a constant and no dates are embedded, so the same inputs give
byte-identical files.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from semnet_cli.viz.layout import layout
from semnet_cli.viz.scene import Scene
from semnet_cli.viz.style import CMAP, fill_color, plotting_module, wrap_label


def draw_figure(scene: Scene, out: Path, suffix: str) -> None:
    """Draw the scene with matplotlib (no pyplot, so no global backend state is touched)."""
    plotting_module("matplotlib")  # the plot extra, or a one-line error saying how to install it
    import matplotlib
    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    o = scene.ontology
    pos = layout(scene)
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()]
    width = max(6.0, (max(xs) - min(xs) + 2) * 0.95)
    height = max(3.5, (max(ys) - min(ys) + 2) * 1.15)
    rc: dict[str, Any] = {
        "svg.hashsalt": "semnet",
        "svg.fonttype": "path",
        "font.family": "DejaVu Sans",
        "path.simplify": False,
    }
    with matplotlib.rc_context(rc):  # type: ignore[arg-type]
        fig = Figure(figsize=(width, height), dpi=100)
        FigureCanvasAgg(fig)
        ax = fig.add_axes((0.01, 0.01, 0.98 if scene.activation is None else 0.92, 0.9))
        ax.set_axis_off()
        ax.set_xlim(min(xs) - 0.8, max(xs) + 0.8)
        ax.set_ylim(min(ys) - 0.8, max(ys) + 0.6)
        for link in o.links:
            (xa, ya), (xb, yb) = pos[link.a], pos[link.b]
            ax.annotate(
                "",
                xy=(xb, yb),
                xytext=(xa, ya),
                arrowprops={
                    "arrowstyle": "-|>" if link.directed else "-",
                    "color": "#888888",
                    "lw": 0.8 + 0.7 * min(4.0, link.weight),
                    "shrinkA": 14,
                    "shrinkB": 14,
                },
            )
            ax.text(
                (xa + xb) / 2,
                (ya + yb) / 2,
                link.type if link.weight == 1.0 else f"{link.type} ({link.weight:g})",
                fontsize=6,
                color="#777777",
                ha="center",
                va="center",
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
            )
        for ctx in scene.contexts:
            cx, cy = pos[ctx.node_id]
            for node, weight in ctx.weights.items():
                nx_, ny_ = pos[node]
                ax.plot([cx, nx_], [cy, ny_], color="#1f4e9a", lw=0.6 + 10 * weight, ls="--", alpha=0.7, zorder=1)
                length = math.hypot(cx - nx_, cy - ny_) or 1.0
                lx, ly = nx_ + 0.45 * (cx - nx_) / length, ny_ + 0.45 * (cy - ny_) / length  # just outside the node
                ax.text(
                    lx,
                    ly,
                    f"{weight:.3f}",
                    fontsize=7,
                    color="#1f4e9a",
                    ha="center",
                    va="center",
                    zorder=4,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "#1f4e9a", "lw": 0.5},
                )
        for node in o.node_ids:
            x, y = pos[node]
            value = scene.activation.get(node, 0.0) if scene.activation is not None else None
            ax.scatter([x], [y], s=1700, c=[fill_color(value)], edgecolors="#333333", linewidths=1.0, zorder=2)
            text = wrap_label(o.label(node)) + (f"\n{value:.2f}" if value else "")
            ax.text(
                x,
                y,
                text,
                fontsize=7,
                ha="center",
                va="center",
                zorder=3,
                color="white" if (value or 0) > 0.55 else "black",
            )
        for ctx in scene.contexts:
            x, y = pos[ctx.node_id]
            ratio = ctx.ratio
            fill = fill_color(ratio) if ratio is not None else "#dde8f5"
            triggered = ratio is not None and ratio >= ctx.threshold
            ax.scatter(
                [x],
                [y],
                s=4200,
                marker="s",
                c=[fill],
                edgecolors="#1f4e9a",
                linewidths=3.0 if triggered else 1.5,
                zorder=2,
            )
            text = f"{ctx.label}\nA_max {ctx.a_max:.4f}"
            if ctx.activation is not None and ratio is not None:
                text += f"\nA {ctx.activation:.4f} ({ratio:.0%})"
            ax.text(x, y, text, fontsize=7, ha="center", va="center", zorder=3, fontweight="bold")
        fig.suptitle(scene.title, fontsize=10)
        if scene.activation is not None:
            cax = fig.add_axes((0.94, 0.15, 0.015, 0.6))
            bar = fig.colorbar(ScalarMappable(norm=Normalize(0.0, 1.0), cmap=colormaps[CMAP]), cax=cax)
            bar.set_label("activation", fontsize=8)
            bar.ax.tick_params(labelsize=7)
        if suffix == ".svg":
            fig.savefig(out, format="svg", metadata={"Date": None, "Creator": "semnet"})
        else:
            fig.savefig(out, format="png", metadata={"Software": "semnet"})
