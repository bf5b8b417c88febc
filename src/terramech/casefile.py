"""TOML case and soil files (interface layer, beside :mod:`terramech.cli`).

A **soil file** holds the fields of a :class:`~terramech.terrain.soil.Soil`::

    name = "my loam"
    source = "plate-sinkage tests, May 2024"
    k_c = 2.79e3             # [N m^-(n+1)]; or "2.79 kN/m^1.8"
    k_phi = 1.4155e5         # [N m^-(n+2)]; or "141.55 kN/m^2.8"
    n = 0.8
    cohesion = "1.72kPa"     # numbers are SI (Pa); strings may carry a unit
    friction_angle = "29deg"
    shear_deformation_modulus = "25mm"

A **case file** names everything a traction curve needs, the model explicitly::

    model = "bekker"
    load = "4kN"                 # or a list, ["3kN", "5kN"], for a family of curves
    slip = "-0.5:0.9:0.05"       # or a list of numbers

    [soil]                       # id = catalogue soil (other keys override its fields),
    id = "shibly2005-dry-sand"   # or file = "my_soil.toml", or the fields themselves

    [wheel]                      # a rigid wheel, or instead:
    radius = "500mm"
    width = "300mm"

    # [tyre]                     # id = "michelin-12.5-20-xl", or size = "12.5-20",
    # size = "12.5-20"           # plus any Tyre field (inflation_pressure = "1.4bar", ...)

    [options]                    # keyword options of the model
    bulldozing = false

A **tractor file** describes a tractor for ``terramech tractor FILE.toml``
(:func:`load_tractor_file`).

Numbers are SI (N, m, Pa, kg; degrees for angles); strings go through
:func:`terramech.units.parse_quantity`. Unknown keys at any level are errors that name the key
and its section. Every key is declared once in :mod:`terramech.schema`, which the readers
here use and from which the reference pages ``docs/formats/*.md`` and ``terramech schema
KIND`` are generated.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from terramech import catalogue, schema
from terramech._validation import check_range, read_toml, reject_unknown
from terramech.curve import TractionCurve
from terramech.errors import ParameterError
from terramech.kinematics import check_slip
from terramech.registry import DEFAULT_SLIP, check_options, get_model, traction_curve
from terramech.running_gear import RigidWheel, Tyre
from terramech.terrain.soil import Soil
from terramech.terrain.surface import RigidSurface
from terramech.vehicle.tractor import Tractor

__all__ = [
    "CASE_KEYS",
    "DEFAULT_CASE_FILE",
    "MAX_CASE_POINTS",
    "TYRE_FIELD_UNITS",
    "Case",
    "case_from_dict",
    "case_soil",
    "default_case",
    "load_case",
    "load_soil_file",
    "load_tractor_file",
    "resolve_soil",
    "soil_from_dict",
    "tractor_from_dict",
    "tyre_from_dict",
    "wheel_from_dict",
]

#: The most operating points (loads x slips) one case computes [-]: ten curves of 10 000
#: slips. Beyond it a run would take minutes and gigabytes (Wong-Reece holds about 8 kB per
#: point), so the case is refused with a message saying so.
MAX_CASE_POINTS = 100_000

#: Top-level keys of a case file (declared in :data:`terramech.schema.CASE`).
CASE_KEYS = schema.CASE.names

#: Tyre field -> pint unit for strings that carry one (from :data:`terramech.schema.TYRE`).
TYRE_FIELD_UNITS: dict[str, str] = {
    f.name: f.unit for f in schema.TYRE.fields if f.kind == "quantity" and f.unit
}


# --------------------------------------------------------------------------- helpers
#: Prefix errors (and deprecated-key warnings) raised inside with the file: schema.located.
_where = schema.located


def _reject_unknown_keys(section: str, given: Iterable[str], allowed: Iterable[str]) -> None:
    reject_unknown("key", given, allowed, section=section)


_read_toml = read_toml


def _as_table(section: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, Mapping):
        raise ParameterError(f"{section} must be a table, got {value!r}")
    return dict(value)


# --------------------------------------------------------------------------- soils
def _soil_fields(
    section: str, data: Mapping[str, Any], n: float | None, table: schema.Table = schema.SOIL
) -> dict[str, Any]:
    """Convert soil fields as :data:`terramech.schema.SOIL` declares them (k_c and k_phi
    with a unit in units that depend on n)."""
    return schema.read_fields(table, data, section, n=n, check_required=False)


def soil_from_dict(data: Mapping[str, Any], *, section: str = "soil file") -> Soil:
    """A :class:`Soil` from a mapping of fields (numbers SI, strings may carry units)."""
    return Soil.from_dict(_soil_fields(section, data, None))


def load_soil_file(path: str | os.PathLike[str]) -> Soil:
    """Read a soil from a TOML file of :class:`Soil` fields.

    Parameters
    ----------
    path : str or path-like
        The file. Keys are the Soil fields (``k_c``, ``k_phi``, ``n``, ``cohesion``,
        ``friction_angle``, ``shear_deformation_modulus``, ``cone_index``, ``bulk_density``,
        ..., ``name``, ``source``); numbers are SI (degrees for ``friction_angle``), strings
        may carry units (``"1.04kPa"``, ``"28deg"``, ``"25mm"``; ``k_c`` and ``k_phi`` as
        ``"0.99 kN/m^2.1"`` with the exponent n + 1, n + 2). A file holding one ``[soil]``
        table is read as well.

    Returns
    -------
    Soil

    Raises
    ------
    ParameterError
        Invalid TOML, an unknown key (the message lists the allowed keys), a bad value.
    MissingParameterError
        A required field (k_c, k_phi, n, cohesion, friction_angle) is missing.
    OSError
        The file cannot be read.
    """
    p = Path(path)
    data = _read_toml(p, what="soil file")
    if set(data) == {"soil"} and isinstance(data["soil"], Mapping):
        data = dict(data["soil"])
    with _where(str(p)):
        soil = soil_from_dict(data, section="soil file")
    if not soil.name and not soil.id:
        soil = soil.replace(name=p.stem)
    return soil


def resolve_soil(spec: str, base_dir: str | os.PathLike[str] | None = None) -> Soil | RigidSurface:
    """A terrain from a catalogue id (``"shibly2005-dry-sand"``) or a TOML soil file path.

    A spec ending in ``.toml``, or naming an existing file, is read as a soil file (relative
    to ``base_dir`` if given); a rigid-surface id (``"wong-asphalt-concrete-dry"``, see
    :func:`terramech.catalogue.surface_ids`) gives a
    :class:`~terramech.terrain.surface.RigidSurface` for the models on a rigid surface;
    anything else is looked up as a catalogue soil.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise ParameterError(f"soil must be a catalogue id or a .toml file, got {spec!r}")
    path = Path(spec)
    if base_dir is not None and not path.is_absolute():
        path = Path(base_dir) / path
    if spec.lower().endswith(".toml") or path.is_file():
        return load_soil_file(path)
    if spec in catalogue.surface_ids():
        return catalogue.surface(spec)
    return catalogue.soil(spec)


