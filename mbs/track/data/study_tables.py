"""The study's tables for the virtual fastening test and the track models (sections 5.5-5.8, 7.1).

Transcribed from the study text (Zhang et al., CAD-FEM-MBS of rail fastenings; table numbers as
there). Units as in the key names; ``None`` = a cell the study did not compute. These are
*comparison* values (the study's SIMPACK results and the standard's load cases), never model
inputs, except the EN 13481-2 load cases (Table 13, the standard) and the wheel-rail contact
forces of Tables 18 and 20 (the study's vehicle runs, the loads of the long-rail scenarios).
"""

from __future__ import annotations

from types import MappingProxyType

#: Table 13 (EN 13481-2): load angle alpha [deg] to the vertical, X [mm] below the gauge line
#: of the load's line of action, P [kN] for 50 <= k_LFA < 200 MN/m and for k_LFA >= 200 MN/m
EN13481_2_LOAD_CASES = MappingProxyType({
    "A": {"alpha_deg": 38.6, "X_mm": 25.0, "P_kN": (55.0, 55.0)},
    "B": {"alpha_deg": 38.6, "X_mm": 25.0, "P_kN": (62.0, 65.0)},
    "C": {"alpha_deg": 33.0, "X_mm": 15.0, "P_kN": (75.0, 83.0)},
    "D": {"alpha_deg": 26.0, "X_mm": 15.0, "P_kN": (70.0, 76.0)},
    "E": {"alpha_deg": 40.0, "X_mm": 75.0, "P_kN": (100.0, 108.0)},
})
#: boundary between the two P columns of Table 13 (vertical fastening-assembly stiffness) [N/m]
K_LFA_COLUMN_BOUNDARY_N_PER_M = 200.0e6

PADS = ("Zw687", "Zw700", "Zw1000")
CLAMPS = ("skl14", "skl21", "skl28")

#: Table 14: virtual lab test, rail head lateral displacement [mm]; (category, clamp) -> per pad
TABLE14_HEAD_MM = MappingProxyType({
    ("C", "skl14"): (1.7, 1.8, None), ("C", "skl21"): (1.7, 1.8, 2.3), ("C", "skl28"): (1.7, 1.7, 2.1),
    ("D", "skl14"): (1.2, 1.2, None), ("D", "skl21"): (1.2, 1.2, 1.5), ("D", "skl28"): (1.2, 1.2, 1.4),
    ("E", "skl14"): (1.9, None, None), ("E", "skl21"): (1.9, 2.2, None), ("E", "skl28"): (1.9, 2.0, None),
})
#: Table 15: virtual lab test, rail foot lateral displacement [mm]
TABLE15_FOOT_MM = MappingProxyType({
    ("C", "skl14"): (0.58, 0.51, None), ("C", "skl21"): (0.58, 0.51, 0.50), ("C", "skl28"): (0.58, 0.51, 0.51),
    ("D", "skl14"): (0.42, 0.38, None), ("D", "skl21"): (0.42, 0.38, 0.39), ("D", "skl28"): (0.42, 0.38, 0.39),
    ("E", "skl14"): (0.93, None, None), ("E", "skl21"): (0.93, 0.84, None), ("E", "skl28"): (0.93, 0.84, None),
})

#: Tables 18 (typical cases, EN 13481-1) and 20 (EN 13481-2 limits for ballasted track): wheel-rail
#: contact force L (lateral) and V (vertical) [kN] and the contact position y [mm] (negative =
#: towards the rail inside from the head centre line) and z [mm] (positive = down from the top)
TRACK_CONTACT_FORCES = MappingProxyType({
    "typical-C": {"L_kN": 38.0, "V_kN": 150.0, "y_mm": -30.0, "z_mm": 3.8},
    "typical-D": {"L_kN": 28.0, "V_kN": 122.0, "y_mm": -17.0, "z_mm": 0.7},
    "typical-E": {"L_kN": 96.0, "V_kN": 221.0, "y_mm": -32.0, "z_mm": 5.6},
    "limit-C": {"L_kN": 78.0, "V_kN": 161.0, "y_mm": -32.0, "z_mm": 6.0},
    "limit-D": {"L_kN": 44.0, "V_kN": 150.0, "y_mm": -30.0, "z_mm": 4.0},
    "limit-E": {"L_kN": 101.0, "V_kN": 220.0, "y_mm": -33.0, "z_mm": 6.0},
})

