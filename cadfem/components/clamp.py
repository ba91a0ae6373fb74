"""Tension clamp (kind ``"clamp"``): a circular wire swept along a W-clamp centre-line.

:func:`build_clamp` returns the mesh together with what the clamp analyses need: the
centre-line, the rail-foot and guide-plate seat planes through the lowest toe and loop nodes,
the washer (the screw axis and the plane of the washer face) and the node sets of the toes,
loops, seats, washer patch and middle bend. :func:`build` is the registry entry
(``build(recipe) -> (HexMesh, None)``).

Node sets (indices into the mesh):
``surface`` every node on the wire surface; ``toe_1`` / ``toe_2`` surface nodes within
``toe_contact_length_m`` of each wire end (rail-foot contact candidates), ``toes`` both;
``loop_1`` / ``loop_2`` surface nodes of the rear loops; ``seat_1`` / ``seat_2`` the loop's
bottom line (at every station - element faces and hex20 mid-stations - of the whole elements
of the loop region, the surface node lowest down): the candidates of the guide-plate seat,
each with its tributary length along the wire in ``ClampModel.seat_weights``;
``loop_pins`` loop nodes within ``seat_pin_height_m`` of the seat (kept for reference);
``washer`` surface nodes of the middle bend inside the washer's annulus around the screw axis
(the washer contact candidates); ``middle_bend`` the topmost surface node of the middle-bend
apex (the plane of symmetry): the point whose deflection is reported.

The screw axis is the vertical through the centre of the middle-bend U (the mean centre of the
two arcs that meet at the apex): the sleeper screw passes through the U, and its washer presses
the U down (docs/components.md, "Tension clamps").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from cadfem.errors import InputError
from cadfem.geometry.clamp_centerlines import (
    ClampCenterline,
    clamp_centerline_from_geometry,
)
from cadfem.mesh.model import HexMesh
from cadfem.mesh.sweep import SweptMesh, sweep_mesh

_CORE = 0.5  # O-grid core half-width / radius


@dataclass(frozen=True)
class ClampModel:
    """A meshed clamp and its supports.

    recipe : the Recipe it was built from
    clamp : the ClampCenterline (wire diameter d, centre-line)
    swept : the SweptMesh (mesh, arc length and section position of every node)
    foot_point, foot_normal : (3,) a point [m] and the unit normal (out of the foot, upwards)
        of the rail-foot plane; it touches the lowest toe node
    seat_point, seat_normal : (3,) the same for the guide-plate seat under the loops
    seat_weights : name -> (k,) tributary lengths [m] of the nodes of ``seat_1`` / ``seat_2``
    screw_axis : (3,) a point of the screw axis (vertical, at the centre of the middle-bend U) [m]
    washer_point : (3,) a point of the washer face, touching the highest washer node [m]
    """

    recipe: Any
    clamp: ClampCenterline
    swept: SweptMesh
    foot_point: np.ndarray
    foot_normal: np.ndarray
    seat_point: np.ndarray
    seat_normal: np.ndarray
    seat_weights: dict[str, np.ndarray] | None = None
    screw_axis: np.ndarray | None = None
    washer_point: np.ndarray | None = None

    @property
    def mesh(self) -> HexMesh:
        return self.swept.mesh

    @property
    def nominal_deflection(self) -> float:
        """Installation deflection of the middle bend [m] (recipe)."""
        return float(self.recipe.geometry["nominal_deflection_m"])


def _number(geometry: dict[str, Any], key: str, where: str, default: float | None = None) -> float:
    if key not in geometry:
        if default is None:
            raise InputError(f"{where}: [geometry] needs {key!r}")
        return default
    try:
        v = float(geometry[key])
    except (TypeError, ValueError):
        raise InputError(f"{where}: [geometry] {key} must be a number, got {geometry[key]!r}") from None
    if not math.isfinite(v) or v < 0:
        raise InputError(f"{where}: [geometry] {key} must be a finite non-negative number, got {v!r}")
    return v


def section_divisions(diameter: float, size: float) -> tuple[int, int]:
    """O-grid divisions (n_core, n_ring) for a target element size [m] across a wire of
    diameter [m]: n_core quads per quarter circle, n_ring across the ring."""
    quarter = math.pi * diameter / 4.0
    n_core = max(2, math.ceil(quarter / size - 1e-9))
    n_ring = max(1, math.ceil(0.5 * diameter * (1.0 - _CORE) / size - 1e-9))
    return n_core, n_ring


def _lowest(nodes: np.ndarray, idx: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """The node of idx with the smallest height along ``normal``."""
    return nodes[idx[int(np.argmin(nodes[idx] @ normal))]]


def _seat_generatrix(swept: SweptMesh, on_surf: np.ndarray, lo: float, hi: float, order: int
                     ) -> tuple[np.ndarray, np.ndarray]:
    """The bottom generatrix of the wire between arc lengths lo and hi (whole elements only):
    node indices (k,) in increasing s and their tributary lengths (k,) [m]."""
    from cadfem.analyses.clamp_seat import tributary_lengths

    s, X = swept.s, swept.mesh.nodes
    faces = np.unique(swept.element_s)
    faces = faces[(faces >= lo - 1e-12) & (faces <= hi + 1e-12)]
    if faces.size < 2:
        return np.empty(0, dtype=np.int64), np.empty(0)
    st = faces if order == 1 else np.sort(np.concatenate([faces, 0.5 * (faces[:-1] + faces[1:])]))
    cand = on_surf
    chosen = []
    for sv in st:  # one station at a time (a few dozen)
        at = np.nonzero(cand & (np.abs(s - sv) < 1e-12))[0]
        chosen.append(at[int(np.argmax(X[at, 2]))])
    return np.array(chosen, dtype=np.int64), tributary_lengths(st, order)


def build_clamp(recipe: Any, *, wire_scale: float = 1.0, layer: float | None = None,
                size: float | None = None, order: int | None = None) -> ClampModel:
    """Mesh the clamp of ``recipe`` (kind ``clamp``) and locate its supports.

    wire_scale : factor on the wire diameter, same centre-line (the study's +15 % variant: 1.15)
    layer, size, order : override the recipe's mesh fields (element length along the wire [m],
        element size across the section [m], 1 hex8 / 2 hex20)
    """
    where = str(recipe.path)
    g = dict(recipe.geometry)
    clamp = clamp_centerline_from_geometry(g, recipe.name, where, wire_scale)
    slope = _number(g, "foot_slope", where, 0.0)
    toe_len = _number(g, "toe_contact_length_m", where)
    pin_h = _number(g, "seat_pin_height_m", where)
    _number(g, "nominal_deflection_m", where)
    lay = recipe.mesh.layer if layer is None else float(layer)
    sz = recipe.mesh.size if size is None else float(size)
    order = recipe.mesh.order if order is None else int(order)
    n_core, n_ring = section_divisions(clamp.wire_diameter, sz)
    swept = sweep_mesh(clamp.centerline, clamp.radius, layer=lay, order=order,
                       n_core=n_core, n_ring=n_ring, core=_CORE)
    mesh = swept.mesh
    s, X = swept.s, mesh.nodes
    L = clamp.length
    surface = mesh.node_sets["surface"]
    on_surf = np.zeros(mesh.n_nodes, dtype=bool)
    on_surf[surface] = True
    toe_1 = np.nonzero(on_surf & (s <= toe_len))[0]
    toe_2 = np.nonzero(on_surf & (s >= L - toe_len))[0]
    lo = clamp.corner_s["crest"][0]
    hi = clamp.corner_s["middle_bend"][0]
    # loop region: from the crest to the middle bend corner, restricted to the loop's half-way
    # points towards them, so the arm and the inner leg are not seat candidates
    a = 0.5 * (lo + clamp.corner_s["loop_outer"][0])
    b = 0.5 * (clamp.corner_s["loop_inner"][0] + hi)
    loop_1 = np.nonzero(on_surf & (s >= a) & (s <= b))[0]
    loop_2 = np.nonzero(on_surf & (s >= L - b) & (s <= L - a))[0]
    # the topmost surface node of the apex station (the plane of symmetry): the installation
    # deflection is applied there, as a point load that, like the screw head or the rib,
    # leaves the middle bend free to rotate
    cand = np.nonzero(on_surf & (np.abs(s - clamp.middle_s) <= 0.5 * lay + 1e-12))[0]
    cand = cand[np.abs(s[cand] - s[cand][np.argmin(np.abs(s[cand] - clamp.middle_s))]) < 1e-12]
    mbend = cand[[int(np.argmin(X[cand, 2]))]] if cand.size else cand
    if toe_1.size == 0 or loop_1.size == 0 or mbend.size == 0:
        raise InputError(f"{where}: toe, loop or middle-bend region holds no nodes; "
                         "check toe_contact_length_m and the mesh layer")
    foot_n = np.array([0.0, slope, -1.0]) / math.hypot(slope, 1.0)
    seat_n = np.array([0.0, 0.0, -1.0])
    foot_p = _lowest(X, np.concatenate([toe_1, toe_2]), foot_n)
    seat_p = _lowest(X, np.concatenate([loop_1, loop_2]), seat_n)
    loops = np.concatenate([loop_1, loop_2])
    pins = loops[(X[loops] - seat_p) @ seat_n <= pin_h]
    seat_1, w1 = _seat_generatrix(swept, on_surf, a, b, order)
    seat_2, w2 = _seat_generatrix(swept, on_surf, L - b, L - a, order)
    if seat_1.size == 0 or seat_2.size == 0:
        raise InputError(f"{where}: the loop region holds no whole element; refine the mesh layer")
    # the screw axis: the centre of the middle-bend U (the arcs meeting at the apex)
    centres = [p.center for p, s0, s1 in zip(clamp.centerline.pieces, clamp.centerline.breaks[:-1],
                                             clamp.centerline.breaks[1:])
               if hasattr(p, "center") and s0 - 1e-9 <= clamp.middle_s <= s1 + 1e-9]
    if not centres:
        raise InputError(f"{where}: the middle bend must be a bend (arc) at the apex")
    axis = np.mean(centres, axis=0)
    # washer annulus: the recipe's radii, by default the plan band of the U's wire
    apex = clamp.centerline.evaluate(np.array([clamp.middle_s]))[0][0]
    r_u = float(np.hypot(*(apex - axis)[:2]))
    r_out = _number(g, "washer_outer_radius_m", where, r_u + clamp.radius)
    r_in = _number(g, "washer_inner_radius_m", where, max(r_u - clamp.radius, 0.0))
    if not 0.0 <= r_in < r_out:
        raise InputError(f"{where}: [geometry] needs 0 <= washer_inner_radius_m < washer_outer_radius_m, "
                         f"got {r_in!r}, {r_out!r}")
    plan = np.hypot(X[:, 0] - axis[0], X[:, 1] - axis[1])
    half_u = clamp.middle_s - clamp.corner_s["middle_bend"][0]
    washer = np.nonzero(on_surf & (np.abs(s - clamp.middle_s) <= half_u + clamp.radius)
                        & (plan >= r_in) & (plan <= r_out))[0]
    if washer.size == 0:
        raise InputError(f"{where}: no middle-bend surface node lies under the washer "
                         f"(radii {r_in * 1e3:g}..{r_out * 1e3:g} mm around the screw axis)")
    washer_p = X[washer[int(np.argmin(X[washer, 2]))]].copy()
    mesh = mesh.with_node_sets(toe_1=toe_1, toe_2=toe_2, toes=np.concatenate([toe_1, toe_2]),
                               loop_1=loop_1, loop_2=loop_2, loop_pins=pins, seat_1=seat_1,
                               seat_2=seat_2, washer=washer, middle_bend=mbend)
    swept = SweptMesh(mesh, swept.s, swept.section, swept.element_s, swept.radius, swept.centerline)
    return ClampModel(recipe, clamp, swept, foot_p, foot_n, seat_p, seat_n,
                      {"seat_1": w1, "seat_2": w2}, axis, washer_p)


def build(recipe: Any) -> tuple[HexMesh, None]:
    """Registry entry: the clamp mesh (HexMesh with the node sets above), no section."""
    return build_clamp(recipe).mesh, None
