"""Virtual lab test physics: a rail seat with linear springs against hand calculations, and a
rail on infinitely stiff supports against the FE model's own web bending (coarse rail body)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_labtest_common import (  # noqa: F401
    COARSE,
    coarse_lab_body,
    coarse_strip_body,
    fake_lab_body,
    frozen_components,
)

from cadfem.data.rail_pads import RailPad
from mbs.analyses.labtest import (
    LOAD_INTERFACE,
    LOAD_REFERENCE_M,
    RAIL_RECIPE,
    SEAT_INTERFACE,
    load_resultant,
    summarize,
)
from mbs.track.assembly import solve_rail_on_seats
from mbs.track.fastening import FasteningSetup
from mbs.track.params import ClampFigures
from mbs.track.recipe import load_fastening_recipe

FOOT_Z = 0.172


def linear_setup(k_v: float, shear_ratio: float) -> FasteningSetup:
    """No clamps, no guide plates (their gaps never close), a linear pad k_v [N/m] with elastic shear."""
    rec = load_fastening_recipe(overrides={"clamps.per_rail_seat": 0, "pad.shear_ratio": shear_ratio,
                                           "pad.shear_law": "elastic", "guide_plate.gap_m": 0.01})
    d = np.array([0.0, 1.0])
    pad = RailPad("linear", 0.18, 0.15, 0.007, d, k_v * d, k_v, 1.0, "test: linear pad")
    clamp = ClampFigures("none", 0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0, 0.02, {})
    return FasteningSetup(pad, 1.0, clamp, 0.0, None, 1.0, rec)


def test_rail_seat_is_a_rigid_body_on_springs(coarse_lab_body):  # noqa: F811
    """Clamps and guide plates removed, a linear pad: the rail seat moves as a rigid foot on the
    pad's vertical, rotational (k b^2 / 12) and shear springs carrying the load's resultant."""
    k_v, ratio = 300e6, 0.2
    setup = linear_setup(k_v, ratio)
    P, alpha, X = 30e3, math.radians(20.0), 0.015  # the line through the head flank (X of C, D)
    load = load_resultant(P, alpha, X, setup.recipe)
    sol = solve_rail_on_seats(coarse_lab_body, [SEAT_INTERFACE], setup, [load])
    out = summarize(sol, setup)
    assert out["element_forces"]["pad_points_lifted"] == 0
    # hand calculation: resultant moved to the seat reference (foot underside below the load)
    F = np.asarray(load.force_N)
    seat = np.array([LOAD_REFERENCE_M[0], 0.0, FOOT_Z])
    M = np.asarray(load.torque_Nm) + np.cross(np.asarray(LOAD_REFERENCE_M) - seat, F)
    b = setup.recipe.number("rail_foot", "width_m")
    k_s = ratio * k_v
    theta = M[0] / (k_v * b**2 / 12.0)
    assert out["rail_foot_vertical_mm"] == pytest.approx(F[2] / k_v * 1e3, rel=1e-5)
    assert out["rail_foot_lateral_mm"] == pytest.approx(F[1] / k_s * 1e3, rel=1e-5)
    assert math.radians(out["rail_rotation_deg"]) == pytest.approx(theta, rel=1e-4)
    # the pad's resultant and moment balance the load (exact statics of one rail seat)
    assert out["element_forces"]["pad_resultant_N"] == pytest.approx(F[2], rel=1e-8)
    assert out["element_forces"]["pad_moment_about_x_Nm"] == pytest.approx(M[0], rel=1e-6)


def _fe_head_displacement(load) -> float:
    """Gauge-point lateral displacement [m] of the coarse FE rail with the seat patch fixed and the
    load spread over the load patch as the rbe3 coupling spreads it (cadfem FE, no reduction)."""
    from cadfem.build import build_component
    from cadfem.fe.assembly import assemble
    from cadfem.fe.constraints import node_dofs
    from cadfem.fe.static import solve_static
    from cadfem.recipe import load_recipe
    from cadfem.reduce.component import recipe_material, tributary_areas
    from cadfem.reduce.selectors import interfaces_from_recipe

    recipe = load_recipe(RAIL_RECIPE).with_overrides(layer=float(COARSE[1]) * 1e-3)
    mesh = build_component(recipe).mesh
    itfs = {i.name: i for i in interfaces_from_recipe(recipe.raw, "labtest", mesh.nodes, mesh.node_sets,
                                                       where="test", area_weights=lambda s: tributary_areas(mesh, s))}
    K = assemble(mesh, recipe_material(recipe)).K
    seat, patch = itfs[SEAT_INTERFACE], itfs[LOAD_INTERFACE]
    # rbe3 load distribution: f_j = w_j G_j (sum w G^T G)^-1 [F; M], G_j = [I, -(x_j - r)~]
    rel = mesh.nodes[patch.nodes] - patch.reference
    G = np.zeros((rel.shape[0], 3, 6))
    G[:, :, :3] = np.eye(3)
    G[:, 0, 4], G[:, 0, 5] = rel[:, 2], -rel[:, 1]
    G[:, 1, 3], G[:, 1, 5] = -rel[:, 2], rel[:, 0]
    G[:, 2, 3], G[:, 2, 4] = rel[:, 1], -rel[:, 0]
    A = np.einsum("n,nci,ncj->ij", patch.weights, G, G)
    lam = np.linalg.solve(A, np.concatenate([load.force_N, load.torque_Nm]))
    f = np.zeros(K.shape[0])
    f[node_dofs(patch.nodes)] = np.einsum("n,nci,i->nc", patch.weights, G, lam).ravel()
    u = solve_static(K, f, fixed_dofs=node_dofs(seat.nodes))
    up = u.reshape(-1, 3)[patch.nodes]
    tr = np.linalg.solve(A, np.einsum("n,nci,nc->i", patch.weights, G, up))  # rbe3 fit [t, theta]
    gauge = np.array([0.0, -0.036, 0.014]) + np.asarray(LOAD_REFERENCE_M) - patch.reference
    return float(tr[1] + np.cross(tr[3:], gauge)[1])


@pytest.mark.slow
def test_stiff_supports_give_the_rails_own_web_bending(coarse_lab_body):  # noqa: F811
    """Infinitely stiff pad and shear: the head moves by the rail's own deformation only, as the
    FE model of the same mesh with the foot underside held computes it."""
    setup = linear_setup(1e12, 1.0)
    load = load_resultant(75e3, math.radians(33.0), 0.015, setup.recipe)
    sol = solve_rail_on_seats(coarse_lab_body, [SEAT_INTERFACE], setup, [load])
    out = summarize(sol, setup)
    # the supports give way by 1e-12 of their stiffness: the seat's rigid motion (its lateral shift
    # and roll times the 158 mm lever) moves the gauge point by < 2 um
    rigid_mm = abs(out["rail_foot_lateral_mm"]) + abs(math.radians(out["rail_rotation_deg"])) * 158.0
    assert rigid_mm < 2e-3
    ref_mm = _fe_head_displacement(load) * 1e3
    assert ref_mm > 0.05  # the web bends measurably
    assert out["rail_head_lateral_mm"] == pytest.approx(ref_mm, abs=rigid_mm + 1e-4)


def test_middle_bend_stop_closes_as_a_spring_on_the_rigid_foot(coarse_lab_body):  # noqa: F811
    """A linear pad, clamps with constant toe forces (no rate, no tangential stiffness) and their
    middle-bend stops (installed clearance c, stiffness k_st at y = -+73 mm): the gauge-side stop closes and the seat's vertical w and roll
    theta solve the small-rotation equilibrium of a rigid foot on the pad plus one unilateral spring,
        k_v w - k_st (theta y - w - c) = F_z,    K_r theta + k_st (theta y - w - c) y = M_x,
    (K_r = k_v b^2 / 12); the stop's force is k_st (theta y - w - c) and the field-side stop stays open."""
    k_v, ratio, c, k_st = 300e6, 0.2, 2e-5, 100e6
    rec = load_fastening_recipe(overrides={"pad.shear_ratio": ratio, "pad.shear_law": "elastic",
                                           "guide_plate.gap_m": 0.01, "clamps.skl21.stop_clearance_m": c,
                                           "clamps.stop_stiffness_N_per_m": k_st})
    d = np.array([0.0, 1.0])
    pad = RailPad("linear", 0.18, 0.15, 0.007, d, k_v * d, k_v, 1.0, "test: linear pad")
    clamp = ClampFigures("skl21", 0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0, 0.02, {}, 0.010)
    P_clamp = 25e3  # constant toe forces (rate 0): the pad stays compressed all across (no lift-off)
    setup = FasteningSetup(pad, 1.0, clamp, P_clamp, None, 1.0, rec)
    load = load_resultant(40e3, math.radians(33.0), 0.015, setup.recipe)
    out = summarize(solve_rail_on_seats(coarse_lab_body, [SEAT_INTERFACE], setup, [load]), setup)
    F = np.asarray(load.force_N)
    seat = np.array([LOAD_REFERENCE_M[0], 0.0, FOOT_Z])
    M = np.asarray(load.torque_Nm) + np.cross(np.asarray(LOAD_REFERENCE_M) - seat, F)
    b = rec.number("rail_foot", "width_m")
    y = 0.5 * b - rec.number("clamps", "toe_inset_m") + 0.010
    A = np.array([[k_v + k_st, -k_st * y], [-k_st * y, k_v * b**2 / 12.0 + k_st * y**2]])
    # w: the settlement after installation (the clearance c is the installed one)
    w, theta = np.linalg.solve(A, [F[2] - k_st * c, M[0] + k_st * c * y])
    f_stop = k_st * (theta * y - w - c)
    w1 = 2.0 * P_clamp / k_v
    assert f_stop > 0.0
    assert out["element_forces"]["pad_points_lifted"] == 0
    assert out["middle_bend_stop_contact"]["clamp_gauge.middle_bend_stop"]["closed"]
    assert not out["middle_bend_stop_contact"]["clamp_field.middle_bend_stop"]["closed"]
    # small-rotation hand calculation, theta ~ 3e-3 rad: second-order terms ~ theta / 2 of y theta
    assert math.radians(out["rail_rotation_deg"]) == pytest.approx(theta, rel=3e-3)
    assert out["rail_foot_vertical_mm"] == pytest.approx((w1 + w) * 1e3, rel=3e-3)
    assert out["element_forces"]["middle_bend_stops_N"]["clamp_gauge.middle_bend_stop"] == pytest.approx(f_stop, rel=3e-3)
    # exact statics: the pad carries the load's vertical component plus the stop force
    f_stop_got = out["element_forces"]["middle_bend_stops_N"]["clamp_gauge.middle_bend_stop"]
    assert out["element_forces"]["pad_resultant_N"] == pytest.approx(F[2] + 2.0 * P_clamp + f_stop_got, rel=1e-8)


