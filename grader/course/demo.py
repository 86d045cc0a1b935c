"""``make demo``: grade a few bundled sample students and show the results.

The students: ``ada`` hands in the solved notebooks, ``ben`` the same with typical mistakes,
``cleo`` the notebooks as released (blank), and ``dev`` a broken file and a stray notebook;
``eve`` writes every answer in a style of her own (``samples/answer_styles/``), and ``finn``
copies eve's notebooks, renaming every variable and swapping statements to hide it. They are
built fresh from the notebooks, so they always match the current course.

After grading, ``jgrade similarity`` compares their code: finn and eve are shown as a pair, and
ada, ben and dev against the reference (the demo builds them from the reference's own code).
"""

from __future__ import annotations

import csv
import importlib.util
import shutil
from pathlib import Path

from grader.course import cells, release, solve, styles
from grader.batch import command as grade
from grader.outputs import report
from grader.similarity import command as similarity

from grader.layout import ROOT, SAMPLES_DIR as SAMPLES


def build_submissions(folder: Path, *, copying: bool = True) -> Path:
    """Write the sample students' submissions into ``folder`` (``<student>/<notebook>.ipynb``);
    ``copying=False`` leaves out the copying pair (eve and finn)."""
    if folder.exists():
        shutil.rmtree(folder)
    staging = folder.parent / "staging"
    release.main(out=staging / "released")
    solve.main(out=staging / "solved")
    mistakes = _load_mistakes()
    for student in ("ada", "ben", "cleo", "dev"):
        (folder / student).mkdir(parents=True)
    for path in sorted((staging / "solved").glob("*.ipynb")):
        shutil.copy(path, folder / "ada" / path.name)
        nb = cells.read(path)
        for cell in nb.cells:
            if cells.role(cell) == "answer" and cells.function_of(cell) in mistakes.get(path.stem, {}):
                code = mistakes[path.stem][cells.function_of(cell)]
                if code is None:
                    released = cells.read(staging / "released" / path.name)
                    code = next(c.source for c in released.cells
                                if cells.role(c) == "answer" and cells.function_of(c) == cells.function_of(cell))
                cell.source = code.strip() + "\n"
        cells.write(nb, folder / "ben" / path.name)
    for path in sorted((staging / "released").glob("*.ipynb")):
        shutil.copy(path, folder / "cleo" / path.name)
    shutil.copy(SAMPLES / "broken" / "02_velocity_propagation.ipynb", folder / "dev" / "02_velocity_propagation.ipynb")
    shutil.copy(SAMPLES / "broken" / "my_notes.ipynb", folder / "dev" / "my_notes.ipynb")
    shutil.copy(staging / "solved" / "01_rigid_motion.ipynb", folder / "dev" / "01_rigid_motion.ipynb")
    if copying:
        own = styles.answer_styles()
        for path in sorted((staging / "released").glob("*.ipynb")):
            released = cells.read(path)
            answers = {task: versions[sorted(versions)[0]] for task, versions in own[path.stem].items()}
            cells.write(styles.student_notebook(released, answers), folder / "eve" / path.name)
            copied = {task: styles.disguised(source, seed=k) for k, (task, source) in enumerate(answers.items())}
            cells.write(styles.student_notebook(released, copied), folder / "finn" / path.name)
    shutil.rmtree(staging)
    return folder


def main(*, out: Path = ROOT / "demo-output") -> int:
    submissions = build_submissions(out / "submissions")
    results = out / "results"
    print(f"\nGrading the sample students in {submissions} ...\n")
    code = grade.main(paths=[submissions], out=results, secret_file=SAMPLES / "demo-secret.key")
    print()
    with open(results / "grades.csv", newline="") as f:
        rows = list(csv.reader(f))
    short = [h.split("_", 1)[0] if h[:2].isdigit() else h for h in rows[0]]
    widths = [max(len(s), *(len(r[i]) for r in rows[1:])) for i, s in enumerate(short)]
    print("  ".join(s.ljust(w) for s, w in zip(short, widths)))
    for r in rows[1:]:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))
    print(f"\nFeedback for each student: {results}/<student>/feedback.md (and .html)")
    print(f"Per-notebook results: {results}/<student>/<notebook>.json; gradebook: {results}/gradebook.sqlite")
    print(f"\nComparing the sample students' code (finn copied eve's, renaming what he could) ...\n")
    similarity.main(paths=[submissions], out=results, stream=None)
    report.main(results_dir=results, similarity=True)  # prints where the class report is
    return code


def _load_mistakes() -> dict:
    spec = importlib.util.spec_from_file_location("typical_mistakes", SAMPLES / "typical_mistakes.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.MISTAKES
