"""The speed-ups of issue 18: the spectral tail integral of the shmulevich_osetinsky shear
displacement and the optional compiled (Numba) wong_reece kernel.

Speed itself is measured in ``benchmarks/`` only; these tests check that the faster paths
compute the same thing as independent or reference computations.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

import terramech as tm
from terramech._numerics import gauss_legendre_tail_matrix, gauss_legendre_unit
from terramech.errors import ParameterError, SoilCapacityError

WR = importlib.import_module("terramech.wheel.wong_reece")


def test_tail_matrix_integrates_from_each_node_to_the_end():
    # independent: scipy's adaptive quad from each node to 1 of an analytic function
    t, _ = gauss_legendre_unit(24)
    m = gauss_legendre_tail_matrix(24)
    f = np.exp(np.sin(3.0 * t)) / (1.0 + t * t)
    ref = [
        quad(lambda x: math.exp(math.sin(3.0 * x)) / (1.0 + x * x), ti, 1.0, epsabs=1e-14)[0]
        for ti in t
    ]
    np.testing.assert_allclose(m @ f, ref, rtol=0, atol=1e-13)


def test_tail_matrix_is_exact_for_polynomials_and_checks_its_argument():
    t, _ = gauss_legendre_unit(5)
    m = gauss_legendre_tail_matrix(5)
    # int_t^1 x^4 dx = (1 - t^5) / 5, by hand
    np.testing.assert_allclose(m @ t**4, (1.0 - t**5) / 5.0, rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="integer >= 1"):
        gauss_legendre_tail_matrix(0)


@pytest.fixture
def twenty_nodes(monkeypatch):
    """The compiled solver with the numpy path's 20 nodes on every panel (node rule off),
    for comparisons with the numpy path at its own tolerance."""
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    monkeypatch.setattr(nb, "NODE_RULE", False)
    return nb


def _case():
    wheel = tm.RigidWheel(radius=0.5, width=0.3)
    soil = tm.Soil(
        k_c=102e3, k_phi=5301e3, n=0.79, cohesion=1.3e3, friction_angle=31.1,
        shear_deformation_modulus=0.0115,
    )  # fmt: skip
    return wheel, soil


def test_numba_env_value_is_checked(monkeypatch):
    wheel, soil = _case()
    monkeypatch.setenv(WR.NUMBA_ENV, "fastest")
    with pytest.raises(ParameterError, match=r"TERRAMECH_NUMBA must be 0 \(numpy\), 1"):
        tm.traction_curve("wong_reece", wheel, soil, 4e3, slip=[0.2])


def test_numba_asked_for_but_missing_names_the_extra(monkeypatch):
    wheel, soil = _case()
    monkeypatch.setattr(WR, "_numba_missing", "No module named 'numba'")
    monkeypatch.setenv(WR.NUMBA_ENV, "1")
    with pytest.raises(ParameterError, match=r"pip install 'terramech\[numba\]'"):
        tm.traction_curve("wong_reece", wheel, soil, 4e3, slip=[0.2])
    # auto falls back to the numpy path, which gives the default result
    monkeypatch.setenv(WR.NUMBA_ENV, "auto")
    a = tm.traction_curve("wong_reece", wheel, soil, 4e3, slip=[0.2])
    monkeypatch.setenv(WR.NUMBA_ENV, "0")
    b = tm.traction_curve("wong_reece", wheel, soil, 4e3, slip=[0.2])
    assert a.torque[0] == b.torque[0]


@pytest.mark.slow  # compiles the kernel (seconds) on a fresh machine
def test_numba_kernel_agrees_with_the_numpy_path(monkeypatch, twenty_nodes):
    nb = twenty_nodes
    monkeypatch.setattr(WR, "_numba_missing", None)
    wheel, soil = _case()
    stiff = soil.replace(shear_deformation_modulus=0.001)
    skid = np.linspace(0.0, 1.0, 12)[1:-1]
    slip = np.concatenate(([-np.inf], -skid / (1.0 - skid), np.linspace(0.0, 0.95, 20)))
    loads = np.array([1e3, 4e3, 8e3, 15e3])[:, None]
    quantities = ("sinkage", "net_traction", "torque", "gross_traction", "motion_resistance")
    for s, opts in (
        (soil, {}),
        (stiff, {"exit_sinkage_ratio": 0.3, "sinkage_exponent_slip": 0.3}),
        (soil, {"pressure_sinkage": "reece"}),
    ):
        if opts.get("pressure_sinkage") == "reece":
            s = s.replace(reece_k_c=40.0, reece_k_phi=800.0, bulk_density=1600.0)
        monkeypatch.setenv(WR.NUMBA_ENV, "0")
        ref = tm.traction_curve("wong_reece", wheel, s, loads, slip, **opts)
        for env in ("1", "parallel"):
            monkeypatch.setenv(WR.NUMBA_ENV, env)
            calls: list[tuple] = []
            real = nb.solve_all
            monkeypatch.setattr(nb, "solve_all", _recording(real, calls))
            got = tm.traction_curve("wong_reece", wheel, s, loads, slip, **opts)
            monkeypatch.setattr(nb, "solve_all", real)
            assert len(calls) == 1 and np.all(nb.last_passes > 0)  # the Newton solver did it
            # the numpy path stops at 1e-9 on its residual (W / load)^(1/(n+1/2)) - 1, the
            # compiled solver at about 1e-15: they agree to a few 1e-9
            for q in quantities:
                x, y = getattr(got, q), getattr(ref, q)
                scale = np.maximum(np.abs(y), 1e-3 * ref.load)
                assert np.max(np.abs(x - y) / scale) < 1e-8, (env, q)
            for k, v in ref.resistance_components.items():
                np.testing.assert_allclose(got.resistance_components[k], v, rtol=1e-8, atol=1e-6)
            # vertical equilibrium at the solver's entry angles by the separate arc_sums
            # kernel (itself equal to the numpy quadrature to about 1e-13)
            theta1 = np.ravel(got.extras["entry_angle"])
            vert = nb.arc_sums(theta1, *calls[0][2:14], False)[:, 0] * wheel.width * wheel.radius
            np.testing.assert_allclose(vert, np.ravel(got.load), rtol=1e-12, atol=0)


def _recording(func, calls):
    """``func`` that also appends its positional arguments to ``calls``."""

    def wrapper(*args, **kwargs):
        calls.append(args)
        return func(*args, **kwargs)

    return wrapper


@pytest.mark.slow  # compiles the kernel (seconds) on a fresh machine
def test_pass_derivatives_match_finite_differences():
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    t, w = gauss_legendre_unit(20)
    phi = t**4 * (35.0 + t * (-84.0 + t * (70.0 - 20.0 * t)))
    jac = 140.0 * t**3 * (1.0 - t) ** 3 * w
    sums, up, down = np.zeros(10), np.zeros(10), np.zeros(10)
    tan_phi = math.tan(math.radians(30.0))
    h = 1e-6
    tables = nb.node_tables(phi, jac)[:3]
    # driving, light braking (reversal in front), heavy braking, nearly locked; rebound 0.3;
    # a stiff (K = 0.01 m, 20 nodes) and a soft shear response (K = 0.2 m: the node rule
    # takes 12 or 16 nodes)
    for fac_a, fac_b, modulus in (
        (1.0, 0.7, 0.01), (0.9, 1.0, 0.01), (0.3, 1.0, 0.01), (0.999, 1.0, 0.01),
        (1.0, 0.7, 0.2), (0.9, 1.0, 0.2),
    ):  # fmt: skip
        for theta1 in (0.05, 0.3, 0.9):
            args = (
                1e5, 0.8, 0.4, fac_a, fac_b, 0.5, 1e3, tan_phi, modulus, math.sqrt(0.3),
                *tables, 0,
            )  # fmt: skip
            nb._pass(theta1, *args, sums)
            nb._pass(theta1 + h, *args, up)
            nb._pass(theta1 - h, *args, down)
            central = (up[:5] - down[:5]) / (2.0 * h)  # its own error: about 1e-9 relative
            scale = np.maximum(np.abs(sums[5:]), 1e-3 * abs(sums[5]))
            assert np.max(np.abs(central - sums[5:]) / scale) < 1e-7, (fac_a, theta1)


@pytest.mark.slow  # compiles the kernel (seconds) on a fresh machine
def test_compiled_solver_leaves_an_overload_to_the_numpy_path(monkeypatch):
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    monkeypatch.setattr(WR, "_numba_missing", None)
    wheel, soil = _case()
    messages = []
    for env in ("0", "1"):
        monkeypatch.setenv(WR.NUMBA_ENV, env)
        with pytest.raises(SoilCapacityError) as err:
            tm.traction_curve("wong_reece", wheel, soil, [4e3, 1e8], slip=[0.2])
        messages.append(str(err.value))
    assert messages[0] == messages[1]
    assert nb.last_passes[0] > 0 and nb.last_passes[1] < 0  # the solver gave the 1e8 N up


@pytest.mark.slow  # compiles the kernel (seconds) on a fresh machine
def test_compiled_solver_in_any_order_of_points(monkeypatch, twenty_nodes):
    # more loads than slips (continuation along the load), and the same points shuffled
    # (the solver sorts them); each against the numpy reference
    nb = twenty_nodes
    monkeypatch.setattr(WR, "_numba_missing", None)
    wheel, soil = _case()
    load = np.repeat(np.linspace(1e3, 15e3, 40), 5)
    slip = np.tile([-0.6, -0.1, 0.05, 0.3, 0.8], 40)
    shuffle = np.random.default_rng(7).permutation(load.size)
    for w, s in ((load, slip), (load[shuffle], slip[shuffle])):
        monkeypatch.setenv(WR.NUMBA_ENV, "0")
        ref = tm.traction_curve("wong_reece", wheel, soil, w, s)
        monkeypatch.setenv(WR.NUMBA_ENV, "1")
        got = tm.traction_curve("wong_reece", wheel, soil, w, s)
        assert np.all(nb.last_passes > 0)
        for q in ("sinkage", "net_traction", "torque"):
            x, y = getattr(got, q), getattr(ref, q)
            assert np.max(np.abs(x - y) / np.maximum(np.abs(y), 1e-3 * ref.load)) < 1e-8, q
    # along the load the start is good enough for one pass at most points
    monkeypatch.setenv(WR.NUMBA_ENV, "1")
    tm.traction_curve("wong_reece", wheel, soil, np.linspace(1e3, 15e3, 200)[:, None], [0.2, 0.4])
    assert np.mean(nb.last_passes) < 1.5


@pytest.mark.slow  # compiles the kernel (seconds) on a fresh machine
def test_compiled_solver_with_slips_closer_than_their_products_hold(monkeypatch, twenty_nodes):
    # found by tests/test_slow.py under TERRAMECH_NUMBA=1: the continuation's parabola
    # divided by (x1 - x2) (x1 - x3), which underflows to 0 for slips 1e-76 and 2e-309 apart
    monkeypatch.setattr(WR, "_numba_missing", None)
    soil = tm.Soil(k_c=0.0, k_phi=1e4, n=1.0, cohesion=0.0, friction_angle=0.0,
                   shear_deformation_modulus=0.125)  # fmt: skip
    wheel = tm.RigidWheel(radius=1.0, width=1.0)
    slip = [0.0, 0.0, -1.0628409874657853e-76, -2.225073858507203e-309]
    monkeypatch.setenv(WR.NUMBA_ENV, "0")
    ref = tm.traction_curve("wong_reece", wheel, soil, 1.0, slip)
    monkeypatch.setenv(WR.NUMBA_ENV, "1")
    got = tm.traction_curve("wong_reece", wheel, soil, 1.0, slip)
    np.testing.assert_allclose(got.sinkage, ref.sinkage, rtol=1e-8)
    np.testing.assert_allclose(got.motion_resistance, ref.motion_resistance, rtol=1e-8)


# --------------------------------------------------------------------- the node rule
def _bench():
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_wong_reece.py"
    spec = importlib.util.spec_from_file_location("bench_wong_reece", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("bench_wong_reece", module)
    spec.loader.exec_module(module)
    return module


_LETE = {"k_c": 102e3, "k_phi": 5301e3, "n": 0.79, "cohesion": 1.3e3, "friction_angle": 31.1}
_RULE_CASES = [  # none of them the benchmarks' (LETE sand with K = 25 mm)
    ("soft K/R 0.1", (0.5, 0.3), {**_LETE, "shear_deformation_modulus": 0.05}, (1e3, 8e3), {}),
    ("stiff K/R 0.002, rebound", (0.5, 0.3), {**_LETE, "shear_deformation_modulus": 0.001},
     (1e3, 8e3), {"exit_sinkage_ratio": 0.3}),
    ("n 0.2, rebound", (0.5, 0.3), {"k_c": 2.56e3, "k_phi": 43.12e3, "n": 0.2,
     "cohesion": 1.38e3, "friction_angle": 38.0, "shear_deformation_modulus": 0.01},
     (300.0, 1500.0), {"exit_sinkage_ratio": 0.3}),
    ("rover K/R 0.4, rebound 0.9", (0.09, 0.11), {"k_c": 1370.0, "k_phi": 814e3, "n": 1.0,
     "cohesion": 800.0, "friction_angle": 37.2, "shear_deformation_modulus": 0.036},
     (30.0, 100.0), {"c1": 0.4, "c2": 0.15, "exit_sinkage_ratio": 0.9}),
]  # fmt: skip


@pytest.mark.slow  # compiles the kernel and runs quad + brentq at tight tolerances (seconds)
@pytest.mark.parametrize("case", _RULE_CASES, ids=[c[0] for c in _RULE_CASES])
def test_node_rule_agrees_with_tight_quadrature(monkeypatch, case):
    # independent: scalar quad (epsrel 1e-11) + brentq (xtol 1e-14) per point, from the
    # braking locked wheel to 90 % slip; the compiled solver with its node rule must agree
    # to 1e-6 (sinkage relative; pull and torque relative to 1e-3 of W and W R near zero)
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    monkeypatch.setattr(WR, "_numba_missing", None)
    monkeypatch.setenv(WR.NUMBA_ENV, "1")
    bench = _bench()
    _, (radius, width), soil_fields, loads, opts = case
    wheel = tm.RigidWheel(radius=radius, width=width)
    soil = tm.Soil(**soil_fields)
    load = np.array(loads)[:, None]
    # light braking (-0.05 to -0.01: the shear reversal, where the rule keeps 20 nodes)
    slip = np.array([-np.inf, -3.0, -0.6, -0.15, -0.05, -0.03, -0.01, 0.0, 0.02, 0.1, 0.3, 0.9])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # quad's round-off warnings at 1e-11
        ref = bench.reference_curve(
            wheel, soil, load, slip, epsrel=1e-11, xtol=1e-14,
            **({"c1": 0.43, "c2": 0.32} | opts),
        )  # fmt: skip
    got = tm.traction_curve("wong_reece", wheel, soil, load, slip, **opts)
    assert np.all(nb.last_passes > 0)
    w = got.load
    assert np.max(np.abs(got.sinkage - ref["sinkage"]) / ref["sinkage"]) < 1e-6
    for q, floor in (("net_traction", 1e-3 * w), ("torque", 1e-3 * w * radius)):
        scale = np.maximum(np.abs(ref[q]), floor)
        assert np.max(np.abs(getattr(got, q) - ref[q]) / scale) < 1e-6, q


def _arc_integrals_by_quad(
    th1, scale, n, ratio, fac_a, fac_b, radius, cohesion, tan_phi, modulus, rebound
):
    """The five arc integrals of the compiled pass (over theta from the exit theta_2 to the
    entry theta_1): vertical sigma cos + tau sin, torque tau, gross (tau where positive,
    tau cos where negative), compaction sigma sin, inclination tau (1 - cos) where tau > 0,
    written out from Wong and Reece's stresses and integrated by scipy's quad, split at
    theta_m (the rear stress is the front one at theta_1 - (theta - theta_2) / (theta_m -
    theta_2) (theta_1 - theta_m)); driven or braked points without a shear reversal."""
    th2 = -2.0 * math.asin(math.sqrt(rebound) * math.sin(0.5 * th1))
    thm = min(max(ratio * th1, 0.0), th1)

    def sigma(theta):
        eq = theta if theta >= thm else th1 - (theta - th2) / (thm - th2) * (th1 - thm)
        return scale * max(math.cos(eq) - math.cos(th1), 0.0) ** n

    def tau(theta):
        j = radius * (fac_a * (th1 - theta) - fac_b * (math.sin(th1) - math.sin(theta)))
        return math.copysign(-math.expm1(-abs(j) / modulus), j) * (
            cohesion + sigma(theta) * tan_phi
        )

    integrands = (
        lambda t: sigma(t) * math.cos(t) + tau(t) * math.sin(t),
        tau,
        lambda t: tau(t) if tau(t) > 0.0 else tau(t) * math.cos(t),
        lambda t: sigma(t) * math.sin(t),
        lambda t: tau(t) * (1.0 - math.cos(t)) if tau(t) > 0.0 else 0.0,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # quad's round-off warnings near 1e-13
        return np.array([
            sum(quad(f, lo, hi, epsabs=0.0, epsrel=1e-13, limit=200)[0]
                for lo, hi in ((th2, thm), (thm, th1)))
            for f in integrands
        ])  # fmt: skip


def _numpy_rule():
    """The numpy path's panel rule (its nodes and weights, ``wong_reece._Arc.build``)."""
    arc = WR._Arc.build(WR.NODES_PER_PANEL, radius=1.0, cohesion=0.0, friction_angle=0.0,
                        shear_deformation_modulus=1.0, sqrt_rebound=0.0)  # fmt: skip
    return arc.phi, arc.jac


