"""Geometric interface selectors of the recipe's [interfaces] table."""

from __future__ import annotations

import numpy as np
import pytest

from cadfem.errors import InputError
from cadfem.mesh.structured import box_mesh
from cadfem.reduce.selectors import interfaces_from_recipe, select_points


@pytest.fixture(scope="module")
def box():
    # a 1.5 m "rail-like" box, z downward to the foot at z = 0.17 (z1 face), x layers every 0.05 m
    return box_mesh((1.5, 0.15, 0.17), (30, 2, 2), order=2)


def _points(spec, box, name="p"):
    return select_points(name, spec, box.nodes, box.node_sets, "test.toml")


def test_plane_extreme_and_slab(box) -> None:
    X = box.nodes
    (foot,) = _points({"coupling": "rbe3", "z_m": "max", "x_m": [0.2, 0.4]}, box)
    assert np.all(np.abs(X[foot.nodes, 2] - 0.17) < 1e-12)
    assert X[foot.nodes, 0].min() == pytest.approx(0.2) and X[foot.nodes, 0].max() == pytest.approx(0.4)
    assert foot.reference == pytest.approx(X[foot.nodes].mean(axis=0))
    (plane,) = _points({"coupling": "rbe2", "x_m": 0.75}, box)
    assert np.all(np.abs(X[plane.nodes, 0] - 0.75) < 1e-12)
    expected = np.nonzero(np.abs(X[:, 0] - 0.75) < 1e-9)[0]
    assert np.array_equal(plane.nodes, expected)


def test_pattern_every_step_inside_the_body(box) -> None:
    spec = {"coupling": "rbe3", "node_set": "z1", "z_m": "max",
            "pattern": {"axis": "x", "first_m": 0.3, "step_m": 0.6, "half_length_m": 0.075},
            "reference_m": ["centroid", 0.075, "max"]}
    seats = _points(spec, box, "seat")
    assert [s.name for s in seats] == ["seat_1", "seat_2"]  # 1.5 m: x = 0.3, 0.9 (1.5 would stick out)
    for s, xc in zip(seats, (0.3, 0.9)):
        assert s.reference == pytest.approx([xc, 0.075, 0.17], abs=1e-12)
        x = box.nodes[s.nodes, 0]
        assert x.min() == pytest.approx(xc - 0.075, abs=0.026) and x.max() <= xc + 0.075 + 1e-9
    at = _points({**spec, "pattern": {"axis": "x", "at_m": [0.45], "half_length_m": 0.05}}, box, "s")
    assert [s.name for s in at] == ["s_1"]


def test_nearest_line_gives_one_node_per_station(box) -> None:
    spec = {"coupling": "nodal", "node_set": "z0", "exclude_node_sets": ["x0", "x1"],
            "line": {"axis": "x", "at": [0.075, "min"]}}
    (head,) = _points(spec, box)
    x = box.nodes[head.nodes, 0]
    assert np.unique(np.round(x, 9)).size == x.size  # one node per x station
    assert x.size == 59  # 61 stations of hex20 nodes, both end faces excluded
    assert np.all(np.abs(box.nodes[head.nodes, 1] - 0.075) < 1e-12)
    assert head.n_dof == 3 * 59


def test_near_point(box) -> None:
    (toe,) = _points({"coupling": "rbe2", "near_m": {"point": [0.0, 0.0, 0.0], "radius": 0.06}}, box)
    assert np.all(np.linalg.norm(box.nodes[toe.nodes], axis=1) <= 0.06)
    assert toe.nodes.size >= 3


def test_empty_selection_names_the_point_and_selector(box) -> None:
    with pytest.raises(InputError, match=r"test.toml: \[interfaces.points.p\]: interface 'p' selects no node"):
        _points({"coupling": "rbe3", "z_m": 0.5}, box)


def test_bad_fields_are_named(box) -> None:
    with pytest.raises(InputError, match="unknown field\\(s\\) colour"):
        _points({"coupling": "rbe3", "colour": "red"}, box)
    with pytest.raises(InputError, match="coupling = 'glue'; valid: rbe2, rbe3, nodal"):
        _points({"coupling": "glue"}, box)
    with pytest.raises(InputError, match="node set 'surface' does not exist"):
        _points({"coupling": "rbe3", "node_set": "surface"}, box)
    with pytest.raises(InputError, match="z_m = 'top'; valid: a number, 'min', 'max'"):
        _points({"coupling": "rbe3", "z_m": "top"}, box)


