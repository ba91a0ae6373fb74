"""Modal solver, rigid-body modes and mode kinds against beam and rod theory.

Reference theories (all solved here, nothing tabulated):
- bending: free-free Timoshenko beam (shear with Cowper's coefficient for a rectangle,
  kappa = 10 (1 + nu) / (12 + 11 nu), and rotary inertia); the frequency equation is the
  2 x 2 boundary determinant of the beam's transfer matrix expm(A), solved with brentq;
- torsion: St Venant, f_n = n / (2 L) sqrt(G J / (rho I_p)), J of a rectangle by its series;
- axial: Love's rod (lateral inertia), f_n = n c / (2 L) / sqrt(1 + (nu k r_p)^2), k = n pi / L.

The 3D hex20 solution converges to 3D elasticity, not to beam theory, so each refinement
level is compared with the Richardson extrapolation of the two finest levels (order 4, the
O(h^(2p)) eigenvalue rate of quadratic elements); the observed rate over the coarser levels
is fitted with numpy.polyfit, and the extrapolated value is compared with theory.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.linalg import expm
from scipy.optimize import brentq

from cadfem.errors import InputError
from cadfem.fe.assembly import assemble
from cadfem.fe.material import IsotropicMaterial
from cadfem.fe.modal import default_shift, solve_modes
from cadfem.fe.modes import MODE_KINDS, SHARE_KINDS, classify_modes, lumped_masses
from cadfem.fe.rigid import rigid_body_modes, rigid_fraction
from cadfem.linsolve import available_backends
from cadfem.mesh.model import HexMesh
from cadfem.mesh.structured import box_mesh

E, NU, RHO = 210e9, 0.3, 7850.0
G = E / (2.0 * (1.0 + NU))
STEEL = IsotropicMaterial(E=E, nu=NU, rho=RHO)
# slender bar, L / h = 16.7: x long, y width b, z height h (vertical)
L, B, H = 1.0, 0.04, 0.06
LEVELS = (1, 2, 3, 4, 5)  # divisions (8k, k, k)
N_MODES = 18


# ---------------------------------------------------------------- theory
def _timoshenko_det(b2: float, r2: float, s2: float) -> float:
    """Free-free boundary determinant; state (w/L, psi, M L/EI, Q L^2/EI) along s = x/L."""
    A = np.array(
        [[0.0, 1.0, 0.0, s2], [0.0, 0.0, 1.0, 0.0], [0.0, -b2 * r2, 0.0, -1.0], [-b2, 0.0, 0.0, 0.0]]
    )
    T = expm(A)
    # start (w0, psi0, 0, 0); at s = 1 moment (row 2) and shear (row 3) vanish
    return T[2, 0] * T[3, 1] - T[2, 1] * T[3, 0]


def timoshenko_free_free_hz(n: int, length: float, area: float, inertia: float, kappa: float) -> np.ndarray:
    """First n free-free Timoshenko bending frequencies [Hz]."""
    r2 = inertia / (area * length**2)  # rotary inertia
    s2 = E * inertia / (kappa * G * area * length**2)  # shear flexibility
    # sqrt(b) = beta L of the Euler-Bernoulli beam bounds the Timoshenko roots from above
    grid = np.linspace(2.0, 4.8 + 3.2 * n, 400 * n)  # candidates for beta L
    d = np.array([_timoshenko_det(x**4, r2, s2) for x in grid])
    idx = np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0][:n]
    bl = np.array([brentq(lambda x: _timoshenko_det(x**4, r2, s2), grid[i], grid[i + 1], xtol=1e-14) for i in idx])
    assert bl.size == n
    return bl**2 / length**2 * np.sqrt(E * inertia / (RHO * area)) / (2.0 * np.pi)


def euler_bernoulli_free_free_hz(length: float, area: float, inertia: float) -> float:
    return 4.730040744862704**2 / length**2 * np.sqrt(E * inertia / (RHO * area)) / (2.0 * np.pi)


def st_venant_torsion_constant(a: float, b: float) -> float:
    """J of an a x b rectangle (a >= b) [m^4], series to convergence."""
    a, b = max(a, b), min(a, b)
    k = np.arange(1, 400, 2)
    return a * b**3 / 3.0 * (1.0 - 192.0 * b / (np.pi**5 * a) * np.sum(np.tanh(k * np.pi * a / (2 * b)) / k**5))


def torsion_hz(n: int, length: float, b: float, h: float) -> np.ndarray:
    J = st_venant_torsion_constant(b, h)
    Ip = (b * h**3 + h * b**3) / 12.0
    return np.arange(1, n + 1) / (2 * length) * np.sqrt(G * J / (RHO * Ip))


def love_axial_hz(n: int, length: float, b: float, h: float) -> np.ndarray:
    k = np.arange(1, n + 1) * np.pi / length
    rp2 = (b**2 + h**2) / 12.0  # polar radius of gyration squared
    return k * np.sqrt(E / RHO) / (2.0 * np.pi) / np.sqrt(1.0 + NU**2 * k**2 * rp2)


KAPPA = 10.0 * (1.0 + NU) / (12.0 + 11.0 * NU)


def bar_theory(n: int) -> dict[str, np.ndarray]:
    """First n frequencies of each kind for the bar L x B x H [Hz]."""
    return {
        "vertical_bending": timoshenko_free_free_hz(n, L, B * H, B * H**3 / 12, KAPPA),
        "lateral_bending": timoshenko_free_free_hz(n, L, B * H, H * B**3 / 12, KAPPA),
        "torsion": torsion_hz(n, L, B, H),
        "axial": love_axial_hz(n, L, B, H),
    }


def test_timoshenko_helper_limits() -> None:
    """The Timoshenko solver tends to Euler-Bernoulli for a very slender beam (1e-5)."""
    A, I = B * H, B * H**3 / 12
    ratio = timoshenko_free_free_hz(1, 100 * L, A, I, KAPPA)[0] / euler_bernoulli_free_free_hz(100 * L, A, I)
    assert abs(ratio - 1.0) < 1e-5
    # and it is below Euler-Bernoulli by ~1.3 % for the test bar (shear + rotary inertia)
    ratio = timoshenko_free_free_hz(1, L, A, I, KAPPA)[0] / euler_bernoulli_free_free_hz(L, A, I)
    assert 0.98 < ratio < 0.995


# ---------------------------------------------------------------- FE runs
@pytest.fixture(scope="module")
def bar_levels() -> dict[int, tuple[HexMesh, object, object, list]]:
    out = {}
    for k in LEVELS:
        mesh = box_mesh((L, B, H), (8 * k, k, k), order=2)
        model = assemble(mesh, STEEL)
        res = solve_modes(model.K, model.M, N_MODES)
        out[k] = (mesh, model, res, classify_modes(mesh, model.M, res.phi))
    return out


def _first_of_kind(res, infos) -> dict[str, float]:
    first: dict[str, float] = {}
    for f, info in zip(res.frequencies_hz, infos):
        first.setdefault(info.kind, float(f))
    return first


@pytest.fixture(scope="module")
def box_free() -> tuple[HexMesh, object, object]:
    mesh = box_mesh((0.8, 0.2, 0.1), (4, 2, 1), order=2)
    model = assemble(mesh, STEEL)
    return mesh, model, solve_modes(model.K, model.M, 12)


def test_free_free_box_six_rigid_modes(box_free) -> None:
    mesh, model, res = box_free
    f = res.frequencies_hz
    assert np.all(np.diff(res.omega2) >= 0.0)  # sorted
    # exactly six near-zero modes: the round-off floor is sqrt(eps * lambda_ref) / 2 pi ~ 1e-4 Hz
    assert np.sum(f < 1e-3) == 6
    assert f[5] < 1e-6 * f[6]
    assert np.all(np.isfinite(f)) and np.all(f >= 0.0)
    infos = classify_modes(mesh, model.M, res.phi)
    assert [i.kind for i in infos[:6]] == ["rigid"] * 6
    assert all(i.kind != "rigid" for i in infos[6:])
    # mass normalization and residuals
    G_ = res.phi.T @ (model.M @ res.phi)
    assert np.abs(G_ - np.eye(12)).max() < 1e-10
    assert res.residuals.max() < 1e-8
    assert res.phi.shape == (model.n_dof, 12)


def test_default_shift_is_negative_and_scaled(box_free) -> None:
    _, model, res = box_free
    lam_ref = model.K.diagonal().mean() / model.M.diagonal().mean()
    assert res.shift == pytest.approx(-1e-6 * lam_ref, rel=1e-12)
    # scale invariance: K in kN/m and M in t give the same shift in rad^2/s^2
    assert default_shift(model.K * 1e-3, model.M * 1e-3) == pytest.approx(res.shift, rel=1e-12)


def test_bar_kinds_match_theory(bar_levels) -> None:
    """On the finest mesh every mode takes the kind theory predicts, in theory's order."""
    _, _, res, infos = bar_levels[LEVELS[-1]]
    th = bar_theory(6)
    fmax = res.frequencies_hz[-1]
    expected = sorted((f, kind) for kind, fs in th.items() for f in fs if f < 0.999 * fmax)
    kinds = [i.kind for i in infos]
    assert kinds[:6] == ["rigid"] * 6
    assert kinds[6 : 6 + len(expected)] == [k for _, k in expected]
    for i in infos[6:]:
        assert max(i.shares[k] for k in SHARE_KINDS[:4]) > 0.95
        assert sum(i.shares.values()) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize(
    "kind, tol",
    [
        # Timoshenko / St Venant neglect O((k h)^4) cross-section effects, ~1e-4 at k h ~ 0.3
        ("vertical_bending", 5e-4),
        ("lateral_bending", 5e-4),
        ("torsion", 5e-4),
        # Love's rod theory neglects O((nu k r_p)^4) ~ 1e-7
        ("axial", 2e-5),
    ],
)
def test_bar_convergence_and_theory(kind: str, tol: float, bar_levels) -> None:
    h = np.array([1.0 / k for k in LEVELS])
    f = np.array([_first_of_kind(bar_levels[k][2], bar_levels[k][3])[kind] for k in LEVELS])
    # conforming elements with consistent mass: upper bounds, decreasing under refinement
    assert np.all(np.diff(f) < 0.0)
    r = h[-2] / h[-1]
    f_star = f[-1] + (f[-1] - f[-2]) / (r**4 - 1.0)  # Richardson, order 4
    err = f[:-2] - f_star
    assert np.all(err > 0.0)
    # torsion: one element across the section at k = 1 is pre-asymptotic; fit from k = 2
    sl = slice(1, None) if kind == "torsion" else slice(None)
    rate = np.polyfit(np.log(h[:-2][sl]), np.log(err[sl]), 1)[0]
    assert 3.5 < rate < 4.5, f"{kind}: observed rate {rate:.2f}, expected 4"
    theory = bar_theory(1)[kind][0]
    assert abs(f_star / theory - 1.0) < tol, f"{kind}: FE {f_star:.4f} Hz vs theory {theory:.4f} Hz"


