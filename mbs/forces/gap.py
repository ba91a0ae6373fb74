"""Unilateral gaps with contact stiffness (e.g. the rail foot against an angle guide plate).

Measure: the gap ``g = s n . (r_b - r_a) - g0`` along axis n of marker a (x, y or z, sign s);
contact when g < 0 (penetration ``delta = -g``). Force law (a pushing force >= 0, no adhesion)::

    f = max(0, k delta^e + c delta_dot)   when delta > 0,   else 0

k [N/m^e], exponent e (1 linear, 1.5 Hertz point contact), c [N s/m]. Potential
``k delta^(e+1) / (e+1)``. The force law has a kink at contact (non-smooth Jacobian): the
Newton iteration converges, step-size control rejects steps that jump into deep contact.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np

from mbs.bodies.markers import MarkerStates
from mbs.forces import kernels
from mbs.forces.base import Entry, ForceSet


class Gaps(ForceSet):
    """N gaps; axis (N,) in 0..2 and sign (N,) +-1 of the normal in marker a; g0, k, e, c (N,)."""

    kind = "gap"
    output_units: ClassVar[dict[str, str]] = {"force_N": "N", "gap_m": "m"}

    def __init__(self, ia: Sequence[int], ib: Sequence[int], axis: np.ndarray, sign: np.ndarray, g0: np.ndarray,
                 k: np.ndarray, exponent: np.ndarray, c: np.ndarray, entries: Sequence[Entry]) -> None:
        super().__init__(ia, ib)
        self.axis = np.asarray(axis, dtype=np.int64)
        self.sign = np.asarray(sign, dtype=np.float64)
        self.g0 = np.asarray(g0, dtype=np.float64)
        self.k = np.asarray(k, dtype=np.float64)
        self.e = np.asarray(exponent, dtype=np.float64)
        self.c = np.asarray(c, dtype=np.float64)
        self.entries = tuple(entries)
        self._R0 = np.zeros((0, 3, 3))  # the kernel's rest rotations: not read without rotations

    @property
    def conservative(self) -> bool:
        return not np.any(self.c != 0.0)

    def measure(self, ms: MarkerStates) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """g (N,), gradients (N, W) on a's and b's columns."""
        m, ga, gb = kernels.bushing_measures(ms.pos, ms.axes, ms.Jr, ms.Jax, self.ia, self.ib, False, self._R0)
        rows = np.arange(self.n)
        s = self.sign
        return (s * m[rows, self.axis] - self.g0, s[:, None] * ga[rows, self.axis],
                s[:, None] * gb[rows, self.axis])

    def _force(self, g: np.ndarray, gdot: np.ndarray) -> np.ndarray:
        delta = np.maximum(-g, 0.0)
        f = self.k * delta ** self.e - self.c * gdot
        return np.where(delta > 0.0, np.maximum(f, 0.0), 0.0)

    def generalized_forces(self, t: float, ms: MarkerStates, v: np.ndarray, n_v: int,
                           load_factor: float = 1.0) -> np.ndarray:
        g, ga, gb = self.measure(ms)
        if not np.any(g < 0.0):
            return np.zeros(n_v)
        gdot = kernels.measure_rates(ga[:, None], gb[:, None], ms.cols, self.ia, self.ib, v)[:, 0]
        f = self._force(g, gdot)
        return kernels.scatter_forces(f[:, None], ga[:, None], gb[:, None], ms.cols, self.ia, self.ib, n_v, 1.0)

    def outputs(self, t: float, ms: MarkerStates, v: np.ndarray) -> dict[str, np.ndarray]:
        g, ga, gb = self.measure(ms)
        gdot = kernels.measure_rates(ga[:, None], gb[:, None], ms.cols, self.ia, self.ib, v)[:, 0]
        return {"force_N": self._force(g, gdot), "gap_m": g}

    def potential(self, ms: MarkerStates) -> float:
        g = self.measure(ms)[0]
        delta = np.maximum(-g, 0.0)
        return float(np.sum(self.k * delta ** (self.e + 1.0) / (self.e + 1.0)))
