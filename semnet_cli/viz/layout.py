"""Deterministic positions of the nodes of a scene.

When the is-a links form a forest (as in the paper's apartment) each tree is drawn
top-down with its root on top; otherwise networkx's spring layout with a fixed seed is
used. Context nodes go below the nodes they weigh.
"""

from __future__ import annotations

import math

import numpy as np

from semnet_cli.core.ontology import Ontology
from semnet_cli.viz.scene import IS_A, Scene
from semnet_cli.viz.style import plotting_module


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
    nx = plotting_module("networkx")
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
        kept = [pos[n] for n in [*ctx.weights, *ctx.inhibitors] if n in pos]
        x = float(np.mean([p[0] for p in kept])) if kept else float(i)
        pos[ctx.node_id] = (x + 1.5 * i, bottom - 1.4)
    return pos
