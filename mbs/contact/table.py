"""Precomputed wheel-rail contact tables and their smooth interpolation.

One table describes one wheel profile on one rail head. Its coordinates are the pose of the
wheel profile frame in the rail profile frame (docs/contact.md): lateral position ``u`` [m] and
relative roll ``rho`` [rad]; the vertical position ``w`` enters exactly through the vertical
gap, penetration = w - G(u, rho). A wheelset lateral displacement y, a rail-head shift and a
rail-head roll about any centre are all rigid motions of the pair, so for a given side they map
onto (u, w, rho) exactly (:func:`relative_pose`); a table over (u, rho) therefore covers every
combination of wheelset position, rail shift and rail roll. (Yaw is not a table coordinate: its
effect on the profile silhouette is second order; it enters through the creepages.)

For each node and each candidate zone (tread, flange; :mod:`mbs.contact.gap`) the table stores
the fields of :data:`FIELDS`. Interpolation is bicubic Hermite with monotone (PCHIP) slopes in
each direction: C1-continuous and without overshoot where a contact point jumps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cadfem.errors import InputError
from mbs.contact.gap import (
    FLANGE,
    TREAD,
    at_index,
    split_index,
    vertical_gap,
    zone_minima,
)
from mbs.contact.profile import Profile
from mbs.contact.setup import NO_MOTION, RailMotion, WheelsetOnTrack, rot
from mbs.contact.wheels import WheelProfile
from mbs.jit import njit

FIELDS = ("gap", "weight", "e", "z_rail", "s_wheel", "radius", "gamma", "wheel_curvature",
          "rail_curvature", "rolling_curvature")
"""Table fields: vertical gap G at w = 0 [m]; weight (1 genuine candidate, 0 border copy) [-];
contact position on the rail e and its depth z_rail [m] (rail frame); wheel coordinate s [m];
rolling radius [m]; contact angle in the rail frame [rad]; lateral curvatures of wheel and rail
(convex +) and the rolling-direction curvature of the wheel [1/m]."""
F = {name: i for i, name in enumerate(FIELDS)}
NO_CONTACT_GAP = 1.0
"""Gap stored for an empty zone (a wheel without flange) [m]."""


def _pair_candidates(wheel: WheelProfile, rail: Profile, radius0: float, u: np.ndarray,
                     rho: float) -> np.ndarray:
    """(2, n_fields, len(u)) candidate fields for wheel poses (u, rho) in the rail frame."""
    w = wheel.profile
    q = rot(rho) @ np.vstack([w.y, w.z])
    wy = q[0][None, :] + np.asarray(u, dtype=float)[:, None]
    wz = np.broadcast_to(q[1], wy.shape)
    g = vertical_gap(wy, wz, rail.y, rail.z)
    cand = zone_minima(g, split_index(w.y, wheel.flange_split))
    out = np.empty((2, len(FIELDS), len(u)))
    for zone in (TREAD, FLANGE):
        f = cand.index[zone]
        s_c = at_index(w.y, f)
        zw, slope_w, curv_w = w.evaluate(s_c)
        yc = at_index(wy, f)
        zr, slope_r, curv_r = rail.evaluate(yc)
        radius = radius0 + zw
        gap = np.where(np.isfinite(cand.gap[zone]), cand.gap[zone], NO_CONTACT_GAP)
        vals = (gap, cand.genuine[zone].astype(float), yc, zr, s_c, radius, -np.arctan(slope_r),
                -curv_w, curv_r, 1.0 / (radius * np.sqrt(1.0 + slope_w**2)))
        for k, v in enumerate(vals):
            out[zone, k] = v
    empty = ~np.isfinite(cand.gap)
    for zone, other in ((TREAD, FLANGE), (FLANGE, TREAD)):
        if np.any(empty[zone]):
            keep = out[zone, F["gap"]].copy()
            out[zone][:, empty[zone]] = out[other][:, empty[zone]]
            out[zone, F["gap"]] = np.where(empty[zone], NO_CONTACT_GAP, keep)
            out[zone, F["weight"]] = np.where(empty[zone], 0.0, out[zone, F["weight"]])
    return out


def pair_contact(wheel: WheelProfile, rail: Profile, radius0: float, u: float,
                 rho: float) -> dict[str, np.ndarray]:
    """Direct (untabulated) candidates for one pose: {field: (2,) array, zone 0 tread, 1 flange}."""
    vals = _pair_candidates(wheel, rail, radius0, np.array([float(u)]), float(rho))
    return {name: vals[:, k, 0] for k, name in enumerate(FIELDS)}


def _pchip_slopes(x: np.ndarray, v: np.ndarray, axis: int) -> np.ndarray:
    """Monotone (Fritsch-Carlson, as scipy's PCHIP) derivative estimates along ``axis``."""
    from scipy.interpolate import PchipInterpolator

    return PchipInterpolator(x, v, axis=axis).derivative()(x)


@dataclass(frozen=True, eq=False)
class ContactTable:
    """Contact table of one wheel profile on one rail head.

    u : (nu,) lateral position of the wheel profile origin in the rail frame [m], increasing
    rho : (nr,) roll of the wheel frame relative to the rail frame [rad], increasing
    values : (2, n_fields, nu, nr) fields of :data:`FIELDS` per zone (0 tread, 1 flange)
    d_u, d_rho, d_urho : slopes of ``values`` along u, rho and the cross derivative
    nominal_radius : r0 [m]; wheel, rail : profile names
    """

    u: np.ndarray
    rho: np.ndarray
    values: np.ndarray
    d_u: np.ndarray
    d_rho: np.ndarray
    d_urho: np.ndarray
    nominal_radius: float
    wheel: str
    rail: str

    def lookup(self, u: np.ndarray | float, rho: np.ndarray | float) -> dict[str, np.ndarray]:
        """Interpolated fields at poses (u, rho) (broadcast, shape S): {field: (2, *S)}."""
        uu, rr = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(rho, dtype=float))
        flat_u, flat_r = np.ascontiguousarray(uu.ravel()), np.ascontiguousarray(rr.ravel())
        out = np.empty((flat_u.size, 2, len(FIELDS)))
        _lookup_many(self.u, self.rho, self.values, self.d_u, self.d_rho, self.d_urho,
                     flat_u, flat_r, out)
        return {name: np.moveaxis(out[:, :, k], 0, -1).reshape((2,) + uu.shape)
                for k, name in enumerate(FIELDS)}


