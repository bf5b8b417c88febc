"""``terramech identify KIND FILE.csv``: soil parameters from the user's own tests (CLI).

``bevameter`` (plate sinkage, two or more widths) -> k_c, k_phi, n; ``shear`` (shear box or
annulus, several normal stresses) -> c, phi, K; ``cone`` (ASAE S313.3 cone penetrometer) ->
the cone index over a depth range. Each with intervals, through
:mod:`terramech.analysis.identify`. ``--soil-in`` adds the results to an existing soil (a
catalogue id or a soil file, also one an earlier ``identify`` wrote), so a bevameter and a
shear identification make one soil file. ``docs/identify.md`` is the user's guide.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from terramech import catalogue, schema
from terramech._files import read_capped
from terramech.cli._app import PlotOpt, _as_json, _emit, _header, _save, app
from terramech.cli._tables import format_number, render_table
from terramech.errors import ParameterError
from terramech.terrain.soil import Soil
from terramech.units import parse_quantity

if TYPE_CHECKING:  # the analysis layer (scipy.stats) loads when identify runs, not at startup
    from terramech.analysis import identify as idf

__all__ = ["identify_command"]


class Kind(StrEnum):
    """Which test the file holds."""

    bevameter = "bevameter"
    shear = "shear"
    cone = "cone"


class IdentifyFormat(StrEnum):
    """What ``identify`` prints."""

    table = "table"
    json = "json"
    toml = "toml"


class Envelope(StrEnum):
    """Where the shear identification takes c and phi from."""

    fit = "fit"
    peak = "peak"
    residual = "residual"


#: Field -> display unit and scale from SI for the table.
_DISPLAY: dict[str, tuple[str, float]] = {
    "k_c": ("kN m^-(n+1)", 1e-3),
    "k_phi": ("kN m^-(n+2)", 1e-3),
    "n": ("-", 1.0),
    "reece_k_c": ("-", 1.0),
    "reece_k_phi": ("-", 1.0),
    "cohesion": ("kPa", 1e-3),
    "friction_angle": ("deg", 1.0),
    "shear_deformation_modulus": ("mm", 1e3),
    "cone_index": ("kPa", 1e-3),
}


def _checked_output(value: Path | None) -> Path | None:
    if value is not None:
        from terramech._files import check_output_path

        check_output_path(value, what="--output")
    return value


def _read_base(spec: str) -> dict[str, Any]:
    """A base soil's fields: a catalogue id, a soil file, or a partial file from identify."""
    path = Path(spec)
    if not (spec.lower().endswith(".toml") or path.is_file()):
        return catalogue.soil(spec).to_dict()
    raw = read_capped(path, what="soil file").decode("utf-8")
    try:
        data: Mapping[str, Any] = tomllib.loads(raw)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: invalid TOML ({exc})") from None
    if set(data) == {"soil"} and isinstance(data["soil"], Mapping):
        data = data["soil"]
    from terramech._validation import reject_unknown

    reject_unknown(
        "soil field", data, [f.name for f in dataclasses.fields(Soil)], section=str(path)
    )
    fields = schema.read_fields(schema.SOIL, data, f"soil file {path}", check_required=False)
    if not fields.get("name") and not fields.get("id"):
        fields["name"] = path.stem
    if "k_c" in fields or "cohesion" in fields:
        # validate what there is, on placeholders for what is missing
        probe = {"k_c": 1.0, "k_phi": 1.0, "n": 1.0, "cohesion": 0.0, "friction_angle": 0.0}
        Soil(**{**probe, **fields})
    return fields


def _table(result: idf.Identification, fields: dict[str, Any], missing: list[str]) -> str:
    if result.kind == "cone":
        count = f"{result.extra['insertions']} insertions"
        sd = result.extra["standard_deviation"]
        fit = f"standard deviation between insertions {format_number(sd / 1e3)} kPa"
    else:
        count = f"{result.residuals.size} points"
        fit = f"rmse {format_number(result.rmse / 1e3)} kPa, {result.dof} dof"
    rows_head = [
        ("test", f"{result.kind}, {result.source} ({count})"),
        ("method", result.method),
        ("fit", fit),
    ]
    text = _header(rows_head) + "\n"
    pct = f"{100 * result.coverage:g} %"
    rows = []
    for name, est in result.estimates.items():
        unit, scale = _DISPLAY.get(name, (est.unit, 1.0))
        lo, hi = (
            ("-", "-")
            if est.interval is None
            else (format_number(est.interval[0] * scale), format_number(est.interval[1] * scale))
        )
        rows.append([name, format_number(est.estimate * scale), lo, hi, unit])
    text += render_table(
        ["field", "estimate", f"{pct}\nlow", f"{pct}\nhigh", "unit"],
        rows,
        ["<", ">", ">", ">", "<"],
    )
    if result.correlation is not None and len(result.parameters) > 1:
        names = list(result.parameters)
        corr_rows = [
            [n, *(f"{v:+.3f}" for v in result.correlation[i])] for i, n in enumerate(names)
        ]
        text += "\ncorrelation of the estimates\n"
        text += render_table(["", *names], corr_rows, ["<"] + [">"] * len(names))
    for note in result.notes:
        text += f"note: {note}\n"
    if missing:
        text += (
            f"soil: not complete, no {', '.join(missing)} (add another identify with "
            "--soil-in, or a base soil)\n"
        )
    else:
        text += "soil: complete; -o FILE.toml writes it as a soil file for --soil\n"
    return text


