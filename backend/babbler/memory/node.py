"""The two kinds of IHDR node: an internal node that routes, a leaf that stores prototypes.

An :class:`InternalNode` (Weng & Hwang, TNN 2007, §III) holds m <= q clusters. Cluster i
has a full-space centre ``c_i`` (an amnesic mean, see :mod:`.amnesic`), a count ``n_i``,
a child, and - in the node's discriminating subspace (:mod:`.subspace`) - a projected
centre ``zbar_i`` and a covariance ``Gamma_i`` with its own sample count. A sample is
routed to the child of the cluster with the smallest SDNLL (:mod:`.sdnll`).

Routing cost is one small matrix-vector product per node. The rows of ``self.rows``
(m + m d + d, D) are the centres ``c_i``, the whitened projections ``A_i M^T`` and the
basis ``M^T``, so ``rows @ x`` gives at once the centre dot products (for full-space
centre distances), ``A_i M^T x`` (then ``A_i (z - zbar_i) = A_i M^T x - g_i`` with the
offsets ``g_i = A_i (M^T c_bar + zbar_i)``) and the projection ``M^T x``.

The router - frame (``c_bar``, ``M``), whiteners ``A_i``, ``h_i`` and offsets ``g_i`` - is
refreshed lazily, every ``refresh_interval`` updates (docs ihdr.md §2.4 suggests 20).
Between refreshes the statistics keep learning (centres in the full space, ``zbar_i``
and ``Gamma_i`` in the current frame) while the router stays fixed, so routing changes
only at a refresh, where the tree can re-check the prototypes below. At a refresh each
``Gamma_i`` is carried into the new frame by ``R Gamma_i R^T`` with ``R = M_new^T M_old``.

A node matures: after ``freeze_after`` samples it refreshes one last time and freezes
(Joshi 2003 §3.3: "after a node is accumulated with sufficient number of additions the
node is frozen"; the MSU library's ``is_frozen`` / freeze weight, docs ihdr.md §2.6).
A frozen node routes but no longer moves, so prototypes below it stay where its router
sends them: moving boundaries are what makes an IHDR tree forget.

A :class:`Leaf` keeps its prototypes in one float32 array (grown by doubling up to the
capacity) with cached squared norms, so the nearest prototype is one matrix-vector
product: ``|x - p|^2 = |p|^2 - 2 p.x + |x|^2``.
"""

from __future__ import annotations

import numpy as np

from .amnesic import AmnesicSchedule, update_mean, update_mean_and_covariance
from .sdnll import routing_covariances, whitening_factors
from .subspace import discriminant_basis, weighted_centre