def _soil_file(name: str, base_dir: Path | None) -> Soil:
    path = Path(name)
    if base_dir is not None and not path.is_absolute():
        path = base_dir / path
    return load_soil_file(path)


def case_soil(
    value: str | Mapping[str, Any], base_dir: str | os.PathLike[str] | None = None
) -> Soil | RigidSurface:
    """The terrain of a case file's ``soil``: a string (:func:`resolve_soil`) or a ``[soil]``
    table (:data:`terramech.schema.CASE_SOIL`: ``id`` or ``file`` with field overrides, or
    the fields themselves).

    Parameters
    ----------
    value : str or mapping
        The TOML value.
    base_dir : path-like, optional
        Directory that soil file paths are relative to.

    Raises
    ------
    ParameterError
        An unknown key, id and file together, a bad value.
    UnknownModelError
        An unknown catalogue id.
    """
    base = None if base_dir is None else Path(base_dir)
    if isinstance(value, str):
        return resolve_soil(value, base)
    return _case_soil_table(value, base)


def _case_soil_table(value: Any, base_dir: Path | None) -> Soil | RigidSurface:
    data = _as_table("[soil]", value)
    if set(data) == {"id"} and data["id"] in catalogue.surface_ids():
        return catalogue.surface(data["id"])
    _reject_unknown_keys("[soil]", data, schema.CASE_SOIL.names)
    if "id" in data and "file" in data:
        raise ParameterError("[soil] takes id or file, not both")
    for ref_key in ("id", "file"):
        if ref_key not in data:
            continue
        ref = data.pop(ref_key)
        if not isinstance(ref, str):
            raise ParameterError(f"{ref_key} in [soil] must be a string, got {ref!r}")
        base = catalogue.soil(ref) if ref_key == "id" else _soil_file(ref, base_dir)
        if not data:
            return base
        return base.replace(**_soil_fields("[soil]", data, base.n, schema.CASE_SOIL))
    return Soil.from_dict(_soil_fields("[soil]", data, None, schema.CASE_SOIL))