def test_flexible_foot_strips_balance_and_add_flange_bending(fake_lab_body, monkeypatch):  # noqa: F811
    """The foot as 4 strips (the default): the pad's total force equals the load's vertical component
    plus the clamp toe and middle-bend stop forces (exact statics), and the flange's own bending
    makes the head move more than on the rigid (rbe2) foot underside."""
    from mbs.analyses import labtest

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    inp = labtest.LabTestInput("C", "skl14", "zw687", 70e6)
    out = {sup: labtest.run_labtest(inp, recipe=load_fastening_recipe(overrides={"rail_foot.labtest_support": sup}))
           for sup in ("strips", "rbe2")}
    for sup, o in out.items():
        assert o["fastening"]["foot_support"] == sup
        ef = o["element_forces"]
        V = o["load"]["vertical_kN"] * 1e3
        assert ef["pad_resultant_N"] == pytest.approx(V + sum(ef["clamp_toes_N"].values())
                                                      + sum(ef["middle_bend_stops_N"].values()), rel=1e-6)
        # the lumped spring carries the load's lateral component
        assert ef["lateral_lumped_N"] == pytest.approx(o["load"]["lateral_kN"] * 1e3, rel=1e-6)
    assert out["strips"]["rail_head_lateral_mm"] > out["rbe2"]["rail_head_lateral_mm"]


