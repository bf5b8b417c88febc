"""``terramech calibrate``: fit a model's soil fields or options to measured traction data (CLI).

The case is built as for ``terramech curve`` (model, soil, wheel or tyre, ``--set``,
``--option``); ``--measured FILE.csv`` holds the measurements (``load [kN], slip,
net_traction [kN], torque [N m], sinkage [mm]``, any subset of the quantities, any units pint
reads); ``--fit`` names what to fit. Through :func:`terramech.analysis.calibrate`. See
docs/uncertainty.md.
"""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from terramech.cli._app import (
    CaseOpt,
    ConeIndexOpt,
    GrouserOpt,
    InflationOpt,
    ModelOpt,
    OptionOpt,
    OutputOpt,
    PlotOpt,
    RadiusOpt,
    SetOpt,
    SoilOpt,
    TyreOpt,
    TyreSizeOpt,
    WidthOpt,
    _as_json,
    _emit,
    _header,
    _one_line,
    _save,
    app,
    build_case,
    describe_running_gear,
    describe_soil,
)
from terramech.cli._tables import format_number, render_table
from terramech.errors import ParameterError
from terramech.terrain.soil import Soil
from terramech.units import parse_quantity, parse_quantity_list

if TYPE_CHECKING:  # the analysis layer (scipy.stats) loads when calibrate runs, not at startup
    from terramech.analysis.calibration import ModelCalibration

__all__ = ["calibrate_command"]


class CalibrateFormat(StrEnum):
    """What ``calibrate`` prints."""

    table = "table"
    json = "json"
    toml = "toml"


#: Soil-field units pint reads, for --start / --bounds values given with a unit.
_PINT_UNITS = {"Pa": "Pa", "m": "m", "deg": "deg", "kg m^-3": "kg/m^3"}
#: Display unit and scale of a quantity's statistics.
_SHOW = {"N": ("kN", 1e-3), "N m": ("kN m", 1e-3), "m": ("mm", 1e3)}


def _value(name: str, unit: str, text: str, flag: str) -> float:
    try:
        return float(text)
    except ValueError:
        pint_unit = _PINT_UNITS.get(unit)
        if pint_unit is None:
            raise ParameterError(f"{flag} {name}: give a number in {unit}, got {text!r}") from None
        return parse_quantity(text, pint_unit, f"{flag} {name}")


