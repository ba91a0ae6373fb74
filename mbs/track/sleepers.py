"""Sleepers under the rail seats of a track section (study 5.8), and the ballast that holds them.

Two models (``[sleeper] model`` of mbs/track/recipes/track_sleepers.toml, ``--sleepers``):

``rigid``     one rigid body per rail seat (the sleeper half under the one modelled rail), held at
              its centre by a 6-DOF ballast bushing of a uniform bed under the half sleeper
              (:func:`uniform_bed`: vertical ``k_v``, longitudinal and lateral ``k_l``, roll and
              pitch ``k_v L^2 / 12`` and ``k_v w^2 / 12``, yaw ``k_l (L^2 + w^2) / 12``).
``flexible``  the whole B 70 sleeper as a reduced flexible body (``pipeline.py reduce sleeper``:
              interfaces ``rail_seat_1``, ``rail_seat_2`` and the soffit in patches ``base_1..m``)
              under **both** rails. The second (left) rail is the same rail body turned 180 deg
              about z, so that its seat j stands on sleeper n + 1 - j; its fastenings act along the
              axes of its own seats (x along the rail, y to its field side). Each soffit patch has
              a ballast bushing with 1/m of the sleeper's support: vertical ``2 k_v`` (both ends),
              lateral and longitudinal ``k_l``, rotations of a uniform bed under the patch
              (:func:`uniform_bed`, l the patch length along the sleeper).

In both, ``k_l`` is the lateral resistance of one whole sleeper. The frames: track frame of
docs/conventions.md (x along the track, y to the right, z down); the modelled (right) rail's centre
plane is y = 0, the sleeper's frame (meshes/sleeper_B70.toml: x along the sleeper, z down, z = 0 on
the soffit) turns by +90 deg about z into it. Rail cant (``cant``, ``[sleeper] rail_cant_1_in``):
each rail turns about its foot centre over the seat, heads towards the track centre, and its
seats' axes (the fastening elements' directions on the sleeper side) turn with it; the flexible
sleeper's rbe3 seat point averages its own inclined seat surface.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cadfem.errors import InputError
from cadfem.flexbody.io import interface_points
from mbs.track.sleeper_recipe import CANT_RANGE, SLEEPER_MODELS

#: the sleeper body's interfaces under the left / right rail (meshes/sleeper_B70.toml frame)
SEAT_LEFT, SEAT_RIGHT = "rail_seat_1", "rail_seat_2"
#: the sleeper frame in the track frame: x along the sleeper -> +y (to the right rail), y -> -x, z -> z
SLEEPER_AXES = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
LEFT_RAIL = "rail_left"
#: the left rail is the right rail's body turned half a turn about z
TURN = np.diag([-1.0, -1.0, 1.0])


def uniform_bed(k_vertical: float, k_horizontal: float, length_y: float, width_x: float) -> list[float]:
    """(6,) bushing stiffness about the centre of a uniform elastic bed under a length_y x width_x
    base [m] (y across the track or rail, x along it) with total vertical and horizontal
    stiffnesses [N/m]: x, y, z [N/m], then roll (about x) ``k_v l^2 / 12``, pitch ``k_v w^2 / 12``,
    yaw ``k_h (l^2 + w^2) / 12`` [N m/rad]."""
    ly, wx = length_y, width_x
    return [k_horizontal, k_horizontal, k_vertical, k_vertical * ly**2 / 12.0, k_vertical * wx**2 / 12.0,
            k_horizontal * (ly**2 + wx**2) / 12.0]


def cant_angle(n_cant: float) -> float:
    """The rail inclination 1:N as an angle [rad] (0: upright); N must be 0 or in CANT_RANGE."""
    lo, hi = CANT_RANGE
    if not (n_cant == 0.0 or lo <= n_cant <= hi):
        raise InputError(f"rail cant 1:{n_cant:g}: give 0 (upright) or N in {lo:g}..{hi:g} (1:N; B 70 seats: 40)")
    return float(np.arctan(1.0 / n_cant)) if n_cant else 0.0


def cant_axes(cant: float) -> np.ndarray:
    """(3, 3) axes of the right rail and its seats (columns x, y, z in the track frame) on seats
    inclined by ``cant`` [rad] (> 0: the head leans towards the track centre, -y): a rotation
    about x by -cant (docs/conventions.md, rail inclination)."""
    c, s = np.cos(cant), np.sin(cant)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def _axes_table(A: np.ndarray) -> dict[str, list[float]]:
    """A marker's ``z_axis`` / ``x_axis`` entries of the axes A (3, 3) (columns, in the body frame)."""
    return {"z_axis": A[:, 2].tolist(), "x_axis": A[:, 0].tolist()}


def rail_placement(rail_file: Path, A: np.ndarray, seat_at: np.ndarray, seat_body: np.ndarray) -> dict[str, Any]:
    """The scenario table of a rail body with axes A (3, 3) whose point seat_body (3,) (body frame)
    stands at seat_at (3,) (track frame) [m]."""
    return {"type": "flexible_ground", "file": str(rail_file), "position_m": (seat_at - A @ seat_body).tolist(),
            "rotation": {"matrix": A.tolist()}}


