"""The course folder ``DIR`` that ``jgrade serve --course DIR`` serves, and what it holds.

======================  ==========================================================================
``course.toml``         the settings (optional: ``settings.py`` has every default)
``secret.key``          the instructor's secret, made on the first start (readable by its owner only)
``service.sqlite``      the service's database (students, sessions, the queue, the audit log), unless
                        ``jgrade serve --database postgresql://...`` keeps it in PostgreSQL
``uploads/<uuid>/``     each hand-in's notebook, under names the server made
``results/``            a results folder as ``jgrade grade`` writes it: ``jgrade report DIR/results``
======================  ==========================================================================
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from grader.batch.run import check_secret as check_gradebook_secret
from grader.options import Options
from grader.seeds import check_secret, load_secret
from grader.service import settings as course_settings
from grader.service.settings import Settings


@dataclass(frozen=True)
class Course:
    """A course folder, its secret and its settings."""

    folder: Path
    secret: bytes
    settings: Settings

    @property
    def uploads(self) -> Path:
        return self.folder / "uploads"

    @property
    def results(self) -> Path:
        return self.folder / "results"

    @staticmethod
    def secret_path(folder: Path) -> Path:
        return Path(folder) / "secret.key"

    @classmethod
    def open(cls, folder: Path) -> Course:
        """A course folder prepared before (``prepare``): read its secret and settings."""
        folder = Path(folder).resolve()
        path = cls.secret_path(folder)
        return cls(folder, check_secret(path.read_bytes(), path), course_settings.load(folder / "course.toml"))


def prepare(folder: Path) -> tuple[Course, bool]:
    """Make ``folder`` a course folder (or check the one it is); returns it and whether its secret is new.

    Raises
    ------
    grader.service.settings.SettingsError
        For a ``course.toml`` that cannot be used.
    grader.submissions.UsageError
        When ``DIR/results`` holds results drawn with another secret than ``DIR/secret.key``.
    """
    folder = Path(folder).resolve()
    folder.mkdir(parents=True, exist_ok=True)
    settings = course_settings.load(folder / "course.toml")  # a bad file is refused before anything is made
    secret, _, created = load_secret(Course.secret_path(folder), folder, create=True)
    course = Course(folder, secret, settings)
    course.uploads.mkdir(mode=0o700, exist_ok=True)  # the students' notebooks: the service's to read only
    check_gradebook_secret(course.results, secret, Options())
    return course, created
