"""The IHDR tree: the robot's associative memory of contexts.

Incremental hierarchical discriminant regression (Hwang & Weng, PAMI 22(11) 2000;
Weng & Hwang, TNN 18(2) 2007), specialised as in Joshi (2003, §3.3, §5.2.7) to X = Y:
the context is both input and output, so the tree clusters contexts and each leaf
prototype carries the learner state of its context.

- Learning takes one sample at a time and stores no raw stream: internal nodes keep
  amnesic statistics of at most q clusters, leaves at most ``leaf_capacity`` prototypes.
- ``update(x)`` walks down, updating each node on the way (:meth:`InternalNode.absorb`),
  then looks for the nearest prototype. Farther than the novelty threshold delta means a
  new context: x becomes a prototype with an empty (``None``) state, one-instance
  learning. Otherwise x is merged into the nearest prototype by an amnesic average.
- A leaf over capacity spawns an internal node (:mod:`.spawn`), whose router sends every
  prototype to the child holding it.
- Every prototype stays where a greedy search looks for it. An internal node adapts its
  statistics for its first ``freeze_after`` samples and then freezes. Each time it
  refreshes its router (every ``refresh_interval`` samples, and when it freezes), the
  prototypes below it that the new router sends to another child are moved to the leaf
  a greedy search now reaches; a merge that carries a prototype across a boundary moves
  it too. So learning never orphans a prototype for more than a few samples, and a
  frozen region is never touched again: no catastrophic forgetting.
- ``retrieve(x, k)`` searches k paths (k = 1: greedy) and returns the nearest prototype
  among the leaves reached, with its distance and state.

Search width and the k-best paths (docs ihdr.md §2.8): from the root, every internal node
in the frontier ranks its clusters by SDNLL and offers its k best children; across nodes
the candidates are ranked by squared full-space distance to their cluster centres (SDNLL
values of different nodes live in different subspaces and are not comparable). The
greedy child of the greedy path is always kept, so the leaves searched with width k
include the leaf a greedy search reaches: k > 1 finds a prototype at least as near.

Units: distances are Euclidean in the space of the vectors given, and the novelty threshold
is in the same units; the tree never rescales. Its default delta = 7.0 is Joshi's (2003,
§5.2.7); the brain passes its own, :attr:`babbler.brain.brain.BrainConfig.delta` (3.5), in the
normalised-context units of :mod:`babbler.brain.context`
(``docs/decisions/context-normalisation.md``).

Cost counters: every result reports ``evaluations``, the number of D-dimensional
comparisons of x with stored vectors (one per cluster centre of each internal node
scored, one per prototype of each leaf scanned). A retrieval with width k costs at most
``k * (q * depth + leaf_capacity)``; an update at most ``2 * q * depth`` more (its own
descent, and the greedy check after a merge). Moves can empty a leaf; in the rare case
that every leaf a search reaches is empty, the width doubles until a prototype is found.
The upkeep of spawns and refreshes is not counted: it is not a cost of the query.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from babbler import serialization

from .amnesic import AmnesicSchedule
from .node import InternalNode, Leaf, squared_norm
from .spawn import split_prototypes

#: Novelty threshold of Joshi (2003) §5.2.7, in units of the normalised context.
DEFAULT_NOVELTY_THRESHOLD = 7.0
#: Clusters per internal node, Joshi (2003) §5.2.7 ("maximum of five clusters in each node").
DEFAULT_CLUSTERS = 5
#: Prototypes per leaf, Joshi (2003) §5.2.7 ("maximum number of samples ... in a node is 200").
DEFAULT_LEAF_CAPACITY = 200
#: Search width: 3 is the C# port's width and met the spec's recall targets (ihdr.md §7).
DEFAULT_SEARCH_WIDTH = 3
#: Node updates between refreshes of the subspace and SDNLL factors (ihdr.md §2.4).
DEFAULT_REFRESH_INTERVAL = 20
#: Samples an internal node absorbs before it freezes. Adapting longer gives better routers
#: but costs re-checks of bigger subtrees and deeper trees. On the benchmark stream at 10k
#: prototypes (n_s = 20), width-1 / width-3 recall was 0.966 / 0.995 after 200 samples
#: (max depth 7) and 0.986 / 0.998 after 500 (max depth 11, a third slower to build).
#: The MSU library's demo used a freeze weight of 80 (docs ihdr.md §2.6).
DEFAULT_FREEZE_AFTER = 200
#: NSPP at which an estimate counts as reliable, n_s (ihdr.md §2.5 suggests 10-20). On the
#: benchmark stream at 10k prototypes, width-1 / width-3 recall was 0.953 / 0.990 with 10,
#: 0.966 / 0.995 with 20 and 0.974 / 0.998 with 40; we keep the suggested range's top.
DEFAULT_RELIABLE_NSPP = 20.0

FILE_KIND = "ihdr"
FILE_VERSION = 1


@dataclass(frozen=True)
class Update:
    """What :meth:`IHDRTree.update` did.

    Attributes
    ----------
    prototype_id
        the prototype x was merged into, or the new one.
    is_new
        x was farther than the novelty threshold from every prototype found.
    distance
        distance from x to the nearest prototype found *before* the update
        (``inf`` for the first sample), in input units.
    evaluations
        D-dimensional comparisons spent (see the module docstring).
    """

    prototype_id: int
    is_new: bool
    distance: float
    evaluations: int


@dataclass(frozen=True)
class Retrieval:
    """What :meth:`IHDRTree.retrieve` found.

    Attributes
    ----------
    prototype_id
        the nearest prototype among the leaves searched.
    distance
        its Euclidean distance to the query, in input units.
    state
        its state slot (the object itself, not a copy).
    evaluations
        D-dimensional comparisons spent.
    """

    prototype_id: int
    distance: float
    state: Any
    evaluations: int


@dataclass(frozen=True)
class NodeCounts:
    """Numbers of internal nodes and leaves."""

    internal: int
    leaves: int


class IHDRTree:
    """Incremental hierarchical discriminant regression tree over contexts of ``dim`` values.

    Prototype ids are 0, 1, 2, ... in order of creation; an id never changes, not at a
    spawn and not across :meth:`save` / :meth:`load`. The tree is deterministic: the
    same parameters and stream give the same tree, bit for bit.

    Parameters
    ----------
    dim
        D, the length of every context vector.
    n_clusters
        q, the most clusters (children) of an internal node, >= 2.
    leaf_capacity
        the most prototypes of a leaf before it spawns, >= n_clusters.
    novelty_threshold
        delta >= 0; a context farther than delta from every prototype
        found is new. Units: those of the vectors (see the module docstring).
    search_width
        default k of :meth:`update` and :meth:`retrieve`, >= 1.
    refresh_interval
        node updates between refreshes of a node's subspace and SDNLL
        factors, >= 1.
    freeze_after
        samples an internal node absorbs (amnesic updates of its clusters)
        before it freezes, >= 0; 0 freezes nodes at their spawn.
    reliable_nspp
        n_s of the SDNLL blend (:mod:`.sdnll`), > 0.
    amnesia
        the amnesic schedule of every mean and covariance.
    seed
        seeds the k-means of every spawn (spawn i draws from ``(seed, i)``).

    Attributes
    ----------
    params
        the parameters above as a dict.
    """

    def __init__(
        self,
        dim: int,
        *,
        n_clusters: int = DEFAULT_CLUSTERS,
        leaf_capacity: int = DEFAULT_LEAF_CAPACITY,
        novelty_threshold: float = DEFAULT_NOVELTY_THRESHOLD,
        search_width: int = DEFAULT_SEARCH_WIDTH,
        refresh_interval: int = DEFAULT_REFRESH_INTERVAL,
        freeze_after: int = DEFAULT_FREEZE_AFTER,
        reliable_nspp: float = DEFAULT_RELIABLE_NSPP,
        amnesia: AmnesicSchedule | None = None,
        seed: int = 0,
    ) -> None:
        self.dim = _positive_int("dim", dim, 1)
        self.n_clusters = _positive_int("n_clusters", n_clusters, 2)
        self.leaf_capacity = _positive_int("leaf_capacity", leaf_capacity, self.n_clusters)
        self.novelty_threshold = _finite_float("novelty_threshold", novelty_threshold, minimum=0.0)
        self.search_width = _positive_int("search_width", search_width, 1)
        self.refresh_interval = _positive_int("refresh_interval", refresh_interval, 1)
        self.freeze_after = _positive_int("freeze_after", freeze_after, 0)
        self.reliable_nspp = _finite_float("reliable_nspp", reliable_nspp, minimum=0.0, strict=True)
        if amnesia is None:
            amnesia = AmnesicSchedule()
        if not isinstance(amnesia, AmnesicSchedule):
            raise TypeError(f"amnesia must be an AmnesicSchedule, got {type(amnesia).__name__}")
        self.amnesia = amnesia
        self.seed = _positive_int("seed", seed, 0)
        self._nodes: list[InternalNode | Leaf] = [self._new_leaf()]
        self._leaf_of: list[int] = []
        self._row_of: list[int] = []
        self._counts: list[int] = []
        self._states: list[Any] = []
        self._spawns = 0
        self._x64 = np.zeros(self.dim)
        self._x32 = np.zeros(self.dim, dtype=np.float32)

    @property
    def params(self) -> dict[str, Any]:
        """The constructor parameters (``dim`` included) as a dict."""
        return {
            "dim": self.dim,
            "n_clusters": self.n_clusters,
            "leaf_capacity": self.leaf_capacity,
            "novelty_threshold": self.novelty_threshold,
            "search_width": self.search_width,
            "refresh_interval": self.refresh_interval,
            "freeze_after": self.freeze_after,
            "reliable_nspp": self.reliable_nspp,
            "amnesia": self.amnesia,
            "seed": self.seed,
        }

    # -- the two operations -------------------------------------------------------------
    def update(self, x: np.ndarray, *, k: int | None = None, novel: bool = False) -> Update:
        """Learn one context.

        Parameters
        ----------
        x : (D,)
            finite context (any real dtype).
        k
            search width for the nearest prototype (default ``search_width``).
        novel
            store ``x`` as a new prototype whatever its distance (a context found to hold two
            sounds is split, :mod:`babbler.brain.split`).

        Returns
        -------
        Update
            An :class:`Update`. When ``is_new``, the new prototype's state is ``None``.
        """
        x64, x32, xx = self._prepare(x)
        k = self._width(k)
        evaluations = 0
        node_id = 0
        node = self._nodes[0]
        refreshed = []
        path_scores = {}
        while isinstance(node, InternalNode):
            was_young = node.absorbed < self.freeze_after
            cluster, centre_d2, nll = node.absorb(
                x64, xx, self.amnesia, self.refresh_interval, self.reliable_nspp, self.freeze_after
            )
            if was_young and node.updates_since_refresh == 0:
                refreshed.append(node_id)
            path_scores[node_id] = centre_d2, nll
            evaluations += len(node.children)
            node_id = node.children[cluster]
            node = self._nodes[node_id]
        leaves = [node_id]
        if k > 1 and node_id != 0:
            leaves, spent = self._search(x64, xx, k, path_scores)
            evaluations += spent
        found, distance, spent = self._nearest(leaves, x64, x32, xx, k)
        evaluations += spent
        if found is not None and distance <= self.novelty_threshold and not novel:
            evaluations += self._merge(found, x64)
            result = Update(found, False, distance, evaluations)
        else:
            result = Update(self._insert(node_id, x32), True, distance, evaluations)
        for node_id in refreshed:
            self._settle(node_id)
        return result

    def retrieve(self, x: np.ndarray, k: int | None = None) -> Retrieval:
        """The nearest stored prototype to context ``x`` (D,) found with search width ``k``.

        Raises
        ------
        LookupError
            if the tree holds no prototype yet.
        """
        x64, x32, xx = self._prepare(x)
        k = self._width(k)
        if not self._counts:
            raise LookupError("the memory is empty: update() it before retrieving")
        leaves, evaluations = self._search(x64, xx, k)
        found, distance, spent = self._nearest(leaves, x64, x32, xx, k)
        return Retrieval(found, distance, self._states[found], evaluations + spent)

    # -- prototypes and their states ----------------------------------------------------
    def __len__(self) -> int:
        """Number of prototypes."""
        return len(self._counts)

    def __iter__(self) -> Iterator[int]:
        """Prototype ids, in order of creation."""
        return iter(range(len(self._counts)))

    def prototype(self, prototype_id: int) -> tuple[np.ndarray, int]:
        """``(x, count)``: a (D,) float64 copy of the stored (float32) prototype and the
        number of samples merged into it."""
        pid = self._check_id(prototype_id)
        leaf = self._nodes[self._leaf_of[pid]]
        return leaf.vectors[self._row_of[pid]].astype(np.float64), self._counts[pid]

    def state(self, prototype_id: int) -> Any:
        """The state slot of a prototype (``None`` until :meth:`set_state`)."""
        return self._states[self._check_id(prototype_id)]

    def set_state(self, prototype_id: int, state: Any) -> None:
        """Store ``state`` with a prototype. It must be a plain value storable by
        :mod:`babbler.serialization` (dict/list/str/int/float/bool/None/numpy arrays);
        the tree never looks inside it."""
        pid = self._check_id(prototype_id)
        try:
            serialization.pack(state)
        except (TypeError, ValueError) as error:
            raise type(error)(f"state of prototype {pid} cannot be stored: {error}") from None
        self._states[pid] = state

    # -- shape of the tree --------------------------------------------------------------
    @property
    def depth(self) -> int:
        """Largest number of internal nodes on a path from the root to a leaf."""
        return max(self.leaf_depths().values())

    @property
    def node_counts(self) -> NodeCounts:
        """How many internal nodes and leaves the tree has."""
        internal = sum(isinstance(node, InternalNode) for node in self._nodes)
        return NodeCounts(internal, len(self._nodes) - internal)

    def leaf_depths(self) -> dict[int, int]:
        """Depth of every leaf, by node id (the root alone is a leaf at depth 0)."""
        depths: dict[int, int] = {}
        stack = [(0, 0)]
        while stack:
            node_id, depth = stack.pop()
            node = self._nodes[node_id]
            if isinstance(node, Leaf):
                depths[node_id] = depth
            else:
                stack.extend((child, depth + 1) for child in node.children)
        return depths

    def nodes(self) -> list[InternalNode | Leaf]:
        """The nodes by id (node 0 is the root). For inspection: do not modify them."""
        return list(self._nodes)

    # -- persistence --------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """The whole tree as plain values and numpy arrays (see :mod:`.persistence`)."""
        from .persistence import encode

        return encode(self)

    @classmethod
    def from_state_dict(cls, state: Any) -> IHDRTree:
        """Rebuild a tree from :meth:`state_dict` output, validating everything.

        Raises
        ------
        babbler.serialization.UnsafeFileError
            (a ``ValueError``) naming the problem.
        """
        from .persistence import decode

        return decode(state)

    def save(self, path: str | Path) -> None:
        """Write the tree to a Babbler file of kind ``"ihdr"`` (atomic)."""
        serialization.save(path, self.state_dict(), kind=FILE_KIND, version=FILE_VERSION)

    @classmethod
    def load(cls, path: str | Path) -> IHDRTree:
        """Read a tree written by :meth:`save`.

        Raises
        ------
        babbler.serialization.UnsafeFileError
            for a corrupt, hostile or foreign file.
        """
        tree, _ = serialization.load(path, kind=FILE_KIND, versions=[FILE_VERSION])
        return cls.from_state_dict(tree)

    # -- search -------------------------------------------------------------------------
    def _search(
        self, x: np.ndarray, xx: float, k: int, known: dict[int, tuple[np.ndarray, np.ndarray]] | None = None
    ) -> tuple[list[int], int]:
        """Leaves reached by the k-best search (see the module docstring) and its cost.

        ``known`` maps node ids to scores already computed for x (``centre_d2, nll``), so
        an update does not score its own path twice.
        """
        if known is None:
            known = {}
        nodes = self._nodes
        if k == 1:
            node_id, evaluations = 0, 0
            node = nodes[0]
            while isinstance(node, InternalNode):
                node_id = node.children[node.route(x, xx)]
                evaluations += len(node.children)
                node = nodes[node_id]
            return [node_id], evaluations
        frontier: list[tuple[float, int]] = [(0.0, 0)]
        greedy = 0
        evaluations = 0
        while True:
            candidates: list[tuple[float, int]] = []
            next_greedy = greedy
            expanded = False
            for score, node_id in frontier:
                node = nodes[node_id]
                if isinstance(node, Leaf):
                    candidates.append((score, node_id))
                    continue
                expanded = True
                children = node.children
                if node_id in known:
                    centre_d2, nll = known[node_id]
                else:
                    centre_d2, nll, _ = node.scores(x, xx)
                    evaluations += len(children)
                best = nll.argsort(kind="stable")[:k].tolist()
                if node_id == greedy:
                    next_greedy = children[best[0]]
                distances = centre_d2.tolist()
                candidates.extend((distances[i], children[i]) for i in best)
            if not expanded:
                return [node_id for _, node_id in frontier], evaluations
            greedy = next_greedy
            candidates.sort()
            frontier = [c for c in candidates if c[1] == greedy]
            frontier += [c for c in candidates if c[1] != greedy][: k - 1]

    def _nearest(
        self, leaves: list[int], x64: np.ndarray, x32: np.ndarray, xx: float, k: int
    ) -> tuple[int | None, float, int]:
        """``(prototype_id, exact distance, evaluations)`` of the nearest prototype in
        ``leaves``, found by a search of width ``k``. Leaves emptied by moves can make all
        of them empty; the search is then widened until it finds a prototype.
        ``(None, inf, 0)`` only for an empty tree."""
        found = self._scan(leaves, x64, x32)
        evaluations = found[2]
        while found[0] is None and len(self._counts) and k < len(self._nodes):
            k *= 2
            leaves, spent = self._search(x64, xx, k)
            found = self._scan(leaves, x64, x32)
            evaluations += spent + found[2]
        return found[0], found[1], evaluations

    def _scan(self, leaves: list[int], x64: np.ndarray, x32: np.ndarray) -> tuple[int | None, float, int]:
        """The nearest prototype in ``leaves`` and the prototypes scanned; ``None`` if none."""
        best_id, best_distance, evaluations = None, math.inf, 0
        for node_id in leaves:
            leaf = self._nodes[node_id]
            if leaf.size == 0:
                continue
            row, _ = leaf.nearest(x32)
            evaluations += leaf.size
            difference = leaf.vectors[row].astype(np.float64) - x64
            distance = math.sqrt(difference @ difference)
            if distance < best_distance:
                best_id, best_distance = int(leaf.ids[row]), distance
        return best_id, best_distance, evaluations

    # -- changes ------------------------------------------------------------------------
    def _merge(self, prototype_id: int, x64: np.ndarray) -> int:
        """Amnesic average of x into the prototype (its count goes up by one); returns the
        evaluations spent checking where it now belongs."""
        count = self._counts[prototype_id] + 1
        self._counts[prototype_id] = count
        alpha, beta = self.amnesia.weights(count)
        leaf = self._nodes[self._leaf_of[prototype_id]]
        row = self._row_of[prototype_id]
        merged = (alpha * leaf.vectors[row].astype(np.float64) + beta * x64).astype(np.float32)
        leaf.vectors[row] = merged
        leaf.sq_norms[row] = squared_norm(merged)
        return self._place(prototype_id)

    def _insert(self, leaf_id: int, x32: np.ndarray) -> int:
        """Store x as a new prototype in a leaf; spawn if the leaf overflows. Returns its id."""
        prototype_id = len(self._counts)
        leaf = self._nodes[leaf_id]
        row = leaf.append(x32, squared_norm(x32), prototype_id)
        self._leaf_of.append(leaf_id)
        self._row_of.append(row)
        self._counts.append(1)
        self._states.append(None)
        if leaf.size > self.leaf_capacity:
            self._spawn(leaf_id)
        return prototype_id

    def _place(self, prototype_id: int) -> int:
        """Move a prototype to the leaf a greedy search for it reaches, if it is elsewhere;
        returns the evaluations of that search."""
        leaf_id = self._leaf_of[prototype_id]
        source = self._nodes[leaf_id]
        row = self._row_of[prototype_id]
        vector = source.vectors[row].astype(np.float64)
        (target_id,), evaluations = self._search(vector, float(vector @ vector), 1)
        if target_id == leaf_id:
            return evaluations
        vector32, sq_norm = source.vectors[row].copy(), source.sq_norms[row]
        last = source.size - 1
        if row != last:
            moved = int(source.ids[last])
            source.vectors[row], source.sq_norms[row], source.ids[row] = (
                source.vectors[last], source.sq_norms[last], moved
            )
            self._row_of[moved] = row
        source.size = last
        target = self._nodes[target_id]
        self._leaf_of[prototype_id] = target_id
        self._row_of[prototype_id] = target.append(vector32, sq_norm, prototype_id)
        if target.size > self.leaf_capacity:
            self._spawn(target_id)
        return evaluations

    def _settle(self, node_id: int) -> None:
        """After a node refreshed its router: move the prototypes below it that it now
        sends to another child than the one holding them (checked in float32, confirmed
        by an exact greedy search in :meth:`_place`)."""
        node = self._nodes[node_id]
        misplaced = []
        for cluster, child in enumerate(node.children):
            stack = [child]
            while stack:
                below = self._nodes[stack.pop()]
                if isinstance(below, InternalNode):
                    stack.extend(below.children)
                elif below.size:
                    routed = node.route_many(below.vectors[: below.size])
                    misplaced.extend(below.ids[: below.size][routed != cluster].tolist())
        for prototype_id in misplaced:
            self._place(prototype_id)

    def _spawn(self, leaf_id: int) -> None:
        """Replace an over-full leaf by an internal node with route-consistent children."""
        leaf = self._nodes[leaf_id]
        size = leaf.size
        vectors = leaf.vectors[:size].copy()
        sq_norms = leaf.sq_norms[:size].copy()
        ids = leaf.ids[:size].copy()
        weights = np.array([self._counts[pid] for pid in ids], dtype=np.int64)
        first_child = len(self._nodes)
        child_ids = list(range(first_child, first_child + self.n_clusters))
        rng = np.random.default_rng([self.seed, self._spawns])
        self._spawns += 1
        split = split_prototypes(
            vectors.astype(np.float64), weights, self.n_clusters, child_ids, self.reliable_nspp, rng
        )
        if split is None:
            return  # identical prototypes cannot be separated; the leaf stays over capacity
        for cluster in range(split.node.n_clusters):
            mask = split.labels == cluster
            child = Leaf.holding(vectors[mask], sq_norms[mask], ids[mask], self.leaf_capacity + 1)
            self._nodes.append(child)
            for row, pid in enumerate(ids[mask]):
                self._leaf_of[pid] = first_child + cluster
                self._row_of[pid] = row
        self._nodes[leaf_id] = split.node
        for cluster in range(split.node.n_clusters):
            if self._nodes[first_child + cluster].size > self.leaf_capacity:
                self._spawn(first_child + cluster)

    # -- helpers ------------------------------------------------------------------------
    def _new_leaf(self) -> Leaf:
        return Leaf(self.dim, max_rows=self.leaf_capacity + 1)

    def _prepare(self, x: Any) -> tuple[np.ndarray, np.ndarray, float]:
        """Copy x into the scratch buffers; returns ``(x64, x32, x64 @ x64)``."""
        array = np.asarray(x)
        if array.shape != (self.dim,):
            raise ValueError(f"a context must have shape ({self.dim},), got {array.shape}")
        if not (np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)):
            raise ValueError(f"a context must be real numbers, got dtype {array.dtype}")
        np.copyto(self._x64, array, casting="unsafe")
        xx = float(self._x64 @ self._x64)
        if not math.isfinite(xx):
            raise ValueError("a context must be finite (no NaN or inf, no overflowing values)")
        np.copyto(self._x32, self._x64, casting="same_kind")
        return self._x64, self._x32, xx

    def _width(self, k: int | None) -> int:
        if k is None:
            return self.search_width
        return _positive_int("k", k, 1)

    def _check_id(self, prototype_id: Any) -> int:
        if not isinstance(prototype_id, (int, np.integer)) or isinstance(prototype_id, bool):
            raise TypeError(f"prototype id must be an int, got {type(prototype_id).__name__}")
        if not 0 <= prototype_id < len(self._counts):
            raise KeyError(f"no prototype {prototype_id} (the tree has {len(self._counts)})")
        return int(prototype_id)


def _positive_int(name: str, value: Any, minimum: int) -> int:
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def _finite_float(name: str, value: Any, minimum: float, strict: bool = False) -> float:
    if not isinstance(value, (int, float, np.integer, np.floating)) or isinstance(value, bool):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value) or value < minimum or (strict and value == minimum):
        bound = f"> {minimum}" if strict else f">= {minimum}"
        raise ValueError(f"{name} must be finite and {bound}, got {value}")
    return value
