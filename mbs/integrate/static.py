"""Static equilibrium: Newton on (q, lambda) with a load ramp.

Solves ``Q(t, q, 0; s) = G(q)^T lambda``, ``Phi(q, t) = 0`` for load factors s = 1/n, 2/n, ..., 1
(gravity, preloads and applied loads scaled by s; restoring forces unscaled), each from the
previous solution, with the tangent stiffness by finite differences
(mbs.integrate.jacobian). A stage that does not converge is split in two (up to 8 times).
From ``SPARSE_FROM`` coordinates (mbs/integrate/tangent_solve.py) the tangent and the Newton
matrix are sparse and factored by the sparse backends of cadfem.linsolve.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from cadfem.errors import SolverError
from mbs.forces.tangent import Matrix
from mbs.integrate.jacobian import TangentJacobian
from mbs.integrate.tangent_solve import (
    DENSE_FALLBACK_MAX,
    Factors,
    general_solver,
    sparse_wanted,
)
from mbs.system.system import System


@dataclass(frozen=True)
class StaticResult:
    """q (n_q,), lam (n_c,), Newton iterations and load stages used."""

    q: np.ndarray
    lam: np.ndarray
    iterations: int
    stages: int


def _free_motion(system: System, A: np.ndarray) -> str:
    """Name the coordinates of the (near) null vector of a singular static matrix."""
    *_, Vt = np.linalg.svd(A)
    null = Vt[-1, : system.n_v]
    _, vn = system.coordinate_names()
    idx = np.argsort(-np.abs(null))[:3]
    return ", ".join(vn[i] for i in idx if abs(null[i]) > 1e-3 * np.abs(null).max())


def _solve(system: System, A: Matrix, rhs: np.ndarray, factors: Factors | None = None) -> np.ndarray:
    """Newton step A dx = -rhs; a singular A is solved in the least-squares sense when the load
    has no component along its null space (a free motion that nothing pushes, like the spin of
    a body hanging from a point spring), else it is an error naming the free coordinates. A
    sparse A is factored sparse (LU); where that fails it is solved dense up to
    DENSE_FALLBACK_MAX coordinates. ``factors``: the sparse factorizations of the loop, which keep
    PARDISO's analysis from one Newton matrix to the next."""
    if sp.issparse(A):
        try:
            dx = general_solver(A, "static Newton matrix", factors)(-rhs)
            if np.linalg.norm(A @ dx + rhs) <= 1e-8 * max(np.linalg.norm(rhs), 1e-300):
                return dx
        except SolverError:
            pass
        if A.shape[0] > DENSE_FALLBACK_MAX:
            raise SolverError(f"static equilibrium: the sparse Newton matrix of {A.shape[0]} unknowns is singular "
                              f"(a motion that no spring or joint holds); no dense fallback above "
                              f"{DENSE_FALLBACK_MAX}")
        A = A.toarray()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sla.LinAlgWarning)
        lu, piv = sla.lu_factor(A, check_finite=False)
    d = np.abs(np.diag(lu))
    if d.size and d.min() > 1e-15 * d.max():
        dx = sla.lu_solve((lu, piv), -rhs)
        if np.all(np.isfinite(dx)) and np.linalg.norm(A @ dx + rhs) <= 1e-8 * max(np.linalg.norm(rhs), 1e-300):
            return dx
    dx, *_ = np.linalg.lstsq(A, -rhs, rcond=1e-12)
    if np.linalg.norm(A @ dx + rhs) > 1e-8 * max(np.linalg.norm(rhs), 1e-300):
        raise SolverError(
            "static equilibrium: the stiffness is singular and the loads push along a motion that no spring or "
            f"joint holds (free coordinates: {_free_motion(system, A)})")
    return dx


def static_equilibrium(system: System, t: float, q: np.ndarray, *, load_steps: int = 5, tol: float = 1e-9,
                       max_iterations: int = 30, lam: np.ndarray | None = None,
                       sparse: bool | None = None) -> StaticResult:
    """Static equilibrium from the configuration q; raises SolverError when it fails.
    ``sparse``: sparse tangents (default from SPARSE_FROM coordinates)."""
    n, nc = system.n_v, system.n_c
    sparse = sparse_wanted(n) if sparse is None else sparse
    v0 = np.zeros(n)
    lam = np.zeros(nc) if lam is None else lam.copy()
    jac = TangentJacobian(system)
    factors = Factors()
    f_floor = 1e-9 * max(system.total_mass(), 1e-6)
    total_it = 0
    stages = 0
    s_done = 0.0
    ds = 1.0 / load_steps
    splits = 0
    while s_done < 1.0 - 1e-12:
        s = min(1.0, s_done + ds)
        q_try, lam_try = q.copy(), lam.copy()
        ok = False
        for it in range(max_iterations):
            ev = system.evaluate(t, q_try, v0, load_factor=s, mass=False)
            r = -ev.Q + (ev.G.T @ lam_try if nc else 0.0)
            # scale: the applied loads (gravity, preloads, loads: Q at s minus Q without them) and
            # the constraint forces; the net Q vanishes at the solution
            Q0 = system.forces(t, q_try, v0, load_factor=0.0)
            fscale = max(float(np.abs(ev.Q - Q0).max()) if n else 0.0,
                         float(np.abs(ev.G.T @ lam_try).max()) if nc else 0.0, f_floor)
            if np.abs(r).max() <= tol * fscale and (not nc or np.abs(ev.phi).max() <= 1e-10):
                ok = True
                break

            def residual(qq: np.ndarray, vv: np.ndarray, s: float = s, lam_c: np.ndarray = lam_try) -> np.ndarray:
                e = system.evaluate(t, qq, vv, jacobian=nc > 0, load_factor=s, mass=False)
                return -e.Q + (e.G.T @ lam_c if nc else 0.0)

            K, _ = jac(residual, q_try, v0, r0=r, velocity=False, sparse=sparse)
            if sparse:
                A = sp.bmat([[K, sp.csr_matrix(ev.G.T)], [sp.csr_matrix(ev.G), None]], format="csr") if nc else K
            else:
                A = np.block([[K, ev.G.T], [ev.G, np.zeros((nc, nc))]]) if nc else K
            rhs = np.concatenate([r, ev.phi]) if nc else r
            dx = _solve(system, A, rhs, factors)
            q_try = system.retract(q_try, dx[:n])
            if nc:
                lam_try = lam_try + dx[n:]
            total_it += 1
            if not np.all(np.isfinite(dx)):
                break
        if ok:
            q, lam, s_done = q_try, lam_try, s
            stages += 1
        else:
            splits += 1
            ds *= 0.5
            if splits > 8:
                raise SolverError(f"static equilibrium did not converge at load factor {s:.4g} "
                                  f"(after {splits} load-step halvings)")
    return StaticResult(q, lam, total_it, stages)
