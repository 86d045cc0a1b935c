"""the instructor's role: a table of the students (sign-in rows) who may open the instructor's pages

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-25 08:50:00
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op


revision = '0002'
down_revision = '0001'
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table('instructors',
    sa.Column('student_id', sa.Integer(), nullable=False),
    sa.Column('created_at', sa.Float(), nullable=False),
    sa.ForeignKeyConstraint(['student_id'], ['students.id'], ),
    sa.PrimaryKeyConstraint('student_id')
    )


def downgrade() -> None:
    op.drop_table('instructors')
