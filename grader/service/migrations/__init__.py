"""The service database's Alembic migrations: ``upgrade`` brings a database to the newest revision.

The service runs it on every start, so a fresh course folder just works and an older database
is brought up to date before anything reads it. A new revision: change ``models.py``, then
``alembic -c grader/service/migrations/alembic.ini revision --autogenerate -m "what changed"``
against a database at the current head, and read what it wrote.
"""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from sqlalchemy.engine import Engine

FOLDER = Path(__file__).resolve().parent


def config(engine: Engine | None = None) -> Config:
    """Alembic's configuration for these migrations, on ``engine`` when given."""
    cfg = Config()
    cfg.set_main_option("script_location", str(FOLDER))
    if engine is not None:
        cfg.set_main_option("sqlalchemy.url", engine.url.render_as_string(hide_password=False).replace("%", "%%"))
    return cfg


def upgrade(engine: Engine) -> None:
    """Bring the database of ``engine`` to the newest revision, in one transaction per revision."""
    cfg = config(engine)
    with engine.begin() as connection:
        cfg.attributes["connection"] = connection
        command.upgrade(cfg, "head")


def head() -> str:
    """The newest revision's id."""
    from alembic.script import ScriptDirectory

    return ScriptDirectory.from_config(config()).get_current_head()
