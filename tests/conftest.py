"""The order the test modules start in: the longest first.

``make test`` runs the modules on every core, one module per worker at a time (``--dist
loadfile``, so that a module's fixtures are built once). A long module that starts last runs
alone at the end while the other cores wait; started first, it runs beside everything else.
The list holds the modules that take longest (``pytest --durations=0``, summed per module);
every other module keeps its place after them.
"""

from __future__ import annotations

LONGEST_FIRST = (
    "tests/notebooks/test_nbgrader_course.py",
    "tests/hostile/test_hostile_submissions.py",
    "tests/grader/test_grade_end_to_end.py",
    "tests/grader/test_gradescope.py",
    "tests/grader/test_batch_cores.py",
    "tests/grader/test_cluster.py",
    "tests/exercises/test_hidden_mutants.py",
    "tests/grader/test_kernel_failures.py",
    "tests/exercises/test_mistake_names.py",
    "tests/hostile/test_kernel_limits.py",
    "tests/service/test_fault_load.py",
    "tests/service/test_browser.py",
    "tests/service/test_dask.py",
    "tests/service/test_hub.py",
    "tests/service/test_serve_end_to_end.py",
)


def pytest_collection_modifyitems(session, config, items):
    rank = {path: k for k, path in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::", 1)[0], len(rank)))  # stable: the rest keep their order
