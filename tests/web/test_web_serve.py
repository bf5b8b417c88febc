"""``terramech serve``: the real server (uvicorn in a subprocess) over HTTP, kill -9 during
writes and a restart, and the command line's refusals."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from _web_helpers import SAND, WHEEL, free_port, make_client, terramech_command
from typer.testing import CliRunner

from _cli_helpers import one_error_line
from terramech.cli import app
from terramech.store import Store

runner = CliRunner()


@pytest.fixture
def server(tmp_path: Path) -> Iterator[tuple[str, str, subprocess.Popen[bytes]]]:
    """A real `terramech serve` on a free port, its database a SQLite file in tmp_path."""
    port = free_port()
    url = f"sqlite:///{tmp_path / 'served.db'}"
    proc = subprocess.Popen(
        [*terramech_command(), "serve", "--port", str(port), "--db", url],
        stdout=subprocess.DEVNULL,
        stderr=open(tmp_path / "server.log", "wb"),  # noqa: SIM115 - closed with the process
        env={**os.environ, "TERRAMECH_LOG_LEVEL": "warning"},
    )
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 30
    while True:
        try:
            if httpx.get(f"{base}/healthz", timeout=1).status_code == 200:
                break
        except httpx.TransportError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.fail("the server did not start: " + (tmp_path / "server.log").read_text())
        time.sleep(0.1)
    try:
        yield base, url, proc
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=10)


def test_serve_over_http_and_survive_kill_9(server: tuple[str, str, Any]) -> None:
    base, url, proc = server
    with httpx.Client(base_url=base, timeout=30) as http:
        health = http.get("/healthz").json()
        assert health["status"] == "ok"
        body = {"model": "bekker", "soil": SAND, "gear": WHEEL, "load": 4000.0, "slip": [0.2]}
        r = http.post("/api/curve", json=body)
        assert r.status_code == 200 and r.json()["model"] == "bekker"
        bad = http.post("/api/curve", json={**body, "slip": [2.0]})
        assert bad.status_code == 422 and "slip" in bad.json()["detail"]
        long_job = {
            **body,
            "model": "wong_reece",
            "slip": None,
            "kind": "uncertainty",
            "spread": {"k_phi": ["normal", 0.1]},
            "samples": 4096,
        }
        jid = http.post("/api/jobs", json={k: v for k, v in long_job.items() if v}).json()["id"]
        saved = [
            http.post("/api/soils", json={**SAND, "name": f"s{i}"}).json()["id"] for i in range(20)
        ]
    proc.send_signal(signal.SIGKILL)  # in the middle of the job's progress writes
    proc.wait(timeout=10)
    store = Store(url)
    assert store.integrity_check() == "ok"
    names = {r.id: r.name for r in store.list_records("soils")}
    assert all(names[sid] == f"s{i}" for i, sid in enumerate(saved))  # every acknowledged save
    assert len(names) == len(saved)
    assert store.get_job(jid).status in ("queued", "running")  # type: ignore[union-attr]
    store.close()
    with make_client(url) as c:  # the server starting again
        job = c.get(f"/api/jobs/{jid}").json()
        assert job["status"] == "interrupted" and job["run_id"] is None


def test_serve_refuses_other_hosts_without_a_token() -> None:
    result = runner.invoke(app, ["serve", "--host", "0.0.0.0"])
    one_error_line(result, "--host 0.0.0.0", "--token", "--no-auth")
    result = runner.invoke(app, ["serve", "--token", "t", "--no-auth"])
    one_error_line(result, "--token or --no-auth, not both")
    result = runner.invoke(app, ["serve", "--token", ""])
    one_error_line(result, "--token must not be empty")
    result = runner.invoke(app, ["serve", "--limit", "max_slips=3"])
    one_error_line(result, "max_slips", "max_slip_points")
    result = runner.invoke(app, ["serve", "--limit", "max_slip_points"])
    one_error_line(result, "NAME=N")
    result = runner.invoke(app, ["serve", "--db", "not a url"])
    one_error_line(result, "not a SQLAlchemy URL")


def test_serve_help_names_the_options() -> None:
    result = runner.invoke(app, ["serve", "--help"])
    assert result.exit_code == 0
    for word in ("--host", "--port", "--db", "--token", "--no-auth", "TERRAMECH_TOKEN"):
        assert word in result.stdout
