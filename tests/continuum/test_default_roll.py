"""The Python defaults of the roll agree with ``terramech simulate`` (issue 20, item 1).

One 2D condition rolls 2 m (``DEFAULT_ROLL_DISTANCE``, steady on the default case, measured in
docs/simulate.md) in Python as in the CLI; 3D and Block's Table 2 keep 0.8 m. Nothing is
simulated here: the signatures are read and the calls captured.
"""

import inspect

import numpy as np
import pytest

import terramech.analysis.block_table as bt_module
import terramech.continuum.wheel as wheel_module
import terramech.continuum.wheel3d as wheel3d_module
from terramech import RigidWheel
from terramech.cli._simulate import DEFAULT_ROLL, DEFAULT_ROLL_2D
from terramech.continuum import default_bed
from terramech.continuum.model import continuum_rigid_wheel
from terramech.continuum.wheel import DEFAULT_ROLL_DISTANCE, simulate_wheel
from terramech.continuum.wheel3d import simulate_wheel_3d


def _default(func, name="roll_distance"):
    return inspect.signature(func).parameters[name].default


class _Called(Exception):
    pass


def test_simulate_wheel_rolls_as_far_as_the_cli_and_3d_keeps_0_8_m():
    assert DEFAULT_ROLL_DISTANCE == DEFAULT_ROLL_2D == 2.0
    assert _default(simulate_wheel) == DEFAULT_ROLL_DISTANCE
    assert _default(simulate_wheel_3d) == DEFAULT_ROLL == 0.8
    # the derived bed follows: the axle ends one radius short of the far wall (docs: 3.4 m)
    assert default_bed(0.686, DEFAULT_ROLL_DISTANCE, ramp_distance=0.15 * 0.2 / 2) == (3.4, 0.5)


def test_python_block_table_keeps_the_0_8_m_roll_unless_told(monkeypatch):
    tasks = []

    def fake(func, given, **kwargs):
        tasks.extend(given)
        raise _Called

    monkeypatch.setattr(bt_module, "run_sweep", fake)
    for options, roll in (({}, 0.8), ({"roll_distance": 1.5}, 1.5)):
        tasks.clear()
        with pytest.raises(_Called):
            bt_module.block_table(beta_policy="raw", processes=1, **options)
        assert tasks and all(t["roll_distance"] == roll for t in tasks)


@pytest.mark.parametrize(("dimension", "target"), [(2, "wheel_traction_curve"), (3, None)])
def test_registry_model_takes_each_dimension_s_own_default_roll(monkeypatch, dimension, target):
    seen = {}

    def fake(material, **kwargs):
        seen.update(kwargs)
        raise _Called

    module = wheel_module if dimension == 2 else wheel3d_module
    monkeypatch.setattr(module, target or "wheel_traction_curve_3d", fake)
    gear = RigidWheel(radius=0.686, width=0.3048)
    for roll in (None, 1.0):
        seen.clear()
        with pytest.raises(_Called):
            continuum_rigid_wheel(
                gear, "norfolk-sandy-loam", np.array([5800.0]), np.array([0.23]),
                dimension=dimension, roll_distance=roll,
            )  # fmt: skip
        if roll is None:  # left to the simulation's default: 2 m in 2D, 0.8 m in 3D
            assert "roll_distance" not in seen
        else:
            assert seen["roll_distance"] == roll