@dataclass(frozen=True)
class BallastPoint:
    """One ballast spring on a sleeper: its marker and translational stiffnesses [N/m] (x, y, z)."""

    marker: str
    k: tuple[float, float, float]


@dataclass(frozen=True)
class SleeperTrack:
    """The sleepers of a track section, ready for mbs.track.assembly.solve_rail_on_seats.

    seat_interfaces, seat_strips, supports : its arguments (right rail seats 1..n, then, flexible,
        the left rail's seats as ``rail_left.seat_j``)
    extra : the scenario tables of the sleepers, ballast and the left rail
    seat_markers : (n,) per sleeper, its marker under the right rail's seat (relative displacements)
    ballast : per sleeper, its ballast springs (vertical and lateral loads on the ballast)
    left_heads : per sleeper i, the left rail's head interface above it (None: one rail)
    """

    model: str
    seat_interfaces: list[str]
    seat_strips: list[list[str]] | None
    supports: list[str]
    extra: dict[str, Any]
    seat_markers: list[str]
    ballast: list[list[BallastPoint]]
    left_heads: list[str | None] = field(default_factory=list)


def sleeper_interfaces(body_file: Path) -> tuple[np.ndarray, np.ndarray, list[tuple[str, np.ndarray]]]:
    """(left seat point (3,), right seat point (3,), soffit patches [(name, point (3,))] along the
    sleeper) of a reduced sleeper body [m, sleeper frame]; errors name what is missing."""
    itf = interface_points(body_file)
    missing = [n for n in (SEAT_LEFT, SEAT_RIGHT) if n not in itf]
    base = sorted(((n, p) for n, p in itf.items() if n.startswith("base_") and n[5:].isdigit()),
                  key=lambda t: int(t[0][5:]))
    if missing or len(base) < 2:
        raise InputError(f"{body_file}: a flexible sleeper needs the interfaces {SEAT_LEFT}, {SEAT_RIGHT} and "
                         f"base_1..base_m (m >= 2; `pipeline.py reduce sleeper --interfaces all`); it has "
                         f"{', '.join(itf) or 'none'}")
    return itf[SEAT_LEFT], itf[SEAT_RIGHT], base


def _rigid(x: np.ndarray, k_lat: np.ndarray, rec: dict[str, Any], foot_z: float, seats: list[str],
           strips: list[list[str]] | None, rail_file: Path, cant: float) -> SleeperTrack:
    sl, bal = rec["sleeper"], rec["ballast"]
    h = float(sl["height_m"])
    kv, L, w = float(bal["vertical_N_per_m"]), float(bal["length_m"]), float(bal["width_m"])
    Ac = cant_axes(cant)
    foot = np.array([0.0, 0.0, foot_z])
    extra: dict[str, Any] = {"bodies": {"rail": rail_placement(rail_file, Ac, foot, foot)}, "ground": {"markers": {}},
                             "forces": {}}
    ballast = []
    for i in range(1, x.size + 1):
        centre = [float(x[i - 1]), 0.0, foot_z + 0.5 * h]
        extra["bodies"][f"sleeper_{i}"] = {
            "type": "rigid", "mass_kg": float(sl["mass_kg"]), "inertia_kg_m2": list(sl["inertia_kg_m2"]),
            "position_m": centre, "markers": {"seat": {"position_m": [0.0, 0.0, -0.5 * h], **_axes_table(Ac)}}}
        extra["ground"]["markers"][f"ballast_{i}"] = {"position_m": centre}
        kl = float(k_lat[i - 1])
        extra["forces"][f"ballast_{i}"] = {
            "type": "bushing", "a": f"ground.ballast_{i}", "b": f"sleeper_{i}.cm",
            "stiffness": uniform_bed(kv, kl, L, w)}
        ballast.append([BallastPoint(f"sleeper_{i}.cm", (kl, kl, kv))])
    sup = [f"sleeper_{i}.seat" for i in range(1, x.size + 1)]
    return SleeperTrack("rigid", seats, strips, sup, extra, list(sup), ballast, [None] * x.size)


