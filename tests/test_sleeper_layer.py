"""The sleepers under a co-running wheelset (mbs/track/sleeper_layer.py): the three lumped springs
give the statics of two rails on fastenings on sleepers on ballast (an independent finite-element
model of both rails on discrete seats), their limits are the rigid sleepers and the free ones,
and in the runs in time the heads and sleepers start at rest and balance the wheels' forces."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve
from test_rail_beams_common import hermite_beam

from cadfem.errors import InputError
from mbs.analyses.run_in_time import run_in_time
from mbs.track.lateral_stiffness import rail_lateral_EI, winkler_point_stiffness
from mbs.track.sleeper_layer import lumped_sleepers
from mbs.vehicles.layouts import RailSupport, SleeperSupport, lateral_model
from mbs.vehicles.recipe import load_vehicle
from mbs.vehicles.wheelset_forces import WheelsetForces
from mbs.vehicles.wheelset_table import HEADS_EXTENSION, wheelset_table

EI = rail_lateral_EI("60E2")


def _two_rails_on_sleepers(k_seat: float, k_sleeper: float, spacing: float, loads: tuple[float, float],
                           seats: int = 400, per_bay: int = 2) -> np.ndarray:
    """(right head, left head, sleeper) lateral displacement [m] under the loads (Y_R, Y_L) [N]
    over the middle seat of two Euler-Bernoulli rails (Hermite elements) on a fastening spring
    per seat to that seat's sleeper, each sleeper on its ballast spring to the ground."""
    ne = seats * per_bay
    beam = hermite_beam(EI, spacing / per_bay, ne)
    nr = beam.shape[0]
    seat = 2 * np.arange(0, ne + 1, per_bay)              # the w coordinate of each seat's node
    ns = seat.size
    sleeper = 2 * nr + np.arange(ns)
    rows, cols, vals = [], [], []
    for rail in (seat, nr + seat):                        # fastenings: rail - sleeper
        for a, b, v in ((rail, rail, k_seat), (sleeper, sleeper, k_seat), (rail, sleeper, -k_seat),
                        (sleeper, rail, -k_seat)):
            rows.append(a), cols.append(b), vals.append(np.full(ns, v))
    rows.append(sleeper), cols.append(sleeper), vals.append(np.full(ns, k_sleeper))
    n = 2 * nr + ns
    K = sp.block_diag((beam, beam, sp.csr_matrix((ns, ns)))) + sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    mid = ns // 2
    f = np.zeros(n)
    f[seat[mid]], f[nr + seat[mid]] = loads
    u = spsolve(K.tocsc(), f)
    return np.array([u[seat[mid]], u[nr + seat[mid]], u[sleeper[mid]]])


def _lumped_statics(k_seat: float, k_sleeper: float, spacing: float,
                    loads: tuple[float, float]) -> np.ndarray:
    """(right head, left head, sleeper) of the three lumped springs under the loads."""
    lump = lumped_sleepers(k_seat, k_sleeper, spacing, EI)
    kg, kc, kb = lump.head_to_ground, lump.head_to_sleeper, lump.sleeper_to_ground
    K = np.array([[kg + kc, 0.0, -kc], [0.0, kg + kc, -kc], [-kc, -kc, 2.0 * kc + kb]])
    return np.linalg.solve(K, [loads[0], loads[1], 0.0])


@pytest.mark.parametrize("k_sleeper", [25e6, 40e6, 200e6])
@pytest.mark.parametrize("loads", [(1e4, 0.0), (1e4, 1e4), (1e4, -1e4), (3e3, -8e3)])
def test_lumped_sleepers_are_the_statics_of_two_rails_on_sleepers(k_sleeper, loads):
    """Both rail heads' and the sleeper's displacement under one wheelset's pair of lateral
    forces: the lumped springs against two discretely supported rails whose seats are ten times
    closer than 0.6 m (the Winkler limit, fastening and ballast stiffness per metre kept), to
    0.2 % of the largest displacement."""
    k_seat, spacing = 30e6, 0.6
    lumped = _lumped_statics(k_seat, k_sleeper, spacing, loads)
    fe = _two_rails_on_sleepers(k_seat / 10, k_sleeper / 10, spacing / 10, loads)
    np.testing.assert_allclose(lumped, fe, rtol=0.0, atol=2e-3 * np.abs(fe).max())
    if loads[0] == -loads[1]:                           # pushed apart: the sleepers stand still
        assert abs(lumped[2]) < 1e-12 * np.abs(lumped).max()
        assert abs(fe[2]) < 1e-6 * np.abs(fe).max()
    else:
        assert abs(lumped[2]) > 1e-2 * np.abs(lumped).max()


