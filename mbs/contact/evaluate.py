"""Per-step wheel-rail contact evaluation: table lookup + Hertz + creep forces for many wheels.

One call evaluates n wheels (e.g. the 8 wheels of a four-axle vehicle) in a compiled loop. Each
wheel is described in its side frame (docs/contact.md; the left wheels mirrored):

- pose of the wheel profile frame in the rail profile frame: ``u`` [m], ``w`` [m], ``rho`` [rad]
  and the rail-frame angle ``theta`` [rad] in the side frame (:func:`mbs.contact.table.relative_pose`);
- kinematics: forward speed ``speed`` [m/s], axle spin ``omega`` [rad/s], lateral slip velocity
  ``vy`` [m/s] and yaw rate ``yaw_rate`` [rad/s] in the side frame, lateral arm ``arm`` [m] of the
  wheel profile origin from the wheelset centre (the contact arm is arm + s).

For each candidate (tread, flange) the kernel interpolates the table, takes the normal approach
``(w - G) cos(gamma)``, solves Hertz (elliptic integrals) for N, a, b, forms the creepages
(:func:`mbs.contact.creep.wheel_creepages`) and the creep forces of the chosen law, weighted by
the candidate weight of the table. Outputs (forces on the wheel):

- ``contacts`` (n, 2, len(CONTACT_OUT)): per candidate, columns of :data:`CONTACT_OUT`;
- ``totals`` (n, 4): Fx, Fy and Fz in the side frame [N] and the wear number [N].
"""

from __future__ import annotations

import math

import numpy as np

from cadfem.errors import InputError
from mbs.contact.creep import MODELS, ContactMaterial
from mbs.contact.fastsim import DEFAULT_NX, DEFAULT_NY, fastsim_jit
from mbs.contact.hertz import hertz_from_penetration
from mbs.contact.kalker import kalker_linear_jit
from mbs.contact.polach import polach_jit
from mbs.contact.table import FIELDS, ContactTable, F, lookup_jit
from mbs.jit import njit

CONTACT_OUT = ("N", "Fx", "Fy", "Mz", "gamma", "e", "s_wheel", "radius", "a", "b", "p0", "xi",
               "eta", "phi", "wear", "weight")
"""Per-candidate outputs: normal force [N]; creep forces Fx, Fy [N] and spin moment [N m] in the
contact frame; contact angle in the side frame [rad]; e, s [m]; rolling radius [m]; Hertz
semi-axes a, b [m] and peak pressure [Pa]; creepages xi, eta [-], phi [1/m]; wear number [N];
candidate weight [-]."""
C = {name: i for i, name in enumerate(CONTACT_OUT)}
MIN_CURVATURE_RATIO = 1e-3
"""Lateral relative curvature is kept >= this fraction of the rolling-direction one
(nearly conformal contacts are treated as very wide Hertz ellipses)."""


@njit
def evaluate_jit(u_grid: np.ndarray, r_grid: np.ndarray, vals: np.ndarray, du: np.ndarray,
                 dr: np.ndarray, dur: np.ndarray, u: np.ndarray, w: np.ndarray, rho: np.ndarray,
                 theta: np.ndarray, speed: np.ndarray, omega: np.ndarray, vy: np.ndarray,
                 yaw_rate: np.ndarray, arm: np.ndarray, e_star: float, g_mod: float, nu: float,
                 mu: float, model: int, pol: np.ndarray, nx: int, ny: int, contacts: np.ndarray,
                 totals: np.ndarray) -> None:
    """Compiled kernel behind :func:`evaluate_wheels` (model 0 kalker, 1 fastsim, 2 polach;
    ``pol`` = (mu0, A, B, kA, kS))."""
    nf = vals.shape[1]
    tab = np.empty((2, nf))
    for k in range(u.shape[0]):
        lookup_jit(u_grid, r_grid, vals, du, dr, dur, u[k], rho[k], tab)
        tfx = 0.0
        tfy = 0.0
        tfz = 0.0
        twear = 0.0
        for zc in range(2):
            out = contacts[k, zc]
            for c in range(out.shape[0]):
                out[c] = 0.0
            weight = min(max(tab[zc, 1], 0.0), 1.0)  # F["weight"]
            gamma_r = tab[zc, 6]
            gamma = gamma_r - theta[k]
            cg = math.cos(gamma)
            sg = math.sin(gamma)
            radius = tab[zc, 5]
            s_w = tab[zc, 4]
            out[4] = gamma
            out[5] = tab[zc, 2]
            out[6] = s_w
            out[7] = radius
            out[15] = weight
            pen = (w[k] - tab[zc, 0]) * math.cos(gamma_r)
            if pen <= 0.0 or weight <= 0.0:
                continue
            a_curv = 0.5 * tab[zc, 9]
            b_curv = 0.5 * (tab[zc, 7] + tab[zc, 8])
            b_curv = max(b_curv, MIN_CURVATURE_RATIO * a_curv)
            n, a, b, p0, _ = hertz_from_penetration(a_curv, b_curv, e_star, pen)
            xi = (speed[k] - omega[k] * radius - yaw_rate[k] * (arm[k] + s_w)) / speed[k]
            eta = vy[k] / (speed[k] * cg)
            phi = (yaw_rate[k] * cg - omega[k] * sg) / speed[k]
            if model == 0:
                fx, fy, mz = kalker_linear_jit(a, b, g_mod, nu, xi, eta, phi)
            elif model == 1:
                fx, fy, mz = fastsim_jit(a, b, g_mod, nu, mu, n, xi, eta, phi, nx, ny)
            else:
                fx, fy, mz = polach_jit(a, b, g_mod, nu, n, xi, eta, phi, speed[k], pol[0],
                                        pol[1], pol[2], pol[3], pol[4])
            n *= weight
            fx *= weight
            fy *= weight
            mz *= weight
            wear = abs(fx * xi) + abs(fy * eta) + abs(mz * phi)
            out[0] = n
            out[1] = fx
            out[2] = fy
            out[3] = mz
            out[8] = a
            out[9] = b
            out[10] = p0
            out[11] = xi
            out[12] = eta
            out[13] = phi
            out[14] = wear
            tfx += fx
            tfy += fy * cg - n * sg
            tfz += -fy * sg - n * cg
            twear += wear
        totals[k, 0] = tfx
        totals[k, 1] = tfy
        totals[k, 2] = tfz
        totals[k, 3] = twear


