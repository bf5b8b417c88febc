"""The user's library in a database (interface layer): soils, tyres, tractors, robots,
measurement sets, saved runs and server jobs.

SQLAlchemy 2 over SQLite by default - a file ``terramech.db`` in the user's data directory
(:func:`default_url`, via platformdirs) - or any SQLAlchemy URL (``postgresql+psycopg://...``
serves a team). SQLite runs in WAL mode with a busy timeout, so readers never block the writer
and concurrent writers wait instead of failing; every write is one transaction. The schema is
migrated with Alembic on opening: a database made by an older terramech is upgraded to the
newest revision (the migration scripts ship inside the package, ``terramech/store/migrations``).

Records are JSON documents: what the web API validated (``data``) and a readable ``name``.
Nothing a user sends reaches SQL text: every query is built by SQLAlchemy with bound values.

Needs ``pip install 'terramech[web]'`` (SQLAlchemy, Alembic, platformdirs).

Examples
--------
>>> from terramech.store import Store
>>> store = Store("sqlite://")          # an in-memory database, migrated to the newest schema
>>> rid = store.add("soils", "my loam", {"k_c": 1.0e3, "k_phi": 1.5e6, "n": 1.1,
...                                       "cohesion": 1.0e3, "friction_angle": 28.0})
>>> store.get("soils", rid).name
'my loam'
>>> store.revision()
'0004'
"""

from __future__ import annotations

import datetime as _dt
import logging
import uuid
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from terramech.errors import ParameterError

try:
    import sqlalchemy as sa
    from sqlalchemy.engine import Connection, Engine
except ImportError as exc:  # pragma: no cover - exercised where the extra is missing
    raise ImportError(
        "terramech.store needs SQLAlchemy and Alembic: pip install 'terramech[web]'"
    ) from exc

from terramech.store._tables import jobs, metadata, records, runs

__all__ = [
    "HEAD_REVISION",
    "KINDS",
    "RUN_NAME_MAX",
    "RUN_NOTE_MAX",
    "JobRow",
    "Record",
    "RunRow",
    "Store",
    "default_url",
    "metadata",
    "run_name",
]

log = logging.getLogger("terramech.store")

#: The kinds of record a user keeps.
KINDS = ("soils", "tyres", "tractors", "robots", "measurements")
#: The newest schema revision (the last migration script).
HEAD_REVISION = "0004"
#: Longest name of a saved run [characters] (the ``runs.name`` column).
RUN_NAME_MAX = 200
#: Longest note of a saved run [characters].
RUN_NOTE_MAX = 10_000
#: Job states; ``queued`` and ``running`` are active, the others final.
ACTIVE = ("queued", "running")
#: How long a SQLite writer waits for another writer's lock [ms].
BUSY_TIMEOUT_MS = 10_000


def default_url() -> str:
    """``sqlite:///<user data dir>/terramech.db`` (the directory is created)."""
    try:
        import platformdirs
    except ImportError as exc:  # pragma: no cover
        raise ImportError(
            "the default store needs platformdirs: pip install 'terramech[web]'"
        ) from exc
    directory = Path(platformdirs.user_data_dir("terramech", appauthor=False))
    directory.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{directory / 'terramech.db'}"


def run_name(kind: str, inputs: Mapping[str, Any]) -> str:
    """The name a run gets when it is saved: its kind and what it ran (the model, the
    robot's title, the tractor, the material), e.g. ``"curve: wong_reece"``."""
    case = inputs.get("case") if isinstance(inputs.get("case"), Mapping) else {}
    robot = inputs.get("robot") if isinstance(inputs.get("robot"), Mapping) else {}
    case_robot = (case or {}).get("robot")
    what: Any = (
        inputs.get("model")
        or (case or {}).get("title")
        or (case_robot.get("title") if isinstance(case_robot, Mapping) else None)
        or (case or {}).get("model")
        or (robot or {}).get("title")
        or inputs.get("robot_id")
        or inputs.get("tractor_id")
        or inputs.get("material")
    )
    if what is None and isinstance(inputs.get("models"), list):
        what = ", ".join(str(m) for m in inputs["models"])
    text = f"{kind}: {what}" if what else kind
    return text[:RUN_NAME_MAX]


def _name_columns(name: str) -> dict[str, str]:
    """A run's name and its search key, the name case-folded by Python (revision 0004): the
    same folding on every database, past ASCII too."""
    return {"name": name, "name_key": name.casefold()}


