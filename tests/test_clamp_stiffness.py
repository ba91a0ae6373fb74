"""Clamp lateral / longitudinal stiffness on a coarse Skl 14 mesh (small strains, stuck toes,
the foot held at its preloaded height): the mirror symmetry of the longitudinal response,
linearity, the rail-seat combination of the two clamps of a fastening, and the Coulomb toes
(study Table 8: mu = 0.1), which slide once the toe force reaches mu N."""

from __future__ import annotations

import numpy as np
import pytest

from cadfem.analyses.clamp_stiffness import clamp_stiffness
from cadfem.analyses.preload import preload_analysis
from cadfem.components.clamp import build_clamp
from cadfem.errors import InputError
from cadfem.recipe import component_recipe

D = (1e-4, 5e-4, 1e-3)


@pytest.fixture(scope="module")
def preloaded():
    cm = build_clamp(component_recipe("skl14"), layer=0.015)
    return preload_analysis(cm, cm.nominal_deflection, kinematics="linear")


@pytest.fixture(scope="module")
def longitudinal(preloaded):
    return clamp_stiffness(preloaded, "longitudinal", D)


@pytest.fixture(scope="module")
def lateral(preloaded):
    return clamp_stiffness(preloaded, "lateral", D)


def test_longitudinal_response_is_antisymmetric_and_linear(longitudinal) -> None:
    """The clamp is its own mirror image in x = 0: moving the foot by -d gives exactly the
    opposite force of +d; with small strains and stuck toes the line is straight."""
    st = longitudinal
    assert np.allclose(st.clamp_force_neg, -st.clamp_force_pos, rtol=1e-6)
    assert np.allclose(st.clamp_force_pos / np.asarray(D), st.clamp_force_pos[-1] / D[-1], rtol=1e-6)
    assert st.stiffness_per_clamp > 0
    # both clamps of a rail seat see the same longitudinal motion
    assert np.allclose(st.rail_seat_force, 2.0 * st.clamp_force_pos, rtol=1e-12)
    assert st.stiffness == pytest.approx(2.0 * st.stiffness_per_clamp, rel=1e-6)


def test_lateral_rail_seat_combines_the_mirrored_clamps(lateral, longitudinal) -> None:
    """A lateral rail motion d is +d for one clamp and -d for its mirror image on the other
    side of the rail: the rail-seat force is F(d) - F(-d)."""
    st = lateral
    assert np.all(st.clamp_force_pos > 0) and np.all(st.clamp_force_neg < 0)
    assert np.allclose(st.rail_seat_force, st.clamp_force_pos - st.clamp_force_neg, rtol=1e-12)
    # straight to 1e-5: the elastic seats and the washer are unilateral, so the edges of the
    # loops' and the middle bend's contact patches move with the rail (the loop rolls on its
    # seat), and the contacts are converged to a 1 um penetration; measured deviation 3e-6
    assert np.allclose(st.rail_seat_force / np.asarray(D), st.stiffness, rtol=1e-5)
    # the arms run laterally: along them the clamp is stiffer than across them (study 3.2)
    assert st.stiffness > longitudinal.stiffness


def test_stiffness_input_is_checked(preloaded) -> None:
    with pytest.raises(InputError, match="direction must be one of lateral, longitudinal"):
        clamp_stiffness(preloaded, "vertical")
    with pytest.raises(InputError, match="increasing positive"):
        clamp_stiffness(preloaded, "lateral", (1e-3, 5e-4))


def test_coulomb_toes_slide_at_the_friction_limit(preloaded, lateral) -> None:
    """With Coulomb toes (mu = 0.1) the installation has left the toes sliding outwards on the
    cone, so the friction cannot add resistance in that direction and can at most reverse in
    the other: the lateral force of one clamp stays within 2 mu N of the preload's (plus the
    1:14 foot normal's share of the toe-force change), and once the toes slide it stops
    growing (a plateau, unlike the stuck toes' line)."""
    from cadfem.fe.contact import FRICTION_RTOL

    st = clamp_stiffness(preloaded, "lateral", D, toes="friction")
    mu = preloaded.spec.toe_friction
    N = preloaded.at.clamp_force
    F = np.concatenate([st.clamp_force_pos, st.clamp_force_neg])
    assert np.abs(F).max() <= 2.0 * mu * N * (1.0 + 1.0 / 14.0)
    # sliding at 0.5 and 1 mm in both directions: some toe is on the cone, the force flat
    for use in (st.friction_use_pos[1:], st.friction_use_neg[1:]):
        assert np.allclose(use, 1.0, atol=10 * FRICTION_RTOL)
    assert st.clamp_force_neg[2] == pytest.approx(st.clamp_force_neg[1], rel=1e-2)
    # far below the stuck toes' resistance
    assert np.abs(F).max() < 0.25 * lateral.clamp_force_pos[-1]
