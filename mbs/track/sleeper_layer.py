"""The sleepers under a co-running wheelset: both rails' lateral support through their fastenings,
the sleepers and the ballast, lumped into three springs per wheelset.

Both rails (lateral EI each) lie on fastenings of lateral stiffness k_f [N/m] per rail seat every
a [m], on sleepers that are rigid across the track, each on its ballast of lateral stiffness
k_s [N/m] (the whole sleeper, both rail seats on it). One wheelset's lateral wheel forces
(Y_R, Y_L) split into two parts, each a beam on an elastic (Winkler) foundation
(:func:`mbs.track.lateral_stiffness.winkler_point_stiffness`):

- antisymmetric (the rails pushed apart, the gauge): the sleepers stand still; each rail is on
  its fastenings alone, point stiffness k_A = 2 (k_f / a) / beta_A;
- symmetric (both rails alike: the wheelset's net lateral force): each rail seat's fastening
  acts in series with half its sleeper's ballast, k_e = k_f (k_s / 2) / (k_f + k_s / 2), point
  stiffness k_S = 2 (k_e / a) / beta_S; the seat force k_e w passes through the ballast, so the
  sleeper under the wheel moves rho = k_e / (k_s / 2) = k_f / (k_f + k_s / 2) of the rail head.

The lumped model (:class:`LumpedSleepers`): each rail head on a spring k_g to the ground and k_c
to one sleeper coordinate under the wheelset (shared by its two heads), that on k_b to the ground.
Antisymmetric loads leave the sleeper still: k_g + k_c = k_A. Symmetric ones move it by
rho = 2 k_c / (2 k_c + k_b) of the heads, whose stiffness is then k_g + k_c (1 - rho) = k_S. So

    k_c = (k_A - k_S) / rho,   k_g = k_A - k_c,   k_b = 2 k_c (1 - rho) / rho,

and the lumped statics give both rail heads' and the sleeper's displacement under the wheelset
exactly (within the Winkler smearing), for any pair of wheel forces. k_g >= 0 always:
k_S / k_A = (k_e / k_f)^(3/4) = (1 - rho)^(3/4) >= 1 - rho.

Masses: the sleepers that move with the sleeper coordinate are m_sl int (w / w0)^2 dx / a =
3 m_sl / (2 beta_S a) (the symmetric deflection's shape, as the rail's own co-running mass of
:func:`mbs.track.lateral_stiffness.comoving_mass`). Left out: the ballast's moving mass, the
sleepers' yaw and bending, the ballast's non-linear resistance beyond its elastic range (study
Figures 59-62), and the overlap of neighbouring wheelsets' deflections (at 2.5-3 m wheelbase and
beta_S near 1.5 1/m each sees under a few per cent of the other's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cadfem.errors import InputError
from mbs.track.lateral_stiffness import winkler_point_stiffness


@dataclass(frozen=True)
class LumpedSleepers:
    """The three springs of the lumped sleeper layer (module docstring), all [N/m]:
    ``head_to_ground`` k_g and ``head_to_sleeper`` k_c of each rail head,
    ``sleeper_to_ground`` k_b of the sleeper coordinate; and the exact figures they reproduce:
    ``antisymmetric`` k_A and ``symmetric`` k_S point stiffness of a head, the sleeper's share
    ``rho`` of a symmetric head displacement, the wave numbers ``beta_antisymmetric``,
    ``beta_symmetric`` [1/m]."""

    head_to_ground: float
    head_to_sleeper: float
    sleeper_to_ground: float
    antisymmetric: float
    symmetric: float
    rho: float
    beta_antisymmetric: float
    beta_symmetric: float

    def sleeper_mass(self, sleeper_mass: float, spacing: float) -> float:
        """The mass [kg] of the sleepers that move with the sleeper coordinate, 3 m_sl / (2 beta_S
        a), for sleepers of ``sleeper_mass`` [kg] every ``spacing`` [m]."""
        for name, v in (("sleeper mass", sleeper_mass), ("sleeper spacing", spacing)):
            if not (math.isfinite(v) and v > 0.0):
                raise InputError(f"{name} must be positive, got {v!r}")
        return 1.5 * sleeper_mass / (self.beta_symmetric * spacing)


def lumped_sleepers(seat_stiffness: float, sleeper_stiffness: float, spacing: float,
                    EI: float) -> LumpedSleepers:
    """The lumped sleeper layer for fastenings of lateral ``seat_stiffness`` k_f [N/m] per rail
    seat on sleepers of lateral ballast ``sleeper_stiffness`` k_s [N/m] (whole sleeper) every
    ``spacing`` a [m], under rails of lateral ``EI`` [N m^2] (module docstring)."""
    if not (math.isfinite(sleeper_stiffness) and sleeper_stiffness > 0.0):
        raise InputError(f"sleeper lateral stiffness must be positive, got {sleeper_stiffness!r} N/m")
    k_a, beta_a = winkler_point_stiffness(seat_stiffness, spacing, EI)
    half = 0.5 * sleeper_stiffness
    k_e = seat_stiffness * half / (seat_stiffness + half)
    k_s, beta_s = winkler_point_stiffness(k_e, spacing, EI)
    rho = seat_stiffness / (seat_stiffness + half)
    k_c = (k_a - k_s) / rho
    return LumpedSleepers(head_to_ground=k_a - k_c, head_to_sleeper=k_c,
                          sleeper_to_ground=2.0 * k_c * (1.0 - rho) / rho, antisymmetric=k_a,
                          symmetric=k_s, rho=rho, beta_antisymmetric=beta_a, beta_symmetric=beta_s)
