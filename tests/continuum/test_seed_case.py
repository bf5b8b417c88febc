"""The seed's case in 2D: 5.8 kN at 23 % slip in Norfolk sandy loam, force balance, grids, rate.

Block's wheel (R 0.686 m, b 0.3048 m) under 5.8 kN (whole wheel) at the seed's 23 % slip, taken
as the ASAE S296 travel reduction s = 0.23 (the seed says Block used a different slip
definition from its Eq. 1 and that it set its speeds to match Block's; Table 2's 23.0 % is
Block's number, so it is read as S296 here). Norfolk sandy loam, 2D plane strain, Warp solver,
linear Drucker-Prager: the seed used the cap model, which runs on Warp now but whose hardening
tables are placeholders (``KIND`` switches these tests to it). Pure Coulomb rim friction (mu
0.4), the catalogue's K0 = 0.34, 0.15 m/s unless a test says otherwise: the grid-convergence
series of the plane-strain and raw policies (dx 40, 20, 10 mm) runs at the 0.6 m/s rate option
(``GRID_SPEED``: 4x fewer rolling steps; the seed-condition tests at 0.15 m/s stop at dx
20 mm, a dx 10 mm run at 0.15 m/s being 9.5 CPU-minutes on two threads). Three 2D beta
policies
(docs/continuum.md, "The 2D beta policy"): ``"plane-strain"`` (beta 48.81 deg, most tests
below, which keep their meaning), ``"raw"`` (59.41 deg, for contrast) and ``"calibrated"``
(the 2D beta whose sinkage matches the 3D half-domain run of this case at dx 20 mm: for this
soil the catalogue's 59.41 deg; its tests are at the end, at the calibration's 0.6 m/s and
sticky walls).

Bed 3.0 m x 0.5 m (the seed's depth and 0.2 m void), roll 1.6 m, steady means over the second
half of the roll; that window ends 0.7 m short of the far wall. The seed averaged over the
last 1.3 m of a 4 m bin. On the old 1.8 m default bed the window ended 0.3 m from the wall and
the net traction was about 40 % higher at dx 40 mm (the bulldozed soil reaches the wall);
``docs/continuum.md`` ("Validation") has the figures. The plane-strain and raw tests run on
frictionless (slip) walls, as they were measured; the calibrated ones on sticky walls.

Default suite: one dx 40 mm run under the plane-strain policy (about 20 s of CPU, one
thread) and one under the calibrated policy at 0.6 m/s (about 6 s). The rest is ``slow``;
tests/_xdist_groups.py runs the plane-strain, raw and calibrated families on separate workers
(CPU time of one run on two threads, measured 2026-12-24: dx 40 / 20 / 10 mm at 0.6 m/s about
7 / 30 / 170-200 s).
"""

from functools import cache

import numpy as np
import pytest
from _sim_threads import SIM_THREADS

from terramech.continuum.materials import beta_calibration
from terramech.continuum.wheel import batch_mean, simulate_wheel

pytest.importorskip("warp")

