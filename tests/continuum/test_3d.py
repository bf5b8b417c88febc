"""The 3D half-domain MPM and the 3D wheel with side faces (numpy reference, Warp port).

Fast cases on coarse grids: a 3D return against the 2D one and the SVD path, conservation, a
closed-form elastic column, the symmetry plane against the full domain, a small half wheel
(R 0.2 m, b 0.25 m, dx 50 mm) at rest and rolling, frictionless, and the Warp kernels against
the reference step for step, for both soil models (the cap: every particle's surface the
reference's in every step). One slow test: the seed's case at dx 28 mm on Warp.
"""

import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from terramech import TractionCurve
from terramech.continuum import (
    DruckerPrager,
    DruckerPragerCap,
    invariants,
    material_model,
    mohr_coulomb_friction_angle,
    update_stress,
)
from terramech.continuum import wheel3d as wheel3d_module
from terramech.continuum.constitutive import APEX, CAP, ELASTIC, SHEAR, TENSION, TRANSITION
from terramech.continuum.mpm3d import ReferenceMPM3D, elastic_update
from terramech.continuum.wheel import SteadyStateWarning
from terramech.continuum.wheel3d import (
    HISTORY_UNITS_3D,
    RigidWheel3D,
    simulate_wheel_3d,
    wheel_traction_curve_3d,
)
from terramech.errors import ParameterError, TerramechError

RHO, G = 1255.0, 9.81


# ------------------------------------------------------------------ constitutive, in 3D
@pytest.mark.parametrize("kind", ["drucker-prager", "cap"])
def test_3d_return_equals_the_svd_path_and_plane_strain_is_its_special_case(kind):
    soil = material_model("norfolk-sandy-loam", kind=kind)
    rng = np.random.default_rng(3)
    F = np.eye(3) + rng.normal(0.0, 0.1, (40, 3, 3))
    J = np.linalg.det(F)
    e0 = rng.uniform(0.0, 0.05, 40)
    Fe, sigma, res = elastic_update(soil, F, J, e0)
    Fe_s, sigma_s, _, res_s = update_stress(soil, F, J, e0)
    assert len(set(res.surface.tolist())) > 1  # elastic and plastic points
    scale = np.abs(sigma_s).max()
    assert np.abs(sigma - sigma_s).max() < 1e-9 * scale
    assert np.abs(Fe - Fe_s).max() < 1e-9
    np.testing.assert_array_equal(res.surface, res_s.surface)
    # plane strain: a 3D gradient with no out-of-plane shear and a given F_zz is the 2D update
    F[:, 2, :2] = F[:, :2, 2] = 0.0
    fzz = F[:, 2, 2].copy()
    J = np.linalg.det(F)
    _, sigma3, res3 = elastic_update(soil, F, J, e0)
    _, sigma2, _, res2 = update_stress(soil, F[:, :2, :2], J, e0, fzz)
    assert np.abs(sigma3[:, :2, :2] - sigma2).max() < 1e-9 * scale
    assert np.abs(sigma3[:, 2, 2] - res2.stress[:, 2]).max() < 1e-9 * scale
    np.testing.assert_allclose(res3.eps_vp, res2.eps_vp, rtol=0, atol=1e-12)


# ------------------------------------------------------------------ the 3D MPM
def _exact_column(M, H, Z):
    """Laterally confined Hencky column: M ln(l) / l = -rho g (H - Z); settlement above Z."""
    z = np.linspace(0.0, H, 4001)
    P = -RHO * G * (H - z)
    lam = np.ones_like(z)
    for _ in range(50):
        lam -= (M * np.log(lam) / lam - P) / (M * (1.0 - np.log(lam)) / lam**2)
    strain = np.concatenate([[0.0], np.cumsum(0.5 * (2 - lam[1:] - lam[:-1]) * np.diff(z))])
    return np.interp(Z, z, strain)


def test_oedometric_column_under_gravity_matches_closed_form():
    # a column 2 x 10 x 2 cells against slip walls and the symmetry plane: laterally confined
    soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.3, friction_angle=85.0)
    H, dx = 0.3, 0.03
    sim = ReferenceMPM3D(
        soil, density=RHO, box=(0.06, H + 0.05, 0.06), dx=dx, soil_size=(0.06, H, 0.06),
        damping=60.0,
    )  # fmt: skip
    sim.run(0.3)
    assert np.abs(sim.v).max() < 1e-3  # at rest
    M = soil.bulk_modulus + 4.0 / 3.0 * soil.shear_modulus
    Y = sim.x0[:, 1] - sim.lo
    err = (sim.sigma[:, 1, 1] + RHO * G * (H - Y)) / (RHO * G * H)
    # cell means (the two particle layers of a cell alternate by +-1 %, the usual MPM
    # stress ripple): measured within 0.23 % above the two cells at the floor
    cell = np.floor(Y / dx).astype(int)
    means = np.array([err[cell == c].mean() for c in range(2, cell.max() + 1)])
    assert np.abs(means).max() < 0.01
    # lateral stress K0 = nu / (1 - nu) in both horizontal directions (measured 1e-4)
    K0 = soil.poisson_ratio / (1.0 - soil.poisson_ratio)
    mid = (Y > 0.2 * H) & (Y < 0.9 * H)
    for a in (0, 2):
        ratio = np.median(sim.sigma[mid, a, a] / sim.sigma[mid, 1, 1])
        assert ratio == pytest.approx(K0, rel=0.005)
    assert np.abs(sim.sigma[:, 0, 1]).max() < 1e-9 * RHO * G * H
    # settlement of the top: measured +3.4 % at H/dx = 10 (+2.9 % at 12, +2.2 % at 15)
    top = H - sim.dx / 2 < Y
    settle = -sim.displacement()[top, 1].mean()
    assert settle == pytest.approx(float(_exact_column(M, H, Y[top].mean())), rel=0.05)


