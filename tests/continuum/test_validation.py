"""Validation of the 2D MPM against Prandtl: a rigid strip footing on Drucker-Prager soil.

Strip footing (numpy reference MPM, half model, weightless soil): a rigid strip B = 1 m pushed
into a plane-strain Drucker-Prager soil matched to Mohr-Coulomb with
``plane_strain_drucker_prager`` (psi = 0), at 0.003 times the soil's P-wave speed
(quasi-static); the limit pressure is the mean of the load-penetration curve over
0.05 B < delta <= 0.2 B (the plateau), compared with Prandtl-Reissner ``c N_c`` within the
issue's 15 %. Coarse grids (B/dx = 5) are in the default suite, finer ones are ``slow``. The
rolling wheel at the seed's scale (force balance, grids, rate) is in ``test_seed_case.py``.
"""

from functools import cache

import numpy as np
import pytest

from terramech.continuum import DruckerPrager, update_stress
from terramech.continuum.footing import (
    RollerWalls,
    prandtl_bearing_capacity,
    prandtl_reissner_factors,
    simulate_footing,
)
from terramech.continuum.plane_strain import plane_strain_drucker_prager
from terramech.errors import ParameterError

C, RHO, NU = 10e3, 1600.0, 0.3
TRESCA_BETA = 1e-6  # DruckerPrager needs beta > 0: phi = 6e-7 deg, N_c changes by ~1e-7


def _soil(phi, E):
    beta, d = plane_strain_drucker_prager(phi, C)
    return DruckerPrager(
        youngs_modulus=E,
        poisson_ratio=NU,
        friction_angle=max(float(beta), TRESCA_BETA),
        cohesion=float(d),
    )


def _footing(phi, n_b, *, E, half_width, depth, interface="rough"):
    """Footing run at B/dx = n_b, speed 0.003 c_p, to 0.2 B; returns (run, q / q_u)."""
    # one cache key per run however it is called (interface given or defaulted): the finer
    # grids' rough B/dx 9 and 17 runs are the grid convergence's, run once
    return _footing_run(phi, n_b, E, half_width, depth, interface)


@cache
def _footing_run(phi, n_b, E, half_width, depth, interface):
    soil = _soil(phi, E)
    cp = np.sqrt((soil.bulk_modulus + 4.0 / 3.0 * soil.shear_modulus) / RHO)
    run = simulate_footing(
        soil,
        density=RHO,
        width=1.0,
        dx=1.0 / n_b,
        penetration=0.2,
        speed=0.003 * cp,
        half_width=half_width,
        depth=depth,
        interface=interface,
    )
    qu = float(prandtl_bearing_capacity(C, friction_angle=phi))
    return run, run.mean_pressure((0.05, 0.2)) / qu


# Tresca (phi = 0): E/c = 500; the Prandtl mechanism reaches 1.5 B from the centre line and
# 0.7 B deep, the box is 2.5 B x 1.5 B (half model)
TRESCA = {"E": 5e6, "half_width": 2.5, "depth": 1.5}
# phi = 20 deg: E/c = 2000 (q_u is 2.9 times higher); the log-spiral mechanism reaches 3.0 B
# from the centre line, the box is 4 B x 3 B (a 3 B x 2 B box gives 0.81 q_u at B/5)
FRICTIONAL = {"E": 20e6, "half_width": 4.0, "depth": 3.0}


def _tau_over_strength(phi, steps=400):
    """Plane-strain stress path (confine, then isochoric shear); tau / (c cos phi + s sin phi)."""
    m = _soil(phi, 5e6)
    Fe, zz, J, evp = np.eye(2)[None], np.ones(1), np.ones(1), np.zeros(1)
    out = []
    for k in range(steps):
        a = -0.002 if k < 20 else 0.002
        d = np.diag([np.exp(a), np.exp(-0.002)])
        J = J * np.linalg.det(d)
        Fe, s, zz, r = update_stress(m, d @ Fe, J, evp, zz)
        evp = r.eps_vp
        sig = s[0]
        tau = np.hypot((sig[0, 0] - sig[1, 1]) / 2, sig[0, 1])
        mean = -(sig[0, 0] + sig[1, 1]) / 2
        ph = np.radians(phi)
        out.append(tau / (C * np.cos(ph) + mean * np.sin(ph)))
    return np.array(out)


def test_plane_strain_drucker_prager_fails_like_mohr_coulomb():
    # the (beta, d) match: at steady plane-strain failure tau_max = c cos(phi) + s sin(phi)
    for phi in (0.0, 20.0):
        ratio = _tau_over_strength(phi)
        assert ratio[-1] == pytest.approx(1.0, rel=1e-3)
        assert ratio[-1] == pytest.approx(ratio[-50], rel=1e-6)  # a plateau
    beta, d = plane_strain_drucker_prager(20.0, C)
    assert np.tan(np.radians(beta)) == pytest.approx(np.sqrt(3) * np.sin(np.radians(20.0)))
    assert d == pytest.approx(np.sqrt(3) * C * np.cos(np.radians(20.0)))
    # associated flow is the classical Drucker & Prager (1952) match
    ba, da = plane_strain_drucker_prager(20.0, C, flow="associated")
    t = np.tan(np.radians(20.0))
    assert np.tan(np.radians(ba)) == pytest.approx(3 * t / np.sqrt(3 + 4 * t * t))
    assert da == pytest.approx(3 * C / np.sqrt(3 + 4 * t * t))
    with pytest.raises(ParameterError, match="friction_angle"):
        plane_strain_drucker_prager(-1.0, C)