KIND = "drucker-prager"  # "cap" once WarpMPM runs the cap model (the seed's model)
LOAD, WIDTH, RADIUS = 5800.0, 0.3048, 0.686
SEED_HALF_NT = 850.0  # seed 001, Section 5 (Fig. 6): 0.85 kN for one half of the wheel
SEED = {
    "load": LOAD,
    "slip": 0.23,
    "kind": KIND,
    "radius": RADIUS,
    "width": WIDTH,
    "bed": (3.0, 0.5),
    "roll_distance": 1.6,
    "solver": "warp",
    # two host threads in one process, one per xdist worker (tests/continuum/_sim_threads.py;
    # the figures below were measured on two): results differ by round-off only (the slab
    # reduction order), far inside every tolerance claimed here
    "threads": SIM_THREADS,
}
# The walls: the plane-strain and raw figures below were measured on frictionless ("slip")
# walls, simulate_wheel's default until 2026-12-12; they keep that setting and their meaning.
# The seed fixed its walls ("sticky", now the default); with them the 2D result no longer
# depends on the bed's length, and the calibrated policy was calibrated on them (its tests at
# the end pass walls="sticky").
WALLS = "slip"
# The tolerance we claim on the half-wheel net traction: 30 %. A 2D plane-strain wheel has no
# side flow and the beta map carries the triaxial-compression strength into plane strain, a
# state the 3D wheel's soil is in only near its mid-plane; the seed's cap parameters are
# unknown (ours are placeholders) and the 2D runs here have no cap at all; the feasibility
# note expects about +-30 % from this soil model once the cap works. The statistical error
# (7 % at dx 40 mm) is inside it; the grid error of NT is not (see the convergence tests).
TOLERANCE = 0.30
# The speed of the grid-convergence series (dx 40, 20, 10 mm) of the plane-strain and raw
# policies: the rate option, 4x fewer steps than the seed's 0.15 m/s (see "the rate option"
# below for what it changes). At 0.6 m/s the speed ramp is 0.06 m longer, so the window ends
# 0.65 m (0.95 R) from the far wall and simulate_wheel warns (FarWallWarning, clearance 1 R;
# the rise next to the wall was measured to start 0.5 m from it).
GRID_SPEED = 0.6
AT_GRID_SPEED = pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")


def _run(dx, speed=0.15, beta_policy="plane-strain", walls=WALLS):
    # one cache key per run however it is called (``_run(0.04)`` and ``_run(0.04, 0.15,
    # "plane-strain")`` are one run, not two)
    return _run_cached(dx, speed, beta_policy, walls)


@cache
def _run_cached(dx, speed, beta_policy, walls):
    return simulate_wheel(
        "norfolk-sandy-loam", dx=dx, speed=speed, beta_policy=beta_policy, walls=walls, **SEED
    )


def _steady(run):
    """Mean and standard error (batch means) over the second half of the roll."""
    t = run.history["time"]
    sel = (t > run.window[0]) & (t <= run.window[1])
    return {k: batch_mean(v[sel]) for k, v in run.history.items()}


def _check_force_balance(run):
    st = _steady(run)
    fy, sem = st["vertical_force"]
    # issue 7: the steady vertical contact force equals the load within 1 %
    assert fy == pytest.approx(LOAD, rel=0.01)
    assert sem < 0.01 * LOAD
    # the floor carries the soil's weight plus the load (an independent impulse sum)
    weight = run.sim.total_mass() * WIDTH * 9.81
    assert st["floor_force"][0] == pytest.approx(weight + LOAD, rel=0.01)
    assert st["floor_force"][0] - weight == pytest.approx(LOAD, rel=0.01)


@pytest.mark.slow  # 10-40 s: in the slow step of .ci/run, keeping the default suite short
def test_vertical_force_balance_at_the_seed_scale():
    # measured at dx 40 mm: F_y 5798.9 +- 3.1 N (-0.02 %); floor - weight 5799.0 N (-0.02 %)
    _check_force_balance(_run(0.04))


@AT_GRID_SPEED
@pytest.mark.slow
@pytest.mark.parametrize(
    ("dx", "speed"), [(0.02, 0.15), (0.04, GRID_SPEED), (0.02, GRID_SPEED), (0.01, GRID_SPEED)]
)
def test_vertical_force_balance_finer_grids(dx, speed):
    # measured: dx 20 mm at 0.15 m/s F_y 5800.2 +- 2.2 N; at 0.6 m/s (two threads) F_y
    # 5787.1 +- 29.4, 5807.3 +- 20.9, 5799.9 +- 28.2 N and floor - weight 5786.1, 5805.5,
    # 5800.9 N at dx 40, 20, 10 mm (within 0.24 %)
    _check_force_balance(_run(dx, speed))


def _half_nt(run):
    nt, sem = _steady(run)["net_traction"]
    return nt / 2.0, sem / 2.0


SEED_XFAIL = (
    "2D plane-strain linear DP: half-wheel NT 184 +- 12 N at dx 40 mm, 25 +- 24 N at 20 mm "
    "(0.15 m/s; not steady at 20 mm) against the seed's 850 N; docs/continuum.md, Validation"
)


