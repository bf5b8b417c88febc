"""The cap's hardening slope: the catalogue's tables, ``with_hardening_slope``, and what the
slope does to the rolling wheel (docs/continuum.md, "The cap's hardening slope").

The catalogue's hardening tables are log-linear lines of an assumed slope lambda* (UNVERIFIED:
the NSDL-AU curves the seed used were not found). Published pedo-transfer functions for other
sandy and clay loams put lambda* between about 0.02 and 0.14, so the wheel test spans that
range: the softer the compaction, the deeper the wheel sinks and the more its motion resistance
takes from the net traction.
"""

import functools
import itertools
import warnings

import numpy as np
import pytest
from _sim_threads import SIM_THREADS

from terramech import catalogue
from terramech.continuum import beta_calibration, simulate_wheel, with_hardening_slope
from terramech.errors import ParameterError

NORFOLK = "norfolk-sandy-loam"


@pytest.mark.parametrize(("mid", "slope"), [(NORFOLK, 0.08), ("decatur-clay-loam", 0.10)])
def test_the_catalogue_tables_are_log_linear_lines(mid, slope):
    rec = catalogue.material(mid)
    line = with_hardening_slope(mid, slope)
    assert line["hardening_pressure"] == rec["hardening_pressure"]
    # the data file prints the strains to 4 decimals
    np.testing.assert_allclose(line["hardening_strain"], rec["hardening_strain"], atol=6e-5)
    assert any("UNVERIFIED" in a for a in rec["assumptions"])


def test_with_hardening_slope_changes_only_the_strains():
    rec = catalogue.material(NORFOLK)
    soft = with_hardening_slope(rec, 0.125)
    p, e = np.array(soft["hardening_pressure"]), np.array(soft["hardening_strain"])
    np.testing.assert_allclose(e, 0.125 * np.log(p / 1e4), rtol=1e-12, atol=1e-15)
    assert e[list(p).index(1e4)] == 0.0  # the initial cap stays at p_b0 = 10 kPa
    assert {k: v for k, v in soft.items() if k != "hardening_strain"} == {
        k: v for k, v in rec.items() if k != "hardening_strain"
    }
    assert catalogue.material(NORFOLK) == rec  # the catalogue's record is untouched


@pytest.mark.parametrize("slope", [0.0, -0.05, float("nan"), float("inf")])
def test_with_hardening_slope_refuses_a_bad_slope(slope):
    with pytest.raises(ParameterError, match=r"slope must be a finite number > 0.*got"):
        with_hardening_slope(NORFOLK, slope)


def test_with_hardening_slope_needs_the_initial_cap():
    rec = dict(catalogue.material(NORFOLK))
    rec["hardening_strain"] = tuple(v + 0.01 for v in rec["hardening_strain"])
    with pytest.raises(ParameterError, match=r"no point at eps_v\^p = 0"):
        with_hardening_slope(rec, 0.05)


def _steady(run):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the drift verdict is not what is tested here
        return run.steady_state("second-half")


def _seed_case(slope):
    # the seed's case (CAP_CASE below: 5.8 kN, s 0.23, 0.6 m/s, the calibration's 3.0 m bed
    # and 1.6 m roll, sticky walls) in 2D, cap under the plane-strain policy, dx 40 mm: 7 s
    run = simulate_wheel(with_hardening_slope(NORFOLK, slope), kind="cap",
                         beta_policy="plane-strain", dx=0.04, **CAP_CASE)  # fmt: skip
    return _steady(run)


@pytest.fixture(scope="module")
def by_slope():  # the calibration's bed: the axle ends 0.95 R from the far wall
    return {s: _seed_case(s) for s in (0.025, 0.08, 0.125)}


@pytest.mark.slow  # 10-40 s: in the slow step of .ci/run, keeping the default suite short
@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")  # 0.95 R
def test_a_softer_cap_sinks_the_wheel_deeper_and_costs_net_traction(by_slope):
    # measured 2026-12-20 (whole wheel): sinkage 112.5, 129.5, 146.0 mm, NT 1283 +- 23,
    # 1196 +- 27, 1076 +- 22 N at lambda* 0.025, 0.08, 0.125; in 3D at dx 40 mm
    # 112.3 -> 153.2 mm and half-wheel NT 716 -> 519 N over the same range
    z = [by_slope[s]["sinkage"] for s in (0.025, 0.08, 0.125)]
    nt = [by_slope[s]["net_traction"] for s in (0.025, 0.08, 0.125)]
    for (a, ea), (b, eb) in itertools.pairwise(z):
        assert b - a > 0.005 and b - a > 3 * np.hypot(ea, eb)  # > 5 mm and 3 SEM
    (lo, e_lo), (hi, e_hi) = nt[0], nt[-1]
    assert lo - hi > 3 * np.hypot(e_lo, e_hi) and lo - hi > 0.02 * 5800.0
    for st in by_slope.values():  # each run carries the load
        assert st["vertical_force"][0] == pytest.approx(5800.0, rel=0.01)


