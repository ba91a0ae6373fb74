"""The "beam" demo case: an Euler-Bernoulli cantilever solved with cubic Hermite elements.

Options (strings, as on a command line; defaults in brackets):

- ``E-GPa`` Young's modulus [210], ``I-cm4`` second moment of area [3038.3, about a 60E1
  rail's vertical Ixx], ``L-m`` length [1.0];
- ``F-kN`` the load [10], either sign: a tip force (``load=tip``, default) or the total of a uniformly
  distributed load (``load=uniform``, q = F / L);
- ``elements`` number of beam elements [8]; ``repeat`` solves of the same model [1] (a fixed
  amount of CPU work, for benchmarks);
- ``sleep-s`` seconds to wait before solving [0]; ``fail=yes`` raises InputError on purpose
  (tests of failure handling).

Outputs: ``tip_deflection_mm`` (FE), ``analytic_tip_deflection_mm`` (F L^3 / 3EI, or
q L^4 / 8EI), ``tip_rotation_deg`` (FE), ``root_moment_kNm`` (FE reaction). Hermite elements
are exact at the nodes for these loads, so FE and analytic agree to round-off.
"""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.linalg

from cadfem.errors import InputError

# the cantilever's stiffness matrix has a condition number growing like n^4: at 1000 elements
# the tip deflection is still within 1e-5 of the exact value, at 10 000 it is 10 % off
_MAX_ELEMENTS = 1000

_DEFAULTS = {"E-GPa": "210", "I-cm4": "3038.3", "L-m": "1.0", "F-kN": "10", "load": "tip",
             "elements": "8", "repeat": "1", "sleep-s": "0", "fail": "no"}


def _positive(params: dict[str, str], key: str, *, allow_zero: bool = False) -> float:
    text = params[key]
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"beam: {key}={text!r} is not a number") from None
    if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        raise InputError(f"beam: {key}={text!r} must be {'>= 0' if allow_zero else '> 0'}")
    return value


def _number(params: dict[str, str], key: str) -> float:
    text = params[key]
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"beam: {key}={text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"beam: {key}={text!r} is not finite")
    return value


def _count(params: dict[str, str], key: str, hi: int) -> int:
    text = params[key]
    if not text.isdigit() or not (1 <= int(text) <= hi):
        raise InputError(f"beam: {key}={text!r} must be a whole number in 1..{hi}")
    return int(text)


def hermite_stiffness(EI: float, h: np.ndarray) -> np.ndarray:
    """Element stiffness of Euler-Bernoulli Hermite elements.

    EI : bending stiffness [N m^2]; h : (ne,) element lengths [m].
    Returns (ne, 4, 4) in the DOF order (w1, theta1, w2, theta2) [N/m, N, N m].
    """
    h = np.asarray(h, dtype=float)[:, None, None]
    w = np.array([[12.0, 6.0, -12.0, 6.0], [6.0, 4.0, -6.0, 2.0],
                  [-12.0, -6.0, 12.0, -6.0], [6.0, 2.0, -6.0, 4.0]])
    # entry (a, b) scales with h^-(3 - k_a - k_b), k = 1 for a rotation DOF
    k = np.array([0, 1, 0, 1])
    power = 3 - k[:, None] - k[None, :]
    return EI * w[None] * h ** (-power[None])


def cantilever(EI: float, L: float, n: int, *, tip_force: float = 0.0, q: float = 0.0) -> np.ndarray:
    """Nodal (w, theta) of a cantilever clamped at x = 0, n equal Hermite elements.

    EI [N m^2], L [m], tip_force [N] at x = L, q uniformly distributed load [N/m].
    Returns (n + 1, 2): deflection [m] and rotation [rad] at each node (root row zero).
    """
    h = np.full(n, L / n)
    ke = hermite_stiffness(EI, h)                    # (n, 4, 4)
    ndof = 2 * (n + 1)
    # symmetric band (upper form, bandwidth 3) assembled in one pass over the 4x4 entries
    ab = np.zeros((4, ndof))
    first = 2 * np.arange(n)
    for a in range(4):
        for b in range(a, 4):
            np.add.at(ab[3 - (b - a)], first + b, ke[:, a, b])
    f = np.zeros(ndof)
    if q:
        fe = q * np.array([h / 2, h**2 / 12, h / 2, -(h**2) / 12]).T  # consistent loads (n, 4)
        np.add.at(f, (first[:, None] + np.arange(4)).ravel(), fe.ravel())
    f[-2] += tip_force
    u = np.zeros(ndof)
    u[2:] = scipy.linalg.solveh_banded(ab[:, 2:], f[2:], lower=False)
    return u.reshape(n + 1, 2)


def sweep_case(params: dict[str, str]) -> dict[str, float]:
    """The demo case for ``pipeline.py sweep beam`` (options and outputs: module docstring)."""
    unknown = sorted(set(params) - set(_DEFAULTS))
    if unknown:
        raise InputError(f"beam: unknown option(s) {', '.join(unknown)}; valid: {', '.join(_DEFAULTS)}")
    p = {**_DEFAULTS, **params}
    if p["fail"] not in ("yes", "no"):
        raise InputError(f"beam: fail={p['fail']!r}; allowed: yes, no")
    if p["load"] not in ("tip", "uniform"):
        raise InputError(f"beam: load={p['load']!r}; allowed: tip, uniform")
    E = _positive(p, "E-GPa") * 1e9
    I = _positive(p, "I-cm4") * 1e-8
    L = _positive(p, "L-m")
    F = _number(p, "F-kN") * 1e3
    n = _count(p, "elements", _MAX_ELEMENTS)
    repeat = _count(p, "repeat", 100_000)
    sleep = _positive(p, "sleep-s", allow_zero=True)
    if sleep:
        time.sleep(sleep)
    if p["fail"] == "yes":
        raise InputError("beam: fail=yes: this case fails on purpose")
    EI = E * I
    tip, q = (F, 0.0) if p["load"] == "tip" else (0.0, F / L)
    for _ in range(repeat):
        u = cantilever(EI, L, n, tip_force=tip, q=q)
    exact = tip * L**3 / (3 * EI) + q * L**4 / (8 * EI)
    # root moment: end moment of the first element at the clamp, minus its own consistent load
    h = L / n
    m_end = float(hermite_stiffness(EI, np.array([h]))[0, 1] @ u[:2].ravel())
    root_moment = -(m_end - q * h**2 / 12)
    return {"tip_deflection_mm": float(u[-1, 0] * 1e3), "analytic_tip_deflection_mm": exact * 1e3,
            "tip_rotation_deg": float(np.degrees(u[-1, 1])), "root_moment_kNm": root_moment / 1e3}
