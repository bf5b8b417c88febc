"""``terramech plot FILE...``: overlay saved results in one figure (interface layer).

Reads what the CLI writes and what you measured:

- a curve's JSON (``curve --format json``; with ``--measured``, its measured points too), read
  with :meth:`TractionCurve.from_dict`;
- a comparison's JSON (``compare --format json``): one curve per model;
- a curve's CSV (``curve --format csv``), read with :meth:`TractionCurve.from_csv` (no
  metadata: labelled by the file name);
- a tractor's JSON or CSV (``tractor --format json|csv``, one or several tractors): drawbar
  force, slips, efficiency... against the rear slip;
- any other CSV whose columns are quantities with units (your measurements,
  :func:`terramech.analysis.measurements.read_measured`): drawn as points.

One panel per ``--y`` quantity against slip; labels from each file's metadata (model, soil,
running gear, load: what differs between the files; what they share goes in the title).
"""

from __future__ import annotations

import json
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from terramech.cli._app import _figure, _save, app
from terramech.cli._tables import display, force_unit, format_number
from terramech.curve import QUANTITIES, TractionCurve
from terramech.errors import ParameterError
from terramech.vehicle.tractor import STATE_COLUMNS

__all__ = ["plot_command", "read_series"]

CURVE_DEFAULT = ("net_traction", "tractive_efficiency")
TRACTOR_DEFAULT = ("drawbar_force", "tractive_efficiency")


@dataclass
class Series:
    """One thing to draw: rows of values against an x quantity."""

    parts: list[str]  # label parts (model, soil, gear, load) or [file name]
    x_name: str
    x: np.ndarray  # (rows, n)
    values: dict[str, np.ndarray]  # quantity -> (rows, n), SI
    units: dict[str, str]
    row_labels: list[str] = field(default_factory=list)
    points: bool = False
    label: str = ""


def _rows(a: Any, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(a, dtype=float), shape)
    return arr.reshape(-1, shape[-1]) if arr.ndim else arr.reshape(1, 1)


def _curve_parts(c: TractionCurve, fallback: str) -> list[str]:
    p = c.parameters or {}
    soil = p.get("soil") or {}
    gear = p.get("running_gear") or {}
    if not c.model and not p:
        return [fallback]
    parts = [c.model or fallback, str(soil.get("id") or soil.get("name") or "")]
    if gear.get("type") == "rigid_wheel":
        parts.append(
            f"R {format_number(gear.get('radius', 0) * 1e3)} mm, "
            f"b {format_number(gear.get('width', 0) * 1e3)} mm"
        )
    elif gear.get("type") == "tyre":
        text = str(gear.get("id") or gear.get("name") or "tyre")
        if gear.get("inflation_pressure") is not None:
            text += f" {format_number(gear['inflation_pressure'] / 1e3)} kPa"
        parts.append(text)
    else:
        parts.append("")
    loads = np.unique(np.ravel(c.load))
    if loads.size == 1:  # a family's loads label its rows instead
        parts.append(f"W {format_number(loads[0] / 1e3)} kN")
    else:
        parts.append("")
    opts = p.get("options") or {}
    if "variant" in opts:
        parts.append(f"variant {opts['variant']}")
    return parts


def _from_curve(c: TractionCurve, fallback: str, label: str | None = None) -> Series:
    shape = c.shape
    values = {q: _rows(c.quantity(q), shape) for q in c.columns()}
    units = {q: u for q, (u, _) in QUANTITIES.items()}
    units.update({f"motion_resistance_{k}": "N" for k in c.resistance_components})
    units.update(c.extra_units)
    loads = _rows(c.load, shape)[:, 0]
    rows = [f"W = {format_number(w / 1e3)} kN" for w in loads] if loads.size > 1 else []
    parts = [label] if label else _curve_parts(c, fallback)
    return Series(parts, "slip", _rows(c.slip, shape), values, units, rows)


def _from_points(columns: dict[str, np.ndarray], name: str, x_name: str = "slip") -> Series:
    x = np.asarray(columns[x_name], dtype=float)[None, :]
    values = {q: np.asarray(v, dtype=float)[None, :] for q, v in columns.items()}
    from terramech.analysis.measurements import MEASURABLE  # the analysis layer, when used

    units = {q: MEASURABLE.get(q, "N") for q in columns}
    return Series([f"{name} (measured)"], x_name, x, values, units, points=True)