def test_mass_is_conserved_and_weights_partition_unity():
    soil = material_model("norfolk-sandy-loam")  # the cap model, geostatic start
    sim = ReferenceMPM3D(
        soil, density=RHO, box=(0.3, 0.3, 0.2), dx=0.05, soil_size=(0.3, 0.2, 0.2), k0=0.34
    )
    m0 = sim.total_mass()
    assert m0 == pytest.approx(RHO * 0.3 * 0.2 * 0.2, rel=1e-12)
    sim.run(0.01)
    _, _, w = sim._weights()
    np.testing.assert_allclose(w.sum(axis=1), 1.0, rtol=1e-14)
    assert sim.total_mass() == m0
    assert sim.grid_mass == pytest.approx(m0, rel=1e-12)  # plane nodes count half
    assert np.all(sim.J > 0)
    assert sim.wall_force[1] == pytest.approx(m0 * G, rel=0.05)  # the floor carries it


def test_momentum_of_a_free_body_is_conserved():
    soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.25, friction_angle=40.0)
    sim = ReferenceMPM3D(
        soil, density=RHO, box=(0.8, 0.8, 0.8), dx=0.05, soil_size=(0.15, 0.15, 0.15),
        gravity=0.0, symmetry=False,
    )  # fmt: skip
    sim.x += 0.3  # away from the walls
    sim.x0 = sim.x.copy()
    rng = np.random.default_rng(0)
    sim.v = np.array([0.3, -0.2, 0.1]) + rng.normal(0.0, 0.05, sim.v.shape)
    p0 = sim.momentum()
    for _ in range(60):
        sim.step()
    np.testing.assert_allclose(sim.momentum(), p0, rtol=1e-12, atol=1e-12 * np.abs(p0).max())
    assert np.abs(sim.wall_force).max() == 0.0


class _PlaneSpy:
    """A body that records the grid velocities on the symmetry plane (before the walls)."""

    def __init__(self):
        self.vz = []

    def contact(self, sim, gm, gv, nodes):
        on_plane = (sim.node_weight == 0.5) & (gm > 0)
        self.vz.append(np.abs(gv[on_plane, 2]).max())


def test_half_domain_equals_the_symmetric_full_domain():
    # a cohesionless block slumps: half of it against the plane, and the whole in a box twice
    # as wide; every particle of the half is its full-domain twin to round-off
    soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.3, friction_angle=30.0)
    kw = dict(density=RHO, dx=0.025)
    half = ReferenceMPM3D(soil, box=(0.3, 0.15, 0.2), soil_size=(0.1, 0.1, 0.1), **kw)
    full = ReferenceMPM3D(soil, box=(0.3, 0.15, 0.4), soil_size=(0.1, 0.1, 0.2), symmetry=False,
                          **kw)  # fmt: skip
    full.x[:, 2] += 0.1  # centred on the plane z = lo + 0.2
    full.x0 = full.x.copy()
    spy = _PlaneSpy()
    half.bodies.append(spy)
    for _ in range(100):
        half.step()
        full.step()
    assert max(spy.vz) == 0.0  # the fold leaves no normal momentum on the plane
    assert half.x[:, 2].min() > half.lo  # nothing crosses it
    mirror = full.x[:, 2] > half.lo + 0.2
    twin = np.lexsort((full.x0[mirror] - [0.0, 0.0, 0.2]).T)
    order = np.lexsort(half.x0.T)
    xf = full.x[mirror][twin] - [0.0, 0.0, 0.2]
    assert np.abs(half.x0[order] - (full.x0[mirror][twin] - [0.0, 0.0, 0.2])).max() < 1e-12
    assert np.abs(half.displacement()[:, 2]).max() > 0.25 * half.dx  # it spread across
    assert np.count_nonzero(half.eps_qp > 1e-3) > half.n_particles // 4
    # measured 5e-14 dx and 2.5e-12 of the largest stress (200 steps of a taller block)
    assert np.abs(half.x[order] - xf).max() < 1e-11 * half.dx
    scale = np.abs(half.sigma).max()
    assert np.abs(half.sigma[order] - full.sigma[mirror][twin]).max() < 1e-10 * scale
    np.testing.assert_allclose(2 * half.wall_force[:2], full.wall_force[:2], rtol=1e-10)
    assert half.total_mass() * 2 == pytest.approx(full.total_mass(), rel=1e-14)


