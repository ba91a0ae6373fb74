"""Shared fixtures of the lab-test and track tests: frozen component results and coarse rail bodies."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

COMPONENT_RESULTS = Path(__file__).parent / "data" / "component_results"
#: coarse lab-test rail bodies: hex20, 60 mm layers (the production bodies use 30 mm)
COARSE = ("--layer", "60")


@pytest.fixture(scope="session")
def coarse_lab_body(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The rbe2 rail seat (a rigid foot underside)."""
    from mbs.analyses.labtest import lab_rail_body

    return lab_rail_body(tmp_path_factory.mktemp("bodies"), extra=COARSE)


@pytest.fixture(scope="session")
def coarse_strip_body(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The foot underside as 4 strips (the flange free to bend)."""
    from mbs.analyses.labtest import STRIP_BODY_ARGS, lab_rail_body

    return lab_rail_body(tmp_path_factory.mktemp("bodies"), extra=(*STRIP_BODY_ARGS, *COARSE))


@pytest.fixture()
def fake_lab_body(coarse_lab_body: Path, coarse_strip_body: Path) -> Callable[..., Path]:
    """Stands in for mbs.analyses.labtest.lab_rail_body: the coarse body of the asked variant."""
    def make(cache: Path | None = None, recipe: Path | None = None, extra: tuple[str, ...] = ()) -> Path:
        return coarse_strip_body if "labtest_strips" in extra else coarse_lab_body
    return make


@pytest.fixture(autouse=True)
def frozen_components(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MBS_COMPONENT_RESULTS", str(COMPONENT_RESULTS))