def test_bending_needs_timoshenko(bar_levels) -> None:
    """Euler-Bernoulli is off by > 1 %, far outside the bending tolerance above."""
    f = _first_of_kind(bar_levels[LEVELS[-1]][2], bar_levels[LEVELS[-1]][3])["vertical_bending"]
    assert f / euler_bernoulli_free_free_hz(L, B * H, B * H**3 / 12) < 0.99


def test_square_section_repeated_modes_orthonormal() -> None:
    mesh = box_mesh((0.6, 0.05, 0.05), (8, 2, 2), order=2)
    model = assemble(mesh, STEEL)
    res = solve_modes(model.K, model.M, 14)
    w2 = res.omega2
    el = w2[6:]
    # bending pairs (y and z) coincide by symmetry: find them by the gap to the neighbour
    pairs = [i for i in range(len(el) - 1) if abs(el[i + 1] - el[i]) < 1e-8 * el[i]]
    assert len(pairs) >= 3
    Gm = res.phi.T @ (model.M @ res.phi)
    assert np.abs(Gm - np.eye(14)).max() < 1e-10
    Gk = res.phi.T @ (model.K @ res.phi)
    off = Gk - np.diag(np.diag(Gk))
    assert np.abs(off).max() < 1e-10 * w2.max()
    infos = classify_modes(mesh, model.M, res.phi)
    for i in pairs:
        for j in (6 + i, 7 + i):  # any rotation of the pair is a bending mode
            s = infos[j].shares
            assert s["vertical_bending"] + s["lateral_bending"] > 0.99


