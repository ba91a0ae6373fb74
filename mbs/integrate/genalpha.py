"""Generalized-alpha for constrained second-order systems on the rotation manifold.

Arnold & Bruls' form of Chung & Hulbert's method (docs/mbs.md): with h the step, the
acceleration-like variable a and c = (1 - alpha_f) / (1 - alpha_m)::

    (1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) v_dot_{n+1} + alpha_f v_dot_n
    v_{n+1} = v_n + h (1 - gamma) a_n + h gamma a_{n+1}
    q_{n+1} = q_n * exp(h v_n + h^2 (1/2 - beta) a_n + h^2 beta a_{n+1})
    M(q_{n+1}) v_dot_{n+1} - Q(t_{n+1}, q_{n+1}, v_{n+1}) + G^T lambda_{n+1} = 0
    Phi(q_{n+1}, t_{n+1}) / (beta h^2) = 0                   (index 3, scaled)

Newton on (v_dot_{n+1}, lambda_{n+1}) with the iteration matrix
``[[M + gamma h c C_t + beta h^2 c K_t, G^T], [c G, 0]]`` (the scaling makes it O(1)
conditioned as h -> 0). K_t, C_t come from finite differences (mbs.integrate.jacobian) and are
reused while Newton converges fast (modified Newton). From SPARSE_FROM coordinates (or with
``[solver] matrices = "sparse"``) M, K_t, C_t and the iteration matrix are CSR and the latter is
factored by a sparse LU (docs/mbs.md "Sparse dynamics"): a long track's coupling is local, so a
step costs about n instead of n^3. Step-size control: a step whose Newton
iteration fails is retried with h/4; with ``adaptive`` the local error estimate
``(beta - 1/6) h^2 (a_{n+1} - a_n)`` picks the next step (and rejects steps above tolerance).
The Newton tolerance is never below ROUNDOFF_FACTOR times the force elements' round-off
(``ForceSet.roundoff``): stiff elements far from the origin (a long track's cell joints) hold
the residual above a relative tolerance however close the iterate is.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from cadfem.errors import SolverError
from mbs.bodies.markers import MarkerStates
from mbs.forces.tangent import Matrix
from mbs.integrate import kernels
from mbs.integrate.jacobian import TangentJacobian
from mbs.integrate.settings import SolverSettings, genalpha_coefficients
from mbs.integrate.tangent_solve import Factors, Solve, general_solver, sparse_wanted
from mbs.system.system import System

#: contraction err_k / err_(k-1) above which an old Jacobian is refreshed, and above which a
#: fresh one counts as diverging
RATE_REFRESH = 0.1
RATE_FAIL = 0.9
#: the Newton residual's floor in units of the largest force round-off of one element
ROUNDOFF_FACTOR = 16.0


@dataclass(frozen=True)
class StepState:
    """State at time t: q (n_q,), v (n_v,), v_dot (n_v,), a (n_v,) the generalized-alpha
    acceleration variable, lam (n_c,) the Lagrange multipliers."""

    t: float
    q: np.ndarray
    v: np.ndarray
    vdot: np.ndarray
    a: np.ndarray
    lam: np.ndarray


@dataclass
class Statistics:
    """Counters of a run."""

    steps: int = 0
    rejected_steps: int = 0
    newton_iterations: int = 0
    jacobian_evaluations: int = 0
    factorizations: int = 0
    residual_evaluations: int = 0
    h_min_used: float = math.inf
    h_max_used: float = 0.0


class NewtonFailure(Exception):
    """A step whose Newton iteration did not converge (internal: triggers a smaller step)."""


class IntegrationError(SolverError):
    """The run stopped: Newton failed below the minimum step. ``state`` is the last good state."""

    def __init__(self, message: str, state: StepState) -> None:
        super().__init__(message)
        self.state = state


#: an analytic tangent (t, q, v, marker states) -> (K = -dQ/dq, C = -dQ/dv), each (n_v, n_v)
Tangent = Callable[[float, np.ndarray, np.ndarray, MarkerStates], tuple[Matrix, Matrix]]


def _kind(A: Matrix, sparse: bool) -> Matrix:
    """A as CSR (sparse) or as a dense array."""
    if sparse:
        return sp.csr_matrix(A)
    return A.toarray() if sp.issparse(A) else np.asarray(A)


class GeneralizedAlpha:
    """Integrator of a :class:`mbs.system.System` with :class:`SolverSettings`.

    tangent : the Jacobian K_t, C_t of the residual from an analytic tangent instead of finite
        differences (a long track: one tangent instead of hundreds of residual evaluations,
        mbs/analyses/track_dynamics.py); only for a system with a constant mass matrix and no
        joints, whose residual's q-derivative is -dQ/dq. It may be approximate (the measures'
        curvature left out): the Newton residual test decides, the tangent only the convergence.
    """

    def __init__(self, system: System, settings: SolverSettings, tangent: Tangent | None = None) -> None:
        if tangent is not None and (system.n_c or not all(g.mass_constant for g in system.groups)):
            raise SolverError("an analytic tangent needs a constant mass matrix and no joints (d(M v_dot)/dq and "
                              "the constraint forces are not in it); leave it out for finite differences")
        self.system = system
        self.settings = settings
        self.tangent = tangent
        if not 0.0 <= settings.rho_inf <= 1.0:
            raise SolverError(f"rho_inf = {settings.rho_inf} must lie in 0..1")
        self.am, self.af, self.gamma, self.beta = genalpha_coefficients(settings.rho_inf)
        self.sparse = sparse_wanted(system.n_v + system.n_c, settings.matrices)
        self.jac = TangentJacobian(system)
        self.stats = Statistics()
        self._K: Matrix | None = None
        self._C: Matrix | None = None
        self._lu: Solve | None = None
        self._factors = Factors()  # the iteration matrices share a pattern: the sparse analysis is kept
        self._lu_h = -1.0
        self._fresh = False  # Jacobian computed in the current step
        self._prev: tuple[float, np.ndarray, np.ndarray] | None = None  # (t, v_dot, lambda) of the step before
        self.f_floor = 1e-9 * max(system.total_mass(), 1e-6)
        self._f_prev = self.f_floor  # force scale of the last accepted state
        self._f_next = self.f_floor
        self._G0 = np.zeros((0, system.n_v))
        M0 = system.mass(system.initial_state()[0], sparse=self.sparse)
        self._m_scale = float(np.abs(M0.diagonal()).max()) if system.n_v else 1.0

    # ------------------------------------------------------------------ Newton pieces
    def _refresh_jacobian(self, t: float, q: np.ndarray, v: np.ndarray, vdot: np.ndarray, lam: np.ndarray,
                          r0: np.ndarray) -> None:
        sysm = self.system

        def residual(qq: np.ndarray, vv: np.ndarray) -> np.ndarray:
            return sysm.dynamic_residual(t, qq, vv, vdot, lam, sparse=self.sparse)

        if self.tangent is not None:
            K, C = self.tangent(t, q, v, sysm.marker_states(q, v))
            self._K, self._C = (_kind(K, self.sparse), _kind(C, self.sparse))
        else:
            n0 = self.jac.n_evaluations
            self._K, self._C = self.jac(residual, q, v, r0=r0, sparse=self.sparse)
            self.stats.residual_evaluations += self.jac.n_evaluations - n0
        self.stats.jacobian_evaluations += 1
        self._lu = None
        self._fresh = True

    def _factor(self, h: float, M: Matrix, G: np.ndarray | None) -> None:
        sysm = self.system
        c = (1.0 - self.af) / (1.0 - self.am)
        cC, cK = self.gamma * h * c, self.beta * h * h * c
        if self.sparse:
            A = sp.csr_matrix(M + cC * self._C + cK * self._K)
            if sysm.n_c:
                Gs = sp.csr_matrix(G)
                A = sp.bmat([[A, Gs.T], [c * Gs, None]], format="csr")
            S: Matrix = A
        else:
            S = kernels.iteration_matrix(M, self._C, self._K, G if sysm.n_c else self._G0, cC, cK, c)
        try:
            self._lu = general_solver(S, "iteration matrix", self._factors)
        except SolverError as exc:
            self._lu = None  # the last solve may be released with its factorization
            raise NewtonFailure(f"singular iteration matrix (a body without mass, or redundant constraints): "
                                f"{exc}") from None
        self._lu_h = h
        self.stats.factorizations += 1

    # ------------------------------------------------------------------ one step
    def attempt(self, st: StepState, h: float) -> tuple[StepState, int]:
        """Try one step of size h from st; return (new state, Newton iterations) or raise NewtonFailure."""
        sysm, s = self.system, self.settings
        am, af, g, b = self.am, self.af, self.gamma, self.beta
        n = sysm.n_v
        c = (1.0 - af) / (1.0 - am)
        t1 = st.t + h
        if self._prev is not None and self._prev[0] < st.t:
            # linear extrapolation of the accelerations from the last two steps; the multipliers
            # start from their last value (extrapolating them feeds the undamped period-2 mode of
            # lambda at rho_inf = 1 with the Newton residual)
            t_p, vdot_p, _ = self._prev
            vdot = st.vdot + (h / (st.t - t_p)) * (st.vdot - vdot_p)
            lam = st.lam.copy()
        else:
            vdot = st.vdot.copy()
            lam = st.lam.copy()
        refactor_each_step = sysm.n_c > 0 or not all(g.mass_constant for g in sysm.groups)
        a_base = (af * st.vdot - am * st.a) / (1.0 - am)
        v_base = st.v + h * (1.0 - g) * st.a
        dq_base = h * st.v + h * h * (0.5 - b) * st.a
        self._fresh = False
        if s.jacobian == "fresh":
            self._K = None
        prev = math.inf
        self.last_errors: list[float] = []
        m_scale = self._m_scale
        for it in range(s.max_newton_iterations + 1):
            a = a_base + c * vdot
            v = v_base + (h * g) * a
            q = sysm.retract(st.q, dq_base + (h * h * b) * a)
            ev = sysm.evaluate(t1, q, v, sparse=self.sparse)
            self.stats.residual_evaluations += 1
            residual = kernels.newton_residual_sparse if self.sparse else kernels.newton_residual
            r, rabs, mvmax, glmax, cabs = residual(ev.M, vdot, ev.Q, ev.G if sysm.n_c else self._G0, lam, ev.phi)
            # force scale: the last accepted state's, the contributions to Q, and the inertia and
            # constraint forces of the iterate
            fscale = max(self._f_prev, ev.force_scale, mvmax, glmax, self.f_floor)
            # the residual cannot fall below the force elements' round-off (stiff elements far
            # from the origin: ForceSet.roundoff), a few of which add into one coordinate
            err = max(rabs / max(s.newton_tol * fscale, ROUNDOFF_FACTOR * ev.roundoff), cabs / s.constraint_tol_m)
            self.last_errors.append(err)
            if not math.isfinite(err):
                raise NewtonFailure(f"non-finite residual at t = {t1:.6g} s")
            if err <= 1.0:
                self.stats.newton_iterations += it
                self._f_next = max(mvmax, ev.force_scale, self.f_floor)
                return StepState(t1, q, v, vdot, a, lam), it
            if it == s.max_newton_iterations:
                break
            # contraction of the absolute residual (constraints weighted like inertia forces)
            e_abs = max(rabs, cabs * m_scale / (b * h * h))
            if it >= 2 and e_abs > RATE_REFRESH * prev and not self._fresh:
                self._K = None  # linear convergence with an old Jacobian: refresh it and go on
            elif it >= 2 and e_abs > RATE_FAIL * prev:
                break
            prev = e_abs
            if self._K is None:
                self._refresh_jacobian(t1, q, v, vdot, lam, r)
            if self._lu is None or abs(self._lu_h - h) > 1e-9 * h or (it == 0 and refactor_each_step):
                self._factor(h, ev.M, ev.G)
            rhs = np.concatenate([r, ev.phi / (b * h * h)]) if sysm.n_c else r
            dx = self._lu(-rhs)
            vdot = vdot + dx[:n]
            if sysm.n_c:
                lam = lam + dx[n:]
        self.stats.newton_iterations += s.max_newton_iterations
        raise NewtonFailure(f"Newton did not converge in {s.max_newton_iterations} iterations at t = {t1:.6g} s "
                            f"(h = {h:.3g} s, scaled residual {err:.3g})")

    def force_scale(self, st: StepState) -> float:
        """max(|M v_dot|, |Q|, |G^T lambda|) at a state (the scale of the Newton residual)."""
        ev = self.system.evaluate(st.t, st.q, st.v, sparse=self.sparse)
        if not self.system.n_v:
            return self.f_floor
        f = max(float(np.abs(ev.M @ st.vdot).max()), ev.force_scale)
        if self.system.n_c:
            f = max(f, float(np.abs(ev.G.T @ st.lam).max()))
        return max(f, self.f_floor)

    def error_estimate(self, st0: StepState, st1: StepState, h: float) -> float:
        """Weighted max norm of the local error estimate (beta - 1/6) h^2 (a_{n+1} - a_n)."""
        s = self.settings
        e = abs(self.beta - 1.0 / 6.0) * h * h * np.abs(st1.a - st0.a)
        if self.beta == 1.0 / 6.0:
            e = h * h * np.abs(st1.a - st0.a) / 12.0
        scale = s.atol + s.rtol * self.system.fd_scale(st1.q)
        return float(np.max(e / scale)) if e.size else 0.0

    # ------------------------------------------------------------------ run
    def run(self, st: StepState, t_end: float, on_output: Callable[[StepState, int], None],
            output_times: np.ndarray | None = None, stop: Callable[[], bool] | None = None) -> StepState:
        """Integrate from st to t_end, calling ``on_output(state, newton_iterations)`` at the output
        times (default every step). Raises IntegrationError (with the last good state) when a step
        fails below the minimum step size."""
        s = self.settings
        h = min(s.step_s, s.h_max)
        self._f_prev = max(self._f_prev, self.force_scale(st))
        eps_t = 1e-12 * max(1.0, abs(t_end))
        outs = None if output_times is None else np.asarray(output_times, dtype=np.float64)
        k_out = 0
        if outs is not None:
            while k_out < outs.size and outs[k_out] <= st.t + eps_t:
                k_out += 1
        while st.t < t_end - eps_t:
            target = t_end if outs is None or k_out >= outs.size else min(outs[k_out], t_end)
            h_try = min(h, target - st.t)
            if target - st.t - h_try < 0.01 * h_try:
                h_try = target - st.t
            elif target - st.t < 2.0 * h_try and target - st.t > h_try:
                h_try = 0.5 * (target - st.t)  # two equal steps rather than a sliver
            try:
                new, iters = self.attempt(st, h_try)
            except NewtonFailure as exc:
                self.stats.rejected_steps += 1
                if self._K is not None and not self._fresh:
                    self._K = None  # retry with a fresh Jacobian first
                    try:
                        new, iters = self.attempt(st, h_try)
                    except NewtonFailure:
                        new = None
                else:
                    new = None
                if new is None:
                    h = h_try / 4.0
                    if h < s.h_min:
                        raise IntegrationError(
                            f"integration failed at t = {st.t:.6g} s: {exc}; a retry with h = {h:.3g} s would fall "
                            f"below the minimum step {s.h_min:.3g} s", st) from None
                    continue
            if s.adaptive:
                err = self.error_estimate(st, new, h_try)
                if err > 1.0 and h_try > s.h_min * 1.0001:
                    self.stats.rejected_steps += 1
                    h = max(h_try * max(0.2, 0.9 * err ** (-1.0 / 3.0)), s.h_min)
                    continue
                factor = 2.0 if err == 0.0 else min(2.0, max(0.2, 0.9 * err ** (-1.0 / 3.0)))
                h = min(max(h_try * factor, s.h_min), s.h_max) if h_try >= 0.99 * h else h
            elif h < s.step_s:
                h = min(2.0 * h, s.step_s)  # back to the fixed step after a Newton failure
            self._prev = (st.t, st.vdot, st.lam)
            self._f_prev = self._f_next
            st = new
            self.stats.steps += 1
            self.stats.h_min_used = min(self.stats.h_min_used, h_try)
            self.stats.h_max_used = max(self.stats.h_max_used, h_try)
            if outs is None:
                on_output(st, iters)
            elif k_out < outs.size and abs(st.t - outs[k_out]) <= eps_t + 1e-9 * h_try:
                st = replace(st, t=float(outs[k_out]))
                on_output(st, iters)
                k_out += 1
            if stop is not None and stop():
                break
        return st
