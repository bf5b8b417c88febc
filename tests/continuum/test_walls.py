"""The soil bin's walls: why ``simulate_wheel`` defaults to sticky (fixed) walls (slow).

Block's wheel at the seed's case (5.8 kN, s = 0.23, Norfolk sandy loam, 2D plane strain under
the plane-strain beta policy, linear Drucker-Prager, dx 40 mm, 0.15 m/s, a 0.8 m roll (the
default until 2026-12-24, now set here) and the default start) on a 2.2 m bed (the bed the 0.8
m roll derives) and on a 3.8 m bed: the same stretch of roll, the far wall 0.7 m or 2.3 m ahead
of the axle at its end. With frictionless (slip) walls only the end walls take the wheel's
horizontal push on the soil, and net traction depends on the bed's length beyond any far-wall
clearance; with sticky walls (the floor holds the soil, as the seed's fixed walls do) it does
not. docs/continuum.md, "The bin's walls". About a minute on two threads.
"""

from functools import cache

import pytest

from terramech.continuum.wheel import simulate_wheel

pytest.importorskip("warp")

CASE = {
    "load": 5800.0,
    "slip": 0.23,
    "kind": "drucker-prager",
    "beta_policy": "plane-strain",
    "dx": 0.04,
    "solver": "warp",
    "threads": 2,
    "roll_distance": 0.8,
}
BEDS = ((2.2, 0.5), (3.8, 0.5))


@cache
def _nt(walls, bed):
    run = simulate_wheel("norfolk-sandy-loam", walls=walls, bed=bed, **CASE)
    t = run.history["time"]
    sel = (t > run.window[0]) & (t <= run.window[1])
    return float(run.history["net_traction"][sel].mean())


@pytest.mark.slow
def test_sticky_walls_make_net_traction_independent_of_the_bed_length():
    # measured: 1102 and 1109 N (+0.6 %, standard errors 3 %); claimed: within 5 %
    short, long_ = (_nt("sticky", bed) for bed in BEDS)
    assert long_ == pytest.approx(short, rel=0.05)


@pytest.mark.slow
def test_slip_walls_make_net_traction_depend_on_the_bed_length():
    # the reason for the default: measured 437 and 287 N (-34 %); checked: at least 20 % lower
    # on the long bed, and under half the sticky-wall value on either
    short, long_ = (_nt("slip", bed) for bed in BEDS)
    assert long_ < 0.8 * short
    assert short < 0.5 * _nt("sticky", BEDS[0])
