"""``jgrade serve``: a course's own submission service (sign in, hand in, hidden-case feedback in seconds).

One job per module: ``course`` (the course folder ``DIR``), ``settings`` (``DIR/course.toml``),
``bucket`` (attempts as a token bucket), ``models`` and ``migrations/`` (the database), ``auth``
(sign-in links, sessions, CSRF), ``uploads`` (a hand-in, durable before it is acknowledged),
``queue`` (the queue is a table), ``publish`` (the counted attempt into ``DIR/results``, where
``jgrade report`` reads), ``worker`` (claim, grade, store), ``app`` (the routes and pages) and
``command`` (``jgrade serve``).
"""