def evaluate_wheels(table: ContactTable, material: ContactMaterial, u: np.ndarray,
                    w: np.ndarray, rho: np.ndarray, theta: np.ndarray, speed: np.ndarray,
                    omega: np.ndarray, vy: np.ndarray, yaw_rate: np.ndarray, arm: np.ndarray,
                    model: str = "fastsim", nx: int = DEFAULT_NX,
                    ny: int = DEFAULT_NY) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate n wheels (all inputs (n,) arrays, see the module docstring).

    Returns ``(contacts, totals)``: (n, 2, len(CONTACT_OUT)) and (n, 4) arrays.
    """
    if model not in MODELS:
        raise InputError(f"creep model {model!r}; allowed: {', '.join(MODELS)}")
    arrays = [np.ascontiguousarray(np.atleast_1d(np.asarray(a, dtype=float)))
              for a in (u, w, rho, theta, speed, omega, vy, yaw_rate, arm)]
    n = arrays[0].shape[0]
    for name, a in zip(("u", "w", "rho", "theta", "speed", "omega", "vy", "yaw_rate", "arm"), arrays):
        if a.shape != (n,):
            raise InputError(f"evaluate_wheels: {name} has shape {a.shape}, expected ({n},)")
    if np.any(arrays[4] <= 0.0):
        raise InputError("evaluate_wheels: speed must be positive")
    contacts = np.zeros((n, 2, len(CONTACT_OUT)))
    totals = np.zeros((n, 4))
    p = material.polach
    pol = np.array([p.mu0, p.A, p.B, p.kA, p.kS])
    evaluate_jit(table.u, table.rho, table.values, table.d_u, table.d_rho, table.d_urho,
                 *arrays, material.E_star, material.G, material.nu, material.mu,
                 MODELS.index(model), pol, nx, ny, contacts, totals)
    return contacts, totals


assert FIELDS.index("weight") == 1 and F["gamma"] == 6 and F["radius"] == 5 and F["s_wheel"] == 4
assert F["rolling_curvature"] == 9 and F["wheel_curvature"] == 7 and F["rail_curvature"] == 8


class ContactEvaluator:
    """Reusable per-step evaluator for ``n_wheels`` wheels: preallocated outputs, no checks.

    Call with nine (n_wheels,) float64 arrays (u, w, rho, theta, speed, omega, vy, yaw_rate,
    arm; see the module docstring); returns the internal ``(contacts, totals)`` buffers, which
    the next call overwrites.
    """

    def __init__(self, table: ContactTable, material: ContactMaterial, model: str = "fastsim",
                 n_wheels: int = 8, nx: int = DEFAULT_NX, ny: int = DEFAULT_NY) -> None:
        if model not in MODELS:
            raise InputError(f"creep model {model!r}; allowed: {', '.join(MODELS)}")
        self.table = table
        self.material = material
        self.model = MODELS.index(model)
        self.nx, self.ny = int(nx), int(ny)
        p = material.polach
        self._pol = np.array([p.mu0, p.A, p.B, p.kA, p.kS])
        self._consts = (material.E_star, material.G, material.nu, material.mu)
        self.contacts = np.zeros((n_wheels, 2, len(CONTACT_OUT)))
        self.totals = np.zeros((n_wheels, 4))

    def __call__(self, u: np.ndarray, w: np.ndarray, rho: np.ndarray, theta: np.ndarray,
                 speed: np.ndarray, omega: np.ndarray, vy: np.ndarray, yaw_rate: np.ndarray,
                 arm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = self.table
        evaluate_jit(t.u, t.rho, t.values, t.d_u, t.d_rho, t.d_urho, u, w, rho, theta, speed,
                     omega, vy, yaw_rate, arm, *self._consts, self.model, self._pol, self.nx,
                     self.ny, self.contacts, self.totals)
        return self.contacts, self.totals
