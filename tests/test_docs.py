"""The docs stay true: the models table matches the registry; the README keeps its contract."""

import re
import runpy
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_models_table_is_generated_from_the_registry():
    render = runpy.run_path(str(ROOT / "docs" / "generate_models.py"))["render"]
    committed = (ROOT / "docs" / "models.md").read_text()
    assert committed == render(), "docs/models.md is stale: run python docs/generate_models.py"


def _quickstart() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- quickstart -->(.*?)<!-- /quickstart -->", text, re.S)
    assert block, "README has no quickstart block"
    return [ln for ln in block.group(1).splitlines() if ln.strip() and not ln.startswith("```")]


def test_readme_quick_start_has_exactly_two_commands():
    cmds = _quickstart()
    assert len(cmds) == 2
    assert "terramech curve" in cmds[0] and "pip install" in cmds[0]
    # the whole default suite: plain pytest, or on one xdist worker per core
    assert "[test]" in cmds[1] and cmds[1].rstrip().endswith(("pytest", "pytest -n auto"))


def test_readme_main_job_runs(tmp_path):
    # The main job of Quick start command 1, as a user runs it (the install part is run
    # literally by .ci/run on a clean clone).
    main_job = _quickstart()[0].split("&&")[-1].split()
    assert main_job[:2] == ["terramech", "curve"]
    exe = Path(sys.executable).with_name("terramech")
    proc = subprocess.run(
        [str(exe), *main_job[1:]], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert "net traction" in proc.stdout.lower()
    assert (tmp_path / "traction-curve.png").stat().st_size > 5000
