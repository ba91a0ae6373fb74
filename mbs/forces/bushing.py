"""6-DOF bushings: linear stiffness and damping in the frame of marker a.

Measures ``m = [d_x, d_y, d_z, theta_x, theta_y, theta_z] - m0``: the position of marker b
relative to marker a in a's axes [m] and the small relative rotation of b in a's frame [rad]
(mbs.forces.base.relative_rotation_measures: the skew part of A_a^T A_b R0^T, R0 the markers'
rest relative rotation; valid for small relative rotations from rest). Force law
``f = F0 + K m + C m_dot`` with K, C (6, 6) per element [N/m, N/rad, N m/m, N m/rad; and per
s], F0 the preload (6,). ``m0`` defaults to the initial measures (unstressed at the start).
The output ``force`` is the force and moment on marker b in a's axes, ``-f`` [N, N m].
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np
import scipy.sparse as sp

from mbs.bodies.markers import MarkerStates
from mbs.forces import kernels
from mbs.forces.base import (
    Entry,
    ForceSet,
    relative_axis_measures,
    relative_rotation_measures,
)
from mbs.forces.tangent import block_tangent

_AXES = np.arange(3)


class Bushings(ForceSet):
    """N bushings; K, C (N, 6, 6), F0, m0 (N, 6), R0 (N, 3, 3) rest relative rotations A_a0^T A_b0
    (None: identity, the markers aligned at rest)."""

    kind = "bushing"
    output_units: ClassVar[dict[str, str]] = {"force": "N, N m (on b, in a's axes: Fx Fy Fz Mx My Mz)",
                    "deflection": "m, rad (b relative to a, in a's axes)"}

    def __init__(self, ia: Sequence[int], ib: Sequence[int], K: np.ndarray, C: np.ndarray, F0: np.ndarray,
                 m0: np.ndarray, entries: Sequence[Entry], R0: np.ndarray | None = None) -> None:
        super().__init__(ia, ib)
        self.K = np.asarray(K, dtype=np.float64).reshape(self.n, 6, 6)
        self.C = np.asarray(C, dtype=np.float64).reshape(self.n, 6, 6)
        self.F0 = np.asarray(F0, dtype=np.float64).reshape(self.n, 6)
        self.m0 = np.asarray(m0, dtype=np.float64).reshape(self.n, 6)
        self.R0 = (np.tile(np.eye(3), (self.n, 1, 1)) if R0 is None
                   else np.ascontiguousarray(np.asarray(R0, dtype=np.float64).reshape(self.n, 3, 3)))
        self.entries = tuple(entries)
        self._damped = bool(np.any(self.C != 0.0))

    @property
    def conservative(self) -> bool:
        return not self._damped

    def measures(self, ms: MarkerStates) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """m (N, 6), gradients on a's and b's columns (N, 6, W)."""
        m, ga, gb = kernels.bushing_measures(ms.pos, ms.axes, ms.Jr, ms.Jax, self.ia, self.ib, True, self.R0)
        return m - self.m0, ga, gb

    def measures_reference(self, ms: MarkerStates) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """numpy version of :meth:`measures` (tests compare the two)."""
        mt, gat, gbt = relative_axis_measures(ms, self.ia, self.ib, _AXES)
        mr, gar, gbr = relative_rotation_measures(ms, self.ia, self.ib, self.R0)
        m = np.concatenate([mt, mr], axis=1) - self.m0
        return m, np.concatenate([gat, gar], axis=1), np.concatenate([gbt, gbr], axis=1)

    def _force(self, m: np.ndarray, mdot: np.ndarray | None, load_factor: float) -> np.ndarray:
        f = load_factor * self.F0 + np.einsum("nij,nj->ni", self.K, m)
        if self._damped and mdot is not None:
            f += np.einsum("nij,nj->ni", self.C, mdot)
        return f

    def generalized_forces(self, t: float, ms: MarkerStates, v: np.ndarray, n_v: int,
                           load_factor: float = 1.0) -> np.ndarray:
        m, ga, gb = self.measures(ms)
        mdot = kernels.measure_rates(ga, gb, ms.cols, self.ia, self.ib, v) if self._damped else None
        f = self._force(m, mdot, load_factor)
        return kernels.scatter_forces(f, ga, gb, ms.cols, self.ia, self.ib, n_v, -1.0)

    def roundoff(self, ms: MarkerStates) -> float:
        """eps * k * |x| [N]: the translation measure differences two global marker positions, so a
        stiff bushing (a 1e10 N/m cell joint) hundreds of metres from the origin carries a force
        round-off of about 1e-3 N however close the positions are."""
        if not self.n:
            return 0.0
        k = np.abs(self.K[:, :3, :3]).max(axis=(1, 2))
        reach = np.maximum(np.abs(ms.pos[self.ia]).max(axis=1), np.abs(ms.pos[self.ib]).max(axis=1))
        return float(np.finfo(float).eps * np.max(k * reach))

    def tangent(self, ms: MarkerStates, n_v: int, sparse: bool = False) -> np.ndarray | sp.csr_matrix:
        """(n_v, n_v) the stiffness part of -dQ/dv, sum G^T K G (G = dm/dv on both markers' columns;
        the curvature of the measures times the forces is left out, so it is exact where the
        bushings carry no force, e.g. unstressed at the start); ``sparse``: a CSR matrix."""
        _, ga, gb = self.measures(ms)
        return block_tangent(ms.cols, self.ia, self.ib, ga, gb, self.K, n_v, sparse)

    def outputs(self, t: float, ms: MarkerStates, v: np.ndarray) -> dict[str, np.ndarray]:
        m, ga, gb = self.measures(ms)
        mdot = kernels.measure_rates(ga, gb, ms.cols, self.ia, self.ib, v)
        return {"force": -self._force(m, mdot, 1.0), "deflection": m}

    def potential(self, ms: MarkerStates) -> float:
        m = self.measures(ms)[0]
        return float(np.sum(self.F0 * m) + 0.5 * np.einsum("ni,nij,nj->", m, self.K, m))
