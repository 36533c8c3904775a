"""The ontology and tag database as a model (docs/model.md §3), and its link graph.

An ontology is a set of concept nodes and typed, weighted links between them, plus a tag
database saying which nodes one read of an RFID tag activates. The graph is kept as
compressed sparse rows of "passing" edges (what each node passes activation along, with
the share w_uv / W_u of docs/model.md §4 precomputed), so the activation engine never
touches Python objects per link. Reading and validating an ontology file is
:mod:`semnet_cli.core.ontology_file`'s job: everything here is already valid.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, overload

import numpy as np

from semnet_cli.core.parameters import ActivationOverrides, ActivationParams

FORMAT_VERSION = 1
#: The newest ontology format read: 2 adds ``inhibits`` links (docs/model.md §9). An
#: ontology without one is written as version 1, as before (so its digest is unchanged).
ONTOLOGY_VERSION = 2
#: The link type whose spread is subtracted (docs/model.md §9): never a passing link.
INHIBITS = "inhibits"
DEFAULT_LINK_TYPE = "related-to"


@dataclass(frozen=True, slots=True)
class Link:
    """A link between two concept nodes; undirected unless ``directed`` (then a -> b)."""

    a: str
    b: str
    type: str = DEFAULT_LINK_TYPE
    weight: float = 1.0
    directed: bool = False

    def to_yaml(self) -> list[Any] | dict[str, Any]:
        """Short form ``[a, b, type]`` when weight and direction are the defaults."""
        if self.weight == 1.0 and not self.directed:
            return [self.a, self.b, self.type]
        out: dict[str, Any] = {"a": self.a, "b": self.b, "type": self.type, "weight": self.weight}
        if self.directed:
            out["directed"] = True
        return out


class LinkTable(Sequence[Link]):
    """The links of a large ontology held as columns (end names, end positions, types),
    all of the short form ``[a, b, type]`` (weight 1, undirected): what loading checked in
    a few array operations (:func:`semnet_cli.core.ontology_file.bulk_links`). It reads as a sequence of :class:`Link`;
    the graph and the digest read its columns directly (docs/performance.md)."""

    def __init__(self, a: list[str], b: list[str], types: list[str], ia: np.ndarray, ib: np.ndarray) -> None:
        self.a, self.b, self.types, self.ia, self.ib = a, b, types, ia, ib

    def __len__(self) -> int:
        return len(self.a)

    @overload
    def __getitem__(self, i: int) -> Link: ...

    @overload
    def __getitem__(self, i: slice) -> list[Link]: ...

    def __getitem__(self, i: int | slice) -> Link | list[Link]:
        if isinstance(i, slice):
            return [Link(a, b, t) for a, b, t in zip(self.a[i], self.b[i], self.types[i])]
        return Link(self.a[i], self.b[i], self.types[i])

    def __iter__(self) -> Iterator[Link]:
        return (Link(a, b, t) for a, b, t in zip(self.a, self.b, self.types))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Sequence) and len(other) == len(self) and all(x == y for x, y in zip(self, other))

    __hash__ = None  # type: ignore[assignment]


@dataclass
class Ontology:
    """A validated ontology. Node order is the file's order; arrays index nodes by position."""

    name: str
    node_ids: list[str]
    labels: list[str]
    node_energy: dict[str, int]
    defaults: dict[str, Any]
    links: Sequence[Link]
    tags: dict[str, tuple[str, ...]]
    source: str = "<memory>"
    descriptions: dict[str, str] = field(default_factory=dict)
    files: tuple[str, ...] = ()  #: the files it was read from (its own, a --tags file): no output may overwrite them

    def __repr__(self) -> str:
        """Its name, source and size (the generated repr would list every node and link: an
        estimator's repr shows its ontology this way, docs/model.md §5)."""
        counts = f"{self.size} nodes, {len(self.links)} links, {len(self.tags)} tags"
        return f"<Ontology {self.name!r} from {self.source}: {counts}>"

    @cached_property
    def index(self) -> dict[str, int]:
        """Node id -> position in every per-node array."""
        return {node: i for i, node in enumerate(self.node_ids)}

    @property
    def size(self) -> int:
        return len(self.node_ids)

    def label(self, node: str) -> str:
        return self.labels[self.index[node]]

    def params(self, overrides: ActivationOverrides | None = None, **chosen: Any) -> ActivationParams:
        """The ontology's default activation parameters, with ``overrides`` (the command
        line's) and then ``chosen`` (a caller's own values) laid over them."""
        params = ActivationParams(**self.defaults)
        if overrides is not None:
            params = overrides.apply(params)
        return params.with_overrides(**chosen)

    @cached_property
    def tag_nodes(self) -> dict[str, np.ndarray]:
        """Tag id -> array of the node positions one read of it activates."""
        return {tag: np.array([self.index[n] for n in nodes], dtype=np.int64) for tag, nodes in self.tags.items()}

    @cached_property
    def graph(self) -> PassingGraph:
        return PassingGraph.build(self)

    @cached_property
    def inhibitory(self) -> InhibitoryLinks:
        """The ``inhibits`` links as arrays (empty when there are none)."""
        return InhibitoryLinks.build(self)

    @property
    def has_inhibitory_links(self) -> bool:
        return not isinstance(self.links, LinkTable) and any(link.type == INHIBITS for link in self.links)

    def to_dict(self) -> dict[str, Any]:
        """The ontology in its YAML form (used to embed it in network files)."""
        nodes: dict[str, dict[str, Any]] = {}
        for node, label in zip(self.node_ids, self.labels):
            attrs: dict[str, Any] = {"label": label}
            if node in self.node_energy:
                attrs["energy"] = self.node_energy[node]
            if node in self.descriptions:
                attrs["description"] = self.descriptions[node]
            nodes[node] = attrs
        return {
            "semnet": ONTOLOGY_VERSION if self.has_inhibitory_links else FORMAT_VERSION,
            "name": self.name,
            "defaults": dict(self.defaults),
            "nodes": nodes,
            "links": (
                [[a, b, t] for a, b, t in zip(self.links.a, self.links.b, self.links.types)]
                if isinstance(self.links, LinkTable)
                else [link.to_yaml() for link in self.links]
            ),
            "tags": {tag: list(nodes_) for tag, nodes_ in self.tags.items()},
        }

    @cached_property
    def digest(self) -> str:
        """SHA-256 of the canonical form: sessions and networks record it to catch mix-ups."""
        canonical = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return "sha256:" + hashlib.sha256(canonical.encode()).hexdigest()


