"""The request bodies of the JSON API and the work behind each computing route.

Every body is a pydantic model (unknown keys refused; units and ranges in the field
descriptions); the library builds and checks the objects (:mod:`terramech.web._build`), so
what a route accepts is what the library accepts, and each refusal is the library's message.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from terramech import catalogue, schema
from terramech.casefile import Case, soil_from_dict
from terramech.errors import MissingParameterError, ParameterError
from terramech.registry import get_model, models
from terramech.store import Store
from terramech.terrain.soil import Soil
from terramech.units import parse_quantity, parse_quantity_list, parse_slip_range
from terramech.web._build import (
    NotFound,
    catalogue_tractor_fields,
    gear_from_request,
    measurements_from_record,
    refuse_paths,
    robot_case_from_request,
    soil_from_request,
    tractor_from_request,
)
from terramech.web._limits import Limits
from terramech.web._models import model_of
from terramech.web._names import RunName, run_name_field
from terramech.web._simulate import SimulateJob, prepare_simulation


# ----------------------------------------------------------------------------- JSON
def jsonable(obj: Any) -> Any:
    """Plain JSON: numpy arrays and scalars to lists and numbers, NaN and infinity to None,
    tuples to lists."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if obj is None or isinstance(obj, str | int | float | bool):
        return obj
    if hasattr(obj, "to_dict"):
        return jsonable(obj.to_dict())
    return str(obj)


# ----------------------------------------------------------------------------- bodies
SoilBody = model_of(schema.SOIL, name="Soil")
TyreBody = model_of(schema.TYRE, name="Tyre")
USER_TYRE_NOTE = (
    "or 'user:<id>', a tyre of the user's library (GET /api/tyres), built with its fields"
)
TractorBody = model_of(
    schema.TRACTOR,
    name="Tractor",
    notes={"front_tyre": USER_TYRE_NOTE, "rear_tyre": USER_TYRE_NOTE},
)
RobotBody = model_of(schema.ROBOT_CASE, name="RobotCase")

RigidWheelGear = model_of(
    schema.WHEEL,
    name="RigidWheelGear",
    extra_fields={"kind": (Literal["rigid_wheel"], Field(description="a rigid wheel"))},
)
TyreGear = model_of(
    schema.TYRE,
    name="TyreGear",
    extra_fields={"kind": (Literal["tyre"], Field(description="a pneumatic tyre"))},
)
Gear = Annotated[RigidWheelGear | TyreGear, Field(discriminator="kind")]  # type: ignore[valid-type]

Quantity = float | str
LOAD_DESC = (
    "vertical load on the wheel [N]: a number, a string with its unit ('4kN') or a list "
    "(a family of curves); > 0"
)
SLIP_DESC = (
    "ASAE S296 travel reduction [-]: a list, or 'start:stop:step' ('-0.5:0.9:0.05'); "
    "each <= 1 (driving 0 < s <= 1, towed and braked s < 0); default: the model's grid"
)


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid")


class MeasurementSet(_Body):
    """A measured data set: one list per quantity, all of one length."""

    name: str = Field("", description="a readable name")
    source: str = Field("", description="where the data came from")
    notes: str = Field("", description="anything a user should know")
    columns: dict[str, list[float | None]] = Field(
        description="quantity -> values (slip [-], net_traction [N], torque [N m], sinkage "
        "[m], load [N], ..., drawbar_force [N], rear_slip [-]); null: not measured"
    )
    units: dict[str, str] = Field(
        default_factory=dict,
        description="quantity -> unit of its values where not SI ({'sinkage': 'mm'})",
    )


class _Prediction(_Body):
    soil_id: str | None = Field(
        None, description="a saved soil's id, or a catalogue soil or rigid-surface id"
    )
    soil: SoilBody | None = Field(None, description="the soil's fields")  # type: ignore[valid-type]
    gear_id: str | None = Field(
        None, description="a saved tyre's id, or a catalogue tyre or robot wheel id"
    )
    gear: Gear | None = Field(
        None, description='the running gear: {"kind": "rigid_wheel" | "tyre", ...}'
    )
    load: Quantity | list[Quantity] = Field(description=LOAD_DESC)
    slip: list[float] | str | None = Field(None, description=SLIP_DESC)