def _floats(values: Sequence[Any]) -> np.ndarray:
    """A JSON list as floats, null as NaN."""
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _from_tractor(result: dict[str, Any], name: str) -> Series:
    data = result["sweep"]["data"]
    cols = {k: _floats(vals) for k, vals in data.items()}
    label = result.get("label") or result.get("tractor") or name
    values = {k: v[None, :] for k, v in cols.items()}
    units = dict(result["sweep"].get("units") or STATE_COLUMNS)
    return Series([str(label)], "rear_slip", values["rear_slip"], values, units)


def read_series(path: Path) -> list[Series]:
    """The series a saved result holds (see the module docstring for what is read)."""
    name = path.stem
    if path.suffix.lower() == ".json":
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ParameterError(f"{path}: not JSON ({exc.msg}, line {exc.lineno})") from None
        out: list[Series] = []
        if isinstance(data, dict) and "shape" in data and "data" in data:
            return [_from_curve(TractionCurve.from_dict(data), name)]
        if isinstance(data, dict) and "curve" in data:
            out.append(_from_curve(TractionCurve.from_dict(data["curve"]), name))
        elif isinstance(data, dict) and "models" in data:
            for label, d in data["models"].items():
                s = _from_curve(TractionCurve.from_dict(d), name)
                if d.get("parameters", {}).get("options", {}).get("variant") is None:
                    s.parts[0] = label
                out.append(s)
        elif isinstance(data, dict) and "sweep" in data:
            return [_from_tractor(data, name)]
        elif isinstance(data, dict) and "tractors" in data:
            return [_from_tractor(t, name) for t in data["tractors"]]
        else:
            raise ParameterError(
                f"{path}: not a terramech result (a curve, compare or tractor JSON: keys "
                "'data' and 'shape', 'curve', 'models' or 'sweep')"
            )
        meas = data.get("measured")
        if isinstance(meas, dict) and "data" in meas:
            cols = {k: _floats(vals) for k, vals in meas["data"]["data"].items()}
            out.append(_from_points(cols, Path(str(meas.get("source", name))).stem))
        return out
    if path.suffix.lower() != ".csv":
        raise ParameterError(f"{path}: terramech plot reads .json and .csv files")
    from terramech.analysis.measurements import read_measured  # the analysis layer, when used

    text = path.read_text(encoding="utf-8-sig")
    header = next((ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")), "")
    names = [h.split("[")[0].strip() for h in header.split(",")]
    if {"slip", "load", "sinkage", "net_traction", "torque"} <= set(names):
        return [_from_curve(TractionCurve.from_csv(path), name)]
    if {"rear_slip", "drawbar_force"} <= set(names) and set(names) <= set(STATE_COLUMNS) | {
        "tractor"
    }:
        sweep = _from_points(dict(read_measured(path).columns), name, "rear_slip")
        sweep.points, sweep.parts = False, [name]  # a tractor's sweep (tractor --format csv)
        return [sweep]
    meas = read_measured(path)
    x = "slip" if "slip" in meas else "rear_slip" if "rear_slip" in meas else None
    if x is None:
        raise ParameterError(f"{path}: needs a 'slip' (or 'rear_slip') column to plot against")
    return [_from_points(dict(meas.columns), name, x)]


def _labels(series: Sequence[Series]) -> str:
    """Give each series the label parts that differ; return the shared ones (the title)."""
    lines = [s for s in series if not s.points]  # measured points keep their own label
    width = max((len(s.parts) for s in lines), default=0)
    padded = [s.parts + [""] * (width - len(s.parts)) for s in lines]
    shared = [i for i in range(width) if len(lines) > 1 and len({p[i] for p in padded}) == 1]
    for s in series:
        if s.label:
            continue
        if s.points:
            s.label = s.parts[0]
            continue
        p = s.parts + [""] * (width - len(s.parts))
        s.label = ", ".join(x for i, x in enumerate(p) if i not in shared and x) or p[0]
    return "; ".join(padded[0][i] for i in shared if padded[0][i]) if padded else ""


@app.command("plot")
def plot_command(
    files: Annotated[
        list[Path],
        typer.Argument(
            metavar="FILE...",
            help="Saved results (.json or .csv from curve, compare, tractor) or measurements.",
            exists=True,
            dir_okay=False,
        ),
    ],
    y: Annotated[
        str | None,
        typer.Option(
            "--y",
            metavar="Q[,Q...]",
            help="Quantities to plot, one panel each (default net_traction,tractive_efficiency; "
            "drawbar_force,tractive_efficiency for tractors).",
        ),
    ] = None,
    label: Annotated[
        list[str] | None,
        typer.Option("--label", metavar="TEXT", help="Label of each file, in order (repeatable)."),
    ] = None,
    title: Annotated[
        str | None, typer.Option("--title", metavar="TEXT", help="Plot title.")
    ] = None,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot",
            "-o",
            "--output",
            metavar="FILE",
            help="The plot to write (.png, .svg or .pdf; replaced atomically if it exists).",
        ),
    ] = None,
) -> None:
    """Overlay saved results (curves, comparisons, tractor sweeps, measurements) in one plot."""
    from terramech.cli._app import _check_plot_path

    if plot is None:
        raise ParameterError("terramech plot needs --plot FILE (or -o FILE), e.g. --plot out.png")
    _check_plot_path(plot)
    if label and len(label) != len(files):
        raise ParameterError(f"--label given {len(label)} times for {len(files)} files")
    series: list[Series] = []
    for i, f in enumerate(files):
        got = read_series(f)
        if label:
            for s in got:
                s.label = label[i] if len(got) == 1 else f"{label[i]}: {s.parts[0]}"
        series += got
    available: dict[str, None] = {}
    for s in series:
        available.update(dict.fromkeys(s.values))
    if y is None:
        lines = [s for s in series if not s.points]
        if lines and all(s.x_name == "rear_slip" for s in lines):
            wanted = list(TRACTOR_DEFAULT)
        else:
            wanted = list(CURVE_DEFAULT)
        wanted = [q for q in wanted if q in available] or list(available)[:2]
    else:
        wanted = [q.strip() for q in y.split(",") if q.strip()]
        for q in wanted:
            if q not in available:
                raise ParameterError(
                    f"no file has the quantity {q!r}; they have: {', '.join(available)}"
                )
    shared = _labels(series)
    forces = [
        s.values[q] for s in series for q in wanted if q in s.values and s.units.get(q) == "N"
    ]
    fu = force_unit(*forces) if forces else "kN"
    fig, axes = _figure(len(wanted))
    styles = ["-", "--", ":", "-."]
    markers = "osD^v<>"
    last_labels: tuple[str, ...] = ()
    for ax, q in zip(axes, wanted, strict=True):
        unit_si = next(s.units.get(q, "-") for s in series if q in s.values)
        name, unit, scale = display(q, unit_si, forces=fu)
        k_line = k_pts = 0
        for si, s in enumerate(series):
            if q not in s.values:
                continue
            v = s.values[q] * scale
            if s.points:
                ax.plot(
                    s.x[0], v[0], markers[k_pts % 7], color="k", mfc="none", ms=5, label=s.label
                )
                k_pts += 1
                continue
            for r in range(v.shape[0]):
                tag = f", {s.row_labels[r]}" if s.row_labels else ""
                ax.plot(s.x[r], v[r], styles[r % 4], color=f"C{si % 10}", label=f"{s.label}{tag}")
            k_line += 1
        if not any(np.isfinite(s.values[q]).any() for s in series if q in s.values):
            # e.g. the sinkage of brixius or wismer_luth, which their files leave empty (null)
            why = f"no values of {q} in these files (a quantity a model does not predict)"
            ax.text(0.5, 0.62, why, transform=ax.transAxes, ha="center", va="center", color="0.3")
            typer.echo(f"terramech: note: {why}", err=True)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_ylabel(f"{name.replace(chr(10), ' ')} [{unit}]")
        ax.grid(True, alpha=0.3)
        labels = tuple(ax.get_legend_handles_labels()[1])
        if labels != last_labels:  # a panel with the same lines as the one above needs none
            ax.legend(fontsize="small", loc="best")
            last_labels = labels
    xs = {s.x_name for s in series}
    axes[-1].set_xlabel(
        "rear slip (D497 travel reduction) [-]"
        if xs == {"rear_slip"}
        else "slip (ASAE S296 travel reduction) [-]"
    )
    head = title or shared or ", ".join(f.name for f in files)
    axes[0].set_title("\n".join(textwrap.wrap(head, 90)), fontsize=9)
    _save(fig, plot)
