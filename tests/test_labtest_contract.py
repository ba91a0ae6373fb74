"""Virtual lab test: CLI contract, sweep_case contract, bad input (frozen component results,
coarse rail body)."""

from __future__ import annotations

import json
import math

import pytest
from test_labtest_common import (  # noqa: F401
    coarse_lab_body,
    coarse_strip_body,
    fake_lab_body,
    frozen_components,
)

from cadfem.errors import InputError


def test_sweep_case_flat_outputs(fake_lab_body, monkeypatch):  # noqa: F811
    from mbs.analyses import labtest

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    params = {"category": "C", "clamp": "skl21", "pad": "zw1000", "lateral-stiffness-kN-mm": "70",
              "preload-kN": "14", "pad-factor": "1.0"}
    summary = labtest.run_labtest(labtest.input_from_options(params))
    out = labtest.sweep_case(params)
    assert out == labtest.flat_outputs(summary)
    assert summary["fastening"]["rail_seat_preload_kN"] == pytest.approx(14.0)
    assert set(out) == set(labtest.SWEEP_OUTPUTS)
    assert all(isinstance(v, float) and math.isfinite(v) for v in out.values())
    # the lumped spring carries the whole lateral load component P sin(alpha) (static equilibrium)
    assert out["lateral_support_kN"] == pytest.approx(75.0 * math.sin(math.radians(33.0)), rel=1e-6)
    # vertical equilibrium: the pad carries the load's vertical component, the clamp toe forces and
    # the middle-bend stops' contact forces (both push the foot down)
    toes = sum(summary["element_forces"]["clamp_toes_N"].values())
    stops = sum(summary["element_forces"]["middle_bend_stops_N"].values())
    assert stops > 0.0  # Zw 1000 under category C: the gauge-side stop is closed
    assert summary["middle_bend_stop_contact"]["clamp_gauge.middle_bend_stop"]["closed"]
    assert not summary["middle_bend_stop_contact"]["clamp_field.middle_bend_stop"]["closed"]
    assert out["pad_resultant_kN"] * 1e3 == pytest.approx(75e3 * math.cos(math.radians(33.0)) + toes + stops,
                                                          rel=1e-6)
    assert out["rail_head_lateral_mm"] > out["rail_foot_lateral_mm"] > 0.0


def test_cli_writes_contract_json(fake_lab_body, monkeypatch, tmp_path):  # noqa: F811
    import pipeline
    from mbs.analyses import labtest

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    rc = pipeline.main(["labtest", "--category", "D", "--clamp", "skl14", "--pad", "zw700", "--out", str(tmp_path)])
    assert rc == 0
    data = json.loads((tmp_path / "labtest-D-skl14-zw700.json").read_text())
    for key in ("rail_head_lateral_mm", "rail_foot_lateral_mm", "rail_rotation_deg", "element_forces",
                "guide_plate_contact"):
        assert key in data
    load = dict(data["load"])
    # the line of action passes through the head flank 29 mm down (1:20 below the 72 mm at 14.3 mm)
    assert load.pop("line_point_mm") == pytest.approx([-36.0 - (29.0 - 14.3) / 20.0, 29.0], abs=1e-6)
    assert load == pytest.approx({"P_kN": 70.0, "alpha_deg": 26.0, "X_mm": 15.0, "column": "low",
                                  "lateral_kN": 70 * math.sin(math.radians(26)),
                                  "vertical_kN": 70 * math.cos(math.radians(26))})
    ef = data["element_forces"]
    # component model: lateral equilibrium of guide plates, pad shear and clamp toes
    lateral = (sum(ef["guide_plates_N"].values()) + ef["pad_shear_N"]["y"]
               + sum(v for k, v in ef["clamp_tangential_N"].items() if k.endswith(".y")))
    assert lateral == pytest.approx(70e3 * math.sin(math.radians(26)), rel=1e-6)
    # the field-side guide plate closes its 0.5 mm gap, the gauge side stays open
    assert data["guide_plate_contact"]["guide_plate_gauge+"]["closed"] is False


