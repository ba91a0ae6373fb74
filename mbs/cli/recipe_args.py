"""The CLI's ``--set RECIPE.SECTION.KEY=VALUE`` option: any recipe value of a stage set for one run
(the same keys the parameter sweeps vary; mbs/analyses/options.py RECIPE_PREFIXES)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence


def add_set_arg(parser: argparse.ArgumentParser, prefixes: Sequence[str]) -> None:
    """Add the repeatable ``--set`` option for the recipes ``prefixes`` (e.g. fastening, sleepers)."""
    from mbs.analyses.options import RECIPE_PREFIXES

    recipes = "; ".join(f"{p}.SECTION.KEY: {RECIPE_PREFIXES[p]}" for p in prefixes)
    parser.add_argument("--set", action="append", default=None, metavar="RECIPE.SECTION.KEY=VALUE",
                        help=f"set a recipe value for this run, in its SI unit (repeatable; {recipes}); "
                             "e.g. fastening.guide_plate.gap_m=0.001")
