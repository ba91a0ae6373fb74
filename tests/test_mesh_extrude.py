"""All-hex prism meshing (cadfem.mesh.extrude): geometry, node order, node sets, convergence.

Volumes are integrated from the element Jacobians with a Gauss rule that is exact for the
mapped geometry (2x2x2 for hex8, 3x3x3 for hex20 prisms), so they measure the mesh geometry
alone:
- straight boundaries are reproduced exactly (to round-off);
- on a circular arc of radius R, a hex8 edge is the chord: the area lost per edge spanning the
  angle theta is exactly R^2 (theta - sin theta) / 2, so the error falls like h^2;
- a hex20 edge is the parabola through its two corners and the mid-node at the arc's angular
  midpoint; its radius is R (1 - a^4 t^2 (1 - t^2) / 8 + O(a^6)) for t in [-1, 1] and
  half-angle a = theta / 2, so the area lost per edge is R^2 a^5 / 30 (leading order) and the
  total error falls like h^4 (one order better than the h^3 of the pointwise deviation, by
  the symmetry of the midpoint node).
"""

from __future__ import annotations

import math

import gmsh
import numpy as np
import pytest

from cadfem.errors import InputError, MeshError
from cadfem.fe.quadrature import gauss_hex
from cadfem.fe.shape import HEX20_EDGES, shape_functions
from cadfem.geometry.curves import Arc, Line
from cadfem.mesh.extrude import (
    QUAD_METHODS,
    extrude_profile,
    initialize_gmsh,
    profile_quad_method,
    signed_area,
)
from cadfem.mesh.quality import scaled_jacobian


# ------------------------------------------------------------------------------ profiles
def polygon(points):
    return tuple(Line(points[i], points[(i + 1) % len(points)]) for i in range(len(points)))


def rectangle(w, h):
    return polygon([(-w / 2, 0.0), (w / 2, 0.0), (w / 2, h), (-w / 2, h)])


def rounded_rectangle(w, h, r):
    """Counter-clockwise in (y, z); corner arc centres at (+-(w/2 - r), r | h - r)."""
    y0, y1, z0, z1 = -w / 2, w / 2, 0.0, h
    q = math.pi / 2
    return (
        Line((y0 + r, z0), (y1 - r, z0)),
        Arc((y1 - r, z0), (y1, z0 + r), (y1 - r, z0 + r), q),
        Line((y1, z0 + r), (y1, z1 - r)),
        Arc((y1, z1 - r), (y1 - r, z1), (y1 - r, z1 - r), q),
        Line((y1 - r, z1), (y0 + r, z1)),
        Arc((y0 + r, z1), (y0, z1 - r), (y0 + r, z1 - r), q),
        Line((y0, z1 - r), (y0, z0 + r)),
        Arc((y0, z0 + r), (y0 + r, z0), (y0 + r, z0 + r), q),
    )


def rounded_rectangle_centres(w, h, r):
    return np.array([[w / 2 - r, r], [w / 2 - r, h - r], [-w / 2 + r, h - r], [-w / 2 + r, r]])


def i_section(b, h, tw, tf, r):
    """Doubly symmetric I: flange width b, height h, web tw, flange thickness tf, fillets r."""
    yw, yb, za, zb = tw / 2, b / 2, tf, h - tf
    q = -math.pi / 2
    return (
        Line((-yb, 0.0), (yb, 0.0)),
        Line((yb, 0.0), (yb, za)),
        Line((yb, za), (yw + r, za)),
        Arc((yw + r, za), (yw, za + r), (yw + r, za + r), q),
        Line((yw, za + r), (yw, zb - r)),
        Arc((yw, zb - r), (yw + r, zb), (yw + r, zb - r), q),
        Line((yw + r, zb), (yb, zb)),
        Line((yb, zb), (yb, h)),
        Line((yb, h), (-yb, h)),
        Line((-yb, h), (-yb, zb)),
        Line((-yb, zb), (-yw - r, zb)),
        Arc((-yw - r, zb), (-yw, zb - r), (-yw - r, zb - r), q),
        Line((-yw, zb - r), (-yw, za + r)),
        Arc((-yw, za + r), (-yw - r, za), (-yw - r, za + r), q),
        Line((-yw - r, za), (-yb, za)),
        Line((-yb, za), (-yb, 0.0)),
    )


