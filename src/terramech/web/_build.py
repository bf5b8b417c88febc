"""Library objects from validated request bodies: soils, running gear, tractors, robots and
measurement sets, from the user's library (the store), the catalogue, or the fields given.

The library's own readers (:mod:`terramech.casefile`, the robot case reader) do the
conversions and checks, so the API accepts what the files accept - except file paths: no
string a request holds reaches the file system (:func:`refuse_paths`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from terramech import catalogue
from terramech.casefile import soil_from_dict, tractor_from_dict, tyre_from_dict, wheel_from_dict
from terramech.errors import ParameterError, UnknownModelError
from terramech.running_gear import RigidWheel, Tyre
from terramech.store import Store
from terramech.terrain.soil import Soil
from terramech.terrain.surface import RigidSurface
from terramech.vehicle.tractor import Tractor

__all__ = [
    "USER_TYRE",
    "NotFound",
    "build_tractor",
    "gear_from_request",
    "measurements_from_record",
    "refuse_paths",
    "soil_from_request",
    "tractor_fields",
    "tractor_from_request",
    "user_tyres",
]

_NO_PATH = "the web API reads no files on the server; give the fields or a catalogue id"


class NotFound(UnknownModelError):
    """A record id of the user's library that does not exist (HTTP 404)."""


def _one_of(name: str, ref: Any, value: Any) -> None:
    if (ref is None) == (value is None):
        raise ParameterError(f"give {name}_id (a saved or catalogue id) or {name}, one of them")


def _record(store: Store, kind: str, rid: str) -> dict[str, Any] | None:
    rec = store.get(kind, rid)
    return None if rec is None else dict(rec.data)


def _soil_ref(spec: str, field: str) -> Soil | RigidSurface:
    if spec in catalogue.surface_ids():
        return catalogue.surface(spec)
    if "/" in spec or "\\" in spec or spec.lower().endswith(".toml"):
        raise ParameterError(f"{field} = {spec!r} looks like a file path; {_NO_PATH}")
    return catalogue.soil(spec)  # UnknownSoilError lists the close ids


def refuse_paths(data: Any, where: str = "body") -> None:
    """Raise if a request body names a file: a ``file`` key anywhere, or a soil, terrain,
    tractor or robot given as a string that is not a catalogue id."""
    if isinstance(data, Mapping):
        for key, value in data.items():
            here = f"{where}.{key}"
            if key == "file":
                raise ParameterError(f"{here}: {_NO_PATH}")
            if key in ("soil", "terrain") and isinstance(value, str | list):
                for v in value if isinstance(value, list) else [value]:
                    if isinstance(v, str):
                        _soil_ref(v, here)
            if key == "tractor" and isinstance(value, str | list):
                for v in value if isinstance(value, list) else [value]:
                    if isinstance(v, str) and v not in catalogue.tractor_ids():
                        raise ParameterError(
                            f"{here} = {v!r} is not a catalogue tractor "
                            f"({', '.join(catalogue.tractor_ids())}); {_NO_PATH}"
                        )
            if key == "robot" and isinstance(value, str):
                raise ParameterError(f"{here} = {value!r} names a robot case file; {_NO_PATH}")
            refuse_paths(value, here)
    elif isinstance(data, list):
        for i, v in enumerate(data):
            refuse_paths(v, f"{where}[{i}]")


def soil_from_request(
    store: Store, soil_id: str | None, soil: Mapping[str, Any] | None
) -> Soil | RigidSurface:
    """The soil of a request: a saved soil's id, a catalogue soil or surface id, or fields."""
    _one_of("soil", soil_id, soil)
    if soil is not None:
        refuse_paths(soil, "soil")
        return soil_from_dict(soil, section="soil")
    assert soil_id is not None
    data = _record(store, "soils", soil_id)
    if data is not None:
        return soil_from_dict(data, section=f"saved soil {soil_id}")
    return _soil_ref(soil_id, "soil_id")


def _gear_from_dict(data: Mapping[str, Any], where: str) -> RigidWheel | Tyre:
    fields = {k: v for k, v in data.items() if k != "kind"}
    kind = data.get("kind")
    if kind == "rigid_wheel":
        return wheel_from_dict(fields, section=where)
    if kind == "tyre":
        return tyre_from_dict(fields, section=where)
    raise ParameterError(f"{where}.kind must be 'rigid_wheel' or 'tyre', got {kind!r}")


def gear_from_request(
    store: Store, gear_id: str | None, gear: Mapping[str, Any] | None
) -> RigidWheel | Tyre:
    """The running gear of a request: a saved tyre's id, a catalogue tyre or wheel id, or
    ``{"kind": "rigid_wheel" | "tyre", ...fields}``."""
    _one_of("gear", gear_id, gear)
    if gear is not None:
        return _gear_from_dict(gear, "gear")
    assert gear_id is not None
    data = _record(store, "tyres", gear_id)
    if data is not None:
        return tyre_from_dict(data, section=f"saved tyre {gear_id}")
    if gear_id in catalogue.tyre_ids():
        return catalogue.tyre(gear_id)
    if gear_id in catalogue.wheel_ids():
        return catalogue.wheel(gear_id)
    raise UnknownModelError(
        f"gear_id {gear_id!r} is neither a saved tyre nor a catalogue tyre or wheel "
        f"(catalogue tyres: {', '.join(catalogue.tyre_ids())}; wheels: "
        f"{', '.join(catalogue.wheel_ids())})"
    )