_case_soil = case_soil  # the name cli/_robot.py imports


# --------------------------------------------------------------------------- running gear
def wheel_from_dict(data: Mapping[str, Any], *, section: str = "[wheel]") -> RigidWheel:
    """A :class:`RigidWheel` from ``radius``, ``width`` (required), ``grouser_height``,
    ``grouser_count`` and ``name``; lengths as numbers [m] or strings with units
    (:data:`terramech.schema.WHEEL`)."""
    return RigidWheel(**schema.read_fields(schema.WHEEL, data, section))


def tyre_from_dict(data: Mapping[str, Any], *, section: str = "[tyre]") -> Tyre:
    """A :class:`Tyre`: a catalogue ``id`` with overrides, a ``size`` code with fields
    (and ``aspect_ratio``), or every dimension given."""
    fields = schema.read_fields(schema.TYRE, data, section, check_required=False)
    tyre_id = fields.get("id")
    size = fields.pop("size", None)
    aspect = fields.pop("aspect_ratio", None)
    if tyre_id is not None and size is not None:
        raise ParameterError(f"{section} takes id (a catalogue tyre) or size, not both")
    if tyre_id is not None:
        if aspect is not None:
            raise ParameterError(f"aspect_ratio in {section} goes with size, not with id")
        del fields["id"]
        return catalogue.tyre(tyre_id, **fields)
    if size is not None:
        if not isinstance(size, str):
            raise ParameterError(f"size in {section} must be a string such as '12.5-20'")
        return Tyre.from_size(size, aspect_ratio=aspect, **fields)
    if aspect is not None:
        raise ParameterError(f"aspect_ratio in {section} goes with size")
    for key in ("section_width", "overall_diameter", "rim_diameter"):
        if key not in fields:
            raise ParameterError(f"{section} needs id, size, or {key} [m]")
    return Tyre(**fields)


# --------------------------------------------------------------------------- cases
@dataclass(frozen=True, eq=False)
class Case:
    """Everything one traction-curve prediction needs.

    Parameters
    ----------
    model : str
        Registry name of the model.
    running_gear : RigidWheel or Tyre
        What rolls.
    soil : Soil
        The terrain.
    load : ndarray
        Vertical load(s) [N], one-dimensional; several give a family of curves.
    slip : ndarray, optional
        ASAE S296 travel reduction [-]; None for the registry's default grid.
    options : dict
        Model options.
    title, description : str
        Free text from the case file.
    source : str
        Where the case came from (a path, or ``"packaged default case"``).
    """

    model: str
    running_gear: RigidWheel | Tyre
    soil: Soil | RigidSurface
    load: NDArray[np.float64]
    slip: NDArray[np.float64] | None = None
    options: dict[str, Any] = field(default_factory=dict)
    title: str = ""
    description: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        get_model(self.model)
        load = np.atleast_1d(check_range("load", self.load, unit="N", gt=0.0)).astype(float)
        if load.ndim != 1:
            raise ParameterError(f"case load must be a number or a list, got shape {load.shape}")
        object.__setattr__(self, "load", load)
        if self.slip is not None:
            slip = np.atleast_1d(check_slip(self.slip)).astype(float)
            if slip.ndim != 1 or slip.size == 0:
                raise ParameterError("case slip must be a non-empty list of numbers")
            object.__setattr__(self, "slip", slip)
        n_slip = DEFAULT_SLIP.size if self.slip is None else self.slip.size
        if load.size * n_slip > MAX_CASE_POINTS:
            raise ParameterError(
                f"the case has {load.size} load(s) x {n_slip} slip(s) = "
                f"{load.size * n_slip:,} operating points; at most {MAX_CASE_POINTS:,} "
                "allowed (give fewer loads or a coarser slip step)"
            )
        # names and types (a boolean option takes true/false only, never "false"), checked
        # here so that a case file's mistake is reported with the file, before any run
        object.__setattr__(self, "options", check_options(self.model, dict(self.options)))

    @property
    def load_argument(self) -> float | NDArray[np.float64]:
        """The load as :func:`~terramech.registry.traction_curve` takes it: a float, or a
        column ``loads[:, None]`` for several loads [N]."""
        return float(self.load[0]) if self.load.size == 1 else self.load[:, None]

    def run(self, **options: Any) -> TractionCurve:
        """Predict the traction curve; ``options`` override the case's model options."""
        return traction_curve(
            self.model,
            self.running_gear,
            self.soil,
            self.load_argument,
            self.slip,
            **{**self.options, **options},
        )

    def replace(self, **changes: Any) -> Case:
        """A copy with some fields changed (validated again); unknown names are errors."""
        reject_unknown("case field", changes, [f.name for f in dataclasses.fields(self)])
        return dataclasses.replace(self, **changes)


