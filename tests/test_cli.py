"""CLI contract of the rail stages (coarse meshes; the production-mesh validation is in test_validate_rail.py)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import pipeline

COARSE = ["--length", "0.4", "--size", "14", "--layer", "50"]


def run_cli(*argv: str) -> int:
    return pipeline.main(list(argv))


def test_help_lists_stages(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        run_cli("--help")
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for stage in ("mesh", "modal", "validate", "run"):
        assert stage in out


def test_mesh_rail_contract(tmp_path: Path) -> None:
    assert run_cli("mesh", "rail", *COARSE, "--out", str(tmp_path)) == 0
    for name in ("rail.msh", "rail.vtu", "rail.mesh.json"):
        assert (tmp_path / name).is_file()
    summary = json.loads((tmp_path / "rail.mesh.json").read_text())
    for key in ("n_nodes", "n_elements", "element_type", "volume_m3", "mass_kg", "min_scaled_jacobian"):
        assert key in summary
    assert summary["element_type"] == "hexahedron20"
    sec = summary["section"]
    # the mesh volume is the CAD area times the length (hex20 boundary nodes lie on the arcs)
    assert summary["volume_m3"] == pytest.approx(sec["area_m2"] * 0.4, rel=2e-4)
    assert summary["mass_kg"] == pytest.approx(7850.0 * summary["volume_m3"], rel=1e-12)
    assert summary["min_scaled_jacobian"] >= 0.2
    # leftover temporary files would mean a non-atomic write
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


def test_mesh_hex8_and_profile_option(tmp_path: Path) -> None:
    assert run_cli("mesh", "rail", *COARSE, "--order", "1", "--profile", "60E1", "--out", str(tmp_path)) == 0
    summary = json.loads((tmp_path / "rail.mesh.json").read_text())
    assert summary["element_type"] == "hexahedron"
    assert summary["geometry"]["profile"] == "60E1"


def test_modal_rail_contract(tmp_path: Path) -> None:
    assert run_cli("modal", "rail", *COARSE, "--modes", "12", "--out", str(tmp_path)) == 0
    summary = json.loads((tmp_path / "rail.modal.json").read_text())
    assert summary["n_dof"] > 0
    modes = summary["modes"]
    assert len(modes) == 12
    assert [m["index"] for m in modes] == list(range(1, 13))
    kinds = [m["kind"] for m in modes]
    assert kinds[:6] == ["rigid"] * 6 and "rigid" not in kinds[6:]
    freqs = np.array([m["frequency_hz"] for m in modes])
    assert np.all(np.diff(freqs) >= 0)
    assert max(m["residual"] for m in modes[6:]) < 1e-6
    assert (tmp_path / "rail.modes.vtu").is_file()


def test_validate_rail_contract_and_calibration(tmp_path: Path) -> None:
    assert run_cli("validate", "rail", "--size", "20", "--layer", "150", "--calibrate", "--out", str(tmp_path)) == 0
    result = json.loads((tmp_path / "rail.validate.json").read_text())
    rows = result["rows"]
    assert {(r["direction"], r["mode"]) for r in rows} == {
        (d, m) for d in ("vertical", "lateral") for m in (1, 2, 3, 4)
    }
    for r in rows:
        assert r["error_pct"] == pytest.approx(100 * (r["computed_hz"] - r["measured_hz"]) / r["measured_hz"])
    errors = np.abs([r["error_pct"] for r in rows])
    assert result["mean_abs_error_pct"] == pytest.approx(errors.mean())
    assert result["max_abs_error_pct"] == pytest.approx(errors.max())
    assert "calibrated_E_Pa" in result
    # the fit minimizes the sum of squared relative errors: that sum can only go down
    before = sum(r["error_pct"] ** 2 for r in rows)
    after = sum(r["error_pct"] ** 2 for r in result["calibrated_rows"])
    assert after <= before
    scale = (result["calibrated_E_Pa"] / result["E_Pa"]) ** 0.5
    for r, c in zip(rows, result["calibrated_rows"]):
        assert c["computed_hz"] == pytest.approx(r["computed_hz"] * scale, rel=1e-12)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["mesh", "sleeperX"], "valid components"),
        (["mesh", "rail", "--profile", "49E1"], "60E1"),
    ],
)
def test_bad_names_list_valid_ones(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    assert run_cli(*argv, "--out", str(tmp_path)) == 2
    assert message in capsys.readouterr().err


def test_out_that_is_a_file_is_refused_before_any_work(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--out`` naming an existing file: a clear error (exit 2), the file untouched, nothing written."""
    f = tmp_path / "results"
    f.write_text("keep me")
    assert run_cli("creep", "--normal-force-kN", "100", "--creepage-x", "0.001", "--creepage-y", "0",
                   "--spin", "0", "--out", str(f)) == 2
    assert "is a file, not a folder" in capsys.readouterr().err
    assert f.read_text() == "keep me" and sorted(p.name for p in tmp_path.iterdir()) == ["results"]


@pytest.mark.parametrize(
    "field, value, message",
    [("nu", "0.5", "nu"), ("E_Pa", "0.0", "E_Pa"), ("E_Pa", "-1e9", "E_Pa")],
)
def test_bad_material_in_recipe(tmp_path: Path, capsys: pytest.CaptureFixture[str], field: str, value: str, message: str) -> None:
    from cadfem.recipe import RECIPE_DIR

    text = (RECIPE_DIR / "rail_60E2.toml").read_text()
    lines = [f"{field} = {value}" if line.startswith(f"{field} ") else line for line in text.splitlines()]
    recipe = tmp_path / "bad.toml"
    recipe.write_text("\n".join(lines))
    assert run_cli("mesh", "rail", "--recipe", str(recipe), "--out", str(tmp_path / "o")) == 2
    err = capsys.readouterr().err
    assert message in err and "bad.toml" in err
    assert not (tmp_path / "o" / "rail.mesh.json").exists()


def test_size_out_of_range_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        run_cli("mesh", "rail", "--size", "0.008")
    assert "--size" in capsys.readouterr().err


def test_modal_refuses_tetra_mesh(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import meshio

    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    path = tmp_path / "tet.vtu"
    meshio.write(path, meshio.Mesh(points, [("tetra", np.array([[0, 1, 2, 3]]))]))
    assert run_cli("modal", "rail", "--mesh", str(path), "--out", str(tmp_path)) == 2
    assert "tetra" in capsys.readouterr().err


def test_modal_refuses_inverted_element(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from cadfem.mesh.io import write_mesh
    from cadfem.mesh.model import HexMesh
    from cadfem.mesh.structured import box_mesh

    mesh = box_mesh((0.3, 0.05, 0.05), (6, 2, 2), order=1)
    elements = mesh.elements.copy()
    elements[4] = elements[4][[4, 5, 6, 7, 0, 1, 2, 3]]  # mirror element 4 through its mid-plane
    path = tmp_path / "inverted.vtu"
    write_mesh(HexMesh(mesh.nodes, elements), path)
    assert run_cli("modal", "rail", "--mesh", str(path), "--out", str(tmp_path)) == 2
    err = capsys.readouterr().err
    assert "inverted" in err and re.search(r"element \(value\) 4 \(", err), err
    assert not (tmp_path / "rail.modal.json").exists()
