"""The tables of the store (SQLAlchemy Core, portable types: SQLite and PostgreSQL).

The schema is what the Alembic migrations in ``terramech/store/migrations`` build; this module
describes the newest revision for the queries. Data are JSON documents (SQLAlchemy ``JSON``:
SQLite's JSON text, PostgreSQL's ``json``), ids are 32-character hexadecimal UUIDs, times are
UTC.
"""

from __future__ import annotations

from sqlalchemy import JSON, Column, DateTime, Float, Integer, MetaData, String, Table, Text

metadata = MetaData()

#: The user's own soils, tyres, tractors, robots and measurement sets (one row each).
records = Table(
    "records",
    metadata,
    Column("id", String(32), primary_key=True),
    Column("kind", String(32), nullable=False, index=True),
    Column("name", String(200), nullable=False, default=""),
    Column("data", JSON, nullable=False),
    Column("created_at", DateTime(timezone=True), nullable=False),
    Column("updated_at", DateTime(timezone=True), nullable=False),
)

#: Saved results: the exact inputs, the result and the terramech version that computed it.
runs = Table(
    "runs",
    metadata,
    Column("id", String(32), primary_key=True),
    Column("kind", String(32), nullable=False, index=True),
    Column("inputs", JSON, nullable=False),
    Column("result", JSON, nullable=True),
    Column("created_at", DateTime(timezone=True), nullable=False),
    Column("terramech_version", String(40), nullable=True),  # revision 0002
    Column("job_id", String(32), nullable=True),  # revision 0002
    Column("name", String(200), nullable=False, default=""),  # revision 0003
    Column("note", Text, nullable=True),  # revision 0003
    # the name case-folded by Python (str.casefold), what a search compares: revision 0004
    Column("name_key", Text, nullable=False, default=""),
)

#: Long work run by the server: status, progress, the run it produced.
jobs = Table(
    "jobs",
    metadata,
    Column("id", String(32), primary_key=True),
    Column("kind", String(32), nullable=False),
    Column("status", String(16), nullable=False, index=True),
    Column("done", Integer, nullable=False, default=0),
    Column("total", Integer, nullable=False, default=0),
    Column("progress", Float, nullable=False, default=0.0),
    Column("inputs", JSON, nullable=False),
    Column("run_id", String(32), nullable=True),
    Column("error", Text, nullable=True),
    Column("client", String(100), nullable=False, default=""),
    Column("created_at", DateTime(timezone=True), nullable=False),
    Column("updated_at", DateTime(timezone=True), nullable=False),
)