def _flexible(x: np.ndarray, k_lat: np.ndarray, rec: dict[str, Any], foot_z: float, seats: list[str],
              strips: list[list[str]] | None, rail_file: Path, sleeper_file: Path, cant: float) -> SleeperTrack:
    n = x.size
    if np.abs((x + x[::-1]) - (x[0] + x[-1])).max() > 1e-6:
        raise InputError(f"{rail_file}: the rail seats are not symmetric about the middle, so the same body "
                         "cannot stand turned as the second rail")
    pl, pr, base = sleeper_interfaces(sleeper_file)
    A = SLEEPER_AXES
    gauge_y = float((A @ (pl - pr))[1])  # the left rail's centre plane (y < 0)
    if not gauge_y < 0.0 or abs(float((A @ (pl - pr))[2])) > 1e-6:
        raise InputError(f"{sleeper_file}: {SEAT_LEFT} must lie at the sleeper's low-x end, level with "
                         f"{SEAT_RIGHT} (reference points {pl.tolist()}, {pr.tolist()})")
    bal = rec["ballast"]
    m = len(base)
    xs = np.array([p[0] for _, p in base])
    lp = float(np.median(np.diff(xs)))  # patch length along the sleeper
    w = float(bal["width_m"])
    kz = 2.0 * float(bal["vertical_N_per_m"]) / m
    # the rails' (and their seats') axes in the track frame, and the seat markers' in the sleeper's
    Ar, Al = cant_axes(cant), TURN @ cant_axes(cant)
    right_axes, left_axes = _axes_table(A.T @ Ar), _axes_table(A.T @ Al)
    foot = np.array([0.0, 0.0, foot_z])
    extra: dict[str, Any] = {
        "bodies": {"rail": rail_placement(rail_file, Ar, foot, foot),
                   # left seat j (at x_j in its body) stands at x_(n+1-j) = x_1 + x_n - x_j
                   LEFT_RAIL: rail_placement(rail_file, Al, np.array([float(x[0] + x[-1]), gauge_y, foot_z]), foot)},
        "ground": {"markers": {}}, "forces": {}}
    ballast = []
    for i in range(1, n + 1):
        R0 = np.array([float(x[i - 1]), 0.0, foot_z]) - A @ pr
        extra["bodies"][f"sleeper_{i}"] = {
            "type": "flexible_ground", "file": str(sleeper_file), "position_m": R0.tolist(),
            "rotation": {"matrix": A.tolist()},
            "markers": {"rail_right": {"interface": SEAT_RIGHT, **right_axes},
                        "rail_left": {"interface": SEAT_LEFT, **left_axes}}}
        ky = float(k_lat[i - 1]) / m
        pts = []
        for name, p in base:
            g = f"ballast_{i}_{name}"
            extra["ground"]["markers"][g] = {"position_m": (R0 + A @ p).tolist()}
            extra["forces"][g] = {
                "type": "bushing", "a": f"ground.{g}", "b": f"sleeper_{i}.{name}",
                "stiffness": uniform_bed(kz, ky, lp, w)}
            pts.append(BallastPoint(f"sleeper_{i}.{name}", (ky, ky, kz)))
        ballast.append(pts)
    left = [f"{LEFT_RAIL}.{s}" for s in seats]
    left_strips = None if strips is None else [[f"{LEFT_RAIL}.{s}" for s in st] for st in strips]
    sup = [f"sleeper_{i}.rail_right" for i in range(1, n + 1)] + [f"sleeper_{n + 1 - j}.rail_left"
                                                                   for j in range(1, n + 1)]
    return SleeperTrack("flexible", seats + left, None if strips is None else strips + left_strips, sup, extra,
                        [f"sleeper_{i}.rail_right" for i in range(1, n + 1)], ballast,
                        [f"{LEFT_RAIL}.head_{n + 1 - i}" for i in range(1, n + 1)])


def sleeper_track(model: str, x: np.ndarray, k_lat: np.ndarray, rec: dict[str, Any], foot_z: float,
                  seats: list[str], strips: list[list[str]] | None, rail_file: Path,
                  sleeper_file: Path | None = None, cant: float = 0.0) -> SleeperTrack:
    """The sleepers under rail seats at x (n,) [m] with lateral ballast stiffness k_lat (n,) [N/m]
    per sleeper; rec the track_sleepers recipe; foot_z the rail foot's depth [m]; seats / strips the
    right rail's seat interfaces (and their foot strips); rail_file the rail body (the left rail's
    too); sleeper_file the reduced sleeper (flexible only); cant the rails' inclination on the
    seats [rad] (> 0: heads towards the track centre; the seats and fastenings incline with them)."""
    if model not in SLEEPER_MODELS:
        raise InputError(f"sleeper model {model!r}; valid: {', '.join(SLEEPER_MODELS)}")
    if model == "rigid":
        return _rigid(x, k_lat, rec, foot_z, seats, strips, Path(rail_file), cant)
    if sleeper_file is None:
        raise InputError("flexible sleepers need a reduced sleeper body file")
    return _flexible(x, k_lat, rec, foot_z, seats, strips, Path(rail_file), Path(sleeper_file), cant)


def ballast_loads(track: SleeperTrack, sol: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertical (n,) [N], lateral (n,) [N], mean lateral displacement (n,) [m]) of the ballast under
    every sleeper at the solution ``sol`` (a SolvedRail): its springs' forces, + down / + right."""
    V, H, u = (np.zeros(len(track.ballast)) for _ in range(3))
    for i, pts in enumerate(track.ballast):
        d = np.array([sol.point_displacement(p.marker, (0.0, 0.0, 0.0)) for p in pts])
        k = np.array([p.k for p in pts])
        V[i], H[i], u[i] = float(np.sum(k[:, 2] * d[:, 2])), float(np.sum(k[:, 1] * d[:, 1])), float(d[:, 1].mean())
    return V, H, u
