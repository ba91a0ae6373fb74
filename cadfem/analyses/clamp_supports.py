"""Boundary conditions of an installed tension clamp (the ``[supports]`` table of a clamp recipe).

Default (``seat = "bonded"``, ``load = "washer"``), following the study's model (section 5.2,
Tables 7 and 8) as far as the clamp alone allows:

- rail foot: the toes (node set ``toes``) bear on the 1:14 foot plane through unilateral
  contact (penalty ``penalty_factor * E * layer`` per node, augmented Lagrange to
  ``contact_tolerance_m``) with Coulomb friction ``toe_friction`` (Table 8: 0.1; elastic stick
  of FRICTION_STIFFNESS_RATIO x the penalty per node). The foot is a rigid plane that sinks
  into its rail pad (``rail_pad``, the tabulated characteristic of cadfem.data.rail_pads) under
  the vertical force of the ``clamps_per_rail_seat`` clamps of a rail seat (both clamps load
  the same pad); ``rail_pad = "none"``: a rigid foot;
- guide-plate seats, ``"bonded"``: each loop lies in a groove moulded to it; the nodes of its
  bottom line (``seat_1``, ``seat_2``) that lie within ``seat_bond_gap_m`` of the seat plane
  as made are bonded to the plastic (Table 8: clamp / guide plate "bonded") by bilateral
  springs (cadfem.fe.contact.NodeSprings): per unit length of wire the stiffness of the
  guide-plate plastic (``seat_E_Pa``, ``seat_nu``) computed by the FE model of
  :mod:`cadfem.analyses.clamp_seat` (a layer of ``seat_thickness_m`` under a strip of
  ``seat_contact_width_m``: normal, and the mean of across and along for both tangential
  directions), times each node's tributary length. The loop can roll and twist in its groove
  against the plastic's elasticity; the bonded stretch is found on the exact centre-line, so
  the total spring (k' times the bonded length) converges with the mesh (its nodes resolve
  the stretch to a node spacing);
- ``"elastic"``: the same foundation, but unilateral in the normal direction and tied
  tangentially only while in contact, under the whole bottom line. With the reconstructed
  Skl 14 the loop then touches its seat at a single node and the seat's stiffness is k' times
  that node's tributary length: mesh-dependent (kept for comparison);
- washer: the sleeper screw's washer, a rigid horizontal plane over the middle bend, moves
  down by the installation deflection and presses the middle bend through unilateral
  frictionless contact on the washer patch (node set ``washer``); the middle bend is free to
  tilt and its contact patch forms by itself (with the reconstructed centre-line the U's top
  is a single apex: one node carries the washer).

Variants (for comparison with the first implementation): ``seat = "rigid"`` (a rigid seat plane
under the loops, the loop nodes next to it held horizontally: ``loop_pins``) and
``load = "point"`` (the deflection prescribed at the single top node of the apex).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np

from cadfem.components.clamp import ClampModel
from cadfem.errors import InputError
from cadfem.fe.constraints import node_dofs
from cadfem.fe.contact import (
    NodeSprings,
    ObstacleSupport,
    PlaneContact,
    penalty_stiffness,
)
from cadfem.fe.material import IsotropicMaterial

SEATS = ("bonded", "elastic", "rigid")
#: tangential stick stiffness of the toe friction per node, as a fraction of the normal penalty
#: (2-4e8 N/m per node for the 4-8 mm layers: the order of Mindlin's tangential stiffness
#: 8 G a / (2 - nu) of a ~1 mm steel-on-steel contact; a penalty-stiff stick would leave a
#: stick zone of picometres, which Newton cannot resolve)
FRICTION_STIFFNESS_RATIO = 0.01
LOADS = ("washer", "point")


@dataclass(frozen=True)
class SupportSpec:
    """The clamp's boundary conditions (module docstring); lengths [m], moduli [Pa].

    toe_friction : Coulomb coefficient toes / rail foot (0: frictionless)
    rail_pad : rail pad under the foot (cadfem.data.rail_pads name) or None (rigid foot)
    clamps_per_rail_seat : clamps pressing the same pad (2)
    seat : ``"bonded"`` (the loop bonded into its groove: bilateral foundation springs),
        ``"elastic"`` (unilateral foundation under the loop's bottom line) or ``"rigid"`` (rigid
        plane + pinned loop nodes)
    seat_E, seat_nu : guide-plate plastic; seat_thickness, seat_contact_width : its layer and
        the wire's footprint (cadfem.analyses.clamp_seat)
    seat_bond_gap : the groove holds the loop's bottom line where it lies within this height
        of the seat plane as made [m] (``"bonded"``)
    load : ``"washer"`` (rigid washer through contact) or ``"point"`` (apex node prescribed)
    penalty_factor : contact penalty per node = factor * E * layer; contact_tolerance [m]
    """

    toe_friction: float = 0.1
    rail_pad: str | None = "Zw700"
    clamps_per_rail_seat: int = 2
    seat: str = "bonded"
    seat_E: float = 12.0e9
    seat_nu: float = 0.4
    seat_thickness: float = 0.018
    seat_contact_width: float = 0.0065
    seat_bond_gap: float = 0.001
    load: str = "washer"
    penalty_factor: float = 50.0
    contact_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        if self.seat not in SEATS:
            raise InputError(f"supports: seat must be one of {', '.join(SEATS)}, got {self.seat!r}")
        if self.load not in LOADS:
            raise InputError(f"supports: load must be one of {', '.join(LOADS)}, got {self.load!r}")
        for name in ("seat_E", "seat_thickness", "seat_contact_width", "seat_bond_gap", "penalty_factor",
                     "contact_tolerance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"supports: {name} must be a positive number, got {v!r}")
        if not (0.0 <= self.seat_nu < 0.5):
            raise InputError(f"supports: seat_nu must lie in [0, 0.5), got {self.seat_nu!r}")
        if not (math.isfinite(self.toe_friction) and self.toe_friction >= 0):
            raise InputError(f"supports: toe_friction must be >= 0, got {self.toe_friction!r}")
        if int(self.clamps_per_rail_seat) < 1:
            raise InputError(f"supports: clamps_per_rail_seat must be >= 1, got {self.clamps_per_rail_seat!r}")

    def with_changes(self, **changes: Any) -> SupportSpec:
        """A copy with fields replaced (None values ignored)."""
        return replace(self, **{k: v for k, v in changes.items() if v is not None})


_KEYS = {
    "toe_friction": "toe_friction", "rail_pad": "rail_pad", "clamps_per_rail_seat": "clamps_per_rail_seat",
    "seat": "seat", "seat_E": "seat_E_Pa", "seat_nu": "seat_nu", "seat_thickness": "seat_thickness_m",
    "seat_contact_width": "seat_contact_width_m", "seat_bond_gap": "seat_bond_gap_m", "load": "load",
}


def support_spec(recipe: Any) -> SupportSpec:
    """The SupportSpec of a clamp recipe: its ``[supports]`` table (defaults for missing fields)
    and ``penalty_factor`` / ``contact_tolerance_m`` of ``[analysis]``."""
    where = str(getattr(recipe, "path", "recipe"))
    raw: Mapping[str, Any] = getattr(recipe, "raw", {}) or {}
    table = dict(raw.get("supports", {}))
    unknown = sorted(set(table) - set(_KEYS.values()))
    if unknown:
        raise InputError(f"{where}: [supports] has unknown fields {', '.join(unknown)}; "
                         f"valid: {', '.join(sorted(_KEYS.values()))}")
    kw: dict[str, Any] = {}
    for field_name, key in _KEYS.items():
        if key in table:
            kw[field_name] = table[key]
    if "rail_pad" in kw and str(kw["rail_pad"]).lower() == "none":
        kw["rail_pad"] = None
    a = raw.get("analysis", {})
    kw["penalty_factor"] = float(a.get("penalty_factor", 50.0))
    kw["contact_tolerance"] = float(a.get("contact_tolerance_m", 1e-6))
    try:
        return SupportSpec(**kw)
    except TypeError as exc:
        raise InputError(f"{where}: [supports]: {exc}") from None
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


@lru_cache(maxsize=8)
def _seat_stiffness(E: float, nu: float, h: float, b: float):
    from cadfem.analyses.clamp_seat import seat_stiffness

    return seat_stiffness(IsotropicMaterial(E=E, nu=nu, rho=1.0, name="guide-plate seat"), h, b)


def seat_of(spec: SupportSpec):
    """The seat's SeatStiffness (FE computation, cached per material and layer)."""
    return _seat_stiffness(float(spec.seat_E), float(spec.seat_nu), float(spec.seat_thickness),
                           float(spec.seat_contact_width))


