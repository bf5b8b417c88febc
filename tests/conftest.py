"""Shared fixtures: soils and wheels built inline so foundation tests do not need the catalogue.

``artefact_dir``: tests that write plots keep them as test artefacts. With the environment
variable ``TERRAMECH_TEST_ARTEFACTS`` set to a folder, ``artefact_dir.keep(path)`` copies a
file written under ``tmp_path`` into it (named after the test); unset, it does nothing, so a
plain ``pytest`` run leaves no files behind.
"""

import os
import re
import shutil
from pathlib import Path

import matplotlib
import pytest

import terramech as tm

matplotlib.use("Agg")


@pytest.fixture
def sand() -> tm.Soil:
    """LLL dry sand of Wong's table with Shibly et al.'s K for dry sand."""
    return tm.Soil(
        k_c=990.0,
        k_phi=1.52843e6,
        n=1.1,
        cohesion=1040.0,
        friction_angle=28.0,
        shear_deformation_modulus=0.025,
        name="dry sand (test)",
    )


@pytest.fixture
def loam() -> tm.Soil:
    return tm.Soil(
        k_c=5270.0,
        k_phi=1.51504e6,
        n=0.7,
        cohesion=1720.0,
        friction_angle=29.0,
        shear_deformation_modulus=0.025,
        bulk_density=1600.0,
        name="sandy loam (test)",
    )


@pytest.fixture
def wheel() -> tm.RigidWheel:
    return tm.RigidWheel(radius=0.5, width=0.3)


class ArtefactDir:
    """Copies files a test wrote into ``$TERRAMECH_TEST_ARTEFACTS`` (when set)."""

    def __init__(self, root: Path | None, test_name: str) -> None:
        self.root = root
        self.prefix = re.sub(r"[^A-Za-z0-9_.-]+", "_", test_name).strip("_")

    def keep(self, path: os.PathLike[str] | str, name: str | None = None) -> Path | None:
        """Copy ``path`` into the artefact folder; returns the copy (None when not kept)."""
        src = Path(path)
        if not src.is_file():
            raise FileNotFoundError(f"test artefact {src} was not written")
        if self.root is None:
            return None
        self.root.mkdir(parents=True, exist_ok=True)
        dest = self.root / f"{self.prefix}__{name or src.name}"
        shutil.copyfile(src, dest)
        return dest


@pytest.fixture
def artefact_dir(request: pytest.FixtureRequest) -> ArtefactDir:
    """Keep the files a test writes (PNGs of plots) in ``$TERRAMECH_TEST_ARTEFACTS``."""
    root = os.environ.get("TERRAMECH_TEST_ARTEFACTS")
    return ArtefactDir(Path(root) if root else None, request.node.name)


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under ``--dist loadgroup`` (the slow step of .ci/run) give each test its work unit
    (tests/_xdist_groups.py: by file, with the heavy files split by simulation)."""
    from _xdist_groups import assign

    assign(config, items)
