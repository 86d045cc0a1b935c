"""A student's kernel: isolated (``sandbox``, ``cgroup``), started cold or forked warm (``warm``,
``warm_parent``), run and called (``session``, with ``harness`` the code sent into it); what a
killed grader leaves is removed as it dies (``janitor``)."""
