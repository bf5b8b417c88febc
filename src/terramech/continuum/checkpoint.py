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

**Writing** is atomic (:func:`terramech._files.atomic_writer`): each save goes to a new
temporary file with a unique name in the checkpoint's directory, which is ``fsync``-ed and then
renamed over ``path`` (and the directory ``fsync``-ed), so an interrupted write never leaves a
truncated checkpoint and concurrent saves to one path never collide (the last rename wins).

**Reading** (:func:`load_checkpoint`) treats the file as untrusted input: the small ``meta``
record is read first and checked (format, version, and with ``parameters=`` the call's
parameters) before any array; every member's size is checked from the zip's declared sizes
and each array's ``.npy`` header against a budget the metadata implies (particles, steps and
grid nodes, :func:`size_budget`), so a crafted file cannot make it decompress gigabytes;
object arrays are refused (``allow_pickle=False``). :func:`restore_wheel` refuses wheel state
that would set what the call's arguments set (the radius, the width, ...) or that has another
shape than the wheel being built.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from terramech._files import atomic_writer
from terramech.errors import ParameterError

__all__ = [
    "FORMAT",
    "MAX_MEMBERS",
    "MAX_META_BYTES",
    "VERSION",
    "Checkpoint",
    "check_parameters",
    "claim_checkpoint",
    "jsonable",
    "load_checkpoint",
    "material_parameters",
    "read_meta",
    "restore_wheel",
    "run_steps",
    "save_checkpoint",
    "size_budget",
    "snapshot_schedule",
    "wheel_state",
]

Array = NDArray[np.float64]

#: Format name and version written into every checkpoint's ``meta``.
FORMAT = "terramech-wheel-checkpoint"
VERSION = 1

#: The largest ``meta`` record read [bytes] (a real one is a few kB: the parameters and
#: the wheel's state kinds).
MAX_META_BYTES = 16 << 20

#: The most members a checkpoint may hold [-] (a real one holds about 40).
MAX_MEMBERS = 10_000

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


