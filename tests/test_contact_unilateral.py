"""Unilateral node-to-plane contact: a block pressed onto and pulled off a rigid plane.

With nu = 0 and the top face held, pressing the block by delta gives the uniaxial force
E A delta / H exactly (small strains); pulling it releases the contact completely (no tensile
contact force, the block lifts by the pull); the augmented-Lagrange updates remove the penalty
penetration; nodes stuck to a moving obstacle follow it tangentially.
"""

from __future__ import annotations

import numpy as np
import pytest

from cadfem.errors import InputError
from cadfem.fe.constraints import node_dofs
from cadfem.fe.contact import FRICTION_RTOL, PlaneContact, penalty_stiffness
from cadfem.fe.material import IsotropicMaterial
from cadfem.fe.nonlinear import (
    LinearElasticModel,
    NewtonOptions,
    TotalLagrangianSVK,
    solve_static_nonlinear,
)
from cadfem.mesh.structured import box_mesh

MAT = IsotropicMaterial(E=2.1e11, nu=0.0, rho=7850.0)
W, H = 0.02, 0.01  # block width (x, y) and height (z) [m]
A = W * W


def block(order: int = 1):
    mesh = box_mesh((W, W, H), (2, 2, 2), order=order)
    bottom, top = mesh.node_sets["z0"], mesh.node_sets["z1"]
    return mesh, bottom, top


def plane(nodes: np.ndarray, **kw) -> PlaneContact:
    """The rigid plane z = 0 under the block, normal +z (towards the block)."""
    k = kw.pop("penalty", penalty_stiffness(MAT.E, H / 2))
    return PlaneContact(nodes, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], k, **kw)


def push(model, top, contact, dz: float, **opts):
    dofs = node_dofs(top)
    values = np.zeros((top.size, 3))
    values[:, 2] = dz
    return solve_static_nonlinear(model, prescribed_dofs=dofs, prescribed_values=values.ravel(),
                                  contacts=[contact], options=NewtonOptions(initial_step=1.0, **opts))


def test_pressed_block_carries_the_uniaxial_force() -> None:
    mesh, bottom, top = block()
    c = plane(bottom, tolerance=1e-12)
    delta = 1e-5
    res = push(LinearElasticModel(mesh, MAT), top, c, -delta)
    ck = res.final
    N = c.normal_forces(ck.contact_forces[0])
    assert N.min() > 0.0  # every bottom node bears
    assert N.sum() == pytest.approx(MAT.E * A * delta / H, rel=1e-6)
    assert -ck.reactions[2::3].sum() == pytest.approx(N.sum(), rel=1e-9)  # equilibrium
    # the augmented-Lagrange updates leave a penetration below the tolerance
    assert -c.gaps(mesh.nodes, ck.u).min() <= 1e-12


def test_pure_penalty_penetrates_by_force_over_stiffness() -> None:
    mesh, bottom, top = block()
    k = penalty_stiffness(MAT.E, H / 2)
    c = plane(bottom, penalty=k)
    res = push(LinearElasticModel(mesh, MAT), top, c, -1e-5, max_augmentations=0)
    ck = res.final
    N = c.normal_forces(ck.contact_forces[0])
    g = c.gaps(mesh.nodes, ck.u)
    assert np.allclose(N, -k * g, rtol=1e-12)  # N = k (penetration)
    # the penetration softens the support: the force is below the exact one by about the
    # ratio of the block's stiffness to the springs' (a 1-percent-level effect here)
    exact = MAT.E * A * 1e-5 / H
    assert 0.9 * exact < N.sum() < exact


