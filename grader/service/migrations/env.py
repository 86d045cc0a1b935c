"""Alembic's environment: run the migrations on the connection ``migrations.upgrade`` hands over
(or on ``sqlalchemy.url``, for Alembic's own command line)."""

from __future__ import annotations

from alembic import context
from sqlalchemy import create_engine

from grader.service.models import Base

target_metadata = Base.metadata


def run() -> None:
    if context.is_offline_mode():  # ``alembic upgrade head --sql``: the SQL for a database administrator to read
        context.configure(url=context.config.get_main_option("sqlalchemy.url"), target_metadata=target_metadata,
                          literal_binds=True)
        with context.begin_transaction():
            context.run_migrations()
        return
    connection = context.config.attributes.get("connection")
    if connection is not None:
        context.configure(connection=connection, target_metadata=target_metadata, render_as_batch=True)
        with context.begin_transaction():
            context.run_migrations()
        return
    engine = create_engine(context.config.get_main_option("sqlalchemy.url"))
    with engine.begin() as connection:
        context.configure(connection=connection, target_metadata=target_metadata, render_as_batch=True)
        with context.begin_transaction():
            context.run_migrations()


if hasattr(context, "config"):  # run by Alembic; merely imported (pytest's doctest collection), nothing to do
    run()
