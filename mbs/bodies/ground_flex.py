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

import hashlib
import weakref
from collections.abc import Callable, Sequence

import numpy as np

from cadfem.flexbody import FlexBody
from mbs.bodies.base import BodyGroup
from mbs.bodies.ffrf_terms import FFRFTerms, shared_terms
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
        self.terms = terms
        self.body_of_v = np.zeros(self.nv, dtype=np.int64)
        self.n_markers = len(markers)
        self.marker_names = tuple(m.name for m in markers)
        p, C, Pt, Pr = marker_arrays(markers, ne)
        self.mk_p, self.mk_C, self.mk_Pt, self.mk_Pr = p, C, Pt, Pr
        A0 = self.A0
        # the constant matrices depend on the body, its axes and its markers only, not on where it
        # stands: the cells of a long rail share one set (read-only), each keeps its position
        key = hashlib.sha1(b"".join(np.ascontiguousarray(a).tobytes()
                                    for a in (np.array([damping_scale]), A0, p, C, Pt, Pr))).digest()
        (self.M0, self.K0, self.D0, self._Jr, self._Jw, self._Jax, self._axes0, self._Jax_t) = _shared_constants(
            terms, key, lambda: _constants(terms, A0, p, C, Pt, Pr, damping_scale))
        self._damped = bool(np.any(self.D0 != 0.0))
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


#: per FFRF terms object: (a weak reference to it, {constants key: the constant matrices})
_CONSTANTS: dict[int, tuple[weakref.ref, dict[bytes, tuple[np.ndarray, ...]]]] = {}


def _shared_constants(terms: FFRFTerms, key: bytes, make: Callable[[], tuple[np.ndarray, ...]]
                      ) -> tuple[np.ndarray, ...]:
    """The constant matrices of a ground-referenced body (:func:`_constants`), made once per
    (terms, key) and shared, read-only, by every body made from them."""
    tid = id(terms)
    hit = _CONSTANTS.get(tid)
    if hit is None or hit[0]() is not terms:
        hit = (weakref.ref(terms, lambda _ref, k=tid: _CONSTANTS.pop(k, None)), {})
        _CONSTANTS[tid] = hit
    made = hit[1].get(key)
    if made is None:
        made = make()
        for a in made:
            a.setflags(write=False)
        hit[1][key] = made
    return made


def _constants(terms: FFRFTerms, A0: np.ndarray, p: np.ndarray, C: np.ndarray, Pt: np.ndarray, Pr: np.ndarray,
               damping_scale: float) -> tuple[np.ndarray, ...]:
    """M0, K0, D0 (nv, nv); the marker Jacobians Jr, Jw (k, 3, nv), Jax (k, 3, 3, nv); the rest
    axes (k, 3, 3) and Jax_t (9 k, nv) of a body with axes A0 (3, 3) and markers p, C, Pt, Pr."""
    ne = terms.ne
    nv = 6 + ne
    k = p.shape[0]
    M0 = terms.mass_matrix(np.zeros(ne), np.eye(3))
    K0 = np.zeros((nv, nv))
    K0[6:, 6:] = terms.Ke
    D0 = np.zeros((nv, nv))
    D0[6:, 6:] = terms.De * damping_scale
    # constant Jacobians: r = R0 + A0 (p + t + theta x p + Phi_t q), rotation A0 (theta + Phi_r q)
    Jr = np.zeros((k, 3, nv))
    Jr[:, :, :3] = A0
    Jr[:, :, 3:6] = -A0 @ skew(p)
    Jr[:, :, 6:] = A0 @ Pt
    Jw = np.zeros((k, 3, nv))
    Jw[:, :, 3:6] = A0
    Jw[:, :, 6:] = A0 @ Pr
    sC = skew(np.transpose(C, (0, 2, 1)))  # (k, 3 axes, 3, 3)
    Jax = np.zeros((k, 3, 3, nv))
    Jax[..., 3:6] = -np.einsum("ij,kajl->kail", A0, sC)
    Jax[..., 6:] = -np.einsum("ij,kajl,kln->kain", A0, sC, Pr)
    axes0 = A0 @ C
    # axes (k, comp, axis) = axes0 + Jax_t @ q
    Jax_t = np.ascontiguousarray(np.transpose(Jax, (0, 2, 1, 3)).reshape(k * 9, nv))
    return M0, K0, D0, Jr, Jw, Jax, axes0, Jax_t
