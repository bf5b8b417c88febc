"""Round trips (issue 17, item 5): TractionCurve -> JSON / CSV -> from_dict / from_csv gives the
same arrays and metadata, for registered models with resistance components, extras and notes,
for a family of loads, and for curves holding NaN and infinities (arrays and parameters)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

import terramech as tm
from terramech.cli import app
from terramech.cli._app import curve_csv
from terramech.curve import CSV_ZERO_CONDITION, QUANTITIES, TractionCurve
from terramech.errors import ParameterError
from terramech.kinematics import ZeroCondition
from terramech.registry import get_model
from terramech.terrain.surface import RigidSurface

LOAM = tm.Soil(
    k_c=5270.0,
    k_phi=1.51504e6,
    n=0.7,
    cohesion=1720.0,
    friction_angle=29.0,
    shear_deformation_modulus=0.025,
    bulk_density=1600.0,
    cone_index=1.0e6,
    name="sandy loam (test)",
)
WHEEL = tm.RigidWheel(radius=0.5, width=0.3)
SLIPS = [-np.inf, -0.6, -0.3, 0.0, 0.1, 0.25, 0.5, 0.9]


def _tyre():
    return tm.catalogue.tyre("michelin-12.5-20-xl", inflation_pressure=0.8e5)


#: (model, running gear, terrain, load, slip, options): components, extras and notes between
#: them (bekker: compaction + bulldozing; shmulevich_osetinsky: a note and ten extras;
#: flexible_on_soft: three components and notes; rigid_on_rigid: a rigid surface).
CASES = {
    "bekker": ("bekker", WHEEL, LOAM, 3e3, SLIPS, {}),
    "bekker-family": ("bekker", WHEEL, LOAM, np.array([[2e3], [4e3], [6e3]]), SLIPS[1:], {}),
    "wong_reece": ("wong_reece", WHEEL, LOAM, 3e3, SLIPS, {}),
    "shmulevich_osetinsky": ("shmulevich_osetinsky", _tyre(), LOAM, 3.53e3, SLIPS, {}),
    "flexible_on_soft": ("flexible_on_soft", _tyre(), LOAM, 3e3, SLIPS, {}),
    "rigid_on_rigid": ("rigid_on_rigid", WHEEL, RigidSurface(sliding_friction=0.7), 3e3, SLIPS, {}),
    "brixius": ("brixius", _tyre(), LOAM.replace(cone_index=4e5), 3e3, SLIPS[4:], {}),
}


def _curve(key):
    model, gear, terrain, load, slip, opts = CASES[key]
    return tm.traction_curve(model, gear, terrain, load, slip=slip, **opts)


def assert_same_arrays(a: TractionCurve, b: TractionCurve) -> None:
    """Every column identical: same values, NaN where NaN, the same infinities."""
    assert a.columns() == b.columns()
    assert a.shape == b.shape
    for c in a.columns():
        qa, qb = np.asarray(a.quantity(c)), np.asarray(b.quantity(c))
        assert qa.shape == qb.shape, c
        assert np.array_equal(qa, qb, equal_nan=True), c
    assert np.array_equal(a.trafficable, b.trafficable)
    assert list(a.resistance_components) == list(b.resistance_components)
    assert list(a.extras) == list(b.extras)


@pytest.mark.parametrize("key", list(CASES))
def test_json_round_trip_is_exact(key):
    c = _curve(key)
    text = json.dumps(c.to_dict(), allow_nan=False)
    back = TractionCurve.from_dict(json.loads(text))
    assert_same_arrays(c, back)
    assert back.model == c.model
    assert back.notes == c.notes
    assert back.zero_condition == c.zero_condition
    assert back.extra_units == c.extra_units
    assert back.parameters == json.loads(json.dumps(c.to_dict()["parameters"]))
    assert back.to_dict() == c.to_dict()


def test_round_trip_cases_cover_components_extras_notes_and_a_family():
    """The cases above are not vacuous: between them they hold what a round trip can lose."""
    curves = {k: _curve(k) for k in CASES}
    assert len(curves["flexible_on_soft"].resistance_components) == 3
    assert curves["shmulevich_osetinsky"].notes and curves["shmulevich_osetinsky"].extras
    assert curves["bekker-family"].shape == (3, len(SLIPS) - 1)
    assert np.isneginf(curves["bekker"].slip[0])  # the locked wheel: nulls with reasons
    assert curves["bekker"].to_dict()["nulls"]
    assert curves["shmulevich_osetinsky"].parameters["options"]  # options round-trip too


def test_json_round_trip_restores_nan_and_infinity_in_arrays_and_parameters():
    """A curve built by hand with NaN, +inf and -inf in a column, an extra and the parameters
    (where json_safe writes null with a dotted key) comes back with each in its place."""
    slip = np.array([-np.inf, 0.0, 0.2, 0.4])
    c = TractionCurve(
        model="hand",
        slip=slip,
        load=1e3,
        sinkage=[0.01, np.nan, 0.02, 0.03],
        contact_length=0.1,
        gross_traction=[-np.inf, 0.0, 100.0, 200.0],
        motion_resistance=[50.0, 50.0, 60.0, 70.0],
        net_traction=[-np.inf, -50.0, 40.0, 130.0],
        torque=[0.0, 10.0, 50.0, np.inf],
        rolling_radius=0.5,
        slip_index=[np.inf, 0.5, 0.4, 0.3],
        zero_condition=ZeroCondition(0.5, "rigid wheel radius"),
        resistance_components={"compaction": [40.0, 40.0, 50.0, 60.0], "other": 10.0},
        parameters={"soil": {"cone_index": math.nan, "k": [1.0, math.inf]}, "options": {"x": -0.0}},
        extras={"angle": [np.nan, 1.0, 2.0, -np.inf]},
        extra_units={"angle": "deg"},
        trafficable=[True, True, False, True],
        notes=("hand-made",),
    )
    d = c.to_dict()
    assert d["nulls"]["parameters.soil.cone_index"] and d["nulls"]["parameters.soil.k[1]"]
    back = TractionCurve.from_dict(json.loads(json.dumps(d, allow_nan=False)))
    assert_same_arrays(c, back)
    assert math.isnan(back.parameters["soil"]["cone_index"])
    assert back.parameters["soil"]["k"] == [1.0, math.inf]
    assert back.extra_units == {"angle": "deg"} and back.notes == ("hand-made",)
    assert np.isposinf(back.torque[-1]) and np.isnan(back.sinkage[1])
    assert back.to_dict() == d


def _repr_csv(c: TractionCurve) -> str:
    """The CLI's CSV layout with every float as its exact repr (no float-noise tidying)."""
    units = {q: u for q, (u, _) in QUANTITIES.items()}
    units.update({f"motion_resistance_{k}": "N" for k in c.resistance_components})
    units.update(c.extra_units)
    head = [f"{n} [{units[n]}]" for n in c.columns()] + ["trafficable"]
    cols = [np.broadcast_to(c.quantity(n), c.shape).ravel() for n in c.columns()]
    lines = [",".join(head)]
    for i, t in enumerate(np.ravel(c.trafficable)):
        lines.append(",".join([*(repr(float(v[i])) for v in cols), str(bool(t))]))
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("key", ["bekker", "bekker-family", "shmulevich_osetinsky", "brixius"])
def test_csv_round_trip_gives_identical_arrays(key):
    """A curve CSV read back: every column identical, the family's shape recovered from its
    repeated slip grid; what a CSV cannot carry (model, parameters, zero condition, notes)
    comes from the arguments or is marked unknown. The CLI's own CSV (terramech curve
    --format csv) snaps float noise of at most 2 units in the last place to the short
    decimal (issue 17 item 11), so it comes back within that."""
    c = _curve(key)
    back = TractionCurve.from_csv(_repr_csv(c), model=c.model)
    assert_same_arrays(c, back)
    cli = TractionCurve.from_csv(curve_csv(c), model=c.model)
    assert cli.shape == c.shape and cli.columns() == c.columns()
    skipped = get_model(c.model).not_predicted  # brixius: sinkage, contact length
    for q in c.columns():
        if q in skipped:  # the CLI writes an empty cell, not the placeholder 0: read as NaN
            assert np.isnan(cli.quantity(q)).all(), q
            continue
        np.testing.assert_allclose(cli.quantity(q), c.quantity(q), rtol=1e-15, atol=0, err_msg=q)
    assert back.extra_units == c.extra_units
    assert back.model == c.model and back.parameters == {} and back.notes == ()
    assert back.zero_condition.condition == CSV_ZERO_CONDITION
    assert math.isnan(back.zero_condition.reference_radius)


