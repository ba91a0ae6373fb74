"""Virtual lab test against the study: Tables 14-15 (categories C, D, E) and 22-24 (sensitivity),
lumped lateral fastening stiffness 70 kN/mm as in the study, clamp figures from the frozen
component results, coarse rail body.

What this model reproduces and what it does not (docs/fastening.md, "Comparison with the study"):
the rail foot displacements of Table 15 (within 0.15 mm) and the lateral-stiffness trend of
Table 23 follow from statics and hold; the pad and clamp orderings hold; the head displacements on
the soft pads do not: even with the clamps' middle-bend stops and the flexible foot the roll moment
of the EN 13481-2 load makes the rail roll about 3.4x more than the study reports (the strict
xfail tests below record the measured figures).
"""

from __future__ import annotations

import itertools
import math

import pytest
from test_labtest_common import (  # noqa: F401
    coarse_lab_body,
    coarse_strip_body,
    fake_lab_body,
    frozen_components,
)

from mbs.track.data.study_tables import (
    PADS,
    TABLE14_HEAD_MM,
    TABLE15_FOOT_MM,
    TABLE22_PRELOAD,
    TABLE23_LATERAL_STIFFNESS,
    TABLE24_PAD_FACTOR,
)


@pytest.fixture()
def case(fake_lab_body, monkeypatch):  # noqa: F811
    from mbs.analyses import labtest

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)

    def run(**params: str) -> dict[str, float]:
        return labtest.sweep_case({k.replace("_", "-"): v for k, v in params.items()})
    return run


LUMPED = {"lateral_stiffness_kN_mm": "70"}


def test_table15_foot_displacements(case):  # the fixture stands in the coarse body
    """Every given cell of Table 15 within the issue's 0.15 mm (every clamp: the lumped lateral
    model needs the preload results only); the table of ``pipeline.py run`` (mbs.analyses.lab_tables)
    holds every cell, the study's beside."""
    from mbs.analyses.lab_tables import deviation_summary, table14_15

    rows = table14_15()
    assert len(rows) == 27
    given = [r for r in rows if r["foot_study_mm"] is not None]
    assert len(given) == sum(v is not None for c in TABLE15_FOOT_MM.values() for v in c)
    worst = max(abs(r["foot_mm"] - r["foot_study_mm"]) for r in given)
    assert worst <= 0.15
    foot = deviation_summary(rows, "foot", 0.15)
    assert foot["cells"] == foot["within"] == len(given)
    assert foot["largest_mm"] == worst
    head = deviation_summary(rows, "head", 0.3)
    assert head["cells"] == 21 and head["largest_at"] is not None


def test_orderings_of_pads_and_clamps(case):
    """Zw 1000 > Zw 700 >= Zw 687 for every category and clamp; on the soft pads Skl 28 < Skl 21 <= Skl 14."""
    for cat in ("C", "D", "E"):
        head = {(c, p): case(category=cat, clamp=c, pad=p, **LUMPED)["rail_head_lateral_mm"]
                for c in ("skl14", "skl21", "skl28") for p in ("zw687", "zw700", "zw1000")}
        for c in ("skl14", "skl21", "skl28"):
            assert head[(c, "zw1000")] > head[(c, "zw700")] >= head[(c, "zw687")]
        for p in ("zw700", "zw1000"):
            assert head[("skl28", p)] < head[("skl21", p)] <= head[("skl14", p)]


def test_table14_category_e_on_the_stiff_pad_within_0p3_mm(case):
    """Category E on Zw 687, where the pad hardly rolls: the head within 0.3 mm of Table 14 for every
    clamp (recipe body 1.88-2.07 mm against 1.9)."""
    for clamp in ("skl14", "skl21", "skl28"):
        ref = TABLE14_HEAD_MM[("E", clamp)][0]
        got = case(category="E", clamp=clamp, pad="zw687", **LUMPED)["rail_head_lateral_mm"]
        assert got == pytest.approx(ref, abs=0.3), clamp


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="rail roll on the soft pads: head Zw 700 C 4.2-4.4 mm (study 1.7-1.8), E 5.2-5.3 "
                   "(2.0-2.2), Zw 1000 C 6.1-6.4 (2.1-2.3), Zw 687 C 1.29-1.42 (1.7), D 0.74-0.75 (1.2); largest "
                   "deviation 4.0 mm (with the middle-bend stop and the flexible foot)")
def test_table14_head_displacements_within_0p3_mm(case):
    for (cat, clamp), cells in TABLE14_HEAD_MM.items():
        for pad, ref in zip(PADS, cells):
            if ref is not None:
                got = case(category=cat, clamp=clamp, pad=pad.lower(), **LUMPED)["rail_head_lateral_mm"]
                assert got == pytest.approx(ref, abs=0.3), (cat, clamp, pad)


