"""Floating-frame flexible body: reference frame (R, A) + elastic coordinates q from a body file.

Coordinates ``[R (3) global, e (4) Euler parameters, q (ne)]``, velocities
``[R_dot (3) global, omega (3) body frame, q_dot (ne)]`` (the convention of
docs/flexbody-format.md). The mass matrix M(q) couples the frame and the elastic coordinates
through the inertia invariants; the generalized forces are the quadratic velocity vector, the
modal stiffness and damping forces and gravity. Markers on interfaces and on mesh nodes follow
the deformation (mbs.bodies.markers).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cadfem.flexbody import FlexBody
from mbs.bodies import kernels
from mbs.bodies.base import BodyGroup
from mbs.bodies.ffrf_terms import FFRFTerms, shared_terms
from mbs.bodies.markers import MarkerDef, MarkerStates
from mbs.bodies.rotation import cross, quat_to_matrix, skew


@dataclass(frozen=True)
class FlexInitial:
    """Initial state of a flexible body: R (3,) [m], e (4,), R_dot (3,) [m/s], omega (3,)
    [rad/s] body frame, q (ne,) [kg^1/2 m], q_dot (ne,)."""

    position: np.ndarray
    quaternion: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    q: np.ndarray
    qdot: np.ndarray


def marker_arrays(markers: Sequence[MarkerDef], ne: int) -> tuple[np.ndarray, ...]:
    """Stacked p (k, 3), C (k, 3, 3), Phi_t (k, 3, ne), Phi_r (k, 3, ne) of flexible-body markers."""
    k = len(markers)
    p = np.array([m.position for m in markers], dtype=np.float64).reshape(k, 3)
    C = np.array([m.frame for m in markers], dtype=np.float64).reshape(k, 3, 3)
    Pt = np.array([m.phi_t for m in markers], dtype=np.float64).reshape(k, 3, ne)
    Pr = np.array([m.phi_r for m in markers], dtype=np.float64).reshape(k, 3, ne)
    return p, C, Pt, Pr


class FloatingFlexBody(BodyGroup):
    """One floating-frame flexible body (FFRF) read from a flexible-body file."""

    mass_constant = False
    linear = False

    def __init__(self, name: str, body: FlexBody, initial: FlexInitial, markers: Sequence[MarkerDef],
                 damping_scale: float = 1.0) -> None:
        self.names = (name,)
        self.name = name
        self.body = body
        self.terms = shared_terms(body)
        if damping_scale != 1.0:
            self.terms = _scaled_damping(self.terms, damping_scale)
        ne = self.terms.ne
        self.ne = ne
        self.nq, self.nv = 7 + ne, 6 + ne
        self.width = self.nv
        self.initial = initial
        self.n_markers = len(markers)
        self.marker_names = tuple(m.name for m in markers)
        self.mk_p, self.mk_C, self.mk_Pt, self.mk_Pr = marker_arrays(markers, ne)
        self.body_of_v = np.zeros(self.nv, dtype=np.int64)
        self._skew_C = skew(np.transpose(self.mk_C, (0, 2, 1)))  # (k, 3 axes, 3, 3)
        self._CxPr = np.einsum("kaij,kjn->kain", self._skew_C, self.mk_Pr)  # C_i~ Phi_r (k, 3, 3, ne)
        self._q_scale = 1e-3 * np.sqrt(self.terms.mass)  # elastic coordinate of ~1 mm motion
        inv = body.invariants
        self._Ibar = np.ascontiguousarray(inv.Ibar, dtype=np.float64).copy()
        self._Sbar = np.ascontiguousarray(inv.Sbar, dtype=np.float64).copy()

    @property
    def damped(self) -> bool:
        return self.terms.damped

    # ------------------------------------------------------------------ state
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        i = self.initial
        return (np.concatenate([i.position, i.quaternion, i.q]).astype(np.float64),
                np.concatenate([i.velocity, i.angular_velocity, i.qdot]).astype(np.float64))

    def retract(self, q: np.ndarray, dv: np.ndarray) -> np.ndarray:
        out = np.empty_like(q)
        out[:3] = q[:3] + dv[:3]
        out[7:] = q[7:] + dv[6:]
        kernels.quat_retract_into(q[3:7], dv[3:6], out[3:7])
        return out

    def coordinate_names(self) -> tuple[list[str], list[str]]:
        n = self.name
        qn = [f"{n}.{c}" for c in ("x", "y", "z", "e0", "e1", "e2", "e3")] + [f"{n}.q{j}" for j in range(self.ne)]
        vn = [f"{n}.{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz")] + [f"{n}.qd{j}" for j in range(self.ne)]
        return qn, vn

    def fd_scale(self, q: np.ndarray) -> np.ndarray:
        s = np.ones(self.nv)
        s[6:] = np.maximum(np.abs(q[7:]), self._q_scale)
        return s

    def rotation(self, q: np.ndarray) -> np.ndarray:
        return quat_to_matrix(q[3:7])

    # ------------------------------------------------------------------ dynamics
    def mass(self, q: np.ndarray) -> np.ndarray:
        return self.mass_and_forces(0.0, q, np.zeros(self.nv), np.zeros(3), want_forces=False)[0]

    def forces(self, t: float, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> np.ndarray:
        return self.mass_and_forces(t, q, v, gravity)[1]

    def mass_and_forces(self, t: float, q: np.ndarray, v: np.ndarray, gravity: np.ndarray,
                        want_forces: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """M(q) (nv, nv) and the generalized forces (nv,): quadratic velocity, elastic, damping, gravity."""
        q = np.ascontiguousarray(q)
        v = np.ascontiguousarray(v)
        A = kernels.quat_matrix(q[3:7])
        qe, w, qd = q[7:], v[3:6], v[6:]
        tm = self.terms
        M, out = kernels.ffrf_mass_forces(qe, w, qd, A, tm.mass, tm.s0, tm.E0, tm.Ct, self._Ibar, self._Sbar, tm.Me,
                                          want_forces)
        if not want_forces:
            return M, out
        out[6:] -= tm.Ke @ qe
        if tm.damped:
            out[6:] -= tm.De @ qd
        if gravity[0] != 0.0 or gravity[1] != 0.0 or gravity[2] != 0.0:
            gb = A.T @ gravity
            out[:3] += tm.mass * gravity
            out[3:6] += cross(tm.first_moment(qe), gb)
            out[6:] += tm.Ct.T @ gb
        return M, out

    def markers(self, q: np.ndarray, v: np.ndarray, out: MarkerStates, k0: int, col0: int) -> None:
        if self.n_markers:
            kernels.flex_markers(np.ascontiguousarray(q), np.ascontiguousarray(v), self.mk_p, self.mk_C, self.mk_Pt,
                                 self.mk_Pr, out.pos, out.vel, out.axes, out.omega, out.Jr, out.Jw, out.Jax, out.cols,
                                 k0, col0)

    def markers_reference(self, q: np.ndarray, v: np.ndarray, out: MarkerStates, k0: int, col0: int) -> None:
        """numpy version of :meth:`markers` (tests compare the two)."""
        k1 = k0 + self.n_markers
        if k1 == k0:
            return
        ne = self.ne
        R, A, qe = q[:3], quat_to_matrix(q[3:7]), q[7:]
        Rd, w, qd = v[:3], v[3:6], v[6:]
        p = self.mk_p + self.mk_Pt @ qe  # (k, 3)
        th = self.mk_Pr @ qe
        ud = self.mk_Pt @ qd
        out.pos[k0:k1] = R + p @ A.T
        out.vel[k0:k1] = Rd + (cross(w, p) + ud) @ A.T
        Cp = self.mk_C + skew(th) @ self.mk_C  # (k, 3, 3) first-order elastic rotation
        out.axes[k0:k1] = A @ Cp
        out.omega[k0:k1] = (w + self.mk_Pr @ qd) @ A.T
        Jr = out.Jr[k0:k1]
        Jr[:, :, :3] = np.eye(3)
        Jr[:, :, 3:6] = -A @ skew(p)
        Jr[:, :, 6:6 + ne] = A @ self.mk_Pt
        Jr[:, :, 6 + ne:] = 0.0
        Jw = out.Jw[k0:k1]
        Jw[:, :, :3] = 0.0
        Jw[:, :, 3:6] = A
        Jw[:, :, 6:6 + ne] = A @ self.mk_Pr
        Jw[:, :, 6 + ne:] = 0.0
        Jax = out.Jax[k0:k1]
        Jax[..., :3] = 0.0
        # axis_i = A (C_i + th x C_i): d/dtheta = -A (Cp_i)~, d/dq = -A C_i~ Phi_r
        Jax[..., 3:6] = -np.einsum("ij,kajl->kail", A, skew(np.transpose(Cp, (0, 2, 1))))
        Jax[..., 6:6 + ne] = -np.einsum("ij,kajn->kain", A, self._CxPr)
        Jax[..., 6 + ne:] = 0.0
        cols = out.cols[k0:k1]
        cols[:] = 0
        cols[:, :self.nv] = col0 + np.arange(self.nv)

    def marker_accelerations(self, q: np.ndarray, v: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        A, qe = quat_to_matrix(q[3:7]), q[7:]
        w, qd = v[3:6], v[6:]
        p = self.mk_p + self.mk_Pt @ qe
        ud = self.mk_Pt @ qd
        local = (cross(vdot[3:6], p) + self.mk_Pt @ vdot[6:] + cross(w, cross(w, p))
                 + 2.0 * cross(w, ud))
        return vdot[:3] + local @ A.T

    # ------------------------------------------------------------------ output
    def node_positions(self, q: np.ndarray) -> np.ndarray:
        """(n_nodes, 3) global positions of the deformed mesh nodes [m]."""
        A = quat_to_matrix(q[3:7])
        u = self.body.mesh.nodes + np.tensordot(q[7:], self.body.require_mode_shapes("nodal output"), axes=1)
        return q[:3] + u @ A.T

    def node_displacements(self, q: np.ndarray) -> np.ndarray:
        """(n_nodes, 3) elastic displacements in global components [m]."""
        return np.tensordot(q[7:], self.body.require_mode_shapes("nodal output"), axes=1) @ quat_to_matrix(q[3:7]).T

    # ------------------------------------------------------------------ invariants
    def energy(self, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> tuple[float, float]:
        A, qe = quat_to_matrix(q[3:7]), q[7:]
        T = 0.5 * float(v @ self.terms.mass_matrix(qe, A) @ v)
        V = 0.5 * float(qe @ self.terms.Ke @ qe)
        s = self.terms.first_moment(qe)
        V -= float(gravity @ (self.terms.mass * q[:3] + A @ s))
        return T, V

    def momentum(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """p = m R_dot + A (omega x s + Ct q_dot); L = R x p + (A s) x R_dot + A (J omega + Cr q_dot)."""
        tm = self.terms
        R, A, qe = q[:3], quat_to_matrix(q[3:7]), q[7:]
        Rd, w, qd = v[:3], v[3:6], v[6:]
        s = tm.first_moment(qe)
        p = tm.mass * Rd + A @ (cross(w, s) + tm.Ct @ qd)
        L = cross(R, p) + cross(A @ s, Rd) + A @ (tm.inertia(qe) @ w + tm.rotational_coupling(qe) @ qd)
        return p, L


def _scaled_damping(t: FFRFTerms, scale: float) -> FFRFTerms:
    from dataclasses import replace

    De = t.De * scale
    return replace(t, De=De, damped=bool(np.any(De != 0.0)))
