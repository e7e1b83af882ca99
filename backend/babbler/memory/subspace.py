"""The discriminating subspace of an IHDR node: the span of its cluster centres.

Hwang & Weng (PAMI 2000, §3) and Weng & Hwang (TNN 2007, §III-B) route each sample in
the most discriminating feature (MDF) subspace of a node: the span of the scatter
vectors ``s_i = c_i - c_bar`` of its m cluster centres around their count-weighted mean
``c_bar = sum_i n_i c_i / n``. Because ``sum_i n_i s_i = 0`` the span has at most m - 1
dimensions. With many more input dimensions than samples the within-class scatter is
singular in the full space, and the span of the centres is where Fisher's directions lie
when the within-class scatter is isotropic.

The basis is orthonormalised by Gram-Schmidt (the papers' GSO). We pivot on the largest
remaining residual (QR with column pivoting, Businger & Golub 1965) and orthogonalise
twice ("twice is enough", Giraud et al., Numer. Math. 101, 2005), so the result is
orthonormal to rounding even for nearly collinear centres. A residual below
``tolerance * max_i |s_i|`` counts as linearly dependent and adds no column: duplicated
or collinear centres give fewer columns, never NaN.
"""

from __future__ import annotations

import numpy as np

#: Relative size below which a Gram-Schmidt residual counts as zero. Far above float64
#: rounding (1e-16 relative) and far below any real spread between cluster centres.
RANK_TOLERANCE = 1e-10


def weighted_centre(centres: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """``c_bar = sum_i n_i c_i / sum_i n_i``: centres (m, D) float64, counts (m,) > 0 -> (D,)."""
    weights = counts / counts.sum()
    return weights @ centres


def discriminant_basis(
    scatter: np.ndarray, max_rank: int | None = None, tolerance: float = RANK_TOLERANCE
) -> np.ndarray:
    """Orthonormal basis of the span of the rows of ``scatter``.

    Parameters
    ----------
    scatter : (m, D) float64
        the scatter vectors ``s_i = c_i - c_bar`` as rows.
    max_rank
        at most this many columns (``m - 1`` for scatter around a weighted mean,
        whose last residual is rounding noise). Default ``m``.
    tolerance
        relative residual below which a vector is treated as dependent.

    Returns
    -------
    (D, d) float64
        with orthonormal columns, ``0 <= d <= min(max_rank, D)``.
    """
    if max_rank is None:
        max_rank = scatter.shape[0]
    residuals = np.array(scatter, dtype=np.float64, copy=True)
    norms = np.sqrt(np.einsum("ij,ij->i", residuals, residuals))
    scale = norms.max(initial=0.0)
    columns: list[np.ndarray] = []
    if scale == 0.0 or not np.isfinite(scale):
        return np.zeros((scatter.shape[1], 0))
    remaining = list(range(residuals.shape[0]))
    while remaining and len(columns) < max_rank:
        pivot = max(remaining, key=lambda i: (norms[i], -i))
        if norms[pivot] <= tolerance * scale:
            break
        remaining.remove(pivot)
        vector = residuals[pivot]
        for _ in range(2):
            for column in columns:
                vector -= (column @ vector) * column
        length = np.sqrt(vector @ vector)
        if length <= tolerance * scale:
            continue
        column = vector / length
        columns.append(column)
        for i in remaining:
            residuals[i] -= (column @ residuals[i]) * column
            norms[i] = np.sqrt(residuals[i] @ residuals[i])
    if not columns:
        return np.zeros((scatter.shape[1], 0))
    return np.stack(columns, axis=1)
