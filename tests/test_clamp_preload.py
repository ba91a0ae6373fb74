"""Clamp preload on a coarse Skl 14 mesh: equilibrium, symmetry, the linear limit of the
nonlinear model, the wire-diameter scaling, and a clear error when Newton cannot follow.
(The production-mesh figures against Table 11 are in docs/benchmarks.md; bench/preload.py.)"""

from __future__ import annotations

import numpy as np
import pytest

from cadfem.analyses.preload import preload_analysis
from cadfem.components.clamp import build_clamp
from cadfem.errors import SolverError
from cadfem.fe.nonlinear import NewtonOptions
from cadfem.recipe import component_recipe

LAYER = 0.015  # coarse: 15 mm hex20 layers along the wire


@pytest.fixture(scope="module")
def clamp():
    return build_clamp(component_recipe("skl14"), layer=LAYER)


@pytest.fixture(scope="module")
def linear12(clamp):
    return preload_analysis(clamp, 0.012, kinematics="linear", curve=[0.006])


def test_preload_is_in_equilibrium_and_symmetric(clamp, linear12) -> None:
    res = linear12
    p = res.at
    # the two toes (and the two loops) of the symmetric clamp carry the same force
    assert p.toe_forces[0] == pytest.approx(p.toe_forces[1], rel=1e-8)
    assert p.seat_forces[0] == pytest.approx(p.seat_forces[1], rel=1e-8)
    assert p.clamp_force > 0 and p.seat_forces.min() >= 0
    # the washer load: no prescribed dof, the contacts alone hold the clamp; the forces of
    # rail foot (normal + friction), seats (normal + ties) and washer balance exactly
    ck = res.solution.checkpoints[-1]
    assert ck.load_factor == pytest.approx(1.0)
    total = sum(np.asarray(f).sum(axis=0) for f in ck.contact_forces)
    assert np.abs(total).max() <= 1e-6 * p.middle_bend_force
    # vertical: the washer's push = the upward reactions of foot and seats
    up = -sum(np.asarray(f)[:, 2].sum() for f in ck.contact_forces[:2])
    assert p.middle_bend_force == pytest.approx(up, rel=1e-6)
    # the apex followed the washer down to the contact tolerance (1 um)
    node = clamp.mesh.node_sets["middle_bend"][0]
    assert res.u[3 * node + 2] == pytest.approx(0.012, abs=1e-6)
    assert 0.0 <= p.washer_penetration <= 1e-6
    # the foot sank into its Zw 700 pad under the two clamps of the rail seat
    from cadfem.data.rail_pads import rail_pad

    F_pad = 2.0 * p.clamp_force * nz_of(clamp)
    assert p.pad_deflection == pytest.approx(rail_pad("Zw700").deflection(F_pad), abs=1e-6)
    # the curve point at 6 mm: about half the force (small strains; the pad's and the
    # friction's non-linearities are second order)
    half = res.curve[0]
    assert half.deflection == pytest.approx(0.006)
    assert half.clamp_force == pytest.approx(0.5 * p.clamp_force, rel=2e-2)


def nz_of(clamp) -> float:
    """Vertical share of the rail-foot normal (1:14 slope)."""
    return float(-clamp.foot_normal[2])


def test_nonlinear_preload_reduces_to_linear_at_small_deflection(clamp) -> None:
    """At 0.05 mm (1/240 of the installation) the TL SVK and small-strain forces agree to 1e-3
    (their difference is of the order of the rotations, ~deflection / lever)."""
    d = 5e-5
    lin = preload_analysis(clamp, d, kinematics="linear")
    nl = preload_analysis(clamp, d, kinematics="nonlinear", options=NewtonOptions(initial_step=1.0, max_step=1.0))
    assert nl.at.clamp_force == pytest.approx(lin.at.clamp_force, rel=1e-3)
    assert nl.at.middle_bend_force == pytest.approx(lin.at.middle_bend_force, rel=1e-3)


def test_preload_scales_with_the_wire_stiffness(clamp, linear12) -> None:
    """Same centre-line, wire 15 % thicker: bending and torsion of a round wire scale with
    d^4 (1.749); the contact points move with the wire surface, so the exponent is 4 +- 0.3."""
    thick = build_clamp(component_recipe("skl14"), layer=LAYER, wire_scale=1.15)
    res = preload_analysis(thick, 0.012, kinematics="linear")
    exponent = np.log(res.at.clamp_force / linear12.at.clamp_force) / np.log(1.15)
    assert exponent == pytest.approx(4.0, abs=0.3)


def test_newton_failure_reports_the_deflection_reached(clamp) -> None:
    """Newton limited to 2 iterations cannot converge: the steps are cut, then a SolverError
    states the middle-bend deflection reached."""
    opts = NewtonOptions(max_iterations=2, initial_step=0.5, max_step=0.5, min_step=0.2)
    with pytest.raises(SolverError, match=r"cut \d+ times .*Load reached: middle-bend deflection [0-9.]+ mm of 12\.000 mm"):
        preload_analysis(clamp, 0.012, kinematics="nonlinear", options=opts)


def test_bad_deflection_is_refused(clamp) -> None:
    from cadfem.errors import InputError

    with pytest.raises(InputError, match="deflection must be a positive length"):
        preload_analysis(clamp, -0.001)
    with pytest.raises(InputError, match="kinematics must be 'nonlinear' or 'linear'"):
        preload_analysis(clamp, 0.012, kinematics="plastic")