class CurveRequest(_Prediction):
    """One model's traction curve."""

    model: str = Field(description="registry name (GET /api/models)")
    options: dict[str, Any] = Field(default_factory=dict, description="model options")
    measurement_id: str | None = Field(
        None,
        description="a saved measurement set: the answer is then {'curve', 'measured'} with "
        "the statistics of each measured quantity (MRE, bias, RMSE, R^2, Leite & Oliveira)",
    )
    save: bool = Field(False, description="save the result as a run (X-Run-Id header)")
    run_name: RunName | None = run_name_field()


class CompareRequest(_Prediction):
    """Several models on one case."""

    models: list[str] | None = Field(
        None, description="registry names; default every model that takes the running gear"
    )
    options: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="model name -> its options"
    )
    save: bool = Field(False, description="save the result as a run (X-Run-Id header)")
    run_name: RunName | None = run_name_field()


class _TractorBody(_Body):
    tractor_id: str | None = Field(None, description="a saved tractor's id or a catalogue id")
    tractor: TractorBody | None = Field(None, description="the fields of a tractor file")  # type: ignore[valid-type]
    pressure: str | None = Field(None, description="pressure setting (default: the tractor's)")
    cone_index: Quantity = Field(description="cone index of the soil [Pa] (front); > 0")
    rear_cone_index: Quantity | None = Field(
        None, description="cone index under the rear axle [Pa] (default: the front's)"
    )
    adjustment_factor: float = Field(
        1.0, gt=0, le=10, description="adjustment factor K on the gross traction [-]"
    )
    front_tyre: str | None = Field(
        None,
        description="replace the tractor's front tyres: a catalogue tyre id or 'user:<id>' "
        "(a saved tyre)",
    )
    rear_tyre: str | None = Field(
        None,
        description="replace the tractor's rear tyres: a catalogue tyre id or 'user:<id>'",
    )


class TractorSweepRequest(_TractorBody):
    """The ASABE D497 drawbar sweep of a tractor (optionally compared with field data)."""

    start: Quantity = Field(0.0, description="first drawbar force [N]; >= 0")
    step: Quantity = Field(500.0, description="force step [N]; > 0")
    max_force: Quantity | None = Field(None, description="last force tried [N]")
    measurement_id: str | None = Field(
        None,
        description="a saved measurement set with rear_slip [-] and drawbar_force [N]: the "
        "answer then has 'measured' (the predicted drawbar force at each measured rear slip, "
        "MRE, bias, RMSE, R^2, the Leite & Oliveira identity test and the fitted K)",
    )
    measured: MeasurementSet | None = Field(
        None, description="the field data inline (columns rear_slip and drawbar_force)"
    )


class BallastRequest(_TractorBody):
    """Ballast and inflation advice at a working drawbar force."""

    drawbar: Quantity = Field(description="working drawbar force [N]; > 0")
    band: tuple[float, float] = Field(
        (0.08, 0.15), description="the rear-slip band to reach [-] (low, high)"
    )
    max_ballast: Quantity = Field(3000.0, description="most ballast tried [kg]")
    ballast_step: Quantity = Field(25.0, description="ballast step [kg]; > 0")
    tyre_sets: bool = Field(
        True, description="also try the catalogue's other tyre sets of a catalogue tractor"
    )
    save: bool = Field(False, description="save the result as a run (X-Run-Id header)")
    run_name: RunName | None = run_name_field()


class RobotBudgetRequest(_Body):
    """The resistance, torque and power budget of a robot at its operating point."""

    robot_id: str | None = Field(None, description="a saved robot's id")
    robot: RobotBody | None = Field(None, description="the fields of a robot case file")  # type: ignore[valid-type]
    run_sweep: bool = Field(
        True,
        description="run the case's wheel design sweep ([sweep]: diameters x widths x "
        "grouser heights, at most max_sweep_points designs) when it has one; the answer's "
        "'sweep' holds it",
    )
    save: bool = Field(False, description="save the result as a run (X-Run-Id header)")
    run_name: RunName | None = run_name_field()


