"""Fast floating-frame (FFRF) terms of one flexible body from the file's inertia invariants.

The same equations as ``cadfem.flexbody.ffrf`` (docs/flexbody-format.md, "Equations of
motion"), evaluated with the invariants reshaped once so that one call costs a few small
matrix products: ``Sbar`` (3, 3, ne, ne) becomes (9 ne, ne), ``Ibar`` (3, 3, ne) becomes
(9, ne). A test checks both against ``cadfem.flexbody.ffrf`` to round-off.

Generalized velocities ``v = [R_dot (3, global), omega (3, body), q_dot (ne)]``.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from cadfem.flexbody import FlexBody
from mbs.bodies.rotation import cross, skew

_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0


@dataclass(frozen=True)
class FFRFTerms:
    """Reshaped invariants of one body.

    mass [kg]; s0 (3,) [kg m]; E0 (3, 3) second moments of the undeformed body [kg m^2];
    Ct (3, ne); Ibar9 (9, ne) = Ibar[k, l] rows; IbarT9 (9, ne) = Ibar[l, k] rows;
    Sbar9 (9 ne, ne) = Sbar[k, l] stacked; Me, Ke, De (ne, ne) (De zeros when undamped).
    """

    mass: float
    s0: np.ndarray
    E0: np.ndarray
    Ct: np.ndarray
    Ibar9: np.ndarray
    IbarT9: np.ndarray
    Sbar9: np.ndarray
    Me: np.ndarray
    Ke: np.ndarray
    De: np.ndarray
    damped: bool

    @property
    def ne(self) -> int:
        return int(self.Ct.shape[1])

    @staticmethod
    def from_body(body: FlexBody) -> FFRFTerms:
        inv = body.invariants
        ne = inv.n_elastic
        J0 = np.asarray(inv.inertia)
        E0 = 0.5 * np.trace(J0) * np.eye(3) - J0
        Ibar = np.asarray(inv.Ibar)
        De = np.zeros((ne, ne)) if inv.De is None else np.asarray(inv.De)
        return FFRFTerms(
            mass=float(inv.mass), s0=np.asarray(inv.first_moment).copy(), E0=E0, Ct=np.asarray(inv.Ct).copy(),
            Ibar9=Ibar.reshape(9, ne).copy(), IbarT9=np.transpose(Ibar, (1, 0, 2)).reshape(9, ne).copy(),
            Sbar9=np.asarray(inv.Sbar).reshape(9 * ne, ne).copy(), Me=np.asarray(inv.Me).copy(), Ke=np.asarray(inv.Ke).copy(), De=De,
            damped=inv.De is not None and bool(np.any(De != 0.0)),
        )

    # ------------------------------------------------------------------ pieces
    def _Sq(self, q: np.ndarray) -> np.ndarray:
        """(3, 3, ne) T[k, l] = Sbar[k, l] @ q."""
        return (self.Sbar9 @ q).reshape(3, 3, self.ne)

    def first_moment(self, q: np.ndarray) -> np.ndarray:
        """(3,) s(q) = s0 + Ct q [kg m] (body frame)."""
        return self.s0 + self.Ct @ q

    def inertia(self, q: np.ndarray, T: np.ndarray | None = None) -> np.ndarray:
        """(3, 3) J(q) about the frame origin [kg m^2]."""
        T = self._Sq(q) if T is None else T
        lin = (self.Ibar9 @ q).reshape(3, 3)
        E = self.E0 + lin + lin.T + T @ q
        return np.trace(E) * np.eye(3) - E

    def rotational_coupling(self, q: np.ndarray, T: np.ndarray | None = None) -> np.ndarray:
        """(3, ne) Cr(q): Cr[i, j] = eps_imn (Ibar[m, n, j] + T[n, m, j])."""
        T = self._Sq(q) if T is None else T
        Nc = self.Ibar9.reshape(3, 3, -1) + np.transpose(T, (1, 0, 2))
        return np.einsum("imn,mnj->ij", _EPS, Nc)

    # ------------------------------------------------------------------ M(q), Q_v, Q_e
    def mass_matrix(self, q: np.ndarray, A: np.ndarray) -> np.ndarray:
        """(6 + ne, 6 + ne) M(q) for v = [R_dot, omega, q_dot]; A (3, 3) body -> global."""
        ne = self.ne
        T = self._Sq(q)
        s = self.first_moment(q)
        M = np.empty((6 + ne, 6 + ne))
        M[:3, :3] = self.mass * np.eye(3)
        M[:3, 3:6] = -A @ skew(s)
        M[:3, 6:] = A @ self.Ct
        J = self.inertia(q, T)
        M[3:6, 3:6] = 0.5 * (J + J.T)
        M[3:6, 6:] = self.rotational_coupling(q, T)
        M[6:, 6:] = self.Me
        M[3:, :3] = M[:3, 3:].T
        M[6:, 3:6] = M[3:6, 6:].T
        return M

    def quadratic_velocity(self, q: np.ndarray, omega: np.ndarray, qdot: np.ndarray, A: np.ndarray) -> np.ndarray:
        """(6 + ne,) Q_v (docs/flexbody-format.md): centrifugal, Coriolis and gyroscopic terms."""
        ne = self.ne
        w = omega
        T = self._Sq(q)
        s = self.first_moment(q)
        J = self.inertia(q, T)
        ct_qd = self.Ct @ qdot
        out = np.empty(6 + ne)
        out[:3] = -A @ (cross(w, cross(w, s)) + 2.0 * cross(w, ct_qd))
        # P_kl = Ibar_kl . qd + q^T Sbar_kl qd ; (T @ qd)[k, l] = q^T Sbar_lk qd
        P = (self.Ibar9 @ qdot).reshape(3, 3) + (T @ qdot).T
        out[3:6] = -(cross(w, J @ w) + 2.0 * (np.trace(P) * w - P.T @ w))
        # N_kl[j] = Ibar_lk[j] + T[k, l, j]
        N = self.IbarT9.reshape(3, 3, ne) + T
        ww = np.outer(w, w).ravel()
        centrifugal = ww @ N.reshape(9, ne) - (w @ w) * (N[0, 0] + N[1, 1] + N[2, 2])
        W = skew(w).ravel()  # sum_m eps_kmn w_m = (w~)_kn
        coriolis = 2.0 * (W @ (self.Sbar9 @ qdot).reshape(9, ne))
        out[6:] = -(centrifugal + coriolis)
        return out

    def elastic_forces(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """(ne,) -Ke q - De q_dot."""
        f = -(self.Ke @ q)
        if self.damped:
            f -= self.De @ qdot
        return f


#: the terms made so far, by body object: (a weak reference to the body, its terms)
_SHARED: dict[int, tuple[weakref.ref, FFRFTerms]] = {}


def shared_terms(body: FlexBody) -> FFRFTerms:
    """``FFRFTerms.from_body(body)``, made once per body object: the cells of a long rail, made
    from one file (read once, mbs.scenario.build.read_body), share one set instead of a copy
    each (the Sbar invariants alone are 9 ne^2 numbers, 0.26 MB for 60 modes). The terms are
    never modified after they are made."""
    key = id(body)
    hit = _SHARED.get(key)
    if hit is not None and hit[0]() is body:
        return hit[1]
    terms = FFRFTerms.from_body(body)
    _SHARED[key] = (weakref.ref(body, lambda _ref, k=key: _SHARED.pop(k, None)), terms)
    return terms

