"""Ground-referenced linear flexible body: the cheap case for rails and sleepers.

The reference frame stays at its placement (R0, A0) in space; the body moves by small rigid
displacements t (3) [m] and rotations theta (3) [rad] about the frame origin plus the elastic
coordinates q (ne), all in body-frame components: ``z = [t, theta, q]`` (6 + ne), velocities
``z_dot``. The equations are the FFRF equations linearized about the reference configuration
at rest, so they are linear with constant matrices:

    M0 z_ddot + D0 z_dot + K0 z = Q,    M0 = M(q = 0, A = I),  K0 = diag(0, Ke),  D0 = diag(0, De)

(the same span as the body's Craig-Bampton coordinates, ``x_r = basis @ z``). A material point
moves to ``R0 + A0 (x0 + t + theta x x0 + S q)``; an interface marker's rotation is
``theta + Phi_r q``. Valid while the rigid rotations stay small (rails, sleepers on their
supports).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cadfem.flexbody import FlexBody
from mbs.bodies.base import BodyGroup
from mbs.bodies.ffrf_terms import shared_terms
from mbs.bodies.flexible import marker_arrays
from mbs.bodies.markers import MarkerDef, MarkerStates
from mbs.bodies.rotation import cross, skew


class GroundFlexBody(BodyGroup):
    """One linear flexible body referenced to a frame fixed in space (placement R0, A0)."""

    mass_constant = True
    linear = True

    def __init__(self, name: str, body: FlexBody, placement: tuple[np.ndarray, np.ndarray],
                 z0: np.ndarray, zdot0: np.ndarray, markers: Sequence[MarkerDef], damping_scale: float = 1.0) -> None:
        self.names = (name,)
        self.name = name
        self.body = body
        terms = shared_terms(body)
        ne = terms.ne
        self.ne = ne
        self.nq = self.nv = 6 + ne
        self.width = self.nv
        self.R0 = np.asarray(placement[0], dtype=np.float64)
        self.A0 = np.asarray(placement[1], dtype=np.float64)
        self.z0 = np.asarray(z0, dtype=np.float64)
        self.zdot0 = np.asarray(zdot0, dtype=np.float64)
        self.M0 = terms.mass_matrix(np.zeros(ne), np.eye(3))
        self.K0 = np.zeros((self.nv, self.nv))
        self.K0[6:, 6:] = terms.Ke
        self.D0 = np.zeros((self.nv, self.nv))
        self.D0[6:, 6:] = terms.De * damping_scale
        self._damped = bool(np.any(self.D0 != 0.0))
        self.terms = terms
        self.body_of_v = np.zeros(self.nv, dtype=np.int64)
        self.n_markers = len(markers)
        self.marker_names = tuple(m.name for m in markers)
        p, C, Pt, Pr = marker_arrays(markers, ne)
        self.mk_p, self.mk_C, self.mk_Pt, self.mk_Pr = p, C, Pt, Pr
        k = len(markers)
        A0 = self.A0
        # constant Jacobians: r = R0 + A0 (p + t + theta x p + Phi_t q), rotation A0 (theta + Phi_r q)
        self._Jr = np.zeros((k, 3, self.nv))
        self._Jr[:, :, :3] = A0
        self._Jr[:, :, 3:6] = -A0 @ skew(p)
        self._Jr[:, :, 6:] = A0 @ Pt
        self._Jw = np.zeros((k, 3, self.nv))
        self._Jw[:, :, 3:6] = A0
        self._Jw[:, :, 6:] = A0 @ Pr
        sC = skew(np.transpose(C, (0, 2, 1)))  # (k, 3 axes, 3, 3)
        self._Jax = np.zeros((k, 3, 3, self.nv))
        self._Jax[..., 3:6] = -np.einsum("ij,kajl->kail", A0, sC)
        self._Jax[..., 6:] = -np.einsum("ij,kajl,kln->kain", A0, sC, Pr)
        self._axes0 = A0 @ C
        # axes (k, comp, axis) = axes0 + Jax_t @ q
        self._Jax_t = np.ascontiguousarray(np.transpose(self._Jax, (0, 2, 1, 3)).reshape(k * 9, self.nv))
        self._pos0 = self.R0 + p @ A0.T
        self._q_scale = 1e-3 * np.sqrt(terms.mass)

    @property
    def damped(self) -> bool:
        return self._damped

    # ------------------------------------------------------------------ state
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.z0.copy(), self.zdot0.copy()

    def retract(self, q: np.ndarray, dv: np.ndarray) -> np.ndarray:
        return q + dv

    def coordinate_names(self) -> tuple[list[str], list[str]]:
        n = self.name
        qn = [f"{n}.{c}" for c in ("tx", "ty", "tz", "rx", "ry", "rz")] + [f"{n}.q{j}" for j in range(self.ne)]
        return qn, [c.replace(f"{n}.", f"{n}.d_", 1) for c in qn]

    def fd_scale(self, q: np.ndarray) -> np.ndarray:
        s = np.full(self.nv, 1e-3)
        s[6:] = self._q_scale
        return np.maximum(s, np.abs(q))

    # ------------------------------------------------------------------ dynamics
    def mass(self, q: np.ndarray) -> np.ndarray:
        return self.M0

    def forces(self, t: float, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> np.ndarray:
        f = -(self.K0 @ q)
        if self._damped:
            f -= self.D0 @ v
        if gravity.any():
            f += self._gravity_force(gravity)
        return f

    def _gravity_force(self, gravity: np.ndarray) -> np.ndarray:
        gb = self.A0.T @ gravity
        tm = self.terms
        return np.concatenate([tm.mass * gb, cross(tm.s0, gb), tm.Ct.T @ gb])

    def markers(self, q: np.ndarray, v: np.ndarray, out: MarkerStates, k0: int, col0: int) -> None:
        k1 = k0 + self.n_markers
        if k1 == k0:
            return
        nv = self.nv
        Jr = self._Jr
        out.pos[k0:k1] = self._pos0 + Jr @ q
        out.vel[k0:k1] = Jr @ v
        out.axes[k0:k1] = self._axes0 + (self._Jax_t @ q).reshape(-1, 3, 3)
        out.omega[k0:k1] = self._Jw @ v
        if out.owner.get(id(self)) == (k0, col0):
            return  # the constant Jacobians are already in this workspace
        out.owner[id(self)] = (k0, col0)
        out.Jr[k0:k1, :, :nv] = Jr
        out.Jr[k0:k1, :, nv:] = 0.0
        out.Jw[k0:k1, :, :nv] = self._Jw
        out.Jw[k0:k1, :, nv:] = 0.0
        out.Jax[k0:k1, ..., :nv] = self._Jax
        out.Jax[k0:k1, ..., nv:] = 0.0
        out.cols[k0:k1] = 0
        out.cols[k0:k1, :nv] = col0 + np.arange(nv)

    def marker_accelerations(self, q: np.ndarray, v: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        return self._Jr @ vdot

    # ------------------------------------------------------------------ output
    def node_positions(self, q: np.ndarray) -> np.ndarray:
        """(n_nodes, 3) global positions of the deformed mesh nodes [m]."""
        x0 = self.body.mesh.nodes
        return self.R0 + (x0 + self._local_displacements(q)) @ self.A0.T

    def node_displacements(self, q: np.ndarray) -> np.ndarray:
        """(n_nodes, 3) displacements (rigid + elastic) in global components [m]."""
        return self._local_displacements(q) @ self.A0.T

    def _local_displacements(self, q: np.ndarray) -> np.ndarray:
        x0 = self.body.mesh.nodes
        return q[:3] + cross(q[3:6], x0) + np.tensordot(q[6:], self.body.require_mode_shapes("nodal output"), axes=1)

    # ------------------------------------------------------------------ invariants
    def energy(self, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> tuple[float, float]:
        T = 0.5 * float(v @ self.M0 @ v)
        V = 0.5 * float(q @ self.K0 @ q)
        if gravity.any():
            V -= float(self._gravity_force(gravity) @ q)
        return T, V

    def momentum(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linearized momenta: p = A0 (M0 z_dot)[:3], L = R0 x p + A0 (M0 z_dot)[3:6] (about the global origin)."""
        h = self.M0 @ v
        p = self.A0 @ h[:3]
        L = cross(self.R0, p) + self.A0 @ h[3:6]
        return p, L