class InternalNode:
    """A routing node with ``m`` clusters (see the module docstring).

    Attributes
    ----------
    children
        list of the m children's node ids (a list: indexed on every query).
    counts : (m,) int64
        samples averaged into each centre (``n_i``).
    cov_counts : (m,) int64
        samples that informed each covariance (NSPP of ``Gamma_i``).
    rows : (m + m d + d, D) float64
        ``[c_i; A_i M^T; M^T]`` stacked.
    centres : (m, D) float64
        the amnesic centres ``c_i`` (a view of ``rows[:m]``).
    centre_sq_norms : (m,) float64
        ``|c_i|^2``.
    frame_mean : (D,) float64
        ``c_bar`` at the last refresh.
    projected_mean : (d,) float64
        ``M^T c_bar``.
    z_centres : (m, d) float64
        ``zbar_i`` in the current frame.
    covariances : (m, d, d) float64
        ``Gamma_i`` in the current frame.
    whiteners : (m, d, d) float64
        ``A_i`` from the last refresh.
    half_logdets : (m,) float64
        ``h_i`` from the last refresh.
    offsets : (m d,) float64
        ``g_i = A_i (M^T c_bar + zbar_i)`` stacked, from the last refresh.
    absorbed
        samples absorbed since the node was spawned.
    updates_since_refresh
        samples absorbed since the frame was last refreshed.
    """

    __slots__ = (
        "children",
        "counts",
        "cov_counts",
        "rows",
        "centre_sq_norms",
        "frame_mean",
        "projected_mean",
        "z_centres",
        "covariances",
        "whiteners",
        "half_logdets",
        "offsets",
        "absorbed",
        "updates_since_refresh",
    )

    #: Fields that :meth:`export` returns and :meth:`restore` takes, with their shapes
    #: in terms of m (clusters), d (subspace dimension) and D (input dimension).
    FIELDS = {
        "children": ("m",),
        "counts": ("m",),
        "cov_counts": ("m",),
        "centres": ("m", "D"),
        "centre_sq_norms": ("m",),
        "frame_mean": ("D",),
        "basis": ("D", "d"),
        "projected_mean": ("d",),
        "z_centres": ("m", "d"),
        "covariances": ("m", "d", "d"),
        "whiteners": ("m", "d", "d"),
        "half_logdets": ("m",),
        "offsets": ("m*d",),
    }

    @classmethod
    def restore(cls, fields: dict[str, np.ndarray], absorbed: int, updates_since_refresh: int) -> InternalNode:
        """A node from the arrays of :meth:`export`, taken verbatim (callers validate them).

        Only the stacked ``A_i M^T`` rows are recomputed (one deterministic product), so a
        restored node routes bit for bit like the one that was exported.
        """
        node = cls.__new__(cls)
        node.children = [int(child) for child in fields["children"]]
        node.counts = np.array(fields["counts"], dtype=np.int64)
        node.cov_counts = np.array(fields["cov_counts"], dtype=np.int64)
        centres, basis = fields["centres"], fields["basis"]
        m, d = len(node.children), basis.shape[1]
        node.rows = np.zeros((m + m * d + d, centres.shape[1]))
        node.rows[:m] = centres
        node.rows[m + m * d :] = basis.T
        node.centre_sq_norms = np.array(fields["centre_sq_norms"], dtype=np.float64)
        node.frame_mean = np.array(fields["frame_mean"], dtype=np.float64)
        node.projected_mean = np.array(fields["projected_mean"], dtype=np.float64)
        node.z_centres = np.array(fields["z_centres"], dtype=np.float64)
        node.covariances = np.array(fields["covariances"], dtype=np.float64)
        node.whiteners = np.array(fields["whiteners"], dtype=np.float64)
        node.half_logdets = np.array(fields["half_logdets"], dtype=np.float64)
        node.offsets = np.array(fields["offsets"], dtype=np.float64)
        node._set_whitened_rows()
        node.absorbed = int(absorbed)
        node.updates_since_refresh = int(updates_since_refresh)
        return node

    def export(self) -> dict[str, np.ndarray]:
        """Copies of every stored field (see :attr:`FIELDS`)."""
        fields = {name: np.array(getattr(self, name)) for name in self.FIELDS if name != "basis"}
        fields["children"] = np.array(self.children, dtype=np.int64)
        fields["basis"] = np.array(self.basis)
        return fields

    @classmethod
    def from_groups(
        cls,
        vectors: np.ndarray,
        weights: np.ndarray,
        labels: np.ndarray,
        children: list[int],
        reliable_nspp: float,
        euclidean: bool = False,
    ) -> InternalNode:
        """A fresh node whose clusters summarise groups of prototypes (at a spawn).

        The centres are count-weighted means and ``n_i`` the summed counts (docs ihdr.md
        §2.7); ``Gamma_i`` is the count-weighted covariance of the group's projected
        prototypes, informed by as many samples as the group has prototypes.

        Parameters
        ----------
        vectors : (p, D) float64
            prototypes.
        weights : (p,) int64
            their counts (>= 1).
        labels : (p,) int64
            group of each prototype, every value in ``0..m-1`` used.
        children
            the m child node ids, one per group.
        reliable_nspp
            ``n_s`` of the SDNLL.
        euclidean
            start with zero covariances that count no samples, so that the node
            routes by plain distance to the centres until it has seen samples.
        """
        n_clusters = len(children)
        w = weights.astype(np.float64)
        membership = np.zeros((n_clusters, len(labels)))
        membership[labels, np.arange(len(labels))] = w
        centres = (membership @ vectors) / membership.sum(axis=1, keepdims=True)
        node = cls.__new__(cls)
        node.children = [int(child) for child in children]
        node.counts = np.bincount(labels, weights=weights, minlength=n_clusters).astype(np.int64)
        node.rows = np.zeros((0, vectors.shape[1]))
        node._set_frame(centres)
        basis = node.basis
        d = basis.shape[1]
        node.covariances = np.zeros((n_clusters, d, d))
        if euclidean:
            node.cov_counts = np.zeros(n_clusters, dtype=np.int64)
        else:
            node.cov_counts = np.bincount(labels, minlength=n_clusters).astype(np.int64)
            projected = (vectors - node.frame_mean) @ basis
            for i in range(n_clusters):
                mask = labels == i
                deviations = projected[mask] - node.z_centres[i]
                share = w[mask] / w[mask].sum()
                node.covariances[i] = (deviations * share[:, None]).T @ deviations
        node.absorbed = 0
        node.updates_since_refresh = 0
        node.refresh_factors(reliable_nspp)
        return node

    # -- shape of the node ---------------------------------------------------------------
    @property
    def n_clusters(self) -> int:
        """m, the number of clusters (and children)."""
        return len(self.children)

    @property
    def subspace_dim(self) -> int:
        """d, the dimension of the discriminating subspace (at most m - 1)."""
        return self.z_centres.shape[1]

    @property
    def centres(self) -> np.ndarray:
        """(m, D) the amnesic centres (a view: no attribute aliases ``rows``, so copies stay whole)."""
        return self.rows[: len(self.children)]

    @property
    def basis(self) -> np.ndarray:
        """(D, d) the orthonormal basis ``M`` (a view)."""
        m, d = self.n_clusters, self.subspace_dim
        return self.rows[m + m * d :].T

    # -- routing ------------------------------------------------------------------------
    def scores(self, x: np.ndarray, xx: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Score a sample against every cluster.

        Parameters
        ----------
        x : (D,) float64
            sample.
        xx : float
            ``x @ x``.

        Returns
        -------
        tuple
            ``(centre_d2, nll, products)``: (m,) squared full-space distances to the
            centres, (m,) SDNLL values, and the raw ``rows @ x`` (reused by :meth:`absorb`).
        """
        products = self.rows @ x
        centre_d2 = products[: len(self.children)] * -2.0
        centre_d2 += self.centre_sq_norms
        centre_d2 += xx
        return centre_d2, self._nll(products), products

    def _nll(self, products: np.ndarray) -> np.ndarray:
        m, d = self.whiteners.shape[:2]
        whitened = products[m : m + m * d] - self.offsets
        whitened *= whitened
        nll = np.add.reduce(whitened.reshape(m, d), axis=1)
        nll *= 0.5
        nll += self.half_logdets
        return nll

    def route(self, x: np.ndarray, xx: float) -> int:
        """Index (0..m-1) of the cluster whose child ``x`` (D,) float64 descends into."""
        return int(self.scores(x, xx)[1].argmin())

    def route_many(self, vectors: np.ndarray) -> np.ndarray:
        """(p,) routes of the rows of ``vectors`` (p, D), float64 or float32, in one product.

        Equal to :meth:`route` up to rounding (float32 input: up to float32 rounding) at
        near ties; use :meth:`route` where it must agree exactly.
        """
        m, d = self.whiteners.shape[:2]
        dtype = vectors.dtype
        products = vectors @ self.rows[m : m + m * d].T.astype(dtype)
        products -= self.offsets.astype(dtype)
        products *= products
        nll = products.reshape(len(vectors), m, d).sum(axis=2, dtype=np.float64)
        nll *= 0.5
        nll += self.half_logdets
        return nll.argmin(axis=1)

    # -- learning -----------------------------------------------------------------------
    def absorb(
        self,
        x: np.ndarray,
        xx: float,
        schedule: AmnesicSchedule,
        refresh_interval: int,
        reliable_nspp: float,
        freeze_after: int,
    ) -> tuple[int, np.ndarray, np.ndarray]:
        """Update the node with sample ``x`` (D,) float64, then route it.

        The sample joins the cluster with the nearest centre (Euclidean in the full space:
        with X = Y this is the paper's y-cluster membership, docs ihdr.md §2.3), whose
        centre, subspace mean and covariance take an amnesic step. Routing afterwards uses
        the router, which changes only when this update triggers a refresh, so a query for
        ``x`` right after follows the same path. A node that has absorbed ``freeze_after``
        samples only routes.

        Returns
        -------
        tuple
            ``(cluster, centre_d2, nll)``: the cluster x descends into and the scores it
            was routed with (``centre_d2`` from before the update; see :meth:`scores`).
        """
        centre_d2, nll, products = self.scores(x, xx)
        if self.absorbed >= freeze_after:
            return int(nll.argmin()), centre_d2, nll
        j = int(centre_d2.argmin())
        m, d = self.whiteners.shape[:2]
        n = int(self.counts[j]) + 1
        self.counts[j] = n
        self.cov_counts[j] += 1
        alpha, beta = schedule.weights(n)
        centre = self.centres[j]
        update_mean(centre, x, alpha, beta)
        self.centre_sq_norms[j] = centre @ centre
        z = products[m + m * d :] - self.projected_mean
        update_mean_and_covariance(self.z_centres[j], self.covariances[j], z, alpha, beta)
        self.absorbed += 1
        self.updates_since_refresh += 1
        if self.updates_since_refresh >= refresh_interval or self.absorbed >= freeze_after:
            self.refresh_frame()
            self.refresh_factors(reliable_nspp)
            centre_d2, nll, _ = self.scores(x, xx)
        return int(nll.argmin()), centre_d2, nll

    # -- lazy refresh -------------------------------------------------------------------
    def refresh_frame(self) -> None:
        """Recompute ``c_bar`` and ``M`` from the centres; carry ``zbar_i`` and ``Gamma_i`` over."""
        old_basis = self.basis.copy()
        self._set_frame(self.centres.copy())
        rotation = self.basis.T @ old_basis
        covariances = np.einsum("ab,mbc,dc->mad", rotation, self.covariances, rotation)
        self.covariances = 0.5 * (covariances + np.swapaxes(covariances, 1, 2))
        self.updates_since_refresh = 0

    def refresh_factors(self, reliable_nspp: float) -> None:
        """Recompute the SDNLL whiteners ``A_i``, ``h_i`` and offsets from the statistics."""
        m, d = self.n_clusters, self.subspace_dim
        if d == 0:
            self.whiteners, self.half_logdets = np.zeros((m, 0, 0)), np.zeros(m)
        else:
            routing = routing_covariances(self.covariances, self.cov_counts, reliable_nspp)
            self.whiteners, self.half_logdets = whitening_factors(routing)
        self._set_whitened_rows()
        anchors = self.projected_mean + self.z_centres
        self.offsets = np.einsum("mij,mj->mi", self.whiteners, anchors).reshape(m * d)

    # -- internals ----------------------------------------------------------------------
    def _set_frame(self, centres: np.ndarray) -> None:
        """Set the centres, and the frame (c_bar, M, M^T c_bar, zbar_i) they define."""
        m, dim = centres.shape
        frame_mean = weighted_centre(centres, self.counts.astype(np.float64))
        basis = discriminant_basis(centres - frame_mean, max_rank=m - 1)
        d = basis.shape[1]
        if self.rows.shape != (m + m * d + d, dim):
            self.rows = np.zeros((m + m * d + d, dim))
        self.rows[:m] = centres
        self.rows[m + m * d :] = basis.T
        self.centre_sq_norms = np.array([row @ row for row in self.centres])
        self.frame_mean = frame_mean
        self.projected_mean = self.rows[m + m * d :] @ frame_mean
        self.z_centres = (centres - frame_mean) @ basis

    def _set_whitened_rows(self) -> None:
        m, d = self.whiteners.shape[:2]
        self.rows[m : m + m * d] = self.whiteners.reshape(m * d, d) @ self.rows[m + m * d :]


class Leaf:
    """Prototypes in one float32 array, grown by doubling up to ``max_rows``.

    Attributes
    ----------
    vectors : (allocated, D) float32
        rows ``[:size]`` are the prototypes.
    sq_norms : (allocated,) float32
        ``|p|^2`` of each row (see :func:`squared_norm`).
    ids : (allocated,) int64
        prototype id of each row.
    size
        number of prototypes held.
    """

    __slots__ = ("vectors", "sq_norms", "ids", "size", "max_rows", "_products")

    #: Rows allocated for a new, empty leaf; doubled when full.
    INITIAL_ROWS = 16

    def __init__(self, dim: int, max_rows: int, rows: int = INITIAL_ROWS) -> None:
        """An empty leaf for D = ``dim`` with room for ``rows`` (grows up to ``max_rows``,
        the leaf capacity plus the one prototype that triggers a spawn)."""
        self.max_rows = int(max_rows)
        rows = max(min(int(rows), self.max_rows), 1)
        self.vectors = np.zeros((rows, dim), dtype=np.float32)
        self.sq_norms = np.zeros(rows, dtype=np.float32)
        self.ids = np.zeros(rows, dtype=np.int64)
        self._products = np.zeros(rows, dtype=np.float32)
        self.size = 0

    @classmethod
    def holding(cls, vectors: np.ndarray, sq_norms: np.ndarray, ids: np.ndarray, max_rows: int) -> Leaf:
        """A leaf holding the given rows: vectors (p, D) float32, sq_norms (p,) float32, ids (p,)."""
        p = len(ids)
        leaf = cls(vectors.shape[1], max_rows=max(max_rows, p), rows=max(p, cls.INITIAL_ROWS))
        leaf.vectors[:p] = vectors
        leaf.sq_norms[:p] = sq_norms
        leaf.ids[:p] = ids
        leaf.size = p
        return leaf

    def append(self, vector: np.ndarray, sq_norm: np.float32, prototype_id: int) -> int:
        """Add a prototype (float32 (D,)) with its cached ``|p|^2``; returns its row."""
        if self.size == len(self.ids):
            self._grow()
        row = self.size
        self.vectors[row] = vector
        self.sq_norms[row] = sq_norm
        self.ids[row] = prototype_id
        self.size += 1
        return row

    def nearest(self, x32: np.ndarray) -> tuple[int, float]:
        """``(row, |p|^2 - 2 p.x)`` of the prototype nearest to ``x32`` (D,) float32.

        The value plus ``|x|^2`` is the squared distance in float32 arithmetic; callers
        recompute the winner's exact distance. The leaf must not be empty.
        """
        size = self.size
        products = self._products[:size]
        np.dot(self.vectors[:size], x32, out=products)
        products *= np.float32(-2.0)
        products += self.sq_norms[:size]
        row = int(np.argmin(products))
        return row, float(products[row])

    def _grow(self) -> None:
        allocated = len(self.ids)
        rows = min(2 * allocated, self.max_rows) if allocated < self.max_rows else 2 * allocated
        vectors = np.zeros((rows, self.vectors.shape[1]), dtype=np.float32)
        vectors[: self.size] = self.vectors[: self.size]
        sq_norms = np.zeros(rows, dtype=np.float32)
        sq_norms[: self.size] = self.sq_norms[: self.size]
        ids = np.zeros(rows, dtype=np.int64)
        ids[: self.size] = self.ids[: self.size]
        self.vectors, self.sq_norms, self.ids = vectors, sq_norms, ids
        self._products = np.zeros(rows, dtype=np.float32)


def squared_norm(vector32: np.ndarray) -> np.float32:
    """``|v|^2`` of a float32 prototype (D,), summed in float64 and rounded to float32."""
    v = vector32.astype(np.float64)
    return np.float32(v @ v)