# ------------------------------------------------------------------ the cap's 2D calibration
# beta_policy="calibrated" with kind="cap": the catalogue beta again (its record in the
# catalogue, beta_calibration(..., kind="cap")), matched on the sinkage of a 3D cap run at
# dx 20 mm. Claims as for the linear cone (tests/continuum/test_seed_case.py): sinkage within
# 5 % of the 3D reference on every 2D grid, half-wheel NT (the unfitted check) within 15 %
# (the 3D cap moved by +14 % in NT from dx 40 to 20 mm), at the calibration's 0.6 m/s, bed and
# walls.
CAP_CASE = {"load": 5800.0, "slip": 0.23, "speed": 0.6, "bed": (3.0, 0.5), "roll_distance": 1.6,
            "walls": "sticky", "solver": "auto", "threads": SIM_THREADS}  # fmt: skip


@functools.cache  # each (grid, change) runs once per session: several tests compare them
def _cap_steady(dx, **change):
    run = simulate_wheel(NORFOLK, kind="cap", beta_policy="calibrated", dx=dx,
                         **{**CAP_CASE, **change})  # fmt: skip
    return _steady(run)


def _cap_calibrated(dx, **change):
    st = _cap_steady(dx, **change)
    return st["sinkage"][0], st["net_traction"][0] / 2.0


@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")  # dx 40 mm: off-grid
@pytest.mark.parametrize(
    "dx",
    [
        0.04,  # measured: 118.1 +- 0.9 mm (+4.1 %), 715.3 +- 19 N (+8.7 %), about 3 s
        pytest.param(0.02, marks=pytest.mark.slow),  # 112.5 mm (-0.8 %), 725.5 N (+10.2 %)
        pytest.param(0.01, marks=pytest.mark.slow),  # 109.5 mm (-3.4 %), 727.2 N (+10.5 %)
    ],
)
def test_cap_calibrated_2d_against_the_3d_cap(dx):
    cal = beta_calibration(NORFOLK, kind="cap")
    assert (cal.speed, cal.walls, cal.grid_2d) == (CAP_CASE["speed"], CAP_CASE["walls"], 0.02)
    sinkage, nt = _cap_calibrated(dx)
    assert sinkage == pytest.approx(cal.reference_sinkage, rel=0.05)
    assert nt == pytest.approx(cal.reference_net_traction, rel=0.15)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
def test_regression_cap_3d_reference_at_dx_40_mm_and_its_grid_trend():
    # The 2D cap calibration's 3D reference is at dx 20 mm (113.4 mm, 658.1 N; 19 minutes on
    # two threads, over the slow step's budget): re-run here at the coarsest grid the record
    # has, dx 40 mm (about 90 s on two threads), against the value measured once there
    # (136.2 mm, 579.5 N with the exact hardening line; the catalogue's 4-decimal table gave
    # 136.25 mm and 579.3 N): 2 % on sinkage and 5 % on NT, as for the cone's reference
    pytest.importorskip("warp")
    from terramech.continuum import simulate_wheel_3d

    cal = beta_calibration(NORFOLK, kind="cap")
    run = simulate_wheel_3d(NORFOLK, kind="cap", dx=0.04,
                            **{**CAP_CASE, "solver": "warp"})  # fmt: skip
    st = _steady(run)
    sinkage, nt = st["sinkage"][0], st["net_traction"][0]
    assert sinkage == pytest.approx(0.1362, rel=0.02)
    assert nt == pytest.approx(579.5, rel=0.05)
    # what this grid supports about the dx 20 mm reference the 2D calibration is compared
    # against: the record's dx 20 mm values continue the run's grid trend (refining sinks
    # less and pulls more: -17 % and +14 % measured), not a re-run of them
    assert cal.reference_sinkage < 0.9 * sinkage
    assert cal.reference_net_traction > 1.05 * nt


