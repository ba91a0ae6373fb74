"""Exact solves and eigenpairs of K_II under the rbe3 constraint rows C x = e, on ONE factorization.

Static problem (constraint modes) and the shift-invert operator of the eigenproblem are both

    K x + C^T lam = f,   C x = e                                                     (1)

with K = K_II, which is singular when the eliminated interfaces (rbe2, nodal) do not hold the
body: its kernel Z (n, r) is the set of rigid motions that leave the eliminated boundary DOFs
at rest (r = 0 when they hold the body, r = 6 without eliminated interfaces).

Method. r DOFs are *pinned* (a statically determinate support chosen by a column-pivoted QR of
Z^T, so that Z[pins] is well conditioned): ``K_p`` is K with those rows and columns replaced by
the identity and is positive definite; it is factorized once. A self-equilibrated load
(Z^T g = 0) on a statically determinate support produces no reaction, so ``K_p^-1 g`` solves
``K x = g`` exactly. Writing ``x = K_p^-1 (f - C^T lam) + Z a`` turns (1) into the small dense
system (nc + r unknowns lam, a)

    Z^T C^T lam = Z^T f,      C Z a - C Y lam = e - C K_p^-1 f,      Y = K_p^-1 C^T,

so every solve costs one factorized solve plus O(nc + r) dense work; Y takes nc solves once.
A load block that is zero (the constraint modes of rbe3 interfaces: unit values e, no load) needs
no factorized solve at all: x = -Y lam + Z a. Y is dense (n, nc); where it would exceed
y_keep_bytes() (an eighth of the memory; a 12.6 m rail with 630 rbe3 rows: 2.4 GB) it is not kept: only C Y is formed, a
block of columns at a time, and each solve applies Y lam as one more factorized solve
K_p^-1 C^T lam (the same solutions, twice the solves of a non-zero load).

Eigenpairs of ``K phi = lambda M phi, C phi = 0`` use the solution operator of (1) for e = 0,
``OP = S M`` (the Green's operator of the constrained problem, M-self-adjoint), two ways:

- :meth:`ConstrainedSolver.block_modes` (used by the reduction): block shift-invert Krylov
  ``span{W, OP W, OP^2 W, ...}`` with full M-reorthogonalization and Rayleigh-Ritz after each
  block; block solves cost a fraction of single solves per vector with a supernodal factor,
  and the basis grows until every wanted Ritz pair has a relative residual below ``tol``;
- :meth:`ConstrainedSolver.modes`: ARPACK's shift-invert Lanczos at sigma = 0 with OP^-1 = S,
  then one Rayleigh-Ritz step, as in :mod:`cadfem.fe.modal` (used by the checks, so that the
  reduced model is compared with an independent eigensolver).
"""

from __future__ import annotations

import os

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.sparse.linalg import ArpackError, ArpackNoConvergence, LinearOperator, eigsh

from cadfem.errors import SolverError
from cadfem.linsolve import factorize

#: shift-invert residual (ConstrainedSolver.residuals) at which a block-Krylov Ritz pair is converged
BLOCK_TOL = 1e-5
#: looser residual for the one Ritz pair above the cutoff that shows no mode is missing below it
PROOF_TOL = 1e-2
#: constrained problems with at most this many free DOFs are solved densely
DENSE_LIMIT = 800
#: right-hand sides per factorized solve in ConstrainedSolver.solve (bounds its temporaries)
SOLVE_BLOCK = 64
#: Gram eigenvalues below this fraction of the largest drop a column as dependent
DEPENDENT_RTOL = 1e-20
#: Y = K_p^-1 C^T (n, nc) is kept in memory up to this size [bytes]; above it, it is applied by
#: solves. None: an eighth of the machine's memory (y_keep_bytes)
Y_KEEP_BYTES: int | None = None


def y_keep_bytes() -> int:
    """The largest Y kept in memory [bytes]: Y_KEEP_BYTES, or an eighth of the physical memory
    (1 GiB where the system does not tell)."""
    if Y_KEEP_BYTES is not None:
        return int(Y_KEEP_BYTES)
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 8
    except (AttributeError, ValueError, OSError):
        return 1 << 30