class IdentifyRequest(_Body):
    """Soil parameters from the user's own tests (bevameter, shear, cone penetrometer)."""

    kind: Literal["bevameter", "shear", "cone"]
    data: dict[str, list[float]] = Field(
        description="bevameter: plate_width [m], sinkage [m], pressure [Pa]; shear: "
        "normal_stress [Pa], displacement [m], shear_stress [Pa]; cone: depth [m] and force "
        "[N] or cone_index [Pa] (optional insertion); one entry per reading, SI units"
    )
    coverage: float = Field(0.95, gt=0, lt=1, description="coverage of the intervals [-]")
    cohesion: float | None = Field(None, ge=0, description="bevameter: cohesion [Pa]")
    bulk_density: float | None = Field(None, gt=0, description="bevameter: density [kg m^-3]")
    envelope: Literal["fit", "peak", "residual"] = Field("fit", description="shear envelope")
    residual_fraction: float = Field(0.2, gt=0, lt=1, description="shear: residual tail [-]")
    depth: tuple[float, float] = Field((0.0, 0.15), description="cone: depth range [m]")
    cone_area: Literal["large", "small"] | float = Field(
        "large", description="cone: base area, 'large' 323 mm^2, 'small' 130 mm^2, or [m^2]"
    )
    save_as: str | None = Field(
        None,
        description="bevameter or shear: save the identified soil in the user's library "
        "under this name (the answer's soil_id names it)",
    )
    base_soil_id: str | None = Field(
        None,
        description="with save_as: a saved or catalogue soil that supplies the fields this "
        "test does not identify (a bevameter gives no cohesion or friction angle)",
    )


class CalibrateRequest(_Prediction):
    """Fit a model's soil fields and options to measured traction, torque and sinkage."""

    model: str = Field(description="registry name")
    load: Quantity | list[Quantity] | None = Field(  # type: ignore[assignment]
        None, description="the load of every point [N] when the data have no load column"
    )
    measurement_id: str | None = Field(None, description="a saved measurement set")
    measured: MeasurementSet | None = Field(None, description="the measured data")
    fit: list[str] = Field(description="the soil fields or options to fit ('k_phi', 'c1')")
    bounds: dict[str, tuple[float, float]] | None = Field(None, description="name -> (low, high)")
    start: dict[str, float] | None = Field(None, description="name -> starting value")
    options: dict[str, Any] = Field(default_factory=dict, description="model options")
    quantities: list[str] | None = Field(None, description="which measured quantities to fit")
    holdout: list[float] | None = Field(None, description="loads [N] kept out of the fit")
    confidence: float = Field(0.95, gt=0, lt=1, description="interval confidence [-]")


class SweepJob(_Body):
    """A sweep (terramech.analysis.sweep) of a sweep case (the sweep case file's keys)."""

    kind: Literal["sweep"]
    run_name: RunName | None = run_name_field("when the job is done")
    case: dict[str, Any] = Field(
        description="the keys of a sweep case file (docs/sweeps.md): model, soil, wheel or "
        "tyre, load, slip, options, design, sample; or model = 'tractor' with tractor, "
        "cone_index, drawbar_force, ...; or model = 'robot' with robot = a saved robot's id "
        "or a robot case's fields, terrain, mass, slope, speed, ...; catalogue ids only, "
        "no file paths"
    )


class UncertaintyJob(_Prediction):
    """An uncertainty band (terramech.analysis.propagate) of one model's curve."""

    kind: Literal["uncertainty"]
    run_name: RunName | None = run_name_field("when the job is done")
    model: str = Field(description="registry name")
    options: dict[str, Any] = Field(default_factory=dict, description="model options")
    spread: dict[str, Any] = Field(
        description="input -> spread, e.g. {'k_phi': ['normal', 0.1]} (docs/uncertainty.md)"
    )
    samples: int = Field(256, ge=2, description="number of samples [-]")
    method: Literal["lhs", "sobol", "random"] = "lhs"
    seed: int | None = Field(None, ge=0, description="seed: the same seed, the same band")
    percentiles: list[float] = Field([5.0, 50.0, 95.0], description="band percentiles [%]")