def test_cli_json_and_csv_outputs_read_back(tmp_path):
    """The files the CLI writes, read back, equal the curve the library computes."""
    runner = CliRunner()
    args = ["curve", "--model", "bekker", "--radius", "0.5", "--width", "0.3", "--load", "3kN"]
    args += ["--soil", "shibly2005-sandy-loam", "--slip", "-0.4:0.8:0.1"]
    for fmt in ("json", "csv"):
        res = runner.invoke(app, [*args, "--format", fmt, "-o", str(tmp_path / f"c.{fmt}")])
        assert res.exit_code == 0, res.output
    ref = tm.traction_curve(
        "bekker",
        WHEEL,
        tm.catalogue.soil("shibly2005-sandy-loam"),
        3e3,
        slip=np.round(np.arange(-0.4, 0.80001, 0.1), 12),
    )
    from_json = TractionCurve.from_dict(json.loads((tmp_path / "c.json").read_text()))
    from_csv = TractionCurve.from_csv(tmp_path / "c.csv")
    for back in (from_json, from_csv):  # the CLI tidies float noise (<= 2 ulp) in its files
        np.testing.assert_allclose(back.net_traction, ref.net_traction, rtol=1e-15, atol=0)
        np.testing.assert_allclose(back.sinkage, ref.sinkage, rtol=1e-15, atol=0)
    assert from_json.parameters == json.loads(json.dumps(ref.to_dict()["parameters"]))


