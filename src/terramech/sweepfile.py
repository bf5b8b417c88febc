"""Sweep case files: grids and samples of operating points in TOML (interface layer).

A **sweep case file** names the model and the values each input takes; the sweep is every
combination (a grid) or a sample over ranges. Numbers are SI (N, m, Pa, kg; degrees for
angles); strings may carry units, and ranges are strings ``"start:stop:step"`` with units
(``"2kN:8kN:0.5kN"``). Unknown keys at any level are errors naming the key and its section.
Every key is declared once in :mod:`terramech.schema` (:data:`~terramech.schema.MODEL_SWEEP`,
:data:`~terramech.schema.TRACTOR_SWEEP`, :data:`~terramech.schema.ROBOT_SWEEP`), which the
reader here uses and from which ``docs/formats/sweep.md`` and ``terramech schema sweep`` are
generated. A model sweep::

    title = "Rigid wheels on two sands"
    model = "bekker"                        # any registered model
    soil = ["wong-lete-sand", "my_sand.toml"]   # ids or soil files; or [[soil]] tables
                                            # (id/file + overrides, or the fields)
    load = "2kN:8kN:0.5kN"                  # a list, or a range with units
    slip = "-0.5:0.9:0.05"                  # as in curve case files

    [[wheel]]                               # one [wheel] or several [[wheel]]; or
    radius = "0.5m"                         # tyre = ["id", ...] / [[tyre]] tables
    width = "0.3m"                          # (top-level keys before the first table)
    [[wheel]]
    radius = "0.6m"
    width = "0.3m"

    [options]                               # model options: a value is fixed,
    bulldozing = [true, false]              # a list is a grid axis

    [run]
    chunk_points = 20000                    # operating points per chunk (resume unit)

``inflation_pressure = ["0.8bar", "1.2bar"]`` runs every tyre at each pressure. A sample
instead of a grid over load and slip (``design = "sample"``)::

    design = "sample"
    [sample]
    method = "lhs"                          # or "random"
    points = 100000
    seed = 1
    load = "1kN:8kN"                        # [low, high]: a range "low:high" or a list
    slip = [0.0, 0.6]

A robot sweep (:func:`terramech.vehicle.robot.robot_budget` at each point, one call per
point) starts from a robot case file (``terramech robot``'s format) and varies its
operation::

    model = "robot"
    robot = "lrv.toml"                      # robot, wheel, terrain, operation, options
    terrain = ["ding2015-lunar-soil"]       # optional: other terrains (ids or soil files)
    mass = ["600kg", "700kg"]               # optional
    slope = "0deg:20deg:5deg"               # a list or range is a grid axis,
    speed = ["1m/s", "2.5m/s"]              # one value replaces the case's
    gravity = "1.62m/s^2"                   # also acceleration, air_density, max_slip,
                                            # internal_resistance, step_friction

A tractor sweep (the ASABE D497 chain, :func:`terramech.vehicle.tractor.solve`)::

    model = "tractor"
    tractor = ["mf5290-bias", "my_tractor.toml"]  # catalogue ids or tractor files
    cone_index = ["0.8MPa", "1.2MPa", "1.6MPa"]
    drawbar_force = "0kN:40kN:0.5kN"
    front_ballast = ["0kg", "400kg"]        # optional, default 0
    rear_ballast = ["0kg", "800kg"]
    front_pressure = ["0.8bar", "1.1bar"]   # optional, default the tractor's
    rear_pressure = ["0.8bar", "1.1bar"]
    adjustment_factor = 1.0                 # optional: D497's K
    slope = "0deg"
    [[tyre_set]]                            # optional: other (matched) tyre sets
    front = "<catalogue tyre id>"
    rear = "<catalogue tyre id>"
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from terramech import catalogue, schema
from terramech._validation import read_toml
from terramech.analysis._points import DEFAULT_CHUNK_POINTS, SweepDesign, grid, sample
from terramech.analysis._vehicle_points import robot_grid, tractor_grid
from terramech.casefile import case_soil, resolve_soil, tyre_from_dict, wheel_from_dict
from terramech.errors import ParameterError
from terramech.running_gear import RigidWheel, Tyre
from terramech.schema import MAX_RANGE_VALUES, parse_range
from terramech.vehicle.tractor import Tractor

__all__ = [
    "MAX_RANGE_VALUES",
    "MODEL_SWEEP_KEYS",
    "ROBOT_SWEEP_KEYS",
    "SAMPLE_KEYS",
    "TRACTOR_SWEEP_KEYS",
    "load_sweep_case",
    "parse_range",
    "sweep_from_dict",
]

#: Top-level keys of a model sweep (declared in :data:`terramech.schema.MODEL_SWEEP`).
MODEL_SWEEP_KEYS = schema.MODEL_SWEEP.names
#: Top-level keys of a tractor sweep (:data:`~terramech.schema.TRACTOR_SWEEP`).
TRACTOR_SWEEP_KEYS = schema.TRACTOR_SWEEP.names
#: Top-level keys of a robot sweep (``model = "robot"``, :data:`~terramech.schema.ROBOT_SWEEP`).
ROBOT_SWEEP_KEYS = schema.ROBOT_SWEEP.names
#: Keys of the ``[sample]`` section (:data:`terramech.schema.SWEEP_SAMPLE`).
SAMPLE_KEYS = schema.SWEEP_SAMPLE.names
#: The robot_budget operation keys a robot sweep varies (the numbers of [operation]).
_OPERATION_KEYS = tuple(
    f.name for f in schema.ROBOT_SWEEP.fields if f.kind == "axis" and f.name != "mass"
)

_TOP = "the sweep (top level)"


def _gears(data: Mapping[str, Any]) -> list[RigidWheel | Tyre]:
    gears: list[RigidWheel | Tyre] = []
    for i, w in enumerate(data.get("wheel", ()), start=1):
        gears.append(wheel_from_dict(w, section=f"wheel {i}"))
    for i, t in enumerate(data.get("tyre", ()), start=1):
        gears.append(
            catalogue.tyre(t) if isinstance(t, str) else tyre_from_dict(t, section=f"tyre {i}")
        )
    if not gears:
        raise ParameterError("a sweep needs running gear: [[wheel]] or tyre entries")
    return gears


def _options(data: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, list[Any]]]:
    opts = data.get("options", {})
    fixed = {k: v for k, v in opts.items() if not isinstance(v, list)}
    axes = {k: v for k, v in opts.items() if isinstance(v, list)}
    for k, v in axes.items():
        if not v:
            raise ParameterError(f"option {k} in [options] is an empty list")
    return fixed, axes


def _chunk_points(data: Mapping[str, Any]) -> int:
    run = schema.read_fields(schema.SWEEP_RUN, data.get("run", {}), "[run]")
    return int(run.get("chunk_points", DEFAULT_CHUNK_POINTS))


def _tractors(data: Mapping[str, Any], base: Path | None) -> dict[str, Tractor]:
    if "tractor" not in data:
        raise ParameterError('a tractor sweep needs tractor = "<catalogue id>" or a file')
    machines: dict[str, Tractor] = {}
    for spec in data["tractor"]:
        if spec.lower().endswith(".toml"):
            p = Path(spec) if base is None or Path(spec).is_absolute() else base / spec
            machines[spec] = Tractor.from_toml(p)
        else:
            machines[spec] = Tractor.from_catalogue(spec)
    if "tyre_set" not in data:
        return machines
    out: dict[str, Tractor] = {}
    for i, raw in enumerate(data["tyre_set"], start=1):
        t = schema.read_fields(schema.SWEEP_TYRE_SET, raw, f"[[tyre_set]] {i}")
        front, rear = catalogue.tyre(t["front"]), catalogue.tyre(t["rear"])
        for label, m in machines.items():
            out[f"{label}, {t['front']} / {t['rear']}"] = m.with_tyres(front, rear)
    return out


def _robot_sweep(
    data: Mapping[str, Any],
    raw: Mapping[str, Any],
    base: Path | None,
    common: dict[str, Any],
    rc: Any = None,
) -> SweepDesign:
    from terramech.cli._robot import load_robot_case

    if rc is not None:
        if "robot" in data:
            raise ParameterError("give the robot case or robot (a file), not both")
        label = rc.robot.name or rc.title or "robot"
    else:
        if "robot" not in data:
            raise ParameterError('a robot sweep needs robot = "<robot case file>.toml"')
        spec = data["robot"]
        path = Path(spec) if base is None or Path(spec).is_absolute() else base / spec
        rc = load_robot_case(path)
        label = rc.robot.name or rc.title or path.stem
    terrains: Any = rc.terrain
    if "terrain" in data:
        terrains = [resolve_soil(t, base) for t in data["terrain"]]
    fixed: dict[str, Any] = {}
    others: dict[str, Any] = {}
    for key, value in rc.operation.items():
        (fixed if key in _OPERATION_KEYS else others)[key] = value
    axes: dict[str, list[float]] = {}
    for key in _OPERATION_KEYS:
        if key not in data:
            continue
        fixed.pop(key, None)
        given = raw[key]
        if isinstance(given, list) or (isinstance(given, str) and ":" in given):
            axes[key] = data[key].tolist()
        else:
            fixed[key] = float(data[key][0])
    return robot_grid(
        {label: rc.robot},
        terrains,
        operation=fixed,
        operation_grid=axes,
        mass=data.get("mass"),
        **others,
        **rc.options,
        **{
            "title": common["title"] or rc.title,
            **{k: common[k] for k in ("chunk_points", "case")},
        },
    )


def sweep_from_dict(
    data: Mapping[str, Any],
    *,
    where: str = "sweep case",
    base_dir: str | os.PathLike[str] | None = None,
    text: str = "",
    robot_case: Any = None,
) -> SweepDesign:
    """Build a :class:`~terramech.analysis.sweep.SweepDesign` from a parsed sweep case file.

    Parameters
    ----------
    data : mapping
        The TOML's tables (see the module docstring).
    where : str
        Named in error messages (the file).
    base_dir : path-like, optional
        Directory that soil and tractor file paths are relative to.
    text : str
        The file's text, recorded in the sweep's output.
    robot_case : RobotCase, optional
        A robot sweep's robot case (:func:`terramech.cli._robot.robot_case_from_dict`),
        given instead of the file ``robot`` names (the web API, which reads no files).

    Raises
    ------
    ParameterError
        Unknown keys (naming the key and its section), missing or bad values.
    UnknownModelError
        Unknown model, soil, tyre or tractor id.
    """
    base = None if base_dir is None else Path(base_dir)
    with schema.located(where):
        if "model" not in data:
            raise ParameterError('a sweep must name its model, e.g. model = "bekker"')
        model = data["model"]
        if not isinstance(model, str):
            raise ParameterError(f"model must be a string, got {model!r}")
        raw = data
        data = schema.read_fields(schema.sweep_table(model), raw, _TOP, check_required=False)
        design = data.get("design", "grid")
        common: dict[str, Any] = {
            "chunk_points": _chunk_points(data),
            "case": text,
            "title": data.get("title", ""),
        }
        if model == "tractor":
            if design != "grid":
                raise ParameterError("a tractor sweep is a grid (design = 'grid')")
            for key in ("cone_index", "drawbar_force"):
                if key not in data:
                    raise ParameterError(f"a tractor sweep needs {key}")
            axes = {
                k: data[k]
                for k in ("front_ballast", "rear_ballast", "front_pressure", "rear_pressure")
                if k in data
            }
            return tractor_grid(
                _tractors(data, base),
                cone_index=data["cone_index"],
                drawbar_force=data["drawbar_force"],
                adjustment_factor=data.get("adjustment_factor", 1.0),
                slope=data.get("slope", 0.0),
                **axes,
                **common,
            )
        if model == "robot":
            if design != "grid":
                raise ParameterError("a robot sweep is a grid (design = 'grid')")
            return _robot_sweep(data, raw, base, common, robot_case)
        if "soil" not in data:
            raise ParameterError("a sweep needs soil (ids, files, or [[soil]] tables)")
        soils = [case_soil(v, base) for v in data["soil"]]
        gears = _gears(data)
        fixed, option_axes = _options(data)
        pressure = data.get("inflation_pressure")
        if design == "grid":
            if "sample" in data:
                raise ParameterError("[sample] goes with design = 'sample'")
            for key in ("load", "slip"):
                if key not in data:
                    raise ParameterError(f'a grid sweep needs {key}, e.g. load = "2kN:8kN:1kN"')
            return grid(
                model,
                soil=soils,
                gear=gears,
                load=data["load"],
                slip=data["slip"],
                options=fixed,
                option_grid=option_axes,
                inflation_pressure=pressure,
                **common,
            )
        for key in ("load", "slip"):
            if key in data:
                raise ParameterError(
                    f"a sample's {key} range goes in [sample] ({key} = [low, high]), "
                    "not at the top level"
                )
        if "sample" not in data:
            raise ParameterError("design = 'sample' needs a [sample] section")
        smp = schema.read_fields(schema.SWEEP_SAMPLE, data["sample"], "[sample]")
        return sample(
            model,
            soil=soils,
            gear=gears,
            load=smp["load"],
            slip=smp["slip"],
            points=smp["points"],
            method=smp.get("method", "lhs"),
            seed=smp.get("seed"),
            options=fixed,
            option_grid=option_axes,
            inflation_pressure=pressure,
            **common,
        )


def load_sweep_case(path: str | os.PathLike[str]) -> SweepDesign:
    """Read a sweep case file (see the module docstring for the format).

    Parameters
    ----------
    path : str or path-like
        The file; soil and tractor file paths are relative to its directory.

    Returns
    -------
    SweepDesign
        Ready for :func:`terramech.analysis.sweep.run`; its ``case`` holds the file's text.

    Raises
    ------
    ParameterError
        Invalid TOML, an unknown key (naming the key and its section), a bad value.
    UnknownModelError
        Unknown model, soil, tyre or tractor id.
    OSError
        The file cannot be read.
    """
    p = Path(path)
    data = read_toml(p, what="sweep case file")
    text = p.read_text("utf-8")
    return sweep_from_dict(data, where=str(p), base_dir=p.parent, text=text)
