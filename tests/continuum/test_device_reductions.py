"""The Warp 3D solver's device-resident contact and wall reductions against the host's.

:class:`~terramech.continuum.fast3d.WarpMPM3D` with ``reductions="device"`` adds the wheel's
contact sums, its binned rim forces and the wall impulse up in Warp kernels and copies back only
those; ``"host"`` copies the grids and sums them in numpy (RigidWheel3D.advance). On the same
grid state the two must agree to round-off (the order of the sums), and a whole run must too.
"""

import copy

import numpy as np
import pytest

from terramech.continuum.wheel3d import simulate_wheel_3d

CASE = {
    "load": 600.0, "kind": "drucker-prager", "radius": 0.2, "width": 0.25, "speed": 1.0,
    "dx": 0.05, "bed": (0.6, 0.15), "side_margin": 0.1, "headroom": 0.1, "start": 0.25,
    "roll_distance": 0.1, "mass": 10.0, "settle_time": 0.02, "load_time": 0.08,
    "hold_time": 0.02, "speed_time": 0.03, "load_damping": 20.0,
    "friction_law": "regularised",
}  # fmt: skip
# (tests/continuum/test_3d.py's SHORT wheel, 202 steps, with the rim's regularised law)


def _close(a, b, rel=1e-12):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(float(np.nanmax(np.abs(b))) if b.size else 0.0, 1e-300)
    np.testing.assert_allclose(a, b, rtol=0, atol=rel * scale)


def test_device_sums_equal_the_host_sums_on_the_same_state(monkeypatch):
    pytest.importorskip("warp")
    from terramech.continuum import fast3d

    before: list = []  # the wheel before the last step (two copies)
    step = fast3d.WarpMPM3D.step

    def keep(self):
        before[:] = [copy.deepcopy(self.bodies[0]) for _ in range(2)]
        step(self)

    monkeypatch.setattr(fast3d.WarpMPM3D, "step", keep)
    run = simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, solver="warp", threads=1, **CASE)
    sim, wheel = run.sim, run.wheel
    assert sim.reductions == "host"  # the CPU's default: the numpy sums of the references
    row = np.array(wheel._rows[-1])
    assert row[20] >= 10 and row[25] > 0  # rim and side-face nodes in contact
    pre, pre2 = before
    sums, bins = sim.contact_sums(pre)
    assert sums[11] == row[20] and sums[15] == row[25]  # node counts: exact
    pre.advance_sums(sim.time, sim.dt, sim.damping, sums, bins)
    dev = np.array(pre._rows[-1])
    assert np.isnan(dev[21])  # the floor force: record_walls's
    forces = [7, 8, 9, 11, 12, 13, 14, 15, 16, 17, 18, 22, 23, 24]  # [N], [N m]
    _close(dev[forces], row[forces], 1e-12)  # to round-off of the largest force
    rest = [c for c in range(len(row)) if c not in forces and c != 21]
    np.testing.assert_allclose(dev[rest], row[rest], rtol=1e-12, atol=1e-15)
    _close(pre.c, wheel.c)
    _close(pre.vy, wheel.vy)
    assert abs(pre.entry_angle - wheel.entry_angle) < 1e-14
    _close(pre._open_sum, wheel._open_sum)
    assert pre._blocks == wheel._blocks and pre._block_steps == wheel._block_steps
    _close(pre._block_sums, wheel._block_sums)
    # the wall force of record_walls, and the per-node snapshot from the grids
    host_wall = sim.wall_force
    nodes = {k: np.array(v) for k, v in wheel.nodes.items()}
    sim.reductions = "device"
    _close(sim.wall_force, host_wall)
    assert np.abs(host_wall).max() > 10.0
    sim._pre = (pre2.entry_angle, pre2.rotation, pre2.travel, pre2.c.copy())
    sim.sync_nodes()
    assert wheel.nodes.keys() == nodes.keys()
    for key, value in nodes.items():
        assert np.array_equal(wheel.nodes[key], value), key


def test_a_run_with_device_reductions_matches_the_host_run(monkeypatch):
    pytest.importorskip("warp")
    from terramech.continuum import fast3d

    host = simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, solver="warp", threads=1, **CASE)
    init = fast3d.WarpMPM3D.__init__

    def on_device(self, ref, **kw):
        init(self, ref, **kw, reductions="device")

    monkeypatch.setattr(fast3d.WarpMPM3D, "__init__", on_device)
    dev = simulate_wheel_3d("norfolk-sandy-loam", slip=0.3, solver="warp", threads=1, **CASE)
    assert dev.sim.reductions == "device"
    hh, hd = host.history, dev.history
    assert hh["side_contact_nodes"].max() > 0 and np.abs(hh["torque"]).max() > 1.0
    for name in hh:
        if name.endswith("contact_nodes"):
            assert np.abs(hd[name] - hh[name]).max() <= 1, name
        elif name != "contact_length":
            _close(hd[name], hh[name], 1e-9)
    for key in host.wheel.nodes:  # filled by close() from the last step's grids
        _close(dev.wheel.nodes[key], host.wheel.nodes[key], 1e-8)
    # what a step copies (computed from the arrays): the sums and bins, not the grids
    grids = host.sim.nx * host.sim.ny * host.sim.nz
    b_host, b_dev = host.sim.bytes_per_step(), dev.sim.bytes_per_step()
    assert b_host["to_host"] == 4 + grids * 76
    assert b_dev["to_host"] == 4 + 8 * (20 + 4 * host.wheel._dist_bins) + 24
    assert b_dev["to_device"] == b_host["to_device"] == 16 * 8


def test_reductions_takes_only_its_three_names():
    pytest.importorskip("warp")
    from terramech.continuum import DruckerPrager
    from terramech.continuum.fast3d import WarpMPM3D
    from terramech.continuum.mpm3d import ReferenceMPM3D
    from terramech.errors import ParameterError

    soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=40.0)
    ref = ReferenceMPM3D(
        soil, density=1255.0, box=(0.3, 0.3, 0.2), dx=0.05, soil_size=(0.3, 0.2, 0.2), k0=0.5
    )
    with pytest.raises(ParameterError, match="reductions must be 'auto', 'device' or 'host'"):
        WarpMPM3D(ref, threads=1, reductions="gpu")
