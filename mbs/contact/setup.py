"""A wheelset on a straight track: profiles, gauge, rail inclination, rail-head motion.

Everything is computed per side in a *side frame* (docs/contact.md): x forward, y_s lateral
from the track centre line positive outward (towards the field side of that rail), z down.
For the right side y_s = y, for the left side y_s = -y (a mirror image, so both sides use the
same code). Poses are 2D rigid transforms in the (y_s, z) plane; ``R(a)`` rotates
(y, z) -> (y cos a - z sin a, y sin a + z cos a), a positive angle turning +y towards +z.

- The rail profile frame (origin top of head on the centre line, y + field side) sits in the
  side frame rotated by ``-atan(1/N)`` for an inclination 1:N (head leaning towards the track
  centre), placed so that the top of the inclined head is at z = 0 and its gauge point
  (``gauge_depth`` below the top, gauge side) at y_s = gauge / 2.
- A :class:`RailMotion` (rail-head shift and roll from the flexible track) moves that rail:
  roll ``roll`` about ``centre`` (rail profile frame) then shift ``shift`` along +y_s.
- The wheel profile frame (origin on the tape circle, s + field side, z = radius increase)
  sits at ``R(phi_s) (e_w, r0)`` from the axle centre, e_w = flange-back spacing / 2 + 70 mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cadfem.errors import InputError
from mbs.contact.profile import Profile
from mbs.contact.wheels import WheelProfile

GAUGE_DEPTH = 0.014
"""Depth of the gauge measuring point below the top of the rail head [m]."""

RAIL_FOOT_CENTRE = (0.0, 0.172)
"""Default roll centre of a rail head: centre of the 60E1 / 60E2 foot in the profile frame [m]."""


def rot(a: float) -> np.ndarray:
    """(2, 2) rotation matrix R(a) of the (y, z) plane."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class RailMotion:
    """Rail-head motion of one rail produced by the flexible track.

    shift : lateral shift [m], positive towards the field side (outward)
    roll : roll angle [rad] about ``centre``, positive turning the head towards the field side
    centre : roll centre (y, z) in the rail profile frame [m] (default: centre of the foot)
    """

    shift: float = 0.0
    roll: float = 0.0
    centre: tuple[float, float] = RAIL_FOOT_CENTRE


NO_MOTION = RailMotion()

NOMINAL_RADIUS = 0.46
"""The wheel's default nominal rolling radius at the tape circle [m] (the study's r0, 6.2)."""


def inclination_angle(n: float) -> float:
    """Tilt angle [rad] of a rail inclination 1:n (``n = 0`` means an upright rail)."""
    if not math.isfinite(n) or n < 0.0:
        raise InputError(f"--inclination: rail inclination 1:N needs N >= 0 (0 = upright), got {n!r}")
    if 0.0 < n < 1.0:
        raise InputError(f"--inclination: 1:{n:g} is steeper than 45 deg; allowed N = 0 or N >= 1")
    return 0.0 if n == 0.0 else math.atan(1.0 / n)


