"""``pipeline.py validate COMPONENT``: compare computed modes with the study's hammer test.

``validate rail``: Table 5 (free 1.5 m sample). ``validate sleeper``: Table 6, the B70 sleeper's
vertical bending modes on the four supports (cadfem/validate/sleeper.py); writes
DIR/sleeper.validate.json with ``rows`` and ``max_abs_error_pct`` per support.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from cadfem.cli.common import StageReport, add_model_args, print_table, recipe_from_args

NAME = "validate"
HELP = ("validate natural frequencies against the hammer tests (study Table 5: rail, Table 6: sleeper); "
        "--calibrate fits E")

#: modes requested first; doubled until every measured mode has a computed partner
_FIRST_REQUEST = 30
_MAX_REQUEST = 120


def add_args(parser: argparse.ArgumentParser) -> None:
    add_model_args(parser)
    parser.add_argument("--calibrate", action="store_true",
                        help="also fit Young's modulus (least squares on relative errors)")


def measured_modes(component: str) -> dict[str, tuple[float, ...]]:
    from cadfem.data.study import RAIL_60E2_HAMMER_TEST
    from cadfem.errors import InputError

    if component != "rail":
        raise InputError(f"no hammer-test data for component {component!r}; valid: rail, sleeper")
    t = RAIL_60E2_HAMMER_TEST
    return {"vertical": t["vertical_measured"], "lateral": t["lateral_measured"]}


def validate(recipe: Any, *, calibrate: bool = False) -> dict[str, Any]:
    """Run the modal analysis and the comparison; the JSON summary as a dict."""
    from cadfem.cli.modal import run_modal
    from cadfem.errors import SolverError
    from cadfem.validate.hammer import error_summary, fit_youngs_modulus, match_modes

    measured = measured_modes(recipe.name)
    n = _FIRST_REQUEST
    while True:
        mesh, analysis, seconds = run_modal(recipe, n)
        try:
            rows = match_modes(analysis.frequencies_hz, analysis.kinds, measured)
            break
        except SolverError:
            if n >= _MAX_REQUEST:
                raise
            n = min(2 * n, _MAX_REQUEST)
    result: dict[str, Any] = {
        "component": recipe.name,
        "profile": recipe.geometry.get("profile"),
        "length_m": recipe.geometry.get("length_m"),
        "n_dof": analysis.n_dof,
        "element_type": mesh.element_type,
        "E_Pa": recipe.material.E,
        "reference": "study Table 5: hammer test of the free 1.5 m 60E2 sample",
        "rows": [r.as_dict() for r in rows],
        **error_summary(rows),
        "solve_s": seconds,
        "warnings": _model_warnings(recipe),
    }
    if calibrate:
        from cadfem.validate.hammer import ComparisonRow

        E_fit = fit_youngs_modulus(rows, recipe.material.E)
        scale = (E_fit / recipe.material.E) ** 0.5  # exact: f ~ sqrt(E) at fixed nu, rho
        cal = [ComparisonRow(r.direction, r.mode, r.measured_hz, r.computed_hz * scale) for r in rows]
        result["calibrated_E_Pa"] = E_fit
        result["calibrated_rows"] = [r.as_dict() for r in cal]
        result["calibrated"] = error_summary(cal)
    return result


def _model_warnings(recipe: Any) -> list[str]:
    """Differences between the model and the tested sample that make the comparison moot."""
    from cadfem.data.study import RAIL_60E2_HAMMER_TEST

    warnings = []
    profile = str(recipe.geometry.get("profile", "")).upper()
    if profile != "60E2":
        warnings.append(f"the hammer test is of a 60E2 rail; this model uses {profile}")
    length = float(recipe.geometry.get("length_m", 0.0))
    tested = RAIL_60E2_HAMMER_TEST["length_m"]
    if abs(length - tested) > 1e-6:
        warnings.append(f"the hammer-test sample is {tested} m long; this model is {length:g} m "
                        "(frequencies scale roughly with 1/L^2)")
    return warnings


def _print(result: dict[str, Any]) -> None:
    rows = []
    cal = {(r["direction"], r["mode"]): r for r in result.get("calibrated_rows", [])}
    for r in result["rows"]:
        row = [r["direction"], r["mode"], f"{r['measured_hz']:.0f}", f"{r['computed_hz']:.1f}",
               f"{r['error_pct']:+.2f}"]
        if cal:
            c = cal[(r["direction"], r["mode"])]
            row += [f"{c['computed_hz']:.1f}", f"{c['error_pct']:+.2f}"]
        rows.append(row)
    headers = ["direction", "mode", "measured [Hz]", "computed [Hz]", "error [%]"]
    if cal:
        headers += ["calibrated [Hz]", "cal. error [%]"]
    print_table(headers, rows, title=f"validate {result['component']} ({result['n_dof']} DOF, "
                f"E = {result['E_Pa'] / 1e9:.1f} GPa) vs {result['reference']}")
    print(f"mean |error| {result['mean_abs_error_pct']:.2f} %, max |error| {result['max_abs_error_pct']:.2f} %")
    for warning in result.get("warnings", []):
        print(f"warning: {warning}")
    if cal:
        c = result["calibrated"]
        print(f"calibrated E = {result['calibrated_E_Pa'] / 1e9:.2f} GPa: mean |error| "
              f"{c['mean_abs_error_pct']:.2f} %, max |error| {c['max_abs_error_pct']:.2f} %")


def _print_sleeper(result: dict[str, Any]) -> None:
    def fmt(v: Any, spec: str) -> str:
        return "-" if v is None else format(v, spec)

    cal = {(r["support"], r["mode"]): r for r in result.get("calibrated_rows", [])}
    rows = []
    for r in result["rows"]:
        row = [r["support"], r["mode"], fmt(r["measured_hz"], ".0f"), f"{r['computed_hz']:.1f}",
               fmt(r["error_pct"], "+.2f"), f"{r['mac']:.3f}"]
        if cal:
            c = cal[(r["support"], r["mode"])]
            row += [f"{c['computed_hz']:.1f}", fmt(c["error_pct"], "+.2f")]
        rows.append(row)
    headers = ["support", "mode", "measured [Hz]", "computed [Hz]", "error [%]", "MAC"]
    if cal:
        headers += ["calibrated [Hz]", "cal. error [%]"]
    print_table(headers, rows, title=f"validate sleeper ({result['n_dof']} DOF, mass {result['mass_kg']:.1f} kg, "
                f"E = {result['E_Pa'] / 1e9:.1f} GPa) vs {result['reference']}")
    for name, err in result["max_abs_error_pct"].items():
        line = f"{name}: max |error| {err:.2f} %"
        if cal:
            line += (f"; calibrated (E = {result['calibrated_E_Pa'] / 1e9:.2f} GPa) "
                     f"{result['calibrated_max_abs_error_pct'][name]:.2f} %")
        print(line)


def handler(args: argparse.Namespace) -> int:
    from cadfem.atomic import write_json

    recipe = recipe_from_args(args)
    if recipe.kind == "sleeper":
        from cadfem.validate.sleeper import validate_sleeper

        result = validate_sleeper(recipe, calibrate=args.calibrate)
        path = write_json(args.out / f"{recipe.name}.validate.json", result)
        _print_sleeper(result)
        print(f"wrote {path}")
        return 0
    result = validate(recipe, calibrate=args.calibrate)
    path = write_json(args.out / f"{recipe.name}.validate.json", result)
    _print(result)
    print(f"wrote {path}")
    return 0


def run_default(out: Path) -> StageReport:
    """The rail against Table 5 (calibrated E beside) and the B 70 sleeper against Table 6."""
    from cadfem.atomic import write_json
    from cadfem.recipe import component_recipe
    from cadfem.validate.sleeper import validate_sleeper

    result = validate(component_recipe("rail"), calibrate=True)
    path = write_json(out / "rail.validate.json", result)
    rows = [("rail hammer test (Table 5) mean |error| [%]", f"{result['mean_abs_error_pct']:.2f}"),
            ("rail hammer test (Table 5) max |error| [%]", f"{result['max_abs_error_pct']:.2f}"),
            ("rail calibrated E [GPa]", f"{result['calibrated_E_Pa'] / 1e9:.1f}")]
    srec = component_recipe("sleeper")
    sleeper = validate_sleeper(srec)
    cited = srec.raw.get("reference", {}).get("mass_kg")
    spath = write_json(out / "sleeper.validate.json", sleeper)
    errs = sleeper["max_abs_error_pct"]
    rows += [(f"sleeper hammer test (Table 6) max |error|, {' / '.join(errs)} [%]",
              " / ".join(f"{v:.2f}" for v in errs.values())),
             ("sleeper elastic-pads modes 1-4 [Hz] (study)",
              ", ".join(f"{r['computed_hz']:.0f} ({r['measured_hz']:g})" for r in sleeper["rows"]
                        if r["support"] == "elastic-pads" and r["measured_hz"] is not None)),
             ("sleeper mass [kg]", f"{sleeper['mass_kg']:.1f}" + (f" (manufacturer {cited:g})" if cited else "")),
             ("sleeper E [GPa]", f"{sleeper['E_Pa'] / 1e9:.1f}")]
    return StageReport("validate", [path, spath], rows)