def volume(mesh):
    """Volume [m^3] from the Jacobians: 2x2x2 Gauss for hex8, 3x3x3 for hex20 (exact here)."""
    n = 3 if mesh.element_type == "hexahedron20" else 2
    points, weights = gauss_hex(n)
    _, dN = shape_functions(mesh.element_type, points)
    J = np.einsum("enc,qnd->eqcd", mesh.nodes[mesh.elements], dN)
    return float(np.sum(np.linalg.det(J) @ weights))


def jacobian_dets(mesh, n=3):
    points, _ = gauss_hex(n)
    _, dN = shape_functions(mesh.element_type, points)
    return np.linalg.det(np.einsum("enc,qnd->eqcd", mesh.nodes[mesh.elements], dN))


def end_face_quads(mesh):
    """(k, 4) corner nodes of the element faces on x = 0."""
    x = mesh.nodes[:, 0]
    e = mesh.elements
    bottom = np.all(x[e[:, :4]] == 0.0, axis=1)
    top = np.all(x[e[:, 4:8]] == 0.0, axis=1)
    return np.vstack([e[bottom, :4], e[top, 4:8]])


# ------------------------------------------------------------------------------ straight profiles
@pytest.mark.parametrize("order", [1, 2])
def test_rectangle_prism_volume_exact_and_all_hex(order):
    w, h, length = 0.1, 0.05, 0.2
    mesh = extrude_profile(rectangle(w, h), length, 0.012, layer_length=0.03, order=order)
    assert mesh.element_type == ("hexahedron" if order == 1 else "hexahedron20")
    assert mesh.elements.shape[1] == (8 if order == 1 else 20)
    assert abs(volume(mesh) - w * h * length) <= 1e-10 * w * h * length
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    np.testing.assert_allclose(lo, [0.0, -w / 2, 0.0], atol=1e-15)
    np.testing.assert_allclose(hi, [length, w / 2, h], atol=1e-15)


def test_polygonal_i_section_volume_exact():
    # an I without fillets, straight edges only (not all axis-parallel)
    pts = [(-0.075, 0.0), (0.075, 0.0), (0.075, 0.02), (0.01, 0.03), (0.01, 0.14),
           (0.06, 0.15), (0.06, 0.17), (-0.06, 0.17), (-0.06, 0.15), (-0.01, 0.14),
           (-0.01, 0.03), (-0.075, 0.02)]
    loop = polygon(pts)
    area = signed_area(loop)
    y, z = np.array(pts).T
    assert area == pytest.approx(0.5 * np.sum(y * np.roll(z, -1) - np.roll(y, -1) * z), rel=1e-14)
    mesh = extrude_profile(loop, 0.1, 0.02, layer_length=0.05)
    assert abs(volume(mesh) - area * 0.1) <= 1e-10 * area * 0.1


def test_layers_equal_and_axis_is_x():
    length, layer = 0.25, 0.04  # ceil(0.25 / 0.04) = 7 layers of 0.25 / 7
    mesh = extrude_profile(rectangle(0.04, 0.03), length, 0.02, layer_length=layer, order=1)
    xs = np.unique(mesh.nodes[:, 0])
    np.testing.assert_array_equal(xs, np.r_[np.arange(7) * (length / 7), length])
    assert mesh.n_elements % 7 == 0


def test_hex20_mid_edge_nodes_are_midpoints_on_straight_edges():
    mesh = extrude_profile(rectangle(0.06, 0.04), 0.05, 0.012, layer_length=0.025, order=2)
    X = mesh.nodes[mesh.elements]  # (ne, 20, 3)
    mid = 0.5 * (X[:, HEX20_EDGES[:, 0]] + X[:, HEX20_EDGES[:, 1]])
    # gmsh places the mid-nodes by the line's parametrization: round-off of ~1e-12 x size;
    # a wrong node order would be off by a whole edge length (~1e-2 m)
    np.testing.assert_allclose(X[:, 8:], mid, rtol=0, atol=1e-11 * 0.06)
    # VTK orientation: positive Jacobian at every Gauss point
    assert jacobian_dets(mesh).min() > 0.0


