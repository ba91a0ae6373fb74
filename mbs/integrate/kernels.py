"""Helpers of the Newton iteration: compiled for dense matrices (one call instead of a dozen small
numpy calls), numpy for sparse ones."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from mbs.jit import njit


@njit
def newton_residual(M: np.ndarray, vdot: np.ndarray, Q: np.ndarray, G: np.ndarray, lam: np.ndarray,
                    phi: np.ndarray) -> tuple[np.ndarray, float, float, float, float]:
    """r = M v_dot - Q + G^T lambda (n_v,), max|r|, max|M v_dot|, max|G^T lambda|, max|phi|."""
    n = vdot.size
    nc = lam.size
    r = np.empty(n)
    rmax = 0.0
    mvmax = 0.0
    glmax = 0.0
    for i in range(n):
        mv = 0.0
        for j in range(n):
            mv += M[i, j] * vdot[j]
        gl = 0.0
        for k in range(nc):
            gl += G[k, i] * lam[k]
        ri = mv - Q[i] + gl
        r[i] = ri
        rmax = max(rmax, abs(ri))
        mvmax = max(mvmax, abs(mv))
        glmax = max(glmax, abs(gl))
    cmax = 0.0
    for k in range(nc):
        cmax = max(cmax, abs(phi[k]))
    return r, rmax, mvmax, glmax, cmax


def newton_residual_sparse(M: sp.csr_matrix, vdot: np.ndarray, Q: np.ndarray, G: np.ndarray, lam: np.ndarray,
                           phi: np.ndarray) -> tuple[np.ndarray, float, float, float, float]:
    """:func:`newton_residual` for a CSR mass matrix M (numpy: the products are sparse)."""
    mv = M @ vdot
    gl = G.T @ lam if lam.size else np.zeros_like(mv)
    r = mv - Q + gl

    def amax(a: np.ndarray) -> float:
        return float(np.abs(a).max()) if a.size else 0.0

    return r, amax(r), amax(mv), amax(gl), amax(phi)


@njit
def iteration_matrix(M: np.ndarray, C: np.ndarray, K: np.ndarray, G: np.ndarray, cC: float, cK: float,
                     cG: float) -> np.ndarray:
    """[[M + cC C + cK K, G^T], [cG G, 0]] ((n_v + n_c) square)."""
    n = M.shape[0]
    nc = G.shape[0]
    S = np.zeros((n + nc, n + nc))
    for i in range(n):
        for j in range(n):
            S[i, j] = M[i, j] + cC * C[i, j] + cK * K[i, j]
    for k in range(nc):
        for j in range(n):
            S[j, n + k] = G[k, j]
            S[n + k, j] = cG * G[k, j]
    return S


@njit
def rigid_forces(v: np.ndarray, m: np.ndarray, J: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """(6 n,) per body [m g; -omega x J omega] for v (6 n,), masses (n,), inertias (n, 3, 3)."""
    nb = m.size
    out = np.empty(6 * nb)
    for b in range(nb):
        w0, w1, w2 = v[6 * b + 3], v[6 * b + 4], v[6 * b + 5]
        h0 = J[b, 0, 0] * w0 + J[b, 0, 1] * w1 + J[b, 0, 2] * w2
        h1 = J[b, 1, 0] * w0 + J[b, 1, 1] * w1 + J[b, 1, 2] * w2
        h2 = J[b, 2, 0] * w0 + J[b, 2, 1] * w1 + J[b, 2, 2] * w2
        out[6 * b] = m[b] * gravity[0]
        out[6 * b + 1] = m[b] * gravity[1]
        out[6 * b + 2] = m[b] * gravity[2]
        out[6 * b + 3] = -(w1 * h2 - w2 * h1)
        out[6 * b + 4] = -(w2 * h0 - w0 * h2)
        out[6 * b + 5] = -(w0 * h1 - w1 * h0)
    return out
