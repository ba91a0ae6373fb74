"""The built-in Bo'Bo' locomotive (mbs/vehicles/recipes/locomotive_bobo.toml): its masses give
the study's 86 t and the axle load its appendix wheel loads sum to; its wheels' rolling radius
comes from the recipe (Klingel's wavelength scales with sqrt(r0)) unless the option overrides
it; a bad radius is refused by name."""

from __future__ import annotations

import json
import math

import pytest

from cadfem.errors import InputError
from mbs.track.curve import GRAVITY
from mbs.vehicles.recipe import load_vehicle


def test_locomotive_recipe_has_the_study_figures():
    """86 t over four axles (the study's 1116, section 7.2), bogie centres 9.9 m, wheelbase 3 m;
    the appendix's wheel loads of its wheelset 1 at Redl/Zipf, 113.56 + 98.98 kN, sum to the
    axle load within 1 %."""
    loco = load_vehicle("locomotive-bobo")
    n = loco.number
    total = n("carbody", "mass_kg") + 2 * n("bogie", "mass_kg") + 4 * n("wheelset", "mass_kg")
    assert total == pytest.approx(86e3, rel=1e-12)
    assert loco.axle_load() == pytest.approx(total * GRAVITY / 4, rel=1e-12)
    assert loco.axle_load() == pytest.approx((113.56 + 98.98) * 1e3, rel=0.01)
    assert 2 * n("carbody", "half_bogie_distance_m") == pytest.approx(9.9)
    assert 2 * n("bogie", "half_wheelbase_m") == pytest.approx(3.0)
    assert loco.rolling_radius() == pytest.approx(0.575)
    assert load_vehicle().rolling_radius() == pytest.approx(0.46)       # the coach: the default


def test_rolling_radius_from_the_recipe_scales_klingels_wavelength(tmp_path, capsys):
    """`critical-speed --vehicle locomotive-bobo`: r0 is the recipe's 0.575 m and the kinematic
    wavelength 2 pi sqrt(r0 e0 / lambda) is the coach's times sqrt(r0 / r0_coach) at the
    conicities' ratio (the same profiles: the conicity moves by under 1 %);
    `--wheel-radius-mm 460` gives the coach's wavelength back."""
    import pipeline

    def contact(*argv: str) -> dict:
        out = tmp_path / "_".join(argv).replace("-", "")
        assert pipeline.main(["critical-speed", "--layout", "wheelset", *argv, "--out", str(out)]) == 0
        return json.loads((out / "critical-speed.json").read_text())["contact"]

    coach = contact()
    loco = contact("--vehicle", "locomotive-bobo")
    back = contact("--vehicle", "locomotive-bobo", "--wheel-radius-mm", "460")
    assert loco["r0_m"] == pytest.approx(0.575, abs=2e-4)
    # the larger wheel changes the wheelset's roll and so the delta-r function a little
    assert loco["equivalent_conicity"] == pytest.approx(coach["equivalent_conicity"], rel=1e-2)
    assert loco["klingel_wavelength_m"] == pytest.approx(
        coach["klingel_wavelength_m"] * math.sqrt(loco["r0_m"] / coach["r0_m"]
                                                  * coach["equivalent_conicity"]
                                                  / loco["equivalent_conicity"]), rel=1e-6)
    assert back["klingel_wavelength_m"] == pytest.approx(coach["klingel_wavelength_m"], rel=1e-9)


def test_bad_rolling_radius_is_refused_by_name(tmp_path):
    text = load_vehicle("locomotive-bobo").path.read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("rolling_radius_m = 0.575", "rolling_radius_m = 1.15"))
    with pytest.raises(InputError, match=r"bad.toml: \[wheelset\] rolling_radius_m = 1.15 is outside"):
        load_vehicle(bad)


def test_run_default_puts_table27_beside_the_study(tmp_path):
    """`run`'s vehicle-run (here over 150 m with a 20 m transition, instead of 400 m and 100 m):
    the locomotive at Redl/Zipf on
    sleepers of 25 and 40 kN/mm ballast; softer ballast moves the sleepers more, as Table 27 says;
    the rows carry the study's figures beside ours, and the JSON both runs."""
    from mbs.cli.vehicle_run import run_default
    from mbs.vehicles import study

    report = run_default(tmp_path, length_m=150.0, transition_m=20.0)
    data = json.loads((tmp_path / "vehicle-run-redl-zipf.json").read_text())
    t27 = data["table27"]
    assert t27["study_sleeper_p95_mm"] == list(study.TABLE27_SLEEPER_P95_MM)
    soft, stiff = t27["sleeper_p95_mm"]
    assert soft > stiff > 0.0
    assert len(data["runs"]) == 2 and all(r["derailment"] is None for r in data["runs"])
    assert all(r["vehicle"].startswith("Bo'Bo'") for r in data["runs"])
    assert any("Table 27" in label and "0.35 / 0.19" in value for label, value in report.rows)


def test_locomotive_clears_its_service_speed_with_the_en14363_margin():
    """The built-in locomotive's linear critical speed on S1002 / 60E1 1:40 at 1435 mm lies above
    1.1 x the class's 230 km/h (EN 14363's margin; the recipe's yaw damper was chosen for it)."""
    from mbs.analyses.critical_speed import run_critical_speed
    from mbs.contact.rails import rail_head
    from mbs.contact.setup import NO_MOTION, WheelsetOnTrack
    from mbs.contact.wheels import s1002

    setup = WheelsetOnTrack(s1002(), rail_head("60E1"), gauge=1.435, inclination=40.0,
                            nominal_radius=load_vehicle("locomotive-bobo").rolling_radius())
    run = run_critical_speed("locomotive-bobo", "coach", setup, (NO_MOTION, NO_MOTION),
                             v_min=20 / 3.6, v_max=600 / 3.6, steps=116)
    assert run.result.speed is not None and run.result.speed * 3.6 > 1.1 * 230.0