def _now() -> _dt.datetime:
    return _dt.datetime.now(_dt.UTC)


def _new_id() -> str:
    return uuid.uuid4().hex


def _iso(t: _dt.datetime | None) -> str | None:
    if t is None:
        return None
    if t.tzinfo is None:  # SQLite returns naive datetimes; they were stored as UTC
        t = t.replace(tzinfo=_dt.UTC)
    return t.isoformat()


@dataclass(frozen=True)
class Record:
    """One soil, tyre, tractor, robot or measurement set of the user's library."""

    id: str
    kind: str
    name: str
    data: dict[str, Any]
    created_at: str | None
    updated_at: str | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "kind": self.kind,
            "name": self.name,
            "data": self.data,
            "created_at": self.created_at,
            "updated_at": self.updated_at,
        }


@dataclass(frozen=True)
class RunRow:
    """A saved result with its exact inputs and the terramech version that computed it."""

    id: str
    kind: str
    inputs: dict[str, Any]
    result: Any
    created_at: str | None
    terramech_version: str | None
    job_id: str | None
    name: str = ""
    note: str | None = None

    def to_dict(self, *, with_result: bool = True) -> dict[str, Any]:
        out = {
            "id": self.id,
            "kind": self.kind,
            "name": self.name,
            "note": self.note,
            "inputs": self.inputs,
            "created_at": self.created_at,
            "terramech_version": self.terramech_version,
            "job_id": self.job_id,
        }
        if with_result:
            out["result"] = self.result
        return out


@dataclass(frozen=True)
class JobRow:
    """A job of the server: ``queued``, ``running``, ``done``, ``failed``, ``cancelled`` or
    ``interrupted`` (the server stopped while it ran)."""

    id: str
    kind: str
    status: str
    done: int
    total: int
    progress: float
    inputs: dict[str, Any]
    run_id: str | None
    error: str | None
    client: str
    created_at: str | None
    updated_at: str | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "kind": self.kind,
            "status": self.status,
            "done": self.done,
            "total": self.total,
            "progress": self.progress,
            "inputs": self.inputs,
            "run_id": self.run_id,
            "error": self.error,
            "created_at": self.created_at,
            "updated_at": self.updated_at,
        }


def _sqlite_pragmas(dbapi_connection: Any, _record: Any) -> None:
    # the driver's own transaction handling off: SQLAlchemy emits BEGIN (_sqlite_begin)
    dbapi_connection.isolation_level = None
    cur = dbapi_connection.cursor()
    cur.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
    cur.execute("PRAGMA journal_mode = WAL")
    cur.execute("PRAGMA synchronous = NORMAL")  # durable at each WAL checkpoint; safe in WAL
    cur.execute("PRAGMA foreign_keys = ON")
    cur.close()


def _sqlite_begin(conn: Connection) -> None:
    # a write takes the write lock at BEGIN: two writers wait for each other (busy timeout)
    # instead of deadlocking when both upgrade a read lock
    immediate = conn.get_execution_options().get("terramech_write", False)
    conn.exec_driver_sql("BEGIN IMMEDIATE" if immediate else "BEGIN")


def _engine(url: str) -> Engine:
    try:
        sa_url = sa.engine.make_url(url)
    except sa.exc.ArgumentError as exc:
        raise ParameterError(f"database URL {url!r} is not a SQLAlchemy URL: {exc}") from None
    kwargs: dict[str, Any] = {"future": True}
    if sa_url.get_backend_name() == "sqlite":
        kwargs["connect_args"] = {"check_same_thread": False, "timeout": BUSY_TIMEOUT_MS / 1e3}
        if sa_url.database in (None, "", ":memory:"):
            kwargs["poolclass"] = sa.pool.StaticPool  # one shared in-memory database
    else:
        kwargs["pool_pre_ping"] = True
    try:
        engine = sa.create_engine(sa_url, **kwargs)
    except (ImportError, sa.exc.NoSuchModuleError) as exc:
        raise ParameterError(
            f"database URL {sa_url.render_as_string(hide_password=True)!r} needs a driver that "
            f"is not installed ({exc}); for PostgreSQL: pip install 'psycopg[binary]'"
        ) from None
    if engine.dialect.name == "sqlite":
        sa.event.listen(engine, "connect", _sqlite_pragmas)
        sa.event.listen(engine, "begin", _sqlite_begin)
    return engine


