"""The Warp kernels against the numpy reference, step for step (runs only where Warp imports)."""

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("warp")

from terramech.continuum import (
    DruckerPrager,
    DruckerPragerCap,
    ReferenceMPM,
    invariants,
    material_model,
    mpm_reference,
    update_stress,
)
from terramech.continuum.constitutive import APEX, CAP, ELASTIC, SHEAR, TENSION, TRANSITION
from terramech.continuum.fast import WarpMPM
from terramech.errors import ParameterError, TerramechError

RHO = 1255.0

# Both codes do the same float64 arithmetic in a different order (the grid sums, a closed-form
# 2 x 2 eigenproblem in place of the SVD), so they differ by round-off only: measured after
# 200-1000 steps (2026-12, CPU), positions 1e-13 dx, velocities 1e-12 of the largest speed,
# stresses 1.5e-12 of the largest stress, J, F_e and plastic strains 1e-13. Claimed here, with
# a margin of about 100 for other compilers and CUDA: 1e-11 dx, 1e-10 of the largest speed
# and stress, 1e-11 for J, F_e and the plastic strains.


def _spy(monkeypatch) -> set[int]:
    """Record the return-mapping surfaces the reference's particles reach."""
    seen: set[int] = set()

    def spy(*args, **kwargs):
        out = update_stress(*args, **kwargs)
        seen.update(np.unique(out[3].surface).tolist())
        return out

    monkeypatch.setattr(mpm_reference, "update_stress", spy)
    return seen


def _compare(ref: ReferenceMPM, fast: WarpMPM) -> None:
    scale_v = max(np.abs(ref.v).max(), 1e-12)
    scale_s = np.abs(ref.sigma).max()
    assert np.abs(fast.x - ref.x).max() < 1e-11 * ref.dx
    assert np.abs(fast.v - ref.v).max() < 1e-10 * scale_v
    assert np.abs(fast.sigma - ref.sigma).max() < 1e-10 * scale_s
    assert np.abs(fast.sigma_zz - ref.sigma_zz).max() < 1e-10 * scale_s
    assert np.abs(fast.J - ref.J).max() < 1e-11
    assert np.abs(fast.eps_vp - ref.eps_vp).max() < 1e-11
    assert np.abs(fast.eps_qp - ref.eps_qp).max() < 1e-11
    assert np.abs(fast.Fe - ref.Fe).max() < 1e-11


@pytest.mark.parametrize("threads", [1, 2])
def test_collapsing_column_matches_the_reference(threads, monkeypatch):
    # a cohesionless block slumps in a wider box: shear and apex returns everywhere
    soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.3, friction_angle=30.0)
    kw = dict(density=RHO, box=(0.5, 0.3), dx=0.025, soil_size=(0.15, 0.2))
    ref = ReferenceMPM(soil, **kw)
    fast = WarpMPM(ReferenceMPM(soil, **kw), threads=threads)
    seen = _spy(monkeypatch)
    for _ in range(300):
        ref.step()
        fast.step()
    fast.close()
    assert np.abs(ref.displacement()).max() > 2 * ref.dx  # it did flow
    assert np.count_nonzero(ref.eps_qp > 1e-3) > ref.n_particles // 4
    assert {ELASTIC, SHEAR, APEX} <= seen
    _compare(ref, fast)
    np.testing.assert_allclose(fast.wall_force, ref.wall_force, rtol=1e-10, atol=1e-6)
    assert fast.grid_mass == pytest.approx(ref.grid_mass, rel=1e-12)
    assert fast.total_mass() == ref.total_mass()
    assert fast.time == pytest.approx(ref.time, rel=1e-12)


def test_geostatic_bed_sticky_damped_cohesive_with_cutoff_matches_the_reference(monkeypatch):
    soil = DruckerPrager(
        youngs_modulus=326e3,
        poisson_ratio=0.0,
        friction_angle=48.81,
        cohesion=500.0,
        dilation_angle=10.0,
        tension_cutoff=200.0,
    )
    kw = dict(
        density=RHO, box=(0.3, 0.3), dx=0.03, soil_size=(0.3, 0.2), k0=0.5,
        walls="sticky", damping=5.0,
    )  # fmt: skip
    ref = ReferenceMPM(soil, **kw)
    start = ReferenceMPM(soil, **kw)
    rng = np.random.default_rng(1)
    kick = rng.normal(0.0, 0.5, ref.v.shape)  # stir it so that every branch is reached
    ref.v += kick
    start.v += kick
    fast = WarpMPM(start, threads=2)
    seen = _spy(monkeypatch)
    for _ in range(200):
        ref.step()
        fast.step()
    fast.close()
    assert {ELASTIC, SHEAR, TENSION} <= seen  # (the cut-off lies inside the apex)
    _compare(ref, fast)