JobRequest = Annotated[SweepJob | UncertaintyJob | SimulateJob, Field(discriminator="kind")]


# ----------------------------------------------------------------------------- work
def _slip(slip: list[float] | str | None, limits: Limits) -> np.ndarray | None:
    if slip is None:
        return None
    arr = parse_slip_range(slip) if isinstance(slip, str) else np.asarray(slip, dtype=float)
    limits.check("max_slip_points", int(np.size(arr)), "slip points")
    return np.asarray(arr, dtype=float)


def _load(load: Any) -> np.ndarray:
    value = [str(v) if isinstance(v, str) else v for v in load] if isinstance(load, list) else load
    return np.atleast_1d(parse_quantity_list(value, "N", "load"))


def _refuse_simulation(model: str) -> None:
    if model == "continuum":
        raise ParameterError(
            "model 'continuum' is a soil simulation (minutes to hours), not run by this "
            "route; run it with `terramech simulate`"
        )


def build_case(
    store: Store, req: _Prediction, model: str, options: Mapping[str, Any], limits: Limits
) -> Case:
    """The :class:`~terramech.casefile.Case` of a prediction request (checked)."""
    _refuse_simulation(model)
    get_model(model)
    soil = soil_from_request(store, req.soil_id, _dump(req.soil))
    gear = gear_from_request(store, req.gear_id, _dump(req.gear))
    load = _load(req.load)
    slip = _slip(req.slip, limits)
    n_slip = 101 if slip is None else slip.size
    limits.check("max_curve_points", int(load.size * n_slip), "operating points (loads x slips)")
    return Case(
        model=model, running_gear=gear, soil=soil, load=load, slip=slip, options=dict(options)
    )


def _dump(obj: BaseModel | None) -> dict[str, Any] | None:
    return None if obj is None else obj.model_dump(exclude_none=True)


def measurement_set(store: Store, mid: str) -> Any:
    rec = store.get("measurements", mid)
    if rec is None:
        raise NotFound(f"no saved measurement set with id {mid!r}")
    return measurements_from_record(rec.data, rec.name or f"measurement set {mid}")


def curve(store: Store, req: CurveRequest, limits: Limits) -> Any:
    case = build_case(store, req, req.model, req.options, limits)
    result = case.run()
    if req.measurement_id is None:
        return result.to_dict()
    from terramech.analysis.measurements import compare_measured

    meas = measurement_set(store, req.measurement_id)
    return {"curve": result.to_dict(), "measured": compare_measured(meas, result).to_dict()}


def compare(store: Store, req: CompareRequest, limits: Limits) -> dict[str, Any]:
    soil = soil_from_request(store, req.soil_id, _dump(req.soil))
    gear = gear_from_request(store, req.gear_id, _dump(req.gear))
    explicit = bool(req.models)
    if req.models:
        names = list(dict.fromkeys(req.models))
    else:
        names = [
            m.name
            for m in models()
            if m.name != "continuum"
            and isinstance(gear, m.running_gear)
            and isinstance(soil, m.terrain)
        ]
    limits.check("max_models", len(names), "models to compare")
    for n in req.options:
        if n not in names:
            raise ParameterError(
                f"options for model {n!r}, which is not compared ({', '.join(names)})"
            )
    curves: dict[str, Any] = {}
    skipped: dict[str, str] = {}
    for n in names:
        _refuse_simulation(n)
        get_model(n)
        try:
            case = build_case(store, req, n, req.options.get(n, {}), limits)
            curves[n] = case.run().to_dict()
        except (MissingParameterError, ParameterError) as exc:
            if explicit:
                raise
            skipped[n] = str(exc)
    if not curves:
        raise ParameterError(
            "no model could run this case ("
            + "; ".join(f"{n}: {m}" for n, m in skipped.items())
            + ")"
        )
    return {"models": curves, "skipped": skipped}


def _force(value: Any, name: str) -> float:
    return parse_quantity(value, "N", name)