def test_refuses_bad_input():
    soil = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
    with pytest.raises(ParameterError, match="3 lengths"):
        ReferenceMPM3D(soil, density=RHO, box=(0.2, 0.2), dx=0.05, soil_size=(0.2, 0.1, 0.1))
    with pytest.raises(ParameterError, match="fit"):
        ReferenceMPM3D(soil, density=RHO, box=(0.2, 0.2, 0.1), dx=0.05,
                       soil_size=(0.2, 0.1, 0.2))  # fmt: skip
    with pytest.raises(ParameterError, match="walls"):
        ReferenceMPM3D(soil, density=RHO, box=(0.2, 0.2, 0.2), dx=0.05,
                       soil_size=(0.2, 0.1, 0.2), walls="rough")  # fmt: skip


# ------------------------------------------------------------------ the half wheel
LOAD, R, WIDTH = 600.0, 0.2, 0.25
CASE = {
    "load": LOAD, "kind": "drucker-prager", "radius": R, "width": WIDTH, "speed": 0.5,
    "dx": 0.05, "bed": (0.6, 0.15), "side_margin": 0.1, "headroom": 0.1, "start": 0.25,
    "roll_distance": 0.12, "mass": 10.0, "settle_time": 0.02, "load_time": 0.15,
    "hold_time": 0.14, "speed_time": 0.05, "load_damping": 20.0,
}  # fmt: skip
# CASE: a light wheel (10 kg) settles within the hold; 1296 particles, 484 steps.
# SHORT: quick ramps and roll (202 steps), for the frictionless and the Warp runs.
SHORT = {
    **CASE, "speed": 1.0, "roll_distance": 0.1, "load_time": 0.08, "hold_time": 0.02,
    "speed_time": 0.03,
}  # fmt: skip


@pytest.fixture(scope="module")
def driven():
    return simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, **CASE)


@pytest.fixture(scope="module")
def frictionless():
    """The frictionless short run, through wheel_traction_curve_3d (the run kept)."""
    runs = []

    def keep(*args, **kwargs):
        runs.append(simulate_wheel_3d(*args, **kwargs))
        return runs[-1]

    with pytest.MonkeyPatch.context() as mp, warnings.catch_warnings():
        warnings.simplefilter("ignore", SteadyStateWarning)  # a short roll: no steady state
        mp.setattr(wheel3d_module, "simulate_wheel_3d", keep)
        opts = {k: v for k, v in SHORT.items() if k != "load"}
        curve = wheel_traction_curve_3d("norfolk-sandy-loam", load=LOAD, slips=[0.3],
                                        friction=0.0, **opts)  # fmt: skip
    return curve, runs[0]


def _hold(run):
    t = run.history["time"]
    p = run.parameters["schedule"]
    end = p[0] + p[1] + p[2]
    return (t > end - 0.5 * p[2]) & (t <= end)


def test_resting_half_wheel_carries_half_the_load(driven):
    h = driven.history
    hold = _hold(driven)
    assert np.all(h["speed"][hold] == 0.0)
    assert np.all(h["load"][hold] == LOAD / 2)  # the half wheel's share
    fy = h["vertical_force"][hold].mean()
    # measured 301.0 N against 300 N (+0.3 %) over the second half of the hold
    assert fy == pytest.approx(LOAD / 2, rel=0.03)
    # the floor carries the half domain's soil and the half wheel (an independent impulse
    # sum; measured -0.9 %: the soil still rings a little)
    weight = driven.sim.total_mass() * G
    assert h["floor_force"][hold].mean() == pytest.approx(weight + LOAD / 2, rel=0.03)


def test_rolling_half_wheel_drives_at_positive_slip(driven):
    st = driven.steady_state(window="second-half")
    nt, sem = st["net_traction"]
    assert nt - 3 * sem > 0  # measured 31.9 +- 1.5 N at s = 0.3 (half wheel)
    assert st["torque"][0] > 0 and st["tangential_forward"][0] > 0.1 * LOAD / 2
    assert st["vertical_force"][0] == pytest.approx(LOAD / 2, rel=0.05)
    # Coulomb at every contact node: friction at most mu times the normal force
    nodes = driven.wheel.nodes
    fn = np.linalg.norm(nodes["normal"], axis=1)
    ft = np.linalg.norm(nodes["tangential"], axis=1)
    assert fn.size > 3 and np.all(ft <= 0.4 * fn * (1 + 1e-12))
    assert set(driven.history) == set(HISTORY_UNITS_3D)
    assert driven.parameters["dimension"] == 3
    # the rim's circumferential distributions integrate to the rim's share of the histories
    h = driven.history
    d = driven.distributions((driven.roll_start, h["time"][-1]))
    sel = (h["time"] >= d.window[0]) & (h["time"] <= d.window[1])
    rim_x = h["normal_x"] + h["tangential_x"] - h["side_tangential_x"]
    assert d.width == WIDTH / 2 and sel.sum() == d.steps
    assert d.horizontal_forces()["net_traction"] == pytest.approx(rim_x[sel].mean(), rel=1e-9)


