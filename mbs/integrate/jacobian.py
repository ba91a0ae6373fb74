"""Finite-difference tangent Jacobians of the dynamic residual, with column colouring.

``K = d r / d q`` (perturbing q on its manifold, q * exp(eps e_j)) and ``C = d r / d v`` of
``r(q, v) = M(q) v_dot - Q(t, q, v) + G(q)^T lambda`` at fixed v_dot and lambda. Columns whose
bodies touch disjoint sets of residual rows (no common neighbour in the body coupling graph of
force elements and joints) are perturbed together: one residual evaluation per colour instead
of one per column. ``sparse=True`` returns K and C as CSR matrices with only the rows each column
can reach stored (long chains of bodies).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mbs.forces.tangent import BlockSum, Matrix
from mbs.system.system import System

_SQRT_EPS = float(np.sqrt(np.finfo(float).eps))


def column_colours(system: System) -> list[np.ndarray]:
    """Groups of velocity columns that may be perturbed together (greedy distance-2 colouring).

    Only bodies with velocities own residual rows: the ground, which every seat and support
    touches, is left out of the row sets (else no two columns could share a colour)."""
    adj = system.body_adjacency()
    moving = set(np.unique(system.v_body).tolist())
    adj = [a & moving for a in adj]
    colours: list[list[int]] = []
    touched: list[set[int]] = []
    for j in range(system.n_v):
        rows = adj[int(system.v_body[j])]
        for c, t in enumerate(touched):
            if not (t & rows):
                colours[c].append(j)
                t |= rows
                break
        else:
            colours.append([j])
            touched.append(set(rows))
    return [np.asarray(c, dtype=np.int64) for c in colours]


def _row_masks(system: System) -> list[np.ndarray]:
    """For each body, the residual rows (v indices) its coordinates can change."""
    adj = system.body_adjacency()
    nb = len(system.body_names)
    order = np.argsort(system.v_body, kind="stable")
    ends = np.cumsum(np.bincount(system.v_body, minlength=nb))
    own = np.split(order, ends[:-1])  # each body's own velocity indices, ascending
    return [np.sort(np.concatenate([own[a] for a in adj[b]])) for b in range(nb)]


class TangentJacobian:
    """FD Jacobians K, C of a system's dynamic residual (colouring computed once)."""

    def __init__(self, system: System) -> None:
        self.system = system
        self.colours = column_colours(system)
        self.rows = _row_masks(system)
        self.n_evaluations = 0

    def __call__(self, residual: Callable[[np.ndarray, np.ndarray], np.ndarray], q: np.ndarray, v: np.ndarray,
                 central: bool = False, r0: np.ndarray | None = None,
                 velocity: bool = True, sparse: bool = False) -> tuple[Matrix, Matrix | None]:
        """K (n_v, n_v), C (n_v, n_v) of ``residual(q, v)`` at (q, v); ``velocity=False`` skips C
        (None: statics, half the evaluations); ``sparse``: CSR matrices."""
        sysm = self.system
        n = sysm.n_v
        scale = sysm.fd_scale(q)
        eps_q = (_SQRT_EPS if not central else np.finfo(float).eps ** (1.0 / 3.0)) * scale
        eps_v = (_SQRT_EPS if not central else np.finfo(float).eps ** (1.0 / 3.0)) * np.maximum(np.abs(v), scale)
        if not central and r0 is None:
            r0 = residual(q, v)
            self.n_evaluations += 1
        K = BlockSum(n, sparse)
        C = BlockSum(n, sparse) if velocity else None
        parts = (("q", K, eps_q), ("v", C, eps_v)) if velocity else (("q", K, eps_q),)
        for cols in self.colours:
            for which, out, eps in parts:
                d = np.zeros(n)
                d[cols] = eps[cols]
                if which == "q":
                    rp = residual(sysm.retract(q, d), v)
                    rm = residual(sysm.retract(q, -d), v) if central else r0
                else:
                    rp = residual(q, v + d)
                    rm = residual(q, v - d) if central else r0
                self.n_evaluations += 2 if central else 1
                diff = (rp - rm) / (2.0 if central else 1.0)
                for j in cols:
                    rows = self.rows[int(sysm.v_body[j])]
                    out.column(rows, j, diff[rows] / eps[j])
        return K.result(), None if C is None else C.result()