def _decode(spec: Any, key: str, arrays: Mapping[str, Any]) -> Any:
    if not isinstance(spec, Mapping) or not isinstance(spec.get("t"), str):
        raise ParameterError(f"checkpointed state {key!r} has no valid kind record")
    t = spec["t"]

    def stored() -> Any:
        if key not in arrays:
            raise ParameterError(f"the checkpoint lacks the array of its state {key!r}")
        return arrays[key]

    if t == "array":
        return np.array(stored(), copy=True)
    if t == "none":
        return None
    if t in ("bool", "int", "float"):
        value = np.asarray(stored())
        if value.ndim != 0 or value.dtype.kind not in "biuf":
            raise ParameterError(f"checkpointed state {key!r} is not one number")
        return {"bool": bool, "int": int, "float": float}[t](value)
    if t == "str":
        if not isinstance(spec.get("v"), str):
            raise ParameterError(f"checkpointed state {key!r} has no text")
        return str(spec["v"])
    if t == "rows":
        rows = np.asarray(stored())
        if rows.ndim != 2 or rows.dtype.kind not in "biuf":
            raise ParameterError(f"checkpointed state {key!r} is not a table of numbers")
        return [[float(x) for x in row] for row in rows]
    if t in ("list", "tuple"):
        if not isinstance(spec.get("items"), list):
            raise ParameterError(f"checkpointed state {key!r} has no item list")
        items = [_decode(s, f"{key}/{i}", arrays) for i, s in enumerate(spec["items"])]
        return items if t == "list" else tuple(items)
    if t == "dict":
        if not isinstance(spec.get("items"), Mapping):
            raise ParameterError(f"checkpointed state {key!r} has no item table")
        return {str(k): _decode(s, f"{key}/{k}", arrays) for k, s in spec["items"].items()}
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


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def restore_wheel(wheel: Any, arrays: Mapping[str, Any], kinds: Mapping[str, Any]) -> None:
    """Set the state saved by :func:`wheel_state` on an identically built body.

    Nothing is set unless every saved attribute passes the checks below, so a refused
    checkpoint leaves the body as it was built.

    Parameters
    ----------
    wheel : RigidWheel
        A body built from the same call (its ``init`` fields are the saved run's).
    arrays, kinds : mapping
        The two results of :func:`wheel_state`.

    Raises
    ------
    ParameterError
        The body has a state attribute the checkpoint lacks (another terramech version);
        the checkpoint sets one of the body's ``init`` fields (``radius``, ``width``, ...:
        what the call's arguments set, never a checkpoint's state; the message names the
        field with both values); a saved array has another shape than the body's, or a
        saved number is not a number; a kind record is malformed.
    """
    if not isinstance(kinds, Mapping):
        raise ParameterError("the checkpoint's wheel_kinds is not a table")
    skip = _init_fields(wheel)
    name_of = type(wheel).__name__
    preset = sorted(k for k in kinds if k in skip)
    if preset:
        key = preset[0]
        try:
            saved = _short(jsonable(_decode(kinds[key], key, arrays)))
        except ParameterError:
            saved = "unreadable"
        mine = _short(jsonable(getattr(wheel, key, None)))
        raise ParameterError(
            f"the checkpoint's wheel state would set {name_of}.{key} (checkpoint {saved}, "
            f"this call's wheel {mine}), which comes from the call's arguments, never from a "
            "checkpoint; this file was not written by a run of this wheel"
        )
    bad_names = [k for k in kinds if not (isinstance(k, str) and k.isidentifier())]
    if bad_names or any(k.startswith("__") for k in kinds):
        raise ParameterError(
            f"the checkpoint's wheel state has a name that is no attribute: "
            f"{(bad_names or [k for k in kinds if k.startswith('__')])[0]!r}"
        )
    missing = sorted(k for k in vars(wheel) if k not in skip and k not in kinds)
    if missing:
        raise ParameterError(
            f"the checkpoint holds no {name_of} state {missing} (written by "
            "another terramech version?)"
        )
    values: dict[str, Any] = {}
    for name, spec in kinds.items():
        value = _decode(spec, name, arrays)
        current = vars(wheel).get(name)
        if isinstance(current, np.ndarray) and (
            not isinstance(value, np.ndarray) or value.shape != current.shape
        ):
            got = value.shape if isinstance(value, np.ndarray) else type(value).__name__
            raise ParameterError(
                f"the checkpoint's wheel state {name!r} has shape {got}, this call's "
                f"{name_of} has {current.shape}: not a checkpoint of this wheel"
            )
        if _is_number(current) and not _is_number(value):
            raise ParameterError(
                f"the checkpoint's wheel state {name!r} is {value!r}, this call's {name_of} "
                f"holds a number there"
            )
        values[name] = value
    for name, value in values.items():
        setattr(wheel, name, value)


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
        The file (any name; written to a uniquely named temporary file in its directory,
        fsync-ed and renamed over it: :func:`terramech._files.atomic_writer`).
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
    with atomic_writer(path, "wb") as fh:
        np.savez(fh, **arrays)
    return path


def _depth(value: Any, limit: int = 32) -> int:
    """How deeply dicts and lists nest in parsed JSON (iteratively), stopping past ``limit``."""
    deepest, stack = 0, [(value, 0)]
    while stack and deepest <= limit:
        item, d = stack.pop()
        if isinstance(item, dict | list):
            children = list(item.values()) if isinstance(item, dict) else item
            deepest = max(deepest, d + 1)
            stack.extend((c, d + 1) for c in children)
    return deepest


def _count(parameters: Mapping[str, Any], key: str) -> int:
    value = parameters.get(key, 0)
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ParameterError(f"the checkpoint's parameter {key!r} is not a count: {value!r}")
    return value