def build_contact_table(wheel: WheelProfile, rail: Profile, nominal_radius: float,
                        u_range: tuple[float, float], rho_range: tuple[float, float] = (-0.03, 0.03),
                        n_u: int = 301, n_rho: int = 25) -> ContactTable:
    """Tabulate the candidates of ``wheel`` on ``rail`` over u in ``u_range`` [m] and rho in
    ``rho_range`` [rad] on a regular n_u x n_rho grid."""
    if not (u_range[1] > u_range[0] and rho_range[1] > rho_range[0] and n_u >= 4 and n_rho >= 4):
        raise InputError(f"contact table: need increasing ranges and >= 4 nodes each, got "
                         f"u {u_range}, rho {rho_range}, n_u {n_u}, n_rho {n_rho}")
    u = np.linspace(u_range[0], u_range[1], n_u)
    rho = np.linspace(rho_range[0], rho_range[1], n_rho)
    values = np.empty((2, len(FIELDS), n_u, n_rho))
    for j, r in enumerate(rho):
        values[:, :, :, j] = _pair_candidates(wheel, rail, nominal_radius, u, float(r))
    d_u = _pchip_slopes(u, values, axis=2)
    d_rho = _pchip_slopes(rho, values, axis=3)
    d_urho = _pchip_slopes(rho, d_u, axis=3)
    arrays = [np.ascontiguousarray(a) for a in (values, d_u, d_rho, d_urho)]
    return ContactTable(u, rho, *arrays, nominal_radius=nominal_radius, wheel=wheel.name,
                        rail=rail.name)


def table_for_setup(setup: WheelsetOnTrack, half_width: float = 0.015,
                    rho_max: float = 0.03, n_u: int = 301, n_rho: int = 25) -> ContactTable:
    """Table centred on the pose of the centred wheelset of ``setup`` (+-``half_width`` [m])."""
    u0 = relative_pose(setup, 0.0, -setup.nominal_radius, 0.0, 1)[0]
    return build_contact_table(setup.wheel, setup.rail, setup.nominal_radius,
                               (u0 - half_width, u0 + half_width), (-rho_max, rho_max), n_u, n_rho)


