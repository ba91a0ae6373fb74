"""Long rail as a chain of short rail bodies joined at their end sections, against the one long body.

A kilometre of track cannot be one reduced body (the 12.6 m body already needs 9-11 GB to reduce,
docs/benchmarks.md). The alternative is a chain of short "cell" bodies of p rail seats each (the
long recipe cut to 0.6 p m, plus interfaces on both end sections), joined end to end by stiff
6-DOF bushings. This script measures what the joint sections do to the long rail section's answer
(typical-C, Skl 21 / Zw 700 by default):

    python bench/rail_segments.py [--seats 21] [--per-cell 1,3] [--join-stiffness 1e10]
                                  [--faces rbe2:1,rbe2:3,rbe3:3,rbe3:5]
                                  [--scenario typical-C] [--clamp skl21] [--pad zw700] [--components DIR]

``--faces COUPLING:PATCHES``: each end section is split into 1, 3 (head, web, foot), 5 or 9 patches
(FACES), each an rbe2 or rbe3 interface joined to its twin on the next cell. rbe2 patches keep the
section piecewise plane and rigid (stiffer than the continuous rail), rbe3 patches tie only the
patches' mean motions (softer): the two bracket the one body and close in on it as the patches
get finer (tests/test_segment_joints.py shows the bound on a bar). The rbe3 head / web / foot
joint is the one ``pipeline.py track-section --cells P`` uses (mbs/track/rail_cells.py).

Prints the gauge-point lateral displacement above every seat for the one long body and each
chain, the deviations, coordinates, wall time and peak memory. The bodies go to the body cache
(the 12.6 m one takes about 4 min and 9-11 GB once; ``--seats 7`` uses a 4.2 m rail instead).
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

# the repository root first: bench/mbs.py would shadow the mbs package
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from frozen_components import add_components_arg, use_components

from mbs.track.rail_cells import HEAD_WEB_Z_M, WEB_FOOT_Z_M

SEAT_SPACING_M = 0.6
#: z (down from the rail top) levels of the 60E2 section between its head, web and foot (those of
#: track-section --cells, mbs/track/rail_cells.py), the web's thirds and y levels across the foot,
#: set off the mesh's node levels so that no node falls on two patches [m]
HEAD_WEB_Z, WEB_FOOT_Z = HEAD_WEB_Z_M, WEB_FOOT_Z_M
WEB_THIRDS_Z = (0.07863, 0.11191)
FOOT_Y = (-0.03763, 0.00013, 0.03737)
#: joint sections: name -> the patches of an end section, (suffix, y range, z range) [m]; each
#: patch is one interface of the face's coupling, joined to its twin on the next cell by a bushing
FACES: dict[str, tuple[tuple[str, tuple[float, float], tuple[float, float]], ...]] = {
    "1": (("", (-1.0, 1.0), (-1.0, 1.0)),),
    "3": (("head", (-1.0, 1.0), (-1.0, HEAD_WEB_Z)), ("web", (-1.0, 1.0), (HEAD_WEB_Z, WEB_FOOT_Z)),
          ("foot", (-1.0, 1.0), (WEB_FOOT_Z, 1.0))),
    "5": (("head", (-1.0, 1.0), (-1.0, HEAD_WEB_Z)),
          ("web_up", (-1.0, 1.0), (HEAD_WEB_Z, WEB_THIRDS_Z[1])), ("web_low", (-1.0, 1.0), (WEB_THIRDS_Z[1], WEB_FOOT_Z)),
          ("foot_g", (-1.0, FOOT_Y[1]), (WEB_FOOT_Z, 1.0)), ("foot_f", (FOOT_Y[1], 1.0), (WEB_FOOT_Z, 1.0))),
    "9": (("head_g", (-1.0, FOOT_Y[1]), (-1.0, HEAD_WEB_Z)), ("head_f", (FOOT_Y[1], 1.0), (-1.0, HEAD_WEB_Z)),
          ("web_1", (-1.0, 1.0), (HEAD_WEB_Z, WEB_THIRDS_Z[0])), ("web_2", (-1.0, 1.0), WEB_THIRDS_Z),
          ("web_3", (-1.0, 1.0), (WEB_THIRDS_Z[1], WEB_FOOT_Z)),
          ("foot_1", (-1.0, FOOT_Y[0]), (WEB_FOOT_Z, 1.0)), ("foot_2", FOOT_Y[:2], (WEB_FOOT_Z, 1.0)),
          ("foot_3", FOOT_Y[1:], (WEB_FOOT_Z, 1.0)), ("foot_4", (FOOT_Y[2], 1.0), (WEB_FOOT_Z, 1.0))),
}


def face_names(patches: str) -> list[str]:
    """The interface-name suffixes of a joint section (``""`` for a whole-section patch)."""
    return [sfx for sfx, _, _ in FACES[patches]]


def end_points(coupling: str, patches: str) -> str:
    """The recipe tables of both end sections of a cell: each split into the patches of ``patches``."""
    out = []
    for end, x in (("end_a", "min"), ("end_b", "max")):
        for sfx, (y0, y1), (z0, z1) in FACES[patches]:
            name = f"{end}_{sfx}" if sfx else end
            out.append(f"""