@app.command("identify")
def identify_command(
    kind: Annotated[
        Kind, typer.Argument(metavar="KIND", help="The test: bevameter, shear or cone.")
    ],
    file: Annotated[
        Path,
        typer.Argument(
            metavar="FILE.csv", help="The test data, headers 'name [unit]' (docs/identify.md)."
        ),
    ],
    fmt: Annotated[
        IdentifyFormat | None,
        typer.Option(
            "--format",
            "-f",
            case_sensitive=False,
            help="table, json or toml (a soil file); default from -o's suffix, else table.",
        ),
    ] = None,
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="Write to this file (soil.toml: a soil file for --soil) instead of stdout.",
            callback=_checked_output,
        ),
    ] = None,
    plot: PlotOpt = None,
    soil_in: Annotated[
        str | None,
        typer.Option(
            "--soil-in",
            metavar="ID|FILE",
            help="Base soil the results update: catalogue id or soil file (also a partial "
            "one an earlier identify wrote).",
        ),
    ] = None,
    name: Annotated[
        str | None, typer.Option("--name", metavar="NAME", help="Name of the soil written.")
    ] = None,
    coverage: Annotated[
        float, typer.Option("--coverage", help="Two-sided coverage of the intervals.")
    ] = 0.95,
    envelope: Annotated[
        Envelope | None,
        typer.Option(
            "--envelope",
            case_sensitive=False,
            help="shear: c and phi from the joint fit (fit, default), the peak or the "
            "residual stresses.",
        ),
    ] = None,
    depth: Annotated[
        str | None,
        typer.Option(
            "--depth", metavar="TOP:BOTTOM", help="cone: depth range averaged (default 0:150mm)."
        ),
    ] = None,
    cone_area: Annotated[
        str | None,
        typer.Option(
            "--cone",
            metavar="large|small|AREA",
            help="cone: S313.3 cone base, large 323mm^2 (default) or small 130mm^2, or an area.",
        ),
    ] = None,
    cohesion: Annotated[
        str | None,
        typer.Option(
            "--cohesion", metavar="PRESSURE", help="bevameter: c for Reece's k'_c, k'_phi."
        ),
    ] = None,
    bulk_density: Annotated[
        str | None,
        typer.Option(
            "--bulk-density",
            metavar="DENSITY",
            help="bevameter: density for Reece's k'_c, k'_phi, e.g. 1600kg/m^3.",
        ),
    ] = None,
) -> None:
    """Identify soil parameters from a bevameter, shear or cone-penetrometer test file."""
    only = {
        "--envelope": (envelope, Kind.shear),
        "--depth": (depth, Kind.cone),
        "--cone": (cone_area, Kind.cone),
        "--cohesion": (cohesion, Kind.bevameter),
        "--bulk-density": (bulk_density, Kind.bevameter),
    }
    for flag, (value, owner) in only.items():
        if value is not None and kind is not owner:
            raise ParameterError(f"{flag} applies to 'identify {owner}' only, not {kind}")
    if fmt is None:
        suffix = output.suffix.lower() if output is not None else ""
        fmt = {".toml": IdentifyFormat.toml, ".json": IdentifyFormat.json}.get(
            suffix, IdentifyFormat.table
        )
    base = _read_base(soil_in) if soil_in is not None else None
    from terramech.analysis import identify as idf

    result = _run(kind, file, coverage, envelope, depth, cone_area, cohesion, bulk_density)
    fields, provenance = idf.merge_fields(result, base=base)
    missing = [k for k in ("k_c", "k_phi", "n", "cohesion", "friction_angle") if k not in fields]
    if plot is not None:
        _save(result.plot(), plot)
    if fmt is IdentifyFormat.json:
        out = result.to_dict()
        out["soil"] = {"complete": not missing, "missing": missing, "fields": fields}
        out["provenance"] = provenance
        _emit(_as_json(out), output)
    elif fmt is IdentifyFormat.toml:
        _emit(idf.soil_toml(result, base=base, name=name or ""), output)
        if missing:
            typer.echo(
                f"terramech: note: the soil file has no {', '.join(missing)} yet; "
                f"complete it with 'terramech identify ... --soil-in FILE' before --soil",
                err=True,
            )
    else:
        _emit(_table(result, fields, missing), output)


def _run(
    kind: Kind,
    file: Path,
    coverage: float,
    envelope: Envelope | None,
    depth: str | None,
    cone_area: str | None,
    cohesion: str | None,
    bulk_density: str | None,
) -> idf.Identification:
    from terramech.analysis import identify as idf

    if kind is Kind.bevameter:
        c = None if cohesion is None else parse_quantity(cohesion, "Pa", "--cohesion")
        rho = (
            None
            if bulk_density is None
            else parse_quantity(bulk_density, "kg/m^3", "--bulk-density")
        )
        return idf.bevameter(file, coverage=coverage, cohesion=c, bulk_density=rho)
    if kind is Kind.shear:
        return idf.shear(file, coverage=coverage, envelope=str(envelope or "fit"))
    rng = (0.0, 0.15)
    if depth is not None:
        parts = depth.split(":")
        if len(parts) != 2 or not all(p.strip() for p in parts):
            raise ParameterError(f"--depth must be TOP:BOTTOM such as '0:150mm', got {depth!r}")
        unit_tail = "".join(ch for ch in parts[1] if ch.isalpha())
        top_text = parts[0] if any(ch.isalpha() for ch in parts[0]) else parts[0] + unit_tail
        rng = (
            parse_quantity(top_text.strip(), "m", "--depth top"),
            parse_quantity(parts[1].strip(), "m", "--depth bottom"),
        )
    area: float | str = "large"
    if cone_area is not None:
        low = cone_area.strip().lower()
        area = low if low in idf.CONE_AREAS else parse_quantity(cone_area, "m^2", "--cone")
    return idf.cone(file, depth=rng, cone_area=area, coverage=coverage)
