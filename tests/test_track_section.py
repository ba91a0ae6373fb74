"""Long rail section and track with sleepers: statics of a rail on several rail seats under two
wheel loads (a 4.2 m rail on 7 seats, made once per session: about a minute, hence slow; the
12.6 m section of the study is benchmarked in bench/labtest.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_labtest_common import coarse_lab_body, coarse_strip_body, fake_lab_body, frozen_components  # noqa: F401

from cadfem.errors import InputError

LUMPED = 70e6
pytestmark = pytest.mark.slow


@pytest.fixture(scope="session")
def short_rbe2_body(tmp_path_factory):
    """4.2 m rail on 7 rbe2 seats (the track with sleepers; track_support = "rbe2")."""
    from mbs.analyses.track_section import long_rail_body

    return long_rail_body(tmp_path_factory.mktemp("track_bodies"), extra=("--length", "4.2"))


@pytest.fixture(scope="session")
def short_track_body(tmp_path_factory):
    """4.2 m rail on 7 seats of 4 foot strips each (the recipe's track_support = "strips")."""
    from mbs.analyses.track_section import STRIP_BODY_ARGS, long_rail_body

    return long_rail_body(tmp_path_factory.mktemp("track_bodies"), extra=(*STRIP_BODY_ARGS, "--length", "4.2"))


@pytest.fixture()
def fake_long_body(short_track_body, short_rbe2_body):
    """Stands in for track_section.long_rail_body: the short body of the asked interface set."""
    def make(cache=None, extra=()):
        return short_track_body if "track_strips" in extra else short_rbe2_body
    return make


def test_wheel_loads_are_carried_by_the_seats(short_track_body):
    """Lateral equilibrium: the lumped lateral springs of all seats carry the two wheels' L;
    vertical: the pads carry 2 V plus every clamp toe force; the response is symmetric."""
    from mbs.analyses.track_section import run_track_section, seat_layout
    from mbs.track.data.study_tables import TRACK_CONTACT_FORCES

    x, wheels = seat_layout(short_track_body)
    assert x.size == 7 and wheels == (2, 6)
    out = run_track_section("typical-C", "skl14", "zw700", lateral_stiffness_N_per_m=LUMPED,
                            body_file=short_track_body)
    c = TRACK_CONTACT_FORCES["typical-C"]
    line = np.array(out["displacement_line"]["rail_head_lateral_mm"])
    assert line == pytest.approx(line[::-1], abs=1e-6)  # two equal wheels, symmetric seats
    assert out["rail_head_lateral_mm"] == pytest.approx(line.max())
    ef = out["loaded_seat"]["element_forces"]
    assert ef["pad_resultant_N"] > 0.0 and ef["lateral_lumped_N"] > 0.0
    assert out["loads"]["L_kN"] == c["L_kN"]


def test_track_head_displacement_below_the_lab_test(fake_long_body, fake_lab_body, monkeypatch):  # noqa: F811
    """The study's finding (Tables 19, 21): the rail head moves less in the track than in the lab
    test of the same category, clamp and pad."""
    from mbs.analyses import labtest, track_section

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    monkeypatch.setattr(track_section, "long_rail_body", fake_long_body)
    for scen in ("typical-C", "limit-C"):
        r = track_section.lab_vs_track(scen, "skl21", "zw700", lateral_stiffness_N_per_m=LUMPED)
        assert 0.0 < r["track_mm"] < r["lab_mm"]


def test_sweep_case_and_bad_scenario(fake_long_body, monkeypatch):
    from mbs.analyses import track_section

    monkeypatch.setattr(track_section, "long_rail_body", fake_long_body)
    out = track_section.sweep_case({"scenario": "limit-E", "clamp": "skl21", "pad": "zw687",
                                    "lateral-stiffness-kN-mm": "70"})
    assert set(out) == set(track_section.SWEEP_OUTPUTS) and all(math.isfinite(v) for v in out.values())
    with pytest.raises(InputError, match="typical-C"):
        track_section.sweep_case({"scenario": "typical-F", "clamp": "skl21", "pad": "zw687"})


def test_sleeper_track_prudhomme(short_track_body):
    """Prud'homme (foot strips, the default): 77 kN for a 200 kN axle; the pads carry the lateral load
    to the sleepers and the ballast (lateral equilibrium); the sleeper lateral stiffness follows the
    vertical load between 21.3 kN/mm (unloaded) and the loaded value; the pad matters more than the
    sleeper support."""
    from mbs.analyses.track_sleepers import prudhomme_lateral_N, run_track_sleepers

    assert prudhomme_lateral_N(200e3) == pytest.approx(76.67e3, rel=1e-3)
    out = {(pad, k): run_track_sleepers("skl21", pad, sleeper_lateral_N_per_m=k, lateral_stiffness_N_per_m=LUMPED,
                                        body_file=short_track_body)
           for pad in ("zw687", "zw1000") for k in (25e6, 40e6)}
    for (pad, k), o in out.items():
        kl = np.array(o["line"]["sleeper_lateral_kN_mm"]) * 1e6
        assert kl.min() >= 21.3e6 * (1 - 1e-9) and kl.max() == pytest.approx(k, rel=1e-6)
        # ballast lateral forces balance the applied lateral force
        f = kl * np.array(o["line"]["sleeper_cm_lateral_mm"]) * 1e-3
        assert f.sum() == pytest.approx(o["lateral_force_kN"] * 1e3, rel=1e-6)
    pad_effect = abs(out[("zw1000", 40e6)]["rail_head_lateral_rel_sleeper_mm"]
                     - out[("zw687", 40e6)]["rail_head_lateral_rel_sleeper_mm"])
    sleeper_effect = abs(out[("zw687", 25e6)]["rail_head_lateral_rel_sleeper_mm"]
                         - out[("zw687", 40e6)]["rail_head_lateral_rel_sleeper_mm"])
    assert sleeper_effect < pad_effect
    # softer ballast: the sleepers move more
    assert out[("zw687", 25e6)]["sleeper_lateral_max_mm"] > out[("zw687", 40e6)]["sleeper_lateral_max_mm"]
    assert all(o["foot_support"] == "strips" for o in out.values())


def test_sleeper_track_strips_against_rbe2(short_track_body, short_rbe2_body):
    """The Prud'homme case with rbe2 seats (a rigid foot underside) and with the strips: the bending
    flange lets the head move more relative to the sleeper; both balance the lateral load on the
    ballast; a softer pad (--pad-factor 0.5) lets it move more still."""
    from mbs.analyses.track_sleepers import run_track_sleepers
    from mbs.track.recipe import load_fastening_recipe

    kw = {"sleeper_lateral_N_per_m": 30e6, "lateral_stiffness_N_per_m": LUMPED}
    strips = run_track_sleepers("skl21", "zw700", body_file=short_track_body, **kw)
    rigid = run_track_sleepers("skl21", "zw700", body_file=short_rbe2_body,
                               fastening_recipe=load_fastening_recipe(overrides={"rail_foot.track_support": "rbe2"}),
                               **kw)
    soft = run_track_sleepers("skl21", "zw700", body_file=short_track_body, pad_factor=0.5, **kw)
    assert rigid["foot_support"] == "rbe2" and soft["pad_factor"] == 0.5
    for o in (strips, rigid, soft):
        kl = np.array(o["line"]["sleeper_lateral_kN_mm"]) * 1e6
        f = kl * np.array(o["line"]["sleeper_cm_lateral_mm"]) * 1e-3
        assert f.sum() == pytest.approx(o["lateral_force_kN"] * 1e3, rel=1e-6)
    assert strips["rail_head_lateral_rel_sleeper_mm"] > rigid["rail_head_lateral_rel_sleeper_mm"]
    assert soft["rail_head_lateral_rel_sleeper_mm"] > strips["rail_head_lateral_rel_sleeper_mm"]
    with pytest.raises(InputError, match="strip_a_1"):
        run_track_sleepers("skl21", "zw700", body_file=short_rbe2_body, **kw)


def test_cli_track_section_and_prudhomme(fake_long_body, monkeypatch, tmp_path):
    import json

    import pipeline
    from mbs.analyses import track_section

    monkeypatch.setattr(track_section, "long_rail_body", fake_long_body)
    assert pipeline.main(["track-section", "--scenario", "limit-C", "--clamp", "skl21", "--pad", "zw700",
                          "--lateral-stiffness-kN-mm", "70", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "track-section-limit-C-skl21-zw700.json").read_text())
    assert data["rail_head_lateral_mm"] == pytest.approx(max(data["displacement_line"]["rail_head_lateral_mm"]))
    assert len(data["displacement_line"]["x_m"]) == 7
    assert pipeline.main(["track-section", "--scenario", "prudhomme", "--clamp", "skl21", "--pad", "zw687",
                          "--lateral-stiffness-kN-mm", "70", "--sleeper-lateral-kN-mm", "30", "--preload-kN", "16",
                          "--out", str(tmp_path)]) == 0
    pr = json.loads((tmp_path / "track-section-prudhomme-skl21-zw687.json").read_text())
    assert pr["sleeper_lateral_loaded_kN_mm"] == pytest.approx(30.0)
    assert pr["rail_seat_preload_kN"] == pytest.approx(16.0) and pr["foot_support"] == "strips"
    assert pipeline.main(["track-section", "--scenario", "typical-Z", "--clamp", "skl21", "--pad", "zw687",
                          "--out", str(tmp_path)]) == 2


def test_cli_compare_lab(fake_long_body, fake_lab_body, monkeypatch, tmp_path):  # noqa: F811
    """--compare-lab: the JSON holds the lab test of the scenario's category (limit-E -> E) with the
    same fastening options, equal to a separate labtest run, and the difference lab - track."""
    import json

    import pipeline
    from mbs.analyses import labtest, track_section

    monkeypatch.setattr(track_section, "long_rail_body", fake_long_body)
    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    common = ["--clamp", "skl21", "--pad", "zw687", "--lateral-stiffness-kN-mm", "70", "--preload-kN", "18"]
    assert pipeline.main(["track-section", "--scenario", "limit-E", *common, "--compare-lab",
                          "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "track-section-limit-E-skl21-zw687.json").read_text())
    assert pipeline.main(["labtest", "--category", "E", *common, "--out", str(tmp_path)]) == 0
    lab = json.loads((tmp_path / "labtest-E-skl21-zw687.json").read_text())
    cmp = data["lab_vs_track"]
    assert cmp["lab_mm"] == pytest.approx(lab["rail_head_lateral_mm"], rel=1e-12)
    assert cmp["track_mm"] == pytest.approx(data["rail_head_lateral_mm"], rel=1e-12)
    assert cmp["delta_mm"] == pytest.approx(cmp["lab_mm"] - cmp["track_mm"], abs=1e-12)


def test_flexible_foot_in_the_track(short_track_body, short_rbe2_body):
    """The strips (default) against rigid rbe2 seats on the same 4.2 m rail: the head moves more when
    the foot flange bends, as in the lab test (the loaded seat's pad resultant differs by about 5 %
    between the two: the seat model changes how the seats share the load and the clamp forces)."""
    from mbs.analyses.track_section import run_track_section, track_support
    from mbs.track.recipe import load_fastening_recipe

    rec = load_fastening_recipe()
    assert track_support(rec) == "strips"
    strips = run_track_section("typical-C", "skl21", "zw700", lateral_stiffness_N_per_m=LUMPED,
                               body_file=short_track_body)
    rigid = run_track_section("typical-C", "skl21", "zw700", lateral_stiffness_N_per_m=LUMPED,
                              body_file=short_rbe2_body,
                              recipe=load_fastening_recipe(overrides={"rail_foot.track_support": "rbe2"}))
    assert strips["fastening"]["foot_support"] == "strips" and rigid["fastening"]["foot_support"] == "rbe2"
    assert strips["rail_head_lateral_mm"] > rigid["rail_head_lateral_mm"]
    with pytest.raises(InputError, match="strip_a_1"):
        run_track_section("typical-C", "skl21", "zw700", lateral_stiffness_N_per_m=LUMPED, body_file=short_rbe2_body)