_SUM_CASES = [  # (fac_a, fac_b) = (1, 1 - s) driven, (1 - i_s, 1) braked: no reversal
    ("LETE, K 25 mm, s 0.2", 1.0, 0.8, 0.025, 0.79, 0.0),
    ("LETE, K 25 mm, s 0.7", 1.0, 0.3, 0.025, 0.79, 0.0),
    ("LETE, K 1 mm, s 0.3, rebound 0.3", 1.0, 0.7, 0.001, 0.79, 0.3),
    ("n 0.2, K 10 mm, s 0.1, rebound 0.3", 1.0, 0.9, 0.01, 0.2, 0.3),
    ("n 1.3, K 6 mm, braked i 0.6", 0.4, 1.0, 0.006, 1.3, 0.0),
    ("soft K 0.2 m, s 0.05, rebound 0.9", 1.0, 0.95, 0.2, 1.0, 0.9),
]


@pytest.mark.slow  # compiles the kernel; about 200 adaptive quadratures (a second or two)
@pytest.mark.parametrize("case", _SUM_CASES, ids=[c[0] for c in _SUM_CASES])
def test_node_rule_sums_agree_with_adaptive_quadrature(case):
    # independent: scipy's quad on the stress integrands written out above. The node rule
    # (end panels on x = t^4, 12 to 24 nodes; inner panels on 8 Gauss-Legendre nodes) must
    # leave at most 1e-9 of the vertical sum in every sum (about 1e-6 of a net traction of
    # 1e-3 W; measured: at most 5e-11 on nine soils and wheels)
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    _, fac_a, fac_b, modulus, n, rebound = case
    phi, jac = _numpy_rule()
    tab_phi, tab_jac, rule, pow_err = nb.node_tables(phi, jac)
    first = int(np.flatnonzero(pow_err(n) <= nb.NODE_TOL)[0])
    tan_phi = math.tan(math.radians(31.1))
    sums = np.zeros(10)
    for th1 in (0.1, 0.35, 0.8):
        args = (1e5, n, 0.35, fac_a, fac_b, 0.5, 1.3e3, tan_phi, modulus, math.sqrt(rebound))
        assert nb._reversal(th1, th1 + 2.0 * math.asin(math.sqrt(rebound) * math.sin(0.5 * th1)),
                            fac_a, math.cos(th1), math.sin(th1)) < 0.0  # fmt: skip
        nb._pass(th1, *args, tab_phi, tab_jac, rule, first, sums)
        ref = _arc_integrals_by_quad(th1, 1e5, n, 0.35, fac_a, fac_b, 0.5, 1.3e3, tan_phi,
                                     modulus, rebound)  # fmt: skip
        assert np.max(np.abs(sums[:5] - ref)) <= 1e-9 * abs(ref[0]), (th1, sums[:5] - ref)


