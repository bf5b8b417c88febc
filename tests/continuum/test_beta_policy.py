"""The 2D beta policies (raw, plane-strain, calibrated against 3D) and the calibration records.

The 2D seed case under the calibrated policy against its 3D reference is in
``test_seed_case.py``; here: the policy mapping, the calibration records and their guards,
the command line's choice of policy, and (slow) the 3D reference run re-measured.
"""

import re
import warnings
from datetime import date

import numpy as np
import pytest
from _sim_threads import SIM_THREADS
from typer.testing import CliRunner

from terramech import catalogue
from terramech.cli import app
from terramech.continuum import material_model, plane_strain_beta, plane_strain_friction_angle
from terramech.continuum.materials import (
    BETA_POLICIES,
    beta_calibration,
    beta_calibrations,
)
from terramech.errors import OutOfRangeWarning, ParameterError

NORFOLK = "norfolk-sandy-loam"


def test_the_three_policies_for_the_sandy_loam():
    beta = {
        p: material_model(NORFOLK, kind="drucker-prager", beta_policy=p).friction_angle
        for p in BETA_POLICIES
    }
    assert beta["raw"] == 59.41
    assert beta["plane-strain"] == pytest.approx(48.81, abs=0.005)
    # on sticky walls against the 3D run at dx 20 mm the calibration gives back the
    # catalogue beta (docs/continuum.md, "The 2D beta policy"); it can fail in plane strain
    assert beta["calibrated"] == 59.41
    assert beta["plane-strain"] < beta["calibrated"] <= beta["raw"]
    assert np.isfinite(plane_strain_friction_angle(beta["calibrated"]))


def test_calibrated_policy_keeps_every_other_parameter():
    raw = material_model(NORFOLK, kind="drucker-prager", beta_policy="raw")
    cal = material_model(NORFOLK, kind="drucker-prager", beta_policy="calibrated")
    for name in ("youngs_modulus", "poisson_ratio", "cohesion", "dilation_angle"):
        assert getattr(cal, name) == getattr(raw, name)


def test_calibration_record_provenance():
    assert [(c.material, c.kind) for c in beta_calibrations()] == [
        (NORFOLK, "cap"),
        (NORFOLK, "drucker-prager"),
    ]
    cal = beta_calibration(NORFOLK, kind="drucker-prager")
    assert cal.beta_3d == catalogue.material(NORFOLK)["friction_angle"]
    # between the strength match and the raw value, and able to fail in plane strain
    assert float(plane_strain_beta(cal.beta_3d)) < cal.beta_2d <= cal.beta_3d
    assert cal.beta_2d < 60.0
    assert cal.matched.startswith("sinkage")
    assert (cal.grid_2d, cal.grid_3d, cal.speed, cal.walls) == (0.02, 0.02, 0.6, "sticky")
    assert date.fromisoformat(cal.date) <= date.today()
    assert cal.reference_sinkage == pytest.approx(0.0791)
    assert cal.reference_net_traction == pytest.approx(837.6)
    for text in (cal.case, cal.reference_3d, cal.result_2d, cal.check, cal.notes):
        assert len(text) > 40
    assert "cap" in cal.notes  # it points to the cap's own calibration


def test_cap_calibration_record_provenance():
    # the cap's 2D beta against a 3D cap run at dx 20 mm (docs/continuum.md, "The 2D beta
    # policy"): the catalogue beta again, with the cap's values among those it was made with
    cal = beta_calibration(NORFOLK, kind="cap")
    rec = catalogue.material(NORFOLK)
    assert cal.beta_2d == cal.beta_3d == 59.41
    assert cal.reference_sinkage == pytest.approx(0.1134)
    assert cal.reference_net_traction == pytest.approx(658.1)
    assert (cal.grid_2d, cal.grid_3d, cal.speed, cal.walls) == (0.02, 0.02, 0.6, "sticky")
    for name in ("cap_eccentricity", "transition", "hardening_strain", "hardening_pressure"):
        assert cal.calibrated_with[name] == pytest.approx(rec[name])
    assert isinstance(cal.calibrated_with["hardening_strain"], tuple)
    assert "UNVERIFIED" in cal.notes and "with_hardening_slope" in cal.notes
    assert material_model(NORFOLK, kind="cap", beta_policy="calibrated").friction_angle == 59.41