@pytest.mark.slow  # 7-11 s: in the slow step of .ci/run, keeping the default suite short
@pytest.mark.xfail(strict=True, reason=SEED_XFAIL)
def test_seed_case_2d_plane_strain_net_traction():
    nt, _ = _half_nt(_run(0.04))
    assert nt == pytest.approx(SEED_HALF_NT, rel=TOLERANCE)


@AT_GRID_SPEED
@pytest.mark.slow
@pytest.mark.parametrize(
    ("dx", "speed"),
    [
        pytest.param(0.02, 0.15, marks=pytest.mark.xfail(strict=True, reason=SEED_XFAIL)),
        # the finest grid only at the rate option (a dx 10 mm run at 0.15 m/s is 9.5
        # CPU-minutes); the plane-strain NT is rate-dependent (-34 % at dx 40 mm), so this
        # says only that refining does not bring it near the seed's value
        pytest.param(
            0.01,
            GRID_SPEED,
            marks=pytest.mark.xfail(
                strict=True,
                reason="2D plane-strain linear DP at dx 10 mm, 0.6 m/s: half-wheel NT "
                "-47.5 +- 7.4 N (not steady) against the seed's 850 N",
            ),
        ),
    ],
)
def test_seed_case_2d_plane_strain_net_traction_finer_grids(dx, speed):
    nt, _ = _half_nt(_run(dx, speed))
    assert nt == pytest.approx(SEED_HALF_NT, rel=TOLERANCE)


def test_seed_case_signs_and_split():
    st = _steady(_run(0.04))
    # the driven wheel: positive torque and net traction, friction drives it, the pressure
    # in front resists it and behind drives it (the seed's Fig. 6-7 picture)
    assert st["torque"][0] > 0 and st["net_traction"][0] > 0
    assert st["tangential_forward"][0] > abs(st["tangential_backward"][0])
    assert st["normal_backward"][0] < 0 < st["normal_forward"][0]
    # gross traction T/R exceeds net traction by the motion resistance
    assert st["torque"][0] / RADIUS > st["net_traction"][0]


# ------------------------------------------------------------------ grid convergence (slow)
# At GRID_SPEED (0.6 m/s), not the seed's 0.15 m/s: a dx 10 mm run at 0.15 m/s takes 569
# CPU-s on two threads (the plane-strain one, measured 2026-12-24), at 0.6 m/s 166-199 CPU-s. So
# what converges here is the 0.6 m/s problem. Until 2026-12-24 the series ran at 0.15 m/s
# (docs/continuum.md, "Validation", has those figures as a past measurement).
GRIDS = (0.04, 0.02, 0.01)


def _grid_values(name, beta_policy="plane-strain"):
    return np.array([_steady(_run(dx, GRID_SPEED, beta_policy))[name][0] for dx in GRIDS])


def _richardson(f):
    """Observed order and the finest grid's error estimate |f3 - f_inf| (halved spacings)."""
    d1, d2 = f[1] - f[0], f[2] - f[1]
    p = np.log2(abs(d1 / d2))
    return p, abs(d2) / (2.0**p - 1.0)


@AT_GRID_SPEED
@pytest.mark.slow
def test_grid_convergence_sinkage():
    # criterion: the change from dx 20 to 10 mm under 2 % (the raw policy's, below) and
    # smaller than the change from dx 40 to 20 mm (the changes shrink as dx halves).
    # Measured at 0.6 m/s (two threads): 182.9 +- 2.1, 193.4 +- 0.3, 193.1 +- 0.3 mm at dx
    # 40, 20, 10 mm (+5.7 %, then -0.15 %). Richardson's criterion (one sign of the two
    # changes, order above 1), which the 0.15 m/s series met (183.0, 196.2, 200.4 mm: order
    # 1.65), does not apply: the second change is inside the standard errors and its sign is
    # noise (this series fails the one-sign condition)
    z = _grid_values("sinkage")
    assert abs(z[2] - z[1]) < 0.02 * z[2]
    assert abs(z[2] - z[1]) < abs(z[1] - z[0])


