"""Rigid bodies, vectorized over all rigid bodies of a system.

Body frame origin at the centre of mass. Coordinates per body ``[R (3) global, e (4) Euler
parameters]``, velocities ``[R_dot (3) global, omega (3) body frame]``; the mass matrix
``diag(m I, J)`` is constant, the quadratic velocity vector is ``[0; -omega x J omega]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from mbs.bodies import kernels
from mbs.bodies.base import BodyGroup
from mbs.bodies.markers import MarkerDef, MarkerStates
from mbs.bodies.rotation import cross, quat_to_matrix, skew


@dataclass(frozen=True)
class RigidBodyDef:
    """One rigid body: mass [kg], inertia (3, 3) about the centre of mass in body axes [kg m^2],
    initial position R (3,) [m], Euler parameters e (4,), velocity (3,) [m/s] (global) and
    angular velocity (3,) [rad/s] (body frame)."""

    name: str
    mass: float
    inertia: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray


class RigidBodies(BodyGroup):
    """n rigid bodies: q (7 n,) = per body [R, e]; v (6 n,) = per body [R_dot, omega]."""

    width = 6
    mass_constant = True
    linear = False

    def __init__(self, bodies: Sequence[RigidBodyDef], markers: Sequence[MarkerDef]) -> None:
        self.defs = tuple(bodies)
        self.names = tuple(b.name for b in bodies)
        n = len(bodies)
        self.n = n
        self.nq, self.nv = 7 * n, 6 * n
        self.m = np.array([b.mass for b in bodies], dtype=np.float64)
        self.J = np.array([b.inertia for b in bodies], dtype=np.float64).reshape(n, 3, 3)
        index = {name: i for i, name in enumerate(self.names)}
        self.mk_body = np.array([index[mk.body] for mk in markers], dtype=np.int64)
        self.mk_p = np.array([mk.position for mk in markers], dtype=np.float64).reshape(-1, 3)
        self.mk_C = np.array([mk.frame for mk in markers], dtype=np.float64).reshape(-1, 3, 3)
        self.n_markers = len(markers)
        self.marker_names = tuple(mk.name for mk in markers)
        self.body_of_v = np.repeat(np.arange(n), 6)
        M = np.zeros((n, 6, 6))
        M[:, 0, 0] = M[:, 1, 1] = M[:, 2, 2] = self.m
        M[:, 3:, 3:] = self.J
        self._blocks = M  # (n, 6, 6) per-body mass blocks
        self._M_dense: np.ndarray | None = None  # the (6 n, 6 n) block diagonal, made at its first use
        # marker Jacobian parts that do not depend on the state
        self._skew_p = skew(self.mk_p)  # (k, 3, 3)
        self._skew_C = skew(np.transpose(self.mk_C, (0, 2, 1)))  # (k, 3 axes, 3, 3): C_i~

    # ------------------------------------------------------------------ state
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        q = np.concatenate([np.concatenate([b.position, b.quaternion]) for b in self.defs]) if self.n else np.zeros(0)
        v = np.concatenate([np.concatenate([b.velocity, b.angular_velocity]) for b in self.defs]) if self.n else np.zeros(0)
        return q.astype(np.float64), v.astype(np.float64)

    def _split(self, q: np.ndarray, v: np.ndarray | None = None):
        qq = q.reshape(self.n, 7)
        if v is None:
            return qq[:, :3], qq[:, 3:], None, None
        vv = v.reshape(self.n, 6)
        return qq[:, :3], qq[:, 3:], vv[:, :3], vv[:, 3:]

    def retract(self, q: np.ndarray, dv: np.ndarray) -> np.ndarray:
        return kernels.rigid_retract(np.ascontiguousarray(q), np.ascontiguousarray(dv), self.n)

    def coordinate_names(self) -> tuple[list[str], list[str]]:
        qn = [f"{b}.{c}" for b in self.names for c in ("x", "y", "z", "e0", "e1", "e2", "e3")]
        vn = [f"{b}.{c}" for b in self.names for c in ("vx", "vy", "vz", "wx", "wy", "wz")]
        return qn, vn

    def rotations(self, q: np.ndarray) -> np.ndarray:
        """(n, 3, 3) body -> global rotation matrices."""
        return quat_to_matrix(q.reshape(self.n, 7)[:, 3:])

    # ------------------------------------------------------------------ dynamics
    def mass(self, q: np.ndarray) -> np.ndarray:
        if self._M_dense is None:
            i = np.arange(self.n)
            M = np.zeros((self.n, 6, self.n, 6))
            M[i, :, i, :] = self._blocks
            self._M_dense = M.reshape(self.nv, self.nv)
        return self._M_dense

    def mass_sparse(self, q: np.ndarray) -> sp.csr_matrix:
        """(6 n, 6 n) CSR of the bodies' 6 x 6 blocks diag(m, m, m, J) only."""
        n = self.n
        M = sp.bsr_matrix((self._blocks, np.arange(n), np.arange(n + 1)), shape=(self.nv, self.nv)).tocsr()
        M.eliminate_zeros()
        return M

    def forces(self, t: float, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> np.ndarray:
        from mbs.integrate.kernels import rigid_forces

        return rigid_forces(np.ascontiguousarray(v), self.m, self.J, np.ascontiguousarray(gravity, dtype=np.float64))

    def forces_reference(self, t: float, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> np.ndarray:
        """numpy version of :meth:`forces`."""
        w = v.reshape(self.n, 6)[:, 3:]
        Jw = np.einsum("nij,nj->ni", self.J, w)
        out = np.empty((self.n, 6))
        out[:, :3] = self.m[:, None] * gravity
        out[:, 3:] = -cross(w, Jw)
        return out.ravel()

    def markers(self, q: np.ndarray, v: np.ndarray, out: MarkerStates, k0: int, col0: int) -> None:
        if self.n_markers:
            kernels.rigid_markers(q, v, self.mk_body, self.mk_p, self.mk_C, out.pos, out.vel, out.axes, out.omega,
                                  out.Jr, out.Jw, out.Jax, out.cols, k0, col0)

    def markers_reference(self, q: np.ndarray, v: np.ndarray, out: MarkerStates, k0: int, col0: int) -> None:
        """numpy version of :meth:`markers` (tests compare the two)."""
        k1 = k0 + self.n_markers
        if k1 == k0:
            return
        R, e, Rd, w = self._split(q, v)
        A = quat_to_matrix(e)[self.mk_body]  # (k, 3, 3)
        b = self.mk_body
        pg = np.einsum("kij,kj->ki", A, self.mk_p)
        out.pos[k0:k1] = R[b] + pg
        out.vel[k0:k1] = Rd[b] + np.einsum("kij,kj->ki", A, cross(w[b], self.mk_p))
        out.axes[k0:k1] = A @ self.mk_C
        out.omega[k0:k1] = np.einsum("kij,kj->ki", A, w[b])
        Jr = out.Jr[k0:k1]
        Jr[:] = 0.0
        Jr[:, 0, 0] = Jr[:, 1, 1] = Jr[:, 2, 2] = 1.0
        Jr[:, :, 3:6] = -A @ self._skew_p
        Jw = out.Jw[k0:k1]
        Jw[:] = 0.0
        Jw[:, :, 3:6] = A
        Jax = out.Jax[k0:k1]
        Jax[:] = 0.0
        Jax[:, :, :, 3:6] = -np.einsum("kij,kajl->kail", A, self._skew_C)
        cols = out.cols[k0:k1]
        cols[:] = 0
        cols[:, :6] = col0 + 6 * b[:, None] + np.arange(6)

    def marker_accelerations(self, q: np.ndarray, v: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        _, e, _, w = self._split(q, v)
        acc = vdot.reshape(self.n, 6)
        b = self.mk_body
        A = quat_to_matrix(e)[b]
        wb = w[b]
        local = cross(acc[b, 3:], self.mk_p) + cross(wb, cross(wb, self.mk_p))
        return acc[b, :3] + np.einsum("kij,kj->ki", A, local)

    # ------------------------------------------------------------------ invariants
    def energy(self, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> tuple[float, float]:
        R = q.reshape(self.n, 7)[:, :3]
        vv = v.reshape(self.n, 6)
        T = 0.5 * float(np.sum(self.m * np.sum(vv[:, :3] ** 2, axis=1))
                        + np.einsum("ni,nij,nj->", vv[:, 3:], self.J, vv[:, 3:]))
        return T, -float(np.sum(self.m * (R @ gravity)))

    def momentum(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        R, e, Rd, w = self._split(q, v)
        A = quat_to_matrix(e)
        p = self.m[:, None] * Rd
        L = cross(R, p) + np.einsum("nij,njk,nk->ni", A, self.J, w)
        return p.sum(axis=0), L.sum(axis=0)
