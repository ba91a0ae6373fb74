"""Scenario ``[forces.*]`` and ``[joints.*]`` tables -> force sets and constraint equations.

Elements of the same kind are merged into one batched set (one numpy evaluation for all the
bushings of a track, whatever the number of scenario entries); each entry keeps its element
range for the output histories. Tabulated springs form one set per entry (one table each).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cadfem.errors import InputError
from mbs.bodies.markers import MarkerStates
from mbs.forces.base import (
    Entry,
    ForceSet,
    relative_axis_measures,
    relative_rotation_measures,
)
from mbs.forces.bushing import Bushings
from mbs.forces.gap import Gaps
from mbs.forces.loads import Loads
from mbs.forces.spring import PointSprings
from mbs.forces.table import Table1D
from mbs.forces.time_functions import time_function
from mbs.joints.constraints import Constraints, Equation, Motion
from mbs.joints.types import JOINT_TYPES, joint_equations
from mbs.scenario.fields import Table

FORCE_TYPES = ("spring", "bushing", "gap", "load")


class MarkerLookup:
    """Resolves "body.marker" references to system marker indices, with helpful errors."""

    def __init__(self, marker_names: Sequence[str], body_names: Sequence[str]) -> None:
        self.index = {n: i for i, n in enumerate(marker_names)}
        self.bodies = list(body_names)
        self.names = list(marker_names)

    def __call__(self, ref: str, where: str) -> int:
        if not isinstance(ref, str) or "." not in ref:
            raise InputError(f"{where}: marker reference {ref!r} must be 'body.marker' (e.g. 'ground.origin')")
        if ref in self.index:
            return self.index[ref]
        body = ref.split(".", 1)[0]
        if body not in self.bodies:
            raise InputError(f"{where}: unknown body {body!r} in {ref!r}; bodies: {', '.join(self.bodies)}")
        own = [n.split(".", 1)[1] for n in self.names if n.split(".", 1)[0] == body]
        raise InputError(f"{where}: unknown marker {ref!r}; markers of {body!r}: {', '.join(own)}")


def _pairs(t: Table, lookup: MarkerLookup) -> tuple[list[int], list[int]]:
    a, b = t.strings("a"), t.strings("b")
    if len(a) == 1 and len(b) > 1:
        a = a * len(b)
    if len(b) == 1 and len(a) > 1:
        b = b * len(a)
    if len(a) != len(b):
        raise InputError(f"{t.where}: a and b must list the same number of markers ({len(a)} != {len(b)})")
    ia = [lookup(r, f"{t.where} a") for r in a]
    ib = [lookup(r, f"{t.where} b") for r in b]
    for x, y, r in zip(ia, ib, a):
        if x == y:
            raise InputError(f"{t.where}: an element connects marker {r!r} to itself")
    return ia, ib


def _six(t: Table, key: str) -> np.ndarray:
    """(6, 6) from 6 diagonal values or a 6x6 matrix (default zeros)."""
    if key not in t:
        return np.zeros((6, 6))
    a = t.array(key)
    if a.shape == (6,):
        return np.diag(a)
    if a.shape != (6, 6):
        raise t.err(key, f"give 6 values (x y z rx ry rz) or a 6x6 matrix, got shape {a.shape}")
    return a


def _table(t: Table, key: str, xkey: str) -> Table1D | None:
    sub = t.sub(key)
    if sub is None:
        return None
    sub.check_keys((xkey, "force_N"))
    return Table1D.make(sub.array(xkey), sub.array("force_N"), sub.where)


def build_force_sets(forces: Mapping[str, Any], where: str, lookup: MarkerLookup, ms0: MarkerStates
                     ) -> list[ForceSet]:
    """Force sets from the [forces.*] tables; ms0 are the initial marker states (default free
    lengths and bushing offsets)."""
    springs: dict[str, list[Any]] = {"ia": [], "ib": [], "k": [], "c": [], "l0": [], "F0": [], "entries": []}
    bush: dict[str, list[Any]] = {"ia": [], "ib": [], "K": [], "C": [], "F0": [], "m0": [], "R0": [], "entries": []}
    gaps: dict[str, list[Any]] = {"ia": [], "ib": [], "axis": [], "sign": [], "g0": [], "k": [], "e": [], "c": [],
                                  "entries": []}
    loads: dict[str, list[Any]] = {"ia": [], "F": [], "T": [], "local": [], "f": [], "entries": []}
    sets: list[ForceSet] = []
    for name, spec in forces.items():
        t = Table(spec, f"{where} [forces.{name}]")
        kind = t.str("type", choices=FORCE_TYPES)
        if kind == "load":
            t.check_keys(("type", "marker", "force_N", "torque_Nm", "frame", "time"))
            refs = t.strings("marker")
            idx = [lookup(r, f"{t.where} marker") for r in refs]
            n0 = len(loads["ia"])
            F, T = t.array("force_N", (3,), [0, 0, 0]), t.array("torque_Nm", (3,), [0, 0, 0])
            f = time_function(t.raw("time"), f"{t.where} time")
            local = t.str("frame", "global", ("global", "marker")) == "marker"
            for i in idx:
                loads["ia"].append(i)
                loads["F"].append(F)
                loads["T"].append(T)
                loads["local"].append(local)
                loads["f"].append(f)
            loads["entries"].append(Entry(name, slice(n0, n0 + len(idx)), tuple(refs)))
            continue
        ia, ib = _pairs(t, lookup)
        n = len(ia)
        labels = tuple(f"{lookup.names[x]}-{lookup.names[y]}" for x, y in zip(ia, ib))
        if kind == "spring":
            t.check_keys(("type", "a", "b", "stiffness_N_m", "damping_Ns_m", "free_length_m", "preload_N",
                          "force_table", "damping_table"))
            d0 = np.linalg.norm(ms0.pos[ib] - ms0.pos[ia], axis=1)
            l0 = np.full(n, t.float("free_length_m", nonneg=True)) if "free_length_m" in t else d0
            k = np.full(n, t.float("stiffness_N_m", 0.0))
            c = np.full(n, t.float("damping_Ns_m", 0.0, nonneg=True))
            F0 = np.full(n, t.float("preload_N", 0.0))
            ft = _table(t, "force_table", "deflection_m")
            dt = _table(t, "damping_table", "velocity_m_s")
            if ft is None and dt is None:
                n0 = len(springs["ia"])
                for key, val in (("ia", ia), ("ib", ib), ("k", k), ("c", c), ("l0", l0), ("F0", F0)):
                    springs[key].extend(list(val))
                springs["entries"].append(Entry(name, slice(n0, n0 + n), labels))
            else:
                sets.append(PointSprings(ia, ib, k, c, l0, F0, [Entry(name, slice(0, n), labels)], ft, dt))
        elif kind == "bushing":
            t.check_keys(("type", "a", "b", "stiffness", "damping", "preload", "offset"))
            K, C = _six(t, "stiffness"), _six(t, "damping")
            if np.abs(K - K.T).max() > 1e-12 * max(np.abs(K).max(), 1e-300):
                raise t.err("stiffness", "the 6x6 stiffness must be symmetric (a potential)")
            F0 = t.array("preload", (6,), [0.0] * 6)
            if "offset" in t:
                m0 = np.tile(t.array("offset", (6,)), (n, 1))
                R0 = np.tile(np.eye(3), (n, 1, 1))
            else:
                ia_a, ib_a = np.array(ia), np.array(ib)
                # the rest relative rotation: rotations are measured from it (zero at the start)
                R0 = np.einsum("nci,ncj->nij", ms0.axes[ia_a], ms0.axes[ib_a])
                mt = relative_axis_measures(ms0, ia_a, ib_a, np.arange(3))[0]
                mr = relative_rotation_measures(ms0, ia_a, ib_a, R0)[0]
                m0 = np.concatenate([mt, mr], axis=1)
            n0 = len(bush["ia"])
            bush["ia"] += ia
            bush["ib"] += ib
            bush["K"] += [K] * n
            bush["C"] += [C] * n
            bush["F0"] += [F0] * n
            bush["m0"] += list(m0)
            bush["R0"] += list(R0)
            bush["entries"].append(Entry(name, slice(n0, n0 + n), labels))
        else:  # gap
            t.check_keys(("type", "a", "b", "normal", "offset_m", "stiffness", "exponent", "damping"))
            normal = t.str("normal", "+z", ("+x", "-x", "+y", "-y", "+z", "-z", "x", "y", "z"))
            sign = -1.0 if normal.startswith("-") else 1.0
            n0 = len(gaps["ia"])
            gaps["ia"] += ia
            gaps["ib"] += ib
            gaps["axis"] += ["xyz".index(normal[-1])] * n
            gaps["sign"] += [sign] * n
            gaps["g0"] += [t.float("offset_m", 0.0)] * n
            gaps["k"] += [t.float("stiffness", positive=True)] * n
            gaps["e"] += [t.float("exponent", 1.0, lo=1.0, hi=3.0)] * n
            gaps["c"] += [t.float("damping", 0.0, nonneg=True)] * n
            gaps["entries"].append(Entry(name, slice(n0, n0 + n), labels))
    if springs["ia"]:
        sets.insert(0, PointSprings(springs["ia"], springs["ib"], springs["k"], springs["c"], springs["l0"],
                                    springs["F0"], springs["entries"]))
    if bush["ia"]:
        sets.append(Bushings(bush["ia"], bush["ib"], np.array(bush["K"]), np.array(bush["C"]), np.array(bush["F0"]),
                             np.array(bush["m0"]), bush["entries"], np.array(bush["R0"])))
    if gaps["ia"]:
        sets.append(Gaps(gaps["ia"], gaps["ib"], gaps["axis"], gaps["sign"], gaps["g0"], gaps["k"], gaps["e"],
                         gaps["c"], gaps["entries"]))
    if loads["ia"]:
        sets.append(Loads(loads["ia"], np.array(loads["F"]), np.array(loads["T"]), np.array(loads["local"]),
                          loads["f"], loads["entries"]))
    return sets


def build_constraints(joints: Mapping[str, Any], where: str, lookup: MarkerLookup) -> Constraints:
    """Constraint equations from the [joints.*] tables."""
    eqs: list[Equation] = []
    motions: list[Motion] = []
    for name, spec in joints.items():
        t = Table(spec, f"{where} [joints.{name}]")
        kind = t.str("type", choices=JOINT_TYPES)
        allowed = ("type", "a", "b") + (("motion", "dofs") if kind == "prescribed" else ())
        t.check_keys(allowed)
        ia = lookup(t.str("a"), f"{t.where} a")
        ib = lookup(t.str("b"), f"{t.where} b")
        if ia == ib:
            raise InputError(f"{t.where}: a joint needs two different markers")
        motion = -1
        dofs = None
        if kind == "prescribed":
            m = t.sub("motion")
            if m is None:
                m = Table({}, f"{t.where[:-1]}.motion]")
            m.check_keys(("offset_m", "time", "angle_deg", "angle_time"))
            motions.append(Motion(m.array("offset_m", (3,), [0, 0, 0]), time_function(m.raw("time"), f"{m.where} time"),
                                  math.radians(m.float("angle_deg", 0.0)),
                                  time_function(m.raw("angle_time"), f"{m.where} angle_time")))
            motion = len(motions) - 1
            dofs = t.strings("dofs") if "dofs" in t else None
        eqs += joint_equations(name, kind, ia, ib, motion=motion, dofs=dofs)
    return Constraints(eqs, motions)
