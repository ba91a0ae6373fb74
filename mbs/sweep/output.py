"""Write a finished sweep: DIR/sweep.csv, DIR/sweep.json and DIR/sweep.png (atomically).

- ``sweep.csv``: one row per case: ``case`` (grid index), ``status``, the swept parameters,
  the fixed options, every output (empty cell where a case has none), ``wall_s``, ``error``.
- ``sweep.json``: ``{"meta": {case, target, fixed, params, workers, scheduler, wall_s,
  n_cases, n_failed, outputs}, "cases": [{index, params, outputs, status, error, wall_s}]}``;
  non-finite numbers are written as null.
- ``sweep.png``: the first swept parameter on x (numeric axis when every value is a number,
  else one tick per value), each numeric output on its own axis, one line per combination
  of the other swept parameters; failed cases are left out of the lines.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

from cadfem.atomic import atomic_path, write_json
from mbs.sweep.run import SweepResult


def _finite_or_none(x: float) -> float | None:
    return x if isinstance(x, float) and math.isfinite(x) else None


def sweep_dict(res: SweepResult) -> dict[str, Any]:
    """The JSON document of a sweep (see the module docstring)."""
    meta = {"case": res.case, "target": res.target, "fixed": res.fixed, "params": res.params,
            "workers": res.workers, "scheduler": res.scheduler, "wall_s": res.wall_s,
            "n_cases": len(res.cases), "n_failed": res.n_failed, "outputs": res.output_names}
    cases = [{"index": c.index, "params": c.params, "outputs": c.outputs, "status": c.status,
              "error": c.error, "wall_s": _finite_or_none(c.wall_s)} for c in res.cases]
    return {"meta": meta, "cases": cases}


def write_csv(path: Path, res: SweepResult) -> Path:
    """The case table as CSV (one row per case)."""
    columns = ["case", "status", *res.params, *res.fixed, *res.output_names, "wall_s", "error"]
    with atomic_path(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        for c in res.cases:
            outs = [("" if c.outputs.get(k) is None else c.outputs[k]) for k in res.output_names]
            wall = "" if _finite_or_none(c.wall_s) is None else f"{c.wall_s:.4f}"
            writer.writerow([c.index, c.status, *(c.params[k] for k in res.params),
                             *(c.params[k] for k in res.fixed), *outs, wall, c.error])
    return Path(path)


def numeric_outputs(res: SweepResult) -> list[str]:
    """Outputs that are numbers in at least one successful case (the plotted ones)."""
    return [k for k in res.output_names
            if any(isinstance(c.outputs.get(k), float) for c in res.cases if c.ok)]


def _as_float(text: str) -> float | None:
    try:
        v = float(text)
    except ValueError:
        return None
    return v if math.isfinite(v) else None


def _flat_limits(ax: Any, values: list[float]) -> None:
    """An output constant to 1e-9 (relative) gets limits of +-5 % around it, not an axis of
    round-off noise with an offset label."""
    if not values:
        return
    lo, hi = min(values), max(values)
    mid = 0.5 * (lo + hi)
    if hi - lo <= 1e-9 * max(abs(mid), 1e-300):
        half = 0.05 * abs(mid) if mid else 1.0
        ax.set_ylim(mid - half, mid + half)


def write_plot(path: Path, res: SweepResult) -> Path:
    """The sweep plot as PNG (matplotlib, Agg backend)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    names = list(res.params)
    xname, others = names[0], names[1:]
    xvalues = res.params[xname]
    xnum = [_as_float(v) for v in xvalues]
    numeric_x = all(v is not None for v in xnum)
    xpos = {v: (xnum[i] if numeric_x else float(i)) for i, v in enumerate(xvalues)}
    outs = numeric_outputs(res)
    n_ax = max(1, len(outs))
    fig, axes = plt.subplots(n_ax, 1, figsize=(7.0, 2.4 * n_ax + 0.8), sharex=True, squeeze=False,
                             layout="constrained")
    groups: dict[tuple[str, ...], list[Any]] = {}
    for c in res.cases:
        groups.setdefault(tuple(c.params[o] for o in others), []).append(c)
    for ax, out in zip(axes[:, 0], outs):
        for key, members in groups.items():
            pts = sorted((xpos[c.params[xname]], c.outputs[out]) for c in members
                         if c.ok and isinstance(c.outputs.get(out), float))
            if not pts:
                continue
            label = ", ".join(f"{o}={v}" for o, v in zip(others, key)) if others else None
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=label)
        failed = [xpos[c.params[xname]] for c in res.cases if not c.ok]
        for xf in failed:
            ax.axvline(xf, color="0.8", linestyle=":", linewidth=1.0)
        ax.set_ylabel(out)
        _flat_limits(ax, [c.outputs[out] for c in res.cases if c.ok and isinstance(c.outputs.get(out), float)])
        ax.grid(True, alpha=0.3)
        if others and len(groups) > 1:
            ax.legend(fontsize="small")
    if not outs:
        axes[0, 0].text(0.5, 0.5, "no numeric outputs (every case failed?)", ha="center",
                        va="center", transform=axes[0, 0].transAxes)
    bottom = axes[-1, 0]
    bottom.set_xlabel(xname)
    if not numeric_x:
        bottom.set_xticks([xpos[v] for v in xvalues], xvalues)
    fixed = ", ".join(f"{k}={v}" for k, v in res.fixed.items())
    title = f"sweep {res.case}: {len(res.cases)} cases, {res.n_failed} failed"
    fig.suptitle(title + (f"\n{fixed}" if fixed else ""), fontsize="medium")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    return Path(path)


def write_sweep(out: Path, res: SweepResult) -> list[Path]:
    """Write sweep.csv, sweep.json and sweep.png into ``out``; return their paths."""
    out = Path(out)
    return [write_csv(out / "sweep.csv", res), write_json(out / "sweep.json", sweep_dict(res)),
            write_plot(out / "sweep.png", res)]