def test_plane_strain_catalogue_soil_matches_the_reference():
    soil = material_model("norfolk-sandy-loam", kind="drucker-prager", beta_policy="plane-strain")
    kw = dict(density=RHO, box=(0.4, 0.3), dx=0.04, soil_size=(0.2, 0.16), k0=0.5)
    ref = ReferenceMPM(soil, **kw)
    fast = WarpMPM(ReferenceMPM(soil, **kw), threads=1)
    ref.run(0.05)
    fast.run(0.05)
    assert np.count_nonzero(ref.eps_qp > 1e-4) > 0  # the free sides yield
    _compare(ref, fast)


def test_refuses_what_it_does_not_implement():
    other = SimpleNamespace(bulk_modulus=1e5, shear_modulus=1e5)  # neither DP nor the cap
    with pytest.raises(ParameterError, match="DruckerPrager"):
        WarpMPM(ReferenceMPM(other, density=RHO, box=(0.2, 0.2), dx=0.05, soil_size=(0.2, 0.1)))
    soil = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
    ref = ReferenceMPM(soil, density=RHO, box=(0.2, 0.2), dx=0.05, soil_size=(0.2, 0.1))
    ref.bodies.append(object())  # not a wheel
    with pytest.raises(ParameterError, match="bodies"):
        WarpMPM(ref)


@pytest.mark.parametrize("where", [(-1.0, 0.1), (0.1, 5.0), (np.nan, 0.1)])
def test_a_particle_off_the_grid_raises_rather_than_writing_outside_it(where):
    soil = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
    ref = ReferenceMPM(soil, density=RHO, box=(0.2, 0.2), dx=0.05, soil_size=(0.2, 0.1))
    ref.x[3] = where
    fast = WarpMPM(ref, threads=2)
    with pytest.raises(TerramechError, match="left the grid"):
        fast.step()
    fast.close()


# The wheel: the grid kernel does the contact projection, the wheel sums the per-node forces
# and advances itself in Python (the reference's RigidWheel.advance). Measured (2026-12, CPU),
# 300-step rolling run: particles as above, wheel centre 3e-15 of its size and vertical
# velocity 4e-14 of its largest value, every history at most 3.5e-12 of its largest value
# (tangential_backward; most 1e-13), identical contact nodes; simulate_wheel (WHEEL, 1064 steps
# in the longer test_wheel schedule) 3e-13. Claimed: the particle tolerances above, 1e-10 of
# the largest value for the wheel's state, histories and steady state (a margin of about 30),
# contact node counts within one node per step (a node approaching at round-off speed may flip).
WHEEL = dict(
    load=1500.0, kind="drucker-prager", beta_policy="raw", radius=0.25, width=0.3, speed=0.4,
    dx=0.05, bed=(1.1, 0.2), headroom=0.1, start=0.4, roll_distance=0.15, settle_time=0.02,
    load_time=0.1, hold_time=0.05, speed_time=0.05, load_damping=20.0,
)  # fmt: skip


def _wheel_sim():
    from terramech.continuum.wheel import RigidWheel

    soil = material_model("norfolk-sandy-loam", kind="drucker-prager", beta_policy="raw")
    sim = ReferenceMPM(soil, density=RHO, box=(0.8, 0.3), dx=0.05, soil_size=(0.8, 0.2), k0=0.5)
    wheel = RigidWheel(
        radius=0.25, width=0.3, load=1500.0, slip=0.3, speed=1.0, friction=0.5,
        center=(sim.lo + 0.3, sim.lo + 0.2 + 0.25), surface=sim.lo + 0.2,
        settle_time=0.005, load_time=0.03, hold_time=0.0, speed_time=0.02,
    )  # fmt: skip
    sim.bodies.append(wheel)
    return sim, wheel


def _close(a, b, rel=1e-10):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert np.abs(a - b).max() <= rel * max(np.abs(a).max(), 1e-300)


