"""Checkpoint and restart of a wheel run (:func:`~terramech.continuum.simulate_wheel`).

A checkpoint is one ``.npz`` file (numpy's zip of arrays, read back with
``allow_pickle=False``: no Python object is ever unpickled) holding the **whole state** of a
run between two steps:

- ``solver/<name>``: every array of the solver's
  :meth:`~terramech.continuum.ReferenceMPM.get_state` (particles, their stresses and plastic
  strains, the last step's wall forces; :meth:`WarpMPM.get_state
  <terramech.continuum.fast.WarpMPM.get_state>` for ``solver="warp"``), time and damping;
- ``wheel/<name>``: every attribute of the :class:`~terramech.continuum.RigidWheel` that its
  constructor does not set from the call (its centre, vertical velocity, the history rows
  recorded so far, the last step's per-node contact forces, and any state a later friction
  law adds), found generically so that a new state attribute cannot be forgotten; an
  attribute of a type this module cannot store is an error, not a silent omission;
- ``meta``: a JSON text with the format name and version, the step count, the time, the
  solver and **the call's parameters** (material record, load, slip, geometry, schedule,
  grid; and the derived time step and particle count).

:func:`~terramech.continuum.simulate_wheel` writes checkpoints (``checkpoint=``,
``checkpoint_every=``) and continues from one (``restart=``): it builds the run from its own
arguments as usual, refuses a checkpoint whose parameters differ from them
(:func:`check_parameters`, a :class:`~terramech.errors.ParameterError` naming every differing
key), restores the state and carries on from the saved step. The continuation is
**bit-identical** to the uninterrupted run on the same solver, device and thread count (the
saved arrays are the exact float64 values and every later step does the same arithmetic);
another thread count or device changes the summation order of the grid and so the round-off.

Files are written to ``<path>.tmp`` first and then renamed over ``path``, so an interrupted
write never leaves a truncated checkpoint.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from terramech.errors import ParameterError

__all__ = [
    "FORMAT",
    "VERSION",
    "Checkpoint",
    "check_parameters",
    "jsonable",
    "load_checkpoint",
    "material_parameters",
    "restore_wheel",
    "run_steps",
    "save_checkpoint",
    "snapshot_schedule",
    "wheel_state",
]

Array = NDArray[np.float64]

#: Format name and version written into every checkpoint's ``meta``.
FORMAT = "terramech-wheel-checkpoint"
VERSION = 1

#: Text fields of a catalogue material record that do not change the physics (not compared).
_MATERIAL_TEXT = ("id", "name", "printed", "assumptions", "notes", "source")


def jsonable(value: Any) -> Any:
    """``value`` with tuples as lists and numpy scalars/arrays as Python numbers and lists.

    Non-finite floats stay floats (the JSON text of a checkpoint spells them ``Infinity``,
    as Python's :mod:`json` does), so a locked wheel's ``slip = -inf`` round-trips.

    Examples
    --------
    >>> jsonable({"bed": (1.8, 0.5), "slip": np.float64(-np.inf)})
    {'bed': [1.8, 0.5], 'slip': -inf}
    """
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    return value


def material_parameters(record: Mapping[str, Any]) -> dict[str, Any]:
    """The physical fields of a material record (its id, name, notes and sources left out).

    Parameters
    ----------
    record : mapping
        A record as :func:`terramech.catalogue.material` returns it (SI units).

    Returns
    -------
    dict
        JSON-safe copy without the text fields, for comparing a restart with its checkpoint.
    """
    return {k: jsonable(v) for k, v in sorted(record.items()) if k not in _MATERIAL_TEXT}


# --------------------------------------------------------------------------- wheel state
def _init_fields(obj: Any) -> set[str]:
    if dataclasses.is_dataclass(obj):
        return {f.name for f in dataclasses.fields(obj) if f.init}
    return set()


def _encode(value: Any, key: str, arrays: dict[str, Any], where: str) -> dict[str, Any]:
    """Store ``value`` under ``key`` in ``arrays``; return how to rebuild it (JSON-safe)."""
    if isinstance(value, np.ndarray):
        arrays[key] = np.array(value, copy=True)
        return {"t": "array"}
    if value is None:
        return {"t": "none"}
    if isinstance(value, bool | np.bool_):
        arrays[key] = np.array(bool(value))
        return {"t": "bool"}
    if isinstance(value, int | np.integer):
        arrays[key] = np.array(int(value))
        return {"t": "int"}
    if isinstance(value, float | np.floating):
        arrays[key] = np.array(float(value))
        return {"t": "float"}
    if isinstance(value, str):
        return {"t": "str", "v": value}
    if isinstance(value, list) and value and all(type(r) is list for r in value):
        rows = np.array(value, dtype=float)  # the history rows: one 2-D array, fast
        if rows.ndim == 2:
            arrays[key] = rows
            return {"t": "rows"}
    if isinstance(value, list | tuple):
        items = [_encode(v, f"{key}/{i}", arrays, where) for i, v in enumerate(value)]
        return {"t": type(value).__name__, "items": items}
    if isinstance(value, Mapping) and all(isinstance(k, str) for k in value):
        return {
            "t": "dict",
            "items": {k: _encode(v, f"{key}/{k}", arrays, where) for k, v in value.items()},
        }
    raise ParameterError(
        f"cannot checkpoint {where} of type {type(value).__name__} "
        "(a checkpoint holds arrays, numbers, text, lists and dicts of them)"
    )


def _decode(spec: Mapping[str, Any], key: str, arrays: Mapping[str, Any]) -> Any:
    t = spec["t"]
    if t == "array":
        return np.array(arrays[key], copy=True)
    if t == "none":
        return None
    if t in ("bool", "int", "float"):
        return {"bool": bool, "int": int, "float": float}[t](np.asarray(arrays[key]))
    if t == "str":
        return str(spec["v"])
    if t == "rows":
        return [[float(x) for x in row] for row in np.asarray(arrays[key])]
    if t in ("list", "tuple"):
        items = [_decode(s, f"{key}/{i}", arrays) for i, s in enumerate(spec["items"])]
        return items if t == "list" else tuple(items)
    if t == "dict":
        return {k: _decode(s, f"{key}/{k}", arrays) for k, s in spec["items"].items()}
    raise ParameterError(f"unknown kind {t!r} of checkpointed state {key!r}")


def wheel_state(wheel: Any) -> tuple[dict[str, Any], dict[str, Any]]:
    """The evolving state of a rigid body: every attribute its constructor does not set.

    Parameters
    ----------
    wheel : RigidWheel
        The body (a dataclass: its ``init`` fields come from the call and are left out).

    Returns
    -------
    arrays : dict of str to ndarray
        Storage key (the attribute name, ``name/key`` inside dicts and lists) -> array.
    kinds : dict of str to dict
        Attribute name -> how to rebuild it from ``arrays`` (JSON-safe): arrays, numbers,
        text, ``None``, the history rows (a list of equal-length lists of numbers, stored
        as one 2-D array), and lists, tuples and str-keyed dicts of these.

    Raises
    ------
    ParameterError
        An attribute of a type a checkpoint cannot hold without pickling.
    """
    skip = _init_fields(wheel)
    arrays: dict[str, Any] = {}
    kinds = {
        name: _encode(value, name, arrays, f"{type(wheel).__name__}.{name}")
        for name, value in vars(wheel).items()
        if name not in skip
    }
    return arrays, kinds


def restore_wheel(wheel: Any, arrays: Mapping[str, Any], kinds: Mapping[str, Any]) -> None:
    """Set the state saved by :func:`wheel_state` on an identically built body.

    Parameters
    ----------
    wheel : RigidWheel
        A body built from the same call (its ``init`` fields are the saved run's).
    arrays, kinds : mapping
        The two results of :func:`wheel_state`.

    Raises
    ------
    ParameterError
        The body has a state attribute the checkpoint lacks (another terramech version).
    """
    skip = _init_fields(wheel)
    missing = sorted(k for k in vars(wheel) if k not in skip and k not in kinds)
    if missing:
        raise ParameterError(
            f"the checkpoint holds no {type(wheel).__name__} state {missing} (written by "
            "another terramech version?)"
        )
    for name, spec in kinds.items():
        setattr(wheel, name, _decode(spec, name, arrays))


# --------------------------------------------------------------------------- the file
@dataclass(frozen=True)
class Checkpoint:
    """A checkpoint read back by :func:`load_checkpoint`.

    Attributes
    ----------
    path : Path
        The file.
    parameters : dict
        The call's parameters (JSON-safe) the run was started with.
    step : int
        Steps done when it was written [-].
    steps : int
        Steps of the whole run [-].
    time : float
        Simulated time when it was written [s].
    solver : str
        ``"reference"`` or ``"warp"``.
    solver_state : dict of str to ndarray
        The solver's ``get_state()``.
    wheel_arrays : dict of str to ndarray
        The wheel's state (:func:`wheel_state`).
    wheel_kinds : dict of str to dict
        How to rebuild each wheel attribute from ``wheel_arrays``.
    info : dict
        What does not enter the comparison: threads, device, package versions.
    """

    path: Path
    parameters: dict[str, Any]
    step: int
    steps: int
    time: float
    solver: str
    solver_state: dict[str, Array] = field(repr=False)
    wheel_arrays: dict[str, Any] = field(repr=False)
    wheel_kinds: dict[str, Any] = field(repr=False)
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        """Whether the run had finished when this was written."""
        return self.step >= self.steps


def save_checkpoint(
    path: str | os.PathLike[str],
    *,
    parameters: Mapping[str, Any],
    step: int,
    steps: int,
    solver: str,
    sim: Any,
    wheel: Any,
    info: Mapping[str, Any] | None = None,
) -> Path:
    """Write the whole state of a wheel run between two steps to one ``.npz`` file.

    Parameters
    ----------
    path : path-like
        The file (any name; written as ``<path>.tmp`` and renamed over it).
    parameters : mapping
        The call's parameters (made JSON-safe here).
    step, steps : int
        Steps done and steps of the whole run [-].
    solver : str
        The solver's name (``"reference"``, ``"warp"``).
    sim : ReferenceMPM or WarpMPM
        The solver; its ``get_state()`` is saved.
    wheel : RigidWheel
        The wheel; its evolving attributes are saved (:func:`wheel_state`).
    info : mapping or None
        Extra JSON-safe facts (threads, device), saved and not compared.

    Returns
    -------
    Path
        ``path``.
    """
    from importlib import metadata

    try:
        version = metadata.version("terramech")
    except metadata.PackageNotFoundError:  # pragma: no cover - run from a source tree
        version = "unknown"
    path = Path(path)
    solver_state = sim.get_state()
    w_arrays, w_kinds = wheel_state(wheel)
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "step": int(step),
        "steps": int(steps),
        "time": float(solver_state["time"]),
        "solver": str(solver),
        "parameters": jsonable(dict(parameters)),
        "wheel_kinds": w_kinds,
        "info": jsonable(
            {
                "terramech": version,
                "numpy": np.__version__,
                **dict(info or {}),
            }
        ),
    }
    arrays: dict[str, Any] = {"meta": np.array(json.dumps(meta))}
    arrays.update({f"solver/{k}": v for k, v in solver_state.items()})
    arrays.update({f"wheel/{k}": v for k, v in w_arrays.items()})
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
    os.replace(tmp, path)
    return path


def load_checkpoint(path: str | os.PathLike[str]) -> Checkpoint:
    """Read a checkpoint written by :func:`save_checkpoint` (no pickle).

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    Checkpoint

    Raises
    ------
    FileNotFoundError
        No such file.
    ParameterError
        The file is not a terramech wheel checkpoint of this format version.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "No such file or directory", str(path))
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: np.array(z[k]) for k in z.files}
    except (OSError, ValueError) as exc:  # not a zip of arrays (or one holding objects)
        raise ParameterError(f"{path} is not a terramech checkpoint (.npz): {exc}") from None
    try:
        meta = json.loads(str(data.pop("meta")))
    except (KeyError, ValueError):
        raise ParameterError(f"{path} is not a terramech checkpoint (no meta record)") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ParameterError(f"{path} is not a terramech wheel checkpoint")
    if meta.get("version") != VERSION:
        raise ParameterError(
            f"checkpoint {path} has format version {meta.get('version')}, this terramech "
            f"reads version {VERSION}"
        )
    solver_state = {k[7:]: v for k, v in data.items() if k.startswith("solver/")}
    wheel_arrays = {k[6:]: v for k, v in data.items() if k.startswith("wheel/")}
    return Checkpoint(
        path=path,
        parameters=meta["parameters"],
        step=int(meta["step"]),
        steps=int(meta["steps"]),
        time=float(meta["time"]),
        solver=str(meta["solver"]),
        solver_state=solver_state,
        wheel_arrays=wheel_arrays,
        wheel_kinds=dict(meta["wheel_kinds"]),
        info=dict(meta.get("info", {})),
    )