@AT_GRID_SPEED
@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="NT and torque are not grid-converged under the plane-strain policy without a "
    "cap: at 0.6 m/s NT 241.5 +- 27.5, 83.5 +- 25.0, -95.0 +- 14.8 N and torque 1234.0, "
    "1206.5, 1103.1 N m at dx 40, 20, 10 mm, the changes growing as dx halves (sinkage "
    "182.9, 193.4, 193.1 mm converges); NT drifts through the window",
)
def test_grid_convergence_net_traction_and_torque():
    # Richardson's criterion: the changes have one sign, the observed order exceeds 1 and the
    # finest grid's error estimate is under 2 % (NT's against the load)
    nt, torque = _grid_values("net_traction"), _grid_values("torque")
    for f, scale in ((nt, LOAD), (torque, abs(torque[2]))):
        assert np.sign(f[1] - f[0]) == np.sign(f[2] - f[1])
        p, err = _richardson(f)
        assert p > 1.0
        assert err < 0.02 * scale


@AT_GRID_SPEED
@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "measured"),
    [
        pytest.param(
            "net_traction",
            "1687.3, 1693.7, 1601.7 N: -1.59 % of the load from 20 to 10 mm",
            id="net_traction",
        ),
        pytest.param("torque", "1479.5, 1506.8, 1526.0 N m: +1.26 % from 20 to 10 mm", id="torque"),
        pytest.param(
            "sinkage",
            "84.2, 84.3, 90.1 mm: +6.4 % from 20 to 10 mm",
            id="sinkage",
            marks=pytest.mark.xfail(
                strict=True,
                reason="raw-policy sinkage 84.2, 84.3, 90.1 mm at dx 40, 20, 10 mm (0.6 m/s): "
                "the 20 -> 10 mm change is 6.4 % (standard error 2.1 % at 10 mm)",
            ),
        ),
    ],
)
def test_grid_convergence_raw_policy(name, measured):
    # where the soil is strong and the history steady (the raw beta policy), at GRID_SPEED:
    # criterion, the relative change from dx 20 to 10 mm under 2 % (of the load for NT);
    # measured (two threads): see ``measured``
    f = _grid_values(name, "raw")
    scale = LOAD if name == "net_traction" else abs(f[2])
    assert abs(f[2] - f[1]) < 0.02 * scale, measured


# ------------------------------------------------------------------ the rate option (slow)
# The issue: 0.6 m/s changed net traction by about 1 % against 0.15 m/s (4x fewer steps).
# We claim 5 % on NT, torque and sinkage (NT's standard error is about 3 % at 0.6 m/s).
RATE_TOL = 0.05


def _rate_pair(dx, beta_policy):
    return _steady(_run(dx, 0.15, beta_policy)), _steady(_run(dx, 0.6, beta_policy))


@pytest.mark.slow
def test_rate_option_raw_policy():
    # where NT is large (0.3 W) and steady: measured NT -0.8 % (1701 -> 1687 N), torque
    # -1.1 %, sinkage -1.9 % at dx 40 mm
    slow, fast = _rate_pair(0.04, "raw")
    for name in ("net_traction", "torque", "sinkage"):
        assert fast[name][0] == pytest.approx(slow[name][0], rel=RATE_TOL)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="plane-strain policy, dx 40 mm: 0.6 m/s changes NT by -34 % (368 -> 242 N), "
    "torque -2.7 %, sinkage -0.1 %; NT (0.06 W) is a small difference of two large parts",
)
def test_rate_option_plane_strain_policy():
    slow, fast = _rate_pair(0.04, "plane-strain")
    for name in ("net_traction", "torque", "sinkage"):
        assert fast[name][0] == pytest.approx(slow[name][0], rel=RATE_TOL)