def _wire_bottom_gaps(cm: ClampModel):
    """s (k,) [m] -> (k,) height [m] of the exact wire's bottom above the guide-plate seat plane,
    from the centre-line (not from the mesh's polygonal section): the lowest point of a round
    wire of radius r with unit tangent t lies r sqrt(1 - (t . n)^2) from its centre along -n,
    n the seat normal; the seat plane touches the lowest of the loops' bottom points (its
    height on the wire's whole loop region, sampled finely)."""
    line, r, n = cm.clamp.centerline, cm.clamp.radius, np.asarray(cm.seat_normal, dtype=float)

    def bottom(s: np.ndarray) -> np.ndarray:
        p, t = line.evaluate(np.asarray(s, dtype=float))
        return p @ n - r * np.sqrt(np.clip(1.0 - (t @ n) ** 2, 0.0, 1.0))

    cand = np.concatenate([cm.swept.s[cm.mesh.node_sets[k]] for k in ("seat_1", "seat_2")])
    fine = np.linspace(cand.min(), cand.max(), 4001)
    ref = float(bottom(fine).min())
    return lambda s: bottom(s) - ref


@dataclass(frozen=True)
class ClampSupports:
    """Contacts and constraints of an installed clamp.

    contacts : PlaneContact objects: rail foot (both toes), guide-plate seat (both loops) and,
        with the washer load, the washer
    foot, seat, washer : their indices in ``contacts`` (washer None with the point load)
    toe_masks : (2,) bool masks over the foot contact's nodes: toe 1, toe 2
    seat_masks : (2,) bool masks over the seat contact's nodes: loop 1, loop 2
    prescribed_dofs : (k,) dofs with prescribed displacement; prescribed_values : (k,) their
        increments at load factor 1 [m]
    spec : the SupportSpec; seat_stiffness : the SeatStiffness (elastic seat) or None
    """

    contacts: tuple[PlaneContact, ...]
    foot: int
    seat: int
    washer: int | None
    toe_masks: tuple[np.ndarray, np.ndarray]
    seat_masks: tuple[np.ndarray, np.ndarray]
    prescribed_dofs: np.ndarray
    prescribed_values: np.ndarray
    spec: SupportSpec
    seat_stiffness: Any = None


