"""Sparse direct factorization with interchangeable backends.

``factorize(A)`` factors a sparse matrix once and returns a :class:`Factor` whose ``solve``
is reused for many right-hand sides (shift-invert Lanczos, static load cases, constraint modes).

Backends (``BACKENDS``, fastest first as measured on hex20 FE matrices, docs/benchmarks.md):

``"cholmod"``
    CHOLMOD supernodal Cholesky (SuiteSparse, through scikit-sparse; optional extra
    ``cadfem-mbs[fast]``). Symmetric matrices only. LL' for positive definite matrices; an
    indefinite symmetric matrix (shift inside the spectrum) falls back to CHOLMOD's simplicial
    LDL'.
``"pardiso"``
    Intel MKL PARDISO (through pypardiso; optional extra ``cadfem-mbs[fast]``). Symmetric
    matrices use the upper triangle with matrix type 2 (SPD) and fall back to type -2
    (symmetric indefinite, Bunch-Kaufman pivoting); non-symmetric ones use type 11.
``"superlu"``
    SciPy's SuperLU, always available. For symmetric matrices it runs in symmetric mode
    (``SymmetricMode=True``) with the minimum-degree ordering of A' + A and a low diagonal
    pivot threshold, which for SPD FE matrices gives 2-3x less fill than the default COLAMD.

``backend="auto"`` takes the first installed backend of ``BACKENDS``; SuperLU is the fallback.
"""

from __future__ import annotations

import contextlib
import importlib.util
from collections.abc import Callable
from functools import cache

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from cadfem.errors import InputError, SolverError

#: backend names, fastest first (measured ranking, see docs/benchmarks.md "FE modal")
BACKENDS: tuple[str, ...] = ("cholmod", "pardiso", "superlu")

_INSTALL_HINT = {
    "cholmod": (
        "install SuiteSparse and scikit-sparse: `apt-get install libsuitesparse-dev` then "
        "`pip install 'scikit-sparse==0.4.16'` (or `pip install 'cadfem-mbs[fast]'`)"
    ),
    "pardiso": "install Intel MKL PARDISO bindings: `pip install pypardiso` (or `pip install 'cadfem-mbs[fast]'`)",
    "superlu": "SuperLU ships with SciPy",
}

#: SuperLU settings for symmetric matrices (measured, docs/benchmarks.md)
SUPERLU_SYMMETRIC = {
    "permc_spec": "MMD_AT_PLUS_A",
    "diag_pivot_thresh": 0.01,
    "options": {"SymmetricMode": True},
}


