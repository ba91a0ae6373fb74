"""The assembled multibody system: state layout, residual pieces, energy and momentum.

State order (docs/mbs.md): the configuration vector q and the velocity vector v list the body
groups in this order: all rigid bodies (one group, scenario order), then each floating
flexible body, then each ground-referenced flexible body; the Lagrange multipliers lambda
list the joint equations in joint order. Per body: rigid ``q = [R, e]``, ``v = [R_dot, omega]``;
floating flexible ``q = [R, e, q_e]``, ``v = [R_dot, omega, q_e_dot]``; ground-referenced
``q = v-integral = [t, theta, q_e]``.

Equations of motion (index 3)::

    M(q) v_dot = Q(t, q, v) - G(q)^T lambda,     Phi(q, t) = 0,     G = dPhi/dv

with Q the body forces (quadratic velocity, elastic, damping, gravity) plus the force elements.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from mbs.bodies.base import BodyGroup
from mbs.bodies.markers import MarkerStates
from mbs.forces.base import ForceSet
from mbs.joints.constraints import Constraints


@dataclass
class Evaluation:
    """Everything one residual evaluation produces.

    M (n_v, n_v) [kg, kg m, kg m^2 per coordinate] (CSR where evaluated ``sparse``), None where
    evaluated without it; Q (n_v,)
    generalized forces; phi (n_c,); G (n_c, n_v) or None; ms the marker states.
    """

    M: np.ndarray | sp.csr_matrix | None
    Q: np.ndarray
    phi: np.ndarray
    G: np.ndarray | None
    ms: MarkerStates
    force_scale: float = 0.0  # largest |contribution| to Q (body terms, each force set): the round-off scale
    roundoff: float = 0.0  # largest force round-off of a force set (ForceSet.roundoff) [N]


class System:
    """Bodies, markers, force sets and joints of a scenario, with the state layout."""

    def __init__(self, groups: Sequence[BodyGroup], force_sets: Sequence[ForceSet], constraints: Constraints,
                 gravity: np.ndarray, name: str = "system") -> None:
        self.name = name
        self.groups = tuple(groups)
        self.force_sets = tuple(force_sets)
        self.constraints = constraints
        self.gravity = np.asarray(gravity, dtype=np.float64)
        qo = np.cumsum([0] + [g.nq for g in self.groups])
        vo = np.cumsum([0] + [g.nv for g in self.groups])
        ko = np.cumsum([0] + [g.n_markers for g in self.groups])
        self.q_slices = tuple(slice(int(qo[i]), int(qo[i + 1])) for i in range(len(self.groups)))
        self.v_slices = tuple(slice(int(vo[i]), int(vo[i + 1])) for i in range(len(self.groups)))
        self.k_offsets = tuple(int(k) for k in ko[:-1])
        self.n_q, self.n_v, self.n_markers = int(qo[-1]), int(vo[-1]), int(ko[-1])
        self.n_c = constraints.n
        self.width = max([g.width for g in self.groups] + [1])
        # global body numbering: (group, body in group)
        self.body_names: list[str] = []
        body_start = []
        for g in self.groups:
            body_start.append(len(self.body_names))
            self.body_names.extend(g.names)
        self.body_start = tuple(body_start)
        self.marker_names: list[str] = []  # global names "body.marker"
        mb = []
        for gi, g in enumerate(self.groups):
            if hasattr(g, "mk_body"):
                self.marker_names += [f"{g.names[b]}.{m}" for b, m in zip(g.mk_body, g.marker_names)]
                mb.extend((body_start[gi] + g.mk_body).tolist())
            else:
                self.marker_names += [f"{g.names[0]}.{m}" for m in g.marker_names]
                mb.extend([body_start[gi]] * g.n_markers)
        self.marker_body = np.asarray(mb, dtype=np.int64)
        self.marker_index = {n: i for i, n in enumerate(self.marker_names)}
        self.v_body = np.concatenate([body_start[gi] + g.body_of_v for gi, g in enumerate(self.groups)]
                                     ).astype(np.int64) if self.n_v else np.zeros(0, np.int64)
        self._M_built: np.ndarray | None = None  # the constant part of M, made at its first use
        self._Ms_const: list[sp.csr_matrix | None] | None = None  # per group: its constant CSR mass block
        self._Ms_built: sp.csr_matrix | None = None  # the sparse M of a system whose mass is constant
        self._var_groups = [(g, qs, vs) for g, qs, vs in zip(self.groups, self.q_slices, self.v_slices)
                            if g.nv and not g.mass_constant]
        self._ms = MarkerStates.empty(self.n_markers, self.width)
        self._ms_out: MarkerStates | None = None
        self._ms_forces: MarkerStates | None = None

    # ------------------------------------------------------------------ layout
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(n_q,), (n_v,) initial coordinates and velocities from the body definitions."""
        q = np.zeros(self.n_q)
        v = np.zeros(self.n_v)
        for g, qs, vs in zip(self.groups, self.q_slices, self.v_slices):
            q[qs], v[vs] = g.initial_state()
        return q, v

    def coordinate_names(self) -> tuple[list[str], list[str]]:
        qn: list[str] = []
        vn: list[str] = []
        for g in self.groups:
            a, b = g.coordinate_names()
            qn += a
            vn += b
        return qn, vn

    def retract(self, q: np.ndarray, dv: np.ndarray) -> np.ndarray:
        """(n_q,) q composed with the tangent increment dv (n_v,)."""
        out = np.empty_like(q)
        for g, qs, vs in zip(self.groups, self.q_slices, self.v_slices):
            out[qs] = g.retract(q[qs], dv[vs])
        return out

    def fd_scale(self, q: np.ndarray) -> np.ndarray:
        """(n_v,) magnitudes of tangent increments (finite-difference step scales)."""
        return np.concatenate([g.fd_scale(q[qs]) for g, qs in zip(self.groups, self.q_slices)]) if self.n_v \
            else np.zeros(0)

    def group_of(self, body: str) -> tuple[BodyGroup, slice, slice]:
        for g, qs, vs in zip(self.groups, self.q_slices, self.v_slices):
            if body in g.names:
                return g, qs, vs
        raise KeyError(body)

    # ------------------------------------------------------------------ evaluation
    @property
    def _M_const(self) -> np.ndarray:
        """(n_v, n_v) the mass blocks of the groups whose mass is constant (zeros elsewhere), made
        at the first call that needs M: the statics never do (n_v^2 memory, a long track's gigabytes)."""
        if self._M_built is None:
            M = np.zeros((self.n_v, self.n_v))
            for g, vs in zip(self.groups, self.v_slices):
                if g.nv and g.mass_constant:
                    M[vs, vs] = g.mass(np.zeros(g.nq))
            self._M_built = M
        return self._M_built

    def _sparse_mass(self, q: np.ndarray, computed: dict[int, np.ndarray] | None = None) -> sp.csr_matrix:
        """(n_v, n_v) CSR system mass matrix, block diagonal by group: the constant blocks made
        once, those of the groups whose mass varies taken from ``computed`` (group index ->
        dense block) or evaluated at q."""
        if self._Ms_built is not None:
            return self._Ms_built
        if self._Ms_const is None:
            self._Ms_const = [g.mass_sparse(np.zeros(g.nq)) if g.nv and g.mass_constant else None
                              for g in self.groups]
        blocks = []
        for gi, (g, qs) in enumerate(zip(self.groups, self.q_slices)):
            if not g.nv:
                continue
            const = self._Ms_const[gi]
            if const is not None:
                blocks.append(const)
            else:
                blk = computed.get(gi) if computed is not None else None
                blocks.append(sp.csr_matrix(g.mass(q[qs]) if blk is None else blk))
        M = sp.block_diag(blocks, format="csr") if blocks else sp.csr_matrix((self.n_v, self.n_v))
        if not self._var_groups:
            self._Ms_built = M
        return M

    def mass(self, q: np.ndarray, sparse: bool = False) -> np.ndarray | sp.csr_matrix:
        """(n_v, n_v) system mass matrix (``sparse``: CSR)."""
        if sparse:
            return self._sparse_mass(q)
        if not self._var_groups:
            return self._M_const
        M = self._M_const.copy()
        for g, qs, vs in self._var_groups:
            M[vs, vs] = g.mass(q[qs])
        return M

    def marker_states(self, q: np.ndarray, v: np.ndarray, workspace: bool = False) -> MarkerStates:
        """States of every marker: a fresh object, or (``workspace``) the output workspace that
        the next such call overwrites (for recorders that read it at once)."""
        if workspace:
            if self._ms_out is None:
                self._ms_out = MarkerStates.empty(self.n_markers, self.width)
            ms = self._ms_out
        else:
            ms = MarkerStates.empty(self.n_markers, self.width)
        return self._fill_markers(ms, q, v)

    def _fill_markers(self, ms: MarkerStates, q: np.ndarray, v: np.ndarray) -> MarkerStates:
        """Write every body's marker states at (q, v) into ``ms``; returns it."""
        for g, qs, vs, k0 in zip(self.groups, self.q_slices, self.v_slices, self.k_offsets):
            g.markers(q[qs], v[vs], ms, k0, vs.start)
        return ms

    def forces(self, t: float, q: np.ndarray, v: np.ndarray, ms: MarkerStates | None = None,
               load_factor: float = 1.0) -> np.ndarray:
        """(n_v,) generalized forces Q: body terms and force elements (gravity and loads scaled by load_factor)."""
        if ms is None:
            # a private workspace: forces() keeps no marker states, and the constant Jacobian rows
            # of linear bodies are written once (finite-difference Jacobians call this per column)
            if self._ms_forces is None:
                self._ms_forces = MarkerStates.empty(self.n_markers, self.width)
            ms = self._fill_markers(self._ms_forces, q, v)
        Q = np.empty(self.n_v)
        g_vec = self.gravity * load_factor
        for g, qs, vs in zip(self.groups, self.q_slices, self.v_slices):
            if g.nv:
                Q[vs] = g.forces(t, q[qs], v[vs], g_vec)
        for fs in self.force_sets:
            Q += fs.generalized_forces(t, ms, v, self.n_v, load_factor)
        return Q

    def evaluate(self, t: float, q: np.ndarray, v: np.ndarray, jacobian: bool = True,
                 load_factor: float = 1.0, mass: bool = True, sparse: bool = False) -> Evaluation:
        """M, Q, Phi and G at (t, q, v); ``mass=False`` leaves M out (None: the statics),
        ``sparse`` gives M as CSR (never the dense n_v^2 array). The marker states of the result
        live in a workspace that the next call overwrites."""
        ms = self._fill_markers(self._ms, q, v)
        Q = np.empty(self.n_v)
        dense = mass and not sparse
        M = None if not dense else self._M_const.copy() if self._var_groups else self._M_const
        blocks: dict[int, np.ndarray] = {}
        g_vec = self.gravity * load_factor
        for gi, (g, qs, vs) in enumerate(zip(self.groups, self.q_slices, self.v_slices)):
            if not g.nv:
                continue
            if g.mass_constant or not mass:
                Q[vs] = g.forces(t, q[qs], v[vs], g_vec)
            elif dense:
                M[vs, vs], Q[vs] = g.mass_and_forces(t, q[qs], v[vs], g_vec)
            else:
                blocks[gi], Q[vs] = g.mass_and_forces(t, q[qs], v[vs], g_vec)
        if mass and sparse:
            M = self._sparse_mass(q, blocks)
        scale = float(np.abs(Q).max()) if self.n_v else 0.0
        roundoff = 0.0
        for fs in self.force_sets:
            f = fs.generalized_forces(t, ms, v, self.n_v, load_factor)
            scale = max(scale, float(np.abs(f).max()) if self.n_v else 0.0)
            roundoff = max(roundoff, fs.roundoff(ms))
            Q += f
        phi, G = self.constraints.evaluate(t, ms, self.n_v, jacobian)
        return Evaluation(M, Q, phi, G, ms, scale, roundoff)

    def dynamic_residual(self, t: float, q: np.ndarray, v: np.ndarray, vdot: np.ndarray, lam: np.ndarray,
                         load_factor: float = 1.0, sparse: bool = False) -> np.ndarray:
        """(n_v,) r = M(q) v_dot - Q(t, q, v) + G(q)^T lambda (``sparse``: M as CSR)."""
        ev = self.evaluate(t, q, v, jacobian=self.n_c > 0, load_factor=load_factor, sparse=sparse)
        r = ev.M @ vdot - ev.Q
        if self.n_c:
            r += ev.G.T @ lam
        return r

    def marker_accelerations(self, q: np.ndarray, v: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        """(n_markers, 3) global marker accelerations [m/s^2]."""
        out = np.zeros((self.n_markers, 3))
        for g, qs, vs, k0 in zip(self.groups, self.q_slices, self.v_slices, self.k_offsets):
            if g.n_markers:
                out[k0:k0 + g.n_markers] = g.marker_accelerations(q[qs], v[vs], vdot[vs])
        return out

    # ------------------------------------------------------------------ properties
    @property
    def conservative(self) -> bool:
        """No damping, no loads, no prescribed motion: the total energy is a constant of motion."""
        return (not any(g.damped for g in self.groups) and all(fs.conservative for fs in self.force_sets)
                and not self.constraints.time_dependent)

    @property
    def momentum_conserved(self) -> bool:
        """Free system: no gravity, nothing attached to the ground, no ground-referenced body."""
        from mbs.bodies.ground import Ground
        from mbs.bodies.ground_flex import GroundFlexBody

        if np.any(self.gravity != 0.0) or any(isinstance(g, GroundFlexBody) for g in self.groups):
            return False
        ground_bodies = {self.body_start[i] for i, g in enumerate(self.groups) if isinstance(g, Ground)}
        pairs = self.constraints.bodies_coupled(self.marker_body)
        for fs in self.force_sets:
            if fs.kind == "load":
                return False
            pairs += fs.bodies_coupled(self.marker_body)
        return not any(a in ground_bodies or b in ground_bodies for a, b in pairs)

    @property
    def linear(self) -> bool:
        """Every body linear (ground-referenced flexible bodies only) and only linear force laws."""
        return (all(g.linear for g in self.groups) and all(fs.kind in ("bushing", "load") for fs in self.force_sets))

    def body_adjacency(self) -> list[set[int]]:
        """For each global body, the bodies whose residual rows its coordinates can change."""
        nb = len(self.body_names)
        adj = [{i} for i in range(nb)]
        pairs = self.constraints.bodies_coupled(self.marker_body)
        for fs in self.force_sets:
            pairs += fs.bodies_coupled(self.marker_body)
        for a, b in pairs:
            adj[a].add(b)
            adj[b].add(a)
        return adj

    # ------------------------------------------------------------------ invariants
    def energy(self, t: float, q: np.ndarray, v: np.ndarray, ms: MarkerStates | None = None) -> tuple[float, float]:
        """(kinetic, potential) energy [J]: bodies (elastic + gravity) and conservative force elements."""
        ms = self.marker_states(q, v) if ms is None else ms
        T = V = 0.0
        for g, qs, vs in zip(self.groups, self.q_slices, self.v_slices):
            if g.nv:
                a, b = g.energy(q[qs], v[vs], self.gravity)
                T += a
                V += b
        for fs in self.force_sets:
            V += fs.potential(ms)
        return T, V

    def momentum(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear (3,) and angular momentum about the origin (3,) of all bodies."""
        p = np.zeros(3)
        L = np.zeros(3)
        for g, qs, vs in zip(self.groups, self.q_slices, self.v_slices):
            if g.nv:
                a, b = g.momentum(q[qs], v[vs])
                p += a
                L += b
        return p, L

    def total_mass(self) -> float:
        m = 0.0
        for g in self.groups:
            if hasattr(g, "m"):
                m += float(np.sum(g.m))
            elif hasattr(g, "terms"):
                m += float(g.terms.mass)
        return m
