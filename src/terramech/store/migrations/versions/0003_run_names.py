"""Runs get a name (renamed and searched by the user) and a free-text note.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-24

Runs saved before this revision are named after their kind (``curve``, ``robot``,
``sweep``, ...), so every run has a name to search and to rename.
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("runs") as batch:
        batch.add_column(sa.Column("name", sa.String(200), nullable=False, server_default=""))
        batch.add_column(sa.Column("note", sa.Text, nullable=True))
    runs = sa.table("runs", sa.column("kind", sa.String), sa.column("name", sa.String))
    op.execute(runs.update().where(runs.c.name == "").values(name=runs.c.kind))


def downgrade() -> None:
    with op.batch_alter_table("runs") as batch:
        batch.drop_column("note")
        batch.drop_column("name")
