"""Geometrically nonlinear statics: total Lagrangian St Venant-Kirchhoff hex8 / hex20 elements
and a Newton solver with load stepping and step cutting.

Kinematics (reference configuration X, displacement u, all per quadrature point):
``F = I + grad_X u``, Green-Lagrange strain ``E = (F^T F - I) / 2``, second Piola-Kirchhoff
stress ``S = lambda tr(E) I + 2 mu E`` (St Venant-Kirchhoff: linear in E, exact for large
rotations, meant for small strains). Internal force and consistent tangent:

    f_a,i = int  F_iJ S_JL dN_a/dX_L  dV0                     = int B^T S dV0
    K     = int  B^T D B dV0  +  int  dN_a/dX_J S_JL dN_b/dX_L delta_ik dV0

with ``B`` the (6, 3 nn) strain-displacement matrix of ``dE = sym(F^T grad dU)`` (Voigt order
xx, yy, zz, yz, xz, xy; engineering shear). At ``u = 0`` the tangent is the linear stiffness.
Every element of a chunk and every quadrature point is evaluated in one batched pass (no
Python loop over elements or points). The element matrices are summed into the node-block
pattern of :mod:`cadfem.fe.assembly` (one ``bincount`` per 3x3 block component).

:func:`solve_static_nonlinear` drives a model along a load factor 0 -> 1 (prescribed
displacements, nodal forces and moving contact obstacles all scale with it), with Newton
iterations in each step, larger steps after easy convergence and halved steps after a failure;
when the step falls below ``min_step`` it raises SolverError stating the load reached.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from cadfem.errors import InputError, MeshError, SolverError
from cadfem.fe.assembly import node_pattern
from cadfem.fe.element_matrices import element_type_of, gauss_rule, shape_gradients
from cadfem.fe.material import IsotropicMaterial
from cadfem.fe.shape import reference_nodes
from cadfem.mesh.model import HexMesh

#: Voigt pairs (J, L) in the order xx, yy, zz, yz, xz, xy
_VOIGT_PAIRS = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))


# ------------------------------------------------------------------------------- element kernel


def svk_stress(H: np.ndarray, lam: float, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """Green-Lagrange strain and second Piola-Kirchhoff stress of St Venant-Kirchhoff.

    H : (..., 3, 3) displacement gradients du_i/dX_j (F = I + H); lam, mu : Lame parameters [Pa]

    Returns E (..., 3, 3) [-] and S (..., 3, 3) [Pa]. E = (H + H^T + H^T H) / 2 is formed from
    H, not as (F^T F - I) / 2, which would lose the small strains to cancellation.
    """
    Ht = np.swapaxes(H, -1, -2)
    E = 0.5 * (H + Ht + Ht @ H)
    tr = E[..., 0, 0] + E[..., 1, 1] + E[..., 2, 2]
    S = 2.0 * mu * E
    for i in range(3):
        S[..., i, i] += lam * tr
    return E, S


def _voigt(S: np.ndarray) -> np.ndarray:
    """(..., 3, 3) symmetric tensor -> (..., 6) Voigt vector (tensor components)."""
    return np.stack([S[..., j, l] for j, l in _VOIGT_PAIRS], axis=-1)


def element_force_tangent(
    G: np.ndarray, wdv: np.ndarray, ue: np.ndarray, lam: float, mu: float,
    *, tangent: bool = True,
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """Internal forces and tangents of a batch of TL SVK elements.

    G : (ne, q, nn, 3) reference shape gradients dN_a/dX_J [1/m]
    wdv : (ne, q) quadrature weights x det J [m^3]
    ue : (ne, nn, 3) nodal displacements [m]; lam, mu : Lame parameters [Pa]
    tangent : also return the tangent

    Returns
    -------
    f_e : (ne, nn, 3) internal nodal forces [N]
    kc : (ne, 3, 3, nn, nn) tangent, component-major ``kc[e, i, k, a, b]`` [N/m], or None
    detF : (ne, q) Jacobians of the deformation [-]

    With the isotropic C and h_a = F grad N_a, the consistent tangent per point is
    ``lam h_ai h_bk + mu h_ak h_bi + mu (F F^T)_ik (grad N_a . grad N_b) + delta_ik grad N_a S grad N_b``
    (material + geometric part), evaluated with batched matrix products.
    """
    ne, q, nn, _ = G.shape
    Hu = np.swapaxes(ue, 1, 2)[:, None, :, :] @ G  # (ne, q, 3, 3): du_i/dX_j
    _, S = svk_stress(Hu, lam, mu)
    F = Hu.copy()
    F[..., 0, 0] += 1.0
    F[..., 1, 1] += 1.0
    F[..., 2, 2] += 1.0
    detF = np.linalg.det(F)
    P = F @ S  # first Piola-Kirchhoff stress (ne, q, 3, 3)
    w = wdv[:, :, None, None]
    f = np.sum((G @ np.swapaxes(P, -1, -2)) * w, axis=1)  # (ne, nn, 3): int P_iJ dN_a/dX_J
    if not tangent:
        return f, None, detF
    H = G @ np.swapaxes(F, -1, -2)  # (ne, q, nn, 3): h_ai = F_iJ dN_a/dX_J
    Hc = np.ascontiguousarray(H.transpose(0, 3, 2, 1)).reshape(ne, 3 * nn, q)  # rows (i, a)
    M1 = (Hc * wdv[:, None, :]) @ np.swapaxes(Hc, 1, 2)  # (ne, 3nn, 3nn): sum w h_ai h_bk
    M1 = M1.reshape(ne, 3, nn, 3, nn)
    kc = np.multiply(M1.transpose(0, 1, 3, 2, 4), lam)
    kc += mu * M1.transpose(0, 3, 1, 2, 4)
    GG = G @ np.swapaxes(G, -1, -2)  # (ne, q, nn, nn)
    b = (F @ np.swapaxes(F, -1, -2)).reshape(ne, q, 9) * (mu * wdv)[:, :, None]  # mu w (F F^T)_ik
    T = np.swapaxes(GG.reshape(ne, q, nn * nn), 1, 2) @ b  # (ne, nn*nn, 9)
    kc += np.swapaxes(T, 1, 2).reshape(ne, 3, 3, nn, nn)
    # geometric part: sum_q w G_q S_q G_q^T as one product over (q, J)
    GSw = np.swapaxes((G @ S) * w, 1, 2).reshape(ne, nn, q * 3)
    geo = GSw @ np.swapaxes(np.swapaxes(G, 1, 2).reshape(ne, nn, q * 3), 1, 2)  # (ne, nn, nn)
    for i in range(3):
        kc[:, i, i] += geo
    return f, kc, detF


# ------------------------------------------------------------------------------------ assembly


class BlockPattern:
    """The node-block sparsity of a mesh; sums element matrices and vectors into it.

    elements : (ne, nn) node indices; n_nodes : number of nodes
    """

    def __init__(self, elements: np.ndarray, n_nodes: int) -> None:
        self.elements = np.asarray(elements, dtype=np.int64)
        self.n_nodes = int(n_nodes)
        self.indptr, self.indices, self.inverse, self.mirror = node_pattern(self.elements, self.n_nodes)
        rows = np.repeat(np.arange(self.n_nodes), np.diff(self.indptr))
        diag = np.nonzero(self.indices == rows)[0]
        self.diagonal = np.empty(self.n_nodes, dtype=np.int64)
        self.diagonal[rows[diag]] = diag  # block index of (i, i)
        # the dof-level CSR structure, once: block entry (b, c, d) -> CSR position
        n_dof = 3 * self.n_nodes
        codes = np.arange(1, 9 * self.indices.size + 1, dtype=np.float64).reshape(-1, 3, 3)
        C = sp.bsr_matrix((codes, self.indices, self.indptr), shape=(n_dof, n_dof)).tocsr()
        C.sort_indices()
        self._csr_indptr, self._csr_indices = C.indptr, C.indices
        self._perm = C.data.astype(np.int64) - 1  # CSR entry k holds block entry perm[k]
        self._csr_rows = np.repeat(np.arange(n_dof), np.diff(C.indptr))
        self._csr_diag = np.nonzero(self._csr_rows == self._csr_indices)[0]

    @property
    def nnzb(self) -> int:
        return int(self.indices.size)

    def add_elements(self, kdata: np.ndarray, kc: np.ndarray, start: int) -> None:
        """Sum component-major element matrices kc (m, 3, 3, nn, nn) of elements
        start..start+m into the block data kdata (9, nnzb)."""
        m, nn = kc.shape[0], kc.shape[-1]
        kc = kc.reshape(m, 9, nn * nn)
        inv = self.inverse[start * nn * nn : (start + m) * nn * nn]
        for k in range(9):
            kdata[k] += np.bincount(inv, weights=kc[:, k, :].ravel(), minlength=self.nnzb)

    def add_nodal_blocks(self, kdata: np.ndarray, nodes: np.ndarray, blocks: np.ndarray) -> None:
        """Add 3x3 blocks (k, 3, 3) to the diagonal blocks of ``nodes`` (k,) (springs, contact)."""
        pos = self.diagonal[np.asarray(nodes, dtype=np.int64)]
        flat = blocks.reshape(-1, 9)
        for k in range(9):
            np.add.at(kdata[k], pos, flat[:, k])

    def matrix(self, kdata: np.ndarray) -> sp.csr_matrix:
        """(n_dof, n_dof) CSR from the block data (9, nnzb), made exactly symmetric."""
        kd = kdata.reshape(3, 3, -1)
        sym = 0.5 * (kd + kd.transpose(1, 0, 2)[:, :, self.mirror])
        data = sym.transpose(2, 0, 1).ravel()[self._perm]
        n_dof = 3 * self.n_nodes
        return sp.csr_matrix((data, self._csr_indices, self._csr_indptr), shape=(n_dof, n_dof))

    def constrained(self, K: sp.csr_matrix, free_mask: np.ndarray) -> sp.csr_matrix:
        """K (from :meth:`matrix`) with the rows and columns of the dofs where free_mask is 0
        replaced by identity rows / columns (Dirichlet elimination that keeps the pattern)."""
        data = K.data * free_mask[self._csr_rows] * free_mask[self._csr_indices]
        fixed = self._csr_diag[free_mask[self._csr_rows[self._csr_diag]] == 0.0]
        data[fixed] = 1.0
        return sp.csr_matrix((data, self._csr_indices, self._csr_indptr), shape=K.shape)


def _gather(u: np.ndarray, elements: np.ndarray) -> np.ndarray:
    return u.reshape(-1, 3)[elements]


def _scatter(f_e: np.ndarray, elements: np.ndarray, n_dof: int) -> np.ndarray:
    """Sum element nodal vectors f_e (m, nn, 3) into a global (n_dof,) vector."""
    dofs = 3 * elements[:, :, None] + np.arange(3)
    return np.bincount(dofs.ravel(), weights=f_e.ravel(), minlength=n_dof)


class InvertedElementError(SolverError):
    """A Newton iterate turned an element inside out (det F <= 0 at a quadrature point)."""


@dataclass(frozen=True)
class _Reference:
    G: np.ndarray  # (ne, q, nn, 3)
    wdv: np.ndarray  # (ne, q)


class TotalLagrangianSVK:
    """A hex mesh with the TL St Venant-Kirchhoff model.

    mesh : HexMesh (hex8 or hex20); material : IsotropicMaterial (E, nu)
    n_gauss : Gauss points per direction (default full: 2 hex8, 3 hex20)
    chunk : elements per batch (bounds the temporary arrays)

    ``evaluate(u)`` returns the internal force (n_dof,) [N] and the tangent block data;
    ``tangent(kdata)`` turns block data into CSR; ``kinematics = "nonlinear"``.
    """

    kinematics = "nonlinear"

    def __init__(self, mesh: HexMesh, material: IsotropicMaterial, *, n_gauss: int | None = None,
                 chunk: int = 64) -> None:
        if not isinstance(material, IsotropicMaterial):
            raise InputError("material must be a cadfem.fe.material.IsotropicMaterial")
        self.mesh = mesh
        self.material = material
        self.n_dof = 3 * mesh.n_nodes
        self.chunk = int(chunk)
        self.D = material.elasticity_matrix()
        self.lam, self.mu = material.lame_lambda, material.shear_modulus
        points, weights = gauss_rule(mesh.elements.shape[1], n_gauss)
        G, det = [], []
        for s in range(0, mesh.n_elements, self.chunk):
            g, d = shape_gradients(mesh.nodes[mesh.elements[s : s + self.chunk]], points, index_offset=s)
            G.append(g)
            det.append(d * weights)
        self._ref = _Reference(np.concatenate(G), np.concatenate(det))
        self.pattern = BlockPattern(mesh.elements, mesh.n_nodes)

    def evaluate(self, u: np.ndarray, *, tangent: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """Internal force and tangent at displacement u.

        u : (n_dof,) displacements [m]

        Returns f_int (n_dof,) [N] and kdata (9, nnzb) tangent blocks [N/m] (None without
        ``tangent``). Raises InvertedElementError if an element turns inside out.
        """
        u = np.asarray(u, dtype=np.float64)
        el = self.mesh.elements
        f = np.zeros(self.n_dof)
        kdata = np.zeros((9, self.pattern.nnzb)) if tangent else None
        for s in range(0, self.mesh.n_elements, self.chunk):
            e = el[s : s + self.chunk]
            fe, kc, detF = element_force_tangent(
                self._ref.G[s : s + self.chunk], self._ref.wdv[s : s + self.chunk],
                _gather(u, e), self.lam, self.mu, tangent=tangent)
            bad = np.nonzero(~(detF > 0.0).all(axis=1))[0]
            if bad.size:
                raise InvertedElementError(
                    f"element {int(bad[0]) + s} turned inside out (det F = {detF[bad[0]].min():.3g})")
            f += _scatter(fe, e, self.n_dof)
            if tangent:
                self.pattern.add_elements(kdata, kc, s)
        return f, kdata

    def tangent(self, kdata: np.ndarray) -> sp.csr_matrix:
        """CSR tangent (n_dof, n_dof) [N/m] from block data."""
        return self.pattern.matrix(kdata)

    def stress_at_nodes(self, u: np.ndarray) -> np.ndarray:
        """Cauchy stress averaged at the nodes, (n_nodes, 6) [Pa], Voigt (xx, yy, zz, yz, xz, xy),
        in the deformed configuration (sigma = F S F^T / det F), evaluated at each element's
        nodes and averaged over the elements that share a node."""
        return _nodal_average(self.mesh, u, self._point_stress)

    def _point_stress(self, G: np.ndarray, ue: np.ndarray) -> np.ndarray:
        Hu = np.swapaxes(ue, 1, 2)[:, None, :, :] @ G
        _, S = svk_stress(Hu, self.lam, self.mu)
        F = Hu.copy()
        F[..., 0, 0] += 1.0
        F[..., 1, 1] += 1.0
        F[..., 2, 2] += 1.0
        J = np.linalg.det(F)
        return _voigt(F @ S @ np.swapaxes(F, -1, -2) / J[..., None, None])


class LinearElasticModel(TotalLagrangianSVK):
    """The same mesh and material with small-strain kinematics: f_int = K u, constant K."""

    kinematics = "linear"

    def __init__(self, mesh: HexMesh, material: IsotropicMaterial, **kwargs) -> None:
        super().__init__(mesh, material, **kwargs)
        _, self._k0 = super().evaluate(np.zeros(self.n_dof))
        self._K0 = self.pattern.matrix(self._k0)

    def evaluate(self, u: np.ndarray, *, tangent: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        f = self._K0 @ np.asarray(u, dtype=np.float64)
        return f, (self._k0.copy() if tangent else None)

    def _point_stress(self, G: np.ndarray, ue: np.ndarray) -> np.ndarray:
        H = np.swapaxes(ue, 1, 2)[:, None, :, :] @ G
        eps = 0.5 * (H + np.swapaxes(H, -1, -2))
        ev = _voigt(eps)
        ev[..., 3:] *= 2.0
        return ev @ self.D.T


def _nodal_average(mesh: HexMesh, u: np.ndarray, point_stress: Callable) -> np.ndarray:
    etype = element_type_of(mesh.elements.shape[1])
    ref = reference_nodes(etype)
    out = np.zeros((mesh.n_nodes, 6))
    count = np.bincount(mesh.elements.ravel(), minlength=mesh.n_nodes).astype(float)
    u = np.asarray(u, dtype=np.float64)
    for s in range(0, mesh.n_elements, 2048):
        e = mesh.elements[s : s + 2048]
        G, _ = shape_gradients(mesh.nodes[e], ref, index_offset=s)  # (m, nn, nn, 3) at the nodes
        sig = point_stress(G, _gather(u, e))  # (m, nn, 6)
        for c in range(6):
            out[:, c] += np.bincount(e.ravel(), weights=sig[:, :, c].ravel(), minlength=mesh.n_nodes)
    return out / count[:, None]


def von_mises(stress: np.ndarray) -> np.ndarray:
    """Von Mises equivalent stress (...,) [Pa] of Voigt stresses (..., 6) (xx, yy, zz, yz, xz, xy)."""
    s = np.asarray(stress)
    xx, yy, zz, yz, xz, xy = (s[..., k] for k in range(6))
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2)
                   + 3.0 * (yz**2 + xz**2 + xy**2))


# ------------------------------------------------------------------------------ Newton solver


@dataclass(frozen=True)
class NewtonOptions:
    """Settings of :func:`solve_static_nonlinear`.

    rtol : converged when ||r_free|| <= rtol * force scale (reactions, contact and applied
        forces) [-]
    atol : absolute floor of the residual norm [N]
    max_iterations : Newton iterations per step before the step is cut
    initial_step, min_step, max_step : load-factor increments (min_step: give up below it)
    grow : factor on the step after a step that needed at most ``easy_iterations``
    divergence : a residual this many times the step's first one counts as divergence
    max_augmentations : contact state updates per step (augmented-Lagrange multipliers,
        friction, obstacle supports; 0: pure penalty)
    backtracks : halvings of a Newton step that did not reduce the residual (0: none)
    backend : sparse factorization backend (cadfem.linsolve)
    """

    rtol: float = 1e-8
    atol: float = 1e-9
    max_iterations: int = 20
    initial_step: float = 0.1
    min_step: float = 1e-3
    max_step: float = 0.25
    grow: float = 1.5
    easy_iterations: int = 5
    divergence: float = 1e8
    max_augmentations: int = 6
    backtracks: int = 4
    backend: str = "auto"


@dataclass(frozen=True)
class StepRecord:
    """One converged load step: its load factor, Newton residual norms [N], step cuts before it."""

    load_factor: float
    residuals: tuple[float, ...]
    cuts: int


@dataclass(frozen=True)
class Checkpoint:
    """The converged state at a requested load factor.

    load_factor : lambda
    u : (n_dof,) displacements [m]
    reactions : (n_dof,) forces of the prescribed-dof supports on the body [N] (zero elsewhere)
    contact_forces : per contact, (k, 3) forces of the obstacle on its nodes [N]
    multipliers : per contact, its state: (k,) augmented-Lagrange multipliers [N], followed by
        the friction anchors and the support deflection where the contact has them
        (cadfem.fe.contact.PlaneContact)
    """

    load_factor: float
    u: np.ndarray
    reactions: np.ndarray
    contact_forces: tuple[np.ndarray, ...]
    multipliers: tuple[np.ndarray, ...]


@dataclass(frozen=True)
class NonlinearResult:
    """Outcome of :func:`solve_static_nonlinear`: the checkpoints, every step, iteration count."""

    checkpoints: tuple[Checkpoint, ...]
    steps: tuple[StepRecord, ...]
    kinematics: str
    backend: str = ""

    @property
    def final(self) -> Checkpoint:
        return self.checkpoints[-1]

    @property
    def n_iterations(self) -> int:
        return int(sum(len(s.residuals) - 1 for s in self.steps))


class _StepFailed(Exception):
    pass


class NewtonError(SolverError):
    """Newton gave up: the load step was cut below the minimum. ``load_factor`` is the last
    converged load factor (the load reached) and ``state`` its displacements (n_dof,) [m]."""

    def __init__(self, message: str, load_factor: float, state: np.ndarray) -> None:
        super().__init__(message)
        self.load_factor = float(load_factor)
        self.state = state


@dataclass
class _State:
    u: np.ndarray
    lam: float
    multipliers: list[np.ndarray] = field(default_factory=list)


def solve_static_nonlinear(
    model: TotalLagrangianSVK,
    *,
    prescribed_dofs: Sequence[int] | np.ndarray = (),
    prescribed_values: Sequence[float] | np.ndarray | float = 0.0,
    forces: np.ndarray | None = None,
    contacts: Sequence = (),
    u0: np.ndarray | None = None,
    multipliers0: Sequence[np.ndarray] | None = None,
    checkpoints: Sequence[float] = (1.0,),
    options: NewtonOptions = NewtonOptions(),
    describe_load: Callable[[float], str] | None = None,
) -> NonlinearResult:
    """Static equilibrium along a load factor lambda from 0 to max(checkpoints).

    model : TotalLagrangianSVK (or LinearElasticModel for small-strain kinematics)
    prescribed_dofs : (k,) dofs with prescribed displacement (fixed dofs: value 0)
    prescribed_values : (k,) or scalar increments [m] reached at lambda = 1, added to u0
    forces : (n_dof,) nodal forces [N] at lambda = 1 (dead loads), or None
    contacts : cadfem.fe.contact objects (their obstacle moves with lambda)
    u0 : (n_dof,) initial (converged) state [m], default 0
    multipliers0 : initial contact states per contact (augmented-Lagrange multipliers,
        friction anchors, support deflection; default: each contact's untouched state)
    checkpoints : increasing load factors (0 < lambda) at which the state is recorded
    options : NewtonOptions
    describe_load : lambda -> text for error messages (e.g. "7.6 mm of 12 mm")

    Returns NonlinearResult. Raises NewtonError (a SolverError) when the step has been cut
    below ``options.min_step``; the message gives the load reached and the last failure.
    """
    from cadfem.linsolve import refactorize

    n = model.n_dof
    pd = np.asarray(prescribed_dofs, dtype=np.int64).ravel()
    if pd.size and (pd.min() < 0 or pd.max() >= n):
        raise InputError(f"prescribed dof outside 0..{n - 1}")
    if np.unique(pd).size != pd.size:
        raise InputError("prescribed_dofs lists a dof twice")
    pv = np.broadcast_to(np.asarray(prescribed_values, dtype=np.float64), pd.shape).copy()
    fext = np.zeros(n) if forces is None else np.asarray(forces, dtype=np.float64).ravel()
    if fext.shape != (n,):
        raise InputError(f"forces must have shape ({n},), got {fext.shape}")
    targets = np.asarray(checkpoints, dtype=np.float64).ravel()
    if targets.size == 0 or np.any(targets <= 0) or np.any(np.diff(targets) <= 0):
        raise InputError("checkpoints must be increasing positive load factors")
    describe = describe_load or (lambda lam: f"load factor {lam:.4g}")
    base = np.zeros(n) if u0 is None else np.asarray(u0, dtype=np.float64).copy()
    free_mask = np.ones(n)
    free_mask[pd] = 0.0
    contacts = list(contacts)
    mult0 = [_initial_state(c) for c in contacts] if multipliers0 is None else [
        np.asarray(m, dtype=np.float64).copy() for m in multipliers0]
    mult0 = [c.prepare(model.mesh.nodes, base, 0.0, m) if hasattr(c, "prepare") else m
             for c, m in zip(contacts, mult0)]
    backend_used = ""
    floor = max(options.atol, _roundoff_floor(contacts, model.mesh.nodes))

    def system(u: np.ndarray, lam: float, mult: list[np.ndarray], tangent: bool = True,
               keep: list[np.ndarray] | None = None):
        f, kdata = model.evaluate(u, tangent=tangent)
        fc_total = np.zeros(n)
        fcs = []
        system.kept_tension = False  # a node held in contact by ``keep`` pulls on its obstacle
        for i, (c, m) in enumerate(zip(contacts, mult)):
            fc, blocks = c.forces(model.mesh.nodes, u, lam, m, None if keep is None else keep[i])
            fcs.append(fc)
            fc_total += _node_vector(c.nodes, fc, n)
            if keep is not None and np.any(keep[i] & (c.normal_forces(fc) < 0.0)):
                system.kept_tension = True
            if tangent:
                model.pattern.add_nodal_blocks(kdata, c.nodes, blocks)
        r = f - lam * fext - fc_total
        return r, kdata, fcs, f

    def scale_of(r_full: np.ndarray, fint: np.ndarray, lam: float, fcs: list[np.ndarray]) -> float:
        s = np.linalg.norm(fint[pd]) if pd.size else 0.0
        s = max(s, lam * np.linalg.norm(fext))
        for fc in fcs:
            s = max(s, float(np.linalg.norm(fc)))
        return s

    last: dict[str, object] = {}

    def solver_of(K: sp.csr_matrix):
        """The factorization of the tangent K: the last one's symbolic analysis kept where the
        pattern is the same (PARDISO, linsolve.refactorize; the last factor is consumed then, so
        it is replaced in ``last`` at once)."""
        nonlocal backend_used
        fac = refactorize(last.get("fac"), model.pattern.constrained(K, free_mask), symmetric=True,
                          backend=options.backend)
        backend_used = fac.backend
        last["K"], last["fac"] = K, fac
        return fac

    def factor_for(kdata: np.ndarray):
        """(K, factorization) of the tangent block data; reuses the last factorization when the
        tangent is exactly the same (small strains with an unchanged contact set)."""
        if "kdata" in last and np.array_equal(kdata, last["kdata"]):
            return last["K"], last["fac"]
        K = model.tangent(kdata)
        fac = solver_of(K)
        last["kdata"] = kdata
        return K, fac

    def newton(state: _State, lam: float) -> tuple[_State, list[float]]:
        u = state.u.copy()
        mult = [m.copy() for m in state.multipliers]
        # predictor: the prescribed increment carried into the free dofs by the tangent of the
        # last iteration of the previous step (or of the start state)
        du_p = np.zeros(n)
        du_p[pd] = base[pd] + lam * pv - u[pd]
        if np.any(du_p):
            if "K" not in last:
                _, kdata, _, _ = system(u, state.lam, mult)
                last["K"] = model.tangent(kdata)
                last["fac"] = solver_of(last["K"])
            rhs = -(last["K"] @ du_p) * free_mask
            u = u + du_p + last["fac"].solve(rhs) * free_mask
        history: list[float] = []
        # contacts closed at the start state stay closed for the first iteration of the step,
        # and those closed at a converged pass for the first iteration after a state update
        # (augmented-Lagrange multipliers, friction anchors, a moved obstacle support): the
        # contact follows the change instead of letting go and snapping back
        keep = [_in_contact(c, model.mesh.nodes, state.u, state.lam, m)
                for c, m in zip(contacts, state.multipliers)]
        for _aug in range(max(options.max_augmentations, 0) + 1):
            r0 = None
            reuse = _aug > 0
            prev = None
            back = None  # (u before the last step, the step, residual before it, halvings)
            for it in range(options.max_iterations + 1):
                held = keep if it == 0 else None
                r, kdata, fcs, fint = system(u, lam, mult, keep=held)
                rn = float(np.linalg.norm(r * free_mask))
                # backtracking: a step that did not reduce the residual is halved (up to
                # options.backtracks times): it stops the active-set cycles of unilateral
                # contact, where two contact sets send Newton back and forth
                while (back is not None and not (rn < back[2]) and back[3] < options.backtracks):
                    back = (back[0], 0.5 * back[1], back[2], back[3] + 1)
                    u = back[0] + back[1]
                    r, kdata, fcs, fint = system(u, lam, mult)
                    rn = float(np.linalg.norm(r * free_mask))
                if not np.isfinite(rn):
                    raise _StepFailed("the residual is not finite")
                if prev is not None and prev[1] and rn <= 0.25 * prev[0]:
                    reuse = True  # the reused factorization still converges fast: keep it
                prev = (rn, reuse)
                history.append(rn)
                r0 = rn if r0 is None else r0
                tol = max(options.rtol * scale_of(r, fint, lam, fcs), floor)
                if rn <= tol and not (held is not None and system.kept_tension):
                    break
                if rn > options.divergence * max(r0, tol):
                    raise _StepFailed(f"the residual grew to {rn:.3g} N")
                if it == options.max_iterations:
                    raise _StepFailed(f"no convergence in {options.max_iterations} iterations "
                                      f"(residual {rn:.3g} N > {tol:.3g} N)")
                if reuse and "fac" in last:
                    # after a state update the change is small: a step with the last
                    # factorization first (refactorized if it does not cut the residual 4x)
                    K, fac = last["K"], last["fac"]
                else:
                    K, fac = factor_for(kdata)
                du = fac.solve(-r * free_mask) * free_mask
                back = (u, du, rn, 0) if held is None else None
                u = u + du
                last["K"], last["fac"] = K, fac
                reuse = False
            if _aug == max(options.max_augmentations, 0):
                break  # the state returned is always converged with the multipliers returned
            changed = False
            keep = [_in_contact(c, model.mesh.nodes, u, lam, m) for c, m in zip(contacts, mult)]
            for i, c in enumerate(contacts):
                new, done = c.augment(model.mesh.nodes, u, lam, mult[i])
                if not done:
                    mult[i] = new
                    changed = True
            if not changed:
                break
        return _State(u, lam, mult), history

    state = _State(base.copy(), 0.0, mult0)
    steps: list[StepRecord] = []
    records: list[Checkpoint] = []
    step = min(options.initial_step, options.max_step) * targets[-1]
    cuts = 0
    for target in targets:
        while state.lam < target - 1e-12 * max(1.0, target):
            lam = min(state.lam + step, target)
            if target - lam < 1e-9 * target:
                lam = target
            try:
                new_state, history = newton(state, lam)
            except (_StepFailed, InvertedElementError, MeshError) as exc:
                cuts += 1
                step *= 0.5
                if step < options.min_step * targets[-1]:
                    raise NewtonError(
                        f"Newton did not converge from load factor {state.lam:.4g} to {lam:.4g} "
                        f"({exc}); the load step was cut {cuts} times down to {step / 0.5:.3g} "
                        f"(< min_step {options.min_step:g}). Load reached: {describe(state.lam)}",
                        state.lam, state.u.copy(),
                    ) from None
                continue
            steps.append(StepRecord(lam, tuple(history), cuts))
            state = _State(new_state.u, new_state.lam, [
                c.commit(model.mesh.nodes, new_state.u, lam, m) if hasattr(c, "commit") else m
                for c, m in zip(contacts, new_state.multipliers)])
            if len(history) - 1 <= options.easy_iterations:
                step = min(step * options.grow, options.max_step * targets[-1])
        r, _, fcs, _ = system(state.u, state.lam, state.multipliers, tangent=False)
        reactions = np.zeros(n)
        reactions[pd] = r[pd]  # f_int = f_ext + f_contact + R at a support: R = r there
        records.append(Checkpoint(state.lam, state.u.copy(), reactions, tuple(fcs),
                                  tuple(m.copy() for m in state.multipliers)))
    return NonlinearResult(tuple(records), tuple(steps), model.kinematics, backend_used)


def _roundoff_floor(contacts, X: np.ndarray) -> float:
    """The round-off level of the contact residual [N]: a contact force ``k g`` with the gap
    ``g = n . (X + u - p)`` evaluated at coordinates of size |X| carries an error of about
    eps |X| k per node (the displacement's low bits are lost in X + u), so a residual norm
    below ``eps |X| k sqrt(nodes)`` cannot be asked for. Only this matters at loads so small
    that the rtol criterion falls below it (e.g. a clamp pressed by a few micrometres, a
    penalty of 1e11 N/m and |X| ~ 0.2 m: ~1e-5 N)."""
    out = 0.0
    for c in contacts:
        k = getattr(c, "penalty", None)
        nodes = getattr(c, "nodes", None)
        if k is None or nodes is None:
            continue
        kmax = float(np.max(np.abs(np.asarray(k, dtype=np.float64))))
        xmax = float(np.abs(X[nodes]).max(initial=0.0)) + float(np.abs(np.asarray(c.point)).max(initial=0.0))
        out += float(np.finfo(np.float64).eps) * kmax * xmax * np.sqrt(nodes.size)
    return out


def _in_contact(contact, X: np.ndarray, u: np.ndarray, lam: float, state: np.ndarray) -> np.ndarray:
    """(k,) bool: the contact's nodes in contact (loaded or touching)."""
    if hasattr(contact, "in_contact"):
        return contact.in_contact(X, u, lam, state)
    return contact.normal_forces(contact.forces(X, u, lam, state)[0]) > 0.0


def _initial_state(contact) -> np.ndarray:
    """The state of an untouched contact (its ``initial_multipliers()``, else zero multipliers)."""
    init = getattr(contact, "initial_multipliers", None)
    return np.asarray(init(), dtype=np.float64) if init is not None else np.zeros(contact.n_nodes)


def _node_vector(nodes: np.ndarray, f: np.ndarray, n_dof: int) -> np.ndarray:
    out = np.zeros(n_dof)
    dofs = (3 * np.asarray(nodes, dtype=np.int64)[:, None] + np.arange(3)).ravel()
    np.add.at(out, dofs, np.asarray(f).ravel())
    return out
