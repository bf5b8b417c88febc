"""Continuum simulations as jobs: ``POST /api/jobs`` with ``kind = "simulate"``.

One condition of ``terramech simulate``: :func:`terramech.continuum.wheel.simulate_wheel`
rolls a rigid wheel over a 2D plane-strain MPM soil bin. Before the job is queued its size is
worked out exactly as the simulation will make it (particles of the bed and time steps of the
schedule, :func:`simulation_size`) and checked against the server's limits
``max_simulation_particles`` and ``max_simulation_steps``; so a request cannot start a run of
hours. The job runs in a process of its own (forked from a fork server), reports its progress
in time steps and is terminated at once when cancelled (the simulation itself calls back
only every 1/400 of the run). No file is read or written: checkpoints,
restarts and snapshots are the command line's.
"""

from __future__ import annotations

import math
import multiprocessing
import traceback
import warnings
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from terramech import catalogue
from terramech._validation import check_range
from terramech.errors import ParameterError, TerramechError
from terramech.units import parse_quantity
from terramech.web._limits import Limits
from terramech.web._names import RunName, run_name_field

__all__ = ["SimulateJob", "prepare_simulation", "simulation_size", "simulation_work"]

Quantity = float | str
#: rows of the time histories kept in the run (the plot's; the steady means use them all)
HISTORY_ROWS = 600
#: how often a simulation job looks whether it was cancelled [s]
POLL_S = 0.2
#: the histories kept, with their units (terramech.continuum.wheel.HISTORY_UNITS)
HISTORY_KEPT = (
    "time",
    "x",
    "load",
    "vertical_force",
    "net_traction",
    "torque",
    "sinkage",
    "normal_forward",
    "normal_backward",
    "tangential_forward",
    "tangential_backward",
)