@pytest.mark.slow
def test_raw_beta_policy_contrast():
    # the raw 59.41 deg cone (phi = 77.6 deg in plane strain) gives the seed's number for the
    # half wheel (our 851 N at dx 40 mm on slip walls, pinned here) from a soil that hardly
    # fails in plane strain; the policy's factor is > 3. On sticky walls the raw beta is also
    # what matches the 3D run at dx 20 mm (the calibrated policy below)
    raw, _ = _half_nt(_run(0.04, beta_policy="raw"))
    ps, _ = _half_nt(_run(0.04))
    assert raw == pytest.approx(851.0, rel=0.05)
    assert raw > 3.0 * ps


# ------------------------------------------------------------------ the calibrated policy
# beta_policy="calibrated": the 2D beta whose steady sinkage matches the 3D half domain's in
# this very case (0.6 m/s, the 3.0 m bed and 1.6 m roll above, second half of the roll, sticky
# walls), at dx 20 mm against the 3D run at dx 20 mm (its record in the catalogue:
# terramech.continuum.materials.beta_calibration). For the sandy loam that is the catalogue
# beta itself (59.41 deg): the 2D sinkage is flat above 55 deg and the 3D run's 79.1 mm lies
# at its strong end. These tests run at the calibration's 0.6 m/s and walls (the rate test
# below checks 0.15 m/s).
#
# Claims against the 3D reference, and why:
# - sinkage within 5 %: at the calibration grid it is the fit (the 2D standard error is 2 %);
#   at dx 40 and 10 mm it is a claim that the 2D sinkage is grid-converged to that level.
# - half-wheel net traction within 15 %: NT is not fitted, so this is the check. The 3D
#   reference itself moved by +12 % in NT (and -20 % in sinkage) from dx 40 to 20 mm and is
#   not shown to be converged; 15 % is that grid error plus the standard errors (1-4 %).
# - against the seed's 0.85 kN: the 30 % claimed for 2D above (TOLERANCE).
#
# At 0.6 m/s the speed ramp is 0.06 m longer than at 0.15 m/s, so the window ends 0.65 m (0.95
# R) from the far wall and simulate_wheel warns (FarWallWarning, clearance 1 R). The 3D
# reference has the same bed and roll, so the comparison is like for like (and sticky walls
# make the 2D result independent of the bed's length).
CAL_SPEED = 0.6
CAL_WALLS = "sticky"
CAL_SINKAGE_TOL = 0.05
CAL_NT_TOL = 0.15
CAL_MARKS = pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")


def _calibrated(dx, speed=CAL_SPEED):
    st = _steady(_run(dx, speed, "calibrated", CAL_WALLS))
    return st["sinkage"][0], st["net_traction"][0] / 2.0


def test_calibrated_runs_match_the_calibration_record():
    cal = beta_calibration("norfolk-sandy-loam", kind=KIND)
    assert (cal.speed, cal.walls, cal.grid_2d) == (CAL_SPEED, CAL_WALLS, 0.02)


@CAL_MARKS
def test_seed_case_2d_calibrated_against_3d_coarse_grid():
    # measured at dx 40 mm (two threads): sinkage 82.0 +- 1.5 mm against the 3D reference's
    # 79.1 mm (+3.7 %); half-wheel NT 902.3 +- 30 N against 837.6 N (+7.7 %)
    cal = beta_calibration("norfolk-sandy-loam", kind=KIND)
    sinkage, nt = _calibrated(0.04)
    assert sinkage == pytest.approx(cal.reference_sinkage, rel=CAL_SINKAGE_TOL)
    assert nt == pytest.approx(cal.reference_net_traction, rel=CAL_NT_TOL)


@CAL_MARKS
def test_seed_case_2d_calibrated_net_traction_against_the_seed():
    # measured at dx 40 mm: 902.3 N against the seed's 850 N (+6.2 %)
    _, nt = _calibrated(0.04)
    assert nt == pytest.approx(SEED_HALF_NT, rel=TOLERANCE)


