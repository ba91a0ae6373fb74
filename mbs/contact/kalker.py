"""Kalker's linear theory of rolling contact: creepage coefficients C11, C22, C23, C33.

Source of the table: J. J. Kalker, "Three-dimensional elastic bodies in rolling contact",
Kluwer 1990, Table E.3 (also his 1967 thesis), for a/b = 0.1 .. 1 and b/a = 0.9 .. 0.1 and
Poisson's ratio nu = 0, 0.25, 0.5; a is the semi-axis in the rolling direction, b the lateral one.
The C11, C22, C23 rows are identical to the table coded in the CONTACT program
(github eve70a/CONTACT, src/m_hertz.f90, Apache-2.0); C33 as commonly reproduced from Kalker
(accuracy about +-10 % for a/b > 2).

Interpolation: linear in g = min(a/b, b/a) on each branch of the table, and quadratic through
nu = 0, 0.25, 0.5 in 1/Cij. Outside the table (g < 0.1) C11, C22, C23 follow Kalker's
asymptotic expressions for very slender ellipses, scaled to meet the table at g = 0.1; C33
follows its 1/(a/b) growth for a << b and is held at the table end for b << a.

Force laws (c = sqrt(a b), G shear modulus, creepages xi, eta [-], spin phi [1/m]):
    Fx = -G c^2 C11 xi,  Fy = -G c^2 C22 eta - G c^3 C23 phi,  Mz = G c^3 C23 eta - G c^4 C33 phi
"""

from __future__ import annotations

import math

import numpy as np

from cadfem.errors import InputError
from mbs.jit import njit

# columns: g, then C11(nu = 0, .25, .5), C22(...), C23(...), C33(...)
# branch a/b <= 1 (g = a/b)
_TABLE_A_LE_B = np.array([
    [0.1, 2.51, 3.31, 4.85, 2.51, 2.52, 2.53, 0.334, 0.473, 0.731, 6.42, 8.28, 11.7],
    [0.2, 2.59, 3.37, 4.81, 2.59, 2.63, 2.66, 0.483, 0.603, 0.809, 3.46, 4.27, 5.66],
    [0.3, 2.68, 3.44, 4.80, 2.68, 2.75, 2.81, 0.607, 0.715, 0.889, 2.49, 2.96, 3.72],
    [0.4, 2.78, 3.53, 4.82, 2.78, 2.88, 2.98, 0.720, 0.823, 0.977, 2.02, 2.32, 2.77],
    [0.5, 2.88, 3.62, 4.83, 2.88, 3.01, 3.14, 0.827, 0.929, 1.07, 1.74, 1.93, 2.22],
    [0.6, 2.98, 3.72, 4.91, 2.98, 3.14, 3.31, 0.930, 1.03, 1.18, 1.56, 1.68, 1.86],
    [0.7, 3.09, 3.81, 4.97, 3.09, 3.28, 3.48, 1.03, 1.14, 1.29, 1.43, 1.50, 1.60],
    [0.8, 3.19, 3.91, 5.05, 3.19, 3.41, 3.65, 1.13, 1.25, 1.40, 1.34, 1.37, 1.42],
    [0.9, 3.29, 4.01, 5.12, 3.29, 3.54, 3.82, 1.23, 1.36, 1.51, 1.27, 1.27, 1.27],
    [1.0, 3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63, 1.21, 1.19, 1.16],
])
# branch a/b >= 1 (g = b/a)
_TABLE_A_GE_B = np.array([
    [0.1, 10.7, 11.7, 12.9, 10.7, 12.8, 16.0, 12.2, 14.6, 18.0, 0.795, 0.526, 0.228],
    [0.2, 6.96, 7.78, 8.82, 6.96, 8.14, 9.79, 5.72, 6.63, 7.89, 0.828, 0.601, 0.341],
    [0.3, 5.57, 6.34, 7.34, 5.57, 6.40, 7.51, 3.79, 4.32, 5.01, 0.868, 0.674, 0.446],
    [0.4, 4.84, 5.57, 6.57, 4.84, 5.48, 6.31, 2.88, 3.24, 3.70, 0.912, 0.747, 0.549],
    [0.5, 4.37, 5.10, 6.11, 4.37, 4.90, 5.56, 2.35, 2.62, 2.96, 0.958, 0.819, 0.650],
    [0.6, 4.06, 4.78, 5.80, 4.06, 4.50, 5.04, 2.01, 2.23, 2.50, 1.01, 0.892, 0.751],
    [0.7, 3.82, 4.54, 5.58, 3.82, 4.21, 4.67, 1.76, 1.95, 2.18, 1.05, 0.965, 0.852],
    [0.8, 3.65, 4.36, 5.42, 3.65, 3.99, 4.39, 1.58, 1.75, 1.94, 1.10, 1.04, 0.954],
    [0.9, 3.51, 4.22, 5.30, 3.51, 3.81, 4.16, 1.44, 1.59, 1.77, 1.16, 1.11, 1.06],
    [1.0, 3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63, 1.21, 1.19, 1.16],
])


