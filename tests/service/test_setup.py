"""The course folder: its settings file, its database's migrations, the roster import, the command line."""

from __future__ import annotations

import io
import sqlite3
from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext

from grader import cli
from grader.service import command, migrations, models
from grader.service.course import prepare
from grader.service.models import Student
from grader.service.settings import DEFAULT, Policy, SettingsError, load

from servicebench import notebook_bytes

EXAMPLE = """
[service]
max_upload_mib = 2
max_files = 3
session_hours = 8
link_days = 7

[attempts]
capacity = 4
refill_minutes = 30
counts = "last"

[attempts.03_explicit_jacobian]
capacity = 2
counts = "best"
"""


def test_the_example_settings_and_the_defaults(tmp_path):
    assert load(tmp_path / "none.toml") == DEFAULT
    (tmp_path / "course.toml").write_text(EXAMPLE)
    s = load(tmp_path / "course.toml")
    assert (s.max_upload_bytes, s.max_files, s.session_seconds, s.link_seconds) == (2 * 2**20, 3, 8 * 3600, 7 * 86400)
    assert s.policy("01_rigid_motion") == Policy(capacity=4, refill_seconds=1800.0, counts="last")
    assert s.policy("03_explicit_jacobian") == Policy(capacity=2, refill_seconds=1800.0, counts="best")


@pytest.mark.parametrize("text,named", [
    ("[attempts]\ncapcity = 3\n", "attempts.capcity: not a setting"),
    ("[attempts]\ncapacity = 0\n", "attempts.capacity: must be more than 0"),
    ("[attempts]\ncapacity = 2.5\n", "attempts.capacity: expected a whole number"),
    ("[attempts]\ncapacity = true\n", "attempts.capacity: expected a whole number"),
    ('[attempts]\ncounts = "first"\n', 'attempts.counts: expected "last" or "best"'),
    ('[attempts]\nrefill_minutes = "soon"\n', "attempts.refill_minutes: expected a number"),
    ("[attempts.07_dynamics]\ncapacity = 1\n", "attempts.07_dynamics: not one of the course's notebooks"),
    ("[attempts.03_explicit_jacobian]\nrefil_minutes = 1\n",
     "attempts.03_explicit_jacobian.refil_minutes: not a setting"),
    ("[service]\nmax_upload_mb = 3\n", "service.max_upload_mb: not a setting"),
    ("[deadlines]\nx = 1\n", "deadlines: not a section"),
    ("[attempts\n", "not a TOML file"),
])
def test_a_bad_setting_is_named(tmp_path, text, named):
    (tmp_path / "course.toml").write_text(text)
    with pytest.raises(SettingsError, match="course.toml: " + named.replace("(", r"\(").replace(".", r"\.")
                       if "TOML" not in named else named):
        load(tmp_path / "course.toml")


def test_a_fresh_database_is_migrated_to_the_models_and_again_changes_nothing(tmp_path):
    url = models.database_url(tmp_path)
    factory = models.open_database(url)
    with factory.kw["bind"].connect() as connection:
        assert compare_metadata(MigrationContext.configure(connection), models.Base.metadata) == []
    models.open_database(url)  # a second start
    with sqlite3.connect(tmp_path / "service.sqlite") as db:
        assert db.execute("SELECT version_num FROM alembic_version").fetchall() == [(migrations.head(),)]


def test_the_course_folder_is_made_on_first_start_and_its_secret_kept(tmp_path):
    course, created = prepare(tmp_path / "c")
    again, created_again = prepare(tmp_path / "c")
    assert created and not created_again and course.secret == again.secret
    assert oct((tmp_path / "c" / "secret.key").stat().st_mode & 0o777) == "0o600"
    assert oct((tmp_path / "c" / "uploads").stat().st_mode & 0o777) == "0o700"


def test_serve_refuses_bad_settings_before_anything_starts(tmp_path, capsys):
    (tmp_path / "course.toml").write_text("[attempts]\ncapacity = -1\n")
    assert command.main(course=tmp_path, port=1) == 2
    assert "attempts.capacity: must be more than 0" in capsys.readouterr().err
    assert not (tmp_path / "service.sqlite").exists()


