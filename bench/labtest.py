#!/usr/bin/env python3
"""Virtual lab test: the study's Tables 14-15 and 22-24 beside this model's values, and wall times
(docs/benchmarks.md, section "Virtual fastening test").

    python bench/labtest.py                                  # component results from the analyses (cache)
    python bench/labtest.py --components tests/data/component_results
    python bench/labtest.py --lateral-model components      # guide plates + pad shear + clamps

Tables 14-15 are computed with the study's lumped lateral fastening stiffness of 70 kN/mm (its
validation value, section 5.5) unless ``--lateral-model components``; the clamp preloads come from
the clamp analyses. Tables 22-24: category C, Skl 21, Zw 1000 as the study states them.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from frozen_components import add_components_arg, use_components


def _cell(v: float | None, ndig: int = 2) -> str:
    return "-" if v is None else f"{v:.{ndig}f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_components_arg(ap)
    ap.add_argument("--lateral-model", choices=("lumped", "components"), default="lumped")
    ap.add_argument("--clamps", default=None, metavar="A,B",
                    help="only these clamps in Tables 14-15 (e.g. skl14,skl21: the frozen results hold no Skl 28 stiffness)")
    ap.add_argument("--skip-sensitivity", action="store_true")
    ap.add_argument("--skip-labtest", action="store_true", help="skip Tables 14-15")
    ap.add_argument("--track", action="store_true", help="also Tables 19 and 21 on the 12.6 m section (minutes)")
    ap.add_argument("--stop-sensitivity", action="store_true",
                    help="only the middle-bend stop's clearance / stiffness sensitivity (category C, Skl 21)")
    args = ap.parse_args(argv)
    use_components(args.components)
    from cadfem.cli.common import print_table
    from mbs.analyses.lab_tables import deviation_summary, table14_15
    from mbs.analyses.labtest import lab_rail_body, sweep_case
    from mbs.track.data.study_tables import (
        CLAMPS,
        PADS,
        TABLE22_PRELOAD,
        TABLE23_LATERAL_STIFFNESS,
        TABLE24_PAD_FACTOR,
    )

    t0 = time.perf_counter()
    lab_rail_body()
    t_body = time.perf_counter() - t0
    lat = {"lateral-stiffness-kN-mm": "70"} if args.lateral_model == "lumped" else {}
    if args.stop_sensitivity:
        _stop_sensitivity(lat)
        return 0
    if args.track:
        _track_tables(lat)
    if args.skip_labtest:
        return 0
    clamps = CLAMPS if args.clamps is None else tuple(args.clamps.split(","))
    for clamp in clamps:  # one case per clamp first: its component analyses, out of the timing
        sweep_case({"category": "C", "clamp": clamp, "pad": PADS[0].lower(), **lat})
    t = time.perf_counter()
    cells = table14_15(lat, clamps)
    per_case = (time.perf_counter() - t) / len(cells)
    rows = []
    for i in range(0, len(cells), len(PADS)):
        group = cells[i:i + len(PADS)]
        row: list[str] = [f"Cat {group[0]['category']} {group[0]['clamp']}"]
        for c in group:
            row += [_cell(c["head_study_mm"], 1), _cell(c["head_mm"]), _cell(c["foot_study_mm"]), _cell(c["foot_mm"]),
                    _cell(c["rotation_deg"])]
        rows.append(row)
    worst = [deviation_summary(cells, key, tol)["largest_mm"] or 0.0 for key, tol in (("head", 0.3), ("foot", 0.15))]
    head = ["case"] + [f"{p} {q}" for p in PADS for q in ("head study", "head", "foot study", "foot", "rot deg")]
    print_table(head, rows, title=f"Tables 14 (head) and 15 (foot) [mm], lateral model: {args.lateral_model}")
    print(f"largest deviation on the given cells: head {worst[0]:.2f} mm, foot {worst[1]:.2f} mm")
    print(f"rail body (made or read from cache): {t_body:.1f} s; one lab test: mean "
          f"{per_case:.3f} s, total {per_case * len(cells):.1f} s for {len(cells)} cases")
    if args.skip_sensitivity:
        return 0
    base = {"category": "C", "clamp": "skl21", "pad": "zw1000"}
    for title, table, key, fixed in (
            ("Table 22: preload [kN] (70 kN/mm)", TABLE22_PRELOAD, "preload_kN", {"lateral-stiffness-kN-mm": "70"}),
            ("Table 23: lateral stiffness [kN/mm] (18 kN)", TABLE23_LATERAL_STIFFNESS, "lateral_stiffness_kN_mm",
             {"preload-kN": "18"}),
            ("Table 24: pad factor (18 kN, 70 kN/mm)", TABLE24_PAD_FACTOR, "pad_factor",
             {"preload-kN": "18", "lateral-stiffness-kN-mm": "70"})):
        opt = {"preload_kN": "preload-kN", "lateral_stiffness_kN_mm": "lateral-stiffness-kN-mm",
               "pad_factor": "pad-factor"}[key]
        rows = []
        for v, h_ref, r_ref in zip(table[key], table["head_mm"], table["rotation_deg"]):
            o = sweep_case({**base, **fixed, opt: f"{v:g}"})
            rows.append([f"{v:g}", f"{h_ref:.2f}", f"{o['rail_head_lateral_mm']:.2f}", f"{r_ref:.2f}",
                         f"{o['rail_rotation_deg']:.2f}"])
        print_table([key, "head study", "head", "rot study deg", "rot deg"], rows, title=title)
    return 0


def _stop_sensitivity(lat: dict[str, str]) -> None:
    """Head, foot, rotation of category C / Skl 21 on the three pads (and Table 22's 10 and 30 kN)
    for the middle-bend stop's clearance c = 0.5..3 mm, its stiffness, and no stop."""
    from cadfem.cli.common import print_table
    from mbs.analyses.labtest import flat_outputs, input_from_options, run_labtest
    from mbs.track.data.study_tables import PADS
    from mbs.track.recipe import load_fastening_recipe

    variants: list[tuple[str, dict[str, object]]] = [("no stop", {"clamps.middle_bend_stop": False})]
    variants += [(f"c = {c:g} mm", {f"clamps.{n}.stop_clearance_m": c * 1e-3 for n in ("skl14", "skl21", "skl28")})
                 for c in (0.5, 1.0, 1.5, 2.0, 3.0)]
    variants += [(f"c = 1 mm, k = {k:g} kN/mm", {"clamps.stop_stiffness_N_per_m": k * 1e6}) for k in (25, 100, 200)]
    cases = [(p.lower(), None) for p in PADS] + [("zw1000", "10"), ("zw1000", "30")]
    rows = []
    for name, ov in variants:
        rec = load_fastening_recipe(overrides=ov)
        row = [name]
        for pad, pre in cases:
            opts = {"category": "C", "clamp": "skl21", "pad": pad, **lat, **({"preload-kN": pre} if pre else {})}
            o = flat_outputs(run_labtest(input_from_options(opts), recipe=rec))
            row += [f"{o['rail_head_lateral_mm']:.2f}", f"{o['rail_foot_lateral_mm']:.2f}", f"{o['rail_rotation_deg']:.2f}"]
        rows.append(row)
        print("  " + "  ".join(row), flush=True)
    head = ["variant"] + [f"{p}{'' if pre is None else ' ' + pre + ' kN'} {q}" for p, pre in cases
                          for q in ("head", "foot", "rot")]
    print_table(head, rows, title="middle-bend stop sensitivity: category C, Skl 21 [mm, deg]")


def _track_tables(lat: dict[str, str]) -> None:
    """Tables 19 and 21: lab test vs the 12.6 m section, every cell the study gives."""
    from cadfem.cli.common import print_table
    from mbs.analyses.labtest import sweep_case
    from mbs.analyses.track_section import (
        STRIP_BODY_ARGS,
        lab_category,
        long_rail_body,
        run_track_section,
        track_support,
    )
    from mbs.track.data.study_tables import TABLES19_21_LAB_TRACK_MM
    from mbs.track.recipe import load_fastening_recipe

    t = time.perf_counter()
    strips = track_support(load_fastening_recipe()) == "strips"
    long_rail_body(extra=STRIP_BODY_ARGS if strips else ())
    print(f"12.6 m rail body (made or read from cache): {time.perf_counter() - t:.1f} s", flush=True)
    k = float(lat["lateral-stiffness-kN-mm"]) * 1e6 if lat else None
    rows, worst, times, smaller = [], 0.0, [], True
    for (scen, clamp, pad), (lab_ref, track_ref) in TABLES19_21_LAB_TRACK_MM.items():
        lab = sweep_case({"category": lab_category(scen), "clamp": clamp, "pad": pad.lower(), **lat})
        t = time.perf_counter()
        tr = run_track_section(scen, clamp, pad.lower(), lateral_stiffness_N_per_m=k)
        times.append(time.perf_counter() - t)
        worst = max(worst, abs(tr["rail_head_lateral_mm"] - track_ref))
        smaller = smaller and tr["rail_head_lateral_mm"] < lab["rail_head_lateral_mm"]
        rows.append([scen, clamp, pad, f"{lab_ref:.2f}", f"{lab['rail_head_lateral_mm']:.2f}", f"{track_ref:.2f}",
                     f"{tr['rail_head_lateral_mm']:.2f}", f"{tr['loaded_seat']['rail_rotation_deg']:.2f}"])
        print("  " + "  ".join(rows[-1]), flush=True)
    print_table(["scenario", "clamp", "pad", "lab study", "lab", "track study", "track", "track rot deg"], rows,
                title="Tables 19 (typical) and 21 (limit): rail head lateral [mm], lab test vs 12.6 m section")
    print(f"track < lab in every cell: {smaller}; largest deviation from the study's track values: {worst:.2f} mm; "
          f"one 12.6 m case: median {sorted(times)[len(times) // 2]:.1f} s", flush=True)


if __name__ == "__main__":
    raise SystemExit(main())