#: Tables 19 (typical) and 21 (limit): rail head lateral displacement [mm], lab test and track
#: scenario (long rail section); (scenario, clamp, pad) -> (lab, track)
TABLES19_21_LAB_TRACK_MM = MappingProxyType({
    ("typical-C", "skl14", "Zw687"): (1.7, 0.6), ("typical-C", "skl14", "Zw700"): (1.8, 0.67),
    ("typical-C", "skl21", "Zw687"): (1.7, 0.6), ("typical-C", "skl21", "Zw700"): (1.8, 0.66),
    ("typical-C", "skl21", "Zw1000"): (2.3, 0.73),
    ("typical-C", "skl28", "Zw687"): (1.7, 0.6), ("typical-C", "skl28", "Zw700"): (1.7, 0.64),
    ("typical-C", "skl28", "Zw1000"): (2.1, 0.7),
    ("typical-E", "skl14", "Zw687"): (1.9, 1.6),
    ("typical-E", "skl21", "Zw687"): (1.9, 1.6), ("typical-E", "skl21", "Zw700"): (2.2, 1.8),
    ("typical-E", "skl28", "Zw687"): (1.9, 1.6), ("typical-E", "skl28", "Zw700"): (2.0, 1.7),
    ("limit-C", "skl14", "Zw687"): (1.7, 1.3), ("limit-C", "skl14", "Zw700"): (1.8, 1.5),
    ("limit-C", "skl21", "Zw687"): (1.7, 1.3), ("limit-C", "skl21", "Zw700"): (1.8, 1.5),
    ("limit-C", "skl21", "Zw1000"): (2.3, 1.7),
    ("limit-C", "skl28", "Zw687"): (1.7, 1.3), ("limit-C", "skl28", "Zw700"): (1.7, 1.4),
    ("limit-C", "skl28", "Zw1000"): (2.1, 1.7),
    ("limit-E", "skl14", "Zw687"): (1.9, 1.7),
    ("limit-E", "skl21", "Zw687"): (1.9, 1.7), ("limit-E", "skl21", "Zw700"): (2.2, 1.8),
    ("limit-E", "skl28", "Zw687"): (1.9, 1.7), ("limit-E", "skl28", "Zw700"): (2.0, 1.8),
})

#: Tables 22-24: category C, Zw 1000 (virtual lab test). Table 22: rail-seat clamp preload [kN]
#: at 70 kN/mm lateral fastening stiffness; Table 23: lateral fastening stiffness [kN/mm] at
#: 18 kN preload; Table 24: factor on the Zw 1000 vertical stiffness at 18 kN and 70 kN/mm.
#: Each: (parameter values, head displacement [mm], rail rotation [deg])
TABLE22_PRELOAD = MappingProxyType({
    "preload_kN": (10.0, 12.0, 14.0, 16.0, 18.0, 20.0, 24.0, 28.0, 30.0),
    "head_mm": (2.6, 2.6, 2.5, 2.4, 2.3, 2.3, 2.2, 2.1, 2.1),
    "rotation_deg": (0.70, 0.67, 0.67, 0.62, 0.60, 0.58, 0.55, 0.53, 0.52),
})
TABLE23_LATERAL_STIFFNESS = MappingProxyType({
    "lateral_stiffness_kN_mm": (20.0, 30.0, 40.0, 50.0, 60.0, 70.0),
    "head_mm": (3.8, 3.1, 2.8, 2.6, 2.5, 2.4),
    "rotation_deg": (0.6, 0.6, 0.6, 0.6, 0.6, 0.6),
})
TABLE24_PAD_FACTOR = MappingProxyType({
    "pad_factor": (0.5, 1.0),
    "head_mm": (2.41, 2.4),
    "rotation_deg": (0.62, 0.6),
})

#: section 5.8: lateral sleeper support. Measured unloaded stiffness at 0.25 mm [N/m], the range
#: under traffic load [N/m], and the Prud'homme case (200 kN axle load, 77 kN over 2 m of rail,
#: wheelbase 3 m, locomotive 1116)
SLEEPER_LATERAL_SUPPORT = MappingProxyType({
    "unloaded_N_per_m": 21.3e6,
    "unloaded_at_m": 0.25e-3,
    "loaded_range_N_per_m": (25.0e6, 40.0e6),
    "manchester_benchmark_N_per_m": 37.0e6,
    "prudhomme_axle_load_N": 200.0e3,
    "prudhomme_lateral_N": 77.0e3,
    "prudhomme_length_m": 2.0,
    "wheelbase_m": 3.0,
    "prudhomme_formula": "(sum Y_2m)_lim = alpha (10 + 2 Q / 3) kN, alpha = 1 (passenger, locomotive), 0.85 (freight)",
})

#: sections 5.4.4, 5.5 and 7.1.3: the study's simplified lateral fastening stiffness
LATERAL_FASTENING_STIFFNESS = MappingProxyType({
    "validation_N_per_m": 70.0e6,
    "range_N_per_m": (20.0e6, 80.0e6),
})

SOURCE = "study sections 5.5-5.8 and 7.1, Tables 13-24 (mbs/track/data/study_tables.py)"
