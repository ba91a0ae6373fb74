"""A solved track section in time: the wheel loads put on suddenly (a step load) on the installed rail.

The first dynamics of the long rail (docs/mbs.md "Sparse dynamics"): the loaded system of a
solved section (mbs/analyses/track_section.py: rail or rail of cells on its fastenings, clamps
installed) integrated by generalized-alpha from the installed state at rest, with the wheel
loads in full from t = 0. It is what a vehicle run over a long track will build on, and it
exercises the integrator's sparse path: from SPARSE_FROM coordinates the mass, the Jacobian and
the iteration matrix are CSR, so a step costs about as much per seat at 36 m as at 4 m
(docs/benchmarks.md "Long rail in time"). The Jacobian comes from the statics' analytic tangent
(:func:`section_tangent`), not from hundreds of residual evaluations.

What the model leaves out, said plainly: by default the rail cells are reduced to their
interfaces (Guyan, ``cell_modes = 0`` of solve_track_section: the mass is consistent, the inner
flexibility of the cells left out: against 12 fixed-interface modes per 0.6 m cell, the loaded
head of the step response differs by 0.0124 mm with none, 1 % of its 1.28 mm peak, and by
0.0055 mm with 6; tests/test_track_section.py), the fastening
elements have no damping, and the friction elements keep the slip state of the installation (no
slip in time).
With ``rho_inf = 0`` and steps far longer than the track's periods the integrator damps every
mode within a few steps and lands on the static solution (tests/test_track_section.py).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from cadfem.errors import InputError
from mbs.analyses.track_section import TrackSection, head_line
from mbs.bodies.ground import Ground
from mbs.bodies.ground_flex import GroundFlexBody
from mbs.bodies.markers import MarkerStates
from mbs.forces.bushing import Bushings
from mbs.forces.loads import Loads
from mbs.forces.tangent import BlockSum, Matrix
from mbs.integrate.genalpha import GeneralizedAlpha, Statistics, StepState, Tangent
from mbs.integrate.initial import consistent_state
from mbs.integrate.settings import SolverSettings
from mbs.track.seat_forces import SeatForces


@dataclass(frozen=True)
class StepLoadRun:
    """t (k,) [s] from 0 (the installed state) at every step; line (k, n) gauge-point lateral
    displacement of the head above every seat [m] (track_section.head_line: from the rail before
    the clamps' installation, as the static line); q (n_q,) the
    last state; the integrator's statistics, whether it ran sparse, and the wall time [s]."""

    t: np.ndarray
    line: np.ndarray
    q: np.ndarray
    stats: Statistics
    sparse: bool
    wall_s: float


#: the Jacobian of a run: the analytic tangent of the statics (section_tangent), or finite differences
JACOBIANS = ("analytic", "fd")


def section_tangent(ts: TrackSection) -> Tangent | None:
    """The analytic tangent of the loaded section's residual: K = the statics' constant stiffness
    of the bodies and joints + the rail seats' tangent at the state (mbs/track/assembly.py, the
    measures' curvature left out), C = the bodies' modal damping. Only for what it covers:
    ground-referenced flexible bodies (their marker Jacobians constant), rail seats, undamped
    bushings and loads in global axes; None otherwise (finite differences then)."""
    sol = ts.sol
    sysm = sol.system
    covered = all(isinstance(g, (GroundFlexBody, Ground)) for g in sysm.groups) and all(
        isinstance(fs, SeatForces) or (isinstance(fs, Bushings) and not np.any(fs.C != 0.0))
        or (isinstance(fs, Loads) and not fs.local.any()) for fs in sysm.force_sets)
    if sol.K_other is None or not covered:
        return None
    C = BlockSum(sysm.n_v, sp.issparse(sol.K_other))
    for g, vs in zip(sysm.groups, sysm.v_slices):
        if isinstance(g, GroundFlexBody) and g.damped:
            C.add(vs, vs, g.D0)
    C0 = C.result()

    def tangent(t: float, q: np.ndarray, v: np.ndarray, ms: MarkerStates) -> tuple[Matrix, Matrix]:
        return sol.K_other + sol.seats.tangent(ms, sysm.n_v, 1.0, sparse=sp.issparse(sol.K_other)), C0

    return tangent


def step_load_run(ts: TrackSection, t_end_s: float, step_s: float, *, rho_inf: float = 0.8,
                  matrices: str = "auto", jacobian: str = "analytic",
                  on_step: Callable[[float], None] | None = None) -> StepLoadRun:
    """Integrate the loaded section from its installed state at rest to ``t_end_s`` with steps of
    ``step_s`` [s] (halved where Newton fails); ``matrices`` as ``[solver] matrices``; ``jacobian``
    one of JACOBIANS ("analytic" falls back to differences where section_tangent has none);
    ``on_step(t)`` after every step (progress)."""
    if not (np.isfinite(t_end_s) and np.isfinite(step_s) and 0.0 < step_s <= t_end_s):
        raise InputError(f"step load run: give 0 < step ({step_s:g} s) <= end time ({t_end_s:g} s)")
    if jacobian not in JACOBIANS:
        raise InputError(f"jacobian = {jacobian!r}; valid: {', '.join(JACOBIANS)}")
    sysm = ts.sol.system
    wall = time.perf_counter()
    init = consistent_state(sysm, 0.0, np.array(ts.sol.q_pre), np.zeros(sysm.n_v), matrices=matrices)
    integ = GeneralizedAlpha(sysm, SolverSettings(step_s=step_s, rho_inf=rho_inf, matrices=matrices),
                             tangent=section_tangent(ts) if jacobian == "analytic" else None)
    t, lines = [0.0], [head_line(ts, init.q)]

    def record(st: StepState, _iterations: int) -> None:
        t.append(st.t)
        lines.append(head_line(ts, st.q))
        if on_step is not None:
            on_step(st.t)

    last = integ.run(StepState(0.0, init.q, init.v, init.vdot, init.vdot.copy(), init.lam), t_end_s, record)
    return StepLoadRun(np.array(t), np.array(lines), last.q, integ.stats, integ.sparse, time.perf_counter() - wall)