def test_every_calibration_matches_the_packaged_record():
    # a catalogue value changed after a calibration makes that calibration stale: this test
    # (and beta_calibration itself) then fails until it is redone
    for cal in beta_calibrations():
        rec = catalogue.material(cal.material)
        assert beta_calibration(rec, kind=cal.kind) == cal
        for name, value in cal.calibrated_with.items():
            assert rec[name] == pytest.approx(value, rel=1e-12, abs=1e-12)


def test_calibration_warns_off_its_grid():
    # a calibration holds for its grid; the message quotes what was measured on others
    with pytest.warns(OutOfRangeWarning, match=r"at dx 20 mm; dx 10 mm is outside.*78\.2 mm"):
        beta_calibration(NORFOLK, dx=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert beta_calibration(NORFOLK, dx=0.02).grid_2d == 0.02
        assert beta_calibration(NORFOLK).beta_2d == 59.41
        assert beta_calibration(NORFOLK, walls="sticky").walls == "sticky"


def test_calibration_warns_for_other_walls():
    # calibrated on sticky walls; on slip walls the 2D net traction depends on the bed length
    with pytest.warns(OutOfRangeWarning, match=r"walls='sticky'; walls='slip' is outside"):
        beta_calibration(NORFOLK, walls="slip")


def test_3d_refuses_the_calibrated_policy():
    pytest.importorskip("warp")
    from terramech.continuum import simulate_wheel_3d

    with pytest.raises(ParameterError, match="'calibrated' 2D beta is for 2D runs"):
        simulate_wheel_3d(NORFOLK, load=5800.0, slip=0.23, beta_policy="calibrated")  # type: ignore[arg-type]


def test_uncalibrated_clay_loam_is_a_clear_error():
    with pytest.raises(ParameterError, match="decatur-clay-loam") as err:
        material_model("decatur-clay-loam", kind="drucker-prager", beta_policy="calibrated")
    msg = str(err.value)
    assert "no 2D beta matches the 3D sinkage" in msg  # the recorded reason
    assert "plane-strain" in msg and "raw" in msg  # what to do instead
    assert "norfolk-sandy-loam (drucker-prager)" in msg  # what is calibrated


def test_cap_calibration_refuses_another_hardening_table():
    # the cap's calibration holds for the cap values it was made with; another hardening
    # slope (a sensitivity study) needs its own, while the linear cone's ignores the cap
    from terramech.continuum import with_hardening_slope

    soft = with_hardening_slope(NORFOLK, 0.05)
    with pytest.raises(
        ParameterError, match=r"\(cap\) was made with hardening_strain = \[-0\.3684"
    ):
        material_model(soft, kind="cap", beta_policy="calibrated")
    with pytest.raises(ParameterError, match=r"cap_eccentricity = 0\.4, the record has 0\.2"):
        beta_calibration({**catalogue.material(NORFOLK), "cap_eccentricity": 0.2}, kind="cap")
    assert beta_calibration(soft, kind="drucker-prager").beta_2d == 59.41
    # the clay loam has no cap calibration: a clear error naming both that exist
    with pytest.raises(ParameterError, match=r"kind='cap'.*norfolk-sandy-loam \(cap\)"):
        material_model("decatur-clay-loam", kind="cap", beta_policy="calibrated")


def test_a_cap_calibration_entry_must_name_the_cap_values():
    from terramech.continuum.materials import _calibration_from_entry

    entry = {"material": NORFOLK, "kind": "cap", "calibrated_with": {"friction_angle_deg": 59.41}}
    with pytest.raises(KeyError, match=r"lacks \[.*'calibrated_with\.cap_eccentricity'"):
        _calibration_from_entry(entry)


def test_calibrated_policy_refuses_an_edited_or_unknown_record():
    rec = catalogue.material(NORFOLK)
    edited = {**rec, "youngs_modulus": 400e3}
    with pytest.raises(ParameterError, match=r"youngs_modulus = 326000.*has 400000"):
        material_model(edited, kind="drucker-prager", beta_policy="calibrated")
    with pytest.raises(ParameterError, match=r"friction_angle = 59\.41"):
        beta_calibration({**rec, "friction_angle": 50.0})
    custom = {k: v for k, v in rec.items() if k != "id"}
    with pytest.raises(ParameterError, match="'custom'"):
        material_model(custom, kind="drucker-prager", beta_policy="calibrated")
    # the raw and plane-strain policies take any record
    assert material_model(edited, kind="drucker-prager", beta_policy="raw").friction_angle == 59.41


def test_unknown_policy_names_the_choices():
    with pytest.raises(ParameterError, match=r"'raw', 'plane-strain', 'calibrated'.*'mapped'"):
        material_model(NORFOLK, beta_policy="mapped")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="kind must be"):
        material_model(NORFOLK, kind="mohr-coulomb", beta_policy="calibrated")  # type: ignore[arg-type]