# ------------------------------------------------------------------------------ arcs
def test_hex20_nodes_on_arcs_and_elsewhere_midpoints():
    w, h, r = 0.1, 0.06, 0.01
    mesh = extrude_profile(rounded_rectangle(w, h, r), 0.02, 0.01, layer_length=0.01, order=2)
    X = mesh.nodes[mesh.elements]
    centres = rounded_rectangle_centres(w, h, r)
    a, b = X[:, HEX20_EDGES[:, 0]], X[:, HEX20_EDGES[:, 1]]
    m = X[:, 8:]
    off = np.linalg.norm(m - 0.5 * (a + b), axis=-1) > 1e-12
    assert off.any()  # some edges lie on the arcs

    def dist_to_arc(p):
        d = np.linalg.norm(p[..., None, 1:] - centres, axis=-1)
        return np.abs(d - r).min(axis=-1)

    # every edge whose mid-node is not the midpoint has all three nodes on an arc
    for p in (a[off], b[off], m[off]):
        assert dist_to_arc(p).max() < 1e-12
    # the axial coordinate of those mid-nodes is still the midpoint
    np.testing.assert_allclose(m[off][:, 0], 0.5 * (a[off][:, 0] + b[off][:, 0]), atol=1e-15)
    assert jacobian_dets(mesh).min() > 0.0


def _arc_edge_angles(mesh, centres, r):
    """(k,) angles [rad] spanned by the end-face element edges on the arcs."""
    corner_nodes = np.unique(mesh.elements[:, :8])
    p = mesh.nodes[corner_nodes]
    p = p[p[:, 0] == 0.0][:, 1:]
    angles = []
    for c in centres:
        on = np.abs(np.linalg.norm(p - c, axis=1) - r) < 1e-12
        phi = np.sort(np.unwrap(np.sort(np.arctan2(p[on, 1] - c[1], p[on, 0] - c[0]))))
        angles.append(np.diff(phi))
    out = np.concatenate(angles)
    assert np.isclose(out.sum(), 2 * math.pi, rtol=1e-12)  # four quarter arcs, all found
    return out


@pytest.mark.parametrize("method", ["blossom-split", "triangle-split"])
def test_arc_volume_convergence_rates(method):
    """hex8: chord area exact, rate 2. hex20: rate 4 and the leading constant R^2 a^5 / 30."""
    w, h, r, length = 0.1, 0.06, 0.01, 0.01
    exact = (w * h - (4.0 - math.pi) * r**2) * length
    centres = rounded_rectangle_centres(w, h, r)
    hs, err8, err20 = [], [], []
    for n_per_quarter in (4, 8, 16, 32):
        arc_angle = 0.5 * math.pi / n_per_quarter
        meshes = [
            extrude_profile(rounded_rectangle(w, h, r), length, 0.03, layer_length=length,
                            order=order, arc_angle=arc_angle, quad_method=method)
            for order in (1, 2)
        ]
        theta = _arc_edge_angles(meshes[0], centres, r)
        np.testing.assert_allclose(theta, _arc_edge_angles(meshes[1], centres, r), atol=1e-12)
        # hex8: the prism volume is the polygon area x length, exactly
        chord_loss = np.sum(0.5 * r**2 * (theta - np.sin(theta))) * length
        assert exact - volume(meshes[0]) == pytest.approx(chord_loss, rel=1e-8)
        # hex20: leading-order loss sum R^2 (theta/2)^5 / 30
        loss20 = exact - volume(meshes[1])
        assert loss20 > 0.0  # convex arcs: the parabolas lie inside the circle
        assert loss20 == pytest.approx(np.sum(r**2 * (theta / 2) ** 5 / 30) * length, rel=0.01)
        hs.append(r * theta.mean())
        err8.append(exact - volume(meshes[0]))
        err20.append(loss20)
    rate8 = np.polyfit(np.log(hs), np.log(err8), 1)[0]
    rate20 = np.polyfit(np.log(hs), np.log(err20), 1)[0]
    assert rate8 == pytest.approx(2.0, abs=0.1)
    assert rate20 == pytest.approx(4.0, abs=0.15)  # at least h^3, as theory gives h^4


