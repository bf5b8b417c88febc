"""Load on loopback: a real ``terramech serve`` (uvicorn in a subprocess, token on) and 50
concurrent clients for a bounded time, then kill -9 during writes and a restart.

What it shows:

- during the load (LOAD_S seconds, 50 threads, one httpx client each, a seeded mix of
  predictions ``POST /api/curve`` and saves ``POST /api/soils`` / ``POST /api/measurements``)
  no request fails (no 5xx, no refused or timed-out connection) and ``/healthz``, polled from
  its own thread, answers 200 every time within HEALTH_BOUND_S;
- every acknowledged save (201 with an id) is in the database afterwards, read back through the
  API and directly with ``sqlite3``: its content equals what was sent, and no save is there
  twice (every save has a unique name);
- kill -9 of the server while 20 writers are saving: the database opens, ``PRAGMA
  integrity_check`` is ``ok``, it holds every record acknowledged before the kill, and the
  server starts again on it and serves them.

The measured throughput and latencies are printed (``pytest -s``) and in docs/web.md.
"""

from __future__ import annotations

import json
import os
import random
import signal
import sqlite3
import statistics
import subprocess
import threading
import time
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import pytest
from _web_helpers import SAND, WHEEL, free_port, terramech_command

pytestmark = pytest.mark.slow

TOKEN = "load-test-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
CLIENTS = 50
LOAD_S = 15.0
HEALTH_EVERY_S = 0.25
HEALTH_BOUND_S = 3.0  # every /healthz poll answered within this [s] (1.2 s seen on 2 busy cores)
CLIENT_TIMEOUT_S = 30.0


class Server:
    """``terramech serve`` on a free loopback port over the SQLite file ``db``."""

    def __init__(self, db: Path, log: Path) -> None:
        self.port = free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.proc = subprocess.Popen(
            [*terramech_command(), "serve", "--port", str(self.port), "--db", f"sqlite:///{db}"],
            stdout=subprocess.DEVNULL,
            stderr=open(log, "ab"),  # noqa: SIM115 - closed with the process
            env={**os.environ, "TERRAMECH_TOKEN": TOKEN, "TERRAMECH_LOG_LEVEL": "warning"},
        )
        self.log = log
        deadline = time.monotonic() + 60
        while True:
            try:
                if httpx.get(f"{self.base}/healthz", timeout=1).status_code == 200:
                    return
            except httpx.TransportError:
                pass
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.stop()
                pytest.fail("the server did not start: " + log.read_text())
            time.sleep(0.1)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=10)


@pytest.fixture
def db(tmp_path: Path) -> Path:
    return tmp_path / "load.db"


@pytest.fixture
def server(db: Path, tmp_path: Path) -> Iterator[Server]:
    srv = Server(db, tmp_path / "server.log")
    try:
        yield srv
    finally:
        srv.stop()


# ----------------------------------------------------------------------------- the clients
@dataclass
class Tally:
    """What the clients saw (shared by the threads; list.append is atomic)."""

    saves: list[tuple[str, str, dict[str, Any]]] = field(default_factory=list)  # kind, id, sent
    runs: list[tuple[str, dict[str, Any], Any]] = field(default_factory=list)  # id, sent, answer
    latency: dict[str, list[float]] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)
    health: list[tuple[float, int | str]] = field(default_factory=list)  # latency, status
    inflight: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)

    def flight(self, change: int) -> None:
        with self.lock:
            self.inflight += change

    def took(self, what: str, seconds: float) -> None:
        self.latency.setdefault(what, []).append(seconds)


def _soil(rng: random.Random, name: str) -> dict[str, Any]:
    return {
        **SAND,
        "name": name,
        "k_phi": round(rng.uniform(5e5, 3e6), 3),
        "n": rng.choice([0.9, 1.1, 1.3]),
    }


def _measurements(rng: random.Random, name: str) -> dict[str, Any]:
    slips = sorted(round(rng.uniform(0.02, 0.6), 6) for _ in range(6))
    return {
        "name": name,
        "source": "load test",
        "columns": {
            "slip": slips,
            "net_traction": [round(rng.uniform(-500, 3000), 3) for _ in slips],
        },
    }


def _curve(rng: random.Random) -> dict[str, Any]:
    return {
        "model": rng.choice(["bekker", "wong_reece"]),
        "soil": SAND,
        "gear": WHEEL,
        "load": rng.uniform(2e3, 6e3),
        "slip": [0.05, 0.1, 0.2, 0.3, 0.5],
        "save": rng.random() < 0.25,  # a quarter saved as runs (inputs and result)
    }