[interfaces.points.{name}]
description = "cell end section x = {x} ({coupling}), patch {sfx or 'whole'}: joined to its twin on the next cell"
coupling = "{coupling}"
x_m = "{x}"
y_m = [{y0}, {y1}]
z_m = [{z0}, {z1}]
""")
    return "".join(out)


def cell_body(per_cell: int, cache: Path | None, coupling: str = "rbe2", patches: str = "1") -> Path:
    """The reduced cell of ``per_cell`` seats: rail_long.toml cut to 0.6 per_cell m, its foot strips
    and head patches, and both end sections as ``coupling`` patches (Guyan, in the body cache)."""
    from mbs.analyses.labtest import rail_body
    from mbs.track.rail_layout import LONG_RECIPE

    recipe = Path(tempfile.gettempdir()) / f"rail_cell_bench_{coupling}{patches}.toml"
    recipe.write_text(LONG_RECIPE.read_text() + end_points(coupling, patches))
    ends = ",".join(f"{e}_{s}" if s else e for e in ("end_a", "end_b") for s in face_names(patches))
    return rail_body(recipe, cache, extra=("--interfaces", f"track_strips,{ends}",
                                           "--length", f"{SEAT_SPACING_M * per_cell:g}"))


def chain_line(cell: Path, n_seats: int, per_cell: int, k_join: float, scenario: str, clamp: str,
               pad: str, patches: str = "1") -> tuple[np.ndarray, int]:
    """(gauge-point lateral displacement above every seat [m], coordinates) of the chained rail
    (mbs.track.rail_cells.RailCells: the cells' names, placement and joint bushings)."""
    from cadfem.errors import InputError
    from mbs.analyses.labtest import fastening_setup
    from mbs.analyses.track_section import STRIP_POINTS, wheel_load
    from mbs.track.assembly import solve_rail_on_seats
    from mbs.track.rail_cells import RailCells
    from mbs.track.rail_layout import WHEEL_OFFSET_SEATS

    try:
        chain = RailCells(n_seats, per_cell, SEAT_SPACING_M)
    except InputError as e:
        raise SystemExit(str(e)) from e
    setup = fastening_setup(clamp, pad)
    seats = range(1, n_seats + 1)
    mid = (n_seats + 1) // 2
    loads = [replace(wheel_load(scenario, s), interface=chain.name(s, "head"))
             for s in (mid - WHEEL_OFFSET_SEATS, mid + WHEEL_OFFSET_SEATS)]
    sol = solve_rail_on_seats(cell, [chain.name(s, "seat") for s in seats], setup, loads,
                              seat_strips=[[chain.name(s, p) for p in STRIP_POINTS] for s in seats],
                              extra=chain.scenario(cell, patches=face_names(patches), stiffness=k_join),
                              labels=[f"seat_{s}" for s in seats])
    rec = setup.recipe
    gauge = (0.0, rec.number("rail", "gauge_y_m"), rec.number("rail", "gauge_z_m"))
    line = np.array([sol.point_displacement(chain.name(s, "head"), gauge)[1] for s in seats])
    return line, sol.system.n_v


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seats", type=int, default=21, help="rail seats (odd, >= 5; 21: the study's 12.6 m)")
    ap.add_argument("--per-cell", default="1,3", help="seats per cell body, comma-separated")
    ap.add_argument("--join-stiffness", default="1e10", help="joint bushing stiffness [N/m, N m/rad], comma-separated")
    ap.add_argument("--faces", default="rbe2:1,rbe2:3,rbe3:3,rbe3:5",
                    help="joint sections COUPLING:PATCHES, comma-separated; COUPLING rbe2 or rbe3, PATCHES "
                         f"{'/'.join(FACES)} (the section split into head, web and foot patches)")
    ap.add_argument("--scenario", default="typical-C")
    ap.add_argument("--clamp", default="skl21")
    ap.add_argument("--pad", default="zw700")
    add_components_arg(ap)
    args = ap.parse_args()
    faces = [f.split(":") for f in args.faces.split(",")]
    for f in faces:
        if len(f) != 2 or f[0] not in ("rbe2", "rbe3") or f[1] not in FACES:
            raise SystemExit(f"--faces {':'.join(f)}: give COUPLING:PATCHES, COUPLING rbe2|rbe3, PATCHES {'|'.join(FACES)}")
    use_components(args.components)
    from mbs.analyses.track_section import (
        N_SEATS,
        STRIP_BODY_ARGS,
        long_rail_body,
        run_track_section,
    )

    n = args.seats
    t0 = time.perf_counter()
    # the study's 21 seats: the track-section body itself (same cache entry), else the recipe cut to n seats
    cut = () if n == N_SEATS else ("--length", f"{SEAT_SPACING_M * n:g}")
    mono_file = long_rail_body(extra=(*STRIP_BODY_ARGS, *cut))
    t_body = time.perf_counter() - t0
    t0 = time.perf_counter()
    mono = run_track_section(args.scenario, args.clamp, args.pad, body_file=mono_file)
    ref = np.array(mono["displacement_line"]["rail_head_lateral_mm"]) * 1e-3
    print(f"one {SEAT_SPACING_M * n:g} m body: {mono_file.name} (made or read in {t_body:.1f} s), "
          f"solve {time.perf_counter() - t0:.1f} s")
    lines = {"one body": ref}
    print(f"\n{'chain':>22} {'coords':>7} {'wall s':>7} {'peak GB':>8} {'loaded seat mm':>15} "
          f"{'dev. there %':>13} {'max |dev| mm':>13} {'end seat mm':>12}")
    print(f"{'one body':>22} {'':>7} {'':>7} {'':>8} {ref.max() * 1e3:15.4f} {'':>13} {'':>13} {ref[0] * 1e3:12.4f}")
    for p in (int(v) for v in args.per_cell.split(",")):
        for coupling, patches in faces:
            cell = cell_body(p, None, coupling, patches)
            for k in (float(v) for v in args.join_stiffness.split(",")):
                t0 = time.perf_counter()
                line, nv = chain_line(cell, n, p, k, args.scenario, args.clamp, args.pad, patches)
                dt = time.perf_counter() - t0
                peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
                i = int(np.argmax(ref))
                label = f"{p}-seat {coupling}x{patches} k{k:.0e}"
                lines[label] = line
                print(f"{label:>22} {nv:7d} {dt:7.1f} {peak:8.2f} {line[i] * 1e3:15.4f} "
                      f"{(line[i] / ref[i] - 1) * 100:13.1f} {np.abs(line - ref).max() * 1e3:13.4f} "
                      f"{line[0] * 1e3:12.4f}", flush=True)
    print("\ngauge-point lateral displacement above every seat [mm]")
    print(f"{'seat':>4} " + " ".join(f"{k:>22}" for k in lines))
    for s in range(n):
        print(f"{s + 1:4d} " + " ".join(f"{v[s] * 1e3:22.4f}" for v in lines.values()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
