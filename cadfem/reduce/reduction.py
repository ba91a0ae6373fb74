"""Craig-Bampton reduction as one pure function.

With the coupling (:mod:`cadfem.reduce.coupling`) ``u = T [x_I; x_E]`` and the rbe3 rows
``x_C = C x_I``, and ``K_x = T^T K T``, ``M_x = T^T M T`` partitioned into interior I and
eliminated boundary E:

- static constraint modes: for each boundary DOF b the energy minimum with x_B = e_b,
  ``K_II Psi_b + C^T lam = -K_IE e_b|E``, ``C Psi_b = e_b|C`` (:mod:`cadfem.reduce.constrained`),
  all nb right-hand sides on ONE sparse factorization of K_II (with a statically determinate
  support pinned when only rbe3 interfaces hold the body);
- fixed-interface normal modes ``K_II Phi = M_II Phi Lambda`` with ``C Phi = 0``,
  mass-normalized, by block shift-invert Krylov on the same factorization, chosen by count or
  by a cutoff frequency;
- optionally (default) residual vectors: the static response ``V`` of the interior to the
  inertia loads of the constraint modes, M-orthogonalized against Phi and diagonalized
  (modal truncation augmentation); they stand for the truncated modes' quasi-static part;
- the reduced basis, CB coordinates ``x_r = [x_B; eta]``: FE displacements ``u = P x_r`` with
  ``P = T [[Psi, Phi], [E_E, 0]]`` (E_E selects the eliminated boundary DOFs);
- ``M_r = P^T M P``, ``K_r = P^T K P`` (one projection helper), ``D_r`` from the damping spec.

K_r is block diagonal: the exact static condensation on x_B and ``Lambda`` on eta.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import scipy.sparse as sp

from cadfem.errors import InputError, SolverError
from cadfem.reduce.constrained import ConstrainedSolver
from cadfem.reduce.coupling import Coupling
from cadfem.reduce.damping import Damping, reduced_damping

#: the eigensolver's start block: at most this many residual-vector combinations ...
START_BLOCK_MAX = 16
#: ... plus this many solved random loads
START_RANDOM = 8
#: Lanczos residuals above this raise SolverError
MAX_RESIDUAL = 1e-4


@dataclass(frozen=True)
class CraigBamptonResult:
    """A Craig-Bampton reduced body.

    coupling : the interfaces and the maps T, C
    M, K : (nr, nr) reduced mass [kg, kg m, kg m^2] and stiffness, coordinates [x_B (nb), eta (nm)]
    D : (nr, nr) reduced damping or None
    basis : (n_dof, nr) FE displacement field of each reduced coordinate (P above)
    omega2 : (nm,) eigenvalues of the interior coordinates [rad^2/s^2]: the first n_exact_modes
        are the fixed-interface modes (up to the cutoff), the rest Ritz values of the residual vectors
    residuals : (n_exact_modes,) relative residuals of the fixed-interface modes
    rigid : (nr, 6) the rigid motions tx ty tz rx ry rz about the frame origin, in CB coordinates
    cutoff_hz : the cutoff used (the highest kept frequency when chosen by count)
    n_pinned : DOFs pinned to regularize K_II (the rigid motions the eliminated interfaces leave free)
    backend : factorization backend; n_solves : right-hand sides solved; timings : seconds per step
    """

    coupling: Coupling
    M: np.ndarray
    K: np.ndarray
    D: np.ndarray | None
    basis: np.ndarray
    omega2: np.ndarray
    residuals: np.ndarray
    rigid: np.ndarray
    cutoff_hz: float
    n_exact_modes: int
    n_pinned: int
    backend: str
    n_solves: int
    timings: Mapping[str, float] = field(default_factory=dict)

    @property
    def n_boundary(self) -> int:
        return self.coupling.n_boundary

    @property
    def n_modes(self) -> int:
        """Interior coordinates: fixed-interface modes plus residual vectors."""
        return int(self.omega2.size)

    @property
    def n_residual(self) -> int:
        return self.n_modes - self.n_exact_modes

    @property
    def fixed_interface_hz(self) -> np.ndarray:
        return np.sqrt(np.maximum(self.omega2, 0.0)) / (2.0 * np.pi)


#: basis columns per block of :func:`project` (bounds the (n, block) temporary A P)
PROJECT_BLOCK = 64


def project(P: np.ndarray, A: sp.spmatrix | np.ndarray) -> np.ndarray:
    """Symmetric P^T A P (nr, nr) of a symmetric (n, n) matrix and a basis P (n, nr), A P formed
    PROJECT_BLOCK columns at a time."""
    nr = P.shape[1]
    R = np.empty((nr, nr))
    for j0 in range(0, nr, PROJECT_BLOCK):
        j1 = min(nr, j0 + PROJECT_BLOCK)
        R[:, j0:j1] = P.T @ np.asarray(A @ P[:, j0:j1])
    return 0.5 * (R + R.T)


def _m_orthonormal_ritz(solver: ConstrainedSolver, V: np.ndarray, Phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Residual vectors V made M-orthogonal to Phi, then Ritz vectors of the fixed-interface
    problem in their span: (theta (k,), W (n, k)) with W^T M W = I, W^T K W = diag(theta)."""
    W, _ = solver.m_orthonormalize(V, Phi)
    if W.shape[1] == 0:
        return np.zeros(0), W
    H = W.T @ np.asarray(solver.K @ W)
    theta, Y = np.linalg.eigh(0.5 * (H + H.T))
    return theta, W @ Y


