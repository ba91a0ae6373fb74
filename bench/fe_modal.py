"""FE modal benchmark: factorization backends and the 20-mode solve of the 1.5 m 60E2 rail.

Usage (from the repository root)::

    .venv/bin/python bench/fe_modal.py backends            # ~20k / ~70k / ~150k dof, every backend
    .venv/bin/python bench/fe_modal.py rail                # three rail refinements, 20 modes
    .venv/bin/python bench/fe_modal.py rail --levels 0     # only the coarsest level

Prints Markdown tables (docs/benchmarks.md, section "FE modal"). Peak memory is the growth of
the process's resident high-water mark (Linux VmHWM, reset through /proc/self/clear_refs
before each measurement) over the resident size at its start, so it includes the memory
held by the C libraries (SuperLU, CHOLMOD, MKL) that tracemalloc does not see; where the
reset is not possible it falls back to ru_maxrss growth (an upper bound, "<=").
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import resource
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Self

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cadfem import linsolve
from cadfem.fe import modal
from cadfem.fe.assembly import assemble
from cadfem.fe.material import IsotropicMaterial
from cadfem.fe.modal import default_shift, solve_modes
from cadfem.fe.modes import classify_modes
from cadfem.mesh.model import HexMesh
from cadfem.mesh.structured import box_mesh

STEEL = IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0, name="rail steel")
LENGTH = 1.5
N_MODES = 20

#: rail refinements along the axis: layer lengths [m] -> 6, 10 and 20 hex20 layers, about 50k,
#: 81k and 157k dof; the profile mesh (size, refinement) and the finest layer length are the
#: recipe's (meshes/rail_60E2.toml)
RAIL_LAYERS = (0.25, 0.15, None)
#: slender hex20 boxes of the rail's bounding size (x, y, z) -> 18.9k, 68.5k, 149k dof
BOX_LEVELS = ((40, 5, 6), (60, 8, 10), (90, 10, 12))
BOX_SIZE = (LENGTH, 0.15, 0.172)


# ---------------------------------------------------------------- measurement helpers
def _status_kib(key: str) -> int | None:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


class PeakMemory:
    """Peak resident-memory growth [MiB] of the block (see module docstring)."""

    def __enter__(self) -> Self:
        gc.collect()
        self.exact = True
        try:
            with open("/proc/self/clear_refs", "w", encoding="ascii") as fh:
                fh.write("5")  # reset VmHWM to the current RSS
        except OSError:
            self.exact = False
        self.start = _status_kib("VmRSS") or 0
        self.maxrss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        return self

    def __exit__(self, *exc: object) -> None:
        hwm = _status_kib("VmHWM") if self.exact else None
        if hwm is None:
            self.exact = False
            hwm = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
            self.mib = (hwm - self.maxrss0) / 1024.0
        else:
            self.mib = (hwm - self.start) / 1024.0

    def __str__(self) -> str:
        return f"{self.mib:.0f}" if self.exact else f"<={self.mib:.0f}"


def _timed(fn: Callable[..., object], *args: object, **kw: object) -> tuple[object, float]:
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0


def _timed_cpu(fn: Callable[..., object], *args: object, **kw: object) -> tuple[object, float, float]:
    """(result of fn(*args, **kw), wall [s], CPU time of the process, all threads [s])."""
    c0 = time.process_time()
    out, wall = _timed(fn, *args, **kw)
    return out, wall, time.process_time() - c0


def _machine() -> str:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (
        f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"load average at start {load:.1f}, backends installed: {', '.join(linsolve.available_backends())}"
    )


def rail_levels() -> list[tuple[float, float]]:
    """(in-plane size [m], layer length [m]) of each rail refinement."""
    from cadfem.recipe import component_recipe

    spec = component_recipe("rail").mesh
    return [(spec.size, spec.layer if layer is None else layer) for layer in RAIL_LAYERS]


def rail_mesh(size: float, layer: float) -> HexMesh:
    from cadfem.geometry.rail_profiles import rail_profile
    from cadfem.mesh.extrude import extrude_profile

    return extrude_profile(rail_profile("60E2").segments, LENGTH, size, layer_length=layer, order=2)


# ---------------------------------------------------------------- backends
def bench_backends(args: argparse.Namespace) -> None:
    meshes: list[tuple[str, Callable[[], HexMesh]]] = []
    for div in BOX_LEVELS:
        meshes.append((f"box {div[0]}x{div[1]}x{div[2]}", lambda d=div: box_mesh(BOX_SIZE, d, order=2)))
    if not args.no_rail:
        for size, layer in rail_levels():
            meshes.append((f"rail {size * 1e3:.0f} mm / {layer * 1e3:.0f} mm", lambda s=size, l=layer: rail_mesh(s, l)))
    rng = np.random.default_rng(0)
    print(f"machine: {_machine()}\n")
    print(
        "| matrix | n_dof | backend | factor [s] (CPU) | solve 1 rhs [s] | solve 20 rhs [s] | nnz(factor) [1e6] | "
        "peak memory [MiB] | residual | load |"
    )
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, make in meshes:
        mesh = make()
        model = assemble(mesh, STEEL)
        A = (model.K - default_shift(model.K, model.M) * model.M).tocsr()
        del model
        n = A.shape[0]
        b1 = rng.standard_normal(n)
        b20 = rng.standard_normal((n, 20))
        for backend in linsolve.available_backends():
            if backend == "superlu" and n > args.superlu_max_dof:
                print(f"| {name} | {n} | superlu | skipped (n_dof > {args.superlu_max_dof}) | | | | | | |", flush=True)
                continue
            with PeakMemory() as mem:
                f, t_fact, c_fact = _timed_cpu(linsolve.factorize, A, backend=backend)
                x1, t1 = _timed(f.solve, b1)
                _, t20 = _timed(f.solve, b20)
            res = np.linalg.norm(A @ x1 - b1) / np.linalg.norm(b1)
            nnz = f.nnz_factor
            if nnz is None and backend == "cholmod":
                nnz = f._keep.copy().L().nnz  # bench only: converts a copy to simplicial
            del f
            print(
                f"| {name} | {n} | {backend} | {t_fact:.2f} ({c_fact:.2f}) | {t1:.3f} | {t20:.3f} | "
                f"{nnz / 1e6:.1f} | {mem} | {res:.1e} | {os.getloadavg()[0]:.1f} |",
                flush=True,
            )


# ---------------------------------------------------------------- rail modal
def bench_rail(args: argparse.Namespace) -> None:
    levels = rail_levels()
    levels = [levels[i] for i in args.levels] if args.levels else levels
    print(f"machine: {_machine()}\n")
    print(
        "| mesh (size / layer) | n_dof | mesh [s] | assembly [s] (CPU) | factor [s] (CPU) | Lanczos [s] (CPU) | "
        "solves | factor + 20 modes [s] (CPU) | peak memory [MiB] | backend | max residual | load |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|")
    for size, layer in levels:
        mesh, t_mesh = _timed(rail_mesh, size, layer)
        model, t_asm, cpu_asm = _timed_cpu(assemble, mesh, STEEL)
        timing = {"factor": 0.0, "factor_cpu": 0.0, "solves": 0}
        real_factorize = modal.factorize

        def timed_factorize(A, real_factorize=real_factorize, timing=timing, **kw):  # bench instrumentation: time the factorization alone
            f, t, c = _timed_cpu(real_factorize, A, **kw)
            timing["factor"], timing["factor_cpu"] = t, c
            real_solve = f._solve

            def counting(b, timing=timing):
                timing["solves"] += 1 if b.ndim == 1 else b.shape[1]
                return real_solve(b)

            f._solve = counting
            return f

        modal.factorize = timed_factorize
        try:
            with PeakMemory() as mem:
                res, t_modes, cpu = _timed_cpu(
                    solve_modes, model.K, model.M, N_MODES, backend=args.backend, ncv=args.ncv
                )
        finally:
            modal.factorize = real_factorize
        print(
            f"| {size * 1e3:.0f} mm / {layer * 1e3:.1f} mm | {model.n_dof} | {t_mesh:.1f} | "
            f"{t_asm:.2f} ({cpu_asm:.2f}) | {timing['factor']:.1f} ({timing['factor_cpu']:.1f}) | "
            f"{t_modes - timing['factor']:.1f} ({cpu - timing['factor_cpu']:.1f}) | {timing['solves']} | "
            f"{t_modes:.1f} ({cpu:.1f}) | {mem} | {res.backend} | {res.residuals.max():.1e} | "
            f"{os.getloadavg()[0]:.1f} |",
            flush=True,
        )
        if args.modes:
            infos = classify_modes(mesh, model.M, res.phi)
            for f, info in zip(res.frequencies_hz, infos):
                shares = " ".join(f"{k}={v:.2f}" for k, v in info.shares.items())
                print(f"    {f:9.2f} Hz  {info.kind:17s} {shares}")
        del model, res


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("part", choices=("backends", "rail"))
    p.add_argument("--levels", type=int, nargs="*", help="rail levels to run (0, 1, 2); default all")
    p.add_argument("--backend", default="auto", help="factorization backend for the rail run")
    p.add_argument("--ncv", type=int, default=None, help="Lanczos basis size (default SciPy's)")
    p.add_argument("--modes", action="store_true", help="also print the rail's modes and kinds")
    p.add_argument("--no-rail", action="store_true", help="backends: box meshes only")
    p.add_argument("--superlu-max-dof", type=int, default=80_000, help="skip SuperLU above this size")
    args = p.parse_args(argv)
    if args.part == "backends":
        bench_backends(args)
    else:
        bench_rail(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