def _tractor_common(store: Store, req: _TractorBody) -> tuple[Any, Any, float, float | None]:
    tyres = {"front_tyre": req.front_tyre, "rear_tyre": req.rear_tyre}
    tr, settings = tractor_from_request(
        store, req.tractor_id, _dump(req.tractor), req.pressure, tyres
    )
    ci = parse_quantity(req.cone_index, "Pa", "cone_index")
    ci_r = (
        None
        if req.rear_cone_index is None
        else parse_quantity(req.rear_cone_index, "Pa", "rear_cone_index")
    )
    return tr, settings, ci, ci_r


def tractor_sweep(store: Store, req: TractorSweepRequest, limits: Limits) -> dict[str, Any]:
    from terramech._validation import check_range
    from terramech.vehicle.tractor import sweep

    tr, _, ci, ci_r = _tractor_common(store, req)
    start = float(check_range("start", _force(req.start, "start"), unit="N", ge=0.0))
    step = float(check_range("step", _force(req.step, "step"), unit="N", gt=0.0))
    top = tr.weight if req.max_force is None else _force(req.max_force, "max_force")
    limits.check("max_slip_points", int(max(0.0, top - start) / step) + 1, "drawbar forces")
    sw = sweep(
        tr,
        ci,
        rear_cone_index=ci_r,
        adjustment_factor=req.adjustment_factor,
        start=start,
        step=step,
        max_force=None if req.max_force is None else top,
    )
    out = {
        "tractor": tr.label,
        "tyres": {"front": tr.front_tyre.label, "rear": tr.rear_tyre.label},
        "cone_index": ci,
        "rear_cone_index": sw.rear_cone_index,
        "adjustment_factor": req.adjustment_factor,
        "stop_reason": sw.stop_reason,
        "stop_detail": sw.stop_detail,
        "limits": sw.limits,
        "sweep": sw.state.to_dict(),
        "assumptions": list(tr.assumptions),
    }
    meas = _measured_of(store, req.measurement_id, req.measured, limits)
    if meas is not None:
        out["measured"] = tractor_measured(tr, meas, ci, ci_r, req.adjustment_factor)
    return out


def _measured_of(
    store: Store, mid: str | None, inline: MeasurementSet | None, limits: Limits
) -> Any:
    if mid is not None and inline is not None:
        raise ParameterError("give measurement_id (a saved measurement set) or measured, not both")
    if inline is not None:
        _rows(inline.columns, limits)
        return measurements_from_record(inline.model_dump(), inline.name or "measured")
    return None if mid is None else measurement_set(store, mid)


def tractor_measured(tr: Any, meas: Any, ci: float, ci_r: float | None, k: float) -> dict[str, Any]:
    """Field data of a tractor (rear slip, drawbar force) against its prediction, as
    ``terramech tractor --measured`` gives them: the predicted drawbar force at each
    measured rear slip, the comparison statistics, the Leite & Oliveira (2002) identity
    test and the adjustment factor K fitted to the data."""
    from terramech.analysis import (
        calibrate_adjustment_factor,
        compare,
        identity_test,
    )
    from terramech.vehicle.tractor import solve_at_rear_slip

    for need in ("rear_slip", "drawbar_force"):
        if need not in meas:
            raise ParameterError(
                f"the measured data need a {need} column to compare a tractor (they have: "
                f"{', '.join(meas.names)})"
            )
    slip = np.asarray(meas["rear_slip"], dtype=float)
    force = np.asarray(meas["drawbar_force"], dtype=float)
    keep = np.isfinite(force)
    note = ""
    if not np.all(keep):
        note = f"{int(np.count_nonzero(~keep))} row(s) without a drawbar force left out"
    slip, force = slip[keep], force[keep]
    if slip.size < 3:
        raise ParameterError(
            f"the measured data have {slip.size} point(s) with a rear slip and a drawbar "
            "force; the comparison needs at least 3"
        )
    pred = solve_at_rear_slip(tr, slip, ci, rear_cone_index=ci_r, adjustment_factor=k)
    cmp_ = compare(force, pred.drawbar_force)
    idt = identity_test(force, pred.drawbar_force)
    cal = calibrate_adjustment_factor(tr, ci, slip, force, rear_cone_index=ci_r)
    return {
        "source": meas.source,
        "n": int(slip.size),
        "note": note,
        "rear_slip": slip,
        "observed": force,
        "predicted": np.asarray(pred.drawbar_force, dtype=float),
        "unit": "N",
        "comparison": cmp_.to_dict(),
        "identity_test": idt.to_dict(),
        "calibrated_k": cal.to_dict(),
    }


