"""Unilateral node-to-plane contact against a rigid, moving obstacle (penalty or augmented
Lagrange), with tangential ties, Coulomb friction and a compliant obstacle support; bonded
node springs to a rigid base.

For a candidate node at current position ``x = X + u`` and an obstacle plane through
``p = point + lambda * motion + w * e`` with unit normal ``n`` (pointing out of the obstacle,
towards the body), the gap is ``g = n . (x - p)``. The normal force of the obstacle on the node
is ``N n`` with

    N = max(0, m - k g)            (m = 0: pure penalty; m: augmented-Lagrange multiplier)

so a node in contact is pushed out and a node that is pulled away carries no force at all
(the contact releases). A node touching (g <= TOUCH = 1e-14 m: coordinates round-off, no force) counts as in contact
with zero force, so that a body resting on its supports at the start has a regular tangent. Its
contribution to the tangent of the residual ``f_int - f_ext - f_c`` is ``k n n^T`` while in
contact. ``k`` may differ per node: with ``augmented=False`` it is a physical spring (an
elastic foundation, e.g. a plastic seat), not a penalty, and no multiplier is ever added.

Tangential behaviour, with ``P = I - n n^T`` and a tangential stiffness ``k_t``:

- *stuck* nodes are tied to a material point ``a`` of the obstacle, ``f_t = -k_t P (x - a)``,
  whether in contact or not (no sliding, no limit: a bonded or fully sticking contact);
- with ``friction = mu > 0`` every other node in contact follows Coulomb's law with an elastic
  stick (return mapping): with its *anchor* a (the point of the obstacle where it last stuck)
  and ``d = P (x - a)``, ``f_t = -k_f d`` while ``k_f |d| <= mu N*`` (stick), else
  ``f_t = -mu N* d / |d|`` (slip; tangent ``mu N* / |d| (P - d^ d^T)``). ``k_f`` is the
  tangential contact stiffness of the stick (``friction_stiffness``). The anchors are history:
  they move only in :meth:`PlaneContact.commit`, at the end of a converged load step (a sliding
  node's anchor follows it to the limit). ``N*``, the normal force of the friction limit, is the
  normal force of the last converged Newton pass, updated in :meth:`PlaneContact.augment`
  between passes (a fixed point on the normal force): within a pass the friction law depends on
  the tangential motion only and its tangent is exact and symmetric. The friction state, not
  the current contact set, decides which nodes carry friction in a pass, so the friction forces
  stay continuous while the normal active set settles. ``friction = inf``: no slip while in
  contact (bonded tangentially, free to lift).

A compliant support (:class:`ObstacleSupport`) lets the whole obstacle give way along ``e`` by
``w = deflection(share * F)``, F the force the nodes push it with along ``e`` (a rail foot on its
rail pad, pressed by the two clamps of a rail seat: share 2). ``w`` is updated in
:meth:`PlaneContact.augment` too: a fixed-point iteration, which converges fast when the
support is much stiffer than the body (the pad against the clamp: ~1:50).

:class:`NodeSprings` is the bonded counterpart: bilateral linear springs from nodes to anchored
points of a rigid base (an elastic foundation glued to the body), with the same solver
interface and a state that never changes.

The per-contact *state* the solver carries (``multipliers``) is one float array:
``[m (k), (anchor relative to the obstacle (3), N*) per node (4 k) if friction > 0, w (1) if
support]``;
:meth:`PlaneContact.initial_multipliers` gives the state of an untouched contact. All
operations are vectorized over the candidate nodes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from cadfem.errors import InputError

#: gap [m] up to which a node counts as touching the obstacle (in contact with zero force)
TOUCH = 1e-14
#: relative change of the friction limit's normal forces below which their update converged
FRICTION_RTOL = 1e-3
#: state entries per frictional node: anchor (3), N*
FRICTION_STATE = 4


def _vec3(value, what: str) -> np.ndarray:
    v = np.asarray(value, dtype=np.float64).ravel()
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InputError(f"{what} must be three finite numbers, got {value!r}")
    return v


def _node_list(nodes, name: str, what: str) -> np.ndarray:
    """(k,) int64 node indices of a contact / spring set: non-empty, no node twice."""
    out = np.asarray(nodes, dtype=np.int64).ravel()
    if out.size == 0:
        raise InputError(f"{name}: no {what} nodes")
    if np.unique(out).size != out.size:
        raise InputError(f"{name}: a {what} node is listed twice")
    return out


def _unit_normal(normal, name: str) -> np.ndarray:
    """The unit vector of ``normal`` (3,) (InputError for a zero vector)."""
    n = _vec3(normal, f"{name}: normal")
    norm = float(np.linalg.norm(n))
    if norm < 1e-12:
        raise InputError(f"{name}: normal must not be zero")
    return n / norm


def _per_node(value, k: int, what: str) -> float | np.ndarray:
    """A positive stiffness, scalar or one per node (k,)."""
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 0:
        v = float(a)
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"{what} must be a positive stiffness [N/m], got {value!r}")
        return v
    a = a.ravel()
    if a.shape != (k,):
        raise InputError(f"{what} must be a scalar or one value per node ({k}), got {a.size} values")
    if not (np.all(np.isfinite(a)) and np.all(a > 0)):
        raise InputError(f"{what} must be positive stiffnesses [N/m]")
    a = a.copy()
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class ObstacleSupport:
    """Compliant support of a rigid obstacle (see the module docstring).

    direction : (3,) direction of the support's deflection w (normalized here), e.g. +z for a
        rail foot pressed down into its pad
    deflection : F [N] -> w [m], the support's characteristic (F >= 0), e.g. RailPad.deflection
    share : number of identical bodies loading the support (F = share x this body's force)
    name : label for reports
    """

    direction: np.ndarray
    deflection: Callable[[float], float]
    share: float = 1.0
    name: str = "support"

    def __post_init__(self) -> None:
        e = _vec3(self.direction, f"{self.name}: direction")
        if np.linalg.norm(e) < 1e-12:
            raise InputError(f"{self.name}: direction must not be zero")
        object.__setattr__(self, "direction", e / np.linalg.norm(e))
        if not callable(self.deflection):
            raise InputError(f"{self.name}: deflection must be a callable F [N] -> w [m]")
        if not (np.isfinite(self.share) and self.share > 0):
            raise InputError(f"{self.name}: share must be a positive number, got {self.share!r}")


@dataclass(frozen=True)
class PlaneContact:
    """Nodes against a rigid plane.

    nodes : (k,) candidate node indices
    point : (3,) a point of the plane at lambda = 0 [m]
    normal : (3,) normal pointing out of the obstacle, towards the body (normalized here)
    penalty : normal stiffness per node [N/m], scalar or (k,)
    motion : (3,) obstacle translation reached at lambda = 1 [m]
    stuck : (k,) bool, nodes tied tangentially to the obstacle (default none)
    anchors : (k, 3) material points of the obstacle the stuck nodes are tied to, at
        lambda = 0 [m] (default: the nodes' reference positions)
    tangential_penalty : stiffness of the tangential ties and of the friction stick per node
        [N/m], scalar or (k,) (default = penalty)
    tolerance : penetration [m] accepted by the augmented-Lagrange updates; also the anchor
        and support movement below which their updates count as converged
    name : label for reports
    augmented : False: the normal stiffness is a physical spring (no multiplier updates)
    friction : Coulomb coefficient mu of the nodes that are not stuck (0: frictionless)
    support : ObstacleSupport of the obstacle, or None (rigidly guided obstacle)
    friction_stiffness : tangential stiffness of the frictional stick per node [N/m], scalar
        or (k,) (default = tangential_penalty)
    """

    nodes: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    penalty: float | np.ndarray
    motion: np.ndarray = field(default_factory=lambda: np.zeros(3))
    stuck: np.ndarray | None = None
    anchors: np.ndarray | None = None
    tangential_penalty: float | np.ndarray | None = None
    tolerance: float = 1e-7
    name: str = "contact"
    augmented: bool = True
    friction: float = 0.0
    support: ObstacleSupport | None = None
    friction_stiffness: float | np.ndarray | None = None

    def __post_init__(self) -> None:
        nodes = _node_list(self.nodes, self.name, "contact")
        n = _unit_normal(self.normal, self.name)
        object.__setattr__(self, "penalty", _per_node(self.penalty, nodes.size, f"{self.name}: penalty"))
        stuck = np.zeros(nodes.size, dtype=bool) if self.stuck is None else np.asarray(self.stuck, dtype=bool).ravel()
        if stuck.shape != nodes.shape:
            raise InputError(f"{self.name}: stuck must have one flag per node ({nodes.size})")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "normal", n)
        object.__setattr__(self, "point", _vec3(self.point, f"{self.name}: point"))
        object.__setattr__(self, "motion", _vec3(self.motion, f"{self.name}: motion"))
        object.__setattr__(self, "stuck", stuck)
        if self.anchors is not None:
            a = np.asarray(self.anchors, dtype=np.float64)
            if a.shape != (nodes.size, 3):
                raise InputError(f"{self.name}: anchors must have shape ({nodes.size}, 3)")
            object.__setattr__(self, "anchors", a)
        kt = self.penalty if self.tangential_penalty is None else self.tangential_penalty
        object.__setattr__(self, "tangential_penalty",
                           _per_node(kt, nodes.size, f"{self.name}: tangential_penalty"))
        kf = self.tangential_penalty if self.friction_stiffness is None else self.friction_stiffness
        object.__setattr__(self, "friction_stiffness",
                           _per_node(kf, nodes.size, f"{self.name}: friction_stiffness"))
        if not (self.friction >= 0):  # math.inf: no slip while in contact (bonded, free to lift)
            raise InputError(f"{self.name}: friction must be a coefficient >= 0 (inf: no slip), got {self.friction!r}")
        if self.support is not None and not isinstance(self.support, ObstacleSupport):
            raise InputError(f"{self.name}: support must be an ObstacleSupport")

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.size)

    # ------------------------------------------------------------------------------ state

    @property
    def state_size(self) -> int:
        """Length of the state array: k multipliers, 4 k friction entries (anchor (3), normal
        force N* of the friction limit), 1 with a support."""
        k = self.n_nodes
        return k + (FRICTION_STATE * k if self.friction > 0 else 0) + (1 if self.support is not None else 0)

    def initial_multipliers(self) -> np.ndarray:
        """State of an untouched contact: zero multipliers, no anchors (NaN), no friction
        capacity, w = 0."""
        s = np.zeros(self.state_size)
        if self.friction > 0:
            s[self.n_nodes : (1 + FRICTION_STATE) * self.n_nodes].reshape(-1, FRICTION_STATE)[:, :3] = np.nan
        return s

    def _split(self, state) -> tuple[np.ndarray, np.ndarray | None, float]:
        s = np.asarray(state, dtype=np.float64).ravel()
        k = self.n_nodes
        if s.size == k and self.state_size != k:
            s = np.concatenate([s, self.initial_multipliers()[k:]])  # multipliers only: no history
        if s.size != self.state_size:
            raise InputError(f"{self.name}: contact state must have {self.state_size} values, got {s.size}")
        anchors = s[k : (1 + FRICTION_STATE) * k].reshape(k, FRICTION_STATE) if self.friction > 0 else None
        w = float(s[-1]) if self.support is not None else 0.0
        return s[:k], anchors, w

    def _pack(self, m: np.ndarray, anchors: np.ndarray | None, w: float) -> np.ndarray:
        parts = [m]
        if self.friction > 0:
            parts.append(anchors.ravel())
        if self.support is not None:
            parts.append(np.array([w]))
        return np.concatenate(parts)

    def support_deflection(self, state) -> float:
        """The support's deflection w [m] in a state (0 without a support)."""
        return self._split(state)[2]

    def _offset(self, lam: float, w: float) -> np.ndarray:
        off = lam * self.motion
        if self.support is not None:
            off = off + w * self.support.direction
        return off

    # --------------------------------------------------------------------------- kinematics

    def positions(self, X: np.ndarray, u: np.ndarray) -> np.ndarray:
        """(k, 3) current positions of the candidate nodes [m]; X (n_nodes, 3), u (n_dof,)."""
        return X[self.nodes] + np.asarray(u).reshape(-1, 3)[self.nodes]

    def gaps(self, X: np.ndarray, u: np.ndarray, lam: float = 0.0, state=None) -> np.ndarray:
        """(k,) signed gaps [m]: > 0 open, < 0 penetrating (state: for the support's w)."""
        w = 0.0 if state is None else self._split(state)[2]
        x = self.positions(X, u)
        return (x - (self.point + self._offset(lam, w))) @ self.normal

    # ------------------------------------------------------------------------------- forces

    def forces(self, X: np.ndarray, u: np.ndarray, lam: float, multipliers: np.ndarray,
               keep: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Obstacle forces on the nodes and their residual tangent.

        X : (n_nodes, 3) reference coordinates [m]; u : (n_dof,) displacements [m]
        lam : load factor; multipliers : the contact state (multipliers (k,) or the full
            state of :meth:`initial_multipliers`)
        keep : (k,) bool, a frozen active set: these nodes are held in contact whatever their
            gap (N = m - k g may turn negative) and no other node is: the predictor of the first
            iteration of a load step (the contact set of the start state), so that a node in
            contact follows a moving obstacle and a node that the obstacle's jump alone would
            make penetrate is not pushed before the body has deformed (None: the unilateral law
            for every node)

        Returns f (k, 3) [N] and blocks (k, 3, 3) [N/m] to add to the tangent's node diagonal.
        """
        m, anchors, w = self._split(multipliers)
        n = self.normal
        kn = np.broadcast_to(self.penalty, (self.n_nodes,))
        x = self.positions(X, u)
        off = self._offset(lam, w)
        g = (x - (self.point + off)) @ n
        N = m - kn * g
        if keep is not None:  # the frozen active set of a predictor iteration
            loaded = np.asarray(keep, dtype=bool)
            active = loaded
        else:
            loaded = N > 0.0
            active = loaded | (g <= TOUCH)  # touching nodes: in contact, no force
        N = np.where(loaded, N, 0.0)
        f = N[:, None] * n[None, :]
        blocks = np.zeros((self.n_nodes, 3, 3))
        blocks[active] = kn[active, None, None] * np.outer(n, n)
        if not (self.stuck.any() or self.friction > 0):
            return f, blocks
        P = np.eye(3) - np.outer(n, n)
        kt = np.broadcast_to(self.tangential_penalty, (self.n_nodes,))
        if self.stuck.any():
            a = (X[self.nodes] if self.anchors is None else self.anchors) + off
            d = (x - a) @ P  # tangential offset (P symmetric)
            s = self.stuck
            f[s] -= kt[s, None] * d[s]
            blocks[s] += kt[s, None, None] * P
        if self.friction > 0:
            # the friction state (not the current contact set) decides which nodes carry
            # friction in a pass: the friction forces stay continuous while the normal active
            # set settles
            fr = ~self.stuck & np.isfinite(anchors[:, 0])
            if fr.any():
                kf = np.broadcast_to(self.friction_stiffness, (self.n_nodes,))[fr]
                d = (x[fr] - (anchors[fr, :3] + off)) @ P
                t = -kf[:, None] * d
                tn = np.linalg.norm(t, axis=1)
                lim = (self.friction * anchors[fr, 3] if np.isfinite(self.friction)
                       else np.full(tn.size, np.inf))
                slip = tn > lim  # return mapping onto the Coulomb cone of this pass
                scale = np.ones(tn.size)
                scale[slip] = lim[slip] / tn[slip]
                f[fr] += scale[:, None] * t
                bl = kf[:, None, None] * P
                if slip.any():
                    dn = np.linalg.norm(d[slip], axis=1)
                    dh = d[slip] / dn[:, None]
                    bl[slip] = (lim[slip] / dn)[:, None, None] * (P - dh[:, :, None] * dh[:, None, :])
                blocks[fr] += bl
        return f, blocks

    def augment(self, X: np.ndarray, u: np.ndarray, lam: float, multipliers: np.ndarray
                ) -> tuple[np.ndarray, bool]:
        """State update between Newton passes: returns (new state, converged).

        - multipliers (Uzawa, ``m <- N``) unless ``augmented`` is False: converged when no
          multiplier changes by more than ``penalty * tolerance``, i.e. every node in contact
          lies within ``tolerance`` of the plane and no released node keeps a multiplier;
        - friction anchors: a node that has come into contact is anchored where it is, a
          sliding node's anchor follows it to the Coulomb limit, a released node loses its
          anchor; converged when no anchor moves by more than ``tolerance``;
        - support: ``w <- deflection(share * F)``; converged when w changes by at most
          ``tolerance``.
        """
        m, anchors, w = self._split(multipliers)
        kn = np.broadcast_to(self.penalty, (self.n_nodes,))
        x = self.positions(X, u)
        off = self._offset(lam, w)
        n = self.normal
        g = (x - (self.point + off)) @ n
        N = np.maximum(0.0, m - kn * g)  # the normal force of the converged pass
        done = True
        m_new = m
        if self.augmented:
            m_new = N
            done = bool(np.max(np.abs(N - m) - kn * self.tolerance, initial=-1.0) <= 0.0)
        a_new = anchors
        if self.friction > 0:
            a_new, f_done = self._friction_update(x - off, N, g, anchors)
            done = done and f_done
        w_new = w
        if self.support is not None:
            e = self.support.direction
            F = float(self.support.share * np.sum(-N * (n @ e)))
            w_new = float(self.support.deflection(max(F, 0.0)))
            done = done and abs(w_new - w) <= self.tolerance
        return self._pack(m_new, a_new, w_new), done

    def _friction_update(self, rel: np.ndarray, N: np.ndarray, g: np.ndarray, anchors: np.ndarray
                         ) -> tuple[np.ndarray, bool]:
        """Friction state update after a converged pass.

        rel : (k, 3) node positions relative to the obstacle [m]; N : (k,) normal forces [N];
        g : (k,) gaps [m]; anchors : (k, 4) friction state (anchor, N*)

        A node that has come into contact (loaded, or within ``tolerance`` of the obstacle)
        is anchored where it is, a released node loses its state, N* becomes the normal force
        of the pass. Converged when no node comes or goes and no N* changes by more than
        FRICTION_RTOL of the largest. (Anchors of sliding nodes move in :meth:`commit`.)
        """
        new = anchors.copy()
        inside = ((N > 0.0) | (g <= max(self.tolerance, TOUCH))) & ~self.stuck
        had = np.isfinite(anchors[:, 0])
        new[~inside] = np.nan
        new[~inside, 3] = 0.0
        new[inside, 3] = N[inside]
        fresh = inside & ~had
        new[fresh, :3] = rel[fresh]
        done = bool(np.array_equal(inside, had))
        if done and np.isfinite(self.friction):
            scale = max(float(new[:, 3].max(initial=0.0)), 1.0)
            done = float(np.max(np.abs(new[:, 3] - anchors[:, 3]), initial=0.0)) <= FRICTION_RTOL * scale
        return new, done

    def commit(self, X: np.ndarray, u: np.ndarray, lam: float, multipliers: np.ndarray) -> np.ndarray:
        """The state at the end of a converged load step: every sliding node's anchor follows
        it to the Coulomb limit (``|k_f P (x - a)| = mu N*``), the history of the next step."""
        if self.friction <= 0 or not np.isfinite(self.friction):
            return np.asarray(multipliers, dtype=np.float64).copy()
        m, anchors, w = self._split(multipliers)
        new = anchors.copy()
        on = np.isfinite(anchors[:, 0]) & ~self.stuck
        if on.any():
            P = np.eye(3) - np.outer(self.normal, self.normal)
            kf = np.broadcast_to(self.friction_stiffness, (self.n_nodes,))[on]
            rel = (self.positions(X, u) - self._offset(lam, w))[on]
            d = (rel - anchors[on, :3]) @ P
            dn = np.linalg.norm(d, axis=1)
            lim = self.friction * anchors[on, 3] / kf  # stick offset at the limit [m]
            over = dn > lim
            a = anchors[on, :3].copy()
            a[over] = rel[over] - (lim[over] / dn[over])[:, None] * d[over]
            new[np.nonzero(on)[0], :3] = a
        return self._pack(m.copy(), new, w)

    def in_contact(self, X: np.ndarray, u: np.ndarray, lam: float, multipliers: np.ndarray) -> np.ndarray:
        """(k,) bool: nodes carrying a normal force or touching the obstacle (g <= TOUCH)."""
        m, _, _ = self._split(multipliers)
        g = self.gaps(X, u, lam, multipliers)
        return (m - np.broadcast_to(self.penalty, (self.n_nodes,)) * g > 0.0) | (g <= TOUCH)

    def prepare(self, X: np.ndarray, u: np.ndarray, lam: float, multipliers: np.ndarray) -> np.ndarray:
        """The state with an anchor for every frictional node in contact (touching included)
        that has none: the solver calls it before the first load step, so that a body resting
        on frictional supports is held tangentially from its first iteration."""
        if self.friction <= 0:
            return np.asarray(multipliers, dtype=np.float64).copy()
        m, anchors, w = self._split(multipliers)
        off = self._offset(lam, w)
        x = self.positions(X, u)
        g = (x - (self.point + off)) @ self.normal
        inside = ((m - np.broadcast_to(self.penalty, (self.n_nodes,)) * g > 0.0) | (g <= TOUCH)) & ~self.stuck
        a_new = anchors.copy()
        fresh = inside & ~np.isfinite(anchors[:, 0])
        a_new[fresh, :3] = (x - off)[fresh]
        return self._pack(m.copy(), a_new, w)

    def normal_forces(self, f: np.ndarray) -> np.ndarray:
        """(k,) normal components [N] of the forces returned by :meth:`forces`."""
        return np.asarray(f) @ self.normal


def penalty_stiffness(E: float, element_size: float, factor: float = 50.0) -> float:
    """A normal penalty per node [N/m]: ``factor * E * h`` (E [Pa], h element size [m]): stiff
    enough that penetrations are ~1/factor of the local elastic compression, soft enough to keep
    the Newton systems well conditioned."""
    if not (E > 0 and element_size > 0 and factor > 0):
        raise InputError("penalty_stiffness needs positive E, element size and factor")
    return float(factor * E * element_size)


@dataclass(frozen=True)
class NodeSprings:
    """Bilateral linear springs tying nodes to material points of a rigid base: an elastic
    foundation bonded to the body (e.g. a clamp loop moulded into the groove of a plastic
    seat, study Table 8: clamp / guide plate "bonded").

    The force of the base on node i at current position x_i is

        f_i = -(kn_i n n^T + kt_i (I - n n^T)) (x_i - a_i - lambda * motion)

    with a_i its anchor (default: the node's reference position, the base fitted to the body
    as made): pushing and pulling alike, no release, no sliding. It offers the solver the
    interface of :class:`PlaneContact` (a state of k zeros that never changes), so it sits in
    the ``contacts`` list.

    nodes : (k,) node indices; normal : (3,) base normal (normalized here)
    normal_stiffness, tangential_stiffness : per node [N/m], scalar or (k,)
    anchors : (k, 3) anchor points [m] at lambda = 0, default the nodes' reference positions
    motion : (3,) base translation at lambda = 1 [m]; name : label for reports
    """

    nodes: np.ndarray
    normal: np.ndarray
    normal_stiffness: float | np.ndarray
    tangential_stiffness: float | np.ndarray
    anchors: np.ndarray | None = None
    motion: np.ndarray = field(default_factory=lambda: np.zeros(3))
    name: str = "springs"

    def __post_init__(self) -> None:
        nodes = _node_list(self.nodes, self.name, "spring")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "normal", _unit_normal(self.normal, self.name))
        object.__setattr__(self, "motion", _vec3(self.motion, f"{self.name}: motion"))
        object.__setattr__(self, "normal_stiffness",
                           _per_node(self.normal_stiffness, nodes.size, f"{self.name}: normal_stiffness"))
        object.__setattr__(self, "tangential_stiffness",
                           _per_node(self.tangential_stiffness, nodes.size, f"{self.name}: tangential_stiffness"))
        if self.anchors is not None:
            a = np.asarray(self.anchors, dtype=np.float64)
            if a.shape != (nodes.size, 3) or not np.all(np.isfinite(a)):
                raise InputError(f"{self.name}: anchors must be finite with shape ({nodes.size}, 3)")
            object.__setattr__(self, "anchors", a)

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.size)

    @property
    def penalty(self) -> np.ndarray:
        """The normal stiffness per node [N/m] (the solver's round-off estimate reads it)."""
        return np.broadcast_to(self.normal_stiffness, (self.n_nodes,))

    @property
    def point(self) -> np.ndarray:
        return np.zeros(3)

    @property
    def state_size(self) -> int:
        return self.n_nodes

    def initial_multipliers(self) -> np.ndarray:
        return np.zeros(self.n_nodes)

    def _tensors(self) -> np.ndarray:
        n = self.normal
        nn = np.outer(n, n)
        kn = np.broadcast_to(self.normal_stiffness, (self.n_nodes,))
        kt = np.broadcast_to(self.tangential_stiffness, (self.n_nodes,))
        return kn[:, None, None] * nn + kt[:, None, None] * (np.eye(3) - nn)

    def positions(self, X: np.ndarray, u: np.ndarray) -> np.ndarray:
        """(k, 3) current positions of the nodes [m]."""
        return X[self.nodes] + np.asarray(u).reshape(-1, 3)[self.nodes]

    def forces(self, X: np.ndarray, u: np.ndarray, lam: float, multipliers=None,
               keep: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Base forces on the nodes (k, 3) [N] and their tangent blocks (k, 3, 3) [N/m]
        (``multipliers`` and ``keep`` are accepted for the contact interface and ignored)."""
        a = (X[self.nodes] if self.anchors is None else self.anchors) + lam * self.motion
        K = self._tensors()
        f = -np.einsum("kij,kj->ki", K, self.positions(X, u) - a)
        return f, K

    def augment(self, X, u, lam, multipliers) -> tuple[np.ndarray, bool]:
        return np.asarray(multipliers, dtype=np.float64).copy(), True

    def commit(self, X, u, lam, multipliers) -> np.ndarray:
        return np.asarray(multipliers, dtype=np.float64).copy()

    def prepare(self, X, u, lam, multipliers) -> np.ndarray:
        return np.asarray(multipliers, dtype=np.float64).copy()

    def in_contact(self, X, u, lam, multipliers) -> np.ndarray:
        """No active set to freeze: (k,) False."""
        return np.zeros(self.n_nodes, dtype=bool)

    def support_deflection(self, state) -> float:
        return 0.0

    def normal_forces(self, f: np.ndarray) -> np.ndarray:
        """(k,) normal components [N] (negative: the base pulls the node)."""
        return np.asarray(f) @ self.normal