class SimulateJob(BaseModel):
    """One continuum (MPM) simulation of a rigid wheel, as ``terramech simulate`` runs one
    condition (2D plane strain; whole-wheel forces = per metre x width)."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["simulate"]
    run_name: RunName | None = run_name_field("when the job is done")
    material: str = Field(
        "norfolk-sandy-loam", description="catalogue material id (GET /api/catalogue/materials)"
    )
    load: Quantity = Field(description="vertical load on the whole wheel [N]; > 0")
    slip: float = Field(gt=-1.0, lt=1.0, description="ASAE S296 travel reduction [-]")
    soil_model: Literal["drucker-prager", "cap"] = Field(
        "drucker-prager", description="soil model: linear Drucker-Prager or with a cap (slower)"
    )
    beta_policy: Literal["calibrated", "plane-strain", "raw"] = Field(
        "calibrated",
        description="how the 3D friction angle enters the 2D model (calibrated: the "
        "material's 2D beta calibrated against 3D, where one exists)",
    )
    radius: Quantity = Field("686mm", description="wheel radius [m]; > 0 (Block's wheel)")
    width: Quantity = Field("304.8mm", description="wheel width [m]; > 0")
    speed: Quantity = Field("0.15m/s", description="forward speed [m s^-1]; > 0")
    dx: Quantity = Field("20mm", description="grid spacing [m]; > 0")
    bed: tuple[Quantity, Quantity] | None = Field(
        None,
        description="soil bin length and depth [m]; default: long enough that the roll ends "
        "one wheel radius short of the far wall, 0.5 m deep",
    )
    headroom: Quantity = Field("0.2m", description="empty grid above the soil [m]; > 0")
    roll_distance: Quantity = Field(
        "2m",
        description="roll at constant speed after the ramps [m]; > 0 (2 m, as terramech "
        "simulate: long enough to be steady on the default case)",
    )
    settle_time: float = Field(0.15, ge=0, description="settling under gravity [s]")
    load_time: float = Field(0.5, ge=0, description="load ramp [s]")
    hold_time: float = Field(0.0, ge=0, description="hold at the full load [s]")
    speed_time: float = Field(0.2, ge=0, description="speed ramp [s]")
    load_damping: float = Field(
        0.0, ge=0, description="velocity damping before the roll [s^-1] (0: none)"
    )
    particles_per_cell: int = Field(2, ge=1, le=4, description="particles per cell and axis [-]")
    cfl: float = Field(0.4, gt=0, le=1, description="time step as a fraction of dx / c [-]")
    friction: float | None = Field(
        None, ge=0, description="rim friction coefficient [-] (default: the material's)"
    )
    walls: Literal["sticky", "slip"] = Field(
        "sticky", description="the bin's floor and end walls: fixed or frictionless"
    )
    solver: Literal["auto", "warp", "reference"] = Field(
        "auto", description="auto: Warp where warp-lang runs the soil model, else numpy"
    )
    device: Literal["cpu", "cuda"] = Field("cpu", description="Warp device")


def _length(value: Quantity, name: str) -> float:
    return float(check_range(name, parse_quantity(value, "m", name), unit="m", gt=0.0))


def _geometry(req: SimulateJob) -> dict[str, Any]:
    """The keyword arguments of simulate_wheel (SI), checked."""
    geo: dict[str, Any] = {
        "kind": req.soil_model,
        "radius": _length(req.radius, "radius"),
        "width": _length(req.width, "width"),
        "speed": float(
            check_range("speed", parse_quantity(req.speed, "m/s", "speed"), unit="m/s", gt=0.0)
        ),
        "dx": _length(req.dx, "dx"),
        "headroom": _length(req.headroom, "headroom"),
        "roll_distance": _length(req.roll_distance, "roll_distance"),
        "settle_time": req.settle_time,
        "load_time": req.load_time,
        "hold_time": req.hold_time,
        "speed_time": req.speed_time,
        "load_damping": req.load_damping,
        "particles_per_cell": req.particles_per_cell,
        "cfl": req.cfl,
        "walls": req.walls,
        "solver": req.solver,
        "device": req.device,
    }
    if req.friction is not None:
        geo["friction"] = req.friction
    if req.bed is not None:
        geo["bed"] = (_length(req.bed[0], "bed length"), _length(req.bed[1], "bed depth"))
    return geo


def simulation_size(req: SimulateJob) -> dict[str, Any]:
    """Particles and time steps of the simulation a request asks for, as
    :func:`~terramech.continuum.wheel.simulate_wheel` will make them (checked first).

    Returns
    -------
    dict
        ``particles`` [-], ``steps`` [-], ``dt`` [s], ``t_end`` [s], ``bed`` (length, depth
        [m]) and ``geometry`` (the simulate_wheel keywords, SI).
    """
    from terramech.continuum import default_bed, material_model

    if req.material not in catalogue.material_ids():
        catalogue.material(req.material)  # the library's error lists the ids
    geo = _geometry(req)
    rec = catalogue.material(req.material)
    if req.beta_policy == "calibrated":
        from terramech.continuum.materials import beta_calibration

        try:  # without dx and walls: another grid's warning comes with the run, not here
            beta_calibration(rec, kind=req.soil_model)
        except ParameterError as exc:
            raise ParameterError(
                f"beta_policy = 'calibrated': {exc}; give beta_policy 'plane-strain' or 'raw'"
            ) from None
    ramp = geo["speed"] * geo["speed_time"] / 2.0
    bed = geo.get("bed") or default_bed(geo["radius"], geo["roll_distance"], ramp_distance=ramp)
    # simulate_wheel's own rule (its _start_position): the roll ends R/4 short of the far wall
    x_end = geo["radius"] + ramp + geo["roll_distance"]
    if x_end > bed[0] - 0.25 * geo["radius"]:
        raise ParameterError(
            f"bed: the bed ({bed[0]:g} m) is too short: start {geo['radius']:.3g} m + speed "
            f"ramp {ramp:.3g} m + roll {geo['roll_distance']:g} m must end R/4 = "
            f"{0.25 * geo['radius']:.3g} m short of the far wall (leave bed out for a long "
            "enough one)"
        )
    dxp = geo["dx"] / geo["particles_per_cell"]
    particles = math.prod(max(1, round(s / dxp)) for s in bed)
    model = material_model(rec, kind=req.soil_model, beta_policy=req.beta_policy)
    c = math.sqrt((model.bulk_modulus + 4.0 / 3.0 * model.shear_modulus) / float(rec["density"]))
    dt = geo["cfl"] * geo["dx"] / c
    roll_start = geo["settle_time"] + geo["load_time"] + geo["hold_time"] + geo["speed_time"]
    t_end = roll_start + geo["roll_distance"] / geo["speed"]
    steps = int(np.ceil(t_end / dt - 1e-9))
    return {
        "particles": int(particles),
        "steps": steps,
        "dt": dt,
        "t_end": t_end,
        "bed": tuple(float(b) for b in bed),
        "geometry": geo,
    }


def prepare_simulation(req: SimulateJob, limits: Limits) -> tuple[dict[str, Any], int]:
    """Check a simulation job before it is queued; (its size, its steps)."""
    size = simulation_size(req)
    limits.check("max_simulation_particles", size["particles"], "particles of the soil bin")
    limits.check("max_simulation_steps", size["steps"], "time steps of the simulation")
    parse = parse_quantity(req.load, "N", "load")
    check_range("load", parse, unit="N", gt=0.0)
    size["load"] = float(parse)
    return size, size["steps"]


def simulation_work(size: dict[str, Any], req: SimulateJob) -> Any:
    """The job's work: run the simulation in a process of its own and return what
    ``terramech simulate --format json`` gives, the warnings it raised, the planned size and
    the histories (at most :data:`HISTORY_ROWS` rows) for a plot.

    The simulation calls back its progress every 1/400 of the run (seconds apart at
    20,000 particles), so a thread could stop only then; its own process stops as soon as
    the job is cancelled (terminated; checked every :data:`POLL_S` seconds)."""

    def work(_inputs: dict[str, Any], progress: Any) -> dict[str, Any]:
        ctx = _context()
        mine, theirs = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_simulation_process, args=(size, req, theirs), daemon=True)
        proc.start()
        theirs.close()
        done = 0
        try:
            while True:
                if not mine.poll(POLL_S):
                    progress(done, size["steps"])  # raises Cancelled once cancelled
                    continue
                try:
                    what, *rest = mine.recv()
                except EOFError:
                    proc.join(5)
                    raise RuntimeError(
                        f"the simulation process ended without a result (exit code {proc.exitcode})"
                    ) from None
                if what == "progress":
                    done = int(rest[0])
                    progress(done, size["steps"])
                elif what == "done":
                    return dict(rest[0])
                elif what == "failed":
                    raise TerramechError(str(rest[0]))
                else:
                    raise RuntimeError(f"the simulation process failed:\n{rest[0]}")
        finally:
            mine.close()
            if proc.is_alive():
                proc.terminate()
                proc.join(5)
                if proc.is_alive():
                    proc.kill()
            proc.join()

    return work


#: what the fork server imports once, so that each simulation's process starts at once
_PRELOAD = [
    "terramech.web._simulate",
    "terramech.continuum.wheel",
    "terramech.continuum.fast",
    "terramech.cli._simulate",
]


def _context() -> Any:
    """The processes' start method: a fork of a fork server that has the simulation's
    modules imported (fast to start, and no fork of the threaded server); spawn where
    there is no fork server (Windows)."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(_PRELOAD)
    return ctx


