"""Natural modes of K phi = omega^2 M phi by shift-invert Lanczos on one sparse factorization.

ARPACK's generalized shift-invert mode (``scipy.sparse.linalg.eigsh``, ``sigma``) iterates with
OP = (K - sigma M)^-1 M; OP^-1 is applied through ONE factorization of K - sigma M made by
:func:`cadfem.linsolve.factorize`. The converged Ritz vectors are then refined by one
Rayleigh-Ritz step on the subspace they span (a dense m x m problem), which makes the mode
shapes M-orthonormal to round-off, also inside clusters of repeated eigenvalues (rigid-body
modes, the two bending modes of a square bar).

Default shift (free-free bodies, K singular): ``sigma = -SHIFT_FRACTION * lambda_ref`` with
``lambda_ref = mean(diag K) / mean(diag M)`` [rad^2/s^2]. ``lambda_ref`` is the Rayleigh
quotient of a typical nodal unit vector, i.e. the scale of the upper end of the discrete
spectrum (~ c^2 / h^2 for wave speed c and element size h), so the shift follows the units,
the material and the mesh. Being negative, it keeps K - sigma M positive definite (the
Cholesky backends apply) and away from the six zero eigenvalues; with
``SHIFT_FRACTION = 1e-6``, |sigma| lands among the lowest elastic eigenvalues, where
shift-invert converges fastest (measured: |sigma| = 1.3 omega_1^2 on a 1 m bar of 12.5k dof,
8.5 omega_1^2 on the 156k-dof rail, omega_20^2 = 8.4 |sigma| there), and cond(K - sigma M)
~ 1e6 lambda_max / lambda_ref. Measured on the 57k-dof rail: 65 solves for 20 modes at
1e-6, 53 at 1e-7 but with rigid-mode residuals 10x larger (they scale with 1 / |sigma|);
on the 12.5k-dof bar 53 solves at 1e-6, 161 at 1e-3 and 399 at 1e-2 (the shift moves away
from the wanted modes).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.sparse.linalg import ArpackError, ArpackNoConvergence, LinearOperator, eigsh

from cadfem.errors import InputError, SolverError
from cadfem.fe.constraints import Condensed, eliminate
from cadfem.linsolve import factorize

try:  # optional: single-threaded BLAS inside the Lanczos loop (see _blas_single_thread)
    from threadpoolctl import threadpool_limits
except ImportError:  # pragma: no cover - exercised only where threadpoolctl is absent
    threadpool_limits = None

#: default shift as a fraction of lambda_ref = mean(diag K) / mean(diag M) (module docstring)
SHIFT_FRACTION = 1e-6


@dataclass(frozen=True)
class ModalResult:
    """Natural modes, sorted by frequency.

    omega2 : (m,) eigenvalues omega^2 [rad^2/s^2] (rigid-body modes: round-off, may be < 0)
    frequencies_hz : (m,) sqrt(max(omega2, 0)) / (2 pi) [Hz] (negative round-off -> 0 Hz)
    phi : (n_dof, m) mass-normalized mode shapes, phi.T M phi = I; zero on fixed dofs
    residuals : (m,) ||K phi - omega^2 M phi|| / max(||K phi||, |sigma| ||M phi||) per mode.
        For an elastic mode (omega^2 >> |sigma|) this is ||r|| / ||K phi||. For a rigid-body
        mode K phi ~ 0, so the residual is measured against |sigma| ||M phi||: it is then the
        eigenvalue error relative to the shift (how far the mode is from omega^2 = 0 on the
        scale that separates it from the elastic spectrum).
    shift : the shift sigma used [rad^2/s^2]
    backend : the factorization backend used (``cadfem.linsolve.BACKENDS``)
    nnz_factor : stored entries of the factor, or None where the backend does not report it
    """

    omega2: np.ndarray
    frequencies_hz: np.ndarray
    phi: np.ndarray
    residuals: np.ndarray
    shift: float
    backend: str
    nnz_factor: int | None = None

    @property
    def n_modes(self) -> int:
        return int(self.omega2.shape[0])


def default_shift(K: sp.spmatrix, M: sp.spmatrix) -> float:
    """The default shift ``-SHIFT_FRACTION * mean(diag K) / mean(diag M)`` [rad^2/s^2]."""
    dk = float(np.mean(K.diagonal()))
    dm = float(np.mean(M.diagonal()))
    if not (dk > 0.0 and dm > 0.0):
        raise InputError(
            f"K and M need positive mean diagonals to scale the default shift "
            f"(mean diag K = {dk:.3e} N/m, mean diag M = {dm:.3e} kg); pass shift="
        )
    return -SHIFT_FRACTION * dk / dm


def _check_inputs(K, M, n_modes: int, fixed_dofs) -> tuple[sp.csr_matrix, sp.csr_matrix, Condensed | None]:
    for name, A in (("K", K), ("M", M)):
        if not sp.issparse(A):
            raise InputError(f"{name} must be a scipy.sparse matrix, got {type(A).__name__}")
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise InputError(f"{name} must be square, got shape {A.shape}")
    if K.shape != M.shape:
        raise InputError(f"K and M shapes differ: {K.shape} vs {M.shape}")
    K = sp.csr_matrix(K, dtype=np.float64)
    M = sp.csr_matrix(M, dtype=np.float64)
    condensed = None
    if fixed_dofs is not None:
        condensed = eliminate(K, M, fixed_dofs)
        K, M = condensed.K_ff, condensed.M_ff
    n_free = K.shape[0]
    if not isinstance(n_modes, (int, np.integer)) or isinstance(n_modes, bool) or n_modes < 1:
        raise InputError(f"n_modes must be a positive integer, got {n_modes!r}")
    if n_modes >= n_free - 1:
        raise InputError(
            f"n_modes = {n_modes} is too large for {n_free} free dofs (Lanczos needs n_modes < n_dof - 1)"
        )
    return K, M, condensed


def solve_modes(
    K: sp.spmatrix,
    M: sp.spmatrix,
    n_modes: int,
    *,
    shift: float | None = None,
    backend: str = "auto",
    tol: float = 0.0,
    fixed_dofs: np.ndarray | None = None,
    ncv: int | None = None,
) -> ModalResult:
    """The ``n_modes`` natural modes with omega^2 nearest the shift (the lowest ones by default).

    Parameters
    ----------
    K : (n_dof, n_dof) symmetric stiffness [N/m], sparse
    M : (n_dof, n_dof) symmetric positive definite mass [kg], sparse
    n_modes : number of modes m
    shift : sigma [rad^2/s^2]; default ``default_shift(K, M)`` (small, negative: free-free safe)
    backend : factorization backend of K - sigma M (``cadfem.linsolve``)
    tol : ARPACK relative accuracy of the Ritz values (0: machine precision)
    fixed_dofs : (k,) dof indices held at zero, eliminated by
        ``cadfem.fe.constraints.eliminate``; phi is returned full-length (zeros there)
    ncv : Lanczos basis size (default ARPACK/SciPy: max(2 m + 1, 20))

    Returns
    -------
    ModalResult (sorted by frequency, mass-normalized modes).

    Raises InputError on bad input, SolverError when the factorization or Lanczos fails.
    """
    Kf, Mf, condensed = _check_inputs(K, M, n_modes, fixed_dofs)
    sigma = default_shift(Kf, Mf) if shift is None else float(shift)
    if not np.isfinite(sigma):
        raise InputError(f"shift must be finite, got {shift!r}")
    A = (Kf - sigma * Mf).tocsr()
    factor = factorize(A, symmetric=True, backend=backend)
    n = Kf.shape[0]
    op = LinearOperator((n, n), matvec=factor.solve, matmat=factor.solve, dtype=np.float64)
    # deterministic start vector (ARPACK's default is random)
    v0 = np.asarray(Mf @ np.ones(n)) + np.linspace(0.0, 1.0, n) * float(Mf.diagonal().mean())
    with _blas_single_thread():
        try:
            _, vecs = eigsh(Kf, k=n_modes, M=Mf, sigma=sigma, which="LM", OPinv=op, tol=tol, ncv=ncv, v0=v0)
        except ArpackNoConvergence as exc:
            raise SolverError(
                f"Lanczos did not converge for {n_modes} modes (converged {len(exc.eigenvalues)}); "
                "increase ncv or loosen tol"
            ) from exc
        except ArpackError as exc:
            raise SolverError(f"ARPACK failed: {exc}") from exc
        omega2, vecs = _rayleigh_ritz(Kf, Mf, vecs)
        res = _residuals(Kf, Mf, vecs, omega2, abs(sigma))
    phi = vecs if condensed is None else condensed.expand(vecs)
    freqs = np.sqrt(np.maximum(omega2, 0.0)) / (2.0 * np.pi)
    return ModalResult(
        omega2=omega2,
        frequencies_hz=freqs,
        phi=phi,
        residuals=res,
        shift=sigma,
        backend=factor.backend,
        nnz_factor=factor.nnz_factor,
    )


def _blas_single_thread():
    """Context limiting every BLAS library (OpenBLAS, MKL) to one thread.

    The Lanczos loop does level-2 BLAS on (n, ncv) blocks and one triangular solve pair per
    step; with the default thread pools (NumPy's and SciPy's OpenBLAS, the system OpenBLAS of
    CHOLMOD, MKL) each call wakes threads that then spin, and on the 2-core machine the loop
    ran 3-4x slower than single-threaded (docs/benchmarks.md "FE modal"). The factorization,
    which profits from threads, runs before this context. Without threadpoolctl: no-op.
    """
    if threadpool_limits is None:  # pragma: no cover
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _rayleigh_ritz(K: sp.csr_matrix, M: sp.csr_matrix, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rayleigh-Ritz on span(V): M-orthonormal vectors, ascending Ritz values.

    V : (n, m) approximate eigenvectors; returns omega2 (m,), phi (n, m) with phi.T M phi = I.
    """
    MV = np.asarray(M @ V)
    G = V.T @ MV
    G = 0.5 * (G + G.T)
    # M-orthonormalize first (Cholesky of the Gram matrix), then diagonalize the projected K
    try:
        L = np.linalg.cholesky(G)
    except np.linalg.LinAlgError as exc:
        raise SolverError("Lanczos vectors are linearly dependent in M (Gram matrix not positive)") from exc
    Q = sla.solve_triangular(L, V.T, lower=True).T  # (n, m), Q^T M Q = I
    KQ = np.asarray(K @ Q)
    H = Q.T @ KQ
    H = 0.5 * (H + H.T)
    _, Y = np.linalg.eigh(H)
    phi = Q @ Y
    # one more Gram-Schmidt sweep in M removes the round-off of the two products above
    MP = np.asarray(M @ phi)
    G2 = phi.T @ MP
    L2 = np.linalg.cholesky(0.5 * (G2 + G2.T))
    phi = sla.solve_triangular(L2, phi.T, lower=True).T
    omega2 = np.einsum("ij,ij->j", phi, np.asarray(K @ phi))  # Rayleigh quotients (phi M-normal)
    order = np.argsort(omega2, kind="stable")
    return omega2[order], phi[:, order]


def _residuals(K, M, phi: np.ndarray, omega2: np.ndarray, scale: float) -> np.ndarray:
    """(m,) ||K phi - w^2 M phi|| / max(||K phi||, scale ||M phi||) (see ModalResult)."""
    KP = np.asarray(K @ phi)
    MP = np.asarray(M @ phi)
    num = np.linalg.norm(KP - MP * omega2, axis=0)
    den = np.maximum(np.linalg.norm(KP, axis=0), scale * np.linalg.norm(MP, axis=0))
    return num / den
