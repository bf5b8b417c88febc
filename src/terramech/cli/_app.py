"""The Typer application behind the ``terramech`` command (interface layer)."""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import json
import os
import sys
import textwrap
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer
from typer.core import TyperGroup

import terramech
from terramech import catalogue
from terramech._files import check_output_path, save_figure, write_text
from terramech._validation import json_safe
from terramech.casefile import (
    TYRE_FIELD_UNITS,
    Case,
    default_case,
    load_case,
    resolve_soil,
)
from terramech.curve import QUANTITIES
from terramech.errors import (
    MissingParameterError,
    OutOfRangeWarning,
    ParameterError,
    TerramechError,
)
from terramech.registry import ModelInfo, get_model, models, traction_curve
from terramech.running_gear import RigidWheel, Tyre
from terramech.schema import DeprecatedKeyWarning
from terramech.terrain.soil import SOIL_FIELDS, Soil
from terramech.terrain.surface import RigidSurface
from terramech.units import parse_quantity_list, parse_slip_range

from ._enlarged_radius import VARIANT_HELP, curve_variant_options, expand_variants
from ._flags import (
    apply_soil_settings,
    bare_quantity,
    join_loads,
    missing_parameter_message,
    slip_grid_note,
)
from ._summary import self_propelled_slip
from ._tables import (
    FORCE_SCALES,
    NOT_PREDICTED,
    block_table,
    display,
    force_unit,
    format_number,
    render_csv,
    render_table,
    tidy_float,
)
from ._uncertain_opts import (  # curve --uncertain (cli/_uncertain.py)
    SamplesOpt,
    Sampling,
    SamplingOpt,
    SeedOpt,
    SobolOpt,
    SobolQuantityOpt,
    UncertainOpt,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from terramech.curve import TractionCurve

__all__ = ["app", "main"]

PROG = "terramech"

# The exception classes of the click that typer runs on (typer >= 0.2x vendors its own
# copy as ``typer._click``; older typer uses the ``click`` package): found through typer's
# public BadParameter so that either works.
_click_exc = sys.modules[typer.BadParameter.__module__]
ClickException: type[Exception] = _click_exc.ClickException
UsageError: type[Exception] = _click_exc.UsageError
NoArgsIsHelpError: type[Exception] | None = getattr(_click_exc, "NoArgsIsHelpError", None)


# --------------------------------------------------------------------------- errors
class CliFailure(ClickException):  # type: ignore[misc,valid-type]
    """An error the CLI reports as one line, ``terramech: error: ...``."""

    def __init__(self, message: str, exit_code: int = 2) -> None:
        super().__init__(_one_line(message))
        self.exit_code = exit_code


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _describe_os_error(exc: OSError) -> str:
    if isinstance(exc, FileNotFoundError) and exc.filename is not None:
        return f"file not found: {exc.filename}"
    if exc.filename is not None and exc.strerror:
        return f"{exc.strerror.lower()}: {exc.filename}"
    return str(exc)


def _error_line(message: str) -> None:
    typer.echo(f"{PROG}: error: {_one_line(message)}", err=True)


class _Group(TyperGroup):
    """Runs every command so that errors come out as one line and exit code 2."""

    def invoke(self, ctx: Any) -> Any:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", OutOfRangeWarning)
            warnings.simplefilter("always", DeprecatedKeyWarning)  # old keys in files
            try:
                return super().invoke(ctx)
            except (typer.Exit, typer.Abort, ClickException):
                raise
            except KeyboardInterrupt:
                raise CliFailure("interrupted") from None
            except OSError as exc:
                if exc.errno == errno.EPIPE:
                    _silence_stdout()
                    raise typer.Exit(1) from None
                raise CliFailure(_describe_os_error(exc)) from None
            except MissingParameterError as exc:
                raise CliFailure(missing_parameter_message(exc)) from None
            except (TerramechError, ValueError) as exc:
                raise CliFailure(str(exc)) from None
            except Exception as exc:
                if os.environ.get("TERRAMECH_DEBUG"):
                    raise
                raise CliFailure(
                    f"internal error ({type(exc).__name__}: {exc}); please report it, "
                    "TERRAMECH_DEBUG=1 shows the traceback",
                    exit_code=1,
                ) from None
            finally:
                shown: set[str] = set()  # a check repeated by the library warns once
                for w in caught:
                    line = _one_line(w.message)
                    if line not in shown:
                        shown.add(line)
                        typer.echo(f"{PROG}: warning: {line}", err=True)

    def main(  # type: ignore[override]
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        try:
            rv = super().main(args, prog_name or PROG, complete_var, False, **extra)
        except CliFailure as exc:
            _error_line(exc.format_message())
            sys.exit(exc.exit_code)
        except UsageError as exc:
            ctx = getattr(exc, "ctx", None)
            if NoArgsIsHelpError is not None and isinstance(exc, NoArgsIsHelpError) and ctx:
                typer.echo(ctx.get_help())
                sys.exit(0)
            tip = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
            _error_line(exc.format_message().rstrip(".") + tip)  # type: ignore[attr-defined]
            sys.exit(2)
        except ClickException as exc:
            _error_line(exc.format_message())  # type: ignore[attr-defined]
            sys.exit(2)
        except (typer.Abort, KeyboardInterrupt):
            _error_line("interrupted")
            sys.exit(2)
        sys.exit(rv if isinstance(rv, int) else 0)


def _silence_stdout() -> None:
    """After a broken pipe (``terramech curve | head``), send the rest of stdout nowhere."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # io.UnsupportedOperation where stdout has no file
        pass


# --------------------------------------------------------------------------- the app
app = typer.Typer(
    name=PROG,
    cls=_Group,
    help=(
        "Traction of off-road wheels and tyres on deformable soil. Quantities take units "
        "('5.8kN', '0.8bar', '686mm', '32deg'); bare numbers are SI (degrees for angles)."
    ),
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"{PROG} {terramech.__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """Traction of off-road wheels and tyres on deformable soil."""


class OutputFormat(StrEnum):
    """What a command prints."""

    table = "table"
    csv = "csv"
    json = "json"


def _model_names() -> list[str]:
    return [m.name for m in models()]


def _complete_models(incomplete: str) -> list[str]:
    return [n for n in _model_names() if n.startswith(incomplete)]


_MODEL_HELP = "Model (registry name): " + ", ".join(_model_names()) + "."


def _checked_output(value: Path | None) -> Path | None:
    """--output is checked when parsed, before the command computes anything."""
    if value is not None:
        check_output_path(value, what="--output")
    return value


def _checked_plot(value: Path | None) -> Path | None:
    """--plot is checked when parsed: a .png, .svg or .pdf name in a writable directory."""
    if value is not None:
        _check_plot_path(value)
    return value


FormatOpt = Annotated[
    OutputFormat, typer.Option("--format", "-f", help="Output format.", case_sensitive=False)
]
OutputOpt = Annotated[
    Path | None,
    typer.Option(
        "--output",
        "-o",
        metavar="FILE",
        help="Write to this file instead of stdout (replaced atomically if it exists).",
        callback=_checked_output,
    ),
]
CaseOpt = Annotated[
    Path | None,
    typer.Option(
        "--case", metavar="FILE", help="Case file (TOML); flags given as well override it."
    ),
]
ModelOpt = Annotated[
    str | None,
    typer.Option(
        "--model", "-m", metavar="NAME", help=_MODEL_HELP, autocompletion=_complete_models
    ),
]
SoilOpt = Annotated[
    str | None,
    typer.Option("--soil", metavar="ID|FILE", help="Catalogue soil id or a soil file (.toml)."),
]
RadiusOpt = Annotated[
    str | None,
    typer.Option("--radius", metavar="LENGTH", help="Rigid wheel radius, e.g. 686mm [m]."),
]
WidthOpt = Annotated[
    str | None, typer.Option("--width", metavar="LENGTH", help="Rigid wheel width, e.g. 300mm [m].")
]
GrouserOpt = Annotated[
    str | None,
    typer.Option("--grouser-height", metavar="LENGTH", help="Rigid wheel grouser height [m]."),
]
TyreOpt = Annotated[str | None, typer.Option("--tyre", metavar="ID", help="Catalogue tyre id.")]
TyreSizeOpt = Annotated[
    str | None,
    typer.Option("--tyre-size", metavar="SIZE", help="Tyre from a size code, e.g. 12.5-20."),
]
InflationOpt = Annotated[
    str | None,
    typer.Option(
        "--inflation", metavar="PRESSURE", help="Tyre inflation pressure, e.g. 1.4bar [Pa]."
    ),
]
LoadOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--load",
        metavar="FORCE[,FORCE...]",
        help="Vertical load, e.g. 5.8kN [N]; several (comma-separated, or --load repeated) "
        "for a family.",
    ),
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="FIELD=VALUE",
        help="Set or override a field of the soil (repeatable), with units, e.g. "
        "--set shear_deformation_modulus=25mm; 'terramech soils --format json' lists them.",
    ),
]
ConeIndexOpt = Annotated[
    str | None,
    typer.Option(
        "--cone-index",
        metavar="PRESSURE",
        help="Cone index of the soil for brixius / wismer_luth, e.g. 1200kPa [Pa] "
        "(same as --set cone_index=...).",
    ),
]
SlipOpt = Annotated[
    str | None,
    typer.Option(
        "--slip",
        metavar="RANGE|LIST",
        help="Slip (S296 travel reduction): start:stop:step, e.g. -0.5:0.9:0.05 (start:stop "
        "takes step 0.05, with a note), or a list 0,0.1.",
    ),
]
OptionOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--option",
        metavar="KEY=VALUE",
        help="Model option key=value (repeatable); number, true/false or text.",
    ),
]
PlotOpt = Annotated[
    Path | None,
    typer.Option(
        "--plot",
        metavar="FILE",
        help="Also write a plot (.png, .svg or .pdf; replaced atomically if it exists).",
        callback=_checked_plot,
    ),
]
MeasuredOpt = Annotated[
    Path | None,
    typer.Option(
        "--measured",
        metavar="FILE.csv",
        help="Compare with your measurements: a CSV with a 'slip' column and columns named "
        "after the curve's quantities, units in brackets (e.g. 'sinkage [mm]', "
        "'net_traction [kN]'); see docs/measurements.md.",
        exists=True,
        dir_okay=False,
    ),
]


# --------------------------------------------------------------------------- building a case
def parse_option(text: str) -> tuple[str, Any]:
    """``"key=value"`` -> (key, value) with the value a bool, None, int, float or string."""
    if "=" not in text:
        raise ParameterError(f"--option must be key=value, got {text!r}")
    key, raw = (part.strip() for part in text.split("=", 1))
    if not key:
        raise ParameterError(f"--option needs a key before '=', got {text!r}")
    low = raw.lower()
    if low in ("true", "yes", "on"):
        return key, True
    if low in ("false", "no", "off"):
        return key, False
    if low in ("none", "null"):
        return key, None
    for kind in (int, float):
        try:
            return key, kind(raw)
        except ValueError:
            pass
    if len(raw) >= 2 and raw[0] == raw[-1] and raw[0] in "'\"":
        raw = raw[1:-1]
    return key, raw


def _running_gear(
    base: RigidWheel | Tyre,
    *,
    radius: str | None,
    width: str | None,
    grouser_height: str | None,
    tyre: str | None,
    tyre_size: str | None,
    inflation: str | None,
) -> RigidWheel | Tyre:
    wheel_flags = {"radius": radius, "width": width, "grouser_height": grouser_height}
    given: dict[str, Any] = {
        k: bare_quantity(v, "--" + k.replace("_", "-"), k)
        for k, v in wheel_flags.items()
        if v is not None
    }
    pressure = None if inflation is None else bare_quantity(inflation, "--inflation", "inflation")
    if tyre is not None and tyre_size is not None:
        raise ParameterError("give --tyre (a catalogue id) or --tyre-size, not both")
    if (tyre is not None or tyre_size is not None) and given:
        raise ParameterError(
            "give a rigid wheel (--radius, --width) or a tyre (--tyre, --tyre-size), not both"
        )
    extra: dict[str, Any] = {} if pressure is None else {"inflation_pressure": pressure}
    if tyre is not None:
        return catalogue.tyre(tyre, **extra)
    if tyre_size is not None:
        return Tyre.from_size(tyre_size, inflation_pressure=pressure)
    if given:
        if pressure is not None:
            raise ParameterError("--inflation applies to a tyre, not to a rigid wheel")
        if isinstance(base, RigidWheel):
            return dataclasses.replace(base, **given)
        missing = [f"--{k}" for k in ("radius", "width") if k not in given]
        if missing:
            raise ParameterError(
                f"the case has a tyre; a rigid wheel needs {' and '.join(missing)} as well"
            )
        return RigidWheel(**given)
    if pressure is not None:
        if not isinstance(base, Tyre):
            raise ParameterError(
                "--inflation applies to a tyre; the case has a rigid wheel "
                "(give --tyre or --tyre-size)"
            )
        return base.replace(inflation_pressure=pressure)
    return base


def build_case(
    *,
    case_file: Path | None,
    model: str | None,
    soil: str | None,
    radius: str | None,
    width: str | None,
    grouser_height: str | None,
    tyre: str | None,
    tyre_size: str | None,
    inflation: str | None,
    load: str | None,
    slip: str | None,
    options: Sequence[str] | None,
    settings: Sequence[str] | None = None,
    cone_index: str | None = None,
) -> Case:
    """The case file (or the packaged default case) with the command-line flags applied.

    ``settings`` are ``--set FIELD=VALUE`` changes of the soil, ``cone_index`` the
    ``--cone-index`` flag. Where the flags change what is run (model, soil, running gear,
    load), the title says what is run instead of the case's own title (:func:`run_title`).
    """
    base = load_case(case_file) if case_file is not None else default_case()
    changes: dict[str, Any] = {}
    if model is not None:
        accepted = get_model(model).options
        stray = [k for k in base.options if k not in accepted]
        if stray and model != base.model:
            raise ParameterError(
                f"option {stray[0]!r} of the case ({base.source}) is not an option of model "
                f"{model!r} (its options: {', '.join(accepted) or 'none'}); "
                "drop it from the case's [options] or leave out --model"
            )
        changes["model"] = model
    if soil is not None:
        changes["soil"] = resolve_soil(soil)
    if settings:
        changes["soil"] = apply_soil_settings(changes.get("soil", base.soil), settings)
    if cone_index is not None:
        ci = bare_quantity(cone_index, "--cone-index", "cone_index")
        terrain = changes.get("soil", base.soil)
        if not isinstance(terrain, Soil):
            raise ParameterError(f"--cone-index is a soil's; {terrain.label!r} is a rigid surface")
        changes["soil"] = terrain.replace(cone_index=ci)
    gear = _running_gear(
        base.running_gear,
        radius=radius,
        width=width,
        grouser_height=grouser_height,
        tyre=tyre,
        tyre_size=tyre_size,
        inflation=inflation,
    )
    if gear is not base.running_gear:
        changes["running_gear"] = gear
    if load is not None:
        changes["load"] = parse_quantity_list(load, "N", "load")
    if slip is not None:
        changes["slip"] = parse_slip_range(slip)
    if options:
        changes["options"] = {**base.options, **dict(parse_option(o) for o in options)}
    if not changes:
        return base
    case = base.replace(**changes)
    if {"model", "soil", "running_gear", "load"} & set(changes):
        case = case.replace(title=run_title(case, base))
    return case


def run_title(case: Case, base: Case | None = None, models: Sequence[str] | None = None) -> str:
    """What a case runs, in one line: model, running gear, soil and load(s).

    ``base`` is the case the flags changed: a case file's own title is kept after the
    description ("from case 'Rover wheel ...'"); the packaged default case's is not (it
    describes its own model, wheel and soil, not these). ``models`` replaces the case's
    model (``compare``).
    """
    gear = case.running_gear
    if isinstance(gear, RigidWheel):
        what = f"rigid wheel R {_mm(gear.radius)} mm x b {_mm(gear.width)} mm"
        if gear.grouser_height:
            what += f" (grousers {_mm(gear.grouser_height)} mm)"
    else:
        what = f"tyre {gear.label}"
        if gear.inflation_pressure is not None:
            what += f" at {format_number(gear.inflation_pressure / 1e5)} bar"
    terrain = case.soil
    where = terrain.id or terrain.name or terrain.label
    if terrain.id and ", with --set " in terrain.name:
        where += " with --set " + terrain.name.split(", with --set ", 1)[1]
    # a variant's run is labelled 'NAME vN'
    required = [get_model(n.split(" ")[0]).required for n in (models or [case.model])]
    if isinstance(terrain, Soil) and terrain.cone_index is not None:
        ci = f"cone index {format_number(terrain.cone_index / 1e3)} kPa"
        if all(r == ("cone_index",) for r in required):  # nothing else of the soil is used
            where = f"soil of {ci}"
        elif any("cone_index" in r for r in required):
            where += f" ({ci})"
    fu = force_unit(case.load)
    name = ", ".join(models) if models else case.model
    title = f"{name}: {what} on {where}, load {describe_loads(case.load, fu)}"
    if base is not None and base.title and base.source != "packaged default case":
        title += f" (from case {base.title!r})"
    return title


# --------------------------------------------------------------------------- descriptions
def _mm(x: float) -> str:
    return format_number(x * 1e3)


def describe_running_gear(gear: RigidWheel | Tyre) -> str:
    """One line on a wheel or tyre, lengths in mm."""
    if isinstance(gear, RigidWheel):
        text = f"rigid wheel R = {_mm(gear.radius)} mm, b = {_mm(gear.width)} mm"
        if gear.grouser_height:
            text += f", grousers {_mm(gear.grouser_height)} mm"
            if gear.grouser_count:
                text += f" x {gear.grouser_count}"
        return (f"{gear.name}: " if gear.name else "") + text
    text = (
        f"tyre {gear.label}: b = {_mm(gear.section_width)} mm, "
        f"d = {_mm(gear.overall_diameter)} mm, {gear.construction}"
    )
    if gear.inflation_pressure is not None:
        p = gear.inflation_pressure
        text += f", inflation {format_number(p / 1e3)} kPa ({format_number(p / 1e5)} bar)"
    return text


def describe_soil(soil: Soil | RigidSurface) -> str:
    """The soil's (or rigid surface's) id and name."""
    if soil.id and soil.name:
        return f"{soil.id}: {soil.name}"
    return soil.label


def describe_loads(load: np.ndarray, unit: str = "kN") -> str:
    """Loads in ``unit`` (kN or N, :func:`~terramech.cli._tables.force_unit`)."""
    return ", ".join(_force_text(w, unit) for w in np.ravel(load))


def _force_text(value: float, unit: str) -> str:
    return f"{format_number(value * FORCE_SCALES[unit])} {unit}"


def _describe_slip(curve: TractionCurve) -> str:
    s = curve.slip.reshape(-1, curve.shape[-1])[0]
    finite = s[np.isfinite(s)]
    span = f"{format_number(finite.min())} to {format_number(finite.max())}" if finite.size else ""
    steps = np.diff(np.sort(finite))
    if steps.size and np.ptp(steps) <= 1e-9 * max(float(steps.max()), 1e-300):
        span += f" in steps of {format_number(float(steps.mean()))}"
    locked = ", locked wheel" if np.any(np.isneginf(s)) else ""
    return f"ASAE S296 travel reduction, {span}{locked} ({s.size} points)"


def _describe_zero(curve: TractionCurve) -> str:
    z = curve.zero_condition
    return f"reference radius {_mm(z.reference_radius)} mm, {z.condition}"


def _options_text(curve: TractionCurve, case_options: dict[str, Any]) -> str:
    used = curve.parameters.get("options", case_options) or {}
    if not used:
        return "(model defaults)"

    def text(v: Any) -> str:
        return repr(tidy_float(v)) if isinstance(v, float) else str(v)

    return ", ".join(f"{k}={text(v)}" for k, v in used.items())


def _header(rows: Sequence[tuple[str, str]]) -> str:
    width = max(len(k) for k, _ in rows)
    lines = []
    for key, value in rows:
        wrapped = textwrap.wrap(value, width=max(40, 100 - width - 2)) or [""]
        lines.append(f"{key.ljust(width)}  {wrapped[0]}")
        lines.extend(" " * (width + 2) + w for w in wrapped[1:])
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- curve output
CURVE_COLUMNS = (
    "slip",
    "slip_index",
    "sinkage",
    "gross_traction",
    "motion_resistance",
    "net_traction",
    "torque",
    "tractive_efficiency",
    "net_traction_ratio",
    "gross_traction_ratio",
    "motion_resistance_ratio",
)


def _rows(arr: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    return np.broadcast_to(np.asarray(arr, dtype=float), shape).reshape(-1, shape[-1])


def _table_force_unit(curves: Iterable[TractionCurve], names: Iterable[str]) -> str:
    """The force unit of a curve or compare table: its loads and its force columns."""
    names = list(names)
    forces = []
    for c in curves:
        units = curve_units(c)
        forces.append(c.load)
        forces += [c.quantity(n) for n in names if units.get(n) == "N" and n in c.columns()]
    return force_unit(*forces)


def curve_table(curve: TractionCurve, case: Case) -> str:
    """The human-readable output of ``terramech curve``."""
    info = get_model(curve.model)
    fu = _table_force_unit([curve], CURVE_COLUMNS)
    head = []
    if case.title:
        head.append(("case", case.title))
    head += [
        ("model", f"{info.name} ({info.family}): {info.summary}"),
        ("soil", describe_soil(case.soil)),
    ]
    if "cone_index" in info.required and isinstance(case.soil, Soil) and case.soil.cone_index:
        head.append(("cone index", f"{format_number(case.soil.cone_index / 1e3)} kPa"))
    head += [
        ("running gear", describe_running_gear(case.running_gear)),
        ("load", describe_loads(case.load, fu)),
        ("slip", _describe_slip(curve)),
        ("zero condition", _describe_zero(curve)),
        ("options", _options_text(curve, case.options)),
    ]
    if info.not_predicted:
        head.append(
            ("not predicted", f"{', '.join(info.not_predicted)} ({NOT_PREDICTED} in the table)")
        )
    head += [("note", n) for n in curve.notes]
    out = [_header(head)]
    shape = curve.shape
    nrow = int(np.prod(shape[:-1])) if len(shape) > 1 else 1
    loads = _rows(curve.load, shape)[:, 0]
    traf = np.broadcast_to(np.asarray(curve.trafficable), shape).reshape(-1, shape[-1])
    for r in range(nrow):
        cols = []
        for name in CURVE_COLUMNS:
            label, unit, scale = display(name, forces=fu)
            values = (
                None
                if name in info.not_predicted
                else _rows(curve.quantity(name), shape)[r] * scale
            )
            cols.append((label, unit, values))
        text = block_table(cols)
        if not traf[r].all():
            marks = ["" if t else "*" for t in traf[r]]
            lines = text.rstrip("\n").split("\n")
            nhead = len(lines) - shape[-1]
            lines = [ln if i < nhead else f"{ln}  {marks[i - nhead]}" for i, ln in enumerate(lines)]
            text = "\n".join(lines) + "\n* beyond the model's trafficability limit\n"
        if nrow > 1:
            out.append(f"\nload {_force_text(loads[r], fu)}\n")
        else:
            out.append("\n")
        out.append(text)
        summary = _summary(
            _rows(curve.slip, shape)[r],
            _rows(curve.net_traction, shape)[r],
            fu,
            _net_at(curve, case, loads[r]),
        )
        if summary:
            out.append(summary + "\n")
    return "".join(out)


def _net_at(curve: TractionCurve, case: Case, load: float) -> Callable[[float], float] | None:
    """The model's net traction [N] at one slip and this load (None for a load-transfer
    curve, whose load changes with the slip)."""
    loads = np.asarray(curve.load, dtype=float)
    if loads.size and float(np.ptp(loads, axis=-1).max()) > 0:
        return None
    options = dict(case.options)

    def net(s: float) -> float:
        c = traction_curve(
            curve.model, case.running_gear, case.soil, float(load), np.array([s]), **options
        )
        return float(c.net_traction.ravel()[0])

    return net


def _summary(
    slip: np.ndarray,
    net: np.ndarray,
    unit: str = "kN",
    net_at: Callable[[float], float] | None = None,
) -> str:
    """Peak net traction and the self-propelled point (zero net traction) of one curve.

    The self-propelled slip is solved on the model (``net_at``) between the grid slips that
    bracket it (:func:`~terramech.cli._summary.self_propelled_slip`), else interpolated.
    """
    ok = np.isfinite(slip) & np.isfinite(net)
    if not np.any(ok):
        return ""
    order = np.argsort(slip[ok])
    s, nt = slip[ok][order], net[ok][order]
    i = int(np.argmax(nt))
    end = " (end of the range)" if i == s.size - 1 and s.size > 1 else ""
    parts = [f"maximum net traction {_force_text(nt[i], unit)} at slip {format_number(s[i])}{end}"]
    zero = self_propelled_slip(s, nt, net_at)
    if zero is not None:
        s0, how = zero
        tail = "" if how == "solved" else " (interpolated on the slip grid)"
        parts.append(f"zero net traction (self-propelled) at slip {format_number(s0, 4)}{tail}")
    return "; ".join(parts)


def _csv_value(v: Any) -> Any:
    if v is None:  # no value: a quantity the model does not predict (an empty cell)
        return ""
    if isinstance(v, bool | np.bool_):
        return bool(v)
    return repr(tidy_float(v))


def curve_csv(curve: TractionCurve) -> str:
    """Every column of the curve, SI units in the headers, one row per operating point.

    A quantity the model does not predict (``ModelInfo.not_predicted``) is an empty cell,
    not the model's placeholder 0 (:mod:`terramech.cli._not_predicted`).
    """
    from terramech.cli._not_predicted import not_predicted

    units = curve_units(curve)
    names = curve.columns()
    headers = [f"{n} [{units.get(n, '-')}]" for n in names] + ["trafficable"]
    shape = curve.shape
    skip = not_predicted(curve.model)
    data = [
        np.full(shape, None, dtype=object).ravel()
        if n in skip
        else np.broadcast_to(np.asarray(curve.quantity(n)), shape).ravel()
        for n in names
    ]
    data.append(np.broadcast_to(np.asarray(curve.trafficable), shape).ravel())
    rows = [[_csv_value(v) for v in row] for row in zip(*data, strict=True)]
    return render_csv(headers, rows)


def _emit(text: str, output: Path | None) -> None:
    """``text`` on stdout, or into ``output``, atomically (an existing file is replaced)."""
    if output is None:
        typer.echo(text, nl=False)
        return
    write_text(output, text)
    typer.echo(f"output written to {output}", err=True)


def _figure(panels: int = 1) -> tuple[Any, list[Axes]]:
    """A matplotlib figure on the Agg canvas (no display needed) with stacked panels."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 2.4 + 2.4 * panels), constrained_layout=True)
    FigureCanvasAgg(fig)
    axes = fig.subplots(panels, 1, sharex=True, squeeze=False)[:, 0]
    return fig, list(axes)


