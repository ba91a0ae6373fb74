"""A solved track section in time: the wheel loads put on suddenly (a step load) on the installed rail.

The first dynamics of the long rail (docs/mbs.md "Sparse dynamics"): the loaded system of a
solved section (mbs/analyses/track_section.py: rail or rail of cells on its fastenings, clamps
installed) integrated by generalized-alpha from the installed state at rest, with the wheel
loads in full from t = 0. It is what a vehicle run over a long track will build on, and it
exercises the integrator's sparse path: from SPARSE_FROM coordinates the mass, the Jacobian and
the iteration matrix are CSR, so a step costs about as much per seat at 36 m as at 4 m
(docs/benchmarks.md "Long rail in time").

What the model leaves out, said plainly: the rail bodies of the track sections are reduced to
their interfaces (Guyan, ``--modes 0``: the mass is consistent, the motion right only well below
the cells' fixed-interface frequencies, which are not computed), the fastening elements have no
damping, and the friction elements keep the slip state of the installation (no slip in time).
With ``rho_inf = 0`` and steps far longer than the track's periods the integrator damps every
mode within a few steps and lands on the static solution (tests/test_track_section.py).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cadfem.errors import InputError
from mbs.analyses.track_section import TrackSection, head_line
from mbs.integrate.genalpha import GeneralizedAlpha, Statistics, StepState
from mbs.integrate.initial import consistent_state
from mbs.integrate.settings import SolverSettings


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


def step_load_run(ts: TrackSection, t_end_s: float, step_s: float, *, rho_inf: float = 0.8,
                  matrices: str = "auto", on_step: Callable[[float], None] | None = None) -> StepLoadRun:
    """Integrate the loaded section from its installed state at rest to ``t_end_s`` with steps of
    ``step_s`` [s] (halved where Newton fails); ``matrices`` as ``[solver] matrices``;
    ``on_step(t)`` after every step (progress)."""
    if not (np.isfinite(t_end_s) and np.isfinite(step_s) and 0.0 < step_s <= t_end_s):
        raise InputError(f"step load run: give 0 < step ({step_s:g} s) <= end time ({t_end_s:g} s)")
    sysm = ts.sol.system
    wall = time.perf_counter()
    init = consistent_state(sysm, 0.0, np.array(ts.sol.q_pre), np.zeros(sysm.n_v), matrices=matrices)
    integ = GeneralizedAlpha(sysm, SolverSettings(step_s=step_s, rho_inf=rho_inf, matrices=matrices))
    t, lines = [0.0], [head_line(ts, init.q)]

    def record(st: StepState, _iterations: int) -> None:
        t.append(st.t)
        lines.append(head_line(ts, st.q))
        if on_step is not None:
            on_step(st.t)

    last = integ.run(StepState(0.0, init.q, init.v, init.vdot, init.vdot.copy(), init.lam), t_end_s, record)
    return StepLoadRun(np.array(t), np.array(lines), last.q, integ.stats, integ.sparse, time.perf_counter() - wall)
