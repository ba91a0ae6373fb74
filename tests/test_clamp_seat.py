"""The elastic seat of a clamp loop (cadfem.analyses.clamp_seat): a rigid strip bonded on an
elastic layer over a rigid base, against the elastic-layer solutions.

- anti-plane shear (the strip pulled along the wire): the displacement is harmonic in the
  layer's section, so the stiffness per length is G times the conductance of the strip
  against the base. The map exp(pi (y + i z) / h) takes the layer onto a half-plane; with
  a = exp(-pi b / (2 h)) the cross ratio of the four points where the boundary condition
  changes is a^2, i.e. that of the symmetric Schwarz-Christoffel rectangle with modulus
  k = tanh(pi b / (4 h)): k' = G * 2 K(k) / K(k') exactly (-> G (b / h + 4 ln 2 / pi) for
  b >> h: the oedometric G b / h plus the two edges);
- wide strip (b >> h): the stiffness grows with b by the one-dimensional layer stiffness per
  unit width, the oedometric modulus M = E (1 - nu) / ((1 + nu)(1 - 2 nu)) over h (normal)
  and G / h (across and along), once the two edges no longer interact.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipk

from cadfem.analyses.clamp_seat import seat_stiffness, tributary_lengths
from cadfem.errors import InputError
from cadfem.fe.material import IsotropicMaterial

PLASTIC = IsotropicMaterial(E=12.0e9, nu=0.4, rho=1150.0, name="glass-fibre polyamide")
G = PLASTIC.E / (2.0 * (1.0 + PLASTIC.nu))
M = PLASTIC.E * (1.0 - PLASTIC.nu) / ((1.0 + PLASTIC.nu) * (1.0 - 2.0 * PLASTIC.nu))


def antiplane_exact(b: float, h: float) -> float:
    """Anti-plane stiffness per length [Pa] of a rigid strip (width b) on a layer (thickness h)
    over a rigid base, the rest of the top free: G 2 K(k) / K(k'), k = tanh(pi b / (4 h))."""
    k = math.tanh(math.pi * b / (4.0 * h))
    return G * 2.0 * ellipk(k * k) / ellipk(1.0 - k * k)


def test_antiplane_seat_converges_to_the_conformal_solution() -> None:
    """b = h = 4 mm: the FE stiffness along the wire converges to the exact one; the strip
    edge is a Dirichlet-Neumann transition (u ~ r^(1/2)), so the error falls like the
    element size (rate 1 +- 0.3, numpy.polyfit) and is below 1 % on the finest mesh."""
    h = b = 0.004
    exact = antiplane_exact(b, h)
    sizes, errors = [], []
    for n in (2, 4, 8):
        st = seat_stiffness(PLASTIC, h, b, extent=5.0, per_strip=n)
        sizes.append(0.5 * b / n)
        errors.append(abs(st.along / exact - 1.0))
    rate = np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    assert rate == pytest.approx(1.0, abs=0.3)
    assert errors[-1] < 1e-2
    # the FE is stiffer than the exact solution (a displacement method)
    assert seat_stiffness(PLASTIC, h, b, extent=5.0, per_strip=8).along > exact


def test_wide_strip_grows_by_the_layer_modulus() -> None:
    """Two wide strips (b = 4 h and 8 h, same element size): the difference of their stiffness
    per length over the difference of the widths is M / h (normal) and G / h (across, along)."""
    h = 0.002
    wide = [seat_stiffness(PLASTIC, h, b, extent=3.0, per_strip=round(b / 0.001)) for b in (4 * h, 8 * h)]
    db = 4 * h
    assert (wide[1].normal - wide[0].normal) / db == pytest.approx(M / h, rel=1e-2)
    assert (wide[1].across - wide[0].across) / db == pytest.approx(G / h, rel=1e-2)
    assert (wide[1].along - wide[0].along) / db == pytest.approx(G / h, rel=1e-2)
    # and the anti-plane one matches the conformal solution's edge term too
    assert wide[1].along == pytest.approx(antiplane_exact(8 * h, h), rel=1e-2)


def test_recipe_seat_is_softer_than_steel_and_ordered() -> None:
    """The recipe's seat (18 mm of 12 GPa plastic under a 6.5 mm footprint, coarse mesh):
    pushing into the layer is stiffer than shearing it, and the values scale with E at fixed nu."""
    st = seat_stiffness(PLASTIC, 0.018, 0.0065, extent=2.0, per_strip=2)
    assert st.normal > st.across > 0 and st.along > 0
    double = seat_stiffness(IsotropicMaterial(E=2 * PLASTIC.E, nu=PLASTIC.nu, rho=1.0), 0.018, 0.0065,
                            extent=2.0, per_strip=2)
    assert double.normal == pytest.approx(2 * st.normal, rel=1e-10)
    assert double.along == pytest.approx(2 * st.along, rel=1e-10)


def test_tributary_lengths_integrate_exactly() -> None:
    """Trapezoid (hex8) and Simpson (hex20) weights integrate a constant exactly, and Simpson's
    a cubic too."""
    s = np.linspace(0.0, 0.03, 7)  # three hex20 elements: faces and mid-stations
    w2 = tributary_lengths(s, 2)
    assert w2.sum() == pytest.approx(0.03, rel=1e-14)
    assert w2 @ s**3 == pytest.approx(0.03**4 / 4, rel=1e-12)
    w1 = tributary_lengths(s, 1)
    assert w1.sum() == pytest.approx(0.03, rel=1e-14)
    with pytest.raises(InputError, match="odd count"):
        tributary_lengths(s[:-1], 2)


def test_bad_seat_input_is_refused() -> None:
    with pytest.raises(InputError, match="thickness must be a positive length"):
        seat_stiffness(PLASTIC, -0.01, 0.005)
    with pytest.raises(InputError, match="width must be a positive length"):
        seat_stiffness(PLASTIC, 0.01, 0.0)


def test_bad_supports_tables_are_refused() -> None:
    """The recipe's [supports] table: unknown fields and values outside their ranges are named."""
    from types import SimpleNamespace

    from cadfem.analyses.clamp_supports import SupportSpec, support_spec

    def recipe(**table):
        return SimpleNamespace(path="meshes/clamp_test.toml", raw={"supports": table})

    with pytest.raises(InputError, match=r"meshes/clamp_test.toml: \[supports\] has unknown fields seat_E"):
        support_spec(recipe(seat_E=1e9))
    with pytest.raises(InputError, match="seat must be one of bonded, elastic, rigid, got 'glued'"):
        support_spec(recipe(seat="glued"))
    with pytest.raises(InputError, match="load must be one of washer, point"):
        support_spec(recipe(load="screw"))
    with pytest.raises(InputError, match="toe_friction must be >= 0"):
        support_spec(recipe(toe_friction=-0.1))
    with pytest.raises(InputError, match="seat_bond_gap must be a positive number"):
        support_spec(recipe(seat_bond_gap_m=0.0))
    spec = support_spec(recipe(rail_pad="none", seat="rigid", load="point", toe_friction=0.0))
    assert spec == SupportSpec(toe_friction=0.0, rail_pad=None, seat="rigid", load="point")