def test_side_face_carries_a_normal_force_once_the_wheel_sinks(driven):
    h = driven.history
    t = h["time"]
    early = (t < 0.06) & (h["sinkage"] > 0)  # first contact, before the load builds up
    assert np.abs(h["normal_z"][early]).max() < 1e-3 * LOAD
    roll = t > driven.roll_start  # sunk 38 mm (0.76 dx): a few face nodes, a small force
    assert h["side_contact_nodes"][roll].mean() >= 1
    assert h["normal_z"][roll].mean() < 0  # the soil beside the wheel pushes it to the plane
    assert np.all(driven.wheel.nodes["normal"][:, 2] <= 0.0)


def test_side_face_of_a_sunk_wheel_carries_the_lateral_earth_pressure():
    # a fixed half wheel sunk to its axle (R 0.15 m, b/2 0.1 m, dx 50 mm) in a geostatic bed
    # (K0 = 0.34) with its cavity carved out: the soil beside it leans on the face
    soil = material_model("norfolk-sandy-loam", kind="drucker-prager")
    R_, b, H = 0.15, 0.2, 0.2
    sim = ReferenceMPM3D(soil, density=RHO, box=(0.45, H + 0.1, b / 2 + 0.1), dx=0.05,
                         soil_size=(0.45, H, b / 2 + 0.1), k0=0.34, damping=20.0)  # fmt: skip
    axle = np.array([sim.lo + 0.225, sim.lo + H])
    r = np.hypot(*(sim.x[:, :2] - axle).T)
    sim.keep_particles(~((r < R_) & (sim.x[:, 2] < sim.lo + b / 2)))
    wheel = RigidWheel3D(radius=R_, width=b, load=0.0, slip=0.0, speed=0.0, friction=0.4,
                         center=tuple(axle), surface=sim.lo + H, mass=1e12, plane=sim.lo,
                         settle_time=0.0, load_time=0.0, speed_time=0.0)  # fmt: skip
    sim.bodies.append(wheel)
    sim.run(0.1)
    h = wheel.history()
    assert np.all(h["side_contact_nodes"] > 0)
    fz = -h["normal_z"][-25:].mean()
    # the at-rest lateral pressure on the submerged half disc is K0 rho g int(depth dA),
    # int(depth dA) = 2 R^3 / 3; the grid contact acts about dx inside the face, so the soil
    # relaxes into that gap: measured 0.38 of it at R/dx = 3 (0.63 at R/dx = 6; 0.005 with
    # the nodes strictly inside the face, which then lies on a node plane here); claimed
    # more than a quarter of it and less than the passive pressure
    at_rest = 0.34 * RHO * G * 2 * R_**3 / 3
    phi = np.radians(float(mohr_coulomb_friction_angle(59.41)))
    kp = (1 + np.sin(phi)) / (1 - np.sin(phi))
    assert 0.25 * at_rest < fz < kp / 0.34 * at_rest
    # the soil stays out of the wheel (within the contact's reach, dx)
    r = np.hypot(*(sim.x[:, :2] - wheel.c).T)
    assert not np.any((r < R_ - sim.dx) & (sim.x[:, 2] < wheel.face - sim.dx))


def test_mass_and_contact_with_the_wheel(driven):
    sim = driven.sim
    m0 = RHO * 0.6 * 0.15 * round((WIDTH / 2 + 0.1) / 0.025) * 0.025
    assert sim.total_mass() == pytest.approx(m0, rel=1e-12)
    assert sim.grid_mass == pytest.approx(m0, rel=1e-10)
    # the soil stays outside the half wheel within the grid contact's reach (dx)
    c = driven.wheel.c
    r = np.hypot(*(sim.x[:, :2] - c).T)
    inside = (r < R - sim.dx) & (sim.x[:, 2] < driven.wheel.face - sim.dx)
    assert not np.any(inside)


@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.SteadyStateWarning")
def test_frictionless_wheel_has_no_torque_and_the_curve_doubles(frictionless):
    curve, run = frictionless
    h = run.history
    assert np.count_nonzero(h["contact_nodes"]) > 100 and h["sinkage"].max() > 0.01
    assert np.max(np.abs(h["torque"])) < 1e-9 * LOAD * R  # measured 3.6e-15 N m
    assert np.max(np.abs(h["tangential_x"])) < 1e-9 * LOAD
    # the whole wheel is twice the half (measured NT -94 N for the half: resistance only)
    st = run.steady_state()
    assert isinstance(curve, TractionCurve) and curve.model == "continuum-3d"
    assert curve.net_traction[0] == pytest.approx(2 * st["net_traction"][0], rel=1e-12)
    assert curve.extras["vertical_force"][0] == pytest.approx(2 * st["vertical_force"][0])
    assert curve.net_traction[0] < 0  # motion resistance only
    assert curve.sinkage[0] == st["sinkage"][0]
    np.testing.assert_allclose(
        curve.net_traction + curve.motion_resistance, curve.gross_traction, atol=1e-9 * LOAD
    )