def case_from_dict(
    data: Mapping[str, Any],
    *,
    where: str = "case",
    base_dir: str | os.PathLike[str] | None = None,
) -> Case:
    """Build a :class:`Case` from the parsed TOML of a case file.

    Parameters
    ----------
    data : mapping
        Top-level keys :data:`CASE_KEYS`.
    where : str
        Named in error messages (the file).
    base_dir : path-like, optional
        Directory that ``[soil] file = ...`` paths are relative to.

    Raises
    ------
    ParameterError
        Unknown keys (naming the key and its section), missing or bad values.
    UnknownModelError
        Unknown model, soil or tyre id.
    """
    base = None if base_dir is None else Path(base_dir)
    with _where(where):
        data = schema.read_fields(schema.CASE, data, "the case (top level)", check_required=False)
        if "model" not in data:
            raise ParameterError('a case must name its model, e.g. model = "bekker"')
        model = data["model"]
        info = get_model(model)
        if "soil" not in data:
            raise ParameterError("a case needs a [soil] section (id, file, or fields)")
        soil = _case_soil(data["soil"], base)
        if "wheel" in data and "tyre" in data:
            raise ParameterError("a case takes a [wheel] or a [tyre] section, not both")
        running_gear: RigidWheel | Tyre
        if "wheel" in data:
            running_gear = wheel_from_dict(_as_table("[wheel]", data["wheel"]))
        elif "tyre" in data:
            tyre = data["tyre"]
            running_gear = (
                catalogue.tyre(tyre)
                if isinstance(tyre, str)
                else tyre_from_dict(_as_table("[tyre]", tyre))
            )
        else:
            raise ParameterError("a case needs a [wheel] or a [tyre] section")
        if "load" not in data:
            raise ParameterError('a case needs a load [N], e.g. load = "4kN"')
        load = data["load"]
        slip = data.get("slip")
        options = _as_table("[options]", data.get("options", {}))
        _reject_unknown_keys(f"[options] of model {model!r}", options, info.options)
        return Case(
            model=model,
            running_gear=running_gear,
            soil=soil,
            load=load,
            slip=slip,
            options=options,
            title=data.get("title", ""),
            description=data.get("description", ""),
            source=where,
        )


def load_case(path: str | os.PathLike[str]) -> Case:
    """Read a case from a TOML file (see the module docstring for the format).

    Parameters
    ----------
    path : str or path-like
        The case file; ``[soil] file = ...`` paths are relative to its directory.

    Returns
    -------
    Case

    Raises
    ------
    ParameterError
        Invalid TOML, an unknown key (naming the key and its section), a bad value.
    UnknownModelError
        Unknown model, soil or tyre id.
    OSError
        The file cannot be read.

    Examples
    --------
    >>> from terramech.casefile import DEFAULT_CASE_FILE, load_case
    >>> case = load_case(DEFAULT_CASE_FILE)
    >>> float(case.load[0]), case.soil.id
    (4000.0, 'shibly2005-dry-sand')
    """
    p = Path(path)
    return case_from_dict(_read_toml(p, what="case file"), where=str(p), base_dir=p.parent)


def _default_case_path() -> Path:
    return Path(str(resources.files("terramech.cases").joinpath("default.toml")))


#: The packaged default case (what ``terramech curve`` runs with no arguments).
DEFAULT_CASE_FILE = _default_case_path()


def default_case() -> Case:
    """The packaged default case: the case ``terramech curve`` runs with no arguments."""
    text = resources.files("terramech.cases").joinpath("default.toml").read_text("utf-8")
    return case_from_dict(tomllib.loads(text), where="packaged default case")