# --------------------------------------------------------------------------- comparison
def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, Mapping):
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(_flatten(v, f"{prefix}{k}."))
        return out
    return {prefix[:-1]: value}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


def _short(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


def check_parameters(
    saved: Mapping[str, Any], call: Mapping[str, Any], *, source: str = "the checkpoint"
) -> None:
    """Refuse a restart whose parameters differ from those the checkpoint was written with.

    Parameters
    ----------
    saved : mapping
        The checkpoint's parameters.
    call : mapping
        The restarting call's parameters (made JSON-safe here).
    source : str
        How to name the checkpoint in the message.

    Raises
    ------
    ParameterError
        Naming every differing key (nested keys dotted, ``material.friction_angle``) with
        both values.

    Examples
    --------
    >>> check_parameters({"load": 5800.0, "slip": 0.23}, {"load": 5800.0, "slip": 0.23})
    >>> try:
    ...     check_parameters({"load": 5800.0, "slip": 0.23}, {"load": 2900.0, "slip": 0.23})
    ... except ParameterError as exc:
    ...     print(str(exc).split("; ")[0][-40:])
    in load (checkpoint 5800.0, call 2900.0)
    """
    a, b = _flatten(jsonable(dict(saved))), _flatten(jsonable(dict(call)))
    keys = sorted(set(a) | set(b))
    differ = [k for k in keys if k not in a or k not in b or not _same(a[k], b[k])]
    if differ:
        parts = [
            f"{k} (checkpoint {_short(a[k]) if k in a else 'absent'}, "
            f"call {_short(b[k]) if k in b else 'absent'})"
            for k in differ
        ]
        raise ParameterError(
            f"cannot restart from {source}: its parameters differ from this call's in "
            f"{', '.join(parts)}; restart with the checkpoint's parameters or start afresh"
        )


# --------------------------------------------------------------------------- the stepping loop
def snapshot_schedule(
    snapshot_every: float | Sequence[float] | None, *, t_end: float, defaults: Sequence[float]
) -> list[float]:
    """The snapshot times of a run [s], sorted.

    Parameters
    ----------
    snapshot_every : float, sequence of float or None
        An interval [s] (every multiple of it up to ``t_end``, and ``t_end``), explicit
        times [s] (each in ``[0, t_end]``), or None for ``defaults``.
    t_end : float
        End of the run [s].
    defaults : sequence of float
        The times to use for None [s].

    Returns
    -------
    list of float

    Examples
    --------
    >>> snapshot_schedule(0.4, t_end=1.0, defaults=[])
    [0.4, 0.8, 1.0]
    >>> snapshot_schedule([0.5, 0.1], t_end=1.0, defaults=[])
    [0.1, 0.5]
    """
    if snapshot_every is None:
        return sorted(float(t) for t in defaults)
    if np.ndim(snapshot_every) == 0:
        every = float(snapshot_every)  # type: ignore[arg-type]
        if not (math.isfinite(every) and every > 0):
            raise ParameterError(f"snapshot_every must be > 0 s, got {snapshot_every}")
        k = np.arange(1, math.floor(t_end / every * (1 + 1e-12)) + 1)
        times = [float(t) for t in k * every]
        if not times or times[-1] < t_end * (1 - 1e-9):
            times.append(float(t_end))
        return times
    times = sorted(float(t) for t in np.ravel(np.asarray(snapshot_every, dtype=float)))
    bad = [t for t in times if not (0.0 <= t <= t_end)]
    if bad:
        raise ParameterError(
            f"snapshot times must lie in [0, {t_end:.6g}] s (the run), got {bad[0]:.6g}"
        )
    return times


def run_steps(
    stepper: Any,
    wheel: Any,
    *,
    n_steps: int,
    t_end: float,
    t_move: float,
    load_damping: float,
    parameters: Mapping[str, Any],
    solver: str,
    info: Mapping[str, Any] | None = None,
    progress: Callable[[float, float], Any] | None = None,
    checkpoint: str | os.PathLike[str] | None = None,
    checkpoint_every: float | None = None,
    restart: str | os.PathLike[str] | None = None,
    snapshots: str | os.PathLike[str] | None = None,
    snapshot_times: Sequence[float] = (),
    bed: tuple[float, float] = (0.0, 0.0),
    spacing: float = 0.0,
) -> None:
    """The stepping loop of :func:`~terramech.continuum.simulate_wheel`, with its hooks.

    Each step: the damping of the loading phases (``load_damping`` [s^-1] while the
    solver's time is before ``t_move`` [s], else 0), one solver step, the wall reaction into
    the wheel's history; then the snapshots due, a checkpoint when due, and the progress
    callback every ``n_steps / 400`` steps.

    Parameters
    ----------
    stepper : ReferenceMPM or WarpMPM
        The solver, with the wheel in its bodies.
    wheel : RigidWheel
        The wheel.
    n_steps : int
        Steps of the whole run [-].
    t_end, t_move : float
        End of the run and start of the speed ramp [s].
    load_damping : float
        Damping rate of the loading phases [s^-1].
    parameters : mapping
        The call's parameters, saved in checkpoints and compared on restart.
    solver : str
        The solver's name.
    info : mapping or None
        Saved with checkpoints, not compared (threads, device).
    progress : callable or None
        ``progress(t, t_end)`` [s], at the start, every few steps and at the end.
    checkpoint : path-like or None
        Checkpoint file: written every ``checkpoint_every`` [s] of simulated time (when
        given) and at the end of the run.
    checkpoint_every : float or None
        Interval of simulated time between checkpoints [s].
    restart : path-like or None
        Continue from this checkpoint (its parameters must equal ``parameters``).
    snapshots : path-like or None
        Directory for :func:`~terramech.continuum.snapshots.write_snapshot`.
    snapshot_times : sequence of float
        When to take them [s]: each after the first step that ends at or after it (0: the
        initial state).
    bed : tuple of float
        Bin length and depth [m] (for the snapshots).
    spacing : float
        Initial particle spacing [m] (for the snapshots' surface profile).
    """
    if progress is not None and not callable(progress):
        raise ParameterError(f"progress must be a callable progress(t, t_end), got {progress!r}")
    if checkpoint_every is not None:
        if checkpoint is None:
            raise ParameterError("checkpoint_every needs a checkpoint file (checkpoint=...)")
        if not (math.isfinite(checkpoint_every) and checkpoint_every > 0):
            raise ParameterError(f"checkpoint_every must be > 0 s, got {checkpoint_every}")
    start = 0
    if restart is not None:
        ck = load_checkpoint(restart)
        check_parameters(ck.parameters, parameters, source=f"checkpoint {ck.path}")
        if ck.steps != n_steps or ck.solver != solver:
            raise ParameterError(
                f"checkpoint {ck.path} is of a {ck.steps}-step {ck.solver} run, this call "
                f"makes a {n_steps}-step {solver} run"
            )
        stepper.set_state(ck.solver_state)
        restore_wheel(wheel, ck.wheel_arrays, ck.wheel_kinds)
        start = ck.step
    dt = float(stepper.dt)
    times = list(snapshot_times)
    snap = 0
    eps = 1e-9 * dt
    while restart is not None and snap < len(times) and times[snap] <= stepper.time + eps:
        snap += 1  # taken before the checkpoint this run restarts from

    def take_snapshots() -> None:
        nonlocal snap
        while snap < len(times) and float(stepper.time) >= times[snap] - eps:
            from terramech.continuum.snapshots import write_snapshot

            assert snapshots is not None
            write_snapshot(snapshots, snap, sim=stepper, wheel=wheel, bed=bed, spacing=spacing)
            snap += 1

    def save(step: int) -> None:
        assert checkpoint is not None
        save_checkpoint(
            checkpoint,
            parameters=parameters,
            step=step,
            steps=n_steps,
            solver=solver,
            sim=stepper,
            wheel=wheel,
            info=info,
        )

    every = checkpoint_every
    next_ck = math.inf
    if every is not None:
        next_ck = (math.floor(float(stepper.time) / every + 1e-9) + 1) * every
    report = max(1, n_steps // 400)
    if progress is not None:
        progress(float(stepper.time), t_end)
    if snapshots is not None:
        take_snapshots()
    same_file = (
        restart is not None
        and checkpoint is not None
        and Path(restart).resolve() == Path(checkpoint).resolve()
    )
    saved_at = start if same_file else -1
    for k in range(start, n_steps):
        stepper.damping = load_damping if stepper.time < t_move else 0.0
        stepper.step()
        wheel.record_walls(stepper)
        done = k + 1
        if snapshots is not None:
            take_snapshots()
        if every is not None and float(stepper.time) >= next_ck - 1e-9 * dt:
            save(done)
            saved_at = done
            while next_ck <= float(stepper.time) + 1e-9 * dt:
                next_ck += every
        if progress is not None and (done % report == 0 or done == n_steps):
            progress(float(stepper.time), t_end)
    if checkpoint is not None and saved_at != n_steps:
        save(n_steps)


#: Arguments of :func:`~terramech.continuum.simulate_wheel` that do not change its result
#: (the hooks, and the solver's host threads and device), left out of the comparison.
NOT_COMPARED = frozenset(
    {
        "progress",
        "checkpoint",
        "checkpoint_every",
        "restart",
        "snapshots",
        "snapshot_every",
        "threads",
        "device",
    }
)


def auto_stepper(sim: Any, *, threads: int | None = None, device: str = "cpu") -> Any:
    """A :class:`~terramech.continuum.fast.WarpMPM` of ``sim`` where Warp can run it, else ``sim``.

    Parameters
    ----------
    sim : ReferenceMPM
        The built simulation (its wheel in ``bodies``).
    threads, device : int or None, str
        As :class:`~terramech.continuum.fast.WarpMPM` takes them.

    Returns
    -------
    WarpMPM or ReferenceMPM
        Warp when ``warp-lang`` imports and :class:`WarpMPM` accepts the soil model and the
        bodies (it raises :class:`~terramech.errors.ParameterError` for what it does not
        implement, e.g. a second body), else the numpy reference itself.

    Raises
    ------
    ParameterError
        ``device`` is not one this machine has (:func:`~terramech.continuum.fast.check_device`).
    """
    from terramech.continuum.fast import WarpMPM, check_device, warp_available

    check_device(device)  # a device this machine lacks is an error, not the reference
    if not warp_available():
        return sim
    try:
        return WarpMPM(sim, threads=threads, device=device)
    except ParameterError:
        return sim