def test_wheel_input_checks():
    with pytest.raises(ParameterError, match="solver"):
        simulate_wheel_3d("norfolk-sandy-loam", slip=0.2, solver="taichi", **SHORT)
    with pytest.raises(ParameterError, match="too short"):
        simulate_wheel_3d("norfolk-sandy-loam", slip=0.2, **{**SHORT, "roll_distance": 5.0})
    w = RigidWheel3D(radius=0.3, width=0.2, load=100.0, slip=0.1, speed=0.1, friction=0.4,
                     center=(0.5, 0.5), surface=0.3)  # fmt: skip
    sim2d_nodes = np.zeros((4, 2))
    with pytest.raises(ParameterError, match="3D"):
        w.contact(None, np.ones(4), np.zeros((4, 2)), sim2d_nodes)


# ------------------------------------------------------------------ Warp against the reference
# Both do the same float64 arithmetic in another order (grid sums, Jacobi rotations in place of
# LAPACK's eigh), so they differ by round-off: measured after 200 steps, positions 1.6e-13 dx,
# velocities 6e-14 of the largest speed, stresses 2.5e-12 of the largest stress, J, F_e and
# plastic strains 1e-13; wheel histories 2e-12 of their largest value. Claimed: 1e-11 dx,
# 1e-10, 1e-11, and 1e-10 for the histories (a margin of about 50).
def _compare(ref, fast):
    scale_v = max(np.abs(ref.v).max(), 1e-12)
    scale_s = np.abs(ref.sigma).max()
    assert np.abs(fast.x - ref.x).max() < 1e-11 * ref.dx
    assert np.abs(fast.v - ref.v).max() < 1e-10 * scale_v
    assert np.abs(fast.sigma - ref.sigma).max() < 1e-10 * scale_s
    assert np.abs(fast.J - ref.J).max() < 1e-11
    assert np.abs(fast.eps_vp - ref.eps_vp).max() < 1e-11
    assert np.abs(fast.eps_qp - ref.eps_qp).max() < 1e-11
    assert np.abs(fast.Fe - ref.Fe).max() < 1e-11
    np.testing.assert_allclose(fast.wall_force, ref.wall_force, rtol=1e-9, atol=1e-9)
    assert fast.grid_mass == pytest.approx(ref.grid_mass, rel=1e-12)


def _spy(monkeypatch):
    """Record the reference's return-mapping surfaces: ``seen`` (all codes reached) and
    ``last`` (each particle's code in the latest step)."""
    from terramech.continuum import mpm3d

    out = {"seen": set(), "last": None}
    real = mpm3d.elastic_update

    def spy(*args, **kwargs):
        res = real(*args, **kwargs)
        out["seen"].update(np.unique(res[2].surface).tolist())
        out["last"] = res[2].surface.copy()
        return res

    monkeypatch.setattr(mpm3d, "elastic_update", spy)
    return out


def _same_surfaces(ref_codes, fast) -> None:
    """Every particle's return in Warp ended on the reference's surface."""
    np.testing.assert_array_equal(fast.surface, ref_codes)


def test_warp_slump_on_the_half_domain_matches_the_reference(monkeypatch):
    pytest.importorskip("warp")
    from terramech.continuum.fast3d import WarpMPM3D

    soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.3, friction_angle=30.0)
    kw = dict(density=RHO, box=(0.3, 0.15, 0.2), dx=0.025, soil_size=(0.1, 0.1, 0.1))
    ref = ReferenceMPM3D(soil, **kw)
    fast = WarpMPM3D(ReferenceMPM3D(soil, **kw), threads=2)
    spy = _spy(monkeypatch)
    for _ in range(100):
        ref.step()
        fast.step()
        _same_surfaces(spy["last"], fast)
    fast.close()
    assert {ELASTIC, SHEAR, APEX} <= spy["seen"]
    _compare(ref, fast)


def test_warp_stirred_geostatic_box_matches_the_reference(monkeypatch):
    pytest.importorskip("warp")
    from terramech.continuum.fast3d import WarpMPM3D

    soil = DruckerPrager(
        youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=48.81, cohesion=500.0,
        dilation_angle=10.0, tension_cutoff=200.0,
    )  # fmt: skip
    kw = dict(density=RHO, box=(0.2, 0.25, 0.15), dx=0.05, soil_size=(0.2, 0.15, 0.15),
              k0=0.5, walls="sticky", damping=5.0)  # fmt: skip
    for symmetry in (True, False):
        ref = ReferenceMPM3D(soil, symmetry=symmetry, **kw)
        start = ReferenceMPM3D(soil, symmetry=symmetry, **kw)
        kick = np.random.default_rng(1).normal(0.0, 0.5, ref.v.shape)
        ref.v += kick
        start.v += kick
        fast = WarpMPM3D(start, threads=1)
        spy = _spy(monkeypatch)
        for _ in range(80):
            ref.step()
            fast.step()
            _same_surfaces(spy["last"], fast)
        fast.close()
        assert {ELASTIC, SHEAR, TENSION} <= spy["seen"]
        _compare(ref, fast)