def tractor_ballast(store: Store, req: BallastRequest, limits: Limits) -> dict[str, Any]:
    from terramech._validation import check_range
    from terramech.vehicle.tractor import ballast_advice

    tr, settings, ci, ci_r = _tractor_common(store, req)
    most = check_range(
        "max_ballast", parse_quantity(req.max_ballast, "kg", "max_ballast"), unit="kg", ge=0.0
    )
    step = check_range(
        "ballast_step", parse_quantity(req.ballast_step, "kg", "ballast_step"), unit="kg", gt=0.0
    )
    limits.check("max_slip_points", int(most / step) + 1, "ballast steps")
    drawbar = check_range("drawbar", _force(req.drawbar, "drawbar"), unit="N", gt=0.0)
    adv = ballast_advice(
        tr,
        ci,
        float(drawbar),
        band=req.band,
        rear_cone_index=ci_r,
        adjustment_factor=req.adjustment_factor,
        max_ballast=float(most),
        ballast_step=float(step),
        pressure_settings=settings,
        tyre_sets=req.tyre_sets,
    )
    return dict(adv.to_dict())


def robot_budget(store: Store, req: RobotBudgetRequest, limits: Limits) -> dict[str, Any]:
    """The budget's ``to_dict()`` and, where the case has a ``[sweep]`` (and ``run_sweep``),
    its wheel design sweep (:func:`robot_sweep`)."""
    case = robot_case_from_request(store, req.robot_id, _dump(req.robot))
    out: dict[str, Any] = {
        "robot": case.robot.name or "",
        "title": case.title,
        "budget": case.budget().to_dict(),
    }
    if case.sweep is not None and req.run_sweep:
        out["sweep"] = robot_sweep(case, limits)
    return out


def robot_sweep(case: Any, limits: Limits) -> dict[str, Any]:
    """A robot case's wheel design sweep (:func:`terramech.vehicle.robot.design_sweep`):
    what ``terramech robot --format json`` gives (best, steepest, feasible count) and the
    grid itself (axes [m]; gradeability [deg], motor power [W], margin [N] and feasible,
    each shaped diameters x widths x grouser heights) for the design chart."""
    sw = case.sweep
    axes = (sw["diameters"], sw["widths"], sw["grouser_heights"])
    designs = int(np.prod([np.size(a) for a in axes]))
    limits.check("max_sweep_points", designs, "wheel designs of the robot's sweep")
    res = case.run_sweep()
    return {
        "best": res.best,
        "steepest": res.steepest(),
        "target_gradeability": res.target_gradeability,
        "feasible_designs": int(np.sum(res.feasible)),
        "designs": int(res.feasible.size),
        "diameters": res.diameters,
        "widths": res.widths,
        "grouser_heights": res.grouser_heights,
        "gradeability": res.gradeability,
        "motor_power": res.motor_power,
        "margin": res.margin,
        "feasible": res.feasible,
        "units": {
            "diameters": "m",
            "widths": "m",
            "grouser_heights": "m",
            "gradeability": "deg",
            "motor_power": "W",
            "margin": "N",
            "target_gradeability": "deg",
        },
    }


def _rows(columns: Mapping[str, list[Any]], limits: Limits) -> None:
    n = max((len(v) for v in columns.values()), default=0)
    limits.check("max_measurement_rows", n, "data rows")


