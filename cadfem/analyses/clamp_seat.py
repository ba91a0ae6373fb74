"""Stiffness of the plastic seat of a clamp loop: an FE computation with the guide-plate material.

The loops of a W clamp rest on the angle guide plate (glass-fibre polyamide, study Table 7:
E = 12 GPa, nu = 0.4). The plastic under a loop is modelled as an elastic layer of thickness h
(from the loop's seat down to the sleeper, which is taken as rigid and bonded) loaded through a
rigid, bonded strip of width b: the footprint of the wire in its groove. The strip is pushed
into the layer (normal), across the wire (horizontal, perpendicular to it) and along it, each
time by a unit displacement; the reaction per unit length of wire is the seat's stiffness in
that direction [N/m per m of wire]:

- normal and across: plane strain (u_x = 0 everywhere, x along the wire), one element along x;
- along: anti-plane shear (u_y = u_z = 0, u_x(y, z)), the same mesh.

The layer extends ``extent`` x h on each side of the strip (the stresses under a strip on a
layer over a rigid base decay within a few h). Solved with this project's own hex20 elements
(cadfem.fe.assembly + cadfem.fe.static). Exact limits used by the tests: for b >> h the normal
stiffness per length tends to the oedometric ``E (1 - nu) / ((1 + nu)(1 - 2 nu)) b / h`` and the
across and along ones to ``G b / h``.

A loop node i carrying the seat gets ``k' * w_i``, w_i its tributary length along the wire
(:func:`tributary_lengths`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cadfem.errors import InputError
from cadfem.fe.material import IsotropicMaterial


@dataclass(frozen=True)
class SeatStiffness:
    """Seat stiffness per unit length of wire [N/m per m = Pa].

    normal : into the seat; across : horizontal, perpendicular to the wire; along : along it
    thickness : layer thickness h [m]; width : strip width b [m]; material : the plastic
    n_dof : size of the FE model used
    """

    normal: float
    across: float
    along: float
    thickness: float
    width: float
    material: IsotropicMaterial
    n_dof: int


def _positive(v: float, what: str) -> float:
    v = float(v)
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"seat stiffness: {what} must be a positive length [m], got {v!r}")
    return v


def seat_stiffness(material: IsotropicMaterial, thickness: float, width: float, *,
                   extent: float = 4.0, per_strip: int = 4, order: int = 2) -> SeatStiffness:
    """FE stiffness per unit length of a rigid bonded strip on an elastic layer (module docstring).

    material : the seat's plastic (E [Pa], nu)
    thickness : layer thickness h [m] (seat to the rigid base)
    width : strip width b [m] (the wire's footprint in its groove)
    extent : the layer reaches ``extent * h`` beyond each strip edge
    per_strip : elements across the half strip (element size b / (2 per_strip))
    order : 2 (hex20, default) or 1 (hex8)

    Returns SeatStiffness.
    """
    from cadfem.fe.assembly import assemble
    from cadfem.fe.static import solve_static
    from cadfem.mesh.structured import box_mesh

    h = _positive(thickness, "thickness")
    b = _positive(width, "width")
    if not (extent > 0 and per_strip >= 1):
        raise InputError("seat stiffness: extent must be positive and per_strip >= 1")
    size = 0.5 * b / per_strip
    side = math.ceil(extent * h / size)  # elements beyond each strip edge
    ny = 2 * per_strip + 2 * side
    nz = max(2, math.ceil(h / size))
    W = ny * size
    lx = size
    mesh = box_mesh((lx, W, h), (1, ny, nz), order=order, origin=(0.0, -0.5 * W, 0.0))
    X = mesh.nodes
    K = assemble(mesh, material).K
    top = mesh.node_sets["z0"]
    strip = top[np.abs(X[top, 1]) <= 0.5 * b + 1e-9 * b]
    base = mesh.node_sets["z1"]
    n = 3 * mesh.n_nodes
    strip_dofs = (3 * strip[:, None] + np.arange(3)).ravel()
    out = {}
    for name, comp in (("normal", 2), ("across", 1), ("along", 0)):
        fixed = np.zeros(n, dtype=bool)
        fixed[(3 * base[:, None] + np.arange(3)).ravel()] = True
        if comp == 0:  # anti-plane: u_y = u_z = 0 everywhere
            fixed[1::3] = True
            fixed[2::3] = True
        else:  # plane strain: u_x = 0 everywhere
            fixed[0::3] = True
        fixed[strip_dofs] = False
        values = np.zeros((strip.size, 3))
        values[:, comp] = 1.0
        u = solve_static(K, np.zeros(n), fixed_dofs=np.flatnonzero(fixed),
                         prescribed=dict(zip(strip_dofs.tolist(), values.ravel().tolist())))
        r = K @ u
        out[name] = float(r[3 * strip + comp].sum()) / lx
    return SeatStiffness(out["normal"], out["across"], out["along"], h, b, material, n)


def tributary_lengths(s: np.ndarray, order: int) -> np.ndarray:
    """Lumped weights [m] of the stations s along a wire for a uniform line load.

    s : (k,) increasing arc lengths of the stations of consecutive nodes on one generatrix,
        element faces and (hex20) mid-stations alternating: s[0], s[2], ... faces
    order : 1 (hex8: trapezoid rule) or 2 (hex20: Simpson's rule per element)

    Returns (k,) weights summing to s[-1] - s[0].
    """
    s = np.asarray(s, dtype=np.float64).ravel()
    w = np.zeros(s.size)
    if s.size < 2:
        return w
    if order == 1:
        h = np.diff(s)
        w[:-1] += 0.5 * h
        w[1:] += 0.5 * h
        return w
    if s.size % 2 != 1:
        raise InputError("hex20 generatrix stations must alternate faces and mid-stations (odd count)")
    for i in range(0, s.size - 2, 2):
        h = s[i + 2] - s[i]
        w[i] += h / 6.0
        w[i + 1] += 4.0 * h / 6.0
        w[i + 2] += h / 6.0
    return w
