"""Solving with a static tangent: dense for small systems, sparse for long chains of bodies.

A track of many bodies (a rail of cells, mbs/track/rail_cells.py) couples each body only to its
neighbours and its seats, so its tangent is banded: a dense factorization costs n^3 / 3 and n^2
memory where a sparse one costs about n. ``SPARSE_FROM`` is the size from which the statics build
their tangents sparse (measured crossover, docs/benchmarks.md "Kilometres of rail").

:func:`symmetric_solver` factors a symmetric tangent once and returns its solve: Cholesky, else
LU, else (dense and small only) least squares for a singular tangent; a sparse tangent uses the
sparse backends of :mod:`cadfem.linsolve` (CHOLMOD, PARDISO or SuperLU).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.linalg.lapack import dgetrf as _getrf
from scipy.linalg.lapack import dgetrs as _getrs

from cadfem.errors import SolverError
from cadfem.linsolve import Factor, factorize, refactorize
from mbs.forces.tangent import Matrix

#: coordinates from which the statics build and factor their tangents sparse
SPARSE_FROM = 1500
#: a sparse tangent that no sparse factorization takes is solved dense up to this size (least
#: squares for a singular one); beyond it, that is an error
DENSE_FALLBACK_MAX = 6000

#: the choices of a simulation's ``[solver] matrices``: from SPARSE_FROM coordinates, or always one kind
MATRICES = ("auto", "dense", "sparse")

Solve = Callable[[np.ndarray], np.ndarray]


def sparse_wanted(n: int, matrices: str = "auto") -> bool:
    """Whether a system of n coordinates (velocities and multipliers) gets sparse matrices, for
    the choice ``matrices`` (one of MATRICES)."""
    if matrices not in MATRICES:
        raise SolverError(f"matrices = {matrices!r}; valid: {', '.join(MATRICES)}")
    return matrices == "sparse" or (matrices == "auto" and n >= SPARSE_FROM)


class Factors:
    """The sparse factorizations of a Newton loop, whose matrices share one sparsity pattern: each
    keeps the symbolic analysis of the one before (PARDISO, :func:`cadfem.linsolve.refactorize`;
    the solve of the one before then refuses). Pass one to general_solver / symmetric_solver."""

    def __init__(self) -> None:
        self._last: dict[bool, Factor] = {}

    def factor(self, A: sp.csr_matrix, symmetric: bool) -> Solve:
        f = refactorize(self._last.pop(symmetric, None), A, symmetric=symmetric)
        self._last[symmetric] = f
        return f.solve


def _sparse_factor(A: Matrix, symmetric: bool, factors: Factors | None) -> Solve:
    A = sp.csr_matrix(A)
    return factors.factor(A, symmetric) if factors is not None else factorize(A, symmetric=symmetric).solve


def general_solver(A: Matrix, what: str = "iteration matrix", factors: Factors | None = None) -> Solve:
    """The solve b -> A^-1 b of a square, not necessarily symmetric, (n, n) matrix A factored
    once: dense LU (LAPACK getrf), or for a CSR matrix the sparse LU of :mod:`cadfem.linsolve`
    (PARDISO's non-symmetric type, else SuperLU; ``factors``: reusing the last one's analysis).
    A singular A raises SolverError naming ``what``."""
    if sp.issparse(A):
        try:
            return _sparse_factor(A, False, factors)
        except SolverError as exc:
            raise SolverError(f"{what}: {exc}") from None
    lu, piv, info = _getrf(np.asfortranarray(A, dtype=np.float64), overwrite_a=True)
    if info != 0 or not np.all(np.isfinite(lu)):
        raise SolverError(f"{what}: singular (LAPACK getrf info {info})")
    return lambda b: _getrs(lu, piv, b)[0]


def symmetric_solver(K: Matrix, what: str = "tangent", factors: Factors | None = None) -> Solve:
    """The solve Q -> K^-1 Q for the symmetric (n, n) tangent K, dense or sparse (``factors``:
    reusing the last sparse factorization's analysis); ``what`` names it in the error of a
    singular sparse tangent too large to solve dense."""
    if sp.issparse(K):
        for symmetric in (True, False):
            try:
                return _sparse_factor(K, symmetric, factors)
            except SolverError:
                continue
        n = K.shape[0]
        if n > DENSE_FALLBACK_MAX:
            raise SolverError(f"{what}: the sparse tangent of {n} coordinates is singular (a motion that no "
                              f"spring holds); no dense fallback above {DENSE_FALLBACK_MAX} coordinates")
        K = K.toarray()
    try:
        c = scipy.linalg.cho_factor(K, check_finite=False)
        return lambda Q: scipy.linalg.cho_solve(c, Q, check_finite=False)
    except np.linalg.LinAlgError:
        pass
    try:
        with warnings.catch_warnings():  # a singular tangent is met below (least squares)
            warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
            lu = scipy.linalg.lu_factor(K, check_finite=False)
    except (np.linalg.LinAlgError, ValueError):
        lu = None
    if lu is not None and np.all(np.isfinite(lu[0])) and np.abs(np.diag(lu[0])).min() > 0.0:
        return lambda Q: scipy.linalg.lu_solve(lu, Q, check_finite=False)
    return lambda Q: np.linalg.lstsq(K, Q, rcond=1e-12)[0]