@pytest.mark.parametrize("backend", available_backends())
def test_backends_agree_on_modes(backend: str, box_free) -> None:
    _, model, ref = box_free  # "auto" backend
    res = solve_modes(model.K, model.M, 12, backend=backend)
    assert res.backend == backend
    np.testing.assert_allclose(res.omega2[6:], ref.omega2[6:], rtol=1e-10)
    assert np.all(res.frequencies_hz[:6] < 1e-3)
    assert res.residuals.max() < 1e-8


def test_fixed_dofs_cantilever(bar_levels) -> None:
    """Clamping the x = 0 face: full-length phi, zero there, and the first bending mode
    of a Timoshenko cantilever within 1 % (the 3D clamp also stops the Poisson contraction
    and warping of the end face, which stiffens it slightly)."""
    mesh, model, _, _ = bar_levels[3]
    fixed = np.concatenate([3 * mesh.node_sets["x0"] + c for c in range(3)])
    res = solve_modes(model.K, model.M, 3, fixed_dofs=fixed)
    assert res.phi.shape == (model.n_dof, 3)
    assert np.all(res.phi[fixed] == 0.0)
    assert np.abs(res.phi.T @ model.M @ res.phi - np.eye(3)).max() < 1e-10
    # Timoshenko cantilever: clamped (w = psi = 0) at s = 0, free (M = Q = 0) at s = 1
    A, I = B * H, H * B**3 / 12  # lateral bending comes first (B < H)
    r2, s2 = I / (A * L**2), E * I / (KAPPA * G * A * L**2)

    def det(x: float) -> float:
        b2 = x**4
        T = expm(np.array([[0, 1, 0, s2], [0, 0, 1, 0], [0, -b2 * r2, 0, -1], [-b2, 0, 0, 0.0]]))
        return T[2, 2] * T[3, 3] - T[2, 3] * T[3, 2]

    bl = brentq(det, 1.5, 2.0)
    f_theory = bl**2 / L**2 * np.sqrt(E * I / (RHO * A)) / (2 * np.pi)
    assert abs(res.frequencies_hz[0] / f_theory - 1.0) < 0.01