def _pairs(texts: list[str] | None, flag: str, example: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for t in texts or []:
        if "=" not in t:
            raise ParameterError(f"{flag} must be NAME=VALUE (e.g. {example}), got {t!r}")
        k, v = (p.strip() for p in t.split("=", 1))
        if not k or not v:
            raise ParameterError(f"{flag} must be NAME=VALUE (e.g. {example}), got {t!r}")
        if k in out:
            raise ParameterError(f"{flag} {k} is given twice")
        out[k] = v
    return out


def _stats_rows(cal: ModelCalibration, held: bool) -> list[list[str]]:
    from terramech.analysis.calibration import CALIBRATION_QUANTITIES

    rows = []
    for q, f in (cal.holdout if held else cal.fit).items():
        unit, scale = _SHOW.get(CALIBRATION_QUANTITIES[q], ("-", 1.0))
        c, idt = f.comparison, f.identity
        rows.append(
            [
                q.replace("_", " ") + f" [{unit}]",
                str(f.n),
                "-" if c is None else f"{100 * c.mean_relative_error:.3g} %",
                "-" if c is None else format_number(c.mean_error * scale),
                format_number(f.residual_sd * scale),
                "-" if c is None else format_number(c.r2, 4),
                "-" if idt is None else ("identical" if idt.identical else "not identical"),
            ]
        )
    return rows


def calibration_table(cal: ModelCalibration, case_text: list[tuple[str, str]]) -> str:
    """The human-readable output: what was fitted, the estimates, the statistics."""
    from terramech.analysis.calibration import CALIBRATION_QUANTITIES

    loads = ", ".join(format_number(w / 1e3) for w in cal.calibration_loads) + " kN"
    held = ", ".join(format_number(w / 1e3) for w in cal.holdout_loads) + " kN"
    head = [
        *case_text,
        ("fitted to", ", ".join(q.replace("_", " ") for q in cal.quantities) + f" at {loads}"),
    ]
    if cal.holdout_loads:
        head.append(("held out", held))
    fit_text = f"{cal.n} residuals, {cal.dof} degrees of freedom, {cal.nfev} model runs"
    if len(cal.quantities) > 1:
        parts = []
        for q, w in cal.weights.items():
            unit, scale = _SHOW.get(CALIBRATION_QUANTITIES[q], ("-", 1.0))
            parts.append(f"{q.replace('_', ' ')} {format_number(w * scale)} {unit}")
        fit_text += "; each quantity weighted by 1 / its residual SD: " + ", ".join(parts)
    head.append(("fit", fit_text))
    pct = f"{cal.confidence:.0%}"
    rows = []
    for p in cal.parameters:
        lo, hi = cal.interval[p.name]
        rows.append(
            [
                p.name,
                p.unit,
                format_number(cal.start[p.name], 5),
                format_number(cal.estimate[p.name], 5),
                format_number(cal.std_error[p.name], 3),
                f"{format_number(lo, 5)} to {format_number(hi, 5)}",
            ]
        )
    blocks = [
        _header(head),
        render_table(
            ["parameter", "unit", "start", "estimate", "std error", f"{pct} interval"],
            rows,
            align=["<", "<", ">", ">", ">", ">"],
        ),
    ]
    if len(cal.parameters) > 1:
        names = list(cal.names)
        corr = [
            [n, *[format_number(v, 3) for v in cal.correlation[i]]] for i, n in enumerate(names)
        ]
        blocks.append(
            "correlation of the estimates\n"
            + render_table(["", *names], corr, align=["<"] + [">"] * len(names))
        )
    heads = ["quantity", "n", "MRE", "bias", "RMSE", "R^2", "Leite & Oliveira"]
    align = ["<", ">", ">", ">", ">", ">", "<"]
    blocks.append(
        "on the calibration points\n" + render_table(heads, _stats_rows(cal, False), align)
    )
    if cal.holdout:
        blocks.append(
            f"on the held-out load(s) {held} (not fitted)\n"
            + render_table(heads, _stats_rows(cal, True), align)
        )
    text = "\n".join(b if b.endswith("\n") else b + "\n" for b in blocks)
    for n in cal.notes:
        text += f"note: {_one_line(n)}\n"
    return text


@app.command("calibrate")
def calibrate_command(
    measured: Annotated[
        Path,
        typer.Option(
            "--measured",
            metavar="FILE.csv",
            help="Measured traction: a CSV with 'slip' and any of 'net_traction', 'torque', "
            "'sinkage' (units in brackets, e.g. 'net_traction [kN]', 'sinkage [mm]'), and "
            "'load' when there are several loads.",
            exists=True,
            dir_okay=False,
        ),
    ],
    fit: Annotated[
        str,
        typer.Option(
            "--fit",
            metavar="NAME[,NAME...]",
            help="What to fit: soil fields (k_phi, shear_deformation_modulus, friction_angle, "
            "...) or number options of the model (c1, adjustment_factor, ...).",
        ),
    ],
    case_file: CaseOpt = None,
    model: ModelOpt = None,
    soil: SoilOpt = None,
    radius: RadiusOpt = None,
    width: WidthOpt = None,
    grouser_height: GrouserOpt = None,
    tyre: TyreOpt = None,
    tyre_size: TyreSizeOpt = None,
    inflation: InflationOpt = None,
    load: Annotated[
        str | None,
        typer.Option(
            "--load",
            metavar="FORCE",
            help="The load of every measured point, e.g. 4kN, when the file has no 'load' column.",
        ),
    ] = None,
    option: OptionOpt = None,
    set_: SetOpt = None,
    cone_index: ConeIndexOpt = None,
    holdout: Annotated[
        str | None,
        typer.Option(
            "--holdout",
            metavar="FORCE[,FORCE...]",
            help="Loads left out of the fit, e.g. 5.8kN; the calibrated model's error on them "
            "is reported.",
        ),
    ] = None,
    start: Annotated[
        list[str] | None,
        typer.Option(
            "--start",
            metavar="NAME=VALUE",
            help="Starting value of a fitted parameter (repeatable; default the soil's value "
            "or the option's), e.g. --start c1=0.43.",
        ),
    ] = None,
    bounds: Annotated[
        list[str] | None,
        typer.Option(
            "--bounds",
            metavar="NAME=LOW:HIGH",
            help="Bounds of a fitted parameter (repeatable; default its valid range, or two "
            "decades about the start), e.g. --bounds k_phi=1e5:1e8.",
        ),
    ] = None,
    quantity: Annotated[
        list[str] | None,
        typer.Option(
            "--quantity",
            metavar="NAME",
            help="Fit only this measured quantity (repeatable; default every one in the file).",
        ),
    ] = None,
    confidence: Annotated[
        float, typer.Option("--confidence", metavar="P", help="Level of the intervals.")
    ] = 0.95,
    fmt: Annotated[
        CalibrateFormat,
        typer.Option(
            "--format",
            "-f",
            help="table, json (estimates with intervals and statistics), or toml (the "
            "calibrated soil as a soil file for --soil).",
            case_sensitive=False,
        ),
    ] = CalibrateFormat.table,
    output: OutputOpt = None,
    plot: PlotOpt = None,
) -> None:
    """Calibrate a model's soil fields or options to measured traction, torque, sinkage."""
    # The analysis layer (scipy.stats) loads here, not when the CLI starts.
    from terramech.analysis import _parameters
    from terramech.analysis.calibration import CALIBRATION_QUANTITIES, calibrate
    from terramech.analysis.measurements import read_measured

    case = build_case(
        case_file=case_file,
        model=model,
        soil=soil,
        radius=radius,
        width=width,
        grouser_height=grouser_height,
        tyre=tyre,
        tyre_size=tyre_size,
        inflation=inflation,
        load=load,
        slip=None,
        options=option,
        settings=set_,
        cone_index=cone_index,
    )
    if not isinstance(case.soil, Soil):
        raise ParameterError(f"calibrate fits a soil; {case.soil.label!r} is a rigid surface")
    meas = read_measured(measured, require=("slip",))
    names = [n.strip() for n in fit.split(",") if n.strip()]
    params = _parameters.resolve(case.model, case.soil, case.options, names)
    by_name = {p.name: p for p in params}
    for key in (*_pairs(start, "--start", "c1=0.43"), *_pairs(bounds, "--bounds", "k_phi=1e5:1e8")):
        if key not in by_name:
            raise ParameterError(f"{key!r} is not fitted (--fit {','.join(names)})")
    starts = {
        k: _value(k, by_name[k].unit, v, "--start")
        for k, v in _pairs(start, "--start", "c1=0.43").items()
    }
    bound_v: dict[str, tuple[float, float]] = {}
    for k, v in _pairs(bounds, "--bounds", "k_phi=1e5:1e8").items():
        parts = v.split(":")
        if len(parts) != 2:
            raise ParameterError(f"--bounds {k} must be LOW:HIGH, got {v!r}")
        lo, hi = (_value(k, by_name[k].unit, p.strip(), "--bounds") for p in parts)
        if not lo < hi:
            raise ParameterError(f"--bounds {k} must have LOW < HIGH, got {v!r}")
        bound_v[k] = (lo, hi)
    columns = {k: v for k, v in meas.columns.items()}
    kw: dict[str, Any] = {}
    if "load" not in columns:
        if load is None and case_file is None:
            raise ParameterError(
                f"{measured}: no 'load' column; give the load of the measurements with --load "
                "(e.g. --load 4kN), or add a 'load [kN]' column"
            )
        if case.load.size != 1:
            raise ParameterError(
                f"{measured}: no 'load' column, but {case.load.size} loads given: add a "
                "'load [kN]' column that says which load each point was taken at"
            )
        kw["load"] = float(case.load[0])
    elif load is not None:
        raise ParameterError(
            f"{measured} has a 'load' column; leave out --load (the file says each point's load)"
        )
    extra = [c for c in columns if c not in ("slip", "load", *CALIBRATION_QUANTITIES)]
    if extra and quantity is None:
        typer.echo(
            f"terramech: note: {measured}: column(s) {', '.join(extra)} not fitted (a "
            f"calibration fits {', '.join(CALIBRATION_QUANTITIES)})",
            err=True,
        )
    for c in extra:
        columns.pop(c)
    cal = calibrate(
        case.model,
        case.running_gear,
        case.soil,
        measured=columns,
        fit=names,
        bounds=bound_v or None,
        start=starts or None,
        options=case.options,
        quantities=quantity,
        holdout=None if holdout is None else parse_quantity_list(holdout, "N", "--holdout"),
        confidence=confidence,
        **kw,
    )
    if fmt is CalibrateFormat.json:
        data = cal.to_dict()
        data["measured"] = str(measured)
        text = _as_json(data)
    elif fmt is CalibrateFormat.toml:
        text = cal.soil_toml()
        for n in cal.notes:
            typer.echo(f"terramech: note: {_one_line(n)}", err=True)
    else:
        text = calibration_table(
            cal,
            [
                ("model", case.model),
                ("running gear", describe_running_gear(case.running_gear)),
                ("soil", describe_soil(case.soil) + " (start)"),
                ("measured", f"{measured} ({len(meas)} points)"),
            ],
        )
    _emit(text, output)
    if plot is not None:
        _save(cal.plot(), plot)