# --------------------------------------------------------------------------- tractors
def tractor_from_dict(
    data: Mapping[str, Any],
    pressure: str | None = None,
    *,
    section: str = "[tractor]",
    id: str = "",
    source: str = "",
    tyres: Mapping[str, Tyre] | None = None,
) -> Tractor:
    """A :class:`~terramech.vehicle.tractor.Tractor` from the keys of a tractor file.

    Parameters
    ----------
    data : mapping
        The keys of :data:`terramech.schema.TRACTOR` (quantities as SI numbers or strings
        with units, ``weight = "37.36 kN"``). Keys of the older convention (``weight_kN``,
        ``front_kPa``, ...) are read with a :class:`~terramech.schema.DeprecatedKeyWarning`.
    pressure : str, optional
        The pressure setting to use (default: ``default_pressure``).
    section : str
        Named in error messages.
    id, source : str
        Used where the data give none (the file name and path).
    tyres : mapping of str to Tyre, optional
        Tyres that ``front_tyre`` and ``rear_tyre`` may name besides the catalogue's: a
        name found here is built with that :class:`~terramech.running_gear.Tyre` (the web
        API's ``"user:<id>"`` names a tyre of the user's library this way).

    Returns
    -------
    Tractor

    Raises
    ------
    ParameterError
        An unknown key (naming the key and the closest allowed ones), a missing required key,
        a value of the wrong unit or outside its range, an unknown pressure setting.
    UnknownModelError
        An unknown catalogue tyre id.
    """
    rec = schema.read_fields(schema.TRACTOR, data, section)
    settings: dict[str, dict[str, float]] = {}
    for name, setting in rec.get("pressure_settings", {}).items():
        where = f"[{section.strip('[]')}.pressure_settings.{name}]"
        p = schema.read_fields(schema.PRESSURE, _as_table(where, setting), where)
        settings[name] = {"front": p["front_pressure"], "rear": p["rear_pressure"]}
    rec["pressure_settings"] = settings
    if settings and "default_pressure" not in rec:
        if len(settings) > 1:
            raise ParameterError(
                f"{section} has {len(settings)} pressure_settings ({', '.join(settings)}): "
                "give default_pressure, one of them"
            )
        rec["default_pressure"] = next(iter(settings))
    if "default_pressure" in rec and rec["default_pressure"] not in settings:
        raise ParameterError(
            f"default_pressure in {section} is {rec['default_pressure']!r}, which is not one of "
            f"the pressure_settings ({', '.join(settings) or 'none given'})"
        )
    rec["assumptions"] = tuple(rec.get("assumptions", ()))
    rec.setdefault("id", id)
    rec.setdefault("source", source)
    for key in ("front_tyre", "rear_tyre"):
        if tyres and rec[key] in tyres:
            rec[key] = tyres[rec[key]]
    return Tractor.from_record(rec, pressure)


def load_tractor_file(path: str | os.PathLike[str], pressure: str | None = None) -> Tractor:
    """Read a tractor from a TOML tractor file (``docs/formats/tractor.md``).

    Parameters
    ----------
    path : str or path-like
        The file: one ``[tractor]`` table, or its keys at the top level; the tyres are
        catalogue ids. Quantities are SI numbers or strings with units
        (``weight = "37.36 kN"``, ``front_pressure = "110 kPa"``, ``rated_engine_speed =
        "2200 rpm"``).
    pressure : str, optional
        The pressure setting (default: the file's ``default_pressure``).

    Returns
    -------
    Tractor

    Raises
    ------
    ParameterError
        Naming the file: invalid TOML, an unknown key, a missing required key, a bad value.
    OSError
        The file cannot be read.
    """
    p = Path(path)
    data = _read_toml(p, what="tractor file")
    entry: Any = data.get("tractor", data)
    if isinstance(entry, list):
        if len(entry) != 1:
            raise ParameterError(f"{p}: give exactly one [tractor] table, got {len(entry)}")
        entry = entry[0]
    if "tractor" in data and len(data) > 1:
        extra = next(k for k in data if k != "tractor")
        raise ParameterError(f"{p}: unknown key {extra!r} beside the [tractor] table")
    section = "[tractor]" if "tractor" in data else "the tractor file"
    with _where(str(p)):
        return tractor_from_dict(
            _as_table(section, entry), pressure, section=section, id=p.stem, source=str(p)
        )
