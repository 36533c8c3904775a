"""``semnet show``: draw an ontology or a learned network, optionally with activation levels.

What is drawn: every concept node (its label), every typed link (its type next to it), and
for a network every learned context as a square node with one link to each kept node,
labelled with the node's weight w_x (equations 2-3). Given a session or perform log
(``--activation``), nodes are filled by their activation at the sample nearest to
``--at SECONDS`` from the log's start (white = 0, dark red = 1 or more; the value is printed
under the label) and each context shows A_c = sum w_x a_x (equation 6) and A_c / A_max. Without
``--at`` the sample with the highest context activation (a network) or the highest total
activation (an ontology) is shown, i.e. the most telling moment of the log.

Output by the file extension: ``.dot`` (Graphviz text, written by hand here, no Graphviz
needed), ``.svg`` and ``.png`` (laid out here, drawn with matplotlib's Agg/SVG backends).
The layout is deterministic: when the is-a links form a forest (as in the paper's
apartment) each tree is drawn top-down with its root on top; otherwise networkx's spring
layout with a fixed seed is used. SVG ids are salted with a constant and no dates are
embedded, so the same inputs give byte-identical files.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from semnet_cli.core.ontology import Ontology
from semnet_cli.core.parameters import ActivationParams
from semnet_cli.errors import SemnetError
from semnet_cli.io.atomic import write_atomic, write_text_atomic
from semnet_cli.io.bags import MCAP, detect_kind
from semnet_cli.io.mcap_log import ACTIVATION_TOPIC, read_messages, summarize
from semnet_cli.io.messages import NS_PER_S
from semnet_cli.io.topic_map import TopicMap
from semnet_cli.pipelines.inputs import open_input
from semnet_cli.pipelines.stream import RunStats, activation_stream

FORMATS = (".dot", ".svg", ".png")
MAX_DRAWN_NODES = 400  #: beyond this a picture is unreadable; DOT has no limit
IS_A = "is-a"
CMAP = "YlOrRd"


@dataclass
class ContextView:
    """A context as drawn: its weights, A_max, threshold and (with a log) A_c."""

    name: str
    weights: dict[str, float]
    a_max: float
    threshold: float
    activation: float | None = None

    @property
    def ratio(self) -> float | None:
        if self.activation is None or self.a_max <= 0:
            return None
        return self.activation / self.a_max

    @property
    def node_id(self) -> str:
        return f"context:{self.name}"

    @property
    def label(self) -> str:
        return " ".join(w.capitalize() for w in self.name.replace("-", "_").split("_"))


@dataclass
class Scene:
    """Everything to draw, independent of the output format."""

    title: str
    ontology: Ontology
    contexts: list[ContextView] = field(default_factory=list)
    activation: dict[str, float] | None = None
    at_s: float | None = None
    sample: int | None = None


@dataclass
class ShowResult:
    """What ``render`` wrote."""

    out_path: str
    format: str
    nodes: int
    links: int
    contexts: int
    at_s: float | None
    sample: int | None


# ------------------------------------------------------------------------------ inputs
def _load(path_in: str | Path) -> tuple[Ontology, list[ContextView], ActivationParams]:
    from semnet_cli.core.network_file import is_network_file, load_network
    from semnet_cli.core.ontology import load_ontology

    if is_network_file(path_in):
        network = load_network(path_in)
        views = [ContextView(name, dict(c.weights), c.a_max, c.threshold) for name, c in network.contexts.items()]
        return network.ontology, views, network.params
    ontology = load_ontology(path_in)
    return ontology, [], ontology.params()


def _is_session_log(log: str | Path) -> bool:
    """Whether ``log`` is a semnet log with recorded activation (else: a raw log or bag)."""
    if detect_kind(log) != MCAP:
        return False
    return any(t.topic == ACTIVATION_TOPIC for t in summarize(log).topics)


def _activation_samples(
    log: str | Path, ontology: Ontology, params: ActivationParams | None, topic_map: TopicMap | None
) -> tuple[int, Iterator[tuple[int, int, Any, Any]]]:
    """The log's start and its activation samples (t_ns, sample, nodes, values): recorded in a
    session or perform log, or derived from a raw log or bag (docs/model.md §8) with ``params``."""
    if params is None or _is_session_log(log):

        def recorded() -> Iterator[tuple[int, int, Any, Any]]:
            for message in read_messages(log, [ACTIVATION_TOPIC]):
                msg = message.msg
                yield message.t_ns, int(msg.get("sample", 0)), msg.get("nodes"), msg.get("values")

        return summarize(log).start_ns, recorded()
    run = open_input(str(log), topic_map)
    ids = ontology.node_ids

    def derived() -> Iterator[tuple[int, int, Any, Any]]:
        for item in activation_stream(ontology, params, [run], RunStats()):
            a = item.activation
            yield item.sample.t_ns, item.sample.index, [ids[i] for i in a.index.tolist()], a.values.tolist()

    return -1, derived()


def read_activation(
    log: str | Path,
    ontology: Ontology,
    contexts: list[ContextView],
    at_s: float | None,
    params: ActivationParams | None = None,
    topic_map: TopicMap | None = None,
) -> tuple[dict[str, float], float, int]:
    """The activation sample of ``log`` nearest to ``at_s`` seconds from the log's start.

    Returns (node -> activation, the sample's time from the start, its sample number). With
    ``at_s`` None, the sample where the first context (or, without contexts, the total
    activation) peaks. Streams the log: memory stays bounded. With ``params``, a raw log or
    bag is read too: its activation is derived as ``record-history`` would record it.
    """
    start_ns, samples = _activation_samples(log, ontology, params, topic_map)
    known = ontology.index
    weights = contexts[0].weights if contexts else None
    best: tuple[float, int, int, dict[str, float]] | None = None  # (score, t_ns, sample, values)
    found = False
    for t_ns, sample_no, nodes, values in samples:
        if start_ns < 0:
            start_ns = t_ns
        found = True
        if not isinstance(nodes, list) or not isinstance(values, list) or len(nodes) != len(values):
            raise SemnetError(
                f"{ACTIVATION_TOPIC} at {(t_ns - start_ns) / NS_PER_S:.3f} s: "
                "'nodes' and 'values' must be lists of equal length",
                log,
            )
        unknown = [n for n in nodes if n not in known]
        if unknown:
            raise SemnetError(
                f"activation of node {unknown[0]!r}, which the ontology {ontology.name!r} does not have: "
                "was the log recorded with another ontology?",
                log,
            )
        t_s = (t_ns - start_ns) / NS_PER_S
        if at_s is not None:
            score = -abs(t_s - at_s)
        elif weights is not None:
            score = sum(weights.get(n, 0.0) * float(v) for n, v in zip(nodes, values))
        else:
            score = float(sum(float(v) for v in values))
        if best is None or score > best[0]:
            best = (score, t_ns, sample_no, {n: float(v) for n, v in zip(nodes, values)})
    if not found or best is None:
        raise SemnetError(
            f"no {ACTIVATION_TOPIC} messages: give a session log (record-history, record-demo) "
            "or a log written by perform --out",
            log,
        )
    return best[3], (best[1] - start_ns) / NS_PER_S, best[2]


def build_scene(
    path_in: str | Path,
    activation_log: str | Path | None = None,
    at_s: float | None = None,
    topic_map: TopicMap | None = None,
) -> Scene:
    """Load what ``render`` draws: the ontology, its contexts, and optionally one activation sample."""
    if at_s is not None and activation_log is None:
        raise SemnetError("--at needs --activation LOG.mcap (the log whose activation to show)")
    if at_s is not None and (not math.isfinite(at_s) or at_s < 0):
        raise SemnetError(f"--at must be a time in seconds from the log's start, got {at_s}")
    ontology, contexts, params = _load(path_in)
    title = f"{'network' if contexts else 'ontology'} {ontology.name!r}"
    scene = Scene(title, ontology, contexts)
    if activation_log is not None:
        values, t_s, sample = read_activation(activation_log, ontology, contexts, at_s, params, topic_map)
        scene.activation, scene.at_s, scene.sample = values, t_s, sample
        for ctx in contexts:
            ctx.activation = sum(w * values.get(n, 0.0) for n, w in ctx.weights.items())
        scene.title += f" — activation at t = {t_s:.1f} s of {Path(activation_log).name} (sample {sample})"
    return scene


# ------------------------------------------------------------------------------ layout
def _forest_layout(ontology: Ontology) -> dict[str, tuple[float, float]] | None:
    """Top-down tree layout of the is-a forest (roots on top), or None if it is no forest."""
    parent: dict[str, str] = {}
    for link in ontology.links:
        if link.type != IS_A:
            continue
        if link.a in parent and parent[link.a] != link.b:
            return None  # two parents: not a forest
        parent[link.a] = link.b
    children: dict[str, list[str]] = {n: [] for n in ontology.node_ids}
    for child in ontology.node_ids:  # file order keeps siblings in a stable order
        if child in parent:
            children[parent[child]].append(child)
    seen: set[str] = set()
    for node in ontology.node_ids:  # an is-a cycle has no root
        chain = {node}
        cursor = node
        while cursor in parent:
            cursor = parent[cursor]
            if cursor in chain:
                return None
            chain.add(cursor)
    pos: dict[str, tuple[float, float]] = {}
    cursor_x = 0.0

    def place(node: str, depth: int) -> float:
        nonlocal cursor_x
        seen.add(node)
        kids = children[node]
        if not kids:
            x = cursor_x
            cursor_x += 1.0
        else:
            xs = [place(k, depth + 1) for k in kids]
            x = (xs[0] + xs[-1]) / 2.0
        pos[node] = (x, -float(depth))
        return x

    roots = [n for n in ontology.node_ids if n not in parent]
    for root in roots:
        place(root, 0)
        cursor_x += 0.6  # gap between trees
    return pos


def layout(scene: Scene) -> dict[str, tuple[float, float]]:
    """Positions of every node and context node (deterministic)."""
    import networkx as nx

    ontology = scene.ontology
    pos = _forest_layout(ontology)
    if pos is None:
        graph = nx.Graph()
        graph.add_nodes_from(ontology.node_ids)
        graph.add_edges_from((link.a, link.b) for link in ontology.links)
        raw = nx.spring_layout(graph, seed=7, k=1.5 / math.sqrt(max(1, len(ontology.node_ids))))
        scale = math.sqrt(len(ontology.node_ids))
        pos = {n: (float(p[0]) * scale * 2, float(p[1]) * scale * 2) for n, p in raw.items()}
    bottom = min((y for _, y in pos.values()), default=0.0)
    for i, ctx in enumerate(scene.contexts):
        kept = [pos[n] for n in ctx.weights if n in pos]
        x = float(np.mean([p[0] for p in kept])) if kept else float(i)
        pos[ctx.node_id] = (x + 1.5 * i, bottom - 1.4)
    return pos


# ------------------------------------------------------------------------------ output
def _color(value: float | None) -> str:
    """Fill colour of an activation (white at 0, the colormap's top at 1 or more)."""
    if value is None or value <= 0:
        return "#ffffff"
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    return to_hex(colormaps[CMAP](0.12 + 0.88 * min(1.0, value)))


def _wrap(label: str, width: int = 9) -> str:
    """Break a multi-word label into lines of about ``width`` characters (to fit in a node)."""
    lines: list[str] = []
    for word in label.split():
        if lines and len(lines[-1]) + 1 + len(word) <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return "\n".join(lines) or label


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
        escaped = _dot_escape(label).replace(chr(92) * 2 + "n", chr(92) + "n")
        lines.append(f'  "{_dot_escape(node)}" [label="{escaped}", fillcolor="{_color(value)}"];')
    for link in o.links:
        attrs = [f'label="{_dot_escape(link.type)}"']
        if link.weight != 1.0:
            attrs.append(f"penwidth={max(0.5, min(5.0, link.weight)):.2f}")
            attrs[0] = f'label="{_dot_escape(link.type)} ({link.weight:g})"'
        if link.directed:
            attrs.append("dir=forward")
        lines.append(f'  "{_dot_escape(link.a)}" -- "{_dot_escape(link.b)}" [{", ".join(attrs)}];')
    for ctx in scene.contexts:
        label = ctx.label + f"\\nA_max = {ctx.a_max:.4f}"
        if ctx.activation is not None and ctx.ratio is not None:
            label += f"\\nA = {ctx.activation:.4f} ({ctx.ratio:.0%})"
        fill = _color(ctx.ratio) if ctx.ratio is not None else "#dde8f5"
        lines.append(f'  "{_dot_escape(ctx.node_id)}" [label="{label}", shape=box, fillcolor="{fill}", penwidth=2];')
        for node, weight in ctx.weights.items():
            lines.append(
                f'  "{_dot_escape(ctx.node_id)}" -- "{_dot_escape(node)}" '
                f'[label="{weight:.4f}", style=dashed, color="#1f4e9a", penwidth={0.6 + 8 * weight:.2f}];'
            )
    lines.append("}")
    return "\n".join(lines) + "\n"


def _draw(scene: Scene, out: Path, suffix: str) -> None:
    """Draw the scene with matplotlib (no pyplot, so no global backend state is touched)."""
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
    rc = {"svg.hashsalt": "semnet", "svg.fonttype": "path", "font.family": "DejaVu Sans", "path.simplify": False}
    with matplotlib.rc_context(rc):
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
            ax.scatter([x], [y], s=1700, c=[_color(value)], edgecolors="#333333", linewidths=1.0, zorder=2)
            text = _wrap(o.label(node)) + (f"\n{value:.2f}" if value else "")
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
            fill = _color(ratio) if ratio is not None else "#dde8f5"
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


def render(
    path_in: str | Path,
    out_path: str | Path,
    activation_log: str | Path | None = None,
    at_s: float | None = None,
    topic_map: TopicMap | None = None,
) -> ShowResult:
    """Draw an ontology or network file to ``out_path`` (.dot, .svg or .png); see the module doc."""
    out = Path(out_path)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise SemnetError(f"--out must end in {', '.join(FORMATS)} (the format is taken from the extension)", out)
    scene = build_scene(path_in, activation_log, at_s, topic_map)
    if suffix == ".dot":
        text = to_dot(scene)
        write_text_atomic(out, text)
    else:
        if scene.ontology.size > MAX_DRAWN_NODES:
            raise SemnetError(
                f"{scene.ontology.size} nodes are too many to draw legibly (at most {MAX_DRAWN_NODES}); "
                "write .dot and use a graph viewer",
                path_in,
            )
        write_atomic(out, lambda p: _draw(scene, p, suffix), keep_suffix=True)
    return ShowResult(
        str(out),
        suffix[1:],
        scene.ontology.size,
        len(scene.ontology.links),
        len(scene.contexts),
        scene.at_s,
        scene.sample,
    )
