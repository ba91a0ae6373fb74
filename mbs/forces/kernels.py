"""Compiled kernels of the force elements: measures with their gradients, rates, scatter.

The same formulas as mbs.forces.base (numpy reference): translation measures
``u_i^a . (r_b - r_a)`` and rotation measures ``theta_x = z_a . y_b, theta_y = x_a . z_b,
theta_z = y_a . x_b`` with exact gradients from the marker Jacobians (mbs.bodies.MarkerStates).
"""

from __future__ import annotations

import numpy as np

from mbs.jit import njit

# (axis of a, axis of b) of the rotation measures
_RA = (2, 0, 1)
_RB = (1, 2, 0)


@njit
def bushing_measures(pos: np.ndarray, axes: np.ndarray, Jr: np.ndarray, Jax: np.ndarray, ia: np.ndarray,
                     ib: np.ndarray, rotations: bool, R0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (N, 3 or 6), gradients on a's and b's columns (N, 3 or 6, W); R0 (N, 3, 3) the rest
    relative rotations A_a0^T A_b0 (read with ``rotations`` only)."""
    N = ia.size
    W = Jr.shape[2]
    nm = 6 if rotations else 3
    m = np.zeros((N, nm))
    ga = np.zeros((N, nm, W))
    gb = np.zeros((N, nm, W))
    ra = (2, 0, 1)
    rb = (1, 2, 0)
    wb = np.zeros((3, 3))  # b's axes turned back by R0: wb[:, j] = sum_k axes_b[:, k] R0[j, k]
    Jwb = np.zeros((3, 3, W))  # their gradients, Jwb[j] = sum_k R0[j, k] Jax_b[k]
    for n in range(N):
        a = ia[n]
        b = ib[n]
        d0 = pos[b, 0] - pos[a, 0]
        d1 = pos[b, 1] - pos[a, 1]
        d2 = pos[b, 2] - pos[a, 2]
        for i in range(3):
            u0, u1, u2 = axes[a, 0, i], axes[a, 1, i], axes[a, 2, i]
            m[n, i] = u0 * d0 + u1 * d1 + u2 * d2
            for c in range(W):
                ga[n, i, c] = (d0 * Jax[a, i, 0, c] + d1 * Jax[a, i, 1, c] + d2 * Jax[a, i, 2, c]
                               - (u0 * Jr[a, 0, c] + u1 * Jr[a, 1, c] + u2 * Jr[a, 2, c]))
                gb[n, i, c] = u0 * Jr[b, 0, c] + u1 * Jr[b, 1, c] + u2 * Jr[b, 2, c]
        if rotations:
            for j in range(3):
                for comp in range(3):
                    wb[comp, j] = (axes[b, comp, 0] * R0[n, j, 0] + axes[b, comp, 1] * R0[n, j, 1]
                                   + axes[b, comp, 2] * R0[n, j, 2])
                    for c in range(W):
                        Jwb[j, comp, c] = (R0[n, j, 0] * Jax[b, 0, comp, c] + R0[n, j, 1] * Jax[b, 1, comp, c]
                                           + R0[n, j, 2] * Jax[b, 2, comp, c])
            # theta_r = (u_i . w_j - u_j . w_i) / 2: the skew part of A_a^T A_b R0^T (base.relative_rotation_measures)
            for r in range(3):
                i = ra[r]
                j = rb[r]
                ui0, ui1, ui2 = axes[a, 0, i], axes[a, 1, i], axes[a, 2, i]
                uj0, uj1, uj2 = axes[a, 0, j], axes[a, 1, j], axes[a, 2, j]
                wi0, wi1, wi2 = wb[0, i], wb[1, i], wb[2, i]
                wj0, wj1, wj2 = wb[0, j], wb[1, j], wb[2, j]
                m[n, 3 + r] = 0.5 * ((ui0 * wj0 + ui1 * wj1 + ui2 * wj2) - (uj0 * wi0 + uj1 * wi1 + uj2 * wi2))
                for c in range(W):
                    ga[n, 3 + r, c] = 0.5 * ((wj0 * Jax[a, i, 0, c] + wj1 * Jax[a, i, 1, c] + wj2 * Jax[a, i, 2, c])
                                             - (wi0 * Jax[a, j, 0, c] + wi1 * Jax[a, j, 1, c] + wi2 * Jax[a, j, 2, c]))
                    gb[n, 3 + r, c] = 0.5 * ((ui0 * Jwb[j, 0, c] + ui1 * Jwb[j, 1, c] + ui2 * Jwb[j, 2, c])
                                             - (uj0 * Jwb[i, 0, c] + uj1 * Jwb[i, 1, c] + uj2 * Jwb[i, 2, c]))
    return m, ga, gb


@njit
def point_axis_measures(pos: np.ndarray, axes: np.ndarray, Jr: np.ndarray, Jax: np.ndarray, ia: np.ndarray,
                        ib: np.ndarray, axis: np.ndarray, sign: np.ndarray, offset: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (N,) = s u_a . (r_b + A_b o - r_a) (u_a: axis ``axis`` of a, o (N, 3) in b's axes, s the
    sign) and its gradients (N, W) on a's and b's columns (the rail-seat elements)."""
    N = ia.size
    W = Jr.shape[2]
    m = np.zeros(N)
    ga = np.zeros((N, W))
    gb = np.zeros((N, W))
    for n in range(N):
        a = ia[n]
        b = ib[n]
        k = axis[n]
        s = sign[n]
        o0, o1, o2 = offset[n, 0], offset[n, 1], offset[n, 2]
        d = np.empty(3)
        for c in range(3):
            d[c] = pos[b, c] + axes[b, c, 0] * o0 + axes[b, c, 1] * o1 + axes[b, c, 2] * o2 - pos[a, c]
        u0, u1, u2 = axes[a, 0, k], axes[a, 1, k], axes[a, 2, k]
        m[n] = s * (u0 * d[0] + u1 * d[1] + u2 * d[2])
        for w in range(W):
            acc_b = 0.0
            acc_a = 0.0
            for c in range(3):
                uc = axes[a, c, k]
                acc_b += uc * (Jr[b, c, w] + o0 * Jax[b, 0, c, w] + o1 * Jax[b, 1, c, w] + o2 * Jax[b, 2, c, w])
                acc_a += d[c] * Jax[a, k, c, w] - uc * Jr[a, c, w]
            gb[n, w] = s * acc_b
            ga[n, w] = s * acc_a
    return m, ga, gb


@njit
def distance_measures(pos: np.ndarray, Jr: np.ndarray, ia: np.ndarray, ib: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """l (N,) = |r_b - r_a| and its gradients (N, 1, W) on a's and b's columns."""
    N = ia.size
    W = Jr.shape[2]
    length = np.zeros(N)
    ga = np.zeros((N, 1, W))
    gb = np.zeros((N, 1, W))
    for n in range(N):
        a = ia[n]
        b = ib[n]
        d0 = pos[b, 0] - pos[a, 0]
        d1 = pos[b, 1] - pos[a, 1]
        d2 = pos[b, 2] - pos[a, 2]
        L = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        length[n] = L
        if L == 0.0:
            continue
        n0, n1, n2 = d0 / L, d1 / L, d2 / L
        for c in range(W):
            ga[n, 0, c] = -(n0 * Jr[a, 0, c] + n1 * Jr[a, 1, c] + n2 * Jr[a, 2, c])
            gb[n, 0, c] = n0 * Jr[b, 0, c] + n1 * Jr[b, 1, c] + n2 * Jr[b, 2, c]
    return length, ga, gb


@njit
def measure_rates(ga: np.ndarray, gb: np.ndarray, cols: np.ndarray, ia: np.ndarray, ib: np.ndarray,
                  v: np.ndarray) -> np.ndarray:
    """(N, nm) m_dot = ga . v[cols_a] + gb . v[cols_b]."""
    N, nm, W = ga.shape
    out = np.zeros((N, nm))
    for n in range(N):
        a = ia[n]
        b = ib[n]
        for i in range(nm):
            s = 0.0
            for c in range(W):
                s += ga[n, i, c] * v[cols[a, c]] + gb[n, i, c] * v[cols[b, c]]
            out[n, i] = s
    return out


@njit
def scatter_forces(f: np.ndarray, ga: np.ndarray, gb: np.ndarray, cols: np.ndarray, ia: np.ndarray,
                   ib: np.ndarray, n_v: int, sign: float) -> np.ndarray:
    """(n_v,) Q = sign * sum_n sum_m f[n, m] (ga[n, m] at a's columns + gb[n, m] at b's columns)."""
    N, nm, W = ga.shape
    Q = np.zeros(n_v)
    for n in range(N):
        a = ia[n]
        b = ib[n]
        for c in range(W):
            sa = 0.0
            sb = 0.0
            for i in range(nm):
                sa += f[n, i] * ga[n, i, c]
                sb += f[n, i] * gb[n, i, c]
            Q[cols[a, c]] += sign * sa
            Q[cols[b, c]] += sign * sb
    return Q
