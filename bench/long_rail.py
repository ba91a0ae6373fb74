"""Long rail sections from cells: time, memory and answer against the length, dense and sparse statics.

``pipeline.py track-section --cells P`` builds the rail from cells of P seats (mbs/track/rail_cells.py).
Its statics take a sparse tangent from SPARSE_FROM coordinates (mbs/integrate/tangent_solve.py);
this script solves the same section at several lengths with the tangents forced dense or sparse,
each case in a fresh process so that its peak memory is its own:

    python bench/long_rail.py [--seats 21,61,241,1001,2500] [--modes sparse,dense] [--per-cell 1]
                              [--dense-max 121] [--scenario typical-C] [--clamp skl21] [--pad zw700]
                              [--components DIR]

Prints seats, rail length, coordinates, Newton iterations, wall time, peak memory and the loaded
seat's head displacement: the same for every length that holds the two wheels' zone (the far
seats carry nothing), and the same dense and sparse (only the factorization differs). Dense cases
above ``--dense-max`` seats are skipped (their n^2 memory and n^3 time).
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

# the repository root first: bench/mbs.py would shadow the mbs package
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from length_cases import add_case_args, cases, child_output, parse, run_case


def one_case(seats: int, mode: str, per_cell: int, scenario: str, clamp: str, pad: str) -> dict:
    """Solve one section in this process (the child's work): the summary figures."""
    from mbs.analyses.track_section import run_track_section
    from mbs.integrate import tangent_solve

    tangent_solve.SPARSE_FROM = 0 if mode == "sparse" else 10**12
    t0 = time.perf_counter()
    out = run_track_section(scenario, clamp, pad, seats=seats, cells=per_cell)
    dt = time.perf_counter() - t0
    return {"seats": seats, "mode": mode, "length_m": seats * out["seat_spacing_m"],
            "n_v": out["coordinates"], "iterations": out["newton_iterations"],
            "seconds": dt, "peak_GB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6,
            "head_mm": out["rail_head_lateral_mm"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_case_args(ap, "21,61,241,1001,2500")
    ap.add_argument("--per-cell", type=int, default=1)
    args, child = parse(ap)
    if child:
        child_output(one_case(*child, args.per_cell, args.scenario, args.clamp, args.pad))
        return
    print(f"{args.scenario} {args.clamp} {args.pad}, cells of {args.per_cell} seat(s)")
    print(f"{'seats':>6} {'length m':>9} {'mode':>6} {'coords':>7} {'iter':>5} {'time s':>8} {'peak GB':>8} "
          f"{'head mm':>9}")
    for seats, mode in cases(args):
        r = run_case(__file__, seats, mode, args, ["--per-cell", str(args.per_cell)])
        if isinstance(r, str):
            print(f"{seats:>6} {mode:>6} {r}")
            continue
        print(f"{r['seats']:>6} {r['length_m']:>9.1f} {mode:>6} {r['n_v']:>7} {r['iterations']:>5} "
              f"{r['seconds']:>8.1f} {r['peak_GB']:>8.2f} {r['head_mm']:>9.6f}", flush=True)


if __name__ == "__main__":
    main()