@pytest.mark.parametrize("category, X, depth_mm, y_mm", [("C", 0.015, 29.0, -36.735), ("E", 0.075, 89.0, -8.25)])
def test_load_line_passes_through_the_gauge_side_surface(category: str, X: float, depth_mm: float, y_mm: float) -> None:
    """EN 13481-2: the line of action passes X below the gauge line through the rail's gauge-side
    surface (C: the head flank, 1:20 below the 72 mm head width; E: the 16.5 mm web). Its moment
    about the foot-underside centre against the hand value L h - V |y| (h above the foot)."""
    rec = load_fastening_recipe()
    P, alpha = 100e3, math.radians(40.0)
    load = load_resultant(P, alpha, X, rec)
    F, T = np.array(load.force_N), np.array(load.torque_Nm)
    foot = np.array([LOAD_REFERENCE_M[0], 0.0, FOOT_Z])
    T_foot = T + np.cross(np.asarray(LOAD_REFERENCE_M) - foot, F)
    L, V = P * math.sin(alpha), P * math.cos(alpha)
    hand = L * (FOOT_Z - depth_mm * 1e-3) - V * abs(y_mm) * 1e-3
    assert abs(T_foot[0]) == pytest.approx(hand, rel=1e-5)
    assert T_foot[1] == pytest.approx(0.0, abs=1e-9) and T_foot[2] == pytest.approx(0.0, abs=1e-6 * hand)