def test_prandtl_reissner_factors():
    nc, nq = prandtl_reissner_factors([0.0, 20.0, 30.0])
    # textbook values (e.g. Vesic 1973, Table 1): 5.14, 14.83, 30.14 and 1, 6.40, 18.40
    assert nc == pytest.approx([2 + np.pi, 14.835, 30.140], abs=2e-3)
    assert nq == pytest.approx([1.0, 6.399, 18.401], abs=2e-3)
    assert float(prandtl_bearing_capacity(C, friction_angle=20.0, surcharge=1e3)) == (
        pytest.approx(C * 14.835 + 1e3 * 6.399, rel=1e-4)
    )
    with pytest.raises(ParameterError, match="cohesion"):
        prandtl_bearing_capacity(-1.0, friction_angle=0.0)


@pytest.fixture(scope="module")
def tresca_coarse():
    return _footing(0.0, 5, **TRESCA)


def test_strip_footing_tresca_against_prandtl(tresca_coarse):
    run, ratio = tresca_coarse
    # issue 7: within 15 % of Prandtl's (2 + pi) c; measured 1.023 at B/dx = 5 (rough base)
    assert ratio == pytest.approx(1.0, rel=0.15)
    assert ratio == pytest.approx(1.023, abs=0.01)  # regression pin of our value
    # the curve has a plateau: the two halves of the reading window agree within 3 %
    lo, hi = run.mean_pressure((0.05, 0.125)), run.mean_pressure((0.125, 0.2))
    assert hi == pytest.approx(lo, rel=0.03)
    # the load builds up: well below the limit over the first 0.01 B of penetration
    qu = float(prandtl_bearing_capacity(C, friction_angle=0.0))
    assert run.mean_pressure((0.0, 0.01)) < 0.8 * qu


def test_strip_footing_equilibrium(tresca_coarse):
    run, _ = tresca_coarse
    h = run.history
    w = (h["penetration"] > 0.05) & (h["penetration"] <= 0.2)
    # weightless soil: the floor (roller + wall impulses) carries the footing's force
    assert h["floor_force"][w].mean() == pytest.approx(h["force_y"][w].mean(), rel=0.01)
    # the rough base's horizontal force is the symmetry plane's business: small
    assert abs(h["force_x"][w].mean()) < 0.2 * h["force_y"][w].mean()
    assert run.sim.total_mass() == pytest.approx(RHO * 2.6 * 1.6, rel=1e-12)


def test_strip_footing_frictional_against_prandtl_reissner():
    # phi = 20 deg, c = 10 kPa, weightless: q_u = c N_c = 148.4 kPa (N_gamma not involved)
    _, ratio = _footing(20.0, 5, **FRICTIONAL)
    # measured 0.988 at B/dx = 5 (0.967-1.032 for boxes 4x3, 4x4, 6x3 B); within 15 %
    assert ratio == pytest.approx(1.0, rel=0.15)
    assert ratio == pytest.approx(0.988, abs=0.015)


def test_footing_input_checks():
    soil = _soil(0.0, 5e6)
    with pytest.raises(ParameterError, match="whole number plus 1/2"):
        simulate_footing(
            soil,
            density=RHO,
            width=1.0,
            dx=0.1,
            penetration=0.1,
            speed=0.2,
            half_width=2.0,
            depth=1.0,
        )
    with pytest.raises(ParameterError, match="half_width"):
        simulate_footing(
            soil,
            density=RHO,
            width=1.0,
            dx=0.2,
            penetration=0.1,
            speed=0.2,
            half_width=0.4,
            depth=1.0,
        )
    with pytest.raises(ParameterError, match="faces"):
        RollerWalls(("top",))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("phi", "n_b", "interface", "measured"),
    [
        (0.0, 5, "smooth", 1.016),
        (0.0, 9, "rough", 1.016),
        (0.0, 9, "smooth", 1.005),
        (0.0, 17, "rough", 1.009),
        (20.0, 9, "rough", 0.983),
    ],
)
def test_strip_footing_finer_grids(phi, n_b, interface, measured):
    _, ratio = _footing(phi, n_b, interface=interface, **(FRICTIONAL if phi else TRESCA))
    assert ratio == pytest.approx(1.0, rel=0.15)
    assert ratio == pytest.approx(measured, abs=0.01)


@pytest.mark.slow
def test_strip_footing_grid_convergence():
    # Tresca, rough base, B/dx = 5, 9, 17: the error against Prandtl falls with dx
    # (measured +2.3 %, +1.6 %, +0.9 %: observed order 0.7-0.9 in dx)
    err = [abs(_footing(0.0, n, **TRESCA)[1] - 1.0) for n in (5, 9, 17)]
    assert err[0] > err[1] > err[2]
    assert err[2] < 0.02
