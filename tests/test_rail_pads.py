"""Rail pads Zw 687 / Zw 700 / Zw 1000: Table 1 secant stiffness, the progressive law, and the
rotational stiffness the pad gives the rail foot (Winkler pad, closed forms)."""

from __future__ import annotations

import numpy as np
import pytest

from cadfem.data.rail_pads import (
    F1_N,
    F2_N,
    PAD_NAMES,
    RailPad,
    pad_summary,
    rail_pad,
    rotation_curve,
    rotational_stiffness,
)
from cadfem.data.study import RAIL_PAD_SECANT_STIFFNESS
from cadfem.errors import InputError
from cadfem.fe.constraints import surface_springs
from cadfem.mesh.structured import box_mesh

TABLE1 = {"Zw687": 571.0e6, "Zw700": 69.0e6, "Zw1000": 36.0e6}  # study Table 1 [N/m]


@pytest.mark.parametrize("name", PAD_NAMES)
def test_secant_stiffness_is_table_1(name: str) -> None:
    pad = rail_pad(name)
    assert pad.secant_stiffness(F1_N, F2_N) == pytest.approx(TABLE1[name], rel=1e-12)
    assert RAIL_PAD_SECANT_STIFFNESS[name] == TABLE1[name]


@pytest.mark.parametrize("name", PAD_NAMES)
def test_table_follows_progressive_law(name: str) -> None:
    """Inverse interpolation round-trips, and the tangent stiffness is the law's n F / d
    (2 % bound: the table is piecewise linear with 2.5 kN steps)."""
    pad = rail_pad(name)
    F = np.array([10e3, 30e3, 60e3])
    np.testing.assert_allclose(pad.force(pad.deflection(F)), F, rtol=1e-12)
    for f in F:
        law = pad.exponent * f / float(pad.deflection(f))
        assert pad.tangent_stiffness(f) == pytest.approx(law, rel=0.02)
    # progressive: the stiffness grows with the load
    assert pad.tangent_stiffness(60e3) > pad.tangent_stiffness(10e3)


def test_pads_ordered_by_stiffness() -> None:
    k = [rail_pad(n).tangent_stiffness(20e3) for n in ("Zw1000", "Zw700", "Zw687")]
    assert k[0] < k[1] < k[2]


@pytest.mark.parametrize("name", PAD_NAMES)
def test_small_rotation_stiffness(name: str) -> None:
    """Winkler pad at constant preload: M / theta -> k_t(P) b^2 / 12 for small theta."""
    pad = rail_pad(name)
    P = 20e3
    theta = np.array([1e-5])
    k_theta = rotation_curve(pad, P, theta)[0] / theta[0]
    assert k_theta == pytest.approx(rotational_stiffness(pad, P), rel=0.02)


def _linear_pad(k: float) -> RailPad:
    d = np.array([0.0, 0.01])
    return RailPad("linear", 0.18, 0.15, 0.01, d, k * d, k, 1.0, "test")


def test_linear_pad_rotation_closed_form() -> None:
    """Linear pad k: M = k b^2 / 12 theta exactly until one edge lifts (theta = 2 d0 / b);
    beyond, a triangular pressure over the contact width c = sqrt(2 P b / (k theta)) gives
    M = P (b / 2 - c / 3) (1e-3: Gauss rule across the kink at the contact edge)."""
    k, P = 50e6, 20e3
    pad = _linear_pad(k)
    b = pad.width_m
    d0 = P / k
    theta = np.array([0.2, 0.6, 0.95]) * 2 * d0 / b
    np.testing.assert_allclose(rotation_curve(pad, P, theta) / theta, k * b**2 / 12, rtol=1e-6)
    lifted = np.array([4.0, 40.0]) * d0 / b
    c = np.sqrt(2 * P * b / (k * lifted))
    np.testing.assert_allclose(rotation_curve(pad, P, lifted), P * (b / 2 - c / 3), rtol=1e-3)


def test_rotational_formula_is_the_fe_bedding_energy() -> None:
    """The FE bedding of a pad footprint (c = k / A on its face, consistent springs) stores
    exactly (1/2) theta^2 k b^2 / 12 under the rotation field u_z = theta y."""
    pad = rail_pad("Zw700")
    k = pad.tangent_stiffness(20e3)
    mesh = box_mesh((pad.length_m, pad.width_m, pad.thickness_m), (3, 4, 1), 1,
                    origin=(0.0, -0.5 * pad.width_m, 0.0))
    S = surface_springs(mesh, "z1", (0.0, 0.0, k / pad.area_m2), distribution="consistent")
    theta = 1e-3
    u = np.zeros(3 * mesh.n_nodes)
    u[2::3] = theta * mesh.nodes[:, 1]
    assert float(u @ (S @ u)) == pytest.approx(theta**2 * rotational_stiffness(pad, 20e3), rel=1e-12)


def test_summary_and_bad_input() -> None:
    s = pad_summary(rail_pad("zw 700"), 18e3)
    assert s["pad"] == "Zw700" and s["secant_18_68kN_N_per_m"] == pytest.approx(69e6, rel=1e-12)
    with pytest.raises(InputError, match="valid pads"):
        rail_pad("Zw 999")
    with pytest.raises(InputError, match="force must lie"):
        rail_pad("Zw700").deflection(-1.0)
    with pytest.raises(InputError, match="increase strictly"):
        RailPad("bad", 0.18, 0.15, 0.01, np.array([0.0, 0.001, 0.0005]), np.array([0.0, 1.0, 2.0]),
                1.0, 1.0, "test")