def client_loop(
    base: str, cid: int, stop: threading.Event, tally: Tally, *, save_only: bool = False
) -> None:
    """One client: a seeded mix of predictions and saves until ``stop``."""
    rng = random.Random(1000 + cid)
    i = 0
    with httpx.Client(base_url=base, headers=AUTH, timeout=CLIENT_TIMEOUT_S) as http:
        while not stop.is_set():
            i += 1
            roll = 1.0 if save_only else rng.random()
            name = f"c{cid}-{i}"
            if roll < 0.5:
                what, path, body, ok = "curve", "/api/curve", _curve(rng), 200
            elif roll < 0.75:
                what, path, body, ok = "soils", "/api/soils", _soil(rng, name), 201
            else:
                what, path, body, ok = (
                    "measurements",
                    "/api/measurements",
                    _measurements(rng, name),
                    201,
                )
            t0 = time.perf_counter()
            tally.flight(+1)
            try:
                r = http.post(path, json=body)
            except httpx.TransportError as exc:
                if not stop.is_set():  # a broken connection after the kill is expected
                    tally.errors.append(f"{what}: {type(exc).__name__}: {exc}")
                return
            finally:
                tally.flight(-1)
            tally.took(what, time.perf_counter() - t0)
            if r.status_code != ok:
                tally.errors.append(f"{what}: {r.status_code} {r.text[:200]}")
            elif what != "curve":
                tally.saves.append((what, r.json()["id"], body))
            elif body["save"]:
                tally.runs.append((r.headers["x-run-id"], body, r.json()))


def health_loop(base: str, stop: threading.Event, tally: Tally) -> None:
    with httpx.Client(base_url=base, timeout=CLIENT_TIMEOUT_S) as http:
        while not stop.is_set():
            t0 = time.perf_counter()
            try:
                status: int | str = http.get("/healthz").status_code
            except httpx.TransportError as exc:
                status = type(exc).__name__
            tally.health.append((time.perf_counter() - t0, status))
            stop.wait(HEALTH_EVERY_S)


def _pct(values: list[float], q: float) -> float:
    return (
        statistics.quantiles(values, n=100, method="inclusive")[q - 1]
        if len(values) > 1
        else values[0]
    )


# ----------------------------------------------------------------------------- checking
def _sqlite_rows(db: Path) -> list[tuple[str, str, str, dict[str, Any]]]:
    """The records, read with the standard library's sqlite3 (not through terramech)."""
    con = sqlite3.connect(db)
    try:
        assert con.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        rows = con.execute("SELECT id, kind, name, data FROM records").fetchall()
    finally:
        con.close()
    return [(i, k, n, json.loads(d)) for i, k, n, d in rows]


def _same(sent: dict[str, Any], stored: Any) -> bool:
    """Every field sent is stored with the same value (the store may add defaults)."""
    if not isinstance(stored, dict):
        return False
    return all(
        _same(v, stored.get(k)) if isinstance(v, dict) else stored.get(k) == v
        for k, v in sent.items()
    )


def check_saved(db: Path, saves: list[tuple[str, str, dict[str, Any]]]) -> None:
    rows = _sqlite_rows(db)
    by_id = {i: (k, n, d) for i, k, n, d in rows}
    assert len(by_id) == len(rows)  # primary key
    twice = [n for n, c in Counter(n for _i, _k, n, _d in rows).items() if c > 1]
    assert not twice, f"saved twice: {sorted(twice)[:10]}"
    missing = [(k, i) for k, i, _ in saves if i not in by_id]
    assert not missing, f"{len(missing)} acknowledged saves missing, e.g. {missing[:5]}"
    wrong = [
        i
        for k, i, sent in saves
        if by_id[i][0] != k or by_id[i][1] != sent["name"] or not _same(sent, by_id[i][2])
    ]
    assert not wrong, f"{len(wrong)} saves differ from what was sent, e.g. {wrong[:5]}"


def check_runs(db: Path, saved_runs: list[tuple[str, dict[str, Any], Any]]) -> None:
    """Every acknowledged run holds the inputs sent and the very result answered."""
    con = sqlite3.connect(db)
    try:
        rows = con.execute("SELECT id, kind, inputs, result FROM runs").fetchall()
    finally:
        con.close()
    by_id = {i: (k, json.loads(inp), json.loads(res)) for i, k, inp, res in rows}
    assert len(by_id) == len(rows) == len(saved_runs)  # each once, none unacknowledged
    for rid, sent, answer in saved_runs:
        kind, inputs, result = by_id[rid]
        assert kind == "curve" and _same(sent, inputs) and result == answer, rid


def run_load(base: str, seconds: float, clients: int, tally: Tally, **kw: Any) -> float:
    stop = threading.Event()
    threads = [
        threading.Thread(target=client_loop, args=(base, c, stop, tally), kwargs=kw)
        for c in range(clients)
    ]
    health = threading.Thread(target=health_loop, args=(base, stop, tally))
    t0 = time.perf_counter()
    for t in [*threads, health]:
        t.start()
    stop.wait(seconds)
    stop.set()
    for t in [*threads, health]:
        t.join(timeout=CLIENT_TIMEOUT_S + 5)
    return time.perf_counter() - t0


