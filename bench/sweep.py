#!/usr/bin/env python3
"""Speed-up of `pipeline.py sweep` with 2 local workers against 1, on 16 cases.

    python bench/sweep.py                 # 16 "beam" demo cases of about 1 s CPU each
    python bench/sweep.py --case labtest  # 16 virtual lab tests (preload-kN = 10..25)
    python bench/sweep.py --case track-section  # 16 cases of the 12.6 m rail (lateral 20..80 kN/mm)

The demo case repeats a fixed number of 1000-element cantilever solves (a fixed amount of CPU
work, not a timed wait), calibrated here so that one case takes about --case-s seconds in this
process. Prints each run's cases, wall time and the speed-up; results in docs/benchmarks.md,
section "Parameter sweeps".
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mbs.sweep.cases import case_target
from mbs.sweep.executor import LocalExecutor, available_cores
from mbs.sweep.grammar import case_grid, parse_fixed, parse_params
from mbs.sweep.run import run_sweep

TRACK_FIXED = "scenario=typical-C,clamp=skl21,pad=zw700"
LABTEST_FIXED = "category=C,clamp=skl21,pad=zw1000,lateral-stiffness-kN-mm=70"


def _beam_grid(case_s: float) -> tuple[dict[str, list[str]], dict[str, str]]:
    from mbs.sweep.demo import sweep_case

    t0 = time.perf_counter()
    sweep_case({"elements": "1000", "repeat": "200"})
    per_solve = (time.perf_counter() - t0) / 200
    repeat = max(1, round(case_s / per_solve))
    return parse_params(["F-kN=1:16:1"]), {"elements": "1000", "repeat": str(repeat)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=("beam", "labtest", "track-section"), default="beam")
    ap.add_argument("--case-s", type=float, default=1.0, help="target CPU seconds per demo case")
    ap.add_argument("--workers", default="1,2,2,1", help="worker counts to run, in this order "
                    "(the default alternates to expose the drift of a shared machine)")
    ap.add_argument("--threads", type=int, default=None,
                    help="BLAS threads per worker (default: cores // workers, as the CLI)")
    args = ap.parse_args()

    if args.case == "beam":
        params, fixed = _beam_grid(args.case_s)
    elif args.case == "labtest":
        params, fixed = parse_params(["preload-kN=10:25:1"]), parse_fixed([LABTEST_FIXED])
    else:
        params, fixed = parse_params(["lateral-stiffness-kN-mm=20:80:4"]), parse_fixed([TRACK_FIXED])
    grid = case_grid(params, fixed)
    target = case_target(args.case)
    print(f"sweep benchmark: {len(grid)} {args.case} cases, fixed {fixed}; {available_cores()} cores, "
          f"load average {os.getloadavg()[0]:.2f}")
    walls: dict[int, list[float]] = {}
    for n in (int(w) for w in args.workers.split(",")):
        ex = LocalExecutor(n, args.threads)
        try:
            res = run_sweep(args.case, target, params, fixed, grid, ex)
        finally:
            ex.close()
        per_case = [c.wall_s for c in res.cases]
        walls.setdefault(n, []).append(res.wall_s)
        print(f"workers {n}: {len(res.cases)} cases, {res.n_failed} failed, wall {res.wall_s:.2f} s, "
              f"case wall {min(per_case):.2f}-{max(per_case):.2f} s (mean {sum(per_case) / len(per_case):.2f} s), "
              f"load average {os.getloadavg()[0]:.2f}")
        for c in res.cases:
            if not c.ok:
                print(f"  case {c.index} failed: {c.error}")
    base = min(walls)
    for n, w in walls.items():
        if n != base:
            ratios = ", ".join(f"{b / x:.2f}" for b, x in zip(walls[base], w))
            print(f"speed-up {n} vs {base} workers: {sum(walls[base]) / sum(w):.2f} on the summed wall "
                  f"times (per pair: {ratios}; ideal {n / base:.0f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
