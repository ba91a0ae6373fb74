"""Analytic tangent stiffness of force elements from their measure gradients, in dense blocks.

A force set whose element forces f (N, m) depend on measures mu (N, m) between markers a and b,
with gradients g_a, g_b = d mu / d v (N, m, W) on the markers' gradient columns, has the tangent
(the curvature of the measures times the forces left out: exact where the forces vanish)

    K = -dQ/dv = sum_e G_e^T D_e G_e,     D = df/dmu (N, m, m),  G_e = [g_a on a's columns, g_b on b's]

A marker's gradient columns are one contiguous run (its body's velocities, then padding: see
:func:`marker_spans`), so elements of the same pair of runs add dense blocks over those runs only.
The rail-seat elements (one scalar measure each, m = 1) and the bushings (m = 6) share this.
"""

from __future__ import annotations

import numpy as np

from cadfem.errors import SolverError


def marker_spans(cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(first column (K,), run length (K,)) of every marker's gradient columns ``cols`` (K, W): the
    leading run c0, c0 + 1, ... that every body writes (the rest is padding, 0); a ground marker
    (all columns 0, zero gradients) has length 0. Bodies have >= 2 velocities."""
    steps = np.diff(cols, axis=1) != 1
    w = np.where(steps.any(axis=1), np.argmax(steps, axis=1) + 1, cols.shape[1])
    ground = (cols[:, 0] == 0) & ((cols[:, 1] == 0) if cols.shape[1] > 1 else True)
    return cols[:, 0].copy(), np.where(ground, 0, w).astype(np.int64)


def block_tangent(cols: np.ndarray, ia: np.ndarray, ib: np.ndarray, ga: np.ndarray, gb: np.ndarray,
                  D: np.ndarray, n_v: int) -> np.ndarray:
    """(n_v, n_v) sum over elements of G^T D G (module docstring).

    cols : (K, W) every marker's gradient columns (MarkerStates.cols); ia, ib : (N,) marker indices
    ga, gb : (N, m, W) measure gradients on a's and b's columns; D : (N, m, m) force rates
    """
    K = np.zeros((n_v, n_v))
    c0, w = marker_spans(cols)
    key = np.stack([c0[ia], w[ia], c0[ib], w[ib]], axis=1)
    pairs, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    for j, (a0, wa, b0, wb) in enumerate(pairs):  # one pass per pair of bodies, not per element
        sel = np.nonzero(inverse == j)[0]
        Ga, Gb, Dj = ga[sel, :, :wa], gb[sel, :, :wb], D[sel]
        sa, sb = slice(a0, a0 + wa), slice(b0, b0 + wb)
        if (a0, wa) == (b0, wb):  # both markers on the same body
            G = Ga + Gb
            K[sa, sa] += _gtdg(G, Dj, G)
            continue
        if a0 < b0 + wb and b0 < a0 + wa:
            raise SolverError(f"force elements: marker column runs {a0}+{wa} and {b0}+{wb} overlap")
        K[sa, sa] += _gtdg(Ga, Dj, Ga)
        K[sb, sb] += _gtdg(Gb, Dj, Gb)
        K[sa, sb] += _gtdg(Ga, Dj, Gb)
        K[sb, sa] += _gtdg(Gb, Dj, Ga)
    return K


def _gtdg(Ga: np.ndarray, D: np.ndarray, Gb: np.ndarray) -> np.ndarray:
    """(wa, wb) sum_n Ga_n^T D_n Gb_n for Ga (n, m, wa), D (n, m, m), Gb (n, m, wb): one matrix product."""
    n, m, wa = Ga.shape
    DG = np.einsum("nij,njb->nib", D, Gb) if m > 1 else D[:, :, :1] * Gb
    return Ga.reshape(n * m, wa).T @ DG.reshape(n * m, -1)