# ------------------------------------------------------------------ the command line
runner = CliRunner()


def _error(*args):
    result = runner.invoke(app, ["simulate", "--load", "5.8kN", "--slip", "0.23", *args])
    assert result.exit_code == 2, result.output
    (line,) = result.stderr.strip().splitlines()
    return line


def test_cli_default_policy_is_calibrated_and_says_what_to_do_without_one():
    line = _error("--material", "decatur-clay-loam")
    assert line.startswith("terramech: error: --beta-policy calibrated (the default): ")
    assert "--beta-policy plane-strain or --beta-policy raw" in line
    line = _error("--material", "decatur-clay-loam", "--kind", "cap", "--beta-policy", "calibrated")
    assert "(the default)" not in line and "kind='cap'" in line


def test_cli_warns_when_dx_is_not_the_calibration_grid():
    # the warning comes before any run; a bad --speed then stops the command
    result = runner.invoke(app, ["simulate", "--load", "5.8kN", "--slip", "0.23", "--dx", "10mm",
                                 "--speed", "2m"])  # fmt: skip
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert any(
        ln.startswith("terramech: warning: the 2D beta of 'norfolk-sandy-loam'") for ln in lines
    )
    assert lines[-1].startswith("terramech: error: speed must be a speed")


@pytest.mark.parametrize("policy", ["calibrated", "plane-strain"])
def test_cli_3d_takes_only_the_raw_beta(policy):
    assert re.search(
        f"--beta-policy {policy} is for 2D runs", _error("--3d", "--beta-policy", policy)
    )