@dataclass(frozen=True, eq=False)
class WheelsetOnTrack:
    """A wheelset with one wheel profile on two identical rails.

    wheel : wheel profile (both wheels, mirrored for the left side)
    rail : rail head in its profile frame
    gauge : track gauge between the gauge points [m]
    inclination : N of a rail inclination 1:N (0 = upright)
    flange_back_spacing : distance between the backs of the flanges [m]
    nominal_radius : rolling radius r0 at the tape circle [m]
    rail_centre : if given, the lateral position y_s of the rail centre line [m] instead of
        placing the rails by ``gauge`` (for rails without a gauge face: cylindrical heads)
    gauge_depth : depth of the gauge point below the top of the head [m]
    """

    wheel: WheelProfile
    rail: Profile
    gauge: float = 1.435
    inclination: float = 40.0
    flange_back_spacing: float = 1.360
    nominal_radius: float = NOMINAL_RADIUS
    rail_centre: float | None = None
    gauge_depth: float = GAUGE_DEPTH
    _placement: tuple[float, float, float, float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for label, value, lo in (("--gauge-mm", self.gauge, 0.5), ("flange_back_spacing", self.flange_back_spacing, 0.5),
                                 ("nominal_radius", self.nominal_radius, 0.05)):
            if not (math.isfinite(value) and value > 0.0):
                raise InputError(f"{label}: must be a positive length, got {value!r} m")
            if value < lo:
                raise InputError(f"{label}: {value!r} m is implausibly small (expected > {lo} m)")
        if self.flange_back_spacing + 2 * self.wheel.tape_offset >= self.gauge + 0.2:
            raise InputError(f"flange_back_spacing {self.flange_back_spacing} m does not fit gauge {self.gauge} m")
        theta0 = -inclination_angle(self.inclination)
        top = self._top_point(theta0)
        if self.rail_centre is None:
            gp = self._gauge_point(theta0, top)
            ty = self.gauge / 2.0 - gp
        else:
            ty = float(self.rail_centre)
        object.__setattr__(self, "_placement", (ty, -top[1], theta0, top[0]))

    # ------------------------------------------------------------------ nominal rail placement
    def _rotated_rail(self, theta: float) -> tuple[np.ndarray, np.ndarray]:
        r = rot(theta)
        p = np.vstack([self.rail.y, self.rail.z])
        q = r @ p
        return q[0], q[1]

    def _top_point(self, theta: float) -> tuple[float, float]:
        """Highest point (y, z) of the rail rotated by ``theta`` (about the profile origin)."""
        target = -math.tan(theta)  # profile slope whose rotated slope is zero
        slope = self.rail.slope
        i = int(np.argmin(np.abs(slope - target)))
        lo, hi = max(i - 3, 0), min(i + 4, slope.size)
        s, y = slope[lo:hi], self.rail.y[lo:hi]
        if np.all(np.diff(s) > 0.0) and s[0] <= target <= s[-1]:
            yt = float(np.interp(target, s, y))
        else:
            yt = float(self.rail.y[i])
        zt = float(np.interp(yt, self.rail.y, self.rail.z))
        q = rot(theta) @ np.array([yt, zt])
        return float(q[0]), float(q[1])

    def _gauge_point(self, theta: float, top: tuple[float, float]) -> float:
        """Lateral coordinate of the gauge point of the rail rotated by ``theta``."""
        yr, zr = self._rotated_rail(theta)
        it = int(np.argmin(zr))
        branch_y, branch_z = yr[: it + 1], zr[: it + 1]
        target = top[1] + self.gauge_depth
        if branch_z.max() < target:
            raise InputError(f"rail {self.rail.name}: the gauge side does not reach "
                             f"{self.gauge_depth * 1e3:g} mm below the top (gauge point undefined)")
        # walk from the top down the gauge side to the first crossing of the gauge depth
        k = it - int(np.argmax(branch_z[::-1] >= target))
        z0, z1 = branch_z[k], branch_z[k + 1]
        t = (target - z0) / (z1 - z0)
        return float(branch_y[k] + t * (branch_y[k + 1] - branch_y[k]))

    # ------------------------------------------------------------------ poses in the side frame
    @property
    def half_tape_distance(self) -> float:
        """e_w: lateral distance of each tape circle from the wheelset centre [m]."""
        return self.flange_back_spacing / 2.0 + self.wheel.tape_offset

    def rail_pose(self, motion: RailMotion = NO_MOTION) -> tuple[np.ndarray, float]:
        """Origin (2,) [m] and angle [rad] of the rail profile frame in the side frame."""
        ty, tz, theta0, _ = self._placement
        c = np.asarray(motion.centre, dtype=float)
        origin = (np.array([ty + motion.shift, tz])
                  + rot(theta0) @ (c - rot(motion.roll) @ c))
        return origin, theta0 + motion.roll

    def rail_to_side(self, y: np.ndarray, z: np.ndarray,
                     motion: RailMotion = NO_MOTION) -> tuple[np.ndarray, np.ndarray]:
        """Rail profile-frame points -> side frame [m]."""
        origin, theta = self.rail_pose(motion)
        q = rot(theta) @ np.vstack([np.asarray(y, float).ravel(), np.asarray(z, float).ravel()])
        return q[0] + origin[0], q[1] + origin[1]

    def side_to_rail(self, y: np.ndarray, z: np.ndarray,
                     motion: RailMotion = NO_MOTION) -> tuple[np.ndarray, np.ndarray]:
        """Side-frame points -> rail profile frame [m]."""
        origin, theta = self.rail_pose(motion)
        q = rot(-theta) @ np.vstack([np.asarray(y, float).ravel() - origin[0],
                                     np.asarray(z, float).ravel() - origin[1]])
        return q[0], q[1]

    def visible_rail(self, motion: RailMotion = NO_MOTION) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rail samples in the side frame seen from above: (indices, y_s, z) with y_s strictly
        increasing (the inclined flanks are cut where they turn under the head)."""
        ys, zs = self.rail_to_side(self.rail.y, self.rail.z, motion)
        lo, hi = int(np.argmin(ys)), int(np.argmax(ys))
        if hi <= lo:
            raise InputError(f"rail {self.rail.name}: not single-valued seen from above after "
                             "inclination and roll")
        # keep the samples that advance in y (a flank turned vertical or under the head is cut)
        seg = ys[lo:hi + 1]
        keep = seg > np.concatenate([[-np.inf], np.maximum.accumulate(seg)[:-1]]) + 1e-12
        idx = lo + np.flatnonzero(keep)
        return idx, ys[idx], zs[idx]

    def gauge_point(self, motion: RailMotion = NO_MOTION) -> np.ndarray:
        """Side-frame position (2,) [m] of the material gauge point after ``motion``."""
        theta0 = self._placement[2]
        top = self._top_point(theta0)
        gy = self._gauge_point(theta0, top) if self.rail_centre is None else top[0]
        # back to the profile frame, then forward with the motion
        p = rot(-theta0) @ np.array([gy, top[1] + self.gauge_depth])
        y, z = self.rail_to_side(np.array([p[0]]), np.array([p[1]]), motion)
        return np.array([y[0], z[0]])

    def wheel_pose(self, y: float, z: float, roll: float, side: int) -> tuple[np.ndarray, float]:
        """Origin (2,) [m] and angle [rad] of the wheel profile frame in the side frame.

        y, z : lateral and vertical position of the axle centre in the track frame [m]
            (z = -r0 puts the tape circles on the rail-top level)
        roll : wheelset roll about +x [rad] (positive lowers the right wheel)
        side : +1 right, -1 left
        """
        phi = side * roll
        centre = np.array([side * y, z])
        return centre + rot(phi) @ np.array([self.half_tape_distance, self.nominal_radius]), phi


def motion_for_gauge_change(setup: WheelsetOnTrack, delta: float, by: str = "shift",
                            centre: tuple[float, float] = RAIL_FOOT_CENTRE) -> RailMotion:
    """The rail motion that moves the gauge point outward by ``delta`` [m] (effective gauge
    gauge + 2 delta): a pure shift (``by="shift"``) or a roll about ``centre`` (``by="roll"``)."""
    if by == "shift":
        return RailMotion(shift=delta, centre=centre)
    if by != "roll":
        raise InputError(f"gauge change by {by!r}; allowed: shift, roll")
    if delta == 0.0:
        return RailMotion(centre=centre)
    y0 = setup.gauge_point()[0]
    from scipy.optimize import brentq

    def f(beta: float) -> float:
        return setup.gauge_point(RailMotion(roll=beta, centre=centre))[0] - y0 - delta

    lever = max(centre[1] - setup.gauge_depth, 1e-3)
    guess = delta / lever
    lo, hi = sorted((guess * 0.5 - 1e-9, guess * 1.5 + 1e-9))
    beta = brentq(f, lo, hi, xtol=1e-14)
    return RailMotion(roll=beta, centre=centre)