def test_warp_wheel_matches_the_reference_with_regularised_rim_friction():
    pytest.importorskip("warp")
    from terramech.continuum.fast3d import WarpMPM3D

    kw = {**SHORT, "friction_law": "regularised"}
    ref = simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, **kw)
    fast = simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, solver="warp", threads=2, **kw)
    assert isinstance(fast.sim, WarpMPM3D) and fast.parameters["solver"] == "warp"
    hr, hf = ref.history, fast.history
    assert hr["side_contact_nodes"].max() > 0 and np.abs(hr["torque"]).max() > 1.0
    for name in hr:
        if name.endswith("contact_nodes"):
            assert np.abs(hf[name] - hr[name]).max() <= 1
        elif name != "contact_length":
            scale = max(np.abs(hr[name]).max(), 1e-300)
            assert np.abs(hf[name] - hr[name]).max() <= 1e-10 * scale, name
    _compare(ref.sim, fast.sim)


def test_warp_refuses_what_it_does_not_implement():
    pytest.importorskip("warp")
    from terramech.continuum.fast3d import WarpMPM3D

    kw = dict(density=RHO, box=(0.2, 0.2, 0.1), dx=0.05, soil_size=(0.2, 0.1, 0.1))
    other = SimpleNamespace(bulk_modulus=1e5, shear_modulus=1e5)  # neither DP nor the cap
    with pytest.raises(ParameterError, match="DruckerPrager"):
        WarpMPM3D(ReferenceMPM3D(other, **kw))
    with pytest.raises(ParameterError, match="ReferenceMPM3D"):
        WarpMPM3D(object())
    soil = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
    ref = ReferenceMPM3D(soil, **kw)
    ref.bodies.append(object())  # not a wheel
    with pytest.raises(ParameterError, match="bodies"):
        WarpMPM3D(ref)


def test_a_device_this_machine_lacks_is_an_error_not_a_fall_back():
    # "cuda:99" exists on no machine; solver="auto" must not quietly fall back to the numpy
    # reference on the CPU for it
    pytest.importorskip("warp")
    from terramech.continuum.fast import check_device
    from terramech.continuum.fast3d import WarpMPM3D

    assert check_device("cpu") == "cpu"
    with pytest.raises(ParameterError, match=r"device must be one this machine has: 'cuda:99'"):
        check_device("cuda:99")
    with pytest.raises(ParameterError, match=r"device must be 'cpu', 'cuda' or 'cuda:N'"):
        check_device("gpu")
    soil = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
    kw = dict(density=RHO, box=(0.2, 0.2, 0.1), dx=0.05, soil_size=(0.2, 0.1, 0.1))
    with pytest.raises(ParameterError, match="'cuda:99'"):
        WarpMPM3D(ReferenceMPM3D(soil, **kw), device="cuda:99")
    for solver in ("auto", "warp"):
        with pytest.raises(ParameterError, match="'cuda:99'"):
            simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, solver=solver, device="cuda:99",
                              **SHORT)  # fmt: skip
    from terramech.continuum import simulate_wheel

    with pytest.raises(ParameterError, match="'cuda:99'"):
        simulate_wheel("norfolk-sandy-loam", load=1500.0, slip=0.3, beta_policy="raw",
                       solver="auto", device="cuda:99")  # fmt: skip


@pytest.mark.parametrize("where", [(-1.0, 0.1, 0.1), (0.1, 0.1, 5.0), (0.1, np.nan, 0.1)])
def test_warp_particle_off_the_grid_raises_rather_than_writing_outside_it(where):
    pytest.importorskip("warp")
    from terramech.continuum.fast3d import WarpMPM3D

    soil = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
    ref = ReferenceMPM3D(soil, density=RHO, box=(0.2, 0.2, 0.1), dx=0.05,
                         soil_size=(0.2, 0.1, 0.1))  # fmt: skip
    ref.x[0] = np.array(where) + ref.lo
    fast = WarpMPM3D(ref, threads=1)
    with pytest.raises(TerramechError, match="left the grid"):
        fast.step()
    fast.close()


