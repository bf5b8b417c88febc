"""Startup cost of the CLI: ``import terramech.cli`` (every ``terramech ...`` run, ``--help``
included) loads no analysis layer and no heavy optional library; commands import those when
they run.

Each check runs a fresh interpreter (``sys.modules`` of the test process already holds
everything other tests imported).
"""

from __future__ import annotations

import json
import subprocess
import sys

#: Modules that ``import terramech.cli`` must not load: the analysis layer (calibration ->
#: scipy.stats, ...), pandas, Dask, pyarrow, the web stack, matplotlib.
HEAVY = (
    "scipy.stats",
    "pandas",
    "terramech.analysis",
    "fastapi",
    "uvicorn",
    "dask",
    "pyarrow",
    "matplotlib",
)


def _python(code: str) -> str:
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_import_cli_loads_no_heavy_module() -> None:
    out = _python(
        "import terramech.cli, sys; "
        f"print(sorted(m for m in sys.modules if m.startswith({HEAVY!r})))"
    )
    assert out.strip() == "[]"


def test_help_and_curve_load_only_what_they_use() -> None:
    """``terramech --help`` loads nothing heavy; ``terramech curve`` (the packaged default case)
    loads no analysis layer, scipy.stats, pandas, pyarrow, web stack or matplotlib.

    ``curve`` may load Dask: pint (which parses the quantities) imports it when it is installed
    (``pint.compat``), so Dask is excluded from that check only.
    """
    code = f"""
import json, sys
from typer.testing import CliRunner
from terramech.cli import app

def heavy():
    return sorted(m for m in sys.modules if m.startswith({HEAVY!r}))

out = {{}}
r = CliRunner().invoke(app, ["--help"])
out["help"] = [r.exit_code, "Usage: terramech" in r.output, heavy()]
r = CliRunner().invoke(app, ["curve"])
out["curve"] = [r.exit_code, "wong_reece" in r.output, heavy()]
print(json.dumps(out))
"""
    res = json.loads(_python(code).strip().splitlines()[-1])
    assert res["help"] == [0, True, []]
    code_, shown, loaded = res["curve"]
    assert (code_, shown) == (0, True)
    assert [m for m in loaded if not m.startswith("dask")] == []
