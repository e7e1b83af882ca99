"""The size-dependent negative log-likelihood (SDNLL) that routes samples inside a node.

Hwang & Weng (PAMI 2000, §4) and Weng & Hwang (TNN 2007, §IV) score cluster i of a node,
for a sample projected into the node's d-dimensional subspace as ``z``, by a Gaussian
negative log-likelihood (the constant ``(d/2) ln 2 pi`` dropped, as it is the same for
every cluster of a node)::

    L_i(z) = 1/2 (z - zbar_i)^T W_i^{-1} (z - zbar_i) + 1/2 ln |W_i|
    W_i    = w_e rho^2 I + w_m S_w + w_g Gamma_i        (+ eps rho^2 I for safety)

``Gamma_i`` is cluster i's covariance in the subspace and ``S_w = sum_i n_i Gamma_i / n``
the pooled within-cluster scatter. With few samples only the isotropic (Euclidean) term
is trustworthy, with more the pooled Mahalanobis term, with many the per-cluster
Gaussian. The blend weights follow the number of samples per scalar parameter (NSPP) of
each estimate, capped at ``n_s`` ("reliable enough") for the first two terms::

    b_e   = min((n - 1) d, n_s)                 1 parameter (rho^2), (n - 1) d scalars
    b_m   = min(max(2 (n - m) / (d + 1), 0), n_s)   d(d+1)/2 parameters, (n - m) d scalars
    b_g,i = max(2 (n_i - 1) / (d + 1), 0)        d(d+1)/2 parameters, (n_i - 1) d scalars
    w_*   = b_* / (b_e + b_m + b_g,i);  all b = 0 (n <= 1) -> pure Euclidean

With m = q clusters of equal size n/q and d = q - 1 these are exactly the spec's
``(n-1)(q-1)``, ``2(n-q)/q`` and ``2(n-q)/q^2`` (docs ihdr.md §2.5, read in a public C#
port); writing them per cluster (``n_i``) and per actual subspace dimension ``d``
handles unbalanced clusters and rank-deficient nodes. ``rho^2 = trace(S_w) / d`` is the
isotropic noise level matched to the data (the spec's suggestion), 1.0 when ``S_w = 0``
(then every ``W_i`` is isotropic and equal, and any positive value gives the same
Euclidean ordering).

The factors are precomputed per node: ``W_i = C_i C_i^T`` (Cholesky), the whitener
``A_i = C_i^{-1}`` (a solve against I, well conditioned since ``W_i >= w_e rho^2 I``) and
``h_i = 1/2 ln |W_i| = sum log diag C_i``, so that ``L_i(z) = 1/2 |A_i (z - zbar_i)|^2 + h_i``.
"""

from __future__ import annotations

import numpy as np

#: Regulariser added to every W_i, relative to rho^2: keeps the Cholesky factorisation
#: safe when a covariance is singular, far too small to change any ordering.
RELATIVE_RIDGE = 1e-9


def blend_weights(cov_counts: np.ndarray, dim: int, reliable_nspp: float) -> np.ndarray:
    """The SDNLL blend weights of each cluster of a node.

    Parameters
    ----------
    cov_counts : (m,)
        samples that informed each cluster's covariance (``n_i``).
    dim
        subspace dimension d >= 1.
    reliable_nspp
        ``n_s``, the NSPP at which an estimate counts as reliable.

    Returns
    -------
    (m, 3) float64
        Columns ``w_e, w_m, w_g``; every row sums to 1.
    """
    counts = np.asarray(cov_counts, dtype=np.float64)
    total = counts.sum()
    n_clusters = counts.shape[0]
    b_e = min(max((total - 1.0) * dim, 0.0), reliable_nspp)
    b_m = min(max(2.0 * (total - n_clusters) / (dim + 1), 0.0), reliable_nspp)
    b_g = np.maximum(2.0 * (counts - 1.0) / (dim + 1), 0.0)
    raw = np.empty((n_clusters, 3))
    raw[:, 0] = b_e
    raw[:, 1] = b_m
    raw[:, 2] = b_g
    sums = raw.sum(axis=1)
    euclidean_only = sums <= 0.0
    raw[euclidean_only] = (1.0, 0.0, 0.0)
    sums[euclidean_only] = 1.0
    return raw / sums[:, None]


def routing_covariances(
    covariances: np.ndarray, cov_counts: np.ndarray, reliable_nspp: float
) -> np.ndarray:
    """The SDNLL matrices ``W_i`` of a node.

    Parameters
    ----------
    covariances : (m, d, d)
        the clusters' ``Gamma_i`` in the node subspace, d >= 1.
    cov_counts : (m,)
        their sample counts ``n_i``.
    reliable_nspp
        ``n_s``.

    Returns
    -------
    (m, d, d) float64
        Symmetric positive definite.
    """
    n_clusters, dim, _ = covariances.shape
    counts = np.asarray(cov_counts, dtype=np.float64)
    total = counts.sum()
    pooled = np.tensordot(counts / total, covariances, axes=1) if total > 0 else np.zeros((dim, dim))
    rho2 = np.trace(pooled) / dim
    if not rho2 > np.finfo(np.float64).tiny:
        rho2 = 1.0
    weights = blend_weights(counts, dim, reliable_nspp)
    eye = np.eye(dim)
    result = (
        (weights[:, 0, None, None] + RELATIVE_RIDGE) * rho2 * eye
        + weights[:, 1, None, None] * pooled
        + weights[:, 2, None, None] * covariances
    )
    return 0.5 * (result + np.swapaxes(result, 1, 2))


def whitening_factors(routing: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(A, h)`` with ``A_i = chol(W_i)^{-1}`` (m, d, d) and ``h_i = 1/2 ln |W_i|`` (m,)."""
    factors = np.linalg.cholesky(routing)
    identity = np.broadcast_to(np.eye(routing.shape[1]), routing.shape)
    whiteners = np.linalg.solve(factors, identity)
    half_logdets = np.log(np.diagonal(factors, axis1=1, axis2=2)).sum(axis=1)
    return whiteners, half_logdets


def sdnll(z: np.ndarray, centres: np.ndarray, whiteners: np.ndarray, half_logdets: np.ndarray) -> np.ndarray:
    """``L_i(z)`` for every cluster: z (d,), centres ``zbar`` (m, d), factors of
    :func:`whitening_factors` -> (m,). Smaller is more likely."""
    whitened = np.einsum("mij,mj->mi", whiteners, z - centres)
    return 0.5 * np.einsum("mi,mi->m", whitened, whitened) + half_logdets
