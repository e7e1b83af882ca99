"""Spawning: turning a full leaf into an internal node whose router agrees with its children.

When a leaf holds more than its capacity, its prototypes are split into at most q groups
by weighted k-means (k-means++ seeding, Arthur & Vassilvitskii, SODA 2007, then at most
``KMEANS_ITERATIONS`` Lloyd steps), weighted by the prototypes' counts (docs ihdr.md
§2.7; farthest-first seeding gave trees three times deeper there). The groups initialise
a node's clusters, and then every prototype is *redistributed* to the child its new node
routes it to, using the very routing function that queries use. Without that step a
prototype whose k-means group disagrees with the SDNLL router could never be found
again by a greedy search (docs ihdr.md §6 measured up to 0.5 % of them).

Redistribution changes the groups and so the statistics; it is repeated (each pass
rebuilds the node from the previous pass's groups and reroutes) for
``REDISTRIBUTION_PASSES`` passes and until no cluster is left without prototypes. A
cluster that ends up empty is dropped, so every child of a new node holds at least one
prototype. If the SDNLL router would send everything to one child, the node starts as a
plain nearest-centre router instead (zero covariances that count no samples): for the
centres of k-means groups at least two of them keep prototypes, because each group's
mean is, on average over the group, closer to its members than any other centre is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .node import InternalNode

#: Lloyd iterations after seeding (docs ihdr.md §2.7: "<= 20 iterations").
KMEANS_ITERATIONS = 20

#: Rebuild-and-reroute passes at a spawn (docs ihdr.md §2.7: "1-2 passes").
REDISTRIBUTION_PASSES = 2


def weighted_kmeans(
    vectors: np.ndarray, weights: np.ndarray, k: int, rng: np.random.Generator
) -> np.ndarray:
    """Weighted k-means with k-means++ seeding.

    Parameters
    ----------
    vectors : (p, D) float64
        points.
    weights : (p,)
        positive weights (prototype counts).
    k
        number of groups wanted (at most p are made).
    rng
        source of the seeding draws.

    Returns
    -------
    (p,) int64
        labels ``0..g-1`` with every label used, ``g <= k``; groups are numbered
        in order of their first member.
    """
    p = len(vectors)
    w = weights.astype(np.float64)
    sq_norms = np.einsum("ij,ij->i", vectors, vectors)
    chosen = [int(rng.choice(p, p=w / w.sum()))]
    nearest_d2 = _squared_distances(vectors, sq_norms, vectors[chosen])[:, 0]
    while len(chosen) < min(k, p):
        mass = w * nearest_d2
        total = mass.sum()
        if not total > 0:
            break
        chosen.append(int(rng.choice(p, p=mass / total)))
        nearest_d2 = np.minimum(nearest_d2, _squared_distances(vectors, sq_norms, vectors[chosen[-1:]])[:, 0])
    centres = vectors[chosen]
    labels = np.argmin(_squared_distances(vectors, sq_norms, centres), axis=1)
    for _ in range(KMEANS_ITERATIONS):
        labels = compact_labels(labels)
        centres = group_means(vectors, w, labels)
        updated = np.argmin(_squared_distances(vectors, sq_norms, centres), axis=1)
        if np.array_equal(updated, labels):
            break
        labels = updated
    return compact_labels(labels)


def compact_labels(labels: np.ndarray) -> np.ndarray:
    """Renumber labels ``0..g-1`` in order of first appearance (drops unused ones)."""
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first, kind="stable"), kind="stable")
    return order[inverse].astype(np.int64)


def group_means(vectors: np.ndarray, weights: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """(g, D) weighted mean of each group of compact ``labels``."""
    g = int(labels.max()) + 1
    membership = np.zeros((g, len(labels)))
    membership[labels, np.arange(len(labels))] = weights
    return (membership @ vectors) / membership.sum(axis=1, keepdims=True)


def _squared_distances(vectors: np.ndarray, sq_norms: np.ndarray, centres: np.ndarray) -> np.ndarray:
    d2 = sq_norms[:, None] - 2.0 * vectors @ centres.T + np.einsum("ij,ij->i", centres, centres)[None, :]
    return np.maximum(d2, 0.0)


@dataclass(frozen=True)
class Split:
    """A route-consistent split: ``node`` routes prototype j to its cluster ``labels[j]``."""

    node: InternalNode
    labels: np.ndarray


def split_prototypes(
    vectors: np.ndarray,
    weights: np.ndarray,
    n_clusters: int,
    child_ids: list[int],
    reliable_nspp: float,
    rng: np.random.Generator,
) -> Split | None:
    """Split prototypes into a new node and the cluster of each, or ``None`` if impossible.

    Parameters
    ----------
    vectors : (p, D) float64
        prototypes (float32 values widened).
    weights : (p,) int64
        their counts.
    n_clusters
        q, the most clusters the node may have.
    child_ids
        q node ids to give the children (the first m are used).
    reliable_nspp
        ``n_s`` of the SDNLL.
    rng
        seeding draws of the k-means.

    Returns
    -------
    Split
        A :class:`Split` with at least two non-empty clusters, every cluster non-empty,
        and ``node.route(vectors[j]) == labels[j]`` for every j; ``None`` when the
        prototypes cannot be separated (all identical).
    """
    labels = weighted_kmeans(vectors, weights, n_clusters, rng)
    for euclidean in (False, True):
        split = _redistribute(vectors, weights, labels, child_ids, reliable_nspp, euclidean)
        if split is not None:
            return split
    return None


def _redistribute(
    vectors: np.ndarray,
    weights: np.ndarray,
    labels: np.ndarray,
    child_ids: list[int],
    reliable_nspp: float,
    euclidean: bool,
) -> Split | None:
    xx = np.einsum("ij,ij->i", vectors, vectors)
    passes = 0
    while int(labels.max()) >= 1:
        m = int(labels.max()) + 1
        node = InternalNode.from_groups(vectors, weights, labels, child_ids[:m], reliable_nspp, euclidean)
        passes += 1
        routed = node.route_many(vectors)
        if passes >= REDISTRIBUTION_PASSES or np.array_equal(routed, labels):
            # The final assignment uses the query-time routing itself, prototype by prototype.
            routed = np.array([node.route(vectors[j], float(xx[j])) for j in range(len(vectors))])
            if len(np.unique(routed)) == m:
                return Split(node, routed)
        if len(np.unique(routed)) < 2:
            return None
        labels = compact_labels(routed)
    return None