def _start_block(solver: ConstrainedSolver, V: np.ndarray) -> np.ndarray:
    """Start block of the eigensolver: the residual vectors (at most START_BLOCK_MAX combinations)
    and START_RANDOM solved random loads (deterministic seed), all in the constrained space."""
    rng = np.random.default_rng(20240607)
    if V.shape[1] > START_BLOCK_MAX:
        V = V @ rng.standard_normal((V.shape[1], START_BLOCK_MAX))
    R = solver.solve(np.asarray(solver.M @ rng.standard_normal((solver.n, START_RANDOM))))
    return np.hstack([V, R])


def _symmetric_part(A: sp.spmatrix) -> sp.csr_matrix:
    """(A + A^T) / 2 as CSR (one copy of the block, not two)."""
    A = sp.csr_matrix(A)
    return ((A + A.T) * 0.5).tocsr()


def _check_args(K, M, coupling: Coupling, n_modes, cutoff_hz) -> None:
    if (n_modes is None) == (cutoff_hz is None):
        raise InputError("give exactly one of n_modes (count) and cutoff_hz (frequency) [Hz]")
    if n_modes is not None and (isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 0):
        raise InputError(f"n_modes must be an integer >= 0, got {n_modes!r}")
    if cutoff_hz is not None and not (np.isfinite(cutoff_hz) and cutoff_hz > 0.0):
        raise InputError(f"cutoff_hz must be a positive frequency [Hz], got {cutoff_hz!r}")
    n_dof = coupling.n_dof
    for name, A in (("K", K), ("M", M)):
        if not sp.issparse(A) or A.shape != (n_dof, n_dof):
            raise InputError(f"{name} must be a sparse ({n_dof}, {n_dof}) matrix, got {getattr(A, 'shape', type(A))}")


