"""``jgrade``: the command line. It only translates arguments; each command lives in its own module.

Each subcommand's parser names its handler (``set_defaults(func=...)``): one small function per
command, below, that turns the parsed arguments into a call of the command module's ``main``.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from grader.options import DEFAULT


def build_parser() -> argparse.ArgumentParser:
    """The ``jgrade`` parser: one subcommand per command, each with its handler as ``func``.

    Examples
    --------
    >>> args = build_parser().parse_args(["release", "--out", "bundle"])
    >>> args.func.__name__, args.out
    ('_release', PosixPath('bundle'))
    """
    parser = argparse.ArgumentParser(prog="jgrade", description="The Jacobian course's grader.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", help="show the course at work on bundled material")
    p.set_defaults(func=_demo)
    p = sub.add_parser("release", help="write the student bundle: notebooks with fresh public checks, and a README")
    p.add_argument("--out", type=Path, required=True, help="folder to write the bundle to")
    p.set_defaults(func=_release)
    p = sub.add_parser("solve", help="write solution notebooks filled with the reference's code")
    p.add_argument("--out", type=Path, required=True, help="folder to write the solved notebooks to")
    p.set_defaults(func=_solve)
    _add_grade(sub.add_parser("grade", help="grade submitted notebooks on per-student hidden cases"))
    p = sub.add_parser("export", help="the gradebook's latest results for an LMS (Canvas CSV, CSV, JSON lines)")
    p.add_argument("results_dir", type=Path, metavar="DIR", help="a results folder written by jgrade grade")
    p.add_argument("--format", choices=("canvas", "csv", "jsonl"), default="canvas")
    p.add_argument("--out", type=Path, help="file to write (default: DIR/export-FORMAT.csv or .jsonl)")
    p.add_argument("--gradebook", type=Path, help="SQLite gradebook (default: DIR/gradebook.sqlite)")
    p.set_defaults(func=_export)
    p = sub.add_parser("report", help="the class report: one HTML page with figures, from the gradebook's latest results")
    p.add_argument("results_dir", type=Path, metavar="DIR", help="a results folder written by jgrade grade")
    p.add_argument("--out", type=Path, help="folder to write report.html and figures/ to (default: DIR/report)")
    p.add_argument("--gradebook", type=Path, help="SQLite gradebook (default: DIR/gradebook.sqlite)")
    p.add_argument("--similarity", action="store_true",
                   help="add a section with what jgrade similarity --out DIR last found")
    p.set_defaults(func=_report)
    _add_similarity(sub.add_parser("similarity", help="which students' code looks alike, and whose looks like the "
                                                      "reference's: an HTML page and CSV files"))
    _add_nbgrader(sub.add_parser("nbgrader", help="work inside an nbgrader course: its source notebooks, and "
                                                  "hidden-case scores in its gradebook"))
    _add_gradescope(sub.add_parser("gradescope", help="build a Gradescope autograder zip (it carries the secret: "
                                                      "keep it private)"))
    _add_serve(sub.add_parser("serve", help="the course's submission service: students sign in, hand in and get "
                                            "hidden-case feedback in seconds (needs the 'service' extra)"))
    p = sub.add_parser("bench", help="measure grading against plain notebook execution on this machine")
    p.add_argument("--students", type=int, default=40, help="students in the class graded in parts by every setup")
    p.add_argument("--batch-students", type=int, default=12,
                   help="students in the whole-class batch run as jgrade grade (0: leave that part out)")
    p.add_argument("--repeat", type=int, default=3, help="repetitions of the floor and bare timings (the median is shown)")
    p.add_argument("--similarity-students", type=int, default=300,
                   help="students in the code similarity class (0: leave that part out)")
    p.set_defaults(func=_bench)
    p = sub.add_parser("validate", help="prove the course: solutions score full marks, mistakes are caught, data is current")
    p.add_argument("--students", type=int, default=20, help="students' worth of hidden cases per task")
    p.set_defaults(func=_validate)
    return parser


def _add_grade(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="+", type=Path, metavar="PATH",
                   help="a notebook, or a folder of <student>/<notebook>.ipynb")
    p.add_argument("--out", type=Path, required=True, help="results folder")
    p.add_argument("--student", help="student id for a lone notebook (default: its folder's name)")
    _add_grading_options(p)
    p.set_defaults(func=_grade)


def _add_similarity(p: argparse.ArgumentParser) -> None:
    from grader.options import SimilarityOptions

    default = SimilarityOptions()
    p.add_argument("paths", nargs="+", type=Path, metavar="PATH", help="a folder of <student>/<notebook>.ipynb")
    p.add_argument("--out", type=Path, required=True,
                   help="folder to write similarity.html and similarity/*.csv to (a results folder will do)")
    p.add_argument("--gradebook", type=Path, help="SQLite gradebook the figures are kept in (default: OUT/gradebook.sqlite)")
    p.add_argument("--threshold", type=float, default=default.threshold,
                   help=f"share of code in common from which a pair is shown (default: {default.threshold})")
    p.add_argument("--workers", type=int, default=default.workers, help="notebooks compared in parallel "
                                                                          "(default: one per core)")
    p.add_argument("--common-share", type=float, default=default.common_share, metavar="SHARE",
                   help="code most of the class shares is not evidence: a piece of code found in more than this "
                        f"share of the students is left out of every comparison, as the released code is (default: "
                        f"{default.common_share}; 1 keeps every piece)")
    p.add_argument("--common-min", type=int, default=default.common_min, metavar="STUDENTS",
                   help="a piece is left out for being common only when at least this many students have it, so "
                        f"that in a small class two students' pieces are not 'most of the class' (default: "
                        f"{default.common_min})")
    p.set_defaults(func=_similarity)


def _add_nbgrader(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="nbgrader_command", required=True)
    q = sub.add_parser("source", help="write the course's nbgrader source notebooks (the reference's answers "
                                      "between solution markers) and its nbgrader_config.py")
    q.add_argument("course", type=Path, metavar="COURSE", help="the nbgrader course folder")
    q.add_argument("--course-id", metavar="ID", help="the course's id in nbgrader (default: COURSE's folder name, "
                                                     "made into an id)")
    q.add_argument("--exchange", type=Path, metavar="DIR",
                   help="nbgrader's exchange folder, which every student's server reaches (default: COURSE/exchange)")
    q.set_defaults(func=_nbgrader_source)
    q = sub.add_parser("grade", help="grade what nbgrader collected on hidden cases and write the scores into "
                                     "its gradebook")
    q.add_argument("course", type=Path, metavar="COURSE", help="the nbgrader course folder")
    q.add_argument("assignments", nargs="*", metavar="ASSIGNMENT", help="the assignments to grade (default: all)")
    q.add_argument("--from", dest="folder", choices=("submitted", "autograded"), default="submitted",
                   help="grade COURSE/submitted/ (default) or COURSE/autograded/")
    q.add_argument("--out", type=Path, help="jgrade's results folder (default: COURSE/jgrade)")
    q.add_argument("--db", help="nbgrader's gradebook (default: sqlite:///COURSE/gradebook.db)")
    _add_grading_options(q)
    q.set_defaults(func=_nbgrader_grade)


def _add_grading_options(p: argparse.ArgumentParser) -> None:
    """The options of a batch: ``jgrade grade``'s and ``jgrade nbgrader grade``'s."""
    p.add_argument("--secret-file", type=Path,
                   help="the instructor's secret (default: the config folder's, created on first use; a file named "
                        "here is never created, unless with --new-secret)")
    p.add_argument("--new-secret", action="store_true",
                   help="start from a new secret: create --secret-file when absent, and regrade results drawn with "
                        "another secret (every student's hidden cases change)")
    p.add_argument("--attempt", default=DEFAULT.attempt, metavar="ID",
                   help="the attempt to grade (a Gradescope submission id: each attempt has hidden cases of its own; "
                        "default: none, the first)")
    p.add_argument("--workers", type=_at_least_one, default=DEFAULT.workers, metavar="N",
                   help="parallel submissions, at least 1 (default: one per core)")
    p.add_argument("--no-pin", action="store_true",
                   help="let the system move workers between cores (default: each worker keeps a core of its own)")
    p.add_argument("--force", action="store_true", help="regrade even unchanged submissions")
    p.add_argument("--every-cell", action="store_true",
                   help="accepted so that older scripts keep working: every cell of a notebook always runs")
    p.add_argument("--cases", action="append", default=[], metavar="TASK=K", help="hidden cases for a task")
    p.add_argument("--cell-timeout", type=_positive_seconds, default=DEFAULT.cell_timeout, help="seconds per notebook cell")
    p.add_argument("--call-timeout", type=_positive_seconds, default=DEFAULT.call_timeout,
                   help="seconds per call of a function")
    p.add_argument("--gradebook", type=Path, help="SQLite gradebook (default: OUT/gradebook.sqlite)")
    p.add_argument("--no-sandbox", action="store_true",
                   help="run kernels without bubblewrap (they can then read this machine's files; see SECURITY.md)")
    p.add_argument("--memory-mib", type=_at_least_one, default=DEFAULT.memory_mib, help="address-space limit of a kernel")
    p.add_argument("--max-processes", type=_at_least_one, default=DEFAULT.max_processes,
                   help="process limit of a kernel")
    p.add_argument("--scheduler", metavar="ADDRESS", default=DEFAULT.scheduler,
                   help="grade on the workers of this Dask scheduler, e.g. tcp://host:8786 (needs the 'cluster' extra)")


def _add_serve(p: argparse.ArgumentParser) -> None:
    p.add_argument("--course", type=Path, metavar="DIR",
                   help="the course folder: its settings (course.toml), secret, database and results")
    p.add_argument("--host", help="address to listen on (default: 127.0.0.1)")
    p.add_argument("--port", type=_at_least_one, help="port to listen on (default: 8000)")
    p.add_argument("--workers", type=_at_least_one, default=1, metavar="N",
                   help="hand-ins graded at once, at least 1 (default: 1)")
    p.add_argument("--database", metavar="URL",
                   help="the service's database, e.g. postgresql://user@host/db (default: DIR/service.sqlite)")
    p.add_argument("--hub", action="store_true",
                   help="run as a JupyterHub service (started by the Hub, or given its JUPYTERHUB_* variables): "
                        "serve under JUPYTERHUB_SERVICE_PREFIX at JUPYTERHUB_SERVICE_URL, students sign in "
                        "through the Hub; sign-in links still work")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="grade on the workers of this Dask scheduler, e.g. tcp://host:8786, instead of --workers "
                        "processes of this machine (the queue stays in the service's database)")
    p.set_defaults(func=_serve)
    sub = p.add_subparsers(dest="serve_command")
    students = sub.add_parser("students", help="the course's students").add_subparsers(dest="students_command",
                                                                                       required=True)
    q = students.add_parser("import", help="add the students of a roster (CSV: login, name) and print a sign-in "
                                           "link for each")
    q.add_argument("roster", type=Path, metavar="ROSTER", help="a CSV file with the columns login and name")
    q.add_argument("--course", type=Path, metavar="DIR", required=True, help="the course folder")
    q.add_argument("--base-url", default="http://127.0.0.1:8000",
                   help="the service's address as students reach it, for the links (default: http://127.0.0.1:8000)")
    q.add_argument("--database", metavar="URL", help="the database jgrade serve --database uses, if not the default")
    q.set_defaults(func=_serve_students_import)
    instructors = sub.add_parser("instructors", help="the course's instructors").add_subparsers(
        dest="instructors_command", required=True)
    a = instructors.add_parser("add", help="give LOGIN the instructor's pages and print a sign-in link for them")
    a.add_argument("login", metavar="LOGIN", help="the instructor's login (not a student's)")
    a.add_argument("--course", type=Path, metavar="DIR", required=True, help="the course folder")
    a.add_argument("--name", default="", help="the instructor's name, as the pages show it")
    a.add_argument("--base-url", default="http://127.0.0.1:8000",
                   help="the service's address as the instructor reaches it, for the link (default: http://127.0.0.1:8000)")
    a.add_argument("--database", metavar="URL", help="the database jgrade serve --database uses, if not the default")
    a.set_defaults(func=_serve_instructors_add)


def _add_gradescope(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, required=True, help="the zip to write, e.g. autograder.zip")
    p.add_argument("--secret-file", type=Path,
                   help="the instructor's secret (default: the config folder's, created on first use; a file named "
                        "here is never created, unless with --new-secret)")
    p.add_argument("--new-secret", action="store_true", help="create --secret-file when it is not there")
    p.add_argument("--notebook", action="append", default=[], metavar="NAME",
                   help="a notebook the assignment grades, e.g. 03_explicit_jacobian (repeatable; default: all six)")
    p.add_argument("--cases", action="append", default=[], metavar="TASK=K", help="hidden cases for a task")
    p.add_argument("--visibility", choices=("visible", "after_due_date", "after_published", "hidden"),
                   default="visible", help="when students see the tests' results (Gradescope's setting)")
    p.add_argument("--student-key", choices=("email", "id"), default="email",
                   help="what identifies a student, whose hidden cases are drawn for them (default: email)")
    p.set_defaults(func=_gradescope)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args, parser)
    except KeyboardInterrupt as exc:  # Ctrl-C: one line, no traceback (a batch says what it kept)
        logging.getLogger("asyncio").setLevel(logging.CRITICAL)  # a stopped kernel's tasks, collected later
        print(f"jgrade {args.command}: {exc or 'interrupted'}", file=sys.stderr)
        return 130


# --- one handler per command: arguments in, the command module's main out ------------------


def _demo(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.course import demo

    return demo.main()


def _release(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.course import release

    return release.main(out=args.out)


def _solve(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.course import solve

    return solve.main(out=args.out)


def _grade(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.kernels import sandbox

    options = _grading_options(args, parser)
    for path in args.paths:  # before anything slow starts, and before the results folder is made
        if not path.exists() and not path.is_symlink():
            parser.error(f"{path}: no such file or folder")
    sandbox.probe_early(options)  # the kernels' test start runs while the grader is imported
    from grader.batch import command as grade

    return grade.main(paths=args.paths, out=args.out, secret_file=args.secret_file, student=args.student,
                      options=options, new_secret=args.new_secret)


def _grading_options(args: argparse.Namespace, parser: argparse.ArgumentParser):
    return DEFAULT.with_(workers=args.workers, pin_workers=not args.no_pin, force=args.force,
                         cases=_cases(args, parser), cell_timeout=args.cell_timeout,
                         call_timeout=args.call_timeout, gradebook=args.gradebook, sandbox=not args.no_sandbox,
                         memory_mib=args.memory_mib, max_processes=args.max_processes,
                         scheduler=args.scheduler, attempt=args.attempt)


def _nbgrader_source(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.nbgrader_course import source

    return source.main(course=args.course, course_id=args.course_id, exchange=args.exchange)


def _nbgrader_grade(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.kernels import sandbox

    options = _grading_options(args, parser)
    if not args.course.is_dir():  # before anything slow starts
        parser.error(f"{args.course}: no such course folder")
    sandbox.probe_early(options)  # the kernels' test start runs while the grader and nbgrader are imported
    from grader.nbgrader_course import grade

    return grade.main(course=args.course, assignments=args.assignments, folder=args.folder, out=args.out,
                      db_url=args.db, secret_file=args.secret_file, options=options, new_secret=args.new_secret)


def _similarity(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.options import SimilarityOptions
    from grader.similarity import command as similarity

    if not 0.0 < args.threshold <= 1.0:
        parser.error("--threshold must be a share of code, above 0 and at most 1")
    if args.workers < 0:
        parser.error("--workers must be 0 (one per core) or more")
    if not 0.0 < args.common_share <= 1.0:
        parser.error("--common-share must be a share of the students, above 0 and at most 1 (1 keeps every piece)")
    if args.common_min < 1:
        parser.error("--common-min must be a number of students, 1 or more")
    options = SimilarityOptions().with_(threshold=args.threshold, workers=args.workers,
                                        common_share=args.common_share, common_min=args.common_min)
    return similarity.main(paths=args.paths, out=args.out, gradebook=args.gradebook, options=options)


def _export(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.outputs import export

    try:
        return export.main(results_dir=args.results_dir, format=args.format, out=args.out, gradebook=args.gradebook)
    except (FileNotFoundError, ValueError) as exc:
        print(f"jgrade export: {exc}", file=sys.stderr)
        return 2


def _report(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.outputs import report

    try:
        return report.main(results_dir=args.results_dir, out=args.out, gradebook=args.gradebook,
                           similarity=args.similarity)
    except (FileNotFoundError, ValueError) as exc:
        print(f"jgrade report: {exc}", file=sys.stderr)
        return 2


def _gradescope(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.gradescope import build as gradescope

    cases = _cases(args, parser)
    return gradescope.main(out=args.out, secret_file=args.secret_file, notebooks=args.notebook or None,
                           cases=cases, visibility=args.visibility, student_key=args.student_key,
                           new_secret=args.new_secret)


def _serve(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.course is None:
        parser.error("jgrade serve: --course DIR is required")
    if args.hub and (args.host is not None or args.port is not None):
        parser.error("jgrade serve --hub: the address is the Hub's JUPYTERHUB_SERVICE_URL; leave out --host and --port")
    from grader.service import command as serve

    return serve.main(course=args.course, host=args.host or "127.0.0.1", port=args.port or 8000,
                      workers=args.workers, database=args.database, hub=args.hub, scheduler=args.scheduler)


def _serve_students_import(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.service import command as serve

    return serve.import_students(course=args.course, roster=args.roster, base_url=args.base_url,
                                 database=args.database)


def _serve_instructors_add(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.service import command as serve

    return serve.add_instructor(course=args.course, login=args.login, name=args.name, base_url=args.base_url,
                                database=args.database)


def _bench(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader import bench

    if args.students < 1 or args.repeat < 1 or args.similarity_students < 0:
        parser.error("--students and --repeat must be at least 1, --similarity-students at least 0")
    return bench.main(students=args.students, repeat=args.repeat, batch_students=args.batch_students,
                      similarity_students=args.similarity_students)


def _validate(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from grader.course import validate

    return validate.main(students=args.students)


def _cases(args: argparse.Namespace, parser: argparse.ArgumentParser) -> dict[str, int]:
    """``--cases TASK=K ...`` as ``{TASK: K}``; a malformed one is a usage error (exit code 2)."""
    try:
        return dict(_task_count(c) for c in args.cases)
    except ValueError as exc:
        parser.error(str(exc))


def _at_least_one(text: str) -> int:
    """An argument that counts something there must be one of at least (workers, MiB, processes)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return value


def _task_count(text: str) -> tuple[str, int]:
    name, _, k = text.partition("=")
    if not name or not k.isdigit() or int(k) < 1:
        raise ValueError(f"--cases: expected TASK=K with K a positive integer, got {text!r}")
    return name, int(k)


if __name__ == "__main__":
    sys.exit(main())