def test_category_ordering_e_c_d(case):
    """E > C > D as in Table 14 (recipe body, Skl 21: Zw 687 1.94 > 1.32 > 0.75 mm; Zw 700 5.19 >
    4.27 > 2.25). It holds with the load's line through the gauge-side surface of the rail, X below
    the gauge line (the web face for E's 75 mm); through the vertical plane of the gauge face it
    did not (E 1.00 < C 1.35 on Zw 687)."""
    for pad in ("zw687", "zw700"):
        h = {c: case(category=c, clamp="skl21", pad=pad, **LUMPED)["rail_head_lateral_mm"] for c in "CDE"}
        assert h["E"] > h["C"] > h["D"]


def _rows(case, key: str, opt: str, fixed: dict[str, str], table) -> list[dict[str, float]]:
    return [case(category="C", clamp="skl21", pad="zw1000", **fixed, **{opt: f"{v:g}"}) for v in table[key]]


def test_table22_preload_trend(case):
    """More clamp preload: less head displacement and less rail roll, as in Table 22."""
    out = _rows(case, "preload_kN", "preload_kN", LUMPED, TABLE22_PRELOAD)
    head = [o["rail_head_lateral_mm"] for o in out]
    rot = [o["rail_rotation_deg"] for o in out]
    assert all(b < a for a, b in itertools.pairwise(head)) and all(b < a for a, b in itertools.pairwise(rot))


@pytest.mark.xfail(strict=True, reason="with the middle-bend stop closed the roll depends less on the preload: "
                   "rotation 10 kN / 30 kN = 1.08 (study 0.70 / 0.52 = 1.35; 1.25 without the stop)")
def test_table22_relative_preload_effect_on_the_roll(case):
    """The relative effect of tripling the preload on the roll, study 0.70 / 0.52 = 1.35, within 12 %."""
    out = _rows(case, "preload_kN", "preload_kN", LUMPED, TABLE22_PRELOAD)
    rot = [o["rail_rotation_deg"] for o in out]
    assert rot[0] / rot[-1] == pytest.approx(TABLE22_PRELOAD["rotation_deg"][0] / TABLE22_PRELOAD["rotation_deg"][-1],
                                             rel=0.12)


def test_table23_lateral_stiffness_rows_relative_to_70(case):
    """The lumped spring carries P sin(alpha) whatever its stiffness: the roll does not change (the
    study's constant 0.6 deg) and the head moves by P sin(alpha) (1/k - 1/70): each row of Table 23
    relative to its 70 kN/mm row within 0.1 mm."""
    out = _rows(case, "lateral_stiffness_kN_mm", "lateral_stiffness_kN_mm", {"preload_kN": "18"},
                TABLE23_LATERAL_STIFFNESS)
    rot = [o["rail_rotation_deg"] for o in out]
    assert max(rot) - min(rot) < 1e-3 * max(rot)
    H = 75.0 * math.sin(math.radians(33.0))
    ref = TABLE23_LATERAL_STIFFNESS["head_mm"]
    for k, o, r in zip(TABLE23_LATERAL_STIFFNESS["lateral_stiffness_kN_mm"], out, ref):
        rel = o["rail_head_lateral_mm"] - out[-1]["rail_head_lateral_mm"]
        assert rel == pytest.approx(H * (1.0 / k - 1.0 / 70.0), rel=1e-3)
        assert rel == pytest.approx(r - ref[-1], abs=0.1)


def test_table24_softer_pad_more_roll(case):
    out = _rows(case, "pad_factor", "pad_factor", {"preload_kN": "18", **LUMPED}, TABLE24_PAD_FACTOR)
    assert out[0]["rail_rotation_deg"] > out[1]["rail_rotation_deg"]
    assert out[0]["rail_head_lateral_mm"] > out[1]["rail_head_lateral_mm"]


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="rail roll about 3.4x the study's on Zw 1000: head 6.1-9.1 mm (study 2.1-3.8), "
                   "roll 1.97-3.09 deg (0.52-0.70)")
def test_tables22_to_24_absolute_values(case):
    for key, opt, fixed, table in (("preload_kN", "preload_kN", LUMPED, TABLE22_PRELOAD),
                                   ("lateral_stiffness_kN_mm", "lateral_stiffness_kN_mm", {"preload_kN": "18"},
                                    TABLE23_LATERAL_STIFFNESS),
                                   ("pad_factor", "pad_factor", {"preload_kN": "18", **LUMPED}, TABLE24_PAD_FACTOR)):
        for o, h, r in zip(_rows(case, key, opt, fixed, table), table["head_mm"], table["rotation_deg"]):
            assert o["rail_head_lateral_mm"] == pytest.approx(h, abs=0.3)
            assert o["rail_rotation_deg"] == pytest.approx(r, abs=0.1)
