"""Rail pads Zw 687, Zw 700 and Zw 1000: vertical force-deflection tables and the stiffness they give.

Source and construction. The study (section 3.1) measured the static characteristics of the
three pads according to DBS 918 235:2017 (Figures 5-7, not transcribable) and reports only
their linear secant stiffness (Table 1: Zw 687 571, Zw 700 69, Zw 1000 36 kN/mm). The tables
here are therefore *constructed*, not measured:

- a progressive law ``F = C d^n`` (the deflection d grows slower than the load, as for the
  studded elastomer pads; n = 1 would be linear), with an assumed exponent ``n`` per pad,
- ``C`` fixed so that the secant stiffness between the DBS 918 235 load points
  ``F1 = 18 kN`` and ``F2 = 68 kN`` equals Table 1 exactly:
  ``(F2 - F1) / (d(F2) - d(F1)) = k_sec`` gives ``C^(1/n) = k_sec (F2^(1/n) - F1^(1/n)) / (F2 - F1)``,
- tabulated at ``TABLE_POINTS`` loads from 0 to ``F_MAX`` plus F1 and F2 (the table is what the functions
  below use; a measured table can replace it without changing them).

Rotational stiffness (rail foot rolling about the rail axis on the pad): Winkler pad, the
local pressure follows the uniform-compression law ``p(d) = F(d) / A`` at each point of the
footprint (width ``b`` across the foot, length ``l`` along the rail). Under a vertical
preload ``P`` (the clamps) and a rotation ``theta`` the deflection is ``d0 + theta y``
(``-b/2 <= y <= b/2``, no tension: p = 0 where the deflection is negative), ``d0`` such that
``l int p dy = P``, and the moment is ``M = l int p y dy``. For small theta this gives
``k_theta = k_t(P) b^2 / 12`` with k_t the tangent stiffness at P; the moment is bounded by
``P b / 2`` (lift-off of one edge).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType

import numpy as np
from scipy.optimize import brentq

from cadfem.errors import InputError

#: DBS 918 235 load points of the secant stiffness [N]
F1_N = 18.0e3
F2_N = 68.0e3
#: largest tabulated load [N] and number of table points
F_MAX_N = 100.0e3
TABLE_POINTS = 41
#: Gauss points across the pad width for the rotation integrals
N_GAUSS_WIDTH = 400


@dataclass(frozen=True)
class RailPad:
    """A rail pad: footprint and tabulated vertical characteristic.

    name : ``"Zw687"``, ``"Zw700"`` or ``"Zw1000"``
    length_m : footprint along the rail [m]; width_m : across the rail (rail-foot width) [m]
    thickness_m : pad thickness [m]
    deflection_m : (k,) increasing deflections [m], starting at 0
    force_N : (k,) increasing compressive forces [N], starting at 0
    secant_N_per_m : the Table 1 secant stiffness the table reproduces between F1 and F2 [N/m]
        (a measured curve's own secant)
    exponent : n of the constructing law F = C d^n (nan for a measured curve)
    source : where the numbers come from
    """

    name: str
    length_m: float
    width_m: float
    thickness_m: float
    deflection_m: np.ndarray
    force_N: np.ndarray
    secant_N_per_m: float
    exponent: float
    source: str

    def __post_init__(self) -> None:
        d = np.asarray(self.deflection_m, dtype=np.float64)
        f = np.asarray(self.force_N, dtype=np.float64)
        if d.shape != f.shape or d.ndim != 1 or d.size < 2:
            raise InputError(f"rail pad {self.name}: deflection and force tables must be equal 1-D arrays")
        if d[0] != 0.0 or f[0] != 0.0 or np.any(np.diff(d) <= 0.0) or np.any(np.diff(f) <= 0.0):
            raise InputError(f"rail pad {self.name}: the table must start at (0, 0) and increase strictly")
        d.setflags(write=False)
        f.setflags(write=False)
        object.__setattr__(self, "deflection_m", d)
        object.__setattr__(self, "force_N", f)

    @property
    def area_m2(self) -> float:
        return self.length_m * self.width_m

    def force(self, deflection: np.ndarray | float) -> np.ndarray:
        """Compressive force [N] at a deflection [m] (table interpolation; 0 for d <= 0;
        extrapolated with the last tangent beyond the table)."""
        d = np.asarray(deflection, dtype=np.float64)
        f = np.interp(d, self.deflection_m, self.force_N, left=0.0)
        slope = (self.force_N[-1] - self.force_N[-2]) / (self.deflection_m[-1] - self.deflection_m[-2])
        return np.where(d > self.deflection_m[-1], self.force_N[-1] + slope * (d - self.deflection_m[-1]), f)

    def deflection(self, force: np.ndarray | float) -> np.ndarray:
        """Deflection [m] under a compressive force [N] (inverse table interpolation)."""
        F = np.asarray(force, dtype=np.float64)
        if np.any(F < 0.0) or np.any(F > self.force_N[-1]):
            raise InputError(f"rail pad {self.name}: force must lie in 0..{self.force_N[-1]:.0f} N, got {force!r}")
        return np.interp(F, self.force_N, self.deflection_m)

    def secant_stiffness(self, F_lo: float = F1_N, F_hi: float = F2_N) -> float:
        """(F_hi - F_lo) / (d(F_hi) - d(F_lo)) [N/m] (Table 1 uses 18 and 68 kN)."""
        if not 0.0 <= F_lo < F_hi:
            raise InputError(f"secant stiffness needs 0 <= F_lo < F_hi, got {F_lo!r}, {F_hi!r}")
        return float((F_hi - F_lo) / (self.deflection(F_hi) - self.deflection(F_lo)))

    def tangent_stiffness(self, force: float) -> float:
        """dF/dd [N/m] at a compressive force [N]: central difference of the table over +-1 %
        of the force (at least 10 N)."""
        h = max(0.01 * float(force), 10.0)
        lo, hi = max(float(force) - h, 0.0), min(float(force) + h, float(self.force_N[-1]))
        return float((hi - lo) / (self.deflection(hi) - self.deflection(lo)))


def _power_law_table(secant: float, n: float) -> tuple[np.ndarray, np.ndarray]:
    """(deflection [m], force [N]) of F = C d^n with the Table 1 secant between F1 and F2."""
    c_root = secant * (F2_N ** (1.0 / n) - F1_N ** (1.0 / n)) / (F2_N - F1_N)  # C^(1/n)
    F = np.union1d(np.linspace(0.0, F_MAX_N, TABLE_POINTS), [F1_N, F2_N])  # F1, F2 exact table points
    d = (F / c_root**n) ** (1.0 / n)
    return d, F


_SOURCE = ("constructed: F = C d^n with C from the study's Table 1 secant stiffness (DBS 918 235:2017, "
           "18-68 kN); exponent n and footprint assumed (the measured curves, study Figures 5-7, are "
           "not transcribable)")

#: name -> (Table 1 secant [N/m], exponent n, thickness [m]); footprint 180 x 150 mm (assumed)
_PADS = MappingProxyType(
    {
        "Zw687": (571.0e6, 1.2, 0.006),
        "Zw700": (69.0e6, 1.5, 0.007),
        "Zw1000": (36.0e6, 1.5, 0.010),
    }
)
PAD_NAMES: tuple[str, ...] = tuple(_PADS)


#: the built-in pads' footprint [m] (assumed), also that of a measured curve by default
PAD_LENGTH_M, PAD_WIDTH_M = 0.180, 0.150
#: the columns of a measured pad curve (pad_from_csv)
CSV_COLUMNS = ("deflection_mm", "force_kN")


def pad_from_csv(path: str | Path, *, length_m: float = PAD_LENGTH_M, width_m: float = PAD_WIDTH_M,
                 thickness_m: float = 0.007) -> RailPad:
    """A rail pad from a measured static characteristic (e.g. DBS 918 235 / EN 13146-9): a CSV with
    the header columns ``deflection_mm`` and ``force_kN`` (any order, other columns ignored, ``#``
    comment lines allowed), the loading branch, deflection and force strictly increasing. A curve
    that does not start at (0, 0) gets that point added; it must reach F2 = 68 kN so that the
    DBS 918 235 secant (18-68 kN) is defined. The name is the file's stem; footprint as given.

    Bad files are refused naming the file, the row and the column."""
    import csv

    p = Path(path)
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise InputError(f"rail pad curve {p} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"rail pad curve {p}: cannot be read ({exc})") from None
    lines = [(i, ln) for i, ln in enumerate(text.splitlines(), start=1) if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"rail pad curve {p}: empty (give the header {','.join(CSV_COLUMNS)} and the points)")
    header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
    missing = [c for c in CSV_COLUMNS if c not in header]
    if missing:
        raise InputError(f"{p}: line {lines[0][0]}: the header lacks {', '.join(missing)} (columns found: "
                         f"{', '.join(header)}; give {','.join(CSV_COLUMNS)}: deflection in mm, force in kN)")
    cols = [header.index(c) for c in CSV_COLUMNS]
    data = []
    for lineno, ln in lines[1:]:
        row = next(csv.reader([ln]))
        vals = []
        for c, name in zip(cols, CSV_COLUMNS):
            cell = row[c].strip() if c < len(row) else ""
            try:
                v = float(cell)
            except ValueError:
                raise InputError(f"{p}: line {lineno}: {name} = {cell!r} is not a number") from None
            if not math.isfinite(v) or v < 0.0:
                raise InputError(f"{p}: line {lineno}: {name} = {cell!r} must be finite and >= 0")
            vals.append(v)
        data.append(vals)
    arr = np.array(data, dtype=np.float64).reshape(-1, 2)
    d, F = arr[:, 0] * 1e-3, arr[:, 1] * 1e3
    if d.size and (d[0] > 0.0 and F[0] > 0.0):
        d, F = np.concatenate([[0.0], d]), np.concatenate([[0.0], F])
    if d.size < 3:
        raise InputError(f"{p}: give at least two points of the curve besides (0, 0)")
    bad = np.flatnonzero((np.diff(d) <= 0.0) | (np.diff(F) <= 0.0))
    if bad.size:
        k = int(bad[0]) + 1
        raise InputError(f"{p}: the point {d[k] * 1e3:g} mm / {F[k] / 1e3:g} kN does not increase on the one "
                         f"before it ({d[k - 1] * 1e3:g} mm / {F[k - 1] / 1e3:g} kN): give the loading branch, "
                         "deflection and force strictly increasing from (0, 0)")
    if F[-1] < F2_N:
        raise InputError(f"{p}: the curve ends at {F[-1] / 1e3:g} kN; it must reach {F2_N / 1e3:g} kN (the DBS 918 235 "
                         f"secant between {F1_N / 1e3:g} and {F2_N / 1e3:g} kN)")
    for what, v in (("length_m", length_m), ("width_m", width_m), ("thickness_m", thickness_m)):
        if not (math.isfinite(v) and 0.0 < v < 1.0):
            raise InputError(f"rail pad curve {p}: {what} = {v!r} must lie in 0..1 m")
    secant = (F2_N - F1_N) / float(np.interp(F2_N, F, d) - np.interp(F1_N, F, d))
    return RailPad(p.stem, float(length_m), float(width_m), float(thickness_m), d, F, secant, math.nan,
                   f"measured: {p.name} (footprint {length_m * 1e3:g} x {width_m * 1e3:g} mm)")


def rail_pad(name: str) -> RailPad:
    """The rail pad ``name`` (``Zw687``, ``Zw700``, ``Zw1000``; spaces and case are ignored)."""
    key = name.replace(" ", "").replace("_", "")
    match = [k for k in _PADS if k.lower() == key.lower()]
    if not match:
        raise InputError(f"unknown rail pad {name!r}; valid pads: {', '.join(PAD_NAMES)}")
    secant, n, t = _PADS[match[0]]
    d, F = _power_law_table(secant, n)
    return RailPad(match[0], PAD_LENGTH_M, PAD_WIDTH_M, t, d, F, secant, n, _SOURCE)


def pad_by_name(name: str) -> RailPad:
    """The rail pad ``name``: a built-in (zw687, zw700, zw1000; spaces, underscores and case are
    ignored) or a measured curve ``FILE.csv`` (:func:`pad_from_csv`; a relative path from the
    working folder)."""
    if str(name).lower().endswith(".csv"):
        return pad_from_csv(Path(name))
    try:
        return rail_pad(str(name))
    except InputError:
        raise InputError(f"unknown rail pad {name!r}; valid pads: {', '.join(p.lower() for p in PAD_NAMES)}, "
                         "or a measured curve FILE.csv (columns deflection_mm, force_kN)") from None


@lru_cache(maxsize=1)
def _width_rule() -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(N_GAUSS_WIDTH)
    return 0.5 * x, 0.5 * w  # on [-1/2, 1/2] (times b)


def foot_force_moment(pad: RailPad, d0: float, theta: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Vertical force [N] and moment about the pad axis [N m] for a mean deflection d0 [m] and
    rotations theta [rad] (no tension: lifted parts carry nothing)."""
    s, w = _width_rule()
    b, l, A = pad.width_m, pad.length_m, pad.area_m2
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    y = s * b  # (q,)
    p = pad.force(d0 + th[:, None] * y[None, :]) / A  # (m, q) pressure [Pa]
    F = l * b * (p @ w)
    M = l * b * ((p * y) @ w)
    return F, M


def rotation_curve(pad: RailPad, preload_N: float, theta: np.ndarray) -> np.ndarray:
    """(m,) moment [N m] resisting a rail-foot rotation theta [rad] at constant preload [N].

    For each theta the mean deflection is solved so that the vertical force stays ``preload_N``.
    """
    P = float(preload_N)
    if not 0.0 < P < pad.force_N[-1]:
        raise InputError(f"preload must lie in 0..{pad.force_N[-1]:.0f} N (exclusive), got {preload_N!r}")
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    out = np.empty(th.size)
    dmax = float(pad.deflection(P)) * 2.0 + abs(th).max() * pad.width_m
    for i, t in enumerate(th):  # one scalar root per rotation
        d0 = brentq(lambda d, t=t: foot_force_moment(pad, d, t)[0][0] - P, -abs(t) * pad.width_m, dmax,
                    xtol=1e-15)
        out[i] = foot_force_moment(pad, d0, t)[1][0]
    return out


def rotational_stiffness(pad: RailPad, preload_N: float) -> float:
    """Small-rotation stiffness of the rail foot on the pad, k_theta = k_t(P) b^2 / 12 [N m/rad]."""
    return pad.tangent_stiffness(preload_N) * pad.width_m**2 / 12.0


def pad_summary(pad: RailPad, preload_N: float) -> dict[str, float | str]:
    """JSON-ready figures of a pad at a preload [N]: secant, tangent and rotational stiffness."""
    return {
        "pad": pad.name,
        "secant_18_68kN_N_per_m": pad.secant_stiffness(),
        "table1_secant_N_per_m": pad.secant_N_per_m,
        "preload_N": float(preload_N),
        "deflection_at_preload_m": float(pad.deflection(preload_N)),
        "tangent_at_preload_N_per_m": pad.tangent_stiffness(preload_N),
        "rotational_stiffness_N_m_per_rad": rotational_stiffness(pad, preload_N),
        "source": pad.source,
    }