@pytest.mark.slow  # compiles the kernel (seconds)
def test_node_rule_takes_fewer_nodes_only_where_the_layer_is_wide():
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    phi, jac = _numpy_rule()
    tab_phi, tab_jac, rule, pow_err = nb.node_tables(phi, jac)
    # rows: the end panels' sets, the inner panels' rule, the full (numpy) rule
    assert list(rule[:, 0]) == [*nb.END_SETS, nb.INNER_NODES, 20]
    ends = len(nb.END_SETS)
    # thresholds increase with the node count; the last end set, the inner and the full
    # rule take everything
    assert np.all(np.diff(rule[:ends, 1]) > 0.0) and rule[0, 1] > 0.0
    assert np.all(rule[ends - 1 :, 1] == np.inf)
    # the model error: 1 - exp(-rho x) on the end rule (x = t^4) against its exact
    # integral 1 - (1 - e^-rho) / rho, by hand for the first set at its threshold and at
    # 10x it
    t, w = gauss_legendre_unit(nb.END_SETS[0])
    x, wx = t**4, 4.0 * t**3 * w
    np.testing.assert_allclose(tab_phi[0, : t.size], x, rtol=0, atol=1e-15)
    np.testing.assert_allclose(tab_jac[0, : t.size], wx, rtol=0, atol=1e-15)
    for rho, ok in ((rule[0, 1], True), (10.0 * rule[0, 1], False)):
        exact = 1.0 - (1.0 - math.exp(-rho)) / rho
        err = abs(np.sum(wx * -np.expm1(-rho * x)) - exact) / exact
        assert bool(err <= nb.NODE_TOL) is ok
    # the inner rule is plain Gauss-Legendre; the layer one panel behind, integrated by
    # hand: 1 - e^-rho (1 - e^-rho) / rho, within the tolerance at any rho
    t, w = gauss_legendre_unit(nb.INNER_NODES)
    np.testing.assert_allclose(tab_phi[ends, : t.size], t, rtol=0, atol=1e-15)
    for rho in (0.01, 1.0, 10.0, 100.0, 1e3):
        exact = 1.0 - math.exp(-rho) * (1.0 - math.exp(-rho)) / rho
        assert abs(np.sum(w * -np.expm1(-rho * (1.0 + t))) - exact) / exact <= nb.NODE_TOL
    # x^n: x = t^4 makes it t^(4n + 3), a polynomial for n = 1 (exact on every set) and
    # smooth enough for every set at the sharp end n = 0.2, where the same nodes without
    # the map (plain Gauss-Legendre, exact integral 1 / (n + 1)) leave 1e-4
    assert np.all(pow_err(1.0) < 1e-13)
    assert np.all(pow_err(0.2) <= nb.NODE_TOL)
    t, w = gauss_legendre_unit(nb.END_SETS[0])
    assert abs(np.sum(w * t**0.2) * 1.2 - 1.0) > 1e-4
    # the rule off: every row is the given rule
    monkey = pytest.MonkeyPatch()
    monkey.setattr(nb, "NODE_RULE", False)
    try:
        tab_phi, _, rule, _ = nb.node_tables(phi, jac)
        assert list(rule[:, 0]) == [20, 20, 20]
        np.testing.assert_array_equal(tab_phi, np.tile(phi, (3, 1)))
    finally:
        monkey.undo()