_PLOT_SUFFIXES = (".png", ".svg", ".pdf")


def _check_plot_path(path: Path) -> None:
    """A plot file name: a supported suffix, in an existing, writable directory."""
    check_output_path(path, what="--plot", suffixes=_PLOT_SUFFIXES)


def _save(fig: Any, path: Path) -> None:
    """Save a figure atomically (an existing file is replaced), the format by the suffix."""
    save_figure(fig, path, dpi=150)
    typer.echo(f"plot written to {path}", err=True)


# --------------------------------------------------------------------------- commands
def _as_json(data: Any) -> str:
    """JSON text that never holds NaN or infinity: such a value is ``null``, with a note.

    Every non-finite number (Python or numpy, in arrays too) becomes ``null``; its place,
    kind and reason go into the top-level ``nulls`` table of a dict (beside the ``nulls``
    that :meth:`TractionCurve.to_dict` writes itself), or, for a top-level list, onto stderr
    as ``terramech: note:`` lines. Written with ``allow_nan=False``, so nothing slips by.
    """
    nulls: dict[str, list[dict[str, Any]]] = {}
    clean = json_safe(data, nulls=nulls)
    if nulls:
        if isinstance(clean, dict):
            table = clean.get("nulls")
            if not isinstance(table, dict):
                table = {} if table is None else {"nulls": table}
            clean["nulls"] = {**table, **nulls}
        else:
            for where, groups in nulls.items():
                for g in groups:
                    typer.echo(f"{PROG}: note: {where}: null, {g['reason']}", err=True)
    return json.dumps(_tidy(clean), indent=2, default=str, allow_nan=False) + "\n"