@pytest.mark.parametrize("kinematics", ["linear", "nonlinear"])
def test_contact_releases_when_pulled(kinematics: str) -> None:
    """Press, then pull the top 3x as far the other way: at every state above the plane the
    contact force is exactly zero, the bottom lifts with the top, nothing holds it down."""
    mesh, bottom, top = block()
    model = (LinearElasticModel if kinematics == "linear" else TotalLagrangianSVK)(mesh, MAT)
    c = plane(bottom, tolerance=1e-12)
    delta = 1e-5
    # continuation from pressed (-delta) to pulled (+2 delta): lambda = 1/3 at the release
    pressed = solve_static_nonlinear(model, prescribed_dofs=node_dofs(top), prescribed_values=np.tile([0, 0, -delta], top.size),
                                     contacts=[c], options=NewtonOptions(initial_step=1.0))
    u0 = pressed.final.u
    res = solve_static_nonlinear(
        model, prescribed_dofs=node_dofs(top), prescribed_values=np.tile([0, 0, 3 * delta], top.size),
        contacts=[c], u0=u0, multipliers0=pressed.final.multipliers, checkpoints=[0.25, 0.5, 1.0],
        options=NewtonOptions(initial_step=0.25, max_step=0.25))
    f_pressed = c.normal_forces(pressed.final.contact_forces[0]).sum()
    stretch = 1.0 - delta / H
    # small strains: E A delta / H; St Venant-Kirchhoff: the nominal stress E s (s^2 - 1) / 2
    exact = MAT.E * A * (delta / H if kinematics == "linear" else stretch * (1 - stretch**2) / 2)
    assert f_pressed == pytest.approx(exact, rel=1e-6)
    forces = [c.normal_forces(ck.contact_forces[0]).sum() for ck in res.checkpoints]
    # 1/4 of the way: top at -0.25 delta -> still pressed with a quarter of the force
    assert forces[0] == pytest.approx(0.25 * f_pressed, rel=2e-3 if kinematics == "nonlinear" else 1e-6)
    # half way (top at +0.5 delta) and at the end (+2 delta): released, no force at all
    assert forces[1] == 0.0 and forces[2] == 0.0
    for ck, lift in zip(res.checkpoints[1:], (0.5 * delta, 2.0 * delta)):
        assert np.allclose(c.gaps(mesh.nodes, ck.u), lift, rtol=1e-6, atol=1e-15)
        assert np.abs(ck.reactions).max() < 1e-6 * f_pressed


def test_moving_obstacle_presses_the_block() -> None:
    """The plane rises by m with the top held: the same force as pressing the top by m."""
    mesh, bottom, top = block()
    m = 2e-6
    c = plane(bottom, motion=[0.0, 0.0, m], tolerance=1e-12)
    res = solve_static_nonlinear(LinearElasticModel(mesh, MAT), prescribed_dofs=node_dofs(top),
                                 contacts=[c], options=NewtonOptions(initial_step=1.0))
    assert c.normal_forces(res.final.contact_forces[0]).sum() == pytest.approx(MAT.E * A * m / H, rel=1e-6)


def test_stuck_nodes_follow_the_obstacle_tangentially() -> None:
    """Bottom nodes stuck to a plane that slides by d in x (top held, block pressed): the
    bottom moves with the plane like a Dirichlet condition, to the penalty's accuracy."""
    mesh, bottom, top = block(order=2)
    model = LinearElasticModel(mesh, MAT)
    d, delta = 1e-6, 1e-5
    k = penalty_stiffness(MAT.E, H / 2, factor=1e4)
    stuck = np.ones(bottom.size, dtype=bool)
    c = plane(bottom, penalty=k, motion=[d, 0.0, 0.0], stuck=stuck, tolerance=1e-12)
    res = solve_static_nonlinear(model, prescribed_dofs=node_dofs(top), prescribed_values=np.tile([0, 0, -delta], top.size),
                                 contacts=[c], options=NewtonOptions(initial_step=1.0))
    u = res.final.u.reshape(-1, 3)
    assert np.allclose(u[bottom, 0], d, rtol=1e-3)
    assert np.allclose(u[bottom, 1], 0.0, atol=1e-3 * d)
    # reference: the bottom's x and y prescribed, its z left to the contact
    ref_c = plane(bottom, penalty=k, tolerance=1e-12)
    vals = np.concatenate([np.tile([0.0, 0.0, -delta], top.size), np.tile([d, 0.0], bottom.size)])
    ref = solve_static_nonlinear(model, prescribed_dofs=np.concatenate([node_dofs(top), node_dofs(bottom, "xy")]),
                                 prescribed_values=vals, contacts=[ref_c], options=NewtonOptions(initial_step=1.0))
    shear = c.forces(mesh.nodes, res.final.u, 1.0, res.final.multipliers[0])[0][:, 0].sum()
    shear_ref = ref.final.reactions[3 * bottom].sum()  # the support's x force on the bottom
    assert shear == pytest.approx(shear_ref, rel=1e-3)


