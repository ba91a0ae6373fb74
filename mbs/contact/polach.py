"""Polach's creep force method with friction falling with slip velocity.

O. Polach, "A fast wheel-rail forces calculation computer code", Vehicle System Dynamics 33
(suppl.), 1999, 728-739 (creep forces and the spin-induced lateral force), and O. Polach,
"Creep forces in simulations of traction vehicles running on adhesion limit", Wear 258 (2005)
992-1000 (reduction factors kA, kS and the friction law). With s the resultant creepage and N
the normal force:

    mu  = mu0 ((1 - A) exp(-B w) + A),  w = V s_C the slip velocity [m/s]
    eps = G pi a b C_jj s / (4 N mu),   C_jj = sqrt((C11 xi/s)^2 + (C22 eta/s)^2)
    F   = 2 N mu / pi (kA eps / (1 + (kA eps)^2) + atan(kS eps))
    Fx  = -F xi / s,  Fy = -F eta / s + Fy_spin

    Fy_spin = 9/16 a N mu K_M (1 + 6.3 (1 - exp(-a/b))) phi / s_C
    K_M = |eps_M| (d^3/3 - d^2/2 + 1/6) - sqrt((1 - d^2)^3) / 3,  d = (eps_M^2 - 1)/(eps_M^2 + 1)
    eps_M = 8/3 G b sqrt(a b) C23 s_yC / (N mu (1 + 6.3 (1 - exp(-a/b))))
    s_yC = eta + phi a if |eta + phi a| > |eta| else eta,  s_C = sqrt(xi^2 + s_yC^2)

With kA = kS = 1 and A = 1 (constant friction) the small-creepage slopes are Kalker's linear
theory; the forces saturate at mu N. Polach gives no spin moment: ``Mz`` here is Kalker's linear
moment scaled by the same saturation ratio as the resultant creep force (an approximation; it
enters the wear number only through |Mz phi|). Signs as in :mod:`mbs.contact.kalker`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cadfem.errors import InputError
from mbs.contact.kalker import kalker_coefficients_jit
from mbs.jit import njit


@dataclass(frozen=True)
class PolachParameters:
    """Friction and reduction parameters of Polach's method.

    mu0 : friction coefficient at zero slip velocity [-]
    A : ratio of the friction coefficient at infinite slip velocity to mu0 [-]
    B : exponential decrease of friction with slip velocity [s/m]
    kA, kS : reduction factors of the initial slope in the adhesion and slip areas
        (kS <= kA <= 1)
    """

    mu0: float = 0.3
    A: float = 1.0
    B: float = 0.0
    kA: float = 1.0
    kS: float = 1.0

    def __post_init__(self) -> None:
        if not (self.mu0 > 0.0 and 0.0 < self.A <= 1.0 and self.B >= 0.0
                and 0.0 < self.kS <= self.kA <= 1.0):
            raise InputError(f"Polach parameters out of range: need mu0 > 0, 0 < A <= 1, B >= 0, "
                             f"0 < kS <= kA <= 1; got {self}")

    @classmethod
    def dry(cls) -> PolachParameters:
        """Dry rail, Polach (2005) Table 2: kA 1.00, kS 0.40, mu0 0.55, A 0.40, B 0.60 s/m."""
        return cls(mu0=0.55, A=0.40, B=0.60, kA=1.00, kS=0.40)

    @classmethod
    def wet(cls) -> PolachParameters:
        """Wet rail, Polach (2005) Table 2: kA 0.30, kS 0.10, mu0 0.30, A 0.40, B 0.20 s/m."""
        return cls(mu0=0.30, A=0.40, B=0.20, kA=0.30, kS=0.10)


@njit
def polach_jit(a: float, b: float, g_mod: float, nu: float, n: float, xi: float, eta: float,
               phi: float, speed: float, mu0: float, fric_a: float, fric_b: float, k_a: float,
               k_s: float) -> tuple[float, float, float]:
    """(Fx, Fy, Mz) [N, N, N m] by Polach's method; see the module docstring."""
    if n <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients_jit(a / b, nu)
    c = math.sqrt(a * b)
    s = math.sqrt(xi * xi + eta * eta)
    syc = eta + phi * a
    if abs(syc) <= abs(eta):
        syc = eta
    sc = math.sqrt(xi * xi + syc * syc)
    mu = mu0 * ((1.0 - fric_a) * math.exp(-fric_b * speed * sc) + fric_a)
    fx = 0.0
    fy = 0.0
    f_lin = 0.0
    if s > 0.0:
        cjj = math.sqrt((c11 * xi / s) ** 2 + (c22 * eta / s) ** 2)
        eps = g_mod * math.pi * a * b * cjj * s / (4.0 * n * mu)
        f = 2.0 * n * mu / math.pi * (k_a * eps / (1.0 + (k_a * eps) ** 2) + math.atan(k_s * eps))
        fx = -f * xi / s
        fy = -f * eta / s
        f_lin = g_mod * c * c * cjj * s
    if phi != 0.0 and sc > 0.0:
        shape = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
        eps_m = 8.0 / 3.0 * g_mod * b * c * c23 * syc / (n * mu * shape)
        d = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0)
        km = abs(eps_m) * (d**3 / 3.0 - d * d / 2.0 + 1.0 / 6.0) - math.sqrt((1.0 - d * d) ** 3) / 3.0
        fys = 9.0 / 16.0 * a * n * mu * km * shape * phi / sc
        fy += fys
        f_lin = math.sqrt(f_lin**2 + (g_mod * c**3 * c23 * phi) ** 2)
    f_tot = math.sqrt(fx * fx + fy * fy)
    ratio = f_tot / f_lin if f_lin > 0.0 else 1.0
    mz = ratio * (g_mod * c**3 * c23 * eta - g_mod * c**4 * c33 * phi)
    return fx, fy, mz
