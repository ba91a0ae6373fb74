"""``pipeline.py sweep CASE``: a parameter study, each case an independent run.

    python pipeline.py sweep labtest --param preload-kN=10,12,14,16,18,20,24,28,30 \\
        --fixed category=C,clamp=skl21,pad=zw1000,lateral-stiffness-kN-mm=70 --out DIR
    python pipeline.py sweep beam --param L-m=0.5:2:0.5 --param load=tip,uniform --workers 2
    python pipeline.py sweep beam --param E-GPa=150:250:n5 --scheduler tcp://HOST:8786

Cases run in local worker processes (``--workers N``, default min(cores, cases)) or, with
``--scheduler tcp://HOST:PORT``, on a Dask distributed cluster. Writes ``DIR/sweep.csv``,
``DIR/sweep.json`` and ``DIR/sweep.png`` (docs/sweep.md). Exit status 1 if any case failed.
"""

from __future__ import annotations

import argparse

from cadfem.cli.common import add_out_arg, print_table

NAME = "sweep"
HELP = "parameter study: run a case over a grid of options (local processes or Dask), write sweep.csv/.json/.png"

_MAX_TABLE_OUTPUTS = 4


def add_args(parser: argparse.ArgumentParser) -> None:
    from mbs.sweep.cases import CASES

    parser.add_argument("case", metavar="CASE",
                        help=f"what to run: {', '.join(sorted(CASES))}, or module:function")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=SPEC",
                        help="a swept option: NAME=v1,v2,... or NAME=start:stop:step (stop included "
                             "when on the grid) or NAME=start:stop:nN (N points, linspace); "
                             "several --param sweep their Cartesian product")
    parser.add_argument("--fixed", action="append", default=[], metavar="K=V,K=V",
                        help="options held constant in every case")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="local worker processes (default: min(cores, cases)); ignored with --scheduler")
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="run the cases on this Dask distributed scheduler (extra 'cluster')")
    parser.add_argument("--warm-up", action="store_true",
                        help="run the first case alone before the others (builds shared caches once)")
    parser.add_argument("--no-progress", action="store_true", help="no progress display on stderr")
    add_out_arg(parser)


def handler(args: argparse.Namespace) -> int:
    from mbs.sweep.cases import case_target, resolve_case
    from mbs.sweep.executor import make_executor
    from mbs.sweep.grammar import case_grid, parse_fixed, parse_params
    from mbs.sweep.output import write_sweep
    from mbs.sweep.progress import Progress
    from mbs.sweep.run import run_sweep

    target = case_target(args.case)
    resolve_case(target)  # a missing case module is bad input, before any worker starts
    params = parse_params(args.param)
    fixed = parse_fixed(args.fixed)
    grid = case_grid(params, fixed)
    executor = make_executor(scheduler=args.scheduler, workers=args.workers, n_cases=len(grid))
    progress = None if args.no_progress else Progress(len(grid))
    try:
        res = run_sweep(args.case, target, params, fixed, grid, executor, on_done=progress,
                        warm_up=args.warm_up)
    finally:
        if progress is not None:
            progress.close()
        executor.close()
    files = write_sweep(args.out, res)

    outs = [k for k in res.output_names][:_MAX_TABLE_OUTPUTS]
    rows = []
    for c in res.cases:
        values = [c.outputs.get(k) for k in outs]
        rows.append((c.index, *(c.params[p] for p in params), c.status,
                     *("-" if v is None else v for v in values), f"{c.wall_s:.2f}",
                     c.error[:80]))
    where = res.scheduler if res.scheduler != "local" else f"{res.workers} local worker(s)"
    print_table(("case", *params, "status", *outs, "wall [s]", "error"), rows,
                title=f"sweep {res.case}: {len(res.cases)} cases on {where}, {res.n_failed} failed, "
                      f"{res.wall_s:.2f} s" + (f"; fixed {', '.join(f'{k}={v}' for k, v in fixed.items())}"
                                                if fixed else ""))
    if len(res.output_names) > len(outs):
        print(f"({len(res.output_names) - len(outs)} more outputs in sweep.csv)")
    print("wrote " + ", ".join(str(p) for p in files))
    return 1 if res.n_failed else 0
