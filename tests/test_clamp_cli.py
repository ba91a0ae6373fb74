"""CLI contract of the clamp stages (coarse meshes): mesh skl14|skl21|skl28, preload and
clamp-stiffness, and their refusals."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pipeline

COARSE = ["--layer", "15"]


def test_stages_are_listed(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        pipeline.main(["--help"])
    out = capsys.readouterr().out
    assert "preload" in out and "clamp-stiffness" in out


@pytest.mark.parametrize("name", ["skl14", "skl21", "skl28"])
def test_mesh_clamp_contract(tmp_path: Path, name: str) -> None:
    assert pipeline.main(["mesh", name, "--layer", "8", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / f"{name}.mesh.json").read_text())
    for key in ("n_nodes", "n_elements", "element_type", "volume_m3", "mass_kg", "surface_area_m2",
                "min_scaled_jacobian"):
        assert key in summary
    assert summary["element_type"] == "hexahedron20"
    assert summary["mass_kg"] == pytest.approx(7850.0 * summary["volume_m3"], rel=1e-12)
    assert (tmp_path / f"{name}.vtu").is_file()


def test_preload_contract(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["preload", "--clamp", "skl14", "--deflection-mm", "12", "--linear", *COARSE,
            "--curve-step-mm", "5", "--out", str(tmp_path)]
    assert pipeline.main(argv) == 0
    out = capsys.readouterr().out
    assert "rail-seat force" in out
    s = json.loads((tmp_path / "skl14.preload.json").read_text())
    for key in ("toe_forces_N", "clamp_force_N", "rail_seat_force_N", "middle_bend_mm",
                "max_von_mises_Pa", "curve"):
        assert key in s
    assert len(s["toe_forces_N"]) == 2
    assert s["clamp_force_N"] == pytest.approx(sum(s["toe_forces_N"]), rel=1e-12)
    assert s["rail_seat_force_N"] == pytest.approx(2 * s["clamp_force_N"], rel=1e-12)
    # middle_bend_mm is the installation deflection (the washer's travel); the apex node itself
    # lags behind by the washer contact's penetration, bounded by the augmented-Lagrange
    # tolerance of the recipe (1e-6 m = 1e-3 mm)
    assert s["middle_bend_mm"] == pytest.approx(12.0, rel=1e-9)
    assert 0.0 <= s["washer_penetration_mm"] <= 1e-3
    assert s["middle_bend_node_mm"] <= 12.0 and s["middle_bend_node_mm"] == pytest.approx(12.0, abs=1e-3)
    assert [p["deflection_mm"] for p in s["curve"]] == pytest.approx([0.0, 5.0, 10.0, 12.0, 15.0])
    forces = [p["clamp_force_N"] for p in s["curve"]]
    assert forces[0] == 0.0 and forces == sorted(forces) and forces[1] > 0
    assert s["curve"][3]["clamp_force_N"] == pytest.approx(s["clamp_force_N"], rel=1e-12)
    assert s["kinematics"] == "linear"
    assert s["study"]["table11_rail_seat_force_N"] == 17.61e3
    assert (tmp_path / "skl14.preload.vtu").is_file()
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


def test_clamp_stiffness_contract(tmp_path: Path) -> None:
    argv = ["clamp-stiffness", "--clamp", "skl14", "--direction", "longitudinal", "--linear", *COARSE,
            "--displacements-mm", "0.5,1.0", "--out", str(tmp_path)]
    assert pipeline.main(argv) == 0
    s = json.loads((tmp_path / "skl14.stiffness.json").read_text())
    assert s["direction"] == "longitudinal"
    assert s["stiffness_N_per_m"] > 0
    assert [p["displacement_mm"] for p in s["points"]] == pytest.approx([0.5, 1.0])
    k = [p["rail_seat_force_N"] / (p["displacement_mm"] * 1e-3) for p in s["points"]]
    assert k == pytest.approx([s["stiffness_N_per_m"]] * 2, rel=1e-6)
    assert s["study"]["table2_stiffness_N_per_m"] == 1.7e6


@pytest.mark.parametrize("argv, message", [
    (["preload", "--clamp", "rail"], "is a rail, not a tension clamp"),
    (["preload", "--clamp", "skl99"], "unknown component 'skl99'"),
    (["preload", "--clamp", "skl14", "--deflection-mm", "-3"], "--deflection-mm must be within 0..50 mm"),
    (["clamp-stiffness", "--clamp", "skl14", "--displacements-mm", "1,0.5"], "increasing positive values"),
])
def test_bad_clamp_options_are_refused(argv: list[str], message: str, tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    assert pipeline.main([*argv, "--out", str(tmp_path)]) == 2
    assert message in capsys.readouterr().err
