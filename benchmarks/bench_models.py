"""Benchmark: points/s of every registered semi-empirical model against a per-point reference.

For each model one wheel or tyre on one soil (or surface), a grid of loads x slips within the
model's validity, evaluated two ways in the same process run:

- **vectorised**: one :func:`terramech.traction_curve` call on the whole grid (``load`` a
  column, ``slip`` a row), timed as the best of ``--repeat`` calls;
- **per point** (the reference): the same model called once per operating point with scalar
  ``load`` and ``slip`` - what a script that loops over operating points does - on a sample
  of ``--sample`` points spread over the grid, timed once and scaled to a per-point time.
  The two must agree (relative 1e-9 of each quantity, or 1e-9 of the load where it crosses
  zero), which checks that the vectorised path does not mix up points.

``wong_reece`` runs three times: on its numpy path (the default) and, where Numba is
installed, on its optional compiled solver (``TERRAMECH_NUMBA=1``, one thread, and
``TERRAMECH_NUMBA=parallel``, Numba's threads: set ``NUMBA_NUM_THREADS``; the compilation
is done by the untimed first call); the compiled rows also print the solver's quadrature
passes per point on the grid. For ``wong_reece`` a second reference is the independent one
of ``bench_wong_reece.py``: scalar ``math`` code with :func:`scipy.integrate.quad` and
:func:`scipy.optimize.brentq` on each point (SciPy's default tolerances), on the same sample
(timed once, for all three rows).

Run::

    python benchmarks/bench_models.py [--loads 20] [--slips 1000] [--sample 200] [--repeat 3]
        [--models a,b] [--pool 2] [--clock wall|cpu]

It prints, per model, the grid size, the vectorised points/s, the per-point reference's
points/s, their ratio, the time a sweep of 10^6 points would take in one process at the
vectorised rate, and the largest difference. Ratios are the figures to compare between
machines; the points/s are this machine's at the time of the run. ``--pool N`` then times
10^6 points (50 chunks of 20 x 1000) of ``wong_reece`` and ``shmulevich_osetinsky`` over N
local processes (a warm-up chunk per process first, untimed).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import terramech as tm

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_wong_reece  # the independent Wong-Reece reference


@dataclass(frozen=True)
class Case:
    model: str
    gear: Any
    terrain: Any
    loads: tuple[float, float]  # [N], range
    slips: tuple[float, float]  # [-], range
    options: dict[str, Any] = field(default_factory=dict)
    numba: bool = False  # wong_reece's optional compiled kernel (TERRAMECH_NUMBA=1)
    numba_env: str = "1"  # TERRAMECH_NUMBA's value when numba: "1" or "parallel"

    @property
    def label(self) -> str:
        if not self.numba:
            return self.model
        return f"{self.model} ({'threads' if self.numba_env == 'parallel' else 'numba'})"


def cases() -> list[Case]:
    cat = tm.catalogue
    lete = cat.soil("wong-lete-sand").replace(shear_deformation_modulus=0.025, bulk_density=1600.0)
    u650 = cat.soil("u650-test-field")
    tyre = cat.tyre("pirelli-tm95-18.4-32", inflation_pressure=1.2e5)
    wheel = tm.RigidWheel(radius=0.5, width=0.3)
    robot_tyre = tm.Tyre(
        section_width=0.3, overall_diameter=1.0, rim_diameter=0.5, inflation_pressure=5e4
    )
    floor = cat.surface("wong-asphalt-concrete-dry")
    cone = tm.Soil(k_c=0.0, k_phi=1e6, n=1.0, cohesion=0.0, friction_angle=30.0, cone_index=1e6)
    return [
        Case("bekker", wheel, lete, (1e3, 8e3), (-0.5, 0.9)),
        Case("wong_reece", wheel, lete, (1e3, 8e3), (-0.5, 0.9)),
        Case("wong_reece", wheel, lete, (1e3, 8e3), (-0.5, 0.9), numba=True),
        Case("wong_reece", wheel, lete, (1e3, 8e3), (-0.5, 0.9), numba=True,
             numba_env="parallel"),
        Case("shmulevich_osetinsky", cat.tyre("michelin-12.5-20-xl", inflation_pressure=0.8e5),
             cat.soil("shmulevich2003-sand"), (4e3, 12e3), (-0.5, 0.9)),
        Case("enlarged_radius", cat.tyre("u650-rear-table3"), u650, (5e3, 15e3), (-0.4, 0.6)),
        Case("brixius", tyre, cone, (5e3, 30e3), (0.0, 0.9)),
        Case("wismer_luth", tyre, cone, (5e3, 30e3), (0.0, 0.9)),
        Case("rigid_on_rigid", tm.RigidWheel(radius=0.2, width=0.1), floor, (100.0, 800.0),
             (-0.5, 0.9)),
        Case("flexible_on_rigid", robot_tyre, floor, (1e3, 5e3), (-0.5, 0.9),
             {"longitudinal_stiffness": 6e4}),
        Case("rigid_on_soft", wheel, lete, (1e3, 8e3), (-0.5, 0.9)),
        Case("flexible_on_soft", robot_tyre, lete, (1e3, 5e3), (-0.5, 0.9)),
    ]  # fmt: skip


QUANTITIES = ("net_traction", "torque", "gross_traction", "motion_resistance", "sinkage")


def worst_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray], w: np.ndarray) -> float:
    d = 0.0
    for k in a:
        if k not in b:
            continue
        x, y = np.asarray(a[k], float), np.asarray(b[k], float)
        if not np.any(np.isfinite(y)):
            continue
        scale = np.maximum(np.abs(y), 1e-9 * w)
        d = max(d, float(np.nanmax(np.abs(x - y) / scale)))
    return d


def columns(curve: tm.TractionCurve, idx: np.ndarray | None = None) -> dict[str, np.ndarray]:
    out = {}
    for k in QUANTITIES:
        v = getattr(curve, k, None)
        if v is None:
            continue
        v = np.ravel(np.asarray(v, float))
        out[k] = v if idx is None else v[idx]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--loads", type=int, default=20, help="loads in the grid")
    ap.add_argument("--slips", type=int, default=1000, help="slips in the grid")
    ap.add_argument("--sample", type=int, default=200, help="points of the per-point reference")
    ap.add_argument("--repeat", type=int, default=3, help="timing repeats (best taken)")
    ap.add_argument(
        "--clock",
        choices=("wall", "cpu"),
        default="wall",
        help="wall: elapsed time (the default); cpu: this process's CPU time "
        "(time.process_time), which other jobs on a busy machine disturb less; it adds up "
        "the threads, so the threads row is not a speed-up in it",
    )
    ap.add_argument("--models", default="", help="comma-separated subset of the models")
    ap.add_argument(
        "--pool",
        type=int,
        default=0,
        help="also time 10^6 points of the slow models over this many local processes",
    )
    args = ap.parse_args(argv)
    chosen = {m for m in args.models.split(",") if m}
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    n_points = args.loads * args.slips
    print(
        f"models benchmark: {args.loads} loads x {args.slips} slips = {n_points} points per "
        f"model, per-point reference on {args.sample} of them; numpy {np.__version__}; "
        f"{args.clock} clock"
    )
    head = (
        f"{'model':22s} {'vec pts/s':>11s} {'ref pts/s':>10s} {'ratio':>8s} "
        f"{'10^6 pts [s]':>12s} {'max diff':>9s}"
    )
    print(head)
    quad_time, q = None, {}
    for case in cases():
        rng = np.random.default_rng(1)  # the same sample of the grid for every model
        if chosen and case.model not in chosen:
            continue
        if case.numba:
            try:
                import numba  # noqa: F401
            except ImportError:
                print(f"{case.label:22s} skipped: numba is not installed")
                continue
        os.environ["TERRAMECH_NUMBA"] = case.numba_env if case.numba else "0"
        loads = np.linspace(*case.loads, args.loads)[:, None]
        slips = np.linspace(*case.slips, args.slips)
        grid_w = np.broadcast_to(loads, (args.loads, args.slips)).ravel()
        grid_s = np.broadcast_to(slips, (args.loads, args.slips)).ravel()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tm.traction_curve(case.model, case.gear, case.terrain, loads, slips, **case.options)
            best = math.inf
            for _ in range(max(args.repeat, 1)):
                t0 = clock()
                curve = tm.traction_curve(
                    case.model, case.gear, case.terrain, loads, slips, **case.options
                )
                best = min(best, clock() - t0)
            passes = ""
            if case.numba:  # quadrature passes per point of the compiled solver, this grid
                from terramech.wheel import _wong_reece_numba

                if _wong_reece_numba.last_passes is not None:
                    mean = np.mean(_wong_reece_numba.last_passes)
                    passes = f"  ({mean:.2f} passes per point)"
            idx = np.sort(rng.choice(n_points, size=min(args.sample, n_points), replace=False))
            rows: list[dict[str, float]] = []
            t0 = clock()
            for i in idx:
                c = tm.traction_curve(
                    case.model, case.gear, case.terrain, float(grid_w[i]), float(grid_s[i]),
                    **case.options,
                )  # fmt: skip
                rows.append({k: float(np.ravel(v)[0]) for k, v in columns(c).items()})
            t_ref = (clock() - t0) / idx.size
        ref = {k: np.array([r[k] for r in rows]) for k in rows[0]}
        diff = worst_difference(columns(curve, idx), ref, grid_w[idx])
        vec_rate = n_points / best
        print(
            f"{case.label:22s} {vec_rate:11.4g} {1 / t_ref:10.4g} {vec_rate * t_ref:8.0f} "
            f"{1e6 / vec_rate:12.2f} {diff:9.1e}{passes}"
        )
        if case.model == "wong_reece":
            wr_cases = [c for c in bench_wong_reece.CASES if "LETE" in c.name]
            opts = dict(wr_cases[0].options) if wr_cases else {}
            # the independent reference needs the model's default c1, c2 and no rebound
            opts = {"c1": 0.43, "c2": 0.32, "exit_sinkage_ratio": 0.0} | {
                k: v for k, v in opts.items() if k == "exit_sinkage_ratio"
            }
            if quad_time is None:  # measured once, on the sample all rows share
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    t0 = clock()
                    q = bench_wong_reece.reference_curve(
                        case.gear, case.terrain, grid_w[idx], grid_s[idx], **opts
                    )
                    quad_time = (clock() - t0) / idx.size
            t_q = quad_time
            dq = worst_difference(
                {k: columns(curve, idx)[k] for k in ("net_traction", "torque", "sinkage")},
                {k: q[k] for k in ("net_traction", "torque", "sinkage")},
                grid_w[idx],
            )
            print(
                f"{'  (quad + brentq)':22s} {vec_rate:11.4g} {1 / t_q:10.4g} "
                f"{vec_rate * t_q:8.0f} {'':12s} {dq:9.1e}"
            )
    if args.pool > 0:
        million(args.pool, chosen)
    return 0


SLOW = ("wong_reece", "shmulevich_osetinsky")


def _chunk(job: tuple[int, int, str]) -> float:
    """One 20 x 1000 chunk of the 10^6-point sweep of :func:`million` (in a worker)."""
    k, case_index, kernel = job
    os.environ["TERRAMECH_NUMBA"] = kernel
    case = cases()[case_index]
    loads = np.linspace(*case.loads, 1000)[20 * k : 20 * (k + 1), None]
    slips = np.linspace(*case.slips, 1000)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = tm.traction_curve(case.model, case.gear, case.terrain, loads, slips, **case.options)
    return float(np.sum(c.net_traction))


def million(workers: int, chosen: set[str]) -> None:
    """10^6 points (1000 loads x 1000 slips, 50 chunks) of each slow model over a pool."""
    from concurrent.futures import ProcessPoolExecutor

    print(f"10^6 points in 50 chunks of 20 x 1000 over {workers} local processes:")
    for i, case in enumerate(cases()):
        if case.model not in SLOW or (chosen and case.model not in chosen):
            continue
        if case.numba_env == "parallel":
            continue  # threads inside processes: not what a sweep does
        kernel = case.numba_env if case.numba else "0"
        with ProcessPoolExecutor(workers) as pool:
            list(pool.map(_chunk, [(k, i, kernel) for k in range(workers)]))  # warm up
            t0 = time.perf_counter()
            list(pool.map(_chunk, [(k, i, kernel) for k in range(50)]))
            elapsed = time.perf_counter() - t0
        print(f"{case.label:22s} {elapsed:8.1f} s")


if __name__ == "__main__":
    sys.exit(main())