# ------------------------------------------------------------------ the 3D reference (slow)
# The calibration's 3D reference is at dx 20 mm (79.1 mm, 837.6 N; 26 minutes on two
# threads), too long for CI; the slow test re-runs the same case at dx 40 mm (about 4 minutes
# on two threads), the coarsest grid the record has, against the values measured there once,
# and checks what that grid supports about the dx 20 mm reference: its grid trend.
REFERENCE_40MM = {"sinkage": 0.0994, "net_traction": 749.7}  # half wheel [m], [N]


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")  # 0.95 R, as 2D
def test_regression_3d_reference_of_the_calibration_at_dx_40_mm_and_its_grid_trend():
    # the same case as the record (0.6 m/s, bed 3.0 m x 0.5 m, roll 1.6 m, sticky walls,
    # second half of the roll) at dx 40 mm. Claimed: sinkage within 2 % and half-wheel NT
    # within 5 % of the values measured once (their standard errors are 0.4 % and 0.9 %; the
    # thread count changes the run by round-off)
    pytest.importorskip("warp")
    from terramech.continuum import simulate_wheel_3d

    cal = beta_calibration(NORFOLK)
    run = simulate_wheel_3d(
        NORFOLK, load=5800.0, slip=0.23, kind=cal.kind, speed=cal.speed, dx=0.04,
        bed=(3.0, 0.5), roll_distance=1.6, walls=cal.walls, solver="warp", threads=None,
    )  # fmt: skip
    t = run.history["time"]
    sel = (t > run.window[0]) & (t <= run.window[1])
    sinkage = float(np.mean(run.history["sinkage"][sel]))
    nt = float(np.mean(run.history["net_traction"][sel]))
    assert sinkage == pytest.approx(REFERENCE_40MM["sinkage"], rel=0.02)
    assert nt == pytest.approx(REFERENCE_40MM["net_traction"], rel=0.05)
    # the record's dx 20 mm reference continues this run's grid trend (-20 % sinkage, +12 %
    # NT measured from dx 40 to 20 mm); the dx 20 mm run itself is not re-run here
    assert cal.reference_sinkage < 0.9 * sinkage
    assert cal.reference_net_traction > 1.05 * nt


# ------------------------------------------------------------------ the clay loam (uncalibrated)
# Decatur clay loam on the calibration case with its loading damped and held (it bounces at
# 0.6 m/s otherwise, tests/continuum/test_wheel.py). No 2D beta matches the 3D sinkage; the
# uncalibrated record quotes the 3D runs and the raw beta's 2D result, checked here.
CLAY = "decatur-clay-loam"
CLAY_CASE = {
    "load": 5800.0, "slip": 0.23, "kind": "drucker-prager", "speed": 0.6, "bed": (3.0, 0.5),
    "roll_distance": 1.6, "walls": "sticky", "solver": "warp", "threads": SIM_THREADS,
    "load_damping": 10.0, "hold_time": 0.5,
}  # fmt: skip
CLAY_3D = {0.02: (0.0720, 966.0), 0.04: (0.0856, 926.5)}  # half wheel: sinkage [m], NT [N]


def _clay_reason():
    with pytest.raises(ParameterError) as err:
        material_model(CLAY, kind="drucker-prager", beta_policy="calibrated")
    return str(err.value)


def _steady_half(run):
    t = run.history["time"]
    sel = (t > run.window[0]) & (t <= run.window[1])
    h = run.history
    return float(np.mean(h["sinkage"][sel])), float(np.mean(h["net_traction"][sel]))


@pytest.mark.slow  # 10-40 s: in the slow step of .ci/run, keeping the default suite short
@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
def test_clay_loam_raw_beta_gives_the_3d_net_traction_but_sinks_deeper():
    # measured at dx 40 mm (two threads): sinkage 90.9 mm, half-wheel NT 964 N, against the
    # 3D run at dx 20 mm (72.0 mm, 966.0 N). Claimed: NT within the calibration's 15 %, and
    # the sinkage more than 15 % deeper than 3D on both 3D grids (the disagreement that
    # leaves the soil uncalibrated: the linear cone's sinkage here is mostly elastic)
    pytest.importorskip("warp")
    from terramech.continuum import simulate_wheel

    reason = _clay_reason()
    assert "72.0 +- 0.1 mm, half-wheel NT 966.0 +- 2.0 N" in reason
    assert "85.6 mm and 926.5 N at dx 40 mm" in reason and "964, 977, 998 N" in reason
    sinkage, nt = _steady_half(simulate_wheel(CLAY, dx=0.04, beta_policy="raw", **CLAY_CASE))
    nt /= 2.0  # half wheel
    assert nt == pytest.approx(CLAY_3D[0.02][1], rel=0.15)
    assert sinkage > 1.15 * CLAY_3D[0.02][0] and sinkage > 1.03 * CLAY_3D[0.04][0]
    # the plane-strain map sinks deeper still and carries less
    s_ps, nt_ps = _steady_half(
        simulate_wheel(CLAY, dx=0.04, beta_policy="plane-strain", **CLAY_CASE)
    )
    assert s_ps > sinkage and nt_ps / 2.0 < nt