def test_lumped_sleepers_limits_and_identities():
    """k_g >= 0 and rho in (0, 1) over the study's stiffness ranges; antisymmetric loads meet the
    rigid-sleeper point stiffness; a stiff ballast gives rigid sleepers (k_S -> k_A, rho -> 0), a
    soft one frees the rails (k_S, k_g -> 0)."""
    for k_seat in (5e6, 30e6, 80e6):
        k_a, _ = winkler_point_stiffness(k_seat, 0.6, EI)
        for k_sl in (10e6, 25e6, 40e6, 1e9):
            lump = lumped_sleepers(k_seat, k_sl, 0.6, EI)
            assert lump.head_to_ground >= 0.0 and 0.0 < lump.rho < 1.0
            assert lump.head_to_ground + lump.head_to_sleeper == pytest.approx(k_a, rel=1e-12)
            assert lump.symmetric / lump.antisymmetric == pytest.approx((1.0 - lump.rho) ** 0.75,
                                                                        rel=1e-12)
    stiff = lumped_sleepers(30e6, 1e15, 0.6, EI)
    assert stiff.symmetric == pytest.approx(stiff.antisymmetric, rel=1e-6) and stiff.rho < 1e-7
    soft = lumped_sleepers(30e6, 1.0, 0.6, EI)
    assert soft.symmetric < 1e-4 * soft.antisymmetric
    assert soft.head_to_ground < 1e-4 * soft.antisymmetric
    lump = lumped_sleepers(30e6, 40e6, 0.6, EI)
    assert lump.sleeper_mass(280.0, 0.6) == pytest.approx(1.5 * 280.0 / (lump.beta_symmetric * 0.6))
    with pytest.raises(InputError, match="sleeper lateral stiffness"):
        lumped_sleepers(30e6, 0.0, 0.6, EI)
    with pytest.raises(InputError, match="sleeper support coupling"):
        SleeperSupport(0.0, 1e7)


def _on_sleepers(k_seat: float = 30e6, k_sleeper: float = 40e6) -> RailSupport:
    lump = lumped_sleepers(k_seat, k_sleeper, 0.6, EI)
    return RailSupport(lump.head_to_ground, 50.0, 0.0,
                       SleeperSupport(lump.head_to_sleeper, lump.sleeper_to_ground,
                                      lump.sleeper_mass(280.0, 0.6)))


def _s1002_table(extension: float):
    from mbs.contact.rails import rail_head
    from mbs.contact.setup import WheelsetOnTrack
    from mbs.contact.wheels import s1002

    return wheelset_table(WheelsetOnTrack(s1002(), rail_head("60E1"), gauge=1.435, inclination=40.0),
                          load_vehicle().axle_load(), extension=extension)


@pytest.fixture(scope="module")
def s1002_table():
    return _s1002_table(HEADS_EXTENSION)


def test_flanging_on_rail_heads_needs_the_extended_table(s1002_table):
    """On co-running heads the flanging wheel pushes its head out, so the other wheel passes the
    flanging wheel's limit: without the table's extension the run stops there and says why (no
    derailment is claimed); the extension holds the same table inside the flange limits, adds
    each wheel's own tread beyond the other's (continuous at the limit), and the run goes on."""
    from mbs.track.curve import Curve

    plain = _s1002_table(0.0)
    lo, hi = s1002_table.climb_limits
    assert (lo, hi) == (plain.y[0], plain.y[-1]) and plain.climb_limits == (lo, hi)
    inside = (s1002_table.y >= lo) & (s1002_table.y <= hi)
    np.testing.assert_array_equal(s1002_table.y[inside], plain.y)
    np.testing.assert_array_equal(s1002_table.right[:, inside], plain.right)
    assert s1002_table.y[0] == pytest.approx(lo - HEADS_EXTENSION)
    i = int(np.searchsorted(s1002_table.y, lo))
    r = s1002_table.right[0]
    assert abs(r[i - 1] - r[i]) < 3.0 * abs(r[i + 1] - r[i]) + 1e-7     # the tread goes on
    model = lateral_model(load_vehicle(), "bogie", None, rails=_on_sleepers())
    curve = Curve(400.0, 0.0, 20.0, 40.0)
    stopped = run_in_time(model, WheelsetForces(plain), 80 / 3.6, 4.0, kick=0.0, curve=curve)
    assert stopped.derailed is None                       # not a derailment
    assert stopped.stopped is not None and "extension" in stopped.stopped
    assert stopped.t[-1] < 3.9
    on = run_in_time(model, WheelsetForces(s1002_table), 80 / 3.6, 4.0, kick=0.0, curve=curve)
    assert on.derailed is None and on.stopped is None and on.t[-1] == pytest.approx(4.0)
    u_right = on.y - on.rail_head[..., 0]
    assert u_right.min() < lo                              # the extension was used
    with pytest.raises(InputError, match="extension must lie in 0 .. 20 mm"):
        _s1002_table(-1e-3)