def clamp_supports(cm: ClampModel, *, spec: SupportSpec | None = None, deflection: float = 0.0,
                   washer_offset: float = 0.0, foot_motion: Sequence[float] = (0.0, 0.0, 0.0),
                   stuck_toes: np.ndarray | None = None, toe_anchors: np.ndarray | None = None,
                   foot_offset: Sequence[float] = (0.0, 0.0, 0.0)) -> ClampSupports:
    """The contacts and constraints of clamp ``cm`` (module docstring).

    spec : SupportSpec (default: the recipe's)
    deflection : washer (or apex) travel downwards reached at load factor 1 [m]
    washer_offset : washer travel already made at load factor 0 [m] (continuing from a preload)
    foot_motion : (3,) rail-foot translation reached at load factor 1 [m]
    stuck_toes : (k,) bool over the foot contact's nodes: tied tangentially to the foot (no
        sliding); toe_anchors : (k, 3) their foot points [m] at load factor 0 (relative to the
        pad's deflection)
    foot_offset : (3,) translation of the rail-foot plane at load factor 0 [m] (a foot held
        where a preload on a pad left it: the pad's sink, with ``spec.rail_pad = None``)
    """
    spec = spec or support_spec(cm.recipe)
    mesh, X = cm.mesh, cm.mesh.nodes
    ns = mesh.node_sets
    E = cm.recipe.material.E
    k = penalty_stiffness(E, cm.recipe.mesh.layer, spec.penalty_factor)
    tol = spec.contact_tolerance
    toes = ns["toes"]
    support = None
    if spec.rail_pad is not None:
        from cadfem.data.rail_pads import rail_pad

        pad = rail_pad(spec.rail_pad)
        support = ObstacleSupport([0.0, 0.0, 1.0], lambda F, pad=pad: float(pad.deflection(F)),
                                  share=float(spec.clamps_per_rail_seat), name=f"rail pad {pad.name}")
    foot_p = np.asarray(cm.foot_point, dtype=float) + np.asarray(foot_offset, dtype=float)
    foot = PlaneContact(toes, foot_p, cm.foot_normal, k, motion=np.asarray(foot_motion, dtype=float),
                        stuck=stuck_toes, anchors=toe_anchors, tolerance=tol, name="rail foot / toes",
                        friction=spec.toe_friction, support=support,
                        friction_stiffness=FRICTION_STIFFNESS_RATIO * k)
    toe_masks = (np.isin(toes, ns["toe_1"]), np.isin(toes, ns["toe_2"]))
    pd, pv = [np.empty(0, dtype=np.int64)], [np.empty(0)]
    seat_k = None
    if spec.seat == "bonded":
        seat_k = seat_of(spec)
        nodes, weights = [], []
        gap_of = _wire_bottom_gaps(cm)
        for name in ("seat_1", "seat_2"):
            cand = ns[name]
            held = gap_of(cm.swept.s[cand]) <= spec.seat_bond_gap
            if not held.any():
                raise InputError(f"{cm.recipe.name}: no node of {name} lies within seat_bond_gap_m = "
                                 f"{spec.seat_bond_gap:g} m of the guide-plate seat")
            nodes.append(cand[held])
            weights.append(cm.seat_weights[name][held])
        seat_nodes = np.concatenate(nodes)
        w = np.concatenate(weights)
        seat = NodeSprings(seat_nodes, cm.seat_normal, seat_k.normal * w,
                           0.5 * (seat_k.across + seat_k.along) * w, name="guide-plate groove / loops (bonded)")
        seat_masks = (np.isin(seat_nodes, nodes[0]), np.isin(seat_nodes, nodes[1]))
    elif spec.seat == "elastic":
        seat_nodes = np.concatenate([ns["seat_1"], ns["seat_2"]])
        w = np.concatenate([cm.seat_weights["seat_1"], cm.seat_weights["seat_2"]])
        seat_k = seat_of(spec)
        low = seat_nodes[int(np.argmax(X[seat_nodes, 2]))]
        seat = PlaneContact(seat_nodes, X[low], cm.seat_normal, seat_k.normal * w, augmented=False,
                            tangential_penalty=0.5 * (seat_k.across + seat_k.along) * w,
                            friction=math.inf, tolerance=tol, name="guide-plate seat / loops")
        seat_masks = (np.isin(seat_nodes, ns["seat_1"]), np.isin(seat_nodes, ns["seat_2"]))
    else:
        loop_nodes = np.concatenate([ns["loop_1"], ns["loop_2"]])
        seat = PlaneContact(loop_nodes, cm.seat_point, cm.seat_normal, k, tolerance=tol,
                            name="guide-plate seat / loops (rigid)")
        seat_masks = (np.isin(loop_nodes, ns["loop_1"]), np.isin(loop_nodes, ns["loop_2"]))
        pins = node_dofs(ns["loop_pins"], "xy")
        pd.append(pins)
        pv.append(np.zeros(pins.size))
    contacts = [foot, seat]
    washer = None
    if spec.load == "washer":
        e = np.array([0.0, 0.0, 1.0])
        wc = PlaneContact(ns["washer"], cm.washer_point + washer_offset * e, e, k,
                          motion=deflection * e, tolerance=tol, name="washer / middle bend")
        contacts.append(wc)
        washer = 2
    else:
        load = node_dofs(ns["middle_bend"], "z")
        pd.append(load)
        pv.append(np.full(load.size, float(deflection)))
    return ClampSupports(tuple(contacts), 0, 1, washer, toe_masks, seat_masks,
                         np.concatenate(pd), np.concatenate(pv), spec, seat_k)
