"""Joining flexible bodies at sections: rigid (rbe2) welds bound the one-body answer from the stiff
side, averaging (rbe3) welds from the soft side.

A 0.6 m steel bar clamped at x = 0 and loaded at its tip is one reduced body, or two 0.3 m halves
(the same mesh cut at x = 0.3 m) whose cut sections are welded by a fixed joint between
interfaces. The rbe2 weld keeps both cut sections plane and rigid: a subset of the displacement
fields the one body allows, so by minimum potential energy its compliance f.u is smaller. The rbe3
weld only ties the sections' mean motions: a superset, so its compliance is larger. The halves are
Guyan bodies (static condensation onto their interfaces is exact in statics), the loads act at
interfaces, so the inequalities are those of the FE model itself, not of the reduction
(docs/reduction.md, "Joining bodies at sections"; the rail cells of bench/rail_segments.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cadfem.flexbody import save
from mbs.integrate.static import static_equilibrium
from mbs.scenario.build import scenario_from_dict

SECTION = (0.06, 0.08)  # bar section y x z [m]
DIV = (2, 2)  # elements across it
LOAD_N = np.array([0.0, 4.0e3, 6.0e3])  # tip force [N]
TORQUE_NM = np.array([300.0, 0.0, 0.0])  # tip torque [N m] (torsion: the rbe2 weld restrains warping)


def _bar(path: Path, x0: float, length: float, n_el: int, ends: dict[str, tuple[str, str]]) -> Path:
    """A Guyan body of a hex20 bar from x0 to x0 + length; ends: interface name -> (x0|x1, coupling)."""
    from cadfem.fe.material import IsotropicMaterial
    from cadfem.mesh.structured import box_mesh
    from cadfem.reduce import make_interface
    from cadfem.reduce.component import reduce_mesh

    mesh = box_mesh((length, *SECTION), (n_el, *DIV), order=2, origin=(x0, -0.5 * SECTION[0], -0.5 * SECTION[1]))
    itfs = [make_interface(name, kind, mesh.nodes, mesh.node_sets[side]) for name, (side, kind) in ends.items()]
    red = reduce_mesh(mesh, IsotropicMaterial(210e9, 0.3, 7850.0), itfs, n_modes=0, residual_vectors=False,
                      stress_modes=False, mode_shapes=False)
    save(red.body, path)
    return path


def _compliance(bodies: dict[str, Path], welds: list[tuple[str, str]], tip: str, sparse: bool = False) -> float:
    """f.u of the tip load [m N] with bodies[0].root clamped to the ground and the welds fixed joints
    (``sparse``: the sparse Newton matrix of the static solver)."""
    first = next(iter(bodies))
    data = {
        "scenario": {"name": "segment_joints"},
        "bodies": {n: {"type": "flexible_ground", "file": str(f)} for n, f in bodies.items()},
        "ground": {"markers": {"clamp": {"at": f"{first}.root"}}},
        "forces": {"tip": {"type": "load", "marker": tip, "force_N": LOAD_N.tolist(),
                           "torque_Nm": TORQUE_NM.tolist(), "frame": "global"}},
        "joints": {"clamp": {"type": "fixed", "a": "ground.clamp", "b": f"{first}.root"},
                   **{f"weld_{i}": {"type": "fixed", "a": a, "b": b} for i, (a, b) in enumerate(welds)}},
    }
    system = scenario_from_dict(data, Path.cwd(), "segment_joints").system
    q0, v0 = system.initial_state()
    res = static_equilibrium(system, 0.0, q0, load_steps=1, tol=1e-12, sparse=sparse)
    k = system.marker_index[tip]
    m0, m1 = system.marker_states(q0, v0), system.marker_states(res.q, v0)
    du = m1.pos[k] - m0.pos[k]
    R = m1.axes[k] @ m0.axes[k].T
    theta = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(LOAD_N @ du + TORQUE_NM @ theta)


@pytest.fixture(scope="module")
def compliances(tmp_path_factory: pytest.TempPathFactory) -> dict[str, float]:
    d = tmp_path_factory.mktemp("segment-joints")
    one = _bar(d / "one.fbody.h5", 0.0, 0.6, 6, {"root": ("x0", "rbe2"), "tip": ("x1", "rbe3")})
    out = {"one": _compliance({"one": one}, [], "one.tip")}
    for kind in ("rbe2", "rbe3"):
        a = _bar(d / f"a_{kind}.fbody.h5", 0.0, 0.3, 3, {"root": ("x0", "rbe2"), "cut": ("x1", kind)})
        b = _bar(d / f"b_{kind}.fbody.h5", 0.3, 0.3, 3, {"cut": ("x0", kind), "tip": ("x1", "rbe3")})
        out[kind] = _compliance({"a": a, "b": b}, [("a.cut", "b.cut")], "b.tip")
    out["rbe3_sparse"] = _compliance({"a": a, "b": b}, [("a.cut", "b.cut")], "b.tip", sparse=True)
    return out


def test_rigid_and_averaging_welds_bound_the_one_body(compliances: dict[str, float]) -> None:
    """c(rbe2 weld) < c(one body) < c(rbe3 weld), each by far more than the solver's accuracy
    (measured: -1.29 % and +1.91 %; the static solve is converged to 1e-12 of the load)."""
    c = compliances
    assert c["one"] > 0.0
    assert c["rbe2"] < c["one"] * (1.0 - 1e-3), c
    assert c["rbe3"] > c["one"] * (1.0 + 1e-3), c


def test_welds_are_close_to_the_one_body(compliances: dict[str, float]) -> None:
    """One weld in a slender bar changes its compliance by a few per cent at most; a weld that
    broke the bar (a missing or misplaced joint) would be off by orders of magnitude."""
    c = compliances
    for kind in ("rbe2", "rbe3"):
        assert abs(c[kind] / c["one"] - 1.0) < 0.05, c


def test_sparse_newton_matrix_gives_the_same_weld(compliances: dict[str, float]) -> None:
    """The joints' Lagrange multipliers in a sparse Newton matrix (the static solver's path for long
    chains, mbs/integrate/tangent_solve.py): the same equilibrium as the dense one."""
    assert compliances["rbe3_sparse"] == pytest.approx(compliances["rbe3"], rel=1e-9)
