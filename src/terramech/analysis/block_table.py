"""Block's (1991) traction tests, the CEL paper's Table 2, as a continuum study.

Varghese et al. (the CEL rigid-wheel paper; docs/references.md) simulated Block's smooth
rigid wheel (R 686 mm, width 304.8 mm, 0.15 m/s) under four loads at two slips (its Table 2):

======  ===========  ==========
label   load [kN]    slip [%]
======  ===========  ==========
A1, A2  2.9          11.1, 23.0
B1, B2  5.8          11.1, 23.0
C1, C2  8.7          11.1, 23.0
D1, D2  11.6         11.1, 23.0
======  ===========  ==========

:func:`block_table` runs all eight with :func:`~terramech.continuum.simulate_wheel` through
:func:`terramech.analysis.sweep.run_sweep` (in this process, local processes, or Dask) and
returns a :class:`BlockTable`: net traction against load for both slips, with standard
errors, the CEL paper's traction split, a :class:`~terramech.TractionCurve` of shape (4 loads, 2
slips), CSV/JSON and a plot.

**Slip convention.** The CEL paper's Equation 1 is the SAE slip ``xi = (omega R - v) / v``, but
its section 6.1 says Block used a different definition and that the simulations' speeds were
set to match Block's. Block's 11.1 % and 23 % are therefore read here, by default, as ASAE
S296 travel reduction ``s = 1 - v / (omega R)`` (terramech's internal convention,
``slip_convention="s296"``); ``"sae"`` reads them as the CEL paper's Eq. 1 and simulates
``s = xi / (1 + xi)`` (0.0999 and 0.187). The convention is part of every result.

**What the CEL paper prints.** Its Figs. 8-11 are plots; the only printed number is 0.85 kN net
traction of the **half** wheel at 5.8 kN and 23 % in Norfolk sandy loam (section 5), i.e.
1.70 kN for the whole wheel (the CEL paper doubles its half-wheel values for its validation
figures; the load is the whole wheel's, as in the feasibility note). :data:`SEED_POINT` holds
it; :meth:`BlockTable.seed_comparison` puts the study's value beside it. The 2D plane-strain
runs give whole-wheel forces (per metre times the width).
"""

from __future__ import annotations