# At Table 2's other slip, 11.1 %, the record's other_slips quotes a 3D cap run at dx 20 mm.
# The 2D slip effect is weaker than the 3D one (NT +2-4 % from 11.1 to 23 % against +6.8 %),
# so the 2D overestimate of NT grows at the lower slip: claimed 20 % there (the 10 % offset at
# 23 % plus that 4-5 %), measured +12.1, +14.5, +15.8 % on dx 40, 20, 10 mm. Tested on dx 40
# and 20 mm; the dx 10 mm figures (109.2 mm, 713.6 N) are a record: that run took 4.5 minutes
# of the slow step, and the two coarser grids already show the trend.
REFERENCE_3D_CAP_OTHER_SLIP = (0.1123, 616.1, "112.3 +- 0.1 mm, NT 616.1 +- 2.7 N")


@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")
@pytest.mark.parametrize(
    "dx",
    [
        0.04,  # measured: 117.8 mm (+4.9 %), 690.5 N (+12.1 %); 23 %: 715.3 N
        pytest.param(0.02, marks=pytest.mark.slow),  # 112.2 mm (-0.1 %), 705.6 N (+14.5 %)
    ],
)
def test_cap_calibrated_2d_at_the_other_slip(dx):
    sinkage_3d, nt_3d, _ = REFERENCE_3D_CAP_OTHER_SLIP  # 3D: measured once, not re-run
    sinkage, nt = _cap_calibrated(dx, slip=0.111)
    assert sinkage == pytest.approx(sinkage_3d, rel=0.05)
    assert nt == pytest.approx(nt_3d, rel=0.20)
    assert nt < _cap_calibrated(dx)[1]  # the seed's trend: more slip, more net traction


# At Table 2's lightest load, 2.9 kN, the record's other_loads quotes a 3D cap run at dx 20 mm
# (63.7 mm, half-wheel NT 394.0 N). The 2D cap's NT follows it within 2 %, but it sinks 5.5-15 %
# deeper (73.1, 69.0, 67.2 mm on dx 40, 20, 10 mm): the one-load calibration does not carry
# the cap's sinkage to half the load (the cone's did, within 1.5 % on dx 20 mm).
REFERENCE_3D_CAP_LIGHT = (0.0637, 394.0, "63.7 +- 0.0 mm, NT 394.0 +- 0.4 N")
LIGHT_GRIDS = [0.04, pytest.param(0.02, marks=pytest.mark.slow)]


@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")
@pytest.mark.parametrize("dx", LIGHT_GRIDS)  # measured: 386.7 N (-1.9 %), 392.1 N (-0.5 %)
def test_cap_calibrated_2d_net_traction_at_a_light_load(dx):
    _, nt_3d, _ = REFERENCE_3D_CAP_LIGHT  # 3D: measured once, not re-run
    nt = _cap_calibrated(dx, load=2900.0)[1]
    assert nt == pytest.approx(nt_3d, rel=0.15)
    assert nt < _cap_calibrated(dx)[1]  # the seed's trend: more load, more net traction


@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")
@pytest.mark.xfail(
    strict=True,
    reason="2.9 kN: the 2D cap sinks 73.1 / 69.0 mm on dx 40 / 20 mm against the 3D cap's "
    "63.7 mm (+14.8 / +8.3 %, claimed 5 %); the calibration at 5.8 kN does not carry the cap's "
    "sinkage to half the load",
)
@pytest.mark.parametrize("dx", LIGHT_GRIDS)
def test_cap_calibrated_2d_sinkage_at_a_light_load(dx):
    assert _cap_calibrated(dx, load=2900.0)[0] == pytest.approx(REFERENCE_3D_CAP_LIGHT[0], rel=0.05)


# At Table 2's heaviest load, 11.6 kN, the record's other_loads quotes a 3D cap run at dx 20 mm
# (179.4 mm, half-wheel NT 1140.8 N). The 2D cap sinks less and carries more the finer its
# grid: measured sinkage 172.9, 165.9, 162.0 mm (-3.6, -7.5, -9.7 %) and NT 1292.7, 1346.2,
# 1373.8 N (+13.3, +18.0, +20.4 %) on dx 40, 20, 10 mm. So the calibration's claims (5 % on
# sinkage, 15 % on NT) hold on dx 40 mm only, where the grid's own error offsets the 2D one.
REFERENCE_3D_CAP_HEAVY = (0.1794, 1140.8, "179.4 +- 0.4 mm, half-wheel NT 1140.8 +- 25.3 N")
HEAVY_MISS = ("11.6 kN: the 2D cap sinks 165.9 / 162.0 mm (-7.5 / -9.7 %, claimed 5 %) and "
              "carries half-wheel NT 1346 / 1374 N (+18.0 / +20.4 %, claimed 15 %) on dx 20 / "
              "10 mm against the 3D cap's 179.4 mm and 1140.8 N: the one-load calibration does "
              "not carry to twice the load on the finer grids")  # fmt: skip