# The modified Drucker-Prager/Cap in the 3D G2P kernel: the 2D kernel's cap return (the same
# wp.func), fed the 3D principal strains. The weak cap of tests/continuum/test_fast.py
# (p_b0 500 Pa), so that a 0.2 m geostatic bed (mean stress up to 1.6 kPa) starts outside it
# and compacts, and a cohesionless block whose top layer starts in hydrostatic tension slumps
# through the shear surface, the transition, the cap (at its foot) and the apex. Measured
# (2026-12, CPU): every particle's surface the reference's in every step; positions 1.3e-14 dx,
# velocities 4.2e-13 of the largest speed, stresses 1.9e-12 of the largest stress, J, F_e and
# plastic strains 1.5e-14. Claimed: the linear model's tolerances (_compare), and the surfaces
# equal particle by particle (the Newton iterations take the same branches in both codes).
CAP_SOIL = DruckerPragerCap(
    youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=48.81, cohesion=0.0,
    cap_eccentricity=0.4, transition=0.01, hardening_strain=[0.0, 0.02, 0.1],
    hardening_pressure=[500.0, 1500.0, 10e3],
)  # fmt: skip


def test_warp_cap_bed_compacting_under_its_weight_matches_the_reference(monkeypatch):
    pytest.importorskip("warp")
    from terramech.continuum.fast3d import WarpMPM3D

    # 1536 particles in 24 chunks: both host threads share the G2P work
    kw = dict(density=RHO, box=(0.15, 0.25, 0.1), dx=0.025, soil_size=(0.15, 0.2, 0.1),
              k0=0.5, damping=5.0)  # fmt: skip
    ref = ReferenceMPM3D(CAP_SOIL, **kw)
    fast = WarpMPM3D(ReferenceMPM3D(CAP_SOIL, **kw), threads=2)
    spy = _spy(monkeypatch)
    for k in range(20):
        ref.step()
        fast.step()
        _same_surfaces(spy["last"], fast)
        if k == 9:
            half = ref.eps_vp.copy()
            _compare(ref, fast)
    fast.close()
    assert {ELASTIC, CAP, SHEAR} <= spy["seen"]
    # the cap hardens: compaction goes on growing in the lower part of the bed
    assert ref.eps_vp.max() > 0.01 and ref.eps_vp.max() > 1.3 * half.max()
    assert np.count_nonzero(ref.eps_vp > 1e-3) > ref.n_particles // 4
    _compare(ref, fast)
    # Warp's states on the cap lie on the cap of their own hardened p_a(eps_v^p)
    on_cap = fast.surface == CAP
    p, q = invariants(np.linalg.eigvalsh(fast.sigma))
    pa = CAP_SOIL.cap_position(fast.eps_vp[on_cap])
    assert np.count_nonzero(on_cap) > 100 and pa.min() > CAP_SOIL.cap_position(0.0)
    Fc = CAP_SOIL.surfaces(p[on_cap], q[on_cap], pa)[2]
    assert np.abs(Fc).max() < 1e-8 * CAP_SOIL.hardening(fast.eps_vp[on_cap]).max()


def _slumping_block():
    sim = ReferenceMPM3D(CAP_SOIL, density=RHO, box=(0.3, 0.2, 0.1), dx=0.025,
                         soil_size=(0.1, 0.15, 0.05))  # fmt: skip
    # the top layer of particles starts in hydrostatic tension (an elastic stretch of 0.5 %),
    # beyond the apex of a cohesionless soil: the apex return is reached in the first step
    top = sim.x[:, 1] > sim.lo + 0.15 - 0.025
    sim.Fe[top] *= 1.005
    sim.J[top] = 1.005**3
    return sim


def test_warp_cap_block_slumping_matches_the_reference(monkeypatch):
    pytest.importorskip("warp")
    from terramech.continuum.fast3d import WarpMPM3D

    ref = _slumping_block()
    fast = WarpMPM3D(_slumping_block(), threads=1)
    spy = _spy(monkeypatch)
    seen_fast: set[int] = set()
    for _ in range(12):
        ref.step()
        fast.step()
        _same_surfaces(spy["last"], fast)
        seen_fast.update(np.unique(fast.surface).tolist())
    fast.close()
    # every surface of the composite yield function is reached (the cap at the foot)
    assert {ELASTIC, SHEAR, TRANSITION, APEX, CAP} <= seen_fast == spy["seen"]
    assert ref.eps_vp.min() < -1e-3  # the shear surface's non-associated flow dilates
    _compare(ref, fast)


# simulate_wheel_3d with kind="cap" (the catalogue sandy loam, whose hardening table reaches
# into dilation) on the reference and on Warp, once through solver="warp" (2 threads) and once
# through solver="auto" (1 thread), which now takes Warp for the cap: the short schedule of
# 97 steps of 1296 particles, the wheel sinking 40 mm and driving, eps_v^p from -0.17 to 0.15.
# Measured (2026-12, CPU): the histories within 5.7e-13 of their largest values, the same
# contact nodes and every particle's surface the reference's in every step, the end states
# within 1.3e-13 dx, 3.6e-13, 2.4e-13 and 7.4e-14 (positions, velocities, stresses, J and
# plastic strains). Claimed: 1e-10 for the histories, contact node counts within one node, the
# surfaces equal, the end states within _compare's tolerances.
CAP_SHORT = {
    **SHORT, "kind": "cap", "roll_distance": 0.04, "load_time": 0.04, "hold_time": 0.0,
    "speed_time": 0.02,
}  # fmt: skip


