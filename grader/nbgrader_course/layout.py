"""The submissions nbgrader collected: ``<course>/submitted/<student>/<assignment>/<notebook>.ipynb``
(or ``autograded/``, the same after ``nbgrader autograde``)."""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path

from grader.submissions import Submission, UsageError

@dataclass(frozen=True)
class CourseSubmission:
    """One notebook a student handed in for one of nbgrader's assignments."""

    student: str
    assignment: str
    path: Path

    @property
    def notebook(self) -> str:
        """nbgrader's name of the notebook: its file name without ``.ipynb``."""
        return self.path.stem

    @property
    def submission(self) -> Submission:
        return Submission(self.student, self.path)


def find(course: Path, folder: str = "submitted", assignments: list[str] | None = None
         ) -> tuple[list[CourseSubmission], list[str]]:
    """Every notebook in ``course/folder/<student>/<assignment>/``, and every student with at
    least one of the assignments asked for (all when ``assignments`` is empty or ``None``).

    No link is followed: a student's folder or an assignment's folder that is a link is left out;
    a notebook that is a link (or anything but a file) is still a submission, which grading
    refuses with the reason, so that its student is told. Hidden names are skipped.
    """
    root = Path(course) / folder
    if not root.is_dir():
        raise UsageError(f"{root}: no such folder; collect the submissions first (nbgrader collect or "
                         "zip_collect), or name the folder with --from")
    wanted = set(assignments or [])
    found: list[CourseSubmission] = []
    students: list[str] = []
    for student in _entries(root):
        if not _is_folder(root / student):
            continue
        mine = [a for a in _entries(root / student) if (not wanted or a in wanted) and _is_folder(root / student / a)]
        if mine:
            students.append(student)
        for assignment in mine:
            here = root / student / assignment
            found.extend(CourseSubmission(student, assignment, here / name) for name in _entries(here)
                         if name.endswith(".ipynb"))
    return found, students


def _entries(folder: Path) -> list[str]:
    return sorted(e.name for e in os.scandir(folder) if not e.name.startswith("."))


def _is_folder(path: Path) -> bool:
    return stat.S_ISDIR(os.lstat(path).st_mode)
