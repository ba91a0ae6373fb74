"""Scaled Jacobian and quality gate (cadfem.mesh.quality); meshio I/O (cadfem.mesh.io)."""

from __future__ import annotations

import math

import gmsh
import meshio
import numpy as np
import pytest

from cadfem.errors import InputError, MeshError
from cadfem.fe.shape import HEX8_CORNERS, HEX20_EDGES, HEX20_NODES, shape_functions
from cadfem.geometry.curves import Arc, Line
from cadfem.mesh import quality
from cadfem.mesh.extrude import GMSH_TO_VTK, extrude_profile, initialize_gmsh
from cadfem.mesh.io import read_mesh, write_mesh, write_vtu
from cadfem.mesh.model import HexMesh
from cadfem.mesh.quality import check_quality, quality_report, scaled_jacobian


def grid_hex8(nx, ny, nz, size=(1.0, 1.0, 1.0)):
    """Structured box of hex8 (VTK order), numpy only."""
    xs = [np.linspace(0.0, s, n + 1) for s, n in zip(size, (nx, ny, nz))]
    X, Y, Z = np.meshgrid(*xs, indexing="ij")
    nodes = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    idx = np.arange(len(nodes)).reshape(nx + 1, ny + 1, nz + 1)
    i, j, k = (a.ravel() for a in np.meshgrid(range(nx), range(ny), range(nz), indexing="ij"))
    c = (HEX8_CORNERS > 0).astype(int)  # corner offsets (0 | 1) in VTK order
    elements = idx[i[:, None] + c[:, 0], j[:, None] + c[:, 1], k[:, None] + c[:, 2]]
    return HexMesh(nodes, elements)


def as_hex20(mesh8):
    """The same trilinear geometry as hex20 (mid-edge nodes at the edge midpoints)."""
    X = mesh8.nodes[mesh8.elements]
    mids = 0.5 * (X[:, HEX20_EDGES[:, 0]] + X[:, HEX20_EDGES[:, 1]])
    coords = np.concatenate([X, mids], axis=1).reshape(-1, 3)
    return HexMesh(coords, np.arange(len(coords)).reshape(-1, 20))


def single(coords):
    coords = np.asarray(coords, dtype=float)
    return HexMesh(coords, np.arange(len(coords))[None])


def reference_hex8_sj(X):
    """Independent corner-by-corner evaluation with triple products: X (8, 3)."""
    nb = {0: (1, 3, 4), 1: (2, 0, 5), 2: (3, 1, 6), 3: (0, 2, 7),
          4: (7, 5, 0), 5: (4, 6, 1), 6: (5, 7, 2), 7: (6, 4, 3)}
    vals = []
    for corner, (a, b, c) in nb.items():
        e = [(X[n] - X[corner]) / np.linalg.norm(X[n] - X[corner]) for n in (a, b, c)]
        vals.append(np.dot(e[0], np.cross(e[1], e[2])))
    return min(vals)


