"""Host threads for the continuum simulations the tests run (the Warp CPU path).

Two (the machine's cores) when the tests run in one process; one when pytest-xdist runs two or
more workers side by side (``.ci/run``'s slow step and the Quick start's ``pytest -n auto``),
where each worker has a core of its own: two threads per run on a shared core cost more CPU
for the same result (27 against 21 CPU-s for the seed case at dx 20 mm, 0.6 m/s, raw policy,
measured 2026-12-24 in alternation, two runs each). A run's result depends on its thread
count by round-off only (the slabs' reduction order); the figures the tests quote were
measured on two threads.
"""

import os

SIM_THREADS = 1 if int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")) > 1 else 2