def test_rolling_wheel_matches_the_reference_step_for_step():
    ref, wr = _wheel_sim()
    start, wf = _wheel_sim()
    fast = WarpMPM(start, threads=2)
    for k in range(300):
        ref.damping = fast.damping = 20.0 if k < 100 else 0.0
        ref.step()
        fast.step()
        wr.record_walls(ref)
        wf.record_walls(fast)
        _close(wf.c, wr.c)
        assert abs(wf.vy - wr.vy) <= 1e-10 * max(abs(wr.vy), 1e-3)
    fast.close()
    hr, hf = wr.history(), wf.history()
    assert hr["speed"][-1] == 1.0 and hr["sinkage"][-1] > 0.01  # it rolls, sunk in
    assert np.abs(hr["torque"]).max() > 10.0 and hr["contact_nodes"][-1] > 3
    _compare(ref, fast)
    for name in hr:
        if name == "contact_nodes":
            assert np.abs(hf[name] - hr[name]).max() <= 1
        elif name != "contact_length":  # (set by the same nodes)
            _close(hf[name], hr[name])
    np.testing.assert_allclose(wf.nodes["normal"], wr.nodes["normal"], rtol=0, atol=1e-8)


def test_simulate_wheel_on_warp_gives_the_reference_steady_state():
    from terramech.continuum.wheel import simulate_wheel

    ref = simulate_wheel("norfolk-sandy-loam", slip=0.3, **WHEEL)
    fast = simulate_wheel("norfolk-sandy-loam", slip=0.3, solver="warp", threads=1, **WHEEL)
    assert isinstance(fast.sim, WarpMPM) and fast.parameters["solver"] == "warp"
    sr, sf = ref.steady_state(), fast.steady_state()
    assert sr["net_traction"][0] > 100.0  # a driven wheel
    for name, (mean, sem) in sr.items():
        scale = max(np.abs(ref.history[name]).max(), 1e-300)
        assert abs(sf[name][0] - mean) <= 1e-10 * scale, name
        assert abs(sf[name][1] - sem) <= 1e-10 * scale, name
    with pytest.raises(ParameterError, match="solver"):
        simulate_wheel("norfolk-sandy-loam", slip=0.3, solver="taichi", **WHEEL)


# The modified Drucker-Prager/Cap in the G2P kernel: constitutive._return_cap and _newton per
# particle, the same arithmetic in the same order (the candidate from the trial state first,
# analytic Jacobian, damping and backtracking, then the other candidates cap -> transition ->
# shear where needed, else the apex). Measured again with that ordering (2026-12, CPU): the
# tests below within the figures quoted here; the quick benchmark's bed at dx 20 mm with the
# catalogue soil in lock step for 400 steps (through the load ramp, eps_v^p down to -0.236 on
# the dilation branch): every particle on the reference's surface in every step, positions
# 6e-13 dx, velocities 1.7e-11 of the largest speed, stresses 2.4e-12 of the largest, J 7e-13,
# plastic strains 5.5e-13, F_e 8.5e-14. A weak cap (p_b0 500 Pa) so that
# a 0.2 m geostatic bed (mean stress up to 1.6 kPa) starts outside it and compacts. Measured
# (2026-12, CPU), against ReferenceMPM: the Newton iterations took the same decisions in every
# particle and step (the return-mapping surface of every particle agrees, except the apex case
# below), so the codes differ by round-off only, as for the linear model: after 20-100 steps
# positions 9e-15 dx, velocities 9e-13 of the largest speed, stresses 7e-13 of the largest
# stress, J, F_e and plastic strains 1.5e-14 (300-step slump: see the slow test; a 3600-particle
# wheel bed settling at 4 mm/s: velocities up to 2.2e-11 of the largest). Claimed: the
# linear model's tolerances above (_compare), a margin of 10-100; no wider tolerance is needed
# for the Newton iterations, which took the same branches in both codes.
CAP_SOIL = DruckerPragerCap(
    youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=48.81, cohesion=0.0,
    cap_eccentricity=0.4, transition=0.01, hardening_strain=[0.0, 0.02, 0.1],
    hardening_pressure=[500.0, 1500.0, 10e3],
)  # fmt: skip


def _spy_last(monkeypatch) -> dict:
    """Record the reference's surfaces: all seen, and each particle's in the last step."""
    out: dict = {"seen": set(), "last": None}

    def spy(*args, **kwargs):
        res = update_stress(*args, **kwargs)
        out["seen"].update(np.unique(res[3].surface).tolist())
        out["last"] = res[3].surface.copy()
        return res

    monkeypatch.setattr(mpm_reference, "update_stress", spy)
    return out


