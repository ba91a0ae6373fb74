"""``pipeline.py conicity``: delta-r function and EN 15302 equivalent conicity of a wheelset.

Writes ``DIR/conicity.json``: ``equivalent_conicity``, ``amplitude_mm``, ``method``, the delta-r
function as ``y_mm`` / ``delta_r_mm``, the Klingel wavelength and the conicity over amplitude.
The profile options are shared with ``contact-point`` (:func:`add_profile_args`).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from cadfem.cli.common import StageReport, add_out_arg, print_table
from mbs.contact.setup import NOMINAL_RADIUS

NAME = "conicity"
HELP = ("equivalent conicity (EN 15302) of a wheel/rail pair from its delta-r function: writes "
        "conicity.json")

METHOD_TEXT = {
    "integral": "EN 15302: non-linear kinematic (Klingel) equation integrated over one period of "
                "the delta-r function (the standard's benchmarked calculation)",
    "harmonic": "harmonic linearisation of the delta-r function (first Fourier coefficient)",
}


def add_profile_args(parser: argparse.ArgumentParser, wheel_radius_mm: float | None = 1e3 * NOMINAL_RADIUS,
                     wheel_radius_help: str = f"default {1e3 * NOMINAL_RADIUS:g}") -> None:
    """Wheel / rail / track options shared by the conicity and contact-point stages (the vehicle
    stages leave ``--wheel-radius-mm`` None by default: the vehicle recipe's, or 460)."""
    parser.add_argument("--wheel", default="s1002", metavar="s1002|FILE.csv",
                        help="wheel profile (default s1002; CSV: y = s from the tape circle, "
                             "+ field side, z = radius increase, mm)")
    parser.add_argument("--rail", default="60E1", metavar="60E1|60E2|FILE.csv",
                        help="rail head (default 60E1; CSV in the rail profile frame, z down, mm)")
    parser.add_argument("--inclination", type=float, default=40.0, metavar="N",
                        help="rail inclination 1:N, 0 = upright (default 40)")
    parser.add_argument("--gauge-mm", type=float, default=1435.0, help="track gauge (default 1435)")
    parser.add_argument("--flange-back-mm", type=float, default=1360.0,
                        help="flange-back spacing of the wheelset (default 1360)")
    parser.add_argument("--wheel-radius-mm", type=float,
                        default=wheel_radius_mm,
                        help=f"nominal rolling radius at the tape circle ({wheel_radius_help})")
    parser.add_argument("--rail-shift-mm", type=float, default=0.0,
                        help="lateral shift of both rail heads, + outward (default 0)")
    parser.add_argument("--rail-roll-deg", type=float, default=0.0,
                        help="roll of both rail heads about --roll-centre-z-mm, + head outward "
                             "(default 0)")
    parser.add_argument("--roll-centre-z-mm", type=float, default=172.0,
                        help="depth of the rail roll centre below the top of the head on the "
                             "rail centre line (default 172: the foot)")


def setup_from_args(args: argparse.Namespace) -> Any:
    """(WheelsetOnTrack, (right, left) RailMotion) from the profile options."""
    from cadfem.errors import InputError
    from mbs.contact.rails import rail_by_name
    from mbs.contact.setup import RailMotion, WheelsetOnTrack
    from mbs.contact.wheels import wheel_by_name

    for opt in ("gauge_mm", "flange_back_mm", "wheel_radius_mm", "rail_shift_mm", "rail_roll_deg",
                "roll_centre_z_mm", "inclination"):
        if not math.isfinite(getattr(args, opt)):
            raise InputError(f"--{opt.replace('_', '-')}: must be a finite number")
    if args.gauge_mm <= 0.0:
        raise InputError(f"--gauge-mm: must be positive, got {args.gauge_mm:g}")
    if not 1000.0 <= args.gauge_mm <= 2000.0:
        raise InputError(f"--gauge-mm: {args.gauge_mm:g} mm is outside 1000 .. 2000 mm")
    if args.wheel_radius_mm <= 0.0:
        raise InputError(f"--wheel-radius-mm: must be positive, got {args.wheel_radius_mm:g}")
    setup = WheelsetOnTrack(wheel_by_name(args.wheel), rail_by_name(args.rail),
                            gauge=args.gauge_mm * 1e-3, inclination=args.inclination,
                            flange_back_spacing=args.flange_back_mm * 1e-3,
                            nominal_radius=args.wheel_radius_mm * 1e-3)
    motion = RailMotion(shift=args.rail_shift_mm * 1e-3, roll=math.radians(args.rail_roll_deg),
                        centre=(0.0, args.roll_centre_z_mm * 1e-3))
    return setup, (motion, motion)


def add_args(parser: argparse.ArgumentParser) -> None:
    add_profile_args(parser)
    parser.add_argument("--amplitude-mm", type=float, default=3.0,
                        help="wheelset amplitude for the conicity (default 3)")
    parser.add_argument("--method", choices=tuple(METHOD_TEXT), default="integral",
                        help="conicity calculation (default integral, EN 15302)")
    parser.add_argument("--y-max-mm", type=float, default=10.0,
                        help="delta-r function over -Y..Y mm (default 10)")
    parser.add_argument("--y-step-mm", type=float, default=0.05,
                        help="step of the delta-r function (default 0.05)")
    add_out_arg(parser)


def compute(setup: Any, motions: Any, amplitude: float, method: str = "integral",
            y_max: float = 0.010, y_step: float = 5e-5) -> dict[str, Any]:
    """The conicity.json content for a setup (SI inputs)."""
    import numpy as np

    from cadfem.errors import InputError
    from mbs.contact.conicity import equivalent_conicity, klingel_wavelength
    from mbs.contact.geometry import delta_r_function

    if not (math.isfinite(amplitude) and amplitude > 0.0):
        raise InputError(f"--amplitude-mm: must be positive, got {amplitude * 1e3:g}")
    if not (y_max > 0.0 and 0.0 < y_step <= y_max / 4):
        raise InputError(f"--y-max-mm / --y-step-mm: need 0 < step <= max/4, got "
                         f"{y_max * 1e3:g} / {y_step * 1e3:g}")
    n = round(y_max / y_step)
    y = np.linspace(-n * y_step, n * y_step, 2 * n + 1)
    dr = delta_r_function(setup, y, motions=motions)
    conicity = equivalent_conicity(dr.y, dr.delta_r, amplitude, method)
    r0, e0 = dr.centred()
    amps, curve = [], []
    for a in np.arange(0.5e-3, y_max + 1e-12, 0.5e-3):
        try:
            curve.append(equivalent_conicity(dr.y, dr.delta_r, float(a), method))
            amps.append(float(a) * 1e3)
        except InputError:
            break
    return {
        "wheel": setup.wheel.name,
        "rail": setup.rail.name,
        "inclination": f"1:{setup.inclination:g}" if setup.inclination else "0",
        "gauge_mm": setup.gauge * 1e3,
        "flange_back_mm": setup.flange_back_spacing * 1e3,
        "rail_shift_mm": motions[0].shift * 1e3,
        "rail_roll_deg": math.degrees(motions[0].roll),
        "amplitude_mm": amplitude * 1e3,
        "equivalent_conicity": conicity,
        "method": method,
        "method_description": METHOD_TEXT[method],
        "r0_m": r0,
        "e0_m": e0,
        "klingel_wavelength_m": klingel_wavelength(r0, e0, conicity) if conicity > 0 else None,
        "conicity_vs_amplitude": {"amplitude_mm": amps, "equivalent_conicity": curve},
        "y_mm": (dr.y * 1e3).tolist(),
        "delta_r_mm": (dr.delta_r * 1e3).tolist(),
        "e_right_mm": (dr.e_right * 1e3).tolist(),
        "two_point_contact": dr.two_point.tolist(),
    }


def handler(args: argparse.Namespace) -> int:
    from cadfem.atomic import write_json

    setup, motions = setup_from_args(args)
    data = compute(setup, motions, args.amplitude_mm * 1e-3, args.method, args.y_max_mm * 1e-3,
                   args.y_step_mm * 1e-3)
    path = write_json(Path(args.out) / "conicity.json", data)
    c = data["conicity_vs_amplitude"]
    rows = [(f"{a:g}", f"{v:.4f}") for a, v in zip(c["amplitude_mm"], c["equivalent_conicity"])]
    print_table(("amplitude_mm", "equivalent_conicity"), rows,
                title=f"{data['wheel']} / {data['rail']} {data['inclination']}, gauge "
                      f"{data['gauge_mm']:g} mm ({data['method']})")
    wl = data["klingel_wavelength_m"]
    print(f"equivalent conicity at {data['amplitude_mm']:g} mm: {data['equivalent_conicity']:.4f}"
          + (f"; Klingel wavelength {wl:.2f} m" if wl else ""))
    print(f"wrote {path}")
    return 0


def table12(y_max: float = 0.008, y_step: float = 1e-4) -> dict[str, Any]:
    """The study's Table 12 recomputed: S1002 / 60E1 at 1:40, both rail heads moved outward by
    (gauge - 1435) / 2 by a lateral shift (C_L) or by a roll about the foot centre (C_R)."""
    from mbs.contact import study
    from mbs.contact.rails import rail_head
    from mbs.contact.setup import WheelsetOnTrack, motion_for_gauge_change
    from mbs.contact.wheels import s1002

    setup = WheelsetOnTrack(s1002(), rail_head("60E1"), gauge=1.435, inclination=40.0)
    amp = study.TABLE12_AMPLITUDE_MM * 1e-3
    c_l, c_r, rolls = [], [], []
    for g in study.TABLE12_GAUGE_MM:
        delta = (g - 1435) * 0.5e-3
        shift = motion_for_gauge_change(setup, delta, "shift")
        roll = motion_for_gauge_change(setup, delta, "roll")
        c_l.append(compute(setup, (shift, shift), amp, y_max=y_max, y_step=y_step)["equivalent_conicity"])
        c_r.append(compute(setup, (roll, roll), amp, y_max=y_max, y_step=y_step)["equivalent_conicity"])
        rolls.append(math.degrees(roll.roll))
    return {
        "gauge_mm": list(study.TABLE12_GAUGE_MM),
        "C_lateral": c_l,
        "C_rotational": c_r,
        "rail_roll_deg": rolls,
        "study_C_lateral": list(study.TABLE12_C_LATERAL),
        "study_C_rotational": list(study.TABLE12_C_ROTATIONAL),
        "amplitude_mm": study.TABLE12_AMPLITUDE_MM,
    }


def run_default(out: Path) -> StageReport:
    """S1002 / 60E1 at 1:40 on defaults, plus the study's Table 12 (C_L, C_R over 1431-1439 mm)."""
    from cadfem.atomic import write_json
    from mbs.contact.rails import rail_head
    from mbs.contact.setup import NO_MOTION, WheelsetOnTrack
    from mbs.contact.wheels import s1002

    setup = WheelsetOnTrack(s1002(), rail_head("60E1"))
    data = compute(setup, (NO_MOTION, NO_MOTION), 3e-3)
    data["table12"] = t12 = table12()
    path = write_json(Path(out) / "conicity.json", data)
    dev_l = [100 * (c / s - 1) for c, s in zip(t12["C_lateral"], t12["study_C_lateral"])]
    dev_r = [100 * (c / s - 1) for c, s in zip(t12["C_rotational"], t12["study_C_rotational"])]
    rows = [
        ("equivalent conicity S1002/60E1 1:40, 1435 mm, 3 mm",
         f"{data['equivalent_conicity']:.4f} (study 0.1784)"),
        ("Klingel wavelength [m]", f"{data['klingel_wavelength_m']:.2f}"),
        ("Table 12 C_L 1431..1439: max |dev| [%]", f"{max(abs(d) for d in dev_l):.1f}"),
        ("Table 12 C_R 1431..1439: max |dev| [%]", f"{max(abs(d) for d in dev_r):.1f}"),
    ]
    return StageReport(stage=NAME, outputs=[path], rows=rows)
