"""Lateral and longitudinal stiffness of an installed tension clamp (study 3.2 and 5.4.2).

Starting from the preloaded clamp (:func:`cadfem.analyses.preload.preload_analysis` at the
nominal deflection), the rail foot is moved horizontally by d, lateral (y) or longitudinal
(x). With ``toes="stuck"`` (default, the issue's definition and the laboratory tests' linear
range, "no relative movement between the toes and the rail foot") every toe node in contact at
the end of the preload is tied tangentially to its point of the foot, while the normal contact
stays unilateral. With ``toes="friction"`` the toes keep the preload's Coulomb friction
(``toe_friction`` of the recipe's ``[supports]``, study Table 8: 0.1): they stick until the
friction limit and then slide. The washer stays where the installation left it, the loops on
their seats. The rail foot, with ``foot="fixed"`` (default), keeps the height the preload left
it at (the pad's sink carried over, then frozen): the laboratory tests of study 3.2 supported
the foot on "a steel plate with lubricant" and moved it horizontally only; ``foot="pad"`` lets
it go on sinking into (or rising out of) its rail pad as the toe forces change. The clamp's resistance
R(d) is the horizontal force the rail must apply to move, the change of the toe contact forces
along the motion from the preloaded state.

One clamp gives R_1(d). The fastening has two clamps, one on each side of the rail, mirror
images in the rail's vertical plane (y -> -y): a lateral rail displacement d is +d for one
and -d for the other, so the rail-seat force is R_1(d) - R_1(-d); a longitudinal one is the
same for both, 2 R_1(d). The stiffnesses are least-squares slopes (numpy.polyfit through the
origin's neighbourhood) of these lines. Table 2 of the study reports the rail-seat values
(two clamps), Table 9 the force of one clamp.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from cadfem.analyses.clamp_supports import clamp_supports
from cadfem.analyses.preload import PreloadResult, fe_model
from cadfem.errors import InputError
from cadfem.fe.nonlinear import NewtonOptions, solve_static_nonlinear

DIRECTIONS = {"lateral": np.array([0.0, 1.0, 0.0]), "longitudinal": np.array([1.0, 0.0, 0.0])}
TOE_MODELS = ("stuck", "friction")
FOOT_MODELS = ("fixed", "pad")


@dataclass(frozen=True)
class StiffnessResult:
    """Outcome of :func:`clamp_stiffness`.

    direction : ``"lateral"`` or ``"longitudinal"``; kinematics : of the solves
    toes : ``"stuck"`` or ``"friction"``; foot : ``"fixed"`` or ``"pad"``
    displacements : (k,) rail-foot displacements d > 0 [m]
    clamp_force_pos, clamp_force_neg : (k,) resistance of one clamp at +d and -d [N]
    rail_seat_force : (k,) the two clamps of a rail seat together [N]
    stiffness_per_clamp : slope of one clamp's line over +-d [N/m]
    stiffness : slope of the rail-seat line (two clamps) [N/m]
    friction_use_pos, friction_use_neg : (k,) largest ratio over the two toes of the toe's
        tangential force to mu times its normal force (1: the toe slides; stuck toes can
        exceed 1)
    preload : the PreloadResult it started from; wall_s : solve time [s]
    """

    direction: str
    kinematics: str
    displacements: np.ndarray
    clamp_force_pos: np.ndarray
    clamp_force_neg: np.ndarray
    rail_seat_force: np.ndarray
    stiffness_per_clamp: float
    stiffness: float
    preload: PreloadResult
    wall_s: float
    toes: str = "stuck"
    foot: str = "fixed"
    friction_use_pos: np.ndarray | None = None
    friction_use_neg: np.ndarray | None = None


def _friction_use(foot, masks, f: np.ndarray, mu: float) -> float:
    """max over the toes of |tangential resultant| / (mu x normal resultant)."""
    if mu <= 0:
        return float("nan")
    f = np.asarray(f)
    N = foot.normal_forces(f)
    out = 0.0
    for m in masks:
        t = f[m] - N[m, None] * foot.normal[None, :]
        n_sum = N[m].sum()
        if n_sum > 0:
            out = max(out, float(np.linalg.norm(t.sum(axis=0))) / (mu * n_sum))
    return out


def clamp_stiffness(
    preload: PreloadResult,
    direction: str,
    displacements: Sequence[float] = (1e-4, 5e-4, 1e-3),
    *,
    toes: str = "stuck",
    foot: str = "fixed",
    options: NewtonOptions | None = None,
) -> StiffnessResult:
    """Move the rail foot of a preloaded clamp and return its force-displacement line.

    preload : the installed clamp (its kinematics and supports are used for the stiffness
        solves too)
    direction : ``"lateral"`` (y) or ``"longitudinal"`` (x)
    displacements : increasing rail-foot displacements d > 0 [m]; each is applied as +d and -d
    toes : ``"stuck"`` (tied to the foot) or ``"friction"`` (Coulomb, the preload's friction)
    foot : ``"fixed"`` (held at its preloaded height, the test rig's steel plate) or ``"pad"``
        (on the preload's rail pad)
    options : NewtonOptions for the continuation

    Returns StiffnessResult.
    """
    if direction not in DIRECTIONS:
        raise InputError(f"direction must be one of {', '.join(DIRECTIONS)}, got {direction!r}")
    if toes not in TOE_MODELS:
        raise InputError(f"toes must be one of {', '.join(TOE_MODELS)}, got {toes!r}")
    if foot not in FOOT_MODELS:
        raise InputError(f"foot must be one of {', '.join(FOOT_MODELS)}, got {foot!r}")
    d = np.asarray(displacements, dtype=np.float64).ravel()
    if d.size == 0 or np.any(d <= 0) or np.any(np.diff(d) <= 0):
        raise InputError("displacements must be increasing positive lengths [m]")
    cm = preload.clamp
    spec = preload.spec
    e = DIRECTIONS[direction]
    sup0 = clamp_supports(cm, spec=spec)
    foot0 = sup0.contacts[sup0.foot]
    X = cm.mesh.nodes
    state = preload.multipliers[sup0.foot]
    f0, _ = foot0.forces(X, preload.u, 0.0, state)
    in_contact = foot0.normal_forces(f0) > 0.0
    if not in_contact.any():
        raise InputError(f"{cm.recipe.name}: no toe is in contact after the preload; nothing to stiffen")
    w = foot0.support_deflection(state)
    sink = w * foot0.support.direction if foot0.support is not None else np.zeros(3)
    anchors = foot0.positions(X, preload.u) - sink  # foot points under the toes, at lambda = 0
    base_force = float(np.asarray(f0).sum(axis=0) @ e)
    model = fe_model(cm, preload.kinematics)
    states = list(preload.multipliers)
    offset = np.zeros(3)
    if foot == "fixed" and foot0.support is not None:
        # the foot frozen at its preloaded height: a rigid plane through the sunk foot; the
        # contact state loses its support entry, the friction anchors (relative to the
        # obstacle) take the sink in
        spec = replace(spec, rail_pad=None)
        offset = sink
        anchors = anchors + sink
        st = np.asarray(states[sup0.foot], dtype=np.float64)[:-1].copy()
        if foot0.friction > 0:
            k = foot0.n_nodes
            fr = st[k:].reshape(k, -1)
            fr[:, :3] += sink  # NaN (no anchor) stays NaN
            st[k:] = fr.ravel()
        states[sup0.foot] = st
    dmax = float(d[-1])
    values, use = {}, {}
    t0 = time.perf_counter()
    for sign in (1.0, -1.0):
        sup = clamp_supports(cm, spec=spec, washer_offset=preload.deflection, foot_motion=sign * dmax * e,
                             stuck_toes=in_contact if toes == "stuck" else None,
                             toe_anchors=anchors if toes == "stuck" else None, foot_offset=offset)
        opts = options or NewtonOptions(initial_step=0.25, max_step=1.0, min_step=1e-3)

        def describe(lam: float, sign: float = sign) -> str:
            return f"rail-foot {direction} displacement {sign * lam * dmax * 1e3:.4f} mm"

        sol = solve_static_nonlinear(
            model, prescribed_dofs=sup.prescribed_dofs, prescribed_values=0.0, contacts=sup.contacts,
            u0=preload.u, multipliers0=states, checkpoints=d / dmax,
            options=opts, describe_load=describe)
        fc = sup.contacts[sup.foot]
        values[sign] = np.array([float(np.asarray(ck.contact_forces[sup.foot]).sum(axis=0) @ e) - base_force
                                 for ck in sol.checkpoints])
        use[sign] = np.array([_friction_use(fc, sup.toe_masks, ck.contact_forces[sup.foot], spec.toe_friction)
                              for ck in sol.checkpoints])
    wall = time.perf_counter() - t0
    pos, neg = values[1.0], values[-1.0]
    seat = pos - neg if direction == "lateral" else 2.0 * pos
    k1 = float(np.polyfit(np.concatenate([-d[::-1], [0.0], d]),
                          np.concatenate([neg[::-1], [0.0], pos]), 1)[0])
    k2 = float(np.polyfit(np.concatenate([[0.0], d]), np.concatenate([[0.0], seat]), 1)[0])
    return StiffnessResult(direction, preload.kinematics, d, pos, neg, seat, k1, k2, preload, wall,
                           toes, foot, use[1.0], use[-1.0])
