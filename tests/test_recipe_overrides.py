"""Recipe values set per run (``--set``) and swept (``--param fastening.SECTION.KEY=...``), and the
track-with-sleepers recipe's validation: bad values are refused naming the file, table and key;
an override reaches the solve (the guide-plate gap) and its default value changes nothing."""

from __future__ import annotations

import json

import pytest
from test_labtest_common import (  # noqa: F401
    coarse_lab_body,
    coarse_strip_body,
    fake_lab_body,
    frozen_components,
)

from cadfem.errors import InputError
from mbs.track.sleeper_recipe import SLEEPER_RECIPE, load_sleeper_recipe

BASE = {"category": "C", "clamp": "skl21", "pad": "zw700"}


def _recipe_with(tmp_path, old: str, new: str):
    text = SLEEPER_RECIPE.read_text()
    assert old in text
    p = tmp_path / "track_sleepers.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def test_sleeper_recipe_reads_and_overrides():
    rec = load_sleeper_recipe()
    assert rec["ballast"]["lateral_unloaded_N_per_m"] == pytest.approx(21.3e6)
    over = load_sleeper_recipe(overrides={"ballast.vertical_N_per_m": "80e6", "sleeper.model": "flexible"})
    assert over["ballast"]["vertical_N_per_m"] == 80e6 and over["sleeper"]["model"] == "flexible"
    assert load_sleeper_recipe()["ballast"]["vertical_N_per_m"] == rec["ballast"]["vertical_N_per_m"]  # a copy


@pytest.mark.parametrize("old, new, words", [
    ("vertical_N_per_m = 60.0e6", "", ["[ballast] vertical_N_per_m is missing"]),
    ("vertical_N_per_m = 60.0e6", 'vertical_N_per_m = "stiff"', ["[ballast] vertical_N_per_m", "must be a number"]),
    ("vertical_N_per_m = 60.0e6", "vertical_N_per_m = 60.0", ["[ballast] vertical_N_per_m", "physical range"]),
    ("iterations = 6", "iterations = 2.5", ["[ballast] iterations", "whole number"]),
    ('model = "rigid"', 'model = "wooden"', ["[sleeper] model", "rigid, flexible"]),
    ("rail_cant_1_in = 40.0", "rail_cant_1_in = 2.0", ["[sleeper] rail_cant_1_in", "5..1000"]),
    ("inertia_kg_m2 = [20.0, 1.0, 20.0]", "inertia_kg_m2 = [20.0, 1.0]", ["[sleeper] inertia_kg_m2", "three"]),
    ("lateral_loaded_N_per_m = 40.0e6", "lateral_loaded_N_per_m = 10.0e6",
     ["[ballast] lateral_loaded_N_per_m", "lateral_unloaded_N_per_m"]),
    ("[prudhomme]", "[load]", ["missing table [prudhomme]"]),
    ("[prudhomme]", "[prudhomme", ["not valid TOML"]),
])
def test_bad_sleeper_recipe_names_the_value(tmp_path, old, new, words):
    p = _recipe_with(tmp_path, old, new)
    with pytest.raises(InputError) as exc:
        load_sleeper_recipe(p)
    msg = str(exc.value)
    assert str(p) in msg
    for w in words:
        assert w in msg


@pytest.mark.parametrize("overrides, words", [
    ({"ballast.stiffness": 1.0}, ["ballast.stiffness", "no such key", "vertical_N_per_m"]),
    ({"rails.gauge": 1.0}, ["[rails] is not a table", "ballast"]),
    ({"ballast": 1.0}, ["SECTION.KEY"]),
    ({"ballast.width_m": "-1"}, ["(set: ballast.width_m)", "[ballast] width_m", "physical range"]),
])
def test_bad_override_names_the_key(overrides, words):
    with pytest.raises(InputError) as exc:
        load_sleeper_recipe(overrides=overrides)
    for w in words:
        assert w in str(exc.value)


def test_a_table_cannot_be_overridden_by_a_value():
    from mbs.track.recipe import load_fastening_recipe

    with pytest.raises(InputError, match="no such key"):
        load_fastening_recipe(overrides={"clamps.skl14": 1.0})