def test_rigid_body_modes_identities(box_free) -> None:
    mesh, model, _ = box_free
    R = rigid_body_modes(mesh.nodes)
    assert R.shape == (model.n_dof, 6)
    # K R = 0 up to round-off
    assert np.abs(model.K @ R).max() < 1e-12 * abs(model.K).max() * np.abs(R).max() * 100
    # R^T M R: total mass on translations, inertia about the centroid on rotations
    m = RHO * 0.8 * 0.2 * 0.1
    inertia = m / 12.0 * np.array([0.2**2 + 0.1**2, 0.8**2 + 0.1**2, 0.8**2 + 0.2**2])
    RMR = R.T @ (model.M @ R)
    np.testing.assert_allclose(np.diag(RMR), np.concatenate([[m] * 3, inertia]), rtol=1e-12)
    assert np.abs(RMR - np.diag(np.diag(RMR))).max() < 1e-12 * m
    # a rotation about another origin is a rotation about the centroid plus a translation
    R2 = rigid_body_modes(mesh.nodes, origin=(0.0, 0.0, 0.0))
    assert np.allclose(rigid_fraction(R2, model.M, R), 1.0, atol=1e-12)


def test_rigid_fraction_of_mixture(box_free) -> None:
    mesh, model, res = box_free
    R = rigid_body_modes(mesh.nodes)
    rigid, elastic = res.phi[:, 0], res.phi[:, 7]  # M-orthonormal pair
    a, b = 0.6, 0.8
    frac = rigid_fraction(np.column_stack([rigid, elastic, a * rigid + b * elastic]), model.M, R)
    np.testing.assert_allclose(frac, [1.0, 0.0, a**2], atol=1e-10)


def test_classification_options(bar_levels) -> None:
    """Equal-width bins and a bar along y give the same kinds as node planes along x."""
    mesh, model, res, infos = bar_levels[3]
    kinds = [i.kind for i in infos]
    assert [i.kind for i in classify_modes(mesh, model.M, res.phi, n_slices=24)] == kinds
    # the same bar with its axis along y: (x, y, z) -> (y', -x', z) keeps z vertical
    rot = HexMesh(mesh.nodes[:, [1, 0, 2]] * [-1.0, 1.0, 1.0], mesh.elements)
    P = np.zeros((3, 3))
    P[0, 1], P[1, 0], P[2, 2] = -1.0, 1.0, 1.0  # new u = P old u
    u = res.phi.reshape(mesh.n_nodes, 3, -1)
    phi_rot = np.einsum("ij,njm->nim", P, u).reshape(res.phi.shape)
    dof_perm = sp.identity(model.n_dof, format="csr")  # M is isotropic per node: unchanged
    assert [i.kind for i in classify_modes(rot, dof_perm @ model.M @ dof_perm, phi_rot, axis=1)] == kinds
    assert set(kinds) <= set(MODE_KINDS)


def test_lumped_masses_positive_and_total(box_free) -> None:
    mesh, model, _ = box_free
    m = lumped_masses(model.M, mesh.n_nodes)
    assert np.all(m > 0.0)  # row sums of hex20 are negative at corners; HRZ is not
    assert m.sum() == pytest.approx(RHO * 0.8 * 0.2 * 0.1, rel=1e-12)
    assert np.asarray(model.M.sum(axis=1)).ravel().min() < 0.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n_modes": 0}, "positive integer"),
        ({"n_modes": 10**6}, "too large"),
        ({"n_modes": 3, "fixed_dofs": [-1]}, "fixed_dofs"),
        ({"n_modes": 3, "backend": "nope"}, "valid"),
    ],
)
def test_bad_input(kwargs, match, box_free) -> None:
    _, model, _ = box_free
    n = kwargs.pop("n_modes")
    with pytest.raises(InputError, match=match):
        solve_modes(model.K, model.M, n, **kwargs)


def test_bad_matrices(box_free) -> None:
    _, model, _ = box_free
    with pytest.raises(InputError, match="shapes differ"):
        solve_modes(model.K, model.M[:-3, :-3], 3)
    with pytest.raises(InputError, match="scipy.sparse"):
        solve_modes(model.K.toarray(), model.M, 3)
    with pytest.raises(InputError, match="axis"):
        classify_modes(box_free[0], model.M, box_free[2].phi, axis=2)