def _elastic_block_solution(body, setup, load, stiffness: float | None = None):
    """Solve the linear rail seat on the recipe's elastic block (or with every bearing stiffness
    ``stiffness`` [N/m, N m/rad]); returns (summary, block)."""
    from mbs.analyses.labtest import BLOCK, SleeperBlock, sleeper_block

    blk = sleeper_block(setup.recipe)
    if stiffness is not None:
        blk = SleeperBlock(blk.length_m, blk.width_m, blk.height_m, (stiffness,) * 6)
    sol = solve_rail_on_seats(body, [SEAT_INTERFACE], setup, [load], supports=[f"{BLOCK}.seat"],
                              extra=blk.scenario(FOOT_Z))
    return summarize(sol, setup, block=f"{BLOCK}.seat"), blk


def test_elastic_sleeper_block_carries_the_load_on_its_bearing(coarse_lab_body):  # noqa: F811
    """The rail seat (linear pad, no clamps) on the elastic block: the block's bearing carries the
    load's resultant, so the block moves by K^-1 times the load's wrench about the centre of its
    base (exact statics of a rigid block on a linear 6-DOF bearing, small rotations); relative to
    the block the rail moves as on the rigid block (what transducers on the sleeper read)."""
    setup = linear_setup(300e6, 0.2)
    load = load_resultant(30e3, math.radians(20.0), 0.015, setup.recipe)
    out, blk = _elastic_block_solution(coarse_lab_body, setup, load)
    F, T = np.asarray(load.force_N), np.asarray(load.torque_Nm)
    base = np.array([0.3, 0.0, FOOT_Z + blk.height_m])
    M = T + np.cross(np.asarray(LOAD_REFERENCE_M) - base, F)
    k = np.asarray(blk.stiffness)
    theta = M / k[3:]
    # the seat reference lies h above the base centre: its displacement adds theta x (0, 0, -h)
    seat = F / k[:3] + np.cross(theta, [0.0, 0.0, -blk.height_m])
    b = out["sleeper_block"]
    assert math.radians(b["roll_deg"]) == pytest.approx(theta[0], rel=2e-3)
    assert b["lateral_mm"] == pytest.approx(seat[1] * 1e3, rel=2e-3)
    assert b["vertical_mm"] == pytest.approx(seat[2] * 1e3, rel=2e-3)
    rigid = summarize(solve_rail_on_seats(coarse_lab_body, [SEAT_INTERFACE], setup, [load]), setup)
    for key in ("rail_head_lateral_mm", "rail_foot_lateral_mm", "rail_foot_vertical_mm"):
        assert out[key] == pytest.approx(rigid[key], rel=2e-3, abs=1e-4)
        # the absolute motion is the relative one plus the block's
        assert abs(b["absolute"][key] - out[key]) > 1e-3
    assert math.radians(out["rail_rotation_deg"]) == pytest.approx(math.radians(rigid["rail_rotation_deg"]), rel=2e-3)