@njit
def _nu_interp(c0: float, c1: float, c2: float, nu: float) -> float:
    """Quadratic interpolation of 1/C through nu = 0, 0.25, 0.5."""
    inv = ((nu - 0.25) * (nu - 0.5) * 8.0 / c0 - (nu - 0.5) * nu * 16.0 / c1
           + nu * (nu - 0.25) * 8.0 / c2)
    return 1.0 / inv


@njit
def _table_value(table: np.ndarray, g: float, col: int, nu: float) -> float:
    gg = min(max(g, 0.1), 1.0)
    t = (gg - 0.1) / 0.1
    i = min(int(t), 8)
    f = t - i
    vals = np.empty(3)
    for k in range(3):
        vals[k] = (1.0 - f) * table[i, 1 + col * 3 + k] + f * table[i + 1, 1 + col * 3 + k]
    return _nu_interp(vals[0], vals[1], vals[2], nu)


@njit
def _asymptote_a_lt_b(g: float, nu: float) -> tuple[float, float, float]:
    """Kalker's limits for a << b (g = a/b): C11, C22, C23."""
    pi = math.pi
    c11 = pi * pi / (4.0 * (1.0 - nu))
    c22 = pi * pi / 4.0
    c23 = pi * math.sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (math.log(16.0 / g) - 5.0))
    return c11, c22, c23


@njit
def _asymptote_a_gt_b(g: float, nu: float) -> tuple[float, float, float]:
    """Kalker's limits for b << a (g = b/a): C11, C22, C23."""
    pi = math.pi
    lam = math.log(16.0 / (g * g))
    c11 = 2.0 * pi / ((lam - 2.0 * nu) * g) * (1.0 + (3.0 - math.log(4.0)) / (lam - 2.0 * nu))
    den = (1.0 - nu) * lam + 2.0 * nu
    c22 = 2.0 * pi / g * (1.0 + (1.0 - nu) * (3.0 - math.log(4.0)) / den) / den
    c23 = 2.0 * pi / (3.0 * g**1.5 * ((1.0 - nu) * lam - 2.0 + 4.0 * nu))
    return c11, c22, c23


@njit
def kalker_coefficients_jit(a_over_b: float, nu: float) -> tuple[float, float, float, float]:
    """(C11, C22, C23, C33) for a semi-axis ratio a/b (a rolling direction) and Poisson's nu.

    Below g = min(a/b, b/a) = 0.1 the asymptotes are scaled by their ratio to the table at
    g = 0.1 (continuous; the scale factors are within a few per cent of 1)."""
    if a_over_b <= 1.0:
        g, table = a_over_b, _TABLE_A_LE_B
    else:
        g, table = 1.0 / a_over_b, _TABLE_A_GE_B
    if g >= 0.1:
        return (_table_value(table, g, 0, nu), _table_value(table, g, 1, nu),
                _table_value(table, g, 2, nu), _table_value(table, g, 3, nu))
    if a_over_b <= 1.0:
        a0 = _asymptote_a_lt_b(0.1, nu)
        a1 = _asymptote_a_lt_b(g, nu)
        c33 = _table_value(table, 0.1, 3, nu) * 0.1 / g
    else:
        a0 = _asymptote_a_gt_b(0.1, nu)
        a1 = _asymptote_a_gt_b(g, nu)
        c33 = _table_value(table, 0.1, 3, nu)
    return (a1[0] * _table_value(table, 0.1, 0, nu) / a0[0],
            a1[1] * _table_value(table, 0.1, 1, nu) / a0[1],
            a1[2] * _table_value(table, 0.1, 2, nu) / a0[2], c33)


def kalker_coefficients(a_over_b: float, nu: float) -> tuple[float, float, float, float]:
    """(C11, C22, C23, C33) [-] for the semi-axis ratio a/b (> 0) and 0 <= nu <= 0.5."""
    if not (math.isfinite(a_over_b) and a_over_b > 0.0):
        raise InputError(f"Kalker coefficients: a/b must be positive, got {a_over_b!r}")
    if not (0.0 <= nu <= 0.5):
        raise InputError(f"Kalker coefficients: Poisson's ratio must lie in [0, 0.5], got {nu!r}")
    return kalker_coefficients_jit(float(a_over_b), float(nu))


@njit
def kalker_linear_jit(a: float, b: float, g_mod: float, nu: float, xi: float, eta: float,
                      phi: float) -> tuple[float, float, float]:
    """Linear-theory (Fx, Fy, Mz) [N, N, N m] for semi-axes a (x), b (y) [m], shear modulus
    ``g_mod`` [Pa], creepages xi, eta [-] and spin phi [1/m]."""
    c11, c22, c23, c33 = kalker_coefficients_jit(a / b, nu)
    c = math.sqrt(a * b)
    gc2 = g_mod * c * c
    fx = -gc2 * c11 * xi
    fy = -gc2 * c22 * eta - gc2 * c * c23 * phi
    mz = gc2 * c * c23 * eta - gc2 * c * c * c33 * phi
    return fx, fy, mz
