"""Shared fixtures of the lab-test and track tests: frozen component results and a coarse rail body."""

from __future__ import annotations

from pathlib import Path

import pytest

COMPONENT_RESULTS = Path(__file__).parent / "data" / "component_results"
#: a coarse lab-test rail body: hex20, 60 mm layers (the production body uses 30 mm)
COARSE = ("--layer", "60")


@pytest.fixture(scope="session")
def coarse_lab_body(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from mbs.analyses.labtest import lab_rail_body

    return lab_rail_body(tmp_path_factory.mktemp("bodies"), extra=COARSE)


@pytest.fixture(autouse=True)
def frozen_components(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MBS_COMPONENT_RESULTS", str(COMPONENT_RESULTS))
