"""``pipeline.py clamp-stiffness --clamp NAME --direction lateral|longitudinal``: the installed
clamp's resistance to a lateral or longitudinal rail-foot displacement with the toes stuck to
the foot; writes NAME.stiffness.json."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from cadfem.cli.common import print_table
from cadfem.cli.preload import add_clamp_args, clamp_from_args

NAME = "clamp-stiffness"
HELP = ("tension clamp lateral / longitudinal stiffness: preload, then the rail foot moved with the "
        "toes stuck to it; writes NAME.stiffness.json")


def add_args(parser: argparse.ArgumentParser) -> None:
    add_clamp_args(parser)
    parser.add_argument("--direction", choices=("lateral", "longitudinal"), default="lateral",
                        help="rail-foot motion: lateral (y, default) or longitudinal (x)")
    parser.add_argument("--displacements-mm", default="0.1,0.5,1.0", metavar="LIST",
                        help="rail-foot displacements in mm, each applied as +d and -d (default 0.1,0.5,1.0)")
    parser.add_argument("--toes", choices=("stuck", "friction"), default="stuck",
                        help="toes tied to the foot (default, the tests' linear range) or on Coulomb "
                             "friction (the recipe's toe_friction, study Table 8: 0.1)")


def _displacements(text: str) -> list[float]:
    from cadfem.errors import InputError

    try:
        d = [float(v) * 1e-3 for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(f"--displacements-mm: not a comma-separated list of numbers: {text!r}") from None
    if not d or any(v <= 0 for v in d) or sorted(d) != d or len(set(d)) != len(d):
        raise InputError(f"--displacements-mm must be increasing positive values, got {text!r}")
    return d


def stiffness_summary(st: Any) -> dict[str, Any]:
    """The JSON summary of a StiffnessResult."""
    from cadfem.data.study import SKL14_LATERAL_RESISTANCE, TENSION_CLAMP_STIFFNESS

    cm = st.preload.clamp
    out: dict[str, Any] = {
        "clamp": cm.recipe.name,
        "direction": st.direction,
        "kinematics": st.kinematics,
        "stiffness_N_per_m": st.stiffness,
        "stiffness_definition": "rail seat: the two clamps of a fastening, one on each side of the rail",
        "stiffness_per_clamp_N_per_m": st.stiffness_per_clamp,
        "points": [{"displacement_mm": d * 1e3, "clamp_force_N": float(p), "clamp_force_at_minus_d_N": float(n),
                    "rail_seat_force_N": float(s)}
                   for d, p, n, s in zip(st.displacements, st.clamp_force_pos, st.clamp_force_neg,
                                         st.rail_seat_force)],
        "preload": {"deflection_mm": st.preload.deflection * 1e3, "clamp_force_N": st.preload.at.clamp_force,
                    "wire_diameter_m": cm.clamp.wire_diameter},
        "mesh": {"n_dof": 3 * cm.mesh.n_nodes, "n_elements": cm.mesh.n_elements,
                 "element_type": cm.mesh.element_type},
        "wall_s": {"preload": st.preload.wall_s, "stiffness": st.wall_s},
        "toes": st.toes,
        "foot": st.foot,
        # per point, the largest ratio over the toes of the tangential toe force to mu N: a
        # stuck toe above 1 would slide with the recipe's friction coefficient
        "toe_friction_use": {"plus_d": [float(v) for v in st.friction_use_pos],
                             "minus_d": [float(v) for v in st.friction_use_neg]},
    }
    study: dict[str, Any] = {}
    if cm.recipe.name in TENSION_CLAMP_STIFFNESS:
        ref = TENSION_CLAMP_STIFFNESS[cm.recipe.name][st.direction]
        study["table2_stiffness_N_per_m"] = ref
        study["table2_error_pct"] = 100.0 * (st.stiffness / ref - 1.0)
    if cm.recipe.name == "skl14" and st.direction == "lateral":
        t9 = SKL14_LATERAL_RESISTANCE
        rows = []
        for d_ref, f_ref in zip(t9["toe_displacement_m"], t9["force_N"]):
            hit = [i for i, d in enumerate(st.displacements) if abs(d - d_ref) < 1e-9]
            if hit:
                f = float(st.clamp_force_pos[hit[0]])
                rows.append({"displacement_mm": d_ref * 1e3, "clamp_force_N": f, "table9_force_N": f_ref,
                             "error_pct": 100.0 * (f / f_ref - 1.0)})
        study["table9_one_clamp"] = rows
    if study:
        study["source"] = "study Tables 2 and 9 (cadfem.data.study)"
        out["study"] = study
    return out


def handler(args: argparse.Namespace) -> int:
    from cadfem.analyses.clamp_stiffness import clamp_stiffness
    from cadfem.analyses.preload import preload_analysis
    from cadfem.atomic import write_json

    disp = _displacements(args.displacements_mm)
    cm, d = clamp_from_args(args)
    kin = "linear" if args.linear else "nonlinear"
    pre = preload_analysis(cm, d, kinematics=kin)
    st = clamp_stiffness(pre, args.direction, disp, toes=args.toes)
    summary = stiffness_summary(st)
    path = write_json(Path(args.out) / f"{cm.recipe.name}.stiffness.json", summary)
    rows = [(f"{p['displacement_mm']:.3f}", f"{p['clamp_force_N'] / 1e3:.3f}",
             f"{p['clamp_force_at_minus_d_N'] / 1e3:.3f}", f"{p['rail_seat_force_N'] / 1e3:.3f}")
            for p in summary["points"]]
    print_table(("d [mm]", "one clamp +d [kN]", "one clamp -d [kN]", "rail seat [kN]"), rows,
                title=f"clamp-stiffness {cm.recipe.name} {args.direction} ({kin}, preload "
                      f"{pre.at.clamp_force / 1e3:.2f} kN at {d * 1e3:.1f} mm)")
    extra = [("rail-seat stiffness [kN/mm]", f"{st.stiffness / 1e6:.3f}"),
             ("per clamp [kN/mm]", f"{st.stiffness_per_clamp / 1e6:.3f}")]
    if "study" in summary and "table2_error_pct" in summary["study"]:
        extra.append(("vs Table 2 [%]", f"{summary['study']['table2_error_pct']:+.1f}"))
    print_table(("quantity", "value"), extra)
    print(f"wrote {path}")
    return 0
