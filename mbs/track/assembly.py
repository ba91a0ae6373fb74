"""A flexible rail on rail seats: the multibody system, its two-stage static solution and outputs.

The rail is a ground-referenced flexible body (a reduced body file, docs/flexbody-format.md) with
one interface per rail seat; every seat gets the force elements of :mod:`mbs.track.fastening`
against a ground marker at the seat's initial frame (a rigid sleeper). The loads are forces and
torques at rail interfaces. Two static stages, as in the laboratory:

1. the clamps are installed (their preloads ramped in, no load),
2. the loads are ramped in on the installed fastening (the preloads in full; the friction
   elements keep the slip of stage 1).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cadfem.errors import InputError
from mbs.bodies.markers import MarkerStates
from mbs.integrate.static import static_equilibrium
from mbs.scenario.build import scenario_from_dict
from mbs.system.system import System
from mbs.track.fastening import FasteningSetup, add_rail_seat
from mbs.track.seat_forces import SeatElementSpec, SeatForces


@dataclass(frozen=True)
class RailLoad:
    """A force [N] (3,) and torque [N m] (3,) about the interface's reference point, global axes."""

    interface: str
    force_N: tuple[float, float, float]
    torque_Nm: tuple[float, float, float]


@dataclass(frozen=True)
class SolvedRail:
    """The static solution: system, coordinates before (q_pre, clamps installed) and after the load (q).

    seats : the seat force set; parts : per seat, element ranges by part (fastening.add_rail_seat)
    """

    system: System
    q0: np.ndarray
    q_pre: np.ndarray
    q: np.ndarray
    seats: SeatForces
    parts: tuple[dict[str, slice], ...]
    iterations: int

    def markers(self, q: np.ndarray | None = None) -> MarkerStates:
        qq = self.q if q is None else q
        return self.system.marker_states(qq, np.zeros(self.system.n_v))

    def point_displacement(self, marker: str, offset: Sequence[float], q: np.ndarray | None = None,
                           relative_to: np.ndarray | None = None) -> np.ndarray:
        """(3,) displacement [m] of the point at ``offset`` (3,) in the marker's axes, from q0 (or relative_to)."""
        k = self.system.marker_index[marker]
        o = np.asarray(offset, dtype=np.float64)
        now = self.markers(q)
        ref = self.markers(self.q0 if relative_to is None else relative_to)
        return (now.pos[k] + now.axes[k] @ o) - (ref.pos[k] + ref.axes[k] @ o)

    def roll(self, marker: str, q: np.ndarray | None = None) -> float:
        """Rotation of a marker about the rail axis x [rad] (+ turns the head towards +y)."""
        A = self.markers(q).axes[self.system.marker_index[marker]]
        return float(np.arctan2(A[2, 1], A[1, 1]))

    def element_outputs(self, q: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(force [N], measure [m]) of every seat element at q."""
        out = self.seats.outputs(0.0, self.markers(q), np.zeros(self.system.n_v))
        return out["force_N"], out["measure_m"]


def solve_rail_on_seats(body_file: Path, seat_interfaces: Sequence[str], setup: FasteningSetup,
                        loads: Sequence[RailLoad], *, load_steps: int = 4, tol: float = 1e-9) -> SolvedRail:
    """Static equilibrium of the rail in ``body_file`` on rail seats at ``seat_interfaces`` under ``loads``."""
    markers = {f"seat_{i}": {"at": f"rail.{name}"} for i, name in enumerate(seat_interfaces)}
    data = {
        "scenario": {"name": "rail_on_seats"},
        "bodies": {"rail": {"type": "flexible_ground", "file": str(body_file)}},
        "ground": {"markers": markers},
        "forces": {f"load_{i}": {"type": "load", "marker": f"rail.{ld.interface}", "force_N": list(ld.force_N),
                                 "torque_Nm": list(ld.torque_Nm), "frame": "global"} for i, ld in enumerate(loads)},
    }
    scn = scenario_from_dict(data, Path(body_file).parent, "rail_on_seats")
    base = scn.system
    spec = SeatElementSpec()
    parts = []
    for i, name in enumerate(seat_interfaces):
        try:
            ia, ib = base.marker_index[f"ground.seat_{i}"], base.marker_index[f"rail.{name}"]
        except KeyError:
            raise InputError(f"{body_file}: the rail body has no interface {name!r}") from None
        parts.append(add_rail_seat(spec, setup, ia, ib, i, label=name))
    q0, v0 = base.initial_state()
    ms0 = base.marker_states(q0, v0)
    seats = SeatForces(spec, setup.pad_table(), np.zeros(len(spec)), ())
    seats.m0 = seats.raw_measures(ms0)[0].copy()
    load_sets = [fs for fs in base.force_sets if fs.kind == "load"]
    stage1 = System(base.groups, [seats], base.constraints, np.zeros(3), "clamps installed")
    r1 = static_equilibrium(stage1, 0.0, q0, load_steps=load_steps, tol=tol)
    seats.commit(stage1.marker_states(r1.q, v0))
    seats.preload_scaled = False
    stage2 = System(base.groups, [seats, *load_sets], base.constraints, np.zeros(3), "loaded")
    r2 = static_equilibrium(stage2, 0.0, r1.q, load_steps=load_steps, tol=tol) if load_sets else r1
    return SolvedRail(stage2, q0, r1.q, r2.q, seats, tuple(parts), r1.iterations + r2.iterations)