def test_the_roster_import_checks_every_login_and_adds_no_one_when_one_is_bad(tmp_path, capsys):
    roster = tmp_path / "roster.csv"
    roster.write_text("login,name\nada,Ada\ngrades.csv,X\n.hidden,Y\nada,Again\n,Nobody\n")
    assert cli.main(["serve", "students", "import", str(roster), "--course", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    for line in ("line 3: login 'grades.csv'", "line 4: login '.hidden'", "line 5: login 'ada': a second row",
                 "line 6: login ''"):
        assert line in err
    factory = models.open_database(models.database_url(tmp_path / "c"))
    with factory() as db:
        assert db.query(Student).count() == 0


def test_the_roster_import_prints_a_link_each_and_a_second_import_keeps_the_students(tmp_path, capsys):
    roster = tmp_path / "roster.csv"
    roster.write_text("\ufefflogin,name\nada,Ada Lovelace\n=cmd,Formula\n")
    assert cli.main(["serve", "students", "import", str(roster), "--course", str(tmp_path / "c"),
                     "--base-url", "https://grader.example.edu/"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "login,name,link" and len(lines) == 3
    assert lines[1].startswith("ada,Ada Lovelace,https://grader.example.edu/signin/")
    assert lines[2].startswith("'=cmd,Formula,")  # a spreadsheet never runs a login
    out = io.StringIO()
    assert command.import_students(course=tmp_path / "c", roster=roster, stream=out) == 0
    factory = models.open_database(models.database_url(tmp_path / "c"))
    with factory() as db:
        assert sorted(s.login for s in db.query(Student)) == ["=cmd", "ada"]


def test_the_command_line_needs_a_course(capsys):
    with pytest.raises(SystemExit):
        cli.main(["serve"])
    assert "--course DIR is required" in capsys.readouterr().err


def test_the_schema_and_the_queries_are_plain_sqlalchemy_that_postgresql_takes(tmp_path, capsys):
    """No SQLite-only SQL: the migration renders for PostgreSQL, and so do the queue's statements."""
    from alembic import command as alembic
    from sqlalchemy import func, select, update
    from sqlalchemy.dialects import postgresql

    from grader.service.models import Submission

    cfg = migrations.config()
    cfg.set_main_option("sqlalchemy.url", "postgresql://course@localhost/jgrade")
    alembic.upgrade(cfg, "head", sql=True)  # offline: the DDL as text, no server needed
    ddl = capsys.readouterr().out
    assert "CREATE TABLE submissions" in ddl and "BOOLEAN NOT NULL" in ddl and "AUTOINCREMENT" not in ddl
    claim = update(Submission).where(Submission.id == 1, Submission.state == "queued").values(
        state="grading", tries=Submission.tries + 1)
    oldest = select(Submission.id).where(Submission.state == "queued").order_by(Submission.id).limit(1)
    count = select(func.count()).select_from(Submission).where(Submission.state == "queued")
    for statement in (claim, oldest, count):
        assert str(statement.compile(dialect=postgresql.dialect()))


def test_jgrade_export_reads_what_the_service_wrote(bench, tmp_path):
    from grader.outputs import export

    ada = bench.sign_in("ada")
    ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes()))
    bench.grade_queued(score=3.0)
    assert export.main(results_dir=bench.course.results, format="csv", out=tmp_path / "x.csv") == 0
    lines = (tmp_path / "x.csv").read_text().splitlines()
    assert lines[1].startswith("ada,01_rigid_motion,3,4")


def test_the_command_line_translates_serve_and_the_import(monkeypatch):
    seen = {}
    monkeypatch.setattr(command, "main", lambda **kw: seen.update(serve=kw) or 7)
    monkeypatch.setattr(command, "import_students", lambda **kw: seen.update(students=kw) or 8)
    assert cli.main(["serve", "--course", "c", "--host", "0.0.0.0", "--port", "9000", "--workers", "2"]) == 7
    assert seen["serve"] == {"course": Path("c"), "host": "0.0.0.0", "port": 9000, "workers": 2, "database": None,
                             "hub": False, "scheduler": None}
    assert cli.main(["serve", "--course", "c", "--hub", "--scheduler", "tcp://h:8786"]) == 7
    assert seen["serve"]["hub"] is True and seen["serve"]["scheduler"] == "tcp://h:8786"
    assert cli.main(["serve", "students", "import", "r.csv", "--course", "c", "--base-url", "https://x"]) == 8
    assert seen["students"] == {"course": Path("c"), "roster": Path("r.csv"), "base_url": "https://x",
                                "database": None}
    with pytest.raises(SystemExit):
        cli.main(["serve", "--course", "c", "--workers", "0"])
