"""Runs get a search key: their name case-folded by Python (``str.casefold``).

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-24

Searching by name folded case with SQL's ``lower`` through ``ILIKE``: on SQLite that folds
the letters A-Z only, and on PostgreSQL it depends on the database's locale (none past ASCII
under ``C``). The key is folded once, where the name is written, so ``Äcker`` is found by
``äcker`` (and ``Straße`` by ``STRASSE``) on every database. Runs saved before this revision
get their key here.
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0004"
down_revision = "0003"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("runs") as batch:
        batch.add_column(sa.Column("name_key", sa.Text, nullable=False, server_default=""))
    runs = sa.table(
        "runs", sa.column("id", sa.String), sa.column("name", sa.String), sa.column("name_key")
    )
    conn = op.get_bind()
    keys = [
        {"rid": rid, "key": (name or "").casefold()}
        for rid, name in conn.execute(sa.select(runs.c.id, runs.c.name))
    ]
    if keys:  # one statement, executed for every run
        update = runs.update().where(runs.c.id == sa.bindparam("rid"))
        conn.execute(update.values(name_key=sa.bindparam("key")), keys)


def downgrade() -> None:
    with op.batch_alter_table("runs") as batch:
        batch.drop_column("name_key")
