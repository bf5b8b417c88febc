"""The work units of the slow step (``pytest -m slow -n 2 --dist loadgroup`` in ``.ci/run``).

``--dist loadfile`` kept each file on one worker, so test_seed_case.py (then about two thirds
of the slow step's CPU time: its plane-strain and raw runs at dx 10 mm, 0.15 m/s, since moved
to 0.6 m/s) ran on one worker while the other ran out of work. Under ``--dist loadgroup``
every test gets an ``xdist_group`` here (:func:`assign`, called from ``tests/conftest.py``):

- by default its file, as ``loadfile`` did (its module-scoped fixtures and module-level
  caches run once);
- in :data:`INDEPENDENT` files (no shared runs, no module-scoped fixture) none, so xdist
  deals those tests one by one to whichever worker is free;
- in :data:`SPLITS` files, the tests matched by a pattern form their own group: each group
  holds every test that uses a given simulation (a ``functools.cache`` key or a module-scoped
  fixture), so that simulation still runs once, on one worker.

A split that would put the users of one module-scoped (or class/package-scoped) fixture into
two groups is undone for that file (its tests go back to one group) with a warning, so a new
test cannot make a fixture's simulation run twice. The ``functools.cache`` runs cannot be
checked that way: the patterns below list them, file by file.
"""

from __future__ import annotations

import re
import warnings

import pytest

#: Files whose tests share no simulation, fixture or cache worth keeping together.
INDEPENDENT = frozenset({"tests/test_slow.py", "tests/test_invariants.py"})

#: file -> [(group, pattern on the test's name, parameters included)]: the first match wins;
#: a test matching none stays in the file's group.
SPLITS: dict[str, list[tuple[str, re.Pattern[str]]]] = {
    # _run_cached(dx, speed, beta_policy, walls): three families of runs, each used by the
    # tests of its group only: the calibrated policy's (0.6 m/s, sticky walls, and its
    # 0.15 m/s rate pair; other loads and slip compare with them), the raw policy's (its grid
    # series at 0.6 m/s and its rate pair at dx 40 mm) and the plane-strain policy's (the
    # rest). The raw-against-plane-strain contrast test goes with the raw group and repeats
    # the plane-strain dx 40 mm, 0.15 m/s run there (about 20 CPU-s) so that the two dx 10 mm
    # series run on different workers
    "tests/continuum/test_seed_case.py": [
        ("seed-calibrated", re.compile(r"calibrated")),
        ("seed-raw", re.compile(r"raw")),
    ],
    # _cap_steady(dx, **change): each test compares runs of one grid; the dx 10 mm ones
    # (two runs, about 4.5 minutes each on one thread) apart from dx 20 / 40 mm and the
    # by_slope fixture; the 3D run at dx 40 mm on its own
    "tests/continuum/test_cap_hardening.py": [
        ("cap-3d", re.compile(r"^test_regression_cap_3d_reference")),
        ("cap-dx10", re.compile(r"\[0\.01\]$|_on_the_finest_grid_")),
    ],
    # the three module-scoped Table 2 studies
    "tests/continuum/test_block_table.py": [
        ("table2-defaults", re.compile(r"^test_table2_on_the_defaults_")),
        ("table2-regularised", re.compile(r"^test_table2_with_regularised_friction_")),
    ],
    # _footing_run(phi, n_b, ...): the Tresca rough runs at B/dx 9 and 17 are shared by the
    # finer-grid and the grid-convergence tests; the other finer-grid cases are one run each
    "tests/continuum/test_validation.py": [
        (
            "footing-tresca-rough",
            re.compile(
                r"^test_strip_footing_grid_convergence$|^test_strip_footing_finer_grids"
                r"\[0\.0-(9|17)-rough-"
            ),
        ),
        ("", re.compile(r"^test_strip_footing_finer_grids\[")),  # "": a unit of its own
    ],
}

_SHARED_SCOPES = ("module", "package", "class")


def _path(item: pytest.Item) -> str:
    return item.nodeid.split("::", 1)[0]


def _group(item: pytest.Item) -> str | None:
    path = _path(item)
    if path in INDEPENDENT:
        return None
    for name, pattern in SPLITS.get(path, ()):
        if pattern.search(item.name):
            return f"{path}::{name}" if name else None
    return path


def _shared_fixtures(item: pytest.Item) -> list[str]:
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return []
    out = []
    for name, defs in info.name2fixturedefs.items():
        if defs and defs[-1].scope in _SHARED_SCOPES:
            out.append(name)
    return out


def assign(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark each item with its ``xdist_group`` (only under ``--dist loadgroup``)."""
    # a worker has dist "no" and loadgroup True (xdist sets them); the controller dist
    if not (
        getattr(config.option, "loadgroup", False) or config.getoption("dist", "no") == "loadgroup"
    ):
        return
    groups = {item.nodeid: _group(item) for item in items}
    users: dict[tuple[str, str], set[str | None]] = {}
    for item in items:
        for fx in _shared_fixtures(item):
            users.setdefault((_path(item), fx), set()).add(groups[item.nodeid])
    undone = {path for (path, _), g in users.items() if len(g) > 1}
    for path in sorted(undone):
        warnings.warn(
            f"tests/_xdist_groups.py: a module-scoped fixture of {path} is used by tests in "
            "two groups; the file runs as one group (fix SPLITS)",
            stacklevel=1,
        )
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        path = _path(item)
        group = path if path in undone else groups[item.nodeid]
        if group is not None:
            item.add_marker(pytest.mark.xdist_group(group))