@pytest.mark.parametrize("items, words", [
    (["guide_plate.gap_m=0.001"], ["RECIPE.SECTION.KEY=VALUE", "fastening"]),
    (["fastening.guide_plate.gap_m"], ["RECIPE.SECTION.KEY=VALUE"]),
    (["sleepers.ballast.width_m=0.3"], ["fastening"]),
])
def test_set_option_grammar(items, words):
    from mbs.analyses.options import set_options

    with pytest.raises(InputError) as exc:
        set_options(items, ("fastening",))
    for w in words:
        assert w in str(exc.value)
    assert set_options(["fastening.guide_plate.gap_m = 0.001"], ("fastening",)) == {
        "fastening.guide_plate.gap_m": "0.001"}


def test_unknown_case_key_lists_the_recipe_prefix():
    from mbs.analyses.labtest import sweep_case

    with pytest.raises(InputError) as exc:
        sweep_case({**BASE, "sleepers.ballast.width_m": "0.3"})
    assert "sleepers.ballast.width_m" in str(exc.value) and "fastening.SECTION.KEY" in str(exc.value)
    with pytest.raises(InputError, match="guide_plate.gapx"):
        sweep_case({**BASE, "fastening.guide_plate.gapx": "0.001"})


def test_guide_plate_gap_reaches_the_solve(fake_lab_body, monkeypatch):  # noqa: F811
    """The component lateral model (guide plates with gaps, pad shear, clamps): with no gap the
    field-side plates bear at once; with a gap wider than the foot moves they stay open and carry
    nothing. A wider gap leaves more of the load to the pad and clamps: the head moves more. The
    recipe's own value set as an override gives exactly the default run."""
    from mbs.analyses import labtest
    from mbs.track.recipe import load_fastening_recipe

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    gap0 = load_fastening_recipe().number("guide_plate", "gap_m")
    runs = {g: labtest.run_labtest(labtest.input_from_options({**BASE, "fastening.guide_plate.gap_m": str(g)}))
            for g in (0.0, gap0, 2e-3)}
    default = labtest.run_labtest(labtest.input_from_options(BASE))
    assert runs[gap0]["rail_head_lateral_mm"] == default["rail_head_lateral_mm"]
    assert default["fastening"]["recipe_overrides"] == {}
    assert runs[2e-3]["fastening"]["recipe_overrides"] == {"guide_plate.gap_m": 2e-3}
    head = [runs[g]["rail_head_lateral_mm"] for g in (0.0, gap0, 2e-3)]
    assert head[0] < head[1] < head[2]
    closed = runs[0.0]["guide_plate_contact"]["guide_plate_field+"]
    assert closed["closed"] and runs[0.0]["element_forces"]["guide_plates_N"]["guide_plate_field+"] > 0.0
    wide = runs[2e-3]
    assert not any(c["closed"] for c in wide["guide_plate_contact"].values())
    assert all(f == 0.0 for f in wide["element_forces"]["guide_plates_N"].values())
    assert wide["rail_foot_lateral_mm"] < 2.0


def test_cli_set_and_sweep_param(fake_lab_body, monkeypatch, tmp_path):  # noqa: F811
    """``labtest --set`` and ``sweep labtest --param fastening...`` give the same case."""
    import pipeline
    from mbs.analyses import labtest

    monkeypatch.setattr(labtest, "lab_rail_body", fake_lab_body)
    args = ["--category", "C", "--clamp", "skl21", "--pad", "zw700"]
    assert pipeline.main(["labtest", *args, "--set", "fastening.guide_plate.gap_m=0.001",
                          "--out", str(tmp_path / "one")]) == 0
    one = json.loads((tmp_path / "one" / "labtest-C-skl21-zw700.json").read_text())
    assert one["fastening"]["recipe_overrides"] == {"guide_plate.gap_m": 0.001}
    out = labtest.sweep_case({**BASE, "fastening.guide_plate.gap_m": "0.001"})
    assert out["rail_head_lateral_mm"] == one["rail_head_lateral_mm"]
    assert pipeline.main(["labtest", *args, "--set", "fastening.guide_plate.gap_m=0.5",
                          "--out", str(tmp_path / "bad")]) == 2
    assert not (tmp_path / "bad" / "labtest-C-skl21-zw700.json").exists()
