"""Authoring the course: the notebooks' cell roles and refresh (``cells``), the student bundle
(``release``), solution notebooks (``solve``), the proof before release (``validate``), the demo (``demo``)."""
