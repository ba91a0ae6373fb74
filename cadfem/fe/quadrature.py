"""Gauss-Legendre quadrature on the reference hexahedron [-1, 1]^3."""

from __future__ import annotations

from functools import cache

import numpy as np


@cache
def _gauss_hex(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    xi, eta, zeta = np.meshgrid(x, x, x, indexing="ij")
    wi, wj, wk = np.meshgrid(w, w, w, indexing="ij")
    points = np.column_stack([xi.ravel(), eta.ravel(), zeta.ravel()])
    weights = (wi * wj * wk).ravel()
    points.setflags(write=False)
    weights.setflags(write=False)
    return points, weights


def gauss_hex(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Tensor-product Gauss rule with ``n`` points per direction.

    Returns
    -------
    points : (n**3, 3) reference coordinates (xi, eta, zeta)
    weights : (n**3,) weights, summing to 8 (the reference volume)
    """
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"quadrature order must be a positive integer, got {n!r}")
    return _gauss_hex(int(n))
