"""Tension clamp preload: the clamp installed over the rail foot, the middle bend pushed down.

Set-up (study section 5.2 / 5.6: "a displacement is applied to the middle bend of the tension
clamp instead of using a predefined load"): the sleeper screw's washer, a rigid plane over the
middle bend, moves down by the deflection delta and presses the middle bend through contact;
the toes bear on the rail foot (unilateral contact, Coulomb friction 0.1, the foot sinking into
its rail pad); the loops rest on the elastic plastic of the angle guide plate
(:mod:`cadfem.analyses.clamp_supports`, the recipe's ``[supports]``).

The clamp force is the sum of the two toe forces (normal to the foot); the rail-seat force
counts the two clamps of a fastening. The deflection is applied as one continuation (nonlinear:
TL St Venant-Kirchhoff; linear: small strains, the same contacts) and the state is kept at
every curve point.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cadfem.analyses.clamp_supports import (
    ClampSupports,
    SupportSpec,
    clamp_supports,
    support_spec,
)
from cadfem.components.clamp import ClampModel
from cadfem.errors import InputError
from cadfem.fe.material import IsotropicMaterial
from cadfem.fe.nonlinear import (
    LinearElasticModel,
    NewtonOptions,
    NonlinearResult,
    TotalLagrangianSVK,
    solve_static_nonlinear,
    von_mises,
)

__all__ = ["ClampSupports", "PreloadPoint", "PreloadResult", "clamp_supports", "fe_model",
           "material_of", "preload_analysis", "support_spec"]


def material_of(cm: ClampModel) -> IsotropicMaterial:
    m = cm.recipe.material
    return IsotropicMaterial(E=m.E, nu=m.nu, rho=m.rho, name=m.name)


def fe_model(cm: ClampModel, kinematics: str) -> TotalLagrangianSVK:
    """The FE model of the clamp: ``"nonlinear"`` (TL SVK) or ``"linear"`` (small strains)."""
    if kinematics == "nonlinear":
        return TotalLagrangianSVK(cm.mesh, material_of(cm))
    if kinematics == "linear":
        return LinearElasticModel(cm.mesh, material_of(cm))
    raise InputError(f"kinematics must be 'nonlinear' or 'linear', got {kinematics!r}")


@dataclass(frozen=True)
class PreloadPoint:
    """The clamp at one middle-bend deflection: deflection (washer travel) [m], toe forces (2,)
    [N] (normal to the foot), seat forces (2,) [N] (normal), middle-bend force [N] (the load
    that holds it down), pad deflection [m] (the rail foot's settlement into its pad), toe
    friction forces (2,) [N] (tangential, magnitude of the sum per toe), washer penetration [m]
    (the largest penetration of a middle-bend node into the washer plane; 0 with the point
    load): the middle bend's own travel under the washer is the deflection less this."""

    deflection: float
    toe_forces: np.ndarray
    seat_forces: np.ndarray
    middle_bend_force: float
    pad_deflection: float = 0.0
    toe_friction: np.ndarray | None = None
    washer_penetration: float = 0.0

    @property
    def clamp_force(self) -> float:
        """Sum of the two toe forces of the clamp [N]."""
        return float(self.toe_forces.sum())


@dataclass(frozen=True)
class PreloadResult:
    """Outcome of :func:`preload_analysis`.

    clamp : ClampModel analysed; kinematics : ``"nonlinear"`` or ``"linear"``
    deflection : the requested middle-bend deflection [m]; at : the PreloadPoint there
    curve : PreloadPoint at every curve deflection (increasing, the requested one included)
    u : (n_dof,) displacements at the requested deflection [m]
    stress : (n_nodes, 6) nodal Cauchy stress there [Pa] (Voigt xx, yy, zz, yz, xz, xy)
    multipliers : contact multipliers there (for continuing from this state)
    solution : the NonlinearResult (steps, residuals); wall_s : solve time [s]
    spec : the SupportSpec of the boundary conditions
    """

    clamp: ClampModel
    kinematics: str
    deflection: float
    at: PreloadPoint
    curve: tuple[PreloadPoint, ...]
    u: np.ndarray
    stress: np.ndarray
    multipliers: tuple[np.ndarray, ...]
    solution: NonlinearResult
    wall_s: float
    spec: SupportSpec | None = None

    @property
    def von_mises(self) -> np.ndarray:
        """(n_nodes,) von Mises stress [Pa]."""
        return von_mises(self.stress)

    @property
    def washer_penetration(self) -> float:
        """Penetration of the middle bend into the washer at the requested deflection [m]."""
        return self.at.washer_penetration

    def max_von_mises(self) -> tuple[float, int]:
        """Largest nodal von Mises stress [Pa] and its node."""
        vm = self.von_mises
        i = int(np.argmax(vm))
        return float(vm[i]), i


def _point(sup: ClampSupports, X: np.ndarray, ck, deflection: float) -> PreloadPoint:
    """The PreloadPoint of a checkpoint ``ck`` (X: (n_nodes, 3) reference coordinates [m])."""
    foot, seat = sup.contacts[sup.foot], sup.contacts[sup.seat]
    f_foot = np.asarray(ck.contact_forces[sup.foot])
    N_foot = foot.normal_forces(f_foot)
    N_seat = seat.normal_forces(ck.contact_forces[sup.seat])
    toes = np.array([N_foot[m].sum() for m in sup.toe_masks])
    seats = np.array([N_seat[m].sum() for m in sup.seat_masks])
    tang = f_foot - N_foot[:, None] * foot.normal[None, :]
    fric = np.array([float(np.linalg.norm(tang[m].sum(axis=0))) for m in sup.toe_masks])
    if sup.washer is not None:  # the washer's force on the clamp, along +z (down) [N]
        mb = float(np.asarray(ck.contact_forces[sup.washer])[:, 2].sum())
    else:  # the support holds the apex down: its force on the clamp is +z (down) [N]
        mb = float(ck.reactions[sup.prescribed_dofs[-1:]].sum())
    w = foot.support_deflection(ck.multipliers[sup.foot])
    pen = 0.0
    if sup.washer is not None:
        wc = sup.contacts[sup.washer]
        g = wc.gaps(X, ck.u, ck.load_factor)
        pen = max(0.0, float(-g.min()))
    return PreloadPoint(deflection, toes, seats, mb, w, fric, pen)


def preload_analysis(
    cm: ClampModel,
    deflection: float,
    *,
    kinematics: str = "nonlinear",
    curve: Sequence[float] | None = None,
    options: NewtonOptions | None = None,
    spec: SupportSpec | None = None,
) -> PreloadResult:
    """Install the clamp with a middle-bend deflection and solve.

    cm : the clamp (cadfem.components.clamp.build_clamp)
    deflection : middle-bend deflection delta [m] (> 0, downwards): the washer's travel
    kinematics : ``"nonlinear"`` (default) or ``"linear"``
    curve : further deflections [m] at which the load-deflection curve is recorded (the
        solve runs to the largest of them and ``deflection``)
    options : NewtonOptions (default: first step 1/12, steps of at most 1/8 of the largest
        deflection)
    spec : the boundary conditions (default: the recipe's ``[supports]``)

    Returns PreloadResult. Raises SolverError (with the deflection reached) if Newton fails.
    """
    if not (np.isfinite(deflection) and deflection > 0):
        raise InputError(f"deflection must be a positive length [m], got {deflection!r}")
    pts = sorted(set([float(deflection)] + [float(d) for d in (curve or ()) if d > 0]))
    dmax = pts[-1]
    model = fe_model(cm, kinematics)
    sup = clamp_supports(cm, spec=spec, deflection=dmax)
    opts = options or NewtonOptions(initial_step=1.0 / 12, max_step=0.125, min_step=1e-3)

    def describe(lam: float) -> str:
        return f"middle-bend deflection {lam * dmax * 1e3:.3f} mm of {dmax * 1e3:.3f} mm"

    t0 = time.perf_counter()
    sol = solve_static_nonlinear(
        model, prescribed_dofs=sup.prescribed_dofs, prescribed_values=sup.prescribed_values,
        contacts=sup.contacts, checkpoints=[d / dmax for d in pts], options=opts, describe_load=describe)
    wall = time.perf_counter() - t0
    points = tuple(_point(sup, cm.mesh.nodes, ck, d) for ck, d in zip(sol.checkpoints, pts))
    k = pts.index(float(deflection))
    ck = sol.checkpoints[k]
    stress = model.stress_at_nodes(ck.u)
    return PreloadResult(cm, kinematics, float(deflection), points[k], points, ck.u, stress,
                         ck.multipliers, sol, wall, sup.spec)