def identify(store: Store, req: IdentifyRequest, limits: Limits) -> dict[str, Any]:
    """The identification's ``to_dict()`` with the data (SI), the fitted values at the data
    points and, with ``save_as``, the id of the soil saved from it."""
    from terramech.analysis import identify as ident

    _rows(req.data, limits)
    data = {k: np.asarray(v, dtype=float) for k, v in req.data.items()}
    if req.kind == "bevameter":
        res = ident.bevameter(
            data, coverage=req.coverage, cohesion=req.cohesion, bulk_density=req.bulk_density
        )
    elif req.kind == "shear":
        res = ident.shear(
            data,
            envelope=req.envelope,
            coverage=req.coverage,
            residual_fraction=req.residual_fraction,
        )
    else:
        res = ident.cone(data, depth=req.depth, cone_area=req.cone_area, coverage=req.coverage)
    out = dict(res.to_dict())
    out["data"] = {k: np.asarray(v, dtype=float) for k, v in res.data.items()}
    out["fitted"] = np.asarray(res.fitted, dtype=float)
    if req.save_as is not None:
        out["soil_id"] = _save_identified(store, req, res)
    elif req.base_soil_id is not None:
        raise ParameterError("base_soil_id goes with save_as (the name of the soil to save)")
    return out


def _save_identified(store: Store, req: IdentifyRequest, res: Any) -> str:
    if req.kind == "cone":
        raise ParameterError(
            "save_as: a cone index is not a soil's fields (use it as cone_index of a tractor)"
        )
    if not req.save_as or not req.save_as.strip():
        raise ParameterError("save_as must be a name (not empty)")
    base = None
    if req.base_soil_id is not None:
        base = soil_from_request(store, req.base_soil_id, None)
        if not isinstance(base, Soil):
            raise ParameterError(f"base_soil_id {req.base_soil_id!r} is a rigid surface")
    soil = res.to_soil(base, name=req.save_as.strip())
    fields = {
        k: v
        for k, v in jsonable(soil.to_dict()).items()
        if k in schema.SOIL.names and v is not None and k not in ("type", "derived")
    }
    fields["name"] = req.save_as.strip()
    fields["source"] = f"identified from {req.kind} data ({res.method.split(';')[0]})" + (
        f" on {req.base_soil_id}" if req.base_soil_id else ""
    )
    fields = {k: v for k, v in fields.items() if k in schema.SOIL.names}
    soil_from_dict(fields, section="identified soil")  # what is saved always builds
    return store.add("soils", fields["name"], fields)


def calibrate(store: Store, req: CalibrateRequest, limits: Limits) -> dict[str, Any]:
    from terramech.analysis.calibration import calibrate as run_calibration

    _refuse_simulation(req.model)
    soil = soil_from_request(store, req.soil_id, _dump(req.soil))
    gear = gear_from_request(store, req.gear_id, _dump(req.gear))
    if (req.measurement_id is None) == (req.measured is None):
        raise ParameterError("give measurement_id (a saved measurement set) or measured")
    if req.measured is not None:
        _rows(req.measured.columns, limits)
        meas = measurements_from_record(req.measured.model_dump(), req.measured.name or "measured")
    else:
        assert req.measurement_id is not None
        meas = measurement_set(store, req.measurement_id)
    limits.check("max_calibration_evaluations", 100 * len(req.fit) ** 2, "calibration cost")
    columns = {k: np.asarray(v, dtype=float) for k, v in meas.columns.items()}
    load = None if req.load is None else _load(req.load)
    res = run_calibration(
        req.model,
        gear,
        soil,  # type: ignore[arg-type]
        measured=columns,
        fit=req.fit,
        load=None if load is None else (float(load[0]) if load.size == 1 else load),
        bounds=req.bounds,
        start=req.start,
        options=req.options,
        quantities=req.quantities,
        holdout=req.holdout,
        confidence=req.confidence,
    )
    return dict(res.to_dict())


# ----------------------------------------------------------------------------- jobs
def prepare_job(store: Store, req: Any, limits: Limits) -> tuple[Any, int]:
    """Check a job's inputs before it is queued; returns (what the work needs, points)."""
    if isinstance(req, SimulateJob):
        return prepare_simulation(req, limits)
    if isinstance(req, SweepJob):
        from terramech.sweepfile import sweep_from_dict

        if req.case.get("model") == "robot":
            design = _robot_sweep_design(store, req.case)
        else:
            refuse_paths(req.case, "case")
            _refuse_simulation(str(req.case.get("model")))
            design = sweep_from_dict(req.case, where="case")
        limits.check("max_sweep_points", int(design.n_points), "sweep operating points")
        return design, int(design.n_points)
    limits.check("max_samples", req.samples, "uncertainty samples")
    case = build_case(store, req, req.model, req.options, limits)
    return case, req.samples


