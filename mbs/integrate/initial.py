"""Consistent initial conditions: positions and velocities on the constraints, accelerations.

1. Positions: Gauss-Newton ``q <- q * exp(-G^+ Phi)`` until |Phi| <= tol (the minimum-norm
   correction of the given state).
2. Velocities: ``v <- v - G^+ (G v + Phi_t)`` (the nearest velocities that satisfy the
   velocity constraints).
3. Accelerations and multipliers: ``[[M, G^T], [G, 0]] [v_dot; lambda] = [Q; -g_c]`` with
   ``g_c = d/dt (G v + Phi_t)`` along the motion (one-sided differences in time).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from cadfem.errors import InputError, SolverError
from cadfem.linsolve import factorize
from mbs.integrate.tangent_solve import sparse_wanted
from mbs.joints.redundancy import check_redundancy
from mbs.system.system import System


@dataclass(frozen=True)
class InitialState:
    """q (n_q,), v (n_v,), v_dot (n_v,), lam (n_c,) at t; position and velocity corrections made
    (max norm [m or rad], [m/s or rad/s])."""

    t: float
    q: np.ndarray
    v: np.ndarray
    vdot: np.ndarray
    lam: np.ndarray
    position_correction: float
    velocity_correction: float


def project_positions(system: System, t: float, q: np.ndarray, tol: float = 1e-12, max_iter: int = 30
                      ) -> tuple[np.ndarray, float]:
    """q on Phi(q, t) = 0 (Gauss-Newton); returns (q, max norm of the total correction)."""
    if system.n_c == 0:
        return q, 0.0
    v0 = np.zeros(system.n_v)
    total = np.zeros(system.n_v)
    for _ in range(max_iter):
        ev = system.evaluate(t, q, v0)
        if np.abs(ev.phi).max() <= tol:
            return q, float(np.abs(total).max())
        dx = -np.linalg.lstsq(ev.G, ev.phi, rcond=None)[0]
        q = system.retract(q, dx)
        total += dx
    ev = system.evaluate(t, q, v0)
    worst = int(np.argmax(np.abs(ev.phi)))
    raise InputError(
        f"the initial state cannot be assembled: constraint {system.constraints.labels[worst]} stays violated by "
        f"{abs(ev.phi[worst]):.3e} after {max_iter} corrections (check the joint markers and the initial positions)"
    )


def _velocity_residual(system: System, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    ms = system.marker_states(q, v)
    _, G = system.constraints.evaluate(t, ms, system.n_v)
    return G @ v + system.constraints.time_rate(t, ms)


def consistent_state(system: System, t: float, q: np.ndarray, v: np.ndarray, *, check: bool = True,
                     load_factor: float = 1.0, matrices: str = "auto") -> InitialState:
    """Assembled positions, projected velocities, accelerations and multipliers at time t;
    ``matrices`` as the integrator's (mbs.integrate.tangent_solve.MATRICES): a sparse system's
    accelerations come from a sparse factorization of M (or of the KKT matrix)."""
    n, nc = system.n_v, system.n_c
    if nc and check:
        ev = system.evaluate(t, q, np.zeros(n))
        check_redundancy(ev.G, system.constraints.labels)
    q, dpos = project_positions(system, t, q)
    dvel = 0.0
    if nc:
        ms = system.marker_states(q, v)
        _, G = system.constraints.evaluate(t, ms, n)
        res = G @ v + system.constraints.time_rate(t, ms)
        dv = np.linalg.lstsq(G, res, rcond=None)[0]
        v = v - dv
        dvel = float(np.abs(dv).max())
    sparse = sparse_wanted(n + nc, matrices)
    ev = system.evaluate(t, q, v, load_factor=load_factor, sparse=sparse)
    if nc:
        # one-sided (second order) so that a motion law starting at t is differentiated after t
        eps = 1e-6
        r0 = _velocity_residual(system, t, q, v)
        r1 = _velocity_residual(system, t + eps, system.retract(q, eps * v), v)
        r2 = _velocity_residual(system, t + 2 * eps, system.retract(q, 2 * eps * v), v)
        gc = (-3.0 * r0 + 4.0 * r1 - r2) / (2.0 * eps)
        if sparse:
            Gs = sp.csr_matrix(ev.G)
            A = sp.bmat([[ev.M, Gs.T], [Gs, None]], format="csr")
        else:
            A = np.block([[ev.M, ev.G.T], [ev.G, np.zeros((nc, nc))]])
        rhs = np.concatenate([ev.Q, -gc])
    else:
        A, rhs = ev.M, ev.Q
    hint = "every body needs mass and the joints must be independent"
    try:
        x = factorize(A, symmetric=not nc).solve(rhs) if sparse else sla.solve(A, rhs)
    except (sla.LinAlgError, ValueError, SolverError) as exc:
        raise SolverError(f"initial accelerations: singular mass/constraint matrix ({exc}); {hint}") from None
    if not np.all(np.isfinite(x)):
        raise SolverError("initial accelerations: singular mass/constraint matrix")
    return InitialState(t, q, v, x[:n], x[n:], dpos, dvel)