HEAVY_GRIDS = [
    0.04,  # about 6 s
    pytest.param(0.02, marks=[pytest.mark.slow, pytest.mark.xfail(strict=True, reason=HEAVY_MISS)]),
    pytest.param(0.01, marks=[pytest.mark.slow, pytest.mark.xfail(strict=True, reason=HEAVY_MISS)]),
]


@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")
@pytest.mark.parametrize("dx", HEAVY_GRIDS)
def test_cap_calibrated_2d_at_the_heaviest_load(dx):
    sinkage_3d, nt_3d, _ = REFERENCE_3D_CAP_HEAVY  # 3D: measured once, not re-run
    sinkage, nt = _cap_calibrated(dx, load=11600.0)
    assert nt > _cap_calibrated(dx)[1]  # the seed's trend: more load, more net traction
    assert sinkage == pytest.approx(sinkage_3d, rel=0.05)
    assert nt == pytest.approx(nt_3d, rel=0.15)


# At 11.6 kN on dx 10 mm, before the volume-ratio limit (constitutive, "Separation"), the
# undamped run lost particles from the grid at t = 1.24 s: behind the wheel's initial rut the
# free surface dilated without bound (J 22 at 1.20 s, 1e33 at 1.238 s) and its elastic domain
# in Kirchhoff stress grew with J until the particles flew off. With the limit it runs, and
# agrees with the run whose loading is damped and held (load_damping 10 s^-1, hold_time
# 0.5 s), which had run before it: 161.9 mm and half-wheel NT 1390 N on dx 10 mm (measured
# 2026-12-20, and again on 2026-12-24 at commit 723e620: 161.9 mm, 1390.2 +- 28.8 N, 3.5
# minutes on two threads). Not re-run here, to keep the slow step short; the damped loading
# itself is tested against the undamped one on dx 20 mm below.
HEAVY_DAMPED_DX10 = (0.1619, 1390.0)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")
def test_regression_cap_at_the_heaviest_load_on_the_finest_grid_runs_undamped():
    # the run of test_cap_calibrated_2d_at_the_heaviest_load[0.01] (about 5 minutes on one
    # thread); measured 162.0 +- 1.8 mm, 1373.8 +- 77 N, vertical force 11601 N. The load
    # balance is physics; the agreement is with our own damped run's recorded figures, so a
    # regression pin (the damped/undamped agreement itself is run on dx 20 mm below)
    st = _cap_steady(0.01, load=11600.0)
    assert st["vertical_force"][0] == pytest.approx(11600.0, rel=0.01)
    assert st["sinkage"][0] == pytest.approx(HEAVY_DAMPED_DX10[0], rel=0.03)
    assert st["net_traction"][0] / 2.0 == pytest.approx(HEAVY_DAMPED_DX10[1], rel=0.10)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")
def test_cap_at_the_heaviest_load_runs_with_the_loading_damped():
    # damped and held loading (load_damping 10 s^-1, hold_time 0.5 s) reaches the steady state
    # of the undamped run (test_cap_calibrated_2d_at_the_heaviest_load[0.02]'s): measured on
    # dx 20 mm 166.1 mm and half-wheel NT 1376.8 N against 165.9 mm and 1346.2 N (+0.1 %,
    # +2.3 %; SEM of NT 28 and 79 N); about 25 s each on two threads
    damped = _cap_steady(0.02, load=11600.0, load_damping=10.0, hold_time=0.5)
    undamped = _cap_steady(0.02, load=11600.0)
    assert damped["vertical_force"][0] == pytest.approx(11600.0, rel=0.01)
    assert damped["sinkage"][0] == pytest.approx(undamped["sinkage"][0], rel=0.03)
    assert damped["net_traction"][0] == pytest.approx(undamped["net_traction"][0], rel=0.10)
