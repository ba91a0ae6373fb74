"""Solver settings of a simulation (the scenario's ``[solver]`` table)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SolverSettings:
    """Generalized-alpha, Newton and step-size settings.

    step_s : initial (and, without ``adaptive``, fixed) step [s]
    rho_inf : spectral radius at infinite frequency, 0..1 (1 = no numerical damping)
    adaptive : step-size control by a local error estimate (and always by Newton convergence)
    rtol, atol : local error tolerances (relative; absolute, in coordinate units)
    min_step_s, max_step_s : bounds of the step [s]
    newton_tol : residual tolerance relative to the force scale of the step
    constraint_tol_m : tolerance of the position constraints [m or rad]
    max_newton_iterations : iterations before the step is retried (new Jacobian, then smaller step)
    jacobian : "reuse" (modified Newton: refresh when convergence slows) or "fresh" (every step)
    output_step_s : sampling of the results [s] (default: every step)
    matrices : "auto" (sparse mass, Jacobian and iteration matrix from
        mbs.integrate.tangent_solve.SPARSE_FROM coordinates), "dense" or "sparse"
    """

    step_s: float = 1e-3
    rho_inf: float = 0.9
    adaptive: bool = False
    rtol: float = 1e-5
    atol: float = 1e-9
    min_step_s: float | None = None
    max_step_s: float | None = None
    newton_tol: float = 1e-8
    constraint_tol_m: float = 1e-10
    max_newton_iterations: int = 12
    jacobian: str = "reuse"
    output_step_s: float | None = None
    matrices: str = "auto"

    @property
    def h_min(self) -> float:
        return self.min_step_s if self.min_step_s is not None else self.step_s * 1e-4

    @property
    def h_max(self) -> float:
        return self.max_step_s if self.max_step_s is not None else (math.inf if self.adaptive else self.step_s)


def genalpha_coefficients(rho_inf: float) -> tuple[float, float, float, float]:
    """(alpha_m, alpha_f, gamma, beta) of Chung & Hulbert's generalized-alpha method for rho_inf.

    alpha_m = (2 rho - 1) / (rho + 1), alpha_f = rho / (rho + 1), gamma = 1/2 + alpha_f - alpha_m,
    beta = (gamma + 1/2)^2 / 4: second order, unconditionally stable for linear systems, spectral
    radius rho_inf at h omega -> infinity (rho = 1: no numerical dissipation).
    """
    r = float(rho_inf)
    am = (2.0 * r - 1.0) / (r + 1.0)
    af = r / (r + 1.0)
    g = 0.5 + af - am
    return am, af, g, 0.25 * (g + 0.5) ** 2
