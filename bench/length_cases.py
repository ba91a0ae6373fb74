"""The harness of the long-rail bench scripts (long_rail.py, track_dynamics.py): the options they
share, and each (seats, matrices) case run in a fresh process so that its peak memory is its own."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

from frozen_components import add_components_arg, use_components

ROOT = Path(__file__).resolve().parent.parent


def add_case_args(ap: argparse.ArgumentParser, seats: str) -> None:
    """--seats (default ``seats``), --modes, --dense-max, --scenario, --clamp, --pad, --components
    and the hidden --child SEATS:MODE of a case's own process."""
    ap.add_argument("--seats", default=seats)
    ap.add_argument("--modes", default="sparse,dense")
    ap.add_argument("--dense-max", type=int, default=121)
    ap.add_argument("--scenario", default="typical-C")
    ap.add_argument("--clamp", default="skl21")
    ap.add_argument("--pad", default="zw700")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    add_components_arg(ap)


def parse(ap: argparse.ArgumentParser) -> tuple[argparse.Namespace, tuple[int, str] | None]:
    """The arguments (the frozen components put to use) and, in a case's own process, its (seats, mode)."""
    args = ap.parse_args()
    use_components(args.components)
    if not args.child:
        return args, None
    seats, mode = args.child.split(":")
    return args, (int(seats), mode)


def cases(args: argparse.Namespace) -> Iterator[tuple[int, str]]:
    """(seats, mode) of every case asked for; dense cases above --dense-max seats are skipped
    (their n^2 memory and n^3 time)."""
    for seats in (int(s) for s in args.seats.split(",")):
        for mode in args.modes.split(","):
            if mode != "dense" or seats <= args.dense_max:
                yield seats, mode


def run_case(script: str, seats: int, mode: str, args: argparse.Namespace, extra: list[str]) -> dict | str:
    """Run ``script --child seats:mode`` with the shared options and ``extra``: the case's JSON
    line, or the last line of its error."""
    cmd = [sys.executable, script, "--child", f"{seats}:{mode}", "--scenario", args.scenario, "--clamp", args.clamp,
           "--pad", args.pad, *extra]
    if args.components is not None:
        cmd += ["--components", str(args.components)]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=False)
    if res.returncode != 0:
        return f"failed: {res.stderr.strip().splitlines()[-1:]}"
    return json.loads(res.stdout.strip().splitlines()[-1])


def child_output(result: dict) -> None:
    """A case's own process prints its figures as one JSON line."""
    print(json.dumps(result))
