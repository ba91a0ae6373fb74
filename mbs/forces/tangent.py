"""Analytic tangent stiffness of force elements from their measure gradients, in dense blocks.

A force set whose element forces f (N, m) depend on measures mu (N, m) between markers a and b,
with gradients g_a, g_b = d mu / d v (N, m, W) on the markers' gradient columns, has the tangent
(the curvature of the measures times the forces left out: exact where the forces vanish)

    K = -dQ/dv = sum_e G_e^T D_e G_e,     D = df/dmu (N, m, m),  G_e = [g_a on a's columns, g_b on b's]

A marker's gradient columns are one contiguous run (its body's velocities, then padding: see
:func:`marker_spans`), so elements of the same pair of runs add dense blocks over those runs only.
The rail-seat elements (one scalar measure each, m = 1) and the bushings (m = 6) share this.

``sparse=True`` gives the same sum as a SciPy CSR matrix: the blocks' entries listed and summed
(duplicates added), for systems of thousands of coordinates whose coupling is local (a rail of
cells: each body meets only its neighbours and its seats, docs/fastening.md "Rail from cells").
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cadfem.errors import SolverError

#: an (n, n) tangent: a dense array or a CSR matrix
Matrix = np.ndarray | sp.csr_matrix


class BlockSum:
    """A sum of dense blocks K[rows, cols] += B into an (n, n) matrix: a dense array, or (sparse)
    the blocks' entries kept and summed into a CSR matrix by :meth:`result`."""

    def __init__(self, n: int, sparse: bool = False) -> None:
        self.n = n
        self.sparse = sparse
        self._K = None if sparse else np.zeros((n, n))
        self._r: list[np.ndarray] = []
        self._c: list[np.ndarray] = []
        self._v: list[np.ndarray] = []

    def add(self, rows: slice, cols: slice, B: np.ndarray) -> None:
        """K[rows, cols] += B (len(rows), len(cols)) for slices rows and cols."""
        if not self.sparse:
            self._K[rows, cols] += B
            return
        r, c = np.arange(*rows.indices(self.n)), np.arange(*cols.indices(self.n))
        self._r.append(np.repeat(r, c.size))
        self._c.append(np.tile(c, r.size))
        self._v.append(np.asarray(B, dtype=np.float64).ravel())

    def column(self, rows: np.ndarray, j: int, values: np.ndarray) -> None:
        """K[rows, j] = values (len(rows),) for a column written once (a finite-difference column)."""
        if not self.sparse:
            self._K[rows, j] = values
            return
        self._r.append(np.asarray(rows))
        self._c.append(np.full(len(rows), j))
        self._v.append(np.asarray(values, dtype=np.float64))

    def result(self) -> Matrix:
        """The (n, n) sum: the dense array, or a CSR matrix (duplicates summed)."""
        if not self.sparse:
            return self._K
        if not self._v:
            return sp.csr_matrix((self.n, self.n))
        r, c, v = np.concatenate(self._r), np.concatenate(self._c), np.concatenate(self._v)
        return sp.csr_matrix((v, (r, c)), shape=(self.n, self.n))


def marker_spans(cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(first column (K,), run length (K,)) of every marker's gradient columns ``cols`` (K, W): the
    leading run c0, c0 + 1, ... that every body writes (the rest is padding, 0); a ground marker
    (all columns 0, zero gradients) has length 0. Bodies have >= 2 velocities."""
    steps = np.diff(cols, axis=1) != 1
    w = np.where(steps.any(axis=1), np.argmax(steps, axis=1) + 1, cols.shape[1])
    ground = (cols[:, 0] == 0) & ((cols[:, 1] == 0) if cols.shape[1] > 1 else True)
    return cols[:, 0].copy(), np.where(ground, 0, w).astype(np.int64)


def block_tangent(cols: np.ndarray, ia: np.ndarray, ib: np.ndarray, ga: np.ndarray, gb: np.ndarray,
                  D: np.ndarray, n_v: int, sparse: bool = False) -> Matrix:
    """(n_v, n_v) sum over elements of G^T D G (module docstring); ``sparse``: as a CSR matrix.

    cols : (K, W) every marker's gradient columns (MarkerStates.cols); ia, ib : (N,) marker indices
    ga, gb : (N, m, W) measure gradients on a's and b's columns; D : (N, m, m) force rates
    """
    K = BlockSum(n_v, sparse)
    c0, w = marker_spans(cols)
    key = np.stack([c0[ia], w[ia], c0[ib], w[ib]], axis=1)
    pairs, inverse = np.unique(key, axis=0, return_inverse=True)
    # the elements of each pair, from one sort (not a scan of all elements per pair: a long
    # chain has thousands of pairs)
    order = np.argsort(inverse.ravel(), kind="stable")
    members = np.split(order, np.cumsum(np.bincount(inverse.ravel(), minlength=len(pairs)))[:-1])
    for (a0, wa, b0, wb), sel in zip(pairs, members):  # one pass per pair of bodies, not per element
        Ga, Gb, Dj = ga[sel, :, :wa], gb[sel, :, :wb], D[sel]
        sa, sb = slice(a0, a0 + wa), slice(b0, b0 + wb)
        if (a0, wa) == (b0, wb):  # both markers on the same body
            G = Ga + Gb
            K.add(sa, sa, _gtdg(G, Dj, G))
            continue
        if a0 < b0 + wb and b0 < a0 + wa:
            raise SolverError(f"force elements: marker column runs {a0}+{wa} and {b0}+{wb} overlap")
        K.add(sa, sa, _gtdg(Ga, Dj, Ga))
        K.add(sb, sb, _gtdg(Gb, Dj, Gb))
        K.add(sa, sb, _gtdg(Ga, Dj, Gb))
        K.add(sb, sa, _gtdg(Gb, Dj, Ga))
    return K.result()


def _gtdg(Ga: np.ndarray, D: np.ndarray, Gb: np.ndarray) -> np.ndarray:
    """(wa, wb) sum_n Ga_n^T D_n Gb_n for Ga (n, m, wa), D (n, m, m), Gb (n, m, wb): one matrix product."""
    n, m, wa = Ga.shape
    DG = np.einsum("nij,njb->nib", D, Gb) if m > 1 else D[:, :, :1] * Gb
    return Ga.reshape(n * m, wa).T @ DG.reshape(n * m, -1)
