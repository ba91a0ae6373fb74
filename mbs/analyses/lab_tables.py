"""The study's Tables 14 and 15 (virtual lab test, EN 13481-2 categories C, D, E) computed cell by
cell beside the study's values: used by ``pipeline.py run`` and bench/labtest.py.

Every cell is one lab test (:func:`mbs.analyses.labtest.sweep_case`) of the category, clamp and
pad, with the study's lumped lateral fastening stiffness by default (70 kN/mm: its Tables 14-15
were computed with it). Cells the study leaves empty are computed too and carry ``None`` as the
study's value.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from mbs.analyses.labtest import sweep_case
from mbs.track.data.study_tables import CLAMPS, PADS, TABLE14_HEAD_MM, TABLE15_FOOT_MM

CATEGORIES = ("C", "D", "E")
#: the study's lumped lateral fastening stiffness of Tables 14-15 [kN/mm] (sweep-case option)
STUDY_LATERAL = {"lateral-stiffness-kN-mm": "70"}


def table14_15(options: Mapping[str, str] = STUDY_LATERAL, clamps: Sequence[str] = CLAMPS,
               categories: Sequence[str] = CATEGORIES) -> list[dict[str, Any]]:
    """One row per (category, clamp, pad): ``head_mm`` / ``foot_mm`` / ``rotation_deg`` computed,
    ``head_study_mm`` / ``foot_study_mm`` the study's (None where it gives none). ``options``: the
    other lab-test options (e.g. ``{}`` for the component lateral model)."""
    rows = []
    for cat in categories:
        for clamp in clamps:
            for ip, pad in enumerate(PADS):
                o = sweep_case({"category": cat, "clamp": clamp, "pad": pad.lower(), **options})
                rows.append({"category": cat, "clamp": clamp, "pad": pad,
                             "head_mm": o["rail_head_lateral_mm"], "head_study_mm": TABLE14_HEAD_MM[(cat, clamp)][ip],
                             "foot_mm": o["rail_foot_lateral_mm"], "foot_study_mm": TABLE15_FOOT_MM[(cat, clamp)][ip],
                             "rotation_deg": o["rail_rotation_deg"]})
    return rows


def deviation_summary(rows: Sequence[Mapping[str, Any]], key: str, tol_mm: float) -> dict[str, Any]:
    """Of the cells the study gives for ``key`` (``head`` or ``foot``): how many, how many within
    ``tol_mm``, the largest |deviation| [mm] and its cell."""
    given = [r for r in rows if r[f"{key}_study_mm"] is not None]
    if not given:
        return {"cells": 0, "within": 0, "tolerance_mm": tol_mm, "largest_mm": None, "largest_at": None}
    dev = [abs(r[f"{key}_mm"] - r[f"{key}_study_mm"]) for r in given]
    k = max(range(len(dev)), key=dev.__getitem__)
    w = given[k]
    return {"cells": len(given), "within": sum(d <= tol_mm for d in dev), "tolerance_mm": tol_mm,
            "largest_mm": dev[k], "largest_at": f"{w['category']} {w['clamp']} {w['pad']}"}