class Factor:
    """A factorization of a square sparse matrix A, reused for many right-hand sides.

    Attributes
    ----------
    backend : name of the backend that produced it (one of ``BACKENDS``)
    shape : (n, n) shape of A
    nnz_factor : number of stored entries of the factor(s) (L + U for SuperLU, L for CHOLMOD
        and PARDISO), ``None`` where the backend does not report it cheaply
    """

    __slots__ = ("_backend", "_keep", "_nnz", "_shape", "_solve")

    def __init__(
        self,
        backend: str,
        shape: tuple[int, int],
        nnz_factor: int | None,
        solve: Callable[[np.ndarray], np.ndarray],
        keep: object = None,
    ) -> None:
        self._backend = backend
        self._shape = shape
        self._nnz = nnz_factor
        self._solve = solve
        self._keep = keep  # the backend object that owns the factor memory

    @property
    def backend(self) -> str:
        return self._backend

    @property
    def shape(self) -> tuple[int, int]:
        return self._shape

    @property
    def nnz_factor(self) -> int | None:
        return self._nnz

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve A x = b.

        b : (n,) or (n, k) right-hand side(s); returns x with the same shape (float64).
        """
        b = np.asarray(b, dtype=np.float64)
        n = self._shape[0]
        if b.ndim not in (1, 2) or b.shape[0] != n:
            raise InputError(f"right-hand side must have shape ({n},) or ({n}, k), got {b.shape}")
        if b.ndim == 2 and b.shape[1] == 0:
            return np.zeros_like(b)
        x = np.asarray(self._solve(b), dtype=np.float64).reshape(b.shape)
        if not np.all(np.isfinite(x)):
            raise SolverError(f"{self._backend} solve returned non-finite values (singular matrix?)")
        return x

    __call__ = solve

    def __repr__(self) -> str:
        return f"Factor(backend={self._backend!r}, shape={self._shape}, nnz_factor={self._nnz})"


@cache
def _is_installed(name: str) -> bool:
    if name == "superlu":
        return True
    if name == "cholmod":
        if importlib.util.find_spec("sksparse") is None:
            return False
        try:
            import sksparse.cholmod  # noqa: F401
        except ImportError:
            return False
        return True
    if name == "pardiso":
        if importlib.util.find_spec("pypardiso") is None:
            return False
        try:
            _pardiso_solver(11)  # loads mkl_rt
        except (ImportError, OSError):
            return False
        return True
    return False


def available_backends() -> tuple[str, ...]:
    """Installed backends, fastest first (SuperLU is always last and always present)."""
    return tuple(b for b in BACKENDS if _is_installed(b))


def resolve_backend(backend: str, *, symmetric: bool = True) -> str:
    """The concrete backend ``factorize`` will use for ``backend`` (``"auto"`` resolved).

    Raises InputError for an unknown name or a backend that is not installed.
    """
    if backend == "auto":
        for name in available_backends():
            if name == "cholmod" and not symmetric:
                continue
            return name
        return "superlu"
    if backend not in BACKENDS:
        raise InputError(
            f"unknown factorization backend {backend!r}; valid: 'auto', "
            + ", ".join(repr(b) for b in BACKENDS)
        )
    if not _is_installed(backend):
        raise InputError(f"factorization backend {backend!r} is not installed: {_INSTALL_HINT[backend]}")
    if backend == "cholmod" and not symmetric:
        raise InputError("backend 'cholmod' factors symmetric matrices only; use 'pardiso' or 'superlu'")
    return backend


def factorize(A: sp.spmatrix | sp.sparray, *, symmetric: bool = True, backend: str = "auto",
              reusable: bool = False) -> Factor:
    """Factor the square sparse matrix A once (``reusable``: keep what :func:`refactorize` needs
    to redo only the numerical factorization of a matrix of the same pattern; PARDISO only).

    Parameters
    ----------
    A : (n, n) sparse matrix (any SciPy sparse format; CSR expected), float64
    symmetric : A is symmetric (only then are CHOLMOD and the symmetric modes of PARDISO /
        SuperLU used; the caller guarantees symmetry, it is not checked)
    backend : ``"auto"`` or one of ``BACKENDS``

    Returns
    -------
    Factor with ``solve(b)`` for (n,) or (n, k) right-hand sides.

    Raises
    ------
    InputError : A is not square / sparse, unknown or uninstalled backend
    SolverError : the matrix is singular for the backend
    """
    if not sp.issparse(A):
        raise InputError(f"factorize expects a scipy.sparse matrix, got {type(A).__name__}")
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise InputError(f"factorize expects a square matrix, got shape {A.shape}")
    if A.shape[0] == 0:
        raise InputError("factorize got an empty (0 x 0) matrix")
    name = resolve_backend(backend, symmetric=symmetric)
    A = sp.csr_matrix(A, dtype=np.float64)
    if name == "superlu":
        return _superlu(A, symmetric)
    if name == "cholmod":
        return _cholmod(A)
    return _pardiso(A, symmetric, reusable)


def _superlu(A: sp.csr_matrix, symmetric: bool) -> Factor:
    kwargs = SUPERLU_SYMMETRIC if symmetric else {"permc_spec": "COLAMD"}
    try:
        lu = splu(A.tocsc(), **kwargs)
    except RuntimeError as exc:  # "Factor is exactly singular"
        raise SolverError(f"SuperLU factorization failed: {exc}") from exc
    return Factor("superlu", A.shape, int(lu.L.nnz + lu.U.nnz), lu.solve, lu)


def _cholmod(A: sp.csr_matrix) -> Factor:
    import warnings

    from sksparse.cholmod import (
        CholmodError,
        CholmodNotPositiveDefiniteError,
        CholmodWarning,
        analyze,
    )

    Ac = A.tocsc()
    Ac.sort_indices()
    with warnings.catch_warnings():
        # CHOLMOD reports a non-positive pivot in some modes as a CholmodWarning
        warnings.simplefilter("error", CholmodWarning)
        try:
            f = analyze(Ac, mode="supernodal")
            f.cholesky_inplace(Ac)
        except (CholmodNotPositiveDefiniteError, CholmodWarning):
            try:  # symmetric indefinite: simplicial LDL' (no pivoting; fine for shifted FE matrices)
                f = analyze(Ac, mode="simplicial")
                f.cholesky_inplace(Ac)
            except (CholmodError, CholmodWarning) as exc:
                raise SolverError(f"CHOLMOD factorization failed: {exc}") from exc
        except CholmodError as exc:
            raise SolverError(f"CHOLMOD factorization failed: {exc}") from exc
    return Factor("cholmod", A.shape, None, f.solve_A, f)


_PARDISO_ERRORS = {
    -1: "input inconsistent",
    -2: "not enough memory",
    -3: "reordering problem",
    -4: "zero pivot, numerical factorization or iterative refinement problem",
    -7: "diagonal matrix is singular",
    -8: "32-bit integer overflow problem",
}


def _pardiso_solver(mtype: int):
    """A new PyPardisoSolver. pypardiso looks for MKL's mkl_rt library at every construction
    (ctypes.util.find_library, which starts subprocesses, then a recursive glob of the
    environment: about 0.2 s); the path found the first time is handed to the later ones through
    pypardiso's own setting, the environment variable PYPARDISO_MKL_RT."""
    import os

    from pypardiso import PyPardisoSolver

    solver = PyPardisoSolver(mtype=mtype)
    name = getattr(solver.libmkl, "_name", None)
    if name and "PYPARDISO_MKL_RT" not in os.environ:
        os.environ["PYPARDISO_MKL_RT"] = name
    return solver


