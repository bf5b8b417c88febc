"""Separation: a material point's volume ratio is held at MAX_VOLUME_RATIO (every solver).

A block under no gravity is given a uniform expansion ``v = a (x - c)``; APIC carries an
affine field exactly, so every particle sees ``det(I + a dt I)`` while the soil is
stress-free. In tension the cohesionless cone goes to its apex (no stress) and the cap to its
shear surface (a few tens of Pa, which slows the block's edge), and the block flies apart.
Without the limit ``J`` would pass 2 within the run; with it every particle ends at ``J = 2``
exactly, and the identity ``ln J = ln J_e - eps_v^p`` still holds to round-off (so
``eps_v^p`` is about ``-ln 2``, the elastic part being small): the opening cut off is not
kept as dilation. The block still spans more than its particles' volume (the void between
them).
"""

import numpy as np
import pytest

from terramech.continuum import DruckerPrager, DruckerPragerCap, ReferenceMPM
from terramech.continuum.constitutive import MAX_VOLUME_RATIO, limit_volume_ratio
from terramech.continuum.mpm3d import ReferenceMPM3D

RHO = 1255.0
RATE = 20.0  # expansion rate a [1/s]
STEPS = 60

SOILS = {
    "drucker-prager": DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.3, friction_angle=30.0),
    "cap": DruckerPragerCap(
        youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=48.81, cohesion=0.0,
        cap_eccentricity=0.4, transition=0.01, hardening_strain=[-0.5, 0.0, 0.1],
        hardening_pressure=[100.0, 500.0, 10e3],
    ),
}  # fmt: skip


def test_limit_volume_ratio_holds_j_and_gives_the_opening():
    J, opening = limit_volume_ratio([0.5, 1.0, 2.0, 3.0, 8.0])
    np.testing.assert_array_equal(J, [0.5, 1.0, 2.0, 2.0, 2.0])
    np.testing.assert_allclose(opening, [0.0, 0.0, 0.0, np.log(1.5), np.log(4.0)], rtol=1e-15)
    assert MAX_VOLUME_RATIO == 2.0


def _expanding(cls, soil, dim):
    if dim == 2:
        sim = cls(soil, density=RHO, box=(0.4, 0.4), dx=0.025, soil_size=(0.1, 0.1),
                  gravity=0.0)  # fmt: skip
    else:
        sim = cls(soil, density=RHO, box=(0.4, 0.4, 0.4), dx=0.05, soil_size=(0.1, 0.1, 0.1),
                  gravity=0.0, symmetry=False)  # fmt: skip
    sim.x = sim.x + 0.15  # off the floor and the walls, in the middle of the box
    centre = sim.x.mean(axis=0)
    sim.v = RATE * (sim.x - centre)
    sim.C = np.tile(RATE * np.eye(dim), (sim.x.shape[0], 1, 1))
    return sim


def _check_separated(sim, dim, x_start):
    free = (1.0 + RATE * sim.dt) ** (dim * STEPS)
    assert free > 2.5  # without the limit J would be well past it
    np.testing.assert_array_equal(sim.J, MAX_VOLUME_RATIO)
    # ln J = ln J_e - eps_v^p holds exactly: the opening cut off left eps_v^p with J
    je = np.linalg.det(sim.Fe) * (sim.fe_zz if dim == 2 else 1.0)
    np.testing.assert_allclose(sim.eps_vp, np.log(je) - np.log(MAX_VOLUME_RATIO), atol=1e-12)
    assert np.abs(np.log(je)).max() < 1e-3  # nearly all of it plastic: eps_v^p about -ln 2
    assert np.abs(sim.sigma).max() < 100.0  # flying apart nearly stress-free
    # the positions still follow the expansion: the block spans more than its particles'
    # volume, and the rest is void between them
    grown = np.ptp(sim.x, axis=0) / np.ptp(x_start, axis=0)
    assert grown.prod() > 1.2 * MAX_VOLUME_RATIO


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kind", sorted(SOILS))
def test_a_block_flying_apart_keeps_j_at_the_limit(kind, dim):
    sim = _expanding(ReferenceMPM if dim == 2 else ReferenceMPM3D, SOILS[kind], dim)
    x_start = sim.x.copy()
    for _ in range(STEPS):
        sim.step()
    _check_separated(sim, dim, x_start)
    if dim == 2:
        assert sim.total_mass() == pytest.approx(sim.mass.sum(), rel=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_warp_separates_as_the_reference(dim):
    pytest.importorskip("warp")
    from terramech.continuum.fast import WarpMPM
    from terramech.continuum.fast3d import WarpMPM3D

    cls, fast_cls = (ReferenceMPM, WarpMPM) if dim == 2 else (ReferenceMPM3D, WarpMPM3D)
    ref = _expanding(cls, SOILS["cap"], dim)
    x_start = ref.x.copy()
    fast = fast_cls(_expanding(cls, SOILS["cap"], dim), threads=2)
    for _ in range(STEPS):
        ref.step()
        fast.step()
    fast.close()
    _check_separated(fast, dim, x_start)
    assert np.abs(fast.J - ref.J).max() < 1e-11
    assert np.abs(fast.eps_vp - ref.eps_vp).max() < 1e-11
    assert np.abs(fast.x - ref.x).max() < 1e-11 * ref.dx
