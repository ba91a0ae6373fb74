"""Running a sweep in local worker processes: physics of every case, failure handling,
parallel speed-up, and the sweep.csv / sweep.json / sweep.png outputs."""

from __future__ import annotations

import csv
import itertools
import json
import os
from pathlib import Path

import numpy as np
import pytest

import pipeline
from cadfem.errors import InputError
from mbs.sweep.demo import cantilever, sweep_case
from mbs.sweep.executor import LocalExecutor, make_executor
from mbs.sweep.grammar import case_grid, parse_params
from mbs.sweep.run import run_case, run_sweep

BEAM = "mbs.sweep.demo:sweep_case"


def _die(params: dict[str, str]) -> dict[str, float]:
    """A case whose worker process dies (no exception to catch)."""
    os._exit(3)


def test_demo_case_is_exact_for_hermite_elements() -> None:
    # Hermite cubics are exact at the nodes for tip and uniform loads: F L^3 / 3EI, q L^4 / 8EI
    for n in (1, 3, 17):
        r = sweep_case({"E-GPa": "200", "I-cm4": "1000", "L-m": "2", "F-kN": "5", "elements": str(n)})
        EI = 200e9 * 1000e-8
        assert r["tip_deflection_mm"] == pytest.approx(5e3 * 2**3 / (3 * EI) * 1e3, rel=1e-10)
        assert r["tip_rotation_deg"] == pytest.approx(np.degrees(5e3 * 2**2 / (2 * EI)), rel=1e-10)
        assert r["root_moment_kNm"] == pytest.approx(10.0, rel=1e-10)
        r = sweep_case({"E-GPa": "200", "I-cm4": "1000", "L-m": "2", "F-kN": "5", "elements": str(n),
                        "load": "uniform"})
        assert r["tip_deflection_mm"] == pytest.approx((5e3 / 2) * 2**4 / (8 * EI) * 1e3, rel=1e-10)
        assert r["tip_rotation_deg"] == pytest.approx(np.degrees((5e3 / 2) * 2**3 / (6 * EI)), rel=1e-10)
        assert r["root_moment_kNm"] == pytest.approx(5.0, rel=1e-10)
    # the deflection line of a tip load is the cubic F x^2 (3L - x) / 6EI at every node
    u = cantilever(1.0, 1.0, 10, tip_force=1.0)
    x = np.linspace(0.0, 1.0, 11)
    # round-off grows with the condition number (~ n^4): 1e-10 relative, as above
    np.testing.assert_allclose(u[1:, 0], x[1:]**2 * (3 - x[1:]) / 6, rtol=1e-10, atol=0)
    assert np.all(u[0] == 0.0)


@pytest.mark.parametrize("params, fragment", [
    ({"E-GPa": "-210"}, "E-GPa"), ({"L-m": "0"}, "L-m"), ({"elements": "0"}, "elements"),
    ({"elements": "100000"}, "1..1000"), ({"load": "torque"}, "allowed: tip, uniform"),
    ({"colour": "red"}, "unknown option"), ({"fail": "yes"}, "on purpose"),
])
def test_demo_case_refuses_bad_input(params: dict[str, str], fragment: str) -> None:
    with pytest.raises(InputError, match="beam") as err:
        sweep_case(params)
    assert fragment in str(err.value)


def test_run_case_turns_exceptions_into_records() -> None:
    rec = run_case(BEAM, 4, {"fail": "yes"})
    assert rec["status"] == "failed" and rec["index"] == 4 and rec["outputs"] == {}
    assert rec["error"].startswith("InputError: beam: fail=yes")
    rec = run_case("mbs.no_such_module:sweep_case", 0, {})
    assert rec["status"] == "failed" and "not available" in rec["error"]