def size_budget(parameters: Mapping[str, Any], steps: int) -> int:
    """The most bytes of arrays a checkpoint of such a run can hold [bytes].

    Generous by design and proportional to the run: 64 float64 values per particle, per
    step (the history rows) and per grid node, plus 16 MiB for the fixed-size state (the
    wheel's block sums). A checkpoint that declares more is refused before anything is
    decompressed.

    Parameters
    ----------
    parameters : mapping
        The run's parameters: ``particles`` [-], and when present ``dx`` [m], ``bed``
        (length, depth) [m] and ``headroom`` [m] for the grid.
    steps : int
        Steps of the whole run [-].

    Returns
    -------
    int

    Examples
    --------
    >>> size_budget({"particles": 144, "dx": 0.05, "bed": [0.6, 0.15], "headroom": 0.1}, 315)
    17146368
    """
    n = _count(parameters, "particles")
    nodes = 0.0
    dx, bed, head = parameters.get("dx"), parameters.get("bed"), parameters.get("headroom", 0.0)
    numbers: tuple[Any, ...] = (
        dx,
        head,
        *(bed if isinstance(bed, list | tuple) and len(bed) == 2 else ()),
    )
    if len(numbers) == 4 and all(_is_number(v) and math.isfinite(float(v)) for v in numbers):
        d, h, length, depth = (float(v) for v in numbers)
        if d > 0 and length >= 0 and depth >= 0 and h >= 0:
            nodes = (length / d + 8.0) * ((depth + h) / d + 8.0)
    elements = 64 * (n + int(steps) + 2) + 64 * min(nodes, 1e15)
    return int(8 * elements) + (16 << 20)


def _open_npz(path: Path, kind: str) -> zipfile.ZipFile:
    """Open ``path`` as a zip of arrays without reading any member; ``kind`` names what it
    should be in the errors ("checkpoint", "snapshot")."""
    if not path.is_file():
        raise FileNotFoundError(2, "No such file or directory", str(path))
    try:
        return zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise ParameterError(f"{path} is not a terramech {kind} (.npz): {exc}") from None


def _read_member(zf: zipfile.ZipFile, info: zipfile.ZipInfo, path: Path) -> NDArray[Any]:
    """One ``.npy`` member, its header checked against the zip's declared size first."""
    fmt = np.lib.format
    with zf.open(info) as fh:
        try:
            version = fmt.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = fmt.read_array_header_1_0(fh)
            elif version == (2, 0):
                shape, _, dtype = fmt.read_array_header_2_0(fh)
            else:
                raise ValueError(f"npy format version {version}")
        except ValueError as exc:
            raise ParameterError(
                f"{path}: member {info.filename!r} is not a numpy array ({exc})"
            ) from None
        if dtype.hasobject:
            raise ParameterError(
                f"{path}: member {info.filename!r} holds Python objects, which a checkpoint "
                "never does (they are not unpickled)"
            )
        nbytes = math.prod(shape) * dtype.itemsize
        if nbytes > info.file_size:
            raise ParameterError(
                f"{path}: member {info.filename!r} declares a {shape} array of {nbytes} bytes "
                f"in a member of {info.file_size} bytes"
            )
    with zf.open(info) as fh:
        try:
            return np.asarray(fmt.read_array(fh, allow_pickle=False))
        except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
            raise ParameterError(f"{path}: member {info.filename!r} is damaged ({exc})") from None


def _read_meta(zf: zipfile.ZipFile, members: Mapping[str, zipfile.ZipInfo], path: Path) -> Any:
    info = members.get("meta")
    if info is None:
        raise ParameterError(f"{path} is not a terramech checkpoint (no meta record)")
    if info.file_size > MAX_META_BYTES:
        raise ParameterError(
            f"{path}: its meta record declares {info.file_size} bytes, more than the "
            f"{MAX_META_BYTES >> 20} MiB a checkpoint's metadata can be"
        )
    record = _read_member(zf, info, path)
    if record.ndim != 0 or record.dtype.kind not in "US":
        raise ParameterError(f"{path} is not a terramech checkpoint (no meta record)")
    try:
        meta = json.loads(str(record))
    except (ValueError, RecursionError):
        raise ParameterError(f"{path} is not a terramech checkpoint (no meta record)") from None
    return meta


