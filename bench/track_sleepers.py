"""Track section with sleepers (Prud'homme case): rigid half-sleepers against flexible B 70
sleepers under both rails, on the 12.6 m rail (bodies from the body cache, made on first use).

    python bench/track_sleepers.py [--pads zw687,zw1000] [--models rigid,flexible] [--rail-cant N] [--components DIR]

Prints per case the model, coordinates, wall time, peak memory and the head displacements.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

# the repository root first: bench/mbs.py would shadow the mbs package
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from frozen_components import add_components_arg, use_components


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pads", default="zw687,zw1000")
    ap.add_argument("--models", default="rigid,flexible")
    ap.add_argument("--clamp", default="skl21")
    ap.add_argument("--lateral-kN-mm", dest="lateral", type=float, default=70.0)
    ap.add_argument("--rail-cant", dest="cant", type=float, default=None, help="1:N (0 upright; default the recipe's)")
    add_components_arg(ap)
    args = ap.parse_args()
    use_components(args.components)
    from mbs.analyses.track_sleepers import run_track_sleepers

    print(f"{'model':>9} {'pad':>7} {'coords':>7} {'wall s':>7} {'peak GB':>8} {'rel mm':>7} {'abs mm':>7} "
          f"{'sleeper mm':>10} {'gauge mm':>9}")
    for model in args.models.split(","):
        for pad in args.pads.split(","):
            t0 = time.perf_counter()
            o = run_track_sleepers(args.clamp, pad, lateral_stiffness_N_per_m=args.lateral * 1e6, sleepers=model,
                                   cant_1_in=args.cant)
            dt = time.perf_counter() - t0
            peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
            gw = o.get("gauge_widening_max_mm", float("nan"))
            print(f"{model:>9} {pad:>7} {o['n_coordinates']:>7d} {dt:7.1f} {peak:8.2f} "
                  f"{o['rail_head_lateral_rel_sleeper_mm']:7.3f} {o['rail_head_lateral_mm']:7.3f} "
                  f"{o['sleeper_lateral_max_mm']:10.3f} {gw:9.3f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