@pytest.mark.slow  # compiles (seconds)
def test_polynomial_transcendentals_match_the_math_module():
    import numba

    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")
    sin_half = numba.njit(lambda x: nb._sin_half(x))
    expm1_neg = numba.njit(lambda y: nb._expm1_neg(y))
    pow_pos = numba.njit(lambda x, p: nb._pow_pos(x, p))
    rng = np.random.default_rng(3)
    for x in np.concatenate((rng.uniform(0.0, 0.5 * math.pi, 300), [1e-12, 0.5 * math.pi])):
        assert abs(sin_half(x) - math.sin(x)) <= 4e-16 * math.sin(x)
    for y in -np.concatenate((10.0 ** rng.uniform(-15, 3, 300), [0.0, 40.0, 745.0])):
        want = math.expm1(y)
        assert abs(expm1_neg(y) - want) <= 4e-16 * abs(want) + (1e-17 if y < -40 else 0.0)
    for x in np.concatenate((10.0 ** rng.uniform(-30, 0.3, 300), [2.0, 1.0])):
        for p in (0.2, 0.79, 1.0, 1.3, 3.0):
            assert abs(pow_pos(x, p) - x**p) <= 1e-14 * x**p


def test_visit_order_recognises_a_sorted_grid_and_sorts_anything_else():
    # the order the compiled solver visits points in: the two lexsorts of before, by hand
    nb = pytest.importorskip("terramech.wheel._wong_reece_numba")

    def by_sorting(t, c):
        if np.unique(c).size >= np.unique(t).size:
            return np.lexsort((c, t))  # slip-fastest
        return np.lexsort((t, c))

    rng = np.random.default_rng(0)
    for loads, slips in ((20, 1000), (1000, 20), (5, 5), (1, 7), (7, 1), (3, 4), (1, 1)):
        t = np.repeat(np.arange(loads, dtype=float), slips)
        c = np.tile(np.arange(slips, dtype=float), loads)
        shuffle = rng.permutation(t.size)
        for tt, cc in (
            (t, c),
            (np.sort(t), c[np.argsort(t, kind="stable")]),
            (t[shuffle], c[shuffle]),
        ):
            np.testing.assert_array_equal(nb._visit_order(tt, cc), by_sorting(tt, cc))
        tt, cc = (
            np.tile(np.arange(loads, dtype=float), slips),
            np.repeat(np.arange(slips, dtype=float), loads),
        )
        np.testing.assert_array_equal(nb._visit_order(tt, cc), by_sorting(tt, cc))