def test_cli_elastic_sleeper_block(fake_lab_body, monkeypatch, tmp_path):  # noqa: F811
    """--sleeper elastic: the block's bearing carries the load, the JSON reads the rail relative
    to the block and gives the absolute motion and the block's beside it."""
    import pipeline
    from mbs.analyses import labtest

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    args = ["labtest", "--category", "C", "--clamp", "skl21", "--pad", "zw700", "--lateral-stiffness-kN-mm", "70"]
    assert pipeline.main([*args, "--out", str(tmp_path / "r")]) == 0
    assert pipeline.main([*args, "--sleeper", "elastic", "--out", str(tmp_path / "e")]) == 0
    rigid = json.loads((tmp_path / "r" / "labtest-C-skl21-zw700.json").read_text())
    data = json.loads((tmp_path / "e" / "labtest-C-skl21-zw700.json").read_text())
    assert rigid["fastening"]["sleeper"] == "rigid" and "sleeper_block" not in rigid
    assert data["fastening"]["sleeper"] == "elastic"
    blk = data["sleeper_block"]
    # the bearing's lateral spring carries P sin(alpha); the roll adds the block's tilt over its height
    lat = 75e3 * math.sin(math.radians(33.0))
    k_l = blk["bearing_kN_mm"]["lateral"] * 1e6
    tilt = math.radians(blk["roll_deg"]) * blk["size_m"]["height"]
    assert blk["lateral_mm"] == pytest.approx((lat / k_l + tilt) * 1e3, rel=5e-3)
    assert blk["absolute"]["rail_head_lateral_mm"] == pytest.approx(
        data["rail_head_lateral_mm"] + blk["lateral_at_gauge_point_mm"], rel=1e-9)
    # relative to the block the fastening deforms as on the rigid block (small block rotation)
    assert data["rail_head_lateral_mm"] == pytest.approx(rigid["rail_head_lateral_mm"], rel=2e-3)