@dataclass(frozen=True)
class PassingGraph:
    """Compressed sparse rows of the edges along which activation passes.

    Row u lists the v that u passes to, with ``share[k] = w_uv / W_u``, where W_u is the
    sum of the weights of u's passing edges (its undirected links and its outgoing
    directed ones), as docs/model.md §4 defines.
    """

    indptr: np.ndarray
    targets: np.ndarray
    share: np.ndarray
    max_share: np.ndarray  #: per node, its largest share (0 without edges): bounds what it can pass on
    #: every node passes the same share along each of its edges (its ``max_share``), as in a
    #: graph whose links all weigh the same (share = 1 / degree): the spread then need not
    #: read the edges' shares
    even_shares: bool = False

    @staticmethod
    def build(ontology: Ontology) -> PassingGraph:
        n = ontology.size
        links = ontology.links
        if isinstance(links, LinkTable):  # weight 1, undirected: both directions of every link
            ends = np.concatenate([links.ia, links.ib]), np.concatenate([links.ib, links.ia])
            return PassingGraph.from_edges(n, ends[0], ends[1], np.ones(2 * len(links)))
        index = ontology.index
        src: list[int] = []
        dst: list[int] = []
        weight: list[float] = []
        for link in ontology.links:
            if link.type == INHIBITS:  # not a passing link: InhibitoryLinks holds it
                continue
            a, b = index[link.a], index[link.b]
            src.append(a)
            dst.append(b)
            weight.append(link.weight)
            if not link.directed:
                src.append(b)
                dst.append(a)
                weight.append(link.weight)
        return PassingGraph.from_edges(
            n, np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64), np.array(weight, dtype=np.float64)
        )

    @staticmethod
    def from_edges(n: int, src: np.ndarray, dst: np.ndarray, weight: np.ndarray) -> PassingGraph:
        """Build from arrays of passing edges (each undirected link given in both directions).

        Edges are ordered by (source, target), equal pairs in their given order (so each
        node's out-weight W_u sums its edges in one fixed order); see :func:`_edge_order`.
        """
        src, dst = np.asarray(src, dtype=np.int64), np.asarray(dst, dtype=np.int64)
        weight = np.asarray(weight, dtype=np.float64)
        order, rows = _edge_order(n, src, dst)
        equal_weights = not len(weight) or bool((weight[0] == weight).all())
        if not equal_weights:  # (equal weights, as every bulk link has: no need)
            weight = weight[order]
        if rows is not None:  # scipy's CSR gave the rows and the targets already
            indptr, dst = rows
            src = np.repeat(np.arange(n, dtype=np.int64), np.diff(indptr))  # each edge's row
        else:
            src, dst = src[order], dst[order]
            indptr = np.zeros(n + 1, dtype=np.int64)
            np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
        out_weight = np.bincount(src, weights=weight, minlength=n)
        share = weight / out_weight[src] if len(src) else weight
        max_share = np.zeros(n, dtype=np.float64)
        np.maximum.at(max_share, src, share)
        # equal weights give each node's edges one share: w / (its edges' weights summed)
        even = equal_weights or bool((share == max_share[src]).all())
        return PassingGraph(indptr=indptr, targets=dst, share=share, max_share=max_share, even_shares=even)

    def degree(self, node: int) -> int:
        return int(self.indptr[node + 1] - self.indptr[node])


