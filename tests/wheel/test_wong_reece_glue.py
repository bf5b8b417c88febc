"""The glue around wong_reece's compiled solver (issue 18 item 5): the fused pass that turns
the solved sinkage and arc sums into the curve's arrays, the curve taking a model's own
arrays without a copy, and the one-power shortcut for a uniform sinkage exponent.

Speed is measured in ``benchmarks/`` only; these tests check that the faster glue computes
what the numpy lines it replaces compute, and that a curve still copies what a caller gave.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

import terramech as tm
from terramech.curve import QUANTITIES, TractionCurve, _adopting
from terramech.kinematics import ZeroCondition, slip_index_from_travel_reduction

WR = importlib.import_module("terramech.wheel.wong_reece")


def _soil():
    return tm.Soil(
        k_c=102e3, k_phi=5301e3, n=0.79, cohesion=1.3e3, friction_angle=31.1,
        shear_deformation_modulus=0.0115,
    )  # fmt: skip


@pytest.mark.parametrize(
    "options", [{}, {"exit_sinkage_ratio": 0.2}, {"c1": 0.1, "c2": 0.5}]
)  # no rebound; rebound; c1 + c2 s_w < 0 (theta_m clipped) at the braked points
def test_fused_pass_gives_the_numpy_lines_numbers(monkeypatch, options):
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    monkeypatch.setattr(WR, "_numba_missing", None)
    monkeypatch.setenv(WR.NUMBA_ENV, "1")
    got = {}
    real = nb.solve_all

    def recording(*args, **kw):
        got["out"] = out = real(*args, **kw)
        return out

    monkeypatch.setattr(nb, "solve_all", recording)
    R, b = 0.4, 0.25
    wheel = tm.RigidWheel(radius=R, width=b)
    slip = np.linspace(-0.6, 0.9, 37)
    c = tm.traction_curve("wong_reece", wheel, _soil(), 2.5e3, slip, **options)
    u, sums = got["out"]
    lam = options.get("exit_sinkage_ratio", 0.0)
    c1, c2 = options.get("c1", WR.DEFAULT_C1), options.get("c2", WR.DEFAULT_C2)
    # the numpy lines of wong_reece before the fused pass, written out here
    skid = -slip / (1.0 - slip)
    s_w = np.where(slip >= 0.0, slip, -skid)
    ratio = c1 + c2 * s_w
    theta1 = 2.0 * np.arcsin(np.sqrt(0.5 * u))
    theta2 = -2.0 * np.arcsin(math.sqrt(lam) * np.sin(0.5 * theta1))
    theta_m = np.minimum(np.maximum(ratio * theta1, 0.0), theta1)
    bR = b * R
    compaction, inclination = bR * sums[:, 3], bR * sums[:, 4]
    gross = bR * sums[:, 2]
    want = {
        "entry_angle": theta1,
        "exit_angle": theta2,
        "max_stress_angle": theta_m,
        "sinkage": R * u,
        "contact_length": R * (np.sin(theta1) - np.sin(theta2)),
        "torque": bR * R * sums[:, 1],
        "gross_traction": gross,
        "motion_resistance_compaction": compaction,
        "motion_resistance_shear_inclination": inclination,
        "motion_resistance": compaction + inclination,
        "net_traction": gross - (compaction + inclination),
        "slip_index": slip_index_from_travel_reduction(slip, R),
    }
    if "c1" in options:
        assert np.any(ratio < 0.0) and np.any(theta_m == 0.0)  # the clipping is exercised
    for name, value in want.items():
        # the same operations: equal where numpy's transcendentals are the C library's
        # (x86-64 without AVX-512), within one unit of the last place elsewhere
        np.testing.assert_array_max_ulp(c.quantity(name), value, maxulp=1)


@pytest.mark.parametrize("env", ["0", "1"])
def test_curve_copies_the_callers_arrays_and_freezes_all(monkeypatch, env):
    if env == "1":
        pytest.importorskip("terramech.wheel._wong_reece_numba")
        monkeypatch.setattr(WR, "_numba_missing", None)
    monkeypatch.setenv(WR.NUMBA_ENV, env)
    slip = np.linspace(-0.3, 0.6, 12)
    load = np.full(12, 3e3)
    # the model function itself, given float arrays of the curve's shape (no registry copy)
    c = WR.wong_reece(tm.RigidWheel(radius=0.5, width=0.3), _soil(), load, slip)
    kept = c.slip.copy(), c.load.copy()
    slip[:] = 0.0
    load[:] = 1.0
    np.testing.assert_array_equal(c.slip, kept[0])
    np.testing.assert_array_equal(c.load, kept[1])
    for name in QUANTITIES:
        if name != "tractive_efficiency" and not name.endswith("_ratio"):
            assert not getattr(c, name).flags.writeable, name
    for v in c.resistance_components.values():
        assert not v.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        c.net_traction[0] = 0.0


def test_adopting_takes_owned_float_arrays_and_copies_the_rest():
    s = np.array([0.0, 0.5])
    w = np.array([1e3])  # broadcast: copied to the curve's shape even if named owned
    mine = np.array([1.0, 2.0])
    ints = np.array([3, 4])  # not float64: converted (a copy) even if named owned
    c = _adopting(
        frozenset({"sinkage", "load", "torque", "motion_resistance_compaction"}),
        model="m", slip=s, load=w, sinkage=mine, contact_length=mine,
        gross_traction=0.0, motion_resistance=0.0, net_traction=0.0, torque=ints,
        rolling_radius=0.5, slip_index=0.5, zero_condition=ZeroCondition(0.5, "r"),
        resistance_components={"compaction": mine},
    )  # fmt: skip
    assert c.sinkage is mine and not mine.flags.writeable  # taken as it is, frozen
    assert c.resistance_components["compaction"] is mine
    assert c.contact_length is not mine and c.slip is not s  # not named: copies
    assert c.load.shape == (2,) and c.torque.dtype == np.float64
    np.testing.assert_array_equal(c.torque, [3.0, 4.0])
    # outside _adopting every array is copied, as before
    d = TractionCurve(
        model="m", slip=s, load=w, sinkage=mine, contact_length=mine, gross_traction=0.0,
        motion_resistance=0.0, net_traction=0.0, torque=0.0, rolling_radius=0.5,
        slip_index=0.5, zero_condition=ZeroCondition(0.5, "r"),
    )  # fmt: skip
    assert d.sinkage is not mine


def test_power_of_a_uniform_exponent_is_the_per_point_power():
    n = np.full(50, 0.79)
    np.testing.assert_array_max_ulp(WR._power_of(0.5, n), 0.5**n, maxulp=1)
    varied = np.linspace(0.3, 1.7, 50)  # per point
    np.testing.assert_array_equal(WR._power_of(0.5, varied), 0.5**varied)
    assert WR._power_of(0.5, np.zeros(0)).shape == (0,)


def test_threaded_blocks_give_the_one_thread_blocks_numbers(monkeypatch):
    # TERRAMECH_NUMBA=parallel: the same blocks (continuation restarting at each) on threads
    # give what solve gives running them one after the other, to the bit
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    monkeypatch.setattr(WR, "_numba_missing", None)
    monkeypatch.setenv(WR.NUMBA_ENV, "1")
    got = {}
    real = nb.solve

    def recording(*args):
        got["args"] = args
        return real(*args)

    monkeypatch.setattr(nb, "solve", recording)
    tm.traction_curve(
        "wong_reece", tm.RigidWheel(radius=0.5, width=0.3), _soil(),
        np.linspace(1e3, 6e3, 7)[:, None], np.linspace(-0.5, 0.9, 61),
    )  # fmt: skip
    args = got["args"][:-1]
    for blocks in (1, 2, 3):  # 427 points: blocks of unequal length for 2 and 3
        one = real(*args, blocks)
        threads = nb.solve_threads(*args, blocks)
        assert np.all(one[2] > 0)
        for a, b in zip(one, threads, strict=True):
            np.testing.assert_array_equal(a, b)
    # and the registry path with TERRAMECH_NUMBA=parallel agrees with one thread
    monkeypatch.setenv(WR.NUMBA_ENV, "parallel")
    par = tm.traction_curve(
        "wong_reece", tm.RigidWheel(radius=0.5, width=0.3), _soil(), 3e3, np.linspace(-0.5, 0.9, 61)
    )
    monkeypatch.setenv(WR.NUMBA_ENV, "1")
    ser = tm.traction_curve(
        "wong_reece", tm.RigidWheel(radius=0.5, width=0.3), _soil(), 3e3, np.linspace(-0.5, 0.9, 61)
    )
    np.testing.assert_allclose(par.net_traction, ser.net_traction, rtol=1e-9, atol=1e-6)


def test_threaded_path_works_in_a_forked_child(monkeypatch):
    # a sweep's process pool forks after the parent used the thread pool: the child's
    # solver must not hand blocks to the parent's threads (they do not exist in the child)
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    import multiprocessing as mp

    if "fork" not in mp.get_all_start_methods():
        pytest.skip("no fork start method here")
    monkeypatch.setattr(WR, "_numba_missing", None)
    monkeypatch.setenv(WR.NUMBA_ENV, "parallel")
    monkeypatch.setattr(nb.numba, "get_num_threads", lambda: 2)
    wheel, slip = tm.RigidWheel(radius=0.5, width=0.3), np.linspace(-0.5, 0.9, 41)
    here = tm.traction_curve("wong_reece", wheel, _soil(), 3e3, slip).net_traction
    assert nb._pool is not None
    with mp.get_context("fork").Pool(1) as pool:
        there = pool.apply_async(_child_net_traction, (slip,)).get(timeout=60)
    np.testing.assert_array_equal(there, here)


def _child_net_traction(slip):
    wheel = tm.RigidWheel(radius=0.5, width=0.3)
    return tm.traction_curve("wong_reece", wheel, _soil(), 3e3, slip).net_traction
