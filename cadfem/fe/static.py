"""Linear static solve K u = f with fixed and prescribed dofs, reactions, surface loads.

With constrained dofs c (values u_c) and free dofs f, the solve is
``K_ff u_f = f_f - K_fc u_c``; the reactions are ``r = K u - f`` (non-zero only at the
constrained dofs, up to round-off).

Singular systems: a free or partly supported body has rigid-body motions that K does not
resist. Some factorizations stop at an exactly zero pivot, others finish with pivots of
round-off size. After factorizing, one extra solve with a fixed random right-hand side b gives
the condition estimate ``||K||_inf ||x||_inf / ||b||_inf`` (a lower bound of cond_inf(K));
above ``COND_LIMIT`` the system is reported as singular. Measured on hex8 / hex20 box meshes
(CHOLMOD, PARDISO, SuperLU): free or half-supported bodies 9e14-4e17 (lowest at 56k dofs,
CHOLMOD; 3e15-4e15 at 150k dofs, PARDISO), supported ones 2e3-2e10, an absurd 1 mm plate
with 100 mm hex20 elements 3e12.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from cadfem.errors import InputError, SolverError
from cadfem.fe.constraints import face_patch, free_dofs_of
from cadfem.linsolve import factorize
from cadfem.mesh.model import HexMesh

#: condition estimate above which a system counts as singular (fewer than ~3 digits left)
COND_LIMIT = 1e13


def _singular(detail: str) -> SolverError:
    return SolverError(
        "the stiffness matrix of the free dofs is singular: the structure is likely "
        "under-constrained (a free body or a mechanism without enough supports; "
        f"fix more dofs or add springs to ground). {detail}"
    )


def _constraint_values(
    n_dof: int, fixed_dofs: Iterable[int] | np.ndarray | None, prescribed: Mapping[int, float] | None
) -> tuple[np.ndarray, np.ndarray]:
    fixed = np.unique(np.asarray([] if fixed_dofs is None else fixed_dofs, dtype=np.int64))
    pres = {} if prescribed is None else dict(prescribed)
    pdofs = np.asarray(list(pres.keys()), dtype=np.int64)
    pvals = np.asarray(list(pres.values()), dtype=np.float64)
    if pvals.size and not np.all(np.isfinite(pvals)):
        raise InputError("prescribed displacements must be finite")
    both = np.intersect1d(fixed, pdofs)
    if both.size:
        raise InputError(f"dof {int(both[0])} is both fixed and prescribed ({both.size} such dofs)")
    dofs = np.concatenate([fixed, pdofs])
    vals = np.concatenate([np.zeros(fixed.size), pvals])
    if dofs.size and (dofs.min() < 0 or dofs.max() >= n_dof):
        bad = int(dofs.min() if dofs.min() < 0 else dofs.max())
        raise InputError(f"constrained dof {bad} is outside 0..{n_dof - 1}")
    return dofs, vals


def solve_static(
    K: sp.spmatrix,
    f: np.ndarray,
    *,
    fixed_dofs: Iterable[int] | np.ndarray | None = None,
    prescribed: Mapping[int, float] | None = None,
    backend: str = "auto",
) -> np.ndarray:
    """Solve K u = f for the displacements.

    K : (n_dof, n_dof) symmetric stiffness [N/m] (springs to ground already added)
    f : (n_dof,) or (n_dof, k) nodal forces [N] (k load cases)
    fixed_dofs : dofs held at zero displacement
    prescribed : {dof: displacement [m]} for non-zero prescribed displacements (applied to
        every load case); a dof may not be both fixed and prescribed
    backend : factorization backend of cadfem.linsolve (``"auto"``, ``"cholmod"``,
        ``"pardiso"``, ``"superlu"``)

    Returns u with the shape of f [m]; u equals the prescribed values at constrained dofs.
    Raises SolverError if the free-dof system is singular (under-constrained structure).
    """
    if not sp.issparse(K) or K.ndim != 2 or K.shape[0] != K.shape[1]:
        raise InputError(f"K must be a square scipy.sparse matrix, got {type(K).__name__} {getattr(K, 'shape', None)}")
    n_dof = K.shape[0]
    f = np.asarray(f, dtype=np.float64)
    if f.ndim not in (1, 2) or f.shape[0] != n_dof:
        raise InputError(f"f must have shape ({n_dof},) or ({n_dof}, k), got {f.shape}")
    if not np.all(np.isfinite(f)):
        raise InputError("load vector f contains non-finite values")
    dofs, vals = _constraint_values(n_dof, fixed_dofs, prescribed)
    free, cons = free_dofs_of(n_dof, dofs)
    u = np.zeros(f.shape)
    u_c = np.zeros(n_dof)
    u_c[dofs] = vals
    if free.size == 0:
        return u + (u_c if f.ndim == 1 else u_c[:, None])
    Kc = sp.csr_matrix(K)
    K_ff = Kc[free][:, free]
    rhs = f[free]
    if vals.size and np.any(vals != 0.0):
        K_fc = Kc[free][:, cons]
        corr = K_fc @ u_c[cons]
        rhs = rhs - (corr if f.ndim == 1 else corr[:, None])
    try:
        solve = factorize(sp.csr_matrix(K_ff), symmetric=True, backend=backend).solve
        b = np.random.default_rng(20240101).standard_normal(free.size)
        x = solve(b)
    except SolverError as exc:
        raise _singular(f"Factorization: {exc}") from exc
    knorm = float(abs(K_ff).sum(axis=1).max())
    cond = knorm * float(np.abs(x).max()) / float(np.abs(b).max())
    if not np.isfinite(cond) or cond > COND_LIMIT:
        raise _singular(f"Condition estimate {cond:.2e} > {COND_LIMIT:.0e}.")
    try:
        u_f = solve(rhs)
    except SolverError as exc:
        raise _singular(f"Solve: {exc}") from exc
    u[free] = u_f
    if f.ndim == 1:
        u[cons] = u_c[cons]
    else:
        u[cons] = u_c[cons][:, None]
    return u


def reaction_forces(K: sp.spmatrix, u: np.ndarray, f: np.ndarray | None = None) -> np.ndarray:
    """Support reactions r = K u - f [N].

    K : (n_dof, n_dof) stiffness [N/m] (as passed to solve_static)
    u : (n_dof,) or (n_dof, k) displacements [m] from solve_static
    f : applied nodal forces with the shape of u [N] (None: no applied forces)

    Returns r with the shape of u: the forces the supports apply to the structure at the
    constrained dofs; zero (to round-off) at the free dofs.
    """
    u = np.asarray(u, dtype=np.float64)
    if u.shape[0] != K.shape[0]:
        raise InputError(f"u has {u.shape[0]} rows, K has {K.shape[0]}")
    r = np.asarray(K @ u)
    if f is not None:
        f = np.asarray(f, dtype=np.float64)
        if f.shape != u.shape:
            raise InputError(f"f has shape {f.shape}, u has {u.shape}")
        r = r - f
    return r


def surface_forces(
    mesh: HexMesh,
    node_set: str | Sequence[int] | np.ndarray,
    traction: Sequence[float] | np.ndarray | Callable[[np.ndarray], np.ndarray],
) -> np.ndarray:
    """Consistent nodal forces of a surface traction on a patch of boundary faces.

    mesh : HexMesh; node_set : node-set name or (k,) nodes (every boundary face whose nodes all
        lie in the set is loaded)
    traction : (3,) constant traction vector [Pa], or a function mapping (..., 3) points [m]
        to (..., 3) tractions [Pa]

    Returns (n_dof,) forces f_a = int N_a t dA [N] (they sum to the resultant int t dA).
    """
    patch = face_patch(mesh, node_set)
    if callable(traction):
        t = np.asarray(traction(patch.points), dtype=np.float64)
        if t.shape != patch.points.shape:
            raise InputError(f"traction function must return shape {patch.points.shape}, got {t.shape}")
    else:
        tv = np.asarray(traction, dtype=np.float64).ravel()
        if tv.shape != (3,):
            raise InputError(f"traction must be a (3,) vector [Pa] or a function, got shape {tv.shape}")
        t = np.broadcast_to(tv, patch.points.shape)
    if not np.all(np.isfinite(t)):
        raise InputError("traction contains non-finite values")
    fa = np.einsum("kqa,kq,kqc->kac", patch.N, patch.dA, t)  # (k, nf, 3)
    out = np.zeros((mesh.n_nodes, 3))
    for c in range(3):
        out[:, c] = np.bincount(patch.nodes.ravel(), weights=fa[..., c].ravel(), minlength=mesh.n_nodes)
    return out.ravel()