def _cell(v) -> str:
    return str(v) if isinstance(v, str) else repr(float(v))


def _write_curve(path, d_mm, F_kN, header="deflection_mm,force_kN") -> None:
    path.write_text("# a measured loading branch\n" + header + "\n"
                    + "".join(f"{_cell(d)},{_cell(f)}\n" for d, f in zip(d_mm, F_kN)))


def test_measured_curve_reads_back_the_built_in_table(tmp_path) -> None:
    """A curve written from the Zw 700 table reads back to the same table (full precision),
    secant and rotational stiffness; columns in any order, extra columns ignored; a curve without
    the origin gets (0, 0) added."""
    from cadfem.data.rail_pads import pad_from_csv

    ref = rail_pad("Zw700")
    p = tmp_path / "zw700 measured.csv"
    _write_curve(p, ref.deflection_m * 1e3, ref.force_N / 1e3)
    pad = pad_from_csv(p)
    assert pad.name == "zw700 measured" and pad.source.startswith("measured:")
    np.testing.assert_allclose(pad.deflection_m, ref.deflection_m, rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(pad.force_N, ref.force_N, rtol=1e-15, atol=0.0)
    assert pad.secant_N_per_m == pytest.approx(TABLE1["Zw700"], rel=1e-12)
    assert rotational_stiffness(pad, 20e3) == pytest.approx(rotational_stiffness(ref, 20e3), rel=1e-12)
    q = tmp_path / "swapped.csv"
    q.write_text("force_kN,note,deflection_mm\n" + "".join(
        f"{_cell(f)},x,{_cell(d)}\n" for d, f in zip(ref.deflection_m[1:] * 1e3, ref.force_N[1:] / 1e3)))
    np.testing.assert_allclose(pad_from_csv(q).force_N, ref.force_N, rtol=1e-15, atol=0.0)


@pytest.mark.parametrize("rows, header, words", [
    ([(0.0, 0.0), (1.0, 30.0), (2.0, 80.0)], "d_mm,force_kN", ["lacks deflection_mm", "d_mm"]),
    ([(0.0, 0.0), (1.0, "x"), (2.0, 80.0)], None, ["line 4", "force_kN = 'x' is not a number"]),
    ([(0.0, 0.0), (1.0, 30.0), (0.9, 80.0)], None, ["0.9 mm / 80 kN", "strictly increasing"]),
    ([(0.0, 0.0), (1.0, 30.0), (2.0, 60.0)], None, ["ends at 60 kN", "68 kN"]),
    ([(0.0, 0.0), (1.0, -3.0)], None, ["force_kN = '-3.0'", ">= 0"]),
    ([], None, ["at least two points"]),
])
def test_bad_measured_curve_names_the_row(tmp_path, rows, header, words) -> None:
    from cadfem.data.rail_pads import pad_from_csv

    p = tmp_path / "pad.csv"
    _write_curve(p, [r[0] for r in rows], [r[1] for r in rows], header or "deflection_mm,force_kN")
    with pytest.raises(InputError) as exc:
        pad_from_csv(p)
    assert str(p) in str(exc.value)
    for w in words:
        assert w in str(exc.value)
    with pytest.raises(InputError, match="does not exist"):
        pad_from_csv(tmp_path / "none.csv")


def test_pad_cli_linear_curve_closed_forms(tmp_path) -> None:
    """``pipeline.py pad`` on a measured linear curve F = k d: secant k, k_theta = k b^2 / 12, the
    moment linear up to one edge's lift-off at theta = 2 d(P) / b, then rising towards P b / 2."""
    import json

    import pipeline

    k = 100e6
    d_mm = np.linspace(0.0, 1.0, 11)
    p = tmp_path / "linear.csv"
    _write_curve(p, d_mm, k * d_mm * 1e-3 / 1e3)
    assert pipeline.main(["pad", "--pad", str(p), "--preload-kN", "20", "--out", str(tmp_path)]) == 0
    r = json.loads((tmp_path / "linear.pad.json").read_text())
    b, P = 0.150, 20e3
    assert r["secant_18_68kN_N_per_m"] == pytest.approx(k, rel=1e-9)
    assert r["table1_secant_N_per_m"] is None and r["source"].startswith("measured")
    k_theta = k * b**2 / 12.0
    assert r["rotational_stiffness_N_m_per_rad"] == pytest.approx(k_theta, rel=1e-6)
    curve = r["rotation_curve"]
    lift = 2.0 * (P / k) / b
    for pt in curve:
        t, M = pt["rotation_rad"], pt["moment_N_m"]
        if t <= lift * (1 + 1e-9):
            assert M == pytest.approx(k_theta * t, rel=1e-4, abs=1e-6)
        else:
            assert k_theta * lift < M < P * b / 2.0
    assert curve[-1]["rotation_rad"] > lift and r["moment_bound_N_m"] == pytest.approx(P * b / 2.0)
    assert pipeline.main(["pad", "--pad", "zw700", "--preload-kN", "500", "--out", str(tmp_path)]) == 2