def _same_surfaces(ref_codes, fast: WarpMPM) -> None:
    """Warp's return ended on the reference's surface, particle by particle.

    One exception, a degenerate case: a stress-free point of the cohesionless soil sits on the
    apex, where the elastic, shear and apex states coincide. A hydrostatic tension trial (q* = 0
    in the reference's SVD, q* ~ 1e-11 Pa from the kernel's closed-form eigenvalues) returns to
    the apex; the reference's shear Newton ends at q = 0 and falls through to APEX, the
    kernel's at q ~ 1e-13 and reports SHEAR. In the next step the reference's trial there is
    exactly stress-free (ELASTIC) and the kernel's 1e-10 Pa off the apex (SHEAR). The stresses
    are the same to round-off (checked here at those points).
    """
    codes = fast.surface
    diff = np.flatnonzero(codes != ref_codes)
    pairs = set(zip(ref_codes[diff].tolist(), codes[diff].tolist(), strict=True))
    assert pairs <= {(APEX, SHEAR), (ELASTIC, SHEAR)}
    scale = max(np.abs(fast.sigma).max(), 1.0)
    assert np.abs(fast.sigma[diff]).max(initial=0.0) < 1e-10 * scale


def _p_q(sim) -> tuple[np.ndarray, np.ndarray]:
    """Pressure and Mises stress [Pa] of a 2D solver's particles (in-plane + out-of-plane)."""
    s2 = np.linalg.eigvalsh(sim.sigma)
    return invariants(np.concatenate([s2, sim.sigma_zz[:, None]], axis=1))


def test_cap_bed_compacting_under_its_weight_matches_the_reference(monkeypatch):
    # 384 particles in 6 chunks: both host threads share the G2P work
    kw = dict(density=RHO, box=(0.3, 0.25), dx=0.025, soil_size=(0.3, 0.2), k0=0.5, damping=5.0)
    ref = ReferenceMPM(CAP_SOIL, **kw)
    fast = WarpMPM(ReferenceMPM(CAP_SOIL, **kw), threads=2)
    spy = _spy_last(monkeypatch)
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
    p, q = _p_q(fast)
    pa = CAP_SOIL.cap_position(fast.eps_vp[on_cap])
    assert np.count_nonzero(on_cap) > 50 and pa.min() > CAP_SOIL.cap_position(0.0)
    Fc = CAP_SOIL.surfaces(p[on_cap], q[on_cap], pa)[2]
    assert np.abs(Fc).max() < 1e-8 * CAP_SOIL.hardening(fast.eps_vp[on_cap]).max()


def _slumping_block(soil):
    sim = ReferenceMPM(soil, density=RHO, box=(0.4, 0.25), dx=0.025, soil_size=(0.1, 0.15))
    # the top row of particles starts in hydrostatic tension (an elastic stretch of 0.5 %),
    # beyond the apex of a cohesionless soil: the apex return is reached in the first step
    top = sim.x[:, 1] > sim.lo + 0.15 - 0.025
    sim.Fe[top] *= 1.005
    sim.fe_zz[top] = 1.005
    sim.J[top] = 1.005**3
    return sim


def test_cap_block_slumping_matches_the_reference(monkeypatch):
    ref = _slumping_block(CAP_SOIL)
    fast = WarpMPM(_slumping_block(CAP_SOIL), threads=2)
    spy = _spy_last(monkeypatch)
    seen_fast: set[int] = set()
    for _ in range(12):
        ref.step()
        fast.step()
        _same_surfaces(spy["last"], fast)
        seen_fast.update(np.unique(fast.surface).tolist())
    fast.close()
    # every surface of the composite yield function is reached (the cap at the foot)
    assert {SHEAR, TRANSITION, APEX, CAP} <= spy["seen"]
    assert {SHEAR, TRANSITION, CAP} <= seen_fast
    assert ref.eps_vp.min() < -1e-3  # the shear surface's non-associated flow dilates
    _compare(ref, fast)
    np.testing.assert_allclose(fast.wall_force, ref.wall_force, rtol=1e-10, atol=1e-6)


# Measured over 300 steps of this slump (2026-12, CPU; the block runs out 2.75 dx): positions
# 1.3e-14 dx, velocities 1e-13, stresses 6.7e-13, J, F_e and plastic strains 2.5e-14, every
# particle's surface the reference's in every step (bar the apex case of _same_surfaces).
@pytest.mark.slow
def test_cap_block_slumping_long_run_matches_the_reference(monkeypatch):
    ref = _slumping_block(CAP_SOIL)
    fast = WarpMPM(_slumping_block(CAP_SOIL), threads=1)
    spy = _spy_last(monkeypatch)
    for _ in range(100):
        ref.step()
        fast.step()
        _same_surfaces(spy["last"], fast)
    fast.close()
    assert np.abs(ref.displacement()).max() > 0.3 * ref.dx  # it flows (0.4 dx by now)
    assert ref.eps_vp.min() < -0.05  # and dilates on the shear surface
    _compare(ref, fast)


