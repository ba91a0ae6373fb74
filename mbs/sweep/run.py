"""Run every case of a sweep through an executor; gather one record per case.

A case that raises (bad input, a solver that fails, any exception) becomes a record with
``status = "failed"`` and its error message; the other cases still run. A worker process
that dies (BrokenProcessPool, a lost Dask worker) fails the cases it took the same way.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from mbs.sweep.cases import resolve_case
from mbs.sweep.executor import Executor


@dataclass(frozen=True)
class CaseResult:
    """One case: its index in the grid, options, outputs, status ("ok" | "failed"), error
    message ("" when ok) and wall time in the worker [s]."""

    index: int
    params: dict[str, str]
    outputs: dict[str, float | str | None]
    status: str
    error: str
    wall_s: float

    @property
    def ok(self) -> bool:
        return self.status == "ok"


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep: the case name and target, the swept values, the fixed options, the
    case records in grid order, the executor used and the total wall time [s]."""

    case: str
    target: str
    params: dict[str, list[str]]
    fixed: dict[str, str]
    cases: list[CaseResult]
    workers: int
    scheduler: str
    wall_s: float
    output_names: list[str] = field(default_factory=list)

    @property
    def n_failed(self) -> int:
        return sum(not c.ok for c in self.cases)


def _clean_value(value: Any) -> float | str | None:
    """A case output as a JSON-safe scalar: numbers as float (non-finite -> None), other
    scalars as their string."""
    if isinstance(value, bool):
        return float(value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    return number if math.isfinite(number) else None


def run_case(target: str, index: int, params: dict[str, str]) -> dict[str, Any]:
    """Run one case in a worker: resolve ``target`` ("module:function"), call it with
    ``params`` and return a plain dict (index, params, outputs, status, error, wall_s).

    Never raises for an error of the case itself: the exception becomes the record's error.
    Top-level so that it pickles to worker processes and Dask workers.
    """
    t0 = time.perf_counter()
    try:
        func = resolve_case(target)
        raw = func(dict(params))
        if not isinstance(raw, Mapping):
            raise TypeError(f"{target} returned {type(raw).__name__}, not a dict of outputs")
        outputs = {str(k): _clean_value(v) for k, v in raw.items()}
        status, error = "ok", ""
    except Exception as exc:  # noqa: BLE001 - a failed case is data, not a crash
        outputs, status, error = {}, "failed", f"{type(exc).__name__}: {exc}"
    return {"index": index, "params": dict(params), "outputs": outputs, "status": status,
            "error": error, "wall_s": time.perf_counter() - t0}


def run_sweep(case: str, target: str, params: dict[str, list[str]], fixed: dict[str, str],
              grid: Sequence[dict[str, str]], executor: Executor, *,
              on_done: Callable[[CaseResult, int, int], None] | None = None,
              warm_up: bool = False) -> SweepResult:
    """Submit every case of ``grid`` to ``executor`` and collect them as they complete.

    ``on_done(result, n_done, n_total)`` is called after each case (progress display).
    ``warm_up``: run case 0 alone first, then the others (so that a cache every case needs,
    such as the lab test's clamp analyses, is built once instead of by every worker at once).
    Returns the records sorted by grid index. The executor is not closed here.
    """
    t0 = time.perf_counter()
    done: dict[int, CaseResult] = {}
    batches = [range(1), range(1, len(grid))] if warm_up and len(grid) > 1 else [range(len(grid))]
    for batch in batches:
        futures = {executor.submit(run_case, target, i, dict(grid[i])): i for i in batch}
        _collect(executor, futures, grid, done, on_done)
    records = [done[i] for i in range(len(grid))]
    names: list[str] = []
    for r in records:
        names.extend(k for k in r.outputs if k not in names)
    return SweepResult(case=case, target=target, params={k: list(v) for k, v in params.items()},
                       fixed=dict(fixed), cases=records, workers=executor.workers,
                       scheduler=executor.scheduler, wall_s=time.perf_counter() - t0, output_names=names)


def _collect(executor: Executor, futures: dict[Any, int], grid: Sequence[dict[str, str]],
             done: dict[int, CaseResult], on_done: Callable[[CaseResult, int, int], None] | None) -> None:
    """Gather ``futures`` (future -> grid index) into ``done`` as they complete."""
    for future in executor.as_completed(list(futures)):
        i = futures[future]
        try:
            rec = future.result()
            res = CaseResult(index=i, params=dict(grid[i]), outputs=dict(rec["outputs"]),
                             status=str(rec["status"]), error=str(rec["error"]), wall_s=float(rec["wall_s"]))
        except Exception as exc:  # noqa: BLE001 - the worker itself died
            res = CaseResult(index=i, params=dict(grid[i]), outputs={}, status="failed",
                             error=f"worker lost: {type(exc).__name__}: {exc}", wall_s=float("nan"))
        done[i] = res
        if on_done is not None:
            on_done(res, len(done), len(grid))