def test_cli_repeated_loading(fake_lab_body, monkeypatch, tmp_path):  # noqa: F811
    """--cycles 3 (component lateral model: pad shear with friction): the JSON lists every load
    application, the residual after each unloading but the last, and reports the last peak."""
    import pipeline
    from mbs.analyses import labtest

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    assert pipeline.main(["labtest", "--category", "C", "--clamp", "skl14", "--pad", "zw700", "--cycles", "3",
                          "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "labtest-C-skl14-zw700.json").read_text())
    assert data["fastening"]["load_cycles"] == 3
    rows = data["cycles"]
    assert [r["cycle"] for r in rows] == [1, 2, 3]
    assert all("residual_rail_head_lateral_mm" in r for r in rows[:2]) and "residual_rail_head_lateral_mm" not in rows[2]
    assert data["rail_head_lateral_mm"] == pytest.approx(rows[-1]["rail_head_lateral_mm"])
    for r in rows[:2]:  # unloaded, the rail stands between its start and the peak
        assert -1e-3 <= r["residual_rail_foot_lateral_mm"] < r["rail_foot_lateral_mm"]


@pytest.mark.parametrize("params, words", [
    ({"category": "F", "clamp": "skl14", "pad": "zw700"}, ["category", "A, B, C, D, E"]),
    ({"category": "C", "clamp": "skl15", "pad": "zw700"}, ["skl15", "skl14, skl21, skl28"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw7"}, ["zw7", "zw687, zw700, zw1000"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw700", "lateral-stiffness-kN-mm": "-20"},
     ["lateral-stiffness-kN-mm", "1..1000"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw700", "preload-kN": "40"}, ["preload-kN", "skl14"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw700", "preload-kN": "-1"}, ["preload-kN"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw700", "pad-factor": "x"}, ["pad-factor", "not a number"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw700", "speed": "3"}, ["speed", "valid"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw700", "sleeper": "wooden"}, ["sleeper", "rigid, elastic"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw700", "cycles": "0"}, ["cycles", "1..1000"]),
    ({"category": "C", "clamp": "skl14", "pad": "zw700", "cycles": "2.5"}, ["cycles", "whole number"]),
])
def test_bad_input_names_the_culprit(params, words):
    from mbs.analyses.labtest import sweep_case

    with pytest.raises(InputError) as exc:
        sweep_case(params)
    msg = str(exc.value)
    for w in words:
        assert w in msg


def test_clamp_figures_come_from_the_analysis_results(tmp_path, monkeypatch):
    """The preload is read from the clamp analysis' JSON (an improved analysis flows in); a missing
    result names the stage that makes it."""
    import shutil

    from test_labtest_common import COMPONENT_RESULTS

    from mbs.track.params import clamp_figures
    from mbs.track.recipe import load_fastening_recipe

    for f in COMPONENT_RESULTS.glob("*.json"):
        shutil.copy(f, tmp_path / f.name)
    data = json.loads((tmp_path / "preload-skl14.json").read_text())
    data["clamp_force_N"] = 9000.0
    (tmp_path / "preload-skl14.json").write_text(json.dumps(data))
    rec = load_fastening_recipe()
    fig = clamp_figures(rec, "skl14", results_dir=tmp_path, need_stiffness=False)
    assert fig.preload_N == 9000.0
    # the vertical rate is the slope of the analysis' load-deflection curve at 12 mm
    curve = {round(p["deflection_mm"], 6): p["clamp_force_N"] for p in data["curve"]}
    assert fig.vertical_N_per_m == pytest.approx((curve[13.5] - curve[10.5]) / 3e-3, rel=0.02)
    (tmp_path / "preload-skl21.json").unlink()
    with pytest.raises(InputError, match="pipeline.py preload --clamp skl21"):
        clamp_figures(rec, "skl21", results_dir=tmp_path, need_stiffness=False)


def _fake_stage(req, cache, target):
    """Stands in for the clamp FE: counts its calls, takes a while, writes the result."""
    import time

    with open(cache / "calls.txt", "a") as fh:
        fh.write("1\n")
    time.sleep(0.5)
    target.write_text('{"clamp_force_N": 1.0}')
    return target


def _worker(args):
    from mbs.track import params

    params._compute_stage = _fake_stage
    return str(params._run_stage(*args))


def test_component_cache_is_filled_once_by_parallel_workers(tmp_path):
    """Two worker processes asking for the same missing analysis: one computes it, the other waits
    on the cache's file lock and reads the result (no duplicate analysis)."""
    import multiprocessing as mp

    from mbs.track.params import AnalysisRequest

    req = AnalysisRequest(("preload", "--clamp", "skl14"), "skl14.preload.json", "preload-skl14.json", ())
    with mp.get_context("fork").Pool(2) as pool:
        paths = pool.map(_worker, [(req, tmp_path), (req, tmp_path)])
    assert paths[0] == paths[1]
    assert (tmp_path / "calls.txt").read_text().count("1") == 1



def test_a_component_analysis_run_into_the_cache_says_so(tmp_path, monkeypatch, capsys):
    """The clamp analyses a cold cache runs (minutes each) are announced on stderr and timed."""
    import subprocess
    from pathlib import Path

    from mbs.track import params

    def run(cmd, **kw):
        (Path(cmd[cmd.index("--out") + 1]) / "skl14.preload.json").write_text('{"clamp_force_N": 1.0}')
        return subprocess.CompletedProcess(cmd, 0, "", "")

    monkeypatch.setattr(params.subprocess, "run", run)
    req = params.AnalysisRequest(("preload", "--clamp", "skl14"), "skl14.preload.json", "preload-skl14.json", ())
    path = params._run_stage(req, tmp_path)
    err = capsys.readouterr().err
    assert path.is_file()
    assert "component analysis preload-skl14: not in the cache, made once now by `pipeline.py preload --clamp skl14`" in err
    assert "component analysis preload-skl14: made in" in err

def test_measured_pad_curve_runs_the_lab_test(fake_lab_body, monkeypatch, tmp_path):  # noqa: F811
    """``--pad FILE.csv``: a measured curve written from the Zw 700 table gives the built-in
    Zw 700 lab test to round-off (lumped and component lateral models); the JSON names the pad
    by the file's stem and its source; a curve twice as stiff rolls the rail less."""
    import pipeline
    from cadfem.data.rail_pads import rail_pad
    from mbs.analyses import labtest

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    ref = rail_pad("Zw700")
    rows = "".join(f"{float(d) * 1e3!r},{float(f) / 1e3!r}\n" for d, f in zip(ref.deflection_m, ref.force_N))
    p, stiff = tmp_path / "My Pad.csv", tmp_path / "stiff.csv"
    p.write_text("deflection_mm,force_kN\n" + rows)
    stiff.write_text("deflection_mm,force_kN\n" + "".join(
        f"{float(d) * 1e3!r},{2.0 * float(f) / 1e3!r}\n" for d, f in zip(ref.deflection_m, ref.force_N)))
    for extra in ({"lateral-stiffness-kN-mm": "70"}, {}):
        base = {"category": "C", "clamp": "skl21", **extra}
        built = labtest.sweep_case({**base, "pad": "zw700"})
        measured = labtest.sweep_case({**base, "pad": str(p)})
        assert measured == pytest.approx(built, rel=1e-9, abs=1e-12)
        assert labtest.sweep_case({**base, "pad": str(stiff)})["rail_rotation_deg"] < built["rail_rotation_deg"]
    assert pipeline.main(["labtest", "--category", "C", "--clamp", "skl21", "--pad", str(p), "--lateral-stiffness-kN-mm",
                          "70", "--out", str(tmp_path / "out")]) == 0
    data = json.loads((tmp_path / "out" / "labtest-C-skl21-my_pad.json").read_text())
    assert data["pad"] == "My Pad" and data["fastening"]["pad_source"].startswith("measured: My Pad.csv")
    assert data["fastening"]["pad_secant_kN_mm"] == pytest.approx(69.0, rel=1e-9)
    with pytest.raises(InputError, match="FILE.csv"):
        labtest.sweep_case({"category": "C", "clamp": "skl21", "pad": "zw701"})
    # the long rail's lab comparison runs the lab test on the pad as the track was given it
    from mbs.analyses.track_section import compare_with_lab

    track = {"scenario": "typical-C", "clamp": "skl21", "pad": "My Pad", "pad_option": str(p),
             "rail_head_lateral_mm": 0.8}
    lab = compare_with_lab(track, lateral_stiffness_N_per_m=70e6)
    assert lab["lab_mm"] == pytest.approx(labtest.sweep_case({"category": "C", "clamp": "skl21", "pad": "zw700",
                                                              "lateral-stiffness-kN-mm": "70"})["rail_head_lateral_mm"],
                                          rel=1e-9)