@CAL_MARKS
@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.02, 0.01])
def test_seed_case_2d_calibrated_finer_grids(dx):
    # measured (two threads): dx 20 mm sinkage 79.8 +- 1.6 mm (+0.9 %), half-wheel NT
    # 915.7 +- 33 N (+9.3 %; seed +7.7 %); dx 10 mm (about 2 minutes) 78.2 +- 1.5 mm (-1.1 %),
    # 920.5 +- 33 N (+9.9 %; seed +8.3 %)
    cal = beta_calibration("norfolk-sandy-loam", kind=KIND)
    sinkage, nt = _calibrated(dx)
    assert sinkage == pytest.approx(cal.reference_sinkage, rel=CAL_SINKAGE_TOL)
    assert nt == pytest.approx(cal.reference_net_traction, rel=CAL_NT_TOL)
    assert nt == pytest.approx(SEED_HALF_NT, rel=TOLERANCE)


@CAL_MARKS
@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "measured"),
    [
        ("net_traction", "1804.6, 1831.3, 1841.0 N: +0.17 % of the load from 20 to 10 mm"),
        ("torque", "1507.3, 1540.5, 1558.3 N m: +1.2 % from 20 to 10 mm"),
        ("sinkage", "82.0, 79.8, 78.2 mm: -1.9 % from 20 to 10 mm (a thin margin)"),
    ],
)
def test_grid_convergence_calibrated_policy(name, measured):
    # the raw policy's criterion (above): the relative change from dx 20 to 10 mm under 2 %
    # (of the load for NT); measured: see ``measured``
    f = np.array([_steady(_run(dx, CAL_SPEED, "calibrated", CAL_WALLS))[name][0] for dx in GRIDS])
    scale = LOAD if name == "net_traction" else abs(f[2])
    assert abs(f[2] - f[1]) < 0.02 * scale


@CAL_MARKS
@pytest.mark.slow
def test_rate_option_calibrated_policy():
    # the calibration's 0.6 m/s against the seed's 0.15 m/s at dx 40 mm (sticky walls):
    # measured half-wheel NT 919.0 -> 902.3 N (-1.8 %), sinkage 80.5 -> 82.0 mm (+1.8 %); the
    # 5 % claimed for the raw policy
    slow = _steady(_run(0.04, 0.15, "calibrated", CAL_WALLS))
    fast = _steady(_run(0.04, CAL_SPEED, "calibrated", CAL_WALLS))
    for name in ("net_traction", "sinkage"):
        assert fast[name][0] == pytest.approx(slow[name][0], rel=RATE_TOL)


# ------------------------------------------------------------------ other loads
# The calibration was made at 5.8 kN only. The record's other_loads gives 3D runs at half and
# twice the load (2.9 and 11.6 kN, Table 2's lightest and heaviest; dx 20 mm, 25 minutes each
# on two threads, measured once, too long for CI). The claims are the ones made at 5.8 kN
# (sinkage 5 %, half-wheel NT 15 %). Measured in 2D (two threads), against 3D:
# - 11.6 kN: 3D 127.6 +- 0.8 mm, 1530.7 +- 41 N; 2D 128.5 / 122.5 mm and 1632 / 1657 N at
#   dx 40 / 20 mm (+0.7 / -4.0 % and +6.6 / +8.3 %; 2D standard errors 2.5 % and 6-7 %).
# - 2.9 kN: 3D 46.8 +- 0.05 mm, 448.4 +- 1.2 N; 2D 44.4 / 46.1 mm and 445.5 / 473.2 N at
#   dx 40 / 20 mm (-5.1 / -1.5 % and -0.6 / +5.5 %). At dx 40 mm this light load's sinkage
#   is about one cell, and it misses the 5 % claim (strict xfail).
REFERENCE_3D_OTHER_LOADS = {  # load [N]: (sinkage [m], half-wheel NT [N], as the record quotes)
    11600.0: (0.1276, 1530.7, "127.6 +- 0.8 mm, NT 1530.7 +- 41 N"),
    2900.0: (0.0468, 448.4, "46.8 +- 0.05 mm, NT 448.4 +- 1.2 N"),
}
COARSE_LIGHT = pytest.mark.xfail(
    strict=True,
    reason="2.9 kN at dx 40 mm: 2D sinkage 44.4 mm against 3D 46.8 mm (-5.1 %, claimed 5 %); "
    "the sinkage is about one 40 mm cell (dx 20 mm: -1.5 %, dx 10 mm: +0.2 %)",
)


