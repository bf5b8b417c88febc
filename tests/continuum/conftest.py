"""Continuum tests: under pytest-xdist a run's default host threads are one per worker.

A run that leaves ``threads`` to its default takes every core (``fast._default_threads``);
with two xdist workers on two cores that doubles the threads per core. Patched for the
whole session (module-scoped studies included) when :data:`_sim_threads.SIM_THREADS` is 1.
"""

import pytest
from _sim_threads import SIM_THREADS


@pytest.fixture(scope="session", autouse=True)
def _one_thread_per_xdist_worker():
    if SIM_THREADS != 1:
        yield
        return
    patch = pytest.MonkeyPatch()
    patch.setattr("terramech.continuum.fast._default_threads", lambda: 1)
    yield
    patch.undo()