def pinned(K: sp.csr_matrix, Z: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """K with r well-chosen DOFs replaced by identity rows / columns, and those DOFs (r,)."""
    r = Z.shape[1]
    if r == 0:
        return K, np.zeros(0, dtype=np.int64)
    _, _, piv = sla.qr(Z.T, mode="economic", pivoting=True)
    pins = np.sort(piv[:r])
    keep = np.ones(K.shape[0])
    keep[pins] = 0.0
    D = sp.diags(keep)
    scale = float(K.diagonal().mean())
    unit = np.zeros(K.shape[0])
    unit[pins] = scale
    Kp = (D @ K @ D + sp.diags(unit)).tocsr()
    return Kp, pins


def _grow(T: np.ndarray, col: np.ndarray) -> np.ndarray:
    """Symmetric T extended by the new column block col (k, p): [[T, col[:k0]], [col[:k0]^T, col[k0:]]]."""
    k0 = T.shape[0]
    k = col.shape[0]
    out = np.zeros((k, k))
    out[:k0, :k0] = T
    out[:, k0:] = col
    out[k0:, :k0] = col[:k0].T
    return out


def _by_column_blocks(f: np.ndarray | sp.spmatrix, n: int, solve) -> np.ndarray:
    """(n, m) result of ``solve(f_block (k, b) dense, j0, j1) -> (n, b)`` over SOLVE_BLOCK-column
    blocks of the (k, m) right-hand sides f (dense, or sparse: densified one block at a time)."""
    fc = sp.csc_matrix(f) if sp.issparse(f) else None
    m = f.shape[1]
    out = np.empty((n, m))
    for j0 in range(0, m, SOLVE_BLOCK):
        j1 = min(m, j0 + SOLVE_BLOCK)
        fb = fc[:, j0:j1].toarray() if fc is not None else np.asarray(f[:, j0:j1], dtype=np.float64)
        out[:, j0:j1] = solve(fb, j0, j1)
    return out


class ConstrainedSolver:
    """Exact solution operator of (1) (module docstring).

    K, M : (n, n) sparse K_II [N/m] and M_II [kg]; C : (nc, n) sparse constraint rows
    Z : (n, r) kernel of K (rigid motions free in K_II); backend : factorization backend
    keep_y : keep Y = K_p^-1 C^T (n, nc) dense (None: when it takes at most y_keep_bytes())
    """

    def __init__(self, K: sp.csr_matrix, M: sp.csr_matrix, C: sp.csr_matrix, Z: np.ndarray,
                 *, backend: str = "auto", keep_y: bool | None = None) -> None:
        self.K = sp.csr_matrix(K)
        self.M = sp.csr_matrix(M)
        self.C = sp.csr_matrix(C)
        self.n = self.K.shape[0]
        Z = np.asarray(Z, dtype=np.float64).reshape(self.n, -1)
        nc, r = self.C.shape[0], Z.shape[1]
        if r and nc < r:
            raise SolverError(f"the interfaces leave {r} rigid-body motion(s) free (only {nc} rbe3 rows to hold them)")
        Kp, self.pins = pinned(self.K, Z)
        self.factor = factorize(Kp, symmetric=True, backend=backend)
        self.backend = self.factor.backend
        self.Z = Z
        self.n_solves = 0
        # Y = K_p^-1 C^T (n, nc) dense, from the sparse C^T block by block (or only C Y)
        Ct = self.C.T.tocsc()
        self.Y: np.ndarray | None = None
        if (8 * self.n * nc <= y_keep_bytes()) if keep_y is None else keep_y:
            self.Y = _by_column_blocks(Ct, self.n, lambda fb, j0, j1: self._solve_raw(fb))
        if nc or r:
            if self.Y is not None:
                CY = np.asarray(self.C @ self.Y)
            else:
                CY = _by_column_blocks(Ct, nc, lambda fb, j0, j1: np.asarray(self.C @ self._solve_raw(fb)))
            CZ = np.asarray(self.C @ Z)
            A = np.zeros((nc + r, nc + r))
            A[:r, :nc] = CZ.T  # Z^T C^T
            A[r:, :nc] = -CY
            A[r:, nc:] = CZ
            try:
                self._lu = sla.lu_factor(A)
            except (np.linalg.LinAlgError, ValueError) as exc:
                raise SolverError("the interfaces do not hold the body (constraint system singular)") from exc
            As = A / np.linalg.norm(A, axis=0)
            As = As / np.linalg.norm(As, axis=1)[:, None]
            rc = np.linalg.cond(As)
            if not np.isfinite(rc) or rc > 1e12:
                raise SolverError(
                    f"the interfaces do not hold the body: the constraint system is singular (condition {rc:.1e})"
                )
        else:
            self._lu = None

    def _solve_raw(self, f: np.ndarray) -> np.ndarray:
        g = np.array(f, dtype=np.float64, copy=True)
        if self.pins.size:
            g[self.pins] = 0.0
        self.n_solves += 1 if g.ndim == 1 else g.shape[1]
        return self.factor.solve(g)

    def solve(self, f: np.ndarray | sp.spmatrix, e: np.ndarray | None = None) -> np.ndarray:
        """x of (1): f (n,) or (n, m) loads (dense, or sparse: densified block by block); e (nc,)
        or (nc, m) constraint values (None = 0).

        Many right-hand sides are solved SOLVE_BLOCK columns at a time into one (n, m) result, so
        that the temporaries of a solve (the factor's output, the constraint corrections) stay
        (n, SOLVE_BLOCK): a long body's constraint modes would otherwise hold several (n, m) copies.
        """
        if not sp.issparse(f) and (f.ndim == 1 or f.shape[1] <= SOLVE_BLOCK):
            return self._solve_block(np.asarray(f, dtype=np.float64), e)
        return _by_column_blocks(f, self.n, lambda fb, j0, j1: self._solve_block(fb, None if e is None else e[:, j0:j1]))

    def _solve_block(self, f: np.ndarray, e: np.ndarray | None = None) -> np.ndarray:
        xf = self._solve_raw(f) if f.any() else np.zeros(f.shape)
        if self._lu is None:
            return xf
        nc = self.C.shape[0]
        rhs_top = self.Z.T @ f
        rhs_bot = -np.asarray(self.C @ xf)
        if e is not None:
            rhs_bot = rhs_bot + e
        sol = sla.lu_solve(self._lu, np.concatenate([rhs_top, rhs_bot], axis=0))
        lam, a = sol[:nc], sol[nc:]
        Ylam = self.Y @ lam if self.Y is not None else self._solve_raw(np.asarray(self.C.T @ lam))
        return xf - Ylam + self.Z @ a

    def modes(self, n_modes: int, *, tol: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The n_modes lowest constrained eigenpairs: omega2 (m,), phi (n, m) M-orthonormal, residuals (m,)."""
        n = self.n
        n_free = n - self.C.shape[0]
        if n_modes >= n_free - 1:
            raise SolverError(f"{n_modes} fixed-interface modes asked, but only {n_free} interior DOFs remain")
        op = LinearOperator((n, n), matvec=self.solve, matmat=self.solve, dtype=np.float64)
        Mdiag = float(self.M.diagonal().mean())
        v0 = self.solve(np.asarray(self.M @ np.ones(n)) + np.linspace(0.0, 1.0, n) * Mdiag)
        try:
            _, vecs = eigsh(self.K, k=n_modes, M=self.M, sigma=0.0, which="LM", OPinv=op, tol=tol, v0=v0)
        except ArpackNoConvergence as exc:
            raise SolverError(f"Lanczos did not converge for {n_modes} fixed-interface modes") from exc
        except ArpackError as exc:
            raise SolverError(f"ARPACK failed: {exc}") from exc
        return self._rayleigh_ritz(vecs)

    def block_modes(self, start: np.ndarray, *, n_modes: int | None = None, max_omega2: float | None = None,
                    tol: float = BLOCK_TOL, max_dim: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Lowest constrained eigenpairs by block shift-invert Lanczos with full reorthogonalization.

        The M-orthonormal basis Q = [W_1, W_2, ...] grows by W_{j+1} B_j = OP W_j - Q T_j (the
        Gram-Schmidt coefficients of each new block are the columns of T = Q^T M OP Q), so the
        Ritz pairs (mu, y) of T come with their residuals ||OP x - mu x||_M / mu = ||B_j y_j|| / mu
        for free (y_j the last block of y). omega2 = 1 / mu; the converged vectors get a final
        Rayleigh-Ritz step on K.

        start : (n, p) start block (already in the constrained space, e.g. OP applied to loads)
        n_modes : the number of modes wanted, or
        max_omega2 : every mode with omega^2 <= max_omega2 [rad^2/s^2] (and the next one, roughly
            converged, to show that none is missing below the bound)
        Returns omega2 (m,), phi (n, m) M-orthonormal, residuals (m,).
        """
        n = self.n
        n_free = n - self.C.shape[0]
        if n_free <= DENSE_LIMIT:
            return self._dense_modes(n_modes, max_omega2)
        limit = max_dim or min(n_free - 1, 4000)
        W, _ = self.m_orthonormalize(np.asarray(start, dtype=np.float64), np.zeros((n, 0)))
        Q = W
        T = np.zeros((0, 0))
        while True:
            if W.shape[1] == 0:
                raise SolverError("block Krylov basis exhausted before the modes converged")
            raw = self.solve(np.asarray(self.M @ W))  # OP W_j
            W_next, coef = self.m_orthonormalize(raw, Q)  # raw = Q coef[:k] + W_next B
            k = Q.shape[1]
            col = coef[:k]  # (k, p): the new column block of T
            T = _grow(T, col)
            B = coef[k:]  # (p_next, p)
            mu, Y = np.linalg.eigh(0.5 * (T + T.T))
            order = np.argsort(-mu)  # largest mu = lowest omega^2
            mu, Y = mu[order], Y[:, order]
            p = W.shape[1]
            res = np.linalg.norm(B @ Y[k - p:], axis=0) / np.maximum(np.abs(mu), 1e-300)
            theta = 1.0 / mu
            want = self._wanted(theta, n_modes, max_omega2)
            if want is not None:
                bound = np.full(want, tol)
                if max_omega2 is not None:
                    bound[-1] = PROOF_TOL  # the mode above the bound need only be roughly converged
                if np.all(mu[:want] > 0.0) and np.all(res[:want] <= bound):
                    if max_omega2 is not None:
                        want -= 1
                    return self._rayleigh_ritz(Q @ Y[:, :want])
            if k + W_next.shape[1] > limit:
                raise SolverError(f"block Krylov did not converge within {limit} basis vectors")
            Q = np.hstack([Q, W_next])
            W = W_next

    def _dense_modes(self, n_modes: int | None, max_omega2: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Small problems: the constrained eigenproblem on a dense null-space basis of C."""
        K, M = self.K.toarray(), self.M.toarray()
        N = sla.null_space(self.C.toarray()) if self.C.shape[0] else np.eye(self.n)
        Kn, Mn = N.T @ K @ N, N.T @ M @ N
        if n_modes is not None:
            w, Y = sla.eigh(Kn, Mn, subset_by_index=[0, n_modes - 1])
        else:
            w, Y = sla.eigh(Kn, Mn, subset_by_value=[-np.inf, max_omega2])
        phi = N @ Y
        return w, phi, self.residuals(phi, w)

    @staticmethod
    def _wanted(theta: np.ndarray, n_modes: int | None, max_omega2: float | None) -> int | None:
        """How many leading Ritz pairs must converge now (None: not enough basis yet)."""
        if n_modes is not None:
            return n_modes if theta.size >= n_modes + 2 else None
        above = np.nonzero(theta > max_omega2)[0]
        if above.size == 0 or above[0] + 1 >= theta.size:
            return None
        return int(above[0]) + 1

    def m_orthonormalize(self, W: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """W M-orthogonalized against Q (two Gram-Schmidt passes) and M-orthonormalized.

        Returns (W_new (n, p'), coef (k + p', p)) with W = Q coef[:k] + W_new coef[k:]; columns
        that are dependent (Gram eigenvalue below DEPENDENT_RTOL of the largest) are dropped.
        """
        k = Q.shape[1]
        C = np.zeros((k, W.shape[1]))
        for _ in range(2):
            if k:
                c = Q.T @ np.asarray(self.M @ W)
                W = W - Q @ c
                C += c
        G = W.T @ np.asarray(self.M @ W)
        g, V = np.linalg.eigh(0.5 * (G + G.T))
        keep = g > DEPENDENT_RTOL * max(g.max(initial=0.0), 1e-300)
        root = np.sqrt(g[keep])
        W_new = W @ (V[:, keep] / root)
        B = root[:, None] * V[:, keep].T  # W = W_new B (up to the dropped directions)
        return W_new, np.vstack([C, B])

    def _rayleigh_ritz(self, V: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        G = V.T @ np.asarray(self.M @ V)
        try:
            L = np.linalg.cholesky(0.5 * (G + G.T))
        except np.linalg.LinAlgError as exc:
            raise SolverError("Lanczos vectors are dependent in M") from exc
        Q = sla.solve_triangular(L, V.T, lower=True).T
        H = Q.T @ np.asarray(self.K @ Q)
        w, Y = np.linalg.eigh(0.5 * (H + H.T))
        phi = Q @ Y
        return w, phi, self.residuals(phi, w)

    def residuals(self, phi: np.ndarray, omega2: np.ndarray) -> np.ndarray:
        """(m,) shift-invert residuals ||omega2 S M phi - phi||_M of M-normalized phi.

        S M is the constrained Green's operator (its eigenvalues are 1 / omega2), so this is the
        relative residual of the inverted problem: it measures the mode in the energy that matters
        for the low spectrum and is not polluted by round-off in the high-frequency components the
        way ||K phi - omega2 M phi|| is.
        """
        r = self.solve(np.asarray(self.M @ phi)) * omega2 - phi
        return np.sqrt(np.maximum(np.sum(r * np.asarray(self.M @ r), axis=0), 0.0))
