"""`pipeline.py sweep --scheduler`: the same sweep on a Dask distributed cluster started
in-process (LocalCluster, processes=False, tcp), with the same results as the local path."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pipeline
from cadfem.errors import InputError

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():  # type: ignore[no-untyped-def]
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=2, protocol="tcp",
                                  dashboard_address=None) as c:
        yield c


def test_dask_sweep_matches_the_analytical_and_the_local_results(cluster, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    address = cluster.scheduler_address
    assert address.startswith("tcp://")
    argv = ["sweep", "beam", "--param", "L-m=1:3:1", "--param", "fail=no,yes", "--fixed", "F-kN=15",
            "--no-progress"]
    rc = pipeline.main([*argv, "--scheduler", address, "--out", str(tmp_path / "dask")])
    assert rc == 1  # the fail=yes cases
    assert f"on {address}, 3 failed" in capsys.readouterr().out
    dask_doc = json.loads((tmp_path / "dask" / "sweep.json").read_text())
    assert dask_doc["meta"]["scheduler"] == address and dask_doc["meta"]["workers"] == 2
    assert (tmp_path / "dask" / "sweep.csv").exists() and (tmp_path / "dask" / "sweep.png").exists()
    EI = 210e9 * 3038.3e-8
    for case in dask_doc["cases"]:
        if case["params"]["fail"] == "yes":
            assert case["status"] == "failed" and "fails on purpose" in case["error"]
        else:
            L = float(case["params"]["L-m"])
            assert case["status"] == "ok"
            assert case["outputs"]["tip_deflection_mm"] == pytest.approx(15e3 * L**3 / (3 * EI) * 1e3, rel=1e-10)
    # one code path: the local executor gives the same table
    assert pipeline.main([*argv, "--workers", "1", "--out", str(tmp_path / "local")]) == 1
    local_doc = json.loads((tmp_path / "local" / "sweep.json").read_text())
    keys = ("index", "params", "outputs", "status", "error")
    assert [{k: c[k] for k in keys} for c in dask_doc["cases"]] == [{k: c[k] for k in keys} for c in local_doc["cases"]]


def test_identical_cases_are_separate_runs(cluster) -> None:  # type: ignore[no-untyped-def]
    # submit(pure=False): the same options twice are two tasks, not one cached result
    from mbs.sweep.executor import DaskExecutor
    from mbs.sweep.run import run_sweep

    ex = DaskExecutor(cluster.scheduler_address)
    try:
        grid = [{"L-m": "1"}, {"L-m": "1"}]
        res = run_sweep("beam", "mbs.sweep.demo:sweep_case", {"L-m": ["1"]}, {}, grid, ex)
    finally:
        ex.close()
    assert [c.index for c in res.cases] == [0, 1] and res.n_failed == 0


def test_unreachable_scheduler_is_an_input_error() -> None:
    from mbs.sweep.executor import DaskExecutor

    with pytest.raises(InputError, match=r"--scheduler tcp://127\.0\.0\.1:1: cannot connect"):
        DaskExecutor("tcp://127.0.0.1:1", timeout_s=1.0)