def craig_bampton(
    K: sp.spmatrix,
    M: sp.spmatrix,
    coupling: Coupling,
    *,
    n_modes: int | None = None,
    cutoff_hz: float | None = None,
    damping: Damping | None = None,
    residual_vectors: bool = True,
    backend: str = "auto",
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> CraigBamptonResult:
    """Craig-Bampton reduction of (K, M) to the interfaces of ``coupling``.

    K, M : (n_dof, n_dof) symmetric sparse stiffness [N/m] and consistent mass [kg]
    coupling : from :func:`cadfem.reduce.coupling.build_coupling`
    n_modes : number of fixed-interface modes (0 = Guyan), or
    cutoff_hz : keep every fixed-interface mode up to this frequency [Hz]
    damping : RayleighDamping / ModalDamping or None
    residual_vectors : add the static responses of the interior to the inertia loads of the
        constraint modes (modal truncation augmentation, docs/reduction.md), made M-orthogonal to
        the kept modes and diagonalized; one more coordinate per boundary DOF at most
    backend : sparse factorization backend (cadfem.linsolve)
    origin : (3,) frame origin of the rigid motions in ``rigid`` [m]

    Raises InputError for bad arguments, SolverError when the interfaces do not hold the body.
    """
    _check_args(K, M, coupling, n_modes, cutoff_hz)
    t: dict[str, float] = {}
    t0 = time.perf_counter()
    T = coupling.T
    nI = coupling.n_interior
    if coupling.n_eliminated == 0:  # rbe3 interfaces only: T is the identity
        Kx, Mx = sp.csr_matrix(K), sp.csr_matrix(M)
    else:
        Tt = T.T.tocsr()
        Kx = (Tt @ sp.csr_matrix(K) @ T).tocsr()
        Mx = (Tt @ sp.csr_matrix(M) @ T).tocsr()
    if coupling.n_eliminated == 0:
        K_II, M_II = Kx, Mx
    else:  # T^T K T is symmetric up to round-off: make it exact
        K_II, M_II = (_symmetric_part(A[:nI, :nI]) for A in (Kx, Mx))
    K_IE = Kx[:nI, nI:].tocsc()  # sparse: only the columns of the eliminated boundary DOFs
    M_IE = Mx[:nI, nI:].tocsr()
    del Kx, Mx  # a large body's peak memory: keep only the interior blocks from here on
    t["transform_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    Z = coupling.free_rigid_motions(origin)
    try:
        solver = ConstrainedSolver(K_II, M_II, coupling.C, Z, backend=backend)
    except SolverError as exc:
        raise SolverError(
            f"the interfaces {[i.name for i in coupling.interfaces]} do not hold the body: {exc}"
        ) from exc
    t["factorize_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    nb = coupling.n_boundary
    # loads of unit boundary displacements: -K_IE in the eliminated columns (sparse; the solve
    # densifies it block by block), unit constraint values in the rbe3 ones
    Rc = sp.coo_matrix(K_IE)
    R = sp.csc_matrix((-Rc.data, (Rc.row, np.asarray(coupling.eliminated)[Rc.col])), shape=(nI, nb))
    E = np.zeros((coupling.n_constrained, nb))
    E[np.arange(coupling.n_constrained), coupling.constrained] = 1.0
    Psi = solver.solve(R, E)
    del R, Rc, E, K_IE
    V = None
    if n_modes != 0 or residual_vectors:
        # inertia loads of unit boundary accelerations on the interior, and their static response
        # (the residual vectors and the eigensolver's start block; a Guyan reduction needs neither)
        Fi = np.asarray(M_II @ Psi)
        Fi[:, coupling.eliminated] += M_IE.toarray()
        V = solver.solve(Fi)
        del Fi
    t["constraint_modes_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if n_modes == 0:
        omega2, Phi, res = np.zeros(0), np.zeros((nI, 0)), np.zeros(0)
    else:
        max_w2 = None if cutoff_hz is None else (2.0 * np.pi * cutoff_hz) ** 2
        omega2, Phi, res = solver.block_modes(_start_block(solver, V), n_modes=n_modes, max_omega2=max_w2)
    n_exact = omega2.size
    if residual_vectors:
        assert V is not None
        theta, W = _m_orthonormal_ritz(solver, V, Phi)
        omega2 = np.concatenate([omega2, theta])
        Phi = np.hstack([Phi, W])
    if omega2.size and omega2.min() <= 0.0:
        raise SolverError(f"fixed-interface eigenvalue {omega2[0]:.3e} <= 0: the interfaces do not hold the body")
    if res.size and res.max() > MAX_RESIDUAL:
        raise SolverError(f"fixed-interface modes inaccurate: largest residual {res.max():.2e} > {MAX_RESIDUAL:g}")
    t["fixed_interface_modes_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    del V
    interior = Psi if Phi.shape[1] == 0 else np.hstack([Psi, Phi])
    del Psi, Phi
    P = interior if coupling.n_eliminated == 0 else np.asarray(T[:, :nI] @ interior)
    del interior
    TE = T[:, nI:].tocoo()
    P[TE.row, coupling.eliminated[TE.col]] += TE.data  # (row, col) pairs of a CSR matrix are unique
    K_r = project(P, K)
    M_r = project(P, M)
    rigid = np.zeros((nb + omega2.size, 6))
    rigid[:nb] = coupling.rigid_boundary_motion(origin)
    D_r = reduced_damping(damping, M_r, K_r, rigid)
    t["projection_s"] = time.perf_counter() - t0
    cutoff = float(cutoff_hz) if cutoff_hz is not None else (
        float(np.sqrt(omega2[n_exact - 1]) / (2 * np.pi)) if n_exact else 0.0)
    for a in (K_r, M_r, P, omega2, res, rigid) + ((D_r,) if D_r is not None else ()):
        a.setflags(write=False)
    return CraigBamptonResult(
        coupling=coupling, M=M_r, K=K_r, D=D_r, basis=P, omega2=omega2, residuals=res, rigid=rigid,
        cutoff_hz=cutoff, n_exact_modes=int(n_exact), n_pinned=int(solver.pins.size), backend=solver.backend, n_solves=solver.n_solves,
        timings=MappingProxyType(t),
    )
