"""FASTSIM: Kalker's simplified theory of rolling contact (Kalker 1982).

The contact ellipse (semi-axes a along the rolling direction x, b lateral) is cut into ``ny``
strips; along each strip the surface tractions are integrated from the leading edge x = a(y)
towards the trailing edge in ``nx`` steps with the flexibilities of the simplified theory

    L1 = 8 a / (3 G C11),  L2 = 8 a / (3 G C22),  L3 = pi a sqrt(a/b) / (4 G C23)

(chosen so that the small-creepage limit reproduces Kalker's linear theory for xi, eta and the
spin-lateral coupling), and limited by the traction bound mu p(x, y) with the parabolic pressure
p = 2N/(pi a b) (1 - x^2/a^2 - y^2/b^2) of the simplified theory. The discrete pressure is
normalised so that full sliding gives exactly mu N. Signs as in :mod:`mbs.contact.kalker`:
forces on the body whose creepages are given, opposing them.

Tractions live at the centres of ``nx`` elements per strip (midpoint rule in x and y), advanced
from the leading edge with the exact adhesion increments, so the linear regime of xi and eta is
exact in x and the spin terms are second-order accurate.
"""

from __future__ import annotations

import math

from mbs.contact.kalker import kalker_coefficients_jit
from mbs.jit import njit

DEFAULT_NX = 24
DEFAULT_NY = 24


@njit
def fastsim_jit(a: float, b: float, g_mod: float, nu: float, mu: float, n: float, xi: float,
                eta: float, phi: float, nx: int, ny: int) -> tuple[float, float, float]:
    """(Fx, Fy, Mz) [N, N, N m] by FASTSIM; see the module docstring."""
    if n <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23, _ = kalker_coefficients_jit(a / b, nu)
    l1 = 8.0 * a / (3.0 * g_mod * c11)
    l2 = 8.0 * a / (3.0 * g_mod * c22)
    l3 = math.pi * a * math.sqrt(a / b) / (4.0 * g_mod * c23)
    dy = 2.0 * b / ny
    # normalisation of the parabolic pressure over the discrete grid (element centres):
    # sum_k (h - x_k^2/a^2) dx = h^1.5 (2a/nx) (nx - sum_k t_k^2), t_k = 1 - (2k+1)/nx
    cx = nx - (nx * nx - 1.0) / (3.0 * nx)
    total = 0.0
    for j in range(ny):
        y = -b + (j + 0.5) * dy
        total += (1.0 - (y / b) ** 2) ** 1.5
    total *= cx * (2.0 * a / nx) * dy
    pscale = n / total if total > 0.0 else 0.0
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        y = -b + (j + 0.5) * dy
        h = 1.0 - (y / b) ** 2
        aj = a * math.sqrt(h)
        dx = 2.0 * aj / nx
        ux = xi / l1 - phi * y / l3  # d(px)/d(-x) in adhesion
        px = 0.0
        py = 0.0
        x_prev = aj  # leading edge, zero traction
        for k in range(nx):
            x = aj - (k + 0.5) * dx  # element centre
            step = x_prev - x
            # exact adhesion increments from x_prev to x
            qx = px - ux * step
            qy = py - (eta / l2) * step + (phi / (2.0 * l3)) * (x * x - x_prev * x_prev)
            bound = mu * pscale * (h - (x / a) ** 2)
            mag = math.sqrt(qx * qx + qy * qy)
            if mag > bound and mag > 0.0:
                qx *= bound / mag
                qy *= bound / mag
            fx += qx * dx * dy
            fy += qy * dx * dy
            mz += (x * qy - y * qx) * dx * dy
            px = qx
            py = qy
            x_prev = x
    return fx, fy, mz
