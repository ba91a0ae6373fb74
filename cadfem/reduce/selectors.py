"""Geometric node selectors of the recipe's ``[interfaces]`` table (docs/reduction.md).

A recipe names interface points under ``[interfaces.points.NAME]`` and groups them in
``[interfaces.sets]``; ``pipeline.py reduce COMPONENT --interfaces SET`` picks one set. A point
table holds the coupling and a selector:

``coupling``            ``"rbe2"`` | ``"rbe3"`` | ``"nodal"``
``node_set``            candidate nodes (a mesh node set; default every node)
``exclude_node_sets``   node sets removed from the candidates
``x_m`` / ``y_m`` / ``z_m``  per axis: a number (the plane through it, within ``tol_m``),
                        ``[lo, hi]`` (a slab), ``"min"`` / ``"max"`` (the extreme plane of
                        the candidates)
``near_m``              ``{point = [x, y, z], radius = r}``: nodes within r of a point
``line``                ``{axis = "x", at = [c1, c2]}``: per station along ``axis``, the one
                        candidate nearest to the line through (c1, c2) (the other two axes in
                        x, y, z order; numbers or "min" / "max")
``pattern``             ``{axis = "x", at_m = [...]}`` or ``{axis = "x", first_m, step_m}``,
                        with ``half_length_m``: one point per centre c, selecting
                        ``|coord - c| <= half_length``; a first/step pattern keeps every
                        centre whose patch lies inside the candidates' extent. Points are
                        named ``NAME_1``, ``NAME_2``, ...
``reference_m``         ``[x, y, z]``, each a number or ``"centroid"`` / ``"min"`` / ``"max"`` /
                        ``"mid"`` (halfway between min and max) of the selected nodes
                        (default: the centroid)
``weights``             rbe3 averaging weights: ``"area"`` (each node's tributary area on the
                        boundary faces the selection covers, so the reference point follows the
                        area-mean motion of the patch; the default for rbe3 where the selection
                        covers at least one complete boundary face) or ``"uniform"``
``tol_m``               plane / extreme tolerance [m] (default 1e-6)

A selector that matches no node is an error naming the recipe, the point and the selector.
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cadfem.errors import InputError
from cadfem.reduce.interfaces import KINDS, Interface, make_interface

AXES = {"x": 0, "y": 1, "z": 2}
POINT_KEYS = frozenset({
    "coupling", "node_set", "exclude_node_sets", "x_m", "y_m", "z_m", "near_m", "line",
    "pattern", "reference_m", "weights", "tol_m", "description",
})
DEFAULT_TOL = 1e-6


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise InputError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def _level(value: Any, coords: np.ndarray, where: str) -> float:
    """A number, or 'min' / 'max' of ``coords``."""
    if isinstance(value, str):
        if value == "min":
            return float(coords.min())
        if value == "max":
            return float(coords.max())
        raise InputError(f"{where} = {value!r}; valid: a number, 'min', 'max'")
    return _number(value, where)


def _axis(value: Any, where: str) -> int:
    if value not in AXES:
        raise InputError(f"{where} = {value!r}; valid: 'x', 'y', 'z'")
    return AXES[value]


def _candidates(spec: Mapping[str, Any], node_sets: Mapping[str, np.ndarray], n_nodes: int, where: str) -> np.ndarray:
    def get_set(name: Any) -> np.ndarray:
        if name == "all":
            return np.arange(n_nodes)
        if name not in node_sets:
            raise InputError(f"{where}: node set {name!r} does not exist; valid: all, {', '.join(sorted(node_sets))}")
        return np.asarray(node_sets[name], dtype=np.int64)

    cand = get_set(spec.get("node_set", "all"))
    excl = spec.get("exclude_node_sets", [])
    if isinstance(excl, str) or not isinstance(excl, Sequence):
        raise InputError(f"{where}: exclude_node_sets must be a list of node-set names, got {excl!r}")
    for name in excl:
        cand = np.setdiff1d(cand, get_set(name))
    return np.unique(cand)


def _axis_filter(spec: Mapping[str, Any], nodes: np.ndarray, cand: np.ndarray, tol: float, where: str) -> np.ndarray:
    keep = np.ones(cand.size, dtype=bool)
    for name, axis in AXES.items():
        key = f"{name}_m"
        if key not in spec:
            continue
        value = spec[key]
        c = nodes[cand, axis]
        if isinstance(value, Sequence) and not isinstance(value, str):
            if len(value) != 2:
                raise InputError(f"{where}: {key} = {value!r} must be [lo, hi]")
            lo, hi = (_number(v, f"{where}: {key}") for v in value)
            keep &= (c >= lo - tol) & (c <= hi + tol)
        else:
            keep &= np.abs(c - _level(value, c, f"{where}: {key}")) <= tol
    return cand[keep]


def _near_filter(spec: Mapping[str, Any], nodes: np.ndarray, cand: np.ndarray, where: str) -> np.ndarray:
    near = spec["near_m"]
    if not isinstance(near, Mapping) or "point" not in near or "radius" not in near:
        raise InputError(f"{where}: near_m must be {{point = [x, y, z], radius = r}}, got {near!r}")
    p = np.asarray([_number(v, f"{where}: near_m.point") for v in near["point"]])
    if p.shape != (3,):
        raise InputError(f"{where}: near_m.point must have 3 coordinates, got {near['point']!r}")
    r = _number(near["radius"], f"{where}: near_m.radius")
    return cand[np.linalg.norm(nodes[cand] - p, axis=1) <= r]


def _line_filter(spec: Mapping[str, Any], nodes: np.ndarray, cand: np.ndarray, tol: float, where: str) -> np.ndarray:
    line = spec["line"]
    if not isinstance(line, Mapping) or "axis" not in line or "at" not in line:
        raise InputError(f"{where}: line must be {{axis = 'x', at = [c1, c2]}}, got {line!r}")
    axis = _axis(line["axis"], f"{where}: line.axis")
    others = [a for a in range(3) if a != axis]
    at = line["at"]
    if not isinstance(at, Sequence) or isinstance(at, str) or len(at) != 2:
        raise InputError(f"{where}: line.at must list 2 coordinates (the axes other than {line['axis']!r})")
    if cand.size == 0:
        return cand
    centre = np.array([_level(v, nodes[cand, a], f"{where}: line.at") for v, a in zip(at, others)])
    dist = np.linalg.norm(nodes[cand][:, others] - centre, axis=1)
    station = np.round(nodes[cand, axis] / max(tol, 1e-12)).astype(np.int64)
    # nearest candidate per station: sort by (station, distance), keep the first of each station
    order = np.lexsort((dist, station))
    first = np.ones(order.size, dtype=bool)
    first[1:] = station[order][1:] != station[order][:-1]
    return np.sort(cand[order[first]])


def _pattern_centres(pattern: Mapping[str, Any], lo: float, hi: float, tol: float, where: str) -> tuple[int, list[float], float]:
    axis = _axis(pattern.get("axis"), f"{where}: pattern.axis")
    half = _number(pattern.get("half_length_m"), f"{where}: pattern.half_length_m")
    if half < 0.0:
        raise InputError(f"{where}: pattern.half_length_m must be >= 0, got {half}")
    if "at_m" in pattern:
        at = pattern["at_m"]
        if isinstance(at, str) or not isinstance(at, Sequence) or not at:
            raise InputError(f"{where}: pattern.at_m must be a non-empty list of positions [m]")
        return axis, [_number(v, f"{where}: pattern.at_m") for v in at], half
    if "first_m" not in pattern or "step_m" not in pattern:
        raise InputError(f"{where}: pattern needs at_m = [...] or first_m and step_m")
    first = _number(pattern["first_m"], f"{where}: pattern.first_m")
    step = _number(pattern["step_m"], f"{where}: pattern.step_m")
    if step <= 0.0:
        raise InputError(f"{where}: pattern.step_m must be > 0, got {step}")
    centres = []
    c = first
    while c + half <= hi + tol:
        if c - half >= lo - tol:
            centres.append(c)
        c += step
    return axis, centres, half


def _reference(spec: Mapping[str, Any], xyz: np.ndarray, weights: np.ndarray, where: str) -> np.ndarray:
    ref = spec.get("reference_m", ["centroid"] * 3)
    if isinstance(ref, str) or not isinstance(ref, Sequence) or len(ref) != 3:
        raise InputError(f"{where}: reference_m must list 3 entries (numbers, 'centroid', 'min', 'max', 'mid')")
    centroid = (weights[:, None] * xyz).sum(axis=0) / weights.sum()
    out = np.empty(3)
    for a, v in enumerate(ref):
        if v == "centroid":
            out[a] = centroid[a]
        elif v == "mid":
            out[a] = 0.5 * (xyz[:, a].min() + xyz[:, a].max())
        elif isinstance(v, str) and v not in ("min", "max"):
            raise InputError(f"{where}: reference_m[{a}] = {v!r}; valid: a number, 'centroid', 'min', 'max', 'mid'")
        else:
            out[a] = _level(v, xyz[:, a], f"{where}: reference_m[{a}]")
    return out


#: selected node indices (k,) -> their tributary areas (k,) [m^2], or None if they cover no face
AreaWeights = Callable[[np.ndarray], "np.ndarray | None"]


def _weights(spec: Mapping[str, Any], kind: str, sel: np.ndarray, area_weights: AreaWeights | None,
             where: str) -> np.ndarray:
    """rbe3 averaging weights of the selected nodes (module docstring, ``weights``)."""
    mode = spec.get("weights", "area" if kind == "rbe3" else "uniform")
    if mode not in ("area", "uniform"):
        raise InputError(f"{where}: weights = {mode!r}; valid: 'area', 'uniform'")
    if mode == "uniform" or kind != "rbe3":
        return np.ones(sel.size)
    w = area_weights(sel) if area_weights is not None else None
    if w is None or not np.all(w > 0.0):
        if "weights" in spec:
            raise InputError(f"{where}: weights = 'area' needs nodes that cover complete boundary faces "
                             "(every selected node on one); use weights = 'uniform'")
        return np.ones(sel.size)  # a line or scattered nodes: no faces to weigh by
    return w


def select_points(name: str, spec: Mapping[str, Any], nodes: np.ndarray,
                  node_sets: Mapping[str, np.ndarray], where: str = "",
                  area_weights: AreaWeights | None = None) -> list[Interface]:
    """The interface(s) of one ``[interfaces.points.NAME]`` table.

    nodes : (n_nodes, 3) mesh coordinates [m]; node_sets : the mesh's named node sets;
    area_weights : tributary areas of selected nodes (for rbe3 ``weights = "area"``).
    Returns one Interface, or one per pattern centre (``NAME_1``, ``NAME_2``, ...).
    """
    here = f"{where}: [interfaces.points.{name}]" if where else f"[interfaces.points.{name}]"
    if not isinstance(spec, Mapping):
        raise InputError(f"{here} must be a table")
    unknown = sorted(set(spec) - POINT_KEYS)
    if unknown:
        raise InputError(f"{here}: unknown field(s) {', '.join(unknown)}; valid: {', '.join(sorted(POINT_KEYS))}")
    kind = spec.get("coupling")
    if kind not in KINDS:
        raise InputError(f"{here}: coupling = {kind!r}; valid: {', '.join(KINDS)}")
    tol = _number(spec.get("tol_m", DEFAULT_TOL), f"{here}: tol_m")
    cand = _candidates(spec, node_sets, len(nodes), here)
    extent = (nodes[cand].min(axis=0), nodes[cand].max(axis=0)) if cand.size else (np.zeros(3), np.zeros(3))
    cand = _axis_filter(spec, nodes, cand, tol, here)
    if "near_m" in spec:
        cand = _near_filter(spec, nodes, cand, here)
    groups: list[tuple[str, np.ndarray]]
    if "pattern" in spec:
        pattern = spec["pattern"]
        if not isinstance(pattern, Mapping):
            raise InputError(f"{here}: pattern must be a table")
        axis, centres, half = _pattern_centres(pattern, float(extent[0][_axis(pattern.get('axis'), here)]),
                                               float(extent[1][_axis(pattern.get('axis'), here)]), tol, here)
        if not centres:
            raise InputError(f"{here}: pattern {dict(pattern)!r} places no patch inside the body")
        groups = [(f"{name}_{i + 1}", cand[np.abs(nodes[cand, axis] - c) <= half + tol]) for i, c in enumerate(centres)]
    else:
        groups = [(name, cand)]
    out = []
    for point, sel in groups:
        if "line" in spec:
            sel = _line_filter(spec, nodes, sel, tol, here)
        if sel.size == 0:
            shown = {k: v for k, v in spec.items() if k not in ("coupling", "description")}
            raise InputError(f"{here}: interface {point!r} selects no node (selector {shown!r})")
        w = _weights(spec, kind, sel, area_weights, f"{here} {point!r}")
        ref = _reference(spec, nodes[sel], w, here) if kind != "nodal" else None
        out.append(make_interface(point, kind, nodes, sel, w, ref))
    return out


def interface_sets(raw: Mapping[str, Any], where: str = "") -> dict[str, list[str]]:
    """``[interfaces.sets]`` of a recipe: set name -> list of point names (may be empty)."""
    table = raw.get("interfaces")
    if table is None:
        return {}
    sets = table.get("sets", {})
    if not isinstance(sets, Mapping):
        raise InputError(f"{where}: [interfaces.sets] must be a table of lists")
    out = {}
    for k, v in sets.items():
        if isinstance(v, str) or not isinstance(v, Sequence) or not all(isinstance(s, str) for s in v):
            raise InputError(f"{where}: [interfaces.sets] {k} must be a list of point names, got {v!r}")
        out[str(k)] = [str(s) for s in v]
    return out


#: default [interfaces] tables by component kind (for recipes without one)
DEFAULTS_FILE = Path(__file__).with_name("default_interfaces.toml")


def interface_table(raw: Mapping[str, Any]) -> Mapping[str, Any] | None:
    """The recipe's ``[interfaces]`` table, else the default of its component kind, else None."""
    if "interfaces" in raw:
        return raw["interfaces"]
    kind = raw.get("component", {}).get("kind") if isinstance(raw.get("component"), Mapping) else None
    defaults = tomllib.loads(DEFAULTS_FILE.read_text(encoding="utf-8"))
    return defaults.get(str(kind)) if kind is not None else None