def relative_pose(setup: WheelsetOnTrack, y: float, z: float, roll: float, side: int,
                  motion: RailMotion = NO_MOTION) -> tuple[float, float, float, float]:
    """(u, w, rho, theta): pose of the wheel profile frame in the rail profile frame and the
    rail-frame angle theta in the side frame, for a wheelset at lateral y, axle height z [m],
    roll [rad] (track frame), on side +1 (right) / -1 (left) with rail-head ``motion``."""
    ow, phi = setup.wheel_pose(y, z, roll, side)
    orr, theta = setup.rail_pose(motion)
    d = rot(-theta) @ (ow - orr)
    return float(d[0]), float(d[1]), phi - theta, theta


# ---------------------------------------------------------------------------- interpolation
@njit
def _locate(grid: np.ndarray, x: float) -> tuple[int, float, float]:
    n = grid.shape[0]
    h = (grid[n - 1] - grid[0]) / (n - 1)
    t = (x - grid[0]) / h
    t = max(t, 0.0)
    if t > n - 1:
        t = n - 1.0
    i = int(t)
    i = min(i, n - 2)
    return i, t - i, h


@njit
def lookup_jit(u_grid: np.ndarray, r_grid: np.ndarray, vals: np.ndarray, du: np.ndarray,
               dr: np.ndarray, dur: np.ndarray, u: float, rho: float, out: np.ndarray) -> None:
    """Bicubic Hermite interpolation of every (zone, field) at (u, rho) into ``out`` (2, nf);
    poses outside the grid are clamped to its edge."""
    i, s, hu = _locate(u_grid, u)
    j, t, hr = _locate(r_grid, rho)
    s2, s3, t2, t3 = s * s, s * s * s, t * t, t * t * t
    hs = (2 * s3 - 3 * s2 + 1, -2 * s3 + 3 * s2)
    gs = ((s3 - 2 * s2 + s) * hu, (s3 - s2) * hu)
    ht = (2 * t3 - 3 * t2 + 1, -2 * t3 + 3 * t2)
    gt = ((t3 - 2 * t2 + t) * hr, (t3 - t2) * hr)
    nz, nf = vals.shape[0], vals.shape[1]
    for z in range(nz):
        for f in range(nf):
            acc = 0.0
            for a in range(2):
                for b in range(2):
                    acc += (hs[a] * ht[b] * vals[z, f, i + a, j + b]
                            + gs[a] * ht[b] * du[z, f, i + a, j + b]
                            + hs[a] * gt[b] * dr[z, f, i + a, j + b]
                            + gs[a] * gt[b] * dur[z, f, i + a, j + b])
            out[z, f] = acc


@njit
def _lookup_many(u_grid: np.ndarray, r_grid: np.ndarray, vals: np.ndarray, du: np.ndarray,
                 dr: np.ndarray, dur: np.ndarray, u: np.ndarray, rho: np.ndarray,
                 out: np.ndarray) -> None:
    for k in range(u.shape[0]):
        lookup_jit(u_grid, r_grid, vals, du, dr, dur, u[k], rho[k], out[k])


def check_in_range(table: ContactTable, u: np.ndarray, rho: np.ndarray) -> None:
    """Raise InputError if any pose lies outside the table (lookups would be clamped)."""
    u = np.asarray(u)
    rho = np.asarray(rho)
    if np.any((u < table.u[0]) | (u > table.u[-1])):
        bad = float(u[(u < table.u[0]) | (u > table.u[-1])].ravel()[0])
        raise InputError(f"contact table {table.wheel}/{table.rail}: u = {bad * 1e3:.3f} mm outside "
                         f"{table.u[0] * 1e3:.3f} .. {table.u[-1] * 1e3:.3f} mm")
    if np.any((rho < table.rho[0]) | (rho > table.rho[-1])):
        bad = float(rho[(rho < table.rho[0]) | (rho > table.rho[-1])].ravel()[0])
        raise InputError(f"contact table {table.wheel}/{table.rail}: roll {math.degrees(bad):.3f} deg "
                         f"outside {math.degrees(table.rho[0]):.3f} .. {math.degrees(table.rho[-1]):.3f} deg")
