"""Run a scenario: simulate (results HDF5 + JSON summary [+ ParaView animation]) or linearize
(eigenvalues JSON). The CLI stages mbs.cli.simulate / mbs.cli.eigen are thin wrappers."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cadfem.atomic import write_json
from cadfem.errors import InputError, SolverError
from mbs.integrate.genalpha import (
    GeneralizedAlpha,
    IntegrationError,
    Statistics,
    StepState,
)
from mbs.integrate.initial import InitialState, consistent_state
from mbs.integrate.static import static_equilibrium
from mbs.linearize.linearize import eigen_table, eigenvalues, linearize
from mbs.results.animation import default_every, write_animation
from mbs.results.h5 import write_results
from mbs.results.series import Recorder, Results, drift
from mbs.results.spectrum import frf, peak_frequencies
from mbs.scenario.build import Scenario


@dataclass
class SimulationReport:
    """A finished (or stopped) run: results, the JSON summary, the files written, statistics."""

    results: Results
    summary: dict[str, Any]
    files: list[Path]
    stats: Statistics
    initial: InitialState


def _output_times(sc: Scenario) -> np.ndarray | None:
    dt = sc.settings.output_step_s
    if dt is None:
        return None
    n = math.floor((sc.t_end - sc.t0) / dt + 1e-9)
    times = sc.t0 + dt * np.arange(1, n + 1)
    if times.size == 0 or times[-1] < sc.t_end - 1e-12 * max(1.0, sc.t_end):
        times = np.append(times, sc.t_end)
    return times


def _scalar(x: np.ndarray) -> Any:
    a = np.asarray(x, dtype=np.float64)
    return float(a) if a.ndim == 0 else a.tolist()


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def summarize(sc: Scenario, res: Results, stats: Statistics, wall: float, init: InitialState) -> dict[str, Any]:
    """The ``<name>.simulate.json`` content."""
    sysm = sc.system
    E = res.energy
    energy_drift = None
    if sysm.conservative and E.size:
        scale = abs(E[0]) if abs(E[0]) > 1e-12 * max(float(np.abs(res.kinetic).max()), 1e-300) else \
            float(np.abs(res.kinetic).max())
        energy_drift = _finite_or_none(drift(E, scale if scale > 0 else None))
    momentum = {"linear": None, "angular": None}
    momentum_drift = None
    if sysm.momentum_conserved and E.size:
        m = sysm.total_mass()
        T0 = float(res.kinetic[0])
        p0 = float(np.linalg.norm(res.linear_momentum[0]))
        L0 = float(np.linalg.norm(res.angular_momentum[0]))
        lin_scale = max(p0, math.sqrt(2.0 * T0 * m))
        momentum["linear"] = _finite_or_none(drift(res.linear_momentum, lin_scale if lin_scale > 0 else None))
        momentum["angular"] = _finite_or_none(drift(res.angular_momentum, L0 if L0 > 0 else None)) if L0 > 0 else 0.0
        vals = [v for v in momentum.values() if v is not None]
        momentum_drift = max(vals) if vals else None
    summary: dict[str, Any] = {
        "scenario": sc.name,
        "description": sc.description,
        "complete": res.complete,
        "message": res.message,
        "t_end": float(sc.t_end),
        "t_reached": float(res.time[-1]) if res.time.size else float(sc.t0),
        "steps": stats.steps,
        "rejected_steps": stats.rejected_steps,
        "newton_iterations": stats.newton_iterations,
        "jacobian_evaluations": stats.jacobian_evaluations,
        "factorizations": stats.factorizations,
        "residual_evaluations": stats.residual_evaluations,
        "step_min_s": _finite_or_none(stats.h_min_used) if stats.steps else None,
        "step_max_s": float(stats.h_max_used) if stats.steps else None,
        "wall_s": float(wall),
        "steps_per_s": float(stats.steps / wall) if wall > 0 else None,
        "rho_inf": sc.settings.rho_inf,
        "conservative": sysm.conservative,
        "energy_drift_rel": energy_drift,
        "momentum_drift_rel": momentum_drift,
        "momentum_drift": momentum,
        "initial_position_correction": init.position_correction,
        "initial_velocity_correction": init.velocity_correction,
        "n_coordinates": sysm.n_q, "n_velocities": sysm.n_v, "n_constraints": sysm.n_c,
        "sensors": {name: _scalar(arr[-1]) for name, arr in res.sensors.items()} if res.time.size else {},
    }
    if sc.frf is not None and res.complete and res.time.size > 8:
        summary["frf"] = frf_summary(sc, res)
    return summary


def frf_summary(sc: Scenario, res: Results) -> dict[str, Any]:
    """Peaks of the requested FRF (input load component -> output sensor)."""
    req = sc.frf
    force = res.forces[req.input]["force_N"][:, 0, req.component]
    sp = frf(res.time, force, res.sensors[req.output])
    peaks = peak_frequencies(sp, f_min=2.0 * sp.df, f_max=req.max_frequency_hz)
    return {"input": req.input, "output": req.output, "resolution_hz": sp.df, "peaks_hz": peaks.tolist()}


def _layout(sc: Scenario) -> dict[str, list[str]]:
    qn, vn = sc.system.coordinate_names()
    return {"q": qn, "v": vn, "lambda": list(sc.system.constraints.labels)}


def _force_info(sc: Scenario) -> dict[str, dict[str, Any]]:
    return {e.name: {"kind": fs.kind, "labels": list(e.labels), "units": fs.output_units}
            for fs in sc.system.force_sets for e in fs.entries}


def simulate(sc: Scenario, out_dir: Path | None, *, animate: bool = False) -> SimulationReport:
    """Integrate the scenario from its initial state to t_end; write DIR/<name>.h5 and
    DIR/<name>.simulate.json (and the animation) unless out_dir is None. A diverging run writes
    what it has, marked incomplete, and then raises SolverError."""
    sysm = sc.system
    t_wall = time.perf_counter()
    init = _initial(sc, sc.v0)
    rec = Recorder(sysm, sc.sensors)
    rec.record(sc.t0, init.q, init.v, init.vdot, init.lam)
    st = StepState(sc.t0, init.q, init.v, init.vdot, init.vdot.copy(), init.lam)
    integ = GeneralizedAlpha(sysm, sc.settings)
    error: SolverError | None = None
    try:
        integ.run(st, sc.t_end, lambda s, it: rec.record(s.t, s.q, s.v, s.vdot, s.lam, it), _output_times(sc))
    except IntegrationError as exc:
        error = exc
    wall = time.perf_counter() - t_wall
    res = rec.results(complete=error is None, message="" if error is None else str(error))
    summary = summarize(sc, res, integ.stats, wall, init)
    files: list[Path] = []
    if out_dir is not None:
        out = Path(out_dir)
        stats = {k: v for k, v in vars(integ.stats).items() if isinstance(v, (int, float)) and math.isfinite(v)}
        sensor_info = {s.name: {"kind": s.kind, "quantity": s.quantity, "unit": s.unit} for s in sc.sensors}
        bodies = {n: {"type": sc.body_kinds.get(n, ""), "file": str(sc.body_files.get(n, ""))}
                  for n in sysm.body_names if n != "ground"}
        files.append(write_results(out / f"{sc.name}.h5", res, scenario=sc.name, description=sc.description,
                                   layout=_layout(sc), sensor_info=sensor_info, force_info=_force_info(sc),
                                   stats=stats, bodies=bodies))
        if animate and res.time.size:
            every = sc.animate_every or default_every(res.time.size)
            pvd, frames = write_animation(out, sc.name, sysm, res.time, res.q, every)
            files.append(pvd)
            summary["animation"] = {"pvd": str(pvd), "frames": len(frames)}
        summary["files"] = [str(p) for p in files] + [str(out / f"{sc.name}.simulate.json")]
        files.append(write_json(out / f"{sc.name}.simulate.json", summary))
    if error is not None:
        where = f"; results up to t = {summary['t_reached']:.6g} s written to {files[0]} (marked incomplete)" \
            if files else ""
        raise SolverError(f"{error}{where}")
    return SimulationReport(res, summary, files, integ.stats, init)


def _initial(sc: Scenario, v0: np.ndarray) -> InitialState:
    """The consistent initial state; an assembly error names the scenario file."""
    try:
        return consistent_state(sc.system, sc.t0, sc.q0, v0, matrices=sc.settings.matrices)
    except InputError as exc:
        raise InputError(f"{sc.source or sc.name}: {exc}") from None


def linear_state(sc: Scenario) -> tuple[InitialState, str]:
    """The state to linearize about: the consistent initial state, or the static equilibrium."""
    sysm = sc.system
    if sc.eigen.about == "static":
        init = _initial(sc, np.zeros(sysm.n_v))
        st = static_equilibrium(sysm, sc.t0, init.q, load_steps=sc.static.load_steps, tol=sc.static.tol,
                                max_iterations=sc.static.max_iterations, lam=init.lam)
        return InitialState(sc.t0, st.q, np.zeros(sysm.n_v), np.zeros(sysm.n_v), st.lam, 0.0, 0.0), "static"
    return _initial(sc, sc.v0), "initial"


def eigen(sc: Scenario, out_dir: Path | None, *, about: str | None = None) -> dict[str, Any]:
    """Linearize and write DIR/<name>.eigen.json; returns its content."""
    if about is not None and about != sc.eigen.about:
        from dataclasses import replace

        sc = replace(sc, eigen=replace(sc.eigen, about=about))
    t_wall = time.perf_counter()
    state, kind = linear_state(sc)
    lin = linearize(sc.system, sc.t0, state.q, state.v, state.vdot, state.lam)
    s, _ = eigenvalues(lin)
    rows = eigen_table(s, sc.eigen.max_frequency_hz)
    out: dict[str, Any] = {
        "scenario": sc.name,
        "about": kind,
        "n_velocities": sc.system.n_v,
        "n_constraints": sc.system.n_c,
        "n_degrees_of_freedom": int(lin.N.shape[1]),
        "eigenvalues": rows,
        "wall_s": time.perf_counter() - t_wall,
    }
    if out_dir is not None:
        path = write_json(Path(out_dir) / f"{sc.name}.eigen.json", out)
        out["files"] = [str(path)]
    return out