# ------------------------------------------------------------------------------ scaled Jacobian
def test_box_elements_have_scaled_jacobian_one():
    m8 = grid_hex8(3, 2, 2, size=(0.3, 0.05, 0.02))  # anisotropic boxes: still exactly 1
    np.testing.assert_allclose(scaled_jacobian(m8), 1.0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(scaled_jacobian(as_hex20(m8)), 1.0, rtol=0, atol=1e-14)


@pytest.mark.parametrize("s", [0.3, 1.0, 3.0])
def test_sheared_element_exact_value(s):
    """Affine shear x += s y: every corner and Gauss point gives 1 / sqrt(1 + s^2)."""
    A = np.array([[1.0, s, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    expected = 1.0 / math.sqrt(1.0 + s * s)
    assert scaled_jacobian(single(HEX8_CORNERS @ A.T))[0] == pytest.approx(expected, rel=1e-14)
    assert scaled_jacobian(single(HEX20_NODES @ A.T))[0] == pytest.approx(expected, rel=1e-14)


def test_hex8_matches_reference_and_hex20_is_not_larger():
    rng = np.random.default_rng(7)
    X = HEX8_CORNERS[None] * 0.5 + rng.uniform(-0.12, 0.12, size=(200, 8, 3))
    m8 = HexMesh(X.reshape(-1, 3), np.arange(1600).reshape(200, 8))
    sj8 = scaled_jacobian(m8)
    np.testing.assert_allclose(sj8, [reference_hex8_sj(x) for x in X], rtol=1e-12, atol=1e-14)
    # the hex20 measure of the same trilinear element includes the 8 corners (where its
    # columns are the hex8 edge vectors) plus 27 Gauss points: never larger
    sj20 = scaled_jacobian(as_hex20(m8))
    assert np.all(sj20 <= sj8 + 1e-12)


def test_curved_hex20_measured_inside():
    """A hex20 whose mid-edge node is pushed inwards is worse than its straight corners say."""
    X = HEX20_NODES.copy()
    X[8, 1] += 0.9  # edge 0-1 bulges into the element, corners untouched
    sj = scaled_jacobian(single(X))[0]
    assert sj < scaled_jacobian(single(HEX8_CORNERS))[0] - 0.1
    _, dN = shape_functions("hexahedron20", np.array([[0.0, -1.0, -1.0]]))
    J = np.einsum("nc,nd->cd", X, dN[0])  # at the mid-edge node itself
    assert sj <= np.linalg.det(J) / np.prod(np.linalg.norm(J, axis=0)) + 1e-14


def test_chunked_evaluation_equals_single_pass(monkeypatch):
    m = as_hex20(grid_hex8(5, 4, 3))
    X = m.nodes.copy()
    X += np.random.default_rng(1).uniform(-0.05, 0.05, size=X.shape)
    m = HexMesh(X, m.elements)
    full = scaled_jacobian(m)
    monkeypatch.setattr(quality, "_CHUNK", 7)
    np.testing.assert_array_equal(scaled_jacobian(m), full)


# ------------------------------------------------------------------------------ quality gate
def test_report_fields():
    m = grid_hex8(4, 3, 2)
    X = m.nodes + np.random.default_rng(5).uniform(-0.06, 0.06, size=m.nodes.shape)
    m = HexMesh(X, m.elements)
    sj = scaled_jacobian(m)
    report = quality_report(m, threshold=0.8)
    assert report.worst_element == int(np.argmin(sj))
    assert report.min == sj.min()
    assert report.mean == pytest.approx(sj.mean(), rel=1e-14)
    assert 0 < report.n_below == int(np.sum(sj < 0.8)) < m.n_elements
    assert (report.threshold, report.n_elements) == (0.8, 24)


@pytest.mark.parametrize("order", [1, 2])
def test_inverted_element_refused_with_its_index(order):
    mesh = extrude_profile(
        (Line((0.0, 0.0), (0.04, 0.0)), Line((0.04, 0.0), (0.04, 0.02)),
         Line((0.04, 0.02), (0.0, 0.02)), Line((0.0, 0.02), (0.0, 0.0))),
        0.04, 0.01, order=order,
    )
    assert check_quality(mesh).min > 0.2
    bad = mesh.n_elements // 2
    elements = mesh.elements.copy()
    elements[bad, [0, 1]] = elements[bad, [1, 0]]  # swap two corner nodes
    broken = HexMesh(mesh.nodes, elements)
    with pytest.raises(MeshError, match=rf"1 inverted .*element \(value\) {bad} \(-"):
        check_quality(broken)


def test_degenerate_element_counts_as_inverted():
    X = HEX8_CORNERS.copy()
    X[6] = X[2]  # collapsed edge 2-6
    with pytest.raises(MeshError, match="inverted or degenerate"):
        check_quality(single(X))


def test_below_threshold_names_element_and_threshold():
    A = np.array([[1.0, 4.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # 1/sqrt(17) = 0.243
    m = grid_hex8(3, 1, 1)
    X = np.vstack([m.nodes, HEX8_CORNERS @ A.T + [10.0, 0.0, 0.0]])
    e = np.vstack([m.elements, np.arange(8) + m.n_nodes])
    mesh = HexMesh(X, e)
    assert check_quality(mesh, threshold=0.2).min == pytest.approx(1 / math.sqrt(17))
    with pytest.raises(MeshError, match=r"element 3 has scaled Jacobian 0\.2425 below the threshold 0\.3"):
        check_quality(mesh, threshold=0.3)


def test_threshold_outside_range_refused():
    with pytest.raises(InputError, match="threshold"):
        check_quality(grid_hex8(1, 1, 1), threshold=1.2)


# ------------------------------------------------------------------------------ I/O
def rounded_square(a=0.04, r=0.008):
    h, q = a / 2, math.pi / 2
    return (
        Line((-h + r, -h), (h - r, -h)), Arc((h - r, -h), (h, -h + r), (h - r, -h + r), q),
        Line((h, -h + r), (h, h - r)), Arc((h, h - r), (h - r, h), (h - r, h - r), q),
        Line((h - r, h), (-h + r, h)), Arc((-h + r, h), (-h, h - r), (-h + r, h - r), q),
        Line((-h, h - r), (-h, -h + r)), Arc((-h, -h + r), (-h + r, -h), (-h + r, -h + r), q),
    )


@pytest.fixture(scope="module", params=[1, 2], ids=["hex8", "hex20"])
def mesh(request):
    return extrude_profile(rounded_square(), 0.05, 0.01, order=request.param)


@pytest.mark.parametrize("suffix", [".msh", ".vtu"])
def test_round_trip_exact(mesh, suffix, tmp_path):
    path = write_mesh(mesh, tmp_path / f"m{suffix}")
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"m{suffix}"]  # no temp file left
    back = read_mesh(path)
    assert back.element_type == mesh.element_type
    np.testing.assert_array_equal(back.nodes, mesh.nodes)
    np.testing.assert_array_equal(back.elements, mesh.elements)
    assert set(back.node_sets) == set(mesh.node_sets)
    for name, idx in mesh.node_sets.items():
        np.testing.assert_array_equal(back.node_sets[name], idx)


def test_gmsh_reads_our_msh_in_its_own_order(mesh, tmp_path):
    path = write_mesh(mesh, tmp_path / "m.msh")
    gtype = 5 if mesh.element_type == "hexahedron" else 17
    initialize_gmsh()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        _, conn = gmsh.model.mesh.getElementsByType(gtype)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
    finally:
        gmsh.finalize()
    xyz = np.asarray(xyz).reshape(-1, 3)[np.argsort(tags)]
    tags = np.sort(tags)
    conn = np.searchsorted(tags, np.asarray(conn).reshape(mesh.n_elements, -1))
    np.testing.assert_array_equal(xyz[conn][:, GMSH_TO_VTK[gtype]], mesh.nodes[mesh.elements])


def test_read_hex20_written_by_gmsh(tmp_path):
    """gmsh's own file (gmsh node order) comes back in VTK order: midpoints, positive volume."""
    path = tmp_path / "box.msh"
    initialize_gmsh()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 1)
        gmsh.model.add("box")
        gmsh.model.occ.addBox(0, 0, 0, 0.3, 0.2, 0.1)
        gmsh.model.occ.synchronize()
        for dim, tag in gmsh.model.getEntities(1):
            gmsh.model.mesh.setTransfiniteCurve(tag, 3)
        for dim, tag in gmsh.model.getEntities(2):
            gmsh.model.mesh.setTransfiniteSurface(tag)
            gmsh.model.mesh.setRecombine(2, tag)
        gmsh.model.mesh.setTransfiniteVolume(1)
        gmsh.model.addPhysicalGroup(3, [1])
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.setOrder(2)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    m = read_mesh(path)
    assert m.element_type == "hexahedron20" and m.n_elements == 8
    X = m.nodes[m.elements]
    mid = 0.5 * (X[:, HEX20_EDGES[:, 0]] + X[:, HEX20_EDGES[:, 1]])
    np.testing.assert_allclose(X[:, 8:], mid, atol=1e-12)
    np.testing.assert_allclose(scaled_jacobian(m), 1.0, atol=1e-12)


def test_tetra_mesh_refused(tmp_path):
    """A tetrahedral mesh made and written by gmsh, and the same as .vtu."""
    msh = tmp_path / "tet.msh"
    initialize_gmsh()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("tet")
        gmsh.model.occ.addBox(0, 0, 0, 0.1, 0.1, 0.1)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(3, [1])
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.05)
        gmsh.model.mesh.generate(3)
        gmsh.write(str(msh))
    finally:
        gmsh.finalize()
    with pytest.raises(MeshError, match=r"tet\.msh: .*cell types \['tetra'\]"):
        read_mesh(msh)
    vtu = tmp_path / "tet.vtu"
    meshio.write(vtu, meshio.Mesh(np.eye(4, 3), [("tetra", np.array([[0, 1, 2, 3]]))]))
    with pytest.raises(MeshError, match=r"cell types \['tetra'\]"):
        read_mesh(vtu)


def test_unreadable_file_is_an_input_error(tmp_path, capsys):
    path = tmp_path / "garbage.msh"
    path.write_text("this is not a mesh\n")
    with pytest.raises(InputError, match="cannot read mesh file .*garbage.msh"):
        read_mesh(path)
    assert capsys.readouterr().out == ""


def test_mixed_cell_types_refused(tmp_path):
    m8 = grid_hex8(1, 1, 1)
    mixed = meshio.Mesh(m8.nodes, [("hexahedron", m8.elements), ("quad", m8.elements[:, :4])])
    meshio.write(tmp_path / "mixed.vtu", mixed)
    with pytest.raises(MeshError, match=r"\['hexahedron', 'quad'\]"):
        read_mesh(tmp_path / "mixed.vtu")


def test_missing_file_and_bad_suffix(tmp_path):
    with pytest.raises(InputError, match="mesh file not found: .*nothing.msh"):
        read_mesh(tmp_path / "nothing.msh")
    with pytest.raises(InputError, match=r"unknown mesh file suffix '\.stl'; valid: \.msh, \.vtu"):
        read_mesh(tmp_path / "a.stl")
    with pytest.raises(InputError, match="valid: .msh, .vtu"):
        write_mesh(grid_hex8(1, 1, 1), tmp_path / "a.inp")


def test_write_vtu_point_data_round_trip(mesh, tmp_path):
    rng = np.random.default_rng(3)
    phi = rng.normal(size=(mesh.n_nodes, 3))
    temp = rng.normal(size=mesh.n_nodes)
    path = write_vtu(mesh, tmp_path / "modes.vtu", {"mode_01_123.4Hz": phi, "T": temp})
    back = meshio.read(path)
    assert back.cells[0].type == mesh.element_type
    np.testing.assert_array_equal(back.cells[0].data, mesh.elements)
    np.testing.assert_array_equal(back.point_data["mode_01_123.4Hz"], phi)
    np.testing.assert_array_equal(back.point_data["T"], temp)
    again = read_mesh(path)  # the node sets ride along
    np.testing.assert_array_equal(again.node_sets["end_x0"], mesh.node_sets["end_x0"])


def test_write_vtu_bad_point_data_writes_nothing(mesh, tmp_path):
    with pytest.raises(InputError, match=r"point data 'phi' has shape \(3, 3\)"):
        write_vtu(mesh, tmp_path / "x.vtu", {"phi": np.zeros((3, 3))})
    assert list(tmp_path.iterdir()) == []