def test_fifty_clients_then_kill_9_during_writes(server: Server, db: Path) -> None:
    tally = Tally()
    elapsed = run_load(server.base, LOAD_S, CLIENTS, tally)
    n = {k: len(v) for k, v in tally.latency.items()}
    total = sum(n.values())
    lat = {k: (statistics.median(v), _pct(v, 95), max(v)) for k, v in tally.latency.items()}
    health = [s for s, _ in tally.health]
    print(
        f"\n{CLIENTS} clients, {elapsed:.1f} s: {total} requests ({total / elapsed:.1f}/s), "
        f"{len(tally.saves)} saves and {len(tally.runs)} runs acknowledged, "
        f"{len(tally.errors)} errors"
    )
    for k, (med, p95, mx) in sorted(lat.items()):
        print(
            f"  {k}: {n[k]} requests, median {med * 1e3:.0f} ms, "
            f"p95 {p95 * 1e3:.0f} ms, max {mx * 1e3:.0f} ms"
        )
    print(
        f"  /healthz: {len(health)} polls, median {statistics.median(health) * 1e3:.0f} ms, "
        f"max {max(health) * 1e3:.0f} ms"
    )
    assert not tally.errors, f"{len(tally.errors)} errors under load, e.g. {tally.errors[:5]}"
    assert n.get("curve", 0) > CLIENTS and len(tally.saves) > CLIENTS  # the load was real
    bad_health = [(s, st) for s, st in tally.health if st != 200 or s > HEALTH_BOUND_S]
    assert not bad_health, f"/healthz late or failing: {bad_health[:10]}"
    assert len(health) >= LOAD_S / (HEALTH_EVERY_S + HEALTH_BOUND_S)  # it was polled throughout

    # every acknowledged save: through the API ...
    with httpx.Client(base_url=server.base, headers=AUTH, timeout=30) as http:
        for kind in ("soils", "measurements"):
            listed = {r["id"]: r for r in http.get(f"/api/{kind}").json()}
            mine = [(i, sent) for k, i, sent in tally.saves if k == kind]
            assert len(listed) == len(mine)  # nothing more, nothing less
            assert all(_same(sent, listed[i]["data"]) for i, sent in mine)
        for kind, rid, sent in tally.saves[:: max(1, len(tally.saves) // 50)]:
            r = http.get(f"/api/{kind}/{rid}")
            assert r.status_code == 200 and _same(sent, r.json()["data"]), (kind, rid)
        for rid, sent, answer in tally.runs[:: max(1, len(tally.runs) // 20)]:
            run = http.get(f"/api/runs/{rid}").json()
            assert _same(sent, run["inputs"]) and run["result"] == answer, rid
    # ... and in the file, read with sqlite3
    check_saved(db, tally.saves)
    check_runs(db, tally.runs)

    # kill -9 while 20 clients are saving
    stop = threading.Event()
    killed = Tally()
    writers = [
        threading.Thread(
            target=client_loop,
            args=(server.base, 100 + c, stop, killed),
            kwargs={"save_only": True},
        )
        for c in range(20)
    ]
    for t in writers:
        t.start()
    deadline = time.monotonic() + 20
    while len(killed.saves) < 100 and time.monotonic() < deadline:
        time.sleep(0.05)
    stop.set()  # no new requests; those sent are in flight
    in_flight = killed.inflight
    server.proc.send_signal(signal.SIGKILL)
    server.proc.wait(timeout=10)
    for t in writers:
        t.join(timeout=CLIENT_TIMEOUT_S + 5)
    print(f"  kill -9 after {len(killed.saves)} saves of 20 writers, {in_flight} in flight")
    assert in_flight > 0
    assert len(killed.saves) >= 100, killed.errors[:5]
    assert not killed.errors, killed.errors[:5]
    check_saved(db, tally.saves + killed.saves)  # integrity_check ok, every ack there

    # the server starts again on that database and serves every record
    again = Server(db, server.log)
    try:
        with httpx.Client(base_url=again.base, headers=AUTH, timeout=30) as http:
            assert http.get("/healthz").json()["status"] == "ok"
            for kind in ("soils", "measurements"):
                listed = {r["id"]: r["data"] for r in http.get(f"/api/{kind}").json()}
                for k, rid, sent in tally.saves + killed.saves:
                    if k == kind:
                        assert _same(sent, listed[rid]), (kind, rid)
            extra = http.post("/api/soils", json={**SAND, "name": "after restart"})
            assert extra.status_code == 201
    finally:
        again.stop()
