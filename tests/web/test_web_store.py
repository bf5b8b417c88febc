"""terramech.store on real databases: SQLite files (WAL, busy timeout, concurrent writers),
Alembic migrations from an empty database and from the first revision, PostgreSQL."""

from __future__ import annotations

import os
import shutil
import sqlite3
import subprocess
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import sqlalchemy as sa
from _web_helpers import free_port

from terramech.errors import ParameterError
from terramech.store import HEAD_REVISION, Store, _engine, current_revision, default_url, upgrade


def test_new_file_is_migrated_and_in_wal_mode(db_url: str, tmp_path: Path) -> None:
    store = Store(db_url)
    assert store.revision() == HEAD_REVISION
    with sqlite3.connect(tmp_path / "store.db") as con:
        assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert {"records", "runs", "jobs", "alembic_version"} <= tables
    with store.engine.connect() as conn:
        assert conn.exec_driver_sql("PRAGMA busy_timeout").scalar() == 10_000
    assert store.integrity_check() == "ok"
    Store(db_url)  # opening again is a no-op migration
    assert store.revision() == HEAD_REVISION


def test_upgrade_from_the_first_revision_keeps_the_data(db_url: str) -> None:
    engine = _engine(db_url)
    upgrade(engine, "0001")
    assert current_revision(engine) == "0001"
    with engine.begin() as conn:  # what terramech of the first store revision wrote
        conn.execute(
            sa.text(
                "INSERT INTO records (id, kind, name, data, created_at, updated_at) "
                "VALUES ('a' , 'soils', 'old loam', :d, '2026-01-01 00:00:00', "
                "'2026-01-01 00:00:00')"
            ),
            {"d": '{"k_c": 1000.0, "n": 1.1}'},
        )
        conn.execute(
            sa.text(
                "INSERT INTO runs (id, kind, inputs, result, created_at) "
                "VALUES ('r', 'curve', '{}', '[1, 2]', '2026-01-01 00:00:00')"
            )
        )
    with engine.connect() as conn:
        cols = {r[1] for r in conn.exec_driver_sql("PRAGMA table_info(runs)")}
    assert "terramech_version" not in cols
    engine.dispose()
    store = Store(db_url)  # opening upgrades
    assert store.revision() == HEAD_REVISION
    rec = store.get("soils", "a")
    assert rec is not None and rec.name == "old loam" and rec.data == {"k_c": 1000.0, "n": 1.1}
    run = store.get_run("r")
    assert run is not None and run.result == [1, 2] and run.terramech_version is None
    jid = store.add_job("sweep", {}, "127.0.0.1")  # the new table works
    assert store.get_job(jid).status == "queued"  # type: ignore[union-attr]


