"""``pipeline.py preload --clamp NAME``: install a tension clamp (middle bend pushed down) and
report the toe forces, the clamp and rail-seat forces, the load-deflection curve and the
stresses; writes NAME.preload.json and NAME.preload.vtu."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from cadfem.cli.common import add_out_arg, parse_length, print_table

NAME = "preload"
HELP = ("tension clamp preload: middle bend pushed down (geometrically nonlinear, or --linear), "
        "toes on the rail foot; writes NAME.preload.json and NAME.preload.vtu")


def add_clamp_args(parser: argparse.ArgumentParser) -> None:
    """Options shared by the clamp stages: the clamp, its installation and its mesh."""
    parser.add_argument("--clamp", required=True, metavar="NAME",
                        help="tension clamp: skl14, skl21 or skl28 (recipes meshes/clamp_*.toml)")
    parser.add_argument("--deflection-mm", type=float, default=None, metavar="MM",
                        help="middle-bend deflection in mm (default: the recipe's nominal installation)")
    parser.add_argument("--wire-scale", type=float, default=1.0, metavar="F",
                        help="factor on the wire diameter, same centre-line (e.g. 1.15)")
    parser.add_argument("--linear", action="store_true",
                        help="small-strain kinematics instead of total Lagrangian St Venant-Kirchhoff")
    parser.add_argument("--layer", default=None, metavar="H",
                        type=lambda s: parse_length(s, "mm", 0.5e-3, 0.05, "--layer"),
                        help="element length along the wire; bare number in mm (default from the recipe)")
    parser.add_argument("--size", default=None, metavar="H",
                        type=lambda s: parse_length(s, "mm", 0.5e-3, 0.05, "--size"),
                        help="element size across the wire section; bare number in mm")
    parser.add_argument("--order", type=int, choices=(1, 2), default=None,
                        help="element order: 2 = hex20 (default), 1 = hex8")
    add_out_arg(parser)


def add_args(parser: argparse.ArgumentParser) -> None:
    add_clamp_args(parser)
    parser.add_argument("--curve-max-mm", type=float, default=15.0, metavar="MM",
                        help="the load-deflection curve runs from 0 to this deflection (default 15)")
    parser.add_argument("--curve-step-mm", type=float, default=1.5, metavar="MM",
                        help="deflection between curve points (default 1.5)")


def clamp_from_args(args: argparse.Namespace) -> tuple[Any, float]:
    """The ClampModel of ``--clamp`` with the mesh overrides, and the deflection [m]."""
    from cadfem.components.clamp import build_clamp
    from cadfem.errors import InputError
    from cadfem.recipe import component_recipe, components

    recipe = component_recipe(args.clamp)
    if recipe.kind != "clamp":
        clamps = [n for n, p in components().items() if "clamp" in p.name]
        raise InputError(f"--clamp: {args.clamp!r} is a {recipe.kind}, not a tension clamp; "
                         f"valid: {', '.join(sorted(clamps))}")
    if not (args.wire_scale > 0):
        raise InputError(f"--wire-scale must be positive, got {args.wire_scale!r}")
    cm = build_clamp(recipe, wire_scale=args.wire_scale, layer=args.layer, size=args.size, order=args.order)
    d = cm.nominal_deflection if args.deflection_mm is None else args.deflection_mm * 1e-3
    if not (0.0 < d <= 0.05):
        raise InputError(f"--deflection-mm must be within 0..50 mm, got {d * 1e3:g}")
    return cm, d


def _singular_mask(res: Any) -> Any:
    """Nodes within one wire diameter (arc length) of a concentrated load: the toe nodes bearing
    on the rail foot, the middle-bend nodes pressed by the washer (or the loaded apex node), where
    the nodal stress of a point contact is mesh-dependent. The elastic guide-plate seat is a
    distributed foundation, not a point load: only the two ends of each bonded groove, where
    the support stiffness jumps from k' to zero, are excluded (the full maximum is reported
    beside)."""
    import numpy as np

    from cadfem.analyses.clamp_supports import clamp_supports

    cm = res.clamp
    s = cm.swept.s
    sup = clamp_supports(cm, spec=res.spec, deflection=res.deflection)
    points = [cm.mesh.node_sets["middle_bend"]]
    for i in (sup.foot, sup.washer):
        if i is None:
            continue
        c = sup.contacts[i]
        f, _ = c.forces(cm.mesh.nodes, res.u, 1.0, res.multipliers[i])
        points.append(c.nodes[c.normal_forces(f) > 0.0])
    if sup.spec.seat == "bonded":  # the ends of the bonded groove: a jump of the support
        seat = sup.contacts[sup.seat]
        for m in sup.seat_masks:
            ends = seat.nodes[m]
            points.append(ends[[int(np.argmin(s[ends])), int(np.argmax(s[ends]))]])
    sing = s[np.concatenate(points)]
    return (np.abs(s[:, None] - sing[None, :]) < cm.clamp.wire_diameter).any(axis=1)


def preload_summary(res: Any, linear: Any | None = None) -> dict[str, Any]:
    """The JSON summary of a PreloadResult (keys of the CLI contract plus details)."""
    import numpy as np

    from cadfem.data.study import SKL14_PRELOAD, TENSION_CLAMP_PRELOAD_N

    cm = res.clamp
    vm = res.von_mises
    sing = _singular_mask(res)
    vm_reg = np.where(sing, -np.inf, vm)
    i = int(np.argmax(vm_reg))
    j = int(np.argmax(vm))
    load_node = int(cm.mesh.node_sets["middle_bend"][0])
    out: dict[str, Any] = {
        "clamp": cm.recipe.name,
        "kinematics": res.kinematics,
        "wire_diameter_m": cm.clamp.wire_diameter,
        "centerline_length_m": cm.clamp.length,
        "deflection_mm": res.deflection * 1e3,
        # the installation deflection: the travel of the washer (or, with the point load, of
        # the apex node) that presses the middle bend down
        "middle_bend_mm": res.deflection * 1e3,
        # what the apex node itself moved: the washer travel less the contact penetration
        # (augmented Lagrange, <= contact_tolerance_m) and less any tilt of the middle bend
        "middle_bend_node_mm": float(res.u[3 * load_node + 2]) * 1e3,
        "washer_penetration_mm": res.washer_penetration * 1e3,
        "toe_forces_N": [float(v) for v in res.at.toe_forces],
        "clamp_force_N": res.at.clamp_force,
        "rail_seat_force_N": 2.0 * res.at.clamp_force,
        "middle_bend_force_N": res.at.middle_bend_force,
        "seat_forces_N": [float(v) for v in res.at.seat_forces],
        "max_von_mises_Pa": float(vm[i]),
        "max_von_mises_location": {
            "xyz_m": cm.mesh.nodes[i], "part": cm.clamp.part_of([cm.swept.s[i]])[0],
            "s_m": float(cm.swept.s[i]),
            "excludes": "nodes within one wire diameter (arc length) of the toe contacts, the washer "
                        "contact and the ends of the bonded guide-plate grooves",
        },
        "max_von_mises_all_nodes_Pa": float(vm[j]),
        "max_von_mises_all_nodes_part": cm.clamp.part_of([cm.swept.s[j]])[0],
        "curve": [{"deflection_mm": 0.0, "clamp_force_N": 0.0, "toe_forces_N": [0.0, 0.0],
                   "middle_bend_force_N": 0.0}]  # the clamp as made: toes just touching
        + [{"deflection_mm": p.deflection * 1e3, "clamp_force_N": p.clamp_force,
            "toe_forces_N": [float(v) for v in p.toe_forces],
            "middle_bend_force_N": p.middle_bend_force} for p in res.curve],
        "mesh": {"n_nodes": cm.mesh.n_nodes, "n_elements": cm.mesh.n_elements,
                 "element_type": cm.mesh.element_type, "n_dof": 3 * cm.mesh.n_nodes},
        "solver": {"steps": len(res.solution.steps), "newton_iterations": res.solution.n_iterations,
                   "backend": res.solution.backend, "wall_s": res.wall_s},
    }
    if linear is not None:
        out["linear"] = {"toe_forces_N": [float(v) for v in linear.at.toe_forces],
                         "clamp_force_N": linear.at.clamp_force,
                         "rail_seat_force_N": 2.0 * linear.at.clamp_force,
                         "middle_bend_force_N": linear.at.middle_bend_force,
                         "wall_s": linear.wall_s}
    name = cm.recipe.name
    scale = cm.clamp.wire_diameter / float(cm.recipe.geometry["wire_diameter_m"])
    study: dict[str, Any] = {}
    nominal = abs(res.deflection - cm.nominal_deflection) < 1e-6
    if name in TENSION_CLAMP_PRELOAD_N and abs(scale - 1.0) < 1e-9 and nominal:
        ref = TENSION_CLAMP_PRELOAD_N[name]
        study["nominal_clamp_force_N"] = ref
        study["clamp_force_error_pct"] = 100.0 * (res.at.clamp_force / ref - 1.0)
    if name == "skl14" and abs(res.deflection - SKL14_PRELOAD["middle_bend_m"]) < 1e-4:
        key = {1.0: "rail_seat_force_N", 1.15: "plus15_rail_seat_force_N"}.get(round(scale, 6))
        if key:
            study["table11_rail_seat_force_N"] = SKL14_PRELOAD[key]
            study["rail_seat_force_error_pct"] = 100.0 * (2.0 * res.at.clamp_force / SKL14_PRELOAD[key] - 1.0)
    if study:
        study["source"] = "study Table 11 and sections 3.2 / 5.7 (cadfem.data.study)"
        out["study"] = study
    out["wire_scale"] = scale
    return out


def write_preload_outputs(res: Any, out: Path, linear: Any | None = None) -> tuple[dict[str, Any], list[Path]]:
    import numpy as np

    from cadfem.atomic import write_json
    from cadfem.mesh.io import write_vtu

    name = res.clamp.recipe.name
    summary = preload_summary(res, linear)
    vtu = write_vtu(res.clamp.mesh, Path(out) / f"{name}.preload.vtu", {
        "displacement_m": np.asarray(res.u).reshape(-1, 3),
        "von_mises_Pa": res.von_mises,
        "cauchy_stress_Pa": res.stress,
    })
    return summary, [write_json(Path(out) / f"{name}.preload.json", summary), vtu]


def handler(args: argparse.Namespace) -> int:
    from cadfem.analyses.preload import preload_analysis
    from cadfem.errors import InputError

    cm, d = clamp_from_args(args)
    if not (args.curve_step_mm > 0 and args.curve_max_mm > 0):
        raise InputError("--curve-max-mm and --curve-step-mm must be positive")
    n = round(args.curve_max_mm / args.curve_step_mm)
    curve = [k * args.curve_step_mm * 1e-3 for k in range(1, n + 1)]
    kin = "linear" if args.linear else "nonlinear"
    res = preload_analysis(cm, d, kinematics=kin, curve=curve)
    lin = None if args.linear else preload_analysis(cm, d, kinematics="linear")
    summary, paths = write_preload_outputs(res, args.out, lin)
    rows = [(f"{p.deflection * 1e3:.2f}", f"{p.toe_forces[0] / 1e3:.3f}", f"{p.toe_forces[1] / 1e3:.3f}",
             f"{p.clamp_force / 1e3:.3f}", f"{p.middle_bend_force / 1e3:.3f}") for p in res.curve]
    print_table(("deflection [mm]", "toe 1 [kN]", "toe 2 [kN]", "clamp [kN]", "middle bend [kN]"), rows,
                title=f"preload {cm.recipe.name} (wire {cm.clamp.wire_diameter * 1e3:.2f} mm, {kin}): "
                      f"{3 * cm.mesh.n_nodes} DOF, {res.wall_s:.1f} s")
    extra = [("rail-seat force (2 clamps) [kN]", f"{summary['rail_seat_force_N'] / 1e3:.3f}"),
             ("max von Mises [MPa]", f"{summary['max_von_mises_Pa'] / 1e6:.0f} ({summary['max_von_mises_location']['part']})")]
    if lin is not None:
        extra.append(("linear clamp force [kN]", f"{lin.at.clamp_force / 1e3:.3f}"))
    if "study" in summary and "rail_seat_force_error_pct" in summary["study"]:
        extra.append(("vs Table 11 [%]", f"{summary['study']['rail_seat_force_error_pct']:+.1f}"))
    print_table(("quantity", "value"), extra)
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0
