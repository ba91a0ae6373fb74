"""Compiled evaluation of all constraint equations (formulas of mbs.joints.constraints)."""

from __future__ import annotations

import numpy as np

from mbs.jit import njit


@njit
def constraint_values(pos: np.ndarray, axes: np.ndarray, Jr: np.ndarray, Jax: np.ndarray, cols: np.ndarray,
                      rows_T: np.ndarray, T_ia: np.ndarray, T_ib: np.ndarray, T_axis: np.ndarray, p: np.ndarray,
                      rows_R: np.ndarray, R_ia: np.ndarray, R_ib: np.ndarray, R_beta: np.ndarray, c: np.ndarray,
                      n_c: int, n_v: int, want_G: bool) -> tuple[np.ndarray, np.ndarray]:
    """Phi (n_c,) and G (n_c, n_v) (zeros (0, 0) when want_G is False)."""
    phi = np.zeros(n_c)
    G = np.zeros((n_c, n_v)) if want_G else np.zeros((0, 0))
    W = Jr.shape[2]
    for e in range(rows_T.size):
        r = rows_T[e]
        a = T_ia[e]
        b = T_ib[e]
        i = T_axis[e]
        d0 = pos[b, 0] - pos[a, 0]
        d1 = pos[b, 1] - pos[a, 1]
        d2 = pos[b, 2] - pos[a, 2]
        u0, u1, u2 = axes[a, 0, i], axes[a, 1, i], axes[a, 2, i]
        phi[r] = u0 * d0 + u1 * d1 + u2 * d2 - p[e]
        if want_G:
            for k in range(W):
                G[r, cols[a, k]] += (d0 * Jax[a, i, 0, k] + d1 * Jax[a, i, 1, k] + d2 * Jax[a, i, 2, k]
                                     - (u0 * Jr[a, 0, k] + u1 * Jr[a, 1, k] + u2 * Jr[a, 2, k]))
                G[r, cols[b, k]] += u0 * Jr[b, 0, k] + u1 * Jr[b, 1, k] + u2 * Jr[b, 2, k]
    for e in range(rows_R.size):
        r = rows_R[e]
        a = R_ia[e]
        b = R_ib[e]
        bt = R_beta[e]
        ua = np.zeros(3)
        for j in range(3):
            for m in range(3):
                ua[m] += c[e, j] * axes[a, m, j]
        w0, w1, w2 = axes[b, 0, bt], axes[b, 1, bt], axes[b, 2, bt]
        phi[r] = ua[0] * w0 + ua[1] * w1 + ua[2] * w2
        if want_G:
            for k in range(W):
                s = 0.0
                for j in range(3):
                    s += c[e, j] * (w0 * Jax[a, j, 0, k] + w1 * Jax[a, j, 1, k] + w2 * Jax[a, j, 2, k])
                G[r, cols[a, k]] += s
                G[r, cols[b, k]] += ua[0] * Jax[b, bt, 0, k] + ua[1] * Jax[b, bt, 1, k] + ua[2] * Jax[b, bt, 2, k]
    return phi, G
