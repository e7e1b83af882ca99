"""Principal component analysis of the robot's actions (thesis Fig. 6.6), by a plain SVD.

The thesis reduces the ten HL controls to two dimensions to draw the search trajectory;
here the reduction is fitted on every action the robot uttered, in the unit action box, so
its axes are the directions along which the robot's babbling actually varied.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from babbler.errors import InvalidInput

__all__ = ["PCA", "fit_pca"]


@dataclass(frozen=True)
class PCA:
    """A fitted linear projection.

    Attributes:
        mean: (d,) the mean of the fitted points.
        components: (k, d) orthonormal rows, in order of decreasing variance; each row's
            largest-magnitude loading is positive, so the axes do not flip between runs.
        explained_variance: (k,) variance of the points along each component (ddof = 1;
            zeros for a single point).
        explained_ratio: (k,) ``explained_variance`` over the points' total variance (zeros
            when the points do not vary).
    """

    mean: np.ndarray
    components: np.ndarray
    explained_variance: np.ndarray
    explained_ratio: np.ndarray

    def project(self, points: np.ndarray) -> np.ndarray:
        """(..., k) coordinates of ``points`` (..., d) on the components."""
        return (np.asarray(points, dtype=np.float64) - self.mean) @ self.components.T


def fit_pca(points: np.ndarray, *, n_components: int = 2) -> PCA:
    """Fit a :class:`PCA` to ``points``.

    Args:
        points: (n, d) finite values, n >= 1.
        n_components: k, 1 <= k <= d.

    Raises:
        ValueError: ``points`` is not a finite, non-empty 2-D array, or ``n_components`` is out of range.
    """
    x = np.asarray(points, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] == 0 or not np.all(np.isfinite(x)):
        raise InvalidInput(f"points must be a finite (n, d) array with n >= 1, got shape {x.shape}")
    n, d = x.shape
    if not 1 <= n_components <= d:
        raise InvalidInput(f"n_components must be between 1 and {d}, got {n_components}")
    mean = x.mean(axis=0)
    # full_matrices: vt is (d, d) even when n < d, so there are always k orthonormal directions.
    _, singular, vt = np.linalg.svd(x - mean, full_matrices=True)
    components = vt[:n_components].copy()
    signs = np.sign(components[np.arange(n_components), np.argmax(np.abs(components), axis=1)])
    components *= np.where(signs == 0, 1.0, signs)[:, None]
    variance = np.zeros(d)
    variance[: len(singular)] = singular**2 / max(n - 1, 1)
    total = variance.sum()
    ratio = variance / total if total > 0 else np.zeros(d)
    return PCA(mean, components, variance[:n_components], ratio[:n_components])
