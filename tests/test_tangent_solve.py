"""Dense and sparse static solves give the same answers (mbs/integrate/tangent_solve.py and the
sparse path of mbs.integrate.static): the factorization changes, the equilibrium does not."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from cadfem.errors import SolverError
from mbs.integrate import tangent_solve
from mbs.integrate.static import static_equilibrium
from mbs.integrate.tangent_solve import symmetric_solver
from mbs.scenario.build import scenario_from_dict


def _chain_matrix(n: int) -> sp.csr_matrix:
    """(n, n) SPD: a chain of unit springs tied to the ground at its first node (band 1)."""
    main = np.full(n, 2.0)
    main[-1] = 1.0
    return sp.diags([main, -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1], format="csr")


def test_sparse_and_dense_solves_agree() -> None:
    K = _chain_matrix(300)
    b = np.sin(np.arange(300.0))
    x_sparse, x_dense = symmetric_solver(K)(b), symmetric_solver(K.toarray())(b)
    assert np.abs(K @ x_sparse - b).max() <= 1e-9 * np.abs(b).max()
    assert np.abs(x_sparse - x_dense).max() <= 1e-10 * np.abs(x_dense).max()


def test_singular_sparse_tangent(monkeypatch: pytest.MonkeyPatch) -> None:
    """A free motion that nothing pushes: least squares (dense, small systems), else an error."""
    K = sp.csr_matrix(np.array([[2.0, 0.0, 0.0], [0.0, 1.0, -1.0], [0.0, -1.0, 1.0]]))
    b = np.array([2.0, 1.0, -1.0])  # no component along the free motion (0, 1, 1)
    x = symmetric_solver(K)(b)
    assert x == pytest.approx([1.0, 0.5, -0.5], abs=1e-12)  # the minimum-norm solution
    monkeypatch.setattr(tangent_solve, "DENSE_FALLBACK_MAX", 2)
    with pytest.raises(SolverError, match="3 coordinates is singular"):
        symmetric_solver(K, "test")


def _hung_blocks(tmp_path: Path, free: bool = False):
    """Two rigid blocks hung in a chain of bushings under gravity, with turned, off-centre markers
    (free: the first bushing leaves the vertical open, a motion that gravity pushes)."""
    K6 = [3e5, 2e5, 0.0 if free else 5e5, 4e3, 7e3, 2e3]
    data = {
        "scenario": {"name": "hung"},
        "gravity": {"vector_m_s2": [0.0, 0.0, 9.81]},
        "bodies": {
            "a": {"type": "rigid", "mass_kg": 90.0, "inertia_kg_m2": [2.0, 3.0, 4.0], "position_m": [0.1, 0.2, 0.3],
                  "markers": {"top": {"position_m": [0.05, -0.1, -0.2], "x_axis": [0.8, 0.6, 0.0],
                                      "z_axis": [0.0, 0.0, 1.0]}, "base": [0.0, 0.1, 0.25]}},
            "b": {"type": "rigid", "mass_kg": 20.0, "inertia_kg_m2": [0.5, 0.4, 0.3], "position_m": [0.1, 0.0, -0.2],
                  "markers": {"foot": [0.02, 0.05, 0.1]}},
        },
        "ground": {"markers": {"bed": {"position_m": [0.1, 0.3, 0.55]}}},
        "forces": {"bed": {"type": "bushing", "a": "ground.bed", "b": "a.base", "stiffness": K6},
                   "link": {"type": "bushing", "a": "a.top", "b": "b.foot", "stiffness": [0.5 * k for k in K6]}},
    }
    return scenario_from_dict(data, tmp_path, "hung").system


def test_sparse_static_equilibrium_is_the_dense_one(tmp_path: Path) -> None:
    system = _hung_blocks(tmp_path)
    q0, _ = system.initial_state()
    dense = static_equilibrium(system, 0.0, q0, tol=1e-12, sparse=False)
    sparse = static_equilibrium(system, 0.0, q0, tol=1e-12, sparse=True)
    assert np.abs(dense.q - q0).max() > 1e-4  # it sags
    assert np.abs(sparse.q - dense.q).max() <= 1e-12


def test_sparse_static_equilibrium_names_an_unheld_motion(tmp_path: Path) -> None:
    system = _hung_blocks(tmp_path, free=True)
    q0, _ = system.initial_state()
    with pytest.raises(SolverError, match=r"a\.vz"):
        static_equilibrium(system, 0.0, q0, sparse=True)