def _check_meta(meta: Any, path: Path) -> None:
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ParameterError(f"{path} is not a terramech wheel checkpoint")
    if meta.get("version") != VERSION:
        raise ParameterError(
            f"checkpoint {path} has format version {meta.get('version')}, this terramech "
            f"reads version {VERSION}"
        )
    if _depth(meta) > 32:
        raise ParameterError(f"checkpoint {path}: its meta record nests too deeply")
    kinds = {
        "parameters": dict,
        "wheel_kinds": dict,
        "solver": str,
        "step": int,
        "steps": int,
        "time": int | float,
    }
    for key, kind in kinds.items():
        value = meta.get(key)
        if not isinstance(value, kind) or isinstance(value, bool):
            raise ParameterError(f"checkpoint {path}: its meta record has no valid {key!r}")
    if not (0 <= meta["step"] <= meta["steps"]):
        raise ParameterError(
            f"checkpoint {path}: step {meta['step']} is not within the run's {meta['steps']}"
        )
    if not isinstance(meta.get("info", {}), dict):
        raise ParameterError(f"checkpoint {path}: its meta record has no valid 'info'")


def read_meta(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The checked ``meta`` record of a checkpoint alone; no array is read.

    See :func:`load_checkpoint` for the checks.

    Raises
    ------
    FileNotFoundError
        No such file.
    ParameterError
        Not a terramech wheel checkpoint of this format version.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "No such file or directory", str(path))
    try:
        with zipfile.ZipFile(path) as zf:
            members = {i.filename[:-4]: i for i in zf.infolist() if i.filename.endswith(".npy")}
            meta = _read_meta(zf, members, path)
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise ParameterError(f"{path} is not a terramech checkpoint (.npz): {exc}") from None
    _check_meta(meta, path)
    return dict(meta)


def claim_checkpoint(
    path: str | os.PathLike[str],
    parameters: Mapping[str, Any],
    *,
    restart: str | os.PathLike[str] | None = None,
) -> None:
    """Refuse, before a run, a checkpoint file that would overwrite another run's file.

    A run may write its checkpoint over the file it restarts from, over a checkpoint of the
    same run (same parameters: a rerun) and where no file is; anything else that exists
    there (another run's checkpoint, a file that is no checkpoint, a directory) is an error,
    so that a mistyped path cannot destroy it.

    Parameters
    ----------
    path : path-like
        The checkpoint file the run will write.
    parameters : mapping
        The run's parameters.
    restart : path-like or None
        The checkpoint the run restarts from.

    Raises
    ------
    ParameterError
        Naming the file and why it is not this run's.
    """
    p = Path(path)
    if p.is_dir():
        raise ParameterError(f"checkpoint {str(p)!r} is a directory; give a file name")
    if not p.exists():
        if not p.parent.is_dir():
            raise ParameterError(
                f"checkpoint {str(p)!r}: the directory {str(p.parent)!r} does not exist"
            )
        return
    if restart is not None and Path(restart).resolve() == p.resolve():
        return
    tail = "; give another file, or remove it first (terramech simulate --overwrite does)"
    try:
        meta = read_meta(p)
        check_parameters(meta["parameters"], parameters, source=f"checkpoint {p}")
    except ParameterError as exc:
        why = str(exc)
        marker = "its parameters differ from this call's in "
        if marker in why:
            why = "another run's checkpoint (it differs in " + why.split(marker, 1)[1]
            why = why.split("; restart with", 1)[0] + ")"
        else:
            why = f"not a checkpoint of this run ({why})"
        raise ParameterError(f"checkpoint file {p} exists and is {why}{tail}") from None


