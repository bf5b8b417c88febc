"""``curve --measured FILE`` and ``compare --measured FILE`` (interface layer).

The measurements (:func:`terramech.analysis.measurements.read_measured`: columns named after
the curve's quantities, units in brackets) are compared with each prediction at the measured
slips, the prediction computed at exactly those slips (not interpolated); every measured
quantity gets the mean relative error, bias, RMSE, R^2 and the Leite & Oliveira (2002)
identity test. The table gains a comparison block, ``--format json`` a ``measured`` entry
(statistics and the point pairs), ``--format csv`` becomes the statistics table (one row per
model and quantity, SI), and ``--plot`` draws one panel per measured quantity with the
prediction as lines and the measurements as points.

The ``curve`` and ``compare`` commands in :mod:`terramech.cli._app` call :func:`curve_report`
and :func:`compare_report`.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from terramech.analysis.measurements import (
    MeasuredComparison,
    Measurements,
    compare_measured,
    read_measured,
)
from terramech.cli._tables import display, format_number, render_csv, render_table
from terramech.errors import ParameterError
from terramech.registry import traction_curve

if TYPE_CHECKING:  # pragma: no cover
    from terramech.casefile import Case
    from terramech.curve import TractionCurve

__all__ = ["compare_report", "curve_report", "load_measurements", "plot_measured"]

#: Statistic columns of the CSV (``--format csv`` with ``--measured``), SI.
CSV_STATISTICS = (
    "n",
    "n_relative",
    "mean_relative_error",
    "mean_error",
    "rmse",
    "r2",
    "intercept",
    "slope",
    "f_statistic",
    "f_pvalue",
    "t_statistic",
    "t_pvalue",
    "correlation",
    "identical",
)


def load_measurements(path: Path) -> Measurements:
    """The measurement file, with a slip column (a wheel curve is compared along slip)."""
    meas = read_measured(path)
    if "slip" not in meas:
        tip = (
            "; a tractor's field data (rear_slip, drawbar_force) go to terramech tractor ID "
            "--measured FILE"
            if "rear_slip" in meas
            else ""
        )
        raise ParameterError(
            f"{path}: --measured needs a 'slip' column (ASAE S296 travel reduction, e.g. "
            f"'slip [%]'); found {', '.join(meas.names)}{tip}"
        )
    if not meas.quantities:
        raise ParameterError(
            f"{path}: no measured quantity beside slip and load (e.g. 'net_traction [kN]')"
        )
    return meas


def _at_measured_slips(
    case: Case, model: str, options: Mapping[str, Any], meas: Measurements
) -> TractionCurve:
    """The prediction at exactly the measured slips (the case's loads)."""
    return traction_curve(
        model, case.running_gear, case.soil, case.load_argument, meas["slip"], **options
    )


def _compare_all(
    predictions: Mapping[str, TractionCurve], meas: Measurements, quantities: Sequence[str] | None
) -> dict[str, MeasuredComparison]:
    return {
        label: compare_measured(meas, curve, quantities=quantities)
        for label, curve in predictions.items()
    }


def _force_unit(meas: Measurements, curves: Sequence[TractionCurve]) -> str:
    from terramech.cli._tables import force_unit

    forces = [c.load for c in curves]
    forces += [meas[q] for q in meas.quantities if _si(q) == "N"]
    return force_unit(*forces)


def _si(name: str) -> str:
    from terramech.analysis.measurements import MEASURABLE

    return MEASURABLE.get(name, "N" if name.startswith("motion_resistance_") else "-")


def _describe(meas: Measurements, fu: str) -> str:
    s = meas["slip"]
    text = (
        f"{meas.source}: {len(meas)} points, slip {format_number(float(s.min()))} to "
        f"{format_number(float(s.max()))}; "
    )
    parts = [f"{q} [{meas.units.get(q) or '-'}]" for q in meas.quantities]
    text += "measured " + ", ".join(parts)
    if "load" in meas:
        loads = np.unique(meas["load"])
        scale = 1e-3 if fu == "kN" else 1.0
        text += "; loads " + ", ".join(format_number(w * scale) for w in loads) + f" {fu}"
    return text


def comparison_text(
    results: Mapping[str, MeasuredComparison], meas: Measurements, fu: str, alpha: float = 0.05
) -> str:
    """The comparison block of the table: one row per quantity and model, then the verdicts."""
    headers = [
        "quantity",
        "model",
        "unit",
        "n",
        "MRE\n[%]",
        "bias",
        "RMSE",
        "R^2\n[-]",
        "b0",
        "b1\n[-]",
        "F(H0)\np",
        "t(e)\np",
        "r\n[-]",
        "identical",
    ]
    rows = []
    verdicts = []
    for q in meas.quantities:
        for label, res in results.items():
            if q not in res:
                continue
            a = res[q]
            _, unit, scale = display(q, a.unit, forces=fu)
            c, t = a.comparison, a.identity
            row = [q.replace("_", " "), label, unit, str(a.observed.size)]
            if c is None:
                row += ["-"] * 4
            else:
                row += [
                    format_number(100 * c.mean_relative_error),
                    format_number(c.mean_error * scale),
                    format_number(c.rmse * scale),
                    format_number(c.r2),
                ]
            if t is None:
                row += ["-"] * 6
            else:
                row += [
                    format_number(t.intercept * scale),
                    format_number(t.slope),
                    format_number(t.f_pvalue, 3),
                    format_number(t.t_pvalue, 3),
                    format_number(t.correlation),
                    "yes" if t.identical else "no",
                ]
            rows.append(row)
            said = t.verdict if t is not None else "no identity test"
            if a.note:
                said += f" ({a.note})"
            verdicts.append(f"{label}, {q.replace('_', ' ')}: {said}")
    out = [
        "\n",
        f"measured vs predicted at the measured slips (Leite & Oliveira 2002 identity test, "
        f"alpha = {alpha:g}):\n",
        render_table(headers, rows, ["<", "<", "<"] + [">"] * (len(headers) - 3)),
    ]
    for v in verdicts:
        out.append("\n".join(textwrap.wrap(v, 100, subsequent_indent="  ")) + "\n")
    return "".join(out)


def statistics_csv(results: Mapping[str, MeasuredComparison]) -> str:
    """One row per model and quantity: the statistics in SI (the unit column says which)."""
    headers = ["model", "quantity", "unit", *CSV_STATISTICS, "verdict", "note"]
    rows = []
    for label, res in results.items():
        for q, a in res.items():
            c = a.comparison.to_dict() if a.comparison is not None else {}
            t = a.identity.to_dict() if a.identity is not None else {}
            row: list[Any] = [label, q, a.unit]
            for k in CSV_STATISTICS:
                if k == "n":
                    row.append(str(a.observed.size))
                    continue
                v = c.get(k, t.get(k))
                if k == "mean_error":
                    v = c.get(k)
                row.append("" if v is None else str(v) if isinstance(v, bool | int) else repr(v))
            row += [t.get("verdict", ""), a.note]
            rows.append(row)
    return render_csv(headers, rows)


def measured_json(results: Mapping[str, MeasuredComparison], meas: Measurements) -> dict[str, Any]:
    """The ``measured`` entry of the JSON output: the data (SI) and, per model, the statistics."""
    return {
        "source": meas.source,
        "data": meas.to_dict(),
        "comparison": {label: res.to_dict() for label, res in results.items()},
    }


# --------------------------------------------------------------------------- plot
def plot_measured(
    curves: Mapping[str, TractionCurve],
    results: Mapping[str, MeasuredComparison],
    meas: Measurements,
    title: str,
    path: Path,
) -> None:
    """One panel per measured quantity: each prediction as lines, the measurements as points."""
    from terramech.cli._app import _figure, _save

    quantities = [q for q in meas.quantities if any(q in r for r in results.values())]
    fu = _force_unit(meas, list(curves.values()))
    fig, axes = _figure(len(quantities))
    styles = ["-", "--", ":", "-."]
    loads_m = meas.columns.get("load")
    for ax, q in zip(axes, quantities, strict=True):
        label, unit, scale = display(q, _si(q), forces=fu)
        for mi, (name, c) in enumerate(curves.items()):
            s = c.slip.reshape(-1, c.shape[-1])
            v = np.broadcast_to(np.asarray(c.quantity(q), dtype=float), c.shape)
            v = v.reshape(-1, c.shape[-1]) * scale
            w = np.broadcast_to(c.load, c.shape).reshape(-1, c.shape[-1])[:, 0]
            a = results[name].get(q)
            stat = ""
            if a is not None and a.comparison is not None:
                u = f" {unit}" if unit not in ("-", "") else ""
                stat = (
                    f" (RMSE {format_number(a.comparison.rmse * scale, 3)}{u}, "
                    f"R² {format_number(a.comparison.r2, 3)})"
                )
            for r in range(s.shape[0]):
                tag = f", W = {format_number(w[r] * (1e-3 if fu == 'kN' else 1))} {fu}"
                ax.plot(
                    s[r],
                    v[r],
                    styles[r % len(styles)],
                    color=f"C{mi}",
                    label=f"{name}{tag if s.shape[0] > 1 else ''}{stat if r == 0 else ''}",
                )
        x, y = meas["slip"], meas[q] * scale
        if loads_m is None:
            ax.plot(x, y, "o", color="k", ms=5, mfc="none", label="measured")
        else:
            for k, wl in enumerate(np.unique(loads_m)):
                sel = loads_m == wl
                ax.plot(
                    x[sel],
                    y[sel],
                    "os^vD"[k % 5],
                    color="k",
                    ms=5,
                    mfc="none",
                    label=f"measured, W = {format_number(wl * (1e-3 if fu == 'kN' else 1))} {fu}",
                )
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_ylabel(f"{label.replace(chr(10), ' ')} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small", loc="best")
    axes[0].set_title("\n".join(textwrap.wrap(title, 90)), fontsize=9)
    axes[-1].set_xlabel("slip (ASAE S296 travel reduction) [-]")
    _save(fig, path)


# --------------------------------------------------------------------------- commands
def _title(case: Case, labels: Sequence[str], meas: Measurements) -> str:
    from terramech.cli._app import describe_loads, describe_running_gear

    return (
        f"{', '.join(labels)} vs {Path(meas.source).name}: {case.soil.label}; "
        f"{describe_running_gear(case.running_gear)}; W = {describe_loads(case.load)}"
    )


def curve_report(
    case: Case,
    curve: TractionCurve,
    table: str,
    measured: Path,
    fmt: Any,
    output: Path | None,
    plot: Path | None,
    load_transfer: bool = False,
) -> None:
    """``terramech curve --measured``: the curve's output with the comparison.

    The prediction is computed again at the measured slips; a load-transfer curve
    (``--position``, ``load_transfer=True``) is interpolated along its own slip grid instead.
    """
    from terramech.cli._app import OutputFormat, _as_json, _emit
    from terramech.cli._not_predicted import curve_dict

    meas = load_measurements(measured)
    pred = curve if load_transfer else _at_measured_slips(case, case.model, case.options, meas)
    results = _compare_all({curve.model: pred}, meas, None)
    fu = _force_unit(meas, [curve])
    if fmt is OutputFormat.json:
        text = _as_json({"curve": curve_dict(curve), "measured": measured_json(results, meas)})
    elif fmt is OutputFormat.csv:
        text = statistics_csv(results)
    else:
        head = f"\nmeasured    {_describe(meas, fu)}\n"
        text = table + head + comparison_text(results, meas, fu)
    _emit(text, output)
    if plot is not None:
        plot_measured({curve.model: curve}, results, meas, _title(case, [curve.model], meas), plot)


def compare_report(
    case: Case,
    curves: Mapping[str, TractionCurve],
    runs: Mapping[str, tuple[str, Mapping[str, Any]]],
    skipped: Mapping[str, str],
    quantities: Sequence[str] | None,
    table: str,
    measured: Path,
    fmt: Any,
    output: Path | None,
    plot: Path | None,
) -> None:
    """``terramech compare --measured``: every model's prediction against the measurements.

    ``runs`` maps each label to the model and options it ran with; ``quantities`` (the
    ``--quantity`` flags, or None) limits the comparison to those measured quantities.
    """
    from terramech.cli._app import OutputFormat, _as_json, _emit
    from terramech.cli._not_predicted import curve_dict

    meas = load_measurements(measured)
    wanted = None
    if quantities:
        wanted = [q for q in quantities if q in meas]
        if not wanted:
            raise ParameterError(
                f"{measured}: none of the compared quantities ({', '.join(quantities)}) is "
                f"measured (measured: {', '.join(meas.quantities)})"
            )
    preds = {
        label: _at_measured_slips(case, model, opts, meas) for label, (model, opts) in runs.items()
    }
    results = _compare_all(preds, meas, wanted)
    fu = _force_unit(meas, list(curves.values()))
    if fmt is OutputFormat.json:
        data = {"models": {n: curve_dict(c) for n, c in curves.items()}, "skipped": dict(skipped)}
        text = _as_json({**data, "measured": measured_json(results, meas)})
    elif fmt is OutputFormat.csv:
        text = statistics_csv(results)
    else:
        head = f"\nmeasured    {_describe(meas, fu)}\n"
        text = table + head + comparison_text(results, meas, fu)
    _emit(text, output)
    if plot is not None:
        plot_measured(curves, results, meas, _title(case, list(curves), meas), plot)