def test_concave_fillets_volume():
    b, h, tw, tf, r = 0.15, 0.172, 0.0165, 0.02, 0.004
    loop = i_section(b, h, tw, tf, r)
    area = 2 * b * tf + tw * (h - 2 * tf) + (4.0 - math.pi) * r**2
    assert signed_area(loop) == pytest.approx(area, rel=1e-14)
    mesh = extrude_profile(loop, 0.05, 0.02, layer_length=0.05)
    # concave arcs: the hex20 parabolas bulge into the fillet, so the mesh has a little more
    excess = volume(mesh) - area * 0.05
    assert 0.0 < excess < 1e-6 * area * 0.05


# ------------------------------------------------------------------------------ features
def _web_crossings(mesh, z, tw):
    """Elements of the x = 0 face cut by the line at height z inside the web |y| < tw / 2."""
    yz = mesh.nodes[end_face_quads(mesh)][:, :, 1:]
    cut = (yz[:, :, 1].min(axis=1) < z) & (yz[:, :, 1].max(axis=1) > z)
    return int(np.count_nonzero(cut & (np.abs(yz[:, :, 0].mean(axis=1)) < tw / 2)))


@pytest.mark.parametrize("size", [0.02, 0.05])
def test_thin_web_gets_at_least_three_elements(size):
    tw = 0.0165
    mesh = extrude_profile(i_section(0.15, 0.172, tw, 0.02, 0.004), 0.02, size, order=1)
    counts = [_web_crossings(mesh, z, tw) for z in np.linspace(0.05, 0.12, 8) + 1.234e-4]
    assert min(counts) >= 3, counts


def test_small_fillet_follows_arc_angle():
    """Corner arcs R = 2 mm at size 20 mm: edges on the arcs span at most ~arc_angle."""
    w, h, r = 0.08, 0.05, 0.002
    arc_angle = math.pi / 6
    mesh = extrude_profile(rounded_rectangle(w, h, r), 0.02, 0.02, arc_angle=arc_angle, order=1)
    theta = _arc_edge_angles(mesh, rounded_rectangle_centres(w, h, r), r)
    assert theta.max() <= 1.25 * arc_angle
    assert len(theta) >= 4 * 3  # at least 3 edges on each quarter arc


# ------------------------------------------------------------------------------ node sets
def test_node_sets_rectangle():
    w, h, length = 0.06, 0.04, 0.09
    mesh = extrude_profile(rectangle(w, h), length, 0.015, layer_length=0.03, order=2)
    x, y, z = mesh.nodes.T
    np.testing.assert_array_equal(mesh.node_sets["end_x0"], np.flatnonzero(x == 0.0))
    np.testing.assert_array_equal(mesh.node_sets["end_xL"], np.flatnonzero(x == length))
    tol = 1e-12
    on_surface = (
        (x == 0.0) | (x == length) | (np.abs(np.abs(y) - w / 2) < tol) | (np.abs(z) < tol)
        | (np.abs(z - h) < tol)
    )
    np.testing.assert_array_equal(mesh.node_sets["surface"], np.flatnonzero(on_surface))


def test_node_sets_rounded_rectangle_surface():
    w, h, r, length = 0.1, 0.06, 0.01, 0.02
    mesh = extrude_profile(rounded_rectangle(w, h, r), length, 0.01, layer_length=0.01)
    x, y, z = mesh.nodes.T
    # distance to the rounded-rectangle boundary in the profile plane
    qy = np.abs(y) - (w / 2 - r)
    qz = np.abs(z - h / 2) - (h / 2 - r)
    outside = np.hypot(np.maximum(qy, 0), np.maximum(qz, 0)) + np.minimum(np.maximum(qy, qz), 0)
    on_boundary = np.abs(outside - r) < 1e-12
    expected = np.flatnonzero(on_boundary | (x == 0.0) | (x == length))
    np.testing.assert_array_equal(mesh.node_sets["surface"], expected)