# simulate_wheel with kind="cap" on both solvers (R 0.25 m at dx 50 mm, 1 m/s: a short schedule,
# 61 steps; the catalogue soil, whose hardening table reaches into dilation: eps_v^p goes down
# to -0.07 here, so the softening branch of the return is taken). Measured (2026-12, CPU):
# every history within 3.3e-12 of its largest value (tangential_backward; most 1e-14), the
# same contact nodes in every step. Claimed: 1e-10, as for the linear model. (A default test
# since the return chooses its surface from the trial state: under 1 s of CPU, from 20 s.)
CAP_WHEEL = dict(
    load=1500.0, kind="cap", beta_policy="raw", radius=0.25, width=0.3, speed=1.0, dx=0.05,
    bed=(1.1, 0.2), headroom=0.1, start=0.4, roll_distance=0.02, settle_time=0.005,
    load_time=0.03, hold_time=0.0, speed_time=0.02, load_damping=20.0,
)  # fmt: skip


def test_simulate_wheel_on_the_cap_matches_the_reference(monkeypatch):
    from terramech.continuum.wheel import simulate_wheel

    spy = _spy_last(monkeypatch)
    ref = simulate_wheel("norfolk-sandy-loam", slip=0.3, **CAP_WHEEL)
    fast = simulate_wheel("norfolk-sandy-loam", slip=0.3, solver="warp", threads=2, **CAP_WHEEL)
    assert isinstance(fast.sim, WarpMPM) and fast.parameters["kind"] == "cap"
    assert {CAP, SHEAR} <= spy["seen"]
    hr, hf = ref.history, fast.history
    assert hr["sinkage"][-1] > 0.01 and hr["net_traction"][-1] > 50.0  # sunk in, driven
    assert np.count_nonzero(fast.sim.surface == CAP) > 0
    for name in hr:
        if name == "contact_nodes":
            assert np.abs(hf[name] - hr[name]).max() <= 1
        elif name != "contact_length":
            _close(hf[name], hr[name])


# The quick benchmark's bed (benchmarks/bench_continuum.py --quick --kind cap --dx 0.02):
# Block's wheel resting on a 1.2 m x 0.3 m bed of the catalogue sandy loam, plane-strain
# policy, through the settling and the load ramp to 5.8 kN (t = 0.2 s, 403 steps of 3600
# particles). With the former hardening table, held at 10 kPa below eps_v^p = 0, the soil under
# the rim dilated without bound on the shear surface: measured J 3.75 at t = 0.174 s and
# 3.7e8 at 0.199 s, particles off the grid at 0.212 s (numpy and Warp alike). With the table's
# dilation branch (p_b down to 0.1 kPa) p_a follows p down: measured J 0.75-1.26 and eps_v^p
# down to -0.236 at t = 0.2 s, above the table's first point (-0.368); the whole quick
# schedule (1176 steps) ends with J 0.48-1.86 (a few particles dilate further where they
# separate, p* < 0, at the apex).
def test_cap_quick_benchmark_bed_stays_bounded_through_the_load_ramp():
    from terramech import catalogue
    from terramech.continuum.wheel import RigidWheel

    rec = catalogue.material("norfolk-sandy-loam")
    soil = material_model(rec, kind="cap", beta_policy="plane-strain")
    sim = ReferenceMPM(
        soil, density=rec["density"], box=(1.2, 0.45), dx=0.02, soil_size=(1.2, 0.3),
        k0=rec["k0"],
    )  # fmt: skip
    top = sim.lo + 0.3
    sim.bodies.append(
        RigidWheel(
            radius=0.686,
            width=0.3048,
            load=5800.0,
            slip=0.23,
            speed=0.6,
            friction=rec["rim_friction"],
            center=(sim.lo + 0.686, top + 0.686),
            surface=top,
            settle_time=0.05,
            load_time=0.15,
            speed_time=0.05,
        )
    )
    fast = WarpMPM(sim, threads=2)
    fast.run(0.2)  # raises TerramechError if a particle leaves the grid
    J, evp = fast.J, fast.eps_vp
    fast.close()
    assert sim.bodies[0].history()["sinkage"][-1] > 0.02  # loaded: sunk in (29 mm)
    assert evp.min() < -0.1 and evp.max() > 0.05  # dilated at the rim, compacted beneath
    assert J.min() > 0.5 and J.max() < 1.5
    assert evp.min() > soil.hardening_strain[0]  # bounded by the critical state