def _simulation_process(size: dict[str, Any], req: SimulateJob, conn: Any) -> None:
    """The child process of a simulation job: progress, then the result or the error, sent
    on ``conn``. A server gone (killed) breaks the pipe: the next progress send ends it."""
    try:
        conn.send(("done", _simulate(size, req, lambda d: conn.send(("progress", d)))))
    except TerramechError as exc:
        conn.send(("failed", str(exc)))
    except (BrokenPipeError, EOFError, KeyboardInterrupt):
        return
    except BaseException:  # the parent logs it as an internal error
        conn.send(("crashed", traceback.format_exc()))
    finally:
        conn.close()


def _simulate(size: dict[str, Any], req: SimulateJob, sent: Any) -> dict[str, Any]:
    """One simulation job's run (in its process); ``sent(done)`` gets the steps done."""
    from terramech.cli._simulate import _json_result, _steady
    from terramech.continuum.fast import quiet_warp
    from terramech.continuum.wheel import HISTORY_UNITS, simulate_wheel

    steps = size["steps"]

    def report(t: float, t_end: float) -> None:
        sent(steps if t_end <= 0 else min(steps, round(steps * t / t_end)))

    if req.solver != "reference":
        quiet_warp()
    # the warnings of this run go into its result (the process runs this run only)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run = simulate_wheel(
            req.material,
            load=size["load"],
            slip=req.slip,
            beta_policy=req.beta_policy,
            progress=report,
            **size["geometry"],
        )
        stats, st = _steady(run)
    out = _json_result(run, stats, st, req.slip, req.slip, "s296", req.beta_policy, False)
    seen: set[str] = set()
    out["warnings"] = []
    for w in caught:
        text = str(w.message)
        if text not in seen:
            seen.add(text)
            out["warnings"].append({"category": w.category.__name__, "message": text})
    h = run.history
    n = int(np.asarray(h["time"]).size)
    pick = np.unique(np.linspace(0, n - 1, min(n, HISTORY_ROWS)).round().astype(int))
    out["history"] = {k: np.asarray(h[k], dtype=float)[pick] for k in HISTORY_KEPT if k in h}
    out["history_units"] = {k: HISTORY_UNITS.get(k, "-") for k in out["history"]}
    out["planned"] = {k: size[k] for k in ("particles", "steps", "dt", "t_end", "bed")}
    return out