def load_checkpoint(
    path: str | os.PathLike[str], *, parameters: Mapping[str, Any] | None = None
) -> Checkpoint:
    """Read a checkpoint written by :func:`save_checkpoint`, metadata first (no pickle).

    The file is untrusted input. In this order: the zip's directory (at most
    :data:`MAX_MEMBERS` members); the ``meta`` record (at most :data:`MAX_META_BYTES`),
    its format, version and fields; with ``parameters``, their equality with the
    checkpoint's (:func:`check_parameters`); the declared uncompressed size of all arrays
    against :func:`size_budget` of the (checked) parameters; then each array, its ``.npy``
    header checked against its member's declared size before it is read.

    Parameters
    ----------
    path : path-like
        The file.
    parameters : mapping or None
        The restarting call's parameters: compared with the checkpoint's before any array
        is read, so a checkpoint of another run is refused without decompressing it.

    Returns
    -------
    Checkpoint

    Raises
    ------
    FileNotFoundError
        No such file.
    ParameterError
        The file is not a terramech wheel checkpoint of this format version, its metadata
        is malformed, its parameters differ from ``parameters``, it declares more data
        than such a run holds, or an array is damaged or holds Python objects.
    """
    path = Path(path)
    with _open_npz(path, "checkpoint") as zf:
        infos = zf.infolist()
        if len(infos) > MAX_MEMBERS:
            raise ParameterError(
                f"{path}: {len(infos)} members, more than a checkpoint holds ({MAX_MEMBERS})"
            )
        members = {i.filename[:-4]: i for i in infos if i.filename.endswith(".npy")}
        meta = _read_meta(zf, members, path)
        _check_meta(meta, path)
        if parameters is not None:
            check_parameters(meta["parameters"], parameters, source=f"checkpoint {path}")
        budget = size_budget(meta["parameters"], meta["steps"])
        wanted = {k: i for k, i in members.items() if k.startswith(("solver/", "wheel/"))}
        declared = sum(i.file_size for i in wanted.values())
        if declared > budget:
            raise ParameterError(
                f"checkpoint {path} declares {declared} bytes of arrays, more than the "
                f"{budget} bytes a run of {meta['parameters'].get('particles', 0)} particles "
                f"and {meta['steps']} steps can hold: refused unread"
            )
        data = {k: _read_member(zf, i, path) for k, i in wanted.items()}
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

    Notes
    -----
    Before the first step, the outputs are claimed: a ``checkpoint`` file that exists must
    be ``restart`` or a checkpoint of the same parameters (:func:`claim_checkpoint`), and a
    ``snapshots`` directory that holds snapshots must hold this run's
    (:func:`~terramech.continuum.snapshots.claim_directory`); otherwise a
    :class:`~terramech.errors.ParameterError` is raised and nothing is overwritten.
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
    if checkpoint is not None:
        claim_checkpoint(checkpoint, parameters, restart=restart)
    if snapshots is not None:
        from terramech.continuum.snapshots import claim_directory

        claim_directory(snapshots, parameters)
    start = 0
    if restart is not None:
        ck = load_checkpoint(restart, parameters=parameters)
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


def auto_stepper(
    sim: Any, *, threads: int | None = None, device: str = "cpu", warp: Any = None
) -> Any:
    """A :class:`~terramech.continuum.fast.WarpMPM` of ``sim`` where Warp can run it, else ``sim``.

    Parameters
    ----------
    sim : ReferenceMPM or ReferenceMPM3D
        The built simulation (its wheel in ``bodies``).
    threads, device : int or None, str
        As :class:`~terramech.continuum.fast.WarpMPM` takes them.
    warp : type or None
        The Warp solver to try (None: :class:`~terramech.continuum.fast.WarpMPM`; 3D:
        :class:`~terramech.continuum.fast3d.WarpMPM3D`).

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
        return (warp or WarpMPM)(sim, threads=threads, device=device)
    except ParameterError:
        return sim
