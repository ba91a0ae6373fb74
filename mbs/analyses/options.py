"""Options of the analyses' CLI stages and sweep cases: the values as typed (strings, option names
without dashes, kN/mm and kN) checked and converted to SI, in one place for the lab test, the long
rail and the track with sleepers."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from cadfem.errors import InputError

#: accepted range of the factor on the pad's vertical stiffness
PAD_FACTOR_RANGE = (0.05, 20.0)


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
                    hint: str = "") -> None:
    """Refuse unknown keys of a sweep case (naming the valid ones) and missing required ones."""
    unknown = sorted(set(params) - set(valid))
    if unknown:
        raise InputError(f"{case}: unknown parameter(s) {', '.join(unknown)}; valid: {', '.join(valid)}")
    for key in required:
        if key not in params:
            raise InputError(f"{case}: {key} is required" + (f" ({hint})" if hint else ""))
