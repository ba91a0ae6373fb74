"""Timoshenko shear coefficient of a plane section for shear along z (vertical), by the shear-flow
energy method.

With the shear stress of a cut at height z taken uniform across the section's width there
(Jourawski, ``tau = V Q(z) / (I b(z))``), the shear strain energy per length is
``V^2 / (2 G kappa A)`` with

    kappa = I^2 / (A * int Q(z)^2 / b(z) dz)

b(z): the section's width at height z (the total length of the horizontal chord inside it),
Q(z): the first moment, about the centroid, of the part below z, I: the second moment about the
horizontal centroidal axis, A: the area. Rectangle 5/6, solid circle 9/10 (their classic form
factors 6/5 and 10/9). Used for the rail as a Timoshenko beam (60E2: 0.42).

The integrals are taken over ``n_slices`` equal horizontal slices of the outline polygon (midpoint
rule: the width of a polygon is piecewise linear in z, with jumps only at horizontal edges).
"""

from __future__ import annotations

import numpy as np

from cadfem.errors import InputError


def section_widths(outline: np.ndarray, z: np.ndarray) -> np.ndarray:
    """(m,) widths b(z) [m] of the region inside a closed polygon at heights ``z`` (m,) [m].

    outline : (n, 2) points (y, z) [m] of a closed polygon (the first point not repeated),
        counter-clockwise in the (y, z) plane. An upward edge (dz > 0) is a right-hand boundary
        and adds its y at z, a downward one subtracts it: the chord length for any number of
        crossings.
    """
    p = np.asarray(outline, dtype=np.float64)
    q = np.roll(p, -1, axis=0)
    za, zb, ya, yb = p[:, 1], q[:, 1], p[:, 0], q[:, 0]
    lo, hi = np.minimum(za, zb), np.maximum(za, zb)
    sign = np.sign(zb - za)
    out = np.empty(z.size)
    for s in range(0, z.size, 512):  # (512, n) blocks
        zz = z[s:s + 512, None]
        crossing = (zz >= lo) & (zz < hi)
        t = np.where(crossing, (zz - za) / np.where(zb != za, zb - za, 1.0), 0.0)
        out[s:s + 512] = np.sum(np.where(crossing, sign * (ya + t * (yb - ya)), 0.0), axis=1)
    return out


def shear_coefficient(outline: np.ndarray, n_slices: int = 8001) -> float:
    """kappa = A_s / A [-] of the section inside ``outline`` (n, 2) (y, z) [m] for shear along z (see
    the module docstring); ``n_slices`` cuts between the lowest and highest point."""
    p = np.asarray(outline, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 3 or not np.all(np.isfinite(p)):
        raise InputError(f"section outline must be (n >= 3, 2) finite points (y, z), got shape {p.shape}")
    y, z = p[:, 0], p[:, 1]
    if 0.5 * np.sum(y * np.roll(z, -1) - np.roll(y, -1) * z) <= 0.0:
        raise InputError("section outline must be counter-clockwise in the (y, z) plane (positive area)")
    # midpoints of n_slices equal slices: never on a vertex, where a horizontal edge makes b jump
    h = (z.max() - z.min()) / int(n_slices)
    zs = z.min() + (np.arange(int(n_slices)) + 0.5) * h
    b = section_widths(p, zs)
    if np.any(b < -1e-12):
        raise InputError("section outline crosses itself (negative width at some height)")
    b = np.maximum(b, 0.0)
    area = float(np.sum(b) * h)
    zc = float(np.sum(b * zs) * h / area)
    second = float(np.sum(b * (zs - zc) ** 2) * h)
    # Q at each slice's midpoint: the slices below it and half of its own
    f = b * (zs - zc) * h
    Q = np.cumsum(f) - 0.5 * f
    dense = b > 1e-9 * b.max()
    energy = float(np.sum(np.where(dense, Q**2 / np.where(dense, b, 1.0), 0.0)) * h)
    return second**2 / (area * energy)