# The clay loam with the cap (the same case, kind="cap"): no 2D beta matches the 3D cap's
# sinkage either; the uncalibrated record (kind "cap") quotes the runs checked here.
CLAY_CAP_CASE = {**CLAY_CASE, "kind": "cap"}
CLAY_CAP_3D = {0.02: (0.1168, 721.2), 0.04: (0.1382, 656.6)}  # half wheel: sinkage [m], NT [N]


def _clay_cap_reason():
    with pytest.raises(ParameterError) as err:
        material_model(CLAY, kind="cap", beta_policy="calibrated")
    return str(err.value)


def test_uncalibrated_clay_loam_cap_is_a_clear_error():
    msg = _clay_cap_reason()
    assert "no 2D beta matches the 3D cap's sinkage" in msg and "kind='cap'" in msg
    assert "plane-strain" in msg and "raw" in msg
    assert "norfolk-sandy-loam (cap)" in msg


@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.parametrize(
    "dx",
    [
        0.04,  # measured 138.5 mm (+18.6 %), 720.3 N (-0.1 %), about 6 s
        # dx 10 mm (128.5 mm, +10.0 %; 729.7 N, +1.2 %; the reason's figures) is a record:
        # that run took 4 minutes of the slow step
        pytest.param(0.02, marks=pytest.mark.slow),  # 131.9 mm (+12.9 %), 725.9 N (+0.6 %)
    ],
)
def test_clay_loam_cap_raw_beta_gives_the_3d_net_traction_but_sinks_deeper(dx):
    # against the 3D cap at dx 20 mm (116.8 mm, 721.2 N). Claimed: NT within the calibration's
    # 15 %, and the sinkage more than 5 % deeper on every 2D grid (the miss that leaves the
    # cap uncalibrated for this soil)
    pytest.importorskip("warp")
    from terramech.continuum import simulate_wheel

    reason = _clay_cap_reason()
    assert "116.8 +- 0.2 mm, half-wheel NT 721.2 +- 4.5 N" in reason
    assert "138.2 mm and 656.6 N at dx 40 mm" in reason
    assert "138.5, 131.9, 128.5 mm" in reason and "720.3, 725.9, 729.7 N" in reason
    sinkage, nt = _steady_half(simulate_wheel(CLAY, dx=dx, beta_policy="raw", **CLAY_CAP_CASE))
    nt /= 2.0  # half wheel
    assert nt == pytest.approx(CLAY_CAP_3D[0.02][1], rel=0.15)
    assert sinkage > 1.05 * CLAY_CAP_3D[0.02][0]


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.parametrize("kind", ["drucker-prager", "cap"])
def test_clay_loam_3d_run_reproduces_at_dx_40_mm(kind):
    # the records' 3D runs at dx 40 mm (86,250 particles, 1-1.5 minutes on two threads):
    # claimed 2 % on sinkage and 5 % on NT, as for the sandy loam's references
    pytest.importorskip("warp")
    from terramech.continuum import simulate_wheel_3d

    if kind == "cap":
        reason, case, (sinkage_3d, nt_3d) = _clay_cap_reason(), CLAY_CAP_CASE, CLAY_CAP_3D[0.04]
    else:
        reason, case, (sinkage_3d, nt_3d) = _clay_reason(), CLAY_CASE, CLAY_3D[0.04]
    assert f"{1e3 * sinkage_3d:.1f} mm and {nt_3d:.1f} N at dx 40 mm" in reason
    sinkage, nt = _steady_half(simulate_wheel_3d(CLAY, dx=0.04, **case))
    assert sinkage == pytest.approx(sinkage_3d, rel=0.02)
    assert nt == pytest.approx(nt_3d, rel=0.05)
