"""Seat layout of a long rail section: the rail body recipe of another seat spacing and where
the two wheels stand (mbs/analyses/track_section.py, docs/fastening.md "Other seat layouts").

The study's section is rail_long.toml: 21 seats at 0.6 m. Another spacing s is a copy of that
recipe with every seat, strip and head patch moved (:func:`spacing_recipe`); another number of
seats cuts the rail (``reduce --length``). The wheels stand above the middle seat +- k, the
wheelbase 2 k s nearest to the one asked (:func:`wheel_offset`).
"""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

from cadfem.atomic import atomic_path
from cadfem.errors import InputError
from mbs.scenario.body_files import default_cache_dir
from mbs.track.recipe import RECIPES_DIR

LONG_RECIPE = RECIPES_DIR / "rail_long.toml"
#: the study's section (rail_long.toml): 21 seats at 0.6 m
N_SEATS = 21
SEAT_SPACING_M = 0.6
#: accepted numbers of seats and seat spacings [m] of other sections; one body of the whole rail
#: (about 0.9 GB per metre of rail to make) stops at SEATS_RANGE, a rail of cells (one cell body,
#: sparse statics: about 3 MB and 0.04 s per seat, docs/benchmarks.md) at CELL_SEATS_MAX: 1 km at
#: the 0.4 m spacing, 1.5 km at 0.6 m
SEATS_RANGE = (5, 61)
CELL_SEATS_MAX = 2500
SPACING_RANGE_M = (0.4, 1.0)
#: the assumed bogie wheelbase [m] (``wheelbase_m`` sets another); the wheels stand above seats
#: (see the module docstring)
BOGIE_WHEELBASE_M = 2.5
WHEELBASE_RANGE_M = (0.5, 10.0)
#: the wheels stand above the middle seat +- this many seats at 0.6 m (1.2 m each side)
WHEEL_OFFSET_SEATS = 2
#: rail_long.toml's lines that set the seat layout (each must occur as written: checked)
_PATTERN = 'pattern = { axis = "x", first_m = 0.3, step_m = 0.6, half_length_m = 0.1 }'
_N_PATTERNS = 6  # seat, strip_a .. strip_d, head


def wheel_offset(spacing_m: float, wheelbase_m: float = BOGIE_WHEELBASE_M) -> int:
    """Seats between the middle seat and each wheel: the wheelbase 2 k s nearest to ``wheelbase_m``
    (ties to the longer), at least one seat."""
    return max(1, math.floor(wheelbase_m / (2.0 * spacing_m) + 0.5))


def spacing_recipe(spacing_m: float, folder: Path | None = None) -> Path:
    """The rail body recipe of 21 seats at ``spacing_m`` [m]: rail_long.toml itself at 0.6 m, else
    a copy with the length 21 s, every seat, strip and head patch at s/2 + k s, one element long
    (half length s / 6) in layers of s / 3 (three elements per bay, as at 0.6 m), written once
    into ``folder`` (default: the body cache) and checked by reading it back."""
    lo, hi = SPACING_RANGE_M
    if not (math.isfinite(spacing_m) and lo <= spacing_m <= hi):
        raise InputError(f"seat spacing {spacing_m * 1e3:g} mm is outside {lo * 1e3:g}..{hi * 1e3:g} mm")
    if abs(spacing_m - SEAT_SPACING_M) < 1e-12:
        return LONG_RECIPE
    s = spacing_m
    text = LONG_RECIPE.read_text()
    fixed = {"length_m = 12.6": f"length_m = {N_SEATS * s!r}", "layer_m = 0.2": f"layer_m = {s / 3.0!r}",
             _PATTERN: f'pattern = {{ axis = "x", first_m = {s / 2.0!r}, step_m = {s!r}, half_length_m = {s / 6.0!r} }}'}
    for old, new in fixed.items():
        n = len(re.findall(rf"^{re.escape(old)}$", text, flags=re.MULTILINE))
        if n != (_N_PATTERNS if old == _PATTERN else 1):
            raise InputError(f"{LONG_RECIPE}: expected the line {old!r} ({n} found); the seat spacing cannot be set")
        text = re.sub(rf"^{re.escape(old)}$", lambda _m, new=new: new, text, flags=re.MULTILINE)
    text = (f"# {LONG_RECIPE.name} with the rail seats {s * 1e3:g} mm apart (written by "
            "mbs.track.rail_layout.spacing_recipe; the descriptions below are the original's)\n" + text)
    rec = tomllib.loads(text)
    pats = [p["pattern"] for p in rec["interfaces"]["points"].values() if "pattern" in p]
    if not (rec["geometry"]["length_m"] == N_SEATS * s and rec["mesh"]["layer_m"] == s / 3.0 and len(pats) == _N_PATTERNS
            and all((p["first_m"], p["step_m"], p["half_length_m"]) == (s / 2.0, s, s / 6.0) for p in pats)):
        raise InputError(f"{LONG_RECIPE}: the seat spacing {s * 1e3:g} mm did not reach every seat pattern")
    return write_recipe(text, f"rail_long_spacing_{s * 1e3:g}mm.toml", folder)


def write_recipe(text: str, name: str, folder: Path | None = None) -> Path:
    """A derived body recipe ``name`` with ``text`` in ``folder`` (default: the body cache), written
    (atomically) only where it is missing or differs, so that its body's cache entry stays."""
    folder = Path(folder) if folder is not None else default_cache_dir()
    path = folder / name
    if not path.is_file() or path.read_text() != text:
        with atomic_path(path) as tmp:
            tmp.write_text(text)
    return path
