"""A scene drawn as SVG or PNG with matplotlib's Agg and SVG backends (no pyplot: no global state).

Readable by construction:

- a context's link to a kept node is straight unless the line would pass through an
  unrelated node; then it bends (a quadratic curve, the least bend that clears every other
  node is chosen);
- each weight label sits on its link near the node it weighs, at the first place along the
  link where it overlaps no node, no link-type label and no weight label already placed
  (text extents measured by the renderer);
- fills run from white (0) through the colour map to its darkest at the largest value
  drawn (at least 1), and the colour bar covers exactly that range; text on a dark fill is
  white.

SVG ids are salted with a constant and no dates are embedded, and every choice above is
made from the scene alone, so the same inputs give byte-identical files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from semnet_cli.core.ontology import INHIBITS
from semnet_cli.viz.layout import layout
from semnet_cli.viz.scene import Scene
from semnet_cli.viz.style import (
    INHIBIT_COLOR,
    activation_colormap,
    fill_color,
    plotting_module,
    text_color,
    wrap_label,
)

NODE_AREA = 1700  #: scatter marker area of a concept node, in points²
CONTEXT_AREA = 5600  #: and of a context node (wide enough for "A 0.8405 (104%)")
CONTEXT_COLOR = "#1f4e9a"
BENDS = (0.0, *(sign * k / 10 for k in range(1, 11) for sign in (1, -1)))  #: tried in this order
#: Where a weight label may sit, in inches from its node along the link (the nearest free one wins).
LABEL_SPOTS = (0.45, 0.5, 0.65, 0.8, 0.95, 1.1, 1.25, 1.4, 1.6, 1.8, 2.0, 2.3, 2.6)
LABEL_SHIFTS = (0.0, 0.12, -0.12, 0.24, -0.24)  #: inches across the link, tried at each spot
LABEL_PAD = 4.0  #: display pixels around a label's text that its box and margin take


def _curve(a: np.ndarray, b: np.ndarray, bend: float, points: int = 48) -> np.ndarray:
    """A quadratic curve from a to b whose control point lies ``bend`` × |ab| off the middle."""
    d = b - a
    control = (a + b) / 2 + bend * np.array([-d[1], d[0]])
    t = np.linspace(0.0, 1.0, points)[:, None]
    return np.asarray((1 - t) ** 2 * a + 2 * t * (1 - t) * control + t**2 * b)


def _clearance(curve: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> float:
    """How near the curve comes to the obstacles: the least distance to a centre less its
    radius (inches; negative inside one)."""
    if len(centres) == 0:
        return math.inf
    distances = np.linalg.norm(curve[:, None, :] - centres[None, :, :], axis=2) - radii[None, :]
    return float(np.min(distances))


def _overlap(box: Any, others: list[Any]) -> float:
    """Total area of ``box`` covered by ``others`` (display units²)."""
    total = 0.0
    for other in others:
        w = min(box.x1, other.x1) - max(box.x0, other.x0)
        h = min(box.y1, other.y1) - max(box.y0, other.y0)
        if w > 0 and h > 0:
            total += w * h
    return total


def _bar_head(ax: Any, path: np.ndarray, along: np.ndarray, at: float, to_data: Any, color: str) -> None:
    """A flat bar across ``path`` (inches, from a node outwards) at distance ``at`` from its
    start: the head of an inhibitory link, just outside the node it inhibits."""
    k = min(int(np.searchsorted(along, at)), len(path) - 2)
    direction = path[k + 1] - path[k]
    across = np.array([-direction[1], direction[0]]) / (np.linalg.norm(direction) or 1.0)
    ends = np.array([to_data(path[k] + 0.12 * across), to_data(path[k] - 0.12 * across)])
    ax.plot(ends[:, 0], ends[:, 1], color=color, lw=2.5, solid_capstyle="butt", zorder=3)


@dataclass
class Drawn:
    """A drawn scene, and what its readability rests on (module docstring)."""

    figure: Any  #: the matplotlib Figure
    vmax: float  #: the top of the colour scale (and of the colour bar)
    node_radius: float  #: inches
    clearances: list[float] = field(default_factory=list)  #: per context link, its gap to the nearest other node
    label_overlaps: list[float] = field(default_factory=list)  #: per weight label, the area it covers of others
    inhibitions: int = 0  #: inhibitory links drawn (``inhibits`` links and context inhibitors), red with a bar head


#: Settings of every figure, at drawing and at saving time (the SVG hash salt is read when saving).
RC: dict[str, Any] = {
    "svg.hashsalt": "semnet",
    "svg.fonttype": "path",
    "font.family": "DejaVu Sans",
    "path.simplify": False,
}


def draw_figure(scene: Scene, out: Path, suffix: str) -> None:
    """Draw the scene to ``out`` as SVG or PNG (``suffix``)."""
    plotting_module("matplotlib")  # the plot extra, or a one-line error saying how to install it
    import matplotlib

    with matplotlib.rc_context(RC):  # type: ignore[arg-type]
        fig = render_scene(scene).figure
        if suffix == ".svg":
            fig.savefig(out, format="svg", metadata={"Date": None, "Creator": "semnet"})
        else:
            fig.savefig(out, format="png", metadata={"Software": "semnet"})


def render_scene(scene: Scene) -> Drawn:
    """Lay out and draw the scene with matplotlib (no pyplot, so no global backend state is touched)."""
    plotting_module("matplotlib")  # the plot extra, or a one-line error saying how to install it
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.transforms import Bbox

    o = scene.ontology
    pos = layout(scene)
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()]
    width = max(6.0, (max(xs) - min(xs) + 2) * 0.95)
    height = max(3.5, (max(ys) - min(ys) + 2) * 1.15)
    values = list((scene.activation or {}).values()) + [c.ratio for c in scene.contexts if c.ratio is not None]
    vmax = max([1.0, *values])
    with matplotlib.rc_context(RC):  # type: ignore[arg-type]
        fig = Figure(figsize=(width, height), dpi=100)
        drawn = Drawn(fig, vmax, math.sqrt(NODE_AREA / math.pi) / 72)
        canvas = FigureCanvasAgg(fig)
        renderer = canvas.get_renderer()  # type: ignore[no-untyped-call]
        ax = fig.add_axes((0.01, 0.01, 0.98 if scene.activation is None else 0.92, 0.9))
        ax.set_axis_off()
        ax.set_xlim(min(xs) - 0.8, max(xs) + 0.8)
        ax.set_ylim(min(ys) - 0.8, max(ys) + 0.6)

        def inches(x: float, y: float) -> np.ndarray:
            pixels = np.asarray(ax.transData.transform((x, y)), dtype=float)
            at_inches: np.ndarray = pixels / float(fig.dpi)
            return at_inches

        def to_data(point: np.ndarray) -> tuple[float, float]:
            x, y = ax.transData.inverted().transform(point * fig.dpi)
            return float(x), float(y)

        node_radius = math.sqrt(NODE_AREA / math.pi) / 72  # inches
        context_half = math.sqrt(CONTEXT_AREA) / 2 / 72
        obstacles: list[Any] = []  # display-space boxes that labels must not cover
        for node in o.node_ids:
            c = inches(*pos[node]) * fig.dpi
            r = node_radius * fig.dpi
            obstacles.append(Bbox([[c[0] - r, c[1] - r], [c[0] + r, c[1] + r]]))
        for ctx in scene.contexts:
            c = inches(*pos[ctx.node_id]) * fig.dpi
            h = context_half * fig.dpi
            obstacles.append(Bbox([[c[0] - h, c[1] - h], [c[0] + h, c[1] + h]]))

        for link in o.links:
            (xa, ya), (xb, yb) = pos[link.a], pos[link.b]
            inhibits = link.type == INHIBITS
            drawn.inhibitions += inhibits
            ax.annotate(
                "",
                xy=(xb, yb),
                xytext=(xa, ya),
                arrowprops={
                    "arrowstyle": "-[" if inhibits else ("-|>" if link.directed else "-"),
                    "color": INHIBIT_COLOR if inhibits else "#888888",
                    "lw": 0.8 + 0.7 * min(4.0, link.weight),
                    "shrinkA": 14,
                    "shrinkB": 14,
                },
            )
            label = ax.text(
                (xa + xb) / 2,
                (ya + yb) / 2,
                link.type if link.weight == 1.0 else f"{link.type} ({link.weight:g})",
                fontsize=6,
                color=INHIBIT_COLOR if inhibits else "#777777",
                ha="center",
                va="center",
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
            )
            obstacles.append(label.get_window_extent(renderer).padded(LABEL_PAD))

        centres = {node: inches(*pos[node]) for node in o.node_ids}
        squares = {ctx.node_id: inches(*pos[ctx.node_id]) for ctx in scene.contexts}
        for ctx in scene.contexts:
            start = squares[ctx.node_id]
            links = [(n, w, False) for n, w in ctx.weights.items()] + [(n, v, True) for n, v in ctx.inhibitors.items()]
            for node, weight, inhibitory in links:  # an inhibitor: red, a flat bar at the node (docs/model.md §9)
                color = INHIBIT_COLOR if inhibitory else CONTEXT_COLOR
                end = centres[node]
                # what the link must keep clear of: every other node, and the other contexts' squares
                around = [(c, node_radius) for n, c in centres.items() if n != node]
                around += [(c, context_half * math.sqrt(2)) for n, c in squares.items() if n != ctx.node_id]
                others = np.array([c for c, _ in around]).reshape(-1, 2)
                radii = np.array([r for _, r in around])
                curves = [_curve(start, end, bend) for bend in BENDS]
                # the body of the link only: its ends are inside the context square and the node
                body = [c[len(c) // 8 : -len(c) // 8] for c in curves]
                gaps = [_clearance(c, others, radii) for c in body]
                clear = [k for k, gap in enumerate(gaps) if gap >= 0.15 * node_radius]
                if not clear:  # none clears every obstacle: the one that comes least close
                    clear = [max(range(len(body)), key=lambda k: gaps[k])]
                curve = curves[clear[0]]
                drawn.clearances.append(gaps[clear[0]])
                line = np.array([to_data(p) for p in curve])
                lw = 2.0 if inhibitory else 0.6 + 10 * weight
                ax.plot(line[:, 0], line[:, 1], color=color, lw=lw, ls="--", alpha=0.7, zorder=1)
                backwards = curve[::-1]  # from the node to the context
                from_node = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(backwards, axis=0), axis=1))])
                if inhibitory:
                    _bar_head(ax, backwards, from_node, 1.15 * node_radius, to_data, color)
                    drawn.inhibitions += 1
                best: tuple[float, Any] | None = None
                for spot, shift in ((spot, shift) for spot in LABEL_SPOTS for shift in LABEL_SHIFTS):
                    if spot > from_node[-1] - context_half:
                        break
                    k = min(int(np.searchsorted(from_node, spot)), len(backwards) - 2)
                    along = backwards[k + 1] - backwards[k]
                    across = np.array([-along[1], along[0]]) / (np.linalg.norm(along) or 1.0)
                    x, y = to_data(backwards[k] + shift * across)
                    tag = ax.text(
                        x,
                        y,
                        f"-{weight:.3f}" if inhibitory else f"{weight:.3f}",
                        fontsize=7,
                        color=color,
                        ha="center",
                        va="center",
                        zorder=4,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": color, "lw": 0.5},
                    )
                    box = tag.get_window_extent(renderer).padded(LABEL_PAD)
                    covered = _overlap(box, obstacles)
                    if best is None or covered < best[0]:
                        if best is not None:
                            best[1].remove()
                        best = (covered, tag)
                    else:
                        tag.remove()
                    if covered == 0.0:
                        break
                if best is not None:
                    drawn.label_overlaps.append(best[0])
                    obstacles.append(best[1].get_window_extent(renderer).padded(LABEL_PAD))

        for node in o.node_ids:
            x, y = pos[node]
            value = scene.activation.get(node, 0.0) if scene.activation is not None else None
            fill = fill_color(value, vmax)
            ax.scatter([x], [y], s=NODE_AREA, c=[fill], edgecolors="#333333", linewidths=1.0, zorder=2)
            text = wrap_label(o.label(node)) + (f"\n{value:.2f}" if value else "")
            ax.text(x, y, text, fontsize=7, ha="center", va="center", zorder=3, color=text_color(fill))
        for ctx in scene.contexts:
            x, y = pos[ctx.node_id]
            ratio = ctx.ratio
            fill = fill_color(ratio, vmax) if ratio is not None else "#dde8f5"
            triggered = ratio is not None and ratio >= ctx.threshold
            ax.scatter(
                [x],
                [y],
                s=CONTEXT_AREA,
                marker="s",
                c=[fill],
                edgecolors=CONTEXT_COLOR,
                linewidths=3.0 if triggered else 1.5,
                zorder=2,
            )
            text = f"{ctx.label}\nA_max {ctx.a_max:.4f}"
            if ctx.activation is not None and ratio is not None:
                text += f"\nA {ctx.activation:.4f} ({ratio:.0%})"
            ax.text(
                x, y, text, fontsize=7, ha="center", va="center", zorder=3, fontweight="bold", color=text_color(fill)
            )
        fig.suptitle(scene.title, fontsize=10)
        if scene.activation is not None:
            cax = fig.add_axes((0.94, 0.15, 0.015, 0.6))
            bar = fig.colorbar(ScalarMappable(norm=Normalize(0.0, vmax), cmap=activation_colormap()), cax=cax)
            bar.set_label("activation" + (" (a context: A_c / A_max)" if scene.contexts else ""), fontsize=8)
            bar.ax.tick_params(labelsize=7)
    return drawn
