"""The parameter grammar of ``pipeline.py sweep`` and the Cartesian product of the cases.

``--param NAME=SPEC`` with SPEC one of

- ``v1,v2,...``        an explicit list (kept verbatim: numbers or names such as ``zw700``);
- ``start:stop:step``  an arithmetic range from start to stop *inclusive* when stop lies on
  the grid (within 1e-9 of a step), e.g. ``10:30:5`` -> 10, 15, 20, 25, 30; the step may be
  negative (``30:10:-10``) but not zero and must point from start to stop;
- ``start:stop:nN``    N evenly spaced values from start to stop, both ends included
  (numpy.linspace), e.g. ``0:1:n5`` -> 0, 0.25, 0.5, 0.75, 1.

``--fixed k=v,k=v`` sets options that stay constant over the sweep.

Values stay strings (the case function parses them, as its CLI would). Range values are
written with 12 significant digits (``0.1:0.3:0.1`` gives ``0.1, 0.2, 0.3``, not
``0.30000000000000004``); a range whose start, stop and step are integers gives integers.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Sequence

from cadfem.errors import InputError

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_.-]*$")
_MAX_RANGE = 100_000  # a typo such as 0:1e6:1 must not build a million cases


def _check_name(name: str, option: str, text: str) -> str:
    name = name.strip()
    if not _NAME.match(name):
        raise InputError(f"{option} {text!r}: {name!r} is not a parameter name "
                         f"(letters, digits, '-', '_', '.', starting with a letter)")
    return name


def _number(text: str, option: str, spec: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{option} {spec!r}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{option} {spec!r}: {text!r} is not a finite number")
    return value


def _is_int_literal(text: str) -> bool:
    return re.fullmatch(r"\s*[+-]?\d+\s*", text) is not None


def _fmt(value: float, as_int: bool) -> str:
    if as_int:
        return str(round(value))
    text = format(value, ".12g")
    return "0" if text == "-0" else text


def expand_values(spec: str, *, option: str = "--param", name: str = "") -> list[str]:
    """The list of value strings of one SPEC (``v1,v2``, ``a:b:step`` or ``a:b:nN``)."""
    label = f"{name}={spec}" if name else spec
    spec = spec.strip()
    if not spec:
        raise InputError(f"{option} {label!r}: no values")
    if ":" in spec:
        parts = [p.strip() for p in spec.split(":")]
        if len(parts) != 3:
            raise InputError(f"{option} {label!r}: a range is start:stop:step or start:stop:nN")
        start, stop = (_number(p, option, label) for p in parts[:2])
        if parts[2][:1].lower() == "n":
            count_text = parts[2][1:]
            if not count_text.isdigit() or int(count_text) < 1:
                raise InputError(f"{option} {label!r}: nN needs a whole number of points N >= 1")
            count = int(count_text)
            if count > _MAX_RANGE:
                raise InputError(f"{option} {label!r}: {count} points, more than {_MAX_RANGE}")
            if count == 1:
                if start != stop:
                    raise InputError(f"{option} {label!r}: n1 needs start == stop")
                values = [start]
            else:
                values = [start + (stop - start) * i / (count - 1) for i in range(count)]
            as_int = all(_is_int_literal(p) for p in parts[:2]) and all(float(v).is_integer() for v in values)
            return [_fmt(v, as_int) for v in values]
        step = _number(parts[2], option, label)
        if step == 0.0:
            raise InputError(f"{option} {label!r}: step 0")
        span = (stop - start) / step
        if span < -1e-9:
            raise InputError(f"{option} {label!r}: step {parts[2]} points away from stop {parts[1]}")
        count = math.floor(span + 1e-9) + 1
        if count > _MAX_RANGE:
            raise InputError(f"{option} {label!r}: {count} values, more than {_MAX_RANGE}")
        as_int = all(_is_int_literal(p) for p in parts)
        return [_fmt(start + i * step, as_int) for i in range(count)]
    values = [v.strip() for v in spec.split(",")]
    if any(not v for v in values):
        raise InputError(f"{option} {label!r}: an empty value in the list")
    return values


def parse_param(text: str) -> tuple[str, list[str]]:
    """``"NAME=SPEC"`` -> (NAME, values). Raises InputError naming the option text."""
    name, sep, spec = text.partition("=")
    if not sep:
        raise InputError(f"--param {text!r}: expected NAME=v1,v2,... or NAME=start:stop:step")
    name = _check_name(name, "--param", text)
    values = expand_values(spec, option="--param", name=name)
    if len(set(values)) != len(values):
        raise InputError(f"--param {text!r}: a value is listed twice")
    return name, values


def parse_fixed(texts: Sequence[str]) -> dict[str, str]:
    """``["k=v,k=v", ...]`` -> {k: v}. A key given twice is refused."""
    fixed: dict[str, str] = {}
    for text in texts:
        for item in text.split(","):
            item = item.strip()
            if not item:
                continue
            key, sep, value = item.partition("=")
            if not sep or not value.strip():
                raise InputError(f"--fixed {text!r}: {item!r} is not key=value")
            key = _check_name(key, "--fixed", text)
            if key in fixed:
                raise InputError(f"--fixed: {key!r} is given twice")
            fixed[key] = value.strip()
    return fixed


def parse_params(texts: Sequence[str]) -> dict[str, list[str]]:
    """Several ``--param`` options -> {name: values} in the order given."""
    params: dict[str, list[str]] = {}
    for text in texts:
        name, values = parse_param(text)
        if name in params:
            raise InputError(f"--param: {name!r} is swept twice")
        params[name] = values
    return params


def case_grid(params: dict[str, list[str]], fixed: dict[str, str]) -> list[dict[str, str]]:
    """Every combination of the swept values (first parameter varying slowest), each merged
    with the fixed options: a list of n_cases dicts of option strings.

    Raises InputError when nothing is swept or a name is both swept and fixed.
    """
    if not params:
        raise InputError("sweep: no --param given; sweep at least one parameter")
    both = sorted(set(params) & set(fixed))
    if both:
        raise InputError(f"sweep: {', '.join(both)} both swept (--param) and fixed (--fixed)")
    names = list(params)
    grid = []
    for combo in itertools.product(*(params[n] for n in names)):
        case = dict(fixed)
        case.update(zip(names, combo))
        grid.append(case)
    return grid
