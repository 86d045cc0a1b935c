"""grants of time: a grant may move one student's deadline of a notebook later

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-25 11:30:00
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op


revision = '0003'
down_revision = '0002'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('grants') as batch:
        batch.add_column(sa.Column('seconds', sa.Float(), nullable=False, server_default='0'))


def downgrade() -> None:
    with op.batch_alter_table('grants') as batch:
        batch.drop_column('seconds')