def _against_3d(dx, case, sinkage_3d, nt_3d):
    """2D at the calibrated beta on the calibration case changed by ``case``, against 3D.

    Asserts the claims made at the calibration case (sinkage, half-wheel NT) and returns the
    2D half-wheel NT [N].
    """
    run = simulate_wheel(
        "norfolk-sandy-loam", dx=dx, speed=CAL_SPEED, beta_policy="calibrated",
        walls=CAL_WALLS, **(SEED | case),
    )  # fmt: skip
    st = _steady(run)
    assert st["sinkage"][0] == pytest.approx(sinkage_3d, rel=CAL_SINKAGE_TOL)
    nt = st["net_traction"][0] / 2.0
    assert nt == pytest.approx(nt_3d, rel=CAL_NT_TOL)
    return nt


@CAL_MARKS
@pytest.mark.parametrize(
    ("load", "dx"),
    [
        (11600.0, 0.04),
        pytest.param(11600.0, 0.02, marks=pytest.mark.slow),
        pytest.param(2900.0, 0.04, marks=COARSE_LIGHT),
        pytest.param(2900.0, 0.02, marks=pytest.mark.slow),
    ],
)
def test_calibrated_policy_at_other_loads(load, dx):
    # the 3D references at dx 20 mm were measured once (25 minutes each on two threads,
    # over the slow step's budget) and are not re-run here; what is checked is the 2D run
    sinkage_3d, nt_3d, _ = REFERENCE_3D_OTHER_LOADS[load]
    nt = _against_3d(dx, {"load": load}, sinkage_3d, nt_3d)
    # the trend the seed reports (net traction grows with load), in 2D as in 3D
    assert (nt > _calibrated(dx)[1]) == (load > LOAD)


# ------------------------------------------------------------------ the other slip
# The calibration was made at 23 % slip only. The record's other_slips gives the 3D run at
# Table 2's other slip, 11.1 % (dx 20 mm, 30 minutes on two threads, measured once): sinkage
# 79.4 +- 0.5 mm, half-wheel NT 779.7 +- 8.3 N (at 23 %: 79.1 mm, 837.6 N). The claims are the
# ones made at 23 % (sinkage 5 %, half-wheel NT 15 %). Measured in 2D (two threads): sinkage
# 81.7 / 79.1 mm (+2.9 / -0.3 %), half-wheel NT 841.5 / 872.7 N (+7.9 / +11.9 %) at dx 40 /
# 20 mm; at dx 10 mm 77.6 mm and 891.5 N (+14.3 %, close to the claim). NT grows with slip in
# 2D too (+7.2 / +4.9 % to 23 %, against +7.4 % in 3D).
OTHER_SLIP = 0.111
REFERENCE_3D_OTHER_SLIP = (0.0794, 779.7, "79.4 +- 0.5 mm, NT 779.7 +- 8.3 N")


@CAL_MARKS
@pytest.mark.parametrize("dx", [0.04, pytest.param(0.02, marks=pytest.mark.slow)])
def test_calibrated_policy_at_the_other_slip(dx):
    # the 3D reference at dx 20 mm was measured once (30 minutes on two threads) and is not
    # re-run here; what is checked is the 2D run
    sinkage_3d, nt_3d, _ = REFERENCE_3D_OTHER_SLIP
    nt = _against_3d(dx, {"slip": OTHER_SLIP}, sinkage_3d, nt_3d)
    # the trend the seed reports (net traction grows with slip), in 2D as in the 3D runs
    # (779.7 N at 11.1 %, 837.6 N at 23 %; measured once, quoted in the record)
    assert nt < _calibrated(dx)[1]