def interfaces_from_recipe(raw: Mapping[str, Any], selection: str, nodes: np.ndarray,
                           node_sets: Mapping[str, np.ndarray], where: str = "",
                           area_weights: AreaWeights | None = None) -> tuple[Interface, ...]:
    """Resolve ``selection`` (a set name, a point name, or a comma-separated list) to interfaces.

    raw : the recipe's parsed TOML (``Recipe.raw``); nodes (n_nodes, 3) [m]; node_sets by name.
    A recipe without ``[interfaces]`` uses the default table of its component kind
    (``default_interfaces.toml``).
    """
    table = interface_table(raw)
    if not isinstance(table, Mapping) or not isinstance(table.get("points"), Mapping):
        raise InputError(f"{where}: the recipe has no [interfaces.points] table (docs/reduction.md)")
    points = table["points"]
    sets = interface_sets({"interfaces": table}, where)
    names: list[str] = []
    for token in [t.strip() for t in str(selection).split(",") if t.strip()]:
        if token in sets:
            names.extend(sets[token])
        elif token in points:
            names.append(token)
        else:
            valid = sorted(set(sets) | set(points))
            raise InputError(f"{where}: unknown interface set or point {token!r}; valid: {', '.join(valid)}")
    if not names:
        raise InputError(f"{where}: interface selection {selection!r} names no point")
    out: list[Interface] = []
    seen: set[str] = set()
    for name in names:
        if name in seen:
            continue
        seen.add(name)
        if name not in points:
            raise InputError(f"{where}: [interfaces.sets] refers to point {name!r}, which [interfaces.points] lacks")
        out.extend(select_points(name, points[name], nodes, node_sets, where, area_weights))
    return tuple(out)