def test_bad_contact_input_is_refused() -> None:
    with pytest.raises(InputError, match="no contact nodes"):
        PlaneContact(np.array([], dtype=int), [0, 0, 0], [0, 0, 1], 1e9)
    with pytest.raises(InputError, match="normal must not be zero"):
        PlaneContact(np.array([1]), [0, 0, 0], [0, 0, 0], 1e9)
    with pytest.raises(InputError, match="penalty must be a positive"):
        PlaneContact(np.array([1]), [0, 0, 0], [0, 0, 1], -1.0)


MU = 0.3


def _pressed_block(order: int = 1):
    """The hex8 block pressed by delta onto a frictional plane (mu = 0.3), top held."""
    mesh, bottom, top = block(order)
    model = LinearElasticModel(mesh, MAT)
    k = penalty_stiffness(MAT.E, H / 2)
    c = plane(bottom, penalty=k, friction=MU, friction_stiffness=0.01 * k, tolerance=1e-12)
    delta = 1e-5
    pressed = solve_static_nonlinear(model, prescribed_dofs=node_dofs(top),
                                     prescribed_values=np.tile([0.0, 0.0, -delta], top.size),
                                     contacts=[c], options=NewtonOptions(initial_step=1.0))
    return mesh, bottom, top, model, c, pressed


def test_friction_block_sticks_below_and_slides_at_mu_n() -> None:
    """A block under the normal load N = E A delta / H (nu = 0) is sheared by moving its top
    along x. Below mu N the bottom sticks: the friction force grows linearly with the shear
    and the bottom moves only by the elastic stick; once the demand exceeds mu N, every bottom
    node slides on the Coulomb cone and the friction force is mu N exactly (the normal force
    does not change with nu = 0), whatever the further motion."""
    _, bottom, top, model, c, pressed = _pressed_block()
    N0 = c.normal_forces(pressed.final.contact_forces[0]).sum()
    assert N0 == pytest.approx(MAT.E * A * 1e-5 / H, rel=1e-6)
    # the shear that the stuck block would need to reach mu N: the block's shear stiffness
    # G A / H in series with the stick springs (n nodes x k_f)
    Gm = MAT.E / 2.0
    k_stick = 1.0 / (H / (Gm * A) + 1.0 / (bottom.size * c.friction_stiffness))
    s_lim = MU * N0 / k_stick
    s_end = 4.0 * s_lim
    res = solve_static_nonlinear(
        model, prescribed_dofs=node_dofs(top), prescribed_values=np.tile([s_end, 0.0, 0.0], top.size),
        contacts=[c], u0=pressed.final.u, multipliers0=pressed.final.multipliers,
        checkpoints=[0.05, 0.1, 0.75, 1.0], options=NewtonOptions(initial_step=0.05, max_step=0.05))
    fx = np.array([-np.asarray(ck.contact_forces[0])[:, 0].sum() for ck in res.checkpoints])
    N = np.array([c.normal_forces(ck.contact_forces[0]).sum() for ck in res.checkpoints])
    assert np.allclose(N, N0, rtol=1e-7)  # to the Newton tolerance (rtol 1e-8 of the forces)
    # stick (0.2 and 0.4 of the limiting shear): linear, below mu N
    assert fx[0] < MU * N0 and fx[1] < MU * N0
    assert fx[1] == pytest.approx(2.0 * fx[0], rel=1e-6)
    def node_ratio(ck) -> np.ndarray:  # |f_t| / (mu N) per bottom node
        f = np.asarray(ck.contact_forces[0])
        return np.hypot(f[:, 0], f[:, 1]) / (MU * c.normal_forces(f))

    assert node_ratio(res.checkpoints[1]).max() < 1.0  # every node inside the cone
    # slide (3 and 4 times the limiting shear): every node on the cone, the Coulomb force
    for ck, f in zip(res.checkpoints[2:], fx[2:]):
        # the limit mu N* uses the normal force of the previous pass, a fixed point converged
        # to FRICTION_RTOL
        assert np.allclose(node_ratio(ck), 1.0, rtol=FRICTION_RTOL)
        assert f == pytest.approx(MU * N0, rel=1e-6)
    # sliding with constant forces the strain no longer changes: from 3 to 4 times the limiting
    # shear the whole bottom translates by the top's increment
    du = (res.checkpoints[3].u - res.checkpoints[2].u).reshape(-1, 3)[bottom, 0]
    assert np.allclose(du, 0.25 * s_end, rtol=1e-3)