#: a tractor's ``front_tyre``/``rear_tyre`` naming a tyre of the user's library: "user:<id>"
USER_TYRE = "user:"


def user_tyres(store: Store, data: Mapping[str, Any], where: str) -> dict[str, Tyre]:
    """The saved tyres a tractor's fields name (``front_tyre = "user:<id>"``), by name.

    Raises
    ------
    ParameterError
        A ``user:`` name of no saved tyre (deleted, or a wrong id).
    """
    out: dict[str, Tyre] = {}
    for key in ("front_tyre", "rear_tyre"):
        ref = data.get(key)
        if not (isinstance(ref, str) and ref.startswith(USER_TYRE)) or ref in out:
            continue
        rid = ref[len(USER_TYRE) :]
        rec = _record(store, "tyres", rid)
        if rec is None:
            raise ParameterError(
                f"{where}.{key} = {ref!r}: there is no saved tyre with id {rid!r} (my tyres: "
                "GET /api/tyres; a catalogue tyre is named by its id alone)"
            )
        out[ref] = tyre_from_dict(rec, section=f"saved tyre {rid} ({where}.{key})")
    return out


def build_tractor(
    store: Store, data: Mapping[str, Any], pressure: str | None, where: str
) -> Tractor:
    """A tractor from the fields of a tractor file whose tyres are catalogue ids or
    ``"user:<id>"`` (a saved tyre)."""
    refuse_paths(data, where)
    return tractor_from_dict(data, pressure, section=where, tyres=user_tyres(store, data, where))


def tractor_fields(store: Store, tractor_id: str) -> dict[str, Any]:
    """The fields of a saved tractor, or of a catalogue tractor as a tractor file holds them."""
    data = _record(store, "tractors", tractor_id)
    return catalogue_tractor_fields(tractor_id) if data is None else data


def catalogue_tractor_fields(tractor_id: str) -> dict[str, Any]:
    """A catalogue tractor as the fields of a tractor file (what a saved tractor holds)."""
    if tractor_id not in catalogue.tractor_ids():
        raise UnknownModelError(
            f"tractor_id {tractor_id!r} is neither a saved tractor nor a catalogue tractor "
            f"({', '.join(catalogue.tractor_ids())})"
        )
    from terramech import schema

    rec = dict(catalogue.tractor(tractor_id))
    rec["pressure_settings"] = {
        name: {"front_pressure": p["front"], "rear_pressure": p["rear"]}
        for name, p in rec.get("pressure_settings", {}).items()
    }
    rec["assumptions"] = list(rec.get("assumptions", ()))
    return {k: v for k, v in rec.items() if k in schema.TRACTOR.names}


def tractor_from_request(
    store: Store,
    tractor_id: str | None,
    tractor: Mapping[str, Any] | None,
    pressure: str | None,
    tyres: Mapping[str, str | None] | None = None,
) -> tuple[Tractor, dict[str, Any] | None]:
    """A tractor and, for a catalogue tractor, its pressure settings (ballast advice tries
    them): a saved tractor's id, a catalogue id, or the fields of a tractor file.

    ``tyres`` (``front_tyre``/``rear_tyre`` -> a catalogue tyre id or ``"user:<id>"``)
    replaces the tractor's tyres; the tractor then keeps its pressure settings but no
    catalogue tyre sets are tried."""
    _one_of("tractor", tractor_id, tractor)
    tyres = {k: v for k, v in (tyres or {}).items() if v}
    if tractor is None and tyres:
        assert tractor_id is not None
        tractor = {**tractor_fields(store, tractor_id), **tyres}
        return build_tractor(store, tractor, pressure, f"tractor {tractor_id}"), None
    if tractor is not None:
        return build_tractor(store, {**tractor, **tyres}, pressure, "tractor"), None
    assert tractor_id is not None
    data = _record(store, "tractors", tractor_id)
    if data is not None:
        return build_tractor(store, data, pressure, f"saved tractor {tractor_id}"), None
    if tractor_id not in catalogue.tractor_ids():
        raise UnknownModelError(
            f"tractor_id {tractor_id!r} is neither a saved tractor nor a catalogue tractor "
            f"({', '.join(catalogue.tractor_ids())})"
        )
    rec = catalogue.tractor(tractor_id)
    return Tractor.from_catalogue(tractor_id, pressure), rec["pressure_settings"]


def robot_case_from_request(
    store: Store, robot_id: str | None, robot: Mapping[str, Any] | None
) -> Any:
    """A robot case (robot, wheel, terrain, operation): a saved robot's id or the fields of
    a robot case file."""
    from terramech.cli._robot import robot_case_from_dict

    _one_of("robot", robot_id, robot)
    if robot is None:
        assert robot_id is not None
        robot = _record(store, "robots", robot_id)
        if robot is None:
            raise NotFound(f"no saved robot with id {robot_id!r}")
        where = f"saved robot {robot_id}"
    else:
        where = "robot"
    refuse_paths(robot, where)
    return robot_case_from_dict(robot, where=where)


def measurements_from_record(data: Mapping[str, Any], where: str) -> Any:
    """:class:`~terramech.analysis.measurements.Measurements` from a measurement set's
    ``columns`` (quantity -> values) and ``units`` (quantity -> unit, default SI)."""
    from terramech.analysis.measurements import measurements_from_columns

    return measurements_from_columns(data["columns"], units=data.get("units") or None, source=where)