# ------------------------------------------------------------------------------ methods, state
@pytest.mark.parametrize("method", [m.name for m in QUAD_METHODS if m.name != "blossom"])
def test_every_split_method_gives_valid_hex20(method):
    mesh = extrude_profile(rounded_rectangle(0.1, 0.06, 0.01), 0.02, 0.01, quad_method=method)
    assert mesh.element_type == "hexahedron20"
    assert scaled_jacobian(mesh).min() >= 0.2


def test_auto_method_reports_choice():
    name, q = profile_quad_method(rounded_rectangle(0.1, 0.06, 0.01), 0.01)
    assert name in {m.name for m in QUAD_METHODS}
    mesh = extrude_profile(rounded_rectangle(0.1, 0.06, 0.01), 0.01, 0.01, quad_method=name)
    assert scaled_jacobian(mesh).min() == pytest.approx(q, abs=1e-12)


def test_deterministic_and_leaves_no_gmsh_state():
    loop = rounded_rectangle(0.1, 0.06, 0.01)
    a = extrude_profile(loop, 0.03, 0.01, layer_length=0.015)
    assert not gmsh.isInitialized()
    b = extrude_profile(loop, 0.03, 0.01, layer_length=0.015)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.elements, b.elements)


def test_callers_gmsh_session_is_kept():
    initialize_gmsh()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("mine")
        gmsh.option.setNumber("Mesh.Algorithm", 5)
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.123)
        extrude_profile(rectangle(0.04, 0.02), 0.02, 0.01)
        assert gmsh.isInitialized()
        assert gmsh.model.getCurrent() == "mine"
        assert gmsh.option.getNumber("Mesh.Algorithm") == 5
        assert gmsh.option.getNumber("Mesh.MeshSizeMax") == 0.123
        assert gmsh.option.getNumber("Mesh.SubdivisionAlgorithm") == 0
    finally:
        gmsh.finalize()


# ------------------------------------------------------------------------------ bad input
def test_open_loop_refused():
    loop = rectangle(0.04, 0.02)[:-1] + (Line((-0.02, 0.02), (-0.02, 0.001)),)
    with pytest.raises(InputError, match="not closed: segment 3"):
        extrude_profile(loop, 0.1, 0.01)


def test_clockwise_loop_refused():
    loop = tuple(Line(s.end, s.start) for s in reversed(rectangle(0.04, 0.02)))
    with pytest.raises(InputError, match="counter-clockwise"):
        extrude_profile(loop, 0.1, 0.01)


def test_inconsistent_arc_refused():
    loop = list(rounded_rectangle(0.1, 0.06, 0.01))
    a = loop[1]
    loop[1] = Arc(a.start, a.end, a.center, -a.sweep)  # wrong direction: ends elsewhere
    with pytest.raises(InputError, match="segment 1"):
        extrude_profile(loop, 0.1, 0.01)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"order": 3}, "order"),
        ({"layer_length": -1.0}, "layer_length"),
        ({"quad_method": "paving"}, "valid: auto, blossom"),
        ({"min_scaled_jacobian": 1.5}, "min_scaled_jacobian"),
        ({"arc_angle": 2.0}, "arc_angle"),
    ],
)
def test_bad_options_refused(kwargs, match):
    with pytest.raises(InputError, match=match):
        extrude_profile(rectangle(0.04, 0.02), 0.1, 0.01, **kwargs)


def test_quality_gate_applies():
    with pytest.raises(MeshError, match="threshold 0.99"):
        extrude_profile(rounded_rectangle(0.1, 0.06, 0.01), 0.02, 0.01, min_scaled_jacobian=0.99)


