"""a hand-in's form key: the same form sent twice (a reload, Back then Forward) hands nothing in again

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-25 11:30:00
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op


revision = '0004'
down_revision = '0003'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('submissions') as batch:
        batch.add_column(sa.Column('form_key', sa.String(length=64), nullable=True))
        batch.create_index('ix_submissions_form_key', ['form_key'])


def downgrade() -> None:
    with op.batch_alter_table('submissions') as batch:
        batch.drop_index('ix_submissions_form_key')
        batch.drop_column('form_key')
