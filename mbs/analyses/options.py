"""Options of the analyses' CLI stages and sweep cases: the values as typed (strings, option names
without dashes, kN/mm and kN) checked and converted to SI, in one place for the lab test, the long
rail and the track with sleepers."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from cadfem.errors import InputError
from mbs.track.recipe import (
    DEFAULT_RECIPE,
    REPO_ROOT,
    FasteningRecipe,
    load_fastening_recipe,
    parse_value,
)
from mbs.track.sleeper_recipe import SLEEPER_RECIPE

#: accepted range of the factor on the pad's vertical stiffness
PAD_FACTOR_RANGE = (0.05, 20.0)
#: option prefixes that set a recipe value by its dotted key (``fastening.guide_plate.gap_m=0.0003``):
#: prefix -> the recipe (its values in SI, as the key names say)
RECIPE_PREFIXES = {"fastening": str(DEFAULT_RECIPE.relative_to(REPO_ROOT)),
                   "sleepers": str(SLEEPER_RECIPE.relative_to(REPO_ROOT))}


def number_option(params: Mapping[str, str], key: str, lo: float, hi: float) -> float | None:
    """The number of option ``key`` (a string as typed), None when absent or empty; refused, with
    its range, when it is not a number or lies outside lo..hi."""
    if key not in params or params[key] in ("", None):
        return None
    try:
        v = float(params[key])
    except (TypeError, ValueError):
        raise InputError(f"{key} = {params[key]!r} is not a number (allowed: {lo:g}..{hi:g})") from None
    if not (math.isfinite(v) and lo <= v <= hi):
        raise InputError(f"{key} = {params[key]!r} is outside its range {lo:g}..{hi:g}")
    return v


def fastening_options(params: Mapping[str, str]) -> dict[str, Any]:
    """The fastening options shared by the lab test and the track cases, from the CLI / sweep
    values (strings, keys without dashes, kN/mm and kN) to the SI keyword arguments of
    :func:`mbs.analyses.labtest.fastening_setup`: ``lateral_stiffness_N_per_m`` (None: the component model),
    ``preload_N`` (None: the clamp analysis), ``pad_factor`` (default 1); each range-checked."""
    k = number_option(params, "lateral-stiffness-kN-mm", 1.0, 1000.0)
    pre = number_option(params, "preload-kN", 1e-3, 1e3)
    fac = number_option(params, "pad-factor", PAD_FACTOR_RANGE[0], PAD_FACTOR_RANGE[1])
    return {"lateral_stiffness_N_per_m": None if k is None else k * 1e6,
            "preload_N": None if pre is None else pre * 1e3, "pad_factor": 1.0 if fac is None else fac}


def check_case_keys(case: str, params: Mapping[str, str], valid: Sequence[str], required: Sequence[str],
                    hint: str = "", prefixes: Sequence[str] = ()) -> None:
    """Refuse unknown keys of a sweep case (naming the valid ones) and missing required ones;
    keys ``PREFIX.SECTION.KEY`` of the recipe ``prefixes`` (RECIPE_PREFIXES) pass here and are
    checked by the recipe's reader."""
    unknown = sorted(k for k in set(params) - set(valid) if not any(k.startswith(f"{p}.") for p in prefixes))
    if unknown:
        recipes = "".join(f", {p}.SECTION.KEY ({RECIPE_PREFIXES[p]})" for p in prefixes)
        raise InputError(f"{case}: unknown parameter(s) {', '.join(unknown)}; valid: {', '.join(valid)}{recipes}")
    for key in required:
        if key not in params:
            raise InputError(f"{case}: {key} is required" + (f" ({hint})" if hint else ""))


def recipe_overrides(params: Mapping[str, str], prefix: str) -> dict[str, Any]:
    """``{SECTION.KEY: value}`` of the options ``prefix.SECTION.KEY`` (values parsed as typed:
    numbers, yes / no, else strings), for the recipe readers' ``overrides``."""
    head = f"{prefix}."
    return {k[len(head):]: parse_value(str(v)) for k, v in params.items() if k.startswith(head)}


def set_options(items: Sequence[str] | None, prefixes: Sequence[str]) -> dict[str, str]:
    """The CLI's repeated ``--set PREFIX.SECTION.KEY=VALUE`` as option entries (as typed), refusing
    an item without ``=`` or with a prefix not in ``prefixes``."""
    out: dict[str, str] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not any(key.startswith(f"{p}.") and key.count(".") >= 2 for p in prefixes):
            raise InputError(f"--set {item!r}: give RECIPE.SECTION.KEY=VALUE with RECIPE one of "
                             f"{', '.join(prefixes)} (e.g. fastening.guide_plate.gap_m=0.0003)")
        out[key] = value.strip()
    return out


def fastening_recipe(params: Mapping[str, str]) -> FasteningRecipe | None:
    """The fastening recipe with the options' ``fastening.SECTION.KEY`` values set (None: there
    are none, the default recipe)."""
    over = recipe_overrides(params, "fastening")
    return load_fastening_recipe(overrides=over) if over else None