def refactorize(previous: Factor | None, A: sp.spmatrix | sp.sparray, *, symmetric: bool = True,
                backend: str = "auto") -> Factor:
    """``factorize(A)``, reusing the symbolic analysis (ordering and fill pattern) of ``previous``
    where it is a PARDISO factor, of the same symmetry, of a matrix with A's sparsity pattern: only
    the numerical factorization is redone (a Newton loop's tangents; at 16 000 unknowns the
    analysis is about three quarters of a symmetric factorization, docs/benchmarks.md). In that
    case ``previous`` is consumed: its solve raises SolverError from then on. Any other case, or a
    numerical factorization that fails on the kept analysis, factors A afresh."""
    handle = previous._keep if previous is not None else None

    def fresh() -> Factor:
        return factorize(A, symmetric=symmetric, backend=backend, reusable=True)

    if not isinstance(handle, _PardisoHandle) or handle.solver is None or handle.pos is None \
            or handle.symmetric != symmetric or not sp.issparse(A) or A.shape != handle.S.shape:
        return fresh()
    if resolve_backend(backend, symmetric=symmetric) != "pardiso":
        return fresh()
    Ac = _canonical(A)
    if not (np.array_equal(Ac.indptr, handle.indptr) and np.array_equal(Ac.indices, handle.indices)):
        return fresh()
    from pypardiso.pardiso_wrapper import PyPardisoError

    S = handle.S.copy()
    S.data = np.where(handle.pos >= 0, Ac.data[np.maximum(handle.pos, 0)], 0.0)
    solver = handle.solver
    try:
        _pardiso_call(solver, 22, S, handle.ia, handle.ja, np.zeros((S.shape[0], 1)))
    except PyPardisoError:
        solver = None
    if solver is None or solver.iparm[13] > 0:  # failed or perturbed on the kept analysis: afresh
        handle.release()
        return fresh()
    handle.solver = None  # the analysis (and the numerical factor) now belong to the new factor
    return _pardiso_factor(solver, S, handle.ia, handle.ja, symmetric, Ac, handle.pos)


def _canonical(A: sp.spmatrix | sp.sparray) -> sp.csr_matrix:
    """A as a CSR matrix with sorted indices and no duplicates (its sparsity pattern comparable)."""
    Ac = sp.csr_matrix(A, dtype=np.float64, copy=True)
    Ac.sum_duplicates()
    Ac.sort_indices()
    return Ac


def _pardiso(A: sp.csr_matrix, symmetric: bool, reusable: bool = False) -> Factor:
    from pypardiso.pardiso_wrapper import PyPardisoError

    n = A.shape[0]
    if reusable:
        # S (what PARDISO factors) built from A's entries numbered 1..nnz, so that S.data =
        # A.data[pos] (pos = -1: a diagonal entry that A lacks), for refactorize
        Ac = _canonical(A)
        source = sp.csr_matrix((np.arange(1.0, Ac.nnz + 1.0), Ac.indices, Ac.indptr), shape=Ac.shape)
    else:
        Ac, source = None, A
    if symmetric:
        # upper triangle with every diagonal entry stored (PARDISO's symmetric types need it)
        U = sp.triu(source, format="coo")
        diag = np.arange(n)
        S = sp.coo_matrix(
            (np.concatenate([U.data, np.zeros(n)]), (np.concatenate([U.row, diag]), np.concatenate([U.col, diag]))),
            shape=A.shape,
        ).tocsr()
        mtypes = (2, -2)
    else:
        S = source.copy()
        mtypes = (11,)
    S.sum_duplicates()
    S.sort_indices()
    pos = None
    if Ac is not None:
        pos = S.data.astype(np.int64) - 1
        S.data = np.where(pos >= 0, Ac.data[np.maximum(pos, 0)], 0.0)
    ia = (S.indptr + 1).astype(np.int32)
    ja = (S.indices + 1).astype(np.int32)
    solver = None
    code = None
    for mtype in mtypes:
        trial = _pardiso_solver(mtype)
        trial.iparm[0] = 1  # use the iparm values below, defaults elsewhere
        trial.iparm[1] = 2  # METIS nested dissection ordering
        trial.iparm[7] = 0  # no iterative refinement: keeps the solve one fixed linear operator (Lanczos)
        trial.iparm[9] = 13 if mtype == 11 else 8  # pivot perturbation 1e-13 / 1e-8
        trial.iparm[10] = 1 if mtype == 11 else 0  # scaling (non-symmetric)
        trial.iparm[12] = 1 if mtype == 11 else 0  # weighted matching (non-symmetric)
        trial.iparm[17] = -1  # report the number of factor non-zeros
        try:
            _pardiso_call(trial, 12, S, ia, ja, np.zeros((n, 1)))
        except PyPardisoError as exc:
            code = exc.value
            _pardiso_free(trial, S, ia, ja)
            continue
        if trial.iparm[13] > 0:  # perturbed pivots: the factor is of a different matrix
            perturbed = int(trial.iparm[13])
            _pardiso_free(trial, S, ia, ja)
            raise SolverError(
                f"PARDISO met {perturbed} (near-)zero pivots and perturbed them: the matrix is singular "
                "or nearly so (for a modal solve, move the shift away from an eigenvalue)"
            )
        solver = trial
        break
    if solver is None:
        raise SolverError(
            f"PARDISO factorization failed with error {code}: {_PARDISO_ERRORS.get(code, 'see the MKL manual')}"
        )

    return _pardiso_factor(solver, S, ia, ja, symmetric, Ac, pos)


