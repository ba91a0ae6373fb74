"""Linear critical speed: the cost of the contact linearization and of the eigenvalue scan.

    python bench/critical_speed.py [--layouts wheelset,bogie,coach] [--steps 116] [--track-kN-mm 30]
                                   [--nonlinear] [--seconds 10] [--sleeper-kN-mm 40]

For each layout of the built-in coach on S1002 / 60E1 1:40 at 1435 mm (rigid rails, and with
``--track-kN-mm K`` the rail heads on the 60E2's point stiffness on fastenings of K kN/mm):
prints the coordinates, the time of the linearized contact (delta-r function, 32 Hertz
contacts), of the scan (steps + 1 dense eigenproblems of twice the coordinates) and of the
Brent refinement, the critical speed and the peak memory of the process. ``--nonlinear``: also
the time of the wheelset contact table and of a run in time of ``--seconds`` at 400 km/h (kicked
5 mm) for the bogie and the coach with Polach and FASTSIM creep, on rigid rails and on
co-running rail heads (the same point stiffness, the rail's moving mass; the first run includes
numba's compilation unless cached) and on heads on sleepers (``--sleeper-kN-mm`` per sleeper,
mbs/track/sleeper_layer.py); the runs on heads take the table with its extension.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def main() -> None:
    from mbs.analyses.critical_speed import critical_speed, stability_scan
    from mbs.contact.linear_contact import linear_contact
    from mbs.contact.rails import rail_head
    from mbs.contact.setup import WheelsetOnTrack
    from mbs.contact.wheels import s1002
    from mbs.track.lateral_stiffness import (
        comoving_mass,
        foundation_of,
        rail_lateral_EI,
        rail_mass_per_metre,
        winkler_point_stiffness,
    )
    from mbs.vehicles.layouts import RailSupport, lateral_model
    from mbs.vehicles.recipe import load_vehicle

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--layouts", default="wheelset,bogie,coach")
    p.add_argument("--steps", type=int, default=116)
    p.add_argument("--track-kN-mm", type=float, default=30.0)
    p.add_argument("--sleeper-kN-mm", type=float, default=40.0,
                   help="the runs' sleepers: ballast per sleeper (default 40)")
    p.add_argument("--nonlinear", action="store_true")
    p.add_argument("--seconds", type=float, default=10.0)
    a = p.parse_args()
    recipe = load_vehicle()
    setup = WheelsetOnTrack(s1002(), rail_head("60E1"), gauge=1.435, inclination=40.0)
    t0 = time.perf_counter()
    contact = linear_contact(setup, recipe.axle_load())
    t_contact = time.perf_counter() - t0
    k_head, _ = winkler_point_stiffness(a.track_kN_mm * 1e6, 0.6, rail_lateral_EI("60E2"))
    print(f"linearized contact: {t_contact:.2f} s")
    print(f"{'layout':>9} {'rails':>8} {'coords':>6} {'scan [s]':>9} {'per speed [ms]':>14} "
          f"{'critical [s]':>12} {'v_crit [km/h]':>13}")
    for layout in a.layouts.split(","):
        for rails in (None, RailSupport(k_head)):
            model = lateral_model(recipe, layout, contact, rails=rails)
            t0 = time.perf_counter()
            stability_scan(model, [20 / 3.6 + k * (580 / 3.6) / a.steps for k in range(a.steps + 1)])
            t_scan = time.perf_counter() - t0
            t0 = time.perf_counter()
            res = critical_speed(model, 20 / 3.6, 600 / 3.6, a.steps)
            t_crit = time.perf_counter() - t0
            vc = f"{res.speed * 3.6:.1f}" if res.speed else res.status
            print(f"{layout:>9} {'rigid' if rails is None else 'on k':>8} {model.n:>6} {t_scan:>9.3f} "
                  f"{1e3 * t_scan / (a.steps + 1):>14.3f} {t_crit:>12.3f} {vc:>13}")
    if a.nonlinear:
        from mbs.analyses.run_in_time import run_in_time
        from mbs.track.sleeper_layer import lumped_sleepers
        from mbs.vehicles.layouts import SleeperSupport
        from mbs.vehicles.wheelset_forces import WheelsetForces
        from mbs.vehicles.wheelset_table import HEADS_EXTENSION, wheelset_table

        tables = {}
        for ext in (0.0, HEADS_EXTENSION):
            t0 = time.perf_counter()
            tables[ext] = wheelset_table(setup, recipe.axle_load(), extension=ext)
            print(f"wheelset contact table, extension {ext * 1e3:g} mm: {tables[ext].y.size} "
                  f"samples, {time.perf_counter() - t0:.2f} s")
        WheelsetForces(tables[0.0])(*(np.zeros(1) for _ in range(4)), 100.0)     # compile
        beta = foundation_of(k_head, rail_lateral_EI("60E2"))[1]
        m_head = comoving_mass(rail_mass_per_metre("60E2"), beta)
        lump = lumped_sleepers(a.track_kN_mm * 1e6, a.sleeper_kN_mm * 1e6, 0.6, rail_lateral_EI("60E2"))
        supports = {"rigid": None, "heads": RailSupport(k_head, m_head),
                    "sleepers": RailSupport(lump.head_to_ground, m_head, 0.0, SleeperSupport(
                        lump.head_to_sleeper, lump.sleeper_to_ground, lump.sleeper_mass(280.0, 0.6)))}
        print(f"{'layout':>9} {'rails':>8} {'coords':>6} {'creep':>8} {'simulated [s]':>13} "
              f"{'wall [s]':>9} {'wall / simulated':>16}")
        for layout in ("bogie", "coach"):
            for name, rails in supports.items():
                model = lateral_model(recipe, layout, contact, rails=rails)
                table = tables[0.0 if rails is None else HEADS_EXTENSION]
                for creep in ("polach", "fastsim"):
                    t0 = time.perf_counter()
                    run_in_time(model, WheelsetForces(table, model=creep), 400 / 3.6, a.seconds,
                                kick=5e-3)
                    wall = time.perf_counter() - t0
                    print(f"{layout:>9} {name:>8} {model.n:>6} {creep:>8} "
                          f"{a.seconds:>13.1f} {wall:>9.2f} {wall / a.seconds:>16.3f}")
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