def test_stiff_sleeper_block_bearing_is_the_rigid_block(coarse_lab_body):  # noqa: F811
    """The recipe's stiffest bearing (1e12 N/m, over 3000 times the pad): absolute and relative
    displacements both approach the rigid block's (the ground), the block's own motion being
    about 3e-4 of the rail's."""
    setup = linear_setup(300e6, 0.2)
    rec = load_fastening_recipe(overrides={"clamps.per_rail_seat": 0, "pad.shear_ratio": 0.2,
                                           "pad.shear_law": "elastic", "guide_plate.gap_m": 0.01,
                                           "sleeper.elastic_vertical_N_per_m": 1e12,
                                           "sleeper.elastic_lateral_N_per_m": 1e12})
    setup = FasteningSetup(setup.pad, 1.0, setup.clamp, 0.0, None, 1.0, rec)
    load = load_resultant(30e3, math.radians(20.0), 0.015, setup.recipe)
    out, _ = _elastic_block_solution(coarse_lab_body, setup, load)
    rigid = summarize(solve_rail_on_seats(coarse_lab_body, [SEAT_INTERFACE], setup, [load]), setup)
    for key in ("rail_head_lateral_mm", "rail_foot_lateral_mm", "rail_foot_vertical_mm"):
        assert out["sleeper_block"]["absolute"][key] == pytest.approx(rigid[key], rel=1e-3)
        assert out[key] == pytest.approx(rigid[key], rel=1e-3)


def test_repeated_loading_friction_hysteresis_by_hand(coarse_lab_body):  # noqa: F811
    """Repeated loading (3 load applications) of a rigid foot held laterally by the pad's friction
    (mu N, N the pad force: the load's V plus two constant clamp forces 2 P_c) and the field-side
    guide plates (no gap, k_g): under load the pad slides, u_peak = (L - mu (2 P_c + V)) / k_g; taken
    off, the plates push the rail back until the pad slides the other way at mu 2 P_c, so
    u_res = mu 2 P_c / k_g remains; every reload reaches the same peak (shakedown at once)."""
    from mbs.analyses.labtest import cycle_table

    k_v, k_g, P_c, mu = 300e6, 20e6, 5e3, 0.3
    rec = load_fastening_recipe(overrides={"pad.shear_ratio": 1.0, "pad.friction": mu, "guide_plate.gap_m": 0.0,
                                           "guide_plate.contact_height_m": 0.0, "clamps.skl21.stop_clearance_m": 0.03})
    d = np.array([0.0, 1.0])
    pad = RailPad("linear", 0.18, 0.15, 0.007, d, k_v * d, k_v, 1.0, "test: linear pad")
    clamp = ClampFigures("skl21", 0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0, 0.02, {}, 0.010)
    setup = FasteningSetup(pad, 1.0, clamp, P_c, None, k_g, rec)  # P_c per clamp, two clamps
    P, alpha = 30e3, math.radians(33.0)
    L, V = P * math.sin(alpha), P * math.cos(alpha)
    load = load_resultant(P, alpha, 0.015, rec)
    sol = solve_rail_on_seats(coarse_lab_body, [SEAT_INTERFACE], setup, [load], cycles=3)
    rows = cycle_table(sol, setup)
    u_peak = (L - mu * (2.0 * P_c + V)) / k_g
    u_res = mu * 2.0 * P_c / k_g
    assert [r["cycle"] for r in rows] == [1, 2, 3]
    for r in rows:
        assert r["rail_foot_lateral_mm"] == pytest.approx(u_peak * 1e3, rel=2e-3)
        assert r["pad_shear_sliding"]
        assert r["guide_plates_closed"] == ["guide_plate_field+", "guide_plate_field-"]
    for r in rows[:-1]:
        assert r["residual_rail_foot_lateral_mm"] == pytest.approx(u_res * 1e3, rel=2e-3)
    assert "residual_rail_foot_lateral_mm" not in rows[-1]
    # the summary is the last peak; one load application leaves no cycle history to report
    assert summarize(sol, setup)["rail_foot_lateral_mm"] == pytest.approx(rows[-1]["rail_foot_lateral_mm"])
    one = solve_rail_on_seats(coarse_lab_body, [SEAT_INTERFACE], setup, [load])
    assert summarize(one, setup)["rail_foot_lateral_mm"] == pytest.approx(u_peak * 1e3, rel=2e-3)


