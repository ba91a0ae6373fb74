"""Craig-Bampton reduction: exact static condensation, exact rigid-body motions, fixed-interface
modes against cadfem.fe.modal, free-free accuracy against the full model, couplings (rbe2
stiffens, rbe3 does not), damping, and errors for interfaces that cannot hold the body."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from cadfem.errors import InputError, SolverError
from cadfem.fe.assembly import assemble
from cadfem.fe.material import IsotropicMaterial
from cadfem.fe.modal import solve_modes
from cadfem.fe.rigid import rigid_body_modes
from cadfem.mesh.structured import box_mesh
from cadfem.reduce import (
    ModalDamping,
    RayleighDamping,
    build_coupling,
    coupling_matrices,
    craig_bampton,
    free_elastic_modes,
    make_interface,
)
from cadfem.reduce.constrained import BLOCK_TOL

STEEL = IsotropicMaterial(210e9, 0.3, 7850.0)


@pytest.fixture(scope="module")
def bar():
    """A 1 m steel bar 0.1 x 0.12 m, hex20, 14 x 2 x 2 elements."""
    mesh = box_mesh((1.0, 0.1, 0.12), (14, 2, 2), order=2)
    return mesh, assemble(mesh, STEEL)


def _interfaces(mesh, kinds=("rbe2", "rbe3"), nodal=True):
    X = mesh.nodes
    itfs = [make_interface("x0", kinds[0], X, mesh.node_sets["x0"]),
            make_interface("x1", kinds[1], X, mesh.node_sets["x1"])]
    if nodal:
        top = np.intersect1d(mesh.node_sets["z1"], mesh.node_sets["y1"])
        mid = top[np.abs(X[top, 0] - 0.5) < 0.08]
        itfs.append(make_interface("pts", "nodal", X, mid))
    return itfs


def _full_static(K, coupling, f_boundary, held):
    """Full-model static solution on the coupled model x = [x_I; x_E] with rbe3 rows by Lagrange
    multipliers (a direct sparse KKT solve, independent of the CB code), boundary DOFs ``held`` fixed."""
    T, C, nI = coupling.T, coupling.C, coupling.n_interior
    Kx = (T.T @ K @ T).tocsr()
    n_x = Kx.shape[0]
    nb = coupling.n_boundary
    # boundary position -> (x-column or C-row)
    col = {int(b): nI + i for i, b in enumerate(coupling.eliminated)}
    row = {int(b): i for i, b in enumerate(coupling.constrained)}
    f = np.zeros(n_x)
    extra_rows, extra_rhs = [], []
    Cx = sp.hstack([C, sp.csr_matrix((C.shape[0], n_x - nI))]).tocsr()
    for b in range(nb):
        if b in col:
            if b in held:
                r = sp.csr_matrix(([1.0], ([0], [col[b]])), shape=(1, n_x))
                extra_rows.append(r)
                extra_rhs.append(0.0)
            else:
                f[col[b]] += f_boundary[b]
        else:
            extra_rows.append(Cx[row[b]])
            extra_rhs.append(0.0 if b in held else np.nan)  # free rbe3 DOFs: multiplier = the load
    # rbe3 DOFs that are loaded, not held: the load enters as the multiplier (C^T f_b), no constraint
    keep = [i for i, v in enumerate(extra_rhs) if not np.isnan(v)]
    for b in range(nb):
        if b in row and b not in held:
            f[:nI] += f_boundary[b] * np.asarray(C[row[b]].toarray()).ravel()
    A = sp.vstack([extra_rows[i] for i in keep]).tocsr()
    KKT = sp.bmat([[Kx, A.T], [A, None]]).tocsc()
    sol = spla.spsolve(KKT, np.concatenate([f, np.zeros(A.shape[0])]))
    x = sol[:n_x]
    u = T @ x
    return coupling.boundary_values(u), u


@pytest.mark.parametrize("kinds", [("rbe2", "rbe3"), ("rbe3", "rbe3"), ("rbe2", "rbe2")])
def test_static_condensation_is_exact(bar, kinds) -> None:
    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh, kinds))
    cb = craig_bampton(fe.K, fe.M, c, n_modes=6)
    nb = c.n_boundary
    held = set(range(6))  # interface x0 clamped
    rng = np.random.default_rng(1)
    f = rng.standard_normal(nb) * 1e4
    f[:6] = 0.0
    ub_full, _ = _full_static(fe.K, c, f, held)
    free = np.arange(6, nb)
    Kr = cb.K[np.ix_(free, free)]  # the modal rows decouple exactly (K_r is block diagonal)
    ub_red = np.linalg.solve(Kr, f[free])
    assert np.linalg.norm(ub_red - ub_full[free]) <= 1e-8 * np.linalg.norm(ub_full[free])
    modal = cb.K[:nb, nb:]
    assert np.abs(modal).max() <= 1e-9 * np.abs(cb.K[:nb, :nb]).max()


def test_rigid_motions_are_exact_and_strain_free(bar) -> None:
    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh))
    cb = craig_bampton(fe.K, fe.M, c, cutoff_hz=6000.0)
    R = rigid_body_modes(mesh.nodes, origin=np.zeros(3))
    assert np.abs(cb.basis @ cb.rigid - R).max() <= 1e-10 * np.abs(R).max()
    assert np.abs(cb.K @ cb.rigid).max() <= 1e-9 * np.abs(cb.K).max()


def test_fixed_interface_modes_match_fe_modal_with_fixed_dofs(bar) -> None:
    """rbe2 + nodal only: the fixed-interface model is K, M with every coupled DOF fixed."""
    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh, ("rbe2", "rbe2")))
    cb = craig_bampton(fe.K, fe.M, c, n_modes=10, residual_vectors=False)
    fixed = np.concatenate([(3 * i.nodes[:, None] + np.arange(3)).ravel() for i in c.interfaces])
    ref = solve_modes(fe.K, fe.M, 10, fixed_dofs=fixed)
    assert np.allclose(cb.fixed_interface_hz, ref.frequencies_hz, rtol=1e-9)
    assert cb.residuals.max() <= BLOCK_TOL


def test_cutoff_keeps_every_mode_below_it(bar) -> None:
    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh, ("rbe2", "rbe2"), nodal=False))
    fc = 9000.0
    cb = craig_bampton(fe.K, fe.M, c, cutoff_hz=fc, residual_vectors=False)
    fixed = np.concatenate([(3 * i.nodes[:, None] + np.arange(3)).ravel() for i in c.interfaces])
    ref = solve_modes(fe.K, fe.M, cb.n_modes + 3, fixed_dofs=fixed).frequencies_hz
    assert cb.n_modes == int(np.sum(ref <= fc))
    assert np.allclose(cb.fixed_interface_hz, ref[: cb.n_modes], rtol=1e-9)


@pytest.mark.parametrize("kinds", [("rbe3", "rbe3"), ("rbe2", "rbe3")])
def test_free_free_frequencies_within_half_percent_below_half_cutoff(bar, kinds) -> None:
    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh, kinds))
    fc = 8000.0
    cb = craig_bampton(fe.K, fe.M, c, cutoff_hz=fc)
    w2, _ = free_elastic_modes(cb.M, cb.K, cb.rigid)
    red = np.sqrt(w2) / (2 * np.pi)
    full = solve_modes(fe.K, fe.M, 30).frequencies_hz[6:]
    below = full <= fc / 2
    assert below.sum() >= 6
    err = (red[: below.sum()] - full[below]) / full[below]
    assert np.all(err >= -1e-9)  # Rayleigh-Ritz: never below the full model
    assert np.all(err <= 5e-3)


def test_residual_vectors_improve_on_plain_craig_bampton(bar) -> None:
    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh, ("rbe3", "rbe3"), nodal=False))
    full = solve_modes(fe.K, fe.M, 16).frequencies_hz[6:]

    def worst(rv: bool) -> float:
        cb = craig_bampton(fe.K, fe.M, c, cutoff_hz=6000.0, residual_vectors=rv)
        red = np.sqrt(free_elastic_modes(cb.M, cb.K, cb.rigid)[0]) / (2 * np.pi)
        k = int(np.sum(full <= 3000.0))
        return float(np.max(red[:k] / full[:k] - 1.0))

    plain, enriched = worst(False), worst(True)
    assert plain > 1e-3  # plain CB at half the cutoff: errors of the order of a percent
    assert enriched < 0.1 * plain


def test_rbe3_adds_no_stiffness_and_rbe2_does(bar) -> None:
    """A tip torque through rbe3 gives the same field as the nodal loads A^T F on the free face;
    through rbe2 the face cannot warp, the tip is stiffer in torsion."""
    mesh, fe = bar
    X = mesh.nodes
    clamp = make_interface("x0", "rbe2", X, mesh.node_sets["x0"])
    F = np.array([0.0, 0.0, 0.0, 1e3, 0.0, 0.0])
    tip = {}
    for kind in ("rbe3", "rbe2"):
        c = build_coupling(X, [clamp, make_interface("x1", kind, X, mesh.node_sets["x1"])])
        cb = craig_bampton(fe.K, fe.M, c, n_modes=0, residual_vectors=False)
        u_b = np.linalg.solve(cb.K[6:12, 6:12], F)
        tip[kind] = u_b[3]
    itf = make_interface("x1", "rbe3", X, mesh.node_sets["x1"])
    _, A = coupling_matrices(itf, X)
    f = np.zeros(3 * mesh.n_nodes)
    dofs = (3 * itf.nodes[:, None] + np.arange(3)).ravel()
    f[dofs] = A.T @ F
    fixed = (3 * clamp.nodes[:, None] + np.arange(3)).ravel()
    free = np.setdiff1d(np.arange(3 * mesh.n_nodes), fixed)
    u = np.zeros(3 * mesh.n_nodes)
    u[free] = spla.spsolve(fe.K[free][:, free].tocsc(), f[free])
    ref = (A @ u[dofs])[3]
    assert tip["rbe3"] == pytest.approx(ref, rel=1e-9)
    assert tip["rbe2"] < tip["rbe3"] * (1 - 1e-2)


def test_damping(bar) -> None:
    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh, ("rbe3", "rbe3"), nodal=False))
    ray = craig_bampton(fe.K, fe.M, c, n_modes=4, damping=RayleighDamping(2.0, 1e-5))
    assert np.allclose(ray.D, 2.0 * ray.M + 1e-5 * ray.K, rtol=0, atol=1e-12 * np.abs(ray.D).max())
    mod = craig_bampton(fe.K, fe.M, c, n_modes=4, damping=ModalDamping(0.03))
    w2, X = free_elastic_modes(mod.M, mod.K, mod.rigid)
    assert np.allclose(X.T @ mod.D @ X, np.diag(2 * 0.03 * np.sqrt(w2)), atol=1e-9 * np.sqrt(w2).max())
    assert np.abs(mod.D @ mod.rigid).max() <= 1e-9 * np.abs(mod.D).max()
    with pytest.raises(InputError, match="0 <= zeta < 1"):
        craig_bampton(fe.K, fe.M, c, n_modes=2, damping=ModalDamping(1.5))


def test_interfaces_that_cannot_hold_the_body(bar) -> None:
    mesh, fe = bar
    X = mesh.nodes
    one = make_interface("pt", "nodal", X, mesh.node_sets["x0"][:1])
    with pytest.raises(SolverError, match="do not hold the body"):
        craig_bampton(fe.K, fe.M, build_coupling(X, [one]), n_modes=2)
    a = make_interface("a", "rbe2", X, mesh.node_sets["x0"])
    b = make_interface("b", "rbe3", X, mesh.node_sets["y0"])
    with pytest.raises(InputError, match="interfaces 'a' and 'b' share node"):
        build_coupling(X, [a, b])
    edge = np.intersect1d(mesh.node_sets["x0"], mesh.node_sets["y0"])
    edge = edge[np.abs(X[edge, 2]) < 1e-12]
    with pytest.raises(InputError, match="collinear"):
        build_coupling(X, [make_interface("line", "rbe3", X, np.concatenate([edge, mesh.node_sets["x1"][:0]]))])
    with pytest.raises(InputError, match="exactly one of n_modes"):
        craig_bampton(fe.K, fe.M, build_coupling(X, [a]), n_modes=2, cutoff_hz=100.0)


def test_blocked_solves_and_projection_match_one_block(bar, monkeypatch) -> None:
    """The constraint modes are solved and projected a few columns at a time (bounded temporaries
    for long bodies): with blocks of 4 columns (rbe2, rbe3 and nodal interfaces: sparse loads in the
    eliminated columns, unit values in the constrained ones) a Guyan reduction equals the one-block
    result to round-off; with fixed-interface modes the Krylov modes (converged to BLOCK_TOL)
    differ only far below it."""
    import cadfem.reduce.constrained as con
    import cadfem.reduce.reduction as red

    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh))
    assert c.n_boundary > 8
    one = {m: craig_bampton(fe.K, fe.M, c, n_modes=m, residual_vectors=m > 0) for m in (0, 4)}
    monkeypatch.setattr(con, "SOLVE_BLOCK", 4)
    monkeypatch.setattr(red, "PROJECT_BLOCK", 4)
    nb = c.n_boundary
    for m in (0, 4):
        blocked = craig_bampton(fe.K, fe.M, c, n_modes=m, residual_vectors=m > 0)
        # the static condensation and the constraint modes: round-off
        for a, b in ((one[m].K[:nb, :nb], blocked.K[:nb, :nb]), (one[m].M[:nb, :nb], blocked.M[:nb, :nb]),
                     (one[m].basis[:, :nb], blocked.basis[:, :nb])):
            assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()
        # the modal coordinates are Krylov Ritz pairs converged to BLOCK_TOL (a relative residual
        # bounds the relative eigenvalue error): the start block's round-off moves them within it
        w1, w2 = np.diag(one[m].K)[nb:], np.diag(blocked.K)[nb:]
        assert w1.size == w2.size and (m > 0) == (w1.size > 0)
        assert np.all(np.abs(w1 - w2) <= BLOCK_TOL * w1)


@pytest.mark.parametrize("kinds", [("rbe3", "rbe3"), ("rbe2", "rbe3")])
def test_constraint_solves_without_the_stored_y_are_the_same(bar, kinds, monkeypatch) -> None:
    """Y = K_p^-1 C^T is not stored above Y_KEEP_BYTES (long bodies with many rbe3 rows); the
    solves then apply it by one more factorized solve. Both ways give the same solutions of
    K x + C^T lam = f, C x = e (loaded and load-free blocks), and the same reduction. The
    constraint modes of rbe3 interfaces carry no load: with Y stored they cost no solve beyond Y's."""
    import cadfem.reduce.constrained as con

    mesh, fe = bar
    c = build_coupling(mesh.nodes, _interfaces(mesh, kinds, nodal=False))
    nI = c.n_interior
    K_II, M_II = fe.K[:nI, :nI], fe.M[:nI, :nI]
    if c.n_eliminated:  # the rbe2 end eliminated: K_II of the transformed model
        Kx = (c.T.T @ fe.K @ c.T).tocsr()
        Mx = (c.T.T @ fe.M @ c.T).tocsr()
        K_II, M_II = Kx[:nI, :nI], Mx[:nI, :nI]
    Z = c.free_rigid_motions()
    kept = con.ConstrainedSolver(K_II, M_II, c.C, Z)
    bare = con.ConstrainedSolver(K_II, M_II, c.C, Z, keep_y=False)
    assert kept.Y is not None and bare.Y is None
    rng = np.random.default_rng(3)
    nc = c.C.shape[0]
    f, e = rng.standard_normal((nI, 5)), rng.standard_normal((nc, 5))
    for args in ((f, None), (f, e), (np.zeros((nI, 5)), e), (f[:, 0], e[:, 0])):
        a, b = kept.solve(*args), bare.solve(*args)
        assert np.abs(a - b).max() <= 1e-10 * np.abs(a).max()
        x = a if a.ndim == 2 else a[:, None]
        # the constraint rows hold exactly
        ee = np.zeros((nc, x.shape[1])) if args[1] is None else np.reshape(args[1], (nc, -1))
        assert np.abs(c.C @ x - ee).max() <= 1e-9 * max(1.0, np.abs(ee).max())
    n0 = kept.n_solves
    kept.solve(np.zeros((nI, 7)), rng.standard_normal((nc, 7)))
    assert kept.n_solves == n0  # no load: -Y lam + Z a, no factorized solve
    # the whole reduction, with Y applied by solves everywhere
    ref = craig_bampton(fe.K, fe.M, c, n_modes=4, residual_vectors=True)
    monkeypatch.setattr(con, "Y_KEEP_BYTES", 0)
    red = craig_bampton(fe.K, fe.M, c, n_modes=4, residual_vectors=True)
    nb = c.n_boundary
    for A, B in ((ref.K[:nb, :nb], red.K[:nb, :nb]), (ref.M[:nb, :nb], red.M[:nb, :nb]),
                 (ref.basis[:, :nb], red.basis[:, :nb])):
        assert np.abs(A - B).max() <= 1e-10 * np.abs(A).max()
    w1, w2 = np.diag(ref.K)[nb:], np.diag(red.K)[nb:]
    assert np.all(np.abs(w1 - w2) <= BLOCK_TOL * w1)
