"""Tangency constructions and the 60E1 / 60E2 profiles of EN 13674-1:2017."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares

from cadfem.errors import InputError
from cadfem.geometry.construct import (
    chain_segments,
    circle_with_center_on,
    directed_line,
    fillet,
    line_intersection,
    oriented_circle,
    point_on_circle_at_y,
    tangent_point,
)
from cadfem.geometry.curves import Arc, Line, Segment
from cadfem.geometry.rail_profiles import RAIL_PROFILES, rail_profile
from cadfem.geometry.section import mass_per_metre, section_properties

DATA = Path(__file__).parent / "data"
MM = 1e-3
ANGLE_TOL = 1e-9  # rad, tangent continuity at every joint
# EN 13674-1 prints tangent points and centres to 3-4 decimals, and these printed values agree
# with one another only to about 2.2e-4 mm (the printed 60E1 R13 centre is 13.0002 mm from the
# printed end point (-36, -14.3)); printed positions are therefore compared to 5e-4 mm.
PRINTED_TOL_MM = 5e-4
# The study's CAD model of 60E2 (Table 4 of the study; seed text 000_7e5ba4edecda8918).
TABLE4_60E2 = {"area_cm2": 76.5, "mass_kg_per_m": 60.05, "Ixx_cm4": 3023.22, "Iyy_cm4": 511.30}
STEEL_RHO = 7850.0  # kg/m^3


# ------------------------------------------------------------------------------------- helpers
def tangent(seg: Segment, at_end: bool) -> np.ndarray:
    """Unit direction of travel of ``seg`` at its start or end."""
    if isinstance(seg, Line):
        d = np.subtract(seg.end, seg.start)
        return d / np.hypot(*d)
    p = np.asarray(seg.end if at_end else seg.start)
    r = p - np.asarray(seg.center)
    return math.copysign(1.0, seg.sweep) * np.array([-r[1], r[0]]) / np.hypot(*r)


def arcs(profile_name: str, radius_mm: float) -> list[Arc]:
    """The arcs of a profile with the given radius, in loop order."""
    return [
        s
        for s in rail_profile(profile_name).segments
        if isinstance(s, Arc) and abs(s.radius / MM - radius_mm) < 1e-9
    ]


def mm(p: tuple[float, float]) -> np.ndarray:
    return np.asarray(p) / MM


def distance_to_segments(points: np.ndarray, segments: tuple[Segment, ...]) -> np.ndarray:
    """(n,) distance of (n, 2) points to the nearest of the segments (exact lines and arcs)."""
    best = np.full(len(points), np.inf)
    for s in segments:
        a, b = np.asarray(s.start), np.asarray(s.end)
        if isinstance(s, Line):
            d = b - a
            t = np.clip((points - a) @ d / (d @ d), 0.0, 1.0)
            dist = np.hypot(*(points - a - t[:, None] * d).T)
        else:
            c = np.asarray(s.center)
            a0 = math.atan2(a[1] - c[1], a[0] - c[0])
            ang = np.arctan2(points[:, 1] - c[1], points[:, 0] - c[0])
            on_arc = np.mod((ang - a0) * math.copysign(1.0, s.sweep), 2 * math.pi) <= abs(s.sweep)
            to_ends = np.minimum(np.hypot(*(points - a).T), np.hypot(*(points - b).T))
            dist = np.where(on_arc, np.abs(np.hypot(*(points - c).T) - s.radius), to_ends)
        best = np.minimum(best, dist)
    return best


# ------------------------------------------------------------------------------ constructions
def test_fillet_between_two_lines_is_exact() -> None:
    a = directed_line((0.0, 0.0), (1.0, 0.0))
    b = directed_line((1.0, 0.0), (0.0, 3.0))  # left turn at (1, 0)
    f = fillet(a, b, 0.25)
    assert np.allclose(f.center, (0.75, 0.25), rtol=0, atol=1e-15)
    assert np.allclose(tangent_point(a, f, 1e-12), (0.75, 0.0), rtol=0, atol=1e-15)
    assert np.allclose(tangent_point(f, b, 1e-12), (1.0, 0.25), rtol=0, atol=1e-15)


def test_rounded_rectangle_area_and_continuity() -> None:
    """Rectangle w x h with four R fillets: area w h - (4 - pi) R^2, exact."""
    w, h, r = 0.3, 0.1, 0.02
    sides = [
        directed_line((0, 0), (1, 0)),
        directed_line((w, 0), (0, 1)),
        directed_line((w, h), (-1, 0)),
        directed_line((0, h), (0, -1)),
    ]
    chain = []
    for i, s in enumerate(sides):
        chain += [s, fillet(s, sides[(i + 1) % 4], r)]
    segs = chain_segments(chain, tol=1e-12)
    props = section_properties(segs)
    assert abs(props.area_m2 - (w * h - (4 - math.pi) * r * r)) <= 1e-14
    assert abs(props.perimeter_m - (2 * (w + h) - 8 * r + 2 * math.pi * r)) <= 1e-14


def test_fillet_too_large_for_the_corner() -> None:
    side = 0.05
    sides = [
        directed_line((0, 0), (1, 0)),
        directed_line((side, 0), (0, 1)),
        directed_line((side, side), (-1, 0)),
        directed_line((0, side), (0, -1)),
    ]
    chain = []
    for i, s in enumerate(sides):
        chain += [s, fillet(s, sides[(i + 1) % 4], 0.03)]  # two fillets of 0.03 on a side of 0.05
    with pytest.raises(InputError, match="backwards"):
        chain_segments(chain, tol=1e-12)


def test_constructions_without_solution() -> None:
    c1 = oriented_circle((0.0, 0.0), 1.0)
    c2 = oriented_circle((10.0, 0.0), 1.0)
    with pytest.raises(InputError, match="no fillet"):
        fillet(c1, c2, 2.0, near=(5.0, 0.0))  # offsets of radius 1 around centres 10 apart
    with pytest.raises(InputError, match="parallel"):
        line_intersection(directed_line((0, 0), (1, 1)), directed_line((0, 1), (2, 2)))
    with pytest.raises(InputError, match="no circle"):
        circle_with_center_on(c1, 1.0, directed_line((0.0, 5.0), (1.0, 0.0)), near=(0.0, 5.0))
    with pytest.raises(InputError, match="not tangent"):
        tangent_point(directed_line((0.0, 2.0), (1.0, 0.0)), c1, 1e-9)
    with pytest.raises(InputError, match="radius"):
        oriented_circle((0.0, 0.0), 0.0)
    with pytest.raises(InputError, match="two solutions"):
        fillet(c1, oriented_circle((1.0, 0.0), 1.0), 2.0)  # ambiguous without `near`
    with pytest.raises(InputError, match="does not reach"):
        point_on_circle_at_y(c1, 1.5, near=(1.5, 0.0))


def test_fillet_between_circles_is_in_oriented_contact() -> None:
    """Crown R80 of 60E1 as fillet(R300, R13): internally tangent to both, exactly."""
    r300 = oriented_circle((0.0, -300.0), 300.0)
    r13 = oriented_circle((-23.0, -15.0), 13.0)
    r80 = fillet(r300, r13, 80.0, near=(-7.5, -80.0))
    assert abs(math.dist(r80.center, r300.center) - 220.0) < 1e-12
    assert abs(math.dist(r80.center, r13.center) - 67.0) < 1e-12


# ------------------------------------------------------------------------------------ profiles
def test_names_case_insensitive_and_unknown() -> None:
    assert RAIL_PROFILES == ("60E1", "60E2")
    assert rail_profile("60e2") is rail_profile(" 60E2 ")
    with pytest.raises(InputError, match="60E1, 60E2"):
        rail_profile("UIC54")
    with pytest.raises(TypeError):
        rail_profile("60E1").published["area_m2"] = 1.0  # type: ignore[index]


@pytest.mark.parametrize("name", RAIL_PROFILES)
def test_closed_and_tangent_continuous(name: str) -> None:
    segs = rail_profile(name).segments
    for i, s in enumerate(segs):
        nxt = segs[(i + 1) % len(segs)]
        assert math.dist(s.end, nxt.start) < 1e-15, i
        t0, t1 = tangent(s, at_end=True), tangent(nxt, at_end=False)
        angle = abs(math.atan2(t0[0] * t1[1] - t0[1] * t1[0], t0 @ t1))
        assert angle < ANGLE_TOL, (i, angle)
    # arcs are consistent: the end is where the sweep leads
    for s in segs:
        if isinstance(s, Arc):
            assert math.dist(tuple(s.points(2)[-1]), s.end) < 1e-15


@pytest.mark.parametrize("name", RAIL_PROFILES)
def test_overall_dimensions(name: str) -> None:
    prof = rail_profile(name)
    pts = prof.outline(1e-4)
    crown = next(s for s in prof.segments if isinstance(s, Arc) and s.start[0] < 0 < s.end[0])
    assert abs(crown.center[1] - crown.radius) < 1e-15  # top of the head at z = 0 on the axis
    assert abs(pts[:, 1].max() - 0.172) < 1e-15  # height
    assert abs(pts[:, 0].max() - 0.075) < 1e-15 and abs(pts[:, 0].min() + 0.075) < 1e-15  # foot 150
    flanks = [prof.segments[0], prof.segments[prof.n_running - 1]]
    assert np.allclose(
        [mm(flanks[0].end), mm(flanks[1].start)], [[-36.0, 14.3], [36.0, 14.3]], rtol=0, atol=1e-12
    )
    web = [
        s
        for s in prof.segments
        if isinstance(s, Line) and s.start[0] == s.end[0] and abs(s.start[0]) < 0.02
    ]
    assert len(web) == 2
    assert abs(abs(web[0].start[0] - web[1].start[0]) - 16.5 * MM) < 1e-15  # web thickness
    assert np.allclose(
        sorted([mm(web[0].start)[1], mm(web[0].end)[1]]), [79.75, 111.75], rtol=0, atol=1e-12
    )


def test_60e1_crown_tangent_points() -> None:
    r300, r80, r13 = arcs("60E1", 300)[0], arcs("60E1", 80), arcs("60E1", 13)
    assert (
        abs(r300.start[0] / MM + 10.228) < PRINTED_TOL_MM
        and abs(r300.end[0] / MM - 10.228) < PRINTED_TOL_MM
    )
    assert abs(r80[0].start[0] / MM + 26.0265) < PRINTED_TOL_MM  # R13 -> R80 (left)
    assert abs(r80[1].end[0] / MM - 26.0265) < PRINTED_TOL_MM
    assert np.allclose(mm(r80[0].center), (-7.5005, 80.1279), rtol=0, atol=PRINTED_TOL_MM)
    assert np.allclose(mm(r13[1].center), (23.0160, 14.9491), rtol=0, atol=PRINTED_TOL_MM)
    assert np.allclose(mm(r13[1].end), (36.0, 14.3), rtol=0, atol=1e-12)


def test_60e2_crown_tangent_points() -> None:
    r200, r70, r16, r8 = arcs("60E2", 200)[0], arcs("60E2", 70), arcs("60E2", 16), arcs("60E2", 8)
    assert abs(r200.end[0] / MM - 11.889) < 1e-12  # construction input
    assert abs(r70[1].end[0] / MM - 24.4565) < PRINTED_TOL_MM
    assert abs(r16[1].end[0] / MM - 35.387) < PRINTED_TOL_MM
    assert np.allclose(mm(r8[1].end), (36.0, 14.3), rtol=0, atol=1e-12)
    assert np.allclose(mm(r8[0].start), (-36.0, 14.3), rtol=0, atol=1e-12)
    assert np.allclose(mm(r70[1].center), (7.7278, 70.2299), rtol=0, atol=PRINTED_TOL_MM)
    assert np.allclose(mm(r16[1].center), (20.6328, 17.7946), rtol=0, atol=PRINTED_TOL_MM)
    assert np.allclose(mm(r8[1].center), (28.0099, 14.6997), rtol=0, atol=PRINTED_TOL_MM)


@pytest.mark.parametrize("name", RAIL_PROFILES)
def test_construction_lines_below_the_head(name: str) -> None:
    """Each straight element (right half) lies on the line the standard defines."""
    lines = {  # point the extension passes through (mm, z down), slope dz/dy
        "underside": ((0.0, 51.0), -1 / 2.75),
        "foot_inner": ((0.0, 140.5), 1 / 2.75),
        "foot_outer": ((75.0, 160.5), 1 / 14),
    }
    prof = rail_profile(name)
    straight = [s for s in prof.segments if isinstance(s, Line) and s.start[0] > 0 and s.end[0] > 0]
    for key, (p, slope) in lines.items():
        hits = []
        for s in straight:
            a, b = mm(s.start), mm(s.end)
            d = (b - a) / np.hypot(*(b - a))
            if abs(d[1] - slope * d[0]) < 1e-12:
                hits.append(s)
                assert abs(a[1] + slope * (p[0] - a[0]) - p[1]) < 1e-12, key
        assert len(hits) == 1, key
    r120 = arcs(name, 120)
    assert np.allclose(
        sorted(mm(a.center)[1] for a in r120), [79.75, 79.75, 111.75, 111.75], rtol=0, atol=1e-12
    )
    assert np.allclose(sorted(abs(mm(a.center)[0]) for a in r120), [128.25] * 4, rtol=0, atol=1e-12)
    assert np.allclose(
        sorted(mm(a.center)[1] for a in arcs(name, 35)),
        [60.25, 60.25, 131.25, 131.25],
        rtol=0,
        atol=1e-12,
    )
    for r, n in ((3, 2), (7, 4), (40, 2), (4, 2), (2, 2)):
        assert len(arcs(name, r)) == n, r


def test_60e1_section_matches_en13674() -> None:
    prof = rail_profile("60E1")
    p = section_properties(prof.segments)
    pub = prof.published
    for key, value in (("area_m2", p.area_m2), ("Ixx_m4", p.Ixx_m4), ("Iyy_m4", p.Iyy_m4)):
        assert abs(value / pub[key] - 1) < 5e-3, key
    # to the printed precision: 76.70 cm2, 3038.3 / 512.3 cm4, centroid 80.9 mm above the base
    assert abs(p.area_m2 * 1e4 - 76.70) <= 0.005
    assert abs(p.Ixx_m4 * 1e8 - 3038.3) <= 0.05
    assert abs(p.Iyy_m4 * 1e8 - 512.3) <= 0.05
    assert abs((0.172 - p.centroid_z_m) - pub["centroid_above_base_m"]) <= 0.05e-3
    assert abs(mass_per_metre(p, STEEL_RHO) - pub["mass_kg_per_m"]) <= 0.005


def test_60e2_section_matches_study_table4_and_en13674() -> None:
    prof = rail_profile("60E2")
    p = section_properties(prof.segments)
    assert abs(p.area_m2 * 1e4 / TABLE4_60E2["area_cm2"] - 1) < 5e-3
    assert abs(p.Ixx_m4 * 1e8 / TABLE4_60E2["Ixx_cm4"] - 1) < 5e-3
    assert abs(p.Iyy_m4 * 1e8 / TABLE4_60E2["Iyy_cm4"] - 1) < 5e-3
    assert abs(mass_per_metre(p, STEEL_RHO) / TABLE4_60E2["mass_kg_per_m"] - 1) < 5e-3
    for key, value in (("area_m2", p.area_m2), ("Ixx_m4", p.Ixx_m4), ("Iyy_m4", p.Iyy_m4)):
        assert abs(value / prof.published[key] - 1) < 5e-3, key
    assert abs(mass_per_metre(p, STEEL_RHO) - prof.published["mass_kg_per_m"]) <= 0.005


@pytest.mark.parametrize("name", RAIL_PROFILES)
def test_symmetry(name: str) -> None:
    p = section_properties(rail_profile(name).segments)
    assert abs(p.centroid_y_m) < 1e-15
    assert abs(p.Iyz_m4) < 1e-12 * p.Ixx_m4


@pytest.mark.parametrize("name", RAIL_PROFILES)
def test_head_running_surface(name: str) -> None:
    prof = rail_profile(name)
    run = prof.head_running_surface()
    assert isinstance(run[0], Line) and isinstance(run[-1], Line)
    assert all(isinstance(s, Arc) for s in run[1:-1])
    assert len(run) == (7 if name == "60E1" else 9)
    for a, b in itertools.pairwise(run):
        assert a.end == b.start
    assert all(s.end[0] > s.start[0] for s in run)  # from -y to +y
    # it ends where the R3 fillets begin
    r3 = arcs(name, 3)
    assert run[-1].end == r3[0].start and run[0].start == r3[1].end
    assert np.allclose(mm(run[-1].end)[0], -mm(run[0].start)[0], rtol=0, atol=1e-12)


def test_outline() -> None:
    prof = rail_profile("60E2")
    for h in (2e-3, 3e-4):
        pts = prof.outline(h)
        chords = np.hypot(*np.diff(np.vstack([pts, pts[:1]]), axis=0).T)
        assert chords.max() <= h * (1 + 1e-12)
        assert not np.allclose(pts[0], pts[-1])
        joints = np.array([s.start for s in prof.segments])
        assert np.all(
            np.min(np.hypot(*(pts[None] - joints[:, None]).transpose(2, 0, 1)), axis=1) == 0.0
        )  # tangent points exactly
        area = 0.5 * np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
        assert area > 0
    with pytest.raises(InputError, match="max_chord"):
        prof.outline(0.0)


def test_60e1_head_against_manchester_benchmark_points() -> None:
    """Independent points: the UIC60 (60E1) head of the Manchester benchmark v3, canted 1:40.

    The benchmark is a digitised profile (its own fit to the analytic 60E1 has rms 0.014 mm) with
    its origin at its highest point; after canting our profile and fitting the two translations,
    its points above the R3 fillet lie within 0.05 mm (rms below 0.02 mm) of our outline.
    (Below, the benchmark turns down at the sharp corner of flank and underside, without R3.)
    """
    rows = [
        ln
        for ln in (DATA / "uic60_1in40_mbench_v3_contact.csv").read_text().splitlines()
        if ln and ln[0] != "#"
    ]
    ref = np.loadtxt(rows[1:], delimiter=",") * MM  # (n, 2) y, z down [m]; rows[0] is the header
    prof = rail_profile("60E1")
    a = -math.atan(1 / 40)  # the head leans towards the gauge side (-y)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    canted = prof.outline(1e-7) @ rot.T
    top = canted[np.argmin(canted[:, 1])]
    upper = ref[ref[:, 1] < 34 * MM]

    def residual(shift: np.ndarray) -> np.ndarray:
        return distance_to_segments((upper + top + shift) @ rot, prof.segments)

    fit = least_squares(residual, np.zeros(2), x_scale=1e-5)
    d = residual(fit.x)
    assert np.hypot(*fit.x) < 0.05 * MM
    assert np.sqrt(np.mean(d**2)) < 0.02 * MM
    assert d.max() < 0.05 * MM


@pytest.mark.parametrize("name", ["60E1", "60E2"])
def test_side_surface_follows_the_drawing(name: str) -> None:
    """The outer surface at a depth: the head width 72 mm at the gauge line (14.3 mm), the 1:20 flank
    widening downwards, the 16.5 mm web in its straight part (61.7-91.4 mm above the 172 mm foot),
    the 150 mm foot; symmetric about the centre line."""
    r = rail_profile(name)
    assert r.side_surface_y(0.0143) == pytest.approx(-0.036, abs=1e-7)
    assert r.side_surface_y(0.0143 + 0.010) == pytest.approx(-0.036 - 0.010 / 20.0, abs=1e-7)
    for depth in (0.085, 0.089, 0.105):
        assert r.side_surface_y(depth) == pytest.approx(-0.00825, abs=1e-7)
        assert r.side_surface_y(depth, side=1) == pytest.approx(0.00825, abs=1e-7)
    assert r.side_surface_y(0.166) == pytest.approx(-0.075, abs=1e-7)  # the vertical foot edge
    with pytest.raises(InputError, match="outside the"):
        r.side_surface_y(0.2)
    with pytest.raises(InputError, match="side"):
        r.side_surface_y(0.05, side=0)
