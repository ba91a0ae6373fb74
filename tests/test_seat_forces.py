"""Rail-seat force laws (mbs.track.seat_forces): the friction limit of the pad shear."""

from __future__ import annotations

import numpy as np
import pytest

from mbs.forces.table import Table1D
from mbs.track.seat_forces import REGULARIZATION, SeatElementSpec, SeatForces


def _seat(mu: float = 0.3, k_v: float = 100e6) -> SeatForces:
    """Two pad points (half each), a preloaded clamp toe, a closed guide-plate gap and two pad
    shear friction elements of one rail seat (every element on marker 0 / 1: only the laws matter)."""
    spec = SeatElementSpec()
    for i in range(2):
        spec.add(f"pad[{i}]", 0, 1, "z", 1.0, (0.0, 0.0, 0.0), "pad", w=0.5)
    spec.add("toe", 0, 1, "z", -1.0, (0.0, 0.0, 0.0), "linear", k=1e6, F0=20e3)
    spec.add("plate", 0, 1, "y", 1.0, (0.0, 0.0, 0.0), "gap", k=50e6, g0=0.0)
    for i in range(2):
        spec.add(f"shear[{i}]", 0, 1, "y", 1.0, (0.0, 0.0, 0.0), "friction", k=30e6, w=0.5, mu=mu)
    d = np.array([0.0, 1.0])
    return SeatForces(spec, Table1D.make(d, k_v * d, "linear pad"), np.zeros(len(spec)), ())


def test_friction_limit_is_mu_times_the_pad_force_alone():
    """The shear elements slide at mu w N with N the pad's force (here 100 kN), not the pad plus the
    clamp toe and guide-plate forces of the same seat (which the pad force already balances)."""
    seat = _seat()
    m = np.array([1e-3, 1e-3, 0.0, 1e-3, 2e-3, 2e-3])  # pad 1 mm down, rail 2 mm lateral: sliding
    f = seat.forces(m)
    N = f[:2].sum()
    assert N == pytest.approx(100e3)
    el = 30e6 * 2e-3
    assert f[4:] == pytest.approx(0.3 * 0.5 * N + REGULARIZATION * el, rel=1e-12)
    # below the limit the shear is elastic
    m[4:] = 0.5e-3
    assert seat.forces(m)[4:] == pytest.approx((1.0 + REGULARIZATION) * 30e6 * 0.5e-3, rel=1e-12)