# ------------------------------------------------------------------------------ 60E2 rail
def _arc_volume_prediction(mesh, loop, length):
    """Leading-order hex20 volume error of the arcs: (signed, sum of magnitudes) [m^3].

    Per end-face edge spanning theta on an arc of radius R the parabola cuts R^2 (theta/2)^5 / 30
    off a convex arc (sweep > 0 in a counter-clockwise loop) and adds it at a concave one.
    """
    corners = np.unique(mesh.elements[:, :8])
    p = mesh.nodes[corners]
    p = p[p[:, 0] == 0.0][:, 1:]
    signed = magnitude = 0.0
    for seg in loop:
        if not isinstance(seg, Arc):
            continue
        c, r = np.asarray(seg.center), seg.radius
        on = np.abs(np.linalg.norm(p - c, axis=1) - r) < 1e-12
        a0 = math.atan2(seg.start[1] - c[1], seg.start[0] - c[0])
        phi = np.arctan2(p[on, 1] - c[1], p[on, 0] - c[0])
        u = np.mod((phi - a0) * np.sign(seg.sweep) + 1e-12, 2 * math.pi) - 1e-12
        theta = np.diff(np.sort(u[u <= abs(seg.sweep) + 1e-9]))
        assert theta.sum() == pytest.approx(abs(seg.sweep), abs=1e-9)  # every arc node found
        term = r**2 * np.sum((theta / 2) ** 5 / 30) * length
        signed -= np.sign(seg.sweep) * term
        magnitude += term
    return signed, magnitude


def test_rail_60e2_mesh():
    from cadfem.geometry.rail_profiles import rail_profile
    from cadfem.geometry.section import section_properties

    loop = rail_profile("60E2").segments
    area = section_properties(loop).area_m2
    length, size = 0.03, 0.009  # the rail recipe's in-plane size, one 30 mm layer
    mesh = extrude_profile(loop, length, size, layer_length=length)
    assert mesh.element_type == "hexahedron20"
    assert scaled_jacobian(mesh).min() >= 0.2
    # the volume error is the arcs' parabola error, as predicted edge by edge
    signed, magnitude = _arc_volume_prediction(mesh, loop, length)
    assert abs(volume(mesh) - area * length - signed) <= 0.02 * magnitude
    # ... and small: edges span at most ~arc_angle = pi/6 (or ~size on large radii), so the
    # loss per unit arc angle is R^2 a^4 / 60 with a <= half of that (1.5 x slack for gmsh)
    bound = sum(
        seg.radius**2 * abs(seg.sweep) * (0.75 * min(math.pi / 6, size / seg.radius)) ** 4 / 60
        for seg in loop if isinstance(seg, Arc)
    ) * length
    assert magnitude <= bound
    assert bound < 1e-4 * area * length
    # frame: x along the rail, profile (y, z) unchanged: 150 mm foot, 172 mm height, z down
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    np.testing.assert_allclose([lo[1], hi[1], lo[2], hi[2]], [-0.075, 0.075, 0.0, 0.172], atol=1e-9)
    # the 16.5 mm web gets at least 3 elements through its thickness
    counts = [_web_crossings(mesh, z, 0.0165) for z in np.linspace(0.075, 0.115, 5) + 1.234e-4]
    assert min(counts) >= 3, counts


@pytest.mark.skipif(not hasattr(__import__("signal"), "SIGPIPE"), reason="no SIGPIPE on this OS")
def test_meshing_leaves_sigpipe_ignored() -> None:
    # gmsh.initialize resets SIGPIPE to "terminate" at the C level; after meshing a write to a
    # closed pipe must still raise BrokenPipeError instead of killing the process
    import os
    import subprocess
    import sys

    code = (
        "import os, sys\n"
        "from cadfem.mesh.extrude import _gmsh_model\n"
        "with _gmsh_model('probe', {}):\n"
        "    pass\n"
        "r, w = os.pipe()\n"
        "os.close(r)\n"
        "try:\n"
        "    os.write(w, b'x')\n"
        "except BrokenPipeError:\n"
        "    sys.exit(0)\n"
        "sys.exit(1)\n"
    )
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    res = subprocess.run([sys.executable, "-c", code], check=False, cwd=root, capture_output=True, timeout=120)
    assert res.returncode == 0, (res.returncode, res.stderr[-2000:])
