"""Pydantic models of the API's bodies, generated from the file formats of terramech.schema.

One declaration serves the files, ``terramech schema`` and the API: every table of
:mod:`terramech.schema` becomes a pydantic model whose fields carry the declared type, the
description with its SI unit and the allowed range, so ``/openapi.json`` documents what the
library accepts. Quantities are numbers in SI units or strings with their unit (``"1.04kPa"``),
as in the files; the library's own readers convert them and check the ranges again (a string
with a unit is checked there). Unknown keys are refused. The ``file`` keys of the files are
left out: the API never reads a file a request names.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, create_model

from terramech import registry, schema

__all__ = ["model_of", "range_text"]

_CACHE: dict[tuple[int, str, tuple[str, ...], bool], type[BaseModel]] = {}
#: keys of the file formats the API leaves out (a file path on the server)
_NO_FILES = ("file",)


def range_text(f: schema.Field) -> str:
    """``"> 0 and <= 3"`` for a field's declared range ('' for none)."""
    parts = []
    for key, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        value = getattr(f, key)
        if value is not None:
            parts.append(f"{sym} {value:g}")
    return " and ".join(parts)


def _description(f: schema.Field) -> str:
    text = f.description
    unit = f.unit_text
    if unit and unit != "-":
        text += f" [{unit}]"
    elif f.kind in ("number", "modulus"):
        text += " [-]"
    rng = range_text(f)
    if rng:
        text += f"; allowed {rng}"
    if f.kind in ("quantity", "quantity_list", "range_or_list"):
        text += "; a number in SI units or a string with its unit"
        if f.example is not None:
            text += f" (e.g. {f.example!r})"
    if f.ref:
        text += f"; a string names {f.ref}"
    return text


def _choices(f: schema.Field) -> tuple[str, ...]:
    if f.choices_from == "registry":
        return tuple(m.name for m in registry.models())
    return f.choices


def _bounded(base: type, f: schema.Field) -> Any:
    bounds = f.bounds
    return Annotated[base, Field(**bounds)] if bounds else base


def _annotation(f: schema.Field) -> Any:
    kind = f.kind
    if kind == "string":
        return str
    if kind == "choice":
        choices = _choices(f)
        return Literal[choices] if choices else str
    if kind == "boolean":
        return bool
    if kind == "integer":
        return _bounded(int, f)
    if kind == "number":
        return _bounded(float, f)
    if kind == "quantity":
        return _bounded(float, f) | str
    if kind == "modulus":
        return float | str
    if kind == "quantity_list":
        return _bounded(float, f) | str | list[_bounded(float, f) | str]  # type: ignore[misc]
    if kind in ("slip", "range_or_list"):
        return float | str | list[float | str]
    if kind == "boolean_list":
        return list[bool]
    if kind == "string_list":
        return list[str]
    if kind == "open_table":
        return dict[str, Any]
    assert f.table is not None, f.name
    # the library's reader of a nested table checks its required keys (which depend on
    # the other keys there: a [soil] with an id needs no k_c)
    nested = model_of(f.table, required=False)
    if kind == "table":
        return nested
    if kind == "table_map":
        return dict[str, nested]  # type: ignore[valid-type]
    if kind == "ref_or_table":
        return str | nested
    raise AssertionError(kind)  # pragma: no cover


def _names() -> dict[int, str]:
    """Names of the nested tables in the OpenAPI document (two tables are titled [wheel])."""
    return {
        id(schema.SOIL): "Soil",
        id(schema.CASE_SOIL): "SoilWithOverrides",
        id(schema.WHEEL): "RigidWheel",
        id(schema.TYRE): "Tyre",
        id(schema.TRACTOR): "Tractor",
        id(schema.PRESSURE): "PressureSetting",
        id(schema.ROBOT_CASE): "RobotCase",
        id(schema.ROBOT): "Robot",
        id(schema.ROBOT_WHEEL): "RobotWheel",
        id(schema.TERRAIN): "Terrain",
        id(schema.TERRAIN_SURFACE): "RigidSurface",
        id(schema.OPERATION): "Operation",
        id(schema.SWEEP): "WheelDesignSweep",
        id(schema.CASE): "Case",
    }


def _model_name(table: schema.Table) -> str:
    known = _names().get(id(table))
    if known:
        return known
    title = table.title
    words = "".join(c if c.isalnum() else " " for c in title).split()
    return "".join(w[:1].upper() + w[1:] for w in words) or "Table"


def model_of(
    table: schema.Table,
    *,
    name: str | None = None,
    drop: tuple[str, ...] = (),
    extra_fields: dict[str, Any] | None = None,
    required: bool = True,
    notes: dict[str, str] | None = None,
) -> type[BaseModel]:
    """The pydantic model of one table of a file format (cached).

    Parameters
    ----------
    table : terramech.schema.Table
    name : str, optional
        The model's name in the OpenAPI document (default: from the table's title).
    drop : tuple of str
        Keys to leave out (besides ``file``).
    extra_fields : dict, optional
        More fields, ``name -> (annotation, FieldInfo)``.
    required : bool
        Whether the table's required keys are required (False for overrides).
    notes : dict, optional
        Field name -> text added to its description (what the API accepts there besides
        what the file takes).
    """
    name = name or _model_name(table)
    required = required and any(f.required for f in table.fields)
    if not required and any(f.required for f in table.fields) and name == _model_name(table):
        name += "Fields"  # the same table without its required keys (nested)
    key = (id(table), name, drop, required)
    plain = extra_fields is None and not notes
    if plain and key in _CACHE:
        return _CACHE[key]
    fields: dict[str, Any] = dict(extra_fields or {})
    for f in table.fields:
        if f.name in _NO_FILES or f.name in drop:
            continue
        desc = _description(f)
        if notes and f.name in notes:
            desc += "; " + notes[f.name]
        if f.required and required:
            fields[f.name] = (_annotation(f), Field(..., description=desc))
        else:
            fields[f.name] = (_annotation(f) | None, Field(None, description=desc))
    # the nested variant keeps the file's required keys for forms to mark (an OpenAPI extension)
    in_file = [f.name for f in table.fields if f.required and f.name in fields]
    extra: dict[str, Any] | None = (
        {"x-required-in-file": in_file} if in_file and not required else None
    )
    model = create_model(
        name,
        __config__=ConfigDict(extra="forbid", json_schema_extra=extra),
        __doc__=table.description,
        **fields,
    )
    if plain:
        _CACHE[key] = model
    return model


def dump(obj: BaseModel) -> dict[str, Any]:
    """A model's given fields as the library's readers take them (absent fields left out)."""
    return obj.model_dump(exclude_none=True, exclude={"kind"})
