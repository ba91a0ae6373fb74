"""The track-with-sleepers recipe (``mbs/track/recipes/track_sleepers.toml``): read, validate, override.

It holds the sleepers (model, rail cant, rigid half-sleeper mass and height), the ballast
(vertical bedding, the lateral resistance unloaded and loaded, the fixed-point iterations) and the
Prud'homme load case, each with its source in a comment. ``overrides`` set any value by its dotted
key (``ballast.vertical_N_per_m = 80e6``), as ``--set sleepers.KEY=VALUE`` and the sweeps'
``sleepers.KEY`` parameters do.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from cadfem.errors import InputError
from mbs.track.recipe import (
    RECIPES_DIR,
    apply_overrides,
    check_numbers,
    check_tables,
    described,
    read_toml,
)

SLEEPER_RECIPE = RECIPES_DIR / "track_sleepers.toml"
#: the sleeper models of ``[sleeper] model`` (mbs/track/sleepers.py)
SLEEPER_MODELS = ("rigid", "flexible")

#: (section, key) -> inclusive (lower, upper) bounds of the recipe's numbers (SI)
BOUNDS: dict[tuple[str, str], tuple[float, float]] = {
    ("sleeper", "mass_kg"): (1.0, 2000.0),
    ("sleeper", "height_m"): (0.05, 0.5),
    ("ballast", "vertical_N_per_m"): (1e5, 1e10),
    ("ballast", "length_m"): (0.1, 3.0),
    ("ballast", "width_m"): (0.05, 1.0),
    ("ballast", "lateral_unloaded_N_per_m"): (1e5, 1e10),
    ("ballast", "lateral_loaded_N_per_m"): (1e5, 1e10),
    ("ballast", "iterations"): (1, 50),
    ("prudhomme", "axle_load_N"): (1e3, 1e6),
    ("prudhomme", "alpha"): (0.0, 2.0),
    ("prudhomme", "length_m"): (0.1, 20.0),
    ("prudhomme", "wheelbase_m"): (0.5, 20.0),
}
INTEGER_KEYS = frozenset({("ballast", "iterations")})
#: the rail inclinations 1:N accepted (besides 0, upright)
CANT_RANGE = (5.0, 1000.0)
#: a loaded sleeper's lateral resistance may be at most this multiple of the unloaded one
MAX_LOAD_FACTOR = 10.0


def validate_sleeper_recipe(data: Mapping[str, Any], where: str) -> None:
    """Refuse a track-with-sleepers recipe with a missing, mistyped or unphysical value, naming
    the file, the table and the key."""
    check_tables(data, ("sleeper", "ballast", "prudhomme"), where)
    check_numbers(data, BOUNDS, where, INTEGER_KEYS)
    sl, bal = data["sleeper"], data["ballast"]
    model = sl.get("model", "rigid")
    if model not in SLEEPER_MODELS:
        raise InputError(f"{where}: [sleeper] model = {model!r}; valid: {', '.join(SLEEPER_MODELS)}")
    cant = sl.get("rail_cant_1_in", 0.0)
    lo, hi = CANT_RANGE
    if isinstance(cant, bool) or not isinstance(cant, (int, float)) or not (cant == 0 or lo <= cant <= hi):
        raise InputError(f"{where}: [sleeper] rail_cant_1_in = {cant!r}: give 0 (upright) or N in {lo:g}..{hi:g} (1:N)")
    inertia = sl.get("inertia_kg_m2")
    if (not isinstance(inertia, list) or len(inertia) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0
                       for v in inertia)):
        raise InputError(f"{where}: [sleeper] inertia_kg_m2 = {inertia!r}: give three positive numbers [kg m2]")
    k_un, k_lo = bal["lateral_unloaded_N_per_m"], bal["lateral_loaded_N_per_m"]
    if not k_un <= k_lo <= MAX_LOAD_FACTOR * k_un:
        raise InputError(f"{where}: [ballast] lateral_loaded_N_per_m = {k_lo:g} must lie between "
                         f"lateral_unloaded_N_per_m = {k_un:g} and {MAX_LOAD_FACTOR:g} times it")


def load_sleeper_recipe(path: Path | str | None = None, overrides: Mapping[str, Any] | None = None
                        ) -> dict[str, Any]:
    """The validated tables of a track-with-sleepers recipe (default
    mbs/track/recipes/track_sleepers.toml), with ``overrides`` (dotted keys -> values) applied."""
    p = Path(path) if path is not None else SLEEPER_RECIPE
    data = apply_overrides(read_toml(p, "track recipe"), overrides, p)
    validate_sleeper_recipe(data, described(p, overrides))
    return data