def test_concurrent_writers(db_url: str) -> None:
    """Two writers (two engines, like two server processes) on one file: every record
    lands, none twice, none damaged."""
    Store(db_url)
    n = 60
    ids: dict[int, list[str]] = {0: [], 1: []}
    errors: list[BaseException] = []

    def write(k: int) -> None:
        store = Store(db_url, migrate=False)
        try:
            for i in range(n):
                ids[k].append(store.add("soils", f"w{k}-{i}", {"writer": k, "i": i}))
        except BaseException as exc:
            errors.append(exc)
        finally:
            store.close()

    threads = [threading.Thread(target=write, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    store = Store(db_url)
    records = store.list_records("soils")
    assert len(records) == 2 * n == len({r.id for r in records})
    assert sorted((r.data["writer"], r.data["i"]) for r in records) == sorted(
        (k, i) for k in (0, 1) for i in range(n)
    )
    assert all(r.name == f"w{r.data['writer']}-{r.data['i']}" for r in records)
    assert store.integrity_check() == "ok"


def test_records_runs_jobs(db_url: str) -> None:
    store = Store(db_url)
    rid = store.add("tyres", "t", {"size": "18.4-32"})
    assert store.update("tyres", rid, "t2", {"size": "18.4-38"})
    assert store.get("tyres", rid).data == {"size": "18.4-38"}  # type: ignore[union-attr]
    assert store.get("soils", rid) is None  # kinds are separate
    assert not store.update("soils", rid, "x", {})
    assert store.delete("tyres", rid) and not store.delete("tyres", rid)
    with pytest.raises(ParameterError, match="record kind must be one of"):
        store.add("engines", "x", {})
    run = store.add_run("curve", {"a": 1}, {"b": [1.0]}, version="9.9")
    assert store.get_run(run).terramech_version == "9.9"  # type: ignore[union-attr]
    jid = store.add_job("sweep", {"x": 1}, "c1")
    store.update_job(jid, status="running")
    assert store.active_jobs("c1") == 1 and store.active_jobs("c2") == 0
    assert store.interrupt_active_jobs() == 1
    job = store.get_job(jid)
    assert job is not None and job.status == "interrupted" and "stopped" in (job.error or "")
    assert not store.update_job(jid, only_active=True, status="done")  # final stays final


def test_bad_urls() -> None:
    with pytest.raises(ParameterError, match="not a SQLAlchemy URL"):
        Store("not a url")
    with pytest.raises(ParameterError, match="driver"):
        Store("postgresql+nosuchdriver://u@h/db")


def test_default_url_in_the_user_data_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    url = default_url()
    assert url == f"sqlite:///{tmp_path / 'data' / 'terramech' / 'terramech.db'}"
    assert Store().revision() == HEAD_REVISION
    assert (tmp_path / "data" / "terramech" / "terramech.db").is_file()


# ----------------------------------------------------------------------------- PostgreSQL
def _pg_bin(name: str) -> str | None:
    found = shutil.which(name)
    if found:
        return found
    for d in sorted(Path("/usr/lib/postgresql").glob("*/bin"), reverse=True):
        if (d / name).is_file():
            return str(d / name)
    return None


@pytest.fixture(scope="module")
def postgres_url() -> Iterator[str]:
    """TERRAMECH_TEST_POSTGRES_URL, or a throwaway PostgreSQL cluster started here."""
    pytest.importorskip("psycopg", reason="PostgreSQL test: pip install 'terramech[postgres]'")
    given = os.environ.get("TERRAMECH_TEST_POSTGRES_URL")
    if given:
        yield given
        return
    initdb, pg_ctl = _pg_bin("initdb"), _pg_bin("pg_ctl")
    if initdb is None or pg_ctl is None:
        pytest.skip("PostgreSQL test: no initdb/pg_ctl (Debian: apt-get install postgresql)")
    run_as: list[str] = []
    # a directory of its own directly in the temporary directory, which the postgres user
    # can reach (pytest's own base directory is private to this user)
    root = Path(tempfile.mkdtemp(prefix="terramech-pg-"))
    if os.geteuid() == 0:  # PostgreSQL refuses to run as root
        import pwd

        try:
            pw = pwd.getpwnam("postgres")
        except KeyError:
            pytest.skip("PostgreSQL test: running as root and there is no 'postgres' user")
        runuser = shutil.which("runuser")
        if runuser is None:
            pytest.skip("PostgreSQL test: running as root without runuser")
        run_as = [runuser, "-u", "postgres", "--"]
        os.chown(root, pw.pw_uid, pw.pw_gid)
    data, sock, port = root / "data", root, free_port()
    env = {**os.environ, "LC_ALL": "C"}
    init = subprocess.run(
        [*run_as, initdb, "-D", str(data), "-A", "trust", "-U", "tm", "-E", "UTF8"],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    if init.returncode != 0:
        shutil.rmtree(root, ignore_errors=True)
        pytest.skip(f"PostgreSQL test: initdb failed: {init.stderr.strip()[:300]}")
    opts = f"-p {port} -k {sock} -c listen_addresses=''"
    start = subprocess.run(
        [*run_as, pg_ctl, "-D", str(data), "-o", opts, "-l", str(root / "log"), "-w", "start"],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    if start.returncode != 0:
        pytest.skip(f"PostgreSQL test: the server did not start: {start.stdout.strip()[-300:]}")
    try:
        yield f"postgresql+psycopg://tm@/postgres?host={sock}&port={port}"
    finally:
        subprocess.run(
            [*run_as, pg_ctl, "-D", str(data), "-m", "immediate", "stop"],
            capture_output=True,
            check=False,
        )
        shutil.rmtree(root, ignore_errors=True)


@pytest.mark.slow
def test_postgresql_store_and_api(postgres_url: str) -> None:
    from _web_helpers import SAND, WHEEL, make_client

    store = Store(postgres_url)
    assert store.dialect == "postgresql" and store.revision() == HEAD_REVISION
    rid = store.add("soils", "pg loam", SAND)
    assert store.get("soils", rid).data == SAND  # type: ignore[union-attr]
    with make_client(postgres_url) as c:
        body: dict[str, Any] = {"model": "bekker", "soil_id": rid, "gear": WHEEL, "load": 4e3}
        r = c.post("/api/curve", json={**body, "save": True})
        assert r.status_code == 200, r.text
        assert c.get(f"/api/runs/{r.headers['x-run-id']}").json()["result"] == r.json()
        # the saved-runs library on PostgreSQL: the JSON filters, ILIKE, the rename
        rid_run = r.headers["x-run-id"]
        sweep = store.add_run("sweep", {"case": {"model": "robot"}}, {}, version="t")
        assert c.patch(f"/api/runs/{rid_run}", json={"name": "PG Plot_1"}).status_code == 200
        assert [x["id"] for x in c.get("/api/runs", params={"q": "pg plot_"}).json()] == [rid_run]
        assert c.get("/api/runs", params={"q": "pg plotx"}).json() == []
        # case folded past ASCII on a cluster made with LC_ALL=C (lower() folds A-Z only)
        assert c.patch(f"/api/runs/{rid_run}", json={"name": "Äcker Straße"}).status_code == 200
        assert [x["id"] for x in c.get("/api/runs", params={"q": "äCKER STRASSE"}).json()] == [
            rid_run
        ]
        assert [x["id"] for x in c.get("/api/runs", params={"model": "bekker"}).json()] == [rid_run]
        assert [x["id"] for x in c.get("/api/runs", params={"model": "robot"}).json()] == [sweep]
        assert c.get("/api/runs", params={"limit": 1}).headers["x-total-count"] == "2"
    store.delete("soils", rid)
    store.close()
