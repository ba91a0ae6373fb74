"""The ``--components DIR`` option of the bench scripts: frozen component results (the clamp and
guide-plate analyses' JSON, e.g. tests/data/component_results) instead of running the analyses."""

from __future__ import annotations

import argparse
import os
from pathlib import Path


def add_components_arg(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--components", type=Path, default=None, help="folder of frozen component results")


def use_components(folder: Path | None) -> None:
    """Point ``MBS_COMPONENT_RESULTS`` at ``folder`` (None: leave the analyses to run or the cache)."""
    if folder is not None:
        os.environ["MBS_COMPONENT_RESULTS"] = str(Path(folder).resolve())