def test_heads_and_sleepers_balance_the_wheels_in_a_curve(s1002_table):
    """The bogie through a 400 m curve, ideal rails: at the start the track stands at rest
    (nothing moves on centred straight track: the sleepers still, each head at -Y / k_A); in
    steady curving the mean head and sleeper displacements satisfy the lumped statics under the
    mean wheel forces (the sleeper moves rho times the heads' mean, and the ground springs carry
    the wheelset's guiding force)."""
    from mbs.analyses.vehicle_run import vehicle_run
    from mbs.track.curve import Curve

    rails = _on_sleepers()
    lump = lumped_sleepers(30e6, 40e6, 0.6, EI)
    model = lateral_model(load_vehicle(), "bogie", None, rails=rails)
    assert sum(b.kind == "sleeper" for b in model.bodies) == 2
    forces = WheelsetForces(s1002_table)
    rest = run_in_time(model, forces, 100 / 3.6, 0.2, kick=0.0)
    assert rest.sleeper is not None and rest.sleeper.shape == (rest.t.size, 2)
    np.testing.assert_allclose(rest.y, 0.0, atol=1e-12)
    np.testing.assert_allclose(rest.sleeper, 0.0, atol=1e-12)
    np.testing.assert_allclose(rest.rail_head, -rest.Y / lump.antisymmetric, rtol=0.0, atol=1e-10)

    res = vehicle_run(model, forces, 80 / 3.6, 130.0, lambda s: np.zeros_like(s),
                      curve=Curve(400.0, 0.0, 10.0, 20.0))
    sel = res.steady
    head = res.run.rail_head[sel].mean(axis=0)             # (nw, 2)
    sleeper = res.run.sleeper[sel].mean(axis=0)            # (nw,)
    Y = res.run.Y[sel].mean(axis=0)
    guiding = np.abs(Y.sum(axis=1))
    assert guiding.max() > 5e3                             # the curve loads the track
    for k in range(2):
        want = _lumped_statics(30e6, 40e6, 0.6, (-Y[k, 0], -Y[k, 1]))
        np.testing.assert_allclose([*head[k], sleeper[k]], want, rtol=0.0,
                                   atol=1e-3 * np.abs(want).max())
        assert sleeper[k] == pytest.approx(lump.rho * head[k].mean(), rel=1e-3)
    summary = res.summary()
    assert summary["wheelsets"][0]["sleeper"]["lateral_max_mm"] >= abs(sleeper[0]) * 1e3
    assert "sleepers under wheelset 1" not in summary["bodies_lateral_rms_m_per_s2"]


def test_stiff_ballast_gives_the_rigid_sleepers_critical_speed():
    """The linear critical speed on sleepers of ever stiffer ballast converges to the heads on
    rigid sleepers (the same fastenings)."""
    from test_critical_speed import contact

    from mbs.analyses.critical_speed import critical_speed

    recipe = load_vehicle()
    ct = contact(0.18, 9.7e6, 8.8e6, 1.6e6)
    k_a, _ = winkler_point_stiffness(10e6, 0.6, EI)
    rigid = critical_speed(lateral_model(recipe, "bogie", ct, rails=RailSupport(k_a, 50.0)),
                           20.0, 250.0, 46, tol=1e-6).speed
    errs = []
    for k_sl in (1e8, 1e9, 1e11):
        v = critical_speed(lateral_model(recipe, "bogie", ct, rails=_on_sleepers(10e6, k_sl)),
                           20.0, 250.0, 46, tol=1e-6).speed
        errs.append(abs(v / rigid - 1.0))
    assert errs[2] < 1e-4 and errs[2] < errs[1] < errs[0]


def test_vehicle_run_on_sleepers_cli(tmp_path, capsys):
    """`vehicle-run --fastening-lateral-kN-mm 30 --sleeper-lateral-kN-mm K`: the JSON's track
    block holds the lumped springs and the sleepers' moving mass, each wheelset a sleeper block,
    the CSV a sleeper column; softer ballast moves the sleepers more; sleepers without
    fastenings are refused by name."""
    import json

    import pipeline

    p95 = {}
    for k_sl in (25, 40):
        out = tmp_path / f"s{k_sl}"
        assert pipeline.main(["vehicle-run", "--layout", "bogie", "--length-m", "120",
                              "--fastening-lateral-kN-mm", "30", "--sleeper-lateral-kN-mm",
                              str(k_sl), "--out", str(out)]) == 0
        data = json.loads((out / "vehicle-run.json").read_text())
        sl = data["track"]["sleepers"]
        lump = lumped_sleepers(30e6, k_sl * 1e6, 0.6, EI)
        assert sl["springs_kN_per_mm"]["sleeper_to_ground"] == pytest.approx(lump.sleeper_to_ground / 1e6)
        assert sl["moving_mass_kg"] == pytest.approx(lump.sleeper_mass(280.0, 0.6))
        p95[k_sl] = max(w["sleeper"]["lateral_p95_mm"] for w in data["wheelsets"])
        header = (out / "vehicle-run.csv").read_text().splitlines()[0]
        assert "wheelset1_sleeper_y_m" in header and "sleepersunder" not in header
    assert p95[25] > p95[40] > 0.0
    capsys.readouterr()
    assert pipeline.main(["vehicle-run", "--sleeper-lateral-kN-mm", "40", "--out",
                          str(tmp_path / "bad")]) == 2
    assert "--fastening-lateral-kN-mm" in capsys.readouterr().err