def _tidy(data: Any) -> Any:
    """Every float of a JSON-safe structure through :func:`~._tables.tidy_float`."""
    if isinstance(data, float):
        return tidy_float(data)
    if isinstance(data, dict):
        return {k: _tidy(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [_tidy(v) for v in data]
    return data


@app.command("models")
def models_command(fmt: FormatOpt = OutputFormat.table, output: OutputOpt = None) -> None:
    """List the registered models."""
    infos = models()
    if fmt is OutputFormat.json:
        _emit(_as_json([_model_json(m) for m in infos]), output)
        return
    rows = [m.as_row() for m in infos]
    if fmt is OutputFormat.csv:
        keys = list(rows[0]) if rows else []
        _emit(render_csv(keys, [[r[k] for k in keys] for r in rows]), output)
        return
    keys = ["name", "family", "running gear", "soil inputs", "options", "reference"]
    widths = {"soil inputs": 28, "options": 24, "reference": 48}
    # identifiers (soil inputs, options) are never broken inside a name: a column is as wide
    # as its longest identifier at least; the reference wraps at spaces only
    for k in ("soil inputs", "options"):
        longest = max((len(w) for r in rows for w in (r[k] or "").split()), default=0)
        widths[k] = max(widths[k], longest)

    def wrap(text: str, width: int) -> str:
        return "\n".join(textwrap.wrap(text, width, break_long_words=False, break_on_hyphens=False))

    body = [
        [wrap(r[k], widths[k]) if k in widths and r[k] else r[k] or "-" for k in keys] for r in rows
    ]
    _emit(render_table([k.replace(" ", "\n") for k in keys], body, ["<"] * len(keys)), output)


def _model_json(m: ModelInfo) -> dict[str, Any]:
    return {
        "name": m.name,
        "family": m.family,
        "running_gear": [t.__name__ for t in m.running_gear],
        "soil_inputs": list(m.required),
        "options": m.options,
        "validity": {k: list(v) for k, v in m.validity.items()},
        "summary": m.summary,
        "reference": m.reference,
    }


# Soil table: field -> (header, display unit, scale from SI).
_SOIL_TABLE: tuple[tuple[str, str, str, float], ...] = (
    ("n", "n", "-", 1.0),
    ("k_c", "k_c", "kN m^-(n+1)", 1e-3),
    ("k_phi", "k_phi", "kN m^-(n+2)", 1e-3),
    ("cohesion", "c", "kPa", 1e-3),
    ("friction_angle", "phi", "deg", 1.0),
    ("shear_deformation_modulus", "K", "mm", 1e3),
    ("cone_index", "CI", "kPa", 1e-3),
    ("bulk_density", "density", "kg m^-3", 1.0),
)


def _cell(value: float | None, scale: float = 1.0) -> str:
    return "-" if value is None else format_number(value * scale)


@app.command("soils")
def soils_command(fmt: FormatOpt = OutputFormat.table, output: OutputOpt = None) -> None:
    """List the catalogue soils (k_c, k_phi, c, phi, Janosi K, ...)."""
    soils = catalogue.soils()
    fields = list(SOIL_FIELDS)
    if fmt is OutputFormat.json:
        data = {
            "units": {k: u for k, (u, _) in SOIL_FIELDS.items()},
            "soils": [s.to_dict() for s in soils],
        }
        _emit(_as_json(data), output)
        return
    if fmt is OutputFormat.csv:
        headers = ["id", "name"] + [f"{f} [{SOIL_FIELDS[f][0]}]" for f in fields]
        headers += ["source", "notes"]
        rows = [
            [s.id, s.name]
            + ["" if getattr(s, f) is None else repr(getattr(s, f)) for f in fields]
            + [s.source, s.notes]
            for s in soils
        ]
        _emit(render_csv(headers, rows), output)
        return
    headers = ["id", "name"] + [f"{h}\n[{u}]" for _, h, u, _ in _SOIL_TABLE]
    rows = [
        [s.id, "\n".join(textwrap.wrap(s.name, 30)) or "-"]
        + [_cell(getattr(s, f), scale) for f, _, _, scale in _SOIL_TABLE]
        for s in soils
    ]
    text = render_table(headers, rows, ["<", "<"] + [">"] * len(_SOIL_TABLE))
    text += "(sources and notes: terramech soils --format csv or --format json)\n"
    _emit(text, output)


_TYRE_TABLE: tuple[tuple[str, str, str, float], ...] = (
    ("section_width", "section\nwidth", "mm", 1e3),
    ("overall_diameter", "overall\ndiameter", "mm", 1e3),
    ("rim_diameter", "rim\ndiameter", "mm", 1e3),
    ("section_height", "section\nheight", "mm", 1e3),
    ("inflation_pressure", "inflation", "kPa", 1e-3),
    ("carcass_stiffness", "K_c", "kN m^-1", 1e-3),
    ("pressure_stiffness", "K_p", "N m^-1 Pa^-1", 1.0),
    ("vertical_stiffness", "stiffness", "kN m^-1", 1e-3),
    ("lug_height", "lug\nheight", "mm", 1e3),
)


@app.command("tyres")
def tyres_command(fmt: FormatOpt = OutputFormat.table, output: OutputOpt = None) -> None:
    """List the catalogue tyres."""
    tyres = catalogue.tyres()
    if fmt is OutputFormat.json:
        units = dict(TYRE_FIELD_UNITS)
        _emit(_as_json({"units": units, "tyres": [t.to_dict() for t in tyres]}), output)
        return
    if fmt is OutputFormat.csv:
        keys = ["id", "name", "construction", *TYRE_FIELD_UNITS, "lug_count", "source"]
        headers = [f"{k} [{TYRE_FIELD_UNITS[k]}]" if k in TYRE_FIELD_UNITS else k for k in keys]
        rows = []
        for t in tyres:
            row = []
            for k in keys:
                v = getattr(t, k)
                row.append("" if v is None else repr(v) if isinstance(v, float) else str(v))
            rows.append(row)
        _emit(render_csv(headers, rows), output)
        return
    headers = ["id", "name", "construction"] + [f"{h}\n[{u}]" for _, h, u, _ in _TYRE_TABLE]
    rows = [
        [t.id, "\n".join(textwrap.wrap(t.name, 28)) or "-", t.construction]
        + [_cell(getattr(t, f), scale) for f, _, _, scale in _TYRE_TABLE]
        for t in tyres
    ]
    text = render_table(headers, rows, ["<", "<", "<"] + [">"] * len(_TYRE_TABLE))
    text += "(sources and derived fields: terramech tyres --format json)\n"
    _emit(text, output)


def _slip_note(slip: str | None) -> None:
    """Say which step a ``--slip start:stop`` without a step expanded to (stderr)."""
    note = slip_grid_note(slip)
    if note:
        typer.echo(f"{PROG}: note: {note}", err=True)


#: Model options that give a tyre without a stiffness its deflection (what a --tyre-size
#: tyre lacks), with what each is.
_DEFLECTION_OPTIONS = {
    "hard_surface_deflection": "the tyre's deflection on a hard surface [m], e.g. 0.03",
    "deflection": "the tyre deflection [m], e.g. 0.03",
    "carcass_modulus": "the carcass modulus [N m^-3]",
}


@contextlib.contextmanager
def _tyre_size_hint(
    tyre_size: str | None, names: Sequence[str], tyre: str | None = None
) -> Iterator[None]:
    """A tyre without a stiffness (a --tyre-size tyre, a catalogue tyre without a pressure):
    its deflection errors name the CLI option that gives one."""
    try:
        yield
    except ParameterError as exc:
        text = str(exc)
        given = tyre_size or tyre
        if given is None or not any(w in text for w in ("stiffness", "deflection")):
            raise
        hints = [
            f"--option {k}=... ({what})"
            for k, what in _DEFLECTION_OPTIONS.items()
            if any(k in get_model(n).options for n in names)
        ]
        if tyre_size is not None:
            hint = " or ".join(hints) if hints else "a catalogue --tyre with a stiffness"
            raise ParameterError(
                f"{text}; a tyre from --tyre-size {tyre_size} carries no stiffness: give "
                f"{hint}, or a catalogue --tyre (terramech tyres)"
            ) from None
        raise ParameterError(
            f"{text}; on the command line: --inflation PRESSURE"
            + "".join(f" or {h}" for h in hints)
        ) from None


@app.command("curve")
def curve_command(
    case_file: CaseOpt = None,
    model: ModelOpt = None,
    soil: SoilOpt = None,
    radius: RadiusOpt = None,
    width: WidthOpt = None,
    grouser_height: GrouserOpt = None,
    tyre: TyreOpt = None,
    tyre_size: TyreSizeOpt = None,
    inflation: InflationOpt = None,
    load: LoadOpt = None,
    slip: SlipOpt = None,
    option: OptionOpt = None,
    set_: SetOpt = None,
    cone_index: ConeIndexOpt = None,
    variant: Annotated[
        str | None, typer.Option("--variant", metavar="N", help=VARIANT_HELP)
    ] = None,
    position: Annotated[
        str | None,
        typer.Option(
            "--position",
            metavar="front|rear",
            help="Driven wheel's position: adds the load-transfer curve (needs --wheelbase).",
        ),
    ] = None,
    wheelbase: Annotated[
        str | None,
        typer.Option(
            "--wheelbase", metavar="LENGTH", help="Axle to hitch (or other axle) distance [m]."
        ),
    ] = None,
    hitch_height: Annotated[
        str | None,
        typer.Option(
            "--hitch-height", metavar="LENGTH", help="Hitch height [m]; default axle height."
        ),
    ] = None,
    fmt: FormatOpt = OutputFormat.table,
    output: OutputOpt = None,
    plot: PlotOpt = None,
    measured: MeasuredOpt = None,
    uncertain: UncertainOpt = None,
    samples: SamplesOpt = 256,
    seed: SeedOpt = None,
    sampling: SamplingOpt = Sampling.lhs,
    sobol: SobolOpt = True,
    sobol_quantity: SobolQuantityOpt = "net_traction",
) -> None:
    """Predict a traction curve. With no options, runs the packaged default case."""
    from terramech.cli import _shmulevich
    from terramech.cli._simulate import continuum_redirect

    continuum_redirect(model)  # one MPM run per slip: terramech simulate runs it

    if plot is not None:
        _check_plot_path(plot)
    for flag, text in (("--wheelbase", wheelbase), ("--hitch-height", hitch_height)):
        if text is not None:
            bare_quantity(text, flag)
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
        load=join_loads(load),
        slip=slip,
        options=curve_variant_options(variant, option),
        settings=set_,
        cone_index=cone_index,
    )
    _slip_note(slip)
    if uncertain:  # uncertainty band and Sobol' ranking: cli/_uncertain.py
        from terramech.cli import _uncertain

        _uncertain.curve_band(
            case, uncertain, samples=samples, seed=seed, method=sampling.value, sobol=sobol,
            sobol_quantity=sobol_quantity, fmt=fmt, output=output, plot=plot,
            position=position, measured=measured,
        )  # fmt: skip
        return
    with _tyre_size_hint(tyre_size, [case.model], tyre):
        curve, transfer = _shmulevich.run_curve(
            case, position=position, wheelbase=wheelbase, hitch_height=hitch_height
        )
    if fmt is OutputFormat.json:
        from terramech.cli._not_predicted import curve_dict

        text = _as_json(curve_dict(curve))
    elif fmt is OutputFormat.csv:
        text = curve_csv(curve)
        for note in curve.notes:
            typer.echo(f"{PROG}: note: {_one_line(note)}", err=True)
    else:
        text = curve_table(curve, case)
        if transfer is not None:
            text += _shmulevich.load_table(transfer)
    if measured is not None:
        from terramech.cli import _measured

        transferred = transfer is not None
        _measured.curve_report(case, curve, text, measured, fmt, output, plot, transferred)
        return
    _emit(text, output)
    if plot is not None and (transfer is not None or curve.model == "shmulevich_osetinsky"):
        _shmulevich.plot_curve(curve, plot, transfer)
    elif plot is not None:
        fig, (ax,) = _figure()
        curve.plot(ax=ax)
        _save(fig, plot)


# --------------------------------------------------------------------------- compare
def _compare_options(
    names: Sequence[str], case: Case, cli_options: Sequence[str]
) -> dict[str, dict[str, Any]]:
    per: dict[str, dict[str, Any]] = {n: {} for n in names}
    for key, value in case.options.items():
        for n in names:
            if key in get_model(n).options:
                per[n][key] = value
    for text in cli_options:
        key, value = parse_option(text)
        if "." in key:
            target, key = key.split(".", 1)
            if target not in per:
                raise ParameterError(
                    f"--option {target}.{key}: model {target!r} is not among the compared "
                    f"models ({', '.join(names)})"
                )
            per[target][key] = value
            continue
        targets = [n for n in names if key in get_model(n).options]
        if not targets:
            known = "; ".join(f"{n}: {', '.join(get_model(n).options) or 'none'}" for n in names)
            raise ParameterError(f"no compared model has an option {key!r} (options: {known})")
        for n in targets:
            per[n][key] = value
    return per


def _accepts(info: ModelInfo, gear: RigidWheel | Tyre, terrain: object) -> bool:
    """Whether a model takes this running gear on this kind of terrain (Soil, RigidSurface)."""
    return isinstance(gear, info.running_gear) and isinstance(terrain, info.terrain)


@app.command("compare")
def compare_command(
    model: Annotated[
        list[str] | None,
        typer.Option(
            "--model",
            "-m",
            metavar="NAME",
            help=_MODEL_HELP + " Repeatable; default: every model that takes the running gear.",
            autocompletion=_complete_models,
        ),
    ] = None,
    quantity: Annotated[
        list[str] | None,
        typer.Option(
            "--quantity",
            "-q",
            metavar="NAME",
            help="Quantity to compare (repeatable), e.g. net_traction, sinkage, torque, "
            "tractive_efficiency; default net_traction.",
        ),
    ] = None,
    case_file: CaseOpt = None,
    soil: SoilOpt = None,
    radius: RadiusOpt = None,
    width: WidthOpt = None,
    grouser_height: GrouserOpt = None,
    tyre: TyreOpt = None,
    tyre_size: TyreSizeOpt = None,
    inflation: InflationOpt = None,
    load: LoadOpt = None,
    slip: SlipOpt = None,
    set_: SetOpt = None,
    cone_index: ConeIndexOpt = None,
    option: Annotated[
        list[str] | None,
        typer.Option(
            "--option",
            metavar="[MODEL.]KEY=VALUE",
            help="Model option key=value for every model that has it, or model.key=value "
            "for one (repeatable).",
        ),
    ] = None,
    variant: Annotated[
        list[str] | None,
        typer.Option(
            "--variant",
            metavar="N|all",
            help="Run each named variant (repeatable, or 'all') of the models with a "
            "'variant' option, side by side (enlarged_radius: Table 2 variants 1-5).",
        ),
    ] = None,
    fmt: FormatOpt = OutputFormat.table,
    output: OutputOpt = None,
    plot: PlotOpt = None,
    measured: MeasuredOpt = None,
) -> None:
    """Compare several models on the same case, side by side against slip."""
    from terramech.cli._simulate import continuum_redirect

    for name in model or []:
        continuum_redirect(name)
    if plot is not None:
        _check_plot_path(plot)
    case = build_case(
        case_file=case_file,
        model=None,
        soil=soil,
        radius=radius,
        width=width,
        grouser_height=grouser_height,
        tyre=tyre,
        tyre_size=tyre_size,
        inflation=inflation,
        load=join_loads(load),
        slip=slip,
        options=None,
        settings=set_,
        cone_index=cone_index,
    )
    _slip_note(slip)
    explicit = bool(model)
    if model:
        names = list(dict.fromkeys(model))
        for n in names:
            get_model(n)
    else:
        names = [m.name for m in models() if _accepts(m, case.running_gear, case.soil)]
        if variant:
            names = [n for n in names if "variant" in get_model(n).options]
        if not names:
            raise ParameterError(f"no registered model takes a {type(case.running_gear).__name__}")
    per = _compare_options(names, case, option or [])
    curves: dict[str, TractionCurve] = {}
    skipped: dict[str, str] = {}
    missing: dict[str, MissingParameterError | None] = {}  # label -> why it was skipped
    runs: dict[str, tuple[str, dict[str, Any]]] = {}  # label -> model, options (--measured)
    for label, n, opts in expand_variants(names, per, variant):
        try:
            with _tyre_size_hint(tyre_size, [n], tyre):
                curves[label] = traction_curve(
                    n, case.running_gear, case.soil, case.load_argument, case.slip, **opts
                )
            runs[label] = (n, opts)
        except (MissingParameterError, ParameterError) as exc:
            if explicit:
                raise
            skipped[label] = _one_line(
                missing_parameter_message(exc) if isinstance(exc, MissingParameterError) else exc
            )
            missing[label] = exc if isinstance(exc, MissingParameterError) else None
    if not curves:
        first = next(iter(missing.values()))
        if first is not None and all(
            e is not None and e.parameter == first.parameter for e in missing.values()
        ):  # one missing field stops them all: say it once
            raise MissingParameterError(
                f"no model could run this case: {', '.join(missing)} need the soil's "
                f"{first.parameter} ({first.message.split('(', 1)[1].split(')', 1)[0]}), "
                f"which {case.soil.label!r} does not have",
                parameter=first.parameter,
                hint=first.hint,
                typical=first.typical,
            )
        reasons = "; ".join(f"{n}: {msg}" for n, msg in skipped.items())
        raise ParameterError(f"no model could run this case ({reasons})")
    quantities = list(dict.fromkeys(quantity or ["net_traction"]))
    values = _compare_values(curves, quantities)
    base = load_case(case_file) if case_file is not None else None
    case = case.replace(title=run_title(case, base, models=list(curves)))  # what was run
    if fmt is OutputFormat.json:
        from terramech.cli._not_predicted import curve_dict

        data = {
            "models": {n: curve_dict(c) for n, c in curves.items()},
            "skipped": skipped,
        }
        text = _as_json(data)
    elif fmt is OutputFormat.csv:
        text = _compare_csv(curves, quantities, values)
        for n, msg in skipped.items():
            typer.echo(f"{PROG}: note: skipped {n}: {msg}", err=True)
    else:
        text = _compare_table(case, curves, quantities, values, skipped)
    from terramech.cli._plots import identical_curves, identical_notes

    for note in identical_notes(identical_curves(curves, quantities, values)):
        if fmt is OutputFormat.table:  # said where the user reads the comparison
            text += f"note: {note}\n"
        else:
            typer.echo(f"{PROG}: note: {note}", err=True)
    if measured is not None:
        from terramech.cli import _measured

        args = (case, curves, runs, skipped, quantity, text, measured)
        _measured.compare_report(*args, fmt, output, plot)
        return
    _emit(text, output)
    if plot is not None:
        _compare_plot(case, curves, quantities, values, plot)


def curve_units(curve: TractionCurve) -> dict[str, str]:
    """Column -> SI unit of every column of a curve."""
    units = {name: unit for name, (unit, _) in QUANTITIES.items()}
    units.update({f"motion_resistance_{k}": "N" for k in curve.resistance_components})
    units.update(curve.extra_units)
    return units


def _unit_of(curves: dict[str, TractionCurve], name: str) -> str:
    for c in curves.values():
        units = curve_units(c)
        if name in units:
            return units[name]
    return "-"


def _compare_values(
    curves: dict[str, TractionCurve], quantities: Sequence[str]
) -> dict[tuple[str, str], np.ndarray]:
    out: dict[tuple[str, str], np.ndarray] = {}
    for q in quantities:
        first_error: ParameterError | None = None
        for n, c in curves.items():
            # a placeholder, not a prediction; a variant's curve is labelled 'NAME vN'
            if q in get_model(c.model.split(" ")[0]).not_predicted:
                out[(n, q)] = np.full(c.shape, np.nan)
                continue
            try:
                out[(n, q)] = np.broadcast_to(np.asarray(c.quantity(q), dtype=float), c.shape)
            except ParameterError as exc:
                first_error = first_error or exc
                out[(n, q)] = np.full(c.shape, np.nan)
        if first_error is not None and all(np.all(np.isnan(out[(n, q)])) for n in curves):
            raise first_error
    return out


def _compare_table(
    case: Case,
    curves: dict[str, TractionCurve],
    quantities: Sequence[str],
    values: dict[tuple[str, str], np.ndarray],
    skipped: dict[str, str],
) -> str:
    first = next(iter(curves.values()))
    fu = _table_force_unit(curves.values(), quantities)
    head = []
    if case.title:
        head.append(("case", case.title))
    head += [
        ("models", ", ".join(curves)),
        ("soil", describe_soil(case.soil)),
        ("running gear", describe_running_gear(case.running_gear)),
        ("load", describe_loads(case.load, fu)),
        ("slip", _describe_slip(first)),
    ]
    head += [(f"zero ({n})", _describe_zero(c)) for n, c in curves.items()]
    head += [(f"note ({n})", note) for n, c in curves.items() for note in c.notes]
    head += [(f"skipped {n}", msg) for n, msg in skipped.items()]
    for q in quantities:
        missing = [n for n in curves if np.all(np.isnan(values[(n, q)]))]
        head += [(f"note ({n})", f"no quantity {q!r} in this model") for n in missing]
    out = [_header(head)]
    shape = first.shape
    nrow = int(np.prod(shape[:-1])) if len(shape) > 1 else 1
    slips = _rows(first.slip, shape)
    loads = _rows(first.load, shape)[:, 0]
    for r in range(nrow):
        cols = [("slip", "-", slips[r])]
        for q in quantities:
            label, unit, scale = display(q, _unit_of(curves, q), forces=fu)
            for n, c in curves.items():
                shown = (
                    None  # the model does not predict it: an em dash, not 0
                    if q in get_model(c.model.split(" ")[0]).not_predicted
                    else _rows(values[(n, q)], shape)[r] * scale
                )
                cols.append((f"{n}\n{label}", unit, shown))
        out.append(f"\nload {_force_text(loads[r], fu)}\n" if nrow > 1 else "\n")
        out.append(block_table(cols))
    return "".join(out)


def _compare_csv(
    curves: dict[str, TractionCurve],
    quantities: Sequence[str],
    values: dict[tuple[str, str], np.ndarray],
) -> str:
    first = next(iter(curves.values()))
    shape = first.shape
    headers = ["slip [-]", "load [N]"]
    data = [first.slip.ravel(), np.broadcast_to(first.load, shape).ravel()]
    for q in quantities:
        unit = _unit_of(curves, q)
        for n, c in curves.items():
            headers.append(f"{n} {q} [{unit}]")
            v = values[(n, q)].ravel()
            if q in get_model(c.model.split(" ")[0]).not_predicted or np.all(np.isnan(v)):
                # not predicted, or no such quantity in this model: empty cells, not nan
                v = np.full(v.shape, None, dtype=object)
            data.append(v)
    rows = [[_csv_value(v) for v in row] for row in zip(*data, strict=True)]
    return render_csv(headers, rows)


def _compare_plot(
    case: Case,
    curves: dict[str, TractionCurve],
    quantities: Sequence[str],
    values: dict[tuple[str, str], np.ndarray],
    path: Path,
) -> None:
    """One panel per quantity, one colour per model, one line style per load."""
    from terramech.cli._plots import compare_plot

    compare_plot(case, curves, quantities, values, path)


# --------------------------------------------------------------------------- entry point
def main(argv: Sequence[str] | None = None) -> None:
    """Console-script entry point: run the app; errors exit 2 with one line on stderr."""
    try:
        app(args=list(argv) if argv is not None else None, prog_name=PROG)
    except KeyboardInterrupt:
        _error_line("interrupted")
        sys.exit(2)
