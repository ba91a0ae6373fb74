"""Helpers shared by the CLI stage modules: common options, tables, stage reports."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO


@dataclass
class StageReport:
    """What a stage did, for the `run` summary: its name, files written, summary rows."""

    stage: str
    outputs: list[Path]
    rows: list[tuple[str, str]] = field(default_factory=list)
    ok: bool = True


def add_out_arg(parser: argparse.ArgumentParser) -> None:
    """``--out DIR`` (default ``out/``)."""
    parser.add_argument("--out", type=Path, default=Path("out"), metavar="DIR",
                        help="output folder (default: out/)")


def file_tag(name: str) -> str:
    """``name`` as a part of an output file name: lower case, every character but letters, digits,
    ``.``, ``_`` and ``-`` replaced by ``_`` (a measured pad curve's stem may hold spaces)."""
    import re

    return re.sub(r"[^a-z0-9._-]", "_", str(name).lower())


def format_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A plain text table with right-aligned numeric columns."""
    cells = [[_fmt(c) for c in row] for row in rows]
    widths = [len(h) for h in headers]
    for row in cells:
        widths = [max(w, len(c)) for w, c in zip(widths, row)]
    def line(values: Sequence[str]) -> str:
        return "  ".join(v.rjust(w) for v, w in zip(values, widths))
    sep = "  ".join("-" * w for w in widths)
    return "\n".join([line(headers), sep] + [line(r) for r in cells])


def print_table(headers: Sequence[str], rows: Sequence[Sequence[Any]], *, title: str | None = None,
                file: TextIO | None = None) -> None:
    """Print ``format_table`` (CLI layer only; library code never prints)."""
    stream = file or sys.stdout
    if title:
        print(title, file=stream)
    print(format_table(headers, rows), file=stream)


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        if value != 0.0 and (abs(value) >= 1e6 or abs(value) < 1e-3):
            return f"{value:.4g}"
        return f"{value:.4f}".rstrip("0").rstrip(".") if abs(value) < 1000 else f"{value:.1f}"
    return str(value)


_LENGTH_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def parse_length(text: str, default_unit: str, lo: float, hi: float, what: str) -> float:
    """A length option in metres: ``"8"`` (in ``default_unit``), ``"8mm"``, ``"0.008m"``.

    Values outside [lo, hi] metres are refused with a hint about units.
    """
    s = str(text).strip().lower()
    unit = default_unit
    for suffix in ("mm", "cm", "m"):
        if s.endswith(suffix):
            unit, s = suffix, s[: -len(suffix)].strip()
            break
    try:
        value = float(s) * _LENGTH_UNITS[unit]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what}: not a length: {text!r}") from None
    if not (lo <= value <= hi):
        raise argparse.ArgumentTypeError(
            f"{what} = {text!r} is {value:g} m, outside {lo:g}..{hi:g} m "
            f"(a bare number is read in {default_unit}; add 'mm' or 'm' to say otherwise)"
        )
    return value


def add_model_args(parser: argparse.ArgumentParser, components: Sequence[str] = ("rail",)) -> None:
    """The options that change the model, shared by mesh, modal and validate."""
    parser.add_argument("component", help=f"component to build: {', '.join(components)}")
    parser.add_argument("--profile", default=None, help="rail profile, e.g. 60E2 or 60E1 (rail only)")
    parser.add_argument(
        "--length", default=None, metavar="L",
        type=lambda s: parse_length(s, "m", 0.01, 100.0, "--length"),
        help="component length along its axis; bare number in m (e.g. 1.5 or 1500mm)",
    )
    parser.add_argument(
        "--size", default=None, metavar="H",
        type=lambda s: parse_length(s, "mm", 0.5e-3, 0.2, "--size"),
        help="target element size in the cross-section; bare number in mm (e.g. 8 or 0.008m)",
    )
    parser.add_argument(
        "--layer", default=None, metavar="H",
        type=lambda s: parse_length(s, "mm", 0.5e-3, 1.0, "--layer"),
        help="element length along the axis; bare number in mm (default from the recipe)",
    )
    parser.add_argument("--order", type=int, choices=(1, 2), default=None,
                        help="element order: 2 = hex20 serendipity (default), 1 = hex8")
    parser.add_argument("--recipe", type=Path, default=None, metavar="FILE.toml",
                        help="use this recipe file instead of the built-in one")
    add_out_arg(parser)


def recipe_from_args(args: argparse.Namespace) -> Any:
    """The component recipe with the CLI overrides applied (a cadfem.recipe.Recipe)."""
    from cadfem.recipe import component_recipe, load_recipe

    recipe = load_recipe(args.recipe) if args.recipe else component_recipe(args.component)
    if args.recipe and recipe.name != args.component:
        from cadfem.errors import InputError

        raise InputError(f"{args.recipe}: recipe is for component {recipe.name!r}, not {args.component!r}")
    if args.profile is not None and recipe.kind != "rail":
        from cadfem.errors import InputError

        raise InputError(f"--profile applies to rails only, not to {recipe.name!r}")
    layer = args.layer
    if args.size is not None and layer is None:
        # refining the cross-section refines the layers too (same element aspect ratio)
        layer = recipe.mesh.layer * args.size / recipe.mesh.size
    return recipe.with_overrides(profile=args.profile, length=args.length, size=args.size,
                                 layer=layer, order=args.order)