@dataclass(frozen=True)
class InhibitoryLinks:
    """The ``inhibits`` links a -> b as coordinate arrays (a sparse matrix in COO form, in
    file order): b loses ``weight`` times a's positive spread (docs/model.md §9)."""

    src: np.ndarray
    dst: np.ndarray
    weight: np.ndarray

    @staticmethod
    def build(ontology: Ontology) -> InhibitoryLinks:
        links = [] if isinstance(ontology.links, LinkTable) else [x for x in ontology.links if x.type == INHIBITS]
        index = ontology.index
        return InhibitoryLinks(
            np.array([index[x.a] for x in links], dtype=np.int64),
            np.array([index[x.b] for x in links], dtype=np.int64),
            np.array([x.weight for x in links], dtype=np.float64),
        )

    def __len__(self) -> int:
        return len(self.src)


def _edge_order(n: int, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray] | None]:
    """The permutation that orders edges by (source, target), equal pairs in their given order.

    Large graphs go through scipy's CSR conversion (a counting sort by row, then each short
    row sorted) with each edge's number as its value: when no pair repeats, the values come
    out as the permutation, at the cost of scipy's own CSR build. Otherwise (or for small
    graphs) one integer sort of the combined key, with the runs of equal keys put back in
    their given order (docs/performance.md). Also returns the rows' starts and the ordered
    targets when scipy gave them.
    """
    m = len(src)
    if m >= 1 << 16 and m < 1 << 31:
        import scipy.sparse as sp

        ids = np.arange(1, m + 1, dtype=np.int32)  # (m < 2^31: half the memory traffic of int64)
        csr = sp.coo_matrix((ids, (src, dst)), shape=(n, n)).tocsr()
        if csr.nnz == m:  # no pair twice: nothing was summed
            order: np.ndarray = csr.data - 1
            return order, (csr.indptr.astype(np.int64), csr.indices.astype(np.int64))
    key = src * max(n, 1) + dst
    order = np.argsort(key)
    sorted_key = key[order]
    tied = np.flatnonzero(sorted_key[1:] == sorted_key[:-1])
    if len(tied):  # runs of equal (source, target): their given order, as a stable sort keeps it
        runs = np.unique(np.concatenate([tied, tied + 1]))
        order[runs] = order[runs][np.lexsort((order[runs], sorted_key[runs]))]
    return order, None
