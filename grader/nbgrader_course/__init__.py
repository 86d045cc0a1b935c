"""An nbgrader course with jgrade's hidden cases: source notebooks nbgrader releases from, and
jgrade's scores and feedback written into nbgrader's own gradebook.

nbgrader does what it is good at (releasing, collecting, Validate, formgrader, manual grading,
feedback); jgrade adds the per-student hidden cases. ``source`` writes the course's source
folder and its nbgrader config (code stub, course id, exchange folder), ``layout`` finds the
submissions nbgrader collected, ``gradebook`` writes scores and comments through
``nbgrader.api.Gradebook``, ``grade`` is ``jgrade nbgrader grade``.
"""
