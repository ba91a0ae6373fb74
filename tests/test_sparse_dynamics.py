"""The integrator's sparse path (docs/mbs.md "Sparse dynamics"): CSR mass, Jacobian and iteration
matrix, factored by a sparse LU, from SPARSE_FROM coordinates or with ``[solver] matrices =
"sparse"``. The same Newton iteration on the same residual as the dense path, so the same motion
to round-off where the iterates coincide; and the column colouring of the Jacobian that makes a
long chain's Jacobian cost independent of its length."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from cadfem.errors import InputError, SolverError
from mbs.integrate.genalpha import GeneralizedAlpha
from mbs.integrate.initial import consistent_state
from mbs.integrate.jacobian import TangentJacobian, column_colours
from mbs.integrate.tangent_solve import SPARSE_FROM, general_solver, sparse_wanted
from mbs.scenario.build import load_scenario, scenario_from_dict
from mbs.scenario.run import simulate


def _with_matrices(sc, matrices: str):
    return replace(sc, settings=replace(sc.settings, matrices=matrices))


def test_double_pendulum_sparse_is_the_dense_motion() -> None:
    """Joints: the sparse KKT iteration matrix and initial accelerations. Over 0.3 s (1200 steps)
    the positions agree to 1e-12 m (measured 3e-15) and the energy drift is the same."""
    runs = {m: simulate(_with_matrices(load_scenario("double_pendulum", t_end=0.3), m), None)
            for m in ("dense", "sparse")}
    a, b = (runs[m].results.q for m in ("dense", "sparse"))
    assert a.shape == b.shape and a.shape[0] > 20
    assert np.abs(a - b).max() <= 1e-12
    assert runs["sparse"].summary["energy_drift_rel"] == pytest.approx(runs["dense"].summary["energy_drift_rel"],
                                                                       rel=1e-3)


def test_spinning_flexible_body_sparse_is_the_dense_motion() -> None:
    """A floating flexible body, whose mass matrix changes every step (the sparse M rebuilt from
    its block): the same motion to 1e-12 (measured 1e-15) over 0.05 s."""
    runs = {m: simulate(_with_matrices(load_scenario("spinning_flexbody", t_end=0.05), m), None)
            for m in ("dense", "sparse")}
    a, b = (runs[m].results.q for m in ("dense", "sparse"))
    assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(a).max())


def _chain(n: int, tmp_path: Path, matrices: str = "auto") -> dict:
    """n rigid blocks in a row along x, each on a bushing to the ground and joined to the next by
    a bushing; the first is pushed sideways (a wave runs along the chain)."""
    bodies, forces, ground = {}, {}, {}
    for i in range(n):
        bodies[f"b{i}"] = {"type": "rigid", "mass_kg": 10.0, "inertia_kg_m2": [0.2, 0.3, 0.4],
                           "position_m": [1.0 * i, 0.0, 0.0], "velocity_m_s": [0.0, 0.1 if i == 0 else 0.0, 0.0],
                           "markers": {"left": [-0.5, 0.0, 0.0], "right": [0.5, 0.0, 0.0], "c": [0.0, 0.0, 0.0]}}
        ground[f"g{i}"] = {"position_m": [1.0 * i, 0.0, 0.0]}
        forces[f"bed{i}"] = {"type": "bushing", "a": f"ground.g{i}", "b": f"b{i}.c",
                             "stiffness": [1e5, 2e5, 3e5, 1e3, 2e3, 3e3]}
        if i:
            forces[f"link{i}"] = {"type": "bushing", "a": f"b{i - 1}.right", "b": f"b{i}.left",
                                  "stiffness": [5e5, 5e5, 5e5, 5e3, 5e3, 5e3]}
    return {"scenario": {"name": "chain", "t_end_s": 0.01},
            "solver": {"step_s": 1e-3, "rho_inf": 1.0, "matrices": matrices},
            "gravity": {"vector_m_s2": [0.0, 0.0, 0.0]},
            "bodies": bodies, "ground": {"markers": ground}, "forces": forces}


def test_chain_colours_do_not_grow_with_its_length(tmp_path: Path) -> None:
    """Every block's bushing to the ground touches the ground, which has no residual rows: left
    out of the colouring, a chain needs as many colours as three neighbours have columns (18),
    however long it is; and the coloured finite-difference Jacobian is the column-by-column one."""
    counts = []
    for n in (6, 30):
        system = scenario_from_dict(_chain(n, tmp_path), tmp_path, "chain").system
        counts.append(len(column_colours(system)))
    assert counts == [18, 18]
    system = scenario_from_dict(_chain(6, tmp_path), tmp_path, "chain").system
    q, v = system.initial_state()
    q = system.retract(q, 1e-3 * np.sin(np.arange(system.n_v)))

    def residual(qq, vv):
        return -system.forces(0.0, qq, vv)

    jac = TangentJacobian(system)
    K, _ = jac(residual, q, v, central=True, velocity=False)
    jac.colours = [np.array([j]) for j in range(system.n_v)]
    K1, _ = jac(residual, q, v, central=True, velocity=False)
    assert np.abs(K - K1).max() <= 1e-6 * np.abs(K1).max()
    Ks, _ = TangentJacobian(system)(residual, q, v, central=True, velocity=False, sparse=True)
    assert sp.issparse(Ks) and np.abs(Ks.toarray() - K).max() == 0.0


def test_long_chain_goes_sparse_by_itself_and_conserves_energy(tmp_path: Path) -> None:
    """250 blocks (1500 velocities, SPARSE_FROM): "auto" integrates sparse. Undamped bushings and
    rho_inf = 1: the energy stays within 1e-6 of the initial kinetic energy (measured 1e-9), and the
    run is the dense one (positions within 1e-12 m)."""
    n = SPARSE_FROM // 6
    sc = scenario_from_dict(_chain(n, tmp_path), tmp_path, "chain")
    assert sc.system.n_v >= SPARSE_FROM and sparse_wanted(sc.system.n_v)
    assert GeneralizedAlpha(sc.system, sc.settings).sparse
    rep = simulate(sc, None)
    assert rep.summary["conservative"] and rep.summary["energy_drift_rel"] <= 1e-6
    dense = simulate(_with_matrices(sc, "dense"), None)
    assert np.abs(rep.results.q - dense.results.q).max() <= 1e-12
    assert np.abs(rep.results.q[-1] - rep.results.q[0]).max() > 1e-5  # it moved


def test_rigid_sparse_mass_is_the_dense_one(tmp_path: Path) -> None:
    system = scenario_from_dict(_chain(4, tmp_path), tmp_path, "chain").system
    q, _ = system.initial_state()
    Ms = system.mass(q, sparse=True)
    assert sp.issparse(Ms) and Ms.nnz == 4 * 6  # m three times, J's principal moments: nothing else
    assert np.array_equal(Ms.toarray(), system.mass(q))


def test_sparse_initial_accelerations_are_the_dense_ones() -> None:
    sc = load_scenario("double_pendulum")
    a, b = (consistent_state(sc.system, 0.0, sc.q0, sc.v0, matrices=m) for m in ("dense", "sparse"))
    assert np.abs(a.vdot - b.vdot).max() <= 1e-12 * np.abs(a.vdot).max()
    assert np.abs(a.lam - b.lam).max() <= 1e-12 * np.abs(a.lam).max()


def test_matrices_choice_is_checked(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="matrices.*auto, dense, sparse"):
        scenario_from_dict(_chain(2, tmp_path, matrices="banded"), tmp_path, "chain")
    with pytest.raises(SolverError, match="valid: auto, dense, sparse"):
        sparse_wanted(10, "banded")
    assert not sparse_wanted(SPARSE_FROM - 1) and sparse_wanted(SPARSE_FROM) and sparse_wanted(1, "sparse")
    assert not sparse_wanted(10**6, "dense")


def test_general_solver_dense_and_sparse_agree_and_name_a_singular_matrix() -> None:
    rng = np.random.default_rng(3)
    A = np.eye(40) * 4.0 + sp.random(40, 40, density=0.1, random_state=4).toarray()
    b = rng.standard_normal(40)
    x1, x2 = general_solver(A)(b), general_solver(sp.csr_matrix(A))(b)
    assert np.abs(A @ x1 - b).max() <= 1e-12 and np.abs(x1 - x2).max() <= 1e-12
    S = np.zeros((3, 3))
    S[0, 0] = 1.0
    for M in (S, sp.csr_matrix(S)):
        with pytest.raises(SolverError, match="the test matrix"):
            general_solver(M, "the test matrix")


def _far_pair(x0: float) -> dict:
    """Two 10 kg blocks at x0 [m] joined by a stiff bushing (1e10 N/m, a cell joint's), the first
    on a soft bushing to the ground, the second pushed along y at 1 mm/s."""
    stiff = [1e10] * 6
    soft = [1e5, 1e5, 1e5, 1e3, 1e3, 1e3]
    blocks = {f"b{i}": {"type": "rigid", "mass_kg": 10.0, "inertia_kg_m2": [0.1, 0.1, 0.1],
                        "position_m": [x0 + i, 0.0, 0.0], "velocity_m_s": [0.0, 1e-3 * i, 0.0],
                        "markers": {"end": [0.5 - i, 0.0, 0.0]}} for i in range(2)}
    return {"scenario": {"name": "far", "t_end_s": 0.002}, "solver": {"step_s": 1e-4, "rho_inf": 0.8},
            "gravity": {"vector_m_s2": [0.0, 0.0, 0.0]}, "bodies": blocks,
            "ground": {"markers": {"g": {"position_m": [x0, 0.0, 0.0]}}},
            "forces": {"bed": {"type": "bushing", "a": "ground.g", "b": "b0.end", "stiffness": soft},
                       "joint": {"type": "bushing", "a": "b0.end", "b": "b1.end", "stiffness": stiff}}}


def test_stiff_joint_far_from_the_origin_does_not_stall_newton(tmp_path: Path) -> None:
    """A 1e10 N/m joint 600 m out differences two positions of 600 m: its force carries a round-off
    of eps k |x| = 1.3e-3 N (ForceSet.roundoff), above the relative Newton tolerance of this gentle
    motion (1e-8 of some 200 N). Newton's tolerance is floored at 16 such round-offs: the 20 steps
    take 20 iterations and one Jacobian. Without the floor (measured here, ROUNDOFF_FACTOR = 0)
    they took 1076 iterations, 83 Jacobians and 49 rejected steps. The pair moves as the same pair
    at the origin does (relative to its start) within 1e-9 m."""
    far = scenario_from_dict(_far_pair(600.0), tmp_path, "far")
    ms = far.system.marker_states(far.q0, far.v0)
    joint = next(fs for fs in far.system.force_sets if fs.kind == "bushing" and fs.K.max() > 1e9)
    assert joint.roundoff(ms) == pytest.approx(np.finfo(float).eps * 1e10 * 600.5, rel=1e-12)
    rep = simulate(far, None)
    assert rep.stats.rejected_steps == 0 and rep.stats.jacobian_evaluations == 1
    near = simulate(scenario_from_dict(_far_pair(0.0), tmp_path, "near"), None)
    pos = [0, 1, 2, 7, 8, 9]  # both blocks' positions (q = [R, e] per rigid body)
    dq_far, dq_near = (r.results.q[:, pos] - r.results.q[0, pos] for r in (rep, near))
    assert np.abs(dq_near).max() > 1e-6 and np.abs(dq_far - dq_near).max() <= 1e-9


def test_analytic_tangent_refused_where_it_cannot_hold() -> None:
    """An analytic tangent stands for -dQ/dq: with joints (constraint forces) or a mass matrix
    that changes with q it would leave terms out, so the integrator refuses it."""
    for name in ("double_pendulum", "spinning_flexbody"):
        sc = load_scenario(name)
        with pytest.raises(SolverError, match="constant mass matrix and no joints"):
            GeneralizedAlpha(sc.system, sc.settings, tangent=lambda t, q, v, ms: (None, None))