import math
import multiprocessing
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from terramech.analysis.sweep import available_cores, run_sweep
from terramech.continuum.fast import quiet_warp
from terramech.curve import TractionCurve
from terramech.errors import ParameterError
from terramech.kinematics import (
    ZeroCondition,
    slip_index_from_travel_reduction,
    travel_reduction_from_longitudinal_slip,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from terramech.continuum.materials import BetaPolicy
    from terramech.continuum.wheel import WheelRun

__all__ = [
    "ROW_UNITS",
    "SEED_POINT",
    "SLIP_CONVENTIONS",
    "STEADY_KEYS",
    "TABLE2",
    "BlockTable",
    "block_table",
    "run_condition",
    "summarize_run",
    "table_slip",
]

Array = NDArray[np.float64]

#: The CEL paper's Table 2: (label, whole-wheel load [N], Block's slip [-]).
TABLE2: tuple[tuple[str, float, float], ...] = (
    ("A1", 2900.0, 0.111),
    ("A2", 2900.0, 0.230),
    ("B1", 5800.0, 0.111),
    ("B2", 5800.0, 0.230),
    ("C1", 8700.0, 0.111),
    ("C2", 8700.0, 0.230),
    ("D1", 11600.0, 0.111),
    ("D2", 11600.0, 0.230),
)

#: The one net traction the CEL paper prints (section 5, Fig. 6): half wheel, 5.8 kN, 23 %, Norfolk.
SEED_POINT: dict[str, Any] = {
    "material": "norfolk-sandy-loam",
    "label": "B2",
    "load": 5800.0,
    "slip": 0.23,
    "net_traction_half_wheel": 850.0,
    "net_traction": 1700.0,
    "source": "Varghese et al., section 5 (Fig. 6): 0.85 kN for one half of the rigid wheel",
}

#: How Block's slips are read: ASAE S296 travel reduction (default) or the CEL paper's SAE Eq. 1.
SLIP_CONVENTIONS = ("s296", "sae")

#: SI units of :meth:`BlockTable.rows`' columns (a ``_sem`` column has its quantity's).
ROW_UNITS: dict[str, str] = {
    "label": "-",
    "load": "N",
    "block_slip": "-",
    "slip": "-",
    "net_traction": "N",
    "torque": "N m",
    "sinkage": "m",
    "vertical_force": "N",
    "friction_driving": "N",
    "soil_strength_driving": "N",
    "contact_motion_resistance": "N",
    "rut_depth": "m",
    "steady_reached": "-",
}

#: Histories whose steady-state mean and standard error a summary keeps.
STEADY_KEYS = (
    "net_traction",
    "torque",
    "sinkage",
    "vertical_force",
    "contact_length",
    "normal_forward",
    "normal_backward",
    "tangential_forward",
    "tangential_backward",
)


def table_slip(value: float, convention: str = "s296") -> float:
    """The S296 travel reduction to simulate for a slip stated in ``convention`` [-].

    Parameters
    ----------
    value : float
        The stated slip, a fraction [-].
    convention : {"s296", "sae"}
        ``"s296"``: already travel reduction; ``"sae"``: the CEL paper's Eq. 1,
        ``xi = (omega R - v) / v``, converted with ``s = xi / (1 + xi)``.

    Returns
    -------
    float

    Examples
    --------
    >>> table_slip(0.23), round(table_slip(0.23, "sae"), 4)
    (0.23, 0.187)
    """
    if convention == "s296":
        return float(value)
    if convention == "sae":
        return float(travel_reduction_from_longitudinal_slip(value))
    raise ParameterError(f"slip convention must be 's296' or 'sae', got {convention!r}")


def summarize_run(run: WheelRun, *, rut: bool = True) -> dict[str, Any]:
    """A small, picklable, JSON-safe summary of a wheel run (what a sweep task returns).

    Parameters
    ----------
    run : WheelRun
        A finished run.
    rut : bool
        Compute the rut depth (2D runs); False gives None.

    Returns
    -------
    dict
        ``parameters`` (the run's), ``steady`` (history name -> [mean, standard error] over
        the steady window, for :data:`STEADY_KEYS`; units :data:`HISTORY_UNITS
        <terramech.continuum.wheel.HISTORY_UNITS>`), ``window`` [s], ``reached`` (whether
        the steady-state test passed; None where the run does not say), ``rut_depth``
        [m] (:func:`~terramech.continuum.snapshots.rut_profile`; None where undefined) and
        ``warnings`` (what the steady-state analysis warned, e.g. no steady state or a
        vertical force off the load: recorded here rather than printed from a worker process;
        :func:`run_condition` adds what the run itself warned) with ``warning_categories``,
        the class name of each (``"SteadyStateWarning"``, ``"VerticalBalanceWarning"``, ...),
        in the same order.
    """
    from terramech.continuum.checkpoint import jsonable
    from terramech.continuum.snapshots import rut_profile

    with warnings.catch_warnings(record=True) as caught:  # kept in the summary instead
        warnings.simplefilter("always")
        st = run.steady_state()
    steady = {k: [float(st[k][0]), float(st[k][1])] for k in STEADY_KEYS if k in st}
    depth = rut_profile(run).depth() if rut else float("nan")
    reached = getattr(st, "reached", None)
    return {
        "parameters": jsonable(run.parameters),
        "steady": steady,
        "window": [float(v) for v in getattr(st, "window", run.window)],
        "reached": None if reached is None else bool(reached),
        "rut_depth": float(depth) if math.isfinite(depth) else None,
        "warnings": [str(w.message) for w in caught],
        "warning_categories": [w.category.__name__ for w in caught],
    }


def run_condition(material: str | Mapping[str, Any], **options: Any) -> dict[str, Any]:
    """One wheel run, summarised (:func:`summarize_run`): the sweep's task function.

    Parameters
    ----------
    material : str or mapping
        Catalogue material id or record.
    **options
        Keywords of :func:`~terramech.continuum.simulate_wheel` (``load``, ``slip``,
        ``beta_policy``, ``dx``, ...); ``three_d=True`` runs
        ``terramech.continuum.wheel3d.simulate_wheel_3d`` with them instead.

    Returns
    -------
    dict
    """
    if multiprocessing.parent_process() is not None:
        quiet_warp()  # a worker process: Warp's start-up would land on the parent's terminal
    three_d = bool(options.pop("three_d", False))
    # what the run warns (grid or walls outside a calibration, a far wall) goes into the
    # summary with the steady-state warnings, rather than to a worker's stderr
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if three_d:
            from terramech.continuum.wheel3d import simulate_wheel_3d

            run = simulate_wheel_3d(material, **options)
        else:
            from terramech.continuum.wheel import simulate_wheel

            run = simulate_wheel(material, **options)
    out = summarize_run(run, rut=not three_d)
    said = [(str(w.message), w.category.__name__) for w in caught]
    said += list(zip(out["warnings"], out["warning_categories"], strict=True))
    once = list(dict.fromkeys(said))  # once each, in order
    out["warnings"] = [m for m, _ in once]
    out["warning_categories"] = [c for _, c in once]
    if not three_d:
        return out
    for key, (mean, sem) in out["steady"].items():  # the half wheel's forces -> whole wheel
        if key not in ("sinkage", "contact_length"):
            out["steady"][key] = [2.0 * mean, 2.0 * sem]
    out["whole_wheel"] = "2 x the simulated half wheel (3D half domain)"
    return out


@dataclass(frozen=True)
class BlockTable:
    """The Table 2 study of one material: eight steady-state summaries and what follows.

    Attributes
    ----------
    material : str
        Material id (or ``"custom"``).
    slip_convention : str
        How Block's slips were read (:data:`SLIP_CONVENTIONS`).
    conditions : tuple of (str, float, float)
        (label, load [N], Block's slip [-]) of each run, :data:`TABLE2` order.
    summaries : tuple of dict
        :func:`summarize_run` of each run, in the same order.
    """

    material: str
    slip_convention: str
    conditions: tuple[tuple[str, float, float], ...]
    summaries: tuple[dict[str, Any], ...] = field(repr=False)

    def __post_init__(self) -> None:
        if len(self.conditions) != len(self.summaries):
            raise ParameterError(
                f"{len(self.conditions)} conditions but {len(self.summaries)} summaries"
            )

    # ------------------------------------------------------------------ grid
    @property
    def loads(self) -> Array:
        """The distinct loads [N], ascending."""
        return np.unique([c[1] for c in self.conditions])

    @property
    def table_slips(self) -> Array:
        """Block's distinct slips as printed [-], ascending."""
        return np.unique([c[2] for c in self.conditions])

    @property
    def slips(self) -> Array:
        """The S296 travel reductions simulated for :attr:`table_slips` [-]."""
        return np.array([table_slip(float(v), self.slip_convention) for v in self.table_slips])

    def _index(self) -> NDArray[np.int_]:
        idx = np.full((self.loads.size, self.table_slips.size), -1, dtype=int)
        for k, (_, w, s) in enumerate(self.conditions):
            i = int(np.searchsorted(self.loads, w))
            j = int(np.searchsorted(self.table_slips, s))
            idx[i, j] = k
        return idx

    def values(self, name: str) -> tuple[Array, Array]:
        """Steady mean and standard error of a history on the (load, slip) grid.

        Parameters
        ----------
        name : str
            A :data:`STEADY_KEYS` history, or ``friction_driving`` (``tangential_forward``),
            ``soil_strength_driving`` (``normal_forward``) and ``contact_motion_resistance``
            (``-(normal_backward + tangential_backward)``), the CEL paper's split.

        Returns
        -------
        mean, sem : ndarray (loads, slips)
            [the history's unit]; NaN where a condition is missing.
        """
        parts = {
            "friction_driving": ((1.0, "tangential_forward"),),
            "soil_strength_driving": ((1.0, "normal_forward"),),
            "contact_motion_resistance": ((-1.0, "normal_backward"), (-1.0, "tangential_backward")),
        }.get(name, ((1.0, name),))
        idx = self._index()
        mean = np.full(idx.shape, np.nan)
        sem = np.full(idx.shape, np.nan)
        for (i, j), k in np.ndenumerate(idx):
            if k < 0:
                continue
            steady = self.summaries[k]["steady"]
            missing = [n for _, n in parts if n not in steady]
            if missing:
                raise ParameterError(f"no steady-state history {missing[0]!r} in the summaries")
            mean[i, j] = sum(f * steady[n][0] for f, n in parts)
            sem[i, j] = math.sqrt(sum(steady[n][1] ** 2 for _, n in parts))
        return mean, sem

    # ------------------------------------------------------------------ findings
    def seed_comparison(self) -> dict[str, Any] | None:
        """The study's value at the CEL paper's one printed point, or None for another soil.

        Returns
        -------
        dict or None
            ``label``, ``load`` [N], ``slip`` [-], ``seed`` (whole wheel, 1700 N),
            ``seed_half_wheel`` (850 N), ``simulated`` and ``simulated_sem`` [N] (whole
            wheel), ``ratio`` (simulated / paper) [-].
        """
        if self.material != SEED_POINT["material"]:
            return None
        loads, slips = self.loads, self.table_slips
        i = np.flatnonzero(np.isclose(loads, SEED_POINT["load"]))
        j = np.flatnonzero(np.isclose(slips, SEED_POINT["slip"]))
        if not (i.size and j.size):
            return None
        nt, sem = self.values("net_traction")
        value = float(nt[i[0], j[0]])
        return {
            "label": SEED_POINT["label"],
            "load": SEED_POINT["load"],
            "slip": SEED_POINT["slip"],
            "seed": SEED_POINT["net_traction"],
            "seed_half_wheel": SEED_POINT["net_traction_half_wheel"],
            "simulated": value,
            "simulated_sem": float(sem[i[0], j[0]]),
            "ratio": value / SEED_POINT["net_traction"],
        }

    def trends(self) -> dict[str, Any]:
        """The CEL paper's qualitative findings checked on the study's net traction.

        Returns
        -------
        dict
            ``grows_with_load``: per Block slip, whether NT increases from each load to the
            next; ``higher_slip_not_lower``: per load, whether NT at the higher slip is at
            least NT at the lower one; both as lists of bool, with the NT grid [N].
        """
        nt, _ = self.values("net_traction")
        return {
            "table_slips": self.table_slips.tolist(),
            "loads": self.loads.tolist(),
            "net_traction": nt.tolist(),
            "grows_with_load": [bool(np.all(np.diff(nt[:, j]) > 0)) for j in range(nt.shape[1])],
            "higher_slip_not_lower": [bool(nt[i, -1] >= nt[i, 0]) for i in range(nt.shape[0])],
        }

    # ------------------------------------------------------------------ adapters
    def curve(self) -> TractionCurve:
        """The study as a :class:`~terramech.TractionCurve` of shape (loads, slips).

        Model ``"continuum-2d"``, or ``"continuum-3d"`` for a study of 3D half-domain runs
        (their forces doubled to the whole wheel), slip the simulated S296 values,
        whole-wheel forces; gross traction ``T / R``, motion resistance ``GT - NT``; the
        standard errors, the vertical force, the CEL paper's split, Block's slips and the rut
        depth in ``extras``.
        """
        first = self.summaries[0]["parameters"]
        R = float(first["radius"])
        s = self.slips
        loads = self.loads[:, None]
        nt, nt_e = self.values("net_traction")
        tq, tq_e = self.values("torque")
        z, z_e = self.values("sinkage")
        fy, fy_e = self.values("vertical_force")
        length, _ = self.values("contact_length")
        gt = tq / R
        idx = self._index()
        rut = np.array(
            [
                [
                    np.nan
                    if k < 0 or self.summaries[k]["rut_depth"] is None
                    else self.summaries[k]["rut_depth"]
                    for k in row
                ]
                for row in idx
            ],
            dtype=float,
        )
        extras = {
            "net_traction_sem": nt_e,
            "torque_sem": tq_e,
            "sinkage_sem": z_e,
            "vertical_force": fy,
            "vertical_force_sem": fy_e,
            "friction_driving": self.values("friction_driving")[0],
            "soil_strength_driving": self.values("soil_strength_driving")[0],
            "contact_motion_resistance": self.values("contact_motion_resistance")[0],
            "block_slip": np.broadcast_to(self.table_slips, nt.shape),
            "rut_depth": rut,
        }
        units = {k: "N" for k in extras}
        units.update(torque_sem="N m", sinkage_sem="m", block_slip="-", rut_depth="m")
        options = {k: v for k, v in first.items() if k not in ("load", "slip")}
        return TractionCurve(
            model="continuum-3d" if first.get("dimension") == 3 else "continuum-2d",
            slip=s,
            load=loads,
            sinkage=z,
            contact_length=length,
            gross_traction=gt,
            motion_resistance=gt - nt,
            net_traction=nt,
            torque=tq,
            rolling_radius=np.full(nt.shape, R),
            slip_index=slip_index_from_travel_reduction(np.broadcast_to(s, nt.shape), R),
            zero_condition=ZeroCondition(R, "rigid wheel radius (geometric)"),
            parameters={
                "study": "Block (1991) traction tests, Table 2 of Varghese et al.",
                "material": self.material,
                "slip_convention": self.slip_convention,
                "options": options,
            },
            extras=extras,
            extra_units=units,
            notes=(
                "2D plane strain: forces are per metre of the MPM times the wheel width "
                "(whole wheel; the CEL paper's half wheel is half of them)",
                f"Block's slips {', '.join(f'{v:g}' for v in self.table_slips)} read as "
                + (
                    "ASAE S296 travel reduction"
                    if self.slip_convention == "s296"
                    else "SAE slip (the CEL paper's Eq. 1), simulated as s = xi / (1 + xi)"
                ),
                f"2D beta policy: {first.get('beta_policy')} "
                f"(beta = {float(first.get('friction_angle', float('nan'))):.2f} deg)",
            ),
        )

    def rows(self) -> list[dict[str, Any]]:
        """One row per condition (SI units): label, load, Block's slip, simulated slip, means
        and standard errors of net traction, torque, sinkage, vertical force, the split."""
        names = (
            "net_traction",
            "torque",
            "sinkage",
            "vertical_force",
            "friction_driving",
            "soil_strength_driving",
            "contact_motion_resistance",
        )
        grids = {n: self.values(n) for n in names}
        idx = self._index()
        out = []
        for (i, j), k in np.ndenumerate(idx):
            if k < 0:
                continue
            label, w, s = self.conditions[k]
            row: dict[str, Any] = {
                "label": label,
                "load": w,
                "block_slip": s,
                "slip": float(self.slips[j]),
            }
            for n in names:
                row[n] = float(grids[n][0][i, j])
                row[f"{n}_sem"] = float(grids[n][1][i, j])
            summ = self.summaries[k]
            row["rut_depth"] = summ["rut_depth"]
            row["steady_reached"] = summ["reached"]
            out.append(row)
        out.sort(key=lambda r: (r["load"], r["block_slip"]))
        return out

    def unit_of(self, column: str) -> str:
        """SI unit of a :meth:`rows` column (``_sem`` columns share their quantity's)."""
        return ROW_UNITS.get(column.removesuffix("_sem"), "-")

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe: material, slip convention, the rows, units, the CEL paper's point, trends."""
        from terramech.curve import _json_safe

        rows = self.rows()
        return dict(
            _json_safe(
                {
                    "study": "Block (1991) traction tests, Table 2 of Varghese et al.",
                    "material": self.material,
                    "slip_convention": self.slip_convention,
                    "units": {k: self.unit_of(k) for k in rows[0]} if rows else {},
                    "rows": rows,
                    "seed_point": self.seed_comparison(),
                    "trends": self.trends(),
                    "parameters": self.summaries[0]["parameters"] if self.summaries else {},
                    "curve": self.curve().to_dict(),
                }
            )
        )

    def setting(self) -> str:
        """The runs' setting in a line: dimension, soil model, 2D beta policy, grid, speed.

        Examples
        --------
        >>> from terramech.analysis.block_table import TABLE2, BlockTable
        >>> p = {"kind": "cap", "beta_policy": "plane-strain", "dx": 0.02, "speed": 0.15}
        >>> s = {"parameters": p}
        >>> BlockTable("norfolk-sandy-loam", "s296", TABLE2[:1], (s,)).setting()
        '2D plane strain, cap, beta plane-strain, dx 20 mm, 0.15 m/s'
        """
        first = self.summaries[0]["parameters"] if self.summaries else {}
        parts = ["3D half domain" if first.get("dimension") == 3 else "2D plane strain"]
        if "kind" in first:
            parts.append("linear Drucker-Prager" if first["kind"] == "drucker-prager" else "cap")
        if first.get("dimension") != 3 and "beta_policy" in first:
            parts.append(f"beta {first['beta_policy']}")
        if "dx" in first:
            parts.append(f"dx {1e3 * float(first['dx']):g} mm")
        if "speed" in first:
            parts.append(f"{float(first['speed']):g} m/s")
        return ", ".join(parts)

    def plot(self, ax: Axes | None = None) -> Axes:
        """Net traction [kN] against load [kN], one line per slip, +-2 SEM error bars, and
        the CEL paper's printed point (whole wheel); returns the axes."""
        if ax is None:
            import matplotlib

            matplotlib.use("Agg", force=False)
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            fig = Figure(figsize=(6.5, 4.5), constrained_layout=True)
            FigureCanvasAgg(fig)
            ax = fig.subplots()
        nt, sem = self.values("net_traction")
        w = self.loads / 1e3
        for j, (sb, ss) in enumerate(zip(self.table_slips, self.slips, strict=True)):
            tag = f"{sb * 100:g} %" + ("" if self.slip_convention == "s296" else f" (s = {ss:.3f})")
            ax.errorbar(
                w, nt[:, j] / 1e3, yerr=2 * sem[:, j] / 1e3, marker="o", capsize=3,
                label=f"simulated, slip {tag}",
            )  # fmt: skip
        seed = self.seed_comparison()
        if seed is not None:
            ax.plot(
                [seed["load"] / 1e3], [seed["seed"] / 1e3], "k*", ms=12,
                label="Varghese et al., 5.8 kN / 23 % (2 x 0.85 kN half wheel)",
            )  # fmt: skip
        ax.set_xlabel("vertical load [kN]")
        ax.set_ylabel("net traction, whole wheel [kN]")
        ax.set_title(f"Block's Table 2 conditions: {self.material}\n{self.setting()}", fontsize=10)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
        return ax


def block_table(
    material: str | Mapping[str, Any] = "norfolk-sandy-loam",
    *,
    beta_policy: BetaPolicy,
    slip_convention: Literal["s296", "sae"] = "s296",
    conditions: Sequence[tuple[str, float, float]] = TABLE2,
    workers: int | None = None,
    scheduler: Any = None,
    processes: int | None = None,
    progress: Callable[[int, int], Any] | None = None,
    **options: Any,
) -> BlockTable:
    """Run the CEL paper's Table 2 conditions for one material (locally or on Dask).

    Parameters
    ----------
    material : str or mapping
        Catalogue material id or record.
    beta_policy : {"raw", "plane-strain", "calibrated"}
        The 2D beta policy (see :func:`~terramech.continuum.simulate_wheel`).
    slip_convention : {"s296", "sae"}
        How Block's slips are read (module docstring).
    conditions : sequence of (str, float, float)
        (label, load [N], slip [-]); default all eight of :data:`TABLE2`.
    workers, scheduler, processes
        Where the runs go (:func:`terramech.analysis.sweep.run_sweep`).
    progress : callable or None
        ``progress(done, total)`` after each finished condition.
    **options
        Further keywords of :func:`~terramech.continuum.simulate_wheel` (``dx`` [m],
        ``solver``, ``kind``, ``radius`` [m], ...); the same for every condition. Each
        condition rolls 0.8 m unless ``roll_distance`` [m] says otherwise (as
        ``terramech simulate --block-table``; not steady in general, docs/simulate.md).

    Returns
    -------
    BlockTable
        What each run warned (a grid outside the beta calibration, no steady state, a
        vertical force off the load) is in its summary's ``warnings``, not re-issued here:
        the runs may have happened in other processes (``terramech simulate --block-table``
        prints them once each).

    Examples
    --------
    >>> bt = block_table("norfolk-sandy-loam", beta_policy="raw", processes=1,
    ...     conditions=[("A1", 500.0, 0.2)], kind="drucker-prager", radius=0.15, width=0.2,
    ...     speed=1.0, dx=0.05, bed=(0.6, 0.15), headroom=0.1, roll_distance=0.1,
    ...     settle_time=0.02, load_time=0.05, speed_time=0.02)
    >>> bt.curve().shape, bt.rows()[0]["label"]
    ((1, 1), 'A1')
    """
    for key in ("load", "slip"):
        if key in options:
            raise ParameterError(f"{key} is set by the conditions, not by an option")
    options.setdefault("roll_distance", 0.8)  # eight runs: the table's roll, not 2D's 2 m
    conds = tuple((str(lb), float(w), float(s)) for lb, w, s in conditions)
    if not conds:
        raise ParameterError("conditions must not be empty")
    # runs side by side on this machine share its cores: Warp's host threads per run
    side_by_side = (
        workers if workers is not None
        else None if scheduler is not None
        else min(processes or available_cores(), len(conds))
    )  # fmt: skip
    if side_by_side and side_by_side > 1 and options.get("threads") is None:
        options["threads"] = max(1, available_cores() // side_by_side)
    tasks = [
        {
            "material": material,
            "load": w,
            "slip": table_slip(s, slip_convention),
            "beta_policy": beta_policy,
            **options,
        }
        for _, w, s in conds
    ]
    summaries = run_sweep(
        run_condition,
        tasks,
        workers=workers,
        scheduler=scheduler,
        processes=processes,
        progress=progress,
    )
    name = material if isinstance(material, str) else str(material.get("id", "custom"))
    return BlockTable(
        material=name,
        slip_convention=slip_convention,
        conditions=conds,
        summaries=tuple(summaries),
    )