def test_friction_state_is_refused_when_malformed() -> None:
    mesh, bottom, _ = block()
    c = plane(bottom, friction=MU)
    assert c.state_size == bottom.size * 5
    with pytest.raises(InputError, match="contact state must have"):
        c.forces(mesh.nodes, np.zeros(3 * mesh.n_nodes), 0.0, np.zeros(3))
    with pytest.raises(InputError, match="friction must be a coefficient"):
        plane(bottom, friction=-0.1)


def test_bonded_springs_act_in_series_and_both_ways() -> None:
    """A block on bilateral foundation springs (NodeSprings, nu = 0), the springs of the bottom
    nodes in proportion to their share of the bottom face (hex8 2 x 2: corners 1/16, edges 1/8,
    centre 1/4 of k_total), so that the bottom stays plane: pressing the top by delta gives
    exactly the series force delta / (H / (E A) + 1 / k_total), and pulling it gives the
    opposite force (the bond holds in tension, unlike the unilateral contact)."""
    from cadfem.fe.contact import NodeSprings

    mesh, bottom, top = block()
    X = mesh.nodes
    shares = np.array([(1 + (0 < x < W)) * (1 + (0 < y < W)) for x, y in np.round(X[bottom, :2], 12)]) / 16.0
    assert shares.sum() == pytest.approx(1.0)
    k_total = MAT.E * A / H  # as stiff as the block: the series force is half the rigid one
    springs = NodeSprings(bottom, [0.0, 0.0, 1.0], k_total * shares, 0.5 * k_total * shares)
    model = LinearElasticModel(mesh, MAT)
    delta = 1e-5
    exact = delta / (H / (MAT.E * A) + 1.0 / k_total)
    for sign in (-1.0, 1.0):  # press, pull
        res = solve_static_nonlinear(model, prescribed_dofs=node_dofs(top),
                                     prescribed_values=np.tile([0.0, 0.0, sign * delta], top.size),
                                     contacts=[springs], options=NewtonOptions(initial_step=1.0))
        N = springs.normal_forces(res.final.contact_forces[0]).sum()
        assert N == pytest.approx(-sign * exact, rel=1e-9)
        uz = res.final.u.reshape(-1, 3)[bottom, 2]
        assert np.allclose(uz, sign * delta * 0.5, rtol=1e-9)  # the bottom stays plane
    with pytest.raises(InputError, match="normal_stiffness must be"):
        NodeSprings(bottom, [0.0, 0.0, 1.0], np.ones(3), 1.0)
