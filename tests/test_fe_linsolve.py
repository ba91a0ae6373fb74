"""Sparse factorization backends: accuracy on FE matrices, agreement, and error handling."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from cadfem import linsolve
from cadfem.errors import InputError, SolverError
from cadfem.fe.assembly import assemble
from cadfem.fe.material import IsotropicMaterial
from cadfem.linsolve import BACKENDS, available_backends, factorize, resolve_backend
from cadfem.mesh.structured import box_mesh

STEEL = IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0)


@pytest.fixture(scope="module")
def fe_system() -> tuple[sp.csr_matrix, np.ndarray]:
    """Cantilever hex20 bar (x = 0 face clamped, eliminated): an SPD FE stiffness, and 3 loads."""
    mesh = box_mesh((0.6, 0.05, 0.08), (12, 2, 3), order=2)
    model = assemble(mesh, STEEL)
    fixed = np.concatenate([3 * mesh.node_sets["x0"] + c for c in range(3)])
    free = np.setdiff1d(np.arange(model.n_dof), fixed)
    K = model.K[free][:, free].tocsr()
    rng = np.random.default_rng(7)
    B = rng.standard_normal((K.shape[0], 3)) * 1e3  # [N]
    return K, B


def test_superlu_always_available() -> None:
    assert available_backends()[-1] == "superlu"
    assert set(available_backends()) <= set(BACKENDS)


@pytest.mark.parametrize("backend", available_backends())
def test_backend_solves_fe_system(backend: str, fe_system) -> None:
    """Relative residual ||K x - b|| / ||b|| at round-off level: cond(K) eps ~ 1e-16 * 1e7."""
    K, B = fe_system
    f = factorize(K, backend=backend)
    assert f.backend == backend
    assert f.shape == K.shape
    X = f.solve(B)
    assert X.shape == B.shape
    rel = np.linalg.norm(K @ X - B, axis=0) / np.linalg.norm(B, axis=0)
    assert np.all(rel < 1e-9), rel
    x1 = f.solve(B[:, 1])  # (n,) right-hand side gives (n,) and the same column
    assert x1.shape == (K.shape[0],)
    np.testing.assert_allclose(x1, X[:, 1], rtol=0, atol=1e-12 * np.abs(X[:, 1]).max())
    if f.nnz_factor is not None:  # a Cholesky / LU factor holds at least the lower triangle of K
        assert f.nnz_factor >= (K.nnz + K.shape[0]) // 2


@pytest.mark.parametrize("backend", available_backends())
def test_backends_agree(backend: str, fe_system) -> None:
    """Every backend agrees with SuperLU to 1e-10 (relative, max norm)."""
    K, B = fe_system
    ref = factorize(K, backend="superlu").solve(B)
    X = factorize(K, backend=backend).solve(B)
    assert np.abs(X - ref).max() / np.abs(ref).max() < 1e-10


@pytest.mark.parametrize("backend", available_backends())
def test_symmetric_indefinite(backend: str, fe_system) -> None:
    """K - sigma I with sigma inside the spectrum (a shift between eigenvalues) still factors."""
    K, B = fe_system
    lam = np.sort(np.linalg.eigvalsh(K[:60, :60].toarray()))
    sigma = 0.5 * (lam[10] + lam[11])
    A = (K - sigma * sp.eye(K.shape[0])).tocsr()
    X = factorize(A, backend=backend).solve(B)
    rel = np.linalg.norm(A @ X - B) / np.linalg.norm(B)
    assert rel < 1e-8


@pytest.mark.parametrize("backend", [b for b in available_backends() if b != "cholmod"])
def test_nonsymmetric(backend: str) -> None:
    rng = np.random.default_rng(3)
    n = 300
    A = sp.random(n, n, density=0.02, random_state=rng, format="csr") + 10.0 * sp.eye(n)
    b = rng.standard_normal(n)
    x = factorize(A.tocsr(), symmetric=False, backend=backend).solve(b)
    assert np.linalg.norm(A @ x - b) / np.linalg.norm(b) < 1e-12


def test_unknown_backend_lists_valid(fe_system) -> None:
    K, _ = fe_system
    with pytest.raises(InputError, match="valid: 'auto', 'cholmod', 'pardiso', 'superlu'"):
        factorize(K, backend="mumps")


def test_uninstalled_backend_says_how_to_install(monkeypatch, fe_system) -> None:
    K, _ = fe_system
    monkeypatch.setattr(linsolve, "_is_installed", lambda name: name == "superlu")
    with pytest.raises(InputError, match="pip install pypardiso"):
        factorize(K, backend="pardiso")
    with pytest.raises(InputError, match="scikit-sparse"):
        factorize(K, backend="cholmod")
    assert resolve_backend("auto") == "superlu"  # falls back to pure SciPy
    assert factorize(K).backend == "superlu"


def test_auto_takes_fastest_installed() -> None:
    assert resolve_backend("auto") == available_backends()[0]
    assert resolve_backend("auto", symmetric=False) != "cholmod"


def test_cholmod_rejects_nonsymmetric() -> None:
    if "cholmod" not in available_backends():
        pytest.skip("CHOLMOD (scikit-sparse) not installed")
    with pytest.raises(InputError, match="symmetric matrices only"):
        factorize(sp.eye(4, format="csr"), symmetric=False, backend="cholmod")


@pytest.mark.parametrize(
    "A, match",
    [
        (np.eye(3), "scipy.sparse matrix"),
        (sp.csr_matrix((3, 4)), "square"),
    ],
)
def test_bad_matrix(A, match) -> None:
    with pytest.raises(InputError, match=match):
        factorize(A)


def test_bad_rhs_shape(fe_system) -> None:
    K, _ = fe_system
    f = factorize(K, backend="superlu")
    with pytest.raises(InputError, match="right-hand side"):
        f.solve(np.ones(K.shape[0] + 1))


@pytest.mark.parametrize("backend", available_backends())
def test_singular_matrix_raises(backend: str) -> None:
    """A matrix with a zero row/column block is singular: SolverError, never silent garbage."""
    A = sp.diags([1.0, 2.0, 0.0, 4.0]).tocsr()
    A = (A + sp.csr_matrix(([0.0], ([2], [2])), shape=(4, 4))).tocsr()
    with pytest.raises(SolverError):
        f = factorize(A, backend=backend)
        f.solve(np.ones(4))


@pytest.mark.skipif("pardiso" not in available_backends(), reason="PARDISO not installed")
@pytest.mark.parametrize("symmetric", [True, False])
def test_refactorize_keeps_the_analysis_and_gives_the_fresh_answer(fe_system, symmetric: bool) -> None:
    """A tangent of the same pattern with new values (a Newton loop's): only PARDISO's numerical
    factorization is redone. The answer is the fresh factorization's to round-off; the consumed
    factor refuses to solve; another pattern, or a factor that is not reusable, is factored afresh."""
    from cadfem.linsolve import refactorize

    K, f = fe_system
    first = factorize(K, symmetric=symmetric, backend="pardiso", reusable=True)
    K2 = K.copy()  # D K D with D = diag(d): new values, the same (symmetric) pattern
    d = 1.0 + 0.3 * np.cos(np.arange(K.shape[0])) ** 2
    rows = np.repeat(np.arange(K.shape[0]), np.diff(K.indptr))
    K2.data = K.data * d[rows] * d[K.indices]
    if not symmetric:
        K2.data[rows < K.indices] *= 1.1  # and no longer symmetric
    again = refactorize(first, K2, symmetric=symmetric)
    fresh = factorize(K2, symmetric=symmetric, backend="pardiso")
    x, y = again.solve(f), fresh.solve(f)
    assert np.abs(x - y).max() <= 1e-10 * np.abs(y).max()
    assert np.abs(K2 @ x - f).max() <= 1e-8 * np.abs(f).max()
    with pytest.raises(SolverError, match="refactorized"):
        first.solve(f)
    other = (K2 + sp.eye(K.shape[0], k=K.shape[0] // 2) * 1e-3).tocsr()  # a new off-diagonal band
    other = ((other + other.T) * 0.5).tocsr() if symmetric else other
    third = refactorize(again, other, symmetric=symmetric)
    assert np.abs(other @ third.solve(f) - f).max() <= 1e-8 * np.abs(f).max()
    assert again.solve(f).shape == f.shape  # a fresh factorization leaves the previous one alone
    plain = factorize(K, symmetric=symmetric, backend="pardiso")  # not reusable: afresh, untouched
    refactorize(plain, K2, symmetric=symmetric)
    assert np.abs(plain.solve(f) - factorize(K, symmetric=symmetric, backend="pardiso").solve(f)).max() <= \
        1e-10 * np.abs(y).max()


def test_refactorize_other_backends_factor_afresh(fe_system) -> None:
    from cadfem.linsolve import refactorize

    K, f = fe_system
    first = factorize(K, backend="superlu")
    again = refactorize(first, K * 2.0, backend="superlu")
    assert again.backend == "superlu"
    assert np.abs(first.solve(f) - 2.0 * again.solve(f)).max() <= 1e-10 * np.abs(first.solve(f)).max()
