"""The analytic static tangent of linear bodies and unstressed bushings equals the
finite-difference tangent, and is refused (None) where it would not be exact."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs.integrate.jacobian import TangentJacobian
from mbs.integrate.linear_tangent import static_tangent
from mbs.scenario.build import scenario_from_dict


def _fd(system, q):
    v = np.zeros(system.n_v)
    return TangentJacobian(system)(lambda qq, vv: -system.forces(0.0, qq, vv), q, v, central=True, velocity=False)[0]


def _blocks(tmp_path: Path, **bushing_extra):
    """Two rigid blocks (turned axes, off-centre markers) on bushings: ground - a, a - b."""
    K6 = np.diag([3e8, 2e8, 5e8, 4e6, 7e6, 2e6])
    K6[0, 4] = K6[4, 0] = 1e7  # a coupled (symmetric) bushing
    c, s = np.cos(0.3), np.sin(0.3)
    data = {
        "scenario": {"name": "blocks"},
        "bodies": {
            "a": {"type": "rigid", "mass_kg": 90.0, "inertia_kg_m2": [2.0, 3.0, 4.0], "position_m": [0.1, 0.2, 0.3],
                  "markers": {"top": {"position_m": [0.05, -0.1, -0.2], "x_axis": [c, s, 0.0], "z_axis": [0.0, 0.0, 1.0]},
                              "base": [0.0, 0.1, 0.25]}},
            "b": {"type": "rigid", "mass_kg": 20.0, "inertia_kg_m2": [0.5, 0.4, 0.3], "position_m": [0.1, 0.0, -0.2],
                  "markers": {"foot": [0.02, 0.05, 0.1]}},
        },
        "ground": {"markers": {"bed": {"position_m": [0.1, 0.3, 0.55]}}},
        "forces": {
            "bed": {"type": "bushing", "a": "ground.bed", "b": "a.base", "stiffness": K6.tolist(), **bushing_extra},
            "joint": {"type": "bushing", "a": "a.top", "b": "b.foot", "stiffness": (0.5 * K6).tolist()},
        },
    }
    return scenario_from_dict(data, tmp_path, "blocks").system


def test_rigid_blocks_on_bushings_match_finite_differences(tmp_path: Path) -> None:
    system = _blocks(tmp_path)
    q0, _ = system.initial_state()
    K = static_tangent(system, q0)
    assert K is not None
    fd = _fd(system, q0)
    assert np.abs(K - fd).max() <= 1e-6 * np.abs(fd).max()
    assert np.abs(K - K.T).max() <= 1e-9 * np.abs(K).max()  # symmetric bushings: a potential
    # the ground bushing pins block a: K positive definite (no free rigid-body motion)
    assert np.linalg.eigvalsh(0.5 * (K + K.T)).min() > 0.0


def test_stressed_or_preloaded_bushings_are_left_to_finite_differences(tmp_path: Path) -> None:
    q0, _ = (s := _blocks(tmp_path, preload=[0.0, 0.0, 1e3, 0.0, 0.0, 0.0])).initial_state()
    assert static_tangent(s, q0) is None  # a preload: the measures' curvature times the force matters
    q0, _ = (s := _blocks(tmp_path, offset=[0.0, 0.0, 0.001, 0.0, 0.0, 0.0])).initial_state()
    assert static_tangent(s, q0) is None  # stressed at the start
    s = _blocks(tmp_path)
    q0, _ = s.initial_state()
    q1 = s.retract(q0, np.full(s.n_v, 1e-3))
    assert static_tangent(s, q1) is None  # away from the unstressed state


def test_sparse_tangents_are_the_dense_ones(tmp_path: Path) -> None:
    """The CSR forms (long chains of bodies, mbs/integrate/tangent_solve.py) hold the same numbers:
    the analytic tangent, and the finite-difference K and C (the same columns, only the rows each
    column reaches stored)."""
    import scipy.sparse as sp

    system = _blocks(tmp_path, damping=[1e3, 2e3, 3e3, 10.0, 20.0, 30.0])
    q0, _ = system.initial_state()
    K, Ks = static_tangent(system, q0), static_tangent(system, q0, sparse=True)
    assert sp.issparse(Ks) and np.abs(Ks.toarray() - K).max() <= 1e-12 * np.abs(K).max()
    v = np.linspace(-0.1, 0.2, system.n_v)
    q1 = system.retract(q0, np.full(system.n_v, 1e-3))
    jac = TangentJacobian(system)

    def res(qq, vv):
        return -system.forces(0.0, qq, vv)

    Kd, Cd = jac(res, q1, v)
    Kq, Cq = jac(res, q1, v, sparse=True)
    assert sp.issparse(Kq) and sp.issparse(Cq)
    assert np.array_equal(Kq.toarray(), Kd) and np.array_equal(Cq.toarray(), Cd)
    assert np.abs(Cd).max() > 0.0  # the damping is seen