def test_warp_cap_half_wheel_matches_the_reference_on_warp_and_auto(monkeypatch):
    pytest.importorskip("warp")
    from terramech.continuum import mpm3d
    from terramech.continuum.fast3d import WarpMPM3D

    codes: list[np.ndarray] = []  # the reference's surface codes, one array per step
    real = mpm3d.elastic_update

    def record(*args, **kwargs):
        res = real(*args, **kwargs)
        codes.append(res[2].surface.copy())
        return res

    monkeypatch.setattr(mpm3d, "elastic_update", record)
    ref = simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, **CAP_SHORT)
    monkeypatch.undo()
    fast_codes: list[list[np.ndarray]] = []  # Warp's, per run and step
    step = WarpMPM3D.step

    def step_and_record(self):
        step(self)
        fast_codes[-1].append(self.surface)

    monkeypatch.setattr(WarpMPM3D, "step", step_and_record)
    runs = []
    for solver, threads in (("warp", 2), ("auto", 1)):
        fast_codes.append([])
        runs.append(simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, solver=solver,
                                      threads=threads, **CAP_SHORT))  # fmt: skip
    hr = ref.history
    assert ref.parameters["kind"] == "cap" and ref.parameters["solver"] == "reference"
    assert hr["sinkage"][-1] > 0.03 and hr["net_traction"][-1] > 20.0  # sunk in, driven
    assert hr["side_contact_nodes"].max() > 0
    seen = set(np.unique(np.concatenate(codes)).tolist())
    assert {ELASTIC, SHEAR, TRANSITION, CAP} <= seen
    for fast, fc in zip(runs, fast_codes, strict=True):
        assert isinstance(fast.sim, WarpMPM3D) and fast.parameters["solver"] == "warp"
        assert len(fc) == len(codes) == ref.parameters["steps"]
        for a, b in zip(codes, fc, strict=True):
            np.testing.assert_array_equal(b, a)
        hf = fast.history
        for name in hr:
            if name.endswith("contact_nodes"):
                assert np.abs(hf[name] - hr[name]).max() <= 1
            elif name != "contact_length":
                scale = max(np.abs(hr[name]).max(), 1e-300)
                assert np.abs(hf[name] - hr[name]).max() <= 1e-10 * scale, name
        _compare(ref.sim, fast.sim)


# ------------------------------------------------------------------ the seed's case (slow)
# Seed 001 (section 5): 0.85 kN net traction of the HALF wheel, Norfolk sandy loam, 5.8 kN,
# 23 % slip (read as S296 s = 0.23, terramech's default for Block's slips), 0.15 m/s, ABAQUS
# CEL with the Drucker-Prager/Cap soil. Here: the linear Drucker-Prager cone with the seed's
# printed Table 1 values (the cap parameters are placeholders; the cap on Warp at dx 40 mm:
# docs/continuum.md), Block's wheel, dx 28 mm (148,608 particles, 3,142 steps), the 0.6 m/s
# option (the process is quasi-static: the 2D feasibility study measured +1.3 % against
# 0.15 m/s).
# Tolerance 20 %: the smooth rim slides over the whole contact, so the gross traction is
# friction-bound (mu W/2 = 1.16 kN for the half wheel) and net traction is that minus a
# motion resistance of about 0.3 kN; the cap, which the cone lacks, acts on the motion
# resistance (compaction), and +-50 % on it is +-0.15 kN, 18 % of 0.85 kN. Measured (2026-12,
# 2 busy cores): 712 +- 27 N at dx 40 mm and 709 +- 29 N at dx 28 mm (-16.6 %), so the result
# is grid-insensitive between them. dx 28 mm keeps this slow test to a few minutes on 2 cores
# (CI runs it); dx 20 mm (405,000 particles, about 11 minutes here, estimated from a 10-step
# block) is the case for a GPU machine and has not been run to the end.
# Those figures are on the 1.8 m bed with frictionless walls, the defaults then, pinned here;
# with the seed's fixed walls (the default now) dx 40 mm gives 686 +- 22 N on the 2.3 m
# default bed and 750 +- 7 N on a 3.0 m bed rolled 1.6 m (docs/continuum.md, "The bin's walls").
@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::terramech.continuum.wheel.FarWallWarning")
def test_seed_case_half_wheel_net_traction_3d():
    pytest.importorskip("warp")
    run = simulate_wheel_3d(
        "norfolk-sandy-loam", load=5800.0, slip=0.23, kind="drucker-prager", speed=0.6,
        dx=0.028, solver="warp", threads=None, bed=(1.8, 0.5), walls="slip",
    )  # fmt: skip
    st = run.steady_state(window="second-half")
    nt, sem = st["net_traction"]
    assert st["vertical_force"][0] == pytest.approx(2900.0, rel=0.02)
    assert nt == pytest.approx(850.0, rel=0.20), f"half-wheel NT {nt:.0f} +- {sem:.0f} N"