def _robot_sweep_design(store: Store, case: Mapping[str, Any]) -> Any:
    """A ``model = "robot"`` sweep whose ``robot`` is a saved robot's id or the fields of a
    robot case (the web API reads no robot case files)."""
    from terramech.sweepfile import sweep_from_dict

    rest = dict(case)
    spec = rest.pop("robot", None)
    refuse_paths(rest, "case")  # terrain files and the like
    if isinstance(spec, str) and ("/" in spec or spec.lower().endswith((".toml", ".json"))):
        raise ParameterError(
            f"case.robot = {spec!r} names a robot case file; the web API reads no files on "
            "the server: give a saved robot's id or the robot case's fields"
        )
    if isinstance(spec, str):
        rc = robot_case_from_request(store, spec, None)
    elif isinstance(spec, Mapping):
        rc = robot_case_from_request(store, None, spec)
    else:
        raise ParameterError(
            f"case.robot = {spec!r}: a robot sweep needs robot = a saved robot's id or a table "
            "of a robot case's fields (robot, wheel or tyre, terrain, operation, options; "
            "docs/formats/robot.md)"
        )
    return sweep_from_dict(rest, where="case", robot_case=rc)


def sweep_work(design: Any) -> Any:
    def work(_inputs: dict[str, Any], progress: Any) -> Any:
        from terramech.analysis.sweep import run

        res = run(design, progress=progress)
        return {"metadata": res.metadata(), "columns": res.columns}

    return work


def uncertainty_work(case: Case, req: UncertaintyJob) -> Any:
    def work(_inputs: dict[str, Any], progress: Any) -> Any:
        from terramech.analysis.uncertainty import propagate

        band = propagate(
            case.model,
            case.running_gear,
            case.soil,  # type: ignore[arg-type]
            load=case.load_argument,
            slip=case.slip,
            spread=req.spread,
            samples=req.samples,
            method=req.method,
            seed=req.seed,
            percentiles=req.percentiles,
            options=case.options,
            progress=progress,
        )
        return band.to_dict()

    return work


# ----------------------------------------------------------------------------- catalogue
def catalogue_ids(kind: str) -> list[str]:
    return {
        "soils": catalogue.soil_ids,
        "tyres": catalogue.tyre_ids,
        "wheels": catalogue.wheel_ids,
        "surfaces": catalogue.surface_ids,
        "tractors": catalogue.tractor_ids,
        "materials": catalogue.material_ids,
    }[kind]()


def catalogue_entry(kind: str, cid: str) -> dict[str, Any]:
    getter: dict[str, Any] = {
        "soils": lambda i: catalogue.soil(i).to_dict(),
        "tyres": lambda i: catalogue.tyre(i).to_dict(),
        "wheels": lambda i: catalogue.wheel(i).to_dict(),
        "surfaces": lambda i: catalogue.surface(i).to_dict(),
        "tractors": catalogue_tractor_fields,
        "materials": catalogue.material,
    }
    if cid not in catalogue_ids(kind):
        raise NotFound(f"no catalogue {kind[:-1]} {cid!r} (ids: {', '.join(catalogue_ids(kind))})")
    return {"id": cid, **jsonable(getter[kind](cid))}


def copy_of_catalogue(kind: str, cid: str) -> dict[str, Any]:
    """The fields of a catalogue entry as a saved record of ``kind`` holds them."""
    if kind not in ("soils", "tyres", "tractors"):
        raise ParameterError(f"copy_from applies to soils, tyres and tractors, not {kind}")
    entry = catalogue_entry(kind, cid)
    entry.pop("type", None)
    entry.pop("derived", None)
    if kind == "tyres":
        entry.pop("id", None)
    table = {"soils": schema.SOIL, "tyres": schema.TYRE, "tractors": schema.TRACTOR}[kind]
    return {k: v for k, v in entry.items() if k in table.names and v is not None}