def _alembic_config(connection: Connection) -> Any:
    try:
        from alembic.config import Config
    except ImportError as exc:  # pragma: no cover
        raise ImportError("terramech.store needs Alembic: pip install 'terramech[web]'") from exc
    cfg = Config()
    script_dir = resources.files("terramech.store").joinpath("migrations")
    cfg.set_main_option("script_location", str(script_dir))
    cfg.attributes["connection"] = connection
    return cfg


def upgrade(engine: Engine, revision: str = "head") -> None:
    """Migrate the database behind ``engine`` to ``revision`` (default: the newest)."""
    from alembic import command

    with engine.begin() as conn:
        command.upgrade(_alembic_config(conn), revision)


def current_revision(engine: Engine) -> str | None:
    """The schema revision the database is at (None: an empty database)."""
    from alembic.runtime.migration import MigrationContext

    with engine.connect() as conn:
        rev = MigrationContext.configure(conn).get_current_revision()
        return None if rev is None else str(rev)


class Store:
    """The user's library in a database, migrated to the newest schema on opening.

    Parameters
    ----------
    url : str, optional
        A SQLAlchemy URL (``sqlite:///path/to/file.db``, ``postgresql+psycopg://user@host/db``);
        default :func:`default_url`.
    migrate : bool
        Apply the migrations on opening (default True).

    Raises
    ------
    ParameterError
        A malformed URL or a missing database driver.
    """

    def __init__(self, url: str | None = None, *, migrate: bool = True) -> None:
        self.url = default_url() if url is None else url
        self.engine = _engine(self.url)
        self._writer = self.engine.execution_options(terramech_write=True)
        if migrate:
            upgrade(self.engine)

    # ------------------------------------------------------------------ plumbing
    @property
    def dialect(self) -> str:
        """``sqlite``, ``postgresql``, ..."""
        return str(self.engine.dialect.name)

    def revision(self) -> str | None:
        """The schema revision of the database."""
        return current_revision(self.engine)

    @contextmanager
    def _write(self) -> Iterator[Connection]:
        """One write transaction (committed on leaving, rolled back on an exception)."""
        with self._writer.begin() as conn:
            yield conn

    def integrity_check(self) -> str:
        """``"ok"``, or SQLite's ``PRAGMA integrity_check`` findings (other databases: ok)."""
        if self.dialect != "sqlite":
            with self.engine.connect() as conn:
                conn.execute(sa.text("SELECT 1"))
            return "ok"
        with self.engine.connect() as conn:
            rows = conn.exec_driver_sql("PRAGMA integrity_check").fetchall()
        return "; ".join(str(r[0]) for r in rows)

    def ping(self) -> bool:
        """Whether the database answers."""
        try:
            with self.engine.connect() as conn:
                conn.execute(sa.text("SELECT 1"))
        except sa.exc.SQLAlchemyError:
            return False
        return True

    def close(self) -> None:
        """Close every pooled connection."""
        self.engine.dispose()

    # ------------------------------------------------------------------ records
    @staticmethod
    def _check_kind(kind: str) -> None:
        if kind not in KINDS:
            raise ParameterError(f"record kind must be one of {', '.join(KINDS)}, got {kind!r}")

    @staticmethod
    def _record(row: Any) -> Record:
        return Record(
            id=row.id,
            kind=row.kind,
            name=row.name,
            data=row.data,
            created_at=_iso(row.created_at),
            updated_at=_iso(row.updated_at),
        )

    def add(self, kind: str, name: str, data: Mapping[str, Any]) -> str:
        """Store a new record; returns its id."""
        self._check_kind(kind)
        rid, now = _new_id(), _now()
        with self._write() as conn:
            conn.execute(
                records.insert().values(
                    id=rid, kind=kind, name=name, data=dict(data), created_at=now, updated_at=now
                )
            )
        return rid

    def get(self, kind: str, rid: str) -> Record | None:
        """The record ``rid`` of ``kind``, or None."""
        self._check_kind(kind)
        with self.engine.connect() as conn:
            row = conn.execute(
                sa.select(records).where(records.c.kind == kind, records.c.id == rid)
            ).first()
        return None if row is None else self._record(row)

    def list_records(self, kind: str) -> list[Record]:
        """Every record of ``kind``, oldest first."""
        self._check_kind(kind)
        with self.engine.connect() as conn:
            rows = conn.execute(
                sa.select(records)
                .where(records.c.kind == kind)
                .order_by(records.c.created_at, records.c.id)
            ).all()
        return [self._record(r) for r in rows]

    def update(self, kind: str, rid: str, name: str, data: Mapping[str, Any]) -> bool:
        """Replace a record's name and data; False if there is no such record."""
        self._check_kind(kind)
        with self._write() as conn:
            res = conn.execute(
                records.update()
                .where(records.c.kind == kind, records.c.id == rid)
                .values(name=name, data=dict(data), updated_at=_now())
            )
        return bool(res.rowcount)

    def delete(self, kind: str, rid: str) -> bool:
        """Delete a record; False if there is no such record."""
        self._check_kind(kind)
        with self._write() as conn:
            res = conn.execute(records.delete().where(records.c.kind == kind, records.c.id == rid))
        return bool(res.rowcount)

    def count(self, kind: str | None = None) -> int:
        """How many records (of one kind, or all)."""
        q = sa.select(sa.func.count()).select_from(records)
        if kind is not None:
            q = q.where(records.c.kind == kind)
        with self.engine.connect() as conn:
            return int(conn.execute(q).scalar_one())

    # ------------------------------------------------------------------ runs
    def add_run(
        self,
        kind: str,
        inputs: Mapping[str, Any],
        result: Any,
        *,
        version: str,
        job_id: str | None = None,
        name: str | None = None,
    ) -> str:
        """Save a result with its exact inputs and the terramech version; returns its id.

        ``name`` (at most :data:`RUN_NAME_MAX` characters) defaults to :func:`run_name`."""
        rid = _new_id()
        name = (run_name(kind, inputs) if name is None else name)[:RUN_NAME_MAX]
        with self._write() as conn:
            conn.execute(
                runs.insert().values(
                    id=rid,
                    kind=kind,
                    inputs=dict(inputs),
                    result=result,
                    created_at=_now(),
                    terramech_version=version,
                    job_id=job_id,
                    **_name_columns(name),
                )
            )
        return rid

    @staticmethod
    def _run(row: Any) -> RunRow:
        return RunRow(
            id=row.id,
            kind=row.kind,
            inputs=row.inputs,
            result=row.result,
            created_at=_iso(row.created_at),
            terramech_version=row.terramech_version,
            job_id=row.job_id,
            name=row.name,
            note=row.note,
        )

    def get_run(self, rid: str) -> RunRow | None:
        """The saved run ``rid``, or None."""
        with self.engine.connect() as conn:
            row = conn.execute(sa.select(runs).where(runs.c.id == rid)).first()
        return None if row is None else self._run(row)

    def list_runs(self, limit: int = 1000) -> list[RunRow]:
        """Saved runs, newest first (at most ``limit``)."""
        return self.search_runs(limit=limit)[0]

    def search_runs(
        self,
        q: str | None = None,
        *,
        kind: str | None = None,
        model: str | None = None,
        limit: int = 1000,
        offset: int = 0,
    ) -> tuple[list[RunRow], int]:
        """Saved runs, newest first: one page of them and how many match in all.

        Parameters
        ----------
        q : str, optional
            Text the run's name contains, case-insensitively (Python's ``str.casefold`` on
            both: ``äcker`` finds ``Äcker``, ``strasse`` finds ``Straße``, on SQLite and
            PostgreSQL alike); ``%`` and ``_`` are plain characters.
        kind : str, optional
            The run's kind (``curve``, ``compare``, ``ballast``, ``robot``, ``sweep``,
            ``uncertainty``, ``simulate``).
        model : str, optional
            The model of its inputs: ``model`` (a curve or uncertainty run) or a sweep's
            ``case.model`` (a registry name, ``robot`` or ``tractor``).
        limit, offset : int
            The page: at most ``limit`` runs after skipping ``offset`` [-].

        Returns
        -------
        (list of RunRow, int)
            The page and the number of runs that match (read in one transaction).
        """
        if limit < 0 or offset < 0:
            raise ParameterError(f"limit and offset must be >= 0, got {limit} and {offset}")
        where: list[Any] = []
        if q:
            key = q.casefold()  # as the key was folded where the name was written
            pattern = key.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")
            where.append(runs.c.name_key.like(f"%{pattern}%", escape="\\"))
        if kind:
            where.append(runs.c.kind == kind)
        if model:
            where.append(
                sa.or_(
                    runs.c.inputs["model"].as_string() == model,
                    runs.c.inputs[("case", "model")].as_string() == model,
                )
            )
        page = (
            sa.select(runs)
            .where(*where)
            .order_by(runs.c.created_at.desc(), runs.c.id)
            .limit(limit)
            .offset(offset)
        )
        count = sa.select(sa.func.count()).select_from(runs).where(*where)
        with self.engine.connect() as conn:  # one read transaction: the page and its count
            rows = conn.execute(page).all()
            total = int(conn.execute(count).scalar_one())
        return [self._run(r) for r in rows], total

    def rename_run(
        self, rid: str, name: str | None = None, note: str | None = None
    ) -> RunRow | None:
        """Change a saved run's name and/or note (None: unchanged; a note of ``""``
        clears it); the run, or None if there is none."""
        values: dict[str, Any] = {}
        if name is not None:
            if not name.strip() or len(name) > RUN_NAME_MAX:
                raise ParameterError(
                    f"name must be 1 to {RUN_NAME_MAX} characters (not only spaces), "
                    f"got {len(name)}"
                )
            values.update(_name_columns(name))
        if note is not None:
            if len(note) > RUN_NOTE_MAX:
                raise ParameterError(
                    f"note must be at most {RUN_NOTE_MAX} characters, got {len(note)}"
                )
            values["note"] = note or None
        with self._write() as conn:
            if values:
                conn.execute(runs.update().where(runs.c.id == rid).values(**values))
            row = conn.execute(sa.select(runs).where(runs.c.id == rid)).first()
        return None if row is None else self._run(row)

    def delete_run(self, rid: str) -> bool:
        """Delete a saved run; False if there is none."""
        with self._write() as conn:
            return bool(conn.execute(runs.delete().where(runs.c.id == rid)).rowcount)

    # ------------------------------------------------------------------ jobs
    def add_job(self, kind: str, inputs: Mapping[str, Any], client: str, total: int = 0) -> str:
        """Record a queued job; returns its id."""
        jid, now = _new_id(), _now()
        with self._write() as conn:
            conn.execute(
                jobs.insert().values(
                    id=jid,
                    kind=kind,
                    status="queued",
                    done=0,
                    total=total,
                    progress=0.0,
                    inputs=dict(inputs),
                    client=client[:100],
                    created_at=now,
                    updated_at=now,
                )
            )
        return jid

    def update_job(self, jid: str, *, only_active: bool = False, **values: Any) -> bool:
        """Change a job's fields (status, done, total, progress, run_id, error)."""
        q = jobs.update().where(jobs.c.id == jid)
        if only_active:
            q = q.where(jobs.c.status.in_(ACTIVE))
        with self._write() as conn:
            res = conn.execute(q.values(updated_at=_now(), **values))
        return bool(res.rowcount)

    @staticmethod
    def _job(row: Any) -> JobRow:
        return JobRow(
            id=row.id,
            kind=row.kind,
            status=row.status,
            done=row.done,
            total=row.total,
            progress=row.progress,
            inputs=row.inputs,
            run_id=row.run_id,
            error=row.error,
            client=row.client,
            created_at=_iso(row.created_at),
            updated_at=_iso(row.updated_at),
        )

    def get_job(self, jid: str) -> JobRow | None:
        """The job ``jid``, or None."""
        with self.engine.connect() as conn:
            row = conn.execute(sa.select(jobs).where(jobs.c.id == jid)).first()
        return None if row is None else self._job(row)

    def list_jobs(self, limit: int = 1000) -> list[JobRow]:
        """Jobs, newest first."""
        with self.engine.connect() as conn:
            rows = conn.execute(
                sa.select(jobs).order_by(jobs.c.created_at.desc(), jobs.c.id).limit(limit)
            ).all()
        return [self._job(r) for r in rows]

    def active_jobs(self, client: str | None = None) -> int:
        """How many jobs are queued or running (of one client, or all)."""
        q = sa.select(sa.func.count()).select_from(jobs).where(jobs.c.status.in_(ACTIVE))
        if client is not None:
            q = q.where(jobs.c.client == client)
        with self.engine.connect() as conn:
            return int(conn.execute(q).scalar_one())

    def interrupt_active_jobs(self) -> int:
        """Mark every queued or running job ``interrupted`` (a server starting after a stop:
        no process runs them any more); returns how many."""
        with self._write() as conn:
            res = conn.execute(
                jobs.update()
                .where(jobs.c.status.in_(ACTIVE))
                .values(
                    status="interrupted",
                    error="the server stopped while this job was queued or running; "
                    "submit it again",
                    updated_at=_now(),
                )
            )
        if res.rowcount:
            log.warning("marked %d unfinished job(s) interrupted", res.rowcount)
        return int(res.rowcount)