def test_local_sweep_every_case_correct_and_failures_isolated() -> None:
    params = parse_params(["L-m=0.5:2:0.5", "fail=no,yes"])
    grid = case_grid(params, {"F-kN": "20", "E-GPa": "210", "I-cm4": "3038.3"})
    ex = LocalExecutor(2)
    try:
        res = run_sweep("beam", BEAM, params, {}, grid, ex)
    finally:
        ex.close()
    assert [c.index for c in res.cases] == list(range(8))
    assert res.n_failed == 4 and res.workers == 2 and res.scheduler == "local"
    EI = 210e9 * 3038.3e-8
    for c in res.cases:
        assert c.params == grid[c.index]
        if c.params["fail"] == "yes":
            assert c.status == "failed" and "fails on purpose" in c.error and c.outputs == {}
        else:
            L = float(c.params["L-m"])
            assert c.status == "ok" and c.error == ""
            assert c.outputs["tip_deflection_mm"] == pytest.approx(20e3 * L**3 / (3 * EI) * 1e3, rel=1e-10)
    assert res.output_names[:2] == ["tip_deflection_mm", "analytic_tip_deflection_mm"]


def test_a_dying_worker_fails_its_cases_and_the_sweep_returns() -> None:
    grid = [{"x": "1"}, {"x": "2"}]
    ex = LocalExecutor(1)
    try:
        res = run_sweep("die", "test_sweep_run:_die", {"x": ["1", "2"]}, {}, grid, ex)
    finally:
        ex.close()
    assert res.n_failed == 2
    assert all(c.status == "failed" and c.error.startswith("worker lost") for c in res.cases)


def test_two_workers_run_cases_concurrently() -> None:
    # 4 cases that each wait 0.6 s and report their process and when they ran: with 2 workers,
    # two processes share the cases and some cases' intervals overlap. The workers' start-up
    # (imports) is taken out by a first sweep on the same executor. (The speed-up itself is a
    # benchmark, bench/sweep.py, not a timed test.)
    params = {"k": ["0", "1", "2", "3"]}
    grid = case_grid(params, {"sleep": "0.6"})
    ex = make_executor(scheduler=None, workers=2, n_cases=len(grid))
    try:
        warm = parse_params(["L-m=1,2"])
        assert all(c.ok for c in run_sweep("beam", BEAM, warm, {}, case_grid(warm, {}), ex).cases)
        res = run_sweep("timed", "test_sweep_run:_timed", params, {"sleep": "0.6"}, grid, ex)
    finally:
        ex.close()
    assert res.n_failed == 0
    assert len({c.outputs["pid"] for c in res.cases}) == 2
    spans = sorted((c.outputs["start"], c.outputs["end"]) for c in res.cases)
    assert any(b[0] < a[1] for a, b in itertools.pairwise(spans))  # a case started before the previous ended


def test_default_workers_is_min_of_cores_and_cases() -> None:
    ex = make_executor(scheduler=None, workers=None, n_cases=1)
    try:
        assert ex.workers == 1
    finally:
        ex.close()
    with pytest.raises(InputError, match="--workers 0"):
        LocalExecutor(0)


