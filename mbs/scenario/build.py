"""A scenario file -> a ready-to-run :class:`Scenario` (system, initial state, settings, outputs).

File format: docs/mbs.md, "Scenario files". Tables: ``[scenario]`` (name, description,
t_end_s), ``[solver]``, ``[gravity]``, ``[ground.markers]``, ``[bodies.NAME]``,
``[forces.NAME]``, ``[joints.NAME]``, ``[outputs]``, ``[static]``, ``[eigen]``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cadfem.errors import InputError
from cadfem.flexbody import FlexBody, load
from mbs.integrate.settings import SolverSettings
from mbs.integrate.tangent_solve import MATRICES
from mbs.joints.constraints import Constraints
from mbs.scenario.body_files import resolve_body_file
from mbs.scenario.build_bodies import parse_bodies
from mbs.scenario.build_elements import (
    MarkerLookup,
    build_constraints,
    build_force_sets,
)
from mbs.scenario.fields import Table
from mbs.scenario.reader import ScenarioFile, read_scenario
from mbs.system.sensors import Sensor, build_sensors
from mbs.system.system import System

#: bodies read from files, by (path, inode, mtime, size): a file read once serves every body of a
#: scenario made from it (21 sleepers of one file) and the rebuilds of the same scenario (bodies
#: are immutable, cadfem.flexbody.body; a rewritten file is read again)
BODY_CACHE_SIZE = 4
_bodies: dict[tuple[str, int, int, int], FlexBody] = {}


def read_body(path: Path) -> FlexBody:
    """``cadfem.flexbody.load(path)``, kept for the last BODY_CACHE_SIZE files."""
    if not path.is_file():
        return load(path)  # its error names the file
    st = path.stat()
    key = (str(path.resolve()), st.st_ino, st.st_mtime_ns, st.st_size)
    body = _bodies.pop(key, None)
    if body is None:
        body = load(path)
        while len(_bodies) >= BODY_CACHE_SIZE:
            _bodies.pop(next(iter(_bodies)))
    _bodies[key] = body  # most recently used last
    return body


TOP_LEVEL = ("scenario", "solver", "gravity", "ground", "bodies", "forces", "joints", "outputs", "static", "eigen")


@dataclass(frozen=True)
class StaticSettings:
    """Static equilibrium: load steps of the ramp, residual tolerance, Newton iterations per step."""

    load_steps: int = 5
    tol: float = 1e-9
    max_iterations: int = 30


@dataclass(frozen=True)
class EigenSettings:
    """Linearization: about the initial state or the static equilibrium; list eigenvalues up to
    max_frequency_hz (|lambda| / 2 pi)."""

    about: str = "initial"
    max_frequency_hz: float | None = None


@dataclass(frozen=True)
class FRFRequest:
    """An FRF to compute from a run: input load entry (its force component) -> output sensor."""

    input: str
    component: int
    output: str
    max_frequency_hz: float | None


@dataclass(frozen=True)
class Scenario:
    """Everything needed to run a scenario."""

    name: str
    description: str
    source: Path | None
    system: System
    q0: np.ndarray
    v0: np.ndarray
    t0: float
    t_end: float
    settings: SolverSettings
    sensors: tuple[Sensor, ...]
    static: StaticSettings
    eigen: EigenSettings
    frf: FRFRequest | None
    body_files: Mapping[str, Path] = field(default_factory=dict)
    body_kinds: Mapping[str, str] = field(default_factory=dict)
    animate_every: int | None = None


def _solver(t: Table | None) -> SolverSettings:
    if t is None:
        return SolverSettings()
    allowed = ("step_s", "rho_inf", "adaptive", "rtol", "atol", "min_step_s", "max_step_s", "newton_tol",
               "constraint_tol_m", "max_newton_iterations", "jacobian", "output_step_s",
               "matrices")
    t.check_keys(allowed)
    d = SolverSettings()
    s = SolverSettings(
        step_s=t.float("step_s", d.step_s, positive=True), rho_inf=t.float("rho_inf", d.rho_inf, lo=0.0, hi=1.0),
        adaptive=t.bool("adaptive", d.adaptive), rtol=t.float("rtol", d.rtol, positive=True),
        atol=t.float("atol", d.atol, positive=True), min_step_s=t.opt_float("min_step_s", positive=True),
        max_step_s=t.opt_float("max_step_s", positive=True), newton_tol=t.float("newton_tol", d.newton_tol, positive=True),
        constraint_tol_m=t.float("constraint_tol_m", d.constraint_tol_m, positive=True),
        max_newton_iterations=t.int("max_newton_iterations", d.max_newton_iterations, lo=1),
        jacobian=t.str("jacobian", d.jacobian, ("reuse", "fresh")),
        output_step_s=t.opt_float("output_step_s", positive=True),
        matrices=t.str("matrices", d.matrices, MATRICES),
    )
    if s.min_step_s is not None and s.min_step_s > s.step_s:
        raise t.err("min_step_s", f"{s.min_step_s} is larger than step_s = {s.step_s}")
    return s


def build_scenario(sf: ScenarioFile, *, cache_dir: Path | None = None, t_end: float | None = None) -> Scenario:
    """Build the system of a parsed scenario file (body files are loaded, made if needed)."""
    data = sf.data
    where = str(sf.path)
    unknown = sorted(set(data) - set(TOP_LEVEL))
    if unknown:
        raise InputError(f"{where}: unknown table(s) {', '.join(unknown)}; valid: {', '.join(TOP_LEVEL)}")
    head = Table(data.get("scenario", {}), f"{where} [scenario]")
    head.check_keys(("name", "description", "t_end_s", "t_start_s"))
    t0 = head.float("t_start_s", 0.0)
    t_stop = t_end if t_end is not None else head.float("t_end_s", 1.0)
    if not t_stop > t0:
        raise InputError(f"{where}: t_end_s = {t_stop} must be after the start time {t0}")
    settings = _solver(Table(data["solver"], f"{where} [solver]") if "solver" in data else None)
    grav = Table(data.get("gravity", {}), f"{where} [gravity]")
    grav.check_keys(("vector_m_s2",))
    gravity = grav.array("vector_m_s2", (3,), [0.0, 0.0, 0.0])

    def load_body(name: str, t: Table) -> tuple[FlexBody, Path]:
        file = t.str("file")
        make = t.raw("make")
        if make is not None and not (isinstance(make, list) and all(isinstance(a, str) for a in make)):
            raise t.err("make", "must be a list of pipeline.py arguments (strings)")
        path = resolve_body_file(file, make, sf.base_dir, cache_dir, t.where)
        try:
            return read_body(path), path
        except InputError as exc:
            raise InputError(f"{t.where} file: {exc}") from None

    entries = parse_bodies(data, where, load_body)
    kinds = {n: Table(s, "").data.get("type", "") for n, s in data["bodies"].items()}
    bare = System(entries.groups, [], Constraints([], []), gravity, sf.name)
    q0, v0 = bare.initial_state()
    ms0 = bare.marker_states(q0, v0)
    lookup = MarkerLookup(bare.marker_names, [n for n in bare.body_names])
    if entries.ground_at:
        ground = entries.groups[0]
        for name, ref in entries.ground_at.items():
            k = lookup(ref, f"{where} [ground.markers.{name}] at")
            if ref.startswith("ground."):
                raise InputError(f"{where} [ground.markers.{name}] at: must name a marker of a body, not {ref!r}")
            i = ground.marker_names.index(name)
            ground.mk_p[i] = ms0.pos[k]
            ground.mk_C[i] = ms0.axes[k]
        ms0 = bare.marker_states(q0, v0)
    forces = data.get("forces", {})
    joints = data.get("joints", {})
    for key, tbl in (("forces", forces), ("joints", joints)):
        if not isinstance(tbl, Mapping):
            raise InputError(f"{where}: [{key}] must hold tables [{key}.NAME]")
    clash = sorted(set(forces) & set(joints))
    if clash:
        raise InputError(f"{where}: names used for both a force and a joint: {', '.join(clash)}")
    force_sets = build_force_sets(forces, where, lookup, ms0)
    constraints = build_constraints(joints, where, lookup)
    system = System(entries.groups, force_sets, constraints, gravity, sf.name)
    outputs = Table(data.get("outputs", {}), f"{where} [outputs]")
    outputs.check_keys(("sensors", "animate_every", "frf"))
    specs = outputs.raw("sensors", [])
    if not isinstance(specs, list):
        raise outputs.err("sensors", "must be a list of tables")
    sensors = build_sensors(specs, system, f"{where} [outputs]")
    frf = None
    if "frf" in outputs:
        ft = outputs.sub("frf")
        ft.check_keys(("input", "component", "output", "max_frequency_hz"))
        load_entries = [e.name for fs in force_sets if fs.kind == "load" for e in fs.entries]
        inp = ft.str("input")
        if inp not in load_entries:
            raise ft.err("input", f"{inp!r} is not a load; loads: {', '.join(load_entries) or 'none'}")
        out_name = ft.str("output")
        if out_name not in [s.name for s in sensors]:
            raise ft.err("output", f"{out_name!r} is not a sensor of [outputs] sensors")
        comp = ft.str("component", "z", ("x", "y", "z"))
        frf = FRFRequest(inp, "xyz".index(comp), out_name, ft.opt_float("max_frequency_hz", positive=True))
    st = Table(data.get("static", {}), f"{where} [static]")
    st.check_keys(("load_steps", "tol", "max_iterations"))
    static = StaticSettings(st.int("load_steps", 5, lo=1), st.float("tol", 1e-9, positive=True),
                            st.int("max_iterations", 30, lo=1))
    eg = Table(data.get("eigen", {}), f"{where} [eigen]")
    eg.check_keys(("about", "max_frequency_hz"))
    eigen = EigenSettings(eg.str("about", "initial", ("initial", "static")), eg.opt_float("max_frequency_hz", positive=True))
    every = outputs.int("animate_every", lo=1) if "animate_every" in outputs else None
    return Scenario(sf.name, str(head.raw("description", "")), sf.path, system, q0, v0, t0, t_stop, settings, sensors,
                    static, eigen, frf, dict(entries.body_files), kinds, every)


def load_scenario(spec: str | Path, *, cache_dir: Path | None = None, t_end: float | None = None) -> Scenario:
    """Read and build the scenario at path ``spec`` or the built-in scenario called ``spec``."""
    return build_scenario(read_scenario(spec), cache_dir=cache_dir, t_end=t_end)


def scenario_from_dict(data: Mapping[str, Any], base_dir: Path, name: str = "scenario", *,
                       cache_dir: Path | None = None) -> Scenario:
    """Build a scenario from an in-memory table (as parsed from TOML), e.g. in benchmarks."""
    sf = ScenarioFile(name, dict(data), base_dir / f"{name}.toml", base_dir, False)
    return build_scenario(sf, cache_dir=cache_dir)
