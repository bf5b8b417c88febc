"""``terramech tractors`` and ``terramech tractor`` (interface layer)."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Annotated, Any, overload

import numpy as np
import typer

from terramech import catalogue
from terramech.casefile import load_tractor_file
from terramech.cli._app import (
    FormatOpt,
    OutputFormat,
    OutputOpt,
    PlotOpt,
    _as_json,
    _check_plot_path,
    _emit,
    _figure,
    _save,
    app,
)
from terramech.cli._flags import bare_cone_index_hint
from terramech.cli._tables import block_table, format_number, render_csv, render_table
from terramech.errors import ParameterError
from terramech.units import parse_quantity
from terramech.vehicle.tractor import (
    STATE_COLUMNS,
    Tractor,
    ballast_advice,
    solve_at_rear_slip,
    sweep,
)

__all__ = ["tractor_command", "tractors_command"]

#: Sweep table columns: key, header, display unit, scale from SI.
_SWEEP_TABLE = (
    ("drawbar_force", "drawbar\nforce", "kN", 1e-3),
    ("front_slip", "front\nslip", "-", 1.0),
    ("rear_slip", "rear\nslip", "-", 1.0),
    ("slip_ratio", "lambda", "-", 1.0),
    ("speed", "speed", "km/h", 3.6),
    ("front_load", "front\nload", "kN", 1e-3),
    ("rear_load", "rear\nload", "kN", 1e-3),
    ("front_axle_torque", "front axle\ntorque", "kN m", 1e-3),
    ("rear_axle_torque", "rear axle\ntorque", "kN m", 1e-3),
    ("engine_torque", "engine\ntorque", "N m", 1.0),
    ("tractive_efficiency", "tractive\nefficiency", "-", 1.0),
    ("drawbar_power", "drawbar\npower", "kW", 1e-3),
    ("fuel_rate", "fuel", "L/h", 1.0),
)


def _load_tractor(spec: str, pressure: str | None) -> Tractor:
    if spec.lower().endswith(".toml"):
        return load_tractor_file(Path(spec), pressure)
    return Tractor.from_catalogue(spec, pressure)


@app.command("tractors")
def tractors_command(fmt: FormatOpt = OutputFormat.table, output: OutputOpt = None) -> None:
    """List the catalogue tractors."""
    recs = catalogue.tractors()
    if fmt is OutputFormat.json:
        _emit(_as_json(recs), output)
        return
    keys = [
        "id",
        "drive",
        "weight [kN]",
        "engine [kW]",
        "front tyre",
        "rear tyre",
        "pressures [kPa]",
    ]
    rows = []
    for r in recs:
        ps = "; ".join(
            f"{k}: {v['front'] / 1e3:g}/{v['rear'] / 1e3:g}"
            for k, v in r["pressure_settings"].items()
        )
        rows.append(
            [
                r["id"],
                r["drive"],
                format_number(r["weight"] / 1e3),
                format_number(r["engine_power"] / 1e3),
                r["front_tyre"],
                r["rear_tyre"],
                ps,
            ]
        )
    if fmt is OutputFormat.csv:
        _emit(render_csv(keys, rows), output)
        return
    text = render_table([k.replace(" [", "\n[") for k in keys], rows, ["<"] * len(keys))
    text += "(assumptions and sources: terramech tractors --format json)\n"
    _emit(text, output)


@overload
def _force(text: str | None, name: str, default: float) -> float: ...
@overload
def _force(text: str | None, name: str, default: None = None) -> float | None: ...
def _force(text: str | None, name: str, default: float | None = None) -> float | None:
    return default if text is None else parse_quantity(text, "N", name)


@app.command("tractor")
def tractor_command(
    tractors: Annotated[
        list[str],
        typer.Argument(
            metavar="ID|FILE.toml[@CHANGE,...]...",
            help="Catalogue id or a tractor file. Several, or ID@CHANGES (pressure=gp, "
            "front=90kPa, rear=80kPa, front_ballast=200kg, rear_ballast=400kg, label=...), "
            "are compared in one table and one plot.",
        ),
    ],
    cone_index: Annotated[
        str | None,
        typer.Option(
            "--cone-index",
            metavar="PRESSURE",
            help="Cone index before the front tyre, e.g. 1200kPa.",
        ),
    ] = None,
    rear_cone_index: Annotated[
        str | None,
        typer.Option(
            "--rear-cone-index",
            metavar="PRESSURE",
            help="Cone index before the rear tyre (default: as front).",
        ),
    ] = None,
    pressure: Annotated[
        str | None,
        typer.Option(
            "--pressure", metavar="NAME", help="Pressure setting of the record (e.g. sp, gp)."
        ),
    ] = None,
    k: Annotated[
        float, typer.Option("--k", help="Adjustment factor K on the gross traction.")
    ] = 1.0,
    start: Annotated[
        str | None,
        typer.Option("--start", metavar="FORCE", help="First drawbar force (default 0)."),
    ] = None,
    step: Annotated[
        str | None, typer.Option("--step", metavar="FORCE", help="Force step (default 0.5kN).")
    ] = None,
    max_force: Annotated[
        str | None, typer.Option("--max-force", metavar="FORCE", help="Last force tried.")
    ] = None,
    measured: Annotated[
        Path | None,
        typer.Option(
            "--measured",
            metavar="FILE.csv",
            help="Field data: rear_slip, drawbar_force columns with units.",
        ),
    ] = None,
    ballast: Annotated[
        bool, typer.Option("--ballast", help="Ballast and inflation advice at the working force.")
    ] = False,
    drawbar: Annotated[
        str | None,
        typer.Option(
            "--drawbar",
            metavar="FORCE",
            help="Working drawbar force for --ballast (default: 70 % of the peak).",
        ),
    ] = None,
    fmt: FormatOpt = OutputFormat.table,
    output: OutputOpt = None,
    plot: PlotOpt = None,
) -> None:
    """Drawbar sweep of a tractor after ASABE D497 (with field comparison and ballast advice)."""
    if plot is not None:
        _check_plot_path(plot)
    if len(tractors) > 1 or "@" in tractors[0]:
        if measured is not None or ballast:
            raise ParameterError(
                "--measured and --ballast take one tractor; several are compared side by side"
            )
        if cone_index is None:
            raise ParameterError("--cone-index is required, e.g. --cone-index 1200kPa")
        from terramech.cli import _tractor_compare

        _tractor_compare.run(
            tractors,
            pressure=pressure,
            load=_load_tractor,
            cone_index=parse_quantity(cone_index, "Pa", "cone index"),
            rear_cone_index=None
            if rear_cone_index is None
            else parse_quantity(rear_cone_index, "Pa", "rear cone index"),
            k=k,
            start=_force(start, "start", 0.0),
            step=_force(step, "step", 500.0),
            max_force=_force(max_force, "max force"),
            drawbar=_force(drawbar, "drawbar"),
            fmt=fmt,
            output=output,
            plot=plot,
        )
        return
    tractor = tractors[0]
    tr = _load_tractor(tractor, pressure)
    if cone_index is None:
        raise ParameterError("--cone-index is required, e.g. --cone-index 1200kPa (D497 needs it)")
    ci = parse_quantity(cone_index, "Pa", "cone index")
    ci_r = (
        None
        if rear_cone_index is None
        else parse_quantity(rear_cone_index, "Pa", "rear cone index")
    )
    with bare_cone_index_hint(("--cone-index", cone_index), ("--rear-cone-index", rear_cone_index)):
        sw = sweep(
            tr,
            ci,
            rear_cone_index=ci_r,
            adjustment_factor=k,
            start=_force(start, "start", 0.0),
            step=_force(step, "step", 500.0),
            max_force=_force(max_force, "max force"),
        )
    st = sw.state
    result: dict[str, Any] = {
        "tractor": tr.label,
        "cone_index": ci,
        "rear_cone_index": sw.rear_cone_index,
        "adjustment_factor": k,
        "stop_reason": sw.stop_reason,
        "stop_detail": sw.stop_detail,
        "sweep": st.to_dict(),
        "assumptions": list(tr.assumptions),
    }
    lines = [
        f"tractor     {tr.label}: {tr.name}",
        f"soil        cone index {ci / 1e3:.5g} kPa (front), "
        f"{sw.rear_cone_index / 1e3:.5g} kPa (rear); K = {k:g}",
        f"tyres       front {tr.front_tyre.label} at "
        f"{(tr.front_tyre.inflation_pressure or 0) / 1e3:g} kPa, "
        f"rear {tr.rear_tyre.label} at {(tr.rear_tyre.inflation_pressure or 0) / 1e3:g} kPa",
        f"stopped by  {sw.stop_reason} ({sw.stop_detail})",
        f"limit       at most {sw.limits['max_drawbar_force'] / 1e3:.4g} kN drawbar pull on "
        f"this soil (at rear slip {sw.limits['rear_slip_at_max']:.3f}; engine power aside)",
    ]
    # The analysis layer (scipy.stats) loads here, when a tractor is solved, not at startup.
    from terramech.analysis import (
        calibrate_adjustment_factor,
        compare,
        identity_test,
        peak_slip_ratio,
        read_measurements,
    )

    mask = st.rear_slip > 0.03
    if np.count_nonzero(mask) >= 3:
        pk = peak_slip_ratio(st.slip_ratio[mask], st.drawbar_force[mask])
        result["peak_slip_ratio"] = pk
        lines.append(
            f"peak        {pk['drawbar_force'] / 1e3:.4g} kN at lambda = {pk['slip_ratio']:.3f}"
            + ("" if pk["method"] else " (largest point; force still rising)")
        )
    comparison_text = ""
    meas = None
    if measured is not None:
        meas = read_measurements(measured)
        pred = solve_at_rear_slip(
            tr, meas["rear_slip"], ci, rear_cone_index=ci_r, adjustment_factor=k
        )
        cmp_ = compare(meas["drawbar_force"], pred.drawbar_force)
        idt = identity_test(meas["drawbar_force"], pred.drawbar_force)
        cal = calibrate_adjustment_factor(
            tr, ci, meas["rear_slip"], meas["drawbar_force"], rear_cone_index=ci_r
        )
        result["measured"] = {
            "comparison": cmp_.to_dict(),
            "identity_test": idt.to_dict(),
            "calibrated_k": cal.to_dict(),
        }
        comparison_text = (
            "\n".join(
                [
                    f"measured    {measured} ({cmp_.n} points), drawbar force vs rear slip",
                    f"  mean relative error {cmp_.mean_relative_error:.2%}, "
                    f"bias {cmp_.mean_error / 1e3:+.4g} kN, "
                    f"RMSE {cmp_.rmse / 1e3:.4g} kN, R^2 {cmp_.r2:.4f}",
                    f"  Leite & Oliveira: b0 = {idt.intercept / 1e3:.4g} kN, b1 = {idt.slope:.4f}, "
                    f"F(H0) = {idt.f_statistic:.4g} (p {idt.f_pvalue:.3g}), "
                    f"t(e) = {idt.t_statistic:.4g} "
                    f"(p {idt.t_pvalue:.3g}), r = {idt.correlation:.4f}",
                    f"  verdict: {idt.verdict}",
                    f"  calibrated K = {cal.estimate:.4f} +/- {cal.std_error:.4f} (95 %: "
                    f"{cal.ci95[0]:.4f}-{cal.ci95[1]:.4f}), RMSE {cal.rmse / 1e3:.4g} kN",
                ]
            )
            + "\n"
        )
    ballast_text = ""
    if ballast:
        p_w = _force(drawbar, "drawbar")
        if p_w is None:
            if len(st) == 0:
                raise ParameterError("the sweep has no point; give --drawbar")
            p_w = 0.7 * float(np.max(st.drawbar_force))
        rec_ps = None
        if not tractor.lower().endswith(".toml"):
            rec_ps = catalogue.tractor(tractor)["pressure_settings"]
        adv = ballast_advice(
            tr, ci, p_w, rear_cone_index=ci_r, adjustment_factor=k, pressure_settings=rec_ps
        )
        result["ballast"] = adv.to_dict()
        bl = [f"ballast     at {p_w / 1e3:.4g} kN: {adv.verdict}"]
        most = f"{adv.max_ballast:g} kg"
        for o in adv.options:
            if o["ballast"] is not None:
                got = f"{o['ballast']:.0f} kg: rear slip {o['rear_slip']:.3f}"
            elif o["rear_slip"] is not None:
                got = f"band not reached: rear slip {o['rear_slip']:.3f} with {most}"
            else:
                got = f"no operating point with up to {most}"
            bl.append(
                f"  {o['placement']:<18} {got}; most pull with {most}: "
                f"{o['max_drawbar_force'] / 1e3:.4g} kN"
            )
        for pz in adv.pressures:
            if pz["rear_slip"] is None:
                bl.append(
                    f"  pressure {pz['setting']:<4} {pz['front'] / 1e3:g}/{pz['rear'] / 1e3:g} "
                    f"kPa: no operating point (most pull {pz['max_drawbar_force'] / 1e3:.4g} kN)"
                )
                continue
            bl.append(
                f"  pressure {pz['setting']:<4} {pz['front'] / 1e3:g}/{pz['rear'] / 1e3:g} kPa: "
                "rear slip "
                f"{pz['rear_slip']:.3f}, front slip {pz['front_slip']:.3f}, efficiency "
                f"{pz['tractive_efficiency']:.3f}, fuel {pz['fuel_rate']:.3g} L/h (D497.5)"
            )
        for ts in adv.tyre_sets:
            got = f"rear slip {ts['rear_slip']:.3f}" if ts["reaches"] else "does not reach the pull"
            bl.append(
                f"  tyres {ts['tractor']} {ts['setting']:<3} ({ts['front_tyre']} / "
                f"{ts['rear_tyre']}): most pull {ts['max_drawbar_force'] / 1e3:.4g} kN, {got}"
            )
        ballast_text = "\n".join(bl) + "\n"
    if fmt is OutputFormat.json:
        _emit(_as_json(result), output)
    elif fmt is OutputFormat.csv:
        keys = list(STATE_COLUMNS)
        headers = [f"{c} [{STATE_COLUMNS[c]}]" for c in keys]
        rows = [
            [repr(float(v)) for v in row]
            for row in zip(*(np.ravel(st.columns[c]) for c in keys), strict=True)
        ]
        _emit(render_csv(headers, rows), output)
    else:
        table = (
            block_table([(h, u, st.columns[key] * sc) for key, h, u, sc in _SWEEP_TABLE])
            if len(st)
            else "(no point inside the limits)\n"
        )
        notes = "\n".join(textwrap.wrap("notes: " + "; ".join(st.notes), 100)) + "\n"
        _emit("\n".join(lines) + "\n" + table + comparison_text + ballast_text + notes, output)
    if plot is not None:
        fig, axes = _figure(3)
        sw.plot(axes=axes)
        if meas is not None:
            axes[0].plot(meas["rear_slip"], meas["drawbar_force"] / 1e3, "ko", label="measured")
            axes[0].legend(fontsize="small")
        _save(fig, plot)