@pytest.mark.parametrize("category", ["C", "E"])
def test_friction_slip_needs_no_commit_within_a_half_cycle(fake_lab_body, monkeypatch, category):  # noqa: F811
    """The pad's friction keeps its slip fixed within a load ramp and commits it at the ramp's end
    (solve_rail_on_seats): exact where every sliding point moves one way through the ramp. Checked
    against the incremental law, which commits the slip after every one of 16 load steps, with a
    friction low enough (mu = 0.03) that the pad slides: the same equilibrium (displacements to
    1e-6; the pad shear force to the friction law's regularization)."""
    import mbs.track.assembly as asm
    from mbs.analyses import labtest
    from mbs.track.seat_forces import REGULARIZATION

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    inp = labtest.input_from_options({"category": category, "clamp": "skl21", "pad": "zw700",
                                      "fastening.pad.friction": "0.03"})
    ramp = labtest.run_labtest(inp)
    assert ramp["element_forces"]["pad_shear_sliding"]
    whole = asm._static

    def incremental(system, seats, K_other, q, *, load_steps, tol, start=0.0, end=1.0, **kw):
        total, n = 0, 16
        for i in range(n):
            a, b = start + (end - start) * i / n, start + (end - start) * (i + 1) / n
            q, it = whole(system, seats, K_other, q, load_steps=1, tol=tol, start=a, end=b, **kw)
            seats.commit(system.marker_states(q, np.zeros(system.n_v)))
            total += it
        return q, total

    monkeypatch.setattr(asm, "_static", incremental)
    inc = labtest.run_labtest(inp)
    for key in ("rail_head_lateral_mm", "rail_foot_lateral_mm", "rail_rotation_deg"):
        assert inc[key] == pytest.approx(ramp[key], rel=1e-6, abs=1e-9)
    # a sliding point keeps REGULARIZATION (1e-6) of its stiffness on (m - slip), and the two laws
    # commit different slips on the way: its force differs by that share of k slip (here ~2e-6 of mu N)
    assert inc["element_forces"]["pad_shear_N"]["y"] == pytest.approx(ramp["element_forces"]["pad_shear_N"]["y"],
                                                                      rel=10 * REGULARIZATION)


def test_relative_body_file_is_read_from_the_working_directory(coarse_lab_body, monkeypatch):  # noqa: F811
    """A relative ``body_file`` means the caller's working directory (it once resolved against the
    file's own folder, doubling the path): same solution as the absolute path."""
    setup = linear_setup(300e6, 0.2)
    load = load_resultant(30e3, math.radians(20.0), 0.015, setup.recipe)
    ref = summarize(solve_rail_on_seats(coarse_lab_body, [SEAT_INTERFACE], setup, [load]), setup)
    monkeypatch.chdir(coarse_lab_body.parent.parent)
    rel = coarse_lab_body.relative_to(coarse_lab_body.parent.parent)
    out = summarize(solve_rail_on_seats(rel, [SEAT_INTERFACE], setup, [load]), setup)
    assert out["rail_head_lateral_mm"] == ref["rail_head_lateral_mm"]
