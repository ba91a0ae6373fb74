"""Floating-frame inertia invariants from the consistent mass matrix (docs/flexbody-format.md).

The consistent mass of an isoparametric mesh is ``M = m (x) I3`` with the scalar mass matrix
``m_ab = int rho N_a N_b dV``, so every volume integral of a product of two interpolated
fields is exact in the nodal values: ``int rho f g dV = f^T m g``. With the undeformed node
coordinates x0 (n, 3) and the elastic shapes S (3 n, ne) split by component S_k (n, ne):

    mass           m      = 1^T m 1
    first moment   s_k    = 1^T m x0_k
    second moments E0_kl  = x0_k^T m x0_l,   inertia J0 = tr(E0) I - E0
    Ct_k                  = 1^T m S_k
    Ibar_kl               = x0_k^T m S_l
    Sbar_kl               = S_k^T m S_l,     Me = sum_k Sbar_kk
    Cr_i                  = eps_imn Ibar_mn  (column j: int rho x0 x S_j dV)
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cadfem.errors import InputError
from cadfem.flexbody.body import Invariants
from cadfem.flexbody.ffrf import EPS

#: relative tolerance of the check M = m (x) I3
KRON_RTOL = 1e-12


def scalar_mass(M: sp.spmatrix) -> sp.csr_matrix:
    """The scalar mass matrix m (n, n) of a consistent mass M = m (x) I3 (n_dof = 3 n) [kg].

    Raises InputError if M does not have that structure (e.g. a mass with rotary terms).
    """
    Mc = sp.coo_matrix(M)
    if Mc.shape[0] % 3 or Mc.shape[0] != Mc.shape[1]:
        raise InputError(f"mass matrix shape {Mc.shape} is not square with a multiple of 3 rows (x, y, z DOFs)")
    n = Mc.shape[0] // 3
    a, b = Mc.row % 3, Mc.col % 3
    scale = float(np.abs(Mc.data).max()) if Mc.nnz else 0.0
    cross = a != b
    if np.any(cross) and np.abs(Mc.data[cross]).max() > KRON_RTOL * scale:
        raise InputError("mass matrix is not m (x) I3: it couples different components; "
                         "the invariants need a consistent translational mass")
    blocks = []
    for c in range(3):
        sel = (a == c) & (b == c)
        blocks.append(sp.csr_matrix((Mc.data[sel], (Mc.row[sel] // 3, Mc.col[sel] // 3)), shape=(n, n)))
    for c in (1, 2):
        diff = blocks[c] - blocks[0]
        err = abs(diff).max() if diff.nnz else 0.0
        if err > KRON_RTOL * scale:
            raise InputError(f"mass matrix is not m (x) I3: component {c} block deviates by {err / scale:.2e} relative; "
                             "the invariants need a consistent translational mass")
    return blocks[0]


def rigid_invariants(nodes: np.ndarray, m: sp.csr_matrix) -> tuple[float, np.ndarray, np.ndarray]:
    """mass [kg], first moment (3,) [kg m] and inertia tensor (3, 3) about the origin [kg m^2]."""
    x0 = np.asarray(nodes, dtype=np.float64)
    m1 = np.asarray(m @ np.ones(x0.shape[0]))
    mass = float(m1.sum())
    s = m1 @ x0
    E0 = x0.T @ np.asarray(m @ x0)
    E0 = 0.5 * (E0 + E0.T)
    J0 = np.trace(E0) * np.eye(3) - E0
    return mass, s, J0


def inertia_invariants(nodes: np.ndarray, M: sp.spmatrix, shapes: np.ndarray, Ke: np.ndarray,
                       De: np.ndarray | None = None) -> Invariants:
    """The FFRF invariants of a body.

    nodes : (n, 3) undeformed node coordinates in the body frame [m]
    M : (3 n, 3 n) consistent mass [kg]
    shapes : (3 n, ne) elastic mode shapes, node-major DOFs [kg^-1/2]
    Ke : (ne, ne) modal stiffness [1/s^2]; De : (ne, ne) modal damping [1/s] or None
    """
    x0 = np.asarray(nodes, dtype=np.float64)
    n = x0.shape[0]
    S = np.asarray(shapes, dtype=np.float64)
    if S.ndim != 2 or S.shape[0] != 3 * n:
        raise InputError(f"shapes must have shape ({3 * n}, ne), got {S.shape}")
    m = scalar_mass(M)
    mass, s, J0 = rigid_invariants(x0, m)
    Sk = [S[k::3] for k in range(3)]  # (n, ne) each (views)
    m1 = np.asarray(m @ np.ones(n))
    Ct = np.stack([m1 @ Sk[k] for k in range(3)])
    ne = S.shape[1]
    Ibar = np.empty((3, 3, ne))
    Sbar = np.empty((3, 3, ne, ne))
    for l in range(3):  # one (n, ne) product m S_l at a time (a long body's shapes are large)
        mS = np.asarray(m @ Sk[l])
        for k in range(3):
            Ibar[k, l] = x0[:, k] @ mS
        for k in range(l + 1):
            Sbar[k, l] = Sk[k].T @ mS
        del mS
    for k in range(3):
        Sbar[k, k] = 0.5 * (Sbar[k, k] + Sbar[k, k].T)
        for l in range(k + 1, 3):
            Sbar[l, k] = Sbar[k, l].T
    Me = Sbar[0, 0] + Sbar[1, 1] + Sbar[2, 2]
    Cr = np.einsum("imn,mnj->ij", EPS, Ibar)
    Ke = 0.5 * (np.asarray(Ke) + np.asarray(Ke).T)
    if De is not None:
        De = 0.5 * (np.asarray(De) + np.asarray(De).T)
    return Invariants(mass=mass, first_moment=s, center_of_mass=s / mass, inertia=J0, Ct=Ct, Cr=Cr,
                      Me=Me, Ke=Ke, Ibar=Ibar, Sbar=Sbar, De=De)