def test_cli_writes_csv_json_png_and_exits_nonzero_on_failure(tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    rc = pipeline.main(["sweep", "beam", "--param", "F-kN=10:30:10", "--param", "fail=no,yes",
                        "--fixed", "L-m=1.5,elements=4", "--workers", "2", "--no-progress",
                        "--out", str(tmp_path)])
    assert rc == 1  # the fail=yes cases failed
    out = capsys.readouterr().out
    assert "6 cases on 2 local worker(s), 3 failed" in out and "fails on purpose" in out
    doc = json.loads((tmp_path / "sweep.json").read_text())
    meta = doc["meta"]
    assert meta["case"] == "beam" and meta["target"] == BEAM
    assert meta["fixed"] == {"L-m": "1.5", "elements": "4"}
    assert meta["params"] == {"F-kN": ["10", "20", "30"], "fail": ["no", "yes"]}
    assert meta["workers"] == 2 and meta["scheduler"] == "local" and meta["n_failed"] == 3
    assert meta["wall_s"] > 0
    with (tmp_path / "sweep.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(doc["cases"]) == 6
    for row, case in zip(rows, doc["cases"]):
        assert int(row["case"]) == case["index"] and row["status"] == case["status"]
        assert row["F-kN"] == case["params"]["F-kN"] and row["L-m"] == "1.5"
        assert set(case) == {"index", "params", "outputs", "status", "error", "wall_s"}
        if case["status"] == "ok":
            F = float(case["params"]["F-kN"]) * 1e3
            exact = F * 1.5**3 / (3 * 210e9 * 3038.3e-8) * 1e3
            assert float(row["tip_deflection_mm"]) == pytest.approx(exact, rel=1e-10)
            assert case["outputs"]["tip_deflection_mm"] == pytest.approx(exact, rel=1e-10)
            assert row["error"] == ""
        else:
            assert row["tip_deflection_mm"] == "" and "fails on purpose" in row["error"]
    png = (tmp_path / "sweep.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_cli_bad_input_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert pipeline.main(["sweep", "nosuchcase", "--param", "a=1", "--out", str(tmp_path)]) == 2
    assert "valid cases" in capsys.readouterr().err
    assert pipeline.main(["sweep", "beam", "--param", "L-m=1:0:1", "--out", str(tmp_path)]) == 2
    assert "points away" in capsys.readouterr().err
    assert pipeline.main(["sweep", "beam", "--param", "L-m=1", "--scheduler", "localhost:8786",
                          "--out", str(tmp_path)]) == 2
    assert "tcp://HOST:PORT" in capsys.readouterr().err
    assert not (tmp_path / "sweep.json").exists()


def test_cli_missing_case_module_is_refused_before_running(tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert pipeline.main(["sweep", "mbs.no_such_module:sweep_case", "--param", "a=1,2",
                          "--out", str(tmp_path)]) == 2
    assert "not available" in capsys.readouterr().err
    assert not (tmp_path / "sweep.csv").exists()


def test_categorical_first_parameter_and_plain_progress(tmp_path: Path) -> None:
    import io

    from mbs.sweep.output import write_sweep
    from mbs.sweep.progress import Progress

    params = parse_params(["load=tip,uniform", "L-m=1,2"])
    grid = case_grid(params, {})
    stream = io.StringIO()
    progress = Progress(len(grid), stream=stream, use_tqdm=False)
    ex = LocalExecutor(1)
    try:
        res = run_sweep("beam", BEAM, params, {}, grid, ex, on_done=progress)
    finally:
        ex.close()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 4 and lines[-1].startswith("[4/4] case ") and all(" ok " in ln for ln in lines)
    files = write_sweep(tmp_path, res)
    assert [f.name for f in files] == ["sweep.csv", "sweep.json", "sweep.png"]
    assert files[2].read_bytes()[:4] == b"\x89PNG"


def _timed(params: dict[str, str]) -> dict[str, float]:
    """A case that reports when it ran (wall-clock start and end [s]) and in which process."""
    import os
    import time

    start = time.time()
    time.sleep(float(params["sleep"]))
    return {"start": start, "end": time.time(), "pid": float(os.getpid())}


@pytest.mark.parametrize("warm_up", [False, True])
def test_warm_up_runs_the_first_case_alone(warm_up: bool) -> None:
    params = {"k": ["0", "1", "2"]}
    grid = case_grid(params, {"sleep": "0.4"})
    ex = LocalExecutor(2)
    try:
        res = run_sweep("timed", "test_sweep_run:_timed", params, {"sleep": "0.4"}, grid, ex, warm_up=warm_up)
    finally:
        ex.close()
    assert res.n_failed == 0
    first_end = res.cases[0].outputs["end"]
    others_start = [c.outputs["start"] for c in res.cases[1:]]
    if warm_up:
        assert all(s >= first_end for s in others_start)
    else:
        assert min(others_start) < first_end  # case 1 runs beside case 0 on the second worker