def _pardiso_factor(solver, S: sp.csr_matrix, ia: np.ndarray, ja: np.ndarray, symmetric: bool,
                    Ac: sp.csr_matrix | None, pos: np.ndarray | None) -> Factor:
    """The Factor of a factored PARDISO solver; its handle keeps what refactorize needs (Ac, the
    factored matrix's canonical form, and pos; None: not reusable)."""
    handle = _PardisoHandle(solver, S, ia, ja, symmetric, None if Ac is None else Ac.indptr,
                            None if Ac is None else Ac.indices, pos)

    def solve(b: np.ndarray) -> np.ndarray:
        if handle.solver is None:
            raise SolverError("this PARDISO factor was refactorized or released; use the new factor")
        rhs = np.asfortranarray(b.reshape(b.shape[0], -1))
        return _pardiso_call(handle.solver, 33, S, ia, ja, rhs)

    return Factor("pardiso", S.shape, int(solver.iparm[17]), solve, handle)


def _pardiso_call(solver, phase: int, S: sp.csr_matrix, ia, ja, b: np.ndarray) -> np.ndarray:
    """One PARDISO call with cached 1-based index arrays (pypardiso recomputes them per call)."""
    import ctypes

    from pypardiso.pardiso_wrapper import PyPardisoError

    x = np.zeros_like(b, order="F")
    err = ctypes.c_int32(0)
    i32 = ctypes.POINTER(ctypes.c_int32)
    f64 = ctypes.POINTER(ctypes.c_double)
    solver._mkl_pardiso(
        solver.pt.ctypes.data_as(ctypes.POINTER(solver._pt_type[0])),
        ctypes.byref(ctypes.c_int32(1)),
        ctypes.byref(ctypes.c_int32(1)),
        ctypes.byref(ctypes.c_int32(solver.mtype)),
        ctypes.byref(ctypes.c_int32(phase)),
        ctypes.byref(ctypes.c_int32(S.shape[0])),
        S.data.ctypes.data_as(f64),
        ia.ctypes.data_as(i32),
        ja.ctypes.data_as(i32),
        solver.perm.ctypes.data_as(i32),
        ctypes.byref(ctypes.c_int32(b.shape[1])),
        solver.iparm.ctypes.data_as(i32),
        ctypes.byref(ctypes.c_int32(0)),
        b.ctypes.data_as(f64),
        x.ctypes.data_as(f64),
        ctypes.byref(err),
    )
    if err.value != 0:
        raise PyPardisoError(err.value)
    return x


def _pardiso_free(solver, S, ia, ja) -> None:
    with contextlib.suppress(Exception):  # releasing memory must never raise
        _pardiso_call(solver, -1, S, ia, ja, np.zeros((S.shape[0], 1)))


class _PardisoHandle:
    """Owns the PARDISO internal memory; released when the Factor is garbage collected (or handed
    on by refactorize: ``solver`` None). indptr, indices: the factored matrix's CSR pattern; pos:
    where S's entries come from in its data (-1: an added diagonal zero)."""

    def __init__(self, solver, S, ia, ja, symmetric: bool, indptr: np.ndarray | None, indices: np.ndarray | None,
                 pos: np.ndarray | None) -> None:
        self.solver, self.S, self.ia, self.ja = solver, S, ia, ja
        self.symmetric, self.indptr, self.indices, self.pos = symmetric, indptr, indices, pos

    def release(self) -> None:
        if self.solver is not None:
            _pardiso_free(self.solver, self.S, self.ia, self.ja)
            self.solver = None

    def __del__(self) -> None:
        self.release()