def test_from_dict_refuses_what_it_cannot_restore():
    d = _curve("bekker").to_dict()
    with pytest.raises(ParameterError, match=r"unknown key 'modle'.*did you mean model"):
        TractionCurve.from_dict({**d, "modle": "x"})
    with pytest.raises(ParameterError, match="needs 'data'"):
        TractionCurve.from_dict({k: v for k, v in d.items() if k != "data"})
    bad_units = {**d, "units": {**d["units"], "sinkage": "mm"}}
    with pytest.raises(ParameterError, match="sinkage is in 'mm'"):
        TractionCurve.from_dict(bad_units)
    short = {**d, "data": {**d["data"], "torque": d["data"]["torque"][:-1]}}
    with pytest.raises(ParameterError, match=r"column torque .* shape"):
        TractionCurve.from_dict(short)
    no_col = {**d, "data": {k: v for k, v in d["data"].items() if k != "sinkage"}}
    with pytest.raises(ParameterError, match="no column sinkage"):
        TractionCurve.from_dict(no_col)
    with pytest.raises(ParameterError, match="slip convention"):
        TractionCurve.from_dict({**d, "slip_convention": "Wong's skid"})
    with pytest.raises(ParameterError, match="mapping"):
        TractionCurve.from_dict([1, 2])  # type: ignore[arg-type]


def test_from_csv_refuses_non_si_units_and_measurement_files():
    c = _curve("bekker")
    text = _repr_csv(c).replace("sinkage [m]", "sinkage [mm]")
    with pytest.raises(ParameterError, match=r"sinkage is in 'mm'.*read_measured"):
        TractionCurve.from_csv(text)
    with pytest.raises(ParameterError, match=r"not a traction-curve CSV.*read_measured"):
        TractionCurve.from_csv("slip [-],net_traction [N]\n0.1,100\n0.2,200\n")
    assert set(QUANTITIES) <= set(c.columns())
