"""The non-linear critical speed (study section 6.4.2, Tables 29-30; the method of its
reference [44]) from runs in time of :mod:`mbs.analyses.run_in_time`.

The vehicle starts hunting at a speed above the linear critical one, kicked laterally, and the
speed then falls slowly (:func:`nonlinear_critical_speed`). The limit cycle can persist below
the linear critical speed (a subcritical Hopf bifurcation: S1002 / 60E1 at 1433-1435 mm,
docs/vehicles.md) until it collapses; the speed at which the leading wheelset's lateral
amplitude last exceeds ``threshold`` is the non-linear critical speed. The vehicle runs on
rigid rails or on co-running rail heads, as the model has them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cadfem.errors import InputError
from mbs.analyses.run_in_time import TimeRun, run_in_time
from mbs.vehicles.lateral_model import LateralModel
from mbs.vehicles.wheelset_forces import WheelsetForces

SUSTAINED = 0.8
"""The hunting is sustained at the start speed when the settling's last window keeps at least
this fraction of the amplitude of two windows (1 s) before; a decaying kick loses about half
over that, a limit cycle nothing."""


@dataclass(frozen=True)
class NonlinearCriticalSpeed:
    """The ramp-down result: ``speed`` [m/s] (None unless ``status`` is ``critical``; else
    ``stable``: no sustained hunting at the start speed (the kick decays: start higher),
    ``hunting``: it lasted to the end speed,
    ``derailed``: a flange climbed, ``run.derailed`` says where; ``stopped``: the run ended early
    otherwise, ``run.stopped`` says why), the ``run`` and the leading
    wheelset's amplitude per window (``window_speed`` [m/s], ``amplitude`` [m])."""

    speed: float | None
    status: str
    run: TimeRun
    window_speed: np.ndarray
    amplitude: np.ndarray
    threshold: float


def amplitude_windows(run: TimeRun, window: float) -> tuple[np.ndarray, np.ndarray]:
    """(mean speed [m/s], largest |y| of the leading wheelset [m]) over consecutive windows of
    ``window`` [s]."""
    per = _window_samples(run, window)
    nwin = run.t.size // per
    y = np.abs(run.y[:nwin * per, 0]).reshape(nwin, per)
    v = run.speed[:nwin * per].reshape(nwin, per)
    return v.mean(axis=1), y.max(axis=1)


def _window_samples(run: TimeRun, window: float) -> int:
    """Output samples per window of ``window`` [s]."""
    return max(1, round(window / (run.t[1] - run.t[0]))) if run.t.size > 1 else 1


def nonlinear_critical_speed(model: LateralModel, forces: WheelsetForces, v_start: float,
                             v_end: float, deceleration: float = 0.5, kick: float = 6e-3,
                             threshold: float = 1e-4, settle: float = 3.0,
                             window: float = 0.5) -> NonlinearCriticalSpeed:
    """The ramp-down: ``settle`` [s] at ``v_start`` [m/s] after a ``kick`` [m], then the speed
    falls by ``deceleration`` [m/s^2] to ``v_end``; the non-linear critical speed is the mean
    speed of the last window whose amplitude exceeds ``threshold`` [m] (status ``critical``),
    None with ``stable`` if the kick decays during the settling (no limit cycle at ``v_start``:
    :data:`SUSTAINED`), or ``hunting`` if it lasted to ``v_end``. The run ends early once a whole piece of it (2 s, or four windows) stays below the
    threshold after the settling."""
    if not (0.0 < v_end < v_start and deceleration > 0.0 and threshold > 0.0):
        raise InputError(f"ramp: need 0 < end < start speed, deceleration > 0 and threshold > 0, got "
                         f"{v_start!r}, {v_end!r}, {deceleration!r}, {threshold!r}")
    t_end = settle + (v_start - v_end) / deceleration

    def speed(t: float | np.ndarray) -> float | np.ndarray:
        return v_start - deceleration * np.maximum(0.0, np.asarray(t) - settle)

    def died(t: np.ndarray, y: np.ndarray) -> bool:
        """Past the settling, a whole piece without hunting: the limit cycle has collapsed."""
        return bool(t[0] > settle and np.abs(y[:, 0]).max() <= threshold)

    run = run_in_time(model, forces, speed, t_end, kick=kick, chunk=max(4.0 * window, 2.0),
                      stop=died)
    v, amp = amplitude_windows(run, window)
    if run.derailed:
        return NonlinearCriticalSpeed(None, "derailed", run, v, amp, threshold)
    if run.stopped:
        return NonlinearCriticalSpeed(None, "stopped", run, v, amp, threshold)
    after = run.t[::_window_samples(run, window)][:v.size] >= settle
    hunting = amp > threshold
    i = int(np.flatnonzero(~after)[-1]) if (~after).any() else 0   # the settling's last window
    sustained = hunting[i] and (i < 2 or amp[i] >= SUSTAINED * amp[i - 2])
    if not sustained or not hunting[after].any():
        return NonlinearCriticalSpeed(None, "stable", run, v, amp, threshold)
    if hunting[-1]:
        return NonlinearCriticalSpeed(None, "hunting", run, v, amp, threshold)
    last = int(np.flatnonzero(hunting)[-1])
    return NonlinearCriticalSpeed(float(v[last]), "critical", run, v, amp, threshold)


def ramp_from_starts(model: LateralModel, forces: WheelsetForces, starts: Sequence[float],
                     v_end: float, deceleration: float = 0.5, kick: float = 6e-3,
                     threshold: float = 1e-4) -> tuple[NonlinearCriticalSpeed, list[float]]:
    """:func:`nonlinear_critical_speed` from the first of ``starts`` [m/s] at which the kick
    does not decay (status other than ``stable``): where there is no limit cycle at a start
    speed, the next, higher one is tried. Returns the result and the starts tried."""
    if not starts:
        raise InputError("ramp: no start speed given")
    tried: list[float] = []
    for v0 in starts:
        tried.append(float(v0))
        res = nonlinear_critical_speed(model, forces, v0, v_end, deceleration, kick, threshold)
        if res.status != "stable":
            break
    return res, tried