def test_reference_mid_is_halfway_between_the_extremes(box) -> None:
    """``"mid"`` refers an rbe3 patch to the middle of its extent whatever its weights (the
    B 70 seat: the seat centre, not the area centroid of a floor that widens to one side)."""
    X = box.nodes
    spec = {"coupling": "rbe3", "z_m": "max", "x_m": [0.2, 0.5], "weights": "area"}
    heavier_left = lambda sel: np.where(X[sel, 0] < 0.3, 5.0, 1.0)
    (cen,) = select_points("p", spec, X, box.node_sets, area_weights=heavier_left)
    (mid,) = select_points("p", {**spec, "reference_m": ["mid", "centroid", "max"]}, X, box.node_sets,
                           area_weights=heavier_left)
    assert cen.reference[0] < 0.35 - 1e-2  # the centroid follows the weights
    assert mid.reference == pytest.approx([0.35, cen.reference[1], 0.17], abs=1e-12)
    assert mid.weights == pytest.approx(cen.weights, abs=0)  # only the reference point differs
    with pytest.raises(InputError, match=r"reference_m\[0\] = 'middle'; valid: a number, 'centroid', 'min', 'max', 'mid'"):
        _points({**spec, "weights": "uniform", "reference_m": ["middle", 0.0, 0.0]}, box)


def test_sets_and_selection(box) -> None:
    raw = {"interfaces": {
        "sets": {"ends": ["a", "b"]},
        "points": {"a": {"coupling": "rbe3", "node_set": "x0"}, "b": {"coupling": "rbe3", "node_set": "x1"},
                   "c": {"coupling": "rbe2", "x_m": 0.75}},
    }}
    names = [i.name for i in interfaces_from_recipe(raw, "ends", box.nodes, box.node_sets, "r.toml")]
    assert names == ["a", "b"]
    names = [i.name for i in interfaces_from_recipe(raw, "ends,c", box.nodes, box.node_sets, "r.toml")]
    assert names == ["a", "b", "c"]
    with pytest.raises(InputError, match="unknown interface set or point 'seats'; valid: a, b, c, ends"):
        interfaces_from_recipe(raw, "seats", box.nodes, box.node_sets, "r.toml")
    with pytest.raises(InputError, match="no \\[interfaces.points\\] table"):
        interfaces_from_recipe({}, "ends", box.nodes, box.node_sets, "r.toml")


def test_rbe3_area_weights_put_the_reference_at_the_face_centroid() -> None:
    """On a graded (non-uniform) rail end-face mesh, area weights give the section centroid;
    uniform weights give the node average, which is biased towards the finely meshed fillets."""
    from cadfem.geometry.rail_profiles import rail_profile
    from cadfem.geometry.section import section_properties
    from cadfem.mesh.extrude import extrude_profile
    from cadfem.reduce.component import tributary_areas

    profile = rail_profile("60E2").segments
    mesh = extrude_profile(profile, 0.1, 0.02, layer_length=0.1, order=2)
    sec = section_properties(profile)
    spec = {"coupling": "rbe3", "node_set": "end_x0"}
    area, = select_points("end", spec, mesh.nodes, mesh.node_sets,
                          area_weights=lambda sel: tributary_areas(mesh, sel))
    uniform, = select_points("end", {**spec, "weights": "uniform"}, mesh.nodes, mesh.node_sets)
    centroid = np.array([0.0, sec.centroid_y_m, sec.centroid_z_m])
    assert np.abs(area.reference - centroid).max() < 1e-6
    assert np.abs(uniform.reference - centroid).max() > 1e-4  # the bias the weights remove
    # the weights are the tributary areas: they sum to the section area
    w = tributary_areas(mesh, area.nodes)
    assert w.sum() == pytest.approx(sec.area_m2, rel=1e-6)


def test_area_weights_on_a_line_are_refused_when_asked_for(box) -> None:
    spec = {"coupling": "rbe3", "node_set": "x0", "line": {"axis": "y", "at": ["min", "min"]},
            "weights": "area"}
    with pytest.raises(InputError, match="complete boundary faces"):
        select_points("edge", spec, box.nodes, box.node_sets, area_weights=lambda sel: None)
